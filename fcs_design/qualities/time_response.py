"""Time responses of the augmented loops with the actuators' position and rate limits.

The loop is the linear interconnection of :mod:`fcs_design.laws.closed_loop`
(airframe, delay, actuators, sensor lags, washouts, laws), but each actuator's
deflection is limited as the hardware limits it, not as a linear model would:

* rate: a first-order actuator's deflection rate ωa (u − δ) is clipped to ± the rate
  limit; a second-order actuator's rate state is held within it;
* position: at a stop the deflection stays put while the demand pushes outward.

Integrated by fixed-step fourth-order Runge-Kutta (the limits make the right-hand side
non-smooth, where adaptive steppers creep), every condition of a problem at once, the
open loop (gains zero, the same actuators) beside the closed loop. A step in which no
stage of a row comes near a limit is linear, so such steps are taken as precomposed
matrices, 8 at a time; the others stage by stage (``method="composed"``, the default,
equal to the stage-by-stage ``method="plain"`` to round-off: tested).

The manoeuvres (:data:`MANOEUVRES`) are surface commands in the aircraft tables' sign
convention: a pitch-stick step and a 1 s pulse on the elevator, an aileron step, a
rudder doublet, and a coordinated turn entry (an aileron pulse that banks the aircraft,
then 30 s of the turn), which shows whether the yaw damper opposes the turn's steady
yaw rate (it does without a washout) or leaves it alone (with one).

Examples
--------
>>> import numpy as np
>>> from fcs_design.laws.closed_loop import Actuator, LoopElements, build
>>> from fcs_design.plant.linear_model import LinearModel
>>> m = LinearModel("longitudinal", ("q",), ("elevator",), np.array([[-1.0]]), np.array([[-10.0]]))
>>> act = Actuator("elevator", 20.0, position_limit_rad=0.1, rate_limit_radps=0.5)
>>> loop = build(m, ("K_q",), LoopElements(actuators=(act,)))
>>> big = Manoeuvre("step", "longitudinal", "elevator", "step", 1.0, 0.0, 1.0)   # 1 rad demanded
>>> r = simulate([loop], [{"K_q": 0.0}], big, LoopElements(actuators=(act,)))
>>> round(float(r.surfaces["elevator"].peak_rad[0]), 6), round(float(r.surfaces["elevator"].peak_rate_radps[0]), 6)
(0.1, 0.5)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from fcs_design.laws.registry import LAWS

__all__ = ["simulate_many", "Manoeuvre", "MANOEUVRES", "SurfaceHistory", "Response", "simulate", "condition_responses",
           "saturation_lines", "HELD_FRACTION", "KEPT_HISTORIES", "BLOCK_CONDITIONS", "row_of"]

# A closed-loop surface held on a limit for more than this share of a manoeuvre's samples (or
# still on its position limit at the end) does not fly the manoeuvre: the loop is open there,
# whatever the linear margins say (a limit too small to move the surface is held all the time).
HELD_FRACTION = 0.5


@dataclass(frozen=True)
class Manoeuvre:
    """A pilot's surface command: ``step``, ``pulse`` (width ``duration_s``) or ``doublet``."""

    name: str
    axis: str
    surface: str
    kind: str
    amplitude_rad: float
    duration_s: float
    end_s: float

    def command(self, t):
        a, d = self.amplitude_rad, self.duration_s
        if self.kind == "step":
            return a if t >= 0.0 else 0.0
        if self.kind == "pulse":
            return a if 0.0 <= t < d else 0.0
        if self.kind == "doublet":
            return a if 0.0 <= t < d else (-a if d <= t < 2.0 * d else 0.0)
        raise ValueError(f"unknown manoeuvre kind {self.kind!r}")


# Amplitudes: small-perturbation sized (the models are linear about trim), well inside
# the surface limits; negative elevator is nose up in the seed's convention.
MANOEUVRES = (
    Manoeuvre("pitch_step", "longitudinal", "elevator", "step", math.radians(-2.0), 0.0, 10.0),
    Manoeuvre("pitch_pulse", "longitudinal", "elevator", "pulse", math.radians(-2.0), 1.0, 10.0),
    Manoeuvre("aileron_step", "lateral", "aileron", "step", math.radians(2.0), 0.0, 5.0),
    Manoeuvre("rudder_doublet", "lateral", "rudder", "doublet", math.radians(3.0), 1.0, 10.0),
    Manoeuvre("turn_entry", "lateral", "aileron", "pulse", math.radians(2.0), 2.0, 30.0),
)

_DT_MAX_S = 0.02
_STEP_TIMES_POLE = 0.4      # RK4 step: at most 0.4 / |fastest root of the loops flown|
_DT_MIN_S = 2e-4            # a loop faster than 2000 rad/s is not flown finely (its numbers become None)


