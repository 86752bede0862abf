#!/usr/bin/python3
"""Cross-check 1: one optimisation iteration (`mppi-jump update --trace`) re-derived from scratch.

For each setting the program writes a JSON trace. From the settings we state here (not read
from the program) we re-derive, per sample m and step j:

  streams   ε ~ N(0, c Σ_D) (purpose 1), jump iff U(0,1) < ν Δt (purpose 2), ε_J ~ N(0, Σ_J)
            (purpose 3) with our own Philox4x64-10; η = ε + ε_J (algorithm1) or
            η = ε + ε_J/√Δt (sde) (errata E6); the old controller never jumps;
  rollout   from the trace's η: x_{j+1} = x_j + (f + G u_j) Δt + G η_j √Δt (B = H = G),
            the MPPI-Generic cart pole of models.md (m_c = m_p = l = 1, g = 9.81);
  S         Σ_{j=0}^{N-1} q(x_j) Δt, q = x² + ẋ² + 500 (1 + cos θ)² + θ̇², φ = 0;
  S̃         Σ q̃ Δt, q̃ = q + ½ uᵀRu + λ uᵀΣ_D⁻¹η/√Δt + ½ λ (1 − 1/c) ηᵀΣ_D⁻¹η/Δt, R = λΣ_D⁻¹
            (Eq. 34–35, errata E3, E13);
  weights   exp(−(cost − min)/λ) normalised; cost S̃ for law is, S for law sg (Eq. 37, 49);
  δu        η/√Δt (errata E7);
  controls  is: u + Σ w δu; sg: u + αᵏ Σ w δu, αᵏ = α₀/(1 + k/k₀)^γ; then |F| ≤ 5;
  diagnostics  min cost and effective sample size 1/Σw².

All to a relative 1e-9. Also: the old controller's traces have no jumps, and new and old with
the same seed share the Gaussian part. Finally every re-derivation is repeated with a planted
fault (a term dropped or changed), and each must be detected.

usage: check_update_trace.py PATH/TO/mppi-jump
"""
import math
import os
import sys

sys.dont_write_bytecode = True  # keep the source tree clean
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import xcheck as X  # noqa: E402

REL = 1e-9
M, N = 64, 30
# Cart pole defaults (README): Δt 0.02, λ 2, c 1, Σ_D 0.1, ν 0.25, Σ_J 2, seed 1, x0 = 0.
DEFAULTS = dict(dt=0.02, lam=2.0, c=1.0, sigma_d=0.1, sigma_j=2.0, nu=0.25, seed=1,
                scaling="algorithm1", controller="new", law="is", iteration=0,
                alpha=1.0, alpha_decay=0.0, alpha_offset=1.0, controls=None, x0=None)


def wave(amplitude, offset, freq, n=N):
    return [amplitude * math.sin(freq * j + 0.4) + offset for j in range(n)]


# name, settings (only what differs from the defaults), the flags that say so.
CASES = [
    ("new-is-c1-alg1-zero-u", dict(nu=5.0), ["--nu", 5]),
    ("new-is-c2.5-sde-u-x0",
     dict(nu=5.0, c=2.5, scaling="sde", lam=1.5, sigma_d=0.7, sigma_j=0.5, seed=2024,
          controls=wave(4.8, 0.3, 0.35), x0=[0.3, -0.5, 2.8, 0.4]),
     ["--nu", 5, "--exploration", 2.5, "--jump-scaling", "sde", "--lambda", 1.5, "--sigma-d", 0.7,
      "--sigma-j", 0.5, "--seed", 2024, "--initial-state", "0.3,-0.5,2.8,0.4"]),
    ("old-is-c2.5-sde-u-x0",
     dict(nu=5.0, c=2.5, scaling="sde", lam=1.5, sigma_d=0.7, sigma_j=0.5, seed=2024,
          controls=wave(4.8, 0.3, 0.35), x0=[0.3, -0.5, 2.8, 0.4], controller="old"),
     ["--nu", 5, "--exploration", 2.5, "--jump-scaling", "sde", "--lambda", 1.5, "--sigma-d", 0.7,
      "--sigma-j", 0.5, "--seed", 2024, "--initial-state", "0.3,-0.5,2.8,0.4", "--controller", "old"]),
    ("new-sg-c2.5-alg1-u-k3",
     dict(nu=5.0, c=2.5, law="sg", alpha=0.7, alpha_decay=0.6, alpha_offset=2.0, iteration=3,
          seed=77, controls=wave(-3.0, -1.5, 0.2), x0=[-0.2, 0.1, 0.5, -1.0]),
     ["--nu", 5, "--exploration", 2.5, "--law", "sg", "--alpha", 0.7, "--alpha-decay", 0.6,
      "--alpha-offset", 2, "--iteration", 3, "--seed", 77, "--initial-state", "-0.2,0.1,0.5,-1.0"]),
    ("old-sg-c2.5-u-k3",
     dict(nu=5.0, c=2.5, law="sg", alpha=0.7, alpha_decay=0.6, alpha_offset=2.0, iteration=3,
          seed=77, controls=wave(-3.0, -1.5, 0.2), x0=[-0.2, 0.1, 0.5, -1.0], controller="old"),
     ["--nu", 5, "--exploration", 2.5, "--law", "sg", "--alpha", 0.7, "--alpha-decay", 0.6,
      "--alpha-offset", 2, "--iteration", 3, "--seed", 77, "--initial-state", "-0.2,0.1,0.5,-1.0",
      "--controller", "old"]),
    ("new-is-c1-alg1-dt0.01-u",
     dict(nu=8.0, dt=0.01, lam=0.8, sigma_j=3.0, seed=5, controls=wave(2.0, 1.0, 0.5),
          x0=[0.0, 0.0, 3.0, 0.0]),
     ["--nu", 8, "--dt", 0.01, "--lambda", 0.8, "--sigma-j", 3, "--seed", 5,
      "--initial-state", "0,0,3,0"]),
]
# (new, old) pairs that share seed, iteration, c and Σ_D: the same Gaussian part.
PAIRS = [("new-is-c2.5-sde-u-x0", "old-is-c2.5-sde-u-x0"), ("new-sg-c2.5-alg1-u-k3", "old-sg-c2.5-u-k3")]

