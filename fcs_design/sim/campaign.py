"""The flight campaign: trim, fly and identify every condition, open and closed loop.

The comparison is derived at run time from our models: open loop against the
open-loop analysis, closed loop against the independent check's closed loop
(:mod:`fcs_design.design.verify`, with the problem's loop elements). Nothing
expected is written down here. The responses JSBSim flies also hold the loop's own
roots (a 20 rad/s actuator after a pulse, a washout): the fits fit them beside the
modes, started from our model of the loop as flown (:func:`flown_loop`,
:func:`loop_roots`).

Tolerances (stated once):

* trim: JSBSim's α and δe within :data:`TRIM_TOLERANCE_RAD` of ours (0 and 0);
* open loop: fitted ζ and ωn of the short period and Dutch roll, and the roll
  time constant, within :data:`OPEN_LOOP_TOLERANCE` of our linear model;
* closed loop: fitted short-period and Dutch-roll ζ within
  :data:`CLOSED_LOOP_DAMPING_TOLERANCE` of the design's;
* full-stick roll (:func:`fly_full_stick_roll`, SAS on, through the exported command path
  and actuator with its limits): JSBSim's time to bank within :data:`ROLL_TIME_TOLERANCE`
  of the toolkit's saturating simulation (:mod:`fcs_design.qualities.authority`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fcs_design.sim import flight
from fcs_design.sim.aircraft_xml import flown_conditions
from fcs_design.sim.fit import fit_modes

__all__ = ["TRIM_TOLERANCE_RAD", "OPEN_LOOP_TOLERANCE", "CLOSED_LOOP_DAMPING_TOLERANCE", "ROLL_TIME_TOLERANCE",
           "RollFlight", "fly_full_stick_roll", "DEFAULT_DT_S",
           "DEFAULT_INTEGRATOR", "ModeComparison", "ConditionFlight", "loop_roots", "flown_loop", "fly_condition",
           "fly_campaign",
           "integration_study"]

TRIM_TOLERANCE_RAD = math.radians(0.01)
ROLL_TIME_TOLERANCE = 0.05       # the issue's: JSBSim's time to bank within 5 % of the toolkit's
_ROLL_START_S = 0.5              # trimmed flight before full stick
OPEN_LOOP_TOLERANCE = 0.05
CLOSED_LOOP_DAMPING_TOLERANCE = 0.10
# Chosen from integration_study (recorded in fly.json): with Adams-Bashforth 3 on
# all four integrators the fitted modes at 1 kHz agree with 4 kHz to 1e-4.
DEFAULT_DT_S = 1.0 / 1000.0
DEFAULT_INTEGRATOR = "ab3"
_DR_WINDOW_DELAY_S = 1.0      # after the doublet, let the roll mode die out
_ROLL_WINDOW_S = 2.5


@dataclass(frozen=True)
class ModeComparison:
    """One mode at one condition, loop open or closed: fitted against predicted."""

    mode: str                  # short_period, dutch_roll, roll_subsidence
    sas: bool
    fitted: dict               # damping_ratio, natural_frequency_radps or time_constant_s
    predicted: dict
    relative_error: dict       # same keys: fitted / predicted - 1
    tolerance: dict            # same keys: allowed |relative error|
    rms_residual: float
    note: str | None = None    # why a comparison is shown but not graded

    @property
    def within(self):
        return all(abs(self.relative_error[k]) <= self.tolerance[k] for k in self.tolerance)


@dataclass(frozen=True)
class ConditionFlight:
    name: str
    trims: dict                # sas (bool) -> flight.Trim
    trim_ok: bool
    histories: tuple           # flight.TimeHistory
    modes: tuple               # ModeComparison


def _predicted(modal):
    """{mode: predicted values} of a ModalAnalysis (modes that exist)."""
    out = {}
    lon, lat = modal.longitudinal_modes, modal.lateral_modes
    for name, mode in (("short_period", lon and lon.short_period), ("dutch_roll", lat and lat.dutch_roll)):
        if mode is not None and mode.damping_ratio is not None:
            out[name] = {"damping_ratio": float(mode.damping_ratio),
                         "natural_frequency_radps": float(mode.natural_frequency_radps),
                         "eigenvalue": complex(mode.eigenvalues[0]),
                         "eigenvalues": tuple(complex(v) for v in mode.eigenvalues)}
    roll = lat and lat.roll_subsidence
    if roll is not None and roll.time_constant_s:
        out["roll_subsidence"] = {"time_constant_s": float(roll.time_constant_s)}
    return out


_RIGID_BODY = ("u", "alpha", "q", "theta", "beta", "phi", "p", "r")


def _note(modal, mode):
    """Why a predicted mode is shown but not graded: a root that is mostly the loop's own states."""
    m = getattr(modal, mode, None)
    share = sum(v for state, v in (getattr(m, "participation", None) or ()) if state in _RIGID_BODY)
    if m is None or not m.participation or share >= 0.5:
        return None
    return (f"the predicted {mode} root {complex(m.eigenvalues[0]).real:.4g} 1/s is mostly the loop's own states "
            f"(rigid-body participation {share:.2f}): not a rigid-body mode, not graded")


