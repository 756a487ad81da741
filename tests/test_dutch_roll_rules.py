"""Table VI's Flight Phase CO/GA row and its φ/β rule, probed at their boundaries.

The expected values are written from MIL-F-8785C 3.3.1.1 directly:

* Class IV, Category A, Flight Phases CO and GA, Level 1: ζd ≥ 0.4, ζd·ωd ≥ 0.4 rad/s,
  ωd ≥ 1.0 rad/s; Levels 2 and 3 are the general rows (0.02 / 0.05 / 0.4 and 0 / – / 0.4).
* When ωd²|φ/β|d > 20 (rad/s)², the ζd·ωd minimum of Level 1, 2, 3 grows by
  0.014, 0.009, 0.005 × (ωd²|φ/β|d − 20); at Level 3 the increase alone is the minimum.
"""

import math

import numpy as np
import pytest

from fcs_design.qualities.criteria import grade_lateral
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec, level_bounds
from fcs_design.qualities.modes import LateralModes, Mode, identify_lateral

EPS = 1e-6
IV_A = FlyingQualitiesSpec("IV", "A")
IV_CO = FlyingQualitiesSpec("IV", "A", "CO")


def dutch(zeta, omega, phi_beta=None):
    lam = complex(-zeta * omega, omega * math.sqrt(1.0 - zeta ** 2))
    return Mode(name="dutch_roll", shape="oscillatory", eigenvalues=(lam, lam.conjugate()),
                natural_frequency_radps=omega, damping_ratio=zeta, time_constant_s=1.0 / (zeta * omega),
                time_to_double_s=None, time_to_half_s=math.log(2) / (zeta * omega),
                phi_beta_ratio=phi_beta)


def grade(mode, spec):
    modes = LateralModes(roll_subsidence=None, spiral=None, dutch_roll=mode, roll_spiral=None,
                         eigenvalues=mode.eigenvalues)
    return grade_lateral(modes, spec)[1]


def check(g, parameter):
    return next(c for c in g.checks if c.parameter == parameter)


# --- the CO/GA row -----------------------------------------------------------------

@pytest.mark.parametrize("phase", ["CO", "GA"])
def test_co_ga_row_level1_bounds(phase):
    b = level_bounds(FlyingQualitiesSpec("IV", "A", phase))
    assert (b.dutch_roll_damping_min, b.dutch_roll_zeta_omega_min_radps, b.dutch_roll_frequency_min_radps) \
        == (0.4, 0.4, 1.0)
    assert b.flight_phase == phase
    for level, row in ((2, (0.02, 0.05, 0.4)), (3, (0.0, None, 0.4))):
        b = level_bounds(FlyingQualitiesSpec("IV", "A", phase), level)
        assert (b.dutch_roll_damping_min, b.dutch_roll_zeta_omega_min_radps, b.dutch_roll_frequency_min_radps) == row


@pytest.mark.parametrize("phase", ["WD", "RR", "TF", "FF", None])
def test_other_category_a_phases_keep_the_general_row(phase):
    b = level_bounds(FlyingQualitiesSpec("IV", "A", phase))
    assert (b.dutch_roll_damping_min, b.dutch_roll_zeta_omega_min_radps) == (0.19, 0.35)


@pytest.mark.parametrize("zeta,expected", [(0.4 + EPS, 1), (0.4 - EPS, 2)])
def test_co_damping_boundary(zeta, expected):
    g = grade(dutch(zeta, 2.0, phi_beta=1.0), IV_CO)        # ω²|φ/β| = 4: no increase
    assert check(g, "damping_ratio").level == expected and g.level == expected


@pytest.mark.parametrize("omega,expected", [(1.0 + EPS, 1), (1.0 - EPS, 2)])
def test_co_frequency_boundary(omega, expected):
    g = grade(dutch(0.6, omega, phi_beta=1.0), IV_CO)
    assert check(g, "natural_frequency_radps").level == expected


def test_co_zeta_omega_floor_is_0_4():
    # ζd 0.42, ωd 0.95 -> ζω 0.399 < 0.4 (and ωd < 1): both Level 2
    g = grade(dutch(0.42, 0.95, phi_beta=1.0), IV_CO)
    assert check(g, "zeta_omega").level == 2 and check(g, "zeta_omega").level1_min == 0.4


def test_design_targets_accept_the_co_row():
    # It used to multiply a None ζd·ωd minimum (TypeError); the designer reads these bounds.
    from fcs_design.design.targets import design_targets

    t = design_targets(level_bounds(IV_CO), 0.10)
    assert t.dutch_roll_damping_min == pytest.approx(0.44)
    assert t.dutch_roll_zeta_omega_min_radps == pytest.approx(0.44)


def test_phase_must_belong_to_its_category():
    with pytest.raises(ValueError, match=r"flight phase one of .*\(Category B\)"):
        FlyingQualitiesSpec("IV", "B", "CO")
    assert FlyingQualitiesSpec("IV", "C", "PA").flight_phase == "PA"


# --- the φ/β rule --------------------------------------------------------------------

def omega_for(x, phi_beta):
    """ωd giving ωd²|φ/β|d = x."""
    return math.sqrt(x / phi_beta)


