"""qualities/margins.py's refinements and grid, each against what it must compute (written
against the survivors of the mutation run, benchmarks/mutation.sh margins; fast, no solve).

The root refinement (Illinois regula falsi), the golden-section minimum, the chord ratio
of the disk margin, the disk-margin brackets, the per-loop frequency grid, the loops' zeros
and zero-frequency gains, and the batched margins of many loops at once.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from fcs_design.laws.closed_loop import LoopElements
from fcs_design.plant.linear_model import LinearModel
from fcs_design.qualities import margins as mg


def ratio(L):
    return 2.0 * np.abs(1.0 + L) / np.abs(1.0 - L)


def tf_ss(num, den):
    """(A, B, C) of the strictly proper num/den in controllable companion form."""
    den = np.asarray(den, dtype=float)
    num = np.asarray(num, dtype=float) / den[0]
    den = den / den[0]
    n = den.size - 1
    num = np.concatenate([np.zeros(n - num.size), num])
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1] = -den[1:][::-1]
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    C = num[::-1].reshape(1, n)
    return A, B, C


def freq(num, den, w):
    s = 1j * np.asarray(w, dtype=float)
    return np.polyval(num, s) / np.polyval(den, s)


# --- Illinois regula falsi -------------------------------------------------------------------

def test_illinois_converges_where_plain_regula_falsi_creeps():
    """x⁸ = 0.1 on [0, 1] (and 1 − e^{−20x} = 0.5): regula falsi keeps one end and creeps for
    hundreds of steps; the Illinois halving reaches the root to a relative 1e-14 in the 60 allowed."""
    roots = mg._illinois(lambda i, x: np.where(i == 0, x ** 8 - 0.1, 1.0 - np.exp(-20.0 * x) - 0.5),
                         np.array([0.0, 0.0]), np.array([1.0, 1.0]))
    assert roots == pytest.approx([0.1 ** 0.125, math.log(2.0) / 20.0], rel=1e-13)


def test_illinois_gives_each_bracket_the_numbers_it_has_alone():
    """Batched brackets are frozen as each converges: the same floats one by one or together."""
    targets = np.array([0.1, 0.5, 0.9, 0.99])
    lo, hi = np.array([0.0, 0.0, 0.2, 0.5]), np.array([1.0, 2.0, 1.5, 1.2])

    def g(t):
        return lambda i, x: x ** 3 + 0.2 * x - t[i]

    together = mg._illinois(g(targets), lo, hi)
    for k in range(4):
        alone = mg._illinois(g(targets[k:k + 1]), lo[k:k + 1], hi[k:k + 1])
        assert together[k] == alone[0]
        assert together[k] ** 3 + 0.2 * together[k] == pytest.approx(targets[k], rel=1e-13)


def test_illinois_returns_an_end_that_is_a_root_and_takes_no_brackets():
    g = lambda i, x: (x - 1.0) * (x + 3.0)          # roots 1 and −3
    roots = mg._illinois(g, np.array([1.0, -5.0]), np.array([4.0, -3.0]))
    assert roots.tolist() == [1.0, -3.0]
    assert mg._illinois(g, np.array([]), np.array([])).size == 0


def test_illinois_hits_an_exact_root_and_stays_inside_its_bracket():
    """A linear g: the first secant step is the root itself (g = 0 there: done)."""
    roots = mg._illinois(lambda i, x: 4.0 * x - 1.0, np.array([0.0]), np.array([1.0]))
    assert roots.tolist() == [0.25]
    # a step function (sign change, no zero): the bracket shrinks to the jump, from inside
    roots = mg._illinois(lambda i, x: np.where(x < 0.3, -1.0, 1.0), np.array([0.0]), np.array([1.0]))
    assert 0.3 - 1e-9 < roots[0] < 0.3 + 1e-9


# --- golden section --------------------------------------------------------------------------

def test_golden_minimum_batched_is_alone_and_finds_interior_and_end_minima():
    centres = np.array([0.3, 2.5, -1.0, 7.0])
    lo, hi = np.array([0.0, 2.0, 0.0, 0.0]), np.array([1.0, 4.0, 1.0, 5.0])

    def f(c):
        return lambda i, x: (x - c[i]) ** 2 + 1.0 + c[i]

    x, value = mg._golden_minimum(f(centres), lo, hi)
    for k in range(4):
        xk, vk = mg._golden_minimum(f(centres[k:k + 1]), lo[k:k + 1], hi[k:k + 1])
        assert (x[k], value[k]) == (xk[0], vk[0])
    # interior minima to the bracket's 0.618^32 ~ 2e-7 (relative to its width), values to ~1e-13
    assert x[:2] == pytest.approx([0.3, 2.5], abs=3e-7)
    assert value[:2] == pytest.approx([1.3, 3.5], abs=1e-12)
    # a minimum beyond the bracket: the bracket's nearer end
    assert x[2] == pytest.approx(0.0, abs=3e-7) and x[3] == pytest.approx(5.0, abs=2e-6)
    assert value[2] == pytest.approx(1.0 + 0.0, abs=1e-6)
    assert value[3] == pytest.approx(4.0 + 8.0, abs=1e-5)
    assert np.all(value <= f(centres)(np.arange(4), x) + 1e-15)    # the value is f at x


def test_golden_minimum_value_is_the_lower_of_its_last_two_points():
    """An asymmetric valley |x − 0.4| + 0.1 x: the returned value is f at the returned x."""
    f = lambda i, x: np.abs(x - 0.4) + 0.1 * x
    x, value = mg._golden_minimum(f, np.array([0.0]), np.array([1.0]))
    assert x[0] == pytest.approx(0.4, abs=5e-7)
    assert value[0] == f(None, x)[0]


# --- the chord ratio -------------------------------------------------------------------------

def _brute_chord(L0, L1, n=8001):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return ratio(L0 + t * (L1 - L0)).min(axis=0)


def test_the_chord_ratio_is_the_sampled_minimum_on_random_and_vertical_chords():
    rng = np.random.default_rng(11)
    L0 = rng.normal(size=60) + 1j * rng.normal(size=60)
    L1 = rng.normal(size=60) + 1j * rng.normal(size=60)
    # vertical chords (L1 − L0 imaginary: the stationarity equation is linear in t)
    L0v = rng.normal(size=20) + 1j * rng.normal(size=20)
    L1v = L0v + 1j * rng.normal(size=20)
    L0, L1 = np.concatenate([L0, L0v]), np.concatenate([L1, L1v])
    ours = mg._chord_ratio(L0, L1)
    brute = _brute_chord(L0, L1)
    assert np.all(ours <= brute + 1e-12)
    assert np.allclose(ours, brute, rtol=1e-6, atol=5e-4)


def test_the_chord_ratio_of_known_chords():
    """Through −1: 0. A point (L0 = L1): its own ratio. A chord whose minimum is at one end,
    or inside (the real segment [−3, −0.5] passes through −1)."""
    L0 = np.array([-1.0 + 2j, -0.5 + 0.5j, 0.2 + 0.0j, -3.0 + 0.0j, -2.0 + 1j, 3.0 + 1j])
    L1 = np.array([-1.0 - 2j, -0.5 + 0.5j, 0.5 + 0.0j, -0.5 + 0.0j, -2.0 - 1j, 3.0 - 1j])
    ours = mg._chord_ratio(L0, L1)
    assert ours[0] == pytest.approx(0.0, abs=1e-12)
    assert ours[1] == pytest.approx(ratio(L0[1]), rel=1e-12)
    assert ours[2] == pytest.approx(ratio(np.array(0.2)), rel=1e-12)          # 2·1.2/0.8 = 3
    assert ours[3] == pytest.approx(0.0, abs=1e-12)
    # the vertical chord Re = −2: |1 + P|² = 1 + y², |1 − P|² = 9 + y², smallest at y = 0: 2/3
    assert ours[4] == pytest.approx(2.0 / 3.0, rel=1e-12)
    # Re = 3: (16 + y²)/(4 + y²) falls with |y|: smallest at the ends, 2·√(17/5)
    assert ours[5] == pytest.approx(2.0 * math.sqrt(17.0 / 5.0), rel=1e-12)
    assert np.all(ours <= _brute_chord(L0, L1) + 1e-12)


def test_the_chord_ratio_through_plus_one_is_the_ratio_away_from_it():
    """A chord through +1, where the ratio is infinite, still has its minimum at an end."""
    L0, L1 = np.array([0.0 + 0.0j]), np.array([2.0 + 0.0j])
    assert mg._chord_ratio(L0, L1)[0] == pytest.approx(2.0, rel=1e-12)     # at L = 0


# --- disk-margin brackets ----------------------------------------------------------------------

def test_disk_brackets_take_the_local_minima_within_ten_percent_and_skip_repeats():
    """f has local minima 0.5 (ω = 3), 0.54 (ω = 6, within 10 %) and 0.6 (ω = 9, not): the first
    two are bracketed between their neighbours, the one at ω = 6 past the repeated point."""
    W = np.array([[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 6.0, 7.0, 8.0, 9.0, 10.0]])
    f = np.array([[2.0, 1.0, 0.5, 1.0, 2.0, 0.54, 0.54, 2.0, 1.0, 0.6, 2.0]])
    # L on the real axis with the grid's ratios, far from −1 between points (no chord passes near)
    L = (f - 2.0) / (f + 2.0) + 0j
    assert np.allclose(ratio(L), f)
    j, lo, hi = mg._disk_brackets(W, L, f, f.min(axis=1))
    brackets = sorted(zip(j.tolist(), lo.tolist(), hi.tolist()))
    assert brackets == [(0, 2.0, 4.0), (0, 5.0, 7.0)]


def test_disk_brackets_at_the_grid_ends_and_per_loop_minimum():
    """A minimum at the last interior point is bracketed up to the grid's end; each loop's band
    is its own grid minimum's."""
    W = np.array([[1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 4.0]])
    f = np.array([[3.0, 2.0, 1.0, 1.5], [0.2, 0.1, 0.3, 0.5]])
    L = (f - 2.0) / (f + 2.0) + 0j
    j, lo, hi = mg._disk_brackets(W, L, f, f.min(axis=1))
    assert sorted(zip(j.tolist(), lo.tolist(), hi.tolist())) == [(0, 2.0, 4.0), (1, 1.0, 3.0)]


