#pragma once
/// optimized/: the API of reference/ (same names, same signatures, namespace
/// mppi_jump::optimized) with the M rollouts of every iteration run in parallel (OpenMP).
///
/// What it changes and why: the rollouts of Algorithm 1 are independent given their keys, so
/// they are spread over threads; each rollout is still computed by the reference kernel
/// (reference::sample_rollout) and the weights and the update are summed serially in sample
/// order, so the numbers are bit-identical to reference/ for any thread count (checked by
/// tests/crosscheck/test_reference_vs_optimized.cpp). A faster per-sample kernel must keep
/// that property or state the tolerance it gives up.
#include "mppi_jump/mpc.hpp"

namespace mppi_jump::optimized {

/// As reference::sample_rollouts, the samples in parallel.
std::vector<SampleRollout> sample_rollouts(const System& system, const reference::Sampler& sampler,
                                           const Vector& x0, const ControlSequence& controls,
                                           std::uint64_t iteration);

/// As reference::optimize_control_sequence, with the parallel rollouts.
IterationResult optimize_control_sequence(const System& system, const reference::Sampler& sampler,
                                          UpdateLaw law, double step_size, const Vector& x,
                                          const ControlSequence& controls, std::uint64_t k);

/// As reference::run_episode, with the parallel rollouts.
EpisodeResult run_episode(const System& system, const MpcSettings& settings,
                          const ProgressCallback& progress = {},
                          const EpisodeCheckpoint* resume = nullptr,
                          const CheckpointCallback& checkpoint = {});

/// Threads the rollouts use (OpenMP's current maximum).
int threads();

}  // namespace mppi_jump::optimized
