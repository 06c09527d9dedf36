#!/usr/bin/python3
"""The Chapter 2 hopper's transient, CDT beside EPSD2, from the runs' snapshots (cases/hopper).

Section 2.4.4 of the thesis judges the two rolling-friction models on the transient as well as on
Figure 2.12's velocities: "The EPSD2 model over-predicted velocity in the transient regime ...
The dispersed, high-velocity flow regions for the EPSD2 cases were further upstream compared to the
experiment, clearly indicating a time lag in flow propagation", and CDT showed "receding dispersed
regions ... from t = 2.38 s to t = 5 s". This script measures those words on the runs, at every
snapshot, so a run still in progress can be read too (`gransol surface-velocity` then gives the
Figure 2.12 profiles once the runs reach 2.38, 2.75 and 5 s).

Per snapshot, in the case frame (x down the slope from the gate, z normal to the plane):
- mass in the hopper (x < 0), on the plane (0 <= x < L_flow) and out (the first snapshot's mass
  minus this one's: the fill is one-off and the outlet deletes), per strip in g and scaled to the
  full width by the case's output.mass_flow_scale;
- the solid depth of each 5 mm section of the plane (Appendix A.4's section length): the particle
  volume over the section's area, m. One layer of touching spheres of diameter d holds a solid
  depth of pi d / (3 sqrt 3) = 0.605 d (a hexagonal monolayer), so:
  - dense_front_m: the downstream end of the sections that, from the gate on without a gap, hold at
    least one such layer of the mean diameter;
  - leading_edge_m: the x below which 99.9% of the plane's mass lies (robust to a few bouncers);
  - dispersed_length_m = leading edge - dense front: the "dispersed, high-velocity region";
- mean speed (mass-weighted) of the particles on the plane, of the dense bed and of the dispersed
  region, m/s.

Usage:
  scripts/hopper_transient.py RUNS_DIR [--out DIR] [--every 0.1]
RUNS_DIR holds run directories named *cdt* and *epsd2*. Writes DIR/hopper_transient.json, a
Markdown table (DIR/hopper_transient.md) and a figure (DIR/hopper_transient.png).
"""
import argparse
import glob
import json
import math
import os
import sys
import tomllib

import numpy as np

SECTION_M = 0.005                                        # Appendix A.4's 5 mm sections
MONOLAYER_DEPTH_PER_D = math.pi / (3 * math.sqrt(3))     # 0.605: hexagonal layer of spheres
LEADING_EDGE_QUANTILE = 0.999


def read_snapshot(path):
    import h5py
    with h5py.File(path, "r") as f:
        meta = json.loads(f.attrs["metadata"])
        return {"t": float(f.attrs["time_s"]), "x": f["position"][:], "r": f["radius"][:], "m": f["mass"][:],
                "v": f["velocity"][:], "case": tomllib.loads(meta["case_text"])}


def case_geometry(case):
    """Strip width W (m), plane end past the gate L_flow (m), full-width scale, from the case text."""
    lo, hi = case["domain"]["lo_m"], case["domain"]["hi_m"]
    width = hi[1] - lo[1]
    for w in case.get("wall", []):
        if w.get("name") == "plane":
            width = abs(w["edge2_m"][1])
    l_flow = case["outlet"][0]["origin_m"][0] if case.get("outlet") else hi[0]
    scale = case.get("output", {}).get("mass_flow_scale", 1.0)
    return width, l_flow, scale


def front_metrics(x, r, m, v, width, l_flow, section=SECTION_M):
    """The fronts and masses of one snapshot (see the module's text). Arrays: x (N, 3) m, r (N,) m,
    m (N,) kg, v (N, 3) m/s; width and l_flow in m. Returns SI values (masses in kg)."""
    on_plane = (x[:, 0] >= 0.0) & (x[:, 0] < l_flow)
    out = {"mass_hopper_kg": float(m[x[:, 0] < 0.0].sum()), "mass_plane_kg": float(m[on_plane].sum()),
           "mass_total_kg": float(m.sum())}
    d_mean = 2.0 * float(np.mean(r))
    n_sec = int(math.ceil(l_flow / section - 1e-9))
    xs, rs, ms, vs = x[on_plane, 0], r[on_plane], m[on_plane], v[on_plane]
    k = np.minimum((xs / section).astype(int), n_sec - 1)
    depth = np.bincount(k, weights=4.0 / 3.0 * math.pi * rs ** 3, minlength=n_sec) / (section * width)
    dense = depth >= MONOLAYER_DEPTH_PER_D * d_mean
    n_dense = int(np.argmin(dense)) if not dense.all() else n_sec   # sections dense from the gate on
    dense_front = n_dense * section
    if ms.size:
        order = np.argsort(xs)
        cum = np.cumsum(ms[order]) / ms.sum()
        leading = float(xs[order][min(np.searchsorted(cum, LEADING_EDGE_QUANTILE), xs.size - 1)])
    else:
        leading = 0.0
    leading = max(leading, dense_front) if n_dense else leading
    speed = np.linalg.norm(vs, axis=1)

    def mean_speed(sel):
        return float(np.sum(ms[sel] * speed[sel]) / ms[sel].sum()) if sel.any() else None

    in_dense = xs < dense_front
    out.update({"d_mean_m": d_mean, "dense_front_m": dense_front, "leading_edge_m": leading,
                "dispersed_length_m": max(0.0, leading - dense_front),
                "speed_plane_m_s": mean_speed(np.ones_like(xs, dtype=bool)),
                "speed_dense_m_s": mean_speed(in_dense), "speed_dispersed_m_s": mean_speed(~in_dense),
                "depth_m": depth.tolist()})
    return out


