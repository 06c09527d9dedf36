#!/usr/bin/python3
"""The side-wall check of Table 2.3 (docs/cases/sensitivity.md, "Session 33"): how far friction on
side walls slows the quick flow, from runs of cases/sensitivity/check_walls_W<mm>_<variant>.toml
(the quick case walled at y = 0 and y = W instead of periodic) beside runs of the periodic quick case.

  wall_check.py RUN [RUN ...] [--roi-mm 35 65] [--from-s T0 [T0 ...]] [--to-s T1 [T1 ...]]
                [--wall-edges-mm 0 0.5 1 2 4]
                [--about TEXT] [--json OUT]

For each run: V, Table 2.3's observable (the mean over the snapshots at T0 <= t <= T1 (s) of each
snapshot's mean speed (m/s) of the particles with centres in x in [x0, x1] (mm), the estimator of
run_series.roi_series); V over the first and the second half of the window (a walled strip that
is still slowing shows here); the mean number of particles in the region (the bed thickens as the
flow slows at the same feed); and, for a walled run, V in bins of the distance (mm) from the nearer
side wall, min(y, W - y), W the strip's width from the case (domain.hi_m[1] - lo_m[1]). A periodic
run has no walls and gets no profile. A variant's row gets its change against the control row of
the same width, walls and window (table_lines). --json writes the rows; the report's Table 2.3
section prints them from docs/report/sensitivity_check_walls.json.
"""
import argparse, glob, json, os, sys
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sensitivity_length import variant_of, window_profile  # noqa: E402


def wall_distance(y, width):
    """Distance (m) of each y (m) from the nearer of the walls at 0 and WIDTH (m)."""
    y = np.asarray(y, float)
    return np.minimum(y, width - y)


def window_stats(snapshots, x0, x1, t0, width=None, edges=None, t1=None):
    """From [(t s, position (n, 3) m, speed (n,) m/s)]: {"V_m_s", "V_first_half_m_s",
    "V_second_half_m_s", "n_in_roi", "snapshots", "profile_m_s" (or None)} over the snapshots with
    t0 <= t (<= t1 when t1 is given) whose region x in [x0, x1] (m, inclusive as run_series.roi_series)
    holds particles. The profile is sensitivity_length.window_profile over those snapshots with the
    distance from the nearer wall in place of x: a mean of each snapshot's bin means, bins EDGES (m)."""
    V, N, P, T = [], [], [], []
    for t, pos, v in snapshots:
        if t < t0 - 1e-9 or (t1 is not None and t > t1 + 1e-9):
            continue
        m = (pos[:, 0] >= x0) & (pos[:, 0] <= x1)
        if not m.any():
            continue
        V.append(float(v[m].mean()))
        N.append(int(m.sum()))
        T.append(t)
        if width is not None and edges is not None:
            P.append((t, wall_distance(pos[m, 1], width), v[m]))
    if not V:
        return None
    h = len(V) // 2
    prof = window_profile(P, edges, -np.inf)[0].tolist() if P else None
    return {"V_m_s": float(np.mean(V)), "V_first_half_m_s": float(np.mean(V[:h])) if h else None,
            "V_second_half_m_s": float(np.mean(V[h:])), "n_in_roi": float(np.mean(N)), "snapshots": T,
            "profile_m_s": prof}


def read_run(run_dir):
    """(snapshots [(t s, position m, speed m/s)], strip width m, walled (bool), case name). A run
    continued from its final state by a binary before ea0faeb wrote that state's time again as its
    first snapshot; a snapshot at the time of an earlier one is skipped, so it is not counted twice."""
    import h5py, tomllib
    with open(os.path.join(run_dir, "case.toml"), "rb") as f:
        case = tomllib.load(f)
    dom = case.get("domain", {})
    walled = not (dom.get("periodic") or [False, False, False])[1]
    width = float(dom["hi_m"][1]) - float(dom["lo_m"][1])
    snaps = []
    for p in sorted(glob.glob(os.path.join(run_dir, "snapshots", "snap_*.h5"))):
        with h5py.File(p, "r") as h:
            t = float(h.attrs["time_s"])
            if snaps and abs(t - snaps[-1][0]) < 1e-9:
                continue
            snaps.append((t, h["position"][()], np.linalg.norm(h["velocity"][()], axis=1)))
    return snaps, width, walled, case.get("run", {}).get("name", os.path.basename(os.path.normpath(run_dir)))


