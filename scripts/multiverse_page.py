"""The multiverse pages' text (docs/reproduction/multiverse/README.md, multiverse-table2/README.md):
the pre-registered screening rule, the verdict per finding and the page itself. scripts/multiverse.py
reads the folders, computes the numbers and writes the CSVs and the figure; it calls readme() here
with its records. tests/reproduce/check_multiverse.py writes the same strings from its own numbers.
"""

# The rows of the findings are the same indices in both tables (pre-registration §2, amendment 6):
F1_ROWS = (2, 3)     # the two largest Σ_J at ν = 0.25 (Table I: 2 and 3) or ν = 0.2 (Table II: 20 and 30)
F2_ROW = 0           # the mildest row: ν = 0.25, Σ_J = 1 (Table I); ν = 0.2, Σ_J = 5, M = 3000 (Table II)
F3_HIGH, F3_LOW = 5, 4  # ν = 0.5 and ν = 0.1 at Σ_J = 2 (Table I) or Σ_J = 20 (Table II)


# ----------------------------------------------------------------------------------------------
# The pre-registered rules.
# ----------------------------------------------------------------------------------------------
def singled_out(rec):
    """§2's screening rule: in any row, new and old differ by at least 10 points, or McNemar p < 0.1.
    Returns (bool, largest |difference| in points and its row, smallest p and its row)."""
    K = rec["trials"]
    big = max(((abs(r["pairs"][0]["successes"] - r["pairs"][0]["baseline_successes"]), r["index"]) for r in rec["rows"]),
              key=lambda t: (t[0], -t[1]))
    small = min(((r["pairs"][0]["p"], r["index"]) for r in rec["rows"]))
    hit = any(10 * abs(r["pairs"][0]["successes"] - r["pairs"][0]["baseline_successes"]) >= K or r["pairs"][0]["p"] < 0.1
              for r in rec["rows"])
    return hit, (100 * big[0] / K, big[1]), small


def apart(lower_interval, upper_interval):
    """True when the first Wilson interval lies wholly below the second (they do not overlap)."""
    return lower_interval[1] < upper_interval[0]


def findings(rec):
    """F1, F2, F3 of §2 on one stage's numbers: ('supports' | 'contradicts' | 'inconclusive' |
    'not supported' (F2, which has no contradiction rule), evidence)."""
    K = rec["trials"]
    rows = rec["rows"]
    # F1: new >= old at both rows, p < 0.05 in favour of new in at least one; contradicted when
    # old > new with p < 0.05 in either.
    f1 = [rows[i]["pairs"][0] for i in F1_ROWS]
    if any(x["baseline_successes"] > x["successes"] and x["p"] < 0.05 for x in f1):
        v1 = "contradicts"
    elif all(x["successes"] >= x["baseline_successes"] for x in f1) and any(
            x["successes"] > x["baseline_successes"] and x["p"] < 0.05 for x in f1):
        v1 = "supports"
    else:
        v1 = "inconclusive"
    e1 = "; ".join(f"{rows[i]['label']}: new {x['successes']}/{K} vs old {x['baseline_successes']}/{K}, p = {x['p']:.3g}"
                   for i, x in zip(F1_ROWS, f1))
    # F2: both >= 95 % at the mildest row (no contradiction rule is pre-registered).
    x = rows[F2_ROW]["pairs"][0]
    v2 = "supports" if 100 * x["successes"] >= 95 * K and 100 * x["baseline_successes"] >= 95 * K else "not supported"
    e2 = f"{rows[F2_ROW]['label']}: new {x['successes']}/{K}, old {x['baseline_successes']}/{K}"
    # F3: for each controller, the rate at the highest ν below the one at the lowest ν with
    # non-overlapping Wilson intervals (support); the reverse likewise (contradiction).
    hi, lo = rows[F3_HIGH]["pairs"][0], rows[F3_LOW]["pairs"][0]
    per = []
    for key, wkey, name in (("successes", "wilson", "new"), ("baseline_successes", "baseline_wilson", "old")):
        if hi[key] < lo[key] and apart(hi[wkey], lo[wkey]):
            per.append((name, "lower, apart"))
        elif hi[key] > lo[key] and apart(lo[wkey], hi[wkey]):
            per.append((name, "higher, apart"))
        else:
            per.append((name, "overlapping"))
    if all(p == "lower, apart" for _, p in per):
        v3 = "supports"
    elif all(p == "higher, apart" for _, p in per):
        v3 = "contradicts"
    else:
        v3 = "inconclusive"
    e3 = "; ".join(
        f"{name}: {hi[key]}/{K} {fmt_w(hi[wkey])} vs {lo[key]}/{K} {fmt_w(lo[wkey])}, {verdict}"
        for (name, verdict), key, wkey in zip(per, ("successes", "baseline_successes"), ("wilson", "baseline_wilson")))
    return {"F1": (v1, e1), "F2": (v2, e2), "F3": (v3, e3)}


