"""The law registry and the closed-loop builder: any order, checked against hand-built loops."""

import csv
import dataclasses
import io
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from fcs_design.design.config import DesignConfig
from fcs_design.design.pole_matching import adjugate_rows, adjugate_rows_at, charpoly, multiaffine_charpoly
from fcs_design.design.run import solve_problem
from fcs_design.design.verify import check_condition
from fcs_design.io.problem import load_problem
from fcs_design.laws import registry
from fcs_design.laws.closed_loop import Actuator, LoopElements, SensorLag, Washout, build, pade
from fcs_design.report.render import solve_files
from fcs_design.io.results import solve_record

from conftest import SEED_PROBLEM


@pytest.fixture(scope="module")
def seed():
    return load_problem(SEED_PROBLEM)


@pytest.fixture(scope="module")
def ideal(seed):
    return solve_problem(seed)


# ---------------------------------------------------------------- charpoly

@settings(max_examples=60, deadline=None)
@given(st.integers(min_value=1, max_value=9), st.integers(min_value=0, max_value=2**31 - 1))
def test_faddeev_leverrier_agrees_with_numpy(n, seed_value):
    m = np.random.default_rng(seed_value).normal(size=(n, n)) * 3.0
    ours = charpoly(m.tolist())
    assert np.allclose(ours, np.poly(m)[1:], rtol=1e-8, atol=1e-8 * np.max(np.abs(np.poly(m))))


@settings(max_examples=60, deadline=None)
@given(st.integers(min_value=2, max_value=9), st.integers(min_value=0, max_value=2**31 - 1))
def test_adjugate_rows_give_the_eigenvector_ratio(n, seed_value):
    """The designer's |φ/β| of the Dutch roll: the ratio of two rows of adj(λI − A) at a
    complex eigenvalue is the eigenvector's |v_i / v_j| (numpy's eig as the reference)."""
    rng = np.random.default_rng(seed_value)
    m = rng.normal(size=(n, n)) * 3.0
    w, V = np.linalg.eig(m)
    pairs = np.flatnonzero(w.imag > 1e-3)
    if pairs.size == 0:
        m[0, 1], m[1, 0] = 30.0, -30.0                  # make one oscillatory pair (almost surely)
        w, V = np.linalg.eig(m)
        pairs = np.flatnonzero(w.imag > 1e-3)
    assume(pairs.size > 0)
    k = pairs[0]
    if np.min(np.abs(np.delete(w, k) - w[k])) < 1e-3 or abs(V[0, k]) < 1e-6:
        return                                           # a near-double root: the ratio is not defined
    chains = adjugate_rows(m.tolist(), charpoly(m.tolist()), range(n))
    rows = np.array([[np.array(r, dtype=float) for r in chains[i]] for i in range(n)])   # (row, k, column)
    adj = np.einsum("ikj,k->ij", rows.astype(complex), w[k] ** (n - 1 - np.arange(n)))
    # the rows are those of adj(λI − M): adj (λI − M) = det(λI − M) I = 0 at an eigenvalue
    assert np.allclose(adj @ (w[k] * np.eye(n) - m), 0.0, atol=1e-7 * np.max(np.abs(adj)) * np.max(np.abs(m)) + 1e-9)
    first, other = adjugate_rows_at(chains, (1, 0), w[k].real, w[k].imag ** 2)
    assert np.sqrt(first / other) == pytest.approx(abs(V[1, k] / V[0, k]), rel=1e-6)


@pytest.fixture(scope="module")
def full_models():
    from fcs_design.qualities.analysis import analyze_problem
    problem = load_problem("problems/seed_fighter_full.yaml")
    return problem, analyze_problem(problem)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(min_value=-3.0, max_value=3.0), min_size=3, max_size=3),
       st.sampled_from([("longitudinal", ("K_q",)), ("longitudinal", ("K_alpha", "K_q")),
                        ("lateral", ("K_p", "K_r")), ("lateral", ("K_r",))]),
       st.sampled_from([0.0, 0.03]))
def test_multiaffine_charpoly_is_the_closed_loops_characteristic_polynomial(full_models, values, case, delay):
    """The designer's polynomial, Σ_S Π K_g d_S(s), against numpy's poly of A_cl at random gains
    (real loops: actuators, washout, a Padé delay; two gains on one surface included)."""
    problem, analysis = full_models
    axis, gains = case
    elements = dataclasses.replace(problem.loop, delay_s=delay, pade_order=2)
    loops = [build(getattr(c.open_loop, axis), gains, elements) for c in analysis.conditions]
    scales = {g: 0.5 + i for i, g in enumerate(gains)}
    d = multiaffine_charpoly(loops, gains, scales)
    k = dict(zip(gains, values))
    for i, loop in enumerate(loops):
        ours = sum(np.prod([k[g] for g in S]) * d[S][i] for S in d)
        reference = np.poly(loop.matrix(k))[1:].real
        assert np.allclose(ours, reference, rtol=1e-7, atol=1e-9 * np.max(np.abs(reference)))


