"""The criteria written for augmented aircraft (issue 19) and the manoeuvres that test authority.

Hand-worked cases: a first-order roll's time to bank, a delayed integrator's bandwidth
and phase delay, a second-order pitch rate's dropback (Gibson's Tθ2 − 2ζ/ω); the
boundaries graded at their edges; the sources cited; every criterion and the
``authority`` record in results.json and the report of the shipped seed problems.
"""

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from fcs_design.laws.closed_loop import Actuator, LoopElements, build
from fcs_design.plant.linear_model import LinearModel
from fcs_design.qualities.authority import (AUTHORITY_MANOEUVRES, DEFAULT_FULL_DEFLECTION_RAD, manoeuvres_for,
                                            pilot_command_rad, time_on_limit_s, time_to_bank_s)
from fcs_design.qualities.criteria import Evidence, registered_criterion
from fcs_design.qualities.criteria.bandwidth import attitude_bandwidth, grade_bandwidth
from fcs_design.qualities.criteria.dropback import dropback, grade_dropback
from fcs_design.qualities.criteria.roll_performance import ROLL_PERFORMANCE, grade_roll_performance
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec
from fcs_design.qualities.pilot_paths import PilotPath
from fcs_design.qualities.time_response import simulate

from conftest import ROOT

NEW = ("roll_performance", "roll_ratchet", "pitch_bandwidth", "roll_bandwidth", "pitch_dropback",
       "roll_rate_oscillation", "bank_oscillation", "sideslip_excursion", "olop")


# --- authority: the manoeuvres and their measures --------------------------------------------------------

def _roll_model(L=40.0, T_R=0.5):
    """p/δa = L/(s + 1/T_R), φ' = p."""
    return LinearModel("lateral", ("phi", "p"), ("aileron",), np.array([[0.0, 1.0], [0.0, -1.0 / T_R]]),
                       np.array([[0.0], [L]]))


def test_full_stick_is_the_position_limit_else_the_stated_default():
    assert pilot_command_rad("aileron", LoopElements()) == DEFAULT_FULL_DEFLECTION_RAD == math.radians(20.0)
    act = Actuator("aileron", 20.0, position_limit_rad=0.3, rate_limit_radps=1.0)
    assert pilot_command_rad("aileron", LoopElements(actuators=(act,))) == 0.3
    assert pilot_command_rad("aileron", LoopElements(actuators=(act,)), 0.5) == 0.15
    roll, pull, pedal = manoeuvres_for(LoopElements(actuators=(act,)))
    assert (roll.surface, roll.kind, roll.amplitude_rad) == ("aileron", "step", 0.3)
    assert pull.amplitude_rad == -DEFAULT_FULL_DEFLECTION_RAD          # nose up: negative elevator
    assert [m.name for m in AUTHORITY_MANOEUVRES] == ["full_stick_roll", "full_stick_pull", "pedal_step"]


def test_time_to_bank_of_a_first_order_roll_is_the_analytic_one():
    L, T_R = 40.0, 0.5
    loop = build(_roll_model(L, T_R), ())
    roll = manoeuvres_for(LoopElements())[0]
    r = simulate([loop], [{}], roll)
    d = roll.amplitude_rad
    for bank in (30.0, 90.0, 360.0):
        phi = lambda t: L * d * T_R * (t - T_R * (1.0 - math.exp(-t / T_R))) - math.radians(bank)
        exact = brentq(phi, 1e-6, 10.0)
        assert time_to_bank_s(r.time_s, r.states["phi"][0], bank) == pytest.approx(exact, abs=2e-4)


def test_time_to_bank_is_none_when_not_reached_and_interpolates_between_samples():
    t = np.array([0.0, 1.0, 2.0])
    assert time_to_bank_s(t, np.radians([0.0, 10.0, 20.0]), 30.0) is None
    assert time_to_bank_s(t, np.radians([0.0, -20.0, -40.0]), 30.0) == pytest.approx(1.5)


def test_time_on_limit_counts_the_samples_on_the_limit():
    t = np.arange(6) * 0.1
    assert time_on_limit_s(t, np.array([0.0, 1.0, 1.0, -1.0, 0.5, 1.0]), 1.0) == pytest.approx(0.3)
    assert time_on_limit_s(t, np.ones(6), None) == 0.0