# ----------------------------------------------------------------------------------------------
# Formatting (the checker writes the same strings from its own numbers).
# ----------------------------------------------------------------------------------------------
def fmt_w(w):
    return f"[{w[0]:.2f}, {w[1]:.2f}]"


def fmt_count(s, K, w):
    return f"{s}/{K} {fmt_w(w)}"


def fmt_diff(x):
    return f"{x['diff']:.1f} [{x['diff_lo']:.1f}, {x['diff_hi']:.1f}]"


def fmt_mcnemar(x):
    return f"{x['b']}, {x['c']}, {x['p']:.3g}"


def fmt_ess(x):
    return f"{x['ess']:.3g} / {x['baseline_ess']:.3g}"


def table_line(rec, row):
    K = rec["trials"]
    cells = [row["label"]]
    for x in row["pairs"]:
        cells += [fmt_count(x["successes"], K, x["wilson"]), fmt_count(x["baseline_successes"], K, x["baseline_wilson"]),
                  fmt_diff(x), fmt_mcnemar(x), fmt_ess(x)]
    return "| " + " | ".join(cells) + " |"


TABLE_HEAD = ("| row | new | old | new − old (points) [95 % CI] | new vs old: b, c, p | median ESS new / old (% of M) "
              "| new-sg | old-sg | new-sg − old-sg (points) [95 % CI] | new-sg vs old-sg: b, c, p "
              "| median ESS new-sg / old-sg (% of M) |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|")



STAGES = ("shipped", "screening", "confirmation")


def ordered_records(readings, records):
    for rid, _, _, _ in readings:
        for stage in STAGES:
            if (rid, stage) in records:
                yield records[(rid, stage)]


