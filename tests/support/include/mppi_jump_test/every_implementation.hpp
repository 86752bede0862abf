#pragma once
// Tests that run over every registered implementation (engine::implementations(): reference and
// optimized), as BLIS tests each kernel behind its one interface: a TEST_P of this fixture calls
// run_episode, optimize_control_sequence and sample_rollouts unqualified and gets the
// implementation of its parameter (the members hide the reference's free functions).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mppi_jump/engine/operations.hpp"

namespace mppi_jump::test {

class EveryImplementation : public ::testing::TestWithParam<const engine::Implementation*> {
 protected:
  const engine::Implementation& implementation() const { return *GetParam(); }
  EpisodeResult run_episode(const System& system, const MpcSettings& settings, const ProgressCallback& progress = {},
                            const EpisodeCheckpoint* resume = nullptr, const CheckpointCallback& checkpoint = {}) const {
    return implementation().run_episode(system, settings, progress, resume, checkpoint);
  }
  IterationResult optimize_control_sequence(const System& system, const reference::Sampler& sampler, UpdateLaw law,
                                            double step_size, const Vector& x, const ControlSequence& controls,
                                            std::uint64_t k) const {
    return implementation().optimize_control_sequence(system, sampler, law, step_size, x, controls, k);
  }
  std::vector<SampleRollout> sample_rollouts(const System& system, const reference::Sampler& sampler, const Vector& x0,
                                             const ControlSequence& controls, std::uint64_t iteration) const {
    return implementation().sample_rollouts(system, sampler, x0, controls, iteration);
  }
};

inline std::vector<const engine::Implementation*> every_implementation() {
  std::vector<const engine::Implementation*> all;
  for (const engine::Implementation& i : engine::implementations()) all.push_back(&i);
  return all;
}

inline std::string implementation_name(const ::testing::TestParamInfo<const engine::Implementation*>& info) {
  return info.param->name;
}

}  // namespace mppi_jump::test

// Instantiates the TEST_Ps of EveryImplementation in this file once per implementation:
// e.g. Implementations/EveryImplementation.RunEpisode_ReproducibleFromItsSeeds/optimized.
#define MPPI_JUMP_FOR_EVERY_IMPLEMENTATION()                                                              \
  INSTANTIATE_TEST_SUITE_P(Implementations, EveryImplementation,                                       \
                           ::testing::ValuesIn(::mppi_jump::test::every_implementation()),             \
                           ::mppi_jump::test::implementation_name)
