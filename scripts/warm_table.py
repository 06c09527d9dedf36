#!/usr/bin/python3
"""The warm-started Chapter 3 strip (cases/incline_hightemp/warm_<T>C.toml) against the quick strip
run from the empty plane to steady state (docs/report/incline_long.json).

Each warm run starts from the 23 C strip at steady state with its own temperature's properties
(Tables 3.4-3.5). What it measures: the out- and inflow over windows of its run (full width, g/s),
how its held mass moves, and so whether it reached a steady state of its own within the run; and,
beside them, the 3-seed steady rate of the quick runs and the change against 23 C of both.

Usage:
  scripts/long_run_table.py --window 0.25 --json WARM.json /work/runs/warm/warm_*C
  scripts/warm_table.py WARM.json [--long docs/report/incline_long.json] [--from 0.5]
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_series as rs  # noqa: E402


def window_mean(entry, key, t0, t1):
    """Mean of a run's window rates (g/s, full width) over the windows inside [t0, t1] s."""
    ws = [w[key] for w in entry["windows"] if w["from_s"] >= t0 - 1e-6 and w["to_s"] <= t1 + 1e-3]
    return sum(ws) / len(ws) if ws else None


def held_change(entry, t0, t1):
    """Held mass (g, modelled strip) at the last window ending by t1 minus at the first starting at t0."""
    ws = [w for w in entry["windows"] if w["from_s"] >= t0 - 1e-6 and w["to_s"] <= t1 + 1e-3]
    return (ws[-1]["held_g"] - ws[0]["held_g"]) if len(ws) > 1 else None


def quick_steady(long_runs):
    """{T: [mean, sd, n]} of the quick runs' steady rates (period 0.03 s, 0.2 s bins), as the report's table."""
    by_T = {}
    for k, e in long_runs.items():
        T = rs.case_temperature_C(e["case"])
        if T is not None and rs.same_period(rs.run_period(k, e), rs.DEFAULT_PERIOD_S):
            by_T.setdefault(T, []).append(e["mass_flow"]["bin 0.2 s"]["mass_flow_g_per_s"])
    return {T: rs.mean_sd(v) for T, v in by_T.items()}


def lines(warm, long_runs, t_from=0.5):
    q = quick_steady(long_runs)
    runs = {}
    for k, e in warm.items():
        T = rs.case_temperature_C(e["case"])
        if T is not None:
            runs[T] = e
    if not runs:
        return []
    t_end = {T: e["t_end_s"] for T, e in runs.items()}
    out = {T: window_mean(e, "outflow_g_s", t_from, t_end[T]) for T, e in runs.items()}
    tb = rs.TABLE_3_9
    L = [f"| T, C | run ends, s | wall, min | warm out {t_from:g} s - end, g/s | warm in, g/s | held mass change over it, mg (strip) "
         "| quick steady out (from empty; mean +- sd (n)) | warm - quick | warm change vs warm 23 C | quick change vs 23 C | thesis change |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for T in sorted(runs):
        e = runs[T]
        o, i = out[T], window_mean(e, "inflow_g_s", t_from, t_end[T])
        dh = held_change(e, t_from, t_end[T])
        qs = q.get(T)
        f2 = lambda x: f"{x:.2f}" if x is not None else "-"
        qcell = f"{qs[0]:.2f} +- {qs[1]:.2f} ({qs[2]})" if qs and qs[1] is not None else (f"{qs[0]:.2f} ({qs[2]})" if qs else "-")
        diff = f"{100 * (o / qs[0] - 1):+.1f}%" if qs and o is not None else "-"
        wch = "-" if T == 23 or 23 not in out or out[23] is None else f"{100 * (o / out[23] - 1):+.1f}%"
        qch = "-" if T == 23 or not qs or 23 not in q else f"{100 * (qs[0] / q[23][0] - 1):+.1f}%"
        tch = "-" if T == 23 else f"{100 * (tb[T][0] / tb[23][0] - 1):+.1f}%"
        wall = f"{e['wall_s'] / 60:.1f}" if e.get("wall_s") else "-"
        L.append(f"| {T} | {e['t_end_s']:.2f} | {wall} | {f2(o)} | {f2(i)} | {('%+.0f' % (1e3 * dh)) if dh is not None else '-'} | {qcell} | "
                 f"{diff} | {wch} | {qch} | {tch} |")
    return L


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("warm", help="scripts/long_run_table.py's JSON of the warm runs")
    ap.add_argument("--long", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "report", "incline_long.json"))
    ap.add_argument("--from", dest="t_from", type=float, default=0.5, help="window start, s (default 0.5)")
    a = ap.parse_args(argv)
    print("\n".join(lines(json.load(open(a.warm)), json.load(open(a.long)), a.t_from)))


if __name__ == "__main__":
    main()
