"""Physics that hand-made mutants once slipped past (issue 23).

Each test checks one piece of physics by an independent route: the closed loop's own
eigenvalues, a bisection on the closed loop's stability, the airframe driven by the
deflection a response reports, a schedule's interpolation worked by hand, the neighbour
graph's definition. Each was shown to fail with its mutant applied by hand (the commit
message names them).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import fcs_design as fd
from fcs_design.qualities.margins import MIN_FREQUENCY_RADPS, loop_margins

from conftest import SEED_PROBLEM


def _ss(num, den):
    """(A, B, C) of num/den in controllable companion form (den monic, deg num < deg den)."""
    den = np.asarray(den, dtype=float)
    num = np.asarray(num, dtype=float) / den[0]
    den = den / den[0]
    n = len(den) - 1
    num = np.concatenate([np.zeros(n - len(num)), num])
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = -den[:0:-1]
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    C = num[::-1].reshape(1, n)
    return A, B, C


# -- the margins: where they are graded, and which crossing counts ------------------------

def test_margins_start_at_006_hz_which_is_0377_rads():
    """MIL-F-9490D's 0.06 Hz is 2π·0.06 = 0.377 rad/s: a crossover at 0.2 rad/s is below it.

    L = k/(s + 0.01)² crosses |L| = 1 at ω ≈ √k with almost all of its 180° lag used:
    k = 0.04 crosses at 0.2 rad/s (0.032 Hz, not graded), k = 0.25 at 0.5 rad/s
    (0.080 Hz, graded, and its 2° phase margin fails).
    """
    den = np.polymul([1.0, 0.01], [1.0, 0.01])
    below = loop_margins(*_ss([0.04], den), "pitch", "elevator")
    assert below.crossovers_radps == () and below.phase_margin_deg is None and below.ok
    above = loop_margins(*_ss([0.25], den), "pitch", "elevator")
    [wc] = above.crossovers_radps
    assert wc == pytest.approx(math.sqrt(0.25 - 0.01 ** 2), rel=1e-6)        # 0.25/(ω² + 0.01²) = 1
    pm = 180.0 - 2.0 * math.degrees(math.atan(wc / 0.01))
    assert above.phase_margin_deg == pytest.approx(pm, abs=1e-3) and not above.ok
    assert MIN_FREQUENCY_RADPS == pytest.approx(0.377, abs=1e-3)


def test_gain_reduction_margin_is_the_first_crossing_met_as_the_gain_falls():
    """An unstable airframe whose loop crosses −180° at three gains below 1.

    L = 2·(6.25/9)(s² + 4.2 s + 9)/((s − 1)(s² + 0.25 s + 6.25)): a lightly damped mode
    adds two phase crossings to the one at ω = 0. Lowering the gain from 1, the closed
    loop first goes unstable at the largest of the three factors (found here by bisection
    on the closed loop's eigenvalues): that is the margin, about −2.2 dB, short of the
    −6 dB required -- not the most remote crossing (−11 dB), which would pass.
    """
    num = 2.0 * 6.25 / 9.0 * np.array([1.0, 4.2, 9.0])
    den = np.polymul([1.0, -1.0], [1.0, 0.25, 6.25])
    A, B, C = _ss(num, den)

    def stable(g):
        return np.max(np.linalg.eigvals(A - g * B @ C).real) < 0.0

    assert stable(1.0)
    grid = np.linspace(1.0, 0.0, 2001)
    first = next(i for i, g in enumerate(grid) if not stable(g))
    hi, lo = grid[first - 1], grid[first]                   # stable at hi, unstable at lo
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        hi, lo = (mid, lo) if stable(mid) else (hi, mid)
    m = loop_margins(A, B, C, "pitch", "elevator")
    assert m.unstable_poles == 1
    assert m.gain_reduction_margin_db == pytest.approx(20.0 * math.log10(hi), abs=1e-3)
    assert -3.0 < m.gain_reduction_margin_db < -1.5
    assert not m.ok and any("gain-reduction margin" in f for f in m.failures)


# -- the designer: the polynomial it matches, and what max_margin maximises ---------------

@pytest.fixture(scope="module")
def seed():
    return fd.load_problem(SEED_PROBLEM)


def test_designed_lateral_modes_are_the_closed_loops_eigenvalues(seed, monkeypatch):
    """The designer matches the closed loop's characteristic polynomial to the one of the
    modes it claims (ζd, ωd, 1/T_R, λs): those modes are np.poly's roots of the closed loop.
    """
    from fcs_design.design import pole_matching

    solved = []
    solve = pole_matching._Structure.solve

    def recording(self, plants, *args, **kwargs):
        result = solve(self, plants, *args, **kwargs)
        solved.append((self, plants))
        return result

    monkeypatch.setattr(pole_matching._Structure, "solve", recording)
    design = fd.solve(seed)
    assert design.all_level1
    structure, plants = solved[-1]
    zeta, omega, roll, spiral = (np.asarray(structure.opti.value(v)).reshape(-1)
                                 for v in structure.axis_parts["lateral"]["modal"])
    for i, name in enumerate(plants.names):
        claimed = np.poly([-roll[i], spiral[i], *np.roots([1.0, 2.0 * zeta[i] * omega[i], omega[i] ** 2])])
        closed = np.poly(design.to_statespace(name, "lateral").A)
        np.testing.assert_allclose(claimed, closed, rtol=1e-6, atol=1e-8, err_msg=name)
        assert -roll[i] == pytest.approx(min(np.linalg.eigvals(design.to_statespace(name, "lateral").A).real),
                                         rel=1e-6)


def test_max_margin_moves_the_design_away_from_the_level1_boundary(seed):
    """min_effort leaves the Dutch roll's damping on its bound (0.19 + the 10 % design
    margin = 0.209); max_margin, maximising the worst normalised margin, lifts it clear."""
    def worst_dutch_damping(objective):
        d = fd.solve(dataclasses.replace(seed, design=dataclasses.replace(seed.design, objective=objective)))
        assert d.all_level1
        return min(m.dutch_roll.damping_ratio for m in d.closed_loop.values())

    effort, margin = worst_dutch_damping("min_effort"), worst_dutch_damping("max_margin")
    assert effort == pytest.approx(0.19 * 1.1, abs=1e-4)
    assert margin > effort + 0.03


# -- the time responses: the surface an ideal loop reports is the one that flew ----------

@pytest.mark.parametrize("manoeuvre", ["pitch_pulse", "rudder_doublet"])
def test_an_ideal_surface_deflection_is_what_drives_the_airframe(seed, manoeuvre):
    """Without an actuator the surface is the pilot's command plus Σ K·y; the airframe
    states of the response obey ẋ = A x + B δ with that δ (A, B: the open-loop airframe)."""
    from fcs_design.laws.closed_loop import IDEAL
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.time_response import MANOEUVRES, condition_responses

    analysis = analyze_problem(seed)
    gains = {c.name: {"K_q": 0.3, "K_p": 0.1, "K_r": 0.4} for c in analysis.conditions}
    [m] = [m for m in MANOEUVRES if m.name == manoeuvre]
    closed = condition_responses(analysis, gains, IDEAL, (m,))[m.name]["closed_loop"]
    t = closed.time_s
    dt = t[1] - t[0]
    # away from the command's jumps, central differences of RK4 states are O(dt²)
    smooth = np.ones(len(t), dtype=bool)
    for jump in (0.0, m.duration_s, 2.0 * m.duration_s):
        smooth &= np.abs(t - jump) > 2.5 * dt
    smooth[[0, -1]] = False
    for row, c in enumerate(analysis.conditions):
        model = getattr(c.open_loop, m.axis)
        x = np.stack([closed.states[s][row] for s in model.states])
        delta = np.stack([closed.surfaces[s].deflection_rad[row] for s in model.inputs])
        moved = [s for s in model.inputs if np.any(delta[model.inputs.index(s)] != 0.0)]
        assert len(moved) == len(model.inputs), moved      # the dampers deflect every surface
        xdot = np.gradient(x, t, axis=1)
        expected = model.A @ x + model.B @ delta
        scale = np.max(np.abs(expected), axis=1, keepdims=True)
        assert np.max(np.abs(xdot - expected)[:, smooth] / scale) < 1e-2, c.name


# -- the equivalent systems: a delay of Level 2 makes the fit Level 2 ----------------------

@pytest.fixture(scope="module")
def delayed_full():
    """seed_fighter_full's designed gains, flown with 0.06 s of transport delay (Padé)."""
    from fcs_design.design.verify import check_condition
    from fcs_design.qualities.flying_qualities import level_bounds

    problem = fd.load_problem("problems/seed_fighter_full.yaml")
    design = fd.solve(problem)
    elements = dataclasses.replace(problem.loop, delay_s=0.06)
    c = next(c for c in design.outcome.analysis.conditions if c.name == "C1")
    check = check_condition("C1", c.open_loop.longitudinal, c.open_loop.lateral, design.gains["C1"],
                            problem.flying_qualities, elements)
    return check.closed_loop, problem.flying_qualities, level_bounds(problem.flying_qualities, 1)


