"""A JSBSim aircraft definition generated from our aircraft file and derivative tables.

The generated aircraft is the aircraft our linear models describe, nothing more:

* **Axes.** JSBSim's body axes are our stability axes: the build-ups give the
  trim lift at α = 0 and no pitching moment there, so JSBSim trims at α = 0,
  δe = 0 (the report's trim, α0 = θ0 = 0, L = W) and body and stability axes
  coincide; the inertias are the aircraft file's, with Ixz as given.
* **Trim lift.** The report's straight and level trim at α0 = 0 needs
  CL = W/(q̄S) at the flown condition. That is a *per-condition* lift term
  ``fcs-design/trim/CL``, chosen by the property ``fcs-design/condition``
  (1 = the problem's first condition, ...), held constant during a flight. It is
  deliberately not a table over Mach and altitude: CL0 ∝ 1/M² would add a
  speed derivative (M ∂CL0/∂M = -2 CL) that cancels the -2 CL of our Czu and
  removes the phugoid. The table's ``Cm0`` column is not used, as our linear
  model does not use it (its trim has δe = 0).
* **Derivatives.** Every derivative the linear model reads, as JSBSim
  ``<table>`` functions of Mach (rows) and geometric altitude ``position/h-sl-meters``
  (columns), per radian; rate derivatives multiply ``aero/ci2vel`` (c̄/2V) or
  ``aero/bi2vel`` (b/2V) and the air-relative rates; Cmα̇ multiplies
  ``aero/alphadot-rad_sec``; Clβ̇, Cnβ̇ exist only if the table gives them (our
  consistent model has none otherwise).
* **Grids.** The tables are ragged (each altitude its own Mach points). The JSBSim
  grid is the union of all Mach points by the table's altitudes, each point filled
  by our own lookup (:meth:`fcs_design.plant.aero_tables.AeroTable.lookup`) with the
  problem's extrapolation policy. Between grid points our lookup is bilinear, so
  JSBSim's bilinear interpolation reproduces it exactly. JSBSim clamps at a
  table's ends, so breakpoints are added beyond the data to cover every condition
  with a margin (:data:`MACH_MARGIN`, :data:`ALTITUDE_MARGIN_M`), filled by our
  extrapolation: C3 (14 km, M 1.4) flies in our linearly extrapolated aircraft.
* **Drag.** CD = CD0 + k (CL_trim + CLα α)² (+ CDδe δe): the polar of the lift our
  model's CDα = 2 k CL CLα comes from; no drag from δe or q unless the table says.
* **Thrust.** An electric engine with a ``direct`` thruster along the body x axis
  through the CG: thrust = throttle × a constant, independent of speed and
  altitude, as our Xu (-2 CD, no thrust derivative) assumes. JSBSim's trim sets
  the throttle.
* **Surfaces.** Pilot commands (``fcs/*-cmd-norm`` plus trim) scaled by each
  surface's limit, plus a test input ``fcs-design/*-input-rad``, plus the SAS
  command switched by ``fcs-design/sas-engage``, through the surface's actuator,
  which is modelled once: where the exported SAS holds it (the loop's actuators,
  :func:`fcs_design.io.export.jsbsim_system`), the pilot's command goes into the
  export's pilot input, the switch drives the export's ``fcs/sas/engage`` and the
  surface is the export's actuator output; elsewhere the aircraft's own actuator
  sums the three, with the loop's lag and limits if the loop has that actuator
  (:func:`loop_surfaces`), ideal with typical fighter limits if not (the design
  assumes ideal surfaces there). Deflections in the tables' own sign sense.

Everything inside is SI; the XML carries JSBSim's unit attributes (M, M2, KG, KG*M2)
and the properties JSBSim computes in its own units (q̄ psf, S ft², b ft).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from fcs_design.io.export import ENGAGE_PROPERTY, pilot_property, position_property, second_order_filter

__all__ = ["MACH_MARGIN", "ALTITUDE_MARGIN_M", "Surface", "SURFACES", "DERIVATIVE_TERMS",
           "UNUSED_COLUMNS", "FlownCondition", "flown_conditions", "table_grid", "aircraft_files",
           "PLANET_FILE", "SAS_ENGAGE", "CONDITION", "TEST_INPUT", "loop_surfaces",
           "exported_paths", "sas_outputs_of", "surfaces_record"]

MACH_MARGIN = 0.05
ALTITUDE_MARGIN_M = 1000.0

SAS_ENGAGE = "fcs-design/sas-engage"
CONDITION = "fcs-design/condition"
TEST_INPUT = {"elevator": "fcs-design/elevator-input-rad", "aileron": "fcs-design/aileron-input-rad",
              "rudder": "fcs-design/rudder-input-rad"}
SURFACE_POSITION = {"elevator": "fcs/elevator-pos-rad", "aileron": "fcs/aileron-pos-rad",
                    "rudder": "fcs/rudder-pos-rad"}
PLANET_FILE = "fcs_design_planet.xml"

_ALPHA, _BETA = "aero/alpha-rad", "aero/beta-rad"
_CI2VEL, _BI2VEL = "aero/ci2vel", "aero/bi2vel"
_P, _Q, _R = "velocities/p-aero-rad_sec", "velocities/q-aero-rad_sec", "velocities/r-aero-rad_sec"
_DU = "fcs-design/du-over-u"
_DE, _DA, _DR = SURFACE_POSITION["elevator"], SURFACE_POSITION["aileron"], SURFACE_POSITION["rudder"]

# derivative column -> (coefficient it adds to, the properties it multiplies)
DERIVATIVE_TERMS = {
    "CL_alpha": ("CL", (_ALPHA,)), "CL_de": ("CL", (_DE,)), "CL_q": ("CL", (_CI2VEL, _Q)),
    "CL_u": ("CL", (_DU,)),
    "CD_de": ("CD", (_DE,)), "CD_u": ("CD", (_DU,)),
    "Cm_alpha": ("Cm", (_ALPHA,)), "Cm_de": ("Cm", (_DE,)), "Cm_q": ("Cm", (_CI2VEL, _Q)),
    "Cm_alphadot": ("Cm", (_CI2VEL, "aero/alphadot-rad_sec")), "Cm_u": ("Cm", (_DU,)),
    "CY_beta": ("CY", (_BETA,)), "CY_da": ("CY", (_DA,)), "CY_dr": ("CY", (_DR,)),
    "CY_p": ("CY", (_BI2VEL, _P)), "CY_r": ("CY", (_BI2VEL, _R)),
    "Cl_beta": ("Cl", (_BETA,)), "Cl_da": ("Cl", (_DA,)), "Cl_dr": ("Cl", (_DR,)),
    "Cl_p": ("Cl", (_BI2VEL, _P)), "Cl_r": ("Cl", (_BI2VEL, _R)),
    "Cl_betadot": ("Cl", (_BI2VEL, "aero/betadot-rad_sec")),
    "Cn_beta": ("Cn", (_BETA,)), "Cn_da": ("Cn", (_DA,)), "Cn_dr": ("Cn", (_DR,)),
    "Cn_p": ("Cn", (_BI2VEL, _P)), "Cn_r": ("Cn", (_BI2VEL, _R)),
    "Cn_betadot": ("Cn", (_BI2VEL, "aero/betadot-rad_sec")),
}
# Columns the linear model does not use, so neither does the generated aircraft.
UNUSED_COLUMNS = {
    "Cm_CL": "the linear model uses Cm_alpha (= Cm_CL CL_alpha row by row)",
    "Cm0": "the report's trim has delta_e = 0 at alpha = 0: no zero-lift moment",
}

_PA_PER_PSF = 47.88025898
_N_PER_LBF = 4.4482216152605
_W_PER_HP = 745.7          # JSBSim's electric engine: HP = watts / 745.7
_FTLBF_S_PER_HP = 550.0    # and the direct thruster's thrust [lbf] = HP * 550 (ft lbf/s per HP)
_THRUST_FACTOR = 2.0       # the engine can give twice the largest trim drag


@dataclass(frozen=True)
class Surface:
    """A control surface: position limit, rate limit and optional first- or second-order actuator.

    ``limit_rad`` also scales the pilot's normalised command (-1..1).
    """

    name: str
    limit_rad: float
    rate_limit_radps: float | None
    lag_time_constant_s: float | None = None
    natural_frequency_radps: float | None = None    # second order ω²/(s² + 2ζω s + ω²)
    damping_ratio: float | None = None


# Typical fighter travel, for surfaces the problem's loop gives no actuator: ideal surfaces
# (no lag and no rate limit), as the design and the toolkit's own responses assume there. The
# travel stays: JSBSim scales the pilot's normalised command by it. (A default rate limit of
# 80 deg/s on an ideal aileron once made JSBSim's full-stick roll of seed_fighter_lqg 6-7 %
# slower than the toolkit's, two different aircraft.)
SURFACES = (
    Surface("elevator", math.radians(25.0), None),
    Surface("aileron", math.radians(20.0), None),
    Surface("rudder", math.radians(30.0), None),
)


def loop_surfaces(loop, defaults=SURFACES):
    """The surfaces of a problem's loop: its actuators' dynamics and limits, defaults elsewhere.

    A limit the loop's actuator does not give keeps the default travel (which also
    scales the pilot's command) and no rate limit.

    >>> from fcs_design.laws.closed_loop import Actuator, LoopElements
    >>> [s.lag_time_constant_s for s in loop_surfaces(LoopElements((Actuator("rudder", 20.0),)))]
    [None, None, 0.05]
    """
    out = []
    for d in defaults:
        a = None if loop is None else loop.actuator(d.name)
        if a is None:
            out.append(d)
            continue
        out.append(Surface(d.name, a.position_limit_rad if a.position_limit_rad is not None else d.limit_rad,
                           a.rate_limit_radps,
                           None if a.bandwidth_radps is None else 1.0 / a.bandwidth_radps,
                           a.natural_frequency_radps, a.damping_ratio))
    return tuple(out)
_PILOT = {"elevator": ("fcs/elevator-cmd-norm", "fcs/pitch-trim-cmd-norm"),
          "aileron": ("fcs/aileron-cmd-norm", "fcs/roll-trim-cmd-norm"),
          "rudder": ("fcs/rudder-cmd-norm", "fcs/yaw-trim-cmd-norm")}
_SAS = {"elevator": "fcs/sas/elevator-cmd-rad", "aileron": "fcs/sas/aileron-cmd-rad",
        "rudder": "fcs/sas/rudder-cmd-rad"}


@dataclass(frozen=True)
class FlownCondition:
    """What the generated aircraft needs of one condition: its trim lift and speed."""

    index: int                 # 1-based value of fcs-design/condition
    name: str
    altitude_m: float
    mach: float
    airspeed_mps: float
    dynamic_pressure_pa: float
    trim_lift_coefficient: float
    trim_drag_coefficient: float


def flown_conditions(problem):
    """One :class:`FlownCondition` per problem condition (W = m g, CL = W/(q̄S))."""
    ac = problem.aircraft
    out = []
    for i, spec in enumerate(problem.conditions, start=1):
        c = spec.condition
        cl = ac.mass_kg * c.gravity_mps2 / (c.dynamic_pressure_pa * ac.wing_area_m2)
        out.append(FlownCondition(i, spec.name, c.altitude_m, c.mach, c.airspeed_mps, c.dynamic_pressure_pa,
                                  cl, ac.drag_cd0 + ac.drag_k * cl * cl))
    return tuple(out)


def _extend(points, lo, hi):
    """Breakpoints plus one beyond each end that lo/hi pass."""
    points = sorted(set(points))
    if lo < points[0]:
        points.insert(0, lo)
    if hi > points[-1]:
        points.append(hi)
    return points


def table_grid(table, conditions):
    """(Mach breakpoints, altitude breakpoints [m]) of one table's JSBSim grid.

    The union of the table's Mach points by its altitudes, extended to cover every
    condition with a margin.
    """
    machs = [float(m) for grid in table.mach for m in grid]
    alts = [1000.0 * h for h in table.altitudes_km]
    mach = _extend(machs, min(c.mach for c in conditions) - MACH_MARGIN,
                   max(c.mach for c in conditions) + MACH_MARGIN)
    alt = _extend(alts, min(c.altitude_m for c in conditions) - ALTITUDE_MARGIN_M,
                  max(c.altitude_m for c in conditions) + ALTITUDE_MARGIN_M)
    return [m for m in mach if m > 0.0], alt


def _sub(parent, tag, text=None, **attributes):
    element = ET.SubElement(parent, tag, attributes)
    if text is not None:
        element.text = text
    return element


def _comment(parent, text):
    while "--" in text:
        text = text.replace("--", "- -")
    parent.append(ET.Comment(" " + text + " "))


def _num(x):
    return repr(float(x))


def _derivative_tables(table, policy, conditions):
    """{column: (mach, alt, values[mach][alt])} filled by our own lookup."""
    fill = "linear" if policy == "error" else policy   # "error" never flies there; fill the grid anyway
    mach, alt = table_grid(table, conditions)
    values = {name: [[0.0] * len(alt) for _ in mach] for name in table.data}
    for j, h in enumerate(alt):
        for i, m in enumerate(mach):
            looked = table.lookup(h, m, fill).values
            for name in table.data:
                values[name][i][j] = looked[name]
    return {name: (mach, alt, v) for name, v in values.items()}


def _table_element(parent, mach, alt, values):
    element = _sub(parent, "table")
    _sub(element, "independentVar", "velocities/mach", lookup="row")
    _sub(element, "independentVar", "position/h-sl-meters", lookup="column")
    lines = [[""] + [_num(h) for h in alt]] + [[_num(m)] + [_num(v) for v in row] for m, row in zip(mach, values)]
    widths = [max(len(line[k]) for line in lines) for k in range(len(lines[0]))]
    data = _sub(element, "tableData")
    pad = "\n" + " " * 10
    data.text = pad + pad.join("  ".join(c.rjust(w) for c, w in zip(line, widths)).rstrip() for line in lines) \
        + "\n" + " " * 8


def _condition_table(parent, conditions, value):
    """A value per condition, chosen by fcs-design/condition (held at the ends)."""
    if len(conditions) == 1:
        _sub(parent, "value", _num(value(conditions[0])))
        return
    element = _sub(parent, "table")
    _sub(element, "independentVar", CONDITION)
    data = _sub(element, "tableData")
    data.text = "\n" + "\n".join(f"          {c.index}  {_num(value(c))}" for c in conditions) + "\n        "


def _check_columns(tables):
    unknown = [name for t in tables for name in t.data
               if name not in DERIVATIVE_TERMS and name not in UNUSED_COLUMNS]
    if unknown:
        raise ValueError(f"no JSBSim term for table column(s) {', '.join(unknown)}: the generated aircraft "
                         f"would not be the aircraft of the linear model")


def _aerodynamics(root, aircraft, problem, conditions):
    aero = _sub(root, "aerodynamics")
    tables = [t for t in (aircraft.longitudinal_table, aircraft.lateral_table) if t is not None]
    _check_columns(tables)
    _comment(aero, "Build-ups from the fcs-design derivative tables, per radian, as the linear model uses them. "
                   "Tables: rows Mach, columns geometric altitude [m]; grid = the union of the tabulated Mach "
                   "points by the tabulated altitudes, extended beyond the data to cover every condition, each "
                   f"point computed by fcs-design's own table lookup (extrapolation: {problem.extrapolation}).")
    f = _sub(aero, "function", name="fcs-design/trim/CL")
    _sub(f, "description", "Trim lift coefficient W/(qbar S) of the selected condition (alpha0 = 0)")
    _condition_table(f, conditions, lambda c: c.trim_lift_coefficient)
    terms = {"CL": ["fcs-design/trim/CL"], "CD": [], "CY": [], "Cl": [], "Cm": [], "Cn": []}
    present = set()
    for table in tables:
        filled = _derivative_tables(table, problem.extrapolation, conditions)
        for name in table.data:
            if name in UNUSED_COLUMNS:
                _comment(aero, f"column {name} not used: {UNUSED_COLUMNS[name]}")
                continue
            f = _sub(aero, "function", name=f"aero/fcs-design/{name}")
            _sub(f, "description", f"{name} per radian from {table.kind} table")
            _table_element(f, *filled[name])
            terms[DERIVATIVE_TERMS[name][0]].append(name)
            present.add(name)
    if present & {"CL_u", "CD_u", "Cm_u"}:
        f = _sub(aero, "function", name=_DU)
        _sub(f, "description", "speed perturbation u/U0 about the selected condition's trim speed")
        difference = _sub(f, "difference")
        ratio = _sub(difference, "quotient")
        _sub(ratio, "property", "velocities/vt-fps")
        _condition_table(ratio, conditions, lambda c: c.airspeed_mps / 0.3048)
        _sub(difference, "value", "1.0")

    def coefficient(name, extra=()):
        f = _sub(aero, "function", name=f"aero/fcs-design/{name}")
        s = _sub(f, "sum")
        for element in extra:
            s.append(element)
        for term in terms[name]:
            if term == "fcs-design/trim/CL":
                _sub(s, "property", term)
                continue
            p = _sub(s, "product")
            _sub(p, "property", f"aero/fcs-design/{term}")
            for prop in DERIVATIVE_TERMS[term][1]:
                _sub(p, "property", prop)
        if len(s) < 2:                 # JSBSim wants two or more arguments to a sum
            _sub(s, "value", "0.0")
        return f

    coefficient("CL")
    # drag polar on the trim lift plus the alpha lift, as CD_alpha = 2 k CL CL_alpha
    polar = ET.Element("sum")
    _sub(polar, "value", _num(aircraft.drag_cd0))
    kp = _sub(polar, "product")
    _sub(kp, "value", _num(aircraft.drag_k))
    pw = _sub(kp, "pow")
    lift = _sub(pw, "sum")
    _sub(lift, "property", "fcs-design/trim/CL")
    if "CL_alpha" in present:
        prod = _sub(lift, "product")
        _sub(prod, "property", "aero/fcs-design/CL_alpha")
        _sub(prod, "property", _ALPHA)
    _sub(pw, "value", "2.0")
    coefficient("CD", (polar,))
    for name in ("CY", "Cl", "Cm", "Cn"):
        coefficient(name)
    forces = {"LIFT": ("CL", "aero/force/fcs-design-lift"), "DRAG": ("CD", "aero/force/fcs-design-drag"),
              "SIDE": ("CY", "aero/force/fcs-design-side")}
    for axis, (coef, fname) in forces.items():
        a = _sub(aero, "axis", name=axis)
        p = _sub(_sub(a, "function", name=fname), "product")
        for prop in ("aero/qbar-psf", "metrics/Sw-sqft", f"aero/fcs-design/{coef}"):
            _sub(p, "property", prop)
    moments = {"ROLL": ("Cl", "metrics/bw-ft"), "PITCH": ("Cm", "metrics/cbarw-ft"), "YAW": ("Cn", "metrics/bw-ft")}
    for axis, (coef, length) in moments.items():
        a = _sub(aero, "axis", name=axis)
        p = _sub(_sub(a, "function", name=f"aero/moment/fcs-design-{axis.lower()}"), "product")
        for prop in ("aero/qbar-psf", "metrics/Sw-sqft", length, f"aero/fcs-design/{coef}"):
            _sub(p, "property", prop)


def _pilot_command(channel, s):
    """The pilot's normalised command plus trim, clipped to -1..1, in rad: ``fcs/<surface>-pilot-rad``."""
    cmd, trim = _PILOT[s.name]
    pilot = _sub(channel, "summer", name=f"{s.name} pilot norm")
    _sub(pilot, "input", cmd)
    _sub(pilot, "input", trim)
    clip = _sub(pilot, "clipto")
    _sub(clip, "min", "-1")
    _sub(clip, "max", "1")
    _sub(pilot, "output", f"fcs/{s.name}-pilot-norm")
    g = _sub(channel, "pure_gain", name=f"{s.name} pilot rad")
    _sub(g, "input", f"fcs/{s.name}-pilot-norm")
    _sub(g, "gain", _num(s.limit_rad))
    _sub(g, "output", f"fcs/{s.name}-pilot-rad")


