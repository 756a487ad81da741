"""The comparison command: every designer through the same solve, one table and one figure."""

import json

import pytest
import yaml

from fcs_design.commands import cli, compare

from conftest import ROOT


def _one_condition(tmp_path):
    data = yaml.safe_load((ROOT / "problems" / "seed_fighter.yaml").read_text())
    data["aircraft"] = str(ROOT / "data" / "seed_fighter" / "aircraft.yaml")
    data["conditions"] = data["conditions"][:1]
    path = tmp_path / "one.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _run(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.run(compare.main, argv)
    return exit_.value.code, capsys.readouterr()


@pytest.mark.slow
def test_compare_writes_one_table_and_one_figure_graded_by_the_independent_check(tmp_path, capsys):
    out = tmp_path / "cmp"
    code, printed = _run([str(_one_condition(tmp_path)), "--designers", "lqr", "eigenstructure", "--out", str(out)],
                         capsys)
    assert code == 0
    assert sorted(p.name for p in out.rglob("*") if p.is_file() and not p.name.startswith(".")) == [
        "comparison.json", "comparison.md",
                                                                     "comparison.png"]
    assert (out / "figures" / "comparison.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = json.loads((out / "comparison.json").read_text())
    assert list(rows) == ["lqr", "eigenstructure"]
    for row in rows.values():
        assert row["level1_conditions"] in ("0/1", "1/1")
        assert 0.0 <= row["robust_fraction"] <= 1.0 and row["gain_norm_max"] > 0.0
        assert set(row["levels"]) >= {"short_period", "dutch_roll", "roll_subsidence"}
        assert set(row["peak_feedback_deg"]) == {"elevator", "aileron", "rudder"}
    assert "| Level 1 conditions (independent check) |" in printed.out
    # the Level 1 column is the check's: a designer's Levels agree with its misses
    for row in rows.values():
        worst = max(v for v in row["levels"].values() if v is not None)
        assert (row["level1_conditions"] == "1/1") == (worst == 1 and not row["misses"])


def test_an_unknown_designer_is_bad_input_and_nothing_is_written(tmp_path, capsys):
    out = tmp_path / "cmp"
    code, printed = _run([str(_one_condition(tmp_path)), "--designers", "qft", "--out", str(out)], capsys)
    assert code == 2 and not out.exists()
    assert printed.err.count("\n") == 1 and "qft" in printed.err


def test_compare_is_a_subcommand_of_the_console_script():
    from fcs_design.commands.entry import COMMANDS

    assert "compare" in COMMANDS


def test_the_table_has_a_column_per_designer_and_a_row_per_measure():
    row = {"level1_conditions": "1/2", "levels": {"short_period": 1, "dutch_roll": 2}, "gain_norm_max": 0.5,
           "peak_feedback_deg": {"elevator": 1.0}, "gain_margin_min_db": None, "phase_margin_min_deg": 60.0,
           "robust_fraction": 0.25, "robust_worst": "C1: dutch_roll.zeta_omega (-0.10)", "solve_time_s": 0.1}
    text = compare.table("p", {"a": row, "b": {**row, "gain_norm_max": 2.0}})
    lines = text.splitlines()
    assert lines[0] == "| p | a | b |"
    assert "| Level: dutch_roll | 2 | 2 |" in lines and "| largest gain norm | 0.500 | 2.000 |" in lines
    assert "| worst gain margin [dB] | inf | inf |" in lines
    assert any(line.startswith("| Level 1 on ±20 % plants") and "25%" in line for line in lines)


def test_the_worst_phase_margin_is_the_smallest_in_size():
    from types import SimpleNamespace as M

    # python-control signs the phase margin; -110 deg is 110 deg of margin, not less than 60
    margins = {"C1": {"pitch": M(gain_margin_db=None, phase_margin_deg=-110.0),
                      "yaw": M(gain_margin_db=12.0, phase_margin_deg=60.0)}}
    assert compare._worst_margins(margins) == (12.0, 60.0)


@pytest.mark.slow
# its figure made, not rasterised (conftest's unrendered_figures): the test above reads one
def test_lqg_ltr_is_compared_through_solve_on_an_autopilot_example(tmp_path, capsys, unrendered_figures):
    data = yaml.safe_load((ROOT / "problems" / "seed_fighter_turn.yaml").read_text())
    data["aircraft"] = str(ROOT / "data" / "seed_fighter" / "aircraft.yaml")
    data["conditions"] = data["conditions"][:1]
    path = tmp_path / "turn.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    out = tmp_path / "cmp"
    code, printed = _run([str(path), "--designers", "pole_matching", "lqg_ltr", "--out", str(out)], capsys)
    assert code == 0
    rows = json.loads((out / "comparison.json").read_text())
    lqg = rows["lqg_ltr"]
    # its compensator's command is measured (ideal surfaces), its norm is the compensator's
    assert set(lqg["peak_feedback_deg"]) == {"elevator", "aileron", "rudder"} and lqg["gain_norm_max"] > 1.0
    assert all(v == 0.0 for v in lqg["gains"]["C1"].values())
    for row in rows.values():
        assert 0.9 < row["tracking"]["K_phi"]["worst_final"] < 1.05
        assert row["tracking"]["K_phi"]["beta_peak_per_phi"] < 0.05
    assert "| worst φ/φc 20 s after a reference step |" in printed.out
