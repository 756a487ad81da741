"""qualities/command_tracking.py: the outer loops' reference responses against closed forms
(written against the mutation run's survivors, benchmarks/mutation.sh command_tracking; fast,
no solve: the attitude-hold loops built by hand from small models)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from fcs_design.laws.closed_loop import LoopElements
from fcs_design.plant.linear_model import LinearModel
from fcs_design.qualities.command_tracking import DT_S, DURATION_S, step_response, tracking

B_ELEVATOR = -3.0


def _integrator():
    """θ' = b δe."""
    return LinearModel("longitudinal", ("theta",), ("elevator",), np.array([[0.0]]), np.array([[B_ELEVATOR]]))


def _second_order(d):
    """θ'' = −d θ' + b δe: with δe = K (θ − θc), θ/θc = ωn²/(s² + d s + ωn²), ωn² = −b K."""
    A = np.array([[0.0, 1.0], [0.0, -d]])
    return LinearModel("longitudinal", ("theta", "q"), ("elevator",), A, np.array([[0.0], [B_ELEVATOR]]))


def _lateral():
    A = np.array([[-0.2, 0.05, -0.01, -1.0], [0.0, 0.0, 1.0, 0.05], [-20.0, 0.0, -2.0, 0.5], [4.0, 0.0, -0.05, -0.3]])
    B = np.array([[0.0, 0.02], [0.0, 0.0], [-30.0, 3.0], [-1.0, -5.0]])
    return LinearModel("lateral", ("beta", "phi", "p", "r"), ("aileron", "rudder"), A, B)


def _analysis(*conditions):
    return SimpleNamespace(conditions=[SimpleNamespace(name=n, open_loop=SimpleNamespace(longitudinal=lon, lateral=lat))
                                       for n, lon, lat in conditions])


def _exact(A, b, c, t):
    """c x(t) for x' = A x + b, x(0) = 0, by A's modes: c V diag((e^{λt} − 1)/λ) V⁻¹ b."""
    lam, V = np.linalg.eig(A)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    modal = (np.exp(lam[None, :] * t[:, None]) - 1.0) / lam[None, :]
    return ((c @ V)[None, :] * modal * np.linalg.solve(V, b)[None, :]).sum(axis=1).real


def test_an_attitude_hold_on_an_integrator_rises_as_its_first_order_lag():
    """θ/θc = 1 − e^{−a t}, a = −b K = 1.5: end 1 − e^{−30}, 90 % at t = ln 10/a (the first
    0.01 s step at or past it), no overshoot, steady state 1."""
    K = 0.5
    out = tracking(_analysis(("C1", _integrator(), None)), {"C1": {"K_theta": K}}, LoopElements())
    f = out["C1"]["K_theta"]
    a = -B_ELEVATOR * K
    assert f["final"] == pytest.approx(1.0 - math.exp(-a * DURATION_S), abs=1e-12)
    end = 1.0 - math.exp(-a * DURATION_S)
    assert f["rise_time_s"] == pytest.approx(math.ceil(-math.log(1.0 - 0.9 * end) / a / DT_S) * DT_S, abs=1e-9)
    assert f["overshoot"] == pytest.approx(0.0, abs=1e-12)
    assert f["steady_state"] == pytest.approx(1.0, abs=1e-12)
    assert set(f) == {"final", "rise_time_s", "overshoot", "steady_state"}


def test_a_second_order_hold_overshoots_as_its_damping_says():
    """ωn = 2, ζ = 0.3: overshoot e^{−πζ/√(1 − ζ²)} (the peak at π/ωd, sampled every 0.01 s)."""
    wn, zeta = 2.0, 0.3
    K = -wn * wn / B_ELEVATOR
    out = tracking(_analysis(("C1", _second_order(2.0 * zeta * wn), None)), {"C1": {"K_theta": K}}, LoopElements())
    f = out["C1"]["K_theta"]
    assert f["overshoot"] == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta ** 2)), abs=1e-4)
    assert f["steady_state"] == pytest.approx(1.0, abs=1e-12)
    assert f["final"] == pytest.approx(1.0, abs=1e-4)
    # rise: the first sample at 90 % of the end value, from the closed form
    A = np.array([[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]])
    t = np.arange(0.0, 3.0, DT_S)
    y = _exact(A, np.array([0.0, wn * wn]), np.array([1.0, 0.0]), t)
    assert f["rise_time_s"] == pytest.approx(t[np.argmax(y >= 0.9 * f["final"])], abs=1e-9)


