#!/usr/bin/env python3
"""Recomputes every number of the multiverse page (docs/reproduction/multiverse/) from the
per-trial records.

Usage: check_multiverse.py [--table 1|2] [--page DIR] [--r0 DIR]
                                                       check the page (default: the committed one)
       check_multiverse.py [--table 1|2] --planted [--page DIR] [--r0 DIR]
                                                       plant three faults in copies and require
                                                       each to be caught (and the clean copy to pass)

--table 2 checks Table II's page (docs/reproduction/multiverse-table2/, R0 docs/reproduction/table2,
the readings of generate.py's T2_READINGS, folders DIR/<experiment name>/, seeds of amendment 6).

Independent of scripts/multiverse.py (it imports nothing of it): with multiverse_rules.py beside
it (the recounting and §2's rules), from each results folder's trials.csv (R0: docs/reproduction/table1), trial by trial, it counts the successes, the
discordant pairs b and c (new vs old, new-sg vs old-sg), and recomputes the Wilson intervals, the
exact McNemar p, the median ESS (100 ess_median/samples, Hyndman-Fan type 7 median over trials)
and Newcombe's 1998 interval for the paired difference (its own copy of method 10, checked first
against published results). Then it compares them with every line of results.csv and
spec_curve.csv, applies the pre-registration's screening rule and F1-F3 verdicts
(docs/reproduction/preregistration.md §2) itself, and requires the README to hold each table
line, list and count it derives. Each results folder's own report is checked by
check_report.py's check_experiment. The Wilson, McNemar and quantile functions are
check_report.py's; the reading ids, indices and descriptions are experiments/multiverse/
generate.py's READINGS (no arithmetic).

With no results folder committed the page holds R0 alone; that is checked the same way.
"""
import csv
import importlib.util
import io
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
import check_report  # noqa: E402  (check_experiment)
from multiverse_rules import (chosen, check_newcombe, names, recompute, screen,  # noqa: E402
                             verdicts, wf)

TOL = 1e-9  # relative (numbers from summary.json, the engine's, against this file's)


TABLE = 1  # the table whose page is checked (main() sets it)


