#include "config.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::app {

Matrix CovarianceSpec::resolve(const std::string& field, Eigen::Index size) const {
  Matrix m;
  if (!full.empty()) {
    if (static_cast<Eigen::Index>(full.size()) != size)
      throw InvalidSetting(field, "must have " + std::to_string(size) + " rows (got " +
                                      std::to_string(full.size()) + ")");
    m.resize(size, size);
    for (Eigen::Index i = 0; i < size; ++i) {
      if (static_cast<Eigen::Index>(full[i].size()) != size)
        throw InvalidSetting(field, "row " + std::to_string(i) + " must have " +
                                        std::to_string(size) + " entries");
      for (Eigen::Index j = 0; j < size; ++j) m(i, j) = full[i][j];
    }
  } else if (diagonal.size() == 1) {
    m = diagonal[0] * Matrix::Identity(size, size);
  } else if (static_cast<Eigen::Index>(diagonal.size()) == size) {
    m = Eigen::Map<const Vector>(diagonal.data(), size).asDiagonal();
  } else {
    throw InvalidSetting(field, "must be one number or " + std::to_string(size) +
                                    " comma-separated numbers (got " +
                                    std::to_string(diagonal.size()) + ")");
  }
  require_finite(field, m);
  return m;
}

Config default_config(const std::string& system) {
  Config c;
  c.system = system;
  if (system == "cartpole") {
    // MPPI-Generic's cart pole example: dt 0.02, horizon 100; the paper: 1000 samples.
    c.samples = 1000;
    c.horizon = 100;
    c.dt = 0.02;
    c.lambda = 2.0;
    c.exploration = 1.0;
    // Control-equivalent std sqrt(0.1/0.02) = 2.2 N. MPPI-Generic samples 5 N (Σ_D = 0.5), but as
    // the true system's noise that equals the force limit and the pole is not held up reliably
    // (measured over 10 trials: upright at the end 5/10 new, 4/10 old with 0.5; 10/10 new,
    // 8/10 old with 0.1).
    c.sigma_d.diagonal = {0.1};
    c.nu = 0.25;                 // Table I
    c.sigma_j.diagonal = {2.0};  // Table I
    c.steps = 500;               // 10 s
  } else if (system == "quadrotor") {
    // MPPI-Generic's hover test: dt 0.01, horizon 150, λ 4; the paper: 3000 samples. Its
    // noise (0.5 rad/s, 2 N) is too small to fly to a target: with it the importance weights
    // collapse (errata E15), so we sample 2 rad/s and 5 N (control-equivalent; Σ_D = std² Δt).
    c.samples = 3000;
    c.horizon = 150;
    c.dt = 0.01;
    c.lambda = 4.0;
    c.exploration = 1.0;
    c.sigma_d.diagonal = {4.0 * 0.01, 4.0 * 0.01, 4.0 * 0.01, 25.0 * 0.01};
    c.nu = 0.2;                  // Table II
    c.sigma_j.diagonal = {5.0};  // Table II
    c.steps = 600;               // 6 s
  } else {
    throw InvalidSetting("system", "must be cartpole or quadrotor (got '" + system + "')");
  }
  return c;
}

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
      throw InvalidSetting(field, "must be a finite number or a comma-separated list of them (got '" + text + "')");
    values.push_back(*v);
  }
  if (values.empty()) throw InvalidSetting(field, "must not be empty");
  return values;
}

namespace {

template <class T>
T get(const nlohmann::json& j, const std::string& key) {
  try {
    return j.get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InvalidSetting(key, "has the wrong type in the config file (got " +
                                  std::string(j.type_name()) + ")");
  }
}

int int_setting(const nlohmann::json& j, const std::string& key) {
  return static_cast<int>(json_integer(j, key, -2147483647, 2147483647));
}

CovarianceSpec covariance_from_json(const nlohmann::json& j, const std::string& key) {
  CovarianceSpec spec;
  if (j.is_number()) {
    spec.diagonal = {j.get<double>()};
  } else if (j.is_array() && !j.empty() && j[0].is_array()) {
    spec.full = get<std::vector<std::vector<double>>>(j, key);
  } else if (j.is_array()) {
    spec.diagonal = get<std::vector<double>>(j, key);
  } else {
    throw InvalidSetting(key, "must be a number, a list (diagonal) or a list of lists (matrix)");
  }
  return spec;
}

}  // namespace

