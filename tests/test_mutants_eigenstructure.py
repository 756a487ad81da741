"""design/eigenstructure.py: the desired modes from the Level 1 targets, and the assigned closed loop.

The desired eigenvalues are read back as damping and frequency (ζ = −Re λ / |λ|, ω = |λ|)
against the rules the module states from MIL-F-8785C's Level 1 bounds moved inside by the
design margin; the designer is run on seed_fighter_full's loops (no solve) and each
achieved eigenvalue it reports is found among the eigenvalues of the closed loop built
here from the laws (laws.closed_loop's matrix with the designed gains).
"""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from fcs_design.design import eigenstructure as es
from fcs_design.design.targets import design_targets
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec, level_bounds

from conftest import ROOT

TARGETS = design_targets(level_bounds(FlyingQualitiesSpec("IV", "A")), 0.10)


def _zeta_omega(lam):
    return -lam.real / abs(lam), abs(lam)


def _modes(**frequencies):
    return SimpleNamespace(**{m: SimpleNamespace(natural_frequency_radps=w) for m, w in frequencies.items()})


def test_a_pair_is_minus_zeta_omega_plus_j_omega_root_one_minus_zeta_squared():
    assert es._pair(0.6, 5.0) == pytest.approx(complex(-3.0, 4.0), abs=1e-12)
    assert es._pair(1.0, 2.0) == pytest.approx(complex(-2.0, 0.0), abs=1e-12)
    assert es._pair(1.5, 2.0) == complex(-3.0, 0.0)                  # over-damped: on the real axis


def test_the_open_loops_frequency_is_kept_or_the_default_where_there_is_no_mode():
    assert es.open_loop_frequency(_modes(dutch_roll=3.3), "dutch_roll") == 3.3
    assert es.open_loop_frequency(None, "dutch_roll") == 2.0 and es.open_loop_frequency(None, "phugoid") == 0.05
    assert es.open_loop_frequency(SimpleNamespace(dutch_roll=None), "dutch_roll") == 2.0
    assert es.open_loop_frequency(_modes(phugoid=None), "phugoid") == 0.05


def test_the_short_period_is_zeta_07_at_the_cap_bands_geometric_middle():
    lon = es.desired_modes("longitudinal", TARGETS, _modes(phugoid=0.07), n_alpha=20.0)
    zeta, omega = _zeta_omega(lon["short_period"])
    assert zeta == pytest.approx(0.7, abs=1e-12) and lon["short_period"].imag > 0
    assert omega == pytest.approx(math.sqrt(20.0 * math.sqrt(TARGETS.cap[0] * TARGETS.cap[1])), rel=1e-12)
    # the phugoid at its open-loop frequency, damped 1.5 x the target minimum (0.044 x 1.5 = 0.066)
    zp, wp = _zeta_omega(lon["phugoid"])
    assert (zp, wp) == (pytest.approx(1.5 * TARGETS.phugoid_damping_min, abs=1e-12), pytest.approx(0.07, rel=1e-12))
    # a low n/alpha: the frequency floor; a damping band above 0.7: its lower end
    low = dataclasses.replace(TARGETS, short_period_damping=(0.8, 1.2), phugoid_damping_min=0.01)
    lon = es.desired_modes("longitudinal", low, None, n_alpha=0.5)
    zeta, omega = _zeta_omega(lon["short_period"])
    assert zeta == pytest.approx(0.8, abs=1e-12) and omega == pytest.approx(TARGETS.short_period_frequency_min_radps)
    assert _zeta_omega(lon["phugoid"]) == (pytest.approx(0.05, abs=1e-12), pytest.approx(0.05, rel=1e-12))
    # a band below 0.7: its upper end; no frequency floor; a phugoid target over 0.7 / 1.5: 0.7
    band = dataclasses.replace(TARGETS, short_period_damping=(0.4, 0.6), short_period_frequency_min_radps=None,
                               phugoid_damping_min=0.6)
    lon = es.desired_modes("longitudinal", band, None, n_alpha=0.5)
    zeta, omega = _zeta_omega(lon["short_period"])
    assert zeta == pytest.approx(0.6, abs=1e-12)
    assert omega == pytest.approx(math.sqrt(0.5 * math.sqrt(TARGETS.cap[0] * TARGETS.cap[1])), rel=1e-12)
    assert _zeta_omega(lon["phugoid"])[0] == pytest.approx(0.7, abs=1e-12)


