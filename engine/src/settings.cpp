#include "mppi_jump/engine/settings.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::engine {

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
    throw InvalidSetting("system", "must be cartpole or quadrotor (got " + quote_input(system) + ")");
  }
  return c;
}


namespace {

CovarianceSpec covariance_from_json(const nlohmann::json& j, const std::string& key) {
  CovarianceSpec spec;
  if (j.is_number()) {
    spec.diagonal = {j.get<double>()};
  } else if (j.is_array() && !j.empty() && j[0].is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (!j[i].is_array())
        throw InvalidSetting(key, "must be a number, a list (diagonal) or a list of lists (matrix); row " +
                                      std::to_string(i) + " is " + std::string(j[i].type_name()));
      spec.full.push_back(json_number_list(j[i], key));
    }
  } else if (j.is_array()) {
    spec.diagonal = json_number_list(j, key);
  } else {
    throw InvalidSetting(key, "must be a number, a list (diagonal) or a list of lists (matrix) (got " +
                                  std::string(j.type_name()) + ")");
  }
  return spec;
}

}  // namespace

// The settings, in the order of the program's help (the model's, then the controller's).
const std::vector<SettingField>& setting_fields() {
  using G = SettingGroup;
  static const std::vector<SettingField> fields = {
      {"system", G::model, &Config::system, "cartpole | quadrotor (default cartpole)", {"cartpole", "quadrotor"}},
      {"dt", G::model, &Config::dt, "time step Δt [s]", {}},
      {"sigma_d", G::model, &Config::sigma_d,
       "Σ_D, covariance of ε per unit time: a number (times I) or a comma list (diagonal)", {}},
      {"nu", G::model, &Config::nu, "jump rate ν [1/s]; ν·Δt must be < 1", {}},
      {"sigma_j", G::model, &Config::sigma_j,
       "Σ_J, covariance of the jump marks: a number (times I) or a comma list (diagonal)", {}},
      {"sigma_j_reading", G::model, &Config::sigma_j_reading,
       "how sigma_j is read, in the world and the sampler alike: covariance (Σ_J as given, default) | "
       "standard_deviation (the numbers are σ: Σ_J = diag(σ²); a number or a comma list)",
       {"covariance", "standard_deviation"}, [](const Config& c) { return c.sigma_j_reading == "covariance"; }},
      {"jump_scaling", G::model, &Config::jump_scaling,
       "algorithm1 (x += H ε_J √Δt, default) | sde (x += H ε_J, Eq. 2) | dt (x += H ε_J Δt)",
       {"algorithm1", "sde", "dt"}},
      {"seed", G::model, &Config::seed, "seed of every noise stream (a non-negative integer)", {}},
      {"initial_state", G::model, &Config::initial_state, "comma list of the n initial states (default: the task's)", {}},
      {"cart_position_weight", G::model, &Config::cart_position_weight,
       "w_x, the cart pole's weight of x² in q (>= 0; default the cart pole's 1); cart pole only", {},
       [](const Config& c) { return std::isnan(c.cart_position_weight); }},
      {"controller", G::controller, &Config::controller, "new (jump-aware sampling) | old (Gaussian-only sampling)",
       {"new", "old"}},
      {"law", G::controller, &Config::law, "is (information-theoretic, Eq. 36) | sg (stochastic gradient, Eq. 49)",
       {"is", "sg"}},
      {"importance_noise", G::controller, &Config::importance_noise,
       "combined (jumps in q̃ and δu, Algorithm 1, default) | brownian (ε only, Section III)", {"combined", "brownian"}},
      {"cross_term", G::controller, &Config::cross_term,
       "γ on q̃'s cross term γλ uᵀℬη/√Δt, in [0, 1] (1: Eq. 35, default; < 1: later MPPI papers' form, not this "
       "paper's; 0 drops it)",
       {}, [](const Config& c) { return c.cross_term == 1.0; }},
      {"sampler_nu_factor", G::controller, &Config::sampler_nu_factor,
       "the new controller samples jumps at rate this·ν (>= 0; default 1, the world's rate; otherwise S̃ carries "
       "Eq. 12's γ^J)",
       {}, [](const Config& c) { return c.sampler_nu_factor == 1.0; }},
      {"sampler_sigma_j_factor", G::controller, &Config::sampler_sigma_j_factor,
       "the new controller samples marks of covariance this·Σ_J (> 0; default 1, the world's; otherwise S̃ carries "
       "Eq. 12's γ^M)",
       {}, [](const Config& c) { return c.sampler_sigma_j_factor == 1.0; }},
      {"ess_band_low", G::controller, &Config::ess_band_low,
       "with ess_band_high: each iteration's weights use the temperature that keeps ESS/M in [low, high] (0 < low "
       "< high <= 1; not the paper's fixed λ, errata E21); both 0 (default): λ fixed",
       {}, [](const Config& c) { return c.ess_band_low == 0.0; }},
      {"ess_band_high", G::controller, &Config::ess_band_high, "the upper end of ess_band_low's band (see there)",
       {}, [](const Config& c) { return c.ess_band_high == 0.0; }},
      {"samples", G::controller, &Config::samples, "M, sampled trajectories per iteration (>= 1)", {}},
      {"horizon", G::controller, &Config::horizon, "N, time steps in the horizon (>= 1)", {}},
      {"lambda", G::controller, &Config::lambda, "λ, temperature (> 0)", {}},
      {"exploration", G::controller, &Config::exploration, "c, the sampler uses covariance c·Σ_D (> 0)", {}},
      {"alpha", G::controller, &Config::alpha, "α₀, step size of the sg law (> 0)", {}},
      {"alpha_decay", G::controller, &Config::alpha_decay, "γ in αᵏ = α₀/(1 + k/k₀)^γ (>= 0; 0 = constant)", {}},
      {"alpha_offset", G::controller, &Config::alpha_offset, "k₀ in the step-size schedule (> 0)", {}},
      {"steps", G::controller, &Config::steps, "episode length in control steps (>= 1)", {}},
      {"iterations", G::controller, &Config::iterations, "optimisation iterations per control step (>= 1)", {}},
  };
  return fields;
}