void apply_json(Config& c, const nlohmann::json& json) {
  if (!json.is_object()) throw InvalidSetting("config", "must be a JSON object");
  for (const auto& [key, v] : json.items()) {
    if (key == "system") c.system = get<std::string>(v, key);
    else if (key == "controller") c.controller = get<std::string>(v, key);
    else if (key == "law") c.law = get<std::string>(v, key);
    else if (key == "samples") c.samples = int_setting(v, key);
    else if (key == "horizon") c.horizon = int_setting(v, key);
    else if (key == "steps") c.steps = int_setting(v, key);
    else if (key == "iterations") c.iterations = int_setting(v, key);
    else if (key == "dt") c.dt = get<double>(v, key);
    else if (key == "lambda") c.lambda = get<double>(v, key);
    else if (key == "exploration") c.exploration = get<double>(v, key);
    else if (key == "alpha") c.alpha = get<double>(v, key);
    else if (key == "alpha_decay") c.alpha_decay = get<double>(v, key);
    else if (key == "alpha_offset") c.alpha_offset = get<double>(v, key);
    else if (key == "sigma_d") c.sigma_d = covariance_from_json(v, key);
    else if (key == "sigma_j") c.sigma_j = covariance_from_json(v, key);
    else if (key == "nu") c.nu = get<double>(v, key);
    else if (key == "jump_scaling") c.jump_scaling = get<std::string>(v, key);
    else if (key == "importance_noise") c.importance_noise = get<std::string>(v, key);
    else if (key == "seed") c.seed = json_unsigned(v, key);
    else if (key == "initial_state") c.initial_state = get<std::vector<double>>(v, key);
    else throw InvalidSetting(key, "is not a known setting (see mppi-jump --help)");
  }
}

Config config_from_json(const nlohmann::json& file, const std::optional<std::string>& system_flag) {
  if (!file.is_object()) throw InvalidSetting("config", "must be a JSON object");
  std::string system = "cartpole";
  if (file.contains("system")) {
    if (!file["system"].is_string()) throw InvalidSetting("system", "must be a string");
    system = file["system"].get<std::string>();
  }
  if (system_flag) system = *system_flag;
  Config c = default_config(system);
  apply_json(c, file);
  c.system = system;
  return c;
}

namespace {
std::string json_text(const nlohmann::json& j) {
  std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}
}  // namespace

long long json_integer(const nlohmann::json& j, const std::string& field, long long low, long long high) {
  const std::string allowed =
      "must be an integer in " + std::to_string(low) + ".." + std::to_string(high) + " (got " + json_text(j) + ")";
  if (j.is_number_unsigned()) {
    const auto v = j.get<unsigned long long>();
    if (high < 0 || v > static_cast<unsigned long long>(high)) throw InvalidSetting(field, allowed);
    if (static_cast<long long>(v) < low) throw InvalidSetting(field, allowed);
    return static_cast<long long>(v);
  }
  if (j.is_number_integer()) {
    const auto v = j.get<long long>();
    if (v < low || v > high) throw InvalidSetting(field, allowed);
    return v;
  }
  if (j.is_number_float()) {
    // Compared as doubles before any conversion: a cast of an out-of-range double is undefined.
    const double v = j.get<double>();
    if (!std::isfinite(v) || v != std::floor(v) || v < static_cast<double>(low) || v > static_cast<double>(high) ||
        v < -9223372036854775808.0 || v >= 9223372036854775808.0)
      throw InvalidSetting(field, allowed);
    return static_cast<long long>(v);
  }
  throw InvalidSetting(field, allowed);
}

unsigned long long json_unsigned(const nlohmann::json& j, const std::string& field) {
  const std::string allowed = "must be a non-negative integer below 2^64 (got " + json_text(j) + ")";
  if (j.is_number_unsigned()) return j.get<unsigned long long>();
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (std::isfinite(v) && v == std::floor(v) && v >= 0 && v < 18446744073709551616.0)
      return static_cast<unsigned long long>(v);
  }
  throw InvalidSetting(field, allowed);
}

std::unique_ptr<System> make_system(const std::string& name) {
  if (name == "cartpole") return std::make_unique<CartPole>();
  if (name == "quadrotor") return std::make_unique<Quadrotor>();
  throw InvalidSetting("system", "must be cartpole or quadrotor (got '" + name + "')");
}

Controller parse_controller(const std::string& text) {
  if (text == "new") return Controller::jump_aware;
  if (text == "old") return Controller::gaussian_only;
  throw InvalidSetting("controller", "must be new (jump-aware) or old (Gaussian-only) (got '" + text + "')");
}

UpdateLaw parse_law(const std::string& text) {
  if (text == "is") return UpdateLaw::importance_sampling;
  if (text == "sg") return UpdateLaw::stochastic_gradient;
  throw InvalidSetting("law", "must be is (Eq. 36) or sg (Eq. 49) (got '" + text + "')");
}

JumpScaling parse_jump_scaling(const std::string& text) {
  if (text == "algorithm1") return JumpScaling::algorithm1;
  if (text == "sde") return JumpScaling::sde;
  throw InvalidSetting("jump_scaling", "must be algorithm1 or sde (got '" + text + "')");
}

ImportanceNoise parse_importance_noise(const std::string& text) {
  if (text == "combined") return ImportanceNoise::combined;
  if (text == "brownian") return ImportanceNoise::brownian;
  throw InvalidSetting("importance_noise", "must be combined (Algorithm 1) or brownian (Section III) (got '" + text + "')");
}

std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The seed is mixed before the trial is added, so (s, t) and (s + 1, t − 1) no longer meet
// (splitmix64(s + t) made them share every sampler stream).
std::uint64_t trial_sampler_seed(std::uint64_t seed, std::uint64_t trial) {
  return trial == 0 ? seed : splitmix64(splitmix64(seed) + trial);
}

