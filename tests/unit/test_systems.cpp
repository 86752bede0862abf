// The systems of Section VI against independently written equations and hand values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/quadrotor.hpp"

using namespace mppi_jump;

namespace {

// Cart pole from its Lagrangian, solved as M(q) q̈ = τ: an independent formulation.
// q = (x, θ), pendulum bob at (x + l sinθ, −l cosθ).
Eigen::Vector2d lagrangian_accelerations(const CartPoleParameters& p, const Eigen::Vector4d& s, double F) {
  const double th = s[2], w = s[3];
  Eigen::Matrix2d M;
  M << p.cart_mass + p.pole_mass, p.pole_mass * p.pole_length * std::cos(th),
      p.pole_mass * p.pole_length * std::cos(th), p.pole_mass * p.pole_length * p.pole_length;
  Eigen::Vector2d rhs(F + p.pole_mass * p.pole_length * std::sin(th) * w * w,
                      -p.pole_mass * p.gravity * p.pole_length * std::sin(th));
  return M.lu().solve(rhs);
}

}  // namespace

TEST(CartPole, MatchesLagrangianFormulation) {
  CartPoleParameters p;
  p.cart_mass = 1.3;
  p.pole_mass = 0.7;
  p.pole_length = 0.9;
  const CartPole cp(p);
  for (double th : {0.0, 0.4, 1.5707963, 2.5, 3.14159, -2.0, 5.0})
    for (double w : {0.0, -1.7, 3.0})
      for (double F : {0.0, 4.5, -2.0}) {
        Eigen::Vector4d s(0.3, -0.2, th, w);
        const Vector xdot = cp.drift(s) + cp.control_matrix(s) * Vector::Constant(1, F);
        const Eigen::Vector2d acc = lagrangian_accelerations(p, s, F);
        EXPECT_NEAR(xdot[0], -0.2, 1e-15);
        EXPECT_NEAR(xdot[2], w, 1e-15);
        EXPECT_NEAR(xdot[1], acc[0], 1e-12) << "theta " << th << " w " << w << " F " << F;
        EXPECT_NEAR(xdot[3], acc[1], 1e-12) << "theta " << th << " w " << w << " F " << F;
      }
}

TEST(CartPole, HandComputedValues) {
  const CartPole cp;  // m_c = m_p = l = 1, g = 9.81
  // Hanging at rest with F = 2: ẍ = 2 / 1... denominator m_c + m_p sin²0 = 1; θ̈ = −F cos0 / 1 = −2.
  Vector s = Vector::Zero(4);
  Vector a = cp.drift(s) + cp.control_matrix(s) * Vector::Constant(1, 2.0);
  EXPECT_DOUBLE_EQ(a[1], 2.0);
  EXPECT_DOUBLE_EQ(a[3], -2.0);
  // Horizontal pole (θ = π/2), at rest, F = 0: D = 2, ẍ = 0 (cos = 0), θ̈ = −2 g / 2 = −g.
  s << 0, 0, std::numbers::pi / 2, 0;
  a = cp.drift(s);
  EXPECT_NEAR(a[1], 0.0, 1e-14);
  EXPECT_NEAR(a[3], -9.81, 1e-14);
  // Upright at rest is an equilibrium.
  s << 0, 0, std::numbers::pi, 0;
  EXPECT_NEAR(cp.drift(s).norm(), 0.0, 1e-14);
}

TEST(CartPole, CostAndTask) {
  const CartPole cp;
  Vector s = Vector::Zero(4);
  EXPECT_DOUBLE_EQ(cp.state_cost(s), 500.0 * 4.0);  // hanging: (1 + cos 0)² = 4
  s << 1, 2, std::numbers::pi, 3;
  EXPECT_NEAR(cp.state_cost(s), 1 + 4 + 0 + 9, 1e-9);
  EXPECT_NEAR(angle_from_upright(std::numbers::pi + 0.2), 0.2, 1e-15);
  EXPECT_NEAR(angle_from_upright(3 * std::numbers::pi - 0.2), -0.2, 1e-12);
  EXPECT_NEAR(std::abs(angle_from_upright(0.0)), std::numbers::pi, 1e-15);
  // 2 s at dt 0.02 upright: success; one step off by 0.5 rad in the final second: failure.
  Matrix states = Matrix::Zero(4, 101);
  states.row(2).setConstant(std::numbers::pi);
  EXPECT_TRUE(cp.evaluate_task(states, 0.02).success);
  states(2, 90) = std::numbers::pi + 0.5;
  EXPECT_FALSE(cp.evaluate_task(states, 0.02).success);
}

