// Every implementation of the engine's registry (engine::implementations(): optimized, and any
// registered later) gives the numbers of the registry's "reference" entry, bit for bit, for
// every shipped system, setting, sample count, thread count and instruction set, through the
// registry's own operations: run_episode, optimize_control_sequence, sample_rollouts and
// iteration_with_workspace (as BLIS tests each kernel behind its one interface, and Abseil
// checks its slow and fast Randen against one golden array). The tests of optimized/'s kernels
// themselves (which systems have one, the instruction sets) are at the top.
#include <gtest/gtest.h>
#include <omp.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <limits>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump_test/bits.hpp"
#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/linear.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/templated_system.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump_test/plain_algorithm1.hpp"

#include "batched_user_model.hpp"
#include "cart_pendulum_batched_kernels.hpp"

using namespace mppi_jump;
using engine::Implementation;

namespace {

// The registry's reference entry: what every other entry is compared against.
const Implementation& the_reference() { return engine::find_implementation("reference"); }

// Every registered implementation but the reference, in the registry's order: the parameters
// of the TEST_Ps below, so a third implementation is cross-checked as soon as it is registered.
std::vector<const Implementation*> implementations_to_check() {
  std::vector<const Implementation*> all;
  for (const Implementation& i : engine::implementations())
    if (std::string(i.name) != the_reference().name) all.push_back(&i);
  return all;
}

// A test run once per implementation to check: implementation() is the parameter's entry.
class SameBitsAsTheReference : public ::testing::TestWithParam<const Implementation*> {
 protected:
  const Implementation& implementation() const { return *GetParam(); }
};

// Bitwise equality (so +0 and −0 differ), with any NaN equal to any NaN (both sides mark a
// diverged rollout with NaN; the payload is not part of the contract).
bool same_bits(double a, double b) { return test::same_bits(a, b, true); }
::testing::AssertionResult same_bits(const Matrix& a, const Matrix& b) { return test::same_bits(a, b, true); }

::testing::AssertionResult same_rollouts(const std::vector<SampleRollout>& a, const std::vector<SampleRollout>& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << a.size() << " vs " << b.size() << " samples";
  for (std::size_t m = 0; m < a.size(); ++m) {
    const auto fail = [&](const char* what) { return ::testing::AssertionFailure() << "sample " << m << ": " << what; };
    if (auto r = same_bits(a[m].states, b[m].states); !r) return fail("states ") << r.message();
    if (auto r = same_bits(a[m].noise, b[m].noise); !r) return fail("noise ") << r.message();
    if (auto r = same_bits(a[m].perturbation, b[m].perturbation); !r) return fail("perturbation ") << r.message();
    if (auto r = same_bits(a[m].marks, b[m].marks); !r) return fail("marks ") << r.message();
    if (a[m].jumps != b[m].jumps) return fail("jumps");
    if (!same_bits(a[m].state_cost, b[m].state_cost)) return fail("S");
    if (!same_bits(a[m].importance_cost, b[m].importance_cost)) return fail("S~");
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_iteration(const IterationResult& a, const IterationResult& b) {
  if (auto r = same_bits(a.controls, b.controls); !r) return ::testing::AssertionFailure() << "controls " << r.message();
  if (auto r = same_bits(a.weights.weights, b.weights.weights); !r)
    return ::testing::AssertionFailure() << "weights " << r.message();
  const WeightDiagnostics &x = a.weights.diagnostics, &y = b.weights.diagnostics;
  if (x.nonfinite_costs != y.nonfinite_costs || x.infinite_costs != y.infinite_costs ||
      !same_bits(x.min_cost, y.min_cost) || !same_bits(x.effective_sample_size, y.effective_sample_size))
    return ::testing::AssertionFailure() << "weight diagnostics";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_episode(const EpisodeResult& a, const EpisodeResult& b) {
  if (auto r = same_bits(a.states, b.states); !r) return ::testing::AssertionFailure() << "states " << r.message();
  if (auto r = same_bits(a.controls, b.controls); !r) return ::testing::AssertionFailure() << "controls " << r.message();
  if (auto r = same_bits(a.true_diffusion, b.true_diffusion); !r)
    return ::testing::AssertionFailure() << "true diffusion " << r.message();
  if (auto r = same_bits(a.true_marks, b.true_marks); !r) return ::testing::AssertionFailure() << "true marks " << r.message();
  if (a.true_jumps != b.true_jumps) return ::testing::AssertionFailure() << "true jumps";
  if (!same_bits(a.running_cost, b.running_cost)) return ::testing::AssertionFailure() << "running cost";
  if (a.nonfinite_samples != b.nonfinite_samples) return ::testing::AssertionFailure() << "non-finite samples";
  if (!same_bits(a.min_effective_sample_size, b.min_effective_sample_size))
    return ::testing::AssertionFailure() << "minimum effective sample size";
  if (a.effective_sample_sizes.size() != b.effective_sample_sizes.size())
    return ::testing::AssertionFailure() << "number of iterations";
  for (std::size_t i = 0; i < a.effective_sample_sizes.size(); ++i)
    if (!same_bits(a.effective_sample_sizes[i], b.effective_sample_sizes[i]))
      return ::testing::AssertionFailure() << "effective sample size of iteration " << i;
  if (a.outcome.success != b.outcome.success || a.outcome.reason != b.outcome.reason)
    return ::testing::AssertionFailure() << "outcome";
  if (a.aborted != b.aborted || a.abort_reason != b.abort_reason) return ::testing::AssertionFailure() << "aborted";
  return ::testing::AssertionSuccess();
}

// The error message of `f` (empty if it returned).
std::string numerical_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const NumericalError& e) {
    return e.what();
  }
  return "";
}

// Runs `body` once per (instruction set of optimized/'s kernels, OpenMP thread count), the
// process-wide configuration no implementation's numbers may depend on, restoring both afterwards.
void for_every_kernel(const std::vector<int>& thread_counts, const std::function<void()>& body) {
  const std::string isa = optimized::instruction_set();
  const int threads = omp_get_max_threads();
  for (const std::string& name : optimized::available_instruction_sets()) {
    optimized::set_instruction_set(name);
    for (int t : thread_counts) {
      omp_set_num_threads(t);
      SCOPED_TRACE(name + ", " + std::to_string(t) + " threads");
      body();
    }
  }
  optimized::set_instruction_set(isa);
  omp_set_num_threads(threads);
}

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

// A full (non-diagonal) positive-definite covariance, so that L, Σ_D⁻¹ and J mix components.
Matrix full_covariance(Eigen::Index d, double scale) {
  Matrix a = Matrix::Identity(d, d);
  for (Eigen::Index i = 0; i < d; ++i)
    for (Eigen::Index j = 0; j < i; ++j) a(i, j) = 0.3 / static_cast<double>(1 + i + j);
  return scale * a * a.transpose();
}

LinearSystem general_linear_system() {
  // B ≠ G, H ≠ B (p = 3, q = 2): the pseudo-inverse path of noise_channels().
  LinearSystemMatrices m;
  m.A = (Matrix(3, 3) << 0, 1, 0, -1, -0.2, 0.3, 0, 0, -0.5).finished();
  m.B = (Matrix(3, 3) << 1, 0, 0.2, 0, 1.5, 0, 0.1, 0, 0.7).finished();
  m.G = m.B * (Matrix(3, 2) << 1, 0, 0.5, 1, 0, -1).finished();
  m.H = m.B * (Matrix(3, 2) << 0.3, 0, 0, 1, 1, 0).finished();
  m.Q = (Matrix(3, 3) << 2, 0.1, 0, 0.1, 1, 0.3, 0, 0.3, 1.5).finished();
  m.Q_final = 5 * Matrix::Identity(3, 3);
  m.x0 = (Vector(3) << 1, 0, -1).finished();
  return LinearSystem(m);
}

LinearSystem wide_linear_system() {
  // n = 6, m = 5, p = 5, q = 4: Eigen's dot order beyond one packet, a rectangular B.
  LinearSystemMatrices m;
  const int n = 6;
  m.A = Matrix::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    m.A(i, i) = -0.3 - 0.1 * i;
    if (i + 1 < n) m.A(i, i + 1) = 0.5;
  }
  m.B = Matrix::Zero(n, 5);
  for (int i = 0; i < 5; ++i) {
    m.B(i, i) = 1.0 + 0.1 * i;
    m.B(i + 1, i) = 0.2;
  }
  m.G = m.B * full_covariance(5, 1.0);
  m.H = m.B.leftCols(4);
  m.Q = Matrix::Identity(n, n) + 0.1 * Matrix::Ones(n, n);
  m.Q_final = 2 * Matrix::Identity(n, n);
  m.x0 = Vector::LinSpaced(n, -1, 1);
  return LinearSystem(m);
}

struct Case {
  std::string name;
  const System* system;
  SamplerSettings settings;
  Vector x;
  ControlSequence controls;
};

ControlSequence wavy_controls(const System& system, int horizon) {
  ControlSequence U = system.control_init().replicate(1, horizon);
  for (int j = 0; j < horizon; ++j)
    for (Eigen::Index c = 0; c < U.rows(); ++c) U(c, j) += 0.3 * std::sin(0.7 * j + static_cast<double>(c));
  return U;
}

// sample_rollouts, optimize_control_sequence with both laws (with the samples' records), and
// iteration_with_workspace with both laws alternately on one workspace, against the reference.
void expect_same_everything(const Implementation& implementation, const Case& c) {
  SCOPED_TRACE(c.name);
  const Implementation& reference = the_reference();
  const reference::Sampler sampler = reference::make_sampler(*c.system, c.settings);
  const std::uint64_t k = 5;
  const auto expected = reference.sample_rollouts(*c.system, sampler, c.x, c.controls, k);
  const IterationResult is = reference.optimize_control_sequence(*c.system, sampler, UpdateLaw::importance_sampling,
                                                                 1.0, c.x, c.controls, k);
  const IterationResult sg = reference.optimize_control_sequence(*c.system, sampler, UpdateLaw::stochastic_gradient,
                                                                 0.37, c.x, c.controls, k);
  for_every_kernel({1, 2, 3, 7}, [&] {
    EXPECT_TRUE(same_rollouts(implementation.sample_rollouts(*c.system, sampler, c.x, c.controls, k), expected));
    const IterationResult got_is = implementation.optimize_control_sequence(
        *c.system, sampler, UpdateLaw::importance_sampling, 1.0, c.x, c.controls, k);
    EXPECT_TRUE(same_iteration(got_is, is));
    EXPECT_TRUE(same_rollouts(got_is.samples, is.samples));
    const IterationResult got_sg = implementation.optimize_control_sequence(
        *c.system, sampler, UpdateLaw::stochastic_gradient, 0.37, c.x, c.controls, k);
    EXPECT_TRUE(same_iteration(got_sg, sg));
    EXPECT_TRUE(same_rollouts(got_sg.samples, sg.samples));
    const reference::IterationFunction iterate = implementation.iteration_with_workspace(*c.system, sampler);
    EXPECT_TRUE(same_iteration(iterate(*c.system, sampler, UpdateLaw::stochastic_gradient, 0.37, c.x, c.controls, k), sg));
    EXPECT_TRUE(same_iteration(iterate(*c.system, sampler, UpdateLaw::importance_sampling, 1.0, c.x, c.controls, k), is));
  });
}

}  // namespace

