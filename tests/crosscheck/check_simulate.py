#!/usr/bin/python3
"""Cross-check 3: `mppi-jump simulate` (open-loop rollout of a control sequence) re-derived.

  --noise off: explicit Euler of the MPPI-Generic cart pole of models.md (m_c = m_p = l = 1,
               g = 9.81, θ = 0 down), x_{t+1} = x_t + (f + G u_t) Δt; the CSV's noise columns
               are zero and nothing jumps.
  --noise on:  the true system's streams with our own Philox4x64-10: key {seed, purpose},
               purposes 4 (ε ~ N(0, Σ_D), c = 1: it is the world, not the sampler), 5 (jump iff
               U(0,1) < ν Δt) and 6 (mark ε_J ~ N(0, Σ_J)); counter {0 (trial), 0 (sample), t, block};
               x_{t+1} = x_t + (f + G u_t) Δt + G (ε √Δt + ε_J s), s = √Δt (algorithm1) or 1 (sde).

States, times and noise columns to a relative 1e-12 (relative to the size of the terms of the
step, so that a component passing through zero is not a false alarm); then planted faults in
the re-derivation must be detected.

usage: check_simulate.py PATH/TO/mppi-jump
"""
import math
import os
import sys

sys.dont_write_bytecode = True  # keep the source tree clean
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import xcheck as X  # noqa: E402

REL = 1e-12
T = 40


def controls(n):
    return [4.0 * math.sin(0.23 * t) - 1.0 + 0.5 * math.cos(1.7 * t) for t in range(n)]


CASES = [
    ("noise off", dict(noise=False, dt=0.02, x0=[0.1, 0.0, 2.9, -0.3], n=25),
     ["--noise", "off", "--initial-state", "0.1,0,2.9,-0.3", "--nu", 5]),
    ("noise off, default state, dt 0.05", dict(noise=False, dt=0.05, x0=[0.0] * 4, n=30),
     ["--noise", "off", "--dt", 0.05]),
    ("noise on, algorithm1", dict(noise=True, dt=0.02, x0=[0.0, 0.0, 0.0, 0.0], n=T, nu=5.0,
                                  sigma_d=0.5, sigma_j=2.0, seed=99, scaling="algorithm1"),
     ["--noise", "on", "--nu", 5, "--sigma-d", 0.5, "--sigma-j", 2, "--seed", 99]),
    ("noise on, sde, dt 0.01", dict(noise=True, dt=0.01, x0=[-0.4, 0.2, 3.0, 0.1], n=T, nu=20.0,
                                    sigma_d=0.8, sigma_j=0.3, seed=9223372036854775808,
                                    scaling="sde"),
     ["--noise", "on", "--nu", 20, "--sigma-d", 0.8, "--sigma-j", 0.3, "--seed",
      9223372036854775808, "--jump-scaling", "sde", "--dt", 0.01, "--initial-state",
      "-0.4,0.2,3.0,0.1"]),
    ("noise on, defaults (Σ_D 0.1, ν 0.25, Σ_J 2, seed 1)",
     dict(noise=True, dt=0.02, x0=[0.0] * 4, n=T, nu=0.25, sigma_d=0.1, sigma_j=2.0, seed=1,
          scaling="algorithm1"),
     ["--noise", "on"]),
]

FAULTS = [
    ("semi_implicit_euler", "semi-implicit Euler (position from the new velocity)"),
    ("cartpole_G_sign", "sign of −cos θ in G"),
    ("cartpole_no_sin2", "m_c + m_p instead of m_c + m_p sin²θ"),
    ("control_shift", "u_{t+1} applied at step t"),
    ("sampling_purposes", "purposes 1-3 (the sampler's) instead of 4-6"),
    ("trial_1", "counter iteration 1 instead of 0"),
    ("step_offset", "counter step t + 1"),
    ("noise_dt", "ε Δt instead of ε √Δt"),
    ("jump_not_applied", "mark not applied to the state"),
    ("sde_as_algorithm1", "sde jump scaled by √Δt"),
    ("jump_threshold_nu", "jump iff U < ν"),
]


