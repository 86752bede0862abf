#!/usr/bin/env python3
"""Recomputes every number of a `mppi-jump reproduce` report from its per-trial records.

Usage: check_report.py [--without-trajectories] OUT_DIR
       (checks each OUT_DIR/<experiment>/ that has a report.md)

--without-trajectories: where an experiment's trajectories/ folder is absent (a clean checkout
of the committed results: the per-trial trajectories are not committed), Fig. 6's total
variance is not recomputed, and the output says so; everything else is.

Independent of experiment/ (analysis.cpp, report.cpp): the Wilson interval, the exact McNemar test, the quantiles,
the calibration rule (its choice: the ESS rule, or the matched_regime rule of
docs/reproduction/preregistration.md §1 from calibration.jsonl's candidate and calibration_row
fields), the tolerances applied (a candidate's "success" overrides), the new >= old and
"perfect" verdicts, Fig. 6's total variance and Fig. 1's trial are written again here from their
definitions (standard library only), and compared with summary.json and report.md. Not
recomputed: the trend and spread verdicts' wording (their inputs, the counts and total
variances, are).
"""
import csv
import json
import math
import os
import re
import sys

failures = []
skipped = []
WITHOUT_TRAJECTORIES = False


def check(cond, what):
    if not cond:
        failures.append(what)


def close(a, b, what, tol=1e-12):
    check(abs(a - b) <= tol * max(1.0, abs(a), abs(b)), f"{what}: {a!r} != {b!r}")


def check_total_variance_from_bands(d, e, summary):
    """Without the trajectories, Fig. 6's totals are recomputed from the committed bands (Figs. 2-5):
    bands.csv holds, per row, controller, state and kept time, mean ± z·SD with z = Φ⁻¹(0.975), so
    Σ over the states and times of ((upper - lower) / 2z)² is the total variance (the quadrotor's
    derived roll is drawn, not summed). Its nine printed digits leave a relative error near 1e-8;
    the tolerance is 1e-6. Each of summary.json's and total_variance.csv's totals must match, and
    every kept row and controller must have its bands."""
    bands_file, tv_file = os.path.join(d, "bands.csv"), os.path.join(d, "total_variance.csv")
    if not (os.path.exists(bands_file) and os.path.exists(tv_file)):
        check(False, f"{d}: trajectories not committed and no bands.csv/total_variance.csv to check Fig. 6 against")
        return
    z = 1.959963984540054  # Φ⁻¹(0.975), as the report writes the bands
    derived = {"roll"} if e["system"] == "quadrotor" else set()
    total, cells = {}, {}
    with open(bands_file, encoding="utf-8", newline="") as f:
        for r in csv.DictReader(f):
            key = (int(r["row"]), r["controller"])
            cells[key] = cells.get(key, 0) + 1
            if r["state"] in derived:
                continue
            sd = (float(r["upper"]) - float(r["lower"])) / (2 * z)
            total[key] = total.get(key, 0.0) + sd * sd
    with open(tv_file, encoding="utf-8", newline="") as f:
        listed = {(int(r["row"]), r["controller"]): float(r["total_variance"]) for r in csv.DictReader(f)}
    names = [c["name"] for c in e["controllers"]]
    for i, row in enumerate(e["rows"]):
        if not row.get("trajectories"):
            continue
        for name in names:
            key = (i, name)
            if key not in total:
                check(False, f"{d}: bands.csv lacks row {i} {name}")
                continue
            want = summary["rows"][i]["controllers"][name]["total_variance"]
            close(want, total[key], f"{d}: row {i} {name} total variance against bands.csv", 1e-6)
            check(key in listed, f"{d}: total_variance.csv lacks row {i} {name}")
            if key in listed:
                close(listed[key], total[key], f"{d}: total_variance.csv row {i} {name} against bands.csv", 1e-6)
    sizes = set(cells.values())
    check(len(sizes) <= 1, f"{d}: bands.csv has {sorted(sizes)} lines per row and controller (one grid expected)")


def quantile(values, q):  # Hyndman-Fan type 7
    v = sorted(values)
    h = (len(v) - 1) * q
    lo = math.floor(h)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (h - lo) * (v[hi] - v[lo])


def wilson(k, n, z=1.959963984540054):
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (0.0 if k == 0 else max(0.0, centre - half), 1.0 if k == n else min(1.0, centre + half))


def mcnemar(b, c):
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(b, c) + 1)) / 2.0 ** n
    return min(1.0, 2 * tail)


def records(path):
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f]