def test_pade_is_all_pass_with_the_delay_phase():
    for order in (1, 2, 3):
        A, B, C, D = pade(0.1, order)
        for w in (0.3, 1.0, 3.0):
            H = (C @ np.linalg.solve(1j * w * np.eye(order) - A, B) + D)[0, 0]
            assert abs(H) == pytest.approx(1.0, abs=1e-12)
            assert np.angle(H) == pytest.approx(-0.1 * w, abs=0.05 * (0.1 * w) ** (2 * order - 1) + 1e-9)


# ---------------------------------------------------------------- builder vs hand-built loops

def hand_built_lateral(model, K_p, K_r, wa, tau_w):
    """[β φ p r | δa δr | z]: first-order actuators, washout z' = −z/τ + r/τ on r, r_w = r − z."""
    A, B = model.A, model.B
    M = np.zeros((7, 7))
    M[:4, :4] = A
    M[:4, 4:6] = B
    M[4, 4] = M[5, 5] = -wa
    M[4, 2] += wa * K_p                       # δa' = wa (K_p p − δa)
    M[5, 3] += wa * K_r                       # δr' = wa (K_r (r − z) − δr)
    M[5, 6] -= wa * K_r
    M[6, 6] = -1.0 / tau_w
    M[6, 3] = 1.0 / tau_w
    return M


def test_builder_matches_a_hand_built_lateral_loop(ideal):
    model = ideal.analysis.conditions[0].open_loop.lateral
    elements = LoopElements(actuators=(Actuator("aileron", 20.0), Actuator("rudder", 20.0)),
                            washouts=(Washout("r", 1.0),))
    loop = build(model, ("K_p", "K_r"), elements)
    assert loop.states == ("beta", "phi", "p", "r", "actuator_aileron", "actuator_rudder", "washout_r")
    A = loop.matrix({"K_p": 0.3, "K_r": -0.7})
    assert np.allclose(A, hand_built_lateral(model, 0.3, -0.7, 20.0, 1.0), atol=1e-12)
    assert np.allclose(sorted(loop.element_poles.real), [-20.0, -20.0, -1.0])


def test_second_order_actuator_sensor_lag_and_delay_have_their_own_poles(ideal):
    model = ideal.analysis.conditions[0].open_loop.longitudinal
    elements = LoopElements(actuators=(Actuator("elevator", natural_frequency_radps=40.0, damping_ratio=0.7),),
                            sensor_lags=(SensorLag("q", 0.02),), delay_s=0.02, pade_order=2)
    loop = build(model, ("K_q",), elements)
    assert len(loop.states) == 4 + 2 + 2 + 1
    poles = np.sort_complex(loop.element_poles)
    expected = np.sort_complex(np.concatenate([np.roots([1, 56.0, 1600.0]), [-50.0],
                                               np.linalg.eigvals(pade(0.02, 2)[0])]))
    assert np.allclose(poles, expected)
    # the open loop (gain zero) keeps the airframe's own roots
    airframe = np.sort_complex(np.linalg.eigvals(model.A))
    closed0 = np.linalg.eigvals(loop.matrix({}))
    assert all(np.min(np.abs(closed0 - r)) < 1e-9 for r in airframe)


def test_broken_loop_return_ratio_closes_to_the_closed_loop(ideal):
    """1 + L(s) vanishes exactly at the closed-loop poles."""
    model = ideal.analysis.conditions[1].open_loop.lateral
    loop = build(model, ("K_p", "K_r"), LoopElements(actuators=(Actuator("rudder", 15.0),)))
    gains = {"K_p": 0.1, "K_r": 0.4}
    A, B, C = loop.broken_loop(gains, "rudder")
    for pole in np.linalg.eigvals(loop.matrix(gains)):
        L = (C @ np.linalg.solve(pole * np.eye(len(A)) - A, B))[0, 0]
        assert abs(1.0 + L) < 1e-6 * (1 + abs(L))


# ---------------------------------------------------------------- design of a 5-state plant

LEVEL1_IV_A = {"zsp": (0.35, 1.30), "cap": (0.28, 3.6), "zd": 0.19, "wd": 1.0, "zwd": 0.35, "tr": 1.0}


