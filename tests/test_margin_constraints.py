"""Stability margins designed for: the return-difference disks of design/margin_constraints.py."""

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fcs_design.design import margin_constraints as mc
from fcs_design.design.config import DesignConfig
from fcs_design.design.run import solve_problem
from fcs_design.io.problem import load_problem
from fcs_design.laws.closed_loop import build
from fcs_design.laws.registry import LOOPS
from fcs_design.qualities.analysis import analyze_problem
from fcs_design.qualities.margins import _response

from conftest import ROOT
from test_margins import RELAXED

FULL = ROOT / "problems" / "seed_fighter_full.yaml"


@pytest.fixture(scope="module")
def full_loops():
    problem = load_problem(FULL)
    analysis = analyze_problem(problem)
    out = []
    for c in analysis.conditions:
        out.append(build(c.open_loop.longitudinal, ("K_q",), problem.loop))
        out.append(build(c.open_loop.lateral, ("K_p", "K_r", "K_beta"), problem.loop))
    return out


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-0.6, 0.6), min_size=3, max_size=3))
def test_the_return_difference_from_determinants_is_one_plus_the_broken_loop(full_loops, values):
    """1 + L from the multi-affine χ equals C (jωI − A)⁻¹ B of the loop broken at the surface."""
    for loop in full_loops:
        gains = dict(zip(loop.gains, values))
        w = mc.frequency_grid([loop], 12)
        d = mc.coefficients([loop], loop.gains, w, {g: 0.3 for g in loop.gains})
        for name, (axis, surface) in LOOPS.items():
            if axis != loop.axis:
                continue
            A, B, C = loop.broken_loop(gains, surface)
            direct = 1.0 + _response(A, B, C, w[0])
            mine = mc.return_difference({S: v[0] for S, v in d.items()}, gains, surface)
            assert np.allclose(mine, direct, rtol=1e-8, atol=1e-10), name


def test_two_gains_on_one_surface_multiply_no_term():
    """K_r and K_beta both drive the rudder: χ is affine in the pair, so no K_r K_beta term."""
    sets = mc.monomials(("K_p", "K_r", "K_beta"))
    assert () in sets and ("K_p",) in sets and ("K_p", "K_r") in sets and ("K_p", "K_beta") in sets
    assert not any({"K_r", "K_beta"} <= set(S) for S in sets)
    assert len(sets) == 6


def _is_margin_violation(L, gm_db, pm_deg):
    """Whether a point of L(jω) breaks a margin by itself: on the arc |L| = 1 within PM of −1,
    or on the negative real axis within a gain factor 10^(±GM/20) of −1."""
    if abs(abs(L) - 1.0) < 1e-9:
        return abs(math.degrees(math.pi - abs(np.angle(L)))) < pm_deg
    if abs(L.imag) < 1e-12 and L.real < 0.0:
        return abs(20.0 * math.log10(-L.real)) < gm_db
    return False


def test_the_disk_holds_every_point_that_breaks_a_margin():
    (c, rho), (c_low, rho_low) = mc.disks(inflation=0.0)
    # the disk's rim passes through the arc's ends and −10^(GM/20)
    end = complex(-math.cos(math.radians(45.0)), math.sin(math.radians(45.0)))
    assert abs(end + c) == pytest.approx(rho)
    assert abs(-10.0 ** (6.0 / 20.0) + c) == pytest.approx(rho)
    rng = np.random.default_rng(5)
    arc = np.exp(1j * np.radians(180.0 + rng.uniform(-44.9, 44.9, 400)))
    axis = -(10.0 ** (rng.uniform(-5.99, 5.99, 400) / 20.0)) + 0j
    for L in np.concatenate([arc, axis]):
        assert _is_margin_violation(L, 6.0, 45.0)
        assert abs(L + c) < rho
    # the low-frequency disk holds the gain-reduction side only
    for L in -(10.0 ** (rng.uniform(0.01, 5.99, 200) / 20.0)) + 0j:
        assert abs(L + c_low) < rho_low
    assert abs(-0.9 + c_low) > rho_low


def _relaxed(m_alpha, designed, delay_s=0.0):
    data = copy.deepcopy(RELAXED)
    data["conditions"][0]["state_space"]["longitudinal"]["A"][2][1] = m_alpha
    data["design"]["stability_margins"] = {"designed": designed}
    data["loop"]["delay_s"] = delay_s
    return load_problem(data)


