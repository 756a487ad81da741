"""Tests of MIL-F-8785C grading.

The expected tables below are transcribed from the specification afresh rather
than read from the module, so a slip in either shows up as a disagreement.
Every boundary is probed just inside and just outside.
"""

import math

import pytest

from fcs_design.qualities.criteria import ConditionGrade, grade_condition, grade_lateral, grade_longitudinal
from fcs_design.qualities.flying_qualities import (
    AIRCRAFT_CLASSES,
    CATEGORIES,
    FlyingQualitiesSpec,
    Level1Bounds,
    level_bounds,
)
from fcs_design.qualities.modes import LateralModes, LongitudinalModes, Mode

LN2 = math.log(2.0)
EPS = 1e-6
CLASS_CATEGORY = [(c, k) for c in AIRCRAFT_CLASSES for k in CATEGORIES]


# --- the specification, transcribed for the tests: (min, max) per Level 1, 2, 3 ---

def sp_damping(cat):                                     # 3.2.2.1.2 Table IV
    if cat == "B":
        return ((0.30, 2.00), (0.20, 2.00), (0.15, None))
    return ((0.35, 1.30), (0.25, 2.00), (0.15, None))


def sp_cap(cat):                                         # 3.2.2.1.1 Figures 1-3
    return {"A": ((0.28, 3.6), (0.16, 10.0), (0.16, None)),
            "B": ((0.085, 3.6), (0.038, 10.0), (0.038, None)),
            "C": ((0.16, 3.6), (0.096, 10.0), (0.096, None))}[cat]


def sp_omega(cls, cat):                                  # 3.2.2.1.1 Figures 1, 3
    if cat == "A":
        return ((1.0, None), (0.6, None), (None, None))
    if cat == "C" and cls in ("I", "II-C", "IV"):
        return ((0.87, None), (0.6, None), (None, None))
    if cat == "C":
        return ((0.7, None), (0.4, None), (None, None))
    return None


def roll_tau(cls, cat):                                  # 3.3.1.2 Table VII
    fast = (cat == "A" and cls in ("I", "IV")) or (cat == "C" and cls in ("I", "II-C", "IV"))
    l1, l2 = (1.0, 1.4) if fast else (1.4, 3.0)
    return ((None, l1), (None, l2), (None, 10.0))


def dutch_roll(cls, cat, phase=None):                    # 3.3.1.1 Table VI: (zeta, zeta*omega, omega)
    if cat == "A" and cls == "IV" and phase in ("CO", "GA"):
        l1 = (0.4, 0.4, 1.0)
    elif cat == "A":
        l1 = (0.19, 0.35, 1.0 if cls in ("I", "IV") else 0.4)
    elif cat == "B":
        l1 = (0.08, 0.15, 0.4)
    elif cls in ("I", "II-C", "IV"):
        l1 = (0.08, 0.15, 1.0)
    else:
        l1 = (0.08, 0.10, 0.4)
    return (l1, (0.02, 0.05, 0.4), (0.0, None, 0.4))


def spiral_t2(cat):                                      # 3.3.1.3 Table VIII
    return ((20.0 if cat == "B" else 12.0, None), (8.0, None), (4.0, None))


ROLL_SPIRAL = ((0.5, None), (0.3, None), (0.15, None))   # 3.3.1.4, Categories B and C
PHUGOID_ZETA = ((0.04, None), (0.0, None), (None, None))  # 3.2.1.2
PHUGOID_T2 = ((None, None), (None, None), (55.0, None))


def probes(table):
    """(value, expected level) just inside and just outside every edge of a table."""
    def level(x):
        for lvl in (1, 2, 3):
            if all((lo is None or x >= lo) and (hi is None or x <= hi)
                   for lo, hi in table[lvl - 1:]):
                return lvl
        return 4
    out = []
    for lo, hi in table:
        for edge, inward in ((lo, +1), (hi, -1)):
            if edge is None:
                continue
            step = EPS * max(1.0, abs(edge))
            out += [(edge + inward * step, level(edge + inward * step)),
                    (edge - inward * step, level(edge - inward * step))]
    return out


