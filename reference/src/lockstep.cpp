#include "mppi_jump/lockstep.hpp"

#include <optional>
#include <string>
#include <utility>

#include "mppi_jump/cost.hpp"
#include "mppi_jump/dynamics.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump {

MatrixBatch MatrixBatch::shared(Matrix matrix) {
  MatrixBatch b;
  b.matrices_.push_back(std::move(matrix));
  b.shared_ = true;
  return b;
}

MatrixBatch MatrixBatch::per_state(std::vector<Matrix> matrices) {
  MatrixBatch b;
  b.matrices_ = std::move(matrices);
  return b;
}

NoiseChannels BatchedFunctions::noise_channels_at(const Vector&, const Matrix& G, const Matrix& B,
                                                  const Matrix& H) const {
  return noise_channels_of(G, B, H);
}

PerSampleBatches::PerSampleBatches(const System& system)
    : system_(system), through_controls_(dynamic_cast<const ControlChannelSystem*>(&system) != nullptr) {}

Matrix PerSampleBatches::drift_batch(const Matrix& states) const {
  Matrix f(states.rows(), states.cols());
  for (Eigen::Index a = 0; a < states.cols(); ++a) f.col(a) = system_.drift(states.col(a));
  return f;
}

namespace {
template <class Function>
MatrixBatch each_state(const Matrix& states, Function function) {
  std::vector<Matrix> matrices;
  matrices.reserve(static_cast<std::size_t>(states.cols()));
  for (Eigen::Index a = 0; a < states.cols(); ++a) matrices.push_back(function(Vector(states.col(a))));
  return MatrixBatch::per_state(std::move(matrices));
}
}  // namespace

MatrixBatch PerSampleBatches::control_matrix_batch(const Matrix& states) const {
  return each_state(states, [&](const Vector& x) { return system_.control_matrix(x); });
}
MatrixBatch PerSampleBatches::diffusion_matrix_batch(const Matrix& states) const {
  return each_state(states, [&](const Vector& x) { return system_.diffusion_matrix(x); });
}
MatrixBatch PerSampleBatches::jump_matrix_batch(const Matrix& states) const {
  return each_state(states, [&](const Vector& x) { return system_.jump_matrix(x); });
}
Vector PerSampleBatches::state_cost_batch(const Matrix& states) const {
  Vector q(states.cols());
  for (Eigen::Index a = 0; a < states.cols(); ++a) q[a] = system_.state_cost(states.col(a));
  return q;
}
Vector PerSampleBatches::terminal_cost_batch(const Matrix& states) const {
  Vector phi(states.cols());
  for (Eigen::Index a = 0; a < states.cols(); ++a) phi[a] = system_.terminal_cost(states.col(a));
  return phi;
}
void PerSampleBatches::normalize_state_batch(Matrix& states) const {
  for (Eigen::Index a = 0; a < states.cols(); ++a) {
    Vector x = states.col(a);
    system_.normalize_state(x);
    states.col(a) = x;
  }
}
NoiseChannels PerSampleBatches::noise_channels_at(const Vector& x, const Matrix&, const Matrix&, const Matrix&) const {
  return system_.noise_channels(x);
}

