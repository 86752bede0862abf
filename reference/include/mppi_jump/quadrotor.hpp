#pragma once
/// The quadrotor of Section VI (fly to a target), as in ACDSLab/MPPI-Generic's
/// quadrotor_dynamics (see ../shared/models.md). State (13): position p, velocity v,
/// attitude quaternion q = (w, x, y, z), body rates ω. Controls (4): commanded body rates
/// u_ω and the collective thrust *measured from hover*, u_T = T − m g. Noise through the
/// control channels (B = H = G).
///   ṗ = v,  v̇ = (T/m) R(q) e₃ − g e₃,  q̇ = ½ q ⊗ (0, ω),  ω̇ = (u_ω − ω)/τ
/// so f contains g (R(q) e₃ − e₃) and G the columns I/τ (rates) and R(q) e₃ / m (thrust).
/// Why from hover: Eq. (14) fixes the control cost at R = λ Σ_D⁻¹; measured from zero it
/// would charge hovering itself (≈ ½ λ (m g)²/σ_T² per second) and pull every sample down.
/// The quaternion is renormalised after every step.
#include "mppi_jump/physics/quadrotor.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump {

struct QuadrotorParameters {
  double mass = 1.0;          ///< m [kg]
  double time_constant = 0.25;///< τ [s], each axis
  double gravity = 9.81;      ///< g [m/s²]
  double thrust_max = 36.0;   ///< T ∈ [0, thrust_max] [N], i.e. u_T ∈ [−m g, thrust_max − m g]
  double rate_limit = 5.0;    ///< |u_ω| ≤ rate_limit [rad/s]
  Eigen::Vector3d start{0.0, 0.0, 1.0};   ///< initial position, at rest, level [m]
  Eigen::Vector3d target{4.0, 4.0, 2.0};  ///< target position [m]
  /// q = w_p |p − p*|² + w_v |v|² + w_q |q_vec|² + w_ω |ω|² (+ floor penalty below z = 0).
  double weight_position = 400.0;
  double weight_velocity = 150.0;
  double weight_attitude = 15.0;
  double weight_rate = 5.0;
  double floor_penalty = 1.0e4;   ///< added per unit time while z < 0 (a crash)
  double terminal_weight = 0.0;   ///< φ = terminal_weight · q(x_N)
  double success_radius = 1.0;    ///< task: within this distance of the target at the end [m]
                                  ///< (the paper notes the new MPPI oscillates around the target)
};

class Quadrotor final : public ControlChannelSystem {
 public:
  explicit Quadrotor(QuadrotorParameters parameters = {});
  const QuadrotorParameters& parameters() const { return parameters_; }
  /// The parameters f, G, q and φ read (mppi_jump/physics/quadrotor.hpp), from parameters().
  const physics::QuadrotorModelParameters& model_parameters() const { return model_; }

  std::string name() const override { return "quadrotor"; }
  Eigen::Index state_dim() const override { return 13; }
  Eigen::Index control_dim() const override { return 4; }
  Vector drift(const Vector& x) const override;
  Matrix control_matrix(const Vector& x) const override;
  double state_cost(const Vector& x) const override;
  double terminal_cost(const Vector& x) const override;
  Vector control_lower() const override;
  Vector control_upper() const override;
  Vector default_initial_state() const override;
  void normalize_state(Vector& x) const override;
  TaskOutcome evaluate_task(const Matrix& states, double dt) const override;
  std::vector<std::string> state_names() const override;

 private:
  QuadrotorParameters parameters_;
  physics::QuadrotorModelParameters model_;
};

}  // namespace mppi_jump
