#pragma once
// The interface between optimized/'s Eigen-facing code (mpc.cpp) and the SIMD kernels
// (kernel_<isa>.cpp, one per instruction set, and a user's model compiled by
// cmake/mppi_jump-batched.cmake). Installed for the latter; not a stable API. Plain structs and raw pointers only: the kernel
// translation units are compiled for AVX2 or AVX-512 and must not instantiate any inline
// function (Eigen, the standard library) that the linker could merge with a baseline copy.
#include <cstdint>

#include "mppi_jump/physics/cartpole.hpp"
#include "mppi_jump/physics/linear.hpp"
#include "mppi_jump/physics/quadrotor.hpp"
#include "mppi_jump/streams_and_limits.hpp"

namespace mppi_jump::optimized::detail {

/// The systems with a batched kernel.
enum class BatchedModel : int { cartpole = 0, quadrotor = 1, linear = 2, user = 3 };

/// One iteration's sampling problem, everything the rollouts need (Algorithm 1's "Given").
/// Matrices are column-major, as Eigen stores them.
struct KernelProblem {
  BatchedModel model = BatchedModel::cartpole;
  int n = 0, m = 0, p = 0, q = 0;  // state, control, diffusion, jump dimensions
  int horizon = 0;                 // N
  double dt = 0, sqrt_dt = 0;
  double lambda = 0;
  double cross_coefficient = 0;        // γ λ of Eq. (35)'s cross term (γ = 1: λ; errata E19)
  double exploration_coefficient = 0;  // ½ λ (1 − 1/c), Eq. (35)'s last term
  double jump_probability = 0;         // ν Δt; 0: the sampler draws no jumps
  double jump_scale = 0;               // s of x += H ε_J s (errata E6)
  double jump_factor = 0;              // s / √Δt, the jump's weight in η (errata E13)
  bool combined_noise = true;          // η = ε + jump (Algorithm 1) or ε only (Section III)
  bool jump_ratio = false;             // the sampler's jump law is not the world's: Eq. (12)'s γ^J γ^M
  double jump_ratio_constant = 0;      // its log_ratio_constant (reference::JumpLikelihoodRatio)
  std::uint64_t seed = 0, iteration = 0;

  const double* diffusion_cholesky = nullptr;  // L, p x p: L Lᵀ = c Σ_D
  const double* mark_cholesky = nullptr;       // L_J, q x q
  const double* jump_channels = nullptr;       // J = B⁺H, p x q
  const double* noise_metric = nullptr;        // ℬ = KᵀΣ_D⁻¹, m x p
  const double* perturbation_map = nullptr;    // 𝒢⁻¹ℬ, m x p
  const double* sigma_d_inverse = nullptr;     // Σ_D⁻¹, p x p
  const double* mark_precision_difference = nullptr;  // D = Σ_w⁻¹ − Σ_s⁻¹, q x q (when jump_ratio)
  const double* control_cost = nullptr;        // N: ½ λ u_iᵀ𝒢u_i, the same for every sample
  const double* controls = nullptr;            // m x N
  const double* x0 = nullptr;                  // n

  // The model's parameters: the physics templates' own structs (mppi_jump/physics/).
  const CartPoleParameters* cartpole = nullptr;
  const physics::QuadrotorModelParameters* quadrotor = nullptr;
  const void* user_parameters = nullptr;  // a user's model: its Parameters (BatchedSystem)
  // The linear system's matrices: A (n x n), G (n x m), B (n x p), H (n x q), Q, Q_final.
  const double *A = nullptr, *G = nullptr, *B = nullptr, *H = nullptr, *Q = nullptr,
               *Q_final = nullptr;
};

/// Where the rollouts write. Costs and perturbations always; the full records only when the
/// caller asks for them (sample_rollouts, update --trace): one pointer per sample, or null.
struct KernelOutput {
  double* state_cost = nullptr;       // M: S
  double* importance_cost = nullptr;  // M: S̃
  double* perturbation = nullptr;     // M x (m N): sample s's δu (m x N, column-major) at s·m·N
  double* const* states = nullptr;    // per sample: n x (N+1)
  double* const* noise = nullptr;     // per sample: p x N (η or ε, as the importance noise)
  double* const* marks = nullptr;     // per sample: q x N
  char* const* jumps = nullptr;       // per sample: N
};

/// The kernels of one instruction set.
struct IsaKernels {
  const char* name;  // "sse2", "avx2", "avx512"
  int lanes;         // doubles per vector = samples per SIMD block
  /// Rollouts of samples [first, first + count) (Algorithm 1's sampling loop).
  void (*rollouts)(const KernelProblem& problem, const KernelOutput& output, int first, int count);
  /// out[e] = Σ_s w_s P[s][e] over s = 0..samples−1 in order, skipping w_s = 0, for
  /// e in [begin, end) (Eq. 37's weighted mean; P row s at perturbations + s·entries).
  void (*weighted_sum)(const double* weights, const double* perturbations, int samples,
                       int entries, int begin, int end, double* out);

  // Entry points for tests/crosscheck/test_kernel_primitives.cpp (each lane gets the same input):
  /// log, sin and cos of x[0..count) by the kernel's vector SLEEF calls (count: any).
  void (*elementary)(const double* x, int count, double* log_x, double* sin_x, double* cos_x);
  /// The kernel's Eigen-order dot product a·b and row i of A v (A rows x cols, column-major).
  double (*dot)(const double* a, const double* b, int count);
  double (*matvec_row)(const double* A, int rows, int cols, int i, const double* v);
  /// Words of Philox4x64-10 at counter {c0, c1 + lane, c2, c3}, key {k0, k1}: 4 x lanes words,
  /// by the kernels' own Philox asked for `variant` = 4 or 2 words (with 2, words 2 and 3 are
  /// not defined).
  void (*philox)(unsigned long long c0, unsigned long long c1, unsigned long long c2,
                 unsigned long long c3, unsigned long long k0, unsigned long long k1, int variant,
                 unsigned long long* words);
};

const IsaKernels& kernels_sse2();
const IsaKernels& kernels_avx2();
const IsaKernels& kernels_avx512();

}  // namespace mppi_jump::optimized::detail
