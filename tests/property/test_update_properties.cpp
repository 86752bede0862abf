// Properties of the update laws (issue 3, part 2), over generated systems, horizons, sample
// counts, λ, c, α and noise (tests/support generators.hpp). Deterministic identities: no
// false-failure budget. RapidCheck prints the seed of a failure; replay with
// RC_PARAMS="seed=...". CTest pins the seed (tests/property/CMakeLists.txt) so CI is
// reproducible; run the binary directly to explore other seeds.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/mpc.hpp"
#include "mppi_jump/update.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump_test/generators.hpp"

using namespace mppi_jump;
using namespace mppi_jump::reference;
namespace g = mppi_jump::test::gen;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Vector cost_vector(int M, double magnitude) {
  Vector c(M);
  for (int i = 0; i < M; ++i) c[i] = *g::uniform(-magnitude, magnitude);
  return c;
}

std::vector<ControlSequence> perturbations(int M, Eigen::Index m, int N, double scale = 3.0) {
  std::vector<ControlSequence> p;
  for (int i = 0; i < M; ++i) p.push_back(*g::matrix(m, N, scale));
  return p;
}

ControlSequence plain_mean(const std::vector<ControlSequence>& p) {
  ControlSequence s = ControlSequence::Zero(p[0].rows(), p[0].cols());
  for (const auto& x : p) s += x;
  return s / static_cast<double>(p.size());
}

double max_abs(const Matrix& a) { return a.size() ? a.cwiseAbs().maxCoeff() : 0.0; }

struct Problem {
  test::gen::GeneratedSystem generated;
  SamplerSettings settings;
};

// A generated system with sampler settings that make_sampler accepts.
Problem problem(bool control_channel) {
  Problem p;
  p.generated = *g::linear_system(control_channel);
  const LinearSystem system(p.generated.matrices);
  p.settings = *g::sampler_settings(system);
  return p;
}

}  // namespace

// --- weights ---------------------------------------------------------------------------------

RC_GTEST_PROP(WeightsProperty, NonNegativeAndSumToOne, ()) {
  const int M = *rc::gen::inRange(1, 60);
  const double magnitude = std::pow(10.0, *rc::gen::inRange(-3, 7));
  const double lambda = *g::log_uniform(1e-3, 1e3);
  const Weights w = importance_weights(cost_vector(M, magnitude), lambda);
  RC_ASSERT(w.weights.size() == M);
  RC_ASSERT(w.weights.minCoeff() >= 0.0);
  RC_ASSERT(std::abs(w.weights.sum() - 1.0) <= 1e-13 * M);
  RC_ASSERT(w.weights.maxCoeff() > 0.0);
  RC_ASSERT(w.diagnostics.effective_sample_size >= 1.0 - 1e-12);
  RC_ASSERT(w.diagnostics.effective_sample_size <= M * (1.0 + 1e-12));
}

RC_GTEST_PROP(WeightsProperty, AddingAConstantToEveryCostChangesNothing, ()) {
  const int M = *rc::gen::inRange(1, 40);
  const Eigen::Index m = *rc::gen::inRange(1, 4);
  const int N = *rc::gen::inRange(1, 5);
  const double lambda = *g::log_uniform(0.1, 100.0);
  const Vector costs = cost_vector(M, 100.0);
  const double shift = *g::uniform(-1e4, 1e4);
  const auto P = perturbations(M, m, N);
  const ControlSequence U = *g::controls(m, N);
  const Weights a = importance_weights(costs, lambda);
  const Weights b = importance_weights((costs.array() + shift).matrix(), lambda);
  // Rounding of c + shift costs ulp(1e4) ≈ 2e-12 in each exponent.
  RC_ASSERT(max_abs(a.weights - b.weights) <= 1e-10);
  RC_ASSERT(max_abs(importance_sampling_update(U, P, a.weights) - importance_sampling_update(U, P, b.weights)) <= 1e-9);
}