# --- modes built directly ---------------------------------------------------

def oscillatory(name, zeta, omega):
    sigma = -zeta * omega
    wd = omega * math.sqrt(max(0.0, 1.0 - zeta ** 2))
    lam = complex(sigma, wd)
    return Mode(name=name, shape="oscillatory", eigenvalues=(lam, lam.conjugate()),
                natural_frequency_radps=omega, damping_ratio=zeta,
                time_constant_s=(1.0 / (zeta * omega)) if zeta > 0 else None,
                time_to_double_s=(LN2 / sigma) if sigma > 0 else None,
                time_to_half_s=(LN2 / -sigma) if sigma < 0 else None)


def real(name, lam):
    return Mode(name=name, shape="real", eigenvalues=(complex(lam),),
                natural_frequency_radps=None, damping_ratio=None,
                time_constant_s=-1.0 / lam if lam != 0 else None,
                time_to_double_s=LN2 / lam if lam > 0 else None,
                time_to_half_s=LN2 / -lam if lam < 0 else None)


def split(name, l1, l2):
    same_sign = l1 * l2 > 0
    wn = math.sqrt(l1 * l2) if same_sign else None
    zeta = -(l1 + l2) / (2.0 * wn) if same_sign else None
    slow = min((l1, l2), key=abs)
    grow = max(l1, l2)
    return Mode(name=name, shape="split", eigenvalues=(complex(l1), complex(l2)),
                natural_frequency_radps=wn, damping_ratio=zeta,
                time_constant_s=-1.0 / slow if slow < 0 else None,
                time_to_double_s=LN2 / grow if grow > 0 else None,
                time_to_half_s=LN2 / -slow if grow < 0 else None,
                note="split")


def lon(short_period=None, phugoid=None):
    return LongitudinalModes(short_period=short_period, phugoid=phugoid, eigenvalues=())


def lat(roll=None, dutch=None, spiral=None, roll_spiral=None):
    return LateralModes(roll_subsidence=roll, spiral=spiral, dutch_roll=dutch,
                        roll_spiral=roll_spiral, eigenvalues=())


def check(grade, parameter):
    (found,) = [c for c in grade.checks if c.parameter == parameter]
    return found


GOOD_PHUGOID = oscillatory("phugoid", 0.1, 0.05)


# --- spec validation ----------------------------------------------------------

def test_invalid_class_raises():
    with pytest.raises(ValueError, match=r"expected aircraft class one of I, II-C, II-L, III, IV, got 'V'"):
        FlyingQualitiesSpec("V", "A")


@pytest.mark.parametrize("bad", ["II", "iv", "", None])
def test_other_invalid_classes_raise(bad):
    with pytest.raises(ValueError, match="expected aircraft class"):
        FlyingQualitiesSpec(bad, "A")


@pytest.mark.parametrize("bad", ["D", "a", "", None])
def test_invalid_category_raises(bad):
    with pytest.raises(ValueError, match=r"expected flight phase category one of A, B, C, got"):
        FlyingQualitiesSpec("IV", bad)


def test_flight_phase_must_belong_to_category():
    FlyingQualitiesSpec("IV", "A", "CO")
    FlyingQualitiesSpec("II-L", "C", "PA")
    with pytest.raises(ValueError, match="expected flight phase one of"):
        FlyingQualitiesSpec("IV", "A", "PA")


def test_level_bounds_rejects_bad_level():
    with pytest.raises(ValueError, match="expected level one of 1, 2, 3"):
        level_bounds(FlyingQualitiesSpec("IV", "A"), level=4)


def test_n_alpha_must_be_positive():
    with pytest.raises(ValueError, match="n_alpha_g_per_rad > 0"):
        grade_longitudinal(lon(oscillatory("short_period", 0.5, 3.0)), -1.0, FlyingQualitiesSpec("IV", "A"))


# --- level_bounds against the transcription, every class, category, level ------

