"""Which design points the schedule takes as one breakpoint, and what a duplicate keeps
(fast, for the mutation run of io/schedule.py)."""

import pytest

from fcs_design.design.schedule import SAME_BREAKPOINT, AltitudeMachSchedule, group_rows


def test_one_breakpoint_is_within_a_millionth_relative_or_absolute_near_zero():
    assert SAME_BREAKPOINT == 1e-6
    assert group_rows([8000.0, 8000.004]) == [[0, 1]]          # 4 mm of 8 km: one row
    assert group_rows([8000.0, 8000.02]) == [[0], [1]]
    assert group_rows([0.0, 5e-7]) == [[0, 1]]                 # near zero the tolerance is absolute
    assert group_rows([0.0, 1.5e-6]) == [[0], [1]]


def test_a_repeated_point_keeps_the_row_going_and_gains_equal_to_round_off_are_one():
    s = AltitudeMachSchedule.from_points([(0.0, 0.6, {"K": 0.0}), (0.0, 0.6, {"K": 1e-13}),
                                          (0.0, 0.8, {"K": 2.0})], ("K",))
    assert s.machs == ((0.6, 0.8),) and s.values["K"] == ((0.0, 2.0),)


def test_two_gains_at_one_point_are_refused_naming_altitude_and_mach():
    with pytest.raises(ValueError, match=r"altitude 3000 m and Mach 0\.6 have different K_q"):
        AltitudeMachSchedule.from_points([(3000.0, 0.6, {"K_q": 0.1}), (3000.0, 0.6, {"K_q": 0.2})], ("K_q",))
