"""A JSBSim aircraft as a problem's source: import, cross-check, bad input, and the whole path flown."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml

import jsbsim  # noqa: E402  (a test dependency: its absence fails the suite, never skips it)

from fcs_design.commands import cli, fly, import_jsbsim, solve  # noqa: E402
from fcs_design.errors import InputError  # noqa: E402
from fcs_design.io.problem import load_problem  # noqa: E402
from fcs_design.plant.state_space_input import body_to_stability, to_canonical  # noqa: E402

from conftest import ROOT  # noqa: E402

FT = 0.3048


def a4_problem(conditions=(("L", 3048.0, 0.60),), remove=()):
    return {"name": "a4", "aircraft": {"jsbsim": "A4", "remove": list(remove)},
            "flying_qualities": {"class": "IV", "category": "A"},
            "conditions": [{"name": n, "altitude_m": h, "mach": m} for n, h, m in conditions]}


def run(module, args, capsys):
    with pytest.raises(SystemExit) as info:
        cli.run(module.main, [str(a) for a in args])
    captured = capsys.readouterr()
    return info.value.code, captured.out, captured.err


def independent_fglinearization(altitude_m, mach):
    """JSBSim's FGLinearization of the STOCK A-4 (not our copy), trimmed here, in canonical states."""
    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.load_model("A4")
    fdm["ic/h-sl-ft"] = altitude_m / FT
    fdm["ic/mach"] = mach
    fdm["ic/gamma-deg"] = 0.0
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm.do_trim(1)
    alpha, vt = fdm["aero/alpha-rad"], fdm["velocities/vt-fps"]
    lin = jsbsim.FGLinearization(fdm)
    A, names = np.array(lin.system_matrix), list(lin.x_names)

    def block(keys):
        idx = [names.index(k) for k in keys]
        return A[np.ix_(idx, idx)]

    lon = block(["Vt", "Alpha", "Q", "Theta"])
    lon[0, :] /= vt          # ΔV/U0 rows and columns
    lon[:, 0] *= vt
    S = body_to_stability("lateral", alpha)
    lat = S @ block(["Beta", "Phi", "P", "R"]) @ np.linalg.inv(S)
    return lon, lat


def assert_agree(ours, theirs, tolerance=0.02):
    for i in range(4):
        scale = np.max(np.abs(theirs[i]))
        for j in range(4):
            if abs(theirs[i, j]) > 0.01 * scale:
                assert abs(ours[i, j] / theirs[i, j] - 1.0) <= tolerance, (i, j, ours[i, j], theirs[i, j])


def test_a4_models_agree_with_an_independent_fglinearization():
    p = load_problem(a4_problem((("L", 3048.0, 0.60), ("H", 9144.0, 0.75))))
    for c in p.conditions:
        lon, lat = independent_fglinearization(c.condition.altitude_m, c.condition.mach)
        assert_agree(p.conditions[0].state_space["longitudinal"].model.A if c is p.conditions[0]
                     else c.state_space["longitudinal"].model.A, lon)
        assert_agree(c.state_space["lateral"].model.A, lat)
        # JSBSim's own trim airspeed and density, not our atmosphere's
        assert c.condition.airspeed_mps == pytest.approx(p.source.conditions[p.conditions.index(c)]
                                                         .linearisation.trim.airspeed_mps)
    # the stock yaw damper is found (rudder moves with r), and the cross-check is recorded
    assert any(prop == "fcs/rudder-pos-rad" and s == "r" and v > 0.1
               for prop, s, v in p.source.conditions[0].linearisation.augmentation)
    assert p.source.conditions[0].linearisation.cross_check["lateral"]["worst_relative"] < 0.02


def test_removed_yaw_damper_is_verified_gone():
    p = load_problem(a4_problem(remove=["fcs/yaw-damper-final"]))
    assert p.source.conditions[0].linearisation.augmentation == ()
    assert any("removed fcs/yaw-damper-final" in n and "verified" in n for n in p.source.notes)
    kept = load_problem(a4_problem())
    # the damper's r -> rudder path is gone from N_r: open-loop yaw damping is weaker without it
    assert p.conditions[0].state_space["lateral"].model.A[3, 3] > kept.conditions[0].state_space["lateral"].model.A[3, 3]


