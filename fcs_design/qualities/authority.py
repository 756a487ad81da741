"""Manoeuvres that test authority: full stick and full pedal, flown with the actuators' limits.

The shipped manoeuvres (:data:`fcs_design.qualities.time_response.MANOEUVRES`) are small
(2-3 deg); these ask for everything the pilot has:

* ``full_stick_roll``: a full lateral-stick step, held 6 s (the 90 deg and the 360 deg
  roll of MIL-F-8785C 3.3.4 are both read from it: the time to bank 30, 50, 90 and
  360 deg from wings level);
* ``full_stick_pull``: a full aft-stick step, held 3 s;
* ``pedal_step``: a full pedal step, held 3 s.

Each is flown from the trimmed condition (the models are perturbations about trim) by
:func:`fcs_design.qualities.time_response.simulate_many` with every actuator's position
and rate limit, open loop (gains zero, the same actuators) beside the closed loop. The
pilot's input enters where the loop's input matrix takes the surface commands
(:meth:`fcs_design.laws.closed_loop.Interconnection.input_matrix`): today the surface is
commanded ``pilot + K·signal``.

"Full stick" is mapped to a surface command by one function, :func:`pilot_command_rad`:
the full deflection the problem's ``pilot:`` section declares for the axis, else the
surface's position limit from the loop's actuator, else :data:`DEFAULT_FULL_DEFLECTION_RAD`
(20 deg, stated: the deflection the issue's review used), times the axis's command gain
(:mod:`fcs_design.laws.command`; 1 without a command path). The manoeuvres are flown as the
pilot's input (full stick at a command gain of 1), each closed loop multiplying it by its
condition's command gain (``command_gains``); the open loop flies it on the bare surface.

Sign: a positive aileron step rolls the seed right (positive p); negative elevator is
nose up in the seed's tables, so the pull is a negative elevator step; the times to bank
read |φ|, so a surface of the other sign convention is timed the same way.

Examples
--------
>>> import numpy as np
>>> from fcs_design.laws.closed_loop import Actuator, LoopElements
>>> round(math.degrees(pilot_command_rad("aileron", LoopElements())), 6)
20.0
>>> act = Actuator("aileron", 20.0, position_limit_rad=math.radians(15.0))
>>> round(math.degrees(pilot_command_rad("aileron", LoopElements(actuators=(act,)))), 6)
15.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DEFAULT_FULL_DEFLECTION_RAD", "BANK_ANGLES_DEG", "AuthorityManoeuvre", "AUTHORITY_MANOEUVRES",
           "pilot_command_rad", "manoeuvres_for", "condition_authority", "time_to_bank_s", "time_on_limit_s",
           "authority_record"]

DEFAULT_FULL_DEFLECTION_RAD = math.radians(20.0)
BANK_ANGLES_DEG = (30.0, 50.0, 90.0, 360.0)


@dataclass(frozen=True)
class AuthorityManoeuvre:
    """A full-authority input: ``sign`` × full stick on ``surface`` for ``end_s``."""

    name: str
    axis: str
    surface: str
    sign: float
    end_s: float


AUTHORITY_MANOEUVRES = (
    AuthorityManoeuvre("full_stick_roll", "lateral", "aileron", +1.0, 6.0),
    AuthorityManoeuvre("full_stick_pull", "longitudinal", "elevator", -1.0, 3.0),
    AuthorityManoeuvre("pedal_step", "lateral", "rudder", +1.0, 3.0),
)


def pilot_command_rad(surface, elements, stick_fraction=1.0, pilot=None, command_gain=1.0):
    """The surface command [rad] of ``stick_fraction`` of full stick (or pedal) on ``surface``.

    Full stick is the ``pilot`` side's full deflection for that surface
    (:class:`fcs_design.laws.command.PilotSide`), else the surface's position limit (its
    actuator's), else :data:`DEFAULT_FULL_DEFLECTION_RAD`; the command path multiplies it
    by ``command_gain``. This is the one place where the pilot's input becomes a surface command.

    >>> from fcs_design.laws.command import PilotAxis, PilotSide
    >>> side = PilotSide((PilotAxis("roll", "aileron", math.radians(10.0), None),))
    >>> round(math.degrees(pilot_command_rad("aileron", None, pilot=side, command_gain=1.5)), 6)
    15.0
    """
    axis = None if pilot is None else pilot.of(surface)
    full = None if axis is None else axis.full_deflection_rad
    if full is None:
        actuator = None if elements is None else elements.actuator(surface)
        full = actuator.position_limit_rad if actuator is not None and actuator.position_limit_rad else None
    return float(stick_fraction) * float(command_gain) * (DEFAULT_FULL_DEFLECTION_RAD if full is None else float(full))


def manoeuvres_for(elements, manoeuvres=AUTHORITY_MANOEUVRES, pilot=None):
    """The authority manoeuvres as time-response steps of full-stick amplitude (at a command gain of 1)."""
    from fcs_design.qualities.time_response import Manoeuvre

    return tuple(Manoeuvre(m.name, m.axis, m.surface, "step",
                           m.sign * pilot_command_rad(m.surface, elements, pilot=pilot), 0.0, m.end_s)
                 for m in manoeuvres)


def condition_authority(analysis, gains_by_condition, elements, manoeuvres=AUTHORITY_MANOEUVRES, method="composed",
                        command_gains=None, pilot=None, per_row=None, prefilters=None):
    """Every authority manoeuvre flown open and closed loop: as :func:`~fcs_design.qualities.time_response.condition_responses`.

    ``command_gains``: condition -> {surface: K_c}, the closed loops' command paths;
    ``pilot``: the problem's pilot side (full deflection per axis); ``prefilters``: condition ->
    {surface: (T_lead, T_lag)}, the closed loops' stick prefilters (the full pull flies through
    the pitch one). Only the first few
    conditions' histories are kept: each condition's results.json record is made as it is
    flown (``"records"``), or ``per_row(response, k)`` instead."""
    from fcs_design.qualities.time_response import condition_responses

    # each condition's record is made as its block is flown: only the first few histories are kept
    flown = condition_responses(analysis, gains_by_condition, elements, manoeuvres_for(elements, manoeuvres, pilot),
                                method, command_gains, per_row=per_row or _flown_record, prefilters=prefilters)
    if command_gains:
        for name in flown:
            flown[name]["command_gains"] = command_gains
    return flown


def time_to_bank_s(time_s, phi_rad, bank_deg):
    """First time |φ| reaches ``bank_deg`` (linear between samples), or None within the response."""
    phi = np.abs(np.asarray(phi_rad, dtype=float))
    target = math.radians(bank_deg)
    hit = np.flatnonzero(phi >= target)
    if hit.size == 0 or not np.all(np.isfinite(phi[:hit[0] + 1])):
        return None
    k = int(hit[0])
    if k == 0:
        return float(time_s[0])
    t0, t1, p0, p1 = time_s[k - 1], time_s[k], phi[k - 1], phi[k]
    return float(t0 + (t1 - t0) * (target - p0) / (p1 - p0))


def time_on_limit_s(time_s, values, limit, slack=1e-6, dt=None):
    """How long |values| sits on ``limit`` (within ``slack`` of it) [s]; 0 without a limit.
    ``dt``: ``numpy.diff(time_s)`` where the caller has it (one per manoeuvre, not per record)."""
    if limit is None or values is None or not math.isfinite(limit):
        return 0.0
    on = np.abs(np.asarray(values, dtype=float)) >= limit * (1.0 - slack)
    dt = np.diff(time_s) if dt is None else dt
    return float(np.sum(dt[on[:-1]]))


def _round(x, n=6):
    x = float(x)
    return round(x, n) if math.isfinite(x) else None


def _flown_record(flown, k):
    """Row k's record of a flown response; the comparisons and peaks of every row are made once per
    response (condition_responses asks for its rows one after the other), the same numbers as row by row."""
    block = _block_arrays(flown)
    rec = block.record(k)
    if k == block.rows - 1:        # the block's last row: its histories are not kept past it
        _LAST_BLOCK[0] = None
    return rec


_LAST_BLOCK = [None]


def _block_arrays(flown):
    last = _LAST_BLOCK[0]
    if last is None or last.flown is not flown:
        last = _LAST_BLOCK[0] = _BlockArrays(flown)
    return last


_PEAKED = (("p", "degps"), ("q", "degps"), ("r", "degps"), ("beta", "deg"), ("alpha", "deg"))


class _BlockArrays:
    """What :func:`_flown_record` reads of every row of one response, computed over all rows at once."""

    def __init__(self, flown):
        self.flown = flown
        self.rows = next(iter(flown.surfaces.values())).rows if flown.surfaces else -1
        t = self.t = flown.time_s
        self.dt = np.diff(t)
        self.on = {}
        for s, h in flown.surfaces.items():      # time_on_limit_s's masks, every row at once
            rate = h.rate_radps
            self.on[s] = (_on_limit(h.deflection_rad, h.position_limit_rad, 1e-9), _on_limit(rate, h.rate_limit_radps, 1e-6))
        states = flown.states
        self.bank = None
        if "phi" in states:
            phi = np.abs(np.asarray(states["phi"], dtype=float))
            self.phi, self.finite = phi, np.isfinite(phi)
            self.bank = {}
            for b in BANK_ANGLES_DEG:           # time_to_bank_s's first sample at or beyond the bank
                reached = phi >= math.radians(b)
                self.bank[b] = (reached.any(axis=1), np.argmax(reached, axis=1))
        self.peaks = {name: (np.max(np.abs(states[name]), axis=1), states[name][:, -1])
                      for name, _ in _PEAKED if name in states}

    def _time_on(self, on, k):
        return 0.0 if on is None else float(np.sum(self.dt[on[k, :-1]]))

    def _bank_time(self, k, b):
        any_, first = self.bank[b]
        if not any_[k]:
            return None
        j = int(first[k])
        if not np.all(self.finite[k, :j + 1]):
            return None
        if j == 0:
            return float(self.t[0])
        t, phi, target = self.t, self.phi[k], math.radians(b)
        t0, t1, p0, p1 = t[j - 1], t[j], phi[j - 1], phi[j]
        return float(t0 + (t1 - t0) * (target - p0) / (p1 - p0))

    def record(self, k):
        flown = self.flown
        surfaces = {}
        for s, h in flown.surfaces.items():
            rate = None if h.rate_radps is None else h.rate_radps[k]
            on_pos, on_rate = self.on[s]
            surfaces[s] = {
                "peak_deg": _round(math.degrees(h.peak_rad[k])),
                "peak_rate_degps": None if rate is None else _round(math.degrees(h.peak_rate_radps[k])),
                "position_limit_deg": None if h.position_limit_rad is None else _round(math.degrees(h.position_limit_rad)),
                "rate_limit_degps": None if h.rate_limit_radps is None else _round(math.degrees(h.rate_limit_radps)),
                "time_on_position_limit_s": _round(self._time_on(on_pos, k)),
                "time_on_rate_limit_s": _round(self._time_on(on_rate, k))}
        rec = {"surfaces": surfaces}
        if self.bank is not None:
            rec["time_to_bank_s"] = {f"{b:g}": (None if (v := self._bank_time(k, b)) is None else round(v, 6))
                                     for b in BANK_ANGLES_DEG}
        for name, unit in _PEAKED:
            if name in self.peaks:
                peak, final = self.peaks[name]
                rec[f"peak_{name}_{unit}"] = _round(math.degrees(peak[k]))
                rec[f"final_{name}_{unit}"] = _round(math.degrees(final[k]))
        return rec


def _on_limit(values, limit, slack):
    """:func:`time_on_limit_s`'s mask of every row (None: no limit, 0 s on it)."""
    if limit is None or values is None or not math.isfinite(limit):
        return None
    return np.abs(np.asarray(values, dtype=float)) >= limit * (1.0 - slack)