@pytest.mark.parametrize("roll_form", ["first_order", "dutch_roll"])
def test_an_equivalent_delay_of_level2_makes_the_roll_fit_level2(delayed_full, roll_form):
    """MIL-F-8785C 3.5.3 (equivalent delay: Level 1 ≤ 0.10 s, Level 2 ≤ 0.20 s): the roll
    modes are Level 1, and so is the fit's roll time constant, but the fit's delay (0.06 s
    + the actuator's lag: 0.11-0.15 s) is Level 2, and so is the fit's grade."""
    from fcs_design.qualities.equivalent_systems import condition_equivalents

    modal, spec, level1 = delayed_full
    roll = condition_equivalents(modal, spec, roll_form=roll_form).roll
    assert roll.form == roll_form
    assert modal.grade.roll_subsidence.level == 1
    assert roll.roll_time_constant_s <= level1.roll_time_constant_max_s
    assert 0.10 < roll.delay_s <= 0.20 and roll.delay_level == 2
    if roll_form == "dutch_roll":
        assert modal.grade.dutch_roll.level == 1
        assert roll.roll_level == 1 and roll.dutch_roll_level == 1
    assert roll.level == 2 and roll.modal_level == 1 and not roll.levels_agree


# -- the schedule and the envelope's neighbours --------------------------------------------

