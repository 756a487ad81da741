"""The seed's printed output, pinned: ``analyze`` and ``solve`` compared exactly with
tests/golden/*.txt (stdout and stderr, the output folder and the solve time masked).

A change in a printed figure, a column, a rounding or a warning fails here. When a
change is intended, regenerate the files on purpose and review the diff:

    FCS_DESIGN_REGENERATE_GOLDEN=1 python -m pytest tests/test_golden_output.py
    git diff tests/golden/
"""

import os
import re
from pathlib import Path

import pytest

from fcs_design.commands import analyze, cli, solve

from conftest import ROOT, SEED_PROBLEM, SEED_REPORT_PROBLEM

GOLDEN = Path(__file__).parent / "golden"
REGENERATE = os.environ.get("FCS_DESIGN_REGENERATE_GOLDEN") == "1"

C3_WARNING = ("warning: C3: longitudinal table extrapolated (linear) 4.00 km beyond its data; "
              "lateral table extrapolated (linear) 0.135 Mach and 6.00 km beyond its data")


def printed(command, args, out, capsys):
    with pytest.raises(SystemExit) as info:
        cli.run(command.main, [str(a) for a in args] + ["--out", str(out)])
    captured = capsys.readouterr()
    text = f"exit {info.value.code}\n--- stdout ---\n{captured.out}--- stderr ---\n{captured.err}"
    text = text.replace(str(out), "<out>")
    # the times are the figures that change from run to run
    return mask_times(text)


def mask_times(text):
    text = re.sub(r"(iterations, )\d+\.\d+ s", r"\1<time> s", text)
    text = re.sub(r"(design points?, )\d+\.\d+ s in all", r"\1<time> s in all", text)
    # the solve line's parts (load and models, design and check, ...): wall-clock times too
    return re.sub(r"^(solve: .*)$", lambda m: re.sub(r"\d+\.\d+ s\b", "<time> s", m.group(1)), text, flags=re.M)


def compare(name, text):
    path = GOLDEN / name
    if REGENERATE:
        path.parent.mkdir(exist_ok=True)
        path.write_text(text)
    expected = path.read_text()
    assert text == expected, f"{name} changed; if on purpose, regenerate (see this module's docstring)"


CASES = {
    "analyze_seed_fighter.txt": (analyze, [SEED_PROBLEM]),
    "analyze_seed_fighter_report.txt": (analyze, [SEED_REPORT_PROBLEM]),
    "solve_seed_fighter.txt": (solve, [SEED_PROBLEM, "--no-report"]),
}


# the analyze cases write the analysis report, its figures made but not rasterised
# (conftest's unrendered_figures): only the printed output is compared here; both problems'
# analysis reports are rendered by tests/test_analyze.py's fixtures (seed_run's figures read there)
@pytest.mark.parametrize("name", list(CASES))
def test_printed_output_matches_golden_file(name, tmp_path, capsys, unrendered_figures):
    command, args = CASES[name]
    text = printed(command, args, tmp_path / "out", capsys)
    compare(name, text)


@pytest.mark.parametrize("name", list(CASES))
def test_extrapolation_warning_is_printed_once_on_stderr(name):
    stdout, stderr = (GOLDEN / name).read_text().split("--- stdout ---\n")[1].split("--- stderr ---\n")
    lines = stderr.splitlines()
    assert lines[0] == C3_WARNING and lines.count(C3_WARNING) == 1
    # solve says too the cockpit criteria the seed's dampers miss on bounds that do not gate
    # (pitch bandwidth at C1-C2, dropback at C1-C3), with what would move them
    assert all(l.startswith("warning: C") and "its bounds are unverified, so it does not gate (" in l
               for l in lines[1:])
    said = [(l.split(": ")[1], l.split(": ")[2].split(" (")[0]) for l in lines[1:]]
    expected = [("C1", "Pitch-attitude bandwidth and phase delay"), ("C1", "Pitch dropback, rate overshoot, phase rate"),
                ("C2", "Pitch-attitude bandwidth and phase delay"), ("C2", "Pitch dropback, rate overshoot, phase rate"),
                ("C3", "Pitch dropback, rate overshoot, phase rate")]
    assert said == (expected if name.startswith("solve") else [])
    assert "warning" not in stdout


def test_golden_tables_keep_four_decimals_and_real_then_imaginary():
    """What the golden files hold: 4 decimals, `re ± im i` with re < 0 < im for a stable pair."""
    text = (GOLDEN / "solve_seed_fighter.txt").read_text()
    rows = [line for line in text.splitlines() if re.match(r"C\d +(short_period|dutch_roll) ", line)]
    assert len(rows) == 6
    for row in rows:
        re_part, im_part = re.search(r"(-?\d+\.\d{4}) ± (\d+\.\d{4})i", row).groups()
        assert float(re_part) < 0 < float(im_part)
        # ωn from the printed pair, to the printed decimals
        wn = float(row.split()[5])
        assert wn == pytest.approx(abs(complex(float(re_part), float(im_part))), abs=2e-4)


def test_readme_closed_loop_is_what_solve_prints():
    """Every line of the README's solve block is a line of the golden solve output
    (the iteration count and time, which move with IPOPT, masked on both sides)."""
    readme = (ROOT / "README.md").read_text()
    block = readme.split("checks them, and prints the closed loop:\n\n```\n", 1)[1].split("```", 1)[0]
    golden = (GOLDEN / "solve_seed_fighter.txt").read_text()
    mask = lambda line: re.sub(r"in \d+ iterations, \S+ s", "in <n> iterations, <time> s", mask_times(line))
    printed_lines = {mask(line) for line in golden.splitlines()}
    lines = [line for line in block.splitlines() if line.strip() and line != "..." and not line.startswith("every")]
    assert len(lines) >= 6
    for line in lines:
        assert mask(line) in printed_lines, line
