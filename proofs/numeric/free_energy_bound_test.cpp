// Eq. (5), (7)-(11), (16)-(19), (21) on random finite sample spaces, and erratum E11.
//
// On a space of K trajectories, P and Q are probability vectors and dP/dQ = p/q exactly, so the
// claims of Section III can be checked by exact enumeration (no sampling error): the bound
// λF ≤ E_Q[S] + λ KL(Q‖P) (Eq. 11), its gap λ KL(Q‖Q*), equality at Q* (Eq. 16-17), and the
// decomposition of KL(Q*‖Q) (Eq. 19, 21). Fixed seed; 2000 random (P, Q, S, λ) draws.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using Vec = std::vector<double>;

struct Space {
  Vec p, q, s;
  double lambda;
};

Vec random_simplex(std::mt19937_64& rng, int k) {
  std::gamma_distribution<double> gamma(0.7, 1.0);  // Dirichlet(0.7): includes near-degenerate
  Vec v(k);
  double sum = 0;
  for (auto& x : v) sum += (x = gamma(rng) + 1e-12);
  for (auto& x : v) x /= sum;
  return v;
}

Space random_space(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> size(2, 24);
  std::uniform_real_distribution<double> cost(-5.0, 20.0);
  std::uniform_real_distribution<double> loglam(std::log(0.05), std::log(20.0));
  const int k = size(rng);
  Space sp{random_simplex(rng, k), random_simplex(rng, k), Vec(k), std::exp(loglam(rng))};
  for (auto& x : sp.s) x = cost(rng);
  return sp;
}

double expect(const Vec& prob, const Vec& v) {
  double e = 0;
  for (size_t i = 0; i < prob.size(); ++i) e += prob[i] * v[i];
  return e;
}

double kl(const Vec& a, const Vec& b) {  // Eq. (7)
  double e = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i] > 0) e += a[i] * std::log(a[i] / b[i]);
  return e;
}

/// Eq. (5) by log-sum-exp: F = −log E_P[exp(−S/λ)].
double free_energy(const Space& sp) {
  double hi = -INFINITY;
  for (size_t i = 0; i < sp.p.size(); ++i) hi = std::max(hi, -sp.s[i] / sp.lambda);
  double z = 0;
  for (size_t i = 0; i < sp.p.size(); ++i) z += sp.p[i] * std::exp(-sp.s[i] / sp.lambda - hi);
  return -(hi + std::log(z));
}

/// Eq. (17): Q* = P exp(−S/λ) / E_P[exp(−S/λ)].
Vec optimal_measure(const Space& sp) {
  const double f = free_energy(sp);
  Vec qs(sp.p.size());
  for (size_t i = 0; i < qs.size(); ++i) qs[i] = sp.p[i] * std::exp(-sp.s[i] / sp.lambda + f);
  return qs;
}

constexpr int kDraws = 2000;

TEST(FreeEnergy, Eq08ChangeOfMeasureIsExact) {
  std::mt19937_64 rng(20240601);
  for (int d = 0; d < kDraws; ++d) {
    Space sp = random_space(rng);
    Vec w(sp.p.size());
    for (size_t i = 0; i < w.size(); ++i) w[i] = std::exp(-sp.s[i] / sp.lambda) * sp.p[i] / sp.q[i];
    Vec e(sp.p.size());
    for (size_t i = 0; i < e.size(); ++i) e[i] = std::exp(-sp.s[i] / sp.lambda);
    const double lhs = expect(sp.p, e), rhs = expect(sp.q, w);
    ASSERT_NEAR(lhs, rhs, 1e-12 * std::max(1.0, std::abs(lhs)));
  }
}

