"""Tests written against surviving mutants of the core (benchmarks/mutation.sh).

Each test pins a behaviour that a one-line change of the package left unnoticed by
the rest of the fast suite: the roll-spiral grade in Category A, absent grades'
names, split modes, the root formatting in notes, the state-space export's labels,
check_condition on its own and requirements_of's filters.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest

import independent_check as ic
from fcs_design.design.targets import REQUIREMENTS, design_targets, requirements_of
from fcs_design.design.verify import check_condition
from fcs_design.io.problem import load_problem
from fcs_design.qualities.analysis import analyze_problem
from fcs_design.qualities.criteria import grade_lateral, grade_longitudinal
from fcs_design.qualities.flying_qualities import (
    FlyingQualitiesSpec,
    level_bounds,
)
from fcs_design.qualities.modes import LateralModes, Mode, _format_groups, _format_roots, _split_mode

from conftest import SEED_PROBLEM


def roll_spiral_pair(zeta=0.5, omega=0.8, with_parameters=True):
    lam = complex(-zeta * omega, omega * math.sqrt(1 - zeta ** 2))
    return Mode(name="roll_spiral", shape="oscillatory", eigenvalues=(lam, lam.conjugate()),
                natural_frequency_radps=omega if with_parameters else None,
                damping_ratio=zeta if with_parameters else None, time_constant_s=None,
                time_to_double_s=None, time_to_half_s=None, note="roll and spiral coupled")


def lateral(roll_spiral):
    return LateralModes(roll_subsidence=None, dutch_roll=None, spiral=None, roll_spiral=roll_spiral,
                        eigenvalues=())


def test_roll_spiral_in_category_a_is_graded_worse_than_level3_with_its_value():
    *_, grade = grade_lateral(lateral(roll_spiral_pair()), FlyingQualitiesSpec("IV", "A"))
    assert grade.mode == "roll_spiral" and grade.level == 4
    [check] = grade.checks
    assert check.parameter == "zeta_omega" and check.value == pytest.approx(0.4)
    assert check.level1_bound == "not permitted in Category A (3.3.1.4)"
    assert grade.note.endswith(": worse than Level 3") and "roll and spiral coupled" in grade.note


@pytest.mark.parametrize("category", ["A", "B"])
def test_roll_spiral_without_zeta_and_omega_takes_zeta_omega_from_its_root(category):
    *_, grade = grade_lateral(lateral(roll_spiral_pair(with_parameters=False)), FlyingQualitiesSpec("IV", category))
    [check] = [c for c in grade.checks if c.parameter == "zeta_omega"]
    assert check.value == pytest.approx(0.4)     # -Re(λ) = ζω = 0.5 × 0.8
    if category == "B":
        assert grade.level == 2                  # 0.3 <= 0.4 < 0.5 (3.3.1.4)


def test_absent_grades_carry_their_mode_names():
    spec = FlyingQualitiesSpec("IV", "A")
    assert [g.mode for g in grade_longitudinal(None, None, spec)] == ["short_period", "phugoid"]
    roll, dutch, spiral, coupled = grade_lateral(None, spec)
    assert [roll.mode, dutch.mode, spiral.mode] == ["roll_subsidence", "dutch_roll", "spiral"]
    assert roll.level is None and roll.note == "lateral-directional modes not given: not graded"


def group(root, shares):
    return SimpleNamespace(eigenvalues=(complex(root),), participation=np.asarray(shares, float))


def test_split_mode_fields():
    sp = _split_mode("short_period", [group(-4.0, [0.0, 0.6, 0.4, 0.0]), group(-1.0, [0.1, 0.5, 0.3, 0.1])],
                     ("u", "alpha", "q", "theta"), "short period split")
    assert sp.name == "short_period" and sp.shape == "split"
    assert sp.eigenvalues == (complex(-1.0, 0.0), complex(-4.0, 0.0))
    assert all(ev.imag == 0.0 for ev in sp.eigenvalues)
    assert dict(sp.participation) == pytest.approx({"u": 0.05, "alpha": 0.55, "q": 0.35, "theta": 0.05})
    assert sum(share for _, share in sp.participation) == pytest.approx(1.0)
    assert sp.natural_frequency_radps == pytest.approx(2.0) and sp.damping_ratio == pytest.approx(1.25)
    assert sp.time_constant_s == pytest.approx(1.0) and sp.time_to_half_s == pytest.approx(math.log(2))
    assert sp.time_to_double_s is None       # a stable split never doubles


def test_split_mode_with_a_neutral_root():
    """A root exactly 0: neither stable nor growing -- no ωn, ζ, T, T2 or T½ (and no 1/0)."""
    mode = _split_mode("phugoid", [group(0.0, [0.5, 0, 0, 0.5]), group(-2.0, [0.5, 0, 0, 0.5])],
                       ("u", "alpha", "q", "theta"), "phugoid split")
    assert (mode.natural_frequency_radps, mode.damping_ratio, mode.time_constant_s, mode.time_to_double_s,
            mode.time_to_half_s) == (None, None, None, None, None)


def test_root_formatting_in_notes():
    assert _format_roots([complex(-0.5, 2.0), complex(-0.5, -2.0)]) == "-0.5 ± 2i"
    assert _format_roots([complex(-0.5, 1.0), complex(-0.5, -1.0)]) == "-0.5 ± 1i"
    assert _format_roots([complex(-1.0), complex(-2.0)]) == "-1, -2"
    assert _format_roots([complex(-3.0)]) == "-3"
    groups = [SimpleNamespace(eigenvalues=(complex(-0.5, 2.0), complex(-0.5, -2.0))),
              SimpleNamespace(eigenvalues=(complex(-3.0),))]
    assert _format_groups(groups) == "-0.5 ± 2i; -3"


@pytest.fixture(scope="module")
def seed_analysis():
    return analyze_problem(load_problem(SEED_PROBLEM))


def test_statespace_export_labels_states_and_outputs(seed_analysis):
    lat = seed_analysis.conditions[0].open_loop.lateral
    sys = lat.to_statespace()
    assert list(sys.state_labels) == ["beta", "phi", "p", "r"]
    assert list(sys.output_labels) == ["beta", "phi", "p", "r"]
    assert np.array_equal(sys.C, np.eye(4)) and np.array_equal(sys.D, np.zeros((4, 2)))


# the seed's per-condition design (tests/golden/solve_seed_fighter.txt)
SEED_GAINS = {"C1": {"K_q": 0.067686119012083, "K_r": 0.1888377626669011, "K_p": 0.08647614435302298},
              "C2": {"K_q": 0.11281017111928457, "K_r": 0.2509159771994972, "K_p": 0.1118645917364544},
              "C3": {"K_q": 0.2331409895188275, "K_r": 0.3855132864590689, "K_p": 0.16394600211448956}}


def test_check_condition_alone_agrees_with_the_independent_check(seed_analysis):
    spec = FlyingQualitiesSpec("IV", "A")
    bounds = ic.level1_bounds("IV", "A")
    for c in seed_analysis.conditions:
        gains = SEED_GAINS[c.name]
        lon, lat = c.open_loop.longitudinal, c.open_loop.lateral
        check = check_condition(c.name, lon, lat, gains, spec)
        bad, m, _ = ic.check_condition(ic.as_mapping(lon), ic.as_mapping(lat), gains, tuple(gains),
                                       c.condition.airspeed_mps, bounds)
        assert check.name == c.name and check.gains == gains
        assert check.level1 is True and check.failures == () and not bad
        assert ic.same_eigenvalues(m["eigenvalues"][0], check.closed_loop.longitudinal_modes.eigenvalues, 1e-9)
        assert ic.same_eigenvalues(m["eigenvalues"][1], check.closed_loop.lateral_modes.eigenvalues, 1e-9)
        # half the yaw damper is not Level 1, and the failure names the requirement
        weak = dict(gains, K_r=0.3 * gains["K_r"])
        failed = check_condition(c.name, lon, lat, weak, spec)
        assert not failed.level1
        assert any(f.startswith(f"{c.name}: dutch_roll damping_ratio = ") and "(Level 1: " in f
                   for f in failed.failures), failed.failures


def test_requirements_of_filters_by_axis_and_by_what_the_targets_pose():
    lon = [r.name for r in requirements_of("longitudinal")]
    assert lon == ["short_period_damping_min", "short_period_damping_max", "cap_min", "cap_max",
                   "short_period_frequency_min", "phugoid_damping_min"]
    assert all(r.axis == "lateral" for r in requirements_of("lateral"))
    assert len(requirements_of("lateral")) == len(REQUIREMENTS) - len(lon)
    plain = design_targets(level_bounds(FlyingQualitiesSpec("IV", "A")), 0.1)
    posed = [r.name for r in requirements_of("lateral", plain)]
    assert "roll_time_constant_min" not in posed
    floor = design_targets(level_bounds(FlyingQualitiesSpec("IV", "A")), 0.1, roll_time_constant_min_s=0.2)
    assert "roll_time_constant_min" in [r.name for r in requirements_of("lateral", floor)]
    assert [r.name for r in requirements_of("longitudinal", plain)] == lon


def test_check_condition_closes_the_loop_through_its_elements(seed_analysis):
    """With first-order actuators (20 rad/s) on every surface, each axis gains one state per
    surface and the closed-loop roots are those of the airframe-plus-actuator loop,
    built here by hand: x' = A x + B d, d' = w (K x - d)."""
    from fcs_design.laws.closed_loop import Actuator, LoopElements

    w = 20.0
    elements = LoopElements(actuators=tuple(Actuator(s, w) for s in ("elevator", "aileron", "rudder")))
    spec = FlyingQualitiesSpec("IV", "A")
    c = seed_analysis.conditions[0]
    gains = SEED_GAINS[c.name]
    lon, lat = c.open_loop.longitudinal, c.open_loop.lateral
    check = check_condition(c.name, lon, lat, gains, spec, elements)
    for model, modes in ((lon, check.closed_loop.longitudinal_modes), (lat, check.closed_loop.lateral_modes)):
        A, B = np.asarray(model.A), np.asarray(model.B)
        K = ic._feedback(list(model.states), list(model.inputs), gains,
                         ic.LON_LAWS if model.axis == "longitudinal" else ic.LAT_LAWS)
        m = B.shape[1]
        augmented = np.block([[A, B], [w * K, -w * np.eye(m)]])
        assert len(modes.eigenvalues) == A.shape[0] + m
        assert ic.same_eigenvalues(np.linalg.eigvals(augmented), modes.eigenvalues, 1e-8), model.axis
