# The `python -m fcs_design.analyze` / `.solve` shims are never imported: the package's
# fcs_design.analyze and fcs_design.solve are the API functions, which importing a shim
# module would shadow (the import system sets the submodule on the package).
collect_ignore = ["fcs_design/analyze.py", "fcs_design/solve.py"]
