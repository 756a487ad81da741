"""The hand-made mutants of issue 23, each against the test that names its physics.

Copies the package, tests, problems and data to a scratch folder, applies one mutant
at a time (a one-line text replacement, asserted to match once), runs the test(s)
written against it and reports whether they failed (killed) -- then restores the file.
The working tree is never touched.

    python benchmarks/hand_mutants.py            # every mutant
    python benchmarks/hand_mutants.py margins    # those whose name contains "margins"

Exit 1 if any mutant survives its test.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
T = "tests/test_physics_mutants.py::"

# name, file, original text, mutant text, tests that must fail
MUTANTS = [
    ("envelope neighbours one way", "fcs_design/design/envelope.py",
     "for a, b in ((lower, upper), (upper, lower)):", "for a, b in ((lower, upper),):",
     [T + "test_every_point_of_a_row_has_its_nearest_neighbour_in_the_rows_beside_it"]),
    ("margins 0.06 rad/s", "fcs_design/qualities/margins.py",
     "MIN_FREQUENCY_RADPS = 2.0 * math.pi * 0.06", "MIN_FREQUENCY_RADPS = 0.06",
     [T + "test_margins_start_at_006_hz_which_is_0377_rads"]),
    ("margins min(down)", "fcs_design/qualities/margins.py",
     "reduction = _db(max(down)) if down else None", "reduction = _db(min(down)) if down else None",
     [T + "test_gain_reduction_margin_is_the_first_crossing_met_as_the_gain_falls"]),
    ("equivalent roll without delay", "fcs_design/qualities/equivalent_systems.py",
     "level = max(_roll_level(e.roll_time_constant_s, spec), e.delay_level)",
     "level = _roll_level(e.roll_time_constant_s, spec)",
     [T + "test_an_equivalent_delay_of_level2_makes_the_roll_fit_level2[first_order]"]),
    ("equivalent lateral without delay", "fcs_design/qualities/equivalent_systems.py",
     "level = max(roll_level, dutch_level, e.delay_level)", "level = max(roll_level, dutch_level)",
     [T + "test_an_equivalent_delay_of_level2_makes_the_roll_fit_level2[dutch_roll]"]),
    ("ideal surface feedback sign", "fcs_design/qualities/time_response.py",
     "u = u + k[:, None] * np.where(", "u = u - k[:, None] * np.where(",
     [T + "test_an_ideal_surface_deflection_is_what_drives_the_airframe"]),
    ("aircraft du/U0 without m->ft", "fcs_design/sim/aircraft_xml.py",
     "lambda c: c.airspeed_mps / 0.3048)", "lambda c: c.airspeed_mps)",
     [T + "test_jsbsim_speed_derivatives_are_per_unit_speed_change"]),
    ("aircraft Ixz sign", "fcs_design/sim/aircraft_xml.py",
     '("ixz", aircraft.Ixz_kgm2)', '("ixz", -aircraft.Ixz_kgm2)',
     [T + "test_jsbsim_rolls_into_yaw_through_the_aircrafts_product_of_inertia"]),
    ("lateral polynomial roll + spiral", "fcs_design/design/pole_matching.py",
     "[roll - spiral, -roll * spiral]", "[roll + spiral, -roll * spiral]",
     [T + "test_designed_lateral_modes_are_the_closed_loops_eigenvalues"]),
    ("max_margin maximising nothing", "fcs_design/design/pole_matching.py",
     "objective = -self.t + 1e-3 * (effort + smooth)", "objective = -0.0 * self.t + 1e-3 * (effort + smooth)",
     [T + "test_max_margin_moves_the_design_away_from_the_level1_boundary"]),
    ("schedule row sorted by altitude", "fcs_design/design/schedule.py",
     "members = sorted(row, key=lambda i: (float(points[i][1]), i))",
     "members = sorted(row, key=lambda i: (float(points[i][0]), i))",
     [T + "test_a_schedule_row_given_out_of_mach_order_interpolates_in_mach"]),
]


def main(argv):
    wanted = [m for m in MUTANTS if not argv or any(a in m[0] for a in argv)]
    with tempfile.TemporaryDirectory() as scratch:
        work = Path(scratch)
        for item in ("fcs_design", "tests", "problems", "data"):
            shutil.copytree(ROOT / item, work / item, ignore=shutil.ignore_patterns("__pycache__"))
        for item in ("pyproject.toml", "README.md"):
            shutil.copy(ROOT / item, work / item)
        survivors = 0
        for name, file, old, new, tests in wanted:
            path = work / file
            original = path.read_text()
            assert original.count(old) == 1, (name, file, old)
            path.write_text(original.replace(old, new))
            try:
                run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                                      "-o", "addopts=", *tests], cwd=work, capture_output=True, text=True,
                                     env={**__import__("os").environ, "PYTHONPATH": str(work), "MPLBACKEND": "Agg"})
            finally:
                path.write_text(original)
            killed = run.returncode != 0
            survivors += not killed
            why = next((line.strip() for line in run.stdout.splitlines() if line.startswith("E ")), "")
            print(f"{'killed  ' if killed else 'SURVIVED'} {name:34s} {file}: {why[:110]}")
        # and the tests pass without any mutant
        clean = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
                                "tests/test_physics_mutants.py"], cwd=work, capture_output=True, text=True,
                               env={**__import__("os").environ, "PYTHONPATH": str(work), "MPLBACKEND": "Agg"})
        print(f"unmutated: {clean.stdout.strip().splitlines()[-1]}")
    return 1 if survivors or clean.returncode else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
