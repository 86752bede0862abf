#pragma once
// Bit-for-bit comparison and refusal helpers shared by the unit and cross-check tests (one copy;
// they were written in four test files). Header-only: GoogleTest's AssertionResult names the
// first differing entry, so a failure says where.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "mppi_jump/types.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::test {

/// Bitwise equality (+0 and −0 differ, NaN payloads compared), or with `any_nan_equal` any NaN
/// equal to any NaN (both sides mark a diverged rollout with NaN; the payload is not contract).
inline bool same_bits(double a, double b, bool any_nan_equal = false) {
  if (any_nan_equal && std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/// Same shape and same_bits in every entry; a failure names the first entry that differs.
inline ::testing::AssertionResult same_bits(const Matrix& a, const Matrix& b, bool any_nan_equal = false) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "sizes " << a.rows() << "x" << a.cols() << " and " << b.rows() << "x"
                                         << b.cols();
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (!same_bits(a(i, j), b(i, j), any_nan_equal))
        return ::testing::AssertionFailure() << "(" << i << ", " << j << "): " << std::hexfloat << a(i, j) << " vs "
                                             << b(i, j);
  return ::testing::AssertionSuccess();
}

/// The field an InvalidSetting thrown by `f` names, or "(no error)".
template <class F>
std::string field_of(F&& f) {
  try {
    f();
  } catch (const InvalidSetting& e) {
    return e.field();
  }
  return "(no error)";
}

/// The message of an InvalidSetting thrown by `f`, or "" when none is thrown.
template <class F>
std::string refusal_of(F&& f) {
  try {
    f();
  } catch (const InvalidSetting& e) {
    return e.what();
  }
  return "";
}

}  // namespace mppi_jump::test
