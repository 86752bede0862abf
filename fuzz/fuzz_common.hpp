#pragma once
// Shared by the libFuzzer targets in fuzz/ (see docs/testing.md, "Fuzzing").
//
// Each target feeds its input to the very function the program uses for that file. The
// program's documented input error is InvalidSetting (main() maps it to exit status 2 with a
// message naming the field): that is an expected outcome and the target returns normally.
// Anything else — another exception (main() would print "internal error", exit 1), an abort, or
// a sanitizer report — escapes the target and libFuzzer records the input as a crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "mppi_jump/validation.hpp"

namespace mppi_jump::fuzz {

inline std::istringstream input_stream(const std::uint8_t* data, std::size_t size) {
  return std::istringstream(std::string(reinterpret_cast<const char*>(data), size));
}

template <class Body>
int expecting_invalid_setting(Body&& body) {
  try {
    body();
  } catch (const InvalidSetting&) {
    // exit 2 in the program: a documented, named input error.
  }
  return 0;
}

// The program's own memory bound (check_memory, MPPI_JUMP_MEMORY_LIMIT_GIB), set low enough
// that what it admits fits under libFuzzer's default -rss_limit_mb/-malloc_limit_mb of 2 GiB.
inline void limit_memory() { ::setenv("MPPI_JUMP_MEMORY_LIMIT_GIB", "0.25", 1); }

}  // namespace mppi_jump::fuzz