def loop_roots(modal, axis, surface, signal):
    """The flown loop's own roots that a command on ``surface`` shows in ``signal``.

    ``modal`` is the ModalAnalysis of the loop as flown (:func:`flown_loop`); its own roots
    (actuators, filters, delay) are those its mode identification attributes to the
    loop's states (``ignored_eigenvalues``). A root is kept, one per complex pair, with
    its residue ``(C v)(w B)`` in the transfer from the surface command to the signal
    when that is not structurally zero: with the SAS off the washout runs but is seen
    nowhere, so it is not fitted. Ideal loops have no such roots.

    Returns
    -------
    list of (root, |residue|)
    """
    model = getattr(modal, axis)
    modes = modal.longitudinal_modes if axis == "longitudinal" else modal.lateral_modes
    if model is None or modes is None or not modes.ignored_eigenvalues:
        return []
    values, vectors = np.linalg.eig(model.A)
    left = np.linalg.inv(vectors)
    residues = vectors[model.states.index(signal), :] * (left @ model.B[:, model.inputs.index(surface)])
    scale = float(np.sum(np.abs(residues))) or 1.0
    out = []
    for root in modes.ignored_eigenvalues:
        root = complex(root)
        if root.imag < 0.0 or any(abs(root - r) <= _SAME_ROOT * abs(root) for r, _ in out):
            continue
        # a repeated root (two uncoupled 20 rad/s actuators) is one pole of the transfer:
        # its residue is the sum over its eigenspace
        same = np.abs(values - root) <= _SAME_ROOT * abs(root)
        residue = abs(complex(np.sum(residues[same])))
        if residue > _STRUCTURAL_ZERO * scale:
            out.append((root, residue))
    return out


def flown_loop(analysed, gains, elements, spec):
    """The ModalAnalysis of the loop JSBSim flies: the airframe with the loop's elements and ``gains``.

    With zero gains it is the open loop as flown (the pilot's input through the actuators):
    its rigid-body modes are exactly the airframe's, and its other roots are the
    actuators' and filters' own.
    """
    from fcs_design.design.verify import closed_and_open
    from fcs_design.qualities.analysis import analyze_models

    # the modes followed along the root locus from the loop with its gains at zero, as
    # the independent check identifies them
    open_loop = analysed.open_loop
    elements = elements.at(analysed.name)
    (lon, lon0), (lat, lat0) = (closed_and_open(m, gains, elements) for m in (open_loop.longitudinal,
                                                                              open_loop.lateral))
    return analyze_models(lon, lat, spec, open_loop=(lon0, lat0))


def _compare(mode, sas, fitted, predicted, rms, note=None):
    keys = [k for k in fitted if k in predicted]
    if note is not None:
        tolerance = {}
    elif sas:
        tolerance = {"damping_ratio": CLOSED_LOOP_DAMPING_TOLERANCE} if "damping_ratio" in keys else {}
    else:
        tolerance = {k: OPEN_LOOP_TOLERANCE for k in keys}
    return ModeComparison(mode, sas, fitted, {k: predicted[k] for k in keys},
                          {k: fitted[k] / predicted[k] - 1.0 for k in keys}, tolerance, rms, note)


# A loop root is fitted (free, started at its predicted value) when it leaves more than
# this fraction of its amplitude at the start of the window: the actuators' roots do
# right after a pulse, and fitting the short period alone mixed them into it (the
# augmented short period came out 14-18 % under-damped, and so did our own linear
# loop's response fitted that way).
_LOOP_ROOT_RESIDUE = 1.0e-4
_STRUCTURAL_ZERO = 1.0e-9     # a residue this small (relative) is a root the signal cannot show
_SAME_ROOT = 1.0e-8           # relative distance of two eigenvalues that are one repeated root