def test_disk_margin_refined_in_a_chord_interval_of_one_loop_of_a_batch():
    """Two loops together: a sharp dip (the brute-force minimum) and an ordinary loop, each
    with the disk margin it has alone."""
    A1 = np.array([[0.0, 1.0], [-25.0, -0.02]])
    B1, C1 = np.array([[0.0], [1.0]]), np.array([[25.0, 0.0]])
    A2, B2, C2 = tf_ss([2.0], np.poly([-1.0, -1.0]))
    both = mg.many_loop_margins([(A1, B1, C1), (A2, B2, C2)], [("pitch", "elevator")] * 2)
    w = np.linspace(6.9, 7.25, 400001)
    assert both[0].disk_margin == pytest.approx(ratio(freq([25.0], [1.0, 0.02, 25.0], w)).min(), rel=1e-5)
    w2 = np.logspace(-1, 2, 200001)
    assert both[1].disk_margin == pytest.approx(ratio(freq([2.0], np.poly([-1.0, -1.0]), w2)).min(), rel=1e-7)
    alone = [mg.loop_margins(A1, B1, C1, "pitch", "elevator"), mg.loop_margins(A2, B2, C2, "pitch", "elevator")]
    assert both == alone
    # the dip's loop second in the batch: its lowest refined minimum still wins
    assert mg.many_loop_margins([(A2, B2, C2), (A1, B1, C1)], [("pitch", "elevator")] * 2) == alone[::-1]


# --- the per-loop grid -------------------------------------------------------------------------

def _grid(poles, zeros=(), delay=0.0, low=mg.MIN_FREQUENCY_RADPS):
    lam = np.array([poles], dtype=complex)
    z = np.array([zeros], dtype=complex) if len(zeros) else np.zeros((1, 0), dtype=complex)
    return mg._loop_grids(lam, z, delay, low)[0]


def test_the_grid_is_sorted_from_its_bottom_to_its_top_with_the_band_edge():
    W = _grid([-1.0, -2.0])                     # well damped: no points of their own
    assert W[0] == mg._LOW_RADPS and W[-1] == mg._HIGH_RADPS
    assert np.all(np.diff(W) >= 0.0)
    assert mg.MIN_FREQUENCY_RADPS in W
    assert np.count_nonzero(W < mg._HIGH_RADPS) == mg._BASE_POINTS        # 299 log points + the band edge
    # a band edge outside the grid's range adds no point
    assert np.array_equal(_grid([-1.0], low=1e-4), mg._BASE_GRID)
    assert np.array_equal(_grid([-1.0], low=1e4), mg._BASE_GRID)


def test_a_lightly_damped_pair_and_zero_get_points_on_their_own_width():
    """p = −0.01 ± 2j: points at 2 + 0.01·offsets (upper member) and the midpoints (lower);
    a zero pair −0.002 ± 5j likewise on its width 0.002."""
    W = _grid([-0.01 + 2j, -0.01 - 2j, -3.0], zeros=[-0.002 + 5j, -0.002 - 5j])
    for centre, width in ((2.0, 0.01), (5.0, 0.002)):
        for offsets in (mg._FEATURE_OFFSETS, mg._PAIRED_OFFSETS):
            want = centre + width * offsets
            assert np.all(np.min(np.abs(W[:, None] - want[None, :]), axis=0) <= 1e-12 * centre)
    # nothing else: the base grid, the band edge, 15 + 15 points per pair
    assert np.count_nonzero(W < mg._HIGH_RADPS) == mg._BASE_POINTS + 60
    # a pair below 1 rad/s alike: its two members on their two sets of points
    W = _grid([-0.004 + 0.5j, -0.004 - 0.5j])
    for offsets in (mg._FEATURE_OFFSETS, mg._PAIRED_OFFSETS):
        assert np.all(np.min(np.abs(W[:, None] - (0.5 + 0.004 * offsets)[None, :]), axis=0) <= 1e-14)


