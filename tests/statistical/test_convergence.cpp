// Convergence of the update laws (issue 3, part 3), on the linear-quadratic one-step problem
// whose expected update has a closed form (tests/support closed_form.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <boost/math/distributions/chi_squared.hpp>

#include "mppi_jump/mpc.hpp"
#include "mppi_jump_test/closed_form.hpp"
#include "mppi_jump_test/fixtures.hpp"
#include "mppi_jump_test/statistical_test.hpp"

using namespace mppi_jump;
using namespace mppi_jump::test;

namespace {

OneStepProblem base_problem() { return two_state_problem(); }

LinearSystem system_of(const OneStepProblem& p) {
  return control_channel_system(p.A, p.G, Matrix::Zero(p.G.rows(), p.G.rows()), p.Q_final, p.x0);
}

reference::Sampler sampler_of(const LinearSystem& system, const OneStepProblem& p, int samples,
                              std::uint64_t seed, bool sample_jumps = true) {
  SamplerSettings s;
  s.samples = samples;
  s.horizon = 1;
  s.dt = p.dt;
  s.lambda = p.lambda;
  s.exploration = p.exploration;
  s.sigma_d = p.sigma_d;
  s.sigma_j = p.sigma_j;
  s.jump_rate = p.nu_dt / p.dt;
  s.jump_scaling = p.scaling;
  s.sample_jumps = sample_jumps;
  s.importance_noise = p.importance_noise;
  s.seed = seed;
  return reference::make_sampler(system, s);
}

// The weighted mean Σ w δu recomputed from the samples with a caller-chosen cost (planted laws).
Vector reweighted_shift(const IterationResult& r, double lambda, const std::function<double(const SampleRollout&)>& cost) {
  Vector c(static_cast<Eigen::Index>(r.samples.size()));
  for (std::size_t m = 0; m < r.samples.size(); ++m) c[static_cast<Eigen::Index>(m)] = cost(r.samples[m]);
  const Weights w = reference::importance_weights(c, lambda);
  Vector shift = Vector::Zero(r.samples[0].perturbation.rows());
  for (std::size_t m = 0; m < r.samples.size(); ++m)
    shift += w.weights[static_cast<Eigen::Index>(m)] * r.samples[m].perturbation.col(0);
  return shift;
}

TestResult clt_result(const Vector& estimate, const ExpectedUpdate& e, double M) {
  TestResult t;
  t.statistic = clt_chi_square(estimate, e, M);
  t.dof = static_cast<double>(estimate.size());
  t.p_value = chi_square_upper_p(t.statistic, t.dof);
  std::ostringstream s;
  s << "MC shift " << estimate.transpose() << " vs closed form " << e.mean_shift.transpose()
    << " (CLT sd " << (e.asymptotic_covariance.diagonal() / M).cwiseSqrt().transpose()
    << ", ESS fraction " << e.ess_fraction << ")";
  t.detail = s.str();
  return t;
}

// --- One-step expected update: Monte Carlo against the closed form --------------------------

struct OneStepCase {
  const char* name;
  UpdateLaw law;
  double nu_dt, exploration;
  Vector u;
  JumpScaling scaling;
  ImportanceNoise importance_noise = ImportanceNoise::combined;
};

constexpr int kOneStepSamples = 40000;

OneStepCase one_step_case(int i) {
  Vector u0 = Vector::Zero(2), u1(2);
  u1 << 2.0, -1.0;
  switch (i) {
    case 0: return {"SgWithoutJumps", UpdateLaw::stochastic_gradient, 0.0, 1.0, u1, JumpScaling::algorithm1};
    case 1: return {"SgWithJumps", UpdateLaw::stochastic_gradient, 0.2, 1.0, u1, JumpScaling::algorithm1};
    case 2: return {"IsWithoutJumps", UpdateLaw::importance_sampling, 0.0, 2.0, u1, JumpScaling::algorithm1};
    case 3: return {"IsWithJumps", UpdateLaw::importance_sampling, 0.2, 2.0, u1, JumpScaling::algorithm1};
    case 4: return {"IsWithJumpsSdeScaling", UpdateLaw::importance_sampling, 0.05, 1.5, u0, JumpScaling::sde};
    // errata E13's alternative: q̃ and δu on ε alone (the rollouts still jump)
    case 5: return {"IsBrownianWithJumps", UpdateLaw::importance_sampling, 0.2, 2.0, u1, JumpScaling::algorithm1,
                    ImportanceNoise::brownian};
    case 6: return {"IsBrownianWithJumpsSdeScaling", UpdateLaw::importance_sampling, 0.05, 1.5, u1, JumpScaling::sde,
                    ImportanceNoise::brownian};
    default: return {"SgBrownianWithJumps", UpdateLaw::stochastic_gradient, 0.2, 1.0, u1, JumpScaling::algorithm1,
                     ImportanceNoise::brownian};
  }
}

OneStepProblem problem_of(const OneStepCase& c) {
  OneStepProblem p = base_problem();
  p.nu_dt = c.nu_dt;
  p.exploration = c.exploration;
  p.u = c.u;
  p.scaling = c.scaling;
  p.importance_noise = c.importance_noise;
  return p;
}

IterationResult one_iteration(const OneStepProblem& p, UpdateLaw law, int samples, std::uint64_t seed,
                              std::uint64_t k = 0, bool sample_jumps = true) {
  const LinearSystem system = system_of(p);
  const reference::Sampler sampler = sampler_of(system, p, samples, seed, sample_jumps);
  return reference::optimize_control_sequence(system, sampler, law, 1.0, p.x0, ControlSequence(p.u), k);
}

void run_one_step(int i, std::uint64_t fixed_seed) {
  const OneStepCase c = one_step_case(i);
  run_statistical_test(std::string("OneStepUpdate.") + c.name, StatisticalBudget{kCheckAlpha, 1, 0},
                       fixed_seed, [&](std::uint64_t seed, Checks& checks) {
                         const OneStepProblem p = problem_of(c);
                         const ExpectedUpdate e = expected_one_step(p, c.law);
                         const IterationResult r = one_iteration(p, c.law, kOneStepSamples, seed);
                         checks.check("update matches closed form",
                                      clt_result(r.controls.col(0) - p.u, e, kOneStepSamples));
                       });
}

}  // namespace

