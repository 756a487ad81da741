"""The ``loop:`` section of a problem file: actuators, washouts, sensor lags, delay.

::

    loop:
      actuators:                 # first order wa/(s + wa) unless natural_frequency_radps + damping_ratio
        elevator: {bandwidth_radps: 20.0, position_limit_deg: 25.0, rate_limit_degps: 60.0}
        rudder:   {natural_frequency_radps: 40.0, damping_ratio: 0.7}
      washout: {yaw: {time_constant_s: 1.0}}    # s/(s + 1/tau) on the yaw-rate feedback r
      sensors: {q: {lag_s: 0.01}}               # 1/(lag s + 1) on a measured signal
      delay_s: 0.0                              # transport delay of every command
      pade_order: 1                             # its Pade order in the linear design model (see LoopElements)

Degrees stop here: the :class:`~fcs_design.laws.closed_loop.LoopElements` built are
SI and radians. :func:`loop_record` writes the same names back (in degrees), so that
``gains.json`` rebuilds the loop.

Examples
--------
>>> from fcs_design.fields import Fields
>>> f = Fields({"loop": {"actuators": {"elevator": {"bandwidth_radps": 20.0, "position_limit_deg": 25.0}},
...                      "washout": {"yaw": {"time_constant_s": 1.0}}}}, "p.yaml", "", ("loop",))
>>> e = parse_loop(f.mapping("loop", LOOP_KEYS))
>>> e.actuators[0].bandwidth_radps, round(e.actuators[0].position_limit_rad, 4), e.washouts[0].signal
(20.0, 0.4363, 'r')
>>> loop_record(e)["washout"]
{'yaw': {'time_constant_s': 1.0}}
"""

from __future__ import annotations

import math

from fcs_design.laws.closed_loop import Actuator, LoopElements, SensorLag, Washout
from fcs_design.laws.registry import LAWS, LOOPS

__all__ = ["LOOP_KEYS", "WASHOUT_SIGNALS", "parse_loop", "loop_record"]

LOOP_KEYS = ("actuators", "washout", "sensors", "delay_s", "pade_order")
_ACTUATOR_KEYS = ("bandwidth_radps", "natural_frequency_radps", "damping_ratio", "position_limit_deg",
                  "rate_limit_degps")
# the loop named in the file -> the rate its washout acts on
WASHOUT_SIGNALS = {"yaw": "r", "roll": "p", "pitch": "q"}
_SIGNALS = tuple(dict.fromkeys(law.signal for law in LAWS.values()))
_SURFACES = tuple(surface for _, surface in LOOPS.values())

# Bounds: wide enough for any real actuator or filter, tight enough that a unit slip
# (Hz for rad/s, ms for s) or a typo is refused.
BANDWIDTH_MAX_RADPS = 1000.0
DAMPING_MAX = 5.0
POSITION_LIMIT_MAX_DEG = 90.0
RATE_LIMIT_MAX_DEGPS = 2000.0
TIME_CONSTANT_MAX_S = 100.0
LAG_MAX_S = 5.0
DELAY_MAX_S = 1.0
PADE_ORDER_MAX = 6


def parse_loop(f):
    """LoopElements from the ``loop`` mapping (a :class:`~fcs_design.fields.Fields`)."""
    actuators = []
    if f.has("actuators"):
        block = f.mapping("actuators", _SURFACES)
        actuators = [_actuator(block.mapping(s, _ACTUATOR_KEYS), s) for s in _SURFACES if block.has(s)]
    washouts = []
    if f.has("washout"):
        block = f.mapping("washout", tuple(WASHOUT_SIGNALS))
        for loop, signal in WASHOUT_SIGNALS.items():
            if block.has(loop):
                w = block.mapping(loop, ("time_constant_s",))
                tau = w.number("time_constant_s", low=0.0, low_inclusive=False, high=TIME_CONSTANT_MAX_S,
                               unit="s")
                washouts.append(Washout(signal, tau))
    lags = []
    if f.has("sensors"):
        block = f.mapping("sensors", _SIGNALS)
        for signal in _SIGNALS:
            if block.has(signal):
                lag = block.mapping(signal, ("lag_s",)).number("lag_s", low=0.0, high=LAG_MAX_S, unit="s")
                if lag > 0.0:         # zero is a perfect sensor: no element
                    lags.append(SensorLag(signal, lag))
    delay = f.number("delay_s", default=0.0, low=0.0, high=DELAY_MAX_S, unit="s")
    order = f.number("pade_order", default=1, low=1, high=PADE_ORDER_MAX)
    if order != int(order):
        raise f.error("pade_order", f"expected a whole number 1 <= pade_order <= {PADE_ORDER_MAX}, got {order:g}")
    return LoopElements(actuators=tuple(actuators), washouts=tuple(washouts), sensor_lags=tuple(lags),
                        delay_s=delay, pade_order=int(order))


def _actuator(a, surface):
    second = a.has("natural_frequency_radps") or a.has("damping_ratio")
    if second and a.has("bandwidth_radps"):
        raise a.error("bandwidth_radps", "expected either bandwidth_radps (first order) or "
                                         "natural_frequency_radps + damping_ratio (second order), got both")
    if second:
        wn = a.number("natural_frequency_radps", low=0.0, low_inclusive=False, high=BANDWIDTH_MAX_RADPS,
                      unit="rad/s")
        zeta = a.number("damping_ratio", low=0.0, low_inclusive=False, high=DAMPING_MAX)
        wa = None
    else:
        wa = a.number("bandwidth_radps", low=0.0, low_inclusive=False, high=BANDWIDTH_MAX_RADPS, unit="rad/s")
        wn = zeta = None
    pos = a.number("position_limit_deg", default=None, low=0.0, low_inclusive=False,
                   high=POSITION_LIMIT_MAX_DEG, unit="deg")
    rate = a.number("rate_limit_degps", default=None, low=0.0, low_inclusive=False,
                    high=RATE_LIMIT_MAX_DEGPS, unit="deg/s")
    return Actuator(surface, bandwidth_radps=wa, natural_frequency_radps=wn, damping_ratio=zeta,
                    position_limit_rad=None if pos is None else math.radians(pos),
                    rate_limit_radps=None if rate is None else math.radians(rate))


def _deg(x):
    return None if x is None else round(math.degrees(x), 9)


def loop_record(elements):
    """The loop elements in the problem file's names and units (JSON-ready).

    Parsing this back with :func:`parse_loop` gives the same elements.
    """
    actuators = {}
    for a in elements.actuators:
        rec = ({"bandwidth_radps": a.bandwidth_radps} if a.natural_frequency_radps is None else
               {"natural_frequency_radps": a.natural_frequency_radps, "damping_ratio": a.damping_ratio})
        if a.position_limit_rad is not None:
            rec["position_limit_deg"] = _deg(a.position_limit_rad)
        if a.rate_limit_radps is not None:
            rec["rate_limit_degps"] = _deg(a.rate_limit_radps)
        actuators[a.surface] = rec
    loops = {signal: loop for loop, signal in WASHOUT_SIGNALS.items()}
    return {
        "actuators": actuators,
        "washout": {loops.get(w.signal, w.signal): {"time_constant_s": w.time_constant_s} for w in elements.washouts},
        "sensors": {s.signal: {"lag_s": s.lag_s} for s in elements.sensor_lags},
        "delay_s": float(elements.delay_s),
        "pade_order": int(elements.pade_order),
    }