def test_features_below_the_grid_or_well_damped_add_no_points():
    """ζ = 0.6 (above 0.5) and a pair at 5e-4 rad/s (below the grid's bottom) are resolved by the
    log grid; ζ = 0.45 gets its points."""
    wn = 3.0
    damped = [complex(-0.6 * wn, wn * math.sqrt(1 - 0.36)), complex(-0.6 * wn, -wn * math.sqrt(1 - 0.36))]
    slow = [-1e-5 + 5e-4j, -1e-5 - 5e-4j]
    assert np.count_nonzero(_grid(damped + slow) < mg._HIGH_RADPS) == mg._BASE_POINTS
    light = [complex(-0.45 * wn, wn * math.sqrt(1 - 0.45 ** 2)), complex(-0.45 * wn, -wn * math.sqrt(1 - 0.45 ** 2))]
    W = _grid(light)
    assert np.count_nonzero(W < mg._HIGH_RADPS) > mg._BASE_POINTS + 20
    assert np.all(W >= mg._LOW_RADPS) and np.all(W <= mg._HIGH_RADPS)


def test_an_undamped_pole_has_points_beside_it_on_its_floor_width():
    """p = ±2j: |Re p| = 0, the width is the floor 1e-6·2 + 1e-9, the points centred half a floor
    above 2 (none on the pole, where L is infinite), all within 10 widths of it."""
    W = _grid([2j, -2j])
    floor = 1e-6 * 2.0 + 1e-9
    near = W[np.abs(W - 2.0) < 10.0 * floor]
    assert near.size == 30 and 2.0 not in W
    for offsets in (mg._FEATURE_OFFSETS, mg._PAIRED_OFFSETS):
        want = 2.0 + 0.5 * floor + floor * offsets
        assert np.all(np.min(np.abs(near[:, None] - want[None, :]), axis=0) <= 1e-14)


def test_a_delay_adds_linear_points_at_most_45_degrees_of_its_phase_apart():
    tau = 0.05
    W = _grid([-1.0], delay=tau)
    step = (math.pi / 4.0) / tau
    start = step / (mg._BASE_RATIO - 1.0)
    above = W[W >= start]
    assert above.size > 1 and np.all(np.diff(above) <= step * (1.0 + 1e-12))
    # what is added: arange(start, top, step)
    assert np.count_nonzero(W < mg._HIGH_RADPS) == mg._BASE_POINTS + np.arange(start, mg._HIGH_RADPS, step).size
    # a delay too short to need points past the log grid's top adds none
    assert np.array_equal(_grid([-1.0], delay=1e-6), _grid([-1.0]))


def test_rows_of_a_batch_are_trimmed_to_the_longest_and_padded_with_the_top():
    lam = np.array([[-0.01 + 2j, -0.01 - 2j], [-1.0, -2.0]], dtype=complex)
    W = mg._loop_grids(lam, np.zeros((2, 0), dtype=complex), 0.0)
    assert W.shape == (2, mg._BASE_POINTS + 30 + 1)           # the longest row and one top point
    assert W[0, -2] < mg._HIGH_RADPS and W[0, -1] == mg._HIGH_RADPS
    assert np.all(W[1, mg._BASE_POINTS:] == mg._HIGH_RADPS)


# --- zeros and zero-frequency gains ---------------------------------------------------------------

def test_the_zeros_of_loops_of_every_relative_degree_with_the_rest_at_the_origin():
    cases = [([1.0, 2.0], np.poly([-1.0, -1.0, -4.0])),                 # d = 2: −2, 0, 0
             (np.poly([-2.0, -3.0]), np.poly([-1.0, -1.0, -4.0])),      # d = 1: −2, −3, 0
             ([5.0], np.poly([-1.0, -1.0, -4.0])),                       # d = 3: 0, 0, 0
             (np.poly([-0.1 + 3j, -0.1 - 3j]) * 2.0, np.poly([-1.0, -5.0, -7.0]))]   # a zero pair
    A, B, C = (np.stack(x) for x in zip(*(tf_ss(n, d) for n, d in cases)))
    Z = mg._zeros(A, B, C)
    want = [[-2.0, 0, 0], [-3.0, -2.0, 0], [0, 0, 0], [-0.1 - 3j, -0.1 + 3j, 0]]
    for z, w in zip(Z, want):
        got = sorted(np.round(z, 9), key=lambda x: (x.real, x.imag))
        assert np.allclose(got, sorted(np.asarray(w, dtype=complex), key=lambda x: (x.real, x.imag)), atol=1e-7)


def test_a_loop_with_no_output_has_only_zeros_at_the_origin_and_tiny_markov_is_zero():
    A, B, C = tf_ss([1.0, 2.0], np.poly([-1.0, -3.0]))
    Z = mg._zeros(np.stack([A, A]), np.stack([B, B]), np.stack([0.0 * C, C]))
    assert np.all(Z[0] == 0.0) and sorted(Z[1].real) == pytest.approx([-2.0, 0.0], abs=1e-9)
    # a first Markov parameter 1e-12 of the norms is taken as zero (relative degree 2 then)
    C2 = np.array([[1.0, 1e-12]])                               # (1e-12 s + 1)/(s² + 4s + 3)
    z = mg._zeros(A[None], B[None], C2[None])[0]
    assert np.allclose(z, 0.0)


def test_zero_frequency_gain_of_stacked_loops_with_a_singular_one():
    A1, B1, C1 = tf_ss([6.0], np.poly([-1.0, -3.0]))           # L(0) = 2
    A2, B2, C2 = tf_ss([2.0], [1.0, 1.0, 0.0])                 # a pole at the origin
    assert mg._zero_frequency(A1[None], B1[None], C1[None]) == [pytest.approx(2.0)]
    both = mg._zero_frequency(np.stack([A1, A2, A1]), np.stack([B1, B2, B1]), np.stack([C1, C2, -C1]))
    assert both[1] is None and both[0] == pytest.approx(2.0) and both[2] == pytest.approx(-2.0)
    assert isinstance(both[0], complex)


# --- helpers --------------------------------------------------------------------------------------

def test_split_gives_each_loop_its_values_in_order_and_empty_lists_to_others():
    owner = np.array([2, 0, 2, 0, 1])
    x, y = np.array([1.0, 2.0, 3.0, 4.0, 5.0]), np.array([10.0, 20.0, 30.0, 40.0, 50.0])
    assert mg._split(owner, 4, x, y) == [([2.0, 4.0], [20.0, 40.0]), ([5.0], [50.0]), ([1.0, 3.0], [10.0, 30.0]),
                                         ([], [])]


def test_the_disk_of_alpha_two_and_above_has_an_infinite_gain_margin():
    assert mg._disk_gain_db(2.0) == math.inf and mg._disk_gain_db(3.0) == math.inf
    # the balanced disk of ±6 dB: its gain margin is 6 dB, its phase margin the angle of the
    # unit-circle point (1 + jα/2)/(1 − jα/2) on the disk's edge
    req = mg.REQUIRED_DISK_MARGIN
    alpha, gm, pm = mg._disk(req)
    assert alpha == req and gm == pytest.approx(6.0, abs=1e-12)
    assert pm == pytest.approx(math.degrees(np.angle((1 + 0.5j * req) / (1 - 0.5j * req))), abs=1e-12)
    assert mg._disk_gain_db(1.0) == pytest.approx(20.0 * math.log10(3.0))
    with np.errstate(all="raise"):
        assert mg._disk_ratio(np.array([1.0 + 0j, -1.0 + 0j, 0.0j])).tolist() == [math.inf, 0.0, 2.0]


