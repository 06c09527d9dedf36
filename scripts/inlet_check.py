#!/usr/bin/python3
"""The inlet check of Table 2.3 (docs/cases/sensitivity.md, "Session 34"): does the quick study's
answer depend on how the plane is fed? The thesis feeds "an initial mass flow rate of 1.20 kg/s"
as "a continuous stream above the incline" (section 2.3.3) and gives no geometry or speed. Three
inlets, cases/sensitivity/make_cases.py:
  box   the study's own quick case: a box topped up to phi = 0.524 every 10 ms (the flow sets the feed)
  rate  the same box at 1 m/s fed the fixed 1.20 kg/s (scaled to the strip; [[insert]] mass_rate_kg_s)
  drop  the fixed rate from a box 22-30 mm above the plane, falling onto it at 1 m/s, at rest
        along the slope
  raten, dropn  the rate and drop inlets fed a fixed particle-number rate (session 35): the mass
        rate scales as (d_p / 500 um)^3, as an inlet set in particles per second would; the
        control at half the feed (0.60 kg/s), since neither inlet delivers 1.728 x 1.20 kg/s

  inlet_check.py RUN [RUN ...] [--roi-mm 35 65] [--from-s box=0.09 rate=0.09 drop=0.24 raten=0.09 dropn=0.24]
                 [--to-s drop=0.32 dropn=0.32] [--merge RECORD] [--about TEXT] [--json OUT]

--merge RECORD keeps the rows of an earlier record (its --json) beside the new runs' rows, so a
record can grow by a few seeds after the earlier runs' directories are gone (each session's machine
starts empty). A new run replaces the recorded row of the same inlet, variant and seed. The record's
ROI and windows must be the ones given now, since rows read over other windows do not pair.

Each RUN is a completed run directory of quick_<variant>.toml or check_inlet_<inlet>_<variant>.toml
(its case.toml names both; its seed is read from its snapshots). Per run: V, Table 2.3's observable
(wall_check.window_stats: the mean over the snapshots at T0 <= t (<= T1) of the mean speed, m/s, of the
particles with centres in the ROI), the particles in the ROI, and the feed and outflow over the
same window (kg/s, from timeseries.csv, scaled to the thesis's 80 mm width), and what a fixed-rate
inlet still owed at the end (summary.json, kg). Per inlet and variant: V over seeds and the change
against the same inlet's control, paired by seed (sensitivity_report.variant_stats).
"""
import argparse, json, os, re, sys
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_series import TABLE_2_3  # noqa: E402
from sensitivity_length import run_seed  # noqa: E402
from sensitivity_report import variant_stats  # noqa: E402
from wall_check import read_run, window_stats  # noqa: E402
from window_rates import read_series  # noqa: E402

THESIS_WIDTH_M = 0.080  # Table 2.3's plane is 80 mm wide (section 2.3.3)
INLETS = ("box", "rate", "drop", "raten", "dropn")


def inlet_and_variant(case_name):
    """('box' | 'rate' | 'drop' | 'raten' | 'dropn', variant) from a sensitivity case's run name:
    'sensitivity_quick_d_plus20' -> ('box', 'd_plus20'), 'sensitivity_check_inlet_drop_control' ->
    ('drop', 'control'); None for any other case."""
    m = re.fullmatch(r"sensitivity_(?:quick|check_inlet_(raten|rate|dropn|drop))_(\w+)", case_name)
    if not m:
        return None
    return (m.group(1) or "box"), m.group(2)


def window_rate(t, m, t0, t1):
    """(m(t1) - m(t0)) / (t1 - t0) from a cumulative series (s, kg), each end the row nearest it;
    kg/s, None when fewer than two rows lie in the window."""
    t, m = np.asarray(t, float), np.asarray(m, float)
    sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    if sel.sum() < 2:
        return None
    tw, mw = t[sel], m[sel]
    return float((mw[-1] - mw[0]) / (tw[-1] - tw[0]))


def feed_rates(run_dir, t0, t1, width_m):
    """(feed, outflow) over [t0, t1] (s) from RUN/timeseries.csv (window_rates.read_series), kg/s
    scaled from the strip's WIDTH_M (m) to the thesis's 80 mm."""
    t, m_in, m_out = read_series(os.path.join(run_dir, "timeseries.csv"))
    scale = THESIS_WIDTH_M / width_m
    fin, fout = window_rate(t, m_in, t0, t1), window_rate(t, m_out, t0, t1)
    return (None if fin is None else fin * scale), (None if fout is None else fout * scale)