TEST(OneStepUpdate, SgWithoutJumps) { run_one_step(0, 5001); }
TEST(OneStepUpdate, SgWithJumps) { run_one_step(1, 5002); }
TEST(OneStepUpdate, IsWithoutJumps) { run_one_step(2, 5003); }
TEST(OneStepUpdate, IsWithJumps) { run_one_step(3, 5004); }
TEST(OneStepUpdate, IsWithJumpsSdeScaling) { run_one_step(4, 5005); }
TEST(OneStepUpdate, IsBrownianWithJumps) { run_one_step(5, 5006); }
TEST(OneStepUpdate, IsBrownianWithJumpsSdeScaling) { run_one_step(6, 5007); }
TEST(OneStepUpdate, SgBrownianWithJumps) { run_one_step(7, 5008); }

TEST(OneStepUpdate, BrownianClosedFormReducesToTheCombinedOneWhenTheJumpsVanish) {
  // Deterministic checks of the pair integral (closed_form.hpp): without jumps, or with
  // vanishing marks, the brownian and combined closed forms agree; with jumps they differ.
  for (int i : {5, 6, 7}) {
    OneStepProblem p = problem_of(one_step_case(i));
    const UpdateLaw law = one_step_case(i).law;
    OneStepProblem c = p;
    c.importance_noise = ImportanceNoise::combined;
    const ExpectedUpdate b = expected_one_step(p, law), e = expected_one_step(c, law);
    EXPECT_GT((b.mean_shift - e.mean_shift).norm(), 1e-2) << one_step_case(i).name;
    for (double nu : {0.0, 0.2}) {
      p.nu_dt = c.nu_dt = nu;
      p.sigma_j = c.sigma_j = (nu == 0.0 ? 1.0 : 1e-8) * sigma_j_of_dim(2);
      const ExpectedUpdate b0 = expected_one_step(p, law), e0 = expected_one_step(c, law);
      EXPECT_LT((b0.mean_shift - e0.mean_shift).norm(), 1e-5 * (1 + e0.mean_shift.norm())) << nu;
      EXPECT_LT((b0.asymptotic_covariance - e0.asymptotic_covariance).norm(),
                1e-5 * (1 + e0.asymptotic_covariance.norm())) << nu;
    }
  }
  // SG with brownian noise: the weights see δ_ε + j but only δ_ε is averaged, so at μ* (where
  // the combined SG shift vanishes by symmetry) the brownian shift vanishes too.
  OneStepProblem p = base_problem();
  p.nu_dt = 0.2;
  p.importance_noise = ImportanceNoise::brownian;
  p.u = -(p.G * p.dt).inverse() * (p.x0 + p.A * p.x0 * p.dt);
  EXPECT_LT(expected_one_step(p, UpdateLaw::stochastic_gradient).mean_shift.norm(), 1e-9);
}

