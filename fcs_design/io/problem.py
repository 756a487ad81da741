"""Problem files: which aircraft, which flight conditions, which requirements.

A problem file (YAML)::

    name: seed_fighter
    aircraft: ../data/seed_fighter/aircraft.yaml   # relative to this file's folder
    atmosphere: report          # us1976 (default) | report
    extrapolation: linear       # linear (default) | clamp | error
    linear_model: standard      # standard (default) | report (the founding report's eq. (45) and n/α)
    flying_qualities: {class: IV, category: A, flight_phase: CO}   # flight_phase optional
    conditions:
      - {name: C1, altitude_m: 5000, mach: 0.8}
      - name: P1                # a model brought from elsewhere
        altitude_m: 6000
        mach: 0.7
        state_space:
          longitudinal: {states: [u, w, q, theta], A: [[...]], B: [[...]], inputs: [elevator],
                         n_alpha: 20.1, speed_unit: ft/s}
    design: {...}               # read by the designer
    loop: {...}                 # actuators, filters, delay (io.loop_config)
    pilot: {...}                # full deflection, stick-force gradient, command path per axis (io.pilot_config)

Everything is validated here, before any computation or output, so that bad input
gives one line naming the file, field and valid range.
"""

from __future__ import annotations

import numbers
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fcs_design.plant import atmosphere as atm
from fcs_design.plant.aero_tables import EXTRAPOLATION_POLICIES
from fcs_design.plant.aircraft import Aircraft, load_aircraft
from fcs_design.plant.linear_model import LINEAR_MODELS, n_alpha_constant_speed
from fcs_design.design.config import DesignConfig, design_keys, parse_design
from fcs_design.laws.closed_loop import IDEAL, LoopElements
from fcs_design.laws.command import NO_PILOT, PilotSide
from fcs_design.errors import InputError, excerpt
from fcs_design.fields import Fields, load_yaml, real_number
from fcs_design.qualities.flying_qualities import (AIRCRAFT_CLASSES, CATEGORIES, FLIGHT_PHASES,
                                                   FlyingQualitiesSpec)

from fcs_design.plant.conditions import ConditionSpec, FlightCondition, UserStateSpace, flight_condition

__all__ = ["Problem", "ConditionSpec", "UserStateSpace", "FlightCondition", "load_problem"]

# What the models support. Below Mach 0.05 (17 m/s at sea level) no aircraft flies
# straight and level at the trim α0 = 0 the linear models assume, and U0 -> 0 sends the
# derivatives divided by U0 to infinity; above Mach 5 the tables' aerodynamics
# (no real-gas or heating effects) and the rigid small-perturbation model do not hold.
MACH_MIN, MACH_MAX = 0.05, 5.0
# Matrix entries of a user's model: anything larger than 1e6 (1/s, 1/s^2, ...) is
# not an aircraft's rigid-body dynamics but a unit or typing error.
MATRIX_ENTRY_MAX = 1e6
# The problem name is the output folder reports/<name>/: one safe, bounded path component.
NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}")
CONDITION_NAME_MAX = 64
_AXES = ("longitudinal", "lateral")


@dataclass(frozen=True)
class Problem:
    """A validated problem."""

    name: str
    path: str
    aircraft: Aircraft | None
    atmosphere: str
    extrapolation: str
    flying_qualities: FlyingQualitiesSpec
    conditions: tuple
    design: DesignConfig = field(default_factory=DesignConfig)
    loop: LoopElements = IDEAL     # actuators, filters, delay between the laws and the airframe
    linear_model: str = "standard"   # fcs_design.plant.linear_model.LINEAR_MODELS
    source: object = None          # fcs_design.sources.jsbsim_problem.JSBSimImport for aircraft: {jsbsim: ...}
    pilot: PilotSide = NO_PILOT    # full deflection, stick-force gradient, command path per axis (laws.command)

    @property
    def folder(self):
        return Path(self.path).parent


