"""The design's loop checks grade each condition on its own evidence and say what fails where
(issue 23's mutation run, part criteria_cockpit): seed_fighter's three conditions with their
designed gains, graded by the loop criteria against each criterion evaluated by hand on the
same closed loops; the verdict lines of gating and unverified criteria; the blocks a forked
worker shares; the stick forces' refusals; the designer registry's refusals."""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from fcs_design.design import loop_criteria as lc
from fcs_design.qualities.criteria import (Criterion, Evidence, register_criterion, registered, registered_criterion,
                                           unregister_criterion)
from fcs_design.qualities.flying_qualities import Check, FlyingQualitiesSpec, mode_grade

from conftest import SEED_PROBLEM
from test_mutation_gaps import SEED_GAINS


@pytest.fixture(scope="module")
def seed():
    """seed_fighter (ideal loops, Class IV A) analysed, closed with its designed gains, its margins computed."""
    from fcs_design.design.verify import check_condition
    from fcs_design.io.problem import load_problem
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.margins import design_margins

    problem = load_problem(SEED_PROBLEM)
    analysis = analyze_problem(problem)
    spec = problem.flying_qualities
    checks = tuple(check_condition(c.name, c.open_loop.longitudinal, c.open_loop.lateral, SEED_GAINS[c.name], spec)
                   for c in analysis.conditions)
    margins = design_margins(analysis, {c.name: c.gains for c in checks}, problem.loop)
    return SimpleNamespace(problem=problem, analysis=analysis, checks=checks, margins=margins,
                           graded=lc.grade_loop_criteria(problem, checks, margins, analysis))


def _by_hand(seed, c, criterion):
    """The criterion evaluated on the condition's evidence assembled here from its parts."""
    from fcs_design.qualities.authority import authority_record
    from fcs_design.qualities.pilot_paths import pilot_paths

    condition = next(x for x in seed.analysis.conditions if x.name == c.name)
    modal = c.closed_loop
    paths = pilot_paths(condition, c.gains, seed.problem.loop, None, None, seed.problem.pilot)
    evidence = Evidence(modal.longitudinal_modes, modal.lateral_modes, modal.longitudinal.n_alpha_g_per_rad,
                        modal.longitudinal, modal.lateral, seed.margins[c.name], None,
                        authority_record(seed.graded.authority, c.name), paths, seed.problem.pilot,
                        condition.condition.airspeed_mps, condition.condition.gravity_mps2)
    return criterion.evaluate(evidence, seed.problem.flying_qualities), evidence


def test_every_loop_criterion_is_graded_at_every_condition_on_that_conditions_closed_loop(seed):
    spec = seed.problem.flying_qualities
    loop_criteria = [c for c in registered() if set(c.needs) - {"modes"} and c.applies(spec)]
    for c in seed.checks:
        graded = seed.graded.grades[c.name]
        assert list(graded) == [k.name for k in loop_criteria if k.name in graded]
        # the seed's loops are ideal: no equivalent systems, and no entry (they say their own absence)
        assert {k.name for k in loop_criteria} - set(graded) == {"equivalent_systems"}
        for criterion in loop_criteria:
            grade, evidence = _by_hand(seed, c, criterion)
            assert graded.get(criterion.name) == grade, (c.name, criterion.name)
            if grade is None:
                continue
            values = criterion.graded_values(evidence, grade, spec)
            assert seed.graded.values[c.name].get(criterion.name, {}) == values
    assert seed.graded.equivalents == {} and seed.graded.equivalents_fitted == ()
    assert seed.graded.equivalents_max_conditions is None
    assert set(seed.graded.authority) == {"full_stick_roll", "full_stick_pull", "pedal_step"}


def test_the_verdict_reads_the_margins_and_says_each_unverified_criterion_below_level_1(seed):
    spec = seed.problem.flying_qualities
    g = seed.graded
    assert g.margins_ok and g.criteria_ok and g.failures == ()
    expected = []
    for c in seed.checks:
        for name, grade in g.grades[c.name].items():
            crit = registered_criterion(name)
            if "margins" in crit.needs or grade.level in (None, 1):
                continue
            assert not crit.gates(spec)
            worst = min(grade.checks, key=lambda k: k.margin)
            expected.append(f"{c.name}: {crit.title} ({crit.source}) Level {grade.level}: {worst.parameter} = "
                            f"{worst.value:.4g}, Level 1 needs {worst.level1_bound}: its bounds are unverified, so it "
                            f"does not gate ({crit.remedy})")
    assert list(g.unverified) == expected and len(expected) >= 3
    # a loop whose margins fail makes the margins not ok, and nothing else
    bad = dict(seed.margins)
    bad["C2"] = {loop: replace(m, failures=("phase margin 30 deg below 45",)) if loop == "pitch" else m
                 for loop, m in seed.margins["C2"].items()}
    failed = lc.grade_loop_criteria(seed.problem, seed.checks, bad, seed.analysis)
    assert not failed.margins_ok and failed.criteria_ok and failed.unverified == g.unverified
    assert failed.grades["C2"]["stability_margins"].level == 4 and failed.grades["C1"]["stability_margins"].level == 1