TEST(FreeEnergy, Eq11BoundHoldsAndGapIsKlToOptimal) {
  std::mt19937_64 rng(7);
  for (int d = 0; d < kDraws; ++d) {
    Space sp = random_space(rng);
    const double lhs = sp.lambda * free_energy(sp);
    const double rhs = expect(sp.q, sp.s) + sp.lambda * kl(sp.q, sp.p);  // Eq. (11)
    const double scale = 1e-10 * (1 + std::abs(lhs) + std::abs(rhs));
    ASSERT_LE(lhs, rhs + scale) << "draw " << d;
    // gap = λ KL(Q‖Q*) (proofs/symbolic/eq05_17_free_energy_E11.py, step_eq11_gap...)
    ASSERT_NEAR(rhs - lhs, sp.lambda * kl(sp.q, optimal_measure(sp)), scale) << "draw " << d;
  }
}

TEST(FreeEnergy, Eq16Eq17EqualityAtOptimalMeasure) {
  std::mt19937_64 rng(11);
  for (int d = 0; d < kDraws; ++d) {
    Space sp = random_space(rng);
    const Vec qs = optimal_measure(sp);
    double total = 0;
    for (double x : qs) total += x;
    ASSERT_NEAR(total, 1.0, 1e-12);  // Eq. (17) is normalised
    const double lhs = sp.lambda * free_energy(sp);
    const double at_opt = expect(qs, sp.s) + sp.lambda * kl(qs, sp.p);
    ASSERT_NEAR(lhs, at_opt, 1e-9 * (1 + std::abs(lhs)));  // Eq. (16): the inf is attained
  }
}

TEST(FreeEnergy, Eq16NoMeasureBeatsOptimal) {
  // Perturb Q* in random directions: the objective of Eq. (16) never drops below λF.
  std::mt19937_64 rng(13);
  std::normal_distribution<double> n01;
  for (int d = 0; d < 200; ++d) {
    Space sp = random_space(rng);
    const Vec qs = optimal_measure(sp);
    const double floor = sp.lambda * free_energy(sp);
    for (int t = 0; t < 20; ++t) {
      Vec q(qs.size());
      double sum = 0;
      for (size_t i = 0; i < q.size(); ++i) sum += (q[i] = qs[i] * std::exp(0.3 * n01(rng)));
      for (auto& x : q) x /= sum;
      ASSERT_GE(expect(q, sp.s) + sp.lambda * kl(q, sp.p), floor - 1e-10 * (1 + std::abs(floor)));
    }
  }
}

TEST(FreeEnergy, E11PrintedSignOfEq10ViolatesTheBound) {
  // E11: the printed first line of Eq. (10), E_Q[S + λ log dP/dQ] = E_Q[S] − λ KL(Q‖P), is not an
  // upper bound of λF: for some draws it falls below λF, which Eq. (9) forbids. The corrected
  // E_Q[S + λ log dQ/dP] never does (Eq11BoundHoldsAndGapIsKlToOptimal).
  std::mt19937_64 rng(17);
  int violations = 0;
  for (int d = 0; d < kDraws; ++d) {
    Space sp = random_space(rng);
    Vec printed(sp.p.size());
    for (size_t i = 0; i < printed.size(); ++i)
      printed[i] = sp.s[i] + sp.lambda * std::log(sp.p[i] / sp.q[i]);
    if (expect(sp.q, printed) < sp.lambda * free_energy(sp) - 1e-9) ++violations;
  }
  EXPECT_GT(violations, kDraws / 10) << "the printed sign should break Jensen's bound often";
}

TEST(FreeEnergy, Eq19Eq21KlDecomposition) {
  std::mt19937_64 rng(19);
  for (int d = 0; d < kDraws; ++d) {
    Space sp = random_space(rng);
    const Vec qs = optimal_measure(sp);
    const double f = free_energy(sp);  // −log E_P[exp(−S/λ)]
    Vec inside(qs.size());
    for (size_t i = 0; i < qs.size(); ++i)  // −S/λ − log E_P[exp(−S/λ)] + D, D = log dP/dQ
      inside[i] = -sp.s[i] / sp.lambda + f + std::log(sp.p[i] / sp.q[i]);
    const double k = kl(qs, sp.q);
    ASSERT_GE(k, -1e-12);  // Eq. (18)'s objective is a divergence
    ASSERT_NEAR(k, expect(qs, inside), 1e-9 * (1 + std::abs(k)));
  }
}

}  // namespace