def test_responder_takes_a_scalar_frequency_and_a_defective_loop():
    A, B, C = tf_ss([2.0], np.poly([-1.0, -1.0]))              # a double pole: defective companion A
    f = mg._responder(A, B, C)
    assert f(1.0) == pytest.approx(np.array([2.0 / (1j + 1.0) ** 2]))
    assert f(np.array([0.5, 3.0])) == pytest.approx(2.0 / (1j * np.array([0.5, 3.0]) + 1.0) ** 2)
    A2, B2, C2 = tf_ss([2.0], np.poly([-1.0, -2.0]))
    assert mg._responder(A2, B2, C2)(2) == pytest.approx(np.array([2.0 / ((2j + 1.0) * (2j + 2.0))]))


def test_many_loops_beyond_a_chunk_have_each_their_own_margins():
    """26 loops (more than two grid chunks of 8; some defective, taking the solves): each has
    the margins it has alone."""
    systems = []
    for k in range(26):
        poles = [-1.0, -1.0, -2.0 - 0.1 * k] if k % 3 == 0 else [-1.0 - 0.05 * k, -3.0, -0.3 + (1 + k) * 1j]
        den = np.real(np.poly(poles + ([np.conj(poles[2])] if k % 3 else [-5.0])))
        systems.append(tf_ss([1.0 + k, 2.0 + 3 * k], den))
    names = [("pitch", "elevator")] * 26
    batched = mg.many_loop_margins(systems, names)
    assert batched == [mg.loop_margins(A, B, C, "pitch", "elevator") for A, B, C in systems]
    assert len({m.disk_margin for m in batched}) == 26


# --- closed-loop stability with a delay -------------------------------------------------------------

def test_an_integrator_with_a_delay_is_stable_below_a_quarter_turn_of_delay():
    """L = k e^{−sτ}/s: |L| = 1 at ω = k, the phase there −90° − kτ: the closed loop is stable
    for kτ < π/2 and has two right-half-plane poles just past it. L has its pole on the jω axis:
    the count is the Padé one."""
    A, B, C = np.array([[0.0]]), np.array([[1.0]]), np.array([[2.0]])          # k = 2
    for tau, poles in ((0.98 * math.pi / 4.0, 0), (1.02 * math.pi / 4.0, 2)):
        m = mg.loop_margins(A, B, C, "roll", "aileron", tau)
        assert (m.closed_loop_unstable_poles, m.stability_method) == (poles, "pade")
        assert m.unstable_poles == 0                 # the pole at the origin is not unstable
        assert mg._pade_unstable(A, B, C, tau) == poles
        if not poles:                              # what is left of the (π/2)/k the loop can take
            assert m.delay_margin_s == pytest.approx(math.pi / 4.0 - tau, rel=1e-9)


def test_a_second_order_loop_with_a_pole_at_the_origin_by_its_delay_margin():
    """L = 2 e^{−sτ}/(s (s + 1)): |L| = 1 at ω² = (√17 − 1)/2; the phase margin 90° − atan ω
    over ω is the delay margin (0.540 s): stable below it, two unstable poles above."""
    A, B, C = tf_ss([2.0], [1.0, 1.0, 0.0])
    wc = math.sqrt((math.sqrt(17.0) - 1.0) / 2.0)
    dm = math.radians(90.0 - math.degrees(math.atan(wc))) / wc
    for tau, poles in ((0.97 * dm, 0), (1.03 * dm, 2)):
        assert mg._pade_unstable(A, B, C, tau) == poles
        m = mg.loop_margins(A, B, C, "pitch", "elevator", tau)
        assert (m.closed_loop_unstable_poles, m.stability_method, m.ok) == (poles, "pade", False)
    assert mg.loop_margins(A, B, C, "pitch", "elevator", 0.97 * dm).delay_margin_s == pytest.approx(0.03 * dm, rel=1e-6)


def test_an_undamped_loop_with_a_delay_takes_the_pade_count_and_a_stable_one_nyquist():
    """L = e^{−sτ}·s/(s² + 4) has its poles on the jω axis: the Padé count (2 unstable poles with
    τ = 1 s: the closed loop s² + s e^{−s} + 4 has roots with positive real part); a
    damped loop with the same delay is counted by Nyquist."""
    A, B, C = tf_ss([1.0, 0.0], [1.0, 0.0, 4.0])
    m = mg.loop_margins(A, B, C, "yaw", "rudder", 1.0)
    assert (m.stability_method, m.closed_loop_unstable_poles) == ("pade", 2)
    A, B, C = tf_ss([2.0], np.poly([-1.0, -1.0, -1.0]))
    assert mg.loop_margins(A, B, C, "yaw", "rudder", 0.1).stability_method == "nyquist"
    assert mg.loop_margins(A, B, C, "yaw", "rudder").stability_method == "eigenvalues"


# --- a problem's margins ----------------------------------------------------------------------------

