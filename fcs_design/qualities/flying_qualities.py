"""Grade identified modes against the MIL-F-8785C flying-qualities Levels.

MIL-F-8785C, *Flying Qualities of Piloted Airplanes* (5 November 1980), sets
for each airplane Class (I, II-C carrier-based, II-L land-based, III, IV) and
Flight Phase Category (A, B, C) the boundaries of three Levels: 1 clearly
adequate, 2 adequate with more pilot workload, 3 controllable. This module
reports a Level per requirement, per mode and per flight condition, using
**4** for "worse than Level 3".

The requirements are held as data in :data:`REQUIREMENTS`, one row per
(mode, Level, Category, Classes) as the specification's own tables are laid
out:

* short period: damping ratio, 3.2.2.1.2 Table IV; control anticipation
  parameter CAP = ωsp²/(n/α) [1/(s² g)] and the ωsp floors, 3.2.2.1.1
  Figures 1–3;
* phugoid, 3.2.1.2: ζp ≥ 0.04 (Level 1), ζp ≥ 0 (Level 2), time to double
  T2 ≥ 55 s (Level 3);
* Dutch roll, 3.3.1.1 Table VI: minimum ζd, ζd·ωd and ωd, with the Class IV
  air-combat and ground-attack row (Flight Phases CO and GA) and the increase of
  the ζd·ωd minimum with ωd²|φ/β|d (see below);
* roll mode, 3.3.1.2 Table VII: maximum time constant T_R;
* spiral, 3.3.1.3 Table VIII: minimum time to double; a stable spiral meets
  every Level;
* coupled roll-spiral oscillation, 3.3.1.4: minimum ζRS·ωRS, permitted in
  Categories B and C only.

**Level of a check.** A requirement is met at Level L when its value lies
within the bounds of Level L and of every looser Level (a Level that places no
bound on a parameter, such as the phugoid's ζp at Level 3, places none). The
check's level is the best such L, or 4. A mode's level is the worst of its
checks; a condition's level is the worst of its graded modes.

**Margin.** Each check carries a signed, normalised margin to its Level 1
boundary, positive inside Level 1 and negative outside:

* lower bound lb: ``(x - lb) / |lb|``;
* upper bound ub: ``(ub - x) / |ub|``;
* a band [lb, ub]: the smaller of the two.

Two quantities are normalised differently so that the margin stays finite and
continuous through neutral stability. A minimum time to double T2min is a
maximum growth rate ln 2 / T2min, so its margin is ``1 - T2min / T2``: zero on
the boundary, +1 exactly for a neutral or stable mode (T2 = ∞). A check with
no Level 1 bound (the phugoid's T2, bounded at Level 3 only) has margin +inf; a value that does not exist because the
mode is unstable (no roll time constant for an unstable root, no ζ for a split
pair whose roots differ in sign) has margin -inf. A mode's margin is the
smallest of its checks'.

**Not graded**, because the modes carry no data for it or the specification
leaves it to the procuring activity:

* the Table VI exception of Class III from the ωd minimum, subject to approval;
* the Table IV reduction of the Level 3 ζsp minimum above 20,000 ft;
* the lower bounds on n/α drawn in Figure 3 (Category C).

The Table VI footnote that ζd = 0.7 is the most ever required of Class III is
applied: for Class III a ζd ≥ 0.7 meets the ζd·ωd minimum.

**The φ/β rule of Table VI.** When ωd²|φ/β|d > 20 (rad/s)², the ζd·ωd minimum
of each Level is increased by 0.014, 0.009 and 0.005 × (ωd²|φ/β|d − 20) at
Levels 1, 2 and 3 (ωd in rad/s; |φ/β|d the amplitude ratio of bank angle to
sideslip in the Dutch-roll mode, both in the same unit, read from its
eigenvector: :attr:`fcs_design.qualities.modes.Mode.phi_beta_ratio`). At Level 3,
where the table lists no ζd·ωd minimum, the increase alone is the minimum. The
rule's parameters are in :class:`Level1Bounds` so that a designer can pose it.

**Flight Phase CO/GA row.** Class IV in air-to-air combat or ground attack needs
ζd ≥ 0.4, ζd·ωd ≥ 0.4 rad/s and ωd ≥ 1.0 rad/s at Level 1 (Levels 2 and 3 are
the general rows). The ζd·ωd entry adds nothing by itself (0.4 × 1.0), but it is
the minimum the φ/β rule increases.

The founding report (`stability-report.txt`, tables 2–8) departs from the
specification in places; the specification is followed and each departure is
noted where the row is, with the report's value.

Examples
--------
>>> from fcs_design.qualities.modes import LongitudinalModes, Mode
>>> from fcs_design.qualities.criteria import grade_longitudinal   # the criteria grade through this module
>>> spec = FlyingQualitiesSpec("IV", "A")
>>> sp = Mode(name="short_period", shape="oscillatory",
...           eigenvalues=(complex(-0.9826, 3.0809), complex(-0.9826, -3.0809)),
...           natural_frequency_radps=3.2338, damping_ratio=0.3039,
...           time_constant_s=1.0175, time_to_double_s=None, time_to_half_s=0.7054)
>>> short_period, phugoid = grade_longitudinal(
...     LongitudinalModes(short_period=sp, phugoid=None, eigenvalues=sp.eigenvalues),
...     n_alpha_g_per_rad=28.11, spec=spec)
>>> short_period.level, short_period.limiting, round(short_period.margin, 4)
(2, 'damping_ratio', -0.1317)
>>> [(c.parameter, c.level) for c in short_period.checks]
[('damping_ratio', 2), ('cap', 1), ('natural_frequency_radps', 1)]
>>> phugoid.level is None
True
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

from fcs_design.errors import InputError


__all__ = [
    "AIRCRAFT_CLASSES",
    "CATEGORIES",
    "FLIGHT_PHASES",
    "WORSE_THAN_LEVEL_3",
    "Requirement",
    "REQUIREMENTS",
    "FlyingQualitiesSpec",
    "Level1Bounds",
    "level_bounds",
    "Check",
    "ModeGrade",
    "LEVELS",
    "bounds_per_level",
    "grade_values",
    "check_value",
    "level_of",
    "level_map",
    "absent_grade",
    "mode_grade",
    "not_permitted",
    "increased_zeta_omega",
]

AIRCRAFT_CLASSES = ("I", "II-C", "II-L", "III", "IV")
CATEGORIES = ("A", "B", "C")

#: Flight Phases of each Category (MIL-F-8785C 1.5). Category A: CO air-to-air
#: combat, GA ground attack, WD weapon delivery/launch, AR aerial recovery, RC
#: reconnaissance, RR in-flight refuelling (receiver), TF terrain following, AS
#: antisubmarine search, FF close formation flying. B: CL climb, CR cruise, LO
#: loiter, RT in-flight refuelling (tanker), D descent, ED emergency descent, DE
#: emergency deceleration, AD aerial delivery. C: TO takeoff, CT catapult takeoff,
#: PA approach, WO wave-off/go-around, L landing. Only CO and GA change a grade (the
#: Class IV row of Table VI); the rest are accepted so a spec can name its phase.
FLIGHT_PHASES = {
    "A": ("CO", "GA", "WD", "AR", "RC", "RR", "TF", "AS", "FF"),
    "B": ("CL", "CR", "LO", "RT", "D", "ED", "DE", "AD"),
    "C": ("TO", "CT", "PA", "WO", "L"),
}

LEVELS = (1, 2, 3)
WORSE_THAN_LEVEL_3 = 4

#: Table VI: above this ωd²|φ/β|d [(rad/s)²] the ζd·ωd minimum is increased ...
PHI_BETA_THRESHOLD_RAD2PS2 = 20.0
#: ... by this much per (rad/s)² of ωd²|φ/β|d above it, at Levels 1, 2, 3 [rad/s per (rad/s)²].
ZETA_OMEGA_INCREASE_S = {1: 0.014, 2: 0.009, 3: 0.005}

_ALL = AIRCRAFT_CLASSES
_I_IV = ("I", "IV")
_II_III = ("II-C", "II-L", "III")
_I_IIC_IV = ("I", "II-C", "IV")
_IIL_III = ("II-L", "III")


@dataclass(frozen=True)
class Requirement:
    """One row of a MIL-F-8785C table: the bounds one Level sets on one mode.

    Attributes
    ----------
    mode : str
        ``short_period``, ``phugoid``, ``roll_subsidence``, ``dutch_roll``,
        ``spiral`` or ``roll_spiral``.
    level : int
        1, 2 or 3.
    categories : str
        The Flight Phase Categories the row covers, e.g. ``"AC"``.
    classes : tuple of str
        The airplane Classes the row covers.
    bounds : tuple of (str, float or None, float or None)
        ``(parameter, minimum, maximum)``; None is no bound on that side, and
        ``(parameter, None, None)`` states that the row places none at all.
    source : str
        Paragraph and table or figure of the specification.
    phases : tuple of str
        Flight Phases the row is restricted to; empty for all of its Categories.
    """

    mode: str
    level: int
    categories: str
    classes: tuple
    bounds: tuple
    source: str
    phases: tuple = ()


# For each (mode, Level, parameter) the first row matching the spec applies, so
# a row restricted to some Flight Phases must precede the general row.
REQUIREMENTS = (
    # --- short period, damping ratio: 3.2.2.1.2, Table IV ---------------------
    Requirement("short_period", 1, "AC", _ALL, (("damping_ratio", 0.35, 1.30),), "3.2.2.1.2 Table IV"),
    Requirement("short_period", 2, "AC", _ALL, (("damping_ratio", 0.25, 2.00),), "3.2.2.1.2 Table IV"),
    # The spec lets the procuring activity lower this above 20,000 ft; not applied.
    Requirement("short_period", 3, "AC", _ALL, (("damping_ratio", 0.15, None),), "3.2.2.1.2 Table IV"),
    Requirement("short_period", 1, "B", _ALL, (("damping_ratio", 0.30, 2.00),), "3.2.2.1.2 Table IV"),
    Requirement("short_period", 2, "B", _ALL, (("damping_ratio", 0.20, 2.00),), "3.2.2.1.2 Table IV"),
    Requirement("short_period", 3, "B", _ALL, (("damping_ratio", 0.15, None),), "3.2.2.1.2 Table IV"),
    # --- short period, frequency: 3.2.2.1.1, Figures 1-3 ----------------------
    # The figures' sloping boundaries are lines of constant CAP, labelled with
    # their values, plus horizontal ωsp floors. They draw Levels 1 and 2 only;
    # the Level 3 CAP minimum (= the Level 2 one, no maximum) is the report's
    # table 3 reading, kept because it is the conservative one.
    Requirement("short_period", 1, "A", _ALL,
                (("cap", 0.28, 3.6), ("natural_frequency_radps", 1.0, None)), "3.2.2.1.1 Figure 1"),
    Requirement("short_period", 2, "A", _ALL,
                (("cap", 0.16, 10.0), ("natural_frequency_radps", 0.6, None)), "3.2.2.1.1 Figure 1"),
    Requirement("short_period", 3, "A", _ALL, (("cap", 0.16, None),), "3.2.2.1.1 Figure 1; report table 3"),
    Requirement("short_period", 1, "B", _ALL, (("cap", 0.085, 3.6),), "3.2.2.1.1 Figure 2"),
    Requirement("short_period", 2, "B", _ALL, (("cap", 0.038, 10.0),), "3.2.2.1.1 Figure 2"),
    Requirement("short_period", 3, "B", _ALL, (("cap", 0.038, None),), "3.2.2.1.1 Figure 2; report table 3"),
    # The report's table 3 has no ωsp floors at all; Figure 3 splits them by Class.
    Requirement("short_period", 1, "C", _I_IIC_IV,
                (("cap", 0.16, 3.6), ("natural_frequency_radps", 0.87, None)), "3.2.2.1.1 Figure 3"),
    Requirement("short_period", 1, "C", _IIL_III,
                (("cap", 0.16, 3.6), ("natural_frequency_radps", 0.7, None)), "3.2.2.1.1 Figure 3"),
    Requirement("short_period", 2, "C", _I_IIC_IV,
                (("cap", 0.096, 10.0), ("natural_frequency_radps", 0.6, None)), "3.2.2.1.1 Figure 3"),
    Requirement("short_period", 2, "C", _IIL_III,
                (("cap", 0.096, 10.0), ("natural_frequency_radps", 0.4, None)), "3.2.2.1.1 Figure 3"),
    Requirement("short_period", 3, "C", _ALL, (("cap", 0.096, None),), "3.2.2.1.1 Figure 3; report table 3"),
    # --- phugoid: 3.2.1.2 -----------------------------------------------------
    Requirement("phugoid", 1, "ABC", _ALL, (("damping_ratio", 0.04, None),), "3.2.1.2"),
    Requirement("phugoid", 2, "ABC", _ALL, (("damping_ratio", 0.0, None),), "3.2.1.2"),
    Requirement("phugoid", 3, "ABC", _ALL, (("time_to_double_s", 55.0, None),), "3.2.1.2"),
    # --- roll mode: 3.3.1.2, Table VII (maximum T_R, s) -----------------------
    Requirement("roll_subsidence", 1, "A", _I_IV, (("time_constant_s", None, 1.0),), "3.3.1.2 Table VII"),
    Requirement("roll_subsidence", 2, "A", _I_IV, (("time_constant_s", None, 1.4),), "3.3.1.2 Table VII"),
    Requirement("roll_subsidence", 1, "A", _II_III, (("time_constant_s", None, 1.4),), "3.3.1.2 Table VII"),
    Requirement("roll_subsidence", 2, "A", _II_III, (("time_constant_s", None, 3.0),), "3.3.1.2 Table VII"),
    Requirement("roll_subsidence", 1, "B", _ALL, (("time_constant_s", None, 1.4),), "3.3.1.2 Table VII"),
    Requirement("roll_subsidence", 2, "B", _ALL, (("time_constant_s", None, 3.0),), "3.3.1.2 Table VII"),
    # The report's table 6 lumps Class II into one "A & C" row at 1.4/3.0 s; the
    # spec puts II-C with Classes I and IV in Category C (1.0/1.4 s).
    Requirement("roll_subsidence", 1, "C", _I_IIC_IV, (("time_constant_s", None, 1.0),), "3.3.1.2 Table VII"),
    Requirement("roll_subsidence", 2, "C", _I_IIC_IV, (("time_constant_s", None, 1.4),), "3.3.1.2 Table VII"),
    Requirement("roll_subsidence", 1, "C", _IIL_III, (("time_constant_s", None, 1.4),), "3.3.1.2 Table VII"),
    Requirement("roll_subsidence", 2, "C", _IIL_III, (("time_constant_s", None, 3.0),), "3.3.1.2 Table VII"),
    Requirement("roll_subsidence", 3, "ABC", _ALL, (("time_constant_s", None, 10.0),), "3.3.1.2 Table VII"),
    # --- Dutch roll: 3.3.1.1, Table VI (minimum ζd, ζd·ωd [rad/s], ωd [rad/s]) ---
    # The report's table 7 has no CO/GA row.
    Requirement("dutch_roll", 1, "A", ("IV",),
                (("damping_ratio", 0.4, None), ("zeta_omega", 0.4, None),
                 ("natural_frequency_radps", 1.0, None)), "3.3.1.1 Table VI (CO and GA)", ("CO", "GA")),
    Requirement("dutch_roll", 1, "A", _I_IV,
                (("damping_ratio", 0.19, None), ("zeta_omega", 0.35, None),
                 ("natural_frequency_radps", 1.0, None)), "3.3.1.1 Table VI"),
    Requirement("dutch_roll", 1, "A", _II_III,
                (("damping_ratio", 0.19, None), ("zeta_omega", 0.35, None),
                 ("natural_frequency_radps", 0.4, None)), "3.3.1.1 Table VI"),
    Requirement("dutch_roll", 1, "B", _ALL,
                (("damping_ratio", 0.08, None), ("zeta_omega", 0.15, None),
                 ("natural_frequency_radps", 0.4, None)), "3.3.1.1 Table VI"),
    Requirement("dutch_roll", 1, "C", _I_IIC_IV,
                (("damping_ratio", 0.08, None), ("zeta_omega", 0.15, None),
                 ("natural_frequency_radps", 1.0, None)), "3.3.1.1 Table VI"),
    # The report's table 7 has ζd·ωd >= 0.15 here; the spec has 0.10.
    Requirement("dutch_roll", 1, "C", _IIL_III,
                (("damping_ratio", 0.08, None), ("zeta_omega", 0.10, None),
                 ("natural_frequency_radps", 0.4, None)), "3.3.1.1 Table VI"),
    Requirement("dutch_roll", 2, "ABC", _ALL,
                (("damping_ratio", 0.02, None), ("zeta_omega", 0.05, None),
                 ("natural_frequency_radps", 0.4, None)), "3.3.1.1 Table VI"),
    # The report's table 7 has ζd >= 0.02 at Level 3; the spec has 0.
    Requirement("dutch_roll", 3, "ABC", _ALL,
                (("damping_ratio", 0.0, None), ("zeta_omega", None, None),
                 ("natural_frequency_radps", 0.4, None)), "3.3.1.1 Table VI"),
    # --- spiral: 3.3.1.3, Table VIII (minimum time to double, s) --------------
    # Table VIII is by Category alone. The report's table 8 splits it by Class
    # and has Level 2 = 12 s in Categories B and C and Level 1 = 20 s for
    # Classes I and IV in Category C and for Classes II and III in Categories A
    # and C; the spec has 8 s at Level 2 throughout and 12 s in A and C.
    Requirement("spiral", 1, "AC", _ALL, (("time_to_double_s", 12.0, None),), "3.3.1.3 Table VIII"),
    Requirement("spiral", 1, "B", _ALL, (("time_to_double_s", 20.0, None),), "3.3.1.3 Table VIII"),
    Requirement("spiral", 2, "ABC", _ALL, (("time_to_double_s", 8.0, None),), "3.3.1.3 Table VIII"),
    Requirement("spiral", 3, "ABC", _ALL, (("time_to_double_s", 4.0, None),), "3.3.1.3 Table VIII"),
    # --- coupled roll-spiral oscillation: 3.3.1.4 (minimum ζRS·ωRS, rad/s) -----
    Requirement("roll_spiral", 1, "BC", _ALL, (("zeta_omega", 0.5, None),), "3.3.1.4"),
    Requirement("roll_spiral", 2, "BC", _ALL, (("zeta_omega", 0.3, None),), "3.3.1.4"),
    Requirement("roll_spiral", 3, "BC", _ALL, (("zeta_omega", 0.15, None),), "3.3.1.4"),
)

# (mode, Categories, why): where a mode's mere existence is worse than Level 3.
_NOT_PERMITTED = (
    ("roll_spiral", "A", "3.3.1.4 permits a coupled roll-spiral oscillation in Categories B and C only"),
)

# Table VI footnote: the governing ζd is the larger of ζd min and (ζd·ωd)min/ωd,
# except that no more than this ζd is ever required of the Class.
_DUTCH_ROLL_ZETA_SUFFICES = {"III": 0.7}

# Parameters graded per mode, in report order.
_PARAMETERS = {
    "short_period": ("damping_ratio", "cap", "natural_frequency_radps"),
    "phugoid": ("damping_ratio", "time_to_double_s"),
    "roll_subsidence": ("time_constant_s",),
    "dutch_roll": ("damping_ratio", "zeta_omega", "natural_frequency_radps"),
    "spiral": ("time_to_double_s",),
    "roll_spiral": ("zeta_omega",),
}


@dataclass(frozen=True)
class FlyingQualitiesSpec:
    """What the airplane is and what it is doing, which pick the requirements.

    Parameters
    ----------
    aircraft_class : str
        One of :data:`AIRCRAFT_CLASSES` (1.3.1); ``II-C`` carrier-based,
        ``II-L`` land-based.
    category : str
        Flight Phase Category, one of :data:`CATEGORIES` (1.3.2).
    flight_phase : str or None, optional
        The Flight Phase within the Category (1.3.2), one of
        ``FLIGHT_PHASES[category]``. Only ``CO`` (air-to-air combat) and ``GA``
        (ground attack) change a grade: Class IV then takes Table VI's own
        Level 1 Dutch-roll row (ζd ≥ 0.4, ζd·ωd ≥ 0.4 rad/s, ωd ≥ 1.0 rad/s).

    Raises
    ------
    ValueError
        For a Class, Category or Flight Phase not in those lists.

    Examples
    --------
    >>> FlyingQualitiesSpec("IV", "A").aircraft_class
    'IV'
    >>> FlyingQualitiesSpec("IV", "A", "CO").flight_phase
    'CO'
    >>> FlyingQualitiesSpec("IV", "A", "PA")
    Traceback (most recent call last):
    ...
    fcs_design.errors.InputError: expected flight phase one of CO, GA, WD, AR, RC, RR, TF, AS, FF (Category A) or None, got 'PA'
    >>> FlyingQualitiesSpec("V", "A")
    Traceback (most recent call last):
    ...
    fcs_design.errors.InputError: expected aircraft class one of I, II-C, II-L, III, IV, got 'V'
    """

    aircraft_class: str
    category: str
    flight_phase: str | None = None
    # the criteria graded (names of fcs_design.qualities.criteria; None: every one that applies)
    criteria: tuple | None = None
    # ((criterion, ((option, value), ...)), ...): per-criterion options, hashable
    criterion_options: tuple = ()

    def options_of(self, name):
        """The options given to criterion ``name``: ((option, value), ...)."""
        return next((opts for n, opts in self.criterion_options if n == name), ())

    def __post_init__(self):
        if self.aircraft_class not in AIRCRAFT_CLASSES:
            raise InputError(f"expected aircraft class one of {', '.join(AIRCRAFT_CLASSES)}, "
                             f"got {self.aircraft_class!r}")
        if self.category not in CATEGORIES:
            raise InputError(f"expected flight phase category one of {', '.join(CATEGORIES)}, "
                             f"got {self.category!r}")
        phases = FLIGHT_PHASES[self.category]
        if self.flight_phase is not None and self.flight_phase not in phases:
            raise InputError(f"expected flight phase one of {', '.join(phases)} (Category "
                             f"{self.category}) or None, got {self.flight_phase!r}")


@dataclass(frozen=True)
class Level1Bounds:
    """The boundaries of one Level, as a designer poses them as constraints.

    Named for its main use; :func:`level_bounds` returns the same shape for
    Levels 2 and 3. A field is None where that Level sets no bound (e.g. no
    ζsp maximum at Level 3, no ωsp floor in Category B, no ζp minimum at
    Level 3, where the phugoid is bounded by its time to double instead).

    Attributes
    ----------
    short_period_damping_min, short_period_damping_max : float or None
        ζsp band (3.2.2.1.2).
    cap_min, cap_max : float or None
        CAP = ωsp² / (n/α) band [1/(s² g)], n/α in g/rad (3.2.2.1.1).
    short_period_frequency_min_radps : float or None
        ωsp floor [rad/s] (3.2.2.1.1).
    phugoid_damping_min : float or None
        ζp minimum (3.2.1.2).
    roll_time_constant_max_s : float
        T_R maximum [s] (3.3.1.2).
    dutch_roll_damping_min : float
        ζd minimum (3.3.1.1).
    dutch_roll_zeta_omega_min_radps : float or None
        ζd·ωd minimum [rad/s] (3.3.1.1).
    dutch_roll_frequency_min_radps : float
        ωd minimum [rad/s] (3.3.1.1).
    spiral_time_to_double_min_s : float
        Minimum time to double of an unstable spiral [s] (3.3.1.3).
    phugoid_time_to_double_min_s : float or None
        Minimum time to double of an unstable phugoid [s] (3.2.1.2, Level 3).
    roll_spiral_zeta_omega_min_radps : float
        ζRS·ωRS minimum [rad/s] of a coupled roll-spiral oscillation (3.3.1.4);
        ``inf`` where one is not permitted at all (Category A).
    dutch_roll_phi_beta_threshold_rad2ps2 : float
        Table VI's φ/β rule: ωd²|φ/β|d [(rad/s)²] above which ...
    dutch_roll_zeta_omega_increase_s : float
        ... the ζd·ωd minimum grows by this much per (rad/s)² of ωd²|φ/β|d
        (0.014, 0.009, 0.005 at Levels 1, 2, 3). The minimum actually required is
        :meth:`dutch_roll_zeta_omega_required_radps`.
    flight_phase : str or None
        The Flight Phase the bounds were read for (the CO/GA row, when it applies,
        is already in the Dutch-roll fields).
    """

    short_period_damping_min: float | None
    short_period_damping_max: float | None
    cap_min: float | None
    cap_max: float | None
    short_period_frequency_min_radps: float | None
    phugoid_damping_min: float | None
    roll_time_constant_max_s: float | None
    dutch_roll_damping_min: float | None
    dutch_roll_zeta_omega_min_radps: float | None
    dutch_roll_frequency_min_radps: float | None
    spiral_time_to_double_min_s: float | None
    phugoid_time_to_double_min_s: float | None = None
    roll_spiral_zeta_omega_min_radps: float | None = None
    dutch_roll_phi_beta_threshold_rad2ps2: float = PHI_BETA_THRESHOLD_RAD2PS2
    dutch_roll_zeta_omega_increase_s: float = ZETA_OMEGA_INCREASE_S[1]
    flight_phase: str | None = None

    def dutch_roll_zeta_omega_required_radps(self, natural_frequency_radps, phi_beta_ratio):
        """The ζd·ωd minimum [rad/s] with Table VI's φ/β increase applied.

        ``base + slope·max(0, ωd²|φ/β|d − 20)``, the base being
        ``dutch_roll_zeta_omega_min_radps`` (0 where the Level lists none). A
        designer can pose ``ζd ωd >= base + slope (ωd² |φ/β| − 20)`` plus
        ``ζd ωd >= base`` as two smooth constraints instead of the max.

        Parameters
        ----------
        natural_frequency_radps : float
            ωd [rad/s].
        phi_beta_ratio : float or None
            |φ/β|d; None leaves the minimum unincreased.

        Returns
        -------
        float or None
            None only when the Level sets no minimum and no increase applies.

        Examples
        --------
        >>> b = level_bounds(FlyingQualitiesSpec("IV", "A"))
        >>> round(b.dutch_roll_zeta_omega_required_radps(3.5, 4.1), 4)   # 0.35 + 0.014 (50.225 - 20)
        0.7731
        >>> b.dutch_roll_zeta_omega_required_radps(2.0, 4.0)            # 16 <= 20: no increase
        0.35
        """
        return _increased_zeta_omega(self.dutch_roll_zeta_omega_min_radps,
                                     self.dutch_roll_phi_beta_threshold_rad2ps2,
                                     self.dutch_roll_zeta_omega_increase_s,
                                     natural_frequency_radps, phi_beta_ratio)


def _increased_zeta_omega(base, threshold, slope, omega, phi_beta):
    """Table VI's φ/β increase of one Level's ζd·ωd minimum (None: no minimum).

    ``omega`` may be an array (a figure's curve): then an array, NaN where no minimum.
    """
    if omega is None or phi_beta is None or not math.isfinite(phi_beta):
        return base
    if not isinstance(omega, (int, float)):
        import numpy as np

        excess = np.asarray(omega, dtype=float) ** 2 * phi_beta - threshold
        return np.where(excess > 0.0, (base or 0.0) + slope * excess, np.nan if base is None else base)
    excess = omega * omega * phi_beta - threshold
    if excess <= 0.0:
        return base
    return (base or 0.0) + slope * excess


@dataclass(frozen=True)
class Check:
    """One requirement evaluated.

    Attributes
    ----------
    parameter : str
        ``damping_ratio``, ``cap``, ``natural_frequency_radps``, ``zeta_omega``
        [rad/s], ``time_constant_s`` or ``time_to_double_s`` (``inf`` for a
        stable mode).
    value : float or None
        The mode's value; None where it does not exist (see the module notes).
    level : int
        1, 2, 3, or 4 = worse than Level 3.
    level1_bound : str
        The Level 1 requirement in words, e.g. ``"0.35 <= damping_ratio <= 1.30"``.
    margin : float
        Signed normalised margin to the Level 1 boundary (module notes):
        > 0 inside Level 1, < 0 outside.
    level1_min, level1_max : float or None
        The Level 1 bounds as numbers (None: no bound on that side), after any
        increase such as Table VI's φ/β rule.
    """

    parameter: str
    value: float | None
    level: int
    level1_bound: str
    margin: float
    level1_min: float | None = None
    level1_max: float | None = None


@dataclass(frozen=True)
class ModeGrade:
    """The grade of one mode.

    Attributes
    ----------
    mode : str
        ``short_period``, ``phugoid``, ``roll_subsidence``, ``dutch_roll``,
        ``spiral`` or ``roll_spiral``.
    level : int or None
        Worst level over the checks; None if the mode is absent or not graded.
    margin : float or None
        The smallest check margin.
    limiting : str or None
        Parameter of the check setting the level (the smallest margin among
        the worst-level checks).
    checks : tuple of Check
    note : str or None
        Why the mode is ungraded, or what qualifies its grade.
    """

    mode: str
    level: int | None
    margin: float | None
    limiting: str | None
    checks: tuple
    note: str | None = None


# --- reading the tables ------------------------------------------------------

def _bounds(mode, spec):
    """``{parameter: ((min, max) at Level 1, at Level 2, at Level 3)}`` for the spec.

    The tables are constant and the spec frozen: each (mode, spec) is read once (the
    check grades thousands of conditions with a handful of specs); a fresh dict is
    returned each time, so a caller may change its copy.
    """
    return dict(_read_bounds(mode, spec))


@functools.lru_cache(maxsize=1024)
def _read_bounds(mode, spec):
    per_parameter = {}
    for parameter in _PARAMETERS[mode]:
        levels = []
        for level in LEVELS:
            bound = None
            for row in REQUIREMENTS:
                if (row.mode == mode and row.level == level and spec.category in row.categories
                        and spec.aircraft_class in row.classes
                        and (not row.phases or spec.flight_phase in row.phases)):
                    bound = next(((lo, hi) for p, lo, hi in row.bounds if p == parameter), None)
                    if bound is not None:
                        break
            levels.append(bound if bound is not None else (None, None))
        if any(b != (None, None) for b in levels):
            per_parameter[parameter] = tuple(levels)
    return per_parameter


def _not_permitted(mode, spec):
    return next((why for m, cats, why in _NOT_PERMITTED if m == mode and spec.category in cats), None)


def level_bounds(spec, level=1):
    """The boundaries of one Level for an airplane Class and Flight Phase Category.

    Parameters
    ----------
    spec : FlyingQualitiesSpec
    level : int, optional
        1 (default), 2 or 3.

    Returns
    -------
    Level1Bounds
        None in a field where the Level sets no bound.

    Raises
    ------
    ValueError
        If ``level`` is not 1, 2 or 3.

    Examples
    --------
    >>> b = level_bounds(FlyingQualitiesSpec("IV", "A"))
    >>> b.short_period_damping_min, b.short_period_damping_max, b.cap_min, b.cap_max
    (0.35, 1.3, 0.28, 3.6)
    >>> b.short_period_frequency_min_radps, b.roll_spiral_zeta_omega_min_radps
    (1.0, inf)
    >>> b3 = level_bounds(FlyingQualitiesSpec("II-L", "B"), level=3)
    >>> b3.dutch_roll_damping_min, b3.dutch_roll_zeta_omega_min_radps, b3.phugoid_time_to_double_min_s
    (0.0, None, 55.0)
    >>> b3.dutch_roll_phi_beta_threshold_rad2ps2, b3.dutch_roll_zeta_omega_increase_s
    (20.0, 0.005)
    >>> co = level_bounds(FlyingQualitiesSpec("IV", "A", "CO"))
    >>> co.dutch_roll_damping_min, co.dutch_roll_zeta_omega_min_radps, co.dutch_roll_frequency_min_radps
    (0.4, 0.4, 1.0)
    """
    if level not in LEVELS:
        raise InputError(f"expected level one of 1, 2, 3, got {level!r}")
    return _level_bounds(spec, level)


@functools.lru_cache(maxsize=1024)        # frozen spec, constant tables, frozen result
def _level_bounds(spec, level):
    i = level - 1

    def side(mode, parameter, which):
        per_level = _bounds(mode, spec).get(parameter)
        return None if per_level is None else per_level[i][which]

    roll_spiral_min = math.inf if _not_permitted("roll_spiral", spec) else side("roll_spiral", "zeta_omega", 0)
    return Level1Bounds(
        short_period_damping_min=side("short_period", "damping_ratio", 0),
        short_period_damping_max=side("short_period", "damping_ratio", 1),
        cap_min=side("short_period", "cap", 0),
        cap_max=side("short_period", "cap", 1),
        short_period_frequency_min_radps=side("short_period", "natural_frequency_radps", 0),
        phugoid_damping_min=side("phugoid", "damping_ratio", 0),
        roll_time_constant_max_s=side("roll_subsidence", "time_constant_s", 1),
        dutch_roll_damping_min=side("dutch_roll", "damping_ratio", 0),
        dutch_roll_zeta_omega_min_radps=side("dutch_roll", "zeta_omega", 0),
        dutch_roll_frequency_min_radps=side("dutch_roll", "natural_frequency_radps", 0),
        spiral_time_to_double_min_s=side("spiral", "time_to_double_s", 0),
        phugoid_time_to_double_min_s=side("phugoid", "time_to_double_s", 0),
        roll_spiral_zeta_omega_min_radps=roll_spiral_min,
        dutch_roll_phi_beta_threshold_rad2ps2=PHI_BETA_THRESHOLD_RAD2PS2,
        dutch_roll_zeta_omega_increase_s=ZETA_OMEGA_INCREASE_S[level],
        flight_phase=spec.flight_phase,
    )


# --- evaluating one check ------------------------------------------------------

def _meets(value, lo, hi):
    if lo is None and hi is None:
        return True
    if value is None:
        return False
    return (lo is None or value >= lo) and (hi is None or value <= hi)


def _level(value, per_level):
    # the best Level whose bounds, and those of every worse Level, the value meets
    meets = [_meets(value, lo, hi) for lo, hi in per_level[:len(LEVELS)]]
    for level in LEVELS:
        if all(meets[level - 1:]):
            return level
    return WORSE_THAN_LEVEL_3


def _margin(parameter, value, lo, hi):
    if lo is None and hi is None:
        return math.inf
    if value is None:
        return -math.inf
    margins = []
    if lo is not None:
        if parameter == "time_to_double_s":
            margins.append(1.0 - lo / value)
        else:
            margins.append((value - lo) / abs(lo) if lo else value - lo)
    if hi is not None:
        margins.append((hi - value) / abs(hi) if hi else hi - value)
    return min(margins)


def _fmt(x):
    # Table values to their printed precision: 1.30, 0.085, 10, 55.
    return f"{x:.2f}" if abs(x) < 10 and abs(round(x, 2) - x) < 1e-12 else f"{x:g}"


@functools.lru_cache(maxsize=4096)
def _describe(parameter, per_level):
    # cached: a check grades thousands of conditions against the same few table rows
    lo, hi = per_level[0]
    if lo is not None and hi is not None:
        return f"{_fmt(lo)} <= {parameter} <= {_fmt(hi)}"
    if lo is not None:
        return f"{parameter} >= {_fmt(lo)}"
    if hi is not None:
        return f"{parameter} <= {_fmt(hi)}"
    level, (lo, hi) = next((k + 1, b) for k, b in enumerate(per_level) if b != (None, None))
    return f"no Level 1 bound (Level {level}: {_describe(parameter, ((lo, hi),))})"


def _check(parameter, value, per_level):
    return Check(parameter=parameter, value=value, level=_level(value, per_level),
                 level1_bound=_describe(parameter, per_level),
                 margin=_margin(parameter, value, *per_level[0]),
                 level1_min=per_level[0][0], level1_max=per_level[0][1])


def _grade(mode, values, spec, notes, unstable=False, per_parameter=None):
    """Grade ``values`` ({parameter: value}; an absent parameter is not graded)."""
    per_parameter = _bounds(mode, spec) if per_parameter is None else per_parameter
    checks = [_check(p, values[p], per_parameter[p]) for p in _PARAMETERS[mode]
              if p in values and p in per_parameter]
    if mode == "dutch_roll":
        checks, notes = _dutch_roll_zeta_suffices(checks, values, spec, notes)
    return _mode_grade(mode, checks, notes, WORSE_THAN_LEVEL_3 if unstable else None)


def _dutch_roll_zeta_suffices(checks, values, spec, notes):
    threshold = _DUTCH_ROLL_ZETA_SUFFICES.get(spec.aircraft_class)
    zeta = values.get("damping_ratio")
    if threshold is None or zeta is None or zeta < threshold:
        return checks, notes
    out = []
    for c in checks:
        if c.parameter == "zeta_omega" and c.level > 1:
            c = dataclasses.replace(c, level=1, margin=max(c.margin, (zeta - threshold) / threshold))
            notes = notes + [f"Class {spec.aircraft_class}: zeta_d >= {threshold} meets the "
                             "zeta_omega minimum (Table VI footnote)"]
        out.append(c)
    return out, notes


def _mode_grade(mode, checks, notes, force_level=None):
    note = "; ".join(n for n in notes if n) or None
    if not checks:
        return ModeGrade(mode, force_level, -math.inf if force_level else None, None, (), note)
    level = max(c.level for c in checks)
    if force_level is not None:
        level = max(level, force_level)
    worst = [c for c in checks if c.level == level] or checks
    limiting = min(worst, key=lambda c: c.margin).parameter
    return ModeGrade(mode, level, min(c.margin for c in checks), limiting, tuple(checks), note)


def _absent(mode, why):
    return ModeGrade(mode=mode, level=None, margin=None, limiting=None, checks=(), note=why)


# --- the one bounds implementation, public ------------------------------------------
# Grading (the criteria of fcs_design.qualities.criteria), the design targets and the
# figures read the tables through these.

def bounds_per_level(mode, spec):
    """``{parameter: ((min, max) at Level 1, at Level 2, at Level 3)}`` of a table mode for the spec."""
    return _bounds(mode, spec)


def grade_values(mode, values, spec, notes=(), unstable=False, per_parameter=None):
    """Grade ``values`` ({parameter: value}) against the table rows of ``mode``.

    Each parameter is graded by :func:`check_value`; the mode's level is the worst, or
    worse than Level 3 when ``unstable``. ``per_parameter`` replaces the table's bounds
    (e.g. the Dutch roll's ζd·ωd minimum raised by the φ/β rule).
    """
    return _grade(mode, values, spec, list(notes), unstable, per_parameter)


def check_value(parameter, value, per_level):
    """One parameter graded: its Level (the best L whose bounds, and every worse Level's, it meets)
    and its signed normalised margin to the Level 1 boundary."""
    return _check(parameter, value, per_level)


def level_of(value, per_level):
    """The Level of ``value`` against ``per_level`` ((min, max) at Levels 1, 2, 3)."""
    return _level(value, per_level)


def level_map(values, per_parameter):
    """:func:`level_of` over arrays: ``values`` {parameter: array}, ``per_parameter`` {parameter:
    ((min, max) at Levels 1, 2, 3)}; the worst Level over the parameters, point by point (a figure's regions)."""
    import numpy as np

    level = None
    for parameter, per_level in per_parameter.items():
        v = np.asarray(values[parameter], dtype=float)
        meets = [np.ones(v.shape, dtype=bool) if lo is None and hi is None else
                 (np.ones(v.shape, dtype=bool) if lo is None else v >= lo) & (np.ones(v.shape, dtype=bool)
                                                                               if hi is None else v <= hi)
                 for lo, hi in per_level[:len(LEVELS)]]
        of = np.full(v.shape, WORSE_THAN_LEVEL_3)
        for lv in reversed(LEVELS):                # as _level: this Level and every worse one met
            of[np.logical_and.reduce(meets[lv - 1:])] = lv
        level = of if level is None else np.maximum(level, of)
    return level


def absent_grade(mode, why):
    """The grade of a mode with nothing to grade (absent axis, not identified): level None."""
    return _absent(mode, why)


def mode_grade(mode, checks, notes, force_level=None):
    """A mode's grade from its checks: the worst level, the smallest margin, the limiting parameter."""
    return _mode_grade(mode, checks, notes, force_level)


def not_permitted(mode, spec):
    """Why the mode's mere existence is worse than Level 3 for this spec, or None."""
    return _not_permitted(mode, spec)


increased_zeta_omega = _increased_zeta_omega
