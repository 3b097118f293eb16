#!/usr/bin/env python3
"""Checks a handoff's output against its SPH input, independently of gravel's own report.

    check_handoff.py CONFIG IC.h5 [--json] [--sph FILE]

CONFIG is the TOML file the handoff ran with: its [handoff] section says where the SPH end state is and how
to read it (input, format, columns, units). IC.h5 is what `gravel handoff` (or a run's handoff) wrote.
Reads both files itself (numpy, scipy, h5py) and prints what a scientist would look at:

  * total mass, mass per material, centre of mass (shift in units of the SPH rms radius), linear momentum,
    angular momentum about the centre of mass (orbital + (2/5) m R^2 omega), relative errors;
  * the two-sample KS distance of the mass-weighted speeds |v - V_com| (V_com the SPH centre-of-mass
    velocity), all particles and per material;
  * the densest sphere of each material over that material's median SPH density;
  * overlapping pairs (k-d tree, exact test);
  * the fragment spectrum, heaviest first: friends-of-friends groups of all SPH particles (linking length
    b times the median (m/rho)^(1/3), b = [handoff.split] linking_factor) against the output's mass
    attributed to each group: a sphere belongs to the group holding the SPH row in its `origin` column
    (the row that labels what it was made from: the core, a resampled fragment or a spray group). Mass
    the handoff moved from one group into another shows as a difference.

Each acceptance threshold of the handoff (docs/handoff.md, Acceptance) is printed with PASS or FAIL; the exit status
is 1 if any fails. Only the SPH readers gravel's tests and data need are here: miluphcuda HDF5 (what
`gravel ic sph-impact` writes) and text tables (plain or .gz) with [handoff.columns].
"""
import argparse
import gzip
import json
import os
import sys
import tomllib

import h5py
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

THRESHOLDS = {"ks": 0.05, "conservation": 1e-10, "density_ratio": 3.0, "spectrum": 0.05, "fragments_mass": 0.02}


def read_sph(handoff, config_dir):
    path = handoff["input"]
    if not os.path.isabs(path) and not os.path.exists(path):
        path = os.path.join(config_dir, path)
    units = handoff.get("units", {})
    if any(not isinstance(units.get(k, 1.0), (int, float)) for k in ("length", "mass", "time")):
        sys.exit("check_handoff.py: [handoff.units] with unit strings is not supported here; give SI numbers")
    lu, mu, tu = (float(units.get(k, 1.0)) for k in ("length", "mass", "time"))
    fmt = handoff.get("format", "auto")
    if fmt in ("auto", "miluphcuda") and path.endswith((".h5", ".hdf5")):
        with h5py.File(path, "r") as f:
            x, v, m, rho = f["x"][()], f["v"][()], f["m"][()], f["rho"][()]
            mat = f["material_type"][()] if "material_type" in f else np.zeros(len(m), dtype=int)
    else:
        c = handoff.get("columns", {})
        cols = {k: c.get(k, d) for k, d in dict(x=0, y=1, z=2, vx=3, vy=4, vz=5, mass=6, density=7).items()}
        opener = gzip.open if path.endswith(".gz") else open
        rows = []
        with opener(path, "rt") as f:
            for line in f:
                if not line.strip() or line.lstrip().startswith("#"):
                    continue
                p = line.split()
                rows.append([float(p[cols[k]]) for k in ("x", "y", "z", "vx", "vy", "vz", "mass", "density")] +
                            [float(p[c["material"]]) if "material" in c else 0.0])
        a = np.array(rows)
        x, v, m, rho, mat = a[:, 0:3], a[:, 3:6], a[:, 6], a[:, 7], a[:, 8].astype(int)
    return x * lu, v * lu / tu, m * mu, rho * mu / lu**3, np.asarray(mat, dtype=int)


def ks(a, wa, b, wb):
    """Two-sample KS distance of weighted samples (ties jump together)."""
    values = np.concatenate([a, b])
    order = np.argsort(values, kind="stable")
    steps = np.concatenate([wa / wa.sum(), -wb / wb.sum()])[order]
    cdf = np.cumsum(steps)
    last = np.r_[values[order][1:] != values[order][:-1], True]  # the end of each run of equal values
    return float(np.max(np.abs(cdf[last])))


def moments(x, v, m, r=None, w=None):
    M = m.sum()
    X = (m[:, None] * x).sum(0) / M
    V = (m[:, None] * v).sum(0) / M
    L = (m[:, None] * np.cross(x - X, v - V)).sum(0)
    if w is not None:
        L = L + ((0.4 * m * r * r)[:, None] * w).sum(0)
    return M, X, V, L