def test_body_axes_field_rotates_p_and_r_and_keeps_the_eigenvalues():
    A = np.array([[-0.37, 0.05, 0.017, -1.0], [0, 0, 1, 0.017], [-63.0, 0, -3.9, 4.6], [15.7, 0, -0.1, -0.6]])
    B = np.array([[0, 0], [0, 0], [40.0, 4.5], [0, -13.0]])
    body = to_canonical("lateral", ("beta", "phi", "p", "r"), A, B, ("aileron", "rudder"),
                        axes="body", trim_alpha_rad=0.1)
    same = to_canonical("lateral", ("beta", "phi", "p", "r"), A, B, ("aileron", "rudder"))
    assert np.allclose(np.sort_complex(np.linalg.eigvals(body.A)), np.sort_complex(np.linalg.eigvals(A)))
    assert body.B[2, 0] == pytest.approx(40.0 * math.cos(0.1))          # p_s = p cos a0 + r sin a0
    assert body.B[3, 0] == pytest.approx(-40.0 * math.sin(0.1))
    assert not np.allclose(body.A, same.A)
    with pytest.raises(InputError, match="trim_alpha_rad"):
        to_canonical("lateral", ("beta", "phi", "p", "r"), A, axes="body")


def test_body_axes_in_a_problem_file_needs_the_trim_alpha(tmp_path, capsys):
    lat = {"states": ["beta", "phi", "p", "r"], "A": [[-0.37, 0.05, 0.0, -1.0], [0, 0, 1, 0], [-63.0, 0, -3.9, 4.6],
                                                      [15.7, 0, -0.1, -0.6]], "axes": "body"}
    data = {"name": "b", "flying_qualities": {"class": "IV", "category": "A"},
            "conditions": [{"name": "C", "altitude_m": 3000.0, "mach": 0.6,
                            "state_space": {"lateral": lat, "airspeed_mps": 197.0, "density_kgpm3": 0.905}}]}
    path = tmp_path / "b.yaml"
    path.write_text(yaml.safe_dump(data))
    code, _, err = run(solve, [path, "--out", tmp_path / "out"], capsys)
    assert code == 2 and "conditions[0].state_space.lateral.trim_alpha_rad" in err and "required" in err
    lat["trim_alpha_rad"] = 0.02
    path.write_text(yaml.safe_dump(data))
    p = load_problem(path)
    assert p.conditions[0].condition.airspeed_mps == 197.0
    assert p.conditions[0].condition.dynamic_pressure_pa == pytest.approx(0.5 * 0.905 * 197.0 ** 2)


@pytest.mark.parametrize("aircraft, expected", [
    ({"jsbsim": "A5"}, "available: 737, 787-8"),
    ({"jsbsim": "T38"}, "normalised"),
])
def test_bad_aircraft_one_line_exit_2(tmp_path, capsys, aircraft, expected):
    data = a4_problem()
    data["aircraft"] = aircraft
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    code, out, err = run(solve, [path, "--out", tmp_path / "out"], capsys)
    assert code == 2 and expected in err and "aircraft.jsbsim" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_a_condition_that_does_not_trim_names_it_and_the_band(tmp_path, capsys):
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(a4_problem((("slow", 3048.0, 0.08),))))
    code, _, err = run(solve, [path, "--out", tmp_path / "out"], capsys)
    assert code == 2 and "conditions[0]" in err and "'slow'" in err and "does not trim" in err
    assert "not converged" in err and "trims between Mach" in err


def test_import_writes_a_bring_your_own_problem_with_the_same_models(tmp_path, capsys):
    out = tmp_path / "a4_models.yaml"
    code, printed, _ = run(import_jsbsim, ["A4", "--cond", "L,3048,0.6", "-o", out], capsys)
    assert code == 0 and "wrote" in printed
    imported = load_problem(out)
    direct = load_problem(a4_problem())
    assert imported.source is None
    for axis in ("longitudinal", "lateral"):
        a, b = imported.conditions[0].state_space[axis].model, direct.conditions[0].state_space[axis].model
        assert np.allclose(a.A, b.A, rtol=1e-8, atol=1e-9) and np.allclose(a.B, b.B, rtol=1e-8, atol=1e-9)
    assert imported.conditions[0].state_space["longitudinal"].n_alpha_g_per_rad == \
        pytest.approx(direct.conditions[0].state_space["longitudinal"].n_alpha_g_per_rad, rel=1e-9)


