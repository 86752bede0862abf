// The SIMD kernels' building blocks against what they stand for, for every instruction set
// this CPU has: SLEEF's vector functions against the scalar ones the reference calls, the
// Eigen summation orders the kernels reproduce against Eigen itself, and the lane-parallel
// Philox against Random123's. A change of SLEEF, Eigen or the build flags that would break
// the bit-identity of optimized/ fails here first, with the function named. One test per
// instruction set the kernels are built for; one this CPU lacks is skipped, by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "mppi_jump_test/bits.hpp"
#include "mppi_jump/optimized/detail/kernel_api.hpp"
#include "mppi_jump/elementary.hpp"
#include "mppi_jump/linear.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/physics/reference_scalar.hpp"

using namespace mppi_jump;
using optimized::detail::IsaKernels;

namespace {

const IsaKernels& kernels_named(const std::string& name) {
  if (name == "avx512") return optimized::detail::kernels_avx512();
  if (name == "avx2") return optimized::detail::kernels_avx2();
  return optimized::detail::kernels_sse2();
}

// The kernels of the parameter's instruction set; the test is skipped where the CPU lacks it.
class KernelPrimitives : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const std::vector<std::string> here = optimized::available_instruction_sets();
    if (std::find(here.begin(), here.end(), GetParam()) == here.end())
      GTEST_SKIP() << "this CPU lacks " << GetParam() << ": its kernels are not checked on this machine";
    k = &kernels_named(GetParam());
    ASSERT_EQ(k->name, GetParam());
  }
  const IsaKernels* k = nullptr;
};

using mppi_jump::test::same_bits;

}  // namespace

// 2·10⁶ arguments per instruction set: the Box–Muller range (0, 1) and 2π(0, 1), the cart
// pole's angles (|θ| up to 10⁴ rad), tiny and huge magnitudes.
TEST_P(KernelPrimitives, SleefVectorFunctionsEqualTheScalarOnes) {
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> unit(0.0, 1.0), angle(-1e4, 1e4), exponent(-300, 300);
  const int count = 2'000'000;
  std::vector<double> x(count), lg(count), s(count), c(count);
  for (int i = 0; i < count; ++i) {
    switch (i % 4) {
      case 0: x[i] = unit(rng); break;
      case 1: x[i] = 2.0 * 3.14159265358979323846 * unit(rng); break;
      case 2: x[i] = angle(rng); break;
      default: x[i] = std::pow(10.0, exponent(rng)); break;
    }
  }
  k->elementary(x.data(), count, lg.data(), s.data(), c.data());
  long bad_log = 0, bad_sin = 0, bad_cos = 0;
  for (int i = 0; i < count; ++i) {
    const elementary::SineCosine sc = elementary::sincos(x[i]);
    if (x[i] > 0) bad_log += !same_bits(lg[i], elementary::log(x[i]));  // log < 0: NaN, any payload
    bad_sin += !same_bits(s[i], sc.sin);
    bad_cos += !same_bits(c[i], sc.cos);
  }
  EXPECT_EQ(bad_log, 0);
  EXPECT_EQ(bad_sin, 0);
  EXPECT_EQ(bad_cos, 0);
}

TEST_P(KernelPrimitives, EigenOrdersOfDotAndMatrixVectorProducts) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-3, 3);
  for (int size = 1; size <= 13; ++size) {
    long bad_dot = 0, bad_row = 0, differs_from_sequential = 0;
    for (int trial = 0; trial < 4000; ++trial) {
      Vector a(size), b(size);
      for (int i = 0; i < size; ++i) {
        a[i] = d(rng);
        b[i] = d(rng);
      }
      const double eigen = a.dot(b);
      bad_dot += !same_bits(k->dot(a.data(), b.data(), size), eigen);
      double sequential = 0;
      for (int i = 0; i < size; ++i) sequential = a[i] * b[i] + sequential;
      differs_from_sequential += !same_bits(sequential, eigen);
      const int rows = 1 + trial % 5;
      Matrix A(rows, size);
      for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = d(rng);
      const Vector Ab = A * b;
      for (int i = 0; i < rows; ++i) bad_row += !same_bits(k->matvec_row(A.data(), rows, size, i, b.data()), Ab[i]);
    }
    EXPECT_EQ(bad_dot, 0) << "dot, size " << size;
    EXPECT_EQ(bad_row, 0) << "matrix-vector, columns " << size;
    // The orders are not trivially the same: from 4 terms on, Eigen's dot is not sequential.
    if (size >= 4) EXPECT_GT(differs_from_sequential, 0) << size;
  }
}

