"""sim/aircraft_xml.py: the generated JSBSim aircraft's numbers read back from JSBSim itself, in a few frames.

The seed fighter with Ixz = 800 kg m² and speed derivatives (CL_u, CD_u, Cm_u), at C1 and at
C3 (beyond the tables' data: extrapolated), on seed_fighter_full's loop (actuators with
their lags, rates and travel). JSBSim is loaded, set at a perturbed state (α, β, p, q, r,
1 % fast, surfaces deflected) and run a few frames; every aerodynamic coefficient it computes
is checked against the linear model's build-up written out here from our own table lookup,
its forces and moments against q̄ S (b, c̄) C in SI, its angular accelerations against the
rigid-body equations with the aircraft's Ixz, its gravity, thrust, trim lift, and the
surfaces' pilot scaling, actuator lag, rate limit and travel against the problem's.
No flight: each test runs JSBSim for at most a few hundred frames.
"""

import csv
import math
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import ROOT, SEED_AIRCRAFT

FT, LBF, SLUG, PSF = 0.3048, 4.4482216152605, 14.593902937, 47.88025898
SPEED_DERIVATIVES = {"CL_u": 0.3, "CD_u": 0.05, "Cm_u": -0.05}
IXZ_KGM2 = 800.0
DT = 1.0 / 200.0


def _write_aircraft(folder):
    import yaml

    data = yaml.safe_load(SEED_AIRCRAFT.read_text())
    data["mass"]["Ixz_kgm2"] = IXZ_KGM2
    (folder / "aircraft.yaml").write_text(yaml.safe_dump(data))
    shutil.copy(SEED_AIRCRAFT.parent / "lateral.csv", folder)
    rows = list(csv.reader((SEED_AIRCRAFT.parent / "longitudinal.csv").open()))
    rows[0] += list(SPEED_DERIVATIVES)
    for row in rows[1:]:
        row += [str(v) for v in SPEED_DERIVATIVES.values()]
    with (folder / "longitudinal.csv").open("w", newline="") as f:
        csv.writer(f).writerows(rows)


def _problem(folder, conditions, name="coupled"):
    import yaml

    from fcs_design.io.problem import load_problem

    full = yaml.safe_load((ROOT / "problems" / "seed_fighter_full.yaml").read_text())
    problem = {"name": name, "aircraft": str(folder / "aircraft.yaml"), "atmosphere": "report",
               "extrapolation": "linear", "flying_qualities": {"class": "IV", "category": "A"},
               "conditions": conditions, "loop": full["loop"]}
    (folder / f"{name}.yaml").write_text(yaml.safe_dump(problem))
    return load_problem(folder / f"{name}.yaml")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """(problem, its aircraft folder, the same with an exported SAS holding the actuators, the SAS xml)."""
    from fcs_design.design.schedule import GainSchedule, ScheduledCondition
    from fcs_design.io.export import export_files
    from fcs_design.io.outputs import write_all
    from fcs_design.sim.aircraft_xml import aircraft_files

    folder = tmp_path_factory.mktemp("coupled_xml")
    _write_aircraft(folder)
    problem = _problem(folder, [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8},
                                {"name": "C3", "altitude_m": 14000.0, "mach": 1.4}])
    write_all(folder / "plain", aircraft_files(problem))
    conditions = tuple(ScheduledCondition(c.name, c.condition.altitude_m, c.condition.mach,
                                          c.condition.dynamic_pressure_pa, {"K_q": 0.2, "K_p": 0.2, "K_r": 1.0})
                       for c in problem.conditions)
    sas = export_files(GainSchedule(problem.name, "per_condition", ("K_q", "K_p", "K_r"), conditions, {},
                                    conditions[0].dynamic_pressure_pa, loop=problem.loop))["fcs_jsbsim.xml"]
    write_all(folder / "with_sas", aircraft_files(problem, sas))
    return problem, folder / "plain", folder / "with_sas", sas


def _fdm(problem, aircraft, k=0, sas=False):
    from fcs_design.sim import flight
    from fcs_design.sim.aircraft_xml import flown_conditions

    fdm = flight.open_fdm(aircraft, problem.aircraft.name, DT, "ab3")
    flight.set_condition(fdm, flown_conditions(problem)[k], problem.conditions[k].condition, sas)
    return fdm


