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
set_tests_properties(reproduce.committed_reports reproduce.committed_reports_first_calibration PROPERTIES LABELS reproduce)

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
set_tests_properties(reproduce.multiverse_files reproduce.multiverse_page reproduce.multiverse_records
                     reproduce.multiverse_planted PROPERTIES LABELS reproduce)