const SettingField* find_setting(const std::string& key) {
  for (const SettingField& f : setting_fields())
    if (key == f.key) return &f;
  return nullptr;
}

namespace {
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;
}  // namespace

void apply_json(Config& c, const nlohmann::json& json, const std::string& where) {
  if (!json.is_object())
    throw InvalidSetting(where.empty() ? "config" : where,
                         "must be a JSON object (got " + std::string(json.type_name()) + ")");
  for (const auto& item : json.items()) {
    // Not a structured binding: clang 14 cannot capture one in the lambdas below.
    const std::string& name = item.key();
    const nlohmann::json& v = item.value();
    const std::string key = where.empty() ? name : where + "." + name;
    const SettingField* field = find_setting(name);
    if (!field) throw InvalidSetting(key, "is not a known setting (see mppi-jump --help)");
    std::visit(Overloaded{[&](std::string Config::*m) { c.*m = json_string(v, key); },
                          [&](int Config::*m) { c.*m = json_int(v, key); },
                          [&](double Config::*m) { c.*m = json_number(v, key); },
                          [&](CovarianceSpec Config::*m) { c.*m = covariance_from_json(v, key); },
                          [&](unsigned long long Config::*m) { c.*m = json_uint64(v, key); },
                          [&](std::vector<double> Config::*m) { c.*m = json_number_list(v, key); }},
               field->member);
  }
}

void apply_text(Config& c, const SettingField& field, const std::string& text) {
  const std::string key = field.key;
  std::visit(Overloaded{[&](std::string Config::*m) { c.*m = text; },
                        [&](int Config::*m) { c.*m = parse_int(key, text); },
                        [&](double Config::*m) { c.*m = parse_double(key, text); },
                        [&](CovarianceSpec Config::*m) { c.*m = {parse_number_list(key, text), {}}; },
                        [&](unsigned long long Config::*m) { c.*m = parse_seed(text); },
                        [&](std::vector<double> Config::*m) { c.*m = parse_number_list(key, text); }},
             field.member);
}


Config config_from_json(const nlohmann::json& json, const std::string& system) {
  if (!json.is_object()) throw InvalidSetting("config", "must be a JSON object");
  std::string name = "cartpole";
  if (json.contains("system")) {
    if (!json["system"].is_string())
      throw InvalidSetting("system", "must be a string, cartpole or quadrotor (got " +
                                         std::string(json["system"].type_name()) + ")");
    name = json["system"].get<std::string>();
  }
  if (!system.empty()) name = system;
  Config c = default_config(name);
  apply_json(c, json);
  c.system = name;
  check_choices(c);
  return c;
}

