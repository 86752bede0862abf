#include "mppi_jump/system.hpp"

#include <limits>

namespace mppi_jump {

NoiseChannels noise_channels_of(const Matrix& G, const Matrix& B, const Matrix& H) {
  // K = B⁺G, J = B⁺H by a rank-revealing factorisation of B (docs/errata.md E1).
  const Eigen::CompleteOrthogonalDecomposition<Matrix> b(B);
  return {b.solve(G), b.solve(H)};
}

NoiseChannels System::noise_channels(const Vector& x) const {
  return noise_channels_of(control_matrix(x), diffusion_matrix(x), jump_matrix(x));
}

Vector System::control_lower() const {
  return Vector::Constant(control_dim(), -std::numeric_limits<double>::infinity());
}

Vector System::control_upper() const {
  return Vector::Constant(control_dim(), std::numeric_limits<double>::infinity());
}

Vector System::control_init() const { return Vector::Zero(control_dim()); }

std::vector<std::string> System::state_names() const {
  std::vector<std::string> names;
  for (Eigen::Index i = 0; i < state_dim(); ++i) names.push_back("x" + std::to_string(i));
  return names;
}

NoiseChannels ControlChannelSystem::noise_channels(const Vector&) const {
  const Eigen::Index m = control_dim();
  return {Matrix::Identity(m, m), Matrix::Identity(m, m)};
}

}  // namespace mppi_jump
