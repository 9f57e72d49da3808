# Figure pipeline tests (label `pipeline`). Each case runs make in a temporary data folder, never
# the committed data/; pipeline.check reruns the smoke state points against data/results.
set(PIPELINE_PYTHON /usr/bin/python3)
set(PIPELINE_CASES
    smoke_from_nothing
    second_make_does_nothing
    touch_plot_replots_only
    one_new_sweep_value_one_run
    hshift_grid_and_scale_dt
    reproduction_checks
    reproduction_tables
    event_log
    check_fails_on_altered_reference
    resume_cut_off_run
    search_listed_points
    scale_points_beside_grid
    named_figures_one_graph
    width_sets_the_box
    duration_runs_longer
    committed_results_current
    timestep_keeps_durations
    growth_from_given_states
    shared_results_adopted
    reanalyse_kept_runs)
foreach(case IN LISTS PIPELINE_CASES)
  add_test(NAME pipeline.${case}
           COMMAND ${PIPELINE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_pipeline.py ${case}
                   --repo ${PROJECT_SOURCE_DIR} --vdwgran $<TARGET_FILE:vdwgran>)
  set_tests_properties(pipeline.${case} PROPERTIES LABELS pipeline TIMEOUT 300)
endforeach()

add_test(NAME pipeline.check
         COMMAND make --no-print-directory -C ${PROJECT_SOURCE_DIR} check
                 VDWGRAN=$<TARGET_FILE:vdwgran> PYTHON=${PIPELINE_PYTHON})
set_tests_properties(pipeline.check PROPERTIES LABELS "pipeline;regression" TIMEOUT 300)

# bench/speed_vs_error.py: its statistics by hand, and its --smoke path (seconds).
add_test(NAME pipeline.speed_vs_error_smoke
         COMMAND ${PIPELINE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_speed_vs_error.py
                 --repo ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR})
set_tests_properties(pipeline.speed_vs_error_smoke PROPERTIES LABELS pipeline TIMEOUT 120)