def summarise(rows):
    """{inlet: {variant: {per_seed_V_m_s, V_m_s, change_pct, change_se_pct, feed_kg_s [mean, sd, n],
    thesis_change_pct}}} from main()'s rows; a variant's change is paired by seed with the same
    inlet's control (seeds without a control run are left out of it)."""
    out = {}
    for r in rows:
        out.setdefault(r["inlet"], {}).setdefault(r["variant"], []).append(r)
    res = {}
    for inlet, by_var in out.items():
        ctrl = {r["seed"]: r["V_m_s"] for r in by_var.get("control", [])}
        res[inlet] = {}
        for v, rs in by_var.items():
            V = {r["seed"]: r["V_m_s"] for r in rs}
            st = variant_stats(v, V, ctrl)
            feed = [r["feed_kg_s"] for r in rs if r["feed_kg_s"] is not None]
            st.update(per_seed_V_m_s=V, feed_kg_s=[float(np.mean(feed)), float(np.std(feed, ddof=1)) if len(feed) > 1 else None, len(feed)] if feed else None,
                      n_in_roi=float(np.mean([r["n_in_roi"] for r in rs])),
                      thesis_change_pct=TABLE_2_3[v][1] if v in TABLE_2_3 else None)
            res[inlet][v] = st
    return res


def merge_rows(record, rows, roi_mm, t0s, t1s):
    """RECORD's rows (an earlier --json record, dict) followed by ROWS, a row of ROWS replacing the
    recorded one with the same (inlet, variant, seed). Raises ValueError when the record's ROI
    (mm), --from-s or --to-s (s, per inlet) differ from the ones given, or when two of ROWS share
    an (inlet, variant, seed)."""
    for key, now in (("roi_mm", [float(x) for x in roi_mm]), ("from_s", t0s), ("to_s", t1s)):
        was = record.get(key)
        was = [float(x) for x in was] if key == "roi_mm" and was is not None else was
        if was != now:
            raise ValueError(f"the record's {key} is {was}, the runs are read with {now}: rows over other windows do not pair")
    key = lambda r: (r["inlet"], r["variant"], r["seed"])
    new = {}
    for r in rows:
        if key(r) in new:
            raise ValueError(f"{new[key(r)]['run']} and {r['run']} are both {key(r)}")
        new[key(r)] = r
    return [r for r in record.get("rows", []) if key(r) not in new] + list(rows)