class _Rule(Criterion):
    """A user's loop criterion on the pilot paths: Level ``level`` at C2, 1 elsewhere."""

    needs = frozenset({"pilot_paths"})
    source = "rule 9"

    def __init__(self, name, gating, level, value=1.5, remedy="", checks=True):
        self.name, self.title, self.gating, self.level, self.value, self.remedy = name, name.title(), gating, level, value, remedy
        self.with_checks = checks

    def evaluate(self, evidence, spec):
        level = self.level if evidence.airspeed_mps == self.c2_speed else 1
        checks = [Check("x_s", self.value, level, "x_s <= 1", -0.5 if level > 1 else 0.5),
                  Check("y_s", 0.2, 1, "y_s <= 1", 0.8)] if self.with_checks else []
        return mode_grade(self.name, checks, [], level if not self.with_checks else None)


def test_a_gating_loop_criterion_below_level_1_fails_the_design_with_one_line_per_condition(seed):
    c2_speed = next(c.condition.airspeed_mps for c in seed.analysis.conditions if c.name == "C2")
    rules = [_Rule("rule_gating", True, 2), _Rule("rule_na", True, 3, value=None), _Rule("rule_bare", True, 2, checks=False),
             _Rule("rule_soft", False, 3, remedy="move it"), _Rule("rule_quiet", False, 2)]
    for r in rules:
        r.c2_speed = c2_speed
        register_criterion(r)
    try:
        g = lc.grade_loop_criteria(seed.problem, seed.checks, seed.margins, seed.analysis)
    finally:
        for r in rules:
            unregister_criterion(r.name)
    assert not g.criteria_ok and g.margins_ok
    assert list(g.failures) == ["C2: Rule_Gating (rule 9) Level 2: x_s = 1.5, Level 1 needs x_s <= 1",
                                "C2: Rule_Na (rule 9) Level 3: x_s = n/a, Level 1 needs x_s <= 1",
                                "C2: Rule_Bare (rule 9) Level 2"]
    mine = [line for line in g.unverified if "rule 9" in line]
    assert mine == ["C2: Rule_Soft (rule 9) Level 3: x_s = 1.5, Level 1 needs x_s <= 1: its bounds are unverified, "
                    "so it does not gate (move it)",
                    "C2: Rule_Quiet (rule 9) Level 2: x_s = 1.5, Level 1 needs x_s <= 1: its bounds are unverified, "
                    "so it does not gate"]
    assert [n for n in g.grades["C1"] if n.startswith("rule_")] == [r.name for r in rules]


def test_without_the_open_loop_analysis_every_cockpit_criterion_says_its_evidence_is_missing(seed):
    spec = seed.problem.flying_qualities
    g = lc.grade_loop_criteria(seed.problem, seed.checks, seed.margins)
    assert g.authority == {}
    for c in seed.checks:
        for criterion in registered():
            if not set(criterion.needs) & {"authority", "pilot_paths"} or not criterion.applies(spec):
                continue
            grade = g.grades[c.name][criterion.name]
            assert grade.level is None and grade.checks == ()
            assert grade.note == ("not graded: its evidence is not there at this condition (it reads "
                                  f"{', '.join(sorted(criterion.needs))}: e.g. an axis not modelled, or a surface "
                                  "the loop does not command)")
        assert g.grades[c.name]["stability_margins"] == seed.graded.grades[c.name]["stability_margins"]
        assert c.name not in g.values or not g.values[c.name]


