#!/usr/bin/env python3
"""check_report.py's check of Fig. 6 from bands.csv, tested against planted faults.

Usage: check_report_planted.py RESULTS_DIR
       (RESULTS_DIR: one experiment folder with bands.csv and total_variance.csv, e.g.
       docs/reproduction/table2; it is copied, never changed)

Without the trajectories (a clean checkout), check_report.py recomputes Fig. 6's totals from
the committed bands. This copies the folder, plants one fault per copy and requires
check_report.check_experiment to report a Fig. 6 failure for each, and none for the clean copy.
Exit 0 when every fault is caught.
"""
import csv
import json
import os
import shutil
import sys
import tempfile

import check_report



def planted(results):
    """Fig. 6's check from bands.csv, tested against faults planted in copies of `results` (an
    experiment folder with bands.csv and total_variance.csv): the clean copy must pass, and each
    of a widened band, an edited total in total_variance.csv, an edited total in summary.json and
    a row's bands dropped must fail with a Fig. 6 message."""
    check_report.WITHOUT_TRAJECTORIES = True
    name = os.path.basename(os.path.normpath(results))

    def read_csv(path):
        with open(path, encoding="utf-8", newline="") as f:
            return list(csv.reader(f))

    def write_csv(path, rows):
        with open(path, "w", encoding="utf-8", newline="") as f:
            csv.writer(f, lineterminator="\n").writerows(rows)

    def run(tmp, plant):
        d = os.path.join(tmp, name)
        shutil.copytree(results, d, ignore=shutil.ignore_patterns("trajectories"))
        what = plant(d)
        check_report.failures.clear()
        check_report.check_experiment(d)
        fig6 = [f for f in check_report.failures if "bands.csv" in f or "total variance" in f or "total_variance" in f]
        print(f"{what}: {len(check_report.failures)} failure(s), {len(fig6)} about Fig. 6 (first: {fig6[0] if fig6 else '-'})")
        return check_report.failures[:], fig6

    def widen(d):
        path = os.path.join(d, "bands.csv")
        rows = read_csv(path)
        head = rows[0]
        s, lo, up = head.index("state"), head.index("lower"), head.index("upper")
        # A line of a kept row and a summed state (not the derived roll): the middle one of those
        # whose band is at least 1 wide, so that 10 % more moves its row's total well past 1e-6.
        kept = {str(i) for i, e in enumerate(experiment_rows(d)) if e.get("trajectories")}
        candidates = [r for r in rows[1:] if r[0] in kept and r[s] != "roll" and float(r[up]) - float(r[lo]) >= 1]
        r = candidates[len(candidates) // 2]
        width = float(r[up]) - float(r[lo])
        r[up] = repr(float(r[up]) + 0.1 * width)
        write_csv(path, rows)
        return f"band row {r[0]} {r[head.index('controller')]} {r[s]} t={r[head.index('t')]} widened by 10 %"

    def edit_listed(d):
        path = os.path.join(d, "total_variance.csv")
        rows = read_csv(path)
        k = rows[0].index("total_variance")
        rows[1][k] = repr(float(rows[1][k]) * 1.0001)
        write_csv(path, rows)
        return "total_variance.csv line 2's total × 1.0001"

    def edit_summary(d):
        path = os.path.join(d, "summary.json")
        with open(path, encoding="utf-8") as f:
            summary = json.load(f)
        row = next(r for r, e in zip(summary["rows"], experiment_rows(d)) if e.get("trajectories"))
        c = next(iter(row["controllers"].values()))
        c["total_variance"] *= 1.0001
        with open(path, "w", encoding="utf-8") as f:
            json.dump(summary, f, indent=2)
        return "summary.json's first kept row's first total × 1.0001"

    def drop_row(d):
        path = os.path.join(d, "bands.csv")
        rows = read_csv(path)
        head = rows[0]
        first = (rows[1][head.index("row")], rows[1][head.index("controller")])
        rows = [rows[0]] + [r for r in rows[1:] if (r[head.index("row")], r[head.index("controller")]) != first]
        write_csv(path, rows)
        return f"bands.csv without row {first[0]} {first[1]}"

    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        clean, _ = run(os.path.join(tmp, "clean"), lambda d: "clean copy")
        ok &= not clean
        for i, plant in enumerate((widen, edit_listed, edit_summary, drop_row)):
            _, fig6 = run(os.path.join(tmp, str(i)), plant)
            ok &= bool(fig6)
    check_report.failures.clear()
    print("planted faults: " + ("each caught" if ok else "NOT ALL CAUGHT (or the clean copy failed)"))
    return 0 if ok else 1


def experiment_rows(d):
    with open(os.path.join(d, "manifest.json"), encoding="utf-8") as f:
        return json.load(f)["experiment"]["rows"]



if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__.split("\n\n")[1])
    sys.exit(planted(sys.argv[1]))