def _perturbed(problem, aircraft, k):
    """JSBSim a few frames after a perturbed state with every surface deflected by its test input."""
    fdm = _fdm(problem, aircraft, k)
    fdm["ic/alpha-rad"], fdm["ic/beta-rad"] = 0.02, 0.01
    fdm["ic/p-rad_sec"], fdm["ic/q-rad_sec"], fdm["ic/r-rad_sec"] = 0.1, 0.05, 0.03
    fdm["ic/vt-fps"] = fdm["velocities/vt-fps"] * 1.01
    fdm.run_ic()
    for surface, value in (("elevator", 0.01), ("aileron", -0.02), ("rudder", 0.015)):
        fdm[f"fcs-design/{surface}-input-rad"] = value
    for _ in range(4):
        fdm.run()
    return fdm


@pytest.mark.parametrize("k", [0, 1])
def test_jsbsims_coefficients_are_the_linear_models_build_ups(built, k):
    problem, plain, _, _ = built
    fdm = _perturbed(problem, plain, k)
    ac = problem.aircraft
    c = problem.conditions[k].condition
    h, mach = fdm["position/h-sl-meters"], fdm["velocities/mach"]
    d = {**ac.longitudinal_table.lookup(h, mach, "linear").values, **ac.lateral_table.lookup(h, mach, "linear").values}
    alpha, beta = fdm["aero/alpha-rad"], fdm["aero/beta-rad"]
    p, q, r = (fdm[f"velocities/{x}-aero-rad_sec"] for x in "pqr")
    de, da, dr = (fdm[f"fcs/{s}-pos-rad"] for s in ("elevator", "aileron", "rudder"))
    assert min(abs(de), abs(da), abs(dr)) > 1e-3                        # the surfaces moved
    vt = fdm["velocities/vt-fps"] * FT
    c_bar, b = ac.mean_chord_m, ac.span_m
    # c̄/2V and b/2V in JSBSim's feet are ours (its V one step behind: 1e-8)
    assert fdm["aero/ci2vel"] == pytest.approx(c_bar / (2 * vt), rel=1e-6)
    assert fdm["aero/bi2vel"] == pytest.approx(b / (2 * vt), rel=1e-6)
    ci2vel, bi2vel = fdm["aero/ci2vel"], fdm["aero/bi2vel"]
    du = fdm["fcs-design/du-over-u"]
    assert du == pytest.approx(vt / c.airspeed_mps - 1.0, rel=1e-9, abs=1e-12) and du > 0.005
    cl_trim = ac.mass_kg * c.gravity_mps2 / (c.dynamic_pressure_pa * ac.wing_area_m2)
    assert fdm["fcs-design/trim/CL"] == pytest.approx(cl_trim, rel=1e-12)
    qc, pb, rb = ci2vel * q, bi2vel * p, bi2vel * r
    alphadot = fdm["aero/alphadot-rad_sec"]
    lift = cl_trim + d["CL_alpha"] * alpha
    expected = {
        "CL": lift + d["CL_de"] * de + d.get("CL_q", 0.0) * qc + d["CL_u"] * du,
        "CD": ac.drag_cd0 + ac.drag_k * lift ** 2 + d.get("CD_de", 0.0) * de + d["CD_u"] * du,
        "Cm": d["Cm_alpha"] * alpha + d["Cm_de"] * de + d["Cm_q"] * qc + d["Cm_alphadot"] * ci2vel * alphadot
        + d["Cm_u"] * du,
        "CY": d["CY_beta"] * beta + d.get("CY_da", 0.0) * da + d["CY_dr"] * dr + d.get("CY_p", 0.0) * pb
        + d.get("CY_r", 0.0) * rb,
        "Cl": d["Cl_beta"] * beta + d["Cl_da"] * da + d["Cl_dr"] * dr + d["Cl_p"] * pb + d["Cl_r"] * rb,
        "Cn": d["Cn_beta"] * beta + d.get("Cn_da", 0.0) * da + d["Cn_dr"] * dr + d["Cn_p"] * pb + d["Cn_r"] * rb,
    }
    for name, value in expected.items():
        # (JSBSim's α̇ and V of the frame a step apart from the values read after it: 1e-6)
        assert fdm[f"aero/fcs-design/{name}"] == pytest.approx(value, rel=1e-5, abs=1e-7), name
    # each derivative JSBSim holds is our lookup's, per radian
    for name, value in d.items():
        if name not in ("Cm_CL", "Cm0"):
            assert fdm[f"aero/fcs-design/{name}"] == pytest.approx(value, rel=1e-9, abs=1e-15), name