def table_lines(record):
    """The record's rows (main()'s JSON: {"roi_mm", "wall_edges_mm", "rows": [...]}) as a Markdown
    table. A variant's row gets its paired change, %, against the control row of the same width,
    walls and window (the same seed is the caller's to ensure; the case names say the variant)."""
    rows = record["rows"]
    key = lambda r: (r["width_mm"], r["walled"], r["from_s"])
    ctrl = {key(r): r for r in rows if variant_of(r["case"]) == "control"}
    e = record["wall_edges_mm"]
    out = ["| case | width, mm | window, s | V, m/s | first / second half | particles in ROI | change vs control | V by distance from the wall (" +
           " / ".join(f"{a:g}-{b:g}" for a, b in zip(e[:-1], e[1:])) + " mm), m/s |",
           "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        c = ctrl.get(key(r))
        ch = "" if c is None or c is r else f"{100.0 * (r['V_m_s'] / c['V_m_s'] - 1.0):+.2f}%"
        fh = "-" if r["V_first_half_m_s"] is None else f"{r['V_first_half_m_s']:.4f}"
        pr = "-" if r["profile_m_s"] is None else " / ".join("-" if v is None or not np.isfinite(v) else f"{v:.3f}" for v in r["profile_m_s"])
        out.append(f"| {r['case']} | {r['width_mm']:g}{'' if r['walled'] else ' (periodic)'} | "
                   f"{r['snapshots'][0]:.2f}-{r['snapshots'][-1]:.2f} | {r['V_m_s']:.4f} | {fh} / {r['V_second_half_m_s']:.4f} | "
                   f"{r['n_in_roi']:.0f} | {ch} | {pr} |")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="run directories; one may be given twice with two windows")
    ap.add_argument("--roi-mm", nargs=2, type=float, default=[35.0, 65.0])
    ap.add_argument("--from-s", nargs="+", type=float, default=[0.09], help="window start, s: one for every run, or one per run")
    ap.add_argument("--to-s", nargs="+", type=float, help="window end, s (default: the run's end): one for every run, or one per run")
    ap.add_argument("--wall-edges-mm", nargs="+", type=float, default=[0.0, 0.5, 1.0, 2.0, 4.0])
    ap.add_argument("--about", help="recorded: a note on the runs (their build)")
    ap.add_argument("--json")
    a = ap.parse_args()
    for opt, v in (("--from-s", a.from_s), ("--to-s", a.to_s or [None])):
        if len(v) not in (1, len(a.runs)):
            sys.exit(f"wall_check.py: {opt}: give one time for every run or one per run ({len(a.runs)}), not {len(v)}")
    x0, x1 = a.roi_mm[0] * 1e-3, a.roi_mm[1] * 1e-3
    edges = [e * 1e-3 for e in a.wall_edges_mm]
    out = {"roi_mm": a.roi_mm, "wall_edges_mm": a.wall_edges_mm, "rows": []}
    if a.about:
        out["_about"] = a.about
    for k, r in enumerate(a.runs):
        t0 = a.from_s[k if len(a.from_s) > 1 else 0]
        t1 = (a.to_s or [None])[k if a.to_s and len(a.to_s) > 1 else 0]
        snaps, width, walled, name = read_run(r)
        st = window_stats(snaps, x0, x1, t0, width if walled else None, edges if walled else None, t1)
        if st is None:
            sys.exit(f"wall_check.py: {r}: no snapshot at t >= {t0} s with particles in the region")
        st.update(run=r, case=name, width_mm=round(width * 1e3, 6), walled=walled, from_s=t0)
        out["rows"].append(st)
    print(f"V in x in [{a.roi_mm[0]:g}, {a.roi_mm[1]:g}] mm; profile by distance from the nearer wall")
    print("\n".join(table_lines(out)))
    if a.json:
        json.dump(out, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
