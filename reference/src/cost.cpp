#include "mppi_jump/cost.hpp"

#include <cmath>

#include "mppi_jump/elementary.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::reference {

// Eq. (23), (24) in noise coordinates (errata E1)
ImportanceMetric importance_metric(const Matrix& control_channels, const Matrix& sigma_d_inverse) {
  ImportanceMetric g;
  g.noise_metric = control_channels.transpose() * sigma_d_inverse;  // ℬ = KᵀΣ_D⁻¹
  g.metric = g.noise_metric * control_channels;                      // 𝒢 = KᵀΣ_D⁻¹K
  const Eigen::LLT<Matrix> llt(g.metric);
  if (llt.info() != Eigen::Success)
    throw NumericalError("the metric G^T Sigma^+ G (Eq. 23) is singular: some control direction "
                         "receives no noise, so the change of measure of Eq. 12 does not exist");
  g.map = llt.solve(g.noise_metric);  // 𝒢⁻¹ℬ
  return g;
}

// Eq. (14)
Matrix control_cost_matrix(const Matrix& metric, double lambda) { return lambda * metric; }

// Eq. (13), discretised
double control_kl_divergence(const Matrix& controls, const std::vector<Matrix>& metrics, double dt) {
  double kl = 0;
  for (Eigen::Index j = 0; j < controls.cols(); ++j)
    kl += 0.5 * controls.col(j).dot(metrics.at(static_cast<std::size_t>(j)) * controls.col(j)) * dt;
  return kl;
}

// Eq. (35)
double importance_sampled_step_cost(double state_cost, const Vector& u, const Vector& eta,
                                    const ImportanceMetric& metric, const Matrix& sigma_d_inverse,
                                    const ImportanceParameters& p) {
  const double control_cost = 0.5 * p.lambda * u.dot(metric.metric * u);  // ½ uᵀRu, R = λ𝒢
  // γλ as one factor: with γ = 1 it is λ exactly, so Eq. (35)'s bits are kept (errata E19).
  const double cross = (p.cross_term_coefficient * p.lambda) * u.dot(metric.noise_metric * eta) / std::sqrt(p.dt);
  const double exploration =
      0.5 * p.lambda * (1.0 - 1.0 / p.exploration) * eta.dot(sigma_d_inverse * eta) / p.dt;
  return state_cost + control_cost + cross + exploration;
}

namespace {
// log det Σ from its Cholesky factor; throws when Σ is not positive definite.
double log_determinant(const Matrix& sigma) {
  const Eigen::LLT<Matrix> llt(sigma);
  if (llt.info() != Eigen::Success)
    throw InvalidSetting("sampler_sigma_j_factor", "the sampler's and the world's mark laws differ, so both Σ_J must be positive "
                                "definite (their density ratio, Eq. 12's γ^M, needs it)");
  double log_det = 0;
  for (Eigen::Index i = 0; i < sigma.rows(); ++i) log_det += 2.0 * elementary::log(llt.matrixL()(i, i));
  return log_det;
}
Matrix inverse(const Matrix& sigma) { return sigma.llt().solve(Matrix::Identity(sigma.rows(), sigma.cols())); }
}  // namespace

// Eq. (12)'s γ^J, γ^M, in the zero-one law of one step (errata E20)
JumpLikelihoodRatio jump_likelihood_ratio(const JumpLaw& sampler, const JumpLaw& world, double dt) {
  JumpLikelihoodRatio r;
  const double p_sampler = jump_probability(sampler.jump_rate, dt);
  const double p_world = jump_probability(world.jump_rate, dt);
  const bool same_marks = sampler.sigma_j == world.sigma_j;
  if (p_sampler == 0.0 || (p_sampler == p_world && same_marks)) return r;  // nothing to correct
  if (p_world == 0.0)
    throw InvalidSetting("sampler_nu_factor", "the world never jumps (ν = 0) but the sampler does: every sample that jumps "
                                "would have weight 0; give the sampler ν = 0 too");
  r.active = true;
  // γ^J of a jumping step against a quiet one; the quiet steps' common factor is dropped.
  r.log_ratio_constant = elementary::log(p_world / p_sampler) - elementary::log((1.0 - p_world) / (1.0 - p_sampler));
  r.mark_precision_difference = Matrix::Zero(world.sigma_j.rows(), world.sigma_j.cols());
  if (!same_marks) {  // γ^M = φ_w/φ_s: −½ ε_Jᵀ(Σ_w⁻¹ − Σ_s⁻¹)ε_J − ½ log(det Σ_w / det Σ_s)
    const double log_det_world = log_determinant(world.sigma_j);
    const double log_det_sampler = log_determinant(sampler.sigma_j);
    r.mark_precision_difference = inverse(world.sigma_j) - inverse(sampler.sigma_j);
    r.log_ratio_constant -= 0.5 * (log_det_world - log_det_sampler);
  }
  return r;
}

// Eq. (12)'s jump factor of one jumping step, as a cost in S̃ (errata E20)
double jump_likelihood_cost(const JumpLikelihoodRatio& ratio, const Vector& mark, double lambda) {
  return lambda * (0.5 * mark.dot(ratio.mark_precision_difference * mark) - ratio.log_ratio_constant);
}

// The control-space form of the noise that Eq. (36) and (49) average (errata E7)
Vector control_perturbation(const ImportanceMetric& metric, const Vector& eta, double dt) {
  return metric.map * eta / std::sqrt(dt);
}

}  // namespace mppi_jump::reference