def check_experiment(d):
    e = json.load(open(os.path.join(d, "manifest.json"), encoding="utf-8"))["experiment"]
    summary = json.load(open(os.path.join(d, "summary.json"), encoding="utf-8"))
    report = open(os.path.join(d, "report.md"), encoding="utf-8").read()
    trials = records(os.path.join(d, "trials.jsonl"))
    cal = records(os.path.join(d, "calibration.jsonl"))
    # The report covers trials 0..K-1; a folder may hold more (it grows without rerunning).
    K, names = summary["trials"], [c["name"] for c in e["controllers"]]
    by = {(r["row"], r["controller"], r["trial"]): r for r in trials}
    check(len(by) == len(trials), f"{d}: duplicated records")
    check(all((i, n, t) in by for i in range(len(e["rows"])) for n in names for t in range(K)), f"{d}: records missing")
    check(f"{K} trials per row" in report, f"{d}: report does not say {K} trials")
    # Every record's trial fits its key and its row's settings.
    for r in trials:
        check(r["key"] == f"t/{r['row']}/{r['controller']}/{r['trial']}", f"{d}: key {r['key']}")

    # Calibration: the written rule.
    if e["calibration"].get("method", "ess") == "matched_regime":
        check_matched_regime(d, e, summary, report, cal)
    else:
        check_ess_rule(d, e, summary, report, cal)
    check_tolerances(d, e, summary, report)
    check_rows(d, e, summary, report, trials, K, names, by)


# The ESS rule (calibration.method ess, the default): eligible when the median ESS of new and old
# is at least min_ess_fraction of M; the most successes of new + old; ties the larger ESS, then
# the earlier candidate.
def check_ess_rule(d, e, summary, report, cal):
    C, ct = len(e["calibration"]["candidates"]), e["calibration"]["trials"]
    cby = {(r["row"], r["controller"], r["trial"]): r for r in cal}
    check(len(cby) == len(cal) == C * 2 * ct, f"{d}: calibration incomplete")
    stats = []
    for k in range(C):
        succ, frac = 0, []
        for name in ("new", "old"):
            rs = [cby[(k, name, t)] for t in range(ct)]
            succ += sum(r["success"] and r["task_success"] for r in rs)
            frac.append(quantile([r["ess_median"] / r["samples"] for r in rs], 0.5))
        stats.append((succ, min(frac)))
        close(summary["calibration"][k]["median_ess_fraction"]["new"], frac[0], f"{d}: calibration {k} ESS new")
        close(summary["calibration"][k]["median_ess_fraction"]["old"], frac[1], f"{d}: calibration {k} ESS old")
        check(sum(summary["calibration"][k]["successes"].values()) == succ, f"{d}: calibration {k} successes")
    threshold = e["calibration"].get("min_ess_fraction", 0.03)
    eligible = [k for k in range(C) if stats[k][1] >= threshold] or list(range(C))
    best = eligible[0]
    for k in eligible:
        if stats[k][0] > stats[best][0] or (stats[k][0] == stats[best][0] and stats[k][1] > stats[best][1]):
            best = k
    check(summary["chosen_candidate"] == best, f"{d}: chosen candidate {summary['chosen_candidate']} != {best}")
    check(f"| {best} | `" in report and "**chosen**" in report.split(f"| {best} | `")[1].split("\n")[0],
          f"{d}: report does not mark candidate {best} chosen")


