"""The eigenstructure-assignment designer: Level 1 eigenvalues, decoupled eigenvectors, the laws' gain.

The textbook's chapter 5 (full-state and output feedback, the achievable eigenvectors,
the gain-matrix algorithm) after Andry, Shapiro & Chung, "Eigenstructure assignment for
linear systems", IEEE Trans. AES-19(5), 1983. Per condition and axis, on the augmented
open loop ẋ = A x + B u of :mod:`fcs_design.laws.closed_loop`:

1. desired eigenvalues from the Level 1 targets (:class:`~fcs_design.design.targets.DesignTargets`,
   the bounds already moved inside by the design margin), see :func:`desired_modes`:

   * short period: ζsp = 0.7 clipped into the target band; ωsp from the geometric middle
     of the CAP target band, ωsp = √(CAP · n/α), and at least the ωsp floor;
   * phugoid: the open loop's ωp, ζp = the target minimum × :data:`HEADROOM`;
   * Dutch roll: the open loop's ωd (at least the ωd floor), ζd = the larger of the ζd
     and ζd·ωd targets × :data:`HEADROOM` (at most 0.7);
   * roll subsidence: T_R = the T_R target maximum / 2 (at least the design's T_R floor).

2. desired eigenvectors that decouple (entries on the airframe states; the elements' free):
   Dutch roll β = 1, p = φ = 0 (no roll in the Dutch roll); roll p = 1, β = 0 (no
   sideslip in the roll); short period α = 1, u = 0 (no speed in the short period);
   phugoid u = 1, α = 0 (no incidence in the phugoid). Unlisted entries are free.
3. achievable eigenvectors: v = N z with N = (λI − A)⁻¹ B, the allowable subspace of λ;
   z the least-squares fit of the specified entries, z = (D N)⁺ v_d (D selects them): the
   projection of the desired vector onto that subspace in the specified entries, the
   eigenvector's input direction w = z (:func:`achievable`).
4. the gain: the laws u_s = Σ K_g c_gᵀ x must map each assigned v to its w, K C V = W,
   real and imaginary parts apart. With every state measured and n eigenvalues assigned
   this is exact (K = W V⁻¹); with the laws the problem declares it is the least-squares
   K_g of the real equations (:func:`assign`). As many real modes are assigned as there
   are outputs (laws) on the axis, a complex pair counting two, in the priority order
   Dutch roll, roll / short period, phugoid (at least the first); where the assigned
   vectors leave a law undetermined (a decoupled Dutch roll has no p for K_p to feed
   back) the next mode in priority is added to the fit (:func:`undetermined`).

What it poses: the assigned modes' eigenvalues (exactly only where the laws can, see
the report's achieved eigenvalues); no CAP, T_R, spiral or φ/β requirement as such, no
gain limits: the independent check grades them all. The report lists the requirements
as not posed, and gives per condition and axis the desired and achievable eigenvectors
and their distance.
"""

from __future__ import annotations

import math
import time

import numpy as np

from fcs_design.design.designer import DesignResult
from fcs_design.laws.registry import LAWS

__all__ = ["HEADROOM", "DESIRED_SHAPES", "desired_modes", "achievable", "assign", "Eigenstructure"]

HEADROOM = 1.5        # desired damping = the binding Level 1 target × this (inside the bounds)
ZETA_MAX = 0.7

# mode -> {state: desired entry}; unlisted states (and the elements' states) are free
DESIRED_SHAPES = {
    "dutch_roll": {"beta": 1.0, "p": 0.0, "phi": 0.0},
    "roll_subsidence": {"p": 1.0, "beta": 0.0},
    "short_period": {"alpha": 1.0, "u": 0.0},
    "phugoid": {"u": 1.0, "alpha": 0.0},
}
PRIORITY = {"lateral": ("dutch_roll", "roll_subsidence"), "longitudinal": ("short_period", "phugoid")}


def _pair(zeta, omega):
    s = -zeta * omega
    return complex(s, omega * math.sqrt(max(1.0 - zeta * zeta, 0.0)))


# where the open loop has no such mode, the frequency a desired mode keeps [rad/s]
_DEFAULT_FREQUENCY = {"phugoid": 0.05, "dutch_roll": 2.0}


def open_loop_frequency(modes, mode):
    """The open loop's natural frequency of ``mode`` (phugoid or Dutch roll), or a plain default."""
    found = None if modes is None else getattr(modes, mode, None)
    value = None if found is None else found.natural_frequency_radps
    return float(_DEFAULT_FREQUENCY[mode] if value is None else value)


