#!/usr/bin/env bash
# gravel handoff --plot DIR: valid PNGs of a sensible size, and a data file whose speeds give the report's
# KS distance (recomputed here, mass-weighted, from the data file) and are |v - V_com| of the SPH input
# and of IC.h5, with the materials and the spectrum; a missing plot script or a failing python gives one sentence, a non-zero exit and a valid IC.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"
small_handoff_scene
"$GRAVEL" handoff handoff.toml -o ic.h5 --json --plot plots > report.json || fail "gravel handoff --plot failed"
for png in plots/handoff_speeds.png plots/handoff_materials.png plots/handoff_spectrum.png plots/handoff_views.png; do
  [ -s "$png" ] || { fail "$png was not written"; continue; }
done
$PY - report.json plots ic.h5 sph.h5 <<'PY' || fail "plot files / data check"
import json, os, struct, sys
import h5py, numpy as np
report, plots, ic, sph = sys.argv[1:]
r = json.load(open(report))
assert r["plot_dir"] == plots, r.get("plot_dir")
# Valid PNGs: the signature, an IHDR chunk first, a sensible size in pixels and bytes, an IEND chunk last.
for name in ("handoff_speeds.png", "handoff_materials.png", "handoff_spectrum.png", "handoff_views.png"):
    blob = open(os.path.join(plots, name), "rb").read()
    assert blob[:8] == b"\x89PNG\r\n\x1a\n", name
    assert blob[12:16] == b"IHDR", name
    width, height = struct.unpack(">II", blob[16:24])
    assert 800 <= width <= 4000 and 400 <= height <= 4000, (name, width, height)
    assert blob[-8:-4] == b"IEND", name
    assert 20_000 < len(blob) < 20_000_000, (name, len(blob))

def ks(a, wa, b, wb):
    """Two-sample KS distance of weighted samples: both CDFs on the union of the values."""
    grid = np.union1d(a, b)
    fa = np.cumsum(np.bincount(np.searchsorted(grid, a), weights=wa, minlength=grid.size)) / wa.sum()
    fb = np.cumsum(np.bincount(np.searchsorted(grid, b), weights=wb, minlength=grid.size)) / wb.sum()
    return np.abs(fa - fb).max()

with h5py.File(os.path.join(plots, "handoff_plot_data.h5"), "r") as f:
    d = {k: f[k][()] for k in f}
    V = f.attrs["frame_velocity"]
    attrs = dict(f.attrs)
with h5py.File(sph, "r") as s:  # miluphcuda layout
    X, v_in, M, rho = s["x"][()], s["v"][()], s["m"][()], s["rho"][()]
    mat_in = s["material_type"][()]
with h5py.File(ic, "r") as s:
    order = np.argsort(s["id"][()])
    x, v_out, m, radius, ids, colour = (s[k][()][order] for k in ("position", "velocity", "mass", "radius", "id", "color"))
# The data file holds the input and output as they are, speeds relative to V_com.
assert np.array_equal(d["input_position"], X) and np.array_equal(d["input_mass"], M)
assert np.allclose(d["input_speed"], np.linalg.norm(v_in - V, axis=1), rtol=1e-14, atol=0)
assert np.allclose(d["input_radius"], np.cbrt(3 * M / (4 * np.pi * rho)), rtol=1e-14, atol=0)
assert np.array_equal(d["output_position"], x) and np.array_equal(d["output_mass"], m)
assert np.array_equal(d["output_radius"], radius)
assert np.allclose(d["output_speed"], np.linalg.norm(v_out - V, axis=1), rtol=1e-14, atol=0)
assert d["input_is_core"].sum() == r["n_core_sph"], (d["input_is_core"].sum(), r["n_core_sph"])
assert np.array_equal(d["output_is_core"], (ids < r["n_core"]).astype(np.int32))
# V_com is the SPH input's centre-of-mass velocity.
assert np.allclose(V, (M[:, None] * v_in).sum(0) / M.sum(), rtol=1e-12, atol=1e-12 * np.abs(v_in).max())
assert np.array_equal(d["input_material"], mat_in) and np.array_equal(d["output_material"], colour)
# Per material, the KS distances of the report; the spectrum's masses sum to the total on both sides.
for k, D_k in zip(attrs["material_ids"], attrs["material_ks"]):
    a, b = d["input_material"] == k, d["output_material"] == k
    assert abs(ks(d["input_speed"][a], d["input_mass"][a], d["output_speed"][b], d["output_mass"][b]) - D_k) < 1e-9, k
    assert abs(r[f"material_{k}_ks_speed"] - D_k) < 1e-12, k