def test_the_dutch_roll_takes_the_binding_damping_target_with_headroom_and_the_roll_half_its_time():
    # slow open-loop Dutch roll (0.8 rad/s): the frequency floor 1.1; ζ from ζω: 0.385 / 1.1 = 0.35 > 0.209
    lat = es.desired_modes("lateral", TARGETS, _modes(dutch_roll=0.8))
    zeta, omega = _zeta_omega(lat["dutch_roll"])
    assert omega == pytest.approx(TARGETS.dutch_roll_frequency_min_radps, rel=1e-12)
    assert zeta == pytest.approx(min(1.5 * TARGETS.dutch_roll_zeta_omega_min_radps / omega, 0.7), abs=1e-12)
    # fast (4 rad/s): ζω / ω = 0.096 < 0.209: the damping target binds
    lat = es.desired_modes("lateral", TARGETS, _modes(dutch_roll=4.0))
    zeta, omega = _zeta_omega(lat["dutch_roll"])
    assert omega == pytest.approx(4.0) and zeta == pytest.approx(1.5 * TARGETS.dutch_roll_damping_min, abs=1e-12)
    assert lat["dutch_roll"].imag > 0
    assert lat["roll_subsidence"] == complex(-1.0 / (0.5 * TARGETS.roll_time_constant_max_s), 0.0)
    # a high damping target: at most 0.7
    lat = es.desired_modes("lateral", dataclasses.replace(TARGETS, dutch_roll_damping_min=0.6), _modes(dutch_roll=4.0))
    assert _zeta_omega(lat["dutch_roll"])[0] == pytest.approx(0.7, abs=1e-12)
    # a floor on T_R: the roll no faster than the floor with the margin
    floored = dataclasses.replace(TARGETS, roll_time_constant_min_s=0.6)
    t_roll = -1.0 / es.desired_modes("lateral", floored, None)["roll_subsidence"].real
    assert t_roll == pytest.approx(0.6 * 1.1, rel=1e-12)
    low = dataclasses.replace(TARGETS, roll_time_constant_min_s=0.1)      # below T_R max / 2: no effect
    assert -1.0 / es.desired_modes("lateral", low, None)["roll_subsidence"].real == pytest.approx(0.45)


def test_the_achievable_vector_takes_indices_as_a_mask_does():
    A = np.array([[0.0, 1.0, 0.0], [-2.0, -0.5, 1.0], [0.0, 0.0, -4.0]])
    B = np.array([[0.0], [0.0], [4.0]])
    desired = np.array([1.0, 0.3, 0.0])
    by_mask = es.achievable(A, B, -2.0, desired, np.array([True, True, False]))
    by_index = es.achievable(A, B, -2.0, desired, [0, 1])
    np.testing.assert_allclose(by_mask[0], by_index[0], atol=1e-14)
    # (A + B K) v = λ v for any K with K v = w
    v, w = by_index
    K = (w / (v @ v)) * v.reshape(1, -1)
    np.testing.assert_allclose((A + B @ K.real) @ v.real, -2.0 * v.real, atol=1e-12)


def test_a_real_vector_adds_one_equation_a_complex_one_two():
    structure = [(0, np.array([1.0, 0.0])), (0, np.array([0.0, 1.0]))]
    real_v, real_w = np.array([1.0, -2.0]), np.array([4.0])
    k, residual = es.assign(structure, [real_v], [real_w], 1)
    # one equation, two unknowns: the least-norm solution, exactly met
    assert residual < 1e-12 and k @ real_v == pytest.approx(4.0) and np.linalg.norm(k) == pytest.approx(4.0 / np.sqrt(5))
    pair_v, pair_w = np.array([1.0 + 0.0j, -1.0 + 2.0j]), np.array([-3.0 + 4.0j])
    k, residual = es.assign(structure, [pair_v], [pair_w], 1)
    # real parts: k1 - k2 = -3; imaginary: 2 k2 = 4 -> k = [-1, 2]
    np.testing.assert_allclose(k, [-1.0, 2.0], atol=1e-12)
    # two surfaces, one law each: a row per surface and vector, the other surface's gain zero in it
    two = [(0, np.array([1.0, 0.0])), (1, np.array([0.0, 1.0]))]
    k, residual = es.assign(two, [real_v], [np.array([2.0, 6.0])], 2)
    np.testing.assert_allclose(k, [2.0, -3.0], atol=1e-12)
    assert residual < 1e-12
    k, residual = es.assign(two, [real_v, np.array([1.0, 1.0])], [np.array([2.0, 6.0]), np.array([0.0, 0.0])], 2)
    # aileron: k1 = 2 and k1 = 0 -> 1, misses 1 and 1; rudder: -2 k2 = 6 and k2 = 0 -> -2.4, misses 1.2 and 2.4
    np.testing.assert_allclose(k, [1.0, -2.4], atol=1e-12)
    assert residual == pytest.approx(math.sqrt(1.0 + 1.0 + 1.2 ** 2 + 2.4 ** 2), rel=1e-12)


