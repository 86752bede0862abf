// The pieces of `mppi-jump reproduce` that decide numbers: the success rules of Section VI,
// the per-trial seeds, the checks of an experiment file and of the records read back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unistd.h>

#include "mppi_jump/experiment/analysis.hpp"
#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/experiment/report.hpp"
#include "mppi_jump/experiment/reproduce.hpp"
#include "mppi_jump/experiment/results_folder.hpp"
#include "mppi_jump/experiment/success_rules.hpp"
#include "mppi_jump/experiment/trial.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/validation.hpp"

using namespace mppi_jump;
using namespace mppi_jump::engine;
using namespace mppi_jump::experiment;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A tiny quadrotor experiment: new and old on one row (ν = 0.2), `trials` trials of 6 steps.
nlohmann::json tiny_quadrotor_experiment(const std::string& name, int samples, int trials) {
  return {{"name", name}, {"system", "quadrotor"}, {"settings", {{"samples", samples}, {"horizon", 4}, {"steps", 6}}},
          {"trials", trials}, {"seed", 5},
          {"controllers", {{{"name", "new"}, {"settings", {{"controller", "new"}}}}, {{"name", "old"}, {"settings", {{"controller", "old"}}}}}},
          {"success", {{"rule", "quadrotor_crash"}}},
          {"rows", {{{"label", "only"}, {"settings", {{"nu", 0.2}}}, {"paper", {{"new", 100}, {"old", 100}}}}}},
          {"calibration", {{"seed", 9}, {"trials", 1}, {"row", 0}, {"candidates", {{{"lambda", 4.0}}}}, {"rule", "one candidate"}}}};
}

// A cart-pole state history whose angle from upright is `a(t)` (θ = π + a).
Matrix cartpole_states(const std::vector<double>& angle_from_upright) {
  Matrix x = Matrix::Zero(4, static_cast<Eigen::Index>(angle_from_upright.size()));
  for (std::size_t t = 0; t < angle_from_upright.size(); ++t) x(2, static_cast<Eigen::Index>(t)) = kPi + angle_from_upright[t];
  return x;
}

// dt = 0.1: hold 0.5 s = 5 steps, final window 1 s = 10 steps.
const BalanceRule rule{0.3, 0.5, kPi / 2, 1.0};

TEST(BalanceRule, SucceedsWhenBalancedAndNeverLost) {
  std::vector<double> a(40, 0.0);
  for (int t = 0; t < 10; ++t) a[t] = kPi - 0.3 * t;  // swinging up from hanging
  const TaskOutcome o = cartpole_balance_outcome(cartpole_states(a), 0.1, rule);
  EXPECT_TRUE(o.success) << o.reason;
}

TEST(BalanceRule, ASpikeThatDoesNotFellThePoleIsNoFailure) {
  std::vector<double> a(40, 0.0);
  a[20] = 1.2;  // pushed far, but above the horizontal: recovered
  EXPECT_TRUE(cartpole_balance_outcome(cartpole_states(a), 0.1, rule).success);
}

TEST(BalanceRule, FallingAfterBalanceFailsEvenIfRebalancedByTheEnd) {
  // The paper's failure (Fig. 1): lost after a noise spike, then restabilised.
  std::vector<double> a(60, 0.0);
  for (int t = 20; t < 30; ++t) a[t] = 2.0;
  const TaskOutcome o = cartpole_balance_outcome(cartpole_states(a), 0.1, rule);
  EXPECT_FALSE(o.success);
  EXPECT_NE(o.reason.find("lost at 2.00 s"), std::string::npos) << o.reason;
}

TEST(BalanceRule, PassingThroughUprightIsNotBalance) {
  // Within the band for 5 steps only: the hold needs more than hold/dt consecutive steps.
  std::vector<double> a(40, 3.0);
  for (int t = 10; t < 15; ++t) a[t] = 0.0;
  EXPECT_EQ(cartpole_balance_outcome(cartpole_states(a), 0.1, rule).reason, "never balanced");
  for (int t = 10; t < 16; ++t) a[t] = 0.0;  // 6 steps: balanced at step 15, then lost at 16
  EXPECT_NE(cartpole_balance_outcome(cartpole_states(a), 0.1, rule).reason.find("lost at 1.60 s"), std::string::npos);
}

TEST(BalanceRule, NotBalancedAtTheEndFails) {
  std::vector<double> a(40, 0.0);
  a[35] = 0.5;  // outside the band but not fallen, inside the final window
  const TaskOutcome o = cartpole_balance_outcome(cartpole_states(a), 0.1, rule);
  EXPECT_FALSE(o.success);
  EXPECT_NE(o.reason.find("not balanced at the end"), std::string::npos) << o.reason;
  a[35] = 0.0;
  a[28] = 0.5;  // before the final window: fine
  EXPECT_TRUE(cartpole_balance_outcome(cartpole_states(a), 0.1, rule).success);
}

TEST(CrashRule, BelowTheFloorOrNonFiniteIsACrash) {
  Matrix x = Matrix::Zero(13, 10);
  x.row(2).setConstant(1.0);
  EXPECT_TRUE(quadrotor_crash_outcome(x, false).success);
  EXPECT_FALSE(quadrotor_crash_outcome(x, true).success);
  x(2, 7) = -1e-9;
  const TaskOutcome o = quadrotor_crash_outcome(x, false);
  EXPECT_FALSE(o.success);
  EXPECT_NE(o.reason.find("step 7"), std::string::npos);
}

TEST(TrialSeeds, AdjacentBaseSeedsShareNoSamplerSeed) {
  // splitmix64(seed + t) made (s, t) and (s + 1, t - 1) identical; the mixed form must not.
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 1; s <= 20; ++s)
    for (std::uint64_t t = 1; t <= 200; ++t) EXPECT_TRUE(seen.insert(trial_sampler_seed(s, t)).second) << s << " " << t;
  EXPECT_EQ(trial_sampler_seed(42, 0), 42u);
  EXPECT_EQ(trial_sampler_seed(42, 3), splitmix64(splitmix64(42) + 3));
}

