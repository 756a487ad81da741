"""``python -m fcs_design.check PROBLEM.yaml GAINS.json [--out DIR] [--no-report]``: grade given gains.

Closes the problem's loops (its plants and loop elements) with the gains of GAINS.json
(the file ``solve`` writes, ``{condition: {gain: value}}``, or one ``{gain: value}`` for
every condition) and grades them as ``solve`` grades its own: modes, stability margins,
saturating time responses. Exit 0 when Level 1 everywhere with every margin met, 1 when
not (results.json and report.md are written either way), 2 on bad input.
"""

from __future__ import annotations

import sys
from pathlib import Path

from fcs_design.commands import cli

__all__ = ["main"]


EXIT_CODES = ("0 every condition Level 1 by the independent eigenvalue check and >= 6 dB / 45 deg on every "
              "loop; 1 not (results.json and report.md say why); 2 bad input (one line, nothing written); 3 "
              "the outputs could not be written (the previous set untouched); 130 interrupted.")


def main(argv=None):
    p = cli.parser("python -m fcs_design.check",
                   "Grade an existing gain set on a problem's plants and loop elements.", EXIT_CODES)
    p.add_argument("gains", help="gains file (JSON): solve's gains.json, {condition: {gain: value}} or {gain: value}")
    p.add_argument("--no-report", action="store_true", help="write results.json only")
    args = p.parse_args(argv)
    from fcs_design.design.grade import check_gains
    from fcs_design.io.gains_input import load_gains
    from fcs_design.io.outputs import check_output_folder, write_all
    from fcs_design.io.results import check_record, format_table
    from fcs_design.report.render import check_files

    problem = cli.load(args)
    gains = load_gains(args.gains, [c.name for c in problem.conditions])
    from fcs_design.io.gains_input import recorded_command_gains

    from fcs_design.io.gains_input import recorded_prefilters

    commands = recorded_command_gains(args.gains, [c.name for c in problem.conditions])   # refused before any work
    prefilters = recorded_prefilters(args.gains, [c.name for c in problem.conditions])
    folder = Path(args.out) if args.out else Path("reports") / f"{problem.name}-check"
    check_output_folder(folder)                   # refused before any work or printing
    outcome = check_gains(problem, gains, gains_file=args.gains, command_gains=commands, prefilters=prefilters)
    record = check_record(outcome, args.gains)
    # rendered before anything is written; results.json as it is written (io.results.JsonDocument)
    files = check_files(outcome, record, with_report=not args.no_report)
    cli.print_warnings(outcome.analysis.warnings)
    print(format_table(record["conditions"], "closed_loop"))
    from fcs_design.io.gains_input import recorded_loop

    recorded = recorded_loop(args.gains)
    if recorded is not None and recorded != problem.loop:
        print("note: the gains file was designed with other loop elements than this problem's; they are "
              "graded on the problem's (its loop section)", file=sys.stderr)
    cli.print_warnings([f"{g} dropped at {c}: no model of its axis" for c, g in outcome.dropped], "note: ")
    cli.print_warnings(outcome.loop_criteria.unverified, "warning: ")   # as solve says them
    write_all(folder, files)
    return cli.print_verdict(outcome, files, folder)


if __name__ == "__main__":
    cli.run(main)
