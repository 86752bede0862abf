#include "mppi_jump_test/closed_form.hpp"

#include "mppi_jump_test/fixtures.hpp"

#include <cmath>
#include <stdexcept>

namespace mppi_jump::test {
namespace {

struct Branch {
  double log_z;  // ln π_b + ln Z_b
  Vector mean;
  Matrix covariance;  // P_b⁻¹
};

double log_det_spd(const Matrix& m) {
  const Eigen::LLT<Matrix> llt(m);
  if (llt.info() != Eigen::Success) throw std::runtime_error("closed form: matrix not positive definite");
  double s = 0;
  for (Eigen::Index i = 0; i < m.rows(); ++i) s += 2.0 * std::log(llt.matrixL()(i, i));
  return s;
}

// ∫ N(δ; 0, Σ_b) exp(f (−½δᵀAδ − gᵀδ − h)) dδ and the tilted Gaussian's moments.
Branch integrate(double log_pi, const Matrix& sigma_b, const Matrix& A, const Vector& g, double h,
                 double f) {
  const Matrix precision = sigma_b.inverse() + f * A;
  const Matrix cov = precision.inverse();
  const Vector k = -f * g;
  Branch b;
  b.mean = cov * k;
  b.covariance = cov;
  b.log_z = log_pi - 0.5 * (log_det_spd(sigma_b) + log_det_spd(precision)) + 0.5 * k.dot(b.mean) - f * h;
  return b;
}

}  // namespace

ExpectedUpdate expected_one_step(const OneStepProblem& p, UpdateLaw law) {
  const Eigen::Index n = p.G.rows();
  const Matrix sd_inv = p.sigma_d.inverse();
  const Matrix M = p.G * p.dt;
  const Vector b = p.x0 + (p.A * p.x0 + p.G * p.u) * p.dt;
  const Matrix W = p.Q_final / p.lambda;
  Matrix A = M.transpose() * W * M;
  Vector g = M.transpose() * W * b;
  double h = 0.5 * b.dot(W * b);
  if (law == UpdateLaw::importance_sampling) {
    A += (1.0 - 1.0 / p.exploration) * p.dt * sd_inv;
    g += p.dt * sd_inv * p.u;
    h += 0.5 * p.dt * p.u.dot(sd_inv * p.u);
  }
  const double s = jump_scale(p.scaling, p.dt);
  const Matrix sigma0 = p.exploration * p.sigma_d / p.dt;  // δ_ε
  const Matrix sigma_jump = s * s / (p.dt * p.dt) * p.sigma_j;  // j = s ε_J / Δt
  struct Prior {
    double log_pi;
    Matrix sigma, A;
    Vector g;
  };
  std::vector<Prior> branches;
  branches.push_back({std::log1p(-p.nu_dt), sigma0, A, g});
  if (p.nu_dt > 0) {
    if (p.importance_noise == ImportanceNoise::combined) {
      // δ = δ_ε + j: the weight and the average both see the sum only.
      branches.push_back({std::log(p.nu_dt), sigma0 + sigma_jump, A, g});
    } else {
      // z = (δ_ε, j): the state sees δ_ε + j, the importance terms and the average δ_ε only.
      const Matrix MWM = M.transpose() * W * M;
      const Vector MWb = M.transpose() * W * b;
      Matrix sigma_z = Matrix::Zero(2 * n, 2 * n), A_z(2 * n, 2 * n);
      sigma_z.topLeftCorner(n, n) = sigma0;
      sigma_z.bottomRightCorner(n, n) = sigma_jump;
      A_z << A, MWM, MWM, MWM;
      Vector g_z(2 * n);
      g_z << g, MWb;
      branches.push_back({std::log(p.nu_dt), sigma_z, A_z, g_z});
    }
  }

  std::vector<Branch> first, second;
  for (const auto& br : branches) {
    for (int f = 1; f <= 2; ++f) {
      Branch r = integrate(br.log_pi, br.sigma, br.A, br.g, h, static_cast<double>(f));
      // the tilted law of δ_ε is the marginal of the first n coordinates
      r.mean = Vector(r.mean.head(n));
      r.covariance = Matrix(r.covariance.topLeftCorner(n, n));
      (f == 1 ? first : second).push_back(r);
    }
  }
  double shift = -1e300;
  for (const auto& br : first) shift = std::max(shift, br.log_z);
  double z1 = 0;
  Vector mean = Vector::Zero(n);
  for (const auto& br : first) {
    const double w = std::exp(br.log_z - shift);
    z1 += w;
    mean += w * br.mean;
  }
  mean /= z1;
  // E[ω²(δ − μ̄)(δ − μ̄)ᵀ] / E[ω]² with both in units of exp(2 shift).
  Matrix v = Matrix::Zero(n, n);
  double z2 = 0;
  for (const auto& br : second) {
    const double w = std::exp(br.log_z - 2.0 * shift);
    const Vector d = br.mean - mean;
    v += w * (br.covariance + d * d.transpose());
    z2 += w;
  }
  ExpectedUpdate e;
  e.mean_shift = mean;
  e.asymptotic_covariance = v / (z1 * z1);
  e.ess_fraction = z1 * z1 / z2;
  return e;
}

Vector gaussian_posterior_control(const OneStepProblem& p) {
  const Matrix sd_inv = p.sigma_d.inverse();
  const Matrix M = p.G * p.dt;
  const Matrix W = p.Q_final / p.lambda;
  const Vector b0 = p.x0 + p.A * p.x0 * p.dt;
  return -(p.dt * sd_inv + M.transpose() * W * M).ldlt().solve(M.transpose() * W * b0);
}

double uncontrolled_expected_terminal_cost(const OneStepProblem& p, int horizon) {
  const Eigen::Index n = p.G.rows();
  const double s = jump_scale(p.scaling, p.dt);
  const Matrix phi = Matrix::Identity(n, n) + p.A * p.dt;
  const Matrix step = p.G * (p.sigma_d * p.dt + p.nu_dt * s * s * p.sigma_j) * p.G.transpose();
  Vector mean = p.x0;
  Matrix cov = Matrix::Zero(n, n);
  for (int i = 0; i < horizon; ++i) {  // x_{i+1} = Φ x_i + G(noise of step i)
    mean = phi * mean;
    cov = phi * cov * phi.transpose() + step;
  }
  return 0.5 * ((p.Q_final * cov).trace() + mean.dot(p.Q_final * mean));
}

double clt_chi_square(const Vector& estimate, const ExpectedUpdate& expected, double samples) {
  const Vector d = estimate - expected.mean_shift;
  return samples * d.dot(expected.asymptotic_covariance.ldlt().solve(d));
}

OneStepProblem two_state_problem() {
  OneStepProblem p;
  p.A.resize(2, 2);
  p.A << 0.0, 1.0, -1.0, -0.5;
  p.G.resize(2, 2);
  p.G << 1.0, 0.3, 0.0, 0.8;
  p.Q_final.resize(2, 2);
  p.Q_final << 4.0, 1.0, 1.0, 2.0;
  p.x0.resize(2);
  p.x0 << 1.0, -0.5;
  p.u = Vector::Zero(2);
  p.dt = 0.05;
  p.lambda = 1.0;
  p.sigma_d = sigma_d_of_dim(2);
  p.sigma_j = sigma_j_of_dim(2);
  return p;
}


}  // namespace mppi_jump::test
