#include "mppi_jump/cartpole.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "mppi_jump/physics/reference_scalar.hpp"

namespace mppi_jump {

CartPole::CartPole(CartPoleParameters parameters) : parameters_(parameters) {}

double angle_from_upright(double theta) {
  return std::remainder(theta - std::numbers::pi, 2.0 * std::numbers::pi);
}

namespace {
using Model = physics::CartPoleModel<physics::ReferenceScalar>;
}  // namespace

// f(x) of Eq. (4), from the physics template (the kernels run the same source on SIMD lanes)
Vector CartPole::drift(const Vector& x) const {
  const Model model{parameters_};
  Model::Local local;
  model.prepare(x.data(), local);
  Vector f(Model::n);
  model.drift(x.data(), local, f.data());
  return f;
}

// G(x) of Eq. (4)
Matrix CartPole::control_matrix(const Vector& x) const {
  const Model model{parameters_};
  Model::Local local;
  model.prepare(x.data(), local);
  Matrix G = Matrix::Zero(Model::n, Model::m);
  model.control_matrix(x.data(), local, G.data());
  return G;
}

// q(x) of Eq. (3)
double CartPole::state_cost(const Vector& x) const {
  const Model model{parameters_};
  Model::Local local;
  model.prepare(x.data(), local);
  return model.state_cost(x.data(), local);
}

// φ(x) of Eq. (1)
double CartPole::terminal_cost(const Vector& x) const { return Model{parameters_}.terminal_cost(x.data()); }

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