TEST(Experiments, ShippedOnesParseAndVaryWhatThePaperVaries) {
  for (const char* name : {"table1", "table2"}) {
    const Experiment e = parse_experiment(shipped_experiment(name));
    EXPECT_EQ(e.name, name);
    // Every row is the same experiment but for ν, Σ_J (and M for Table II's extra rows).
    for (const auto& row : e.rows)
      for (const auto& [key, v] : row.settings.items())
        EXPECT_TRUE(key == "nu" || key == "sigma_j" || key == "samples") << name << " " << key;
  }
  // The compiled-in copies are the files in experiments/ (CMake re-reads them when they change).
  for (const char* name : {"table1", "table2"}) {
    std::ifstream in(std::string(MPPI_JUMP_EXPERIMENTS_DIR) + "/" + name + ".json");
    ASSERT_TRUE(in) << name;
    EXPECT_EQ(nlohmann::json::parse(in), shipped_experiment(name)) << name;
  }
  const Experiment t1 = parse_experiment(shipped_experiment("table1"));
  EXPECT_EQ(trial_config(t1, t1.candidates[0], t1.rows[3], t1.controllers[1], 7).sigma_j.diagonal,
            std::vector<double>{3.0});
  EXPECT_EQ(trial_config(t1, t1.candidates[0], t1.rows[3], t1.controllers[1], 7).controller, "old");
  EXPECT_EQ(trial_config(t1, t1.candidates[0], t1.rows[3], t1.controllers[1], 7).samples, 1000);
}

// Every experiment file in the repository (those run with --experiment too, such as Table II's
// first calibration) parses: parse_experiment builds the settings of every candidate, row and
// controller, so a typo or an out-of-range value is caught here, not hours into a run.
TEST(Experiments, EveryFileInTheRepositoryParses) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(MPPI_JUMP_EXPERIMENTS_DIR)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    std::ifstream in(entry.path());
    const Experiment e = parse_experiment(nlohmann::json::parse(in));
    EXPECT_EQ(e.trials, 100) << entry.path();
    EXPECT_NE(e.seed, e.calibration_seed) << entry.path();
    std::set<std::string> names;
    for (const auto& c : e.controllers) names.insert(c.name);
    // Figures 1-6 and the McNemar column compare these two.
    EXPECT_TRUE(names.count("new") && names.count("old")) << entry.path();
    EXPECT_FALSE(e.rows.empty()) << entry.path();
  }
  EXPECT_GE(files, 3);
}