RC_GTEST_PROP(WeightsProperty, PermutingTheSamplesChangesNothing, ()) {
  const int M = *rc::gen::inRange(1, 40);
  const Eigen::Index m = *rc::gen::inRange(1, 4);
  const int N = *rc::gen::inRange(1, 5);
  const double lambda = *g::log_uniform(0.01, 100.0);
  const Vector costs = cost_vector(M, 50.0);
  const auto P = perturbations(M, m, N);
  const ControlSequence U = *g::controls(m, N);
  std::vector<int> order(M);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(*rc::gen::arbitrary<std::uint64_t>());
  std::shuffle(order.begin(), order.end(), rng);
  Vector costs_perm(M);
  std::vector<ControlSequence> P_perm;
  for (int i = 0; i < M; ++i) {
    costs_perm[i] = costs[order[i]];
    P_perm.push_back(P[order[i]]);
  }
  const Weights a = importance_weights(costs, lambda);
  const Weights b = importance_weights(costs_perm, lambda);
  for (int i = 0; i < M; ++i) RC_ASSERT(std::abs(b.weights[i] - a.weights[order[i]]) <= 1e-15);
  RC_ASSERT(max_abs(importance_sampling_update(U, P, a.weights) - importance_sampling_update(U, P_perm, b.weights)) <=
            1e-13 * (1 + max_abs(U)));
  RC_ASSERT(max_abs(stochastic_gradient_update(U, P, a.weights, 0.3) -
                    stochastic_gradient_update(U, P_perm, b.weights, 0.3)) <= 1e-13 * (1 + max_abs(U)));
}

RC_GTEST_PROP(WeightsProperty, ZeroTemperatureSelectsTheBestSample, ()) {
  const int M = *rc::gen::inRange(1, 40);
  const Eigen::Index m = *rc::gen::inRange(1, 4);
  const int N = *rc::gen::inRange(1, 5);
  Vector costs = cost_vector(M, 100.0);
  Eigen::Index best;
  const double c_min = costs.minCoeff(&best);
  double gap = kInf;
  for (int i = 0; i < M; ++i)
    if (i != best) gap = std::min(gap, costs[i] - c_min);
  RC_PRE(gap > 1e-9);
  const auto P = perturbations(M, m, N);
  const ControlSequence U = *g::controls(m, N);
  // λ → 0: every other weight is exp(−gap/λ) ≤ exp(−1000) = 0 in double precision.
  const double lambda = std::isfinite(gap) ? gap / 1000.0 : 1.0;
  const Weights w = importance_weights(costs, lambda);
  RC_ASSERT(w.weights[best] == 1.0);
  RC_ASSERT(importance_sampling_update(U, P, w.weights) == ControlSequence(U + P[static_cast<std::size_t>(best)]));
  // and on the way there the update approaches it
  const Weights w_small = importance_weights(costs, std::isfinite(gap) ? gap / 50.0 : 1.0);
  RC_ASSERT(max_abs(importance_sampling_update(U, P, w_small.weights) - (U + P[static_cast<std::size_t>(best)])) <=
            M * 3.0 * 2.0 * std::exp(-50.0) + 1e-15 * (1 + max_abs(U)));
}

RC_GTEST_PROP(WeightsProperty, InfiniteTemperatureGivesThePlainMean, ()) {
  const int M = *rc::gen::inRange(1, 40);
  const Eigen::Index m = *rc::gen::inRange(1, 4);
  const int N = *rc::gen::inRange(1, 5);
  const Vector costs = cost_vector(M, 1e6);
  const auto P = perturbations(M, m, N);
  const ControlSequence U = *g::controls(m, N);
  const ControlSequence mean = U + plain_mean(P);
  // λ = 1e300: every exponent is below 1e-290 and every weight is 1/M.
  const Weights w = importance_weights(costs, 1e300);
  RC_ASSERT(max_abs(w.weights - Vector::Constant(M, 1.0 / M)) <= 1e-15);
  RC_ASSERT(max_abs(importance_sampling_update(U, P, w.weights) - mean) <= 1e-12 * (1 + max_abs(mean)));
  // λ = 1e14 (costs ≤ 1e6): within about 1e-8 · spread of the noise.
  const Weights w_large = importance_weights(costs, 1e14);
  RC_ASSERT(max_abs(importance_sampling_update(U, P, w_large.weights) - mean) <= 1e-7);
}

