// The primitives kernel.inl is written on, for avx512 (8 doubles per vector): included
// inside a namespace of its own (an anonymous one) after <immintrin.h> and <sleef.h>, in a
// translation unit compiled with -mavx512f -mavx512dq and -ffp-contract=off. SLEEF's cinz
// functions (no FMA) give the bits of the scalar ones the reference calls.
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