def test_a_cockpit_criterion_that_does_not_apply_says_its_class_category_and_flight_phase(seed):
    spec = FlyingQualitiesSpec("III", "B", "CR")
    graded = lc._inapplicable(spec)
    assert set(graded) == {"pitch_bandwidth", "roll_ratchet"}                # Category B; Class IV only
    assert graded["roll_ratchet"].note == ("not graded: does not apply to Class III, Category B, Flight Phase CR "
                                           f"({registered_criterion('roll_ratchet').source})")
    assert set(lc._inapplicable(FlyingQualitiesSpec("IV", "A"))) == set()
    only = replace(FlyingQualitiesSpec("III", "B"), criteria=("roll_ratchet", "stability_margins", "short_period"))
    assert set(lc._inapplicable(only)) == {"roll_ratchet"}
    problem = replace(seed.problem, flying_qualities=replace(seed.problem.flying_qualities, criteria=("stability_margins",
                                                                                                      "roll_ratchet")))
    g = lc.grade_loop_criteria(problem, seed.checks, seed.margins, seed.analysis)
    assert list(g.grades["C1"]) == ["stability_margins", "roll_ratchet"] and g.authority == {}
    assert g.grades["C1"]["roll_ratchet"] == seed.graded.grades["C1"]["roll_ratchet"]


def test_the_trim_speed_is_the_conditions_or_none(seed):
    c = seed.analysis.conditions[0]
    assert lc._trim_speed(c) == (c.condition.airspeed_mps, c.condition.gravity_mps2)
    assert lc._trim_speed(None) == (None, None) and lc._trim_speed(SimpleNamespace(condition=None)) == (None, None)
    assert lc._trim_speed(SimpleNamespace()) == (None, None)


def test_the_equivalent_systems_are_fitted_for_the_first_max_conditions_of_a_real_loop(seed, monkeypatch):
    from fcs_design.qualities import equivalent_systems

    fitted = []                        # the fits themselves (50-90 ms each) are tests/test_equivalent_systems.py's
    monkeypatch.setattr(equivalent_systems, "condition_equivalents",
                        lambda closed, spec: fitted.append((closed, spec)) or f"LOES of {len(fitted)}")
    spec = replace(seed.problem.flying_qualities,
                   criterion_options=(("equivalent_systems", (("max_conditions", 2),)),))
    real = SimpleNamespace(flying_qualities=spec, loop=SimpleNamespace(ideal=False), pilot=None)
    equivalents, limit = lc._equivalents(real, seed.checks)
    assert limit == 2 and equivalents == {"C1": "LOES of 1", "C2": "LOES of 2"}
    assert fitted == [(seed.checks[0].closed_loop, spec), (seed.checks[1].closed_loop, spec)]
    assert lc._equivalents(seed.problem, seed.checks) == ({}, None)                   # ideal: none
    none = SimpleNamespace(flying_qualities=replace(spec, criteria=("stability_margins",)), loop=real.loop)
    assert lc._equivalents(none, seed.checks) == ({}, None)                           # not selected: none
    assert len(fitted) == 2


def test_the_blocks_are_claimed_once_each_from_both_ends():
    for shared in (False, True):
        blocks = lc._Blocks(5, shared=shared)
        got = [blocks.claim(front=True), blocks.claim(front=False), blocks.claim(front=True),
               blocks.claim(front=False), blocks.claim(front=True), blocks.claim(front=True), blocks.claim(front=False)]
        assert got == [0, 4, 1, 3, 2, None, None], shared
    assert lc._Blocks(0, shared=False).claim(front=False) is None


def test_a_workers_share_of_the_blocks_is_graded_as_this_process_grades_them(seed, monkeypatch):
    monkeypatch.setattr(lc, "_PATH_BLOCK", 1)                  # three conditions: three blocks
    here = lc.LoopGrading(seed.problem, seed.checks, seed.analysis)
    assert here.blocks.bounds[1] == 3
    worker = lc.LoopGrading(seed.problem, seed.checks, seed.analysis)
    worker.blocks = here.blocks                                 # as a forked worker shares the counters
    share = {}
    first = here.blocks.claim(front=False)                      # the worker claims the last block first
    share[first] = worker._block(first, worker.authority())
    assert first == 2 and set(share[2]) == {"C3"}
    graded = here.grade(seed.margins, helped=lambda: share)
    assert graded.grades == seed.graded.grades and graded.values == seed.graded.values
    assert graded.unverified == seed.graded.unverified
    # a worker that failed to hand its blocks back: they are graded here
    lost = lc.LoopGrading(seed.problem, seed.checks, seed.analysis)
    assert lost.blocks.claim(front=False) == 2
    assert lost.grade(seed.margins, helped=lambda: {}).grades == seed.graded.grades
    # a worker's own share: every block it can claim, from the back
    alone = lc.LoopGrading(seed.problem, seed.checks, seed.analysis)
    assert list(alone.worker_share()) == [2, 1, 0]
    assert alone.authority() is alone.authority()


