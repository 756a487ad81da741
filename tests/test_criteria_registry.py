"""The criterion registry: a user's own criterion graded, reported and designed for; selection; one results.json."""

import json

import pytest

import fcs_design as fd
from fcs_design.errors import InputError
from fcs_design.qualities.criteria import (Criterion, DesignRequirement, register_criterion, registered,
                                           unregister_criterion)
from fcs_design.qualities.flying_qualities import absent_grade, check_value, mode_grade

from conftest import ROOT, SEED_PROBLEM

ZETA_MIN = 0.25      # a programme's Dutch-roll damping floor, tighter than Table VI's 0.19


class ProgrammeDutchRoll(Criterion):
    """Defined here, outside the package: ζd ≥ 0.25 at Level 1 (Levels 2 and 3 as Table VI)."""

    name, title, axis, source = "programme_dutch_roll", "Programme Dutch roll", "lateral", "programme rule 7.2"
    report_parameters = ("damping_ratio",)

    def __init__(self, designed=True, quantity="zeta_d"):
        self._designed, self._quantity = designed, quantity

    def evaluate(self, evidence, spec):
        dr = None if evidence.lateral_modes is None else evidence.lateral_modes.dutch_roll
        if dr is None:
            return absent_grade(self.name, "no Dutch roll")
        check = check_value("damping_ratio", dr.damping_ratio, ((ZETA_MIN, None), (0.02, None), (0.0, None)))
        return mode_grade(self.name, [check], [])

    def values(self, evidence, grade):
        return {"damping_ratio": grade.checks[0].value}

    def requirements(self):
        if not self._designed:
            return ()
        return (DesignRequirement("programme_zeta_d_min", "lateral", "programme ζd, minimum", self._quantity, +1,
                                  lambda t: ZETA_MIN * (1 + t.margin), lambda t: ZETA_MIN),)


@pytest.fixture
def registered_criterion():
    made = []

    def add(criterion):
        made.append(register_criterion(criterion))
        return criterion

    yield add
    for c in made:
        unregister_criterion(c.name)


def test_a_users_criterion_is_designed_for_checked_recorded_and_reported(tmp_path, registered_criterion):
    from fcs_design.report.render import criteria_markdown, modes_markdown

    registered_criterion(ProgrammeDutchRoll())
    design = fd.solve(fd.load_problem(SEED_PROBLEM))
    fd.write_outputs(design, tmp_path, with_report=False)
    results = json.loads((tmp_path / "results.json").read_text())
    assert design.all_level1
    for c in results["conditions"]:
        rec = c["closed_loop"]["programme_dutch_roll"]
        assert rec["level"] == 1 and rec["source"] == "programme rule 7.2" and rec["designed"] == "posed"
        # posed with the design margin: the closed loop's ζd now sits at 0.25 x 1.1, not Table VI's 0.209
        assert rec["damping_ratio"] == pytest.approx(c["closed_loop"]["dutch_roll"]["damping_ratio"])
        assert rec["damping_ratio"] >= ZETA_MIN * 1.1 - 1e-6
    # the report's sections are these functions of the record (the figures are left out: slow)
    assert "| Programme Dutch roll | programme rule 7.2 | posed |" in criteria_markdown(results)
    assert "| C1 | Programme Dutch roll | ζ 0.2750 | 1 |" in modes_markdown(results["conditions"], ("closed_loop",))


def test_a_users_criterion_checked_only_fails_the_check_it_is_not_designed_for(registered_criterion):
    registered_criterion(ProgrammeDutchRoll(designed=False))
    design = fd.solve(fd.load_problem(SEED_PROBLEM))
    assert not design.all_level1
    failures = [f for c in design.outcome.checks for f in c.failures]
    assert any("programme_dutch_roll damping_ratio" in f and "0.25" in f for f in failures)


def test_a_requirement_the_designer_cannot_pose_is_said_not_dropped(registered_criterion):
    registered_criterion(ProgrammeDutchRoll(quantity="dutch_roll_mode_shape"))
    design = fd.solve(fd.load_problem(SEED_PROBLEM))
    assert any("cannot pose programme ζd, minimum (dutch_roll_mode_shape)" in w for w in design.outcome.warnings)