def _sas_record(channel, s):
    """``fcs/<surface>-sas-rad``: the SAS command as engaged (what the SAS adds)."""
    sas = _sub(channel, "pure_gain", name=f"{s.name} sas switch")
    _sub(sas, "input", _SAS[s.name])
    _sub(sas, "gain", SAS_ENGAGE)
    _sub(sas, "output", f"fcs/{s.name}-sas-rad")


def _own_actuator(channel, s):
    """The aircraft's surface: pilot + SAS + test input through the surface's actuator and limits."""
    total = _sub(channel, "summer", name=f"{s.name} command")
    for prop in (f"fcs/{s.name}-pilot-rad", f"fcs/{s.name}-sas-rad", TEST_INPUT[s.name]):
        _sub(total, "input", prop)
    clip = _sub(total, "clipto")
    _sub(clip, "min", _num(-s.limit_rad))
    _sub(clip, "max", _num(s.limit_rad))
    _sub(total, "output", f"fcs/{s.name}-command-rad")
    source = f"fcs/{s.name}-command-rad"
    if s.natural_frequency_radps is not None:       # JSBSim's actuator lag is first order only
        source = second_order_filter(channel, f"{s.name} actuator dynamics", source, f"fcs/{s.name}-dynamics-rad",
                                     s.natural_frequency_radps, s.damping_ratio)
    act = _sub(channel, "actuator", name=f"{s.name} actuator")
    _sub(act, "input", source)
    if s.lag_time_constant_s:
        _sub(act, "lag", _num(1.0 / s.lag_time_constant_s))
    if s.rate_limit_radps is not None:
        _sub(act, "rate_limit", _num(s.rate_limit_radps))
    clip = _sub(act, "clipto")
    _sub(clip, "min", _num(-s.limit_rad))
    _sub(clip, "max", _num(s.limit_rad))
    _sub(act, "output", SURFACE_POSITION[s.name])


