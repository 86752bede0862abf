// The lockstep rollouts (reference/include/mppi_jump/lockstep.hpp): all samples stepped together,
// every per-sample term the reference's own function. On a C++ System (per-sample batches) they
// must be the reference's rollouts bit for bit: the same noise keys, the same expressions in the
// same order, only the loops exchanged. A system of its own batched functions must be called
// once per step, and get the reference's numbers on the same values. (The registry's tests —
// test_mpc.cpp, test_controller.cpp, the update properties — run "lockstep" as a third entry.)
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/lockstep.hpp"
#include "mppi_jump/mpc.hpp"
#include "mppi_jump/rollout.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump_test/state_dependent_oscillator.hpp"

using namespace mppi_jump;

namespace {

// Equal bit for bit, NaN where NaN (a diverged sample's record).
::testing::AssertionResult same(const Matrix& a, const Matrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return ::testing::AssertionFailure() << "sizes differ";
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (!(a(i, j) == b(i, j) || (std::isnan(a(i, j)) && std::isnan(b(i, j)))))
        return ::testing::AssertionFailure() << "(" << i << ", " << j << "): " << a(i, j) << " vs " << b(i, j);
  return ::testing::AssertionSuccess();
}
bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

void expect_same_rollouts(const std::vector<SampleRollout>& lock, const std::vector<SampleRollout>& ref) {
  ASSERT_EQ(lock.size(), ref.size());
  for (std::size_t k = 0; k < ref.size(); ++k) {
    SCOPED_TRACE("sample " + std::to_string(k));
    EXPECT_TRUE(same(lock[k].states, ref[k].states));
    EXPECT_TRUE(same(lock[k].noise, ref[k].noise));
    EXPECT_TRUE(same(lock[k].perturbation, ref[k].perturbation));
    EXPECT_TRUE(same(lock[k].marks, ref[k].marks));
    EXPECT_EQ(lock[k].jumps, ref[k].jumps);
    EXPECT_TRUE(same(lock[k].state_cost, ref[k].state_cost)) << lock[k].state_cost << " vs " << ref[k].state_cost;
    EXPECT_TRUE(same(lock[k].importance_cost, ref[k].importance_cost))
        << lock[k].importance_cost << " vs " << ref[k].importance_cost;
  }
}

ControlSequence wavy_controls(Eigen::Index m, int N) {
  ControlSequence U(m, N);
  for (int i = 0; i < N; ++i)
    for (Eigen::Index j = 0; j < m; ++j) U(j, i) = 3.0 * std::sin(0.37 * i + 1.3 * static_cast<double>(j));
  return U;
}

TEST(Lockstep, CartPoleRolloutsAreTheReferencesBitForBit) {
  const CartPole system;
  for (const ImportanceNoise importance : {ImportanceNoise::combined, ImportanceNoise::brownian})
    for (const JumpScaling scaling : {JumpScaling::algorithm1, JumpScaling::sde, JumpScaling::dt}) {
      SamplerSettings s;
      s.samples = 40;
      s.horizon = 30;
      s.dt = 0.02;
      s.lambda = 0.7;
      s.exploration = 2.0;  // the exploration term of q̃ is not zero
      s.sigma_d = Matrix::Identity(1, 1) * 4.0;
      s.sigma_j = Matrix::Identity(1, 1) * 25.0;
      s.jump_rate = 8.0;  // about 5 jumps per sample
      s.jump_scaling = scaling;
      s.importance_noise = importance;
      s.seed = 17;
      const reference::Sampler sampler = reference::make_sampler(system, s);
      const Vector x0 = system.default_initial_state();
      const ControlSequence U = wavy_controls(1, s.horizon);
      for (const std::uint64_t k : {0u, 7u}) {
        expect_same_rollouts(lockstep::sample_rollouts(system, sampler, x0, U, k),
                             reference::sample_rollouts(system, sampler, x0, U, k));
        const IterationResult a = lockstep::optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1, x0, U, k);
        const IterationResult b = reference::optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1, x0, U, k);
        EXPECT_TRUE(same(a.controls, b.controls));
        EXPECT_TRUE(same(a.weights.weights, b.weights.weights));
      }
    }
}

