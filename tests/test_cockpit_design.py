"""The cockpit criteria designed for (issue 19): the pitch-attitude bandwidth posed in pole matching,
Gibson's dropback through a pitch-stick prefilter, the bank oscillation re-solved, and
seed_fighter_combat_full designed for all of them."""

import math
import shutil

import numpy as np
import pytest
import yaml

from fcs_design.design.bandwidth_constraints import (ROTATION, numerator, orientation, phase_numbers,
                                                     posed_response)
from fcs_design.design.margin_constraints import monomials
from fcs_design.design.prefilter import dropback_goal_s, incidence_lag_s, prefilter_for_dropback
from fcs_design.laws.closed_loop import build
from fcs_design.qualities.criteria.bandwidth import attitude_bandwidth
from fcs_design.qualities.criteria.dropback import path_dropback
from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS, PilotPath, pilot_paths, with_prefilter

from conftest import ROOT

COMBAT_FULL = ROOT / "problems" / "seed_fighter_combat_full.yaml"
GAINS = ("K_q", "K_alpha")


@pytest.fixture(scope="module")
def combat():
    import fcs_design as fd
    from fcs_design.qualities.analysis import analyze_problem

    problem = fd.load_problem(COMBAT_FULL)
    analysis = analyze_problem(problem)
    loops = [build(c.open_loop.longitudinal, GAINS, problem.loop) for c in analysis.conditions]
    return problem, analysis, loops


def _chi(loop, gains, w):
    return np.prod(1j * w - np.linalg.eigvals(loop.matrix(gains)))


# -- 1. the posed bandwidth: numerator, phase, half-plane ----------------------------------

def test_the_attitude_numerator_does_not_depend_on_the_feedback_gains_and_a_command_gain_scales_it(combat):
    """θ/δ(jω)·det(jωI − A_cl(K)) is the same for any K (the pilot enters where the laws do), and
    a command gain K_c multiplies it (read from pilot_paths' own response, to 1e-9)."""
    problem, analysis, loops = combat
    w = 7.15
    for c, loop in zip(analysis.conditions, loops):
        values = []
        for K in ({}, {"K_q": 0.35, "K_alpha": 1.0}, {"K_q": -0.2, "K_alpha": -0.7}):
            path = pilot_paths(c, K, problem.loop)["longitudinal"]
            values.append(path.response("theta", "elevator", np.array([w]))[0] * _chi(loop, K, w))
        for v in values[1:]:
            assert abs(v - values[0]) <= 1e-9 * abs(values[0])
        assert abs(values[0] - numerator(loop, "elevator", "theta", w)[0]) <= 1e-9 * abs(values[0])
        scaled = pilot_paths(c, {"K_q": 0.35}, problem.loop, {"elevator": 2.5})["longitudinal"]
        v = scaled.response("theta", "elevator", np.array([w]))[0] * _chi(loop, {"K_q": 0.35}, w)
        assert abs(v - 2.5 * values[0]) <= 1e-9 * abs(v)


def test_the_posed_phase_equals_the_closed_loop_frequency_response_pilot_paths_builds(combat):
    """σ N/χ(K) from the designer's numbers (d_S and N at ω_req) against σ θ/δe of pilot_paths, to 1e-9,
    at gains that were not the sampling scales, and the orientation σ as the check reads it."""
    problem, analysis, loops = combat
    w = np.array([7.15, 6.0, 9.0])
    K = {"K_q": np.array([0.35, 0.3, 0.2]), "K_alpha": np.array([1.0, 0.8, -0.3])}
    sign = [orientation(loop, {g: K[g][k] for g in GAINS}, "elevator", "q") for k, loop in enumerate(loops)]
    numbers = phase_numbers(loops, GAINS, {"K_q": 0.5, "K_alpha": 1.25}, "elevator", "theta", w, sign)
    assert set(numbers["d"]) == set(monomials(GAINS))
    posed = posed_response(numbers, K)
    for k, c in enumerate(analysis.conditions):
        path = pilot_paths(c, {g: K[g][k] for g in GAINS}, problem.loop)["longitudinal"]
        G = path.response("theta", "elevator", w[k:k + 1])[0]
        assert abs(posed[k] - sign[k] * G) <= 1e-9 * abs(G)
        # the check orients by the pitch rate's sign at 0.3 rad/s: a nose-up stick is a negative elevator
        q = path.response("q", "elevator", np.array([0.3]))[0]
        assert sign[k] == (-1.0 if q.real < 0 else 1.0) == -1.0