@pytest.mark.parametrize("cls,cat", CLASS_CATEGORY)
@pytest.mark.parametrize("level", [1, 2, 3])
def test_level_bounds_values(cls, cat, level):
    i = level - 1
    b = level_bounds(FlyingQualitiesSpec(cls, cat), level)
    assert isinstance(b, Level1Bounds)
    omega = sp_omega(cls, cat)
    dr = dutch_roll(cls, cat)[i]
    assert (b.short_period_damping_min, b.short_period_damping_max) == sp_damping(cat)[i]
    assert (b.cap_min, b.cap_max) == sp_cap(cat)[i]
    assert b.short_period_frequency_min_radps == (None if omega is None else omega[i][0])
    assert b.phugoid_damping_min == PHUGOID_ZETA[i][0]
    assert b.phugoid_time_to_double_min_s == PHUGOID_T2[i][0]
    assert b.roll_time_constant_max_s == roll_tau(cls, cat)[i][1]
    assert (b.dutch_roll_damping_min, b.dutch_roll_zeta_omega_min_radps,
            b.dutch_roll_frequency_min_radps) == dr
    assert b.spiral_time_to_double_min_s == spiral_t2(cat)[i][0]
    assert b.roll_spiral_zeta_omega_min_radps == (math.inf if cat == "A" else ROLL_SPIRAL[i][0])


def test_level_bounds_default_is_level_1_and_co_ga_row():
    spec = FlyingQualitiesSpec("IV", "A")
    assert level_bounds(spec) == level_bounds(spec, 1)
    co = level_bounds(FlyingQualitiesSpec("IV", "A", "GA"))
    assert (co.dutch_roll_damping_min, co.dutch_roll_zeta_omega_min_radps,
            co.dutch_roll_frequency_min_radps) == (0.4, 0.4, 1.0)
    assert co.flight_phase == "GA"
    # The CO/GA row is Class IV's only.
    assert level_bounds(FlyingQualitiesSpec("I", "A", "CO")).dutch_roll_damping_min == 0.19


# --- boundaries, mode by mode, every class and category ----------------------------

@pytest.mark.parametrize("cls,cat", CLASS_CATEGORY)
def test_short_period_damping_boundaries(cls, cat):
    spec = FlyingQualitiesSpec(cls, cat)
    for zeta, expected in probes(sp_damping(cat)):
        # ω and CAP comfortably Level 1 so ζ alone sets the level.
        sp, _ = grade_longitudinal(lon(oscillatory("short_period", zeta, 3.0), GOOD_PHUGOID), 9.0, spec)
        assert check(sp, "damping_ratio").level == expected, zeta
        assert sp.level == expected, zeta


@pytest.mark.parametrize("cls,cat", CLASS_CATEGORY)
def test_short_period_cap_boundaries(cls, cat):
    spec = FlyingQualitiesSpec(cls, cat)
    omega = 3.0
    for cap, expected in probes(sp_cap(cat)):
        sp, _ = grade_longitudinal(lon(oscillatory("short_period", 0.6, omega)), omega ** 2 / cap, spec)
        assert check(sp, "cap").value == pytest.approx(cap)
        assert check(sp, "cap").level == expected, cap
        assert sp.level == expected, cap


@pytest.mark.parametrize("cls,cat", CLASS_CATEGORY)
def test_short_period_frequency_floor_boundaries(cls, cat):
    spec = FlyingQualitiesSpec(cls, cat)
    table = sp_omega(cls, cat)
    if table is None:                         # Category B: Figure 2 has no floor
        sp, _ = grade_longitudinal(lon(oscillatory("short_period", 0.6, 0.1)), 0.01, spec)
        assert [c.parameter for c in sp.checks] == ["damping_ratio", "cap"]
        return
    for omega, expected in probes(table):
        # CAP held at 1.0 (Level 1) so the floor alone sets the check.
        sp, _ = grade_longitudinal(lon(oscillatory("short_period", 0.6, omega)), omega ** 2, spec)
        assert check(sp, "natural_frequency_radps").level == expected, omega
        assert sp.level == expected, omega