def sas_outputs_of(sas_xml):
    """Every property the SAS file writes."""
    return set() if sas_xml is None else {e.text.strip() for e in ET.fromstring(sas_xml).iter("output")}


def surfaces_record(problem, sas_xml=None, surfaces=None):
    """What each surface of the generated aircraft flies (JSON-ready): its actuator and where it is modelled.

    ``modelled_in`` is ``fcs_jsbsim.xml`` where the exported SAS holds the actuator (the
    pilot's command then reaches it one frame late, see :func:`aircraft_files`), else
    ``aircraft``; ``ideal`` says no lag.
    """
    surfaces = loop_surfaces(problem.loop) if surfaces is None else surfaces
    exported = exported_paths(sas_outputs_of(sas_xml))
    out = {}
    for s in surfaces:
        rec = {"modelled_in": "fcs_jsbsim.xml" if s.name in exported else "aircraft",
               "ideal": s.lag_time_constant_s is None and s.natural_frequency_radps is None}
        if s.lag_time_constant_s is not None:
            rec["bandwidth_radps"] = 1.0 / s.lag_time_constant_s
        if s.natural_frequency_radps is not None:
            rec["natural_frequency_radps"], rec["damping_ratio"] = s.natural_frequency_radps, s.damping_ratio
        rec["position_limit_deg"] = round(math.degrees(s.limit_rad), 9)
        rec["rate_limit_degps"] = None if s.rate_limit_radps is None else round(math.degrees(s.rate_limit_radps), 9)
        out[s.name] = rec
    return out