def _pitch_model(k=1.0):
    """q/δe = −k/(s + 1)³ (elevator += K_q q gives L = K_q k/(s + 1)³)."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -3.0, -3.0]])
    B = np.array([[0.0], [0.0], [-k]])
    return LinearModel("longitudinal", ("x1", "x2", "q"), ("elevator",), A[::-1, ::-1].copy(), B[::-1].copy())


def _condition(name, longitudinal, lateral=None):
    return SimpleNamespace(name=name, open_loop=SimpleNamespace(longitudinal=longitudinal, lateral=lateral))


def test_design_margins_per_condition_and_the_verdict_over_them():
    """Two conditions, L = 2/(s+1)³ (GM 4 = 12 dB, met) and L = 6/(s+1)³ (GM 8/6 = 2.5 dB, not):
    each condition has its pitch loop with its own margins; margins_met is false over both
    and true over the first; the diagnosis names the condition."""
    analysis = SimpleNamespace(conditions=[_condition("C1", _pitch_model()), _condition("C2", _pitch_model(3.0))])
    gains = {"C1": {"K_q": 2.0}, "C2": {"K_q": 2.0}}
    margins = mg.design_margins(analysis, gains, LoopElements())
    assert set(margins) == {"C1", "C2"} and set(margins["C1"]) == {"pitch"} and set(margins["C2"]) == {"pitch"}
    assert margins["C1"]["pitch"].gain_margin_db == pytest.approx(20.0 * math.log10(4.0), abs=1e-9)
    assert margins["C2"]["pitch"].gain_margin_db == pytest.approx(20.0 * math.log10(8.0 / 6.0), abs=1e-9)
    assert margins["C1"]["pitch"].ok and not margins["C2"]["pitch"].ok
    assert not mg.margins_met(margins) and mg.margins_met({"C1": margins["C1"]}) and mg.margins_met({})
    diagnosis = mg.margin_diagnosis(margins)
    assert diagnosis and all(line.startswith("C2: pitch loop (broken at the elevator): ") for line in diagnosis)
    assert margins["C1"]["pitch"] == mg.condition_margins([_pitch_model()], {"K_q": 2.0}, LoopElements())["pitch"]


def test_design_margins_with_a_delay_take_it_exactly():
    """The delay of the loop elements enters every condition's loops as e^{−jωτ}: the phase
    margin falls by ω_c τ."""
    analysis = SimpleNamespace(conditions=[_condition("C1", _pitch_model())])
    plain = mg.design_margins(analysis, {"C1": {"K_q": 2.0}}, LoopElements())["C1"]["pitch"]
    delayed = mg.design_margins(analysis, {"C1": {"K_q": 2.0}}, LoopElements(delay_s=0.1))["C1"]["pitch"]
    assert delayed.crossover_radps == pytest.approx(plain.crossover_radps, rel=1e-12)
    assert delayed.phase_margin_deg == pytest.approx(plain.phase_margin_deg - math.degrees(0.1 * plain.crossover_radps),
                                                     abs=1e-9)


def test_broken_loops_only_where_a_gain_drives_the_surface():
    """No model, or no gain of its axis: no loop; a lateral gain alone breaks no pitch loop."""
    assert mg._broken_loops([None, _pitch_model()], {"K_q": 1.0}, LoopElements())[0][:2] == ("pitch", "elevator")
    assert mg._broken_loops([_pitch_model()], {}, LoopElements()) == []
    assert mg._broken_loops([None], {"K_q": 1.0}, LoopElements()) == []
    assert len(mg._broken_loops([_pitch_model()], {"K_q": 1.0}, LoopElements())) == 1
    # the loop is broken without the delay (the margins add it exactly)
    (_, _, A, B, C), = mg._broken_loops([_pitch_model()], {"K_q": 1.0}, LoopElements(delay_s=0.2))
    assert A.shape == (3, 3)


def _lateral_model():
    A = np.array([[-0.2, 0.05, -0.01, -1.0], [0.0, 0.0, 1.0, 0.05], [-20.0, 0.0, -2.0, 0.5], [4.0, 0.0, -0.05, -0.3]])
    B = np.array([[0.0, 0.02], [0.0, 0.0], [-30.0, 3.0], [-1.0, -5.0]])
    return LinearModel("lateral", ("beta", "phi", "p", "r"), ("aileron", "rudder"), A, B)


def test_broken_loops_are_the_loops_whose_surface_a_gain_drives_on_each_axis():
    lon, lat = _pitch_model(), _lateral_model()
    names = lambda loops: [(n, s) for n, s, *_ in loops]
    both = {"K_q": 1.0, "K_p": -0.1, "K_r": 0.5}
    assert names(mg._broken_loops([lon, lat], both, LoopElements())) == [
        ("pitch", "elevator"), ("roll", "aileron"), ("yaw", "rudder")]
    # a lateral model without lateral gains first: the pitch loop still comes
    assert names(mg._broken_loops([lat, lon], {"K_q": 1.0}, LoopElements())) == [("pitch", "elevator")]
    # only the aileron driven: the roll loop alone (no yaw loop at an undriven rudder)
    assert names(mg._broken_loops([lon, lat], {"K_p": -0.1}, LoopElements())) == [("roll", "aileron")]
    assert names(mg._broken_loops([lat], {"K_r": 0.5}, LoopElements())) == [("yaw", "rudder")]


def test_broken_loops_carry_the_actuators_but_not_the_delay():
    """With a 20 rad/s actuator the pitch loop is L = 2/(s+1)³ · 20/(s + 20): one more state,
    the same as LoopElements without the delay."""
    from fcs_design.laws.elements.actuator import FirstOrderActuator

    act = LoopElements(actuators=(FirstOrderActuator("elevator", 20.0),), delay_s=0.05)
    (_, _, A, B, C), = mg._broken_loops([_pitch_model()], {"K_q": 2.0}, act)
    assert A.shape == (4, 4)
    L = mg._response(A, B, C, np.array([1.5]))[0]
    assert L == pytest.approx(2.0 / (1.5j + 1.0) ** 3 * 20.0 / (1.5j + 20.0), rel=1e-10)


# --- one loop's verdict ---------------------------------------------------------------------------

def _cubic(k):
    return tf_ss([k], np.poly([-1.0, -1.0, -1.0]))


def test_an_unstable_closed_loop_reports_python_controls_signed_gain_margin_and_says_so():
    """L = 60/(s + 1)³: the phase crossover at √3 has 1/|L| = 8/60, −17.5 dB (signed, as
    python-control gives it); the closed loop (s + 1)³ + 60 has two right-half-plane poles."""
    m = mg.loop_margins(*_cubic(60.0), "pitch", "elevator")
    assert m.gain_margin_db == pytest.approx(20.0 * math.log10(8.0 / 60.0), abs=1e-9)
    assert m.gain_margin_frequency_radps == pytest.approx(math.sqrt(3.0), rel=1e-12)
    assert m.gain_increase_margin_db is None
    assert m.gain_reduction_margin_db == pytest.approx(20.0 * math.log10(8.0 / 60.0), abs=1e-9)
    assert (m.closed_loop_unstable_poles, m.stability_method, m.closed_loop_stable, m.ok) == (2, "eigenvalues", False,
                                                                                            False)
    assert m.failures[0] == ("pitch loop (broken at the elevator): closed loop unstable, 2 poles in the right "
                             "half-plane (by eigenvalues): its margins are not margins")


def test_an_unstable_airframe_with_too_little_gain_is_one_unstable_pole_and_its_reduction_margin():
    """L = 0.5/(s − 1): closed loop s − 1 + 0.5, one pole at +0.5; L(0) = −0.5 is a phase
    crossover at ω = 0 with 1/|L| = 2: the gain-reduction line names the unstable airframe.
    With L = 3/(s − 1) (stable, L(0) = −3) the reduction margin is 1/3, −9.54 dB, met."""
    A, B, C = np.array([[1.0]]), np.array([[1.0]]), np.array([[0.5]])
    m = mg.loop_margins(A, B, C, "pitch", "elevator")
    assert (m.unstable_poles, m.closed_loop_unstable_poles) == (1, 1)
    assert m.failures[0].endswith("closed loop unstable, 1 pole in the right half-plane (by eigenvalues): its margins "
                                  "are not margins")
    ok = mg.loop_margins(A, B, 6.0 * C, "pitch", "elevator")
    assert ok.gain_reduction_margin_db == pytest.approx(-20.0 * math.log10(3.0), abs=1e-9) and ok.ok
    low = mg.loop_margins(A, B, 3.0 * C, "roll", "aileron")          # L(0) = −1.5: reduction −3.5 dB
    assert low.gain_reduction_margin_db == pytest.approx(-20.0 * math.log10(1.5), abs=1e-9)
    w = np.logspace(math.log10(mg.MIN_FREQUENCY_RADPS), 3.5, 200001)
    f = ratio(1.5 / (1j * w - 1.0))
    assert low.failures == (f"roll loop (broken at the aileron): gain-reduction margin {-20.0 * math.log10(1.5):.2f} dB "
                            "(required <= -6 dB on an unstable airframe)",
                            f"roll loop (broken at the aileron): disk margin {f.min():.3f} at {w[np.argmin(f)]:.3g} rad/s "
                            "(required >= 0.665, the balanced disk of ±6 dB, from 0.06 Hz up)")


def _conditional(k):
    """L = k·64 (s + 12)²/((s + 0.4)³ (s + 120)²): the phase falls past −180° at 0.76 rad/s, comes
    back past it at 13.9 rad/s and falls past it again at 94 rad/s (all in the graded band)."""
    num = np.polymul([64.0 * k], np.poly([-12.0, -12.0]))
    den = np.polymul(np.poly([-0.4, -0.4, -0.4]), np.poly([-120.0, -120.0]))
    return num, den, tf_ss(num, den)


def _phase_crossings(num, den):
    """Every ω > 0 where ∠L = −180° (Im L = 0, Re L < 0), by dense sampling and bisection."""
    from scipy.optimize import brentq

    w = np.logspace(-3, 3.5, 20001)
    im = freq(num, den, w).imag
    out = []
    for k in np.flatnonzero(np.sign(im[1:]) != np.sign(im[:-1])):
        x = brentq(lambda v: freq(num, den, v).imag, w[k], w[k + 1], xtol=1e-15, rtol=1e-15)
        if freq(num, den, x).real < 0.0:
            out.append((x, 1.0 / abs(freq(num, den, x))))
    return out


@pytest.mark.parametrize("k", [1.0, 1000.0, 5000.0])
def test_the_gain_margin_is_the_crossover_nearest_0_db_and_the_increase_and_reduction_each_side(k):
    """Three phase crossovers (factors 0.98/k, 1808/k, 33600/k): python-control's gain margin is
    the one nearest 0 dB (k = 1: the reduction 0.98; k = 1000: the increase 1.81, not the smallest
    factor 0.001; k = 5000: the reduction 0.36 between two factors below one and one above); the
    increase margin is the smallest factor above one, the reduction margin the largest below.
    Stability against the roots of den + num."""
    num, den, (A, B, C) = _conditional(k)
    crossings = _phase_crossings(num, den)
    assert len(crossings) == 3
    m = mg.loop_margins(A, B, C, "pitch", "elevator")
    nearest = min(crossings, key=lambda x: abs(math.log(x[1])))
    assert m.gain_margin_db == pytest.approx(20.0 * math.log10(nearest[1]), abs=1e-7)
    assert m.gain_margin_frequency_radps == pytest.approx(nearest[0], rel=1e-9)
    up = min(g for _, g in crossings if g > 1.0)
    down = max(g for _, g in crossings if g < 1.0)
    assert m.gain_increase_margin_db == pytest.approx(20.0 * math.log10(up), abs=1e-7)
    assert m.gain_reduction_margin_db == pytest.approx(20.0 * math.log10(down), abs=1e-7)
    poles = np.roots(np.polyadd(den, num))
    assert m.closed_loop_unstable_poles == np.count_nonzero(poles.real > 0.0)


def test_a_negative_phase_margin_has_the_delay_margin_of_the_lag_to_minus_one():
    """L = 60/(s + 1)³: at ω_c = √(60^(2/3) − 1) the phase is −3 atan ω_c = −224.8°, the phase
    margin −44.8°; the delay that takes L(jω_c) to −1 adds a lag of 360° − 44.8°."""
    m = mg.loop_margins(*_cubic(60.0), "pitch", "elevator")
    wc = math.sqrt(60.0 ** (2.0 / 3.0) - 1.0)
    pm = 180.0 - 3.0 * math.degrees(math.atan(wc))
    assert pm < 0.0 and m.phase_margin_deg == pytest.approx(pm, abs=1e-9)
    assert m.delay_margin_s == pytest.approx(math.radians(360.0 + pm) / wc, rel=1e-12)


def test_each_condition_takes_its_own_compensator_matrices():
    """A compensator scheduled over two conditions, 10 k/(s + 10) on q into the elevator with
    k = 2 at C1 and 6 at C2: each condition's pitch loop is k·10/((s + 10)(s + 1)³), its gain
    crossover where that has modulus one."""
    from scipy.optimize import brentq

    from fcs_design.laws.elements.state_space import StateSpace

    points = tuple((name, ((-10.0,),), ((10.0,),), ((k,),), ((0.0,),)) for name, k in (("C1", 2.0), ("C2", 6.0)))
    elements = LoopElements(compensators=(StateSpace("longitudinal", ("K_q",), ("elevator",), points),))
    analysis = SimpleNamespace(conditions=[_condition("C1", _pitch_model()), _condition("C2", _pitch_model())])
    margins = mg.design_margins(analysis, {"C1": {"K_q": 0.0}, "C2": {"K_q": 0.0}}, elements)
    for name, k in (("C1", 2.0), ("C2", 6.0)):
        wc = brentq(lambda w: abs(k * 10.0 / ((1j * w + 10.0) * (1j * w + 1.0) ** 3)) - 1.0, 0.1, 10.0, xtol=1e-14)
        assert margins[name]["pitch"].crossovers_radps == pytest.approx((wc,), rel=1e-10)


def test_the_disk_margin_is_taken_over_the_callers_band():
    """L = 0.04/(s + 0.01)² passes close to −1 at ω = 0.2 rad/s (|L| = 1, phase −177°): graded
    from 0.1 rad/s the disk margin is that dip's, 0.1; from 0.377 rad/s it is far larger, at
    the band's lower end."""
    A = np.array([[-0.01, 0.0], [1.0, -0.01]])
    B, C = np.array([[1.0], [0.0]]), np.array([[0.0, 0.04]])
    found = []
    for low in (0.1, mg.MIN_FREQUENCY_RADPS):
        m = mg.loop_margins(A, B, C, "pitch", "elevator", min_frequency_radps=low)
        w = np.logspace(math.log10(low), 3.5, 200001)
        f = ratio(0.04 / (1j * w + 0.01) ** 2)
        assert m.disk_margin == pytest.approx(f.min(), rel=1e-6) and m.disk_margin <= f.min()
        assert m.disk_frequency_radps == pytest.approx(w[np.argmin(f)], rel=1e-4)
        found.append(m)
    assert found[0].disk_margin < 0.11 and found[1].disk_margin > 1.0
    assert found[1].disk_frequency_radps == pytest.approx(mg.MIN_FREQUENCY_RADPS, rel=1e-12)


