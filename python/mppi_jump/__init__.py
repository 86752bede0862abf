"""mppi_jump: information-theoretic MPC on jump diffusion processes, from Python.

The numbers are the program's (``mppi-jump``) bit for bit: settings are read by the same code
(the keys of ``mppi-jump --config`` JSON, see ``default_settings``), and the same library
functions run. Arrays are numpy, time-major: controls (N, m), states (T+1, n), per-sample
noise (M, N, p).

    import mppi_jump as mj
    s = mj.default_settings("cartpole") | {"samples": 200, "steps": 100}
    step = mj.update(s)                      # one iteration of Algorithm 1, with its trace
    episode = mj.run(s)                      # a closed-loop episode
    print(episode["success"], episode["running_cost"], episode["states"].shape)
    print(mj.compare(s, trials=3)["mcnemar_exact_p"])

Errors are raised as ``mppi_jump.InvalidSetting`` (a ValueError; the program's exit 2) and
``mppi_jump.NumericalError`` (an ArithmeticError; the program's exit 1), with the program's
messages.

Your own system, two ways; pass it as ``system=`` to run, update, compare, sample, Controller:

- ``mppi_jump.BatchedSystem(state_dim=n, control_dim=m, drift=f, control_matrix=G,
  state_cost=q, initial_state=x0, ...)``: numpy functions over all samples at once
  (``f(x[M, n]) -> [M, n]``, ``q(x[M, n]) -> [M]``, G one (n, m) or (M, n, m)), as
  pytorch_mppi's dynamics; the "lockstep" implementation (the default for it) calls each once
  per time step for all M samples. See ``help(mppi_jump.BatchedSystem)``.
- subclass ``mppi_jump.System`` (call ``super().__init__()``) and define its methods (see
  ``help(mppi_jump.System)``): every function is called once per sample and step, so it is slow
  (every call enters Python and holds the GIL): for prototyping.

A linear system with constant matrices is ``mppi_jump.LinearSystem`` (C++, fast).
docs/performance.md measures the three against each other.
"""
import json as _json

import numpy as _np

from ._core import (  # noqa: F401  (re-exported)
    BatchedSystem,
    CartPole,
    InvalidSetting,
    LinearSystem,
    NumericalError,
    Quadrotor,
    System,
    mcnemar_p_value,
    median,
    provenance,
    wilson_interval,
)
from . import _core

__version__ = _core.provenance()["version"]

__all__ = [
    "BatchedSystem", "CartPole", "Controller", "InvalidSetting", "LinearSystem", "NumericalError", "Quadrotor", "System",
    "compare", "default_settings", "implementations", "provenance", "run", "sample", "setting_keys", "update",
    "mcnemar_p_value", "wilson_interval",
]


def _implementation(implementation, system):
    """None: "lockstep" for a BatchedSystem (one call per step for all samples), else "optimized"."""
    if implementation is None:
        return "lockstep" if isinstance(system, BatchedSystem) else "optimized"
    return implementation


def _settings_text(settings):
    """The settings dict as JSON text (floats round-trip: Python writes the shortest repr)."""
    if settings is None:
        settings = {}
    if not isinstance(settings, dict):
        raise InvalidSetting("invalid config: must be a dict of settings (the keys of mppi-jump --config)")

    def plain(value):
        if isinstance(value, _np.ndarray):
            return value.tolist()
        if isinstance(value, _np.generic):
            return value.item()
        raise TypeError(f"{type(value).__name__} is not a setting value")

    def finite(key, value):
        if isinstance(value, (list, tuple, _np.ndarray)):
            for v in value:
                finite(key, v)
        elif isinstance(value, float) and not _np.isfinite(value):
            # JSON has no NaN or infinity, so the program cannot be given one in a file either.
            raise InvalidSetting(f"invalid {key}: must be a finite number (got {value})")

    for key, value in settings.items():
        finite(key, value)
    try:
        return _json.dumps(settings, default=plain, allow_nan=False)
    except (TypeError, ValueError) as error:
        raise InvalidSetting(f"invalid config: {error}") from None