def test_the_speed_derivatives_act_per_unit_speed_change(built):
    """1 % fast, nothing else: CL, CD and Cm move by CL_u, CD_u and Cm_u times 0.01 (u/U0, not u in ft/s)."""
    problem, plain, _, _ = built
    fdm = _fdm(problem, plain, 0)
    fdm.run_ic()
    base = {n: fdm[f"aero/fcs-design/{n}"] for n in ("CL", "CD", "Cm")}
    assert fdm["fcs-design/du-over-u"] == pytest.approx(0.0, abs=1e-6)
    fdm["ic/vt-fps"] = fdm["velocities/vt-fps"] * 1.01
    fdm.run_ic()
    assert fdm["fcs-design/du-over-u"] == pytest.approx(0.01, rel=1e-5)
    # (Cm less its α̇ term: 1 % fast, the lift's excess starts α moving at once)
    alphadot = fdm["aero/fcs-design/Cm_alphadot"] * fdm["aero/ci2vel"] * fdm["aero/alphadot-rad_sec"]
    moved = {n: fdm[f"aero/fcs-design/{n}"] - base[n] for n in ("CL", "CD", "Cm")}
    moved["Cm"] -= alphadot
    for n in ("CL", "CD", "Cm"):
        assert moved[n] == pytest.approx(0.01 * SPEED_DERIVATIVES[f"{n}_u"], rel=1e-3), n


def test_forces_and_moments_are_qbar_s_times_the_coefficients_in_si(built):
    problem, plain, _, _ = built
    fdm = _perturbed(problem, plain, 0)
    ac = problem.aircraft
    qbar_s = fdm["aero/qbar-psf"] * PSF * ac.wing_area_m2
    drag, side, lift = (fdm[f"forces/fw{x}-aero-lbs"] * LBF for x in "xyz")
    assert drag == pytest.approx(qbar_s * fdm["aero/fcs-design/CD"], rel=1e-7)
    assert side == pytest.approx(qbar_s * fdm["aero/fcs-design/CY"], rel=1e-7)
    assert lift == pytest.approx(qbar_s * fdm["aero/fcs-design/CL"], rel=1e-7)
    roll, pitch, yaw = (fdm[f"moments/{x}-aero-lbsft"] * LBF * FT for x in "lmn")
    assert roll == pytest.approx(qbar_s * ac.span_m * fdm["aero/fcs-design/Cl"], rel=1e-7)
    assert pitch == pytest.approx(qbar_s * ac.mean_chord_m * fdm["aero/fcs-design/Cm"], rel=1e-7)
    assert yaw == pytest.approx(qbar_s * ac.span_m * fdm["aero/fcs-design/Cn"], rel=1e-7)
    # JSBSim's q̄ is our condition's (1 % fast: 1.0201 times)
    assert fdm["aero/qbar-psf"] * PSF == pytest.approx(problem.conditions[0].condition.dynamic_pressure_pa * 1.01 ** 2,
                                                     rel=2e-3)
    assert fdm["metrics/Sw-sqft"] * FT ** 2 == pytest.approx(ac.wing_area_m2, rel=1e-8)     # JSBSim's own m/ft


