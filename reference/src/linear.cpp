#include "mppi_jump/linear.hpp"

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

NoiseChannels LinearSystem::noise_channels(const Vector&) const { return channels_; }

TaskOutcome LinearSystem::evaluate_task(const Matrix& states, double) const {
  const double final_norm = states.col(states.cols() - 1).norm();
  return {final_norm < 0.1 * std::max(1.0, m_.x0.norm()), "final |x| " + std::to_string(final_norm)};
}

}  // namespace mppi_jump
