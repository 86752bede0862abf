#include "mppi_jump/optimized/mpc.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>

#include "mppi_jump/optimized/detail/kernel_api.hpp"
#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/linear.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::optimized {

namespace detail {
const IsaKernels& active_kernels();  // dispatch.cpp
}

namespace {

using detail::BatchedModel;
using detail::KernelOutput;
using detail::KernelProblem;

std::vector<double> column_major(const Matrix& a) { return std::vector<double>(a.data(), a.data() + a.size()); }

// The per-sample reference kernel, samples in parallel: the path of systems without a batched
// kernel. Each slot is written by one thread; the first failure in sample order is rethrown,
// so the message is the reference's.
std::vector<SampleRollout> parallel_reference_rollouts(const System& system, const reference::Sampler& sampler,
                                                       const Vector& x0, const ControlSequence& controls,
                                                       std::uint64_t iteration) {
  const int M = sampler.settings.samples;
  std::vector<SampleRollout> rollouts(static_cast<std::size_t>(M));
  std::vector<std::exception_ptr> failures(static_cast<std::size_t>(M));
#pragma omp parallel for schedule(static)
  for (int m = 0; m < M; ++m) {
    try {
      rollouts[static_cast<std::size_t>(m)] =
          reference::sample_rollout(system, sampler, x0, controls, iteration, static_cast<std::uint64_t>(m));
    } catch (...) {
      failures[static_cast<std::size_t>(m)] = std::current_exception();
    }
  }
  for (const auto& failure : failures)
    if (failure) std::rethrow_exception(failure);  // exceptions must not cross the parallel region
  return rollouts;
}

}  // namespace

bool has_batched_kernel(const System& system) {
  if (dynamic_cast<const CartPole*>(&system) || dynamic_cast<const Quadrotor*>(&system)) return true;
  if (dynamic_cast<const BatchedSystem*>(&system) && dynamic_cast<const ControlChannelSystem*>(&system)) return true;
  if (dynamic_cast<const LinearSystem*>(&system))
    return system.state_dim() <= batched_limits::max_linear_state &&
           system.control_dim() <= batched_limits::max_linear_channels &&
           system.diffusion_dim() <= batched_limits::max_linear_channels &&
           system.jump_dim() <= batched_limits::max_linear_channels;
  return false;
}

struct Optimizer::State {
  const System& system;
  const reference::Sampler& sampler;
  bool batched = false;
  const BatchedSystem* user = nullptr;  // a user's model on its own kernels
  BatchedKernels user_kernels;
  int M = 0, N = 0, m = 0;
  // Constant matrices of the kernel (column-major copies), the problem that points into them.
  std::vector<double> L, L_J, J, noise_metric, map, sigma_d_inverse, mark_precision_difference, linear[6];
  Matrix metric;  // 𝒢, for the control cost ½ λ uᵀ𝒢u of each step
  std::vector<double> control_cost;
  KernelProblem problem;
  // Outputs and the update's buffers, sized once.
  Vector state_cost, importance_cost;
  std::vector<double> perturbation;
  Vector u;                  // m: one nominal control (the reference's copy of controls.col(i))
  Vector metric_u;           // m: 𝒢 u
  ControlSequence mean;      // m x N: Σ_s w_s δu^s
  ControlSequence updated;   // m x N: before the limits
  Vector lower, upper;
  IterationResult result;

  State(const System& s, const reference::Sampler& sm) : system(s), sampler(sm) {}
};