def desired_modes(axis, targets, modes, n_alpha=None):
    """{mode: desired eigenvalue (upper half-plane for a pair)} of one condition.

    ``modes`` are the open loop's identified modes of the axis (``AxisPlants.open_loop_modes``,
    or None); the phugoid and the Dutch roll keep their open-loop frequencies.
    """
    if axis == "longitudinal":
        lo, hi = targets.short_period_damping
        zeta = min(max(ZETA_MAX, lo), hi)
        cap = math.sqrt(targets.cap[0] * targets.cap[1])
        omega = max(math.sqrt(cap * n_alpha), targets.short_period_frequency_min_radps or 0.0)
        zp = min(max(targets.phugoid_damping_min * HEADROOM, 0.05), ZETA_MAX)
        return {"short_period": _pair(zeta, omega), "phugoid": _pair(zp, open_loop_frequency(modes, "phugoid"))}
    omega = max(open_loop_frequency(modes, "dutch_roll"), targets.dutch_roll_frequency_min_radps)
    zeta = min(HEADROOM * max(targets.dutch_roll_damping_min, targets.dutch_roll_zeta_omega_min_radps / omega), ZETA_MAX)
    t_roll = 0.5 * targets.roll_time_constant_max_s
    if targets.roll_time_constant_min_s:
        t_roll = max(t_roll, targets.roll_time_constant_min_s * (1 + targets.margin))
    return {"dutch_roll": _pair(zeta, omega), "roll_subsidence": complex(-1.0 / t_roll, 0.0)}


def achievable(A, B, lam, desired, specified):
    """(v, w): the achievable eigenvector of λ nearest the desired one in its specified entries.

    v = N z, N = (λI − A)⁻¹ B; z = (D N)⁺ (D v_d), D the rows ``specified`` (a boolean
    mask or indices). ``w = z`` is the input direction: (A + B K) v = λ v iff K v = w.
    """
    n = A.shape[0]
    N = np.linalg.solve(lam * np.eye(n) - A, B.astype(complex))
    rows = np.flatnonzero(np.asarray(specified)) if np.asarray(specified).dtype == bool else np.asarray(specified)
    z = np.linalg.lstsq(N[rows], np.asarray(desired, dtype=complex)[rows], rcond=None)[0]
    return N @ z, z


def assign(structure, vectors, inputs, m):
    """The law gains k with Σ_g k_g e_(s_g) c_gᵀ v_j = w_j for every assigned (v_j, w_j), least squares.

    ``structure``: (surface index, row) per gain. Complex vectors enter by their real and
    imaginary parts. Returns (k, residual norm).
    """
    cols_v, cols_w = [], []
    for v, w in zip(vectors, inputs):
        cols_v.append(v.real)
        cols_w.append(w.real)
        if np.any(np.abs(v.imag) > 0.0):
            cols_v.append(v.imag)
            cols_w.append(w.imag)
    rows, rhs = [], []
    for s in range(m):
        for v, w in zip(cols_v, cols_w):
            rows.append([row @ v if si == s else 0.0 for si, row in structure])
            rhs.append(w[s])
    M, b = np.array(rows, dtype=float), np.array(rhs, dtype=float)
    k = np.linalg.lstsq(M, b, rcond=1e-10)[0]
    return k, float(np.linalg.norm(M @ k - b))


def undetermined(structure, vectors):
    """The gains the assigned vectors do not determine: their measured row sees none of them.

    A decoupled mode has none of the other mode's states (the Dutch roll no p), so the law
    feeding that state back (K_p) does not enter its equations: its least-squares value is
    round-off (measured: 1e13 on the seed's C2).
    """
    size = [max(abs(row @ v) for v in vectors) for _, row in structure]
    scale = max(max(size), 1e-300)
    return [i for i, x in enumerate(size) if x <= 1e-6 * scale]


def _modes_to_assign(axis, outputs):
    chosen, columns = [], 0
    for mode in PRIORITY[axis]:
        cols = 2 if mode in ("dutch_roll", "short_period", "phugoid") else 1
        if columns + cols > outputs and chosen:
            break
        chosen.append(mode)
        columns += cols
    return chosen


def _unit(v):
    i = int(np.argmax(np.abs(v)))
    return v / v[i]


