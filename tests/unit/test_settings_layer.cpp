// The program's settings layer (engine/src/settings.cpp) observed from outside: a `--config` JSON object
// with every field away from its default, read by config_from_json and turned into the
// library's settings by make_mpc_settings, with every expected value written here from the
// README's meaning of each key (not from the code under test). Issue 9: a fault in how the true
// system, the sampler or the trials are built must fail a C++ test, not only the Python
// re-derivations (crosscheck.run_trajectory, crosscheck.noise_streams).
#include <gtest/gtest.h>
#include "mppi_jump_test/bits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <utility>

#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/dynamics.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/validation.hpp"

using namespace mppi_jump;
using namespace mppi_jump::engine;

namespace {

// SplitMix64 as published (Steele, Lea, Flood 2014; Vigna's splitmix64.c), restated here.
std::uint64_t published_splitmix64(std::uint64_t x) {
  std::uint64_t z = x + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

const nlohmann::json kEveryField = {
    {"system", "cartpole"}, {"controller", "old"},   {"law", "sg"},        {"samples", 37},
    {"horizon", 13},        {"steps", 42},           {"iterations", 3},    {"dt", 0.025},
    {"lambda", 3.5},        {"exploration", 2.25},   {"alpha", 0.6},       {"alpha_decay", 0.7},
    {"alpha_offset", 4.0},  {"sigma_d", 0.15},       {"sigma_j", 2.5},     {"nu", 0.8},
    {"jump_scaling", "sde"}, {"importance_noise", "brownian"}, {"seed", 1234},
    {"initial_state", {0.1, 0.2, 0.3, 0.4}}};

Config every_field_with_controller(const char* controller) {
  nlohmann::json j = kEveryField;
  j["controller"] = controller;
  return config_from_json(j);
}

}  // namespace

TEST(SettingsLayer, SplitMix64IsThePublishedFunction) {
  // The first two outputs of the published generator seeded with 0 (next() adds γ, then
  // mixes): our splitmix64(z) adds γ too, so they are splitmix64(0) and splitmix64(γ).
  EXPECT_EQ(published_splitmix64(0), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(published_splitmix64(0x9E3779B97F4A7C15ull), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(splitmix64(0), published_splitmix64(0));
  for (std::uint64_t x : {1ull, 42ull, 0xFFFFFFFFFFFFFFFFull, 0x123456789ABCDEFull})
    EXPECT_EQ(splitmix64(x), published_splitmix64(x));
}

TEST(SettingsLayer, EveryKeyReachesTheLibrarySettingsItNames) {
  const CartPole cp;
  const Config c = config_from_json(kEveryField);
  const MpcSettings s = make_mpc_settings(c, cp, 5);
  EXPECT_EQ(s.controller, Controller::gaussian_only);
  EXPECT_EQ(s.law, UpdateLaw::stochastic_gradient);
  EXPECT_EQ(s.sampler.samples, 37);
  EXPECT_EQ(s.sampler.horizon, 13);
  EXPECT_EQ(s.steps, 42);
  EXPECT_EQ(s.iterations_per_step, 3);
  EXPECT_EQ(s.sampler.dt, 0.025);
  EXPECT_EQ(s.sampler.lambda, 3.5);
  EXPECT_EQ(s.sampler.exploration, 2.25);
  EXPECT_EQ(s.step_size.initial, 0.6);
  EXPECT_EQ(s.step_size.decay_exponent, 0.7);
  EXPECT_EQ(s.step_size.decay_offset, 4.0);
  EXPECT_EQ(s.sampler.sigma_d, Matrix::Constant(1, 1, 0.15));  // Σ_D itself: c is applied by the sampler
  EXPECT_EQ(s.sampler.sigma_j, Matrix::Constant(1, 1, 2.5));
  EXPECT_EQ(s.sampler.jump_rate, 0.8);
  EXPECT_EQ(s.sampler.jump_scaling, JumpScaling::sde);
  EXPECT_EQ(s.sampler.importance_noise, ImportanceNoise::brownian);
  EXPECT_EQ(s.initial_state, (Vector(4) << 0.1, 0.2, 0.3, 0.4).finished());
  // Trial 5's sampler: splitmix64(splitmix64(seed) + trial) (errata: seed + trial shared streams).
  EXPECT_EQ(s.sampler.seed, published_splitmix64(published_splitmix64(1234) + 5));
  // The true system (Section VI's premise): the configured Σ_D — not c·Σ_D —, ν (for the old
  // controller too: the world jumps whatever the controller samples), Σ_J, the same jump
  // scaling, the base seed and the trial as its key.
  EXPECT_EQ(s.true_noise.sigma_d, Matrix::Constant(1, 1, 0.15));
  EXPECT_EQ(s.true_noise.sigma_j, Matrix::Constant(1, 1, 2.5));
  EXPECT_EQ(s.true_noise.jump_rate, 0.8);
  EXPECT_EQ(s.true_noise.jump_scaling, JumpScaling::sde);
  EXPECT_EQ(s.true_noise.seed, 1234u);
  EXPECT_EQ(s.true_noise.trial, 5u);
  // Trial 0 uses the seed as given.
  EXPECT_EQ(make_mpc_settings(c, cp, 0).sampler.seed, 1234u);
  // The defaults really differ from every value above (else this test could not fail).
  const Config d = default_config("cartpole");
  EXPECT_NE(d.controller, c.controller);
  EXPECT_NE(d.law, c.law);
  for (auto [a, b] : {std::pair{d.samples, c.samples}, {d.horizon, c.horizon}, {d.steps, c.steps}, {d.iterations, c.iterations}})
    EXPECT_NE(a, b);
  for (auto [a, b] : {std::pair{d.dt, c.dt}, {d.lambda, c.lambda}, {d.exploration, c.exploration}, {d.alpha, c.alpha},
                      {d.alpha_decay, c.alpha_decay}, {d.alpha_offset, c.alpha_offset}, {d.nu, c.nu},
                      {d.sigma_d.diagonal[0], c.sigma_d.diagonal[0]}, {d.sigma_j.diagonal[0], c.sigma_j.diagonal[0]}})
    EXPECT_NE(a, b);
  EXPECT_NE(d.jump_scaling, c.jump_scaling);
  EXPECT_NE(d.importance_noise, c.importance_noise);
  EXPECT_NE(d.seed, c.seed);
}

TEST(SettingsLayer, TheSamplerOfEachControllerAndTheStartState) {
  const CartPole cp;
  for (const char* controller : {"new", "old"}) {
    SCOPED_TRACE(controller);
    const Config c = every_field_with_controller(controller);
    const MpcSettings s = make_mpc_settings(c, cp, 2);
    const reference::Sampler sampler = controller_sampler(s, cp);
    // New samples jumps at ν Δt, old never; both explore with L = √(c Σ_D).
    EXPECT_DOUBLE_EQ(sampler.noise.jump_probability, std::string(controller) == "new" ? 0.8 * 0.025 : 0.0);
    EXPECT_DOUBLE_EQ(sampler.noise.diffusion_cholesky(0, 0), std::sqrt(2.25 * 0.15));
    EXPECT_EQ(sampler.noise.stream, Stream::sampling);
    EXPECT_EQ(sampler.noise.seed, published_splitmix64(published_splitmix64(1234) + 2));
    EXPECT_EQ(start_state(s, cp), (Vector(4) << 0.1, 0.2, 0.3, 0.4).finished());
  }
  const Config plain = config_from_json({{"system", "cartpole"}});
  EXPECT_EQ(start_state(make_mpc_settings(plain, cp), cp), cp.default_initial_state());
}

TEST(SettingsLayer, NoiseStreamsAreTheControllersAndTheWorlds) {
  const CartPole cp;
  for (const char* controller : {"new", "old"}) {
    SCOPED_TRACE(controller);
    const Config c = every_field_with_controller(controller);
    const MpcSettings s = make_mpc_settings(c, cp);
    const bool jump_aware = std::string(controller) == "new";
    const NoiseStream sampling = noise_stream(c, s, cp, "sampling");
    EXPECT_EQ(sampling.samples, 37);
    EXPECT_EQ(sampling.steps, 13);
    EXPECT_EQ(sampling.jumps, jump_aware);
    EXPECT_EQ(sampling.source.stream, Stream::sampling);
    EXPECT_DOUBLE_EQ(sampling.source.jump_probability, jump_aware ? 0.8 * 0.025 : 0.0);
    EXPECT_DOUBLE_EQ(sampling.source.diffusion_cholesky(0, 0), std::sqrt(2.25 * 0.15));
    // The world over an episode (the trial is the key's iteration field), one row per step, Σ_D
    // not c·Σ_D, jumping at ν Δt whichever controller runs.
    const NoiseStream world = noise_stream(c, s, cp, "true");
    EXPECT_EQ(world.samples, 1);
    EXPECT_EQ(world.steps, 42);
    EXPECT_TRUE(world.jumps);
    EXPECT_EQ(world.source.stream, Stream::true_system);
    EXPECT_EQ(world.source.seed, 1234u);
    EXPECT_DOUBLE_EQ(world.source.jump_probability, 0.8 * 0.025);
    EXPECT_DOUBLE_EQ(world.source.diffusion_cholesky(0, 0), std::sqrt(0.15));
    EXPECT_DOUBLE_EQ(world.source.mark_cholesky(0, 0), std::sqrt(2.5));
    EXPECT_THROW(noise_stream(c, s, cp, "truth"), InvalidSetting);
  }
}

// Every trial of `compare` and `reproduce` has its own sampler seed, and (seed, trial) never
// meets (seed + 1, trial − 1) — the old derivation splitmix64(seed + trial) made them equal.
TEST(SettingsLayer, TrialsHaveDistinctSamplerSeedsAcrossTrialsAndBaseSeeds) {
  const Quadrotor quad;
  std::set<std::uint64_t> seeds;
  int count = 0;
  for (unsigned long long base : {7ull, 8ull, 9ull}) {
    Config c = default_config("quadrotor");
    c.seed = base;
    for (std::uint64_t trial = 0; trial < 50; ++trial, ++count) {
      const MpcSettings s = make_mpc_settings(c, quad, trial);
      seeds.insert(s.sampler.seed);
      EXPECT_EQ(s.true_noise.trial, trial);
      EXPECT_EQ(s.true_noise.seed, base);
    }
  }
  EXPECT_EQ(seeds.size(), static_cast<std::size_t>(count));
}

using mppi_jump::test::refusal_of;
using mppi_jump::test::same_bits;

// sigma_j_reading standard_deviation: the numbers of sigma_j are σ, and Σ_J = diag(σ²), for the
// world and the sampler alike; covariance (the default) is Σ_J as given.
TEST(SettingsLayer, SigmaJReadAsStandardDeviationsIsTheDiagonalOfTheirSquares) {
  const Quadrotor quad;
  Config c = default_config("quadrotor");
  c.sigma_j = {{1.5, 2.0, 0.0, 3.0}, {}};
  EXPECT_EQ(make_mpc_settings(c, quad).sampler.sigma_j, (Vector(4) << 1.5, 2.0, 0.0, 3.0).finished().asDiagonal().toDenseMatrix());
  c.sigma_j_reading = "standard_deviation";
  const MpcSettings s = make_mpc_settings(c, quad);
  const Matrix want = (Vector(4) << 2.25, 4.0, 0.0, 9.0).finished().asDiagonal();
  EXPECT_EQ(s.sampler.sigma_j, want);
  EXPECT_EQ(s.true_noise.sigma_j, want);  // the world's too
  EXPECT_EQ(jump_covariance(c, 4), want);
  c.sigma_j = {{5.0}, {}};  // one number: σ² I
  EXPECT_EQ(make_mpc_settings(c, quad).sampler.sigma_j, 25.0 * Matrix::Identity(4, 4));
  // The reading reaches the world's mark law: a mark's standard deviation is σ itself.
  const CartPole cp;
  Config d = default_config("cartpole");
  d.sigma_j = {{3.0}, {}};
  d.sigma_j_reading = "standard_deviation";
  const MpcSettings t = make_mpc_settings(d, cp);
  EXPECT_EQ(noise_stream(d, t, cp, "true").source.mark_cholesky(0, 0), 3.0);
  EXPECT_EQ(noise_stream(d, t, cp, "sampling").source.mark_cholesky(0, 0), 3.0);
  d.sigma_j_reading = "covariance";
  EXPECT_DOUBLE_EQ(noise_stream(d, make_mpc_settings(d, cp), cp, "true").source.mark_cholesky(0, 0), std::sqrt(3.0));
}

TEST(SettingsLayer, SigmaJReadingRefusesWhatIsNoStandardDeviation) {
  const CartPole cp;
  Config c = default_config("cartpole");
  c.sigma_j_reading = "variance";
  std::string m = refusal_of([&] { check_choices(c); });
  EXPECT_NE(m.find("invalid sigma_j_reading"), std::string::npos) << m;
  EXPECT_NE(m.find("covariance"), std::string::npos) << m;
  EXPECT_NE(m.find("standard_deviation"), std::string::npos) << m;
  EXPECT_NE(m.find("'variance'"), std::string::npos) << m;
  EXPECT_NE(refusal_of([&] { make_mpc_settings(c, cp); }).find("invalid sigma_j_reading"), std::string::npos);
  c.sigma_j_reading = "standard_deviation";
  c.sigma_j = {{-1.0}, {}};
  m = refusal_of([&] { make_mpc_settings(c, cp); });
  EXPECT_NE(m.find("invalid sigma_j"), std::string::npos) << m;
  EXPECT_NE(m.find(">= 0"), std::string::npos) << m;
  c.sigma_j = {{}, {{1.0}}};  // a full matrix is no list of σ
  m = refusal_of([&] { make_mpc_settings(c, cp); });
  EXPECT_NE(m.find("invalid sigma_j"), std::string::npos) << m;
  EXPECT_NE(m.find("not a full matrix"), std::string::npos) << m;
  c.sigma_j = {{0.0}, {}};  // σ = 0 exactly: no jump size, allowed (as Σ_J = 0 is)
  EXPECT_EQ(make_mpc_settings(c, cp).sampler.sigma_j, Matrix::Zero(1, 1));
  // From JSON, the reader of choices names the key and the two values.
  m = refusal_of([] { config_from_json({{"sigma_j_reading", "std"}}); });
  EXPECT_NE(m.find("invalid sigma_j_reading: must be covariance"), std::string::npos) << m;
}

// An episode with σ given as standard deviations is the episode with σ² given as the covariance,
// bit for bit (σ² computed the same way: σ·σ), on both implementations and both jump scalings.
TEST(SettingsLayer, AnEpisodeWithSigmaAsStandardDeviationIsOneWithItsSquareAsCovariance) {
  const CartPole cp;
  for (const double sigma : {1.5, 1.7, 3.0})
    for (const char* scaling : {"algorithm1", "sde"}) {
      SCOPED_TRACE(std::to_string(sigma) + " " + scaling);
      Config as_sd = default_config("cartpole");
      as_sd.samples = 32;
      as_sd.horizon = 12;
      as_sd.steps = 20;
      as_sd.nu = 5.0;  // ν Δt = 0.1: jumps in the world and the samples
      as_sd.jump_scaling = scaling;
      as_sd.seed = 77;
      as_sd.sigma_j = {{sigma}, {}};
      as_sd.sigma_j_reading = "standard_deviation";
      Config as_cov = as_sd;
      as_cov.sigma_j = {{sigma * sigma}, {}};
      as_cov.sigma_j_reading = "covariance";
      const EpisodeResult a = reference::run_episode(cp, make_mpc_settings(as_sd, cp, 3));
      const EpisodeResult b = reference::run_episode(cp, make_mpc_settings(as_cov, cp, 3));
      ASSERT_GT(std::count(a.true_jumps.begin(), a.true_jumps.end(), 1), 0);  // the world jumped
      EXPECT_TRUE(same_bits(a.states, b.states));
      EXPECT_TRUE(same_bits(a.controls, b.controls));
      EXPECT_TRUE(same_bits(a.true_marks, b.true_marks));
      EXPECT_EQ(std::memcmp(&a.running_cost, &b.running_cost, sizeof(double)), 0);
      // and not the episode of σ read as a covariance (else the setting did nothing)
      Config sigma_as_cov = as_sd;
      sigma_as_cov.sigma_j_reading = "covariance";
      if (sigma != 1.0)
        EXPECT_FALSE(same_bits(reference::run_episode(cp, make_mpc_settings(sigma_as_cov, cp, 3)).states, a.states));
    }
}

// cart_position_weight: the cart pole's w_x, built into the system by make_system(config); the
// default (unset) is the cart pole's own 1; the quadrotor and a system of one's own refuse it.
TEST(SettingsLayer, CartPositionWeightIsTheCartPolesWxAndOnlyTheCartPolesOne) {
  Config c = default_config("cartpole");
  EXPECT_TRUE(std::isnan(c.cart_position_weight));
  EXPECT_EQ(dynamic_cast<const CartPole&>(*make_system(c)).parameters().weight_position, 1.0);
  EXPECT_EQ(CartPoleParameters{}.weight_position, 1.0);  // "1 (today)" of the pre-registration
  c.cart_position_weight = 10.0;
  const auto system = make_system(c);
  const CartPole& cp = dynamic_cast<const CartPole&>(*system);
  EXPECT_EQ(cp.parameters().weight_position, 10.0);
  // q at x = 2, upright, at rest: w_x x² only.
  EXPECT_EQ(cp.state_cost((Vector(4) << 2.0, 0.0, 3.14159265358979323846, 0.0).finished()),
            CartPole().state_cost((Vector(4) << 2.0, 0.0, 3.14159265358979323846, 0.0).finished()) + 9.0 * 4.0);
  // Everything else of the cart pole is its default.
  const CartPoleParameters d;
  EXPECT_EQ(cp.parameters().weight_velocity, d.weight_velocity);
  EXPECT_EQ(cp.parameters().weight_angle, d.weight_angle);
  EXPECT_NO_THROW(make_mpc_settings(c, *system));
  // A system built without it runs another cost than the settings say: refused, not ignored.
  std::string m = refusal_of([&] { make_mpc_settings(c, CartPole()); });
  EXPECT_NE(m.find("invalid cart_position_weight"), std::string::npos) << m;
  c.cart_position_weight = 0.0;  // exactly 0: no position cost, allowed
  EXPECT_EQ(dynamic_cast<const CartPole&>(*make_system(c)).parameters().weight_position, 0.0);
  c.cart_position_weight = -1.0;
  m = refusal_of([&] { make_system(c); });
  EXPECT_NE(m.find("invalid cart_position_weight"), std::string::npos) << m;
  EXPECT_NE(m.find(">= 0"), std::string::npos) << m;
  m = refusal_of([] { config_from_json({{"system", "quadrotor"}, {"cart_position_weight", 10}}); });
  EXPECT_NE(m.find("invalid cart_position_weight"), std::string::npos) << m;
  EXPECT_NE(m.find("cart pole"), std::string::npos) << m;
  Config q = default_config("quadrotor");
  q.cart_position_weight = 1.0;
  EXPECT_NE(refusal_of([&] { make_system(q); }).find("invalid cart_position_weight"), std::string::npos);
  EXPECT_NE(refusal_of([&] { make_mpc_settings(q, Quadrotor()); }).find("invalid cart_position_weight"), std::string::npos);
  EXPECT_NE(refusal_of([] { config_for_system({{"cart_position_weight", 2}}, Quadrotor()); }).find("cart_position_weight"),
            std::string::npos);
  EXPECT_NO_THROW(config_for_system({{"samples", 5}}, Quadrotor()));
}

// jump_scaling observed in the steps themselves, not in the settings fields: every step of the
// world (run_episode) and of every sample (one iteration through the engine) is Eq. (2)'s Euler
// step with the configured scaling of the mark (√Δt, 1 or Δt), recomputed here from the step's
// own draws by euler_maruyama_jump_step. A settings layer that fixed either scaling at
// algorithm1 (tests/mutation cfg-true-scaling-fixed, cfg-sampler-scaling-fixed) fails here too.
TEST(SettingsLayer, JumpScalingReachesTheStepsOfTheWorldAndOfEverySample) {
  const CartPole cp;
  const std::pair<const char*, JumpScaling> scalings[] = {
      {"algorithm1", JumpScaling::algorithm1}, {"sde", JumpScaling::sde}, {"dt", JumpScaling::dt}};
  for (const auto& [name, scaling] : scalings) {
    SCOPED_TRACE(name);
    Config c = default_config("cartpole");
    c.samples = 16;
    c.horizon = 10;
    c.steps = 15;
    c.nu = 10.0;  // ν Δt = 0.2: jumps in the world and in the samples
    c.sigma_j = {{2.0}, {}};
    c.jump_scaling = name;
    c.seed = 31;
    const MpcSettings s = make_mpc_settings(c, cp, 1);
    // Another scaling of the same draws (the step differs from this one wherever a jump fires).
    const JumpScaling other = scaling == JumpScaling::sde ? JumpScaling::algorithm1 : JumpScaling::sde;

    // The world: x_{t+1} from x_t, the executed u_t and the world's draws of step t.
    const EpisodeResult e = reference::run_episode(cp, s);
    int world_jumps = 0;
    for (Eigen::Index t = 0; t < e.controls.cols(); ++t) {
      const StepNoise drawn{e.true_diffusion.col(t), e.true_jumps[static_cast<std::size_t>(t)] != 0, e.true_marks.col(t)};
      const Vector want = reference::euler_maruyama_jump_step(cp, e.states.col(t), e.controls.col(t), drawn, c.dt, scaling);
      EXPECT_TRUE(same_bits(Matrix(e.states.col(t + 1)), Matrix(want))) << "world step " << t;
      if (drawn.jump) {
        ++world_jumps;
        EXPECT_FALSE(same_bits(Matrix(e.states.col(t + 1)),
                               Matrix(reference::euler_maruyama_jump_step(cp, e.states.col(t), e.controls.col(t), drawn, c.dt, other))));
      }
    }
    EXPECT_GT(world_jumps, 0);

    // The samples of one iteration of the new controller: x_{j+1} from x_j, the nominal u_j and
    // the sampler's draws of (iteration, sample, j).
    c.controller = "new";
    const MpcSettings n = make_mpc_settings(c, cp, 1);
    const std::uint64_t iteration = 4;
    const UpdateOutcome u = one_update(c, n, cp, find_implementation("reference"), nullptr, iteration);
    const reference::Sampler sampler = controller_sampler(n, cp);
    int sample_jumps = 0;
    for (std::size_t k = 0; k < u.result.samples.size(); ++k)
      for (int j = 0; j < c.horizon; ++j) {
        const Matrix& states = u.result.samples[k].states;
        const StepNoise drawn = reference::draw_step_noise(sampler.noise, iteration, k, static_cast<std::uint64_t>(j));
        const Vector want = reference::euler_maruyama_jump_step(cp, states.col(j), u.controls_before.col(j), drawn, c.dt, scaling);
        ASSERT_TRUE(same_bits(Matrix(states.col(j + 1)), Matrix(want))) << "sample " << k << " step " << j;
        sample_jumps += drawn.jump;
      }
    EXPECT_GT(sample_jumps, 0);
  }
}
