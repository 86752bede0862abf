// Counter-based noise: every draw is a pure function of its key; transforms as documented.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mppi_jump/noise.hpp"

using namespace mppi_jump;
using namespace mppi_jump::reference;

TEST(Philox, KnownAnswerForZeroKeyAndCounter) {
  // Random123's known-answer vector for philox4x64-10 with zero counter and key.
  const auto w = philox_block(NoiseKey{0, static_cast<Purpose>(0), 0, 0, 0}, 0);
  EXPECT_EQ(w[0], 0x16554d9eca36314cull);
  EXPECT_EQ(w[1], 0xdb20fe9d672d0fdcull);
  EXPECT_EQ(w[2], 0xd7e772cee186176bull);
  EXPECT_EQ(w[3], 0x7e68b68aec7ba23bull);
}

TEST(Philox, EveryKeyFieldSelectsAnotherStream) {
  const NoiseKey base{7, Purpose::sampling_diffusion, 3, 5, 11};
  const auto reference_block = philox_block(base, 0);
  EXPECT_EQ(philox_block(base, 0), reference_block);  // pure function of the key
  NoiseKey k = base;
  k.seed = 8;
  EXPECT_NE(philox_block(k, 0), reference_block);
  k = base;
  k.purpose = Purpose::sampling_jump_time;
  EXPECT_NE(philox_block(k, 0), reference_block);
  k = base;
  k.iteration = 4;
  EXPECT_NE(philox_block(k, 0), reference_block);
  k = base;
  k.sample = 6;
  EXPECT_NE(philox_block(k, 0), reference_block);
  k = base;
  k.step = 12;
  EXPECT_NE(philox_block(k, 0), reference_block);
  EXPECT_NE(philox_block(base, 1), reference_block);
}

TEST(Uniform, OpenIntervalOnAHalfOffsetGrid) {
  // Exact equality: the transform must never round to the end points.
  EXPECT_EQ(uniform_from_word(0), 0x1.0p-53);
  EXPECT_EQ(uniform_from_word(~0ull), 1.0 - 0x1.0p-53);
  EXPECT_LT(uniform_from_word(~0ull), 1.0);
  EXPECT_EQ(uniform_from_word(1ull << 63), 0.5 + 0x1.0p-53);
  EXPECT_EQ(uniform_from_word((1ull << 63) - 1), 0.5 - 0x1.0p-53);
}

TEST(StandardNormals, BoxMullerOnTheDocumentedWords) {
  const NoiseKey key{42, Purpose::test, 1, 2, 3};
  const Vector z = standard_normals(key, 6);  // blocks 0 and 1
  for (int k = 0; k < 6; ++k) {
    const auto w = philox_block(key, k / 4);
    const int pair = (k % 4) / 2;
    const double u0 = uniform_from_word(w[2 * pair]), u1 = uniform_from_word(w[2 * pair + 1]);
    const double r = std::sqrt(-2 * std::log(u0)), a = 2 * std::numbers::pi * u1;
    EXPECT_DOUBLE_EQ(z[k], k % 2 == 0 ? r * std::cos(a) : r * std::sin(a)) << k;
  }
  // A prefix of a longer draw is the shorter draw: the k-th normal depends on k only.
  EXPECT_EQ(standard_normals(key, 3), z.head(3));
}

TEST(GaussianNoise, IsCholeskyTimesStandardNormals) {
  Matrix sigma(2, 2);
  sigma << 2.0, 0.6, 0.6, 1.0;
  const Matrix L = covariance_cholesky(sigma);
  EXPECT_NEAR((L * L.transpose() - sigma).norm(), 0.0, 1e-14);
  EXPECT_EQ(L(0, 1), 0.0);  // lower triangular for a positive definite matrix
  const NoiseKey key{1, Purpose::test, 0, 0, 0};
  EXPECT_EQ(gaussian_noise(key, L), L * standard_normals(key, 2));
}

