#!/usr/bin/env python3
"""Plots of a gravel handoff (SPH end state -> N-body spheres) from DIR/handoff_plot_data.h5.

usage: plot_handoff.py DIR   (writes DIR/handoff_speeds.png, handoff_materials.png, handoff_spectrum.png and
                             handoff_views.png)

`gravel handoff CONFIG -o IC.h5 --plot DIR` (or handoff.plot_dir in a run) writes the data file and runs
this script. Speeds are |v - V_com|, V_com the SPH input's centre-of-mass velocity (which the output keeps):
the speeds whose mass-weighted distributions the handoff report's KS distances (ks_speed, and per material)
compare. The spectrum compares the masses of the SPH groups (the core and the friends-of-friends groups of
the rest) with those of the output's bodies (its spheres grouped by the group they were made from).
"""
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

SIDES = ("input", "output")
COLOURS = {"input": "tab:blue", "output": "tab:orange"}
WIDTHS = {"input": 2.6, "output": 1.3}  # the input drawn wider, so that it shows where the two agree


def load(path):
    with h5py.File(path, "r") as f:
        data = {side: {key: f[f"{side}_{key}"][()]
                       for key in ("position", "speed", "mass", "radius", "is_core", "material")}
                for side in SIDES}
        data["attrs"] = {key: f.attrs[key] for key in f.attrs}
    for side in SIDES:
        data[side]["is_core"] = data[side]["is_core"].astype(bool)
    return data


def save(fig, path):
    """Written under a temporary name, then renamed: a failing run leaves no half-written PNG."""
    temp = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".tmp")
    fig.savefig(temp, dpi=130, format="png")
    plt.close(fig)
    os.replace(temp, path)


def weighted_cdf(speed, mass):
    order = np.argsort(speed, kind="stable")
    return speed[order], np.cumsum(mass[order]) / mass.sum()


def ks_where(a, wa, b, wb):
    """The mass-weighted KS distance and the speed where it is reached."""
    grid = np.union1d(a, b)
    fa = np.cumsum(np.bincount(np.searchsorted(grid, a), weights=wa, minlength=grid.size)) / wa.sum()
    fb = np.cumsum(np.bincount(np.searchsorted(grid, b), weights=wb, minlength=grid.size)) / wb.sum()
    k = np.argmax(np.abs(fa - fb))
    return abs(fa[k] - fb[k]), grid[k], fa[k], fb[k]


def speed_range(data):
    """Colour and histogram range: from the 0.5 % mass quantile of the slowest side to the fastest particle."""
    lows = []
    for side in SIDES:
        s, F = weighted_cdf(data[side]["speed"], data[side]["mass"])
        lows.append(s[min(np.searchsorted(F, 0.005), s.size - 1)])
    top = max(data[side]["speed"].max() for side in SIDES)
    low = max(min(lows), top * 1e-4, 1e-6)
    return low, max(top, 10 * low)


def weighted_quantile(values, weights, q):
    order = np.argsort(values, kind="stable")
    cumulative = np.cumsum(weights[order]) / weights.sum()
    return values[order][min(np.searchsorted(cumulative, q), values.size - 1)]


def label(side, d):
    n, n_core = d["mass"].size, int(d["is_core"].sum())
    what = "SPH particles" if side == "input" else "spheres"
    return f"{side}: {n:,} {what}\n({n_core:,} core, {n - n_core:,} not)"


def plot_speeds(data, path):
    attrs = data["attrs"]
    low, top = speed_range(data)
    bins = np.geomspace(low, top * 1.001, 60)
    fig, (hist, cdf) = plt.subplots(1, 2, figsize=(11, 4.3))
    for side in SIDES:
        d = data[side]
        speed = np.clip(d["speed"], low, None)  # the slowest few in the first bin
        weights = d["mass"] / d["mass"].sum()
        hist.hist(speed, bins=bins, weights=weights, histtype="step", lw=WIDTHS[side], color=COLOURS[side],
                  label=label(side, d))
        s, F = weighted_cdf(d["speed"], d["mass"])
        cdf.step(np.clip(s, low, None), F, where="post", lw=WIDTHS[side], color=COLOURS[side], label=side)
    ks, at, fa, fb = ks_where(data["input"]["speed"], data["input"]["mass"], data["output"]["speed"],
                              data["output"]["mass"])
    cdf.vlines(max(at, low), min(fa, fb), max(fa, fb), color="k", lw=3, label="largest difference")
    cdf.annotate(f"KS distance {ks:.4f}\nat {at:.3g} m/s", xy=(max(at, low), (fa + fb) / 2), xytext=(30, -40),
                 textcoords="offset points", fontsize=8, arrowprops={"arrowstyle": "->", "lw": 0.8})
    hist.set(xscale="log", yscale="log", xlabel="speed |v - V_com| [m/s]", ylabel="mass fraction per bin",
             title="Mass-weighted speed distribution")
    hist.legend(fontsize=8, loc="upper right")
    cdf.set(xscale="log", xlabel="speed |v - V_com| [m/s]", ylabel="cumulative mass fraction", ylim=(0, 1.02),
            title=f"Cumulative: KS = {attrs['ks_speed']:.4f} (core alone, in its frame, {attrs['ks_speed_core']:.4f})")
    cdf.legend(fontsize=8, loc="upper left")
    for ax in (hist, cdf):
        ax.grid(alpha=0.3, which="both")
    source = attrs.get("source", "")
    fig.suptitle(f"Handoff speeds, relative to the centre of mass — {os.path.basename(str(source))}",
                 fontsize=10)
    fig.tight_layout()
    save(fig, path)