// --- The registry --------------------------------------------------------------------------------

TEST(Registry, EveryImplementationButTheReferenceIsCrossChecked) {
  ASSERT_FALSE(engine::implementations().empty());
  EXPECT_STREQ(engine::implementations().front().name, "reference");  // the entry compared against
  EXPECT_EQ(&the_reference(), &engine::implementations().front());
  const std::vector<const Implementation*> checked = implementations_to_check();
  EXPECT_EQ(checked.size() + 1, engine::implementations().size());
  EXPECT_FALSE(checked.empty());  // otherwise the TEST_Ps below compare nothing
  for (const Implementation* i : checked) EXPECT_NE(i, &the_reference());
}

// --- optimized/'s kernels themselves -----------------------------------------------------------

TEST(OptimizedKernels, ShippedSystemsHaveTheBatchedKernel) {
  EXPECT_TRUE(optimized::has_batched_kernel(CartPole()));
  EXPECT_TRUE(optimized::has_batched_kernel(Quadrotor()));
  EXPECT_TRUE(optimized::has_batched_kernel(general_linear_system()));
  EXPECT_TRUE(optimized::has_batched_kernel(wide_linear_system()));
  EXPECT_FALSE(optimized::available_instruction_sets().empty());
  EXPECT_EQ(optimized::available_instruction_sets().back(), "sse2");
}

