// The information-theoretic weights as an importance-sampling estimator (docs/errata.md E13).
//
// Q: nominal control u ≠ 0, exploration c ≠ 1, jumps (νΔt, Σ_J); P: u = 0, c = 1, the same
// jumps. Linear system with B = H = G, running cost 0 and terminal cost φ = ½xᵀQ_f x, so a
// rollout's state cost is S = φ(x_N) and its importance-sampled cost S̃ = S + Σ_j Δt(½λuᵀΣ_D⁻¹u
// + λuᵀΣ_D⁻¹ε_j/√Δt + ½λ(1 − c⁻¹)ε_jᵀΣ_D⁻¹ε_j/Δt) (Eq. 34-35, K = I). With
// v_j = u + ε_j/√Δt ~ N(u, cΣ_D/Δt) under Q and N(0, Σ_D/Δt) under P, and the jumps (times and
// marks) equal in law under both, the likelihood ratio of the whole noise path is exactly
//     dP/dQ = c^{pN/2} exp(−(S̃ − S)/λ)          (brownian importance noise),
// whatever the jumps are: the marks carry no ratio (γ^J = γ^M = 1). Hence for Q-samples
//   (1) E_Q[dP/dQ] = 1,
//   (2) the plain IS mean of (dP/dQ)·φ is unbiased for E_P[φ(x_N)],
//   (3) the self-normalised mean Σ w φ / Σ w (w = exp(−(S̃ − S)/λ): MPPI's weights without
//       the exp(−S/λ) factor) is consistent, with delta-method variance Σ w²(φ − φ̂)²/(Σ w)²;
//   (4) the closed form of E_P[φ] (closed_form.hpp) matches an independent P-sample.
// All four are z-tests (CLT of an iid mean with the sample variance). c = 2 > 1 makes the
// ratio bounded (its exponent is concave in ε), so every moment exists.
// With the combined noise η = ε + jump (the default, Algorithm 1) the same exponent is not a
// likelihood ratio: the marks enter the cross and exploration terms, and (2)-(3) are biased
// (planted test below).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "mppi_jump/rollout.hpp"
#include "mppi_jump_test/closed_form.hpp"
#include "mppi_jump_test/fixtures.hpp"
#include "mppi_jump_test/statistical_test.hpp"

using namespace mppi_jump;
using namespace mppi_jump::test;