FAULTS = [
    ("exploration_no_half", "½ dropped from the exploration term ½λ(1−1/c)ηΣ⁻¹η/Δt"),
    ("exploration_times_dt", "exploration term without /Δt (printed Eq. 33, E3)"),
    ("cross_term_half", "½ on the cross term λuΣ⁻¹η/√Δt (printed Eq. 33, E3)"),
    ("control_cost_no_half", "½ dropped from ½uᵀRu"),
    ("R_uses_c_sigma", "R = λ(cΣ_D)⁻¹ instead of λΣ_D⁻¹"),
    ("cross_term_sign", "sign of the cross term"),
    ("cost_steps_1_to_N", "S summed over j = 1..N instead of 0..N−1"),
    ("cost_angle_weight", "angle weight 50 instead of 500"),
    ("cartpole_G_sign", "sign of −cos θ in G"),
    ("cartpole_no_sin2", "m_c + m_p instead of m_c + m_p sin²θ"),
    ("dynamics_without_jump", "rollout driven by ε only (jump not applied)"),
    ("noise_no_sqrt_dt", "state noise G η Δt instead of G η √Δt"),
    ("sde_jump_times_sqrt_dt", "sde: η = ε + ε_J (algorithm1 formula)"),
    ("perturbation_no_sqrt_dt", "δu = η instead of η/√Δt"),
    ("is_weights_from_S", "law is weighted by S instead of S̃"),
    ("sg_weights_from_S_tilde", "law sg weighted by S̃ instead of S"),
    ("weights_no_lambda", "weights exp(−(S − min)) without λ"),
    ("sg_no_alpha", "sg step without αᵏ"),
    ("sg_alpha_no_decay", "sg step α₀ instead of αᵏ"),
    ("no_clamp", "controls not clamped to |F| ≤ 5"),
    ("old_samples_jumps", "old controller samples jumps"),
    ("jump_prob_nu", "jump iff U < ν instead of ν Δt"),
]


def streams_for(case, streams, faults=()):
    """(η, jumps, marks) per sample from our own Philox streams."""
    dt, c = case["dt"], case["c"]
    chol_d = [[math.sqrt(c * case["sigma_d"])]]
    chol_j = [[math.sqrt(case["sigma_j"])]]
    jumps_on = case["controller"] == "new" or "old_samples_jumps" in faults
    p = (case["nu"] if "jump_prob_nu" in faults else case["nu"] * dt) if jumps_on else 0.0
    sde = case["scaling"] == "sde" and "sde_jump_times_sqrt_dt" not in faults
    out = []
    for m in range(M):
        etas, jumps, marks = [], [], []
        for j in range(N):
            eps, jump, mark = streams.step_noise(
                case["seed"], (X.SAMPLING_DIFFUSION, X.SAMPLING_JUMP_TIME, X.SAMPLING_JUMP_MARK),
                case["iteration"], m, j, chol_d, chol_j, p)
            etas.append(eps[0] + (mark[0] / math.sqrt(dt) if sde else mark[0]))
            jumps.append(int(jump))
            marks.append(mark[0])
        out.append((etas, jumps, marks))
    return out


