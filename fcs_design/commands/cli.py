"""What every command shares: argument parsing, the output folder and the exit codes.

Bad input prints one line on stderr naming the file, field and valid range and
exits with code 2, with no traceback and no output written. The output folder is
checked before any work, so that a bad ``--out`` never comes after the results.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path

from fcs_design import __version__
from fcs_design.errors import InputError, OutputError

__all__ = ["print_verdict", "EXIT_OK", "EXIT_NOT_LEVEL1", "EXIT_BAD_INPUT", "EXIT_OUTPUT_ERROR", "EXIT_INTERRUPTED",
           "parser", "run", "output_folder"]

EXIT_OK, EXIT_NOT_LEVEL1, EXIT_BAD_INPUT, EXIT_OUTPUT_ERROR, EXIT_INTERRUPTED = 0, 1, 2, 3, 130

OUTPUTS_HELP = ("Outputs go to reports/<name>/ under the current directory (<name>: the problem's `name`, "
                "or its file name), or to --out DIR; the folder is replaced as a whole set, and is refused "
                "if it holds files fcs-design did not write.")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as for any bad input
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def parser(prog, description, exit_codes):
    """The shared parser: ``problem``, ``--out`` and ``--version``; ``exit_codes`` ends the help."""
    p = _Parser(prog=prog, description=description, epilog=f"{OUTPUTS_HELP} Exit codes: {exit_codes}")
    p.add_argument("problem", help="problem file (YAML)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: reports/<problem name>/ under the "
                                                "current directory)")
    p.add_argument("--version", action="version", version=f"%(prog)s (fcs-design {__version__})")
    return p


def output_folder(args, problem):
    """The output folder, checked (it must be replaceable) before any work is done."""
    from fcs_design.io.outputs import check_output_folder

    folder = Path(args.out) if args.out else Path("reports") / problem.name
    check_output_folder(folder)
    return folder


def run(main, argv=None):
    """Call ``main(argv)``; turn bad input into one line and exit code 2, write errors into 3,
    Ctrl-C into 130 (the previous output set intact)."""
    try:
        code = main(argv)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = EXIT_BAD_INPUT
    except OutputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = EXIT_OUTPUT_ERROR
    except KeyboardInterrupt:
        if argv is None:
            _ignore_interrupts()
        print("interrupted: no output written (the previous output set is untouched)", file=sys.stderr)
        code = EXIT_INTERRUPTED
    if argv is None:       # the real command: a Ctrl-C while the interpreter exits would only print noise
        _ignore_interrupts()
    sys.exit(code)


def _ignore_interrupts():
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def print_verdict(outcome, files, folder, consequence=""):
    """The diagnosis lines and the one verdict line of a solve or a check; returns the exit code.

    ``not Level 1:`` labels the diagnosis only of a design that is not Level 1; one whose
    modes are Level 1 but whose margins fall short is ``not ready:``.
    """
    label = "not ready" if outcome.all_level1 else "not Level 1"
    for line in outcome.diagnosis:
        print(f"{label}: {line}", file=sys.stderr)
    if outcome.ready:
        verdict = "every condition Level 1 (independent eigenvalue check), >= 6 dB / 45 deg on every loop"
    elif outcome.all_level1 and outcome.margins_ok:
        verdict = "modes Level 1 and margins met but the pilot's criteria NOT met" + consequence
    elif outcome.all_level1:
        verdict = "modes Level 1 but stability margins NOT met" + consequence
    else:
        verdict = "Level 1 NOT reached" + consequence
    print(f"{verdict}; wrote {', '.join(sorted(f for f in files if '/' not in f))} in {folder}/")
    return EXIT_OK if outcome.ready else EXIT_NOT_LEVEL1

