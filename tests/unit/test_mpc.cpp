// Rollouts, the warm start and the closed loop of Algorithm 1. The tests of the episode and the
// update laws (EveryImplementation) run over every registered implementation.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <numbers>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/dynamics.hpp"
#include "mppi_jump/linear.hpp"
#include "mppi_jump/mpc.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump_test/every_implementation.hpp"
#include "mppi_jump_test/plain_algorithm1.hpp"

using namespace mppi_jump;
using namespace mppi_jump::reference;
using mppi_jump::test::EveryImplementation;
using mppi_jump::test::PlainEpisode;
using mppi_jump::test::plain_algorithm1;

namespace {

SamplerSettings cartpole_sampler(int samples = 16, int horizon = 10) {
  SamplerSettings s;
  s.samples = samples;
  s.horizon = horizon;
  s.dt = 0.02;
  s.lambda = 2.0;
  s.exploration = 2.0;
  s.sigma_d = Matrix::Constant(1, 1, 0.5);
  s.jump_rate = 5.0;
  s.sigma_j = Matrix::Constant(1, 1, 2.0);
  s.seed = 3;
  return s;
}

MpcSettings cartpole_mpc(int steps) {
  MpcSettings s;
  s.sampler = cartpole_sampler(32, 20);
  s.steps = steps;
  s.true_noise.sigma_d = Matrix::Constant(1, 1, 0.5);
  s.true_noise.jump_rate = 5.0;
  s.true_noise.sigma_j = Matrix::Constant(1, 1, 2.0);
  s.true_noise.seed = 11;
  return s;
}

}  // namespace

TEST(WarmStart, ShiftLosesAndInventsNothing) {
  const ControlSequence U = (Matrix(2, 4) << 1, 2, 3, 4, 5, 6, 7, 8).finished();
  const Vector u_init = (Vector(2) << -1, -2).finished();
  const ControlSequence shifted = shift_control_sequence(U, u_init);
  EXPECT_EQ(shifted.leftCols(3), U.rightCols(3));
  EXPECT_EQ(shifted.col(3), u_init);
  const ControlSequence one = Matrix::Constant(1, 1, 9.0);
  EXPECT_EQ(shift_control_sequence(one, Vector::Constant(1, 0.0))(0, 0), 0.0);
}

TEST(ClampControls, ToTheLimits) {
  const ControlSequence U = (Matrix(1, 3) << -9, 0.5, 7).finished();
  const ControlSequence c = clamp_controls(U, Vector::Constant(1, -5), Vector::Constant(1, 5));
  EXPECT_EQ(c, (Matrix(1, 3) << -5, 0.5, 5).finished());
}

TEST(SampleRollout, RecomputedByHandFromItsNoise) {
  const CartPole cp;
  const Sampler sampler = make_sampler(cp, cartpole_sampler());
  const Vector x0 = (Vector(4) << 0.1, 0.0, 0.3, -0.2).finished();
  const ControlSequence U = Matrix::Constant(1, 10, 1.5);
  const SampleRollout r = sample_rollout(cp, sampler, x0, U, 4, 7);
  // Replay: same keys, same noise, same states, and S, S̃ of Eq. 34–35 summed by hand.
  Vector x = x0;
  double S = 0, S_tilde = 0;
  const double dt = 0.02, lambda = 2.0, c = 2.0, sd_inv = 1.0 / 0.5;
  for (int i = 0; i < 10; ++i) {
    const StepNoise n = draw_step_noise(sampler.noise, 4, 7, i);
    const double eta = n.diffusion[0] + (n.jump ? n.mark[0] : 0.0);
    EXPECT_DOUBLE_EQ(r.noise(0, i), eta);
    EXPECT_EQ(bool(r.jumps[i]), n.jump);
    EXPECT_NEAR(r.perturbation(0, i), eta / std::sqrt(dt), 1e-12);
    const double q = cp.state_cost(x), u = 1.5;
    S += q * dt;
    S_tilde += (q + 0.5 * lambda * sd_inv * u * u + lambda * u * sd_inv * eta / std::sqrt(dt) +
                0.5 * lambda * (1 - 1 / c) * sd_inv * eta * eta / dt) * dt;
    x = euler_maruyama_jump_step(cp, x, Vector::Constant(1, u), n, dt, JumpScaling::algorithm1);
    EXPECT_NEAR((r.states.col(i + 1) - x).norm(), 0, 1e-12);
  }
  EXPECT_NEAR(r.state_cost, S, 1e-9);
  EXPECT_NEAR(r.importance_cost, S_tilde, 1e-9 * std::abs(S_tilde));
}

