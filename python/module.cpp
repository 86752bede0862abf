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
#include "systems.hpp"

namespace py = pybind11;
using nlohmann::json;

namespace mppi_jump::python {
namespace {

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
    r.owned = engine::make_system(r.config);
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
  out["temperatures"] = py::cast(e.temperatures);  // R8's λ' per iteration; empty at a fixed λ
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