def test_a_rate_limited_full_stick_roll_sits_on_its_rate_limit_while_the_surface_travels():
    act = Actuator("aileron", 20.0, position_limit_rad=0.2, rate_limit_radps=0.5)
    elements = LoopElements(actuators=(act,))
    loop = build(_roll_model(), (), elements)
    r = simulate([loop], [{}], manoeuvres_for(elements)[0], elements)
    h = r.surfaces["aileron"]
    on_rate = time_on_limit_s(r.time_s, h.rate_radps[0], act.rate_limit_radps)
    assert on_rate == pytest.approx(0.2 / 0.5, abs=0.05)           # 0.2 rad at 0.5 rad/s
    # full stick is the stop itself: the first-order actuator is on it once within 1e-9 of it
    # (0.4 s of rate-limited travel, then ln(0.5/20 / 1e-9 / 0.2)/20 = 0.89 s of approach)
    on_stop = time_on_limit_s(r.time_s, h.deflection_rad[0], act.position_limit_rad, 1e-9)
    assert on_stop == pytest.approx(6.0 - 0.4 - math.log(0.5 / 20.0 / (1e-9 * 0.2)) / 20.0, abs=0.05)


# --- roll performance ----------------------------------------------------------------------------------

def _roll_record(t90=None, t60=None, t30=None):
    return {"surface": "aileron", "command_deg": 20.0, "duration_s": 6.0,
            "closed_loop": {"time_to_bank_s": {"30": t30, "60": t60, "90": t90}}}


@pytest.mark.parametrize("t, level", [(1.3, 1), (1.3 + 1e-9, 2), (1.7, 2), (2.6, 3), (2.6 + 1e-9, 4), (None, 4)])
def test_roll_performance_class_iv_category_a_at_its_edges(t, level):
    g = grade_roll_performance(_roll_record(t90=t), FlyingQualitiesSpec("IV", "A"))
    assert g.level == level
    assert g.checks[0].parameter == "time_to_bank_90deg_s" and g.checks[0].level1_max == 1.3
    assert "unverified" in g.note


def test_roll_performance_class_i_reads_table_ixa_and_class_iii_is_said_not_found():
    g = grade_roll_performance(_roll_record(t60=1.3), FlyingQualitiesSpec("I", "A"))
    assert (g.level, g.checks[0].parameter) == (1, "time_to_bank_60deg_s")
    assert "unverified" not in (g.note or "")
    assert ROLL_PERFORMANCE["II-C", "C"] == (25.0, (1.0, 1.5, 2.0), True)
    g = grade_roll_performance(_roll_record(t30=0.5), FlyingQualitiesSpec("III", "C"))
    assert g.level is None and "was found: not graded" in g.note
    g = grade_roll_performance(_roll_record(t90=1.0), FlyingQualitiesSpec("IV", "A", "CO"))
    assert g.level == 1 and "Flight Phase CO's own table" in g.note


def test_roll_performance_gates_and_cites_its_table():
    c = registered_criterion("roll_performance")
    assert c.gating and "3.3.4" in c.source and "Table IXa" in c.source and c.needs == {"authority"}
    assert c.evaluate(Evidence(), FlyingQualitiesSpec("IV", "A")) is None       # no manoeuvre flown: nothing graded


# --- roll-ratchet guard --------------------------------------------------------------------------------

class _Roll:
    def __init__(self, tau):
        self.time_constant_s = tau


class _LatModes:
    def __init__(self, tau):
        self.roll_subsidence, self.roll_spiral = _Roll(tau), None


@pytest.mark.parametrize("tau, level", [(0.1, 1), (0.0999, 2), (1 / 16, 2), (0.06, 3)])
def test_roll_ratchet_guard_edges_class_iv_only_not_gating(tau, level):
    c = registered_criterion("roll_ratchet")
    g = c.evaluate(Evidence(lateral_modes=_LatModes(tau), pilot_paths={"lateral": object()}),
                   FlyingQualitiesSpec("IV", "A"))
    assert g.level == level
    assert not c.gating and "Hess" in c.source
    assert c.applies(FlyingQualitiesSpec("IV", "A")) and not c.applies(FlyingQualitiesSpec("II-L", "A"))


