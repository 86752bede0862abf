#pragma once
// Calibration: the settings the paper does not state, chosen among an experiment's candidates
// by a written rule, on seeds the reported trials never use.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/experiment/experiment_file.hpp"

namespace mppi_jump::experiment {

/// The controllers every candidate is tried with: the paper's two, "new" and "old".
std::vector<std::string> calibrated_controllers();

/// The calibration's jobs come in units u = k·R + i: candidate k on the i-th of the R rows of
/// e.calibration_rows (ess: R = 1, so u = k; matched_regime: i = 0 the mild row, 1 the target
/// row). A calibration record's "row" (and its key's) is u.
int calibration_units(const Experiment& e);
int unit_candidate(const Experiment& e, int unit);
/// The index into e.rows of unit `unit`'s row.
int unit_row(const Experiment& e, int unit);

/// A candidate's calibration trials: per controller, the successes (the table's rule and the
/// system's task rule together) and the median ESS.
struct CandidateSummary {
  // At the calibration row (matched_regime: the mild row).
  std::map<std::string, int> successes;
  std::map<std::string, double> ess_fraction;  // median over trials of the per-trial median ESS / M
  double min_ess_fraction = 0;
  int total = 0;
  // matched_regime only: the successes at the target row (the rule reads old's alone).
  std::map<std::string, int> target_successes;
};

/// The summaries of every candidate from the calibration records (`done`: key -> record).
std::vector<CandidateSummary> summarize_calibration(const Experiment& e, const std::map<std::string, nlohmann::json>& done);

/// The experiment's rule (calibration.method) on the summaries; *collapsed: no candidate was
/// eligible, so the choice was made among all.
///   ess: eligible when the median ESS is at least min_ess_fraction of M for both controllers
///     (none eligible: in every candidate new's or old's weights collapse); of those, the most successes
///     of new + old on the calibration row; ties: the larger ESS, then the earlier candidate.
///   matched_regime: choose_matched_regime on each candidate's MatchedRegimeCounts.
int choose_candidate(const Experiment& e, const std::vector<CandidateSummary>& summaries, bool* collapsed);

/// What the matched-regime rule reads of a candidate, and nothing else (not new's successes at
/// the target row, not any ESS): new's and old's successes at the mild row, old's at the target.
struct MatchedRegimeCounts {
  int new_mild = 0, old_mild = 0, old_target = 0;
};
MatchedRegimeCounts matched_regime_counts(const CandidateSummary& summary);
/// Pre-registration §1: eligible when new_mild and old_mild are each >= min_mild_successes;
/// chosen: the eligible candidate whose old_target is closest to `target` (target_old_rate x
/// trials); ties by the candidate order (distances within 1e-9 are ties, so that a decimal
/// target such as 0.14 x 25 = 3.5, 3.5000000000000004 in binary, ties 3 with 4). No
/// candidate eligible: *none_eligible, and the closest among all.
bool matched_regime_eligible(const MatchedRegimeCounts& c, int min_mild_successes);
double matched_regime_distance(const MatchedRegimeCounts& c, double target);
int choose_matched_regime(const std::vector<MatchedRegimeCounts>& counts, int min_mild_successes, double target,
                          bool* none_eligible);
/// target_old_rate x calibration_trials.
double matched_regime_target(const Experiment& e);

}  // namespace mppi_jump::experiment
