"""The equivalent systems' grading, records and fits, written against the survivors of the
``equivalent_systems`` mutation part (benchmarks/results/mutation_survivors.md).

Fast: the closed loop is seed_fighter_full at C1 (its 20 rad/s actuators and 1 s yaw washout)
with hand-chosen dampers, re-identified by the check (no solve); the fits are the package's own.
"""

import dataclasses

import numpy as np
import pytest

from fcs_design.qualities.equivalent_systems import (
    MUAD_ENVELOPES, MuadBreach, MuadVerdict, condition_equivalents, fit_frequencies, fit_lateral, fit_pitch,
    fit_roll, lateral_loes, muad_check, pitch_loes, roll_loes)
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec

CLASS_IV_A = FlyingQualitiesSpec("IV", "A")
# dampers of the right sign (each adds damping to its mode) making every mode Level 1 at C1
DAMPED = {"K_q": 0.2, "K_p": 0.1, "K_r": 0.5}


@pytest.fixture(scope="module")
def c1():
    """(problem, longitudinal model, lateral model) of seed_fighter_full at C1."""
    from fcs_design.io.problem import load_problem
    from fcs_design.qualities.analysis import build_models

    problem = load_problem("problems/seed_fighter_full.yaml")
    lon, lat, *_ = build_models(problem, problem.conditions[0])
    return problem, lon, lat


def _closed(c1, gains=DAMPED, elements=None):
    from fcs_design.design.verify import check_condition

    problem, lon, lat = c1
    return check_condition("C1", lon, lat, gains, problem.flying_qualities,
                           problem.loop if elements is None else elements).closed_loop


@pytest.fixture(scope="module")
def damped(c1):
    """(the closed loop's ModalAnalysis, its graded equivalents)."""
    modal = _closed(c1)
    return modal, condition_equivalents(modal, c1[0].flying_qualities)


def _response(modal, axis, output, surface):
    model = getattr(modal, axis)
    C = np.eye(len(model.states))[model.states.index(output)]
    return (model.A, model.B[:, model.inputs.index(surface)], C, 0.0)


# --- the MUAD verdict's summary (results.json) ------------------------------------------

def test_the_summary_gives_each_breached_bound_its_frequencies_and_its_largest_excess():
    w = fit_frequencies()
    h = roll_loes(w, 2.0, 1.5, 0.05)
    # 0.1 s of unmodelled delay breaches only the lower phase bound (the last of the four)
    verdict = muad_check(w, h * np.exp(-1j * 0.1 * w), h)
    [entry] = verdict.summary()["breaches"]
    hits = [b for b in verdict.breaches if b.bound == "phase_lower"]
    assert entry["bound"] == "phase_lower" and len(hits) == 5
    assert entry["frequencies_radps"] == [round(b.frequency_radps, 4) for b in hits]
    worst = max(hits, key=lambda b: abs(b.mismatch - b.limit))      # the largest excess: at 10 rad/s
    assert worst.frequency_radps == pytest.approx(10.0)
    assert entry["worst_frequency_radps"] == 10.0
    # 0.1 s of delay at 10 rad/s is −57.3° of phase against the bound's −44°
    assert entry["worst_mismatch"] == pytest.approx(-np.degrees(1.0), abs=1e-4)
    assert entry["worst_mismatch"] == round(worst.mismatch, 4) and entry["worst_limit"] == round(worst.limit, 4)
    assert verdict.summary()["within"] is False


def test_the_summary_rounds_to_four_decimals_and_picks_the_largest_excess_not_the_largest_sum():
    # made-up breaches: the excess |mismatch − limit| is 5° at 1.23456789 rad/s and 15° at 2.34567891
    a = MuadBreach("phase_lower", 1.23456789, -30.123456789, -25.123456789)
    b = MuadBreach("phase_lower", 2.34567891, -20.987654321, -5.987654321)
    g = MuadBreach("gain_lower", 3.45678912, -4.56789123, -1.23456789)
    summary = MuadVerdict(False, (a, g, b)).summary()
    assert [e["bound"] for e in summary["breaches"]] == ["gain_lower", "phase_lower"]   # MUAD_ENVELOPES order
    gain, phase = summary["breaches"]
    assert phase["frequencies_radps"] == [1.2346, 2.3457]
    assert phase["worst_frequency_radps"] == 2.3457
    assert phase["worst_mismatch"] == -20.9877 and phase["worst_limit"] == -5.9877
    assert gain == {"bound": "gain_lower", "frequencies_radps": [3.4568], "worst_frequency_radps": 3.4568,
                    "worst_mismatch": -4.5679, "worst_limit": -1.2346}
    assert list(MUAD_ENVELOPES)[0] == "gain_upper"          # the first bound, unbreached here, is skipped


