#include "mppi_jump/optimized/mpc.hpp"

#include <omp.h>

#include <exception>

namespace mppi_jump::optimized {

std::vector<SampleRollout> sample_rollouts(const System& system, const reference::Sampler& sampler,
                                           const Vector& x0, const ControlSequence& controls,
                                           std::uint64_t iteration) {
  // Parallel over samples: each slot is written by one thread; static scheduling keeps the
  // work split deterministic (the results do not depend on it anyway: keys fix the noise).
  const int M = sampler.settings.samples;
  std::vector<SampleRollout> rollouts(static_cast<std::size_t>(M));
  std::exception_ptr failure;
#pragma omp parallel for schedule(static)
  for (int m = 0; m < M; ++m) {
    try {
      rollouts[static_cast<std::size_t>(m)] =
          reference::sample_rollout(system, sampler, x0, controls, iteration, static_cast<std::uint64_t>(m));
    } catch (...) {
#pragma omp critical
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);  // exceptions must not cross the parallel region
  return rollouts;
}

IterationResult optimize_control_sequence(const System& system, const reference::Sampler& sampler,
                                          UpdateLaw law, double step_size, const Vector& x,
                                          const ControlSequence& controls, std::uint64_t k) {
  // The update is O(M N m), negligible next to the rollouts: the reference's, serially.
  return reference::update_from_rollouts(system, sampler, law, step_size, controls,
                                         optimized::sample_rollouts(system, sampler, x, controls, k));
}

EpisodeResult run_episode(const System& system, const MpcSettings& settings,
                          const ProgressCallback& progress, const EpisodeCheckpoint* resume,
                          const CheckpointCallback& checkpoint) {
  return reference::run_episode_with(optimized::optimize_control_sequence, system, settings, progress, resume,
                                     checkpoint);
}

int threads() { return omp_get_max_threads(); }

}  // namespace mppi_jump::optimized
