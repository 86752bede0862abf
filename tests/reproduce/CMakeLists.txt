# `mppi-jump reproduce` (label `reproduce`): its rules and file checks (C++), and the whole
# pipeline on tiny experiments -- report numbers recomputed independently, resume after kill -9,
# refusal of mixed arguments, GNU parallel shards + merge, figures.
include(GoogleTest)
add_executable(reproduce_tests test_reproduce_rules.cpp)
target_link_libraries(reproduce_tests PRIVATE mppi_jump::experiment GTest::gtest_main)
target_compile_definitions(reproduce_tests PRIVATE MPPI_JUMP_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/experiments")
gtest_discover_tests(reproduce_tests PROPERTIES LABELS reproduce)

add_test(NAME reproduce.pipeline
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_pipeline.sh $<TARGET_FILE:mppi-jump> ${CMAKE_CURRENT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/pipeline)
# OMP_WAIT_POLICY=passive: on a loaded machine, spinning OpenMP workers of its many short runs
# burned most of its time (300 s timeouts at load 5; 81 s passive). It changes no number.
set_tests_properties(reproduce.pipeline PROPERTIES LABELS reproduce TIMEOUT 900 ENVIRONMENT "OMP_WAIT_POLICY=passive")

# The committed results (docs/reproduction/): every number of each report recomputed from the
# committed per-trial records, so an edited report or record, or a program change that alters
# the report's arithmetic, is caught. The trajectories are not committed: Fig. 6's total
# variance is checked only where they are present (after a local run).
add_test(NAME reproduce.committed_reports
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py --without-trajectories
                 ${PROJECT_SOURCE_DIR}/docs/reproduction)
add_test(NAME reproduce.committed_reports_first_calibration
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py --without-trajectories
                 ${PROJECT_SOURCE_DIR}/docs/reproduction/first-calibration)
add_test(NAME reproduce.committed_reports_matched
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py --without-trajectories
                 ${PROJECT_SOURCE_DIR}/docs/reproduction/matched)
# Table II's multiverse screening (pre-registration amendment 6), committed reading by reading as
# each completes: docs/reproduction/multiverse-table2/<experiment>/ (a study's --out layout).
add_test(NAME reproduce.committed_reports_multiverse_table2
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py --without-trajectories
                 ${PROJECT_SOURCE_DIR}/docs/reproduction/multiverse-table2)
# Fig. 6's totals recomputed from bands.csv (no trajectories committed), tested against faults
# planted in a copy of the shipped Table II: a band widened, a total edited in
# total_variance.csv and in summary.json, a row's bands dropped; each must be caught.
add_test(NAME reproduce.committed_reports_fig6_planted
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report_planted.py
                 ${PROJECT_SOURCE_DIR}/docs/reproduction/table2)
set_tests_properties(reproduce.committed_reports reproduce.committed_reports_first_calibration
                     reproduce.committed_reports_matched reproduce.committed_reports_multiverse_table2
                     reproduce.committed_reports_fig6_planted
                     PROPERTIES LABELS reproduce)

# The multiverse (docs/reproduction/preregistration.md §2 and amendment 1): the experiment files
# are what experiments/multiverse/generate.py writes (the C++ side, that each parses and resolves
# to valid settings: ExperimentFiles.EveryMultiverseFileParses above); the page
# docs/reproduction/multiverse/ is what scripts/multiverse.py writes from the committed results
# folders; every number on it is recomputed from the per-trial records by check_multiverse.py,
# which also runs check_report.py's check on each results folder. With no results folder
# committed, the page holds R0 (the shipped Table I) alone and all of these pass.
# reproduce.multiverse_planted plants three faults in copies (a count in results.csv, one trial's
# success in trials.csv, a p in the README) and requires each to be caught.
add_test(NAME reproduce.multiverse_files
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/experiments/multiverse/generate.py --check)
add_test(NAME reproduce.multiverse_page COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/multiverse.py --check)
add_test(NAME reproduce.multiverse_records COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_multiverse.py)
add_test(NAME reproduce.multiverse_planted
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_multiverse.py --planted)
# Table II's page (amendment 6), docs/reproduction/multiverse-table2/, the same way (--table 2).
add_test(NAME reproduce.multiverse_table2_page
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/multiverse.py --table 2 --check)
add_test(NAME reproduce.multiverse_table2_records
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_multiverse.py --table 2)
add_test(NAME reproduce.multiverse_table2_planted
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_multiverse.py --table 2 --planted)
set_tests_properties(reproduce.multiverse_files reproduce.multiverse_page reproduce.multiverse_records
                     reproduce.multiverse_planted reproduce.multiverse_table2_page
                     reproduce.multiverse_table2_records reproduce.multiverse_table2_planted
                     PROPERTIES LABELS reproduce)

# The matched regime's code (preregistration §1): tolerances per candidate, the matched_regime
# rule, the experiment files as pre-registered, and the committed reports regenerated byte for
# byte from their records (the defaults keep every output; test_committed_reports.cpp).
add_executable(matched_regime_tests test_matched_regime.cpp test_committed_reports.cpp)
target_link_libraries(matched_regime_tests PRIVATE mppi_jump::experiment GTest::gtest_main)
target_compile_definitions(matched_regime_tests PRIVATE MPPI_JUMP_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/experiments")
gtest_discover_tests(matched_regime_tests PROPERTIES LABELS reproduce)

# The committed matched-regime files are what experiments/generate_matched.py writes.
add_test(NAME reproduce.matched_files
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/experiments/generate_matched.py --check)
set_tests_properties(reproduce.matched_files PROPERTIES LABELS reproduce)

# The whole study's measured time (docs/reproduction/study_time.md) is what the committed
# timing records give (scripts/study_time.py; rerun it after committing a results folder).
add_test(NAME reproduce.study_time COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/study_time.py --check)
set_tests_properties(reproduce.study_time PROPERTIES LABELS reproduce)
