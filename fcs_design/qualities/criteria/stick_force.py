"""Stick forces: MIL-F-8785C 3.2.2.2.1 stick force per g (Table V) and the roll-control force (Table X).

Both need the pilot's stick-force gradient, ``pilot.<axis>.stick_force_gradient_n_per_deg``
(N per degree of stick, the stick measured as the surface command it makes at a command
gain of 1, :mod:`fcs_design.laws.command`); where a problem declares none the criterion
has an entry per condition saying so, with no Level.

**Stick force per g** (``stick_force_per_g``). The augmented aircraft's own static gain:
the steady pull-up per pitch stick is read from the closed loop per pilot input
(:mod:`fcs_design.qualities.pilot_paths`: command gain, prefilter, actuators, sensors,
filters and every feedback law inside), held at constant speed (u at trim, as n/α is
defined) with the attitude held too (a steady pull-up turns θ at a constant rate; θ has
no effect on the other rows of a level-flight model at constant speed): x_ss = −A⁻¹ b,
Δn = U0 q_ss / g (α̇ = 0 in the steady state). A pitch-rate feedback lowers q_ss and so
raises the force per g; a washed-out feedback does not (its steady state is zero); an
integrator in the loop (no steady pull-up) is said, not graded. Fs/n = gradient /
(Δn per degree of stick).

Boundaries, MIL-F-8785C 3.2.2.2.1 **Table V** ("Maneuvering force gradient limits"), in
lb/g, per controller, with n/α [g/rad] of the condition and n_L the limit load factor
(``pilot.pitch.limit_load_factor_g``, default by class below):

==========  ===========================================================  ==========================================
centerstick maximum                                                       minimum
Level 1     240/(n/α), not more than 28.0 nor less than 56/(n_L − 1)      21/(n_L − 1), not less than 3.0
Level 2     360/(n/α), not more than 42.5 nor less than 85/(n_L − 1)      18/(n_L − 1), not less than 3.0
Level 3     56.0                                                          12/(n_L − 1), not less than 2.0
wheel
Level 1     500/(n/α), not more than 120.0 nor less than 120/(n_L − 1)    35/(n_L − 1), not less than 6.0
Level 2     775/(n/α), not more than 182.0 nor less than 182/(n_L − 1)    30/(n_L − 1), not less than 6.0
Level 3     240.0                                                         20/(n_L − 1), not less than 5.0
==========  ===========================================================  ==========================================

The paragraph's number and its table's title were confirmed in the sources searched
(a third-party inventory of MIL-F-8785C's requirements names 3.2.2.2.1 "stick force per g
(Table V, center stick and wheel)"); **the table's numbers were not**: the OCR'd copies of
the specification found were legible only at their first page. The numbers above are the
table as it is commonly reproduced: **unverified**, so the criterion is graded and reported
and **does not gate** ``ready``. The side-stick has no numbers in the specification.
The default n_L per class (MIL-A-8861's symmetric flight limit load factors as commonly
quoted, also unverified): Class I 6.0, II 3.0, III 3.0, IV 7.33.

**Roll-control force** (``roll_stick_force``). The roll-control force paragraph of 3.3.4
(3.3.4.3 in the inventory above, "roll stick forces (Table X)"; its text was not found):
the stick force needed to obtain the 3.3.4 roll performance is at most the maximum of
**Table X**, as commonly reproduced (lb; **unverified**, not gating):

=========================  =================  =================
                           centerstick        wheel
Level 1, Categories A, B   20 (I, II-C, IV)   40 (I, II-C, IV)
                           25 (II-L, III)     50 (II-L, III)
Level 1, Category C        20 (I, II-C, IV)   20 (I, II-C, IV)
                           25 (II-L, III)     50 (II-L, III)
Level 2                    30                 60
Level 3                    35                 70
=========================  =================  =================

The force needed: φ is linear in the stick while no limit is reached, so the stick
fraction that banks the 3.3.4 angle at the Level 1 time is s = bank / φ_full(T1), φ_full
the linear closed loop's bank (:mod:`fcs_design.qualities.pilot_paths`) at full stick;
F = s × gradient × full stick [deg]. Where the flown full-stick roll (with the
limits, :mod:`fcs_design.qualities.authority`) does not bank in T1, full stick does not
suffice: the force graded is full stick's, a lower bound of the need, and the note says
so; where s ≥ 1, likewise. Where the actuators' limits act before T1 in the flown
full-stick roll, the linear s is a lower bound too (limits only slow the roll): said.
Full stick's force is reported beside it.
"""