namespace lockstep {
namespace {

std::string dims(Eigen::Index rows, Eigen::Index cols) { return std::to_string(rows) + "x" + std::to_string(cols); }

// A batched system's answers must fit the batch (the Python one checks its callables' arrays
// first, with the callable's name; this guards any other implementation of BatchedFunctions).
void require_fits(const char* what, const Matrix& got, Eigen::Index rows, Eigen::Index cols) {
  if (got.rows() != rows || got.cols() != cols)
    throw InvalidSetting("system", std::string(what) + " must return " + dims(rows, cols) + " (got " +
                                       dims(got.rows(), got.cols()) + ")");
}
void require_fits(const char* what, const Vector& got, Eigen::Index size) {
  if (got.size() != size)
    throw InvalidSetting("system", std::string(what) + " must return " + std::to_string(size) + " numbers (got " +
                                       std::to_string(got.size()) + ")");
}
void require_fits(const char* what, const MatrixBatch& got, Eigen::Index states, Eigen::Index rows, Eigen::Index cols) {
  if (!got.is_shared() && got.size() != static_cast<std::size_t>(states))
    throw InvalidSetting("system", std::string(what) + " must return one matrix or " + std::to_string(states) +
                                       " (got " + std::to_string(got.size()) + ")");
  for (std::size_t a = 0; a < got.size(); ++a) require_fits(what, got[static_cast<Eigen::Index>(a)], rows, cols);
}

}  // namespace

// Algorithm 1's sampling loop, "for i = 0 to N − 1" outside "for m" (see lockstep.hpp)
std::vector<SampleRollout> sample_rollouts(const System& system, const reference::Sampler& sampler,
                                           const Vector& x0, const ControlSequence& controls,
                                           std::uint64_t iteration) {
  const SamplerSettings& s = sampler.settings;
  const int N = s.horizon, M = s.samples;
  const Eigen::Index n = system.state_dim(), m = system.control_dim();
  const Eigen::Index p = system.diffusion_dim(), q = system.jump_dim();
  std::optional<PerSampleBatches> per_sample;
  const BatchedFunctions* batch = dynamic_cast<const BatchedFunctions*>(&system);
  if (!batch) batch = &per_sample.emplace(system);
  const bool through_controls = batch->noise_through_controls();

  std::vector<SampleRollout> rollouts;
  rollouts.reserve(static_cast<std::size_t>(M));
  for (int k = 0; k < M; ++k) rollouts.push_back(reference::start_rollout(system, N, x0));
  // K, J and 𝒢, ℬ at x_0: every sample's first step, and every step when they do not depend on
  // the state (errata E5), as reference::sample_rollout computes them once per sample.
  const bool constant = system.noise_channels_constant();
  const NoiseChannels channels0 = system.noise_channels(x0);
  const reference::ImportanceMetric metric0 = reference::importance_metric(channels0.control, sampler.sigma_d_inverse);

  std::vector<int> running(static_cast<std::size_t>(M));  // column a of X is sample running[a]
  for (int k = 0; k < M; ++k) running[static_cast<std::size_t>(k)] = k;
  Matrix X = x0.replicate(1, M);
  std::vector<StepNoise> noise;
  const Matrix no_matrix;  // H where it is not evaluated (read only when a step jumps)
  for (int i = 0; i < N; ++i) {
    // The reference's check at the top of step i: a sample whose state is not finite ends here,
    // and is not passed to the batch again.
    Eigen::Index kept = 0;
    for (Eigen::Index a = 0; a < X.cols(); ++a) {
      const int sample = running[static_cast<std::size_t>(a)];
      if (!X.col(a).allFinite()) {
        reference::end_diverged_rollout(rollouts[static_cast<std::size_t>(sample)], i);
        continue;
      }
      if (kept != a) X.col(kept) = X.col(a);
      running[static_cast<std::size_t>(kept++)] = sample;
    }
    if (kept == 0) return rollouts;
    running.resize(static_cast<std::size_t>(kept));
    X.conservativeResize(Eigen::NoChange, kept);
    const Eigen::Index A = kept;

    // One evaluation of each function for the whole batch.
    const Matrix F = batch->drift_batch(X);
    require_fits("drift_batch", F, n, A);
    const MatrixBatch G = batch->control_matrix_batch(X);
    require_fits("control_matrix_batch", G, A, n, m);
    noise.resize(static_cast<std::size_t>(A));
    bool any_jump = false;
    for (Eigen::Index a = 0; a < A; ++a) {
      noise[static_cast<std::size_t>(a)] =
          reference::draw_step_noise(sampler.noise, iteration, static_cast<std::uint64_t>(running[static_cast<std::size_t>(a)]),
                                     static_cast<std::uint64_t>(i));
      any_jump = any_jump || noise[static_cast<std::size_t>(a)].jump;
    }
    MatrixBatch B, H;
    const bool need_h = any_jump || (!constant && i > 0);  // for the step, or for J = B⁺H
    if (!through_controls) {
      B = batch->diffusion_matrix_batch(X);
      require_fits("diffusion_matrix_batch", B, A, n, p);
      if (need_h) {
        H = batch->jump_matrix_batch(X);
        require_fits("jump_matrix_batch", H, A, n, q);
      }
    }
    const MatrixBatch& B_of = through_controls ? G : B;
    const MatrixBatch& H_of = through_controls ? G : H;
    const Vector state_cost = batch->state_cost_batch(X);
    require_fits("state_cost_batch", state_cost, A);

    // The per-sample terms, each as the reference computes it.
    const Vector u = controls.col(i);
    Matrix next(n, A);
    for (Eigen::Index a = 0; a < A; ++a) {
      const StepNoise& w = noise[static_cast<std::size_t>(a)];
      SampleRollout& r = rollouts[static_cast<std::size_t>(running[static_cast<std::size_t>(a)])];
      const Matrix& Ha = (through_controls || need_h) ? H_of[a] : no_matrix;
      if (constant || i == 0) {
        reference::record_step(r, sampler, i, u, w, channels0, metric0, state_cost[a]);
      } else {
        const NoiseChannels channels = batch->noise_channels_at(X.col(a), G[a], B_of[a], Ha);
        const reference::ImportanceMetric metric =
            reference::importance_metric(channels.control, sampler.sigma_d_inverse);
        reference::record_step(r, sampler, i, u, w, channels, metric, state_cost[a]);
      }
      next.col(a) = reference::euler_maruyama_jump_step(X.col(a), F.col(a), G[a], B_of[a], Ha, u, w, s.dt,
                                                        s.jump_scaling);
    }
    batch->normalize_state_batch(next);
    for (Eigen::Index a = 0; a < A; ++a)
      rollouts[static_cast<std::size_t>(running[static_cast<std::size_t>(a)])].states.col(i + 1) = next.col(a);
    X = std::move(next);
  }
  // φ(x_N) of every sample that took all N steps, finite or not (as the reference).
  const Vector phi = batch->terminal_cost_batch(X);
  require_fits("terminal_cost_batch", phi, X.cols());
  for (Eigen::Index a = 0; a < X.cols(); ++a)
    reference::add_terminal_cost(rollouts[static_cast<std::size_t>(running[static_cast<std::size_t>(a)])], phi[a]);
  return rollouts;
}

// Algorithm 1: the sampling loop (lockstep) and the update loop (the reference's), once
IterationResult optimize_control_sequence(const System& system, const reference::Sampler& sampler, UpdateLaw law,
                                          double step_size, const Vector& x, const ControlSequence& controls,
                                          std::uint64_t k) {
  return reference::update_from_rollouts(system, sampler, law, step_size, controls,
                                         lockstep::sample_rollouts(system, sampler, x, controls, k));
}

EpisodeResult run_episode(const System& system, const MpcSettings& settings, const ProgressCallback& progress,
                          const EpisodeCheckpoint* resume, const CheckpointCallback& checkpoint) {
  return reference::run_episode_with(lockstep::optimize_control_sequence, system, settings, progress, resume, checkpoint);
}

}  // namespace lockstep
}  // namespace mppi_jump
