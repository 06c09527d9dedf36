#!/usr/bin/python3
"""Table 2.3's observable along the plane: how the sensitivity to a property grows with the distance
from the inlet, on a run of the quick case with the plane made longer (docs/cases/sensitivity.md,
"Session 32").

The quick study measures V (thesis section 2.3.3: the mean speed of the particles in the region of
interest) 35-65 mm from its inlet box, 50-60 ms after the particles enter; the thesis's plane is
410 mm long. If the quick changes are small because the properties act for too short a time
(docs/cases/sensitivity.md, "Why"), the paired change V(variant) / V(control) - 1 must grow
along the plane. This script measures it bin by bin:

  sensitivity_length.py CONTROL_RUN VARIANT_RUN [--edges-mm 0 10 20 ...] [--from-s T0]
                        [--roi-mm 35 65 200 300] [--json OUT] [--png OUT]

For each bin [x_a, x_b) (m) it takes, in every snapshot at t >= T0 (s), the mean speed (m/s) of the
particles whose centres lie in it, and averages those means over the snapshots: the same estimator as
the report's V (run_series.roi_series: a mean over snapshots of the per-snapshot means). The two runs
must share the seed, so the change is paired as in Table 2.3. The ROI pairs (mm) get the same
numbers plus each snapshot's value, so a drift inside the window shows. With --png it draws V(x) for
both runs and the change against x.
"""
import argparse, glob, json, os, sys
import numpy as np


def bin_mean_speed(x, speed, edges):
    """(mean speed per bin, count per bin) of the particles at positions x (m) with speeds (m/s),
    bins [edges[i], edges[i+1]) (m); nan where a bin is empty."""
    x, speed, edges = np.asarray(x, float), np.asarray(speed, float), np.asarray(edges, float)
    idx = np.searchsorted(edges, x, side="right") - 1
    ok = (idx >= 0) & (idx < len(edges) - 1)
    n = np.bincount(idx[ok], minlength=len(edges) - 1).astype(float)
    s = np.bincount(idx[ok], weights=speed[ok], minlength=len(edges) - 1)
    return np.where(n > 0, s / np.maximum(n, 1.0), np.nan), n


def window_profile(snapshots, edges, t0):
    """Mean over the snapshots (t s, x m, speed m/s) with t >= t0 of bin_mean_speed's per-bin means,
    the snapshots used, and the per-snapshot means (rows) for the drift check. A bin empty in some
    snapshot is averaged over the others."""
    rows, times = [], []
    for t, x, v in snapshots:
        if t >= t0 - 1e-9:
            rows.append(bin_mean_speed(x, v, edges)[0])
            times.append(t)
    if not rows:
        return np.full(len(edges) - 1, np.nan), [], np.empty((0, len(edges) - 1))
    rows = np.array(rows)
    import warnings
    with warnings.catch_warnings():  # a bin empty in every snapshot is nan, without a warning
        warnings.simplefilter("ignore", RuntimeWarning)
        prof = np.nanmean(rows, axis=0)
    return prof, times, rows