# --- bandwidth -----------------------------------------------------------------------------------------

def test_bandwidth_of_a_delayed_integrator_is_the_analytic_one():
    """θ/δ = K e^{-τs}/s: ω180 = π/(2τ), ω_BW,phase = π/(4τ), ω_BW,gain = ω180/10^(6/20), τ_p = τ/2."""
    tau, K = 0.1, 3.0
    w = np.logspace(-1, 3, 20000)
    G = K * np.exp(-1j * w * tau) / (1j * w)
    bw = attitude_bandwidth(w, G)
    assert bw["omega_180_radps"] == pytest.approx(math.pi / (2 * tau), rel=1e-4)
    assert bw["omega_bw_phase_radps"] == pytest.approx(math.pi / (4 * tau), rel=1e-4)
    assert bw["omega_bw_gain_radps"] == pytest.approx(math.pi / (2 * tau) / 10 ** 0.3, rel=1e-4)
    assert bw["omega_bw_radps"] == bw["omega_bw_phase_radps"]          # the lesser
    assert bw["phase_delay_s"] == pytest.approx(tau / 2, rel=1e-3)
    # a negative control derivative (nose-up stick = negative elevator) reads the same
    assert attitude_bandwidth(w, -G)["omega_bw_radps"] == pytest.approx(bw["omega_bw_radps"])


@pytest.mark.parametrize("omega, tau, level", [(6.5, 0.12, 1), (6.4999, 0.0, 2), (10.0, 0.1201, 2),
                                               (4.0, 0.2, 2), (3.99, 0.0, 3), (10.0, 0.21, 3)])
def test_pitch_bandwidth_category_a_boundaries_at_their_edges(omega, tau, level):
    from fcs_design.qualities.criteria.bandwidth import BANDWIDTH_BOUNDS

    g = grade_bandwidth("pitch_bandwidth", {"omega_bw_radps": omega, "phase_delay_s": tau}, BANDWIDTH_BOUNDS["A"])
    assert g.level == level
    c = registered_criterion("pitch_bandwidth")
    assert "4.2.1.2" in c.source and not c.gating and not c.applies(FlyingQualitiesSpec("IV", "B"))


def test_pilot_path_response_matches_the_transfer_function():
    path = PilotPath("lateral", ("phi", "p"), np.array([[0.0, 1.0], [0.0, -2.0]]), {"aileron": np.array([0.0, 4.0])})
    w = np.array([0.5, 3.0])
    assert np.allclose(path.response("phi", "aileron", w), 4.0 / ((1j * w) * (1j * w + 2.0)))
    assert np.allclose(path.response("p", "aileron", w), 4.0 / (1j * w + 2.0))


# --- dropback ------------------------------------------------------------------------------------------

def test_dropback_of_a_second_order_pitch_rate_is_gibsons_formula():
    """q/δ = K (s + 1/Tθ2)/(s² + 2ζω s + ω²): DB/q_ss = Tθ2 − 2ζ/ω."""
    z, w, a, K = 0.6, 4.0, 1.0, 5.0
    A = np.array([[0.0, 1.0, 0.0], [-w * w, -2 * z * w, 0.0], [K * a, K, 0.0]])
    path = PilotPath("longitudinal", ("x1", "x2", "theta"), A, {"elevator": np.array([0.0, 1.0, 0.0])})
    t = np.arange(0.0, 20.0, 0.002)
    x = path.step("elevator", 1.0, t, release_s=10.0)
    q = K * (a * x[:, 0] + x[:, 1])
    m = dropback(t, q, x[:, 2], 10.0)
    assert m["dropback_over_qss_s"] == pytest.approx(1.0 / a - 2 * z / w, abs=1e-6)
    assert m["q_ss_radps"] == pytest.approx(K * a / (w * w), rel=1e-6)
    assert m["qm_over_qss"] > 1.0 and m["peak_dropback_over_qss_s"] >= m["dropback_over_qss_s"]


