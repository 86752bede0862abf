#!/usr/bin/env python3
"""Builds the multiverse pages (docs/reproduction/preregistration.md §2 and its amendment 1; Table
II's: its amendment 6) from the committed results folders.

Usage: /usr/bin/python3 scripts/multiverse.py [--table 1|2] [--check] [--page DIR] [--r0 DIR]

--table 1 (the default) builds docs/reproduction/multiverse/ from Table I's readings; --table 2
builds docs/reproduction/multiverse-table2/ from Table II's (generate.py's T2_READINGS), whose
folders are a study's --out layout, DIR/<experiment name>/ (`reproduce table2 --experiment
experiments/multiverse/table2-<R>-<stage>.json --out DIR`), with R0 the shipped Table II
(docs/reproduction/table2). What follows describes Table I's; Table II's differs only in those
names, its rows and seeds (amendment 6) and its candidates (Σ_D and λ).

Reads, for every reading of experiments/multiverse/generate.py's READINGS and each stage,
    DIR/table1-<R>-<stage>/<experiment name>/      (`reproduce table1 --experiment
                                                    experiments/multiverse/table1-<R>-<stage>.json
                                                    --out DIR/table1-<R>-<stage>` copied in)
and R0 from docs/reproduction/table1 (the shipped Table I: not rerun, counts as confirmed,
amendment 1). A folder counts when its summary.json and report.md exist; its manifest must hold
the reading's experiment file (but for `trials`) and its summary that file's trial count, or the
script stops naming the folder. An absent folder is "not committed yet" on the page; with no
folder at all the page holds R0 alone (and checks fine).

Writes, deterministically (no timestamps; the same bytes on a rerun):
    DIR/results.csv      one line per (reading, stage, Table I row, pair): new vs old, and new-sg
                         vs its baseline old-sg
    DIR/spec_curve.csv   the specification curve's points (new - old per reading and row)
    DIR/spec_curve.png   the specification curve, with the readings and rows marked beneath
    DIR/README.md        the page (its text is scripts/multiverse_page.py's)

--check: writes nothing; regenerates everything in memory and exits 1 naming each file that
differs from the committed one. The PNG is compared byte for byte only when the matplotlib that
drew it (its "Comment" text chunk) is this one; otherwise the check says it did not compare it
(the CSV beside it holds every number the figure shows).

Where the numbers come from. Everything the engine computed is taken from summary.json: the
success counts, the Wilson 95 % intervals, the exact McNemar test (b, c, p; new against old,
new-sg against old-sg, paired by trial) and the median ESS (summary's `ess_percent` is the
10th, 50th and 90th percentile over the trials of each episode's median ESS in % of M,
100 ess_median/samples; the median is its middle entry). The paired difference's interval is
computed here (below) from those. tests/reproduce/check_multiverse.py recomputes every number
from trials.csv independently of this file.
"""
import csv
import importlib.util
import io
import json
import math
import pathlib
import struct
import sys
import zlib

from multiverse_page import ordered_records, readme

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXPERIMENTS = ROOT / "experiments" / "multiverse"

PAIRS = (("new", "old"), ("new-sg", "old-sg"))


class Table:
    """What differs between the two tables' pages: names, folders, seeds, the findings' rows in words."""

    def __init__(self, number):
        self.number = number
        one = number == 1
        self.roman = "I" if one else "II"
        self.page = "multiverse" if one else "multiverse-table2"
        self.r0 = f"table{number}"
        self.screening_trials = 25 if one else 20
        self.seed_base = 20171001 if one else 20181001
        self.amendments = "its amendment 1" if one else "its amendments 1 and 6"
        self.rows_word = "six" if one else "eight"
        self.f1_rows = "ν = 0.25 (Σ_J = 2 and 3)" if one else "ν = 0.2 (Σ_J = 20 and 30)"
        self.f2_row = "ν = 0.25, Σ_J = 1" if one else "ν = 0.2, Σ_J = 5, M = 3000"
        self.f3_rows = "ν = 0.5 is below the rate at ν = 0.1 (Σ_J = 2)" if one else \
            "ν = 0.5 is below the rate at ν = 0.1 (Σ_J = 20)"
        self.f_head = (("| reading | numbers | F1: new vs old at ν=0.25, Σ_J=2 and Σ_J=3 | F2: new and old at ν=0.25, Σ_J=1 "
                        "| F3: each controller at ν=0.5 vs ν=0.1 (Σ_J=2), Wilson 95 % |") if one else
                       ("| reading | numbers | F1: new vs old at ν=0.2, Σ_J=20 and Σ_J=30 | F2: new and old at ν=0.2, "
                        "Σ_J=5 (M=3000) | F3: each controller at ν=0.5 vs ν=0.1 (Σ_J=20), Wilson 95 % |"))

    def readings(self, gen):
        return gen.READINGS if self.number == 1 else gen.T2_READINGS

    def experiment_file(self, rid, stage):
        return EXPERIMENTS / f"table{self.number}-{rid}-{stage}.json"

    def folder(self, page, rid, stage, name):
        """Table I: page/table1-<R>-<stage>/<name>; Table II: page/<name> (a study's --out layout)."""
        return page / f"table1-{rid}-{stage}" / name if self.number == 1 else page / name

    def top(self, folder):
        """The entry of the page's folder that holds a results folder."""
        return folder.parent if self.number == 1 else folder

    def link(self, folder):
        return f"{folder.parent.name}/{folder.name}/" if self.number == 1 else f"{folder.name}/"


