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
        # every fourth rate limit out of reach below 300 rad/s: no onset, as olop says
        jobs.append((p, surface, 1e6 if k % 4 == 3 else 0.5 + 0.1 * k, 0.3, 0.0 if k % 3 == 0 else 0.7, att))
    many = olop_many(jobs, FREQUENCIES_RADPS)
    assert many == [olop(*job, FREQUENCIES_RADPS) for job in jobs]
    assert sum(m[0] is None for m in many) == len(jobs) // 4
    assert all(m[0] is not None and np.isfinite(m[1]) for k, m in enumerate(many) if k % 4 != 3)


def test_prime_paths_leaves_an_ill_conditioned_path_to_its_own_solves():
    A = np.array([[-1.0, 1.0], [0.0, -1.0]])          # a Jordan block: eigenvectors parallel
    p = PilotPath("lateral", ("phi", "p"), A, {"aileron": np.array([0.0, 1.0])})
    prime_paths([p])
    assert ("response", "phi", "aileron") not in p.cache
    g = p.response("phi", "aileron", FREQUENCIES_RADPS)
    s = 1j * FREQUENCIES_RADPS
    assert np.allclose(g, 1.0 / (s + 1.0) ** 2, rtol=1e-9)


class _Actuator:
    rate_limit_radps, natural_frequency_radps, position_limit_rad = 1.2, None, 0.35


class _Elements:
    def actuator(self, surface):
        return _Actuator()


@pytest.mark.parametrize("seed", [2, 3])
def test_olop_measure_many_equals_measure_per_condition(seed):
    """What grade_loop_criteria primes (paths and OLOP in blocks) is what each condition computes alone."""
    from fcs_design.qualities.criteria import Evidence, registered_criterion

    crit = registered_criterion("olop")
    paths = _paths(seed=seed, k=6)
    elements = _Elements()
    sets = [{"longitudinal": _with(paths[2 * k], elements), "lateral": _with(paths[2 * k + 1], elements)}
            for k in range(6)]
    alone = [crit.measure(Evidence(*([None] * 8), {a: _fresh(p) for a, p in ps.items()}), elements) for ps in sets]
    prime_paths([p for ps in sets for p in ps.values()])
    crit.measure_many(sets)
    batched = [ps["longitudinal"].cache["olop"] for ps in sets]
    assert batched == alone
    assert any(v is not None for m in batched for k, v in m.items() if k.endswith("onset_frequency_radps"))


def _with(p, elements):
    return PilotPath(p.axis, p.states, p.A, p.inputs, elements)