@dataclass(frozen=True)
class SurfaceHistory:
    """One surface's deflection over a response, for every condition (rows).

    ``deflection_rad`` and ``rate_radps`` have shape (conditions, samples); ``rate_radps``
    is None for a surface without an actuator.
    """

    surface: str
    deflection_rad: np.ndarray
    rate_radps: np.ndarray
    position_limit_rad: float | None
    rate_limit_radps: float | None
    # every row's peaks and shares on the limits (:func:`_surface_summary`) when the histories
    # above hold only some of the rows (:func:`condition_responses` keeps the first few)
    summary: dict = None

    @property
    def rows(self):
        """How many conditions were flown (the histories may hold fewer: see ``summary``)."""
        return self.deflection_rad.shape[0] if self.summary is None else self.summary["peak_rad"].shape[0]

    # cached: results.json reads one condition's entry at a time, and recomputing the
    # peaks of every condition for each one made writing 1000 conditions take a minute
    @cached_property
    def peak_rad(self):
        if self.summary is not None:
            return self.summary["peak_rad"]
        return np.max(np.abs(self.deflection_rad), axis=1)

    @cached_property
    def peak_rate_radps(self):
        """None without an actuator: an ideal surface follows a step at an unbounded rate."""
        if self.summary is not None:
            return self.summary["peak_rate_radps"]
        return None if self.rate_radps is None else np.max(np.abs(self.rate_radps), axis=1)

    @cached_property
    def position_limit_reached(self):
        if self.position_limit_rad is None:
            return np.zeros(self.rows, dtype=bool)
        return self.peak_rad >= self.position_limit_rad * (1.0 - 1e-9)

    @cached_property
    def rate_limit_reached(self):
        if self.rate_limit_radps is None or self.rate_radps is None:
            return np.zeros(self.rows, dtype=bool)
        return self.peak_rate_radps >= self.rate_limit_radps * (1.0 - 1e-6)

    def held(self):
        """(share of samples on the position limit, on the rate limit, on the position limit at the end) per row."""
        if self.summary is not None:
            return self.summary["held"]
        rows = self.deflection_rad.shape[0]
        on_pos = on_rate = np.zeros(self.deflection_rad.shape, dtype=bool)
        with np.errstate(invalid="ignore"):         # a diverged response's NaN is on no limit
            if self.position_limit_rad is not None:
                on_pos = np.abs(self.deflection_rad) >= self.position_limit_rad * (1.0 - 1e-9)
            if self.rate_limit_radps is not None and self.rate_radps is not None:
                on_rate = np.abs(self.rate_radps) >= self.rate_limit_radps * (1.0 - 1e-6)
        if not rows or not self.deflection_rad.shape[1]:
            return np.zeros(rows), np.zeros(rows), np.zeros(rows, dtype=bool)
        return on_pos.mean(axis=1), on_rate.mean(axis=1), on_pos[:, -1]

    @property
    def beyond_limits(self):
        """Any sample past a limit (round-off aside): the saturation failed."""
        over = np.zeros(self.rows, dtype=bool)
        if self.position_limit_rad is not None:
            over |= self.peak_rad > self.position_limit_rad * (1.0 + 1e-9)
        if self.rate_limit_radps is not None and self.rate_radps is not None:
            over |= self.peak_rate_radps > self.rate_limit_radps * (1.0 + 1e-6)
        return over


@dataclass(frozen=True)
class Response:
    """One manoeuvre flown by every condition's loop.

    ``states`` maps each airframe state to an array (conditions, samples); ``signals``
    each law's measured (filtered) signal, the same shape.
    """

    manoeuvre: Manoeuvre
    time_s: np.ndarray
    states: dict
    signals: dict
    surfaces: dict
    # every row's final states and signals and the laws' peak command per surface
    # (:func:`_response_summary`) when ``states`` and ``signals`` hold only some rows
    summary: dict = None

    def final_state(self, name):
        """(rows,) each condition's last sample of airframe state ``name``."""
        return self.summary["final_states"][name] if self.summary is not None else self.states[name][:, -1]

    def final_signal(self, gain):
        """(rows,) each condition's last sample of the signal law ``gain`` measures."""
        return self.summary["final_signals"][gain] if self.summary is not None else self.signals[gain][:, -1]


def _actuator_slots(loop, elements):
    """(surface, position index, rate index or None, position limit, rate limit) per actuator state."""
    from fcs_design.laws.elements import ActuatorElement

    # the loop says which states are an actuator's (its position first, then its rate if second order)
    placed = {slot.path[1]: slot for slot in loop.parts if isinstance(slot.element, ActuatorElement)}
    slots = []
    for surface in loop.surfaces:
        slot = placed.get(surface)
        if slot is None:
            continue
        i, j = slot.first, slot.first + 1 if slot.size > 1 else None
        a = elements.actuator(surface) if elements is not None else None
        slots.append((surface, i, j, None if a is None else a.position_limit_rad,
                      None if a is None else a.rate_limit_radps))
    return slots


class _Limits:
    """The actuators' limits as index arrays, so that each derivative applies them at once."""

    def __init__(self, slots):
        inf = math.inf
        first = [s for s in slots if s[2] is None]
        second = [s for s in slots if s[2] is not None]
        self.i1 = np.array([s[1] for s in first], dtype=int)
        self.p1 = np.array([inf if s[3] is None else s[3] for s in first])
        self.r1 = np.array([inf if s[4] is None else s[4] for s in first])
        self.i2 = np.array([s[1] for s in second], dtype=int)
        self.j2 = np.array([s[2] for s in second], dtype=int)
        self.p2 = np.array([inf if s[3] is None else s[3] for s in second])
        self.r2 = np.array([inf if s[4] is None else s[4] for s in second])
        self.positions = np.array([s[1] for s in slots], dtype=int)      # each slot's position state
        self.order = [(1, first.index(s)) if s[2] is None else (2, second.index(s)) for s in slots]

    def derivative(self, x, dx):
        """dx with every rate and position limit applied (in place)."""
        if self.i1.size:
            r = np.minimum(np.maximum(dx[:, self.i1], -self.r1), self.r1)
            d = x[:, self.i1]
            dx[:, self.i1] = np.where(((d >= self.p1) & (r > 0)) | ((d <= -self.p1) & (r < 0)), 0.0, r)
        if self.i2.size:
            v = x[:, self.j2]
            d = x[:, self.i2]
            r = np.minimum(np.maximum(v, -self.r2), self.r2)
            a = dx[:, self.j2]
            held = ((v >= self.r2) & (a > 0)) | ((v <= -self.r2) & (a < 0))          # rate at its limit
            stopped = ((d >= self.p2) & (a > 0)) | ((d <= -self.p2) & (a < 0))      # at a stop
            dx[:, self.j2] = np.where(held | stopped, 0.0, a)
            dx[:, self.i2] = np.where(((d >= self.p2) & (r > 0)) | ((d <= -self.p2) & (r < 0)), 0.0, r)
        return dx

    def clamp(self, x):
        if self.i1.size:
            x[:, self.i1] = np.minimum(np.maximum(x[:, self.i1], -self.p1), self.p1)
        if self.i2.size:
            x[:, self.i2] = np.minimum(np.maximum(x[:, self.i2], -self.p2), self.p2)
            x[:, self.j2] = np.minimum(np.maximum(x[:, self.j2], -self.r2), self.r2)
        return x


