#!/usr/bin/env python3
"""Writes the matched regime's experiment files (docs/reproduction/preregistration.md §1),
experiments/table1-matched.json and experiments/table2-matched.json (and the exploratory
experiments/table2-matched-no-crash.json of amendment 8), from the shipped
experiments/table1.json and experiments/table2.json: the same rows, success rule and verdicts;
the controllers new, old, new-sg (baseline old-sg), old-sg at the shipped tables' calibrated
reading (Table I: N = 50, λ = 2; Table II: its second calibration's choice, N = 50, λ = 20,
Σ_D = (0.16, 0.16, 0.16, 1)); fresh table seeds; and a calibration by the matched_regime rule
over the world-and-task knobs §1 varies. Run from anywhere; the files are committed, and the
test reproduce.matched_files runs this with --check.

    python3 experiments/generate_matched.py          # (re)write the files
    python3 experiments/generate_matched.py --check  # exit 1 if a committed file differs

The candidate order is §1's: today's reading first, the last knob varying fastest. Each knob
lists today's value first, then the others in §1's order (so Table I's episode lengths are 10 s,
5 s, 20 s: 500, 250, 1000 steps of 0.02 s; Table II's 6 s, 3 s, 12 s: 600, 300, 1200 steps of
0.01 s).
"""
import itertools
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "experiments"))
from written_files import write_or_check  # noqa: E402
EXPERIMENTS = ROOT / "experiments"

CONTROLLERS = [
    {"name": "new", "settings": {"controller": "new", "law": "is"}},
    {"name": "old", "settings": {"controller": "old", "law": "is"}},
    {"name": "new-sg", "settings": {"controller": "new", "law": "sg"}, "baseline": "old-sg"},
    {"name": "old-sg", "settings": {"controller": "old", "law": "sg"}},
]

SCALINGS = ["algorithm1", "sde", "dt"]             # √Δt (today), 1, Δt: world and sampler alike
READINGS = ["covariance", "standard_deviation"]    # Σ_J as a variance (today), as a std

RULE = ("Pre-registered in docs/reproduction/preregistration.md §1 (the matched regime), before any "
        "trial of this design ran: the world and the task (jump scaling, Σ_J's reading, episode length, "
        "task tolerance{wx}) are chosen so that old's success rate at the target row is the paper's; the "
        "controllers keep the shipped table's calibrated reading. Each candidate runs new and old, "
        "{trials} calibration trials each, on the mildest row and on the target row. Eligible: new and old "
        "each succeed in at least {min} of the {trials} at the mildest row. Chosen: the eligible candidate "
        "whose old success count at the target row is closest to {rate} × {trials} = {target:g}; ties by "
        "the candidate order (today's reading first, the last knob varying fastest). If no candidate is "
        "eligible, the report says so in its first line and the candidate is chosen by the same distance "
        "among all. Success is the table's rule and the system's task rule together, with the candidate's "
        "tolerances. The rule never reads new's rate at the target row, nor any ESS.")


def knobs_table1():
    for scaling, reading, steps, angle, wx in itertools.product(
            SCALINGS, READINGS, [500, 250, 1000], [0.3, 0.5], [1.0, 10.0]):
        yield {"jump_scaling": scaling, "sigma_j_reading": reading, "steps": steps,
               # "balance within X rad": the table's balance band and the cart pole's task rule
               # (upright within X through the final second) alike; the calibration counts both.
               "success": {"balance_angle": angle, "task_angle": angle},
               "cart_position_weight": wx}


def knobs_table2():
    for scaling, reading, steps, radius in itertools.product(SCALINGS, READINGS, [600, 300, 1200], [1.0, 2.0]):
        yield {"jump_scaling": scaling, "sigma_j_reading": reading, "steps": steps,
               "success": {"target_radius": radius}}  # the quadrotor's task rule: within X m at the end


def table_file(shipped, name, title, seed, settings, what):
    """The shipped table's rows, rule and controllers in another world, on its own seed (no calibration)."""
    rows = shipped["rows"]
    e = {
        "name": name,
        "title": title,
        "notes": ("Written by experiments/generate_matched.py from experiments/" + shipped["name"] + ".json; "
                  "docs/reproduction/preregistration.md §1. " + what),
        "system": shipped["system"],
        "settings": settings,
        "trials": 100,
        "seed": seed,
        "controllers": CONTROLLERS,
        "success": shipped["success"],
        "rows": rows,
    }
    for key in ("trajectory_stride", "figure1_row"):
        if key in shipped:
            e[key] = shipped[key]
    return e


