#pragma once
// The strict readers of settings and of the files the program reads back: a flag's text and a
// JSON value, each checked; errors name the field and the allowed type or range, and quote the
// input short (quote_input), so that a message stays one line whatever the input.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mppi_jump::engine {

// Text readers of the flags (errors name `field` and the allowed range, quoting the input).
double parse_double(const std::string& field, const std::string& text);
int parse_int(const std::string& field, const std::string& text);
unsigned long long parse_seed(const std::string& text);
// The key's iteration field (and k of the step size, a long long): 0..2^63 - 1.
unsigned long long parse_iteration(const std::string& text);

// The whole text (surrounding blanks allowed) as one finite number, or nothing.
std::optional<double> parse_finite_number(const std::string& text);

// Parse "0.5" or "1,2,3" (the --sigma-d / --sigma-j / --initial-state syntax).
std::vector<double> parse_number_list(const std::string& field, const std::string& text);

// Input quoted in a message: '...' with control characters and bytes that are not UTF-8 as
// \xNN, and at most about 60 bytes of it (longer input is cut and its length given), so that a
// message stays one short line whatever the input (a binary file, a 50 MB number).
std::string quote_input(const std::string& text);
// A library's message (nlohmann::json's parse errors) with every '...' it echoes passed
// through quote_input(), and any control character escaped.
std::string shorten_echoes(const std::string& message);

// Strict readers of JSON values (no boolean read as a number, no 3.7 or 2^32 + 4 read as an
// int, no -1 read as an unsigned seed); errors name `field` and the allowed type or range.
double json_number(const nlohmann::json& value, const std::string& field);
// An int (-2147483647..2147483647 are read; `allowed` is what the message says is allowed).
int json_int(const nlohmann::json& value, const std::string& field, const std::string& allowed = "1..2147483647");
std::uint64_t json_uint64(const nlohmann::json& value, const std::string& field);
std::string json_string(const nlohmann::json& value, const std::string& field);
bool json_bool(const nlohmann::json& value, const std::string& field);
std::vector<double> json_number_list(const nlohmann::json& value, const std::string& field);

}  // namespace mppi_jump::engine
