#pragma once
/// The receding-horizon loop of Algorithm 1: sample, update, execute u₀, shift, append u_init,
/// on a true system driven by its own Gaussian and jump noise.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mppi_jump/rollout.hpp"
#include "mppi_jump/update.hpp"

namespace mppi_jump {

/// The paper's two controllers (Section VI).
enum class Controller {
  jump_aware,     ///< "new MPPI": the sampler draws jumps as the true system does
  gaussian_only,  ///< "old MPPI": the sampler draws Gaussian noise only
};

/// The true system's disturbances (c = 1: it is the world, not the sampler).
struct TrueNoiseSettings {
  Matrix sigma_d;        ///< Σ_D
  double jump_rate = 0;  ///< ν
  Matrix sigma_j;        ///< Σ_J
  JumpScaling jump_scaling = JumpScaling::algorithm1;
  std::uint64_t seed = 0;
  std::uint64_t trial = 0;  ///< the key's iteration field: trial t sees its own disturbances
};

struct MpcSettings {
  SamplerSettings sampler;  ///< sample_jumps is set from `controller`
  Controller controller = Controller::jump_aware;
  UpdateLaw law = UpdateLaw::importance_sampling;
  StepSizeSchedule step_size;  ///< αᵏ, used by the stochastic-gradient law
  int iterations_per_step = 1;
  int steps = 250;          ///< episode length in control steps
  TrueNoiseSettings true_noise;
  Vector initial_state;     ///< empty: the system's default
  ControlSequence initial_controls;  ///< empty: u_init repeated N times
};

/// One optimisation iteration's outcome.
struct IterationResult {
  ControlSequence controls;  ///< the updated (and clamped) sequence
  Weights weights;
  std::vector<SampleRollout> samples;
};

/// A closed-loop episode.
struct EpisodeResult {
  Matrix states;            ///< n x (T+1)
  Matrix controls;          ///< m x T: the executed u₀
  Matrix true_diffusion;    ///< p x T: the true system's ε
  std::vector<char> true_jumps;  ///< T
  Matrix true_marks;        ///< q x T
  double running_cost = 0;  ///< Σ (q(x_t) + ½ u_tᵀ R u_t) Δt + φ(x_T)
  long long nonfinite_samples = 0;  ///< summed over the episode (reported)
  double min_effective_sample_size = 0;
  std::vector<double> effective_sample_sizes;  ///< 1/Σw² of every iteration, in order
  /// R8 only (an ESS band active, errata E21): the weights' adapted temperature λ' of every
  /// iteration, in order; empty otherwise (every iteration's is then the configured λ).
  std::vector<double> temperatures;
  TaskOutcome outcome;
  bool aborted = false;     ///< the true state became non-finite
  std::string abort_reason;
};

/// Called after every control step with (step, steps, current state).
using ProgressCallback = std::function<void(int, int, const Vector&)>;

/// Everything a run needs to go on from control step `next_step` as if never interrupted:
/// the warm-start sequence and the episode so far (arrays sized for the whole episode,
/// filled up to next_step). The noise is keyed by the step, so a resumed episode is
/// bit-identical to an uninterrupted one.
struct EpisodeCheckpoint {
  int next_step = 0;
  ControlSequence controls;  ///< U after the shift of step next_step − 1
  EpisodeResult so_far;
};

/// Called after every control step with the checkpoint to resume from.
using CheckpointCallback = std::function<void(const EpisodeCheckpoint&)>;

namespace reference {

/// Algorithm 1's warm start: u_i ← u_{i+1} for i < N − 1, u_{N−1} ← u_init.
ControlSequence shift_control_sequence(const ControlSequence& controls, const Vector& u_init);

/// Clamp every control to the system's limits.
ControlSequence clamp_controls(const ControlSequence& controls, const Vector& lower,
                               const Vector& upper);

/// The cost a law weighs a sample by: S̃ for Eq. (36), J = S for Eq. (49) (errata E7).
double law_cost(const SampleRollout& sample, UpdateLaw law);

/// Algorithm 1's update half, "for i = 0 to N − 1: u_i ← ...", from sampled rollouts: the
/// weights of the law's cost (S̃ for Eq. 36, S for Eq. 49), the update, and the limits.
IterationResult update_from_rollouts(const System& system, const Sampler& sampler, UpdateLaw law,
                                     double step_size, const ControlSequence& controls,
                                     std::vector<SampleRollout> samples);

/// One pass of Algorithm 1's sampling and update from state x at global iteration k.
IterationResult optimize_control_sequence(const System& system, const Sampler& sampler,
                                          UpdateLaw law, double step_size, const Vector& x,
                                          const ControlSequence& controls, std::uint64_t k);

/// The noise source of the true system (Purpose::true_* streams).
NoiseSource true_noise_source(const System& system, const TrueNoiseSettings& settings, double dt);

/// Checks every setting against the system; throws InvalidSetting naming the field.
void validate(const System& system, const MpcSettings& settings);

/// One optimisation iteration, as optimize_control_sequence: the reference's or optimized/'s.
using IterationFunction =
    std::function<IterationResult(const System&, const Sampler&, UpdateLaw, double, const Vector&,
                                  const ControlSequence&, std::uint64_t)>;

/// Algorithm 1's "execute u_0 on the true system": the true system's noise of (trial, step t),
/// then the Euler step of Eq. (2) with the zero-one jump. run_episode and `simulate` step
/// the world with this one function.
struct TrueStep {
  Vector next;      ///< x_{t+1}
  StepNoise noise;  ///< what the world drew at step t
};
TrueStep true_system_step(const System& system, const NoiseSource& world, const TrueNoiseSettings& settings,
                          const Vector& x, const Vector& u, std::int64_t t, double dt);

/// The receding-horizon loop of Algorithm 1 around a given implementation of one iteration.
EpisodeResult run_episode_with(const IterationFunction& iterate, const System& system,
                               const MpcSettings& settings, const ProgressCallback& progress,
                               const EpisodeCheckpoint* resume, const CheckpointCallback& checkpoint);

/// Algorithm 1, start to end; or from `resume` (a checkpoint of the same settings) to the end.
EpisodeResult run_episode(const System& system, const MpcSettings& settings,
                          const ProgressCallback& progress = {},
                          const EpisodeCheckpoint* resume = nullptr,
                          const CheckpointCallback& checkpoint = {});

}  // namespace reference
}  // namespace mppi_jump