TEST(Lockstep, CartPoleEpisodeIsTheReferencesBitForBit) {
  const CartPole system;
  MpcSettings s;
  s.sampler.samples = 24;
  s.sampler.horizon = 20;
  s.sampler.sigma_d = Matrix::Identity(1, 1) * 4.0;
  s.sampler.sigma_j = Matrix::Identity(1, 1) * 25.0;
  s.sampler.jump_rate = 5.0;
  s.true_noise = {s.sampler.sigma_d, 5.0, s.sampler.sigma_j, JumpScaling::algorithm1, 3, 2};
  s.steps = 15;
  s.iterations_per_step = 2;
  for (const UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient}) {
    s.law = law;
    s.step_size = {0.5, 0.6, 2.0};
    const EpisodeResult a = lockstep::run_episode(system, s);
    const EpisodeResult b = reference::run_episode(system, s);
    EXPECT_TRUE(same(a.states, b.states));
    EXPECT_TRUE(same(a.controls, b.controls));
    EXPECT_EQ(a.running_cost, b.running_cost);
    EXPECT_EQ(a.effective_sample_sizes, b.effective_sample_sizes);
  }
}

// B(x) depends on x (errata E5): K = B⁺G and J = B⁺H per sample and step, through the System's
// own noise_channels (PerSampleBatches::noise_channels_at). φ = 3 x₀², so the terminal cost counts.
TEST(Lockstep, StateDependentNoiseChannelsAreTheReferencesBitForBit) {
  const mppi_jump_test::StateDependentOscillator system(3.0);
  SamplerSettings s;
  s.samples = 16;
  s.horizon = 25;
  s.dt = 0.05;
  s.exploration = 1.5;
  s.sigma_d = Matrix{{1.0, 0.2}, {0.2, 0.5}};
  s.sigma_j = Matrix::Identity(1, 1) * 2.0;
  s.jump_rate = 4.0;
  const reference::Sampler sampler = reference::make_sampler(system, s);
  const ControlSequence U = wavy_controls(1, s.horizon);
  expect_same_rollouts(lockstep::sample_rollouts(system, sampler, system.default_initial_state(), U, 3),
                       reference::sample_rollouts(system, sampler, system.default_initial_state(), U, 3));
}

// A sample whose state leaves |x| < 1 overflows to inf at its next step: samples end at
// different steps (some at the last, so φ sees a non-finite x_N), others never.
class Cliff final : public ControlChannelSystem {
 public:
  std::string name() const override { return "cliff"; }
  Eigen::Index state_dim() const override { return 1; }
  Eigen::Index control_dim() const override { return 1; }
  Vector drift(const Vector& x) const override { return Vector::Constant(1, std::abs(x[0]) < 1 ? 0.0 : 1e308 * x[0]); }
  Matrix control_matrix(const Vector&) const override { return Matrix::Identity(1, 1); }
  double state_cost(const Vector& x) const override { return x[0] * x[0]; }
  double terminal_cost(const Vector& x) const override { return 10 * x[0] * x[0]; }
  Vector default_initial_state() const override { return Vector::Zero(1); }
  TaskOutcome evaluate_task(const Matrix&, double) const override { return {true, ""}; }
};

TEST(Lockstep, DivergingSamplesEndAtTheReferencesStep) {
  const Cliff system;
  SamplerSettings s;
  s.samples = 64;
  s.horizon = 20;
  s.dt = 0.1;
  s.sigma_d = Matrix::Identity(1, 1) * 0.6;
  s.sigma_j = Matrix::Identity(1, 1);
  s.jump_rate = 1.0;
  const reference::Sampler sampler = reference::make_sampler(system, s);
  const ControlSequence U = ControlSequence::Zero(1, s.horizon);
  const std::vector<SampleRollout> ref = reference::sample_rollouts(system, sampler, Vector::Zero(1), U, 0);
  expect_same_rollouts(lockstep::sample_rollouts(system, sampler, Vector::Zero(1), U, 0), ref);
  int diverged = 0;
  for (const SampleRollout& r : ref) diverged += std::isfinite(r.state_cost) ? 0 : 1;
  EXPECT_GT(diverged, 5);  // the test reaches the branch ...
  EXPECT_LT(diverged, 59);  // ... and keeps samples that do not take it
}