namespace {

constexpr int kHorizon = 3, kSamples = 60000;

OneStepProblem estimator_problem() {
  OneStepProblem p = two_state_problem();
  p.x0 << 0.3, -0.2;
  p.u.resize(2);
  p.u << 1.5, -1.0;
  p.exploration = 2.0;
  p.nu_dt = 0.3;
  p.scaling = JumpScaling::algorithm1;
  p.importance_noise = ImportanceNoise::brownian;
  return p;
}

// The sampler's own jump law (errata E20): rate and mark covariance scaled from the world's.
struct SamplerJumpLaw {
  double rate_factor = 1, mark_factor = 1;
  bool weights_know_it = true;  // false: the planted fault (S̃ without Eq. 12's γ^J γ^M)
};

std::vector<SampleRollout> rollouts(const OneStepProblem& p, std::uint64_t seed, bool controlled,
                                    const SamplerJumpLaw& law = {}) {
  const LinearSystem system =
      control_channel_system(p.A, p.G, Matrix::Zero(2, 2), p.Q_final, p.x0);
  SamplerSettings s;
  s.samples = kSamples;
  s.horizon = kHorizon;
  s.dt = p.dt;
  s.lambda = p.lambda;
  s.exploration = controlled ? p.exploration : 1.0;
  s.sigma_d = p.sigma_d;
  s.sigma_j = p.sigma_j;
  s.jump_rate = p.nu_dt / p.dt;
  s.jump_scaling = p.scaling;
  s.importance_noise = p.importance_noise;
  s.seed = seed;
  if (controlled && (law.rate_factor != 1 || law.mark_factor != 1)) {
    if (law.weights_know_it) s.world_jump_law = JumpLaw{s.jump_rate, s.sigma_j};
    s.jump_rate *= law.rate_factor;
    s.sigma_j *= law.mark_factor;
  }
  const reference::Sampler sampler = reference::make_sampler(system, s);
  const Vector u = controlled ? p.u : Vector::Zero(2);
  return reference::sample_rollouts(system, sampler, p.x0, ControlSequence(u.replicate(1, kHorizon)), 0);
}

TestResult z_result(double estimate, double target, double variance_of_estimate, const std::string& what) {
  TestResult t = normal_z_test((estimate - target) / std::sqrt(variance_of_estimate), what);
  std::ostringstream s;
  s << " (estimate " << estimate << " vs " << target << ", sd " << std::sqrt(variance_of_estimate) << ")";
  t.detail += s.str();
  return t;
}

// Mean and variance of the mean of iid values.
std::pair<double, double> mean_and_variance_of_mean(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  return {m, ss / (static_cast<double>(x.size()) - 1) / static_cast<double>(x.size())};
}

// The self-normalised estimate Σ w φ / Σ w (w = exp(log_w), shifted by its maximum for range) of
// E_P[φ] with φ = S, and its delta-method variance Σ w²(φ − φ̂)²/(Σ w)²; also Σ (w/Σw)².
struct SelfNormalised {
  double estimate, variance, sum_of_squared_weights;
};
SelfNormalised self_normalised_estimate(const std::vector<double>& log_w, const std::vector<SampleRollout>& q) {
  double top = -1e300;
  for (double l : log_w) top = std::max(top, l);
  double sw = 0, swg = 0;
  for (std::size_t m = 0; m < q.size(); ++m) {
    const double w = std::exp(log_w[m] - top);
    sw += w;
    swg += w * q[m].state_cost;
  }
  const double snis = swg / sw;
  double v = 0, sw2 = 0;
  for (std::size_t m = 0; m < q.size(); ++m) {
    const double w = std::exp(log_w[m] - top) / sw;
    v += w * w * (q[m].state_cost - snis) * (q[m].state_cost - snis);
    sw2 += w * w;
  }
  return {snis, v, sw2};
}

void estimator_checks(const OneStepProblem& p, std::uint64_t seed, Checks& checks) {
  const double target = uncontrolled_expected_terminal_cost(p, kHorizon);
  const double log_constant = 0.5 * static_cast<double>(p.sigma_d.rows() * kHorizon) * std::log(p.exploration);
  const std::vector<SampleRollout> q = rollouts(p, seed, true);
  std::vector<double> ratio, weighted, log_w;
  double jumps = 0;
  for (const SampleRollout& r : q) {
    const double l = -(r.importance_cost - r.state_cost) / p.lambda;
    log_w.push_back(l);
    ratio.push_back(std::exp(log_constant + l));
    weighted.push_back(ratio.back() * r.state_cost);
    for (char j : r.jumps) jumps += j;
  }
  checks.require("Q-samples jump", jumps > 0.2 * kSamples * kHorizon);
  const auto [lr_mean, lr_var] = mean_and_variance_of_mean(ratio);
  checks.check("likelihood ratio has mean 1", z_result(lr_mean, 1.0, lr_var, "mean of c^(pN/2) exp(-(S~ - S)/lambda)"));
  const auto [is_mean, is_var] = mean_and_variance_of_mean(weighted);
  checks.check("IS estimate of E_P[phi]", z_result(is_mean, target, is_var, "mean of (dP/dQ) phi"));
  // self-normalised (constant-free) weights
  const SelfNormalised sn = self_normalised_estimate(log_w, q);
  TestResult t = z_result(sn.estimate, target, sn.variance, "sum w phi / sum w");
  t.detail += "; ESS fraction " + std::to_string(1.0 / sn.sum_of_squared_weights / static_cast<double>(kSamples));
  checks.check("self-normalised estimate of E_P[phi]", t);
  // the closed form itself, against P-samples (independent stream)
  const std::vector<SampleRollout> pr = rollouts(p, fresh_seed(seed, 7), false);
  std::vector<double> phi;
  for (const SampleRollout& r : pr) phi.push_back(r.state_cost);
  const auto [p_mean, p_var] = mean_and_variance_of_mean(phi);
  checks.check("closed-form E_P[phi] matches P-samples", z_result(p_mean, target, p_var, "P-sample mean of phi"));
}

// Q now also draws its jumps from its own law: rate f_ν ν, marks f_Σ Σ_J (f_Σ ≥ 1 keeps the
// marks' ratio bounded; f_Σ ≤ ½ would give the weights infinite variance). With Eq. (12)'s
// γ^J, γ^M in S̃ (errata E20) the whole path's ratio is
//     dP/dQ = c^{pN/2} ((1 − p_w)/(1 − p_s))^N exp(−(S̃ − S)/λ),
// the middle factor being the one S̃ drops (common to every sample). Checks (1)-(3) as above,
// with E_P[φ] under the world's jump law.
void jump_law_checks(const OneStepProblem& p, const SamplerJumpLaw& law, std::uint64_t seed, Checks& checks) {
  const double target = uncontrolled_expected_terminal_cost(p, kHorizon);
  const double p_world = p.nu_dt, p_sampler = law.rate_factor * p.nu_dt;
  const double log_constant = 0.5 * static_cast<double>(p.sigma_d.rows() * kHorizon) * std::log(p.exploration) +
                              kHorizon * std::log((1 - p_world) / (1 - p_sampler));
  const std::vector<SampleRollout> q = rollouts(p, seed, true, law);
  std::vector<double> ratio, weighted, log_w;
  double jumps = 0;
  for (const SampleRollout& r : q) {
    log_w.push_back(-(r.importance_cost - r.state_cost) / p.lambda);
    ratio.push_back(std::exp(log_constant + log_w.back()));
    weighted.push_back(ratio.back() * r.state_cost);
    for (char j : r.jumps) jumps += j;
  }
  checks.require("Q-samples jump at the sampler's rate", jumps > 0.5 * p_sampler * kSamples * kHorizon);
  const auto [lr_mean, lr_var] = mean_and_variance_of_mean(ratio);
  checks.check("likelihood ratio has mean 1", z_result(lr_mean, 1.0, lr_var, "mean of dP/dQ"));
  const auto [is_mean, is_var] = mean_and_variance_of_mean(weighted);
  checks.check("IS estimate of E_P[phi]", z_result(is_mean, target, is_var, "mean of (dP/dQ) phi"));
  const SelfNormalised sn = self_normalised_estimate(log_w, q);
  checks.check("self-normalised estimate of E_P[phi]", z_result(sn.estimate, target, sn.variance, "sum w phi / sum w"));
}

// νΔt = 0.3 in the world, half in the sampler; the sampler's marks 1.5 Σ_J. (Halving ν and
// doubling Σ_J would keep the jumps' second moment, and φ is quadratic: no power.)
OneStepProblem jump_law_problem() {
  OneStepProblem p = estimator_problem();
  p.sigma_j *= 4.0;  // marks large enough that their law matters for φ
  return p;
}
constexpr SamplerJumpLaw kSamplerJumpLaw{0.5, 1.5, true};

}  // namespace