def test_the_rigid_body_accelerations_take_the_aircrafts_mass_and_product_of_inertia(built):
    """Ix ṗ − Ixz ṙ = L − (Iz − Iy) q r + Ixz p q; Iy q̇ = M − (Ix − Iz) p r − Ixz (p² − r²);
    Iz ṙ − Ixz ṗ = N − (Iy − Ix) p q − Ixz q r, with Ixz = +800 kg m² = ∫ x z dm."""
    problem, plain, _, _ = built
    fdm = _perturbed(problem, plain, 0)
    ac = problem.aircraft
    assert fdm["inertia/mass-slugs"] * SLUG == pytest.approx(ac.mass_kg, rel=1e-7)        # JSBSim's own kg/slug
    # JSBSim's kg m² -> slug ft² is 0.99991 of the exact one (measured, 1.3.x): the ratios are exact
    ix = fdm["inertia/ixx-slugs_ft2"]
    assert ix * SLUG * FT ** 2 == pytest.approx(ac.Ix_kgm2, rel=2e-4)
    assert fdm["inertia/iyy-slugs_ft2"] / ix == pytest.approx(ac.Iy_kgm2 / ac.Ix_kgm2, rel=1e-9)
    assert fdm["inertia/izz-slugs_ft2"] / ix == pytest.approx(ac.Iz_kgm2 / ac.Ix_kgm2, rel=1e-9)
    assert abs(fdm["inertia/ixz-slugs_ft2"]) / ix == pytest.approx(IXZ_KGM2 / ac.Ix_kgm2, rel=1e-4)
    p, q, r = (fdm[f"velocities/{x}-rad_sec"] for x in "pqr")
    L, M, N = (fdm[f"moments/{x}-total-lbsft"] * LBF * FT for x in "lmn")
    Ix, Iy, Iz, Ixz = ac.Ix_kgm2, ac.Iy_kgm2, ac.Iz_kgm2, ac.Ixz_kgm2
    assert Ixz == IXZ_KGM2
    lhs = np.array([[Ix, -Ixz], [-Ixz, Iz]])
    rhs = np.array([L - (Iz - Iy) * q * r + Ixz * p * q, N - (Iy - Ix) * p * q - Ixz * q * r])
    pdot, rdot = np.linalg.solve(lhs, rhs)
    assert fdm["accelerations/pdot-rad_sec2"] == pytest.approx(pdot, rel=3e-4)      # JSBSim's 0.99991 inertias
    assert fdm["accelerations/rdot-rad_sec2"] == pytest.approx(rdot, rel=3e-4)
    qdot = (M - (Ix - Iz) * p * r - Ixz * (p * p - r * r)) / Iy
    assert fdm["accelerations/qdot-rad_sec2"] == pytest.approx(qdot, rel=3e-4)
    # the sign matters here: with -Ixz the yaw acceleration is visibly another
    wrong = np.linalg.solve(np.array([[Ix, Ixz], [Ixz, Iz]]),
                            [L - (Iz - Iy) * q * r - Ixz * p * q, N - (Iy - Ix) * p * q + Ixz * q * r])
    assert abs(wrong[1] - rdot) > 0.05 * abs(rdot)


def test_each_conditions_trim_lift_is_its_weight_over_qbar_s(built, tmp_path):
    from fcs_design.io.outputs import write_all
    from fcs_design.sim.aircraft_xml import aircraft_files, flown_conditions

    problem, plain, _, _ = built
    ac = problem.aircraft
    flown = flown_conditions(problem)
    fdm = _fdm(problem, plain, 0)
    for k, spec in enumerate(problem.conditions):
        c = spec.condition
        cl = ac.mass_kg * c.gravity_mps2 / (c.dynamic_pressure_pa * ac.wing_area_m2)
        assert flown[k].index == k + 1 and flown[k].name == spec.name
        assert flown[k].trim_lift_coefficient == pytest.approx(cl, rel=1e-12)
        assert flown[k].trim_drag_coefficient == pytest.approx(ac.drag_cd0 + ac.drag_k * cl ** 2, rel=1e-12)
        assert (flown[k].altitude_m, flown[k].mach, flown[k].airspeed_mps, flown[k].dynamic_pressure_pa) == \
            (c.altitude_m, c.mach, c.airspeed_mps, c.dynamic_pressure_pa)
        fdm["fcs-design/condition"] = k + 1
        fdm.run_ic()
        assert fdm["fcs-design/trim/CL"] == pytest.approx(cl, rel=1e-12)
    # a problem of one condition: its trim lift as a constant
    one = _problem(plain.parent, [{"name": "C2", "altitude_m": 8000.0, "mach": 0.8}], name="one")
    write_all(tmp_path / "one", aircraft_files(one))
    fdm = _fdm(one, tmp_path / "one", 0)
    fdm.run_ic()
    c = one.conditions[0].condition
    assert fdm["fcs-design/trim/CL"] == pytest.approx(ac.mass_kg * c.gravity_mps2 / (c.dynamic_pressure_pa *
                                                                                     ac.wing_area_m2), rel=1e-12)