# The matched_regime rule (preregistration §1), from the records alone: each calibration record
# names its candidate and calibration row (its key's row is the unit candidate·2 + i, i = 0 the
# mild row, 1 the target row). Eligible: new and old each succeed (the table's rule and the task
# rule together) in at least min_mild_successes of the trials at the mild row; chosen: the
# eligible candidate whose old successes at the target row are closest to target_old_rate ×
# trials, ties (within 1e-9) by candidate order; none eligible: the closest among all, and the
# report's first line says so. Only those counts are read: never new at the target row, nor ESS.
def check_matched_regime(d, e, summary, report, cal):
    c = e["calibration"]
    C, ct = len(c["candidates"]), c["trials"]
    mild, target_row, least = c["mild_row"], c["target_row"], c["min_mild_successes"]
    units = [mild, target_row]
    by = {}
    for r in cal:
        k, i = r.get("candidate"), r.get("calibration_row")
        check(isinstance(k, int) and 0 <= k < C and i in units, f"{d}: calibration record {r['key']} names no candidate and row")
        if not (isinstance(k, int) and i in units):
            continue
        check(r["row"] == k * 2 + units.index(i), f"{d}: calibration record {r['key']} is not unit {k}·2 + row {i}")
        check(r["key"] == f"c/{r['row']}/{r['controller']}/{r['trial']}", f"{d}: key {r['key']}")
        by[(k, i, r["controller"], r["trial"])] = r
    check(len(by) == len(cal) == C * 2 * 2 * ct, f"{d}: calibration incomplete")

    def successes(k, row, name):
        return sum(by[(k, row, name, t)]["success"] and by[(k, row, name, t)]["task_success"] for t in range(ct))

    target = c["target_old_rate"] * ct
    counts = [(successes(k, mild, "new"), successes(k, mild, "old"), successes(k, target_row, "old")) for k in range(C)]
    eligible = [k for k in range(C) if counts[k][0] >= least and counts[k][1] >= least]
    pool = eligible or list(range(C))
    best = pool[0]
    for k in pool:
        if abs(counts[k][2] - target) < abs(counts[best][2] - target) - 1e-9:
            best = k
    check(summary.get("calibration_method") == "matched_regime", f"{d}: summary does not name the matched_regime method")
    check(summary["chosen_candidate"] == best, f"{d}: chosen candidate {summary['chosen_candidate']} != {best}")
    check(summary.get("no_candidate_eligible") == (not eligible), f"{d}: no_candidate_eligible")
    close(summary["calibration_target"], target, f"{d}: calibration target")
    for k in range(C):
        got = summary["calibration"][k]
        check(got["successes"] == {"new": counts[k][0], "old": counts[k][1]}, f"{d}: calibration {k} mild-row successes")
        check(got["target_successes"] == {"new": successes(k, target_row, "new"), "old": counts[k][2]},
              f"{d}: calibration {k} target-row successes")
        check(got["eligible"] == (k in eligible), f"{d}: calibration {k} eligibility")
        close(got["distance_to_target"], abs(counts[k][2] - target), f"{d}: calibration {k} distance")
    row = report.split(f"| {best} | `")
    check(len(row) > 1 and "**chosen**" in row[1].split("\n")[0], f"{d}: report does not mark candidate {best} chosen")
    first = report.split("\n", 1)[0]
    check(first.startswith("**No candidate was eligible") == (not eligible),
          f"{d}: report's first line {'does not say' if not eligible else 'says'} that no candidate was eligible")


# The tolerances of the chosen candidate (its "success" object over the experiment's, over the
# systems' defaults) judge the table; the summary and the report state them when any candidate
# (or the experiment) sets one.
def check_tolerances(d, e, summary, report):
    chosen = e["calibration"]["candidates"][summary["chosen_candidate"]]
    rule = e["success"]["rule"]
    if rule == "cartpole_balance":
        t = {"balance_angle": 0.3, "hold_time": 0.5, "loss_angle": 1.5707963267948966, "final_window": 1.0,
             "task_angle": 0.3}
    else:
        t = {"target_radius": 1.0}
    defaults = dict(t)
    t.update({k: v for k, v in e["success"].items() if k != "rule"})
    stated = any("success" in c for c in e["calibration"]["candidates"]) or t != defaults
    t.update(chosen.get("success", {}))
    check(("success_tolerances" in summary) == stated, f"{d}: summary's success_tolerances {'missing' if stated else 'unexpected'}")
    if not stated:
        return
    got = dict(summary["success_tolerances"])
    check(got.pop("rule", None) == rule, f"{d}: success_tolerances rule")
    check(set(got) == set(t) and all(abs(got[k] - t[k]) <= 1e-12 for k in t), f"{d}: success_tolerances {got} != {t}")
    if rule == "cartpole_balance":
        check(f"the system's task rule task_angle {t['task_angle']:g} rad" in report, f"{d}: report lacks the task angle")
        check(f"balanced (within {t['balance_angle']:g} rad of upright" in report, f"{d}: report lacks the balance angle")
    else:
        check(f"the system's task rule target_radius {t['target_radius']:g} m" in report, f"{d}: report lacks the target radius")


