"""``python -m fcs_design``: the commands there are, and the version."""

import sys

from fcs_design import __version__

COMMANDS = (
    ("python -m fcs_design.analyze PROBLEM.yaml [--out DIR] [--strict]",
     "open-loop modes and MIL-F-8785C levels of every condition"),
    ("python -m fcs_design.solve PROBLEM.yaml [--out DIR] [--no-report]",
     "design the dampers for every condition at once, check them independently, export the gains"),
    ("python -m fcs_design.check PROBLEM.yaml GAINS.json [--out DIR] [--no-report]",
     "grade a given gain set (solve's gains.json or hand-written) with modes, margins and responses"),
    ("python -m fcs_design.fly PROBLEM.yaml [--out DIR] [--no-study]",
     "fly the design in JSBSim (needs the jsbsim package) and compare the modes with the linear models"),
    ("python -m fcs_design.compare PROBLEM.yaml [--designers NAME ...] [--out DIR]",
     "design the same problem with several designers (pole_matching, lqr, eigenstructure, lqg_ltr) and compare"),
)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv in (["--version"], ["-V"]):
        print(f"fcs-design {__version__}")
        return 0
    print(f"fcs-design {__version__}: stability-augmentation design from aerodynamic-derivative tables.\n\n"
          "Commands (each takes --help and --version; installed, `fcs-design <command> ...` is the same):")
    for usage, what in COMMANDS:
        print(f"  {usage}\n      {what}")
    print("\nExit codes: 0 success (solve, check, fly: Level 1 and ready); 1 not; 2 bad input; 3 outputs not written; "
          "70 a bug in fcs-design (its traceback saved); 130 interrupted.")
    return 0 if not argv or argv in (["--help"], ["-h"]) else 2


if __name__ == "__main__":
    sys.exit(main())
