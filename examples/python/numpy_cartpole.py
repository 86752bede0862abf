"""The shipped cart pole (reference/include/mppi_jump/physics/cartpole.hpp) written in numpy,
twice: as a mppi_jump.BatchedSystem (each function over all samples at once, rows = samples)
and as a per-sample mppi_jump.System (each method on one state). Both write the C++ template's
operations in its order, so they differ from mppi_jump.CartPole only in sin and cos (numpy's,
not SLEEF's): the tests (tests/python/test_batched.py) and the bench (bench/python_systems.py)
use the three side by side.

    import mppi_jump as mj, numpy_cartpole
    episode = mj.run(mj.default_settings("cartpole"), system=numpy_cartpole.batched())
"""
import math

import numpy as np

import mppi_jump as mj

CART_MASS, POLE_MASS, POLE_LENGTH, GRAVITY = 1.0, 1.0, 1.0, 9.81
FORCE_LIMIT = 5.0
W_POSITION, W_VELOCITY, W_ANGLE, W_ANGULAR_VELOCITY = 1.0, 1.0, 500.0, 1.0
TERMINAL_WEIGHT = 0.0
SUCCESS_ANGLE, SUCCESS_WINDOW = 0.3, 1.0


# --- Batched: x is (M, 4), one row per sample ---------------------------------------------------

def drift(x):
    """f(x) of Eq. (4), (M, 4): the accelerations with no force."""
    s, c, w = np.sin(x[:, 2]), np.cos(x[:, 2]), x[:, 3]
    d = CART_MASS + POLE_MASS * s * s
    f = np.empty_like(x)
    f[:, 0] = x[:, 1]
    f[:, 1] = POLE_MASS * s * (POLE_LENGTH * w * w + GRAVITY * c) / d
    f[:, 2] = w
    f[:, 3] = (-POLE_MASS * POLE_LENGTH * w * w * c * s - (CART_MASS + POLE_MASS) * GRAVITY * s) / (POLE_LENGTH * d)
    return f


def control_matrix(x):
    """G(x) of Eq. (4), (M, 4, 1): how the force enters."""
    s, c = np.sin(x[:, 2]), np.cos(x[:, 2])
    d = CART_MASS + POLE_MASS * s * s
    G = np.zeros((x.shape[0], 4, 1))
    G[:, 1, 0] = 1.0 / d
    G[:, 3, 0] = -c / (POLE_LENGTH * d)
    return G


def state_cost(x):
    """q(x) of Eq. (3), (M,): 1 + cos(theta) is 0 upright, 2 hanging."""
    up = 1.0 + np.cos(x[:, 2])
    return (W_POSITION * x[:, 0] * x[:, 0] + W_VELOCITY * x[:, 1] * x[:, 1] + W_ANGLE * up * up +
            W_ANGULAR_VELOCITY * x[:, 3] * x[:, 3])


def terminal_cost(x):
    """phi(x) of Eq. (1), (M,)."""
    return TERMINAL_WEIGHT * state_cost(x)


def evaluate_task(states, dt):
    """The C++ cart pole's task: upright (within 0.3 rad) through the final second."""
    window = math.ceil(SUCCESS_WINDOW / dt)
    if len(states) - 1 < window:
        return False, "episode shorter than the success window"
    off = np.abs(np.remainder(states[-window - 1:, 2] - math.pi + math.pi, 2 * math.pi) - math.pi)
    return bool(off.max() <= SUCCESS_ANGLE), f"{off.max():.2f} rad from upright within the final {SUCCESS_WINDOW} s"


def batched(**overrides):
    """The cart pole as a mppi_jump.BatchedSystem (B = H = G: the noise enters with the force)."""
    return mj.BatchedSystem(state_dim=4, control_dim=1, drift=drift, control_matrix=control_matrix,
                            state_cost=state_cost, terminal_cost=terminal_cost, initial_state=np.zeros(4),
                            control_lower=[-FORCE_LIMIT], control_upper=[FORCE_LIMIT],
                            evaluate_task=evaluate_task, name="numpy cartpole", **overrides)


# --- Per sample: x is (4,) ----------------------------------------------------------------------

class PerSample(mj.System):
    """The same cart pole as a per-sample mppi_jump.System: each method is the batched function
    on one row (numpy's sin and cos on a scalar: the same values as on a row)."""

    def __init__(self):
        super().__init__()

    def name(self): return "numpy cartpole, per sample"
    def state_dim(self): return 4
    def control_dim(self): return 1
    def diffusion_dim(self): return 1
    def jump_dim(self): return 1
    def drift(self, x): return drift(x[None, :])[0]
    def control_matrix(self, x): return control_matrix(x[None, :])[0]
    def diffusion_matrix(self, x): return self.control_matrix(x)
    def jump_matrix(self, x): return self.control_matrix(x)
    def noise_channels_constant(self): return True
    def state_cost(self, x): return float(state_cost(x[None, :])[0])
    def terminal_cost(self, x): return float(terminal_cost(x[None, :])[0])
    def control_lower(self): return np.array([-FORCE_LIMIT])
    def control_upper(self): return np.array([FORCE_LIMIT])
    def default_initial_state(self): return np.zeros(4)
    def evaluate_task(self, states, dt): return evaluate_task(states, dt)


class PerSampleScalar(PerSample):
    """The same cart pole per sample in plain Python floats (math.sin, no numpy but the returned
    arrays): the fastest a per-sample Python system usually gets (the bench's second row)."""

    def name(self): return "python cartpole, per sample, scalar"

    def drift(self, x):
        s, c, w = math.sin(x[2]), math.cos(x[2]), x[3]
        d = CART_MASS + POLE_MASS * s * s
        return np.array([x[1], POLE_MASS * s * (POLE_LENGTH * w * w + GRAVITY * c) / d, w,
                         (-POLE_MASS * POLE_LENGTH * w * w * c * s - (CART_MASS + POLE_MASS) * GRAVITY * s) /
                         (POLE_LENGTH * d)])

    def control_matrix(self, x):
        s, c = math.sin(x[2]), math.cos(x[2])
        d = CART_MASS + POLE_MASS * s * s
        return np.array([[0.0], [1.0 / d], [0.0], [-c / (POLE_LENGTH * d)]])

    def state_cost(self, x):
        up = 1.0 + math.cos(x[2])
        return (W_POSITION * x[0] * x[0] + W_VELOCITY * x[1] * x[1] + W_ANGLE * up * up +
                W_ANGULAR_VELOCITY * x[3] * x[3])

    def terminal_cost(self, x): return TERMINAL_WEIGHT * self.state_cost(x)
