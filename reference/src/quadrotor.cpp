#include "mppi_jump/quadrotor.hpp"

#include <cmath>

namespace mppi_jump {

namespace {
// Layout of the 13 states.
constexpr int P = 0, V = 3, Q = 6, W = 10;

// R(q) e₃ for q = (w, x, y, z): the body z axis in the world frame.
Eigen::Vector3d body_z(const Vector& s) {
  const double w = s[Q], x = s[Q + 1], y = s[Q + 2], z = s[Q + 3];
  return {2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)};
}
}  // namespace

Quadrotor::Quadrotor(QuadrotorParameters parameters) : parameters_(parameters) {}

// f(x) of Eq. (4): ṗ = v, v̇ = g (R(q) e₃ − e₃) (hover thrust), q̇ = ½ q ⊗ (0, ω), ω̇ = −ω/τ
Vector Quadrotor::drift(const Vector& s) const {
  Vector f = Vector::Zero(13);
  f.segment<3>(P) = s.segment<3>(V);
  f.segment<3>(V) = parameters_.gravity * (body_z(s) - Eigen::Vector3d::UnitZ());
  const double w = s[Q], x = s[Q + 1], y = s[Q + 2], z = s[Q + 3];
  const double a = s[W], b = s[W + 1], c = s[W + 2];
  // Hamilton product q ⊗ (0, ω)
  f[Q] = 0.5 * (-x * a - y * b - z * c);
  f[Q + 1] = 0.5 * (w * a + y * c - z * b);
  f[Q + 2] = 0.5 * (w * b + z * a - x * c);
  f[Q + 3] = 0.5 * (w * c + x * b - y * a);
  f.segment<3>(W) = -s.segment<3>(W) / parameters_.time_constant;
  return f;
}

// G(x) of Eq. (4): rates through ω̇ = u_ω/τ, thrust from hover through v̇ = (u_T/m) R(q) e₃
Matrix Quadrotor::control_matrix(const Vector& s) const {
  Matrix G = Matrix::Zero(13, 4);
  G.block<3, 3>(W, 0) = Eigen::Matrix3d::Identity() / parameters_.time_constant;
  G.block<3, 1>(V, 3) = body_z(s) / parameters_.mass;
  return G;
}

double Quadrotor::state_cost(const Vector& s) const {
  const auto& p = parameters_;
  double cost = p.weight_position * (s.segment<3>(P) - p.target).squaredNorm() +
                p.weight_velocity * s.segment<3>(V).squaredNorm() +
                p.weight_attitude * s.segment<3>(Q + 1).squaredNorm() +
                p.weight_rate * s.segment<3>(W).squaredNorm();
  if (s[P + 2] < 0) cost += p.floor_penalty;
  return cost;
}

double Quadrotor::terminal_cost(const Vector& s) const {
  return parameters_.terminal_weight * state_cost(s);
}

Vector Quadrotor::control_lower() const {
  Vector lo(4);
  lo << -parameters_.rate_limit, -parameters_.rate_limit, -parameters_.rate_limit,
      -parameters_.mass * parameters_.gravity;
  return lo;
}

Vector Quadrotor::control_upper() const {
  Vector hi(4);
  hi << parameters_.rate_limit, parameters_.rate_limit, parameters_.rate_limit,
      parameters_.thrust_max - parameters_.mass * parameters_.gravity;
  return hi;
}

Vector Quadrotor::default_initial_state() const {
  Vector s = Vector::Zero(13);
  s.segment<3>(P) = parameters_.start;
  s[Q] = 1.0;
  return s;
}

void Quadrotor::normalize_state(Vector& s) const {
  const double norm = s.segment<4>(Q).norm();
  if (norm > 0) s.segment<4>(Q) /= norm;
}

TaskOutcome Quadrotor::evaluate_task(const Matrix& states, double /*dt*/) const {
  for (Eigen::Index t = 0; t < states.cols(); ++t)
    if (states(P + 2, t) < 0)
      return {false, "crashed (z < 0) at step " + std::to_string(t)};
  const double distance = (states.col(states.cols() - 1).segment<3>(P) - parameters_.target).norm();
  if (distance <= parameters_.success_radius)
    return {true, "final distance to target " + std::to_string(distance) + " m"};
  return {false, "final distance to target " + std::to_string(distance) + " m"};
}

std::vector<std::string> Quadrotor::state_names() const {
  return {"px", "py", "pz", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "wx", "wy", "wz"};
}

}  // namespace mppi_jump
