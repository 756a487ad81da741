"""Low-order equivalent systems: fits with known answers, input forms, grades, flags."""

import numpy as np
import pytest

from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec, level_bounds
from fcs_design.qualities.equivalent_systems import (
    delay_level, fit_frequencies, fit_pitch, fit_roll, frequency_response,
    mismatch_cost, pitch_loes, roll_loes)


def actuator(w, bandwidth_radps=20.0):
    return bandwidth_radps / (1j * w + bandwidth_radps)


@pytest.mark.parametrize("gain, zeta, omega, inv_t2, tau", [
    (-4.0, 0.6, 3.0, 1.2, 0.08),
    (2.0, 0.3, 1.0, 0.5, 0.15),
    (-10.0, 0.9, 8.0, 3.0, 0.02),
])
def test_pitch_fit_recovers_a_pure_low_order_system_with_delay(gain, zeta, omega, inv_t2, tau):
    fit = fit_pitch(lambda w: pitch_loes(w, gain, zeta, omega, inv_t2, tau))
    assert fit.gain == pytest.approx(gain, rel=1e-6)
    assert fit.damping_ratio == pytest.approx(zeta, rel=1e-6)
    assert fit.natural_frequency_radps == pytest.approx(omega, rel=1e-6)
    assert fit.inv_t_theta2_per_s == pytest.approx(inv_t2, rel=1e-6)
    assert fit.delay_s == pytest.approx(tau, abs=1e-6)
    assert fit.mismatch < 1e-8 and not fit.mismatch_noticeable
    assert fit.delay_level == delay_level(tau)


def test_pitch_fit_with_actuator_gives_delay_near_its_time_constant():
    # a 20 rad/s first-order actuator looks, below 10 rad/s, like a delay of about 1/20 s
    hos = lambda w: pitch_loes(w, -4.0, 0.6, 3.0, 1.2, 0.0) * actuator(w)  # noqa: E731
    fit = fit_pitch(hos)
    assert fit.delay_s == pytest.approx(1.0 / 20.0, abs=0.012)
    assert fit.damping_ratio == pytest.approx(0.6, abs=0.05)
    assert fit.natural_frequency_radps == pytest.approx(3.0, rel=0.03)
    assert fit.mismatch < 1.0 and fit.delay_level == 1
    # the reported mismatch is the cost of the reported parameters
    w = fit_frequencies()
    assert fit.mismatch == pytest.approx(mismatch_cost(hos(w), fit.response(w)), rel=1e-9)


def test_fixing_inv_t_theta2_keeps_it_and_costs_at_least_the_free_fit():
    hos = lambda w: pitch_loes(w, -4.0, 0.6, 3.0, 1.2, 0.0) * actuator(w)  # noqa: E731
    free = fit_pitch(hos)
    fixed = fit_pitch(hos, inv_t_theta2_per_s=2.0)
    assert fixed.inv_t_theta2_fixed and fixed.inv_t_theta2_per_s == 2.0
    assert fixed.mismatch >= free.mismatch - 1e-9
    exact = fit_pitch(lambda w: pitch_loes(w, 3.0, 0.5, 2.5, 0.9, 0.1), inv_t_theta2_per_s=0.9)
    assert exact.damping_ratio == pytest.approx(0.5, rel=1e-6) and exact.delay_s == pytest.approx(0.1, abs=1e-6)


def test_roll_fit_recovers_a_pure_first_order_system_with_delay():
    fit = fit_roll(lambda w: roll_loes(w, -6.0, 2.5, 0.12))
    assert fit.gain == pytest.approx(-6.0, rel=1e-6)
    assert fit.roll_time_constant_s == pytest.approx(0.4, rel=1e-6)
    assert fit.delay_s == pytest.approx(0.12, abs=1e-6)
    assert fit.delay_level == 2


def test_roll_fit_with_actuator():
    fit = fit_roll(lambda w: roll_loes(w, 5.0, 2.0, 0.0) * actuator(w))
    assert fit.delay_s == pytest.approx(0.05, abs=0.012)
    assert fit.roll_time_constant_s == pytest.approx(0.5, rel=0.1)


