#pragma once
// What experiment files need beyond the engine's strict readers (json_int, json_string, ...):
// required and optional fields, objects of settings, and no unknown keys. A field is named
// `where.key` in messages; the value itself is read by the engine's reader, with its message.
#include <initializer_list>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "mppi_jump/engine/settings.hpp"

namespace mppi_jump::experiment {

// j[key], or InvalidSetting("where.key", "is missing").
const nlohmann::json& required_field(const nlohmann::json& j, const std::string& key, const std::string& where);

// read(j[key], "where.key"): `read` is one of the engine's readers (json_string, json_uint64, ...).
template <class Read>
auto read_field(const nlohmann::json& j, const std::string& key, const std::string& where, Read read) {
  return read(required_field(j, key, where), where + "." + key);
}

// As read_field, or `fallback` when the field is absent.
template <class T, class Read>
T read_optional(const nlohmann::json& j, const std::string& key, const std::string& where, T fallback, Read read) {
  return j.is_object() && j.contains(key) ? T(read(j.at(key), where + "." + key)) : fallback;
}

// engine::json_int with `allowed` in its message, as a reader for read_field and read_optional.
inline auto int_in(std::string allowed) {
  return [allowed = std::move(allowed)](const nlohmann::json& v, const std::string& field) {
    return engine::json_int(v, field, allowed);
  };
}

// An optional object of Config fields ({} when absent); checked key by key later by apply_json.
nlohmann::json settings_object(const nlohmann::json& j, const std::string& key, const std::string& where);

// Refuses a `j` that is not an object, or has a key not in `allowed` ("where.key").
void check_keys(const nlohmann::json& j, const std::string& where, std::initializer_list<const char*> allowed);

}  // namespace mppi_jump::experiment
