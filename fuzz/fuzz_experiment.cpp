// `reproduce --experiment FILE.json`: experiment_file.cpp parse_experiment_text (the JSON, then
// --trials in place of the file's count, then parse_experiment: every field, and every row x
// candidate x controller through make_mpc_settings), with and without --trials. What parses
// must survive its own manifest: merge parses the manifest's experiment again.
#include <cstdlib>

#include "fuzz_common.hpp"
#include "mppi_jump/experiment/experiment_file.hpp"
#include "mppi_jump/experiment/results_folder.hpp"

using namespace mppi_jump;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::limit_memory();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const int trials : {0, 3})
    fuzz::expecting_invalid_setting([&] {
      auto in = fuzz::input_stream(data, size);
      const experiment::Experiment e = experiment::parse_experiment_text(in, "fuzz.json", trials);
      const nlohmann::json manifest = experiment::manifest_of(e, {});
      try {
        (void)experiment::experiment_with_trials(manifest["experiment"], e.trials);
      } catch (const InvalidSetting&) {
        std::abort();  // a folder this experiment ran in could not be merged
      }
    });
  return 0;
}
