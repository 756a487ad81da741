"""Roll-ratchet guard for Class IV: a ceiling on how fast the closed-loop roll mode may be.

No precise numerical requirement was found in the sources searched: MIL-F-8785C has no
minimum T_R, and MIL-STD-1797A's roll-sensitivity requirement (4.5.8.x, roll response to
roll-control force) is written in roll rate per pound of stick force, which needs a
stick-force gradient the problem does not declare. What the literature does give is
where roll ratchet lives: a high-frequency roll oscillation of the pilot-aircraft
system "of about 16 rad/s" (Hess, *A theory for the roll-ratchet phenomenon in high
performance aircraft*, AIAA 97-3498, 1997, quoting the NT-33A / YF-16 reports), made
likely by a fast roll mode with a sensitive stick.

The rule chosen, documented and conservative: the closed-loop roll-mode root 1/T_R stays
at or below 10 rad/s (T_R >= 0.1 s) for Level 1 — a factor 1.6 below the ratchet
frequency — and below 16 rad/s (T_R >= 0.0625 s) for Level 2; faster is Level 3. It is
graded for Class IV only, on by default, on the closed loop's roll mode (a coupled
roll-spiral is not graded). It is reported beside the Levels and **does not gate**
``ready``: it is this toolkit's rule, not a specification's.

Designed for: where the roll root sits is a handling-qualities decision, so the rule is
posed (``roll_ratchet``: 1/T_R at most 10 rad/s less the design margin, 1/(0.1 s × (1 +
margin))) in place of the pole-matching designer's former cap of the roll root at half the
aileron actuator's rate (:mod:`fcs_design.design.pole_matching`).
"""

from __future__ import annotations

from fcs_design.qualities.criteria._tables import check_min
from fcs_design.qualities.criteria.base import Criterion, DesignRequirement
from fcs_design.qualities.flying_qualities import mode_grade

__all__ = ["RollRatchetGuard", "ROLL_TIME_CONSTANT_MIN_S"]

ROLL_TIME_CONSTANT_MIN_S = (0.1, 1.0 / 16.0, None)     # Levels 1, 2, 3


class RollRatchetGuard(Criterion):
    name, title, axis = "roll_ratchet", "Roll-ratchet guard (fast roll mode)", "lateral"
    source = "chosen rule: 1/T_R <= 10 rad/s, below the ~16 rad/s roll ratchet (Hess, AIAA 97-3498)"
    needs = frozenset({"modes", "pilot_paths"})
    gating = False

    def applies(self, spec):
        return spec.aircraft_class == "IV"

    def requirements(self):
        return (DesignRequirement("roll_ratchet", "lateral", "roll-mode root 1/T_R, roll-ratchet ceiling",
                                  "roll_rate", -1,
                                  lambda t: 1.0 / (ROLL_TIME_CONSTANT_MIN_S[0] * (1.0 + t.margin)),
                                  lambda t: 1.0 / ROLL_TIME_CONSTANT_MIN_S[0]),)

    def evaluate(self, evidence, spec):
        modes = evidence.lateral_modes
        if modes is None or evidence.pilot_paths is None or "lateral" not in evidence.pilot_paths:
            return None
        roll = modes.roll_subsidence
        if modes.roll_spiral is not None or roll is None or roll.time_constant_s is None:
            return mode_grade(self.name, [], ["no roll subsidence with a time constant: not graded"])
        check = check_min("time_constant_s", float(roll.time_constant_s), ROLL_TIME_CONSTANT_MIN_S, " s")
        return mode_grade(self.name, [check], [f"1/T_R = {1.0 / roll.time_constant_s:.4g} rad/s"])
