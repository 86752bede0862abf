#pragma once
// The statistics `compare` prints (and `reproduce` will): paired success counts of two
// controllers on the same disturbances.
#include <utility>
#include <vector>

namespace mppi_jump::engine {

/// Exact two-sided McNemar test on the discordant pairs (b: only new succeeded, c: only old):
/// 2·P(X ≤ min(b, c)) for X ~ Binomial(b + c, ½), capped at 1; 1 when b + c = 0.
double mcnemar_p_value(int b, int c);

/// The Wilson score interval at 95 % for `successes` of `trials` ([0, 1] for no trials).
std::pair<double, double> wilson_interval(int successes, int trials);

/// The q-quantile (0 ≤ q ≤ 1) of `values` by linear interpolation between order statistics
/// (Hyndman–Fan type 7, numpy's default); NaN for no values.
double quantile(std::vector<double> values, double q);
inline double median(const std::vector<double>& values) { return quantile(values, 0.5); }

}  // namespace mppi_jump::engine
