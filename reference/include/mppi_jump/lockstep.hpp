#pragma once
/// Lockstep rollouts: Algorithm 1's sampling loop with the loops exchanged. The reference
/// (rollout.hpp) runs one sample through all N steps, then the next; here step i is taken by
/// all M samples together, so that f, G (B, H), q are evaluated once per step over a batch of
/// states, and φ once at the end. That is what a system written as array functions over all
/// samples at once needs (a Python system in numpy, as pytorch_mppi's dynamics(x[K, n], u[K, m])):
/// one call per step, not one per sample and step.
///
/// What is the reference's, unchanged: every sample's noise is draw_step_noise(iteration,
/// sample m, step i) from the same counter-based streams, so a lockstep rollout sees exactly
/// the reference's noise; the per-sample terms are the reference's own functions, applied per
/// sample: record_step (η, Eq. 34's sums with q̃ of Eq. 35 — the control cost, the cross term
/// λ uᵀℬη/√Δt, the exploration term — and δu = 𝒢⁻¹ℬη/√Δt), the Euler step of Algorithm 1
/// (euler_maruyama_jump_step on f, G, B, H), importance_metric and noise_channels_of (K = B⁺G,
/// J = B⁺H, errata E1, E5) where the channels depend on x, end_diverged_rollout; the update is
/// reference::update_from_rollouts (Eq. 36 or 49, the limits). On a C++ System (through
/// PerSampleBatches) the results are therefore the reference's bit for bit; on a batched system
/// they are the reference's on the same f, G, B, H, q, φ values.
///
/// Serial: no threads (a batched Python system holds the GIL anyway; a C++ system is faster on
/// optimized/).
#include <cstdint>
#include <vector>

#include "mppi_jump/mpc.hpp"
#include "mppi_jump/rollout.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump {

/// A matrix function of the state over a batch of A states: one matrix shared by every state
/// (a G that does not depend on x), or one per state.
class MatrixBatch {
 public:
  MatrixBatch() = default;
  static MatrixBatch shared(Matrix matrix);
  static MatrixBatch per_state(std::vector<Matrix> matrices);
  /// The matrix of the batch's state a (the shared one for every a).
  const Matrix& operator[](Eigen::Index a) const {
    return shared_ ? matrices_.front() : matrices_[static_cast<std::size_t>(a)];
  }
  bool is_shared() const { return shared_; }
  std::size_t size() const { return matrices_.size(); }

 private:
  std::vector<Matrix> matrices_;
  bool shared_ = false;
};

/// The functions of a System over a batch of A states at once: `states` is n x A, column a one
/// sample's state (sample-major rows of an (A, n) array in numpy's layout). The lockstep
/// rollouts pass the samples still running, in sample order: A = M until a sample's state stops
/// being finite (then that sample ends, as in the reference, and is no longer passed), and
/// φ gets the final state of every sample that took all N steps, finite or not, as the
/// reference does. A System that also derives from BatchedFunctions is evaluated through them;
/// any other System through PerSampleBatches.
class BatchedFunctions {
 public:
  virtual ~BatchedFunctions() = default;
  virtual Matrix drift_batch(const Matrix& states) const = 0;                ///< f(x) per column, n x A
  virtual MatrixBatch control_matrix_batch(const Matrix& states) const = 0;  ///< G(x), n x m each
  /// True when B = H = G (the noise enters through the controls, Section V): then B and H are
  /// not asked for, G is used, and the System's noise channels are K = J = I.
  virtual bool noise_through_controls() const = 0;
  virtual MatrixBatch diffusion_matrix_batch(const Matrix& states) const = 0;  ///< B(x), n x p each
  virtual MatrixBatch jump_matrix_batch(const Matrix& states) const = 0;       ///< H(x), n x q each
  virtual Vector state_cost_batch(const Matrix& states) const = 0;             ///< q(x), A
  virtual Vector terminal_cost_batch(const Matrix& states) const = 0;          ///< φ(x), A
  /// The projection after every Euler step (System::normalize_state), on every column.
  virtual void normalize_state_batch(Matrix& /*states*/) const {}
  /// K = B⁺G, J = B⁺H at x (asked only when the System's noise_channels_constant() is false and
  /// noise_through_controls() is false): by default noise_channels_of(G, B, H), as
  /// System::noise_channels computes them.
  virtual NoiseChannels noise_channels_at(const Vector& x, const Matrix& G, const Matrix& B, const Matrix& H) const;
};

/// The batched functions of any System, one per-sample call per column (the default of the
/// lockstep loop for a System that is not batched: a C++ system then gives the reference's
/// numbers bit for bit, which is how the lockstep loop itself is tested).
class PerSampleBatches final : public BatchedFunctions {
 public:
  explicit PerSampleBatches(const System& system);
  Matrix drift_batch(const Matrix& states) const override;
  MatrixBatch control_matrix_batch(const Matrix& states) const override;
  bool noise_through_controls() const override { return through_controls_; }
  MatrixBatch diffusion_matrix_batch(const Matrix& states) const override;
  MatrixBatch jump_matrix_batch(const Matrix& states) const override;
  Vector state_cost_batch(const Matrix& states) const override;
  Vector terminal_cost_batch(const Matrix& states) const override;
  void normalize_state_batch(Matrix& states) const override;
  /// The System's own noise_channels(x) (it may override the pseudo-inverses).
  NoiseChannels noise_channels_at(const Vector& x, const Matrix& G, const Matrix& B, const Matrix& H) const override;

 private:
  const System& system_;
  bool through_controls_;  // a ControlChannelSystem
};

namespace lockstep {

/// All M rollouts of iteration k, stepped together (see above); the same records as
/// reference::sample_rollouts, in sample order.
std::vector<SampleRollout> sample_rollouts(const System& system, const reference::Sampler& sampler,
                                           const Vector& x0, const ControlSequence& controls,
                                           std::uint64_t iteration);

/// One pass of Algorithm 1's sampling (lockstep) and update (reference::update_from_rollouts).
IterationResult optimize_control_sequence(const System& system, const reference::Sampler& sampler, UpdateLaw law,
                                          double step_size, const Vector& x, const ControlSequence& controls,
                                          std::uint64_t k);

/// Algorithm 1 (reference::run_episode_with) on lockstep iterations.
EpisodeResult run_episode(const System& system, const MpcSettings& settings, const ProgressCallback& progress = {},
                          const EpisodeCheckpoint* resume = nullptr, const CheckpointCallback& checkpoint = {});

}  // namespace lockstep
}  // namespace mppi_jump
