"""Tests for fcs_design.plant.state_space_input: user models to canonical states."""

import math

import numpy as np
import pytest

from fcs_design.errors import InputError
from fcs_design.plant.state_space_input import SPEED_UNITS, CanonicalModel, body_to_stability, to_canonical

from report_matrices import SEED_C1_LAT, SEED_C1_LONG

# M 0.8 at 5000 m: speed of sound 320.5 m/s.
U0_MPS = 0.8 * 320.5

# Etkin & Reid (1996) Sec. 6.2, B747 at 40 000 ft: states [Δu, w, q, Δθ] in ft/s.
B747_LONG = [[-0.006868, 0.01395, 0.0, -32.2],
             [-0.09055, -0.3151, 773.98, 0.0],
             [0.0001187, -0.001026, -0.4285, 0.0],
             [0.0, 0.0, 1.0, 0.0]]


def _sorted_eigenvalues(A):
    values = np.linalg.eigvals(A)
    return values[np.lexsort((values.imag, values.real))]


def test_speed_units_are_metres_per_second():
    assert SPEED_UNITS["m/s"] == 1.0
    assert SPEED_UNITS["ft/s"] == 0.3048
    assert SPEED_UNITS["kt"] == pytest.approx(0.514444, rel=1e-6)
    assert SPEED_UNITS["km/h"] == pytest.approx(1 / 3.6)


def test_canonical_names_only_rescale_u():
    model = to_canonical("longitudinal", ("u", "alpha", "q", "theta"), SEED_C1_LONG,
                         airspeed_mps=U0_MPS)
    assert isinstance(model, CanonicalModel)
    assert model.states == ("u", "alpha", "q", "theta")
    # u is Δu in m/s, so only the Δu/U0 scaling applies.
    expected = SEED_C1_LONG.copy()
    expected[0, 1:] *= 1 / U0_MPS
    expected[1:, 0] *= U0_MPS
    np.testing.assert_allclose(model.A, expected, rtol=1e-14)
    assert model.B is None and model.inputs == ()


def test_eigenvalues_are_preserved():
    model = to_canonical("longitudinal", ("theta", "w", "u", "q"),
                         np.array(B747_LONG)[np.ix_([3, 1, 0, 2], [3, 1, 0, 2])],
                         airspeed_mps=774 * 0.3048, speed_unit="ft/s")
    np.testing.assert_allclose(_sorted_eigenvalues(model.A), _sorted_eigenvalues(B747_LONG),
                               rtol=1e-10)
    lateral = [[-0.0558, 0.0, -774.0, 32.2],
               [-0.003865, -0.4342, 0.4136, 0.0],
               [0.001086, -0.006112, -0.1458, 0.0],
               [0.0, 1.0, 0.0, 0.0]]
    model = to_canonical("lateral", ("v", "p", "r", "phi"), lateral,
                         airspeed_mps=450, speed_unit="kt")
    np.testing.assert_allclose(_sorted_eigenvalues(model.A), _sorted_eigenvalues(lateral),
                               rtol=1e-10)


