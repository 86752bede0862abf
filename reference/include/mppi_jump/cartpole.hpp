#pragma once
/// The cart pole of Section VI (swing up and stabilise), as in ACDSLab/MPPI-Generic's
/// cartpole_dynamics (see ../shared/models.md): state [x, ẋ, θ, θ̇], θ = 0 hanging down,
/// θ = π upright; control: the force F on the cart; noise through the force channel (B = H = G).
///   ẍ = (F + m_p sinθ (l θ̇² + g cosθ)) / (m_c + m_p sin²θ)
///   θ̈ = (−F cosθ − m_p l θ̇² cosθ sinθ − (m_c + m_p) g sinθ) / (l (m_c + m_p sin²θ))
#include "mppi_jump/physics/cartpole.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump {

// CartPoleParameters: mppi_jump/physics/cartpole.hpp, with f, G, q and φ.

class CartPole final : public ControlChannelSystem {
 public:
  explicit CartPole(CartPoleParameters parameters = {});
  const CartPoleParameters& parameters() const { return parameters_; }

  std::string name() const override { return "cartpole"; }
  Eigen::Index state_dim() const override { return 4; }
  Eigen::Index control_dim() const override { return 1; }
  Vector drift(const Vector& x) const override;
  Matrix control_matrix(const Vector& x) const override;
  double state_cost(const Vector& x) const override;
  double terminal_cost(const Vector& x) const override;
  Vector control_lower() const override;
  Vector control_upper() const override;
  Vector default_initial_state() const override;
  TaskOutcome evaluate_task(const Matrix& states, double dt) const override;
  std::vector<std::string> state_names() const override;

 private:
  CartPoleParameters parameters_;
};

/// The angle from upright wrapped to (−π, π].
double angle_from_upright(double theta);

}  // namespace mppi_jump
