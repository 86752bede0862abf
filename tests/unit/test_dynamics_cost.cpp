// Euler–Maruyama steps, the combined noise, and the importance-sampled cost, by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/cost.hpp"
#include "mppi_jump/dynamics.hpp"
#include "mppi_jump/linear.hpp"
#include "mppi_jump/validation.hpp"

using namespace mppi_jump;
using namespace mppi_jump::reference;

namespace {

LinearSystem small_linear_system() {
  LinearSystemMatrices m;
  m.A = (Matrix(2, 2) << 0.0, 1.0, -2.0, -0.5).finished();
  m.G = (Matrix(2, 1) << 0.0, 1.0).finished();
  m.B = (Matrix(2, 1) << 0.0, 2.0).finished();   // B = 2G: K = B⁺G = ½
  m.H = (Matrix(2, 1) << 0.0, 3.0).finished();   // J = B⁺H = 3/2
  m.Q = Matrix::Identity(2, 2);
  m.Q_final = 2.0 * Matrix::Identity(2, 2);
  m.x0 = (Vector(2) << 1.0, -1.0).finished();
  return LinearSystem(m);
}

StepNoise step_noise(double eps, bool jump, double mark) {
  return {Vector::Constant(1, eps), jump, Vector::Constant(1, jump ? mark : 0.0)};
}

}  // namespace

TEST(EulerMaruyama, HandComputedStepWithAndWithoutJump) {
  const LinearSystem sys = small_linear_system();
  const Vector x = sys.matrices().x0;  // (1, −1)
  const Vector u = Vector::Constant(1, 0.5);
  const double dt = 0.04;
  // drift: A x + G u = (−1, −2 + 0.5 + 0.5) = (−1, −1)
  Vector expected(2);
  expected << 1.0 - 1.0 * dt, -1.0 - 1.0 * dt + 2.0 * 0.3 * std::sqrt(dt);
  EXPECT_NEAR((euler_maruyama_jump_step(sys, x, u, step_noise(0.3, false, 0), dt, JumpScaling::algorithm1) - expected).norm(), 0, 1e-15);
  // A jump of mark 0.7 adds H·0.7·√Δt (Algorithm 1) or H·0.7 (Eq. 2).
  Vector alg1 = expected, sde = expected, per_dt = expected;
  alg1[1] += 3.0 * 0.7 * std::sqrt(dt);
  sde[1] += 3.0 * 0.7;
  per_dt[1] += 3.0 * 0.7 * dt;  // the `dt` reading: H·0.7·Δt
  EXPECT_NEAR((euler_maruyama_jump_step(sys, x, u, step_noise(0.3, true, 0.7), dt, JumpScaling::dt) - per_dt).norm(), 0, 1e-15);
  EXPECT_NEAR((euler_maruyama_jump_step(sys, x, u, step_noise(0.3, true, 0.7), dt, JumpScaling::algorithm1) - alg1).norm(), 0, 1e-15);
  EXPECT_NEAR((euler_maruyama_jump_step(sys, x, u, step_noise(0.3, true, 0.7), dt, JumpScaling::sde) - sde).norm(), 0, 1e-15);
}

TEST(CombinedNoise, IsAlgorithm1SumAndReproducesTheIncrement) {
  const LinearSystem sys = small_linear_system();
  const Vector x = sys.matrices().x0;
  const NoiseChannels ch = sys.noise_channels(x);
  EXPECT_NEAR(ch.control(0, 0), 0.5, 1e-15);
  EXPECT_NEAR(ch.jump(0, 0), 1.5, 1e-15);
  const double dt = 0.01;
  for (JumpScaling scaling : {JumpScaling::algorithm1, JumpScaling::sde, JumpScaling::dt}) {
    const StepNoise n = step_noise(0.2, true, -0.9);
    const Vector eta = combined_noise(ch, n, dt, scaling);
    // B η √Δt is the whole noise increment (H ε_J lies in the range of B here).
    EXPECT_NEAR((sys.matrices().B * eta * std::sqrt(dt) - noise_increment(sys, x, n, dt, scaling)).norm(), 0, 1e-15);
  }
  // With B = H (the cart pole), Algorithm 1's ε_i + ε_j exactly.
  const CartPole cp;
  const NoiseChannels identity = cp.noise_channels(Vector::Zero(4));
  EXPECT_DOUBLE_EQ(combined_noise(identity, step_noise(0.2, true, -0.9), dt, JumpScaling::algorithm1)[0], 0.2 - 0.9);
  EXPECT_DOUBLE_EQ(combined_noise(identity, step_noise(0.2, false, 0), dt, JumpScaling::algorithm1)[0], 0.2);
}