TEST(OneStepUpdate, ClosedFormIsTheGaussianPosteriorWhateverUAndC) {
  // The derivation behind the IS closed form (deterministic): without jumps, u + μ̄ is the
  // posterior mean v* for every nominal u and exploration c; and the SG fixed point is −M⁻¹b₀.
  OneStepProblem p = base_problem();
  const Vector v_star = gaussian_posterior_control(p);
  for (double c : {1.0, 2.0, 5.0})
    for (double a : {-3.0, 0.0, 4.0}) {
      p.exploration = c;
      p.u = Vector::Constant(2, a);
      p.u[1] = -0.5 * a;
      const ExpectedUpdate e = expected_one_step(p, UpdateLaw::importance_sampling);
      EXPECT_LT((p.u + e.mean_shift - v_star).norm(), 1e-9 * (1 + v_star.norm())) << "c " << c << " u " << a;
    }
  p.exploration = 1.0;
  p.u = -(p.G * p.dt).inverse() * (p.x0 + p.A * p.x0 * p.dt);  // μ*: x₁ = 0 in the mean
  EXPECT_LT(expected_one_step(p, UpdateLaw::stochastic_gradient).mean_shift.norm(), 1e-9);
  p.nu_dt = 0.2;  // with jumps too (the mixture is symmetric about μ*)
  EXPECT_LT(expected_one_step(p, UpdateLaw::stochastic_gradient).mean_shift.norm(), 1e-9);
}

// Planted update-law errors: the same comparison must reject.
TEST(OneStepUpdatePlanted, IsWithoutTheImportanceTerms) {
  // Eq. 36 weighted by S instead of S̃ (u ≠ 0, c = 2): the SG weights with α = 1.
  run_power_test("OneStepUpdatePlanted.IsWithoutTheImportanceTerms", kCheckAlpha, 5101,
                 {"update matches closed form"}, [](std::uint64_t seed, Checks& checks) {
                   const OneStepCase c = one_step_case(2);
                   const OneStepProblem p = problem_of(c);
                   const IterationResult r = one_iteration(p, c.law, kOneStepSamples, seed);
                   const Vector planted = reweighted_shift(r, p.lambda, [](const SampleRollout& s) { return s.state_cost; });
                   checks.check("update matches closed form",
                                clt_result(planted, expected_one_step(p, c.law), kOneStepSamples));
                 });
}
TEST(OneStepUpdatePlanted, IsWithTheHalfCrossTermOfEq33AsPrinted) {
  // Eq. 33 as printed puts ½ on the Girsanov cross term (docs/errata.md E3).
  run_power_test("OneStepUpdatePlanted.IsWithTheHalfCrossTermOfEq33AsPrinted", kCheckAlpha, 5102,
                 {"update matches closed form"}, [](std::uint64_t seed, Checks& checks) {
                   const OneStepCase c = one_step_case(2);
                   const OneStepProblem p = problem_of(c);
                   const IterationResult r = one_iteration(p, c.law, kOneStepSamples, seed);
                   const Matrix sd_inv = p.sigma_d.inverse();
                   const Vector planted = reweighted_shift(r, p.lambda, [&](const SampleRollout& s) {
                     const double cross = p.lambda * p.u.dot(sd_inv * s.noise.col(0)) / std::sqrt(p.dt) * p.dt;
                     return s.importance_cost - 0.5 * cross;
                   });
                   checks.check("update matches closed form",
                                clt_result(planted, expected_one_step(p, c.law), kOneStepSamples));
                 });
}
TEST(OneStepUpdatePlanted, SamplerThatDropsTheJumps) {
  // The "old" sampler (no jumps) against the jump-aware closed form.
  run_power_test("OneStepUpdatePlanted.SamplerThatDropsTheJumps", kCheckAlpha, 5103,
                 {"update matches closed form"}, [](std::uint64_t seed, Checks& checks) {
                   const OneStepCase c = one_step_case(1);
                   const OneStepProblem p = problem_of(c);
                   const IterationResult r = one_iteration(p, c.law, kOneStepSamples, seed, 0, false);
                   checks.check("update matches closed form",
                                clt_result(r.controls.col(0) - p.u, expected_one_step(p, c.law), kOneStepSamples));
                 });
}

