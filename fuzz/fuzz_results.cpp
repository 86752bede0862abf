// `compare --results FILE.json` when the file exists: output.cpp compare_trials_from_json, then
// what compare does with the records (find them, the paired summary, McNemar, Wilson, the
// one-trial printout). The settings are the input's own "settings" resolved as `--config`
// would (compare sets the controller to new), as in fuzz_checkpoint.cpp.
#include "config.hpp"
#include "fuzz_common.hpp"
#include "output.hpp"
#include "statistics.hpp"

using namespace mppi_jump;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::limit_memory();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::expecting_invalid_setting([&] {
    auto in = fuzz::input_stream(data, size);
    const nlohmann::json previous = app::parse_json(in, "fuzz.json", "results");
    nlohmann::json settings = app::to_json(app::default_config("cartpole"));
    if (previous.is_object() && previous.contains("settings")) {
      app::Config c = app::config_from_json(previous["settings"]);
      c.controller = "new";
      const auto system = app::make_system(c.system);
      app::make_mpc_settings(c, *system);
      app::check_memory(*system, c, false, false, false);
      settings = app::to_json(c);
    }
    const nlohmann::json trials = app::compare_trials_from_json(previous, settings, "fuzz.json");
    // compare runs what is missing; the summary is over trials 0..count−1, all present.
    int count = 0;
    while (app::find_compare_trial(trials, count, "new") && app::find_compare_trial(trials, count, "old")) ++count;
    if (count == 0) return;
    const app::PairedSummary s = app::paired_summary(trials, count);
    (void)app::mcnemar_p_value(s.only_new, s.only_old);
    (void)app::wilson_interval(s.success_new, count);
    (void)app::wilson_interval(s.success_old, count);
    for (const auto& t : trials) (void)(t["controller"].get<std::string>() + t["outcome"].get<std::string>());
  });
}
