// Two readings of the weights that the multiverse of issue 19 varies (docs/errata.md E19, E20):
// a coefficient γ on q̃'s cross term, and a sampler whose zero-one jump law is not the world's,
// with Eq. (12)'s γ^J, γ^M in S̃. Oracles: hand arithmetic in exactly representable numbers,
// Boost.Math's normal density, a 2x2 Gaussian density written out, and the old controller.
#include <gtest/gtest.h>

#include <boost/math/distributions/normal.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <optional>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/rollout.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump_test/bits.hpp"

using namespace mppi_jump;
using mppi_jump::test::field_of;
using mppi_jump::test::same_bits;

namespace {

reference::ImportanceMetric scalar_metric(double metric, double noise_metric) {
  reference::ImportanceMetric g;
  g.metric = Matrix::Constant(1, 1, metric);
  g.noise_metric = Matrix::Constant(1, 1, noise_metric);
  g.map = Matrix::Constant(1, 1, noise_metric / metric);
  return g;
}

double step_cost(double gamma) {
  // q = 1, λ = 2, 𝒢 = ℬ = 2, u = 3, η = ½, Δt = ¼ (√Δt = ½), c = 1: ½λu𝒢u = 18, λuℬη/√Δt = 12.
  reference::ImportanceParameters p{2.0, 1.0, 0.25, gamma};
  return reference::importance_sampled_step_cost(1.0, Vector::Constant(1, 3.0), Vector::Constant(1, 0.5),
                                                 scalar_metric(2.0, 2.0), Matrix::Constant(1, 1, 2.0), p);
}

// A short cart-pole episode's settings through the settings layer, the world jumping at ν.
engine::Config short_cartpole(int samples, int steps, int horizon, double nu) {
  engine::Config c = engine::default_config("cartpole");
  c.samples = samples;
  c.steps = steps;
  c.horizon = horizon;
  c.nu = nu;
  return c;
}

SamplerSettings cartpole_sampler() {
  SamplerSettings s;
  s.samples = 40;
  s.horizon = 25;
  s.dt = 0.02;
  s.lambda = 2.0;
  s.sigma_d = Matrix::Constant(1, 1, 0.1);
  s.sigma_j = Matrix::Constant(1, 1, 4.0);
  s.jump_rate = 4.0;
  s.seed = 77;
  return s;
}

}  // namespace

// --- γ on the cross term (errata E19) -----------------------------------------------------------

TEST(CrossTerm, ScalesOnlyTheCrossTerm) {
  EXPECT_EQ(step_cost(1.0), 1.0 + 18.0 + 12.0);
  EXPECT_EQ(step_cost(0.5), 1.0 + 18.0 + 6.0);
  EXPECT_EQ(step_cost(0.0), 1.0 + 18.0);
}

TEST(CrossTerm, OneKeepsEquation35BitForBit) {
  // γ = 1 must give Eq. (35)'s expression λ uᵀℬη/√Δt as it was written before γ existed.
  const Matrix B = (Matrix(2, 2) << 0.7, -0.3, 0.2, 1.9).finished();
  const Matrix G = (Matrix(2, 2) << 1.3, 0.1, 0.1, 0.8).finished();
  reference::ImportanceMetric g{G, B, G.llt().solve(B)};
  const Vector u = (Vector(2) << 0.37, -1.21).finished(), eta = (Vector(2) << -0.113, 2.9).finished();
  const Matrix sinv = (Matrix(2, 2) << 2.0, 0.4, 0.4, 1.1).finished();
  for (double lambda : {0.3, 1.0, 7.7}) {
    const reference::ImportanceParameters p{lambda, 1.7, 0.013, 1.0};
    const double expected = 1.25 + 0.5 * lambda * u.dot(G * u) + lambda * u.dot(B * eta) / std::sqrt(0.013) +
                            0.5 * lambda * (1.0 - 1.0 / 1.7) * eta.dot(sinv * eta) / 0.013;
    EXPECT_EQ(reference::importance_sampled_step_cost(1.25, u, eta, g, sinv, p), expected);
  }
}

