#pragma once
/// The suite's false-failure budget, test by test (docs/testing.md has the same table with
/// each test's method). run_statistical_test refuses to run a test that is not listed here
/// or whose number of checks or α differs, and Budget.SuiteTotalAtMostOneInAMillion checks
/// the total.
#include <string_view>

namespace mppi_jump::test {

struct BudgetEntry {
  std::string_view test;  ///< gtest Suite.Name
  int checks;             ///< trials
  double alpha;           ///< per check
};

inline constexpr BudgetEntry kSuiteBudget[] = {
#include "mppi_jump_test/budget_entries.inc"
};

inline constexpr double kSuiteBudgetLimit = 1e-6;

}  // namespace mppi_jump::test