def test_rule_parameters_are_exposed_per_level():
    for level, slope in ((1, 0.014), (2, 0.009), (3, 0.005)):
        b = level_bounds(IV_A, level)
        assert b.dutch_roll_phi_beta_threshold_rad2ps2 == 20.0
        assert b.dutch_roll_zeta_omega_increase_s == slope
    b1, b3 = level_bounds(IV_A, 1), level_bounds(IV_A, 3)
    assert b1.dutch_roll_zeta_omega_required_radps(omega_for(50.0, 4.0), 4.0) == pytest.approx(0.35 + 0.014 * 30)
    assert b3.dutch_roll_zeta_omega_required_radps(omega_for(50.0, 4.0), 4.0) == pytest.approx(0.005 * 30)
    assert b1.dutch_roll_zeta_omega_required_radps(omega_for(19.99, 4.0), 4.0) == 0.35
    assert b3.dutch_roll_zeta_omega_required_radps(omega_for(19.99, 4.0), 4.0) is None


@pytest.mark.parametrize("x", [20.0 - 1e-4, 20.0 + 1e-4])
def test_threshold_boundary(x):
    # ζω just above 0.35: Level 1 while ω²|φ/β| <= 20, Level 2 as soon as the rule adds 0.014 (x - 20)
    phi_beta = 4.0
    omega = omega_for(x, phi_beta)
    zeta = (0.35 + 0.5e-6) / omega
    g = grade(dutch(zeta, omega, phi_beta), IV_A)
    zw = check(g, "zeta_omega")
    assert zw.level == (1 if x < 20.0 else 2)


@pytest.mark.parametrize("level,base,slope", [(1, 0.35, 0.014), (2, 0.05, 0.009), (3, 0.0, 0.005)])
def test_increased_minimum_boundary_at_each_level(level, base, slope):
    phi_beta, x = 5.0, 60.0                                  # 40 (rad/s)^2 above the threshold
    omega = omega_for(x, phi_beta)
    required = base + slope * (x - 20.0)
    for zeta_omega, meets in ((required * (1 + EPS), True), (required * (1 - EPS), False)):
        zw = check(grade(dutch(zeta_omega / omega, omega, phi_beta), IV_A), "zeta_omega")
        # meeting Level L's increased minimum gives Level L (or better); missing it gives worse than L
        assert (zw.level <= level) == meets, (zeta_omega, zw)


def test_increase_is_reported_in_bound_margin_and_note():
    phi_beta, x = 4.0, 50.0
    omega = omega_for(x, phi_beta)
    g = grade(dutch(0.6 / omega, omega, phi_beta), IV_A)    # ζω = 0.6 < 0.35 + 0.42 = 0.77
    zw = check(g, "zeta_omega")
    assert zw.level1_min == pytest.approx(0.77) and zw.level == 2
    assert zw.margin == pytest.approx((0.6 - 0.77) / 0.77)
    assert "zeta_omega >= 0.77" in zw.level1_bound
    assert "phi/beta" in g.note and "Table VI" in g.note


def test_rule_on_the_co_row_increases_its_0_4():
    phi_beta, x = 4.0, 50.0
    omega = omega_for(x, phi_beta)
    zw = check(grade(dutch(0.5, omega, phi_beta), IV_CO), "zeta_omega")
    assert zw.level1_min == pytest.approx(0.4 + 0.014 * 30)


def test_unknown_phi_beta_is_said_not_guessed():
    g = grade(dutch(0.3, 3.0, phi_beta=None), IV_A)
    assert check(g, "zeta_omega").level1_min == 0.35
    assert "not applied" in g.note


# --- |φ/β| from the eigenvector ------------------------------------------------------

def test_phi_beta_is_the_eigenvector_amplitude_ratio_and_unit_free():
    A = np.array([[-0.2953, 0.0382, 0.0, -1.0], [0.0, 0.0, 1.0, 0.0],
                  [-58.7003, -0.0314, -2.3503, -0.1932], [11.6716, 0.0063, -0.0711, -0.7778]])
    dr = identify_lateral(A).dutch_roll
    w, v = np.linalg.eig(A)
    k = int(np.argmin(np.abs(w - dr.eigenvalues[0])))
    assert dr.phi_beta_ratio == pytest.approx(abs(v[1, k] / v[0, k]), rel=1e-10)
    # β and φ both in degrees: the same ratio
    T = np.diag([180 / math.pi, 180 / math.pi, 1.0, 1.0])
    dr_deg = identify_lateral(T @ A @ np.linalg.inv(T)).dutch_roll
    assert dr_deg.phi_beta_ratio == pytest.approx(dr.phi_beta_ratio, rel=1e-10)
    # φ in degrees, β in radians would be a different ratio: the package's states are both rad
    T_mixed = np.diag([1.0, 180 / math.pi, 1.0, 1.0])
    assert identify_lateral(T_mixed @ A @ np.linalg.inv(T_mixed)).dutch_roll.phi_beta_ratio == \
        pytest.approx(dr.phi_beta_ratio * 180 / math.pi, rel=1e-10)


def test_the_phi_beta_increase_of_an_array_of_frequencies_is_the_scalar_one_at_each():
    """The figures draw the raised floor from one call on an array of ωd."""
    import numpy as np

    from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec, _increased_zeta_omega, level_bounds
    b = level_bounds(FlyingQualitiesSpec("IV", "A"))
    w = np.linspace(0.2, 8.0, 97)
    for ratio in (0.5, 4.1, 12.0):
        scalar = [b.dutch_roll_zeta_omega_required_radps(float(x), ratio) for x in w]
        assert np.array_equal(b.dutch_roll_zeta_omega_required_radps(w, ratio), np.array(scalar))
    # a Level that sets no ζd·ωd minimum: NaN below the threshold, the increase above it
    got = _increased_zeta_omega(None, 20.0, 0.014, w, 4.0)
    want = [_increased_zeta_omega(None, 20.0, 0.014, float(x), 4.0) for x in w]
    assert all((g != g) if v is None else g == v for g, v in zip(got, want))
