#!/usr/bin/python3
"""Table 2.3 quick case against a stiffer one (issue 5: "a check, run once and recorded, of how far
its observables sit from a less-reduced run"). The quick case softens E by 1000 (cases/sensitivity);
the check runs the same seed with E softened by 100 or 10 only, at the same fraction of the
Rayleigh time (dt 1.25 us x sqrt(1/10) = 0.395 us at E/100, 0.125 us at E/10), and compares the
observable of report_thesis.py (mean speed in x 35-65 mm over the snapshots from 0.09 s) with the quick runs' per-seed values recorded in
docs/report/sensitivity_quick_before_history_fix.json: the check's runs and those quick runs
are both of the build before the contact-history fix of session 28, so the comparison is like for like.

Runs: gransol run cases/sensitivity/quick_<variant>.toml --out DIR/check_E100_<variant>_s1
      --set materials.E_scale=0.01 --set run.dt_s=3.95e-7
      (E/10: DIR/check_E10_<variant>_s1, materials.E_scale=0.1, run.dt_s=1.25e-7)
Usage: scripts/check_sensitivity_stiffness.py DIR [--reference JSON] [--out JSON]
"""
import argparse, glob, json, os, re, sys
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_series import roi_series, stiffness_check_lines  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("runs", help="directory holding check_E<k>_<variant>_s<seed> runs (E divided by k)")
ap.add_argument("--reference", default="docs/report/sensitivity_quick_before_history_fix.json")
ap.add_argument("--out", default="docs/report/sensitivity_check_E100.json")
ap.add_argument("--roi", type=float, nargs=2, default=[0.035, 0.065], help="region of interest in x, m")
ap.add_argument("--from", dest="t0", type=float, default=0.09, help="start of the averaging window, s")
args = ap.parse_args()

ref = json.load(open(args.reference))
rows, out = [], {}
for d in sorted(glob.glob(os.path.join(args.runs, "check_E*_*_s*"))):
    m = re.fullmatch(r"check_E(\d+)_(.+)_s(\d+)", os.path.basename(d))
    summ = os.path.join(d, "summary.json")
    if not m or not (os.path.exists(summ) and json.load(open(summ)).get("status") == "completed"):
        print(f"skipped (not a completed check_E<k>_<variant>_s<seed> run): {d}")
        continue
    k, name, seed = int(m.group(1)), m.group(2), m.group(3)
    win = [v for t, v in roi_series(d, *args.roi) if t >= args.t0 - 1e-9]
    V = float(np.nanmean(win))
    Vq = ref.get(name, {}).get("per_seed_V_m_s", {}).get(seed)
    out[f"E/{k} {name}_s{seed}"] = {"E_divided_by": k, "variant": name, "seed": int(seed), "V_m_s": V, "V_quick_E1000_m_s": Vq,
                                    "diff_pct": 100 * (V / Vq - 1) if Vq else None, "snapshots": len(win)}
    rows.append((k, name, seed, V, Vq))
ctrl = {(k, s): V for k, n, s, V, _ in rows if n == "control"}
ctrl_q = {s: Vq for k, n, s, _, Vq in rows if n == "control"}
for k, n, s, V, Vq in rows:
    if n != "control" and (k, s) in ctrl and Vq and ctrl_q.get(s):
        e = out[f"E/{k} {n}_s{s}"]
        e["change_vs_control_pct"] = 100 * (V / ctrl[(k, s)] - 1)
        e["change_vs_control_quick_pct"] = 100 * (Vq / ctrl_q[s] - 1)
json.dump(out, open(args.out, "w"), indent=1)
print("\n".join(stiffness_check_lines(out)))
