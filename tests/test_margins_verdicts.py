"""What the margins of one loop say and grade: the failure lines, the names, which crossings
count (loop-level and fast, for the mutation run of qualities/margins.py)."""

import math

import numpy as np
import pytest

from fcs_design.qualities.margins import loop_margins


def cubic(k, a=1.0):
    """(A, B, C) of L = k a³/(s + a)³ (unit static gain times k)."""
    A = np.array([[-a, 0.0, 0.0], [a, -a, 0.0], [0.0, a, -a]])
    return A, np.array([[k], [0.0], [0.0]]), np.array([[0.0, 0.0, 1.0]])


def test_a_short_gain_and_phase_margin_fail_with_their_numbers_where_and_the_requirement():
    """L = 5/(s + 1)³: GM 20·log10(8/5) = 4.08 dB at √3 rad/s; PM 180° − 3·atan(ωc), ωc = √(5^(2/3) − 1)."""
    m = loop_margins(*cubic(5.0), "yaw", "rudder")
    assert (m.loop, m.surface) == ("yaw", "rudder")
    wc = math.sqrt(5.0 ** (2.0 / 3.0) - 1.0)
    pm = 180.0 - 3.0 * math.degrees(math.atan(wc))
    assert m.gain_margin_db == pytest.approx(20.0 * math.log10(8.0 / 5.0), abs=1e-6)
    assert set(m.failures) >= {
        f"yaw loop (broken at the rudder): gain margin {20.0 * math.log10(1.6):.2f} dB at {math.sqrt(3.0):.3g} rad/s "
        "(required >= 6 dB)",
        f"yaw loop (broken at the rudder): phase margin {pm:.1f} deg at {wc:.3g} rad/s "
        "(required >= 45 deg from 0.06 Hz up)"}
    assert not m.ok


def test_a_phase_crossing_below_006_hz_gives_no_gain_margin():
    """L = 5e-4·0.05³/(s + 0.05)³ crosses −180° at √3·0.05 = 0.087 rad/s (factor 16000),
    below 0.377 rad/s: no gain margin is graded."""
    m = loop_margins(*cubic(5e-4, 0.05), "pitch", "elevator")
    assert m.gain_margin_db is None and m.ok


def test_the_lowest_graded_frequency_is_the_callers():
    """L = 0.04/(s + 0.01)² crosses |L| = 1 at 0.2 rad/s: graded from 0.1 rad/s, not from 0.377."""
    A = np.array([[-0.01, 0.0], [1.0, -0.01]])
    B, C = np.array([[1.0], [0.0]]), np.array([[0.0, 0.04]])
    assert loop_margins(A, B, C, "pitch", "elevator").crossovers_radps == ()
    [wc] = loop_margins(A, B, C, "pitch", "elevator", min_frequency_radps=0.1).crossovers_radps
    assert wc == pytest.approx(math.sqrt(0.04 - 1e-4), rel=1e-6)
