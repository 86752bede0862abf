#pragma once
/// The control-affine jump diffusion of Eq. (2) and (4):
///     dx = (f(x) + G(x) u) dt + B(x) dw + H(x) dP,
/// with state cost q(x) (Eq. 3) and terminal cost φ(x) (Eq. 1). Systems are time-invariant
/// (the paper's t argument is dropped: every system of Section VI is autonomous).
///
/// Your own system (examples/double_integrator is a whole project doing this):
///  - Derive from System and implement the pure virtual functions below: the dimensions,
///    f, G, B, H, q, φ, a default initial state and evaluate_task. If the noise enters
///    through the control channel (B = H = G, Section V), derive from ControlChannelSystem
///    instead and leave out B, H and the noise dimensions.
///  - Optionally: control limits, u_init, normalize_state, state_names, and noise_channels()
///    if you know K = B⁺G and J = B⁺H in closed form (the default computes pseudo-inverses
///    at every step; say noise_channels_constant() when they do not depend on x).
///  - You get: reference::sample_rollouts, reference::optimize_control_sequence (Eq. 36 or
///    49) and reference::run_episode (Algorithm 1), and the same from optimized/, which runs
///    your system on the per-sample kernel with the samples in parallel (the same numbers bit
///    for bit). The batched SIMD fast path needs the physics in the templated form below
///    (optimized/include/mppi_jump/optimized/mpc.hpp says how it reaches the kernel).
///  - Every function must be a pure function of its arguments (no state changed between
///    calls): optimized/ calls them from several threads at once.
///
/// The templated form (mppi_jump/physics/cartpole.hpp and quadrotor.hpp are the shipped ones):
/// a system whose noise enters through its controls (B = H = G) writes f, G, q, φ and the
/// projection once, as a struct template on the scalar primitives S, with a plain parameter
/// struct and no includes, so that the reference instantiates it on double
/// (S = physics::ReferenceScalar) and a batched kernel on SIMD lanes, with the same operations
/// in the same order by construction:
///     template <class S> struct MyModel {
///       using T = typename S::Real;                  // double, or W lanes of doubles
///       static constexpr int n = 2, m = 1;
///       static constexpr bool control_pattern[n * m] = {false, true};  // G's non-zeros
///       using Parameters = MyParameters;  // plain doubles, the same type for every S
///       Parameters p;
///       struct Local { T s, c; };                     // what f, G and q share at one x
///       void prepare(const T* x, Local& l) const { S::sincos(x[0], l.s, l.c); }
///       void drift(const T* x, const Local& l, T* f) const;           // f(x), n
///       void control_matrix(const T* x, const Local& l, T* G) const;  // G(x), n x m
///       T state_cost(const T* x, const Local& l) const;               // q(x)
///       T terminal_cost(const T* x) const;                            // φ(x)
///       void normalize_state(T* x) const {}                           // the projection
///     };
/// The bodies are plain arithmetic on T and double, plus S::constant(c), S::sincos, S::sqrt
/// and S::select(condition, yes, no) in place of a branch (physics/reference_scalar.hpp).
/// control_matrix writes the entries control_pattern marks (column-major); the others are
/// zero. physics::TemplatedSystem<MyModel> (mppi_jump/templated_system.hpp) is the
/// ControlChannelSystem whose functions call the template on double; with optimized::
/// BatchedSystem and the CMake function mppi_jump_add_batched_model() the same template runs on
/// the batched kernels (examples/double_integrator).
#include <string>

#include "mppi_jump/types.hpp"

namespace mppi_jump {

/// The control and jump matrices expressed in noise coordinates:
/// K = B⁺G (p x m) and J = B⁺H (p x q), with B⁺ the Moore–Penrose pseudo-inverse.
/// Girsanov's theorem (Eq. 12) needs the columns of G in the range of B; see docs/errata.md E1.
struct NoiseChannels {
  Matrix control;  ///< K = B⁺ G
  Matrix jump;     ///< J = B⁺ H
};

/// K = B⁺G and J = B⁺H from B, G and H evaluated at one state (what System::noise_channels
/// computes by default; the lockstep rollouts call it on a batch's matrices).
NoiseChannels noise_channels_of(const Matrix& G, const Matrix& B, const Matrix& H);

/// What a closed-loop episode achieved, judged by the system's own task (Section VI).
struct TaskOutcome {
  bool success = false;
  std::string reason;  ///< short, human-readable
};

class System {
 public:
  virtual ~System() = default;

  virtual std::string name() const = 0;
  virtual Eigen::Index state_dim() const = 0;      ///< n
  virtual Eigen::Index control_dim() const = 0;    ///< m
  virtual Eigen::Index diffusion_dim() const = 0;  ///< p (dimension of dw)
  virtual Eigen::Index jump_dim() const = 0;       ///< q (dimension of the mark)

  virtual Vector drift(const Vector& x) const = 0;             ///< f(x), Eq. (4)
  virtual Matrix control_matrix(const Vector& x) const = 0;    ///< G(x), n x m, Eq. (4)
  virtual Matrix diffusion_matrix(const Vector& x) const = 0;  ///< B(x), n x p, Eq. (2)
  virtual Matrix jump_matrix(const Vector& x) const = 0;       ///< H(x), n x q, Eq. (2)
  virtual double state_cost(const Vector& x) const = 0;        ///< q(x), Eq. (3)
  virtual double terminal_cost(const Vector& x) const = 0;     ///< φ(x), Eq. (1)

  /// K = B⁺G and J = B⁺H at x. The default computes the pseudo-inverse; systems whose noise
  /// enters through the control channels return identities.
  virtual NoiseChannels noise_channels(const Vector& x) const;
  /// True when noise_channels() does not depend on x (then 𝒢⁻¹ℬ is one matrix, Eq. 36).
  virtual bool noise_channels_constant() const { return false; }

  /// Control limits, applied to the nominal sequence after each update (default: none).
  virtual Vector control_lower() const;
  virtual Vector control_upper() const;
  /// u_init of Algorithm 1: the value a new last control takes after the shift.
  virtual Vector control_init() const;
  /// The state the task starts from by default.
  virtual Vector default_initial_state() const = 0;
  /// Projection after every Euler step (e.g. quaternion renormalisation); default none.
  virtual void normalize_state(Vector& /*x*/) const {}
  /// Whether a closed-loop trajectory (n x (T+1), time step dt) completed the task.
  virtual TaskOutcome evaluate_task(const Matrix& states, double dt) const = 0;
  /// Names of the state components, for CSV headers.
  virtual std::vector<std::string> state_names() const;
};

/// A system whose Brownian and jump noise enter through the control channels, B = H = G,
/// as Section V assumes. Then K = J = I and 𝒢⁻¹ℬ = I (Section IV, after Eq. 49).
class ControlChannelSystem : public System {
 public:
  Eigen::Index diffusion_dim() const final { return control_dim(); }
  Eigen::Index jump_dim() const final { return control_dim(); }
  Matrix diffusion_matrix(const Vector& x) const final { return control_matrix(x); }
  Matrix jump_matrix(const Vector& x) const final { return control_matrix(x); }
  NoiseChannels noise_channels(const Vector& x) const final;
  bool noise_channels_constant() const final { return true; }
};

}  // namespace mppi_jump