TEST(OptimizedKernels, UnknownInstructionSetIsRefused) {
  EXPECT_THROW(optimized::set_instruction_set("avx1024"), InvalidSetting);
}

// Parameters away from 1 and 0, so that no factor of the model's expressions is exact by
// accident (with m_p = 1, (m_p s) s = m_p (s s) and a wrong order would go unseen).
CartPole unusual_cartpole() {
  CartPoleParameters p;
  p.cart_mass = 1.3;
  p.pole_mass = 0.7;
  p.pole_length = 0.9;
  p.gravity = 9.7;
  p.weight_position = 1.7;
  p.weight_velocity = 0.6;
  p.weight_angle = 300.0;
  p.weight_angular_velocity = 1.1;
  p.terminal_weight = 2.5;
  return CartPole(p);
}

Quadrotor unusual_quadrotor() {
  QuadrotorParameters p;
  p.mass = 1.4;
  p.time_constant = 0.3;
  p.gravity = 9.7;
  p.target = {3.0, -2.0, 1.5};
  p.weight_position = 300.0;
  p.weight_velocity = 120.0;
  p.weight_attitude = 13.0;
  p.weight_rate = 4.0;
  p.floor_penalty = 5e3;
  p.terminal_weight = 3.0;
  p.start = {0.5, -0.3, 0.05};  // near the floor: some samples cross z = 0
  return Quadrotor(p);
}

// The instruction sets the kernels are built for (optimized/src/dispatch.cpp). The tests above
// and below loop over the CPU's own; this suite has one test per built instruction set, so
// one the CPU lacks is reported as skipped, by name, instead of being left out silently.
const std::vector<std::string> kBuiltInstructionSets = {"avx512", "avx2", "sse2"};

TEST(OptimizedKernels, TheTestsKnowEveryInstructionSetOfThisCpu) {
  for (const std::string& name : optimized::available_instruction_sets())
    EXPECT_NE(std::find(kBuiltInstructionSets.begin(), kBuiltInstructionSets.end(), name),
              kBuiltInstructionSets.end())
        << name;
}

// Every implementation to check against the reference, on the parameter's instruction set.
class SameBitsAsTheReferenceOnInstructionSet : public ::testing::TestWithParam<std::string> {};

TEST_P(SameBitsAsTheReferenceOnInstructionSet, ShippedSystems) {
  const std::vector<std::string> here = optimized::available_instruction_sets();
  if (std::find(here.begin(), here.end(), GetParam()) == here.end())
    GTEST_SKIP() << "this CPU lacks " << GetParam() << ": no test in this file ran its kernels";
  const std::string isa = optimized::instruction_set();
  optimized::set_instruction_set(GetParam());
  ASSERT_EQ(optimized::instruction_set(), GetParam());
  const Implementation& reference = the_reference();
  const CartPole cartpole = unusual_cartpole();
  const Quadrotor quadrotor = unusual_quadrotor();
  const LinearSystem linear = general_linear_system();
  for (const Implementation* implementation : implementations_to_check())
    for (const auto& [system, dt] : std::vector<std::pair<const System*, double>>{
             {&cartpole, 0.02}, {&quadrotor, 0.01}, {&linear, 0.05}}) {
      SCOPED_TRACE(std::string(implementation->name) + ", " + system->name());
      SamplerSettings s = settings_for(*system, 37, 25, dt);
      s.jump_rate = 10.0;
      const reference::Sampler sampler = reference::make_sampler(*system, s);
      const Vector x = system->default_initial_state();
      const ControlSequence U = wavy_controls(*system, 25);
      EXPECT_TRUE(same_rollouts(implementation->sample_rollouts(*system, sampler, x, U, 5),
                                reference.sample_rollouts(*system, sampler, x, U, 5)));
      EXPECT_TRUE(same_iteration(
          implementation->optimize_control_sequence(*system, sampler, UpdateLaw::importance_sampling, 1.0, x, U, 5),
          reference.optimize_control_sequence(*system, sampler, UpdateLaw::importance_sampling, 1.0, x, U, 5)));
    }
  optimized::set_instruction_set(isa);
}

