#include "mppi_jump/linear.hpp"

#include "mppi_jump/physics/reference_scalar.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump {

LinearSystem::LinearSystem(LinearSystemMatrices matrices) : m_(std::move(matrices)) {
  const Eigen::Index n = m_.A.rows();
  if (m_.A.cols() != n) throw InvalidSetting("A", "must be square");
  if (m_.G.rows() != n || m_.B.rows() != n || m_.H.rows() != n)
    throw InvalidSetting("G/B/H", "must have as many rows as A");
  if (m_.Q.rows() != n || m_.Q.cols() != n) throw InvalidSetting("Q", "must be n x n");
  if (m_.Q_final.rows() != n || m_.Q_final.cols() != n) throw InvalidSetting("Q_final", "must be n x n");
  if (m_.x0.size() != n) throw InvalidSetting("x0", "must have n components");
  channels_ = System::noise_channels(m_.x0);  // constant matrices: factorise B once
}

physics::LinearParameters LinearSystem::physics_parameters() const {
  return {static_cast<int>(m_.A.rows()), static_cast<int>(m_.G.cols()), static_cast<int>(m_.B.cols()),
          static_cast<int>(m_.H.cols()), m_.A.data(), m_.G.data(), m_.B.data(), m_.H.data(), m_.Q.data(),
          m_.Q_final.data()};
}

namespace {
using Model = physics::LinearModel<physics::ReferenceScalar>;
}  // namespace

// f(x) = A x of Eq. (4), from the physics template (the kernels run the same source on lanes):
// the operations of Eigen's A * x, in its order.
Vector LinearSystem::drift(const Vector& x) const {
  Vector f(m_.A.rows());
  Model{physics_parameters()}.drift(x.data(), f.data());
  return f;
}

// q(x) = ½ xᵀQx of Eq. (3), as Eigen's 0.5 * x.dot(Q * x)
double LinearSystem::state_cost(const Vector& x) const { return Model{physics_parameters()}.state_cost(x.data()); }

// φ(x) = ½ xᵀQ_f x of Eq. (1)
double LinearSystem::terminal_cost(const Vector& x) const {
  return Model{physics_parameters()}.terminal_cost(x.data());
}

NoiseChannels LinearSystem::noise_channels(const Vector&) const { return channels_; }

TaskOutcome LinearSystem::evaluate_task(const Matrix& states, double) const {
  const double final_norm = states.col(states.cols() - 1).norm();
  return {final_norm < 0.1 * std::max(1.0, m_.x0.norm()), "final |x| " + std::to_string(final_norm)};
}

}  // namespace mppi_jump
