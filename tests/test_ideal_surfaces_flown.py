"""A surface the loop gives no actuator is ideal in the generated JSBSim aircraft too: travel, no rate limit."""

import math
import xml.etree.ElementTree as ET

import pytest

from fcs_design.io.problem import load_problem
from fcs_design.sim.aircraft_xml import aircraft_files, loop_surfaces, surfaces_record
from tests.conftest import SEED_PROBLEM


def test_ideal_surfaces_keep_their_travel_and_have_no_rate_limit():
    surfaces = {s.name: s for s in loop_surfaces(None)}
    assert {n: s.rate_limit_radps for n, s in surfaces.items()} == {"elevator": None, "aileron": None, "rudder": None}
    assert surfaces["aileron"].limit_rad == pytest.approx(math.radians(20.0))    # scales the pilot's command


def test_the_seed_aircraft_flies_ideal_surfaces_without_a_rate_limit():
    problem = load_problem(SEED_PROBLEM)                     # ideal loops: no actuator anywhere
    root = ET.fromstring(aircraft_files(problem)["seed_fighter/seed_fighter.xml"])
    acts = {a.findtext("output"): a for a in root.iter("actuator")}
    assert acts and all(a.find("rate_limit") is None for a in acts.values())
    assert all(a.find("clipto") is not None for a in acts.values())
    assert all(r["rate_limit_degps"] is None for r in surfaces_record(problem).values())
