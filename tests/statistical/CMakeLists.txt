# Statistical tests (label `statistical`): the sampler's noise against its exact laws, the
# rollouts' jump statistics, the zero-one law against compound Poisson, and convergence of the
# update laws. Budgets: tests/support/include/mppi_jump_test/budget_entries.inc and
# docs/testing.md. MPPI_JUMP_STAT_SEEDS=K reruns every test over K fresh seeds.
include(GoogleTest)
add_executable(statistical_tests
  test_budget.cpp
  test_support_stats.cpp
  test_jump_noise.cpp
  test_rollout_jumps.cpp
  test_zero_one_law.cpp
  test_convergence.cpp
  test_importance_estimator.cpp
  test_trial_independence.cpp
)
target_link_libraries(statistical_tests PRIVATE mppi_jump::test_support mppi_jump::reference mppi_jump::optimized
                      mppi_jump::engine GTest::gtest_main)
target_compile_options(statistical_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(statistical_tests PROPERTIES LABELS statistical DISCOVERY_TIMEOUT 60)
