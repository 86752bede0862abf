// `compare --results FILE.json` when the file exists: output.cpp compare_trials_from_json, then
// what compare does with the records (find them, the paired summary, McNemar, Wilson, the
// one-trial printout). The settings are the input's own "settings" resolved as `--config`
// would (compare sets the controller to new), as in fuzz_checkpoint.cpp.
#include "mppi_jump/engine/settings.hpp"
#include "fuzz_common.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/statistics.hpp"

using namespace mppi_jump;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::limit_memory();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::expecting_invalid_setting([&] {
    auto in = fuzz::input_stream(data, size);
    const nlohmann::json previous = engine::parse_json(in, "fuzz.json", "results");
    nlohmann::json settings = engine::to_json(engine::default_config("cartpole"));
    if (previous.is_object() && previous.contains("settings")) {
      engine::Config c = engine::config_from_json(previous["settings"]);
      c.controller = "new";
      const auto system = engine::make_system(c);
      engine::make_mpc_settings(c, *system);
      engine::check_memory(*system, c, false, false, false);
      settings = engine::to_json(c);
    }
    const nlohmann::json trials = engine::compare_trials_from_json(previous, settings, "fuzz.json");
    // compare runs what is missing; the summary is over trials 0..count−1, all present.
    int count = 0;
    while (engine::find_compare_trial(trials, count, "new") && engine::find_compare_trial(trials, count, "old")) ++count;
    if (count == 0) return;
    const engine::PairedSummary s = engine::paired_summary(trials, count);
    (void)engine::mcnemar_p_value(s.only_new, s.only_old);
    (void)engine::wilson_interval(s.success_new, count);
    (void)engine::wilson_interval(s.success_old, count);
    for (const auto& t : trials) (void)(t["controller"].get<std::string>() + t["outcome"].get<std::string>());
  });
}