def test_every_input_form_gives_the_same_fit():
    import control   # a dependency of the package: imported, never skipped
    # q/δe = -4 (s + 1.2) / (s^2 + 3.6 s + 9) * 20/(s + 20), no delay
    num = np.polymul([-4.0, -4.8], [20.0])
    den = np.polymul([1.0, 3.6, 9.0], [1.0, 20.0])
    tf = control.tf(num, den)
    ss = control.tf2ss(tf)
    forms = [(num, den), tf, ss, (ss.A, ss.B, ss.C, ss.D),
             lambda w: pitch_loes(w, -4.0, 0.6, 3.0, 1.2, 0.0) * actuator(w)]
    fits = [fit_pitch(f) for f in forms]
    for f in fits[1:]:
        assert f.damping_ratio == pytest.approx(fits[0].damping_ratio, rel=1e-5)
        assert f.delay_s == pytest.approx(fits[0].delay_s, rel=1e-4)


def test_state_space_response_matches_transfer_function():
    A = np.array([[-1.0, 2.0, 0.0], [-2.0, -1.0, 1.0], [0.0, 0.0, -5.0]])
    B, C = np.array([0.0, 0.0, 5.0]), np.array([1.0, 0.0, 0.0])
    w = fit_frequencies()
    h = frequency_response((A, B, C, 0.0))(w)
    s = 1j * w
    expected = 2.0 * 5.0 / (((s + 1.0) ** 2 + 4.0) * (s + 5.0))
    assert np.allclose(h, expected, rtol=1e-12)


def test_mimo_and_bad_inputs_refused():
    with pytest.raises(ValueError, match="one input and one output"):
        frequency_response((np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2))))
    with pytest.raises(TypeError):
        frequency_response(3.0)
    with pytest.raises(ValueError, match="1/T_theta2"):
        fit_pitch(([1.0], [1.0, 1.0, 1.0]), inv_t_theta2_per_s=-1.0)


def test_added_dynamics_far_from_low_order_are_flagged():
    # a lightly damped 4 rad/s mode inside the band: no second-order LOES can hide it
    def hos(w):
        s = 1j * w
        return pitch_loes(w, -4.0, 0.6, 3.0, 1.2, 0.0) * 16.0 / (s * s + 0.4 * s + 16.0)
    fit = fit_pitch(hos)
    assert fit.mismatch > 10.0 and fit.mismatch_noticeable and not fit.muad.within
    # the breaches are near the added mode, where its resonance and phase swing are
    assert any(2.0 < b.frequency_radps < 8.0 for b in fit.muad.breaches)


def test_delay_levels_at_the_boundaries():
    assert [delay_level(t) for t in (0.0, 0.10, 0.1001, 0.20, 0.25, 0.2501)] == [1, 1, 2, 2, 3, 4]


def test_mismatch_weights_phase_as_the_standard():
    w = fit_frequencies()
    h = roll_loes(w, 1.0, 1.0, 0.0)
    rotated = h * np.exp(1j * np.radians(10.0))          # 10 deg everywhere, no gain error
    assert mismatch_cost(h, rotated) == pytest.approx(20.0 * 0.01745 * 100.0, rel=1e-9)


def test_seed_fighter_open_loop_pitch_equivalent_is_its_short_period():
    from fcs_design.io.problem import load_problem
    from fcs_design.qualities.analysis import analyze_problem

    analysis = analyze_problem(load_problem("problems/seed_fighter.yaml"))
    c3 = analysis.conditions[2]
    model, sp = c3.open_loop.longitudinal, c3.open_loop.longitudinal_modes.short_period
    fit = fit_pitch((model.A, model.B, np.eye(4)[model.states.index("q")], 0.0))
    # the bare airframe has no delay; at C3 the phugoid is far below the band
    assert fit.delay_s < 0.005 and fit.mismatch < 10.0 and fit.muad.within
    assert fit.damping_ratio == pytest.approx(sp.damping_ratio, rel=0.02)
    assert fit.natural_frequency_radps == pytest.approx(sp.natural_frequency_radps, rel=0.01)