def test_the_loop_checks_started_on_the_gains_finish_as_the_checks_grade_them(seed):
    from fcs_design.qualities.time_response import condition_responses

    gains = {c.name: c.gains for c in seed.checks}
    work = lc.start_loop_work(seed.problem, seed.analysis, gains)
    criteria, margins, responses = lc.finish_loop_checks(work, seed.problem, seed.checks, seed.analysis)
    assert criteria.grades == seed.graded.grades and criteria.unverified == seed.graded.unverified
    assert margins == seed.margins
    expected = condition_responses(seed.analysis, gains, seed.problem.loop)
    assert set(responses) == set(expected)


# --- stick forces --------------------------------------------------------------------------------

def _lon_path(A=None, b=None, states=("u", "alpha", "q", "theta")):
    from fcs_design.qualities.pilot_paths import PilotPath

    if A is None:
        A = np.array([[-0.02, 0.0, 0.0, -0.04], [0.0, -1.2, 1.0, 0.0], [0.0, -8.0, -1.5, 0.0], [0.0, 0.0, 1.0, 0.0]])
    if b is None:
        b = np.array([0.0, -0.15, -20.0, 0.0])
    return PilotPath("longitudinal", states, A, {"elevator": b})


def _pilot(gradient=2.0, **axis):
    from fcs_design.laws.command import PilotAxis, PilotSide

    return PilotSide((PilotAxis("pitch", "elevator", None, gradient, **axis),
                      PilotAxis("roll", "aileron", math.radians(20.0), gradient)))


def test_the_steady_pull_up_is_refused_without_a_pitch_rate_or_with_an_integrator():
    from fcs_design.qualities.criteria.stick_force import stick_per_g

    assert stick_per_g(_lon_path(states=("u", "alpha", "x", "theta")), 250.0, 9.81) == (
        None, "the loop has no elevator command or no pitch rate")
    from fcs_design.qualities.pilot_paths import PilotPath

    p = _lon_path()
    assert stick_per_g(PilotPath("longitudinal", p.states, p.A, {"aileron": p.inputs["elevator"]}), 250.0, 9.81)[1] == \
        "the loop has no elevator command or no pitch rate"
    # an integrator in the constant-speed loop (a root at -1e-14 1/s, stable by its sign): no steady pull-up
    A = p.A.copy()
    A[1:3, 1:3] = [[-1e-14, 0.0], [1.0, -2.0]]
    assert stick_per_g(PilotPath("longitudinal", p.states, A, p.inputs), 250.0, 9.81) == (
        None, "the constant-speed loop has an integrator: no steady pull-up")
    A[1, 1] = 0.0                                       # a root at zero: not stable
    assert stick_per_g(PilotPath("longitudinal", p.states, A, p.inputs), 250.0, 9.81) == (
        None, "the constant-speed loop is not stable: no steady pull-up")
    # without u and θ states the loop itself is the constant-speed one
    short = PilotPath("longitudinal", ("alpha", "q"), p.A[1:3, 1:3], {"elevator": p.inputs["elevator"][1:3]})
    assert stick_per_g(short, 250.0, 9.81) == stick_per_g(p, 250.0, 9.81)
    q_ss = float(np.linalg.solve(p.A[1:3, 1:3], -p.inputs["elevator"][1:3])[1])
    assert stick_per_g(p, 200.0, 9.0)[0] == pytest.approx(200.0 * q_ss / 9.0)


def test_stick_force_per_g_says_why_it_is_not_graded():
    crit = registered_criterion("stick_force_per_g")
    spec = FlyingQualitiesSpec("IV", "A")
    base = dict(n_alpha_g_per_rad=20.0, pilot=_pilot(), airspeed_mps=250.0, gravity_mps2=9.81)
    cases = {"no trim airspeed or n/alpha at this condition": [dict(base, airspeed_mps=None),
                                                               dict(base, n_alpha_g_per_rad=None)],
             "no stick-force gradient declared (pilot.pitch.stick_force_gradient_n_per_deg)": [dict(base, pilot=None),
                                                                                               dict(base, pilot=_pilot(None))]}
    for why, kwargs in cases.items():
        for k in kwargs:
            evidence = Evidence(pilot_paths={"longitudinal": _lon_path()}, **k)
            g = crit.evaluate(evidence, spec)
            assert g.mode == "stick_force_per_g" and g.level is None and g.note == f"not graded: {why}"
            assert crit.graded_values(evidence, g, spec) == {}
    still = Evidence(pilot_paths={"longitudinal": _lon_path(b=np.zeros(4))}, **base)
    assert crit.evaluate(still, spec).note == "not graded: no load factor per stick"
    assert crit.evaluate(Evidence(pilot_paths={"lateral": _lon_path()}, **base), spec) is None
    assert crit.evaluate(Evidence(**base), spec) is None and crit.graded_values(Evidence(**base), None, spec) == {}


