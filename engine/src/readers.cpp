#include "mppi_jump/engine/readers.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "mppi_jump/validation.hpp"

namespace mppi_jump::engine {

std::optional<double> parse_finite_number(const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  while (used < text.size() && std::isspace(static_cast<unsigned char>(text[used]))) ++used;
  if (used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<double> parse_number_list(const std::string& field, const std::string& text) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto v = parse_finite_number(item);
    if (!v)
      throw InvalidSetting(field, "must be a finite number or a comma-separated list of them (got " + quote_input(text) + ")");
    values.push_back(*v);
  }
  if (values.empty()) throw InvalidSetting(field, "must not be empty");
  return values;
}

std::string quote_input(const std::string& text) {
  constexpr std::size_t kShown = 60;
  std::string out = "'";
  std::size_t i = 0;
  const auto n = text.size();
  auto hex = [&](unsigned char ch) {
    char b[8];
    std::snprintf(b, sizeof b, "\\x%02X", ch);
    out += b;
  };
  while (i < n && i < kShown) {
    const auto ch = static_cast<unsigned char>(text[i]);
    if (ch < 0x20 || ch == 0x7F) {
      hex(ch);
      ++i;
      continue;
    }
    if (ch < 0x80) {
      out += static_cast<char>(ch);
      ++i;
      continue;
    }
    // A UTF-8 sequence is copied whole if it is well formed, else its first byte is escaped.
    const std::size_t len = ch >= 0xF0 && ch <= 0xF4 ? 4 : ch >= 0xE0 ? 3 : ch >= 0xC2 && ch < 0xE0 ? 2 : 0;
    bool ok = len > 0 && i + len <= n && ch < 0xF5;
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    if (ok) {
      out.append(text, i, len);
      i += len;
    } else {
      hex(ch);
      ++i;
    }
  }
  out += "'";
  if (i < n) out += "... (" + std::to_string(n) + " bytes)";
  return out;
}

std::string shorten_echoes(const std::string& message) {
  std::string out;
  for (std::size_t i = 0; i < message.size(); ++i) {
    const auto ch = static_cast<unsigned char>(message[i]);
    if (ch == '\'') {
      const std::size_t close = message.find('\'', i + 1);
      if (close != std::string::npos) {
        out += quote_input(message.substr(i + 1, close - i - 1));
        i = close;
        continue;
      }
    }
    if (ch < 0x20 || ch == 0x7F) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02X", ch);
      out += b;
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out;
}

namespace {
std::string json_text(const nlohmann::json& v) {
  return v.is_number() ? v.dump() : std::string(v.type_name());
}
}  // namespace

double json_number(const nlohmann::json& v, const std::string& field) {
  if (!v.is_number()) throw InvalidSetting(field, "must be a number (got " + std::string(v.type_name()) + ")");
  return v.get<double>();
}

int json_int(const nlohmann::json& v, const std::string& field, const std::string& allowed) {
  constexpr long long kMax = 2147483647;
  if (v.is_number_unsigned() && v.get<std::uint64_t>() <= static_cast<std::uint64_t>(kMax))
    return static_cast<int>(v.get<std::uint64_t>());
  if (v.is_number_integer() && !v.is_number_unsigned() && v.get<long long>() >= -kMax && v.get<long long>() <= kMax)
    return static_cast<int>(v.get<long long>());
  throw InvalidSetting(field, "must be an integer in " + allowed + " (got " + json_text(v) + ")");
}

std::uint64_t json_uint64(const nlohmann::json& v, const std::string& field) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer() && v.get<long long>() >= 0) return static_cast<std::uint64_t>(v.get<long long>());
  throw InvalidSetting(field, "must be an integer in 0..18446744073709551615 (got " + json_text(v) + ")");
}

std::string json_string(const nlohmann::json& v, const std::string& field) {
  if (!v.is_string()) throw InvalidSetting(field, "must be a string (got " + json_text(v) + ")");
  return v.get<std::string>();
}

bool json_bool(const nlohmann::json& v, const std::string& field) {
  if (!v.is_boolean()) throw InvalidSetting(field, "must be true or false (got " + json_text(v) + ")");
  return v.get<bool>();
}

std::vector<double> json_number_list(const nlohmann::json& v, const std::string& field) {
  if (!v.is_array()) throw InvalidSetting(field, "must be a list of numbers (got " + json_text(v) + ")");
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number())
      throw InvalidSetting(field, "must be a list of numbers (entry " + std::to_string(i) + " is " +
                                      std::string(v[i].type_name()) + ")");
    out.push_back(v[i].get<double>());
  }
  return out;
}

double parse_double(const std::string& field, const std::string& text) {
  const auto v = parse_number_list(field, text);
  if (v.size() != 1) throw InvalidSetting(field, "must be one number (got " + quote_input(text) + ")");
  return v[0];
}

int parse_int(const std::string& field, const std::string& text) {
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < -2147483647 || v > 2147483647)
    throw InvalidSetting(field, "must be an integer in 1..2147483647 (got " + quote_input(text) + ")");
  return static_cast<int>(v);
}

unsigned long long parse_seed(const std::string& text) {
  std::size_t used = 0;
  unsigned long long v = 0;
  try {
    if (!text.empty() && text[0] != '-') v = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw InvalidSetting("seed", "must be a non-negative integer below 2^64 (got " + quote_input(text) + ")");
  return v;
}

unsigned long long parse_iteration(const std::string& text) {
  std::size_t used = 0;
  unsigned long long v = 0;
  try {
    if (!text.empty() && text[0] >= '0' && text[0] <= '9') v = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v > 9223372036854775807ull)
    throw InvalidSetting("iteration", "must be an integer in 0..9223372036854775807 (got " + quote_input(text) + ")");
  return v;
}
}  // namespace mppi_jump::engine
