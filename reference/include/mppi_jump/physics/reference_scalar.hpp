#pragma once
/// The scalar primitives the physics templates (mppi_jump/physics/*.hpp) take, for T = double:
/// what reference/ instantiates them with. A batched kernel supplies the same set on SIMD lanes
/// (mppi_jump/optimized/detail/kernel.inl, struct Lanes), so one template gives both the same
/// operations.
///   Real                   the scalar type
///   constant(c)            the double c as a Real
///   sincos(x, s, c)        SLEEF's deterministic sin and cos (elementary.hpp): the same bits
///                          as the kernels' vector SLEEF calls
///   sqrt(x)                correctly rounded (IEEE 754), so the same everywhere
///   select(m, yes, no)     yes where the condition m (a comparison of Reals) holds, else no;
///                          both sides are evaluated (a branch per lane is not possible)
#include <cmath>

#include "mppi_jump/elementary.hpp"

namespace mppi_jump::physics {

struct ReferenceScalar {
  using Real = double;
  static double constant(double c) { return c; }
  static void sincos(double x, double& s, double& c) {
    const elementary::SineCosine r = elementary::sincos(x);
    s = r.sin;
    c = r.cos;
  }
  static double sqrt(double x) { return std::sqrt(x); }
  static double select(bool condition, double yes, double no) { return condition ? yes : no; }
};

}  // namespace mppi_jump::physics
