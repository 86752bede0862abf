#pragma once
// The success rules of Section VI's tables: what the paper counts as a failure, per system.
#include <memory>
#include <optional>
#include <string>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::experiment {

/// Cart pole (Table I, Fig. 1): the paper's failure is losing the balance after a noise spike.
/// Balanced = within `balance_angle` of upright for `hold_time` seconds without a break; a trial
/// succeeds if it becomes balanced, never afterwards leaves `loss_angle` (the pole fell), and is
/// within `balance_angle` through the final `final_window` seconds.
struct BalanceRule {
  double balance_angle = 0.3, hold_time = 0.5, loss_angle = 1.5707963267948966, final_window = 1.0;
};
TaskOutcome cartpole_balance_outcome(const Matrix& states, double dt, const BalanceRule& rule);

/// The time (s, as written: to 0.01 s) at which a cart pole trial lost its balance, read back from
/// its outcome ("balanced at A s, lost at B s (...)"); none for any other outcome.
std::optional<double> balance_lost_at(const std::string& outcome);

/// Quadrotor (Table II): the paper's failures are crashes. A crash is the vehicle below the
/// floor (z < 0) at any step, or a flight that left the finite numbers (an aborted episode).
TaskOutcome quadrotor_crash_outcome(const Matrix& states, bool aborted);

/// The state the crash rule reads: the quadrotor's height z ("pz"). The bands freeze a crashed
/// run by the same index (analysis.cpp).
inline constexpr Eigen::Index quadrotor_height = 2;

/// The tolerances a trial is judged by: the table's rule (`balance`, for cartpole_balance) and
/// the system's own task rule (its evaluate_task, which the calibrations count together with
/// the table's rule): the cart pole upright within `task_angle` through its final second, the
/// quadrotor within `target_radius` of the target at the end. The defaults are the systems' own.
/// An experiment's "success" object sets them; a calibration candidate's "success" object
/// overrides them for that candidate, and the chosen candidate's apply to the table's trials.
struct SuccessTolerances {
  BalanceRule balance;
  double task_angle = CartPoleParameters{}.success_angle;
  double target_radius = QuadrotorParameters{}.success_radius;
  bool operator==(const SuccessTolerances& o) const {
    return balance.balance_angle == o.balance.balance_angle && balance.hold_time == o.balance.hold_time &&
           balance.loss_angle == o.balance.loss_angle && balance.final_window == o.balance.final_window &&
           task_angle == o.task_angle && target_radius == o.target_radius;
  }
};

/// `system` judged by the task tolerance of `rule`: the cart pole with success_angle =
/// task_angle, the quadrotor with success_radius = target_radius (their f, G, q and φ do not
/// read them, so every number of an episode but its task outcome is the same); any other
/// system as it is.
std::unique_ptr<System> with_task_tolerance(std::unique_ptr<System> system, const SuccessTolerances& rule);

}  // namespace mppi_jump::experiment
