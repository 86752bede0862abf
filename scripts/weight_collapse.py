"""Why new MPPI with Section III's importance noise (new-brownian) loses its weights in closed loop.

Usage: PYTHONPATH=build/python /usr/bin/python3 scripts/weight_collapse.py build/app/mppi-jump
       [--experiment experiments/table2.json] [--row 0] [--results docs/reproduction/table2]

Replays one reported episode of new-brownian (or --controller; the experiment's settings, the candidate its
calibration chose, trial 0: the program's `run` with the experiment's seed is that trial), finds where
its effective sample size (ESS) first falls below 1 % of M, and, at checkpoints of that episode
(state and nominal controls from `run --checkpoint`), repeats the iteration with the same
samples under both importance noises (`brownian`: ε alone in q̃ and δu; `combined`: Algorithm
1's ε + ε_J). Non-jumping samples have the same S̃ under both, so any difference comes from the
samples that jump. Prints, per checkpoint and noise: the ESS, how far the best jumping sample's
S and S̃ lie below the best non-jumping ones (in units of λ), the weight the jumping samples carry
(against their share of M), the spread of S̃'s likelihood terms, the rms change of the nominal
controls, and the largest |U| per channel. docs/reproduction/README.md quotes its output.
Takes about a minute on 2 cores.
"""

import argparse
import json
import os
import subprocess
import tempfile

import numpy as np

import mppi_jump as mj


def settings_of(experiment, row, candidate, controller):
    """The settings of one trial, as `reproduce` composes them: base, candidate, row, controller."""
    s = dict(experiment["settings"], system=experiment["system"], seed=experiment["seed"])
    # A candidate's "success" (the matched regime's task rule) is the experiment's, not a setting.
    s.update({k: v for k, v in experiment["calibration"]["candidates"][candidate].items() if k != "success"})
    s.update(experiment["rows"][row]["settings"])
    s.update(next(c for c in experiment["controllers"] if c["name"] == controller)["settings"])
    return s


def checkpoint(program, settings, step, folder):
    """State and nominal controls before step `step` of the episode (trial 0)."""
    config = os.path.join(folder, f"settings{step}.json")
    path = os.path.join(folder, f"checkpoint{step}.json")
    with open(config, "w", encoding="utf-8") as f:
        json.dump(dict(settings, steps=step), f)
    subprocess.run([program, "run", "--config", config, "--checkpoint", path, "--checkpoint-every", str(step),
                    "--json"], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(path, encoding="utf-8") as f:
        c = json.load(f)
    assert c["next_step"] == step
    return c["states"][-1], np.array(c["controls"])


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("program")
    p.add_argument("--experiment", default="experiments/table2.json")
    p.add_argument("--row", type=int, default=0)
    p.add_argument("--candidate", type=int, help="calibration candidate (default: the one the results folder chose)")
    p.add_argument("--controller", default="new-brownian", help="a jump-aware controller of the experiment")
    p.add_argument("--threshold", type=float, default=0.01, help="collapse: ESS below this share of M")
    p.add_argument("--results", default="docs/reproduction/table2",
                   help="the experiment's folder: the replay is checked against its record of this trial")
    a = p.parse_args()
    with open(a.experiment, encoding="utf-8") as f:
        experiment = json.load(f)
    summary = os.path.join(a.results, "summary.json")
    if a.candidate is None:
        if not os.path.isfile(summary):
            raise SystemExit(f"weight_collapse.py: no {summary}; give --candidate")
        with open(summary, encoding="utf-8") as f:
            a.candidate = json.load(f)["chosen_candidate"]
    s = settings_of(experiment, a.row, a.candidate, a.controller)
    lam, M = s["lambda"], s["samples"]
    episode = mj.run(s, trial=0)
    ess = np.array(episode["effective_sample_sizes"])
    records = os.path.join(a.results, "trials.jsonl")
    if os.path.isfile(records):
        with open(records, encoding="utf-8") as f:
            mine = [json.loads(line) for line in f if f'"key":"t/{a.row}/{a.controller}/0"' in line]
        if not mine or mine[0]["running_cost"] != episode["running_cost"]:
            raise SystemExit(f"weight_collapse.py: the replay is not the trial recorded in {records}")
        print(f"(the replay equals the record of trial 0 in {records})")
    below = np.flatnonzero(ess < a.threshold * M)
    print(f"{experiment['name']} row {a.row} ({experiment['rows'][a.row]['label']}), {a.controller}, trial 0: "
          f"running cost {episode['running_cost']:.6g}, true jumps {episode['true_jump_count']}, median ESS "
          f"{np.median(ess):.1f} of {M}, {np.mean(ess < a.threshold * M):.0%} of the steps below {a.threshold:.0%} of M")
    if below.size == 0:
        print(f"the ESS never falls below {a.threshold:.0%} of M in this episode")
        return
    first = int(below[0])
    print(f"first step below {a.threshold:.0%} of M: {first}; ESS over the 8 steps before and 4 after: "
          f"{np.round(ess[max(0, first - 8):first + 4]).astype(int).tolist()}")
    healthy = [k for k in (first // 4, first // 2, 3 * first // 4) if k > 0]
    steps = sorted(set(healthy + [k for k in range(first - 3, first + 1) if k > 0] + [first + 6]))
    print("\n| step | noise | ESS | (min S jumping − min S not jumping)/λ | (min S̃ jumping − min S̃ not jumping)/λ | weight on jumping samples (share of M) "
          "| std(S̃ − S)/λ | rms ΔU per channel | max |U| per channel |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for k in steps:
            x, U = checkpoint(a.program, s, k, folder)
            for noise in ("brownian", "combined"):
                r = mj.update(dict(s, importance_noise=noise, initial_state=x), controls=U, iteration=k)
                w = np.array(r["weights"])
                cost = np.array(r["importance_cost"])
                likelihood = (cost - np.array(r["state_cost"])) / lam
                jumped = np.array(r["jumps"]).any(axis=1)
                du = np.array(r["controls_after"]) - np.array(r["controls_before"])
                state = np.array(r["state_cost"])
                gap_s = (state[jumped].min() - state[~jumped].min()) / lam if jumped.any() else float("nan")
                gap = (cost[jumped].min() - cost[~jumped].min()) / lam if jumped.any() else float("nan")
                print(f"| {k} | {noise} | {r['diagnostics']['effective_sample_size']:.1f} | {gap_s:+.2f} | {gap:+.2f} | "
                      f"{w[jumped].sum():.3f} ({jumped.mean():.3f}) | {likelihood.std():.2f} | {np.sqrt((du ** 2).mean(axis=0)).round(2).tolist()} | "
                      f"{np.abs(U).max(axis=0).round(2).tolist()} |")


if __name__ == "__main__":
    main()
