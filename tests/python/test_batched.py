"""Batched Python systems (issue 20): mppi_jump.BatchedSystem and the "lockstep" implementation.

- lockstep on the shipped C++ cart pole is the reference bit for bit (the same noise keys and the
  same per-sample functions, in the same order; only the loops over samples and steps exchanged);
- a BatchedSystem is the same numbers under lockstep (one call per step, M rows) as under the
  reference and optimized (one call per sample and step, one row): exact, numpy's elementwise
  operations give a row the same bits in a batch as alone;
- the numpy cart pole (examples/python/numpy_cartpole.py) against the C++ one, and against the
  same numpy written per sample as a mppi_jump.System: within stated tolerances, with the reason;
- bad callables, shapes, dtypes, NaN and settings raise InvalidSetting with the engine's message,
  and a Controller stays usable after one.
"""
import math
import os
import sys

import numpy as np
import pytest

import mppi_jump as mj

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python"))
import numpy_cartpole  # noqa: E402

CARTPOLE = {"system": "cartpole", "samples": 32, "horizon": 20, "steps": 10, "nu": 3.0, "sigma_j": 2.5,
            "exploration": 1.7, "lambda": 0.9, "seed": 12345, "iterations": 2}
PER_SAMPLE_KEYS = ("weights", "state_cost", "importance_cost", "noise", "marks", "perturbation", "jumps")


def assert_same_update(a, b, what):
    for key in PER_SAMPLE_KEYS + ("controls_after",):
        assert np.array_equal(a[key], b[key], equal_nan=True), f"{what}: {key} differs"
    assert a["diagnostics"] == b["diagnostics"] or str(a["diagnostics"]) == str(b["diagnostics"]), what


# --- lockstep on C++ systems: the reference's bits ----------------------------------------------

@pytest.mark.parametrize("law", ["is", "sg"])
@pytest.mark.parametrize("controller", ["new", "old"])
@pytest.mark.parametrize("importance_noise", ["combined", "brownian"])
def test_lockstep_on_the_cpp_cartpole_is_the_reference_bit_for_bit(law, controller, importance_noise):
    s = CARTPOLE | {"law": law, "controller": controller, "importance_noise": importance_noise}
    assert_same_update(mj.update(s, iteration=5, implementation="lockstep"),
                       mj.update(s, iteration=5, implementation="reference"), "update")
    a, b = mj.run(s, trial=2, implementation="lockstep"), mj.run(s, trial=2, implementation="reference")
    assert np.array_equal(a["states"], b["states"]) and np.array_equal(a["controls"], b["controls"])
    assert a["running_cost"] == b["running_cost"] and a["effective_sample_sizes"] == b["effective_sample_sizes"]


def test_lockstep_on_the_cpp_quadrotor_is_the_reference_bit_for_bit():
    s = {"system": "quadrotor", "samples": 10, "horizon": 5, "steps": 3, "nu": 2.0,
         "sigma_j": [5.0, 4.0, 3.0, 2.0], "seed": 77}
    assert_same_update(mj.update(s, implementation="lockstep"), mj.update(s, implementation="reference"), "quadrotor")


# --- a BatchedSystem: one call per step, the same numbers on every implementation -----------------

def test_a_batched_system_is_called_once_per_step_with_all_samples():
    calls = {"drift": [], "control_matrix": [], "state_cost": [], "terminal_cost": []}

    def counted(name, f):
        def g(x):
            calls[name].append(x.shape)
            return f(x)
        return g

    system = mj.BatchedSystem(state_dim=4, control_dim=1, initial_state=np.zeros(4),
                              **{k: counted(k, getattr(numpy_cartpole, k)) for k in calls})
    s = CARTPOLE | {"iterations": 1}
    mj.update(s, system=system)  # the default for a BatchedSystem: lockstep
    N, M = s["horizon"], s["samples"]
    for name in ("drift", "control_matrix", "state_cost"):
        assert calls[name] == [(M, 4)] * N, name
    assert calls["terminal_cost"] == [(M, 4)]