// The multiverse's files (experiments/multiverse/, written by generate.py from table1.json;
// docs/reproduction/preregistration.md §2 and its amendment 1) are not in experiments/ itself,
// so the test above does not see them. Each parses without running anything -- parse_experiment
// resolves every candidate x row x controller to valid settings (check_every_trial) -- and
// holds what the pre-registration fixes: 25 screening or 100 confirmation trials on seed
// 20171001 or 20172001 + the reading's index (the same index in both stages, distinct across
// readings, never the table's or the calibration's seed); controllers new, old, new-sg (baseline
// old-sg), old-sg; Table I's rows and success rule; Table I's settings plus exactly one knob;
// R3's calibration the shipped one, every other reading's the single fixed candidate N = 50, λ = 2.
// Table II's files (amendment 6) the same with 20 screening trials, seeds 20181001 or 20182001 +
// index, Table II's rows and rule, and its chosen candidate (Σ_D 0.16, 0.16, 0.16, 1; λ = 20)
// fixed; its R3a/R3b scale that Σ_D by ¼ or 4 at every shipped λ, R3c is the tied candidate.
TEST(ExperimentFiles, EveryMultiverseFileParses) {
  const Experiment shipped[2] = {parse_experiment(shipped_experiment("table1")), parse_experiment(shipped_experiment("table2"))};
  const std::filesystem::path dir = std::filesystem::path(MPPI_JUMP_EXPERIMENTS_DIR) / "multiverse";
  std::map<std::string, std::uint64_t> index_of;  // table-reading -> index, from its first file
  std::map<std::string, std::string> reading_of;  // table-index -> reading
  std::map<std::string, std::set<std::string>> stages;
  int files[2] = {0, 0};
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    const std::string stem = entry.path().stem().string();  // table<1|2>-<R>-<stage>
    const auto dash = stem.rfind('-');
    ASSERT_TRUE(stem.rfind("table1-", 0) == 0 || stem.rfind("table2-", 0) == 0) << stem;
    const int table = stem[5] - '1';
    const Experiment& t = shipped[table];
    ++files[table];
    ASSERT_NE(dash, std::string::npos) << stem;
    ASSERT_GT(dash, 7u) << stem;
    const std::string reading = stem.substr(7, dash - 7), stage = stem.substr(dash + 1);
    const std::string tr = stem.substr(0, 6) + "-" + reading;
    ASSERT_TRUE(stage == "screening" || stage == "confirmation") << stem;
    stages[tr].insert(stage);
    std::ifstream in(entry.path());
    ASSERT_TRUE(in) << entry.path();
    Experiment e;
    try {
      e = parse_experiment(nlohmann::json::parse(in));
    } catch (const std::exception& x) {
      ADD_FAILURE() << entry.path() << ": " << x.what();
      continue;
    }
    const bool screening = stage == "screening";
    std::string lower = reading;
    for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    EXPECT_EQ(e.name, "multiverse-" + stem.substr(0, 6) + "-" + lower + (screening ? "" : "-confirmation")) << stem;
    // Table I: 25 screening trials, seeds 20171001/20172001 + index (amendment 1); Table II: 20,
    // seeds 20181001/20182001 + index, R3c = 12 (amendment 6).
    EXPECT_EQ(e.trials, screening ? (table == 0 ? 25 : 20) : 100) << stem;
    const std::uint64_t base = table == 0 ? (screening ? 20171001u : 20172001u) : (screening ? 20181001u : 20182001u);
    ASSERT_GT(e.seed, base) << stem;
    ASSERT_LE(e.seed, base + (table == 0 ? 11 : 12)) << stem;
    const std::uint64_t index = e.seed - base;
    const std::string ti = stem.substr(0, 6) + "-" + std::to_string(index);
    if (index_of.count(tr)) {
      EXPECT_EQ(index_of[tr], index) << stem << ": not the index of the reading's other file";
    } else {
      EXPECT_EQ(reading_of.count(ti), 0u) << stem << ": index " << index << " is also " << reading_of[ti] << "'s";
      index_of[tr] = index;
      reading_of[ti] = reading;
    }
    EXPECT_NE(e.seed, t.seed) << stem;
    EXPECT_NE(e.seed, e.calibration_seed) << stem;
    EXPECT_EQ(e.system, t.system) << stem;
    ASSERT_EQ(e.controllers.size(), 4u) << stem;
    const char* names[] = {"new", "old", "new-sg", "old-sg"};
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(e.controllers[k].name, names[k]) << stem;
      EXPECT_EQ(e.controllers[k].baseline, k == 2 ? "old-sg" : "") << stem;
    }
    ASSERT_EQ(e.rows.size(), t.rows.size()) << stem;
    for (std::size_t r = 0; r < e.rows.size(); ++r) {
      EXPECT_EQ(e.rows[r].label, t.rows[r].label) << stem;
      EXPECT_EQ(e.rows[r].settings, t.rows[r].settings) << stem;
    }
    EXPECT_EQ(e.source["success"], t.source["success"]) << stem;
    int extra = 0;
    for (const auto& [key, v] : e.settings.items()) {
      if (t.settings.contains(key))
        EXPECT_EQ(v, t.settings[key]) << stem << " " << key;
      else
        extra += key != "ess_band_high";  // R8's band is one knob of two numbers
    }
    for (const auto& [key, v] : t.settings.items()) EXPECT_TRUE(e.settings.contains(key)) << stem << " " << key;
    const bool sigma_d_reading = table == 1 && reading.rfind("R3", 0) == 0;  // Table II's Σ_D is a candidate's
    EXPECT_EQ(extra, sigma_d_reading ? 0 : 1) << stem << ": a reading changes one knob of its table";
    // The shipped chosen candidate (Table I: N = 50, λ = 2; Table II: Σ_D 0.16, 0.16, 0.16, 1, λ = 20).
    const nlohmann::json chosen = table == 0 ? nlohmann::json{{"horizon", 50}, {"lambda", 2.0}}
                                             : nlohmann::json{{"lambda", 20.0}, {"sigma_d", {0.16, 0.16, 0.16, 1.0}}};
    if (table == 0 && reading.rfind("R3", 0) == 0) {
      EXPECT_EQ(e.candidates, t.candidates) << stem;
      EXPECT_EQ(e.calibration_seed, t.calibration_seed) << stem;
      EXPECT_EQ(e.calibration_trials, t.calibration_trials) << stem;
    } else if (sigma_d_reading && reading != "R3c") {
      // Σ_D × ¼ or × 4 of the chosen, at every λ of the shipped candidates, by the shipped rule.
      const double f = reading == "R3a" ? 0.25 : 4.0;
      std::set<double> lambdas;
      for (const auto& c : t.candidates) lambdas.insert(c["lambda"].get<double>());
      ASSERT_EQ(e.candidates.size(), lambdas.size()) << stem;
      for (const auto& c : e.candidates) {
        EXPECT_EQ(lambdas.count(c["lambda"].get<double>()), 1u) << stem;
        for (std::size_t i = 0; i < 4; ++i)
          EXPECT_DOUBLE_EQ(c["sigma_d"][i].get<double>(), f * chosen["sigma_d"][i].get<double>()) << stem;
      }
      EXPECT_EQ(e.calibration_seed, t.calibration_seed) << stem;
      EXPECT_EQ(e.calibration_trials, t.calibration_trials) << stem;
    } else if (sigma_d_reading) {  // R3c: the second calibration's tied candidate, fixed
      ASSERT_EQ(e.candidates.size(), 1u) << stem;
      EXPECT_EQ(e.candidates[0], t.candidates[3]) << stem;
      EXPECT_EQ(e.calibration_trials, 1) << stem;
    } else {
      ASSERT_EQ(e.candidates.size(), 1u) << stem;
      EXPECT_EQ(e.candidates[0], chosen) << stem;
      EXPECT_EQ(e.calibration_trials, 1) << stem;
    }
  }
  for (const auto& [reading, s] : stages) EXPECT_EQ(s.size(), 2u) << reading << ": a screening and a confirmation file";
  EXPECT_EQ(files[0], 22);  // R1, R2a, R2b, R3a, R3b, R4, R5a, R5b, R6, R7, R8
  EXPECT_EQ(files[1], 24);  // and R3c
}

std::string error_of(const nlohmann::json& j) {
  try {
    parse_experiment(j);
  } catch (const InvalidSetting& e) {
    return e.what();
  }
  return "";
}

