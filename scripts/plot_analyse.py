#!/usr/bin/env python3
"""Plots of `gravel analyse SNAPSHOT --plot DIR` from DIR/analyse_plot.json.

usage: plot_analyse.py DIR   (writes DIR/analyse_sfd.png and DIR/analyse_escapers.png)

analyse_sfd.png: the cumulative size-frequency distribution of the aggregates, N(>= D) against their
equivalent diameter D (log-log). analyse_escapers.png: the escaping aggregates' speeds at infinity
relative to the largest remnant, as a mass-weighted histogram (share of the total mass per bin).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def save(fig, path):
    """Written under a temporary name, then renamed: a failing run leaves no half-written PNG."""
    temp = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".tmp")
    fig.savefig(temp, dpi=130, format="png")
    plt.close(fig)
    os.replace(temp, path)
    print(f"plot: {path}")


def main(folder):
    with open(os.path.join(folder, "analyse_plot.json")) as f:
        data = json.load(f)
    source = os.path.basename(data["source"])

    sizes = np.sort(np.asarray(data["sizes_m"], dtype=float))[::-1]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.step(sizes, np.arange(1, sizes.size + 1), where="post")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("equivalent diameter D [m]")
    ax.set_ylabel("N(>= D)")
    ax.set_title(f"{source}: cumulative size-frequency distribution")
    ax.grid(True, which="both", alpha=0.3)
    save(fig, os.path.join(folder, "analyse_sfd.png"))

    speeds = np.asarray(data["escaping_speeds_m_s"], dtype=float)
    masses = np.asarray(data["escaping_masses_kg"], dtype=float)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    if speeds.size:
        ax.hist(speeds, bins=min(40, max(5, speeds.size)), weights=masses / data["total_mass_kg"])
        ax.set_ylabel("share of the total mass")
    else:
        ax.text(0.5, 0.5, "no escaping mass", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("speed at infinity relative to the largest remnant [m/s]")
    ax.set_title(f"{source}: escaping mass, {masses.sum() / data['total_mass_kg']:.4g} of the total")
    save(fig, os.path.join(folder, "analyse_escapers.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
