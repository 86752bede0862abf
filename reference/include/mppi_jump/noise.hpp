#pragma once
/// Noise of Algorithm 1 and Section V, drawn from counter-based streams.
///
/// Every draw is a pure function of its key (seed, purpose, iteration, sample, step): a
/// Philox4x64-10 block (Random123) with key {seed, purpose} and counter
/// {iteration, sample, step, block}. Results therefore never depend on thread count or
/// scheduling, the reference and the optimized code see the same noise, and the new and
/// old controllers face the same Gaussian noise (jumps have purposes of their own).
///
/// Transforms (documented so that anyone can reproduce the streams in another tool):
///  - uniform: a 64-bit word w gives u = ((w >> 12) + 0.5) · 2⁻⁵², in the open interval (0, 1)
///    (exact: the sum has 53 significant bits, so u is never rounded to 0 or 1);
///  - Gaussian: Box–Muller on the uniforms of one block, words (0, 1) and (2, 3):
///    z₀ = √(−2 ln u₀) cos(2π u₁), z₁ = √(−2 ln u₀) sin(2π u₁), z₂, z₃ likewise;
///    ln, sin and cos are SLEEF's deterministic 1-ulp functions (mppi_jump/elementary.hpp),
///    so the bits do not depend on the host's libm;
///    the k-th standard normal of a key is component k mod 4 of block k / 4;
///  - correlated Gaussian: ε = L z with L the lower Cholesky factor of the covariance.
#include <array>
#include <cstdint>

#include "mppi_jump/streams_and_limits.hpp"
#include "mppi_jump/types.hpp"

namespace mppi_jump {

// Purpose (what a stream is for, the key's second word) is defined in streams_and_limits.hpp,
// which optimized/'s kernels include too.

struct NoiseKey {
  std::uint64_t seed = 0;
  Purpose purpose = Purpose::test;
  std::uint64_t iteration = 0;  ///< optimisation iteration (rollouts) or trial (true system)
  std::uint64_t sample = 0;     ///< m of Algorithm 1 (0 for the true system)
  std::uint64_t step = 0;       ///< i of Algorithm 1, or the time step of the true system
};

/// How a jump mark scales into the state, see docs/errata.md E6.
enum class JumpScaling {
  algorithm1,  ///< x += H ε_J √Δt (Algorithm 1; the default)
  sde,         ///< x += H ε_J     (Eq. 2 with marks ε_J ~ N(0, Σ_J))
  dt,          ///< x += H ε_J Δt  (a mark read as a rate over the step; a reading of issue 19)
};

/// The factor s in x += H ε_J s: √Δt for Algorithm 1, 1 for Eq. (2), Δt for the `dt` reading.
double jump_scale(JumpScaling scaling, double dt);

/// A zero-one jump law: rate ν and mark covariance Σ_J (Eq. 2, 4).
struct JumpLaw {
  double jump_rate = 0;  ///< ν
  Matrix sigma_j;        ///< Σ_J, q x q
};

namespace reference {

/// Four 64-bit words of Philox4x64-10 at counter {iteration, sample, step, block}.
std::array<std::uint64_t, 4> philox_block(const NoiseKey& key, std::uint64_t block);

/// A 64-bit word mapped to the open interval (0, 1) on a grid of 2⁻⁵², offset by half a cell.
double uniform_from_word(std::uint64_t word);

/// The first uniform of a key (word 0 of block 0).
double uniform01(const NoiseKey& key);

/// `count` independent N(0, 1) draws of a key, by Box–Muller (see above).
Vector standard_normals(const NoiseKey& key, Eigen::Index count);

/// ε = L z ~ N(0, L Lᵀ): the Gaussian noise of Algorithm 1, ε ~ N(0, c Σ_D) with L = chol(c Σ_D).
Vector gaussian_noise(const NoiseKey& key, const Matrix& cholesky_lower);

/// The jump probability of one step under the zero-one law (Algorithm 1, Section V): ν Δt.
double jump_probability(double jump_rate, double dt);

/// Zero-one jump law (Algorithm 1): a jump occurs in this step iff p < ν Δt, p ~ U(0, 1).
bool jump_occurs(const NoiseKey& key, double jump_probability);

}  // namespace reference

/// The noise of one step: Gaussian ε, the jump indicator I and the mark ε_J (0 without a jump).
struct StepNoise {
  Vector diffusion;   ///< ε, p
  bool jump = false;  ///< I_j
  Vector mark;        ///< ε_J, q (zero when no jump)
};

/// One stream family: the sampler's (Purpose::sampling_*) or the true system's (true_*).
enum class Stream { sampling, true_system };

/// Parameters of a noise source: everything needed to draw StepNoise from a key.
struct NoiseSource {
  std::uint64_t seed = 0;
  Stream stream = Stream::sampling;
  Matrix diffusion_cholesky;     ///< L with L Lᵀ = c Σ_D (sampling) or Σ_D (true system)
  Matrix mark_cholesky;          ///< L_J with L_J L_Jᵀ = Σ_J
  double jump_probability = 0;   ///< ν Δt; 0 disables jumps (the "old" controller's sampler)
};

namespace reference {

/// The noise of step `step` of sample `sample` at iteration `iteration` (Algorithm 1's inner
/// loop: sample ε, draw the jump timer, draw a mark when it fires).
StepNoise draw_step_noise(const NoiseSource& source, std::uint64_t iteration,
                          std::uint64_t sample, std::uint64_t step);

}  // namespace reference

/// A square root L (L Lᵀ = covariance) of a symmetric positive semi-definite matrix: the lower
/// Cholesky factor when the matrix is positive definite, else a pivoted LDLᵀ root (so that a
/// zero or singular covariance such as Σ_J = 0 is allowed).
Matrix covariance_cholesky(const Matrix& covariance);

}  // namespace mppi_jump
