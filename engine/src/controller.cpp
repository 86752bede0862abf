#include "mppi_jump/engine/controller.hpp"

#include <string>

#include "mppi_jump/rollout.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::engine {


Controller::Controller(const System& system, const MpcSettings& settings, const Implementation& implementation)
    : system_(system), settings_(settings) {
  reference::validate(system, settings);
  SamplerSettings s = settings.sampler;
  // Jumps sampled for new (Algorithm 1), not for old (Gaussian-only): mppi_jump::Controller, the
  // enum of the two samplers, not this class.
  s.sample_jumps = settings.controller == mppi_jump::Controller::jump_aware;
  sampler_ = reference::make_sampler(system, s);
  iterate_ = implementation.iteration_with_workspace(system, sampler_);  // optimized/'s workspace kept
  reset();
}

Controller::~Controller() = default;

void Controller::reset() {
  controls_ = settings_.initial_controls.size()
                  ? settings_.initial_controls
                  : ControlSequence(system_.control_init().replicate(1, settings_.sampler.horizon));
  step_ = 0;
  diagnostics_ = {};
  nonfinite_samples_ = 0;
}

void Controller::set_controls(const ControlSequence& controls) {
  if (controls.rows() != system_.control_dim() || controls.cols() != settings_.sampler.horizon)
    throw InvalidSetting("controls", "must be " + std::to_string(system_.control_dim()) + " x horizon (" +
                                         std::to_string(settings_.sampler.horizon) + "; got " +
                                         std::to_string(controls.rows()) + "x" + std::to_string(controls.cols()) + ")");
  require_finite("controls", controls);
  controls_ = controls;
}

// Algorithm 1, one pass of "while task not completed" as run_episode_with makes it.
Vector Controller::command(const Vector& x) {
  if (x.size() != system_.state_dim())
    throw InvalidSetting("x", "must have " + std::to_string(system_.state_dim()) + " components (got " +
                                  std::to_string(x.size()) + ")");
  require_finite("x", x);
  ControlSequence U = controls_;
  WeightDiagnostics last = diagnostics_;
  long long nonfinite = 0;
  const int iterations = settings_.iterations_per_step;
  for (int it = 0; it < iterations; ++it) {
    const std::uint64_t k = static_cast<std::uint64_t>(step_) * static_cast<std::uint64_t>(iterations) +
                            static_cast<std::uint64_t>(it);
    IterationResult r = iterate_(system_, sampler_, settings_.law, settings_.step_size.at(static_cast<long long>(k)),
                                 x, U, k);  // a NumericalError leaves the controller as it was
    U = std::move(r.controls);
    last = r.weights.diagnostics;
    nonfinite += r.weights.diagnostics.nonfinite_costs;
  }
  const Vector u0 = U.col(0);
  controls_ = reference::shift_control_sequence(U, system_.control_init());
  diagnostics_ = last;
  nonfinite_samples_ += nonfinite;
  ++step_;
  return u0;
}

}  // namespace mppi_jump::engine
