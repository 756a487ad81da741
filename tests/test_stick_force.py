"""The stick-force criteria: MIL-F-8785C 3.2.2.2.1 stick force per g (Table V) and the roll-control force (Table X)."""

import math

import numpy as np
import pytest

from fcs_design.commands import analyze
from fcs_design.laws.command import PilotAxis, PilotSide
from fcs_design.qualities.criteria import Evidence, registered_criterion
from fcs_design.qualities.criteria.stick_force import (LBF_N, stick_per_g, table_v_bounds_n_per_g,
                                                       table_x_max_n)
from fcs_design.qualities.pilot_paths import PilotPath
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec

from test_cli_bad_input import problem_file, run

U0, G = 250.0, 9.81
# a constant-speed short period (alpha, q) inside the four longitudinal states, theta a pure integrator
A2 = np.array([[-1.2, 1.0], [-8.0, -1.5]])
B2 = np.array([-0.15, -20.0])


def _path(k_q=0.0):
    """A longitudinal pilot path: u, alpha, q, theta, with a pitch-rate feedback delta_e = ... + k_q q."""
    A = np.zeros((4, 4))
    A[0, 0] = -0.02
    A[0, 3] = -0.04
    A[1:3, 1:3] = A2
    A[1:3, 2] += B2 * k_q
    A[3, 2] = 1.0
    b = np.array([0.0, *B2, 0.0])
    return PilotPath("longitudinal", ("u", "alpha", "q", "theta"), A, {"elevator": b})


def _q_ss(A, b):
    """q of the 2x2 steady state -A^-1 b by Cramer's rule (independent of the solver used)."""
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    return -(A[0, 0] * b[1] - A[1, 0] * b[0]) / det


def _spec(cls="IV", cat="A"):
    return FlyingQualitiesSpec(aircraft_class=cls, category=cat)


def test_table_v_shape_centerstick_and_wheel():
    lb = lambda x: tuple(v / LBF_N for v in x)
    # low n/alpha: 240/(n/alpha) capped at 28 lb/g; high n/alpha: the floor 56/(n_L - 1)
    mx, mn = (lb(b) for b in table_v_bounds_n_per_g("centerstick", 5.0, 7.33))
    assert mx[0] == pytest.approx(28.0) and mx[1] == pytest.approx(42.5) and mx[2] == pytest.approx(56.0)
    assert mn == pytest.approx((21.0 / 6.33, 3.0, 2.0))
    mx, _ = (lb(b) for b in table_v_bounds_n_per_g("centerstick", 100.0, 7.33))
    assert mx[0] == pytest.approx(56.0 / 6.33) and mx[1] == pytest.approx(85.0 / 6.33)
    mx, _ = (lb(b) for b in table_v_bounds_n_per_g("centerstick", 20.0, 7.33))
    assert mx[0] == pytest.approx(12.0)                     # 240/20 between the cap and the floor
    mx, mn = (lb(b) for b in table_v_bounds_n_per_g("wheel", 2.0, 3.0))
    assert mx == pytest.approx((120.0, 182.0, 240.0)) and mn == pytest.approx((17.5, 15.0, 10.0))
    for n_alpha in (1.0, 3.0, 10.0, 30.0, 100.0):           # each Level's band contains the better one's
        mx, mn = table_v_bounds_n_per_g("centerstick", n_alpha, 7.33)
        assert mx[0] <= mx[1] <= mx[2] and mn[0] >= mn[1] >= mn[2] and mn[0] < mx[0]


def test_table_x_rows():
    lb = lambda s, c="centerstick": tuple(round(v / LBF_N, 9) for v in table_x_max_n(c, s))
    assert lb(_spec("IV", "A")) == (20.0, 30.0, 35.0)
    assert lb(_spec("III", "B")) == (25.0, 30.0, 35.0)
    assert lb(_spec("I", "A"), "wheel") == (40.0, 60.0, 70.0)
    assert lb(_spec("I", "C"), "wheel") == (20.0, 60.0, 70.0)


def test_steady_pull_up_is_the_augmented_static_gain():
    n_per_rad, why = stick_per_g(_path(), U0, G)
    assert why is None
    assert n_per_rad == pytest.approx(U0 * _q_ss(A2, B2) / G, rel=1e-12)
    # a pitch-rate feedback (K_q > 0 damps for this elevator sign) lowers q per stick: more force per g
    k_q = 0.3
    A_cl = A2 + np.outer(B2, [0.0, k_q])
    n_fb, _ = stick_per_g(_path(k_q), U0, G)
    assert n_fb == pytest.approx(U0 * _q_ss(A_cl, B2) / G, rel=1e-12)
    assert abs(n_fb) < abs(n_per_rad)


def test_an_integrator_or_an_unstable_loop_is_said_not_graded():
    p = _path()
    A = p.A.copy()
    A[1:3, 1:3] = [[-1.0, 1.0], [8.0, -1.0]]            # statically unstable at constant speed
    n, why = stick_per_g(PilotPath("longitudinal", p.states, A, p.inputs), U0, G)
    assert n is None and "not stable" in why


def _evidence(path_lon=None, path_lat=None, pilot=None, authority=None, n_alpha=20.0):
    paths = {k: v for k, v in (("longitudinal", path_lon), ("lateral", path_lat)) if v is not None}
    return Evidence(n_alpha_g_per_rad=n_alpha, pilot_paths=paths, pilot=pilot, authority=authority,
                    airspeed_mps=U0, gravity_mps2=G)