TEST(OneStepUpdatePlanted, CombinedNoiseAgainstTheBrownianClosedForm) {
  // The reference's default (combined η in q̃ and δu, Algorithm 1) run where the brownian
  // closed form applies (case IsBrownianWithJumps): the two modes' expected updates differ.
  run_power_test("OneStepUpdatePlanted.CombinedNoiseAgainstTheBrownianClosedForm", kCheckAlpha, 5104,
                 {"update matches closed form"}, [](std::uint64_t seed, Checks& checks) {
                   const OneStepCase c = one_step_case(5);
                   const OneStepProblem p = problem_of(c);
                   OneStepProblem planted = p;
                   planted.importance_noise = ImportanceNoise::combined;
                   const IterationResult r = one_iteration(planted, c.law, kOneStepSamples, seed);
                   const ExpectedUpdate e = expected_one_step(p, c.law), alt = expected_one_step(planted, c.law);
                   TestResult t = clt_result(r.controls.col(0) - p.u, e, kOneStepSamples);
                   // design: the statistic's non-centrality M (μ_c − μ_b)ᵀ V_b⁻¹ (μ_c − μ_b)
                   ExpectedUpdate shifted = e;
                   shifted.mean_shift = alt.mean_shift;
                   std::ostringstream s;
                   s << "; design non-centrality " << clt_chi_square(e.mean_shift, shifted, kOneStepSamples)
                     << " (combined closed form " << alt.mean_shift.transpose() << ")";
                   t.detail += s.str();
                   checks.check("update matches closed form", t);
                 });
}

