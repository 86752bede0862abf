#include "mppi_jump/validation.hpp"

#include <cmath>
#include <sstream>

namespace mppi_jump {

namespace {
std::string str(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
}  // namespace

void require_finite(const std::string& field, double value) {
  if (!std::isfinite(value)) throw InvalidSetting(field, "must be a finite number (got " + str(value) + ")");
}

void require_positive(const std::string& field, double value) {
  require_finite(field, value);
  if (!(value > 0)) throw InvalidSetting(field, "must be > 0 (got " + str(value) + ")");
}

void require_nonnegative(const std::string& field, double value) {
  require_finite(field, value);
  if (!(value >= 0)) throw InvalidSetting(field, "must be >= 0 (got " + str(value) + ")");
}

void require_finite(const std::string& field, const Matrix& value) {
  if (!value.allFinite()) throw InvalidSetting(field, "must contain only finite numbers");
}

void require_covariance(const std::string& field, const Matrix& value, Eigen::Index size,
                        bool allow_semidefinite) {
  if (value.rows() != size || value.cols() != size) {
    throw InvalidSetting(field, "must be " + std::to_string(size) + "x" + std::to_string(size) +
                                    " (got " + std::to_string(value.rows()) + "x" +
                                    std::to_string(value.cols()) + ")");
  }
  require_finite(field, value);
  const double scale = std::max(1.0, value.cwiseAbs().maxCoeff());
  if ((value - value.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    throw InvalidSetting(field, "must be symmetric");
  }
  Eigen::SelfAdjointEigenSolver<Matrix> eig(value, Eigen::EigenvaluesOnly);
  const double smallest = size > 0 ? eig.eigenvalues().minCoeff() : 1.0;
  if (allow_semidefinite) {
    if (smallest < -1e-12 * scale)
      throw InvalidSetting(field, "must be positive semi-definite (smallest eigenvalue " +
                                      str(smallest) + ")");
  } else if (!(smallest > 1e-14 * scale)) {
    throw InvalidSetting(field, "must be positive definite (smallest eigenvalue " +
                                    str(smallest) + ")");
  }
}

}  // namespace mppi_jump
