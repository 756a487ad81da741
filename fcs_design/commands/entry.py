"""The ``fcs-design`` console script: ``fcs-design analyze|solve|check|fly ...``.

Each subcommand is the same ``main`` that ``python -m fcs_design.<command>`` runs, so the
two spellings take the same arguments and exit with the same codes.
"""

from __future__ import annotations

import importlib
import sys

__all__ = ["COMMANDS", "main"]

# subcommand -> the module of fcs_design.commands holding its main(argv)
COMMANDS = ("analyze", "solve", "check", "fly", "compare")


def main(argv=None):
    """Dispatch ``argv`` (default: the process's) to one command; no command lists them."""
    from fcs_design.__main__ import main as listing
    from fcs_design.commands import cli

    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv or argv[0] not in COMMANDS:
        sys.exit(listing(argv))
    command = importlib.import_module(f"fcs_design.commands.{argv[0]}")
    # the command reads sys.argv as `python -m fcs_design.<command>` would give it, so that it
    # behaves as the real command does (Ctrl-C and exit handling included)
    sys.argv = [f"fcs-design {argv[0]}", *argv[1:]]
    cli.run(command.main)
