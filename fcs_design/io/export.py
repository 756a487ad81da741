"""Export of designed gains: JSON, CSV and a JSBSim ``<system>`` file.

The control laws are plain proportional feedback added to the pilot's command,
in the aircraft tables' own surface sign convention, surfaces in rad and rates
in rad/s::

    elevator += K_q q (+ K_alpha α)      pitch damper
    aileron  += K_p p                    roll augmentation
    rudder   += K_r r (+ K_beta β)       yaw damper

Everything here is SI (m, Pa, rad); the JSBSim file alone is written in the
units JSBSim schedules in (q̄ in psf, altitude in ft), converted in
:func:`_psf` and :func:`_ft`.

How the JSBSim file schedules each kind of :class:`GainSchedule`:

``per_condition``  with ``interpolation="qbar"``: ``<scheduled_gain>`` tables
                   over ``aero/qbar-psf``, one breakpoint per condition;
                   conditions at one q̄ with equal gains are merged. With
                   ``interpolation="altitude_mach"``, or when conditions share a
                   q̄ with different gains (which a q̄ table cannot hold): 2-D
                   tables over ``position/h-sl-ft`` (rows) and ``velocities/mach``
                   (columns) computing exactly the schedule of
                   :mod:`fcs_design.design.schedule` (ragged rows allowed; 1-D over
                   one of them when the other has a single breakpoint).
``fixed``          ``<pure_gain>``.
``qbar``           the designed law K = k0 + k1 q̄_ref/q̄ itself, evaluated by an
                   ``<fcs_function>`` (a table would only approximate the 1/q̄
                   curve between conditions), with q̄ held inside the designed
                   range just as tables clamp.

Examples
--------
>>> c1 = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.21, "K_p": 0.05, "K_r": 0.35})
>>> c2 = ScheduledCondition("C2", 8000.0, 0.8, 15940.0, {"K_q": 0.32, "K_p": 0.08, "K_r": 0.41})
>>> s = GainSchedule("seed_fighter", "per_condition", ("K_q", "K_r", "K_p"), (c1, c2), {}, 24190.0)
>>> print(gains_csv(s), end="")
name,altitude_m,mach,dynamic_pressure_pa,K_q,K_r,K_p
C1,5000.0,0.8,24190.0,0.21,0.35,0.05
C2,8000.0,0.8,15940.0,0.32,0.41,0.08
>>> sorted(export_files(s))
['fcs_jsbsim.xml', 'gains.csv', 'gains.json']
"""

from __future__ import annotations

import csv
import io
import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from fcs_design.laws.registry import LAWS, LOOPS, SURFACE_COMMANDS, laws_of_loop

from fcs_design.design.schedule import (SCHEDULES, GainSchedule, ScheduledCondition, _coefficient, _columns,
                                       _law, _qbar_ref, _tables, check_exportable, command_name, prefilter_names,
                                       schedule_function, with_command_gains)

__all__ = [
    "SCHEDULES",
    "CONTROL_LAWS",
    "JSBSIM_OUTPUTS",
    "ENGAGE_PROPERTY",
    "second_order_filter",
    "pilot_property",
    "position_property",
    "SIGN_CONVENTION",
    "UNITS",
    "ScheduledCondition",
    "GainSchedule",
    "ExportAircraft",
    "export_aircraft",
    "gains_json",
    "gains_csv",
    "jsbsim_system",
    "export_files",
    "schedule_function",
    "check_exportable",
]

# The registry itself is the table of control laws: gain -> Law (surface, signal,
# units, the JSBSim property read). Read at call time, so that a law added to the
# registry is exported with no change here.
CONTROL_LAWS = LAWS

# surface -> JSBSIM property written [rad]
JSBSIM_OUTPUTS = SURFACE_COMMANDS

SIGN_CONVENTION = (
    "Surface deflections are positive in the aircraft aerodynamic tables' own sense "
    "(a positive elevator, aileron or rudder deflection produces Cm_de*de, Cl_da*da, "
    "Cn_dr*dr with the tables' signs; for the seed fighter Cm_de, Cl_da and Cn_dr are "
    "all negative). Each law's output is added to the pilot's surface command."
)

UNITS = (
    "SI and radians: surfaces rad; p, q, r rad/s; alpha, beta rad; K_q, K_p, K_r rad "
    "per rad/s (= s); K_alpha, K_beta rad/rad; altitude m (geometric, above sea "
    "level); dynamic pressure Pa."
)



def _channels():
    """loop -> (surface, gains in the order their components are written)."""
    return {loop: (surface, tuple(law.gain for law in laws_of_loop(loop)))
            for loop, (_, surface) in LOOPS.items()}


_PA_PER_PSF = 47.88025898
_M_PER_FT = 0.3048

@dataclass(frozen=True)
class ExportAircraft:
    """What the exported file says about, and reads from, the problem's own aircraft.

    Attributes
    ----------
    sign_convention : str
        The sign-convention comment, written from the problem's own models.
    installation : str or None
        How the commands reach the surfaces (None: the generic "drive no surface by themselves").
    stability_rates : bool
        Feed p and r in stability axes (p cos α + r sin α, r cos α - p sin α, computed from
        JSBSim's body rates): the laws were designed in stability axes for an aircraft whose
        body axes are not (a JSBSim aircraft trims at α0 ≠ 0).
    trim_referenced : bool
        Feed α and β as their change since engagement (:data:`ENGAGE_PROPERTY` from 0 to 1):
        tracked while disengaged, held while engaged, so engaging in trimmed flight steps no surface.
    """

    sign_convention: str
    installation: str | None = None
    stability_rates: bool = False
    trim_referenced: bool = False
    engage_default: float = 1.0    # the declared ENGAGE_PROPERTY when trim_referenced declares it