def check_rows(d, e, summary, report, trials, K, names, by):
    # Rows.
    counts = {}
    for i, row in enumerate(e["rows"]):
        got = summary["rows"][i]["controllers"]
        for name in names:
            rs = [by[(i, name, t)] for t in range(K)]
            s = sum(r["success"] for r in rs)
            counts[(i, name)] = s
            lo, hi = wilson(s, K)
            check(got[name]["successes"] == s, f"{d}: row {i} {name}: {got[name]['successes']} != {s}")
            close(got[name]["wilson95"][0], lo, f"{d}: row {i} {name} Wilson low")
            close(got[name]["wilson95"][1], hi, f"{d}: row {i} {name} Wilson high")
            check(f"{s}/{K} [{lo:.2f}, {hi:.2f}]" in report, f"{d}: report lacks '{s}/{K} [{lo:.2f}, {hi:.2f}]'")
            ess = [100 * r["ess_median"] / r["samples"] for r in rs]
            for q, v in zip((0.1, 0.5, 0.9), got[name]["ess_percent"]):
                close(v, quantile(ess, q), f"{d}: row {i} {name} ESS q{q}")
            close(got[name]["mean_running_cost"], sum(r["running_cost"] for r in rs) / K, f"{d}: row {i} {name} cost", 1e-9)
        for name in names:
            if name == "old":
                continue
            b = sum(by[(i, name, t)]["success"] and not by[(i, "old", t)]["success"] for t in range(K))
            c = sum(by[(i, "old", t)]["success"] and not by[(i, name, t)]["success"] for t in range(K))
            m = got[name]["mcnemar_vs_old"]
            check((m["b"], m["c"]) == (b, c), f"{d}: row {i} {name} discordant pairs")
            close(m["p"], mcnemar(b, c), f"{d}: row {i} {name} McNemar p")
        # A controller's declared baseline (new-sg's is old-sg): the same pairing against it.
        for ctl in e["controllers"]:
            base = ctl.get("baseline")
            check(("mcnemar_vs_baseline" in got[ctl["name"]]) == bool(base), f"{d}: row {i} {ctl['name']} baseline pairing")
            if not base:
                continue
            name = ctl["name"]
            b = sum(by[(i, name, t)]["success"] and not by[(i, base, t)]["success"] for t in range(K))
            c = sum(by[(i, base, t)]["success"] and not by[(i, name, t)]["success"] for t in range(K))
            m = got[name]["mcnemar_vs_baseline"]
            check((m["baseline"], m["b"], m["c"]) == (base, b, c), f"{d}: row {i} {name} vs {base} discordant pairs")
            close(m["p"], mcnemar(b, c), f"{d}: row {i} {name} vs {base} McNemar p")
    ge = sum(counts[(i, "new")] >= counts[(i, "old")] for i in range(len(e["rows"])))
    v = [x for x in summary["verdicts"] if x["finding"].startswith("New MPPI succeeds at least as often")]
    check(len(v) == 1 and v[0]["confirmed"] == (ge == len(e["rows"])), f"{d}: verdict new >= old")

    # A controller the paper reports at 100 % everywhere: the verdict is "every trial of every row".
    for name in ("new", "old"):
        if all(isinstance(r.get("paper"), dict) and r["paper"].get(name) == 100 for r in e["rows"]):
            v = [x for x in summary["verdicts"] if x["finding"].startswith(name + " MPPI succeeds in every trial")]
            check(len(v) == 1 and v[0]["confirmed"] == all(counts[(i, name)] == K for i in range(len(e["rows"]))),
                  f"{d}: verdict {name} perfect")

    # Fig. 6: total variance from the kept trajectories (sample variance over trials).
    kept_any = any(row.get("trajectories") for row in e["rows"])
    no_trajectories = WITHOUT_TRAJECTORIES and kept_any and not os.path.isdir(os.path.join(d, "trajectories"))
    if no_trajectories:
        skipped.append(f"{d}: total variance from the trajectories (no trajectories/ folder; checked against "
                       "bands.csv instead)")
        check_total_variance_from_bands(d, e, summary)
    for i, row in enumerate(e["rows"]):
        if not row.get("trajectories") or no_trajectories:
            continue
        for name in names:
            runs = []
            for t in range(K):
                with open(os.path.join(d, "trajectories", f"r{i}-{name}-t{t}.csv"), encoding="utf-8") as f:
                    rows = list(csv.reader(f))
                header, rows = rows[0], rows[1:]
                runs.append([[float(x) for x in r[1:]] for r in rows])
            # Aborted episodes (shorter, or a non-finite state) are left out and counted.
            T = max(len(r) for r in runs)
            kept = [r for r in runs if len(r) == T and all(math.isfinite(v) for row in r for v in row)]
            got = summary["rows"][i]["controllers"][name]["variance_trials"]
            check((got["used"], got["excluded_aborted"]) == (len(kept), K - len(kept)), f"{d}: row {i} {name} kept trials")
            runs, K_all, K = kept, K, len(kept)

            def total_variance(runs):
                total = 0.0
                for t in range(T):
                    for s in range(len(runs[0][0])):
                        xs = [r[t][s] for r in runs]
                        mean = sum(xs) / K
                        total += sum((x - mean) ** 2 for x in xs) / (K - 1) if K > 1 else 0.0
                return total

            cell = summary["rows"][i]["controllers"][name]
            if e["system"] == "quadrotor":
                # A crash (z < 0, the state pz) freezes the run at the first kept time below the floor;
                # the total with the post-crash states is reported beside (issue 19 §4).
                close(cell["total_variance_with_post_crash"], total_variance(runs),
                      f"{d}: row {i} {name} total variance with post-crash states", 1e-10)
                z = header.index("pz") - 1
                frozen = 0
                for r in runs:
                    crash = next((t for t in range(T) if r[t][z] < 0), None)
                    if crash is not None:
                        frozen += 1
                        for t in range(crash + 1, T):
                            r[t] = list(r[crash])
                check(cell["variance_trials"]["frozen_at_crash"] == frozen, f"{d}: row {i} {name} runs frozen at a crash")
            close(cell["total_variance"], total_variance(runs), f"{d}: row {i} {name} total variance", 1e-10)
            K = K_all

    # Fig. 1 (choose_figure1): the first trial where new succeeded and old lost its balance at B s
    # with a true jump in [B - 1 s, B]; else the first where old failed and new succeeded; else the
    # first where old failed. The world's jumps are on file for the chosen trial only (figure1_old.csv's
    # jump column): so the chosen trial is checked against the rule it was chosen by, every trial
    # before it against the fallbacks; the trials the first rule passed over before the chosen one
    # (or all, when a fallback chose) are not checked for their jumps (their noise is not on file).
    if e.get("figure1_row", -1) >= 0:
        r = e["figure1_row"]
        fig = summary["figure1"]
        pick = fig["trial"]
        files = {}
        for name in ("new", "old"):
            with open(os.path.join(d, f"figure1_{name}.csv"), encoding="utf-8") as f:
                files[name] = list(csv.reader(f))
            check(len(files[name]) == by[(r, name, pick)]["steps_executed"] + 2, f"{d}: figure1_{name}.csv length")
        header = files["old"][0]
        jump_times = [float(row[0]) for row in files["old"][1:] if row[header.index("jump")] == "1"]
        lost = re.match(r"balanced at [0-9.]+ s, lost at ([0-9.]+) s", by[(r, "old", pick)]["outcome"])
        in_window = [s for s in jump_times if lost and float(lost.group(1)) - 1.0 - 1e-9 <= s <= float(lost.group(1)) + 1e-9]
        old_failed_new_succeeded = [t for t in range(K) if not by[(r, "old", t)]["success"] and by[(r, "new", t)]["success"]]
        if "jump_time" in fig:
            check(pick in old_failed_new_succeeded and lost is not None,
                  f"{d}: figure 1 trial {pick}: the first rule needs new to succeed and old to lose its balance")
            check(in_window and abs(fig["jump_time"] - in_window[-1]) < 1e-9,
                  f"{d}: figure 1 trial {pick}: jump_time {fig['jump_time']} is not the last true jump in the second before the loss {in_window}")
        else:
            want = next(iter(old_failed_new_succeeded), None)
            if want is None:
                want = next((t for t in range(K) if not by[(r, "old", t)]["success"]), 0)
            check(pick == want, f"{d}: figure 1 trial {pick} != {want} (the fallback rules)")
            check(not in_window, f"{d}: figure 1 trial {pick} has a true jump {in_window} in the second before old's loss: "
                                 "the first rule would have chosen it")


def main():
    global WITHOUT_TRAJECTORIES
    args = sys.argv[1:]
    if args and args[0] == "--without-trajectories":
        WITHOUT_TRAJECTORIES = True
        args = args[1:]
    if len(args) != 1:
        sys.exit(__doc__.split("\n\n")[1])
    out = args[0]
    checked = 0
    for name in sorted(os.listdir(out)):
        d = os.path.join(out, name)
        if os.path.exists(os.path.join(d, "report.md")):
            check_experiment(d)
            checked += 1
    check(checked > 0, f"no report in {out}")
    for f in failures:
        print("FAIL:", f)
    for f in skipped:
        print("not checked:", f)
    print(f"check_report: {checked} experiment(s), {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