from __future__ import annotations

import math

import numpy as np

from fcs_design.qualities.criteria._tables import check_max, check_min
from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import mode_grade

__all__ = ["StickForcePerG", "RollStickForce", "LBF_N", "DEFAULT_LIMIT_LOAD_FACTOR_G", "table_v_bounds_n_per_g",
           "table_x_max_n", "stick_per_g", "NO_GRADIENT"]

LBF_N = 4.4482216152605          # N per pound-force: the tables are in lb, everything inside in N
DEFAULT_LIMIT_LOAD_FACTOR_G = {"I": 6.0, "II-L": 3.0, "II-C": 3.0, "III": 3.0, "IV": 7.33}
NO_GRADIENT = "no stick-force gradient declared (pilot.{axis}.stick_force_gradient_n_per_deg)"
UNVERIFIED_V = "Table V as commonly reproduced (the specification's table was not legible in the sources searched): unverified"
UNVERIFIED_X = "Table X as commonly reproduced (the specification's text was not found): unverified"

# Table V [lb/g]: controller -> per Level ((coefficient of 1/(n/α), cap, floor coefficient of 1/(n_L-1)) or a
# constant maximum, (coefficient of 1/(n_L-1), floor) for the minimum)
_TABLE_V = {
    "centerstick": (((240.0, 28.0, 56.0), (21.0, 3.0)), ((360.0, 42.5, 85.0), (18.0, 3.0)), (56.0, (12.0, 2.0))),
    "wheel": (((500.0, 120.0, 120.0), (35.0, 6.0)), ((775.0, 182.0, 182.0), (30.0, 6.0)), (240.0, (20.0, 5.0))),
}
# Table X [lb]: (Level 1 [A/B, C] for (I, II-C, IV) and (II-L, III), Level 2, Level 3), per controller
_TABLE_X = {"centerstick": {"light": (20.0, 20.0), "heavy": (25.0, 25.0), 2: 30.0, 3: 35.0},
            "wheel": {"light": (40.0, 20.0), "heavy": (50.0, 50.0), 2: 60.0, 3: 70.0}}


def _controller(axis):
    return "centerstick" if axis is None or axis.controller is None else axis.controller


def limit_load_factor_g(pitch_axis, spec):
    """n_L [g]: the pilot's declared one, else the class's default."""
    if pitch_axis is not None and pitch_axis.limit_load_factor_g is not None:
        return float(pitch_axis.limit_load_factor_g)
    return DEFAULT_LIMIT_LOAD_FACTOR_G.get(spec.aircraft_class, 3.0)


def table_v_bounds_n_per_g(controller, n_alpha_g_per_rad, n_l_g):
    """((max at Levels 1, 2, 3), (min at Levels 1, 2, 3)) of Fs/n [N/g] (Table V, lb/g converted)."""
    maxima, minima = [], []
    for row_max, (k_min, floor) in _TABLE_V[controller]:
        if isinstance(row_max, tuple):
            k, cap, k_floor = row_max
            maxima.append(min(cap, max(k / n_alpha_g_per_rad, k_floor / (n_l_g - 1.0))))
        else:
            maxima.append(row_max)
        minima.append(max(k_min / (n_l_g - 1.0), floor))
    return tuple(m * LBF_N for m in maxima), tuple(m * LBF_N for m in minima)


def table_x_max_n(controller, spec):
    """(Level 1, 2, 3) maxima of the roll-control force [N] (Table X, lb converted)."""
    row = _TABLE_X[controller]
    light = spec.aircraft_class in ("I", "II-C", "IV")
    level1 = row["light" if light else "heavy"][1 if spec.category == "C" else 0]
    return tuple(x * LBF_N for x in (level1, row[2], row[3]))