def test_stick_force_per_g_says_its_controller_n_alpha_and_n_l():
    from fcs_design.qualities.criteria.stick_force import LBF_N, UNVERIFIED_V, table_v_bounds_n_per_g

    crit = registered_criterion("stick_force_per_g")
    evidence = Evidence(pilot_paths={"longitudinal": _lon_path()}, n_alpha_g_per_rad=20.0,
                        pilot=_pilot(controller="wheel", limit_load_factor_g=4.0), airspeed_mps=250.0, gravity_mps2=9.81)
    spec = FlyingQualitiesSpec("IV", "A")
    g = crit.evaluate(evidence, spec)
    assert g.note == f"wheel, n/alpha = 20 g/rad, n_L = 4 g; {UNVERIFIED_V}"
    maxima, minima = table_v_bounds_n_per_g("wheel", 20.0, 4.0)
    assert [c.level1_bound for c in g.checks] == [f"stick_force_per_g_n_per_g <= {maxima[0]:g} N/g",
                                                  f"stick_force_per_g_n_per_g >= {minima[0]:g} N/g"]
    v = crit.graded_values(evidence, g, spec)
    assert v["stick_force_per_g_lb_per_g"] == pytest.approx(v["stick_force_per_g_n_per_g"] / LBF_N)
    assert (v["limit_load_factor_g"], v["n_alpha_g_per_rad"]) == (4.0, 20.0)
    assert v["level1_max_n_per_g"] == maxima[0] and v["level1_min_n_per_g"] == minima[0]
    # the measurement is kept per path: evaluate and graded_values read the same one
    path = evidence.pilot_paths["longitudinal"]
    assert ("stick_force", "stick_force_per_g") in path.cache and "stick_per_g" in path.cache


def _roll_path(tau=0.5, l_da=20.0, states=("phi", "p")):
    from fcs_design.qualities.pilot_paths import PilotPath

    return PilotPath("lateral", states, np.array([[0.0, 1.0], [0.0, -1.0 / tau]]), {"aileron": np.array([0.0, l_da])})


def _roll_flown(t=None, bank="90", **surface):
    return {"full_stick_roll": {"closed_loop": {"time_to_bank_s": {bank: t}, "surfaces": {"aileron": surface}}}}


def test_the_roll_stick_force_says_why_it_is_not_graded_and_when_full_stick_is_short():
    from fcs_design.qualities.criteria.stick_force import LBF_N, UNVERIFIED_X, table_x_max_n

    crit = registered_criterion("roll_stick_force")
    spec = FlyingQualitiesSpec("IV", "A")
    cases = {"not graded: no stick-force gradient declared (pilot.roll.stick_force_gradient_n_per_deg)":
             Evidence(pilot_paths={"lateral": _roll_path()}, authority=_roll_flown(0.8), pilot=None),
             "not graded: the loop has no aileron command or no bank angle":
             Evidence(pilot_paths={"lateral": _roll_path(states=("x", "p"))}, authority=_roll_flown(0.8), pilot=_pilot())}
    for note, evidence in cases.items():
        assert crit.evaluate(evidence, spec).note == note
    g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path()}, authority=_roll_flown(0.8), pilot=_pilot()),
                      FlyingQualitiesSpec("III", "A"))
    assert g.note == "not graded: no roll-performance table for Class III Category A"
    for evidence in (Evidence(pilot_paths={"lateral": _roll_path()}, pilot=_pilot()),
                     Evidence(authority=_roll_flown(0.8), pilot=_pilot()),
                     Evidence(pilot_paths={"longitudinal": _roll_path()}, authority=_roll_flown(0.8), pilot=_pilot())):
        assert crit.evaluate(evidence, spec) is None
    # full stick never banks 90 deg in the flown roll: full stick's force, said
    evidence = Evidence(pilot_paths={"lateral": _roll_path()}, authority=_roll_flown(None), pilot=_pilot())
    g = crit.evaluate(evidence, spec)
    full = 2.0 * 20.0
    assert g.checks[0].value == pytest.approx(full)
    assert g.note == (f"centerstick; the stick for 90 deg in 1.3 s (3.3.4, Level 1): 1 of full stick; {UNVERIFIED_X}; "
                      "full stick does not bank 90 deg in 1.3 s (flown with the limits: not reached): the force graded "
                      "is full stick's, less than the need")
    v = crit.graded_values(evidence, g, spec)
    assert v == {"roll_stick_force_n": pytest.approx(full), "roll_stick_force_lb": pytest.approx(full / LBF_N),
                 "full_stick_force_n": pytest.approx(full), "stick_fraction": 1.0,
                 "level1_max_n": table_x_max_n("centerstick", spec)[0]}
    g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path()}, authority=_roll_flown(1.45), pilot=_pilot()), spec)
    assert "(flown with the limits: 1.45 s)" in g.note
    # a weak roll whose linear stick fraction is above 1: full stick's force too
    g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path(l_da=2.0)}, authority=_roll_flown(1.0),
                               pilot=_pilot()), spec)
    assert g.checks[0].value == pytest.approx(full) and "does not bank" in g.note
    # on a position limit in the flown roll: the linear fraction is a lower bound
    for surface in ({"time_on_position_limit_s": 0.2}, {"time_on_rate_limit_s": 0.1}):
        g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path()}, authority=_roll_flown(0.8, **surface),
                                   pilot=_pilot()), spec)
        assert g.note.endswith("the aileron reaches a limit in the full-stick roll: the linear stick fraction is a "
                               "lower bound of the need")
    g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path()}, authority=_roll_flown(0.8), pilot=_pilot()), spec)
    assert "limit" not in g.note.split(UNVERIFIED_X)[1]


