// The engine's one settings table and its operations, observed from outside (issue 18): every
// key of the table reads from JSON and from a flag's text into the member it names, and back
// out; the fuzz dictionary holds every key and choice; the implementation registry holds both
// implementations, which agree; the operations equal the library calls they stand for.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/engine/records.hpp"
#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/validation.hpp"

using namespace mppi_jump;
using namespace mppi_jump::engine;
using nlohmann::json;

namespace {

// A value away from the cart pole's default for each key, as JSON and as a flag's text.
struct Value {
  json as_json;
  std::string as_text;
};
const std::map<std::string, Value> kValues = {
    {"system", {"quadrotor", "quadrotor"}}, {"dt", {0.03, "0.03"}},
    {"sigma_d", {0.2, "0.2"}},              {"nu", {0.7, "0.7"}},
    {"sigma_j", {1.5, "1.5"}},              {"jump_scaling", {"sde", "sde"}},
    {"seed", {987, "987"}},                 {"initial_state", {{1.0, 2.0, 3.0, 4.0}, "1,2,3,4"}},
    {"controller", {"old", "old"}},         {"law", {"sg", "sg"}},
    {"importance_noise", {"brownian", "brownian"}}, {"samples", {31, "31"}},
    {"horizon", {17, "17"}},                {"lambda", {3.25, "3.25"}},
    {"exploration", {1.75, "1.75"}},        {"alpha", {0.4, "0.4"}},
    {"alpha_decay", {0.6, "0.6"}},          {"alpha_offset", {5.0, "5"}},
    {"steps", {12, "12"}},                  {"iterations", {2, "2"}},
    {"cross_term", {0.5, "0.5"}},           {"sampler_nu_factor", {0.5, "0.5"}},
    {"sampler_sigma_j_factor", {2.0, "2"}}, {"ess_band_low", {0.05, "0.05"}},
    {"ess_band_high", {0.2, "0.2"}},
    {"sigma_j_reading", {"standard_deviation", "standard_deviation"}},
    {"cart_position_weight", {10.0, "10"}},
};

}  // namespace

TEST(SettingsTable, EveryKeyHasAValueHereAndEveryValueAKey) {
  std::set<std::string> keys;
  for (const SettingField& f : setting_fields()) {
    EXPECT_TRUE(keys.insert(f.key).second) << "duplicate key " << f.key;
    EXPECT_TRUE(kValues.count(f.key)) << "the test has no value for " << f.key;
    EXPECT_EQ(find_setting(f.key), &f);
  }
  EXPECT_EQ(keys.size(), kValues.size());
  EXPECT_EQ(find_setting("no_such_key"), nullptr);
}

// Each key alone: from JSON and from text it changes exactly its own key of to_json.
TEST(SettingsTable, EachKeyReadsIntoItsOwnMemberFromJsonAndFromText) {
  const json defaults = to_json(default_config("cartpole"));
  for (const SettingField& f : setting_fields()) {
    if (std::string(f.key) == "system") continue;  // changes every default (below)
    const Value& v = kValues.at(f.key);
    Config from_json = default_config("cartpole");
    apply_json(from_json, json{{f.key, v.as_json}});
    Config from_text = default_config("cartpole");
    apply_text(from_text, f, v.as_text);
    json expected = defaults;
    expected[f.key] = v.as_json;
    EXPECT_EQ(to_json(from_json), expected) << f.key;
    EXPECT_EQ(to_json(from_text), expected) << f.key;
  }
  Config c = default_config("cartpole");
  apply_text(c, *find_setting("system"), "quadrotor");
  EXPECT_EQ(c.system, "quadrotor");
}

// The settings added after results were committed (sigma_j_reading, cart_position_weight) are
// left out of to_json at their defaults, so the settings written by run --json, compare's
// results, checkpoints and the reports are the bytes of before; given, they are written.
TEST(SettingsTable, SettingsAddedLaterAreOmittedAtTheirDefaults) {
  const std::vector<std::string> before = {"alpha", "alpha_decay", "alpha_offset", "controller", "dt", "exploration",
                                           "horizon", "importance_noise", "iterations", "jump_scaling", "lambda", "law",
                                           "nu", "samples", "seed", "sigma_d", "sigma_j", "steps", "system"};
  for (const char* system : {"cartpole", "quadrotor"}) {
    std::vector<std::string> keys;
    const json j = to_json(default_config(system));
    for (const auto& item : j.items()) keys.push_back(item.key());
    EXPECT_EQ(keys, before) << system;
  }
  Config c = default_config("cartpole");
  c.sigma_j_reading = "standard_deviation";
  c.cart_position_weight = 1.0;  // given, even at the cart pole's own value: written
  const json j = to_json(c);
  EXPECT_EQ(j.at("sigma_j_reading"), "standard_deviation");
  EXPECT_EQ(j.at("cart_position_weight"), 1.0);
  Config back = default_config("cartpole");
  apply_json(back, j);
  EXPECT_EQ(to_json(back), j);
}