TEST(SampleRollout, OldControllerSamplesNoJumpsButTheSameGaussians) {
  const CartPole cp;
  SamplerSettings s = cartpole_sampler(8, 50);
  const Sampler with = make_sampler(cp, s);
  s.sample_jumps = false;
  const Sampler without = make_sampler(cp, s);
  int jumps = 0;
  for (int m = 0; m < 8; ++m) {
    const SampleRollout a = sample_rollout(cp, with, Vector::Zero(4), Matrix::Zero(1, 50), 0, m);
    const SampleRollout b = sample_rollout(cp, without, Vector::Zero(4), Matrix::Zero(1, 50), 0, m);
    for (int i = 0; i < 50; ++i) {
      jumps += a.jumps[i];
      EXPECT_FALSE(b.jumps[i]);
      if (!a.jumps[i]) EXPECT_EQ(a.noise(0, i), b.noise(0, i));
    }
  }
  EXPECT_GT(jumps, 0);  // ν Δt = 0.1 over 400 steps
}

TEST(Sampler, RejectsBadSettingsNamingTheField) {
  const CartPole cp;
  auto field_of = [&](SamplerSettings s) {
    try {
      make_sampler(cp, s);
    } catch (const InvalidSetting& e) {
      return e.field();
    }
    return std::string("none");
  };
  SamplerSettings s = cartpole_sampler();
  EXPECT_EQ(field_of(s), "none");
  s.samples = 0;
  EXPECT_EQ(field_of(s), "samples");
  s = cartpole_sampler();
  s.lambda = -1;
  EXPECT_EQ(field_of(s), "lambda");
  s = cartpole_sampler();
  s.dt = std::nan("");
  EXPECT_EQ(field_of(s), "dt");
  s = cartpole_sampler();
  s.jump_rate = 50.0;  // ν Δt = 1
  EXPECT_EQ(field_of(s), "nu");
  s = cartpole_sampler();
  s.sigma_d = Matrix::Identity(2, 2);
  EXPECT_EQ(field_of(s), "sigma_d");
  s = cartpole_sampler();
  s.sigma_j = Matrix::Constant(1, 1, -1.0);
  EXPECT_EQ(field_of(s), "sigma_j");
  s = cartpole_sampler();
  s.exploration = 0;
  EXPECT_EQ(field_of(s), "exploration");
}

TEST_P(EveryImplementation, RunEpisode_ReproducibleFromItsSeeds) {
  const CartPole cp;
  const MpcSettings s = cartpole_mpc(15);
  const EpisodeResult a = run_episode(cp, s), b = run_episode(cp, s);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.controls, b.controls);
  EXPECT_EQ(a.states.cols(), 16);
  EXPECT_LE(a.controls.cwiseAbs().maxCoeff(), 5.0);  // the force limit
  // The executed trajectory is the true system driven by its own recorded noise.
  const NoiseSource world = true_noise_source(cp, s.true_noise, 0.02);
  for (int t = 0; t < 15; ++t) {
    const StepNoise n = draw_step_noise(world, 0, 0, t);
    EXPECT_EQ(a.true_diffusion.col(t), n.diffusion);
    const Vector next = euler_maruyama_jump_step(cp, a.states.col(t), a.controls.col(t), n, 0.02,
                                                 JumpScaling::algorithm1);
    EXPECT_EQ(a.states.col(t + 1), next);
  }
  MpcSettings other = s;
  other.true_noise.trial = 1;
  EXPECT_NE(run_episode(cp, other).states, a.states);
}

TEST_P(EveryImplementation, RunEpisode_FirstControlMovesTowardsTheSwingUp) {
  // From rest hanging down, any force is as good as its mirror image, but the update must
  // produce finite controls within limits and a cost that the weights were computed from.
  const CartPole cp;
  MpcSettings s = cartpole_mpc(3);
  s.law = UpdateLaw::stochastic_gradient;
  s.step_size = {0.5, 1.0, 1.0};
  const EpisodeResult e = run_episode(cp, s);
  EXPECT_FALSE(e.aborted);
  EXPECT_TRUE(e.controls.allFinite());
  EXPECT_EQ(e.nonfinite_samples, 0);
  EXPECT_GT(e.min_effective_sample_size, 1.0);
}

TEST_P(EveryImplementation, RunEpisode_ValidatesInitialStateAndControls) {
  const CartPole cp;
  MpcSettings s = cartpole_mpc(2);
  s.initial_state = Vector::Zero(3);
  EXPECT_THROW(run_episode(cp, s), InvalidSetting);
  s = cartpole_mpc(2);
  s.initial_controls = Matrix::Zero(1, 5);
  EXPECT_THROW(run_episode(cp, s), InvalidSetting);
  s = cartpole_mpc(0);
  EXPECT_THROW(run_episode(cp, s), InvalidSetting);
}