def matched(shipped, name, title, seed, calibration_seed, settings, candidates, mild, target, rate, what):
    e = table_file(shipped, name, title, seed, settings, what)
    trials, minimum = 20, 18
    e["calibration"] = {
        "seed": calibration_seed,
        "trials": trials,
        "method": "matched_regime",
        "mild_row": mild,
        "target_row": target,
        "target_old_rate": rate,
        "min_mild_successes": minimum,
        "candidates": candidates,
        "rule": RULE.format(wx=", the cart's position weight w_x" if shipped["system"] == "cartpole" else "",
                            trials=trials, min=minimum, rate=rate, target=rate * trials),
    }
    return e


def files():
    table1 = json.loads((EXPERIMENTS / "table1.json").read_text())
    table2 = json.loads((EXPERIMENTS / "table2.json").read_text())
    t1 = matched(
        table1, "table1-matched",
        "Table I in the matched regime: cart pole, the world and task chosen so that old succeeds in 61 % at ν=0.25, Σ_J=3",
        20173101, 90000101,
        dict(table1["settings"], horizon=50, **{"lambda": 2.0}),  # Table I's calibrated N and λ
        list(knobs_table1()), 0, 3, 0.61,
        "Target row ν=0.25, Σ_J=3 (the paper's old: 61 %); mildest row ν=0.25, Σ_J=1. 72 candidates: "
        "jump scaling × Σ_J reading × episode length (10, 5, 20 s) × balance tolerance (0.3, 0.5 rad) × w_x (1, 10).")
    # Table II's second calibration chose candidate 0 (docs/reproduction/table2/summary.json).
    t2 = matched(
        table2, "table2-matched",
        "Table II in the matched regime: quadrotor, the world and task chosen so that old succeeds in 87 % at ν=0.2, Σ_J=30",
        20173201, 90000201,
        dict(table2["settings"], sigma_d=[0.16, 0.16, 0.16, 1.0], **{"lambda": 20.0}),
        list(knobs_table2()), 0, 3, 0.87,
        "Target row ν=0.2, Σ_J=30 (the paper's old: 87 %); mildest row ν=0.2, Σ_J=5. 36 candidates: "
        "jump scaling × Σ_J reading × episode length (6, 3, 12 s) × target tolerance (1, 2 m). Runs only after "
        "Table I's matched regime (§1).")
    # Exploratory, not pre-registered (preregistration.md amendment 8, written after Table II's matched
    # calibration and table were seen): §1's rule recounted on the committed calibration records with
    # success = the table's rule alone (as we read the paper, errata E18: it counts crash runs) chooses candidate 8; its world, fixed.
    world = {k: v for k, v in list(knobs_table2())[8].items() if k != "success"}
    t3 = table_file(
        table2, "table2-matched-no-crash",
        "Table II, exploratory: the world §1's rule chooses when a calibration success is no crash alone "
        "(Σ_J a standard deviation, 3 s episodes)",
        20173202,
        dict(table2["settings"], sigma_d=[0.16, 0.16, 0.16, 1.0], **{"lambda": 20.0}, **world),
        "Exploratory, not pre-registered: amendment 8, written after Table II's matched regime was seen and "
        "before any trial of this file ran. The world of table2-matched.json's candidate 8 (jump scaling √Δt, "
        "Σ_J read as a standard deviation, 3 s), fixed; the shipped controllers; fresh seeds.")
    t3["calibration"] = {
        "seed": 90000201, "trials": 1, "row": 0, "min_ess_fraction": 0.03,
        "candidates": [{"lambda": 20.0, "sigma_d": [0.16, 0.16, 0.16, 1.0]}],
        "rule": ("The shipped Table II's calibrated Σ_D and temperature (0.16, 0.16, 0.16, 1.0 and λ = 20), "
                 "fixed, in the world amendment 8 names. The calibration is one candidate on one trial, a "
                 "formality the experiment file requires; it cannot change the choice.")}
    return {EXPERIMENTS / "table1-matched.json": t1, EXPERIMENTS / "table2-matched.json": t2,
            EXPERIMENTS / "table2-matched-no-crash.json": t3}


def main():
    texts = {path: json.dumps(e, indent=1, ensure_ascii=False) + "\n" for path, e in files().items()}
    return write_or_check(texts, ROOT, "generate_matched.py")


if __name__ == "__main__":
    sys.exit(main())
