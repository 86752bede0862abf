#include "mppi_jump/cartpole.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "mppi_jump/elementary.hpp"

namespace mppi_jump {

CartPole::CartPole(CartPoleParameters parameters) : parameters_(parameters) {}

double angle_from_upright(double theta) {
  return std::remainder(theta - std::numbers::pi, 2.0 * std::numbers::pi);
}

// f(x) of Eq. (4): the cart pole's accelerations with F = 0
Vector CartPole::drift(const Vector& x) const {
  const auto& p = parameters_;
  const auto [s, c] = elementary::sincos(x[2]);
  const double w = x[3];
  const double d = p.cart_mass + p.pole_mass * s * s;
  Vector f(4);
  f << x[1], p.pole_mass * s * (p.pole_length * w * w + p.gravity * c) / d, w,
      (-p.pole_mass * p.pole_length * w * w * c * s - (p.cart_mass + p.pole_mass) * p.gravity * s) /
          (p.pole_length * d);
  return f;
}

// G(x) of Eq. (4): how the force enters the accelerations
Matrix CartPole::control_matrix(const Vector& x) const {
  const auto& p = parameters_;
  const auto [s, c] = elementary::sincos(x[2]);
  const double d = p.cart_mass + p.pole_mass * s * s;
  Matrix G(4, 1);
  G << 0.0, 1.0 / d, 0.0, -c / (p.pole_length * d);
  return G;
}

double CartPole::state_cost(const Vector& x) const {
  const auto& p = parameters_;
  const double up = 1.0 + elementary::sincos(x[2]).cos;  // 0 upright, 2 hanging
  return p.weight_position * x[0] * x[0] + p.weight_velocity * x[1] * x[1] +
         p.weight_angle * up * up + p.weight_angular_velocity * x[3] * x[3];
}

double CartPole::terminal_cost(const Vector& x) const {
  return parameters_.terminal_weight * state_cost(x);
}

Vector CartPole::control_lower() const { return Vector::Constant(1, -parameters_.force_limit); }
Vector CartPole::control_upper() const { return Vector::Constant(1, parameters_.force_limit); }

Vector CartPole::default_initial_state() const { return Vector::Zero(4); }  // hanging, at rest

TaskOutcome CartPole::evaluate_task(const Matrix& states, double dt) const {
  const Eigen::Index T = states.cols() - 1;
  const Eigen::Index window = static_cast<Eigen::Index>(std::ceil(parameters_.success_window / dt));
  if (T < window) return {false, "episode shorter than the success window"};
  // The last step outside the upright band: the pole stays up from the step after it.
  Eigen::Index last_outside = -1;
  for (Eigen::Index t = 0; t <= T; ++t)
    if (std::abs(angle_from_upright(states(2, t))) > parameters_.success_angle) last_outside = t;
  char text[160];
  if (last_outside < T - window) {
    std::snprintf(text, sizeof text, "swung up: within %.2f rad of upright from t = %.2f s to the end (%.2f s)",
                  parameters_.success_angle, (last_outside + 1) * dt, T * dt);
    return {true, text};
  }
  double worst = 0;
  for (Eigen::Index t = T - window; t <= T; ++t)
    worst = std::max(worst, std::abs(angle_from_upright(states(2, t))));
  std::snprintf(text, sizeof text, "not upright at the end: %.2f rad from upright within the final %.2f s",
                worst, parameters_.success_window);
  return {false, text};
}

std::vector<std::string> CartPole::state_names() const { return {"x", "x_dot", "theta", "theta_dot"}; }

}  // namespace mppi_jump