RC_GTEST_PROP(WeightsProperty, HugeOrInfiniteCostsGiveFiniteUpdatesOrAReportedFailure, ()) {
  const int M = *rc::gen::inRange(1, 30);
  const Eigen::Index m = *rc::gen::inRange(1, 3);
  const int N = *rc::gen::inRange(1, 4);
  Vector costs(M);
  int nan_or_minus_inf = 0, plus_inf = 0, finite = 0;
  for (int i = 0; i < M; ++i) {
    const int kind = *rc::gen::inRange(0, 7);
    switch (kind) {
      case 0: costs[i] = kNaN; ++nan_or_minus_inf; break;
      case 1: costs[i] = -kInf; ++nan_or_minus_inf; break;
      case 2: costs[i] = kInf; ++plus_inf; break;
      case 3: costs[i] = 1e308; ++finite; break;
      case 4: costs[i] = -1e308; ++finite; break;
      case 5: costs[i] = std::numeric_limits<double>::max(); ++finite; break;
      default: costs[i] = *g::uniform(-1e3, 1e3); ++finite; break;
    }
  }
  const double lambda = *g::log_uniform(1e-3, 1e3);
  const auto P = perturbations(M, m, N);
  const ControlSequence U = *g::controls(m, N);
  if (finite == 0) {
    RC_ASSERT_THROWS_AS(importance_weights(costs, lambda), NumericalError);
    return;
  }
  const Weights w = importance_weights(costs, lambda);
  RC_ASSERT(w.weights.allFinite());
  RC_ASSERT(std::abs(w.weights.sum() - 1.0) <= 1e-13 * M);
  RC_ASSERT(w.diagnostics.nonfinite_costs == nan_or_minus_inf);
  RC_ASSERT(w.diagnostics.infinite_costs == plus_inf);
  for (int i = 0; i < M; ++i)
    if (!std::isfinite(costs[i])) RC_ASSERT(w.weights[i] == 0.0);
  RC_ASSERT(importance_sampling_update(U, P, w.weights).allFinite());
  RC_ASSERT(stochastic_gradient_update(U, P, w.weights, 0.5).allFinite());
}

// --- the two derivations ---------------------------------------------------------------------

RC_GTEST_PROP(UpdateLawsProperty, ReduceToEachOtherWhenImportanceTermsVanish, ()) {
  // Every registered implementation (reference, optimized): one drawn per case, by index.
  const auto which = *rc::gen::inRange<std::size_t>(0, engine::implementations().size());
  const auto optimize_control_sequence = engine::implementations()[which].optimize_control_sequence;
  // Section IV after Eq. 49: B = H = G (𝒢⁻¹ℬ = I), α = 1, u = 0, c = 1, J = S, same noise.
  Problem p = problem(/*control_channel=*/true);
  p.settings.exploration = 1.0;
  const LinearSystem system(p.generated.matrices);
  const Sampler sampler = make_sampler(system, p.settings);
  const ControlSequence U = ControlSequence::Zero(system.control_dim(), p.settings.horizon);
  const std::uint64_t k = *rc::gen::inRange<std::uint64_t>(0, 1000);
  const IterationResult is = optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0,
                                                       system.default_initial_state(), U, k);
  const IterationResult sg = optimize_control_sequence(system, sampler, UpdateLaw::stochastic_gradient, 1.0,
                                                       system.default_initial_state(), U, k);
  for (const auto& r : is.samples) RC_ASSERT(r.importance_cost == r.state_cost);
  RC_ASSERT(max_abs(is.controls - sg.controls) <= 1e-12 * (1 + max_abs(is.controls)));
  // and the perturbation is the noise itself: 𝒢⁻¹ℬ = I
  for (const auto& r : is.samples)
    RC_ASSERT(max_abs(r.perturbation - r.noise / std::sqrt(p.settings.dt)) <= 1e-12 * (1 + max_abs(r.perturbation)));
}

