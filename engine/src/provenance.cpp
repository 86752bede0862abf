#include "mppi_jump/engine/provenance.hpp"

#include <omp.h>

#include <fstream>
#include "build_info.hpp"
#include "mppi_jump/optimized/mpc.hpp"

namespace mppi_jump::engine {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  return "unknown";
}

const char* build_flags() { return MPPI_JUMP_CXX_FLAGS; }

const char* source_dir() { return MPPI_JUMP_SOURCE_DIR; }


nlohmann::json provenance() {
  return {{"program", "mppi-jump"},
          {"version", MPPI_JUMP_VERSION},
          {"commit", build_commit()},
          {"compiler", std::string("g++ ") + __VERSION__},
          {"flags", MPPI_JUMP_CXX_FLAGS},
          {"cpu", cpu_model()},
          {"instruction_set", optimized::instruction_set()},
          {"vector_lanes", optimized::vector_lanes()},
          {"threads", omp_get_max_threads()}};
}

nlohmann::json output_provenance(const std::string& implementation, unsigned long long seed) {
  nlohmann::json p = provenance();
  p["implementation"] = implementation;
  p["seed"] = seed;
  return p;
}

std::string csv_provenance(const std::string& implementation, unsigned long long seed) {
  return "# mppi-jump provenance " + output_provenance(implementation, seed).dump() + "\n";
}

std::string version_text() {
  const nlohmann::json p = provenance();
  std::string s = "mppi-jump " + p["version"].get<std::string>() + " (commit " + p["commit"].get<std::string>() + ")\n";
  s += "  compiler  " + p["compiler"].get<std::string>() + "\n";
  s += "  flags     " + p["flags"].get<std::string>() + "\n";
  s += "  cpu       " + p["cpu"].get<std::string>() + "\n";
  s += "  kernels   " + p["instruction_set"].get<std::string>() + ", " + std::to_string(p["vector_lanes"].get<int>()) +
       " doubles per vector, " + std::to_string(p["threads"].get<int>()) + " OpenMP threads";
  return s;
}

}  // namespace mppi_jump::engine
