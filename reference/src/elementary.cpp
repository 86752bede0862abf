#include "mppi_jump/elementary.hpp"

#include <sleef.h>

namespace mppi_jump::elementary {

double log(double x) { return Sleef_cinz_logd1_u10purec(x); }
double exp(double x) { return Sleef_cinz_expd1_u10purec(x); }

SineCosine sincos(double x) {
  const Sleef_double_2 r = Sleef_cinz_sincosd1_u10purec(x);
  return {r.x, r.y};
}

}  // namespace mppi_jump::elementary