def test_a_gain_whose_row_sees_none_of_the_vectors_is_undetermined():
    structure = [(0, np.array([1.0, 0.0, 0.0])), (1, np.array([0.0, 1.0, 0.0])), (1, np.array([0.0, 0.0, 1.0]))]
    vectors = [np.array([1.0, 1e-9, 0.5]), np.array([0.2, 0.0, 0.0])]
    assert es.undetermined(structure, vectors) == [1]
    assert es.undetermined(structure, [np.array([1.0, 1.0, 1.0])]) == []
    assert es.undetermined(structure, [np.array([1.0, 2e-6, 1.0])]) == []      # above 1e-6 of the largest
    assert es.undetermined(structure, [np.zeros(3)]) == [0, 1, 2]


def test_as_many_real_modes_as_outputs_in_priority_order():
    assert es._modes_to_assign("lateral", 1) == ["dutch_roll"]                 # at least the first
    assert es._modes_to_assign("lateral", 2) == ["dutch_roll"]
    assert es._modes_to_assign("lateral", 3) == ["dutch_roll", "roll_subsidence"]
    assert es._modes_to_assign("longitudinal", 3) == ["short_period"]
    assert es._modes_to_assign("longitudinal", 4) == ["short_period", "phugoid"]


# -- the designer on seed_fighter_full's loops --------------------------------------------------------

def _run(gains):
    import fcs_design as fd
    from fcs_design.design.run import build_plants, modelled_axes_only
    from fcs_design.qualities.analysis import analyze_problem

    problem = fd.load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    analysis = analyze_problem(problem)
    config = dataclasses.replace(modelled_axes_only(problem.design, analysis), gains=gains)
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, config.roll_time_constant_min_s, spec)
    plants = build_plants(analysis, config)
    return plants, targets, es.Eigenstructure().design(plants, targets, config)


@pytest.fixture(scope="module")
def dampers():
    return _run(("K_q", "K_p", "K_r"))


@pytest.fixture(scope="module")
def pitch_pair():
    return _run(("K_q", "K_alpha"))


def _closed_eigenvalues(plants, axis, i, result):
    loop = plants.axis(axis).loops[i]
    return np.linalg.eigvals(loop.matrix({g: float(result.gains[g][i]) for g in loop.gains}))


def test_two_pitch_laws_place_the_short_period_exactly(pitch_pair):
    plants, targets, result = pitch_pair
    assert result.success and result.report["status"] == "exact"
    assert result.summary == "eigenstructure assignment: every assigned eigenvalue placed exactly"
    for i, rec in enumerate(result.report["conditions"]):
        lon = rec["longitudinal"]
        assert lon["assigned"] == ["short_period"] and lon["residual"] < 1e-8
        sp = lon["modes"]["short_period"]
        wanted = complex(*sp["desired_eigenvalue"])
        eig = _closed_eigenvalues(plants, "longitudinal", i, result)
        assert np.min(np.abs(eig - wanted)) < 1e-6 * abs(wanted)
        assert complex(*sp["achieved_eigenvalue"]) == pytest.approx(wanted, abs=1e-6 * abs(wanted))
        # the desired short period of the targets at this condition's n/alpha
        n_alpha = float(plants.n_alpha_g_per_rad[i])
        assert wanted == pytest.approx(es.desired_modes("longitudinal", targets, None, n_alpha)["short_period"])
        assert sp["achieved_distance"] == pytest.approx(sp["distance"], abs=1e-6)
        assert set(lon["unassigned_desired"]) == {"phugoid"}
        assert "lateral" not in rec


