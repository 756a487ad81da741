"""OLOP's full-stick sinusoid is the pilot's declared full deflection, not the surface's limit."""

import math

import numpy as np
import pytest

from fcs_design.laws.command import PilotAxis, PilotSide
from fcs_design.qualities.criteria import Evidence, registered_criterion
from fcs_design.qualities.pilot_paths import PilotPath, with_prefilter

WA, RATE, LIMIT = 20.0, 1.0, math.radians(20.0)


class _Actuator:
    rate_limit_radps, natural_frequency_radps, position_limit_rad = RATE, None, LIMIT


class _Elements:
    def actuator(self, surface):
        return _Actuator()


def _onset(pilot):
    path = PilotPath("lateral", ("actuator_rudder",), np.array([[-WA]]), {"rudder": np.array([WA])}, _Elements(),
                     pilot)
    values = registered_criterion("olop").measure(Evidence(*([None] * 8), {"lateral": path}), _Elements())
    return values["rudder.onset_frequency_radps"]


def _analytic(full_rad):
    # |e/u| = ωa ω/|jω + ωa| reaches RATE/full at ω = RATE ωa / sqrt((ωa full)² − RATE²)
    return RATE * WA / math.sqrt((WA * full_rad) ** 2 - RATE ** 2)


def test_the_onset_is_read_at_the_pilots_full_pedal():
    half = PilotSide((PilotAxis("yaw", "rudder", math.radians(10.0), None),))
    assert _onset(None) == pytest.approx(_analytic(LIMIT), rel=2e-3)           # the position limit
    assert _onset(half) == pytest.approx(_analytic(math.radians(10.0)), rel=2e-3)
    assert _onset(half) > 1.5 * _onset(None)      # half the amplitude reaches the rate limit later


def test_derived_paths_keep_the_pilots_side():
    side = PilotSide((PilotAxis("roll", "aileron", math.radians(5.0), None),))
    path = PilotPath("lateral", ("p", "phi"), np.array([[-2.0, 0.0], [1.0, 0.0]]),
                     {"aileron": np.array([4.0, 0.0])}, None, side)
    assert with_prefilter(path, "aileron", 0.5, 0.1).pilot is side
    assert path.held(("phi",)).pilot is side
