#pragma once
/// A linear jump diffusion with quadratic costs, dx = (A x + G u) dt + B dw + H dP,
/// q(x) = ½ xᵀ Q x, φ(x) = ½ xᵀ Q_f x. Constant matrices, so noise_channels() is constant.
/// Used by the tests and proofs for cases with closed-form answers, and for general B ≠ G.
/// f, q and φ are the physics template of mppi_jump/physics/linear.hpp on double (the kernels
/// run the same source on SIMD lanes).
#include "mppi_jump/physics/linear.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump {

struct LinearSystemMatrices {
  Matrix A, G, B, H, Q, Q_final;
  Vector x0;
};

class LinearSystem final : public System {
 public:
  explicit LinearSystem(LinearSystemMatrices matrices);
  const LinearSystemMatrices& matrices() const { return m_; }
  /// The physics template's parameters: sizes and pointers into matrices(), valid while this
  /// system lives and is not assigned to.
  physics::LinearParameters physics_parameters() const;

  std::string name() const override { return "linear"; }
  Eigen::Index state_dim() const override { return m_.A.rows(); }
  Eigen::Index control_dim() const override { return m_.G.cols(); }
  Eigen::Index diffusion_dim() const override { return m_.B.cols(); }
  Eigen::Index jump_dim() const override { return m_.H.cols(); }
  Vector drift(const Vector& x) const override;
  Matrix control_matrix(const Vector&) const override { return m_.G; }
  Matrix diffusion_matrix(const Vector&) const override { return m_.B; }
  Matrix jump_matrix(const Vector&) const override { return m_.H; }
  double state_cost(const Vector& x) const override;
  double terminal_cost(const Vector& x) const override;
  NoiseChannels noise_channels(const Vector& x) const override;
  bool noise_channels_constant() const override { return true; }
  Vector default_initial_state() const override { return m_.x0; }
  TaskOutcome evaluate_task(const Matrix& states, double dt) const override;

 private:
  LinearSystemMatrices m_;
  NoiseChannels channels_;
};

}  // namespace mppi_jump