TEST(CrossTerm, OutsideZeroToOneIsRejectedNamingTheField) {
  const CartPole system;
  for (double bad : {-0.1, 1.5, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    SamplerSettings s = cartpole_sampler();
    s.cross_term_coefficient = bad;
    EXPECT_EQ(field_of([&] { (void)reference::make_sampler(system, s); }), "cross_term") << bad;
  }
  engine::Config c = engine::default_config("cartpole");
  c.cross_term = 2.0;
  EXPECT_EQ(field_of([&] { (void)engine::make_mpc_settings(c, system); }), "cross_term");
}

TEST(CrossTerm, ZeroLeavesTheStateAndControlCostsOnly) {
  // γ = 0, c = 1: S̃ − S = Σ_j ½ λ u_jᵀ𝒢u_j Δt, whatever the noise (R7's weights).
  const CartPole system;
  SamplerSettings s = cartpole_sampler();
  s.cross_term_coefficient = 0.0;
  const reference::Sampler sampler = reference::make_sampler(system, s);
  ControlSequence U(1, s.horizon);
  for (int j = 0; j < s.horizon; ++j) U(0, j) = std::sin(0.3 * j) * 5.0;
  const auto metric = reference::importance_metric(system.noise_channels(system.default_initial_state()).control,
                                                   sampler.sigma_d_inverse);
  double control_cost = 0;
  for (int j = 0; j < s.horizon; ++j)
    control_cost += 0.5 * s.lambda * U(0, j) * metric.metric(0, 0) * U(0, j) * s.dt;
  for (const SampleRollout& r : reference::sample_rollouts(system, sampler, system.default_initial_state(), U, 3))
    EXPECT_NEAR(r.importance_cost - r.state_cost, control_cost, 1e-9 * (1.0 + std::abs(r.state_cost)));
}

// --- the sampler's own jump law (errata E20) ----------------------------------------------------

TEST(JumpLikelihoodRatio, IsTheLogRatioOfTheTwoZeroOneLawsAtAJump) {
  // Oracle: Boost.Math's normal density. One step of Δt; per jumping step
  // log[p_w φ_w(e) / (p_s φ_s(e))] − log[(1 − p_w)/(1 − p_s)] (the quiet steps' factor dropped).
  const double dt = 0.02;
  for (const auto& [nu_w, var_w, rate_factor, mark_factor] :
       std::vector<std::array<double, 4>>{{5.0, 4.0, 0.5, 1.0}, {5.0, 4.0, 1.0, 0.5}, {2.0, 9.0, 3.0, 2.0}}) {
    const JumpLaw world{nu_w, Matrix::Constant(1, 1, var_w)};
    const JumpLaw sampler{rate_factor * nu_w, Matrix::Constant(1, 1, mark_factor * var_w)};
    const auto ratio = reference::jump_likelihood_ratio(sampler, world, dt);
    ASSERT_TRUE(ratio.active);
    const double p_w = nu_w * dt, p_s = sampler.jump_rate * dt;
    const boost::math::normal law_w(0.0, std::sqrt(var_w)), law_s(0.0, std::sqrt(sampler.sigma_j(0, 0)));
    for (double e : {0.0, 0.7, -2.5, 6.0}) {
      const double expected = std::log(p_w * boost::math::pdf(law_w, e) / (p_s * boost::math::pdf(law_s, e))) -
                              std::log((1 - p_w) / (1 - p_s));
      const double lambda = 1.7;
      EXPECT_NEAR(reference::jump_likelihood_cost(ratio, Vector::Constant(1, e), lambda), -lambda * expected, 1e-12)
          << nu_w << " " << var_w << " " << rate_factor << " " << mark_factor << " e = " << e;
    }
  }
}

TEST(JumpLikelihoodRatio, IsTheTwoDimensionalGaussianRatioWrittenOut) {
  // A full 2x2 covariance: det and inverse in closed form, not by Cholesky.
  const Matrix sw = (Matrix(2, 2) << 2.0, 0.6, 0.6, 1.0).finished();
  const Matrix ss = (Matrix(2, 2) << 3.0, -0.4, -0.4, 2.5).finished();
  auto log_density = [](const Matrix& S, double a, double b) {
    const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
    const double quad = (S(1, 1) * a * a - 2 * S(0, 1) * a * b + S(0, 0) * b * b) / det;
    return -0.5 * quad - 0.5 * std::log(4 * M_PI * M_PI * det);
  };
  const double dt = 0.01, p_w = 0.03, p_s = 0.05;
  const auto ratio = reference::jump_likelihood_ratio({p_s / dt, ss}, {p_w / dt, sw}, dt);
  ASSERT_TRUE(ratio.active);
  for (const auto& [a, b] : std::vector<std::pair<double, double>>{{0.0, 0.0}, {1.0, -2.0}, {-3.5, 0.25}}) {
    const double expected = std::log(p_w / p_s) + log_density(sw, a, b) - log_density(ss, a, b) -
                            std::log((1 - p_w) / (1 - p_s));
    EXPECT_NEAR(reference::jump_likelihood_cost(ratio, (Vector(2) << a, b).finished(), 1.0), -expected, 1e-12);
  }
}

TEST(JumpLikelihoodRatio, InactiveWhenTheLawsAgreeOrTheSamplerNeverJumps) {
  const Matrix s = Matrix::Constant(1, 1, 4.0);
  EXPECT_FALSE(reference::jump_likelihood_ratio({5.0, s}, {5.0, s}, 0.02).active);
  EXPECT_FALSE(reference::jump_likelihood_ratio({0.0, 2.0 * s}, {5.0, s}, 0.02).active);
  // The rate alone differs: no mark term (D = 0, no log-determinant).
  const auto rate_only = reference::jump_likelihood_ratio({2.5, s}, {5.0, s}, 0.02);
  EXPECT_TRUE(rate_only.active);
  EXPECT_TRUE(rate_only.mark_precision_difference.isZero(0.0));
  EXPECT_EQ(rate_only.log_ratio_constant, std::log(0.1 / 0.05) - std::log(0.9 / 0.95));
}

TEST(JumpLikelihoodRatio, RejectsWhatHasNoRatio) {
  const Matrix s = Matrix::Constant(1, 1, 4.0);
  EXPECT_EQ(field_of([&] { (void)reference::jump_likelihood_ratio({5.0, s}, {0.0, s}, 0.02); }), "sampler_nu_factor");
  const Matrix singular = Matrix::Zero(1, 1);
  EXPECT_EQ(field_of([&] { (void)reference::jump_likelihood_ratio({5.0, s}, {5.0, singular}, 0.02); }),
            "sampler_sigma_j_factor");
}

TEST(SamplerJumpLaw, ARolloutCarriesTheRatioAtEachJumpAndNowhereElse) {
  // Same sampler law and seed, with and without the world's law: the same noise and S; S̃
  // differs by the jump terms at the jumping steps.
  const CartPole system;
  SamplerSettings s = cartpole_sampler();
  s.jump_rate = 10.0;
  SamplerSettings with_world = s;
  with_world.world_jump_law = JumpLaw{5.0, Matrix::Constant(1, 1, 2.0)};
  const reference::Sampler plain = reference::make_sampler(system, s);
  const reference::Sampler corrected = reference::make_sampler(system, with_world);
  ASSERT_TRUE(corrected.jump_ratio.active);
  const ControlSequence U = ControlSequence::Constant(1, s.horizon, 1.5);
  const auto a = reference::sample_rollouts(system, plain, system.default_initial_state(), U, 9);
  const auto b = reference::sample_rollouts(system, corrected, system.default_initial_state(), U, 9);
  int jumps = 0;
  for (std::size_t m = 0; m < a.size(); ++m) {
    EXPECT_TRUE(same_bits(a[m].states, b[m].states));
    EXPECT_EQ(a[m].state_cost, b[m].state_cost);
    double expected = 0;
    for (int j = 0; j < s.horizon; ++j)
      if (b[m].jumps[j]) {
        ++jumps;
        expected += reference::jump_likelihood_cost(corrected.jump_ratio, b[m].marks.col(j), s.lambda);
      }
    EXPECT_NEAR(b[m].importance_cost - a[m].importance_cost, expected, 1e-9 * (1.0 + std::abs(a[m].importance_cost)));
  }
  EXPECT_GT(jumps, 10);
}

TEST(SamplerJumpLaw, WithNoSampledJumpsTheNewControllerIsTheOldBitForBit) {
  // Pre-registered check of R5 (docs/reproduction/preregistration.md §2): sampler ν = 0 makes
  // new equal old, for both laws and every implementation, through the settings layer.
  const CartPole system;
  engine::Config c = short_cartpole(48, 12, 20, 5.0);
  c.sampler_nu_factor = 0.0;
  c.sampler_sigma_j_factor = 0.5;
  for (const std::string law : {"is", "sg"}) {
    c.law = law;
    c.controller = "new";
    const MpcSettings new_settings = engine::make_mpc_settings(c, system, 2);
    c.controller = "old";
    const MpcSettings old_settings = engine::make_mpc_settings(c, system, 2);
    for (const engine::Implementation& impl : engine::implementations()) {
      const EpisodeResult n = impl.run_episode(system, new_settings, {}, nullptr, {});
      const EpisodeResult o = impl.run_episode(system, old_settings, {}, nullptr, {});
      EXPECT_TRUE(same_bits(n.states, o.states)) << law << " " << impl.name;
      EXPECT_TRUE(same_bits(n.controls, o.controls)) << law << " " << impl.name;
      EXPECT_EQ(n.running_cost, o.running_cost) << law << " " << impl.name;
      EXPECT_EQ(n.effective_sample_sizes, o.effective_sample_sizes) << law << " " << impl.name;
      EXPECT_GT(std::count(n.true_jumps.begin(), n.true_jumps.end(), 1), 0) << "the world must jump";
    }
  }
}

TEST(SamplerJumpLaw, TheWorldKeepsItsOwnLaw) {
  // The factors change the sampler only: the true system's ν and Σ_J are the configured ones.
  const CartPole system;
  engine::Config c = engine::default_config("cartpole");
  c.nu = 5.0;
  c.sampler_nu_factor = 0.5;
  c.sampler_sigma_j_factor = 2.0;
  const MpcSettings s = engine::make_mpc_settings(c, system);
  const Matrix sigma_j = c.sigma_j.resolve("sigma_j", system.jump_dim());
  EXPECT_EQ(s.true_noise.jump_rate, 5.0);
  EXPECT_TRUE(same_bits(s.true_noise.sigma_j, sigma_j));
  EXPECT_EQ(s.sampler.jump_rate, 2.5);
  EXPECT_TRUE(same_bits(s.sampler.sigma_j, 2.0 * sigma_j));
  ASSERT_TRUE(s.sampler.world_jump_law.has_value());
  EXPECT_EQ(s.sampler.world_jump_law->jump_rate, 5.0);
  // Defaults: no world law, so nothing changes (the golden traces check the bits).
  const MpcSettings d = engine::make_mpc_settings(engine::default_config("cartpole"), system);
  EXPECT_FALSE(d.sampler.world_jump_law.has_value());
}

TEST(SamplerJumpLaw, BadFactorsAreRejectedNamingTheField) {
  const CartPole system;
  auto field = [&](double nu_factor, double sigma_factor) {
    engine::Config c = engine::default_config("cartpole");
    c.nu = 5.0;
    c.sampler_nu_factor = nu_factor;
    c.sampler_sigma_j_factor = sigma_factor;
    return field_of([&] { (void)engine::make_mpc_settings(c, system); });
  };
  EXPECT_EQ(field(-0.5, 1.0), "sampler_nu_factor");
  EXPECT_EQ(field(std::numeric_limits<double>::quiet_NaN(), 1.0), "sampler_nu_factor");
  EXPECT_EQ(field(10.0, 1.0), "sampler_nu_factor");  // 10 · 5 · 0.02 = 1: not a probability
  EXPECT_EQ(field(1.0, 0.0), "sampler_sigma_j_factor");
  EXPECT_EQ(field(1.0, -1.0), "sampler_sigma_j_factor");
  EXPECT_EQ(field(1.0, std::numeric_limits<double>::infinity()), "sampler_sigma_j_factor");
  EXPECT_EQ(field(1.0, 1.0), "(no error)");
}

// --- R8: the temperature adapted to hold the ESS in a band (errata E21) -------------------------

namespace {

// Costs of M samples spread over `spread` (a deterministic, uneven pattern).
Vector spread_costs(int M, double spread) {
  Vector c(M);
  for (int m = 0; m < M; ++m) c[m] = spread * std::pow(std::sin(0.7 * m + 0.3) + 1.0, 2.0) + 0.01 * (m % 7);
  return c;
}

}  // namespace

TEST(AdaptedTemperature, KeepsLambdaAndItsWeightsWhenTheEssIsInTheBand) {
  const Vector costs = spread_costs(1000, 1.0);
  const Weights fixed = reference::importance_weights(costs, 2.0);
  const double share = fixed.diagnostics.effective_sample_size / 1000.0;
  ASSERT_GT(share, 0.05);
  ASSERT_LT(share, 0.9);
  Weights adapted;
  EXPECT_EQ(reference::adapted_temperature(costs, 2.0, {0.5 * share, std::min(1.0, 2.0 * share)}, adapted), 2.0);
  EXPECT_TRUE(same_bits(adapted.weights, fixed.weights));
  EXPECT_EQ(adapted.diagnostics.temperature, 2.0);
}

TEST(AdaptedTemperature, BringsTheEssIntoTheBandFromBelowAndFromAbove) {
  // Spreads from 1e-6 (λ = 2 gives ESS ≈ M: above the band) to 1e12 (ESS ≈ 1: below it).
  const EssBand band{0.05, 0.2};
  int from_below = 0, from_above = 0;
  for (double spread : {1e-6, 1e-3, 0.1, 1.0, 30.0, 1e3, 1e6, 1e9, 1e12}) {
    const Vector costs = spread_costs(1000, spread);
    const double before = reference::importance_weights(costs, 2.0).diagnostics.effective_sample_size;
    Weights w;
    const double t = reference::adapted_temperature(costs, 2.0, band, w);
    const double ess = w.diagnostics.effective_sample_size;
    EXPECT_GE(ess, 50.0) << spread;
    EXPECT_LE(ess, 200.0) << spread;
    EXPECT_EQ(w.diagnostics.temperature, t) << spread;
    // The weights returned are Eq. (37)'s at the returned temperature, bit for bit.
    EXPECT_TRUE(same_bits(w.weights, reference::importance_weights(costs, t).weights)) << spread;
    if (before < 50.0) from_below += t > 2.0;
    if (before > 200.0) from_above += t < 2.0;
  }
  EXPECT_GE(from_below, 2);  // both directions exercised
  EXPECT_GE(from_above, 2);
}

TEST(AdaptedTemperature, TheEssGrowsWithTheTemperature) {
  // The premise of the bisection (the Rényi-2 entropy of a Gibbs law grows with its temperature).
  const Vector costs = spread_costs(500, 3.0);
  double last = 0;
  for (double l = 1e-4; l < 1e4; l *= 1.3) {
    const double ess = reference::importance_weights(costs, l).diagnostics.effective_sample_size;
    EXPECT_GE(ess, last * (1 - 1e-12)) << l;
    last = ess;
  }
  EXPECT_GT(last, 490.0);
}

TEST(AdaptedTemperature, AnUnreachableBandEndsAtTheLastTemperatureTried) {
  // Equal costs: the weights are uniform at every λ (ESS = M > 0.2 M): 64 halvings, uniform weights.
  const Vector equal = Vector::Constant(100, 3.0);
  Weights w;
  EXPECT_EQ(reference::adapted_temperature(equal, 2.0, {0.05, 0.2}, w), std::ldexp(2.0, -64));
  EXPECT_DOUBLE_EQ(w.diagnostics.effective_sample_size, 100.0);
  // 90 NaN costs of 100: at most 10 samples carry weight, below 0.5 M at every λ.
  Vector some = spread_costs(100, 1.0);
  for (int m = 0; m < 90; ++m) some[m] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(reference::adapted_temperature(some, 2.0, {0.5, 0.9}, w), std::ldexp(2.0, 64));
  EXPECT_EQ(w.diagnostics.nonfinite_costs, 90);
  EXPECT_LE(w.diagnostics.effective_sample_size, 10.0);
}

TEST(AdaptedTemperature, EveryIterationOfAnEpisodeHasItsEssInTheBand) {
  // Through the settings layer, for both laws and every implementation: the recorded ESS of
  // each iteration is in [5 %, 20 %] of M; without the band it is not (the band does something).
  const CartPole system;
  engine::Config c = short_cartpole(200, 15, 30, 5.0);
  for (const std::string law : {"is", "sg"}) {
    c.law = law;
    c.ess_band_low = 0.0, c.ess_band_high = 0.0;
    const MpcSettings fixed = engine::make_mpc_settings(c, system, 3);
    c.ess_band_low = 0.05, c.ess_band_high = 0.2;
    const MpcSettings banded = engine::make_mpc_settings(c, system, 3);
    EXPECT_TRUE(banded.sampler.ess_band.active());
    const EpisodeResult reference_run = engine::implementations().front().run_episode(system, banded, {}, nullptr, {});
    for (const engine::Implementation& impl : engine::implementations()) {
      const EpisodeResult r = impl.run_episode(system, banded, {}, nullptr, {});
      ASSERT_EQ(r.effective_sample_sizes.size(), 15u) << law << " " << impl.name;
      for (double ess : r.effective_sample_sizes) {
        EXPECT_GE(ess, 10.0) << law << " " << impl.name;
        EXPECT_LE(ess, 40.0) << law << " " << impl.name;
      }
      EXPECT_TRUE(same_bits(r.controls, reference_run.controls)) << law << " " << impl.name;
      EXPECT_EQ(r.effective_sample_sizes, reference_run.effective_sample_sizes) << law << " " << impl.name;
    }
    const EpisodeResult f = engine::implementations().front().run_episode(system, fixed, {}, nullptr, {});
    int outside = 0;
    for (double ess : f.effective_sample_sizes) outside += ess < 10.0 || ess > 40.0;
    EXPECT_GT(outside, 0) << law << ": at λ fixed the ESS never left the band, so the test shows nothing";
  }
}

TEST(AdaptedTemperature, EachIterationsTemperatureIsRecordedAndSurvivesACheckpoint) {
  // R8's records name the λ' the weights used (EpisodeResult::temperatures, one per iteration),
  // the same bits in every implementation, kept through a checkpoint's JSON and a resume; at the
  // paper's fixed λ nothing is recorded and the checkpoint has no such field (its bytes unchanged).
  const CartPole system;
  engine::Config c = short_cartpole(200, 15, 30, 5.0);
  c.ess_band_low = 0.05, c.ess_band_high = 0.2;
  const MpcSettings banded = engine::make_mpc_settings(c, system, 3);
  const int iterations = banded.iterations_per_step;
  std::optional<EpisodeCheckpoint> at7;
  const CheckpointCallback keep = [&](const EpisodeCheckpoint& cp) {
    if (cp.next_step == 7) at7 = cp;
  };
  const EpisodeResult full = engine::implementations().front().run_episode(system, banded, {}, nullptr, keep);
  ASSERT_EQ(full.temperatures.size(), full.effective_sample_sizes.size());
  ASSERT_EQ(full.temperatures.size(), static_cast<std::size_t>(15 * iterations));
  int moved = 0;
  for (double l : full.temperatures) {
    EXPECT_GT(l, 0.0);
    moved += l != banded.sampler.lambda;
  }
  EXPECT_GT(moved, 0) << "no iteration left λ: the record cannot tell an adapted run from a fixed one";
  for (const engine::Implementation& impl : engine::implementations())
    EXPECT_EQ(impl.run_episode(system, banded, {}, nullptr, {}).temperatures, full.temperatures) << impl.name;

  ASSERT_TRUE(at7.has_value());
  const nlohmann::json j = engine::checkpoint_to_json(*at7, nlohmann::json::object());
  ASSERT_TRUE(j.contains("temperatures"));
  const EpisodeCheckpoint back = engine::checkpoint_from_json(j, nlohmann::json::object(), system, 15,
                                                              banded.sampler.horizon, iterations, "cp.json");
  EXPECT_EQ(back.so_far.temperatures, at7->so_far.temperatures);
  for (const engine::Implementation& impl : engine::implementations()) {
    const EpisodeResult resumed = impl.run_episode(system, banded, {}, &back, {});
    EXPECT_EQ(resumed.temperatures, full.temperatures) << impl.name;
    EXPECT_TRUE(same_bits(resumed.controls, full.controls)) << impl.name;
  }
  nlohmann::json short_one = j;
  short_one["temperatures"].erase(short_one["temperatures"].size() - 1);
  EXPECT_EQ(field_of([&] {
              (void)engine::checkpoint_from_json(short_one, nlohmann::json::object(), system, 15,
                                                 banded.sampler.horizon, iterations, "cp.json");
            }),
            "checkpoint");
  EpisodeCheckpoint dropped = back;  // a banded episode resumed without its temperatures
  dropped.so_far.temperatures.clear();
  EXPECT_EQ(field_of([&] { (void)engine::implementations().front().run_episode(system, banded, {}, &dropped, {}); }),
            "checkpoint");

  c.ess_band_low = 0.0, c.ess_band_high = 0.0;
  const MpcSettings fixed = engine::make_mpc_settings(c, system, 3);
  std::optional<EpisodeCheckpoint> fixed7;
  const EpisodeResult plain = engine::implementations().front().run_episode(
      system, fixed, {}, nullptr, [&](const EpisodeCheckpoint& cp) {
        if (cp.next_step == 7) fixed7 = cp;
      });
  EXPECT_TRUE(plain.temperatures.empty());
  ASSERT_TRUE(fixed7.has_value());
  EXPECT_FALSE(engine::checkpoint_to_json(*fixed7, nlohmann::json::object()).contains("temperatures"));
}

TEST(AdaptedTemperature, BadBandsAreRejectedNamingTheField) {
  const CartPole system;
  auto field = [&](double low, double high) {
    SamplerSettings s = cartpole_sampler();
    s.ess_band = {low, high};
    return field_of([&] { (void)reference::make_sampler(system, s); });
  };
  EXPECT_EQ(field(0.0, 0.0), "(no error)");  // off
  EXPECT_EQ(field(0.05, 0.2), "(no error)");
  EXPECT_EQ(field(0.05, 1.0), "(no error)");
  EXPECT_EQ(field(0.0, 0.2), "ess_band_low");
  EXPECT_EQ(field(-0.1, 0.2), "ess_band_low");
  EXPECT_EQ(field(1.0, 1.0), "ess_band_low");
  EXPECT_EQ(field(std::numeric_limits<double>::quiet_NaN(), 0.2), "ess_band_low");
  EXPECT_EQ(field(0.05, 0.0), "ess_band_high");
  EXPECT_EQ(field(0.2, 0.05), "ess_band_high");
  EXPECT_EQ(field(0.2, 0.2), "ess_band_high");
  EXPECT_EQ(field(0.05, 1.5), "ess_band_high");
  EXPECT_EQ(field(0.05, std::numeric_limits<double>::infinity()), "ess_band_high");
}
