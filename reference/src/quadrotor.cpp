#include "mppi_jump/quadrotor.hpp"

#include <cmath>

#include "mppi_jump/physics/reference_scalar.hpp"

namespace mppi_jump {

namespace {
using Model = physics::QuadrotorModel<physics::ReferenceScalar>;
// Layout of the 13 states.
constexpr int P = Model::P, Q = Model::Q;

physics::QuadrotorModelParameters model_parameters_of(const QuadrotorParameters& p) {
  return {p.mass, p.time_constant, p.gravity, {p.target.x(), p.target.y(), p.target.z()}, p.weight_position,
          p.weight_velocity, p.weight_attitude, p.weight_rate, p.floor_penalty, p.terminal_weight};
}
}  // namespace

Quadrotor::Quadrotor(QuadrotorParameters parameters)
    : parameters_(parameters), model_(model_parameters_of(parameters)) {}

// f(x) of Eq. (4), from the physics template (the kernels run the same source on SIMD lanes)
Vector Quadrotor::drift(const Vector& s) const {
  const Model model{model_};
  Model::Local local;
  model.prepare(s.data(), local);
  Vector f(Model::n);
  model.drift(s.data(), local, f.data());
  return f;
}

// G(x) of Eq. (4)
Matrix Quadrotor::control_matrix(const Vector& s) const {
  const Model model{model_};
  Model::Local local;
  model.prepare(s.data(), local);
  Matrix G = Matrix::Zero(Model::n, Model::m);
  model.control_matrix(s.data(), local, G.data());
  return G;
}

// q(x) of Eq. (3)
double Quadrotor::state_cost(const Vector& s) const {
  const Model model{model_};
  Model::Local local;
  model.prepare(s.data(), local);
  return model.state_cost(s.data(), local);
}

// φ(x) of Eq. (1)
double Quadrotor::terminal_cost(const Vector& s) const { return Model{model_}.terminal_cost(s.data()); }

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

void Quadrotor::normalize_state(Vector& s) const { Model{model_}.normalize_state(s.data()); }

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