Config config_for_system(nlohmann::json json, const System& system) {
  if (json.is_object()) json.erase("system");
  Config c = config_from_json(json, "cartpole");
  c.system = system.name();
  check_system_settings(c);  // a system of your own has no cart_position_weight
  return c;
}

void check_choices(const Config& c) {
  parse_controller(c.controller);
  parse_law(c.law);
  parse_jump_scaling(c.jump_scaling);
  parse_importance_noise(c.importance_noise);
  parse_sigma_j_reading(c.sigma_j_reading);
  check_system_settings(c);
}

void check_system_settings(const Config& c) {
  const double w = c.cart_position_weight;
  if (std::isnan(w)) return;  // the system's own
  if (c.system != "cartpole")
    throw InvalidSetting("cart_position_weight", "is the cart pole's weight w_x of x² in q; the system " +
                                                     quote_input(c.system) + " has none (leave it out)");
  if (!std::isfinite(w) || w < 0) {
    char text[96];
    std::snprintf(text, sizeof text, "must be a finite number >= 0 (got %.17g)", w);
    throw InvalidSetting("cart_position_weight", text);
  }
}

std::unique_ptr<System> make_system(const std::string& name) {
  if (name == "cartpole") return std::make_unique<CartPole>();
  if (name == "quadrotor") return std::make_unique<Quadrotor>();
  throw InvalidSetting("system", "must be cartpole or quadrotor (got " + quote_input(name) + ")");
}

std::unique_ptr<System> make_system(const Config& c) {
  check_system_settings(c);
  if (c.system == "cartpole" && !std::isnan(c.cart_position_weight)) {
    CartPoleParameters p;
    p.weight_position = c.cart_position_weight;
    return std::make_unique<CartPole>(p);
  }
  return make_system(c.system);
}

Matrix jump_covariance(const Config& c, Eigen::Index size) {
  if (!parse_sigma_j_reading(c.sigma_j_reading)) return c.sigma_j.resolve("sigma_j", size);
  if (!c.sigma_j.full.empty())
    throw InvalidSetting("sigma_j", "is read as standard deviations (sigma_j_reading standard_deviation): give a "
                                    "number or a diagonal list of σ, not a full matrix");
  CovarianceSpec squared;
  for (const double sigma : c.sigma_j.diagonal) {
    if (!std::isfinite(sigma) || sigma < 0) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "is read as standard deviations (sigma_j_reading standard_deviation): each must be a finite "
                    "number >= 0 (got %.17g)", sigma);
      throw InvalidSetting("sigma_j", text);
    }
    squared.diagonal.push_back(sigma * sigma);
  }
  return squared.resolve("sigma_j", size);
}

Controller parse_controller(const std::string& text) {
  if (text == "new") return Controller::jump_aware;
  if (text == "old") return Controller::gaussian_only;
  throw InvalidSetting("controller", "must be new (jump-aware) or old (Gaussian-only) (got " + quote_input(text) + ")");
}

UpdateLaw parse_law(const std::string& text) {
  if (text == "is") return UpdateLaw::importance_sampling;
  if (text == "sg") return UpdateLaw::stochastic_gradient;
  throw InvalidSetting("law", "must be is (Eq. 36) or sg (Eq. 49) (got " + quote_input(text) + ")");
}

JumpScaling parse_jump_scaling(const std::string& text) {
  if (text == "algorithm1") return JumpScaling::algorithm1;
  if (text == "sde") return JumpScaling::sde;
  if (text == "dt") return JumpScaling::dt;
  throw InvalidSetting("jump_scaling", "must be algorithm1, sde or dt (got " + quote_input(text) + ")");
}

ImportanceNoise parse_importance_noise(const std::string& text) {
  if (text == "combined") return ImportanceNoise::combined;
  if (text == "brownian") return ImportanceNoise::brownian;
  throw InvalidSetting("importance_noise", "must be combined (Algorithm 1) or brownian (Section III) (got " + quote_input(text) + ")");
}

