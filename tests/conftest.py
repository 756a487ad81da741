import os
from pathlib import Path

# One OpenBLAS thread per test process, set before numpy is first imported (here, in the
# process that starts the pytest-xdist workers, which inherit it, and in a `-n 0` run):
# by default OpenBLAS starts a thread per core, so two workers on two cores run four,
# which spin waiting for each other. Measured on 2026-12-20 under load 8: `fly` of
# seed_fighter_lqg at two conditions (tests/test_lqg_ltr_solve.py), whose mode fits are
# numpy.linalg.lstsq, 58.7 s of CPU with them and 20.4 s with one. A value set by the
# user is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SEED_PROBLEM = ROOT / "problems" / "seed_fighter.yaml"          # consistent model (default)
SEED_REPORT_PROBLEM = ROOT / "problems" / "seed_fighter_report.yaml"  # linear_model: report
SEED_AIRCRAFT = ROOT / "data" / "seed_fighter" / "aircraft.yaml"


@pytest.fixture(autouse=True)
def _repo_cwd(monkeypatch):
    # doctests and relative paths in examples are written from the repository root
    monkeypatch.chdir(ROOT)
    os.environ.setdefault("MPLBACKEND", "Agg")


def _unrendered_png(fig, dpi=110):
    return b"\x89PNG\r\n\x1a\nnot rendered (tests/conftest.py)"


@pytest.fixture
def unrendered_figures(monkeypatch):
    """The report's figures made but not rasterised: fcs_design.report.render.png (Agg,
    about a third of a second a figure) returns a stub. For a test that writes a whole
    report but asserts nothing of its figures' pixels (an exit code, a diagnosis, which
    files are written); the figures themselves are drawn by the figure tests and by the
    tests reading a real report (tests/test_solve_cli.py's seed_solved, tests/solved_runs.py)."""
    from fcs_design.report import render

    monkeypatch.setattr(render, "png", _unrendered_png)


def _with_unrendered_figures(item):
    """``unrendered_figures`` for an item this folder's fixtures do not reach (the README's
    doctest, collected from the repository root): its run wrapped instead."""
    run = item.runtest

    def runtest():
        from fcs_design.report import render

        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(render, "png", _unrendered_png)
            run()
    item.runtest = runtest


