// A system whose noise channels depend on the state (B(x) ≠ G, K = B⁺G and J = B⁺H vary with
// x: errata E5), run through the reference's rollout and update and checked per step against a
// plain recomputation written here from Eq. 2, 23, 24, 34-36 and E5/E6 — closed forms of the
// 2 x 2 inverses, no library call but the noise draws (whose law is tested elsewhere). Then
// optimized/ on the same system (its per-sample fallback) must give the same bits.
#include <gtest/gtest.h>

#include <cmath>

#include "mppi_jump/mpc.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/rollout.hpp"
#include "mppi_jump_test/state_dependent_oscillator.hpp"

using namespace mppi_jump;

namespace {

struct Plain {
  std::vector<double> x0, x1, du;
  double S = 0, S_tilde = 0;
};

// The closed form of one sample's rollout (Algorithm 1 with E5's per-sample map).
Plain plain_rollout(const reference::Sampler& sampler, const Vector& start, const ControlSequence& U,
                    std::uint64_t iteration, std::uint64_t sample) {
  const SamplerSettings& s = sampler.settings;
  const double dt = s.dt, sq = std::sqrt(dt), lam = s.lambda, c = s.exploration;
  const Matrix& D = s.sigma_d;  // Σ_D, 2 x 2
  const double det = D(0, 0) * D(1, 1) - D(0, 1) * D(1, 0);
  const double S00 = D(1, 1) / det, S01 = -D(0, 1) / det, S11 = D(0, 0) / det;  // Σ_D⁻¹
  Plain p;
  double x0 = start[0], x1 = start[1];
  for (int i = 0; i < s.horizon; ++i) {
    const StepNoise n = reference::draw_step_noise(sampler.noise, iteration, sample, static_cast<std::uint64_t>(i));
    const double u = U(0, i);
    const double b0 = 1.0 + 0.5 * std::sin(x0), b1 = 2.0 + std::cos(x1), low = 0.3;
    // B⁻¹ = [[1/b₀, 0], [−0.3/(b₀b₁), 1/b₁]]; K = B⁻¹G = (0, 1/b₁); J = B⁻¹H.
    const double k1 = 1.0 / b1;
    const double j0 = 0.4 / b0, j1 = -low * 0.4 / (b0 * b1) + 1.0 / b1;
    // η = ε + J ε_J (Algorithm 1's scaling: s/√Δt = 1, E6) when a jump occurs.
    const double e0 = n.diffusion[0] + (n.jump ? j0 * n.mark[0] : 0.0);
    const double e1 = n.diffusion[1] + (n.jump ? j1 * n.mark[0] : 0.0);
    // 𝒢 = KᵀΣ⁻¹K = k₁² S₁₁; ℬ = KᵀΣ⁻¹ = k₁ (S₁₀, S₁₁); 𝒢⁻¹ℬ = (S₁₀/(k₁S₁₁), 1/k₁).
    const double G = k1 * k1 * S11, B0 = k1 * S01, B1 = k1 * S11;
    p.du.push_back((B0 / G * e0 + B1 / G * e1) / sq);
    const double q = x0 * x0 + 0.5 * x1 * x1;
    const double etaSeta = e0 * (S00 * e0 + S01 * e1) + e1 * (S01 * e0 + S11 * e1);
    p.S += q * dt;
    p.S_tilde += (q + 0.5 * lam * G * u * u + lam * u * (B0 * e0 + B1 * e1) / sq +
                  0.5 * lam * (1.0 - 1.0 / c) * etaSeta / dt) * dt;
    p.x0.push_back(x0);
    p.x1.push_back(x1);
    // Eq. 2 by Euler–Maruyama: x + (f + G u)Δt + B(x) ε √Δt + H ε_J √Δt.
    const double nx0 = x0 + x1 * dt + b0 * n.diffusion[0] * sq + (n.jump ? 0.4 * n.mark[0] * sq : 0.0);
    const double nx1 = x1 + (-x0 - 0.2 * x1 + u) * dt + (low * n.diffusion[0] + b1 * n.diffusion[1]) * sq +
                       (n.jump ? n.mark[0] * sq : 0.0);
    x0 = nx0;
    x1 = nx1;
  }
  p.x0.push_back(x0);
  p.x1.push_back(x1);
  return p;
}

SamplerSettings settings() {
  SamplerSettings s;
  s.samples = 64;
  s.horizon = 25;
  s.dt = 0.05;
  s.lambda = 3.0;
  s.exploration = 1.5;
  s.sigma_d = Matrix{{0.5, 0.1}, {0.1, 0.3}};
  s.sigma_j = Matrix{{2.0}};
  s.jump_rate = 6.0;  // ν Δt = 0.3
  s.seed = 8675309;
  return s;
}

ControlSequence nominal(int N) {
  ControlSequence U(1, N);
  for (int i = 0; i < N; ++i) U(0, i) = 0.7 * std::sin(0.4 * i) - 0.2;
  return U;
}

TEST(StateDependentNoise, RolloutMatchesTheClosedFormPerStep) {
  const mppi_jump_test::StateDependentOscillator system;
  const reference::Sampler sampler = reference::make_sampler(system, settings());
  const Vector x = system.default_initial_state();
  const ControlSequence U = nominal(settings().horizon);
  double smallest_map = 1e300, largest_map = 0;
  int jumps = 0;
  for (std::uint64_t m = 0; m < 64; ++m) {
    const SampleRollout r = reference::sample_rollout(system, sampler, x, U, 3, m);
    const Plain p = plain_rollout(sampler, x, U, 3, m);
    for (int i = 0; i < settings().horizon; ++i) {
      ASSERT_NEAR(r.states(0, i + 1), p.x0[i + 1], 1e-12 * (1 + std::abs(p.x0[i + 1]))) << m << " " << i;
      ASSERT_NEAR(r.states(1, i + 1), p.x1[i + 1], 1e-12 * (1 + std::abs(p.x1[i + 1]))) << m << " " << i;
      ASSERT_NEAR(r.perturbation(0, i), p.du[i], 1e-12 * (1 + std::abs(p.du[i]))) << m << " " << i;
      jumps += r.jumps[i];
      const double map = 2.0 + std::cos(p.x1[i]);  // the second component of 𝒢⁻¹ℬ = b₁(x)
      smallest_map = std::min(smallest_map, map);
      largest_map = std::max(largest_map, map);
    }
    EXPECT_NEAR(r.state_cost, p.S, 1e-12 * (1 + std::abs(p.S)));
    EXPECT_NEAR(r.importance_cost, p.S_tilde, 1e-12 * (1 + std::abs(p.S_tilde)));
  }
  // The test means something only if the map really varied and jumps occurred.
  EXPECT_GT(largest_map - smallest_map, 0.1);
  EXPECT_GT(jumps, 100);
}

TEST(StateDependentNoise, UpdateIsTheWeightedMeanOfThePerSampleMap) {
  const mppi_jump_test::StateDependentOscillator system;
  const reference::Sampler sampler = reference::make_sampler(system, settings());
  const Vector x = system.default_initial_state();
  const ControlSequence U = nominal(settings().horizon);
  const IterationResult r =
      reference::optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0, x, U, 5);
  std::vector<Plain> plain;
  double min_cost = 1e300;
  for (std::uint64_t m = 0; m < 64; ++m) {
    plain.push_back(plain_rollout(sampler, x, U, 5, m));
    min_cost = std::min(min_cost, plain.back().S_tilde);
  }
  double total = 0;
  std::vector<double> w;
  for (const Plain& p : plain) total += w.emplace_back(std::exp(-(p.S_tilde - min_cost) / settings().lambda));
  for (int i = 0; i < settings().horizon; ++i) {
    double du = 0;
    for (std::size_t m = 0; m < plain.size(); ++m) du += w[m] / total * plain[m].du[i];
    EXPECT_NEAR(r.controls(0, i), U(0, i) + du, 1e-11) << i;  // Eq. 36 with E5 (no limits here)
  }
  // And optimized/ (its per-sample path for a user's system) gives the same bits.
  const IterationResult o =
      optimized::optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0, x, U, 5);
  EXPECT_EQ(o.controls, r.controls);
  EXPECT_EQ(o.weights.weights, r.weights.weights);
}

TEST(StateDependentNoise, ClosedLoopThroughBothImplementations) {
  const mppi_jump_test::StateDependentOscillator system;
  MpcSettings s;
  s.sampler = settings();
  s.sampler.samples = 32;
  s.steps = 15;
  s.iterations_per_step = 2;
  s.true_noise = {s.sampler.sigma_d, 4.0, s.sampler.sigma_j, JumpScaling::algorithm1, 99, 2};
  const EpisodeResult a = reference::run_episode(system, s), b = optimized::run_episode(system, s);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.controls, b.controls);
  EXPECT_EQ(a.running_cost, b.running_cost);
  EXPECT_EQ(a.effective_sample_sizes, b.effective_sample_sizes);
  EXPECT_FALSE(a.aborted);
}

}  // namespace