MpcSettings make_mpc_settings(const Config& c, const System& system, std::uint64_t trial) {
  MpcSettings s;
  s.controller = parse_controller(c.controller);
  s.law = parse_law(c.law);
  const JumpScaling scaling = parse_jump_scaling(c.jump_scaling);
  s.sampler.samples = c.samples;
  s.sampler.horizon = c.horizon;
  s.sampler.dt = c.dt;
  s.sampler.lambda = c.lambda;
  s.sampler.exploration = c.exploration;
  s.sampler.sigma_d = c.sigma_d.resolve("sigma_d", system.diffusion_dim());
  s.sampler.sigma_j = c.sigma_j.resolve("sigma_j", system.jump_dim());
  s.sampler.jump_rate = c.nu;
  s.sampler.jump_scaling = scaling;
  s.sampler.importance_noise = parse_importance_noise(c.importance_noise);
  // Trial 0 uses the seed as given; trial t > 0 a seed derived from (seed, t).
  s.sampler.seed = trial_sampler_seed(c.seed, trial);
  s.step_size = {c.alpha, c.alpha_decay, c.alpha_offset};
  s.iterations_per_step = c.iterations;
  s.steps = c.steps;
  // The true system: same Σ_D, ν, Σ_J (the premise of Section VI), its own streams.
  s.true_noise.sigma_d = s.sampler.sigma_d;
  s.true_noise.sigma_j = s.sampler.sigma_j;
  s.true_noise.jump_rate = c.nu;
  s.true_noise.jump_scaling = scaling;
  s.true_noise.seed = c.seed;
  s.true_noise.trial = trial;
  if (!c.initial_state.empty())
    s.initial_state = Eigen::Map<const Vector>(c.initial_state.data(),
                                               static_cast<Eigen::Index>(c.initial_state.size()));
  reference::validate(system, s);
  return s;
}

// The memory a request needs, refused before any work above MPPI_JUMP_MEMORY_LIMIT_GIB (default
// 16 GiB): the perturbations of one iteration (M·N·m doubles), the per-sample records where
// they are kept (the reference's rollouts, or `update`'s trace: n(N+1) + (p+m+q)N doubles and N
// flags per sample, and for the trace the JSON text, ≈ 25 bytes a number), and the episode.
void check_memory(const System& system, const Config& c, bool records, bool trace_text, bool reference_implementation) {
  const double M = c.samples, N = c.horizon, n = static_cast<double>(system.state_dim()),
               m = static_cast<double>(system.control_dim()), p = static_cast<double>(system.diffusion_dim()),
               q = static_cast<double>(system.jump_dim());
  const double per_sample_record = 8.0 * (n * (N + 1) + (p + m + q) * N) + N;
  double bytes = 8.0 * M * N * m + 8.0 * c.steps * (n + m + p + q);
  if (records || reference_implementation) bytes += M * per_sample_record;
  if (trace_text) bytes += M * 25.0 * (p + q + m + 1) * N;
  double limit_gib = 16;
  if (const char* env = std::getenv("MPPI_JUMP_MEMORY_LIMIT_GIB"); env && *env) {
    const auto v = parse_finite_number(env);
    if (!v || *v <= 0) throw InvalidSetting("MPPI_JUMP_MEMORY_LIMIT_GIB", "must be a positive number of GiB");
    limit_gib = *v;
  }
  const double gib = bytes / (1024.0 * 1024.0 * 1024.0);
  if (gib > limit_gib) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "samples x horizon (%d x %d) would need %.1f GiB, above the limit of %.1f GiB "
                  "(MPPI_JUMP_MEMORY_LIMIT_GIB raises it)",
                  c.samples, c.horizon, gib, limit_gib);
    throw InvalidSetting("samples", text);
  }
}

nlohmann::json to_json(const Config& c) {
  auto cov = [](const CovarianceSpec& s) -> nlohmann::json {
    if (!s.full.empty()) return s.full;
    if (s.diagonal.size() == 1) return s.diagonal[0];
    return s.diagonal;
  };
  nlohmann::json j = {{"system", c.system},       {"controller", c.controller},
                      {"law", c.law},             {"samples", c.samples},
                      {"horizon", c.horizon},     {"steps", c.steps},
                      {"iterations", c.iterations}, {"dt", c.dt},
                      {"lambda", c.lambda},       {"exploration", c.exploration},
                      {"alpha", c.alpha},         {"alpha_decay", c.alpha_decay},
                      {"alpha_offset", c.alpha_offset}, {"sigma_d", cov(c.sigma_d)},
                      {"sigma_j", cov(c.sigma_j)}, {"nu", c.nu},
                      {"jump_scaling", c.jump_scaling}, {"importance_noise", c.importance_noise},
                      {"seed", c.seed}};
  if (!c.initial_state.empty()) j["initial_state"] = c.initial_state;
  return j;
}

}  // namespace mppi_jump::app