for key in ("sph_group_masses", "body_masses"):
    assert abs(attrs[key].sum() - M.sum()) < 1e-10 * M.sum(), key
# The report's KS distance from the data file alone.
D = ks(d["input_speed"], d["input_mass"], d["output_speed"], d["output_mass"])
assert abs(D - r["ks_speed"]) < 1e-9, (D, r["ks_speed"])
assert 0 < D < 1
print(f"plots ok: KS from the data file {D:.6f} = report {r['ks_speed']:.6f}")
PY

# The text report lists the PNGs; the config key handoff.plot_dir does the same as --plot.
sed 's|^input = "sph.h5"|input = "sph.h5"\nplot_dir = "from_config"|' handoff.toml > keyed.toml
"$GRAVEL" handoff keyed.toml -o keyed.h5 > keyed.txt || fail "handoff.plot_dir"
grep -q "^plot: from_config/handoff_views.png" keyed.txt || fail "the text report does not list the plots"
[ -s from_config/handoff_speeds.png ] || fail "handoff.plot_dir wrote no plots"

# No plot script / a python that fails: one sentence, non-zero exit, and the IC file is still complete.
expect_error no_script "noscript.h5 is complete, but" env GRAVEL_SCRIPTS_DIR="$work/nowhere" \
  "$GRAVEL" handoff handoff.toml -o noscript.h5 --plot p1
mkdir broken && printf 'import sys\nsys.exit("matplotlib is missing")\n' > broken/plot_handoff.py
expect_error python_fails "broken.h5 is complete, but the handoff plots in p2 could not be drawn" env GRAVEL_SCRIPTS_DIR="$work/broken" \
  "$GRAVEL" handoff handoff.toml -o broken.h5 --plot p2
grep -q "matplotlib is missing" p2/plot_handoff.log || fail "the script's error is not in p2/plot_handoff.log"
$PY - ic.h5 noscript.h5 broken.h5 <<'PY' || fail "the IC file is not complete when the plots fail"
import sys
import h5py, numpy as np
with h5py.File(sys.argv[1], "r") as a:
    ref = a["position"][()]
for name in sys.argv[2:]:
    with h5py.File(name, "r") as b:
        assert np.array_equal(b["position"][()], ref), name
PY

# gravel run with [initial] kind = "handoff" and handoff.plot_dir: rank 0 draws the plots.
cat > run.toml <<'TOML'
[run]
name = "plots"
n_steps = 2
dt = "auto"
[initial]
kind = "handoff"
[gravity]
solver = "tree"
[contacts]
model = "ssdem"
[contacts.ssdem]
max_speed = "2 m/s"
[output]
dir = "run_out"
TOML
sed -n '/^\[handoff\]/,$p' keyed.toml | sed 's|^plot_dir = "from_config"|plot_dir = "run_plots"|' >> run.toml
"${MPIRUN[@]}" -np 2 "$GRAVEL" run run.toml > run.log 2>&1 || { cat run.log; fail "gravel run with handoff.plot_dir"; }
grep -q "plots in run_plots" run.log || fail "the run's log does not say where the plots are"
[ -s run_plots/handoff_views.png ] && [ -s run_plots/handoff_speeds.png ] || fail "gravel run drew no handoff plots"
$PY - from_config/handoff_plot_data.h5 run_plots/handoff_plot_data.h5 <<'PY' || fail "the run's plot data differ from gravel handoff's"
import sys
import h5py, numpy as np
with h5py.File(sys.argv[1], "r") as a, h5py.File(sys.argv[2], "r") as b:
    assert sorted(a) == sorted(b), (sorted(a), sorted(b))
    for name in a:
        assert np.array_equal(a[name][()], b[name][()]), name
    assert a.attrs["ks_speed"] == b.attrs["ks_speed"]
PY
finish
