"""Each setting of the design section changes the design the way it says.

Every test compares against the seed's free design (measured: per_condition K_q 0.140,
0.140, 0.233; K_p 0.098, 0.109, 0.163; qbar K_q 0.240, 0.225, 0.233 ...), so that a
designer ignoring the setting gives gains the test rejects.
"""

import dataclasses
import re

import numpy as np
import pytest

import independent_check as ic
from fcs_design.design import run as synthesis
from fcs_design.design.config import DesignConfig
from fcs_design.io.problem import load_problem

from conftest import SEED_PROBLEM

TOL = 1e-7


@pytest.fixture(scope="module")
def seed():
    return load_problem(SEED_PROBLEM)


def solve(seed, **config):
    return synthesis.solve_problem(dataclasses.replace(seed, design=DesignConfig(**config)))


@pytest.fixture(scope="module")
def free(seed):
    return {s: solve(seed, schedule=s) for s in ("per_condition", "qbar")}


def gains_of(outcome, g):
    return np.array([c.gains[g] for c in outcome.checks])


def assert_within(outcome, limits):
    for g, (low, high) in limits.items():
        values = gains_of(outcome, g)
        assert np.all(values >= low - TOL) and np.all(values <= high + TOL), (g, values)


def test_per_condition_limits_on_k_q_and_k_p_are_honoured(seed, free):
    limits = {"K_q": (0.15, 0.20), "K_p": (0.10, 0.15)}
    for g, (low, high) in limits.items():   # the free design leaves both sides of each band
        values = gains_of(free["per_condition"], g)
        assert values.min() < low and values.max() > high, g
    outcome = solve(seed, limits=limits)
    assert_within(outcome, limits)
    for g, (low, high) in limits.items():
        values = gains_of(outcome, g)
        assert np.isclose(values, low, atol=1e-6).any() or np.isclose(values, high, atol=1e-6).any(), (g, values)
    # each gain on a limit is said so
    assert any("K_q" in w and "sits on its upper limit 0.2" in w for w in outcome.warnings)


def test_every_limit_holds_under_the_qbar_schedule(seed, free):
    limits = {"K_q": (0.236, 0.30), "K_p": (0.10, 0.16), "K_r": (0.30, 0.38)}
    for g, (low, high) in limits.items():
        values = gains_of(free["qbar"], g)
        assert values.min() < low or values.max() > high, g
    outcome = solve(seed, schedule="qbar", limits=limits)
    assert_within(outcome, limits)
    # the gains are still the q-bar law of the coefficients
    for c, check in zip(outcome.analysis.conditions, outcome.checks):
        for g, (k0, k1) in outcome.design.coefficients.items():
            assert check.gains[g] == pytest.approx(k0 + k1 * outcome.design.qbar_ref_pa /
                                                   c.condition.dynamic_pressure_pa, rel=1e-9)


# The designer's smoothness neighbours: on the seed's grid each altitude is its own row
# of one point, so the neighbours are the adjacent altitudes, C1 (5 km) - C2 (8 km) - C3 (14 km).
SEED_NEIGHBOURS = (("C1", "C2"), ("C2", "C3"))


def roughness(outcome, g):
    """Sum of squared differences of neighbouring design points' gains."""
    gains = {c.name: c.gains[g] for c in outcome.checks}
    return float(sum((gains[a] - gains[b]) ** 2 for a, b in SEED_NEIGHBOURS))


def test_seed_neighbours_are_the_designers(seed):
    from fcs_design.design.envelope import neighbour_pairs

    names = [c.name for c in seed.conditions]
    pairs = neighbour_pairs(np.array([c.condition.altitude_m for c in seed.conditions]),
                            np.array([c.condition.mach for c in seed.conditions]))
    assert {(names[i], names[j]) for i, j in pairs} == set(SEED_NEIGHBOURS)


def test_a_larger_smoothness_gives_closer_neighbour_gains(seed):
    """The penalty sums over all gains (each scaled by its limits, here all [-2, 2]), so it is
    the total that must fall as the weight grows; at a large weight every gain follows."""
    outcomes = [solve(seed, smoothness=s) for s in (0.0, 1.0, 10.0, 100.0)]
    totals = [sum(roughness(o, g) for g in ("K_q", "K_p", "K_r")) for o in outcomes]
    assert all(a > b for a, b in zip(totals, totals[1:])), totals
    for g in ("K_q", "K_p", "K_r"):
        assert roughness(outcomes[-1], g) < 0.05 * roughness(outcomes[0], g), g


@pytest.mark.parametrize("gain", ["K_q", "K_p", "K_r"])
def test_a_heavier_weight_gives_a_smaller_gain(seed, free, gain):
    heavy = solve(seed, weights={gain: 10.0})
    assert heavy.all_level1
    base, weighted = np.abs(gains_of(free["per_condition"], gain)), np.abs(gains_of(heavy, gain))
    # K_r trades against K_p only up to the roll-ratchet ceiling (posed for Class IV, issue 19: the
    # roll root sits on 1/T_R = 9.09 rad/s at every condition once K_r is weighted): 8 % less, not 10 %
    share = 0.95 if gain == "K_r" else 0.9
    assert np.all(weighted <= base + 1e-6) and weighted.sum() < share * base.sum(), (base, weighted)


def test_a_tiny_max_iter_is_reported_as_not_converged(seed):
    outcome = solve(seed, max_iter=1)
    assert not outcome.design.success and not outcome.all_level1
    assert "Maximum_Iterations_Exceeded in 1 iterations" in outcome.diagnosis[0]
    assert outcome.diagnosis[0].startswith("the Level 1 design problem (per_condition schedule) has no solution")


def test_diagnosis_amount_is_the_shortfall_from_the_checks_own_eigenvalues(seed):
    """Relaxed-solve amount = (target - reached) / bound, target = bound (1 + margin)."""
    outcome = solve(seed, limits={"K_r": (0.0, 0.05)})
    assert not outcome.all_level1
    checks = {c.name: c for c in outcome.checks}
    seen = 0
    for name, requirement, amount in outcome.design.violations:
        if requirement != "dutch_roll_damping_min":
            continue
        lat = checks[name].closed_loop.lateral_modes.eigenvalues
        [dr] = [complex(ev) for ev in lat if complex(ev).imag > 1e-9]
        zeta_d = -dr.real / abs(dr)
        own = (0.19 * 1.1 - zeta_d) / 0.19
        assert amount == pytest.approx(own, rel=1e-4, abs=1e-7), name
        line = [d for d in outcome.diagnosis if d.startswith(f"{name}: Dutch-roll damping ratio ζd, minimum violated by")]
        assert line and re.search(r"violated by (\S+) ", line[0]).group(1) == f"{own:.3g}", name
        seen += 1
    assert seen == 3


def test_gains_limited_by_the_independent_check_match_own_eigenvalues(seed):
    """The relaxed design's written closed loop is the one numpy finds with its gains."""
    outcome = solve(seed, limits={"K_r": (0.0, 0.05)})
    for c, check in zip(outcome.analysis.conditions, outcome.checks):
        lon, lat = ic.closed_loop_matrices(ic.as_mapping(c.open_loop.longitudinal), ic.as_mapping(c.open_loop.lateral),
                                           check.gains, ("K_q", "K_p", "K_r"))
        assert ic.same_eigenvalues(np.linalg.eigvals(lat), check.closed_loop.lateral_modes.eigenvalues, 1e-8)
        assert 0.0 - TOL <= check.gains["K_r"] <= 0.05 + TOL
