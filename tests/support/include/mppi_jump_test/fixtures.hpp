#pragma once
/// Systems, samplers and noise collections shared by the statistical tests.
#include <cstdint>
#include <functional>
#include <vector>

#include "mppi_jump/linear.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/rollout.hpp"

namespace mppi_jump::test {

/// Non-diagonal covariances used throughout (checked positive definite in the tests).
Matrix sigma_d_of_dim(int d);  ///< diffusion Σ_D, d = 1, 2, 3
Matrix sigma_j_of_dim(int d);  ///< jump Σ_J, d = 1, 2, 3

/// A linear system dx = (A x + G u) dt + B dw + H dP with n = p (B = G = I_p) and H the first
/// q columns of I_p (q ≤ p), zero costs: a carrier for a sampler with p-dimensional diffusion
/// and q-dimensional marks.
LinearSystem noise_carrier(int p, int q);

/// A control-channel linear system (B = H = G, all n x n), drift A x, costs ½xᵀQx and ½xᵀQ_f x.
LinearSystem control_channel_system(const Matrix& A, const Matrix& G, const Matrix& Q,
                                    const Matrix& Q_final, const Vector& x0);

/// A planted fault: rewrites the noise of one step (sample, step) after the sampler drew it.
using NoiseFault = std::function<void(StepNoise&, std::uint64_t sample, std::uint64_t step)>;

/// Everything a statistical test needs from S x T draws of draw_step_noise.
struct NoiseDraws {
  int samples = 0, steps = 0;
  std::vector<char> jumps;   ///< sample-major: index s * steps + t
  Matrix diffusion;          ///< p x D: ε of the first D steps (sample-major order)
  Matrix jump_diffusion;     ///< p x J: ε at the jump steps
  Matrix marks;              ///< q x J: ε_J at the jump steps
  bool nonjump_marks_zero = true;  ///< every mark at a non-jump step is exactly 0 (size q)
  long long jump_count = 0;
};

/// Draws S x T steps of `source` at iteration `iteration`, keeping ε of the first
/// `keep_diffusion` steps, optionally through a planted fault.
NoiseDraws draw_noise(const NoiseSource& source, std::uint64_t iteration, int samples, int steps,
                      int keep_diffusion, const NoiseFault& fault = {});

}  // namespace mppi_jump::test