namespace {

// 𝒢⁻¹ℬ from the generating K (not from the library's pseudo-inverse): (KᵀΣ_D⁻¹K)⁻¹KᵀΣ_D⁻¹.
Matrix inverse_metric_map(const Matrix& K, const Matrix& sigma_d) {
  const Matrix sd_inv = sigma_d.inverse();
  return (K.transpose() * sd_inv * K).ldlt().solve(K.transpose() * sd_inv);
}

// S̃ − S in closed form (Eq. 34-35): Σ_j Δt (½λuᵀ𝒢u + λuᵀℬη/√Δt + ½λ(1 − c⁻¹)ηᵀΣ_D⁻¹η/Δt).
double importance_terms(const SampleRollout& r, const ControlSequence& U, const Matrix& K, const SamplerSettings& s) {
  const Matrix sd_inv = s.sigma_d.inverse();
  const Matrix metric = K.transpose() * sd_inv * K, noise_metric = K.transpose() * sd_inv;
  double total = 0;
  for (Eigen::Index j = 0; j < U.cols(); ++j) {
    const Vector u = U.col(j), eta = r.noise.col(j);
    total += s.dt * (0.5 * s.lambda * u.dot(metric * u) + s.lambda * u.dot(noise_metric * eta) / std::sqrt(s.dt) +
                     0.5 * s.lambda * (1 - 1 / s.exploration) * eta.dot(sd_inv * eta) / s.dt);
  }
  return total;
}

}  // namespace

RC_GTEST_PROP(UpdateLawsProperty, WeightRatioIsTheImportanceSamplingFactor, (bool control_channel)) {
  // Every registered implementation (reference, optimized): one drawn per case, by index.
  const auto which = *rc::gen::inRange<std::size_t>(0, engine::implementations().size());
  const auto optimize_control_sequence = engine::implementations()[which].optimize_control_sequence;
  // w_IS / w_SG ∝ exp(−(S̃ − S)/λ) sample by sample, with S̃ − S the closed-form Girsanov terms.
  Problem p = problem(control_channel);
  const LinearSystem system(p.generated.matrices);
  const Sampler sampler = make_sampler(system, p.settings);
  const ControlSequence U = *g::controls(system.control_dim(), p.settings.horizon, 1.0);
  const IterationResult is = optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0,
                                                       system.default_initial_state(), U, 5);
  const IterationResult sg = optimize_control_sequence(system, sampler, UpdateLaw::stochastic_gradient, 0.5,
                                                       system.default_initial_state(), U, 5);
  const double lambda = p.settings.lambda;
  double reference_offset = kNaN;
  for (std::size_t m = 0; m < is.samples.size(); ++m) {
    const SampleRollout& r = is.samples[m];
    const SampleRollout& q = sg.samples[m];
    RC_ASSERT(r.state_cost == q.state_cost);  // the same noise under both laws
    const double terms = importance_terms(r, U, p.generated.K, p.settings);
    RC_ASSERT(std::abs(r.importance_cost - r.state_cost - terms) <=
              1e-9 * (1 + std::abs(r.importance_cost) + std::abs(r.state_cost)));
    const double wi = is.weights.weights[static_cast<Eigen::Index>(m)];
    const double ws = sg.weights.weights[static_cast<Eigen::Index>(m)];
    if (wi < 1e-200 || ws < 1e-200) continue;  // underflowed: nothing to compare
    const double offset = std::log(wi) - std::log(ws) + terms / lambda;
    if (std::isnan(reference_offset)) reference_offset = offset;
    const double scale = 1 + std::abs(terms / lambda) + std::abs(std::log(wi)) + std::abs(std::log(ws));
    RC_ASSERT(std::abs(offset - reference_offset) <= 1e-9 * scale);
  }
}

// --- linearity, the map 𝒢⁻¹ℬ, the warm start -------------------------------------------------

