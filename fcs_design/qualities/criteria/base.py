"""What a handling-qualities criterion is, and the one registry that holds them.

A criterion is one module (or one class in a user's own code) declaring

* ``name``, ``title`` and ``source`` (the specification's paragraph, table or figure);
* ``axis`` (``longitudinal``, ``lateral`` or None for both) and ``needs``: the evidence it
  reads, from :data:`EVIDENCE` (``modes``: the identified modal set with n/α; ``margins``:
  the loop-at-a-time stability margins; ``equivalent_systems``: the fitted LOES;
  ``authority``: the full-stick manoeuvres flown with the actuators' limits,
  :mod:`fcs_design.qualities.authority`; ``pilot_paths``: the closed loops from the
  pilot's surface commands, :mod:`fcs_design.qualities.pilot_paths`);
* ``evaluate(evidence, spec)`` → a :class:`~fcs_design.qualities.flying_qualities.ModeGrade`
  (Level 1–4, the signed margin to each Level 1 boundary, the checks), or None where it has
  nothing to grade at that condition (a coupled roll-spiral that did not form);
* its bounds per class / category / flight phase / Level, graded through **the one bounds
  implementation** (:func:`fcs_design.qualities.flying_qualities.grade_values`), which the
  design targets and the figures read too;
* ``requirements()``: its design expression, rows of
  :class:`fcs_design.design.targets.Requirement` on the designer's modal quantities, or
  ``()`` when it is checked only. A designer that cannot pose a row says so in a warning;
  nothing is dropped silently;
* ``report_parameters``: the values the report's modes table shows for it.

Criteria are graded at every condition they apply to, in registry order; a problem file
selects them with ``flying_qualities: {criteria: [...]}`` (default: every criterion that
applies). ``gating`` criteria decide the verdict: a modal criterion's Level enters the
condition's Level (``all_level1``), a loop criterion's enters ``ready``.

Examples
--------
>>> [c.name for c in registered() if "modes" in c.needs][:3]
['short_period', 'phugoid', 'roll_subsidence']
>>> registered_criterion("dutch_roll").source
'MIL-F-8785C 3.3.1.1 Table VI'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from fcs_design.errors import InputError

__all__ = ["EVIDENCE", "Evidence", "Criterion", "DesignRequirement", "level1", "register_criterion", "unregister_criterion", "registered",
           "registered_criterion", "selected", "selection"]

EVIDENCE = ("modes", "margins", "equivalent_systems", "authority", "pilot_paths")


@dataclass(frozen=True)
class Evidence:
    """What one condition offers its criteria (None: not computed for this condition).

    Attributes
    ----------
    longitudinal_modes, lateral_modes : fcs_design.qualities.modes.LongitudinalModes / LateralModes or None
        The identified modes (None: the axis is not modelled).
    n_alpha_g_per_rad : float or None
        n/α [g/rad] of the longitudinal model, for CAP.
    longitudinal, lateral : fcs_design.plant.linear_model.LinearModel or None
        The (closed-loop) state spaces whose modes these are.
    margins : dict or None
        loop -> :class:`fcs_design.qualities.margins.LoopMargins`.
    equivalents : fcs_design.qualities.equivalent_systems.ConditionEquivalents or None
        The condition's graded equivalent systems.
    authority : dict or None
        The condition's full-stick manoeuvres, as results.json's ``authority`` record
        (:func:`fcs_design.qualities.authority.authority_record`).
    pilot_paths : dict or None
        axis -> :class:`fcs_design.qualities.pilot_paths.PilotPath`, the closed loop per pilot input.
    pilot : fcs_design.laws.command.PilotSide or None
        The problem's pilot side (stick-force gradients, controllers), for the stick-force criteria.
    airspeed_mps, gravity_mps2 : float or None
        The condition's trim airspeed U0 and gravity (the load factor of a steady pull-up, U0 q/g).
    """

    longitudinal_modes: object = None
    lateral_modes: object = None
    n_alpha_g_per_rad: float | None = None
    longitudinal: object = None
    lateral: object = None
    margins: dict | None = None
    equivalents: object = None
    authority: dict | None = None
    pilot_paths: dict | None = None
    pilot: object = None
    airspeed_mps: float | None = None
    gravity_mps2: float | None = None

    def has(self, need):
        """Whether the evidence ``need`` (one of :data:`EVIDENCE`) was computed."""
        if need == "modes":
            return True
        return getattr(self, {"margins": "margins", "equivalent_systems": "equivalents", "authority": "authority",
                              "pilot_paths": "pilot_paths"}[need]) is not None


@dataclass(frozen=True)
class DesignRequirement:
    """One bound on one modal quantity a designer poses: ``sense * (quantity − target) ≥ 0``.

    Attributes
    ----------
    name, axis, label : str
    quantity : str
        The designer's modal quantity bounded. The pole-matching designer knows
        ``zeta_sp``, ``cap``, ``omega_sp``, ``zeta_p``, ``zeta_d``, ``zeta_omega_d``,
        ``omega_d``, ``roll_rate`` (1/T_R [1/s]), ``spiral`` (λs [1/s]) and
        ``zeta_omega_d_less_phi_beta_increase``; a designer that does not know a
        quantity does not pose the row and says so.
    sense : int
        +1 for a minimum, −1 for a maximum.
    target : callable
        DesignTargets -> the bound the design aims at, or None where the
        requirement does not apply (then it is not posed).
    normaliser : callable
        DesignTargets -> the scale dividing the margin (the unmoved bound), so that
        margins and violations read as fractions of the requirement.
    """

    name: str
    axis: str
    label: str
    quantity: str
    sense: int
    target: Callable
    normaliser: Callable


def level1(targets):
    """The unmoved Level 1 bounds of design targets (what normalises a margin)."""
    return targets.level1


class Criterion:
    """A handling-qualities criterion: subclass, set the class attributes, write ``evaluate``.

    The defaults are those of a modal criterion that is checked only.
    """

    name: str = ""
    title: str = ""
    source: str = ""
    axis: str | None = None
    needs: frozenset = frozenset({"modes"})
    gating: bool = True
    report_parameters: tuple = ()
    # what moves the criterion's value, said where it falls short (e.g. the design option that poses it)
    remedy: str = ""
    option_ranges: dict = {}          # option -> (min, max): what a problem file may set

    def applies(self, spec):
        """Whether the criterion grades this class / category / flight phase at all."""
        return True

    def gates(self, spec):
        """Whether its Level decides the verdict for this spec (:attr:`gating`, unless the criterion
        knows its bounds for the spec are unverified: then it is graded and reported, not gating)."""
        return self.gating

    def evaluate(self, evidence, spec):           # pragma: no cover - the protocol
        raise NotImplementedError

    def requirements(self):
        """The design expression: :class:`fcs_design.design.targets.Requirement` rows, or () (checked only)."""
        return ()

    def values(self, evidence, grade):
        """Extra values for results.json and the report: {name with unit: number}."""
        return {}

    def graded_values(self, evidence, grade, spec):
        """:meth:`values` for a criterion whose values depend on the spec too (default: :meth:`values`)."""
        return self.values(evidence, grade)

    @property
    def designed(self):
        """``posed`` when the criterion has a design expression, else ``checked only``."""
        return "posed" if self.requirements() else "checked only"

    def __repr__(self):
        return f"<Criterion {self.name}: {self.source}>"


_REGISTRY: dict = {}


def register_criterion(criterion, replace=False):
    """Add ``criterion`` (a :class:`Criterion` instance) to the registry; returns it.

    It is then graded wherever it applies: in ``analyze``, the design's check, ``check``,
    results.json and the report, and — with :meth:`Criterion.requirements` — in the design.
    """
    if not isinstance(criterion, Criterion):
        raise TypeError(f"expected a fcs_design Criterion instance, got {type(criterion).__name__}")
    if not criterion.name or not criterion.name.isidentifier():
        raise ValueError(f"a criterion's name must be an identifier, got {criterion.name!r}")
    unknown = set(criterion.needs) - set(EVIDENCE)
    if unknown:
        raise ValueError(f"criterion {criterion.name}: unknown evidence {sorted(unknown)} (known: {EVIDENCE})")
    if criterion.name in _REGISTRY and not replace:
        raise ValueError(f"a criterion named {criterion.name!r} is registered already (replace=True replaces it)")
    _REGISTRY[criterion.name] = criterion
    return criterion


def unregister_criterion(name):
    """Remove a criterion from the registry (a user's; the built-in ones may be deselected instead)."""
    _REGISTRY.pop(name, None)


def registered():
    """Every registered criterion, in registry order."""
    return tuple(_REGISTRY.values())


def registered_criterion(name):
    try:
        return _REGISTRY[name]
    except KeyError:
        raise InputError(f"expected a criterion one of {', '.join(_REGISTRY)}, got {name!r}") from None


def selection(spec):
    """The criteria ``spec`` selects (its ``criteria`` list, or every registered one), applicable or not."""
    names = getattr(spec, "criteria", None)
    return registered() if names is None else tuple(registered_criterion(n) for n in names)


def selected(spec, need=None):
    """The criteria graded for ``spec`` (its ``criteria`` selection, or every one that applies).

    ``need`` keeps those that read that evidence (e.g. ``modes``).
    """
    return tuple(c for c in selection(spec) if c.applies(spec) and (need is None or need in c.needs))