@pytest.mark.parametrize("cls,cat", CLASS_CATEGORY)
def test_phugoid_damping_boundaries(cls, cat):
    spec = FlyingQualitiesSpec(cls, cat)
    for zeta, expected in probes(PHUGOID_ZETA):
        if zeta < 0:
            # An unstable phugoid: its T2 (slow here) decides Level 3.
            expected = 3
        _, ph = grade_longitudinal(lon(phugoid=oscillatory("phugoid", zeta, 0.05)), None, spec)
        assert ph.level == expected, zeta


@pytest.mark.parametrize("cls,cat", CLASS_CATEGORY)
def test_phugoid_time_to_double_boundaries(cls, cat):
    spec = FlyingQualitiesSpec(cls, cat)
    omega = 0.05
    for t2, expected in probes(PHUGOID_T2):
        zeta = -(LN2 / t2) / omega            # unstable pair doubling in t2
        _, ph = grade_longitudinal(lon(phugoid=oscillatory("phugoid", zeta, omega)), None, spec)
        assert check(ph, "time_to_double_s").value == pytest.approx(t2)
        assert check(ph, "time_to_double_s").level == expected, t2
        assert ph.level == max(3, expected), t2
        assert ph.margin < 0


@pytest.mark.parametrize("cls,cat", CLASS_CATEGORY)
def test_roll_time_constant_boundaries(cls, cat):
    spec = FlyingQualitiesSpec(cls, cat)
    for tau, expected in probes(roll_tau(cls, cat)):
        roll, _, _, _ = grade_lateral(lat(roll=real("roll_subsidence", -1.0 / tau)), spec)
        assert check(roll, "time_constant_s").value == pytest.approx(tau)
        assert roll.level == expected, tau


@pytest.mark.parametrize("cls,cat", CLASS_CATEGORY)
@pytest.mark.parametrize("which", [0, 1, 2])
def test_dutch_roll_boundaries(cls, cat, which):
    spec = FlyingQualitiesSpec(cls, cat)
    rows = dutch_roll(cls, cat)
    parameter = ("damping_ratio", "zeta_omega", "natural_frequency_radps")[which]
    table = tuple((row[which], None) for row in rows)
    for x, expected in probes(table):
        if which == 0:
            zeta, omega = x, 5.0
        elif which == 1:
            zeta, omega = 0.5, x / 0.5
        else:
            zeta, omega = 0.5, x
        if cls == "III" and which == 1:
            zeta, omega = 0.6, x / 0.6        # keep clear of the Class III ζd = 0.7 relief
        _, dr, _, _ = grade_lateral(lat(dutch=oscillatory("dutch_roll", zeta, omega)), spec)
        assert check(dr, parameter).level == expected, (parameter, x)


@pytest.mark.parametrize("cls,cat", CLASS_CATEGORY)
def test_spiral_time_to_double_boundaries(cls, cat):
    spec = FlyingQualitiesSpec(cls, cat)
    for t2, expected in probes(spiral_t2(cat)):
        _, _, sp, _ = grade_lateral(lat(spiral=real("spiral", LN2 / t2)), spec)
        assert check(sp, "time_to_double_s").value == pytest.approx(t2)
        assert sp.level == expected, t2


@pytest.mark.parametrize("cls", AIRCRAFT_CLASSES)
@pytest.mark.parametrize("cat", ["B", "C"])
def test_roll_spiral_boundaries(cls, cat):
    spec = FlyingQualitiesSpec(cls, cat)
    for zw, expected in probes(ROLL_SPIRAL):
        rs = oscillatory("roll_spiral", 0.5, zw / 0.5)
        roll, _, spiral, grade = grade_lateral(lat(roll_spiral=rs), spec)
        assert grade.level == expected, zw
        assert check(grade, "zeta_omega").value == pytest.approx(zw)
        assert roll.level is None and "roll_spiral" in roll.note
        assert spiral.level is None and "roll_spiral" in spiral.note