def export_aircraft(analysis):
    """The :class:`ExportAircraft` of a problem, from its own models (its first condition's).

    ``analysis`` is the :class:`~fcs_design.qualities.analysis.ProblemAnalysis`; a problem
    whose models come from a JSBSim aircraft (``problem.source``) also gets the
    stability-axis rates, the trim-referenced α and β and the installation text.
    """
    problem = analysis.problem
    first = analysis.conditions[0]
    lon, lat = first.open_loop.longitudinal, first.open_loop.lateral
    moments = []
    for model, state, surface, what in ((lon, "q", "elevator", "pitch"), (lat, "p", "aileron", "roll"),
                                        (lat, "r", "rudder", "yaw")):
        if model is not None and surface in model.inputs:
            value = float(model.B[model.states.index(state), model.inputs.index(surface)])
            moments.append(f"{what} acceleration per rad of {surface} {value:+.4g} 1/s^2")
    source = getattr(problem, "source", None)
    if source is not None:
        surfaces = "; ".join(f"{s}: " + ", ".join(f"{p} ({'+' if source.signs[p] > 0 else '-'})" for p in props)
                             for s, props in source.surfaces.items())
        where = (f"Surface deflections are radians at the surfaces {source.source.name}'s aerodynamics reads, "
                 f"after its own gearing, positive as its pilot's positive command moves them ({surfaces}).")
        installation = (f"fcs-design fly installs this file in a copy of {source.source.name}: each command is "
                        f"added at the surface positions its aerodynamics reads (fcs-design/surface/...), faded in "
                        f"over 1 s by fcs-design/sas-engage; installed elsewhere, add them there the same way.")
    else:
        name = problem.aircraft.name if problem.aircraft is not None else problem.name
        where = (f"Surface deflections are positive in {name}'s own model sense (its tables', or its "
                 f"state-space B's).")
        installation = None
    text = (where + f" At {first.name} its models give " + ", ".join(moments)
            + ": a rate damper's gain has the sign that opposes its surface's moment. Each law's output is "
              "added to the pilot's surface command.")
    # α and β from their value at engagement in every export; a JSBSim source is flown engaging in trim
    # (declared 0), the aircraft generated from tables trims at α = β = 0 engaged from the start (declared 1)
    return ExportAircraft(text, installation, stability_rates=source is not None, trim_referenced=True,
                          engage_default=0.0 if source is not None else 1.0)


def _psf(pa):
    return pa / _PA_PER_PSF


def _ft(m):
    return m / _M_PER_FT


def _json_number(x):
    x = float(x)
    return x if math.isfinite(x) else None


def gains_json(schedule):
    """The schedule as JSON text.

    Parameters
    ----------
    schedule : GainSchedule

    Returns
    -------
    str
        ``{"problem", "schedule", "control_laws", "sign_convention", "units",
        "coefficients", "qbar_ref_pa", "conditions"}``; floats are written at
        full precision, so they read back as the same numbers; indented up to
        :data:`fcs_design.io.results.INDENTED_MAX_CONDITIONS` conditions, compact above.

    Raises
    ------
    ValueError
        If the schedule is inconsistent (unknown gain, missing or non-finite value,
        q̄ <= 0, coefficients disagreeing with the conditions' gains).

    Examples
    --------
    >>> c = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.21})
    >>> d = json.loads(gains_json(GainSchedule("demo", "fixed", ("K_q",), (c,), {"K_q": 0.21}, 24190.0)))
    >>> d["control_laws"]["K_q"]["law"], d["coefficients"], d["conditions"][0]["gains"]
    ('elevator += K_q * q', {'K_q': 0.21}, {'K_q': 0.21})
    """
    names = _columns(schedule)
    loop = _loop_fields(schedule.loop)
    if schedule.schedule == "qbar":
        coefficients = {g: list(_coefficient(schedule, g)) for g in names}
    elif schedule.schedule == "fixed":
        coefficients = {g: _coefficient(schedule, g) for g in names}
    else:
        coefficients = {}
    document = {
        "problem": schedule.problem,
        "schedule": schedule.schedule,
        "control_laws": {g: {"surface": LAWS[g].surface, "feedback": LAWS[g].signal,
                             "units": LAWS[g].gain_unit, "law": _law(g)} for g in names},
        "sign_convention": SIGN_CONVENTION,
        "units": UNITS,
        "coefficients": coefficients,
        # JSON has no NaN: a schedule without a reference q̄ writes null
        "qbar_ref_pa": _json_number(schedule.qbar_ref_pa),
        "conditions": [{"name": c.name, "altitude_m": float(c.altitude_m), "mach": float(c.mach),
                        "dynamic_pressure_pa": float(c.dynamic_pressure_pa),
                        "gains": {g: float(c.gains[g]) for g in names}, **_command_fields(schedule, c), **loop,
                        **_compensator_fields(schedule.loop, c.name)} for c in schedule.conditions],
    }
    surfaces = schedule.command_surfaces
    if surfaces:
        from fcs_design.io.pilot_config import pilot_record

        document["command_path"] = {
            "law": "surface command = K_c * pilot's command + the feedback laws' sum, into the actuator",
            "units": "K_c rad of surface command per rad of pilot's command (full stick = full_deflection_deg)",
            "jsbsim": {s: {"input": pilot_property(s), "output": command_property(s)} for s in surfaces},
            "pilot": pilot_record(schedule.pilot)}
        if schedule.prefilter_surfaces:
            document["command_path"]["prefilter"] = (
                "the pilot's command through (lead_s s + 1)/(lag_s s + 1) before K_c, per condition "
                "(JSBSim: a lead_lag_filter whose coefficients are the scheduled time constants)")
    from fcs_design.io.results import to_json

    # results.json's rule, by its own function: indented for people up to its size, compact above
    # (the indenting encoder is pure Python: 2.5 s of 4 s writing the gain files at 3000 conditions)
    return to_json(document)