INSTANTIATE_TEST_SUITE_P(InstructionSets, SameBitsAsTheReferenceOnInstructionSet,
                         ::testing::ValuesIn(kBuiltInstructionSets),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

// --- Every implementation against the reference (Implementations/SameBitsAsTheReference.*/<name>)

// Every setting that changes the kernel's path, on every shipped system and two linear ones.
TEST_P(SameBitsAsTheReference, RolloutsAndUpdatesForEverySetting) {
  const CartPole cartpole = unusual_cartpole();
  const Quadrotor quadrotor = unusual_quadrotor();
  const LinearSystem linear = general_linear_system();
  const LinearSystem wide = wide_linear_system();
  const std::vector<std::pair<const System*, double>> systems = {
      {&cartpole, 0.02}, {&quadrotor, 0.01}, {&linear, 0.05}, {&wide, 0.05}};
  for (const auto& [system, dt] : systems) {
    for (int samples : {1, 7, 37}) {
      Case c{system->name() + " M " + std::to_string(samples), system, settings_for(*system, samples, 25, dt),
             system->default_initial_state(), wavy_controls(*system, 25)};
      expect_same_everything(implementation(), c);
    }
    Case base{system->name(), system, settings_for(*system, 23, 20, dt), system->default_initial_state(),
              wavy_controls(*system, 20)};
    {
      Case c = base;
      c.name += ", old controller (no jumps sampled)";
      c.settings.sample_jumps = false;
      expect_same_everything(implementation(), c);
    }
    {
      Case c = base;
      c.name += ", brownian importance noise, sde scaling, c = 1";
      c.settings.importance_noise = ImportanceNoise::brownian;
      c.settings.jump_scaling = JumpScaling::sde;
      c.settings.exploration = 1.0;
      expect_same_everything(implementation(), c);
    }
    {
      Case c = base;
      c.name += ", combined noise, dt scaling (a reading of issue 19), c = 2";
      c.settings.jump_scaling = JumpScaling::dt;
      c.settings.exploration = 2.0;
      expect_same_everything(implementation(), c);
    }
    {
      Case c = base;
      c.name += ", combined noise, sde scaling, c = 0.6, full covariances";
      c.settings.jump_scaling = JumpScaling::sde;
      c.settings.exploration = 0.6;
      c.settings.sigma_d = full_covariance(system->diffusion_dim(), 0.3);
      c.settings.sigma_j = full_covariance(system->jump_dim(), 1.5);
      expect_same_everything(implementation(), c);
    }
    {
      Case c = base;
      c.name += ", frequent jumps, singular sigma_j";
      c.settings.jump_rate = 30.0 * 0.01 / dt;  // ν Δt = 0.3
      c.settings.sigma_j = Matrix::Zero(system->jump_dim(), system->jump_dim());
      c.settings.sigma_j(0, 0) = 3.0;
      expect_same_everything(implementation(), c);
    }
    {
      Case c = base;
      c.name += ", cross term γ = 0.5 (errata E19), c = 1.3";
      c.settings.cross_term_coefficient = 0.5;
      c.settings.exploration = 1.3;
      expect_same_everything(implementation(), c);
    }
    {
      Case c = base;
      c.name += ", sampler's jump law not the world's: Eq. 12's γ^J γ^M (errata E20), full covariances";
      c.settings.jump_rate = 20.0 * 0.01 / dt;  // ν_s Δt = 0.2 against the world's 0.1
      c.settings.sigma_j = full_covariance(system->jump_dim(), 2.0);
      c.settings.world_jump_law = JumpLaw{10.0 * 0.01 / dt, full_covariance(system->jump_dim(), 1.0)};
      c.settings.cross_term_coefficient = 0.0;
      expect_same_everything(implementation(), c);
    }
    {
      Case c = base;
      c.name += ", sampler's jump rate only not the world's, brownian noise";
      c.settings.world_jump_law = JumpLaw{c.settings.jump_rate * 0.25, c.settings.sigma_j};
      c.settings.importance_noise = ImportanceNoise::brownian;
      expect_same_everything(implementation(), c);
    }
    {
      Case c = base;
      c.name += ", R8's adapted temperature: ESS held in 5-20 % of M (errata E21)";
      c.settings.ess_band = {0.05, 0.2};
      expect_same_everything(implementation(), c);
    }
  }
}

TEST_P(SameBitsAsTheReference, ManySamplesNotAMultipleOfTheLanes) {
  const CartPole cartpole;  // the program's defaults
  const Quadrotor quadrotor;
  expect_same_everything(implementation(), Case{"cartpole M 1001", &cartpole, settings_for(cartpole, 1001, 30, 0.02),
                                                cartpole.default_initial_state(), wavy_controls(cartpole, 30)});
  expect_same_everything(implementation(), Case{"quadrotor M 1001", &quadrotor, settings_for(quadrotor, 1001, 12, 0.01),
                                                quadrotor.default_initial_state(), wavy_controls(quadrotor, 12)});
}

// Rollouts that diverge: NaN costs and records from the step where the state stops being
// finite; every sample diverges, so both laws fail with the reference's error.
TEST_P(SameBitsAsTheReference, DivergingRollouts) {
  LinearSystemMatrices m;
  m.A = (Matrix(2, 2) << 400, 0, 0, 1).finished();  // x₁ grows ×9 per step of 0.02: overflows
  m.B = m.G = m.H = Matrix::Identity(2, 2);
  m.Q = m.Q_final = Matrix::Identity(2, 2);
  m.x0 = (Vector(2) << 1e-3, 1).finished();
  const LinearSystem system(m);
  SamplerSettings s = settings_for(system, 13, 400, 0.02);
  s.sigma_d = 1e3 * Matrix::Identity(2, 2);
  const reference::Sampler sampler = reference::make_sampler(system, s);
  const ControlSequence U = Matrix::Zero(2, 400);
  const Implementation& reference = the_reference();
  const auto expected = reference.sample_rollouts(system, sampler, m.x0, U, 3);
  ASSERT_TRUE(std::isnan(expected[0].state_cost));  // the case is what it claims
  for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient}) {
    const std::string expected_error =
        numerical_error_of([&] { reference.optimize_control_sequence(system, sampler, law, 1.0, m.x0, U, 3); });
    ASSERT_FALSE(expected_error.empty());
    for_every_kernel({1, 2}, [&] {
      EXPECT_TRUE(same_rollouts(implementation().sample_rollouts(system, sampler, m.x0, U, 3), expected));
      EXPECT_EQ(numerical_error_of([&] { implementation().optimize_control_sequence(system, sampler, law, 1.0, m.x0, U, 3); }),
                expected_error);
      const reference::IterationFunction iterate = implementation().iteration_with_workspace(system, sampler);
      EXPECT_EQ(numerical_error_of([&] { iterate(system, sampler, law, 1.0, m.x0, U, 3); }), expected_error);
    });
  }
}

