// The matched regime's code (docs/reproduction/preregistration.md §1): a calibration
// candidate's success tolerances, the calibration rule matched_regime (its boundaries, its
// ties, no eligible candidate, and that it reads nothing it must not), the calibration's units
// (candidate x row) and the experiment files as pre-registered. That the committed reports are
// regenerated from their records byte for byte is test_committed_reports.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/experiment/report.hpp"
#include "mppi_jump/experiment/reproduce.hpp"
#include "mppi_jump/experiment/results_folder.hpp"
#include "mppi_jump/experiment/trial.hpp"
#include "mppi_jump/validation.hpp"

using namespace mppi_jump;
using namespace mppi_jump::engine;
using namespace mppi_jump::experiment;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string error_of(const json& j) {
  try {
    parse_experiment(j);
  } catch (const InvalidSetting& e) {
    return e.what();
  }
  return "";
}

// A small valid cart-pole experiment with two rows (mild, target) and the given calibration.
json small_cartpole(const json& calibration) {
  return {{"name", "small"},
          {"system", "cartpole"},
          {"settings", {{"samples", 8}, {"horizon", 5}, {"steps", 60}}},
          {"trials", 1},
          {"seed", 5},
          {"controllers",
           {{{"name", "new"}, {"settings", {{"controller", "new"}}}}, {{"name", "old"}, {"settings", {{"controller", "old"}}}}}},
          {"success", {{"rule", "cartpole_balance"}}},
          {"rows",
           {{{"label", "mild"}, {"settings", {{"nu", 0.25}, {"sigma_j", 1.0}}}},
            {{"label", "target"}, {"settings", {{"nu", 0.25}, {"sigma_j", 3.0}}}}}},
          {"calibration", calibration}};
}

json matched_calibration() {
  return {{"seed", 9},        {"trials", 20},          {"method", "matched_regime"}, {"mild_row", 0},
          {"target_row", 1},  {"target_old_rate", 0.61}, {"min_mild_successes", 18},
          {"candidates", {{{"lambda", 1.0}}, {{"lambda", 2.0}}}}};
}

}  // namespace

// ---- tolerances per candidate -------------------------------------------------------------------

TEST(SuccessTolerances, TheExperimentsAndEachCandidatesOwn) {
  json j = small_cartpole({{"seed", 9}, {"trials", 1}, {"candidates", {{{"lambda", 1.0}},
                                                                       {{"lambda", 2.0}, {"success", {{"balance_angle", 0.5}, {"task_angle", 0.5}}}},
                                                                       {{"steps", 80}, {"success", {{"hold_time", 0.25}}}}}}});
  j["success"]["final_window"] = 0.8;
  const Experiment e = parse_experiment(j);
  ASSERT_EQ(e.candidate_success.size(), 3u);
  EXPECT_TRUE(e.success_overrides);
  // The experiment's own object, over the systems' defaults.
  EXPECT_EQ(e.success.balance.final_window, 0.8);
  EXPECT_EQ(e.success.balance.balance_angle, 0.3);
  EXPECT_EQ(e.success.task_angle, CartPoleParameters{}.success_angle);
  EXPECT_TRUE(e.candidate_success[0] == e.success);
  // Each candidate's over the experiment's.
  EXPECT_EQ(e.candidate_success[1].balance.balance_angle, 0.5);
  EXPECT_EQ(e.candidate_success[1].task_angle, 0.5);
  EXPECT_EQ(e.candidate_success[1].balance.final_window, 0.8);
  EXPECT_EQ(e.candidate_success[2].balance.hold_time, 0.25);
  EXPECT_EQ(e.candidate_success[2].balance.balance_angle, 0.3);
  // "success" holds tolerances, not settings: the trial's settings are the candidate's others
  // (steps works as a candidate key, as any setting does).
  const Config c = trial_config(e, e.candidates[2], e.rows[0], e.controllers[0], e.seed);
  EXPECT_EQ(c.steps, 80);
  EXPECT_EQ(to_json(c), to_json(trial_config(e, {{"steps", 80}}, e.rows[0], e.controllers[0], e.seed)));
  // Without any "success" in a candidate, nothing is overridden.
  EXPECT_FALSE(parse_experiment(small_cartpole({{"seed", 9}, {"trials", 1}, {"candidates", {{{"lambda", 1.0}}}}})).success_overrides);
}

