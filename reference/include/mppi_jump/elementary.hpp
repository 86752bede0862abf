#pragma once
/// Elementary functions with bits fixed across machines: SLEEF's deterministic scalar functions
/// (the `Sleef_cinz_*` family, 1.0-ulp accuracy, no fused multiply-add). Their vector versions
/// (SSE2, AVX, AVX-512) return the same bits lane by lane, so optimized/ can vectorise the
/// noise transform and the dynamics and still reproduce the reference exactly; and the results
/// do not depend on the host's libm (docs/derivation.md, "Noise streams"; docs/performance.md).
/// sqrt needs no wrapper: IEEE 754 rounds it correctly everywhere.
namespace mppi_jump::elementary {

double log(double x);  ///< natural logarithm
double exp(double x);  ///< e^x

struct SineCosine {
  double sin, cos;
};
/// sin x and cos x from one argument reduction (the Box–Muller pair; the cart pole's angle).
SineCosine sincos(double x);

}  // namespace mppi_jump::elementary
