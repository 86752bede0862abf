#pragma once
/// Reusable RapidCheck generators: sizes, numbers on a log scale, SPD and full-rank matrices,
/// linear jump-diffusion systems (control-channel B = H = G, or general B with G = B K, H = B J
/// so that Girsanov's condition holds, docs/errata.md E1), and sampler settings.
/// Header-only; used by tests/property only.
#include <cmath>
#include <cstdint>

#include <rapidcheck.h>

#include "mppi_jump/linear.hpp"
#include "mppi_jump/rollout.hpp"

namespace mppi_jump::test::gen {

/// Uniform on [lo, hi] on a grid of 10⁶ + 1 points (shrinks towards lo).
inline rc::Gen<double> uniform(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int i) { return lo + (hi - lo) * (static_cast<double>(i) / 1e6); });
}

/// Log-uniform on [lo, hi], lo > 0.
inline rc::Gen<double> log_uniform(double lo, double hi) {
  return rc::gen::map(uniform(std::log(lo), std::log(hi)), [](double v) { return std::exp(v); });
}

/// rows x cols with entries uniform on [−scale, scale].
inline rc::Gen<Matrix> matrix(Eigen::Index rows, Eigen::Index cols, double scale = 1.0) {
  return rc::gen::exec([=] {
    Matrix a(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j) a(i, j) = *uniform(-scale, scale);
    return a;
  });
}

/// rows x cols (rows ≥ cols) of full column rank with smallest singular value ≥ 0.2.
inline rc::Gen<Matrix> full_column_rank(Eigen::Index rows, Eigen::Index cols) {
  return rc::gen::exec([=] {
    Matrix a = *matrix(rows, cols, 1.0);
    a.topRows(cols) += Matrix::Identity(cols, cols) * 1.5;
    const Eigen::JacobiSVD<Matrix> svd(a);
    RC_PRE(svd.singularValues().minCoeff() >= 0.2);
    return a;
  });
}

/// Symmetric positive definite n x n: A Aᵀ + floor·I, entries of A on [−scale, scale].
inline rc::Gen<Matrix> spd(Eigen::Index n, double scale = 1.0, double floor = 0.2) {
  return rc::gen::map(matrix(n, n, scale), [=](const Matrix& a) {
    Matrix s = a * a.transpose() + floor * Matrix::Identity(n, n);
    return Matrix(0.5 * (s + s.transpose()));
  });
}

/// A linear jump diffusion and what it was built from.
struct GeneratedSystem {
  LinearSystemMatrices matrices;
  Matrix K;  ///< G = B K (noise coordinates of the control channels)
  Matrix J;  ///< H = B J
  bool control_channel = false;
};

/// n states, m ≤ p ≤ n: B = H = G (n x m) when `control_channel`, otherwise B n x p of full
/// column rank, G = B K (K p x m full column rank), H = B J (J p x q). Quadratic costs.
inline rc::Gen<GeneratedSystem> linear_system(bool control_channel) {
  return rc::gen::exec([=] {
    const int n = *rc::gen::inRange(1, 5);
    const int m = *rc::gen::inRange(1, n + 1);
    GeneratedSystem s;
    s.control_channel = control_channel;
    LinearSystemMatrices& x = s.matrices;
    x.A = *matrix(n, n, 0.5);
    if (control_channel) {
      x.G = *full_column_rank(n, m);
      x.B = x.G;
      x.H = x.G;
      s.K = Matrix::Identity(m, m);
      s.J = Matrix::Identity(m, m);
    } else {
      const int p = *rc::gen::inRange(m, n + 1);
      const int q = *rc::gen::inRange(1, 4);
      x.B = *full_column_rank(n, p);
      s.K = *full_column_rank(p, m);
      s.J = *matrix(p, q, 1.0);
      x.G = x.B * s.K;
      x.H = x.B * s.J;
    }
    x.Q = *spd(n, 1.0, 0.1);
    x.Q_final = *spd(n, 1.0, 0.1);
    x.x0 = *matrix(n, 1, 1.0);
    return s;
  });
}

/// Sampler settings for a system: M samples, horizon N, λ, c, Δt, Σ_D, ν (ν Δt ≤ 0.5), Σ_J,
/// jump scaling and seed.
inline rc::Gen<SamplerSettings> sampler_settings(const System& system, int max_samples = 24, int max_horizon = 6) {
  const Eigen::Index p = system.diffusion_dim(), q = system.jump_dim();
  return rc::gen::exec([=] {
    SamplerSettings s;
    s.samples = *rc::gen::inRange(1, max_samples + 1);
    s.horizon = *rc::gen::inRange(1, max_horizon + 1);
    s.dt = *log_uniform(0.005, 0.1);
    s.lambda = *log_uniform(0.05, 50.0);
    s.exploration = *uniform(0.5, 3.0);
    s.sigma_d = *spd(p, 1.0, 0.2);
    s.jump_rate = *uniform(0.0, 0.5) / s.dt;
    s.sigma_j = *spd(q, 1.5, 0.1);
    s.jump_scaling = *rc::gen::element(JumpScaling::algorithm1, JumpScaling::sde, JumpScaling::dt);
    s.seed = *rc::gen::arbitrary<std::uint64_t>();
    return s;
  });
}

/// A control sequence m x N with entries on [−scale, scale].
inline rc::Gen<ControlSequence> controls(Eigen::Index m, int horizon, double scale = 2.0) {
  return matrix(m, horizon, scale);
}

}  // namespace mppi_jump::test::gen
