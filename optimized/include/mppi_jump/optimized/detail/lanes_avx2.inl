// The primitives kernel.inl is written on, for avx2 (4 doubles per vector): included
// inside a namespace of its own (an anonymous one) after <immintrin.h> and <sleef.h>, in a
// translation unit compiled with -mavx2 and -ffp-contract=off. SLEEF's cinz
// functions (no FMA) give the bits of the scalar ones the reference calls.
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
