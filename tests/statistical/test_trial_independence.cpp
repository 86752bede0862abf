// Every trial of `compare` and `reproduce` faces its own disturbances (issue 9): the true
// system's noise and the sampler's noise of different trials, and of adjacent base seeds, are
// not shared (deterministic) and uncorrelated (statistical, budget below). The settings come
// from the program's own layer (engine/src/settings.cpp, make_mpc_settings), as a user's trials do.
#include <gtest/gtest.h>

#include <cmath>

#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/mpc.hpp"
#include "mppi_jump/rollout.hpp"
#include "mppi_jump_test/statistical_test.hpp"

using namespace mppi_jump;
using namespace mppi_jump::engine;
using namespace mppi_jump::test;

namespace {

constexpr int kSteps = 4000;  // true-system steps per trial; sampler: 40 samples x 100 steps

struct Streams {
  std::vector<double> world, sampler;
  std::vector<char> jumps;
};

// The streams trial `trial` of base seed `seed` sees, through the program's settings layer.
Streams streams_of(std::uint64_t seed, std::uint64_t trial) {
  Config c = default_config("cartpole");
  c.seed = seed;
  c.nu = 25.0;  // ν Δt = 0.5: the jump flags carry the most information
  c.steps = kSteps;
  const auto system = make_system("cartpole");
  const MpcSettings s = make_mpc_settings(c, *system, trial);
  Streams out;
  const NoiseSource world = reference::true_noise_source(*system, s.true_noise, c.dt);
  for (int t = 0; t < kSteps; ++t) {
    const StepNoise n = reference::draw_step_noise(world, s.true_noise.trial, 0, static_cast<std::uint64_t>(t));
    out.world.push_back(n.diffusion[0]);
    out.jumps.push_back(n.jump);
  }
  SamplerSettings ss = s.sampler;
  ss.sample_jumps = true;
  const reference::Sampler sampler = reference::make_sampler(*system, ss);
  for (int m = 0; m < 40; ++m)
    for (int i = 0; i < 100; ++i) out.sampler.push_back(reference::draw_step_noise(sampler.noise, 0, m, i).diffusion[0]);
  return out;
}

// Fisher's z of the sample correlation: atanh(r) √(n − 3) ~ N(0, 1) for independent normals.
double correlation_z(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return std::atanh(sab / std::sqrt(saa * sbb)) * std::sqrt(n - 3);
}

void compare_trials(const std::string& name, const Streams& x, const Streams& y, Checks& checks) {
  checks.require(name + ": true-system streams differ", x.world != y.world);
  checks.require(name + ": sampler streams differ", x.sampler != y.sampler);
  checks.check(name + ": true-system ε uncorrelated", normal_z_test(correlation_z(x.world, y.world), "Fisher z"));
  checks.check(name + ": sampler ε uncorrelated", normal_z_test(correlation_z(x.sampler, y.sampler), "Fisher z"));
  long long both = 0, only_x = 0, only_y = 0, neither = 0;
  for (int t = 0; t < kSteps; ++t) {
    both += x.jumps[t] && y.jumps[t];
    only_x += x.jumps[t] && !y.jumps[t];
    only_y += !x.jumps[t] && y.jumps[t];
    neither += !x.jumps[t] && !y.jumps[t];
  }
  checks.check(name + ": true-system jump times independent", fisher_exact_test(both, only_x, only_y, neither));
}

// Budget: 3 pairs x 3 checks at α = 5e-9 each (budget_entries.inc).
void procedure(std::uint64_t seed, Checks& checks) {
  compare_trials("(s, 0) vs (s, 1)", streams_of(seed, 0), streams_of(seed, 1), checks);
  // The pair the old derivation splitmix64(s + t) made identical in the sampler.
  compare_trials("(s, 2) vs (s + 1, 1)", streams_of(seed, 2), streams_of(seed + 1, 1), checks);
  compare_trials("(s, 3) vs (s + 1, 3)", streams_of(seed, 3), streams_of(seed + 1, 3), checks);
}

TEST(TrialIndependence, TrialsAndAdjacentSeedsShareNoDisturbance) {
  run_statistical_test("TrialIndependence.TrialsAndAdjacentSeedsShareNoDisturbance",
                       StatisticalBudget{kCheckAlpha, 9, 0}, 20261214, procedure);
}

// Power: the same procedure must reject a trial that reuses another's disturbances. Two
// trials of the same (seed, trial) are the extreme; the require checks fail deterministically.
TEST(TrialIndependence, PlantedSharedStreamsAreCaught) {
  Checks checks;
  const Streams a = streams_of(7, 2);
  compare_trials("shared", a, a, checks);
  int failed = 0;
  for (const auto& r : checks.records()) failed += r.result.p_value < kCheckAlpha;
  EXPECT_EQ(failed, 5);  // two requires, two correlations of 1, the jump table
}

}  // namespace
