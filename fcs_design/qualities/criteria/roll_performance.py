"""Roll performance: the time to bank a given angle with full stick, MIL-F-8785C 3.3.4.

Flown, not inferred: the ``full_stick_roll`` of :mod:`fcs_design.qualities.authority`
(a full lateral-stick step from the trimmed condition, the actuators' position and rate
limits acting, the closed loop delivering the pilot's input as it does) is timed to the
bank angle of the requirement, and graded against its time at each Level.

The tables (time [s] to achieve the bank angle change, Levels 1 / 2 / 3):

* Classes I, II-L, II-C: MIL-F-8785C 3.3.4, **Table IXa** (Roll performance for Class I
  and II airplanes), as transcribed in a public third-party reading of the specification
  (the OCR'd copies searched were not legible at that page): Class I 60 deg in 1.3 / 1.7
  / 2.6 s (A), 60 deg in 1.7 / 2.5 / 3.4 s (B), 30 deg in 1.3 / 1.8 / 2.6 s (C); II-L 45
  deg in 1.4 / 1.9 / 2.8 s (A), 1.9 / 2.8 / 3.8 s (B), 30 deg in 1.8 / 2.5 / 3.6 s (C);
  II-C as II-L in A and B, 25 deg in 1.0 / 1.5 / 2.0 s (C).
* Class III: **not found** (its table was not in the sources searched): not graded, said.
* Class IV: the specification's Class IV tables (3.3.4.1, by speed range VL / L / M / H,
  and those for Flight Phases CO and GA) **were not found** in the sources searched. The
  row applied is the medium-speed one as it is commonly quoted — 90 deg in 1.3 / 1.7 /
  2.6 s in Category A (the issue's "1.3 s to 90 deg for Class IV Category A, Level 1"),
  90 deg in 1.7 / 2.5 / 3.4 s in Category B, 30 deg in 1.0 / 1.3 / 2.0 s in Category C —
  **unverified**, and applied to Flight Phases CO and GA too (their own tables, which
  ask for 360 deg rolls at some speeds, unread). Each grade says so in its note.

Gating: roll performance decides whether the pilot can bank the aircraft as the mission
needs; it gates ``ready`` where its table row is verified (Classes I and II). On an
unverified row (Class IV) it is graded, reported and said in a ``warning:`` line, not
gating, as every criterion whose bounds could not be verified. A roll that does not reach
the angle within the manoeuvre (6 s) is worse than Level 3.
"""

from __future__ import annotations

from fcs_design.qualities.criteria._tables import check_max
from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import mode_grade

__all__ = ["RollPerformance", "ROLL_PERFORMANCE", "roll_requirement", "grade_roll_performance"]

# (class, category) -> (bank angle [deg], (time at Level 1, 2, 3) [s], verified source)
ROLL_PERFORMANCE = {
    ("I", "A"): (60.0, (1.3, 1.7, 2.6), True), ("I", "B"): (60.0, (1.7, 2.5, 3.4), True),
    ("I", "C"): (30.0, (1.3, 1.8, 2.6), True),
    ("II-L", "A"): (45.0, (1.4, 1.9, 2.8), True), ("II-L", "B"): (45.0, (1.9, 2.8, 3.8), True),
    ("II-L", "C"): (30.0, (1.8, 2.5, 3.6), True),
    ("II-C", "A"): (45.0, (1.4, 1.9, 2.8), True), ("II-C", "B"): (45.0, (1.9, 2.8, 3.8), True),
    ("II-C", "C"): (25.0, (1.0, 1.5, 2.0), True),
    ("IV", "A"): (90.0, (1.3, 1.7, 2.6), False), ("IV", "B"): (90.0, (1.7, 2.5, 3.4), False),
    ("IV", "C"): (30.0, (1.0, 1.3, 2.0), False),
}

UNVERIFIED = ("Class IV row as commonly quoted (MIL-F-8785C 3.3.4.1, medium speed range); the "
              "specification's Class IV tables were not found in the sources searched: unverified")


def roll_requirement(spec):
    """(bank [deg], (t1, t2, t3) [s], note) for the spec, or None where no table was found."""
    row = ROLL_PERFORMANCE.get((spec.aircraft_class, spec.category))
    if row is None:
        return None
    bank, times, verified = row
    note = None if verified else UNVERIFIED
    if spec.aircraft_class == "IV" and spec.flight_phase in ("CO", "GA"):
        note = (f"{UNVERIFIED}; Flight Phase {spec.flight_phase}'s own table (3.3.4.1) not found: "
                f"graded on the Category {spec.category} row")
    return bank, times, note


def grade_roll_performance(roll, spec, name="roll_performance"):
    """Grade a ``full_stick_roll`` authority record (its ``closed_loop`` times to bank)."""
    req = roll_requirement(spec)
    if req is None:
        return mode_grade(name, [], [f"no roll-performance table for Class {spec.aircraft_class} "
                                     f"Category {spec.category} was found: not graded"])
    bank, times, note = req
    t = (roll.get("closed_loop", {}).get("time_to_bank_s") or {}).get(f"{bank:g}")
    notes = [note, f"full stick = {roll.get('command_deg')} deg of {roll.get('surface', 'aileron')}"]
    if t is None:
        notes.append(f"{bank:g} deg not reached within the {roll.get('duration_s')} s manoeuvre")
    check = check_max(f"time_to_bank_{bank:g}deg_s", t, times, " s")
    return mode_grade(name, [check], notes)


class RollPerformance(Criterion):
    name, title, axis = "roll_performance", "Roll performance (full stick, limits)", "lateral"
    source = "MIL-F-8785C 3.3.4 Table IXa (Classes I-II); Class IV rows unverified"
    needs = frozenset({"authority"})
    gating = True
    report_parameters = ()

    def gates(self, spec):
        row = ROLL_PERFORMANCE.get((spec.aircraft_class, spec.category))
        return row is not None and row[2]

    def evaluate(self, evidence, spec):
        roll = (evidence.authority or {}).get("full_stick_roll")
        if roll is None:
            return None
        return grade_roll_performance(roll, spec, self.name)

    def values(self, evidence, grade):
        roll = (evidence.authority or {}).get("full_stick_roll") or {}
        times = roll.get("closed_loop", {}).get("time_to_bank_s") or {}
        return {f"time_to_bank_{k}deg_s": v for k, v in times.items()}