TEST(SettingsTable, WrongTypesAndUnknownKeysNameTheKey) {
  Config c = default_config("cartpole");
  try {
    apply_json(c, json{{"samples", "many"}});
    FAIL();
  } catch (const InvalidSetting& e) {
    EXPECT_NE(std::string(e.what()).find("samples"), std::string::npos) << e.what();
  }
  try {
    apply_json(c, json{{"sample", 3}}, "experiment.settings");
    FAIL();
  } catch (const InvalidSetting& e) {
    EXPECT_NE(std::string(e.what()).find("experiment.settings.sample"), std::string::npos) << e.what();
  }
  try {
    apply_text(c, *find_setting("horizon"), "1.5");
    FAIL();
  } catch (const InvalidSetting& e) {
    EXPECT_NE(std::string(e.what()).find("horizon"), std::string::npos) << e.what();
  }
}

TEST(SettingsTable, EveryChoiceIsAccepted) {
  for (const SettingField& f : setting_fields())
    for (const char* choice : f.choices) {
      json j = {{f.key, choice}};
      EXPECT_NO_THROW(config_from_json(j)) << f.key << " = " << choice;
    }
}

// The fuzz dictionary of the settings reader (fuzz/config.dict) holds every key and every choice.
TEST(SettingsTable, TheFuzzDictionaryHoldsEveryKeyAndChoice) {
  std::ifstream in(MPPI_JUMP_SOURCE_DIR "/fuzz/config.dict");
  ASSERT_TRUE(in) << "fuzz/config.dict";
  std::stringstream text;
  text << in.rdbuf();
  auto entry = [](const std::string& word) { return "\"\\\"" + word + "\\\"\""; };
  for (const SettingField& f : setting_fields()) {
    EXPECT_NE(text.str().find(entry(f.key)), std::string::npos) << f.key << " is not in fuzz/config.dict";
    for (const char* choice : f.choices)
      EXPECT_NE(text.str().find(entry(choice)), std::string::npos) << choice << " is not in fuzz/config.dict";
  }
}

TEST(Implementations, TheRegistryHoldsReferenceOptimizedThenLockstep) {
  ASSERT_EQ(implementations().size(), 3u);
  EXPECT_STREQ(implementations()[0].name, "reference");
  EXPECT_STREQ(implementations()[1].name, "optimized");
  EXPECT_STREQ(implementations()[2].name, "lockstep");
  EXPECT_EQ(&find_implementation("optimized"), &implementations()[1]);
  EXPECT_EQ(&find_implementation("lockstep"), &implementations()[2]);
  try {
    find_implementation("fast");
    FAIL();
  } catch (const InvalidSetting& e) {
    EXPECT_EQ(std::string(e.what()), "invalid implementation: must be reference, optimized or lockstep (got 'fast')");
  }
}

Config small_cartpole() {
  Config c = default_config("cartpole");
  c.samples = 24;
  c.horizon = 12;
  c.steps = 6;
  c.nu = 2.0;
  return c;
}

// Every registered implementation runs the same episode and the same update, bit for bit.
TEST(Implementations, EveryOneGivesTheSameEpisodeAndUpdate) {
  const Config c = small_cartpole();
  const CartPole system;
  const MpcSettings s = make_mpc_settings(c, system, 3);
  const EpisodeResult first = implementations()[0].run_episode(system, s, {}, nullptr, {});
  const UpdateOutcome u0 = one_update(c, make_mpc_settings(c, system), system, implementations()[0], nullptr, 5);
  for (const Implementation& i : implementations()) {
    const EpisodeResult e = i.run_episode(system, s, {}, nullptr, {});
    EXPECT_EQ(e.states, first.states) << i.name;
    EXPECT_EQ(e.controls, first.controls) << i.name;
    const UpdateOutcome u = one_update(c, make_mpc_settings(c, system), system, i, nullptr, 5);
    EXPECT_EQ(u.result.controls, u0.result.controls) << i.name;
    EXPECT_EQ(u.result.weights.weights, u0.result.weights.weights) << i.name;
    // The iteration with its workspace kept gives the same, call after call.
    const reference::Sampler sampler = controller_sampler(make_mpc_settings(c, system), system);
    const reference::IterationFunction iterate = i.iteration_with_workspace(system, sampler);
    const ControlSequence U = u0.controls_before;
    for (std::uint64_t k : {5u, 6u, 5u}) {
      const IterationResult kept = iterate(system, sampler, UpdateLaw::importance_sampling, 1.0, u0.initial_state, U, k);
      const IterationResult fresh = implementations()[0].optimize_control_sequence(
          system, sampler, UpdateLaw::importance_sampling, 1.0, u0.initial_state, U, k);
      EXPECT_EQ(kept.controls, fresh.controls) << i.name << " k " << k;
    }
  }
}