def _loop_guesses(flown, axis, surface, signal, gap_s):
    """(oscillatory, real) initial guesses of the loop roots still alive ``gap_s`` after the input."""
    osc, real = [], []
    if flown is None:
        return osc, real
    for r, _ in loop_roots(flown, axis, surface, signal):
        if math.exp(r.real * gap_s) < _LOOP_ROOT_RESIDUE:
            continue
        if abs(r.imag) > 1e-3 * abs(r.real):
            osc.append((r.real, r.imag))
        elif r.imag > 0.0:           # a (nearly) repeated real pair: two real roots either side
            real += [r.real * 0.95, r.real * 1.05]
        else:
            real.append(r.real)
    return osc, real


def _fit(t, y, mode_osc, loop_osc, mode_real, loop_real, degree):
    """fit_modes with the modes' guesses first and the loop's roots after them, kept decaying."""
    n, m = len(mode_osc), len(mode_real)
    return fit_modes(t, y, list(mode_osc) + list(loop_osc), real=list(mode_real) + list(loop_real),
                     polynomial_degree=degree, decaying_oscillatory=range(n, n + len(loop_osc)),
                     decaying_real=range(m, m + len(loop_real)))


def _pair_fit(t, y, mode, loop_osc, loop_real):
    """({damping_ratio, natural_frequency_radps}, rms) of a second-order mode fitted in ``y``.

    An oscillatory mode is fitted as one damped oscillation. A Level 1 short period may be
    overdamped (ζ up to 1.3 in Category A), its pair two real roots r1, r2: those are fitted
    as two real roots, and ωn = √(r1 r2), ζ = −(r1 + r2)/(2 ωn), the pair's own definitions.
    """
    ev = mode["eigenvalue"]
    roots = mode.get("eigenvalues", (ev,))
    if abs(ev.imag) > 0.0 or len(roots) < 2:
        fit = _fit(t, y, [(ev.real, abs(ev.imag))], loop_osc, [], loop_real, 2)
        o = fit.oscillatory[0]
        return {"damping_ratio": o.damping_ratio, "natural_frequency_radps": o.natural_frequency_radps}, fit.rms_residual
    guesses = sorted(r.real for r in roots[:2])
    fit = _fit(t, y, [], loop_osc, guesses, loop_real, 2)
    r1, r2 = fit.real[:2]
    if r1 >= 0.0 or r2 >= 0.0:        # a pair that does not decay was not fitted as the mode
        return {"damping_ratio": math.nan, "natural_frequency_radps": math.nan}, fit.rms_residual
    wn = math.sqrt(r1 * r2)
    return {"damping_ratio": -(r1 + r2) / (2.0 * wn), "natural_frequency_radps": wn}, fit.rms_residual


def _with_prefilter_root(guesses, prefilters, surface):
    """The loop's real-root guesses and the root −1/T_lag of the prefilter the test input goes through
    on ``surface`` (the input enters with the pilot's command: the prefilter is part of the flown loop;
    without it a roll prefilter of lag 0.1 s made the open-loop roll mode fit 50 % off)."""
    osc, real = guesses
    pre = (prefilters or {}).get(surface)
    return osc, (real + [-1.0 / pre[1]] if pre is not None else real)


def _fit_history(history, maneuver, predicted, flown=None, prefilters=None):
    """ModeComparison inputs {mode: (fitted, rms)} from one flight.

    ``flown`` is the ModalAnalysis of the loop as flown: its own roots (:func:`loop_roots`)
    are fitted beside the modes wherever they have not died out by the start of the window,
    and so is each pilot prefilter's (``prefilters``: {surface: (T_lead, T_lag)}).
    """
    t, c = history.time_s, history.columns
    if maneuver.name == "elevator_pulse" and "short_period" in predicted:
        ev = predicted["short_period"]["eigenvalue"]
        w = t >= maneuver.input_end_s
        # the pitch prefilter's root is not added: the pulse's window opens after the input, and with
        # it the fits of seed_fighter_combat_full moved by < 0.03 % (kept as they were)
        osc, real = _loop_guesses(flown, "longitudinal", "elevator", "q", 0.0)
        return {"short_period": _pair_fit(t[w], c["q_radps"][w], predicted["short_period"], osc, real)}
    if maneuver.name == "rudder_doublet" and "dutch_roll" in predicted:
        ev = predicted["dutch_roll"]["eigenvalue"]
        w = t >= maneuver.input_end_s + _DR_WINDOW_DELAY_S
        osc, real = _with_prefilter_root(_loop_guesses(flown, "lateral", "rudder", "beta", _DR_WINDOW_DELAY_S),
                                         prefilters, "rudder")
        fit = _fit(t[w], c["beta_rad"][w], [(ev.real, abs(ev.imag))], osc, [], real, 2)
        o = fit.oscillatory[0]
        return {"dutch_roll": ({"damping_ratio": o.damping_ratio,
                                "natural_frequency_radps": o.natural_frequency_radps}, fit.rms_residual)}
    if maneuver.name == "aileron_step" and "roll_subsidence" in predicted:
        w = (t >= maneuver.start_s) & (t <= maneuver.start_s + _ROLL_WINDOW_S)
        osc = []
        if "dutch_roll" in predicted:
            ev = predicted["dutch_roll"]["eigenvalue"]
            osc = [(ev.real, abs(ev.imag))]
        loop_osc, loop_real = _with_prefilter_root(_loop_guesses(flown, "lateral", "aileron", "p", 0.0), prefilters,
                                                   "aileron")
        guess = -1.0 / predicted["roll_subsidence"]["time_constant_s"]
        fit = _fit(t[w], c["p_radps"][w], osc, loop_osc, [guess], loop_real, 1)
        # the fitted real root nearest the predicted one (the roots are free to swap places)
        root = min(fit.real, key=lambda r: abs(math.log(abs(r) / abs(guess))) if r < 0.0 else math.inf)
        return {"roll_subsidence": ({"time_constant_s": -1.0 / root}, fit.rms_residual)}
    return {}