@pytest.mark.parametrize("phase_deg, inside", [(-90.0, True), (-130.0, True), (-134.9, True), (-135.1, False),
                                               (-175.0, False), (175.0, False), (40.0, True), (50.0, False)])
def test_the_half_plane_holds_the_phases_above_minus_135_deg(phase_deg, inside):
    """Im(G e^{j3π/4}) ≥ 0 iff the phase of G is in [−135, 45] deg (by hand: sin(φ + 135°) ≥ 0);
    a phase of +175 deg (−185 wrapped) is outside, as the check's unwrapped −185 deg is."""
    G = 0.3 * complex(math.cos(math.radians(phase_deg)), math.sin(math.radians(phase_deg)))
    assert ((G * ROTATION).imag >= 0) == inside


def test_the_designer_poses_the_bandwidth_and_the_check_finds_it(combat):
    """Pole matching with the bandwidth posed at ω_req = 6.5 x 1.1 rad/s: the checked phase bandwidth of
    every condition is at least ω_req (the posed phase at ω_req is above −135 deg and the phase falls
    through it once), where the same problem without it stays below 6.5 rad/s at C1 and C2."""
    import dataclasses

    import fcs_design as fd
    from fcs_design.design.pole_matching import PoleMatching
    from fcs_design.design.run import bandwidth_design, build_plants, modelled_axes_only
    from fcs_design.design.targets import design_targets
    from fcs_design.qualities.flying_qualities import level_bounds

    problem, analysis, _ = combat
    config = dataclasses.replace(modelled_axes_only(problem.design, analysis), margins_designed=False,
                                 gains=("K_q", "K_alpha", "K_p", "K_r"))
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, config.roll_time_constant_min_s, spec)
    plants = build_plants(analysis, config)
    posed = dataclasses.replace(plants, bandwidth=bandwidth_design(problem, config, plants))
    assert np.allclose(posed.bandwidth.omega_radps, 6.5 * 1.1)
    found = {}
    for name, p in (("posed", posed), ("alone", plants)):
        result = PoleMatching().design(p, targets, config)
        assert result.success
        assert bool(result.report.get("pitch_bandwidth_posed")) == (name == "posed")
        found[name] = []
        for i, c in enumerate(analysis.conditions):
            gains = {g: float(v[i]) for g, v in result.gains.items()}
            path = pilot_paths(c, gains, problem.loop)["longitudinal"]
            w = FREQUENCIES_RADPS
            found[name].append(attitude_bandwidth(w, path.response("theta", "elevator", w),
                                                  path.response("q", "elevator", w))["omega_bw_phase_radps"])
    assert min(found["posed"]) >= 6.5 * 1.1 * (1 - 1e-4)
    assert max(found["alone"][:2]) < 6.5
    del fd


# -- 2. the pitch prefilter for Gibson's dropback ------------------------------------------

def _second_order_path(k, a, zeta, omega):
    """q/δ = k (s + a)/(s² + 2ζω s + ω²) with a = 1/Tθ2, θ' = q, and a decoupled speed state u (which
    the dropback holds). From the controllable form x1' = x2, x2' = −ω² x1 − 2ζω x2 + δ,
    q = k (a x1 + x2), in the states (u, x1, q, θ): x1' = −a x1 + q/k and
    q' = k (2ζω a − a² − ω²) x1 + (a − 2ζω) q + k δ (by hand)."""
    A = np.zeros((4, 4))
    A[0, 0] = -0.05
    A[1, 1], A[1, 2] = -a, 1.0 / k
    A[2, 1], A[2, 2] = k * (2 * zeta * omega * a - a * a - omega**2), a - 2 * zeta * omega
    A[3, 2] = 1.0
    return PilotPath("longitudinal", ("u", "x1", "q", "theta"), A, {"elevator": np.array([0.0, 0.0, k, 0.0])})


