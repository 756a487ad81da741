"""Reading a gain set to check: the ``gains.json`` that ``solve`` writes, or one by hand.

Accepted forms (JSON; gains in rad per rad/s or rad/rad, the laws of
:mod:`fcs_design.laws.registry`)::

    {"conditions": [{"name": "C1", "gains": {"K_q": 0.14, ...}}, ...], ...}   # solve's gains.json
    {"C1": {"K_q": 0.14, "K_r": 0.21}, "C2": {...}}                          # per condition name
    {"K_r": 2.85}                                                             # one set for all
    {"gains": {"K_r": 2.85}}                                                  # the same

A gain left out is a law not closed. Every problem condition must have gains (per-
condition forms), and every condition named must be one of the problem's; a gain of an
axis the problem does not model is dropped (a full design checked on a lateral model).
Anything else is an :class:`~fcs_design.errors.InputError` naming the file and field.

Examples
--------
>>> per_condition_gains({"K_r": 2.85}, ("cruise",), "g.json")
{'cruise': {'K_r': 2.85}}
>>> per_condition_gains({"C1": {"K_q": 0.1}, "C2": {"K_q": 0.2}}, ("C1", "C2"), "g.json")["C2"]
{'K_q': 0.2}
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from fcs_design.errors import InputError
from fcs_design.laws.registry import LAWS

__all__ = ["MAX_GAINS_FILE_BYTES", "load_gains", "per_condition_gains", "recorded_loop"]

MAX_GAINS_FILE_BYTES = 20_000_000     # a few thousand conditions with their loop elements
GAIN_ABS_MAX = 1000.0                 # far beyond any damper; refuses garbage, not designs


def load_gains(path, condition_names):
    """{condition: {gain: value}} from a gains file, for the problem's ``condition_names``."""
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror}", file=path) from None
    if size > MAX_GAINS_FILE_BYTES:
        raise InputError(f"expected a gains file of at most {MAX_GAINS_FILE_BYTES} bytes, got {size}", file=path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read file: {exc}", file=path) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"JSON syntax error at line {exc.lineno}, column {exc.colno}: {exc.msg}", file=path) from None
    return per_condition_gains(data, tuple(condition_names), path)


def recorded_loop(path):
    """The loop elements a ``solve`` gains.json records beside its first condition's gains, or None.

    None for a hand-written file (it records none) or one whose record does not parse.
    """
    from fcs_design.errors import InputError as _Bad
    from fcs_design.fields import Fields
    from fcs_design.io.loop_config import LOOP_KEYS, parse_loop

    try:
        rows = json.loads(Path(path).read_text(encoding="utf-8")).get("conditions")
        row = rows[0] if isinstance(rows, list) and rows and isinstance(rows[0], dict) else {}
    except (OSError, ValueError, AttributeError):
        return None
    if "actuators" not in row:
        return None
    section = {k: row[k] for k in LOOP_KEYS if k in row}
    try:
        return parse_loop(Fields({"loop": section}, path, "", ("loop",)).mapping("loop", LOOP_KEYS))
    except _Bad:
        return None


def per_condition_gains(data, condition_names, file):
    """Normalise any accepted form to {condition: {gain: value}}."""
    if not isinstance(data, dict):
        raise InputError("expected a JSON object (solve's gains.json, {condition: {gain: value}} or "
                         "{gain: value})", file=file)
    if "conditions" in data:
        rows = data["conditions"]
        if not isinstance(rows, list):
            raise InputError("expected a list of {name, gains}", file=file, field="conditions")
        given = {}
        for i, row in enumerate(rows):
            where = f"conditions[{i}]"
            if not isinstance(row, dict) or not isinstance(row.get("name"), str) or "gains" not in row:
                raise InputError("expected {\"name\": ..., \"gains\": {...}}", file=file, field=where)
            if row["name"] in given:
                raise InputError(f"expected unique condition names, got '{row['name']}' twice", file=file,
                                 field=f"{where}.name")
            given[row["name"]] = _gain_set(row["gains"], file, f"{where}.gains")
        return _matched(given, condition_names, file, "conditions")
    if "gains" in data:
        if len(data) != 1:
            other = next(k for k in data if k != "gains")
            raise InputError(f"unknown key '{other}' beside 'gains'", file=file, field=other)
        one = _gain_set(data["gains"], file, "gains")
        return {name: dict(one) for name in condition_names}
    if data and all(k in LAWS for k in data):
        one = _gain_set(data, file, "")
        return {name: dict(one) for name in condition_names}
    if data and all(isinstance(v, dict) for v in data.values()):
        given = {k: _gain_set(v, file, k) for k, v in data.items()}
        return _matched(given, condition_names, file, "")
    bad = next((k for k in data if k not in LAWS), None)
    raise InputError(f"unknown gain '{bad}'; expected gains among {', '.join(LAWS)}, or condition names "
                     f"mapping to gain sets", file=file, field=bad)


def _matched(given, condition_names, file, field):
    unknown = [n for n in given if n not in condition_names]
    if unknown:
        raise InputError(f"condition '{unknown[0]}' is not in the problem; its conditions are "
                         f"{', '.join(condition_names)}", file=file, field=field or unknown[0])
    missing = [n for n in condition_names if n not in given]
    if missing:
        raise InputError(f"no gains for condition '{missing[0]}' of the problem", file=file, field=field or None)
    return {n: given[n] for n in condition_names}


def _gain_set(value, file, where):
    if not isinstance(value, dict):
        raise InputError("expected a mapping of gain names to numbers", file=file, field=where or None)
    out = {}
    for gain, x in value.items():
        field = f"{where}.{gain}" if where else gain
        if gain not in LAWS:
            raise InputError(f"unknown gain '{gain}'; expected one of {', '.join(LAWS)}", file=file, field=field)
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or abs(x) > GAIN_ABS_MAX:
            raise InputError(f"expected a finite number with |{gain}| <= {GAIN_ABS_MAX:g} "
                             f"({LAWS[gain].gain_unit}), got {x!r}", file=file, field=field)
        out[gain] = float(x)
    return out