@pytest.mark.parametrize("db, qm, level", [(0.25, 3.0, 1), (0.0, 1.0, 1), (0.2501, 2.0, 2), (-0.01, 2.0, 2),
                                           (0.5, 4.0, 2), (0.51, 2.0, 3), (0.1, 4.01, 3)])
def test_dropback_boundaries_at_their_edges(db, qm, level):
    g = grade_dropback("pitch_dropback", {"dropback_over_qss_s": db, "qm_over_qss": qm, "phase_rate_degphz": None})
    assert g.level == level


# --- in the pipeline: results.json and the report ------------------------------------------------------

@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    # seed_fighter_full solved and written with its whole report once for the files that
    # read it (tests/solved_runs.py; tests/test_criteria_registry.py compares it with the
    # set written without the report): ready (solve's exit 0), and its gain files written;
    # its figures are made, not rasterised (only their files and links are read here)
    from solved_runs import full_written

    _, out = full_written(tmp_path_factory)
    assert (out / "gains.json").is_file()
    return out


@pytest.mark.slow
def test_every_new_criterion_and_the_authority_record_are_in_results_and_report(full_run):
    record = json.loads((full_run / "results.json").read_text())
    report = (full_run / "report.md").read_text()
    assert record["criteria_ok"] is True
    for rec in record["conditions"]:
        for name in NEW:
            assert name in rec["criteria"], (rec["name"], name)
            assert rec["criteria"][name]["source"] == registered_criterion(name).source
        roll = rec["authority"]["full_stick_roll"]
        assert roll["command_deg"] == 20.0 and roll["surface"] == "aileron"
        t_cl, t_ol = roll["closed_loop"]["time_to_bank_s"]["90"], roll["open_loop"]["time_to_bank_s"]["90"]
        assert t_ol < t_cl < 1.3                 # the roll damper costs roll performance, within Level 1 here
        assert rec["criteria"]["roll_performance"]["time_to_bank_90deg_s"] == t_cl
        assert roll["closed_loop"]["surfaces"]["aileron"]["time_on_rate_limit_s"] > 0.0
        assert set(rec["authority"]) == {"full_stick_roll", "full_stick_pull", "pedal_step"}
    for name in NEW:
        assert registered_criterion(name).title in report
    assert "## Authority: full-stick manoeuvres with the limits" in report
    for png in ("roll_performance.png", "bandwidth.png", "dropback.png"):
        assert (full_run / "figures" / png).is_file() and f"figures/{png}" in report


def test_seed_fighter_results_carry_the_new_criteria(tmp_path):
    from fcs_design.commands import cli, solve

    out = tmp_path / "seed"
    with pytest.raises(SystemExit) as info:
        cli.run(solve.main, [str(ROOT / "problems" / "seed_fighter.yaml"), "--out", str(out), "--no-report"])
    assert info.value.code == 0
    record = json.loads((out / "results.json").read_text())
    for rec in record["conditions"]:
        assert set(NEW) <= set(rec["criteria"])
        assert rec["criteria"]["roll_performance"]["level"] == 1
        assert rec["authority"]["full_stick_roll"]["closed_loop"]["time_to_bank_s"]["90"] is not None


# --- lateral dynamic response (3.3.2.2-3.3.2.4) ---------------------------------------------------------

def test_oscillation_ratio_of_a_damped_step_is_read_at_its_analytic_extrema():
    from fcs_design.qualities.criteria.lateral_response import oscillation_ratio

    s, w = 0.8, 3.0                                     # y = 1 − e^{−σt} cos ωt: extrema at tan ωt = −σ/ω
    t = np.arange(0.0, 10.0, 0.001)
    y = 1.0 - np.exp(-s * t) * np.cos(w * t)
    tk = [(k * math.pi - math.atan(s / w)) / w for k in (1, 2, 3)]
    p1, p2, p3 = (1.0 - math.exp(-s * x) * math.cos(w * x) for x in tk)
    assert oscillation_ratio(t, y, 0.3) == pytest.approx((p1 - p2) / (p1 + p2), abs=1e-6)
    assert oscillation_ratio(t, y, 0.1) == pytest.approx((p1 + p3 - 2 * p2) / (p1 + p3 + 2 * p2), abs=1e-6)
    assert oscillation_ratio(t, 1.0 - np.exp(-t), 0.3) == 0.0          # no extremum: no oscillation