# --- a fitted equivalent reproduces the response it was fitted to ------------------------

def test_a_fitted_first_order_roll_equivalent_is_the_response_it_fits():
    w = fit_frequencies()
    fit = fit_roll(lambda w: roll_loes(w, -3.0, 2.0, 0.04))
    assert fit.gain == pytest.approx(-3.0, rel=1e-4) and fit.roll_time_constant_s == pytest.approx(0.5, rel=1e-4)
    assert np.allclose(fit.response(w), roll_loes(w, -3.0, 2.0, 0.04), rtol=1e-4)
    # at the roll root's frequency the first-order lag is −45° less the delay's phase
    assert np.degrees(np.angle(-fit.response(2.0))) == pytest.approx(-45.0 - np.degrees(0.08), abs=0.01)


@pytest.mark.parametrize("rate_output", [True, False])
def test_a_fitted_lateral_equivalent_is_the_response_it_fits_in_its_own_form(rate_output):
    w = fit_frequencies()
    params = (20.0, 0.25, 2.5, 0.02, 1.5, 0.2, 3.0, 0.06)
    target = lateral_loes(w, *params, rate_output=rate_output)
    fit = fit_lateral(lambda w: lateral_loes(w, *params, rate_output=rate_output), inv_spiral_time_constant_per_s=0.02,
                      rate_output=rate_output)
    assert fit.rate_output is rate_output
    assert np.allclose(fit.response(w), target, rtol=1e-4)
    # the roll-rate form is s times the bank-angle form: p = s φ
    assert np.allclose(lateral_loes(w, *params, rate_output=True), 1j * w * lateral_loes(w, *params, rate_output=False))


# --- the grades of the equivalents --------------------------------------------------------

def test_the_pitch_equivalent_is_graded_on_the_short_period_damping_and_cap_rows():
    from fcs_design.qualities.equivalent_systems import _pitch_level

    # MIL-F-8785C Table IV (Category A, Level 1): 0.35 <= ζsp <= 1.30 and 0.28 <= CAP <= 3.6
    assert _pitch_level(0.7, 1.0, CLASS_IV_A) == 1
    assert _pitch_level(0.25, 1.0, CLASS_IV_A) == 2           # ζsp below Level 1's 0.35
    assert _pitch_level(0.7, 0.2, CLASS_IV_A) == 2            # CAP below Level 1's 0.28
    assert _pitch_level(0.7, 5.0, CLASS_IV_A) == 2            # CAP above Level 1's 3.6


def test_the_first_order_roll_equivalent_is_graded_on_its_time_constant():
    from fcs_design.qualities.equivalent_systems import _roll_level

    # MIL-F-8785C Table VII, Class IV Category A: T_R <= 1.0 s Level 1, <= 1.4 s Level 2, <= 10 s Level 3
    assert [_roll_level(t, CLASS_IV_A) for t in (0.5, 1.2, 5.0, 12.0)] == [1, 2, 3, 4]


def test_the_modal_level_beside_an_equivalent_is_the_worse_of_the_levels_known():
    from fcs_design.qualities.equivalent_systems import _worst

    assert _worst(1, None, 3) == 3 and _worst(2, 1) == 2
    assert _worst(None, None) is None and _worst() is None


def test_a_damped_loop_has_its_pitch_and_dutch_roll_equivalents_level1_like_its_modes(damped):
    modal, eq = damped
    assert [axis for axis, _ in eq.items()] == ["pitch", "roll"]
    assert dict(eq.items()) == {"pitch": eq.pitch, "roll": eq.roll}
    pitch, roll = eq.pitch, eq.roll
    assert roll.form == "dutch_roll"
    # the equivalents are near the closed loop's own modes (a 20 rad/s actuator adds about 0.05 s)
    sp, dr = modal.short_period, modal.dutch_roll
    assert pitch.natural_frequency_radps == pytest.approx(sp.natural_frequency_radps, rel=0.15)
    assert pitch.cap == pytest.approx(pitch.natural_frequency_radps ** 2 / modal.longitudinal.n_alpha_g_per_rad)
    assert roll.dutch_roll_frequency_radps == pytest.approx(dr.natural_frequency_radps, rel=0.1)
    assert 0.02 < pitch.delay_s < 0.08 and 0.02 < roll.delay_s < 0.08
    assert pitch.level == roll.level == 1 and pitch.modal_level == 1 and roll.modal_level == 1
    assert roll.modal_roll_level == modal.grade.roll_subsidence.level
    assert roll.modal_dutch_roll_level == modal.grade.dutch_roll.level
    assert pitch.levels_agree and roll.levels_agree