def test_a_schedule_row_given_out_of_mach_order_interpolates_in_mach():
    """Points of one altitude given as Mach 0.9, 0.5, 0.7: the row is linear between Mach
    neighbours whatever order the points came in."""
    from fcs_design.design.schedule import AltitudeMachSchedule

    points = [(0.0, 0.9, {"K": 0.9}), (0.0, 0.5, {"K": 0.1}), (0.0, 0.7, {"K": 0.7}),
              (3000.0, 0.8, {"K": 2.0}), (3000.0, 0.6, {"K": 1.0})]
    s = AltitudeMachSchedule.from_points(points, ("K",))
    assert s.gains(0.0, 0.6)["K"] == pytest.approx(0.4)        # halfway between 0.1 and 0.7
    assert s.gains(0.0, 0.8)["K"] == pytest.approx(0.8)
    assert s.gains(0.0, 0.4)["K"] == pytest.approx(0.1)        # held below the row's lowest Mach
    assert s.gains(3000.0, 0.7)["K"] == pytest.approx(1.5)
    assert s.gains(1500.0, 0.7)["K"] == pytest.approx(0.5 * (0.7 + 1.5))
    assert s.machs == ((0.5, 0.7, 0.9), (0.6, 0.8))
    _, columns, values = s.grid()
    assert columns == (0.5, 0.6, 0.7, 0.8, 0.9)
    assert values["K"][0] == pytest.approx((0.1, 0.4, 0.7, 0.8, 0.9))


def test_every_point_of_a_row_has_its_nearest_neighbour_in_the_rows_beside_it():
    """Neighbours between two altitude rows are searched both ways: a wide row above a
    one-point row links each of its points to that point (and a wide row below likewise)."""
    from fcs_design.design.envelope import neighbour_pairs

    # row 0 (0 m): Mach 0.9 alone; row 1 (5000 m): Mach 0.5 .. 0.9
    altitude = [0.0, 5000.0, 5000.0, 5000.0, 5000.0, 5000.0]
    mach = [0.9, 0.5, 0.6, 0.7, 0.8, 0.9]
    pairs = set(neighbour_pairs(altitude, mach))
    assert {(0, j) for j in range(1, 6)} <= pairs
    # upside down: the one-point row on top
    pairs = set(neighbour_pairs([5000.0] + [0.0] * 5, mach))
    assert {(0, j) for j in range(1, 6)} <= pairs


# -- the generated JSBSim aircraft: product of inertia and speed derivatives ---------------

SPEED_DERIVATIVES = {"CL_u": 0.3, "CD_u": 0.05, "Cm_u": -0.05}   # per unit u/U0
IXZ_KGM2 = 800.0