@pytest.mark.parametrize("speed_unit", sorted(SPEED_UNITS))
def test_permuted_w_based_seed_model_round_trips(speed_unit):
    # Build the user's model from the canonical one: states (θ, w, q, u) with
    # w and u in speed_unit, x_user = T^-1 x_canonical, A_user = T^-1 A_c T.
    user_states = ("theta", "w", "q", "u")
    trim_speed = U0_MPS / SPEED_UNITS[speed_unit]
    canonical_of = {"u": 0, "w": 1, "q": 2, "theta": 3}
    scale = {"u": 1 / trim_speed, "w": 1 / trim_speed, "q": 1.0, "theta": 1.0}
    T = np.zeros((4, 4))
    for column, name in enumerate(user_states):
        T[canonical_of[name], column] = scale[name]
    T_inv = np.linalg.inv(T)
    B_canonical = np.array([[0.0, 0.01], [-0.12, 0.0], [-14.8, 0.0], [0.0, 0.0]])
    A_user = T_inv @ SEED_C1_LONG @ T
    B_user = T_inv @ B_canonical

    model = to_canonical("longitudinal", user_states, A_user, B_user,
                         inputs=("elevator", "throttle"), airspeed_mps=U0_MPS,
                         speed_unit=speed_unit)
    np.testing.assert_allclose(model.A, SEED_C1_LONG, rtol=0, atol=1e-12)
    np.testing.assert_allclose(model.B, B_canonical, rtol=0, atol=1e-12)
    np.testing.assert_allclose(model.transform, T, rtol=1e-15)
    assert model.inputs == ("elevator", "throttle")
    x_user = np.array([0.02, 3.0, 0.1, -2.0])
    np.testing.assert_allclose(model.transform @ x_user, T @ x_user)


def test_lateral_v_based_model_round_trips():
    user_states = ("v", "p", "r", "phi")
    trim_speed = U0_MPS / SPEED_UNITS["ft/s"]
    T = np.zeros((4, 4))
    T[0, 0], T[2, 1], T[3, 2], T[1, 3] = 1 / trim_speed, 1.0, 1.0, 1.0
    A_user = np.linalg.inv(T) @ SEED_C1_LAT @ T
    model = to_canonical("lateral", user_states, A_user, B=[0.0, -10.0, 0.5, 0.0],
                         airspeed_mps=U0_MPS, speed_unit="ft/s")
    np.testing.assert_allclose(model.A, SEED_C1_LAT, rtol=0, atol=1e-12)
    assert model.states == ("beta", "phi", "p", "r")
    # A 1-D B is one input column, named by default.
    np.testing.assert_allclose(model.B[:, 0], [0.0, 0.0, -10.0, 0.5])
    assert model.inputs == ("input_0",)


def test_beta_based_lateral_needs_no_airspeed():
    model = to_canonical("lateral", ("beta", "p", "r", "phi"), np.eye(4))
    np.testing.assert_allclose(model.transform @ [1, 2, 3, 4], [1, 4, 2, 3])


def test_errors_are_input_errors_with_a_field():
    with pytest.raises(InputError) as info:
        to_canonical("vertical", ("u", "alpha", "q", "theta"), np.eye(4), airspeed_mps=100)
    assert info.value.field == "axis"
    assert "\n" not in str(info.value)


GOOD_LONG = ("u", "alpha", "q", "theta")


@pytest.mark.parametrize("kwargs, message", [
    (dict(axis="vertical"), "expected axis 'longitudinal' or 'lateral', got 'vertical'"),
    (dict(states=("u", "alpha", "q", "pitch")), "got 'pitch'"),
    (dict(states=("u", "alpha", "p", "theta")), "got 'p'"),
    (dict(states=("u", "alpha", "q", "q")), "q repeated"),
    (dict(states=("u", "alpha", "w", "theta")), "exactly one of 'alpha' or 'w'"),
    (dict(states=("u", "alpha", "q")), "missing 'theta'"),
    (dict(states=("alpha", "q", "theta")), "missing 'u'"),
    (dict(states=("u", "q", "theta", "u")), "u repeated"),
    (dict(states="u alpha q theta"), "sequence of 4 state names"),
    (dict(A=np.eye(3)), r"expected A of shape \(4, 4\)"),
    (dict(A=np.ones((4, 5))), r"got \(4, 5\)"),
    (dict(A=np.full((4, 4), np.inf)), "finite numbers in A"),
    (dict(A=np.eye(4) * 1j), "real numbers in A"),
    (dict(A=[["a"] * 4] * 4), "numbers in A"),
    (dict(B=np.ones((3, 1))), r"B with 4 rows \(one per state\), got shape \(3, 1\)"),
    (dict(B=np.array([[np.nan], [0], [0], [0]])), "finite numbers in B"),
    (dict(B=np.ones((4, 2)), inputs=("elevator",)), "expected 2 input names"),
    (dict(B=np.ones((4, 2)), inputs=("elevator", "elevator")), "elevator repeated"),
    (dict(inputs=("elevator",)), "no input names without B"),
    (dict(speed_unit="mph"), "expected speed_unit one of"),
    (dict(airspeed_mps=0.0), "expected airspeed_mps > 0, got 0.0"),
    (dict(airspeed_mps=-5), "expected airspeed_mps > 0"),
    (dict(airspeed_mps=float("nan")), "expected airspeed_mps > 0"),
    (dict(airspeed_mps=None), "expected airspeed_mps"),
])
def test_bad_input_raises_value_error(kwargs, message):
    arguments = dict(axis="longitudinal", states=GOOD_LONG, A=np.eye(4), B=None,
                     inputs=None, airspeed_mps=200.0, speed_unit="m/s")
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=message) as info:
        to_canonical(**arguments)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("states, message", [
    (("beta", "v", "p", "r"), "exactly one of 'beta' or 'v'"),
    (("beta", "p", "r", "theta"), "got 'theta'"),
    (("beta", "p", "r"), "missing 'phi'"),
])
def test_bad_lateral_states(states, message):
    with pytest.raises(ValueError, match=message):
        to_canonical("lateral", states, np.eye(len(states)), airspeed_mps=200.0)