TEST(Experiments, BadFilesAreRefusedNamingTheField) {
  const nlohmann::json good = shipped_experiment("table1");
  auto with = [&](const std::string& key, const nlohmann::json& v) {
    nlohmann::json j = good;
    j[key] = v;
    return j;
  };
  EXPECT_NE(error_of(with("trials", 0)).find("experiment.trials"), std::string::npos);
  EXPECT_NE(error_of(with("trials", "ten")).find("experiment.trials"), std::string::npos);
  EXPECT_NE(error_of(with("rows", nlohmann::json::array())).find("experiment.rows"), std::string::npos);
  EXPECT_NE(error_of(with("colour", 1)).find("experiment.colour"), std::string::npos);
  EXPECT_NE(error_of(with("name", "Table 1")).find("experiment.name"), std::string::npos);
  EXPECT_NE(error_of(with("success", {{"rule", "quadrotor_crash"}})).find("success.rule"), std::string::npos);
  nlohmann::json j = good;
  j["calibration"]["seed"] = j["seed"];
  EXPECT_NE(error_of(j).find("calibration.seed"), std::string::npos);
  j = good;
  j["controllers"].erase(1);  // no "old"
  EXPECT_NE(error_of(j).find("experiment.controllers"), std::string::npos);
  j = good;
  j["rows"][0]["settings"]["nu"] = 60.0;  // ν Δt ≥ 1
  EXPECT_NE(error_of(j).find("nu*dt must be < 1"), std::string::npos) << error_of(j);
  j = good;
  j["rows"][0]["settings"]["seed"] = 3;
  EXPECT_NE(error_of(j).find("experiment.rows[].settings: must not set system or seed"), std::string::npos) << error_of(j);
  j = good;
  j["rows"][0]["paper"] = {{"new", 101}};
  EXPECT_NE(error_of(j).find("experiment.rows[].paper.new"), std::string::npos) << error_of(j);
  j = good;
  j["rows"][0]["label"] = "a \"quoted\" row";
  EXPECT_NE(error_of(j).find("experiment.rows[].label"), std::string::npos) << error_of(j);
  j = good;
  j["controllers"][2]["name"] = "new/sg";
  EXPECT_NE(error_of(j).find("experiment.controllers[].name"), std::string::npos) << error_of(j);
  j = good;
  j["trajectory_stride"] = "five";  // a wrong type read with a default: named, exit 2, not an internal error
  EXPECT_NE(error_of(j).find("experiment"), std::string::npos) << error_of(j);
  j = good;
  j.erase("calibration");
  EXPECT_NE(error_of(j).find("experiment.calibration"), std::string::npos);
  // A baseline names another controller: not old (every one is paired with old), not itself.
  ASSERT_EQ(good["controllers"][2]["name"], "new-sg");
  for (const nlohmann::json& bad : {nlohmann::json("old"), nlohmann::json("new-sg"), nlohmann::json("old-gs"),
                                    nlohmann::json(3)}) {
    j = good;
    j["controllers"][2]["baseline"] = bad;
    EXPECT_NE(error_of(j).find("experiment.controllers[].baseline"), std::string::npos) << bad << ": " << error_of(j);
  }
  j = good;
  j["controllers"][2]["baseline"] = "new-brownian";
  EXPECT_EQ(error_of(j), "");
}

// The committed reproduction (docs/reproduction/table{1,2}) is a run of the shipped experiment
// or one the shipped experiment extends, so `reproduce all --out docs/reproduction` resumes or
// grows it instead of refusing it.
TEST(ResultsFolder, TheCommittedReproductionIsExtendedByTheShippedExperiments) {
  for (const char* name : {"table1", "table2"}) {
    const std::filesystem::path p =
        std::filesystem::path(MPPI_JUMP_EXPERIMENTS_DIR) / ".." / "docs" / "reproduction" / name / "manifest.json";
    std::ifstream in(p);
    ASSERT_TRUE(in) << p;
    const nlohmann::json committed = nlohmann::json::parse(in);
    const nlohmann::json shipped = manifest_of(parse_experiment(shipped_experiment(name)), {});
    EXPECT_TRUE(committed == shipped || extends_run(committed, shipped)) << name;
  }
}

// A folder grows by controllers appended (a trial's noise does not depend on the list) and by a
// new title, notes or baseline; any other change is another run.
TEST(ResultsFolder, ExtendsARunOnlyByWhatNoRecordDependsOn) {
  const Experiment e = parse_experiment(shipped_experiment("table1"));
  const nlohmann::json full = manifest_of(e, {});
  nlohmann::json fewer = full;
  auto& list = fewer["experiment"]["controllers"];
  list.erase(list.size() - 1);                 // without old-sg
  list[2].erase("baseline");                   // new-sg without its baseline
  EXPECT_TRUE(extends_run(fewer, full));
  EXPECT_FALSE(extends_run(full, fewer));      // dropping a controller
  EXPECT_TRUE(extends_run(full, full));
  nlohmann::json retitled = full;
  retitled["experiment"]["title"] = "another title";
  retitled["experiment"]["notes"] = "other notes";
  EXPECT_TRUE(extends_run(full, retitled));
  nlohmann::json changed = full;
  changed["experiment"]["controllers"][1]["settings"]["law"] = "sg";  // old changed
  EXPECT_FALSE(extends_run(full, changed));
  nlohmann::json reordered = fewer;
  std::swap(reordered["experiment"]["controllers"][0], reordered["experiment"]["controllers"][1]);
  EXPECT_FALSE(extends_run(reordered, full));
  nlohmann::json other_seed = full;
  other_seed["experiment"]["seed"] = 1;
  EXPECT_FALSE(extends_run(full, other_seed));
  nlohmann::json shard = full;
  shard["shard"] = "0/2";
  EXPECT_FALSE(extends_run(full, shard));
}

}  // namespace

