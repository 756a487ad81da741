"""``python -m fcs_design.solve PROBLEM.yaml [--out DIR] [--no-report]``: design the dampers.

Exit 0 when every condition is Level 1 by the independent eigenvalue check and every
loop has >= 6 dB / 45 deg of stability margin, 1 when not (results and report are still
written, gain files are not), 2 on bad input, 3 when the outputs cannot be written, 130
when interrupted.
"""

from __future__ import annotations

from fcs_design.commands import cli

__all__ = ["main"]

EXIT_CODES = ("0 every condition Level 1 by the independent eigenvalue check and >= 6 dB / 45 deg of "
              "stability margin on every loop; 1 not (results.json and the report say why; no gain files); 2 bad input (one line, nothing written); 3 the outputs could "
              "not be written (the previous set untouched); 130 interrupted.")


def main(argv=None):
    p = cli.parser("python -m fcs_design.solve",
                   "Design pitch damper, yaw damper and roll augmentation for every condition at once.",
                   EXIT_CODES)
    p.add_argument("--no-report", action="store_true", help="write no report.md and no figures")
    args = p.parse_args(argv)
    import time

    t0 = time.perf_counter()
    from fcs_design.io.outputs import write_all
    from fcs_design.report.render import solve_files
    from fcs_design import forked
    from fcs_design.io.results import analysis_record, format_table, solve_record
    from fcs_design.design.precheck import check_before_design
    from fcs_design.design.run import solve_problem
    from fcs_design.qualities.analysis import analyze_problem

    problem = cli.load(args)
    folder = cli.output_folder(args, problem)     # refused before any work or printing
    analysis = analyze_problem(problem)
    check_before_design(analysis)                 # what no design could fix or export, before designing
    t1 = time.perf_counter()
    # at envelope scale results.json's open-loop part is made by a forked worker while the design runs
    pending = forked.start({"analysis": lambda: analysis_record(analysis)}, len(analysis.conditions))
    try:
        outcome = solve_problem(problem, analysis)
        t2 = time.perf_counter()
        # the worker's record is of this analysis: a design that added points re-analysed them
        record = solve_record(outcome, pending.get("analysis") if outcome.analysis is analysis else None)
    finally:
        pending.close()
    # rendered before anything is written; results.json as it is written (io.results.JsonDocument)
    files = solve_files(outcome, record, with_report=not args.no_report)
    cli.print_warnings(outcome.analysis.warnings)
    print(format_table(record["conditions"], "closed_loop"))
    d = outcome.design
    print(f"design: {outcome.config.schedule} schedule, {outcome.config.objective}, {d.summary}, "
          f"{d.solve_time_s:.3f} s")
    envelope = record.get("envelope")
    if envelope is not None:
        w = envelope["worst"]
        worst = "" if w is None else (f"; worst {w['name']} ({w['kind']}, {w['altitude_m']:g} m, Mach {w['mach']:g}): "
                                      f"Level {w['closed_loop_level']}, margin {w['margin']}")
        print(f"between design points: {envelope['checked']} checked, {envelope['not_level1']} not Level 1{worst}; "
              f"{len(envelope['added_points'])} design points added"
              + (f" ({', '.join(envelope['added_points'])})" if envelope["added_points"] else ""))
    cli.print_warnings(outcome.warnings, "warning: ")
    write_all(folder, files)
    t3 = time.perf_counter()
    n = len(outcome.analysis.conditions)
    parts = [("load and models", t1 - t0), *outcome.phase_times_s, ("outputs", t3 - t2)]
    # the whole command's time with its parts (they add up to it, to the rounding)
    print(f"solve: {n} design point{'' if n == 1 else 's'}, {t3 - t0:.2f} s in all ("
          + ", ".join(f"{what} {t:.2f} s" for what, t in parts)
          + (", checked at and between the points" if envelope is not None else "") + ")")
    return cli.print_verdict(outcome, files, folder, ": no gain files written")

if __name__ == "__main__":
    cli.run(main)
