"""``python -m fcs_design.import_jsbsim``: see :mod:`fcs_design.commands.import_jsbsim`."""

from fcs_design.commands import cli
from fcs_design.commands.import_jsbsim import main

__all__ = ["main"]

if __name__ == "__main__":
    cli.run(main)
