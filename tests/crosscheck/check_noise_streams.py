#!/usr/bin/python3
"""Cross-check 2: the raw noise streams of `mppi-jump sample` against an independent
Philox4x64-10 and the transforms documented in reference/include/mppi_jump/noise.hpp:

  key {seed, purpose}, counter {iteration, sample, step, block};
  uniform u = ((w >> 12) + 0.5) · 2⁻⁵²;  Box–Muller on words (0,1), (2,3) of a block;
  ε = L z, L the lower Cholesky factor of c Σ_D (purpose 1);
  jump iff the uniform of purpose 2, block 0, word 0, is < ν Δt;  mark ε_J = L_J z (purpose 3).

Cases: the cart pole (1-D) with the new and the old controller, the quadrotor (4-D, diagonal
Σ_D, seed 2⁶⁴ − 1) and the quadrotor with full Σ_D and Σ_J from a --config JSON file (L the
lower Cholesky factor). The CSV is written with 17 significant digits, so the values round
trip: tolerance relative 1e-12. Then planted faults in the re-derivation must be detected.

usage: check_noise_streams.py PATH/TO/mppi-jump
"""
import math
import os
import sys

sys.dont_write_bytecode = True  # keep the source tree clean
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import xcheck as X  # noqa: E402

REL = 1e-12

# Each case: the flags, and what the re-derivation needs to know about them (stated here,
# independently of the program; the dimension p = q = m because B = H = G).
CARTPOLE_FLAGS = ["--system", "cartpole", "--samples", 6, "--horizon", 50, "--nu", 5,
                  "--exploration", 2.5, "--sigma-d", 0.3, "--sigma-j", 3, "--seed", 12345,
                  "--iteration", 7]
CARTPOLE = dict(dim=1, seed=12345, iteration=7, samples=6, horizon=50, dt=0.02, nu=5.0, c=2.5,
                sigma_d=0.3, sigma_j=3.0, jumps=True)

QUAD_FLAGS = ["--system", "quadrotor", "--samples", 4, "--horizon", 40, "--nu", 10,
              "--exploration", 1.5, "--seed", 18446744073709551615, "--iteration", 3]
# Quadrotor defaults (README): Δt 0.01, Σ_D = diag(0.04, 0.04, 0.04, 0.25), Σ_J = 5 I.
QUAD = dict(dim=4, seed=18446744073709551615, iteration=3, samples=4, horizon=40, dt=0.01,
            nu=10.0, c=1.5, sigma_d=[0.04, 0.04, 0.04, 0.25], sigma_j=5.0, jumps=True)

FULL_SIGMA_D = [[0.09, 0.02, -0.01, 0.03],
                [0.02, 0.05, 0.01, -0.02],
                [-0.01, 0.01, 0.07, 0.015],
                [0.03, -0.02, 0.015, 0.30]]
FULL_SIGMA_J = [[5.0, 1.2, -0.7, 0.9],
                [1.2, 3.0, 0.4, -1.1],
                [-0.7, 0.4, 2.5, 0.6],
                [0.9, -1.1, 0.6, 6.0]]
QUAD_FULL_CONFIG = {"system": "quadrotor", "sigma_d": FULL_SIGMA_D, "sigma_j": FULL_SIGMA_J,
                    "nu": 12, "exploration": 2, "seed": 424242, "samples": 5, "horizon": 40}
QUAD_FULL = dict(dim=4, seed=424242, iteration=0, samples=5, horizon=40, dt=0.01, nu=12.0, c=2.0,
                 sigma_d=FULL_SIGMA_D, sigma_j=FULL_SIGMA_J, jumps=True)


# The true system's streams through the settings layer (issue 9): trial 4 of seed 777, with a
# non-default ν, Σ_D, Σ_J, an exploration c that must NOT reach the world, and the old
# controller, whose world must still jump. Key (seed, purposes 4-6), counter (trial, 0, t).
TRUE_FLAGS = ["--system", "cartpole", "--stream", "true", "--iteration", 4, "--seed", 777,
              "--nu", 7, "--sigma-d", 0.4, "--sigma-j", 2.5, "--exploration", 3,
              "--controller", "old", "--steps", 300]
TRUE_CASE = dict(dim=1, seed=777, iteration=4, samples=1, horizon=300, dt=0.02, nu=7.0, c=1.0,
                 sigma_d=0.4, sigma_j=2.5, jumps=True, true_stream=True)


