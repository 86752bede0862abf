"""Draw the paper's Figures 1-6 from the CSV data that `mppi-jump reproduce` saves.

Usage: /usr/bin/python3 scripts/figures.py OUT_DIR

Reads (OUT_DIR is the directory given to `mppi-jump reproduce`):
  table1/figure1_new.csv, table1/figure1_old.csv  Figure 1: one cart-pole episode per controller
                                                  (same trial, same disturbances): cart position,
                                                  pole angle from upright, Gaussian and Poisson noise.
  table1/summary.json (optional)                  key "figure1" -> the trial number in the title.
  table2/bands.csv                                Figures 2-5: quadrotor mean and 95 % band over trials
                                                  (Σ_J=20, 3000 samples: Figs. 2-3; 6000: Figs. 4-5).
  table2/total_variance.csv                       Figure 6: total variance per controller, grouped by
                                                  (Σ_J, samples); also gives each row's Σ_J, ν, samples.
Writes OUT_DIR/figures/figureN.png (dpi 150) and figureN.svg for N = 1..6, deterministically.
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


def episode(path):
    """Time, states and noise of one episode; the last row (final state only) has no noise."""
    rows = read_csv(path)
    t = np.array([float(r["t"]) for r in rows])
    x = np.array([float(r["x"]) for r in rows])
    a = np.array([float(r["theta"]) for r in rows]) - math.pi
    a = np.arctan2(np.sin(a), np.cos(a))
    a[a <= -math.pi] = math.pi  # wrap to (-pi, pi]
    a[1:][np.abs(np.diff(a)) > math.pi] = np.nan  # break the line where it wraps around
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
    trial = ""
    summary = os.path.join(d, "summary.json")
    if os.path.isfile(summary):
        with open(summary, encoding="utf-8") as f:
            pick = json.load(f).get("figure1")
        if pick:
            trial = f", trial {pick['trial']}"
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for c, (t, x, a, tn, eps, jump) in runs.items():
        colour, _ = style(c, ["new", "old"])
        noise = dict(color=colour, linestyle="-" if c == "new" else "--",
                     linewidth=1.0 if c == "new" else 0.7, label=c)
        ax[0, 0].plot(t, x, color=colour, label=c)
        ax[0, 1].plot(t, a, color=colour, label=c)
        ax[1, 0].plot(tn, eps, **noise)
        ax[1, 1].plot(tn, jump, **noise)
    panels = [("cart position", "x [m]"), ("pole angle from upright", "angle [rad]"),
              ("Gaussian noise", "ε"), ("Poisson noise", "jump size")]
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


def band_figure(out_dir, n, bands, rows, sigma_j, samples, states, what):
    row = pick_row(rows, sigma_j, samples)
    if row is None:
        print(f"figures.py: warning: no Σ_J={sigma_j:g}, {samples:g}-sample row in table2; "
              f"skipping figure {n}", file=sys.stderr)
        return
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
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for a, (state, title, ylabel) in zip(ax.flat, states):
        for c in order:
            if (c, state) not in data:
                print(f"figures.py: warning: figure {n}: no {state} for {c}", file=sys.stderr)
                continue
            t, mean, lower, upper = (np.array(v) for v in data[(c, state)])
            colour, ls = style(c, order)
            a.fill_between(t, lower, upper, color=colour, alpha=0.25, linewidth=0)
            a.plot(t, mean, color=colour, linestyle=ls, label=c)
    label_panels(ax, [(title, ylabel) for _, title, ylabel in states])
    _, nu, _, _ = rows[row]
    fig.suptitle(f"Figure {n}: quadrotor {what}, {samples:g} samples, ν={nu:g}, Σ$_J$={sigma_j:g}"
                 " — mean and 95 % band over trials")
    fig.tight_layout()
    save(fig, out_dir, n)


def figure6(out_dir, tv, rows):
    nus = {v[1] for v in rows.values()}
    groups = sorted({(v[0], v[1], v[2]) for v in rows.values()})
    order = []
    for r in tv:
        if r["controller"] not in order:
            order.append(r["controller"])
    value = {((float(r["sigma_j"]), float(r["nu"]), float(r["samples"])), r["controller"]):
             float(r["total_variance"]) for r in tv}
    fig, ax = plt.subplots(figsize=(9, 5))
    width = 0.8 / max(len(order), 1)
    x = np.arange(len(groups))
    for i, c in enumerate(order):
        colour, ls = style(c, order)
        heights = [value.get((g, c), np.nan) for g in groups]
        ax.bar(x + (i - (len(order) - 1) / 2) * width, heights, width, color=colour, label=c,
               edgecolor="black" if ls == "--" else colour, linestyle=ls, linewidth=0.8)
    labels = [(f"ν={nu:g}, " if len(nus) > 1 else "") + f"Σ$_J$={s:g}, {m:g}" for s, nu, m in groups]
    ax.set_xticks(x)
    ax.set_xticklabels(labels)
    ax.set_xlabel("setting (Σ$_J$, samples)")
    ax.set_ylabel("total variance")
    positive = [v for v in value.values() if v > 0]
    if positive and max(positive) / min(positive) > 100:
        ax.set_yscale("log")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(loc="best")
    ax.set_title("Figure 6: quadrotor — total variance of the state over trials")
    fig.tight_layout()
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
    os.makedirs(os.path.join(out_dir, "figures"), exist_ok=True)
    figure1(out_dir)
    # The paper's 3000 and 6000 samples: the smallest and the largest M kept at Σ_J = 20
    # (the tests' tiny experiments use other sample counts).
    ms = sorted({float(r["samples"]) for r in tv if float(r["sigma_j"]) == 20.0})
    small, large = (ms[0], ms[-1]) if ms else (3000.0, 6000.0)
    band_figure(out_dir, 2, bands, rows, 20.0, small, QUAD_POSITIONS, "position")
    band_figure(out_dir, 3, bands, rows, 20.0, small, QUAD_VELOCITIES, "velocity")
    band_figure(out_dir, 4, bands, rows, 20.0, large, QUAD_POSITIONS, "position")
    band_figure(out_dir, 5, bands, rows, 20.0, large, QUAD_VELOCITIES, "velocity")
    figure6(out_dir, tv, rows)


if __name__ == "__main__":
    main(sys.argv)
