"""`bench` (cross-check 6): every number it prints, recomputed from what it saved.

Runs `bench --quick --json` and `bench --quick` (two runs: timings differ, so the text is
checked for its structure and for the derived columns of its own rows), and checks:
- ns per sample-step = seconds per iteration * 1e9 / (samples * horizon), for every row;
- speed-up = the reference's seconds / this row's seconds, where the reference row of the same
  problem is in the file (the paper's two problems), and absent elsewhere;
- the rows are the ones promised: per problem the reference (1 thread), optimized with 1 thread
  and with all threads (when there is more than one); then the sweep of M on the cart pole;
- the machine and provenance describe this build (`--version`'s version and commit);
- the printed table: one line per row, whose ms and ns columns are its own seconds * 1e3 and
  seconds * 1e9 / (M N) to the printed precision, and whose speed-up is reference / row.
Timings themselves cannot be checked; only that they are positive and finite.
Usage: check_bench.py PROGRAM
"""
import json
import math
import re
import subprocess
import sys


def close(a, b, rel=1e-12):
    return abs(a - b) <= rel * max(abs(a), abs(b))


def main():
    program = sys.argv[1]
    failures = []

    def check(ok, what):
        if not ok:
            failures.append(what)

    out = subprocess.run([program, "bench", "--quick", "--json", "--repetitions", "1"],
                         capture_output=True, text=True, check=True).stdout
    report = json.loads(out)
    rows = report["results"]
    threads = report["machine"]["threads"]
    problems = [("cartpole", 100, 20), ("quadrotor", 60, 15)]
    expected = []
    for system, m, n in problems:
        expected.append((system, m, n, "reference", 1))
        expected.append((system, m, n, "optimized", 1))
        if threads > 1:
            expected.append((system, m, n, "optimized", threads))
    expected += [("cartpole", m, 20, "optimized", threads) for m in (64, 256)]
    got = [(r["system"], r["samples"], r["horizon"], r["implementation"], r["threads"]) for r in rows]
    check(got == expected, f"rows {got} != expected {expected}")

    reference = {}
    for r in rows:
        s = r["seconds_per_iteration"]
        check(s > 0 and math.isfinite(s), f"non-positive time in {r}")
        check(close(r["ns_per_sample_step"], s * 1e9 / (r["samples"] * r["horizon"])),
              f"ns_per_sample_step of {r} is not seconds*1e9/(M*N)")
        key = (r["system"], r["samples"], r["horizon"])
        if r["implementation"] == "reference":
            reference[key] = s
            check("speedup_over_reference" not in r, f"reference row with a speed-up: {r}")
        elif key in reference:
            check(close(r["speedup_over_reference"], reference[key] / s), f"speed-up of {r} != reference/row")
        else:
            check("speedup_over_reference" not in r, f"speed-up without a reference row: {r}")

    version = subprocess.run([program, "--version"], capture_output=True, text=True, check=True).stdout
    p = report["provenance"]
    check(version.startswith(f"mppi-jump {p['version']} (commit {p['commit']})"), "provenance != --version")
    check(report["machine"]["instruction_set"] == p["instruction_set"], "machine and provenance disagree on the ISA")

    # The printed table of a second run: each line's derived columns from its own columns.
    text = subprocess.run([program, "bench", "--quick", "--repetitions", "1"],
                          capture_output=True, text=True, check=True).stdout
    line = re.compile(r"^\s+(cartpole|quadrotor)\s+(\d+)\s+(\d+)\s+(reference|optimized)\s+(\d+)\s+"
                      r"([0-9.]+)\s+([0-9.]+)\s*([0-9.]+x)?\s*$")
    printed = [line.match(l) for l in text.splitlines()]
    printed = [m for m in printed if m]
    check(len(printed) == len(expected), f"{len(printed)} table lines, expected {len(expected)}:\n{text}")
    ref_ms = {}
    for m in printed:
        system, M, N, impl, t, ms, ns, speedup = m.groups()
        M, N, ms, ns = int(M), int(N), float(ms), float(ns)
        # ms is printed with 3 decimals, ns with 2: ns ≈ ms * 1e6 / (M N) within the rounding.
        check(abs(ns - ms * 1e6 / (M * N)) <= 0.0005 * 1e6 / (M * N) + 0.005 + 1e-9,
              f"printed ns {ns} inconsistent with printed ms {ms} for {m.group(0)}")
        if impl == "reference":
            ref_ms[(system, M, N)] = ms
        elif speedup and (system, M, N) in ref_ms and ms > 0.01:
            s = float(speedup[:-1])
            bound = ref_ms[(system, M, N)] / ms
            # both ms rounded to 0.0005: the ratio's rounding interval, then the printed 0.05
            lo = (ref_ms[(system, M, N)] - 0.0005) / (ms + 0.0005)
            hi = (ref_ms[(system, M, N)] + 0.0005) / max(ms - 0.0005, 1e-9)
            check(lo - 0.05 <= s <= hi + 0.05, f"printed speed-up {s} not reference/row {bound:.2f}")

    for f in failures:
        print("FAIL", f)
    print("bench: %d rows checked, %d failures" % (len(rows), len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
