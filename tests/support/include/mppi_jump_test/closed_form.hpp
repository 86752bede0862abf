#pragma once
/// Closed-form expected one-step updates for the linear-quadratic problem with horizon N = 1
/// and terminal cost only (issue 3, part 3).
///
/// With B = H = G (so 𝒢⁻¹ℬ = I) and N = 1 the sampled control perturbation is δ = η/√Δt and
/// the terminal state is x₁ = b + M δ with b = x₀ + (A x₀ + G u)Δt and M = G Δt. Each sample's
/// unnormalised weight ω = exp(−J/λ) (J = S for the stochastic-gradient law, J = S̃ for the
/// information-theoretic law) is the exponential of a quadratic in δ,
///     ln ω = −½ δᵀ A_q δ − gᵀ δ − h,
///     A_q = MᵀWM + [IS] (1 − c⁻¹) Δt Σ_D⁻¹,  g = MᵀW b + [IS] Δt Σ_D⁻¹ u,
///     h = ½ bᵀW b + [IS] ½ Δt uᵀΣ_D⁻¹u,       W = Q_f / λ
/// (Eq. 34-35 with R = λΣ_D⁻¹, ℬ = Σ_D⁻¹ for K = I; docs/errata.md E1, E3). δ is drawn from the
/// two-component mixture (1 − νΔt) N(0, Σ₀) + νΔt N(0, Σ₁), Σ₀ = cΣ_D/Δt,
/// Σ₁ = (cΣ_D + s²Σ_J/Δt)/Δt (s = √Δt for Algorithm 1's scaling, 1 for Eq. 2's; errata E6, E13).
/// Each branch is a Gaussian integral: P_b = Σ_b⁻¹ + A_q, μ_b = −P_b⁻¹ g and evidence
/// Z_b = |Σ_b P_b|^{−½} exp(½ gᵀP_b⁻¹g − h); the expected weighted mean of δ is the mixture
///     μ̄ = Σ_b π_b Z_b μ_b / Σ_b π_b Z_b,
/// and the self-normalised estimator Σ_m w_m δ_m over M samples is asymptotically normal with
/// covariance V/M, V = E[ω² (δ − μ̄)(δ − μ̄)ᵀ] / E[ω]² (delta method), computed the same way
/// with ω² in place of ω.
///
/// Information-theoretic law without jumps: the weighted measure on v = u + δ is
/// N(v; 0, Σ_D/Δt) exp(−S(v)/λ) whatever u and c are, so u + μ̄ is the Gaussian posterior mean
/// v* = −(Δt Σ_D⁻¹ + MᵀWM)⁻¹ MᵀW (x₀ + A x₀ Δt): the expected map is constant (affine with
/// slope 0), its fixed point is v* and its contraction rate is 0 (one step).
/// Importance noise ε only (ImportanceNoise::brownian, docs/errata.md E13). The rollouts still
/// jump, but q̃ and the averaged δu use ε alone. With δ_ε = ε/√Δt ~ N(0, Σ₀), Σ₀ = cΣ_D/Δt, and
/// (jump branch only) j = s ε_J/Δt ~ N(0, Σ_j), Σ_j = s²Σ_J/Δt², independent of δ_ε, the
/// terminal state is x₁ = b + M(δ_ε + j) (η/√Δt = δ_ε + j for K = J = I) and
///     ln ω = −½ (δ_ε + j)ᵀMᵀWM(δ_ε + j) − bᵀWM(δ_ε + j) − ½ bᵀWb
///            − [IS] (½ Δt uᵀΣ_D⁻¹u + Δt uᵀΣ_D⁻¹δ_ε + ½(1 − c⁻¹)Δt δ_εᵀΣ_D⁻¹δ_ε),
/// while the update averages δu = δ_ε. No-jump branch (j = 0): exactly the formula above with
/// Σ_b = Σ₀. Jump branch: a Gaussian integral over z = (δ_ε, j) ∈ ℝ²ⁿ with prior
/// N(0, diag(Σ₀, Σ_j)) and ln ω = −½ zᵀA_z z − g_zᵀz − h,
///     A_z = [[MᵀWM + [IS](1 − c⁻¹)ΔtΣ_D⁻¹, MᵀWM], [MᵀWM, MᵀWM]],
///     g_z = [MᵀWb + [IS]ΔtΣ_D⁻¹u; MᵀWb],  h as above;
/// P_z = diag(Σ₀, Σ_j)⁻¹ + A_z, μ_z = −P_z⁻¹g_z, Z = |diag(Σ₀, Σ_j) P_z|^{−½} exp(½ g_zᵀP_z⁻¹g_z − h).
/// The tilted law of δ_ε in that branch is the marginal: mean = the first n entries of μ_z,
/// covariance = the top-left n×n block of P_z⁻¹. μ̄ and V then follow by the same evidence-
/// weighted mixture (and ω² for V) as in the combined case. (Setting the IS terms on δ_ε + j
/// instead and averaging δ_ε + j recovers the combined form: the pair integral then only sees
/// δ_ε + j ~ N(0, Σ₀ + Σ_j), so the two modes share one implementation.)
/// Stochastic-gradient law: J = S does not depend on the mode, but δu does (δ_ε, not δ_ε + j).
///
/// Stochastic-gradient law without jumps: μ̄ = −P₀⁻¹MᵀW(b₀ + Mμ), so the expected iteration
/// μ ← μ + α μ̄ is affine with slope I − α P₀⁻¹MᵀWM and fixed point μ* = −M⁻¹b₀ (G invertible).
#include "mppi_jump/noise.hpp"
#include "mppi_jump/rollout.hpp"
#include "mppi_jump/update.hpp"

