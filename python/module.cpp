// mppi_jump._core: the Python module's compiled half (python/mppi_jump/__init__.py is the
// other). It reads settings exactly as the program does (engine::config_from_json, then
// engine::make_mpc_settings), calls the same library functions, and returns numpy arrays, so its
// numbers are the program's bit for bit (tests/python). Arrays are time-major: controls
// (N, m), states (T+1, n), per-sample noise (M, N, p).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "mppi_jump/engine/controller.hpp"
#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/linear.hpp"
#include "mppi_jump/lockstep.hpp"
#include "mppi_jump/mpc.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/quadrotor.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/engine/statistics.hpp"

namespace py = pybind11;
using nlohmann::json;

namespace mppi_jump::python {
namespace {

// A System whose functions are Python methods (slow: every call crosses into Python and
// holds the GIL, so samples cannot run in parallel; for prototyping). Every returned array is
// checked against the dimensions the object declares, so a wrong shape is an error naming the
// method, never a read past an array.
class PythonSystem : public System {
 public:
  std::string name() const override { PYBIND11_OVERRIDE_PURE(std::string, System, name); }
  Eigen::Index state_dim() const override { PYBIND11_OVERRIDE_PURE(Eigen::Index, System, state_dim); }
  Eigen::Index control_dim() const override { PYBIND11_OVERRIDE_PURE(Eigen::Index, System, control_dim); }
  Eigen::Index diffusion_dim() const override { PYBIND11_OVERRIDE_PURE(Eigen::Index, System, diffusion_dim); }
  Eigen::Index jump_dim() const override { PYBIND11_OVERRIDE_PURE(Eigen::Index, System, jump_dim); }

  Vector drift(const Vector& x) const override { return vector("drift", state_dim(), x); }
  Matrix control_matrix(const Vector& x) const override {
    return matrix("control_matrix", state_dim(), control_dim(), x);
  }
  Matrix diffusion_matrix(const Vector& x) const override {
    return matrix("diffusion_matrix", state_dim(), diffusion_dim(), x);
  }
  Matrix jump_matrix(const Vector& x) const override { return matrix("jump_matrix", state_dim(), jump_dim(), x); }
  double state_cost(const Vector& x) const override { PYBIND11_OVERRIDE_PURE(double, System, state_cost, x); }
  double terminal_cost(const Vector& x) const override { PYBIND11_OVERRIDE_PURE(double, System, terminal_cost, x); }
  bool noise_channels_constant() const override { PYBIND11_OVERRIDE(bool, System, noise_channels_constant); }
  // Optional: the base class's (no limits, u_init = 0) unless the Python class defines them.
  Vector control_lower() const override {
    return defines("control_lower") ? vector("control_lower", control_dim()) : System::control_lower();
  }
  Vector control_upper() const override {
    return defines("control_upper") ? vector("control_upper", control_dim()) : System::control_upper();
  }
  Vector control_init() const override {
    return defines("control_init") ? vector("control_init", control_dim()) : System::control_init();
  }
  Vector default_initial_state() const override { return vector("default_initial_state", state_dim()); }
  TaskOutcome evaluate_task(const Matrix& states, double dt) const override {
    py::gil_scoped_acquire gil;
    const py::function f = override_of("evaluate_task");
    // The trajectory as the module returns it: (T+1, n).
    const py::object r = f(Matrix(states.transpose()), dt);
    try {
      const auto [success, reason] = r.cast<std::tuple<bool, std::string>>();
      return {success, reason};
    } catch (const py::cast_error&) {
      throw InvalidSetting("system", "evaluate_task(states, dt) must return (bool, str)");
    }
  }