def test_seed_fighter_augmented_pitch_loop_with_actuator_has_its_equivalent_delay():
    from fcs_design.design.verify import closed_loop
    from fcs_design.io.problem import load_problem
    from fcs_design.laws.closed_loop import Actuator, LoopElements
    from fcs_design.qualities.analysis import build_models

    problem = load_problem("problems/seed_fighter.yaml")
    lon, *_ = build_models(problem, problem.conditions[2])
    gains = {"K_q": 0.23}
    fits = []
    for elements in (LoopElements(), LoopElements(actuators=(Actuator("elevator", 20.0),))):
        loop = closed_loop(lon, gains, elements)
        C = np.eye(len(loop.states))[loop.states.index("q")]
        fits.append(fit_pitch((loop.A, loop.B[:, loop.inputs.index("elevator")], C, 0.0)))
    ideal, real = fits
    assert ideal.delay_s < 0.005 and ideal.delay_level == 1
    assert real.delay_s == pytest.approx(1.0 / 20.0, abs=0.012) and real.delay_level == 1
    assert real.damping_ratio == pytest.approx(ideal.damping_ratio, abs=0.05)


def test_condition_equivalents_grade_the_delay_a_modal_grade_cannot_see():
    """A 0.15 s transport delay in every loop: modes still Level 1, the equivalent delay Level 2."""
    import fcs_design as fd
    from fcs_design.design.verify import check_condition
    from fcs_design.laws.closed_loop import LoopElements
    from fcs_design.qualities.equivalent_systems import condition_equivalents
    problem = fd.load_problem("problems/seed_fighter.yaml")
    design = fd.solve(problem)
    c = design.outcome.analysis.conditions[0]
    bounds = problem.flying_qualities        # the equivalents are graded on its MIL-F-8785C rows
    plain = condition_equivalents(design.closed_loop["C1"], bounds)
    assert plain.pitch.delay_s < 0.02 and plain.pitch.levels_agree
    delayed = check_condition("C1", c.open_loop.longitudinal, c.open_loop.lateral, design.gains["C1"],
                              problem.flying_qualities, LoopElements(delay_s=0.15, pade_order=3))
    eq = condition_equivalents(delayed.closed_loop, bounds)
    assert 0.10 < eq.pitch.delay_s <= 0.20 and eq.pitch.delay_level == 2
    assert eq.pitch.level >= 2
    assert eq.pitch.modal_level == delayed.closed_loop.grade.short_period.level
    assert eq.pitch.levels_agree == (eq.pitch.modal_level == eq.pitch.level)


# --- MUAD envelopes --------------------------------------------------------------

def _envelope_tf(num, den, delay_s, w):
    """An envelope's transfer function at jω, evaluated here independently of the module."""
    s = 1j * np.asarray(w)
    return (num[0] * s**2 + num[1] * s + num[2]) / (den[0] * s**2 + den[1] * s + den[2]) * np.exp(delay_s * s)


def test_muad_bounds_are_the_envelope_transfer_functions_at_j_omega():
    from fcs_design.qualities.equivalent_systems import muad_bounds
    w = np.array([0.1, 0.5, 1.0, 2.5, 6.0, 10.0])
    tf = {"gain_upper": _envelope_tf((3.16, 31.61, 22.79), (1.0, 27.14, 1.84), 0.0, w),
          "gain_lower": _envelope_tf((0.0955, 9.92, 2.15), (1.0, 11.6, 4.95), 0.0, w),
          "phase_upper": _envelope_tf((68.89, 1100.12, -275.22), (1.0, 39.94, 9.99), 0.006, w),
          "phase_lower": _envelope_tf((475.32, 184100.0, 29456.1), (1.0, 11.66, 0.0389), -0.0072, w)}
    got = muad_bounds(w)
    for name in ("gain_upper", "gain_lower"):
        assert got[name] == pytest.approx(20 * np.log10(np.abs(tf[name])), abs=1e-9)
    for name in ("phase_upper", "phase_lower"):
        assert got[name] == pytest.approx(np.degrees(np.angle(tf[name])), abs=1e-9)
    # a few values written out, so a changed coefficient shows here too
    assert got["gain_upper"][0] == pytest.approx(16.93, abs=0.01)
    assert got["gain_lower"][3] == pytest.approx(-1.35, abs=0.01)
    assert got["phase_upper"][3] == pytest.approx(17.40, abs=0.01)
    assert got["phase_lower"][5] == pytest.approx(-44.17, abs=0.01)


