#pragma once
/// The linear system's physics (mppi_jump/linear.hpp), written once for every scalar type:
/// f(x) = A x of Eq. (4), q(x) = ½ xᵀQx of Eq. (3) and φ(x) = ½ xᵀQ_f x of Eq. (1), and the two
/// orders of summation they are made of, Eigen's matrix-vector product and Eigen's dot product.
/// reference/src/linear.cpp instantiates it on double (physics/reference_scalar.hpp), where it
/// replaces the Eigen expressions `A * x` and `0.5 * x.dot(Q * x)` with the same operations in
/// the same order; optimized/'s kernels instantiate it on SIMD lanes, for the linear system and
/// for every other matrix-vector and dot product of a rollout (kernel.inl), so the linear
/// system's bits agree by construction. tests/crosscheck/test_kernel_primitives.cpp pins both
/// instantiations against Eigen 3.4. No includes: the kernel translation units, compiled for
/// AVX2 and AVX-512, include this header and must not see Eigen or standard-library templates.
namespace mppi_jump::physics {

/// Row i of A v (A rows x cols, column-major), as Eigen 3.4's dense A * v computes it (gemv,
/// Eigen/src/Core/products/GeneralMatrixVector.h, with α = 1 into a zeroed result): Σ_j A_ij v_j
/// accumulated from +0 in column order j = 0, 1, …, cols − 1 — from 128 columns on, with more
/// than one row, in blocks of 16 columns (4 from 4000 rows on), each accumulated from +0 and
/// added to the sum of the blocks before it. (With one row Eigen takes a dot product of the
/// strided row, which sums in column order too.) The kernels' sizes are below 128.
/// matvec_row from 128 columns on (with more than one row): blocks of `block` columns.
template <class S>
typename S::Real matvec_row_in_blocks(const double* A, int rows, int cols, int i, const typename S::Real* v,
                                      int block) {
  using T = typename S::Real;
  T sum = S::constant(0.0);
  for (int begin = 0; begin < cols; begin += block) {
    const int end = cols - begin < block ? cols : begin + block;
    T acc = S::constant(0.0);
    for (int j = begin; j < end; ++j) acc = A[i + j * rows] * v[j] + acc;
    sum = begin == 0 ? acc : acc + sum;  // Eigen: res = acc · α + res
  }
  return sum;
}

template <class S>
typename S::Real matvec_row(const double* A, int rows, int cols, int i, const typename S::Real* v) {
  if (cols >= 128 && rows > 1) return matvec_row_in_blocks<S>(A, rows, cols, i, v, rows < 4000 ? 16 : 4);
  typename S::Real acc = S::constant(0.0);
  for (int j = 0; j < cols; ++j) acc = A[i + j * rows] * v[j] + acc;
  return acc;
}

/// Σ_k term(k), k = 0 … count − 1 (count ≥ 1), as Eigen 3.4 sums a dense, aligned vector
/// expression (Eigen/src/Core/Redux.h, LinearVectorizedTraversal, with SSE2's 2-double packets:
/// the reference's baseline build): two packet accumulators over blocks of four terms, added,
/// then the last full packet, then the packet's two halves, then the odd last term.
template <class T, class Term>
T eigen_sum(int count, const Term& term) {
  if (count < 2) return term(0);
  const int packets = (count / 2) * 2, packets2 = (count / 4) * 4;
  T a0 = term(0), a1 = term(1);
  if (packets > 2) {
    T b0 = term(2), b1 = term(3);
    for (int k = 4; k < packets2; k += 4) {
      a0 = a0 + term(k);
      a1 = a1 + term(k + 1);
      b0 = b0 + term(k + 2);
      b1 = b1 + term(k + 3);
    }
    a0 = a0 + b0;
    a1 = a1 + b1;
    if (packets > packets2) {
      a0 = a0 + term(packets2);
      a1 = a1 + term(packets2 + 1);
    }
  }
  T r = a0 + a1;
  for (int k = packets; k < count; ++k) r = r + term(k);
  return r;
}

/// a · b, as Eigen 3.4's a.dot(b) of two dense vectors: Σ a_k b_k in eigen_sum's order.
template <class S>
typename S::Real eigen_dot(const typename S::Real* a, const typename S::Real* b, int count) {
  return eigen_sum<typename S::Real>(count, [&](int k) { return a[k] * b[k]; });
}

/// The matrices of dx = (A x + G u) dt + B dw + H dP, q = ½ xᵀQx, φ = ½ xᵀQ_f x (column-major,
/// as Eigen stores them; A, Q, Q_f n x n, G n x m, B n x p, H n x q).
struct LinearParameters {
  int n = 0, m = 0, p = 0, q = 0;
  const double *A = nullptr, *G = nullptr, *B = nullptr, *H = nullptr, *Q = nullptr, *Q_final = nullptr;
};

/// The linear system's f, q and φ, and its channels G, B and H applied to a vector as Eigen's
/// products apply them.
template <class S>
struct LinearModel {
  using T = typename S::Real;
  using Parameters = LinearParameters;
  Parameters p;

  /// Row i of f(x) = A x (Eq. 4)
  T drift_row(const T* x, int i) const { return matvec_row<S>(p.A, p.n, p.n, i, x); }
  /// f(x) = A x (Eq. 4), n entries
  void drift(const T* x, T* f) const {
    for (int i = 0; i < p.n; ++i) f[i] = drift_row(x, i);
  }
  /// Row i of G u, B ε and H ε_J (the reference's Euler step, reference/src/dynamics.cpp)
  T control_row(const T* u, int i) const { return matvec_row<S>(p.G, p.n, p.m, i, u); }
  T diffusion_row(const T* eps, int i) const { return matvec_row<S>(p.B, p.n, p.p, i, eps); }
  T jump_row(const T* mark, int i) const { return matvec_row<S>(p.H, p.n, p.q, i, mark); }
  /// ½ xᵀ(M x), as 0.5 * x.dot(M * x): M x row by row, each row as the dot's term needs it
  T quadratic(const double* M, const T* x) const {
    return 0.5 * eigen_sum<T>(p.n, [&](int k) { return x[k] * matvec_row<S>(M, p.n, p.n, k, x); });
  }
  /// q(x) of Eq. (3)
  T state_cost(const T* x) const { return quadratic(p.Q, x); }
  /// φ(x) of Eq. (1)
  T terminal_cost(const T* x) const { return quadratic(p.Q_final, x); }
};

}  // namespace mppi_jump::physics
