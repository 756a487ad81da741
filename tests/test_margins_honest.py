"""Honest margins: closed-loop stability decided inside the margin routine, and the gain,
phase, delay and disk margins equal python-control 0.10.2's on loops that include unstable
closed loops, unstable airframes, conditionally stable loops and exact delays.

python-control's numbers are its own: ``stability_margins(returnall=True)`` gives every
crossover, its selection (the gain margin nearest 0 dB, the phase margin smallest in
magnitude) is applied to those within the band the margins are graded on (0.06 Hz up);
``disk_margins`` is evaluated on a fine grid of that band with our minimum's frequency added.
The closed loop's stability is checked against the poles of ``control.feedback(L)`` (with a
Padé approximant of the delay from ``control.pade``).
"""

import math

import numpy as np
import pytest

from fcs_design.qualities.margins import MIN_FREQUENCY_RADPS, REQUIRED_DISK_MARGIN, loop_margins



class _Control:
    """python-control, imported at its first use (a declared dependency: its absence fails
    these tests, never skips them). Importing it takes about 2 s of CPU, which each
    pytest-xdist worker would pay while collecting this file, also the one not running it."""

    def __getattr__(self, name):
        if name.startswith("_"):       # pytest's collection probes (__test__, __wrapped__, ...): not python-control's
            raise AttributeError(name)
        import control

        return getattr(control, name)


control = _Control()

FINE = np.logspace(-3.0, 3.5, 4000)


def tf_loop(num, den):
    """(A, B, C) of the strictly proper num/den (python-control's realisation)."""
    sys = control.ss(control.tf(num, den))
    assert np.allclose(sys.D, 0.0)
    return np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C)


def cubic(k):
    return tf_loop([k], np.poly([-1.0, -1.0, -1.0]))


# (name, (num, den), delay [s]): 21 loops
LOOPS = [
    ("60/(s+1)^3, unstable closed loop", ([60.0], np.poly([-1, -1, -1])), 0.0),
    ("2/(s+1)^3", ([2.0], np.poly([-1, -1, -1])), 0.0),
    ("10/(s+1)^3, unstable", ([10.0], np.poly([-1, -1, -1])), 0.0),
    ("3/(s-1), unstable airframe", ([3.0], [1.0, -1.0]), 0.0),
    ("0.5/(s-1), unstable closed loop", ([0.5], [1.0, -1.0]), 0.0),
    ("conditionally stable", (np.polymul([30.0], np.poly([-1.0, -1.0])),
                              np.polymul(np.poly([-0.2, -0.2, -0.2]), np.poly([-20.0, -20.0]))), 0.0),
    ("conditionally stable, gain too low", (np.polymul([0.5], np.poly([-1.0, -1.0])),
                                            np.polymul(np.poly([-0.2, -0.2, -0.2]), np.poly([-20.0, -20.0]))), 0.0),
    ("resonance", ([4.0 * 9.0], np.polymul([1.0, 0.3, 9.0], [1.0, 2.0])), 0.0),
    ("rate damper with lead", ([40.0, 0.0], np.poly([-0.5 + 3j, -0.5 - 3j, -20.0])), 0.0),
    ("unstable short period", ([40.0, 20.0], np.polymul(np.poly([1.5, -4.0]), [1.0, 20.0])), 0.0),
    ("unstable oscillatory airframe", ([30.0, 10.0], np.polymul(np.poly([0.3 + 2j, 0.3 - 2j]), [1.0, 13.0])), 0.0),
    ("2/(s+1)^3, 0.1 s delay", ([2.0], np.poly([-1, -1, -1])), 0.1),
    ("2/(s+1)^3, 2 s delay, unstable", ([2.0], np.poly([-1, -1, -1])), 2.0),
    ("2/(s-1), 0.1 s delay", ([2.0], [1.0, -1.0]), 0.1),
    ("2/(s-1), 0.8 s delay, unstable", ([2.0], [1.0, -1.0]), 0.8),
    ("resonance, 0.05 s delay", ([4.0 * 9.0], np.polymul([1.0, 0.3, 9.0], [1.0, 2.0])), 0.05),
    ("60/(s+1)^3, 0.02 s delay, unstable", ([60.0], np.poly([-1, -1, -1])), 0.02),
    ("unstable short period, 0.03 s delay", ([40.0, 20.0], np.polymul(np.poly([1.5, -4.0]), [1.0, 20.0])), 0.03),
    ("2/(s(s+1)), 0.1 s delay (a pole at the origin)", ([2.0], [1.0, 1.0, 0.0]), 0.1),
    ("2/(s(s+1)), 1.5 s delay, unstable", ([2.0], [1.0, 1.0, 0.0]), 1.5),
    ("s/(s²+4), 1 s delay: undamped, unstable", ([1.0, 0.0], [1.0, 0.0, 4.0]), 1.0),
]