Optimizer::Optimizer(const System& system, const reference::Sampler& sampler)
    : state_(std::make_unique<State>(system, sampler)) {
  State& st = *state_;
  const SamplerSettings& s = sampler.settings;
  st.M = s.samples;
  st.N = s.horizon;
  st.m = static_cast<int>(system.control_dim());
  st.batched = has_batched_kernel(system);
  st.lower = system.control_lower();
  st.upper = system.control_upper();
  st.result.weights.weights.resize(st.M);
  st.result.controls.resize(st.m, st.N);
  if (!st.batched) return;

  // The constant channels, once (the reference recomputes the same values in every rollout).
  const NoiseChannels channels = system.noise_channels(system.default_initial_state());
  const reference::ImportanceMetric metric = reference::importance_metric(channels.control, sampler.sigma_d_inverse);
  st.L = column_major(sampler.noise.diffusion_cholesky);
  st.L_J = column_major(sampler.noise.mark_cholesky);
  st.J = column_major(channels.jump);
  st.noise_metric = column_major(metric.noise_metric);
  st.map = column_major(metric.map);
  st.sigma_d_inverse = column_major(sampler.sigma_d_inverse);
  st.metric = metric.metric;
  st.control_cost.resize(static_cast<std::size_t>(st.N));
  st.state_cost.resize(st.M);
  st.importance_cost.resize(st.M);
  st.perturbation.resize(static_cast<std::size_t>(st.M) * st.m * st.N);
  st.u.resize(st.m);
  st.metric_u.resize(st.m);
  st.mean.resize(st.m, st.N);
  st.updated.resize(st.m, st.N);

  KernelProblem& pr = st.problem;
  pr.n = static_cast<int>(system.state_dim());
  pr.m = st.m;
  pr.p = static_cast<int>(system.diffusion_dim());
  pr.q = static_cast<int>(system.jump_dim());
  pr.horizon = st.N;
  pr.dt = s.dt;
  pr.sqrt_dt = std::sqrt(s.dt);
  pr.lambda = s.lambda;
  pr.cross_coefficient = s.cross_term_coefficient * s.lambda;  // = λ exactly when γ = 1
  pr.exploration_coefficient = 0.5 * s.lambda * (1.0 - 1.0 / s.exploration);  // as in Eq. (35)'s code
  pr.jump_probability = sampler.noise.jump_probability;
  pr.jump_scale = jump_scale(s.jump_scaling, s.dt);
  pr.jump_factor = jump_scale(s.jump_scaling, s.dt) / std::sqrt(s.dt);
  pr.combined_noise = s.importance_noise == ImportanceNoise::combined;
  pr.jump_ratio = sampler.jump_ratio.active;
  pr.jump_ratio_constant = sampler.jump_ratio.log_ratio_constant;
  if (pr.jump_ratio) {
    st.mark_precision_difference = column_major(sampler.jump_ratio.mark_precision_difference);
    pr.mark_precision_difference = st.mark_precision_difference.data();
  }
  pr.seed = sampler.noise.seed;
  pr.diffusion_cholesky = st.L.data();
  pr.mark_cholesky = st.L_J.data();
  pr.jump_channels = st.J.data();
  pr.noise_metric = st.noise_metric.data();
  pr.perturbation_map = st.map.data();
  pr.sigma_d_inverse = st.sigma_d_inverse.data();
  pr.control_cost = st.control_cost.data();

  if (const auto* cp = dynamic_cast<const CartPole*>(&system)) {
    pr.model = BatchedModel::cartpole;
    pr.cartpole = &cp->parameters();  // the system outlives the optimizer
  } else if (const auto* qr = dynamic_cast<const Quadrotor*>(&system)) {
    pr.model = BatchedModel::quadrotor;
    pr.quadrotor = &qr->model_parameters();
  } else if (const auto* user = dynamic_cast<const BatchedSystem*>(&system)) {
    pr.model = BatchedModel::user;
    pr.user_parameters = user->batched_parameters();
    st.user = user;
    st.user_kernels = user->batched_kernels();
  } else {
    const LinearSystemMatrices& lm = dynamic_cast<const LinearSystem&>(system).matrices();
    pr.model = BatchedModel::linear;
    const Matrix* mats[6] = {&lm.A, &lm.G, &lm.B, &lm.H, &lm.Q, &lm.Q_final};
    for (int i = 0; i < 6; ++i) st.linear[i] = column_major(*mats[i]);
    pr.A = st.linear[0].data();
    pr.G = st.linear[1].data();
    pr.B = st.linear[2].data();
    pr.H = st.linear[3].data();
    pr.Q = st.linear[4].data();
    pr.Q_final = st.linear[5].data();
  }
}

Optimizer::~Optimizer() = default;

namespace {
void check_sizes(const Optimizer::State& st, const ControlSequence& controls) {
  if (controls.rows() != st.m || controls.cols() != st.N)
    throw InvalidSetting("controls", "must be " + std::to_string(st.m) + " x horizon (" + std::to_string(st.N) + ")");
}
void run_rollouts(Optimizer::State& st, const Vector& x, const ControlSequence& controls, std::uint64_t k,
                  bool record_samples, const UpdateLaw* law);
void update(Optimizer::State& st, UpdateLaw law, double step_size, const ControlSequence& controls);
}  // namespace

bool Optimizer::batched() const { return state_->batched; }