TEST(Operations, OneUpdateIsTheLibrarysIterationFromTheStartState) {
  Config c = small_cartpole();
  c.initial_state = {0.1, 0, 3.0, 0};
  const CartPole system;
  const MpcSettings s = make_mpc_settings(c, system);
  ControlSequence U = ControlSequence::Constant(1, c.horizon, 0.5);
  const UpdateOutcome u = one_update(c, s, system, find_implementation("reference"), &U, 7);
  const IterationResult direct = reference::optimize_control_sequence(
      system, controller_sampler(s, system), s.law, s.step_size.at(7), s.initial_state, U, 7);
  EXPECT_EQ(u.initial_state, s.initial_state);
  EXPECT_EQ(u.controls_before, U);
  EXPECT_EQ(u.result.controls, direct.controls);
  // The trace holds the free energy and every sample.
  const json trace = update_trace(c, system, 7, u);
  EXPECT_EQ(trace["samples"].size(), static_cast<std::size_t>(c.samples));
  EXPECT_EQ(trace["iteration"], 7);
  EXPECT_DOUBLE_EQ(trace["diagnostics"]["free_energy_estimate"].get<double>(), free_energy_estimate(c, system, u.result));
}

// simulate steps the world as run_episode does: fed an episode's own controls, from the same
// trial's noise, it retraces the episode's states bit for bit.
TEST(Operations, SimulateRetracesAnEpisodeFromItsControls) {
  const Config c = small_cartpole();
  const CartPole system;
  const EpisodeResult e = reference::run_episode(system, make_mpc_settings(c, system, 0));
  const EpisodeResult s = simulate_open_loop(c, system, e.controls, true);
  EXPECT_EQ(s.states, e.states);
  EXPECT_EQ(s.true_jumps, e.true_jumps);
  const EpisodeResult quiet = simulate_open_loop(c, system, e.controls, false);
  EXPECT_EQ(quiet.true_diffusion.cwiseAbs().sum(), 0.0);
  EXPECT_NE(quiet.states, e.states);
}

TEST(Operations, TheSummaryCountsWhatTheEpisodeHolds) {
  EpisodeResult e;
  e.states = Matrix::Zero(4, 4);
  e.states.col(3) << 1, 2, 3, 4;
  e.controls = Matrix::Zero(1, 3);
  e.true_jumps = {1, 0, 1};
  e.effective_sample_sizes = {10, 30, 20, 40};
  const EpisodeSummary s = summarize_episode(e);
  EXPECT_EQ(s.true_jumps, 2);
  EXPECT_EQ(s.steps_executed, 3);
  EXPECT_EQ(s.final_state, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_DOUBLE_EQ(s.median_effective_sample_size, 25.0);
  EXPECT_DOUBLE_EQ(s.p10_effective_sample_size, 13.0);  // type 7: 10 + 0.3 · (20 − 10)
  EXPECT_DOUBLE_EQ(s.p90_effective_sample_size, 37.0);  // 30 + 0.7 · (40 − 30)
}

// compare's counts are those of its records, and a finished record is not run again.
TEST(Operations, CompareCountsItsRecordsAndResumes) {
  Config c = small_cartpole();
  const CartPole system;
  const Implementation& opt = find_implementation("optimized");
  int saved = 0;
  const CompareOutcome all = compare_controllers(c, system, opt, 3, json::array(), [&](const json&) { ++saved; });
  EXPECT_EQ(saved, 6);
  ASSERT_EQ(all.records.size(), 6u);
  int new_ok = 0, old_ok = 0;
  for (const json& r : all.records) (r["controller"] == "new" ? new_ok : old_ok) += r["success"].get<bool>();
  EXPECT_EQ(all.success_new, new_ok);
  EXPECT_EQ(all.success_old, old_ok);
  json first_two = json::array({all.records[0], all.records[1]});
  const CompareOutcome resumed = compare_controllers(c, system, opt, 3, first_two, {}, {}, true);
  EXPECT_EQ(resumed.episodes.size(), 4u);  // trials 1 and 2 only
  EXPECT_EQ(resumed.records, all.records);
  EXPECT_THROW(compare_controllers(c, system, opt, 0), InvalidSetting);
}