// Some samples diverge (a huge jump sends the pole's rate to ~1e145, its square overflows a
// few steps later), the others do not: weights count the NaN costs, the update skips them.
TEST_P(SameBitsAsTheReference, PartlyDivergingRolloutsAndTheirUpdate) {
  const CartPole cartpole = unusual_cartpole();
  SamplerSettings s = settings_for(cartpole, 37, 20, 0.02);
  s.sigma_j = Matrix::Constant(1, 1, 1e290);
  s.jump_scaling = JumpScaling::sde;
  s.jump_rate = 2.5;
  const reference::Sampler sampler = reference::make_sampler(cartpole, s);
  const Vector x = cartpole.default_initial_state();
  const ControlSequence U = wavy_controls(cartpole, 20);
  const Implementation& reference = the_reference();
  const auto expected = reference.sample_rollouts(cartpole, sampler, x, U, 4);
  int nan_costs = 0;
  for (const auto& r : expected) nan_costs += std::isnan(r.importance_cost);
  ASSERT_GT(nan_costs, 0);  // the case is what it claims: some diverge,
  ASSERT_LT(nan_costs, 37);  // and some do not
  for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient}) {
    const IterationResult want = reference.optimize_control_sequence(cartpole, sampler, law, 0.6, x, U, 4);
    ASSERT_EQ(want.weights.diagnostics.nonfinite_costs + want.weights.diagnostics.infinite_costs, nan_costs);
    for_every_kernel({1, 2}, [&] {
      EXPECT_TRUE(same_rollouts(implementation().sample_rollouts(cartpole, sampler, x, U, 4), expected));
      const IterationResult got = implementation().optimize_control_sequence(cartpole, sampler, law, 0.6, x, U, 4);
      EXPECT_TRUE(same_iteration(got, want));
      EXPECT_TRUE(same_rollouts(got.samples, want.samples));
      const reference::IterationFunction iterate = implementation().iteration_with_workspace(cartpole, sampler);
      EXPECT_TRUE(same_iteration(iterate(cartpole, sampler, law, 0.6, x, U, 4), want));
    });
  }
}

// Closed-loop episodes (run_episode): both shipped systems and the linear system, both
// samplers (new: jump-aware, old: Gaussian-only), both laws; every field of the episode.
TEST_P(SameBitsAsTheReference, EpisodesAreBitIdentical) {
  const CartPole cartpole = unusual_cartpole();
  const Quadrotor quadrotor = unusual_quadrotor();
  const LinearSystem linear = general_linear_system();
  int episodes = 0;
  for (const auto& entry : std::vector<std::pair<const System*, double>>{
           {&cartpole, 0.02}, {&quadrotor, 0.01}, {&linear, 0.05}}) {
    // Not a structured binding: clang 14 (the TSan and fuzz stages) cannot capture one in a lambda.
    const System* const system = entry.first;
    const double dt = entry.second;
    MpcSettings s;
    s.sampler = settings_for(*system, 64, 30, dt);
    s.steps = 15;
    s.iterations_per_step = 2;
    s.step_size = {0.8, 0.6, 3.0};
    s.true_noise.sigma_d = s.sampler.sigma_d;
    s.true_noise.sigma_j = s.sampler.sigma_j;
    s.true_noise.jump_rate = s.sampler.jump_rate;
    s.true_noise.seed = 4;
    s.true_noise.trial = 2;
    for (Controller controller : {Controller::jump_aware, Controller::gaussian_only})
      for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient}) {
        s.controller = controller;
        s.law = law;
        SCOPED_TRACE(system->name() + (controller == Controller::jump_aware ? " new" : " old") +
                     (law == UpdateLaw::importance_sampling ? " is" : " sg"));
        const EpisodeResult expected = the_reference().run_episode(*system, s, {}, nullptr, {});
        ASSERT_FALSE(expected.aborted);
        for_every_kernel({1, 2, 5}, [&] {
          EXPECT_TRUE(same_episode(implementation().run_episode(*system, s, {}, nullptr, {}), expected));
        });
        ++episodes;
      }
  }
  EXPECT_EQ(episodes, 12);
}

