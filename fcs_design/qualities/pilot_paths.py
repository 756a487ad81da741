"""The closed loop seen from the cockpit: frequency and linear time responses per pilot input.

A :class:`PilotPath` holds one axis's closed loop ``x' = A_cl x + B u_pilot`` with the
pilot's surface commands as inputs (the columns of
:meth:`fcs_design.laws.closed_loop.Interconnection.input_matrix`: today the surface is
commanded ``K_c·pilot + K·signal``, the command gain K_c scaling these columns) and every state
of the loop (actuators, sensors, filters, the Padé states of a delay) inside ``A_cl``.
The criteria for augmented aircraft read θ/δe, φ/δa, p/δa from it.

A transport delay enters as its Padé approximant (the loop's own ``pade_order``), not
exactly: inside a closed loop the delay cannot be factored out of the response.

Examples
--------
>>> import numpy as np
>>> path = PilotPath("lateral", ("p",), np.array([[-2.0]]), {"aileron": np.array([4.0])})
>>> g = path.response("p", "aileron", np.array([2.0]))      # 4/(2j + 2)
>>> round(float(abs(g[0])), 6), round(float(np.degrees(np.angle(g[0]))), 6)
(1.414214, -45.0)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["PilotPath", "pilot_paths", "prime_paths", "FREQUENCIES_RADPS", "frequency_response"]

FREQUENCIES_RADPS = np.logspace(-2, np.log10(300.0), 800)


@dataclass(frozen=True, eq=False)
class PilotPath:
    """One axis's closed loop from the pilot's surface commands.

    Attributes
    ----------
    axis : str
    states : tuple of str
    A : numpy.ndarray (n, n)
        The closed-loop matrix.
    inputs : dict
        surface -> (n,) column of the pilot's command on it.
    elements : fcs_design.laws.closed_loop.LoopElements or None
        The loop elements it was built with (the actuators' limits for OLOP).
    pilot : fcs_design.laws.command.PilotSide or None
        The pilot's side (full deflection per axis: OLOP's full-stick sinusoid); None: the
        surfaces' position limits.
    """

    axis: str
    states: tuple
    A: np.ndarray
    inputs: dict
    elements: object = None
    pilot: object = None
    # what the criteria computed on this path (several read the same responses)
    cache: dict = field(default_factory=dict, repr=False, compare=False)

    def response(self, output, surface, omega_radps):
        """output/surface at ``omega_radps`` (complex array), output a state of the loop.

        Over :data:`FREQUENCIES_RADPS` (what bandwidth, dropback and OLOP all read) each response is
        computed once per path and shared: callers must not write into the array returned.
        """
        if omega_radps is FREQUENCIES_RADPS:
            return self.memo(("response", output, surface), lambda: self._response(output, surface, omega_radps))
        return self._response(output, surface, omega_radps)

    def _response(self, output, surface, omega_radps):
        c = np.zeros(len(self.states))
        c[self.states.index(output)] = 1.0
        # one eigen-decomposition per path, whichever output and surface (16 responses a condition)
        return _frequency_response(self.memo(("eig",), lambda: _eig(self.A)), self.A, self.inputs[surface], c, 0.0,
                                   omega_radps)

    def modal(self):
        """(eigenvalues, eigenvectors V, V⁻¹) of A, once per path (the step, impulse and ψβ read them)."""
        def compute():
            lam, V = np.linalg.eig(self.A)
            return lam, V, np.linalg.inv(V)
        return self.memo(("modal",), compute)

    def memo(self, key, compute):
        """``compute()`` once per path and key."""
        if key not in self.cache:
            self.cache[key] = compute()
        return self.cache[key]

    def step(self, surface, amplitude, time_s, release_s=None):
        """States (samples, n) after a step of ``amplitude`` on ``surface`` (released at ``release_s``).

        Exact for the linear loop, through its eigen-decomposition: x(t) = V diag((e^{λt} − 1)/λ) V⁻¹ b
        while held (t for λ = 0), then e^{A(t − t_r)} x(t_r) after the release.
        """
        t = np.asarray(time_s, dtype=float)
        lam, V, Vi = self.modal()
        z = Vi @ (self.inputs[surface].astype(complex) * amplitude)
        held = t if release_s is None else np.minimum(t, release_s)
        lt = np.outer(held, lam)
        small = np.abs(lam) < 1e-12
        f = np.where(small[None, :], held[:, None], np.expm1(lt) / np.where(small, 1.0, lam)[None, :])
        modal = f * z[None, :]
        if release_s is not None:
            after = np.maximum(t - release_s, 0.0)
            modal = modal * np.exp(np.outer(after, lam))
        return _to_states(modal, V)

    def impulse(self, surface, time_s):
        """States (samples, n) after a unit impulse on ``surface``: x(t) = e^{At} b, exact."""
        t = np.asarray(time_s, dtype=float)
        lam, V, Vi = self.modal()
        z = Vi @ self.inputs[surface].astype(complex)
        return _to_states(np.exp(np.outer(t, lam)) * z[None, :], V)

    def held(self, states):
        """The path with ``states`` held at trim (removed: they start and stay at zero), once per path."""
        return self.memo(("held", tuple(states)), lambda: self._held(states))

    def _held(self, states):
        keep = [i for i, s in enumerate(self.states) if s not in states]
        return PilotPath(self.axis, tuple(self.states[i] for i in keep), self.A[np.ix_(keep, keep)],
                         {k: np.asarray(v, dtype=float)[keep] for k, v in self.inputs.items()}, self.elements, self.pilot)

    @property
    def stable(self):
        return self.memo(("stable",), lambda: bool(np.all(np.linalg.eigvals(self.A).real < 0.0)))


def _to_states(modal, V):
    """Re(modal Vᵀ) by real products (a complex matrix product is 100x slower with the BLAS here)."""
    return modal.real @ V.real.T - modal.imag @ V.imag.T


def frequency_response(A, b, c, d, omega_radps):
    """c (jωI − A)⁻¹ b + d over ``omega_radps``: by the eigen-decomposition (O(n) per frequency),
    by a solve per frequency where the eigenvectors are ill-conditioned."""
    return _frequency_response(_eig(A), A, b, c, d, omega_radps)


def _eig(A):
    """(eigenvalues, eigenvectors, whether the eigenvectors are well conditioned) of A."""
    lam, V = np.linalg.eig(A)
    return lam, V, bool(np.linalg.cond(V) < 1e8)


def _frequency_response(eig, A, b, c, d, omega_radps):
    w = np.asarray(omega_radps, dtype=float)
    lam, V, well = eig
    if well:
        z = np.linalg.solve(V, np.asarray(b, dtype=complex))
        r = (np.asarray(c, dtype=complex) @ V) * z
        # an elementwise sum, not a complex matrix product (which the BLAS here takes 100x longer over)
        return (r[None, :] / (1j * w[:, None] - lam[None, :])).sum(axis=1) + d
    n = A.shape[0]
    M = 1j * w[:, None, None] * np.eye(n)[None] - A[None]
    x = np.linalg.solve(M, np.broadcast_to(np.asarray(b, dtype=complex), (len(w), n))[..., None])[..., 0]
    return x @ c + d


# the responses the criteria read on every path (bandwidth, dropback, OLOP): primed in one batch
PRIMED_RESPONSES = {"longitudinal": (("theta", "elevator"), ("q", "elevator")),
                    "lateral": (("phi", "aileron"), ("p", "aileron"))}
PRIMED_HELD = {"longitudinal": ("u",)}      # dropback's short-term path (u held at trim)


def prime_paths(paths):
    """Fill the caches of many :class:`PilotPath` at once: each one's eigen-decomposition and its
    :data:`PRIMED_RESPONSES` over :data:`FREQUENCIES_RADPS`, by stacked numpy calls over the paths
    of one size (LAPACK runs matrix by matrix: the numbers are those of the per-path calls, bit for
    bit, :func:`tests.test_pilot_paths_batched` pins it), where the per-path calls cost mostly
    their call overhead. Paths already primed are left alone."""
    paths = [p for p in paths if ("eig",) not in p.cache]
    held = [p.held(PRIMED_HELD[p.axis]) for p in paths
            if p.axis in PRIMED_HELD and set(PRIMED_HELD[p.axis]) <= set(p.states)]
    responses = {id(p) for p in paths}
    by_size = {}
    for p in paths + held:
        by_size.setdefault(p.A.shape[0], []).append(p)
    for group in by_size.values():
        try:
            _prime_group(group, responses)
        except np.linalg.LinAlgError:      # a singular or non-finite loop: its paths compute their own, as before
            continue


def eig_stack(A, inverse=False):
    """[(eigenvalues, eigenvectors, well conditioned[, V⁻¹])] of each real matrix of the stack ``A``,
    as :func:`numpy.linalg.eig` of each alone returns them: real arrays for a matrix whose eigenvalues
    are all real (the stacked call makes the whole stack complex when any one is), and the condition
    number and inverse of each in that type, so the numbers are those of the per-matrix calls."""
    lam, V = np.linalg.eig(A)
    real = np.all(lam.imag == 0.0, axis=1)
    out = [None] * len(A)
    for mask, cast in ((real, np.real), (~real, lambda x: x)):
        ks = np.flatnonzero(mask)
        if ks.size == 0:
            continue
        lk, Vk = cast(lam[ks]), cast(V[ks])
        well = np.linalg.cond(Vk) < 1e8
        Vi = np.linalg.inv(Vk) if inverse else [None] * len(ks)
        for j, k in enumerate(ks):
            out[k] = (lk[j], Vk[j], bool(well[j])) + ((Vi[j],) if inverse else ())
    return out


def _prime_group(group, responses):
    modes = eig_stack(np.stack([p.A for p in group]), inverse=True)
    for p, (lam_k, V_k, well_k, Vi_k) in zip(group, modes):
        p.cache[("eig",)] = (lam_k, V_k, well_k)
        p.cache[("modal",)] = (lam_k, V_k, Vi_k)
    lam = np.stack([m[0].astype(complex) for m in modes])
    V = np.stack([m[1].astype(complex) for m in modes])
    well = [m[2] for m in modes]
    w = FREQUENCIES_RADPS
    jobs = [(k, p, o, s) for k, p in enumerate(group) for o, s in PRIMED_RESPONSES.get(p.axis, ())
            if well[k] and id(p) in responses and o in p.states and s in p.inputs and ("response", o, s) not in p.cache]
    if not jobs:
        return
    idx = np.array([k for k, _, _, _ in jobs])
    b = np.stack([np.asarray(p.inputs[s], dtype=complex) for _, p, _, s in jobs])
    z = np.linalg.solve(V[idx], b[..., None])[..., 0]
    rows = np.stack([V[k, p.states.index(o), :] for k, p, o, _ in jobs])      # c V for c the unit row of o
    r = rows * z
    G = (r[:, None, :] / (1j * w[None, :, None] - lam[idx][:, None, :])).sum(axis=2)
    for j, (_, p, o, s) in enumerate(jobs):
        p.cache[("response", o, s)] = G[j]


def pilot_paths(condition, gains, elements, command_gains=None, prefilters=None, pilot=None):
    """{axis: PilotPath} of one condition (its open-loop models, closed with ``gains``); each input
    column times its surface's command gain (``command_gains``: {surface: K_c}, default 1), and
    behind the prefilter of its surface where one is given (``prefilters``: {surface:
    (T_lead, T_lag) [s]}, :func:`with_prefilter`); ``pilot`` the pilot's side the paths carry."""
    from fcs_design.laws.closed_loop import build
    from fcs_design.laws.registry import LAWS

    out = {}
    for axis in ("longitudinal", "lateral"):
        model = getattr(condition.open_loop, axis)
        if model is None:
            continue
        loop = build(model, tuple(g for g in gains if LAWS[g].axis == model.axis), elements.at(condition.name))
        out[axis] = PilotPath(axis, tuple(loop.states), loop.matrix(gains),
                              {s: np.array(loop.pilot_column(s), dtype=float) * float((command_gains or {}).get(s, 1.0))
                               for s in loop.surfaces}, elements, pilot)
        for surface, (lead, lag) in (prefilters or {}).items():
            if surface in out[axis].inputs:
                out[axis] = with_prefilter(out[axis], surface, lead, lag)
    return out