def load_problem(path, base_dir=None, bounds=None):
    """Load and validate a problem file (and the aircraft it names).

    Parameters
    ----------
    path : str, pathlib.Path or mapping
        A problem file, or a problem built in code as the mapping a file would hold.
    base_dir : str or pathlib.Path, optional
        For a mapping: the folder its relative paths (``aircraft``) start from
        (default: the current folder). Errors then name the mapping as
        ``<base_dir>/<problem>``.
    bounds : fcs_design.io.bounds.Bounds, optional
        Its ``max_conditions`` is checked before any condition is read (the rest of the
        work is checked by :func:`fcs_design.io.bounds.check_work`).

    Returns
    -------
    Problem

    Raises
    ------
    InputError
        One line naming the file, field and valid range for anything wrong.

    Examples
    --------
    >>> p = load_problem("problems/seed_fighter.yaml")
    >>> [c.name for c in p.conditions], p.flying_qualities.aircraft_class
    (['C1', 'C2', 'C3'], 'IV')
    """
    _check_source(path, base_dir)
    if isinstance(path, Mapping):
        data, path = dict(path), Path(base_dir if base_dir is not None else ".") / "<problem>"
    else:
        from fcs_design.io.bounds import check_condition_count

        # the conditions are counted from the parser's events, before the file's values are built
        data = load_yaml(path, check_lengths=lambda n: check_condition_count(n.get("conditions", 0), path, bounds))
    top = Fields(data, path, "", ("name", "aircraft", "atmosphere", "extrapolation", "linear_model",
                                  "flying_qualities", "conditions", "design", "loop", "pilot"))
    name = _problem_name(top, path)
    model_name = top.string("atmosphere", default="us1976", choices=tuple(atm.MODELS))
    model = atm.get_model(model_name)
    extrapolation = top.string("extrapolation", default="linear", choices=EXTRAPOLATION_POLICIES)
    linear_model = top.string("linear_model", default="standard", choices=LINEAR_MODELS)
    fq = top.mapping("flying_qualities", ("class", "category", "flight_phase", "criteria"))
    category = fq.string("category", choices=CATEGORIES)
    criteria, options = _criteria(fq)
    spec = FlyingQualitiesSpec(aircraft_class=fq.string("class", choices=AIRCRAFT_CLASSES),
                               category=category,
                               flight_phase=fq.string("flight_phase", default=None,
                                                      choices=FLIGHT_PHASES[category]),
                               criteria=criteria, criterion_options=options)
    jsbsim = _jsbsim_aircraft(top)
    aircraft_file = None if jsbsim is not None else top.path_("aircraft", default=None)
    aircraft = None if aircraft_file is None else load_aircraft(aircraft_file)

    conditions, names, jsbsim_properties = [], set(), []
    items = top.items("conditions")
    if not items:
        raise top.error("conditions", "expected at least one condition, got an empty list")
    from fcs_design.io.bounds import check_condition_count

    check_condition_count(len(items), path, bounds)       # before reading any of them
    for where, item in items:
        cond = Fields(item, path, where, ("name", "altitude_m", "mach", "state_space")
                      + (("properties",) if jsbsim is not None else ()))
        cname = cond.string("name")
        if not 0 < len(cname) <= CONDITION_NAME_MAX or not cname.isprintable():
            raise cond.error("name", f"expected a printable name of 1 to {CONDITION_NAME_MAX} characters, "
                                     f"got {excerpt(cname)}")
        if cname in names:
            raise cond.error("name", f"expected unique condition names, got '{cname}' twice")
        names.add(cname)
        altitude = cond.number("altitude_m", low=model.min_altitude_m, high=model.max_altitude_m,
                               unit=f"m ({model_name} atmosphere)")
        mach = cond.number("mach", low=MACH_MIN, high=MACH_MAX)
        fc = flight_condition(cname, altitude, mach, model)
        user, fc = _user_state_space(cond, fc) if cond.has("state_space") else ({}, fc)
        conditions.append(ConditionSpec(name=cname, condition=fc, state_space=user, field_path=where))
        if jsbsim is not None:
            jsbsim_properties.append(cond.raw("properties", default={}))
    source = None
    if jsbsim is not None:
        from fcs_design.sources.jsbsim_problem import import_problem_conditions

        conditions, source = import_problem_conditions(
            jsbsim, [(c.name, c.condition.altitude_m, c.condition.mach, c.field_path, props)
                     for c, props in zip(conditions, jsbsim_properties)], path)
    if aircraft is None and any(len(c.state_space) == 0 for c in conditions):
        bare = next(c for c in conditions if not c.state_space)
        raise InputError("expected an 'aircraft' file, or a state_space block in every condition; "
                         f"condition '{bare.name}' has neither", file=path, field="aircraft")
    design = parse_design(top.mapping("design", design_keys())) if top.has("design") else DesignConfig()
    loop = IDEAL
    if top.has("loop"):
        from fcs_design.io.loop_config import LOOP_KEYS, parse_loop

        loop = parse_loop(top.mapping("loop", LOOP_KEYS))
    pilot = NO_PILOT
    if top.has("pilot"):
        from fcs_design.io.pilot_config import PILOT_KEYS, parse_pilot

        pilot = parse_pilot(top.mapping("pilot", PILOT_KEYS))
    return Problem(name=name, path=str(path), aircraft=aircraft, atmosphere=model_name,
                   extrapolation=extrapolation, flying_qualities=spec,
                   conditions=tuple(conditions), design=design, linear_model=linear_model, loop=loop,
                   source=source, pilot=pilot)


