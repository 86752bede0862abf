"""Draw the paper's Figures 1-6 from the CSV data that `mppi-jump reproduce` saves.

Usage: /usr/bin/python3 scripts/figures.py OUT_DIR

Reads (OUT_DIR is the directory given to `mppi-jump reproduce`):
  table1/figure1_new.csv, table1/figure1_old.csv  Figure 1: one cart-pole episode per controller
                                                  (same trial, same disturbances): cart position,
                                                  pole angle from upright, Gaussian and Poisson noise.
  table1/summary.json (optional)                  key "figure1" -> the trial number in the title.
  table2/bands.csv                                Figures 2-5: quadrotor mean and band (mean ± 1.96 SD
                                                  across trials: their spread, not a confidence interval
                                                  of the mean) of new and old (Σ_J=20, 3000 samples:
                                                  Figs. 2-3; 6000: Figs. 4-5); the other controllers in
                                                  figures of their own, 2b-5b.
  table2/total_variance.csv                       Figure 6: total variance per controller, grouped by
                                                  (Σ_J, samples); also gives each row's Σ_J, ν, samples.
Writes OUT_DIR/figures/figureN.png (dpi 150) and figureN.svg for N = 1..6 (and 2b..5b when the data
hold controllers besides new and old), deterministically. Figure 1 refuses two CSV files whose
noise differs: new and old must face the same disturbances.
A missing input is an error; a row absent from the table2 data skips its figure with a warning.
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.hashsalt"] = "mppi-jump"
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLOURS = {"new": "tab:green", "old": "tab:blue"}
OTHER_COLOURS = ["tab:orange", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]
QUAD_POSITIONS = [("px", "x position", "x [m]"), ("py", "y position", "y [m]"),
                  ("pz", "z position", "z [m]"), ("roll", "roll angle", "angle [rad]")]
QUAD_VELOCITIES = [("vx", "x velocity", "v_x [m/s]"), ("vy", "y velocity", "v_y [m/s]"),
                   ("vz", "z velocity", "v_z [m/s]"), ("wx", "roll rate", "ω_x [rad/s]")]


def read_csv(path):
    """The rows of a CSV file with a header line, as dicts of strings; exits if the file is missing."""
    if not os.path.isfile(path):
        sys.exit(f"figures.py: missing input file {path}")
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def style(controller, order):
    """Colour and line style of a controller: new green, old blue (solid), others dashed."""
    if controller in COLOURS:
        return COLOURS[controller], "-"
    others = [c for c in order if c not in COLOURS]
    return OTHER_COLOURS[others.index(controller) % len(OTHER_COLOURS)], "--"


def save(fig, out_dir, n):
    path = os.path.join(out_dir, "figures", f"figure{n}")
    fig.savefig(path + ".png", dpi=150, metadata={"Software": None})
    fig.savefig(path + ".svg", metadata={"Date": None})
    plt.close(fig)
    print(f"wrote {path}.png and {path}.svg")


def jump_scale(out_dir, dt):
    """How a mark moves the state (x += H ε_J · this): the experiment's jump_scaling (errata E4)."""
    path = os.path.join(out_dir, "table1", "manifest.json")
    scaling = "algorithm1"
    if os.path.isfile(path):
        with open(path, encoding="utf-8") as f:
            scaling = json.load(f)["experiment"].get("settings", {}).get("jump_scaling", "algorithm1")
    return {"algorithm1": math.sqrt(dt), "sde": 1.0, "dt": dt}[scaling], scaling


def episode(path):
    """Time, cart position, the pole's angle from upright unwrapped (θ − π, continuous: ±2π is
    upright again after a full turn), and the world's noise of each step: ε and I·ε_J as drawn."""
    rows = read_csv(path)
    t = np.array([float(r["t"]) for r in rows])
    x = np.array([float(r["x"]) for r in rows])
    a = np.unwrap(np.array([float(r["theta"]) for r in rows])) - math.pi
    noisy = [r for r in rows if r["u0"] != ""]
    tn = np.array([float(r["t"]) for r in noisy])
    eps = np.array([float(r["eps0"]) for r in noisy])
    jump = np.array([float(r["jump"]) * float(r["mark0"]) for r in noisy])
    return t, x, a, tn, eps, jump


def label_panels(ax, panels):
    """Titles, y labels, grid and legend of a 2x2 figure; t [s] under the bottom row."""
    for a, (title, ylabel) in zip(ax.flat, panels):
        a.set_title(title)
        a.set_ylabel(ylabel)
        a.grid(alpha=0.3)
        a.legend(loc="best", fontsize="small")
    for a in ax[1]:
        a.set_xlabel("t [s]")