 private:
  py::function override_of(const char* method) const {
    py::function f = py::get_override(static_cast<const System*>(this), method);
    if (!f) throw InvalidSetting("system", std::string("the Python system does not define ") + method + "()");
    return f;
  }
  template <class... Args>
  Matrix call(const char* method, Args&&... args) const {
    py::gil_scoped_acquire gil;
    const py::object r = override_of(method)(std::forward<Args>(args)...);
    try {
      return r.cast<Matrix>();
    } catch (const py::cast_error&) {
      throw InvalidSetting("system", std::string(method) + "() must return an array of numbers");
    }
  }
  template <class... Args>
  Vector vector(const char* method, Eigen::Index size, Args&&... args) const {
    const Matrix r = call(method, std::forward<Args>(args)...);
    if (r.size() != size || (r.rows() != 1 && r.cols() != 1))
      throw InvalidSetting("system", std::string(method) + "() must return " + std::to_string(size) +
                                         " numbers (got " + std::to_string(r.rows()) + "x" +
                                         std::to_string(r.cols()) + ")");
    return Eigen::Map<const Vector>(r.data(), size);
  }
  Matrix matrix(const char* method, Eigen::Index rows, Eigen::Index cols, const Vector& x) const {
    Matrix r = call(method, x);
    if (r.rows() != rows || r.cols() != cols)
      throw InvalidSetting("system", std::string(method) + "(x) must return a " + std::to_string(rows) + "x" +
                                         std::to_string(cols) + " array (got " + std::to_string(r.rows()) + "x" +
                                         std::to_string(r.cols()) + ")");
    return r;
  }
  bool defines(const char* method) const {
    py::gil_scoped_acquire gil;
    return static_cast<bool>(py::get_override(static_cast<const System*>(this), method));
  }
};

// mppi_jump.BatchedSystem: a System whose functions are numpy callables over all samples at
// once, f(x[A, n]) -> [A, n], G(x) -> [A, n, m] or one [n, m], q(x) -> [A], φ(x) -> [A], as
// pytorch_mppi's dynamics(x[K, n], u[K, m]). As a BatchedFunctions it is what the lockstep
// rollouts (mppi_jump/lockstep.hpp) call, once per step for the whole batch; as a System (the
// true system's step, the reference's and optimized/'s per-sample rollouts) each function is the
// callable on a batch of one. The callables' arrays are checked before any is used: their dtype
// (real numbers), their shape, and NaN where the state was finite (a NaN from a finite state is
// an error in the function; ±inf is a state or cost that diverged, handled as the engine handles
// any: that sample ends and gets weight 0). Each error is InvalidSetting("system", ...) naming
// the callable. A Python exception raised by a callable propagates as itself.
class PyBatchedSystem final : public System, public BatchedFunctions {
 public:
  struct Callables {
    py::object drift, control_matrix, diffusion_matrix, jump_matrix, state_cost, terminal_cost, normalize_state,
        evaluate_task;
  };
  PyBatchedSystem(std::string name, Eigen::Index n, Eigen::Index m, std::optional<Eigen::Index> p,
                  std::optional<Eigen::Index> q, Callables c, Vector initial_state, std::optional<Vector> lower,
                  std::optional<Vector> upper, std::optional<Vector> init, bool channels_constant)
      : name_(std::move(name)), n_(n), m_(m), c_(std::move(c)), initial_state_(std::move(initial_state)),
        channels_constant_(channels_constant) {
    if (n_ < 1) throw InvalidSetting("system", "state_dim must be >= 1 (got " + std::to_string(n_) + ")");
    if (m_ < 1) throw InvalidSetting("system", "control_dim must be >= 1 (got " + std::to_string(m_) + ")");
    require_callable("drift", c_.drift, true);
    require_callable("control_matrix", c_.control_matrix, true);
    require_callable("state_cost", c_.state_cost, true);
    require_callable("terminal_cost", c_.terminal_cost, false);
    require_callable("diffusion_matrix", c_.diffusion_matrix, false);
    require_callable("jump_matrix", c_.jump_matrix, false);
    require_callable("normalize_state", c_.normalize_state, false);
    require_callable("evaluate_task", c_.evaluate_task, false);
    through_controls_ = c_.diffusion_matrix.is_none();
    if (through_controls_) {
      if (!c_.jump_matrix.is_none())
        throw InvalidSetting("system", "jump_matrix needs diffusion_matrix (without both, B = H = G)");
      if (p || q) throw InvalidSetting("system", "diffusion_dim and jump_dim go with diffusion_matrix and jump_matrix");
      p_ = q_ = m_;
    } else {
      if (!p) throw InvalidSetting("system", "diffusion_matrix needs diffusion_dim (the columns of B)");
      p_ = *p;
      if (p_ < 1) throw InvalidSetting("system", "diffusion_dim must be >= 1 (got " + std::to_string(p_) + ")");
      if (c_.jump_matrix.is_none()) {
        if (q && *q != p_) throw InvalidSetting("system", "jump_dim without jump_matrix must be diffusion_dim (H = B)");
        q_ = p_;
      } else {
        if (!q) throw InvalidSetting("system", "jump_matrix needs jump_dim (the columns of H)");
        q_ = *q;
        if (q_ < 1) throw InvalidSetting("system", "jump_dim must be >= 1 (got " + std::to_string(q_) + ")");
      }
    }
    require_numbers("initial_state", initial_state_, n_);
    require_finite("initial_state", initial_state_);
    lower_ = lower ? *lower : System::control_lower();
    upper_ = upper ? *upper : System::control_upper();
    init_ = init ? *init : System::control_init();
    require_numbers("control_lower", lower_, m_);
    require_numbers("control_upper", upper_, m_);
    require_numbers("control_init", init_, m_);
  }

