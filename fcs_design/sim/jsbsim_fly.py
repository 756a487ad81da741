"""Flying the design in the JSBSim aircraft it was designed for.

A copy of the source aircraft (:func:`fcs_design.sim.jsbsim_source.injected_copy`,
the stock files untouched) carries the exported ``<system>``; its commands are added
at the surface-level injection point, faded in over
:data:`~fcs_design.sim.jsbsim_source.FADE_IN_S` by ``fcs-design/sas-engage``. Each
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
from fcs_design.sim import jsbsim_source as js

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


def run(args, problem, folder):
    """``fly`` on a JSBSim problem: design, install, fly, compare; the exit code."""
    import sys

    from fcs_design.commands import cli
    from fcs_design.commands.fly import _summary
    from fcs_design.design.run import solve_problem
    from fcs_design.errors import InputError
    from fcs_design.io.export import export_files
    from fcs_design.io.outputs import check_output_folder, write_all
    from fcs_design.io.results import solve_record, to_json
    from fcs_design.plotting.fly import condition_figure
    from fcs_design.report.render import gain_schedule, png

    if not problem.loop.ideal:
        raise InputError("flying a JSBSim aircraft supports ideal loops only (its own actuators fly); "
                         "remove the loop section to fly it", file=problem.path, field="loop")
    check_output_folder(folder)
    outcome = solve_problem(problem)
    if not outcome.ready:            # no gains of a failed design are exported or flown (issue 22)
        return cli.not_flown(outcome)
    for line in outcome.analysis.warnings:
        print(line, file=sys.stderr)
    try:
        exports = export_files(gain_schedule(outcome, solve_record(outcome)))
    except ValueError as exc:
        raise InputError(f"cannot export the design: {exc}", file=problem.path, field="design") from None
    dt_s, integrator = campaign.DEFAULT_DT_S, campaign.DEFAULT_INTEGRATOR
    with scratch_dir() as tmp:
        flights, engage = fly_source(problem, outcome, exports["fcs_jsbsim.xml"], tmp, dt_s, integrator)
        files = copy_files(Path(tmp) / "aircraft")
        files = {f"aircraft/{k[len('aircraft/'):]}": v for k, v in files.items()}
    files.update(exports)
    for f in flights:
        for h in f.histories:
            files[f"time_histories/{h.condition}_{h.maneuver}_{'closed' if h.sas else 'open'}.csv"] = \
                campaign.history_csv(h)
    flown = f"{problem.source.source.name} (a copy, SAS at the surfaces, faded in over {js.FADE_IN_S:g} s)"
    for f in flights:
        files[f"figures/fly_{f.name}.png"] = png(condition_figure(f.name, f.histories, flown))
    record = _record(problem, outcome, flights, engage, dt_s, integrator)
    files["fly.json"] = to_json(record)
    write_all(folder, files)
    print(f"flown: {flown}; JSBSim {integrator} at {1.0 / dt_s:g} Hz")
    print("engaging in trim moves the surfaces by at most "
          + ", ".join(f"{n} {math.degrees(v):.2g} deg" for n, v in engage.items()))
    print(_summary(flights))
    failures = [f"{n}: engaging moves a surface by {math.degrees(v):.3g} deg, more than "
                f"{math.degrees(ENGAGE_TOLERANCE_RAD):g}" for n, v in engage.items() if v > ENGAGE_TOLERANCE_RAD]
    failures += [f"{f.name}: the trim flown differs from the one linearised" for f in flights if not f.trim_ok]
    failures += [f"{f.name}: {'augmented' if m.sas else 'open-loop'} {m.mode} "
                 + ", ".join(f"{k} {m.fitted[k]:.4f} against {m.predicted[k]:.4f} ({100 * m.relative_error[k]:+.1f} %, "
                             f"allowed {100 * m.tolerance[k]:g} %)" for k in m.tolerance
                             if abs(m.relative_error[k]) > m.tolerance[k])
                 for f in flights for m in f.modes if not m.within]
    if not outcome.all_level1:
        failures.append("the design is not Level 1 by the independent check")
    for line in failures:
        print(f"fly: {line}", file=sys.stderr)
    verdict = f"JSBSim's {problem.source.source.name} flies as we designed for" if not failures else \
        "JSBSim does NOT reproduce our models (see above)"
    print(f"{verdict}; wrote fly.json, aircraft/, time_histories/, figures/ in {folder}/")
    return cli.EXIT_OK if not failures else cli.EXIT_NOT_LEVEL1


def _record(problem, outcome, flights, engage, dt_s, integrator):
    src = problem.source
    conditions = []
    for f, item in zip(flights, src.conditions):
        t = item.linearisation.trim
        conditions.append({
            "name": f.name,
            "trim": {"alpha_deg": math.degrees(t.alpha_rad), "theta_deg": math.degrees(t.theta_rad),
                     "airspeed_mps": t.airspeed_mps, "dynamic_pressure_pa": t.dynamic_pressure_pa,
                     "density_kgpm3": t.density_kgpm3, "throttle": list(t.throttle),
                     "surfaces_deg": {p: math.degrees(v) for p, v in t.surfaces_rad.items()},
                     "residuals": t.residuals},
            "trim_ok": f.trim_ok,
            "engage_max_surface_motion_deg": math.degrees(engage[f.name]),
            "linearisation_cross_check": item.linearisation.cross_check,
            "augmentation_found": [{"surface": p, "signal": s, "derivative": v}
                                   for p, s, v in item.linearisation.augmentation],
            "modes": [{"mode": m.mode, "loop": "closed" if m.sas else "open", "fitted": m.fitted,
                       "predicted": m.predicted, "relative_error": m.relative_error, "tolerance": m.tolerance,
                       "within": m.within, "fit_rms_residual": m.rms_residual,
                       **({"note": m.note} if m.note else {})} for m in f.modes],
        })
    return {
        "problem": problem.name,
        "design_level1": outcome.all_level1,
        "aircraft": {"jsbsim": src.source.name, "stock": src.source.stock, "removed": list(src.source.remove),
                     "surfaces": src.surfaces, "command_signs": src.signs,
                     "injection": "fcs-design/surface/<property> = own position + sign * fcs-design/inject/<surface>-rad"},
        "simulator": {"dt_s": dt_s, "rate_hz": 1.0 / dt_s, "integrator": integrator, "fade_in_s": js.FADE_IN_S},
        "tolerances": {"trim_deg": math.degrees(campaign.TRIM_TOLERANCE_RAD),
                       "engage_deg": math.degrees(ENGAGE_TOLERANCE_RAD),
                       "open_loop_relative": campaign.OPEN_LOOP_TOLERANCE,
                       "closed_loop_damping_relative": campaign.CLOSED_LOOP_DAMPING_TOLERANCE},
        "conditions": conditions,
    }