def figure1(out_dir):
    d = os.path.join(out_dir, "table1")
    runs = {c: episode(os.path.join(d, f"figure1_{c}.csv")) for c in ("new", "old")}
    (t, _, _, tn, eps, jump), (_, _, _, tn_o, eps_o, jump_o) = runs["new"], runs["old"]
    if not (np.array_equal(tn, tn_o) and np.array_equal(eps, eps_o) and np.array_equal(jump, jump_o)):
        sys.exit("figures.py: figure 1's new and old episodes do not face the same noise")
    trial = ""
    summary = os.path.join(d, "summary.json")
    if os.path.isfile(summary):
        with open(summary, encoding="utf-8") as f:
            pick = json.load(f).get("figure1")
        if pick:
            trial = f", trial {pick['trial']}"
    dt = float(t[1] - t[0])
    scale, scaling = jump_scale(out_dir, dt)
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    for c, (t, x, a, _, _, _) in runs.items():
        colour, _ = style(c, ["new", "old"])
        ax[0, 0].plot(t, x, color=colour, label=c)
        ax[0, 1].plot(t, a, color=colour, label=c)
    # One world: both controllers face these draws (checked above), drawn once.
    ax[1, 0].plot(tn, eps * math.sqrt(dt), color="black", linewidth=0.7, label="new and old alike")
    ax[1, 1].plot(tn, jump * scale, color="black", linewidth=0.9, label="new and old alike")
    for k in (-1, 0, 1):
        ax[0, 1].axhline(2 * math.pi * k, color="grey", linewidth=0.6, linestyle=":")
    jump_unit = {"algorithm1": "√Δt·I·ε$_J$", "sde": "I·ε$_J$", "dt": "Δt·I·ε$_J$"}[scaling]
    panels = [("cart position", "x [m]"), ("pole angle from upright, unwrapped (dotted: upright)", "θ − π [rad]"),
              ("Gaussian noise as it enters the state (x += B·√Δt·ε)", "√Δt·ε"),
              (f"Poisson noise as it enters the state (x += H·{jump_unit})", jump_unit)]
    label_panels(ax, panels)
    fig.suptitle(f"Figure 1: cart-pole{trial} — new and old MPPI under the same disturbances")
    fig.tight_layout()
    save(fig, out_dir, 1)


def table2_rows(tv):
    """Row number -> (sigma_j, nu, samples, label), from total_variance.csv."""
    rows = {}
    for r in tv:
        rows[r["row"]] = (float(r["sigma_j"]), float(r["nu"]), float(r["samples"]), r["label"])
    return rows


def pick_row(rows, sigma_j, samples, nu=0.2):
    """The row with this Σ_J and sample count (preferring ν=0.2 if several), or None."""
    hits = sorted((abs(v[1] - nu), int(k), k) for k, v in rows.items() if v[0] == sigma_j and v[2] == samples)
    return hits[0][2] if hits else None


def band_note(frozen):
    crashes = ("A crashed run is frozen at its first kept time below the floor (z < 0)" if frozen else
               "Crashed trials are included with their states after the crash")
    return ("Lines: the mean over trials; bands: mean ± 1.96 SD across trials (the spread of the trials, "
            f"not a confidence interval of the mean). {crashes}; aborted (non-finite) episodes are left "
            "out (the report counts them).")



HATCHES = {"old": "///", "old-sg": "\\\\\\"}


def band_figure(out_dir, n, bands, rows, sigma_j, samples, states, what, wanted, frozen, suffix=""):
    """Figure n (+ suffix) of the controllers in `wanted` present in the row's data; False if none is."""
    row = pick_row(rows, sigma_j, samples)
    if row is None:
        print(f"figures.py: warning: no Σ_J={sigma_j:g}, {samples:g}-sample row in table2; "
              f"skipping figure {n}{suffix}", file=sys.stderr)
        return False
    data = {}  # (controller, state) -> lists of t, mean, lower, upper
    order = []
    for r in bands:
        if r["row"] != row:
            continue
        if r["controller"] not in order:
            order.append(r["controller"])
        cols = data.setdefault((r["controller"], r["state"]), ([], [], [], []))
        for col, key in zip(cols, ("t", "mean", "lower", "upper")):
            col.append(float(r[key]))
    shown = [c for c in order if wanted(c)]
    if not shown:
        return False
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    for a, (state, title, ylabel) in zip(ax.flat, states):
        for c in shown:
            if (c, state) not in data:
                print(f"figures.py: warning: figure {n}{suffix}: no {state} for {c}", file=sys.stderr)
                continue
            t, mean, lower, upper = (np.array(v) for v in data[(c, state)])
            colour, ls = style(c, order)
            # Hatched or filled, each band with its own edge, so overlapping bands stay apart.
            hatch = HATCHES.get(c)
            a.fill_between(t, lower, upper, facecolor="none" if hatch else colour, alpha=1.0 if hatch else 0.22,
                           edgecolor=colour, hatch=hatch, linewidth=0.6, label=f"{c}: mean ± 1.96 SD")
            a.plot(t, mean, color=colour, linestyle=ls, label=f"{c}: mean")
    label_panels(ax, [(title, ylabel) for _, title, ylabel in states])
    _, nu, _, _ = rows[row]
    fig.suptitle(f"Figure {n}{suffix}: quadrotor {what}, {samples:g} samples, ν={nu:g}, Σ$_J$={sigma_j:g}"
                 f" — {', '.join(shown)}")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.text(0.5, 0.012, band_note(frozen), ha="center", va="bottom", fontsize="small", wrap=True)
    save(fig, out_dir, f"{n}{suffix}")
    return True