// --- Stochastic-gradient iteration with Robbins–Monro steps ----------------------------------
//
// Scalar problem: x₁ = x₀ + u Δt + δ Δt (G = 1, A = 0), φ = ½ q_f x₁², prior δ ~ N(0, Σ₀),
// Σ₀ = cσ_D²/Δt = 1, κ = M²WΣ₀ = 1 (M = Δt, W = q_f/λ). Optimum μ* = −x₀/Δt = −10. The expected
// map is e ← (1 − α_k t) e with t = κ/(1 + κ) = ½, plus noise of variance v(μ)/M per step
// (closed form). With α_k = α₀/(1 + k/k₀), α₀ = 1, k₀ = 10 (Σα = ∞, Σα² < ∞, α₀k₀t = 5 > ½):
// the mean error d_k = Π(1 − α_j t) e₀ falls like k^{−5} and the variance
// V_{k+1} = (1 − α_k t)² V_k + α_k² v/M like 1/k, the Robbins–Monro rate. R independent chains:
// Σ_r e_{r,k}² / (d_k² + V_k) is compared with χ²_R (upper tail at k = 1, 10: "error below a
// bound"; both tails at k = 100, 1000: "rate consistent with theory").
namespace {

constexpr int kChains = 16, kChainSamples = 16, kIterations = 1000;

OneStepProblem scalar_problem() {
  OneStepProblem p;
  p.A = Matrix::Zero(1, 1);
  p.G = Matrix::Identity(1, 1);
  p.Q_final = Matrix::Constant(1, 1, 100.0);
  p.x0 = Vector::Ones(1);
  p.dt = 0.1;
  p.lambda = 1.0;
  p.exploration = 1.0;
  p.sigma_d = Matrix::Constant(1, 1, 0.1);
  p.sigma_j = Matrix::Constant(1, 1, 1.0);
  p.u = Vector::Constant(1, -9.0);  // e₀ = 1 (one prior standard deviation)
  return p;
}

struct Theory {
  std::vector<double> mean, variance;  // d_k and V_k for k = 0..K
};

Theory sg_theory(const StepSizeSchedule& schedule) {
  OneStepProblem p = scalar_problem();
  const double mu_star = -10.0;
  Theory th;
  double d = p.u[0] - mu_star, v = 0;
  th.mean.push_back(d);
  th.variance.push_back(0);
  for (int k = 0; k < kIterations; ++k) {
    p.u[0] = mu_star + d;
    const ExpectedUpdate e = expected_one_step(p, UpdateLaw::stochastic_gradient);
    const double a = schedule.at(k);
    const double t = -e.mean_shift[0] / d;  // slope of the expected map at the mean path
    v = (1 - a * t) * (1 - a * t) * v + a * a * e.asymptotic_covariance(0, 0) / kChainSamples;
    d = d + a * e.mean_shift[0];
    th.mean.push_back(d);
    th.variance.push_back(v);
  }
  return th;
}

void sg_chains(std::uint64_t seed, Checks& checks, const StepSizeSchedule& schedule, const StepSizeSchedule& theory_schedule) {
  const OneStepProblem p = scalar_problem();
  const LinearSystem system = system_of(p);
  const Theory th = sg_theory(theory_schedule);
  std::vector<double> sq(kIterations + 1, 0.0);
  for (int r = 0; r < kChains; ++r) {
    const reference::Sampler sampler = sampler_of(system, p, kChainSamples, fresh_seed(seed, 1000 + r));
    ControlSequence mu(p.u);
    for (int k = 0; k < kIterations; ++k) {
      mu = reference::optimize_control_sequence(system, sampler, UpdateLaw::stochastic_gradient, schedule.at(k), p.x0, mu,
                                                static_cast<std::uint64_t>(k)).controls;
      const double e = mu(0, 0) + 10.0;
      sq[static_cast<std::size_t>(k + 1)] += e * e;
    }
  }
  for (int k : {1, 10, 100, 1000}) {
    // At k = 1, 10 the check is a bound ("error below a bound") and allows for the finite-M
    // terms the asymptotic theory omits (SNIS bias and variance, O(1/M) relative): factor
    // 1 + 2/M. Without it 2.1 % of 1000 seeds fell below p = 0.01 at k = 10 (docs/testing.md).
    const double allowance = k <= 10 ? 1.0 + 2.0 / kChainSamples : 1.0;
    const double expected = allowance * (th.mean[static_cast<std::size_t>(k)] * th.mean[static_cast<std::size_t>(k)] +
                                         th.variance[static_cast<std::size_t>(k)]);
    TestResult t;
    t.statistic = sq[static_cast<std::size_t>(k)] / expected;
    t.dof = kChains;
    t.p_value = k <= 10 ? chi_square_upper_p(t.statistic, kChains) : chi_square_two_sided_p(t.statistic, kChains);
    std::ostringstream s;
    s << "mean squared error " << sq[static_cast<std::size_t>(k)] / kChains << " vs theory " << expected
      << " (bias^2 " << th.mean[static_cast<std::size_t>(k)] * th.mean[static_cast<std::size_t>(k)] << ")";
    if (k == 1000)
      s << "; observed rate log10(MSE_1000/MSE_100) = " << std::log10(sq[1000] / sq[100]) << ", theory "
        << std::log10(th.variance[1000] / th.variance[100]);
    t.detail = s.str();
    checks.check("MSE at k = " + std::to_string(k), t);
  }
}

StepSizeSchedule robbins_monro() { return StepSizeSchedule{1.0, 1.0, 10.0}; }

}  // namespace

TEST(SgIteration, RobbinsMonroConvergesAtTheTheoreticalRate) {
  run_statistical_test("SgIteration.RobbinsMonroConvergesAtTheTheoreticalRate", StatisticalBudget{kCheckAlpha, 4, 0},
                       5201, [](std::uint64_t seed, Checks& checks) { sg_chains(seed, checks, robbins_monro(), robbins_monro()); });
}

TEST(SgIterationPlanted, ConstantStepDoesNotConverge) {
  run_power_test("SgIterationPlanted.ConstantStepDoesNotConverge", kCheckAlpha, 5301, {"MSE at k = 1000"},
                 [](std::uint64_t seed, Checks& checks) {
                   sg_chains(seed, checks, StepSizeSchedule{1.0, 0.0, 1.0}, robbins_monro());
                 });
}
TEST(SgIterationPlanted, SummableStepsStopShort) {
  // α_k = 1/(1 + k)²: Σα < ∞ violates Robbins–Monro; the error stalls away from 0.
  run_power_test("SgIterationPlanted.SummableStepsStopShort", kCheckAlpha, 5302, {"MSE at k = 1000"},
                 [](std::uint64_t seed, Checks& checks) {
                   sg_chains(seed, checks, StepSizeSchedule{1.0, 2.0, 1.0}, robbins_monro());
                 });
}

