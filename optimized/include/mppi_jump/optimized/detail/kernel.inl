// The batched rollout kernel, written once and compiled once per instruction set: included by
// optimized/src/kernel_<isa>.cpp (and by a user's model, cmake/mppi_jump-batched.cmake) inside
// an anonymous namespace within mppi_jump::optimized::detail, after the primitives of
// lanes_<isa>.inl
//   W (lanes), vd (W doubles), vu (W uint64), vm (W int64 mask), vsqrt, vmul32 (32x32->64 bit
//   products of the low halves), vlog, vsincos (SLEEF's deterministic cinz functions),
// and after kernel_api.hpp (at namespace scope), which brings the physics templates
// (mppi_jump/physics/: the shipped systems' f, G, q, φ and Eigen's orders of summation, written
// once for the reference and for these lanes) and the stream purposes and size limits
// (mppi_jump/streams_and_limits.hpp).
//
// What it changes against reference/ and why: SIMD lanes are samples (W rollouts advance in
// lock-step, structure of arrays), state and costs live in registers, nothing is allocated,
// and the constant matrices are applied without Eigen. What it keeps: every floating-point
// operation of the reference, in the reference's order, on every lane, so each lane's result
// is bit for bit the reference's rollout. The orders are Eigen's (baseline SSE2 build):
//   matrix x vector  Σ_j A_ij v_j summed j = 0, 1, ... from 0     (matvec_row below)
//   vector . vector  Eigen's two-lane tree                          (eigen_dot below)
// both the templates of mppi_jump/physics/linear.hpp on Lanes (the reference's linear system
// runs them on double), pinned against Eigen by tests/crosscheck/test_kernel_primitives.cpp.

constexpr unsigned long long kPhiloxM0 = 0xD2E7470EE14C6C93ull, kPhiloxM1 = 0xCA5A826395121157ull;
constexpr unsigned long long kPhiloxW0 = 0x9E3779B97F4A7C15ull, kPhiloxW1 = 0xBB67AE8584CAA73Bull;
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;  // as 2.0 * std::numbers::pi
constexpr int kMaxDim = batched_limits::max_state;          // mppi_jump/streams_and_limits.hpp
constexpr int kMaxChannels = batched_limits::max_channels;  // largest m, p, q
constexpr unsigned long long kSamplingDiffusion = static_cast<unsigned long long>(Purpose::sampling_diffusion);
constexpr unsigned long long kSamplingJumpTime = static_cast<unsigned long long>(Purpose::sampling_jump_time);
constexpr unsigned long long kSamplingJumpMark = static_cast<unsigned long long>(Purpose::sampling_jump_mark);

inline vd splat(double x) { return vd{} + x; }
inline vu splatu(unsigned long long x) { return vu{} + x; }
inline vd select(vm mask, vd yes, vd no) { return mask ? yes : no; }
inline bool any(vm mask) {
  long long r = 0;
  for (int l = 0; l < W; ++l) r |= mask[l];
  return r != 0;
}

// --- Philox4x64-10 (Random123), lane-parallel ------------------------------------------------
// hi and lo words of the 128-bit product a·M, from four 32x32-bit products.
inline void mulhilo(vu a, unsigned long long M, vu& hi, vu& lo) {
  const vu low32 = splatu(0xFFFFFFFFull);
  const vu m_lo = splatu(M & 0xFFFFFFFFull), m_hi = splatu(M >> 32);
  const vu a_hi = a >> 32;
  const vu ll = vmul32(a, m_lo), lh = vmul32(a, m_hi), hl = vmul32(a_hi, m_lo), hh = vmul32(a_hi, m_hi);
  const vu cross = (ll >> 32) + (lh & low32) + hl;
  hi = hh + (lh >> 32) + (cross >> 32);
  lo = (cross << 32) | (ll & low32);
}

struct Block {
  vu word[4];
};

inline void mulhilo_scalar(unsigned long long a, unsigned long long M, unsigned long long& hi, unsigned long long& lo) {
  const unsigned __int128 product = static_cast<unsigned __int128>(a) * M;
  hi = static_cast<unsigned long long>(product >> 64);
  lo = static_cast<unsigned long long>(product);
}