def test_table_x_takes_the_light_and_heavy_classes_and_category_c():
    from fcs_design.qualities.criteria.stick_force import LBF_N, limit_load_factor_g, table_x_max_n

    lb = lambda c, s: tuple(round(x / LBF_N, 9) for x in table_x_max_n(c, s))
    assert lb("centerstick", FlyingQualitiesSpec("II-C", "C")) == (20.0, 30.0, 35.0)
    assert lb("centerstick", FlyingQualitiesSpec("II-L", "C")) == (25.0, 30.0, 35.0)
    assert lb("wheel", FlyingQualitiesSpec("III", "C")) == (50.0, 60.0, 70.0)
    assert lb("wheel", FlyingQualitiesSpec("IV", "B")) == (40.0, 60.0, 70.0)
    assert limit_load_factor_g(None, FlyingQualitiesSpec("II-C", "A")) == 3.0
    assert limit_load_factor_g(None, FlyingQualitiesSpec("IV", "A")) == 7.33


# --- the designer registry -------------------------------------------------------------------------

def test_a_designer_asked_for_what_it_cannot_do_is_refused_naming_the_field():
    from fcs_design.design.designers import designer_entry, designers, make_designer
    from fcs_design.errors import InputError

    assert [d.name for d in designers()][:4] == ["pole_matching", "lqr", "eigenstructure", "lqg_ltr"]
    config = SimpleNamespace(designer="lqr", schedule="per_condition", robust=None, interpolation="nearest")
    designer, entry = make_designer(config)
    assert entry is designer_entry("lqr") and type(designer).__name__ == "LQR"
    for change, field, what in ((dict(schedule="qbar"), "design.schedule", "the qbar schedule"),
                                (dict(robust=object()), "design.robust", "a robust design set"),
                                (dict(interpolation="altitude_mach"), "design.interpolation",
                                 "the altitude x Mach envelope")):
        with pytest.raises(InputError) as info:
            make_designer(SimpleNamespace(**{**vars(config), **change}), file="p.yaml")
        assert str(info.value) == f"p.yaml: {field}: the lqr designer cannot do {what}"
        make_designer(SimpleNamespace(**{**vars(config), **change, "designer": "pole_matching"}))   # it can
    with pytest.raises(InputError, match=r"^expected a designer one of pole_matching, lqr, eigenstructure, lqg_ltr.*"
                                         r"got 'ipopt'$") as info:
        designer_entry("ipopt")
    assert info.value.__suppress_context__


def test_the_textbook_designers_are_made_lazily_with_their_own_settings():
    from fcs_design.design.designers import _lazy, _settings, designer_entry
    from fcs_design.design.lqg_ltr import LQG_SETTINGS
    from fcs_design.design.lqr import LQR_SETTINGS

    assert designer_entry("lqr").settings == LQR_SETTINGS and designer_entry("lqg_ltr").settings == LQG_SETTINGS
    assert designer_entry("eigenstructure").settings == {} and designer_entry("lqr").capabilities == frozenset()
    assert type(designer_entry("eigenstructure").factory()).__name__ == "Eigenstructure"
    assert type(designer_entry("lqg_ltr").factory()).__name__ == "LQGLTR"
    assert type(_lazy("fcs_design.design.lqr", "LQR")()).__name__ == "LQR"
    assert _settings("fcs_design.design.lqr", "LQR_SETTINGS") is LQR_SETTINGS
    assert "Levine-Athans" in designer_entry("lqr").description


