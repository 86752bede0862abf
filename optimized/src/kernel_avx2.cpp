// The batched kernels for AVX2 (4 doubles per vector), compiled with -mavx2 and used only where
// the CPU reports AVX2 (dispatch.cpp). No FMA: -ffp-contract=off and SLEEF's non-FMA (cinz)
// functions keep every lane's bits those of the scalar reference.
#include <immintrin.h>
#include <sleef.h>

#include "mppi_jump/optimized/detail/kernel_api.hpp"

namespace mppi_jump::optimized::detail {
namespace isa_avx2 {
namespace {
#include "mppi_jump/optimized/detail/lanes_avx2.inl"
#include "mppi_jump/optimized/detail/kernel.inl"
#include "kernel_shipped.inl"
}  // namespace
}  // namespace isa_avx2

const IsaKernels& kernels_avx2() {
  static const IsaKernels k{"avx2", isa_avx2::W, isa_avx2::rollouts, isa_avx2::weighted_sum,
                               isa_avx2::test_elementary, isa_avx2::test_dot, isa_avx2::test_matvec_row,
                               isa_avx2::test_philox};
  return k;
}

}  // namespace mppi_jump::optimized::detail