# The README's example writes seed_fighter's whole report (fd.write_outputs) and shows the
# names of the files that are not figures: its figures are made, not rasterised (about 4 s of
# its 9 s of CPU, 2026-12-20); the same report is rendered by tests/test_solve_cli.py's
# seed_solved (the `solve` command on problems/seed_fighter.yaml) and its figures read there.
UNRENDERED_DOCTESTS = {"README.md::README.md"}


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
    "tests/test_mutants_certificate.py",  # the LMI certificate re-solved on augmented plants (cvxpy), ~2 s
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
    # each over about half a second of CPU (user + sys of the test, children included, by
    # resource.getrusage around each test under `-n 2`, 2026-12-19): out of the fast subset
    "tests/test_cli_bad_input.py::test_unstable_unidentified_condition_is_never_level1",
    "tests/test_reliability.py::test_two_million_yaml_values_are_refused_fast_before_composing",
    "tests/test_reliability.py::test_limits_too_small_to_move_the_surface_make_the_condition_not_ready",
    "tests/test_reliability.py::test_a_subprocess_crash_free_bad_input_exit_code",
    "tests/test_pilot_criteria.py::test_seed_fighter_combat_full_is_graded_on_every_criterion_and_says_what_it_misses",
    "tests/test_equivalent_systems.py::test_condition_equivalents_grade_the_delay_a_modal_grade_cannot_see",
    "tests/test_equivalent_systems.py::test_seed_full_roll_fits_with_the_dutch_roll_where_the_first_order_form_is_noticeable",
    "tests/test_loop_elements.py::test_notch_lead_lag_and_second_order_actuator_are_designed_checked_exported_and_reported",
    "tests/test_loop_elements.py::test_the_notch_changes_what_the_check_sees",
    "tests/test_loop_elements.py::test_a_users_own_kind_registers_and_flows_to_closed_loop_check_and_gains_json",
    "tests/test_margins_honest.py::test_margins_are_python_controls",
    "tests/test_margins_honest.py::test_the_disk_margin_is_graded_over_the_band_only",
    "tests/test_time_response_composed.py::test_the_standard_manoeuvres_of_the_full_loops_match_the_plain_rk4",
    "tests/test_design.py::test_limits_making_level1_impossible_are_diagnosed",
    "tests/test_design.py::test_check_catches_an_optimiser_claiming_success_wrongly",
    "tests/test_check.py::test_lateral_only_problem_through_solve_and_check",
    "tests/test_check.py::test_gains_designed_with_other_loop_elements_are_graded_on_the_problems",
    "tests/test_jsbsim_source.py::test_a4_models_agree_with_an_independent_fglinearization",
    "tests/test_jsbsim_source.py::test_import_writes_a_bring_your_own_problem_with_the_same_models",
    "tests/test_jsbsim_source.py::test_engaging_an_alpha_law_in_trim_steps_no_surface",
    "tests/test_margins.py::test_seed_full_results_carry_margins_per_loop",
    "tests/test_margins.py::test_modes_met_but_margins_not_is_exit_1_with_the_diagnosis",
    "tests/test_laws.py::test_five_state_design_matches_the_four_state_one",
    "tests/test_laws.py::test_real_loop_design_is_level1_and_keeps_element_poles_fast",
    "tests/test_physics_mutants.py::test_an_equivalent_delay_of_level2_makes_the_roll_fit_level2",
    "tests/test_margin_constraints.py::test_the_seed_full_loops_keep_their_margins_designed",
    "tests/test_margin_constraints.py::test_the_roll_factor_is_not_matched_to_the_washouts_root",
    "tests/test_margin_constraints.py::test_the_roll_factor_stays_right_of_the_actuators_factors",
    "tests/test_envelope.py::test_without_room_to_add_points_the_failure_is_reported_not_hidden",
    "tests/test_envelope.py::test_smoothness_pulls_neighbours_together",
    "tests/test_designer_settings.py::test_per_condition_limits_on_k_q_and_k_p_are_honoured",
    "tests/test_designer_settings.py::test_every_limit_holds_under_the_qbar_schedule",
    "tests/test_designer_settings.py::test_a_tiny_max_iter_is_reported_as_not_converged",
    "tests/test_designer_settings.py::test_gains_limited_by_the_independent_check_match_own_eigenvalues",
    "tests/test_design_rules.py::test_roll_time_constant_floor_is_kept",
    "tests/test_design_rules.py::test_the_747_yaw_damper_whose_roll_target_the_rudder_cannot_reach_has_one_verdict",
    "tests/test_criteria_registry.py::test_a_users_criterion_checked_only_fails_the_check_it_is_not_designed_for",
    "tests/test_criteria_registry.py::test_a_requirement_the_designer_cannot_pose_is_said_not_dropped",
    "tests/test_time_response.py::test_a_large_elevator_step_is_held_at_the_stop_and_the_rate_limit",
    "tests/test_layers.py::test_every_unit_has_a_layer",
    "tests/test_layers.py::test_no_import_goes_up_a_layer",
    "tests/test_layers.py::test_no_cycle_between_packages",
    "tests/test_lqg_ltr_solve.py::test_the_check_closes_the_compensator_assembled_by_hand",
    "tests/test_cockpit_design.py::test_jsbsim_computes_the_exported_prefilter",
    "tests/test_lateral_prefilters.py::test_jsbsim_computes_the_exported_roll_and_yaw_prefilters",
    "tests/test_prefilter_responses.py::test_condition_responses_and_the_full_pull_take_the_prefilters",
    "tests/test_cli_bad_input.py::test_two_conditions_at_one_point_are_refused_before_designing",
    "tests/test_fit.py::test_a_pair_stays_a_pair",
    "tests/test_fit.py::test_two_pairs_and_two_real_roots_each_found",
    "tests/test_lqg_ltr_solve.py::test_seed_fighter_lqg_is_level1_and_ready_by_the_check_with_its_recovered_margins",
    "tests/test_margins.py::test_crossovers_are_python_controls",
    "tests/test_equivalent_systems.py::test_condition_equivalents_refuses_an_unknown_roll_form",
    "tests/test_time_response.py::test_a_second_order_actuator_holds_its_limits_too",
    "tests/test_designer_settings.py::test_a_heavier_weight_gives_a_smaller_gain",
    "tests/test_figure_content.py::test_cap_figure_regions_are_the_level_bands",
    # over half a second of CPU in the fast subset's --durations (2026-12-20, quiet, after the merges)
    "tests/test_forked.py::test_the_loop_checks_with_the_worker_give_the_same_record",
    # the same, session 8 (2026-12-20 06:40, quiet): the two read the shared full_c1_report solve
    "tests/test_forked.py::test_the_pilot_paths_blocks_give_the_same_grades_wherever_they_are_graded",
    "tests/test_forked.py::test_the_work_started_before_the_check_serves_only_the_gains_it_was_started_on",
    "tests/test_margins_honest.py::test_a_crossover_with_phase_lead_has_a_negative_margin_and_its_delay_margin_is_the_lag_to_minus_one",
    "tests/test_loop_elements_jsbsim.py::test_notch_lead_lag_integrator_and_second_order_actuator_are_what_the_design_used",
    "tests/test_margins_honest.py::test_the_cubic_of_the_issue_is_unstable_and_says_so",
    "tests/test_linear_model.py::test_statespace_export",
    "tests/test_independent_check.py::test_own_n_alpha_on_the_report_model",
    "tests/test_laws.py::test_adjugate_rows_give_the_eigenvector_ratio",
    "tests/test_lmi.py::test_double_integrator_region",
    "tests/test_jsbsim_source.py::test_own_aircraft_file_with_a_root_and_a_bad_removal",
    # the mutation tests' module set-ups and calls over about 0.3 s of CPU (2026-12-20 09:05, quiet)
    "tests/test_mutants_certificate.py::test_one_certificate_per_axis_on_its_own_derivatives_vertices",
    "tests/test_mutants_certificate.py::test_a_feasible_certificate_is_a_state_feedback_placing_every_augmented_vertex_in_the_region",
    "tests/test_mutants_robustness.py::test_the_box_is_mixed_so_that_every_count_is_a_count",
    "tests/test_mutants_robustness.py::test_every_condition_in_the_problems_order_unless_named",
    "tests/test_mutants_robustness.py::test_more_vertices_than_the_check_grades_are_skipped_and_the_samples_kept",
    # the fast subset's only tests that import python-control (about 0.7 s of CPU in each worker
    # that imports it: found by removing it from sys.modules before each test, 2026-12-20)
    "tests/test_lqr.py::test_the_full_state_gain_is_python_controls_lqr",
    "tests/test_physics_mutants.py::test_designed_lateral_modes_are_the_closed_loops_eigenvalues",
    "tests/test_margins_grid.py::test_a_narrow_notch_below_one_has_both_crossovers",
    "tests/test_margins_grid.py::test_a_defective_loop_takes_the_solves_and_has_python_controls_margins",
    "tests/test_mutation_gaps.py::test_statespace_export_labels_states_and_outputs",
    "tests/test_mutants_robustness.py::test_each_sets_fractions_are_the_one_plant_checks_counted",
    # reads solved_runs.combat_full (a 3 s solve the fast subset does not otherwise make)
    "tests/test_cockpit_design.py::test_the_export_schedule_reads_the_command_and_prefilter_tables_built_once",
    # the fast subset's own calls over about 0.3 s of CPU (pytest_runtest_call, getrusage, `-m "not slow"`
    # under `-n 2`, 2026-12-20 07:55, session 9): 30 s for the fast subset on two cores needs
    # the edit loop's tests to average about 30 ms; a parametrised case may be listed alone
    "tests/test_margins_honest.py::test_the_criterion_grades_stability_and_the_disk_margin",
    "tests/test_margins.py::test_disk_margin_is_python_controls",
    "tests/test_cockpit_design.py::test_the_designer_poses_the_bandwidth_and_the_check_finds_it",
    "tests/test_figure_content.py::test_dutch_roll_figure_points_and_level1_floor",
    "tests/test_independent_check.py::test_written_design_is_level1_by_the_independent_check[fixed]",
    "tests/test_jsbsim_source.py::test_removed_yaw_damper_is_verified_gone",
    "tests/test_cli_bad_input.py::test_a_huge_bad_value_is_echoed_as_a_short_excerpt",
    "tests/test_independent_check.py::test_written_design_is_level1_by_the_independent_check[qbar_alpha_beta]",
    "tests/test_criteria_registry.py::test_a_users_criterion_is_designed_for_checked_recorded_and_reported",
    "tests/test_lmi.py::test_every_vertex_and_the_polytope_between_them_in_the_region",
    "tests/test_margin_constraints.py::test_disks_with_no_solution_fall_back_to_checked_margins_and_say_so",
    "tests/test_solve_cli.py::test_other_schedules_from_the_command_line[fixed]",
    "tests/test_laws.py::test_a_law_added_to_the_registry_flows_everywhere",
    "tests/test_design.py::test_every_seed_condition_reaches_level1[max_margin-qbar]",
    "tests/test_independent_check.py::test_written_design_is_level1_by_the_independent_check[per_condition_alpha_beta]",
    "tests/test_design.py::test_every_seed_condition_reaches_level1[max_margin-per_condition]",
    "tests/test_jsbsim_source.py::test_a_condition_sets_its_own_jsbsim_properties",
    "tests/test_physics_mutants.py::test_max_margin_moves_the_design_away_from_the_level1_boundary",
    "tests/test_modes_closed_loop.py::test_747_yaw_damper_with_washout_keeps_the_washout_root_out_of_the_modes",
    "tests/test_independent_check.py::test_written_design_is_level1_by_the_independent_check[qbar]",
    "tests/test_margin_constraints.py::test_a_relaxed_stability_airframe_gets_its_gain_reduction_margin_only_when_designed_for",
    "tests/test_reliability.py::test_a_file_of_too_many_conditions_is_refused_from_the_parser_events",
    "tests/test_figure_content.py::test_gains_figure_plots_each_gain_against_qbar",
    "tests/test_design.py::test_every_seed_condition_reaches_level1[max_margin-fixed]",
    "tests/test_jsbsim_source.py::test_a_condition_that_does_not_trim_names_it_and_the_band",
    "tests/test_criteria_registry.py::test_a_problem_selecting_no_modal_criterion_is_designed_and_still_refuses_an_unstable_loop",
    "tests/test_modes_closed_loop.py::test_747_yaw_damper_modes_are_the_ends_of_the_open_loop_branches",
    "tests/test_design_rules.py::test_shipped_designs_meet_table_vi_with_the_phi_beta_rule[seed_fighter_combat.yaml-key0]",
    "tests/test_fit.py::test_decaying_roots_stay_decaying_from_a_start_on_the_bound",
    "tests/test_figure_content.py::test_dutch_roll_figure_draws_every_raised_floor_but_names_a_few",
    "tests/test_pilot_criteria.py::test_seed_fighter_combat_says_its_roll_performance_at_c3_on_the_unverified_class_iv_row",
    "tests/test_independent_check.py::test_written_design_is_level1_by_the_independent_check[class_III_C]",
    "tests/test_solve_cli.py::test_other_schedules_from_the_command_line[qbar]",
}
# a test using one of these (module-scoped, each a whole solve with its report) is slow
SLOW_FIXTURES = {"seed_solved", "seed_run", "seed_standard_run", "refined", "refined_on_a_terminal",
                 "flown_a4",          # tests/test_jsbsim_source.py: the A-4 designed and flown in JSBSim
                 "designed"}          # tests/test_robust_vertices.py: seed_fighter_full solved


