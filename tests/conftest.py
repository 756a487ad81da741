import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SEED_PROBLEM = ROOT / "problems" / "seed_fighter.yaml"          # consistent model (default)
SEED_REPORT_PROBLEM = ROOT / "problems" / "seed_fighter_report.yaml"  # linear_model: report
SEED_AIRCRAFT = ROOT / "data" / "seed_fighter" / "aircraft.yaml"


@pytest.fixture(autouse=True)
def _repo_cwd(monkeypatch):
    # doctests and relative paths in examples are written from the repository root
    monkeypatch.chdir(ROOT)
    os.environ.setdefault("MPLBACKEND", "Agg")


# -- the slow marker -----------------------------------------------------------------------
# `python -m pytest -m "not slow"` is the suite a developer runs often; the README's
# `python -m pytest` (and CI) runs everything. A test is slow here when it takes more than
# about a second of CPU (measured with --durations on two cores): whole solves with their
# report, flights, IPOPT on hard problems, figure rendering. Listed here rather than
# decorated in each file so that the list is one place (a test may also carry
# @pytest.mark.slow itself); tests/test_suite_rules.py checks that every name still exists.
SLOW_MODULES = {
    "tests/test_report_worker.py",        # three reports drawn, one in a forked worker
    "tests/test_design_figures.py",       # the four design figures rendered per test
    "tests/test_robust_design.py",        # the robust design (200 plants) and its certificate
    "tests/test_fly.py",                  # JSBSim flights
    "tests/test_fly_full_loop.py",
    "tests/test_golden_output.py",        # whole commands, printed output against tests/golden
}
SLOW_TESTS = {
    "README.md::README.md",               # fd.solve and fd.write_outputs with the report
    "tests/test_loop_config.py::test_higher_order_pade_delays_are_designed_and_ready",
    "tests/test_loop_config.py::test_a_transport_delay_is_designed_for_and_checked",
    "tests/test_solve_cli.py::test_impossible_limits_exit_1_with_diagnosis_and_no_gain_files",
    "tests/test_margins_grid.py::test_the_chord_ratio_is_the_minimum_along_the_chord",
    "tests/test_perturbation.py::test_fraction_reproduced_by_resampling_with_another_seed",
    "tests/test_outputs.py::test_analyze_after_solve_leaves_no_gain_files",
    "tests/test_outputs.py::test_concurrent_writers_never_mix_their_sets",
    "tests/test_outputs.py::test_write_error_exit_code_is_3",
    "tests/test_outputs.py::test_failing_solve_leaves_no_old_gain_files",
    "tests/test_outputs.py::test_sigint_exits_130_with_the_previous_set_intact",
    "tests/test_margin_constraints.py::test_perturbed_plants_keep_the_robust_margin_and_the_nominal_ones_the_design_margin",
    "tests/test_envelope.py::test_report_section_and_figures_name_the_added_and_checked_points",
    "tests/test_envelope.py::test_jsbsim_computes_the_gains_the_check_verified",
    "tests/test_envelope.py::test_progress_on_a_terminal_only",
    "tests/test_envelope.py::test_solve_writes_every_design_point_and_the_checked_midpoints",
    "tests/test_cli_bad_input.py::test_analyze_strict",
    "tests/test_cli_bad_input.py::test_copied_problem_resolves_paths_from_its_own_folder",
    "tests/test_cli_bad_input.py::test_subprocess_prints_no_traceback",
    "tests/test_designer_settings.py::test_a_larger_smoothness_gives_closer_neighbour_gains",
    "tests/test_designer_settings.py::test_diagnosis_amount_is_the_shortfall_from_the_checks_own_eigenvalues",
    "tests/test_api.py::test_statespace_of_the_closed_loop_is_the_checked_one",
    "tests/test_lmi.py::test_seed_fighter_vertices_of_the_derivative_box",
    "tests/test_api.py::test_the_commands_run_as_modules_and_as_the_console_script_without_shadowing_the_api",
    "tests/test_equivalent_systems.py::test_every_input_form_gives_the_same_fit",
    "tests/test_design_rules.py::test_level1_without_the_margin_is_a_warning_not_a_failure",
    "tests/test_design_rules.py::test_a_damper_may_not_remove_damping_unless_told",
    "tests/test_check_batched.py::test_the_python_assignment_is_the_numpy_one_ties_included",
    "tests/test_cli_bad_input.py::test_utf8_bom_in_a_table_is_accepted",
    "tests/test_figure_content.py::test_cap_figure_plots_each_condition_open_and_closed",
    "tests/test_check.py::test_hand_written_forms_give_the_same_grades",
    "tests/test_check.py::test_check_of_solves_own_gains_agrees_with_solve",
    "tests/test_time_response.py::test_response_figures_draw_open_and_closed_loop_of_each_trace",
    "fcs_design/plotting/design.py::fcs_design.plotting.design.design_figures",   # doctests
    "fcs_design/design/lmi.py::fcs_design.design.lmi.design_pole_region",
    "fcs_design/api.py::fcs_design.api",
    "tests/test_physics_mutants.py::test_jsbsim_rolls_into_yaw_through_the_aircrafts_product_of_inertia",
    "tests/test_physics_mutants.py::test_jsbsim_speed_derivatives_are_per_unit_speed_change",
}
# a test using one of these (module-scoped, each a whole solve with its report) is slow
SLOW_FIXTURES = {"seed_solved", "seed_run", "seed_standard_run", "refined"}


def _listed(item):
    path = item.nodeid.split("::", 1)[0]
    return (path in SLOW_MODULES or item.nodeid.split("[", 1)[0] in SLOW_TESTS
            or not SLOW_FIXTURES.isdisjoint(getattr(item, "fixturenames", ())))


def pytest_collection_modifyitems(config, items):
    slow = pytest.mark.slow
    for item in items:
        if _listed(item):
            item.add_marker(slow)
