#pragma once
/// Input checking shared by the library and the program: every error names the field and
/// the allowed range, so that bad input is reported clearly and never silently used.
#include <stdexcept>
#include <string>

#include "mppi_jump/types.hpp"

namespace mppi_jump {

/// Bad input: `field()` names the offending setting; `what()` says what is allowed.
class InvalidSetting : public std::invalid_argument {
 public:
  InvalidSetting(std::string field, const std::string& message)
      : std::invalid_argument("invalid " + field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Numerical trouble that must not be averaged away (every sampled cost NaN, a NaN state).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void require_finite(const std::string& field, double value);
void require_positive(const std::string& field, double value);
void require_nonnegative(const std::string& field, double value);
void require_finite(const std::string& field, const Matrix& value);
/// Square, of the given size, symmetric to 1e-12 relative, and positive definite
/// (or positive semi-definite where `allow_semidefinite`).
void require_covariance(const std::string& field, const Matrix& value, Eigen::Index size,
                        bool allow_semidefinite = false);

}  // namespace mppi_jump