# Every refusal names its field, and its line is the whole message (written against the plant
# mutation part's survivors: a field name or a message part changed was seen by no test).
REFUSALS = [
    (dict(axis="vertical"), "axis", "expected axis 'longitudinal' or 'lateral', got 'vertical'"),
    (dict(states="u alpha q theta"), "states", "expected a sequence of 4 state names, got 'u alpha q theta'"),
    (dict(states=("u", "alpha", "q", "pitch")), "states",
     "expected longitudinal state names from ['alpha', 'q', 'theta', 'u', 'w'], got 'pitch'"),
    (dict(states=("u", "alpha", "q", "q")), "states", "expected each state once, got q repeated"),
    (dict(states=("u", "alpha", "w", "theta")), "states",
     "expected exactly one of 'alpha' or 'w' (both give alpha), got both"),
    (dict(states=("u", "alpha", "q")), "states",
     "expected longitudinal states ('u', 'alpha', 'q', 'theta') (speed forms allowed), missing 'theta'; "
     "got ('u', 'alpha', 'q')"),
    (dict(states=("alpha", "q")), "states",
     "expected longitudinal states ('u', 'alpha', 'q', 'theta') (speed forms allowed), missing 'u', 'theta'; "
     "got ('alpha', 'q')"),
    (dict(A=np.eye(3)), "A", "expected A of shape (4, 4) for the 4 states, got (3, 3)"),
    (dict(A=np.eye(4) * 1j), "A", "expected real numbers in A, got complex"),
    (dict(A=[["a"] * 4] * 4), "A", "expected numbers in A, got non-numeric entries"),
    (dict(A=np.ones((4, 4, 1))), "A", "expected a matrix for A, got 3 dimensions"),
    (dict(A=np.full((4, 4), np.inf)), "A", "expected finite numbers in A, got NaN or infinity"),
    (dict(B=np.ones((3, 1))), "B", "expected B with 4 rows (one per state), got shape (3, 1)"),
    (dict(B=np.array([[np.nan], [0], [0], [0]])), "B", "expected finite numbers in B, got NaN or infinity"),
    (dict(B=np.ones((4, 2)), inputs=("elevator",)), "inputs", "expected 2 input names (one per column of B), got 1"),
    (dict(B=np.ones((4, 2)), inputs=("elevator", 3)), "inputs", "expected input names as strings, got 3"),
    (dict(B=np.ones((4, 2)), inputs=("elevator", "elevator")), "inputs",
     "expected unique input names, got elevator repeated"),
    (dict(inputs=("elevator",)), "inputs", "expected no input names without B, got ('elevator',)"),
    (dict(speed_unit="mph"), "speed_unit", "expected speed_unit one of ['ft/s', 'km/h', 'kt', 'm/s'], got 'mph'"),
    (dict(airspeed_mps="fast"), "airspeed_mps", "expected a number, got 'fast'"),
    (dict(airspeed_mps=0.0), "airspeed_mps", "expected airspeed_mps > 0, got 0.0"),
    (dict(airspeed_mps=1e-3), None, None),                                   # any positive airspeed
    (dict(airspeed_mps=None), "airspeed_mps", "expected airspeed_mps (trim airspeed) to scale u, got None"),
    (dict(airspeed_mps=None, states=("u", "w", "q", "theta")), "airspeed_mps",
     "expected airspeed_mps (trim airspeed) to scale u, w, got None"),
    (dict(states=("q", "q", "theta", "theta")), "states", "expected each state once, got q, theta repeated"),
    (dict(states=("u", "q", "theta")), "states",
     "expected longitudinal states ('u', 'alpha', 'q', 'theta') (speed forms allowed), missing 'alpha' or 'w'; "
     "got ('u', 'q', 'theta')"),
    (dict(B=np.ones((4, 4)), inputs=("a", "a", "b", "b")), "inputs", "expected unique input names, got a, b repeated"),
    (dict(axes="wind"), "axes", "expected axes one of ['stability', 'body'], got 'wind'"),
    (dict(axes="body"), "trim_alpha_rad", "expected trim_alpha_rad (|alpha0| < 1 rad) with body axes, got None"),
    (dict(axes="body", trim_alpha_rad=1.0), "trim_alpha_rad",
     "expected trim_alpha_rad (|alpha0| < 1 rad) with body axes, got 1.0"),
    (dict(axes="body", trim_alpha_rad=-1.0), "trim_alpha_rad",
     "expected trim_alpha_rad (|alpha0| < 1 rad) with body axes, got -1.0"),
    (dict(axes="body", trim_alpha_rad=float("nan")), "trim_alpha_rad",
     "expected trim_alpha_rad (|alpha0| < 1 rad) with body axes, got nan"),
    (dict(axes="body", trim_alpha_rad=0.999), None, None),
]


