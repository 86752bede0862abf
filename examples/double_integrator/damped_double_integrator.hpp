#pragma once
// The damped double integrator's physics in the templated form (mppi_jump/system.hpp): f, G,
// q and φ written once, as a template on the scalar primitives S. main.cpp's system runs it on
// double (the reference); CMakeLists.txt's mppi_jump_add_batched_model() compiles it into the
// optimized/ batched SIMD kernels. No includes: the kernels are compiled for AVX2 and AVX-512
// and must not see Eigen or standard-library templates.
//
// x = (position, velocity), u = force; dx = (v, −b v + u) dt + G (dw + dP).
struct DampedDoubleIntegratorParameters {
  double damping = 0.5;          // b
  double weight_position = 100.0;
  double weight_velocity = 1.0;
  double terminal_weight = 10.0;  // φ = terminal_weight · q
};

template <class S>
struct DampedDoubleIntegratorModel {
  using T = typename S::Real;
  using Parameters = DampedDoubleIntegratorParameters;
  static constexpr int n = 2, m = 1;
  static constexpr bool control_pattern[n * m] = {false, true};  // G = (0, 1)ᵀ
  Parameters p;
  struct Local {};  // nothing shared between f, G and q
  void prepare(const T*, Local&) const {}
  void drift(const T* x, const Local&, T* f) const {
    f[0] = x[1];
    f[1] = -p.damping * x[1];
  }
  void control_matrix(const T*, const Local&, T* G) const { G[1] = S::constant(1.0); }
  // q: reach position 1 and stay
  T state_cost(const T* x, const Local&) const {
    return p.weight_position * (x[0] - 1.0) * (x[0] - 1.0) + p.weight_velocity * x[1] * x[1];
  }
  T terminal_cost(const T* x) const { return p.terminal_weight * state_cost(x, Local{}); }
  void normalize_state(T*) const {}
};
