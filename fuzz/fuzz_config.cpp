// `--config FILE.json` → settings: the path of every command that takes settings
// (main.cpp resolve_config, then make_mpc_settings and check_memory before any work).
#include "mppi_jump/engine/settings.hpp"
#include "fuzz_common.hpp"
#include "mppi_jump/engine/files.hpp"

using namespace mppi_jump;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::limit_memory();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::expecting_invalid_setting([&] {
    auto in = fuzz::input_stream(data, size);
    const nlohmann::json file = engine::parse_json(in, "fuzz.json", "config");
    const engine::Config c = engine::config_from_json(file);
    const auto system = engine::make_system(c);
    const MpcSettings settings = engine::make_mpc_settings(c, *system);
    engine::check_memory(*system, c, false, false, false);
    engine::check_memory(*system, c, true, true, true);
    // What run/compare key their files by, and `--json` prints.
    (void)engine::to_json(c).dump();
    (void)settings;
  });
}
