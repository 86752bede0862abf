// Erratum E5 (Eq. 30-31): pulling 𝒢⁻¹ℬ out of the expectation.
//
// Eq. (31) moves 𝒢(x_{t_j})⁻¹ℬ(x_{t_j}) in front of the weighted mean, calling it deterministic;
// x_{t_j} is random for j > 0. On M weighted samples of x_j (1-D state, G = g constant,
// B(x) state dependent, Σ = B Σ_D Bᵀ) we compare three estimators of the bracket of Eq. (31):
//   eq30    (Σ w 𝒢(x))⁻¹ (Σ w ℬ(x) ε)/√Δt    the exact minimiser of Eq. (29) under the weights
//   pulled  𝒢(x̄)⁻¹ℬ(x̄) (Σ w ε)/√Δt           Eq. (31) as printed, map at the nominal state x̄
//   inside  Σ w 𝒢(x)⁻¹ℬ(x) ε /√Δt             what reference/ implements (docs/errata.md E5)
// They agree when the map does not depend on the state (B constant, or B = G: 𝒢⁻¹ℬ = I) and
// at j = 0 (every sample at x_0); they differ when it does.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

struct Estimates {
  double eq30, pulled, inside;
};

template <class BFun, class GFun>
Estimates estimate(const std::vector<double>& x, const std::vector<double>& w,
                   const std::vector<double>& eps, double nominal, BFun B, GFun G, double sigma2,
                   double dt) {
  auto calG = [&](double s) { return G(s) * G(s) / (B(s) * B(s) * sigma2); };
  auto calB = [&](double s) { return G(s) * B(s) / (B(s) * B(s) * sigma2); };
  double wsum = 0, wg = 0, wbe = 0, we = 0, wme = 0;
  for (size_t m = 0; m < x.size(); ++m) {
    wsum += w[m];
    wg += w[m] * calG(x[m]);
    wbe += w[m] * calB(x[m]) * eps[m];
    we += w[m] * eps[m];
    wme += w[m] * calB(x[m]) / calG(x[m]) * eps[m];
  }
  const double r = 1 / std::sqrt(dt);
  return {wbe / wg * r, calB(nominal) / calG(nominal) * we / wsum * r, wme / wsum * r};
}

struct Samples {
  std::vector<double> x, w, eps;
};

Samples draw(int M, double spread, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> cost(0, 5);
  Samples s;
  for (int m = 0; m < M; ++m) {
    s.x.push_back(0.5 + spread * n01(rng));
    s.w.push_back(std::exp(-cost(rng)));
    s.eps.push_back(0.7 * n01(rng));
  }
  return s;
}

constexpr double kSigma2 = 0.5, kDt = 0.02, kNominal = 0.5;

TEST(E5StateDependentMap, PullingOutDiffersWhenTheMapDependsOnState) {
  auto B = [](double x) { return 1.0 + 0.6 * std::sin(2 * x); };
  auto G = [](double) { return 1.0; };
  const Samples s = draw(64, 0.8, 5);
  const Estimates e = estimate(s.x, s.w, s.eps, kNominal, B, G, kSigma2, kDt);
  EXPECT_GT(std::abs(e.pulled - e.inside), 1e-2) << e.pulled << " vs " << e.inside;
  EXPECT_GT(std::abs(e.pulled - e.eq30), 1e-2) << e.pulled << " vs " << e.eq30;
  // the implemented per-sample form is not Eq. (30)'s ratio of weighted means either
  EXPECT_GT(std::abs(e.inside - e.eq30), 1e-3) << e.inside << " vs " << e.eq30;
}

TEST(E5StateDependentMap, AllAgreeWhenTheMapIsConstant) {
  const Samples s = draw(64, 0.8, 6);
  {  // B constant (B ≠ G): 𝒢⁻¹ℬ = B/G, a constant
    auto B = [](double) { return 1.7; };
    auto G = [](double) { return 0.9; };
    const Estimates e = estimate(s.x, s.w, s.eps, kNominal, B, G, kSigma2, kDt);
    EXPECT_NEAR(e.pulled, e.inside, 1e-12);
    EXPECT_NEAR(e.pulled, e.eq30, 1e-12);
  }
  {  // B = G state dependent: 𝒢 depends on x, but 𝒢⁻¹ℬ = I
    auto BG = [](double x) { return 1.0 + 0.6 * std::sin(2 * x); };
    const Estimates e = estimate(s.x, s.w, s.eps, kNominal, BG, BG, kSigma2, kDt);
    EXPECT_NEAR(e.pulled, e.inside, 1e-12);
    EXPECT_NEAR(e.pulled, e.eq30, 1e-12);
  }
}

TEST(E5StateDependentMap, AllAgreeAtTheFirstStep) {
  // j = 0: every sample starts at the measured x_0, so x_{t_0} really is deterministic.
  auto B = [](double x) { return 1.0 + 0.6 * std::sin(2 * x); };
  auto G = [](double) { return 1.0; };
  Samples s = draw(64, 0.0, 7);
  const Estimates e = estimate(s.x, s.w, s.eps, s.x[0], B, G, kSigma2, kDt);
  EXPECT_NEAR(e.pulled, e.inside, 1e-12);
  EXPECT_NEAR(e.pulled, e.eq30, 1e-12);
}

}  // namespace
