"""Independent check of a design: closed-loop eigenvalues with numpy alone.

The optimiser's own modal variables are never used here. Each closed loop is built
from the plant matrices, the loop elements and the gains by
:mod:`fcs_design.laws.closed_loop`, its modes re-identified from eigenvalues and
eigenvectors (by participation in the airframe states, whatever else the loop adds)
and re-graded against MIL-F-8785C. A Level 1 claim is true only if this check says so.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from fcs_design.laws.closed_loop import IDEAL, build
from fcs_design.laws.registry import LAWS
from fcs_design.qualities.analysis import analyze_models
from fcs_design.qualities.criteria import registered_criterion
from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3, level_bounds
from fcs_design.qualities.modes import eigen_decompositions, follow_root_loci

__all__ = ["closed_and_open", "ConditionCheck", "interconnection", "closed_loop", "check_condition", "check_design"]



@dataclass(frozen=True)
class ConditionCheck:
    """The independent verdict on one condition.

    Attributes
    ----------
    name : str
    gains : dict
        gain -> value used.
    closed_loop : fcs_design.qualities.analysis.ModalAnalysis
    level1 : bool
        Every graded mode Level 1 and no unidentified unstable root.
    failures : tuple of str
        One line per requirement not at Level 1, with value and bound.
    """

    name: str
    gains: dict
    closed_loop: object
    level1: bool
    failures: tuple


def interconnection(model, gains, elements=IDEAL):
    """The loop of one axis with the laws in ``gains`` that act on it."""
    return build(model, tuple(g for g in gains if LAWS[g].axis == model.axis), elements)


def closed_loop(model, gains, elements=IDEAL):
    """The model with its loop elements and the gains' feedback closed (None stays None).

    Its states are the airframe's followed by the elements'; its inputs are the pilot's
    surface commands.
    """
    return closed_and_open(model, gains, elements)[0]


def closed_and_open(model, gains, elements):
    """(closed-loop model, its matrix with every gain zero), or (None, None)."""
    if model is None:
        return None, None
    loop = interconnection(model, gains, elements)
    closed = dataclasses.replace(model, states=loop.states, A=loop.matrix(gains), B=loop.input_matrix())
    return closed, loop.A


def check_condition(name, longitudinal, lateral, gains, spec, elements=IDEAL):
    """Close the loops of one condition, re-identify and re-grade its modes.

    The modes are followed along the root locus from the open loop (see
    :mod:`fcs_design.qualities.modes`), so actuator, filter and Padé roots are told
    from the airframe's by where their branches start.
    """
    elements = elements.at(name)            # a compensator's matrices of this condition
    (lon, lon0), (lat, lat0) = (closed_and_open(m, gains, elements) for m in (longitudinal, lateral))
    modal = analyze_models(lon, lat, spec, open_loop=(lon0, lat0))
    return _verdict(name, modal, gains, spec)


def _verdict(name, modal, gains, spec, bounds=None):
    failures = []
    coupled = modal.lateral_modes is not None and modal.lateral_modes.roll_spiral is not None
    for mode, grade in modal.grade.items():          # every criterion graded, in registry order
        criterion = registered_criterion(mode)
        if not criterion.gates(spec):
            continue
        if grade.level is None:
            # a coupled roll-spiral carries roll and spiral
            if coupled and mode in ("roll_subsidence", "spiral"):
                continue
            if criterion.axis is None:
                failures.append(f"{name}: {mode} not graded ({grade.note or 'no note'})")
                continue
            longitudinal = criterion.axis == "longitudinal"
            axis_model = modal.longitudinal if longitudinal else modal.lateral
            if axis_model is not None:
                # the identification says why (e.g. which branches of the root locus met)
                axis_modes = modal.longitudinal_modes if longitudinal else modal.lateral_modes
                why = next((n for n in axis_modes.notes if n.startswith(f"{mode} not identified")), None)
                failures.append(f"{name}: {mode} not identified in the closed loop ({why or grade.note or 'no note'})")
            continue
        if grade.level > 1:
            bad = [c for c in grade.checks if c.level > 1] or list(grade.checks)
            for c in bad:
                value = "none" if c.value is None else f"{c.value:.4g}"
                failures.append(f"{name}: {mode} {c.parameter} = {value} is Level "
                                f"{'worse than 3' if c.level == WORSE_THAN_LEVEL_3 else c.level} (Level 1: {c.level1_bound})")
            if not bad:
                failures.append(f"{name}: {mode} is Level {grade.level} ({grade.note})")
    # Level 1 lets no root grow faster than a spiral may; this also catches roots the
    # identification left unassigned.
    fastest_allowed = np.log(2.0) / (bounds or level_bounds(spec, 1)).spiral_time_to_double_min_s
    for model, axis_modes in ((modal.longitudinal, modal.longitudinal_modes), (modal.lateral, modal.lateral_modes)):
        if model is not None and max(complex(v).real for v in axis_modes.eigenvalues) > fastest_allowed:
            failures.append(f"{name}: {model.axis} closed loop has a root growing faster than "
                            f"Level 1 allows (real part > {fastest_allowed:.4f} 1/s)")
    return ConditionCheck(name=name, gains=dict(gains), closed_loop=modal,
                          level1=not failures and modal.grade.level == 1, failures=tuple(failures))


def check_design(analysis, gains_by_condition, spec, elements=IDEAL):
    """Independent check of every condition: a tuple of :class:`ConditionCheck`.

    The closed loops of each axis are built, eigen-decomposed and followed along their
    root loci from the open loop as one batch.
    """
    conditions = analysis.conditions
    gains = [gains_by_condition[c.name] for c in conditions]
    closed = {}
    for axis in ("longitudinal", "lateral"):
        pairs = [closed_and_open(getattr(c.open_loop, axis), g, elements.at(c.name))
                 for c, g in zip(conditions, gains)]
        models = [m for m, _ in pairs]
        if any(m is None for m in models) or len({m.A.shape for m in models}) != 1:
            # absent or differently sized models: one condition at a time
            closed[axis] = [(m, None, A0) for m, A0 in pairs]
            continue
        stack = np.stack([m.A for m in models])
        eigen = eigen_decompositions(stack)
        loci = follow_root_loci(np.stack([A0 for _, A0 in pairs]), stack, eigen)
        closed[axis] = [(m, e, locus) for m, e, locus in zip(models, eigen, loci)]
    bounds = level_bounds(spec, 1)
    checks = []
    for c, g, (lon, lon_eigen, lon0), (lat, lat_eigen, lat0) in zip(conditions, gains, closed["longitudinal"],
                                                                    closed["lateral"]):
        modal = analyze_models(lon, lat, spec, (lon_eigen, lat_eigen), (lon0, lat0))
        checks.append(_verdict(c.name, modal, g, spec, bounds))
    return tuple(checks)
