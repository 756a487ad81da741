"""``fly`` on a problem whose aircraft is a JSBSim one: design, install in a copy, fly, compare.

The flying is :mod:`fcs_design.sim.jsbsim_fly`'s; this is the command around it.
"""

from __future__ import annotations

import math
from pathlib import Path

from fcs_design.commands.fly import mode_record
from fcs_design.sim import campaign
from fcs_design.sim.jsbsim_fly import ENGAGE_TOLERANCE_RAD, copy_files, fly_source, scratch_dir
from fcs_design.sources import jsbsim_source as js

__all__ = ["run"]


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
    cli.print_warnings(outcome.analysis.warnings)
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
            "modes": [mode_record(m) for m in f.modes],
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
