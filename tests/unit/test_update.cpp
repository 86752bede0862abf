// Both update laws on small cases worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mppi_jump/linear.hpp"
#include "mppi_jump/rollout.hpp"
#include "mppi_jump/update.hpp"
#include "mppi_jump/validation.hpp"

using namespace mppi_jump;
using namespace mppi_jump::reference;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
Vector costs(std::initializer_list<double> c) {
  Vector v(static_cast<Eigen::Index>(c.size()));
  Eigen::Index i = 0;
  for (double x : c) v[i++] = x;
  return v;
}
}  // namespace

TEST(ImportanceWeights, HandComputed) {
  // Costs 1, 2, 3 at λ = 1: weights ∝ 1, e⁻¹, e⁻².
  const Weights w = importance_weights(costs({1, 2, 3}), 1.0);
  const double z = 1 + std::exp(-1.0) + std::exp(-2.0);
  EXPECT_NEAR(w.weights[0], 1 / z, 1e-15);
  EXPECT_NEAR(w.weights[1], std::exp(-1.0) / z, 1e-15);
  EXPECT_NEAR(w.weights[2], std::exp(-2.0) / z, 1e-15);
  EXPECT_DOUBLE_EQ(w.diagnostics.min_cost, 1.0);
  EXPECT_NEAR(w.diagnostics.effective_sample_size, 1.0 / w.weights.squaredNorm(), 1e-12);
}

TEST(ImportanceWeights, AllButOneUnderflow) {
  // Without the shift exp(−1e6) underflows for every sample and 0/0 follows; with it the best
  // sample keeps weight exactly 1.
  const Weights w = importance_weights(costs({1e6 + 5000, 1e6, 1e6 + 800}), 1.0);
  EXPECT_EQ(w.weights[0], 0.0);
  EXPECT_EQ(w.weights[1], 1.0);
  EXPECT_EQ(w.weights[2], 0.0);
  EXPECT_DOUBLE_EQ(w.diagnostics.effective_sample_size, 1.0);
}

TEST(ImportanceWeights, NonFiniteCostsAreCountedNotAveraged) {
  const Weights w = importance_weights(costs({2, kNaN, kInf, 2}), 0.5);
  EXPECT_EQ(w.diagnostics.nonfinite_costs, 1);
  EXPECT_EQ(w.diagnostics.infinite_costs, 1);
  EXPECT_EQ(w.weights[1], 0.0);
  EXPECT_EQ(w.weights[2], 0.0);
  EXPECT_DOUBLE_EQ(w.weights[0], 0.5);
  EXPECT_THROW(importance_weights(costs({kNaN, kInf, -kInf}), 1.0), NumericalError);
}

TEST(ImportanceSamplingUpdate, HandComputedEq36) {
  // Two samples, m = 1, N = 2: U + w₀ δu⁰ + w₁ δu¹.
  const ControlSequence U = (Matrix(1, 2) << 1.0, -1.0).finished();
  const std::vector<ControlSequence> du = {(Matrix(1, 2) << 2.0, 0.0).finished(),
                                           (Matrix(1, 2) << -4.0, 6.0).finished()};
  const Weights w = importance_weights(costs({0.0, std::log(3.0)}), 1.0);  // weights ¾, ¼
  EXPECT_NEAR(w.weights[0], 0.75, 1e-15);
  const ControlSequence updated = importance_sampling_update(U, du, w.weights);
  EXPECT_NEAR(updated(0, 0), 1.0 + 0.75 * 2.0 + 0.25 * -4.0, 1e-15);
  EXPECT_NEAR(updated(0, 1), -1.0 + 0.25 * 6.0, 1e-15);
}

TEST(StochasticGradientUpdate, HandComputedEq49) {
  const ControlSequence mu = (Matrix(2, 1) << 0.5, 0.0).finished();
  const std::vector<ControlSequence> du = {(Matrix(2, 1) << 1.0, 2.0).finished(),
                                           (Matrix(2, 1) << 3.0, -2.0).finished()};
  const Vector w = (Vector(2) << 0.5, 0.5).finished();
  const ControlSequence updated = stochastic_gradient_update(mu, du, w, 0.1);
  EXPECT_NEAR(updated(0, 0), 0.5 + 0.1 * 2.0, 1e-15);
  EXPECT_NEAR(updated(1, 0), 0.0, 1e-15);
  // α = 1 and the same weights: the two laws give the same numbers.
  EXPECT_EQ(stochastic_gradient_update(mu, du, w, 1.0), importance_sampling_update(mu, du, w));
}