def fly_condition(aircraft_path, name, flown, condition, open_modal, closed_modal,
                  dt_s=DEFAULT_DT_S, integrator=DEFAULT_INTEGRATOR, maneuvers=None, loops=(False, True),
                  open_flown=None, prefilters=None):
    """Trim and fly one condition with the SAS off and on; fit and compare the modes.

    ``open_modal`` is our open-loop model (what the open-loop flights are compared with),
    ``closed_modal`` the independent check's closed loop with the loop's elements;
    ``open_flown`` the open loop as flown (:func:`flown_loop` with zero gains), whose
    actuator and filter roots are fitted beside the modes (default: none, ideal loops);
    ``prefilters`` ({surface: (T_lead, T_lag)}) the pilot's, whose roots are fitted too.
    """
    maneuvers = maneuvers or tuple(flight.MANEUVERS.values())
    trims, histories, modes = {}, [], []
    for sas in loops:
        predicted = _predicted(closed_modal if sas else open_modal)
        flown_modal = closed_modal if sas else open_flown
        for maneuver in maneuvers:
            fdm = flight.open_fdm(aircraft_path, name, dt_s, integrator)
            flight.set_condition(fdm, flown, condition, sas)
            trims[sas] = flight.trim(fdm)
            history = flight.fly(fdm, maneuver, flown.name, sas)
            histories.append(history)
            for mode, (fitted, rms) in _fit_history(history, maneuver, predicted, flown_modal, prefilters).items():
                modes.append(_compare(mode, sas, fitted, predicted[mode], rms,
                                      _note(closed_modal if sas else open_modal, mode)))
    trim_ok = all(abs(t.alpha_rad) <= TRIM_TOLERANCE_RAD and abs(t.elevator_rad) <= TRIM_TOLERANCE_RAD
                  for t in trims.values())
    return ConditionFlight(flown.name, trims, trim_ok, tuple(histories), tuple(modes))


@dataclass(frozen=True)
class RollFlight:
    """A full-stick roll flown in JSBSim against the toolkit's saturating simulation of it."""

    name: str
    history: object              # flight.TimeHistory
    bank_deg: float
    stick_rad: float             # full stick as the pilot's command (before the command gain)
    predicted_time_s: float | None
    flown_time_s: float | None
    level1_time_s: float | None = None
    note: str | None = None      # why the comparison is shown but not graded

    @property
    def graded(self):
        return self.note is None

    @property
    def relative_error(self):
        if self.predicted_time_s is None or self.flown_time_s is None:
            return None
        return self.flown_time_s / self.predicted_time_s - 1.0

    @property
    def within(self):
        e = self.relative_error
        return e is not None and abs(e) <= ROLL_TIME_TOLERANCE


