// The batched kernels for AVX-512 (8 doubles per vector), compiled with -mavx512f -mavx512dq
// and used only where the CPU reports both (dispatch.cpp). AVX-512F has FMA instructions:
// -ffp-contract=off keeps GCC from fusing, and SLEEF's "nofma" functions do not fuse either.
#include <immintrin.h>
#include <sleef.h>

#include "mppi_jump/optimized/detail/kernel_api.hpp"

namespace mppi_jump::optimized::detail {
namespace isa_avx512 {
namespace {
#include "mppi_jump/optimized/detail/lanes_avx512.inl"
#include "mppi_jump/optimized/detail/kernel.inl"
#include "kernel_shipped.inl"
}  // namespace
}  // namespace isa_avx512

const IsaKernels& kernels_avx512() {
  static const IsaKernels k{"avx512", isa_avx512::W, isa_avx512::rollouts, isa_avx512::weighted_sum,
                               isa_avx512::test_elementary, isa_avx512::test_dot, isa_avx512::test_matvec_row,
                               isa_avx512::test_philox};
  return k;
}

}  // namespace mppi_jump::optimized::detail