def test_the_problem_file_selects_criteria_and_validates_them():
    def load(criteria):
        return fd.load_problem({"name": "x", "aircraft": "data/seed_fighter/aircraft.yaml",
                                "flying_qualities": {"class": "IV", "category": "A", "criteria": criteria},
                                "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8}]}, base_dir=ROOT)

    names = [c.name for c in registered() if c.name != "dutch_roll"]
    grade = fd.analyze(load(names)).result.conditions[0].open_loop.grade
    assert "dutch_roll" not in grade and "short_period" in grade
    assert grade.level == 2          # the seed's C1 is Level 3 only by its Dutch roll
    with pytest.raises(InputError, match=r"flying_qualities.criteria\[0\].*criterion one of short_period"):
        load(["dutch_rol"])
    with pytest.raises(InputError, match=r"criteria.equivalent_systems.max_conditions.*\[0, 100000\]"):
        load({"equivalent_systems": {"max_conditions": -1}})
    with pytest.raises(InputError, match=r"unknown option 'k'"):
        load({"dutch_roll": {"k": 1}})
    assert load({"equivalent_systems": {"max_conditions": 2}}).flying_qualities.options_of(
        "equivalent_systems") == (("max_conditions", 2),)


# seed_fighter_robust was compared the same way by hand (its solve and report take over a minute)
@pytest.mark.slow
@pytest.mark.parametrize("name", ["seed_fighter_full"])
def test_results_json_is_the_same_with_and_without_the_report(tmp_path, tmp_path_factory, name):
    # seed_fighter_full solved and written with its report once (tests/solved_runs.py;
    # tests/test_pilot_criteria.py reads the same set)
    from solved_runs import full_written

    design, written = full_written(tmp_path_factory)
    assert design.problem.name == name
    fd.write_outputs(design, tmp_path / "without", with_report=False)
    assert (written / "report.md").is_file()
    with_report = (written / "results.json").read_bytes()
    assert with_report == (tmp_path / "without" / "results.json").read_bytes()
    assert not (tmp_path / "without" / "report.md").exists()
    record = json.loads(with_report)
    assert record["equivalent_systems"]["fitted"] == [c["name"] for c in record["conditions"]]
    assert all("equivalent_systems" in c["criteria"] for c in record["conditions"])


def test_register_refuses_what_is_not_a_criterion():
    with pytest.raises(TypeError):
        register_criterion(object())
    with pytest.raises(ValueError, match="registered already"):
        register_criterion(ProgrammeDutchRoll.__bases__[0].__new__(type("DR", (Criterion,), {"name": "dutch_roll"})))


def test_results_json_is_indented_for_people_and_compact_for_programs():
    import json as _json

    from fcs_design.io.results import INDENTED_MAX_CONDITIONS, to_json

    small = {"conditions": [{"name": "C1", "level": 1}]}
    big = {"conditions": [{"name": f"C{i}", "level": 1} for i in range(INDENTED_MAX_CONDITIONS + 1)]}
    assert "\n  " in to_json(small) and "\n" not in to_json(big).rstrip("\n")
    assert _json.loads(to_json(big)) == big and _json.loads(to_json(small)) == small


def test_a_problem_selecting_no_modal_criterion_is_designed_and_still_refuses_an_unstable_loop(tmp_path):
    """Margins only: the designer has no modal requirement to pose (it crashed on an empty target
    vector), the condition's level is what the grades cannot see (it was None, so never Level 1),
    and a destabilising gain is still refused by the unstable root it leaves."""
    from fcs_design.design.grade import check_gains

    problem = fd.load_problem({"name": "x", "aircraft": "data/seed_fighter/aircraft.yaml",
                               "flying_qualities": {"class": "IV", "category": "A",
                                                    "criteria": ["stability_margins"]},
                               "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8}]}, base_dir=ROOT)
    design = fd.solve(problem)
    assert design.outcome.ready and design.outcome.checks[0].closed_loop.grade.level == 1
    assert "short_period" not in design.outcome.checks[0].closed_loop.grade
    fd.write_outputs(design, tmp_path / "o", with_report=False)
    assert json.loads((tmp_path / "o" / "results.json").read_text())["all_level1"]
    # K_q of the wrong sign: the short period diverges
    bad = check_gains(problem, {"C1": {"K_q": -2.0, "K_p": 0.0, "K_r": 0.0}})
    assert not bad.checks[0].level1 and bad.checks[0].closed_loop.grade.level > 1
    assert any("root growing faster" in f for f in bad.checks[0].failures)
