"""``python -m fcs_design.analyze PROBLEM.yaml [--out DIR] [--strict]``: open-loop modes and levels.

Exit 0 (with ``--strict``: only when every condition's open loop is Level 1), 1 with
``--strict`` when some condition is not, 2 on bad input, 3 when the outputs cannot
be written, 130 when interrupted.
"""

from __future__ import annotations

import sys

from fcs_design.commands import cli

__all__ = ["main"]

EXIT_CODES = ("0 analysed (with --strict: and every condition's open loop is Level 1); 1 with --strict when "
              "some condition is not; 2 bad input (one line, nothing written); 3 the outputs could not be "
              "written (the previous set untouched); 130 interrupted.")


def main(argv=None):
    p = cli.parser("python -m fcs_design.analyze",
                   "Open-loop modes and MIL-F-8785C levels of every condition of a problem.", EXIT_CODES)
    p.add_argument("--strict", action="store_true",
                   help="exit 1 unless every condition's open loop is Level 1 (without it analyze exits 0)")
    args = p.parse_args(argv)
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.io.outputs import write_all
    from fcs_design.report.render import analysis_files
    from fcs_design.io.results import analysis_record, format_table

    problem = cli.load(args, responses=False)
    folder = cli.output_folder(args, problem)     # refused before any work or printing
    analysis = analyze_problem(problem)
    record = analysis_record(analysis)
    # rendered before anything is written; results.json as it is written (io.results.JsonDocument)
    files = analysis_files(analysis, record)
    cli.print_warnings(analysis.warnings)
    print(format_table(record["conditions"]))
    write_all(folder, files)
    print(f"wrote {', '.join(sorted(files))} in {folder}/")
    not_level1 = [c.name for c in analysis.conditions if c.open_loop.grade.level != 1]
    if args.strict and not_level1:
        print(f"open loop not Level 1 at {', '.join(not_level1)} (--strict)", file=sys.stderr)
        return cli.EXIT_NOT_LEVEL1
    return cli.EXIT_OK


if __name__ == "__main__":
    cli.run(main)
