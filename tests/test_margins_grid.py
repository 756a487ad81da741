"""The margins' coarse grid and its refinements: cases a plain coarse log grid gets wrong.

The margins are evaluated on a coarse log grid plus points about every lightly damped
pole, zero and closed-loop pole (and, with a delay, linear points), then refined on the
exact response: crossovers by root finding, the disk margin by golden section. Each case
here has its answer between the coarse log grid's points, and a known or brute-force value.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from fcs_design.qualities import margins as mg


def second_order(k, zeta, wn):
    """L = k wn²/(s² + 2ζ wn s + wn²) as (A, B, C)."""
    A = np.array([[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]])
    return A, np.array([[0.0], [1.0]]), np.array([[k * wn * wn, 0.0]])


def ratio(L):
    return 2.0 * np.abs(1.0 + L) / np.abs(1.0 - L)


@pytest.mark.parametrize("delay", [0.0, 0.004])
def test_a_sharp_disk_margin_dip_is_the_brute_force_minimum(delay):
    """L = wn²/(s² + 0.004 wn s + wn²): 1 + L has roots of damping 0.0014 at √2 wn, where
    L sweeps past −1 within a few thousandths of a rad/s (with a delay too, the dip moved)."""
    A, B, C = second_order(1.0, 0.002, 5.0)
    m = mg.loop_margins(A, B, C, "pitch", "elevator", delay)
    w = np.linspace(6.9, 7.25, 2_000_001)                    # around √2 · 5 = 7.07, step 1.75e-7
    L = 25.0 / ((1j * w) ** 2 + 0.02j * w + 25.0) * np.exp(-1j * w * delay)
    f = ratio(L)
    assert m.disk_margin == pytest.approx(f.min(), rel=1e-6)
    assert m.disk_margin <= f.min() * (1.0 + 1e-12)
    assert m.disk_frequency_radps == pytest.approx(w[np.argmin(f)], abs=1e-6)
    # the coarse log grid alone is far off: the case needs the refinement
    Lb = mg._response(A, B, C, mg._BASE_GRID) * np.exp(-1j * mg._BASE_GRID * delay)
    assert ratio(Lb).min() > 1.15 * m.disk_margin


def test_a_resonant_peak_just_above_one_has_both_crossovers():
    """L = k wn²/(s² + 2ζ wn s + wn²), ζ = 0.001, peak k/2ζ = 1.5: |L| = 1 at two frequencies
    0.1 % apart, both inside one cell of the coarse grid (where |L| < 1 at every point)."""
    k, zeta, wn = 0.003, 0.001, 3.0
    A, B, C = second_order(k, zeta, wn)
    c = 1.0 - 2.0 * zeta ** 2
    x = wn ** 2 * (c + np.array([-1.0, 1.0]) * math.sqrt(c * c - (1.0 - k * k)))   # ω² where |L| = 1
    exact = np.sqrt(x)
    m = mg.loop_margins(A, B, C, "pitch", "elevator")
    assert np.allclose(m.crossovers_radps, exact, rtol=1e-10)
    L = k * wn ** 2 / (wn ** 2 - exact ** 2 + 2j * zeta * wn * exact)
    pm = np.abs((np.degrees(np.angle(L)) % 360.0) - 180.0)
    assert m.phase_margin_deg == pytest.approx(pm.min(), abs=1e-7)
    assert np.all(np.abs(mg._response(A, B, C, mg._BASE_GRID)) < 1.0)


def test_a_narrow_notch_below_one_has_both_crossovers():
    """L = 100 (s² + 2ζ wz s + wz²)/((s + 0.1)² (1 + s/1000)), ζ = 0.001, wz = 4: |L| ≫ 1 but
    for the notch, which dips to 0.8 and crosses |L| = 1 twice within 0.5 % of wz: a lightly
    damped zero the grid must resolve. Reference: python-control on the state space (exact)."""
    import control

    zeta, wz = 0.001, 4.0
    num = 100.0 * np.array([1.0, 2.0 * zeta * wz, wz * wz])
    den = np.polymul(np.polymul([1.0, 0.1], [1.0, 0.1]), [1.0 / 1000.0, 1.0])
    sys = control.ss(control.tf(num, den))
    A, B, C = (np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C))
    ours = mg._system_crossings([(A, B, C)], 0.0)[0]
    _, pm, _, _, wgc, _ = (np.atleast_1d(np.asarray(x, dtype=float))
                           for x in control.stability_margins(sys, returnall=True))
    kept = wgc <= mg._HIGH_RADPS
    assert kept.sum() == 2 and np.all(np.abs(wgc[kept] - wz) < 0.02 * wz)
    assert np.allclose(np.sort(ours[3]), np.sort(wgc[kept]), rtol=1e-9)
    assert np.allclose(np.sort(ours[1]), np.sort(pm[kept]), atol=1e-6)
    near = mg._BASE_GRID[np.abs(mg._BASE_GRID - wz) < 0.1 * wz]
    assert np.all(np.abs(mg._response(A, B, C, near)) > 1.0)


def test_a_long_delay_has_every_phase_crossover_up_to_the_grid_top():
    """L = 50 e^{−0.2 s}/(s + 1): ∠L = −180° where atan ω + 0.2 ω = (2m + 1)π, 2π/0.2 = 31 rad/s
    apart, closer than the coarse log grid's step above 600 rad/s; gm = |jω + 1|/50 at each."""
    tau, k = 0.2, 50.0
    A, B, C = np.array([[-1.0]]), np.array([[1.0]]), np.array([[k]])
    gm, _, wpc, _, *_ = mg._system_crossings([(A, B, C)], tau)[0]
    phase = lambda w: math.atan(w) + tau * w                     # noqa: E731
    exact, m_ = [], 0
    while True:
        target = (2 * m_ + 1) * math.pi
        if phase(mg._HIGH_RADPS) < target:
            break
        exact.append(brentq(lambda w: phase(w) - target, 1e-6, mg._HIGH_RADPS, xtol=1e-14))
        m_ += 1
    assert len(exact) > 90 and len(wpc) == len(exact)
    assert np.allclose(np.sort(wpc), exact, rtol=1e-11)
    assert np.allclose(np.sort(gm), np.hypot(exact, 1.0) / k, rtol=1e-10)
    steps = np.diff(mg._BASE_GRID)
    assert steps[-1] > 2.0 * math.pi / tau                      # the log grid alone would skip some