def test_an_unknown_roll_form_is_refused_naming_the_forms(damped, c1):
    with pytest.raises(ValueError, match=r"roll_form must be one of \('dutch_roll', 'first_order'\)"):
        condition_equivalents(damped[0], c1[0].flying_qualities, roll_form="second_order")


def test_an_axis_without_its_model_or_surface_has_no_equivalent(damped, c1):
    modal, eq = damped
    spec = c1[0].flying_qualities
    lon_only = condition_equivalents(dataclasses.replace(modal, lateral=None, lateral_modes=None), spec)
    assert lon_only.roll is None and [a for a, _ in lon_only.items()] == ["pitch"]
    assert lon_only.pitch == eq.pitch
    lat_only = condition_equivalents(dataclasses.replace(modal, longitudinal=None, longitudinal_modes=None), spec)
    assert lat_only.pitch is None and [a for a, _ in lat_only.items()] == ["roll"]
    # a longitudinal model driven by another surface than the elevator: no q/δe to fit
    other = dataclasses.replace(modal.longitudinal, inputs=("canard",))
    assert condition_equivalents(dataclasses.replace(modal, longitudinal=other), spec).pitch is None
    other = dataclasses.replace(modal.lateral, inputs=tuple("spoiler" if s == "aileron" else s
                                                            for s in modal.lateral.inputs))
    assert condition_equivalents(dataclasses.replace(modal, lateral=other), spec).roll is None


def _with_short_period(modal, **changes):
    modes = modal.longitudinal_modes
    sp = None if changes.get("gone") else dataclasses.replace(modes.short_period, **changes)
    return dataclasses.replace(modal, longitudinal_modes=dataclasses.replace(modes, short_period=sp))


@pytest.mark.parametrize("changes", [{"gone": True}, {"damping_ratio": None}, {"natural_frequency_radps": None}],
                         ids=["no_short_period", "no_damping", "no_frequency"])
def test_the_pitch_equivalent_needs_no_modal_short_period_to_start_from(damped, c1, changes):
    """The modal short period is only a start: without it (or without its ζ or ω) the fit is the same."""
    modal, eq = damped
    pitch = condition_equivalents(_with_short_period(modal, **changes), c1[0].flying_qualities).pitch
    assert pitch.natural_frequency_radps == pytest.approx(eq.pitch.natural_frequency_radps, rel=1e-6)
    assert pitch.damping_ratio == pytest.approx(eq.pitch.damping_ratio, rel=1e-6)
    assert pitch.delay_s == pytest.approx(eq.pitch.delay_s, abs=1e-6) and pitch.level == eq.pitch.level


def test_without_identified_lateral_modes_the_fallback_says_why_in_its_note(damped, c1):
    modal, eq = damped
    modes = modal.lateral_modes
    unidentified = dataclasses.replace(modal, lateral_modes=dataclasses.replace(modes, dutch_roll=None))
    roll = condition_equivalents(unidentified, c1[0].flying_qualities).roll
    assert roll.form == "first_order"
    assert roll.note == ("first-order form: the closed loop has no identified roll, real spiral and oscillatory "
                         "Dutch-roll modes to start the Dutch-roll form from")
    # asked for the first-order form, it is no fallback: no note
    asked = condition_equivalents(modal, c1[0].flying_qualities, roll_form="first_order").roll
    assert asked.form == "first_order" and asked.note is None
    assert asked.roll_time_constant_s == pytest.approx(roll.roll_time_constant_s, rel=1e-9)


@pytest.fixture(scope="module")
def underdamped(c1):
    """The loop without its pitch damper: the short period's ζ about 0.3, below Level 1's 0.35."""
    modal = _closed(c1, {"K_q": 0.0, "K_p": 0.1, "K_r": 0.5})
    return modal, condition_equivalents(modal, c1[0].flying_qualities)


