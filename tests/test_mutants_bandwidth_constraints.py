"""design/bandwidth_constraints.py on a small pitch loop built by hand (written against the
survivors of benchmarks/mutation.sh cockpit_design; fast, no problem file): the orientation
σ both ways, the pilot-side factor, the numbers' norm, missing gains as zero."""

import numpy as np
import pytest

from fcs_design.design.bandwidth_constraints import numerator, orientation, phase_numbers, posed_response
from fcs_design.laws.closed_loop import LoopElements, build
from fcs_design.plant.linear_model import LinearModel


def _loop(b):
    """θ' = q, q' = −2 q − 4 θ + b δe (q/δe = b s/(s² + 2 s + 4)), with K_q on q."""
    A = np.array([[0.0, 1.0], [-4.0, -2.0]])
    model = LinearModel("longitudinal", ("theta", "q"), ("elevator",), A, np.array([[0.0], [b]]))
    return build(model, ("K_q",), LoopElements())


def _q_per_elevator(loop, gains, w):
    A = loop.matrix(gains)
    b = np.asarray(loop.command["elevator"], dtype=float)
    c = np.array([1.0 if s == "q" else 0.0 for s in loop.states])
    return c @ np.linalg.solve(1j * w * np.eye(len(b)) - A, b)


@pytest.mark.parametrize("b", [3.0, 0.05, -0.05, -3.0])
def test_the_orientation_is_the_sign_of_the_pitch_rates_real_part_at_03_rads(b):
    """σ = ±1 exactly, the sign of Re q/δe(j0.3) of the closed loop (small gains too)."""
    loop = _loop(b)
    gains = {"K_q": 0.1}
    want = -1.0 if _q_per_elevator(loop, gains, 0.3).real < 0 else 1.0
    assert orientation(loop, gains, "elevator", "q") == want
    assert want == (1.0 if b > 0 else -1.0)


def test_the_pilot_side_factor_and_the_sign_multiply_the_numerator():
    """phase_numbers' numerator is σ·factor·N scaled as the d_S are: with factor 2j and σ = −1 it
    is −2j times the one without; its norm is its modulus however small."""
    loops = [_loop(3.0), _loop(1e-4)]
    w = np.array([2.0, 2.0])
    plain = phase_numbers(loops, ("K_q",), {"K_q": 0.5}, "elevator", "theta", w, [1.0, 1.0])
    scaled = phase_numbers(loops, ("K_q",), {"K_q": 0.5}, "elevator", "theta", w, [-1.0, 1.0],
                           path_factor=[2j, 0.5])
    assert scaled["numerator"] == pytest.approx(plain["numerator"] * np.array([-2j, 0.5]), rel=1e-12)
    assert scaled["rotated"] == pytest.approx(scaled["numerator"] * np.exp(0.75j * np.pi), rel=1e-12)
    assert np.abs(plain["numerator"][1]) < 1e-2
    assert plain["norm"] == pytest.approx(np.abs(plain["numerator"]), rel=1e-12)
    # the posed response is θ/δe of the closed loop at ω, times σ·factor
    for k, loop in enumerate(loops):
        gains = {"K_q": 0.3}
        A = loop.matrix(gains)
        c = np.array([1.0 if s == "theta" else 0.0 for s in loop.states])
        G = c @ np.linalg.solve(2j * np.eye(2) - A, np.asarray(loop.command["elevator"], dtype=float))
        posed = posed_response(scaled, {"K_q": np.array([0.3, 0.3])})[k]
        assert posed == pytest.approx(np.array([-2j, 0.5])[k] * G, rel=1e-9)
        assert numerator(loop, "elevator", "theta", 2.0)[0] == pytest.approx(
            np.linalg.det(2j * np.eye(2) - loop.A) * c @ np.linalg.solve(2j * np.eye(2) - loop.A,
                                                                         np.asarray(loop.command["elevator"])), rel=1e-12)


def test_a_gain_missing_from_the_values_is_zero_in_the_posed_response():
    """χ(K) = Σ_S Π K_g d_S with an absent K_g as 0: the open loop's θ/δe."""
    loop = _loop(3.0)
    numbers = phase_numbers([loop], ("K_q",), {"K_q": 0.5}, "elevator", "theta", np.array([2.0]), [1.0])
    open_loop = posed_response(numbers, {})[0]
    c = np.array([1.0, 0.0])
    G = c @ np.linalg.solve(2j * np.eye(2) - loop.A, np.asarray(loop.command["elevator"], dtype=float))
    assert open_loop == pytest.approx(G, rel=1e-9)