# --- the run's survivors -----------------------------------------------------------------------------

def test_the_manoeuvres_flown_elsewhere_are_the_ones_graded(seed):
    g = lc.grade_loop_criteria(seed.problem, seed.checks, seed.margins, seed.analysis, flown=lambda: {})
    assert g.authority == {}
    assert g.grades["C1"]["roll_performance"].note.startswith("not graded: its evidence is not there")
    assert g.grades["C1"]["pitch_bandwidth"] == seed.graded.grades["C1"]["pitch_bandwidth"]


def test_the_command_gains_and_prefilters_reach_the_manoeuvres_and_the_pilot_paths(seed):
    names = [c.name for c in seed.checks]
    faster = lc.grade_loop_criteria(seed.problem, seed.checks, seed.margins, seed.analysis,
                                    command_gains={n: {"aileron": 2.0} for n in names})
    for n in names:
        # twice the aileron per stick: the full-stick roll banks sooner, and the roll path's bandwidth is the same
        assert faster.values[n]["roll_performance"]["time_to_bank_90deg_s"] < \
            seed.graded.values[n]["roll_performance"]["time_to_bank_90deg_s"]
    lead = lc.grade_loop_criteria(seed.problem, seed.checks, seed.margins, seed.analysis,
                                  prefilters={n: {"elevator": (0.5, 0.05)} for n in names})
    for n in names:
        # a pitch-stick lead (0.5 s over 0.05 s) raises the attitude bandwidth
        assert lead.values[n]["pitch_bandwidth"]["omega_bw_radps"] > \
            seed.graded.values[n]["pitch_bandwidth"]["omega_bw_radps"]


def test_the_steady_pull_up_holds_the_speed_even_where_it_acts_on_the_pitch_rate():
    from fcs_design.qualities.criteria.stick_force import stick_per_g

    A = np.array([[-0.02, 0.0, 0.0, -0.04], [0.001, -1.2, 1.0, 0.0], [0.02, -8.0, -1.5, 0.0], [0.0, 0.0, 1.0, 0.0]])
    b = np.array([0.5, -0.15, -20.0, 0.0])
    p = _lon_path(A, b)
    q_ss = float(np.linalg.solve(A[1:3, 1:3], -b[1:3])[1])          # α and q at constant speed and attitude
    assert stick_per_g(p, 250.0, 9.81)[0] == pytest.approx(250.0 * q_ss / 9.81, rel=1e-12)


def test_a_weak_elevator_is_graded_on_its_large_force_per_g():
    crit = registered_criterion("stick_force_per_g")
    weak = _lon_path(b=1e-4 * np.array([0.0, -0.15, -20.0, 0.0]))
    evidence = Evidence(pilot_paths={"longitudinal": weak}, n_alpha_g_per_rad=20.0, pilot=_pilot(),
                        airspeed_mps=250.0, gravity_mps2=9.81)
    from fcs_design.qualities.criteria.stick_force import stick_per_g

    n_per_rad = stick_per_g(weak, 250.0, 9.81)[0]
    assert 1e-12 < abs(n_per_rad) < 1.0
    g = crit.evaluate(evidence, FlyingQualitiesSpec("IV", "A"))
    assert g.level == 4 and g.checks[0].value == pytest.approx(2.0 / (abs(n_per_rad) * math.pi / 180.0))


def test_the_roll_stick_force_grade_names_its_force_in_newtons():
    crit = registered_criterion("roll_stick_force")
    spec = FlyingQualitiesSpec("IV", "A")
    from fcs_design.qualities.criteria.stick_force import table_x_max_n

    g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path()}, authority=_roll_flown(0.8), pilot=_pilot()), spec)
    (check,) = g.checks
    assert g.mode == "roll_stick_force" and check.parameter == "roll_stick_force_n"
    assert check.level1_bound == f"roll_stick_force_n <= {table_x_max_n('centerstick', spec)[0]:g} N"


def test_the_loop_work_started_with_command_gains_and_prefilters_finishes_with_them(seed):
    from fcs_design.qualities.time_response import condition_responses

    names = [c.name for c in seed.checks]
    gains = {c.name: c.gains for c in seed.checks}
    command = {n: {"aileron": 2.0} for n in names}
    prefilters = {n: {"elevator": (0.5, 0.05)} for n in names}
    work = lc.start_loop_work(seed.problem, seed.analysis, gains, command, prefilters)
    criteria, _, responses = lc.finish_loop_checks(work, seed.problem, seed.checks, seed.analysis, command, prefilters)
    expected = lc.grade_loop_criteria(seed.problem, seed.checks, seed.margins, seed.analysis, command, prefilters)
    assert criteria.values == expected.values and criteria.grades == expected.grades
    assert criteria.values != seed.graded.values
    assert set(responses) == set(condition_responses(seed.analysis, gains, seed.problem.loop, command_gains=command,
                                                     prefilters=prefilters))


