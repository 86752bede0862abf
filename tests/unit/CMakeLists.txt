include(GoogleTest)
add_executable(unit_tests
  test_systems.cpp
  test_noise.cpp
  test_dynamics_cost.cpp
  test_update.cpp
  test_mpc.cpp
)
target_link_libraries(unit_tests PRIVATE mppi_jump::engine GTest::gtest_main)
gtest_discover_tests(unit_tests PROPERTIES LABELS unit)

# A user's system with state-dependent noise channels (errata E5), through both implementations.
add_executable(state_dependent_noise_tests test_state_dependent_noise.cpp)
target_link_libraries(state_dependent_noise_tests PRIVATE mppi_jump::optimized GTest::gtest_main)
target_include_directories(state_dependent_noise_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/include)  # state_dependent_oscillator.hpp
gtest_discover_tests(state_dependent_noise_tests PROPERTIES LABELS unit)

# The program's error paths, run as a user would run it.
add_executable(cli_tests test_cli.cpp)
target_link_libraries(cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(cli_tests PRIVATE MPPI_JUMP_BINARY="$<TARGET_FILE:mppi-jump>"
                           MPPI_JUMP_TEST_VERSION="${PROJECT_VERSION}" MPPI_JUMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_tests mppi-jump)
gtest_discover_tests(cli_tests PROPERTIES LABELS unit)

# The bad-input battery (issue 10): a table of bad inputs to every command, each refused with
# exit 2, one line naming the field, and no file created or changed.
add_executable(bad_input_battery_tests test_bad_input_battery.cpp)
target_link_libraries(bad_input_battery_tests PRIVATE GTest::gtest_main)
target_compile_definitions(bad_input_battery_tests PRIVATE MPPI_JUMP_BINARY="$<TARGET_FILE:mppi-jump>")
add_dependencies(bad_input_battery_tests mppi-jump)
gtest_discover_tests(bad_input_battery_tests PROPERTIES LABELS unit TIMEOUT 60)

# The statistics `compare` prints (engine/src/statistics.cpp), against known values and exact sums.
add_executable(compare_statistics_tests test_compare_statistics.cpp)
target_link_libraries(compare_statistics_tests PRIVATE mppi_jump::engine rapidcheck rapidcheck_gtest GTest::gtest_main)
gtest_discover_tests(compare_statistics_tests PROPERTIES LABELS unit
                     ENVIRONMENT "RC_PARAMS=seed=20261214 max_success=300 verbose_progress=0")

# The settings layer (engine/src/settings.cpp): a config with every key away from its default, through
# config_from_json and make_mpc_settings, against values written in the test (issue 9).
add_executable(settings_layer_tests test_settings_layer.cpp)
target_link_libraries(settings_layer_tests PRIVATE mppi_jump::engine mppi_jump::test_support GTest::gtest_main)
gtest_discover_tests(settings_layer_tests PROPERTIES LABELS unit)
target_include_directories(unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/include)  # plain_algorithm1.hpp

# The engine (issue 18): the one settings table (JSON, flags, the fuzz dictionary), the
# implementation registry and the operations every front end calls.
add_executable(engine_tests test_engine.cpp)
target_link_libraries(engine_tests PRIVATE mppi_jump::engine GTest::gtest_main)
target_compile_definitions(engine_tests PRIVATE MPPI_JUMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(engine_tests PROPERTIES LABELS unit)

# engine::Controller (issue 20): command(x) in a user's own loop, against run_episode bit for bit.
add_executable(controller_tests test_controller.cpp)
target_link_libraries(controller_tests PRIVATE mppi_jump::engine GTest::gtest_main)
target_include_directories(controller_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/include)
gtest_discover_tests(controller_tests PROPERTIES LABELS unit)

# The lockstep rollouts (issue 20's batched systems): on C++ systems the reference's bits, a
# batched system called once per step.
add_executable(lockstep_tests test_lockstep.cpp)
target_link_libraries(lockstep_tests PRIVATE mppi_jump::reference GTest::gtest_main)
target_include_directories(lockstep_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/include)  # state_dependent_oscillator.hpp
gtest_discover_tests(lockstep_tests PROPERTIES LABELS unit)

# Issue 19's readings of the weights (errata E16, E17): γ on the cross term, the sampler's own
# jump law with Eq. (12)'s γ^J, γ^M; Boost.Math's normal density as an oracle.
add_executable(weight_readings_tests test_weight_readings.cpp)
target_link_libraries(weight_readings_tests PRIVATE mppi_jump::engine mppi_jump::test_support Boost::headers GTest::gtest_main)
gtest_discover_tests(weight_readings_tests PROPERTIES LABELS unit)
