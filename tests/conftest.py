"""The suite's markers and its fast tier.

Markers (registered in pyproject.toml, applied here so that one table says which test is
which):

- ``slow``: a test that takes a second or more; ``python -m pytest -q -m "not slow" -n 2``
  is the fast tier a developer runs between edits (1052 of the 1292 tests, 78-86 s on the
  2-core VM with pytest-xdist's two workers; about 112 s in one process at 1019
  tests). The README's command (``python -m pytest -q -n 2``) runs everything.
- ``sympy``: checks against sympy.physics.mechanics (the slowest fixture of the suite).
- ``optimize``: the mount optimisation (Ipopt) and its verification.
- ``parallel``: process pools, Dask, checkpoints and interrupts.

``slow`` was assigned from measured durations (a full run on 2 cores, above 1 s each):
a test that becomes slow should be added to :data:`SLOW`.

BLAS threads: the suite runs process pools on 2 cores, and OpenBLAS's own threads on top
of them oversubscribe the machine (a 300 x 300 complex ``eig`` took 4.4 s with 2 threads
on a loaded machine against 0.3 s with one). The test process and its children use one
BLAS thread each (set before numpy is imported; a value the user set is kept).
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest  # noqa: E402

#: Modules whose every test carries a marker.
FAMILIES = {
    "sympy": {"test_consistent_sympy"},
    "optimize": {"test_optimize", "test_optimize_parallel", "test_design_nlp",
                 "test_design_verify", "test_mode_windows", "test_relinearise",
                 "test_ipopt_memory", "test_modal_crossing", "test_robust_optimize"},
    "parallel": {"test_executors", "test_checkpoints", "test_optimize_parallel"},
}

#: Test functions (all their parameters) that take a second or more.
SLOW = {
    "test_any_size": {"test_constant_systems_against_the_complex_solve",
                      "test_forced_responses_at_any_size", "test_rk4_and_hill_at_any_size"},
    "test_benchmarks": {"test_the_quick_path_runs"},
    "test_checkpoints": {"test_interrupt_stops_promptly_and_keeps_finished_blocks"},
    "test_cli": {"test_run_response_and_compare", "test_run_sweep_small"},
    "test_consistent_sympy": {"test_matrices_match_sympy_mechanics",
                              "test_multipliers_match_sympy_mechanics"},
    "test_design_nlp": {"test_collocation_graph_matches_the_analysis_path",
                        "test_each_objective_equals_the_analysis_path",
                        "test_every_nlp_gradient_against_finite_differences",
                        "test_four_stroke_objective_covers_two_revolutions",
                        "test_lti_graphs_equal_the_averaged_constant_system",
                        "test_monodromy_graphs_match_the_floquet_engine",
                        "test_rk4_and_gauss_nlps_agree",
                        "test_static_limit_rows_equal_the_static_load_case"},
    "test_design_verify": {
        "test_an_objective_the_analysis_path_does_not_reproduce_fails_verification",
        "test_an_optimum_that_breaks_a_static_limit_fails_verification",
        "test_threaded_speeds_give_the_same_optimum",
        "test_threaded_speeds_give_the_serial_values_and_gradients"},
    "test_docs_general": {"test_every_block_of_the_chapter_runs_and_checks"},
    "test_error_bounds": {"test_a_python_coefficient_with_a_jump_is_found_too",
                          "test_on_a_transition_curve_the_floor_is_found_and_holds"},
    "test_executors": {"test_dask_local_cluster_matches_local_run",
                       "test_foreign_process_pool_matches_serial",
                       "test_local_lanes_match_serial", "test_workers_alone_match_serial",
                       "test_workers_that_cannot_start_fail_the_run"},
    "test_family_sweep": {"test_ince_strutt_edges_agree_with_scipy_to_1e_9",
                          "test_two_dof_sweep_of_the_forcing_frequency_against_a_fine_sweep",
                          "test_callable_family_keeps_the_stable_gap_between_tongues_of_one_"
                          "grid_interval", "test_local_workers_give_the_serial_results",
                          "test_close_tongues_of_a_family_against_a_fine_sweep",
                          "test_a_process_pool_gives_the_serial_results_and_a_lambda_is_"
                          "refused_there",
                          "test_a_first_order_family_gives_the_second_order_edges"},
    "test_fast_path": {"test_fast_path_matches_rk4_and_dop853"},
    "test_floquet": {"test_input_kinds_agree"},
    "test_fuzz_problems": {"test_mutated_problems_check_cleanly",
                           "test_mutated_problems_run_cleanly"},
    "test_gas": {"test_both_formulations_receive_the_same_gas_forcing",
                 "test_gas_response_matches_the_exact_harmonic_solution",
                 "test_mean_torque_is_the_closed_integral_of_p_dV_over_the_cycle",
                 "test_odd_values_at_the_gas_keys_are_exit_0_or_2_never_a_traceback",
                 "test_response_and_compare_report_the_mean_torque",
                 "test_static_drive_torque_defaults_to_the_mean_gas_torque"},
    "test_gas_plausibility": {"test_the_bundled_tables_are_plausible",
                              "test_imep_is_the_cycle_work_over_the_displacement",
                              "test_bar_typed_as_pa_is_named",
                              "test_a_table_run_backwards_gives_a_negative_imep",
                              "test_a_coarse_table_near_firing_tdc_is_warned",
                              "test_a_table_1000_times_too_high_is_named_with_its_imep"},
    "test_mount_checks": {
        "test_unloading_and_tension_at_the_torque_the_mount_force_crosses_zero",
        "test_static_travel_per_mount_and_axis_in_the_units_typed",
        "test_a_response_checks_static_plus_dynamic_deflection_against_the_travel"},
    "test_report_html": {"test_the_engineers_report_in_headless_chromium",
                         "test_report_renders_in_headless_chromium",
                         "test_a_study_report_in_headless_chromium"},
    "test_study": {"test_only_runs_one_and_keeps_the_others",
                   "test_one_command_writes_a_folder_per_analysis_and_the_study_s_summary",
                   "test_one_model_per_distinct_operating_point",
                   "test_the_builder_is_called_once_per_distinct_operating_point",
                   "test_the_api_loads_runs_and_writes_a_study",
                   "test_a_study_runs_each_analysis_as_it_runs_alone",
                   "test_a_pressure_map_s_mean_torque_makes_one_operating_point_per_speed",
                   "test_prepared_mounts_give_each_analysis_the_model_it_has_alone",
                   "test_a_study_s_optimisation_writes_its_optimized_yaml_and_design_table"},
    "test_powertrain": {
        "test_a_map_is_read_linearly_in_speed_between_its_tables_and_held_outside",
        "test_the_operating_point_holds_the_output_torque_and_the_forcing_its_engine_torque",
        "test_a_map_is_read_linearly_in_load_between_two_loads"},
    "test_balance": {"test_a_two_plane_shaft_gives_a_pure_couple"},
    "test_typed_units_and_warnings": {
        "test_the_truncation_warning_only_where_a_key_changes_it",
        "test_a_speed_typed_in_rpm_is_not_taken_for_rpm_typed_as_hz",
        "test_an_all_stable_chart_says_so_instead_of_a_colour_bar_over_one_value"},
    "test_harmonic": {"test_a_given_truncation_short_of_the_accuracy_is_warned_too",
                      "test_harmonic_balance_matches_collocation_on_the_time_varying_paper_engine",
                      "test_harmonic_balance_matches_collocation_over_a_four_stroke_cycle",
                      "test_hysteretic_mounts_match_the_exact_harmonic_solution_per_order",
                      "test_response_kind_picks_harmonic_balance_for_hysteretic_mounts",
                      "test_response_outside_a_dynamic_table_is_warned"},
    "test_hill": {"test_hill_matches_monodromy_on_engine",
                  "test_hill_on_mathieu_transition_curves"},
    "test_integrators": {"test_hill_agrees_with_gauss16_to_its_claimed_error",
                         "test_hill_in_floquet_many_matches_one_by_one",
                         "test_hill_says_when_it_did_not_converge"},
    "test_ipopt_memory": {"test_one_pair_per_variable_reaches_the_optimum",
                          "test_the_optimiser_gives_ipopt_one_pair_per_design_variable"},
    "test_kinds_cli": {"test_sweep_writes_a_campbell_diagram",
                       "test_two_formulations_keep_their_labels"},
    "test_limits_warnings": {
        "test_a_responses_solver_warnings_go_to_stderr_and_the_summary",
        "test_a_rho_max_that_allows_growth_is_warned",
        "test_a_sweeps_own_warnings_go_to_stderr_and_the_summary",
        "test_an_optimisation_is_warned_of_its_start_design_not_of_the_mounts_it_replaces",
        "test_check_of_a_huge_grid_allocates_nothing",
        "test_static_limits_that_even_the_stiffest_design_breaks_are_warned"},
    "test_modal_crossing": {"test_at_the_crossing_the_merged_fraction_is_that_of_the_pair_s_span",
                            "test_blend_never_exceeds_the_verified_fraction_near_crossings",
                            "test_individual_fraction_has_a_notch_and_the_merged_one_does_not"},
    "test_mode_windows": {"test_rows_that_hold_imply_the_dominant_mode_is_in_the_window",
                          "test_the_blend_s_optimum_breaking_a_window_is_resolved_with_every_candidate"},
    "test_modes_static": {"test_modes_through_the_cli", "test_static_through_the_cli"},
    "test_native_memory": {"test_floquet_many_on_chains_against_dop853",
                           "test_floquet_on_chains_against_dop853"},
    "test_operating_forcing": {
        "test_an_explicit_drive_torque_leaves_its_shortfall_in_order_0",
        "test_the_response_is_the_deviation_from_the_operating_point",
        "test_without_an_operating_point_the_mean_gas_torque_stays_in_order_0"},
    "test_optimize": {
        "test_a_frequency_window_holds_at_the_optimum_by_an_independent_modal_analysis",
        "test_coarse_grid_optimum_is_caught_by_verification",
        "test_infeasible_problem_is_reported_with_nonzero_exit",
        "test_lti_presolve_reports_its_design_under_the_time_varying_model",
        "test_multi_start_reports_distinct_optima_and_keeps_the_best",
        "test_optimum_leaves_parametric_resonance_and_is_verified",
        "test_outer_loop_adds_the_violating_speeds_and_verifies",
        "test_speed_weights_are_relative", "test_the_history_is_split_into_its_solves"},
    "test_optimize_parallel": {"test_parallel_multi_start_equals_serial_on_a_process_pool",
                               "test_parallel_multi_start_equals_serial_on_dask",
                               "test_parallel_multi_start_equals_serial_on_local_workers",
                               "test_serial_runner_is_the_default_and_one_lane_stays_serial"},
    "test_orders_cycle": {"test_half_orders_in_the_cli_tables",
                          "test_orders_csv_amplitudes_and_phases_rebuild_the_forces"},
    "test_output_safety": {"test_earlier_results_with_a_users_files_in_them_are_refused",
                           "test_files_added_during_the_run_keep_the_new_results_aside"},
    "test_refine": {"test_coarse_refined_sweep_finds_the_fine_grid_intervals"},
    "test_relinearise": {"test_a_design_that_leaves_the_operating_state_alone_is_not_re_solved",
                         "test_optimized_yaml_reproduces_the_optimum_of_hysteretic_mounts"},
    "test_response": {"test_time_varying_response_matches_long_integration"},
    "test_response_sweep": {
        "test_swept_response_figure_has_one_panel_per_mount_and_a_line_per_dominant_order",
        "test_swept_response_through_the_cli"},
    "test_startup": {"test_check_imports_no_plotting_no_scipy_and_no_compiler_tools",
                     "test_check_skips_the_pydantic_plugin_scan_unless_the_user_asks",
                     "test_run_draws_without_pyplot",
                     "test_the_figure_module_patches_nothing_of_matplotlib"},
    "test_robustness": {"test_quantiles_and_tables_are_of_the_samples",
                        "test_the_probability_is_a_direct_count_of_independently_recomputed_samples",
                        "test_the_nominal_row_equals_the_modes_static_and_response_kinds",
                        "test_robustness_through_the_cli",
                        "test_the_monte_carlo_on_a_dask_cluster_equals_the_serial_run",
                        "test_an_interrupted_run_resumed_from_its_checkpoints_gives_the_same_result"},
    "test_robust_optimize": {
        "test_scenario_rows_are_the_nominal_rows_of_the_realised_design",
        "test_the_mean_objective_is_the_mean_over_its_scenarios",
        "test_the_robust_optimum_meets_its_probability_by_an_independent_count",
        "test_the_summary_and_files_of_a_robust_run",
        "test_realisations_at_the_file_values_are_the_monte_carlos_draws",
        "test_the_check_of_realisations_is_the_same_on_local_workers"},
    "test_robustness_units": {"test_samples_csv_names_and_writes_the_typed_units",
                              "test_the_tolerances_are_in_the_units_typed"},
    "test_round_off_display": {
        "test_sensitivities_zero_by_the_revolution_s_average_are_shown_as_0"},
    "test_sensitivity": {"test_the_kind_reports_rows_in_the_units_typed_and_writes_its_table",
                         "test_force_derivatives_against_richardson_differences_of_the_response"},
    "test_tolerances": {"test_the_draws_follow_scipy_stats_distributions",
                        "test_a_group_is_one_draw_and_sobol_points_are_reproducible"},
    "test_unbalance": {"test_a_lanchester_balancer_removes_the_second_order_vertical_force",
                       "test_odd_values_at_the_unbalance_keys_are_exit_0_or_2_never_a_traceback"},
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        module = item.path.stem
        for marker, modules in FAMILIES.items():
            if module in modules:
                item.add_marker(getattr(pytest.mark, marker))
        name = getattr(item, "originalname", item.name)
        if name in SLOW.get(module, ()) or module in FAMILIES["sympy"]:
            item.add_marker(pytest.mark.slow)
