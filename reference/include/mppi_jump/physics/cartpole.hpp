#pragma once
/// The cart pole's physics, written once for every scalar type: f and G of Eq. (4), the state
/// cost q of Eq. (3) and φ of Eq. (1), as a template on the scalar primitives S (the templated
/// form of mppi_jump/system.hpp). reference/src/cartpole.cpp instantiates it on double
/// (physics/reference_scalar.hpp), optimized/'s kernels on SIMD lanes, so both run the same
/// operations in the same order by construction. No includes: the kernel translation units,
/// compiled for AVX2 and AVX-512, include this header and must not see Eigen or standard-
/// library templates.
namespace mppi_jump {

/// The cart pole's parameters (mppi_jump/cartpole.hpp): one plain list, read by the reference
/// and by the kernels alike.
struct CartPoleParameters {
  double cart_mass = 1.0;    ///< m_c [kg]
  double pole_mass = 1.0;    ///< m_p [kg], a point mass
  double pole_length = 1.0;  ///< l [m]
  double gravity = 9.81;     ///< g [m/s²]
  double force_limit = 5.0;  ///< |F| ≤ limit [N]
  /// Swing-up cost q = w_x x² + w_v ẋ² + w_θ (1 + cos θ)² + w_ω θ̇² (Georgia Tech MPPI form).
  double weight_position = 1.0;
  double weight_velocity = 1.0;
  double weight_angle = 500.0;
  double weight_angular_velocity = 1.0;
  double terminal_weight = 0.0;  ///< φ = terminal_weight · q(x_N)
  /// Task: upright within this angle [rad] through the final `success_window` seconds.
  double success_angle = 0.3;
  double success_window = 1.0;
};

namespace physics {

/// State [x, ẋ, θ, θ̇], control F; noise through the force channel (B = H = G).
template <class S>
struct CartPoleModel {
  using T = typename S::Real;
  static constexpr int n = 4, m = 1;
  /// Entries of G (column-major) a batched kernel multiplies: all of them, zeros included,
  /// as Eigen's dense product does.
  static constexpr bool control_pattern[n * m] = {true, true, true, true};

  using Parameters = CartPoleParameters;
  Parameters p;

  /// What f, G and q share at one state: sin θ and cos θ (one argument reduction).
  struct Local {
    T s, c;
  };
  void prepare(const T* x, Local& local) const { S::sincos(x[2], local.s, local.c); }

  // f(x) of Eq. (4): the accelerations with F = 0
  void drift(const T* x, const Local& local, T* f) const {
    const T s = local.s, c = local.c, w = x[3];
    const T d = p.cart_mass + p.pole_mass * s * s;
    f[0] = x[1];
    f[1] = p.pole_mass * s * (p.pole_length * w * w + p.gravity * c) / d;
    f[2] = w;
    f[3] = (-p.pole_mass * p.pole_length * w * w * c * s - (p.cart_mass + p.pole_mass) * p.gravity * s) /
           (p.pole_length * d);
  }

  // G(x) of Eq. (4): how the force enters the accelerations (n x m, column-major)
  void control_matrix(const T*, const Local& local, T* G) const {
    const T s = local.s, c = local.c;
    const T d = p.cart_mass + p.pole_mass * s * s;
    G[0] = S::constant(0.0);
    G[1] = 1.0 / d;
    G[2] = S::constant(0.0);
    G[3] = -c / (p.pole_length * d);
  }

  // q(x) of Eq. (3); 1 + cos θ is 0 upright, 2 hanging
  T state_cost(const T* x, const Local& local) const {
    const T up = 1.0 + local.c;
    return p.weight_position * x[0] * x[0] + p.weight_velocity * x[1] * x[1] + p.weight_angle * up * up +
           p.weight_angular_velocity * x[3] * x[3];
  }

  // φ(x) of Eq. (1)
  T terminal_cost(const T* x) const {
    Local local;
    prepare(x, local);
    return p.terminal_weight * state_cost(x, local);
  }

  /// No projection after a step.
  void normalize_state(T*) const {}
};

}  // namespace physics
}  // namespace mppi_jump