@pytest.mark.parametrize("which", ["damped", "underdamped"])
def test_the_pitch_record_is_the_fit_of_q_per_elevator_command_graded(which, request):
    from fcs_design.qualities.equivalent_systems import _pitch_level

    modal, eq = request.getfixturevalue(which)
    sp = modal.short_period
    fit = fit_pitch(_response(modal, "longitudinal", "q", "elevator"), start=(sp.damping_ratio, sp.natural_frequency_radps))
    p = eq.pitch
    assert (p.damping_ratio, p.natural_frequency_radps, p.inv_t_theta2_per_s, p.delay_s, p.mismatch) == pytest.approx(
        (fit.damping_ratio, fit.natural_frequency_radps, fit.inv_t_theta2_per_s, fit.delay_s, fit.mismatch), rel=1e-6)
    # CAP = ωsp² / n_α (MIL-F-8785C 3.2.2.1.1)
    assert p.cap == pytest.approx(fit.natural_frequency_radps ** 2 / modal.longitudinal.n_alpha_g_per_rad, rel=1e-6)
    assert p.delay_level == fit.delay_level == 1 and p.mismatch_noticeable == fit.mismatch_noticeable
    assert p.muad == fit.muad
    assert p.level == max(_pitch_level(p.damping_ratio, p.cap, CLASS_IV_A), p.delay_level)
    assert p.modal_level == modal.grade.short_period.level
    assert p.levels_agree == (p.level == p.modal_level)
    if which == "underdamped":      # ζsp below 0.35 by the equivalent and by the mode: Level 2 both
        assert p.damping_ratio < 0.35 and sp.damping_ratio < 0.35
        assert p.level == 2 and p.modal_level == 2 and p.levels_agree
    else:
        assert p.level == 1 and p.levels_agree


def test_the_first_order_roll_record_is_the_fit_of_p_per_aileron_command_graded(damped, c1):
    from fcs_design.qualities.equivalent_systems import _roll_level

    modal, _ = damped
    r = condition_equivalents(modal, c1[0].flying_qualities, roll_form="first_order").roll
    fit = fit_roll(_response(modal, "lateral", "p", "aileron"))
    assert (r.roll_time_constant_s, r.delay_s, r.mismatch) == pytest.approx(
        (fit.roll_time_constant_s, fit.delay_s, fit.mismatch), rel=1e-6)
    assert r.delay_level == fit.delay_level and r.mismatch_noticeable == fit.mismatch_noticeable
    assert r.muad == fit.muad and r.form == "first_order"
    assert r.level == max(_roll_level(r.roll_time_constant_s, CLASS_IV_A), r.delay_level)
    assert r.modal_level == modal.grade.roll_subsidence.level == 1
    assert r.levels_agree == (r.level == r.modal_level)


def _slow_roller():
    """A lateral airframe [β φ p r] rolling slowly (T_R 1.26 s: Level 2 in Class IV Category A) with a
    Dutch roll of Level 1 (ζd 0.31, ωd 2.1 rad/s) and a stable spiral; ideal surfaces, no laws."""
    from fcs_design.plant.linear_model import LinearModel
    from fcs_design.qualities.analysis import analyze_models

    A = np.array([[-0.6, 0.045, 0.0, -1.0], [0.0, 0.0, 1.0, 0.0], [-6.0, 0.0, -0.7, 0.6], [4.0, 0.0, -0.02, -0.8]])
    B = np.array([[0.0, 0.02], [0.0, 0.0], [8.0, 1.0], [0.2, -2.0]])
    lat = LinearModel("lateral", ("beta", "phi", "p", "r"), ("aileron", "rudder"), A, B)
    return analyze_models(None, lat, CLASS_IV_A)


@pytest.fixture(scope="module")
def undamped_dutch_roll(c1):
    """The loop without its yaw damper: the Dutch roll's ζd about 0.14, below Level 1's 0.19."""
    return _closed(c1, {"K_q": 0.2, "K_p": 0.1, "K_r": 0.0})