const IterationResult& Optimizer::iterate(UpdateLaw law, double step_size, const Vector& x,
                                          const ControlSequence& controls, std::uint64_t k,
                                          bool record_samples) {
  State& st = *state_;
  check_sizes(st, controls);
  if (!st.batched) {
    // A system of the user's: the reference's per-sample kernel in parallel, the reference update.
    st.result = reference::update_from_rollouts(st.system, st.sampler, law, step_size, controls,
                                                parallel_reference_rollouts(st.system, st.sampler, x, controls, k));
    if (!record_samples) st.result.samples.clear();
    return st.result;
  }
  run_rollouts(st, x, controls, k, record_samples, &law);
  update(st, law, step_size, controls);
  return st.result;
}

std::vector<SampleRollout> Optimizer::sample_rollouts(const Vector& x, const ControlSequence& controls,
                                                      std::uint64_t k) {
  State& st = *state_;
  if (!st.batched) return parallel_reference_rollouts(st.system, st.sampler, x, controls, k);
  check_sizes(st, controls);
  run_rollouts(st, x, controls, k, true, nullptr);
  return std::move(st.result.samples);
}

namespace {

// The kernels of the chosen instruction set: the shipped ones, or the user's model's own.
const detail::IsaKernels& kernels_of(const Optimizer::State& st) {
  const detail::IsaKernels& active = detail::active_kernels();
  if (!st.user) return active;
  const detail::IsaKernels* k = std::strcmp(active.name, "avx512") == 0 ? st.user_kernels.avx512
                                : std::strcmp(active.name, "avx2") == 0 ? st.user_kernels.avx2
                                                                        : st.user_kernels.sse2;
  if (!k) throw InvalidSetting("instruction_set", std::string("the system's batched kernels have no ") + active.name);
  return *k;
}

// Algorithm 1's sampling loop (the batched kernel over blocks of samples, in parallel) and,
// given a law, the weights and the weighted mean of the perturbations.
void run_rollouts(Optimizer::State& st, const Vector& x, const ControlSequence& controls, std::uint64_t k,
                  bool record_samples, const UpdateLaw* law) {
  if (x.size() != st.problem.n) throw InvalidSetting("initial_state", "has the wrong dimension");

  // ½ λ u_iᵀ𝒢u_i: the same for every sample, computed as the reference computes it.
  for (int i = 0; i < st.N; ++i) {
    st.u = controls.col(i);
    st.metric_u.noalias() = st.metric * st.u;
    st.control_cost[static_cast<std::size_t>(i)] = 0.5 * st.sampler.settings.lambda * st.u.dot(st.metric_u);
  }
  KernelProblem& pr = st.problem;
  pr.iteration = k;
  pr.controls = controls.data();
  pr.x0 = x.data();

  KernelOutput out;
  out.state_cost = st.state_cost.data();
  out.importance_cost = st.importance_cost.data();
  out.perturbation = st.perturbation.data();
  std::vector<double*> states, noise, marks;
  std::vector<char*> jumps;
  if (record_samples) {
    const Eigen::Index n = st.system.state_dim(), p = st.system.diffusion_dim(), q = st.system.jump_dim();
    st.result.samples.assign(static_cast<std::size_t>(st.M), SampleRollout{});
    for (SampleRollout& r : st.result.samples) {
      r.states.resize(n, st.N + 1);
      r.noise.resize(p, st.N);
      r.marks.resize(q, st.N);
      r.jumps.assign(static_cast<std::size_t>(st.N), 0);
      states.push_back(r.states.data());
      noise.push_back(r.noise.data());
      marks.push_back(r.marks.data());
      jumps.push_back(r.jumps.data());
    }
    out.states = states.data();
    out.noise = noise.data();
    out.marks = marks.data();
    out.jumps = jumps.data();
  } else {
    st.result.samples.clear();
  }

  // Rollouts: OpenMP over blocks of samples (a block of lanes is the unit of work); then, in
  // the same parallel region (one fork and join per iteration), the weights (serial, the
  // reference's function, O(M)) and Σ_s w_s δu^s with the (step, control) entries split over
  // the threads, each entry summed in sample order: the numbers do not depend on the split.
  const detail::IsaKernels& kernels = kernels_of(st);
  const int block = kernels.lanes * 4;
  const int blocks = (st.M + block - 1) / block;
  const int entries = st.m * st.N;
  const auto rollout_block = [&](int b) { kernels.rollouts(pr, out, b * block, std::min(block, st.M - b * block)); };
  std::exception_ptr failure;
  const auto weigh = [&] {
    if (!law) return;
    try {
      // Eq. (37): the weights of the law's cost.
      const Vector& costs = *law == UpdateLaw::importance_sampling ? st.importance_cost : st.state_cost;
      // The reference's own function (serial, O(M)): the same weights, and R8's same λ'.
      if (st.sampler.settings.ess_band.active())
        reference::adapted_temperature(costs, st.sampler.settings.lambda, st.sampler.settings.ess_band, st.result.weights);
      else
        reference::importance_weights(costs, st.sampler.settings.lambda, st.result.weights);
    } catch (...) {
      failure = std::current_exception();
    }
  };
  const auto sum_range = [&](int t, int threads) {
    if (!law || failure) return;
    const int per = ((entries + threads - 1) / threads + kernels.lanes - 1) / kernels.lanes * kernels.lanes;
    const int begin = std::min(entries, t * per), end = std::min(entries, begin + per);
    if (begin < end)
      kernels.weighted_sum(st.result.weights.weights.data(), st.perturbation.data(), st.M, entries, begin, end,
                           st.mean.data());
  };
  // One thread: no parallel region (libgomp allocates a team for every one-thread region).
  if (omp_get_max_threads() == 1 || blocks == 1) {
    for (int b = 0; b < blocks; ++b) rollout_block(b);
    weigh();
    sum_range(0, 1);
  } else {
#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (int b = 0; b < blocks; ++b) rollout_block(b);
#pragma omp single
      weigh();
      sum_range(omp_get_thread_num(), omp_get_num_threads());
    }
  }
  if (failure) std::rethrow_exception(failure);