def design_axis(loop, axis, targets, modes, n_alpha):
    """(gains, record) of one condition's loop of one axis."""
    from fcs_design.design.lqr import law_inputs

    surfaces, B = law_inputs(loop)          # the surfaces the laws drive: what a w can ask of
    A = loop.A
    structure = [(surfaces.index(LAWS[g].surface), np.asarray(loop.signal[g], dtype=float)) for g in loop.gains]
    wanted = desired_modes(axis, targets, modes, n_alpha)
    modes = _modes_to_assign(axis, len(structure))
    vectors, inputs, record = [], [], {}
    queue = list(modes)
    while queue:
        mode = queue.pop(0)
        lam = wanted[mode]
        shape = DESIRED_SHAPES[mode]
        desired = np.array([shape.get(s, 0.0) for s in loop.states], dtype=complex)
        mask = np.array([s in shape for s in loop.states])
        v, w = achievable(A, B, lam, desired, mask)
        vectors.append(v)
        inputs.append(w)
        record[mode] = {"desired_eigenvalue": [lam.real, lam.imag],
                        "desired_vector": {s: shape[s] for s in loop.states if s in shape},
                        "achievable_vector": {s: [float(x.real), float(x.imag)] for s, x in zip(loop.states, v)},
                        "distance": float(np.linalg.norm(v[mask] - desired[mask]) / np.linalg.norm(desired[mask]))}
        if not queue and undetermined(structure, vectors):
            rest = [m for m in PRIORITY[axis] if m not in modes]
            if rest:                     # the next mode in priority fixes the gains the others leave free
                modes.append(rest[0])
                queue.append(rest[0])
    k, residual = assign(structure, vectors, inputs, len(surfaces))
    F = np.zeros((len(surfaces), len(loop.states)))
    for value, (s, row) in zip(k, structure):
        F[s] += value * row
    eig, vec = np.linalg.eig(A + B @ F)
    for mode in modes:
        lam = complex(*record[mode]["desired_eigenvalue"])
        j = int(np.argmin(np.abs(eig - lam)))
        mask = np.array([s in DESIRED_SHAPES[mode] for s in loop.states])
        desired = np.array([DESIRED_SHAPES[mode].get(s, 0.0) for s in loop.states], dtype=complex)
        got = vec[:, j] * (desired[mask] @ np.conj(vec[mask, j])) / max(np.vdot(vec[mask, j], vec[mask, j]).real, 1e-300)
        record[mode]["achieved_eigenvalue"] = [float(eig[j].real), float(eig[j].imag)]
        record[mode]["achieved_distance"] = float(np.linalg.norm(got[mask] - desired[mask]) / np.linalg.norm(desired[mask]))
    return dict(zip(loop.gains, k)), {"assigned": modes, "residual": residual, "modes": record,
                                      "unassigned_desired": {m: [wanted[m].real, wanted[m].imag]
                                                             for m in wanted if m not in modes}}


class Eigenstructure:
    """Output-feedback eigenstructure assignment on the laws the problem declares, per condition."""

    name = "eigenstructure"

    def design(self, plants, targets, config, relaxed=False, fallback=False):
        t0 = time.perf_counter()
        gains = {g: np.zeros(plants.size) for g in config.gains}
        conditions = []
        for i, name in enumerate(plants.names):
            record = {"condition": name}
            for axis in ("longitudinal", "lateral"):
                ap = plants.axis(axis)
                if ap is None:
                    continue
                n_alpha = None if plants.n_alpha_g_per_rad is None else float(plants.n_alpha_g_per_rad[i])
                values, record[axis] = design_axis(ap.loops[i], axis, targets, ap.open_loop_modes[i], n_alpha)
                for g, value in values.items():
                    gains[g][i] = value
            conditions.append(record)
        exact = all(rec[a]["residual"] < 1e-8 for rec in conditions for a in ("longitudinal", "lateral") if a in rec)
        summary = ("eigenstructure assignment: every assigned eigenvalue placed exactly" if exact else
                   "eigenstructure assignment: least squares on the laws (assigned eigenvalues approximate)")
        report = {"name": "eigenstructure assignment (Andry, Shapiro & Chung 1983)",
                  "status": "exact" if exact else "least squares", "iterations": None,
                  "poses": ["the assigned modes' eigenvalues and decoupled eigenvectors (least squares on the laws)"],
                  "not_posed": [n for n, r in targets.requirements.items() if r.target(targets) is not None],
                  "conditions": conditions}
        return DesignResult(self.name, config.schedule, config.objective, relaxed, gains, {}, 1.0, True, summary,
                            0.0, time.perf_counter() - t0, (), report)