def sas_declared_of(sas_xml):
    """Every property the SAS file declares (the inputs it expects the aircraft to write, among them)."""
    return set() if sas_xml is None else {e.text.strip() for e in ET.fromstring(sas_xml).findall("property")}


def exported_paths(sas_outputs):
    """Surfaces whose actuator (and limits) the exported SAS file holds: it writes their position."""
    return tuple(s for s in _SAS if position_property(s) in sas_outputs)


def _flight_control(root, surfaces, sas_outputs, sas_declared=frozenset()):
    """The surfaces: each either the aircraft's own actuator or the exported SAS's.

    Where the SAS file holds a surface's actuator, the pilot's command plus the test
    input is written to the export's pilot input and the aircraft's engage switch to
    the export's, and the surface is the export's actuator output: one actuator, flown
    by the pilot with the SAS off and on. JSBSim runs ``<flight_control>`` after the
    systems, so the export reads the pilot's command one frame (dt) late; the SAS's
    own feedback path has no such delay.
    """
    exported = exported_paths(sas_outputs)
    fc = _sub(root, "flight_control", name="fcs-design surfaces")
    _sub(fc, "property", SAS_ENGAGE, value="1")
    _sub(fc, "property", CONDITION, value="1")
    for s in surfaces:
        _sub(fc, "property", TEST_INPUT[s.name], value="0")
        if _SAS[s.name] not in sas_outputs:
            _sub(fc, "property", _SAS[s.name], value="0")
    if any(s.natural_frequency_radps is not None and s.name not in exported for s in surfaces):
        from fcs_design.laws.elements.second_order_actuator import declare_trimming

        declare_trimming(fc)       # the aircraft's own second-order actuator is bypassed while trimming
    if exported:
        ch = _sub(fc, "channel", name="SAS engage")
        g = _sub(ch, "pure_gain", name="SAS engage switch")
        _sub(g, "input", SAS_ENGAGE)
        _sub(g, "gain", "1")
        _sub(g, "output", ENGAGE_PROPERTY)
    for s in surfaces:
        ch = _sub(fc, "channel", name=s.name)
        _pilot_command(ch, s)
        _sas_record(ch, s)
        if s.name not in exported:
            _own_actuator(ch, s)
            if pilot_property(s.name) in sas_declared:
                # a compensator told the pilot's command (LQG/LTR) reads it: the pilot's and the
                # test input, as the aircraft's own actuator flies them (read one frame late)
                _pilot_input(ch, s)
            continue
        _comment(ch, "the exported SAS holds this surface's actuator and limits: the pilot's command goes "
                     "in, the surface is its output")
        _pilot_input(ch, s)
        g = _sub(ch, "pure_gain", name=f"{s.name} position")
        _sub(g, "input", position_property(s.name))
        _sub(g, "gain", "1")
        _sub(g, "output", SURFACE_POSITION[s.name])


