#pragma once
/// optimized/: the API of reference/ (same names, same signatures, namespace
/// mppi_jump::optimized), fast, with the reference's numbers bit for bit.
///
/// What it changes and why:
///  - Batched kernels (mppi_jump/optimized/detail/kernel.inl): W samples advance in lock-step
///    in SIMD lanes (structure of arrays; W = 2, 4 or 8 doubles for SSE2, AVX2, AVX-512), with the Philox
///    streams, the Box–Muller transform, the dynamics, S, S̃ and δu computed in registers,
///    and no allocation. One build runs on any x86-64: the widest instruction set the CPU
///    has is picked at run time (instruction_set()).
///  - OpenMP over blocks of samples, a workspace reused across iterations (Optimizer).
///  - The weighted mean of the perturbations (Eq. 37) vectorised across (step, control)
///    entries, each entry summed over the samples in sample order.
/// What it keeps: every floating-point operation of reference/, in the same order, per sample;
/// the elementary functions are SLEEF's deterministic ones on both sides (reference/include/
/// mppi_jump/elementary.hpp) and nothing is fused (-ffp-contract=off). So every result equals
/// reference/'s bit for bit, for any thread count and instruction set
/// (tests/crosscheck/test_reference_vs_optimized.cpp). The weights (Eq. 37, O(M)) are the
/// reference's own function, serial.
///
/// The fast path: a system gets the batched kernel when it is one of the shipped systems —
/// CartPole, Quadrotor, or a LinearSystem with n <= 12 and m, p, q <= 6 — or a BatchedSystem
/// (below) (has_batched_kernel). Any other System (a user's own) runs here too, on the
/// per-sample reference kernel with the samples in parallel: the same numbers, a smaller
/// speed-up. The cart pole's and the
/// quadrotor's f, G, q, φ and projection are not written for the kernel: they are the physics
/// templates of mppi_jump/physics/ (the templated form, mppi_jump/system.hpp), which
/// reference/src/<system>.cpp instantiates on double and detail/kernel.inl on SIMD lanes
/// (ControlChannelModel: the Euler step around them, in the reference's Eigen order).
/// A system of your own gets the fast path the same way: write its physics in the templated
/// form, derive the system from physics::TemplatedSystem<YourModel> (mppi_jump/
/// templated_system.hpp: the System functions from the template on double) and from
/// BatchedSystem below, and compile the template into kernels with the CMake function
/// mppi_jump_add_batched_model() (cmake/mppi_jump-batched.cmake, part of the installed
/// package): it compiles one translation unit per instruction set from the installed
/// kernel (mppi_jump/optimized/detail/kernel.inl) and gives you
/// `BatchedKernels <name>_batched_kernels()`. examples/double_integrator does all of it.
#include <memory>
#include <string>
#include <vector>

#include "mppi_jump/mpc.hpp"

namespace mppi_jump::optimized {

/// As reference::sample_rollouts (every sample's full record).
std::vector<SampleRollout> sample_rollouts(const System& system, const reference::Sampler& sampler,
                                           const Vector& x0, const ControlSequence& controls,
                                           std::uint64_t iteration);

/// As reference::optimize_control_sequence (with every sample's record, as the reference).
IterationResult optimize_control_sequence(const System& system, const reference::Sampler& sampler,
                                          UpdateLaw law, double step_size, const Vector& x,
                                          const ControlSequence& controls, std::uint64_t k);

/// As reference::run_episode.
EpisodeResult run_episode(const System& system, const MpcSettings& settings,
                          const ProgressCallback& progress = {},
                          const EpisodeCheckpoint* resume = nullptr,
                          const CheckpointCallback& checkpoint = {});

/// One system and sampler's iterations with a reused workspace: after the first call,
/// iterate() allocates nothing on the heap (tests/crosscheck/test_allocations.cpp).
class Optimizer {
 public:
  Optimizer(const System& system, const reference::Sampler& sampler);
  ~Optimizer();
  Optimizer(const Optimizer&) = delete;
  Optimizer& operator=(const Optimizer&) = delete;

  /// reference::optimize_control_sequence, without the per-sample records unless
  /// `record_samples` (then result().samples is filled, which allocates).
  const IterationResult& iterate(UpdateLaw law, double step_size, const Vector& x,
                                 const ControlSequence& controls, std::uint64_t k,
                                 bool record_samples = false);
  /// reference::sample_rollouts with this workspace (every sample's record; no update).
  std::vector<SampleRollout> sample_rollouts(const Vector& x, const ControlSequence& controls, std::uint64_t k);
  /// Whether this system runs on the batched kernel (else the per-sample reference kernel).
  bool batched() const;

  struct State;  ///< the workspace (defined in optimized/src/mpc.cpp)

 private:
  std::unique_ptr<State> state_;
};

namespace detail {
struct IsaKernels;  // detail/kernel_api.hpp
}

/// The batched kernels of a user's model, one per instruction set, as
/// mppi_jump_add_batched_model() compiles them (its `<name>_batched_kernels()`).
struct BatchedKernels {
  const detail::IsaKernels* sse2 = nullptr;
  const detail::IsaKernels* avx2 = nullptr;
  const detail::IsaKernels* avx512 = nullptr;
};

/// A ControlChannelSystem that also derives from BatchedSystem runs on its own batched kernels
/// (B = H = G is what the kernel's Euler step assumes).
class BatchedSystem {
 public:
  virtual ~BatchedSystem() = default;
  /// The model's kernels (`<name>_batched_kernels()`).
  virtual BatchedKernels batched_kernels() const = 0;
  /// The model's Parameters object, which the kernels read; it must live as long as the system.
  virtual const void* batched_parameters() const = 0;
};

/// Whether `system` has a batched kernel (see above).
bool has_batched_kernel(const System& system);

/// Threads the rollouts use (OpenMP's current maximum).
int threads();

/// The instruction set the kernels use now: "avx512", "avx2" or "sse2".
std::string instruction_set();
/// Doubles per SIMD vector of instruction_set().
int vector_lanes();
/// The instruction sets this CPU can run, widest first.
std::vector<std::string> available_instruction_sets();
/// Use a given instruction set (for tests and benchmarks; the default is the widest). Throws
/// InvalidSetting if this CPU cannot run it. The environment variable MPPI_JUMP_ISA sets the
/// initial choice the same way.
void set_instruction_set(const std::string& name);

}  // namespace mppi_jump::optimized