def _command_fields(schedule, condition):
    """A condition's ``command_gains`` for gains.json (nothing without a command path)."""
    surfaces = schedule.command_surfaces
    if not surfaces:
        return {}
    out = {"command_gains": {s: _finite_gain(schedule.command_gain(condition, s), f"{condition.name}.command_gains.{s}")
                             for s in surfaces}}
    filtered = schedule.prefilter_surfaces
    if filtered:
        out["prefilters"] = {s: {"lead_s": _finite_gain(condition.prefilters[s][0], f"{condition.name}.prefilters.{s}"),
                                 "lag_s": _finite_gain(condition.prefilters[s][1], f"{condition.name}.prefilters.{s}")}
                             for s in filtered}
    return out


def _finite_gain(value, where):
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{where}: expected a finite number, got {value!r}")
    return value


def _loop_fields(elements):
    """The loop elements in the problem file's names, for each condition of gains.json.

    ``washout_time_constant_s`` is the yaw damper's (the issue's name); ``washout``
    holds every loop's, so that the whole loop can be rebuilt.
    """
    if elements is None:
        return {}
    from fcs_design.io.loop_config import loop_record

    rec = loop_record(elements)
    yaw = rec["washout"].get("yaw")
    return {"actuators": rec["actuators"], "washout_time_constant_s": None if yaw is None else yaw["time_constant_s"],
            "washout": rec["washout"], "sensors": rec["sensors"], "delay_s": rec["delay_s"],
            "pade_order": rec["pade_order"], **({"filters": rec["filters"]} if "filters" in rec else {})}


def _compensators(elements):
    return () if elements is None else tuple(getattr(elements, "compensators", ()))


def _compensator_fields(elements, condition):
    """A condition's dynamic compensators (LQG/LTR) for gains.json: its matrices (SI), or nothing."""
    found = _compensators(elements)
    if not found:
        return {}
    out = []
    for c in found:
        rec = c.at(condition).record()
        form = ("x' = A x + B y, u = C x + D y (y: the input laws' measured signals, u: added to "
                "the outputs' surface commands; rad, rad/s)")
        if c.pilot:
            form = ("x' = A x + B y + B_pilot d, u = C x + D y + D_pilot d (y: the input laws' measured signals, "
                    "d: the pilot's commands on pilot_inputs after their command gains, u: added to the outputs' "
                    "surface commands; rad, rad/s)")
        out.append({"axis": rec["axis"], "inputs": rec["inputs"], "outputs": rec["outputs"],
                    **({"pilot_inputs": rec["pilot_inputs"]} if c.pilot else {}),
                    "order": rec["order"], **rec["conditions"][condition], "form": form})
    return {"compensators": out}


def _compensator_columns(elements):
    """(column name, (compensator, matrix index, row, column)) of every compensator entry, for gains.csv."""
    columns = []
    for c in _compensators(elements):
        tag = {"longitudinal": "lon", "lateral": "lat"}.get(c.axis, c.axis)
        n, m, p, d = c.order, len(c.inputs), len(c.outputs), len(c.pilot)
        blocks = (("A", n, n), ("B", n, m), ("C", p, n), ("D", p, m)) + ((("Bp", n, d), ("Dp", p, d)) if d else ())
        for k, (letter, rows, cols) in enumerate(blocks):
            for i in range(rows):
                for j in range(cols):
                    columns.append((f"compensator_{tag}_{letter}{i + 1}{j + 1}", (c, k, i, j)))
    return columns


def gains_csv(schedule):
    """The schedule as CSV text, one row per condition.

    Parameters
    ----------
    schedule : GainSchedule

    Returns
    -------
    str
        Header ``name,altitude_m,mach,dynamic_pressure_pa`` then the gains in the
        order K_q, K_r, K_p, K_alpha, K_beta (those designed); floats in repr, so
        ``float()`` of a cell gives back the exact value.

    Raises
    ------
    ValueError
        If the schedule is inconsistent (see :func:`gains_json`).

    Examples
    --------
    >>> c = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_r": 0.35, "K_q": 0.21, "K_beta": 0.1})
    >>> s = GainSchedule("demo", "per_condition", ("K_q", "K_r", "K_beta"), (c,), {}, 24190.0)
    >>> gains_csv(s).splitlines()[0]
    'name,altitude_m,mach,dynamic_pressure_pa,K_q,K_r,K_beta'
    """
    names = _columns(schedule)
    extra = _compensator_columns(schedule.loop)      # a dynamic compensator's entries, one column each
    merged, commands = with_command_gains(schedule)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(("name", "altitude_m", "mach", "dynamic_pressure_pa") + names + commands
                    + tuple(n for n, _ in extra))
    for c in merged.conditions:
        entries = [c_.at(c.name).matrices()[k][i, j] for _, (c_, k, i, j) in extra]
        writer.writerow([c.name] + [repr(float(v)) for v in
                                    (c.altitude_m, c.mach, c.dynamic_pressure_pa,
                                     *(c.gains[g] for g in names + commands), *entries)])
    return out.getvalue()


