#pragma once
/// Costs: the state cost S (Eq. 5, discretised as in Eq. 34), the Girsanov matrices 𝒢 and ℬ
/// (Eq. 23, 24), the control cost matrix R (Eq. 14), and the importance-sampled running cost
/// q̃ (Eq. 35). All matrices are in noise coordinates (docs/errata.md E1): with
/// Σ = B Σ_D Bᵀ and K = B⁺G, 𝒢 = GᵀΣ⁺G = KᵀΣ_D⁻¹K, ℬ = GᵀΣ⁺B = KᵀΣ_D⁻¹, BᵀΣ⁺B = Σ_D⁻¹.
#include <vector>

#include "mppi_jump/noise.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::reference {

/// 𝒢, ℬ and the map 𝒢⁻¹ℬ at one state.
struct ImportanceMetric {
  Matrix metric;        ///< 𝒢 = KᵀΣ_D⁻¹K, m x m (Eq. 23)
  Matrix noise_metric;  ///< ℬ = KᵀΣ_D⁻¹, m x p (Eq. 24)
  Matrix map;           ///< 𝒢⁻¹ℬ, m x p: noise coordinates to control space (Eq. 36)
};

/// Eq. (23), (24) and 𝒢⁻¹ℬ from K = B⁺G and Σ_D⁻¹. Throws NumericalError if 𝒢 is singular
/// (a control direction that no noise reaches: the change of measure of Eq. 12 does not exist).
ImportanceMetric importance_metric(const Matrix& control_channels, const Matrix& sigma_d_inverse);

/// Eq. (14): R = λ 𝒢.
Matrix control_cost_matrix(const Matrix& metric, double lambda);

/// Eq. (13) discretised as Eq. (22), (27): D_KL(Q‖P) = ½ Σ_j u_jᵀ 𝒢 u_j Δt for a control
/// sequence (m x N) with the metric 𝒢 of each step; with R = λ𝒢 (Eq. 14), λ D_KL is the
/// control cost of Eq. (15).
double control_kl_divergence(const Matrix& controls, const std::vector<Matrix>& metrics, double dt);

/// Parameters of the importance-sampled cost.
struct ImportanceParameters {
  double lambda = 1.0;       ///< λ, the temperature (docs/errata.md E8)
  double exploration = 1.0;  ///< c: the sampling covariance is c Σ_D
  double dt = 0.01;          ///< Δt
  double cross_term_coefficient = 1.0;  ///< γ on the cross term (1: Eq. 35; docs/errata.md E19)
};

/// Eq. (35): q̃ = q + ½ uᵀRu + γ λ uᵀℬ η/√Δt + ½ λ (1 − c⁻¹) ηᵀ Σ_D⁻¹ η / Δt,
/// with η the combined noise of the step (docs/errata.md E3, E13) and γ = 1 in the paper
/// (E19: γ < 1 is a reading of later MPPI papers, not this one's law).
double importance_sampled_step_cost(double state_cost, const Vector& u, const Vector& eta,
                                    const ImportanceMetric& metric, const Matrix& sigma_d_inverse,
                                    const ImportanceParameters& parameters);

/// Eq. (12)'s jump terms when the sampler's zero-one law (ν_s, Σ_J,s) differs from the
/// world's (ν_w, Σ_J,w) (docs/errata.md E20). Per step the likelihood ratio of the world's law
/// to the sampler's is (p_w/p_s)^I ((1 − p_w)/(1 − p_s))^(1−I) · (φ_w(ε_J)/φ_s(ε_J))^I with
/// p = ν Δt and φ the marks' Gaussian densities: the discrete form of γ^J and γ^M. Its
/// factor common to every sample ((1 − p_w)/(1 − p_s) per step) cancels in the normalised
/// weights and is dropped, so only a step that jumps carries a term:
/// log ratio = log_ratio_constant − ½ ε_Jᵀ D ε_J.
struct JumpLikelihoodRatio {
  bool active = false;             ///< the laws differ and the sampler draws jumps
  double log_ratio_constant = 0;   ///< log(p_w/p_s) − log((1−p_w)/(1−p_s)) − ½ log(det Σ_w / det Σ_s)
  Matrix mark_precision_difference;  ///< D = Σ_w⁻¹ − Σ_s⁻¹, q x q (zero when the marks agree)
};

/// The ratio of `world` to `sampler`, for steps of Δt. Inactive when the laws are equal or
/// the sampler never jumps (p_s = 0). Throws InvalidSetting when the world never jumps but the
/// sampler does (field sampler_nu_factor: every jumping sample would have weight 0), or when
/// the mark laws differ and a Σ_J is singular (field sampler_sigma_j_factor: no density ratio).
JumpLikelihoodRatio jump_likelihood_ratio(const JumpLaw& sampler, const JumpLaw& world, double dt);

/// Eq. (12)'s γ^J γ^M of one jump as a cost: S̃ += −λ log ratio = λ (½ ε_Jᵀ D ε_J − constant).
double jump_likelihood_cost(const JumpLikelihoodRatio& ratio, const Vector& mark, double lambda);

/// The control-equivalent perturbation of a step, δu = 𝒢⁻¹ℬ η / √Δt: the quantity both
/// update laws average (Eq. 36 and 49; docs/errata.md E7).
Vector control_perturbation(const ImportanceMetric& metric, const Vector& eta, double dt);

}  // namespace mppi_jump::reference