@pytest.mark.parametrize("which", ["damped", "undamped_dutch_roll", "slow_roller"])
def test_the_lateral_record_is_the_fit_of_p_per_aileron_command_graded_in_roll_and_dutch_roll(which, request):
    from fcs_design.qualities.equivalent_systems import _dutch_roll_level, _roll_level

    if which == "slow_roller":
        modal = _slow_roller()
    else:
        fixture = request.getfixturevalue(which)
        modal = fixture[0] if isinstance(fixture, tuple) else fixture
    r = condition_equivalents(modal, CLASS_IV_A).roll
    dr, roll, spiral = modal.dutch_roll, modal.roll_subsidence, modal.spiral
    fit = fit_lateral(_response(modal, "lateral", "p", "aileron"), inv_spiral_time_constant_per_s=-spiral.eigenvalues[0].real,
                      start={"inv_roll_per_s": -roll.eigenvalues[0].real, "dutch_roll_damping_ratio": dr.damping_ratio,
                             "dutch_roll_frequency_radps": dr.natural_frequency_radps})
    assert r.form == "dutch_roll" and r.spiral_fixed
    got = (r.roll_time_constant_s, r.dutch_roll_damping_ratio, r.dutch_roll_frequency_radps, r.numerator_damping_ratio,
           r.numerator_frequency_radps, r.inv_spiral_time_constant_per_s, r.delay_s, r.mismatch)
    want = (fit.roll_time_constant_s, fit.dutch_roll_damping_ratio, fit.dutch_roll_frequency_radps,
            fit.numerator_damping_ratio, fit.numerator_frequency_radps, fit.inv_spiral_time_constant_per_s, fit.delay_s,
            fit.mismatch)
    assert got == pytest.approx(want, rel=1e-6, abs=1e-9)
    # the spiral is the closed loop's own root, held fixed; ζd ωd is the product of the two
    assert r.inv_spiral_time_constant_per_s == pytest.approx(-spiral.eigenvalues[0].real, rel=1e-12)
    assert r.dutch_roll_zeta_omega_radps == pytest.approx(r.dutch_roll_damping_ratio * r.dutch_roll_frequency_radps)
    assert r.delay_level == fit.delay_level and r.mismatch_noticeable == fit.mismatch_noticeable and r.muad == fit.muad
    assert r.roll_level == _roll_level(r.roll_time_constant_s, CLASS_IV_A)
    assert r.dutch_roll_level == _dutch_roll_level(r.dutch_roll_damping_ratio, r.dutch_roll_frequency_radps,
                                                   dr.phi_beta_ratio, CLASS_IV_A)
    assert r.level == max(r.roll_level, r.dutch_roll_level, r.delay_level)
    g = modal.grade
    assert (r.modal_roll_level, r.modal_dutch_roll_level) == (g.roll_subsidence.level, g.dutch_roll.level)
    assert r.modal_level == max(g.roll_subsidence.level, g.dutch_roll.level)
    assert r.levels_agree == (r.level == r.modal_level)
    # which parameter sets the Level: the roll's, the Dutch roll's, or neither
    expected = {"damped": (1, 1), "undamped_dutch_roll": (1, 2), "slow_roller": (2, 1)}[which]
    assert (r.roll_level, r.dutch_roll_level) == expected and r.level == max(expected) == r.modal_level
    assert (g.roll_subsidence.level, g.dutch_roll.level) == expected


def test_a_roll_fit_reports_its_band_and_its_mismatch():
    fit = fit_roll(([3.0], [1.0, 2.0]))
    assert fit.n_frequencies == 20 and fit.band_radps == (0.1, 10.0)
    assert fit.mismatch == pytest.approx(0.0, abs=1e-12) and fit.inv_roll_time_constant_per_s == pytest.approx(2.0)