def simulate(loops, gains, manoeuvre, elements=None, dt_s=None, method="composed", pilot_gains=None,
             pilot_prefilters=None):
    """Fly ``manoeuvre`` with every loop (one per condition, all of one structure).

    Parameters
    ----------
    loops : sequence of fcs_design.laws.closed_loop.Interconnection
    gains : sequence of dict
        Gains per loop (zeros for the open loop).
    manoeuvre : Manoeuvre
    elements : fcs_design.laws.closed_loop.LoopElements, optional
        Where the actuators' limits come from (default: none, a linear response).
    dt_s : float, optional
        RK4 step (default: 0.02 s or 0.4/|fastest element pole|, the smaller; RK4 is then accurate to about 1e-5 per step).
    method : {"composed", "plain"}
        How the RK4 steps are taken (the same steps either way, see :func:`simulate_many`).
    pilot_gains : sequence of dict, optional
        Per loop, surface -> the command gain between the pilot's input and that surface
        (:mod:`fcs_design.laws.command`; default 1: the input is the surface command).
    pilot_prefilters : sequence of dict, optional
        Per loop, surface -> (T_lead, T_lag) [s]: the pilot's input through
        (T_lead s + 1)/(T_lag s + 1) before the command gain (default none).

    Returns
    -------
    Response
    """
    return simulate_many(loops, gains, (manoeuvre,), elements, dt_s, method, pilot_gains, pilot_prefilters)[0]


METHODS = ("composed", "plain")


def simulate_many(loops, gains, manoeuvres, elements=None, dt_s=None, method="composed", pilot_gains=None,
                  pilot_prefilters=None):
    """Fly several manoeuvres of one axis with every loop, in one integration.

    Each manoeuvre's rows are its own copy of the loops; the step is the one
    :func:`simulate` takes for these loops, and each response ends at its manoeuvre's
    own end, so the numbers are those of flying the manoeuvres one by one (tested).

    ``method`` chooses how the fixed-step RK4 is carried out, not what it computes:

    * ``"plain"``: stage by stage on every step, the limits applied in every stage's
      derivative (the reference);
    * ``"composed"`` (default): a step in which no stage comes near a limit is linear in
      the state and the command, so :data:`_BLOCK_STEPS` such steps are taken at once
      with precomposed matrices; every step where some stage of a row may reach a limit,
      or where its command switches, is taken stage by stage for that row. The two agree
      to round-off (tested on saturating and non-saturating loops).

    The manoeuvre is the pilot's input: it reaches its surface's command through that
    loop's command gain (``pilot_gains``, per loop {surface: K_c}, default 1), a column of
    its own beside the feedback, which the laws close inside A; where ``pilot_prefilters``
    (per loop {surface: (T_lead, T_lag)}) gives its surface a prefilter, first through it (one
    state appended to each row, :func:`_with_prefilters`; without prefilters nothing is appended).

    Returns
    -------
    list of Response
        One per manoeuvre, in order.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, not {method!r}")
    rk4, t, steps, slots = _setup(loops, gains, manoeuvres, elements, dt_s, pilot_gains, pilot_prefilters)
    n, n_steps = len(loops), max(steps)
    with np.errstate(over="ignore", invalid="ignore"):   # an unstable loop may diverge: its peaks become None
        if method == "plain":
            H, rates = _integrate_plain(rk4, n_steps)
        else:
            H, rates = _integrate_composed(rk4, n_steps)
        return [_response(m, t[:k + 1], H[i * n:(i + 1) * n, :, :k + 1], rates[i * n:(i + 1) * n, :, :k + 1],
                          loops, gains, slots, _pilot_gain(pilot_gains, m.surface, n),
                          _prefilter_rows(pilot_prefilters, m.surface, n))
                for i, (m, k) in enumerate(zip(manoeuvres, steps))]


def _pilot_gain(pilot_gains, surface, n):
    """(n,) command gains of ``surface``, one per loop (1 where none is given)."""
    if pilot_gains is None:
        return np.ones(n)
    return np.array([float((g or {}).get(surface, 1.0)) for g in pilot_gains])


def _prefilter_rows(pilot_prefilters, surface, n):
    """(n, 2) (T_lead, T_lag) of ``surface``'s prefilter per loop (NaN where none), or None without any."""
    if not pilot_prefilters or all((p or {}).get(surface) is None for p in pilot_prefilters):
        return None
    return np.array([(p or {}).get(surface) or (math.nan, math.nan) for p in pilot_prefilters], dtype=float)


def _with_prefilters(A, b, rows):
    """(A, b) of the rows with one state appended: the prefilter x_f' = (δ − x_f)/T_lag, the command
    T_lead/T_lag δ + (1 − T_lead/T_lag) x_f entering where the pilot's column did (as
    :func:`fcs_design.qualities.pilot_paths.with_prefilter`); rows without one (NaN) keep
    x_f = 0, decoupled, and their column as it was."""
    R, n = b.shape
    has = np.isfinite(rows[:, 1])
    lag = np.where(has, rows[:, 1], 1.0)
    ratio = np.where(has, rows[:, 0] / lag, 1.0)
    A2 = np.zeros((R, n + 1, n + 1))
    A2[:, :n, :n] = A
    A2[:, :n, n] = b * (1.0 - ratio)[:, None]
    A2[:, n, n] = -1.0 / lag
    b2 = np.concatenate([b * ratio[:, None], np.where(has, 1.0 / lag, 0.0)[:, None]], axis=1)
    return A2, b2


