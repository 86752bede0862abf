// The batched kernels for the x86-64 baseline (SSE2, 2 doubles per vector): they run on any
// x86-64 machine. Compiled with the project's flags only.
#include <emmintrin.h>
#include <sleef.h>

#include "mppi_jump/optimized/detail/kernel_api.hpp"

namespace mppi_jump::optimized::detail {
namespace isa_sse2 {
namespace {
#include "mppi_jump/optimized/detail/lanes_sse2.inl"
#include "mppi_jump/optimized/detail/kernel.inl"
#include "kernel_shipped.inl"
}  // namespace
}  // namespace isa_sse2

const IsaKernels& kernels_sse2() {
  static const IsaKernels k{"sse2", isa_sse2::W, isa_sse2::rollouts, isa_sse2::weighted_sum,
                               isa_sse2::test_elementary, isa_sse2::test_dot, isa_sse2::test_matvec_row,
                               isa_sse2::test_philox};
  return k;
}

}  // namespace mppi_jump::optimized::detail
