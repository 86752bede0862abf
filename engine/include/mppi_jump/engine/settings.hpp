#pragma once
// Settings of every front end (the program, the Python module, reproduce): per-system
// defaults, then a JSON object, then flags (flags win). Every value is checked; errors name
// the field and what is allowed. The fields are declared once, in setting_fields().
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/engine/readers.hpp"
#include "mppi_jump/mpc.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::engine {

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
  // How the numbers of sigma_j are read: covariance (Σ_J as given) | standard_deviation (they
  // are σ: Σ_J = diag(σ²)); world and sampler alike (jump_covariance).
  std::string sigma_j_reading = "covariance";
  double nu = 0;
  std::string jump_scaling = "algorithm1";  // algorithm1 | sde | dt
  std::string importance_noise = "combined"; // combined | brownian
  double cross_term = 1;              // γ on q̃'s cross term (1: Eq. 35)
  double sampler_nu_factor = 1;       // the sampler's ν = this · ν (1: the world's law)
  double sampler_sigma_j_factor = 1;  // the sampler's Σ_J = this · Σ_J
  // R8 (errata E21): the weights' temperature adapted per iteration so that ESS/M stays in
  // [ess_band_low, ess_band_high]; both 0 (the default): λ fixed, as in the paper.
  double ess_band_low = 0, ess_band_high = 0;
  unsigned long long seed = 1;
  std::vector<double> initial_state;  // empty: the system's default
  // The cart pole's w_x, the weight of x² in its state cost q; NaN: the system's own (the cart
  // pole's CartPoleParameters::weight_position, 1). A system without a cart refuses a value.
  double cart_position_weight = std::numeric_limits<double>::quiet_NaN();
};

// One setting of Config: its key (the JSON and Python key; the program's flag is --key with '-'
// for '_'), where it lives, which commands take it as a flag and its help text. JSON in and out,
// the flags and their help, the Python module's keys and the fuzz dictionary's check all read
// this one table (settings.cpp), so a new setting is one row there and one member above.
enum class SettingGroup {
  model,      // the system and its noise: every command that builds the system
  controller  // the controller: run, compare, sample, update
};
struct SettingField {
  const char* key;
  SettingGroup group;
  // The member and, by its type, how values are read: a name (string), an integer (int), a
  // number (double), a covariance, a seed (unsigned 64-bit) or a list of numbers.
  std::variant<std::string Config::*, int Config::*, double Config::*, CovarianceSpec Config::*,
               unsigned long long Config::*, std::vector<double> Config::*>
      member;
  const char* help;
  std::vector<const char*> choices;  // the names a string setting allows (empty: any)
  // When given and true, to_json leaves the key out: a setting added after results were
  // committed, at its default, so that every earlier output (records, reports, checkpoints)
  // stays the same bytes.
  bool (*omitted_at_default)(const Config&) = nullptr;
};
const std::vector<SettingField>& setting_fields();
// The field of `key`, or nullptr.
const SettingField* find_setting(const std::string& key);
// Sets `field` of `config` from a flag's text ("0.5", "1,2,3", "new"); errors name the key.
void apply_text(Config& config, const SettingField& field, const std::string& text);

// The defaults for a system (cartpole or quadrotor); throws InvalidSetting for another name.
Config default_config(const std::string& system);

// Apply a JSON object; unknown keys and wrong types are errors naming the key (prefixed with
// `where` and a dot when given, e.g. "experiment.rows[].settings.samples").
void apply_json(Config& config, const nlohmann::json& json, const std::string& where = "");

// The settings of a `--config` JSON object: the defaults of its "system" (or of `system` when
// that is non-empty; cartpole when neither is), then every key of the object, then
// check_choices. The program and the Python module both read settings this way.
Config config_from_json(const nlohmann::json& json, const std::string& system = "");

// The settings of a `--config` JSON object for a system of your own (not a shipped one): it has
// no defaults of its own, so the cart pole's stand in for what the object leaves out (give
// every setting for a system of another size); "system" is ignored and becomes system.name().
// The Python module and examples/double_integrator read a user's settings this way.
Config config_for_system(nlohmann::json json, const System& system);

// The named choices (controller, law, jump_scaling, importance_noise, sigma_j_reading) are
// ones there are, and check_system_settings.
void check_choices(const Config& config);

// The settings of one system alone (cart_position_weight: the cart pole's, >= 0), else
// InvalidSetting naming the key.
void check_system_settings(const Config& config);

// The shipped system of that name with its default parameters.
std::unique_ptr<System> make_system(const std::string& name);
// The shipped system of config.system with the parameters config sets (cart_position_weight);
// every front end builds its system this way (check_system_settings first).
std::unique_ptr<System> make_system(const Config& config);

// Σ_J of the world and the sampler: sigma_j resolved to `size` x `size`, read as sigma_j_reading
// says (standard_deviation: a number or a diagonal list of σ ≥ 0, squared entry by entry).
Matrix jump_covariance(const Config& config, Eigen::Index size);

// SplitMix64's finaliser (a bijection of 64-bit words).
std::uint64_t splitmix64(std::uint64_t z);
// The sampler seed of trial t: the seed itself for t = 0, else splitmix64(splitmix64(seed) + t).
// The true system's streams are keyed by (seed, trial) directly (TrueNoiseSettings).
std::uint64_t trial_sampler_seed(std::uint64_t seed, std::uint64_t trial);

// The library settings for one trial (trial t: its own disturbances and sampler noise).
MpcSettings make_mpc_settings(const Config& config, const System& system, std::uint64_t trial = 0);

// What one iteration of `update` (and `sample`) starts from: the configured initial state or
// the system's default, and the sampler of the configured controller (jumps for new, none for
// old). The program and the Python module share these.
Vector start_state(const MpcSettings& settings, const System& system);
reference::Sampler controller_sampler(const MpcSettings& settings, const System& system);

// What `sample` draws, keyed (iteration, sample, step): stream "sampling" is one iteration of the
// configured controller (c·Σ_D, jumps for new only; samples × horizon), stream "true" the true
// system over an episode (Σ_D, ν, Σ_J; 1 × steps; the key's iteration field is the trial), as
// run_episode draws it. Any other stream is an InvalidSetting naming "stream". The program and
// the Python module share it.
struct NoiseStream {
  NoiseSource source;
  int samples = 0, steps = 0;
  bool jumps = false;  // whether this stream samples jumps at all
};
NoiseStream noise_stream(const Config& config, const MpcSettings& settings, const System& system,
                         const std::string& stream);

Controller parse_controller(const std::string& text);
UpdateLaw parse_law(const std::string& text);
JumpScaling parse_jump_scaling(const std::string& text);
ImportanceNoise parse_importance_noise(const std::string& text);
// Whether sigma_j_reading is standard_deviation (true) or covariance (false); else InvalidSetting.
bool parse_sigma_j_reading(const std::string& text);

// MPPI_JUMP_MEMORY_LIMIT_GIB (default 16), or InvalidSetting naming it.
double memory_limit_gib();
// Refuses (InvalidSetting naming samples, steps or iterations) a request whose memory is above
// memory_limit_gib(): the perturbations of one iteration, the per-sample records where kept
// (`records`, or the reference implementation), `update --trace`'s text, and the episode.
void check_memory(const System& system, const Config& config, bool records, bool trace_text,
                  bool reference_implementation);

nlohmann::json to_json(const Config& config);

}  // namespace mppi_jump::engine
