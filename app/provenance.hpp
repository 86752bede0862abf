#pragma once
// What produced an output: the version, commit, compiler and flags of this build, and the
// machine it runs on (CPU, the kernels' instruction set and vector width, OpenMP threads).
#include <nlohmann/json.hpp>
#include <string>

namespace mppi_jump::app {

nlohmann::json provenance();
/// The text of `mppi-jump --version`.
std::string version_text();

}  // namespace mppi_jump::app