def _comment(parent, text):
    # XML comments may not contain "--" nor end in "-"
    text = str(text)
    while "--" in text:
        text = text.replace("--", "- -")
    parent.append(ET.Comment(" " + text + " "))


def _sub(parent, tag, text=None, **attributes):
    element = ET.SubElement(parent, tag, attributes)
    if text is not None:
        element.text = text
    return element


def _xml_number(x):
    return repr(float(x))


def second_order_filter(channel, name, source, output, w, z):
    """A JSBSim ``<second_order_filter>`` w²/(s² + 2ζw s + w²) from ``source`` to ``output``
    (JSBSim's actuator lag is first order only); returns ``output``."""
    from fcs_design.laws.elements.second_order_actuator import second_order_component

    return second_order_component(channel, name, source, output, w, z)


def _table_data(parent, lines, depth):
    """``<tableData>`` of aligned columns, indented for an element ``depth`` levels down."""
    widths = [max(len(line[k]) for line in lines) for k in range(len(lines[0]))]
    pad = "\n" + "  " * (depth + 1)
    parent.text = pad + pad.join("  ".join(cell.rjust(w) for cell, w in zip(line, widths)).rstrip()
                                 for line in lines) + "\n" + "  " * depth


def _scheduled_gain(channel, name, feedback, output, table, gain, source=None):
    component = _sub(channel, "scheduled_gain", name=name)
    _sub(component, "input", source or LAWS[gain].jsbsim_signal)
    element = _sub(component, "table")
    if table.kind == "altitude_mach":
        _sub(element, "independentVar", "position/h-sl-ft", lookup="row")
        _sub(element, "independentVar", "velocities/mach", lookup="column")
        lines = [[""] + [_xml_number(m) for m in table.columns]]
        lines += [[_xml_number(_ft(h))] + [_xml_number(v) for v in row] for h, row in zip(table.rows, table.values[gain])]
    else:
        variable, unit = {"qbar": ("aero/qbar-psf", _psf), "altitude": ("position/h-sl-ft", _ft),
                          "mach": ("velocities/mach", float)}[table.kind]
        _sub(element, "independentVar", variable)
        lines = [[_xml_number(unit(x)), _xml_number(v)] for x, v in zip(table.rows, table.values[gain])]
    _table_data(_sub(element, "tableData"), lines, depth=4)
    _sub(component, "output", output)


def pilot_property(surface):
    """Where the exported actuator reads the pilot's (or autopilot's) command [rad]."""
    return f"fcs/sas/{surface}-pilot-rad"


def command_property(surface):
    """Where the exported command path writes the pilot's command times its command gain [rad]."""
    return f"fcs/sas/{surface}-command-rad"


def position_property(surface):
    """Where the exported actuator writes the surface position [rad]."""
    return f"fcs/sas/{surface}-pos-rad"


# The SAS engage switch of an exported command path: 1 adds the SAS command to the
# pilot's before the actuator, 0 leaves the actuator flying the pilot's command alone.
ENGAGE_PROPERTY = "fcs/sas/engage"


STABILITY_RATES = {"p": "fcs/sas/p-stability-rad_sec", "r": "fcs/sas/r-stability-rad_sec"}
# the angles fed back as their change since engagement: the linear models' α, β, θ and φ are
# perturbations from trim (θ and φ the autopilot examples' outer loops: the attitude held is the
# one at engagement, plus the reference)
_FROM_TRIM = ("alpha", "beta", "theta", "phi")


def _signal(channel, axis, law, aircraft):
    """The property a law reads before its sensor: JSBSim's own, or in stability axes / from trim."""
    if aircraft is None:
        return law.jsbsim_signal
    if aircraft.stability_rates and law.signal in STABILITY_RATES:
        return STABILITY_RATES[law.signal]
    if aircraft.trim_referenced and law.signal in _FROM_TRIM:
        reference = f"fcs/sas/{law.signal}-reference-rad"
        hold = _sub(channel, "switch", name=f"SAS {axis} {law.signal} reference")
        _sub(hold, "default", value=law.jsbsim_signal)       # tracks while disengaged
        test = _sub(hold, "test", logic="AND", value=reference)
        test.text = f"{ENGAGE_PROPERTY} GE 0.5"                 # held while engaged
        _sub(hold, "output", reference)
        change = _sub(channel, "summer", name=f"SAS {axis} {law.signal} from trim")
        _sub(change, "input", law.jsbsim_signal)
        _sub(change, "input", f"-{reference}")
        output = f"fcs/sas/{law.signal}-from-trim-rad"
        _sub(change, "output", output)
        return output
    return law.jsbsim_signal


def _stability_rates(system):
    """A channel computing p and r in stability axes from JSBSim's body rates and α."""
    channel = _sub(system, "channel", name="SAS stability-axis rates")
    for name, (first, second, sign) in {"p": ("p", "r", ""), "r": ("r", "p", "-")}.items():
        component = _sub(channel, "fcs_function", name=f"SAS stability-axis {name}")
        total = _sub(_sub(component, "function"), "sum")
        a = _sub(total, "product")
        _sub(a, "property", f"velocities/{first}-aero-rad_sec")
        _sub(_sub(a, "cos"), "property", "aero/alpha-rad")
        b = _sub(total, "product")
        if sign:
            _sub(b, "value", "-1")
        _sub(b, "property", f"velocities/{second}-aero-rad_sec")
        _sub(_sub(b, "sin"), "property", "aero/alpha-rad")
        _sub(component, "output", STABILITY_RATES[name])


