#!/usr/bin/env python3
"""Plots of a gravel run from its snapshots: Lagrangian radii, energy budget, particle views, and the
largest remnant over time.

The remnant is the largest clump of touching spheres while it holds 10 % of the mass (a rubble pile, the
core of a handoff), else the whole system; its centre and velocity are the frame of the radii and views.

Particles retired by run.escape_radius are in OUTPUT_DIR/escapers.h5 (with their escape_step): every
fraction here is of the whole mass, theirs included (they count as escaped, at infinity).

usage: plot_run.py OUTPUT_DIR        (writes OUTPUT_DIR/plots/*.png)
Reads only the HDF5 files (h5py), so it also shows how to use them from Python.
"""
import glob
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm, Normalize  # noqa: E402
from scipy.sparse import coo_matrix  # noqa: E402
from scipy.sparse.csgraph import connected_components  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

# Spheres closer than (1 + TOUCH) (R_i + R_j) count as touching: a settled pile keeps its contacts within it.
TOUCH = 0.01


def load(path):
    with h5py.File(path, "r") as f:
        snap = {name: f[name][()] for name in ("id", "mass", "radius", "position", "velocity", "potential")
                if name in f}
        snap.update({key: f.attrs[key] for key in f.attrs if np.isscalar(f.attrs[key])})
    return snap


def retired_mass(out):
    """A function of the step: the mass retired to escapers.h5 by then (0 without the file)."""
    path = os.path.join(out, "escapers.h5")
    if not os.path.exists(path):
        return lambda step: 0.0
    with h5py.File(path, "r") as f:
        mass, step_of = f["mass"][()], f["escape_step"][()]
    return lambda step: mass[step_of <= step].sum()


def lagrangian_radii(snap, centre=None, fractions=(0.1, 0.5, 0.9)):
    """Radii holding the fractions of the whole mass about `centre` (default: the centre of mass); NaN for a
    fraction only the retired escapers complete."""
    m, x = snap["mass"], snap["position"]
    if centre is None:
        centre = (m[:, None] * x).sum(axis=0) / m.sum()
    r = np.linalg.norm(x - centre, axis=1)
    order = np.argsort(r)
    cumulative = np.cumsum(m[order]) / snap["whole_mass"]
    return [r[order][k] if k < len(r) else np.nan for k in np.searchsorted(cumulative, fractions)]


def largest_clump(snap):
    """Indices of the largest (by mass) set of spheres connected by touching pairs."""
    x, r = snap["position"], snap["radius"]
    pairs = cKDTree(x).query_pairs(2.0 * (1.0 + TOUCH) * r.max(), output_type="ndarray")
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        pairs = pairs[np.linalg.norm(x[i] - x[j], axis=1) < (1.0 + TOUCH) * (r[i] + r[j])]
    n = len(x)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])) if len(pairs) else ([], ([], [])),
                       shape=(n, n))
    _, label = connected_components(graph, directed=False)
    biggest = np.argmax(np.bincount(label, weights=snap["mass"]))
    return np.flatnonzero(label == biggest)


def bound_fraction(snap, velocity):
    """Mass fraction with 1/2 |v - V|^2 + potential < 0, V the remnant's velocity."""
    m, v = snap["mass"], snap["velocity"]
    bound = 0.5 * np.sum((v - velocity) ** 2, axis=1) + snap["potential"] < 0.0
    return m[bound].sum() / snap["whole_mass"]


def remnant_frame(snap, clump):
    """Centre and velocity of the remnant: the largest clump if it holds 10 % of the mass, else of all."""
    m = snap["mass"]
    if clump is None or m[clump].sum() < 0.1 * snap["whole_mass"]:
        clump = np.arange(len(m))
    return ((m[clump, None] * snap["position"][clump]).sum(axis=0) / m[clump].sum(),
            (m[clump, None] * snap["velocity"][clump]).sum(axis=0) / m[clump].sum())


def marker_area(ax, fig, radius):
    """Scatter marker areas [pt^2] that draw spheres of `radius` at their true size (at least 0.7 pt)."""
    box = ax.get_position()
    width_pt = min(box.width * fig.get_figwidth(), box.height * fig.get_figheight()) * 72.0
    x0, x1 = ax.get_xlim()
    return np.maximum(2.0 * radius * width_pt / (x1 - x0), 0.7) ** 2


