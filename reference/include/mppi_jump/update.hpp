#pragma once
/// The two update laws: information-theoretic (importance sampling, Eq. 36-37) and
/// stochastic gradient (Eq. 49). Both move the nominal controls by a weighted mean of the
/// sampled control perturbations; they differ in the cost behind the weights (S̃ or J) and
/// in the step size α (1 for Eq. 36).
#include <vector>

#include "mppi_jump/types.hpp"

namespace mppi_jump {

/// Which cost and step the update uses.
enum class UpdateLaw {
  importance_sampling,  ///< Eq. (36): weights exp(−S̃/λ), step 1
  stochastic_gradient,  ///< Eq. (49): weights exp(−J/λ) with J = S, step αᵏ
};

/// What the weights looked like: reported, never hidden.
struct WeightDiagnostics {
  int samples = 0;
  int nonfinite_costs = 0;           ///< NaN or −∞ costs, given weight 0 and counted here
  int infinite_costs = 0;            ///< +∞ costs: exp(−∞) = 0 exactly
  double min_cost = 0;               ///< the shift applied before exponentiation
  double effective_sample_size = 0;  ///< 1 / Σ w²
  double temperature = 0;            ///< the λ the weights were computed with
};

/// A band for the effective sample size, as fractions of M: issue 19's reading R8, not the
/// paper's (docs/errata.md E21). When active, each iteration's weights use the temperature that
/// puts 1/Σw² within [low·M, high·M] (adapted_temperature); S̃ keeps the configured λ (R = λ𝒢).
struct EssBand {
  double low = 0;   ///< in (0, high)
  double high = 0;  ///< in (low, 1]; 0: off (the paper's fixed λ)
  bool active() const { return high > 0; }
};

struct Weights {
  Vector weights;  ///< non-negative, sum to 1
  WeightDiagnostics diagnostics;
};

/// Step sizes αᵏ = α₀ / (1 + k/k₀)^γ: constant for γ = 0, Robbins–Monro for ½ < γ ≤ 1.
struct StepSizeSchedule {
  double initial = 1.0;        ///< α₀
  double decay_exponent = 0.0; ///< γ
  double decay_offset = 1.0;   ///< k₀ > 0
  double at(long long k) const;
};

namespace reference {

/// Eq. (37)'s normalised weights w_m = exp(−(S_m − min S)/λ) / Σ exp(−(S_m − min S)/λ).
/// Shifting by the minimum leaves the weights unchanged and keeps the best sample's weight
/// at exp(0) = 1, so no weight overflows and at least one does not underflow.
/// NaN (and −∞) costs get weight 0 and are counted; throws NumericalError if no cost is finite.
Weights importance_weights(const Vector& costs, double lambda);

/// The same, into `out` (reusing its storage: no allocation once out.weights has M entries).
void importance_weights(const Vector& costs, double lambda, Weights& out);

/// R8 (docs/errata.md E21): Eq. (37)'s weights of `costs` at the temperature λ' whose ESS lies in
/// `band` (active), written to `out`; returns λ'. λ' = λ when λ's ESS is in the band already;
/// otherwise λ is doubled (ESS below the band) or halved (above) until the band is bracketed,
/// then log λ' is bisected (the ESS of exp(−S/λ') grows with λ'). Where the band cannot be reached
/// (ties at the minimum above high·M, fewer finite costs than low·M) after 64 doublings or halvings,
/// the last λ' tried. A pure function of (costs, λ, band): every implementation gets the same λ'.
double adapted_temperature(const Vector& costs, double lambda, const EssBand& band, Weights& out);

/// Eq. (5) estimated from M samples of S drawn under P: F = −log((1/M) Σ_m exp(−S_m/λ)),
/// evaluated as min S/λ − log((1/M) Σ_m exp(−(S_m − min S)/λ)) so that it never overflows.
/// λF is the lower bound of Eq. (11) and (16) on the cost. Non-finite costs are skipped
/// (they are counted by importance_weights); throws NumericalError if none is finite.
double free_energy(const Vector& costs, double lambda);

/// Eq. (5) estimated by importance sampling from M rollouts drawn under the sampler's Q (nominal
/// controls u, covariance c Σ_D): F = −log((1/M) Σ_m exp(−S̃_m/λ)) − N (p/2) log c. The q̃ of
/// Eq. (35) leaves out the constant c^{p/2} of each step's dP/dQ (errata E3): it cancels in the
/// normalised weights, not in F. Unbiased (as M → ∞) with the Brownian importance noise; with
/// Algorithm 1's combined noise the jumps bias it (errata E13). `horizon` is N, `diffusion_dim` p.
double importance_sampled_free_energy(const Vector& importance_costs, double lambda, double exploration,
                                      int horizon, Eigen::Index diffusion_dim);

/// The weighted mean Σ_m w_m δu^m, m x N: the bracket of Eq. (36) as estimated by Eq. (37),
/// and the expectation ratio of Eq. (49).
ControlSequence weighted_perturbation(const std::vector<ControlSequence>& perturbations,
                                      const Vector& weights);

/// Eq. (36): u_j ← u_j + Σ_m w_m 𝒢⁻¹ℬ η_j^m / √Δt (the perturbations already carry 𝒢⁻¹ℬ/√Δt).
ControlSequence importance_sampling_update(const ControlSequence& controls,
                                           const std::vector<ControlSequence>& perturbations,
                                           const Vector& weights);

/// Eq. (49): μ_j ← μ_j + αᵏ Σ_m w_m (ε_D,j + I_j ε_J,j)^m.
ControlSequence stochastic_gradient_update(const ControlSequence& mean,
                                           const std::vector<ControlSequence>& perturbations,
                                           const Vector& weights, double step_size);

}  // namespace reference
}  // namespace mppi_jump