// The settings of the matched-regime design (docs/reproduction/preregistration.md §1) as a run
// builds them, through the engine: w_x = 10 (cart_position_weight, built into the system by
// make_system(config), which the kernels read through CartPole::parameters() and lockstep
// through the System), Σ_J read as a standard deviation, every jump scaling, both samplers.
// Every implementation's episode is the reference's bit for bit, and w_x = 10 gives another
// episode than today's w_x (so the weight reaches the cost each implementation evaluates).
TEST_P(SameBitsAsTheReference, MatchedRegimeSettingsThroughTheEngine) {
  int episodes = 0;
  for (const char* scaling : {"algorithm1", "sde", "dt"})
    for (const char* controller : {"new", "old"}) {
      SCOPED_TRACE(std::string(scaling) + " " + controller);
      engine::Config c = engine::default_config("cartpole");
      c.samples = 45;
      c.horizon = 20;
      c.steps = 12;
      c.nu = 5.0;  // ν Δt = 0.1
      c.sigma_j = {{1.5}, {}};
      c.sigma_j_reading = "standard_deviation";
      c.jump_scaling = scaling;
      c.controller = controller;
      c.cart_position_weight = 10.0;
      c.initial_state = {0.8, 0.3, 3.0, -0.2};  // away from x = 0: w_x counts from the first step
      c.seed = 11;
      const auto system = engine::make_system(c);
      const MpcSettings s = engine::make_mpc_settings(c, *system, 1);
      const EpisodeResult expected = the_reference().run_episode(*system, s, {}, nullptr, {});
      ASSERT_FALSE(expected.aborted);
      for_every_kernel({1, 2}, [&] {
        EXPECT_TRUE(same_episode(implementation().run_episode(*system, s, {}, nullptr, {}), expected));
      });
      engine::Config today = c;
      today.cart_position_weight = std::numeric_limits<double>::quiet_NaN();  // the cart pole's own 1
      const auto plain = engine::make_system(today);
      const EpisodeResult other = implementation().run_episode(*plain, engine::make_mpc_settings(today, *plain, 1), {}, nullptr, {});
      EXPECT_FALSE(same_bits(other.controls, expected.controls));
      ++episodes;
    }
  EXPECT_EQ(episodes, 6);
}

// Generated settings: random sizes, rates, covariances, exploration, scalings and keys; the
// rollouts and one update of a generated law, every implementation against the reference.
RC_GTEST_PROP(SameBitsAsTheReferenceProperty, GeneratedSettingsOfEveryShippedSystem, ()) {
  const CartPole cartpole = unusual_cartpole();
  const Quadrotor quadrotor = unusual_quadrotor();
  const LinearSystem linear = general_linear_system();
  const int which = *rc::gen::inRange(0, 3);
  const System& system = which == 0   ? static_cast<const System&>(cartpole)
                         : which == 1 ? static_cast<const System&>(quadrotor)
                                      : static_cast<const System&>(linear);
  SamplerSettings s;
  s.samples = *rc::gen::inRange(1, 40);
  s.horizon = *rc::gen::inRange(1, 15);
  s.dt = *rc::gen::element(0.005, 0.01, 0.02, 0.05);
  s.lambda = *rc::gen::element(0.1, 1.0, 3.0, 50.0);
  s.exploration = *rc::gen::element(0.3, 1.0, 2.5);
  const double scale = *rc::gen::element(0.01, 0.5, 3.0);
  s.sigma_d = full_covariance(system.diffusion_dim(), scale);
  const double mark_scale = *rc::gen::element(0.0, 1.0, 10.0);
  s.sigma_j = full_covariance(system.jump_dim(), mark_scale);
  s.jump_rate = *rc::gen::element(0.0, 1.0, 10.0);
  s.jump_scaling = *rc::gen::element(JumpScaling::algorithm1, JumpScaling::sde, JumpScaling::dt);
  s.importance_noise = *rc::gen::element(ImportanceNoise::combined, ImportanceNoise::brownian);
  s.sample_jumps = *rc::gen::arbitrary<bool>();
  s.cross_term_coefficient = *rc::gen::element(1.0, 0.5, 0.0);
  if (*rc::gen::arbitrary<bool>()) {  // a world law the weights target (errata E20)
    const double world_scale = mark_scale == 0.0 ? 0.0 : *rc::gen::element(0.5, 3.0);  // a singular Σ_J only if both are
    s.world_jump_law = JumpLaw{*rc::gen::element(0.5, 2.0, 5.0), full_covariance(system.jump_dim(), world_scale)};
  }
  if (*rc::gen::arbitrary<bool>()) s.ess_band = {*rc::gen::element(0.01, 0.05), *rc::gen::element(0.2, 0.9)};  // R8
  s.seed = *rc::gen::arbitrary<std::uint64_t>();
  const std::uint64_t k = *rc::gen::arbitrary<std::uint64_t>();
  const UpdateLaw law = *rc::gen::element(UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient);
  const reference::Sampler sampler = reference::make_sampler(system, s);
  const ControlSequence U = wavy_controls(system, s.horizon);
  const Vector x = system.default_initial_state();
  const auto expected = the_reference().sample_rollouts(system, sampler, x, U, k);
  IterationResult expected_update;
  const std::string update_error = numerical_error_of(
      [&] { expected_update = the_reference().optimize_control_sequence(system, sampler, law, 0.8, x, U, k); });
  const std::string isa = optimized::instruction_set();
  for (const Implementation* implementation : implementations_to_check())
    for (const std::string& name : optimized::available_instruction_sets()) {
      optimized::set_instruction_set(name);
      RC_ASSERT(same_rollouts(implementation->sample_rollouts(system, sampler, x, U, k), expected));
      IterationResult got;
      RC_ASSERT(numerical_error_of([&] { got = implementation->optimize_control_sequence(system, sampler, law, 0.8, x, U, k); }) ==
                update_error);
      if (update_error.empty()) RC_ASSERT(same_iteration(got, expected_update));
    }
  optimized::set_instruction_set(isa);
}