T = Table(1)  # the table being built; main() sets it


def generate_module():
    spec = importlib.util.spec_from_file_location("multiverse_generate", EXPERIMENTS / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# ----------------------------------------------------------------------------------------------
# Newcombe's interval for the difference of paired proportions.
#
# Newcombe RG (1998). Improved confidence intervals for the difference between binomial
# proportions based on paired data. Statistics in Medicine 17, 2635-2650: method 10, the hybrid
# score interval (the "square-and-add" or MOVER-Wilson interval for paired data, with Newcombe's
# correction of the correlation; Fagerland, Lydersen & Laake 2014, Statistics in Medicine 33,
# 2850-2875, recommend it under that name).
#
# The paired table of one row, trial by trial: a = both succeed, b = only new (the first)
# succeeds, c = only old (the second) does, d = neither; n = a + b + c + d. Then
#     p1 = (a + b)/n,  p2 = (a + c)/n,  θ = p1 - p2 = (b - c)/n,
# (l1, u1) and (l2, u2) are the Wilson 95 % score intervals of p1 and p2 (no continuity
# correction), and φ is the phi coefficient of the table with Newcombe's correction:
#     A = ad - bc,  D = (a + b)(c + d)(a + c)(b + d),
#     φ = (A - n/2)/√D if A > n/2;  0 if 0 <= A <= n/2;  A/√D if A < 0;  0 if D = 0.
# The interval is
#     L = θ - √((p1 - l1)² - 2φ (p1 - l1)(u2 - p2) + (u2 - p2)²),
#     U = θ + √((u1 - p1)² - 2φ (u1 - p1)(p2 - l2) + (p2 - l2)²).
# (With φ = 0 it is the interval for independent samples, Newcombe 1998's companion paper's
# method 10.) tests/reproduce/check_multiverse.py checks its own copy of this formula against
# published results (e.g. Newcombe's example a, b, c, d = 20, 12, 2, 16: 0.0562 to 0.3292).
# ----------------------------------------------------------------------------------------------
def newcombe_paired(a, b, c, d, wilson1, wilson2):
    n = a + b + c + d
    p1, p2 = (a + b) / n, (a + c) / n
    (l1, u1), (l2, u2) = wilson1, wilson2
    A, D = a * d - b * c, (a + b) * (c + d) * (a + c) * (b + d)
    if D == 0 or 0 <= A <= n / 2:
        phi = 0.0
    elif A > n / 2:
        phi = (A - n / 2) / math.sqrt(D)
    else:
        phi = A / math.sqrt(D)
    theta = (b - c) / n  # = p1 - p2, written so that equal differences are equal doubles
    lower = theta - math.sqrt(max(0.0, (p1 - l1) ** 2 - 2 * phi * (p1 - l1) * (u2 - p2) + (u2 - p2) ** 2))
    upper = theta + math.sqrt(max(0.0, (u1 - p1) ** 2 - 2 * phi * (u1 - p1) * (p2 - l2) + (p2 - l2) ** 2))
    return theta, lower, upper


# ----------------------------------------------------------------------------------------------
# Reading the folders.
# ----------------------------------------------------------------------------------------------
class Stop(Exception):
    pass


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def complete(folder):
    return (folder / "summary.json").exists() and (folder / "report.md").exists()


def readings_list(gen):
    """(id, index, what, settings) for R0 and every reading of generate.py."""
    if T.number == 1:
        what = ("nothing: the shipped Table I (Algorithm 1's combined importance noise, c = 1, the "
                "ESS-rule calibration's N = 50, λ = 2)")
    else:
        what = ("nothing: the shipped Table II (Algorithm 1's combined importance noise, c = 1, its calibration's "
                "Σ_D = 0.16, 0.16, 0.16, 1.0 and λ = 20, N = 50)")
    out = [("R0", 0, what, ({}, False))]
    for rid, index, what, settings, choice in T.readings(gen):
        out.append((rid, index, what, (settings, choice)))
    return out


def folder_of(page, gen, rid, stage):
    """The results folder of a reading's stage, and its experiment file's JSON."""
    file = T.experiment_file(rid, stage)
    experiment = read_json(file)
    return T.folder(page, rid, stage, experiment["name"]), experiment, file


def stage_record(folder, rid, stage, summary, experiment):
    """The numbers of one results folder (summary.json only): per row and pair."""
    K = summary["trials"]
    rows = []
    for i, row in enumerate(summary["rows"]):
        ctl = row["controllers"]
        pairs = []
        for name, base in PAIRS:
            x, y = ctl[name], ctl[base]
            m = x["mcnemar_vs_old"] if base == "old" else x["mcnemar_vs_baseline"]
            if base != "old" and m["baseline"] != base:
                raise Stop(f"{folder}: row {i} {name}'s baseline is {m['baseline']}, not {base}")
            s1, s2, b, c = x["successes"], y["successes"], m["b"], m["c"]
            a = s1 - b
            d = K - a - b - c
            if a != s2 - c or a < 0 or d < 0:
                raise Stop(f"{folder}: row {i} {name} vs {base}: counts {s1}, {s2}, b {b}, c {c} of {K} do not pair")
            _, lo, hi = newcombe_paired(a, b, c, d, x["wilson95"], y["wilson95"])
            pairs.append({
                "controller": name, "baseline": base, "successes": s1, "baseline_successes": s2,
                "wilson": tuple(x["wilson95"]), "baseline_wilson": tuple(y["wilson95"]),
                "b": b, "c": c, "p": m["p"], "diff": 100 * (b - c) / K, "diff_lo": 100 * lo, "diff_hi": 100 * hi,
                "ess": x["ess_percent"][1], "baseline_ess": y["ess_percent"][1],
            })
        rows.append({"index": i, "label": row["label"], "pairs": pairs})
    cand = summary["candidate"]
    rec = {"reading": rid, "stage": stage, "folder": folder, "trials": K, "seed": experiment["seed"],
           "horizon": cand["horizon"] if "horizon" in cand else experiment["settings"]["horizon"], "lambda": float(cand["lambda"]),
           "rows": rows}
    if T.number == 2:
        rec["sigma_d"] = [float(v) for v in cand["sigma_d"]]
    return rec


def load(page, r0):
    gen = generate_module()
    readings = readings_list(gen)
    known = set()
    records = {}
    summary = read_json(r0 / "summary.json")
    records[("R0", "shipped")] = stage_record(r0, "R0", "shipped", summary, read_json(r0 / "manifest.json")["experiment"])
    for rid, _, _, _ in readings[1:]:
        for stage in ("screening", "confirmation"):
            folder, experiment, file = folder_of(page, gen, rid, stage)
            known.add(T.top(folder).name)
            if not T.top(folder).exists():
                continue
            if not complete(folder):
                raise Stop(f"{folder}: incomplete results folder (no summary.json or report.md)")
            manifest = read_json(folder / "manifest.json")["experiment"]
            if manifest != {k: v for k, v in experiment.items() if k != "trials"}:
                raise Stop(f"{folder}: its manifest is not the experiment of {file.relative_to(ROOT)}")
            summary = read_json(folder / "summary.json")
            if summary["trials"] != experiment["trials"]:
                raise Stop(f"{folder}: its report covers {summary['trials']} trials, the file asks {experiment['trials']}")
            records[(rid, stage)] = stage_record(folder, rid, stage, summary, experiment)
    if page.exists():
        for p in sorted(page.iterdir()):
            if p.is_dir() and p.name not in known:
                raise Stop(f"{p}: not the folder of a reading's stage (" + (
                    "table1-<R>-screening or -confirmation)" if T.number == 1 else
                    "multiverse-table2-<r> or multiverse-table2-<r>-confirmation)"))
    return gen, readings, records


def num(x):
    """A float as CSV text: the shortest repr that reads back to the same double."""
    return repr(float(x))


# ----------------------------------------------------------------------------------------------
# The outputs.
# ----------------------------------------------------------------------------------------------
RESULTS_COLUMNS = ["reading", "stage", "trials", "seed", "horizon", "lambda", "sigma_d", "row", "label", "controller", "baseline",
                   "successes", "baseline_successes", "rate", "baseline_rate", "wilson_lo", "wilson_hi",
                   "baseline_wilson_lo", "baseline_wilson_hi", "mcnemar_b", "mcnemar_c", "mcnemar_p",
                   "diff_pp", "diff_lo_pp", "diff_hi_pp", "ess_median_pct", "baseline_ess_median_pct"]
SPEC_COLUMNS = ["rank", "reading", "stage", "filled", "row", "label", "diff_pp", "diff_lo_pp", "diff_hi_pp"]


def sigma_d_text(rec):
    return " ".join(num(v) for v in rec["sigma_d"])


def results_csv(readings, records):
    """Table II's lines carry the run's Σ_D (space-separated, per step); Table I's have no such column."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    cols = RESULTS_COLUMNS if T.number == 2 else [c for c in RESULTS_COLUMNS if c != "sigma_d"]
    w.writerow(cols)
    for rec in ordered_records(readings, records):
        K = rec["trials"]
        for row in rec["rows"]:
            for x in row["pairs"]:
                w.writerow([rec["reading"], rec["stage"], K, rec["seed"], rec["horizon"], num(rec["lambda"])]
                           + ([sigma_d_text(rec)] if T.number == 2 else []) + [row["index"], row["label"], x["controller"],
                            x["baseline"], x["successes"], x["baseline_successes"], num(x["successes"] / K),
                            num(x["baseline_successes"] / K), num(x["wilson"][0]), num(x["wilson"][1]),
                            num(x["baseline_wilson"][0]), num(x["baseline_wilson"][1]), x["b"], x["c"], num(x["p"]),
                            num(x["diff"]), num(x["diff_lo"]), num(x["diff_hi"]), num(x["ess"]), num(x["baseline_ess"])])
    return out.getvalue()


def curve_records(readings, records):
    """The stage each reading shows on the curve: R0's shipped table, a confirmation where one is
    committed, else the screening."""
    out = []
    for rid, _, _, _ in readings:
        for stage in ("shipped", "confirmation", "screening"):
            if (rid, stage) in records:
                out.append(records[(rid, stage)])
                break
    return out


def spec_points(readings, records):
    order = {rid: k for k, (rid, _, _, _) in enumerate(readings)}
    pts = []
    for rec in curve_records(readings, records):
        for row in rec["rows"]:
            x = row["pairs"][0]
            pts.append({"reading": rec["reading"], "stage": rec["stage"], "filled": int(rec["stage"] != "screening"),
                        "row": row["index"], "label": row["label"], "diff": x["diff"], "lo": x["diff_lo"],
                        "hi": x["diff_hi"]})
    pts.sort(key=lambda p: (p["diff"], order[p["reading"]], p["row"]))
    for k, p in enumerate(pts):
        p["rank"] = k + 1
    return pts


def spec_csv(points):
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(SPEC_COLUMNS)
    for p in points:
        w.writerow([p["rank"], p["reading"], p["stage"], p["filled"], p["row"], p["label"], num(p["diff"]),
                    num(p["lo"]), num(p["hi"])])
    return out.getvalue()


def knob_label(rid, knobs):
    settings, choice = knobs
    if T.number == 2 and choice:  # Table II: the candidates (Σ_D, λ) the reading runs
        sd = "Σ_D = " + ", ".join(f"{v:g}" for v in choice[0]["sigma_d"])
        return f"{rid}: {sd}; " + ("λ re-chosen" if len(choice) > 1 else f"λ = {choice[0]['lambda']:g}")
    if not settings:
        return f"{rid}: as shipped"
    return f"{rid}: " + ", ".join(f"{k} = {v}" for k, v in settings.items()) + ("; N, λ re-chosen" if choice else "")


def spec_png(readings, records, points, row_labels):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    matplotlib.rcParams.update(matplotlib.rcParamsDefault)
    matplotlib.rcParams["font.family"] = "DejaVu Sans"
    present = [(rid, s) for rid, _, _, s in readings]
    knobs = [knob_label(rid, s) for rid, s in present] + [f"row {i}: {lab}" for i, lab in enumerate(row_labels)]
    nk = len(knobs)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7.5), sharex=True,
                                      gridspec_kw={"height_ratios": [3, 2.2], "hspace": 0.06})
    xs = [p["rank"] for p in points]
    top.axhline(0.0, color="0.5", linewidth=0.8)
    for p in points:
        top.errorbar([p["rank"]], [p["diff"]], yerr=[[p["diff"] - p["lo"]], [p["hi"] - p["diff"]]], fmt="none",
                     ecolor="0.35", elinewidth=1.0, capsize=2)
        top.plot([p["rank"]], [p["diff"]], marker="o", markersize=6, linestyle="none", color="black",
                 markerfacecolor="black" if p["filled"] else "white")
    top.set_ylabel("new − old success rate\n(percentage points, Newcombe 95 % CI)")
    top.set_title(f"Table {T.roman} multiverse: specification curve of new − old\n"
                  f"filled: shipped (R0) or confirmation; hollow: screening ({T.screening_trials} trials)")
    top.grid(axis="y", color="0.9")
    rid_row = {rid: k for k, (rid, _) in enumerate(present)}
    for p in points:
        face = "black" if p["filled"] else "white"
        for y in (rid_row[p["reading"]], len(present) + p["row"]):
            bottom.plot([p["rank"]], [y], marker="o", markersize=5, linestyle="none", color="black",
                        markerfacecolor=face)
    bottom.axhline(len(present) - 0.5, color="0.6", linewidth=0.8)
    bottom.set_yticks(range(nk))
    bottom.set_yticklabels(knobs, fontsize=7)
    bottom.set_ylim(nk - 0.5, -0.5)
    bottom.set_xlabel(f"points, sorted by new − old (one per reading and Table {T.roman} row)")
    bottom.grid(axis="x", color="0.93")
    bottom.set_xlim(0.5, max(xs, default=1) + 0.5)
    fig.subplots_adjust(left=0.27, right=0.98, top=0.91, bottom=0.08)
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=110,
                metadata={"Software": None, "Comment": f"matplotlib {matplotlib.__version__}"})
    plt.close(fig)
    return out.getvalue()


def png_comment(data):
    """The "Comment" tEXt chunk of a PNG, or None."""
    pos = 8
    while pos + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"tEXt":
            key, _, value = body.partition(b"\0")
            if key == b"Comment":
                return value.decode("latin-1")
        elif kind == b"zTXt":
            key, _, rest = body.partition(b"\0")
            if key == b"Comment":
                return zlib.decompress(rest[1:]).decode("latin-1")
        pos += 12 + length
    return None


def build(page, r0):
    gen, readings, records = load(page, r0)
    points = spec_points(readings, records)
    row_labels = [r["label"] for r in records[("R0", "shipped")]["rows"]]
    return {
        "results.csv": results_csv(readings, records).encode(),
        "spec_curve.csv": spec_csv(points).encode(),
        "spec_curve.png": spec_png(readings, records, points, row_labels),
        "README.md": readme(T, gen, readings, records, points).encode(),
    }


def main(argv):
    global T
    check = "--check" in argv
    args = [a for a in argv if a != "--check"]
    page = r0 = None
    while args:
        if args[0] == "--table" and len(args) > 1 and args[1] in ("1", "2"):
            T = Table(int(args[1]))
            args = args[2:]
        elif args[0] in ("--page", "--r0") and len(args) > 1:
            if args[0] == "--page":
                page = pathlib.Path(args[1]).resolve()
            else:
                r0 = pathlib.Path(args[1]).resolve()
            args = args[2:]
        else:
            print(__doc__.split("\n\n")[1], file=sys.stderr)
            return 2
    page = page or ROOT / "docs" / "reproduction" / T.page
    r0 = r0 or ROOT / "docs" / "reproduction" / T.r0
    try:
        outputs = build(page, r0)
    except Stop as e:
        print(f"multiverse.py: {e}", file=sys.stderr)
        return 1
    bad = 0
    for name, data in outputs.items():
        path = page / name
        if not check:
            page.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
            continue
        if not path.exists():
            print(f"{path}: missing (run scripts/multiverse.py)", file=sys.stderr)
            bad += 1
            continue
        old = path.read_bytes()
        if name.endswith(".png"):
            drawn, here = png_comment(old), png_comment(data)
            if drawn != here:
                print(f"{path}: not compared (drawn by {drawn}, this is {here}); spec_curve.csv holds its numbers")
                continue
        if old != data:
            print(f"{path}: differs from what scripts/multiverse.py writes (rerun it after adding or changing "
                  "a results folder)", file=sys.stderr)
            bad += 1
    if check:
        print(f"multiverse.py --check: {len(outputs)} file(s), {bad} differing")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