@pytest.mark.parametrize("kwargs, field, line", REFUSALS, ids=[str(i) for i in range(len(REFUSALS))])
def test_every_refusal_names_its_field_in_one_line(kwargs, field, line):
    arguments = dict(axis="longitudinal", states=GOOD_LONG, A=np.eye(4), B=None,
                     inputs=None, airspeed_mps=200.0, speed_unit="m/s")
    arguments.update(kwargs)
    if field is None:
        assert to_canonical(**arguments).states == GOOD_LONG
        return
    with pytest.raises(InputError) as info:
        to_canonical(**arguments)
    assert info.value.field == field and str(info.value) == f"{field}: {line}"


def _rotation(c, s):
    return np.array([[c, -s], [s, c]])


@pytest.mark.parametrize("alpha0", [0.12, -0.3])
def test_a_body_axis_lateral_model_is_rotated_into_stability_axes(alpha0):
    """The seed's C1 lateral model in stability axes, written in body axes by the rotation of
    the rates about y (p_b = p cos α0 - r sin α0, r_b = p sin α0 + r cos α0), comes back."""
    from report_matrices import REPORT

    A_s, B_s = (np.asarray(m, dtype=float) for m in (REPORT["C1"]["A_lat"], REPORT["C1"]["B_lat"]))
    R = np.eye(4)
    R[2:, 2:] = _rotation(math.cos(alpha0), math.sin(alpha0))          # x_body = R x_stability
    A_b, B_b = R @ A_s @ R.T, R @ B_s
    model = to_canonical("lateral", ("beta", "phi", "p", "r"), A_b, B_b, inputs=("aileron", "rudder"),
                         axes="body", trim_alpha_rad=alpha0)
    np.testing.assert_allclose(model.A, A_s, atol=1e-12)
    np.testing.assert_allclose(model.B, B_s, atol=1e-12)
    np.testing.assert_allclose(model.transform, R.T, atol=1e-15)
    assert model.inputs == ("aileron", "rudder") and model.axis == "lateral"
    # the same model in stability axes is taken as it is
    same = to_canonical("lateral", ("beta", "phi", "p", "r"), A_b, B_b, trim_alpha_rad=alpha0)
    np.testing.assert_allclose(same.A, A_b, atol=0.0)