  // --- System: each function on a batch of one ---
  std::string name() const override { return name_; }
  Eigen::Index state_dim() const override { return n_; }
  Eigen::Index control_dim() const override { return m_; }
  Eigen::Index diffusion_dim() const override { return p_; }
  Eigen::Index jump_dim() const override { return q_; }
  Vector drift(const Vector& x) const override { return drift_batch(x).col(0); }
  Matrix control_matrix(const Vector& x) const override { return control_matrix_batch(x)[0]; }
  Matrix diffusion_matrix(const Vector& x) const override {
    return through_controls_ ? control_matrix(x) : diffusion_matrix_batch(x)[0];
  }
  Matrix jump_matrix(const Vector& x) const override {
    return through_controls_ ? control_matrix(x) : jump_matrix_batch(x)[0];
  }
  double state_cost(const Vector& x) const override { return state_cost_batch(x)[0]; }
  double terminal_cost(const Vector& x) const override { return terminal_cost_batch(x)[0]; }
  NoiseChannels noise_channels(const Vector& x) const override {
    if (!through_controls_) return System::noise_channels(x);
    return {Matrix::Identity(m_, m_), Matrix::Identity(m_, m_)};  // B = H = G: K = J = I
  }
  bool noise_channels_constant() const override { return through_controls_ || channels_constant_; }
  Vector control_lower() const override { return lower_; }
  Vector control_upper() const override { return upper_; }
  Vector control_init() const override { return init_; }
  Vector default_initial_state() const override { return initial_state_; }
  void normalize_state(Vector& x) const override {
    if (c_.normalize_state.is_none()) return;
    Matrix X = x;
    normalize_state_batch(X);
    x = X.col(0);
  }
  TaskOutcome evaluate_task(const Matrix& states, double dt) const override {
    py::gil_scoped_acquire gil;
    if (c_.evaluate_task.is_none()) return {false, "not judged: the BatchedSystem has no evaluate_task"};
    const py::object r = c_.evaluate_task(Matrix(states.transpose()), dt);  // (T+1, n), as run() returns it
    try {
      const auto [success, reason] = r.cast<std::tuple<bool, std::string>>();
      return {success, reason};
    } catch (const py::cast_error&) {
      throw InvalidSetting("system", "evaluate_task(states, dt) must return (bool, str)");
    }
  }

  // --- BatchedFunctions: one call for the whole batch ---
  bool noise_through_controls() const override { return through_controls_; }
  Matrix drift_batch(const Matrix& X) const override {
    py::gil_scoped_acquire gil;
    const auto a = checked("drift", c_.drift(rows(X)), {X.cols(), n_}, X);
    return Eigen::Map<const Matrix>(a.data(), n_, X.cols());  // (A, n) row-major is n x A column-major
  }
  MatrixBatch control_matrix_batch(const Matrix& X) const override {
    return matrices("control_matrix", c_.control_matrix, X, m_);
  }
  MatrixBatch diffusion_matrix_batch(const Matrix& X) const override {
    return matrices("diffusion_matrix", c_.diffusion_matrix, X, p_);
  }
  MatrixBatch jump_matrix_batch(const Matrix& X) const override {
    if (c_.jump_matrix.is_none()) return diffusion_matrix_batch(X);  // H = B
    return matrices("jump_matrix", c_.jump_matrix, X, q_);
  }
  Vector state_cost_batch(const Matrix& X) const override {
    py::gil_scoped_acquire gil;
    const auto a = checked("state_cost", c_.state_cost(rows(X)), {X.cols()}, X);
    return Eigen::Map<const Vector>(a.data(), X.cols());
  }
  Vector terminal_cost_batch(const Matrix& X) const override {
    if (c_.terminal_cost.is_none()) return Vector::Zero(X.cols());  // φ = 0
    py::gil_scoped_acquire gil;
    const auto a = checked("terminal_cost", c_.terminal_cost(rows(X)), {X.cols()}, X);
    return Eigen::Map<const Vector>(a.data(), X.cols());
  }
  void normalize_state_batch(Matrix& X) const override {
    if (c_.normalize_state.is_none()) return;
    py::gil_scoped_acquire gil;
    const auto a = checked("normalize_state", c_.normalize_state(rows(X)), {X.cols(), n_}, X);
    X = Eigen::Map<const Matrix>(a.data(), n_, X.cols());
  }

 private:
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