  if (record_samples) {
    const Eigen::Index record_entries = static_cast<Eigen::Index>(st.m) * st.N;
    for (int s = 0; s < st.M; ++s) {
      SampleRollout& r = st.result.samples[static_cast<std::size_t>(s)];
      r.perturbation = Eigen::Map<const Matrix>(st.perturbation.data() + s * record_entries, st.m, st.N);
      r.state_cost = st.state_cost[s];
      r.importance_cost = st.importance_cost[s];
    }
  }
}

// Algorithm 1's update loop after the weighted mean: the law and the limits.
void update(Optimizer::State& st, UpdateLaw law, double step_size, const ControlSequence& controls) {
  // Eq. (36) or (49), then the limits, as reference::update_from_rollouts.
  if (law == UpdateLaw::importance_sampling)
    st.updated.noalias() = controls + st.mean;
  else
    st.updated.noalias() = controls + step_size * st.mean;
  for (Eigen::Index j = 0; j < st.updated.cols(); ++j)
    st.result.controls.col(j) = st.updated.col(j).cwiseMax(st.lower).cwiseMin(st.upper);
}

}  // namespace

std::vector<SampleRollout> sample_rollouts(const System& system, const reference::Sampler& sampler,
                                           const Vector& x0, const ControlSequence& controls,
                                           std::uint64_t iteration) {
  if (!has_batched_kernel(system)) return parallel_reference_rollouts(system, sampler, x0, controls, iteration);
  Optimizer optimizer(system, sampler);
  return optimizer.sample_rollouts(x0, controls, iteration);
}

IterationResult optimize_control_sequence(const System& system, const reference::Sampler& sampler,
                                          UpdateLaw law, double step_size, const Vector& x,
                                          const ControlSequence& controls, std::uint64_t k) {
  Optimizer optimizer(system, sampler);
  return optimizer.iterate(law, step_size, x, controls, k, /*record_samples=*/true);
}

EpisodeResult run_episode(const System& system, const MpcSettings& settings,
                          const ProgressCallback& progress, const EpisodeCheckpoint* resume,
                          const CheckpointCallback& checkpoint) {
  // One workspace for the episode: run_episode_with makes one sampler and passes it each time.
  std::unique_ptr<Optimizer> optimizer;
  const reference::Sampler* built_for = nullptr;
  const reference::IterationFunction iterate =
      [&](const System& s, const reference::Sampler& sampler, UpdateLaw law, double step_size, const Vector& x,
          const ControlSequence& controls, std::uint64_t k) -> IterationResult {
    if (!optimizer || built_for != &sampler) {
      optimizer = std::make_unique<Optimizer>(s, sampler);
      built_for = &sampler;
    }
    return optimizer->iterate(law, step_size, x, controls, k);
  };
  return reference::run_episode_with(iterate, system, settings, progress, resume, checkpoint);
}

int threads() { return omp_get_max_threads(); }

}  // namespace mppi_jump::optimized