@pytest.mark.parametrize("alpha0", [0.1, -0.2])
def test_body_axis_speeds_are_rotated_into_the_speed_and_angle_of_attack(alpha0):
    """Longitudinally the body speeds (u, w) are the stability ones (ΔV, U0 Δα) rotated by α0
    (u = ΔV cos α0 - U0Δα sin α0, w = ΔV sin α0 + U0Δα cos α0); with α as a state, the body
    u is ΔV cos α0 - U0 sin α0 Δα."""
    from report_matrices import REPORT

    U0 = 236.0
    A_s, B_s = (np.asarray(m, dtype=float) for m in (REPORT["C1"]["A_long"], REPORT["C1"]["B_long"]))
    c, s = math.cos(alpha0), math.sin(alpha0)
    # canonical [ΔV/U0, α, q, θ] -> body [u, w, q, θ] in m/s
    R = np.diag([U0, U0, 1.0, 1.0])
    R[:2, :2] = U0 * _rotation(c, s)
    A_b, B_b = R @ A_s @ np.linalg.inv(R), R @ B_s.reshape(4, -1)
    model = to_canonical("longitudinal", ("u", "w", "q", "theta"), A_b, B_b, airspeed_mps=U0,
                         axes="body", trim_alpha_rad=alpha0)
    np.testing.assert_allclose(model.A, A_s, atol=1e-9)
    np.testing.assert_allclose(model.B, B_s.reshape(4, -1), atol=1e-9)
    np.testing.assert_allclose(model.transform, np.linalg.inv(R), atol=1e-12)
    # body u with α itself a state: [u, α, q, θ] = Q [ΔV/U0, α, q, θ]
    Q = np.eye(4)
    Q[0, 0], Q[0, 1] = U0 * c, -U0 * s
    A_a, B_a = Q @ A_s @ np.linalg.inv(Q), Q @ B_s.reshape(4, -1)
    model = to_canonical("longitudinal", ("u", "alpha", "q", "theta"), A_a, B_a, airspeed_mps=U0,
                         axes="body", trim_alpha_rad=alpha0)
    np.testing.assert_allclose(model.A, A_s, atol=1e-9)
    np.testing.assert_allclose(model.B, B_s.reshape(4, -1), atol=1e-9)
    np.testing.assert_allclose(model.transform, np.linalg.inv(Q), atol=1e-12)


def test_one_input_name_may_be_a_string():
    model = to_canonical("lateral", ("beta", "phi", "p", "r"), np.eye(4), np.ones(4), inputs="rudder")
    assert model.inputs == ("rudder",) and model.B.shape == (4, 1)


def test_body_to_stability_rotates_body_speeds_by_default():
    """Longitudinally the default is a body w speed: (u, w)/U0 rotated by α0 into (ΔV/U0, Δα)."""
    c, s = math.cos(0.2), math.sin(0.2)
    expected = np.eye(4)
    expected[:2, :2] = [[c, s], [-s, c]]
    np.testing.assert_allclose(body_to_stability("longitudinal", 0.2), expected, atol=1e-15)
    alpha_state = np.eye(4)
    alpha_state[0, :2] = [1.0 / c, s / c]
    np.testing.assert_allclose(body_to_stability("longitudinal", 0.2, w_speed=False), alpha_state, atol=1e-15)