TEST(Quadrotor, HoverIsAnEquilibrium) {
  const Quadrotor quad;
  const Vector s = quad.default_initial_state();
  EXPECT_EQ(quad.control_init(), Vector::Zero(4));  // u_T is measured from hover
  const Vector xdot = quad.drift(s) + quad.control_matrix(s) * quad.control_init();
  EXPECT_NEAR(xdot.norm(), 0.0, 1e-14);
  EXPECT_NEAR(quad.control_lower()[3], -9.81, 1e-15);
  EXPECT_NEAR(quad.control_upper()[3], 36.0 - 9.81, 1e-15);
}

TEST(Quadrotor, MatchesEigenQuaternionKinematics) {
  QuadrotorParameters p;
  p.mass = 1.4;
  p.time_constant = 0.3;
  const Quadrotor quad(p);
  Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()));
  Vector s = Vector::Zero(13);
  s.segment<3>(0) << 1, 2, 3;
  s.segment<3>(3) << -0.5, 0.25, 1.0;
  s[6] = q.w();
  s[7] = q.x();
  s[8] = q.y();
  s[9] = q.z();
  const Eigen::Vector3d omega(0.3, -1.1, 2.0);
  s.segment<3>(10) = omega;
  Vector u(4);
  u << 0.5, -0.4, 0.2, 12.0;
  const Vector xdot = quad.drift(s) + quad.control_matrix(s) * u;
  // ṗ = v
  EXPECT_NEAR((xdot.segment<3>(0) - s.segment<3>(3)).norm(), 0.0, 1e-15);
  // v̇ = (T/m) R(q) e₃ − g e₃, R from Eigen
  const double thrust = u[3] + p.mass * p.gravity;  // u_T is thrust minus hover thrust
  const Eigen::Vector3d vdot = thrust / p.mass * q.toRotationMatrix().col(2) - Eigen::Vector3d(0, 0, p.gravity);
  EXPECT_NEAR((xdot.segment<3>(3) - vdot).norm(), 0.0, 1e-13);
  // q̇ = ½ q ⊗ (0, ω), product from Eigen
  const Eigen::Quaterniond prod = q * Eigen::Quaterniond(0, omega.x(), omega.y(), omega.z());
  EXPECT_NEAR(xdot[6], 0.5 * prod.w(), 1e-15);
  EXPECT_NEAR(xdot[7], 0.5 * prod.x(), 1e-15);
  EXPECT_NEAR(xdot[8], 0.5 * prod.y(), 1e-15);
  EXPECT_NEAR(xdot[9], 0.5 * prod.z(), 1e-15);
  // ω̇ = (u_ω − ω)/τ
  EXPECT_NEAR((xdot.segment<3>(10) - (u.head<3>() - omega) / p.time_constant).norm(), 0.0, 1e-14);
}

TEST(Quadrotor, RenormalisesAndJudgesTheTask) {
  const Quadrotor quad;
  Vector s = quad.default_initial_state();
  s.segment<4>(6) << 2, 0, 0, 0;
  quad.normalize_state(s);
  EXPECT_DOUBLE_EQ(s[6], 1.0);
  Matrix states = quad.default_initial_state().replicate(1, 10);
  states.col(9).segment<3>(0) = quad.parameters().target + Eigen::Vector3d(0.1, 0, 0);
  EXPECT_TRUE(quad.evaluate_task(states, 0.01).success);
  states(2, 4) = -0.1;  // below the floor once: a crash
  EXPECT_FALSE(quad.evaluate_task(states, 0.01).success);
}
