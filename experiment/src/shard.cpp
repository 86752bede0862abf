#include "mppi_jump/experiment/shard.hpp"

#include <sstream>

#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::experiment {

Shard parse_shard(const std::string& text) {
  if (text.empty()) return {};
  Shard s;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> s.index >> slash >> s.count) || slash != '/' || !in.eof() || s.count < 1 || s.count > 100000 ||
      s.index < 0 || s.index >= s.count)
    throw InvalidSetting("shard", "must be i/n with 0 <= i < n (got " + engine::quote_input(text) + ")");
  return s;
}

bool owned(const Shard& shard, int row, int trial, int rows) {
  return (static_cast<long long>(trial) * rows + row) % shard.count == shard.index;
}

}  // namespace mppi_jump::experiment