def _command_path(command_gains, condition, m):
    """The closed loop's command gain and the surface command of full stick (only with a command path)."""
    if not command_gains:
        return {}
    k = float(command_gains.get(condition, {}).get(m.surface, 1.0))
    return {"command_gain": _round(k), "surface_command_deg": _round(math.degrees(k * m.amplitude_rad))}


def authority_record(authority, condition):
    """{manoeuvre: {command_deg, open_loop, closed_loop}} of one condition for results.json."""
    from fcs_design.qualities.time_response import row_of

    rec = {}
    for name, flown in (authority or {}).items():
        k = row_of(flown, condition)
        if k is None:
            continue
        closed = flown["closed_loop"]
        m = closed.manoeuvre
        made = flown.get("records")
        rec[name] = {"surface": m.surface, "command_deg": _round(math.degrees(m.amplitude_rad)),
                     "duration_s": m.end_s,
                     **_command_path(flown.get("command_gains"), condition, m),
                     "open_loop": made["open_loop"][k] if made else _flown_record(flown["open_loop"], k),
                     "closed_loop": made["closed_loop"][k] if made else _flown_record(closed, k)}
    return rec


def full_stick_roll_on_plants(laterals, gains, elements, bank_deg, command_gain=1.0, pilot=None):
    """The closed loop's time to bank ``bank_deg`` [s] with full stick on each lateral model (None: not reached).

    The ``full_stick_roll`` of :data:`AUTHORITY_MANOEUVRES` with ``gains`` closed on every model
    of ``laterals`` (one condition's perturbed plants, one state layout), flown as one batch with
    the actuators' limits: what the roll-performance criterion times at the condition itself,
    on each plant, through the condition's ``command_gain`` (full stick from ``pilot``, the
    problem's pilot side). Returns ``(manoeuvre, times)``.
    """
    from fcs_design.laws.closed_loop import build
    from fcs_design.laws.registry import LAWS
    from fcs_design.qualities.time_response import simulate_many

    [roll] = manoeuvres_for(elements, tuple(m for m in AUTHORITY_MANOEUVRES if m.name == "full_stick_roll"), pilot)
    names = tuple(g for g in LAWS if g in gains and LAWS[g].axis == "lateral")
    loops = [build(lat, names, elements) for lat in laterals]
    with np.errstate(over="ignore", invalid="ignore"):
        [flown] = simulate_many(loops, [gains] * len(loops), (roll,), elements,
                                pilot_gains=None if command_gain == 1.0 else [{roll.surface: command_gain}] * len(loops))
    phi = flown.states["phi"]
    return roll, [time_to_bank_s(flown.time_s, phi[k], bank_deg) for k in range(len(loops))]