@pytest.mark.parametrize("law", ["is", "sg"])
@pytest.mark.parametrize("controller", ["new", "old"])
def test_a_batched_system_gives_the_same_numbers_on_every_implementation(law, controller):
    s = CARTPOLE | {"law": law, "controller": controller}
    system = numpy_cartpole.batched()
    lock = mj.update(s, system=system, iteration=3, implementation="lockstep")
    for implementation in ("reference", "optimized"):
        assert_same_update(lock, mj.update(s, system=system, iteration=3, implementation=implementation),
                           implementation)
    a = mj.run(s, system=system)
    b = mj.run(s, system=system, implementation="reference")
    assert np.array_equal(a["states"], b["states"]) and a["running_cost"] == b["running_cost"]
    assert a["outcome"] == b["outcome"]


def test_a_batched_system_with_its_own_noise_matrices_is_the_reference_on_it():
    # B(x) depends on the state (K = B⁺G and J = B⁺H per sample and step, errata E5), H ≠ B.
    def drift(x): return np.stack([x[:, 1], -x[:, 0] - 0.2 * x[:, 1]], axis=1)
    def control_matrix(x): return np.array([[0.0], [1.0]])
    def diffusion_matrix(x):
        B = np.zeros((x.shape[0], 2, 2))
        B[:, 0, 0] = 1.0 + 0.5 * np.sin(x[:, 0])
        B[:, 1, 0] = 0.3
        B[:, 1, 1] = 2.0 + np.cos(x[:, 1])
        return B
    def jump_matrix(x): return np.array([[0.4], [1.0]])
    def state_cost(x): return x[:, 0] * x[:, 0] + 0.5 * x[:, 1] * x[:, 1]

    system = mj.BatchedSystem(state_dim=2, control_dim=1, drift=drift, control_matrix=control_matrix,
                              diffusion_matrix=diffusion_matrix, diffusion_dim=2, jump_matrix=jump_matrix, jump_dim=1,
                              state_cost=state_cost, initial_state=[0.8, -0.5])
    assert not system.noise_through_controls()
    s = {"samples": 16, "horizon": 12, "steps": 5, "dt": 0.05, "sigma_d": [[1.0, 0.2], [0.2, 0.5]],
         "nu": 4.0, "sigma_j": 2.0, "exploration": 1.5, "seed": 9}
    lock = mj.update(s, system=system)
    assert_same_update(lock, mj.update(s, system=system, implementation="reference"), "reference")
    assert lock["jumps"].any()


# --- the numpy cart pole against the C++ one and against itself per sample -------------------------

# numpy's sin and cos are not SLEEF's (mppi_jump/elementary.hpp): they may differ by an ulp, every
# other operation is the C++ template's in its order. Measured (32 samples, 20 steps, 2 iterations):
# importance costs within 5e-16 relative, controls within 1.2e-13, an episode's states (10 steps)
# within 6e-13. The bounds below leave a factor of 1000 or more for other numpy builds (their
# SIMD sin/cos).
COST_RTOL, CONTROL_ATOL, STATE_ATOL = 1e-12, 1e-10, 1e-9


@pytest.mark.parametrize("law", ["is", "sg"])
def test_the_numpy_cartpole_is_the_cpp_cartpole_within_the_sine_rounding(law):
    s = CARTPOLE | {"law": law}
    ours = mj.update(s, system=numpy_cartpole.batched(), iteration=4)
    cpp = mj.update(s, iteration=4, implementation="reference")
    # The noise is the engine's, not the system's: exact.
    for key in ("noise", "marks", "jumps"):
        assert np.array_equal(ours[key], cpp[key]), key
    np.testing.assert_allclose(ours["state_cost"], cpp["state_cost"], rtol=COST_RTOL, atol=0)
    np.testing.assert_allclose(ours["importance_cost"], cpp["importance_cost"], rtol=COST_RTOL, atol=0)
    np.testing.assert_allclose(ours["controls_after"], cpp["controls_after"], rtol=0, atol=CONTROL_ATOL)
    a = mj.run(s, system=numpy_cartpole.batched())
    b = mj.run(s, implementation="reference")
    np.testing.assert_allclose(a["states"], b["states"], rtol=0, atol=STATE_ATOL)


