# Outside-in cross-checks (label `crosscheck`): plain Python 3 (standard library only) that
# drives the built program and re-derives its numbers from the paper, docs/errata.md and
# ../shared/models.md -- independently of reference/src. See README.md in this folder.
set(MPPI_JUMP_CROSSCHECKS
  noise_streams   # cross-check 2: `sample` against our own Philox4x64-10 and transforms
  update_trace    # cross-check 1: `update --trace`: rollouts, S, S~, weights, update
  simulate        # cross-check 3: `simulate` with noise off and on
  golden_trace    # cross-check 4: `update --trace` byte for byte, every implementation and ISA
  run_trajectory  # cross-check 5: `run --trajectory`: the true noise, states and running cost
  bench           # cross-check 6: `bench`: every derived number recomputed from its saved JSON
)
foreach(name ${MPPI_JUMP_CROSSCHECKS})
  add_test(NAME crosscheck.${name}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_${name}.py $<TARGET_FILE:mppi-jump>)
  set_tests_properties(crosscheck.${name} PROPERTIES LABELS crosscheck TIMEOUT 120)
endforeach()

# Every implementation of the engine's registry against its reference entry: bit-identical for
# every setting, thread count and instruction set; the kernels' primitives against SLEEF's
# scalar functions, Eigen and Random123; no allocation in an optimized iteration.
include(GoogleTest)
add_executable(crosscheck_reference_vs_optimized test_reference_vs_optimized.cpp test_kernel_primitives.cpp)
target_link_libraries(crosscheck_reference_vs_optimized PRIVATE mppi_jump::engine mppi_jump::optimized mppi_jump::test_support rapidcheck rapidcheck_gtest
                      GTest::gtest_main)
gtest_discover_tests(crosscheck_reference_vs_optimized PROPERTIES LABELS crosscheck
                     ENVIRONMENT "RC_PARAMS=seed=20261214 max_success=100 verbose_progress=0")
# It interposes malloc itself, which a sanitizer's runtime also does: not built under
# MPPI_JUMP_SANITIZE (docs/testing.md, "Sanitizers, valgrind and fuzzing").
if(NOT MPPI_JUMP_SANITIZE)
  add_executable(crosscheck_allocations test_allocations.cpp)
  target_link_libraries(crosscheck_allocations PRIVATE mppi_jump::optimized GTest::gtest_main)
  gtest_discover_tests(crosscheck_allocations PROPERTIES LABELS crosscheck)
endif()
target_include_directories(crosscheck_reference_vs_optimized PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/include)  # plain_algorithm1.hpp

# A user's model in the templated form on the batched kernels, built by the package's own
# CMake function as an installed package's user would (batched_user_model.hpp).
include(${PROJECT_SOURCE_DIR}/cmake/mppi_jump-batched.cmake)
mppi_jump_add_batched_model(crosscheck_reference_vs_optimized NAME cart_pendulum
                            HEADER batched_user_model.hpp MODEL ::mppi_jump_test::CartPendulumModel)
