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
from pathlib import Path

from fcs_design.errors import InputError, excerpt
from fcs_design.fields import read_input, real_number
from fcs_design.laws.registry import LAWS

__all__ = ["MAX_GAINS_FILE_BYTES", "load_gains", "per_condition_gains", "recorded_loop", "recorded_command_gains"]

MAX_GAINS_FILE_BYTES = 20_000_000     # a few thousand conditions with their loop elements
GAIN_ABS_MAX = 1000.0                 # far beyond any damper; refuses garbage, not designs


def load_gains(path, condition_names):
    """{condition: {gain: value}} from a gains file, for the problem's ``condition_names``.

    The file is read as every input is (:func:`fcs_design.fields.read_input`): a
    regular file only (a FIFO or ``/dev/zero`` behind a link is refused, never read), at
    most :data:`MAX_GAINS_FILE_BYTES` counted as read, not as ``stat`` says.
    """
    path = Path(path)
    data = _parse(read_input(path, "file", limit=MAX_GAINS_FILE_BYTES), path)
    conditions = data.get("conditions") if isinstance(data, dict) else None
    if isinstance(conditions, list) and any(isinstance(c, dict) and "compensators" in c for c in conditions):
        # an LQG/LTR design's file: its laws' gains are zero, the compensator does the work
        raise InputError("this gains file holds a dynamic compensator (an lqg_ltr design), which check does not "
                         "read; solve with design.designer: lqg_ltr checks it", file=path, field="conditions")
    return per_condition_gains(data, tuple(condition_names), path)


