#!/usr/bin/python3
"""Figure 3.7's form for Chapter 3 strip runs taken to steady state: mass out (full width) against
time, one colour per temperature, one line per seed, and beside each temperature a dashed line of
the thesis's slope, 2 beta_1 of Table 3.9 (its half-width model doubled, section 3.4), drawn
through the seeds' mean mass out at --anchor s. The intercepts are not compared (the strip's plane
is 80 mm long against the thesis's 246.3 mm, and beta_0 is the plane's holdup), so only the
slopes are to be read against each other.

Reads each completed run directory's case.toml (materials.temperature_K, output.mass_flow_scale) and
mass_out.csv (t_s, mass_kg of each particle that left). Writes the PNG and, with --json, the
curves' end points and the seeds' mean rate over [anchor, end] beside 2 beta_1.

    figure3_7.py RUN_DIR [RUN_DIR ...] --out PNG [--anchor 2.5] [--title TEXT] [--json FILE]
"""
import argparse
import csv
import json
import os
import sys
import tomllib

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_series import TABLE_3_9, mass_out_curve  # noqa: E402


def read_run(d):
    with open(os.path.join(d, "case.toml"), "rb") as fh:
        case = tomllib.load(fh)
    T_C = round(float(case["materials"]["temperature_K"]) - 273.15)
    scale = float(case.get("output", {}).get("mass_flow_scale", 1.0))
    t, m_g = mass_out_curve(d, scale)
    ts_rows = list(csv.DictReader(open(os.path.join(d, "timeseries.csv"))))
    t_end = float(ts_rows[-1]["t_s"])
    return T_C, t, m_g, t_end


def mass_at(t, m_g, x):
    """Cumulative mass out at time x (g): the last exit at or before x."""
    k = np.searchsorted(t, x, side="right")
    return float(m_g[k - 1]) if k > 0 else 0.0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--anchor", type=float, default=2.5, help="time, s, at which the thesis's slope lines meet the seeds' mean")
    ap.add_argument("--title", default="")
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    by_T = {}
    for d in a.runs:
        # Only completed runs: a run stopped part-way (checkpointed, to be resumed) would cut every
        # curve of its temperature short. summary.json exists only for a completed run.
        try:
            status = json.load(open(os.path.join(d, "summary.json"))).get("status")
        except (OSError, ValueError):
            status = None
        if status != "completed":
            print(f"figure3_7.py: {d}: not a completed run (no summary.json with status 'completed'), left out", file=sys.stderr)
            continue
        T_C, t, m_g, t_end = read_run(d)
        by_T.setdefault(T_C, []).append((d, t, m_g, t_end))
    if not by_T:
        sys.exit("figure3_7.py: no completed run among the directories given")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.5))
    summary = {}
    for ci, T_C in enumerate(sorted(by_T)):
        runs = by_T[T_C]
        for si, (d, t, m_g, t_end) in enumerate(runs):
            ax.plot(t, m_g, color=f"C{ci}", lw=1.0, alpha=0.9, label=f"{T_C} C ({len(runs)} seed{'' if len(runs) == 1 else 's'})" if si == 0 else None)
        t_stop = min(r[3] for r in runs)
        if a.anchor >= t_stop:
            sys.exit(f"figure3_7.py: --anchor {a.anchor} s is not before the {T_C} C runs' end ({t_stop} s)")
        m0 = float(np.mean([mass_at(t, m_g, a.anchor) for _, t, m_g, _ in runs]))
        m1 = float(np.mean([mass_at(t, m_g, t_stop) for _, t, m_g, _ in runs]))
        rate = (m1 - m0) / (t_stop - a.anchor)
        entry = {"runs": [r[0] for r in runs], "window_s": [a.anchor, t_stop], "mean_rate_g_s": rate}
        if T_C in TABLE_3_9:
            slope = 2 * TABLE_3_9[T_C][0]
            tt = np.array([a.anchor, t_stop])
            ax.plot(tt, m0 + slope * (tt - a.anchor), color=f"C{ci}", ls="--", lw=1.6)
            entry.update(thesis_2beta1_g_s=slope, rate_over_thesis=rate / slope)
        summary[str(T_C)] = entry
    ax.plot([], [], color="k", ls="--", lw=1.6, label="thesis slope, 2 beta_1 (Table 3.9)")
    ax.set_xlabel("t, s")
    ax.set_ylabel("mass out (full width), g")
    if a.title:
        ax.set_title(a.title, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    for T_C, e in summary.items():
        th = f", thesis 2 beta_1 {e['thesis_2beta1_g_s']:.2f} g/s (ratio {e['rate_over_thesis']:.3f})" if "thesis_2beta1_g_s" in e else ""
        print(f"{T_C} C: {len(e['runs'])} run(s), mean rate {e['mean_rate_g_s']:.2f} g/s over {e['window_s'][0]:.2f}-{e['window_s'][1]:.2f} s{th}")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(summary, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
