#!/usr/bin/python3
"""The side-wall check of Table 2.3 (docs/cases/sensitivity.md, "Session 33"): how far friction on
side walls slows the quick flow, from runs of cases/sensitivity/check_walls_W<mm>_<variant>.toml
(the quick case walled at y = 0 and y = W instead of periodic) beside runs of the periodic quick case.

  wall_check.py RUN [RUN ...] [--roi-mm 35 65] [--from-s 0.09] [--halves] [--wall-edges-mm 0 0.5 1 2 4]
                [--json OUT]

For each run: V, Table 2.3's observable (the mean over the snapshots at t >= T0 (s) of each
snapshot's mean speed (m/s) of the particles with centres in x in [x0, x1] (mm), the estimator of
run_series.roi_series); V over the first and the second half of the window (a walled strip that
is still slowing shows here); the mean number of particles in the region (the bed thickens as the
flow slows at the same feed); and, for a walled run, V in bins of the distance (mm) from the nearer
side wall, min(y, W - y), W the strip's width from the case (domain.hi_m[1]). A periodic run has no
walls and gets no profile.
"""
import argparse, glob, json, os, sys
import numpy as np


def wall_distance(y, width):
    """Distance (m) of each y (m) from the nearer of the walls at 0 and WIDTH (m)."""
    y = np.asarray(y, float)
    return np.minimum(y, width - y)


def profile(dist, speed, edges):
    """Mean speed (m/s) per bin [edges[i], edges[i+1]) (m) of distance, nan where a bin is empty."""
    dist, speed = np.asarray(dist, float), np.asarray(speed, float)
    idx = np.searchsorted(np.asarray(edges, float), dist, side="right") - 1
    ok = (idx >= 0) & (idx < len(edges) - 1)
    n = np.bincount(idx[ok], minlength=len(edges) - 1).astype(float)
    s = np.bincount(idx[ok], weights=speed[ok], minlength=len(edges) - 1)
    return np.where(n > 0, s / np.maximum(n, 1.0), np.nan)


def window_stats(snapshots, x0, x1, t0, width=None, edges=None):
    """From [(t s, position (n, 3) m, speed (n,) m/s)]: {"V_m_s", "V_first_half_m_s",
    "V_second_half_m_s", "n_in_roi", "snapshots", "profile_m_s" (or None)} over the snapshots with
    t >= t0 whose region x in [x0, x1] (m, inclusive as run_series.roi_series) holds particles. The
    profile is the mean over those snapshots of each one's profile() by distance from the walls."""
    V, N, P, T = [], [], [], []
    for t, pos, v in snapshots:
        if t < t0 - 1e-9:
            continue
        m = (pos[:, 0] >= x0) & (pos[:, 0] <= x1)
        if not m.any():
            continue
        V.append(float(v[m].mean()))
        N.append(int(m.sum()))
        T.append(t)
        if width is not None and edges is not None:
            P.append(profile(wall_distance(pos[m, 1], width), v[m], edges))
    if not V:
        return None
    h = len(V) // 2
    import warnings
    with warnings.catch_warnings():  # a distance bin empty in every snapshot stays nan
        warnings.simplefilter("ignore", RuntimeWarning)
        prof = np.nanmean(np.array(P), axis=0).tolist() if P else None
    return {"V_m_s": float(np.mean(V)), "V_first_half_m_s": float(np.mean(V[:h])) if h else None,
            "V_second_half_m_s": float(np.mean(V[h:])), "n_in_roi": float(np.mean(N)), "snapshots": T,
            "profile_m_s": prof}


def read_run(run_dir):
    """(snapshots [(t s, position m, speed m/s)], width m or None if periodic in y, case name). A run
    continued from its final state writes that state's time again as its first snapshot; a snapshot
    at the time of an earlier one is skipped, so it is not counted twice."""
    import h5py, tomllib
    with open(os.path.join(run_dir, "case.toml"), "rb") as f:
        case = tomllib.load(f)
    dom = case.get("domain", {})
    walled = not (dom.get("periodic") or [False, False, False])[1]
    width = float(dom["hi_m"][1]) - float(dom["lo_m"][1]) if walled else None
    snaps = []
    for p in sorted(glob.glob(os.path.join(run_dir, "snapshots", "snap_*.h5"))):
        with h5py.File(p, "r") as h:
            t = float(h.attrs["time_s"])
            if snaps and abs(t - snaps[-1][0]) < 1e-9:
                continue
            snaps.append((t, h["position"][()], np.linalg.norm(h["velocity"][()], axis=1)))
    return snaps, width, case.get("run", {}).get("name", os.path.basename(os.path.normpath(run_dir)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--roi-mm", nargs=2, type=float, default=[35.0, 65.0])
    ap.add_argument("--from-s", type=float, default=0.09)
    ap.add_argument("--wall-edges-mm", nargs="+", type=float, default=[0.0, 0.5, 1.0, 2.0, 4.0])
    ap.add_argument("--json")
    a = ap.parse_args()
    x0, x1 = a.roi_mm[0] * 1e-3, a.roi_mm[1] * 1e-3
    edges = [e * 1e-3 for e in a.wall_edges_mm]
    out = {"roi_mm": a.roi_mm, "from_s": a.from_s, "wall_edges_mm": a.wall_edges_mm, "runs": {}}
    print(f"V in x in [{a.roi_mm[0]:g}, {a.roi_mm[1]:g}] mm from t = {a.from_s:g} s; profile by distance from the nearer "
          f"wall, bins {a.wall_edges_mm} mm")
    print("| run | width, mm | V, m/s | first half | second half | particles in ROI | window, s | V by wall distance, m/s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in a.runs:
        snaps, width, name = read_run(r)
        st = window_stats(snaps, x0, x1, a.from_s, width, edges if width else None)
        if st is None:
            sys.exit(f"wall_check.py: {r}: no snapshot at t >= {a.from_s} s with particles in the region")
        st.update(width_mm=width * 1e3 if width else None, case=name)
        out["runs"][r] = st
        fh = "" if st["V_first_half_m_s"] is None else f"{st['V_first_half_m_s']:.4f}"
        pr = "" if st["profile_m_s"] is None else ", ".join("-" if not np.isfinite(v) else f"{v:.3f}" for v in st["profile_m_s"])
        print(f"| {name} ({os.path.basename(os.path.normpath(r))}) | {'periodic 4' if width is None else format(width * 1e3, 'g')} | "
              f"{st['V_m_s']:.4f} | {fh} | {st['V_second_half_m_s']:.4f} | {st['n_in_roi']:.0f} | "
              f"{st['snapshots'][0]:.2f}-{st['snapshots'][-1]:.2f} | {pr} |")
    if a.json:
        json.dump(out, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
