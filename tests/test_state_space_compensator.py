"""The state_space loop element: a dynamic compensator closed by the loop builder, hand-worked."""

import numpy as np
import pytest

from fcs_design.design.lqg_ltr import residualise
from fcs_design.laws.closed_loop import LoopElements, build
from fcs_design.laws.elements import ELEMENT_KINDS, StateSpace
from fcs_design.laws.elements.state_space import matrices_tuple
from fcs_design.plant.linear_model import LinearModel

# a one-state "airframe" q' = a q + b δe; the compensator xc' = −c xc + y, u = k xc + d y (y = q)
a, b, c, k, d = -1.5, -4.0, 3.0, 0.7, 0.2
MODEL = LinearModel("longitudinal", ("q",), ("elevator",), np.array([[a]]), np.array([[b]]))


def _comp(points=None):
    return StateSpace("longitudinal", ("K_q",), ("elevator",),
                      points or (("C1", ((-c,),), ((1.0,),), ((k,),), ((d,),)),
                                 ("C2", ((-2 * c,),), ((1.0,),), ((k,),), ((d,),))))


def test_it_is_a_registered_element_kind_of_its_own_placement():
    assert ELEMENT_KINDS["state_space"] is StateSpace
    assert StateSpace.placement == "compensator"


def test_the_closed_loop_is_the_hand_worked_interconnection():
    elements = LoopElements(compensators=(_comp(),)).at("C1")
    loop = build(MODEL, ("K_q",), elements)
    assert loop.states == ("q", "compensator_lon_1")
    # q' = a q + b (K q + k xc + d q), xc' = −c xc + q
    K = 0.4
    np.testing.assert_allclose(loop.matrix({"K_q": K}), [[a + b * (K + d), b * k], [1.0, -c]], rtol=1e-14)
    # the open loop (what the check's root locus starts from): airframe and compensator apart
    np.testing.assert_allclose(loop.A, [[a, 0.0], [0.0, -c]])
    np.testing.assert_allclose(loop.disengaged().matrix({"K_q": 0.0}), loop.A)
    # the pilot's command enters the airframe only (the compensator reads the measured q)
    np.testing.assert_allclose(loop.input_matrix(), [[b], [0.0]])


def test_broken_at_the_surface_the_return_ratio_is_the_compensators_times_the_airframes():
    loop = build(MODEL, ("K_q",), LoopElements(compensators=(_comp(),)).at("C1"))
    A, B, C = loop.broken_loop({"K_q": 0.0}, "elevator")
    for w in (0.1, 1.0, 10.0):
        s = 1j * w
        L = complex((C @ np.linalg.solve(s * np.eye(2) - A, B))[0, 0])
        # the loop adds u = (d + k/(s + c)) y with y = b/(s − a) u: L = −(d + k/(s + c)) b/(s − a)
        assert abs(L - (-(d + k / (s + c)) * b / (s - a))) < 1e-12


def test_each_condition_gets_its_own_matrices_and_a_scheduled_one_is_never_built_unresolved():
    elements = LoopElements(compensators=(_comp(),))
    assert build(MODEL, ("K_q",), elements.at("C2")).A[1, 1] == -2 * c
    with pytest.raises(ValueError, match="scheduled over 2 conditions"):
        build(MODEL, ("K_q",), elements)
    with pytest.raises(KeyError, match="no matrices for condition 'C9'"):
        elements.at("C9")
    assert not elements.ideal and LoopElements().at("C1") == LoopElements()


def test_residualising_keeps_the_slow_poles_and_the_dc_gain():
    rng = np.random.default_rng(7)
    T = rng.normal(size=(4, 4))
    A = T @ np.diag([-0.5, -2.0, -3e3, -1e4]) @ np.linalg.inv(T)
    B, C, D = rng.normal(size=(4, 2)), rng.normal(size=(3, 4)), np.zeros((3, 2))
    Ar, Br, Cr, Dr, removed = residualise(A, B, C, D, 100.0)
    assert Ar.shape == (2, 2)
    np.testing.assert_allclose(sorted(np.linalg.eigvals(Ar).real), [-2.0, -0.5], rtol=1e-8)
    np.testing.assert_allclose(sorted(abs(removed)), [3e3, 1e4], rtol=1e-8)

    def H(A_, B_, C_, D_, s):
        return C_ @ np.linalg.solve(s * np.eye(A_.shape[0]) - A_, B_) + D_
    np.testing.assert_allclose(H(Ar, Br, Cr, Dr, 0.0), H(A, B, C, D, 0.0), rtol=1e-9, atol=1e-12)
    # at 1 rad/s the fast modes' own response is a 1e-3 part
    full, reduced = H(A, B, C, D, 1j), H(Ar, Br, Cr, Dr, 1j)
    assert np.max(np.abs(full - reduced)) < 2e-3 * np.max(np.abs(full))


def test_its_record_holds_every_conditions_matrices():
    rec = _comp().record()
    assert rec["kind"] == "state_space" and rec["order"] == 1
    assert rec["conditions"]["C2"] == {"A": [[-2 * c]], "B": [[1.0]], "C": [[k]], "D": [[d]]}
    assert matrices_tuple(np.eye(2)) == ((1.0, 0.0), (0.0, 1.0))