def test_gibson_formula_and_the_rule_cancel_the_incidence_zero_exactly_on_a_second_order_loop():
    """On q/δ = k (s + 1/Tθ2)/(s² + 2ζω s + ω²) (Tθ2 = 1.2 s, ζ = 0.6, ω = 4): the measured dropback is
    Tθ2 − 2ζ/ω = 0.9 s (Gibson); the rule gives T_lag = Tθ2 and T_lead = 2ζ/ω + DB_goal = 0.525 s
    (DB_goal 0.225 s), and the filtered loop's dropback is DB_goal (hand-worked)."""
    path = _second_order_path(3.0, 1 / 1.2, 0.6, 4.0)
    assert abs(incidence_lag_s(path) - 1.2) < 1e-9
    base = path_dropback(path)
    assert abs(base["dropback_over_qss_s"] - (1.2 - 2 * 0.6 / 4.0)) < 5e-3      # 6 s hold: settled
    goal = dropback_goal_s(0.10)
    assert goal == 0.225
    lead, lag = prefilter_for_dropback(path, goal)
    assert abs(lag - 1.2) < 1e-9
    assert abs(lead - (2 * 0.6 / 4.0 + goal)) < 5e-3
    filtered = path_dropback(with_prefilter(path, "elevator", lead, lag))
    assert abs(filtered["dropback_over_qss_s"] - goal) < 1e-4


def test_the_incidence_lag_is_the_one_of_n_alpha(combat):
    """Tθ2 read from the zeros of q/δe at constant speed equals (U0/g)/(n/α), MIL-F-8785C's n/α
    of the consistent model (an independent route), at every condition, feedback closed or not."""
    problem, analysis, _ = combat
    for c in analysis.conditions:
        n_alpha = c.open_loop.longitudinal.n_alpha_g_per_rad
        expected = c.condition.airspeed_mps / 9.80665 / n_alpha
        for K in ({}, {"K_q": 0.3, "K_alpha": 0.8}):
            lag = incidence_lag_s(pilot_paths(c, K, problem.loop)["longitudinal"])
            assert abs(lag - expected) < 1e-3 * expected


def test_a_prefilter_enters_the_pilot_path_as_its_transfer_function(combat):
    """with_prefilter multiplies θ/δe by (T_lead s + 1)/(T_lag s + 1) and changes nothing else."""
    problem, analysis, _ = combat
    c = analysis.conditions[0]
    plain = pilot_paths(c, {"K_q": 0.3}, problem.loop)["longitudinal"]
    filtered = pilot_paths(c, {"K_q": 0.3}, problem.loop, None, {"elevator": (0.4, 1.1)})["longitudinal"]
    w = np.array([0.5, 3.0, 7.0, 20.0])
    F = (0.4 * 1j * w + 1) / (1.1 * 1j * w + 1)
    for state in ("theta", "q", "alpha"):
        assert np.allclose(filtered.response(state, "elevator", w), F * plain.response(state, "elevator", w),
                           rtol=1e-10, atol=0)
    assert filtered.A.shape[0] == plain.A.shape[0] + 1
    assert np.min(np.abs(np.linalg.eigvals(filtered.A) + 1 / 1.1)) < 1e-9


# -- 3. the bank oscillation's rounds and the per-plant targets ------------------------------