# ----------------------------------------------------------------------------------------------
# The page.
# ----------------------------------------------------------------------------------------------
def readme(T, gen, readings, records, points):
    """The page's README.md; T is multiverse.py's Table (the names, rows and seeds of the table built)."""
    L = []
    add = L.append
    one = T.number == 1
    K0 = T.screening_trials
    add(f"# The multiverse of Table {T.roman}: results")
    add("")
    add(f"Written by `scripts/multiverse.py{'' if one else ' --table 2'}` from the results folders beside this file "
        f"and from the shipped Table {T.roman} ([`../{T.r0}/`](../{T.r0}/report.md), reading R0); do not edit it by "
        "hand. Every number here is recomputed from the per-trial records (`trials.csv`) by "
        f"`tests/reproduce/check_multiverse.py{'' if one else ' --table 2'}` (ctest "
        f"`reproduce.multiverse{'' if one else '_table2'}_records`), and each results folder's own report by "
        "`tests/reproduce/check_report.py`. The design, its seeds and its rules are "
        f"[`../preregistration.md`](../preregistration.md) §2 and {T.amendments}, fixed before any "
        f"{'multiverse' if one else 'Table II multiverse'} trial ran"
        f"{'' if one else ', and amendment 7, written after nine of the twelve screenings were seen (R0 counted as confirmed; the M = 6000 rows in the screening rule)'}"
        "; the experiment files are "
        "[`experiments/multiverse/`](../../../experiments/multiverse/).")
    add("")
    add("Machine-readable: [`results.csv`](results.csv) (every number of the tables below, one line per reading, "
        f"stage, Table {T.roman} row and pair) and [`spec_curve.csv`](spec_curve.csv) (the figure's points).")
    add("")
    # --- readings
    add("## The readings")
    add("")
    if one:
        add("Every reading runs Table I's six rows with the controllers new, old, new-sg (paired with its baseline "
            "old-sg) and old-sg (R0 has new-brownian besides, not used here). Its experiment file differs from "
            "`experiments/table1.json` in the settings its line names, in its trials, seeds and controllers, in "
            "drawing no Figure 1, and, but for R3 (whose calibration is the shipped one), in its calibration: readings that do not re-choose N and λ keep R0's N = 50, λ = 2 (one "
            "candidate on one trial, which cannot change the choice). **Screening**: 25 trials per row and "
            "controller on seed 20171001 + index; **confirmation**: 100 trials on seed 20172001 + index. R0 is not "
            "rerun: its numbers are the shipped table (100 trials, seed 20170101), which counts as confirmed "
            "(amendment 1). The N and λ each run used are in its table's heading.")
    else:
        add("Every reading runs Table II's eight rows (the success rule: no crash) with the controllers new, old, "
            "new-sg (paired with its baseline old-sg) and old-sg (R0 has new-brownian besides, not used here). Its "
            "experiment file differs from `experiments/table2.json` in the settings its line names, in its trials, "
            "seeds and controllers, in keeping no trajectories and drawing no Figure 1, and in its calibration: readings "
            "that do not re-choose "
            "Σ_D and λ keep R0's Σ_D = 0.16, 0.16, 0.16, 1.0 (per step) and λ = 20, with N = 50 (one candidate on one "
            "trial, which cannot change the choice); R3a and R3b re-choose λ among the shipped λ values (20, 40, 80, "
            "100) by the shipped Table II rule on its calibration seed 90000003; R3c runs its one candidate. "
            "**Screening**: 20 trials per row and controller on seed 20181001 + index; **confirmation**: 100 trials "
            "on seed 20182001 + index. R0 is not rerun: its numbers are the shipped Table II (100 trials, seed "
            "20170202), which counts as confirmed: amendment 1's rule for Table I's R0, applied to Table II's by "
            "analogy (amendment 6 does not restate it; amendment 7, written after nine of the twelve screenings (R1–R5b) were seen, "
            "says so). The rows with M = 6000 enter no finding's rule (amendment 6); they are shown, and the "
            "screening rule looks at them as at every row (amendment 7). The Σ_D and λ each run used are "
            "in its table's heading.")
    add("")
    add("| reading | index | what changes from R0 | screening | confirmation |")
    add("|---|---|---|---|---|")
    status = {}
    for rid, index, what, _ in readings:
        if rid == "R0":
            r0rec = records[("R0", "shipped")]
            add(f"| R0 | – | {what} | – | shipped Table {T.roman}, {r0rec['trials']} trials, seed {r0rec['seed']} "
                "(counts as confirmed) |")
            continue
        cells = []
        for stage in ("screening", "confirmation"):
            rec = records.get((rid, stage))
            cells.append(f"{rec['trials']} trials, seed {rec['seed']}" if rec else "not committed yet")
        scr = records.get((rid, "screening"))
        if scr is not None and (rid, "confirmation") not in records:  # what the screening rule asks
            cells[1] = "not run yet (singled out)" if singled_out(scr)[0] else "not needed (not singled out)"
        add(f"| {rid} | {index} | {what} | {cells[0]} | {cells[1]} |")
    add("")
    # --- screening -> confirmation
    add("## Which readings go on to confirmation")
    add("")
    add("The rule (pre-registration §2), applied here to the screening records: *a reading goes on to 100 trials "
        "on fresh seeds when, in any row, new and old differ by at least 10 points or the screening McNemar p < "
        + ("0.1.* (At 25 trials, 10 points are 2.5 trials: a difference of 3 trials or more.)" if one else
           "0.1.* (At 20 trials, 10 points are 2 trials: a difference of 2 trials or more. Any of the eight rows "
           "counts, M = 6000 included: amendment 6 keeps those rows out of the findings' rules, not out of this "
           "one.)"))
    add("")
    add("| reading | largest \\|new − old\\| (points, first such row) | smallest McNemar p (first such row) | singled out "
        "| confirmation |")
    add("|---|---|---|---|---|")
    groups = {"singled": [], "pending": [], "confirmed": [], "not": [], "unscreened": [], "unsanctioned": []}
    for rid, _, _, _ in readings[1:]:
        scr, conf = records.get((rid, "screening")), records.get((rid, "confirmation"))
        if scr is None:
            groups["unscreened"].append(rid)
            if conf is not None:
                groups["unsanctioned"].append(rid)
            status[rid] = "screening not committed yet"
            add(f"| {rid} | – | – | screening not committed yet | "
                f"{'committed (not used: no screening)' if conf else 'not committed yet'} |")
            continue
        hit, (gap, grow), (p, prow) = singled_out(scr)
        if hit:
            groups["singled"].append(rid)
            groups["confirmed" if conf else "pending"].append(rid)
            status[rid] = "singled out, confirmed" if conf else "singled out, not confirmed yet"
        else:
            groups["not"].append(rid)
            if conf is not None:
                groups["unsanctioned"].append(rid)
            status[rid] = "screening only (not singled out)"
        verdict = "yes" if hit else "no"
        c = ("committed" if hit else "committed (not used: not singled out)") if conf else (
            "pending" if hit else "not needed")
        # Rows tied at the largest difference are counted, not hidden behind the first one.
        tied = sum(abs(r["pairs"][0]["successes"] - r["pairs"][0]["baseline_successes"]) * 100 / scr["trials"] == gap
                   for r in scr["rows"]) - 1
        also = "" if tied == 0 else f"; and {tied} more row{'s' if tied > 1 else ''}"
        add(f"| {rid} | {gap:.0f} ({scr['rows'][grow]['label']}{also}) | {p:.3g} ({scr['rows'][prow]['label']}) | "
            f"{verdict} | {c} |")
    add("")
    add(f"- Singled out: {ids(groups['singled'])}; their confirmation committed: {ids(groups['confirmed'])}; "
        f"pending: {ids(groups['pending'])}.")
    add(f"- Not singled out (screening only): {ids(groups['not'])}.")
    add(f"- Screening not committed yet: {ids(groups['unscreened'])}.")
    if groups["unsanctioned"]:
        add(f"- Confirmation committed but not called for by the rule (shown below, used in no finding): "
            f"{ids(groups['unsanctioned'])}.")
    add("")
    # --- findings
    counted = {"R0": records[("R0", "shipped")]}
    for rid in groups["confirmed"]:
        counted[rid] = records[(rid, "confirmation")]
    verdicts = {rid: findings(rec) for rid, rec in counted.items()}
    add("## The paper's findings across the readings")
    add("")
    add("The verdicts of pre-registration §2, on confirmed numbers only (R0's shipped table, and the confirmation "
        "of each reading the rule singled out). Implemented as written:")
    add("")
    add("- **F1** *new succeeds more often than old as Σ_J grows*: supported when new ≥ old at the two "
        f"largest-Σ_J rows at {T.f1_rows} with McNemar p < 0.05 in favour of new in at least one; "
        "contradicted when old > new with p < 0.05 in either; otherwise inconclusive.")
    add("- **F2** *with small jump noise both succeed*: supported when new and old both succeed in at least 95 % of "
        f"the trials at the mildest row ({T.f2_row}). The pre-registration gives F2 no contradiction rule: a "
        "reading that misses it is listed as *not supported*, not as contradicting.")
    add("- **F3** *a higher jump rate lowers both success rates*: supported when, for each of new and old, the "
        f"rate at {T.f3_rows} with non-overlapping 95 % Wilson intervals; "
        "contradicted when, for each of them, it is above with non-overlapping intervals (the reverse); "
        "otherwise inconclusive. The evidence names each controller's outcome, so a reversal in one controller "
        "alone is visible.")
    add("")
    for f in ("F1", "F2", "F3"):
        by = {}
        for rid in counted:
            by.setdefault(verdicts[rid][f][0], []).append(rid)
        kinds = ("supports", "contradicts", "inconclusive") if f != "F2" else ("supports", "not supported")
        parts = [f"{k}: {ids(by.get(k, []))}" for k in kinds]
        add(f"- **{f}** (confirmed numbers) — " + "; ".join(parts) + f"; not confirmed yet: {ids(groups['pending'])}; "
            f"screening only (not singled out): {ids(groups['not'])}; screening not committed yet: "
            f"{ids(groups['unscreened'])}.")
    add("")
    add(T.f_head)
    add("|---|---|---|---|---|")
    for rid, rec in counted.items():
        v = verdicts[rid]
        add(f"| {rid} | {rec['stage']}, {rec['trials']} trials | **{v['F1'][0]}**: {v['F1'][1]} | "
            f"**{v['F2'][0]}**: {v['F2'][1]} | **{v['F3'][0]}**: {v['F3'][1]} |")
    add("")
    add("**What a reading that was not singled out means for the findings.** The screening rule looks only at "
        f"new − old. A reading it did not single out had, at {K0} trials per row, new and old less than 10 points "
        "apart in every row and no McNemar p below 0.1. It is not confirmed, so by the pre-registration it enters "
        "no finding: it neither supports nor contradicts F1, F2 or F3. That is not evidence that new and old are "
        f"equal under it: its 95 % intervals for new − old (in its table below) say which differences {K0} paired "
        "trials per row leave open. And the rule never looks at what F2 and F3 concern, the success levels (both at "
        "the mildest row; each controller at ν = 0.5 against ν = 0.1): a reading that was not singled out may "
        "still bear on them, but its screening numbers are shown, not counted (the orientation table below).")
    not_sel = [records[(rid, "screening")] for rid in groups["not"]]
    if not_sel:
        lo = min(x["diff_lo"] for rec in not_sel for r in rec["rows"] for x in r["pairs"][:1])
        hi = max(x["diff_hi"] for rec in not_sel for r in rec["rows"] for x in r["pairs"][:1])
        wide = [rec["reading"] for rec in not_sel
                if any(r["pairs"][0]["diff_lo"] < -10 or r["pairs"][0]["diff_hi"] > 10 for r in rec["rows"])]
        who = "each of them" if len(wide) == len(not_sel) else (f"{ids(wide)} (not the others)" if wide else "none of them")
        add(f"For the readings not singled out here ({ids(groups['not'])}), the screening's 95 % intervals for "
            f"new − old reach from {lo:.1f} to {hi:.1f} points across the rows; in {who}, some row's interval "
            "reaches past ±10 points, so a difference of the size the rule looks for is not excluded there.")
    add("")
    screened_only = [rid for rid in groups["not"] + groups["pending"]]
    if screened_only:
        add(f"For orientation only, the same rules applied to the {K0} screening trials of the readings not confirmed "
            f"(shown, counted in no finding; at {K0} trials, supporting F1 or F3 takes large differences). The words "
            "below are what the rules would say on screening numbers, with p values not adjusted for the many readings "
            "and rows screened; they are not findings:")
        add("")
        add(T.f_head)
        add("|---|---|---|---|---|")
        for rid in [r for r, _, _, _ in readings if r in screened_only]:
            rec = records[(rid, "screening")]
            v = findings(rec)
            add(f"| {rid} | screening, {rec['trials']} trials; {status[rid]} | {v['F1'][0]}: {v['F1'][1]} | "
                f"{v['F2'][0]}: {v['F2'][1]} | {v['F3'][0]}: {v['F3'][1]} |")
        add("")
    # --- figure
    add("## Specification curve")
    add("")
    add("![Specification curve of new − old](spec_curve.png)")
    add("")
    add(f"One point per reading and Table {T.roman} row: new − old in percentage points with its Newcombe 95 % interval, "
        "sorted by the difference. Each reading shows its confirmation where one is committed, else its screening "
        f"(R0: the shipped table). Filled: shipped or confirmation (100 trials); hollow: screening ({K0} trials). "
        f"Beneath, each column marks the point's reading (what it changes) and its Table {T.roman} row. The numbers are "
        f"[`spec_curve.csv`](spec_curve.csv). Points: {len(points)}; of them below zero (old ahead): "
        f"{sum(p['diff'] < 0 for p in points)}, at zero: {sum(p['diff'] == 0 for p in points)}, above zero: "
        f"{sum(p['diff'] > 0 for p in points)}; intervals wholly below zero: {sum(p['hi'] < 0 for p in points)}, "
        f"wholly above zero: {sum(p['lo'] > 0 for p in points)}.")
    add("")
    # --- per-reading tables
    add("## The numbers, per reading")
    add("")
    add("Success counts under the table's rule with Wilson 95 % intervals (as proportions); new − old (and new-sg − "
        "old-sg) in percentage points with Newcombe's 95 % interval for paired proportions; the exact two-sided "
        "McNemar test on the trials paired by index (b: only the first succeeded, c: only the second); the median "
        "over trials of each episode's median ESS, in % of M. The stage of every number is in the heading above "
        "its table.")
    add("")
    for rec in ordered_records(readings, records):
        rid, stage = rec["reading"], rec["stage"]
        rel = f"../{T.r0}/" if rid == "R0" else T.link(rec["folder"])
        if stage == "shipped":
            label = f"shipped Table {T.roman}, counts as confirmed"
        elif stage == "screening":
            label = status[rid]
        else:
            label = "used in the findings" if rid in groups["confirmed"] else "not used in the findings"
        sd = "" if one else "Σ_D = " + ", ".join(f"{v:g}" for v in rec["sigma_d"]) + ", "
        add(f"### {rid}: {stage}, {rec['trials']} trials, seed {rec['seed']}, N = {rec['horizon']}, "
            f"{sd}λ = {rec['lambda']:g} — {label}")
        add("")
        add(f"Records: [`{rel}`]({rel}report.md).")
        add("")
        add(TABLE_HEAD)
        for row in rec["rows"]:
            add(table_line(rec, row))
        add("")
    add("## How the numbers are computed")
    add("")
    add("Taken from each folder's `summary.json` (computed by `mppi-jump reproduce`): success counts, Wilson 95 % "
        "intervals, the McNemar b, c and exact p, and the median ESS (the middle entry of `ess_percent`, which holds "
        "the 10th, 50th and 90th percentiles over the trials of 100 · ess_median / samples). Computed by "
        "`scripts/multiverse.py`: the paired difference new − old = (b − c)/n and its 95 % interval by Newcombe "
        "(1998, Statistics in Medicine 17:2635–2650), method 10: with a = both succeed, d = neither, n trials, "
        "p₁ = (a + b)/n, p₂ = (a + c)/n, Wilson intervals (l₁, u₁), (l₂, u₂), and φ = the phi coefficient of the "
        "paired table with Newcombe's correction (ad − bc − n/2 in its numerator when ad − bc > n/2, 0 when 0 ≤ "
        "ad − bc ≤ n/2), L = θ − √((p₁ − l₁)² − 2φ(p₁ − l₁)(u₂ − p₂) + (u₂ − p₂)²), U = θ + √((u₁ − p₁)² − "
        "2φ(u₁ − p₁)(p₂ − l₂) + (p₂ − l₂)²).")
    add("")
    return "\n".join(L)


def ids(xs):
    return ", ".join(xs) if xs else "none"