def test_a_relaxed_stability_airframe_gets_its_gain_reduction_margin_only_when_designed_for():
    """M_alpha = +3 1/s², 13 rad/s elevator: checked-only keeps −3.6 dB; designed, beyond −6 dB."""
    checked = solve_problem(_relaxed(3.0, False))
    assert checked.all_level1 and not checked.ready
    assert checked.margins["C1"]["pitch"].gain_reduction_margin_db > -6.0
    designed = solve_problem(_relaxed(3.0, True))
    assert designed.all_level1 and designed.ready, designed.diagnosis
    m = designed.margins["C1"]["pitch"]
    assert m.unstable_poles == 1
    assert m.gain_reduction_margin_db <= -6.0 and m.phase_margin_deg >= 45.0
    # no warning but the cockpit criteria that do not gate (pitch bandwidth: a pitch damper alone)
    assert [w for w in designed.warnings if "so it does not gate" not in w] == []
    # the design constrained the loop: its gains moved
    assert designed.checks[0].gains["K_alpha"] > 1.2 * checked.checks[0].gains["K_alpha"]


def test_disks_with_no_solution_fall_back_to_checked_margins_and_say_so():
    """With 80 ms of delay the disks admit no design, but the modes alone meet the exact margins."""
    outcome = solve_problem(_relaxed(2.0, True, delay_s=0.08))
    assert outcome.ready
    assert any("stability-margin disks has no solution" in w for w in outcome.warnings)


def test_the_seed_full_loops_keep_their_margins_designed():
    outcome = solve_problem(load_problem(FULL))
    assert outcome.ready and [w for w in outcome.warnings if "so it does not gate" not in w] == []
    assert outcome.config.margins_designed
    assert "stability-margin" not in " ".join(outcome.warnings)


def test_stability_margins_section_is_validated(tmp_path):
    from fcs_design.errors import InputError

    assert DesignConfig().margins_designed and DesignConfig().margin_frequencies == 40
    for bad, needle in (({"designed": "yes"}, "expected true or false"),
                        ({"frequencies": 2}, "frequencies"), ({"grid": 3}, "grid")):
        data = copy.deepcopy(RELAXED)
        data["design"]["stability_margins"] = bad
        with pytest.raises(InputError) as info:
            load_problem(data)
        assert needle in str(info.value) and "stability_margins" in str(info.value)


def test_perturbed_plants_keep_the_robust_margin_and_the_nominal_ones_the_design_margin():
    """design.robust.margin: the perturbed plants' targets are Level 1 moved in by it, the
    nominal plants' by the design margin (64 samples per condition at the full margin
    admit no design on the full loops; with robust.margin 0 they do: benchmarks/bench_robust.py)."""
    import dataclasses

    from fcs_design.design import pole_matching as pm
    from fcs_design.design.run import _solve
    from fcs_design.design.targets import REQUIREMENTS, design_targets

    problem = load_problem(ROOT / "problems" / "seed_fighter_robust.yaml")
    robust = dataclasses.replace(problem.design.robust, samples=2, margin=0.0)
    problem = dataclasses.replace(problem, design=dataclasses.replace(problem.design, margin=0.2, robust=robust))
    outcome = _solve(problem)
    assert outcome.all_level1
    structure = next(iter(pm._CACHE.values()))
    target = np.asarray(structure.opti.value(structure.p_target))
    assert target.shape == (len(structure.requirement_names), 3 * 3)
    for i, name in enumerate(structure.requirement_names):
        r = REQUIREMENTS[name]
        assert np.allclose(target[i, :3], r.target(outcome.targets))
        assert np.allclose(target[i, 3:], r.target(design_targets(outcome.targets.level1, 0.0,
                                                                  outcome.targets.roll_time_constant_min_s)))
    bounds = [r.target(outcome.targets) != r.target(design_targets(outcome.targets.level1, 0.0))
              for r in map(REQUIREMENTS.get, structure.requirement_names)]
    assert any(bounds)


def test_robust_margin_is_validated():
    from fcs_design.errors import InputError

    data = yaml_robust()
    data["design"]["robust"]["margin"] = 0.9
    with pytest.raises(InputError) as info:
        load_problem(data)
    assert "robust.margin" in str(info.value)