def stick_per_g(path, airspeed_mps, gravity_mps2):
    """(Δn per radian of pitch stick [g/rad], note) of a longitudinal pilot path in its steady pull-up
    at constant speed (u and θ held), or (None, why)."""
    if "elevator" not in path.inputs or "q" not in path.states:
        return None, "the loop has no elevator command or no pitch rate"
    short = path.held(tuple(s for s in ("u", "theta") if s in path.states))
    if not short.stable:
        return None, "the constant-speed loop is not stable: no steady pull-up"
    try:
        if np.linalg.cond(short.A) > 1e12:
            return None, "the constant-speed loop has an integrator: no steady pull-up"
        x = np.linalg.solve(short.A, -np.asarray(short.inputs["elevator"], dtype=float))
    except np.linalg.LinAlgError:
        return None, "the constant-speed loop is singular: no steady pull-up"
    q_ss = float(x[short.states.index("q")])
    return airspeed_mps * q_ss / gravity_mps2, None


def _not_graded(name, why):
    return mode_grade(name, [], [f"not graded: {why}"])


class _StickForceCriterion(Criterion):
    """A stick force measured on the axis's pilot path (once per condition: evaluate and graded_values
    read the same measurement), or the reason there is none (an entry without a Level)."""

    def _measured(self, evidence, spec):
        path = (evidence.pilot_paths or {}).get(self.axis)
        if path is None:
            return None
        return path.memo(("stick_force", self.name), lambda: self._measure(evidence, spec))

    def evaluate(self, evidence, spec):
        m = self._measured(evidence, spec)
        if m is None:
            return None
        if "why" in m:
            return _not_graded(self.name, m["why"])
        return self._grade(m)

    def graded_values(self, evidence, grade, spec):
        m = self._measured(evidence, spec)
        return {} if not m or "why" in m else self._values(m)


class StickForcePerG(_StickForceCriterion):
    name, title, axis = "stick_force_per_g", "Stick force per g (manoeuvring)", "longitudinal"
    source = "MIL-F-8785C 3.2.2.2.1 Table V (unverified)"
    needs = frozenset({"pilot_paths"})
    gating = False
    remedy = "the pitch command gain or the feel system's gradient moves it (Fs/n = gradient / (n per stick degree))"

    def _measure(self, evidence, spec):
        path = (evidence.pilot_paths or {}).get("longitudinal")
        pilot = evidence.pilot
        axis = None if pilot is None else pilot.of("elevator")
        gradient = None if axis is None else axis.stick_force_gradient_n_per_deg
        if path is None:
            return None
        if gradient is None:
            return {"why": NO_GRADIENT.format(axis="pitch")}
        if evidence.airspeed_mps is None or evidence.n_alpha_g_per_rad is None:
            return {"why": "no trim airspeed or n/alpha at this condition"}
        n_per_rad, why = path.memo("stick_per_g", lambda: stick_per_g(path, evidence.airspeed_mps,
                                                                          evidence.gravity_mps2))
        if n_per_rad is None or abs(n_per_rad) < 1e-12:
            return {"why": why or "no load factor per stick"}
        n_per_deg = abs(n_per_rad) * math.pi / 180.0
        n_l = limit_load_factor_g(axis, spec)
        controller = _controller(axis)
        maxima, minima = table_v_bounds_n_per_g(controller, evidence.n_alpha_g_per_rad, n_l)
        return {"value": gradient / n_per_deg, "n_per_stick_deg_g": n_per_deg, "gradient": gradient,
                "maxima": maxima, "minima": minima, "n_l": n_l, "controller": controller,
                "n_alpha": evidence.n_alpha_g_per_rad}

    def _grade(self, m):
        value = m["value"]
        checks = [check_max("stick_force_per_g_n_per_g", value, m["maxima"], " N/g"),
                  check_min("stick_force_per_g_n_per_g", value, m["minima"], " N/g")]
        notes = [f"{m['controller']}, n/alpha = {m['n_alpha']:.4g} g/rad, n_L = {m['n_l']:g} g; {UNVERIFIED_V}"]
        return mode_grade(self.name, checks, notes)

    def _values(self, m):
        return {"stick_force_per_g_n_per_g": m["value"], "stick_force_per_g_lb_per_g": m["value"] / LBF_N,
                "load_factor_per_stick_deg_g": m["n_per_stick_deg_g"], "n_alpha_g_per_rad": m["n_alpha"],
                "limit_load_factor_g": m["n_l"], "level1_min_n_per_g": m["minima"][0], "level1_max_n_per_g": m["maxima"][0]}


