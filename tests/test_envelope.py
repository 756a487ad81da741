"""The envelope: neighbours over altitude x Mach, the points checked between design points,
refinement where they fail, and the solve command on a small envelope."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
import yaml

from fcs_design.commands import solve
from fcs_design.design.envelope import midpoints, neighbour_pairs
from fcs_design.design.run import solve_problem
from fcs_design.design.verify import check_condition
from fcs_design.io.problem import ConditionSpec, flight_condition, load_problem
from fcs_design.plant.atmosphere import get_model
from fcs_design.qualities.analysis import build_models

from conftest import ROOT
from test_cli_bad_input import problem_file, run

# two altitude rows of the tables, wide Mach steps: the 8 km row fails between its points
SMALL = ((0.0, 0.6), (0.0, 0.89), (8000.0, 0.7), (8000.0, 1.505))


def small_problem(points=SMALL, **design):
    return {"name": "small_envelope", "aircraft": str(ROOT / "data/seed_fighter/aircraft.yaml"),
            "atmosphere": "report", "flying_qualities": {"class": "IV", "category": "A"},
            "conditions": [{"name": f"P{i}", "altitude_m": h, "mach": m} for i, (h, m) in enumerate(points)],
            "design": {"interpolation": "altitude_mach", "margin": 0.0, **design}}


def test_neighbours_follow_mach_along_a_row_and_the_nearest_point_across_rows():
    h = [0.0, 0.0, 0.0, 3000.0, 3000.0]
    m = [0.6, 0.7, 0.9, 0.65, 1.0]
    assert neighbour_pairs(h, m) == ((0, 1), (0, 3), (1, 2), (1, 3), (2, 4), (3, 4))
    # the seed: one point per altitude, a chain in altitude (not in q̄) order
    assert neighbour_pairs([8000.0, 14000.0, 5000.0], [0.8, 1.4, 0.8]) == ((0, 1), (0, 2))


def test_midpoints_along_mach_between_rows_and_at_cell_centres_inside_both_rows():
    points = midpoints([0.0, 0.0, 3000.0, 3000.0, 3000.0], [0.6, 0.8, 0.6, 0.7, 1.0])
    got = {(p.kind, p.altitude_m, p.mach) for p in points}
    assert got == {("mach", 0.0, 0.7), ("mach", 3000.0, 0.65), ("mach", 3000.0, 0.85),
                   ("altitude", 1500.0, 0.6), ("altitude", 1500.0, 0.7), ("altitude", 1500.0, 0.8),
                   ("cell", 1500.0, 0.65), ("cell", 1500.0, 0.75)}
    # nothing between the rows beyond Mach 0.8, where the 0 km row has no data


def test_the_envelope_problem_holds_the_tables_points_c1_and_c2():
    p = load_problem("problems/seed_fighter_envelope.yaml")
    points = {(c.condition.altitude_m, c.condition.mach) for c in p.conditions}
    rows = [line.split(",")[:2] for line in (ROOT / "data/seed_fighter/longitudinal.csv").read_text().splitlines()[1:]]
    table = {(1000.0 * float(h), float(m)) for h, m in rows if float(h) <= 8.0}
    assert points == table | {(8000.0, 0.8)} and len(p.conditions) == 29
    named = {c.name: (c.condition.altitude_m, c.condition.mach) for c in p.conditions}
    assert named["C1"] == (5000.0, 0.8) and named["C2"] == (8000.0, 0.8)
    assert p.design.interpolation == "altitude_mach"


def independent_gains(points, gains, altitude_m, mach):
    """Linear in Mach along each altitude (held beyond its points), then linear in altitude.

    ``points``: (name, altitude_m, mach) of the design points; ``gains``: {gain: {name: value}}.
    """
    rows = sorted({h for _, h, _ in points})
    out = {}
    for g in gains:
        along = [np.interp(mach, *zip(*sorted((m, gains[g][name]) for name, h, m in points if h == row)))
                 for row in rows]
        out[g] = float(np.interp(altitude_m, rows, along))
    return out


@pytest.fixture(scope="module")
def refined_on_a_terminal():
    """The small envelope solved once, on a stderr that says it is a terminal:
    (problem, outcome, what it wrote there)."""
    from fcs_design.design import between

    problem, terminal = load_problem(small_problem()), _Terminal()
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(between.sys, "stderr", terminal)
        outcome = solve_problem(problem)
    return problem, outcome, "".join(terminal.text)


@pytest.fixture(scope="module")
def refined(refined_on_a_terminal):
    """(problem, outcome) of the small envelope solved once."""
    return refined_on_a_terminal[:2]


def test_failing_midpoints_become_design_points_until_every_point_is_level1(refined):
    problem, outcome = refined
    assert outcome.added and all(name.startswith("added_") for name in outcome.added)
    names = [c.name for c in outcome.analysis.conditions]
    assert names[:4] == ["P0", "P1", "P2", "P3"] and names[4:] == list(outcome.added)
    assert outcome.all_level1 and all(c.level1 for c in outcome.checks)
    assert outcome.between and all(b.level1 for b in outcome.between)


def test_midpoints_are_checked_with_the_schedules_gains_by_the_independent_check(refined):
    problem, outcome = refined
    conditions = outcome.analysis.conditions
    gains = {g: {c.name: check.gains[g] for c, check in zip(conditions, outcome.checks)}
             for g in outcome.config.gains}
    points = [(c.name, c.condition.altitude_m, c.condition.mach) for c in conditions]
    for b in outcome.between[::3]:
        p = b.point
        want = independent_gains(points, gains, p.altitude_m, p.mach)
        assert b.gains == pytest.approx(want, rel=1e-12)
        spec = ConditionSpec(p.name, flight_condition(p.name, p.altitude_m, p.mach, get_model("report")))
        lon, lat, *_ = build_models(problem, spec)
        assert check_condition(p.name, lon, lat, want, problem.flying_qualities).level1 == b.level1


def test_without_room_to_add_points_the_failure_is_reported_not_hidden(capsys):
    outcome = solve_problem(load_problem(small_problem(max_added_points=0)))
    assert "checking between" not in capsys.readouterr().err     # stderr not a terminal: no progress
    assert not outcome.all_level1 and not outcome.added
    assert all(c.level1 for c in outcome.checks)          # the design points themselves pass
    assert any(not b.level1 for b in outcome.between)
    assert any("max_added_points = 0" in line for line in outcome.diagnosis)


def test_smoothness_pulls_neighbours_together():
    spread = {}
    for weight in (0.0, 20.0):
        o = solve_problem(load_problem(small_problem(smoothness=weight, max_added_points=0)))
        pairs = neighbour_pairs(o.plants.altitude_m, o.plants.mach)
        spread[weight] = sum((o.design.gains[g][i] - o.design.gains[g][j]) ** 2
                             for g in o.design.gains for i, j in pairs)
    assert spread[20.0] < 0.5 * spread[0.0]


def _without_roll_performance(problem):
    """The problem with every criterion but roll performance selected.

    MIL-F-8785C 3.3.4 roll performance (full stick, 90 deg in 1.3 s for Class IV Category A
    at Level 1, a row the toolkit could not verify) is not met at some of these points
    with these dampers (the roll damper costs roll rate; there is no command path yet):
    the solve then exits 1 and writes no gains. These tests are about the envelope's
    files, so that criterion is deselected here, not weakened.
    """
    from fcs_design.qualities.criteria import registered

    problem["flying_qualities"]["criteria"] = [c.name for c in registered() if c.name != "roll_performance"]
    return problem


@pytest.fixture(scope="module")
def solved_envelope(tmp_path_factory):
    """``solve --no-report`` of the small envelope problem, once for the two tests reading it:
    (exit code, stdout, stderr, output folder)."""
    import contextlib
    import io

    from fcs_design.commands import cli

    tmp = tmp_path_factory.mktemp("envelope")
    path = problem_file(tmp, text=yaml.safe_dump(_without_roll_performance(small_problem())))
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), pytest.raises(SystemExit) as info:
        cli.run(solve.main, [str(path), "--out", str(tmp / "out"), "--no-report"])
    return info.value.code, out.getvalue(), err.getvalue(), tmp / "out"


def test_solve_writes_every_design_point_and_the_checked_midpoints(solved_envelope):
    code, out, err, folder = solved_envelope
    assert code == 0, err
    assert "points added" in out and "between design points:" in out and " s in all" in out
    results = json.loads((folder / "results.json").read_text())
    env = results["envelope"]
    assert env["not_level1"] == 0 and env["checked"] == len(env["points"]) > 0 and env["added_points"]
    assert all(p["closed_loop_level"] == 1 and p["level1"] for p in env["points"])
    with open(folder / "gains.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert [r["name"] for r in rows] == [c["name"] for c in results["conditions"]]
    assert set(env["added_points"]) <= {r["name"] for r in rows}


def test_report_section_and_figures_name_the_added_and_checked_points(refined):
    from fcs_design.io.results import solve_record
    from fcs_design.plotting.envelope import envelope_figures, gain_surface_data
    from fcs_design.report.render import _envelope_markdown

    _, outcome = refined
    record = solve_record(outcome)
    env = record["envelope"]
    text = "\n".join(_envelope_markdown(env, record["design"]["gains"]))
    assert "Between the design points" in text and all(a in text for a in env["added_points"])
    assert f"{env['checked']} of {env['checked']} are Level 1" in text and env["worst"]["name"] in text
    assert all(p["name"] in text for p in env["points"])
    (n1, _, maps), (n2, _, surfaces) = envelope_figures(record["conditions"], record["design"]["gains"], env)
    assert (n1, n2) == ("level_maps.png", "gain_surfaces.png")
    assert len(maps.axes) == 10 and len([a for a in surfaces.axes if a.get_title()]) == 3
    # every design point and every checked point is drawn on each level map
    ax = maps.axes[1]
    drawn = sum(len(c.get_offsets()) for c in ax.collections)
    assert drawn == len(record["conditions"]) + env["checked"]
    # the surface holds the design points' own gains at the design points
    H, M, V = gain_surface_data(record["conditions"], "K_q", n_altitude=2, n_mach=2)
    corner = next(c for c in record["conditions"] if c["altitude_m"] == 0.0 and c["mach"] == M[0, 0])
    assert V[0, 0] == pytest.approx(corner["gains"]["K_q"], rel=1e-12)


@pytest.mark.parametrize("design, message", [
    ({"schedule": "fixed", "interpolation": "altitude_mach"}, "design.interpolation: altitude_mach interpolates"),
    ({"interpolation": "spline"}, "design.interpolation: expected one of qbar, altitude_mach"),
    ({"interpolation": "altitude_mach", "max_added_points": 2.5}, "design.max_added_points: expected a whole"),
])
def test_bad_envelope_settings_are_refused(tmp_path, capsys, design, message):
    path = problem_file(tmp_path, lambda d: d.update({"design": design}))
    code, out, err = run(solve, [path, "--out", tmp_path / "out"], capsys)
    assert code == 2 and message in err and not (tmp_path / "out").exists()


class _Terminal:
    """A stderr that says it is a terminal and keeps what is written."""

    def __init__(self):
        self.text = []

    def isatty(self):
        return True

    def write(self, s):
        self.text.append(s)

    def flush(self):
        pass


def test_progress_on_a_terminal_only(refined_on_a_terminal):
    # the refined problem above, solved on a terminal; test_without_room_to_add_points_the_
    # failure_is_reported_not_hidden solves with stderr not a terminal and sees no progress
    text = refined_on_a_terminal[2]
    assert "checking between them" in text and "designing again" in text


def test_jsbsim_computes_the_gains_the_check_verified(tmp_path, solved_envelope):
    """The solve's own fcs_jsbsim.xml, flown at a checked point: the commands are the gains checked there."""
    import jsbsim  # a test dependency: its absence fails the suite, never skips it

    from test_export import M_PER_FT, fly, load_in_jsbsim

    code, _, err, folder = solved_envelope   # the solve above, once for both tests
    assert code == 0, err
    results = json.loads((folder / "results.json").read_text())
    conditions = [(c["name"], c["altitude_m"], c["mach"]) for c in results["conditions"]]
    gains = {g: {c["name"]: c["gains"][g] for c in results["conditions"]} for g in results["design"]["gains"]}
    point = next(p for p in results["envelope"]["points"] if p["kind"] == "cell")
    assert independent_gains(conditions, gains, point["altitude_m"], point["mach"]) == \
        pytest.approx(point["gains"], rel=1e-9)
    fdm = load_in_jsbsim(jsbsim, tmp_path / "jsbsim", (folder / "fcs_jsbsim.xml").read_text())
    fly(fdm, point["altitude_m"] / M_PER_FT, point["mach"],
        lambda state: independent_gains(conditions, gains, state["position/h-sl-ft"] * M_PER_FT,
                                        state["velocities/mach"]))


def test_a_failing_point_at_a_new_altitude_brings_its_row():
    from types import SimpleNamespace as NS

    from fcs_design.design.between import _to_add
    from fcs_design.design.envelope import Midpoint

    design = NS(analysis=NS(conditions=[NS(condition=NS(altitude_m=h)) for h in (0.0, 0.0, 8000.0)]))
    between = [NS(point=Midpoint(f"{k}{m}", k, h, m), level1=ok) for k, h, m, ok in (
        ("mach", 0.0, 0.7, False), ("altitude", 4000.0, 0.7, True), ("altitude", 4000.0, 0.9, False),
        ("cell", 4000.0, 0.8, True), ("altitude", 4000.0, 1.1, True))]
    failing = [b for b in between if not b.level1]
    assert [p.name for p in _to_add(failing, between, design)] == ["mach0.7", "altitude0.9", "altitude0.7",
                                                                    "altitude1.1"]
    assert [p.name for p in _to_add(failing[:1], between, design)] == ["mach0.7"]
