#pragma once
// A user's model in the templated form (mppi_jump/system.hpp), compiled into batched kernels
// by mppi_jump_add_batched_model() (tests/crosscheck/CMakeLists.txt) exactly as an installed
// package's user would. No includes: the function compiles it for AVX2 and AVX-512.
// A pendulum on a cart: θ, θ̇ and the cart's position x, controls (torque, cart speed, a
// second torque through sin θ); three channels enter θ̈ (so a row of G sums three columns,
// where the order of the sum matters), a wall clamps x (the projection) and costs a penalty
// (a select), sin and cos come from S.
namespace mppi_jump_test {

struct CartPendulumParameters {
  double length = 0.8, gravity = 9.7, damping = 0.3, inertia = 0.6, coupling = 0.45;
  double weight_angle = 5.0, weight_rate = 0.4, weight_position = 0.7;
  double wall = 0.6, wall_penalty = 40.0, terminal_weight = 3.0;
};

template <class S>
struct CartPendulumModel {
  using T = typename S::Real;
  using Parameters = CartPendulumParameters;
  static constexpr int n = 3, m = 3;
  static constexpr bool control_pattern[n * m] = {false, true, false, false, true, true, false, true, false};
  Parameters p;
  struct Local {
    T s, c;
  };
  void prepare(const T* x, Local& l) const { S::sincos(x[0], l.s, l.c); }
  void drift(const T* x, const Local& l, T* f) const {
    f[0] = x[1];
    f[1] = -(p.gravity / p.length) * l.s - p.damping * x[1];
    f[2] = -0.2 * x[2];
  }
  void control_matrix(const T*, const Local& l, T* G) const {
    G[1] = S::constant(1.0 / p.inertia);
    G[n + 1] = p.coupling * l.c / p.length;
    G[n + 2] = S::constant(1.0);
    G[2 * n + 1] = 0.3 * l.s;
  }
  T state_cost(const T* x, const Local& l) const {
    const T down = 1.0 - l.c;
    const T total = (p.weight_angle * down * down + p.weight_rate * x[1] * x[1]) + p.weight_position * x[2] * x[2];
    return S::select(x[2] > p.wall, total + p.wall_penalty, total);
  }
  T terminal_cost(const T* x) const {
    Local l;
    prepare(x, l);
    return p.terminal_weight * state_cost(x, l);
  }
  void normalize_state(T* x) const { x[2] = S::select(x[2] > p.wall, S::constant(p.wall), x[2]); }
};

}  // namespace mppi_jump_test
