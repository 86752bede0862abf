#include "mppi_jump/experiment/success_rules.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/quadrotor.hpp"

namespace mppi_jump::experiment {

TaskOutcome cartpole_balance_outcome(const Matrix& states, double dt, const BalanceRule& rule) {
  const Eigen::Index T = states.cols() - 1;
  const auto hold = static_cast<Eigen::Index>(std::ceil(rule.hold_time / dt - 1e-9));
  const auto window = static_cast<Eigen::Index>(std::ceil(rule.final_window / dt - 1e-9));
  auto angle = [&](Eigen::Index t) { return std::abs(angle_from_upright(states(2, t))); };
  // First balanced: the first step that ends `hold` consecutive steps within the band.
  Eigen::Index run = 0, balanced_at = -1;
  for (Eigen::Index t = 0; t <= T && balanced_at < 0; ++t) {
    run = angle(t) <= rule.balance_angle ? run + 1 : 0;
    if (run > hold) balanced_at = t;
  }
  char text[200];
  if (balanced_at < 0) return {false, "never balanced"};
  for (Eigen::Index t = balanced_at; t <= T; ++t)
    if (angle(t) > rule.loss_angle) {
      std::snprintf(text, sizeof text, "balanced at %.2f s, lost at %.2f s (%.2f rad from upright)",
                    balanced_at * dt, t * dt, angle(t));
      return {false, text};
    }
  double worst = 0;
  for (Eigen::Index t = std::max<Eigen::Index>(0, T - window); t <= T; ++t) worst = std::max(worst, angle(t));
  if (T < window || worst > rule.balance_angle) {
    std::snprintf(text, sizeof text, "not balanced at the end (%.2f rad from upright in the final %.2f s)",
                  worst, rule.final_window);
    return {false, text};
  }
  std::snprintf(text, sizeof text, "balanced from %.2f s to the end", balanced_at * dt);
  return {true, text};
}

std::optional<double> balance_lost_at(const std::string& outcome) {
  double balanced = 0, lost = 0;
  if (std::sscanf(outcome.c_str(), "balanced at %lf s, lost at %lf s", &balanced, &lost) != 2) return std::nullopt;
  return lost;
}

TaskOutcome quadrotor_crash_outcome(const Matrix& states, bool aborted) {
  for (Eigen::Index t = 0; t < states.cols(); ++t)
    if (states(quadrotor_height, t) < 0) return {false, "crash: below the floor (z < 0) at step " + std::to_string(t)};
  if (aborted) return {false, "crash: the state left the finite numbers"};
  return {true, "no crash"};
}

std::unique_ptr<System> with_task_tolerance(std::unique_ptr<System> system, const SuccessTolerances& rule) {
  if (const auto* cartpole = dynamic_cast<const CartPole*>(system.get())) {
    CartPoleParameters p = cartpole->parameters();
    p.success_angle = rule.task_angle;
    return std::make_unique<CartPole>(p);
  }
  if (const auto* quadrotor = dynamic_cast<const Quadrotor*>(system.get())) {
    QuadrotorParameters p = quadrotor->parameters();
    p.success_radius = rule.target_radius;
    return std::make_unique<Quadrotor>(p);
  }
  return system;
}

}  // namespace mppi_jump::experiment