def fof(points, length):
    """Friends-of-friends labels: linked if closer than length."""
    n = len(points)
    pairs = cKDTree(points).query_pairs(length, output_type="ndarray")
    data = (np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])) if len(pairs) else ([], ([], []))
    return connected_components(coo_matrix(data, shape=(n, n)), directed=False)[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config")
    ap.add_argument("ic")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    with open(args.config, "rb") as f:
        handoff = tomllib.load(f)["handoff"]
    x, v, m, rho, mat = read_sph(handoff, os.path.dirname(os.path.abspath(args.config)))
    with h5py.File(args.ic, "r") as f:
        X, V, M, R = f["position"][()], f["velocity"][()], f["mass"][()], f["radius"][()]
        W = f["spin"][()] if "spin" in f else np.zeros_like(V)
        C = f["color"][()] if "color" in f else np.zeros(len(M), dtype=int)
        if "origin" not in f:
            sys.exit(f"check_handoff.py: {args.ic} has no origin column (not written by gravel's handoff)")
        O = f["origin"][()].astype(np.int64)

    out = {"n_sph": len(m), "n_out": len(M)}
    m_in, x_in, v_in, l_in = moments(x, v, m)
    m_out, x_out, v_out, l_out = moments(X, V, M, R, W)
    rms = np.sqrt((m * ((x - x_in) ** 2).sum(1)).sum() / m_in)
    out["mass_rel_error"] = abs(m_out - m_in) / m_in
    out["com_shift"] = float(np.linalg.norm(x_out - x_in) / rms)
    p_in, p_out = (m[:, None] * v).sum(0), (M[:, None] * V).sum(0)
    out["momentum_rel_error"] = float(np.linalg.norm(p_out - p_in) / max(np.linalg.norm(p_in), 1e-300 + (m * np.linalg.norm(v, axis=1)).sum() * 1e-3))
    out["angular_momentum_com_rel_error"] = float(np.linalg.norm(l_out - l_in) / np.linalg.norm(l_in))

    speed_in, speed_out = np.linalg.norm(v - v_in, axis=1), np.linalg.norm(V - v_in, axis=1)
    out["ks_speed"] = ks(speed_in, m, speed_out, M)
    out["materials"] = {}
    for k in np.unique(np.concatenate([mat, C])):
        a, b = mat == k, C == k
        entry = {"n_sph": int(a.sum()), "n_out": int(b.sum()), "sph_mass": float(m[a].sum()), "out_mass": float(M[b].sum())}
        entry["mass_rel_error"] = abs(entry["out_mass"] - entry["sph_mass"]) / entry["sph_mass"] if a.any() else 1.0
        entry["ks_speed"] = ks(speed_in[a], m[a], speed_out[b], M[b]) if a.any() and b.any() else 1.0
        median = float(np.median(rho[a])) if a.any() else float("nan")
        density = M[b] / (4.0 / 3.0 * np.pi * R[b] ** 3)
        entry["median_sph_density"] = median
        entry["max_density_ratio"] = float(density.max() / median) if b.any() else 0.0
        out["materials"][int(k)] = entry

    pairs = cKDTree(X).query_pairs(2 * R.max(), output_type="ndarray")
    gaps = np.linalg.norm(X[pairs[:, 0]] - X[pairs[:, 1]], axis=1) - R[pairs[:, 0]] - R[pairs[:, 1]] if len(pairs) else np.array([np.inf])
    out["n_overlaps"] = int((gaps < 0).sum())
    out["min_gap"] = float(gaps.min())

    b = float(handoff.get("split", {}).get("linking_factor", 1.5))
    length = b * np.median(np.cbrt(m / rho))
    labels = fof(x, length)
    groups_in = np.bincount(labels, weights=m)
    groups_out = np.bincount(labels[O], weights=M, minlength=len(groups_in))
    order = np.argsort(-groups_in, kind="stable")
    groups_in, groups_out = groups_in[order], groups_out[order]
    top = min(10, len(groups_in))
    out["spectrum_sph"] = groups_in[:top].tolist()
    out["spectrum_out"] = groups_out[:top].tolist()
    out["spectrum_top10_rel_error"] = float(np.max(np.abs(groups_out[:top] - groups_in[:top]) / groups_in[:top]))
    rest_in, rest_out = groups_in[1:].sum(), groups_out[1:].sum()
    out["fragments_mass_rel_error"] = float(abs(rest_out - rest_in) / rest_in) if rest_in > 0 else 0.0

    checks = [
        ("KS of the speeds, all", out["ks_speed"], THRESHOLDS["ks"]),
        *[(f"KS of the speeds, material {k}", e["ks_speed"], THRESHOLDS["ks"]) for k, e in out["materials"].items()],
        ("mass, relative", out["mass_rel_error"], THRESHOLDS["conservation"]),
        *[(f"mass of material {k}, relative", e["mass_rel_error"], THRESHOLDS["conservation"]) for k, e in out["materials"].items()],
        ("centre of mass shift / rms radius", out["com_shift"], THRESHOLDS["conservation"]),
        ("momentum, relative", out["momentum_rel_error"], THRESHOLDS["conservation"]),
        ("angular momentum about the COM, relative", out["angular_momentum_com_rel_error"], THRESHOLDS["conservation"]),
        *[(f"densest sphere / median SPH density, material {k}", e["max_density_ratio"], THRESHOLDS["density_ratio"]) for k, e in out["materials"].items()],
        ("overlapping pairs", out["n_overlaps"], 0),
        ("ten heaviest SPH groups, output mass, relative", out["spectrum_top10_rel_error"], THRESHOLDS["spectrum"]),
        ("mass outside the heaviest group, relative", out["fragments_mass_rel_error"], THRESHOLDS["fragments_mass"]),
    ]
    out["checks"] = [{"what": w, "value": float(val), "limit": lim, "pass": bool(val <= lim)} for w, val, lim in checks]
    out["pass"] = all(c["pass"] for c in out["checks"])
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{args.ic}: {out['n_out']} spheres from {out['n_sph']} SPH particles ({handoff['input']})")
        for c in out["checks"]:
            print(f"  {'PASS' if c['pass'] else 'FAIL'}  {c['what']:50s} {c['value']:11.3g}  (limit {c['limit']:g})")
        print("  spectrum, heaviest first [kg]:")
        for i, (g, o) in enumerate(zip(out["spectrum_sph"], out["spectrum_out"])):
            print(f"    {i + 1:2d}  SPH group {g:11.4e}  output {o:11.4e}  ({(o - g) / g:+.2%})")
    return 0 if out["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