def test_the_band_edge_is_a_grid_point_wherever_the_caller_puts_it():
    """The same loop graded from 0.3 rad/s (above its dip at 0.2): the disk margin's minimum is the
    band's lower end itself."""
    A = np.array([[-0.01, 0.0], [1.0, -0.01]])
    B, C = np.array([[1.0], [0.0]]), np.array([[0.0, 0.04]])
    m = mg.loop_margins(A, B, C, "pitch", "elevator", min_frequency_radps=0.3)
    assert m.disk_frequency_radps == 0.3
    assert m.disk_margin == pytest.approx(ratio(0.04 / (0.3j + 0.01) ** 2), rel=1e-12)


# --- the Nyquist count of a delayed loop ------------------------------------------------------------

def _delay_margin(num, den):
    """(ω_c, delay margin) of num/den at its one gain crossover, by bisection on |L| = 1."""
    from scipy.optimize import brentq

    wc = brentq(lambda w: abs(freq(num, den, w)) - 1.0, 1e-3, 1e3, xtol=1e-14)
    pm = math.degrees(np.angle(freq(num, den, wc))) % 360.0 - 180.0
    return wc, math.radians(pm) / wc


@pytest.mark.parametrize("num, den", [([2.0], np.poly([-1.0, -1.0, -1.0])), ([2.0], [1.0, -1.0]),
                                      ([400.0, 200.0], np.polymul(np.poly([1.5, -4.0]), [1.0, 20.0]))],
                         ids=["2/(s+1)^3", "2/(s-1)", "unstable short period"])
