#pragma once
/// The quadrotor's physics, written once for every scalar type: f and G of Eq. (4), q of
/// Eq. (3), φ of Eq. (1) and the quaternion's renormalisation, as a template on the scalar
/// primitives S (the templated form of mppi_jump/system.hpp). reference/src/quadrotor.cpp
/// instantiates it on double, optimized/'s kernels on SIMD lanes: the same operations in the
/// same order by construction. No includes (the kernel translation units include it).
namespace mppi_jump::physics {

/// The parameters f, G, q and φ read: a plain list of doubles, made from
/// QuadrotorParameters (mppi_jump/quadrotor.hpp) by Quadrotor's constructor.
struct QuadrotorModelParameters {
  double mass = 1.0;           ///< m [kg]
  double time_constant = 0.25; ///< τ [s]
  double gravity = 9.81;       ///< g [m/s²]
  double target[3] = {4.0, 4.0, 2.0};  ///< p* [m]
  double weight_position = 400.0, weight_velocity = 150.0, weight_attitude = 15.0, weight_rate = 5.0;
  double floor_penalty = 1.0e4;  ///< added to q while z < 0
  double terminal_weight = 0.0;  ///< φ = terminal_weight · q(x_N)
};

/// State (13): position p, velocity v, attitude q = (w, x, y, z), body rates ω; controls (4):
/// the rates u_ω and the thrust from hover u_T; noise through the control channels (B = H = G).
template <class S>
struct QuadrotorModel {
  using T = typename S::Real;
  static constexpr int n = 13, m = 4;
  enum : int { P = 0, V = 3, Q = 6, W = 10 };  // layout of the state
  /// The non-zero entries of G (column-major): ω̇ from the rates, v̇ from the thrust. A batched
  /// kernel multiplies only these; the others are exact zeros.
  static constexpr bool control_pattern[n * m] = {
      // u_ωx: ω̇x
      false, false, false, false, false, false, false, false, false, false, true, false, false,
      // u_ωy: ω̇y
      false, false, false, false, false, false, false, false, false, false, false, true, false,
      // u_ωz: ω̇z
      false, false, false, false, false, false, false, false, false, false, false, false, true,
      // u_T: v̇
      false, false, false, true, true, true, false, false, false, false, false, false, false};

  using Parameters = QuadrotorModelParameters;
  Parameters p;

  /// What f and G share at one state: R(q) e₃, the body z axis in the world frame.
  struct Local {
    T body_z[3];
  };
  void prepare(const T* x, Local& local) const {
    const T w = x[Q], qx = x[Q + 1], qy = x[Q + 2], qz = x[Q + 3];
    local.body_z[0] = 2.0 * (qx * qz + w * qy);
    local.body_z[1] = 2.0 * (qy * qz - w * qx);
    local.body_z[2] = 1.0 - 2.0 * (qx * qx + qy * qy);
  }

  // f(x) of Eq. (4): ṗ = v, v̇ = g (R(q) e₃ − e₃) (hover thrust), q̇ = ½ q ⊗ (0, ω), ω̇ = −ω/τ
  void drift(const T* x, const Local& local, T* f) const {
    const T w = x[Q], qx = x[Q + 1], qy = x[Q + 2], qz = x[Q + 3];
    const T a = x[W], b = x[W + 1], c = x[W + 2];
    const double g = p.gravity;
    for (int i = 0; i < 3; ++i) f[P + i] = x[V + i];
    f[V] = g * (local.body_z[0] - 0.0);
    f[V + 1] = g * (local.body_z[1] - 0.0);
    f[V + 2] = g * (local.body_z[2] - 1.0);
    // Hamilton product q ⊗ (0, ω)
    f[Q] = 0.5 * (-qx * a - qy * b - qz * c);
    f[Q + 1] = 0.5 * (w * a + qy * c - qz * b);
    f[Q + 2] = 0.5 * (w * b + qz * a - qx * c);
    f[Q + 3] = 0.5 * (w * c + qx * b - qy * a);
    f[W] = -a / p.time_constant;
    f[W + 1] = -b / p.time_constant;
    f[W + 2] = -c / p.time_constant;
  }

  // G(x) of Eq. (4): rates through ω̇ = u_ω/τ, thrust through v̇ = (u_T/m) R(q) e₃. Writes the
  // entries of control_pattern only; the caller's G is zero elsewhere.
  void control_matrix(const T*, const Local& local, T* G) const {
    const T rate_gain = S::constant(1.0 / p.time_constant);
    for (int i = 0; i < 3; ++i) {
      G[(W + i) + i * n] = rate_gain;
      G[(V + i) + 3 * n] = local.body_z[i] / p.mass;
    }
  }

  // q(x) of Eq. (3): w_p |p − p*|² + w_v |v|² + w_q |q_vec|² + w_ω |ω|², + the floor penalty
  // below z = 0 (each |·|² summed left to right, as Eigen's fixed-size-3 squaredNorm)
  T state_cost(const T* x, const Local&) const { return cost(x); }

  // φ(x) of Eq. (1)
  T terminal_cost(const T* x) const { return p.terminal_weight * cost(x); }

  // The projection after every Euler step: q ← q / |q| where |q| > 0 (|q|² summed as Eigen's
  // fixed-size-4 norm: (q0² + q2²) + (q1² + q3²))
  void normalize_state(T* x) const {
    const T norm = S::sqrt((x[Q] * x[Q] + x[Q + 2] * x[Q + 2]) + (x[Q + 1] * x[Q + 1] + x[Q + 3] * x[Q + 3]));
    for (int i = Q; i < Q + 4; ++i) x[i] = S::select(norm > 0.0, x[i] / norm, x[i]);
  }

 private:
  T cost(const T* x) const {
    const T d0 = x[P] - p.target[0], d1 = x[P + 1] - p.target[1], d2 = x[P + 2] - p.target[2];
    const T position = (d0 * d0 + d1 * d1) + d2 * d2;
    const T velocity = (x[V] * x[V] + x[V + 1] * x[V + 1]) + x[V + 2] * x[V + 2];
    const T attitude = (x[Q + 1] * x[Q + 1] + x[Q + 2] * x[Q + 2]) + x[Q + 3] * x[Q + 3];
    const T rate = (x[W] * x[W] + x[W + 1] * x[W + 1]) + x[W + 2] * x[W + 2];
    const T total = ((p.weight_position * position + p.weight_velocity * velocity) + p.weight_attitude * attitude) +
                    p.weight_rate * rate;
    return S::select(x[P + 2] < 0.0, total + p.floor_penalty, total);
  }
};

}  // namespace mppi_jump::physics