@pytest.fixture(scope="module")
def flown_a4(tmp_path_factory):
    """The shipped A-4 problem at its first condition, flown through the whole path by the fly command."""
    tmp = tmp_path_factory.mktemp("a4")
    data = yaml.safe_load((ROOT / "problems" / "jsbsim_a4.yaml").read_text())
    data["conditions"] = data["conditions"][:1]
    path = tmp / "a4.yaml"
    path.write_text(yaml.safe_dump(data))
    result = subprocess.run([sys.executable, "-m", "fcs_design.fly", str(path), "--out", str(tmp / "fly")],
                            capture_output=True, text=True, cwd=ROOT, timeout=300)
    return result, tmp / "fly"


def test_the_a4_flies_its_design_back(flown_a4):
    result, folder = flown_a4
    assert result.returncode == 0, result.stderr
    record = json.loads((folder / "fly.json").read_text())
    (c,) = record["conditions"]
    assert c["engage_max_surface_motion_deg"] <= 0.05
    graded = [m for m in c["modes"] if "damping_ratio" in m["fitted"]]
    assert {(m["mode"], m["loop"]) for m in graded} >= {("short_period", "open"), ("short_period", "closed"),
                                                        ("dutch_roll", "open"), ("dutch_roll", "closed")}
    for m in graded:
        assert abs(m["relative_error"]["damping_ratio"]) <= 0.05, m
    # a copy of the aircraft with the SAS installed; the stock file untouched
    copy = (folder / "aircraft" / "A4" / "A4.xml").read_text()
    assert 'system file="fcs_sas"' in copy and "fcs-design/surface/fcs/elevator-pos-rad" in copy
    stock = (jsbsim.get_default_root_dir() + "/aircraft/A4/A4.xml")
    assert "fcs-design" not in open(stock).read()
    xml = (folder / "fcs_jsbsim.xml").read_text()
    assert "seed fighter" not in xml and "A4" in xml and "fcs/sas/r-stability-rad_sec" in xml


def test_engaging_an_alpha_law_in_trim_steps_no_surface(tmp_path):
    """The PA-28's pitch law feeds alpha back: referenced to its value at engagement, engaging moves nothing."""
    from fcs_design.design.run import solve_problem
    from fcs_design.io.export import export_files
    from fcs_design.io.results import solve_record
    from fcs_design.report.render import gain_schedule
    from fcs_design.sim import flight, jsbsim_fly
    from fcs_design.sources import jsbsim_source as js

    data = yaml.safe_load((ROOT / "problems" / "jsbsim_pa28.yaml").read_text())
    data["conditions"] = data["conditions"][:1]
    problem = load_problem(data)
    outcome = solve_problem(problem)
    gains = outcome.checks[0].gains
    alpha0 = problem.source.conditions[0].linearisation.trim.alpha_rad
    # fed back absolutely, the law would step the elevator by K_alpha * alpha0 on engaging
    assert math.degrees(abs(gains["K_alpha"] * alpha0)) > 1.0
    sas = export_files(gain_schedule(outcome, solve_record(outcome)))["fcs_jsbsim.xml"]
    assert "fcs/sas/alpha-from-trim-rad" in sas
    path = js.injected_copy(problem.source.source, tmp_path, problem.source.signs, system_xml=sas)
    f, moved = jsbsim_fly.fly_condition(path, problem.source, problem.conditions[0], problem.source.conditions[0],
                                        outcome.analysis.conditions[0].open_loop, outcome.checks[0].closed_loop,
                                        1e-3, "ab3", maneuvers=(flight.MANEUVERS["elevator_pulse"],), loops=(True,))
    assert moved <= jsbsim_fly.ENGAGE_TOLERANCE_RAD
    (sp,) = [m for m in f.modes if m.mode == "short_period"]
    assert abs(sp.relative_error["damping_ratio"]) <= 0.05