bool parse_sigma_j_reading(const std::string& text) {
  if (text == "covariance") return false;
  if (text == "standard_deviation") return true;
  throw InvalidSetting("sigma_j_reading", "must be covariance (Σ_J as given) or standard_deviation (Σ_J = diag(σ²)) (got " +
                                              quote_input(text) + ")");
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
  s.sampler.sigma_j = jump_covariance(c, system.jump_dim());
  s.sampler.jump_rate = c.nu;
  s.sampler.cross_term_coefficient = c.cross_term;
  s.sampler.ess_band = {c.ess_band_low, c.ess_band_high};
  // The sampler's own jump law (issue 19's R5): the weights then target the world's (Eq. 12).
  require_nonnegative("sampler_nu_factor", c.sampler_nu_factor);
  require_positive("sampler_sigma_j_factor", c.sampler_sigma_j_factor);
  // With a factor of 1 the sampler's rate is ν itself, checked (and named) as nu below.
  if (c.sampler_nu_factor != 1.0 && !(c.sampler_nu_factor * c.nu * c.dt < 1.0)) {
    char text[160];
    std::snprintf(text, sizeof text, "the sampler's jump probability sampler_nu_factor·ν·Δt must be < 1 (got %.6g)",
                  c.sampler_nu_factor * c.nu * c.dt);
    throw InvalidSetting("sampler_nu_factor", text);
  }
  if (c.sampler_nu_factor != 1.0 || c.sampler_sigma_j_factor != 1.0) {
    s.sampler.world_jump_law = JumpLaw{s.sampler.jump_rate, s.sampler.sigma_j};
    s.sampler.jump_rate = c.sampler_nu_factor * c.nu;
    s.sampler.sigma_j = c.sampler_sigma_j_factor * s.sampler.sigma_j;
  }
  s.sampler.jump_scaling = scaling;
  s.sampler.importance_noise = parse_importance_noise(c.importance_noise);
  // Trial 0 uses the seed as given; trial t > 0 a seed derived from (seed, t).
  s.sampler.seed = trial_sampler_seed(c.seed, trial);
  s.step_size = {c.alpha, c.alpha_decay, c.alpha_offset};
  s.iterations_per_step = c.iterations;
  s.steps = c.steps;
  // The true system: same Σ_D, ν, Σ_J (the premise of Section VI), its own streams.
  s.true_noise.sigma_d = s.sampler.sigma_d;
  s.true_noise.sigma_j = jump_covariance(c, system.jump_dim());  // the world's own, whatever the sampler's
  s.true_noise.jump_rate = c.nu;
  s.true_noise.jump_scaling = scaling;
  s.true_noise.seed = c.seed;
  s.true_noise.trial = trial;
  if (!c.initial_state.empty())
    s.initial_state = Eigen::Map<const Vector>(c.initial_state.data(),
                                               static_cast<Eigen::Index>(c.initial_state.size()));
  // w_x is the system's (make_system(config) builds it in): a system built otherwise would
  // silently run with another cost than the settings say.
  if (!std::isnan(c.cart_position_weight)) {
    const auto* cartpole = dynamic_cast<const CartPole*>(&system);
    if (!cartpole)
      throw InvalidSetting("cart_position_weight", "is the cart pole's weight w_x of x² in q; the system " +
                                                       quote_input(system.name()) + " has none (leave it out)");
    if (cartpole->parameters().weight_position != c.cart_position_weight)
      throw InvalidSetting("cart_position_weight", "differs from the cart pole's own weight (build the system with "
                                                   "make_system(config))");
  }
  reference::validate(system, s);
  // The sampler's covariance c·Σ_D: each factor finite is not enough (1e300 · 1e300).
  if (!(c.exploration * s.sampler.sigma_d).allFinite()) {
    char text[160];
    std::snprintf(text, sizeof text, "c·Σ_D must be finite (got c = %.3g with Σ_D entries up to %.3g)", c.exploration,
                  s.sampler.sigma_d.cwiseAbs().maxCoeff());
    throw InvalidSetting("exploration", text);
  }
  return s;
}

Vector start_state(const MpcSettings& settings, const System& system) {
  return settings.initial_state.size() ? settings.initial_state : system.default_initial_state();
}

reference::Sampler controller_sampler(const MpcSettings& settings, const System& system) {
  SamplerSettings s = settings.sampler;
  s.sample_jumps = settings.controller == Controller::jump_aware;
  return reference::make_sampler(system, s);
}

