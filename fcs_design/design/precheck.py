"""What can be refused before designing, so that a design is never run only to be refused.

* Conditions whose per-condition gains the JSBSim export could not schedule
  (:func:`fcs_design.io.export.check_exportable`).
* A surface with no control power (its column of B all zeros) at a condition whose
  open loop is not Level 1 on that axis: no gain on it can change those modes, and the
  optimiser would only report a generic infeasibility.
"""

from __future__ import annotations

import numpy as np

from fcs_design.laws.registry import LAWS
from fcs_design.errors import InputError

__all__ = ["check_before_design"]



def check_before_design(analysis, config=None):
    """Raise :class:`~fcs_design.errors.InputError` for what no design could fix or export.

    Parameters
    ----------
    analysis : fcs_design.qualities.analysis.ProblemAnalysis
    config : fcs_design.design.config.DesignConfig, optional
        The problem's own design section (or the default) when None.
    """
    from fcs_design.design.schedule import check_exportable

    problem = analysis.problem
    config = config or problem.design
    try:
        check_exportable(config.schedule, [c.condition for c in analysis.conditions])
    except ValueError as exc:
        raise InputError(f"cannot export a per_condition gain schedule: {exc}; use schedule: qbar or fixed, or "
                         "conditions at distinct points", file=problem.path, field="conditions") from None
    for c in analysis.conditions:
        for gain in config.gains:
            _check_control_power(problem, c, gain)


def _axis_level1(modal, axis):
    """Whether every criterion of the axis is Level 1 (a coupled roll-spiral carries roll and spiral)."""
    from fcs_design.qualities.criteria import registered_criterion

    coupled = "roll_spiral" in modal.grade
    grades = [g for name, g in modal.grade.items() if registered_criterion(name).axis == axis
              and not (coupled and name in ("roll_subsidence", "spiral"))]
    return bool(grades) and all(g.level == 1 for g in grades)


def _check_control_power(problem, c, gain):
    axis, surface = LAWS[gain].axis, LAWS[gain].surface
    model = getattr(c.open_loop, axis)
    if model is None or surface not in model.inputs:
        return                                   # the designer names what is missing
    column = np.asarray(model.B)[:, model.inputs.index(surface)]
    if np.any(column != 0.0) or _axis_level1(c.open_loop, axis):
        return
    user = axis in c.spec.state_space
    field = f"{c.spec.field_path}.state_space.{axis}.B" if user else c.spec.field_path
    source = "its column of B is all zeros" if user else "its control derivatives in the tables are all zero"
    raise InputError(f"condition '{c.name}': the {surface} has no control power ({source}), so {gain} cannot "
                     f"change the {axis} modes, which are not Level 1 open loop", file=problem.path, field=field)