def _setup(loops, gains, manoeuvres, elements, dt_s, pilot_gains=None, pilot_prefilters=None):
    """(the RK4 step of every row, sample times, steps per manoeuvre, actuator slots)."""
    first, n, M = loops[0], len(loops), len(manoeuvres)
    A1 = np.stack([loop.matrix(g) for loop, g in zip(loops, gains)])
    filters = [_prefilter_rows(pilot_prefilters, m.surface, n) for m in manoeuvres]
    dt = dt_s or _step_s(A1)
    lags = [f[:, 1][np.isfinite(f[:, 1])] for f in filters if f is not None]
    if lags:        # the step also follows the fastest prefilter (its root −1/T_lag is in the rows flown)
        dt = min(dt, max(_DT_MIN_S, _STEP_TIMES_POLE * float(np.min(np.concatenate(lags)))))
    steps = [int(math.ceil(m.end_s / dt)) for m in manoeuvres]
    n_steps = max(steps)
    t = np.arange(n_steps + 1) * dt
    slots = _actuator_slots(first, elements)
    limits = _Limits(slots)
    # the pilot's input matrix: each row's command column times its loop's command gain
    b = np.concatenate([np.stack([loop.pilot_column(m.surface) for loop in loops])
                        * _pilot_gain(pilot_gains, m.surface, n)[:, None] for m in manoeuvres])
    A = np.tile(A1, (M, 1, 1))
    if any(f is not None for f in filters):
        nan = np.full((n, 2), math.nan)
        A, b = _with_prefilters(A, b, np.concatenate([nan if f is None else f for f in filters]))
    rk4 = _RK4(A, b, _Commands(manoeuvres, t, dt, n), dt, limits)
    return rk4, t, steps, slots


def _step_s(A1):
    """The RK4 step [s] for loops of closed-loop matrices A1 (rows, n, n)."""
    # the step follows the fastest root of any loop flown (a high gain on an ideal surface
    # makes the closed loop itself fast), never below _DT_MIN_S: work stays bounded
    fastest = max(float(np.max(np.abs(np.linalg.eigvals(A1)))), 1e-9)
    return max(_DT_MIN_S, min(_DT_MAX_S, _STEP_TIMES_POLE / fastest))


_BLOCK_STEPS = 8      # steps composed at once: fewer numpy calls per step, and the same for any number of rows
_SLACK = 1e-9         # a value within this fraction of a limit's bound counts as reaching it (round-off)


def _command_values(m, times):
    """``m.command`` at every time of an array (the same comparisons, so the same values)."""
    a, d = m.amplitude_rad, m.duration_s
    if m.kind == "step":
        return np.where(times >= 0.0, a, 0.0)
    if m.kind == "pulse":
        return np.where((times >= 0.0) & (times < d), a, 0.0)
    if m.kind == "doublet":
        return np.where((times >= 0.0) & (times < d), a, np.where((times >= d) & (times < 2.0 * d), -a, 0.0))
    raise ValueError(f"unknown manoeuvre kind {m.kind!r}")


class _Commands:
    """The pilot's commands at the times each RK4 step evaluates them, (steps, manoeuvres).

    ``at[0]`` at the step's start (the recorded derivative), ``at[1]`` just after it
    (the command switches at whole steps), ``at[2]`` at mid-step, ``at[4]`` just before
    the step's end; ``which`` gives each row's manoeuvre.
    """

    def __init__(self, manoeuvres, t, dt, per):
        tk = t[:-1] + 1e-12
        times = {0: t, 1: tk, 2: tk + 0.5 * dt, 4: t[1:] - 1e-12}
        self.at = {s: np.stack([_command_values(m, x) for m in manoeuvres], axis=1) for s, x in times.items()}
        self.which = np.repeat(np.arange(len(manoeuvres)), per)
        u0 = self.at[0][:-1]
        # a step is linear for a manoeuvre when all its stages see the command of its start
        self.steady = (u0 == self.at[1]) & (u0 == self.at[2]) & (u0 == self.at[4])

    def rows(self, stage, k, rows=None):
        """(rows, 1): the command of each row's manoeuvre at step k's ``stage``."""
        return self.at[stage][k][self.which if rows is None else self.which[rows]][:, None]


class _RK4:
    """One fixed RK4 step, stage by stage, with every limit applied in every stage's derivative."""

    def __init__(self, A, b, commands, dt, limits):
        self.A, self.b, self.u, self.dt, self.limits = A, b, commands, dt, limits
        self.AT = np.ascontiguousarray(np.transpose(A, (0, 2, 1)))

    def f(self, x, c, AT, b):
        return self.limits.derivative(x, np.matmul(x[:, None, :], AT)[:, 0, :] + b * c)

    def step(self, x, k, rows=None):
        """(limited derivative at step k's start, state after the step) of rows ``rows`` (default all)."""
        AT, b = (self.AT, self.b) if rows is None else (self.AT[rows], self.b[rows])
        u, dt = self.u, self.dt
        c0 = u.rows(0, k, rows)
        d = self.f(x, c0, AT, b)
        c1 = u.rows(1, k, rows)
        k1 = d if np.array_equal(c1, c0) else self.f(x, c1, AT, b)
        c2 = u.rows(2, k, rows)
        k2 = self.f(x + 0.5 * dt * k1, c2, AT, b)
        k3 = self.f(x + 0.5 * dt * k2, c2, AT, b)
        k4 = self.f(x + dt * k3, u.rows(4, k, rows), AT, b)
        return d, self.limits.clamp(x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4))

    def derivative(self, x, k):
        return self.f(x, self.u.rows(0, k), self.AT, self.b)


def _integrate_plain(rk4, n_steps):
    """Every step stage by stage: the history (rows, states, samples) and the actuators' rates (rows, actuators, samples)."""
    x = np.zeros(rk4.b.shape)
    X = np.empty((n_steps + 1,) + x.shape)
    D = np.empty_like(X)
    for k in range(n_steps):
        X[k] = x
        D[k], x = rk4.step(x, k)
    X[n_steps], D[n_steps] = x, rk4.derivative(x, n_steps)
    return (np.ascontiguousarray(X.transpose(1, 2, 0)),
            np.ascontiguousarray(D[:, :, rk4.limits.positions].transpose(1, 2, 0)))


