#!/usr/bin/python3
"""Mass-out and inflow rates of runs over fixed time windows, and their mean and spread over seeds.

The steady rate of Table 3.9 (`gransol mass-flow`, Eq. 3.11) needs a steady onset, which a slow
800 C run may not reach in its duration; comparing two geometries then needs the same window in
both. This script gives that window rate, as docs/cases/incline_hightemp.md ("check_spread")
reports it:

    rate over [t0, t1] = (m(t1) - m(t0)) / (t1 - t0) x mass_flow_scale

for the cumulative mass out (`mass_out_kg`) and in (`mass_in_kg`) of each run's timeseries.csv,
m(t) interpolated linearly between rows, scaled to the full width by the case's
`output.mass_flow_scale` (the thesis's "times two", Table 3.9, and the strip's width ratio).

Runs sharing a case name (`run.name`) and insertion period are one group; its rows are the seeds
(`run.seed`, 1 if the case does not set it). A group of two or more gives mean +- sample sd.
Masses in kg, times in s; the printed tables in g/s (full width).

    window_rates.py RUN_DIR [RUN_DIR ...] [--edges 1.5 2 2.5 3 3.5] [--span 2.5 3.5] [--json FILE]

--edges: the window edges, s (consecutive pairs are the windows; default 1.5 2 2.5 3 3.5);
--span: one longer window, s, for out and in (default the outermost two of the last three edges).
A window beyond a run's last row is an error naming the run and its end time.
"""
import argparse
import json
import math
import os
import sys
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from insertion_fill import InputError, read_columns  # noqa: E402  (one reader of timeseries.csv)


def read_series(path):
    """times (s), cumulative mass in and out (kg) from a run's timeseries.csv, times increasing"""
    return read_columns(path, ("t_s", "mass_in_kg", "mass_out_kg"), increasing="t_s")


def interpolate(t, m, at, where):
    """m at time `at` (linear between rows); `where` names the run for the error"""
    # the rows' times carry the step's rounding (3.4999995 s for 3.5 s): an edge within a
    # thousandth of a row interval of the first or last row counts as that row
    tol = 1e-3 * (t[-1] - t[0]) / (len(t) - 1)
    if at < t[0] - tol or at > t[-1] + tol:
        raise InputError(f"{where}: window edge {at} s is outside the run's rows ({t[0]:.4g} to {t[-1]:.4g} s)")
    lo, hi = 0, len(t) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if t[mid] <= at:
            lo = mid
        else:
            hi = mid
    if at >= t[hi]:
        return m[hi]
    if at <= t[lo]:
        return m[lo]
    w = (at - t[lo]) / (t[hi] - t[lo])
    return m[lo] + w * (m[hi] - m[lo])


def rate(t, m, a, b, scale, where):
    """(m(b) - m(a)) / (b - a) x scale, kg/s"""
    if b <= a:
        raise InputError(f"window [{a}, {b}] s is empty")
    return (interpolate(t, m, b, where) - interpolate(t, m, a, where)) / (b - a) * scale


def analyse(run_dir, edges, span):
    case_path = os.path.join(run_dir, "case.toml")
    with open(case_path, "rb") as fh:
        case = tomllib.load(fh)
    ts = os.path.join(run_dir, "timeseries.csv")
    t, m_in, m_out = read_series(ts)
    scale = float(case.get("output", {}).get("mass_flow_scale", 1.0))
    periods = sorted({float(r["period_s"]) for r in case.get("insert", []) if r.get("period_s")})
    return {
        "run": run_dir,
        "case": case.get("run", {}).get("name"),
        "seed": int(case.get("run", {}).get("seed", 1)),
        "period_s": periods,
        "mass_flow_scale": scale,
        "t_end_s": t[-1],
        "windows_s": [[a, b] for a, b in zip(edges, edges[1:])],
        "out_kg_s": [rate(t, m_out, a, b, scale, ts) for a, b in zip(edges, edges[1:])],
        "span_s": list(span),
        "out_span_kg_s": rate(t, m_out, span[0], span[1], scale, ts),
        "in_span_kg_s": rate(t, m_in, span[0], span[1], scale, ts),
    }