  static void require_callable(const char* what, const py::object& f, bool required) {
    if (f.is_none()) {
      if (required) throw InvalidSetting("system", std::string("BatchedSystem needs ") + what + "=");
      return;
    }
    if (!PyCallable_Check(f.ptr()))
      throw InvalidSetting("system", std::string(what) + " must be callable (got " +
                                         py::str(py::type::of(f).attr("__name__")).cast<std::string>() + ")");
  }
  static void require_numbers(const char* what, const Vector& v, Eigen::Index size) {
    if (v.size() != size)
      throw InvalidSetting("system", std::string(what) + " must have " + std::to_string(size) + " numbers (got " +
                                         std::to_string(v.size()) + ")");
  }
  // The states as the callables get them: a fresh (A, n) array, one row per sample.
  py::array_t<double> rows(const Matrix& X) const {
    py::array_t<double> a({static_cast<py::ssize_t>(X.cols()), static_cast<py::ssize_t>(n_)});
    std::copy(X.data(), X.data() + X.size(), a.mutable_data());
    return a;
  }
  static std::string shape_text(const std::vector<py::ssize_t>& shape) {
    std::string s = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
    return s + (shape.size() == 1 ? ",)" : ")");
  }
  // The callable's result as a C-ordered float64 array of the shape wanted (or of `shared`, a
  // matrix for every state), with no NaN in the rows of finite states.
  Array checked(const char* what, const py::object& result, std::vector<Eigen::Index> wanted, const Matrix& X,
                const std::vector<Eigen::Index>& shared = {}) const {
    const py::array a = py::module_::import("numpy").attr("asarray")(result);
    const char kind = a.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u')
      throw InvalidSetting("system", std::string(what) + "(x) must return real numbers (got dtype " +
                                         py::str(a.dtype()).cast<std::string>() + ")");
    std::vector<py::ssize_t> got(a.shape(), a.shape() + a.ndim());
    const std::vector<py::ssize_t> want(wanted.begin(), wanted.end()), one(shared.begin(), shared.end());
    const bool is_shared = !one.empty() && got == one;
    if (got != want && !is_shared)
      throw InvalidSetting("system", std::string(what) + "(x) must return an array of shape " + shape_text(want) +
                                         (one.empty() ? "" : " or " + shape_text(one)) + " for x of shape " +
                                         shape_text({static_cast<py::ssize_t>(X.cols()), static_cast<py::ssize_t>(n_)}) +
                                         " (got " + shape_text(got) + ")");
    Array out = Array::ensure(a);
    if (!out) throw InvalidSetting("system", std::string(what) + "(x) must return an array of numbers");
    const double* v = out.data();
    const Eigen::Index per_row = is_shared ? out.size() : (X.cols() ? out.size() / X.cols() : 0);
    for (Eigen::Index r = 0; r < X.cols(); ++r) {
      if (!X.col(r).allFinite()) continue;  // a diverged state's row may be anything
      const double* row = is_shared ? v : v + r * per_row;
      for (Eigen::Index k = 0; k < per_row; ++k)
        if (std::isnan(row[k]))
          throw InvalidSetting("system", std::string(what) + "(x) returned NaN in row " + std::to_string(r) +
                                             ", whose state is finite (an error in the function: a state "
                                             "that diverges to inf ends its sample, a NaN is not computed)");
    }
    return out;
  }
  MatrixBatch matrices(const char* what, const py::object& f, const Matrix& X, Eigen::Index cols) const {
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    py::gil_scoped_acquire gil;
    const Array a = checked(what, f(rows(X)), {X.cols(), n_, cols}, X, {n_, cols});
    if (a.ndim() == 2) return MatrixBatch::shared(Eigen::Map<const RowMajor>(a.data(), n_, cols));
    std::vector<Matrix> each;
    each.reserve(static_cast<std::size_t>(X.cols()));
    for (Eigen::Index r = 0; r < X.cols(); ++r) each.emplace_back(Eigen::Map<const RowMajor>(a.data() + r * n_ * cols, n_, cols));
    return MatrixBatch::per_state(std::move(each));
  }

  std::string name_;
  Eigen::Index n_, m_, p_ = 0, q_ = 0;
  Callables c_;
  Vector initial_state_, lower_, upper_, init_;
  bool channels_constant_ = false, through_controls_ = true;
};

// Settings: the JSON text of a dict (json.dumps on the Python side: floats round-trip).
engine::Config read_settings(const std::string& text, const System* user_system) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InvalidSetting("config", std::string("is not valid JSON: ") + e.what());
  }
  return user_system ? engine::config_for_system(j, *user_system) : engine::config_from_json(j);
}

struct Resolved {
  engine::Config config;
  std::unique_ptr<System> owned;
  const System* system = nullptr;
};

Resolved resolve(const std::string& settings, const System* user_system) {
  Resolved r;
  r.config = read_settings(settings, user_system);
  if (user_system) {
    r.system = user_system;
  } else {
    r.owned = engine::make_system(r.config.system);
    r.system = r.owned.get();
  }
  return r;
}

py::array_t<double> time_major(const Matrix& m) { return py::cast(Matrix(m.transpose())); }

// (M, N, k) from M matrices of k x N.
template <class Get>
py::array_t<double> per_sample(std::size_t samples, Eigen::Index steps, Eigen::Index k, Get get) {
  py::array_t<double> a({static_cast<py::ssize_t>(samples), static_cast<py::ssize_t>(steps), static_cast<py::ssize_t>(k)});
  auto v = a.mutable_unchecked<3>();
  for (std::size_t m = 0; m < samples; ++m) {
    const Matrix& x = get(m);
    for (Eigen::Index i = 0; i < steps; ++i)
      for (Eigen::Index j = 0; j < k; ++j) v(m, i, j) = x(j, i);
  }
  return a;
}