def _measurement(channel, axis, gain, elements, aircraft=None):
    """The property a law's gain reads: the signal after every element of its measurement path.

    Each element writes its own JSBSim components (:meth:`~fcs_design.laws.elements.
    MeasurementElement.jsbsim`): a sensor lag a ``<lag_filter>`` c1/(s + c1), a washout a
    ``<washout_filter>`` s/(s + c1), a lead-lag a ``<lead_lag_filter>``, a notch a
    ``<second_order_filter>``, each the transfer function of its own state space.
    """
    law = LAWS[gain]
    source = _signal(channel, axis, law, aircraft)
    if elements is None:
        return source
    used = {c.findtext("output") for c in channel}
    for element in elements.measurement_path(gain):
        source = element.jsbsim(channel, source, axis, None)
        if source in used:           # the same kind twice on one path: its output renamed
            output = channel[-1].find("output")
            k = 2
            while f"{source}-{k}" in used:
                k += 1
            source = output.text = f"{source}-{k}"
        used.add(source)
    return source


# A declared property of value 1: the input of the scheduled gains that write the prefilter's
# scheduled time constants (a scheduled_gain's output is its input times its table).
UNIT_PROPERTY = "fcs/sas/unit"


def _prefilter(system, channel, axis, surface, schedule, table, merged):
    """The pilot's command through its prefilter (T_lead s + 1)/(T_lag s + 1): a ``<lead_lag_filter>``
    (c1 = T_lead, c2 = 1, c3 = T_lag, c4 = 1) whose c1 and c3 are the scheduled time constants'
    properties (JSBSim reads a filter coefficient given as a property at every frame), bypassed
    while trimming as the second-order actuator is (its gain at zero frequency is 1: the trim is
    exact). Returns the filtered command's property, or the pilot's without a prefilter."""
    if surface not in schedule.prefilter_surfaces:
        return pilot_property(surface)
    from fcs_design.laws.elements.second_order_actuator import TRIMMING_PROPERTY, declare_trimming

    properties = []
    for name, what in zip(prefilter_names(surface), ("lead", "lag")):
        prop = f"fcs/sas/{surface}-prefilter-{what}-s"
        if table is not None:
            if UNIT_PROPERTY not in [p.text for p in system.findall("property")]:
                unit = ET.Element("property", value="1")
                unit.text = UNIT_PROPERTY
                system.insert(len(system.findall("property")), unit)
            _scheduled_gain(channel, f"SAS {axis} {surface} prefilter T_{what}", None, prop, table, name, UNIT_PROPERTY)
        else:
            declared = ET.Element("property", value=_xml_number(float(merged.conditions[0].gains[name])))
            declared.text = prop
            system.insert(len(system.findall("property")), declared)
        properties.append(prop)
    declare_trimming(system)
    filtered = f"fcs/sas/{surface}-prefilter-filtered-rad"
    component = _sub(channel, "lead_lag_filter", name=f"SAS {axis} {surface} prefilter")
    _sub(component, "input", pilot_property(surface))
    for tag, value in zip(("c1", "c2", "c3", "c4"), (properties[0], "1", properties[1], "1")):
        _sub(component, tag, value)
    _sub(component, "output", filtered)
    output = f"fcs/sas/{surface}-prefiltered-rad"
    bypass = _sub(channel, "switch", name=f"SAS {axis} {surface} prefilter bypass while trimming")
    _sub(bypass, "default", value=pilot_property(surface))
    _sub(bypass, "test", f"{TRIMMING_PROPERTY} EQ 0", logic="AND", value=filtered)
    _sub(bypass, "output", output)
    return output


def _command_gain(system, channel, axis, surface, schedule, table, merged):
    """The pilot's command path: the pilot's command [rad] (through its prefilter, if any) times the
    scheduled command gain K_c.

    Scheduled as the feedback gains are (the same table, or a constant for a fixed or
    qbar schedule, whose command gain is one constant), written to :func:`command_property`."""
    name = command_name(surface)
    component_name = f"SAS {axis} {surface} command gain"
    source = _prefilter(system, channel, axis, surface, schedule, table, merged)
    if table is not None:
        _scheduled_gain(channel, component_name, None, command_property(surface), table, name, source)
    else:
        component = _sub(channel, "pure_gain", name=component_name)
        _sub(component, "input", source)
        _sub(component, "gain", _xml_number(float(merged.conditions[0].gains[name])))
        _sub(component, "output", command_property(surface))
    if pilot_property(surface) not in [p.text for p in system.findall("property")]:
        declared = ET.Element("property", value="0")
        declared.text = pilot_property(surface)
        system.insert(len(system.findall("property")), declared)
    return command_property(surface)