def test_psi_beta_is_the_lag_of_the_first_positive_sideslip_peak():
    from fcs_design.qualities.criteria.lateral_response import psi_beta_deg

    w = 2.0                                             # undamped: β's peaks are its Dutch-roll component's
    for b in (np.array([0.0, 1.0]), np.array([1.0, 0.3]), np.array([-0.4, 1.0])):
        path = PilotPath("lateral", ("beta", "x"), np.array([[0.0, w], [-w, 0.0]]), {"aileron": b})
        t = np.arange(0.0, 2 * math.pi / w, 1e-4)
        beta = path.step("aileron", 1.0, t)[:, 0]
        k = np.flatnonzero((beta[1:-1] > beta[:-2]) & (beta[1:-1] >= beta[2:]))[0] + 1
        assert psi_beta_deg(path, "aileron", 1j * w) == pytest.approx(-math.degrees(w * t[k]), abs=0.05)


@pytest.mark.parametrize("psi, category, expected", [(-200.0, "A", (0.25, 0.60)), (-130.0, "C", (0.05, 0.1625)),
                                                     (-155.0, "A", (0.15, 0.31875)), (-230.0, "B", (0.60, 1.00))])
def test_roll_rate_oscillation_boundaries_at_their_vertices(psi, category, expected):
    from fcs_design.qualities.criteria.lateral_response import P_OSC_CURVES, oscillation_bound

    assert oscillation_bound(P_OSC_CURVES, category, psi)[:2] == pytest.approx(expected)
    c = registered_criterion("roll_rate_oscillation")
    assert "3.3.2.2" in c.source and "unverified" in c.source and not c.gating


def test_olop_of_a_bare_rate_limited_actuator_is_the_analytic_one():
    """δ' = ωa (u − δ), no pilot loop: |e/u| = ωa ω/|jω + ωa|; broken at the limiter L = ωa/(jω)."""
    from fcs_design.qualities.criteria.olop import olop

    wa, R, full = 20.0, 1.0, 0.35
    path = PilotPath("lateral", ("actuator_rudder",), np.array([[-wa]]), {"rudder": np.array([wa])})
    w = np.logspace(-2, np.log10(300.0), 4000)
    w_on, gain_db, phase = olop(path, "rudder", R, full, 0.0, None, w)
    expected = R * wa / math.sqrt((wa * full) ** 2 - R ** 2)        # ωa ω full / sqrt(ω² + ωa²) = R
    assert w_on == pytest.approx(expected, rel=1e-4)
    assert gain_db == pytest.approx(20 * math.log10(wa / w_on), abs=1e-6) and phase == pytest.approx(-90.0)
    assert olop(path, "rudder", 100.0, full, 0.0, None, w)[0] is None    # never reaches the limit
    c = registered_criterion("olop")
    assert "Duda" in c.source and "not found" in c.source and not c.gating


