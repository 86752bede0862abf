"""The multiverse's records and rules, written again for check_multiverse.py (independent of
scripts/multiverse.py, which it must agree with): Newcombe's paired interval (checked against
published results), each results folder's trials.csv recounted trial by trial, the calibration's
chosen candidate, and the pre-registration's screening rule and F1-F3 verdicts
(docs/reproduction/preregistration.md §2). The Wilson, McNemar and quantile functions are
check_report.py's."""
import csv
import json
import math

import check_report  # (Wilson, McNemar, quantile)


# --- Newcombe (1998), method 10, written again from the paper's definitions ---------------------
def paired_interval(table):
    """table = (both, first only, second only, neither). 95 % interval for P(first) - P(second)."""
    both, only1, only2, neither = table
    n = sum(table)
    x1, x2 = both + only1, both + only2
    w1, w2 = check_report.wilson(x1, n), check_report.wilson(x2, n)
    r1, r2 = x1 / n, x2 / n
    margins = x1 * (n - x1) * x2 * (n - x2)
    cross = both * neither - only1 * only2
    if margins == 0:
        corr = 0.0
    elif cross > n / 2:
        corr = (cross - n / 2) / math.sqrt(margins)
    elif cross >= 0:
        corr = 0.0
    else:
        corr = cross / math.sqrt(margins)
    est = (only1 - only2) / n
    down1, up1 = r1 - w1[0], w1[1] - r1
    down2, up2 = r2 - w2[0], w2[1] - r2
    low = est - math.sqrt(max(0.0, down1 * down1 + up2 * up2 - 2 * corr * down1 * up2))
    high = est + math.sqrt(max(0.0, up1 * up1 + down2 * down2 - 2 * corr * up1 * down2))
    return est, low, high


# Published results (95 %), as the R package ratesci's tests quote them (tests/testthat/test3.R,
# its MOVER_newc method, which it names Newcombe's method 10): Newcombe (1998)'s example
# (a, b, c, d) = (20, 12, 2, 16), method 10: 0.0562 to 0.3292; Fagerland, Lydersen & Laake
# (2014, Statistics in Medicine 33:2850)'s airway example (1, 1, 7, 12), the Newcombe
# square-and-add interval: -0.507 to -0.026; Tang et al. (2010)'s example (8, 3, 1, 2): -0.1574
# to 0.4136. (Without the correction of φ, Newcombe's example gives 0.0618 to 0.3242, which the
# same tests quote as his method 8: the correction is what these numbers test.)
PUBLISHED = [((20, 12, 2, 16), 4, (0.0562, 0.3292)), ((1, 1, 7, 12), 3, (-0.507, -0.026)),
             ((8, 3, 1, 2), 4, (-0.1574, 0.4136))]


def check_newcombe(fail):
    for table, digits, (lo, hi) in PUBLISHED:
        _, L, U = paired_interval(table)
        if (round(L, digits), round(U, digits)) != (lo, hi):
            fail(f"Newcombe interval of {table}: ({L:.6f}, {U:.6f}), published ({lo}, {hi})")


# --- Records ----------------------------------------------------------------------------------
def read_trials_csv(folder, K):
    """{(row, controller): [(success, ESS in % of M, row label)] for trials 0..K-1}."""
    got = {}
    with open(folder / "trials.csv", encoding="utf-8", newline="") as f:
        for r in csv.DictReader(f):
            t = int(r["trial"])
            if t >= K:
                continue
            key = (int(r["row"]), r["controller"])
            got.setdefault(key, {})[t] = (r["success"] == "1", 100 * float(r["ess_median"]) / float(r["samples"]),
                                          r["label"])
    out = {}
    for key, by in got.items():
        if sorted(by) != list(range(K)):
            raise ValueError(f"{folder}/trials.csv: row {key[0]} {key[1]} lacks trials of 0..{K - 1}")
        out[key] = [by[t] for t in range(K)]
    return out


def chosen(folder, e):
    """(N, λ, Σ_D or None) of the calibration candidate the folder's run chose (summary.json's
    index, which check_report.py recomputes from calibration.jsonl; for R0,
    reproduce.committed_reports). Table II's candidates carry Σ_D and λ; N is the settings'."""
    k = json.load(open(folder / "summary.json", encoding="utf-8"))["chosen_candidate"]
    c = e["calibration"]["candidates"][k]
    sd = [float(v) for v in c["sigma_d"]] if "sigma_d" in c else None
    return (c["horizon"] if "horizon" in c else e["settings"]["horizon"]), float(c["lambda"]), sd