def table_lines(summary):
    """summarise()'s result as a Markdown table, inlets in INLETS order, the control first."""
    def ms(st, f="{:.4f}", pct=False):
        if not st:
            return "-"
        s = (f"{st[0]:+.2f}%" if pct else f.format(st[0]))
        return s + (f" +- {st[1]:.2f}" if pct and st[1] is not None else (f" +- {st[1]:.4f}" if st[1] is not None else "")) + f" ({st[2]})"
    out = ["| inlet | variant | V, m/s (seeds) | paired change (seeds) | thesis change | feed, kg/s for 80 mm | particles in ROI |",
           "| --- | --- | --- | --- | --- | --- | --- |"]
    for inlet in [i for i in INLETS if i in summary] + [i for i in summary if i not in INLETS]:
        by = summary[inlet]
        for v in ["control"] + sorted(k for k in by if k != "control"):
            if v not in by:
                continue
            st = by[v]
            tc = st["thesis_change_pct"]
            out.append(f"| {inlet} | {v} | {ms(st['V_m_s'])} | {'' if v == 'control' else ms(st['change_pct'], pct=True)} | "
                       f"{'' if v == 'control' or tc is None else f'{tc:+.2f}%'} | {ms(st['feed_kg_s'], '{:.3f}')} | {st['n_in_roi']:.0f} |")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--roi-mm", nargs=2, type=float, default=[35.0, 65.0])
    ap.add_argument("--from-s", nargs="+", default=["box=0.09", "rate=0.09", "drop=0.24", "raten=0.09", "dropn=0.24"],
                    help="window start per inlet, INLET=SECONDS")
    ap.add_argument("--to-s", nargs="+", default=[], help="window end per inlet, INLET=SECONDS (default: the run's end)")
    ap.add_argument("--merge", metavar="RECORD", help="keep the rows of this earlier --json record (a new run replaces its seed's row)")
    ap.add_argument("--about", help="recorded: a note on the runs (their build); with --merge, added to the record's note")
    ap.add_argument("--json")
    a = ap.parse_args()
    def per_inlet(opt, items):
        out = {}
        for s in items:
            k, _, v = s.partition("=")
            if k not in INLETS or not v:
                sys.exit(f"inlet_check.py: {opt} {s!r}: give INLET=SECONDS with INLET one of {', '.join(INLETS)}")
            out[k] = float(v)
        return out
    t0s, t1s = per_inlet("--from-s", a.from_s), per_inlet("--to-s", a.to_s)
    x0, x1 = a.roi_mm[0] * 1e-3, a.roi_mm[1] * 1e-3
    record = None
    if a.merge:
        try:
            record = json.load(open(a.merge))
        except (OSError, ValueError) as e:
            sys.exit(f"inlet_check.py: --merge {a.merge}: {e}")
        try:  # the windows are checked before any run is read
            merge_rows(record, [], a.roi_mm, t0s, t1s)
        except ValueError as e:
            sys.exit(f"inlet_check.py: --merge {a.merge}: {e}")
    rows = []
    for r in a.runs:
        summ = os.path.join(r, "summary.json")
        if not os.path.exists(summ) or json.load(open(summ)).get("status") != "completed":
            sys.exit(f"inlet_check.py: {r}: no completed run (summary.json)")
        snaps, width, _, name = read_run(r)
        iv = inlet_and_variant(name)
        if iv is None:
            sys.exit(f"inlet_check.py: {r}: case '{name}' is not a quick or inlet-check sensitivity case")
        inlet, variant = iv
        t0 = t0s.get(inlet)
        if t0 is None:
            sys.exit(f"inlet_check.py: {r}: no --from-s for inlet '{inlet}'")
        st = window_stats(snaps, x0, x1, t0, t1=t1s.get(inlet))
        if st is None:
            sys.exit(f"inlet_check.py: {r}: no snapshot at t >= {t0} s with particles in the region")
        fin, fout = feed_rates(r, st["snapshots"][0], st["snapshots"][-1], width)
        obs = json.load(open(summ)).get("observables", {})
        rows.append(dict(run=r, case=name, inlet=inlet, variant=variant, seed=run_seed(r), from_s=t0,
                         V_m_s=st["V_m_s"], V_first_half_m_s=st["V_first_half_m_s"], V_second_half_m_s=st["V_second_half_m_s"],
                         n_in_roi=st["n_in_roi"], window_s=[st["snapshots"][0], st["snapshots"][-1]],
                         feed_kg_s=fin, outflow_kg_s=fout, mass_behind_kg=obs.get("insert_inlet_stream_mass_behind_kg")))
    if record is not None:
        try:
            rows = merge_rows(record, rows, a.roi_mm, t0s, t1s)
        except ValueError as e:
            sys.exit(f"inlet_check.py: --merge {a.merge}: {e}")
    summary = summarise(rows)
    out = {"roi_mm": a.roi_mm, "from_s": t0s, "to_s": t1s, "rows": rows, "summary": summary}
    about = [x for x in ((record or {}).get("_about"), a.about) if x]
    if about:
        out["_about"] = ". ".join(about)
    print(f"V in x in [{a.roi_mm[0]:g}, {a.roi_mm[1]:g}] mm from " + ", ".join(f"{k} {v:g} s" for k, v in t0s.items())
          + "".join(f"; {k} to {v:g} s" for k, v in t1s.items()))
    print("\n".join(table_lines(summary)))
    for r in rows:
        print(f"  {r['inlet']} {r['variant']} s{r['seed']}: V {r['V_m_s']:.4f} (halves {r['V_first_half_m_s'] or float('nan'):.4f} / "
              f"{r['V_second_half_m_s']:.4f}), feed {r['feed_kg_s'] or float('nan'):.3f}, out {r['outflow_kg_s'] or float('nan'):.3f} kg/s, "
              f"behind {r['mass_behind_kg']}")
    if a.json:
        json.dump(out, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