TEST_P(EveryImplementation, UpdateLaws_ReduceToEachOtherWhenImportanceTermsVanish) {
  // Section IV after Eq. (49): B = H = G, α = 1, u = 0, c = 1 ⇒ S̃ = S and Eq. 36 = Eq. 49.
  const CartPole cp;
  SamplerSettings s = cartpole_sampler(64, 30);
  s.exploration = 1.0;
  const Sampler sampler = make_sampler(cp, s);
  const Vector x = (Vector(4) << 0.0, 0.1, 0.5, 0.0).finished();
  const ControlSequence zero = Matrix::Zero(1, 30);
  const IterationResult is = optimize_control_sequence(cp, sampler, UpdateLaw::importance_sampling, 1.0, x, zero, 2);
  const IterationResult sg = optimize_control_sequence(cp, sampler, UpdateLaw::stochastic_gradient, 1.0, x, zero, 2);
  for (const SampleRollout& r : is.samples) EXPECT_NEAR(r.importance_cost, r.state_cost, 1e-9 * r.state_cost);
  EXPECT_LT((is.controls - sg.controls).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(is.controls.cwiseAbs().maxCoeff(), 0.0);  // and the update did something
  // With u ≠ 0 the importance terms are back and the laws differ.
  const ControlSequence u = Matrix::Constant(1, 30, 2.0);
  const IterationResult is_u = optimize_control_sequence(cp, sampler, UpdateLaw::importance_sampling, 1.0, x, u, 2);
  const IterationResult sg_u = optimize_control_sequence(cp, sampler, UpdateLaw::stochastic_gradient, 1.0, x, u, 2);
  EXPECT_GT((is_u.controls - sg_u.controls).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(SampleRollout, BrownianImportanceNoiseLeavesTheJumpsOutOfTheLikelihood) {
  // Errata E13: same states (the dynamics still jump), but q̃ and δu use ε alone.
  const CartPole cp;
  SamplerSettings s = cartpole_sampler(4, 60);
  const Sampler combined = make_sampler(cp, s);
  s.importance_noise = ImportanceNoise::brownian;
  const Sampler brownian = make_sampler(cp, s);
  const ControlSequence U = Matrix::Constant(1, 60, 1.0);
  int jumps = 0;
  for (int m = 0; m < 4; ++m) {
    const SampleRollout a = sample_rollout(cp, combined, Vector::Zero(4), U, 1, m);
    const SampleRollout b = sample_rollout(cp, brownian, Vector::Zero(4), U, 1, m);
    EXPECT_EQ(a.states, b.states);
    EXPECT_EQ(a.state_cost, b.state_cost);
    for (int i = 0; i < 60; ++i) {
      const StepNoise n = draw_step_noise(combined.noise, 1, m, i);
      EXPECT_EQ(b.noise(0, i), n.diffusion[0]);
      EXPECT_NEAR(b.perturbation(0, i), n.diffusion[0] / std::sqrt(0.02), 1e-12);
      jumps += n.jump;
    }
    if (a.jumps != std::vector<char>(60, 0)) EXPECT_NE(a.importance_cost, b.importance_cost);
  }
  EXPECT_GT(jumps, 0);
}

TEST_P(EveryImplementation, RunEpisode_ResumedFromACheckpointIsBitIdentical) {
  const CartPole cp;
  const MpcSettings s = cartpole_mpc(12);
  std::vector<EpisodeCheckpoint> checkpoints;
  const EpisodeResult whole = run_episode(cp, s, {}, nullptr,
                                          [&](const EpisodeCheckpoint& c) { checkpoints.push_back(c); });
  ASSERT_EQ(checkpoints.size(), 12u);
  EXPECT_EQ(checkpoints[4].next_step, 5);
  for (int from : {0, 5, 11, 12}) {
    const EpisodeCheckpoint start = from == 0 ? EpisodeCheckpoint{} : checkpoints[from - 1];
    const EpisodeResult resumed = run_episode(cp, s, {}, from == 0 ? nullptr : &start);
    EXPECT_EQ(resumed.states, whole.states) << from;
    EXPECT_EQ(resumed.controls, whole.controls) << from;
    EXPECT_EQ(resumed.true_diffusion, whole.true_diffusion) << from;
    EXPECT_EQ(resumed.running_cost, whole.running_cost) << from;
    EXPECT_EQ(resumed.min_effective_sample_size, whole.min_effective_sample_size) << from;
  }
  EpisodeCheckpoint wrong = checkpoints[3];
  wrong.controls = Matrix::Zero(1, 7);  // another horizon
  EXPECT_THROW(run_episode(cp, s, {}, &wrong), InvalidSetting);
}

TEST_P(EveryImplementation, SampleRollout_DivergedRolloutsAreReportedNotAveraged) {
  // x' = 1e200 x overflows to inf within two steps: NaN costs, weight 0, and when every sample
  // diverges the iteration fails loudly.
  LinearSystemMatrices m;
  m.A = Matrix::Identity(2, 2) * 1e200;
  m.G = m.B = m.H = Matrix::Identity(2, 2);
  m.Q = m.Q_final = Matrix::Identity(2, 2);
  m.x0 = Vector::Ones(2);
  const LinearSystem system(m);
  SamplerSettings s;
  s.samples = 4;
  s.horizon = 6;
  s.dt = 0.1;
  s.sigma_d = Matrix::Identity(2, 2);
  s.sigma_j = Matrix::Identity(2, 2);
  const Sampler sampler = make_sampler(system, s);
  const SampleRollout r = sample_rollout(system, sampler, m.x0, Matrix::Zero(2, 6), 0, 0);
  EXPECT_TRUE(std::isnan(r.state_cost));
  EXPECT_TRUE(std::isnan(r.importance_cost));
  EXPECT_TRUE(std::isnan(r.states(0, 6)));
  try {
    optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0, m.x0, Matrix::Zero(2, 6), 0);
    ADD_FAILURE() << "expected a NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("no sampled cost is finite"), std::string::npos) << e.what();
  }
}

// Errata E17: the stochastic-gradient law weighs by J = S (no control cost), the
// information-theoretic law by S̃; recomputed here from the samples, not through law_cost.
TEST_P(EveryImplementation, UpdateLaws_SgWeighsByTheStateCostAndIsByTheImportanceCost) {
  const CartPole cp;
  const Sampler sampler = make_sampler(cp, cartpole_sampler(40, 12));
  const Vector x = (Vector(4) << 0.0, 0.1, 0.5, 0.0).finished();
  const ControlSequence u = Matrix::Constant(1, 12, 1.5);
  for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient}) {
    const IterationResult r = optimize_control_sequence(cp, sampler, law, 0.7, x, u, 3);
    Vector S(40), S_tilde(40);
    for (int m = 0; m < 40; ++m) {
      S[m] = r.samples[static_cast<std::size_t>(m)].state_cost;
      S_tilde[m] = r.samples[static_cast<std::size_t>(m)].importance_cost;
    }
    const Vector expected = importance_weights(law == UpdateLaw::stochastic_gradient ? S : S_tilde, 2.0).weights;
    const Vector other = importance_weights(law == UpdateLaw::stochastic_gradient ? S_tilde : S, 2.0).weights;
    EXPECT_EQ(r.weights.weights, expected);
    EXPECT_GT((r.weights.weights - other).cwiseAbs().maxCoeff(), 1e-6);  // the two really differ here
  }
}

