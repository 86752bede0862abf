#pragma once
// A test system whose B(x) depends on x (errata E5), shared by the state-dependent-noise and the
// lockstep tests: ẋ₀ = x₁, ẋ₁ = −x₀ − 0.2 x₁ + u; B(x) = [[b₀, 0], [0.3, b₁]], b₀ = 1 + ½ sin x₀,
// b₁ = 2 + cos x₁; H = (0.4, 1)ᵀ; q = x₀² + ½ x₁²; φ = terminal_weight · x₀².
#include <cmath>
#include <string>

#include "mppi_jump/system.hpp"

namespace mppi_jump_test {

class StateDependentOscillator final : public mppi_jump::System {
 public:
  explicit StateDependentOscillator(double terminal_weight = 0.0) : terminal_weight_(terminal_weight) {}
  std::string name() const override { return "state-dependent oscillator"; }
  Eigen::Index state_dim() const override { return 2; }
  Eigen::Index control_dim() const override { return 1; }
  Eigen::Index diffusion_dim() const override { return 2; }
  Eigen::Index jump_dim() const override { return 1; }
  mppi_jump::Vector drift(const mppi_jump::Vector& x) const override {
    return mppi_jump::Vector{{x[1], -x[0] - 0.2 * x[1]}};
  }
  mppi_jump::Matrix control_matrix(const mppi_jump::Vector&) const override { return mppi_jump::Matrix{{0.0}, {1.0}}; }
  mppi_jump::Matrix diffusion_matrix(const mppi_jump::Vector& x) const override {
    return mppi_jump::Matrix{{1.0 + 0.5 * std::sin(x[0]), 0.0}, {0.3, 2.0 + std::cos(x[1])}};
  }
  mppi_jump::Matrix jump_matrix(const mppi_jump::Vector&) const override { return mppi_jump::Matrix{{0.4}, {1.0}}; }
  double state_cost(const mppi_jump::Vector& x) const override { return x[0] * x[0] + 0.5 * x[1] * x[1]; }
  double terminal_cost(const mppi_jump::Vector& x) const override { return terminal_weight_ * x[0] * x[0]; }
  mppi_jump::Vector default_initial_state() const override { return mppi_jump::Vector{{0.8, -0.5}}; }
  mppi_jump::TaskOutcome evaluate_task(const mppi_jump::Matrix&, double) const override { return {true, ""}; }

 private:
  double terminal_weight_;
};

}  // namespace mppi_jump_test