def test_muad_envelopes_are_narrow_mid_band_and_widen_at_both_ends():
    from fcs_design.qualities.equivalent_systems import muad_bounds
    b = muad_bounds(fit_frequencies())
    assert np.all(b["gain_upper"] > 0) and np.all(b["gain_lower"] < 0)
    assert np.all(b["phase_upper"] > 0) and np.all(b["phase_lower"] < 0)
    mid = (fit_frequencies() > 1.5) & (fit_frequencies() < 4.5)
    assert np.all(b["gain_upper"][mid] < 1.8) and np.all(b["gain_lower"][mid] > -1.8)
    assert np.all(b["phase_upper"][mid] < 22) and np.all(b["phase_lower"][mid] > -23)
    for name in b:
        width = np.abs(b[name])
        assert width[0] > 2 * width[mid].min() and width[-1] > 1.3 * width[mid].min()


def test_a_large_added_lag_breaches_the_envelopes_a_pure_loes_does_not():
    from fcs_design.qualities.equivalent_systems import MUAD_ENVELOPES, muad_bounds
    pure = lambda w: pitch_loes(w, -4.0, 0.6, 3.0, 1.2, 0.05)  # noqa: E731
    assert fit_pitch(pure).muad.within and not fit_pitch(pure).mismatch_noticeable
    lagged = lambda w: pure(w) / (1.0 + 1j * w / 1.5)         # noqa: E731  a 1.5 rad/s lag
    # 1/Tθ2 fixed to the airframe's, as MIL-STD-1797A allows: a free zero moves to ~16 1/s and hides
    # most of a first-order lag (measured: M 1.5, within the envelopes)
    fit = fit_pitch(lagged, inv_t_theta2_per_s=1.2)
    assert fit.mismatch_noticeable and not fit.muad.within and fit.muad.breaches
    # each breach is real: the mismatch HOS/LOES there is beyond the bound named
    for b in fit.muad.breaches:
        w = np.array([b.frequency_radps])
        ratio = lagged(w)[0] / fit.response(w)[0]
        value = 20 * np.log10(abs(ratio)) if b.bound.startswith("gain") else np.degrees(np.angle(ratio))
        assert value == pytest.approx(b.mismatch, abs=1e-9)
        assert b.limit == pytest.approx(muad_bounds(w)[b.bound][0], abs=1e-9)
        assert (value > b.limit) if b.bound.endswith("upper") else (value < b.limit)
        assert b.bound in MUAD_ENVELOPES
    summary = fit.muad.summary()
    assert not summary["within"] and {e["bound"] for e in summary["breaches"]} == \
        {b.bound for b in fit.muad.breaches}
    # the first-order roll LOES cannot take a second pole either
    roll = fit_roll(lambda w: roll_loes(w, 2.0, 1.5, 0.02) / (1.0 + 1j * w / 1.5))
    assert roll.mismatch_noticeable and {b.bound for b in roll.muad.breaches} == {"gain_upper", "gain_lower"}
    assert fit_roll(lambda w: roll_loes(w, 2.0, 1.5, 0.02)).muad.within


def test_an_unmodelled_delay_in_the_mismatch_breaches_only_the_lower_phase_bound():
    from fcs_design.qualities.equivalent_systems import muad_check
    w = fit_frequencies()
    h = roll_loes(w, 2.0, 1.5, 0.0)
    assert muad_check(w, h * np.exp(-1j * 0.05 * w), h).within          # 29° at 10 rad/s: inside
    v = muad_check(w, h * np.exp(-1j * 0.12 * w), h)
    assert {b.bound for b in v.breaches} == {"phase_lower"}
    assert min(b.frequency_radps for b in v.breaches) > 2.0


