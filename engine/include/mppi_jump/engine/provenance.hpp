#pragma once
// What produced an output: the version, commit, compiler and flags of this build, and the
// machine it runs on (CPU, the kernels' instruction set and vector width, OpenMP threads).
#include <nlohmann/json.hpp>
#include <string>

namespace mppi_jump::engine {

/// The CPU's model name from /proc/cpuinfo ("unknown" elsewhere).
std::string cpu_model();
/// The compiler flags of this build (and the kernels' extra ones).
const char* build_flags();
/// The source tree this build was configured from (where scripts/figures.py is found).
const char* source_dir();
/// The commit this program was built from (git describe at build time; "unknown" outside git).
const char* build_commit();
nlohmann::json provenance();
/// What every JSON output carries: provenance() with the implementation and the seed.
nlohmann::json output_provenance(const std::string& implementation, unsigned long long seed);
/// The first line of every CSV output: "# mppi-jump provenance {...}" (the same JSON, one line;
/// readers skip leading '#' lines: numpy.loadtxt does, pandas with comment='#').
std::string csv_provenance(const std::string& implementation, unsigned long long seed);
/// The text of `mppi-jump --version`.
std::string version_text();

}  // namespace mppi_jump::engine
