#pragma once
// The Python module's systems written in Python: PythonSystem (a mppi_jump.System subclass, one
// call per sample and step) and PyBatchedSystem (mppi_jump.BatchedSystem, numpy callables over
// all samples, one call per step on the lockstep rollouts). Included by module.cpp only.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "mppi_jump/lockstep.hpp"
#include "mppi_jump/system.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::python {

namespace py = pybind11;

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
  // The states as the callables get them: a fresh (A, n) array, one row per sample, which is
  // the first A rows of an (A + 1, n) allocation. numpy's overlap test for a strided view such
  // as x[:, 2] reaches one stride past its last element; when the allocator has put another
  // array there (the function's own output, often), numpy takes its scalar loop for sin, cos, exp
  // instead of the SIMD one, whose last bits differ (numpy 1.24 on AVX-512: cos(x[:, 2]) was the
  // libm value in one call and the SIMD value in the next, for the same x, so lockstep and the
  // reference disagreed by an ulp now and then, as the heap happened to be laid out). The
  // padding row keeps that reach inside this array, so a row gets the same bits in a batch as
  // alone, whatever the heap.
  py::array_t<double> rows(const Matrix& X) const {
    const auto A = static_cast<py::ssize_t>(X.cols()), n = static_cast<py::ssize_t>(n_);
    py::array_t<double> padded({A + 1, n});
    double* data = padded.mutable_data();
    std::copy(X.data(), X.data() + X.size(), data);
    std::fill(data + X.size(), data + X.size() + n, 0.0);
    return py::array_t<double>({A, n}, {n * static_cast<py::ssize_t>(sizeof(double)), static_cast<py::ssize_t>(sizeof(double))},
                               data, padded);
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

}  // namespace mppi_jump::python