def run_series(run_dir, every):
    snaps = sorted(glob.glob(os.path.join(run_dir, "snapshots", "snap_*.h5")))
    if not snaps:
        raise SystemExit(f"hopper_transient.py: {run_dir}: no snapshots/snap_*.h5")
    rows, m0, geom, next_t = [], None, None, -1.0
    for p in snaps:
        s = read_snapshot(p)
        if geom is None:
            geom = case_geometry(s["case"])
            m0 = float(s["m"].sum())
        if s["t"] + 1e-9 < next_t and p != snaps[-1]:
            continue
        next_t = s["t"] + every - 1e-9 if next_t < 0 else next_t + every
        row = front_metrics(s["x"], s["r"], s["m"], s["v"], geom[0], geom[1])
        row["t_s"] = s["t"]
        # The same spheres summed in another (spatially sorted) order differ by rounding: no "-0.00".
        row["mass_out_kg"] = m0 - row["mass_total_kg"] if abs(m0 - row["mass_total_kg"]) > 1e-9 * m0 else 0.0
        row.pop("depth_m")
        rows.append(row)
    return {"run": run_dir, "width_m": geom[0], "l_flow_m": geom[1], "mass_flow_scale": geom[2], "rows": rows}


def table_lines(series):
    models = list(series)
    lines = ["| t, s | " + " | ".join(f"{m.upper()} out, g (full width)" for m in models) + " | "
             + " | ".join(f"{m.upper()} dense front / leading edge, mm" for m in models) + " | "
             + " | ".join(f"{m.upper()} speed on the plane, m/s" for m in models) + " |",
             "| --- |" + " --- |" * (3 * len(models))]
    times = sorted({round(r["t_s"], 4) for s in series.values() for r in s["rows"]})
    for t in times:
        cells_m, cells_f, cells_v = [], [], []
        for m in models:
            row = next((r for r in series[m]["rows"] if abs(r["t_s"] - t) < 1e-4), None)
            sc = series[m]["mass_flow_scale"]
            cells_m.append(f"{1e3 * sc * row['mass_out_kg']:.2f}" if row else "-")
            cells_f.append(f"{1e3 * row['dense_front_m']:.0f} / {1e3 * row['leading_edge_m']:.0f}" if row else "-")
            cells_v.append(f"{row['speed_plane_m_s']:.3f}" if row and row["speed_plane_m_s"] is not None else "-")
        lines.append(f"| {t:g} | " + " | ".join(cells_m + cells_f + cells_v) + " |")
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", help="directory holding run directories named *cdt* and *epsd2*")
    ap.add_argument("--out", default=None, help="output directory (default: RUNS)")
    ap.add_argument("--every", type=float, default=0.1, help="tabulate a snapshot every this many s (default 0.1)")
    ap.add_argument("--no-plot", action="store_true")
    a = ap.parse_args(argv)
    out = a.out or a.runs
    os.makedirs(out, exist_ok=True)
    series = {}
    for model in ("cdt", "epsd2"):
        ds = sorted(d for d in glob.glob(os.path.join(a.runs, f"*{model}*")) if os.path.isdir(os.path.join(d, "snapshots")))
        if ds:
            series[model] = run_series(ds[0], a.every)
    if not series:
        sys.exit(f"hopper_transient.py: {a.runs}: no run directory named *cdt* or *epsd2* with snapshots")
    json.dump(series, open(os.path.join(out, "hopper_transient.json"), "w"), indent=1)
    lines = ["# The hopper's transient, CDT beside EPSD2 (scripts/hopper_transient.py)", "",
             "Dense front: the end of the 5 mm sections holding at least one layer of spheres from the gate on; "
             "leading edge: 99.9% of the plane's mass lies upstream of it.", ""] + table_lines(series)
    open(os.path.join(out, "hopper_transient.md"), "w").write("\n".join(lines) + "\n")
    if not a.no_plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axs = plt.subplots(1, 3, figsize=(12, 3.5))
        for model, s in series.items():
            t = np.array([r["t_s"] for r in s["rows"]])
            axs[0].plot(t, [1e3 * s["mass_flow_scale"] * r["mass_out_kg"] for r in s["rows"]], label=model.upper())
            p = axs[1].plot(t, [1e3 * r["dense_front_m"] for r in s["rows"]], label=f"{model.upper()} dense front")
            axs[1].plot(t, [1e3 * r["leading_edge_m"] for r in s["rows"]], ls="--", color=p[0].get_color(),
                        label=f"{model.upper()} leading edge")
            axs[2].plot(t, [r["speed_plane_m_s"] or np.nan for r in s["rows"]], label=model.upper())
        axs[0].set_ylabel("mass out, g (full width)")
        axs[1].set_ylabel("x past the gate, mm")
        axs[2].set_ylabel("mean speed on the plane, m/s")
        for ax in axs:
            ax.set_xlabel("t, s")
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "hopper_transient.png"), dpi=120)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