// Philox4x64-10 (the reference's philox_block) for the counters {iteration, sample_l, step,
// block} of the W lanes, key {k0, k1}, where only
// the sample differs between lanes: the parts of rounds 1-3 that do not depend on the sample
// are computed once, in scalar (4 of the 20 lane-parallel 128-bit products saved). With
// `words` = 2 only words 0 and 1 are produced (they need half of round 10's products).
inline Block philox_samples(unsigned long long iteration, vu sample, unsigned long long step,
                            unsigned long long block, unsigned long long k0, unsigned long long k1, int words) {
  unsigned long long hi0, lo0, hi1, lo1;
  // Round 1: c0, c2, c3 are the same in every lane.
  mulhilo_scalar(iteration, kPhiloxM0, hi0, lo0);
  mulhilo_scalar(step, kPhiloxM1, hi1, lo1);
  vu c0 = sample ^ (hi1 ^ k0);
  unsigned long long c1 = lo1, c2 = hi0 ^ block ^ k1, c3 = lo0;
  // Round 2: c1, c2, c3 uniform.
  k0 += kPhiloxW0;
  k1 += kPhiloxW1;
  vu vhi0, vlo0;
  mulhilo(c0, kPhiloxM0, vhi0, vlo0);
  mulhilo_scalar(c2, kPhiloxM1, hi1, lo1);
  const unsigned long long u0 = hi1 ^ c1 ^ k0, u1 = lo1;
  vu v2 = vhi0 ^ c3 ^ k1, v3 = vlo0;
  // Round 3: c0, c1 uniform.
  k0 += kPhiloxW0;
  k1 += kPhiloxW1;
  mulhilo_scalar(u0, kPhiloxM0, hi0, lo0);
  vu vhi1, vlo1;
  mulhilo(v2, kPhiloxM1, vhi1, vlo1);
  vu r0 = vhi1 ^ u1 ^ k0, r1 = vlo1, r2 = v3 ^ (hi0 ^ k1), r3 = splatu(lo0);
  // Rounds 4-10 in full, round 10 in half when only words 0 and 1 are wanted.
  for (int round = 3; round < 10; ++round) {
    k0 += kPhiloxW0;
    k1 += kPhiloxW1;
    vu h0, l0, h1, l1;
    mulhilo(r2, kPhiloxM1, h1, l1);
    if (round == 9 && words <= 2) {
      r0 = h1 ^ r1 ^ k0;
      r1 = l1;
      break;
    }
    mulhilo(r0, kPhiloxM0, h0, l0);
    const vu n0 = h1 ^ r1 ^ k0, n2 = h0 ^ r3 ^ k1;
    r0 = n0;
    r1 = l1;
    r2 = n2;
    r3 = l0;
  }
  return {{r0, r1, r2, r3}};
}

// ((w >> 12) + 0.5) · 2⁻⁵², exactly as reference::uniform_from_word: the 52-bit integer is
// made a double by the exponent trick (exact), then the same two exact operations.
inline vd uniform_from_word(vu w) {
  const vu bits = (w >> 12) | 0x4330000000000000ull;  // 2⁵² + (w >> 12)
  const vd integer = (vd)bits - 0x1.0p52;
  return (integer + 0.5) * 0x1.0p-52;
}

// The `count` standard normals of one key (reference::standard_normals): Box–Muller pairs.
inline void standard_normals(unsigned long long iteration, vu sample, unsigned long long step,
                             unsigned long long seed, unsigned long long purpose, int count, vd* z) {
  for (int block = 0; 4 * block < count; ++block) {
    const int words = count - 4 * block >= 3 ? 4 : 2;
    const Block w = philox_samples(iteration, sample, step, static_cast<unsigned long long>(block), seed, purpose, words);
    for (int pair = 0; pair < 2; ++pair) {
      const int i = 4 * block + 2 * pair;
      if (i >= count) break;
      const vd radius = vsqrt(-2.0 * vlog(uniform_from_word(w.word[2 * pair])));
      const vd angle = kTwoPi * uniform_from_word(w.word[2 * pair + 1]);
      vd sine, cosine;
      vsincos(angle, sine, cosine);
      z[i] = radius * cosine;
      if (i + 1 < count) z[i + 1] = radius * sine;
    }
  }
}

// --- Eigen's orders ----------------------------------------------------------------------------
// The scalar primitives of the physics templates (mppi_jump/physics/reference_scalar.hpp says
// what each must do) on W lanes. Lanes lives in this translation unit's anonymous namespace,
// so every physics instantiation on it has internal linkage: code built for AVX can never be
// merged with the reference's instantiation on double.
struct Lanes {
  using Real = vd;
  static vd constant(double c) { return splat(c); }
  static void sincos(vd x, vd& s, vd& c) { vsincos(x, s, c); }
  static vd sqrt(vd x) { return vsqrt(x); }
  static vd select(vm condition, vd yes, vd no) { return condition ? yes : no; }
};