def test_disk_brackets_take_an_interval_whose_chord_passes_near_minus_one():
    """Both ends of the interval (2, 3) look ordinary (ratio 1.66), but L sweeps from −1 + 3j
    to −1 − 3j between them: the chord passes through −1, the ratio there could be 0, below
    the grid minimum 0.67 at ω = 5: that interval is searched too (and no other but the
    grid minimum's)."""
    W = np.array([[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]])
    L = np.array([[0.01, -1.0 + 3j, -1.0 - 3j, 0.01, -0.5, 0.01]])
    f = ratio(L)
    alpha = f.min(axis=1)
    assert np.argmin(f[0]) == 4 and f[0, 1] > alpha[0] and f[0, 2] > alpha[0]
    j, lo, hi = mg._disk_brackets(W, L, f, alpha)
    brackets = set(zip(j.tolist(), lo.tolist(), hi.tolist()))
    assert (0, 2.0, 3.0) in brackets                     # the chord through −1
    assert (0, 4.0, 6.0) in brackets                     # the grid minimum between its neighbours
    assert len(brackets) == 2


def test_the_chord_ratio_is_the_minimum_along_the_chord():
    # 64 random chords against 200001 points along each (was 200 chords: the brute-force
    # array of 200001 x 200 complex values, 0.6 GB and about 3 s of CPU)
    rng = np.random.default_rng(5)
    L0 = rng.normal(size=64) + 1j * rng.normal(size=64)
    L1 = rng.normal(size=64) + 1j * rng.normal(size=64)
    t = np.linspace(0.0, 1.0, 200001)[:, None]
    brute = ratio(L0 + t * (L1 - L0)).min(axis=0)
    ours = mg._chord_ratio(L0, L1)
    assert np.all(ours <= brute + 1e-12)                 # never above any point of the chord
    # equal to the sampled minimum (to the sampling's 1e-7 where the chord passes through −1)
    assert np.allclose(ours, brute, rtol=1e-8, atol=1e-6)


def test_golden_section_and_root_refinements_are_exact_on_known_functions():
    x, value = mg._golden_minimum(lambda i, x: (x - np.array([0.3, 2.5])[i]) ** 2 + 1.0,
                                  np.array([0.0, 2.0]), np.array([1.0, 4.0]))
    assert np.allclose(x, [0.3, 2.5], atol=1e-6) and np.allclose(value, 1.0, atol=1e-12)
    roots = mg._illinois(lambda i, x: np.cos(x) - np.array([0.0, 0.5, -0.2])[i],
                         np.array([1.0, 0.5, 1.0]), np.array([2.0, 1.5, 2.5]))
    assert np.allclose(roots, [math.pi / 2.0, math.acos(0.5), math.acos(-0.2)], rtol=1e-14)


def test_an_undamped_oscillator_is_evaluated_beside_its_poles_not_on_them():
    """L = 2/(s² + 4), poles on the jω axis: |L| = 1 at √2 and √6, where L = ±1 is real (phase
    margin 0) and L(j√6) = −1 (disk margin 0). No point of the grid falls on the pole at 2."""
    import warnings

    A, B, C = np.array([[0.0, 1.0], [-4.0, 0.0]]), np.array([[0.0], [1.0]]), np.array([[2.0, 0.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = mg.loop_margins(A, B, C, "pitch", "elevator")
    assert np.allclose(m.crossovers_radps, [math.sqrt(2.0), math.sqrt(6.0)], rtol=1e-12)
    assert m.phase_margin_deg == pytest.approx(0.0, abs=1e-9)
    assert m.disk_margin < 1e-6 and m.disk_frequency_radps == pytest.approx(math.sqrt(6.0), rel=1e-6)


def test_a_defective_loop_takes_the_solves_and_has_python_controls_margins():
    """A Jordan block (eigenvectors parallel: the modal expansion is not used) with gain 6:
    L = (3 s + 15)/(s + 1)², against python-control on the same state space."""
    import control

    J = np.array([[-1.0, 1.0], [0.0, -1.0]])
    B, C = np.array([[0.0], [1.0]]), np.array([[12.0, 3.0]])
    lam, V = np.linalg.eig(J)
    assert np.linalg.cond(V) >= mg._CONDITION_LIMIT
    m = mg.loop_margins(J, B, C, "pitch", "elevator")
    gm, pm, _, _, wgc, _ = (np.atleast_1d(np.asarray(x, dtype=float))
                            for x in control.stability_margins(control.ss(J, B, C, 0), returnall=True))
    assert np.allclose(m.crossovers_radps, np.sort(wgc[wgc >= mg.MIN_FREQUENCY_RADPS]), rtol=1e-10)
    assert m.phase_margin_deg == pytest.approx(np.min(np.abs(pm)), abs=1e-8)
    w = np.logspace(-3.0, 3.5, 400001)
    L = (15.0 + 3.0 * (1j * w)) / (1j * w + 1.0) ** 2      # C adj(sI − J) B/(s + 1)² = (3s + 15)/(s + 1)²
    assert m.disk_margin == pytest.approx(ratio(L).min(), rel=1e-6)
