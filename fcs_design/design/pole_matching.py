"""The pole-matching designer: every condition's Level 1 bounds in one CasADi ``Opti`` problem.

Each closed loop's characteristic polynomial is matched, coefficient by
coefficient, to a product of factors whose parameters are decision variables:

* longitudinal (s² + 2ζsp ωsp s + ωsp²)(s² + 2ζp ωp s + ωp²) · E(s);
* lateral (s + 1/T_R)(s − λs)(s² + 2ζd ωd s + ωd²) · E(s);

where E(s) holds the poles the loop elements add (actuators, filters, Padé): a
product of quadratics s² + a s + b (and one s + c for an odd count), each kept
stable, well damped and not slower than a stated bound. The closed loop is built by
:mod:`fcs_design.laws.closed_loop` for any number of states, A_cl = A0 + Σ K b cᵀ: one
rank-one term per surface, so its characteristic polynomial is multi-affine in the
gains, Σ_S Π K_g d_S(s), with the numbers d_S computed per plant in numpy
(:func:`multiaffine_charpoly`). The flying-qualities bounds of
:data:`fcs_design.design.targets.REQUIREMENTS` then become simple smooth constraints
on the factors' parameters (CAP = ωsp²/(n/α)), with exact derivatives from CasADi.
Mode identity is kept by construction and by ordering constraints: the short period
stays the faster longitudinal pair (ωsp ≥ 5 ωp), the roll root stays real and faster
than the spiral (1/T_R ≥ 3 |λs|).

All conditions are vectors of one problem: variables and parameters are 1×N rows,
so the problem's size and cost grow linearly with N and its sparsity is kept.
The problem is built once per structure (conditions, loop layout, gains, schedule,
objective, relaxed or not) and re-solved with new parameters.

Nothing here is trusted for a Level 1 claim: :mod:`fcs_design.design.verify` re-checks
the closed-loop eigenvalues with numpy alone.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from fcs_design.design.designer import DesignResult
from fcs_design.design.envelope import neighbour_pairs
from fcs_design.design.targets import REQUIREMENTS
from fcs_design.lru import LRU
from fcs_design.laws.registry import LAWS

__all__ = ["PoleMatching", "charpoly", "multiaffine_charpoly", "adjugate_rows", "adjugate_rows_at"]

# Ordering constraints that keep each mode's identity (not relaxed).
SHORT_PERIOD_OVER_PHUGOID = 5.0
ROLL_OVER_SPIRAL = 3.0
# The roll root also stays faster than every washout filter's root, by this factor: a
# roll subsidence near a washout's root is matched as easily by the washout's root, and
# the design would then damp the filter instead of the roll (measured on
# seed_fighter_full: the roll factor sat on the 1 s yaw washout's root at 1.10 1/s while
# the real roll merged with the aileron actuator at 11 1/s).
ROLL_OVER_WASHOUT = 1.5
DUTCH_ROLL_DAMPING_CEILING = 1.5   # keeps the Dutch-roll factor an oscillation or near it
EXPAND = False  # measured: expanding the N-condition graph to SX costs more than it saves
# The poles the loop elements add must stay at least this damped, and decay at
# least this fraction of the slowest element pole's open-loop rate: they stay the
# elements' own fast, quiet poles instead of becoming a new mode.
EXTRA_POLE_DAMPING_MIN = 0.5
EXTRA_POLE_DECAY_FRACTION = 0.5
# A factor's line moves left of the open-loop roll (1.25 x its rate) only while it stays
# this fraction of the factor's own open-loop rate at most (_separation).
ROLL_SEPARATION_ROOM = 0.9
_BETA, _PHI = 0, 1          # canonical lateral states [β, φ, p, r]: the eigenvector entries the φ/β rule reads


# --- polynomial algebra on entries that are CasADi rows or plain numbers ----------

def _zero(x):
    return isinstance(x, (int, float)) and x == 0


def _mul(a, b):
    if _zero(a) or _zero(b):
        return 0
    if isinstance(a, (int, float)) and a == 1:
        return b
    if isinstance(b, (int, float)) and b == 1:
        return a
    return a * b


def _add(a, b):
    if _zero(a):
        return b
    if _zero(b):
        return a
    return a + b


def _matmul(a, b, diagonal_only=False):
    n = len(a)
    out = [[0] * n for _ in range(n)]
    for i in range(n):
        for j in ((i,) if diagonal_only else range(n)):
            acc = 0
            for k in range(n):
                acc = _add(acc, _mul(a[i][k], b[k][j]))
            out[i][j] = acc
    return out


def charpoly(m):
    """Coefficients c1..cn of det(sI − M) = sⁿ + c1 sⁿ⁻¹ + … + cn (Faddeev–LeVerrier).

    ``m`` is a list of rows whose entries are numbers or CasADi expressions (any that
    support + and *); structural zeros (plain 0) cost nothing. The designer itself
    uses :func:`multiaffine_charpoly` (numbers, exact in the gains); this stays the
    reference the tests hold it to.

    Examples
    --------
    >>> [round(c, 9) for c in charpoly([[0.0, 1.0], [-2.0, -3.0]])]
    [3.0, 2.0]
    """
    n = len(m)
    coefficients = []
    M = [[1 if i == j else 0 for j in range(n)] for i in range(n)]     # M_1 = I
    for k in range(1, n + 1):
        AM = _matmul(m, M, diagonal_only=(k == n))
        trace = 0
        for i in range(n):
            trace = _add(trace, AM[i][i])
        c = _mul(trace, -1.0 / k)
        coefficients.append(c)
        if k < n:
            M = [[_add(AM[i][j], c if i == j else 0) for j in range(n)] for i in range(n)]
    return coefficients


def multiaffine_charpoly(loops, gains, scales):
    """{S: (N, n)} numbers with det(sI − A_cl(K)) = Σ_S (Π_{g∈S} K_g) Σ_k d_S[k] s^(n−1−k) + sⁿ·[S = ∅].

    Every law is a rank-one term of A_cl per surface, so the characteristic polynomial is
    multi-affine in the gains over the sets S of :func:`~fcs_design.design.margin_constraints.monomials`
    (matrix determinant lemma). Each set's closed loop is sampled with its gains at
    ``scales`` and the others at zero (numpy's ``poly`` of the eigenvalues), and Möbius
    inversion gives the coefficients of each product: d_S Π_{g∈S} scale_g =
    Σ_{T ⊆ S} (−1)^{|S|−|T|} poly(A_T). The designer then has the polynomial as a short
    exact expression in the gains, and no symbolic determinant (measured: the
    symbolic Faddeev–LeVerrier recursion was most of the problem's graph, and its
    rounding left the matching equations of a 10 ms Padé loop at 1e-5).
    """
    from fcs_design.design.margin_constraints import monomials

    sets = monomials(gains)
    A0 = np.stack([loop.A for loop in loops])
    terms = {g: np.stack([loop.term(g) for loop in loops]) for g in gains}
    sampled = {}
    for T in sets:
        A = A0 + sum((scales[g] * terms[g] for g in T), np.zeros_like(A0))
        sampled[T] = _poly_of(np.linalg.eigvals(A))
    out = {}
    for S in sets:
        total = sum((-1.0) ** (len(S) - len(T)) * sampled[T] for T in sets if set(T) <= set(S))
        out[S] = total / np.prod([scales[g] for g in S]) if S else total
    return out


def _poly_of(roots):
    """(N, n) coefficients after the leading 1 of Π (s − r) for each row of ``roots`` (N, n), real."""
    c = np.ones((roots.shape[0], 1), dtype=complex)
    for k in range(roots.shape[1]):
        c = np.concatenate([c, np.zeros((c.shape[0], 1))], axis=1) - np.concatenate(
            [np.zeros((c.shape[0], 1)), c * roots[:, k:k + 1]], axis=1)
    return c[:, 1:].real


def adjugate_rows(m, coefficients, rows):
    """Row i of each Faddeev–LeVerrier matrix M_1 … M_n of ``m``, for each i in ``rows``.

    adj(sI − M) = Σ_k M_k s^(n−k) with M_1 = I and M_{k+1} = M_k M + c_k I (M_k is a
    polynomial in M, so it commutes with it): each row follows from itself alone, given
    the characteristic polynomial's coefficients c_k.
    """
    n = len(m)
    out = {}
    for i in rows:
        r = [1 if j == i else 0 for j in range(n)]
        chain = [r]
        for k in range(1, n):
            nxt = []
            for j in range(n):
                acc = coefficients[k - 1] if j == i else 0
                for l in range(n):
                    acc = _add(acc, _mul(r[l], m[l][j]))
                nxt.append(acc)
            r = nxt
            chain.append(r)
        out[i] = chain
    return out


def adjugate_rows_at(chains, rows, a, b2):
    """|adj(λI − M)|² summed over each given row's columns, at λ = a + j√b2.

    ``chains`` from :func:`adjugate_rows`. λ^p = R_p + j b I_p with R_{p+1} = a R_p − b² I_p,
    I_{p+1} = R_p + a I_p, so only b² appears. Where λ is a simple root of the
    characteristic polynomial the adjugate is v wᵀ (right and left eigenvectors), and
    the ratio of two rows' sums is |v_i / v_j|², whatever w is.
    """
    n = len(chains[rows[0]])
    R, I = [1], [0]
    for _ in range(n - 1):
        R.append(_add(_mul(a, R[-1]), _mul(_mul(b2, I[-1]), -1.0)))
        I.append(_add(R[-2], _mul(a, I[-1])))
    out = []
    for i in rows:
        total = 0
        for j in range(n):
            re, im = 0, 0
            for k, r in enumerate(chains[i]):          # row i of M_{k+1} multiplies λ^(n−k−1)
                re = _add(re, _mul(r[j], R[n - k - 1]))
                im = _add(im, _mul(r[j], I[n - k - 1]))
            total = _add(total, _add(_mul(re, re), _mul(b2, _mul(im, im))))
        out.append(total)
    return out


def _polymul(p, q):
    """Product of monic polynomials given by their coefficients after the leading 1."""
    a, b = [1] + list(p), [1] + list(q)
    out = [0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] = _add(out[i + j], _mul(x, y))
    return out[1:]


# --- the problem's layout: which entries of the loops are not zero ------------------

@dataclass(frozen=True)
class _AxisLayout:
    axis: str
    n: int
    gains: tuple
    surfaces: tuple                   # surfaces driven by the gains
    a_entries: tuple                  # (i, j) not zero in some condition's A0
    command_entries: tuple            # per surface: rows not zero in some condition
    signal_rows: tuple                # per gain: ((j, value), ...) constant over conditions
    washouts: int = 0                 # washout filter states (each gets a real factor of its own)

    @property
    def n_extra(self):
        return self.n - 4


def _layout(axis_plants):
    A = axis_plants.A
    gains = axis_plants.gains
    surfaces = tuple(dict.fromkeys(LAWS[g].surface for g in gains))
    a_entries = tuple(zip(*np.nonzero(np.any(A != 0.0, axis=0))))
    command_entries = tuple(tuple(np.flatnonzero(np.any(axis_plants.command(s) != 0.0, axis=0)))
                            for s in surfaces)
    signal_rows = []
    for g in gains:
        rows = axis_plants.signal(g)
        if not np.all(rows == rows[0]):
            raise ValueError(f"{g}: the measured signal must be built alike at every condition")
        signal_rows.append(tuple((int(j), float(rows[0, j])) for j in np.flatnonzero(rows[0])))
    # the slow filter roots (washouts) each get a real factor of their own; the elements say which
    counts = {len(loop.own_factor_rates()) for loop in axis_plants.loops}
    if len(counts) > 1:
        raise ValueError("the loop elements must be alike at every condition")
    washouts = counts.pop() if axis_plants.axis == "lateral" else 0
    return _AxisLayout(axis_plants.axis, A.shape[1], gains, surfaces,
                       tuple((int(i), int(j)) for i, j in a_entries),
                       tuple(tuple(int(i) for i in rows) for rows in command_entries), tuple(signal_rows),
                       washouts)


def _coefficient_scale(A):
    """|characteristic-polynomial coefficients| of each open loop, floored: (n, N)."""
    coefficients = _poly_of(np.linalg.eigvals(A)).T
    return np.maximum(np.abs(coefficients), 1e-2 * np.max(np.abs(coefficients), axis=0) + 1e-9)


def _extra_guess(poles, n_extra):
    """Quadratic (a, b) and linear c factors of each condition's element poles, and each
    factor's slowest open-loop rate: ((N, q, 2), (N,) or None, (N, q), (N,) or None)."""
    q = n_extra // 2
    quads = np.zeros((len(poles), q, 2))
    quad_rates = np.zeros((len(poles), q))
    linear = np.zeros(len(poles)) if n_extra % 2 else None
    linear_rate = np.zeros(len(poles)) if n_extra % 2 else None
    for k, p in enumerate(poles):
        pairs = sorted((z for z in p if z.imag > 1e-9), key=lambda z: z.real)
        reals = sorted(float(z.real) for z in p if abs(z.imag) <= 1e-9)
        factors = [(-2.0 * z.real, abs(z) ** 2) for z in pairs]
        rates = [-z.real for z in pairs]
        while len(reals) >= 2:
            r1, r2 = reals.pop(0), reals.pop(0)
            factors.append((-(r1 + r2), r1 * r2))
            rates.append(min(-r1, -r2))
        quads[k] = np.array(factors).reshape(q, 2)
        quad_rates[k] = rates
        if linear is not None:
            linear[k] = -reals[0]
            linear_rate[k] = -reals[0]
    return quads, linear, quad_rates, linear_rate


class _Structure:
    """One Opti problem for a structure; re-solved with new parameters."""

    def __init__(self, n, layouts, config, relaxed, active, group=None, edges=(), points=(), requirements=None,
                 command=None, bandwidth=None):
        import casadi as ca

        t0 = time.perf_counter()
        self.command = command                        # CommandDesign key (surface, limits) or None
        self.bandwidth = bandwidth                    # BandwidthDesign key (surface, attitude) or None
        self.n, self.layouts, self.config, self.relaxed = n, layouts, config, relaxed
        self.active = active                          # requirements that apply
        self.requirements = REQUIREMENTS if requirements is None else requirements   # name -> Requirement
        # plants -> the condition whose gains they fly: the first n_nominal plants are the
        # conditions themselves, any others perturbed copies of them (a robust design)
        self.group = list(range(n)) if group is None else list(group)
        self.n_nominal = max(self.group) + 1
        self.edges = tuple(edges)                     # smoothness neighbours (i, j)
        # axis -> ((surface, ((plant, grid index), ...)), ...): the stability-margin disks constrained
        self.points = dict(points)
        opti = ca.Opti()
        self.opti = opti
        self.axes = tuple(layouts)

        self.p_qbar = opti.parameter(1, n)          # dynamic pressure [Pa]
        self.p_qref = opti.parameter()              # q̄_ref of the qbar schedule [Pa]
        self._gains(opti, n, config)
        self._command_gain(opti, n, config)
        quantities = {}                              # modal quantity -> 1×N expression
        self.axis_parts = {}
        for axis, layout in layouts.items():
            quantities.update(self._axis(opti, n, layout))
        self._requirements(opti, quantities, relaxed)
        self._objective(opti, ca, n, config, relaxed)
        self._ipopt(adaptive=False)
        self.build_time_s = time.perf_counter() - t0

    def _ipopt(self, adaptive):
        """IPOPT with the monotone barrier update (the default), or the adaptive one for a restart."""
        self.opti.solver("ipopt", {"print_time": False, "error_on_fail": False, "expand": EXPAND,
                                   # bounds on single variables reach IPOPT as bounds, not rows
                                   # of the KKT system (measured, full loops: 169 -> 82
                                   # iterations and 40 -> 30 ms each at 300 conditions)
                                   "detect_simple_bounds": True,
                                   # "NaN detected" lines on stderr carry nothing a user can act on: IPOPT
                                   # steps back from such points, and its status is in the summary
                                   "show_eval_warnings": False},
                         {"print_level": 0, "sb": "yes", "max_iter": self.config.max_iter, "tol": 1e-9,
                          "acceptable_tol": 1e-7, **({"mu_strategy": "adaptive"} if adaptive else {})})

    def _solve_ipopt(self, fallback=False):
        """Solve from the initial values set; one restart with the adaptive barrier where the
        monotone one fails.

        Why: the ill-conditioned matching of a high-order loop (30 ms of delay as a Padé of
        order 3: a 13th-order lateral polynomial) is decided by round-off. Measured on one
        machine the monotone barrier solves it in 80 iterations, on another it ends
        Infeasible_Problem_Detected after 343; the adaptive barrier solves it there in 106.
        Every problem the monotone barrier solves is solved as before.

        No restart where the caller keeps a design to fall back on (``fallback``: a round's
        re-solve, a problem posing the pitch bandwidth): a failure there costs the posed target,
        not the design, and where the target is out of reach IPOPT's verdict is true. Measured on
        seed_fighter_combat_full's settings over 30 and 100 Halton points: the restarts of the
        infeasible posed problems were 3/4 of the solve's CPU (58 -> 17 s at 30 points).
        """
        opti = self.opti
        value = self._attempt()
        stats = opti.stats()
        if stats.get("success", False) or self.relaxed or fallback:
            return value, stats, None
        first = f"{stats.get('return_status', 'unknown')} in {int(stats.get('iter_count', -1))} iterations"
        self._ipopt(adaptive=True)
        try:
            value = self._attempt()
            stats = opti.stats()
        finally:
            self._ipopt(adaptive=False)
        return value, stats, first

    def _attempt(self):
        try:
            return self.opti.solve_limited().value
        except RuntimeError:   # IPOPT gave up (e.g. infeasible): read its last iterate
            return self.opti.debug.value

    # -- decision variables of the schedule ------------------------------------------
    def _gains(self, opti, n, config):
        """``gains``: per condition (1×n_nominal), what is designed; ``plant_gains``: per plant (1×n)."""
        N, robust = self.n_nominal, self.n != self.n_nominal
        self.gain_vars, self.gains, self.plant_gains = {}, {}, {}
        for g in config.gains:
            low, high = config.limit(g)
            scale = max(abs(low), abs(high), 1e-3) * 0.25
            if config.schedule == "per_condition":
                k = opti.variable(1, N)               # [rad per rad/s] or [rad/rad]
                opti.subject_to(opti.bounded(low, k, high))
                opti.set_linear_scale(k, scale)
                self.gains[g], self.gain_vars[g] = k, (k,)
                self.plant_gains[g] = k[:, self.group] if robust else k
            elif config.schedule == "fixed":
                k = opti.variable()
                opti.subject_to(opti.bounded(low, k, high))
                opti.set_linear_scale(k, scale)
                self.gains[g], self.gain_vars[g] = k * np.ones((1, N)), (k,)
                self.plant_gains[g] = k * np.ones((1, n))
            else:                                     # K = k0 + k1 q̄_ref / q̄
                k0, k1 = opti.variable(), opti.variable()
                opti.set_linear_scale(k0, scale)
                opti.set_linear_scale(k1, scale)
                gain = k0 + k1 * (self.p_qref / self.p_qbar)     # every plant flies its condition's q̄
                opti.subject_to(opti.bounded(low, gain, high))
                self.gains[g], self.gain_vars[g] = gain[:, :N], (k0, k1)
                self.plant_gains[g] = gain

    def _command_gain(self, opti, n, config):
        """The command gain K_c of the designed command path: per condition (1×n_nominal)
        with a per_condition schedule, one constant otherwise; bounded, scaled, started
        at the problem's ``command.gain`` (set in :meth:`solve`)."""
        self.kc = self.plant_kc = None
        if self.command is None:
            return
        low, high = self.command[1]
        N, robust = self.n_nominal, self.n != self.n_nominal
        if config.schedule == "per_condition":
            k = opti.variable(1, N)                   # [rad of surface command per rad of stick]
            self.kc_var, self.kc = k, k
        else:
            k = opti.variable()
            self.kc_var, self.kc = k, k * np.ones((1, N))
        opti.subject_to(opti.bounded(low, k, high))
        opti.set_linear_scale(k, max(abs(low), abs(high)) * 0.25)
        self.plant_kc = self.kc[:, self.group] if robust else self.kc
        self.p_kc0 = opti.parameter()                 # the gain the objective pulls toward (the problem's)

    def _roll_performance(self, opti, n, layout, m):
        """MIL-F-8785C 3.3.4 through the linear closed-loop response: full stick banks
        ``bank`` by the design time T (a parameter per plant) while no limit is reached.

        φ(T) of a unit step on the pilot's aileron column b is the last column's φ entry of
        exp([[A_cl, b], [0, 0]] T) (exact for the linear loop), times K_c and full stick;
        the exponential by a Taylor series of the scaled matrix and repeated squaring, as
        one SX function mapped over the plants. The saturating simulation then checks it
        (:func:`fcs_design.design.run._with_roll_performance`)."""
        self.p_bank_b = opti.parameter(layout.n, n)              # the pilot's aileron column
        self.p_bank_t = opti.parameter(1, n)                     # design time [s]
        self.p_bank_need = opti.parameter(1, n)                  # bank / (sign · full stick) [rad / rad]
        a = self.axis_parts_tmp["p_A"]
        cmd = [self.axis_parts_tmp["p_cmd"][s] for s in layout.surfaces]
        k = [self.plant_gains[g] for g in layout.gains]
        args = [a] + cmd + k + [self.p_bank_b, self.p_bank_t]
        phi = _mapped_bank(layout, n)(*args)                     # 1×n: φ(T) per unit step
        self.bank_phi = phi
        # K_c φ(T) ≥ need, normalised by need (the sign of full stick's bank set per plant)
        opti.subject_to(self.plant_kc * phi / self.p_bank_need - 1.0 >= 0)

    # -- one axis: closed loop, its characteristic polynomial, its factors ----------
    def _axis(self, opti, n, layout):
        from fcs_design.design.margin_constraints import monomials

        p_scale = opti.parameter(layout.n, n)          # |open-loop coefficient| per power of s
        # det(sI − A_cl) = sⁿ + Σ_S Π_{g∈S} K_g d_S(s), the numbers d_S set per plant
        p_poly = {S: opti.parameter(layout.n, n) for S in monomials(layout.gains)}
        lhs = []
        for k in range(layout.n):
            c = 0
            for S, d in p_poly.items():
                product = d[k, :]
                for g in S:
                    product = product * self.plant_gains[g]
                c = _add(c, product)
            lhs.append(c)
        p_A, p_cmd, m = None, {}, None
        bank = layout.axis == "lateral" and self.command is not None and not self.relaxed
        if layout.axis == "lateral" and ("dutch_roll_zeta_omega_phi_beta" in self.active or bank):
            # the closed-loop matrix itself, for the Dutch roll's |φ/β| (_phi_beta)
            p_A = opti.parameter(len(layout.a_entries), n)
            p_cmd = {s: opti.parameter(len(rows), n) for s, rows in zip(layout.surfaces, layout.command_entries)}
            m = [[0] * layout.n for _ in range(layout.n)]
            for k, (i, j) in enumerate(layout.a_entries):
                m[i][j] = p_A[k, :]
            rows_of = dict(zip(layout.surfaces, layout.command_entries))
            for g, signal in zip(layout.gains, layout.signal_rows):
                surface = LAWS[g].surface
                for r, i in enumerate(rows_of[surface]):
                    kb = self.plant_gains[g] * p_cmd[surface][r, :]
                    for j, value in signal:
                        m[i][j] = _add(m[i][j], _mul(kb, value))
            self.axis_parts_tmp = dict(p_A=p_A, p_cmd=p_cmd)
            if bank:
                self._roll_performance(opti, n, layout, m)
        # the sign rule: a rate gain adds damping to its own mode (sign · K ≥ 0, the sign
        # read from the control derivative at each condition; 0 leaves K free)
        p_sign = {}
        if self.config.signs == "damping":
            for g in layout.gains:
                if LAWS[g].damps is not None:
                    p_sign[g] = opti.parameter(1, n)
                    opti.subject_to(p_sign[g] * self.plant_gains[g] >= 0)

        if layout.axis == "longitudinal":
            z1, w1, z2, w2 = (opti.variable(1, n) for _ in range(4))   # ζsp, ωsp [rad/s], ζp, ωp [rad/s]
            scales = (0.5, 3.0, 0.1, 0.05)
            airframe = _polymul([2 * z1 * w1, w1**2], [2 * z2 * w2, w2**2])
            opti.subject_to(opti.bounded(0.0, z1, 5.0))
            opti.subject_to(opti.bounded(1e-3, w2, 10.0))
            opti.subject_to(opti.bounded(-1.0, z2, 5.0))
            opti.subject_to(w1 >= SHORT_PERIOD_OVER_PHUGOID * w2)
            self.p_nalpha = opti.parameter(1, n)      # n/α [g/rad]
            quantities = {"zeta_sp": z1, "omega_sp": w1, "cap": w1**2 / self.p_nalpha, "zeta_p": z2}
            modal = (z1, w1, z2, w2)
        else:
            z1, w1, roll, spiral = (opti.variable(1, n) for _ in range(4))   # ζd, ωd, 1/T_R, λs
            scales = (0.3, 3.0, 2.0, 0.05)
            airframe = _polymul([2 * z1 * w1, w1**2], [roll - spiral, -roll * spiral])
            opti.subject_to(opti.bounded(-1.0, z1, DUTCH_ROLL_DAMPING_CEILING))
            opti.subject_to(opti.bounded(1e-2, w1, 50.0))
            opti.subject_to(roll >= ROLL_OVER_SPIRAL * spiral)
            opti.subject_to(roll >= -ROLL_OVER_SPIRAL * spiral)
            self._roll = roll                                 # the washouts' factors stay slower (_extra_poles)
            quantities = {"zeta_d": z1, "omega_d": w1, "zeta_omega_d": z1 * w1, "roll_rate": roll,
                          "spiral": spiral}
            modal = (z1, w1, roll, spiral)
            if "dutch_roll_zeta_omega_phi_beta" in self.active:
                quantities["zeta_omega_d_less_phi_beta_increase"] = self._phi_beta(opti, m, lhs, z1, w1)
        for v, s in zip(modal, scales):
            opti.set_linear_scale(v, s)

        extra, rhs = self._extra_poles(opti, n, layout)
        rhs = _polymul(airframe, rhs) if rhs else airframe
        for k, (a, b) in enumerate(zip(lhs, rhs)):
            opti.subject_to((a - b) / p_scale[k, :] == 0)
        margins = self._margins(opti, n, layout) if not self.relaxed else None
        bandwidth = (self._pitch_bandwidth(opti, n, layout)
                     if layout.axis == "longitudinal" and self.bandwidth is not None and not self.relaxed else None)
        self.axis_parts[layout.axis] = dict(p_A=p_A, p_cmd=p_cmd, p_scale=p_scale, p_poly=p_poly, modal=modal, extra=extra,
                                            p_sign=p_sign, margins=margins, bandwidth=bandwidth)
        return quantities

    def _margins(self, opti, n, layout):
        """The stability-margin disks at the chosen points of each loop (the exchange method).

        χ(jω; K) = Σ_S Π_{g∈S} K_g d_S(jω), the numbers d_S as parameters, one per chosen
        (plant, frequency) point (:mod:`~fcs_design.design.margin_constraints`); with χ_s
        the loop broken at surface s (its gains at zero), |χ + (c − 1) χ_s|² ≥ ρ² |χ_s|² is
        |L_s + c| ≥ ρ, divided by ρ²|χ_s|² at the design that chose the point.
        """
        from fcs_design.design.margin_constraints import monomials

        chosen = dict(self.points.get(layout.axis, ()))
        if not any(chosen.values()):
            return None
        sets = monomials(layout.gains)
        parts = {}
        for s, points in chosen.items():
            if not points:
                continue
            plants = [k for k, _ in points]
            P = len(points)
            d = {S: (opti.parameter(1, P), opti.parameter(1, P)) for S in sets}
            shift, rho, norm = opti.parameter(1, P), opti.parameter(1, P), opti.parameter(1, P)
            u_re, u_im = opti.parameter(1, P), opti.parameter(1, P)     # unit direction of the last L + c

            def chi(kept):
                re, im = 0, 0
                for S in sets:
                    if all(g in kept for g in S):
                        product = 1
                        for g in S:
                            product = _mul(product, self.plant_gains[g][:, plants])
                        re, im = _add(re, _mul(product, d[S][0])), _add(im, _mul(product, d[S][1]))
                return re, im

            c_re, c_im = chi(set(layout.gains))
            b_re, b_im = chi({g for g in layout.gains if LAWS[g].surface != s})      # χ_s
            a_re, a_im = c_re + shift * b_re, c_im + shift * b_im                      # χ_s (L + c)
            # the disk's exterior is not convex: keep L beyond the rim's tangent facing the
            # last design's L, Re[(L + c) ū] ≥ ρ (times |χ_s|²); re-aimed every round
            facing = (a_re * b_re + a_im * b_im) * u_re + (a_im * b_re - a_re * b_im) * u_im
            opti.subject_to((facing - rho * (b_re**2 + b_im**2)) / norm >= 0)
            parts[s] = dict(points=tuple(points), d=d, shift=shift, rho=rho, norm=norm, u=(u_re, u_im))
        return parts

    # -- pitch-attitude bandwidth (MIL-STD-1797A 4.2.1.2): the phase of θ/δe at ω_req -------------
    def _pitch_bandwidth(self, opti, n, layout):
        """Im(σ N(jω) conj(χ(jω; K)) e^{j3π/4}) / |N| ≥ 0 per plant: the phase of θ per pilot
        input at ω_req above −135 deg (:mod:`fcs_design.design.bandwidth_constraints`); the
        numbers N and d_S are parameters (:meth:`_set_pitch_bandwidth`)."""
        from fcs_design.design.margin_constraints import monomials

        d = {S: (opti.parameter(1, n), opti.parameter(1, n)) for S in monomials(layout.gains)}
        rot_re, rot_im, norm = opti.parameter(1, n), opti.parameter(1, n), opti.parameter(1, n)
        re, im = 0, 0
        for S, (d_re, d_im) in d.items():
            product = 1
            for g in S:
                product = _mul(product, self.plant_gains[g])
            re, im = _add(re, _mul(product, d_re)), _add(im, _mul(product, d_im))
        # Im(r conj(χ)) = Im r Re χ − Re r Im χ
        self.bandwidth_phase = (rot_im * re - rot_re * im) / norm
        opti.subject_to(self.bandwidth_phase >= 0)
        return dict(d=d, rotated=(rot_re, rot_im), norm=norm)

    def _set_pitch_bandwidth(self, plants, part):
        from fcs_design.design.bandwidth_constraints import phase_numbers

        bw, layout = plants.bandwidth, self.layouts["longitudinal"]
        numbers = phase_numbers(plants.longitudinal.loops, layout.gains, _sample_scales(self.config, layout.gains),
                                bw.surface, bw.attitude, bw.omega_radps, bw.sign, bw.path_factor)
        opti = self.opti
        for S, (re, im) in part["d"].items():
            opti.set_value(re, numbers["d"][S].real.reshape(1, -1))
            opti.set_value(im, numbers["d"][S].imag.reshape(1, -1))
        opti.set_value(part["rotated"][0], numbers["rotated"].real.reshape(1, -1))
        opti.set_value(part["rotated"][1], numbers["rotated"].imag.reshape(1, -1))
        opti.set_value(part["norm"], numbers["norm"].reshape(1, -1))

    def _set_margins(self, parts, disks, last):
        """The chosen points' numbers: d_S, the disk, and the normaliser from the last design."""
        from fcs_design.design.margin_constraints import LOW_POINTS

        opti = self.opti
        closed_all = disks.chi(last, set(disks.gains))              # the same for every loop of the axis
        for s, part in parts.items():
            k = np.array([p[0] for p in part["points"]])
            f = np.array([p[1] for p in part["points"]])
            for S, (re, im) in part["d"].items():
                opti.set_value(re, disks.d[S][k, f].real.reshape(1, -1))
                opti.set_value(im, disks.d[S][k, f].imag.reshape(1, -1))
            rho = np.sqrt(disks.rho2[k, f])
            opti.set_value(part["shift"], disks.shift[k, f].reshape(1, -1))
            opened = disks.chi(last, {g for g in disks.gains if LAWS[g].surface != s})[k, f]
            closed = closed_all[k, f]
            centred = closed / opened + disks.shift[k, f]                 # L + c at the last design
            # below 0.06 Hz (the gain-reduction disk of an unstable loop, about L(0) < −1) the
            # way out is to the left, more loop gain; the other side is the closed loop's
            # instability. Above, out by the nearest side (to the left at the very centre).
            u = np.where(np.abs(centred) > 1e-3 * rho, centred / np.maximum(np.abs(centred), 1e-300), -1.0)
            low = f < LOW_POINTS
            u = np.where(low, -1.0, u)
            # L(0) right of −1 is no gain-reduction crossover: nothing is asked there
            free = low & (centred.real - disks.shift[k, f] > 0.0)
            u, rho = np.where(free, 0.0, u), np.where(free, 0.0, rho)
            opti.set_value(part["rho"], rho.reshape(1, -1))
            opti.set_value(part["u"][0], u.real.reshape(1, -1))
            opti.set_value(part["u"][1], u.imag.reshape(1, -1))
            opti.set_value(part["norm"], np.maximum(rho * np.abs(opened)**2, 1e-9).reshape(1, -1))

    def _phi_beta(self, opti, m, coefficients, zd, wd):
        """ζd ωd less Table VI's φ/β increase, |φ/β|d from the closed loop's adjugate.

        At the Dutch-roll root λ = −ζd ωd + j ωd √(1 − ζd²), which the matched
        characteristic polynomial makes a root, the adjugate of λI − A_cl is v wᵀ:
        its φ row over its β row is |v_φ / v_β| (:func:`adjugate_rows_at`). No
        variables are added (an eigenvector's would be 2(n − 1) per condition, with as
        many equations). The root stays oscillatory: ωd²(1 − ζd²) ≥ 10⁻⁶.
        """
        import casadi as ca

        b2 = wd**2 * (1 - zd**2)                            # (Im λ)² [(rad/s)²]
        opti.subject_to(b2 >= 1e-6)
        # an iterate may leave that bound (IPOPT keeps bounds, not constraints): the sums
        # of squares below must stay positive there too
        b2 = ca.fmax(b2, 0.0)
        chains = adjugate_rows(m, coefficients, (_PHI, _BETA))
        phi2, beta2 = adjugate_rows_at(chains, (_PHI, _BETA), -zd * wd, b2)
        self.p_phi_beta = opti.parameter(2)                 # (slope with the margin [s], threshold [(rad/s)²])
        self.phi_beta = (phi2 / beta2 + 1e-12) ** 0.5
        return zd * wd - self.p_phi_beta[0] * (wd**2 * self.phi_beta - self.p_phi_beta[1])

    def _set_phi_beta(self, targets):
        self.opti.set_value(self.p_phi_beta, [targets.dutch_roll_zeta_omega_increase_s,
                                              targets.dutch_roll_phi_beta_threshold_rad2ps2])

    def _extra_poles(self, opti, n, layout):
        """Factors of the element poles, with their constraints; (variables, polynomial).

        A lateral washout's root gets a real factor of its own, kept slower than the roll
        root (:data:`ROLL_OVER_WASHOUT`): the roll factor cannot then be matched to the
        filter's root.
        """
        if layout.n_extra <= 0:
            return None, []
        quads, poly, washouts = [], [], []
        # Each element factor is scaled by its own open-loop size rho (a parameter set per
        # plant): s + rho w_hat, s^2 + rho a_hat s + rho^2 b_hat, so every variable and every
        # constraint below is of order one at every condition whatever the element's speed
        # (a 20 rad/s actuator's b is 400; unscaled, IPOPT spent most of its iterations on
        # those rows: 109 iterations at 96 conditions of a 25 x 40 grid, bench_grids.py).
        for _ in range(layout.washouts):
            w_hat, rho = opti.variable(1, n), opti.parameter(1, n)
            w = rho * w_hat                                      # s + w, the washout's root
            decay = opti.parameter(1, n)                         # slowest decay allowed [1/s]
            opti.subject_to(w_hat - decay / rho >= 0)
            opti.subject_to(self._roll - ROLL_OVER_WASHOUT * w >= 0)
            washouts.append((w_hat, decay, rho))
            poly = _polymul(poly, [w]) if poly else [w]
        rest = layout.n_extra - layout.washouts
        for _ in range(rest // 2):
            a_hat, b_hat, rho = opti.variable(1, n), opti.variable(1, n), opti.parameter(1, n)
            a, b = rho * a_hat, rho**2 * b_hat                  # s² + a s + b
            decay = opti.parameter(1, n)
            sigma = decay / rho
            # both roots left of −σ (the factor shifted by σ is Hurwitz) and inside
            # the damping cone: a² ≥ 4ζ²b holds for every real pair and for damped pairs
            # (each divided by rho or rho²)
            opti.subject_to(a_hat - 2 * sigma >= 0)
            opti.subject_to(b_hat - a_hat * sigma + sigma**2 >= 0)
            opti.subject_to(a_hat**2 - 4 * EXTRA_POLE_DAMPING_MIN**2 * b_hat >= 0)
            quads.append((a_hat, b_hat, decay, rho))
            poly = _polymul(poly, [a, b]) if poly else [a, b]
        linear = None
        if rest % 2:
            c_hat, rho = opti.variable(1, n), opti.parameter(1, n)
            c = rho * c_hat                                     # s + c
            decay = opti.parameter(1, n)
            opti.subject_to(c_hat - decay / rho >= 0)
            linear = (c_hat, decay, rho)
            poly = _polymul(poly, [c]) if poly else [c]
        roll_cap = None
        # where a requirement bounds the roll root from above (the roll-ratchet guard, Class IV)
        # the handling-qualities rule places it, not this cap (issue 19)
        capped = "roll_ratchet" not in self.active
        if layout.axis == "lateral" and rest > 0 and capped:       # fast factors (actuators, Padé, lags)
            # the roll root stays right of the fast element factors' lines: a factor's roots
            # never cross the roll root on the way to the solution, where the factored
            # polynomial's Jacobian is singular (measured: multipliers of 1e9 on the
            # matching equations of the conditions whose roll met the aileron actuator).
            # Set per plant by _separation (inactive where the open loop leaves no room).
            roll_cap = opti.parameter(1, n)
            opti.subject_to(roll_cap - self._roll >= 0)
        return dict(quads=quads, linear=linear, washouts=washouts, roll_cap=roll_cap), poly

    # -- requirements, normalised; slack variables when relaxed ------------------------
    def _requirements(self, opti, quantities, relaxed):
        self.requirement_names = tuple(r.name for r in self.requirements.values()
                                       if r.quantity in quantities and r.name in self.active)
        # a requirement of a designed axis on a quantity this designer has no variable for:
        # not posed, and said so (the check still grades its criterion)
        self.not_posed = tuple(r.name for r in self.requirements.values()
                               if r.name in self.active and r.quantity not in quantities and r.axis in self.axes)
        # per plant: a robust design's perturbed plants may keep a smaller design margin
        self.p_target = opti.parameter(len(self.requirement_names), self.n)
        self.p_norm = opti.parameter(len(self.requirement_names))
        self.slacks, self.margin_expr = {}, {}
        for i, name in enumerate(self.requirement_names):
            r = self.requirements[name]
            normalised = r.sense * (quantities[r.quantity] - self.p_target[i, :]) / self.p_norm[i]
            self.margin_expr[name] = normalised
            if relaxed:
                s = opti.variable(1, self.n)               # normalised violation [-]
                opti.set_linear_scale(s, 0.1)
                opti.set_initial(s, 0.1)
                opti.subject_to(s >= 0)
                opti.subject_to(normalised + s >= 0)
                self.slacks[name] = s
            else:
                opti.subject_to(normalised >= 0)

    def _objective(self, opti, ca, n, config, relaxed):
        effort = 0
        for g, k in self.gains.items():
            scale = max(abs(v) for v in config.limit(g)) or 1.0
            effort = effort + config.weight(g) * ca.sumsqr(k / scale) / n
        smooth = 0
        if config.schedule == "per_condition" and self.edges:
            # neighbours over altitude x Mach (fcs_design.design.envelope.neighbour_pairs),
            # as index pairs: each edge couples two conditions only, so the Hessian keeps
            # one off-diagonal entry per edge and stays sparse
            first, second = [i for i, _ in self.edges], [j for _, j in self.edges]
            for g, k in self.gains.items():
                scale = max(abs(v) for v in config.limit(g)) or 1.0
                smooth = smooth + (config.smoothness * ca.sumsqr(k[:, first] - k[:, second])
                                   / scale**2 / len(self.edges))
        if self.kc is not None:
            # the command gain stays the problem's (full stick = full deflection) unless the
            # roll performance asks for more: effort on its distance from that gain
            low, high = self.command[1]
            scale = max(abs(low), abs(high))
            effort = effort + ca.sumsqr((self.kc - self.p_kc0) / scale) / self.n_nominal
            if config.schedule == "per_condition" and self.edges:
                first, second = [i for i, _ in self.edges], [j for _, j in self.edges]
                smooth = smooth + (config.smoothness * ca.sumsqr(self.kc[:, first] - self.kc[:, second])
                                   / scale**2 / len(self.edges))
        if relaxed:
            objective = sum(ca.sum2(s) for s in self.slacks.values()) + 1e-4 * (effort + smooth)
        elif config.objective == "max_margin":
            self.t = opti.variable()                        # worst normalised margin [-]
            opti.set_linear_scale(self.t, 0.1)
            opti.set_initial(self.t, 0.0)
            opti.subject_to(opti.bounded(-1.0, self.t, 2.0))
            for expr in self.margin_expr.values():
                opti.subject_to(expr - self.t >= 0)
            objective = -self.t + 1e-3 * (effort + smooth)
        else:
            objective = effort + smooth
        opti.minimize(objective)

    # -- solving -------------------------------------------------------------------------
    def _set_axis(self, plants, targets, axis):
        opti, n, parts, layout = self.opti, self.n, self.axis_parts[axis], self.layouts[axis]
        ap = plants.axis(axis)
        A = ap.A
        if parts["p_A"] is not None:
            opti.set_value(parts["p_A"], np.array([A[:, i, j] for i, j in layout.a_entries]).reshape(-1, n))
            for s, rows in zip(layout.surfaces, layout.command_entries):
                opti.set_value(parts["p_cmd"][s], ap.command(s)[:, list(rows)].T.reshape(-1, n))
        for S, d in multiaffine_charpoly(ap.loops, layout.gains, _sample_scales(self.config, layout.gains)).items():
            opti.set_value(parts["p_poly"][S], d.T)
        opti.set_value(parts["p_scale"], _coefficient_scale(A))
        for g, p in parts["p_sign"].items():
            opti.set_value(p, np.array([loop.damping_sign(g) for loop in ap.loops], dtype=float).reshape(1, n))
        open_guess = _modal_guess(ap)
        if axis == "longitudinal":
            opti.set_value(self.p_nalpha, plants.n_alpha_g_per_rad.reshape(1, n))
            guess = _clip_lon_guess(open_guess, targets, plants.n_alpha_g_per_rad)
        else:
            floor = np.array([_washout_rate(loop) for loop in ap.loops]) * ROLL_OVER_WASHOUT
            guess = _clip_lat_guess(open_guess, targets)
            guess[:, 2] = np.maximum(guess[:, 2], 1.05 * floor)
        for var, col in zip(parts["modal"], guess.T):
            opti.set_initial(var, col.reshape(1, n))
        extra = parts["extra"]
        if extra is not None:
            poles = ap.element_poles()
            rates = np.array([_washout_rate(loop) for loop in ap.loops])
            for w_hat, decay, rho in extra["washouts"]:
                size = _factor_size(rates)
                opti.set_value(rho, size.reshape(1, n))
                opti.set_initial(w_hat, (rates / size).reshape(1, n))
                opti.set_value(decay, EXTRA_POLE_DECAY_FRACTION * rates.reshape(1, n))
            if extra["washouts"]:
                # the washout poles have their factors: the others share the rest
                poles = np.array([np.delete(p, np.argsort(np.abs(p + r))[:layout.washouts])
                                  for p, r in zip(poles, rates)])
            quads, linear, quad_rates, linear_rate = _extra_guess(poles, layout.n_extra - layout.washouts)
            factor_rates = [quad_rates[:, q] for q in range(quad_rates.shape[1])] + ([linear_rate] if linear is not None else [])
            lines, cap = _separation(factor_rates, open_guess[:, 2] if axis == "lateral" else None)
            for q, (a_hat, b_hat, decay, rho) in enumerate(extra["quads"]):
                size = _factor_size(np.sqrt(np.abs(quads[:, q, 1])))       # sqrt(b0): the pair's |root|
                opti.set_value(rho, size.reshape(1, n))
                opti.set_initial(a_hat, (quads[:, q, 0] / size).reshape(1, n))
                opti.set_initial(b_hat, (quads[:, q, 1] / size**2).reshape(1, n))
                opti.set_value(decay, lines[q].reshape(1, n))
            if linear is not None:
                c_hat, decay, rho = extra["linear"]
                size = _factor_size(np.abs(linear))
                opti.set_value(rho, size.reshape(1, n))
                opti.set_initial(c_hat, (linear / size).reshape(1, n))
                opti.set_value(decay, lines[-1].reshape(1, n))
            if extra["roll_cap"] is not None:
                opti.set_value(extra["roll_cap"], cap.reshape(1, n))
                # the roll factor starts right of the element factors' lines
                opti.set_initial(parts["modal"][2], np.minimum(guess[:, 2], 0.95 * cap).reshape(1, n))

    def _set_command(self, plants):
        """The command path's numbers: pilot column, design time, the bank each plant needs."""
        opti, n, c = self.opti, self.n, plants.command
        opti.set_value(self.p_kc0, float(c.initial))
        opti.set_initial(self.kc_var, float(c.initial) * np.ones(self.kc_var.shape))
        if not hasattr(self, "p_bank_b"):
            return
        loops = plants.lateral.loops
        b = np.stack([np.asarray(loop.command[c.surface], dtype=float) for loop in loops])       # (n, states)
        times = np.asarray(c.time_s, dtype=float).reshape(-1)
        # the sign of full stick's bank: the open loop's own (a surface of either convention)
        sign = np.array([np.sign(_bank_numpy(loop.A, bk, t)) or 1.0 for loop, bk, t in zip(loops, b, times)])
        opti.set_value(self.p_bank_b, b.T)
        opti.set_value(self.p_bank_t, times.reshape(1, n))
        opti.set_value(self.p_bank_need, (sign * c.bank_rad / c.full_deflection_rad).reshape(1, n))

    def solve(self, plants, targets, disks=None, last=None, x0=None, gain_guess=None, fallback=False):
        """Solve with the given plants' numbers; ``disks`` and ``last`` (the previous design's
        gains) set the stability-margin points chosen for this structure; ``x0`` (the
        previous structure's solution: the same variables, only constraints were added)
        warm-starts it; ``gain_guess`` (gain -> (N,)) starts a per-condition schedule's gains."""
        opti, n = self.opti, self.n
        opti.set_value(self.p_qbar, plants.dynamic_pressure_pa.reshape(1, n))
        qref = float(np.exp(np.mean(np.log(plants.dynamic_pressure_pa[:self.n_nominal]))))
        opti.set_value(self.p_qref, qref)
        chosen = [self.requirements[r] for r in self.requirement_names]
        nominal = np.array([r.target(targets) for r in chosen], dtype=float).reshape(-1, 1)
        target = np.repeat(nominal, n, axis=1)
        if self.n_nominal < n and self.config.robust is not None and self.config.robust.margin is not None:
            from fcs_design.design.targets import design_targets

            perturbed = design_targets(targets.level1, self.config.robust.margin, targets.roll_time_constant_min_s)
            target[:, self.n_nominal:] = np.array([r.target(perturbed) for r in chosen], dtype=float).reshape(-1, 1)
        for name, values in (() if plants.tightened is None else plants.tightened.targets):
            # a check's rounds moved this requirement's target at some plants (design.run._with_bank_oscillation)
            if name in self.requirement_names:
                target[self.requirement_names.index(name), :] = np.asarray(values, dtype=float)
        if chosen:     # a problem may select no modal criterion: then only the effort (and disks) remain
            opti.set_value(self.p_target, target)
            opti.set_value(self.p_norm, [r.normaliser(targets) for r in chosen])
        for axis in self.axes:
            self._set_axis(plants, targets, axis)
        if hasattr(self, "p_phi_beta"):
            self._set_phi_beta(targets)
        for axis in self.axes:
            if self.axis_parts[axis]["margins"] is not None:
                self._set_margins(self.axis_parts[axis]["margins"], disks[axis], last)
        if self.kc is not None:
            self._set_command(plants)
        bandwidth = self.axis_parts.get("longitudinal", {}).get("bandwidth")
        if bandwidth is not None:
            self._set_pitch_bandwidth(plants, bandwidth)
        for g, variables in self.gain_vars.items():
            for v in variables:
                opti.set_initial(v, 0.0)
            if gain_guess is not None and g in gain_guess and self.config.schedule == "per_condition":
                opti.set_initial(variables[0], np.asarray(gain_guess[g], dtype=float).reshape(1, -1))
        if x0 is not None:
            opti.set_initial(opti.x, x0)
        t0 = time.perf_counter()
        value, stats, restarted = self._solve_ipopt(fallback)
        self.x = np.asarray(value(opti.x)).reshape(-1)
        elapsed = time.perf_counter() - t0
        gains = {g: np.asarray(value(k)).reshape(-1) * np.ones(self.n_nominal) for g, k in self.gains.items()}
        command_gains = ({} if self.kc is None else
                         {plants.command.surface: np.asarray(value(self.kc)).reshape(-1) * np.ones(self.n_nominal)})
        if self.config.schedule == "fixed":
            coefficients = {g: float(value(v[0])) for g, v in self.gain_vars.items()}
        elif self.config.schedule == "qbar":
            coefficients = {g: (float(value(v[0])), float(value(v[1]))) for g, v in self.gain_vars.items()}
        else:
            coefficients = {}
        violations = []
        if self.relaxed:
            for name, s in self.slacks.items():
                amounts = np.asarray(value(s)).reshape(-1)
                for i in np.flatnonzero(amounts > 1e-6):
                    violations.append((plants.names[i], name, float(amounts[i])))
        status, iterations = str(stats.get("return_status", "unknown")), int(stats.get("iter_count", -1))
        return DesignResult(
            designer=PoleMatching.name, schedule=self.config.schedule, objective=self.config.objective,
            relaxed=self.relaxed, gains=gains, coefficients=coefficients, qbar_ref_pa=qref,
            success=bool(stats.get("success", False)),
            summary=f"IPOPT {status} in {iterations} iterations"
                    + ("" if restarted is None else f" (restarted with the adaptive barrier after {restarted})"),
            build_time_s=self.build_time_s, solve_time_s=elapsed, violations=tuple(violations),
            command_gains=command_gains,
            report={"name": "ipopt (casadi Opti)", "status": status, "iterations": iterations,
                    **({"restarted_after": restarted} if restarted else {}),
                    **({"not_posed": list(self.not_posed)} if self.not_posed else {}),
                    **({"pitch_bandwidth_posed": True} if hasattr(self, "bandwidth_phase") else {}),
                    "variables": int(opti.nx), "constraints": int(opti.ng),
                    # CasADi's own timers: the NLP functions (f, g, gradients, Jacobian, Hessian)
                    "nlp_functions_s": sum(v for k, v in stats.items() if k.startswith("t_wall_nlp")),
                    "hessian_s": stats.get("t_wall_nlp_hess_l", 0.0)})


def _bank_function(layout, squarings=6, order=7):
    """SX function (A entries, command rows per surface, gains, b, T) -> φ(T) of a unit step on b.

    The closed-loop matrix is built as :meth:`_Structure._axis` builds it; the response
    is the φ entry of the last column of exp(M T), M = [[A_cl, b], [0, 0]]: a Taylor series
    of order ``order`` on M T / 2^squarings, squared ``squarings`` times (at ‖M T‖ ≈ 40 the
    truncation is ~1e-8 of the result: tested against scipy's expm)."""
    import casadi as ca

    n = layout.n
    a = ca.SX.sym("a", len(layout.a_entries))
    cmd = [ca.SX.sym(f"cmd_{s}", len(rows)) for s, rows in zip(layout.surfaces, layout.command_entries)]
    k = [ca.SX.sym(g) for g in layout.gains]
    b = ca.SX.sym("b", n)
    T = ca.SX.sym("T")
    M = ca.SX(n + 1, n + 1)
    for e, (i, j) in enumerate(layout.a_entries):
        M[i, j] = a[e]
    column = {s: (c, rows) for s, c, rows in zip(layout.surfaces, cmd, layout.command_entries)}
    for g, kg, signal in zip(layout.gains, k, layout.signal_rows):
        c, rows = column[LAWS[g].surface]
        for r, i in enumerate(rows):
            for j, value in signal:
                M[i, j] = M[i, j] + kg * c[r] * value
    M[:n, n] = b
    X = M * (T / 2.0**squarings)
    E = ca.SX.eye(n + 1)
    for q in range(order, 0, -1):               # Horner: I + X/1 (I + X/2 (I + ...))
        E = ca.SX.eye(n + 1) + ca.mtimes(X, E) / q
    for _ in range(squarings):
        E = ca.mtimes(E, E)
    return ca.Function("bank", [a] + cmd + k + [b, T], [E[_PHI, n]])


# The mapped response function per (layout, plants): its derivative functions, which CasADi
# generates at a structure's first solve and keeps on the function, then serve every
# structure of the exchange rounds and of the roll-performance rounds alike.
_BANK = LRU(2)


def _mapped_bank(layout, n):
    key = (layout, n)
    f = _BANK.get(key)
    if f is None:
        f = _bank_function(layout).map(n)
        _BANK.put(key, f)
    return f


def _bank_numpy(A, b, T):
    """φ(T) of a unit step on b for a numeric loop (scipy's expm): the reference of :func:`_bank_function`."""
    from scipy.linalg import expm

    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, b
    return float(expm(M * T)[_PHI, n])


def _guess(modes, axis):
    """Initial modal parameters of one condition from its open loop, plain defaults where a mode is missing:
    (ζsp, ωsp, ζp, ωp) or (ζd, ωd, 1/T_R, λs), the designer's own starting point."""
    if axis == "longitudinal":
        sp = modes.short_period if modes else None
        ph = modes.phugoid if modes else None
        return [_or(sp, "damping_ratio", 0.6), _or(sp, "natural_frequency_radps", 3.0),
                _or(ph, "damping_ratio", 0.1), _or(ph, "natural_frequency_radps", 0.05)]
    dr = modes.dutch_roll if modes else None
    roll = modes.roll_subsidence if modes else None
    spiral = modes.spiral if modes else None
    rate = 1.0 / roll.time_constant_s if roll is not None and roll.time_constant_s else 2.0
    spiral_eig = spiral.eigenvalues[0].real if spiral is not None else -0.01
    return [_or(dr, "damping_ratio", 0.2), _or(dr, "natural_frequency_radps", 2.0), rate, spiral_eig]


def _or(mode, attribute, default):
    value = None if mode is None else getattr(mode, attribute)
    return default if value is None else float(value)


def _modal_guess(axis_plants):
    """(N, 4) initial modal parameters of an axis's plants."""
    return np.array([_guess(m, axis_plants.axis) for m in axis_plants.open_loop_modes], dtype=float)


def _separation(rates, open_roll):
    """Each fast element factor's line σ [1/s] and the roll root's cap: (lines, cap (N,)).

    A factor's roots stay left of −σ, σ = :data:`EXTRA_POLE_DECAY_FRACTION` × its slowest
    open-loop rate, or further left, at 1.25 × the open-loop roll rate, when the roll
    is faster than that; the roll root stays right of the lowest line. Where the open
    loop's roll is within :data:`ROLL_SEPARATION_ROOM` of a factor's own rate there is
    no line between them that both start on the right side of: the cap is then
    inactive (the roots may cross, as without it). ``open_roll`` None (no roll) or no
    fast factor (a washout only): no cap (None).
    """
    rates = [np.asarray(r, dtype=float) for r in rates]
    if open_roll is None or not rates:
        return [EXTRA_POLE_DECAY_FRACTION * r for r in rates], None
    roll = np.abs(np.asarray(open_roll, dtype=float))
    lines = [np.maximum(EXTRA_POLE_DECAY_FRACTION * r, 1.25 * roll) for r in rates]
    room = np.all([1.25 * roll <= ROLL_SEPARATION_ROOM * r for r in rates], axis=0)
    lines = [np.where(room, line, EXTRA_POLE_DECAY_FRACTION * r) for line, r in zip(lines, rates)]
    cap = np.where(room, np.min(lines, axis=0), 1e6)
    return lines, cap


def _sample_scales(config, gains):
    """Gain values of each law's size, at which the multi-affine polynomials are sampled."""
    return {g: max(abs(v) for v in config.limit(g)) * 0.25 or 1.0 for g in gains}


def _factor_size(rates):
    """An element factor's scale rho [1/s] from its open-loop root sizes, floored away from zero."""
    rates = np.asarray(rates, dtype=float)
    return np.where(np.isfinite(rates) & (rates > 1e-6), rates, 1.0)


def _washout_rate(loop):
    """The fastest root of a loop's slow filters (washouts: the elements declaring
    ``own_real_factor``), 1/τ [1/s] (0 without one)."""
    return max(loop.own_factor_rates(), default=0.0)


def _plant_gains(result, group):
    """Each plant's gains (a robust design's perturbed plants fly their condition's)."""
    if group is None:
        return result.gains
    index = np.asarray(group)
    return {g: np.asarray(v)[index] for g, v in result.gains.items()}


def _clip_lon_guess(guess, t, n_alpha):
    g = guess.copy()
    g[:, 0] = np.clip(g[:, 0], *t.short_period_damping)
    lo = np.sqrt(t.cap[0] * n_alpha)
    hi = np.sqrt(t.cap[1] * n_alpha)
    g[:, 1] = np.clip(np.maximum(g[:, 1], t.short_period_frequency_min_radps), lo, hi)
    g[:, 2] = np.maximum(g[:, 2], t.phugoid_damping_min)
    g[:, 3] = np.clip(g[:, 3], 1e-3, g[:, 1] / (2 * SHORT_PERIOD_OVER_PHUGOID))
    return g


def _clip_lat_guess(guess, t):
    g = guess.copy()
    g[:, 0] = np.clip(g[:, 0], t.dutch_roll_damping_min, 1.0)
    g[:, 1] = np.maximum(g[:, 1], t.dutch_roll_frequency_min_radps)
    g[:, 0] = np.maximum(g[:, 0], t.dutch_roll_zeta_omega_min_radps / g[:, 1])
    g[:, 2] = np.maximum(g[:, 2], 1.0 / t.roll_time_constant_max_s)
    g[:, 3] = np.minimum(g[:, 3], t.spiral_eigenvalue_max)
    g[:, 3] = np.clip(g[:, 3], -g[:, 2] / (2 * ROLL_OVER_SPIRAL), g[:, 2] / (2 * ROLL_OVER_SPIRAL))
    return g


def _command_key(plants):
    """The designed command path's structure key (None without one, or without a lateral axis)."""
    if plants.command is None or plants.lateral is None or plants.command.surface not in plants.lateral.loops[0].command:
        return None
    return plants.command.key


# One structure at a time keeps memory flat in long studies; re-solving the same structure
# (the exchange method's rounds, a relaxed solve after a failed one) reuses its Opti.
_CACHE = LRU(1)


def _bandwidth_key(plants):
    """The posed pitch bandwidth's structure key (None without one, or without a longitudinal axis)."""
    if plants.bandwidth is None or plants.longitudinal is None:
        return None
    return plants.bandwidth.key


def _structure(n, layouts, config, relaxed, active, group=None, edges=(), points=(), requirements=None,
               command=None, bandwidth=None):
    requirements = REQUIREMENTS if requirements is None else requirements
    posed = tuple((r.name, r.axis, r.quantity, r.sense) for r in requirements.values() if r.name in active)
    # the whole config keys the structure (config.structure_key): a new option can never
    # reuse a CasADi problem built without it
    key = (n, None if group is None else tuple(group), tuple(layouts.values()), posed, relaxed,
           config.structure_key(), tuple(edges), tuple(points), command, bandwidth)
    structure = _CACHE.get(key)
    if structure is None:
        structure = _Structure(n, layouts, config, relaxed, active, group, edges, points, requirements, command,
                               bandwidth)
        _CACHE.put(key, structure)
    return structure


class PoleMatching:
    """The CasADi/IPOPT pole-matching designer (see the module's docstring)."""

    name = "pole_matching"

    @staticmethod
    def _with_margins(result, x, plants, layouts, config, targets, active, group, edges, fallback=False):
        """Re-solve with the stability-margin disks where they are violated, until none is.

        The exchange method (:func:`fcs_design.design.margin_constraints.exchange`): the
        design's loops are evaluated on the whole grid; violated points join the problem.
        Returns the last design, its times summed over the rounds, ``success`` False if
        a re-solve failed or points are still violated after the last round.
        """
        from fcs_design.design.margin_constraints import ROUNDS, axis_disks, exchange

        disks = {}
        for axis, layout in layouts.items():
            disks[axis] = axis_disks(plants.axis(axis).loops, layout.gains, config.margin_frequencies,
                                     _sample_scales(config, layout.gains))
        chosen = {axis: {} for axis in layouts}
        build, solve, rounds = result.build_time_s, result.solve_time_s, 0
        for _ in range(ROUNDS + 1):
            gains = {g: np.asarray(v) * np.ones(plants.size) for g, v in _plant_gains(result, group).items()}
            violated = 0
            for axis, d in disks.items():
                chosen[axis], count = exchange(d, gains, chosen[axis])
                violated += count
            if violated == 0 or not result.success or rounds == ROUNDS:
                break
            points = tuple((axis, tuple((s, tuple(sorted(p))) for s, p in chosen[axis].items()))
                           for axis in layouts)
            structure = _structure(plants.size, layouts, config, False, active, group, edges, points,
                                   targets.requirements, _command_key(plants), _bandwidth_key(plants))
            result = structure.solve(plants, targets, disks, gains, x, fallback=fallback)
            x = structure.x
            build, solve, rounds = build + result.build_time_s, solve + result.solve_time_s, rounds + 1
        report = dict(result.report, margin_rounds=rounds,
                      margin_points=sum(len(p) for c in chosen.values() for p in c.values()),
                      margin_points_violated=violated)
        if violated and result.success:
            result = dataclasses.replace(result, success=False,
                                         summary=f"{result.summary}; {violated} stability-margin grid points "
                                                 f"still inside their disks after {rounds} rounds")
        return dataclasses.replace(result, build_time_s=build, solve_time_s=solve, report=report)

    def design(self, plants, targets, config, relaxed=False, fallback=False):
        """Solve the design problem for all conditions at once.

        Parameters
        ----------
        plants : fcs_design.design.designer.Plants
        targets : fcs_design.design.targets.DesignTargets
        config : fcs_design.design.config.DesignConfig
        relaxed : bool
            Add a slack to every bound and minimise the total normalised violation,
            to diagnose a design that cannot reach Level 1.
        fallback : bool
            The caller keeps a design to fall back on if this one fails: a failure is then
            final (no restart of IPOPT with the adaptive barrier, see :meth:`_Structure._solve_ipopt`).

        Returns
        -------
        fcs_design.design.designer.DesignResult
        """
        if plants.group is None:
            order = np.argsort(plants.dynamic_pressure_pa, kind="stable")
            group, nominal_order = None, order
        else:
            # the conditions sorted by q̄, then their perturbed plants, grouped alike
            group = np.asarray(plants.group)
            nominal = int(group.max()) + 1
            nominal_order = np.argsort(plants.dynamic_pressure_pa[:nominal], kind="stable")
            rank = np.argsort(nominal_order)
            extra = np.arange(nominal, plants.size)
            extra = extra[np.argsort(rank[group[extra]], kind="stable")]
            order = np.concatenate([nominal_order, extra])
            group = tuple(int(g) for g in rank[group[order]])
        by_qbar = plants.take(order)
        layouts = {axis: _layout(by_qbar.axis(axis)) for axis in ("longitudinal", "lateral")
                   if by_qbar.axis(axis) is not None}
        active = tuple(r.name for r in targets.requirements.values() if r.target(targets) is not None)
        n_nominal = plants.size if group is None else max(group) + 1
        edges = (neighbour_pairs(by_qbar.altitude_m[:n_nominal], by_qbar.mach[:n_nominal])
                 if config.schedule == "per_condition" else ())
        structure = _structure(plants.size, layouts, config, relaxed, active, group, edges,
                               requirements=targets.requirements, command=_command_key(by_qbar),
                               bandwidth=_bandwidth_key(by_qbar))
        result = structure.solve(by_qbar, targets, fallback=fallback)
        if config.margins_designed and not relaxed and result.success:
            result = self._with_margins(result, structure.x, by_qbar, layouts, config, targets, active, group, edges,
                                        fallback)
        restore = np.argsort(nominal_order)
        return dataclasses.replace(result, gains={g: v[restore] for g, v in result.gains.items()},
                                   command_gains={s: v[restore] for s, v in result.command_gains.items()})
