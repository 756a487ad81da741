"""``python -m fcs_design.solve``: see :mod:`fcs_design.commands.solve` (also ``fcs-design solve``).

Only ever run with ``-m``: the package's ``fcs_design.solve`` is the API function
(:func:`fcs_design.api.solve`), which importing this shim would shadow; the doctest
collection leaves it out for that reason (``conftest.py``).
"""

if __name__ == "__main__":
    from fcs_design.commands import cli
    from fcs_design.commands.solve import main

    cli.run(main)