def plot_materials(data, path):
    """One panel per material: the mass-weighted cumulative speed distributions, input against output."""
    ids = [int(k) for k in data["attrs"]["material_ids"]]
    ks = dict(zip(ids, data["attrs"]["material_ks"]))
    columns = min(len(ids), 3)
    rows = (len(ids) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.6 * rows), squeeze=False)
    low, top = speed_range(data)
    for ax, k in zip(axes.flat, ids):
        for side in SIDES:
            d = data[side]
            sel = d["material"] == k
            if not sel.any():
                continue
            s, F = weighted_cdf(d["speed"][sel], d["mass"][sel])
            share = d["mass"][sel].sum() / d["mass"].sum()
            ax.step(np.clip(s, low, None), F, where="post", lw=WIDTHS[side], color=COLOURS[side],
                    label=f"{side}: {sel.sum():,} ({share:.1%} of the mass)")
        ax.set(xscale="log", xlabel="speed |v - V_com| [m/s]", ylabel="cumulative mass fraction", ylim=(0, 1.02),
               title=f"material {k}: KS = {ks[k]:.4f}")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="upper left")
    for ax in list(axes.flat)[len(ids):]:
        ax.set_visible(False)
    fig.suptitle("Speeds per material (the material ids of the SPH file)", fontsize=10)
    fig.tight_layout()
    save(fig, path)


def plot_spectrum(data, path):
    """The fragment mass spectrum: groups of the SPH end state against bodies of the output, as the
    cumulative number N(>= m) and the cumulative mass, heaviest first."""
    attrs = data["attrs"]
    groups, bodies = np.asarray(attrs["sph_group_masses"]), np.asarray(attrs["body_masses"])
    total = data["input"]["mass"].sum()
    fig, (count, mass) = plt.subplots(1, 2, figsize=(11, 4.3))
    for name, masses, side in (("SPH groups", groups, "input"), ("output bodies", bodies, "output")):
        m = np.sort(masses)[::-1] / total
        n = np.arange(1, m.size + 1)
        count.step(m, n, where="post", lw=WIDTHS[side], color=COLOURS[side], label=f"{name}: {m.size:,}")
        mass.step(n, np.cumsum(m), where="post", lw=WIDTHS[side], color=COLOURS[side], label=name)
    top = min(10, groups.size)
    g, b = np.sort(groups)[::-1][:top], np.r_[np.sort(bodies)[::-1], np.zeros(top)][:top]
    worst = np.max(np.abs(b - g) / g) if top else 0.0
    count.set(xscale="log", yscale="log", xlabel="mass / total mass", ylabel="N (>= mass)",
              title=f"Number; the ten heaviest agree within {worst:.2%}")
    mass.set(xscale="log", xlabel="the n heaviest", ylabel="their mass / total mass",
             title=f"Mass; the heaviest: {g[0] / total:.1%} in, {b[0] / total:.1%} out" if top else "")
    for ax in (count, mass):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle("Fragment spectrum: SPH groups (the core, the friends-of-friends groups of the rest) "
                 "against the output's bodies (spheres by the group they were made from)", fontsize=9)
    fig.tight_layout()
    save(fig, path)


def marker_area(ax, fig, radius):
    """Scatter marker areas [pt^2] that draw spheres of `radius` at their true size on `ax`."""
    box = ax.get_position()  # aspect = "equal" with square limits: the drawn box is the smaller side
    width_pt = min(box.width * fig.get_figwidth(), box.height * fig.get_figheight()) * 72.0
    x0, x1 = ax.get_xlim()
    diameter_pt = 2.0 * radius * width_pt / (x1 - x0)
    return np.maximum(diameter_pt, 0.6) ** 2