def test_a_bank_hold_reports_the_sideslip_per_unit_bank_and_every_condition_its_own():
    """aileron += K_phi (φ − φc) on a four-state lateral model (and K_p on p): the closed loop
    ẋ = (A + B_a k) x − K_phi B_a φc, its φ and β at the end and β's largest excursion against
    the matrix exponential; a second condition with another gain its own figures."""
    model = _lateral()
    gains = {"C1": {"K_phi": -0.2, "K_p": -0.05}, "C2": {"K_phi": -0.4, "K_p": -0.05}}
    out = tracking(_analysis(("C1", None, model), ("C2", None, model)), gains, LoopElements())
    assert set(out) == {"C1", "C2"}
    for name in ("C1", "C2"):
        g = gains[name]
        f = out[name]["K_phi"]
        Ba = model.B[:, 0]
        k = np.array([0.0, g["K_phi"], g["K_p"], 0.0])
        A = model.A + np.outer(Ba, k)
        b = -g["K_phi"] * Ba
        assert f["final"] == pytest.approx(_exact(A, b, np.eye(4)[1], DURATION_S)[0], rel=1e-9, abs=1e-12)
        assert f["steady_state"] == pytest.approx(float(-np.eye(4)[1] @ np.linalg.solve(A, b)), rel=1e-12)
        t = np.arange(0.0, DURATION_S + DT_S / 2, DT_S)
        beta = _exact(A, b, np.eye(4)[0], t)
        assert f["beta_end_per_phi"] == pytest.approx(beta[-1], rel=1e-9, abs=1e-12)
        assert f["beta_peak_per_phi"] == pytest.approx(np.max(np.abs(beta)), rel=1e-9)
        assert set(f) == {"final", "rise_time_s", "overshoot", "steady_state", "beta_peak_per_phi", "beta_end_per_phi"}
    assert out["C1"]["K_phi"]["final"] != out["C2"]["K_phi"]["final"]


def test_only_conditions_closing_an_outer_loop_have_figures_and_a_lateral_model_without_beta_has_none():
    lon, lat = _integrator(), _lateral()
    phi_only = LinearModel("lateral", ("phi",), ("aileron",), np.array([[0.0]]), np.array([[2.0]]))
    analysis = _analysis(("C1", lon, lat), ("C2", lon, None), ("C3", None, phi_only), ("C4", lon, lat))
    gains = {"C1": {"K_q": 0.1}, "C2": {"K_theta": 0.5, "K_phi": -0.3}, "C3": {"K_phi": -0.3}, "C4": {"K_theta": 0.5}}
    out = tracking(analysis, gains, LoopElements())
    assert set(out) == {"C2", "C3", "C4"}
    assert set(out["C2"]) == {"K_theta"} and set(out["C4"]) == {"K_theta"}
    assert set(out["C3"]["K_phi"]) == {"final", "rise_time_s", "overshoot", "steady_state"}
    # φ' = 2 K (φ − φc): 1 − e^{0.6 t... } with a = −2 K = 0.6
    assert out["C3"]["K_phi"]["steady_state"] == pytest.approx(1.0, abs=1e-12)
    assert out["C3"]["K_phi"]["final"] == pytest.approx(1.0 - math.exp(-0.6 * DURATION_S), abs=1e-12)


def test_a_loop_without_a_steady_state_has_none_and_no_rise_or_overshoot_at_zero():
    """K_theta = 0 on the integrator: the closed loop is θ' = 0 (singular), the reference does
    not enter: θ stays 0, no rise time, no overshoot, no steady state."""
    out = tracking(_analysis(("C1", _integrator(), None)), {"C1": {"K_theta": 0.0}}, LoopElements())
    assert out["C1"]["K_theta"] == {"final": 0.0, "rise_time_s": None, "overshoot": None, "steady_state": None}


def test_the_step_response_is_exact_at_every_sample_and_as_long_as_asked():
    A, b, c = np.array([[-2.0, 1.0], [0.0, -0.5]]), np.array([0.0, 1.0]), np.array([1.0, 0.0])
    t, y = step_response(A, b, c, duration_s=1.5, dt_s=0.1)
    assert t.size == 16 and t[-1] == pytest.approx(1.5) and np.allclose(np.diff(t), 0.1)
    assert y[0] == 0.0 and np.allclose(y, _exact(A, b, c, t), atol=1e-14)
    t, y = step_response(A, b, c)
    assert t.size == round(DURATION_S / DT_S) + 1 and t[1] == pytest.approx(DT_S)


