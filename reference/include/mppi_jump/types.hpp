#pragma once
/// Basic linear-algebra types. Dimensions are run-time (Eigen dynamic) so that any system fits:
/// n states, m controls, p Brownian components, q jump (mark) components (Section II).
#include <Eigen/Dense>

namespace mppi_jump {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

/// A control sequence U = (u_0, ..., u_{N-1}) stored column by column: m x N (Section II).
using ControlSequence = Eigen::MatrixXd;

}  // namespace mppi_jump
