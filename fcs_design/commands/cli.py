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
           "EXIT_BUG", "parser", "run", "output_folder", "print_warnings"]

EXIT_OK, EXIT_NOT_LEVEL1, EXIT_BAD_INPUT, EXIT_OUTPUT_ERROR, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
EXIT_BUG = 70          # an unexpected exception: a bug in fcs-design (sysexits' EX_SOFTWARE), never "not Level 1"
MAX_WARNING_LINES = 10   # more are summarised in one line; results.json lists them all
BUG_HELP = (" 70 an unexpected error, a bug in fcs-design (one line says where its traceback was saved; "
            "please report it).")

OUTPUTS_HELP = ("Outputs go to reports/<name>/ under the current directory (<name>: the problem's `name`, "
                "or its file name), or to --out DIR; the folder is replaced as a whole set, and is refused "
                "if it holds files fcs-design did not write.")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as for any bad input
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def parser(prog, description, exit_codes):
    """The shared parser: ``problem``, ``--out`` and ``--version``; ``exit_codes`` ends the help."""
    p = _Parser(prog=prog, description=description, epilog=f"{OUTPUTS_HELP} Exit codes: {exit_codes}{BUG_HELP}")
    p.add_argument("problem", help="problem file (YAML)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: reports/<problem name>/ under the "
                                                "current directory)")
    p.add_argument("--version", action="version", version=f"%(prog)s (fcs-design {__version__})")
    from fcs_design.io.bounds import add_options

    add_options(p)
    return p


def load(args, responses=True):
    """The problem of ``args``, refused (exit 2) before any work if it asks for more than the bounds allow."""
    from fcs_design.io.bounds import check_work, from_args
    from fcs_design.io.problem import load_problem

    bounds = from_args(args)
    problem = load_problem(args.problem, bounds=bounds)
    check_work(problem, bounds, responses=responses)
    return problem


def output_folder(args, problem):
    """The output folder, checked (it must be replaceable) before any work is done."""
    from fcs_design.io.outputs import check_output_folder

    folder = Path(args.out) if args.out else Path("reports") / problem.name
    check_output_folder(folder)
    return folder


def run(main, argv=None):
    """Call ``main(argv)``; turn bad input into one line and exit code 2, write errors into 3,
    Ctrl-C into 130 (saying whether the new set is in place or the previous one untouched), and
    any other exception into one line naming where its traceback was saved and exit code 70."""
    from fcs_design.errors import Interrupted

    if argv is None:       # the real command (a process of its own): not a caller's process
        _fewer_collections()
    try:
        with _numerical_warnings():
            code = main(argv)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = EXIT_BAD_INPUT
    except OutputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = EXIT_OUTPUT_ERROR
    except KeyboardInterrupt as exc:
        if argv is None:
            _ignore_interrupts()
        if isinstance(exc, Interrupted) and exc.written:
            print(f"interrupted after the new output set was swapped in: {exc.folder}/ holds the new set, "
                  "complete", file=sys.stderr)
        else:
            print("interrupted: no output written (the previous output set is untouched)", file=sys.stderr)
        code = EXIT_INTERRUPTED
    except Exception as exc:        # noqa: BLE001 -- anything else is ours to fix, and says so
        where = _save_traceback(exc)
        if isinstance(exc, MemoryError):
            print("internal error (MemoryError): out of memory; the --max-... bounds (see --help) are meant to "
                  f"refuse such work before it starts, so this is a bug in fcs-design; {where} (exit {EXIT_BUG})",
                  file=sys.stderr)
        else:
            print(f"internal error ({type(exc).__name__}): this is a bug in fcs-design, not a problem with "
                  f"your input; {where} (exit {EXIT_BUG})", file=sys.stderr)
        code = EXIT_BUG
    if argv is None:       # the real command: a Ctrl-C while the interpreter exits would only print noise
        _ignore_interrupts()
    sys.exit(code)


# Allocations between two collections of the youngest generation of the cyclic garbage collector
# (CPython's default 700). A command's process builds its modules (some 90 dataclasses, CasADi's
# graph) and its results in a few hundred thousand allocations, almost none of them cyclic garbage
# (numpy arrays are freed by reference counting): at 700 the collector ran ~110 young, 10 middle
# and a full collection while the seed's `solve --no-report` ran, 0.1 s of its ~1.0 s of CPU
# (measured, issue 24). Raised for the command's process only; the collector stays on.
YOUNG_COLLECTION_ALLOCATIONS = 20000


def _fewer_collections():
    import gc

    young, middle, old = gc.get_threshold()
    if young:              # 0: collection disabled by whoever runs us; left so
        gc.set_threshold(max(young, YOUNG_COLLECTION_ALLOCATIONS), middle, old)


def _save_traceback(exc):
    """Write the traceback to a file of its own; say where (or that it could not be saved)."""
    import tempfile
    import traceback

    text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    try:
        fd, path = tempfile.mkstemp(prefix="fcs-design-crash-", suffix=".txt")
        with open(fd, "w", encoding="utf-8") as stream:
            stream.write(f"fcs-design {__version__}, {' '.join(sys.argv)!s:.2000}\n{text}")
    except OSError:
        return "its traceback could not be saved"
    return f"the traceback is saved in {path}"


def _numerical_warnings():
    """numpy's floating-point RuntimeWarnings carry nothing for a user: the results say where a
    number is not finite (a diverged response, an undefined mode), so they are not printed."""
    import contextlib
    import warnings

    stack = contextlib.ExitStack()
    stack.enter_context(warnings.catch_warnings())
    warnings.filterwarnings("ignore", category=RuntimeWarning, module=r"numpy(\.|$)")
    warnings.filterwarnings("ignore", category=RuntimeWarning,
                            message=r"(overflow|invalid value|divide by zero|underflow) encountered")
    return stack


def print_warnings(lines, prefix=""):
    """At most MAX_WARNING_LINES warning lines on stderr; the rest summarised in one line."""
    lines = list(lines)
    for line in lines[:MAX_WARNING_LINES]:
        print(f"{prefix}{line}", file=sys.stderr)
    if len(lines) > MAX_WARNING_LINES:
        print(f"{prefix}... and {len(lines) - MAX_WARNING_LINES} more (all {len(lines)} are listed in "
              "results.json)", file=sys.stderr)


def _ignore_interrupts():
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def not_flown(outcome):
    """``fly`` of a design that is not ready: its diagnosis, one verdict line, nothing flown or written; exit 1."""
    print_warnings(outcome.analysis.warnings)
    label = "not ready" if outcome.all_level1 else "not Level 1"
    for line in outcome.diagnosis:
        print(f"{label}: {line}", file=sys.stderr)
    what = "NOT Level 1 by the independent check" if not outcome.all_level1 else "not ready (see above)"
    print(f"fly: the design is {what}; nothing flown and nothing written (solve writes its report and "
          "results.json)")
    return EXIT_NOT_LEVEL1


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
        what = "a surface stays on its limit (see above)" if getattr(outcome, "saturated", ()) else \
            "the pilot's criteria NOT met"
        verdict = f"modes Level 1 and margins met but {what}" + consequence
    elif outcome.all_level1:
        verdict = "modes Level 1 but stability margins NOT met" + consequence
    else:
        verdict = "Level 1 NOT reached" + consequence
    print(f"{verdict}; wrote {', '.join(sorted(f for f in files if '/' not in f))} in {folder}/")
    return EXIT_OK if outcome.ready else EXIT_NOT_LEVEL1

