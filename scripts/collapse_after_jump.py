"""Which episodes' weights collapse, read off the world's jumps alone (no episode is rerun).

Usage: PYTHONPATH=build/python /usr/bin/python3 scripts/collapse_after_jump.py
       --experiment experiments/multiverse/table2-R4-confirmation.json
       --results docs/reproduction/multiverse-table2/multiverse-table2-r4-confirmation
       [--controller old] [--before 300] [--threshold 0.01]

For every row and trial of a committed results folder, draws the true system's jumps of that
trial (the program's `sample --stream true`: the same counter-based stream the episode saw) and
finds the first step with a jump. An episode is *collapsed* when its median ESS over the
episode's iterations is below --threshold of M (the records' `ess_median`). If the controller's
ESS falls at the world's first jump and stays down, an episode collapses exactly when that jump
comes before about half the episode (--before, in steps): the script counts, per row, the four
cells of (first jump before --before or not) × (collapsed or not). It exits non-zero if any
record's `true_jumps` count is not the stream's (the settings would then not be the trial's).
docs/reproduction/README.md quotes its output for R4's old (read after the records were seen).
"""

import argparse
import json
import os
import sys

import numpy as np

import mppi_jump as mj
from weight_collapse import settings_of  # a trial's settings, composed as `reproduce` does


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--experiment", required=True)
    p.add_argument("--results", required=True)
    p.add_argument("--controller", default="old")
    p.add_argument("--before", type=int, default=300, help="a first jump before this step predicts a collapse")
    p.add_argument("--threshold", type=float, default=0.01, help="collapsed: episode-median ESS below this share of M")
    a = p.parse_args(argv)
    experiment = json.load(open(a.experiment))
    summary = json.load(open(os.path.join(a.results, "summary.json")))
    records = {}
    for line in open(os.path.join(a.results, "trials.jsonl")):
        r = json.loads(line)
        if r.get("phase", "table") == "table" and r["controller"] == a.controller:
            records[(r["row"], r["trial"])] = r
    print(f"{a.controller}: collapsed = episode-median ESS below {a.threshold:.0%} of M; "
          f"predicted = the world's first jump before step {a.before}")
    print("\n| row | trials | predicted and collapsed | predicted, not collapsed | not predicted, collapsed "
          "| neither | no jump at all |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    total = np.zeros(5, int)
    for row, spec in enumerate(experiment["rows"]):
        s = settings_of(experiment, row, summary["chosen_candidate"], a.controller)
        cells = np.zeros(5, int)
        trials = sorted(t for (r, t) in records if r == row)
        for t in trials:
            jumps = np.asarray(mj.sample(s, iteration=t, stream="true")["jump"]).reshape(-1) != 0
            r = records[(row, t)]
            if int(jumps.sum()) != r["true_jumps"]:
                print(f"row {row} trial {t}: the stream has {int(jumps.sum())} jumps, the record "
                      f"{r['true_jumps']}: these settings are not the trial's", file=sys.stderr)
                return 1
            predicted = bool(jumps.any()) and int(np.argmax(jumps)) < a.before
            collapsed = r["ess_median"] / r["samples"] < a.threshold
            cells[{(True, True): 0, (True, False): 1, (False, True): 2, (False, False): 3}[(predicted, collapsed)]] += 1
            cells[4] += not jumps.any()
        total += cells
        print(f"| {spec['label']} | {len(trials)} | " + " | ".join(str(c) for c in cells) + " |")
    print("| all | " + str(len(records)) + " | " + " | ".join(str(c) for c in total) + " |")
    print(f"\nagreement: {total[0] + total[3]} of {len(records)}; every record's jump count is the stream's")
    return 0


if __name__ == "__main__":
    sys.exit(main())