def _actuator(system, channel, axis, surface, elements, pilot_source=None):
    """The command path: pilot + engaged SAS command, transport delay, actuator with its limits.

    The SAS command is multiplied by :data:`ENGAGE_PROPERTY` (declared 1) before it
    joins the pilot's: the only place a switch can sit once the actuator is ours, so
    that with the SAS off the pilot still flies through the same actuator.

    Each element of the command path writes itself: a first-order actuator is JSBSim's
    ``<actuator>`` with ``<lag>`` ωa (ωa/(s + ωa)), ``<rate_limit>`` and ``<clipto>``; a
    second-order one is a ``<second_order_filter>`` ω²/(s² + 2ζω s + ω²) followed by an
    ``<actuator>`` holding the limits (JSBSim's actuator has a first-order lag only). The
    delay is the actuator's ``<delay type="time">`` (JSBSim rounds it to whole frames).
    """
    if elements is None:
        return
    actuator, delay = elements.actuator(surface), elements.delay
    if actuator is None and delay is None:
        return
    # declared, so that the file loads with nothing connected to it; the aircraft's FCS sets it
    if pilot_property(surface) not in [p.text for p in system.findall("property")]:
        declared = ET.Element("property", value="0")
        declared.text = pilot_property(surface)
        system.insert(len(system.findall("property")), declared)
    if ENGAGE_PROPERTY not in [p.text for p in system.findall("property")]:
        engage = ET.Element("property", value="1")
        engage.text = ENGAGE_PROPERTY
        system.insert(len(system.findall("property")), engage)
    if actuator is not None and actuator.kind == "second_order_actuator":
        from fcs_design.laws.elements.second_order_actuator import declare_trimming

        declare_trimming(system)
    switch = _sub(channel, "pure_gain", name=f"SAS {axis} {surface} engage")
    _sub(switch, "input", JSBSIM_OUTPUTS[surface])
    _sub(switch, "gain", ENGAGE_PROPERTY)
    engaged = f"fcs/sas/{surface}-engaged-rad"
    _sub(switch, "output", engaged)
    demand = _sub(channel, "summer", name=f"SAS {axis} {surface} demand")
    _sub(demand, "input", pilot_source or pilot_property(surface))
    _sub(demand, "input", engaged)
    source = f"fcs/sas/{surface}-demand-rad"
    _sub(demand, "output", source)
    if actuator is not None:
        source = actuator.jsbsim_dynamics(channel, axis, source)
    component = _sub(channel, "actuator", name=f"SAS {axis} {surface} actuator")
    _sub(component, "input", source)
    for element in (delay, actuator):
        if element is not None:
            element.jsbsim_actuator(component)
    _sub(component, "output", position_property(surface))