// A user's model in the templated form, on batched kernels that mppi_jump_add_batched_model()
// compiled (batched_user_model.hpp): the reference runs the template on double, the kernels on
// lanes, bit for bit the same.
class CartPendulum final : public physics::TemplatedSystem<mppi_jump_test::CartPendulumModel>,
                           public optimized::BatchedSystem {
 public:
  std::string name() const override { return "cart pendulum"; }
  Vector default_initial_state() const override { return Vector{{0.4, -0.2, 0.5}}; }
  TaskOutcome evaluate_task(const Matrix&, double) const override { return {true, ""}; }
  optimized::BatchedKernels batched_kernels() const override { return cart_pendulum_batched_kernels(); }
  const void* batched_parameters() const override { return &parameters(); }
};

Case cart_pendulum_case(const CartPendulum& system) {
  Case base{"cart pendulum", &system, settings_for(system, 37, 30, 0.05), system.default_initial_state(),
            wavy_controls(system, 30)};
  base.settings.sigma_d = full_covariance(3, 0.8);
  base.settings.sigma_j = full_covariance(3, 3.0);
  base.settings.jump_rate = 3.0;
  return base;
}

// optimized/ runs it on its own batched kernels, and the case reaches the wall (the
// projection and the penalty's select both take effect).
TEST(OptimizedKernels, AUsersTemplatedModelRunsOnItsOwnBatchedKernels) {
  const CartPendulum system;
  ASSERT_TRUE(optimized::has_batched_kernel(system));
  const Case base = cart_pendulum_case(system);
  const reference::Sampler sampler = reference::make_sampler(system, base.settings);
  EXPECT_TRUE(optimized::Optimizer(system, sampler).batched());
  bool clamped = false;
  for (const SampleRollout& r : reference::sample_rollouts(system, sampler, base.x, base.controls, 5))
    clamped = clamped || r.states.row(2).maxCoeff() == system.parameters().wall;
  EXPECT_TRUE(clamped);
}

TEST_P(SameBitsAsTheReference, AUsersTemplatedModelOnItsOwnBatchedKernels) {
  const CartPendulum system;
  const Case base = cart_pendulum_case(system);
  expect_same_everything(implementation(), base);
  Case sde = base;
  sde.name += ", sde scaling, brownian importance noise";
  sde.settings.jump_scaling = JumpScaling::sde;
  sde.settings.importance_noise = ImportanceNoise::brownian;
  expect_same_everything(implementation(), sde);
}

TEST_P(SameBitsAsTheReference, SystemsWithoutABatchedKernelUseTheReferenceKernel) {
  // A user's own system: optimized/ runs the reference's per-sample kernel, in parallel; every
  // implementation gives the reference's numbers.
  class Pendulum final : public ControlChannelSystem {
   public:
    std::string name() const override { return "pendulum"; }
    Eigen::Index state_dim() const override { return 2; }
    Eigen::Index control_dim() const override { return 1; }
    Vector drift(const Vector& x) const override { return (Vector(2) << x[1], -std::sin(x[0]) - 0.1 * x[1]).finished(); }
    Matrix control_matrix(const Vector&) const override { return (Matrix(2, 1) << 0, 1).finished(); }
    double state_cost(const Vector& x) const override { return x.squaredNorm(); }
    double terminal_cost(const Vector&) const override { return 0; }
    Vector default_initial_state() const override { return (Vector(2) << 1, 0).finished(); }
    TaskOutcome evaluate_task(const Matrix&, double) const override { return {true, ""}; }
  } pendulum;
  EXPECT_FALSE(optimized::has_batched_kernel(pendulum));
  const SamplerSettings s = settings_for(pendulum, 19, 10, 0.05);
  const reference::Sampler sampler = reference::make_sampler(pendulum, s);
  const Vector x = pendulum.default_initial_state();
  const ControlSequence U = wavy_controls(pendulum, 10);
  for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient}) {
    const IterationResult expected = the_reference().optimize_control_sequence(pendulum, sampler, law, 1.0, x, U, 2);
    for_every_kernel({1, 3}, [&] {
      const IterationResult got = implementation().optimize_control_sequence(pendulum, sampler, law, 1.0, x, U, 2);
      EXPECT_TRUE(same_iteration(got, expected));
      EXPECT_TRUE(same_rollouts(got.samples, expected.samples));
      const reference::IterationFunction iterate = implementation().iteration_with_workspace(pendulum, sampler);
      EXPECT_TRUE(same_iteration(iterate(pendulum, sampler, law, 1.0, x, U, 2), expected));
    });
  }
}

TEST_P(SameBitsAsTheReference, FailuresInsideTheParallelRegionAreReported) {
  // A singular metric (a control no noise reaches): every implementation throws the
  // reference's error, it does not terminate or swallow it.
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
  const ControlSequence U = Matrix::Zero(1, 5);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
  const std::string expected =
      numerical_error_of([&] { the_reference().sample_rollouts(system, sampler, m.x0, U, 0); });
  EXPECT_FALSE(expected.empty());
  EXPECT_EQ(numerical_error_of([&] { implementation().sample_rollouts(system, sampler, m.x0, U, 0); }), expected);
  EXPECT_EQ(numerical_error_of([&] {
              implementation().optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0, m.x0, U, 0);
            }),
            numerical_error_of([&] {
              the_reference().optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0, m.x0, U, 0);
            }));
  omp_set_num_threads(threads);
}