def rederive(case, header, rows, faults=()):
    chk = X.Check(case["name"] + (" [" + ",".join(faults) + "]" if faults else ""), REL)
    dt, n = case["dt"], case["n"]
    sq = math.sqrt(dt)
    u = controls(n)
    chk.equal("header", header, ["t", "x", "x_dot", "theta", "theta_dot", "u0", "eps0", "jump", "mark0"])
    chk.equal("rows", len(rows), n + 1)
    streams = X.Streams()
    purposes = (X.TRUE_DIFFUSION, X.TRUE_JUMP_TIME, X.TRUE_JUMP_MARK)
    if "sampling_purposes" in faults:
        purposes = (X.SAMPLING_DIFFUSION, X.SAMPLING_JUMP_TIME, X.SAMPLING_JUMP_MARK)
    trial = 1 if "trial_1" in faults else 0
    x = list(case["x0"])
    scale = [abs(v) for v in x]
    for t in range(n + 1):
        row = rows[t] if t < len(rows) else [""] * 9
        if len(row) != 9:
            chk.equal("row %d width" % t, len(row), 9)
            break
        chk.close("t[%d]" % t, float(row[0]), t * dt)
        for i in range(4):
            chk.close("state %d at t=%d" % (i, t), float(row[1 + i]), x[i], scale=scale[i])
        if t == n:
            chk.equal("last row has no control/noise", row[5:], ["", "", "", ""])
            break
        ut = u[min(t + 1, n - 1)] if "control_shift" in faults else u[t]
        chk.close("u0[%d]" % t, float(row[5]), u[t])
        if case["noise"]:
            step = t + 1 if "step_offset" in faults else t
            p = case["nu"] if "jump_threshold_nu" in faults else case["nu"] * dt
            eps, jump, mark = streams.step_noise(case["seed"], purposes, trial, 0, step,
                                                 [[math.sqrt(case["sigma_d"])]],
                                                 [[math.sqrt(case["sigma_j"])]], p)
            eps, mark = eps[0], mark[0]
        else:
            eps, jump, mark = 0.0, False, 0.0
        chk.close("eps0[%d]" % t, float(row[6]), eps, scale=1e-300)
        chk.equal("jump[%d]" % t, int(row[7]), int(jump))
        chk.close("mark0[%d]" % t, float(row[8]), mark, scale=1e-300)
        # The step: x + (f + G u) Δt + G (ε √Δt + ε_J s).
        f, G = X.cartpole_f_G(x, faults)
        s = sq if (case.get("scaling") == "algorithm1" or "sde_as_algorithm1" in faults) else 1.0
        noise = eps * (dt if "noise_dt" in faults else sq)
        if jump and "jump_not_applied" not in faults:
            noise += mark * s
        terms = [(f[i] + G[i] * ut) * dt + G[i] * noise for i in range(4)]
        if "semi_implicit_euler" in faults:
            terms[0] = (x[1] + terms[1]) * dt
            terms[2] = (x[3] + terms[3]) * dt
        scale = [abs(x[i]) + abs(f[i] * dt) + abs(G[i] * ut * dt) + abs(G[i] * noise)
                 for i in range(4)]
        x = [x[i] + terms[i] for i in range(4)]
    return chk


def body(s):
    loaded = []
    for name, case, flags in CASES:
        case = dict(case, name=name)
        path = s.write_csv("u_%d.csv" % len(loaded), ["u0"], [[v] for v in controls(case["n"])])
        out = s.path("sim_%d.csv" % len(loaded))
        cmd = s.run(["simulate", "--system", "cartpole", "--controls", path, "--output", out] + flags)
        header, rows = s.read_csv(os.path.basename(out))
        chk = rederive(case, header, rows)
        if case["noise"] and case["nu"] >= 5:
            njumps = sum(int(r[7]) for r in rows[:-1])
            chk.true("jumps occur (%d)" % njumps, njumps >= 2)
        s.result(name, chk, cmd)
        loaded.append((case, header, rows))

    for fault, label in FAULTS:
        caught_in = [case["name"] for case, header, rows in loaded
                     if not rederive(case, header, rows, faults=(fault,)).ok]
        probe = X.Check(label, REL)
        probe.failures = ["detected in " + n for n in caught_in]
        print("    (%s: detected in %d of %d cases)" % (fault, len(caught_in), len(loaded)))
        s.expect_mismatch(label, probe)


if __name__ == "__main__":
    X.main_guard(X.Suite("cross-check: open-loop simulation (mppi-jump simulate)"), body)
