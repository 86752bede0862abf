#include "mppi_jump/engine/statistics.hpp"

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <cmath>

namespace mppi_jump::engine {

double mcnemar_p_value(int b, int c) {
  const int n = b + c;
  if (n == 0) return 1.0;
  const boost::math::binomial_distribution<double> binomial(n, 0.5);
  return std::min(1.0, 2.0 * boost::math::cdf(binomial, std::min(b, c)));
}

std::pair<double, double> wilson_interval(int successes, int trials) {
  if (trials == 0) return {0.0, 1.0};
  const double z = 1.959963984540054, n = trials, p = successes / n;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n);
  // At p̂ = 0 (or 1) an endpoint is exactly 0 (or 1); the formula leaves a rounding residue
  // there (1.4e-17 for 0 of 24), so it is set, not computed.
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half), successes == trials ? 1.0 : std::min(1.0, centre + half)};
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const double h = (static_cast<double>(values.size()) - 1) * q;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

}  // namespace mppi_jump::engine