def test_the_lateral_equivalent_of_an_airframe_has_its_roll_numerator_and_its_modes():
    """Fitted to a four-state airframe's p/δa (no higher-order dynamics), the lateral LOES is exact:
    its numerator quadratic is the airframe's p/δa numerator over s (scipy's ss2tf), its poles the modes."""
    from scipy.signal import ss2tf

    modal = _slow_roller()
    r = condition_equivalents(modal, CLASS_IV_A).roll
    A, b, c, _ = _response(modal, "lateral", "p", "aileron")
    num, den = ss2tf(A, b.reshape(-1, 1), c.reshape(1, -1), np.zeros((1, 1)))
    num = np.trim_zeros(num[0], "f")
    assert len(num) == 4 and abs(num[-1]) < 1e-9 * abs(num[0])        # p = s φ: a zero at the origin
    quadratic = num[:3] / num[0]
    assert r.mismatch < 1e-9 and r.delay_s < 1e-6
    assert 2 * r.numerator_damping_ratio * r.numerator_frequency_radps == pytest.approx(quadratic[1], rel=1e-6)
    assert r.numerator_frequency_radps ** 2 == pytest.approx(quadratic[2], rel=1e-6)
    dr = modal.dutch_roll
    assert r.dutch_roll_damping_ratio == pytest.approx(dr.damping_ratio, rel=1e-6)
    assert r.dutch_roll_frequency_radps == pytest.approx(dr.natural_frequency_radps, rel=1e-6)
    assert r.roll_time_constant_s == pytest.approx(modal.roll_subsidence.time_constant_s, rel=1e-6)
    assert np.real(np.poly(np.linalg.eigvals(A))) == pytest.approx(den, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("zeta_p, w_p, tau", [(0.25, 2.5, 0.06), (-0.3, 0.8, 0.0), (1.5, 6.0, 0.12)])
def test_with_the_poles_and_the_delay_known_the_numerator_start_is_the_numerator(zeta_p, w_p, tau):
    """The lateral fit starts its numerator from linear least squares: exact when the poles and delay are."""
    from fcs_design.qualities.equivalent_systems import _numerator_start

    w = fit_frequencies()
    hos = lateral_loes(w, -7.0, zeta_p, w_p, 0.02, 1.5, 0.2, 3.0, tau)
    s = 1j * w
    den = (s + 0.02) * (s + 1.5) * (s * s + 2 * 0.2 * 3.0 * s + 9.0) / s        # p = s φ: the s moved down
    assert _numerator_start(w, hos, den, tau) == pytest.approx((zeta_p, w_p), rel=1e-9)


def test_a_numerator_with_zeros_either_side_of_the_origin_gives_no_start():
    from fcs_design.qualities.equivalent_systems import _numerator_start

    w = fit_frequencies()
    s = 1j * w
    den = (s + 1.5) * (s * s + 0.6 * s + 4.0)
    hos = 3.0 * (s - 1.0) * (s + 2.0) / den                                     # s² + s − 2: ωφ² < 0
    assert _numerator_start(w, hos, den, 0.0) is None


def test_the_lateral_fit_defaults_to_a_neutral_spiral_over_twenty_frequencies():
    h = lambda w: lateral_loes(w, 20.0, 0.25, 2.5, 0.0, 1.5, 0.2, 3.0, 0.06)    # noqa: E731
    fit = fit_lateral(h)
    assert fit.inv_spiral_time_constant_per_s == 0.0 and fit.spiral_fixed
    assert fit.n_frequencies == 20 and fit.band_radps == (0.1, 10.0) and fit.mismatch < 1e-9
    assert fit.delay_s == pytest.approx(0.06, abs=1e-6)


def test_a_state_space_response_takes_its_feedthrough_and_must_be_siso():
    from fcs_design.qualities.equivalent_systems import frequency_response

    A, B, C, D = [[-2.0]], [[3.0]], [[1.0]], [[0.5]]                   # 0.5 + 3/(s + 2)
    w = np.array([0.0, 1.0, 10.0])
    assert np.allclose(frequency_response((A, B, C, D))(w), 0.5 + 3.0 / (1j * w + 2.0))
    with pytest.raises(ValueError, match=r"expected one input and one output, got B \(1, 2\), C \(1, 1\)"):
        frequency_response(([[-2.0]], [[3.0, 1.0]], [[1.0]], [[0.0, 0.0]]))
    with pytest.raises(ValueError, match=r"expected one input and one output, got B \(1, 1\), C \(2, 1\)"):
        frequency_response(([[-2.0]], [[3.0]], [[1.0], [2.0]], [[0.0], [0.0]]))


def test_the_closed_form_gain_start_is_the_mean_log_ratio():
    from fcs_design.qualities.equivalent_systems import _best_log_gain

    w = fit_frequencies()
    unit = roll_loes(w, 1.0, 2.0, 0.0)
    assert _best_log_gain(3.0 * unit, unit) == pytest.approx(np.log(3.0), rel=1e-12)
    assert _best_log_gain(-0.2 * unit, unit) == pytest.approx(np.log(0.2), rel=1e-12)


def test_a_fixed_inverse_t_theta2_must_be_positive():
    h = lambda w: pitch_loes(w, -4.0, 0.6, 3.0, 1.2, 0.08)      # noqa: E731
    with pytest.raises(ValueError, match=r"expected 1/T_theta2 > 0, got 0.0"):
        fit_pitch(h, inv_t_theta2_per_s=0.0)
    fit = fit_pitch(h, inv_t_theta2_per_s=1.2)
    assert fit.inv_t_theta2_fixed and fit.inv_t_theta2_per_s == 1.2 and fit.n_frequencies == 20
    assert fit.band_radps == (0.1, 10.0) and fit.mismatch < 1e-9 and fit.delay_s == pytest.approx(0.08, abs=1e-6)


def test_a_lead_is_no_negative_delay():
    """A response whose phase leads the first-order form (e^{+0.05 s}) fits with no delay at all:
    the equivalent delay is searched from 0 up, never below."""
    w = fit_frequencies()
    fit = fit_roll(lambda w: roll_loes(w, 2.0, 1.5, 0.0) * np.exp(0.05j * w))
    assert 0.0 <= fit.delay_s < 1e-12 and fit.delay_level == 1
    pitch = fit_pitch(lambda w: pitch_loes(w, -4.0, 0.6, 3.0, 1.2, 0.0) * np.exp(0.05j * w))
    assert 0.0 <= pitch.delay_s < 1e-12
    assert fit.mismatch > 0.0 and np.isfinite(fit.mismatch)
    assert w[0] == 0.1


def test_a_lateral_fit_with_added_dynamics_reports_where_it_leaves_the_envelopes():
    w = fit_frequencies()
    h = lambda w: lateral_loes(w, 20.0, 0.25, 2.5, 0.02, 1.5, 0.2, 3.0, 0.0) / (1.0 + 1j * w / 1.2)   # noqa: E731
    fit = fit_lateral(h, inv_spiral_time_constant_per_s=0.02)
    assert fit.muad == muad_check(w, h(w), fit.response(w))
    assert fit.muad.breaches and fit.mismatch_noticeable is True and not fit.muad.within
    assert fit.roll_time_constant_s == pytest.approx(1.0 / fit.inv_roll_time_constant_per_s, rel=1e-12)
    assert fit.band_radps == (0.1, 10.0) and fit.n_frequencies == 20
    clean = fit_lateral(lambda w: lateral_loes(w, 20.0, 0.25, 2.5, 0.02, 1.5, 0.2, 3.0, 0.0),
                        inv_spiral_time_constant_per_s=0.02)
    assert clean.mismatch_noticeable is False and clean.muad.within


class _LTI:
    """What frequency_response reads of a python-control system: its sizes, and its value at s."""

    def __init__(self, ninputs=1, noutputs=1):
        self.ninputs, self.noutputs = ninputs, noutputs

    def __call__(self, s):
        return 2.0 / (s + 4.0)


def test_every_form_of_a_system_gives_its_response_at_j_omega():
    from fcs_design.qualities.equivalent_systems import frequency_response

    w = np.array([0.5, 2.0, 8.0])
    expected = 2.0 / (1j * w + 4.0)
    assert np.allclose(frequency_response(([2.0], [1.0, 4.0]))(w), expected)          # (num, den)
    assert np.allclose(frequency_response([[0.0, 2.0], [1.0, 4.0]])(w), expected)     # a list, leading zero
    assert np.allclose(frequency_response(([1.0, 3.0], [1.0, 4.0]))(w), (1j * w + 3.0) / (1j * w + 4.0))
    assert np.allclose(frequency_response(lambda w: 2.0 / (1j * w + 4.0))(w), expected)   # called with ω
    assert np.allclose(frequency_response(_LTI())(w), expected)                          # called with s = jω
    assert np.allclose(frequency_response(([[-4.0]], [[2.0]], [[1.0]], 0.0))(w), expected)
    for form in (lambda w: 2.0 / (1j * w + 4.0), _LTI()):
        assert frequency_response(form)(2.0).shape == (1,)                 # one value: still a 1-d array
    with pytest.raises(ValueError, match="expected a SISO system, got 1 outputs x 2 inputs"):
        frequency_response(_LTI(ninputs=2))
    with pytest.raises(ValueError, match="expected a SISO system, got 3 outputs x 1 inputs"):
        frequency_response(_LTI(noutputs=3))
    with pytest.raises(TypeError, match=r"expected a callable, \(num, den\), \(A, B, C, D\) or a python-control "
                                        r"system, got tuple"):
        frequency_response((1.0, 2.0, 3.0))
    with pytest.raises(TypeError, match="got str"):
        frequency_response("1/(s + 4)")


def test_the_fitted_band_is_checked():
    assert len(fit_frequencies((0.1, 10.0), 2)) == 2
    for band, n in (((0.0, 10.0), 20), ((1.0, 1.0), 20), ((2.0, 1.0), 20), ((0.1, 10.0), 1)):
        with pytest.raises(ValueError, match=rf"expected 0 < low < high and n >= 2, got band \({band[0]}, "
                                             rf"{band[1]}\), n = {n}"):
            fit_frequencies(band, n)


def test_the_mismatch_is_twenty_per_db_squared_and_phase_weighted():
    from fcs_design.qualities.equivalent_systems import mismatch_cost

    w = fit_frequencies()
    h = roll_loes(w, 2.0, 1.5, 0.05)
    assert mismatch_cost(h, 10 ** (1 / 20) * h) == pytest.approx(20.0, rel=1e-9)          # 1 dB everywhere
    assert mismatch_cost(h, 10 ** (-2 / 20) * h) == pytest.approx(80.0, rel=1e-9)         # -2 dB: 20 · 4
    assert mismatch_cost(h, h * np.exp(1j * np.radians(5.0))) == pytest.approx(20.0 * 0.01745 * 25.0, rel=1e-9)


def test_a_response_that_is_not_finite_and_non_zero_at_every_frequency_is_refused():
    message = "^the response must be finite and non-zero at every fitted frequency$"
    w0 = fit_frequencies()[7]
    for bad in (lambda w: np.where(w == w0, np.inf, 1.0 / (1j * w + 1.0)),          # infinite at one frequency
                lambda w: np.where(w == w0, 0.0, 1.0 / (1j * w + 1.0)),             # zero at one
                lambda w: 1.0 / (1j * w[:-1] + 1.0)):                                # one value short
        with pytest.raises(ValueError, match=message):
            fit_roll(bad)
    assert fit_roll(([1.0], [1.0, 1.0]), n_frequencies=9).n_frequencies == 9


def test_a_fit_with_no_start_it_can_iterate_says_so():
    from fcs_design.qualities.equivalent_systems import _fit

    w = fit_frequencies()
    with pytest.raises(RuntimeError, match="^the equivalent-system fit failed from every start$"):
        _fit(w, roll_loes(w, 1.0, 1.0, 0.0), lambda w, sign, *p: np.full(len(w), np.nan), lambda x: tuple(x),
             [[0.0, 0.0]], [-1.0, -1.0], [1.0, 1.0])


@pytest.mark.slow        # about 1 s: the Padé states' modes identified, three fits
def test_an_equivalent_delay_of_level2_makes_the_lateral_form_level2_though_its_modes_are_level1(c1):
    """150 ms of transport delay (Padé order 3) in the damped loop: the lateral modes Level 1, the
    equivalent delays Level 2 (MIL-STD-1797A: τ <= 0.20 s), so the lateral equivalent's Level is 2."""
    problem = c1[0]
    modal = _closed(c1, elements=dataclasses.replace(problem.loop, delay_s=0.15, pade_order=3))
    eq = condition_equivalents(modal, problem.flying_qualities)
    lateral = eq.roll
    assert lateral.form == "dutch_roll"
    assert (lateral.roll_level, lateral.dutch_roll_level, lateral.delay_level) == (1, 1, 2)
    assert lateral.level == 2 and lateral.modal_level == 1 and not lateral.levels_agree


def test_without_the_modal_criteria_graded_the_equivalents_have_no_modal_level_to_agree_with(c1):
    """A problem grading only the spiral: the closed loop's modes have no grade; the equivalents still do."""
    from fcs_design.design.verify import check_condition

    problem, lon, lat = c1
    spiral_only = FlyingQualitiesSpec("IV", "A", criteria=("spiral",))
    modal = check_condition("C1", lon, lat, DAMPED, spiral_only, problem.loop).closed_loop
    assert modal.grade.short_period is None and modal.grade.roll_subsidence is None and modal.grade.dutch_roll is None
    eq = condition_equivalents(modal, problem.flying_qualities)
    assert eq.pitch.level == 1 and eq.pitch.modal_level is None and not eq.pitch.levels_agree
    assert eq.roll.level == 1 and (eq.roll.modal_roll_level, eq.roll.modal_dutch_roll_level, eq.roll.modal_level) == \
        (None, None, None) and not eq.roll.levels_agree
    first = condition_equivalents(modal, problem.flying_qualities, roll_form="first_order").roll
    assert first.modal_level is None and not first.levels_agree