def rederive(case, trace, faults=(), streams=None):
    """Compare the trace with our re-derivation (with optional planted faults)."""
    chk = X.Check(case["name"] + (" [" + ",".join(faults) + "]" if faults else ""), REL)
    dt, lam, c, sd = case["dt"], case["lam"], case["c"], case["sigma_d"]
    sq = math.sqrt(dt)
    u = case["controls"] if case["controls"] is not None else [0.0] * N
    x0 = case["x0"] if case["x0"] is not None else [0.0, 0.0, 0.0, 0.0]
    samples = trace["samples"]

    # Inputs echoed by the trace.
    chk.equal("sample count", len(samples), M)
    chk.equal("iteration", trace["iteration"], case["iteration"])
    for i in range(4):
        chk.close("initial_state[%d]" % i, trace["initial_state"][i], x0[i])
    for j in range(N):
        chk.close("controls_before[%d]" % j, trace["controls_before"][j][0], u[j])

    # Streams: the trace's η, jumps and marks against our Philox.
    mine = streams_for(case, streams or X.Streams(), faults)
    for m, smp in enumerate(samples):
        etas, jumps, marks = mine[m]
        chk.equal("sample index", smp["sample"], m)
        chk.equal("jumps of sample %d" % m, smp["jumps"], jumps)
        for j in range(N):
            chk.close("noise m=%d j=%d" % (m, j), smp["noise"][j][0], etas[j])
            chk.close("mark m=%d j=%d" % (m, j), smp["marks"][j][0], marks[j], scale=1e-300)

    # Rollouts from the trace's η: S, S̃, δu.
    inv_sd = 1.0 / (c * sd) if "R_uses_c_sigma" in faults else 1.0 / sd
    R = lam * inv_sd
    S, St = [], []
    for m, smp in enumerate(samples):
        eta = [row[0] for row in smp["noise"]]
        drive = list(eta)
        if "dynamics_without_jump" in faults:
            mk = [row[0] for row in smp["marks"]]
            drive = [e - (k / sq if case["scaling"] == "sde" else k) for e, k in zip(eta, mk)]
        x = list(x0)
        s = st = st_scale = 0.0
        for j in range(N + 1):
            if j == N:
                if "cost_steps_1_to_N" in faults:
                    s += X.cartpole_state_cost(x, faults) * dt
                break
            q = X.cartpole_state_cost(x, faults)
            control = (0.5 if "control_cost_no_half" not in faults else 1.0) * R * u[j] * u[j]
            cross = lam * u[j] * (1.0 / sd) * eta[j] / sq
            if "cross_term_half" in faults:
                cross *= 0.5
            if "cross_term_sign" in faults:
                cross = -cross
            explore = 0.5 * lam * (1.0 - 1.0 / c) * (1.0 / sd) * eta[j] * eta[j] / dt
            if "exploration_no_half" in faults:
                explore *= 2.0
            if "exploration_times_dt" in faults:
                explore *= dt
            if not (j == 0 and "cost_steps_1_to_N" in faults):
                s += q * dt
            st += (q + control + cross + explore) * dt
            st_scale += (abs(q) + abs(control) + abs(cross) + abs(explore)) * dt
            if "noise_no_sqrt_dt" in faults:
                x = X.cartpole_step(x, u[j] + drive[j], 0.0, dt, faults)
            else:
                x = X.cartpole_step(x, u[j], drive[j], dt, faults)
        S.append(s)
        St.append(st)
        chk.close("state_cost m=%d" % m, smp["state_cost"], s)
        chk.close("importance_cost m=%d" % m, smp["importance_cost"], st, scale=st_scale)
        for j in range(N):
            du = eta[j] if "perturbation_no_sqrt_dt" in faults else eta[j] / sq
            chk.close("perturbation m=%d j=%d" % (m, j), smp["perturbation"][j][0], du)

    # Weights, diagnostics, the update.
    if case["law"] == "is":
        cost = S if "is_weights_from_S" in faults else St
    else:
        cost = St if "sg_weights_from_S_tilde" in faults else S
    temp = 1.0 if "weights_no_lambda" in faults else lam
    lo = min(cost)
    raw = [math.exp(-(v - lo) / temp) for v in cost]
    total = sum(raw)
    w = [r / total for r in raw]
    for m, smp in enumerate(samples):
        chk.close("weight m=%d" % m, smp["weight"], w[m])
    chk.close("diagnostics.min_cost", trace["diagnostics"]["min_cost"], lo)
    chk.close("diagnostics.effective_sample_size", trace["diagnostics"]["effective_sample_size"],
              1.0 / sum(v * v for v in w))
    chk.equal("diagnostics.nonfinite_costs", trace["diagnostics"]["nonfinite_costs"], 0)

    if case["law"] == "is":
        step = 1.0
    elif "sg_no_alpha" in faults:
        step = 1.0
    elif "sg_alpha_no_decay" in faults:
        step = case["alpha"]
    else:
        step = case["alpha"] / (1.0 + case["iteration"] / case["alpha_offset"]) ** case["alpha_decay"]
    limit = X.CARTPOLE["force_limit"]
    clamped = 0
    for j in range(N):
        dus = [smp["perturbation"][j][0] for smp in samples]
        if "perturbation_no_sqrt_dt" in faults:
            dus = [smp["noise"][j][0] for smp in samples]
        mean = sum(wm * d for wm, d in zip(w, dus))
        new = u[j] + step * mean
        scale = abs(u[j]) + step * sum(wm * abs(d) for wm, d in zip(w, dus))
        if "no_clamp" not in faults:
            if new > limit or new < -limit:
                clamped += 1
            new = max(-limit, min(limit, new))
        chk.close("controls_after[%d]" % j, trace["controls_after"][j][0], new, scale=scale)
    return chk, clamped