def test_stick_force_per_g_graded_with_its_level_and_margin():
    criterion = registered_criterion("stick_force_per_g")
    spec = _spec()
    no = criterion.evaluate(_evidence(_path(), pilot=PilotSide()), spec)
    assert no.level is None and "no stick-force gradient declared" in no.note
    n_per_deg = abs(U0 * _q_ss(A2, B2) / G) * math.pi / 180.0
    maxima, minima = table_v_bounds_n_per_g("centerstick", 20.0, 7.33)
    for gradient, level in ((0.5 * (maxima[0] + minima[0]) * n_per_deg, 1), (1.1 * maxima[1] * n_per_deg, 3),
                            (0.9 * minima[1] * n_per_deg, 3)):
        pilot = PilotSide((PilotAxis("pitch", "elevator", None, gradient),))
        evidence = _evidence(_path(), pilot=pilot)
        g = criterion.evaluate(evidence, spec)
        v = criterion.graded_values(evidence, g, spec)
        assert v["stick_force_per_g_n_per_g"] == pytest.approx(gradient / n_per_deg)
        assert g.level == level, (gradient, g)
        worst = min(c.margin for c in g.checks)
        assert g.margin == pytest.approx(worst) and (worst > 0) == (level == 1)
    # the declared controller and n_L move the bounds
    pilot = PilotSide((PilotAxis("pitch", "elevator", None, 1.0, controller="wheel", limit_load_factor_g=3.0),))
    v = criterion.graded_values(_evidence(_path(), pilot=pilot), None, spec)
    assert v["level1_min_n_per_g"] == pytest.approx(17.5 * LBF_N) and v["limit_load_factor_g"] == 3.0


def _roll_path(tau=0.5, l_da=20.0):
    """phi' = p, p' = -p/tau + L_da da: phi(t) = L_da da tau (t - tau (1 - exp(-t/tau)))."""
    A = np.array([[0.0, 1.0], [0.0, -1.0 / tau]])
    return PilotPath("lateral", ("phi", "p"), A, {"aileron": np.array([0.0, l_da])})


def _authority(t90, on_limit=0.0):
    return {"full_stick_roll": {"closed_loop": {"time_to_bank_s": {"90": t90},
                                                "surfaces": {"aileron": {"time_on_rate_limit_s": on_limit}}}}}


def test_roll_stick_force_is_the_stick_that_banks_in_time():
    criterion = registered_criterion("roll_stick_force")
    spec = _spec()                            # Class IV A: 90 deg in 1.3 s at Level 1 (unverified row)
    pilot = PilotSide((PilotAxis("roll", "aileron", math.radians(20.0), 2.0),))
    tau, l_da, t1 = 0.5, 20.0, 1.3
    phi_full = l_da * math.radians(20.0) * tau * (t1 - tau * (1.0 - math.exp(-t1 / tau)))
    evidence = _evidence(path_lat=_roll_path(tau, l_da), pilot=pilot, authority=_authority(0.8))
    g = criterion.evaluate(evidence, spec)
    v = criterion.graded_values(evidence, g, spec)
    assert v["stick_fraction"] == pytest.approx(math.radians(90.0) / phi_full, rel=1e-9)
    assert v["roll_stick_force_n"] == pytest.approx(v["stick_fraction"] * 40.0) and v["full_stick_force_n"] == 40.0
    assert g.level == 1 and g.margin == pytest.approx(1.0 - v["roll_stick_force_n"] / (20.0 * LBF_N))
    # full stick too slow in the flown roll: full stick's force, said to be less than the need
    g = criterion.evaluate(_evidence(path_lat=_roll_path(tau, l_da), pilot=pilot, authority=_authority(1.6)), spec)
    assert "does not bank" in g.note and g.checks[0].value == pytest.approx(40.0)
    heavy = PilotSide((PilotAxis("roll", "aileron", math.radians(20.0), 6.0),))
    g = criterion.evaluate(_evidence(path_lat=_roll_path(tau, l_da), pilot=heavy, authority=_authority(0.8, 0.1)), spec)
    assert g.level == 1 and "lower bound" in g.note
    assert criterion.evaluate(_evidence(path_lat=_roll_path(), pilot=PilotSide(), authority=_authority(0.8)),
                              spec).level is None


BAD = {
    "controller unknown": ({"pitch": {"controller": "joystick"}},
                           "pilot.pitch.controller: expected one of centerstick, wheel, got 'joystick'"),
    "controller on yaw": ({"yaw": {"controller": "wheel"}}, "pilot.yaw.controller: expected no controller on yaw"),
    "n_L too low": ({"pitch": {"limit_load_factor_g": 1.0}},
                    "pilot.pitch.limit_load_factor_g: expected 1 < limit_load_factor_g <= 15 g, got 1"),
    "n_L not a number": ({"pitch": {"limit_load_factor_g": "high"}}, "pilot.pitch.limit_load_factor_g: expected a finite number"),
    "n_L on roll": ({"roll": {"limit_load_factor_g": 7.0}}, "pilot.roll.limit_load_factor_g: expected on pitch only"),
    "gradient negative": ({"pitch": {"stick_force_gradient_n_per_deg": -2.0}},
                          "pilot.pitch.stick_force_gradient_n_per_deg: expected 0 < stick_force_gradient_n_per_deg"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_stick_force_fields_exit_2_with_one_line(case, tmp_path, capsys):
    pilot, message = BAD[case]
    path = problem_file(tmp_path, lambda d: d.update({"pilot": pilot}))
    out_dir = tmp_path / "out"
    code, out, err = run(analyze, [path, "--out", out_dir], capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "p.yaml" in lines[0] and message in lines[0], err
    assert "Traceback" not in err and not out_dir.exists()