// Each trial of a row is its own episode, and the report pairs trial t of a controller with
// trial t of old (C++; the script check is reproduce.pipeline's planted step). A tiny quadrotor experiment is run, its row-0
// outcomes are replaced by a planted table — new succeeds in trials 0, 2, 3, old only in 1 —
// and the report is rebuilt from the records: successes 3 and 1, b = 3, c = 1, exact McNemar
// p = 2·P(X ≤ 1 | 4, ½) = 0.625. Pairing t with t + 1 would give b = 2, c = 0.
TEST(ReproduceReport, TrialsAreTheirOwnAndPairedByIndex) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("mppi_jump_pairing_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const nlohmann::json experiment = tiny_quadrotor_experiment("pairing", 8, 4);
  std::ofstream(dir / "experiment.json") << experiment.dump();
  ReproduceOptions o;
  o.targets = {"table2"};
  o.out = (dir / "out").string();
  o.experiment_files = {(dir / "experiment.json").string()};
  o.draw = false;
  ASSERT_EQ(run_reproduce(o), 0);
  const fs::path folder = dir / "out" / "pairing";
  // Before planting: trial t is the episode of (seed, t) — here trial 2 rerun directly through
  // the settings layer — and the trials of the row differ (a reproduce that ran every trial as
  // trial 0 would record one episode four times).
  {
    const Experiment e = parse_experiment(experiment);
    const auto system = make_system("quadrotor");
    std::map<std::pair<std::string, int>, nlohmann::json> rec;
    const auto cost = [&](const std::string& name, int t) { return rec.at(std::make_pair(name, t))["running_cost"].get<double>(); };
    std::ifstream in(folder / "trials.jsonl");
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json r = nlohmann::json::parse(line);
      if (r["phase"] == "table") rec[std::make_pair(r["controller"].get<std::string>(), r["trial"].get<int>())] = r;
    }
    ASSERT_EQ(rec.size(), 8u);
    for (int c = 0; c < 2; ++c) {
      const std::string name = e.controllers[static_cast<std::size_t>(c)].name;
      const Config config = trial_config(e, e.candidates[0], e.rows[0], e.controllers[static_cast<std::size_t>(c)], e.seed);
      const EpisodeResult direct = optimized::run_episode(*system, make_mpc_settings(config, *system, 2));
      EXPECT_EQ(cost(name, 2), direct.running_cost) << name;
      std::set<double> costs;
      for (int t = 0; t < 4; ++t) costs.insert(cost(name, t));
      EXPECT_EQ(costs.size(), 4u) << name;
    }
  }
  const std::map<std::string, std::vector<bool>> plan = {{"new", {true, false, true, true}}, {"old", {false, true, false, false}}};
  std::vector<std::string> lines;
  {
    std::ifstream in(folder / "trials.jsonl");
    for (std::string line; std::getline(in, line);) {
      nlohmann::json r = nlohmann::json::parse(line);
      if (r["phase"] == "table") r["success"] = plan.at(r["controller"].get<std::string>())[r["trial"].get<std::size_t>()];
      lines.push_back(r.dump());
    }
  }
  ASSERT_EQ(lines.size(), 8u);
  {
    std::ofstream out(folder / "trials.jsonl");
    for (const auto& line : lines) out << line << '\n';
  }
  fs::remove(folder / "report.md");
  fs::remove(folder / "summary.json");
  ASSERT_EQ(run_reproduce(o), 0);  // every trial is done: the report comes from the records alone
  std::ifstream in(folder / "summary.json");
  const nlohmann::json row = nlohmann::json::parse(in)["rows"][0]["controllers"];
  EXPECT_EQ(row["new"]["successes"], 3);
  EXPECT_EQ(row["old"]["successes"], 1);
  EXPECT_EQ(row["new"]["mcnemar_vs_old"]["b"], 3);
  EXPECT_EQ(row["new"]["mcnemar_vs_old"]["c"], 1);
  EXPECT_DOUBLE_EQ(row["new"]["mcnemar_vs_old"]["p"].get<double>(), 0.625);
  fs::remove_all(dir);
}

// R8's records (errata E21): with an ESS band, a trial's record holds the 10th, 50th and 90th
// percentiles of the temperatures its weights were adapted to (one per iteration, the episode's
// own EpisodeResult::temperatures); at the paper's fixed λ the record has no such field, so
// every other record keeps its bytes.
TEST(TrialRecord, TheAdaptedTemperaturesAreRecordedOnlyWithAnEssBand) {
  nlohmann::json experiment = tiny_quadrotor_experiment("band", 40, 1);
  const Experiment fixed = parse_experiment(experiment);
  for (const auto& controller : fixed.controllers) {
    const Trial t = run_trial(fixed, 0, fixed.rows[0], controller, 0, fixed.seed);
    EXPECT_TRUE(t.episode.temperatures.empty()) << controller.name;
    for (const char* key : {"temperature_p10", "temperature_median", "temperature_p90"})
      EXPECT_FALSE(t.record.contains(key)) << controller.name << " " << key;
  }
  experiment["settings"]["ess_band_low"] = 0.05;
  experiment["settings"]["ess_band_high"] = 0.2;
  const Experiment banded = parse_experiment(experiment);
  for (const auto& controller : banded.controllers) {
    const Trial t = run_trial(banded, 0, banded.rows[0], controller, 0, banded.seed);
    ASSERT_EQ(t.episode.temperatures.size(), t.episode.effective_sample_sizes.size()) << controller.name;
    ASSERT_FALSE(t.episode.temperatures.empty()) << controller.name;
    std::vector<double> sorted = t.episode.temperatures;
    std::sort(sorted.begin(), sorted.end());
    const double med = sorted.size() % 2 ? sorted[sorted.size() / 2]
                                         : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
    EXPECT_DOUBLE_EQ(t.record.at("temperature_median").get<double>(), med) << controller.name;
    EXPECT_LE(t.record.at("temperature_p10").get<double>(), t.record.at("temperature_median").get<double>());
    EXPECT_LE(t.record.at("temperature_median").get<double>(), t.record.at("temperature_p90").get<double>());
    EXPECT_GE(t.record.at("temperature_p10").get<double>(), sorted.front());
    EXPECT_LE(t.record.at("temperature_p90").get<double>(), sorted.back());
  }
}