def with_prefilter(path, surface, lead_s, lag_s):
    """The path with the pilot's command on ``surface`` through (T_lead s + 1)/(T_lag s + 1) first.

    One state x_f (named ``prefilter_<surface>``): x_f' = (δ − x_f)/T_lag and the command
    T_lead/T_lag δ + (1 − T_lead/T_lag) x_f (:class:`fcs_design.laws.elements.lead_lag.LeadLag`'s
    realisation), entering where the pilot's column entered. The other inputs do not reach it.

    >>> p = with_prefilter(PilotPath("lateral", ("p",), np.array([[-2.0]]), {"aileron": np.array([4.0])}),
    ...                    "aileron", 0.5, 0.1)
    >>> g = p.response("p", "aileron", np.array([3.0]))[0]
    >>> bool(abs(g - 4 / (3j + 2) * (0.5 * 3j + 1) / (0.1 * 3j + 1)) < 1e-12)
    True
    """
    b = np.asarray(path.inputs[surface], dtype=float)
    n = len(path.states)
    ratio = lead_s / lag_s
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = path.A
    A[:n, n] = b * (1.0 - ratio)
    A[n, n] = -1.0 / lag_s
    inputs = {k: np.append(np.asarray(v, dtype=float), 0.0) for k, v in path.inputs.items()}
    inputs[surface] = np.append(b * ratio, 1.0 / lag_s)
    return PilotPath(path.axis, tuple(path.states) + (f"prefilter_{surface}",), A, inputs, path.elements, path.pilot)
