"""Stability margins: a stable closed loop with 6 dB of gain, 45 deg of phase and a disk
margin of 2/3 on every loop broken at its surface.

MIL-F-9490D 3.1.3.6 (Table I, the margins of a flight-control mode at the frequencies
from 0.06 Hz up) sets one boundary, not three Levels: the criterion grades a loop that
keeps it Level 1 and one that does not "worse than Level 3" (4), and decides ``ready``
(not the condition's modal Level). The margins themselves are computed by
:mod:`fcs_design.qualities.margins`, which decides the closed loop's stability first: a
loop whose closed loop is unstable fails here whatever its margins read.

The checks, each normalised by its requirement:

* ``closed_loop_unstable_poles``: the right-half-plane poles of 1/(1 + L) (0 required);
* ``gain_increase_margin_db``: the upward gain margin (≥ 6 dB);
* ``gain_reduction_margin_db``: graded as a positive reduction (≥ 6 dB) where a phase
  crossover has |L| > 1 (an unstable airframe, a conditionally stable loop);
* ``phase_margin_deg``: the magnitude of python-control's signed phase margin (≥ 45°);
* ``disk_margin``: the balanced disk margin over 0.06 Hz up (≥ 2/3, the disk of ±6 dB:
  :data:`fcs_design.qualities.margins.REQUIRED_DISK_MARGIN`; no specification text giving a
  disk-margin requirement was found, see that module).
"""

from __future__ import annotations

import math

from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3, Check, mode_grade
from fcs_design.qualities.margins import REQUIRED_DISK_MARGIN

__all__ = ["StabilityMargins", "GAIN_MARGIN_DB", "PHASE_MARGIN_DEG", "DISK_MARGIN"]

GAIN_MARGIN_DB, PHASE_MARGIN_DEG, DISK_MARGIN = 6.0, 45.0, REQUIRED_DISK_MARGIN


def _check(parameter, value, bound, met):
    margin = math.inf if value is None else (value - bound) / bound
    level = 1 if met else WORSE_THAN_LEVEL_3
    return Check(parameter, value, level, f"{parameter} >= {bound:g}", margin, bound, None)


def _stability_check(loop, m):
    """0 right-half-plane poles required: the margin is infinite when stable, −(count) when not."""
    n = m.closed_loop_unstable_poles
    return Check(f"{loop}.closed_loop_unstable_poles", n, 1 if n == 0 else WORSE_THAN_LEVEL_3,
                 f"{loop}.closed_loop_unstable_poles = 0 (by {m.stability_method})",
                 math.inf if n == 0 else -float(n), None, 0.0)


class StabilityMargins(Criterion):
    name, title, axis = "stability_margins", "Stability margins", None
    source = ("MIL-F-9490D 3.1.3.6 Table I (6 dB, 45 deg from 0.06 Hz up); disk margin 2/3 = the balanced "
              "disk of +-6 dB (Seiler, Packard & Gahinet 2020; no specification text found)")
    needs = frozenset({"margins"})
    # its design expression is not a modal row: the pole-matching designer keeps each broken
    # loop out of a return-difference disk (fcs_design.design.margin_constraints)
    designed = "posed (return-difference disks, design.stability_margins.designed)"

    def evaluate(self, evidence, spec):
        if not evidence.margins:
            return None
        checks, notes = [], []
        for loop, m in evidence.margins.items():
            failed = {kind: any(f"{kind} margin" in f for f in m.failures)
                      for kind in ("gain", "gain-reduction", "phase", "disk")}
            checks.append(_stability_check(loop, m))
            checks.append(_check(f"{loop}.gain_increase_margin_db", m.gain_increase_margin_db, GAIN_MARGIN_DB,
                                 not failed["gain"]))
            if m.gain_reduction_margin_db is not None:     # graded as a positive reduction [dB]
                checks.append(_check(f"{loop}.gain_reduction_margin_db", -m.gain_reduction_margin_db,
                                     GAIN_MARGIN_DB, not failed["gain-reduction"]))
            checks.append(_check(f"{loop}.phase_margin_deg", None if m.phase_margin_deg is None
                                 else abs(m.phase_margin_deg), PHASE_MARGIN_DEG, not failed["phase"]))
            checks.append(_check(f"{loop}.disk_margin", m.disk_margin, DISK_MARGIN, not failed["disk"]))
            notes.extend(f"{loop}: {f}" for f in m.failures)
        level = 1 if all(m.ok for m in evidence.margins.values()) else WORSE_THAN_LEVEL_3
        return mode_grade(self.name, checks, notes, level if level > 1 else None)