def test_the_numpy_cartpole_batched_against_per_sample():
    # The per-sample mppi_jump.System declares B = H = G as matrices, so the engine computes
    # K = B⁺G and J = B⁺H by a pseudo-inverse (System::noise_channels), within an ulp or so of
    # the exact K = J = I a BatchedSystem without diffusion_matrix has: the only difference.
    s = CARTPOLE
    batched = mj.update(s, system=numpy_cartpole.batched(), iteration=1)
    per_sample = mj.update(s, system=numpy_cartpole.PerSample(), iteration=1, implementation="reference")
    for key in ("jumps", "marks"):
        assert np.array_equal(batched[key], per_sample[key]), key
    np.testing.assert_allclose(batched["importance_cost"], per_sample["importance_cost"], rtol=COST_RTOL, atol=0)
    np.testing.assert_allclose(batched["controls_after"], per_sample["controls_after"], rtol=0, atol=CONTROL_ATOL)


def test_a_batched_system_in_the_users_loop():
    system = numpy_cartpole.batched()
    episode = mj.run(CARTPOLE, system=system, trial=1)
    ctrl = mj.Controller(CARTPOLE, system=system, trial=1)
    for t in range(len(episode["controls"])):
        assert np.array_equal(ctrl.command(episode["states"][t]), episode["controls"][t]), t


# --- bad input: InvalidSetting with the engine's message, the controller usable ----------------

def good(**changes):
    kwargs = dict(state_dim=4, control_dim=1, drift=numpy_cartpole.drift, control_matrix=numpy_cartpole.control_matrix,
                  state_cost=numpy_cartpole.state_cost, initial_state=np.zeros(4))
    return mj.BatchedSystem(**(kwargs | changes))


@pytest.mark.parametrize("changes,message", [
    ({"drift": lambda x: x[:, :3]},
     r"^invalid system: drift\(x\) must return an array of shape \(32, 4\) for x of shape \(32, 4\) \(got \(32, 3\)\)$"),
    ({"drift": lambda x: x[0]}, r"^invalid system: drift\(x\) must return an array of shape \(32, 4\) .*\(got \(4,\)\)$"),
    ({"control_matrix": lambda x: np.zeros((4, 2))},
     r"^invalid system: control_matrix\(x\) must return an array of shape \(32, 4, 1\) or \(4, 1\) "
     r"for x of shape \(32, 4\) \(got \(4, 2\)\)$"),
    ({"state_cost": lambda x: numpy_cartpole.state_cost(x)[:, None]},
     r"^invalid system: state_cost\(x\) must return an array of shape \(32,\) .*\(got \(32, 1\)\)$"),
    ({"state_cost": lambda x: numpy_cartpole.state_cost(x) + 0j},
     r"^invalid system: state_cost\(x\) must return real numbers \(got dtype complex128\)$"),
    ({"drift": lambda x: np.full(x.shape, "a")}, r"^invalid system: drift\(x\) must return real numbers \(got dtype <U1\)$"),
    ({"drift": lambda x: [[None] * 4] * len(x)}, r"^invalid system: drift\(x\) must return real numbers \(got dtype object\)$"),
    ({"state_cost": lambda x: np.where(x[:, 0] > 1e9, 0.0, np.nan)},
     r"^invalid system: state_cost\(x\) returned NaN in row 0, whose state is finite"),
    ({"terminal_cost": lambda x: np.full(len(x), np.nan)}, r"^invalid system: terminal_cost\(x\) returned NaN in row 0"),
])
def test_a_wrong_callable_is_an_error_naming_it(changes, message):
    with pytest.raises(mj.InvalidSetting, match=message):
        mj.update(CARTPOLE, system=good(**changes))
    with pytest.raises(mj.InvalidSetting, match=message.replace("32", "1")):
        mj.update(CARTPOLE, system=good(**changes), implementation="reference")  # one row per call


@pytest.mark.parametrize("changes,message", [
    ({"drift": 3.0}, r"^invalid system: drift must be callable \(got float\)$"),
    ({"state_dim": 0}, r"^invalid system: state_dim must be >= 1 \(got 0\)$"),
    ({"initial_state": [0.0, 0.0]}, r"^invalid system: initial_state must have 4 numbers \(got 2\)$"),
    ({"initial_state": [0.0, 0.0, math.nan, 0.0]}, r"^invalid initial_state: "),
    ({"control_lower": [-1.0, -2.0]}, r"^invalid system: control_lower must have 1 numbers \(got 2\)$"),
    ({"diffusion_matrix": numpy_cartpole.control_matrix}, r"^invalid system: diffusion_matrix needs diffusion_dim"),
    ({"jump_matrix": numpy_cartpole.control_matrix}, r"^invalid system: jump_matrix needs diffusion_matrix"),
])
def test_a_wrong_construction_is_an_error(changes, message):
    with pytest.raises(mj.InvalidSetting, match=message):
        good(**changes)