TEST_P(KernelPrimitives, PhiloxLanesEqualRandom123) {
  std::mt19937_64 rng(11);
  std::vector<unsigned long long> words(4 * static_cast<std::size_t>(k->lanes));
  for (int trial = 0; trial < 2000; ++trial) {
    const unsigned long long c0 = rng(), c1 = rng(), c2 = rng(), c3 = rng() % 4, k0 = rng(), k1 = rng() % 200;
    for (int variant : {4, 2}) {
      k->philox(c0, c1, c2, c3, k0, k1, variant, words.data());
      for (int lane = 0; lane < k->lanes; ++lane) {
        const NoiseKey key{k0, static_cast<Purpose>(k1), c0, c1 + static_cast<unsigned long long>(lane), c2};
        const auto expected = reference::philox_block(key, c3);
        for (int w = 0; w < (variant == 2 ? 2 : 4); ++w)
          ASSERT_EQ(words[w * k->lanes + lane], expected[w]) << "variant " << variant << " lane " << lane << " word " << w;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(InstructionSets, KernelPrimitives, ::testing::Values("sse2", "avx2", "avx512"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

// The physics template of the linear system (mppi_jump/physics/linear.hpp) on double, as the
// reference's LinearSystem runs it, against the Eigen expressions it replaced (`A * x`,
// `0.5 * x.dot(Q * x)`): the same bits for every size the reference takes (the kernels' up to
// 13, and beyond, where Eigen's gemv sums in column blocks), including ±0, ±∞ and NaN.
namespace {
bool same_bits_or_both_nan(double a, double b) { return same_bits(a, b, true); }
}  // namespace

TEST(LinearPhysicsOnDouble, MatrixVectorAndDotProductsInEigensOrder) {
  using S = physics::ReferenceScalar;
  std::mt19937_64 rng(20261219);
  std::uniform_real_distribution<double> d(-3, 3);
  struct Shape {
    int rows, cols, trials;
  };
  std::vector<Shape> shapes;
  for (int rows = 1; rows <= 6; ++rows)
    for (int cols = 1; cols <= 14; ++cols) shapes.push_back({rows, cols, 200});
  for (int size : {15, 31, 64, 127, 128, 129, 130, 200, 301}) {
    shapes.push_back({size, size, 4});
    shapes.push_back({3, size, 20});
    shapes.push_back({1, size, 20});
  }
  shapes.push_back({4001, 130, 1});  // Eigen's blocks of 4 columns from 4000 rows on
  for (const Shape& shape : shapes) {
    long bad_row = 0, bad_dot = 0;
    for (int trial = 0; trial < shape.trials; ++trial) {
      Matrix A(shape.rows, shape.cols);
      for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = d(rng);
      Vector v(shape.cols), w(shape.cols);
      for (int j = 0; j < shape.cols; ++j) {
        v[j] = d(rng);
        w[j] = d(rng);
      }
      if (trial % 4 == 1) v[trial % shape.cols] = -0.0;
      if (trial % 4 == 2) A(0, trial % shape.cols) = -0.0;
      const Vector Av = A * v;
      for (int i = 0; i < shape.rows; ++i)
        bad_row += !same_bits(physics::matvec_row<S>(A.data(), shape.rows, shape.cols, i, v.data()), Av[i]);
      bad_dot += !same_bits(physics::eigen_dot<S>(v.data(), w.data(), shape.cols), v.dot(w));
    }
    EXPECT_EQ(bad_row, 0) << shape.rows << " x " << shape.cols;
    EXPECT_EQ(bad_dot, 0) << "size " << shape.cols;
  }
}

TEST(LinearPhysicsOnDouble, TheLinearSystemsFunctionsAreEigensExpressions) {
  std::mt19937_64 rng(20261220);
  std::uniform_real_distribution<double> d(-2, 2);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (int n : {1, 2, 3, 4, 5, 6, 7, 9, 12, 13, 20, 130}) {
    LinearSystemMatrices m;
    m.A = Matrix(n, n);
    m.Q = Matrix(n, n);
    m.Q_final = Matrix(n, n);
    for (Matrix* M : {&m.A, &m.Q, &m.Q_final})
      for (Eigen::Index i = 0; i < M->size(); ++i) M->data()[i] = d(rng);
    m.B = m.G = m.H = Matrix::Identity(n, n);
    m.x0 = Vector::Zero(n);
    const LinearSystem system(m);
    long bad = 0;
    for (int trial = 0; trial < 300; ++trial) {
      Vector x(n);
      for (int i = 0; i < n; ++i) x[i] = d(rng);
      if (trial % 5 == 1) x[trial % n] = -0.0;
      if (trial % 5 == 2) x[trial % n] = trial % 2 ? inf : -inf;
      if (trial % 5 == 3) x[trial % n] = nan;
      if (trial % 5 == 4) x.setZero();
      const Vector f = system.drift(x), eigen_f = m.A * x;
      for (int i = 0; i < n; ++i) bad += !same_bits_or_both_nan(f[i], eigen_f[i]);
      bad += !same_bits_or_both_nan(system.state_cost(x), 0.5 * x.dot(m.Q * x));
      bad += !same_bits_or_both_nan(system.terminal_cost(x), 0.5 * x.dot(m.Q_final * x));
    }
    EXPECT_EQ(bad, 0) << "n " << n;
  }
}
