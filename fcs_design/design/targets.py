"""What a design must reach: the Level 1 bounds moved inside by the design margin.

Every requirement a designer constrains is one :class:`Requirement`: the modal quantity
it bounds, on which side, where its target comes from and what normalises its margin.
The rows are the design expressions of the criteria (:mod:`fcs_design.qualities.criteria`,
each declared in its criterion's module); :func:`requirements_table` gathers those of the
criteria a problem selects, and designers and the diagnosis read that table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fcs_design.qualities.criteria import DesignRequirement as Requirement

__all__ = ["DesignTargets", "Requirement", "REQUIREMENTS", "design_targets", "requirements_of", "requirements_table"]


@dataclass(frozen=True)
class DesignTargets:
    """Level 1 bounds moved inside by the design margin (SI).

    ``level1`` keeps the unmoved bounds, used to normalise margins and violations.
    """

    short_period_damping: tuple        # (min, max)
    cap: tuple                         # (min, max) [1/(s² g)]
    short_period_frequency_min_radps: float
    phugoid_damping_min: float
    dutch_roll_damping_min: float
    dutch_roll_zeta_omega_min_radps: float
    dutch_roll_frequency_min_radps: float
    roll_time_constant_max_s: float
    spiral_eigenvalue_max: float       # λs ≤ ln2 / T2min [1/s]
    level1: object                     # flying_qualities.Level1Bounds
    margin: float
    roll_time_constant_min_s: float | None = None   # the design's own floor on T_R, if any
    # Table VI's φ/β rule: ζd ωd ≥ (1 + margin)(base + slope (ωd²|φ/β|d − threshold)); None: not posed
    dutch_roll_zeta_omega_increase_s: float | None = None     # slope × (1 + margin) [s]
    dutch_roll_phi_beta_threshold_rad2ps2: float | None = None
    # name -> Requirement: the design expressions of the criteria selected (None: the built-in ones)
    selected_requirements: dict | None = None

    @property
    def requirements(self):
        return REQUIREMENTS if self.selected_requirements is None else self.selected_requirements


def design_targets(bounds, margin, roll_time_constant_min_s=None, spec=None):
    """Level 1 bounds moved inside by ``margin`` (and the design's own T_R floor, if any).

    ``spec`` (a FlyingQualitiesSpec) selects the criteria whose design expressions are
    posed (:func:`requirements_table`); None poses the built-in ones.

    Bands move by ``margin`` of their width (CAP on its logarithmic chart); one-sided
    bounds by ``margin`` of their value.

    Examples
    --------
    >>> from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec, level_bounds
    >>> t = design_targets(level_bounds(FlyingQualitiesSpec("IV", "A")), 0.10)
    >>> [round(v, 3) for v in t.short_period_damping], round(t.dutch_roll_damping_min, 3)
    ([0.445, 1.205], 0.209)
    """
    z_lo, z_hi = bounds.short_period_damping_min, bounds.short_period_damping_max
    c_lo, c_hi = bounds.cap_min, bounds.cap_max
    widen = (c_hi / c_lo) ** margin
    floor = bounds.short_period_frequency_min_radps or 0.0
    return DesignTargets(
        short_period_damping=(z_lo + margin * (z_hi - z_lo), z_hi - margin * (z_hi - z_lo)),
        cap=(c_lo * widen, c_hi / widen),
        short_period_frequency_min_radps=floor * (1 + margin),
        phugoid_damping_min=bounds.phugoid_damping_min * (1 + margin),
        dutch_roll_damping_min=bounds.dutch_roll_damping_min * (1 + margin),
        dutch_roll_zeta_omega_min_radps=bounds.dutch_roll_zeta_omega_min_radps * (1 + margin),
        dutch_roll_frequency_min_radps=bounds.dutch_roll_frequency_min_radps * (1 + margin),
        roll_time_constant_max_s=bounds.roll_time_constant_max_s * (1 - margin),
        spiral_eigenvalue_max=math.log(2.0) / (bounds.spiral_time_to_double_min_s * (1 + margin)),
        level1=bounds, margin=margin, roll_time_constant_min_s=roll_time_constant_min_s,
        selected_requirements=None if spec is None else requirements_table(spec),
        **_phi_beta_rule(bounds, margin))


def _phi_beta_rule(bounds, margin):
    slope = getattr(bounds, "dutch_roll_zeta_omega_increase_s", None)
    threshold = getattr(bounds, "dutch_roll_phi_beta_threshold_rad2ps2", None)
    if not slope or threshold is None:
        return {}
    return {"dutch_roll_zeta_omega_increase_s": slope * (1 + margin),
            "dutch_roll_phi_beta_threshold_rad2ps2": threshold}


# A requirement is a criterion's design expression (its own module declares it); this is
# the order the built-in rows are posed in, kept so that IPOPT's constraints (and so its
# iterations) stay as they were; other criteria's rows follow in registry order.
_POSED_ORDER = ("short_period_damping_min", "short_period_damping_max", "cap_min", "cap_max",
                "short_period_frequency_min", "phugoid_damping_min", "dutch_roll_damping_min",
                "dutch_roll_zeta_omega_min", "dutch_roll_frequency_min", "roll_time_constant_max",
                "spiral_time_to_double_min", "dutch_roll_zeta_omega_phi_beta", "roll_time_constant_min")


def requirements_table(spec=None):
    """{name: Requirement} of the criteria selected for ``spec`` (every registered one for None)."""
    from fcs_design.qualities.criteria import registered, selected

    criteria = registered() if spec is None else selected(spec)
    rows = {r.name: r for c in criteria for r in c.requirements()}
    ordered = {name: rows.pop(name) for name in _POSED_ORDER if name in rows}
    ordered.update(rows)
    return ordered


REQUIREMENTS = requirements_table()      # the built-in criteria's rows


def requirements_of(axis, targets=None):
    """The requirements of one axis, in table order (those that apply to ``targets``, if given)."""
    table = REQUIREMENTS if targets is None else targets.requirements
    return [r for r in table.values() if r.axis == axis and (targets is None or r.target(targets) is not None)]
