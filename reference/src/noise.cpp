#include "mppi_jump/noise.hpp"

#include <Random123/philox.h>

#include <cmath>
#include <numbers>

#include "mppi_jump/elementary.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump {

double jump_scale(JumpScaling scaling, double dt) {
  switch (scaling) {
    case JumpScaling::algorithm1: return std::sqrt(dt);
    case JumpScaling::sde: return 1.0;
    case JumpScaling::dt: return dt;
  }
  return std::sqrt(dt);  // not reached: every enumerator is handled above
}

Matrix covariance_cholesky(const Matrix& covariance) {
  // Positive definite: the ordinary lower Cholesky factor (the documented transform).
  Eigen::LLT<Matrix> llt(covariance);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  // Semi-definite (e.g. Σ_J = 0, or jumps in some channels only): a pivoted LDLᵀ square root
  // R = Pᵀ L D^{1/2}, with R Rᵀ = covariance.
  Eigen::LDLT<Matrix> ldlt(covariance);
  if (ldlt.info() == Eigen::Success) {
    const Vector d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
    Matrix root = Matrix(ldlt.matrixL()) * d.asDiagonal();
    return ldlt.transpositionsP().transpose() * root;
  }
  // LDLᵀ refuses a pivot that rounding left slightly negative (e.g. [[5, 5], [5, 5]], found by
  // fuzz_config); the covariance was already checked semidefinite, so take the symmetric root
  // R = V Λ^{1/2} (eigenvalues clamped at 0), R Rᵀ = covariance.
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(covariance);
  if (eigen.info() != Eigen::Success) throw NumericalError("covariance factorisation failed");
  return eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

namespace reference {

std::array<std::uint64_t, 4> philox_block(const NoiseKey& key, std::uint64_t block) {
  r123::Philox4x64 rng;
  const r123::Philox4x64::ctr_type counter = {{key.iteration, key.sample, key.step, block}};
  const r123::Philox4x64::key_type k = {{key.seed, static_cast<std::uint64_t>(key.purpose)}};
  const auto r = rng(counter, k);
  return {r.v[0], r.v[1], r.v[2], r.v[3]};
}

double uniform_from_word(std::uint64_t word) {
  // 52 bits plus one half is exact in a double (53 bits), so u never rounds to 0 or 1.
  return (static_cast<double>(word >> 12) + 0.5) * 0x1.0p-52;
}

double uniform01(const NoiseKey& key) { return uniform_from_word(philox_block(key, 0)[0]); }

Vector standard_normals(const NoiseKey& key, Eigen::Index count) {
  Vector z(count);
  for (Eigen::Index block = 0; 4 * block < count; ++block) {
    const auto w = philox_block(key, static_cast<std::uint64_t>(block));
    for (int pair = 0; pair < 2; ++pair) {
      const double u0 = uniform_from_word(w[2 * pair]);
      const double u1 = uniform_from_word(w[2 * pair + 1]);
      const double radius = std::sqrt(-2.0 * elementary::log(u0));
      const double angle = 2.0 * std::numbers::pi * u1;
      const elementary::SineCosine trig = elementary::sincos(angle);
      const Eigen::Index i = 4 * block + 2 * pair;
      if (i < count) z[i] = radius * trig.cos;
      if (i + 1 < count) z[i + 1] = radius * trig.sin;
    }
  }
  return z;
}

Vector gaussian_noise(const NoiseKey& key, const Matrix& cholesky_lower) {
  return cholesky_lower * standard_normals(key, cholesky_lower.cols());
}

double jump_probability(double jump_rate, double dt) {
  require_nonnegative("nu", jump_rate);
  require_positive("dt", dt);
  const double p = jump_rate * dt;
  if (!(p < 1.0))
    throw InvalidSetting("nu", "nu*dt must be < 1 for the zero-one jump law (got " +
                                   std::to_string(p) + ")");
  return p;
}

bool jump_occurs(const NoiseKey& key, double jump_probability) {
  return uniform01(key) < jump_probability;
}

StepNoise draw_step_noise(const NoiseSource& source, std::uint64_t iteration,
                          std::uint64_t sample, std::uint64_t step) {
  const bool sampling = source.stream == Stream::sampling;
  NoiseKey key{source.seed, sampling ? Purpose::sampling_diffusion : Purpose::true_diffusion,
               iteration, sample, step};
  StepNoise noise;
  noise.diffusion = gaussian_noise(key, source.diffusion_cholesky);
  key.purpose = sampling ? Purpose::sampling_jump_time : Purpose::true_jump_time;
  noise.jump = source.jump_probability > 0 && jump_occurs(key, source.jump_probability);
  if (noise.jump) {
    key.purpose = sampling ? Purpose::sampling_jump_mark : Purpose::true_jump_mark;
    noise.mark = gaussian_noise(key, source.mark_cholesky);
  } else {
    noise.mark = Vector::Zero(source.mark_cholesky.rows());
  }
  return noise;
}

}  // namespace reference
}  // namespace mppi_jump