def jsbsim_system(schedule):
    """The schedule as a JSBSim ``<system>`` file.

    One ``<channel>`` per axis with a designed gain. Each feedback is a component
    reading the JSBSim property its law names (``Law.jsbsim_signal``); a channel with two
    feedbacks sums them. The commands are written in rad to
    :data:`JSBSIM_OUTPUTS` and wired to nothing: the aircraft's own FCS must add
    them to its surface commands, converting sign and units if it uses others.

    Parameters
    ----------
    schedule : GainSchedule

    Returns
    -------
    str
        XML text, to be referenced as ``<system file="..."/>``.

    Raises
    ------
    ValueError
        If the schedule is inconsistent (see :func:`gains_json`), or if two
        conditions share a q̄ with different gains and do not form a full
        altitude x Mach grid.

    Examples
    --------
    >>> c1 = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.21})
    >>> c2 = ScheduledCondition("C2", 8000.0, 0.8, 15940.0, {"K_q": 0.32})
    >>> root = ET.fromstring(jsbsim_system(GainSchedule("demo", "per_condition", ("K_q",), (c1, c2), {}, 1.0)))
    >>> root.find("channel/scheduled_gain/table/independentVar").text
    'aero/qbar-psf'
    >>> [round(float(x), 3) for x in root.find("channel/scheduled_gain/table/tableData").text.split()]
    [332.914, 0.32, 505.219, 0.21]
    """
    names = _columns(schedule)
    kind = schedule.schedule
    merged, commands = with_command_gains(schedule)
    table = _tables(merged, names + commands) if kind == "per_condition" else None
    if table is not None and len(table.rows) == 1:
        table = None           # one breakpoint: a constant gain says the same, plainly
    qbar = [float(c.dynamic_pressure_pa) for c in schedule.conditions]

    system = ET.Element("system", name=f"fcs-design SAS: {schedule.problem}")
    _comment(system, f"Stability augmentation exported by fcs-design from problem {schedule.problem!r}, "
                     f"{kind} gain schedule.")
    by_channel = [g for _, gains in _channels().values() for g in gains if g in names]
    _comment(system, "Laws, added to the pilot's command: "
                     + "; ".join(f"{_law(g)} [{LAWS[g].gain_unit}]" for g in by_channel) + ".")
    aircraft = schedule.aircraft
    _comment(system, SIGN_CONVENTION if aircraft is None else aircraft.sign_convention)
    installation = ("These outputs drive no surface by themselves: add them to the aircraft's surface commands "
                    "(converting to its sign convention and to normalised units if its FCS works in -1..1)."
                    if aircraft is None or aircraft.installation is None else aircraft.installation)
    _comment(system, "Units: commands written in rad to " + ", ".join(
        JSBSIM_OUTPUTS[s] for s, gains in _channels().values() if set(gains) & set(names))
        + "; rates read in rad/s, angles in rad. " + installation)
    if aircraft is not None and aircraft.trim_referenced and {f"K_{a}" for a in _FROM_TRIM} & set(names):
        declared_engage = _xml_number(aircraft.engage_default)
        _comment(system, f"alpha and beta are fed back as their change since engagement: {ENGAGE_PROPERTY} from 0 "
                         f"to 1 in trimmed flight latches their reference (tracked while it is 0, held while it is "
                         f"1). Declared {declared_engage} here"
                         + (": left at 1 from the start, the reference stays 0 and alpha and beta are fed back "
                            "absolutely, as for an aircraft that trims at alpha = beta = 0."
                            if aircraft.engage_default else "."))
        if {"K_theta", "K_phi"} & set(names):
            _comment(system, "theta and phi (the outer loops) likewise: the attitude held is the one at engagement "
                             "(a reference attitude, theta_c or phi_c, is not exported).")
        engage = ET.Element("property", value=declared_engage)
        engage.text = ENGAGE_PROPERTY
        system.insert(0, engage)
        for signal in _FROM_TRIM:
            if f"K_{signal}" in names:
                declared = ET.Element("property", value="0")
                declared.text = f"fcs/sas/{signal}-reference-rad"
                system.insert(1, declared)
    if aircraft is not None and aircraft.stability_rates and {"K_p", "K_r"} & set(names):
        _stability_rates(system)
    if kind == "per_condition" and table is not None and table.kind != "qbar":
        why = (f"Conditions {table.shared} share one dynamic pressure with different gains, so the gains are "
               if table.shared else "The gains are ")
        _comment(system, why + "scheduled on altitude (position/h-sl-ft, geometric above sea level) and "
                 "Mach (velocities/mach): along each design altitude linear in Mach between that altitude's "
                 "own design points and held beyond them, linear in altitude between two design altitudes "
                 "(fcs_design.design.schedule). A row's values at Mach numbers it has no design point at are "
                 "filled by that same interpolation, so the table's bilinear interpolation computes exactly "
                 "this schedule. JSBSim clamps tables at their ends: beyond the first or last breakpoint in "
                 "either direction the edge gain is held, never extrapolated.")
        _comment(system, "Grid: altitudes " + ", ".join(f"{h:g} m = {_ft(h):.6g} ft" for h in
                                                        (table.schedule.altitudes_m))
                 + "; Mach " + ", ".join(f"{m:g}" for m in table.schedule.grid()[1])
                 + "; conditions " + ", ".join(table.labels) + ".")
    elif table is not None:
        _comment(system, "Gains tabulated over aero/qbar-psf (1 psf = 47.88025898 Pa), one breakpoint "
                         "per condition, interpolated linearly. JSBSim clamps tables at their ends: below "
                         "the first or above the last breakpoint the end gain is held, never "
                         "extrapolated.")
        if table.split:
            _comment(system, f"Conditions {table.split} (and any others so close) are within 1e-6 in dynamic "
                             "pressure with different gains: each keeps its own breakpoint, as an altitude x Mach "
                             "table of these scattered conditions would need a row and a column per condition.")
        _comment(system, "Breakpoints, by condition: " + "; ".join(
            f"{label} {q:.6g} Pa = {_psf(q):.6g} psf" for label, q in zip(table.labels, table.rows)))
    elif kind == "qbar":
        lo, hi = min(qbar), max(qbar)
        _comment(system, f"Gains K = k0 + k1*qref/qbar with qref = {_qbar_ref(schedule):.6g} Pa, evaluated "
                         f"exactly by fcs_function (a table would only approximate the 1/qbar curve between "
                         f"conditions). qbar is held inside the designed range [{lo:.6g}, {hi:.6g}] Pa = "
                         f"[{_psf(lo):.6g}, {_psf(hi):.6g}] psf: beyond it the gains are clamped like a "
                         f"table's, never extrapolated (and stay finite at qbar = 0).")
    else:
        _comment(system, "Constant gains: the same at every flight condition.")

    compensators = _compensators(schedule.loop)
    compensated = {s: f"fcs/sas/{s}-compensator-rad" for c in compensators for s in c.outputs}
    measured = {}
    for axis, (surface, gains) in _channels().items():
        present = [g for g in gains if g in names]
        if not present:
            continue
        channel = _sub(system, "channel", name=f"SAS {axis}")
        outputs = [compensated[surface]] if surface in compensated else []
        for g in present:
            feedback = LAWS[g].signal
            source = measured[g] = _measurement(channel, axis, g, schedule.loop, schedule.aircraft)
            name = f"SAS {axis} {feedback} feedback"
            output = (JSBSIM_OUTPUTS[surface] if len(present) == 1 and not outputs
                      else f"fcs/sas/{surface}-{feedback}-rad")
            outputs.append(output)
            if table is not None:
                _scheduled_gain(channel, name, feedback, output, table, g, source)
            elif kind == "qbar":
                k0, k1 = _coefficient(schedule, g)
                gain_property = f"fcs/sas/gain-{g[2:].lower()}"
                function_component = _sub(channel, "fcs_function", name=f"SAS {axis} {feedback} gain")
                s = _sub(_sub(function_component, "function"), "sum")
                _sub(s, "value", _xml_number(k0))
                p = _sub(s, "product")
                _sub(p, "value", _xml_number(k1))
                quotient = _sub(p, "quotient")
                _sub(quotient, "value", _xml_number(_psf(_qbar_ref(schedule))))
                held = _sub(quotient, "max")
                _sub(held, "value", _xml_number(_psf(min(qbar))))
                upper = _sub(held, "min")
                _sub(upper, "value", _xml_number(_psf(max(qbar))))
                _sub(upper, "property", "aero/qbar-psf")
                _sub(function_component, "output", gain_property)
                component = _sub(channel, "pure_gain", name=name)
                _sub(component, "input", source)
                _sub(component, "gain", gain_property)
                _sub(component, "output", output)
            else:
                value = (_coefficient(schedule, g) if kind == "fixed"
                         else float(schedule.conditions[0].gains[g]))
                component = _sub(channel, "pure_gain", name=name)
                _sub(component, "input", source)
                _sub(component, "gain", _xml_number(value))
                _sub(component, "output", output)
        if len(outputs) > 1:
            summer = _sub(channel, "summer", name=f"SAS {axis} command")
            for output in outputs:
                _sub(summer, "input", output)
            _sub(summer, "output", JSBSIM_OUTPUTS[surface])
        pilot_source = None
        if surface in schedule.command_surfaces:
            pilot_source = _command_gain(system, channel, axis, surface, schedule, table, merged)
        _actuator(system, channel, axis, surface, schedule.loop, pilot_source)
    for c in compensators:
        _compensator(system, c, measured, compensated, schedule, _compensator_pilot(system, c, schedule))

    ET.indent(system, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(system, encoding="unicode") + "\n"


def _compensator_pilot(system, compensator, schedule):
    """surface -> the property of the pilot's command a compensator reads, as the command path uses it:
    the command gain's output (after the prefilter, times K_c) where the surface has a command path,
    else the pilot's command itself (declared, for the aircraft's FCS to write). The linear models'
    command is a perturbation from trim: on an aircraft trimmed with the surface deflected, the
    compensator must read the stick's change from trim (fly's generated aircraft trims at zero)."""
    out = {}
    for surface in compensator.pilot:
        if surface in schedule.command_surfaces:
            out[surface] = command_property(surface)
            continue
        out[surface] = pilot_property(surface)
        if pilot_property(surface) not in [p.text for p in system.findall("property")]:
            declared = ET.Element("property", value="0")
            declared.text = pilot_property(surface)
            system.insert(len(system.findall("property")), declared)
    return out


def _compensator(system, compensator, measured, outputs, schedule, pilot=None):
    """A dynamic compensator's channel (:meth:`~fcs_design.laws.elements.state_space.StateSpace.jsbsim`).

    It runs after the laws' channels, which compute the measured signals it reads; their
    summers add its output of the previous frame (one frame of delay, 1 ms at fly's 1 kHz).
    Each coefficient is a constant where it is the same at every condition, else a table
    over aero/qbar-psf like the laws' gains (exact at the design points, linear between
    them; a state space's entries interpolated are not a designed compensator between the
    points, and the check grades the points only).
    """
    order = [c.name for c in schedule.conditions]
    qbar = {c.name: float(c.dynamic_pressure_pa) for c in schedule.conditions}
    names = compensator.conditions
    by_qbar = sorted(range(len(names)), key=lambda i: qbar[names[i]])

    def coefficient(channel, name, source, values, output):
        if len(set(values)) == 1:
            component = _sub(channel, "pure_gain", name=name)
            _sub(component, "input", source)
            _sub(component, "gain", _xml_number(values[0]))
        else:
            rows = [(qbar[names[i]], values[i]) for i in by_qbar]
            if any(a[0] == b[0] and a[1] != b[1] for a, b in zip(rows, rows[1:])):
                raise ValueError("a dynamic compensator is scheduled over aero/qbar-psf only: two conditions "
                                 "share a dynamic pressure with different matrices")
            component = _sub(channel, "scheduled_gain", name=name)
            _sub(component, "input", source)
            table = _sub(component, "table")
            _sub(table, "independentVar", "aero/qbar-psf")
            _table_data(_sub(table, "tableData"), [[_xml_number(_psf(q)), _xml_number(v)] for q, v in rows],
                        depth=4)
        _sub(component, "output", output)

    if set(names) != set(order):
        raise ValueError(f"the {compensator.axis} compensator's conditions {list(names)} are not the schedule's")
    channel = _sub(system, "channel", name=f"SAS {compensator.axis} compensator")
    _comment(channel, f"{compensator.describe()}: x' = A x + B y, u = C x + D y, realised per state by a "
                      "summer of gained signals feeding an integrator (JSBSim has no state-space component).")
    if compensator.pilot:
        _comment(channel, "The pilot's commands (" + ", ".join(f"{s}: {p}" for s, p in (pilot or {}).items())
                 + ") feed its states: the estimator's known input, so that it does not take the pilot's "
                   "command for a disturbance to reject.")
    compensator.jsbsim(channel, {g: measured[g] for g in compensator.inputs},
                       {s: outputs[s] for s in compensator.outputs}, coefficient, pilot)


def export_files(schedule):
    """Every export file, rendered in memory.

    Parameters
    ----------
    schedule : GainSchedule

    Returns
    -------
    dict
        ``{"gains.json": str, "gains.csv": str, "fcs_jsbsim.xml": str}``.

    Raises
    ------
    ValueError
        As :func:`gains_json` and :func:`jsbsim_system`; nothing is returned
        unless every file can be written.

    Examples
    --------
    >>> c = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.21, "K_p": 0.0, "K_r": 0.35})
    >>> files = export_files(GainSchedule("demo", "per_condition", ("K_q", "K_p", "K_r"), (c,), {}, 24190.0))
    >>> list(files)
    ['gains.json', 'gains.csv', 'fcs_jsbsim.xml']
    """
    return {"gains.json": gains_json(schedule), "gains.csv": gains_csv(schedule),
            "fcs_jsbsim.xml": jsbsim_system(schedule)}