class _Composer:
    """RK4 steps free of limits as matrices on (state, command), and the values that show a limit near.

    With constant command c and no limit acting, an RK4 step of dx/dt = A x + b c is
    x' = P x + q c, and every stage's state and derivative is a linear map of (x, c)
    too. Only what can make a limit act is watched, each against a bound that keeps
    every stage of the step clear of it (s1 = x, s2 = x + h/2 k1, s3 = x + h/2 k2,
    s4 = x + h k3, with k the stage derivatives):

    * first-order actuator with a rate limit r: its four stage rates within r, and its
      position, at the step's start, more than h r short of the stop (no stage moves
      it farther than h r); without a rate limit, its position in every stage short of
      the stop;
    * second-order actuator with a rate limit r: its rate state at the start and in the
      three later stages within r, its position h r short of the stop; without one,
      its position in every stage short of the stop.

    The states are watched at the end of each step as well (the next step's start, and
    the clamp). A row whose watched values stay clear through a step takes exactly the
    plain step, round-off aside: every stage derivative is then the linear one, and the
    clamp is idle.
    """

    def __init__(self, rk4):
        A, b, h, lim = rk4.A, rk4.b, rk4.dt, rk4.limits
        R, n = b.shape
        E = np.eye(n, n + 1)
        Bu = np.zeros((R, n, n + 1))
        Bu[:, :, n] = b
        K1 = np.matmul(A, E) + Bu
        S2 = E + 0.5 * h * K1
        K2 = np.matmul(A, S2) + Bu
        S3 = E + 0.5 * h * K2
        K3 = np.matmul(A, S3) + Bu
        S4 = E + h * K3
        K4 = np.matmul(A, S4) + Bu
        Xn = E + h / 6.0 * (K1 + 2.0 * K2 + 2.0 * K3 + K4)
        checks, bound, state_bound, rate_row = [], [], np.full(n, np.inf), {}

        def watch(maps, i, limit):
            checks.extend(M[:, i] for M in maps)
            bound.extend([limit] * len(maps))

        for i, p, r in zip(lim.i1, lim.p1, lim.r1):
            rate_row[int(i)] = n + len(checks)            # its first stage's rate is the rate recorded
            if math.isfinite(r):
                watch((K1, K2, K3, K4), i, r)
                state_bound[i] = _clear_of_stop(p, r, h)
            else:
                watch((K1,), i, math.inf)
                if math.isfinite(p):
                    watch((S2, S3, S4), i, p)
                    state_bound[i] = p
        for i, j, p, r in zip(lim.i2, lim.j2, lim.p2, lim.r2):
            if math.isfinite(r):
                watch((S2, S3, S4), j, r)
                state_bound[j] = r
                state_bound[i] = _clear_of_stop(p, r, h)
            elif math.isfinite(p):
                watch((S2, S3, S4), i, p)
                state_bound[i] = p
        self.n, self.R, self.rk4 = n, R, rk4
        self.T = np.concatenate([Xn] + [c[:, None, :] for c in checks], axis=1)   # (R, n + checks, n + 1)
        self.P = np.zeros((R, n + 1, n + 1))              # (x, c) -> (x', c)
        self.P[:, :n] = Xn
        self.P[:, n, n] = 1.0
        bounds = np.concatenate([state_bound, np.array(bound, dtype=float)]) * (1.0 - _SLACK)
        self.watch = np.flatnonzero(np.isfinite(bounds))
        self.bound = bounds[self.watch]
        self.watch_x = np.flatnonzero(np.isfinite(state_bound))
        self.bound_x = bounds[self.watch_x]
        # where each actuator's recorded rate is, in slot order: its first stage's rate
        # (a first-order actuator), or its rate state (a second-order one)
        self.rate_source = [(True, rate_row[int(lim.i1[i])]) if order == 1 else (False, int(lim.j2[i]))
                            for order, i in lim.order]
        self._full = None
        self.replayed = 0         # row-steps taken stage by stage

    def operator(self, m):
        """(R, (n + checks) m, n + 1): each output of steps 1..m from (state, command) at the block's start.

        Ordered output by output, then step, so that each output's m steps are contiguous
        (the layout of the history).
        """
        if self._full is None:
            maps = [self.T]
            for _ in range(1, _BLOCK_STEPS):
                maps.append(np.matmul(maps[-1], self.P))
            self._full = np.ascontiguousarray(np.stack(maps, axis=2))      # (R, n + checks, steps, n + 1)
            self._whole = self._full.reshape(self.R, -1, self.n + 1)
        if m == _BLOCK_STEPS:
            return self._whole
        return self._full[:, :, :m].reshape(self.R, -1, self.n + 1)

    def block(self, x, k, m, W):
        """States after steps k..k+m-1 (R, n, m) and the rates at their starts (R, actuators, m)."""
        n, R, u = self.n, self.R, self.rk4.u
        z = np.empty((R, n + 1, 1))
        z[:, :n, 0] = x
        z[:, n] = u.rows(0, k)
        y = np.matmul(W, z).reshape(R, -1, m)
        rates = np.empty((R, len(self.rate_source), m))
        start = None
        for s, (stage_rate, col) in enumerate(self.rate_source):
            if stage_rate:            # a first-order actuator: its first stage's rate
                rates[:, s] = y[:, col]
                continue
            if start is None:         # a second-order one: its rate state at each step's start
                start = np.concatenate([x[:, :, None], y[:, :n, :-1]], axis=2)
            rates[:, s] = start[:, col]
        near = (np.abs(y[:, self.watch]) > self.bound[:, None]).any(axis=1)              # (R, m)
        near[:, 0] |= (np.abs(x[:, self.watch_x]) > self.bound_x).any(axis=1)
        near |= self._switching(k, m)
        rows = np.flatnonzero(near.any(axis=1))
        states = y[:, :n]
        if rows.size:
            self._replay(x, states, rates, rows, np.argmax(near[rows], axis=1), k, m)
        return states, rates

    def _switching(self, k, m):
        """(R, m): the first step of the block at which a row's command is no longer the block's."""
        u = self.rk4.u
        c = u.at[0][k]
        changed = ~u.steady[k:k + m] | (u.at[0][k:k + m] != c)                             # (m, manoeuvres)
        first = np.where(changed.any(axis=0), np.argmax(changed, axis=0), m)
        out = np.zeros((self.R, m), dtype=bool)
        hit = first[u.which] < m
        out[np.flatnonzero(hit), first[u.which][hit]] = True
        return out

    def _replay(self, x, states, rates, rows, start, k, m):
        """Steps of ``rows`` from their first step near a limit to the block's end, stage by stage."""
        xs = np.empty((rows.size, self.n))
        for j in range(int(start.min()), m):
            new = start == j
            if new.any():
                xs[new] = x[rows[new]] if j == 0 else states[rows[new], :, j - 1]
            on = start <= j
            self.replayed += int(np.count_nonzero(on))
            d, xs[on] = self.rk4.step(xs[on], k + j, rows[on])
            states[rows[on], :, j] = xs[on]
            rates[rows[on], :, j] = d[:, self.rk4.limits.positions]