TEST(SuccessTolerances, TheQuadrotorsTargetRadius) {
  json j = small_cartpole({{"seed", 9}, {"trials", 1}, {"candidates", {{{"lambda", 1.0}}, {{"success", {{"target_radius", 2.0}}}}}}});
  j["system"] = "quadrotor";
  j["success"] = {{"rule", "quadrotor_crash"}};
  const Experiment e = parse_experiment(j);
  EXPECT_EQ(e.candidate_success[0].target_radius, 1.0);  // "within 1 m (today)"
  EXPECT_EQ(e.candidate_success[1].target_radius, 2.0);
  j["success"]["target_radius"] = 1.5;
  EXPECT_EQ(parse_experiment(j).candidate_success[0].target_radius, 1.5);
}

TEST(SuccessTolerances, BadOnesAreRefusedNamingTheFieldAndWhatIsAllowed) {
  auto with_candidate_success = [](const json& success) {
    return small_cartpole({{"seed", 9}, {"trials", 1}, {"candidates", {{{"lambda", 1.0}}, {{"success", success}}}}});
  };
  std::string m = error_of(with_candidate_success({{"target_radius", 2.0}}));
  EXPECT_NE(m.find("experiment.calibration.candidates[1].success.target_radius"), std::string::npos) << m;
  EXPECT_NE(m.find("balance_angle, hold_time, loss_angle, final_window, task_angle"), std::string::npos) << m;
  m = error_of(with_candidate_success({{"rule", "quadrotor_crash"}}));  // a candidate cannot change the rule
  EXPECT_NE(m.find("candidates[1].success.rule"), std::string::npos) << m;
  for (const json& bad : {json(-0.5), json(0.0), json("wide"), json(nullptr)}) {
    m = error_of(with_candidate_success({{"balance_angle", bad}}));
    EXPECT_NE(m.find("invalid experiment.calibration.candidates[1].success.balance_angle"), std::string::npos) << bad << m;
  }
  EXPECT_NE(error_of(with_candidate_success({{"balance_angle", -0.5}})).find("> 0"), std::string::npos);
  m = error_of(with_candidate_success(json::array()));
  EXPECT_NE(m.find("candidates[1].success"), std::string::npos) << m;
  json j = small_cartpole({{"seed", 9}, {"trials", 1}, {"candidates", {{{"lambda", 1.0}}}}});
  j["success"]["target_radius"] = 2.0;  // the quadrotor's, on the cart pole's rule
  EXPECT_NE(error_of(j).find("experiment.success.target_radius: is not a tolerance of the cartpole_balance rule"),
            std::string::npos)
      << error_of(j);
  j = small_cartpole({{"seed", 9}, {"trials", 1}, {"candidates", {{{"lambda", 1.0}}}}});
  j["success"]["balance_angle"] = 0.0;
  EXPECT_NE(error_of(j).find("experiment.success.balance_angle: must be a number > 0"), std::string::npos) << error_of(j);
}

// The task tolerance reaches the system's evaluate_task (and nothing else of it): the cart pole
// upright within task_angle through the final second, the quadrotor within target_radius.
TEST(SuccessTolerances, TheTaskToleranceIsTheTrialSystemsOwn) {
  json j = small_cartpole({{"seed", 9}, {"trials", 1},
                           {"candidates", {{{"lambda", 1.0}}, {{"cart_position_weight", 10.0}, {"success", {{"task_angle", 0.5}}}}}}});
  const Experiment e = parse_experiment(j);
  Matrix x = Matrix::Zero(4, 101);  // dt 0.02: the final second is 50 steps
  x.row(2).setConstant(kPi + 0.4);  // 0.4 rad from upright throughout
  for (int k = 0; k < 2; ++k) {
    const Config c = trial_config(e, e.candidates[k], e.rows[0], e.controllers[0], e.seed);
    const auto system = trial_system(e, k, c);
    EXPECT_EQ(system->evaluate_task(x, 0.02).success, k == 1) << k;
    const auto& cp = dynamic_cast<const CartPole&>(*system);
    EXPECT_EQ(cp.parameters().weight_position, k == 1 ? 10.0 : 1.0);  // the settings' w_x too
    EXPECT_EQ(cp.state_cost(x.col(0)), make_system(c)->state_cost(x.col(0)));
  }
  j["system"] = "quadrotor";
  j["success"] = {{"rule", "quadrotor_crash"}};
  j["calibration"]["candidates"] = {{{"lambda", 1.0}}, {{"success", {{"target_radius", 2.0}}}}};
  const Experiment q = parse_experiment(j);
  Matrix s = Matrix::Zero(13, 3);
  s.row(2).setConstant(1.0);
  s.col(2).segment<3>(0) = QuadrotorParameters{}.target + Eigen::Vector3d(1.5, 0.0, 0.0);  // 1.5 m off
  for (int k = 0; k < 2; ++k) {
    const auto system = trial_system(q, k, trial_config(q, q.candidates[k], q.rows[0], q.controllers[0], q.seed));
    EXPECT_EQ(system->evaluate_task(s, 0.01).success, k == 1) << k;
  }
}