def test_gravity_is_the_flat_planets_and_the_engine_gives_twice_the_largest_trim_drag(built):
    problem, plain, _, _ = built
    fdm = _fdm(problem, plain, 0)
    fdm.run_ic()
    g = problem.conditions[0].condition.gravity_mps2
    h = problem.conditions[0].condition.altitude_m
    assert fdm["accelerations/gravity-ft_sec2"] * FT == pytest.approx(g / (1.0 + h / 1e9) ** 2, rel=1e-9)
    fdm["fcs/throttle-cmd-norm"] = 1.0
    for _ in range(3):
        fdm.run()
    ac = problem.aircraft
    drag = max((ac.drag_cd0 + ac.drag_k * (ac.mass_kg * c.condition.gravity_mps2 /
                                           (c.condition.dynamic_pressure_pa * ac.wing_area_m2)) ** 2)
               * c.condition.dynamic_pressure_pa * ac.wing_area_m2 for c in problem.conditions)
    assert fdm["propulsion/engine/thrust-lbs"] * LBF == pytest.approx(2.0 * drag, rel=1e-6)
    # along the body x axis through the CG: a force, no moment
    assert fdm["forces/fbx-prop-lbs"] * LBF == pytest.approx(2.0 * drag, rel=1e-6)
    assert abs(fdm["forces/fbz-prop-lbs"]) < 1e-9 and abs(fdm["moments/m-prop-lbsft"]) < 1e-6


def test_the_planet_is_flat_non_rotating_with_constant_gravity(built):
    problem, plain, _, _ = built
    name = problem.aircraft.name
    planet = ET.parse(plain / name / "fcs_design_planet.xml").getroot()
    radius = 1e9 / FT
    assert float(planet.findtext("semimajor_axis")) == pytest.approx(radius, rel=1e-12)
    assert float(planet.findtext("semiminor_axis")) == pytest.approx(radius, rel=1e-12)
    assert float(planet.findtext("rotation_rate")) == 0.0 and float(planet.findtext("J2")) == 0.0
    g = problem.conditions[0].condition.gravity_mps2
    assert float(planet.findtext("GM")) == pytest.approx(g / FT * radius ** 2, rel=1e-12)
    assert planet.find("semimajor_axis").get("unit") == "FT" and planet.find("GM").get("unit") == "FT3/SEC2"


@pytest.mark.parametrize("surface, command, trim", [("elevator", "fcs/elevator-cmd-norm", "fcs/pitch-trim-cmd-norm"),
                                                    ("aileron", "fcs/aileron-cmd-norm", "fcs/roll-trim-cmd-norm"),
                                                    ("rudder", "fcs/rudder-cmd-norm", "fcs/yaw-trim-cmd-norm")])
def test_the_pilots_command_and_trim_are_scaled_by_the_surfaces_travel_and_clipped(built, surface, command, trim):
    problem, plain, _, _ = built
    limit = problem.loop.actuator(surface).position_limit_rad
    fdm = _fdm(problem, plain, 0)
    fdm.run_ic()
    for cmd, tr, expected in ((0.3, 0.2, 0.5), (0.9, 0.5, 1.0), (-0.9, -0.4, -1.0)):
        fdm[command], fdm[trim] = cmd, tr
        fdm.run()
        assert fdm[f"fcs/{surface}-pilot-rad"] == pytest.approx(expected * limit, rel=1e-12)


def test_the_aircrafts_own_actuator_is_the_loops_lag_rate_limit_and_travel(built):
    problem, plain, _, _ = built
    fdm = _fdm(problem, plain, 0)
    fdm.run_ic()
    # a small step: 1 - e^{-20 t} (JSBSim's lag is Tustin's: within a frame's half)
    step = math.radians(0.2)
    fdm["fcs-design/elevator-input-rad"] = step
    got = []
    for _ in range(20):
        fdm.run()
        got.append(fdm["fcs/elevator-pos-rad"])
    t = DT * (np.arange(1, 21) - 0.5)
    np.testing.assert_allclose(got, step * (1.0 - np.exp(-20.0 * t)), atol=0.02 * step)
    assert fdm["fcs/elevator-command-rad"] == pytest.approx(step)
    # a large rudder step: 60 deg/s until the 30 deg travel
    fdm["fcs-design/rudder-input-rad"] = 2.0
    positions = []
    for _ in range(200):
        fdm.run()
        positions.append(fdm["fcs/rudder-pos-rad"])
    rates = np.diff(positions) / DT
    assert np.max(rates) == pytest.approx(math.radians(60.0), rel=1e-6)
    assert positions[-1] == pytest.approx(math.radians(30.0), rel=1e-8)
    assert fdm["fcs/rudder-command-rad"] == pytest.approx(math.radians(30.0), rel=1e-8)      # clipped before
    # the aileron: 20 deg the other way (the command clipped first, the lag approaches it: e^-20 at 1 s)
    fdm["fcs-design/aileron-input-rad"] = -2.0
    positions = []
    for _ in range(200):
        fdm.run()
        positions.append(fdm["fcs/aileron-pos-rad"])
    assert np.min(np.diff(positions)) / DT == pytest.approx(-math.radians(80.0), rel=1e-6)
    assert fdm["fcs/aileron-pos-rad"] == pytest.approx(-math.radians(20.0), rel=1e-8)
    assert fdm["fcs/aileron-command-rad"] == pytest.approx(-math.radians(20.0), rel=1e-8)


