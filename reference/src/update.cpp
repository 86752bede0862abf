#include "mppi_jump/update.hpp"

#include <cmath>
#include <limits>

#include "mppi_jump/elementary.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump {

double StepSizeSchedule::at(long long k) const {
  return initial / std::pow(1.0 + static_cast<double>(k) / decay_offset, decay_exponent);
}

namespace reference {

// Eq. (37), normalised, with the costs shifted by their minimum
Weights importance_weights(const Vector& costs, double lambda) {
  Weights result;
  importance_weights(costs, lambda, result);
  return result;
}

void importance_weights(const Vector& costs, double lambda, Weights& result) {
  WeightDiagnostics& d = result.diagnostics;
  d = WeightDiagnostics{};
  d.samples = static_cast<int>(costs.size());
  double min_cost = std::numeric_limits<double>::infinity();
  for (double c : costs) {
    if (std::isnan(c) || c == -std::numeric_limits<double>::infinity()) {
      ++d.nonfinite_costs;
    } else if (c == std::numeric_limits<double>::infinity()) {
      ++d.infinite_costs;
    } else {
      min_cost = std::min(min_cost, c);
    }
  }
  if (!std::isfinite(min_cost))
    throw NumericalError("no sampled cost is finite (" + std::to_string(d.nonfinite_costs) +
                         " NaN or -inf, " + std::to_string(d.infinite_costs) + " +inf of " +
                         std::to_string(d.samples) + ")");
  d.min_cost = min_cost;
  result.weights.resize(costs.size());
  for (Eigen::Index i = 0; i < costs.size(); ++i) {
    const double c = costs[i];
    const bool usable = std::isfinite(c);
    result.weights[i] = usable ? elementary::exp(-(c - min_cost) / lambda) : 0.0;
  }
  result.weights /= result.weights.sum();  // the sum is >= 1: the best sample has weight 1
  d.effective_sample_size = 1.0 / result.weights.squaredNorm();
  d.temperature = lambda;
}

// R8: the temperature that holds the ESS in the band (errata E21)
double adapted_temperature(const Vector& costs, double lambda, const EssBand& band, Weights& out) {
  const double M = static_cast<double>(costs.size());
  const double low = band.low * M, high = band.high * M;
  const auto ess_at = [&](double l) {
    importance_weights(costs, l, out);
    return out.diagnostics.effective_sample_size;
  };
  const double ess = ess_at(lambda);
  if (ess >= low && ess <= high) return lambda;
  // Bracket the band: `cold` has its ESS below it, `hot` above it.
  double cold = lambda, hot = lambda;
  const bool up = ess < low;
  for (int i = 0; i < 64; ++i) {
    const double l = up ? hot * 2.0 : cold * 0.5;
    const double e = ess_at(l);
    if (e >= low && e <= high) return l;
    if (up) {
      if (e > high) { hot = l; break; }
      cold = hot = l;
    } else {
      if (e < low) { cold = l; break; }
      cold = hot = l;
    }
  }
  if (cold == hot) {  // not reached: the nearest end tried
    ess_at(cold);
    return cold;
  }
  for (int i = 0; i < 64; ++i) {
    const double l = std::sqrt(cold * hot);  // bisection of log λ'
    const double e = ess_at(l);
    if (e >= low && e <= high) return l;
    (e < low ? cold : hot) = l;
  }
  ess_at(hot);
  return hot;
}

// Eq. (5), with the log-sum-exp shift of Eq. (37)
double free_energy(const Vector& costs, double lambda) {
  const Weights w = importance_weights(costs, lambda);  // validates and finds min S
  double sum = 0;
  for (double c : costs)
    if (std::isfinite(c)) sum += elementary::exp(-(c - w.diagnostics.min_cost) / lambda);
  return w.diagnostics.min_cost / lambda - elementary::log(sum / static_cast<double>(costs.size()));
}

// Eq. (5) by importance sampling under Q, with the c^{p/2} per step that q̃ leaves out (E3)
double importance_sampled_free_energy(const Vector& importance_costs, double lambda, double exploration,
                                      int horizon, Eigen::Index diffusion_dim) {
  require_positive("exploration", exploration);
  return free_energy(importance_costs, lambda) -
         0.5 * static_cast<double>(horizon) * static_cast<double>(diffusion_dim) * std::log(exploration);
}

// Eq. (37): Σ_m w_m δu^m
ControlSequence weighted_perturbation(const std::vector<ControlSequence>& perturbations,
                                      const Vector& weights) {
  ControlSequence mean = ControlSequence::Zero(perturbations.at(0).rows(), perturbations.at(0).cols());
  for (std::size_t m = 0; m < perturbations.size(); ++m)
    if (weights[static_cast<Eigen::Index>(m)] != 0.0)
      mean += weights[static_cast<Eigen::Index>(m)] * perturbations[m];
  return mean;
}

// Eq. (36)
ControlSequence importance_sampling_update(const ControlSequence& controls,
                                           const std::vector<ControlSequence>& perturbations,
                                           const Vector& weights) {
  return controls + weighted_perturbation(perturbations, weights);
}

// Eq. (49)
ControlSequence stochastic_gradient_update(const ControlSequence& mean,
                                           const std::vector<ControlSequence>& perturbations,
                                           const Vector& weights, double step_size) {
  return mean + step_size * weighted_perturbation(perturbations, weights);
}

}  // namespace reference
}  // namespace mppi_jump