def test_a_delayed_loop_is_stable_up_to_its_delay_margin_by_the_nyquist_count(num, den):
    """Counted by the encirclements of −1 (P − N): no right-half-plane pole with 95 % of the
    delay margin, two with 105 % (a pair crosses the axis at ω_c), as the Padé count says."""
    A, B, C = tf_ss(num, den)
    _, dm = _delay_margin(num, den)
    P = int(np.sum(np.roots(den).real > 0.0))
    for tau, poles in ((0.95 * dm, 0), (1.05 * dm, 2)):
        m = mg.loop_margins(A, B, C, "pitch", "elevator", tau)
        assert (m.stability_method, m.unstable_poles, m.closed_loop_unstable_poles) == ("nyquist", P, poles)
        assert mg._pade_unstable(A, B, C, tau) == poles


def test_a_long_delay_winds_the_loop_round_minus_one_more_than_once():
    """L = 20 e^{−sτ}/(s + 1) with τ = 1.2 s: |L| > 1 up to ω = √399 ≈ 20 rad/s, over which the
    delay's phase turns 24 rad: L crosses the real axis left of −1 at ω = ((2m+1)π − atan ω)/τ,
    each crossing a pair of right-half-plane roots of s + 1 + 20 e^{−sτ} (Padé count to compare)."""
    A, B, C = np.array([[-1.0]]), np.array([[1.0]]), np.array([[20.0]])
    tau = 1.2
    m = mg.loop_margins(A, B, C, "pitch", "elevator", tau)
    crossings = 0
    for k in range(20):
        from scipy.optimize import brentq

        f = lambda w: math.atan(w) + tau * w - (2 * k + 1) * math.pi       # noqa: E731
        if f(1e4) < 0.0:
            break
        w = brentq(f, 0.0, 1e4)
        crossings += 20.0 / math.hypot(w, 1.0) > 1.0
    assert crossings >= 3
    assert (m.stability_method, m.closed_loop_unstable_poles) == ("nyquist", 2 * crossings)


def test_phase_crossovers_of_a_long_delay_are_every_one_up_to_the_grid_top():
    """L = 50 e^{−3 s}/(s + 1): phase crossovers 2π/3 = 2.1 rad/s apart up to 10^3.5 rad/s, each
    found (the grid's linear points are spaced by this loop's own delay)."""
    from scipy.optimize import brentq

    tau, k = 3.0, 50.0
    A, B, C = np.array([[-1.0]]), np.array([[1.0]]), np.array([[k]])
    gm, _, wpc, _, *_ = mg._system_crossings([(A, B, C)], tau)[0]
    phase = lambda w: math.atan(w) + tau * w          # noqa: E731
    count = 0
    while phase(mg._HIGH_RADPS) >= (2 * count + 1) * math.pi:
        count += 1
    assert len(wpc) == count > 1400
    first = brentq(lambda w: phase(w) - math.pi, 1e-6, 10.0, xtol=1e-15)
    assert min(wpc) == pytest.approx(first, rel=1e-12)


def test_two_gain_crossovers_in_adjacent_cells_of_the_grid_are_both_found():
    """L = 0.012·9/(s² + 0.006 s + 9) (peak 2 at ω = 3): |L| = 1 at ω₁ < 3 < ω₂. On a grid with
    one point between them, each crossover is bracketed by its own cell."""
    k, zeta, wn = 0.012, 0.001, 3.0
    A = np.array([[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]])
    B, C = np.array([[0.0], [1.0]]), np.array([[k * wn * wn, 0.0]])
    c = 1.0 - 2.0 * zeta ** 2
    exact = np.sqrt(wn ** 2 * (c + np.array([-1.0, 1.0]) * math.sqrt(c * c - (1.0 - k * k))))
    W = np.array([[0.5, 1.0, exact[0] - 1e-4, 3.0, exact[1] + 1e-4, 10.0, 100.0]])
    lam, V = np.linalg.eig(A)
    response = mg._Modal(lam[None], mg._residues(V[None], B[None], C[None]))
    [(gm, pm, wpc, wgc, alpha, w_alpha, turns)] = mg._group_margins(response, W, 0.0)
    assert np.allclose(sorted(wgc), exact, rtol=1e-12)
    # the second crossover in the grid's last cell
    [(gm, pm, wpc, wgc, alpha, w_alpha, turns)] = mg._group_margins(response, W[:, :5], 0.0)
    assert np.allclose(sorted(wgc), exact, rtol=1e-12)


@pytest.mark.parametrize("z, tau", [(1.0, 0.2), (1.0 / 1.4, 0.3)])
def test_the_crossing_at_zero_frequency_is_passed_in_the_direction_the_delay_turns_it(z, tau):
    """L = (s + z)/((s − 1)(s + 0.5)), L(0) = −2z < −1: an unstable airframe whose closed loop
    s² + 0.5 s + 0.5 (z = 1) is stable, within its delay margin. Near ω = 0 the phase of L
    leaves −180° at the rate 1/z − 1 and the delay's at −τ: which side of the real axis L goes
    to (z = 1: above, by the delay alone; z = 1/1.4: below, the delay turning less than L) is
    the direction the ω = 0 crossing is passed in: one counter-clockwise turn, Z = 1 − 1 = 0."""
    num, den = [1.0, z], np.poly([1.0, -0.5])
    A, B, C = tf_ss(num, den)
    m = mg.loop_margins(A, B, C, "pitch", "elevator", tau)
    assert (m.stability_method, m.unstable_poles, m.closed_loop_unstable_poles) == ("nyquist", 1, 0)
    assert m.delay_margin_s > 0.0 and mg._pade_unstable(A, B, C, tau) == 0
    assert np.all(np.roots(np.polyadd(den, num)).real < 0.0)


def test_a_gain_reduction_margin_short_of_6_db_on_a_stable_airframe():
    """The three-crossover loop with k = 1.2: a gain reduction of 0.98/1.2 (−1.8 dB) reaches −1;
    the airframe is stable, the line says no more than the requirement."""
    num, den, (A, B, C) = _conditional(1.2)
    down = max(g for _, g in _phase_crossings(num, den) if g < 1.0)
    m = mg.loop_margins(A, B, C, "pitch", "elevator")
    assert m.unstable_poles == 0
    assert (f"pitch loop (broken at the elevator): gain-reduction margin {20.0 * math.log10(down):.2f} dB "
            "(required <= -6 dB)") in m.failures