def test_the_sas_command_is_added_when_engaged(built):
    problem, plain, _, _ = built
    fdm = _fdm(problem, plain, 0)
    fdm.run_ic()
    fdm["fcs/sas/aileron-cmd-rad"] = 0.01
    for engaged in (0.0, 1.0):
        fdm["fcs-design/sas-engage"] = engaged
        fdm.run()
        assert fdm["fcs/aileron-sas-rad"] == pytest.approx(0.01 * engaged)
        assert fdm["fcs/aileron-command-rad"] == pytest.approx(0.01 * engaged)


def test_with_the_sas_holding_the_actuators_the_pilot_goes_through_the_export(built):
    from fcs_design.io.export import ENGAGE_PROPERTY, pilot_property, position_property

    problem, _, with_sas, _ = built
    fdm = _fdm(problem, with_sas, 0, sas=False)
    fdm.run_ic()
    limit = problem.loop.actuator("aileron").position_limit_rad
    fdm["fcs/aileron-cmd-norm"] = 0.5
    fdm["fcs-design/aileron-input-rad"] = 0.01
    for _ in range(3):
        fdm.run()
    assert fdm[pilot_property("aileron")] == pytest.approx(0.5 * limit + 0.01, rel=1e-12)
    assert fdm["fcs/aileron-pos-rad"] == fdm[position_property("aileron")] != 0.0
    assert fdm[ENGAGE_PROPERTY] == 0.0
    fdm["fcs-design/sas-engage"] = 1.0
    fdm.run()
    assert fdm[ENGAGE_PROPERTY] == 1.0
    root = ET.parse(with_sas / problem.aircraft.name / f"{problem.aircraft.name}.xml").getroot()
    assert [a for a in root.iter("actuator")] == []                     # modelled once: in the export
    assert root.find("system").get("file") == "fcs_jsbsim"


def test_what_each_surface_flies_is_recorded(built):
    import dataclasses

    from fcs_design.laws.closed_loop import Actuator, LoopElements
    from fcs_design.sim.aircraft_xml import SURFACES, exported_paths, loop_surfaces, sas_outputs_of, surfaces_record

    problem, _, _, sas = built
    own = surfaces_record(problem)
    assert own["aileron"] == {"modelled_in": "aircraft", "ideal": False, "bandwidth_radps": pytest.approx(20.0),
                              "position_limit_deg": 20.0, "rate_limit_degps": 80.0}
    held = surfaces_record(problem, sas)
    assert {s: r["modelled_in"] for s, r in held.items()} == {s: "fcs_jsbsim.xml" for s in ("elevator", "aileron",
                                                                                             "rudder")}
    assert exported_paths(sas_outputs_of(sas)) == ("elevator", "aileron", "rudder")
    assert exported_paths(sas_outputs_of(None)) == () and sas_outputs_of(None) == set()
    # no actuator in the loop: the default travel, ideal, no rate limit
    ideal = surfaces_record(dataclasses.replace(problem, loop=LoopElements()))
    assert ideal["rudder"] == {"modelled_in": "aircraft", "ideal": True, "position_limit_deg": 30.0,
                               "rate_limit_degps": None}
    assert [s.limit_rad for s in loop_surfaces(None)] == [s.limit_rad for s in SURFACES]
    # an actuator without a travel keeps the default one; a second-order one records ω and ζ
    second = LoopElements((Actuator("elevator", natural_frequency_radps=40.0, damping_ratio=0.7),))
    [elevator] = [s for s in loop_surfaces(second) if s.name == "elevator"]
    assert elevator.limit_rad == pytest.approx(math.radians(25.0)) and elevator.lag_time_constant_s is None
    rec = surfaces_record(dataclasses.replace(problem, loop=second))["elevator"]
    assert rec["natural_frequency_radps"] == 40.0 and rec["damping_ratio"] == 0.7 and not rec["ideal"]
    assert "bandwidth_radps" not in rec


