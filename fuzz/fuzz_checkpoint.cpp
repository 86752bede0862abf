// `run --checkpoint FILE.json` when the file exists: output.cpp checkpoint_from_json, keyed by
// the settings of the run. The settings are taken from the input's own "settings" (the only
// ones it can be resumed with), resolved as `--config` would resolve them; inputs whose settings
// the program would refuse are refused here too. When the rest of the episode is tiny
// (≤ 4096 sample-steps), it is resumed and run as `run` would, in one thread.
#include <omp.h>

#include "mppi_jump/engine/settings.hpp"
#include "fuzz_common.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/engine/files.hpp"

using namespace mppi_jump;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::limit_memory();
  omp_set_num_threads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::expecting_invalid_setting([&] {
    auto in = fuzz::input_stream(data, size);
    const nlohmann::json j = engine::parse_json(in, "fuzz.json", "checkpoint");
    if (!j.is_object() || !j.contains("settings")) {
      engine::checkpoint_from_json(j, engine::to_json(engine::default_config("cartpole")), *engine::make_system("cartpole"),
                                500, 100, 1, "fuzz.json");
      return;
    }
    const engine::Config c = engine::config_from_json(j["settings"]);
    const auto system = engine::make_system(c);
    const MpcSettings settings = engine::make_mpc_settings(c, *system);
    engine::check_memory(*system, c, false, false, false);
    const EpisodeCheckpoint cp = engine::checkpoint_from_json(j, engine::to_json(c), *system, c.steps, c.horizon, c.iterations,
                                                           "fuzz.json");
    const double work = double(c.samples) * c.horizon * c.iterations * (c.steps - cp.next_step);
    if (work <= 4096) {
      try {
        (void)optimized::run_episode(*system, settings, {}, &cp);
      } catch (const NumericalError&) {
        // exit 1 in the program: a documented numerical failure.
      }
    }
  });
}