@pytest.mark.parametrize("cls", AIRCRAFT_CLASSES)
def test_roll_spiral_not_permitted_in_category_a(cls):
    rs = oscillatory("roll_spiral", 0.9, 2.0)          # ζω = 1.8, well above any minimum
    roll, _, spiral, grade = grade_lateral(lat(roll_spiral=rs), FlyingQualitiesSpec(cls, "A"))
    assert grade.level == 4
    assert "3.3.1.4" in grade.note
    assert grade.margin < 0
    assert roll.level is None and spiral.level is None


# --- spot values from the tables, stated outright ----------------------------------

@pytest.mark.parametrize("spec,zeta,expected", [
    (("IV", "A"), 0.351, 1), (("IV", "A"), 0.349, 2), (("IV", "A"), 1.299, 1), (("IV", "A"), 1.301, 2),
    (("IV", "A"), 0.251, 2), (("IV", "A"), 0.249, 3), (("IV", "A"), 1.999, 2), (("IV", "A"), 2.001, 3),
    (("IV", "A"), 0.151, 3), (("IV", "A"), 0.149, 4), (("IV", "A"), 5.0, 3),
    (("I", "B"), 0.301, 1), (("I", "B"), 0.299, 2), (("I", "B"), 1.999, 1), (("I", "B"), 2.001, 3),
    (("I", "B"), 0.199, 3), (("III", "C"), 0.349, 2),
])
def test_short_period_damping_spot_values(spec, zeta, expected):
    sp, _ = grade_longitudinal(lon(oscillatory("short_period", zeta, 3.0)), 9.0, FlyingQualitiesSpec(*spec))
    assert sp.level == expected


@pytest.mark.parametrize("spec,tau,expected", [
    (("II-C", "C"), 1.01, 2), (("II-L", "C"), 1.01, 1), (("II-C", "A"), 1.01, 1),
    (("IV", "A"), 1.41, 3), (("III", "B"), 3.01, 3), (("I", "C"), 10.01, 4),
])
def test_roll_spot_values(spec, tau, expected):
    # II-C in Category C is the spec's split of the report's lumped Class II row.
    roll, _, _, _ = grade_lateral(lat(roll=real("roll_subsidence", -1.0 / tau)), FlyingQualitiesSpec(*spec))
    assert roll.level == expected


@pytest.mark.parametrize("spec,t2,expected", [
    (("IV", "A"), 12.1, 1), (("IV", "A"), 11.9, 2), (("IV", "C"), 12.1, 1), (("III", "A"), 12.1, 1),
    (("I", "B"), 19.9, 2), (("I", "B"), 8.1, 2), (("II-L", "C"), 7.9, 3), (("IV", "A"), 3.9, 4),
])
def test_spiral_spot_values(spec, t2, expected):
    # Table VIII is by Category: 12 s in A and C, 20 s in B; 8 s at Level 2 throughout.
    _, _, sp, _ = grade_lateral(lat(spiral=real("spiral", LN2 / t2)), FlyingQualitiesSpec(*spec))
    assert sp.level == expected


def test_dutch_roll_level3_minimum_is_zero_not_report_value():
    # Report table 7 has ζd >= 0.02 at Level 3; Table VI has 0.
    _, dr, _, _ = grade_lateral(lat(dutch=oscillatory("dutch_roll", 0.01, 2.0)), FlyingQualitiesSpec("IV", "A"))
    assert check(dr, "damping_ratio").level == 3
    _, dr, _, _ = grade_lateral(lat(dutch=oscillatory("dutch_roll", -0.01, 2.0)), FlyingQualitiesSpec("IV", "A"))
    assert dr.level == 4


def test_dutch_roll_category_c_land_based_zeta_omega_is_0_10():
    # Report table 7 has 0.15 for II-L/III in Category C; Table VI has 0.10.
    dr_mode = oscillatory("dutch_roll", 0.2, 0.6)                 # ζω = 0.12
    _, dr, _, _ = grade_lateral(lat(dutch=dr_mode), FlyingQualitiesSpec("II-L", "C"))
    assert dr.level == 1
    _, dr, _, _ = grade_lateral(lat(dutch=dr_mode), FlyingQualitiesSpec("II-C", "C"))
    assert check(dr, "zeta_omega").level == 2