def test_the_grid_covers_every_condition_beyond_the_data_and_each_point_is_our_lookup(built):
    from fcs_design.sim.aircraft_xml import ALTITUDE_MARGIN_M, MACH_MARGIN, flown_conditions, table_grid

    problem, plain, _, _ = built
    table = problem.aircraft.longitudinal_table
    mach, alt = table_grid(table, flown_conditions(problem))
    data_mach = sorted({float(m) for grid in table.mach for m in grid})
    data_alt = [1000.0 * h for h in table.altitudes_km]
    assert set(data_mach) <= set(mach) and set(data_alt) <= set(alt) and mach == sorted(mach) and alt == sorted(alt)
    assert mach[-1] == pytest.approx(max(1.4 + MACH_MARGIN, data_mach[-1]))
    assert alt[-1] == pytest.approx(max(14000.0 + ALTITUDE_MARGIN_M, data_alt[-1]))
    assert min(mach) == data_mach[0] and min(alt) == data_alt[0]          # the data reach below C1
    # JSBSim's table of Cm_q, read back at its breakpoints, is our lookup there
    root = ET.parse(plain / problem.aircraft.name / f"{problem.aircraft.name}.xml").getroot()
    f = next(e for e in root.iter("function") if e.get("name") == "aero/fcs-design/Cm_q")
    lines = [line.split() for line in f.findtext("table/tableData").strip().splitlines()]
    heights = [float(x) for x in lines[0]]
    assert heights == pytest.approx(alt)
    for row in lines[1:]:
        m = float(row[0])
        for h, v in zip(heights, row[1:]):
            assert float(v) == pytest.approx(table.lookup(h, m, "linear").values["Cm_q"], rel=1e-12, abs=1e-15)
    assert [float(row[0]) for row in lines[1:]] == pytest.approx(mach)


def test_an_aircraft_without_a_table_or_with_an_unknown_column_is_refused(built):
    import dataclasses

    from fcs_design.sim.aircraft_xml import aircraft_files

    problem, _, _, _ = built
    no_table = dataclasses.replace(problem, aircraft=dataclasses.replace(problem.aircraft, lateral_table=None))
    with pytest.raises(ValueError, match="both derivative tables"):
        aircraft_files(no_table)
    table = problem.aircraft.lateral_table
    odd = dataclasses.replace(table, data={**table.data, "Cn_banana": table.data["Cn_r"]})
    with pytest.raises(ValueError, match="Cn_banana"):
        aircraft_files(dataclasses.replace(problem, aircraft=dataclasses.replace(problem.aircraft, lateral_table=odd)))


def test_the_files_are_the_aircraft_its_engine_its_thruster_the_planet_and_the_sas(built):
    from fcs_design.sim.aircraft_xml import aircraft_files

    problem, _, _, sas = built
    name = problem.aircraft.name
    files = aircraft_files(problem, sas)
    assert set(files) == {f"{name}/{name}.xml", f"{name}/Engines/{name}_thrust.xml", f"{name}/Engines/{name}_direct.xml",
                          f"{name}/fcs_design_planet.xml", f"{name}/Systems/fcs_jsbsim.xml"}
    assert files[f"{name}/Systems/fcs_jsbsim.xml"] == sas
    for path, text in files.items():
        if path.endswith("fcs_jsbsim.xml"):
            continue
        assert text.startswith('<?xml version="1.0"?>\n') and text.endswith("\n")
        ET.fromstring(text.split("\n", 1)[1])
    assert set(aircraft_files(problem)) == set(files) - {f"{name}/Systems/fcs_jsbsim.xml"}
    root = ET.fromstring(files[f"{name}/{name}.xml"])
    # the unused columns are said, not flown
    comments = files[f"{name}/{name}.xml"]
    assert "column Cm_CL not used" in comments and "column Cm0 not used" in comments
    assert not [f for f in root.iter("function") if f.get("name") in ("aero/fcs-design/Cm_CL", "aero/fcs-design/Cm0")]
    # no "--" inside an XML comment (not allowed there)
    for comment in comments.split("<!--")[1:]:
        assert "--" not in comment.split("-->")[0]
