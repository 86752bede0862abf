#include "mppi_jump/cost.hpp"

#include <cmath>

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
  const double cross = p.lambda * u.dot(metric.noise_metric * eta) / std::sqrt(p.dt);
  const double exploration =
      0.5 * p.lambda * (1.0 - 1.0 / p.exploration) * eta.dot(sigma_d_inverse * eta) / p.dt;
  return state_cost + control_cost + cross + exploration;
}

// The control-space form of the noise that Eq. (36) and (49) average (errata E7)
Vector control_perturbation(const ImportanceMetric& metric, const Vector& eta, double dt) {
  return metric.map * eta / std::sqrt(dt);
}

}  // namespace mppi_jump::reference