def test_a_moved_target_is_posed_at_its_plant_only():
    """TightenedTargets poses ζd ≥ 0.6 at one condition and 0.3 at the others of seed_fighter:
    the closed loop's ζd (the independent check) follows at each."""
    import dataclasses

    import fcs_design as fd
    from fcs_design.design.designer import TightenedTargets
    from fcs_design.design.pole_matching import PoleMatching
    from fcs_design.design.run import build_plants, modelled_axes_only, per_condition
    from fcs_design.design.targets import design_targets
    from fcs_design.design.verify import check_design
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.flying_qualities import level_bounds

    problem = fd.load_problem(ROOT / "problems" / "seed_fighter.yaml")
    analysis = analyze_problem(problem)
    config = dataclasses.replace(modelled_axes_only(problem.design, analysis), margins_designed=False)
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, None, spec)
    plants = build_plants(analysis, config)
    moved = np.array([0.6, 0.3, 0.3])
    plants = dataclasses.replace(plants, tightened=TightenedTargets((("dutch_roll_damping_min", moved),)))
    result = PoleMatching().design(plants, targets, config)
    assert result.success
    checks = check_design(analysis, per_condition(result, plants.names), spec, problem.loop)
    zeta = [c.closed_loop.lateral_modes.dutch_roll.damping_ratio for c in checks]
    assert zeta[0] >= 0.6 - 1e-6
    assert min(zeta[1:]) >= 0.3 - 1e-6 and zeta[1] < 0.6


# -- 4. the problem file's new options, refused at the edge ---------------------------------

@pytest.mark.parametrize("edit, field", [
    (lambda d: d["design"].update(pitch_bandwidth={"designed": "yes"}), "design.pitch_bandwidth.designed"),
    (lambda d: d["design"].update(lateral_response={"designed": 1}), "design.lateral_response.designed"),
    (lambda d: d["design"].update(pitch_bandwidth={"rounds": 3}), "design.pitch_bandwidth"),
    (lambda d: d["pilot"].update(roll={"prefilter": {"designed": True}}), "pilot.roll.prefilter"),
    (lambda d: d["pilot"].update(pitch={"prefilter": {"designed": True, "lead_s": 0.3}}), "pilot.pitch.prefilter"),
    (lambda d: d["pilot"].update(pitch={"prefilter": {"lead_s": 0.3, "lag_s": 0.0}}), "pilot.pitch.prefilter.lag_s"),
])
def test_bad_cockpit_options_are_refused_in_one_line(tmp_path, edit, field):
    from fcs_design.errors import InputError
    import fcs_design as fd

    data = yaml.safe_load(COMBAT_FULL.read_text())
    data["aircraft"] = str((ROOT / "problems" / data["aircraft"]).resolve())
    edit(data)
    with pytest.raises(InputError) as e:
        fd.load_problem(data, base_dir=ROOT)
    assert field in str(e.value) and "\n" not in str(e.value)


# -- 5. seed_fighter_combat_full designed for every criterion ------------------------------

@pytest.mark.slow
def test_seed_fighter_combat_full_is_level1_on_every_graded_criterion_and_says_what_was_designed():
    """Ready (exit 0), every condition Level 1 on every graded criterion by the independent checks,
    pitch bandwidth posed (its rounds recorded), dropback through the designed prefilter, the
    oscillations re-solved; the prefilters are the ones the check flew."""
    # solved once for this file and tests/test_pilot_criteria.py (tests/solved_runs.py)
    from solved_runs import combat_full

    design = combat_full()
    outcome, record = design.outcome, design.record
    assert outcome.ready
    rounds = record["design"]["pilot_criteria"]
    assert rounds["pitch_bandwidth"]["designed"].startswith("posed")
    assert rounds["pitch_dropback"]["designed"].startswith("set per condition")
    assert rounds["bank_oscillation"]["designed"].startswith("checked, re-solved")
    last = rounds["pitch_bandwidth"]["history"][-1]
    for c in record["conditions"]:
        for name, grade in c["criteria"].items():
            assert grade["level"] in (None, 1), (c["name"], name, grade)
        assert c["criteria"]["pitch_bandwidth"]["designed"].startswith("posed")
        assert c["criteria"]["pitch_bandwidth"]["omega_bw_radps"] >= 6.5
        assert abs(c["criteria"]["pitch_bandwidth"]["omega_bw_radps"] - last["omega_bw_radps"][c["name"]]) < 1e-5
        assert 0.0 <= c["criteria"]["pitch_dropback"]["dropback_over_qss_s"] <= 0.25
        assert "K_alpha" in c["gains"]
        for mode in ("short_period", "dutch_roll", "roll_subsidence", "spiral", "phugoid"):
            assert c["closed_loop"][mode]["level"] == 1
    pre = outcome.prefilters
    for c in record["conditions"]:
        lead, lag = pre[c["name"]]["elevator"]
        want = rounds["pitch_dropback"]["prefilter_s"][c["name"]]
        assert (round(lead, 9), round(lag, 9)) == (want["lead_s"], want["lag_s"])
        assert lag > lead > 0