def test_a_response_going_negative_is_measured_by_its_magnitude():
    """A response settling at −1 after a dip to −1.2: the rise time is where |y| first reaches
    90 % of |end|, the overshoot the peak's magnitude over the end's, 0.2 (not the largest y)."""
    from fcs_design.qualities.command_tracking import _figures

    t = np.arange(0.0, 10.0, 0.5)
    y = -np.interp(t, [0.0, 2.0, 4.0, 6.0, 10.0], [0.0, 0.8, 1.2, 1.0, 1.0])
    f = _figures(t, y)
    assert f["final"] == -1.0 and f["overshoot"] == pytest.approx(0.2) and f["rise_time_s"] == 2.5


def test_a_response_settling_at_two_has_its_rise_and_overshoot_relative_to_two():
    """The same shape scaled by 2 (end 2, peak 2.4): rise where y first reaches 1.8, overshoot 0.2."""
    from fcs_design.qualities.command_tracking import _figures

    t = np.arange(0.0, 10.0, 0.5)
    y = 2.0 * np.interp(t, [0.0, 2.0, 4.0, 6.0, 10.0], [0.0, 0.8, 1.2, 1.0, 1.0])
    f = _figures(t, y)
    assert f["final"] == 2.0 and f["overshoot"] == pytest.approx(0.2) and f["rise_time_s"] == 2.5


def test_a_compensator_reading_the_attitude_is_fed_its_error_at_each_condition():
    """δe = K_theta (θ − θc) + Cc xc + Dc (θ − θc), ẋc = Ac xc + Bc (θ − θc) on θ'' = −d θ' + b δe,
    a second-order compensator scheduled over two conditions: each condition's figures are
    those of the closed loop written out here, ẋ = A_cl x + b θc with
    A_cl = [[A + B (K + Dc) e_θᵀ, B Cc], [Bc e_θᵀ, Ac]] and b = −[B (K + Dc); Bc]."""
    from fcs_design.laws.elements.state_space import StateSpace

    # with a decoupled third state (u) ahead of the compensator's two: the slices differ
    A3 = np.zeros((3, 3))
    A3[:2, :2], A3[2, 2] = _second_order(1.2).A, -0.05
    model = LinearModel("longitudinal", ("theta", "q", "u"), ("elevator",), A3, np.array([[0.0], [B_ELEVATOR], [0.0]]))
    mats = {"C1": (((-2.0, 0.5), (0.0, -3.0)), ((1.0,), (0.5,)), ((0.2, -0.1),), ((-0.3,),)),
            "C2": (((-1.0, 0.0), (0.4, -4.0)), ((0.5,), (1.0,)), ((0.4, 0.2),), ((-0.6,),))}
    comp = StateSpace("longitudinal", ("K_theta",), ("elevator",),
                      tuple((name,) + m for name, m in mats.items()))
    gains = {"C1": {"K_theta": 0.4}, "C2": {"K_theta": 0.2}}
    out = tracking(_analysis(("C1", model, None), ("C2", model, None)), gains, LoopElements(compensators=(comp,)))
    for name, (Ac, Bc, Cc, Dc) in mats.items():
        Ac, Bc, Cc, Dc = (np.array(m, dtype=float) for m in (Ac, Bc, Cc, Dc))
        K = gains[name]["K_theta"] + Dc[0, 0]
        e = np.array([1.0, 0.0, 0.0])
        A_cl = np.block([[model.A + K * np.outer(model.B[:, 0], e), np.outer(model.B[:, 0], Cc[0])],
                         [np.outer(Bc[:, 0], e), Ac]])
        b = -np.concatenate([K * model.B[:, 0], Bc[:, 0]])
        c = np.array([1.0, 0.0, 0.0, 0.0, 0.0])
        f = out[name]["K_theta"]
        assert f["steady_state"] == pytest.approx(float(-c @ np.linalg.solve(A_cl, b)), rel=1e-12)
        assert f["final"] == pytest.approx(_exact(A_cl, b, c, DURATION_S)[0], rel=1e-9)
    assert out["C1"]["K_theta"]["final"] != out["C2"]["K_theta"]["final"]
