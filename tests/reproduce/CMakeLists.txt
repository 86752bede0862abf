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
