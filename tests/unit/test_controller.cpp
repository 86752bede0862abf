// engine::Controller (issue 20): command(x) in a loop of one's own gives run_episode's controls
// bit for bit when fed the episode's true states, for every implementation, both update laws
// and both samplers; bad input is refused naming the field and leaves the controller usable.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/engine/controller.hpp"
#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump_test/every_implementation.hpp"

using namespace mppi_jump;
using mppi_jump::test::EveryImplementation;

namespace {

engine::Config small(const char* system, const char* controller, const char* law) {
  engine::Config c = engine::default_config(system);
  c.controller = controller;
  c.law = law;
  c.samples = 40;
  c.horizon = 15;
  c.steps = 12;
  c.nu = 3.0;  // jumps in most episodes of 12 steps
  return c;
}

// The controller, fed the episode's own states, commands its controls; its diagnostics are the
// episode's ESS, iteration by iteration.
void expect_replays(const System& system, const engine::Config& c, const engine::Implementation& implementation,
                    std::uint64_t trial) {
  const MpcSettings s = engine::make_mpc_settings(c, system, trial);
  const EpisodeResult e = implementation.run_episode(system, s, {}, nullptr, {});
  ASSERT_FALSE(e.aborted);
  engine::Controller controller(system, s, implementation);
  for (Eigen::Index t = 0; t < e.controls.cols(); ++t) {
    const Vector u = controller.command(e.states.col(t));
    ASSERT_EQ(u, e.controls.col(t)) << c.controller << "/" << c.law << " step " << t;
    EXPECT_EQ(controller.last_diagnostics().effective_sample_size,
              e.effective_sample_sizes[static_cast<std::size_t>((t + 1) * c.iterations - 1)]);
  }
  EXPECT_EQ(controller.steps(), e.controls.cols());
  EXPECT_EQ(controller.nonfinite_samples(), e.nonfinite_samples);
}

}  // namespace

TEST_P(EveryImplementation, Controller_CommandsRunEpisodesControlsBitForBit) {
  const CartPole cartpole;
  for (const char* controller : {"new", "old"})
    for (const char* law : {"is", "sg"}) expect_replays(cartpole, small("cartpole", controller, law), implementation(), 2);
}

TEST_P(EveryImplementation, Controller_ReplaysTheQuadrotorWithSeveralIterationsPerStep) {
  const Quadrotor quadrotor;
  engine::Config c = small("quadrotor", "new", "is");
  c.iterations = 3;
  c.steps = 6;
  expect_replays(quadrotor, c, implementation(), 1);
}

TEST_P(EveryImplementation, Controller_ResetStartsOverAndSetControlsWarmStarts) {
  const CartPole system;
  const MpcSettings s = engine::make_mpc_settings(small("cartpole", "new", "is"), system);
  engine::Controller controller(system, s, implementation());
  const Vector x = Vector::Zero(4);
  const Vector first = controller.command(x);
  const ControlSequence after_first = controller.controls();
  controller.command(x);
  controller.reset();
  EXPECT_EQ(controller.steps(), 0);
  EXPECT_EQ(controller.command(x), first);  // the same key, the same sequence: the same u₀
  EXPECT_EQ(controller.controls(), after_first);
  // A warm start of one's own is what the next command starts from: setting the sequence the
  // controller holds changes nothing.
  engine::Controller other(system, s, implementation());
  other.command(x);
  other.set_controls(controller.controls());
  EXPECT_EQ(other.command(x), controller.command(x));
}

TEST_P(EveryImplementation, Controller_RefusesBadInputNamingItAndStaysUsable) {
  const CartPole system;
  const MpcSettings s = engine::make_mpc_settings(small("cartpole", "old", "is"), system);
  engine::Controller controller(system, s, implementation());
  engine::Controller fresh(system, s, implementation());
  auto refuses = [](auto&& call, const std::string& field) {
    try {
      call();
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const InvalidSetting& e) {
      EXPECT_EQ(std::string(e.what()).rfind("invalid " + field + ":", 0), 0u) << e.what();
    }
  };
  refuses([&] { controller.command(Vector::Zero(3)); }, "x");
  Vector nan_state = Vector::Zero(4);
  nan_state[2] = std::numeric_limits<double>::quiet_NaN();
  refuses([&] { controller.command(nan_state); }, "x");
  refuses([&] { controller.set_controls(ControlSequence::Zero(1, 3)); }, "controls");
  ControlSequence inf_controls = ControlSequence::Zero(1, s.sampler.horizon);
  inf_controls(0, 2) = std::numeric_limits<double>::infinity();
  refuses([&] { controller.set_controls(inf_controls); }, "controls");
  EXPECT_EQ(controller.steps(), 0);
  EXPECT_EQ(controller.command(Vector::Zero(4)), fresh.command(Vector::Zero(4)));
  // Settings are checked as run_episode checks them.
  MpcSettings bad = s;
  bad.sampler.samples = 0;
  refuses([&] { engine::Controller(system, bad, implementation()); }, "samples");
}

MPPI_JUMP_FOR_EVERY_IMPLEMENTATION();