def reference(A, B, C, delay, ours):
    """python-control's margins of L = C (sI − A)⁻¹ B e^{−s delay}, selected on the band."""
    sys = control.ss(A, B, C, np.zeros((1, 1)))
    if delay:
        L = np.asarray(sys(1j * FINE)).ravel() * np.exp(-1j * FINE * delay)
        gm, pm, _, wpc, wgc, _ = control.stability_margins(control.frd(L, FINE), returnall=True)
        # disk_margins takes state space only: the delay as a [10/10] Padé approximant, exact in
        # phase well past the frequencies where the disk margin's minimum is
        num, den = control.pade(delay, 10)
        disk_sys = sys * control.ss(control.tf(num, den))
    else:
        gm, pm, _, wpc, wgc, _ = control.stability_margins(sys, returnall=True)
        disk_sys = sys
    disk_w = np.unique(np.concatenate([FINE[FINE >= MIN_FREQUENCY_RADPS], [MIN_FREQUENCY_RADPS,
                                                                           ours.disk_frequency_radps]]))
    gm, pm, wpc, wgc = (np.atleast_1d(np.asarray(x, dtype=float)) for x in (gm, pm, wpc, wgc))
    # the crossovers graded: from 0.06 Hz up, on the grid's range, where |L| is not negligible
    g_keep = (wpc >= MIN_FREQUENCY_RADPS) & (wpc <= FINE[-1]) & (gm < 1e6)
    p_keep = (wgc >= MIN_FREQUENCY_RADPS) & (wgc <= FINE[-1])
    gm, wpc, pm, wgc = gm[g_keep], wpc[g_keep], pm[p_keep], wgc[p_keep]
    out = {"gm_db": None, "w_gm": None, "pm": None, "wc": None, "delay": None}
    if gm.size:                                   # python-control's choice: nearest 0 dB
        i = int(np.argmin(np.abs(np.log(gm))))
        out["gm_db"], out["w_gm"] = 20.0 * math.log10(gm[i]), wpc[i]
    if pm.size:                                   # python-control's choice: smallest |PM|
        i = int(np.argmin(np.abs(pm)))
        out["pm"], out["wc"] = pm[i], wgc[i]
        out["delay"] = float(np.min(np.radians(np.mod(pm, 360.0)) / wgc))
    dm, dgm, dpm = control.disk_margins(disk_sys, disk_w, skew=0.0)
    out["disk"], out["disk_gm"], out["disk_pm"] = float(dm), float(dgm), float(dpm)
    # closed-loop poles: control.feedback, with a Padé approximant of the delay
    if delay:
        num, den = control.pade(delay, 10)
        sys = sys * control.tf(num, den)
    out["unstable"] = int(np.sum(np.real(control.feedback(sys, 1).poles()) > 1e-9))
    return out


@pytest.mark.parametrize("name, tf, delay", LOOPS, ids=[x[0] for x in LOOPS])
def test_margins_are_python_controls(name, tf, delay):
    A, B, C = tf_loop(*tf)
    ours = loop_margins(A, B, C, "pitch", "elevator", delay_s=delay)
    ref = reference(A, B, C, delay, ours)
    rel = 1e-4 if delay else 1e-7
    assert ours.closed_loop_unstable_poles == ref["unstable"]
    assert ours.stability_method == ("eigenvalues" if not delay else "pade" if np.any(
        np.abs(np.linalg.eigvals(A).real) < 1e-9) else "nyquist")
    assert ours.closed_loop_stable is (ref["unstable"] == 0)
    if ref["unstable"]:
        assert not ours.ok and "closed loop unstable" in ours.failures[0]
    for mine, theirs in ((ours.gain_margin_db, ref["gm_db"]), (ours.gain_margin_frequency_radps, ref["w_gm"]),
                         (ours.phase_margin_deg, ref["pm"]), (ours.crossover_radps, ref["wc"]),
                         (ours.delay_margin_s, ref["delay"])):
        assert (mine is None) == (theirs is None)
        if mine is not None:
            assert mine == pytest.approx(theirs, rel=rel, abs=1e-6)
    disk_rel = 1e-5 if delay else 1e-9
    assert ours.disk_margin == pytest.approx(ref["disk"], rel=disk_rel)
    if ref["disk"] < 2.0:
        assert ours.disk_gain_margin_db == pytest.approx(ref["disk_gm"], rel=disk_rel)
        assert ours.disk_phase_margin_deg == pytest.approx(ref["disk_pm"], rel=disk_rel)
    assert ours.disk_frequency_radps >= MIN_FREQUENCY_RADPS