def recompute(folder, K, nrows):
    recs = read_trials_csv(folder, K)
    rows = []
    for i in range(nrows):
        label = recs[(i, "new")][0][2]
        pairs = []
        for first, second in (("new", "old"), ("new-sg", "old-sg")):
            u, v = recs[(i, first)], recs[(i, second)]
            s1, s2 = sum(x[0] for x in u), sum(x[0] for x in v)
            both = sum(x[0] and y[0] for x, y in zip(u, v))
            only1 = sum(x[0] and not y[0] for x, y in zip(u, v))
            only2 = sum(y[0] and not x[0] for x, y in zip(u, v))
            neither = K - both - only1 - only2
            _, lo, hi = paired_interval((both, only1, only2, neither))
            pairs.append({"first": first, "second": second, "s1": s1, "s2": s2, "w1": check_report.wilson(s1, K),
                          "w2": check_report.wilson(s2, K), "b": only1, "c": only2,
                          "p": check_report.mcnemar(only1, only2), "d": 100 * (only1 - only2) / K, "lo": 100 * lo, "hi": 100 * hi,
                          "e1": check_report.quantile([x[1] for x in u], 0.5),
                          "e2": check_report.quantile([x[1] for x in v], 0.5)})
        rows.append({"i": i, "label": label, "pairs": pairs})
    return rows


# --- The rules of §2, written again -------------------------------------------------------------
def screen(rows, K):
    """(goes on to confirmation, (largest gap in points, its row), (smallest p, its row))."""
    gaps = [(abs(r["pairs"][0]["s1"] - r["pairs"][0]["s2"]), r["i"]) for r in rows]
    gap = sorted(gaps, key=lambda g: (-g[0], g[1]))[0]
    ps = sorted((r["pairs"][0]["p"], r["i"]) for r in rows)[0]
    goes = any(100 * g / K >= 10 - 1e-12 for g, _ in gaps) or any(r["pairs"][0]["p"] < 0.1 for r in rows)
    return goes, (100 * gap[0] / K, gap[1]), ps


def wf(w):
    return f"[{w[0]:.2f}, {w[1]:.2f}]"


def verdicts(rows, K):
    x2, x3 = rows[2]["pairs"][0], rows[3]["pairs"][0]
    old_wins = [x for x in (x2, x3) if x["s2"] > x["s1"] and x["p"] < 0.05]
    new_wins = [x for x in (x2, x3) if x["s1"] > x["s2"] and x["p"] < 0.05]
    if old_wins:
        f1 = "contradicts"
    elif x2["s1"] >= x2["s2"] and x3["s1"] >= x3["s2"] and new_wins:
        f1 = "supports"
    else:
        f1 = "inconclusive"
    e1 = "; ".join(f"{rows[k]['label']}: new {x['s1']}/{K} vs old {x['s2']}/{K}, p = {x['p']:.3g}" for k, x in ((2, x2), (3, x3)))
    m = rows[0]["pairs"][0]
    f2 = "supports" if m["s1"] / K >= 0.95 - 1e-12 and m["s2"] / K >= 0.95 - 1e-12 else "not supported"
    e2 = f"{rows[0]['label']}: new {m['s1']}/{K}, old {m['s2']}/{K}"
    high, low = rows[5]["pairs"][0], rows[4]["pairs"][0]
    outcome = []
    for name, s, w in (("new", "s1", "w1"), ("old", "s2", "w2")):
        if high[s] < low[s] and high[w][1] < low[w][0]:
            outcome.append((name, "lower, apart", s, w))
        elif high[s] > low[s] and low[w][1] < high[w][0]:
            outcome.append((name, "higher, apart", s, w))
        else:
            outcome.append((name, "overlapping", s, w))
    kinds = {o[1] for o in outcome}
    f3 = "supports" if kinds == {"lower, apart"} else "contradicts" if kinds == {"higher, apart"} else "inconclusive"
    e3 = "; ".join(f"{name}: {high[s]}/{K} {wf(high[w])} vs {low[s]}/{K} {wf(low[w])}, {o}" for name, o, s, w in outcome)
    return {"F1": (f1, e1), "F2": (f2, e2), "F3": (f3, e3)}


def names(xs):
    return ", ".join(xs) if xs else "none"