def test_dutch_roll_co_ga_row():
    dr_mode = oscillatory("dutch_roll", 0.3, 3.0)
    _, general, _, _ = grade_lateral(lat(dutch=dr_mode), FlyingQualitiesSpec("IV", "A"))
    _, combat, _, _ = grade_lateral(lat(dutch=dr_mode), FlyingQualitiesSpec("IV", "A", "CO"))
    assert general.level == 1
    assert combat.level == 2 and combat.limiting == "damping_ratio"
    zw = check(combat, "zeta_omega")
    assert zw.level == 1 and zw.margin == pytest.approx((0.9 - 0.4) / 0.4) and zw.level1_bound == "zeta_omega >= 0.40"


def test_dutch_roll_class_iii_zeta_relief():
    # Table VI footnote: ζd = 0.7 is the most required of Class III.
    dr_mode = oscillatory("dutch_roll", 0.75, 0.42)                # ζω = 0.315 < 0.35
    _, iii, _, _ = grade_lateral(lat(dutch=dr_mode), FlyingQualitiesSpec("III", "A"))
    _, ii, _, _ = grade_lateral(lat(dutch=dr_mode), FlyingQualitiesSpec("II-L", "A"))
    assert iii.level == 1 and "footnote" in iii.note
    assert check(ii, "zeta_omega").level == 2


# --- the founding report's open-loop gradings (class IV, category A) ----------------

SPEC_IV_A = FlyingQualitiesSpec("IV", "A")


def report_condition(zsp, wsp, cap, zp, wp, zd, wd, lam_roll=None, lam_spiral=None):
    longitudinal = lon(oscillatory("short_period", zsp, wsp), oscillatory("phugoid", zp, wp))
    lateral = None
    if zd is not None:
        lateral = lat(roll=real("roll_subsidence", lam_roll), dutch=oscillatory("dutch_roll", zd, wd),
                      spiral=real("spiral", lam_spiral))
    return grade_condition(longitudinal, lateral, wsp ** 2 / cap, SPEC_IV_A)


def test_report_c1():
    g = report_condition(0.3039, 3.2338, 0.3720, 0.0849, 0.0525, 0.0945, 3.5290, -2.7014, -0.0547)
    assert isinstance(g, ConditionGrade)
    assert g.short_period.level == 2 and g.short_period.limiting == "damping_ratio"
    assert check(g.short_period, "cap").value == pytest.approx(0.3720)
    assert check(g.short_period, "cap").level == 1
    assert g.short_period.margin == pytest.approx((0.3039 - 0.35) / 0.35)
    assert g.phugoid.level == 1
    assert g.dutch_roll.level == 2
    assert g.roll_subsidence.level == 1
    assert check(g.roll_subsidence, "time_constant_s").value == pytest.approx(0.3702, abs=1e-4)
    assert g.roll_subsidence.margin == pytest.approx(1.0 - 0.3702, abs=1e-4)
    assert g.spiral.level == 1 and g.spiral.margin == 1.0
    assert g.roll_spiral is None
    assert g.level == 2


def test_report_c2():
    g = report_condition(0.2670, 2.6232, 0.3632, 0.0586, 0.0550, 0.0621, 3.0286, -1.9705, -0.0625)
    assert g.short_period.level == 2
    assert g.dutch_roll.level == 2
    assert g.roll_subsidence.level == 1
    assert check(g.roll_subsidence, "time_constant_s").value == pytest.approx(0.5075, abs=1e-4)
    assert g.spiral.level == 1
    assert g.level == 2


def test_report_c3_longitudinal_worse_than_level_3():
    g = report_condition(0.0960, 5.2320, 1.1483, 0.0705, 0.0335, None, None)
    assert g.short_period.level == 4
    assert check(g.short_period, "cap").level == 1
    assert g.dutch_roll.level is None and "not given" in g.dutch_roll.note
    assert g.roll_spiral is None
    assert g.level == 4