def figure6(out_dir, tv, rows):
    nus = {v[1] for v in rows.values()}
    groups = sorted({(v[0], v[1], v[2]) for v in rows.values()})
    order = []
    for r in tv:
        if r["controller"] not in order:
            order.append(r["controller"])
    value = {((float(r["sigma_j"]), float(r["nu"]), float(r["samples"])), r["controller"]):
             float(r["total_variance"]) for r in tv}
    # Written since issue 19 §4: crashed runs frozen at the crash, and the total as they ran beside.
    frozen = bool(tv) and "total_variance_with_post_crash" in tv[0]
    after = {((float(r["sigma_j"]), float(r["nu"]), float(r["samples"])), r["controller"]):
             float(r["total_variance_with_post_crash"]) for r in tv} if frozen else {}
    fig, ax = plt.subplots(figsize=(9, 5))
    width = 0.8 / max(len(order), 1)
    x = np.arange(len(groups))
    for i, c in enumerate(order):
        colour, ls = style(c, order)
        heights = [value.get((g, c), np.nan) for g in groups]
        at = x + (i - (len(order) - 1) / 2) * width
        if frozen:  # the total with the post-crash states: an outline behind the frozen one
            ax.bar(at, [after.get((g, c), np.nan) for g in groups], width, facecolor="none", edgecolor=colour,
                   hatch="..", linewidth=0.8, label=f"{c}, with post-crash states")
        ax.bar(at, heights, width, color=colour, label=c + (", crashed runs frozen" if frozen else ""),
               edgecolor="black" if ls == "--" else colour, linestyle=ls, linewidth=0.8)
    labels = [(f"ν={nu:g}, " if len(nus) > 1 else "") + f"Σ$_J$={s:g}, {m:g}" for s, nu, m in groups]
    ax.set_xticks(x)
    ax.set_xticklabels(labels)
    ax.set_xlabel("setting (Σ$_J$, samples)")
    ax.set_ylabel("Σ over states and kept times of the variance over trials")
    positive = [v for v in list(value.values()) + list(after.values()) if v > 0]
    if positive and max(positive) / min(positive) > 100:
        ax.set_yscale("log")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(loc="best")
    ax.set_title("Figure 6: quadrotor — total variance of the state over trials")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    crashes = ("crashed runs frozen at the first kept time below the floor (z < 0); dotted outlines: the same "
               "with the states after the crash" if frozen else "crashed trials included with their states after "
               "the crash")
    fig.text(0.5, 0.01, "Summed over the 13 states (mixed units: m², (m/s)², quaternion², (rad/s)²) and the "
             f"time points kept (every stride-th step); {crashes}; aborted episodes left out.", ha="center",
             va="bottom", fontsize="small", wrap=True)
    save(fig, out_dir, 6)


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: figures.py OUT_DIR")
    out_dir = argv[1]
    table2 = os.path.join(out_dir, "table2")
    # Read every input before drawing anything, so a missing file fails fast.
    for name in ("figure1_new.csv", "figure1_old.csv"):
        if not os.path.isfile(os.path.join(out_dir, "table1", name)):
            sys.exit(f"figures.py: missing input file {os.path.join(out_dir, 'table1', name)}")
    bands = read_csv(os.path.join(table2, "bands.csv"))
    tv = read_csv(os.path.join(table2, "total_variance.csv"))
    rows = table2_rows(tv)
    # The writer since issue 19 §4 freezes crashed runs (bands and Fig. 6) and says so in this column.
    frozen = bool(tv) and "total_variance_with_post_crash" in tv[0]
    os.makedirs(os.path.join(out_dir, "figures"), exist_ok=True)
    figure1(out_dir)
    # The paper's 3000 and 6000 samples: the smallest and the largest M kept at Σ_J = 20
    # (the tests' tiny experiments use other sample counts).
    ms = sorted({float(r["samples"]) for r in tv if float(r["sigma_j"]) == 20.0})
    small, large = (ms[0], ms[-1]) if ms else (3000.0, 6000.0)
    # Figures 2-5 as the paper draws them (new and old), and the other controllers in 2b-5b.
    for n, m, states, what in ((2, small, QUAD_POSITIONS, "position"), (3, small, QUAD_VELOCITIES, "velocity"),
                               (4, large, QUAD_POSITIONS, "position"), (5, large, QUAD_VELOCITIES, "velocity")):
        band_figure(out_dir, n, bands, rows, 20.0, m, states, what, lambda c: c in COLOURS, frozen)
        band_figure(out_dir, n, bands, rows, 20.0, m, states, what, lambda c: c not in COLOURS, frozen, "b")
    figure6(out_dir, tv, rows)


if __name__ == "__main__":
    main(sys.argv)