TEST(ImportanceEstimator, JumpLawRatioWeightsAreUnbiasedForTheWorldsLaw) {
  run_statistical_test("ImportanceEstimator.JumpLawRatioWeightsAreUnbiasedForTheWorldsLaw",
                       StatisticalBudget{kCheckAlpha, 3, 0}, 5611, [](std::uint64_t seed, Checks& checks) {
                         jump_law_checks(jump_law_problem(), kSamplerJumpLaw, seed, checks);
                       });
}

TEST(ImportanceEstimatorPlanted, WeightsWithoutTheJumpLawRatioAreBiased) {
  // The sampler's jump law changed but S̃ without Eq. (12)'s γ^J γ^M: estimates E_Q's jumps.
  run_power_test("ImportanceEstimatorPlanted.WeightsWithoutTheJumpLawRatioAreBiased", kCheckAlpha, 5711,
                 {"self-normalised estimate of E_P[phi]"}, [](std::uint64_t seed, Checks& checks) {
                   SamplerJumpLaw law = kSamplerJumpLaw;
                   law.weights_know_it = false;
                   jump_law_checks(jump_law_problem(), law, seed, checks);
                 });
}

TEST(ImportanceEstimator, BrownianWeightsAreUnbiasedWithJumps) {
  run_statistical_test("ImportanceEstimator.BrownianWeightsAreUnbiasedWithJumps", StatisticalBudget{kCheckAlpha, 4, 0},
                       5601, [](std::uint64_t seed, Checks& checks) { estimator_checks(estimator_problem(), seed, checks); });
}

TEST(ImportanceEstimatorPlanted, CombinedNoiseWeightsAreBiased) {
  // The default (Algorithm 1) puts the marks into S̃ − S: errata E13's bias.
  run_power_test("ImportanceEstimatorPlanted.CombinedNoiseWeightsAreBiased", kCheckAlpha, 5701,
                 {"self-normalised estimate of E_P[phi]"}, [](std::uint64_t seed, Checks& checks) {
                   OneStepProblem p = estimator_problem();
                   p.importance_noise = ImportanceNoise::combined;
                   estimator_checks(p, seed, checks);
                 });
}
