#pragma once
// Settings of the mppi-jump program: per-system defaults, then a JSON file, then flags
// (flags win). Every value is checked; errors name the field and what is allowed.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/mpc.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::app {

// A covariance given as a number (σ²·I), a diagonal list, or a full matrix (JSON only).
struct CovarianceSpec {
  std::vector<double> diagonal;            // one entry: a scalar times I
  std::vector<std::vector<double>> full;   // non-empty: a full matrix
  Matrix resolve(const std::string& field, Eigen::Index size) const;
};

struct Config {
  std::string system = "cartpole";
  std::string controller = "new";  // new | old
  std::string law = "is";          // is | sg
  int samples = 0, horizon = 0, steps = 0, iterations = 1;
  double dt = 0, lambda = 0, exploration = 1, alpha = 1, alpha_decay = 0, alpha_offset = 1;
  CovarianceSpec sigma_d, sigma_j;
  double nu = 0;
  std::string jump_scaling = "algorithm1";  // algorithm1 | sde
  std::string importance_noise = "combined"; // combined | brownian
  unsigned long long seed = 1;
  std::vector<double> initial_state;  // empty: the system's default
};

// The defaults for a system (cartpole or quadrotor); throws InvalidSetting for another name.
Config default_config(const std::string& system);

// Apply a JSON object; unknown keys and wrong types are errors naming the key.
void apply_json(Config& config, const nlohmann::json& json);

// The settings of a `--config` file (a JSON object): the defaults of its system (`system_flag`
// if given, else the file's "system", else cartpole), then the file. Throws InvalidSetting.
Config config_from_json(const nlohmann::json& file, const std::optional<std::string>& system_flag = std::nullopt);

// An integer of a JSON document in [low, high] (an integral number such as 100.0 counts), else
// InvalidSetting naming `field`. nlohmann's get<int>() of 1e300 or 2^40 is undefined behaviour or
// wraps silently; every integer the program reads from a file goes through these.
long long json_integer(const nlohmann::json& j, const std::string& field, long long low, long long high);
unsigned long long json_unsigned(const nlohmann::json& j, const std::string& field);

// The whole text (surrounding blanks allowed) as one finite number, or nothing.
std::optional<double> parse_finite_number(const std::string& text);

// Parse "0.5" or "1,2,3" (the --sigma-d / --sigma-j / --initial-state syntax).
std::vector<double> parse_number_list(const std::string& field, const std::string& text);

std::unique_ptr<System> make_system(const std::string& name);

// SplitMix64's finaliser (a bijection of 64-bit words).
std::uint64_t splitmix64(std::uint64_t z);
// The sampler seed of trial t: the seed itself for t = 0, else splitmix64(splitmix64(seed) + t).
// The true system's streams are keyed by (seed, trial) directly (TrueNoiseSettings).
std::uint64_t trial_sampler_seed(std::uint64_t seed, std::uint64_t trial);

// The library settings for one trial (trial t: its own disturbances and sampler noise).
MpcSettings make_mpc_settings(const Config& config, const System& system, std::uint64_t trial = 0);

Controller parse_controller(const std::string& text);
UpdateLaw parse_law(const std::string& text);
JumpScaling parse_jump_scaling(const std::string& text);
ImportanceNoise parse_importance_noise(const std::string& text);

// Refuses (InvalidSetting naming "samples") a request whose memory is above
// MPPI_JUMP_MEMORY_LIMIT_GIB (default 16): the perturbations of one iteration, the per-sample
// records where kept (`records`, or the reference implementation), `update --trace`'s text, and
// the episode.
void check_memory(const System& system, const Config& config, bool records, bool trace_text,
                  bool reference_implementation);

nlohmann::json to_json(const Config& config);

}  // namespace mppi_jump::app