// JSON to Python objects (dict, list, float, ...), through Python's own json module.
py::object to_python(const json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

py::dict settings_dict(const engine::Config& c) { return to_python(engine::to_json(c)); }

// mppi-jump update: one iteration of Algorithm 1 (sampling, Eq. 36 or 49, limits).
py::dict update(const std::string& settings, const System* user_system, std::optional<Matrix> controls,
                std::uint64_t iteration, const std::string& implementation) {
  const engine::Implementation& chosen = engine::find_implementation(implementation);
  Resolved r = resolve(settings, user_system);
  const engine::Config& c = r.config;
  const System& system = *r.system;
  const MpcSettings s = engine::make_mpc_settings(c, system);
  std::optional<ControlSequence> U;
  if (controls) {
    if (controls->rows() != c.horizon || controls->cols() != system.control_dim())
      throw InvalidSetting("controls", "must be a horizon x m array (" + std::to_string(c.horizon) + "x" +
                                           std::to_string(system.control_dim()) + "; got " +
                                           std::to_string(controls->rows()) + "x" + std::to_string(controls->cols()) + ")");
    U = controls->transpose();
  }
  engine::UpdateOutcome u;
  double free_energy = 0;
  {
    py::gil_scoped_release release;
    u = engine::one_update(c, s, system, chosen, U ? &*U : nullptr, iteration);
    free_energy = engine::free_energy_estimate(c, system, u.result);
  }
  const IterationResult& result = u.result;
  const std::size_t M = result.samples.size();
  const Eigen::Index N = c.horizon;
  Vector state_cost(static_cast<Eigen::Index>(M)), importance_cost(static_cast<Eigen::Index>(M));
  py::array_t<std::int8_t> jumps({static_cast<py::ssize_t>(M), static_cast<py::ssize_t>(N)});
  auto jv = jumps.mutable_unchecked<2>();
  for (std::size_t m = 0; m < M; ++m) {
    state_cost[static_cast<Eigen::Index>(m)] = result.samples[m].state_cost;
    importance_cost[static_cast<Eigen::Index>(m)] = result.samples[m].importance_cost;
    for (Eigen::Index i = 0; i < N; ++i) jv(m, i) = result.samples[m].jumps[static_cast<std::size_t>(i)];
  }
  const auto& d = result.weights.diagnostics;
  py::dict diagnostics;
  diagnostics["nonfinite_costs"] = d.nonfinite_costs;
  diagnostics["infinite_costs"] = d.infinite_costs;
  diagnostics["min_cost"] = d.min_cost;
  diagnostics["effective_sample_size"] = d.effective_sample_size;
  diagnostics["free_energy_estimate"] = free_energy;
  py::dict out;
  out["settings"] = settings_dict(c);
  out["iteration"] = iteration;
  out["initial_state"] = py::cast(u.initial_state);
  out["controls_before"] = time_major(u.controls_before);
  out["controls_after"] = time_major(result.controls);
  out["diagnostics"] = diagnostics;
  out["weights"] = py::cast(result.weights.weights);
  out["state_cost"] = py::cast(state_cost);
  out["importance_cost"] = py::cast(importance_cost);
  out["jumps"] = jumps;
  const auto& samples = result.samples;
  out["noise"] = per_sample(M, N, system.diffusion_dim(), [&](std::size_t m) -> const Matrix& { return samples[m].noise; });
  out["marks"] = per_sample(M, N, system.jump_dim(), [&](std::size_t m) -> const Matrix& { return samples[m].marks; });
  out["perturbation"] = per_sample(M, N, system.control_dim(),
                                   [&](std::size_t m) -> const Matrix& { return samples[m].perturbation; });
  return out;
}

// An episode as the Python module returns it (run, and each of compare's episodes).
py::dict episode_dict(const engine::Config& config, const System& system, std::uint64_t trial, const EpisodeResult& e) {
  const engine::EpisodeSummary summary = engine::summarize_episode(e);
  py::dict out;
  out["settings"] = settings_dict(config);
  out["trial"] = trial;
  out["system"] = system.name();
  out["success"] = e.outcome.success;
  out["outcome"] = e.outcome.reason;
  out["aborted"] = e.aborted;
  out["abort_reason"] = e.abort_reason;
  out["running_cost"] = e.running_cost;
  out["states"] = time_major(e.states);
  out["controls"] = time_major(e.controls);
  out["true_diffusion"] = time_major(e.true_diffusion);
  out["true_jumps"] = py::cast(std::vector<int>(e.true_jumps.begin(), e.true_jumps.end()));
  out["true_marks"] = time_major(e.true_marks);
  out["true_jump_count"] = static_cast<long long>(summary.true_jumps);
  out["nonfinite_samples"] = e.nonfinite_samples;
  out["min_effective_sample_size"] = e.min_effective_sample_size;
  out["median_effective_sample_size"] = summary.median_effective_sample_size;
  out["effective_sample_sizes"] = py::cast(e.effective_sample_sizes);
  return out;
}

// mppi-jump run: one closed-loop episode (Algorithm 1) of trial `trial`.
py::dict run(const std::string& settings, const System* user_system, std::uint64_t trial,
             const std::string& implementation) {
  const engine::Implementation& chosen = engine::find_implementation(implementation);
  Resolved r = resolve(settings, user_system);
  const System& system = *r.system;
  const MpcSettings s = engine::make_mpc_settings(r.config, system, trial);
  EpisodeResult e;
  {
    py::gil_scoped_release release;
    e = chosen.run_episode(system, s, {}, nullptr, {});
  }
  return episode_dict(r.config, system, trial, e);
}

// mppi-jump compare: new against old on the same disturbances (the engine's compare_controllers),
// with every episode as run() returns it, in the order (trial 0 new, trial 0 old, trial 1 new, ...).
py::dict compare(const std::string& settings, const System* user_system, int trials, const std::string& implementation) {
  const engine::Implementation& chosen = engine::find_implementation(implementation);
  Resolved r = resolve(settings, user_system);
  const System& system = *r.system;
  engine::Config base = r.config;
  base.controller = "new";
  engine::CompareOutcome o;
  {
    py::gil_scoped_release release;
    o = engine::compare_controllers(base, system, chosen, trials, json::array(), {}, {}, true);
  }
  py::dict out;
  out["settings"] = settings_dict(base);
  out["trials"] = trials;
  auto side = [](int successes, std::pair<double, double> wilson, double cost) {
    py::dict d;
    d["successes"] = successes;
    d["wilson95"] = py::list(py::make_tuple(wilson.first, wilson.second));
    d["mean_running_cost"] = cost;
    return d;
  };
  out["new"] = side(o.success_new, o.wilson_new, o.mean_cost_new);
  out["old"] = side(o.success_old, o.wilson_old, o.mean_cost_old);
  out["only_new_succeeded"] = o.only_new;
  out["only_old_succeeded"] = o.only_old;
  out["mcnemar_exact_p"] = o.mcnemar_p;
  py::list episodes;
  for (std::size_t k = 0; k < o.episodes.size(); ++k) {
    engine::Config c = base;
    c.controller = o.records[k]["controller"].get<std::string>();
    episodes.append(episode_dict(c, system, o.records[k]["trial"].get<std::uint64_t>(), o.episodes[k]));
  }
  out["episodes"] = episodes;
  return out;
}

// mppi-jump sample: the noise an iteration's samples see (stream "sampling"), or the true
// system's noise of trial `iteration` over the episode (stream "true").
py::dict sample(const std::string& settings, const System* user_system, std::uint64_t iteration,
                const std::string& stream) {
  Resolved r = resolve(settings, user_system);
  const engine::Config& c = r.config;
  const System& system = *r.system;
  const MpcSettings s = engine::make_mpc_settings(c, system);
  const engine::NoiseStream plan = engine::noise_stream(c, s, system, stream);
  const int samples = plan.samples, steps = plan.steps;
  const Eigen::Index p = system.diffusion_dim(), q = system.jump_dim();
  py::array_t<double> eps({samples, steps, static_cast<int>(p)}), marks({samples, steps, static_cast<int>(q)});
  py::array_t<std::int8_t> jumps({samples, steps});
  auto ev = eps.mutable_unchecked<3>();
  auto mv = marks.mutable_unchecked<3>();
  auto jv = jumps.mutable_unchecked<2>();
  engine::for_each_draw(plan, iteration, [&](int m, int i, const StepNoise& n) {
    for (Eigen::Index k = 0; k < p; ++k) ev(m, i, k) = n.diffusion[k];
    jv(m, i) = n.jump;
    for (Eigen::Index k = 0; k < q; ++k) mv(m, i, k) = n.mark[k];
  });
  py::dict out;
  out["eps"] = eps;
  out["jump"] = jumps;
  out["mark"] = marks;
  return out;
}

// mppi_jump.Controller: engine::Controller for a loop of the user's own, with the system kept
// alive (a Python System is held by its shared_ptr; a shipped one is made here).
class PyController {
 public:
  PyController(const std::string& settings, std::shared_ptr<System> user_system, std::uint64_t trial,
               const std::string& implementation)
      : user_(std::move(user_system)) {
    const engine::Implementation& chosen = engine::find_implementation(implementation);
    Resolved r = resolve(settings, user_.get());
    config_ = r.config;
    owned_ = std::move(r.owned);
    system_ = r.system;
    const MpcSettings s = engine::make_mpc_settings(config_, *system_, trial);
    controller_ = std::make_unique<engine::Controller>(*system_, s, chosen);
  }
  // c_style: a row of a (T+1, n) array from run() is strided; this makes it one contiguous copy.
  Vector command(const py::array_t<double, py::array::c_style | py::array::forcecast>& x) {
    if (x.ndim() != 1 || x.shape(0) != static_cast<py::ssize_t>(system_->state_dim()))
      throw InvalidSetting("x", "must be a 1-d array of the " + std::to_string(system_->state_dim()) +
                                    " state components (got shape " + shape_text(x) + ")");
    const Vector state = Eigen::Map<const Vector>(x.data(), system_->state_dim());
    py::gil_scoped_release release;
    return controller_->command(state);
  }
  Matrix controls() const { return controller_->controls().transpose(); }  // (N, m)
  void set_controls(const py::array_t<double, py::array::forcecast>& controls) {
    const Eigen::Index N = controller_->controls().cols(), m = system_->control_dim();
    if (controls.ndim() != 2 || controls.shape(0) != N || controls.shape(1) != m)
      throw InvalidSetting("controls", "must be a horizon x m array (" + std::to_string(N) + "x" + std::to_string(m) +
                                           "; got shape " + shape_text(controls) + ")");
    Matrix U(m, N);
    auto v = controls.unchecked<2>();
    for (Eigen::Index i = 0; i < N; ++i)
      for (Eigen::Index j = 0; j < m; ++j) U(j, i) = v(i, j);
    controller_->set_controls(U);
  }
  void reset() { controller_->reset(); }
  std::int64_t steps() const { return controller_->steps(); }
  py::dict diagnostics() const {
    const WeightDiagnostics& d = controller_->last_diagnostics();
    py::dict out;
    out["samples"] = d.samples;
    out["nonfinite_costs"] = d.nonfinite_costs;
    out["infinite_costs"] = d.infinite_costs;
    out["min_cost"] = d.min_cost;
    out["effective_sample_size"] = d.effective_sample_size;
    out["nonfinite_samples_total"] = controller_->nonfinite_samples();
    return out;
  }
  py::dict settings() const { return settings_dict(config_); }

 private:
  static std::string shape_text(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
  }
  std::shared_ptr<System> user_;
  std::unique_ptr<System> owned_;
  const System* system_ = nullptr;
  engine::Config config_;
  std::unique_ptr<engine::Controller> controller_;
};

}  // namespace
}  // namespace mppi_jump::python