// Errata E17: αᵏ is indexed by the global iteration k = t·iterations + it of the episode (it
// does not restart at each control step); observed from outside through run_episode_with.
TEST_P(EveryImplementation, RunEpisode_StepSizeFollowsTheScheduleOverTheGlobalIteration) {
  const CartPole cp;
  MpcSettings s = cartpole_mpc(4);
  s.law = UpdateLaw::stochastic_gradient;
  s.iterations_per_step = 3;
  s.step_size = {0.9, 0.8, 2.0};
  std::vector<std::pair<std::uint64_t, double>> calls;
  const IterationFunction recording = [&](const System& system, const Sampler& sampler, UpdateLaw law, double step,
                                          const Vector& x, const ControlSequence& U, std::uint64_t k) {
    calls.emplace_back(k, step);
    return optimize_control_sequence(system, sampler, law, step, x, U, k);
  };
  run_episode_with(recording, cp, s, {}, nullptr, {});
  ASSERT_EQ(calls.size(), 12u);
  for (std::size_t i = 0; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].first, i);  // k = t·3 + it, in order
    EXPECT_DOUBLE_EQ(calls[i].second, 0.9 / std::pow(1.0 + static_cast<double>(i) / 2.0, 0.8));
  }
}

// Algorithm 1's wiring, observed from outside: what every iteration receives and what the true
// system does, recomputed here from first principles (not through the loop's own helpers).
TEST_P(EveryImplementation, RunEpisode_EachIterationReceivesWhatAlgorithm1Says) {
  const CartPole cp;
  for (Controller controller : {Controller::jump_aware, Controller::gaussian_only}) {
    MpcSettings s = cartpole_mpc(5);
    s.controller = controller;
    s.iterations_per_step = 2;
    s.sampler.exploration = 2.5;                         // the sampler's c, never the world's
    s.true_noise.sigma_d = Matrix::Constant(1, 1, 0.3);  // ≠ the sampler's Σ_D: which one is used shows
    s.true_noise.jump_rate = 12.0;
    s.true_noise.trial = 4;
    struct Call {
      std::uint64_t k;
      Vector x;
      ControlSequence U, result;
      double jump_probability, diffusion_scale;
    };
    std::vector<Call> calls;
    const IterationFunction recording = [&](const System& system, const Sampler& sampler, UpdateLaw law, double step,
                                            const Vector& x, const ControlSequence& U, std::uint64_t k) {
      IterationResult r = optimize_control_sequence(system, sampler, law, step, x, U, k);
      calls.push_back({k, x, U, r.controls, sampler.noise.jump_probability, sampler.noise.diffusion_cholesky(0, 0)});
      return r;
    };
    const EpisodeResult e = run_episode_with(recording, cp, s, {}, nullptr, {});
    ASSERT_EQ(calls.size(), 10u);
    const double dt = s.sampler.dt;
    for (std::size_t i = 0; i < calls.size(); ++i) {
      const int t = static_cast<int>(i) / 2, it = static_cast<int>(i) % 2;
      SCOPED_TRACE("step " + std::to_string(t) + ", iteration " + std::to_string(it));
      EXPECT_EQ(calls[i].k, i);  // k = t·I + it: distinct across steps and iterations
      // The old controller never samples a jump; the new one at ν Δt; both with L = √(c Σ_D).
      EXPECT_EQ(calls[i].jump_probability, controller == Controller::jump_aware ? 5.0 * dt : 0.0);
      EXPECT_DOUBLE_EQ(calls[i].diffusion_scale, std::sqrt(2.5 * 0.5));
      // The state is the true system's at step t.
      EXPECT_EQ(calls[i].x, Vector(e.states.col(t)));
      if (it == 1) {
        EXPECT_EQ(calls[i].U, calls[i - 1].result);  // the second iteration refines the first
      } else if (t > 0) {
        // The warm start: the previous step's result shifted by one, u_init (0) appended.
        const ControlSequence& previous = calls[i - 1].result;
        const Eigen::Index N = previous.cols();
        EXPECT_EQ(calls[i].U.leftCols(N - 1), previous.rightCols(N - 1));
        EXPECT_EQ(calls[i].U(0, N - 1), 0.0);
        EXPECT_EQ(e.controls(0, t - 1), previous(0, 0));  // u₀ of the final sequence was executed
      } else {
        EXPECT_TRUE(calls[i].U.isZero(0.0));  // u_init repeated
      }
    }
    // The true system's noise: its own purposes, key (seed, trial, 0, t), L = √Σ_D of the world
    // (0.3, not c·0.5), jumps at the world's ν Δt = 0.24 (the loop sees some in 5 steps).
    for (int t = 0; t < 5; ++t) {
      const NoiseKey key{s.true_noise.seed, Purpose::true_diffusion, s.true_noise.trial, 0, static_cast<std::uint64_t>(t)};
      EXPECT_DOUBLE_EQ(e.true_diffusion(0, t), std::sqrt(0.3) * standard_normals(key, 1)[0]);
      const NoiseKey timer{s.true_noise.seed, Purpose::true_jump_time, s.true_noise.trial, 0, static_cast<std::uint64_t>(t)};
      EXPECT_EQ(e.true_jumps[static_cast<std::size_t>(t)] != 0, uniform01(timer) < 12.0 * dt);
    }
    // The reported cost: Σ (q(x_t) + ½ u_t R u_t) Δt + φ(x_T), R = λ Σ_D⁻¹ (cart pole: K = 1).
    double cost = 0;
    for (int t = 0; t < 5; ++t)
      cost += (cp.state_cost(e.states.col(t)) + 0.5 * e.controls(0, t) * (2.0 / 0.5) * e.controls(0, t)) * dt;
    cost += cp.terminal_cost(e.states.col(5));
    EXPECT_NEAR(e.running_cost, cost, 1e-12 * cost);
  }
}


