#pragma once
/// The sampling loop of Algorithm 1: M rollouts of the jump diffusion from the current state
/// under the nominal control sequence, each with its state cost S and importance-sampled
/// cost S̃ (Eq. 34-35).
#include <cstdint>
#include <optional>
#include <vector>

#include "mppi_jump/cost.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/system.hpp"
#include "mppi_jump/update.hpp"

namespace mppi_jump {

/// Which noise the importance-sampling terms of q̃ (Eq. 35) and the averaged perturbation
/// δu use when a step jumps (docs/errata.md E13).
enum class ImportanceNoise {
  combined,  ///< η = ε + jump (Algorithm 1's ε_i ← ε_i + ε_j; the paper's "new MPPI")
  brownian,  ///< ε only (Section III: jumps carry no likelihood ratio; unbiased weights)
};

/// Settings of the sampler (Algorithm 1's "Given").
struct SamplerSettings {
  int samples = 1000;             ///< M
  int horizon = 100;              ///< N
  double dt = 0.02;               ///< Δt
  double lambda = 1.0;            ///< λ (temperature)
  double exploration = 1.0;       ///< c
  Matrix sigma_d;                 ///< Σ_D, p x p (base covariance of ε per unit time)
  double jump_rate = 0.0;         ///< ν
  Matrix sigma_j;                 ///< Σ_J, q x q
  JumpScaling jump_scaling = JumpScaling::algorithm1;
  bool sample_jumps = true;       ///< the "new" controller samples jumps; the "old" does not
  ImportanceNoise importance_noise = ImportanceNoise::combined;
  /// γ on q̃'s cross term λ uᵀℬη/√Δt: 1 is Eq. (35); later MPPI papers use γ < 1 (not this
  /// paper's law); 0 drops the term (docs/errata.md E19).
  double cross_term_coefficient = 1.0;
  /// The jump law the weights target when the sampler draws jumps from another (jump_rate,
  /// sigma_j above): S̃ then carries Eq. (12)'s γ^J, γ^M (docs/errata.md E20). Empty: the
  /// sampler's law is the world's, as in the paper's Section VI.
  std::optional<JumpLaw> world_jump_law;
  /// R8 (docs/errata.md E21): the weights' temperature adapted per iteration so that the ESS
  /// stays in this band; inactive (the default), every iteration uses λ.
  EssBand ess_band;
  std::uint64_t seed = 0;
};

/// One sampled trajectory X^m of Algorithm 1.
struct SampleRollout {
  Matrix states;             ///< n x (N+1): x_0 ... x_N
  Matrix noise;              ///< p x N: the noise of q̃ and δu: η_j (combined) or ε_j (brownian)
  Matrix perturbation;       ///< m x N: δu_j = 𝒢⁻¹ℬ(x_j) noise_j / √Δt
  std::vector<char> jumps;   ///< N: I_j
  Matrix marks;              ///< q x N: ε_J (zero where no jump)
  double state_cost = 0;       ///< S = φ(x_N) + Σ q(x_j) Δt (Eq. 5 discretised as Eq. 34)
  double importance_cost = 0;  ///< S̃ = φ(x_N) + Σ q̃ Δt (Eq. 34)
};

namespace reference {

/// Validated sampler settings with the factors the rollouts need (computed once).
struct Sampler {
  SamplerSettings settings;
  NoiseSource noise;       ///< Purpose::sampling_* streams, L = chol(c Σ_D)
  Matrix sigma_d_inverse;  ///< Σ_D⁻¹ (base covariance: Eq. 33, 35 use Σ, not cΣ)
  JumpLikelihoodRatio jump_ratio;  ///< Eq. (12)'s γ^J, γ^M (inactive when the laws agree)
};

/// Checks the settings against the system (dimensions, ranges) and factorises Σ_D, Σ_J.
/// Throws InvalidSetting naming the field.
Sampler make_sampler(const System& system, const SamplerSettings& settings);

/// Rollout m of iteration k (Algorithm 1's "for m"): Euler–Maruyama with zero-one jumps, and
/// the running sums of S and S̃. A rollout whose state stops being finite ends there with
/// NaN costs (and NaN for the rest of its record), so that the weights count it.
SampleRollout sample_rollout(const System& system, const Sampler& sampler, const Vector& x0,
                             const ControlSequence& controls, std::uint64_t iteration,
                             std::uint64_t sample);

/// A rollout's record before its first step: x_0 = x0, the other arrays sized for N steps.
SampleRollout start_rollout(const System& system, int horizon, const Vector& x0);

/// A rollout whose state x_i is not finite ends at step i: its costs are NaN (so that
/// importance_weights gives it weight 0 and counts it) and so is the rest of its record.
void end_diverged_rollout(SampleRollout& rollout, int step);

/// Step i of a rollout's record, from x_i's q(x_i), its K, J (`channels`) and 𝒢, ℬ (`metric`),
/// the step's noise and control u_i: η (combined or Brownian, errata E13), S += q Δt,
/// S̃ += q̃ Δt (Eq. 34, 35: the control cost, the cross term λ uᵀℬη/√Δt and the exploration
/// term), δu = 𝒢⁻¹ℬη/√Δt, I_i and ε_J. The per-sample and the lockstep rollouts both call it.
void record_step(SampleRollout& rollout, const Sampler& sampler, int step, const Vector& u, const StepNoise& noise,
                 const NoiseChannels& channels, const ImportanceMetric& metric, double state_cost);

/// S and S̃ of a rollout that reached x_N: both += φ(x_N) (Eq. 34).
void add_terminal_cost(SampleRollout& rollout, double terminal_cost);

/// All M rollouts of iteration k, in sample order.
std::vector<SampleRollout> sample_rollouts(const System& system, const Sampler& sampler,
                                           const Vector& x0, const ControlSequence& controls,
                                           std::uint64_t iteration);

}  // namespace reference
}  // namespace mppi_jump
