#pragma once
// The success rules of Section VI's tables: what the paper counts as a failure, per system.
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

/// Quadrotor (Table II): the paper's failures are crashes. A crash is the vehicle below the
/// floor (z < 0) at any step, or a flight that left the finite numbers (an aborted episode).
TaskOutcome quadrotor_crash_outcome(const Matrix& states, bool aborted);

}  // namespace mppi_jump::experiment