# --- lateral LOES with the Dutch roll ------------------------------------------------

@pytest.mark.parametrize("params", [
    (20.0, 0.25, 2.5, 0.02, 1.5, 0.2, 3.0, 0.06),
    (-8.0, 0.4, 1.8, -0.01, 4.0, 0.1, 2.0, 0.12),     # negative K, divergent spiral
    (5.0, 0.15, 4.2, 0.05, 0.8, 0.35, 4.0, 0.0),
])
def test_lateral_fit_recovers_a_pure_lateral_loes_with_delay(params):
    from fcs_design.qualities.equivalent_systems import fit_lateral, lateral_loes
    k, zp, wp, spiral, inv_r, zd, wd, tau = params
    fit = fit_lateral(lambda w: lateral_loes(w, *params), inv_spiral_time_constant_per_s=spiral)
    assert fit.spiral_fixed and fit.inv_spiral_time_constant_per_s == spiral and fit.rate_output
    assert fit.gain == pytest.approx(k, rel=1e-5)
    assert fit.numerator_damping_ratio == pytest.approx(zp, rel=1e-5)
    assert fit.numerator_frequency_radps == pytest.approx(wp, rel=1e-5)
    assert fit.inv_roll_time_constant_per_s == pytest.approx(inv_r, rel=1e-5)
    assert fit.dutch_roll_damping_ratio == pytest.approx(zd, rel=1e-5)
    assert fit.dutch_roll_frequency_radps == pytest.approx(wd, rel=1e-5)
    assert fit.delay_s == pytest.approx(tau, abs=1e-6)
    assert fit.mismatch < 1e-8 and fit.muad.within and fit.delay_level == delay_level(tau)


def test_lateral_fit_with_a_free_spiral_also_recovers_a_pure_loes():
    from fcs_design.qualities.equivalent_systems import fit_lateral, lateral_loes
    params = (20.0, 0.25, 2.5, 0.05, 1.5, 0.2, 3.0, 0.06)
    fit = fit_lateral(lambda w: lateral_loes(w, *params), inv_spiral_time_constant_per_s=None)
    assert not fit.spiral_fixed and fit.mismatch < 1e-6
    assert fit.dutch_roll_frequency_radps == pytest.approx(3.0, rel=1e-4)
    assert fit.delay_s == pytest.approx(0.06, abs=1e-4)


def test_bank_angle_form_without_the_s_is_kept_and_recovers_its_own_loes():
    """rate_output=False is the form as written for φ/δa (module notes)."""
    from fcs_design.qualities.equivalent_systems import fit_lateral, lateral_loes
    params = (20.0, 0.25, 2.5, 0.02, 1.5, 0.2, 3.0, 0.06)
    phi = lambda w: lateral_loes(w, *params, rate_output=False)  # noqa: E731
    fit = fit_lateral(phi, inv_spiral_time_constant_per_s=0.02, rate_output=False)
    assert not fit.rate_output and fit.mismatch < 1e-8
    assert fit.dutch_roll_damping_ratio == pytest.approx(0.2, rel=1e-5)
    w = fit_frequencies()
    # p = s φ: the two forms differ by exactly the factor s
    assert np.allclose(lateral_loes(w, *params), 1j * w * phi(w), rtol=1e-12)
    assert np.allclose(fit.response(w), phi(w), rtol=1e-6)


def test_lateral_fit_with_actuator_gives_delay_near_its_time_constant():
    from fcs_design.qualities.equivalent_systems import fit_lateral, lateral_loes
    hos = lambda w: lateral_loes(w, 20.0, 0.25, 2.5, 0.02, 1.5, 0.2, 3.0, 0.0) * actuator(w)  # noqa: E731
    fit = fit_lateral(hos, inv_spiral_time_constant_per_s=0.02)
    assert fit.delay_s == pytest.approx(0.05, abs=0.012)
    assert fit.dutch_roll_frequency_radps == pytest.approx(3.0, rel=0.03)
    assert fit.muad.within and fit.mismatch < 1.0