RC_GTEST_PROP(UpdateProperty, IsLinearInTheNoiseItAverages, ()) {
  const int M = *rc::gen::inRange(1, 30);
  const Eigen::Index m = *rc::gen::inRange(1, 4);
  const int N = *rc::gen::inRange(1, 5);
  const Weights w = importance_weights(cost_vector(M, 5.0), *g::log_uniform(0.1, 10.0));
  const auto P = perturbations(M, m, N), Q = perturbations(M, m, N);
  const double a = *g::uniform(-3, 3), b = *g::uniform(-3, 3), alpha = *g::uniform(0.01, 1.0);
  std::vector<ControlSequence> combo;
  for (int i = 0; i < M; ++i) combo.push_back(a * P[static_cast<std::size_t>(i)] + b * Q[static_cast<std::size_t>(i)]);
  const ControlSequence U = *g::controls(m, N);
  const ControlSequence wp = weighted_perturbation(P, w.weights), wq = weighted_perturbation(Q, w.weights);
  RC_ASSERT(max_abs(weighted_perturbation(combo, w.weights) - (a * wp + b * wq)) <= 1e-13 * 30);
  RC_ASSERT(max_abs(importance_sampling_update(U, P, w.weights) - (U + wp)) <= 1e-14 * (1 + max_abs(U)) * 4);
  RC_ASSERT(max_abs(stochastic_gradient_update(U, P, w.weights, alpha) - (U + alpha * wp)) <= 1e-14 * (1 + max_abs(U)) * 4);
}

RC_GTEST_PROP(UpdateProperty, ScalesTheNoiseWithTheSampler, ()) {
  // Every registered implementation (reference, optimized): one drawn per case, by index.
  const auto which = *rc::gen::inRange<std::size_t>(0, engine::implementations().size());
  const auto optimize_control_sequence = engine::implementations()[which].optimize_control_sequence;
  // With zero costs the weights are uniform; scaling Σ_D by s² scales ε, δu and the update by s.
  Problem p = problem(/*control_channel=*/false);
  p.generated.matrices.Q.setZero();
  p.generated.matrices.Q_final.setZero();
  p.settings.jump_rate = 0;
  p.settings.exploration = 1.0;
  const LinearSystem system(p.generated.matrices);
  const double s = *g::uniform(0.2, 5.0);
  SamplerSettings scaled = p.settings;
  scaled.sigma_d *= s * s;
  const ControlSequence U = ControlSequence::Zero(system.control_dim(), p.settings.horizon);
  const ControlSequence a = optimize_control_sequence(system, make_sampler(system, p.settings), UpdateLaw::importance_sampling,
                                                     1.0, system.default_initial_state(), U, 1).controls;
  const ControlSequence b = optimize_control_sequence(system, make_sampler(system, scaled), UpdateLaw::importance_sampling,
                                                     1.0, system.default_initial_state(), U, 1).controls;
  RC_ASSERT(max_abs(b - s * a) <= 1e-10 * (1 + max_abs(b)));
}

RC_GTEST_PROP(UpdateProperty, ScalesWithTheInverseMetricMapAsEq36Says, ()) {
  // Every registered implementation (reference, optimized): one drawn per case, by index.
  const auto which = *rc::gen::inRange<std::size_t>(0, engine::implementations().size());
  const auto optimize_control_sequence = engine::implementations()[which].optimize_control_sequence;
  // δu = 𝒢⁻¹ℬ η/√Δt for every sample and step, so the update moves U by 𝒢⁻¹ℬ Σ w η/√Δt; and
  // re-parametrising the controls, G → G T, maps the update by T⁻¹ (u = 0: same states, costs).
  Problem p = problem(/*control_channel=*/false);
  const LinearSystem system(p.generated.matrices);
  const Sampler sampler = make_sampler(system, p.settings);
  const Matrix map = inverse_metric_map(p.generated.K, p.settings.sigma_d);
  const Eigen::Index m = system.control_dim();
  const ControlSequence U0 = ControlSequence::Zero(m, p.settings.horizon);
  const IterationResult r = optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0,
                                                      system.default_initial_state(), U0, 2);
  ControlSequence expected = ControlSequence::Zero(m, p.settings.horizon);
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    const SampleRollout& s = r.samples[i];
    const Matrix mapped = map * s.noise / std::sqrt(p.settings.dt);
    RC_ASSERT(max_abs(s.perturbation - mapped) <= 1e-9 * (1 + max_abs(mapped)));
    expected += r.weights.weights[static_cast<Eigen::Index>(i)] * mapped;
  }
  RC_ASSERT(max_abs(r.controls - expected) <= 1e-9 * (1 + max_abs(expected)));

  Matrix T = *g::full_column_rank(m, m);
  LinearSystemMatrices reparametrised = p.generated.matrices;
  reparametrised.G = reparametrised.G * T;
  const LinearSystem system_t(reparametrised);
  const IterationResult rt = optimize_control_sequence(system_t, make_sampler(system_t, p.settings),
                                                       UpdateLaw::importance_sampling, 1.0,
                                                       system_t.default_initial_state(), U0, 2);
  const ControlSequence mapped_back = T.lu().solve(r.controls);
  RC_ASSERT(max_abs(rt.controls - mapped_back) <= 1e-8 * (1 + max_abs(mapped_back)));
}

