#!/usr/bin/python3
"""A pendulum of your own, hit by Poisson jumps, held upright by mppi_jump.Controller in a loop
you write: the jump-aware sampler ("new") and the Gaussian-only one ("old") on the same
disturbances.

The pendulum (theta = 0 hanging, pi upright) is a mppi_jump.System written in numpy; its
torque, the Brownian noise and the jumps enter through the same channel (B = H = G, Section V).
The world is this script's own: Euler steps with its own random numbers (numpy), a jump with
probability nu*dt per step whose mark moves the torque channel (jump_scaling "algorithm1").
The controller only sees the state.

    PYTHONPATH=build/python python3 examples/python/pendulum.py [--steps 150] [--batched]
A per-sample Python System is slow (every call enters Python, once per sample and step): about
10 s on 2 cores. With --batched the same pendulum is a mppi_jump.BatchedSystem, its numpy
functions called once per step for all samples (the "lockstep" implementation): the same
numbers up to the last bits (numpy's vectorised sin on a row vs math.sin), several times faster
(docs/performance.md). Exit 0 when it ran, whatever the controllers achieved (that is the result
it prints, not an error).
"""
import argparse
import math
import sys

import numpy as np

import mppi_jump as mj

GRAVITY_OVER_LENGTH, DAMPING, INERTIA = 9.81, 0.1, 1.0
TORQUE_LIMIT = 15.0


class Pendulum(mj.System):
    """dtheta = omega dt; domega = (-g/l sin(theta) - b omega) dt + (u dt + dw + dP)/I."""

    def name(self): return "pendulum"
    def state_dim(self): return 2
    def control_dim(self): return 1
    def diffusion_dim(self): return 1
    def jump_dim(self): return 1

    def drift(self, x):
        return np.array([x[1], -GRAVITY_OVER_LENGTH * math.sin(x[0]) - DAMPING * x[1]])

    def control_matrix(self, x): return np.array([[0.0], [1.0 / INERTIA]])
    def diffusion_matrix(self, x): return self.control_matrix(x)
    def jump_matrix(self, x): return self.control_matrix(x)
    def noise_channels_constant(self): return True

    def state_cost(self, x):
        up = 1.0 - math.cos(x[0] - math.pi)  # 0 upright, 2 hanging
        return 200.0 * up * up + 0.1 * x[1] * x[1]

    def terminal_cost(self, x): return 0.0
    def control_lower(self): return np.array([-TORQUE_LIMIT])
    def control_upper(self): return np.array([TORQUE_LIMIT])
    def default_initial_state(self): return np.array([math.pi - 0.4, 0.0])

    def evaluate_task(self, states, dt):
        return (True, "")  # this script judges the task itself (below)


# The same pendulum, batched: every function gets the states of all samples, x of shape (M, 2).
def batched_drift(x):
    return np.stack([x[:, 1], -GRAVITY_OVER_LENGTH * np.sin(x[:, 0]) - DAMPING * x[:, 1]], axis=1)


def batched_state_cost(x):
    up = 1.0 - np.cos(x[:, 0] - math.pi)
    return 200.0 * up * up + 0.1 * x[:, 1] * x[:, 1]


def batched_pendulum():
    return mj.BatchedSystem(
        state_dim=2, control_dim=1, name="pendulum (batched)",
        drift=batched_drift,
        control_matrix=lambda x: np.array([[0.0], [1.0 / INERTIA]]),  # one G for every sample; B = H = G
        state_cost=batched_state_cost,
        initial_state=[math.pi - 0.4, 0.0], control_lower=[-TORQUE_LIMIT], control_upper=[TORQUE_LIMIT])


def upright_error(theta):
    return abs(math.remainder(theta - math.pi, 2 * math.pi))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=100, help="control steps (dt 0.02 s)")
    p.add_argument("--seed", type=int, default=3, help="the world's random numbers")
    p.add_argument("--batched", action="store_true",
                   help="the pendulum as a mppi_jump.BatchedSystem (numpy over all samples, one call per step)")
    a = p.parse_args()
    settings = {"samples": 64, "horizon": 40, "dt": 0.02, "lambda": 0.5, "sigma_d": 1.0,
                "nu": 2.0, "sigma_j": 4.0, "seed": 11, "steps": a.steps, "initial_state": [math.pi - 0.4, 0.0]}
    dt, nu = settings["dt"], settings["nu"]
    # The same disturbances for both controllers: drawn once, up front.
    rng = np.random.default_rng(a.seed)
    brownian = rng.normal(0.0, math.sqrt(settings["sigma_d"]), a.steps)
    jumps = rng.random(a.steps) < nu * dt
    marks = rng.normal(0.0, math.sqrt(settings["sigma_j"]), a.steps)
    system = batched_pendulum() if a.batched else Pendulum()
    for sampler in ("new", "old"):
        # A BatchedSystem runs on "lockstep" (its default): all samples stepped together, one call
        # per step. A per-sample System on "reference": called serially (optimized would run its
        # samples on threads that wait for the GIL in turn).
        ctrl = mj.Controller(settings | {"controller": sampler}, system=system,
                             implementation=None if a.batched else "reference")
        x = np.array(settings["initial_state"])
        worst_late = 0.0
        for t in range(a.steps):
            u = ctrl.command(x)                      # your loop: observe, command, apply
            noise = brownian[t] * math.sqrt(dt) + (marks[t] * math.sqrt(dt) if jumps[t] else 0.0)
            accel = -GRAVITY_OVER_LENGTH * math.sin(x[0]) - DAMPING * x[1]
            x = np.array([x[0] + x[1] * dt, x[1] + (accel + u[0] / INERTIA) * dt + noise / INERTIA])
            if t >= a.steps - int(1.0 / dt):
                worst_late = max(worst_late, upright_error(x[0]))
        success = worst_late < 0.3
        print(f"{sampler} ({'jump-aware' if sampler == 'new' else 'Gaussian-only'}): "
              f"{'success' if success else 'failure'}: within {worst_late:.3f} rad of upright over the last "
              f"second; {int(jumps.sum())} jumps; last ESS {ctrl.diagnostics['effective_sample_size']:.1f} "
              f"of {settings['samples']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