def test_seed_fighter_combat_says_its_roll_performance_at_c3_on_the_unverified_class_iv_row(tmp_path, capsys):
    """Flight Phase CO, ideal loops: the roll damper leaves C3 banking 90 deg in 1.58 s (> the 1.3 s commonly
    quoted for Class IV). That row is unverified: graded Level 2, said in a warning line, not gating (exit 0);
    a verified row (Class II-L) gates the same design (exit 1, no gain files)."""
    import yaml

    import fcs_design as fd
    from fcs_design.commands import cli, solve

    with pytest.raises(SystemExit) as info:
        cli.run(solve.main, [str(ROOT / "problems" / "seed_fighter_combat.yaml"), "--out", str(tmp_path / "o"),
                             "--no-report"])
    err = capsys.readouterr().err
    assert info.value.code == 0
    lines = [l for l in err.splitlines() if "Roll performance" in l]
    assert len(lines) == 1 and lines[0].startswith("warning: C3: ") and "time_to_bank_90deg_s = 1.5" in lines[0]
    assert "unverified, so it does not gate" in lines[0]
    record = json.loads((tmp_path / "o" / "results.json").read_text())
    assert record["all_level1"] and record["margins_ok"] and record["criteria_ok"]
    assert record["conditions"][2]["criteria"]["roll_performance"]["level"] == 2
    # check says the same line about the same gains (it used to grade it silently)
    from fcs_design.commands import check

    with pytest.raises(SystemExit) as info:
        cli.run(check.main, [str(ROOT / "problems" / "seed_fighter_combat.yaml"), str(tmp_path / "o" / "gains.json"),
                             "--out", str(tmp_path / "c"), "--no-report"])
    assert info.value.code == 0
    assert [l for l in capsys.readouterr().err.splitlines() if "Roll performance" in l] == lines
    # the same aircraft graded as Class II-L (a verified row: 45 deg in 1.4 s) is gated
    data = yaml.safe_load((ROOT / "problems" / "seed_fighter_combat.yaml").read_text())
    data["aircraft"] = str((ROOT / "problems" / data["aircraft"]).resolve())
    data["flying_qualities"] = {"class": "II-L", "category": "A"}
    from fcs_design.qualities.criteria import registered_criterion

    assert registered_criterion("roll_performance").gates(fd.load_problem(data, base_dir=ROOT).flying_qualities)
    assert not registered_criterion("roll_performance").gates(fd.load_problem(ROOT / "problems" /
                                                                               "seed_fighter_combat.yaml").flying_qualities)


def test_seed_fighter_combat_full_is_graded_on_every_criterion_and_says_what_it_misses():
    """Flight Phase CO on the full loops (issue 19's problem): modes Level 1 with the CO Dutch-roll row,
    margins met, roll performance Level 1 (C3 banks 90 deg in about 1.2 s), and every cockpit criterion
    graded at every condition; those below Level 1 (pitch bandwidth, dropback) are unverified, so reported."""
    # solved once for this file and tests/test_cockpit_design.py (tests/solved_runs.py)
    from solved_runs import combat_full

    design = combat_full()
    assert design.outcome.ready
    record = design.record
    for c in record["conditions"]:
        assert c["closed_loop"]["dutch_roll"]["damping_ratio"] >= 0.4
        assert c["criteria"]["roll_performance"]["level"] == 1
        time_90 = c["authority"]["full_stick_roll"]["closed_loop"]["time_to_bank_s"]["90"]
        assert time_90 < 1.3
        assert {"pitch_bandwidth", "pitch_dropback", "roll_ratchet", "bank_oscillation"} <= set(c["criteria"])
        for name, grade in c["criteria"].items():
            if grade["level"] not in (None, 1):
                assert not registered_criterion(name).gates(design.outcome.analysis.problem.flying_qualities)


def test_every_cockpit_criterion_has_an_entry_at_every_condition_saying_why_when_not_graded(tmp_path):
    """b747_yaw_damper (Class III, Category B, a lateral model only): the criteria that do not apply
    to its class and category, and those whose evidence its condition lacks, are in results.json with
    no Level and a note saying why, not left out (issue 19: every criterion for every condition)."""
    import fcs_design as fd
    from fcs_design.qualities.criteria import registered

    design = fd.solve(fd.load_problem(ROOT / "problems" / "b747_yaw_damper.yaml"))
    fd.write_outputs(design, tmp_path / "o", with_report=False)
    [condition] = json.loads((tmp_path / "o" / "results.json").read_text())["conditions"]
    cockpit = {c.name for c in registered() if set(c.needs) & {"authority", "pilot_paths"}}
    assert cockpit <= set(condition["criteria"])
    notes = {k: v["note"] for k, v in condition["criteria"].items() if k in cockpit}
    assert condition["criteria"]["pitch_bandwidth"]["level"] is None
    assert "does not apply to Class III, Category B" in notes["pitch_bandwidth"]      # no Category B box
    assert "does not apply to Class III" in notes["roll_ratchet"]                    # a Class IV guard
    assert "its evidence is not there" in notes["pitch_dropback"]                     # no longitudinal model
