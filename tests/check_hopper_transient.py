#!/usr/bin/python3
"""scripts/hopper_transient.py on two synthetic hopper runs whose fronts, masses and speeds are set
by construction here, so a wrong section depth, front rule, quantile or mass balance fails.

Usage: check_hopper_transient.py SCRIPTS_DIR WORK_DIR
"""
import json
import math
import os
import shutil
import sys

import h5py
import numpy as np

sys.path.insert(0, sys.argv[1])
import hopper_transient as ht  # noqa: E402

WORK = sys.argv[2]
failures = []


def check(what, ok):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


W, R, L_FLOW, SCALE = 0.002, 0.0002, 0.2464, 25.4
CASE_TEXT = f"""
[domain]
lo_m = [-0.114, 0.0, -0.002]
hi_m = [0.2514, {W}, 0.0812]
[[wall]]
name = "plane"
edge2_m = [0.0, {W}, 0.0]
[[outlet]]
origin_m = [{L_FLOW}, 0.0, 0.0]
[output]
mass_flow_scale = {SCALE}
"""
# The monolayer's solid depth over a 5 mm x 2 mm section, in spheres of radius R:
# 0.605 * 0.4 mm * 1e-5 m2 / (4/3 pi R^3) = 72.2; so 100 per section is dense and 20 is not.
V_P = 4.0 / 3.0 * math.pi * R ** 3
N_LAYER = ht.MONOLAYER_DEPTH_PER_D * 2 * R * ht.SECTION_M * W / V_P
M_P = 1.0e-7


def bed(dense_sections, sparse_sections, hopper=500, removed=0, tip=(0.079, 0.0793)):
    """Positions and velocities: `hopper` spheres at x < 0; 100 per 5 mm section in the first
    `dense_sections` (0.1 m/s), then 20 per section in the next `sparse_sections` (0.5 m/s), the
    last two of them at `tip`; `removed` of the dense ones gone through the outlet."""
    rng = np.random.default_rng(1)
    xs, vs = [], []
    xs += list(rng.uniform(-0.06, -0.001, hopper)); vs += [0.0] * hopper
    for k in range(dense_sections):
        xs += list(ht.SECTION_M * (k + rng.uniform(0.01, 0.99, 100))); vs += [0.1] * 100
    x0 = dense_sections * ht.SECTION_M
    for k in range(sparse_sections):
        n = 20 if k < sparse_sections - 1 else 18
        xs += list(x0 + ht.SECTION_M * (k + rng.uniform(0.01, 0.5, n))); vs += [0.5] * n
    xs += list(tip); vs += [0.5, 0.5]
    xs, vs = np.array(xs), np.array(vs)
    if removed:
        keep = np.ones(xs.size, bool)
        keep[hopper:hopper + removed] = False
        xs, vs = xs[keep], vs[keep]
    n = xs.size
    pos = np.column_stack([xs, rng.uniform(R, W - R, n), rng.uniform(R, 0.003, n)])
    vel = np.column_stack([vs, np.zeros(n), np.zeros(n)])
    return pos, vel


def write_snap(path, t, pos, vel):
    n = pos.shape[0]
    with h5py.File(path, "w") as f:
        f.attrs["metadata"] = json.dumps({"case_text": CASE_TEXT})
        f.attrs["time_s"] = t
        f["position"] = pos
        f["velocity"] = vel
        f["radius"] = np.full(n, R)
        f["mass"] = np.full(n, M_P)


shutil.rmtree(WORK, ignore_errors=True)
for model, dense in (("quick_cdt", 10), ("quick_epsd2", 6)):
    os.makedirs(os.path.join(WORK, model, "snapshots"))
    p0, v0 = bed(dense, 6)
    write_snap(os.path.join(WORK, model, "snapshots", "snap_000000.h5"), 0.0, p0, v0)
    p1, v1 = bed(dense, 6, removed=10)
    write_snap(os.path.join(WORK, model, "snapshots", "snap_000001.h5"), 0.1, p1, v1)

check(f"the layer threshold lies between 20 and 100 spheres per section ({N_LAYER:.1f})", 20 < N_LAYER < 100)
ht.main([WORK, "--out", os.path.join(WORK, "out")])
js = json.load(open(os.path.join(WORK, "out", "hopper_transient.json")))
check("both models read", set(js) == {"cdt", "epsd2"})
check("geometry from the case text", js["cdt"]["width_m"] == W and js["cdt"]["l_flow_m"] == L_FLOW
      and js["cdt"]["mass_flow_scale"] == SCALE)
for model, dense in (("cdt", 10), ("epsd2", 6)):
    r0, r1 = js[model]["rows"]
    n_plane = 100 * dense + 20 * 6
    check(f"{model}: dense front at {dense} sections", abs(r0["dense_front_m"] - dense * ht.SECTION_M) < 1e-12)
    # 99.9% of n_plane equal masses: the sphere at sorted index ceil(0.999 n) - 1. CDT, 1,120 on the
    # plane: index 1118, the nearer tip (0.079 m); EPSD2, 720: index 719, the farther one (0.0793 m).
    tip = 0.079 if math.ceil(0.999 * n_plane) - 1 == n_plane - 2 else 0.0793
    check(f"{model}: leading edge at the 99.9% sphere ({tip} m)", abs(r0["leading_edge_m"] - tip) < 1e-12)
    check(f"{model}: dispersed length", abs(r0["dispersed_length_m"] - (tip - dense * ht.SECTION_M)) < 1e-12)
    check(f"{model}: masses in hopper and on the plane",
          abs(r0["mass_hopper_kg"] - 500 * M_P) < 1e-15 and abs(r0["mass_plane_kg"] - n_plane * M_P) < 1e-15)
    check(f"{model}: speeds dense 0.1, dispersed 0.5, plane mass-weighted",
          abs(r0["speed_dense_m_s"] - 0.1) < 1e-12 and abs(r0["speed_dispersed_m_s"] - 0.5) < 1e-12
          and abs(r0["speed_plane_m_s"] - (100 * dense * 0.1 + 120 * 0.5) / n_plane) < 1e-12)
    check(f"{model}: mass out is the 10 spheres removed", abs(r1["mass_out_kg"] - 10 * M_P) < 1e-15
          and r0["mass_out_kg"] == 0.0)
md = open(os.path.join(WORK, "out", "hopper_transient.md")).read()
check("the table's full-width mass out at 0.1 s (10 spheres x 0.1 mg x 25.4 = 0.03 g)", "| 0.1 | 0.03 | 0.03 |" in md)
check("the table's fronts (CDT 50 / 79 mm, EPSD2 30 / 79 mm)", "| 50 / 79 | 30 / 79 |" in md)
check("the figure written", os.path.getsize(os.path.join(WORK, "out", "hopper_transient.png")) > 10000)

if failures:
    print(f"{len(failures)} hopper-transient check(s) failed")
    sys.exit(1)
print("all hopper-transient checks passed")