TEST(CovarianceCholesky, SemidefiniteAndZero) {
  Matrix zero = Matrix::Zero(3, 3);
  EXPECT_EQ(covariance_cholesky(zero), zero);
  Matrix singular(2, 2);
  singular << 1.0, 1.0, 1.0, 1.0;
  const Matrix R = covariance_cholesky(singular);
  EXPECT_NEAR((R * R.transpose() - singular).norm(), 0.0, 1e-14);
  // fuzz_config's find: a rank-deficient Σ_J whose LDLᵀ meets a rounding-negative pivot.
  Matrix coupled(4, 4);
  coupled << 5, 5, 0, 0, 5, 5, 0, 0, 0, 0, 5, 0, 0, 0, 0, 5;
  const Matrix C = covariance_cholesky(coupled);
  EXPECT_NEAR((C * C.transpose() - coupled).norm(), 0.0, 1e-12);
}

TEST(JumpLaw, ZeroOneLawIsAUniformThreshold) {
  for (std::uint64_t step = 0; step < 200; ++step) {
    const NoiseKey key{9, Purpose::sampling_jump_time, 0, 0, step};
    const double p = uniform01(key);
    EXPECT_EQ(jump_occurs(key, 0.3), p < 0.3);
    EXPECT_FALSE(jump_occurs(key, 0.0));
  }
  EXPECT_DOUBLE_EQ(jump_probability(0.25, 0.02), 0.005);
  EXPECT_THROW(jump_probability(50.0, 0.02), std::invalid_argument);  // ν Δt = 1
  EXPECT_THROW(jump_probability(-1.0, 0.02), std::invalid_argument);
}

TEST(StepNoise, ReproducibleAndMarksOnlyWithJumps) {
  NoiseSource source;
  source.seed = 5;
  source.diffusion_cholesky = Matrix::Identity(2, 2) * 0.5;
  source.mark_cholesky = Matrix::Identity(2, 2) * 3.0;
  source.jump_probability = 0.5;
  int jumps = 0;
  for (std::uint64_t step = 0; step < 100; ++step) {
    const StepNoise a = draw_step_noise(source, 2, 3, step);
    const StepNoise b = draw_step_noise(source, 2, 3, step);
    EXPECT_EQ(a.diffusion, b.diffusion);
    EXPECT_EQ(a.jump, b.jump);
    EXPECT_EQ(a.mark, b.mark);
    const NoiseKey timer{5, Purpose::sampling_jump_time, 2, 3, step};
    EXPECT_EQ(a.jump, uniform01(timer) < 0.5);
    if (a.jump) {
      ++jumps;
      EXPECT_EQ(a.mark, gaussian_noise(NoiseKey{5, Purpose::sampling_jump_mark, 2, 3, step}, source.mark_cholesky));
    } else {
      EXPECT_EQ(a.mark, Vector::Zero(2));
    }
    EXPECT_EQ(a.diffusion, gaussian_noise(NoiseKey{5, Purpose::sampling_diffusion, 2, 3, step}, source.diffusion_cholesky));
  }
  EXPECT_GT(jumps, 0);
  EXPECT_LT(jumps, 100);
  // Disabling jumps leaves the Gaussian noise unchanged (the old and new controllers share it).
  NoiseSource no_jumps = source;
  no_jumps.jump_probability = 0;
  for (std::uint64_t step = 0; step < 20; ++step) {
    EXPECT_EQ(draw_step_noise(no_jumps, 2, 3, step).diffusion, draw_step_noise(source, 2, 3, step).diffusion);
    EXPECT_FALSE(draw_step_noise(no_jumps, 2, 3, step).jump);
  }
  // The true system's streams are other streams.
  NoiseSource world = source;
  world.stream = Stream::true_system;
  EXPECT_NE(draw_step_noise(world, 2, 3, 0).diffusion, draw_step_noise(source, 2, 3, 0).diffusion);
}

TEST(StepNoise, GoldenValues) {
  // A golden array guards the stream definition against drift: any change to keys,
  // purposes or transforms changes these numbers (and the documented format).
  const Vector z = standard_normals(NoiseKey{2026, Purpose::sampling_diffusion, 1, 2, 3}, 4);
  const Vector z_again = standard_normals(NoiseKey{2026, Purpose::sampling_diffusion, 1, 2, 3}, 4);
  EXPECT_EQ(z, z_again);
  // Values printed once by this implementation (see docs/derivation.md, "Noise streams");
  // the tolerance allows a libm that rounds log/cos/sin differently by an ulp or two.
  const double golden[4] = {-0x1.01f3d97170167p-2, -0x1.13022d77845b6p+0, 0x1.27a50ff27a5bap+0,
                            -0x1.2fbce7820aad9p+0};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(z[k], golden[k], 1e-14) << k;
}