// Issue 10's numerical trouble, handled alike by every implementation: extreme temperatures,
// exploration near 0, costs that overflow to +inf, every sample non-finite. Either all return
// the same finite, clamped controls with the same diagnostics, or all fail with the same error.
TEST_P(SameBitsAsTheReference, NumericalTroubleIsHandledAlike) {
  const CartPole cartpole = unusual_cartpole();
  struct Trouble {
    std::string name;
    std::function<void(SamplerSettings&)> apply;
  };
  const std::vector<Trouble> cases = {
      {"lambda 1e-300", [](SamplerSettings& s) { s.lambda = 1e-300; }},
      {"lambda 1e300", [](SamplerSettings& s) { s.lambda = 1e300; }},
      {"exploration 1e-12", [](SamplerSettings& s) { s.exploration = 1e-12; }},
      {"exploration 1e6", [](SamplerSettings& s) { s.exploration = 1e6; }},
      {"sigma_d 1e-9 (tiny noise, huge R = λ Σ_D⁻¹)", [](SamplerSettings& s) { s.sigma_d = Matrix::Constant(1, 1, 1e-9); }},
      {"jumps of 1e300 (costs overflow)", [](SamplerSettings& s) {
         s.sigma_j = Matrix::Constant(1, 1, 1e300);
         s.jump_scaling = JumpScaling::sde;
         s.jump_rate = 40.0;
       }},
  };
  for (const Trouble& t : cases) {
    SCOPED_TRACE(t.name);
    SamplerSettings s = settings_for(cartpole, 29, 15, 0.02);
    t.apply(s);
    const reference::Sampler sampler = reference::make_sampler(cartpole, s);
    const Vector x = cartpole.default_initial_state();
    const ControlSequence U = wavy_controls(cartpole, 15);
    for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient}) {
      IterationResult expected;
      const std::string expected_error = numerical_error_of(
          [&] { expected = the_reference().optimize_control_sequence(cartpole, sampler, law, 0.5, x, U, 6); });
      if (t.name.rfind("jumps", 0) == 0 && expected_error.empty())  // the case is what it claims
        EXPECT_GT(expected.weights.diagnostics.infinite_costs + expected.weights.diagnostics.nonfinite_costs, 0);
      if (expected_error.empty()) {
        EXPECT_TRUE(expected.controls.allFinite());
        EXPECT_LE(expected.controls.cwiseAbs().maxCoeff(), cartpole.parameters().force_limit);
      }
      for_every_kernel({1, 2}, [&] {
        IterationResult got;
        EXPECT_EQ(numerical_error_of(
                      [&] { got = implementation().optimize_control_sequence(cartpole, sampler, law, 0.5, x, U, 6); }),
                  expected_error);
        if (expected_error.empty()) EXPECT_TRUE(same_iteration(got, expected));
        const reference::IterationFunction iterate = implementation().iteration_with_workspace(cartpole, sampler);
        EXPECT_EQ(numerical_error_of([&] { got = iterate(cartpole, sampler, law, 0.5, x, U, 6); }), expected_error);
        if (expected_error.empty()) EXPECT_TRUE(same_iteration(got, expected));
      });
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Implementations, SameBitsAsTheReference, ::testing::ValuesIn(implementations_to_check()),
                         [](const ::testing::TestParamInfo<const Implementation*>& info) { return info.param->name; });

// Each implementation's episode (its own iteration wrapper around the shared loop) against the
// plain replay of Algorithm 1 driven by the same implementation's optimize_control_sequence: a
// second oracle beside EpisodesAreBitIdentical for the law, αᵏ and k the wrapper passes on
// (issue 9). Implementations/OwnEpisode.EqualsAPlainReplayOfAlgorithm1/<name>.
class OwnEpisode : public SameBitsAsTheReference {};

TEST_P(OwnEpisode, EqualsAPlainReplayOfAlgorithm1) {
  const CartPole cp;
  for (Controller controller : {Controller::jump_aware, Controller::gaussian_only})
    for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient}) {
      SCOPED_TRACE(std::string(controller == Controller::jump_aware ? "new" : "old") +
                   (law == UpdateLaw::importance_sampling ? " is" : " sg"));
      MpcSettings s;
      s.controller = controller;
      s.law = law;
      s.sampler.samples = 37;  // not a multiple of the lanes
      s.sampler.horizon = 12;
      s.sampler.dt = 0.02;
      s.sampler.lambda = 1.5;
      s.sampler.exploration = 1.4;
      s.sampler.sigma_d = Matrix::Constant(1, 1, 0.3);
      s.sampler.jump_rate = 8.0;
      s.sampler.sigma_j = Matrix::Constant(1, 1, 2.0);
      s.sampler.seed = 31;
      s.step_size = {0.7, 0.6, 3.0};
      s.iterations_per_step = 2;
      s.steps = 8;
      s.true_noise.sigma_d = Matrix::Constant(1, 1, 0.25);
      s.true_noise.sigma_j = Matrix::Constant(1, 1, 3.0);
      s.true_noise.jump_rate = 12.0;
      s.true_noise.seed = 4;
      s.true_noise.trial = 6;
      const EpisodeResult e = implementation().run_episode(cp, s, {}, nullptr, {});
      const test::PlainEpisode plain = test::plain_algorithm1(cp, s, implementation().optimize_control_sequence);
      EXPECT_EQ(e.states, plain.states);
      EXPECT_EQ(e.controls, plain.controls);
      EXPECT_EQ(e.effective_sample_sizes, plain.effective_sample_sizes);
      EXPECT_NEAR(e.running_cost, plain.running_cost, 1e-12 * plain.running_cost);
    }
}

INSTANTIATE_TEST_SUITE_P(Implementations, OwnEpisode, ::testing::ValuesIn(implementations_to_check()),
                         [](const ::testing::TestParamInfo<const Implementation*>& info) { return info.param->name; });
