"""The designer registry: design.designer, capabilities refused before the work, a user's designer, the report."""

import dataclasses

import numpy as np
import pytest

import fcs_design as fd
from fcs_design.design.designer import DesignResult
from fcs_design.design.designers import DesignerEntry, designers, register_designer
from fcs_design.errors import InputError

from conftest import ROOT, SEED_PROBLEM


class FixedGains:
    """A designer outside the package: the seed's published-style fixed dampers, per condition."""

    name = "fixed_gains"

    def design(self, plants, targets, config, relaxed=False, fallback=False):
        gains = {g: np.full(plants.size, {"K_q": 0.15, "K_p": 0.10, "K_r": 0.30}[g]) for g in config.gains}
        return DesignResult(self.name, config.schedule, config.objective, relaxed, gains, {}, 1.0, True,
                            "fixed gains", 0.0, 0.0)


@pytest.fixture
def fixed_designer():
    from fcs_design.design import designers as registry

    register_designer(DesignerEntry("fixed_gains", FixedGains, frozenset({"relaxed"}), "fixed damper gains", {}))
    yield
    registry._DESIGNERS.pop("fixed_gains")


def _problem(**design):
    return fd.load_problem({"name": "x", "aircraft": "data/seed_fighter/aircraft.yaml",
                            "flying_qualities": {"class": "IV", "category": "A"},
                            "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8},
                                           {"name": "C2", "altitude_m": 8000.0, "mach": 0.8}],
                            "design": design}, base_dir=ROOT)


def test_the_default_designer_is_pole_matching_and_its_own_section_sets_its_solver():
    assert [d.name for d in designers()][:1] == ["pole_matching"]
    p = fd.load_problem(SEED_PROBLEM)
    assert p.design.designer == "pole_matching" and p.design.max_iter == 500
    assert _problem(designer="pole_matching", pole_matching={"max_iter": 123}).design.max_iter == 123
    with pytest.raises(InputError, match=r"design.pole_matching.*unknown|design.pole_matching.tol"):
        _problem(pole_matching={"tol": 1e-3})
    with pytest.raises(InputError, match=r"design.designer: expected one of pole_matching"):
        _problem(designer="qft")     # left for later (README)


def test_a_users_designer_is_selected_by_name_checked_independently_and_named_in_the_report(fixed_designer):
    from fcs_design.report.render import _designer_text

    design = fd.solve(_problem(designer="fixed_gains"))
    assert design.outcome.design.designer == "fixed_gains"
    assert design.gains["C1"] == {"K_q": 0.15, "K_p": 0.10, "K_r": 0.30}
    # its gains are graded by the same independent check, whatever the designer claims
    assert design.all_level1 == all(c.level1 for c in design.outcome.checks)
    assert design.record["design"]["designer"] == "fixed_gains"
    assert _designer_text("fixed_gains") == "fixed damper gains"
    # the API takes a registered name too
    assert fd.solve(_problem(), designer="fixed_gains").outcome.design.designer == "fixed_gains"


def test_what_a_designer_cannot_do_is_refused_before_the_work(fixed_designer):
    for design, field in (({"schedule": "fixed"}, "design.schedule"), ({"robust": {"samples": 2}}, "design.robust")):
        with pytest.raises(InputError, match=f"{field}.*the fixed_gains designer cannot do"):
            fd.solve(_problem(designer="fixed_gains", **design))
    # the margins it cannot pose are checked only, and it says so
    design = fd.solve(_problem(designer="fixed_gains"))
    assert any("cannot pose the stability margins" in w for w in design.outcome.warnings)
