// The batched kernels for AVX2 (4 doubles per vector), compiled with -mavx2 and used only where
// the CPU reports AVX2 (dispatch.cpp). No FMA: -ffp-contract=off and SLEEF's non-FMA (cinz)
// functions keep every lane's bits those of the scalar reference.
#include <immintrin.h>
#include <sleef.h>

#include "kernel_api.hpp"

namespace mppi_jump::optimized::detail {
namespace isa_avx2 {
namespace {
constexpr int W = 4;
typedef double vd __attribute__((vector_size(32)));
typedef unsigned long long vu __attribute__((vector_size(32)));
typedef long long vm __attribute__((vector_size(32)));
inline vd vsqrt(vd a) { return (vd)_mm256_sqrt_pd((__m256d)a); }
inline vu vmul32(vu a, vu b) { return (vu)_mm256_mul_epu32((__m256i)a, (__m256i)b); }
inline vd vlog(vd a) { return (vd)Sleef_cinz_logd4_u10avx((__m256d)a); }
inline void vsincos(vd a, vd& s, vd& c) {
  const Sleef___m256d_2 r = Sleef_cinz_sincosd4_u10avx((__m256d)a);
  s = (vd)r.x;
  c = (vd)r.y;
}
#include "kernel.inl"
}  // namespace
}  // namespace isa_avx2

const IsaKernels& kernels_avx2() {
  static const IsaKernels k{"avx2", isa_avx2::W, isa_avx2::rollouts, isa_avx2::weighted_sum,
                               isa_avx2::test_elementary, isa_avx2::test_dot, isa_avx2::test_matvec_row,
                               isa_avx2::test_philox};
  return k;
}

}  // namespace mppi_jump::optimized::detail
