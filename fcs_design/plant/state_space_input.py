"""Bring-your-own state-space model: convert named states to the canonical form.

Models from papers, other tools or a simulator's linearisation come with their
own state order and units. This module maps them onto the package's canonical
rigid-body states (see :mod:`fcs_design.qualities.modes`):

* longitudinal ``("u", "alpha", "q", "theta")``: Δu/U0 [-], α [rad], q [rad/s], θ [rad];
* lateral ``("beta", "phi", "p", "r")``: β [rad], φ [rad], p [rad/s], r [rad/s].

Accepted user states are, longitudinally, ``u`` (a speed perturbation in
``speed_unit``), ``alpha`` [rad] or ``w`` [``speed_unit``], ``q`` [rad/s] and
``theta`` [rad]; laterally ``beta`` [rad] or ``v`` [``speed_unit``], ``p`` and
``r`` [rad/s] and ``phi`` [rad]. The conversion is a permutation with a
diagonal scaling, x_c = T x_user, using the small-angle relations α = w/U0,
β = v/U0 and Δu/U0 = u/U0, so A_c = T A T⁻¹ and B_c = T B keep the eigenvalues.

Axes: the canonical states are stability axes (x along the trim velocity). A model
in body axes (``axes="body"``, a simulator's linearisation: JSBSim's p and r are
body rates) is rotated by the trim angle of attack α0 about y
(:func:`body_to_stability`): p_s = p cos α0 + r sin α0, r_s = -p sin α0 + r cos α0;
longitudinally the body speeds (u, w) rotate the same way into (ΔV, U0 Δα), and with
states (u, α) the body u is ΔV cos α0 - U0 sin α0 Δα. β, φ, q, θ are the same in both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fcs_design.errors import InputError, excerpt

__all__ = ["SPEED_UNITS", "AXES", "CanonicalModel", "to_canonical", "body_to_stability"]

# Metres per second per unit.
SPEED_UNITS = {"m/s": 1.0, "ft/s": 0.3048, "kt": 1852 / 3600, "km/h": 1 / 3.6}
#: The axes a user's rates and speeds are in: the canonical stability axes, or body axes.
AXES = ("stability", "body")

_CANONICAL_STATES = {
    "longitudinal": ("u", "alpha", "q", "theta"),
    "lateral": ("beta", "phi", "p", "r"),
}

# User state -> (canonical state, True if it is a speed to divide by U0).
_USER_STATES = {
    "longitudinal": {
        "u": ("u", True),
        "alpha": ("alpha", False),
        "w": ("alpha", True),
        "q": ("q", False),
        "theta": ("theta", False),
    },
    "lateral": {
        "beta": ("beta", False),
        "v": ("beta", True),
        "p": ("p", False),
        "r": ("r", False),
        "phi": ("phi", False),
    },
}


@dataclass(frozen=True)
class CanonicalModel:
    """A rigid-body model in canonical states.

    Attributes
    ----------
    axis : str
        ``"longitudinal"`` or ``"lateral"``.
    states : tuple of str
        The canonical state names, in the order of ``A``'s rows.
    A : numpy.ndarray
        Canonical state matrix (4 x 4).
    B : numpy.ndarray or None
        Canonical input matrix (4 x n_inputs), or None when none was given.
    inputs : tuple of str
        Input names as given (e.g. ``("elevator",)``); () when there is no B.
    transform : numpy.ndarray
        T (4 x 4) with x_canonical = T @ x_user.
    """

    axis: str
    states: tuple
    A: np.ndarray
    B: np.ndarray | None
    inputs: tuple
    transform: np.ndarray


def to_canonical(axis, states, A, B=None, inputs=None, airspeed_mps=None,
                 speed_unit="m/s", axes="stability", trim_alpha_rad=None):
    """Convert a user's rigid-body state-space model to canonical states.

    Parameters
    ----------
    axis : {"longitudinal", "lateral"}
        Which set of rigid-body states the model describes.
    states : sequence of str
        Names of the model's four states, in the order of ``A``'s rows, e.g.
        ``("u", "w", "q", "theta")`` or ``("beta", "p", "r", "phi")``.
    A : array_like, shape (4, 4)
        State matrix in the user's states and units.
    B : array_like, shape (4, m) or (4,), optional
        Input matrix; a 1-D array is one input column.
    inputs : sequence of str, optional
        One name per column of ``B``; defaults to ``input_0``, ``input_1``, ...
    airspeed_mps : float, optional
        Trim true airspeed U0 [m/s]. Needed when a state is a speed (``u``,
        ``w`` or ``v``), i.e. always for the longitudinal axis.
    speed_unit : {"m/s", "ft/s", "kt", "km/h"}, optional
        Unit of the speed states ``u``, ``w``, ``v``.
    axes : {"stability", "body"}, optional
        The axes of the user's rates and speeds; ``body`` needs ``trim_alpha_rad``.
    trim_alpha_rad : float, optional
        Trim angle of attack α0 [rad] between body and stability axes.

    Returns
    -------
    CanonicalModel
        The model in canonical states, with the transform that produced it.

    Raises
    ------
    ValueError
        (an :class:`fcs_design.errors.InputError`) on an unknown axis, unknown,
        duplicate or missing state names, both ``alpha`` and ``w`` (or ``beta``
        and ``v``), a matrix of the wrong shape, non-finite numbers, an input
        count not matching ``B``, an unknown ``speed_unit`` or a missing or
        non-positive airspeed.

    Examples
    --------
    Etkin & Reid's B747 at 40 000 ft (states Δu, w in ft/s, q, θ):

    >>> A = [[-0.006868, 0.01395, 0.0, -32.2],
    ...      [-0.09055, -0.3151, 773.98, 0.0],
    ...      [0.0001187, -0.001026, -0.4285, 0.0],
    ...      [0.0, 0.0, 1.0, 0.0]]
    >>> model = to_canonical("longitudinal", ("u", "w", "q", "theta"), A,
    ...                      airspeed_mps=774 * 0.3048, speed_unit="ft/s")
    >>> model.states
    ('u', 'alpha', 'q', 'theta')
    >>> round(float(model.A[2, 1]), 4)   # M_alpha = M_w * U0 [1/s^2]
    -0.7941
    """
    canonical, scales, source = _state_map(axis, states)
    if speed_unit not in SPEED_UNITS:
        raise InputError(
            f"expected speed_unit one of {sorted(SPEED_UNITS)}, got {excerpt(speed_unit)}",
            field="speed_unit",
        )
    if airspeed_mps is not None:
        try:
            airspeed = float(airspeed_mps)
        except (TypeError, ValueError):
            raise InputError(f"expected a number, got {excerpt(airspeed_mps)}",
                             field="airspeed_mps") from None
        if not np.isfinite(airspeed) or airspeed <= 0.0:
            raise InputError(f"expected airspeed_mps > 0, got {excerpt(airspeed_mps)}",
                             field="airspeed_mps")
    speed_states = [name for name in states if _USER_STATES[axis][name][1]]
    if speed_states and airspeed_mps is None:
        raise InputError(
            f"expected airspeed_mps (trim airspeed) to scale {', '.join(speed_states)}, "
            "got None",
            field="airspeed_mps",
        )

    A_user = _finite_matrix(A, "A")
    if A_user.shape != (4, 4):
        raise InputError(
            f"expected A of shape (4, 4) for the 4 states, got {A_user.shape}", field="A"
        )

    transform = np.zeros((4, 4))
    inverse = np.zeros((4, 4))
    if speed_states:
        trim_speed = float(airspeed_mps) / SPEED_UNITS[speed_unit]  # in speed_unit
    for row, (column, is_speed) in enumerate(zip(source, scales)):
        scale = 1.0 / trim_speed if is_speed else 1.0
        transform[row, column] = scale
        # Exact inverse of a scaled permutation, so a round trip is exact to rounding.
        inverse[column, row] = 1.0 / scale
    A_canonical = transform @ A_user @ inverse

    B_canonical = None
    input_names = ()
    if B is None:
        if inputs is not None:
            raise InputError(f"expected no input names without B, got {excerpt(inputs)}",
                             field="inputs")
    else:
        B_user = _finite_matrix(B, "B")
        if B_user.ndim == 1:
            B_user = B_user.reshape(-1, 1)
        if B_user.ndim != 2 or B_user.shape[0] != 4:
            raise InputError(
                f"expected B with 4 rows (one per state), got shape {B_user.shape}",
                field="B",
            )
        input_names = _input_names(inputs, B_user.shape[1])
        B_canonical = transform @ B_user

    if axes not in AXES:
        raise InputError(f"expected axes one of {list(AXES)}, got {excerpt(axes)}", field="axes")
    if axes == "body":
        if trim_alpha_rad is None or not np.isfinite(float(trim_alpha_rad)) or abs(float(trim_alpha_rad)) >= 1.0:
            raise InputError(f"expected trim_alpha_rad (|alpha0| < 1 rad) with body axes, got "
                             f"{excerpt(trim_alpha_rad)}", field="trim_alpha_rad")
        w_speed = axis == "longitudinal" and "w" in states
        S = body_to_stability(axis, float(trim_alpha_rad), w_speed)
        A_canonical = S @ A_canonical @ np.linalg.inv(S)
        B_canonical = None if B_canonical is None else S @ B_canonical
        transform = S @ transform
    return CanonicalModel(
        axis=axis,
        states=canonical,
        A=A_canonical,
        B=B_canonical,
        inputs=input_names,
        transform=transform,
    )


def body_to_stability(axis, trim_alpha_rad, w_speed=True):
    """S (4 x 4), canonical stability-axis states = S @ the same states in body axes.

    Lateral [β, φ, p, r]: (p, r) rotated by α0 about y. Longitudinal [u/U0, α, q, θ]:
    with a body w speed, (u, w)/U0 rotated into (ΔV/U0, Δα); with α itself a state,
    ΔV/U0 = (Δu_b/U0 + sin α0 Δα)/cos α0.

    Examples
    --------
    >>> S = body_to_stability("lateral", 0.1)
    >>> round(float(S[2, 2]), 6), round(float(S[2, 3]), 6), round(float(S[3, 2]), 6)
    (0.995004, 0.099833, -0.099833)
    """
    c, s = math.cos(trim_alpha_rad), math.sin(trim_alpha_rad)
    S = np.eye(4)
    if axis == "lateral":
        S[2, 2], S[2, 3], S[3, 2], S[3, 3] = c, s, -s, c
    elif w_speed:
        S[0, 0], S[0, 1], S[1, 0], S[1, 1] = c, s, -s, c
    else:
        S[0, 0], S[0, 1] = 1.0 / c, s / c
    return S


def _state_map(axis, states):
    """Check the names; return canonical states, speed flags and source columns."""
    if axis not in _CANONICAL_STATES:
        raise InputError(
            f"expected axis 'longitudinal' or 'lateral', got {excerpt(axis)}", field="axis"
        )
    if isinstance(states, str) or not hasattr(states, "__iter__"):
        raise InputError(f"expected a sequence of 4 state names, got {excerpt(states)}",
                         field="states")
    states = tuple(states)
    known = _USER_STATES[axis]
    for name in states:
        if name not in known:
            raise InputError(
                f"expected {axis} state names from {sorted(known)}, got {excerpt(name)}",
                field="states",
            )
    duplicates = sorted({name for name in states if states.count(name) > 1})
    if duplicates:
        raise InputError(
            f"expected each state once, got {', '.join(duplicates)} repeated",
            field="states",
        )
    canonical = _CANONICAL_STATES[axis]
    by_canonical = {}
    for column, name in enumerate(states):
        target = known[name][0]
        if target in by_canonical:
            other = states[by_canonical[target]]
            raise InputError(
                f"expected exactly one of {excerpt(other)} or {excerpt(name)} (both give {target}), "
                "got both",
                field="states",
            )
        by_canonical[target] = column
    missing = []
    for target in canonical:
        if target not in by_canonical:
            options = [name for name, (to, _) in known.items() if to == target]
            missing.append(" or ".join(repr(name) for name in options))
    if missing:
        raise InputError(
            f"expected {axis} states {canonical} (speed forms allowed), "
            f"missing {', '.join(missing)}; got {excerpt(states)}",
            field="states",
        )
    source = [by_canonical[target] for target in canonical]
    scales = [known[states[column]][1] for column in source]
    return canonical, scales, source


def _finite_matrix(values, name):
    array = np.asarray(values)
    if array.dtype.kind == "c":
        raise InputError(f"expected real numbers in {name}, got complex", field=name)
    try:
        array = array.astype(float)
    except (TypeError, ValueError):
        raise InputError(f"expected numbers in {name}, got non-numeric entries",
                         field=name) from None
    if array.ndim not in (1, 2):
        raise InputError(f"expected a matrix for {name}, got {array.ndim} dimensions",
                         field=name)
    if not np.all(np.isfinite(array)):
        raise InputError(f"expected finite numbers in {name}, got NaN or infinity",
                         field=name)
    return array


def _input_names(inputs, count):
    if inputs is None:
        return tuple(f"input_{k}" for k in range(count))
    if isinstance(inputs, str):
        inputs = (inputs,)
    names = tuple(inputs)
    if len(names) != count:
        raise InputError(
            f"expected {count} input names (one per column of B), got {len(names)}",
            field="inputs",
        )
    for name in names:
        if not isinstance(name, str):
            raise InputError(f"expected input names as strings, got {excerpt(name)}",
                             field="inputs")
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise InputError(f"expected unique input names, got {excerpt(', '.join(duplicates))[1:-1]} repeated",
                         field="inputs")
    return names