def _jsbsim_aircraft(top):
    """``aircraft: {jsbsim: ...}`` parsed (:mod:`fcs_design.sources.jsbsim_problem`), or None for a file."""
    if not isinstance(top.raw("aircraft", default=None), Mapping):
        return None
    from fcs_design.sources.jsbsim_problem import parse_aircraft

    return parse_aircraft(top)


def _check_source(path, base_dir):
    """A problem comes from a path or a mapping; anything else is a TypeError saying so."""
    import os

    if not isinstance(path, (str, os.PathLike, Mapping)):
        raise TypeError(f"load_problem: expected a problem file path (str or pathlib.Path) or a mapping, got "
                        f"{type(path).__name__}")
    if isinstance(path, str) and (not path or "\0" in path):
        raise InputError("expected a problem file path, got an empty name or one with a NUL byte",
                         file=excerpt(path))
    if base_dir is not None and not isinstance(base_dir, (str, os.PathLike)):
        raise TypeError(f"load_problem: expected base_dir to be a folder path (str or pathlib.Path), got "
                        f"{type(base_dir).__name__}")


def _user_state_space(cond, fc):
    from fcs_design.plant.state_space_input import AXES, SPEED_UNITS, to_canonical

    block = cond.mapping("state_space", _AXES + ("airspeed_mps", "density_kgpm3"))
    fc = _source_condition(block, fc)
    out = {}
    for axis in _AXES:
        if not block.has(axis):
            continue
        keys = ("states", "A", "B", "inputs", "speed_unit", "axes", "trim_alpha_rad") \
            + (("n_alpha",) if axis == "longitudinal" else ())
        f = block.mapping(axis, keys)
        states = f.raw("states")
        if not isinstance(states, list) or not all(isinstance(s, str) for s in states):
            raise f.error("states", f"expected a list of state names, got {excerpt(states)}")
        A = _matrix(f, "A")
        B = _matrix(f, "B") if f.has("B") else None
        inputs = f.raw("inputs", default=None)
        if inputs is not None and (not isinstance(inputs, list) or not all(isinstance(s, str) for s in inputs)):
            raise f.error("inputs", f"expected a list of input names, got {excerpt(inputs)}")
        unit = f.string("speed_unit", default="m/s", choices=tuple(SPEED_UNITS))
        n_alpha = f.number("n_alpha", default=None, low=0.0, low_inclusive=False, unit="g/rad") \
            if axis == "longitudinal" else None
        try:
            axes = f.string("axes", default="stability", choices=AXES)
            trim_alpha = f.number("trim_alpha_rad", default=None, low=-1.0, high=1.0, low_inclusive=False,
                                  high_inclusive=False, unit="rad")
            if axes == "body" and trim_alpha is None:
                raise f.error("trim_alpha_rad", "required with axes: body (the trim angle of attack between body "
                                                "and stability axes, -1 < trim_alpha_rad < 1 rad)")
            model = to_canonical(axis, states, A, B, inputs, airspeed_mps=fc.airspeed_mps, speed_unit=unit,
                                 axes=axes, trim_alpha_rad=trim_alpha)
        except InputError as exc:
            raise exc.located(file=cond.file, field_prefix=f.path) from None
        basis = None if n_alpha is None else "given"
        if axis == "longitudinal" and n_alpha is None and "elevator" in model.inputs:
            # not given: MIL-F-8785C's definition, from the model's own elevator column
            n_alpha = n_alpha_constant_speed(model.A, model.B[:, model.inputs.index("elevator")],
                                             fc.airspeed_mps, fc.gravity_mps2)
            basis = None if n_alpha is None else "constant_speed_zero"
        out[axis] = UserStateSpace(axis=axis, model=model, n_alpha_g_per_rad=n_alpha, n_alpha_basis=basis)
    return out, fc