def test_a_workers_blocks_are_graded_with_the_manoeuvres_flown(seed, monkeypatch):
    monkeypatch.setattr(lc, "_PATH_BLOCK", 1)
    alone = lc.LoopGrading(seed.problem, seed.checks, seed.analysis)
    share = alone.worker_share()
    for b, rows in share.items():
        for condition, graded in rows.items():
            assert graded, condition
            for name, grade, _ in graded:
                assert grade == seed.graded.grades[condition][name], (condition, name)


def _pilot_roll(gradient=2.0, full_deg=20.0, controller=None):
    from fcs_design.laws.command import PilotAxis, PilotSide

    return PilotSide((PilotAxis("roll", "aileron", None if full_deg is None else math.radians(full_deg), gradient,
                                controller=controller),))


def test_the_roll_force_reads_the_pilots_full_stick_and_controller():
    from fcs_design.laws.closed_loop import Actuator, LoopElements
    from fcs_design.qualities.criteria.stick_force import table_x_max_n
    from fcs_design.qualities.pilot_paths import PilotPath

    crit = registered_criterion("roll_stick_force")
    spec = FlyingQualitiesSpec("IV", "A")
    base = _roll_path()
    # the pilot's own full stick (15 deg): the force of full stick is 15 x the gradient
    g = crit.evaluate(Evidence(pilot_paths={"lateral": base}, authority=_roll_flown(None),
                               pilot=_pilot_roll(full_deg=15.0)), spec)
    assert g.checks[0].value == pytest.approx(30.0)
    # none declared: the aileron actuator's position limit (0.2 rad)
    elements = LoopElements(actuators=(Actuator("aileron", 20.0, position_limit_rad=0.2),))
    limited = PilotPath("lateral", base.states, base.A, base.inputs, elements)
    g = crit.evaluate(Evidence(pilot_paths={"lateral": limited}, authority=_roll_flown(None),
                               pilot=_pilot_roll(full_deg=None)), spec)
    assert g.checks[0].value == pytest.approx(2.0 * math.degrees(0.2))
    # a wheel: Table X's wheel row, said
    g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path()}, authority=_roll_flown(None),
                               pilot=_pilot_roll(controller="wheel")), spec)       # a fresh path: measured per path
    assert g.note.startswith("wheel;") and g.checks[0].level1_max == table_x_max_n("wheel", spec)[0]


def test_the_roll_force_of_a_partial_record_and_of_a_fraction_between_one_and_two():
    crit = registered_criterion("roll_stick_force")
    spec = FlyingQualitiesSpec("IV", "A")
    # no closed-loop record: not reached, full stick's force
    g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path()}, authority={"full_stick_roll": {}},
                               pilot=_pilot_roll()), spec)
    assert g.checks[0].value == pytest.approx(40.0) and "(flown with the limits: not reached)" in g.note
    # banked in time, the aileron's surface record missing: no limit said
    flown = {"full_stick_roll": {"closed_loop": {"time_to_bank_s": {"90": 0.8}, "surfaces": {"rudder": {}}}}}
    g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path()}, authority=flown, pilot=_pilot_roll()), spec)
    assert "limit" not in g.note.split("unverified")[1]
    # φ_full(1.3 s) = 8 x 20 deg x 0.5 (1.3 - 0.5 (1 - e^-2.6)): 1.34 times short of 90 deg: full stick's force
    g = crit.evaluate(Evidence(pilot_paths={"lateral": _roll_path(l_da=8.0)}, authority=_roll_flown(1.0),
                               pilot=_pilot_roll()), spec)
    assert g.checks[0].value == pytest.approx(40.0) and "does not bank" in g.note
    # Category C (30 deg in 1.0 s) banks with 0.77 of full stick, less than 1 rad at 1.0 s
    c = FlyingQualitiesSpec("IV", "C")
    v = crit.graded_values(Evidence(pilot_paths={"lateral": _roll_path(l_da=8.0)}, authority=_roll_flown(0.8, bank="30"),
                                    pilot=_pilot_roll()), None, c)
    phi = 8.0 * math.radians(20.0) * 0.5 * (1.0 - 0.5 * (1.0 - math.exp(-2.0)))
    assert phi < 1.0 and v["stick_fraction"] == pytest.approx(math.radians(30.0) / phi)