namespace {
// The episode equals the plain replay: states, controls and ESS bit for bit, the running cost to
// rounding (R = λ𝒢 is formed differently), the reported diagnostics; and the case has jumps.
void expect_the_plain_replay(const EpisodeResult& e, const PlainEpisode& plain) {
  EXPECT_EQ(e.states, plain.states);
  EXPECT_EQ(e.controls, plain.controls);
  EXPECT_EQ(e.effective_sample_sizes, plain.effective_sample_sizes);
  EXPECT_NEAR(e.running_cost, plain.running_cost, 1e-12 * plain.running_cost);
  EXPECT_GT(std::count(e.true_jumps.begin(), e.true_jumps.end(), 1), 0);  // the world's jumps are exercised
  EXPECT_EQ(e.min_effective_sample_size, plain.min_effective_sample_size);
  EXPECT_EQ(e.nonfinite_samples, plain.nonfinite_samples);
}
}  // namespace

// The closed loop against the plain replay (tests/support/.../plain_algorithm1.hpp), bit for bit, for both controllers, both laws,
// one and three iterations per step, both jump scalings and a trial other than 0. It guards the
// same wiring as EachIterationReceivesWhatAlgorithm1Says with a different oracle: that test
// watches the calls, this one recomputes the whole episode.
TEST_P(EveryImplementation, RunEpisode_EqualsAPlainReplayOfAlgorithm1) {
  const CartPole cp;
  int cases = 0;
  for (Controller controller : {Controller::jump_aware, Controller::gaussian_only})
    for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient})
      for (int iterations : {1, 3}) {
        MpcSettings s = cartpole_mpc(6);
        s.controller = controller;
        s.law = law;
        s.iterations_per_step = iterations;
        s.step_size = {0.7, 0.6, 3.0};
        s.sampler.exploration = 1.7;
        s.sampler.jump_scaling = s.true_noise.jump_scaling = iterations == 1 ? JumpScaling::sde : JumpScaling::algorithm1;
        s.true_noise.sigma_d = Matrix::Constant(1, 1, 0.35);
        s.true_noise.sigma_j = Matrix::Constant(1, 1, 3.0);
        s.true_noise.jump_rate = 15.0;  // jumps at 0.3 per step: the episode has some
        s.true_noise.trial = 7;
        SCOPED_TRACE(std::string(controller == Controller::jump_aware ? "new" : "old") +
                     (law == UpdateLaw::importance_sampling ? " is" : " sg") + ", iterations " + std::to_string(iterations));
        const EpisodeResult e = run_episode(cp, s);
        const PlainEpisode plain = plain_algorithm1(cp, s);
        expect_the_plain_replay(e, plain);
        ++cases;
      }
  EXPECT_EQ(cases, 8);
}