def _pilot_input(ch, s):
    """The export's pilot input: the pilot's command plus the test input [rad]."""
    total = _sub(ch, "summer", name=f"{s.name} pilot and test input")
    _sub(total, "input", f"fcs/{s.name}-pilot-rad")
    _sub(total, "input", TEST_INPUT[s.name])
    _sub(total, "output", pilot_property(s.name))


def _propulsion(root, name):
    prop = _sub(root, "propulsion")
    engine = _sub(prop, "engine", file=f"{name}_thrust")
    thruster = _sub(engine, "thruster", file=f"{name}_direct")
    loc = _sub(thruster, "location", unit="M")
    for axis in "xyz":
        _sub(loc, axis, "0.0")
    orient = _sub(thruster, "orient", unit="DEG")
    for axis in ("roll", "pitch", "yaw"):
        _sub(orient, axis, "0.0")


def _location(parent, name=None):
    loc = _sub(parent, "location", unit="M", **({"name": name} if name else {}))
    for axis in "xyz":
        _sub(loc, axis, "0.0")


def _text(element):
    ET.indent(element, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(element, encoding="unicode") + "\n"


def aircraft_files(problem, sas_xml=None, surfaces=None):
    """Every file of the generated aircraft, relative to the aircraft path.

    Parameters
    ----------
    problem : fcs_design.io.problem.Problem
        With an aircraft that has derivative tables.
    sas_xml : str, optional
        Our exported ``fcs_jsbsim.xml`` (see :func:`fcs_design.io.export.jsbsim_system`),
        written to ``<name>/Systems/`` and wired into the surface commands.
    surfaces : tuple of Surface, optional
        Default: the problem loop's actuators (:func:`loop_surfaces`). A surface whose
        actuator the SAS file holds (it writes :func:`position_property`) is that
        actuator's output, and the pilot's command goes through it: each actuator is
        modelled once.

    Returns
    -------
    dict
        {relative path: text}: ``<name>/<name>.xml``, its engine and thruster in
        ``<name>/Engines/``, the SAS in ``<name>/Systems/fcs_jsbsim.xml`` and the
        flat, non-rotating planet of our model in ``<name>/fcs_design_planet.xml``.

    Raises
    ------
    ValueError
        When the aircraft lacks a table or a table has a column with no JSBSim term.
    """
    aircraft = problem.aircraft
    if aircraft is None or aircraft.longitudinal_table is None or aircraft.lateral_table is None:
        raise ValueError("flying needs an aircraft file with both derivative tables")
    name = aircraft.name
    if surfaces is None:
        surfaces = loop_surfaces(problem.loop)
    conditions = flown_conditions(problem)
    sas_outputs = sas_outputs_of(sas_xml)
    root = ET.Element("fdm_config", name=name, version="2.0", release="fcs-design generated")
    header = _sub(root, "fileheader")
    _sub(header, "author", "fcs-design (generated)")
    _sub(header, "description", f"{name}: generated by fcs-design from {aircraft.path} and its tables "
                                f"for problem {problem.name}")
    _sub(header, "note", (__doc__ or "").split("\n\n", 1)[0].strip())
    _comment(root, "Conditions (fcs-design/condition): " + "; ".join(
        f"{c.index} = {c.name} ({c.altitude_m:g} m, M {c.mach:g}, V {c.airspeed_mps:.2f} m/s, "
        f"qbar {c.dynamic_pressure_pa:.1f} Pa, CL trim {c.trim_lift_coefficient:.5f})" for c in conditions))
    metrics = _sub(root, "metrics")
    _sub(metrics, "wingarea", _num(aircraft.wing_area_m2), unit="M2")
    _sub(metrics, "wingspan", _num(aircraft.span_m), unit="M")
    _sub(metrics, "chord", _num(aircraft.mean_chord_m), unit="M")
    for point in ("AERORP", "EYEPOINT", "VRP"):
        _location(metrics, point)
    # JSBSim (1.3.3, measured) reads ixz with negated_crossproduct_inertia="true" as
    # -integral(x z dm) in body axes: an aircraft with Ixz = 800 kg m² given that way rolled
    # into yaw as the linear model with Ixz = -800 does. "false" takes the integral as given
    # (tests/test_physics_mutants.py flies one against the linear model).
    mass = _sub(root, "mass_balance", negated_crossproduct_inertia="false")
    _comment(mass, "Body axes = the linear model's stability axes at trim (alpha0 = 0). Ixz is the "
                   "product of inertia integral(x z dm), given with negated_crossproduct_inertia=false.")
    for tag, value in (("ixx", aircraft.Ix_kgm2), ("iyy", aircraft.Iy_kgm2), ("izz", aircraft.Iz_kgm2),
                       ("ixy", 0.0), ("ixz", aircraft.Ixz_kgm2), ("iyz", 0.0)):
        _sub(mass, tag, _num(value), unit="KG*M2")
    _sub(mass, "emptywt", _num(aircraft.mass_kg), unit="KG")
    _location(mass, "CG")
    _comment(_sub(root, "ground_reactions"), "none: the aircraft is flown in the air only")
    _propulsion(root, name)
    if sas_xml is not None:
        _sub(root, "system", file="fcs_jsbsim")
    _flight_control(root, surfaces, sas_outputs, sas_declared_of(sas_xml))
    _aerodynamics(root, aircraft, problem, conditions)

    max_drag_n = max(c.trim_drag_coefficient * c.dynamic_pressure_pa * aircraft.wing_area_m2 for c in conditions)
    thrust_lbf = _THRUST_FACTOR * max_drag_n / _N_PER_LBF
    engine = ET.Element("electric_engine", name=f"{name}_thrust")
    _comment(engine, f"Constant thrust: throttle x {thrust_lbf * _N_PER_LBF:.1f} N through the direct thruster "
                     f"(twice the largest trim drag), independent of speed and altitude.")
    _sub(engine, "power", _num(thrust_lbf / _FTLBF_S_PER_HP * _W_PER_HP), unit="WATTS")
    thruster = ET.Element("direct", name=f"{name}_direct")
    planet = ET.Element("planet", name="fcs-design flat planet")
    _comment(planet, "The linear model's world: flat (radius 1e9 m, curvature V^2/R below 2e-4 m/s^2), "
                     "non-rotating, constant gravity g = GM/R^2.")
    g = problem.conditions[0].condition.gravity_mps2
    radius_ft = 1.0e9 / 0.3048
    _sub(planet, "semimajor_axis", _num(radius_ft), unit="FT")
    _sub(planet, "semiminor_axis", _num(radius_ft), unit="FT")
    _sub(planet, "rotation_rate", "0.0", unit="RAD/SEC")
    _sub(planet, "GM", _num(g / 0.3048 * radius_ft ** 2), unit="FT3/SEC2")
    _sub(planet, "J2", "0.0")
    files = {f"{name}/{name}.xml": _text(root),
             f"{name}/Engines/{name}_thrust.xml": _text(engine),
             f"{name}/Engines/{name}_direct.xml": _text(thruster),
             f"{name}/{PLANET_FILE}": _text(planet)}
    if sas_xml is not None:
        files[f"{name}/Systems/fcs_jsbsim.xml"] = sas_xml
    return files