def test_five_state_design_matches_the_four_state_one(seed, ideal):
    """A fast first-order elevator actuator (400 rad/s) changes nothing that matters."""
    fast = dataclasses.replace(seed, loop=LoopElements(actuators=(Actuator("elevator", 400.0),)))
    outcome = solve_problem(fast)
    assert outcome.all_level1, outcome.diagnosis
    assert outcome.plants.longitudinal.states[-1] == "actuator_elevator"
    for c, five, four in zip(outcome.analysis.conditions, outcome.checks, ideal.checks):
        for g in ("K_q", "K_p", "K_r"):
            assert five.gains[g] == pytest.approx(four.gains[g], rel=0.01), (c.name, g)
        # independent: the 5-state closed loop built here by hand, graded by our own numbers
        lon = c.open_loop.longitudinal
        M = np.zeros((5, 5))
        M[:4, :4] = lon.A
        M[:4, 4] = lon.B[:, 0]
        M[4, 4] = -400.0
        M[4, 2] = 400.0 * five.gains["K_q"]
        eig = np.linalg.eigvals(M)
        assert np.allclose(np.sort_complex(eig), np.sort_complex(five.closed_loop.longitudinal_modes.eigenvalues))
        sp = max((e for e in eig if e.imag > 1e-6), key=abs)
        zeta, wn = -sp.real / abs(sp), abs(sp)
        assert LEVEL1_IV_A["zsp"][0] <= zeta <= LEVEL1_IV_A["zsp"][1]
        assert LEVEL1_IV_A["cap"][0] <= wn**2 / lon.n_alpha_g_per_rad <= LEVEL1_IV_A["cap"][1]


def test_real_loop_design_is_level1_and_keeps_element_poles_fast(seed):
    elements = LoopElements(actuators=tuple(Actuator(s, 20.0) for s in ("elevator", "aileron", "rudder")),
                            washouts=(Washout("r", 1.0),))
    outcome = solve_problem(dataclasses.replace(seed, loop=elements))
    assert outcome.all_level1, outcome.diagnosis
    for check in outcome.checks:
        lat = check.closed_loop.lateral
        assert lat.A.shape == (7, 7)
        dr = check.closed_loop.lateral_modes.dutch_roll
        assert dr.damping_ratio >= LEVEL1_IV_A["zd"]
        assert np.max(np.linalg.eigvals(lat.A).real) < 0.0


# ---------------------------------------------------------------- a law added in one place

def test_a_law_added_to_the_registry_flows_everywhere(seed, monkeypatch, tmp_path):
    # a bank-angle law under a name of its own (the registry has K_phi since issue 21)
    phi = registry.Law("K_bank", "roll", "phi", "rad", "rad/rad", r"$K_b$", "attitude/phi-rad", (-2.0, 2.0))
    monkeypatch.setitem(registry.LAWS, "K_bank", phi)
    config = DesignConfig(gains=("K_q", "K_p", "K_bank", "K_r"), limits={"K_bank": (0.05, 1.0)})
    problem = dataclasses.replace(seed, design=config)
    outcome = solve_problem(problem)
    assert outcome.all_level1, outcome.diagnosis
    k_bank = [c.gains["K_bank"] for c in outcome.checks]
    assert all(k >= 0.05 - 1e-6 for k in k_bank)
    # the check closes the bank-angle loop: it moves the lateral roots
    c0 = outcome.analysis.conditions[0]
    without = check_condition("C1", None, c0.open_loop.lateral, {**outcome.checks[0].gains, "K_bank": 0.0},
                              problem.flying_qualities)
    assert not np.allclose(np.sort_complex(without.closed_loop.lateral_modes.eigenvalues),
                           np.sort_complex(outcome.checks[0].closed_loop.lateral_modes.eigenvalues))
    files = solve_files(outcome, solve_record(outcome), with_report=False)
    gains = json.loads(files["gains.json"])
    assert gains["control_laws"]["K_bank"]["law"] == "aileron += K_bank * phi"
    assert [c["gains"]["K_bank"] for c in gains["conditions"]] == pytest.approx(k_bank, rel=1e-9)
    rows = list(csv.DictReader(io.StringIO(files["gains.csv"])))
    assert [float(r["K_bank"]) for r in rows] == pytest.approx(k_bank, rel=1e-9)
    root = ET.fromstring(files["fcs_jsbsim.xml"])
    reads = [c.findtext("input") for c in root.iter("scheduled_gain")]
    # φ is fed back as its change since engagement (the linear model's perturbation), read from attitude/phi-rad
    assert "fcs/sas/phi-from-trim-rad" in reads
    assert "attitude/phi-rad" in [c.findtext("input") for c in root.iter("summer")]


def test_the_laws_as_a_full_state_feedback_close_the_same_loop(ideal):
    model = ideal.analysis.conditions[0].open_loop.lateral
    loop = build(model, ("K_p", "K_r"), LoopElements(actuators=(Actuator("rudder", 20.0),), washouts=(Washout("r", 1.0),)))
    gains = {"K_p": 0.3, "K_r": -0.7}
    assert np.allclose(loop.A + loop.input_matrix() @ loop.feedback(gains), loop.matrix(gains), atol=1e-12)
