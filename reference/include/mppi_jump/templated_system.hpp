#pragma once
/// A ControlChannelSystem whose f, G, q, φ and projection are a physics template (the templated
/// form of mppi_jump/system.hpp) instantiated on double: derive from TemplatedSystem<YourModel>
/// and add name(), default_initial_state() and evaluate_task() (and limits, names if wanted).
/// The same template compiled for SIMD lanes gives optimized/ its batched kernel
/// (optimized::BatchedSystem, cmake/mppi_jump-batched.cmake).
#include "mppi_jump/physics/reference_scalar.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::physics {

template <template <class> class Model>
class TemplatedSystem : public ControlChannelSystem {
 public:
  using Physics = Model<ReferenceScalar>;
  using Parameters = typename Physics::Parameters;

  explicit TemplatedSystem(Parameters parameters = {}) : model_{parameters} {}
  const Parameters& parameters() const { return model_.p; }

  Eigen::Index state_dim() const override { return Physics::n; }
  Eigen::Index control_dim() const override { return Physics::m; }
  // f(x) of Eq. (4)
  Vector drift(const Vector& x) const override {
    typename Physics::Local local;
    model_.prepare(x.data(), local);
    Vector f(Physics::n);
    model_.drift(x.data(), local, f.data());
    return f;
  }
  // G(x) of Eq. (4): zero outside the template's control_pattern
  Matrix control_matrix(const Vector& x) const override {
    typename Physics::Local local;
    model_.prepare(x.data(), local);
    Matrix G = Matrix::Zero(Physics::n, Physics::m);
    model_.control_matrix(x.data(), local, G.data());
    return G;
  }
  // q(x) of Eq. (3)
  double state_cost(const Vector& x) const override {
    typename Physics::Local local;
    model_.prepare(x.data(), local);
    return model_.state_cost(x.data(), local);
  }
  // φ(x) of Eq. (1)
  double terminal_cost(const Vector& x) const override { return model_.terminal_cost(x.data()); }
  void normalize_state(Vector& x) const override { model_.normalize_state(x.data()); }

 private:
  Physics model_;
};

}  // namespace mppi_jump::physics
