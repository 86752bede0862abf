// The batched kernels for the x86-64 baseline (SSE2, 2 doubles per vector): they run on any
// x86-64 machine. Compiled with the project's flags only.
#include <emmintrin.h>
#include <sleef.h>

#include "kernel_api.hpp"

namespace mppi_jump::optimized::detail {
namespace isa_sse2 {
namespace {
constexpr int W = 2;
typedef double vd __attribute__((vector_size(16)));
typedef unsigned long long vu __attribute__((vector_size(16)));
typedef long long vm __attribute__((vector_size(16)));
inline vd vsqrt(vd a) { return (vd)_mm_sqrt_pd((__m128d)a); }
inline vu vmul32(vu a, vu b) { return (vu)_mm_mul_epu32((__m128i)a, (__m128i)b); }
inline vd vlog(vd a) { return (vd)Sleef_cinz_logd2_u10sse2((__m128d)a); }
inline void vsincos(vd a, vd& s, vd& c) {
  const Sleef___m128d_2 r = Sleef_cinz_sincosd2_u10sse2((__m128d)a);
  s = (vd)r.x;
  c = (vd)r.y;
}
#include "kernel.inl"
}  // namespace
}  // namespace isa_sse2

const IsaKernels& kernels_sse2() {
  static const IsaKernels k{"sse2", isa_sse2::W, isa_sse2::rollouts, isa_sse2::weighted_sum,
                               isa_sse2::test_elementary, isa_sse2::test_dot, isa_sse2::test_matvec_row,
                               isa_sse2::test_philox};
  return k;
}

}  // namespace mppi_jump::optimized::detail