TEST(WeightedPerturbation, ZeroWeightsIgnoreNonFinitePerturbations) {
  const std::vector<ControlSequence> du = {Matrix::Constant(1, 1, 2.0), Matrix::Constant(1, 1, kNaN)};
  const Vector w = (Vector(2) << 1.0, 0.0).finished();
  EXPECT_DOUBLE_EQ(weighted_perturbation(du, w)(0, 0), 2.0);
}

TEST(StepSizeSchedule, ConstantAndRobbinsMonro) {
  EXPECT_DOUBLE_EQ((StepSizeSchedule{0.3, 0.0, 1.0}.at(1000)), 0.3);
  const StepSizeSchedule rm{1.0, 1.0, 10.0};
  EXPECT_DOUBLE_EQ(rm.at(0), 1.0);
  EXPECT_DOUBLE_EQ(rm.at(10), 0.5);
  EXPECT_DOUBLE_EQ(rm.at(90), 0.1);
}

// A system whose cost is zero has F = −log E_P[e⁰] = 0 exactly. Sampled under Q with c = 2 and
// u ≠ 0, the importance-sampling estimate from S̃ must converge to 0; without E3's constant
// c^{p/2} per step it converges to N (p/2) log c instead (issue 10's finding: 5 log 2 for N = 10).
// M = 20000: the estimate's standard deviation is ≈ 0.006 (the per-sample weight has variance
// ≈ 0.07 against a mean ≈ 0.35), so the tolerance 0.06 is ten of them (fixed seed; a failure by
// chance has probability < 10⁻²²).
TEST(FreeEnergy, ImportanceSampledWithExplorationIsUnbiased) {
  LinearSystemMatrices m;
  m.A = Matrix::Zero(1, 1);
  m.G = m.B = m.H = Matrix::Identity(1, 1);
  m.Q = m.Q_final = Matrix::Zero(1, 1);
  m.x0 = Vector::Zero(1);
  const LinearSystem system(m);
  SamplerSettings s;
  s.samples = 20000;
  s.horizon = 3;
  s.dt = 0.1;
  s.lambda = 1.5;
  s.exploration = 2.0;
  s.sigma_d = Matrix::Constant(1, 1, 0.4);
  s.sigma_j = Matrix::Constant(1, 1, 1.0);
  s.sample_jumps = false;
  s.seed = 31;
  const Sampler sampler = make_sampler(system, s);
  const ControlSequence U = Matrix::Constant(1, 3, 0.2);
  const auto rollouts = sample_rollouts(system, sampler, m.x0, U, 0);
  Vector importance(s.samples);
  for (int i = 0; i < s.samples; ++i) importance[i] = rollouts[static_cast<std::size_t>(i)].importance_cost;
  const double estimate = importance_sampled_free_energy(importance, s.lambda, s.exploration, s.horizon, 1);
  EXPECT_NEAR(estimate, 0.0, 0.06);
  // The uncorrected estimate is off by N (p/2) log c = 1.5 log 2 ≈ 1.04: the test can fail.
  EXPECT_NEAR(free_energy(importance, s.lambda) - estimate, 1.5 * std::log(2.0), 1e-12);
  EXPECT_GT(std::abs(free_energy(importance, s.lambda)), 0.9);
  EXPECT_THROW(importance_sampled_free_energy(importance, s.lambda, 0.0, s.horizon, 1), InvalidSetting);
}

TEST(FreeEnergy, HandComputedEq5AndItsBound) {
  // Costs 1 and 3 at λ = 2: F = −log(½(e^{−½} + e^{−3/2})).
  EXPECT_NEAR(free_energy(costs({1, 3}), 2.0), -std::log(0.5 * (std::exp(-0.5) + std::exp(-1.5))), 1e-15);
  // Shift-stable where the naive form underflows to log(0).
  EXPECT_NEAR(free_energy(costs({1e6, 1e6}), 1.0), 1e6, 1e-9);
  // Jensen (Eq. 9-11): λF ≤ the mean cost, equality for equal costs.
  const Vector c = costs({0.5, 2.0, 7.0, 1.0});
  EXPECT_LT(2.0 * free_energy(c, 2.0), c.mean());
  EXPECT_NEAR(free_energy(costs({4, 4, 4}), 0.5), 8.0, 1e-14);
  EXPECT_THROW(free_energy(costs({kNaN}), 1.0), NumericalError);
}