// Row i of A v (A rows x cols, column-major): Eigen's gemv accumulates from 0 in column order.
inline vd matvec_row(const double* A, int rows, int cols, int i, const vd* v) {
  return physics::matvec_row<Lanes>(A, rows, cols, i, v);
}

// a · b as Eigen's vectorised redux sums a dot product of two dense vectors (2-double packets,
// two accumulators, then the packet's two halves, then the tail).
inline vd eigen_dot(const vd* a, const vd* b, int count) { return physics::eigen_dot<Lanes>(a, b, count); }

// --- Models: the Euler step of each system around its f, G, B, H, q, φ ------------------------
struct StepInputs {
  const double* u;  // m, the nominal control of this step (the same for every lane)
  const vd* eps;    // p, ε
  const vd* mark;   // q, ε_J (zero where no jump)
  vm jump;          // I_j per lane
  bool any_jump;
  double dt, sqrt_dt, jump_scale;
};

// A system in the templated form whose noise enters through its control channels (B = H = G):
// its f, G, q, φ and projection are the physics template's own code, instantiated on Lanes
// (the reference instantiates the same template on double). What is the kernel's here is the
// Euler step's structure, which imitates the reference's Eigen expressions:
//   x ← x + (f + G u) Δt + G ε √Δt [+ G ε_J s], then normalize_state
// with each G v summed as Eigen's dense product does (from 0, in column order), except that
// the entries outside Physics::control_pattern (exact zeros) are left out: a term 0 · v adds
// +0 to a sum that starts at +0, so leaving it out changes no bit (v is finite).
template <class Physics>
struct ControlChannelModel {
  static constexpr int n = Physics::n, m = Physics::m, p = m, q = m;
  static_assert(n <= kMaxDim && m <= kMaxChannels, "raise batched_limits");
  Physics physics;
  using Cache = typename Physics::Local;
  void prepare(const vd* x, Cache& cache) const { physics.prepare(x, cache); }
  vd state_cost(const vd* x, const Cache& cache) const { return physics.state_cost(x, cache); }
  vd terminal_cost(const vd* x) const { return physics.terminal_cost(x); }

  static void apply(const vd* G, const vd* v, vd* out) {
#pragma GCC unroll 16
    for (int i = 0; i < n; ++i) {
      vd acc = splat(0.0);
#pragma GCC unroll 16
      for (int j = 0; j < m; ++j)
        if (Physics::control_pattern[i + j * n]) acc = G[i + j * n] * v[j] + acc;
      out[i] = acc;
    }
  }

  void step(vd* x, const StepInputs& in, const Cache& cache) const {
    vd f[n], G[n * m], G_u[n], G_eps[n], G_mark[n], u[m];
    physics.drift(x, cache, f);
    physics.control_matrix(x, cache, G);  // writes the entries of control_pattern
    for (int j = 0; j < m; ++j) u[j] = splat(in.u[j]);
    apply(G, u, G_u);
    apply(G, in.eps, G_eps);
    if (in.any_jump) apply(G, in.mark, G_mark);
#pragma GCC unroll 16
    for (int i = 0; i < n; ++i) {
      const vd drift = f[i] + G_u[i];
      vd increment = G_eps[i] * in.sqrt_dt;
      if (in.any_jump) increment = select(in.jump, increment + G_mark[i] * in.jump_scale, increment);
      x[i] = (x[i] + drift * in.dt) + increment;
    }
    physics.normalize_state(x);
  }
};

// --- Algorithm 1's sampling loop for W samples at once ---------------------------------------
inline void store_lanes(vd v, double* const* rows, int offset, int valid, int first) {
  for (int l = 0; l < valid; ++l) rows[first + l][offset] = v[l];
}