# --- shapes, instability, absence, margins --------------------------------------

def test_cap_not_graded_without_n_alpha():
    sp, _ = grade_longitudinal(lon(oscillatory("short_period", 0.5, 3.0)), None, SPEC_IV_A)
    assert [c.parameter for c in sp.checks] == ["damping_ratio", "natural_frequency_radps"]
    assert sp.level == 1 and "CAP not graded" in sp.note


def test_split_short_period_graded_on_zeta():
    sp, _ = grade_longitudinal(lon(split("short_period", -1.0, -4.0)), 4.0 / 1.0, SPEC_IV_A)
    assert check(sp, "damping_ratio").value == pytest.approx(1.25)
    assert check(sp, "natural_frequency_radps").value == pytest.approx(2.0)
    assert check(sp, "cap").value == pytest.approx(1.0)
    assert sp.level == 1 and "split" in sp.note                   # ζ = 1.25 <= 1.30


def test_split_short_period_levels():
    # Category A holds a split short period to the same ζ maximum, 1.30 at Level 1.
    within = grade_longitudinal(lon(split("short_period", -1.5, -2.0)), 3.0, SPEC_IV_A)[0]
    assert check(within, "damping_ratio").value == pytest.approx(3.5 / (2 * math.sqrt(3.0)))
    assert within.level == 1                                       # ζ = 1.0104
    over = grade_longitudinal(lon(split("short_period", -1.0, -6.0)), 6.0, SPEC_IV_A)[0]
    assert check(over, "damping_ratio").value == pytest.approx(7.0 / (2 * math.sqrt(6.0)))
    assert over.level == 2                                         # ζ = 1.4289 > 1.30
    wide = grade_longitudinal(lon(split("short_period", -0.5, -8.0)), 4.0, SPEC_IV_A)[0]
    assert check(wide, "damping_ratio").value == pytest.approx(2.125)
    assert wide.level == 3                                         # above the Level 2 maximum 2.0


def test_split_dutch_roll_note():
    _, dr, _, _ = grade_lateral(lat(dutch=split("dutch_roll", -1.0, -2.0)), SPEC_IV_A)
    assert check(dr, "natural_frequency_radps").value == pytest.approx(math.sqrt(2.0))
    assert check(dr, "zeta_omega").value == pytest.approx(1.5)
    assert dr.level == 1 and "split" in dr.note


@pytest.mark.parametrize("mode", [
    oscillatory("short_period", -0.05, 3.0),
    split("short_period", 0.5, -3.0),
    split("short_period", 0.5, 3.0),
])
def test_unstable_short_period_is_level_4(mode):
    sp, _ = grade_longitudinal(lon(mode), 9.0, SPEC_IV_A)
    assert sp.level == 4 and sp.margin < 0 and "unstable" in sp.note


def test_unstable_roll_root_is_level_4():
    roll, _, _, _ = grade_lateral(lat(roll=real("roll_subsidence", 0.2)), SPEC_IV_A)
    assert roll.level == 4 and roll.margin == -math.inf
    assert check(roll, "time_constant_s").value is None


def test_unstable_split_phugoid_graded_on_time_to_double():
    # Roots of opposite sign: no ζ, so Levels 1-2 fail and T2 decides Level 3.
    _, ph = grade_longitudinal(lon(phugoid=split("phugoid", LN2 / 100.0, -0.3)), None, SPEC_IV_A)
    assert ph.level == 3 and ph.limiting == "damping_ratio"
    _, ph = grade_longitudinal(lon(phugoid=split("phugoid", LN2 / 30.0, -0.3)), None, SPEC_IV_A)
    assert ph.level == 4 and ph.limiting == "time_to_double_s"