TEST(ImportanceMetric, NoiseCoordinatesMatchPseudoInverseForm) {
  // E1: 𝒢 = GᵀΣ⁺G and ℬ = GᵀΣ⁺B with Σ = B Σ_D Bᵀ equal KᵀΣ_D⁻¹K and KᵀΣ_D⁻¹, K = B⁺G.
  Matrix B(3, 2), sigma_d(2, 2);
  B << 1.0, 0.5, -0.3, 2.0, 0.7, 0.1;
  sigma_d << 0.8, 0.2, 0.2, 0.5;
  const Matrix K = (Matrix(2, 2) << 1.0, -0.5, 0.25, 2.0).finished();
  const Matrix G = B * K;  // columns in the range of B
  const Matrix sigma = B * sigma_d * B.transpose();
  const Matrix sigma_pinv = sigma.completeOrthogonalDecomposition().pseudoInverse();
  const ImportanceMetric g = importance_metric(K, sigma_d.inverse());
  EXPECT_NEAR((g.metric - G.transpose() * sigma_pinv * G).norm(), 0, 1e-11);
  EXPECT_NEAR((g.noise_metric - G.transpose() * sigma_pinv * B).norm(), 0, 1e-11);
  EXPECT_NEAR((g.map - g.metric.inverse() * g.noise_metric).norm(), 0, 1e-12);
  // B = G: the map is the identity (Section IV, after Eq. 49).
  const ImportanceMetric id = importance_metric(Matrix::Identity(2, 2), sigma_d.inverse());
  EXPECT_NEAR((id.map - Matrix::Identity(2, 2)).norm(), 0, 1e-14);
  EXPECT_NEAR((control_cost_matrix(id.metric, 0.5) - 0.5 * sigma_d.inverse()).norm(), 0, 1e-14);  // Eq. 14
  EXPECT_THROW(importance_metric(Matrix::Zero(2, 1), sigma_d.inverse()), NumericalError);
}

TEST(ImportanceSampledCost, HandComputedEq35) {
  // m = p = 1, K = 1, Σ_D = 0.5: 𝒢 = ℬ = 2, R = λ𝒢.
  const ImportanceMetric g = importance_metric(Matrix::Identity(1, 1), Matrix::Constant(1, 1, 2.0));
  const ImportanceParameters p{0.25, 4.0, 0.01};
  const Vector u = Vector::Constant(1, 3.0), eta = Vector::Constant(1, -0.2);
  // q + ½λ·2·9 + λ·3·2·(−0.2)/0.1 + ½λ(1 − ¼)·2·0.04/0.01
  const double expected = 7.0 + 0.5 * 0.25 * 18.0 + 0.25 * 3.0 * 2.0 * -0.2 / 0.1 + 0.5 * 0.25 * 0.75 * 2.0 * 0.04 / 0.01;
  EXPECT_NEAR(importance_sampled_step_cost(7.0, u, eta, g, Matrix::Constant(1, 1, 2.0), p), expected, 1e-13);
  // c = 1 and u = 0: q̃ = q (the importance terms vanish).
  EXPECT_DOUBLE_EQ(importance_sampled_step_cost(7.0, Vector::Zero(1), eta, g, Matrix::Constant(1, 1, 2.0), {0.25, 1.0, 0.01}), 7.0);
  EXPECT_NEAR(control_perturbation(g, eta, 0.01)[0], -0.2 / 0.1, 1e-15);
}

TEST(ControlKlDivergence, HandComputedEq13AndTheControlCostOfEq15) {
  const Matrix U = (Matrix(1, 3) << 1.0, -2.0, 0.5).finished();
  const std::vector<Matrix> metric(3, Matrix::Constant(1, 1, 4.0));  // 𝒢 = Σ_D⁻¹ = 4
  const double kl = control_kl_divergence(U, metric, 0.1);
  EXPECT_NEAR(kl, 0.5 * 4.0 * (1.0 + 4.0 + 0.25) * 0.1, 1e-15);
  // λ D_KL = Σ ½ uᵀ R u Δt with R = λ𝒢 (Eq. 14, 15).
  const double lambda = 0.3;
  const Matrix R = control_cost_matrix(metric[0], lambda);
  double control_cost = 0;
  for (int j = 0; j < 3; ++j) control_cost += 0.5 * R(0, 0) * U(0, j) * U(0, j) * 0.1;
  EXPECT_NEAR(lambda * kl, control_cost, 1e-15);
}
