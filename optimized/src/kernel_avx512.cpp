// The batched kernels for AVX-512 (8 doubles per vector), compiled with -mavx512f -mavx512dq
// and used only where the CPU reports both (dispatch.cpp). AVX-512F has FMA instructions:
// -ffp-contract=off keeps GCC from fusing, and SLEEF's "nofma" functions do not fuse either.
#include <immintrin.h>
#include <sleef.h>

#include "kernel_api.hpp"

namespace mppi_jump::optimized::detail {
namespace isa_avx512 {
namespace {
constexpr int W = 8;
typedef double vd __attribute__((vector_size(64)));
typedef unsigned long long vu __attribute__((vector_size(64)));
typedef long long vm __attribute__((vector_size(64)));
inline vd vsqrt(vd a) { return (vd)_mm512_sqrt_pd((__m512d)a); }
inline vu vmul32(vu a, vu b) { return (vu)_mm512_mul_epu32((__m512i)a, (__m512i)b); }
inline vd vlog(vd a) { return (vd)Sleef_cinz_logd8_u10avx512fnofma((__m512d)a); }
inline void vsincos(vd a, vd& s, vd& c) {
  const Sleef___m512d_2 r = Sleef_cinz_sincosd8_u10avx512fnofma((__m512d)a);
  s = (vd)r.x;
  c = (vd)r.y;
}
#include "kernel.inl"
}  // namespace
}  // namespace isa_avx512

const IsaKernels& kernels_avx512() {
  static const IsaKernels k{"avx512", isa_avx512::W, isa_avx512::rollouts, isa_avx512::weighted_sum,
                               isa_avx512::test_elementary, isa_avx512::test_dot, isa_avx512::test_matvec_row,
                               isa_avx512::test_philox};
  return k;
}

}  // namespace mppi_jump::optimized::detail
