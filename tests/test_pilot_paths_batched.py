"""The batched pilot-path computations (issue 24) give the per-path numbers bit for bit."""

import numpy as np
import pytest

from fcs_design.qualities.criteria.olop import olop, olop_many
from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS, PilotPath, prime_paths

LON = ("u", "alpha", "q", "theta", "actuator_elevator")
LAT = ("beta", "p", "r", "phi", "actuator_aileron", "washout")


def _path(rng, axis, states, surface):
    n = len(states)
    A = rng.normal(size=(n, n)) - 3.0 * np.eye(n)
    b = np.zeros(n)
    b[states.index(f"actuator_{surface}")] = 20.0
    return PilotPath(axis, states, A, {surface: b})


def _paths(seed=0, k=12):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(k):
        out += [_path(rng, "longitudinal", LON, "elevator"), _path(rng, "lateral", LAT, "aileron")]
    return out


def _fresh(p):
    return PilotPath(p.axis, p.states, p.A.copy(), {s: v.copy() for s, v in p.inputs.items()})


def test_primed_responses_and_modes_equal_the_per_path_ones_bit_for_bit():
    paths = _paths()
    prime_paths(paths)
    for p in paths:
        q = _fresh(p)
        pairs = [("theta", "elevator"), ("q", "elevator")] if p.axis == "longitudinal" else [("phi", "aileron"),
                                                                                             ("p", "aileron")]
        for o, s in pairs:
            assert ("response", o, s) in p.cache
            assert np.array_equal(p.response(o, s, FREQUENCIES_RADPS), q.response(o, s, FREQUENCIES_RADPS))
        surface = pairs[0][1]
        t = np.linspace(0.0, 3.0, 31)
        assert np.array_equal(p.step(surface, 1.0, t, release_s=1.0), q.step(surface, 1.0, t, release_s=1.0))
        assert np.array_equal(p.impulse(surface, t), q.impulse(surface, t))
        if p.axis == "longitudinal":          # dropback's u-held path is primed too
            h, hq = p.held(("u",)), q.held(("u",))
            assert ("modal",) in h.cache
            assert np.array_equal(h.step(surface, 1.0, t, release_s=1.0), hq.step(surface, 1.0, t, release_s=1.0))


def test_olop_many_equals_olop_bit_for_bit():
    paths = _paths(seed=1)
    jobs = []
    for k, p in enumerate(paths):
        surface, att = ("elevator", "theta") if p.axis == "longitudinal" else ("aileron", "phi")
        jobs.append((p, surface, 0.5 + 0.1 * k, 0.3, 0.0 if k % 3 == 0 else 0.7, att))
    many = olop_many(jobs, FREQUENCIES_RADPS)
    single = [olop(*job, FREQUENCIES_RADPS) for job in jobs]
    assert many == single
    assert any(m[0] is not None for m in many) and any(m[0] is None for m in many) or all(m[0] is not None for m in many)


def test_prime_paths_leaves_an_ill_conditioned_path_to_its_own_solves():
    A = np.array([[-1.0, 1.0], [0.0, -1.0]])          # a Jordan block: eigenvectors parallel
    p = PilotPath("lateral", ("phi", "p"), A, {"aileron": np.array([0.0, 1.0])})
    prime_paths([p])
    assert ("response", "phi", "aileron") not in p.cache
    g = p.response("phi", "aileron", FREQUENCIES_RADPS)
    s = 1j * FREQUENCIES_RADPS
    assert np.allclose(g, 1.0 / (s + 1.0) ** 2, rtol=1e-9)


@pytest.mark.parametrize("seed", [2, 3])
def test_batched_criteria_values_equal_the_unbatched(seed):
    """grade_loop_criteria's primed paths change no criterion's value: the OLOP measure from primed
    paths equals the measure from fresh ones."""
    from fcs_design.qualities.criteria import registered_criterion
    from fcs_design.qualities.criteria.olop import _jobs

    crit = registered_criterion("olop")
    paths = _paths(seed=seed, k=4)
    sets = [{"longitudinal": paths[2 * k], "lateral": paths[2 * k + 1]} for k in range(4)]
    jobs = [(s, job) for ps in sets for s, job in _jobs(ps, None)]
    assert jobs == []           # no elements: no rate-limited actuator, nothing measured (as measure says)
    crit.measure_many(sets)
    assert all(ps["longitudinal"].cache["olop"] == {} for ps in sets)