class Controller:
    """MPPI in a loop of your own: ``u = ctrl.command(x)`` every control step.

    Algorithm 1's step from the observed state x: the iterations of the nominal sequence,
    u_0 returned (numpy array (m,)), the sequence shifted for the next call (warm start), the
    iteration counter that keys the sampling streams kept. Fed the true states of an episode it
    gives ``run``'s controls bit for bit. settings: the ``--config`` keys (``default_settings``);
    trial: whose sampler streams (as ``run(trial=)``); system: a shipped one by its settings'
    "system", or your own ``System`` or ``BatchedSystem``; implementation: a name of
    ``implementations()`` (default "lockstep" for a BatchedSystem, else "optimized"). Bad input
    raises ``InvalidSetting`` and leaves the controller usable.
    """

    def __init__(self, settings=None, *, system=None, trial=0, implementation=None):
        self._core = _core.Controller(_settings_text(settings), system, int(trial),
                                      _implementation(implementation, system))

    def command(self, x):
        """u_0 for the observed state x (n numbers), and the warm start for the next call."""
        return self._core.command(_np.asarray(x, dtype=float))

    def reset(self):
        """Back to the start: u_init repeated, iteration 0."""
        self._core.reset()

    def set_controls(self, controls):
        """Your own warm start: the nominal sequence, shape (horizon, m)."""
        controls = _np.asarray(controls, dtype=float)
        if controls.ndim == 1:
            controls = controls.reshape(-1, 1)
        self._core.set_controls(controls)

    @property
    def controls(self):
        """The nominal sequence the next command starts from, shape (horizon, m)."""
        return self._core.controls()

    @property
    def steps(self):
        """Control steps taken since the start (or the last reset)."""
        return self._core.steps()

    @property
    def diagnostics(self):
        """The last iteration's weights: effective_sample_size, min_cost, nonfinite_costs, ..."""
        return self._core.diagnostics()

    @property
    def settings(self):
        """The settings as resolved (every key)."""
        return self._core.settings()


def setting_keys():
    """Every settings key (the program's --config keys and flags), from the engine's one table."""
    return _core.setting_keys()


def implementations():
    """The registered implementations ("reference", "optimized", "lockstep"): the same numbers bit
    for bit on the same system. "lockstep" steps all samples together: one call per step of a
    BatchedSystem's functions (and per-sample calls, serially, for any other system)."""
    return _core.implementations()


def default_settings(system="cartpole"):
    """The program's defaults for a shipped system ("cartpole" or "quadrotor"), as a dict."""
    return _core.default_settings(system)


def update(settings=None, *, controls=None, iteration=0, system=None, implementation=None):
    """One iteration of Algorithm 1 from the initial state (``mppi-jump update --trace``).

    controls: the nominal sequence, shape (horizon, m); default u_init repeated.
    Returns the trace: settings, initial_state, controls_before, controls_after (N, m),
    diagnostics (nonfinite_costs, infinite_costs, min_cost, effective_sample_size,
    free_energy_estimate), and per sample: weights, state_cost, importance_cost (M,),
    jumps (M, N), noise (M, N, p), marks (M, N, q), perturbation (M, N, m).
    implementation (here and in run, compare): a name of ``implementations()``; default
    "lockstep" for a BatchedSystem, else "optimized".
    """
    if controls is not None:
        controls = _np.asarray(controls, dtype=float)
        if controls.ndim == 1:
            controls = controls.reshape(-1, 1)
    return _core.update(_settings_text(settings), system, controls, int(iteration),
                        _implementation(implementation, system))


def run(settings=None, *, trial=0, system=None, implementation=None):
    """A closed-loop episode of Algorithm 1 (``mppi-jump run``); trial t has its own noise.

    Returns success, outcome, aborted, running_cost, states (T+1, n), controls (T, m),
    true_diffusion (T, p), true_jumps (T,), true_marks (T, q), the effective sample size of
    every iteration, and the settings.
    """
    return _core.run(_settings_text(settings), system, int(trial), _implementation(implementation, system))


def sample(settings=None, *, iteration=0, stream="sampling", system=None):
    """The noise of one iteration's samples (``mppi-jump sample``): eps (M, N, p), jump (M, N),
    mark (M, N, q); stream="true": the true system's noise of trial ``iteration`` over the
    episode (1, steps, ·)."""
    return _core.sample(_settings_text(settings), system, int(iteration), stream)


def compare(settings=None, *, trials=1, system=None, implementation=None):
    """New (jump-aware) against old (Gaussian-only) MPPI on the same disturbances, trial by
    trial (``mppi-jump compare --json``): successes, 95 % Wilson intervals, mean running cost,
    the exact McNemar p-value of the paired trials, and every episode."""
    # The engine's compare (mppi_jump::engine::compare_controllers), as the program's.
    return _core.compare(_settings_text(settings), system, int(trials), _implementation(implementation, system))