// --- Information-theoretic iteration: fixed point and contraction rate ----------------------
//
// Without jumps the expected IS map is constant (closed_form.hpp): fixed point v*, rate 0.
// (1) A chain of K = 30 iterations (M = 2000) started 1-2 prior standard deviations away: the
// mean of u₁..u_K matches v* with covariance Σ_k V(u_{k−1}) / (M K²). (2) One update from each of
// two nominal controls 8 apart (independent keys, M = 20000): their difference, the slope of the
// expected map times the offset, is 0 within the CLT.
namespace {

constexpr int kIsChain = 30, kIsChainSamples = 2000, kSlopeSamples = 20000;

OneStepProblem is_problem() {
  OneStepProblem p = base_problem();
  p.exploration = 2.0;
  return p;
}

void is_iteration(std::uint64_t seed, Checks& checks, bool planted_sg_weights) {
  OneStepProblem p = is_problem();
  const Vector v_star = gaussian_posterior_control(p);
  const LinearSystem system = system_of(p);
  auto update = [&](const Vector& u, int samples, std::uint64_t k) -> Vector {
    const reference::Sampler sampler = sampler_of(system, p, samples, seed);
    const IterationResult r = reference::optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0,
                                                                   p.x0, ControlSequence(u), k);
    if (!planted_sg_weights) return r.controls.col(0);
    return u + reweighted_shift(r, p.lambda, [](const SampleRollout& s) { return s.state_cost; });
  };
  // (1) fixed point
  Vector u = v_star + Vector::Constant(2, 5.0);
  u[1] = v_star[1] - 5.0;
  Vector sum = Vector::Zero(2);
  Matrix cov = Matrix::Zero(2, 2);
  for (int k = 0; k < kIsChain; ++k) {
    p.u = u;
    cov += expected_one_step(p, UpdateLaw::importance_sampling).asymptotic_covariance / kIsChainSamples;
    u = update(u, kIsChainSamples, static_cast<std::uint64_t>(k));
    sum += u;
  }
  ExpectedUpdate fixed;
  fixed.mean_shift = v_star;
  fixed.asymptotic_covariance = cov / (kIsChain * kIsChain);
  TestResult t1 = clt_result(sum / kIsChain, fixed, 1.0);
  t1.detail = "chain mean vs fixed point v*: " + t1.detail;
  checks.check("chain mean is the fixed point", t1);
  // (2) slope 0
  Vector ua = v_star, ub = v_star;
  ua[0] -= 4.0;
  ub[0] += 4.0;
  p.u = ua;
  const ExpectedUpdate ea = expected_one_step(p, UpdateLaw::importance_sampling);
  p.u = ub;
  const ExpectedUpdate eb = expected_one_step(p, UpdateLaw::importance_sampling);
  const Vector diff = update(ub, kSlopeSamples, 1000) - update(ua, kSlopeSamples, 1001);
  ExpectedUpdate zero;
  zero.mean_shift = Vector::Zero(2);
  zero.asymptotic_covariance = (ea.asymptotic_covariance + eb.asymptotic_covariance) / kSlopeSamples;
  TestResult t2 = clt_result(diff, zero, 1.0);
  std::ostringstream s;
  s << "T(u_b) - T(u_a) for u_b - u_a = (8, 0): slope column " << (diff / 8.0).transpose() << " (theory 0); ";
  t2.detail = s.str() + t2.detail;
  checks.check("expected map has slope 0", t2);
}

}  // namespace

TEST(IsIteration, FixedPointAndContractionRate) {
  run_statistical_test("IsIteration.FixedPointAndContractionRate", StatisticalBudget{kCheckAlpha, 2, 0}, 5401,
                       [](std::uint64_t seed, Checks& checks) { is_iteration(seed, checks, false); });
}

TEST(IsIterationPlanted, WithoutTheImportanceTermsTheMapHasASlope) {
  run_power_test("IsIterationPlanted.WithoutTheImportanceTermsTheMapHasASlope", kCheckAlpha, 5501,
                 {"expected map has slope 0"}, [](std::uint64_t seed, Checks& checks) { is_iteration(seed, checks, true); });
}