// The same replay for the quadrotor: four controls, a diagonal Σ_D with unequal entries (which
// one scales which control shows), the world's jumps with their own Σ_J.
TEST_P(EveryImplementation, RunEpisode_QuadrotorEqualsAPlainReplayOfAlgorithm1) {
  const Quadrotor quad;
  MpcSettings s;
  s.sampler.samples = 24;
  s.sampler.horizon = 8;
  s.sampler.dt = 0.01;
  s.sampler.lambda = 3.0;
  s.sampler.exploration = 1.3;
  s.sampler.sigma_d = Vector::Map(std::array<double, 4>{0.04, 0.02, 0.03, 0.25}.data(), 4).asDiagonal();
  s.sampler.jump_rate = 20.0;
  s.sampler.sigma_j = Matrix::Identity(4, 4) * 5.0;
  s.sampler.seed = 5;
  s.iterations_per_step = 2;
  s.steps = 5;
  s.true_noise.sigma_d = s.sampler.sigma_d;
  s.true_noise.sigma_j = Vector::Map(std::array<double, 4>{9.0, 2.0, 4.0, 6.0}.data(), 4).asDiagonal();
  s.true_noise.jump_rate = 30.0;
  s.true_noise.seed = 17;
  s.true_noise.trial = 2;
  for (Controller controller : {Controller::jump_aware, Controller::gaussian_only}) {
    s.controller = controller;
    const EpisodeResult e = run_episode(quad, s);
    const PlainEpisode plain = plain_algorithm1(quad, s);
    expect_the_plain_replay(e, plain);
  }
}

// The replay once more with a terminal cost φ ≠ 0 (both shipped systems have φ = 0, so a loop
// that dropped φ from the running cost would pass the two tests above), a start away from the
// origin, two controls and jumps in two directions: a linear system with B = G (K = identity).
TEST_P(EveryImplementation, RunEpisode_LinearSystemWithTerminalCostEqualsAPlainReplayOfAlgorithm1) {
  LinearSystemMatrices m;
  m.A = (Matrix(2, 2) << 0.0, 1.0, -2.0, -0.3).finished();
  m.G = (Matrix(2, 2) << 0.2, 0.0, 0.1, 1.0).finished();
  m.B = m.G;
  m.H = (Matrix(2, 2) << 0.5, 0.0, 0.0, 0.8).finished();
  m.Q = Matrix::Identity(2, 2) * 3.0;
  m.Q_final = (Matrix(2, 2) << 40.0, 0.0, 0.0, 25.0).finished();
  m.x0 = (Vector(2) << 1.5, -0.5).finished();
  const LinearSystem system(m);
  MpcSettings s;
  s.sampler.samples = 40;
  s.sampler.horizon = 6;
  s.sampler.dt = 0.05;
  s.sampler.lambda = 1.5;
  s.sampler.exploration = 1.2;
  s.sampler.sigma_d = (Matrix(2, 2) << 0.3, 0.0, 0.0, 0.7).finished();
  s.sampler.jump_rate = 4.0;
  s.sampler.sigma_j = (Matrix(2, 2) << 1.0, 0.0, 0.0, 2.0).finished();
  s.sampler.seed = 8;
  s.law = UpdateLaw::stochastic_gradient;
  s.step_size = {0.8, 0.5, 2.0};
  s.iterations_per_step = 2;
  s.steps = 7;
  s.true_noise.sigma_d = (Matrix(2, 2) << 0.2, 0.0, 0.0, 0.5).finished();
  s.true_noise.sigma_j = (Matrix(2, 2) << 3.0, 0.0, 0.0, 1.5).finished();
  s.true_noise.jump_rate = 6.0;
  s.true_noise.seed = 21;
  s.true_noise.trial = 3;
  const EpisodeResult e = run_episode(system, s);
  const PlainEpisode plain = plain_algorithm1(system, s);
  expect_the_plain_replay(e, plain);
  EXPECT_GT(system.terminal_cost(e.states.col(s.steps)), 1e-3 * e.running_cost);  // φ matters here
}