def test_bad_settings_are_the_engines_messages():
    system = good()
    with pytest.raises(mj.InvalidSetting, match=r"^invalid samples: must be >= 1 \(got -5\)$"):
        mj.run(CARTPOLE | {"samples": -5}, system=system)
    with pytest.raises(mj.InvalidSetting, match=r"^invalid samples: must be >= 1 \(got -5\)$"):
        mj.Controller(CARTPOLE | {"samples": -5}, system=system)
    with pytest.raises(mj.InvalidSetting, match=r"^invalid initial_state: must have 4 components \(got 2\)$"):
        mj.run(CARTPOLE | {"initial_state": [0.0, 1.0]}, system=system)
    with pytest.raises(mj.InvalidSetting, match=r"^invalid implementation: must be reference, optimized or lockstep"):
        mj.run(CARTPOLE, system=system, implementation="fast")


def test_the_controller_stays_usable_after_a_callable_fails():
    broken = {"now": False}

    def drift(x):
        f = numpy_cartpole.drift(x)
        return f[:, :2] if broken["now"] else f

    ctrl = mj.Controller(CARTPOLE, system=good(drift=drift))
    fresh = mj.Controller(CARTPOLE, system=good())
    x = np.array([0.1, 0.0, 0.3, 0.0])
    broken["now"] = True
    with pytest.raises(mj.InvalidSetting, match=r"^invalid system: drift\(x\) must return an array of shape"):
        ctrl.command(x)
    with pytest.raises(mj.InvalidSetting, match=r"^invalid x: "):
        ctrl.command([0.0, math.nan, 0.0, 0.0])
    assert ctrl.steps == 0
    broken["now"] = False
    for _ in range(3):
        assert np.array_equal(ctrl.command(x), fresh.command(x))

    def raises(x):
        raise RuntimeError("the model exploded")

    with pytest.raises(RuntimeError, match="the model exploded"):
        mj.Controller(CARTPOLE, system=good(state_cost=raises)).command(x)


def test_the_states_keep_numpys_overlap_reach_inside_their_array():
    # numpy's overlap test for a strided view x[:, j] reaches one row past x's last row; when the
    # allocator had put another array there (often the function's own output), numpy took its
    # scalar loop for cos instead of the SIMD one, and a row's bits depended on the heap (this
    # file's lockstep-against-reference checks failed about every other run under
    # MALLOC_PERTURB_=165). The states are the first A rows of an (A + 1)-row array, so that
    # reach stays inside it, and cos of a column is the SIMD value in every call.
    seen = []

    def drift(x):
        base = x.base
        reach_end = x.ctypes.data + x.strides[0] * x.shape[0] + x.itemsize * x.shape[1]
        seen.append((base is not None and base.ctypes.data <= x.ctypes.data and
                     reach_end <= base.ctypes.data + base.nbytes,
                     np.array_equal(np.cos(x[:, 2]), np.cos(np.ascontiguousarray(x[:, 2])))))
        return numpy_cartpole.drift(x)

    for implementation in ("lockstep", "reference"):
        mj.update(CARTPOLE, system=good(drift=drift), implementation=implementation)
    assert seen and all(inside for inside, _ in seen)
    assert all(same for _, same in seen)


def test_a_sample_that_diverges_leaves_the_batch():
    # drift is inf beyond |x| > 0.05 m: such a sample's state is inf after its step, and from then on
    # it is no longer passed (the rows shrink), as the reference stops calling for it.
    rows = []

    def drift(x):
        rows.append(len(x))
        f = numpy_cartpole.drift(x)
        f[np.abs(x[:, 0]) > 0.05, 1] = np.inf
        return f

    system = good(drift=drift)
    s = CARTPOLE | {"sigma_d": 1.0, "iterations": 1}  # 25 of 32 samples diverge, at different steps
    lock = mj.update(s, system=system)
    assert rows[0] == s["samples"] and rows[-1] < rows[0] and rows == sorted(rows, reverse=True)
    assert 0 < lock["diagnostics"]["nonfinite_costs"] < s["samples"]
    assert_same_update(lock, mj.update(s, system=system, implementation="reference"), "diverging")