def expected_rows(case, faults=()):
    """Re-derived (sample, step, ε, jump, mark) for every row of `sample`'s CSV."""
    streams = X.Streams(faults)
    n = case["dim"]
    c = 1.0 if "no_exploration" in faults else case["c"]
    if case.get("true_stream") and "world_explores" in faults:
        c = 3.0
    if case.get("true_stream") and "world_of_old_never_jumps" in faults:
        case = dict(case, jumps=False)
    chol_d = X.cholesky_lower(X.scaled(X.covariance(case["sigma_d"], n), c))
    chol_j = X.cholesky_lower(X.covariance(case["sigma_j"], n))
    p_jump = case["nu"] * case["dt"] if case["jumps"] else 0.0
    if "jump_rate_not_probability" in faults and case["jumps"]:
        p_jump = case["nu"] * case["dt"] * 2.0
    purposes = (X.SAMPLING_DIFFUSION, X.SAMPLING_JUMP_TIME, X.SAMPLING_JUMP_MARK)
    if case.get("true_stream"):
        purposes = (X.TRUE_DIFFUSION, X.TRUE_JUMP_TIME, X.TRUE_JUMP_MARK)
        if "world_uses_sampler_streams" in faults:
            purposes = (X.SAMPLING_DIFFUSION, X.SAMPLING_JUMP_TIME, X.SAMPLING_JUMP_MARK)
    iteration = case["iteration"]
    if case.get("true_stream") and "world_ignores_trial" in faults:
        iteration = 0
    if "mark_purpose" in faults:
        purposes = (X.SAMPLING_DIFFUSION, X.SAMPLING_JUMP_TIME, X.SAMPLING_JUMP_TIME)
    rows = []
    for m in range(case["samples"]):
        for i in range(case["horizon"]):
            eps, jump, mark = streams.step_noise(case["seed"], purposes, iteration, m, i,
                                                 chol_d, chol_j, p_jump)
            rows.append((m, i, eps, jump, mark))
    return rows


def compare(name, header, rows, case, faults=()):
    n = case["dim"]
    chk = X.Check(name, REL)
    want_header = (["sample", "step"] + ["eps%d" % k for k in range(n)] + ["jump"]
                   + ["mark%d" % k for k in range(n)])
    chk.equal("header", header, want_header)
    exp = expected_rows(case, faults)
    chk.equal("row count", len(rows), len(exp))
    for row, (m, i, eps, jump, mark) in zip(rows, exp):
        chk.equal("sample/step", (int(row[0]), int(row[1])), (m, i))
        for k in range(n):
            chk.close("eps%d m=%d i=%d" % (k, m, i), float(row[2 + k]), eps[k])
        chk.equal("jump m=%d i=%d" % (m, i), int(row[2 + n]), int(jump))
        for k in range(n):
            got = float(row[3 + n + k])
            if jump:
                chk.close("mark%d m=%d i=%d" % (k, m, i), got, mark[k])
            else:
                chk.equal("mark%d m=%d i=%d (no jump)" % (k, m, i), got, 0.0)
    return chk


