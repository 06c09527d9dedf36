include(Catch)
# Tests run two at a time on two cores; each gets one OpenMP thread unless it sets its own.
set(GRANSOL_TEST_ENV "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
add_executable(test_dem test_main.cpp test_collisions.cpp test_incline.cpp test_energy_neighbors.cpp test_insertion.cpp test_drag_cohesion.cpp)
target_link_libraries(test_dem PRIVATE gransol_dem Catch2::Catch2)
catch_discover_tests(test_dem PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}")
add_executable(test_materials test_main.cpp test_materials.cpp)
target_link_libraries(test_materials PRIVATE gransol_materials Catch2::Catch2)
catch_discover_tests(test_materials PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}")
add_executable(test_thermal test_main.cpp test_thermal.cpp)
target_link_libraries(test_thermal PRIVATE gransol_thermal Catch2::Catch2)
catch_discover_tests(test_thermal PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}")
add_executable(test_app test_main.cpp test_app.cpp)
target_link_libraries(test_app PRIVATE gransol_app Catch2::Catch2)
catch_discover_tests(test_app PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}")
# The plot script on a tiny run: non-empty PNGs (needs Debian's python3-matplotlib/h5py/numpy).
add_test(NAME plot_script_on_tiny_run
  COMMAND ${CMAKE_COMMAND} -DGRANSOL=$<TARGET_FILE:gransol> -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/plot_test_run
          -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.cmake)
set_tests_properties(plot_script_on_tiny_run PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" TIMEOUT 300)
# The report's Chapter 3 steady-run tables (scripts/run_series.py) and the warm-start table (scripts/warm_table.py) on synthetic runs worked out by hand.
add_test(NAME report_steady_tables_on_synthetic_runs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report_tables.py ${CMAKE_SOURCE_DIR}/scripts)
set_tests_properties(report_steady_tables_on_synthetic_runs PROPERTIES PASS_REGULAR_EXPRESSION "all report-table checks passed")
# scripts/steady_seeds.py resumes a stopped run from its checkpoint, leaves a completed one, refuses a directory with neither (--dry-run on a hand-made layout).
add_test(NAME steady_seeds_resumes_stopped_runs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_steady_seeds.py ${CMAKE_SOURCE_DIR}/scripts ${CMAKE_BINARY_DIR}/steady_seeds_check)
set_tests_properties(steady_seeds_resumes_stopped_runs PROPERTIES PASS_REGULAR_EXPRESSION "all steady_seeds checks passed")
# scripts/insertion_fill.py (how full the top-up regions still are at each event) on run directories written by hand.
add_test(NAME insertion_fill_on_synthetic_runs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_insertion_fill.py ${CMAKE_SOURCE_DIR}/scripts ${CMAKE_BINARY_DIR}/insertion_fill_check)
set_tests_properties(insertion_fill_on_synthetic_runs PROPERTIES PASS_REGULAR_EXPRESSION "all insertion_fill checks passed")
# scripts/window_rates.py (mass-out and inflow rates over fixed windows, mean +- sd over seeds) on run directories written by hand.
# scripts/liggghts_sensitivity.py (the LIGGGHTS cross-check of Table 2.3): its input and its dump reader,
# without LIGGGHTS.
add_test(NAME liggghts_sensitivity_input_and_dumps
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_liggghts_sensitivity.py ${CMAKE_SOURCE_DIR}/scripts ${CMAKE_BINARY_DIR}/liggghts_sensitivity_check)
set_tests_properties(liggghts_sensitivity_input_and_dumps PROPERTIES PASS_REGULAR_EXPRESSION "all liggghts_sensitivity checks passed")

add_test(NAME window_rates_on_synthetic_runs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_window_rates.py ${CMAKE_SOURCE_DIR}/scripts ${CMAKE_BINARY_DIR}/window_rates_check)
set_tests_properties(window_rates_on_synthetic_runs PROPERTIES PASS_REGULAR_EXPRESSION "all window_rates checks passed")
# scripts/figure3_7.py (Figure 3.7's form with the thesis's slopes) on two run directories written by hand.
add_test(NAME figure3_7_on_synthetic_runs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_figure3_7.py ${CMAKE_SOURCE_DIR}/scripts ${CMAKE_BINARY_DIR}/figure3_7_check)
set_tests_properties(figure3_7_on_synthetic_runs PROPERTIES PASS_REGULAR_EXPRESSION "all figure3_7 checks passed")
# `gransol mass-flow` on a hand-made run directory: the searched onset, a window given with --from, and --from refused when it leaves under three bins or starts before 0 s.
add_test(NAME mass_flow_cli_window
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_mass_flow_cli.py $<TARGET_FILE:gransol> ${CMAKE_BINARY_DIR}/mass_flow_cli_check)
set_tests_properties(mass_flow_cli_window PROPERTIES PASS_REGULAR_EXPRESSION "all mass-flow CLI checks passed" TIMEOUT 60)
# The hopper's transient measures (scripts/hopper_transient.py: fronts, masses, speeds) on two synthetic runs built by hand.
add_test(NAME hopper_transient_on_synthetic_runs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_hopper_transient.py ${CMAKE_SOURCE_DIR}/scripts ${CMAKE_BINARY_DIR}/hopper_transient_check)
set_tests_properties(hopper_transient_on_synthetic_runs PROPERTIES PASS_REGULAR_EXPRESSION "all hopper-transient checks passed")
# Every shipped run case passes `gransol info`, and every cases/<study>/make_cases.py, run on a
# copy of cases/, writes exactly the shipped files, byte for byte (tests/check_cases.py).
add_test(NAME shipped_cases_parse_and_match_generators
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_cases.py $<TARGET_FILE:gransol>
          ${CMAKE_SOURCE_DIR}/cases ${CMAKE_BINARY_DIR}/cases_check)
set_tests_properties(shipped_cases_parse_and_match_generators PROPERTIES PASS_REGULAR_EXPRESSION "all case checks passed" TIMEOUT 120)
# gransol bench's JSON over rounds (--repeat) on a tiny bed: keys, medians, per-round speedups.
add_test(NAME bench_json_rounds_on_tiny_bed
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_json.py $<TARGET_FILE:gransol>
          ${CMAKE_CURRENT_SOURCE_DIR}/bench_tiny.toml ${CMAKE_BINARY_DIR}/bench_tiny_cache)
set_tests_properties(bench_json_rounds_on_tiny_bed PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" PASS_REGULAR_EXPRESSION "all bench checks passed" TIMEOUT 120)
# The committed report's steady-state section is what the committed run table (incline_long.json) gives.
add_test(NAME report_steady_section_matches_run_table
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/update_steady_section.py --check)
set_tests_properties(report_steady_section_matches_run_table PROPERTIES PASS_REGULAR_EXPRESSION "matches the JSON")
# The report's block comparing the quick strip with E/1e3 from t = 0 is what the records
# docs/report/incline_stiff.json and incline_long_<T>C_history_fix.json give (scripts/update_stiff_section.py).
add_test(NAME report_stiff_block_matches_json
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/update_stiff_section.py --check)
set_tests_properties(report_stiff_block_matches_json PROPERTIES PASS_REGULAR_EXPRESSION "matches the JSON")
# The report's hopper section (Figure 2.12, the transient, section 2.4.4's findings) is what
# docs/report/hopper_quick.json gives (scripts/update_hopper_section.py).
add_test(NAME report_hopper_section_matches_json
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/update_hopper_section.py --check)
set_tests_properties(report_hopper_section_matches_json PROPERTIES PASS_REGULAR_EXPRESSION "matches the JSON")
# The report's Table 2.3 section is what docs/report/sensitivity_quick.json and the two check
# records beside it give (scripts/update_sensitivity_section.py).
add_test(NAME report_sensitivity_section_matches_json
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/update_sensitivity_section.py --check)
set_tests_properties(report_sensitivity_section_matches_json PROPERTIES PASS_REGULAR_EXPRESSION "matches the JSON")
# Reliability: SIGKILL at random moments, restart from the newest checkpoint, compare bit for bit.
add_test(NAME kill_restart_cycles
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/kill_restart.py $<TARGET_FILE:gransol>
          ${CMAKE_SOURCE_DIR}/cases/heated_plane/quick_hot_particles_twoway.toml ${CMAKE_BINARY_DIR}/kill_restart_test 6)
set_tests_properties(kill_restart_cycles PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" TIMEOUT 600 LABELS reliability)
add_executable(test_analysis test_main.cpp test_analysis.cpp)
target_link_libraries(test_analysis PRIVATE gransol_app gransol_analysis Catch2::Catch2)
catch_discover_tests(test_analysis PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}")
# The small blind selfcheck of `gransol diagnose` (about 13 short runs).
add_test(NAME diagnose_selfcheck_small
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_selfcheck.py $<TARGET_FILE:gransol>
                 ${CMAKE_SOURCE_DIR}/cases/diagnosis/selfcheck_small.toml ${CMAKE_CURRENT_BINARY_DIR}/selfcheck_small)
set_tests_properties(diagnose_selfcheck_small PROPERTIES LABELS diagnosis TIMEOUT 1200 RUN_SERIAL TRUE ENVIRONMENT "OMP_NUM_THREADS=1")
# gransol diagnose refuses a bad observation file before any run, naming file and line.
add_test(NAME diagnose_refuses_bad_observations
         COMMAND $<TARGET_FILE:gransol> diagnose ${CMAKE_SOURCE_DIR}/cases/diagnosis/diagnose_incline_23C.toml
                 --out ${CMAKE_CURRENT_BINARY_DIR}/diag_bad --observations ${CMAKE_SOURCE_DIR}/cases/diagnosis/examples/figure2_12_piv_template.csv)
set_tests_properties(diagnose_refuses_bad_observations PROPERTIES WILL_FAIL FALSE
  PASS_REGULAR_EXPRESSION "figure2_12_piv_template.csv:8: column 'value' is empty")
# gransol diagnose refuses a spec that is not UTF-8 (a Latin-1 byte on line 2), naming file, line and column.
add_test(NAME diagnose_refuses_non_utf8_spec
         COMMAND sh -c "printf '[diagnose]\\ncase = \"caf\\351.toml\"\\n' > '${CMAKE_CURRENT_BINARY_DIR}/latin1_spec.toml' && '$<TARGET_FILE:gransol>' diagnose '${CMAKE_CURRENT_BINARY_DIR}/latin1_spec.toml' --out '${CMAKE_CURRENT_BINARY_DIR}/diag_latin1'")
set_tests_properties(diagnose_refuses_non_utf8_spec PROPERTIES
  PASS_REGULAR_EXPRESSION "latin1_spec.toml:2:12: not valid UTF-8")
# --shard on the finished small selfcheck: this shard finds its runs done and says how to merge.
add_test(NAME diagnose_shard_merge
         COMMAND $<TARGET_FILE:gransol> diagnose selfcheck ${CMAKE_SOURCE_DIR}/cases/diagnosis/selfcheck_small.toml
                 --out ${CMAKE_CURRENT_BINARY_DIR}/selfcheck_small --shard 1/2)
set_tests_properties(diagnose_shard_merge PROPERTIES LABELS diagnosis DEPENDS diagnose_selfcheck_small
  PASS_REGULAR_EXPRESSION "13 runs in the plan, 0 to run here \\(shard 1/2.*shard 1/2 done; run again without --shard to merge")
set_tests_properties(diagnose_selfcheck_small PROPERTIES FIXTURES_SETUP selfcheck_small)
set_tests_properties(diagnose_shard_merge PROPERTIES FIXTURES_REQUIRED selfcheck_small)
# A reused run made by another build is named (reuse goes by case text, so an analysis-only change
# can re-read a campaign): the selfcheck's runs copied, their revision rewritten, then re-planned.
add_test(NAME diagnose_names_runs_of_another_build
         COMMAND sh -c "rm -rf '${CMAKE_CURRENT_BINARY_DIR}/selfcheck_oldrev' && cp -r '${CMAKE_CURRENT_BINARY_DIR}/selfcheck_small' '${CMAKE_CURRENT_BINARY_DIR}/selfcheck_oldrev' && sed -i 's/\"git_revision\": \"[^\"]*\"/\"git_revision\": \"0000000-test\"/' '${CMAKE_CURRENT_BINARY_DIR}'/selfcheck_oldrev/runs/*/summary.json && '$<TARGET_FILE:gransol>' diagnose selfcheck '${CMAKE_SOURCE_DIR}/cases/diagnosis/selfcheck_small.toml' --out '${CMAKE_CURRENT_BINARY_DIR}/selfcheck_oldrev' --shard 1/2")
set_tests_properties(diagnose_names_runs_of_another_build PROPERTIES LABELS diagnosis FIXTURES_REQUIRED selfcheck_small
  PASS_REGULAR_EXPRESSION "reused run\\(s\\) were made by gransol 0000000-test, not by this binary.*13 runs in the plan, 0 to run here")
# The Chapter 3 full geometry (real stiffness) takes its first fill and 500 steps without the overlap
# alarm. Before session 5 its resin inlet planes faced away from the inlet and step 100 stopped the
# run with a 68.6% overlap (particles thrown out at 413 m/s).
add_test(NAME chapter3_full_geometry_first_500_steps
  COMMAND $<TARGET_FILE:gransol> run ${CMAKE_SOURCE_DIR}/cases/incline_hightemp/full_23C.toml --out ${CMAKE_BINARY_DIR}/ch3_full_first_steps
          --overwrite --quiet --set run.duration_s=1e-5 --set output.snapshot_interval_s=1.0 --set output.checkpoint_interval_s=1.0)
set_tests_properties(chapter3_full_geometry_first_500_steps PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" TIMEOUT 300)
# The spreading check of the Chapter 3 strip (cases/incline_hightemp/check_spread_800C.toml, session
# 22) for its first 12 ms. Its first form, with a resin side wall at E / 1e4 (0.28 MPa) along its
# 3.175 mm inlet channel, stopped itself at t = 8.25 ms (a sphere pressed 5.1% of a radius into that
# wall); the run stops itself (exit 4) if anything like it comes back.
add_test(NAME chapter3_spread_check_first_12ms
  COMMAND $<TARGET_FILE:gransol> run ${CMAKE_SOURCE_DIR}/cases/incline_hightemp/check_spread_800C.toml --out ${CMAKE_BINARY_DIR}/ch3_spread_first_steps
          --overwrite --quiet --set run.duration_s=0.012 --set output.snapshot_interval_s=1.0 --set output.checkpoint_interval_s=1.0)
set_tests_properties(chapter3_spread_check_first_12ms PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" TIMEOUT 300)
# The full cases nobody runs here (label long: ctest -L long; a few minutes each on one core): each
# takes its first fill at real stiffness and 1000 steps without the overlap alarm, and fills to the
# count its docs give. 1000 steps (15-20 us) show the fill and the contact set-up sound, not the
# flow: the quick hopper's 200-step test passed while its case stopped itself at step 3,600
# (above); the full hopper's step 3,600 is 54 us in. Session 41: 188,011 spheres (section 2.3.3:
# 187,890) in 75 s, of which 28 s for the 1000 steps; the sensitivity study's densest fill (400 um,
# full_d_minus20) 212,663 spheres, as `gransol info` estimates, in 77 s (29 s); both beside two other runs.
add_test(NAME hopper_full_fill_and_first_1000_steps
  COMMAND $<TARGET_FILE:gransol> run ${CMAKE_SOURCE_DIR}/cases/hopper/full_cdt.toml --out ${CMAKE_BINARY_DIR}/hopper_full_first_steps
          --overwrite --set run.duration_s=1.5e-5 --set output.snapshot_interval_s=1.0 --set output.checkpoint_interval_s=1.0)
set_tests_properties(hopper_full_fill_and_first_1000_steps PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" TIMEOUT 900 LABELS long
  PASS_REGULAR_EXPRESSION "for 1000 steps with 18[78][0-9][0-9][0-9] particles")
add_test(NAME sensitivity_full_fill_and_first_1000_steps
  COMMAND $<TARGET_FILE:gransol> run ${CMAKE_SOURCE_DIR}/cases/sensitivity/full_d_minus20.toml --out ${CMAKE_BINARY_DIR}/sensitivity_full_first_steps
          --overwrite --set run.duration_s=2e-5 --set output.snapshot_interval_s=1.0 --set output.checkpoint_interval_s=1.0)
set_tests_properties(sensitivity_full_fill_and_first_1000_steps PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" TIMEOUT 900 LABELS long
  PASS_REGULAR_EXPRESSION "for 1000 steps with 2126[0-9][0-9] particles")
# The Chapter 2 hopper (cases/hopper, an assumed shape: docs/cases/hopper.md): the quick strip's
# fill of about 47,000 Table 2.4 spheres at phi 0.5 and its first 6 ms. Until session 14 this test
# ran 200 steps and passed while the case could not run: with the resin at E / 1e4 the hopper's
# head pressed the fill into the gate past the 5% overlap alarm at t = 5.4 ms (step 3600); the
# run stops itself (exit 4) if that comes back.
add_test(NAME hopper_quick_fill_and_first_6ms
  COMMAND $<TARGET_FILE:gransol> run ${CMAKE_SOURCE_DIR}/cases/hopper/quick_cdt.toml --out ${CMAKE_BINARY_DIR}/hopper_quick_first_steps
          --overwrite --quiet --set run.duration_s=6e-3 --set output.snapshot_interval_s=1.0 --set output.checkpoint_interval_s=1.0)
set_tests_properties(hopper_quick_fill_and_first_6ms PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" TIMEOUT 900)
# The contact lists against an O(n^2) brute-force search on a real case (polydisperse Table 3.8
# mix, periodic strip, walls, top-up insertions and an outlet), every 100 steps for 0.02 s
# (gransol run --check-contacts; the unit tests do the same on boxes). Added in session 11 when
# the 23 C quick runs' mass flow differed between binaries before and after the session-7 loop.
add_test(NAME quick_strip_contacts_equal_brute_force
  COMMAND $<TARGET_FILE:gransol> run ${CMAKE_SOURCE_DIR}/cases/incline_hightemp/quick_23C.toml --out ${CMAKE_BINARY_DIR}/ch3_quick_check_contacts
          --overwrite --quiet --set run.duration_s=0.02 --set run.seed=2 --check-contacts 100)
set_tests_properties(quick_strip_contacts_equal_brute_force PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" TIMEOUT 300
  PASS_REGULAR_EXPRESSION "--check-contacts: [1-9][0-9]* checks, the Verlet lists' contacts equal brute force at each")
# The Chapter 3 quick strip's one-off fills (Table 3.7 regions 4-6) for three seeds. Before
# session 6, seeds 2 and 3 were refused: region 5 left spheres caged against region 2's fill.
foreach(seed 1 2 3)
  add_test(NAME quick_strip_fills_for_seed_${seed}
    COMMAND $<TARGET_FILE:gransol> run ${CMAKE_SOURCE_DIR}/cases/incline_hightemp/quick_23C.toml --out ${CMAKE_BINARY_DIR}/ch3_quick_fill_${seed}
            --overwrite --quiet --set run.duration_s=3e-5 --set run.seed=${seed})
  set_tests_properties(quick_strip_fills_for_seed_${seed} PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}" TIMEOUT 120)
endforeach()
# scripts/hopper_seeds.py's plan (--dry-run on a hand-made layout) and scripts/resumable_runs.py's stop (a SIGTERM reaches every running child, each leaves its checkpoint, later runs are not begun), with stand-in children.
add_test(NAME hopper_seeds_plan_and_stop
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_hopper_seeds.py ${CMAKE_SOURCE_DIR}/scripts ${CMAKE_BINARY_DIR}/hopper_seeds_check)
set_tests_properties(hopper_seeds_plan_and_stop PROPERTIES PASS_REGULAR_EXPRESSION "all hopper_seeds checks passed" TIMEOUT 120)