def fly_full_stick_roll(aircraft_path, name, flown, condition, stick_rad, bank_deg, predicted_time_s,
                        level1_time_s=None, dt_s=DEFAULT_DT_S, integrator=DEFAULT_INTEGRATOR, note=None):
    """Trim with the SAS on and fly a full lateral-stick step; time |φ| to ``bank_deg``.

    The step is the pilot's command (``fcs-design/aileron-input-rad``, added to the pilot's
    own): the exported system multiplies it by the condition's command gain, adds the
    engaged SAS command and flies it through the actuator with its rate and position
    limits, as the toolkit's saturating simulation does. Timed from the step.
    """
    from fcs_design.qualities.authority import time_to_bank_s

    duration = min(6.0, 1.5 * (predicted_time_s or 4.0)) + _ROLL_START_S
    maneuver = flight.Maneuver("full_stick_roll", "aileron", _ROLL_START_S, ((1.0e9, float(stick_rad)),), duration)
    fdm = flight.open_fdm(aircraft_path, name, dt_s, integrator)
    flight.set_condition(fdm, flown, condition, True)
    flight.trim(fdm)
    history = flight.fly(fdm, maneuver, flown.name, True)
    # flight.fly holds maneuver.value(t + dt/2) over the step from t: the first step with full stick
    on = np.array([maneuver.value(t + 0.5 * dt_s) != 0.0 for t in history.time_s])
    after = np.arange(len(on)) >= int(np.argmax(on))
    t = history.time_s[after] - history.time_s[after][0]
    flown_time = time_to_bank_s(t, history.columns["phi_rad"][after], bank_deg)
    return RollFlight(flown.name, history, float(bank_deg), float(stick_rad), predicted_time_s, flown_time,
                      level1_time_s, note)


def fly_campaign(problem, outcome, aircraft_path, **options):
    """Every condition of a solved problem: a tuple of :class:`ConditionFlight`."""
    flights = []
    for flown, spec, analysed, check in zip(flown_conditions(problem), problem.conditions,
                                            outcome.analysis.conditions, outcome.checks):
        open_flown = flown_loop(analysed, {g: 0.0 for g in check.gains}, problem.loop, problem.flying_qualities)
        flights.append(fly_condition(aircraft_path, problem.aircraft.name, flown, spec.condition,
                                     analysed.open_loop, check.closed_loop, open_flown=open_flown,
                                     prefilters=outcome.prefilters.get(check.name) or None, **options))
    return tuple(flights)


def integration_study(aircraft_path, name, flown, condition, open_modal, closed_modal=None, open_flown=None,
                      steps_hz=(120.0, 500.0, 1000.0), integrators=(None, "ab3"), reference_hz=4000.0):
    """Fitted short period and Dutch roll against step size and integrator, open and closed loop.

    The closed loop (with ``closed_modal``) flies the loop's actuators and filters, whose
    discrete coefficients JSBSim takes from the step too. Returns a list of rows
    {integrator, rate_hz, loop, mode, damping_ratio, natural_frequency_radps,
    damping_error, frequency_error} where the errors are relative to the reference
    (Adams-Bashforth 3 at ``reference_hz``). ``None`` is JSBSim's default set.
    """
    maneuvers = (flight.MANEUVERS["elevator_pulse"], flight.MANEUVERS["rudder_doublet"])
    loops = (False,) if closed_modal is None else (False, True)

    def run(rate, integrator):
        f = fly_condition(aircraft_path, name, flown, condition, open_modal, closed_modal or open_modal,
                          dt_s=1.0 / rate, integrator=integrator, maneuvers=maneuvers, loops=loops,
                          open_flown=open_flown)
        return {("closed" if m.sas else "open", m.mode): m.fitted for m in f.modes}

    reference = run(reference_hz, "ab3")
    rows = []
    for integrator in integrators:
        for rate in steps_hz:
            fitted = run(rate, integrator)
            for (loop, mode), values in fitted.items():
                ref = reference[(loop, mode)]
                rows.append({"integrator": integrator or "jsbsim default", "rate_hz": rate, "loop": loop,
                             "mode": mode, "damping_ratio": values["damping_ratio"],
                             "natural_frequency_radps": values["natural_frequency_radps"],
                             "damping_error": values["damping_ratio"] / ref["damping_ratio"] - 1.0,
                             "frequency_error": values["natural_frequency_radps"]
                             / ref["natural_frequency_radps"] - 1.0})
    return {"condition": flown.name,
            "reference": {"integrator": "ab3", "rate_hz": reference_hz,
                          **{f"{loop}_{mode}": v for (loop, mode), v in reference.items()}},
            "rows": rows}


def history_csv(history):
    """One flight as CSV text (SI, rad)."""
    names = ["time_s", "test_input_rad"] + list(history.columns)
    data = np.column_stack([history.time_s, history.test_input_rad] + [history.columns[n] for n in history.columns])
    # one %-format per row on Python floats (tolist): "%r" is repr(float), the same shortest
    # round-trip text as before, without a numpy scalar and a join per value
    row = ",".join(["%r"] * data.shape[1])
    lines = [",".join(names)] + [row % tuple(values) for values in data.tolist()]
    return "\n".join(lines) + "\n"