def pytest_ignore_collect(collection_path, config):
    """With ``-m "not slow"`` the files slow as a whole are not collected at all: their
    import and pytest's rewriting of their asserts (each worker's, on every run where
    bytecode is not cached) would be spent on tests deselected anyway."""
    if config.getoption("markexpr", "") == "not slow" and collection_path.suffix == ".py":
        try:
            relative = collection_path.relative_to(ROOT).as_posix()
        except ValueError:
            return None
        if relative in SLOW_MODULES:
            return True
    return None


def _listed(item):
    path = item.nodeid.split("::", 1)[0]
    return (path in SLOW_MODULES or item.nodeid.split("[", 1)[0] in SLOW_TESTS or item.nodeid in SLOW_TESTS
            or not SLOW_FIXTURES.isdisjoint(getattr(item, "fixturenames", ())))


# -- the two xdist workers ------------------------------------------------------------------
# pyproject's `--dist loadgroup`: each test file is one group (one worker runs it, so its
# module-scoped solves are made once, as with loadfile), except that files sharing an
# expensive result through tests/solved_runs.py are one group, so that the worker that
# makes it once uses it for all of them.
SHARED_GROUPS = {
    # seed_fighter_full at C1 with its whole report (solved_runs.full_c1_report)
    "tests/test_report_worker.py": "full_c1_report",
    "tests/test_robust_design.py": "full_c1_report",
    "tests/test_forked.py": "full_c1_report",
    # seed_fighter_full at its three conditions, solved and written with its report (solved_runs.full_written)
    "tests/test_robust_vertices.py": "full_written",
    "tests/test_pilot_criteria.py": "full_written",
    "tests/test_criteria_registry.py": "full_written",
    # and seed_fighter_combat_full solved (solved_runs.combat_full, with test_pilot_criteria.py)
    "tests/test_cockpit_design.py": "full_written",
    # seed_fighter_lqg solved (solved_runs.lqg)
    "tests/test_lqg_ltr_solve.py": "lqg",
    "tests/test_lqg_pilot_command.py": "lqg",
    # the seed's --no-report solves (solved_runs.solved)
    "tests/test_independent_check.py": "solved",
    "tests/test_figure_content.py": "solved",
    "tests/test_jsbsim_solve_exports.py": "solved",
}
# the group of each result tests/solved_runs.py shares (tests/test_suite_rules.py checks
# that a file importing one of them is in its group)
SHARED_RESULTS = {"full_c1_report": "full_c1_report", "full_written": "full_written",
                  "combat_full": "full_written", "lqg": "lqg", "solved": "solved"}


