#pragma once
// A controller for a loop of your own (a simulator or a robot): command(x) is one control step
// of Algorithm 1 — the iterations of the nominal sequence from the observed state x, u₀
// returned, the sequence shifted for the next call (the warm start) — with the iteration
// counter that keys the sampling streams kept across calls. Fed the true states of an episode,
// it gives run_episode's controls bit for bit (tests/unit/test_controller.cpp).
#include <cstdint>
#include <functional>
#include <memory>

#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/mpc.hpp"

namespace mppi_jump::engine {

class Controller {
 public:
  // `system` must outlive the controller. `settings` are checked as run_episode checks them
  // (steps and the true system's noise are not used); the implementation's workspace is kept.
  Controller(const System& system, const MpcSettings& settings, const Implementation& implementation);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // One control step from the observed state x (n finite numbers, else InvalidSetting naming
  // "x"): the iterations of Algorithm 1, then u₀; the sequence is shifted afterwards. When an
  // iteration fails (NumericalError: no finite sampled cost) the error is passed on and the
  // controller is left as before the call, usable.
  Vector command(const Vector& x);
  // Back to the start: u_init repeated (or the settings' initial_controls), iteration 0.
  void reset();
  // Your own warm start (m x N finite numbers, else InvalidSetting naming "controls").
  void set_controls(const ControlSequence& controls);

  // The nominal sequence the next command starts from (m x N).
  const ControlSequence& controls() const { return controls_; }
  // The control steps taken since the start (and so the next step's first iteration key:
  // steps() · iterations per step).
  std::int64_t steps() const { return step_; }
  // The diagnostics of the last iteration of the last command (ESS, min cost, non-finite
  // samples); zero before the first command.
  const WeightDiagnostics& last_diagnostics() const { return diagnostics_; }
  // Non-finite sampled costs summed over every iteration since the start.
  long long nonfinite_samples() const { return nonfinite_samples_; }

 private:
  const System& system_;
  MpcSettings settings_;
  reference::Sampler sampler_;
  reference::IterationFunction iterate_;
  ControlSequence controls_;
  std::int64_t step_ = 0;
  WeightDiagnostics diagnostics_;
  long long nonfinite_samples_ = 0;
};

}  // namespace mppi_jump::engine