def test_a_root_on_the_imaginary_axis_to_round_off_is_not_in_the_right_half_plane():
    """Counted unstable: real part above 1e-9 (1 + |root|), the round-off of an eigenvalue
    solve of a pole on the jω axis; below it, on the axis, not counted."""
    roots = np.array([2j, -2j, 1e-12 + 3j, -1e-10 + 5j, 1e-9 + 10j, 2.5e-9 + 1j, 1e-3, -1e-3])
    assert mg._right_half_plane(roots).tolist() == [False, False, False, False, False, True, True, False]


def test_every_interval_whose_chord_dips_below_the_grid_minimum_is_searched():
    """Random loops' grid values: wherever the chord L_k -> L_k+1 passes closer to −1 than the
    grid minimum (its ratio below α), that interval lies inside a bracket; and every bracket
    is such an interval or one about a grid local minimum."""
    rng = np.random.default_rng(23)
    rows, points = 12, 40
    W = np.tile(np.arange(1.0, points + 1.0), (rows, 1))
    L = -1.0 + rng.normal(size=(rows, points)) * 1.5 + 1j * rng.normal(size=(rows, points)) * 1.5
    f = ratio(L)
    alpha = f.min(axis=1)
    j, lo, hi = mg._disk_brackets(W, L, f, alpha)
    chords = mg._chord_ratio(L[:, :-1], L[:, 1:])
    needed = np.argwhere(chords < alpha[:, None])
    assert len(needed) > 10
    for row, k in needed:
        inside = (j == row) & (lo <= W[row, k]) & (hi >= W[row, k + 1])
        assert inside.any(), (row, k)
    for row, a, b in zip(j, lo, hi):
        k = int(a) - 1
        chord = mg._chord_ratio(L[row, k:k + 1], L[row, k + 1:k + 2])[0]
        local = b - a == 2.0 and f[row, k + 1] <= 1.1 * alpha[row]
        assert chord < alpha[row] or local


def test_the_zeros_of_each_loop_of_a_stack_are_found_on_its_own_scale():
    """L = (1e-12 s² + s + 2)/((s + 1)(s + 3)(s + 4)): its first Markov parameter is zero to
    1e-12 of its norms (relative degree 2: the zero −2 and two at the origin), whether the
    state is scaled by 1e-6 or 1e6, and in one stack with both."""
    A, B, C = tf_ss([1e-12, 1.0, 2.0], np.poly([-1.0, -3.0, -4.0]))
    scaled = [(A, B * 1e6, C * 1e-6), (A, B * 1e-6, C * 1e6)]
    for stack in (scaled[:1], scaled[1:], scaled):
        Z = mg._zeros(*(np.stack(x) for x in zip(*stack)))
        for z in Z:
            assert sorted(z.real) == pytest.approx([-2.0, 0.0, 0.0], abs=1e-6) and np.allclose(z.imag, 0.0, atol=1e-6)


def test_illinois_converges_superlinearly_in_about_eight_steps():
    """The Illinois steps, not bisection's forty-odd: smooth roots to a relative 1e-14 in at
    most ten evaluations after the two ends (counted per bracket, the frozen ones not
    evaluated again)."""
    calls = []

    def g(i, x):
        calls.append(len(i))
        return np.cos(x) - np.array([0.0, 0.5, -0.2, 0.9])[i]

    lo, hi = np.array([1.0, 0.5, 1.0, 0.1]), np.array([2.0, 1.5, 2.5, 0.9])
    roots = mg._illinois(g, lo, hi)
    assert roots == pytest.approx([math.pi / 2.0, math.acos(0.5), math.acos(-0.2), math.acos(0.9)], rel=1e-14)
    assert len(calls) <= 12 and sum(calls) <= 4 * 12
    # x⁸ = 0.1, where plain regula falsi creeps: still within twenty evaluations
    calls.clear()
    mg._illinois(lambda i, x: (calls.append(1), x ** 8 - 0.1)[1], np.array([0.0]), np.array([1.0]))
    assert len(calls) <= 20


def test_golden_minimum_returns_the_point_whose_value_it_returns():
    """Over brackets whose last interior points fall either way, x is where f takes the value."""
    centres = np.array([0.1, 0.23, 0.37, 0.41, 0.59, 0.66, 0.78, 0.93])
    f = lambda i, x: np.abs(x - centres[i]) + 0.3 * (x - centres[i]) ** 2 + 0.05 * x     # noqa: E731
    x, value = mg._golden_minimum(f, np.zeros(8), np.ones(8))
    assert np.array_equal(value, f(np.arange(8), x))
    assert x == pytest.approx(centres, abs=1e-6)


def test_the_chord_ratio_of_short_chords_about_minus_one():
    """Chords of length 0.02-0.1 passing near −1 (their minimum inside, the quadratics small)."""
    rng = np.random.default_rng(7)
    L0 = -1.0 + 0.05 * (rng.normal(size=60) + 1j * rng.normal(size=60))
    L1 = L0 + 0.05 * (rng.normal(size=60) + 1j * rng.normal(size=60))
    ours = mg._chord_ratio(L0, L1)
    brute = _brute_chord(L0, L1, n=40001)
    assert np.all(ours <= brute + 1e-12)
    assert np.allclose(ours, brute, rtol=1e-6, atol=1e-5)


def test_two_dips_in_one_batch_each_take_their_own_lowest_refined_minimum():
    """Sharp dips (ω = 5 and 7 rad/s, ζ = 0.002) batched: each loop's disk margin is the
    lowest of its refined minima, as alone."""
    systems = []
    for wn in (5.0, 7.0):
        systems.append((np.array([[0.0, 1.0], [-wn * wn, -0.004 * wn]]), np.array([[0.0], [1.0]]),
                        np.array([[wn * wn, 0.0]])))
    # and loops with two dips each (modes at 3 and 20 rad/s, then 3.2 and 21, side by side): both
    # refined below the grid minimum, the lower one is the disk margin, the second loop's too
    def double(w1, w2):
        A = np.zeros((4, 4))
        A[:2, :2], A[2:, 2:] = [[0.0, 1.0], [-w1 * w1, -0.004 * w1]], [[0.0, 1.0], [-w2 * w2, -0.004 * w2]]
        return A, np.array([[0.0], [1.0], [0.0], [1.0]]), np.array([[w1 * w1, 0.0, w2 * w2, 0.0]])

    doubles = [double(3.0, 20.0), double(3.2, 21.0)]
    batched = mg.many_loop_margins(doubles, [("pitch", "elevator")] * 2)
    assert batched == [mg.loop_margins(A, B, C, "pitch", "elevator") for A, B, C in doubles]
    w = np.linspace(28.5, 30.5, 600001)
    s = 1j * w
    L = 3.2 ** 2 / (s * s + 0.0128 * s + 3.2 ** 2) + 441.0 / (s * s + 0.084 * s + 441.0)
    assert batched[1].disk_margin == pytest.approx(ratio(L).min(), rel=1e-5)
    batched = mg.many_loop_margins(systems, [("pitch", "elevator")] * 2)
    alone = [mg.loop_margins(A, B, C, "pitch", "elevator") for A, B, C in systems]
    assert batched == alone
    for m, wn in zip(batched, (5.0, 7.0)):
        w = np.linspace(1.38 * wn, 1.45 * wn, 400001)
        assert m.disk_margin == pytest.approx(ratio(freq([wn * wn], [1.0, 0.004 * wn, wn * wn], w)).min(), rel=1e-5)
