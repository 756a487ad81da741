"""The altitude x Mach schedule: its definition, its JSBSim tables, and JSBSim computing them.

The expected gains are computed here independently (per row np.interp in Mach, then
np.interp in altitude), not by fcs_design.design.schedule, so that a wrong module fails.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from fcs_design.io.export import GainSchedule, ScheduledCondition, jsbsim_system, schedule_function
from fcs_design.design.schedule import AltitudeMachSchedule

from test_export import FIVE, M_PER_FT, PA_PER_PSF, components, fly, load_in_jsbsim, table_of

# Ragged rows, as the tables are: each altitude its own Mach points [m, Mach, gain factor]
RAGGED = ((0.0, 0.6, 1.0), (0.0, 0.8, 1.7),
          (3000.0, 0.6, 1.2), (3000.0, 0.7, 0.9), (3000.0, 0.9, 1.5),
          (8000.0, 0.7, 2.0), (8000.0, 1.2, 1.1))
BASE = {"K_q": 0.21, "K_p": 0.05, "K_r": 0.35, "K_alpha": 0.12, "K_beta": -0.08}


def ragged_schedule(gains=FIVE, interpolation="altitude_mach"):
    conditions = tuple(ScheduledCondition(f"P{i}", h, m, 10000.0 + 1000.0 * i,
                                          {g: BASE[g] * f * (1.0 + 0.05 * k) for k, g in enumerate(gains)})
                       for i, (h, m, f) in enumerate(RAGGED))
    return GainSchedule("ragged", "per_condition", gains, conditions, {}, 1.0, interpolation)


def expected(schedule, altitude_m, mach):
    """Per altitude: linear in Mach between its points, held beyond; then linear in altitude, held."""
    rows = sorted({c.altitude_m for c in schedule.conditions})
    out = {}
    for g in schedule.gain_names:
        along = []
        for h in rows:
            points = sorted((c.mach, c.gains[g]) for c in schedule.conditions if c.altitude_m == h)
            along.append(np.interp(mach, [m for m, _ in points], [v for _, v in points]))
        out[g] = float(np.interp(altitude_m, rows, along))
    return out


@pytest.mark.parametrize("altitude_m, mach", [(3000.0, 0.7), (3000.0, 0.8), (1500.0, 0.65), (5500.0, 0.9),
                                              (1500.0, 0.85), (9000.0, 1.0), (-100.0, 0.5), (5000.0, 1.4)])
def test_schedule_is_the_stated_interpolation(altitude_m, mach):
    s = ragged_schedule()
    got = schedule_function(s)(altitude_m, mach, 12345.0)
    want = expected(s, altitude_m, mach)
    assert got == pytest.approx(want, rel=1e-12, abs=1e-15)


def test_schedule_holds_every_design_point_exactly():
    s = ragged_schedule()
    f = schedule_function(s)
    for c in s.conditions:
        assert f(c.altitude_m, c.mach, c.dynamic_pressure_pa) == c.gains


def test_grid_rows_are_filled_by_their_own_interpolation():
    s = ragged_schedule(("K_q",))
    root = ET.fromstring(jsbsim_system(s))
    (component, gain), = components(root)
    names, rows, columns, values = table_of(component)
    assert names == ["position/h-sl-ft", "velocities/mach"]
    np.testing.assert_allclose(rows * M_PER_FT, [0.0, 3000.0, 8000.0], atol=1e-9)
    assert list(columns) == [0.6, 0.7, 0.8, 0.9, 1.2]
    for r, h in enumerate((0.0, 3000.0, 8000.0)):
        for k, m in enumerate(columns):
            assert values[r, k] == pytest.approx(expected(s, h, m)[gain], rel=1e-15)


def test_one_altitude_or_one_mach_is_a_1d_table():
    line = tuple(ScheduledCondition(f"P{i}", 3000.0, m, 1.0 + i, {"K_q": 0.1 * (i + 1)})
                 for i, m in enumerate((0.6, 0.9)))
    root = ET.fromstring(jsbsim_system(GainSchedule("x", "per_condition", ("K_q",), line, {}, 1.0, "altitude_mach")))
    assert table_of(components(root)[0][0])[0] == ["velocities/mach"]
    column = tuple(ScheduledCondition(f"P{i}", h, 0.8, 1.0 + i, {"K_q": 0.1 * (i + 1)})
                   for i, h in enumerate((0.0, 5000.0)))
    root = ET.fromstring(jsbsim_system(GainSchedule("x", "per_condition", ("K_q",), column, {}, 1.0, "altitude_mach")))
    assert table_of(components(root)[0][0])[0] == ["position/h-sl-ft"]


def test_from_points_merges_equal_points_and_refuses_conflicting_ones():
    s = AltitudeMachSchedule.from_points([(0.0, 0.6, {"K_q": 0.1}), (0.0, 0.6, {"K_q": 0.1})], ("K_q",))
    assert s.machs == ((0.6,),)
    with pytest.raises(ValueError, match="different K_q"):
        AltitudeMachSchedule.from_points([(0.0, 0.6, {"K_q": 0.1}), (0.0, 0.6, {"K_q": 0.2})], ("K_q",))


@pytest.fixture(scope="module")
def jsbsim():
    import jsbsim as module  # a test dependency: its absence fails the suite, never skips it

    return module


# at a design point, along Mach, between altitudes, a cell centre, beyond a row's last
# Mach point (held by that row), above the top row, beyond every Mach point
FLIGHTS = {"design_point": (3000.0, 0.7), "mach_midpoint": (3000.0, 0.8), "altitude_midpoint": (5500.0, 0.9),
           "cell_centre": (1500.0, 0.65), "row_held": (1500.0, 0.85), "above_top": (9500.0, 1.0),
           "beyond_all_mach": (5000.0, 1.4)}


@pytest.mark.parametrize("where", list(FLIGHTS))
def test_jsbsim_computes_the_altitude_mach_schedule(jsbsim, tmp_path, where):
    s = ragged_schedule()
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(s))
    altitude_m, mach = FLIGHTS[where]

    def ours(state):
        return expected(s, state["position/h-sl-ft"] * M_PER_FT, state["velocities/mach"])

    state = fly(fdm, altitude_m / M_PER_FT, mach, ours)
    # and the package's own evaluation (used by the check between points) agrees with both
    mine = schedule_function(s)(state["position/h-sl-ft"] * M_PER_FT, state["velocities/mach"],
                                state["aero/qbar-psf"] * PA_PER_PSF)
    assert mine == pytest.approx(ours(state), rel=1e-12)
