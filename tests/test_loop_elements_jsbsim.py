"""The exported loop elements, run in JSBSim, against each element's own state space.

The exported ``<system>`` is loaded in a copy of JSBSim's stock 'ball' (as in
test_export.py); each law's signal is a test property stepped after the initial
conditions, and each component's output is compared, frame by frame, with the
element's own (A, B, C, D) discretised by Tustin's rule at JSBSim's frame time, which
is how JSBSim integrates its filters (FGFilter, FGIntegrator: bilinear/trapezoidal).
So the comparison is tight: what JSBSim computes is the element the design used.
"""

import math

import numpy as np
import pytest

from fcs_design.io.export import GainSchedule, ScheduledCondition, jsbsim_system
from fcs_design.laws.closed_loop import LoopElements
from fcs_design.laws.elements import Integrator, LeadLag, Notch, SecondOrderActuator, SensorLag, Washout

from test_export import load_in_jsbsim, with_test_inputs

NOTCH = Notch("q", 30.0, 20.0, 0.4, law="K_q")
LEAD_LAG = LeadLag("r", 0.2, 0.05, law="K_r")
INTEGRATOR = Integrator("p", law="K_p")
RUDDER = SecondOrderActuator("rudder", 40.0, 0.7, position_limit_rad=math.radians(30.0))

STEP = 0.1            # rad/s on each rate signal
PILOT_STEP = 0.05     # rad on the rudder: far inside its 30 deg


@pytest.fixture(scope="module")
def jsbsim():
    import jsbsim as module   # a test dependency: its absence fails the suite, never skips it
    return module


def tustin_step(element, dt, frames, step):
    """The element's outputs at frames 1..frames for an input 0 at frame 0, ``step`` after."""
    from scipy.signal import cont2discrete

    A, B, C, D = element.statespace()
    Ad, Bd, Cd, Dd, _ = cont2discrete((A, B, C, D), dt, method="bilinear")
    x = np.zeros(A.shape[0])
    out = []
    for _ in range(frames):
        out.append(float(Cd[0] @ x + Dd[0, 0] * step))
        x = Ad @ x + Bd[:, 0] * step
    return np.array(out)


def schedule(loop):
    gains = {"K_q": 0.5, "K_r": 0.5, "K_p": 0.5}
    conditions = (ScheduledCondition("C1", 5000.0, 0.8, 24190.0, gains),)
    return GainSchedule("elements", "fixed", tuple(gains), conditions, dict(gains), 24190.0, loop=loop)


def fly(jsbsim, tmp_path, loop, properties, frames=200):
    fdm = load_in_jsbsim(jsbsim, tmp_path, with_test_inputs(jsbsim_system(schedule(loop))))
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 20000.0, 0.5
    assert fdm.run_ic()
    for prop in ("q", "r", "p"):
        fdm[f"test/velocities/{prop}-aero-rad_sec"] = STEP
    fdm["fcs/sas/rudder-pilot-rad"] = PILOT_STEP
    seen = {p: [] for p in properties}
    for _ in range(frames):
        assert fdm.run()
        for p in properties:
            seen[p].append(fdm[p])
    return fdm.get_delta_t(), {p: np.array(v) for p, v in seen.items()}


def test_notch_lead_lag_integrator_and_second_order_actuator_are_what_the_design_used(jsbsim, tmp_path):
    loop = LoopElements(actuators=(RUDDER,), filters=(NOTCH, LEAD_LAG, INTEGRATOR))
    wanted = {"fcs/sas/k-q-notched": (NOTCH, STEP), "fcs/sas/k-r-leadlag": (LEAD_LAG, STEP),
              "fcs/sas/k-p-integral": (INTEGRATOR, STEP), "fcs/sas/rudder-pos-rad": (RUDDER, None)}
    dt, seen = fly(jsbsim, tmp_path, loop, list(wanted))
    for prop, (element, step) in wanted.items():
        got = seen[prop]
        if step is None:           # the rudder flies pilot + SAS command: K_r times the lead-lag output
            command = PILOT_STEP + 0.5 * seen["fcs/sas/k-r-leadlag"]
            expected = _through(element, dt, command)
        else:
            expected = tustin_step(element, dt, len(got), step)
        scale = np.max(np.abs(expected))
        assert scale > 0.01 * STEP, prop
        assert np.allclose(got, expected, rtol=0.0, atol=1e-9 * scale), (prop, np.max(np.abs(got - expected)))
    # and the shapes are the elements': the notch passes a step (unit gain at 0), the lead
    # jumps by lead/lag, the integrator ramps, the actuator settles on its command
    assert seen["fcs/sas/k-q-notched"][-1] == pytest.approx(STEP, rel=1e-3)
    assert seen["fcs/sas/k-r-leadlag"][0] == pytest.approx(STEP * 0.2 / 0.05, rel=0.1)
    assert seen["fcs/sas/k-p-integral"][-1] == pytest.approx(STEP * 200 * dt, rel=1e-2)


def _through(element, dt, inputs):
    """The element's Tustin outputs for an input sequence (0 before the first)."""
    from scipy.signal import cont2discrete

    A, B, C, D = element.statespace()
    Ad, Bd, Cd, Dd, _ = cont2discrete((A, B, C, D), dt, method="bilinear")
    x, out = np.zeros(A.shape[0]), []
    for u in inputs:
        out.append(float(Cd[0] @ x + Dd[0, 0] * u))
        x = Ad @ x + Bd[:, 0] * u
    return np.array(out)


def test_a_law_path_of_lag_washout_and_notch_in_series(jsbsim, tmp_path):
    """Three elements on one path: the last output is their series, as the closed loop builds it."""
    from fcs_design.laws.closed_loop import _chain

    notch = Notch("r", 20.0, 15.0, 0.5)
    loop = LoopElements(washouts=(Washout("r", 1.0),), sensor_lags=(SensorLag("r", 0.05),), filters=(notch,))
    dt, seen = fly(jsbsim, tmp_path, loop, ["fcs/sas/r-notched"])
    series, _ = _chain(loop.measurement_path("K_r"), "r")

    class Series:
        def statespace(self):
            return series

    expected = tustin_step(Series(), dt, 200, STEP)
    assert np.allclose(seen["fcs/sas/r-notched"], expected, rtol=0.0, atol=1e-9 * STEP)