def _source_condition(block, fc):
    """The condition with the model source's own trim airspeed and density, where the block gives them."""
    if not (block.has("airspeed_mps") or block.has("density_kgpm3")):
        return fc
    from dataclasses import replace

    speed = block.number("airspeed_mps", default=fc.airspeed_mps, low=0.0, low_inclusive=False, high=3000.0,
                         unit="m/s")
    rho = block.number("density_kgpm3", default=fc.density_kgpm3, low=0.0, low_inclusive=False, high=2.0,
                       unit="kg/m^3")
    return replace(fc, airspeed_mps=speed, density_kgpm3=rho, dynamic_pressure_pa=0.5 * rho * speed**2)


def _criteria(fq):
    """``flying_qualities.criteria``: a list of names, or {name: {option: value}}; absent: every criterion.

    Returns (names or None, ((name, ((option, value), ...)), ...)).
    """
    from fcs_design.qualities.criteria import registered, registered_criterion

    if not fq.has("criteria"):
        return None, ()
    raw = fq.raw("criteria")
    known = tuple(c.name for c in registered())
    if isinstance(raw, list):
        entries = [(f"{fq.field('criteria')}[{i}]", name, {}) for i, name in enumerate(raw)]
    elif isinstance(raw, dict):
        entries = [(f"{fq.field('criteria')}.{name}", name, opts if opts is not None else {})
                   for name, opts in raw.items()]
    else:
        raise fq.error("criteria", "expected a list of criterion names or a mapping name -> options")
    names, options = [], []
    for where, name, opts in entries:
        if not isinstance(name, str) or name not in known:
            raise InputError(f"expected a criterion one of {', '.join(known)}, got {excerpt(name)}",
                             file=fq.file, field=where)
        if not isinstance(opts, dict):
            raise InputError(f"expected a mapping of options, got {excerpt(opts)}", file=fq.file, field=where)
        ranges = registered_criterion(name).option_ranges
        for option, value in opts.items():
            if option not in ranges:
                allowed = ", ".join(ranges) or "none"
                raise InputError(f"unknown option {excerpt(option)} (options: {allowed})", file=fq.file,
                                 field=f"{where}.{option}")
            low, high = ranges[option]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
                raise InputError(f"expected a number in [{low:g}, {high:g}], got {excerpt(value)}",
                                 file=fq.file, field=f"{where}.{option}")
        if name in names:
            raise InputError(f"criterion {name} is listed twice", file=fq.file, field=where)
        names.append(name)
        if opts:
            options.append((name, tuple(sorted(opts.items()))))
    return tuple(names), tuple(options)


def _problem_name(top, path):
    """The problem's name, which names its output folder: a safe, bounded file name."""
    given = top.has("name")
    name = top.string("name", default=Path(path).stem.strip("<>"))
    if NAME_PATTERN.fullmatch(name) is None:
        what = "name" if given else "name (from the file name, as no name is given)"
        raise top.error("name", f"expected a {what} of 1 to 64 letters, digits, '.', '_' or '-', not starting "
                                f"with '.', '_' or '-' (it names the folder reports/<name>/), got {excerpt(name)}")
    return name


def _matrix(f, key):
    """A 2-D matrix of real numbers (booleans refused), entries bounded by MATRIX_ENTRY_MAX."""
    value = f.raw(key)
    if isinstance(value, np.ndarray) and value.ndim == 2:     # a problem built in code
        value = value.tolist()
    rows = value if isinstance(value, list) else None
    if not rows or not all(isinstance(r, list) for r in rows) or len({len(r) for r in rows}) != 1 \
            or not rows[0] or len(rows) > 16 or len(rows[0]) > 16:
        raise f.error(key, "expected a matrix of numbers (a list of equal-length rows, at most 16 x 16), got "
                           f"{excerpt(value)}")
    for i, row in enumerate(rows):
        for j, x in enumerate(row):
            if isinstance(x, bool) or not isinstance(x, numbers.Real) or type(x).__name__ == "bool_":
                raise f.error(key, f"expected numbers, got {excerpt(x)} at row {i + 1}, column {j + 1}")
            number = real_number(x)
            if number is None or abs(number) > MATRIX_ENTRY_MAX:
                raise f.error(key, f"expected finite numbers of magnitude <= {MATRIX_ENTRY_MAX:g}, got "
                                   f"{excerpt(x)} at row {i + 1}, column {j + 1}")
    return np.array([[float(x) for x in row] for row in rows], dtype=float)