def body(s):
    traces, cases = {}, {}
    total_clamped = 0
    for name, overrides, flags in CASES:
        case = dict(DEFAULTS, **overrides)
        case["name"] = name
        args = ["update", "--system", "cartpole", "--samples", M, "--horizon", N] + flags
        if case["controls"] is not None:
            path = s.write_csv(name + "_u.csv", ["u0"], [[v] for v in case["controls"]])
            args += ["--controls", path]
        args += ["--trace", s.path(name + ".json"), "--output", s.path(name + "_out.csv")]
        cmd = s.run(args)
        trace = s.read_json(name + ".json")
        header, rows = s.read_csv(name + "_out.csv")
        traces[name], cases[name] = trace, case
        case["streams"] = X.Streams()
        chk, clamped = rederive(case, trace, streams=case["streams"])
        total_clamped += clamped
        # --output (CSV, 17 digits) holds the same sequence as the trace.
        chk.equal("--output header", header, ["u0"])
        chk.equal("--output rows", [float(r[0]) for r in rows],
                  [float(r[0]) for r in trace["controls_after"]])
        njumps = sum(sum(smp["jumps"]) for smp in trace["samples"])
        if case["controller"] == "new":
            chk.true("jumps occur (%d)" % njumps, njumps >= 50)
        else:
            chk.equal("old controller: no jumps", njumps, 0)
            chk.true("old controller: marks all zero",
                     all(row[0] == 0.0 for smp in trace["samples"] for row in smp["marks"]))
        s.result(name, chk, cmd)
    guard = X.Check("the settings exercise the clamp (|F| > 5 before clamping)", 0.0)
    guard.true("some controls clamped (%d)" % total_clamped, total_clamped >= 1)
    s.result("clamp exercised", guard)

    # New and old with the same seed: the same Gaussian part.
    for new_name, old_name in PAIRS:
        chk = X.Check("shared Gaussian part: %s / %s" % (new_name, old_name), 1e-12)
        scaling = cases[new_name]["scaling"]
        dt = cases[new_name]["dt"]
        plain = with_jump = 0
        for sn, so in zip(traces[new_name]["samples"], traces[old_name]["samples"]):
            for j in range(N):
                en, eo = sn["noise"][j][0], so["noise"][j][0]
                if sn["jumps"][j] == 0:
                    chk.equal("η equal where no jump", en, eo)
                    plain += 1
                else:
                    k = sn["marks"][j][0]
                    k = k / math.sqrt(dt) if scaling == "sde" else k
                    chk.close("η_new − jump = η_old", en - k, eo, scale=abs(en) + abs(k))
                    with_jump += 1
        chk.true("both kinds of step present", plain > 0 and with_jump > 0)
        s.result("shared Gaussian " + new_name, chk)

    # Planted faults: each must be caught by at least one case.
    for fault, label in FAULTS:
        caught_in = []
        for name, _, _ in CASES:
            chk, _ = rederive(cases[name], traces[name], faults=(fault,), streams=cases[name]["streams"])
            if not chk.ok:
                caught_in.append(name)
        probe = X.Check(label, REL)
        probe.failures = ["detected in " + n for n in caught_in]  # mismatches = detections
        print("    (%s: detected in %d of %d cases)" % (fault, len(caught_in), len(CASES)))
        s.expect_mismatch(label, probe)


if __name__ == "__main__":
    X.main_guard(X.Suite("cross-check: update trace (mppi-jump update --trace)"), body)