// Fig. 1's trial rule (choose_figure1): the first trial where new succeeded and old lost its
// balance at B s with a true jump in [B - 1 s, B]. The jump times here are the episodes' own
// (EpisodeResult::true_jumps of old's run, the steps the world jumped at), not the rule's
// noise-only draw, so a rule reading another trial's or another stream's jumps fails. Outcomes
// are planted around one isolated jump s of trial a: B = s + 1 and B = s are in the window,
// B = s + 1.02 and B = s - 0.02 are not; an earlier trial b, where old lost its balance with no
// jump in the second before, is the fallback.
TEST(Figure1Rule, OldLostShortlyAfterATrueJumpAndNewSucceeded) {
  const nlohmann::json file = {
      {"name", "figure1"}, {"system", "cartpole"}, {"settings", {{"samples", 8}, {"horizon", 4}, {"steps", 150}}},
      {"trials", 12}, {"seed", 7}, {"figure1_row", 0},
      {"controllers", {{{"name", "new"}, {"settings", {{"controller", "new"}}}}, {{"name", "old"}, {"settings", {{"controller", "old"}}}}}},
      {"success", {{"rule", "cartpole_balance"}}},
      {"rows", {{{"label", "only"}, {"settings", {{"nu", 0.5}}}, {"paper", {{"new", 100}, {"old", 100}}}}}},
      {"calibration", {{"seed", 9}, {"trials", 1}, {"row", 0}, {"candidates", {{{"lambda", 4.0}}}}, {"rule", "one candidate"}}}};
  const Experiment e = parse_experiment(file);
  const auto system = make_system("cartpole");
  const Config config = trial_config(e, e.candidates[0], e.rows[0], controller_named(e, "old"), e.seed);
  std::vector<std::vector<double>> jumps(12);
  for (int t = 0; t < 12; ++t) {
    const EpisodeResult ep = optimized::run_episode(*system, make_mpc_settings(config, *system, static_cast<std::uint64_t>(t)));
    for (std::size_t i = 0; i < ep.true_jumps.size(); ++i)
      if (ep.true_jumps[i]) jumps[static_cast<std::size_t>(t)].push_back(static_cast<double>(i) * config.dt);
    EXPECT_EQ(true_jump_times(e, 0, 0, t), jumps[static_cast<std::size_t>(t)]) << "trial " << t;
  }
  // Trial b: a time B at which old may lose its balance with no jump in the second before it.
  const auto quiet_time = [&](int t) {
    for (double B = 1.0; B <= 2.9; B += 0.02) {
      bool none = true;
      for (double k : jumps[static_cast<std::size_t>(t)]) none = none && !(k >= B - 1.0 - 1e-9 && k <= B + 1e-9);
      if (none) return B;
    }
    return -1.0;
  };
  int b = 0;
  while (b < 11 && quiet_time(b) < 0) ++b;
  const double quiet = quiet_time(b);
  ASSERT_GE(quiet, 0) << "no trial with a quiet second: pick another seed";
  // Trial a > b: a jump s with no other jump within 1.1 s of it.
  int a = -1;
  double s = 0;
  for (int t = b + 1; t < 12 && a < 0; ++t)
    for (double j : jumps[static_cast<std::size_t>(t)]) {
      bool alone = j >= 1.1;
      for (double k : jumps[static_cast<std::size_t>(t)]) alone = alone && (k == j || std::abs(k - j) > 1.1);
      if (alone && a < 0) a = t, s = j;
    }
  ASSERT_GT(a, b) << "no isolated jump after trial " << b << ": pick another seed";
  const auto lost = [](double B) {
    char text[100];
    std::snprintf(text, sizeof text, "balanced at 0.50 s, lost at %.2f s (1.60 rad from upright)", B);
    return std::string(text);
  };
  const auto records = [&](double B, bool new_succeeds_in_a) {
    std::map<std::string, nlohmann::json> done;
    for (int t = 0; t < 12; ++t) {
      done[job_key(false, 0, "new", t)] = {{"success", t != a || new_succeeds_in_a}, {"outcome", "balanced from 0.50 s to the end"}};
      done[job_key(false, 0, "old", t)] = {{"success", true}, {"outcome", "balanced from 0.50 s to the end"}};
    }
    done[job_key(false, 0, "old", b)] = {{"success", false}, {"outcome", lost(quiet)}};
    done[job_key(false, 0, "old", a)] = {{"success", false}, {"outcome", lost(B)}};
    return done;
  };
  for (const double B : {s + 1.0, s + 0.5, s}) {
    const Figure1Choice f = choose_figure1(e, records(B, true), 0);
    EXPECT_EQ(f.trial, a) << "lost at " << B;
    EXPECT_DOUBLE_EQ(f.jump_time, s) << "lost at " << B;
    EXPECT_NE(f.why.find("after a true jump"), std::string::npos) << f.why;
    EXPECT_EQ(figure1_summary(f)["jump_time"], s);
  }
  for (const double B : {s + 1.02, s - 0.02}) {  // just outside the window: the first fallback
    const Figure1Choice f = choose_figure1(e, records(B, true), 0);
    EXPECT_EQ(f.trial, b) << "lost at " << B;
    EXPECT_LT(f.jump_time, 0);
    EXPECT_NE(f.why.find("the first trial where old failed and new succeeded"), std::string::npos) << f.why;
    EXPECT_FALSE(figure1_summary(f).contains("jump_time"));
  }
  {  // new failed in trial a: the story needs new to succeed
    const Figure1Choice f = choose_figure1(e, records(s + 0.5, false), 0);
    EXPECT_EQ(f.trial, b);
  }
  {  // new failed wherever old did: the last fallback, the first trial where old failed
    auto done = records(s + 0.5, false);
    done[job_key(false, 0, "new", b)]["success"] = false;
    const Figure1Choice f = choose_figure1(e, done, 0);
    EXPECT_EQ(f.trial, b);
    EXPECT_NE(f.why.find("no trial where old failed and new succeeded"), std::string::npos) << f.why;
  }
  {  // old never failed: trial 0
    std::map<std::string, nlohmann::json> done;
    for (int t = 0; t < 12; ++t)
      for (const char* name : {"new", "old"}) done[job_key(false, 0, name, t)] = {{"success", true}, {"outcome", "balanced"}};
    EXPECT_EQ(choose_figure1(e, done, 0).trial, 0);
    EXPECT_NE(choose_figure1(e, done, 0).why.find("never failed"), std::string::npos);
  }
}

