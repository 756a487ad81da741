"""``python -m fcs_design.analyze``: see :mod:`fcs_design.commands.analyze` (also ``fcs-design analyze``).

Only ever run with ``-m``: the package's ``fcs_design.analyze`` is the API function
(:func:`fcs_design.api.analyze`), which importing this shim would shadow; the doctest
collection leaves it out for that reason (``conftest.py``).
"""

if __name__ == "__main__":
    from fcs_design.commands import cli
    from fcs_design.commands.analyze import main

    cli.run(main)
