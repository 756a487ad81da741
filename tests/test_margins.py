"""Loop-at-a-time stability margins: known analytic answers, delay, unstable airframe, the verdict."""

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from fcs_design.commands import cli, solve
from fcs_design.laws.closed_loop import Actuator, LoopElements, build
from fcs_design.plant.linear_model import LinearModel
from fcs_design.qualities import margins as margins_module
from fcs_design.qualities.margins import condition_margins, loop_margins

from conftest import ROOT

FULL = ROOT / "problems" / "seed_fighter_full.yaml"


def cubic_model():
    """q/δe = −1/(s + 1)³, so that with elevator += K_q q the return ratio is L = K_q/(s + 1)³."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -3.0, -3.0]])   # companion of (s + 1)³
    B = np.array([[0.0], [0.0], [-1.0]])
    return LinearModel("longitudinal", ("x1", "x2", "q"), ("elevator",), A[::-1, ::-1].copy(), B[::-1].copy())


def test_cubic_loop_has_the_textbook_margins():
    """L = 2/(s+1)³: GM = 8/2 at ω = √3, |L| = 1 at ω = √(2^(2/3) − 1), PM = 180° − 3 atan ω."""
    loop = build(cubic_model(), ("K_q",))
    m = condition_margins([cubic_model()], {"K_q": 2.0}, LoopElements())["pitch"]
    wc = math.sqrt(2.0 ** (2.0 / 3.0) - 1.0)
    pm = 180.0 - 3.0 * math.degrees(math.atan(wc))
    assert m.gain_margin_db == pytest.approx(20.0 * math.log10(4.0), abs=1e-6)
    assert m.gain_margin_frequency_radps == pytest.approx(math.sqrt(3.0), rel=1e-6)
    assert m.phase_margin_deg == pytest.approx(pm, abs=1e-6)
    assert m.crossover_radps == pytest.approx(wc, rel=1e-6)
    assert m.delay_margin_s == pytest.approx(math.radians(pm) / wc, rel=1e-6)
    # disk margin: alpha = min 2|1 + L|/|1 − L|, evaluated here on a fine grid of our own
    w = np.linspace(0.01, 10.0, 200001)
    L = 2.0 / (1j * w + 1.0) ** 3
    assert m.disk_margin == pytest.approx(np.min(2.0 * np.abs(1 + L) / np.abs(1 - L)), rel=1e-4)
    assert m.ok and m.unstable_poles == 0 and m.gain_reduction_margin_db is None
    # the builder's broken loop is this L
    A, B, C = loop.broken_loop({"K_q": 2.0}, "elevator")
    s = 0.7j
    assert (C @ np.linalg.solve(s * np.eye(3) - A, B))[0, 0] == pytest.approx(2.0 / (s + 1.0) ** 3)


# A fine reference grid (the 4000 points the margins were once evaluated on) for python-control.
FINE = np.logspace(-3.0, 3.5, 4000)


def test_disk_margin_is_python_controls():
    """Our refined disk margin against control.disk_margins on a seed loop with an actuator.

    python-control takes the minimum over the frequencies it is given: on a fine grid with
    our minimum's frequency added it is our value (to 1e-9); on the fine grid alone it is
    no lower than ours (the refinement finds the minimum between grid points) and within 1e-5.
    """
    import control

    from fcs_design.io.problem import load_problem
    from fcs_design.qualities.analysis import analyze_problem

    problem = load_problem(FULL)
    model = analyze_problem(problem).conditions[0].open_loop.lateral
    loop = build(model, ("K_p", "K_r"), problem.loop)
    A, B, C = loop.broken_loop({"K_p": 0.07, "K_r": 0.2}, "rudder")
    ours = loop_margins(A, B, C, "yaw", "rudder")
    sys = control.ss(A, B, C, 0)
    dm, dgm, dpm = control.disk_margins(sys, np.sort(np.append(FINE, ours.disk_frequency_radps)), skew=0.0)
    assert ours.disk_margin == pytest.approx(float(dm), rel=1e-9)
    assert ours.disk_phase_margin_deg == pytest.approx(float(dpm), rel=1e-9)
    assert ours.disk_gain_margin_db == pytest.approx(float(dgm), rel=1e-9)
    on_grid = float(control.disk_margins(sys, FINE, skew=0.0)[0])
    assert ours.disk_margin <= on_grid * (1.0 + 1e-12)
    assert ours.disk_margin == pytest.approx(on_grid, rel=1e-5)


def test_an_exact_delay_takes_its_phase_at_the_crossover():
    tau = 0.1
    m = condition_margins([cubic_model()], {"K_q": 2.0}, LoopElements(delay_s=tau))["pitch"]
    wc = math.sqrt(2.0 ** (2.0 / 3.0) - 1.0)            # a delay leaves |L| alone
    assert m.crossover_radps == pytest.approx(wc, rel=1e-3)
    assert m.phase_margin_deg == pytest.approx(180.0 - 3.0 * math.degrees(math.atan(wc)) - math.degrees(tau * wc),
                                               abs=0.05)
    # phase crossover of 2 e^{-jωτ}/(jω+1)³: 3 atan ω + τ ω = π
    w180 = brentq(lambda w: 3.0 * math.atan(w) + tau * w - math.pi, 0.5, 3.0)
    assert m.gain_margin_frequency_radps == pytest.approx(w180, rel=1e-3)
    assert m.gain_margin_db == pytest.approx(20.0 * math.log10((1.0 + w180 ** 2) ** 1.5 / 2.0), abs=0.02)


@pytest.mark.parametrize("k, ok", [(2.0, True), (1.5, False)])
def test_an_unstable_airframe_reports_its_gain_reduction_margin(k, ok):
    """L = k/(s − 1): stable closed loop for k > 1; a gain reduction by 1/k destabilises."""
    model = LinearModel("longitudinal", ("q",), ("elevator",), np.array([[1.0]]), np.array([[-1.0]]))
    m = condition_margins([model], {"K_q": k}, LoopElements())["pitch"]
    assert m.unstable_poles == 1
    assert m.gain_reduction_margin_db == pytest.approx(-20.0 * math.log10(k), abs=1e-6)
    assert m.gain_margin_db is None                                  # no upper limit
    wc = math.sqrt(k * k - 1.0)                                      # |k/(jω − 1)| = 1
    assert m.phase_margin_deg == pytest.approx(math.degrees(math.atan(wc)), abs=1e-6)
    assert m.ok is ok
    if not ok:
        assert "gain-reduction margin -3.52 dB" in m.failures[0]


def test_crossovers_below_006_hz_are_not_graded():
    """L = 0.05/(s + 0.01) crosses |L| = 1 at 0.049 rad/s only, below 0.06 Hz."""
    A = np.array([[-0.01]])
    m = loop_margins(A, np.array([[1.0]]), np.array([[0.05]]), "pitch", "elevator")
    # |L| = 0.05/|jω + 0.01| = 1 at ω ≈ 0.049 < 0.377 rad/s
    assert m.phase_margin_deg is None and m.crossovers_radps == () and m.ok


def test_seed_full_results_carry_margins_per_loop(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        cli.run(solve.main, [str(FULL), "--out", str(tmp_path), "--no-report"])
    assert info.value.code == 0
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["margins_ok"] is True
    for c in results["conditions"]:
        assert set(c["margins"]) == {"pitch", "roll", "yaw"}
        for loop, m in c["margins"].items():
            assert {"gain_margin_db", "phase_margin_deg", "crossover_radps", "delay_margin_s", "disk_margin"} <= set(m)
            assert m["ok"] and m["failures"] == []
            assert m["gain_margin_db"] is None or m["gain_margin_db"] >= 6.0
            # python-control's signed phase margin: a crossover with phase lead reads negative
            assert m["phase_margin_deg"] is None or abs(m["phase_margin_deg"]) >= 45.0
            assert m["closed_loop_stable"] and m["disk_margin"] >= m["disk_margin_required"]
    # the stiffest pitch damper (C3) crosses |L| = 1; a light one may stay below it everywhere
    assert results["conditions"][2]["margins"]["pitch"]["phase_margin_deg"] is not None
    assert (tmp_path / "gains.json").exists()


def test_modes_met_but_margins_not_is_exit_1_with_the_diagnosis(tmp_path, capsys, monkeypatch):
    # the seed's C3 pitch loop has 83 deg: ask 120 deg and the same Level 1 modes are not ready
    monkeypatch.setattr(margins_module, "REQUIRED_PHASE_MARGIN_DEG", 120.0)
    with pytest.raises(SystemExit) as info:
        cli.run(solve.main, [str(FULL), "--out", str(tmp_path), "--no-report"])
    out, err = capsys.readouterr()
    assert info.value.code == 1
    assert "modes Level 1 but stability margins NOT met" in out
    assert "the modes meet Level 1 but the stability margins are not met" in err
    assert "C3: pitch loop (broken at the elevator): phase margin" in err
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["all_level1"] is True and results["margins_ok"] is False
    assert not (tmp_path / "gains.json").exists()


# The seed's C1 longitudinal model (the course report's A and B) with M_alpha turned from
# -9.50 to +2.0 1/s²: a relaxed-stability airframe (Cm_alpha > 0) that K_alpha must stabilise.
RELAXED = {
    "name": "relaxed", "atmosphere": "report", "flying_qualities": {"class": "IV", "category": "A"},
    "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8, "state_space": {"longitudinal": {
        "states": ["u", "alpha", "q", "theta"], "inputs": ["elevator"], "n_alpha": 26.5,
        "A": [[-0.0092, 0.0223, 0.0, -0.0382], [-0.0765, -1.0798, 1.0, 0.0], [0.0237, 2.0, -0.8851, 0.0],
              [0.0, 0.0, 1.0, 0.0]],
        "B": [[0.0], [-0.1565], [-22.6886], [0.0]]}}}],
    "design": {"feedback": {"pitch": ["q", "alpha"], "roll": [], "yaw": []}},
    "loop": {"actuators": {"elevator": {"bandwidth_radps": 13.0, "position_limit_deg": 25.0,
                                        "rate_limit_degps": 60.0}}},
}


def test_relaxed_stability_gain_reduction_margin_is_where_the_eigenvalues_cross():
    """Level 1 modes, but cutting the elevator loop's gains by 5.6 dB destabilises it: not ready.

    Independent answer: the largest factor k < 1 on every elevator gain at which the
    closed loop has a root in the right half-plane, found by bisection on eigenvalues.
    """
    from fcs_design.design.grade import check_gains
    from fcs_design.io.problem import load_problem

    problem = load_problem(RELAXED)
    gains = {"K_q": 0.15, "K_alpha": 0.14}
    outcome = check_gains(problem, {"C1": gains})
    assert outcome.all_level1 and not outcome.margins_ok and not outcome.ready
    m = outcome.margins["C1"]["pitch"]
    assert m.unstable_poles == 1
    loop = build(outcome.analysis.conditions[0].open_loop.longitudinal, tuple(gains), problem.loop)

    def unstable(k):
        return np.max(np.linalg.eigvals(loop.matrix({g: k * v for g, v in gains.items()})).real) > 0.0

    assert not unstable(1.0) and unstable(0.0)
    lo, hi = 0.0, 1.0                     # unstable at lo, stable at hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if unstable(mid) else (lo, mid)
    assert m.gain_reduction_margin_db == pytest.approx(20.0 * math.log10(hi), abs=1e-3)
    assert -6.0 < m.gain_reduction_margin_db < -5.0
    assert any("gain-reduction margin -5.6" in line for line in outcome.diagnosis)
    assert "the modes meet Level 1 but the stability margins are not met" in " ".join(outcome.diagnosis)


def test_the_modal_frequency_response_agrees_with_a_direct_solve():
    from fcs_design.qualities.margins import _response

    rng = np.random.default_rng(3)
    A = rng.normal(size=(6, 6)) - 2.0 * np.eye(6)
    B, C = rng.normal(size=(6, 1)), rng.normal(size=(1, 6))
    direct = np.array([(C @ np.linalg.solve(1j * w * np.eye(6) - A, B))[0, 0] for w in FINE[::50]])
    assert np.allclose(_response(A, B, C, FINE[::50]), direct, rtol=1e-9, atol=1e-12)
    # a defective A (a Jordan block) takes the batched solve
    J = np.array([[-1.0, 1.0], [0.0, -1.0]])
    w = np.array([0.5, 2.0])
    exact = [(np.array([[1.0, 0.0]]) @ np.linalg.solve(1j * x * np.eye(2) - J, np.array([[0.0], [1.0]])))[0, 0]
             for x in w]
    assert np.allclose(_response(J, np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]), w), exact)


@pytest.mark.parametrize("case", ["seed_actuator", "cubic_delay", "unstable"])
def test_crossovers_are_python_controls(case):
    """Our bracketed-and-refined crossovers against control.stability_margins(returnall=True)."""
    import control

    if case == "unstable":
        A, B, C = np.array([[1.0]]), np.array([[1.0]]), np.array([[3.0]])          # L = 3/(s − 1)
        delay = 0.0
    elif case == "cubic_delay":
        A, B, C = build(cubic_model(), ("K_q",)).broken_loop({"K_q": 2.0}, "elevator")
        delay = 0.1
    else:
        import fcs_design as fd

        problem = fd.load_problem(FULL)
        design = fd.solve(problem)
        c = design.outcome.analysis.conditions[2]
        loop = build(c.open_loop.lateral, ("K_p", "K_r"), problem.loop)
        A, B, C = loop.broken_loop(design.gains["C3"], "rudder")
        delay = 0.0
    ours = [np.array(x, dtype=float) for x in margins_module._system_crossings([(A, B, C)], delay)[0][:4]]
    if delay:
        L_jw = margins_module._response(A, B, C, FINE) * np.exp(-1j * FINE * delay)
        theirs = control.stability_margins(control.frd(L_jw, FINE), returnall=True)
    else:
        theirs = control.stability_margins(control.ss(A, B, C, np.zeros((1, 1))), returnall=True)
    gm, pm, _, wpc, wgc, _ = (np.atleast_1d(np.asarray(x, dtype=float)) for x in theirs)
    # the phase crossovers that matter: where |L| is not negligible (a delay's phase keeps
    # winding where the loop has long rolled off) and on the grid's range
    top = FINE[-1]
    mine = ours[0] < 1e3
    theirs_kept = (gm < 1e3) & (wpc <= top)
    assert np.allclose(np.sort(ours[0][mine]), np.sort(gm[theirs_kept]), rtol=1e-4)
    assert np.allclose(np.sort(ours[2][mine]), np.sort(wpc[theirs_kept]), rtol=1e-4, atol=1e-9)
    kept = wgc <= top
    assert np.allclose(np.sort(ours[3]), np.sort(wgc[kept]), rtol=1e-4)
    assert np.allclose(np.sort(ours[1]), np.sort(pm[kept]), atol=1e-3)


def test_batched_margins_are_the_one_loop_margins():
    """many_loop_margins (what design_margins uses) gives loop_margins's numbers loop by loop:
    seed loops of two sizes with and without delay, an unstable airframe, and a defective
    (badly conditioned) loop that takes the one-at-a-time path."""
    from fcs_design.io.problem import load_problem
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.margins import many_loop_margins

    problem = load_problem(FULL)
    systems, names = [], []
    for c, gains in zip(analyze_problem(problem).conditions,
                        ({"K_q": -0.3, "K_p": -0.2, "K_r": 0.8}, {"K_q": -0.1, "K_p": -0.05, "K_r": 0.3},
                         {"K_q": -0.6, "K_p": -0.4, "K_r": 1.2})):
        for model, loops in ((c.open_loop.longitudinal, (("pitch", "elevator"),)),
                             (c.open_loop.lateral, (("roll", "aileron"), ("yaw", "rudder")))):
            loop = build(model, tuple(g for g in gains if g in ("K_q",) or model.axis == "lateral"
                                      and g != "K_q"), problem.loop)
            for name, surface in loops:
                systems.append(loop.broken_loop(gains, surface))
                names.append((name, surface))
    unstable = np.array([[0.5, 1.0], [0.0, -2.0]])                       # a root at +0.5
    systems.append((unstable, np.array([[0.0], [1.0]]), np.array([[-3.0, -1.0]])))
    names.append(("pitch", "elevator"))
    jordan = np.array([[-1.0, 1.0], [0.0, -1.0]])                         # defective: the solve path
    systems.append((jordan, np.array([[0.0], [1.0]]), np.array([[2.0, 0.5]])))
    names.append(("pitch", "elevator"))
    for delay in (0.0, 0.03):
        batched = many_loop_margins(systems, names, delay)
        alone = [loop_margins(A, B, C, n, s, delay) for (A, B, C), (n, s) in zip(systems, names)]
        assert batched == alone
    assert any(m.unstable_poles for m in alone) and any(m.gain_margin_db is not None for m in alone)