def mean_sd(v):
    """(mean, sample sd or None for one value)"""
    m = sum(v) / len(v)
    return m, (math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else None)


def groups(rows):
    """{(case, periods): [rows sorted by seed]}, in first-seen order"""
    out = {}
    for r in rows:
        out.setdefault((r["case"], tuple(r["period_s"])), []).append(r)
    for k in out:
        out[k].sort(key=lambda r: r["seed"])
        seeds = [r["seed"] for r in out[k]]
        if len(set(seeds)) != len(seeds):
            raise InputError(f"case {k[0]}: seed given twice among {[r['run'] for r in out[k]]}")
    return out


def summary(rows):
    """per group: n, seeds, mean and sd of each window's out rate and of the span's out and in"""
    res = []
    for (case, periods), rs in groups(rows).items():
        nwin = len(rs[0]["out_kg_s"])
        res.append({
            "case": case, "period_s": list(periods), "seeds": [r["seed"] for r in rs], "n": len(rs),
            "out_kg_s": [mean_sd([r["out_kg_s"][k] for r in rs]) for k in range(nwin)],
            "out_span_kg_s": mean_sd([r["out_span_kg_s"] for r in rs]),
            "in_span_kg_s": mean_sd([r["in_span_kg_s"] for r in rs]),
        })
    return res


def fmt(ms):
    m, s = ms
    return f"{m * 1e3:.2f}" + (f" +- {s * 1e3:.2f}" if s is not None else "")


def tables(rows, summ):
    w = rows[0]["windows_s"]
    sp = rows[0]["span_s"]
    head = ["run", "seed"] + [f"out {a:g}-{b:g}" for a, b in w] + [f"**out {sp[0]:g}-{sp[1]:g}**", f"in {sp[0]:g}-{sp[1]:g}"]
    lines = ["| " + " | ".join(head) + " |", "| " + " | ".join(["---"] * len(head)) + " |"]
    for r in rows:
        cells = [os.path.basename(os.path.normpath(r["run"])), str(r["seed"])]
        cells += [f"{x * 1e3:.2f}" for x in r["out_kg_s"]]
        cells += [f"**{r['out_span_kg_s'] * 1e3:.2f}**", f"{r['in_span_kg_s'] * 1e3:.2f}"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "| case | period, s | seeds | " + " | ".join(head[2:]) + " |",
              "| " + " | ".join(["---"] * (len(head) + 1)) + " |"]
    for g in summ:
        cells = [g["case"], " ".join(f"{p:g}" for p in g["period_s"]) or "-", ",".join(map(str, g["seeds"]))]
        cells += [fmt(x) for x in g["out_kg_s"]] + [f"**{fmt(g['out_span_kg_s'])}**", fmt(g["in_span_kg_s"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--edges", type=float, nargs="+", default=[1.5, 2.0, 2.5, 3.0, 3.5], help="window edges, s")
    ap.add_argument("--span", type=float, nargs=2, help="one longer window, s (default: the last three edges' outer two)")
    ap.add_argument("--json", help="write rows and group summary to this file")
    a = ap.parse_args(argv)
    try:
        if len(a.edges) < 2 or any(b <= x for x, b in zip(a.edges, a.edges[1:])):
            raise InputError(f"--edges {a.edges}: needs two or more increasing times")
        span = a.span if a.span else ([a.edges[-3], a.edges[-1]] if len(a.edges) >= 3 else a.edges[-2:])
        rows = [analyse(d, a.edges, span) for d in a.runs]
        summ = summary(rows)
    except (InputError, OSError, KeyError, ValueError, tomllib.TOMLDecodeError) as e:
        print(f"window_rates.py: error: {e}", file=sys.stderr)
        return 2
    print(tables(rows, summ))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump({"rows": rows, "groups": summ}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