// The chosen candidate's tolerances judge the table's trials, its steps set their length, and
// the report and summary say which tolerances were used; a run in a temporary folder.
TEST(SuccessTolerances, TheChosenCandidatesApplyToTheTableAndTheReportSaysSo) {
  const fs::path dir = fs::temp_directory_path() / ("mppi_jump_tolerances_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Candidate 0 demands the impossible (within 0.001 rad throughout: nobody succeeds); candidate
  // 1 accepts anything (every angle is within 3.2 rad of upright, and no fall counts). With
  // matched_regime and 1 of 1 needed at the mild row, only candidate 1 is eligible.
  const json experiment = small_cartpole(
      {{"seed", 9}, {"trials", 1}, {"method", "matched_regime"}, {"mild_row", 0}, {"target_row", 1},
       {"target_old_rate", 0.0}, {"min_mild_successes", 1},
       {"candidates", {{{"success", {{"balance_angle", 0.001}, {"task_angle", 0.001}}}},
                       {{"steps", 70}, {"success", {{"balance_angle", 3.2}, {"loss_angle", 3.2}, {"task_angle", 3.2}}}}}}});
  std::ofstream(dir / "e.json") << experiment.dump();
  ReproduceOptions o;
  o.targets = {"table1"};
  o.out = (dir / "out").string();
  o.experiment_files = {(dir / "e.json").string()};
  o.draw = false;
  ASSERT_EQ(run_reproduce(o), 0);
  const fs::path folder = dir / "out" / "small";
  const json summary = json::parse(read_text(folder / "summary.json"));
  EXPECT_EQ(summary["chosen_candidate"], 1);
  EXPECT_EQ(summary["no_candidate_eligible"], false);
  EXPECT_EQ(summary["calibration_method"], "matched_regime");
  EXPECT_EQ(summary["success_tolerances"]["balance_angle"], 3.2);
  EXPECT_EQ(summary["success_tolerances"]["task_angle"], 3.2);
  EXPECT_EQ(summary["calibration"][0]["eligible"], false);
  EXPECT_EQ(summary["calibration"][1]["eligible"], true);
  int table = 0;
  for (const json& r : read_records(folder / "trials.jsonl", false)) {
    ++table;
    EXPECT_TRUE(r["success"].get<bool>()) << r.dump();  // candidate 1's rule, not the experiment's
    EXPECT_TRUE(r["task_success"].get<bool>()) << r.dump();
    EXPECT_EQ(r["steps_executed"], 70);
  }
  EXPECT_EQ(table, 4);
  // The calibration records: 2 candidates x 2 rows x 2 controllers x 1 trial, each naming its
  // candidate and row; the key's row is the unit k·2 + i.
  int calibration = 0;
  for (const json& r : read_records(folder / "calibration.jsonl", false)) {
    ++calibration;
    const int k = r["candidate"], row = r["calibration_row"];
    EXPECT_EQ(r["row"], k * 2 + row) << r.dump();
    EXPECT_EQ(r["success"].get<bool>() && r["task_success"].get<bool>(), k == 1) << r.dump();
  }
  EXPECT_EQ(calibration, 8);
  const std::string report = read_text(folder / "report.md");
  EXPECT_EQ(report.rfind("# small", 0), 0u) << report.substr(0, 200);  // an eligible candidate: no warning first
  EXPECT_NE(report.find("balanced (within 3.2 rad of upright"), std::string::npos);
  EXPECT_NE(report.find("the system's task rule task_angle 3.2 rad"), std::string::npos);
  EXPECT_NE(report.find("upright within 3.2 rad through the final second"), std::string::npos);
  fs::remove_all(dir);
}

// ---- the matched_regime rule ----------------------------------------------------------------------

TEST(MatchedRegimeRule, EligibleExactlyAtTheThresholdAndNotBelow) {
  EXPECT_TRUE(matched_regime_eligible({18, 18, 0}, 18));
  EXPECT_FALSE(matched_regime_eligible({17, 20, 0}, 18));
  EXPECT_FALSE(matched_regime_eligible({20, 17, 0}, 18));
  EXPECT_TRUE(matched_regime_eligible({0, 0, 0}, 0));
  bool none = true;
  // Candidate 0 misses by one (17) and is closest; candidate 1 is at the threshold: chosen.
  EXPECT_EQ(choose_matched_regime({{17, 20, 12}, {18, 18, 5}}, 18, 12.2, &none), 1);
  EXPECT_FALSE(none);
}

TEST(MatchedRegimeRule, ClosestOldCountAtTheTargetRowWins) {
  bool none = true;
  // 0.61 x 20 = 12.2: 12 (0.2 away) beats 13 (0.8) and 11 (1.2), wherever it stands.
  EXPECT_EQ(choose_matched_regime({{20, 20, 13}, {20, 20, 11}, {19, 18, 12}, {20, 20, 20}}, 18, 0.61 * 20, &none), 2);
  EXPECT_FALSE(none);
  // Table II's target 0.87 x 20 = 17.4: 17 beats 18.
  EXPECT_EQ(choose_matched_regime({{20, 20, 18}, {20, 20, 17}}, 18, 0.87 * 20, &none), 1);
  // Rates at the ends: 0 (nobody) and 1 (everybody).
  EXPECT_EQ(choose_matched_regime({{20, 20, 3}, {20, 20, 0}}, 18, 0.0, &none), 1);
  EXPECT_EQ(choose_matched_regime({{20, 20, 19}, {20, 20, 20}}, 18, 20.0, &none), 1);
}

TEST(MatchedRegimeRule, TiesGoToTheEarlierCandidate) {
  bool none = true;
  // 12.5: 12 and 13 are equally close; the earlier wins, whichever it is.
  EXPECT_EQ(choose_matched_regime({{20, 20, 13}, {20, 20, 12}}, 18, 12.5, &none), 0);
  EXPECT_EQ(choose_matched_regime({{20, 20, 12}, {20, 20, 13}}, 18, 12.5, &none), 0);
  // Equal counts tie too; an ineligible earlier candidate does not take the tie.
  EXPECT_EQ(choose_matched_regime({{10, 20, 12}, {20, 20, 12}, {20, 20, 12}}, 18, 12.2, &none), 1);
  // A decimal target that binary rounds: 0.14 x 25 is 3.5000000000000004, still a tie of 3 and 4
  // (compared exactly, 4 would win in either order).
  ASSERT_NE(0.14 * 25, 3.5);
  EXPECT_EQ(choose_matched_regime({{25, 25, 3}, {25, 25, 4}}, 18, 0.14 * 25, &none), 0);
  EXPECT_EQ(choose_matched_regime({{25, 25, 4}, {25, 25, 3}}, 18, 0.14 * 25, &none), 0);
}

TEST(MatchedRegimeRule, NoEligibleCandidateChoosesAmongAllAndSaysSo) {
  bool none = false;
  EXPECT_EQ(choose_matched_regime({{17, 20, 3}, {20, 10, 12}, {0, 0, 12}}, 18, 12.2, &none), 1);
  EXPECT_TRUE(none);
  none = true;
  EXPECT_EQ(choose_matched_regime({{17, 20, 3}, {18, 18, 3}}, 18, 12.2, &none), 1);  // one eligible: only it
  EXPECT_FALSE(none);
}

// The rule reads old's count at the target row and both counts at the mild row, nothing else:
// new's count at the target row and every ESS can be anything without changing the choice.
TEST(MatchedRegimeRule, NeverReadsNewAtTheTargetRowNorAnyEss) {
  const Experiment e = parse_experiment(small_cartpole(matched_calibration()));
  std::vector<CandidateSummary> s(2);
  for (int k = 0; k < 2; ++k) {
    s[k].successes = {{"new", 20}, {"old", 19}};
    s[k].ess_fraction = {{"new", 0.5}, {"old", 0.5}};
    s[k].min_ess_fraction = 0.5;
    s[k].total = 39;
    s[k].target_successes = {{"new", 20}, {"old", k == 0 ? 15 : 12}};
  }
  bool collapsed = true;
  ASSERT_EQ(choose_candidate(e, s, &collapsed), 1);
  EXPECT_FALSE(collapsed);
  for (const int new_target : {0, 7, 12, 20})
    for (const double ess : {0.0, 1e-6, 0.9}) {
      std::vector<CandidateSummary> t = s;
      t[0].target_successes["new"] = new_target;
      t[1].target_successes["new"] = 20 - new_target;
      t[0].ess_fraction = {{"new", ess}, {"old", ess}};
      t[0].min_ess_fraction = ess;
      t[1].min_ess_fraction = 1 - ess;
      EXPECT_EQ(choose_candidate(e, t, &collapsed), 1) << new_target << " " << ess;
      EXPECT_FALSE(collapsed);
    }
  // The ess rule on the same summaries is another rule (it would take candidate 0 at equal
  // totals and larger ESS): the method decides.
  Experiment ess = parse_experiment(small_cartpole({{"seed", 9}, {"trials", 20}, {"candidates", {{{"lambda", 1.0}}, {{"lambda", 2.0}}}}}));
  s[0].min_ess_fraction = 0.6;
  EXPECT_EQ(choose_candidate(ess, s, &collapsed), 0);
}

// ---- the calibration object ----------------------------------------------------------------------

TEST(MatchedRegimeCalibration, ParsedWithItsRowsAndUnits) {
  const Experiment e = parse_experiment(small_cartpole(matched_calibration()));
  EXPECT_EQ(e.calibration_method, "matched_regime");
  EXPECT_EQ(e.calibration_rows, (std::vector<int>{0, 1}));
  EXPECT_EQ(e.min_mild_successes, 18);
  EXPECT_DOUBLE_EQ(matched_regime_target(e), 12.2);
  EXPECT_EQ(calibration_units(e), 4);
  EXPECT_EQ(std::vector<int>({unit_candidate(e, 0), unit_candidate(e, 1), unit_candidate(e, 2), unit_candidate(e, 3)}),
            std::vector<int>({0, 0, 1, 1}));
  EXPECT_EQ(std::vector<int>({unit_row(e, 0), unit_row(e, 1), unit_row(e, 2), unit_row(e, 3)}),
            std::vector<int>({0, 1, 0, 1}));
  EXPECT_EQ(phase_of(e, true).rows, 4);
  // The default method is the ESS rule, one row, one unit per candidate (its records as before).
  const Experiment d = parse_experiment(small_cartpole({{"seed", 9}, {"trials", 3}, {"row", 1}, {"candidates", {{{"lambda", 1.0}}, {{"lambda", 2.0}}}}}));
  EXPECT_EQ(d.calibration_method, "ess");
  EXPECT_EQ(d.calibration_rows, std::vector<int>{1});
  EXPECT_EQ(calibration_units(d), 2);
  EXPECT_EQ(unit_candidate(d, 1), 1);
  EXPECT_EQ(unit_row(d, 1), 1);
  // The bounds: min_mild_successes = trials and a target rate of 0 or 1 are allowed.
  json j = small_cartpole(matched_calibration());
  j["calibration"]["min_mild_successes"] = 20;
  j["calibration"]["target_old_rate"] = 1;
  EXPECT_EQ(error_of(j), "");
  j["calibration"]["min_mild_successes"] = 0;
  j["calibration"]["target_old_rate"] = 0;
  EXPECT_EQ(error_of(j), "");
}

TEST(MatchedRegimeCalibration, BadFieldsAreRefusedNamingTheFieldAndTheRange) {
  auto with = [](const std::string& key, const json& v) {
    json j = small_cartpole(matched_calibration());
    if (v.is_null()) j["calibration"].erase(key);
    else j["calibration"][key] = v;
    return error_of(j);
  };
  const std::vector<std::tuple<std::string, json, std::vector<std::string>>> cases = {
      {"method", "closest", {"experiment.calibration.method", "ess", "matched_regime", "'closest'"}},
      {"method", 3, {"experiment.calibration.method"}},
      {"mild_row", 2, {"experiment.calibration.mild_row", "0..1"}},
      {"mild_row", -1, {"experiment.calibration.mild_row", "0..1"}},
      {"target_row", 0, {"experiment.calibration.target_row", "must differ from mild_row"}},
      {"target_row", 1.5, {"experiment.calibration.target_row"}},
      {"target_row", nullptr, {"experiment.calibration.target_row", "is missing"}},
      {"target_old_rate", 1.01, {"experiment.calibration.target_old_rate", "[0, 1]"}},
      {"target_old_rate", -0.1, {"experiment.calibration.target_old_rate", "[0, 1]"}},
      {"target_old_rate", "61%", {"experiment.calibration.target_old_rate"}},
      {"target_old_rate", nullptr, {"experiment.calibration.target_old_rate", "is missing"}},
      {"min_mild_successes", 21, {"experiment.calibration.min_mild_successes", "0..20"}},
      {"min_mild_successes", -1, {"experiment.calibration.min_mild_successes", "0..20"}},
      {"min_mild_successes", 17.5, {"experiment.calibration.min_mild_successes"}},
      {"min_mild_successes", nullptr, {"experiment.calibration.min_mild_successes", "is missing"}},
      {"row", 0, {"experiment.calibration.row", "belongs to the ess method"}},
      {"min_ess_fraction", 0.03, {"experiment.calibration.min_ess_fraction", "belongs to the ess method"}},
  };
  for (const auto& [key, value, parts] : cases) {
    const std::string m = with(key, value);
    for (const auto& part : parts) EXPECT_NE(m.find(part), std::string::npos) << key << " = " << value << ": " << m;
  }
  // The ess method refuses the matched regime's fields.
  json j = small_cartpole({{"seed", 9}, {"trials", 3}, {"mild_row", 0}, {"candidates", {{{"lambda", 1.0}}}}});
  EXPECT_NE(error_of(j).find("experiment.calibration.mild_row: belongs to the matched_regime method"), std::string::npos)
      << error_of(j);
}

// ---- the experiment files, as pre-registered -------------------------------------------------------

namespace {

json matched_file(const std::string& name) {
  std::ifstream in(std::string(MPPI_JUMP_EXPERIMENTS_DIR) + "/" + name + ".json");
  EXPECT_TRUE(in) << name;
  return json::parse(in);
}

}  // namespace

// §1: today's reading first, the last knob varying fastest; every knob's values, today's first.
TEST(MatchedRegimeFiles, TheCandidatesInThePreRegisteredOrder) {
  const json t1 = matched_file("table1-matched")["calibration"]["candidates"];
  ASSERT_EQ(t1.size(), 72u);
  std::size_t i = 0;
  for (const char* scaling : {"algorithm1", "sde", "dt"})
    for (const char* reading : {"covariance", "standard_deviation"})
      for (const int steps : {500, 250, 1000})  // 10 s (today), 5 s, 20 s at Δt = 0.02
        for (const double angle : {0.3, 0.5})
          for (const double wx : {1.0, 10.0}) {
            const json want = {{"jump_scaling", scaling},
                               {"sigma_j_reading", reading},
                               {"steps", steps},
                               {"success", {{"balance_angle", angle}, {"task_angle", angle}}},
                               {"cart_position_weight", wx}};
            EXPECT_EQ(t1[i], want) << i;
            ++i;
          }
  const json t2 = matched_file("table2-matched")["calibration"]["candidates"];
  ASSERT_EQ(t2.size(), 36u);
  i = 0;
  for (const char* scaling : {"algorithm1", "sde", "dt"})
    for (const char* reading : {"covariance", "standard_deviation"})
      for (const int steps : {600, 300, 1200})  // 6 s (today), 3 s, 12 s at Δt = 0.01
        for (const double radius : {1.0, 2.0}) {
          const json want = {{"jump_scaling", scaling}, {"sigma_j_reading", reading}, {"steps", steps},
                             {"success", {{"target_radius", radius}}}};
          EXPECT_EQ(t2[i], want) << i;
          ++i;
        }
}

TEST(MatchedRegimeFiles, SeedsRowsControllersAndTheShippedReading) {
  struct Want {
    const char* name;
    const char* shipped;
    std::uint64_t seed, calibration_seed;
    int mild, target;
    double rate;
  };
  for (const Want& w : {Want{"table1-matched", "table1", 20173101, 90000101, 0, 3, 0.61},
                        Want{"table2-matched", "table2", 20173201, 90000201, 0, 3, 0.87}}) {
    SCOPED_TRACE(w.name);
    const Experiment e = parse_experiment(matched_file(w.name));  // every combination valid settings
    const Experiment shipped = parse_experiment(shipped_experiment(w.shipped));
    EXPECT_EQ(e.name, w.name);
    EXPECT_EQ(e.trials, 100);
    EXPECT_EQ(e.seed, w.seed);
    EXPECT_EQ(e.calibration_seed, w.calibration_seed);
    EXPECT_EQ(e.calibration_trials, 20);
    EXPECT_EQ(e.calibration_method, "matched_regime");
    EXPECT_EQ(e.mild_row, w.mild);
    EXPECT_EQ(e.target_row, w.target);
    EXPECT_EQ(e.target_old_rate, w.rate);
    EXPECT_EQ(e.min_mild_successes, 18);
    // Neither a shipped table's seed nor a calibration's.
    for (const std::uint64_t used : {20170101ull, 20170202ull, 90000001ull, 90000002ull, 90000003ull}) {
      EXPECT_NE(e.seed, used);
      EXPECT_NE(e.calibration_seed, used);
    }
    // The shipped rows and success rule.
    EXPECT_EQ(e.source["rows"], shipped.source["rows"]);
    EXPECT_EQ(e.source["success"], shipped.source["success"]);
    EXPECT_EQ(e.figure1_row, shipped.figure1_row);
    // The controllers: new, old, new-sg (baseline old-sg), old-sg.
    ASSERT_EQ(e.controllers.size(), 4u);
    const std::vector<std::tuple<std::string, std::string, std::string, std::string>> controllers = {
        {"new", "new", "is", ""}, {"old", "old", "is", ""}, {"new-sg", "new", "sg", "old-sg"}, {"old-sg", "old", "sg", ""}};
    for (std::size_t c = 0; c < 4; ++c) {
      EXPECT_EQ(e.controllers[c].name, std::get<0>(controllers[c]));
      EXPECT_EQ(e.controllers[c].settings, json({{"controller", std::get<1>(controllers[c])}, {"law", std::get<2>(controllers[c])}}));
      EXPECT_EQ(e.controllers[c].baseline, std::get<3>(controllers[c]));
    }
  }
  // The mild and target rows are §1's.
  const Experiment t1 = parse_experiment(matched_file("table1-matched"));
  EXPECT_EQ(t1.rows[t1.mild_row].label, "ν=0.25, Σ_J=1");
  EXPECT_EQ(t1.rows[t1.target_row].label, "ν=0.25, Σ_J=3");
  const Experiment t2 = parse_experiment(matched_file("table2-matched"));
  EXPECT_EQ(t2.rows[t2.mild_row].label, "ν=0.2, Σ_J=5");
  EXPECT_EQ(t2.rows[t2.target_row].label, "ν=0.2, Σ_J=30");
  // The controllers keep the shipped tables' calibrated reading: every trial's settings are the
  // shipped chosen candidate's but for the knobs of the matched candidate.
  const std::set<std::string> knobs = {"jump_scaling", "sigma_j_reading", "steps", "cart_position_weight"};
  for (const auto& [matched, shipped_name] : {std::pair{&t1, "table1"}, std::pair{&t2, "table2"}}) {
    const Experiment shipped = parse_experiment(shipped_experiment(shipped_name));
    const json summary = json::parse(std::ifstream(std::string(MPPI_JUMP_EXPERIMENTS_DIR) + "/../docs/reproduction/" +
                                                   shipped_name + "/summary.json"));
    const json& chosen = shipped.candidates[summary["chosen_candidate"].get<std::size_t>()];
    for (std::size_t k = 0; k < matched->candidates.size(); ++k)
      for (std::size_t r = 0; r < matched->rows.size(); ++r)
        for (std::size_t c = 0; c < matched->controllers.size(); ++c) {
          json got = to_json(trial_config(*matched, matched->candidates[k], matched->rows[r], matched->controllers[c], 1));
          json want = to_json(trial_config(shipped, chosen, shipped.rows[r], matched->controllers[c], 1));
          for (const auto& key : knobs) got.erase(key), want.erase(key);
          ASSERT_EQ(got, want) << shipped_name << " candidate " << k << " row " << r << " controller " << c;
          // Every combination builds its system and settings (what a run does first).
          const Config config = trial_config(*matched, matched->candidates[k], matched->rows[r], matched->controllers[c], 1);
          ASSERT_NO_THROW((void)make_mpc_settings(config, *trial_system(*matched, static_cast<int>(k), config)));
        }
  }
  EXPECT_EQ(t1.candidates.size() * t1.rows.size() * t1.controllers.size(), 72u * 6 * 4);
}