// The loss time is read back from the outcome the balance rule writes, and only from it.
TEST(Figure1Rule, TheLossTimeIsReadFromTheBalanceRulesOutcome) {
  std::vector<double> a(40, 0.0);
  for (std::size_t t = 30; t < 40; ++t) a[t] = 2.0;  // balanced from the start, falls at step 30
  const TaskOutcome o = cartpole_balance_outcome(cartpole_states(a), 0.1, rule);
  ASSERT_FALSE(o.success);
  ASSERT_TRUE(balance_lost_at(o.reason).has_value()) << o.reason;
  EXPECT_NEAR(*balance_lost_at(o.reason), 3.0, 1e-12);
  EXPECT_FALSE(balance_lost_at("never balanced").has_value());
  EXPECT_FALSE(balance_lost_at("not balanced at the end (0.40 rad from upright in the final 1.00 s)").has_value());
  EXPECT_FALSE(balance_lost_at("balanced from 0.50 s to the end").has_value());
}

// Found while adding fuzz/fuzz_experiment.cpp: `--trials N` with an experiment file that is
// JSON but not an object (5, [1]) threw nlohmann's type_error out of j["trials"], an internal
// error (exit 1) instead of the named refusal it gets without --trials.
TEST(Experiments, NotAnObjectIsRefusedWithOrWithoutTrials) {
  for (const char* text : {"5", "[1]", "\"table1\""})
    for (const int trials : {0, 3}) {
      std::istringstream in(text);
      try {
        (void)parse_experiment_text(in, "e.json", trials);
        ADD_FAILURE() << text << " parsed";
      } catch (const InvalidSetting& x) {
        EXPECT_STREQ(x.what(), "invalid experiment: must be a JSON object") << text << " --trials " << trials;
      }
    }
}