def yaml_robust():
    import yaml

    data = yaml.safe_load((ROOT / "problems" / "seed_fighter_robust.yaml").read_text())
    data["aircraft"] = str(ROOT / "data" / "seed_fighter" / "aircraft.yaml")
    return data


def test_the_roll_factor_is_not_matched_to_the_washouts_root():
    """seed_fighter_full: the 1 s yaw washout's root has a factor of its own, slower than the roll."""
    from fcs_design.design import pole_matching as pm

    outcome = solve_problem(load_problem(FULL))
    structure = next(iter(pm._CACHE.values()))
    parts = structure.axis_parts["lateral"]
    roll = np.asarray(structure.opti.value(parts["modal"][2])).reshape(-1)
    washout = np.asarray(structure.opti.value(parts["extra"]["washouts"][0][0])).reshape(-1)
    assert np.all(roll >= pm.ROLL_OVER_WASHOUT * washout * (1 - 1e-6))
    # the washout's factor is the closed loop's root near the filter's own pole (1 1/s)
    assert np.all(washout > 0.9) and np.all(washout < 1.6)
    problem = outcome.analysis.problem
    for c, condition in zip(outcome.checks, outcome.analysis.conditions):
        loop = build(condition.open_loop.lateral, ("K_p", "K_r"), problem.loop)
        roots = np.linalg.eigvals(loop.matrix(c.gains))
        assert min(abs(z + w) for z in roots for w in washout) < 1e-5


def test_the_roll_factor_stays_right_of_the_actuators_factors():
    """seed_fighter_full: each element factor has its own line −σ (half its open-loop rate)
    and the roll factor stays right of the fast ones' (no factor root crosses the roll root)."""
    from fcs_design.design import pole_matching as pm

    solve_problem(load_problem(FULL))
    structure = next(iter(pm._CACHE.values()))
    extra = structure.axis_parts["lateral"]["extra"]
    value = lambda v: np.asarray(structure.opti.value(v)).reshape(-1)  # noqa: E731
    roll = value(structure.axis_parts["lateral"]["modal"][2])
    (a_hat, b_hat, decay, rho), = extra["quads"]          # the aileron and rudder actuators, 20 1/s
    a, b = value(rho) * value(a_hat), value(rho) ** 2 * value(b_hat)     # each factor scaled by its size
    assert np.allclose(value(decay), pm.EXTRA_POLE_DECAY_FRACTION * 20.0)
    assert np.allclose(value(extra["washouts"][0][1]), pm.EXTRA_POLE_DECAY_FRACTION * 1.0)
    assert np.all(roll <= value(decay) * (1 + 1e-6))
    for ak, bk, sk in zip(a, b, value(decay)):
        assert np.all(np.roots([1.0, ak, bk]).real <= -sk * (1 - 1e-6))


def test_separation_lines_move_left_of_a_fast_open_loop_roll_and_give_up_without_room():
    from fcs_design.design.pole_matching import EXTRA_POLE_DECAY_FRACTION, ROLL_SEPARATION_ROOM, _separation

    rates = [np.array([20.0, 20.0, 20.0]), np.array([200.0, 200.0, 200.0])]    # actuators, a Padé pair
    roll = np.array([2.0, 12.0, 17.0])          # slow; faster than half the actuators; next to them
    lines, cap = _separation(rates, roll)
    # a slow roll: half each factor's own rate, and the roll below the lowest line
    assert lines[0][0] == EXTRA_POLE_DECAY_FRACTION * 20.0 and lines[1][0] == 100.0 and cap[0] == 10.0
    # a roll at 12 1/s: the actuators' line moves to 15 (1.25 x), still within their room
    assert lines[0][1] == pytest.approx(15.0) and cap[1] == pytest.approx(15.0) and lines[1][1] == 100.0
    assert 1.25 * 12.0 <= ROLL_SEPARATION_ROOM * 20.0
    # a roll at 17 1/s leaves no line between it and a 20 1/s actuator: no cap, plain lines
    assert cap[2] >= 1e6 and lines[0][2] == 10.0
    # every line keeps its factor's own open-loop roots on its left
    for line, r in zip(lines, rates):
        assert np.all(line < r)
    # the longitudinal axis has no roll: plain lines, no cap
    plain, none = _separation(rates, None)
    assert none is None and np.allclose(plain[0], 10.0)
    # a lateral loop whose only element is a washout (the 747 yaw damper): nothing to separate
    assert _separation([], roll) == ([], None)
