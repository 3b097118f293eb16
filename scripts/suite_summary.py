#!/usr/bin/env python3
"""The summary of a gravel suite: summary.csv and two plots, from the finished runs' analysis.json.

usage: suite_summary.py SUITE_DIR      (run by gravel suite SUITE.toml --summary)

Reads SUITE_DIR/runs.csv (name, folder, one column per axis, written by gravel suite) and, for each run with
a `done` marker, <folder>/analysis.json (gravel analyse --json) and <folder>/impact.json if the run has one
(impact scenes). Writes:
  summary.csv        one row per finished run: name, the axis values, largest_fraction (M_lr/M_tot),
                     spin_period_s, b_over_a, c_over_a, n_satellites, second_fraction, escaping_fraction,
                     Q_R_J_kg (empty where a run has no such key)
  summary_qstar.png  M_lr/M_tot against Q_R (log x) with the universal law of Leinhardt & Stewart (2012),
                     M_lr/M_tot = 1 - Q_R / (2 Q*_RD), Q*_RD fitted by least squares through the origin of
                     (1 - f) = Q_R / (2 Q*_RD) over the runs with 0.1 < f < 0.9 (all runs if none are)
  summary_sfd.png    every run's cumulative size-frequency distribution N(>D) against D, log-log
Prints "wrote: PATH" for each file and "Q*_RD = ... J/kg" for the fit.
"""
import csv
import json
import math
import os
import sys

COLUMNS = ["largest_fraction", "spin_period_s", "b_over_a", "c_over_a", "n_satellites", "second_fraction",
           "escaping_fraction"]


def read_json(path):
    """The object in `path`, or {} if there is none (or it is not an object)."""
    try:
        with open(path) as f:
            value = json.load(f)
        return value if isinstance(value, dict) else {}
    except (OSError, ValueError):
        return {}


def number(value):
    """A finite float, or None (missing keys, null, strings, lists)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def cell(value):
    return "" if value is None else repr(value) if isinstance(value, float) else str(value)


def specific_energy(impact):
    """Q_R [J/kg]: specific_energy_J_kg, else 1/2 mu v^2 / M_tot from the masses and the speed."""
    q = number(impact.get("specific_energy_J_kg"))
    if q is not None:
        return q
    mt, mi, v = (number(impact.get(k)) for k in ("target_mass_kg", "impactor_mass_kg", "speed_m_s"))
    if None in (mt, mi, v) or mt + mi <= 0:
        return None
    mu = number(impact.get("reduced_mass_kg")) or mt * mi / (mt + mi)
    return 0.5 * mu * v * v / (mt + mi)


def fit_qstar(points):
    """Q*_RD of (1 - f) = Q / (2 Q*) by least squares through the origin: slope s = sum(Q (1-f)) / sum(Q^2),
    Q* = 1 / (2 s). Over 0.1 < f < 0.9 if any point is there, else all. None if it cannot be fitted."""
    inside = [(q, f) for q, f in points if 0.1 < f < 0.9]
    used = inside or points
    sxx = sum(q * q for q, _ in used)
    sxy = sum(q * (1.0 - f) for q, f in used)
    if sxx <= 0 or sxy <= 0:
        return None, used
    return 1.0 / (2.0 * sxy / sxx), used


def write_atomically(path, write):
    temp = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".tmp")
    write(temp)
    os.replace(temp, path)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    top = sys.argv[1]
    with open(os.path.join(top, "runs.csv"), newline="") as f:
        rows = list(csv.reader(f))
    header, runs = rows[0], rows[1:]
    axes = header[2:]
    finished = []
    for run in runs:
        name, folder = run[0], run[1]
        if not os.path.exists(os.path.join(folder, "done")):
            continue
        analysis = read_json(os.path.join(folder, "analysis.json"))
        impact = read_json(os.path.join(folder, "impact.json"))
        finished.append((name, run[2:], analysis, specific_energy(impact) if impact else None))

    out = os.path.join(top, "summary.csv")

    def write_csv(path):
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["name"] + axes + COLUMNS + ["Q_R_J_kg"])
            for name, values, analysis, q in finished:
                picked = (analysis.get(k) for k in COLUMNS)
                w.writerow([name] + values + ["" if isinstance(v, (list, dict)) else cell(v) for v in picked]
                           + [cell(q)])

    write_atomically(out, write_csv)
    print(f"wrote: {out} ({len(finished)} of {len(runs)} runs finished)")
    if not finished:
        print("no finished run: no plots")
        return

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points = [(q, number(a.get("largest_fraction"))) for _, _, a, q in finished]
    points = [(q, f) for q, f in points if q is not None and q > 0 and f is not None]
    if points:
        qstar, used = fit_qstar(points)
        fig, ax = plt.subplots(figsize=(6, 4.5))
        ax.scatter([q for q, _ in points], [f for _, f in points], color="k", zorder=3, label="runs")
        if qstar is not None:
            lo, hi = min(q for q, _ in points), max(q for q, _ in points)
            qs = [lo / 2 * (4 * hi / lo) ** (k / 200) for k in range(201)]
            ax.plot(qs, [max(0.0, 1 - q / (2 * qstar)) for q in qs], color="C0",
                    label=f"1 - Q/(2 Q*), Q*_RD = {qstar:.4g} J/kg")
            print(f"Q*_RD = {qstar:.6g} J/kg (least squares over {len(used)} runs)")
        else:
            print("Q*_RD: not fitted (no run lost mass)")
        ax.set_xscale("log")
        ax.set_xlabel("Q_R (J/kg)")
        ax.set_ylabel("M_lr / M_tot")
        ax.set_ylim(0, 1.05)
        ax.legend()
        ax.set_title("largest remnant against specific impact energy")
        fig.tight_layout()
        png = os.path.join(top, "summary_qstar.png")
        write_atomically(png, lambda p: fig.savefig(p, dpi=120, format="png"))
        plt.close(fig)
        print(f"wrote: {png}")
    else:
        print("no Q_R (no run has an impact.json): the Q* plot is skipped")

    fig, ax = plt.subplots(figsize=(6, 4.5))
    drawn = 0
    for name, _, analysis, _ in finished:
        sizes = sorted((d for d in (number(x) for x in analysis.get("sizes_m") or []) if d and d > 0),
                       reverse=True)
        if sizes:
            ax.plot(sizes, range(1, len(sizes) + 1), marker=".", markersize=3, label=name)
            drawn += 1
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("D (m), equivalent diameter")
    ax.set_ylabel("N(>D)")
    ax.set_title("cumulative size-frequency distributions")
    if 0 < drawn <= 12:
        ax.legend(fontsize=7)
    fig.tight_layout()
    png = os.path.join(top, "summary_sfd.png")
    write_atomically(png, lambda p: fig.savefig(p, dpi=120, format="png"))
    plt.close(fig)
    print(f"wrote: {png}")


if __name__ == "__main__":
    main()