// A C++ system of its own batched functions (a double integrator, the same arithmetic per
// column as its per-sample functions), counting the calls.
class BatchedIntegrator final : public ControlChannelSystem, public BatchedFunctions {
 public:
  mutable int per_sample_calls = 0, drift_batches = 0, control_batches = 0, cost_batches = 0, terminal_batches = 0;
  mutable bool wrong_drift_size = false;
  std::string name() const override { return "batched integrator"; }
  Eigen::Index state_dim() const override { return 2; }
  Eigen::Index control_dim() const override { return 1; }
  Vector drift(const Vector& x) const override {
    ++per_sample_calls;
    return Vector{{x[1], -0.3 * x[1]}};
  }
  Matrix control_matrix(const Vector&) const override {
    ++per_sample_calls;
    return Matrix{{0.0}, {2.0}};
  }
  double state_cost(const Vector& x) const override {
    ++per_sample_calls;
    return x[0] * x[0] + 0.1 * (x[1] * x[1]);
  }
  double terminal_cost(const Vector& x) const override {
    ++per_sample_calls;
    return 5.0 * x[0] * x[0];
  }
  Vector default_initial_state() const override { return Vector{{1.0, 0.0}}; }
  TaskOutcome evaluate_task(const Matrix&, double) const override { return {true, ""}; }

  Matrix drift_batch(const Matrix& X) const override {
    ++drift_batches;
    Matrix F(2, X.cols() + (wrong_drift_size ? 1 : 0));
    F.setZero();
    for (Eigen::Index a = 0; a < X.cols(); ++a) F.col(a) = Vector{{X(1, a), -0.3 * X(1, a)}};
    return F;
  }
  MatrixBatch control_matrix_batch(const Matrix&) const override {
    ++control_batches;
    return MatrixBatch::shared(Matrix{{0.0}, {2.0}});
  }
  bool noise_through_controls() const override { return true; }
  MatrixBatch diffusion_matrix_batch(const Matrix&) const override { return {}; }
  MatrixBatch jump_matrix_batch(const Matrix&) const override { return {}; }
  Vector state_cost_batch(const Matrix& X) const override {
    ++cost_batches;
    return (X.row(0).array() * X.row(0).array() + 0.1 * (X.row(1).array() * X.row(1).array())).transpose();
  }
  Vector terminal_cost_batch(const Matrix& X) const override {
    ++terminal_batches;
    return (5.0 * X.row(0).array() * X.row(0).array()).transpose();
  }
};

TEST(Lockstep, ABatchedSystemIsCalledOncePerStepWithTheReferencesNumbers) {
  BatchedIntegrator system;
  SamplerSettings s;
  s.samples = 50;
  s.horizon = 12;
  s.dt = 0.05;
  s.exploration = 1.3;
  s.sigma_d = Matrix::Identity(1, 1);
  s.sigma_j = Matrix::Identity(1, 1) * 9.0;
  s.jump_rate = 3.0;
  const reference::Sampler sampler = reference::make_sampler(system, s);
  const ControlSequence U = wavy_controls(1, s.horizon);
  const Vector x0 = system.default_initial_state();
  const std::vector<SampleRollout> lock = lockstep::sample_rollouts(system, sampler, x0, U, 2);
  EXPECT_EQ(system.per_sample_calls, 0);
  EXPECT_EQ(system.drift_batches, s.horizon);
  EXPECT_EQ(system.control_batches, s.horizon);
  EXPECT_EQ(system.cost_batches, s.horizon);
  EXPECT_EQ(system.terminal_batches, 1);
  // The reference calls the per-sample functions (M N times each, at least): the same values, so
  // the same bits.
  expect_same_rollouts(lock, reference::sample_rollouts(system, sampler, x0, U, 2));
  EXPECT_GE(system.per_sample_calls, s.samples * s.horizon * 3);
}

TEST(Lockstep, ABatchOfTheWrongSizeIsRefusedNamingTheFunction) {
  BatchedIntegrator system;
  system.wrong_drift_size = true;
  SamplerSettings s;
  s.samples = 5;
  s.horizon = 4;
  s.sigma_d = Matrix::Identity(1, 1);
  s.sigma_j = Matrix::Identity(1, 1);
  const reference::Sampler sampler = reference::make_sampler(system, s);
  try {
    lockstep::sample_rollouts(system, sampler, system.default_initial_state(), ControlSequence::Zero(1, 4), 0);
    FAIL() << "expected InvalidSetting";
  } catch (const InvalidSetting& e) {
    EXPECT_EQ(std::string(e.what()), "invalid system: drift_batch must return 2x5 (got 2x6)");
  }
}

}  // namespace