# The groups handed out first, the longest first (CPU measured per file on 2026-12-20, again
# after the shared results were regrouped and trimmed: about 19, 16, 14, 8, 8, 7, 7, 6 s ...),
# so that the two workers share the rest and finish together instead of one waiting for the
# other's last long file; every other file keeps its place after them.
LONGEST_FIRST = ("full_written", "full_c1_report", "tests/test_design_figures.py", "tests/test_fly.py",
                 "tests/test_solve_cli.py", "tests/test_envelope.py", "tests/test_margins_honest.py",
                 "tests/test_jsbsim_source.py", "tests/test_loop_config.py", "lqg",
                 "tests/test_designer_settings.py", "README.md", "tests/test_pilot_command.py",
                 "tests/test_cli_bad_input.py", "tests/test_api.py")


def _group(item):
    path = item.nodeid.split("::", 1)[0]
    return SHARED_GROUPS.get(path, path)


def pytest_collection_modifyitems(config, items):
    slow = pytest.mark.slow
    for item in items:
        if _listed(item):
            item.add_marker(slow)
        if item.nodeid in UNRENDERED_DOCTESTS:
            _with_unrendered_figures(item)
        if not any(True for _ in item.iter_markers("xdist_group")):
            item.add_marker(pytest.mark.xdist_group(_group(item)))
    if hasattr(config, "workerinput"):          # on a pytest-xdist worker (`-n 0` keeps the file order)
        rank = {group: i for i, group in enumerate(LONGEST_FIRST)}
        items.sort(key=lambda item: rank.get(_group(item), len(rank)))    # stable: files keep their order
