// reference/ and optimized/ behind one API give the same numbers, bit for bit, whatever the
// thread count (as Abseil checks its slow and fast Randen against one golden array).
#include <gtest/gtest.h>
#include <omp.h>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/linear.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/validation.hpp"

using namespace mppi_jump;

namespace {

SamplerSettings settings_for(const System& system, int samples, int horizon, double dt) {
  SamplerSettings s;
  s.samples = samples;
  s.horizon = horizon;
  s.dt = dt;
  s.lambda = 3.0;
  s.exploration = 1.7;
  s.sigma_d = 0.4 * Matrix::Identity(system.diffusion_dim(), system.diffusion_dim());
  s.sigma_j = 2.0 * Matrix::Identity(system.jump_dim(), system.jump_dim());
  s.jump_rate = 4.0;
  s.seed = 99;
  return s;
}

void expect_same_rollouts(const std::vector<SampleRollout>& a, const std::vector<SampleRollout>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t m = 0; m < a.size(); ++m) {
    EXPECT_EQ(a[m].states, b[m].states) << m;
    EXPECT_EQ(a[m].noise, b[m].noise) << m;
    EXPECT_EQ(a[m].perturbation, b[m].perturbation) << m;
    EXPECT_EQ(a[m].jumps, b[m].jumps) << m;
    EXPECT_EQ(a[m].state_cost, b[m].state_cost) << m;
    EXPECT_EQ(a[m].importance_cost, b[m].importance_cost) << m;
  }
}

LinearSystem general_linear_system() {
  // B ≠ G, H ≠ B (p = 3, q = 2): the pseudo-inverse path of noise_channels().
  LinearSystemMatrices m;
  m.A = (Matrix(3, 3) << 0, 1, 0, -1, -0.2, 0.3, 0, 0, -0.5).finished();
  m.B = (Matrix(3, 3) << 1, 0, 0.2, 0, 1.5, 0, 0.1, 0, 0.7).finished();
  m.G = m.B * (Matrix(3, 2) << 1, 0, 0.5, 1, 0, -1).finished();
  m.H = m.B * (Matrix(3, 2) << 0.3, 0, 0, 1, 1, 0).finished();
  m.Q = Matrix::Identity(3, 3);
  m.Q_final = 5 * Matrix::Identity(3, 3);
  m.x0 = (Vector(3) << 1, 0, -1).finished();
  return LinearSystem(m);
}

}  // namespace

TEST(ReferenceVsOptimized, RolloutsAndUpdatesForEveryThreadCount) {
  const CartPole cartpole;
  const Quadrotor quadrotor;
  const LinearSystem linear = general_linear_system();
  const std::vector<std::pair<const System*, SamplerSettings>> cases = {
      {&cartpole, settings_for(cartpole, 37, 25, 0.02)},
      {&quadrotor, settings_for(quadrotor, 23, 30, 0.01)},
      {&linear, settings_for(linear, 41, 20, 0.05)}};
  for (const auto& [system, s] : cases) {
    const reference::Sampler sampler = reference::make_sampler(*system, s);
    const Vector x = system->default_initial_state();
    const ControlSequence U = system->control_init().replicate(1, s.horizon) +
                              0.1 * Matrix::Ones(system->control_dim(), s.horizon);
    const auto expected = reference::sample_rollouts(*system, sampler, x, U, 5);
    const IterationResult expected_update =
        reference::optimize_control_sequence(*system, sampler, UpdateLaw::importance_sampling, 1.0, x, U, 5);
    for (int threads : {1, 2, 3, 7}) {
      omp_set_num_threads(threads);
      SCOPED_TRACE(system->name() + ", threads " + std::to_string(threads));
      expect_same_rollouts(optimized::sample_rollouts(*system, sampler, x, U, 5), expected);
      const IterationResult got =
          optimized::optimize_control_sequence(*system, sampler, UpdateLaw::importance_sampling, 1.0, x, U, 5);
      EXPECT_EQ(got.controls, expected_update.controls);
      EXPECT_EQ(got.weights.weights, expected_update.weights.weights);
    }
  }
}

TEST(ReferenceVsOptimized, EpisodesAreBitIdentical) {
  const CartPole cartpole;
  MpcSettings s;
  s.sampler = settings_for(cartpole, 64, 30, 0.02);
  s.steps = 20;
  s.true_noise.sigma_d = s.sampler.sigma_d;
  s.true_noise.sigma_j = s.sampler.sigma_j;
  s.true_noise.jump_rate = s.sampler.jump_rate;
  s.true_noise.seed = 4;
  for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient}) {
    s.law = law;
    const EpisodeResult expected = reference::run_episode(cartpole, s);
    for (int threads : {1, 2, 5}) {
      omp_set_num_threads(threads);
      const EpisodeResult got = optimized::run_episode(cartpole, s);
      EXPECT_EQ(got.states, expected.states) << threads;
      EXPECT_EQ(got.controls, expected.controls) << threads;
      EXPECT_EQ(got.running_cost, expected.running_cost) << threads;
    }
  }
}

TEST(ReferenceVsOptimized, FailuresInsideTheParallelRegionAreReported) {
  // A singular metric (a control no noise reaches) throws in every rollout; the optimized
  // version must rethrow it, not terminate or swallow it.
  LinearSystemMatrices m;
  m.A = Matrix::Zero(2, 2);
  m.B = (Matrix(2, 1) << 1, 0).finished();
  m.G = (Matrix(2, 1) << 0, 1).finished();  // outside the range of B: 𝒢 = 0
  m.H = m.B;
  m.Q = m.Q_final = Matrix::Identity(2, 2);
  m.x0 = Vector::Zero(2);
  const LinearSystem system(m);
  SamplerSettings s = settings_for(system, 8, 5, 0.1);
  const reference::Sampler sampler = reference::make_sampler(system, s);
  omp_set_num_threads(2);
  EXPECT_THROW(optimized::sample_rollouts(system, sampler, m.x0, Matrix::Zero(1, 5), 0), NumericalError);
}
