"""``aircraft: {jsbsim: ...}`` in a problem file: the conditions' models from a JSBSim aircraft.

::

    aircraft:
      jsbsim: A4                  # a stock aircraft, or path/to/NAME.xml (relative to the problem file)
      root: null                  # with a path: the JSBSim root holding engine/ and systems/
      remove: [fcs/yaw-damper-final]   # existing augmentation to take out (components by output property)
      properties: {}              # JSBSim properties set before each trim (weight, CG, configuration);
                                  # a condition may add its own: {name: ..., properties: {...}}
      cross_check: auto           # FGLinearization beside our central differences (warning above 2 %);
                                  # auto: except with a piston engine, where FGLinearization takes ~18 s a condition

Each condition (altitude_m, mach) becomes a condition with its own ``state_space``
models, built by :func:`fcs_design.plant.state_space_input.to_canonical` exactly as a
bring-your-own model is (longitudinal states ΔV, α, q, θ along the trim velocity;
lateral β, φ and JSBSim's body p, r, declared ``axes: body`` with the trim α), and
airspeed, density and dynamic pressure JSBSim's own at the trim.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from fcs_design.errors import InputError, excerpt

__all__ = ["AIRCRAFT_KEYS", "JSBSimImport", "parse_aircraft", "import_problem_conditions", "model_blocks"]

AIRCRAFT_KEYS = ("jsbsim", "root", "remove", "properties", "cross_check")


@dataclass(frozen=True)
class JSBSimImport:
    """What a JSBSim problem was built from, for the commands, the report and ``fly``."""

    source: object                 # jsbsim_source.JSBSimSource
    properties: dict
    surfaces: dict                 # surface -> [aerodynamic properties]
    signs: dict                    # property -> sign of the pilot's command
    conditions: tuple              # jsbsim_source.ImportedCondition
    notes: tuple = ()              # lines for the user: augmentation found or removed, cross-check warnings
    cross_check: bool = True


@dataclass(frozen=True)
class _Spec:
    name: str
    root: object
    remove: tuple
    properties: dict = field(default_factory=dict)
    cross_check: object = "auto"
    field_path: str = "aircraft"


def _properties(value, error):
    if not isinstance(value, dict) or not all(isinstance(k, str) and isinstance(v, (int, float))
                                              and not isinstance(v, bool) for k, v in value.items()):
        raise error(f"expected a mapping of JSBSim property to number, got {excerpt(value)}")
    return dict(value)


def parse_aircraft(top):
    """The ``aircraft`` mapping of a problem (``top`` its :class:`~fcs_design.fields.Fields`)."""
    f = top.mapping("aircraft", AIRCRAFT_KEYS)
    name = f.string("jsbsim")
    root = f.string("root", default=None)
    remove = f.raw("remove", default=[])
    if not isinstance(remove, list) or not all(isinstance(r, str) for r in remove):
        raise f.error("remove", f"expected a list of JSBSim properties, got {excerpt(remove)}")
    props = _properties(f.raw("properties", default={}), lambda m: f.error("properties", m))
    cross = f.raw("cross_check", default="auto")
    if not isinstance(cross, bool) and cross != "auto":
        raise f.error("cross_check", f"expected true, false or auto, got {excerpt(cross)}")
    return _Spec(name, root, tuple(remove), dict(props), cross, f.path)


def model_blocks(imported):
    """(longitudinal, lateral) keyword arguments of ``to_canonical`` for one imported condition (SI, rad)."""
    lin = imported.linearisation
    states, A, B, inputs = lin.longitudinal()
    lon = dict(axis="longitudinal", states=states, A=A, B=B, inputs=inputs, speed_unit="m/s", axes="stability")
    states, A, B, inputs = lin.lateral()
    lat = dict(axis="lateral", states=states, A=A, B=B, inputs=inputs, speed_unit="m/s", axes="body",
               trim_alpha_rad=lin.trim.alpha_rad)
    return lon, lat


def import_problem_conditions(spec, conditions, path):
    """ConditionSpecs with JSBSim's models; ``conditions`` are (name, altitude_m, mach, field path, properties).

    A condition's ``properties`` (weight, CG, configuration) are set after the aircraft's.

    Returns ``(condition specs, JSBSimImport)``.

    Raises
    ------
    InputError
        An unknown aircraft, one the injection cannot fly, or a condition that does not trim.
    """
    try:
        import jsbsim  # noqa: F401
    except ImportError:
        raise InputError("a JSBSim aircraft needs the jsbsim package (pip install jsbsim)", file=path,
                         field=f"{spec.field_path}.jsbsim") from None
    from pathlib import Path

    from fcs_design.plant.conditions import ConditionSpec, FlightCondition, UserStateSpace
    from fcs_design.plant.linear_model import n_alpha_constant_speed
    from fcs_design.plant.state_space_input import to_canonical
    from fcs_design.sources import jsbsim_source as js

    base = Path(path).parent
    per_condition = []
    for _, _, _, where, props in conditions:
        own = _properties(props, lambda m, w=where: InputError(m, file=path, field=f"{w}.properties"))
        per_condition.append({**spec.properties, **own})
    try:
        source = js.resolve_source(spec.name, spec.root, base, spec.remove)
        cross = spec.cross_check if spec.cross_check != "auto" else not js.has_piston_engine(source)
        surfaces, signs, imported = js.import_conditions(
            source, [(n, h, m, props) for (n, h, m, _, _), props in zip(conditions, per_condition)], cross=cross)
    except js.SourceError as exc:
        raise InputError(str(exc), file=path, field=f"{spec.field_path}.jsbsim") from None
    except js.TrimError as exc:
        name = str(exc).split("'")[1] if "'" in str(exc) else None
        where = next((w for n, _, _, w, _ in conditions if n == name), spec.field_path)
        raise InputError(str(exc), file=path, field=where) from None
    out = []
    for (cname, altitude, mach, where, _), item in zip(conditions, imported):
        t = item.linearisation.trim
        fc = FlightCondition(name=cname, altitude_m=float(altitude), mach=float(mach), airspeed_mps=t.airspeed_mps,
                             density_kgpm3=t.density_kgpm3, dynamic_pressure_pa=t.dynamic_pressure_pa,
                             temperature_K=t.temperature_K, pressure_Pa=t.pressure_Pa,
                             speed_of_sound_mps=t.speed_of_sound_mps, gravity_mps2=t.gravity_mps2)
        models = {}
        for block in model_blocks(item):
            model = to_canonical(airspeed_mps=t.airspeed_mps, **block)
            n_alpha, basis = None, None
            if model.axis == "longitudinal":
                n_alpha = n_alpha_constant_speed(model.A, model.B[:, 0], t.airspeed_mps, t.gravity_mps2)
                basis = None if n_alpha is None else "constant_speed_zero"
            models[model.axis] = UserStateSpace(model.axis, model, n_alpha, basis)
        out.append(ConditionSpec(name=cname, condition=fc, state_space=models, field_path=where))
    notes = _notes(source, imported)
    if not cross and spec.cross_check == "auto":
        notes += (f"note: {source.name} has a piston engine: the FGLinearization cross-check is skipped (about 18 s "
                  "a condition); set aircraft.cross_check: true to run it",)
    record = JSBSimImport(source, spec.properties, surfaces, signs, tuple(imported), notes, cross)
    return out, record


def _notes(source, imported):
    """Augmentation found (or verified removed) and cross-check disagreements, one line each."""
    lines = []
    found = {}
    for item in imported:
        for prop, signal, value in item.linearisation.augmentation:
            found.setdefault((prop, signal), []).append((item.name, value))
    unit = {"p": "rad per rad/s", "q": "rad per rad/s", "r": "rad per rad/s", "alpha": "rad/rad", "beta": "rad/rad"}
    for (prop, signal), values in found.items():
        lines.append(f"note: {source.name}'s own flight control moves {prop} with {signal} ("
                     + ", ".join(f"{n} {v:.4g}" for n, v in values)
                     + f" {unit[signal]}): existing augmentation, part of the airframe designed for"
                     + ("" if source.remove else "; take it out with aircraft.remove: [its component's output]"))
    if source.remove:
        lines.append(f"note: removed {', '.join(source.remove)} from {source.name}: "
                     + ("verified, no surface moves with p, q, r, alpha or beta" if not found else
                        "other augmentation remains (above)"))
    for item in imported:
        lines += [f"warning: {w}" for w in item.warnings]
    return tuple(lines)


def worst_cross_check(record):
    """The largest relative disagreement with FGLinearization over every condition and axis."""
    values = [c["worst_relative"] for item in record.conditions for c in item.linearisation.cross_check.values()]
    return max(values) if values else float("nan")


def report_paragraph(record):
    """One Markdown paragraph on where the models came from."""
    import math

    src = record.source
    trims = "; ".join(f"{c.name} α {math.degrees(c.linearisation.trim.alpha_rad):.3f}°, V "
                      f"{c.linearisation.trim.airspeed_mps:.2f} m/s, q̄ {c.linearisation.trim.dynamic_pressure_pa:.1f} Pa"
                      for c in record.conditions)
    worst = worst_cross_check(record)
    cross = (f"JSBSim's FGLinearization at the same trims agrees to {worst:.2g} (relative, worst entry that "
             "matters)" if record.cross_check and worst == worst else "FGLinearization cross-check not run")
    notes = " ".join(n.split(": ", 1)[1][0].upper() + n.split(": ", 1)[1][1:] + "." for n in record.notes
                     if n.startswith("note:"))
    return (f"Models from JSBSim's {'stock ' if src.stock else ''}`{src.name}`, trimmed straight and level and "
            f"linearised by central differences at each condition ({trims}); inputs injected at the surfaces "
            f"its aerodynamics reads, after its own gearing (rad of surface); p, r rotated from body to stability "
            f"axes. {cross}. {notes}").strip()