def generate_readings():
    spec = importlib.util.spec_from_file_location("multiverse_generate", ROOT / "experiments" / "multiverse" / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.READINGS if TABLE == 1 else mod.T2_READINGS


def stage_folder(page, rid, stage, name):
    """(the results folder, the page's entry that holds it): Table I nests it in table1-<R>-<stage>/."""
    if TABLE == 1:
        return page / f"table1-{rid}-{stage}" / name, page / f"table1-{rid}-{stage}"
    return page / name, page / name


# --- The check ----------------------------------------------------------------------------------
def run(page, r0):
    """Every failure found on the page and in its folders (an empty list: the page is its records)."""
    failures = []
    fail = failures.append
    check_newcombe(fail)
    loaded = load_stages(page, r0, fail)
    if loaded is None:
        return failures
    readings, order, t1, stages = loaded
    check_results_csv(page, order, stages, fail)
    lines = readings_table(readings, t1, stages)
    g = screening(order, stages, lines)
    findings(order, stages, g, lines)
    spec_curve(page, order, stages, fail, lines)
    blocks = reading_blocks(order, stages, g, lines)
    check_readme(page, lines, blocks, fail)
    return failures


def load_stages(page, r0, fail):
    """(readings, their order, the shipped table's experiment, {(reading, stage): (folder, K, seed, rows,
    chosen)}), each committed folder's own report checked by check_report on the way; None if R0's
    records are unreadable."""
    readings = generate_readings()
    order = ["R0"] + [r[0] for r in readings]
    t1 = json.load(open(ROOT / "experiments" / f"table{TABLE}.json", encoding="utf-8"))
    nrows = len(t1["rows"])
    stages = {}  # (reading, stage) -> (folder, K, seed, rows, chosen)
    try:
        stages[("R0", "shipped")] = (r0, t1["trials"], t1["seed"], recompute(r0, t1["trials"], nrows),
                                     chosen(r0, t1))
    except (KeyError, ValueError, OSError) as x:
        fail(f"{r0}: records unreadable ({x!r})")
        return None
    check_report.WITHOUT_TRAJECTORIES = True
    for rid, index, _, _, _ in readings:
        for stage in ("screening", "confirmation"):
            file = ROOT / "experiments" / "multiverse" / f"table{TABLE}-{rid}-{stage}.json"
            e = json.load(open(file, encoding="utf-8"))
            folder, entry = stage_folder(page, rid, stage, e["name"])
            if not entry.exists():
                continue
            if not (folder / "report.md").exists():
                fail(f"{folder}: no report.md")
                continue
            before = len(check_report.failures)
            check_report.check_experiment(str(folder))
            for x in check_report.failures[before:]:
                fail(f"check_report: {x}")
            base = 20171001 if TABLE == 1 else 20181001
            expected_seed = (base if stage == "screening" else base + 1000) + index
            if e["trials"] != ((25 if TABLE == 1 else 20) if stage == "screening" else 100):
                fail(f"{file}: {e['trials']} trials, not the pre-registered number")
            if e["seed"] != expected_seed:
                fail(f"{file}: seed {e['seed']} != {expected_seed}")
            try:
                stages[(rid, stage)] = (folder, e["trials"], e["seed"], recompute(folder, e["trials"], nrows),
                                        chosen(folder, e))
            except (KeyError, ValueError, OSError) as x:
                fail(f"{folder}: records unreadable ({x!r})")
    return readings, order, t1, stages


def check_results_csv(page, order, stages, fail):
    """results.csv, line by line."""
    expected = []
    for rid in order:
        for stage in ("shipped", "screening", "confirmation"):
            if (rid, stage) not in stages:
                continue
            _, K, seed, rows, (N, lam, sd) = stages[(rid, stage)]
            for r in rows:
                for x in r["pairs"]:
                    expected.append({"reading": rid, "stage": stage, "trials": K, "seed": seed, "horizon": N,
                                     "lambda": lam, **({"sigma_d": " ".join(repr(v) for v in sd)} if TABLE == 2 else {}),
                                     "row": r["i"],
                                     "label": r["label"], "controller": x["first"], "baseline": x["second"],
                                     "successes": x["s1"], "baseline_successes": x["s2"], "rate": x["s1"] / K,
                                     "baseline_rate": x["s2"] / K, "wilson_lo": x["w1"][0], "wilson_hi": x["w1"][1],
                                     "baseline_wilson_lo": x["w2"][0], "baseline_wilson_hi": x["w2"][1],
                                     "mcnemar_b": x["b"], "mcnemar_c": x["c"], "mcnemar_p": x["p"],
                                     "diff_pp": x["d"], "diff_lo_pp": x["lo"], "diff_hi_pp": x["hi"],
                                     "ess_median_pct": x["e1"], "baseline_ess_median_pct": x["e2"]})
    compare_csv(page / "results.csv", expected, fail)


def readings_table(readings, t1, stages):
    """The readings' table's lines."""
    lines = []
    if TABLE == 1:
        lines = ["| R0 | – | nothing: the shipped Table I (Algorithm 1's combined importance noise, c = 1, the ESS-rule "
                 f"calibration's N = 50, λ = 2) | – | shipped Table I, {t1['trials']} trials, seed {t1['seed']} (counts as "
                 "confirmed) |"]
    else:
        lines = ["| R0 | – | nothing: the shipped Table II (Algorithm 1's combined importance noise, c = 1, its "
                 "calibration's Σ_D = 0.16, 0.16, 0.16, 1.0 and λ = 20, N = 50) | – | shipped Table II, "
                 f"{t1['trials']} trials, seed {t1['seed']} (counts as confirmed) |"]
    for rid, index, what, _, _ in readings:
        cells = [f"{stages[(rid, st)][1]} trials, seed {stages[(rid, st)][2]}" if (rid, st) in stages else "not committed yet"
                 for st in ("screening", "confirmation")]
        if (rid, "screening") in stages and (rid, "confirmation") not in stages:
            scr = stages[(rid, "screening")]
            cells[1] = "not run yet (singled out)" if screen(scr[3], scr[1])[0] else "not needed (not singled out)"
        lines.append(f"| {rid} | {index} | {what} | {cells[0]} | {cells[1]} |")
    return lines


def screening(order, stages, lines):
    """The screening rule's table and lists (appended to lines); the readings grouped by it."""
    singled, pending, confirmed, not_singled, unscreened, unsanctioned = [], [], [], [], [], []
    screen_lines = []
    status = {}
    for rid in order[1:]:
        scr, conf = stages.get((rid, "screening")), stages.get((rid, "confirmation"))
        if scr is None:
            unscreened.append(rid)
            if conf:
                unsanctioned.append(rid)
            status[rid] = "screening not committed yet"
            screen_lines.append(f"| {rid} | – | – | screening not committed yet | "
                                f"{'committed (not used: no screening)' if conf else 'not committed yet'} |")
            continue
        goes, (gap, grow), (p, prow) = screen(scr[3], scr[1])
        labels = [r["label"] for r in scr[3]]
        if goes:
            singled.append(rid)
            (confirmed if conf else pending).append(rid)
            status[rid] = "singled out, confirmed" if conf else "singled out, not confirmed yet"
            c = "committed" if conf else "pending"
        else:
            not_singled.append(rid)
            status[rid] = "screening only (not singled out)"
            c = "committed (not used: not singled out)" if conf else "not needed"
            if conf:
                unsanctioned.append(rid)
        ties = [r["i"] for r in scr[3] if abs(r["pairs"][0]["s1"] - r["pairs"][0]["s2"]) == abs(
            scr[3][grow]["pairs"][0]["s1"] - scr[3][grow]["pairs"][0]["s2"])]
        more = f"; and {len(ties) - 1} more row" + ("s" if len(ties) > 2 else "") if len(ties) > 1 else ""
        screen_lines.append(f"| {rid} | {gap:.0f} ({labels[grow]}{more}) | {p:.3g} ({labels[prow]}) | "
                            f"{'yes' if goes else 'no'} | {c} |")
    lines += screen_lines
    lines.append(f"- Singled out: {names(singled)}; their confirmation committed: {names(confirmed)}; "
                 f"pending: {names(pending)}.")
    lines.append(f"- Not singled out (screening only): {names(not_singled)}.")
    lines.append(f"- Screening not committed yet: {names(unscreened)}.")
    if unsanctioned:
        lines.append(f"- Confirmation committed but not called for by the rule (shown below, used in no finding): "
                     f"{names(unsanctioned)}.")
    return {"singled": singled, "pending": pending, "confirmed": confirmed, "not_singled": not_singled,
            "unscreened": unscreened, "status": status}


def findings(order, stages, g, lines):
    """The findings, on confirmed numbers only (appended to lines)."""
    confirmed, pending, not_singled, unscreened, status = (g[k] for k in ("confirmed", "pending", "not_singled",
                                                                         "unscreened", "status"))
    counted = [("R0", "shipped")] + [(rid, "confirmation") for rid in confirmed]
    v = {rid: verdicts(stages[(rid, st)][3], stages[(rid, st)][1]) for rid, st in counted}
    for f in ("F1", "F2", "F3"):
        kinds = ("supports", "contradicts", "inconclusive") if f != "F2" else ("supports", "not supported")
        parts = [f"{k}: {names([rid for rid, _ in counted if v[rid][f][0] == k])}" for k in kinds]
        lines.append(f"- **{f}** (confirmed numbers) — " + "; ".join(parts) + f"; not confirmed yet: {names(pending)}; "
                     f"screening only (not singled out): {names(not_singled)}; screening not committed yet: "
                     f"{names(unscreened)}.")
    for rid, st in counted:
        K = stages[(rid, st)][1]
        lines.append(f"| {rid} | {st}, {K} trials | **{v[rid]['F1'][0]}**: {v[rid]['F1'][1]} | "
                     f"**{v[rid]['F2'][0]}**: {v[rid]['F2'][1]} | **{v[rid]['F3'][0]}**: {v[rid]['F3'][1]} |")
    if not_singled:
        lo = min(r["pairs"][0]["lo"] for rid in not_singled for r in stages[(rid, "screening")][3])
        hi = max(r["pairs"][0]["hi"] for rid in not_singled for r in stages[(rid, "screening")][3])
        wide = [rid for rid in not_singled
                if any(abs(r["pairs"][0]["lo"]) > 10 and r["pairs"][0]["lo"] < 0 or r["pairs"][0]["hi"] > 10
                       for r in stages[(rid, "screening")][3])]
        who = ("each of them" if wide == not_singled else
               f"{names(wide)} (not the others)" if wide else "none of them")
        lines.append(f"For the readings not singled out here ({names(not_singled)}), the screening's 95 % intervals "
                     f"for new − old reach from {lo:.1f} to {hi:.1f} points across the rows; in {who}, some row's "
                     "interval reaches past ±10 points, so a difference of the size the rule looks for is not "
                     "excluded there.")
    for rid in order[1:]:
        if rid in not_singled or rid in pending:
            _, K, _, rows, _ = stages[(rid, "screening")]
            w = verdicts(rows, K)
            lines.append(f"| {rid} | screening, {K} trials; {status[rid]} | {w['F1'][0]}: {w['F1'][1]} | "
                         f"{w['F2'][0]}: {w['F2'][1]} | {w['F3'][0]}: {w['F3'][1]} |")


def spec_curve(page, order, stages, fail, lines):
    """The specification curve: each reading's confirmation if committed, else its screening."""
    points = []
    for rid in order:
        for st in ("shipped", "confirmation", "screening"):
            if (rid, st) in stages:
                for r in stages[(rid, st)][3]:
                    x = r["pairs"][0]
                    points.append({"reading": rid, "stage": st, "filled": int(st != "screening"), "row": r["i"],
                                   "label": r["label"], "diff_pp": x["d"], "diff_lo_pp": x["lo"], "diff_hi_pp": x["hi"]})
                break
    points.sort(key=lambda q: (q["diff_pp"], order.index(q["reading"]), q["row"]))
    for k, q in enumerate(points):
        q["rank"] = k + 1
    compare_csv(page / "spec_curve.csv", points, fail)
    lines.append(f"[`spec_curve.csv`](spec_curve.csv). Points: {len(points)}; of them below zero (old ahead): "
                 f"{sum(q['diff_pp'] < 0 for q in points)}, at zero: {sum(q['diff_pp'] == 0 for q in points)}, above "
                 f"zero: {sum(q['diff_pp'] > 0 for q in points)}; intervals wholly below zero: "
                 f"{sum(q['diff_hi_pp'] < 0 for q in points)}, wholly above zero: {sum(q['diff_lo_pp'] > 0 for q in points)}.")


def reading_blocks(order, stages, g, lines):
    """The per-reading tables: each under its own heading (appended to lines), its lines in Table I's
    order; {heading: its table lines}."""
    confirmed, status = g["confirmed"], g["status"]
    blocks = {}
    for rid in order:
        for st in ("shipped", "screening", "confirmation"):
            if (rid, st) not in stages:
                continue
            _, K, seed, rows, (N, lam, sd) = stages[(rid, st)]
            if st == "shipped":
                what = f"shipped Table {'I' * TABLE}, counts as confirmed"
            elif st == "screening":
                what = status[rid]
            else:
                what = "used in the findings" if rid in confirmed else "not used in the findings"
            sd_text = "" if sd is None else "Σ_D = " + ", ".join(f"{v:g}" for v in sd) + ", "
            heading = f"### {rid}: {st}, {K} trials, seed {seed}, N = {N}, {sd_text}λ = {lam:g} — {what}"
            lines.append(heading)
            blocks[heading] = []
            for r in rows:
                cells = [r["label"]]
                for x in r["pairs"]:
                    cells += [f"{x['s1']}/{K} {wf(x['w1'])}", f"{x['s2']}/{K} {wf(x['w2'])}",
                              f"{x['d']:.1f} [{x['lo']:.1f}, {x['hi']:.1f}]", f"{x['b']}, {x['c']}, {x['p']:.3g}",
                              f"{x['e1']:.3g} / {x['e2']:.3g}"]
                blocks[heading].append("| " + " | ".join(cells) + " |")
    return blocks


def check_readme(page, lines, blocks, fail):
    """The README holds every derived line, and under each reading's heading exactly its table."""
    readme = page / "README.md"
    if not readme.exists():
        fail(f"{readme}: missing")
    else:
        text = readme.read_text(encoding="utf-8")
        have = text.split("\n")
        for line in lines:
            if not any(line == h or (not line.startswith("|") and line in h) for h in have):
                fail(f"{readme}: lacks the line {line!r}")
        # Each reading's table: exactly its recomputed lines, under its heading.
        for heading, want in blocks.items():
            if heading not in have:
                continue  # reported above
            block = []
            for h in have[have.index(heading) + 1:]:
                if h.startswith("#"):
                    break
                if h.startswith("| ") and not h.startswith("| row |"):
                    block.append(h)
            for k in range(max(len(block), len(want))):
                got_line = block[k] if k < len(block) else "(none)"
                want_line = want[k] if k < len(want) else "(none)"
                if got_line != want_line:
                    fail(f"{readme}: under {heading!r}, table line {k + 1} is {got_line!r}, recomputed {want_line!r}")
        headings = [h for h in have if h.startswith("### R")]
        if sorted(headings) != sorted(blocks):
            fail(f"{readme}: reading headings {headings} != recomputed {list(blocks)}")


def compare_csv(path, expected, fail):
    if not path.exists():
        fail(f"{path}: missing")
        return
    with open(path, encoding="utf-8", newline="") as f:
        got = list(csv.DictReader(f))
    if len(got) != len(expected):
        fail(f"{path}: {len(got)} lines, the records give {len(expected)} (a results folder added or removed "
             "without rerunning scripts/multiverse.py?)")
        return
    for k, (g, e) in enumerate(zip(got, expected)):
        if set(g) != set(e):
            fail(f"{path}: columns {sorted(g)} != {sorted(e)}")
            return
        for col, want in e.items():
            have = g[col]
            if isinstance(want, float):
                try:
                    h = float(have)
                except ValueError:
                    fail(f"{path} line {k + 2} {col}: {have!r} is not a number")
                    continue
                if abs(h - want) > TOL * max(1.0, abs(h), abs(want)):
                    fail(f"{path} line {k + 2} {col}: {have} != recomputed {want!r}")
            elif str(want) != have:
                fail(f"{path} line {k + 2} {col}: {have!r} != recomputed {want!r}")


# --- Planted faults ---------------------------------------------------------------------------
def planted(page, r0):
    """Copies the page and R0's records, plants one fault per copy, and requires each to fail
    (this checker, and scripts/multiverse.py --check where the fault is in its outputs)."""
    ok = True
    script = ROOT / "scripts" / "multiverse.py"

    def fresh(tmp):
        p, q = tmp / "multiverse", tmp / "table1"
        shutil.copytree(page, p)
        shutil.copytree(r0, q)
        return p, q

    def page_check(p, q):
        return subprocess.run([sys.executable, str(script), "--table", str(TABLE), "--check", "--page", str(p),
                               "--r0", str(q)], capture_output=True, text=True).returncode

    with tempfile.TemporaryDirectory() as d:
        tmp = pathlib.Path(d)
        # 0. The clean copy passes both.
        p, q = fresh(tmp / "clean")
        f, rc = run(p, q), page_check(p, q)
        print(f"clean copy: {len(f)} failure(s), multiverse.py --check exit {rc}")
        ok &= not f and rc == 0
        # 1. A count in results.csv.
        p, q = fresh(tmp / "count")
        rows = list(csv.reader(open(p / "results.csv", encoding="utf-8", newline="")))
        k = rows[0].index("successes")
        row = rows[1]
        row[k] = str(int(row[k]) - 1)
        write_csv(p / "results.csv", rows)
        f, rc = run(p, q), page_check(p, q)
        print(f"results.csv line 2's successes {int(row[k]) + 1} -> {row[k]}: {len(f)} failure(s) "
              f"(first: {f[0] if f else '-'}), multiverse.py --check exit {rc}")
        ok &= bool(f) and rc == 1
        # 2. One trial's success in trials.csv (a multiverse folder's if there is one, else R0's).
        p, q = fresh(tmp / "trial")
        folders = sorted(x.parent for x in p.glob("*/*/trials.csv" if TABLE == 1 else "*/trials.csv")) or [q]
        target = folders[0] / "trials.csv"
        rows = list(csv.reader(open(target, encoding="utf-8", newline="")))
        head = rows[0]
        r = next(r for r in rows[1:] if r[head.index("controller")] == "new" and r[head.index("trial")] == "0")
        s = head.index("success")
        r[s] = "0" if r[s] == "1" else "1"
        write_csv(target, rows)
        f = run(p, q)
        print(f"{target.relative_to(tmp / 'trial')}: new's trial 0 of row {r[0]} flipped: {len(f)} failure(s) "
              f"(first: {f[0] if f else '-'})")
        ok &= bool(f)
        # 3. A McNemar p in the README's first table.
        p, q = fresh(tmp / "readme")
        text = (p / "README.md").read_text(encoding="utf-8").split("\n")
        n = next(k for k, h in enumerate(text) if h.startswith("| row |")) + 2
        cells = text[n].split(" | ")
        b, c, pv = cells[4].split(", ")
        cells[4] = f"{b}, {c}, {'0.5' if pv != '0.5' else '0.25'}"
        text[n] = " | ".join(cells)
        (p / "README.md").write_text("\n".join(text), encoding="utf-8")
        f, rc = run(p, q), page_check(p, q)
        print(f"README.md: a p {pv} -> {cells[4].split(', ')[2]}: {len(f)} failure(s) (first: {f[0] if f else '-'}), "
              f"multiverse.py --check exit {rc}")
        ok &= bool(f) and rc == 1
    print("planted faults: " + ("each caught" if ok else "NOT ALL CAUGHT (or the clean copy failed)"))
    return 0 if ok else 1


def write_csv(path, rows):
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows(rows)
    path.write_text(out.getvalue(), encoding="utf-8")


def main(argv):
    global TABLE
    page = r0 = None
    plant = False
    args = list(argv)
    while args:
        if args[0] == "--planted":
            plant, args = True, args[1:]
        elif args[0] == "--table" and len(args) > 1 and args[1] in ("1", "2"):
            TABLE, args = int(args[1]), args[2:]
        elif args[0] in ("--page", "--r0") and len(args) > 1:
            if args[0] == "--page":
                page = pathlib.Path(args[1]).resolve()
            else:
                r0 = pathlib.Path(args[1]).resolve()
            args = args[2:]
        else:
            sys.exit(__doc__.split("\n\n")[1])
    page = page or ROOT / "docs" / "reproduction" / ("multiverse" if TABLE == 1 else "multiverse-table2")
    r0 = r0 or ROOT / "docs" / "reproduction" / f"table{TABLE}"
    if plant:
        return planted(page, r0)
    failures = run(page, r0)
    for f in failures:
        print("FAIL:", f)
    n = sum(1 for _ in page.glob("*/*/report.md" if TABLE == 1 else "*/report.md")) if page.exists() else 0
    print(f"check_multiverse: R0 and {n} multiverse folder(s), {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