def draw(ax, fig, position, speed, radius, norm, keep):
    """Particles in `keep` as discs of their radius, the highest z drawn last (the view from +z)."""
    order = np.flatnonzero(keep)[np.argsort(position[keep, 2], kind="stable")]
    return ax.scatter(position[order, 0], position[order, 1], s=marker_area(ax, fig, radius[order]),
                      c=speed[order], norm=norm, cmap="turbo", linewidths=0)


def plot_views(data, path):
    inp, out = data["input"], data["output"]
    core = inp["is_core"]
    m = inp["mass"][core]
    centre = (m[:, None] * inp["position"][core]).sum(0) / m.sum()
    # The core's size: the radius holding 99 % of its mass.
    r = np.linalg.norm(inp["position"][core] - centre, axis=1)
    order = np.argsort(r)
    r_core = r[order][np.searchsorted(np.cumsum(m[order]) / m.sum(), 0.99)]
    near = 1.6 * r_core
    # The wide view: a square around the core and 99 % of the ejecta's mass (the fastest few may leave it).
    lo, hi = -near * np.ones(2), near * np.ones(2)
    for d in (inp, out):
        ejecta = ~d["is_core"]
        if ejecta.any():
            x = d["position"][ejecta, :2] - centre[:2]
            lo = np.minimum(lo, [weighted_quantile(x[:, k], d["mass"][ejecta], 0.005) for k in (0, 1)])
            hi = np.maximum(hi, [weighted_quantile(x[:, k], d["mass"][ejecta], 0.995) for k in (0, 1)])
    middle, half = (lo + hi) / 2, 1.05 * (hi - lo).max() / 2
    boxes = {"projection": (middle - half, middle + half), "slab": (-near * np.ones(2), near * np.ones(2))}
    slab = 2.0 * np.median(out["radius"][out["is_core"]]) if out["is_core"].any() else 0.05 * r_core
    low, top = speed_range(data)
    norm = LogNorm(vmin=low, vmax=top)

    fig, axes = plt.subplots(2, 2, figsize=(11, 10.4))
    fig.subplots_adjust(left=0.07, right=0.88, bottom=0.06, top=0.93, wspace=0.22, hspace=0.22)
    for i, kind in enumerate(("projection", "slab")):
        (x0, y0), (x1, y1) = boxes[kind]
        for j, side in enumerate(SIDES):
            ax = axes[i, j]
            d = data[side]
            x = (d["position"] - centre) / 1e3
            ax.set(xlim=(x0 / 1e3, x1 / 1e3), ylim=(y0 / 1e3, y1 / 1e3), aspect="equal",
                   xlabel="x [km]", ylabel="y [km]")
            ax.set_facecolor("0.93")
            keep = np.ones(len(x), bool) if kind == "projection" else np.abs(x[:, 2]) < slab / 2e3
            sc = draw(ax, fig, x, np.clip(d["speed"], low, top), d["radius"] / 1e3, norm, keep)
            n = f"{d['mass'].size:,} SPH particles" if side == "input" else f"{d['mass'].size:,} spheres"
            if kind == "projection":
                ax.set_title(f"{side}: {n}, x-y projection", fontsize=10)
            else:
                half_slab = f"{slab / 2e3:.0f} km" if slab > 2e4 else f"{slab / 2:.0f} m"
                ax.set_title(f"{side}: slab |z| < {half_slab} through the centre ({keep.sum():,} shown)",
                             fontsize=10)
    bar = fig.add_axes([0.905, 0.12, 0.022, 0.76])
    fig.colorbar(sc, cax=bar, label="speed |v - V_com| [m/s] (same scale in every panel)")
    fig.suptitle(f"Handoff: SPH end state (left) and N-body initial conditions (right); "
                 f"KS distance of the speeds {data['attrs']['ks_speed']:.4f}", fontsize=11)
    save(fig, path)


def main(directory):
    data = load(os.path.join(directory, "handoff_plot_data.h5"))
    pngs = {name: os.path.join(directory, f"handoff_{name}.png") for name in ("speeds", "materials", "spectrum", "views")}
    plot_speeds(data, pngs["speeds"])
    plot_materials(data, pngs["materials"])
    plot_spectrum(data, pngs["spectrum"])
    plot_views(data, pngs["views"])
    for png in pngs.values():
        print(f"plot: {png}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