NoiseStream noise_stream(const Config& c, const MpcSettings& settings, const System& system,
                         const std::string& stream) {
  if (stream == "sampling")
    return {controller_sampler(settings, system).noise, c.samples, c.horizon,
            settings.controller == Controller::jump_aware};
  // The trial is not part of the source: it is the key's iteration field when drawing.
  if (stream == "true") return {reference::true_noise_source(system, settings.true_noise, c.dt), 1, c.steps, true};
  throw InvalidSetting("stream", "must be sampling or true (got " + quote_input(stream) + ")");
}

nlohmann::json to_json(const Config& c) {
  nlohmann::json j = nlohmann::json::object();
  for (const SettingField& f : setting_fields()) {
    if (f.omitted_at_default && f.omitted_at_default(c)) continue;
    std::visit(Overloaded{[&](CovarianceSpec Config::*m) {
                            const CovarianceSpec& s = c.*m;
                            if (!s.full.empty()) j[f.key] = s.full;
                            else if (s.diagonal.size() == 1) j[f.key] = s.diagonal[0];
                            else j[f.key] = s.diagonal;
                          },
                          [&](std::vector<double> Config::*m) {
                            if (!(c.*m).empty()) j[f.key] = c.*m;  // empty: the system's default
                          },
                          [&](auto m) { j[f.key] = c.*m; }},
               f.member);
  }
  return j;
}

// MPPI_JUMP_MEMORY_LIMIT_GIB, default 16 GiB.
double memory_limit_gib() {
  const char* env = std::getenv("MPPI_JUMP_MEMORY_LIMIT_GIB");
  if (!env || !*env) return 16;
  const auto v = parse_finite_number(env);
  if (!v || *v <= 0)
    throw InvalidSetting("MPPI_JUMP_MEMORY_LIMIT_GIB", "must be a positive number of GiB (got " + quote_input(env) + ")");
  return *v;
}

// The memory a request needs, refused before any work above MPPI_JUMP_MEMORY_LIMIT_GIB (default
// 16 GiB): the perturbations of one iteration (M·N·m doubles), the per-sample records where
// they are kept (the reference's rollouts, or `update`'s trace: n(N+1) + (p+m+q)N doubles and N
// flags per sample, and for the trace the JSON text, ≈ 25 bytes a number), and the episode.
void check_memory(const System& system, const Config& c, bool records, bool trace_text,
                  bool reference_implementation) {
  const double M = c.samples, N = c.horizon, n = static_cast<double>(system.state_dim()),
               m = static_cast<double>(system.control_dim()), p = static_cast<double>(system.diffusion_dim()),
               q = static_cast<double>(system.jump_dim());
  const double per_sample_record = 8.0 * (n * (N + 1) + (p + m + q) * N) + N;
  double iteration_bytes = 8.0 * M * N * m;
  if (records || reference_implementation) iteration_bytes += M * per_sample_record;
  if (trace_text) iteration_bytes += M * 25.0 * (p + q + m + 1) * N;
  // The episode: states, controls and noise per step, and one effective sample size per iteration.
  const double episode_bytes = 8.0 * c.steps * (n + m + p + q) + 8.0 * c.steps * static_cast<double>(c.iterations);
  const double bytes = iteration_bytes + episode_bytes;
  const double limit_gib = memory_limit_gib();
  const double gib = bytes / (1024.0 * 1024.0 * 1024.0);
  if (gib > limit_gib) {
    // Named after the larger part: the iteration's (samples x horizon) or the episode's.
    char text[240];
    std::string field = "samples";
    if (episode_bytes > iteration_bytes) {
      field = c.iterations > n + m + p + q ? "iterations" : "steps";
      std::snprintf(text, sizeof text,
                    "steps x iterations (%d x %d) would need %.1f GiB, above the limit of %.1f GiB "
                    "(MPPI_JUMP_MEMORY_LIMIT_GIB raises it)",
                    c.steps, c.iterations, gib, limit_gib);
    } else {
      std::snprintf(text, sizeof text,
                    "samples x horizon (%d x %d) would need %.1f GiB, above the limit of %.1f GiB "
                    "(MPPI_JUMP_MEMORY_LIMIT_GIB raises it)",
                    c.samples, c.horizon, gib, limit_gib);
    }
    throw InvalidSetting(field, text);
  }
}

}  // namespace mppi_jump::engine
