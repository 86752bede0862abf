// The suite's false-failure budget in code: at most 1e-6 per CI run.
#include <gtest/gtest.h>

#include "mppi_jump_test/budget_table.hpp"
#include "mppi_jump_test/statistical_test.hpp"

using namespace mppi_jump::test;

TEST(Budget, SuiteTotalAtMostOneInAMillion) {
  double total = 0;
  int checks = 0;
  for (const auto& e : kSuiteBudget) {
    const StatisticalBudget b{e.alpha, e.checks, 0};
    total += b.false_failure_probability();
    checks += e.checks;
  }
  std::printf("suite: %d checks, false-failure budget %.3g per run\n", checks, total);
  EXPECT_LE(total, kSuiteBudgetLimit);
}

TEST(Budget, UnionBoundAndBinomialTail) {
  EXPECT_DOUBLE_EQ((StatisticalBudget{1e-3, 10, 0}.false_failure_probability()), 1e-2);
  // Abseil's form: 2 allowed of 10 trials at 1e-3 each: P(Binomial(10, 1e-3) >= 3) ≈ 1.2e-7.
  EXPECT_NEAR((StatisticalBudget{1e-3, 10, 2}.false_failure_probability()), 1.19e-7, 0.01e-7);
}

TEST(Budget, FreshSeedsDifferAndAreReproducible) {
  EXPECT_NE(fresh_seed(1, 0), fresh_seed(1, 1));
  EXPECT_NE(fresh_seed(1, 0), fresh_seed(2, 0));
  EXPECT_EQ(fresh_seed(5, 7), fresh_seed(5, 7));
}