PYBIND11_MODULE(_core, m) {
  using namespace mppi_jump;
  using python::PythonSystem;
  m.doc() = "mppi-jump's compiled core (use the package mppi_jump)";

  // Errors: the program's messages, as Python exceptions (input → ValueError, numerical →
  // ArithmeticError).
  static py::exception<InvalidSetting> invalid(m, "InvalidSetting", PyExc_ValueError);
  static py::exception<NumericalError> numerical(m, "NumericalError", PyExc_ArithmeticError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidSetting& e) {
      invalid(e.what());
    } catch (const NumericalError& e) {
      numerical(e.what());
    }
  });

  py::class_<System, PythonSystem, std::shared_ptr<System>>(m, "System", R"(A jump diffusion of Eq. (2) and (4).

Subclass it in Python and define name, state_dim, control_dim, diffusion_dim, jump_dim,
drift(x), control_matrix(x), diffusion_matrix(x), jump_matrix(x), state_cost(x),
terminal_cost(x), default_initial_state() and evaluate_task(states, dt) -> (bool, str);
optionally control_lower/upper/init and noise_channels_constant. Slow: every call enters Python.)")
      .def(py::init<>())
      .def("name", &System::name)
      .def("state_dim", &System::state_dim)
      .def("control_dim", &System::control_dim)
      .def("diffusion_dim", &System::diffusion_dim)
      .def("jump_dim", &System::jump_dim)
      .def("drift", &System::drift)
      .def("control_matrix", &System::control_matrix)
      .def("diffusion_matrix", &System::diffusion_matrix)
      .def("jump_matrix", &System::jump_matrix)
      .def("state_cost", &System::state_cost)
      .def("terminal_cost", &System::terminal_cost)
      .def("noise_channels_constant", &System::noise_channels_constant)
      .def("control_lower", &System::control_lower)
      .def("control_upper", &System::control_upper)
      .def("control_init", &System::control_init)
      .def("default_initial_state", &System::default_initial_state);
  py::class_<python::PyBatchedSystem, System, std::shared_ptr<python::PyBatchedSystem>>(m, "BatchedSystem", R"(A jump diffusion of Eq. (2) and (4) whose functions are numpy callables over all samples.

Each callable gets the states of the samples still running as one (A, n) array (A = samples,
fewer once some diverged) and returns, for every row: drift (A, n) = f(x); control_matrix
(A, n, m) or one (n, m) shared by every row = G(x); state_cost (A,) = q(x); terminal_cost (A,)
= phi(x) (default 0); optionally diffusion_matrix (A, n, p) or (n, p) = B(x) with diffusion_dim,
jump_matrix (A, n, q) or (n, q) = H(x) with jump_dim (default H = B); without them B = H = G
(the noise enters through the controls, Section V). The lockstep implementation calls each once
per time step; elsewhere (the true system's step, reference/optimized rollouts) they get one row.
Wrong shapes, dtypes other than real numbers, or NaN from a finite state raise InvalidSetting
naming the callable.)")
      .def(py::init([](Eigen::Index state_dim, Eigen::Index control_dim, py::object drift, py::object control_matrix,
                       py::object state_cost, Vector initial_state, py::object terminal_cost,
                       py::object diffusion_matrix, py::object jump_matrix, std::optional<Eigen::Index> diffusion_dim,
                       std::optional<Eigen::Index> jump_dim, bool noise_channels_constant, py::object normalize_state,
                       std::optional<Vector> control_lower, std::optional<Vector> control_upper,
                       std::optional<Vector> control_init, py::object evaluate_task, std::string name) {
             return std::make_shared<python::PyBatchedSystem>(
                 std::move(name), state_dim, control_dim, diffusion_dim, jump_dim,
                 python::PyBatchedSystem::Callables{drift, control_matrix, diffusion_matrix, jump_matrix, state_cost,
                                                    terminal_cost, normalize_state, evaluate_task},
                 std::move(initial_state), std::move(control_lower), std::move(control_upper), std::move(control_init),
                 noise_channels_constant);
           }),
           py::kw_only(), py::arg("state_dim"), py::arg("control_dim"), py::arg("drift"), py::arg("control_matrix"),
           py::arg("state_cost"), py::arg("initial_state"), py::arg("terminal_cost") = py::none(),
           py::arg("diffusion_matrix") = py::none(), py::arg("jump_matrix") = py::none(),
           py::arg("diffusion_dim") = py::none(), py::arg("jump_dim") = py::none(),
           py::arg("noise_channels_constant") = false, py::arg("normalize_state") = py::none(),
           py::arg("control_lower") = py::none(), py::arg("control_upper") = py::none(),
           py::arg("control_init") = py::none(), py::arg("evaluate_task") = py::none(),
           py::arg("name") = "batched")
      .def("noise_through_controls", &python::PyBatchedSystem::noise_through_controls);
  py::class_<CartPole, System, std::shared_ptr<CartPole>>(m, "CartPole").def(py::init<>());
  py::class_<Quadrotor, System, std::shared_ptr<Quadrotor>>(m, "Quadrotor").def(py::init<>());
  py::class_<LinearSystem, System, std::shared_ptr<LinearSystem>>(m, "LinearSystem")
      .def(py::init([](Matrix A, Matrix G, Matrix B, Matrix H, Matrix Q, Matrix Q_final, Vector x0) {
             return std::make_shared<LinearSystem>(LinearSystemMatrices{A, G, B, H, Q, Q_final, x0});
           }),
           py::arg("A"), py::arg("G"), py::arg("B"), py::arg("H"), py::arg("Q"), py::arg("Q_final"), py::arg("x0"));

  m.def("update", &python::update, py::arg("settings"), py::arg("system"), py::arg("controls"),
        py::arg("iteration"), py::arg("implementation"));
  m.def("run", &python::run, py::arg("settings"), py::arg("system"), py::arg("trial"), py::arg("implementation"));
  m.def("compare", &python::compare, py::arg("settings"), py::arg("system"), py::arg("trials"),
        py::arg("implementation"));
  py::class_<python::PyController>(m, "Controller")
      .def(py::init<const std::string&, std::shared_ptr<System>, std::uint64_t, const std::string&>(),
           py::arg("settings"), py::arg("system"), py::arg("trial"), py::arg("implementation"))
      .def("command", &python::PyController::command, py::arg("x"))
      .def("controls", &python::PyController::controls)
      .def("set_controls", &python::PyController::set_controls, py::arg("controls"))
      .def("reset", &python::PyController::reset)
      .def("steps", &python::PyController::steps)
      .def("diagnostics", &python::PyController::diagnostics)
      .def("settings", &python::PyController::settings);
  m.def("setting_keys", [] {
    py::list keys;
    for (const engine::SettingField& f : engine::setting_fields()) keys.append(f.key);
    return keys;
  });
  m.def("implementations", [] {
    py::list names;
    for (const engine::Implementation& i : engine::implementations()) names.append(i.name);
    return names;
  });
  m.def("sample", &python::sample, py::arg("settings"), py::arg("system"), py::arg("iteration"), py::arg("stream"));
  m.def("default_settings", [](const std::string& system) {
    return python::to_python(engine::to_json(engine::default_config(system)));
  });
  m.def("wilson_interval", &engine::wilson_interval);
  m.def("mcnemar_p_value", &engine::mcnemar_p_value);
  m.def("median", &engine::median);
  m.def("provenance", [] { return python::to_python(engine::provenance()); });
}