class RollStickForce(_StickForceCriterion):
    name, title, axis = "roll_stick_force", "Roll-control force for the roll performance", "lateral"
    source = "MIL-F-8785C 3.3.4 roll-control forces, Table X (unverified)"
    needs = frozenset({"authority", "pilot_paths"})
    gating = False
    remedy = "a higher roll command gain lowers the stick (and force) the roll performance needs"

    def _measure(self, evidence, spec):
        from fcs_design.qualities.authority import pilot_command_rad
        from fcs_design.qualities.criteria.roll_performance import roll_requirement

        path = (evidence.pilot_paths or {}).get("lateral")
        roll = (evidence.authority or {}).get("full_stick_roll")
        if path is None or roll is None:
            return None
        pilot = evidence.pilot
        axis = None if pilot is None else pilot.of("aileron")
        gradient = None if axis is None else axis.stick_force_gradient_n_per_deg
        if gradient is None:
            return {"why": NO_GRADIENT.format(axis="roll")}
        req = roll_requirement(spec)
        if req is None:
            return {"why": f"no roll-performance table for Class {spec.aircraft_class} Category {spec.category}"}
        if "aileron" not in path.inputs or "phi" not in path.states:
            return {"why": "the loop has no aileron command or no bank angle"}
        bank, times, _ = req
        t1 = times[0]
        # full stick in stick degrees (the surface command at a command gain of 1); the path's column has K_c
        full_deg = math.degrees(pilot_command_rad("aileron", path.elements, pilot=pilot))
        phi_t1 = abs(float(path.step("aileron", math.radians(full_deg), np.array([t1]))[0, path.states.index("phi")]))
        full_force = gradient * full_deg
        notes = []
        flown = (roll.get("closed_loop", {}).get("time_to_bank_s") or {}).get(f"{bank:g}")
        fraction = math.radians(bank) / phi_t1 if phi_t1 > 0 else math.inf
        if flown is None or flown > t1 or fraction >= 1.0:
            notes.append(f"full stick does not bank {bank:g} deg in {t1:g} s (flown with the limits: "
                         f"{'not reached' if flown is None else f'{flown:.3g} s'}): the force graded is full stick's, "
                         "less than the need")
            fraction = 1.0
        else:
            surf = roll.get("closed_loop", {}).get("surfaces", {}).get("aileron", {})
            if (surf.get("time_on_position_limit_s") or 0.0) > 0.0 or (surf.get("time_on_rate_limit_s") or 0.0) > 0.0:
                notes.append("the aileron reaches a limit in the full-stick roll: the linear stick fraction is a "
                             "lower bound of the need")
        controller = _controller(axis)
        return {"value": fraction * full_force, "full_force": full_force, "fraction": fraction,
                "maxima": table_x_max_n(controller, spec), "controller": controller, "bank": bank, "t1": t1,
                "notes": notes}

    def _grade(self, m):
        check = check_max("roll_stick_force_n", m["value"], m["maxima"], " N")
        notes = [f"{m['controller']}; the stick for {m['bank']:g} deg in {m['t1']:g} s (3.3.4, Level 1): "
                 f"{m['fraction']:.3g} of full stick; {UNVERIFIED_X}"] + m["notes"]
        return mode_grade(self.name, [check], notes)

    def _values(self, m):
        return {"roll_stick_force_n": m["value"], "roll_stick_force_lb": m["value"] / LBF_N,
                "full_stick_force_n": m["full_force"], "stick_fraction": m["fraction"], "level1_max_n": m["maxima"][0]}