def test_the_dampers_report_each_assigned_modes_achieved_root_of_the_closed_loop(dampers):
    plants, targets, result = dampers
    assert result.report["status"] == "least squares" and result.success
    assert result.summary == "eigenstructure assignment: least squares on the laws (assigned eigenvalues approximate)"
    assert result.report["not_posed"] == [n for n, r in targets.requirements.items() if r.target(targets) is not None]
    assert result.designer == "eigenstructure" and set(result.gains) == {"K_q", "K_p", "K_r"}
    for i, rec in enumerate(result.report["conditions"]):
        assert rec["condition"] == plants.names[i]
        # the Dutch roll first; K_p sees no decoupled Dutch roll, so the roll subsidence joins the fit
        assert rec["lateral"]["assigned"] == ["dutch_roll", "roll_subsidence"]
        assert rec["lateral"]["unassigned_desired"] == {}
        for axis in ("longitudinal", "lateral"):
            eig = _closed_eigenvalues(plants, axis, i, result)
            for mode, m in rec[axis]["modes"].items():
                wanted, got = complex(*m["desired_eigenvalue"]), complex(*m["achieved_eigenvalue"])
                j = int(np.argmin(np.abs(eig - wanted)))
                assert got == pytest.approx(eig[j], rel=1e-9, abs=1e-12), (mode, got, eig)
                assert 0.0 <= m["distance"] <= 1.0 + 1e-12 and m["achieved_distance"] >= 0.0
        # the decoupled Dutch roll's vector: β = 1, no roll in it
        dr = rec["lateral"]["modes"]["dutch_roll"]
        assert dr["desired_vector"] == {"beta": 1.0, "p": 0.0, "phi": 0.0}
        v = {s: complex(*x) for s, x in dr["achievable_vector"].items()}
        np.testing.assert_allclose([abs(v["p"]), abs(v["phi"])], 0.0, atol=1e-8 * abs(v["beta"]))
    assert all(abs(v) < 5.0 for g in result.gains.values() for v in g)


def test_the_achieved_distance_is_the_closed_loop_vectors_distance_from_the_desired(dampers):
    """The closed loop's eigenvector of each assigned mode, best scaled onto the desired one in its
    specified entries (β, p, φ for the Dutch roll; p, β for the roll; α, u for the short period)."""
    plants, _, result = dampers
    for i, rec in enumerate(result.report["conditions"]):
        for axis in ("longitudinal", "lateral"):
            loop = plants.axis(axis).loops[i]
            eig, vec = np.linalg.eig(loop.matrix({g: float(result.gains[g][i]) for g in loop.gains}))
            for mode, m in rec[axis]["modes"].items():
                j = int(np.argmin(np.abs(eig - complex(*m["desired_eigenvalue"]))))
                rows = [loop.states.index(s) for s in m["desired_vector"]]
                d = np.array(list(m["desired_vector"].values()), dtype=complex)
                v = vec[rows, j]
                c = np.vdot(v, d) / np.vdot(v, v)
                assert m["achieved_distance"] == pytest.approx(np.linalg.norm(c * v - d) / np.linalg.norm(d),
                                                               rel=1e-6, abs=1e-12), (i, axis, mode)
                # and the achievable vector's own distance, before the least squares over the laws
                a = np.array([complex(*m["achievable_vector"][s]) for s in m["desired_vector"]])
                assert m["distance"] == pytest.approx(np.linalg.norm(a - d) / np.linalg.norm(d), rel=1e-9, abs=1e-15)


def test_an_undetermined_gain_is_judged_relative_to_the_largest_row_seen():
    structure = [(0, np.array([1.0, 0.0, 0.0])), (1, np.array([0.0, 1.0, 0.0])), (1, np.array([0.0, 0.0, 1.0]))]
    vectors = [np.array([1.0, 1e-9, 0.5]), np.array([0.2, 0.0, 0.0])]
    for scale in (1e-3, 1.0, 1e3):                        # the same verdict at any scale of the vectors
        assert es.undetermined(structure, [scale * v for v in vectors]) == [1]


def test_the_desired_dutch_roll_keeps_the_open_loops_frequency(dampers):
    plants, targets, result = dampers
    for i, rec in enumerate(result.report["conditions"]):
        dutch = plants.axis("lateral").open_loop_modes[i].dutch_roll
        wanted = complex(*rec["lateral"]["modes"]["dutch_roll"]["desired_eigenvalue"])
        assert abs(wanted) == pytest.approx(max(dutch.natural_frequency_radps, targets.dutch_roll_frequency_min_radps))
        assert abs(wanted) != pytest.approx(2.0)                        # not the default of a missing mode
    assert result.report["name"] == "eigenstructure assignment (Andry, Shapiro & Chung 1983)"
    assert result.report["iterations"] is None and len(result.report["poses"]) == 1


@pytest.mark.parametrize("gains, axis", [(("K_q",), "longitudinal"), (("K_p", "K_r"), "lateral")])
def test_one_axis_alone_is_assigned_by_least_squares_and_says_so(gains, axis):
    plants, _, result = _run(gains)
    other = "lateral" if axis == "longitudinal" else "longitudinal"
    assert plants.axis(other) is None
    for rec in result.report["conditions"]:
        assert axis in rec and other not in rec and rec[axis]["residual"] > 1e-6
    assert result.report["status"] == "least squares"
    assert set(result.gains) == set(gains)