def test_own_aircraft_file_with_a_root_and_a_bad_removal(tmp_path, capsys):
    import shutil

    root = jsbsim.get_default_root_dir()
    shutil.copytree(f"{root}/aircraft/A4", tmp_path / "mine")
    data = a4_problem()
    data["aircraft"] = {"jsbsim": "mine/A4.xml", "root": root}
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    p = load_problem(path)
    assert not p.source.source.stock and p.source.source.aircraft_dir == (tmp_path / "mine").resolve()
    stock = load_problem(a4_problem())
    assert np.allclose(p.conditions[0].state_space["lateral"].model.A, stock.conditions[0].state_space["lateral"].model.A)
    data["aircraft"]["remove"] = ["fcs/no-such-damper"]
    path.write_text(yaml.safe_dump(data))
    code, _, err = run(solve, [path, "--out", tmp_path / "out"], capsys)
    assert code == 2 and "fcs/no-such-damper" in err and "aircraft.jsbsim" in err


def test_alpha_reference_latches_when_the_sas_is_engaged(tmp_path):
    """Any export: alpha tracked while fcs/sas/engage is 0 (no command), held from the moment it goes to 1."""
    from test_export import load_in_jsbsim

    from fcs_design.io.export import ExportAircraft, GainSchedule, ScheduledCondition, jsbsim_system

    c = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.0, "K_alpha": 0.5})
    schedule = GainSchedule("demo", "fixed", ("K_q", "K_alpha"), (c,), {"K_q": 0.0, "K_alpha": 0.5}, 24190.0,
                            aircraft=ExportAircraft("signs", trim_referenced=True, engage_default=1.0))
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(schedule))
    fdm["ic/h-sl-ft"], fdm["ic/mach"], fdm["ic/alpha-deg"] = 16000.0, 0.8, 3.0
    assert fdm.run_ic()
    alpha = fdm["aero/alpha-rad"]          # JSBSim's FCS reads the alpha of the previous frame
    assert fdm.run()
    # declared 1 and never toggled: the reference stays 0, alpha fed back absolutely (the table aircraft's case)
    assert fdm["fcs/sas/elevator-cmd-rad"] == pytest.approx(0.5 * alpha, rel=1e-6)
    fdm["fcs/sas/engage"] = 0.0
    for _ in range(3):
        fdm.run()
    assert fdm["fcs/sas/elevator-cmd-rad"] == 0.0            # tracking: no command however large alpha is
    latched = fdm["aero/alpha-rad"]
    fdm["fcs/sas/engage"] = 1.0
    for _ in range(50):
        alpha = fdm["aero/alpha-rad"]
        fdm.run()
    reference = fdm["fcs/sas/alpha-reference-rad"]
    assert reference == pytest.approx(latched, abs=1e-3) and alpha != pytest.approx(reference, abs=1e-5)
    assert fdm["fcs/sas/elevator-cmd-rad"] == pytest.approx(0.5 * (alpha - reference), rel=1e-6, abs=1e-12)


def test_body_axes_longitudinal_speeds_rotate_and_keep_the_eigenvalues():
    A = np.array([[-0.0069, 0.0139, 0.0, -32.2], [-0.0906, -0.315, 774.0, 0.0], [0.0001, -0.001, -0.4285, 0.0],
                  [0.0, 0.0, 1.0, 0.0]])
    body = to_canonical("longitudinal", ("u", "w", "q", "theta"), A, airspeed_mps=774 * FT, speed_unit="ft/s",
                        axes="body", trim_alpha_rad=0.05)
    assert np.allclose(np.sort_complex(np.linalg.eigvals(body.A)), np.sort_complex(np.linalg.eigvals(A)))
    S = body_to_stability("longitudinal", 0.05)
    assert body.transform[0, 1] == pytest.approx(S[0, 1] / 774.0)   # ΔV/U0 picks up sin(a0) w/U0


def test_a_condition_sets_its_own_jsbsim_properties():
    data = a4_problem((("full", 3048.0, 0.6), ("light", 3048.0, 0.6)))
    data["conditions"][1]["properties"] = {"propulsion/tank[0]/contents-lbs": 500.0}
    p = load_problem(data)
    full, light = (c.linearisation.trim for c in p.source.conditions)
    assert light.alpha_rad < full.alpha_rad - 0.001          # 2500 lb less fuel trims at a lower alpha
    assert p.source.conditions[1].properties == {"propulsion/tank[0]/contents-lbs": 500.0}
    bad = a4_problem()
    bad["conditions"][0]["properties"] = {"fcs/x": "heavy"}
    with pytest.raises(InputError, match=r"conditions\[0\]\.properties"):
        load_problem(bad)
