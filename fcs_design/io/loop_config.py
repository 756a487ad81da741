"""The ``loop:`` section of a problem file: actuators, washouts, sensor lags, delay, filters.

::

    loop:
      actuators:                 # first order wa/(s + wa) unless natural_frequency_radps + damping_ratio
        elevator: {bandwidth_radps: 20.0, position_limit_deg: 25.0, rate_limit_degps: 60.0}
        rudder:   {natural_frequency_radps: 40.0, damping_ratio: 0.7}
      washout: {yaw: {time_constant_s: 1.0}}    # s/(s + 1/tau) on the yaw-rate feedback r
      sensors: {q: {lag_s: 0.01}}               # 1/(lag s + 1) on a measured signal
      delay_s: 0.0                              # transport delay of every command
      pade_order: 1                             # its Pade order in the linear design model (see LoopElements)
      filters:                                  # any measurement element of the registry, in path order,
        - {kind: notch, law: K_q, frequency_radps: 60.0, depth_db: 20.0, damping_ratio: 0.5}   # on one law
        - {kind: lead_lag, signal: r, lead_s: 0.2, lag_s: 0.05}                               # on a signal

A law's path is its signal's sensor lag, its washout, then the filters that apply to it
(``law:`` that law, or ``signal:`` the signal it feeds back) in the order listed. Kinds
(:data:`~fcs_design.laws.elements.ELEMENT_KINDS`): ``lag`` (lag_s), ``washout``
(time_constant_s), ``lead_lag`` (lead_s, lag_s), ``notch`` (frequency_radps, depth_db,
damping_ratio), ``integrator`` (none), and any kind registered by the user.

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

from fcs_design.fields import Fields
from fcs_design.laws.closed_loop import LoopElements, SensorLag, Washout
from fcs_design.laws.elements import ELEMENT_KINDS, FirstOrderActuator, SecondOrderActuator, filter_kinds
# Bounds (each kind's module holds its own): wide enough for any real actuator or
# filter, tight enough that a unit slip (Hz for rad/s, ms for s) or a typo is refused.
from fcs_design.laws.elements.actuator import BANDWIDTH_MAX_RADPS, POSITION_LIMIT_MAX_DEG, RATE_LIMIT_MAX_DEGPS
from fcs_design.laws.elements.lag import LAG_MAX_S
from fcs_design.laws.elements.pade import DELAY_MAX_S, PADE_ORDER_MAX
from fcs_design.laws.elements.second_order_actuator import DAMPING_MAX
from fcs_design.laws.elements.washout import TIME_CONSTANT_MAX_S
from fcs_design.laws.registry import LAWS, LOOPS

__all__ = ["LOOP_KEYS", "WASHOUT_SIGNALS", "parse_loop", "loop_record", "filter_lines"]

LOOP_KEYS = ("actuators", "washout", "sensors", "delay_s", "pade_order", "filters")
_ACTUATOR_KEYS = ("bandwidth_radps", "natural_frequency_radps", "damping_ratio", "position_limit_deg",
                  "rate_limit_degps")
# the loop named in the file -> the rate its washout acts on
WASHOUT_SIGNALS = {"yaw": "r", "roll": "p", "pitch": "q"}
_SIGNALS = tuple(dict.fromkeys(law.signal for law in LAWS.values()))
_SURFACES = tuple(surface for _, surface in LOOPS.values())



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
                washouts.append(Washout.parse(block.mapping(loop, ("time_constant_s",)), signal, None))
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
    filters = _filters(f) if f.has("filters") else ()
    return LoopElements(actuators=tuple(actuators), washouts=tuple(washouts), sensor_lags=tuple(lags),
                        delay_s=delay, pade_order=int(order), filters=filters)


def _actuator(a, surface):
    """The actuator kind the keys name: each kind's class reads its own keys."""
    second = a.has("natural_frequency_radps") or a.has("damping_ratio")
    if second and a.has("bandwidth_radps"):
        raise a.error("bandwidth_radps", "expected either bandwidth_radps (first order) or "
                                         "natural_frequency_radps + damping_ratio (second order), got both")
    return (SecondOrderActuator if second else FirstOrderActuator).parse(a, surface)


def _filters(f):
    """The ``filters`` list: each entry a registered measurement kind on one signal or one law."""
    kinds = filter_kinds()
    out = []
    for where, item in f.items("filters"):
        probe = Fields(item, f.file, where, tuple(item) if isinstance(item, dict) else ())
        kind = probe.string("kind", choices=kinds)
        cls = ELEMENT_KINDS[kind]
        entry = Fields(item, f.file, where, ("kind", "law", "signal") + tuple(cls.parameters))
        if entry.has("law") == entry.has("signal"):
            raise entry.error("law", f"expected exactly one of law (one of {', '.join(LAWS)}) or signal "
                                     f"(one of {', '.join(_SIGNALS)}), got {'both' if entry.has('law') else 'neither'}")
        if entry.has("law"):
            law = entry.string("law", choices=tuple(LAWS))
            signal = LAWS[law].signal
        else:
            law, signal = None, entry.string("signal", choices=_SIGNALS)
        out.append(cls.parse(entry, signal, law))
    return tuple(out)


def loop_record(elements):
    """The loop elements in the problem file's names and units (JSON-ready).

    Parsing this back with :func:`parse_loop` gives the same elements.
    """
    actuators = {a.surface: a.record() for a in elements.actuators}
    loops = {signal: loop for loop, signal in WASHOUT_SIGNALS.items()}
    filters = {"filters": [f.record() for f in elements.filters]} if elements.filters else {}
    return {
        "actuators": actuators,
        "washout": {loops.get(w.signal, w.signal): {"time_constant_s": w.time_constant_s} for w in elements.washouts},
        "sensors": {s.signal: {"lag_s": s.lag_s} for s in elements.sensor_lags},
        "delay_s": float(elements.delay_s),
        "pade_order": int(elements.pade_order),
        **filters,        # only when there are some: the records of older loops stay as they were
        # a design's dynamic compensators (LQG/LTR), only when there are some
        **({"compensators": [c.record() for c in elements.compensators]} if getattr(elements, "compensators", ())
           else {}),
    }


def filter_lines(record):
    """Each ``filters`` entry of a loop record (results.json, gains.json) described by its own kind.

    >>> filter_lines({"filters": [{"kind": "notch", "law": "K_q", "frequency_radps": 60.0, "depth_db": 20.0,
    ...                            "damping_ratio": 0.5}]})
    ['K_q notch at 60 rad/s, 20 dB deep, width ζ 0.5']
    """
    if not record or not record.get("filters"):
        return []
    f = Fields({"filters": record["filters"]}, "loop record", "loop", ("filters",))
    return [element.describe() for element in _filters(f)]
