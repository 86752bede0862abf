#include "mppi_jump_test/fixtures.hpp"

#include <stdexcept>

namespace mppi_jump::test {

Matrix sigma_d_of_dim(int d) {
  Matrix s(d, d);
  switch (d) {
    case 1: s << 0.6; break;
    case 2: s << 1.0, -0.4, -0.4, 0.7; break;
    case 3: s << 1.0, 0.3, -0.2, 0.3, 0.5, 0.1, -0.2, 0.1, 0.8; break;
    default: throw std::invalid_argument("sigma_d_of_dim: d in 1..3");
  }
  return s;
}

Matrix sigma_j_of_dim(int d) {
  Matrix s(d, d);
  switch (d) {
    case 1: s << 5.0; break;
    case 2: s << 2.0, 0.8, 0.8, 1.0; break;
    case 3: s << 4.0, 1.5, -1.0, 1.5, 2.0, 0.5, -1.0, 0.5, 3.0; break;
    default: throw std::invalid_argument("sigma_j_of_dim: d in 1..3");
  }
  return s;
}

LinearSystem noise_carrier(int p, int q) {
  LinearSystemMatrices m;
  m.A = Matrix::Zero(p, p);
  m.G = Matrix::Identity(p, p);
  m.B = Matrix::Identity(p, p);
  m.H = Matrix::Identity(p, q);  // p x q, ones on the diagonal (leftCols(q) of a p x p identity reads past it for q > p)
  m.Q = Matrix::Zero(p, p);
  m.Q_final = Matrix::Zero(p, p);
  m.x0 = Vector::Zero(p);
  return LinearSystem(m);
}

LinearSystem control_channel_system(const Matrix& A, const Matrix& G, const Matrix& Q,
                                    const Matrix& Q_final, const Vector& x0) {
  LinearSystemMatrices m;
  m.A = A;
  m.G = G;
  m.B = G;
  m.H = G;
  m.Q = Q;
  m.Q_final = Q_final;
  m.x0 = x0;
  return LinearSystem(m);
}

NoiseDraws draw_noise(const NoiseSource& source, std::uint64_t iteration, int samples, int steps,
                      int keep_diffusion, const NoiseFault& fault) {
  NoiseDraws d;
  d.samples = samples;
  d.steps = steps;
  const long long n = static_cast<long long>(samples) * steps;
  const Eigen::Index p = source.diffusion_cholesky.rows(), q = source.mark_cholesky.rows();
  d.jumps.assign(static_cast<std::size_t>(n), 0);
  const long long kept = std::min<long long>(keep_diffusion, n);
  d.diffusion.resize(p, kept);
  std::vector<Vector> jd, mk;
  long long index = 0;
  for (int s = 0; s < samples; ++s) {
    for (int t = 0; t < steps; ++t, ++index) {
      StepNoise noise = reference::draw_step_noise(source, iteration, s, t);
      if (fault) fault(noise, s, t);
      if (index < kept) d.diffusion.col(index) = noise.diffusion;
      if (noise.jump) {
        d.jumps[static_cast<std::size_t>(index)] = 1;
        jd.push_back(noise.diffusion);
        mk.push_back(noise.mark);
      } else if (noise.mark.size() != q || !noise.mark.isZero(0.0)) {
        d.nonjump_marks_zero = false;
      }
    }
  }
  d.jump_count = static_cast<long long>(jd.size());
  d.jump_diffusion.resize(p, d.jump_count);
  d.marks.resize(q, d.jump_count);
  for (long long j = 0; j < d.jump_count; ++j) {
    d.jump_diffusion.col(j) = jd[static_cast<std::size_t>(j)];
    d.marks.col(j) = mk[static_cast<std::size_t>(j)];
  }
  return d;
}

}  // namespace mppi_jump::test