def test_margins_are_normalised_to_level_1():
    dr_mode = oscillatory("dutch_roll", 0.0945, 3.5290)
    _, dr, _, _ = grade_lateral(lat(dutch=dr_mode), SPEC_IV_A)
    assert check(dr, "damping_ratio").margin == pytest.approx((0.0945 - 0.19) / 0.19)
    assert check(dr, "zeta_omega").margin == pytest.approx((0.0945 * 3.529 - 0.35) / 0.35)
    assert check(dr, "natural_frequency_radps").margin == pytest.approx((3.529 - 1.0) / 1.0)
    assert dr.margin == pytest.approx((0.0945 - 0.19) / 0.19) and dr.limiting == "damping_ratio"
    sp, _ = grade_longitudinal(lon(oscillatory("short_period", 1.2, 3.0)), 9.0 / 3.0, SPEC_IV_A)
    # Band: the nearer edge of 0.35 <= ζ <= 1.30 and of 0.28 <= CAP <= 3.6.
    assert check(sp, "damping_ratio").margin == pytest.approx((1.30 - 1.2) / 1.30)
    assert check(sp, "cap").margin == pytest.approx((3.6 - 3.0) / 3.6)
    assert check(sp, "damping_ratio").level1_bound == "0.35 <= damping_ratio <= 1.30"
    assert check(sp, "cap").level1_bound == "0.28 <= cap <= 3.60"


def test_spiral_margin_on_growth_rate():
    _, _, slow, _ = grade_lateral(lat(spiral=real("spiral", LN2 / 24.0)), SPEC_IV_A)
    _, _, fast, _ = grade_lateral(lat(spiral=real("spiral", LN2 / 6.0)), SPEC_IV_A)
    _, _, stable, _ = grade_lateral(lat(spiral=real("spiral", -0.05)), SPEC_IV_A)
    assert slow.margin == pytest.approx(0.5)                      # 1 - 12/24
    assert fast.margin == pytest.approx(-1.0)                     # 1 - 12/6
    assert stable.margin == 1.0 and stable.checks[0].value == math.inf and "stable" in stable.note


def test_absent_modes_and_axes():
    sp, ph = grade_longitudinal(None, None, SPEC_IV_A)
    assert sp.level is None and sp.margin is None and sp.checks == () and sp.note
    roll, dr, spiral, rs = grade_lateral(None, SPEC_IV_A)
    assert roll.level is None and dr.level is None and spiral.level is None and rs is None
    _, ph = grade_longitudinal(lon(oscillatory("short_period", 0.5, 3.0)), 9.0, SPEC_IV_A)
    assert ph.level is None and "not identified" in ph.note
    roll, dr, spiral, rs = grade_lateral(lat(dutch=oscillatory("dutch_roll", 0.3, 3.0)), SPEC_IV_A)
    assert roll.level is None and spiral.level is None and dr.level == 1 and rs is None
    assert grade_condition(None, None, None, SPEC_IV_A).level is None


def test_condition_takes_worst_graded_mode():
    g = grade_condition(None, lat(roll=real("roll_subsidence", -1.0 / 1.2), dutch=oscillatory("dutch_roll", 0.3, 3.0),
                                  spiral=real("spiral", -0.01)), None, SPEC_IV_A)
    assert g.short_period.level is None and "not given" in g.short_period.note
    assert g.roll_subsidence.level == 2 and g.level == 2


def test_mode_note_is_carried():
    sp = split("short_period", -1.5, -2.0)
    grade, _ = grade_longitudinal(lon(sp), 3.0, SPEC_IV_A)
    assert grade.note.startswith("split")


def test_roll_mode_without_roots_uses_its_time_constant():
    given = Mode(name="roll_subsidence", shape="real", eigenvalues=(), natural_frequency_radps=None,
                 damping_ratio=None, time_constant_s=1.2, time_to_double_s=None, time_to_half_s=None)
    roll, _, _, _ = grade_lateral(lat(roll=given), SPEC_IV_A)
    assert roll.level == 2
    missing = Mode(name="roll_subsidence", shape="real", eigenvalues=(), natural_frequency_radps=None,
                   damping_ratio=None, time_constant_s=None, time_to_double_s=None, time_to_half_s=None)
    roll, _, _, _ = grade_lateral(lat(roll=missing), SPEC_IV_A)
    assert roll.level == 4
