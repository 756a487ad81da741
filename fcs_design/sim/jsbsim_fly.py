"""Flying the design in the JSBSim aircraft it was designed for.

A copy of the source aircraft (:func:`fcs_design.sources.jsbsim_source.injected_copy`,
the stock files untouched) carries the exported ``<system>``; its commands are added
at the surface-level injection point, faded in over
:data:`~fcs_design.sources.jsbsim_source.FADE_IN_S` by ``fcs-design/sas-engage``. Each
condition is trimmed straight and level with the SAS disengaged; for the closed loop
the SAS is then engaged in trimmed flight (the largest surface motion it causes is
recorded, :data:`ENGAGE_TOLERANCE_RAD`), and the elevator pulse, aileron step and
rudder doublet of :data:`fcs_design.sim.flight.MANEUVERS` are flown at the injection
point, as the linear models' inputs are. The fits and the comparison with our models
are :mod:`fcs_design.sim.campaign`'s.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from fcs_design.sim import campaign, flight
from fcs_design.sources import jsbsim_source as js

__all__ = ["ENGAGE_TOLERANCE_RAD", "ENGAGE_SETTLE_S", "fly_source"]

#: Engaging the augmentation in trimmed flight moves no surface by more than this.
ENGAGE_TOLERANCE_RAD = math.radians(0.05)
ENGAGE_SETTLE_S = js.FADE_IN_S + 0.5       # flown after engaging, before the test input

_RECORD = {
    "alpha_rad": ("aero/alpha-rad", 1.0), "beta_rad": ("aero/beta-rad", 1.0),
    "p_radps": ("velocities/p-aero-rad_sec", 1.0), "q_radps": ("velocities/q-aero-rad_sec", 1.0),
    "r_radps": ("velocities/r-aero-rad_sec", 1.0),
    "phi_rad": ("attitude/phi-rad", 1.0), "theta_rad": ("attitude/theta-rad", 1.0),
    "airspeed_mps": ("velocities/vt-fps", js.FT), "altitude_m": ("position/h-sl-ft", js.FT),
    "sas_elevator_rad": (js.SAS_COMMAND["elevator"], 1.0), "sas_aileron_rad": (js.SAS_COMMAND["aileron"], 1.0),
    "sas_rudder_rad": (js.SAS_COMMAND["rudder"], 1.0),
}


def _engage(fdm, sas, surfaces):
    """Engage (or not) in trimmed flight; returns the largest surface motion [rad] over the settle time."""
    from fcs_design.io.export import ENGAGE_PROPERTY

    props = [f"fcs-design/surface/{p}" for ps in surfaces.values() for p in ps]
    before = np.array([fdm[p] for p in props])
    if not sas:
        return 0.0
    fdm[ENGAGE_PROPERTY] = 1.0
    fdm[js.SAS_ENGAGE] = 1.0
    worst = 0.0
    for _ in range(int(round(ENGAGE_SETTLE_S / fdm.get_delta_t()))):
        fdm.run()
        worst = max(worst, float(np.max(np.abs(np.array([fdm[p] for p in props]) - before))))
    return worst


def _fly(fdm, maneuver, condition_name, sas, surfaces):
    """One maneuver from the current (trimmed, engaged or not) state, the input at the injection point."""
    dt = fdm.get_delta_t()
    steps = int(round(maneuver.duration_s / dt))
    record = dict(_RECORD)
    for surface, props in surfaces.items():
        record[f"{surface}_rad"] = (f"fcs-design/surface/{props[0]}", 1.0)
    names = list(record)
    props = [record[n][0] for n in names]
    factors = np.array([record[n][1] for n in names])
    data = np.empty((steps + 1, len(names)))
    time = np.empty(steps + 1)
    u = np.empty(steps + 1)
    prop_in = js.TEST_INPUT[maneuver.surface]
    for k in range(steps + 1):
        time[k] = k * dt
        data[k] = [fdm[p] for p in props]
        u[k] = fdm[prop_in]
        if k == steps:
            break
        fdm[prop_in] = maneuver.value(k * dt + 0.5 * dt)
        fdm.run()
    fdm[prop_in] = 0.0
    columns = {n: data[:, i] * factors[i] for i, n in enumerate(names)}
    return flight.TimeHistory(condition_name, maneuver.name, sas, dt, time, columns, u)


def _as_trim(t, surfaces):
    """The campaign's Trim record from a JSBSimTrim (surfaces: the aircraft's own positions)."""
    first = {s: t.surfaces_rad[props[0]] for s, props in surfaces.items()}
    return flight.Trim(alpha_rad=t.alpha_rad, elevator_rad=first["elevator"], aileron_rad=first["aileron"],
                       rudder_rad=first["rudder"], beta_rad=0.0, throttle=float(t.throttle[0]) if t.throttle else 0.0,
                       thrust_n=float("nan"), airspeed_mps=t.airspeed_mps, dynamic_pressure_pa=t.dynamic_pressure_pa,
                       density_kgpm3=t.density_kgpm3, gravity_mps2=t.gravity_mps2, residuals=t.residuals)


def fly_condition(path, record, spec, imported, open_modal, closed_modal, dt_s, integrator, maneuvers=None,
                  loops=(False, True)):
    """Trim, engage and fly one condition, a fresh executive per flight; returns (ConditionFlight, engage motion)."""
    surfaces = record.surfaces
    maneuvers = maneuvers or tuple(flight.MANEUVERS.values())
    trims, histories, modes, engage = {}, [], [], {}
    for sas in loops:
        predicted = campaign._predicted(closed_modal if sas else open_modal)
        for maneuver in maneuvers:
            fdm = js.open_copy(record.source, path, dt_s, integrator)
            t = js.trim_condition(fdm, spec.condition.altitude_m, spec.condition.mach, surfaces, imported.properties)
            trims[sas] = _as_trim(t, surfaces)
            engage[sas] = max(engage.get(sas, 0.0), _engage(fdm, sas, surfaces))
            history = _fly(fdm, maneuver, spec.name, sas, surfaces)
            histories.append(history)
            for mode, (fitted, rms) in campaign._fit_history(history, maneuver, predicted, None).items():
                modes.append(campaign._compare(mode, sas, fitted, predicted[mode], rms,
                                               campaign._note(closed_modal if sas else open_modal, mode)))
    # the trim flown is the one the models were linearised at
    base = imported.linearisation.trim
    trim_ok = all(abs(t.alpha_rad - base.alpha_rad) <= campaign.TRIM_TOLERANCE_RAD for t in trims.values())
    flown = campaign.ConditionFlight(spec.name, trims, trim_ok, tuple(histories), tuple(modes))
    return flown, engage.get(True, 0.0)


def fly_source(problem, outcome, sas_xml, aircraft_dir, dt_s=campaign.DEFAULT_DT_S,
               integrator=campaign.DEFAULT_INTEGRATOR):
    """Every condition of a solved JSBSim problem flown in the copy written under ``aircraft_dir``.

    Returns ``(flights, engage motions [rad] by condition)``.
    """
    record = problem.source
    path = js.injected_copy(record.source, aircraft_dir, record.signs, system_xml=sas_xml)
    flights, engage = [], {}
    for spec, analysed, check, imported in zip(problem.conditions, outcome.analysis.conditions, outcome.checks,
                                               record.conditions):
        with js.quiet():
            f, moved = fly_condition(path, record, spec, imported, analysed.open_loop, check.closed_loop, dt_s,
                                     integrator)
        flights.append(f)
        engage[spec.name] = moved
    return tuple(flights), engage


def scratch_dir():
    return tempfile.TemporaryDirectory(prefix="fcs-fly-jsbsim-")


def copy_files(aircraft_root):
    """{relative name: text} of the copy written under ``aircraft_root`` (for the output folder)."""
    root = Path(aircraft_root)
    return {f"aircraft/{p.relative_to(root)}": p.read_text() for p in sorted(root.rglob("*.xml"))}
