#!/usr/bin/env python3
"""The mass of the largest body against time, from a hard-sphere run's merges.csv.

    scripts/plot_merges.py OUT_DIR [PNG]

Reads the earliest snapshot's masses and OUT_DIR/merges.csv (one row per merge: the surviving id takes
the absorbed id's mass; rows of steps up to that snapshot's are already in it), follows every body's
mass through the merges, and plots the largest one's fraction of the total mass against time. Prints the
final fraction. Only Debian's python3 packages (h5py, matplotlib).
"""

import csv
import glob
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    out = sys.argv[1]
    png = sys.argv[2] if len(sys.argv) > 2 else os.path.join(out, "largest_mass.png")
    snapshots = sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))
    if not snapshots:
        sys.exit(f"plot_merges: no snapshot in {out}")
    with h5py.File(snapshots[0]) as f:
        mass = dict(zip((int(i) for i in f["id"][:]), (float(m) for m in f["mass"][:])))
        first_step, first_time = int(f.attrs["step"]), float(f.attrs["time"])
    total = sum(mass.values())
    times, largest = [first_time], [max(mass.values()) / total]
    biggest = largest[0] * total
    with open(os.path.join(out, "merges.csv")) as f:
        for row in csv.DictReader(f):
            if int(row["step"]) <= first_step:
                continue
            survivor, absorbed = int(row["id"]), int(row["absorbed_id"])
            mass[survivor] += mass.pop(absorbed)
            biggest = max(biggest, mass[survivor])
            times.append(float(row["time_s"]))
            largest.append(biggest / total)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.step([t / 3600 for t in times], largest, where="post")
    ax.set_xlabel("time [h]")
    ax.set_ylabel("largest body / total mass")
    ax.set_title(f"{len(times) - 1} merges")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(f"largest body: {largest[-1]:.4f} of the mass after {len(times) - 1} merges; plot: {png}")


if __name__ == "__main__":
    main()
