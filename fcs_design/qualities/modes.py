"""Mode identification: short period, phugoid, roll subsidence, spiral, Dutch roll.

Modes are recognised by their dynamics and eigenvector content, never by their
position in an eigenvalue list. State vectors are in the package's canonical form:

* longitudinal ``("u", "alpha", "q", "theta")``: Δu/U0 [-], α [rad], q [rad/s], θ [rad];
* lateral ``("beta", "phi", "p", "r")``: β [rad], φ [rad], p [rad/s], r [rad/s].

A matrix may carry further states after these (actuators, filters); the rigid-body
modes are found among its eigenvalues by their participation in the rigid-body
states.

Method
------
For every eigenvalue λ_i the participation factor of state k is
|v_ki · w_ik|, with v the right and w the left eigenvectors, normalised so that
the factors of one eigenvalue sum to one. Unlike eigenvector components, these
do not change when a state is rescaled (degrees for radians, ft/s for m/s), so
they compare α with q, or β with r, on equal terms.

1. The four rigid-body roots are the real roots and conjugate pairs whose summed
   participation in the four canonical states is largest; any other roots
   (actuators, washout filters, ...) are listed in ``notes`` and ignored.
2. The four rigid-body roots are split into two groups of two, each either a
   conjugate pair or two real roots. Longitudinally the short period is the
   group dominated by α and q, the phugoid the group dominated by u and θ;
   laterally the Dutch roll is the group dominated by β and r and the other
   group holds roll and spiral, which are dominated by φ and p.
3. Two real roots where a pair is expected are reported as a ``split`` mode. If
   the roll/spiral group is a complex pair it is the coupled ``roll_spiral``
   oscillation (lateral phugoid); if it is two real roots the faster one is the
   roll subsidence and the slower one the spiral.
4. When the eigenvector content does not separate the groups clearly, the
   modes are None and a note says why, rather than a guessed label.

Closed loops
------------
Participation alone can nearly tie in a closed loop: a yaw damper mixes β and r
into the roll and spiral roots (the MathWorks 747 at K_r = 2.85: β+r shares 0.56
against 0.51), and an actuator or washout root may carry more airframe
participation than a rigid-body one. Given the loop with every gain zero
(``open_loop``), the closed-loop roots are named as a flight-control engineer reads a
root locus: the loop is affine in its gains, A(t) = A0 + t (A − A0), so every root
moves continuously from an open-loop root (t = 0: the airframe modes, identified
above, and the loop elements' poles) to a closed-loop one (t = 1). The roots are
followed on a grid of t, batched over many loops, with steps halved where roots
of different origins come close; real roots keep their order along the real axis
while they stay real. Each closed-loop root inherits the name of the branch it
ends. Where branches meet (two real roots forming a pair, roots too close to tell
at the smallest step) the roots share their origins; then, and only then, the
choice is made by participation (overlap with the mode's open-loop participation),
and a mode is reported as not identified when choices scoring within 0.1 of the
best give it different roots (a note names the branches that met). A real mode
(roll, spiral) that forms a pair with an element's pole is graded on the pair's
real part when ζ ≥ 0.7, else not identified; a pair with ζ > 0.995 counts as two
real roots. Participation alone is kept as a cross-check: a note says where it
confidently names the roots otherwise.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from fcs_design.lru import LRU
from fcs_design.states import LATERAL_STATES, LONGITUDINAL_STATES
import scipy.linalg

__all__ = [
    "Mode",
    "LongitudinalModes",
    "LateralModes",
    "LONGITUDINAL_STATES",
    "LATERAL_STATES",
    "identify_longitudinal",
    "identify_lateral",
    "eigen_decompositions",
    "RootLocus",
    "follow_root_loci",
]

# the canonical states, declared at the bottom (fcs_design.states) and re-exported here

_LN2 = math.log(2.0)

# The two groups' shares of their characteristic states (α+q, or β+r) must
# differ by at least this much for the labels to mean anything; below it the
# modes are coupled beyond naming.
_MIN_CONTENT_MARGIN = 0.2

# A mode whose characteristic share is under this is still labelled (it wins
# the comparison) but the user is told the identification is weak.
_WEAK_CONTENT = 0.6

# Roots spending less than this share of their participation in the rigid-body
# states are flagged: the rigid-body mode is strongly coupled with an actuator
# or filter.
_MIN_RIGID_SHARE = 0.5


@dataclass(frozen=True)
class Mode:
    """One identified mode.

    Attributes
    ----------
    name : str
        ``short_period``, ``phugoid``, ``roll_subsidence``, ``spiral``,
        ``dutch_roll`` or ``roll_spiral`` (roll and spiral coupled into one
        oscillation, the "lateral phugoid").
    shape : str
        ``oscillatory`` (a complex pair), ``real`` (one real root) or ``split``
        (a mode normally oscillatory that has split into two real roots).
    eigenvalues : tuple of complex
        The mode's roots [1/s]: one for a real mode, two otherwise (the pair
        with positive imaginary part first; for a split pair the root with the
        larger real part, i.e. the slower or the unstable one, first).
    natural_frequency_radps : float or None
        ω_n = |λ| for a pair; √(λ1 λ2) for a split pair whose roots are both
        stable; None for a real mode and for a split pair with a root at or
        right of the origin.
    damping_ratio : float or None
        ζ = −Re λ / |λ| for a pair (negative when unstable); −(λ1+λ2) / (2√(λ1 λ2))
        (≥ 1) for a split pair whose roots are both stable; None otherwise.
    time_constant_s : float or None
        −1/λ for a real root; 1/(ζ ω_n) for a pair; for a split pair, that of
        its slower root. None when the mode is not stable (a negative time
        constant would read as a fast mode; see ``time_to_double_s``).
    time_to_double_s : float or None
        ln 2 / σ where σ > 0 is the largest growth rate among the mode's roots
        (the one that sets how fast the motion diverges); None when stable.
    time_to_half_s : float or None
        ln 2 / |σ| for a stable mode (its slowest root); None when unstable.
    note : str or None
        Anything the user should know (e.g. "short period split into two real roots").
    participation : tuple of (str, float)
        Participation of each state of the matrix in this mode (mean over its
        roots), largest first; the shares sum to one.
    phi_beta_ratio : float or None
        Dutch roll only: |φ/β|d, the ratio of the bank-angle and sideslip
        amplitudes in the mode's right eigenvector, both in radians (MIL-F-8785C
        3.3.1.1; the same in degrees). None for other modes and for a split pair.
    """

    name: str
    shape: str
    eigenvalues: tuple
    natural_frequency_radps: float | None
    damping_ratio: float | None
    time_constant_s: float | None
    time_to_double_s: float | None
    time_to_half_s: float | None
    note: str | None = None
    participation: tuple = ()
    phi_beta_ratio: float | None = None


@dataclass(frozen=True)
class LongitudinalModes:
    """Longitudinal modes of one model; a mode that cannot be identified is None.

    ``eigenvalues`` holds every eigenvalue of the matrix (fastest first);
    ``ignored_eigenvalues`` those not attributed to the rigid body (actuator,
    filter roots), each also described in ``notes``.
    """

    short_period: Mode | None
    phugoid: Mode | None
    eigenvalues: tuple
    notes: tuple = field(default_factory=tuple)
    ignored_eigenvalues: tuple = field(default_factory=tuple)


@dataclass(frozen=True)
class LateralModes:
    """Lateral-directional modes of one model.

    Exactly one of (``roll_subsidence`` and ``spiral``) or ``roll_spiral`` is set
    when the roll and spiral roots are found; a mode that cannot be identified is None.
    ``eigenvalues`` and ``ignored_eigenvalues`` are as in :class:`LongitudinalModes`.
    """

    roll_subsidence: Mode | None
    spiral: Mode | None
    dutch_roll: Mode | None
    roll_spiral: Mode | None
    eigenvalues: tuple
    notes: tuple = field(default_factory=tuple)
    ignored_eigenvalues: tuple = field(default_factory=tuple)


@dataclass(frozen=True)
class _RootGroup:
    """A real root or a conjugate pair with its participation factors."""

    eigenvalues: tuple  # Python complex; positive imaginary part first
    participation: np.ndarray  # over all states of A, sums to one
    rigid_share: float  # part of the participation in the four rigid-body states
    content: np.ndarray  # over the canonical states, renormalised to sum to one
    vector: np.ndarray = None  # right eigenvector of the first root, over all states of A
    indices: tuple = ()  # positions of the roots in the decomposition's eigenvalue array

    @property
    def size(self):
        return len(self.eigenvalues)


@dataclass(frozen=True)
class _Analysis:
    """Eigen-analysis of one matrix, with the rigid-body roots singled out."""

    state_names: tuple
    eigenvalues: tuple
    rigid_groups: tuple
    ignored_eigenvalues: tuple
    notes: tuple
    groups: tuple = ()            # every _RootGroup, in decomposition order
    participation: np.ndarray = None  # (states, roots), columns sum to one
    roots: np.ndarray = None      # the decomposition's eigenvalues, in its order
    root_values: tuple = ()       # the same as Python complex numbers


def identify_longitudinal(A, states=LONGITUDINAL_STATES, eigen=None, open_loop=None):
    """Identify the short period and phugoid of a longitudinal state matrix.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Real state matrix, n ≥ 4. Its rows/columns are named by ``states``.
    states : sequence of str, optional
        Names of the states of ``A``, in order. Must contain ``u`` (Δu/U0),
        ``alpha`` [rad], ``q`` [rad/s] and ``theta`` [rad] once each, in any
        order; other names are extra (non-rigid-body) states.
    eigen : tuple (eigenvalues, left, right), optional
        A decomposition of ``A`` already computed (e.g. batched over many closed
        loops by :func:`eigen_decompositions`); columns of ``left`` and ``right``
        are the left and right eigenvectors, in any normalisation.
    open_loop : array_like (n, n) or RootLocus, optional
        For a closed loop: the same loop with every gain zero (airframe and loop
        elements, same states), or its :class:`RootLocus` from
        :func:`follow_root_loci`. The modes are then the ends of the root-locus
        branches of the open loop's modes (see "Closed loops" in the module notes).

    Returns
    -------
    LongitudinalModes
        The short period (the two roots dominated by α and q) and phugoid (the
        two dominated by u and θ), each a pair or a ``split`` pair of real roots,
        with notes on anything unusual.

    Raises
    ------
    ValueError
        If ``A`` is not a finite real square matrix matching ``states``, or a
        state name is missing or repeated.

    Examples
    --------
    >>> A = [[-0.0092, 0.0223, 0.0, -0.0382],
    ...      [-0.0765, -1.0798, 1.0, 0.0],
    ...      [0.0237, -9.5021, -0.8851, 0.0],
    ...      [0.0, 0.0, 1.0, 0.0]]
    >>> modes = identify_longitudinal(A)
    >>> sp = modes.short_period
    >>> sp.shape, round(sp.natural_frequency_radps, 3), round(sp.damping_ratio, 3)
    ('oscillatory', 3.234, 0.304)
    >>> sp.eigenvalues[0].imag > 0
    True
    >>> round(modes.phugoid.damping_ratio, 3)
    0.085
    """
    if open_loop is not None:
        return _by_continuation(A, states, eigen, open_loop, _LONGITUDINAL)
    return _longitudinal_from(_analyse(A, states, LONGITUDINAL_STATES, eigen))[0]


def _longitudinal_from(analysis):
    """Participation identification of an analysed matrix: (LongitudinalModes, {mode: groups})."""
    notes = list(analysis.notes)
    sp_groups, ph_groups, sp_share, ph_share = _best_split(analysis.rigid_groups, _ALPHA_Q)
    if sp_share - ph_share < _MIN_CONTENT_MARGIN:
        notes.append(
            "short period and phugoid cannot be told apart: the α+q participation "
            f"of the candidate groups is {sp_share:.2f} and {ph_share:.2f} "
            f"(roots {_format_groups(analysis.rigid_groups)})"
        )
        return LongitudinalModes(None, None, analysis.eigenvalues, tuple(notes),
                                 analysis.ignored_eigenvalues), {}

    names = analysis.state_names
    short_period = _pair_like_mode("short_period", "short period", sp_groups, names)
    phugoid = _pair_like_mode("phugoid", "phugoid", ph_groups, names)
    if sp_share < _WEAK_CONTENT or 1.0 - ph_share < _WEAK_CONTENT:
        notes.append(
            "weakly separated modes: α+q share of the short period "
            f"{sp_share:.2f}, u+θ share of the phugoid {1.0 - ph_share:.2f}"
        )
    if _speed(sp_groups) < _speed(ph_groups):
        notes.append(
            "the α/q-dominated roots are slower than the u/θ-dominated ones; "
            "labels follow the eigenvector content"
        )
    return LongitudinalModes(
        short_period, phugoid, analysis.eigenvalues,
        tuple(notes + _mode_notes(short_period, phugoid)),
        analysis.ignored_eigenvalues,
    ), {"short_period": sp_groups, "phugoid": ph_groups}


def identify_lateral(A, states=LATERAL_STATES, eigen=None, open_loop=None):
    """Identify roll subsidence, spiral, Dutch roll (or roll-spiral) of a lateral matrix.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Real state matrix, n ≥ 4. Its rows/columns are named by ``states``.
    states : sequence of str, optional
        Names of the states of ``A``, in order. Must contain ``beta`` [rad],
        ``phi`` [rad], ``p`` and ``r`` [rad/s] once each, in any order; other
        names are extra (non-rigid-body) states.
    eigen : tuple (eigenvalues, left, right), optional
        A decomposition of ``A`` already computed, as for :func:`identify_longitudinal`.
    open_loop : array_like (n, n) or RootLocus, optional
        For a closed loop, the loop with every gain zero, as for
        :func:`identify_longitudinal`.

    Returns
    -------
    LateralModes
        The Dutch roll (the two roots dominated by β and r, a pair or a
        ``split`` pair), and either the roll subsidence (faster) and spiral
        (slower) real roots or, if those have coupled into a complex pair, the
        ``roll_spiral`` oscillation; with notes on anything unusual.

    Raises
    ------
    ValueError
        If ``A`` is not a finite real square matrix matching ``states``, or a
        state name is missing or repeated.

    Examples
    --------
    >>> A = [[-0.2953, 0.0382, 0.0, -1.0],
    ...      [0.0, 0.0, 1.0, 0.0],
    ...      [-58.7003, -0.0314, -2.3503, -0.1932],
    ...      [11.6716, 0.0063, -0.0711, -0.7778]]
    >>> modes = identify_lateral(A)
    >>> round(modes.dutch_roll.damping_ratio, 3), round(modes.dutch_roll.natural_frequency_radps, 3)
    (0.095, 3.529)
    >>> round(modes.roll_subsidence.time_constant_s, 3)
    0.37
    >>> modes.spiral.time_to_double_s is None, modes.roll_spiral is None
    (True, True)
    >>> round(modes.dutch_roll.phi_beta_ratio, 3)   # |phi/beta| of the Dutch-roll eigenvector
    4.117
    """
    if open_loop is not None:
        return _by_continuation(A, states, eigen, open_loop, _LATERAL)
    return _lateral_from(_analyse(A, states, LATERAL_STATES, eigen))[0]


_ALPHA_Q = [LONGITUDINAL_STATES.index("alpha"), LONGITUDINAL_STATES.index("q")]
_BETA_R = [LATERAL_STATES.index("beta"), LATERAL_STATES.index("r")]


def _longitudinal_groups(analysis):
    """The ``{mode: groups}`` of :func:`_longitudinal_from` alone."""
    sp_groups, ph_groups, sp_share, ph_share = _best_split(analysis.rigid_groups, _ALPHA_Q)
    if sp_share - ph_share < _MIN_CONTENT_MARGIN:
        return {}
    return {"short_period": sp_groups, "phugoid": ph_groups}


def _lateral_groups(analysis):
    """The ``{mode: groups}`` of :func:`_lateral_from` alone."""
    dr_groups, rest_groups, dr_share, rest_share = _best_split(analysis.rigid_groups, _BETA_R)
    if dr_share - rest_share < _MIN_CONTENT_MARGIN:
        return {}
    return {"dutch_roll": dr_groups, "roll_spiral": rest_groups}


def _lateral_from(analysis):
    """Participation identification of an analysed matrix: (LateralModes, {mode: groups}).

    Roll and spiral are returned together as ``roll_spiral`` groups (a pair or two
    real roots) in the mapping.
    """
    notes = list(analysis.notes)
    dr_groups, rest_groups, dr_share, rest_share = _best_split(analysis.rigid_groups, _BETA_R)
    if dr_share - rest_share < _MIN_CONTENT_MARGIN:
        notes.append(
            "Dutch roll cannot be told apart from roll and spiral: the β+r "
            f"participation of the candidate groups is {dr_share:.2f} and "
            f"{rest_share:.2f} (roots {_format_groups(analysis.rigid_groups)})"
        )
        return LateralModes(None, None, None, None, analysis.eigenvalues,
                            tuple(notes), analysis.ignored_eigenvalues), {}

    names = analysis.state_names
    dutch_roll = _pair_like_mode("dutch_roll", "Dutch roll", dr_groups, names)
    if dutch_roll.shape == "oscillatory":
        dutch_roll = dataclasses.replace(dutch_roll, phi_beta_ratio=_amplitude_ratio(
            dr_groups[0].vector, names.index("phi"), names.index("beta")))
    if dr_share < _WEAK_CONTENT or 1.0 - rest_share < _WEAK_CONTENT:
        notes.append(
            f"weakly separated modes: β+r share of the Dutch roll {dr_share:.2f}, "
            f"φ+p share of roll/spiral {1.0 - rest_share:.2f}"
        )

    roll = spiral = roll_spiral = None
    if len(rest_groups) == 1:
        # A complex pair where two real roots are expected: roll and spiral
        # have coalesced into one slow oscillation.
        roll_spiral = _oscillatory_mode(
            "roll_spiral", rest_groups[0], names,
            "roll and spiral coupled into one oscillatory pair (lateral phugoid)",
        )
    else:
        slow, fast = sorted(rest_groups, key=lambda g: abs(g.eigenvalues[0]))
        roll = _real_mode("roll_subsidence", fast, names)
        spiral = _real_mode("spiral", slow, names)
        p_index, phi_index = LATERAL_STATES.index("p"), LATERAL_STATES.index("phi")
        if fast.content[p_index] < slow.content[p_index] or \
                slow.content[phi_index] < fast.content[phi_index]:
            notes.append(
                "roll and spiral assigned by speed, but the faster root does not "
                "carry more of the p participation, or the slower more of the φ "
                "participation, than the other"
            )
    return LateralModes(
        roll, spiral, dutch_roll, roll_spiral, analysis.eigenvalues,
        tuple(notes + _mode_notes(dutch_roll, roll, spiral, roll_spiral)),
        analysis.ignored_eigenvalues,
    ), {"dutch_roll": dr_groups, "roll_spiral": rest_groups}


def eigen_decompositions(A):
    """Eigenvalues, left and right eigenvectors of a stack of matrices, batched.

    Parameters
    ----------
    A : array_like, shape (N, n, n)

    Returns
    -------
    list of (eigenvalues, left, right)
        One decomposition per matrix, in the form :func:`identify_longitudinal`
        and :func:`identify_lateral` accept as ``eigen``.

    Examples
    --------
    >>> import numpy as np
    >>> [(w, left, right)] = eigen_decompositions(np.diag([-1.0, -2.0])[None])
    >>> sorted(w.real.tolist())
    [-2.0, -1.0]
    """
    A = np.asarray(A, dtype=float)
    eigenvalues, right = np.linalg.eig(A)
    # rows of V^-1 are the left eigenvectors (conjugated); columns here, as scipy gives them
    left = np.conj(np.swapaxes(np.linalg.inv(right), -1, -2))
    return [(eigenvalues[i], left[i], right[i]) for i in range(A.shape[0])]


def _analyse(A, states, canonical, eigen=None, validated=False, notes=True):
    """Validate the input, eigen-decompose and pick the four rigid-body roots.

    ``validated``: ``A`` is already a float array matching ``states`` (from
    :func:`_validated`), so it is not checked again. ``notes=False`` leaves the notes
    out (an open loop whose modes only label the root loci's starts).
    """
    with_notes = notes
    if validated:
        state_names = tuple(states)
    else:
        A, state_names = _validated(A, states, canonical)
    rigid_index = [state_names.index(name) for name in canonical]

    if eigen is None:
        # A is finite (validated): no second check
        eigenvalues, left, right = scipy.linalg.eig(A, left=True, right=True, check_finite=False)
    else:
        eigenvalues, left, right = eigen
    # |v_ki w_ki| is invariant under any diagonal rescaling of the states: v_k
    # scales by d_k and w_k by 1/d_k. Normalising each column makes the common
    # factor 1/(w_i^H v_i) irrelevant, so near-defective roots do not blow up.
    magnitude = np.abs(right) * np.abs(left)
    totals = magnitude.sum(axis=0)
    totals[totals == 0.0] = 1.0
    participation = magnitude / totals

    values = np.asarray(eigenvalues).tolist()      # Python complex: cheaper one at a time
    members_of = _conjugate_groups(values)
    # every group's mean participation at once (rows), the same arithmetic as one by one:
    # (first + second) / 2 for a pair, and a real root's own column ((a + a) / 2 = a exactly)
    columns = participation.T
    first = [m[0] for m in members_of]
    shares = (columns[first] + columns[[m[-1] for m in members_of]]) / 2.0
    rigid = shares[:, rigid_index]
    rigid_shares = rigid.sum(axis=1)
    positive = rigid_shares > 0.0
    if positive.all():
        contents = rigid / rigid_shares[:, None]
    else:
        contents = np.full(rigid.shape, 0.25)
        contents[positive] = rigid[positive] / rigid_shares[positive, None]
    groups = [_RootGroup(tuple(values[i] for i in members), share, rigid_share, content, vector, members)
              for members, share, rigid_share, content, vector
              in zip(members_of, shares, rigid_shares.tolist(), contents, right.T[first])]

    rigid_groups = _rigid_body_groups(groups)
    notes = []
    ignored = []
    for group in groups:
        if any(group is chosen for chosen in rigid_groups):
            if with_notes and group.rigid_share < _MIN_RIGID_SHARE:
                notes.append(
                    f"rigid-body root {_format_roots(group.eigenvalues)} is strongly "
                    "coupled with the extra states (rigid-body participation "
                    f"{group.rigid_share:.2f})"
                )
            continue
        ignored.extend(group.eigenvalues)
        if not with_notes:
            continue
        dominant = state_names[int(group.participation.argmax())]
        described = (f"root {_format_roots(group.eigenvalues)} (rigid-body participation "
                     f"{group.rigid_share:.2f}, mostly '{dominant}')")
        if group.rigid_share >= _MIN_RIGID_SHARE:
            notes.append(
                f"{described} left out: more than four roots compete for the four "
                "rigid-body states, so the rigid-body modes are strongly coupled "
                "with the extra states"
            )
        else:
            notes.append(f"{described} is not rigid-body; ignored")
    return _Analysis(
        state_names,
        tuple(_sorted_fastest_first(values)),
        tuple(rigid_groups),
        tuple(_sorted_fastest_first(ignored)),
        tuple(notes),
        tuple(groups),
        participation,
        np.asarray(eigenvalues),
        tuple(values),
    )


def _validated(A, states, canonical):
    """Return ``A`` as a float array and the state names, or raise ValueError."""
    if isinstance(states, str):
        raise ValueError(f"expected states as a sequence of names, got the string {states!r}")
    state_names = tuple(states)
    try:
        names_known = (state_names, canonical) in _VALID_NAMES
    except TypeError:                  # an unhashable name: the checks below say what is wrong
        names_known = False
    if not names_known:
        _validate_names(state_names, canonical)
        if len(_VALID_NAMES) >= 1024:
            _VALID_NAMES.clear()
        _VALID_NAMES.add((state_names, canonical))
    return _validated_matrix(A, state_names), state_names


# (state names, canonical names) already found valid: a check sees the same few thousands
# of times. Bounded.
_VALID_NAMES = set()


def _validate_names(state_names, canonical):
    for name in state_names:
        if not isinstance(name, str):
            raise ValueError(f"expected state names as strings, got {name!r}")
    duplicates = sorted({name for name in state_names if state_names.count(name) > 1})
    if duplicates:
        raise ValueError(f"expected unique state names, got {', '.join(duplicates)} repeated")
    missing = [name for name in canonical if name not in state_names]
    if missing:
        raise ValueError(
            f"expected states {canonical} among the names, missing {', '.join(missing)}"
        )


def _validated_matrix(A, state_names):
    matrix = np.asarray(A)
    if matrix.dtype.kind == "c":
        raise ValueError("expected a real state matrix, got complex entries")
    try:
        matrix = matrix.astype(float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"expected a numeric state matrix, got {exc}") from None
    n = len(state_names)
    if matrix.shape != (n, n):
        raise ValueError(
            f"expected A of shape ({n}, {n}) to match {n} state names, got {matrix.shape}"
        )
    if not np.isfinite(matrix).all():
        raise ValueError("expected finite numbers in A, got NaN or infinity")
    return matrix


def _conjugate_groups(eigenvalues):
    """Index tuples: (i,) for a real root, (i, j) for a pair with Im λ_i > 0."""
    unused = set(range(len(eigenvalues)))
    groups = []
    for i in range(len(eigenvalues)):
        if i not in unused:
            continue
        unused.discard(i)
        if eigenvalues[i].imag == 0.0:
            groups.append((i,))
            continue
        # LAPACK returns exact conjugates for a real matrix; matching the
        # nearest one keeps this correct even if it did not.
        partner = min(unused, key=lambda j: abs(eigenvalues[j] - eigenvalues[i].conjugate()))
        unused.discard(partner)
        first, second = (i, partner) if eigenvalues[i].imag > 0 else (partner, i)
        groups.append((first, second))
    return groups


def _rigid_body_groups(groups):
    """The real roots and pairs, four roots in all, most rigid-body in total."""
    pairs = sorted((g for g in groups if g.size == 2), key=lambda g: -g.rigid_share)
    reals = sorted((g for g in groups if g.size == 1), key=lambda g: -g.rigid_share)
    # The score is additive over roots, so the best set of four roots is the
    # best of: two best pairs, best pair + two best reals, four best reals.
    candidates = []
    if len(pairs) >= 2:
        candidates.append(pairs[:2])
    if len(pairs) >= 1 and len(reals) >= 2:
        candidates.append(pairs[:1] + reals[:2])
    if len(reals) >= 4:
        candidates.append(reals[:4])
    best = max(candidates, key=lambda chosen: sum(g.rigid_share * g.size for g in chosen))
    return best


def _best_split(groups, characteristic):
    """Split four rigid-body roots into two groups of two roots.

    Returns ``(first, second, first_share, second_share)`` where ``first`` is
    the group with the largest share of the ``characteristic`` canonical states
    (e.g. α and q) relative to ``second``. Four roots made of pairs and real
    roots always admit at least one such split.
    """
    # each group's size, characteristic share and |λ|s once; then the arithmetic of
    # _share and _speed on them, term for term
    sizes = [g.size for g in groups]
    parts = [sum([float(g.content[k]) for k in characteristic]) for g in groups]
    magnitudes = [[abs(value) for value in g.eigenvalues] for g in groups]
    best = None
    for count in (1, 2):
        for chosen in itertools.combinations(range(len(groups)), count):
            rest = [i for i in range(len(groups)) if i not in chosen]
            first_size, second_size = sum(sizes[i] for i in chosen), sum(sizes[i] for i in rest)
            if first_size != 2 or second_size != 2:
                continue
            first_share = sum(sizes[i] * parts[i] for i in chosen) / first_size
            second_share = sum(sizes[i] * parts[i] for i in rest) / second_size
            speeds = [m for i in chosen for m in magnitudes[i]]
            key = (first_share - second_share, math.prod(speeds) ** (1.0 / len(speeds)))
            if best is None or key > best[0]:
                best = (key, [groups[i] for i in chosen], [groups[i] for i in rest], first_share, second_share)
    return best[1:]


def _share(groups, characteristic):
    """Mean share of the characteristic canonical states over the groups' roots."""
    # Python floats (numpy's sum of two entries is the same a + b), cheaper than arrays
    total = sum(g.size * sum([float(g.content[k]) for k in characteristic]) for g in groups)
    return total / sum(g.size for g in groups)


def _speed(groups):
    """Geometric mean of |λ| over the groups' roots: ω_n of the mode."""
    magnitudes = [abs(value) for g in groups for value in g.eigenvalues]
    return math.prod(magnitudes) ** (1.0 / len(magnitudes))


def _format_groups(groups):
    return "; ".join(_format_roots(g.eigenvalues) for g in groups)


def _pair_like_mode(name, label, groups, state_names):
    """A mode expected to be a pair: oscillatory, or split into two real roots."""
    if len(groups) == 1:
        return _oscillatory_mode(name, groups[0], state_names, None)
    return _split_mode(name, groups, state_names, f"{label} split into two real roots")


def _oscillatory_mode(name, group, state_names, note):
    root = group.eigenvalues[0]
    sigma = root.real
    frequency = abs(root)
    return Mode(
        name=name,
        shape="oscillatory",
        eigenvalues=group.eigenvalues,
        natural_frequency_radps=float(frequency),
        damping_ratio=float(-sigma / frequency),
        time_constant_s=float(-1.0 / sigma) if sigma < 0.0 else None,
        time_to_double_s=float(_LN2 / sigma) if sigma > 0.0 else None,
        time_to_half_s=float(_LN2 / -sigma) if sigma < 0.0 else None,
        note=note,
        participation=_participation(group.participation, state_names),
    )


def _real_mode(name, group, state_names):
    sigma = group.eigenvalues[0].real
    return Mode(
        name=name,
        shape="real",
        eigenvalues=(complex(sigma, 0.0),),
        natural_frequency_radps=None,
        damping_ratio=None,
        time_constant_s=float(-1.0 / sigma) if sigma < 0.0 else None,
        time_to_double_s=float(_LN2 / sigma) if sigma > 0.0 else None,
        time_to_half_s=float(_LN2 / -sigma) if sigma < 0.0 else None,
        note=None,
        participation=_participation(group.participation, state_names),
    )


def _split_mode(name, groups, state_names, note):
    # Larger real part first: for a stable mode that is the slower root, which
    # sets the time constant and the time to half; for an unstable one it is
    # the fastest-growing root, which sets the time to double.
    dominant, other = sorted((g.eigenvalues[0].real for g in groups), reverse=True)
    stable = dominant < 0.0
    frequency = damping = None
    if stable:
        frequency = math.sqrt(dominant * other)
        damping = -(dominant + other) / (2.0 * frequency)
    mean_participation = (groups[0].participation + groups[1].participation) / 2.0
    return Mode(
        name=name,
        shape="split",
        eigenvalues=(complex(dominant, 0.0), complex(other, 0.0)),
        natural_frequency_radps=frequency,
        damping_ratio=damping,
        time_constant_s=float(-1.0 / dominant) if stable else None,
        time_to_double_s=float(_LN2 / dominant) if dominant > 0.0 else None,
        time_to_half_s=float(_LN2 / -dominant) if stable else None,
        note=note,
        participation=_participation(mean_participation, state_names),
    )


def _amplitude_ratio(vector, numerator, denominator):
    """|v_num / v_den| of an eigenvector; inf when the denominator state does not move."""
    den = abs(complex(vector[denominator]))
    num = abs(complex(vector[numerator]))
    return float(num / den) if den > 0.0 else math.inf


def _participation(shares, state_names):
    ranked = sorted(zip(state_names, np.asarray(shares).tolist()), key=lambda item: -item[1])
    return tuple(ranked)


def _mode_notes(*modes):
    """Notes repeated at model level: splits, couplings and instabilities."""
    notes = []
    for mode in modes:
        if mode is None:
            continue
        if mode.note:
            notes.append(mode.note)
        if mode.time_to_double_s is not None:
            notes.append(
                f"{mode.name} is unstable: time to double {mode.time_to_double_s:.3g} s"
            )
        elif mode.time_to_half_s is None:
            notes.append(f"{mode.name} is neutrally stable (a root on the imaginary axis)")
    return notes


def _sorted_fastest_first(values):
    return sorted(values, key=lambda value: (-abs(value), -value.imag))


def _format_roots(roots):
    roots = list(roots)
    if len(roots) == 2 and roots[0].imag != 0.0:
        return f"{roots[0].real:.4g} ± {abs(roots[0].imag):.4g}i"
    return ", ".join(f"{value.real:.4g}" for value in roots)


# --------------------------------------------------------------------------------------
# Closed loops: the root locus followed from the open loop
#
# A closed loop is affine in its gains, A(K) = A0 + Σ K_g b_g c_gᵀ, so scaling every gain
# by t ∈ [0, 1] moves each root continuously from its open-loop position (t = 0: the
# airframe modes, named in the open loop, and the poles of the loop elements) to its
# closed-loop one (t = 1). Each closed-loop root inherits the name of the open-loop root
# whose branch it ends; participation only has to tell roots apart where branches meet.

# Grid of gain scales computed in one batch; the steps are halved where roots come close.
_GRID_STEPS = 8
_MIN_STEP = 2.0 ** -12
# Roots closer than this (relative to the largest) are one root to the eye of LAPACK.
_COINCIDENT = 1e-9
# A step is accepted when every new root is nearer to one old root than to any other old
# root of a different origin by this factor.
_MATCH_RATIO = 0.3
# Bound on the extra eigenvalue solves of one step of one loop (cost bounded whatever the loop).
_MAX_REFINEMENTS = 400
# A conjugate pair whose imaginary part is below this fraction of its modulus (ζ > 0.995)
# is graded as two real roots at its real part: e.g. a roll subsidence met by its
# actuator's pole at a double root. Its two roots may belong to different branches.
_NEAR_REAL = 0.1
# Where branches meet, assignments scoring within this of the best are ties.
_TIE_MARGIN = 0.1
# A real mode (roll, spiral) whose root meets a loop element's pole and forms a pair with
# it is still graded, on the pair's real part, when the pair is at least this damped;
# below it the mode has become an oscillation and is not identified.
_COUPLED_MIN_DAMPING = 0.7
# Choices that give a mode roots this close (relative) grade it alike: not ambiguous.
_SAME_ROOTS = 0.01
# Score lost by leaving a mode without roots (more than any participation can make up).
_UNFILLED = 100.0


@dataclass(frozen=True)
class _Axis:
    canonical: tuple
    identify: object      # _Analysis -> (modes, {mode: groups})
    groups: object        # _Analysis -> {mode: groups} of ``identify``, without building the modes
    # ways of naming the closed loop: (mode, number of roots, open-loop labels it may come from)
    schemas: tuple


def _by_continuation(A, states, eigen, open_loop, axis):
    """Identify the closed loop ``A`` by following its roots from ``open_loop``."""
    A, names = _validated(A, states, axis.canonical)
    locus = open_loop
    if isinstance(open_loop, RootLocus):
        open_loop = open_loop.open_loop
    try:
        A0, _ = _validated(open_loop, states, axis.canonical)
    except ValueError as exc:
        raise ValueError(f"open_loop: {exc}") from None
    closed = _analyse(A, names, axis.canonical, eigen, validated=True)
    by_participation, _ = axis.identify(closed)
    if not (isinstance(locus, RootLocus) and np.array_equal(locus.closed_loop_eigenvalues, closed.roots)):
        locus = follow_root_loci(A0[None], A[None], [(closed.roots, None, None)])[0]
    start, assigned = _open_loop_modes(A0, names, axis, locus.open_loop_eigen)
    if not assigned:
        note = ("the open loop (every gain zero) has no identified modes to follow, so the closed-loop "
                "roots are named by participation alone")
        return _with_notes(by_participation, by_participation.notes + (note,))
    labels = _open_loop_labels(start, assigned)
    origins = locus.origins
    resolved, notes = _resolve(closed, start, labels, origins, axis)
    modes = _build(axis, closed, resolved, notes)
    return _with_notes(modes, modes.notes + _cross_check(modes, by_participation))


def _with_notes(modes, notes):
    """``modes`` with other notes (dataclasses.replace, without its cost per call)."""
    if isinstance(modes, LongitudinalModes):
        return LongitudinalModes(modes.short_period, modes.phugoid, modes.eigenvalues, notes,
                                 modes.ignored_eigenvalues)
    return LateralModes(modes.roll_subsidence, modes.spiral, modes.dutch_roll, modes.roll_spiral,
                        modes.eigenvalues, notes, modes.ignored_eigenvalues)


# The open loop of a condition is the same whatever its gains: a designer checking its
# rounds, or a gain sweep, identifies it once. Bounded; entries are never mutated.
_OPEN_LOOP_CACHE = LRU(8192)


def _open_loop_modes(A0, names, axis, eigen):
    """The open loop's analysis and its modes' root groups, cached by matrix and state names."""
    key = (A0.shape, A0.tobytes(), names, axis.canonical)
    hit = _OPEN_LOOP_CACHE.get(key)
    if hit is not None and np.array_equal(hit[0].roots, eigen[0]):
        return hit
    start = _analyse(A0, names, axis.canonical, eigen, validated=True, notes=False)
    result = (start, axis.groups(start))
    _OPEN_LOOP_CACHE.put(key, result)
    return result


def _open_loop_labels(start, assigned):
    """Label of every open-loop root: a mode name, or None for a loop element's pole."""
    labels = [None] * len(start.roots)
    for mode, groups in assigned.items():
        if mode == "roll_spiral" and len(groups) == 2:
            # two real roots: the faster is the roll subsidence, as in the open loop
            slow, fast = sorted(groups, key=lambda g: abs(g.eigenvalues[0]))
            groups = ((fast, "roll_subsidence"), (slow, "spiral"))
        else:
            groups = tuple((g, mode) for g in groups)
        for group, name in groups:
            for i in group.indices:
                labels[i] = name
    return labels


@dataclass(frozen=True)
class RootLocus:
    """Where each closed-loop root's branch starts, the gains scaled from 0 to 1.

    Made by :func:`follow_root_loci`; give it as ``open_loop`` to
    :func:`identify_longitudinal` or :func:`identify_lateral` with the same closed-loop
    decomposition (``eigen``) it was made with.

    Attributes
    ----------
    open_loop : numpy.ndarray (n, n)
        The loop with every gain zero.
    open_loop_eigen : tuple (eigenvalues, left, right)
        Its decomposition.
    closed_loop_eigenvalues : numpy.ndarray (n,)
        The closed-loop roots followed, in the order of the decomposition given.
    origins : tuple of frozenset
        For each closed-loop root, the indices of the open-loop roots its branch may
        come from (more than one where branches meet and cannot be told apart).
    """

    open_loop: np.ndarray
    open_loop_eigen: tuple
    closed_loop_eigenvalues: np.ndarray
    origins: tuple


def follow_root_loci(open_loops, closed_loops, eigen=None):
    """Follow every root from ``open_loops`` to ``closed_loops`` along A0 + t (A − A0), t: 0 → 1.

    A loop closed through gains is affine in them, so this is each closed loop's root
    locus with all its gains scaled together. Batched over the stack; steps are halved
    (down to 2⁻¹² of the gains) only where roots of different origins come close.

    Parameters
    ----------
    open_loops, closed_loops : array_like, shape (N, n, n)
    eigen : list of (eigenvalues, left, right), optional
        The closed loops' decompositions (as from :func:`eigen_decompositions`).

    Returns
    -------
    list of RootLocus

    Examples
    --------
    >>> import numpy as np
    >>> A0 = np.array([[-1.0, 0.0], [0.0, -3.0]])   # two real roots meet at -2, then a pair
    >>> A = A0 + np.array([[0.0, 2.0], [-2.0, 0.0]])
    >>> [locus] = follow_root_loci(A0[None], A[None])
    >>> [sorted(o) for o in locus.origins]
    [[0, 1], [0, 1]]
    """
    A0s = np.asarray(open_loops, dtype=float)
    As = np.asarray(closed_loops, dtype=float)
    starts = eigen_decompositions(A0s)
    ends = np.array([e[0] for e in eigen], dtype=complex) if eigen is not None else \
        np.linalg.eigvals(As).astype(complex)
    origins = _track(A0s, As - A0s, np.array([e[0] for e in starts], dtype=complex), ends)
    return [RootLocus(A0s[k], starts[k], ends[k], tuple(origins[k])) for k in range(len(A0s))]


def _track(A0s, Ds, starts, ends):
    """Origins of every root of A0s + Ds (N, n), as frozensets of indices into ``starts``.

    Branches that meet (a conjugate pair forming, or roots too close to tell apart at
    the smallest step) share their origins from then on.
    """
    N, n = starts.shape
    if n == 0:
        return [[] for _ in range(N)]
    # origins as bit masks: bit i set when the branch may come from open-loop root i
    dtype = np.uint64 if n <= 64 else object
    bits = np.array([1 << i for i in range(n)], dtype=object).astype(dtype)
    masks = _join_conjugates_all(starts, _join_coincident_all(starts, np.broadcast_to(bits, (N, n))))
    scales = np.linspace(0.0, 1.0, _GRID_STEPS + 1)
    inner = np.linalg.eigvals(A0s[:, None] + scales[None, 1:-1, None, None] * Ds[:, None])
    roots = starts
    for s, (t0, t1) in enumerate(zip(scales[:-1], scales[1:])):
        target = inner[:, s] if s < _GRID_STEPS - 1 else ends
        masks = _step_all(A0s, Ds, t0, roots, masks, t1, target)
        roots = target
    return [[frozenset(i for i in range(n) if int(m) >> i & 1) for m in row] for row in masks]


def _step_all(A0s, Ds, t0, roots, masks, t1, target):
    """One step for the whole stack; the loops where roots come close are refined alone."""
    distance = np.abs(roots[:, :, None] - target[:, None, :])
    nearest = distance.min(axis=1)
    candidates = distance <= nearest[:, None, :] / _MATCH_RATIO
    rows = distance.argmin(axis=1)
    one_to_one = (np.sort(rows, axis=1) == np.arange(rows.shape[1])).all(axis=1)
    moved = np.take_along_axis(masks, rows, axis=1)
    conflict = (candidates & (masks[:, :, None] != moved[:, None, :])).any(axis=(1, 2))
    # two new roots nearest one old root are fine when no origin is lost on the way
    kept = np.bitwise_or.reduce(moved, axis=1) == np.bitwise_or.reduce(masks, axis=1)
    moved = _join_conjugates_all(target, moved)
    for k in np.flatnonzero(conflict | ~(one_to_one | kept)):
        _, moved[k] = _advance(A0s[k], Ds[k], t0, roots[k], masks[k], t1, target[k], [_MAX_REFINEMENTS])
    return moved


def _join_conjugates_all(roots, masks):
    """:func:`_join_conjugates` over a stack."""
    complex_ = roots.imag != 0.0
    if not complex_.any():
        return masks
    partners = np.abs(roots[:, :, None] - np.conj(roots)[:, None, :]).argmin(axis=2)
    joined = masks | np.take_along_axis(masks, partners, axis=1)
    return np.where(complex_, joined, masks)


def _advance(A0, D, t0, roots, masks, t1, target, budget):
    """Carry the origins from the roots at scale t0 to ``target``, the roots at t1."""
    distance = np.abs(roots[:, None] - target[None, :])
    nearest = distance.min(axis=0)
    # old roots that could have moved to each new root: those of other origins must be far
    candidates = distance <= nearest[None, :] / _MATCH_RATIO
    rows = _assignment(distance)
    moved = masks[rows]
    conflict = candidates & (masks[:, None] != moved[None, :])
    if conflict.any():
        coincident = distance <= _COINCIDENT * _scale(roots)
        involved = conflict.any(axis=1)
        if not (roots[involved].imag != 0.0).any():
            # Real roots cannot pass one another on the real axis without meeting: while
            # they stay real they keep their order (no refinement needed).
            ordered = _real_order(roots, target, rows)
            if ordered is not None and not (candidates & (masks[:, None] != masks[ordered][None, :])
                                            & (target.imag != 0.0)[None, :]).any():
                return target, _join_conjugates(target, masks[ordered])
            # Real roots that met and formed pairs within the step: each pair takes the
            # origins of the two real roots it came from (no refinement needed).
            formed = (target.imag != 0.0) & (roots[rows].imag == 0.0)
            if ordered is None and formed.any() and not (conflict.any(axis=0) & ~formed).any() \
                    and np.count_nonzero(roots.imag == 0.0) - np.count_nonzero(target.imag == 0.0) == \
                    np.count_nonzero(formed):
                return target, _join_conjugates(target, moved)
        if (conflict & ~coincident).any() and t1 - t0 > _MIN_STEP and budget[0] > 0:
            budget[0] -= 1
            middle = 0.5 * (t0 + t1)
            roots_m = np.linalg.eigvals(A0 + middle * D)
            roots, masks = _advance(A0, D, t0, roots, masks, middle, roots_m, budget)
            return _advance(A0, D, middle, roots, masks, t1, target, budget)
        # branches too close to tell apart: each new root may come from any candidate
        moved = moved.copy()
        for j in np.flatnonzero(conflict.any(axis=0)):
            for i in np.flatnonzero(candidates[:, j]):
                moved[j] = moved[j] | masks[i]
    return target, _join_conjugates(target, moved)


def _real_order(roots, target, rows):
    """``rows`` with the real roots matched in order along the real axis, or None if they changed number."""
    old, new = np.flatnonzero(roots.imag == 0.0), np.flatnonzero(target.imag == 0.0)
    if len(old) != len(new) or set(rows[new].tolist()) != set(old.tolist()):
        return None
    rows = rows.copy()
    rows[new[np.argsort(target[new].real)]] = old[np.argsort(roots[old].real)]
    return rows


def _scale(roots):
    return max(1.0, float(np.abs(roots).max()))


def _join_coincident_all(roots, masks):
    """:func:`_join_coincident` over a stack: the loops without coincident roots keep their masks."""
    scale = np.maximum(1.0, np.abs(roots).max(axis=1)) if roots.shape[1] else np.ones(len(roots))
    close = np.abs(roots[:, :, None] - roots[:, None, :]) <= _COINCIDENT * scale[:, None, None]
    masks = masks.copy()
    joined = np.flatnonzero(np.count_nonzero(close, axis=(1, 2)) != roots.shape[1])
    if len(joined) == 0:
        return masks
    some = close[joined]
    counts = some.astype(np.int64)
    # Where "coincides" is transitive (copies of one root: each joins its copies' masks,
    # which the one-at-a-time loop gives too), all such loops at once; others one by one.
    transitive = ((counts @ counts > 0) == some).all(axis=(1, 2)) if masks.dtype != object else \
        np.zeros(len(joined), dtype=bool)
    if transitive.any():
        k, c = joined[transitive], some[transitive]
        masks[k] = np.bitwise_or.reduce(np.where(c, masks[k][:, :, None], masks.dtype.type(0)), axis=1)
    for k in joined[~transitive]:
        masks[k] = _join_coincident(roots[k], masks[k])
    return masks


def _join_coincident(roots, masks):
    """Roots that coincide (e.g. two identical actuators) cannot be told apart: join them."""
    close = np.abs(roots[:, None] - roots[None, :]) <= _COINCIDENT * _scale(roots)
    if np.count_nonzero(close) == len(roots):
        return masks
    masks = masks.copy()
    for j in range(len(roots)):
        for i in np.flatnonzero(close[:, j]):
            masks[j] = masks[j] | masks[i]
    return masks


def _assignment(distance):
    """Old-root index for every new root, nearest first, one to one."""
    rows = distance.argmin(axis=0)
    if np.bincount(rows, minlength=len(rows)).max() == 1:
        return rows
    return _hungarian(distance)


def _hungarian(cost):
    """Row index for every column of a square cost matrix, one to one, least total cost.

    The Kuhn–Munkres algorithm with potentials (O(n³), n is a loop's root count): what
    ``scipy.optimize.linear_sum_assignment`` returns, without importing scipy.optimize
    (0.3 s) into every check.

    Examples
    --------
    >>> _hungarian(np.array([[4.0, 1.0, 3.0], [2.0, 0.0, 5.0], [3.0, 2.0, 2.0]])).tolist()
    [1, 0, 2]
    """
    # On Python floats: for a loop's few roots this is several times faster than numpy's
    # per-call overhead, with the same operations in the same order (same result).
    n = cost.shape[0]
    c = cost.tolist()
    u, v = [0.0] * (n + 1), [0.0] * (n + 1)
    owner = [0] * (n + 1)                       # owner[j]: the row (1-based) holding column j; 0 free
    way = [0] * (n + 1)
    for i in range(1, n + 1):
        owner[0], j0 = i, 0
        best = [math.inf] * (n + 1)
        used = [False] * (n + 1)
        while True:
            used[j0] = True
            i0 = owner[j0]
            row, ui = c[i0 - 1], u[i0]
            delta, j1 = math.inf, 0
            for j in range(1, n + 1):
                if used[j]:
                    continue
                reduced = row[j - 1] - ui - v[j]
                if reduced < best[j]:
                    best[j] = reduced
                    way[j] = j0
                if best[j] < delta:                 # the first free column of least reduced cost
                    delta, j1 = best[j], j
            for j in range(n + 1):
                if used[j]:
                    u[owner[j]] += delta
                    v[j] -= delta
                elif j:
                    best[j] -= delta
            j0 = j1
            if owner[j0] == 0:
                break
        while j0:
            j1 = way[j0]
            owner[j0] = owner[j1]
            j0 = j1
    return np.array(owner[1:], dtype=int) - 1


def _join_conjugates(roots, masks):
    """The two roots of a conjugate pair belong to one branch pair: they share origins."""
    complex_ = np.flatnonzero(roots.imag != 0.0)
    if len(complex_) == 0:
        return masks
    masks = masks.copy()
    partners = np.abs(roots[complex_, None] - np.conj(roots)[None, :]).argmin(axis=1)
    masks[complex_] = masks[complex_] | masks[partners]   # the partner relation is symmetric
    return masks


@dataclass(frozen=True)
class _Unit:
    """A closed-loop root, or a conjugate pair, that goes to one mode or element whole."""

    group: _RootGroup
    size: int
    pair: _RootGroup = None   # for one root of a near-real pair, the pair it belongs to


def _units(closed, members):
    """Assignable units of the closed-loop roots at ``members`` (indices)."""
    units = []
    for group in closed.groups:
        if not set(group.indices) & members:
            continue
        root = group.eigenvalues[0]
        if group.size == 2 and abs(root.imag) <= _NEAR_REAL * abs(root):
            for i in group.indices:
                single = dataclasses.replace(
                    group, eigenvalues=(complex(closed.root_values[i].real, 0.0),),
                    participation=closed.participation[:, i], indices=(i,))
                units.append(_Unit(single, 1, group))
        else:
            units.append(_Unit(group, group.size))
    return units


def _resolve(closed, start, labels, origins, axis):
    """{mode: units, or None when ambiguous}, notes.

    Each closed-loop unit (a root, or a conjugate pair) may belong to any mode one of
    its branches started from. When that leaves one choice, it is taken; otherwise the
    choices are scored by participation (overlap with the mode's open-loop
    participation; the loop elements' own share for roots left to them), and a mode is
    named only when every choice scoring near the best gives it the same roots.
    """
    canonical = [closed.state_names.index(s) for s in axis.canonical]
    units = _units(closed, set(range(len(closed.roots))))
    sources = [frozenset().union(*(origins[i] for i in u.group.indices)) for u in units]
    tags = _met(sources, labels)
    present = set(labels) - {None}
    direct = _direct(axis.schemas[0], units, tags, present)
    if direct is not None:
        # every branch kept to itself: nothing to choose
        notes = [_leftover_note(u, sources[k], labels, start, closed.state_names)
                 for k, u in enumerate(units) if tags[k] == {None}]
        return {m: [units[k] for k in chosen] for m, chosen in direct.items()}, notes
    profiles = {m: _open_loop_profile(start, labels, members, canonical)
                for schema in axis.schemas for m, _, members in schema}
    options = []
    for schema in axis.schemas:
        wanted = [(m, size, members) for m, size, members in schema if members & present]
        for option in _assignments(wanted, units, tags):
            if _speed_order_kept(option, units, tags):
                options.append((_score(option, units, profiles, canonical), option))
    names = [m for schema in axis.schemas for m, _, members in schema if members & present]
    names = list(dict.fromkeys(names))
    notes = []
    if not options:
        for m in names:
            notes.append(f"{m} not identified: no closed-loop roots ({_format_units(units)}) end the "
                         "root-locus branches of its open-loop roots in a way that makes it up")
        return {m: None for m in names}, notes
    options.sort(key=lambda item: -item[0])
    best_score, best = options[0]
    ties = [option for score, option in options if score >= best_score - _TIE_MARGIN]
    resolved = {}
    for m in names:
        values = [None if option.get(m) is None else _roots_of(option[m], units) for option in ties]
        agree = all(_same_roots(v, values[0]) for v in values)
        if best.get(m) is None and m in best and agree:
            resolved[m] = None
            notes.append(f"{m} not identified: {_unfilled(m, sources, units, tags, labels, start)}")
        elif m in best and agree:
            resolved[m] = [units[k] for k in best[m]]
            others = set().union(*(tags[k] for k in best[m])) - {m} - _FAMILY.get(m, set())
            if others:
                notes.append(f"{m}: its root-locus branch from the open loop meets "
                             f"{_describe(sources, best[m], labels, start, m)}; told apart by participation")
        elif not agree:
            resolved[m] = None
            candidates = sorted({k for option in ties if option.get(m) for k in option[m]})
            notes.append(f"{m} not identified: on the root locus from the open loop (gains scaled from 0) "
                         f"its branches meet {_describe(sources, candidates, labels, start, m)}, and the "
                         f"closed-loop roots {_format_units([units[k] for k in candidates])} cannot be told "
                         "apart by participation")
    taken = {k for m in best if best[m] for k in best[m]}
    for k, u in enumerate(units):
        if k not in taken:
            notes.append(_leftover_note(u, sources[k], labels, start, closed.state_names))
    return resolved, notes


def _met(sources, labels):
    """For every unit, the labels of all branches that met its own, directly or through others.

    Where branches met, the roots that come out of the meeting may belong to any of the
    modes that went in (a phugoid root and an unstable short-period root forming the new
    phugoid pair, while the phugoid's other root becomes the short period's second real
    root): among those, participation decides.
    """
    # connected components of "shares an origin", built one unit at a time: a unit joins
    # (and so merges) every component it shares an origin with; a unit without origins
    # stays alone
    components = []                            # [origins, units]
    for k, source in enumerate(sources):
        origins, units = set(source), [k]
        if origins:
            kept = []
            for component in components:
                if component[0] & origins:
                    origins |= component[0]
                    units += component[1]
                else:
                    kept.append(component)
            components = kept
        components.append((origins, units))
    tags = [None] * len(sources)
    for origins, units in components:
        tag = frozenset(labels[i] for i in origins)
        for k in units:
            tags[k] = tag
    return tags


def _unfilled(mode, sources, units, tags, labels, start):
    """Why no closed-loop roots make up ``mode``: where its branches went."""
    ends = [k for k in range(len(units)) if tags[k] & {mode, "roll_spiral"}]
    if not ends:
        return "none of its root-locus branches from the open loop reaches the closed loop"
    parts = []
    for k in ends:
        u = units[k]
        shape = (f"the oscillatory pair {_format_roots(u.group.eigenvalues)} (ζ "
                 f"{-u.group.eigenvalues[0].real / abs(u.group.eigenvalues[0]):.2f})" if u.size == 2
                 else f"the root {_format_roots(u.group.eigenvalues)}")
        parts.append(f"{shape}, shared with {_describe(sources, [k], labels, start, mode)}")
    return ("on the root locus from the open loop (gains scaled from 0) its branches end in "
            + "; ".join(parts) + ", which cannot be graded as this mode")


def _direct(schema, units, tags, present):
    """The assignment when no branches met: each mode's own units make it up exactly, else None."""
    if any(len(t) != 1 for t in tags):
        return None
    chosen = {}
    for mode, size, members in schema:
        if not members & present:
            continue
        own = {mode}
        mine = [k for k, t in enumerate(tags) if t == own]
        if sum(units[k].size for k in mine) != size or len(mine) > 2:
            return None
        chosen[mode] = tuple(mine)
    used = {k for ks in chosen.values() for k in ks}
    element = {None}
    if any(k not in used and tags[k] != element for k in range(len(units))):
        return None
    return chosen


# roll and spiral are one family: a roll-spiral pair may come from either, and back
_FAMILY = {"roll_subsidence": {"roll_spiral", "spiral"}, "spiral": {"roll_spiral", "roll_subsidence"},
           "roll_spiral": {"roll_subsidence", "spiral"}}


def _assignments(wanted, units, tags, taken=frozenset()):
    """Every way to give each wanted mode units (disjoint) totalling its number of roots."""
    if not wanted:
        yield {}
        return
    (mode, size, members), rest = wanted[0], wanted[1:]
    # the mode may be left unfilled (scored down): then it is not identified
    for tail in _assignments(rest, units, tags, taken):
        yield {mode: None, **tail}
    free = [k for k in range(len(units)) if k not in taken and tags[k] & members]
    for r in (1, 2):
        for chosen in itertools.combinations(free, r):
            if sum(units[k].size for k in chosen) != size and not (
                    size == 1 and r == 1 and _coupled_pair(units[chosen[0]], tags[chosen[0]])):
                continue
            if mode == "roll_spiral" and (r != 1 or units[chosen[0]].pair is not None or not (
                    "roll_spiral" in tags[chosen[0]] or {"roll_subsidence", "spiral"} <= tags[chosen[0]])):
                # a roll-spiral pair is one oscillation from both; two real roots are the
                # roll and the spiral
                continue
            for tail in _assignments(rest, units, tags, taken | set(chosen)):
                yield {mode: chosen, **tail}


def _coupled_pair(unit, tag):
    """A well-damped pair formed by a real mode's root and a loop element's pole."""
    if unit.size != 2 or None not in tag:
        return False
    root = unit.group.eigenvalues[0]
    return root.real < 0.0 and -root.real / abs(root) >= _COUPLED_MIN_DAMPING


def _speed_order_kept(option, units, tags):
    """Two real roots either of which may be the roll or the spiral: the faster is the roll."""
    if option.get("roll_subsidence") is None or option.get("spiral") is None:
        return True
    (r,), (s,) = option["roll_subsidence"], option["spiral"]
    family = {"roll_subsidence", "spiral", "roll_spiral"}
    ambiguous = len(tags[r] & family) > 1 or len(tags[s] & family) > 1 or "roll_spiral" in tags[r] | tags[s]
    return not ambiguous or abs(units[r].group.eigenvalues[0]) >= abs(units[s].group.eigenvalues[0])


def _open_loop_profile(start, labels, members, canonical):
    """Mean open-loop participation over the canonical states of the roots labelled ``members``."""
    columns = [i for i, label in enumerate(labels) if label in members]
    if not columns:
        return np.zeros(len(canonical))
    return start.participation[np.ix_(canonical, columns)].mean(axis=1)


def _score(option, units, profiles, canonical):
    """How well the units fit: overlap with each mode's open-loop participation, elements' own share."""
    score, taken = 0.0, set()
    for mode, chosen in option.items():
        if chosen is None:
            score -= _UNFILLED
            continue
        for k in chosen:
            taken.add(k)
            shares = units[k].group.participation[canonical]
            score += units[k].size * float(np.minimum(shares, profiles[mode]).sum())
    for k, u in enumerate(units):
        if k not in taken:
            score += u.size * (1.0 - u.group.rigid_share)
    return score


def _roots_of(chosen, units):
    return sorted((value for k in chosen for value in units[k].group.eigenvalues),
                  key=lambda v: (v.real, v.imag))


def _same_roots(a, b, tolerance=_SAME_ROOTS):
    """Two lists of roots (or None) that grade alike: equal to within ``tolerance`` of their size."""
    if a is None or b is None:
        return a is None and b is None
    if len(a) != len(b):
        return False
    scale = max([abs(v) for v in a + b] + [1e-12])
    return all(abs(x - y) <= tolerance * scale for x, y in zip(a, b))


def _describe(sources, chosen, labels, start, mode):
    """The open-loop roots, other than the mode's own, whose branches reach the chosen units."""
    own = {mode} | _FAMILY.get(mode, set())
    parts = []
    roots = start.root_values
    origins = sorted(set().union(*(sources[k] for k in chosen)), key=lambda i: -abs(roots[i]))
    for i in origins:
        if labels[i] in own:
            continue
        where = _format_roots([roots[i]])
        if labels[i] is None:
            state = start.state_names[int(start.participation[:, i].argmax())]
            parts.append(f"the pole {where} of '{state}'")
        else:
            parts.append(f"the {labels[i]} ({where})")
    return ", ".join(dict.fromkeys(parts)) or "its own other root"


def _leftover_note(unit, source, labels, start, state_names):
    """Why a closed-loop root is in no mode: where its branch starts."""
    dominant = state_names[int(unit.group.participation.argmax())]
    described = []
    roots = start.root_values
    for i in sorted(source, key=lambda i: -abs(roots[i])):
        where = _format_roots([roots[i]])
        if labels[i] is None:
            state = start.state_names[int(start.participation[:, i].argmax())]
            described.append(f"the loop element pole {where} of '{state}'")
        else:
            described.append(f"the open-loop {labels[i]} root {where}")
    head = (f"root {_format_roots(unit.group.eigenvalues)} (rigid-body participation "
            f"{unit.group.rigid_share:.2f}, mostly '{dominant}') ends the root-locus branch of "
            + ", ".join(dict.fromkeys(described)))
    if all(labels[i] is None for i in source):
        if unit.group.rigid_share >= _MIN_RIGID_SHARE:
            return f"{head}: not an airframe mode, though it moves the airframe states strongly"
        return f"{head}: not rigid-body; ignored"
    if any(labels[i] is None for i in source):
        return f"{head}: counted as the loop element's root of that meeting, not an airframe mode"
    return f"{head}: left out of the named modes, whose roots are accounted for by others"


def _format_units(units):
    return "; ".join(_format_roots(u.group.eigenvalues) for u in units)


def _cross_check(modes, by_participation):
    """A note where participation alone, confidently, names a mode's roots differently."""
    weak = ("cannot be told apart", "weakly separated", "strongly coupled", "compete", "assigned by speed")
    if any(marker in note for note in by_participation.notes for marker in weak):
        return ()
    notes = []
    for name in ("short_period", "phugoid", "roll_subsidence", "spiral", "dutch_roll", "roll_spiral"):
        ours, theirs = getattr(modes, name, None), getattr(by_participation, name, None)
        if ours is None or theirs is None:
            continue
        if not _same_roots(_roots_of_mode(ours), _roots_of_mode(theirs), 1e-9):
            notes.append(f"cross-check: participation alone would name {_format_roots(theirs.eigenvalues)} "
                         f"the {name}; the root locus from the open loop leads to "
                         f"{_format_roots(ours.eigenvalues)}")
    return tuple(notes)


def _roots_of_mode(mode):
    return sorted(mode.eigenvalues, key=lambda v: (v.real, abs(v.imag)))


def _mode_of(name, label, units, state_names):
    """The Mode of ``units`` (a pair, two real roots, or one real root)."""
    if len(units) == 2 and units[0].pair is not None and units[0].pair is units[1].pair:
        groups = [units[0].pair]
    else:
        groups = [u.group for u in units]
    if name in ("roll_subsidence", "spiral"):
        return _real_mode(name, groups[0], state_names)
    return _pair_like_mode(name, label, groups, state_names)


def _build(axis, closed, resolved, notes):
    names = closed.state_names
    if axis is _LONGITUDINAL:
        sp = resolved.get("short_period")
        ph = resolved.get("phugoid")
        short_period = None if sp is None else _mode_of("short_period", "short period", sp, names)
        phugoid = None if ph is None else _mode_of("phugoid", "phugoid", ph, names)
        return LongitudinalModes(short_period, phugoid, closed.eigenvalues,
                                 tuple(notes + _mode_notes(short_period, phugoid)),
                                 tuple(_ignored(closed, resolved)))
    dr = resolved.get("dutch_roll")
    dutch_roll = None if dr is None else _mode_of("dutch_roll", "Dutch roll", dr, names)
    if dutch_roll is not None and dutch_roll.shape == "oscillatory":
        vector = dr[0].group.vector if len(dr) == 1 else dr[0].pair.vector
        dutch_roll = dataclasses.replace(dutch_roll, phi_beta_ratio=_amplitude_ratio(
            vector, names.index("phi"), names.index("beta")))
    roll = spiral = roll_spiral = None
    if resolved.get("roll_spiral") is not None:
        units = resolved["roll_spiral"]
        if len(units) == 1:
            roll_spiral = _oscillatory_mode("roll_spiral", units[0].group, names,
                                            "roll and spiral coupled into one oscillatory pair (lateral phugoid)")
        else:
            slow, fast = sorted(units, key=lambda u: abs(u.group.eigenvalues[0]))
            roll = _real_mode("roll_subsidence", fast.group, names)
            spiral = _real_mode("spiral", slow.group, names)
    if resolved.get("roll_subsidence") is not None:
        roll = _single_root_mode("roll_subsidence", "roll subsidence", resolved["roll_subsidence"][0], names)
    if resolved.get("spiral") is not None:
        spiral = _single_root_mode("spiral", "spiral", resolved["spiral"][0], names)
    return LateralModes(roll, spiral, dutch_roll, roll_spiral, closed.eigenvalues,
                        tuple(notes + _mode_notes(dutch_roll, roll, spiral, roll_spiral)),
                        tuple(_ignored(closed, resolved)))


def _single_root_mode(name, label, unit, names):
    """A real mode's root, or the well-damped pair it formed with a loop element's pole."""
    if unit.size == 1:
        return _real_mode(name, unit.group, names)
    root = unit.group.eigenvalues[0]
    return _oscillatory_mode(name, unit.group, names, (
        f"{label} coupled with a loop element's pole into the pair {_format_roots(unit.group.eigenvalues)} "
        f"(ζ {-root.real / abs(root):.2f}): time constant from its real part; an equivalent system "
        "is the better measure"))


def _ignored(closed, resolved):
    """Roots of the closed loop given to no mode (loop elements' branches and unnamed roots)."""
    named = [v for units in resolved.values() if units for u in units for v in u.group.eigenvalues]
    left = list(closed.root_values)
    for v in named:
        k = min(range(len(left)), key=lambda i: abs(left[i] - v))
        left.pop(k)
    return _sorted_fastest_first(left)


_LONGITUDINAL = _Axis(LONGITUDINAL_STATES, _longitudinal_from, _longitudinal_groups, (
    (("short_period", 2, frozenset({"short_period"})), ("phugoid", 2, frozenset({"phugoid"}))),
))
_LATERAL = _Axis(LATERAL_STATES, _lateral_from, _lateral_groups, (
    (("dutch_roll", 2, frozenset({"dutch_roll"})),
     ("roll_subsidence", 1, frozenset({"roll_subsidence", "roll_spiral"})),
     ("spiral", 1, frozenset({"spiral", "roll_spiral"}))),
    (("dutch_roll", 2, frozenset({"dutch_roll"})),
     ("roll_spiral", 2, frozenset({"roll_subsidence", "spiral", "roll_spiral"}))),
))