def body(s):
    # Philox known-answer vectors (Random123 kat_vectors; the first is the zero key and counter).
    kat = X.Check("Philox4x64-10 known-answer vectors", 0.0)
    for counter, key, result in X.PHILOX_KAT:
        kat.equal("philox(%s, %s)" % (counter, key), X.philox4x64(counter, key), result)
    s.result("Philox KAT", kat)
    bad = X.Check("Philox4x64-9 on the KAT (planted)", 0.0)
    for counter, key, result in X.PHILOX_KAT:
        bad.equal("philox9", X.philox4x64(counter, key, rounds=9), result)
    s.expect_mismatch("9 rounds instead of 10 (KAT)", bad)

    # Transforms on the edge words: the open interval (0, 1).
    st = X.Streams()
    edge = X.Check("uniform of the extreme words lies in (0, 1)", 0.0)
    edge.equal("u(0)", st.uniform_from_word(0), 2.0 ** -53)
    edge.equal("u(2^64-1)", st.uniform_from_word(X.MASK64), 1.0 - 2.0 ** -53)
    s.result("uniform edges", edge)

    cases = []
    # 1-D: cart pole, new controller.
    cmd = s.run(["sample"] + CARTPOLE_FLAGS + ["--controller", "new", "--output", s.path("cp_new.csv")])
    h, rows_new = s.read_csv("cp_new.csv")
    chk = compare("cartpole new: eps, jumps, marks", h, rows_new, CARTPOLE)
    njumps = sum(int(r[3]) for r in rows_new)
    chk.true("some jumps occur (got %d)" % njumps, njumps >= 10)
    s.result("sample cartpole new", chk, cmd)
    cases.append(("cartpole", h, rows_new, CARTPOLE))

    # 1-D: the old controller draws the same ε and never jumps.
    cmd = s.run(["sample"] + CARTPOLE_FLAGS + ["--controller", "old", "--output", s.path("cp_old.csv")])
    h, rows_old = s.read_csv("cp_old.csv")
    old_case = dict(CARTPOLE, jumps=False)
    chk = compare("cartpole old: eps, no jumps", h, rows_old, old_case)
    for a, b in zip(rows_old, rows_new):
        chk.equal("old eps == new eps", a[2], b[2])
        chk.equal("old has no jump", a[3], "0")
    s.result("sample cartpole old", chk, cmd)

    # 4-D: quadrotor, defaults (diagonal Σ_D), the largest seed.
    cmd = s.run(["sample"] + QUAD_FLAGS + ["--output", s.path("quad.csv")])
    h, rows = s.read_csv("quad.csv")
    chk = compare("quadrotor diagonal: eps, jumps, marks (seed 2^64-1)", h, rows, QUAD)
    njumps = sum(int(r[6]) for r in rows)
    chk.true("some jumps occur (got %d)" % njumps, njumps >= 5)
    s.result("sample quadrotor diagonal", chk, cmd)
    cases.append(("quadrotor", h, rows, QUAD))

    # 4-D: full Σ_D and Σ_J from a config file.
    cfg = s.write_json("quad_full.json", QUAD_FULL_CONFIG)
    cmd = s.run(["sample", "--config", cfg, "--output", s.path("quad_full.csv")])
    h, rows = s.read_csv("quad_full.csv")
    chk = compare("quadrotor full Σ_D, Σ_J (--config): L = chol", h, rows, QUAD_FULL)
    njumps = sum(int(r[6]) for r in rows)
    chk.true("some jumps occur (got %d)" % njumps, njumps >= 5)
    s.result("sample quadrotor full", chk, cmd)
    cases.append(("quadrotor full", h, rows, QUAD_FULL))

    # The true system's streams of trial 4, through the settings layer.
    cmd = s.run(["sample"] + TRUE_FLAGS + ["--output", s.path("true.csv")])
    h, rows = s.read_csv("true.csv")
    chk = compare("true system: trial 4, world Σ_D (not c Σ_D), jumps at ν for the old controller", h, rows, TRUE_CASE)
    njumps = sum(int(r[3]) for r in rows)
    chk.true("some jumps occur (got %d)" % njumps, njumps >= 10)
    s.result("sample --stream true", chk, cmd)
    for fault, label in [("world_explores", "the world's noise scaled by c"),
                         ("world_of_old_never_jumps", "the old controller's world without jumps"),
                         ("world_uses_sampler_streams", "the world drawn from the sampler's purposes"),
                         ("world_ignores_trial", "every trial the same world (key iteration 0)")]:
        s.expect_mismatch(label, compare("true", h, rows, TRUE_CASE, faults=(fault,)))

    # Planted faults: each must make at least one case mismatch.
    faults = [
        ("philox_rounds", "Philox with 9 rounds"),
        ("philox_counter_order", "counter {sample, iteration, ...}"),
        ("box_muller_swap", "Box–Muller sin/cos swapped"),
        ("cholesky_upper", "Lᵀ instead of L (full Σ)"),
        ("no_exploration", "Σ_D instead of c Σ_D"),
        ("jump_rate_not_probability", "jump threshold 2νΔt"),
        ("mark_purpose", "marks from purpose 2"),
    ]
    for fault, label in faults:
        caught = X.Check(label, REL)
        for name, h, rows, case in cases:
            c = compare(name, h, rows, case, faults=(fault,))
            caught.failures += c.failures
        s.expect_mismatch(label, caught)
    # A uniform from the low 52 bits (a plausible slip) instead of the high ones.
    low = X.Streams()
    low.uniform_from_word = lambda w: ((w & ((1 << 52) - 1)) + 0.5) * 2.0 ** -52
    caught = X.Check("uniform from the low bits", REL)
    h, rows, case = cases[0][1], cases[0][2], cases[0][3]
    chol = [[math.sqrt(case["c"] * case["sigma_d"])]]
    for row in rows[:20]:
        m, i = int(row[0]), int(row[1])
        caught.close("eps", float(row[2]),
                     low.gaussian(case["seed"], 1, case["iteration"], m, i, chol)[0])
    s.expect_mismatch("uniform from the low 52 bits", caught)


if __name__ == "__main__":
    X.main_guard(X.Suite("cross-check: noise streams (mppi-jump sample)"), body)
