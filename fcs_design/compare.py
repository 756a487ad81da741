"""``python -m fcs_design.compare``: see :mod:`fcs_design.commands.compare`."""

from fcs_design.commands import cli
from fcs_design.commands.compare import main

__all__ = ["main"]

if __name__ == "__main__":
    cli.run(main)
