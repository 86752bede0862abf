// `--config FILE.json` → settings: the path of every command that takes settings
// (main.cpp resolve_config, then make_mpc_settings and check_memory before any work).
#include "config.hpp"
#include "fuzz_common.hpp"
#include "output.hpp"

using namespace mppi_jump;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::limit_memory();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::expecting_invalid_setting([&] {
    auto in = fuzz::input_stream(data, size);
    const nlohmann::json file = app::parse_json(in, "fuzz.json", "config");
    const app::Config c = app::config_from_json(file);
    const auto system = app::make_system(c.system);
    const MpcSettings settings = app::make_mpc_settings(c, *system);
    app::check_memory(*system, c, false, false, false);
    app::check_memory(*system, c, true, true, true);
    // What run/compare key their files by, and `--json` prints.
    (void)app::to_json(c).dump();
    (void)settings;
  });
}