@pytest.fixture(scope="module")
def full_loops():
    import fcs_design as fd
    problem = fd.load_problem("problems/seed_fighter_full.yaml")
    design = fd.solve(problem)
    return design, problem.flying_qualities


def test_seed_full_roll_fits_with_the_dutch_roll_where_the_first_order_form_is_noticeable(full_loops):
    from fcs_design.qualities.equivalent_systems import condition_equivalents, fit_lateral
    design, bounds = full_loops
    modal = design.closed_loop["C1"]
    lateral = condition_equivalents(modal, bounds).roll
    first = condition_equivalents(modal, bounds, roll_form="first_order").roll
    assert lateral.form == "dutch_roll" and first.form == "first_order"
    # measured: M 0.24 and within the envelopes, against 18.0 and outside them at 3.8 rad/s
    assert lateral.mismatch < 1.0 and lateral.muad.within and not lateral.mismatch_noticeable
    assert first.mismatch > 10.0 and first.mismatch_noticeable
    assert any(b["bound"] == "gain_upper" for b in first.muad.summary()["breaches"])
    # the equivalent Dutch roll is near the closed loop's mode (a 20 rad/s actuator, a 1 s washout)
    dr = modal.dutch_roll
    assert lateral.dutch_roll_frequency_radps == pytest.approx(dr.natural_frequency_radps, rel=0.1)
    assert 0.02 < lateral.delay_s < 0.08 and lateral.delay_level == 1
    assert lateral.spiral_fixed and lateral.inv_spiral_time_constant_per_s == \
        pytest.approx(-modal.spiral.eigenvalues[0].real)
    assert lateral.level == max(lateral.roll_level, lateral.dutch_roll_level, lateral.delay_level)
    assert lateral.modal_level == max(modal.grade.roll_subsidence.level, modal.grade.dutch_roll.level)
    # the form without the numerator's s fits a roll-rate response only by splitting its numerator
    # into two real zeros, one near the origin standing in for the s (measured: M 5.4, ζφ at its bound)
    C = np.eye(len(modal.lateral.states))[modal.lateral.states.index("p")]
    system = (modal.lateral.A, modal.lateral.B[:, modal.lateral.inputs.index("aileron")], C, 0.0)
    wrong = fit_lateral(system, inv_spiral_time_constant_per_s=lateral.inv_spiral_time_constant_per_s,
                        rate_output=False)
    assert wrong.mismatch > 5 * lateral.mismatch and wrong.numerator_damping_ratio > 1.0


def test_condition_equivalents_refuses_an_unknown_roll_form(full_loops):
    from fcs_design.qualities.equivalent_systems import condition_equivalents
    design, bounds = full_loops
    with pytest.raises(ValueError, match="roll_form"):
        condition_equivalents(design.closed_loop["C1"], bounds, roll_form="second_order")


def test_dutch_roll_level_applies_the_phi_beta_increase():
    from fcs_design.qualities.equivalent_systems import _dutch_roll_level
    bounds = FlyingQualitiesSpec("IV", "A")     # graded on Table VI's rows, as the modes are
    # ζd 0.3, ωd 3.5: ζd·ωd 1.05 >= 0.35, Level 1 with a small |φ/β| ...
    assert _dutch_roll_level(0.3, 3.5, 1.0, bounds) == 1
    # ... not with |φ/β| = 8: ωd²|φ/β| = 98, Level 1 minimum 0.35 + 0.014 (98 - 20) = 1.442
    assert _dutch_roll_level(0.3, 3.5, 8.0, bounds) == 2
    assert _dutch_roll_level(-0.05, 3.5, 1.0, bounds) == 4