def _clear_of_stop(p, r, h):
    """|position| below this keeps every stage of a step clear of the stop p, the rate held within r."""
    return p - h * r if math.isfinite(p) else math.inf


def _integrate_composed(rk4, n_steps, comp=None):
    """Blocks of composed steps, stage by stage where a limit is near: as :func:`_integrate_plain`."""
    comp = comp or _Composer(rk4)
    R, n = rk4.b.shape
    # row by row, each state's samples contiguous: a block's states are written as they come
    H = np.empty((R, n, n_steps + 1))
    rates = np.empty((R, rk4.limits.positions.size, n_steps + 1))
    x = np.zeros((R, n))
    H[:, :, 0] = 0.0
    for k in range(0, n_steps, _BLOCK_STEPS):
        m = min(_BLOCK_STEPS, n_steps - k)
        states, r = comp.block(x, k, m, comp.operator(m))
        H[:, :, k + 1:k + m + 1] = states
        rates[:, :, k:k + m] = r
        x = np.array(states[:, :, -1])
    rates[:, :, n_steps] = rk4.derivative(x, n_steps)[:, rk4.limits.positions]
    return H, rates


def _signal(H, C):
    """Σ_j C[:, j] H[:, j]: one measured signal of every row, (rows, samples)."""
    out = np.zeros((H.shape[0], H.shape[2]))
    for j in np.flatnonzero(np.any(C != 0.0, axis=0)):
        out += C[:, j, None] * H[:, j]
    return out


def _response(manoeuvre, t, H, rates, loops, gains, slots, pilot_gain=None, prefilter=None):
    first = loops[0]
    states = {s: H[:, i] for i, s in enumerate(first.states[:first.n_airframe])}
    signals = {g: _signal(H, np.stack([loop.signal[g] for loop in loops])) for g in first.gains}
    by_slot = {s[0]: (k, s) for k, s in enumerate(slots)}
    surfaces = {}
    for surface in first.surfaces:
        if surface in by_slot:
            k, (_, i, _, pos, rate) = by_slot[surface]
            surfaces[surface] = SurfaceHistory(surface, H[:, i], rates[:, k], pos, rate)
            continue
        # an ideal surface deflects as commanded: pilot + Σ K y (no limits to apply)
        pilot = _command_values(manoeuvre, t) if surface == manoeuvre.surface else np.zeros(len(t))
        u = np.tile(pilot, (len(loops), 1))
        if prefilter is not None and surface == manoeuvre.surface:      # the prefilter's output, its state last
            has = np.isfinite(prefilter[:, 1])
            ratio = np.where(has, prefilter[:, 0] / np.where(has, prefilter[:, 1], 1.0), 1.0)[:, None]
            u = ratio * u + (1.0 - ratio) * H[:, -1]
        if pilot_gain is not None and surface == manoeuvre.surface:
            u = u * pilot_gain[:, None]
        for g in first.gains:
            k = np.array([gg.get(g, 0.0) for gg in gains])
            if LAWS[g].surface == surface and np.any(k != 0.0):
                u = u + k[:, None] * np.where(k[:, None] != 0.0, signals[g], 0.0)   # 0 x a diverged signal is 0
        if any(loop.compensator_rows for loop in loops):         # + a dynamic compensator's command
            # its rows are on the loop's states; a prefilter's state, appended after them, is not
            # read (each row padded to the history's states: stacking the rows of engaged loops
            # with zeros of the history's width for disengaged ones failed with a prefilter)
            C = np.zeros((len(loops), H.shape[1]))
            for k, loop in enumerate(loops):
                row = dict(loop.compensator_rows).get(surface)
                if row is not None:
                    C[k, :len(row)] = row
            u = u + _signal(H, C)
        through = np.array([sum(d for r, s, d in loop.pilot_feedthrough if r == surface and s == manoeuvre.surface)
                            for loop in loops])
        if np.any(through != 0.0):        # + its feedthrough of the pilot's command (residualised modes)
            pilot_u = np.tile(_command_values(manoeuvre, t), (len(loops), 1))
            u = u + through[:, None] * pilot_u * (1.0 if pilot_gain is None else pilot_gain[:, None])
        surfaces[surface] = SurfaceHistory(surface, u, None, None, None)
    return Response(manoeuvre, t, states, signals, surfaces)


