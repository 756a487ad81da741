"""``python -m fcs_design.fly PROBLEM.yaml [--out DIR]``: fly the design in JSBSim.

Designs the problem (as ``solve`` does), exports the SAS, generates the JSBSim
aircraft into ``DIR/aircraft/<name>/``, trims it at every condition, flies an
elevator pulse, an aileron step and a rudder doublet with the SAS off and on,
fits the modes and compares them with our linear models
(:mod:`fcs_design.sim.campaign` states the tolerances).

Writes ``fly.json``, ``fcs_jsbsim.xml`` and the other exports, ``aircraft/``,
``time_histories/*.csv`` and ``figures/fly_<condition>.png``; the default folder is
``reports/<problem name>-fly/``, a sibling of solve's ``reports/<problem name>/`` (each
folder is replaced as a whole by its own command, so neither deletes the other's).

Exit 0 when every trim check passes, every fitted open-loop mode is within 5 % of
our open-loop model and every augmented damping within 10 % of the design's; 1
otherwise; 1 also, with nothing flown and nothing written, when the design is not
ready (not Level 1 by the independent check, margins short, or a surface held on a
limit: no gains of a failed design are exported); 2 on bad input.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from fcs_design.commands import cli

__all__ = ["main", "mode_record"]


def _loop_flown(problem, sas_xml, dt_s):
    """Which loop elements JSBSim flew, and where each is modelled."""
    from fcs_design.io.loop_config import loop_record
    from fcs_design.sim.aircraft_xml import surfaces_record

    surfaces = surfaces_record(problem, sas_xml)
    rec = loop_record(problem.loop)
    exported = any(s["modelled_in"] == "fcs_jsbsim.xml" for s in surfaces.values())
    return {"ideal": problem.loop.ideal, "surfaces": surfaces,
            "washout": rec["washout"], "sensors": rec["sensors"], "delay_s": rec["delay_s"],
            **({"filters": rec["filters"]} if "filters" in rec else {}),
            "filters_modelled_in": "fcs_jsbsim.xml",
            # JSBSim runs <flight_control> after the systems: the exported actuator reads the pilot's command
            # of the previous frame
            "pilot_command_delay_s": dt_s if exported else 0.0}


def _flown_line(loop):
    """The loop elements flown, in one line."""
    def actuator(r):
        if r["ideal"]:
            return "ideal"
        dynamics = (f"{r['bandwidth_radps']:g} rad/s" if "bandwidth_radps" in r else
                    f"{r['natural_frequency_radps']:g} rad/s, zeta {r['damping_ratio']:g}")
        return f"{dynamics} in {r['modelled_in']}"

    groups = {}
    for name, r in loop["surfaces"].items():      # surfaces with the same actuator share a phrase
        groups.setdefault(actuator(r), []).append(name)
    parts = [f"{'/'.join(names)} {what}" for what, names in groups.items()]
    parts += [f"{k} washout {v['time_constant_s']:g} s" for k, v in loop["washout"].items()]
    parts += [f"{k} sensor lag {v['lag_s']:g} s" for k, v in loop["sensors"].items() if v["lag_s"] > 0.0]
    if loop["delay_s"] > 0.0:
        parts.append(f"delay {loop['delay_s']:g} s")
    from fcs_design.io.loop_config import filter_lines

    parts += filter_lines(loop)
    return ", ".join(parts)


def _study_line(study):
    """One line: the largest fitted-mode change against the reference, per integrator and rate."""
    if not study:
        return None
    worst = {}
    for row in study["rows"]:
        key = (row["integrator"], row["rate_hz"])
        worst[key] = max(worst.get(key, 0.0), abs(row["damping_error"]), abs(row["frequency_error"]))
    ref = study["reference"]
    return (f"integration ({study['condition']}, short period and Dutch roll, open and closed loop; largest change of "
            f"zeta or wn against {ref['integrator']} at {ref['rate_hz']:g} Hz): "
            + ", ".join(f"{i} {r:g} Hz {100 * e:.3g} %" for (i, r), e in worst.items()))


def mode_record(m):
    """One fitted mode against its prediction, as fly.json holds it (generated and JSBSim aircraft alike)."""
    return {"mode": m.mode, "loop": "closed" if m.sas else "open", "fitted": m.fitted, "predicted": m.predicted,
            "relative_error": m.relative_error, "tolerance": m.tolerance, "within": m.within,
            "fit_rms_residual": m.rms_residual, **({"note": m.note} if m.note else {})}


def _record(problem, outcome, flights, study, dt_s, integrator, sas_xml=None):
    from fcs_design.sim import campaign

    conditions = []
    for f in flights:
        conditions.append({
            "name": f.name,
            "trim": {("closed_loop" if sas else "open_loop"): {
                "alpha_deg": math.degrees(t.alpha_rad), "elevator_deg": math.degrees(t.elevator_rad),
                "aileron_deg": math.degrees(t.aileron_rad), "rudder_deg": math.degrees(t.rudder_rad),
                "beta_deg": math.degrees(t.beta_rad), "throttle": t.throttle, "thrust_n": t.thrust_n,
                "airspeed_mps": t.airspeed_mps, "dynamic_pressure_pa": t.dynamic_pressure_pa,
                "density_kgpm3": t.density_kgpm3, "gravity_mps2": t.gravity_mps2, "residuals": t.residuals}
                for sas, t in f.trims.items()},
            "trim_predicted": {"alpha_deg": 0.0, "elevator_deg": 0.0},
            "trim_ok": f.trim_ok,
            "modes": [mode_record(m) for m in f.modes],
        })
    return {
        "problem": problem.name,
        "design_level1": outcome.all_level1,
        "loop_flown": _loop_flown(problem, sas_xml, dt_s),
        "simulator": {"dt_s": dt_s, "rate_hz": 1.0 / dt_s, "integrator": integrator,
                      "integration_study": study},
        "tolerances": {"trim_deg": math.degrees(campaign.TRIM_TOLERANCE_RAD),
                       "open_loop_relative": campaign.OPEN_LOOP_TOLERANCE,
                       "closed_loop_damping_relative": campaign.CLOSED_LOOP_DAMPING_TOLERANCE},
        "conditions": conditions,
    }


def _summary(flights):
    lines = [f"{'cond':6s} {'mode':16s} {'loop':6s} {'fitted':>22s} {'predicted':>22s} {'error':>16s} ok"]
    for f in flights:
        for m in f.modes:
            keys = list(m.fitted)
            fmt = lambda d: " ".join(f"{d[k]:.4f}" for k in keys)  # noqa: E731
            err = " ".join(f"{100 * m.relative_error[k]:+.2f}%" for k in keys)
            ok = "-" if not m.tolerance else "yes" if m.within else "NO"
            lines.append(f"{f.name:6s} {m.mode:16s} {'closed' if m.sas else 'open':6s} {fmt(m.fitted):>22s} "
                         f"{fmt(m.predicted):>22s} {err:>16s} {ok}")
    notes = [f"{f.name} {'closed' if m.sas else 'open'} {m.mode}: {m.note}" for f in flights for m in f.modes if m.note]
    return "\n".join(lines + (["(- not graded)"] + notes if notes else []))


def _s(x):
    return "never" if x is None else f"{x:.4f} s"


def _full_stick_rolls(problem, outcome, aircraft_path, dt_s, integrator):
    """The full-stick roll of every condition flown in JSBSim with the SAS on, against the toolkit's
    saturating simulation of it (the authority record of the solve)."""
    from fcs_design.qualities.authority import authority_record, pilot_command_rad
    from fcs_design.qualities.criteria.roll_performance import roll_requirement
    from fcs_design.sim import campaign
    from fcs_design.sim.aircraft_xml import flown_conditions

    authority = getattr(outcome.loop_criteria, "authority", None)
    if not authority or "full_stick_roll" not in authority:
        return ()
    requirement = roll_requirement(problem.flying_qualities)
    bank, level1 = (90.0, None) if requirement is None else (requirement[0], requirement[1][0])
    stick = pilot_command_rad("aileron", problem.loop, pilot=problem.pilot)
    # with no aileron actuator in the loop the toolkit's surface is ideal (no limits), while the
    # generated aircraft's keeps its default travel (sim.aircraft_xml.SURFACES; no rate limit):
    # compared but not graded
    note = None if problem.loop.actuator("aileron") is not None else (
        "the loop has no aileron actuator: the toolkit flies an ideal aileron, the generated aircraft its "
        "default travel (sim.aircraft_xml.SURFACES, no rate limit): shown, not graded")
    rolls = []
    for flown, spec in zip(flown_conditions(problem), problem.conditions):
        roll = authority_record(authority, spec.name).get("full_stick_roll")
        if roll is None:
            continue
        predicted = roll["closed_loop"].get("time_to_bank_s", {}).get(f"{bank:g}")
        rolls.append(campaign.fly_full_stick_roll(aircraft_path, problem.aircraft.name, flown, spec.condition, stick,
                                                  bank, predicted, level1, dt_s, integrator, note))
    return tuple(rolls)


def _roll_record(rolls):
    from fcs_design.sim import campaign

    return {"tolerance_relative": campaign.ROLL_TIME_TOLERANCE,
            "conditions": [{"name": r.name, "bank_deg": r.bank_deg, "stick_deg": math.degrees(r.stick_rad),
                            "predicted_time_to_bank_s": r.predicted_time_s, "jsbsim_time_to_bank_s": r.flown_time_s,
                            "relative_error": r.relative_error, "within": r.within if r.graded else None,
                            **({"note": r.note} if r.note else {}),
                            "level1_time_s": r.level1_time_s,
                            "level1_in_jsbsim": (None if r.level1_time_s is None or r.flown_time_s is None
                                                 else r.flown_time_s <= r.level1_time_s)} for r in rolls]}


def _roll_lines(rolls):
    out = []
    for r in rolls:
        err = "" if r.relative_error is None else f" ({100 * r.relative_error:+.2f} %)"
        level = "" if r.level1_time_s is None else f", Level 1 needs <= {r.level1_time_s:g} s"
        out.append(f"{r.name:6s} full-stick roll to {r.bank_deg:g} deg: JSBSim {_s(r.flown_time_s)}, predicted "
                   f"{_s(r.predicted_time_s)}{err}{level} {('yes' if r.within else 'NO') if r.graded else '-'}")
    notes = sorted({r.note for r in rolls if r.note})
    return out + [f"(- not graded: {n})" for n in notes]


def main(argv=None):
    p = cli.parser("python -m fcs_design.fly",
                   "Fly the designed augmentation in JSBSim and compare the modes with the linear models.",
                   "0 every trim and mode check passes; 1 not, or the design is not Level 1 or not ready (then "
                   "nothing is flown or written); 2 bad input (one line, nothing written); 3 the outputs could not be "
                   "written (the previous set untouched); 130 interrupted. (fly's default folder is "
                   "reports/<name>-fly/, beside solve's.)")
    p.add_argument("--no-study", action="store_true", help="skip the integration-step measurement")
    args = p.parse_args(argv)
    from fcs_design.design.run import solve_problem
    from fcs_design.errors import InputError
    from fcs_design.io.export import export_files
    from fcs_design.io.outputs import write_all
    from fcs_design.io.results import solve_record, to_json
    from fcs_design.report.render import gain_schedule

    problem = cli.load(args)
    if getattr(problem, "source", None) is not None:         # aircraft: {jsbsim: ...}: fly that aircraft
        from fcs_design.commands import fly_jsbsim

        return fly_jsbsim.run(args, problem, cli.output_folder(args, problem) if args.out
                              else Path("reports") / f"{problem.name}-fly")
    if problem.aircraft is None or problem.aircraft.longitudinal_table is None \
            or problem.aircraft.lateral_table is None:
        raise InputError("flying needs an aircraft file with longitudinal and lateral tables",
                         file=problem.path, field="aircraft")
    try:
        import jsbsim  # noqa: F401
    except ImportError:
        print("error: python -m fcs_design.fly needs the jsbsim package (pip install jsbsim)", file=sys.stderr)
        return cli.EXIT_BAD_INPUT
    from fcs_design.sim import campaign
    from fcs_design.sim.aircraft_xml import aircraft_files, flown_conditions

    folder = cli.output_folder(args, problem) if args.out else Path("reports") / f"{problem.name}-fly"
    from fcs_design.io.outputs import check_output_folder

    check_output_folder(folder)                   # refused before any work
    outcome = solve_problem(problem)
    if not outcome.ready:          # what solve would write no gain files for is not exported or flown
        return cli.not_flown(outcome)
    try:
        exports = export_files(gain_schedule(outcome, solve_record(outcome)))
        files = {f"aircraft/{k}": v for k, v in aircraft_files(problem, exports["fcs_jsbsim.xml"]).items()}
    except ValueError as exc:
        raise InputError(f"cannot generate the JSBSim aircraft: {exc}", file=problem.path,
                         field="aircraft") from None
    cli.print_warnings(outcome.analysis.warnings)
    import tempfile

    with tempfile.TemporaryDirectory(prefix="fcs-fly-") as tmp:
        scratch = Path(tmp) / "set"
        write_all(scratch, files)           # fly from a scratch copy; the output folder is written at the end
        aircraft_path = scratch / "aircraft"
        dt_s, integrator = campaign.DEFAULT_DT_S, campaign.DEFAULT_INTEGRATOR
        study = None
        if not args.no_study:
            first, check = outcome.analysis.conditions[0], outcome.checks[0]
            open_flown = campaign.flown_loop(first, {g: 0.0 for g in check.gains}, problem.loop,
                                             problem.flying_qualities)
            study = campaign.integration_study(aircraft_path, problem.aircraft.name, flown_conditions(problem)[0],
                                               first.condition, first.open_loop, check.closed_loop, open_flown)
        flights = campaign.fly_campaign(problem, outcome, aircraft_path, dt_s=dt_s, integrator=integrator)
        rolls = _full_stick_rolls(problem, outcome, aircraft_path, dt_s, integrator)
    files.update(exports)
    for r in rolls:
        files[f"time_histories/{r.name}_full_stick_roll_closed.csv"] = campaign.history_csv(r.history)
    for f in flights:
        for h in f.histories:
            files[f"time_histories/{h.condition}_{h.maneuver}_{'closed' if h.sas else 'open'}.csv"] = \
                campaign.history_csv(h)
    from fcs_design.plotting.fly import condition_figure
    from fcs_design.report.render import png

    record = _record(problem, outcome, flights, study, dt_s, integrator, exports["fcs_jsbsim.xml"])
    record["full_stick_roll"] = _roll_record(rolls)
    flown = _flown_line(record["loop_flown"])
    for f in flights:
        files[f"figures/fly_{f.name}.png"] = png(condition_figure(f.name, f.histories, flown))
    files["fly.json"] = to_json(record)
    write_all(folder, files)
    print(f"flown: {flown}; JSBSim {integrator} at {1.0 / dt_s:g} Hz")
    if _study_line(study):
        print(_study_line(study))
    print(_summary(flights))
    for line in _roll_lines(rolls):
        print(line)
    failures = [f"{f.name}: JSBSim trim differs from ours (alpha 0, elevator 0) by more than "
                f"{math.degrees(campaign.TRIM_TOLERANCE_RAD):g} deg" for f in flights if not f.trim_ok]
    failures += [f"{f.name}: {'augmented' if m.sas else 'open-loop'} {m.mode} "
                 + ", ".join(f"{k} {m.fitted[k]:.4f} against {m.predicted[k]:.4f} ({100 * m.relative_error[k]:+.1f} %, "
                             f"allowed {100 * m.tolerance[k]:g} %)" for k in m.tolerance
                             if abs(m.relative_error[k]) > m.tolerance[k])
                 for f in flights for m in f.modes if not m.within]
    failures += [f"{r.name}: full-stick roll to {r.bank_deg:g} deg in "
                 + ("never" if r.flown_time_s is None else f"{r.flown_time_s:.4f} s")
                 + f" in JSBSim against {_s(r.predicted_time_s)} predicted (allowed "
                 f"{100 * campaign.ROLL_TIME_TOLERANCE:g} %)" for r in rolls if r.graded and not r.within]
    for line in failures:
        print(f"fly: {line}", file=sys.stderr)
    verdict = "JSBSim flies the aircraft we designed for" if not failures else \
        "JSBSim does NOT reproduce our models (see above)"
    print(f"{verdict}; wrote fly.json, aircraft/, time_histories/, figures/ in {folder}/")
    return cli.EXIT_OK if not failures else cli.EXIT_NOT_LEVEL1


if __name__ == "__main__":
    cli.run(main)
