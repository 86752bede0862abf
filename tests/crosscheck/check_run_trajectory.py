#!/usr/bin/python3
"""Cross-check 5: the closed loop through the program's settings layer (issue 9).

`mppi-jump run --trajectory --json` with non-default c, ν, Σ_D, Σ_J, λ, iterations per step,
seed and initial state, re-derived from the paper and models.md (not from reference/src):

  noise columns  the true system's streams of trial 0: our own Philox4x64-10, key {seed,
                 purposes 4-6}, counter {0, 0, t, block}; ε ~ N(0, Σ_D) with c = 1 (the world is
                 not the sampler: c must not reach it) and jumps at ν Δt (the new controller's world);
  states         x_{t+1} = x_t + (f + G u_t) Δt + G (ε + I ε_J) √Δt  (Algorithm 1's jump scaling)
                 from the CSV's own u_t, with the MPPI-Generic cart pole;
  running cost   Σ_t (q(x_t) + ½ u_tᵀ R u_t) Δt + φ(x_T), R = λ Σ_D⁻¹ (Eq. 14), φ = 0;
  controls       within the force limit |u| ≤ 5.

Then planted faults in the re-derivation must be detected.
usage: check_run_trajectory.py PATH/TO/mppi-jump
"""
import math
import os
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import xcheck as X  # noqa: E402

REL = 1e-12
CASE = dict(seed=31, dt=0.02, nu=6.0, sigma_d=0.2, sigma_j=1.7, lam=1.3, c=2.0, steps=40,
            x0=[0.1, 0.0, 2.5, 0.2])
FLAGS = ["--system", "cartpole", "--samples", 40, "--horizon", 12, "--steps", CASE["steps"],
         "--iterations", 2, "--exploration", CASE["c"], "--nu", CASE["nu"], "--sigma-d", CASE["sigma_d"],
         "--sigma-j", CASE["sigma_j"], "--lambda", CASE["lam"], "--seed", CASE["seed"],
         "--initial-state", "0.1,0,2.5,0.2", "--controller", "new"]


def rederive(header, rows, summary, faults=()):
    chk = X.Check("run --trajectory", REL)
    chk.equal("header", header, ["t", "x", "x_dot", "theta", "theta_dot", "u0", "eps0", "jump", "mark0"])
    dt, T = CASE["dt"], CASE["steps"]
    chk.equal("rows", len(rows), T + 1)
    streams = X.Streams()
    c_world = CASE["c"] if "world_explores" in faults else 1.0
    chol_d = [[math.sqrt(c_world * CASE["sigma_d"])]]
    chol_j = [[math.sqrt(CASE["sigma_j"])]]
    p_jump = 0.0 if "world_never_jumps" in faults else CASE["nu"] * dt
    purposes = (X.TRUE_DIFFUSION, X.TRUE_JUMP_TIME, X.TRUE_JUMP_MARK)
    x = list(CASE["x0"])
    R = CASE["lam"] / (CASE["c"] * CASE["sigma_d"] if "R_uses_c" in faults else CASE["sigma_d"])
    half = 1.0 if "control_cost_no_half" in faults else 0.5
    cost = 0.0
    jumps = 0
    for t in range(T + 1):
        row = [float(v) if v != "" else None for v in rows[t]]
        chk.close("t %d" % t, row[0], t * dt)
        for i in range(4):
            chk.close("x%d at %d" % (i, t), row[1 + i], x[i], scale=abs(x[i]) + 1.0)
        if t == T:
            break
        u = row[5]
        chk.true("|u| <= 5 at %d" % t, abs(u) <= 5.0)
        eps, jump, mark = streams.step_noise(CASE["seed"], purposes, 0, 0, t, chol_d, chol_j, p_jump)
        chk.close("eps at %d" % t, row[6], eps[0])
        chk.equal("jump at %d" % t, int(row[7]), int(jump))
        chk.close("mark at %d" % t, row[8], mark[0] if jump else 0.0)
        jumps += jump
        cost += (X.cartpole_state_cost(x) + half * R * u * u) * dt
        eta = eps[0] + (0.0 if "state_ignores_jump" in faults else (mark[0] if jump else 0.0))
        x = X.cartpole_step(x, u, eta, dt)
    chk.close("running cost", summary["running_cost"], cost, scale=abs(cost))
    chk.equal("reported jumps", summary["true_jumps"], jumps)
    chk.true("jumps occur (%d)" % jumps, jumps >= 2)
    return chk


def body(s):
    out = s.path("traj.csv")
    cmd = s.run(["run"] + FLAGS + ["--trajectory", out, "--json"])
    import json
    import subprocess
    summary = json.loads(subprocess.run([s.binary, "run"] + [str(a) for a in FLAGS] + ["--json"],
                                        stdout=subprocess.PIPE, text=True, check=True).stdout)
    header, rows = s.read_csv("traj.csv")
    s.result("run --trajectory: noise, states, cost", rederive(header, rows, summary), cmd)
    for fault, label in [("world_explores", "the world's ε scaled by c"),
                         ("world_never_jumps", "the world without jumps"),
                         ("state_ignores_jump", "a jump that does not move the state"),
                         ("R_uses_c", "R = λ (c Σ_D)⁻¹ in the running cost"),
                         ("control_cost_no_half", "running cost with uᵀRu instead of ½ uᵀRu")]:
        s.expect_mismatch(label, rederive(header, rows, summary, faults=(fault,)))


if __name__ == "__main__":
    X.main_guard(X.Suite("cross-check: the closed loop (mppi-jump run --trajectory)"), body)
