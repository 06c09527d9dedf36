#!/usr/bin/python3
"""Chapter 3 quick-strip runs taken past 2.5 s (docs/cases/incline_hightemp.md, "Session 10"):
per 0.5 s window the full-width inflow and outflow (g/s, from timeseries.csv's mass_in_kg and
mass_out_kg times the run's output.mass_flow_scale) and the mass held on the strip (g), then
`gransol mass-flow` with the default steady test (0.04 s bins) and with 0.2 s bins.

Usage: scripts/long_run_table.py [--gransol build/gransol] [--json OUT.json] [--until T] DIR [DIR ...]
(--until T adds the rates over the second half of 0-T s with no steady test, the window of the
2.5 s seed runs of sessions 5-7, so that longer runs compare on it)
"""
import argparse, json, os, subprocess, sys, tomllib
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_series import FORMS_BEFORE_SESSION_20, rolling_form  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("dirs", nargs="+")
ap.add_argument("--gransol", default="build/gransol")
ap.add_argument("--json")
ap.add_argument("--merge", action="store_true", help="keep the runs already in --json (their directories may be gone) and add these")
ap.add_argument("--window", type=float, default=0.5, help="window of the in/out rates, s")
ap.add_argument("--until", type=float, help="also the rates over the second half of [0, UNTIL] with no steady test "
                "(`gransol mass-flow --until UNTIL --band 0`), the window of the 2.5 s seed runs")
args = ap.parse_args()



def insertion_period(d):
    """The period (s) shared by the run's repeating insertion regions (its case.toml), or None."""
    try:
        with open(os.path.join(d, "case.toml"), "rb") as fh:
            periods = {r["period_s"] for r in tomllib.load(fh).get("insert", []) if "period_s" in r}
    except (OSError, tomllib.TOMLDecodeError):
        return None
    return float(periods.pop()) if len(periods) == 1 else None


out = {}
for d in args.dirs:
    summ = json.load(open(f"{d}/summary.json"))
    scale = summ["observables"]["mass_flow_scale"]
    r = np.genfromtxt(f"{d}/timeseries.csv", delimiter=",", names=True)
    t, mi, mo = r["t_s"], r["mass_in_kg"], r["mass_out_kg"]
    rows = []
    for a in np.arange(0.0, t[-1] - 1e-6, args.window):
        i0 = np.searchsorted(t, a - 1e-9)
        i1 = min(np.searchsorted(t, a + args.window - 1e-9), len(t) - 1)
        dt = t[i1] - t[i0]
        rows.append({"from_s": round(float(a), 6), "to_s": round(float(t[i1]), 6),
                     "inflow_g_s": float((mi[i1] - mi[i0]) / dt * 1e3 * scale),
                     "outflow_g_s": float((mo[i1] - mo[i0]) / dt * 1e3 * scale),
                     "held_g": float((mi[i1] - mo[i1]) * 1e3), "particles": int(r["particles"][i1])})
    mf = {}
    forms = [("bin 0.04 s", []), ("bin 0.2 s", ["--bin", "0.2"])]
    if args.until:
        forms.append((f"second half of 0-{args.until:g} s", ["--until", str(args.until), "--band", "0"]))
    for label, extra in forms:
        mf[label] = json.loads(subprocess.run([args.gransol, "mass-flow", d] + extra, check=True,
                                              capture_output=True, text=True).stdout)
    out[d] = {"case": summ["case"], "t_end_s": summ["observables"]["t_end_s"], "wall_s": summ["timing_s"]["total"],
              "git_revision": summ["metadata"]["git_revision"], "seed": summ["metadata"].get("seed"),
              "insertion_period_s": insertion_period(d), "windows": rows, "mass_flow": mf,
              **{k: rolling_form(summ["metadata"], k) for k in FORMS_BEFORE_SESSION_20}}
    print(f"\n{d} ({summ['case']}, to {summ['observables']['t_end_s']:.2f} s, {summ['timing_s']['total'] / 60:.1f} min on "
          f"{summ['metadata']['threads']} thread(s), binary {summ['metadata']['git_revision']})\n")
    print("| window, s | inflow, g/s | outflow, g/s | held on the strip, g | particles at its end |")
    print("| --- | --- | --- | --- | --- |")
    for w in rows:
        print(f"| {w['from_s']:.1f}-{w['to_s']:.1f} | {w['inflow_g_s']:.2f} | {w['outflow_g_s']:.2f} | {w['held_g']:.3f} | {w['particles']} |")
    print()
    for label, m in mf.items():
        ts = m.get("t_steady_s")
        print(f"- `gransol mass-flow` ({label}): mass flow {m['mass_flow_g_per_s']:.2f} g/s over {m['mass_flow_window_from_s']:.2f} s to the end, "
              f"inflow {m['mass_inflow_g_per_s']:.2f} g/s, inlet-outlet difference {m['inlet_outlet_diff_pct']:+.1f}%, "
              + (f"steady from {ts:.2f} s" if ts is not None else "no steady onset found"))
if args.json:
    if args.merge:
        try:
            out = {**json.load(open(args.json)), **out}
        except FileNotFoundError:
            pass
    json.dump(out, open(args.json, "w"), indent=1)