def test_the_cubic_of_the_issue_is_unstable_and_says_so():
    """L = 60/(s+1)³: closed-loop poles at +0.96 ± 3.39j; python-control: −17.5 dB, −45.6°."""
    A, B, C = cubic(60.0)
    m = loop_margins(A, B, C, "pitch", "elevator")
    gm, pm, _, wpc, wgc, _ = control.stability_margins(control.ss(A, B, C, np.zeros((1, 1))))
    assert m.gain_margin_db == pytest.approx(20.0 * math.log10(gm), rel=1e-9)
    assert m.gain_margin_db == pytest.approx(-17.50, abs=0.01)
    assert m.phase_margin_deg == pytest.approx(pm, rel=1e-9) and m.phase_margin_deg < 0.0
    assert m.closed_loop_unstable_poles == 2 and not m.closed_loop_stable and not m.ok
    assert m.failures[0].startswith("pitch loop (broken at the elevator): closed loop unstable, 2 poles")
    # the exact delay margin: ((∠L + 180°) mod 360°)/ωc, the lag to reach −1 (not |PM|/ωc)
    assert m.delay_margin_s == pytest.approx(math.radians(pm % 360.0) / wgc, rel=1e-9)
    assert m.delay_margin_s > math.radians(abs(pm)) / wgc


def test_a_crossover_with_phase_lead_has_a_negative_margin_and_its_delay_margin_is_the_lag_to_minus_one():
    """L = 40 s/((s + 0.5)² + 9)/(s + 20): a rate loop crossing |L| = 1 twice about its resonance,
    first with phase lead (python-control: PM = ∠L − 180° < 0, the loop 233° of lag from −1)."""
    A, B, C = tf_loop(*LOOPS[8][1])
    m = loop_margins(A, B, C, "yaw", "rudder")
    assert len(m.crossovers_radps) == 2 and m.closed_loop_stable and m.ok
    lags = []
    for w in m.crossovers_radps:
        L = complex((C @ np.linalg.solve(1j * w * np.eye(3) - A, B))[0, 0])
        assert abs(L) == pytest.approx(1.0, rel=1e-9)
        lags.append(math.radians((math.degrees(math.atan2(L.imag, L.real)) + 180.0) % 360.0) / w)
    assert m.delay_margin_s == pytest.approx(min(lags), rel=1e-9)
    pms = control.stability_margins(control.ss(A, B, C, np.zeros((1, 1))), returnall=True)[1]
    assert min(pms) < -90.0                             # the lead crossover, signed as python-control gives it
    assert m.phase_margin_deg == pytest.approx(pms[np.argmin(np.abs(pms))], rel=1e-9)


def test_the_disk_margin_is_graded_over_the_band_only():
    """A low-frequency dip of 2|1+L|/|1−L| below 0.06 Hz is not the disk margin, and the
    requirement is the balanced disk of ±6 dB: α = 2(2 − 1)/(2 + 1)."""
    assert REQUIRED_DISK_MARGIN == pytest.approx(2.0 * (10 ** 0.3 - 1.0) / (10 ** 0.3 + 1.0))
    assert 20.0 * math.log10((1 + REQUIRED_DISK_MARGIN / 2) / (1 - REQUIRED_DISK_MARGIN / 2)) == pytest.approx(6.0)
    # L = 0.9 (s² + 0.01)/((s + 0.05)² + 0.01)... : near −1 only at 0.1 rad/s (below the band)
    A, B, C = tf_loop([-0.95, 0.0, -0.95 * 0.01], np.polymul([1.0, 0.02, 0.01], [1.0, 5.0]) * [1, 1, 1, 1])
    m = loop_margins(A, B, C, "pitch", "elevator")
    w = np.logspace(-3, 3.5, 20001)
    L = np.array([(C @ np.linalg.solve(1j * x * np.eye(3) - A, B))[0, 0] for x in w])
    ratio = 2 * np.abs(1 + L) / np.abs(1 - L)
    assert ratio.min() < m.disk_margin
    assert m.disk_margin == pytest.approx(ratio[w >= MIN_FREQUENCY_RADPS].min(), rel=1e-3)
    assert m.disk_frequency_radps >= MIN_FREQUENCY_RADPS
    low = loop_margins(A, B, C, "pitch", "elevator", min_frequency_radps=0.0)
    assert low.disk_margin == pytest.approx(ratio.min(), rel=1e-3)
    if low.disk_margin < REQUIRED_DISK_MARGIN:
        assert any("disk margin" in f for f in low.failures)


def test_the_criterion_grades_stability_and_the_disk_margin():
    from fcs_design.qualities.criteria import Evidence, registered_criterion

    crit = registered_criterion("stability_margins")
    stable, unstable = (loop_margins(*cubic(k), "pitch", "elevator") for k in (2.0, 60.0))
    g = crit.evaluate(Evidence(margins={"pitch": stable}), None)
    assert g.level == 1
    names = {c.parameter for c in g.checks}
    assert {"pitch.closed_loop_unstable_poles", "pitch.disk_margin", "pitch.phase_margin_deg",
            "pitch.gain_increase_margin_db"} <= names
    g = crit.evaluate(Evidence(margins={"pitch": unstable}), None)
    assert g.level == 4
    check = next(c for c in g.checks if c.parameter == "pitch.closed_loop_unstable_poles")
    assert check.value == 2 and check.level == 4 and check.margin < 0.0
    assert "closed loop unstable" in g.note
