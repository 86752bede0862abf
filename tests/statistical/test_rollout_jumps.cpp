// The rollout's jump statistics seen through the dynamics (issue 3, part 1): over many sampled
// trajectories of a control-channel linear system with B = H = G and f = 0, the state
// increments, mapped back to noise coordinates, split into a Gaussian part and a jump part with
// the right rate and covariances.
//
// y_j = G⁻¹(x_{j+1} − x_j − G u_j Δt)/√Δt is computed from the states alone. Under the model,
// y_j = ε_j + I_j ε_J,j s/√Δt with ε ~ N(0, cΣ_D), ε_J ~ N(0, Σ_J), I_j ~ Bernoulli(νΔt)
// (s = √Δt for Algorithm 1, 1 for Eq. 2): conditionally on the reported flags, the increments
// are independent N(0, cΣ_D) (no jump) or N(0, cΣ_D + s²Σ_J/Δt) (jump), and marginally (without
// the flags) a two-component Gaussian mixture.
#include <gtest/gtest.h>

#include <cmath>

#include <boost/math/distributions/normal.hpp>

#include "mppi_jump_test/fixtures.hpp"
#include "mppi_jump_test/statistical_test.hpp"

using namespace mppi_jump;
using namespace mppi_jump::test;

namespace {

constexpr int kChecks = 9;

struct RolloutScenario {
  JumpScaling scaling;
  int samples = 1500;
  int horizon = 100;
  double dt = 0.01;
  double nu = 10.0;  // ν Δt = 0.1
  double exploration = 1.5;
};

Matrix gain() {
  Matrix g(2, 2);
  g << 1.0, 0.5, -0.3, 2.0;
  return g;
}

LinearSystem rollout_system() {
  Vector x0(2);
  x0 << 0.3, -0.2;
  return control_channel_system(Matrix::Zero(2, 2), gain(), Matrix::Zero(2, 2), Matrix::Zero(2, 2), x0);
}

reference::Sampler rollout_sampler(const LinearSystem& system, const RolloutScenario& s, std::uint64_t seed) {
  SamplerSettings settings;
  settings.samples = s.samples;
  settings.horizon = s.horizon;
  settings.dt = s.dt;
  settings.exploration = s.exploration;
  settings.sigma_d = sigma_d_of_dim(2);
  settings.sigma_j = sigma_j_of_dim(2);
  settings.jump_rate = s.nu;
  settings.jump_scaling = s.scaling;
  settings.seed = seed;
  return reference::make_sampler(system, settings);
}

void check_rollouts(const RolloutScenario& s, const LinearSystem& system, const reference::Sampler& sampler,
                    Checks& checks) {
  const double p = s.nu * s.dt;
  const double scale = jump_scale(s.scaling, s.dt) / std::sqrt(s.dt);
  const Matrix cov0 = s.exploration * sigma_d_of_dim(2);
  const Matrix cov1 = cov0 + scale * scale * sigma_j_of_dim(2);
  ControlSequence U(2, s.horizon);
  for (int j = 0; j < s.horizon; ++j) U.col(j) << 0.7 * std::cos(0.1 * j), -1.2;
  const Eigen::PartialPivLU<Matrix> g_lu(gain());

  std::vector<Vector> gaussian_part, jump_part;
  std::vector<double> first_component;
  long long jumps = 0, steps = 0;
  double max_record_error = 0;
  bool marks_zero = true;
  for (int m = 0; m < s.samples; ++m) {
    const SampleRollout r = reference::sample_rollout(system, sampler, system.default_initial_state(), U, 3, m);
    for (int j = 0; j < s.horizon; ++j, ++steps) {
      const Vector delta = r.states.col(j + 1) - r.states.col(j) - gain() * U.col(j) * s.dt;
      const Vector y = g_lu.solve(delta) / std::sqrt(s.dt);
      max_record_error = std::max(max_record_error, (y - r.noise.col(j)).cwiseAbs().maxCoeff() /
                                                        (1.0 + y.cwiseAbs().maxCoeff()));
      first_component.push_back(y[0]);
      if (r.jumps[static_cast<std::size_t>(j)]) {
        ++jumps;
        jump_part.push_back(y);
      } else {
        gaussian_part.push_back(y);
        marks_zero = marks_zero && r.marks.col(j).isZero(0.0);
      }
    }
  }
  auto to_matrix = [](const std::vector<Vector>& v) {
    Matrix x(2, static_cast<Eigen::Index>(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) x.col(static_cast<Eigen::Index>(i)) = v[i];
    return x;
  };
  const Matrix g0 = to_matrix(gaussian_part), g1 = to_matrix(jump_part);
  checks.require("recorded noise is the increment", max_record_error < 1e-9,
                 "max relative error " + std::to_string(max_record_error));
  checks.require("no mark without a jump", marks_zero);
  checks.check("jump rate", binomial_test(jumps, steps, p));
  checks.check("gaussian part: mean", gaussian_mean_test(g0, cov0));
  checks.check("gaussian part: scale", gaussian_scale_test(g0, cov0));
  checks.check("gaussian part: covariance", gaussian_covariance_test(g0, cov0));
  checks.check("jump part: mean", gaussian_mean_test(g1, cov1));
  checks.check("jump part: scale", gaussian_scale_test(g1, cov1));
  checks.check("jump part: covariance", gaussian_covariance_test(g1, cov1));
  checks.check("jump part: Mahalanobis KS", mahalanobis_ks_test(g1, cov1));
  // Without the flags: the first component against the mixture (1 − p) N(0, σ₀²) + p N(0, σ₁²).
  const boost::math::normal n0(0.0, std::sqrt(cov0(0, 0))), n1(0.0, std::sqrt(cov1(0, 0)));
  TestResult mixture = ks_test(first_component, [&](double v) {
    return (1.0 - p) * boost::math::cdf(n0, v) + p * boost::math::cdf(n1, v);
  });
  mixture.detail = "increments against the Gaussian mixture: " + mixture.detail;
  checks.check("increments: mixture KS", mixture);
}

void run(const char* name, const RolloutScenario& s, std::uint64_t fixed_seed) {
  const LinearSystem system = rollout_system();
  run_statistical_test(std::string("RolloutJumps.") + name, StatisticalBudget{kCheckAlpha, kChecks, 0},
                       fixed_seed, [&](std::uint64_t seed, Checks& checks) {
                         check_rollouts(s, system, rollout_sampler(system, s, seed), checks);
                       });
}

void planted(const std::string& name, const RolloutScenario& s, std::uint64_t fixed_seed,
             const std::vector<std::string>& must_reject, const std::function<void(NoiseSource&)>& perturb) {
  const LinearSystem system = rollout_system();
  run_power_test("RolloutJumpsPlanted." + name, kCheckAlpha, fixed_seed, must_reject,
                 [&](std::uint64_t seed, Checks& checks) {
                   reference::Sampler sampler = rollout_sampler(system, s, seed);
                   perturb(sampler.noise);
                   check_rollouts(s, system, sampler, checks);
                 });
}

}  // namespace

TEST(RolloutJumps, Algorithm1Scaling) { run("Algorithm1Scaling", {JumpScaling::algorithm1}, 3001); }
TEST(RolloutJumps, SdeScaling) { run("SdeScaling", {JumpScaling::sde}, 3002); }

TEST(RolloutJumpsPlanted, RateTenPercentHigh) {
  planted("RateTenPercentHigh", {JumpScaling::sde}, 3101, {"jump rate"},
          [](NoiseSource& n) { n.jump_probability *= 1.1; });
}
TEST(RolloutJumpsPlanted, MarkVarianceTenPercentHigh) {
  planted("MarkVarianceTenPercentHigh", {JumpScaling::sde}, 3102, {"jump part: scale"},
          [](NoiseSource& n) { n.mark_cholesky *= std::sqrt(1.1); });
}
TEST(RolloutJumpsPlanted, DiffusionVarianceTenPercentHigh) {
  planted("DiffusionVarianceTenPercentHigh", {JumpScaling::algorithm1}, 3103, {"gaussian part: scale"},
          [](NoiseSource& n) { n.diffusion_cholesky *= std::sqrt(1.1); });
}