namespace {

// A record of trials.jsonl as run_jobs writes it.
nlohmann::json trial_record() {
  return nlohmann::json::parse(R"({"aborted":false,"controller":"new","ess_median":4.5,"ess_min":1.0,"ess_p10":1.2,)"
                               R"("ess_p90":9.0,"final_state":[0.1,0.2,3.1,0.0],"key":"t/1/new/2","nonfinite_samples":0,)"
                               R"("outcome":"never balanced","phase":"table","row":1,"running_cost":5146.1,"samples":64,)"
                               R"("steps_executed":150,"success":false,"task":"not upright","task_success":false,)"
                               R"("trial":2,"true_jumps":0})");
}

std::string error_of_records(const std::string& text) {
  try {
    (void)parse_records(text, "trials.jsonl");
  } catch (const InvalidSetting& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Found while adding fuzz/fuzz_records.cpp (by reading what a resume and a merge do with the
// records): a record whose row disagreed with its key was found by its key and indexed the
// experiment's rows by its field (trials.csv: a read past the end of the rows, undefined
// behaviour; the parent commit's program wrote trials.csv with a garbage label, or failed
// writing it), and a trial index of 2^31 - 1 overflowed the trial count (trial + 1). Both are
// now refused as corrupted, naming the file and line, before anything is written.
TEST(Records, ARecordMustBeOfItsOwnKeyAndInRange) {
  const nlohmann::json good = trial_record();
  EXPECT_EQ(parse_records(good.dump() + "\n", "trials.jsonl").records.size(), 1u);
  EXPECT_EQ(parse_records(good.dump() + "\n" + good.dump().substr(0, 20), "trials.jsonl").complete_bytes,
            good.dump().size() + 1);  // an interrupted append is not a line
  auto with = [&](const std::string& key, const nlohmann::json& v) {
    nlohmann::json r = good;
    r[key] = v;
    return "\n" + r.dump() + "\n";  // line 2
  };
  const std::string refused = "invalid results: 'trials.jsonl' line 2 is corrupted or from another version";
  for (const auto& [key, v] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"row", 99}, {"row", -1}, {"trial", 3}, {"trial", 2147483647}, {"trial", 1000000},
           {"controller", "old"}, {"phase", "calibration"}, {"phase", "tables"}, {"key", "t/1/new/2/"},
           {"samples", -64}, {"nonfinite_samples", 18446744073709551615ull}, {"true_jumps", 2.5}}) {
    const std::string text = good.dump() + with(key, v);
    EXPECT_EQ(error_of_records(text).rfind(refused, 0), 0u) << key << " " << v.dump() << ": " << error_of_records(text);
  }
  // A calibration record of the same key is its own (c/...).
  nlohmann::json cal = good;
  cal["phase"] = "calibration";
  cal["key"] = "c/1/new/2";
  EXPECT_EQ(error_of_records(cal.dump() + "\n"), "");
}

// The same end to end: a resumed folder whose record disagrees with its key is refused, and
// nothing in the folder changes.
TEST(Records, AResumeRefusesARecordOfAnotherRow) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("mppi_jump_records_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  nlohmann::json experiment = shipped_experiment("table2");
  experiment["settings"] = {{"samples", 8}, {"horizon", 4}, {"steps", 6}};
  experiment["rows"] = {{{"label", "only"}, {"settings", {{"nu", 0.2}}}}};
  experiment["controllers"] = {{{"name", "new"}, {"settings", {{"controller", "new"}}}},
                               {{"name", "old"}, {"settings", {{"controller", "old"}}}}};
  experiment["trials"] = 2;
  experiment["calibration"]["trials"] = 1;
  experiment["calibration"]["row"] = 0;
  experiment["calibration"]["candidates"] = {{{"lambda", 4.0}}};
  std::ofstream(dir / "experiment.json") << experiment.dump();
  ReproduceOptions o;
  o.targets = {"table2"};
  o.out = (dir / "out").string();
  o.experiment_files = {(dir / "experiment.json").string()};
  o.draw = false;
  ASSERT_EQ(run_reproduce(o), 0);
  const fs::path trials = dir / "out" / experiment["name"].get<std::string>() / "trials.jsonl";
  std::vector<std::string> lines;
  {
    std::ifstream in(trials);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 4u);
  nlohmann::json r = nlohmann::json::parse(lines[1]);
  r["row"] = 5;
  lines[1] = r.dump();
  {
    std::ofstream out(trials);
    for (const auto& line : lines) out << line << '\n';
  }
  const std::string before = read_text(trials);
  try {
    (void)run_reproduce(o);
    ADD_FAILURE() << "a record of another row was accepted";
  } catch (const InvalidSetting& x) {
    EXPECT_NE(std::string(x.what()).find("trials.jsonl' line 2 is corrupted"), std::string::npos) << x.what();
  }
  EXPECT_EQ(read_text(trials), before);
  fs::remove_all(dir);
}

// A kept trajectory is read back by the engine's one CSV reader (issue 18): a diverged state's
// "nan" and "inf" are numbers there; a missing file, a cell that is no number and a short row are
// refused naming the trajectory.
TEST(Trajectories, ReadBackWithNonFiniteStatesAndRefusedWhenBroken) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("mppi-jump-trajectories-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  std::vector<std::string> header;
  const Matrix m = read_trajectory(write("ok.csv", "t,x,y\n0,1,2\n0.1,nan,-inf\n"), header);
  EXPECT_EQ(header, (std::vector<std::string>{"t", "x", "y"}));
  ASSERT_EQ(m.rows(), 2);
  EXPECT_EQ(m(0, 2), 2.0);
  EXPECT_TRUE(std::isnan(m(1, 1)));
  EXPECT_EQ(m(1, 2), -std::numeric_limits<double>::infinity());
  auto refused = [&](const fs::path& p, const std::string& what) {
    try {
      read_trajectory(p, header);
      ADD_FAILURE() << p << " was read";
    } catch (const InvalidSetting& e) {
      EXPECT_EQ(std::string(e.what()), "invalid results: the trajectory '" + p.string() + "' is " + what);
    }
  };
  refused(dir / "absent.csv", "missing");
  refused(write("empty.csv", ""), "missing");
  refused(write("word.csv", "t,x\n0,abc\n"), "corrupted");
  refused(write("short.csv", "t,x\n0\n"), "corrupted");
  fs::remove_all(dir);
}

// The calibration's closing sentence when no candidate is eligible names whose weights collapse
// in every candidate and, for the other controller, the candidates that reach the floor: "(old's
// do not)" was read as "in no candidate" where old's reached 3 % in one candidate of four.
TEST(CalibrationReport, TheCollapseSentenceNamesTheCandidatesThatReachTheFloor) {
  Experiment e = parse_experiment(tiny_quadrotor_experiment("collapse", 8, 1));
  ASSERT_DOUBLE_EQ(e.min_ess_fraction, 0.03);
  const auto summaries = [](std::vector<std::pair<double, double>> new_old) {
    std::vector<CandidateSummary> cal;
    for (const auto& [n, o] : new_old) cal.push_back(CandidateSummary{{}, {{"new", n}, {"old", o}}, 0, 0, {}});
    return cal;
  };
  const std::string head = "No candidate reaches 3% for both controllers: ";
  EXPECT_EQ(calibration_collapse_sentence(e, summaries({{0.0003, 0.0003}, {0.0003, 0.0003}})),
            head + "the weights collapse onto a few samples in every candidate.");
  EXPECT_EQ(calibration_collapse_sentence(e, summaries({{0.0003, 0.0003}, {0.0003, 0.0003}, {0.0003, 0.0003}, {0.0003, 0.79}})),
            head + "new's weights collapse onto a few samples in every candidate (old's reach 3% in candidate 3 only).");
  EXPECT_EQ(calibration_collapse_sentence(e, summaries({{0.001, 0.001}, {0.001, 0.77}, {0.001, 0.03}, {0.001, 0.9}})),
            head + "new's weights collapse onto a few samples in every candidate (old's reach 3% in candidates 1, 2 and 3 only).");
  EXPECT_EQ(calibration_collapse_sentence(e, summaries({{0.001, 0.5}, {0.001, 0.6}})),
            head + "new's weights collapse onto a few samples in every candidate (old's reach 3% in every candidate).");
  EXPECT_EQ(calibration_collapse_sentence(e, summaries({{0.5, 0.001}, {0.001, 0.001}, {0.04, 0.001}})),
            head + "old's weights collapse onto a few samples in every candidate (new's reach 3% in candidates 0 and 2 only).");
  EXPECT_EQ(calibration_collapse_sentence(e, summaries({{0.5, 0.001}, {0.001, 0.5}})),
            head + "in every candidate, new's or old's weights collapse onto a few samples.");
  e.min_ess_fraction = 0.1;  // the floor is the experiment's, in the sentence and the test
  EXPECT_EQ(calibration_collapse_sentence(e, summaries({{0.05, 0.2}})),
            "No candidate reaches 10% for both controllers: new's weights collapse onto a few samples in every candidate (old's reach 10% in every candidate).");
}
