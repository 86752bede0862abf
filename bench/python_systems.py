#!/usr/bin/python3
"""What a Python system costs: ns per sample-step of one MPPI iteration (Controller.command with
iterations 1) on the cart pole, written four ways, with the same settings and the same noise:

  per-sample numpy    examples/python/numpy_cartpole.PerSample (a mppi_jump.System): the batched
                      numpy functions on one row, called once per sample and step;
                      implementation "reference" (serial; "optimized" threads only wait for the
                      GIL in turn)
  per-sample scalar   numpy_cartpole.PerSampleScalar: the same in plain floats (math.sin), the
                      fastest per-sample Python usually gets
  batched numpy       numpy_cartpole.batched() (a mppi_jump.BatchedSystem): f, G, q called once
                      per step for all samples; implementation "lockstep"
  C++                 mppi_jump.CartPole on "reference", "lockstep" and "optimized" (batched
                      SIMD kernel, OpenMP threads: OMP_NUM_THREADS, default all cores)

    PYTHONPATH=build/python python3 bench/python_systems.py [--samples 64 256 1024] [--horizon 50]
The table goes to stdout (docs/performance.md records one run); --quick is a smoke run (ctest).
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "python"))
import mppi_jump as mj  # noqa: E402
import numpy_cartpole  # noqa: E402


def seconds_per_command(system, implementation, settings, repeats, budget):
    """Median wall time of one command (one iteration) over `repeats` calls, after one warm-up;
    fewer calls when they would take longer than `budget` seconds in all."""
    ctrl = mj.Controller(settings, system=system, implementation=implementation)
    x = np.array([0.0, 0.0, 0.3, 0.0])
    start = time.perf_counter()
    ctrl.command(x)  # warm-up (and the first Python calls' imports)
    first = time.perf_counter() - start
    runs = max(1, min(repeats, int(budget / max(first, 1e-9))))
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        ctrl.command(x)
        times.append(time.perf_counter() - start)
    return statistics.median(times), runs


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--samples", type=int, nargs="+", default=[64, 256, 1024])
    p.add_argument("--horizon", type=int, default=50)
    p.add_argument("--repeats", type=int, default=15, help="commands timed per row (median)")
    p.add_argument("--budget", type=float, default=20.0, help="seconds at most per row")
    p.add_argument("--quick", action="store_true", help="a smoke run: 16 samples, horizon 5, 2 repeats")
    a = p.parse_args()
    if a.quick:
        a.samples, a.horizon, a.repeats, a.budget = [16], 5, 2, 2.0
    rows = [("per-sample numpy", numpy_cartpole.PerSample(), "reference"),
            ("per-sample scalar", numpy_cartpole.PerSampleScalar(), "reference"),
            ("batched numpy", numpy_cartpole.batched(), "lockstep"),
            ("C++", mj.CartPole(), "reference"),
            ("C++", mj.CartPole(), "lockstep"),
            ("C++", mj.CartPole(), "optimized")]
    threads = os.environ.get("OMP_NUM_THREADS", f"all ({os.cpu_count()})")
    print(f"# mppi-jump {mj.__version__}, cart pole, horizon {a.horizon}, nu 3, one iteration per command; "
          f"median of up to {a.repeats} commands; optimized: OMP threads {threads}")
    print(f"{'system':<18} {'implementation':<10} {'samples':>7} {'ns/sample-step':>15} {'vs C++ optimized':>17} "
          f"{'commands':>8}")
    for M in a.samples:
        settings = mj.default_settings("cartpole") | {"samples": M, "horizon": a.horizon, "iterations": 1,
                                                      "nu": 3.0, "seed": 5}
        measured = []
        for name, system, implementation in rows:
            t, runs = seconds_per_command(system, implementation, settings, a.repeats, a.budget)
            measured.append((name, implementation, t, runs))
        fastest = [t for name, i, t, _ in measured if name == "C++" and i == "optimized"][0]
        for name, implementation, t, runs in measured:
            ns = t / (M * a.horizon) * 1e9
            print(f"{name:<18} {implementation:<10} {M:>7} {ns:>15.1f} {t / fastest:>16.1f}x {runs:>8}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
