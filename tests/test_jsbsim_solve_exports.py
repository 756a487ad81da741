"""The JSBSim file a real ``solve`` writes, flown in JSBSim's stock 'ball'.

For each schedule (per_condition, fixed, qbar, and qbar with α/β feedback) the
fcs_jsbsim.xml of a real run is loaded as a system of the ball; at every frame each
surface command must be the law evaluated from gains.json of the same run at the
frame's q̄, rates and angles -- at each design condition, and beyond both ends of the
designed q̄ range, where the gains must be held (a table's end value, or the q̄ law at
its clamped q̄), not extrapolated.

jsbsim is a test dependency: it is imported, not skipped, so that its absence fails.
"""

import json
import xml.etree.ElementTree as ET

import jsbsim  # noqa: F401  (hard dependency: a missing jsbsim must fail the suite)
import numpy as np
import pytest

from solved_runs import read, solved
from test_export import PA_PER_PSF, fly, load_in_jsbsim

M_PER_FT = 0.3048
# q̄ of the seed runs: 15.9 (C2) to 24.2 kPa (C1); these flights lie below and above it
OUTSIDE = {"below_first": (45000.0, 0.8), "above_last": (5000.0, 0.8)}


def law_from_gains_json(gains_file):
    """gains(state) as gains.json defines them, for the JSBSim state of one frame."""
    conditions = sorted(gains_file["conditions"], key=lambda c: c["dynamic_pressure_pa"])
    names = sorted(conditions[0]["gains"])
    q = [c["dynamic_pressure_pa"] for c in conditions]
    if gains_file["schedule"] == "per_condition":
        return lambda s: {g: float(np.interp(s["aero/qbar-psf"] * PA_PER_PSF, q, [c["gains"][g] for c in conditions]))
                          for g in names}
    if gains_file["schedule"] == "fixed":
        [value] = {json.dumps(c["gains"], sort_keys=True) for c in conditions}
        return lambda s: json.loads(value)
    q_ref, coefficients = gains_file["qbar_ref_pa"], gains_file["coefficients"]

    def qbar_law(s):
        held = min(max(s["aero/qbar-psf"] * PA_PER_PSF, q[0]), q[-1])
        return {g: k0 + k1 * q_ref / held for g, (k0, k1) in coefficients.items()}
    return qbar_law


def flights(gains_file):
    """Each design condition's altitude and Mach, then the two beyond the q̄ range."""
    out = {c["name"]: (c["altitude_m"] / M_PER_FT, c["mach"]) for c in gains_file["conditions"]}
    return {**out, **OUTSIDE}


@pytest.mark.parametrize("run", ["per_condition", "fixed", "qbar", "qbar_alpha_beta"])
def test_jsbsim_flies_the_written_xml_as_gains_json_says(tmp_path_factory, tmp_path, run):
    out = solved(tmp_path_factory, run)
    gains_file = read(out, "gains.json")
    law = law_from_gains_json(gains_file)
    xml = (out / "fcs_jsbsim.xml").read_text()
    q_range = sorted(c["dynamic_pressure_pa"] for c in gains_file["conditions"])
    for where, (altitude_ft, mach) in flights(gains_file).items():
        fdm = load_in_jsbsim(jsbsim, tmp_path / where, xml)
        state = fly(fdm, altitude_ft, mach, law)
        q = state["aero/qbar-psf"] * PA_PER_PSF
        if where == "below_first":
            assert q < q_range[0]
        elif where == "above_last":
            assert q > q_range[-1]
        else:
            # at a design condition JSBSim's q̄ (its own atmosphere) is within 1.5 % of
            # the condition's, and the gains flown are close to that condition's gains
            [c] = [c for c in gains_file["conditions"] if c["name"] == where]
            assert q == pytest.approx(c["dynamic_pressure_pa"], rel=0.015)
            for g, value in law(state).items():
                assert value == pytest.approx(c["gains"][g], rel=0.03, abs=1e-4), (where, g)


def test_the_held_gains_beyond_the_range_are_the_end_conditions(tmp_path_factory):
    """Beyond the q̄ range the per-condition schedule holds the end conditions' gains
    exactly (checked above in flight); here the end gains are those of gains.json."""
    gains_file = read(solved(tmp_path_factory, "per_condition"), "gains.json")
    law = law_from_gains_json(gains_file)
    by_q = sorted(gains_file["conditions"], key=lambda c: c["dynamic_pressure_pa"])
    assert law({"aero/qbar-psf": 1.0}) == by_q[0]["gains"]
    assert law({"aero/qbar-psf": 5000.0}) == by_q[-1]["gains"]


@pytest.mark.parametrize("run", ["per_condition", "fixed", "qbar", "qbar_alpha_beta"])
def test_written_xml_has_one_law_per_designed_gain(tmp_path_factory, run):
    """Structure, not words: one component per designed gain reading the gain's signal."""
    out = solved(tmp_path_factory, run)
    gains_file = read(out, "gains.json")
    root = ET.parse(out / "fcs_jsbsim.xml").getroot()
    # alpha and beta are read as their change since engagement (issue 20), the rates as JSBSim gives them
    signals = {"K_q": "velocities/q-aero-rad_sec", "K_alpha": "fcs/sas/alpha-from-trim-rad",
               "K_p": "velocities/p-aero-rad_sec", "K_r": "velocities/r-aero-rad_sec",
               "K_beta": "fcs/sas/beta-from-trim-rad"}
    designed = set(gains_file["conditions"][0]["gains"])
    inputs = [e.findtext("input").strip() for e in root.iter() if e.tag in ("scheduled_gain", "pure_gain")
              and e.findtext("input") and e.findtext("input").strip() in signals.values()]
    assert sorted(inputs) == sorted(signals[g] for g in designed)
    if run == "per_condition":
        for table in root.iter("table"):
            breakpoints = [float(line.split()[0]) for line in table.findtext("tableData").strip().splitlines()]
            assert breakpoints == pytest.approx(sorted(c["dynamic_pressure_pa"] / PA_PER_PSF
                                                       for c in gains_file["conditions"]), rel=1e-12)
    if run.startswith("qbar"):
        # q̄ is held inside the designed range: max(q_lo, min(q_hi, qbar)) in every gain function
        q_psf = sorted(c["dynamic_pressure_pa"] / PA_PER_PSF for c in gains_file["conditions"])
        functions = list(root.iter("fcs_function"))
        assert len(functions) == len(designed)
        for f in functions:
            held = f.find(".//max")
            assert float(held.findtext("value")) == pytest.approx(q_psf[0], rel=1e-12)
            inner = held.find("min")
            assert float(inner.findtext("value")) == pytest.approx(q_psf[-1], rel=1e-12)
            assert inner.findtext("property").strip() == "aero/qbar-psf"