def change_pct(ctrl, var):
    """Paired change per bin, %: 100 (var / ctrl - 1)."""
    ctrl, var = np.asarray(ctrl, float), np.asarray(var, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return 100.0 * (var / ctrl - 1.0)


def read_snapshots(run_dir):
    """[(t s, x m, speed m/s)] for every snapshot of a run directory."""
    import h5py  # only the reader needs it
    out = []
    for f in sorted(glob.glob(os.path.join(run_dir, "snapshots", "snap_*.h5"))):
        with h5py.File(f, "r") as h:
            out.append((float(h.attrs["time_s"]), h["position"][:, 0].copy(),
                        np.linalg.norm(h["velocity"][()], axis=1)))
    return out


def case_name(run_dir):
    """The variant's name (mu_s_minus20, ...) from the run's summary.json case name
    (sensitivity_quick_<variant> or sensitivity_check_walls_W<mm>_<variant>), or the directory's."""
    try:
        name = json.load(open(os.path.join(run_dir, "summary.json")))["case"]
    except (OSError, KeyError, ValueError):
        return os.path.basename(os.path.normpath(run_dir))
    return variant_of(name)


def variant_of(case):
    """The Table 2.3 variant a sensitivity case's name ends in: 'sensitivity_quick_mu_s_minus20' and
    'sensitivity_check_walls_W8_mu_s_minus20' both give 'mu_s_minus20'; other names pass unchanged."""
    import re
    return re.sub(r"^sensitivity_(quick|check_walls_W[0-9]+)_", "", case)


def run_seed(run_dir):
    """The seed a run was made with, from its first snapshot's metadata (None if absent)."""
    import h5py
    files = sorted(glob.glob(os.path.join(run_dir, "snapshots", "snap_*.h5")))
    if not files:
        return None
    with h5py.File(files[0], "r") as h:
        meta = h.attrs.get("metadata")
    try:
        return json.loads(meta).get("seed") if meta is not None else None
    except ValueError:
        return None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("control")
    ap.add_argument("variant")
    ap.add_argument("--edges-mm", type=float, nargs="+", default=None,
                    help="bin edges along x, mm (default: every 10 mm over the plane)")
    ap.add_argument("--from-s", type=float, default=None, help="window start, s (default: the last 0.1 s)")
    ap.add_argument("--roi-mm", type=float, nargs="+", default=[35, 65, 105, 135, 200, 300],
                    help="pairs x0 x1 (mm) reported as Table 2.3's regions")
    ap.add_argument("--plane-length-mm", type=float, help="recorded: the plane's length (outlet x), mm")
    ap.add_argument("--about", help="recorded: a note on the runs (their build), shown in the report")
    ap.add_argument("--json")
    ap.add_argument("--png")
    a = ap.parse_args(argv)
    sc, sv = read_snapshots(a.control), read_snapshots(a.variant)
    if not sc or not sv:
        sys.exit("sensitivity_length.py: a run has no snapshots")
    t_end = min(sc[-1][0], sv[-1][0])
    t0 = a.from_s if a.from_s is not None else t_end - 0.1 + 1e-9
    xmax = max(float(np.max(x)) for _, x, _ in sc[-1:] + sv[-1:])
    edges = np.array(a.edges_mm if a.edges_mm else np.arange(0.0, 1e3 * xmax + 10.0, 10.0)) * 1e-3
    pc, tc, _ = window_profile(sc, edges, t0)
    pv, tv, _ = window_profile(sv, edges, t0)
    ch = change_pct(pc, pv)
    rois = list(zip(a.roi_mm[0::2], a.roi_mm[1::2]))
    rec = {"control": os.path.abspath(a.control), "variant": os.path.abspath(a.variant), "from_s": t0,
           "to_s": t_end, "snapshots": [len(tc), len(tv)], "edges_m": edges.tolist(),
           "V_control_m_s": pc.tolist(), "V_variant_m_s": pv.tolist(), "change_pct": ch.tolist(), "roi": {},
           "variant_name": case_name(a.variant), "seeds": [run_seed(a.control), run_seed(a.variant)]}
    if rec["seeds"][0] != rec["seeds"][1]:
        print(f"warning: the runs' seeds differ ({rec['seeds']}): the change is not paired", file=sys.stderr)
    if a.plane_length_mm:
        rec["plane_length_mm"] = a.plane_length_mm
    if a.about:
        rec["_about"] = a.about
    print(f"window {t0:.3f}-{t_end:.3f} s, {len(tc)} and {len(tv)} snapshots")
    print("| x, mm | V control, m/s | V variant, m/s | change |\n| --- | --- | --- | --- |")
    for i in range(len(edges) - 1):
        if np.isfinite(pc[i]) and np.isfinite(pv[i]):
            print(f"| {edges[i]*1e3:.0f}-{edges[i+1]*1e3:.0f} | {pc[i]:.4f} | {pv[i]:.4f} | {ch[i]:+.2f}% |")
    for x0, x1 in rois:
        e2 = np.array([x0, x1]) * 1e-3
        c, _, rc = window_profile(sc, e2, t0)
        v, _, rv = window_profile(sv, e2, t0)
        key = f"{x0:.0f}-{x1:.0f} mm"
        rec["roi"][key] = {"V_control_m_s": float(c[0]), "V_variant_m_s": float(v[0]),
                           "change_pct": float(change_pct(c, v)[0]),
                           "per_snapshot_control_m_s": rc[:, 0].tolist(), "per_snapshot_variant_m_s": rv[:, 0].tolist()}
        print(f"ROI {key}: control {c[0]:.4f}, variant {v[0]:.4f} m/s, change {change_pct(c, v)[0]:+.2f}%; "
              f"per-snapshot control {np.nanmin(rc):.4f}-{np.nanmax(rc):.4f} m/s")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rec, fh, indent=1)
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        xm = 0.5e3 * (edges[1:] + edges[:-1])
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
        ax1.plot(xm, pc, "o-", ms=3, label="control")
        ax1.plot(xm, pv, "s-", ms=3, label=rec["variant_name"])
        ax1.set_ylabel("mean speed in the bin, m/s")
        ax1.legend()
        ax2.plot(xm, ch, "o-", ms=3, color="k")
        ax2.axhline(0, color="0.6", lw=0.8)
        ax2.set_xlabel("x along the plane, mm")
        ax2.set_ylabel(f"paired change, {rec['variant_name']} against control, %")
        ax1.set_title(f"t {t0:.2f}-{t_end:.2f} s")
        fig.tight_layout()
        fig.savefig(a.png, dpi=120)


if __name__ == "__main__":
    main()
