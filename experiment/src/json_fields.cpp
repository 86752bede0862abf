#include "json_fields.hpp"

#include <algorithm>

#include "mppi_jump/validation.hpp"

namespace mppi_jump::experiment {

using nlohmann::json;

const json& required_field(const json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InvalidSetting(where + "." + key, "is missing");
  return j.at(key);
}

json settings_object(const json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) return json::object();
  if (!j.at(key).is_object())
    throw InvalidSetting(where + "." + key, "must be a JSON object of settings (got " + std::string(j.at(key).type_name()) + ")");
  return j.at(key);
}

void check_keys(const json& j, const std::string& where, std::initializer_list<const char*> allowed) {
  if (!j.is_object()) throw InvalidSetting(where, "must be a JSON object");
  for (const auto& item : j.items()) {
    // Not a structured binding: clang 14 cannot capture one in a lambda (scripts/test.sh's
    // TSan and fuzz builds use it).
    const std::string& key = item.key();
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }))
      throw InvalidSetting(where + "." + key, "is not a known field");
  }
}

}  // namespace mppi_jump::experiment
