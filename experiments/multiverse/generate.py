#!/usr/bin/env python3
"""Writes the multiverse's experiment files (docs/reproduction/preregistration.md §2) from
experiments/table1.json and experiments/table2.json, so that every reading differs from the
shipped table in exactly the settings its row of the pre-registration names (Table II's files:
amendment 6). Run from the repository root; the files are
committed; ctest reproduce.multiverse_files checks they are what this writes (--check), and
ExperimentFiles.EveryMultiverseFileParses (tests/reproduce) that each parses.

    python3 experiments/multiverse/generate.py          # (re)write the files
    python3 experiments/multiverse/generate.py --check  # exit 1 if a committed file differs
"""
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = ROOT / "experiments" / "multiverse"
sys.path.insert(0, str(ROOT / "experiments"))
from written_files import write_or_check  # noqa: E402

# Reading index (the seed offset of preregistration.md §2, fixed in its amendment 1):
# R0 is the shipped table and is not rerun.
READINGS = [
    # (id, index, what changes from R0, settings for every controller, re-chosen λ?)
    ("R1", 1, "importance noise brownian (Section III) for every controller",
     {"importance_noise": "brownian"}, False),
    ("R2a", 2, "exploration c = 2 (the sampler's covariance 2 Σ_D; q̃'s ½λ(1 − c⁻¹)ηᵀΣ_D⁻¹η/Δt term charges large noise)",
     {"exploration": 2.0}, False),
    ("R2b", 3, "exploration c = 5", {"exploration": 5.0}, False),
    ("R3a", 4, "Σ_D × ¼ (0.025, sampler and world), N and λ re-chosen by the shipped calibration rule",
     {"sigma_d": 0.025}, True),
    ("R3b", 5, "Σ_D × 4 (0.4, sampler and world), N and λ re-chosen by the shipped calibration rule",
     {"sigma_d": 0.4}, True),
    ("R4", 6, "jump scaling sde (x += H ε_J, Eq. 2) in the world and the sampler",
     {"jump_scaling": "sde"}, False),
    ("R5a", 7, "the new controllers sample jumps at half the world's rate ν; S̃ carries Eq. 12's γ^J (errata E20)",
     {"sampler_nu_factor": 0.5}, False),
    ("R5b", 8, "the new controllers sample marks of half the world's Σ_J; S̃ carries Eq. 12's γ^M (errata E20: "
     "at this factor the weights' variance is infinite)",
     {"sampler_sigma_j_factor": 0.5}, False),
    ("R6", 9, "a coefficient γ = 0.5 on q̃'s cross term (later MPPI papers' form, not Eq. 35; errata E19)",
     {"cross_term": 0.5}, False),
    ("R7", 10, "weights from S + ½uᵀRu: the cross term dropped (γ = 0; errata E19), c = 1",
     {"cross_term": 0.0}, False),
    ("R8", 11, "the weights' temperature adapted per iteration so that the ESS stays in 5-20 % of M "
     "(from λ = 2 each iteration; S̃ keeps λ = 2; not the paper's fixed λ, errata E21)",
     {"ess_band_low": 0.05, "ess_band_high": 0.2}, False),
]

CONTROLLERS = [
    {"name": "new", "settings": {"controller": "new", "law": "is"}},
    {"name": "old", "settings": {"controller": "old", "law": "is"}},
    {"name": "new-sg", "settings": {"controller": "new", "law": "sg"}, "baseline": "old-sg"},
    {"name": "old-sg", "settings": {"controller": "old", "law": "sg"}},
]

FIXED_RULE = ("R0's calibrated horizon and temperature (N = 50, λ = 2, Table I's shipped choice), "
              "fixed: this reading does not re-choose them. The calibration is one candidate on one "
              "trial, a formality the experiment file requires; it cannot change the choice.")


def stage_file(table, number, rid, index, what, settings, stage, amendments, screening_trials, seed_base):
    """A reading's file but for its calibration: `table` (the shipped experiment, Table `number`)
    with the reading's settings; seed_base + index (screening) or + 1000 + index (confirmation)."""
    screening = stage == "screening"
    roman = "I" * number
    return {
        "name": f"multiverse-table{number}-{rid.lower()}" + ("" if screening else "-confirmation"),
        "title": f"Multiverse {rid} on Table {roman} ({stage}): {what}",
        "notes": (f"Written by experiments/multiverse/generate.py from experiments/table{number}.json; "
                  f"docs/reproduction/preregistration.md §2 and its {amendments}. "
                  + (f"Screening: {screening_trials} trials per row and controller, seed {seed_base} + index."
                     if screening else
                     f"Confirmation: 100 trials per row and controller on fresh seeds, {seed_base + 1000} + index.")),
        "system": table["system"],
        "settings": dict(table["settings"], **settings),
        "trials": screening_trials if screening else 100,
        "seed": (seed_base if screening else seed_base + 1000) + index,
        "controllers": CONTROLLERS,
        "success": table["success"],
        "rows": [{k: v for k, v in row.items() if k != "trajectories"} for row in table["rows"]],
        "figure1_row": -1,
    }


def reading(table1, rid, index, what, settings, rechoose, stage):
    e = stage_file(table1, 1, rid, index, what, settings, stage, "amendment 1", 25, 20171001)
    cal = dict(table1["calibration"])
    if not rechoose:
        cal.update({"trials": 1, "candidates": [{"horizon": 50, "lambda": 2.0}], "rule": FIXED_RULE})
    else:
        cal["rule"] = "The shipped Table I rule, rerun in this reading's world: " + cal["rule"]
    e["calibration"] = cal
    return e