// Samples that diverge are counted over the episode, not averaged: a linear system whose sampled
// jumps (marks of ~1e150 through H = 1e200) send the state to ±inf and then, through the drift,
// to NaN, while the world does not jump. The new controller's episode counts them; old samples
// no jump.
TEST_P(EveryImplementation, RunEpisode_DivergingSamplesAreCountedOverTheEpisode) {
  LinearSystemMatrices m;
  m.A = (Matrix(1, 1) << -0.5).finished();
  m.G = m.B = Matrix::Identity(1, 1);
  m.H = Matrix::Constant(1, 1, 1e200);
  m.Q = m.Q_final = Matrix::Identity(1, 1);
  m.x0 = Vector::Ones(1);
  const LinearSystem system(m);
  MpcSettings s;
  s.sampler.samples = 30;
  s.sampler.horizon = 5;
  s.sampler.dt = 0.1;
  s.sampler.lambda = 1.0;
  s.sampler.sigma_d = Matrix::Constant(1, 1, 0.2);
  s.sampler.jump_rate = 1.0;  // 0.1 per step: about 12 of 30 samples jump somewhere in 5 steps
  s.sampler.sigma_j = Matrix::Constant(1, 1, 1e300);
  s.sampler.importance_noise = ImportanceNoise::brownian;
  s.steps = 6;
  s.true_noise.sigma_d = Matrix::Constant(1, 1, 0.2);
  s.true_noise.sigma_j = Matrix::Constant(1, 1, 1.0);
  s.true_noise.jump_rate = 0.0;
  for (Controller controller : {Controller::jump_aware, Controller::gaussian_only}) {
    s.controller = controller;
    const EpisodeResult e = run_episode(system, s);
    const PlainEpisode plain = plain_algorithm1(system, s);
    EXPECT_FALSE(e.aborted) << e.abort_reason;
    EXPECT_EQ(e.states, plain.states);
    EXPECT_EQ(e.nonfinite_samples, plain.nonfinite_samples);
    EXPECT_EQ(e.min_effective_sample_size, plain.min_effective_sample_size);
    if (controller == Controller::jump_aware)
      EXPECT_GT(plain.nonfinite_samples, 6);  // the case is exercised: some samples of most iterations
    else
      EXPECT_EQ(plain.nonfinite_samples, 0);
  }
}

namespace {
// A linear system and settings for the loop tests below, whose iteration stand-ins leave U
// alone: the true system's path then depends only on the world's noise.
LinearSystemMatrices small_linear_matrices() {
  LinearSystemMatrices m;
  m.A = (Matrix(2, 2) << 0.0, 1.0, -1.0, -0.2).finished();
  m.G = m.B = Matrix::Identity(2, 2);
  m.H = (Matrix(2, 2) << 1.0, 0.0, 0.5, 2.0).finished();
  m.Q = m.Q_final = Matrix::Identity(2, 2);
  m.x0 = (Vector(2) << 1.0, 0.5).finished();
  return m;
}

LinearSystem small_linear_system() { return LinearSystem(small_linear_matrices()); }

MpcSettings small_linear_settings() {
  MpcSettings s;
  s.sampler.samples = 4;
  s.sampler.horizon = 3;
  s.sampler.dt = 0.04;
  s.sampler.sigma_d = Matrix::Identity(2, 2) * 0.2;
  s.sampler.sigma_j = Matrix::Identity(2, 2);
  s.steps = 20;
  s.iterations_per_step = 2;
  s.true_noise.sigma_d = Matrix::Identity(2, 2) * 0.2;
  s.true_noise.sigma_j = Matrix::Identity(2, 2) * 4.0;
  s.true_noise.jump_rate = 5.0;
  return s;
}

// An iteration that leaves U as it is (ESS 1, nothing non-finite).
IterationResult keep_controls(const System&, const Sampler&, UpdateLaw, double, const Vector&, const ControlSequence& U,
                              std::uint64_t) {
  IterationResult r;
  r.controls = U;
  r.weights.diagnostics.effective_sample_size = 1;
  return r;
}
}  // namespace