def test_the_report_says_where_the_mismatch_leaves_the_envelopes():
    from fcs_design.report.render import equivalent_systems_markdown

    w = fit_frequencies()
    lagged = lambda w: pitch_loes(w, -4.0, 0.6, 3.0, 1.2, 0.05) / (1.0 + 1j * w / 1.5)  # noqa: E731
    fit = fit_pitch(lagged, inv_t_theta2_per_s=1.2)
    pitch = {"damping_ratio": fit.damping_ratio, "natural_frequency_radps": fit.natural_frequency_radps,
             "cap": 1.0, "delay_s": fit.delay_s, "delay_level": fit.delay_level, "mismatch": fit.mismatch,
             "mismatch_noticeable": fit.mismatch_noticeable, "muad": fit.muad.summary(), "level": 1,
             "modal_level": 1, "levels_agree": True}
    roll = {"form": "first_order", "roll_time_constant_s": 0.5, "delay_s": 0.0, "delay_level": 1, "mismatch": 0.0,
            "mismatch_noticeable": False, "muad": {"within": True, "breaches": []}, "level": 1, "modal_level": 2,
            "levels_agree": False}
    text = equivalent_systems_markdown({"conditions": [{"name": "C9", "equivalent_systems":
                                                        {"pitch": pitch, "roll": roll}}]})
    [pitch_row] = [line for line in text.splitlines() if line.startswith("| C9 | pitch")]
    [roll_row] = [line for line in text.splitlines() if line.startswith("| C9 | roll")]
    assert "**outside MUAD**" in pitch_row and "within MUAD" in roll_row and "**differ**" in roll_row
    for b in fit.muad.summary()["breaches"]:
        assert f"{b['worst_frequency_radps']:.2f} rad/s" in pitch_row
    assert ("gain above its upper bound" in pitch_row) == any(
        b.bound == "gain_upper" for b in fit.muad.breaches)
    assert f"{fit.mismatch:.2f}" in pitch_row


def test_without_identified_lateral_modes_the_roll_falls_back_to_the_first_order_form(full_loops):
    import dataclasses

    from fcs_design.qualities.equivalent_systems import condition_equivalents
    design, bounds = full_loops
    modal = design.closed_loop["C1"]
    unidentified = dataclasses.replace(modal, lateral_modes=dataclasses.replace(modal.lateral_modes, spiral=None))
    roll = condition_equivalents(unidentified, bounds).roll
    assert roll.form == "first_order" and "first-order form" in roll.note
    assert roll.mismatch == pytest.approx(
        condition_equivalents(modal, bounds, roll_form="first_order").roll.mismatch, rel=1e-9)


def test_a_roll_coupled_with_the_aileron_actuator_is_fitted_in_the_dutch_roll_form(full_loops):
    """The check grades such a pair by its real part and says an equivalent system measures it
    better: the LOES must then be the Dutch-roll form, not the first-order fallback."""
    import dataclasses
    from fcs_design.qualities.equivalent_systems import condition_equivalents
    design, bounds = full_loops
    modal = design.closed_loop["C2"]
    roll = modal.roll_subsidence
    assert roll.shape == "real"
    rate = -roll.eigenvalues[0].real
    pair = dataclasses.replace(roll, shape="oscillatory", eigenvalues=(complex(-rate, 0.4 * rate),
                                                                       complex(-rate, -0.4 * rate)))
    coupled = dataclasses.replace(modal, lateral_modes=dataclasses.replace(modal.lateral_modes,
                                                                          roll_subsidence=pair))
    assert coupled.roll_subsidence.shape == "oscillatory"
    fitted = condition_equivalents(coupled, bounds).roll
    plain = condition_equivalents(modal, bounds).roll
    assert fitted.form == "dutch_roll" and not hasattr(fitted, "note")   # the Dutch-roll form, no fallback note
    # the same response, started from the pair's real part: the same equivalent
    assert fitted.roll_time_constant_s == pytest.approx(plain.roll_time_constant_s, rel=1e-3)
    assert fitted.mismatch < 1.0
    # a split Dutch roll (no oscillation) still falls back, and says so
    real_dr = dataclasses.replace(modal.dutch_roll, shape="real")
    split = dataclasses.replace(modal, lateral_modes=dataclasses.replace(modal.lateral_modes, dutch_roll=real_dr))
    assert condition_equivalents(split, bounds).roll.form == "first_order"