def _parse(text, path):
    """The JSON of a gains file; nesting, huge integers and syntax errors as one line."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"JSON syntax error at line {exc.lineno}, column {exc.colno}: {exc.msg}", file=path) from None
    except RecursionError:
        raise InputError("JSON nested too deeply (a gains file needs 4 levels)", file=path) from None
    except ValueError:      # an integer of more than 4300 digits (Python's own limit)
        raise InputError("cannot read a value: an integer of more than 4300 digits", file=path) from None


def recorded_loop(path):
    """The loop elements a ``solve`` gains.json records beside its first condition's gains, or None.

    None for a hand-written file (it records none) or one whose record does not parse.
    """
    from fcs_design.errors import InputError as _Bad
    from fcs_design.fields import Fields
    from fcs_design.io.loop_config import LOOP_KEYS, parse_loop

    try:
        rows = _parse(read_input(path, "file", limit=MAX_GAINS_FILE_BYTES), path).get("conditions")
        row = rows[0] if isinstance(rows, list) and rows and isinstance(rows[0], dict) else {}
    except (_Bad, AttributeError):
        return None
    if "actuators" not in row:
        return None
    section = {k: row[k] for k in LOOP_KEYS if k in row}
    try:
        return parse_loop(Fields({"loop": section}, path, "", ("loop",)).mapping("loop", LOOP_KEYS))
    except _Bad:
        return None


def _recorded_per_surface(path, condition_names, key, shape, entry):
    """{condition: {surface: value}} of a ``solve`` gains.json's per-condition ``key`` section, or None.

    None where no row has the section, or where some condition of ``condition_names`` has none;
    each row must hold a mapping (``shape`` names it in the refusal) and ``entry(surface, value,
    where)`` checks and converts each of its entries, refusing in one line naming the field.
    """
    data = _parse(read_input(path, "file", limit=MAX_GAINS_FILE_BYTES), path)
    rows = data.get("conditions") if isinstance(data, dict) else None
    if not isinstance(rows, list) or not any(isinstance(r, dict) and key in r for r in rows):
        return None
    out = {}
    for i, row in enumerate(rows):
        where = f"conditions[{i}].{key}"
        given = row.get(key) if isinstance(row, dict) else None
        if not isinstance(given, dict):
            raise InputError(f"expected {shape} beside every condition's gains", file=path, field=where)
        out[row.get("name")] = {surface: entry(surface, value, where) for surface, value in given.items()}
    return {n: out[n] for n in condition_names if n in out} if all(n in out for n in condition_names) else None


def recorded_command_gains(path, condition_names):
    """{condition: {surface: K_c}} of a ``solve`` gains.json's command path, or None (a file without one).

    Each value is checked as a gain is (a finite number, magnitude at most
    :data:`~fcs_design.laws.command.COMMAND_GAIN_MAX`, non-zero), one line naming the field.
    """
    from fcs_design.fields import real_number
    from fcs_design.laws.command import COMMAND_GAIN_MAX, SURFACE_OF_AXIS

    surfaces = tuple(SURFACE_OF_AXIS.values())

    def gain(surface, value, where):
        if surface not in surfaces:
            raise InputError(f"unknown surface {excerpt(surface)}; expected one of {', '.join(surfaces)}",
                             file=path, field=f"{where}.{_name(surface)}")
        k = real_number(value)
        if k is None or k == 0.0 or abs(k) > COMMAND_GAIN_MAX:
            raise InputError(f"expected a non-zero finite number within +-{COMMAND_GAIN_MAX:g}, got "
                             f"{excerpt(value)}", file=path, field=f"{where}.{surface}")
        return float(k)

    return _recorded_per_surface(path, condition_names, "command_gains", "{surface: command gain}", gain)


def recorded_prefilters(path, condition_names):
    """{condition: {surface: (T_lead, T_lag)}} of a ``solve`` gains.json's pilot prefilters, or None (none).

    Each time constant is checked (finite, T_lead in [0, 10] s, T_lag in (0, 10] s), one line naming the field.
    """
    from fcs_design.fields import real_number
    from fcs_design.io.pilot_config import PREFILTER_MAX_S
    from fcs_design.laws.command import SURFACE_OF_AXIS

    surfaces = tuple(SURFACE_OF_AXIS.values())

    def prefilter(surface, value, where):
        if surface not in surfaces or not isinstance(value, dict):
            raise InputError(f"expected {{surface: {{lead_s, lag_s}}}} with a surface of {', '.join(surfaces)}",
                             file=path, field=f"{where}.{_name(surface)}")
        lead, lag = real_number(value.get("lead_s")), real_number(value.get("lag_s"))
        if lead is None or lag is None or not (0.0 <= lead <= PREFILTER_MAX_S and 0.0 < lag <= PREFILTER_MAX_S):
            raise InputError(f"expected lead_s in [0, {PREFILTER_MAX_S:g}] s and lag_s in (0, "
                             f"{PREFILTER_MAX_S:g}] s, got {excerpt(value)}", file=path, field=f"{where}.{surface}")
        return float(lead), float(lag)

    return _recorded_per_surface(path, condition_names, "prefilters", "{surface: {lead_s, lag_s}}", prefilter)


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
                raise InputError(f"expected unique condition names, got {excerpt(row['name'])} twice", file=file,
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
    raise InputError(f"unknown gain {excerpt(bad)}; expected gains among {', '.join(LAWS)}, or condition names "
                     f"mapping to gain sets", file=file, field=None if bad is None else _name(bad))


def _matched(given, condition_names, file, field):
    unknown = [n for n in given if n not in condition_names]
    if unknown:
        raise InputError(f"condition {excerpt(unknown[0])} is not in the problem; its conditions are "
                         f"{excerpt(', '.join(condition_names), 200)}", file=file,
                         field=field or _name(unknown[0]))
    missing = [n for n in condition_names if n not in given]
    if missing:
        raise InputError(f"no gains for condition '{missing[0]}' of the problem", file=file, field=field or None)
    return {n: given[n] for n in condition_names}


def _name(key):
    """A key as a field name: itself when short and printable, else a bounded excerpt."""
    return key if isinstance(key, str) and len(key) <= 40 and key.isprintable() else excerpt(key, 40)


def _gain_set(value, file, where):
    if not isinstance(value, dict):
        raise InputError("expected a mapping of gain names to numbers", file=file, field=where or None)
    out = {}
    for gain, x in value.items():
        field = f"{where}.{_name(gain)}" if where else _name(gain)
        if gain not in LAWS:
            raise InputError(f"unknown gain {excerpt(gain)}; expected one of {', '.join(LAWS)}", file=file,
                             field=field)
        number = real_number(x)          # a 400-digit integer is not finite; NaN, Infinity, true are refused
        if number is None or abs(number) > GAIN_ABS_MAX:
            raise InputError(f"expected a finite number with |{gain}| <= {GAIN_ABS_MAX:g} "
                             f"({LAWS[gain].gain_unit}), got {excerpt(x)}", file=file, field=field)
        out[gain] = number
    return out