# -- 6. the prefilter exported: gains.json, gains.csv, JSBSim computing it -------------------

def _prefilter_schedule(kind="per_condition"):
    from fcs_design.design.schedule import GainSchedule, ScheduledCondition
    from fcs_design.laws.command import PilotAxis, PilotSide

    c1 = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.3}, {"elevator": 1.0}, {"elevator": (0.45, 1.0)})
    c2 = ScheduledCondition("C2", 8000.0, 0.8, 15940.0, {"K_q": 0.4}, {"elevator": 1.0}, {"elevator": (0.5, 1.4)})
    pilot = PilotSide((PilotAxis("pitch", "elevator", None, None, 1.0, False, (0.5, 4.0), "designed"),))
    if kind == "fixed":
        return GainSchedule("pre", "fixed", ("K_q",), (c1,), {"K_q": 0.3}, 24190.0, pilot=pilot)
    return GainSchedule("pre", "per_condition", ("K_q",), (c1, c2), {}, 1.0, pilot=pilot)


def test_gains_json_and_csv_carry_the_prefilter():
    import json

    from fcs_design.io.export import gains_csv, gains_json

    d = json.loads(gains_json(_prefilter_schedule()))
    assert [c["prefilters"] for c in d["conditions"]] == [{"elevator": {"lead_s": 0.45, "lag_s": 1.0}},
                                                          {"elevator": {"lead_s": 0.5, "lag_s": 1.4}}]
    assert "prefilter" in d["command_path"]
    head, first, second = gains_csv(_prefilter_schedule()).splitlines()
    assert head.endswith("Kc_elevator,Tlead_elevator,Tlag_elevator")
    assert first.endswith("1.0,0.45,1.0") and second.endswith("1.0,0.5,1.4")


def test_jsbsim_computes_the_exported_prefilter(tmp_path):
    """A step of the pilot's pitch command through the exported fixed prefilter: JSBSim's output is the
    Tustin discretisation of (0.45 s + 1)/(1.0 s + 1) at its own time step (the LeadLag element's, 1e-9);
    on a q̄ schedule the time constants JSBSim reads are the table's at its q̄."""
    import jsbsim
    from test_export import load_in_jsbsim
    from test_loop_elements_jsbsim import tustin_step

    from fcs_design.io.export import jsbsim_system
    from fcs_design.laws.elements import LeadLag

    fdm = load_in_jsbsim(jsbsim, tmp_path / "fixed", jsbsim_system(_prefilter_schedule("fixed")))
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 16404.0, 0.8
    assert fdm.run_ic()
    fdm["fcs/sas/engage"] = 0.0
    seen = []
    fdm["fcs/sas/elevator-pilot-rad"] = 0.01
    for _ in range(60):
        assert fdm.run()
        seen.append(fdm["fcs/sas/elevator-command-rad"])
    expected = tustin_step(LeadLag("pilot", 0.45, 1.0), fdm.get_delta_t(), 60, 0.01)
    assert np.max(np.abs(np.array(seen) - expected)) < 1e-9
    assert seen[0] > 0.0045 and seen[-1] < 0.01            # the lag's jump, then the approach to 1

    fdm = load_in_jsbsim(jsbsim, tmp_path / "table", jsbsim_system(_prefilter_schedule()))
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 16404.0, 0.8
    assert fdm.run_ic()
    assert fdm.run()
    qbar = fdm["aero/qbar-psf"] * 47.88025898
    for prop, values in (("lead", (0.5, 0.45)), ("lag", (1.4, 1.0))):
        assert fdm[f"fcs/sas/elevator-prefilter-{prop}-s"] == pytest.approx(
            float(np.interp(qbar, [15940.0, 24190.0], values)), rel=1e-6)


