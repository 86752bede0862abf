#pragma once
/// Numbers that reference/ and optimized/'s SIMD kernels must agree on, in one plain header:
/// the noise streams' purposes (part of the stream definition, mppi_jump/noise.hpp) and the
/// largest dimensions the batched kernels hold in registers. Plain enums and constants only,
/// no standard-library templates: the kernel translation units, compiled for AVX2 and
/// AVX-512, include it (mppi_jump/optimized/detail/kernel_api.hpp says why).
#include <cstdint>

namespace mppi_jump {

/// What a stream is for: the second word of the Philox key {seed, purpose}. Values are part of
/// the stream definition: never renumber.
enum class Purpose : std::uint64_t {
  sampling_diffusion = 1,  ///< ε of the sampled rollouts
  sampling_jump_time = 2,  ///< the zero-one jump timer p ~ U(0, 1) of the rollouts
  sampling_jump_mark = 3,  ///< the marks ε_J of the rollouts
  true_diffusion = 4,      ///< the true system's Brownian noise
  true_jump_time = 5,      ///< the true system's jump timer
  true_jump_mark = 6,      ///< the true system's marks
  test = 100,              ///< reserved for tests
};

/// Sizes of the batched kernels' register arrays (mppi_jump/optimized/detail/kernel.inl). A
/// linear system larger than these runs on the per-sample path (optimized::has_batched_kernel);
/// a templated model larger than these does not compile (ControlChannelModel's static_assert).
namespace batched_limits {
constexpr int max_state = 13;            ///< n of any batched model (the quadrotor's 13)
constexpr int max_channels = 6;          ///< m, p and q of any batched model
constexpr int max_linear_state = 12;     ///< n of a LinearSystem on the batched kernel
constexpr int max_linear_channels = 6;   ///< its m, p and q
static_assert(max_linear_state <= max_state && max_linear_channels <= max_channels);
}  // namespace batched_limits

}  // namespace mppi_jump