# condition_responses keeps the whole histories of this many conditions (the report plots
# as many: fcs_design.plotting.responses.MAX_CONDITIONS_PLOTTED) and flies the conditions
# this many at a time, keeping of the others only their summaries: 10^4 full-loop
# conditions kept every sample and ran out of memory at 3 GiB (issue 24)
KEPT_HISTORIES = 8
BLOCK_CONDITIONS = 256


def condition_responses(analysis, gains_by_condition, elements, manoeuvres=MANOEUVRES, method="composed",
                        command_gains=None, histories=KEPT_HISTORIES, per_row=None, prefilters=None):
    """Every manoeuvre, open and closed loop, over the conditions that model its axis.

    ``method`` is :func:`simulate_many`'s. ``command_gains`` (condition -> {surface: K_c},
    default none: 1) is the closed loop's command path, ``prefilters`` (condition ->
    {surface: (T_lead, T_lag)}, default none) its prefilters; the open loop (the bare
    airframe with its actuators) flies the pilot's input on the surface itself.

    The conditions are flown :data:`BLOCK_CONDITIONS` at a time (the same step for all,
    so the same numbers as flying them together); each response keeps the whole
    histories of its first ``histories`` conditions (None: all) and, for every
    condition, the summaries the results read (:attr:`SurfaceHistory.summary`,
    :attr:`Response.summary`). ``per_row(response, k)``, if given, is called for every
    row k of every block's responses and its values kept, in condition order, in
    ``"records"``.

    Returns
    -------
    dict
        manoeuvre name -> {"conditions": names, "open_loop": Response, "closed_loop": Response,
        "row": {name: index}, and "records": {"open_loop": [...], "closed_loop": [...]} with ``per_row``}
    """
    from fcs_design.laws.closed_loop import build

    out, groups = {}, {}
    for m in manoeuvres:
        conditions = [c for c in analysis.conditions if getattr(c.open_loop, m.axis) is not None
                      and m.surface in getattr(c.open_loop, m.axis).inputs]
        if not conditions:
            continue
        chosen = {g for c in conditions for g in gains_by_condition[c.name] if LAWS[g].axis == m.axis}
        names = tuple(g for g in LAWS if g in chosen)        # every law any condition closes
        # manoeuvres of one axis and one length fly the same loops in one integration (a
        # longer one would drag the shorter ones' rows along to its end)
        key = (m.axis, names, tuple(c.name for c in conditions), m.end_s)
        groups.setdefault(key, (conditions, []))[1].append(m)
    built = {}
    for (axis, names, which, _), (conditions, flown) in groups.items():
        if (axis, names, which) not in built:      # built once per axis
            built[axis, names, which] = [build(getattr(c.open_loop, axis), names, elements.at(c.name))
                                         for c in conditions]
        loops = built[axis, names, which]
        if len({loop.states for loop in loops}) != 1:
            continue      # differently built models: not flown together (not expected)
        gains = [gains_by_condition[c.name] for c in conditions]
        n = len(loops)
        keep = n if histories is None else min(int(histories), n)
        # the open loop: every gain zero and any dynamic compensator's command not applied
        opened = [loop.disengaged() for loop in loops]
        pilot = (None if not command_gains else [command_gains.get(c.name, {}) for c in conditions])
        filters = None if not prefilters else [prefilters.get(c.name) or {} for c in conditions]
        # the step of all the loops flown together, whichever block a loop is flown in
        dt = _step_s(np.stack([loop.matrix(g) for loop, g in zip(opened + loops, [{} for _ in loops] + gains)]))
        lags = [f[1] for p in filters or () for f in p.values() if f is not None]
        if lags:        # and of their prefilters (as simulate_many takes it), one step for every block
            dt = min(dt, max(_DT_MIN_S, _STEP_TIMES_POLE * min(lags)))
        parts = {m.name: {"open_loop": [], "closed_loop": []} for m in flown}
        records = {m.name: {"open_loop": [], "closed_loop": []} for m in flown}
        for lo in range(0, n, BLOCK_CONDITIONS):
            hi = min(n, lo + BLOCK_CONDITIONS)
            nb = hi - lo
            responses = simulate_many(opened[lo:hi] + loops[lo:hi], [{} for _ in range(nb)] + gains[lo:hi], flown,
                                      elements, dt_s=dt, method=method,
                                      pilot_gains=None if pilot is None else [{} for _ in range(nb)] + pilot[lo:hi],
                                      pilot_prefilters=None if filters is None else [{} for _ in range(nb)]
                                      + filters[lo:hi])
            for m, both in zip(flown, responses):
                for which, rows in (("open_loop", slice(0, nb)), ("closed_loop", slice(nb, 2 * nb))):
                    r = _rows(both, rows)
                    parts[m.name][which].append(_kept(r, max(0, min(nb, keep - lo)), gains[lo:hi]
                                                      if which == "closed_loop" else [{} for _ in range(nb)]))
                    if per_row is not None:
                        records[m.name][which].extend(per_row(r, k) for k in range(nb))
            del responses, both, r        # the block's histories go before the next block is flown
        names_of = tuple(c.name for c in conditions)
        for m in flown:
            out[m.name] = {"conditions": names_of, "row": {c: k for k, c in enumerate(names_of)},
                           "open_loop": _joined(parts[m.name]["open_loop"]),
                           "closed_loop": _joined(parts[m.name]["closed_loop"])}
            if per_row is not None:
                out[m.name]["records"] = records[m.name]
    return {m.name: out[m.name] for m in manoeuvres if m.name in out}


def _rows(r, rows):
    """The response of some of the conditions flown together."""
    surfaces = {s: SurfaceHistory(s, h.deflection_rad[rows], None if h.rate_radps is None else h.rate_radps[rows],
                                  h.position_limit_rad, h.rate_limit_radps) for s, h in r.surfaces.items()}
    return Response(r.manoeuvre, r.time_s, {k: v[rows] for k, v in r.states.items()},
                    {k: v[rows] for k, v in r.signals.items()}, surfaces)