def main(out):
    files = sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))
    if not files:
        sys.exit(f"plot_run.py: no snapshot_*.h5 in {out}")
    snaps = [load(f) for f in files]
    retired = retired_mass(out)
    for s in snaps:
        s["whole_mass"] = s["mass"].sum() + retired(s["step"])
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    t = np.array([s["time"] for s in snaps]) / 60.0

    # The largest clump of touching spheres: the remnant. Its centre, not the centre of mass of everything,
    # is the frame of the Lagrangian radii and the views (fast ejecta drag the overall centre of mass away).
    has_spheres = all("radius" in s for s in snaps)
    clumps = [largest_clump(s) for s in snaps] if has_spheres else None
    frames = [remnant_frame(s, clumps[k] if clumps else None) for k, s in enumerate(snaps)]

    radii = np.array([lagrangian_radii(s, frames[k][0]) for k, s in enumerate(snaps)]) / 1e3
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, label in enumerate(("10 %", "50 %", "90 %")):
        ax.plot(t, radii[:, k], "o-", label=f"{label} of the mass")
    ax.set(xlabel="time [min]", ylabel="Lagrangian radius [km]", title="Lagrangian radii about the remnant")
    ax.set_ylim(0.0, 1.15 * np.nanmax(radii))
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(plots, "lagrangian_radii.png"), dpi=120)

    csv = os.path.join(out, "diagnostics.csv")
    if os.path.exists(csv):
        d = np.genfromtxt(csv, delimiter=",", names=True)
        td = d["time_s"] / 60.0
        # Changes since t = 0 in units of the binding energy |W(0)|: what the run exchanges, visible even
        # when fast ejecta carry most of the kinetic energy.
        w0 = abs(d["potential_J"][0])
        columns = d.dtype.names
        kinetic = d["kinetic_J"] + (d["spin_kinetic_J"] if "spin_kinetic_J" in columns else 0.0)
        fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
        top.plot(td, (kinetic - kinetic[0]) / w0, label="kinetic (+ spin)")
        top.plot(td, (d["potential_J"] - d["potential_J"][0]) / w0, label="potential")
        dissipated = d["dissipated_J"] if "dissipated_J" in columns else np.zeros_like(td)
        if dissipated.any():
            top.plot(td, dissipated / w0, label="dissipated by contacts")
        # total_J keeps the retired escapers' energy in the ledger: what the live particles no longer hold
        # and the contacts did not dissipate left with the escapers.
        if "escaped" in columns and d["escaped"].any():
            carried = d["total_J"] - (kinetic + d["potential_J"]) - dissipated
            top.plot(td, carried / w0, label="carried off by escapers")
        top.axhline(0.0, color="0.6", lw=0.8)
        top.set(ylabel="change since t = 0 / |W(0)|", title="Energy budget")
        top.legend(fontsize=8)
        bottom.semilogy(td, np.maximum(np.abs(d["energy_error"]), 1e-17))
        bottom.set(xlabel="time [min]", ylabel="|E - E(0)| / |E(0)|")
        fig.tight_layout()
        fig.savefig(os.path.join(plots, "energy.png"), dpi=120)

    if has_spheres and all("potential" in s for s in snaps):
        clump_mass = np.array([s["mass"][c].sum() / s["whole_mass"] for s, c in zip(snaps, clumps)])
        bound = np.array([bound_fraction(s, frame[1]) for s, frame in zip(snaps, frames)])
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(t, bound, "o-", label="bound to the remnant: 1/2 |v - V|^2 + potential < 0")
        ax.plot(t, clump_mass, "s-", label=f"largest touching clump (gaps < {TOUCH:.0%} of R_i + R_j)")
        lowest = min(bound.min(), clump_mass.min())
        ax.set(xlabel="time [min]", ylabel="fraction of the total mass", ylim=(max(0.0, lowest - 0.1), 1.02),
               title="Largest remnant")
        ax.legend(fontsize=8, loc="lower right")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(plots, "remnant.png"), dpi=120)

    # Views centred on the largest clump (or the centre of mass), wide enough for 95 % of the mass at the
    # start; speeds relative to the clump, on a log scale when they span more than two decades.
    picks = sorted(set([0, len(snaps) // 2, len(snaps) - 1]))
    views = []
    for k in picks:
        s = snaps[k]
        centre, velocity = frames[k]
        views.append((s, s["position"] - centre, np.linalg.norm(s["velocity"] - velocity, axis=1)))
    s0, x0, _ = views[0]
    r0 = np.linalg.norm(x0, axis=1)
    order = np.argsort(r0)
    r95 = r0[order][np.searchsorted(np.cumsum(s0["mass"][order]) / s0["mass"].sum(), 0.95)]
    extent = 1.3 * r95 / 1e3
    speeds = np.concatenate([speed for _, _, speed in views])
    top = speeds.max() or 1.0
    low = max(np.percentile(speeds, 1), 1e-4 * top)
    norm = LogNorm(vmin=low, vmax=top) if top > 100 * np.median(speeds) else Normalize(vmin=0.0, vmax=top)
    fig, axes = plt.subplots(1, len(picks), figsize=(4.4 * len(picks) + 1.2, 4.4), squeeze=False)
    fig.subplots_adjust(left=0.07, right=0.87, bottom=0.12, top=0.9, wspace=0.32)
    for ax, k, (s, x, speed) in zip(axes[0], picks, views):
        ax.set(xlim=(-extent, extent), ylim=(-extent, extent), aspect="equal",
               xlabel="x [km]", ylabel="y [km]", title=f"t = {t[k]:.1f} min")
        ax.set_facecolor("0.93")
        z = np.argsort(x[:, 2], kind="stable")  # the highest drawn last: the view from +z
        radius = s["radius"][z] / 1e3 if "radius" in s else np.zeros(len(z))
        sc = ax.scatter(x[z, 0] / 1e3, x[z, 1] / 1e3, c=np.clip(speed[z], low, top), norm=norm, cmap="turbo",
                        s=marker_area(ax, fig, radius), linewidths=0)
    bar = fig.add_axes([0.89, 0.15, 0.015, 0.7])
    fig.colorbar(sc, cax=bar, label="speed [m/s], relative to the remnant")
    fig.savefig(os.path.join(plots, "views.png"), dpi=120)
    names = ["lagrangian_radii.png", "energy.png", "views.png"] + (["remnant.png"] if has_spheres else [])
    print(f"plots: {plots}/" + ", ".join(n for n in names if os.path.exists(os.path.join(plots, n))))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