@pytest.fixture(scope="module")
def coupled_aircraft(tmp_path_factory):
    """The seed fighter with Ixz = 800 kg m² and constant CL_u, CD_u, Cm_u columns, at C1:
    (problem, its analysis, the generated JSBSim aircraft's folder, the seed's own analysis)."""
    import csv
    import shutil

    import yaml

    from fcs_design.io.outputs import write_all
    from fcs_design.io.problem import load_problem
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.sim.aircraft_xml import aircraft_files

    from conftest import SEED_AIRCRAFT

    folder = tmp_path_factory.mktemp("coupled")
    source = SEED_AIRCRAFT.parent
    data = yaml.safe_load(SEED_AIRCRAFT.read_text())
    data["mass"]["Ixz_kgm2"] = IXZ_KGM2
    (folder / "aircraft.yaml").write_text(yaml.safe_dump(data))
    shutil.copy(source / "lateral.csv", folder)
    rows = list(csv.reader((source / "longitudinal.csv").open()))
    rows[0] += list(SPEED_DERIVATIVES)
    for row in rows[1:]:
        row += [str(v) for v in SPEED_DERIVATIVES.values()]
    with (folder / "longitudinal.csv").open("w", newline="") as f:
        csv.writer(f).writerows(rows)
    problem = {"name": "coupled", "aircraft": str(folder / "aircraft.yaml"), "atmosphere": "report",
               "extrapolation": "linear", "flying_qualities": {"class": "IV", "category": "A"},
               "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8}]}
    (folder / "coupled.yaml").write_text(yaml.safe_dump(problem))
    problem = load_problem(folder / "coupled.yaml")
    write_all(folder / "jsbsim", aircraft_files(problem, None))
    plain = load_problem(SEED_PROBLEM)
    return problem, analyze_problem(problem), folder / "jsbsim", analyze_problem(plain)


def _flown_from(coupled_aircraft, initial, duration_s=4.0):
    """JSBSim's free response from trim with ``initial`` (ic/ property -> value) added."""
    from fcs_design.sim import flight
    from fcs_design.sim.aircraft_xml import flown_conditions

    problem, _, aircraft, _ = coupled_aircraft
    dt = 1.0 / 200.0
    fdm = flight.open_fdm(aircraft, problem.aircraft.name, dt, "ab3")
    flight.set_condition(fdm, flown_conditions(problem)[0], problem.conditions[0].condition, False)
    flight.trim(fdm)
    for prop, value in initial(fdm).items():
        fdm[prop] = value
    fdm.run_ic()
    hold = flight.Maneuver("free", "elevator", 0.0, ((duration_s, 0.0),), duration_s)
    return flight.fly(fdm, hold, "C1", False)


def _linear_from(model, x0, t):
    from scipy.linalg import expm

    step = expm(model.A * (t[1] - t[0]))
    x = [np.asarray(x0, dtype=float)]
    for _ in t[1:]:
        x.append(step @ x[-1])
    return np.array(x).T


def _misfit(flown, linear):
    """Largest error over the largest linear value, per state."""
    return np.max(np.abs(flown - linear), axis=1) / np.max(np.abs(linear), axis=1)


def test_jsbsim_rolls_into_yaw_through_the_aircrafts_product_of_inertia(coupled_aircraft):
    """From trim with p = 0.05 rad/s, JSBSim's β, φ, p, r follow our lateral model with
    Ixz = 800 kg m² (to 1 %); the seed's model (Ixz = 0) is 20-40 % off, as a wrong sign is."""
    problem, analysis, _, plain = coupled_aircraft
    h = _flown_from(coupled_aircraft, lambda fdm: {"ic/p-rad_sec": 0.05})
    flown = np.stack([h.columns[c] for c in ("beta_rad", "phi_rad", "p_radps", "r_radps")])
    ours = _misfit(flown, _linear_from(analysis.conditions[0].open_loop.lateral, [0, 0, 0.05, 0], h.time_s))
    seed = _misfit(flown, _linear_from(plain.conditions[0].open_loop.lateral, [0, 0, 0.05, 0], h.time_s))
    assert np.all(ours < 0.01), ours
    assert seed[0] > 0.2 and seed[3] > 0.1, seed          # β and r: the coupling is visible


def test_jsbsim_speed_derivatives_are_per_unit_speed_change(coupled_aircraft):
    """From trim 1 % fast, JSBSim's u/U0, α, q, θ follow our longitudinal model with CL_u,
    CD_u, Cm_u (to 4 %: the 1 % perturbation's second order); the seed's model, without
    them, is off by more than the motion itself in α, q and θ."""
    problem, analysis, _, plain = coupled_aircraft
    h = _flown_from(coupled_aircraft, lambda fdm: {"ic/vt-fps": fdm["velocities/vt-fps"] * 1.01})
    speed = problem.conditions[0].condition.airspeed_mps
    flown = np.stack([h.columns["airspeed_mps"] / speed - 1.0] + [h.columns[c] for c in ("alpha_rad", "q_radps",
                                                                                          "theta_rad")])
    assert flown[0, 0] == pytest.approx(0.01, rel=1e-4)
    x0 = [0.01, 0.0, 0.0, 0.0]
    ours = _misfit(flown, _linear_from(analysis.conditions[0].open_loop.longitudinal, x0, h.time_s))
    seed = _misfit(flown, _linear_from(plain.conditions[0].open_loop.longitudinal, x0, h.time_s))
    assert np.all(ours < 0.04), ours
    assert np.all(seed[1:] > 1.0), seed                  # measured: 17, 6 and 2.8 times the motion