def _surface_summary(h, manoeuvre, time_s):
    """Every row's peaks and shares of the samples on the limits (what :class:`SurfaceHistory` reads),
    and its peak |deflection − the pilot's command| (what a compensator adds on an ideal surface)."""
    pilot = _command_values(manoeuvre, time_s) if manoeuvre.surface == h.surface else 0.0
    with np.errstate(invalid="ignore"):
        less = np.max(np.abs(np.asarray(h.deflection_rad, dtype=float) - pilot), axis=1)
    return {"peak_rad": h.peak_rad, "peak_rate_radps": h.peak_rate_radps, "held": h.held(),
            "peak_less_command_rad": less}


@dataclass(frozen=True)
class _Block:
    """What one block of conditions leaves of a response once it is summarised."""

    response: Response          # the block's response: its manoeuvre, times, surfaces' limits
    kept: Response | None       # copies of the first rows' whole histories, or None
    summary: dict               # every row's final states and signals, the laws' peak command
    surfaces: dict              # surface -> every row's :func:`_surface_summary`


def _kept(r, keep, gains):
    """The :class:`_Block` of a block's response ``r``: summaries of every row, histories of the first ``keep``."""
    feedback = {}
    for g, y in r.signals.items():
        k = np.array([gg.get(g, 0.0) for gg in gains])
        feedback.setdefault(LAWS[g].surface, []).append(k[:, None] * np.asarray(y, dtype=float))
    with np.errstate(invalid="ignore"):
        # each row's peak of the laws' own command Σ K y per surface (NaN where it diverged)
        peaks = {surface: np.max(np.abs(np.sum(u, axis=0)), axis=1) for surface, u in feedback.items()}
    summary = {"final_states": {k: np.array(v[:, -1]) for k, v in r.states.items()},
               "final_signals": {k: np.array(v[:, -1]) for k, v in r.signals.items()},
               "feedback_peak_rad": peaks}
    surfaces = {s: _surface_summary(h, r.manoeuvre, r.time_s) for s, h in r.surfaces.items()}
    kept = None
    if keep:              # copies: the block's arrays are freed once it is summarised
        k = _rows(r, slice(0, keep))
        kept = Response(k.manoeuvre, k.time_s, {n: np.array(v) for n, v in k.states.items()},
                        {n: np.array(v) for n, v in k.signals.items()},
                        {n: SurfaceHistory(n, np.array(h.deflection_rad), None if h.rate_radps is None
                                           else np.array(h.rate_radps), h.position_limit_rad, h.rate_limit_radps)
                         for n, h in k.surfaces.items()})
    # the block's own arrays are not kept: only its manoeuvre, times and limits are read from it
    head = Response(r.manoeuvre, r.time_s, {}, {},
                    {n: SurfaceHistory(n, np.zeros((0, 0)), None if h.rate_radps is None else np.zeros((0, 0)),
                                       h.position_limit_rad, h.rate_limit_radps) for n, h in r.surfaces.items()})
    return _Block(head, kept, summary, surfaces)


def _joined(blocks):
    """One Response from the blocks' kept histories and summaries, rows in order."""
    first = blocks[0].response
    kept = [b.kept for b in blocks if b.kept is not None]
    empty = np.zeros((0, len(first.time_s)))

    def cat(arrays):
        return np.concatenate(arrays) if arrays else empty

    def join(key):
        return {k: cat([b.summary[key][k] for b in blocks]) for k in blocks[0].summary[key]}

    summary = {key: join(key) for key in ("final_states", "final_signals", "feedback_peak_rad")}
    surfaces = {}
    for s, h in first.surfaces.items():
        got = [b.surfaces[s] for b in blocks]
        ideal = h.rate_radps is None
        surfaces[s] = SurfaceHistory(
            s, cat([k.surfaces[s].deflection_rad for k in kept]),
            None if ideal else cat([k.surfaces[s].rate_radps for k in kept]), h.position_limit_rad, h.rate_limit_radps,
            {"peak_rad": cat([g["peak_rad"] for g in got]),
             "peak_rate_radps": None if ideal else cat([g["peak_rate_radps"] for g in got]),
             "held": tuple(cat([g["held"][i] for g in got]) for i in range(3)),
             "peak_less_command_rad": cat([g["peak_less_command_rad"] for g in got])})
    states = {k: cat([r.states[k] for r in kept]) for k in summary["final_states"]}
    signals = {k: cat([r.signals[k] for r in kept]) for k in summary["final_signals"]}
    return Response(first.manoeuvre, first.time_s, states, signals, surfaces, summary)


def saturation_lines(responses):
    """(condition, line) for every closed-loop surface a manoeuvre holds on a limit (see HELD_FRACTION)."""
    out = []
    for name, flown in responses.items():
        for surface, h in flown["closed_loop"].surfaces.items():
            position, rate, at_end = h.held()
            for k, condition in enumerate(flown["conditions"]):
                if position[k] > HELD_FRACTION or at_end[k]:
                    out.append((condition, f"{condition}: {name}: the {surface} stays on its position limit "
                                           f"{math.degrees(h.position_limit_rad):.3g} deg ({100 * position[k]:.0f} % "
                                           f"of the response{', and at its end' if at_end[k] else ''}): the "
                                           "manoeuvre is not flown by the loop"))
                if rate[k] > HELD_FRACTION:
                    out.append((condition, f"{condition}: {name}: the {surface} stays on its rate limit "
                                           f"{math.degrees(h.rate_limit_radps):.3g} deg/s ({100 * rate[k]:.0f} % of "
                                           "the response): the manoeuvre is not flown by the loop"))
    return tuple(out)


def row_of(flown, condition):
    """The row of ``condition`` in a manoeuvre's responses, or None (a name -> row map where there is one:
    looking each condition up in the list made the records quadratic in the conditions)."""
    rows = flown.get("row")
    if rows is not None:
        return rows.get(condition)
    return flown["conditions"].index(condition) if condition in flown["conditions"] else None