// The terminal cost, by a second oracle: an iteration stand-in that leaves U = 0 unchanged makes
// the states independent of the costs, so two episodes that differ only in Q_final have the same
// states, and their running costs differ by exactly φ(x_T) = ½ x_Tᵀ Q_final x_T — added once, at
// the end. With u = 0 the running cost is Σ q(x_t) Δt + φ(x_T), summed here.
TEST_P(EveryImplementation, RunEpisode_RunningCostAddsTheTerminalCostOnce) {
  LinearSystemMatrices m = small_linear_matrices();
  m.Q_final = Matrix::Zero(2, 2);
  const MpcSettings s = small_linear_settings();
  const EpisodeResult without = run_episode_with(keep_controls, LinearSystem(m), s, {}, nullptr, {});
  m.Q_final = (Matrix(2, 2) << 40.0, 0.0, 0.0, 10.0).finished();
  const EpisodeResult with = run_episode_with(keep_controls, LinearSystem(m), s, {}, nullptr, {});
  ASSERT_EQ(with.states, without.states);
  const Vector xT = with.states.col(s.steps);
  const double phi = 0.5 * xT.dot(m.Q_final * xT);
  EXPECT_GT(phi, 1.0);
  EXPECT_NEAR(with.running_cost - without.running_cost, phi, 1e-12 * phi);
  double sum = 0;  // q(x) = ½ xᵀ Q x with Q = I
  for (int t = 0; t < s.steps; ++t) sum += 0.5 * with.states.col(t).squaredNorm() * s.sampler.dt;
  EXPECT_NEAR(with.running_cost, sum + phi, 1e-12 * (sum + phi));
}


// What the episode reports of its iterations, against a stand-in whose diagnostics are known:
// iteration k reports k mod 3 NaN/−inf costs and an ESS of 2 + (7k mod 5). The episode sums
// the first, records the second in order and reports its minimum.
TEST_P(EveryImplementation, RunEpisode_ReportsWhatEachIterationDiagnosed) {
  const LinearSystem system = small_linear_system();
  const MpcSettings s = small_linear_settings();
  const IterationFunction known = [](const System&, const Sampler&, UpdateLaw, double, const Vector&,
                                     const ControlSequence& U, std::uint64_t k) {
    IterationResult r;
    r.controls = U;
    r.weights.diagnostics.nonfinite_costs = static_cast<int>(k % 3);
    r.weights.diagnostics.effective_sample_size = 2.0 + static_cast<double>((7 * k) % 5);
    return r;
  };
  const EpisodeResult e = run_episode_with(known, system, s, {}, nullptr, {});
  long long nonfinite = 0;
  std::vector<double> ess;
  for (std::uint64_t k = 0; k < 40; ++k) nonfinite += k % 3, ess.push_back(2.0 + static_cast<double>((7 * k) % 5));
  EXPECT_EQ(e.nonfinite_samples, nonfinite);
  EXPECT_EQ(e.effective_sample_sizes, ess);
  EXPECT_EQ(e.min_effective_sample_size, 2.0);
}

// The world steps with its own jump scaling (errata E6): with U held at 0, the episodes under
// algorithm1 (marks × √Δt) and sde (marks × 1) share every state up to the first true jump at
// step t, and then x_{t+1} differs by exactly H·mark·(1 − √Δt).
TEST_P(EveryImplementation, RunEpisode_TheWorldStepsWithItsJumpScaling) {
  const LinearSystem system = small_linear_system();
  MpcSettings s = small_linear_settings();
  s.true_noise.jump_scaling = JumpScaling::algorithm1;
  const EpisodeResult a = run_episode_with(keep_controls, system, s, {}, nullptr, {});
  s.true_noise.jump_scaling = JumpScaling::sde;
  const EpisodeResult b = run_episode_with(keep_controls, system, s, {}, nullptr, {});
  ASSERT_EQ(a.true_jumps, b.true_jumps);
  const auto first = std::find(a.true_jumps.begin(), a.true_jumps.end(), 1);
  ASSERT_NE(first, a.true_jumps.end()) << "no true jump in 20 steps at ν Δt = 0.2";
  const int t = static_cast<int>(first - a.true_jumps.begin());
  EXPECT_EQ(a.states.leftCols(t + 1), b.states.leftCols(t + 1));
  const Vector expected = system.matrices().H * a.true_marks.col(t) * (1.0 - std::sqrt(s.sampler.dt));
  EXPECT_TRUE((b.states.col(t + 1) - a.states.col(t + 1)).isApprox(expected, 1e-12))
      << (b.states.col(t + 1) - a.states.col(t + 1)).transpose() << " vs " << expected.transpose();
}

MPPI_JUMP_FOR_EVERY_IMPLEMENTATION();