@pytest.mark.slow
def test_with_q_alone_posing_the_bandwidth_has_no_solution_and_the_solve_says_so(tmp_path, capsys):
    """seed_fighter_combat_full with the pitch damper alone (no K_alpha): the posed problem is
    infeasible, the design is made without it (the bandwidth checked only) and one warning line per
    condition names the criterion, the checked omega_BW against 6.5 rad/s and why."""
    from fcs_design.commands import cli, solve

    data = yaml.safe_load(COMBAT_FULL.read_text())
    data["aircraft"] = str((ROOT / "problems" / data["aircraft"]).resolve())
    data["design"]["feedback"] = {"pitch": ["q"], "roll": ["p"], "yaw": ["r"]}
    # C1 and C2, the two conditions whose checked bandwidth is read below (C3, supersonic, is
    # left out: a third condition in the infeasible posed problem and every design after it)
    data["conditions"] = [c for c in data["conditions"] if c["name"] in ("C1", "C2")]
    path = tmp_path / "qonly.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(SystemExit) as info:
        cli.run(solve.main, [str(path), "--out", str(tmp_path / "out"), "--no-report"])
    captured = capsys.readouterr()
    err = captured.out + captured.err
    assert info.value.code == 0               # the bandwidth's boundaries are unverified: it does not gate
    assert "the design with the pitch-attitude bandwidth posed has no solution" in err
    lines = [line for line in err.splitlines() if "pitch_bandwidth not Level 1" in line]
    assert len(lines) >= 2 and all("against 6.5 rad/s" in line for line in lines)
    import json

    record = json.loads((tmp_path / "out" / "results.json").read_text())
    assert record["design"]["pilot_criteria"]["pitch_bandwidth"]["designed"].startswith("checked only")
    assert [c["name"] for c in record["conditions"]] == ["C1", "C2"]
    for c in record["conditions"]:
        assert c["criteria"]["pitch_bandwidth"]["omega_bw_radps"] < 6.5


def test_the_export_schedule_reads_the_command_and_prefilter_tables_built_once(monkeypatch):
    """The schedule written for export takes each condition's command gain and prefilter from
    tables built once per outcome: rebuilt at every condition's read, writing the outputs was
    quadratic in the number of conditions (8.5 s at 3000 conditions, 0.67 s at 1000)."""
    import dataclasses

    from fcs_design.design import run
    from fcs_design.io.results import solve_record
    from fcs_design.report.render import gain_schedule

    from solved_runs import combat_full

    solved = combat_full().outcome                             # solved (once per worker) before counting
    built = []
    for name in ("_command_gains", "_prefilters"):
        real = getattr(run, name)
        monkeypatch.setattr(run, name, lambda *a, _real=real, _name=name: built.append(_name) or _real(*a))
    outcome = dataclasses.replace(solved)                     # a fresh outcome: nothing cached yet
    schedule = gain_schedule(outcome, solve_record(outcome))
    assert sorted(built) == ["_command_gains", "_prefilters"]  # once each (record and schedule), not per condition
    assert len(schedule.conditions) == 3
    for c in schedule.conditions:
        assert c.command_gains == outcome.command_gains[c.name] and c.prefilters == outcome.prefilters[c.name]