template <class Model>
void rollout_group(const Model& model, int n, int m, int p, int q, const KernelProblem& pr,
                   const KernelOutput& out, int first, int valid) {
  const int N = pr.horizon;
  const double nan = __builtin_nan("");
  const unsigned long long iteration = pr.iteration;
  vu sample;
  for (int l = 0; l < W; ++l) sample[l] = static_cast<unsigned long long>(first + l);
  vd x[kMaxDim];
  for (int i = 0; i < n; ++i) x[i] = splat(pr.x0[i]);
  vd S = splat(0.0), S_tilde = splat(0.0);
  vm alive = splat(0.0) == 0.0;  // all lanes
  const bool record = out.states != nullptr;
  if (record)
    for (int i = 0; i < n; ++i) store_lanes(x[i], out.states, i, valid, first);
  const bool jumps = pr.jump_probability > 0;
  const vd nan_v = splat(nan);

  // The horizon in chunks: first the noise of kChunk steps and everything that depends on the
  // noise alone (η, the noise terms of q̃, δu) — independent steps the CPU can overlap — then
  // the state's recursion through those steps.
  constexpr int kChunk = 16;
  struct NoiseOfStep {
    vd eps[kMaxChannels], mark[kMaxChannels], eta[kMaxChannels], du[kMaxChannels];
    vd cross, exploration;  // γλ uᵀℬη/√Δt and ½λ(1 − 1/c) ηᵀΣ_D⁻¹η/Δt of Eq. (35)
    vd jump_cost;           // λ(½ ε_JᵀDε_J − constant): Eq. (12)'s γ^J γ^M of a jump (errata E20)
    vm jump;
    bool any_jump;
  };
  NoiseOfStep chunk[kChunk];
  for (int begin = 0; begin < N; begin += kChunk) {
    const int steps = N - begin < kChunk ? N - begin : kChunk;
    for (int j = 0; j < steps; ++j) {
      NoiseOfStep& nz = chunk[j];
      const int step = begin + j;
      // Noise of the step (reference::draw_step_noise): ε = L z, the zero-one jump, ε_J = L_J z.
      const unsigned long long step_counter = static_cast<unsigned long long>(step);
      vd z[kMaxChannels];
      standard_normals(iteration, sample, step_counter, pr.seed, kSamplingDiffusion, p, z);
      for (int i = 0; i < p; ++i) nz.eps[i] = matvec_row(pr.diffusion_cholesky, p, p, i, z);
      nz.jump = splat(0.0) != 0.0;  // no lane
      nz.any_jump = false;
      if (jumps) {
        const vu timer_word = philox_samples(iteration, sample, step_counter, 0, pr.seed, kSamplingJumpTime, 1).word[0];
        nz.jump = uniform_from_word(timer_word) < pr.jump_probability;
        nz.any_jump = any(nz.jump);
      }
      for (int i = 0; i < q; ++i) nz.mark[i] = splat(0.0);
      if (nz.any_jump) {
        standard_normals(iteration, sample, step_counter, pr.seed, kSamplingJumpMark, q, z);
        for (int i = 0; i < q; ++i) nz.mark[i] = select(nz.jump, matvec_row(pr.mark_cholesky, q, q, i, z), splat(0.0));
      }
      // η: the noise of q̃ and δu (errata E13).
      for (int i = 0; i < p; ++i) nz.eta[i] = nz.eps[i];
      if (pr.combined_noise && nz.any_jump)
        for (int i = 0; i < p; ++i)
          nz.eta[i] = select(nz.jump, nz.eps[i] + matvec_row(pr.jump_channels, p, q, i, nz.mark) * pr.jump_factor, nz.eps[i]);
      // The noise terms of q̃ (Eq. 35) and δu = 𝒢⁻¹ℬ η / √Δt, the perturbation both laws average.
      vd u[kMaxChannels], B_eta[kMaxChannels], Sinv_eta[kMaxChannels];
      for (int c = 0; c < m; ++c) u[c] = splat(pr.controls[step * m + c]);
      for (int c = 0; c < m; ++c) B_eta[c] = matvec_row(pr.noise_metric, m, p, c, nz.eta);
      for (int i = 0; i < p; ++i) Sinv_eta[i] = matvec_row(pr.sigma_d_inverse, p, p, i, nz.eta);
      nz.cross = pr.cross_coefficient * eigen_dot(u, B_eta, m) / pr.sqrt_dt;
      nz.exploration = pr.exploration_coefficient * eigen_dot(nz.eta, Sinv_eta, p) / pr.dt;
      for (int c = 0; c < m; ++c) nz.du[c] = matvec_row(pr.perturbation_map, m, p, c, nz.eta) / pr.sqrt_dt;
      // Only when the sampler's jump law differs from the world's, and only where a lane jumps
      // (reference::jump_likelihood_cost, in Eigen's order).
      if (pr.jump_ratio && nz.any_jump) {
        vd D_mark[kMaxChannels];
        for (int i = 0; i < q; ++i) D_mark[i] = matvec_row(pr.mark_precision_difference, q, q, i, nz.mark);
        nz.jump_cost = splat(pr.lambda) * (splat(0.5) * eigen_dot(nz.mark, D_mark, q) - splat(pr.jump_ratio_constant));
      }
    }
    for (int j = 0; j < steps; ++j) {
      const NoiseOfStep& nz = chunk[j];
      const int step = begin + j;
      // The reference stops a rollout whose state is no longer finite: costs NaN, record NaN.
      vd finite_probe = splat(0.0);
      for (int i = 0; i < n; ++i) finite_probe = finite_probe + (x[i] - x[i]);
      alive = alive & (finite_probe == 0.0);

      // Costs: S += q Δt, S̃ += q̃ Δt with q̃ of Eq. (35).
      typename Model::Cache cache;
      model.prepare(x, cache);
      const vd state_cost = model.state_cost(x, cache);
      S = S + state_cost * pr.dt;
      S_tilde = S_tilde + (((state_cost + pr.control_cost[step]) + nz.cross) + nz.exploration) * pr.dt;
      if (pr.jump_ratio && nz.any_jump) S_tilde = select(nz.jump, S_tilde + nz.jump_cost, S_tilde);
      for (int c = 0; c < m; ++c) {
        const vd du = select(alive, nz.du[c], nan_v);
        for (int l = 0; l < valid; ++l)
          out.perturbation[static_cast<long long>(first + l) * m * N + step * m + c] = du[l];
      }
      if (record) {
        for (int i = 0; i < p; ++i) store_lanes(select(alive, nz.eta[i], nan_v), out.noise, step * p + i, valid, first);
        for (int i = 0; i < q; ++i) store_lanes(select(alive, nz.mark[i], nan_v), out.marks, step * q + i, valid, first);
        for (int l = 0; l < valid; ++l) out.jumps[first + l][step] = (alive[l] && nz.jump[l]) ? 1 : 0;
      }

      // Euler–Maruyama step with the zero-one jump.
      const StepInputs in{pr.controls + step * m, nz.eps, nz.mark, nz.jump, nz.any_jump, pr.dt, pr.sqrt_dt, pr.jump_scale};
      model.step(x, in, cache);
      if (record)
        for (int i = 0; i < n; ++i) store_lanes(select(alive, x[i], nan_v), out.states, (step + 1) * n + i, valid, first);
    }
  }
  const vd phi = model.terminal_cost(x);
  S = select(alive, S + phi, nan_v);
  S_tilde = select(alive, S_tilde + phi, nan_v);
  for (int l = 0; l < valid; ++l) {
    out.state_cost[first + l] = S[l];
    out.importance_cost[first + l] = S_tilde[l];
  }
}

