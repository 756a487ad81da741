"""Reading a mode for grading: growth rate, time to double, shape notes, ζω (shared by the modal criteria)."""

from __future__ import annotations

import math

__all__ = ["growth_rate", "time_to_double", "shape_note", "zeta_omega", "uncoupled_lateral_mode", "COUPLED"]

COUPLED = "roll and spiral coupled into one oscillation: graded as roll_spiral (3.3.1.4)"


def uncoupled_lateral_mode(evidence, name, label):
    """(the lateral mode ``name``, None), or (None, the grade saying why there is none to grade).

    For the roll and spiral criteria: absent with the lateral axis, carried by the
    roll-spiral criterion where the two have coupled, or not identified.
    """
    from fcs_design.qualities.flying_qualities import absent_grade

    modes = evidence.lateral_modes
    if modes is None:
        return None, absent_grade(name, "lateral-directional modes not given: not graded")
    if modes.roll_spiral is not None:
        return None, absent_grade(name, COUPLED)
    mode = getattr(modes, name)
    if mode is None:
        return None, absent_grade(name, f"{label} not identified: not graded")
    return mode, None


def growth_rate(mode):
    return max((complex(e).real for e in mode.eigenvalues), default=-math.inf)


def time_to_double(mode):
    if mode.time_to_double_s is not None:
        return float(mode.time_to_double_s)
    sigma = growth_rate(mode)
    return math.log(2.0) / sigma if sigma > 0 else math.inf


def shape_note(mode, label):
    notes = [mode.note]
    if mode.shape == "split":
        notes.append(f"{label} split into two real roots: graded on its damping ratio "
                     f"({'n/a' if mode.damping_ratio is None else f'{mode.damping_ratio:.4g}'}) "
                     "and sqrt(lambda1*lambda2) as its natural frequency")
    return notes


def zeta_omega(mode):
    if mode.damping_ratio is not None and mode.natural_frequency_radps is not None:
        return mode.damping_ratio * mode.natural_frequency_radps
    return None