RC_GTEST_PROP(WarmStartProperty, ShiftLosesAndInventsNothing, ()) {
  const Eigen::Index m = *rc::gen::inRange(1, 5);
  const int N = *rc::gen::inRange(1, 12);
  const ControlSequence U = *g::controls(m, N);
  const Vector u_init = *g::matrix(m, 1, 2.0);
  const ControlSequence shifted = shift_control_sequence(U, u_init);
  RC_ASSERT(shifted.rows() == m);
  RC_ASSERT(shifted.cols() == N);
  // loses nothing but the executed u₀: (u₀, shifted u₀..u_{N−2}) is U exactly
  Matrix rebuilt(m, N);
  rebuilt.col(0) = U.col(0);
  if (N > 1) rebuilt.rightCols(N - 1) = shifted.leftCols(N - 1);
  RC_ASSERT(rebuilt == Matrix(U));
  // invents nothing but u_init at the end
  RC_ASSERT(Vector(shifted.col(N - 1)) == u_init);
}

// --- edge cases pinned as plain tests (a generator may miss them) ----------------------------

TEST(WeightsEdgeCases, TiesAtZeroTemperatureShareTheWeight) {
  Vector c(3);
  c << 2.0, 1.0, 1.0;
  const Weights w = importance_weights(c, 1e-300);
  EXPECT_EQ(w.weights[0], 0.0);
  EXPECT_EQ(w.weights[1], 0.5);
  EXPECT_EQ(w.weights[2], 0.5);
}

TEST(WeightsEdgeCases, SingleSampleHasWeightOne) {
  const Weights w = importance_weights(Vector::Constant(1, 1e300), 1e-3);
  EXPECT_EQ(w.weights[0], 1.0);
}

TEST(WeightsEdgeCases, AllNonFiniteCostsAreReportedNotAveraged) {
  EXPECT_THROW(importance_weights(Vector::Constant(4, kInf), 1.0), NumericalError);
  EXPECT_THROW(importance_weights(Vector::Constant(4, kNaN), 1.0), NumericalError);
  Vector c(2);
  c << kNaN, -kInf;
  EXPECT_THROW(importance_weights(c, 1.0), NumericalError);
}

TEST(WeightsEdgeCases, HugeSpreadKeepsTheBestSample) {
  Vector c(3);
  c << -1e308, 1e308, 0.0;  // 1e308 − (−1e308) overflows to +inf: weight exp(−inf) = 0
  const Weights w = importance_weights(c, 1.0);
  EXPECT_EQ(w.weights[0], 1.0);
  EXPECT_EQ(w.weights[1], 0.0);
  EXPECT_EQ(w.weights[2], 0.0);
}

TEST(WarmStartEdgeCases, HorizonOneIsJustUInit) {
  ControlSequence U(2, 1);
  U << 1, 2;
  Vector u_init(2);
  u_init << -3, 4;
  EXPECT_EQ(Vector(shift_control_sequence(U, u_init).col(0)), u_init);
}
