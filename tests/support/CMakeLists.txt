# Test-only support library: statistics against Boost.Math oracles, the statistical-test runner
# with its budgets and seed switch, closed forms, fixtures and RapidCheck generators.
# Never linked into product code.
add_library(mppi_jump_test_support STATIC
  src/stats.cpp
  src/statistical_test.cpp
  src/fixtures.cpp
  src/closed_form.cpp
)
add_library(mppi_jump::test_support ALIAS mppi_jump_test_support)
target_include_directories(mppi_jump_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mppi_jump_test_support PUBLIC mppi_jump::reference Boost::headers Eigen3::Eigen GTest::gtest)
target_compile_options(mppi_jump_test_support PRIVATE -Wall -Wextra)