namespace mppi_jump::test {

struct OneStepProblem {
  Matrix A, G, Q_final;  ///< n x n each, G invertible; B = H = G; running cost Q = 0
  Vector x0;
  Vector u;              ///< the nominal control (u of Eq. 36, μ of Eq. 49)
  double dt = 0.05;
  double lambda = 1.0;
  double exploration = 1.0;  ///< c
  double nu_dt = 0.0;        ///< jump probability per step
  Matrix sigma_d, sigma_j;
  JumpScaling scaling = JumpScaling::algorithm1;
  ImportanceNoise importance_noise = ImportanceNoise::combined;  ///< errata E13
};

struct ExpectedUpdate {
  Vector mean_shift;          ///< μ̄ = E[ω δ] / E[ω]
  Matrix asymptotic_covariance;  ///< V: Σ w δ over M samples has covariance ≈ V / M
  double ess_fraction = 0;    ///< E[ω]² / E[ω²]: the asymptotic effective sample size over M
};

ExpectedUpdate expected_one_step(const OneStepProblem& problem, UpdateLaw law);

/// A 2-D problem with non-diagonal everything (A, G, Q_f, Σ_D, Σ_J), u = 0, Δt = 0.05, λ = 1:
/// the base case the convergence and estimator tests modify.
OneStepProblem two_state_problem();

/// v* above: the fixed point of the information-theoretic iteration without jumps.
Vector gaussian_posterior_control(const OneStepProblem& problem);

/// E_P[φ(x_N)] = E_P[½ x_Nᵀ Q_f x_N] for the law P of the uncontrolled jump diffusion (u = 0,
/// c = 1, the problem's jumps; A, G, x₀, Σ_D, Σ_J, ν, Δt, scaling of `problem`) after `horizon`
/// Euler–Maruyama steps with B = H = G. With Φ = I + AΔt, x_N = Φᴺx₀ + Σ_i Φ^{N−1−i} G(ε_i√Δt +
/// I_i s ε_J,i), so E x_N = Φᴺx₀ and Cov x_N = Σ_i Φ^{N−1−i} G (Σ_D Δt + νΔt s² Σ_J) Gᵀ Φ^{N−1−i}ᵀ;
/// E φ = ½ (tr(Q_f Cov) + E x_Nᵀ Q_f E x_N). The target of the importance-sampling check.
double uncontrolled_expected_terminal_cost(const OneStepProblem& problem, int horizon);

/// (x − μ)ᵀ (V/M)⁻¹ (x − μ): χ²_n under the CLT.
double clt_chi_square(const Vector& estimate, const ExpectedUpdate& expected, double samples);

}  // namespace mppi_jump::test
