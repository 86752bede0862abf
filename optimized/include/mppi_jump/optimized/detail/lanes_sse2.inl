// The primitives kernel.inl is written on, for sse2 (2 doubles per vector): included
// inside a namespace of its own (an anonymous one) after <immintrin.h> and <sleef.h>, in a
// translation unit compiled with the project's flags only (the x86-64 baseline) and -ffp-contract=off. SLEEF's cinz
// functions (no FMA) give the bits of the scalar ones the reference calls.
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