template <class Model>
void rollouts_of(const Model& model, int n, int m, int p, int q, const KernelProblem& pr,
                 const KernelOutput& out, int first, int count) {
  for (int g = 0; g < count; g += W) {
    const int valid = count - g < W ? count - g : W;
    rollout_group(model, n, m, p, q, pr, out, first + g, valid);
  }
}

// The rollouts of a model in the templated form (mppi_jump/system.hpp) whose parameters are
// KernelProblem::user_parameters: the `rollouts` entry of a user's IsaKernels.
template <template <class> class Physics>
void rollouts_of_physics(const KernelProblem& pr, const KernelOutput& out, int first, int count) {
  using Model = ControlChannelModel<Physics<Lanes>>;
  const auto& parameters = *static_cast<const typename Physics<Lanes>::Parameters*>(pr.user_parameters);
  rollouts_of(Model{{parameters}}, Model::n, Model::m, Model::p, Model::q, pr, out, first, count);
}

typedef double vd_unaligned __attribute__((vector_size(sizeof(vd)), aligned(8)));

void weighted_sum(const double* weights, const double* P, int samples, int entries, int begin,
                  int end, double* out) {
  int e = begin;
  for (; e + W <= end; e += W) {
    vd acc = splat(0.0);
    for (int s = 0; s < samples; ++s)
      if (weights[s] != 0.0)
        acc = acc + weights[s] * *reinterpret_cast<const vd_unaligned*>(P + static_cast<long long>(s) * entries + e);
    *reinterpret_cast<vd_unaligned*>(out + e) = acc;
  }
  for (; e < end; ++e) {
    double acc = 0.0;
    for (int s = 0; s < samples; ++s)
      if (weights[s] != 0.0) acc = acc + weights[s] * P[static_cast<long long>(s) * entries + e];
    out[e] = acc;
  }
}