# Table II (amendment 6): the same readings on the quadrotor, with the shipped Table II's chosen
# candidate (Σ_D = 0.16, 0.16, 0.16, 1.0 per step, λ = 20) fixed where Table I fixes N = 50, λ = 2.
# Σ_D is a calibration candidate's setting in Table II, so R3a, R3b and R3c change the candidates.
T2_CHOSEN = {"lambda": 20.0, "sigma_d": [0.16, 0.16, 0.16, 1.0]}
T2_LAMBDAS = [20.0, 40.0, 80.0, 100.0]  # every λ of the shipped Table II candidates
T2_READINGS = [
    # (id, index, what changes, settings for every controller, candidates or None = T2_CHOSEN fixed)
    ("R1", 1, "importance noise brownian (Section III) for every controller", {"importance_noise": "brownian"}, None),
    ("R2a", 2, "exploration c = 2 (the sampler's covariance 2 Σ_D)", {"exploration": 2.0}, None),
    ("R2b", 3, "exploration c = 5", {"exploration": 5.0}, None),
    ("R3a", 4, "Σ_D × ¼ (0.04, 0.04, 0.04, 0.25: sampler and world), λ re-chosen by the shipped Table II rule "
     "among the shipped λ values", {}, [{"lambda": l, "sigma_d": [0.04, 0.04, 0.04, 0.25]} for l in T2_LAMBDAS]),
    ("R3b", 5, "Σ_D × 4 (0.64, 0.64, 0.64, 4.0: sampler and world), λ re-chosen by the shipped Table II rule "
     "among the shipped λ values", {}, [{"lambda": l, "sigma_d": [0.64, 0.64, 0.64, 4.0]} for l in T2_LAMBDAS]),
    ("R3c", 12, "the second calibration's tied candidate that never ran: Σ_D × 9 the program's default "
     "(0.36, 0.36, 0.36, 2.25), λ = 40, fixed", {}, [{"lambda": 40.0, "sigma_d": [0.36, 0.36, 0.36, 2.25]}]),
    ("R4", 6, "jump scaling sde (x += H ε_J, Eq. 2) in the world and the sampler", {"jump_scaling": "sde"}, None),
    ("R5a", 7, "the new controllers sample jumps at half the world's rate ν; S̃ carries Eq. 12's γ^J (errata E20)",
     {"sampler_nu_factor": 0.5}, None),
    ("R5b", 8, "the new controllers sample marks of half the world's Σ_J; S̃ carries Eq. 12's γ^M (errata E20: "
     "at this factor the weights' variance is infinite)", {"sampler_sigma_j_factor": 0.5}, None),
    ("R6", 9, "a coefficient γ = 0.5 on q̃'s cross term (later MPPI papers' form, not Eq. 35; errata E19)",
     {"cross_term": 0.5}, None),
    ("R7", 10, "weights from S + ½uᵀRu: the cross term dropped (γ = 0; errata E19), c = 1", {"cross_term": 0.0}, None),
    ("R8", 11, "the weights' temperature adapted per iteration so that the ESS stays in 5-20 % of M "
     "(from λ = 20 each iteration; S̃ keeps λ = 20; not the paper's fixed λ, errata E21)",
     {"ess_band_low": 0.05, "ess_band_high": 0.2}, None),
]

T2_FIXED_RULE = ("The shipped Table II's calibrated Σ_D and temperature (0.16, 0.16, 0.16, 1.0 and λ = 20), "
                 "fixed: this reading does not re-choose them. The calibration is one candidate on one "
                 "trial, a formality the experiment file requires; it cannot change the choice.")


def reading_table2(table2, rid, index, what, settings, candidates, stage):
    e = stage_file(table2, 2, rid, index, what, settings, stage, "amendments 1 and 6", 20, 20181001)
    cal = dict(table2["calibration"])
    if candidates is None:
        cal.update({"trials": 1, "candidates": [T2_CHOSEN], "rule": T2_FIXED_RULE})
    elif len(candidates) == 1:
        cal.update({"trials": 1, "candidates": candidates,
                    "rule": "One fixed candidate (the reading itself), a formality the experiment file requires."})
    else:
        cal.update({"candidates": candidates,
                    "rule": "The shipped Table II rule, rerun in this reading's world: " + cal["rule"]})
    e["calibration"] = cal
    return e


def files():
    table1 = json.loads((ROOT / "experiments" / "table1.json").read_text())
    table2 = json.loads((ROOT / "experiments" / "table2.json").read_text())
    out = {}
    for rid, index, what, settings, rechoose in READINGS:
        for stage in ("screening", "confirmation"):
            e = reading(table1, rid, index, what, settings, rechoose, stage)
            out[HERE / f"table1-{rid}-{stage}.json"] = json.dumps(e, indent=2, ensure_ascii=False) + "\n"
    for rid, index, what, settings, candidates in T2_READINGS:
        for stage in ("screening", "confirmation"):
            e = reading_table2(table2, rid, index, what, settings, candidates, stage)
            out[HERE / f"table2-{rid}-{stage}.json"] = json.dumps(e, indent=2, ensure_ascii=False) + "\n"
    return out


def main():
    return write_or_check(files(), ROOT, "generate.py")


if __name__ == "__main__":
    sys.exit(main())
