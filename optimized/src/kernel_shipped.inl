// The shipped systems' rollouts and the test entry points of the kernels: included by
// kernel_<isa>.cpp after mppi_jump/optimized/detail/kernel.inl (which a user's batched model
// includes too, without this file: cmake/mppi_jump-batched.cmake).

// dx = (A x + G u) dt + B dw + H dP, q = ½ xᵀQx, φ = ½ xᵀQ_f x: the physics template of
// mppi_jump/physics/linear.hpp on Lanes (reference/src/linear.cpp runs it on double), in the
// Euler step of the reference's Eigen expressions (reference/src/dynamics.cpp):
//   x ← x + (A x + G u) Δt + B ε √Δt [+ H ε_J s]
struct LinearModel {
  physics::LinearModel<Lanes> physics;
  struct Cache {};
  void prepare(const vd*, Cache&) const {}
  vd state_cost(const vd* x, const Cache&) const { return physics.state_cost(x); }
  vd terminal_cost(const vd* x) const { return physics.terminal_cost(x); }
  void step(vd* x, const StepInputs& in, const Cache&) const {
    const int n = physics.p.n;
    vd u[kMaxChannels], next[kMaxDim];
    for (int j = 0; j < physics.p.m; ++j) u[j] = splat(in.u[j]);
    for (int i = 0; i < n; ++i) {
      const vd drift = physics.drift_row(x, i) + physics.control_row(u, i);
      vd increment = physics.diffusion_row(in.eps, i) * in.sqrt_dt;
      if (in.any_jump) increment = select(in.jump, increment + physics.jump_row(in.mark, i) * in.jump_scale, increment);
      next[i] = (x[i] + drift * in.dt) + increment;
    }
    for (int i = 0; i < n; ++i) x[i] = next[i];
  }
};

void rollouts(const KernelProblem& pr, const KernelOutput& out, int first, int count) {
  switch (pr.model) {
    case BatchedModel::cartpole: {
      using Model = ControlChannelModel<physics::CartPoleModel<Lanes>>;
      rollouts_of(Model{{*pr.cartpole}}, Model::n, Model::m, Model::p, Model::q, pr, out, first, count);
      break;
    }
    case BatchedModel::quadrotor: {
      using Model = ControlChannelModel<physics::QuadrotorModel<Lanes>>;
      rollouts_of(Model{{*pr.quadrotor}}, Model::n, Model::m, Model::p, Model::q, pr, out, first, count);
      break;
    }
    case BatchedModel::user:  // a user's model has kernels of its own (rollouts_of_physics)
      break;
    case BatchedModel::linear:
      rollouts_of(LinearModel{{{pr.n, pr.m, pr.p, pr.q, pr.A, pr.G, pr.B, pr.H, pr.Q, pr.Q_final}}}, pr.n, pr.m,
                  pr.p, pr.q, pr, out, first, count);
      break;
  }
}

// --- Test entry points (IsaKernels) -----------------------------------------------------------
void test_elementary(const double* x, int count, double* log_x, double* sin_x, double* cos_x) {
  for (int i = 0; i < count; i += W) {
    vd v = splat(1.0);
    for (int l = 0; l < W && i + l < count; ++l) v[l] = x[i + l];
    vd s, c;
    vsincos(v, s, c);
    const vd lg = vlog(v);
    for (int l = 0; l < W && i + l < count; ++l) {
      log_x[i + l] = lg[l];
      sin_x[i + l] = s[l];
      cos_x[i + l] = c[l];
    }
  }
}

double test_dot(const double* a, const double* b, int count) {
  vd va[kMaxDim], vb[kMaxDim];
  for (int k = 0; k < count; ++k) {
    va[k] = splat(a[k]);
    vb[k] = splat(b[k]);
  }
  return eigen_dot(va, vb, count)[W - 1];
}

double test_matvec_row(const double* A, int rows, int cols, int i, const double* v) {
  vd vv[kMaxDim];
  for (int k = 0; k < cols; ++k) vv[k] = splat(v[k]);
  return matvec_row(A, rows, cols, i, vv)[W - 1];
}

void test_philox(unsigned long long c0, unsigned long long c1, unsigned long long c2, unsigned long long c3,
                 unsigned long long k0, unsigned long long k1, int variant, unsigned long long* words) {
  vu lanes;
  for (int l = 0; l < W; ++l) lanes[l] = c1 + static_cast<unsigned long long>(l);
  const Block b = philox_samples(c0, lanes, c2, c3, k0, k1, variant);
  for (int w = 0; w < 4; ++w)
    for (int l = 0; l < W; ++l) words[w * W + l] = b.word[w][l];
}
