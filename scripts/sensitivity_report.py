#!/usr/bin/python3
"""The Table 2.3 part of the thesis report (docs/report/thesis_report.md), built in two steps so it
can be rewritten from its JSON record without the run directories (scripts/update_sensitivity_section.py)
as well as from the runs (scripts/report_thesis.py --sensitivity):

  collect(RUNS, x0, x1, t0)  the runs -> {variant: {"seeds": {seed: V}, "series", "window_sd"}}
  record(sens)               that -> the JSON record (docs/report/sensitivity_quick.json)
  section_lines(rec, ...)    the record -> the section's Markdown lines, from "Runs:" on
  figure(sens, rec, path, t0) the control's ROI speed against time and the changes, as a PNG

Observable (section 2.3.3): V, the mean speed (m/s) of the particles whose centres lie in the region
of interest x in [x0, x1] (m) over the snapshots at t >= t0 (s); the change against the control is
paired by seed (run_series.paired_change_pct). Units: V and its spreads in m/s, changes in per cent.
"""
import json, os, sys
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_series import TABLE_2_3, table_2_3_printed_changes_off, mean_sd, sensitivity_seeds, paired_change_pct, stiffness_check_lines  # noqa: E402

ABOUT_KEY = "_about"  # a record's note on the runs it was made from (not a variant)
SECTION_KEY = "_section"  # a record's {"runs", "roi_m", "from_s", "figure"}: what section_lines needs besides the numbers
SECTION_TITLE = "## Table 2.3: sensitivity of the mean velocity (quick variant)"  # the report's heading of the section


def collect(runs_dir, x0, x1, t0):
    """{variant: {"seeds": {seed: V m/s}, "series": {seed: [(t s, v m/s)]}, "window_sd": {seed: m/s}}}
    for every variant of TABLE_2_3 with a completed run RUNS/quick_<variant>_s<seed>."""
    sens = {}
    for name in TABLE_2_3:
        V, series = sensitivity_seeds(runs_dir, name, x0, x1, t0)
        if V:
            sens[name] = {"seeds": V, "series": series, "window_sd": {
                k: float(np.nanstd([v for t, v in ser if t >= t0 - 1e-9])) for k, ser in series.items()}}
    return sens


def variant_stats(name, V, control):
    """One variant's Table 2.3 numbers from {seed: V m/s} and the control's: V_m_s [mean, sd, n],
    change_pct [mean, sd, n] (paired by seed, %; None for the control) and change_se_pct."""
    ch, se = paired_change_pct(V, control) if name != "control" else (None, None)
    return {"V_m_s": mean_sd(list(V.values())), "change_pct": ch, "change_se_pct": float(se) if se is not None else None}


def record(sens, about=None):
    """The JSON record of collect()'s result: per variant V_m_s [mean, sd, n], change_pct [mean, sd, n]
    (paired, %), change_se_pct, per_seed_V_m_s, window_sd_m_s (the sd of the ROI speed over the
    window's snapshots, per seed) and Table 2.3's thesis_V_m_s and thesis_change_pct."""
    ctrl = sens.get("control", {"seeds": {}})["seeds"]
    rec = {}
    for n, e in sens.items():
        rec[n] = dict(variant_stats(n, e["seeds"], ctrl), per_seed_V_m_s=e["seeds"], window_sd_m_s=e["window_sd"],
                      thesis_V_m_s=TABLE_2_3[n][0], thesis_change_pct=TABLE_2_3[n][1])
    if about:
        rec[ABOUT_KEY] = about
    return rec


def load_record(path):
    """A record as record() writes it, read back from JSON (seeds become ints again)."""
    raw = json.load(open(path))
    rec = {}
    for n, e in raw.items():
        if n not in TABLE_2_3:
            rec[n] = e
            continue
        e = dict(e)
        for k in ("per_seed_V_m_s", "window_sd_m_s"):
            if k in e:
                e[k] = {int(s): v for s, v in e[k].items()}
        rec[n] = e
    return rec


def _pm(st, fmt):
    """mean +- sd (n seeds), or the single value"""
    if st is None:
        return "-"
    m, sd, n = st
    return (fmt.format(m) + (f" +- {fmt.replace('+', '').format(sd)}" if sd is not None else "") + f" ({n})")


def l140_lines(check):
    """The less-reduced check (docs/cases/sensitivity.md): the plane twice as long (140 mm), seed 1,
    control and mu_s - 20%, over its own steady window from 0.16 s, in the quick ROI and one 70 mm
    further down. CHECK: {"<variant> x <x0>-<x1> m": V m/s}, with "quick control seed 1 m/s" (the
    quick control of the same build, to compare the lengths) and an optional _about."""
    chk = {}
    for k, v in check.items():
        if " x " in k and k.endswith(" m"):
            name, roi = k[:-2].split(" x ")
            chk[(name, tuple(float(x) for x in roi.split("-")))] = v
    if len(chk) != 4:
        return []
    rois = sorted({r for _, r in chk})
    lines = ["", "**The quick form against a less-reduced run** (seed 1, the plane 140 mm long instead of 70, t 0.16-0.24 s"
             + (f"; {check[ABOUT_KEY]}" if check.get(ABOUT_KEY) else "") + "):", "",
             "| region of interest | V control, m/s | V mu_s - 20%, m/s | change |", "| --- | --- | --- | --- |"]
    for r in rois:
        c, m_ = chk[("control", r)], chk[("mu_s_minus20", r)]
        lines.append(f"| x in [{r[0]*1e3:.0f}, {r[1]*1e3:.0f}] mm | {c:.4f} | {m_:.4f} | {100 * (m_ / c - 1):+.2f}% |")
    q = check.get("quick control seed 1 m/s")
    if q:
        lines += ["", f"The 70 mm quick control (seed 1) gives V = {q:.4f} m/s in the same region: the longer plane moves it by "
                  f"{100 * (chk[('control', rois[0])] / q - 1):+.2f}%.", ""]
    return lines


LENGTH_CHECK_GLOB = "sensitivity_check_L320*.json"  # the longer-plane checks' records, beside the report


def load_length_checks(out_dir):
    """The longer-plane checks' records in OUT_DIR (LENGTH_CHECK_GLOB, by file name), or None."""
    import glob
    paths = sorted(glob.glob(os.path.join(out_dir, LENGTH_CHECK_GLOB)))
    return [json.load(open(p)) for p in paths] or None


def length_lines(checks, rec=None):
    """The longer-plane checks (docs/cases/sensitivity.md, sessions 32-33) as one table: a row per
    record (as scripts/sensitivity_length.py --json writes it, plus an optional _about), in Table
    2.3's order, with the thesis's change, the quick study's paired change from REC (the section's
    record, or None) and the one-seed paired change in each of the records' regions of x; then the
    largest of each record's binned changes, with where it lies. Changes in per cent, x in mm."""
    checks = [c for c in (checks or []) if c.get("roi")]
    if not checks:
        return []
    order = list(TABLE_2_3)
    checks.sort(key=lambda c: order.index(c.get("variant_name")) if c.get("variant_name") in order else len(order))
    regions = sorted({k for c in checks for k in c["roi"]}, key=lambda k: tuple(float(x) for x in k[:-3].split("-")))
    lengths = sorted({format(c["plane_length_mm"], ".0f") for c in checks if c.get("plane_length_mm")})
    abouts = sorted({c[ABOUT_KEY] for c in checks if c.get(ABOUT_KEY)})
    windows = sorted({f"{c['from_s']:.2f}-{c['to_s']:.2f} s" for c in checks})
    lines = ["", f"**Along a longer plane** ({'the plane ' + ' and '.join(lengths) + ' mm long instead of 70; ' if lengths else ''}"
             f"t {', '.join(windows)}" + (f"; {'; '.join(abouts)}" if abouts else "") + "). One seed per row; "
             "each change is paired with the control of the same seed and plane:", "",
             "| variant | seed | thesis change | quick paired change | " + " | ".join(
                 "x in [{}, {}] mm".format(*k[:-3].split("-")) for k in regions) + " |",
             "| --- | --- | --- | --- | " + " | ".join("---" for _ in regions) + " |"]
    notes = []
    for c in checks:
        name = c.get("variant_name", "?")
        th = TABLE_2_3.get(name)
        q = (rec or {}).get(name, {}).get("change_pct")
        cells = [f"{c['roi'][k]['change_pct']:+.2f}%" if k in c["roi"] else "" for k in regions]
        lines.append(f"| {name} | {(c.get('seeds') or ['?'])[0]} | {format(th[1], '+.2f') + '%' if th else ''} | "
                     f"{format(q[0], '+.2f') + '% +- ' + format(q[1], '.2f') if q else ''} | " + " | ".join(cells) + " |")
        ch = np.array([np.nan if v is None else v for v in c.get("change_pct", [])], dtype=float)
        if len(ch) and np.isfinite(ch).any():
            i = int(np.nanargmax(np.abs(ch)))
            e = c["edges_m"]
            notes.append(f"{name} {ch[i]:+.2f}% in x in [{e[i]*1e3:.0f}, {e[i+1]*1e3:.0f}] mm (of {len(ch)} bins)")
    if notes:
        lines += ["", "Largest binned change: " + "; ".join(notes) + "."]
    return lines + [""]


WALLS_CHECK = "sensitivity_check_walls.json"  # the side-wall check's record (scripts/wall_check.py --json), beside the report


def load_check(out_dir, name):
    """A check's record NAME (WALLS_CHECK, INLET_CHECK, LIGGGHTS_CHECK) in OUT_DIR, or None."""
    p = os.path.join(out_dir, name)
    return json.load(open(p)) if os.path.exists(p) else None


def walls_lines(record):
    """The side-wall check (docs/cases/sensitivity.md, session 33) from its record, as
    scripts/wall_check.py --json writes it: the quick ROI's V on walled and periodic strips, with each
    variant's change against its control, and V by distance from the nearer wall."""
    if not record or not record.get("rows"):
        return []
    from wall_check import table_lines
    roi = record.get("roi_mm", [35, 65])
    return ["", f"**Between side walls** (the quick case walled at the sides instead of periodic in y; V in x in "
            f"[{roi[0]:g}, {roi[1]:g}] mm; one seed" + (f"; {record[ABOUT_KEY]}" if record.get(ABOUT_KEY) else "") + "):", ""] + \
        table_lines(record) + [""]


INLET_CHECK = "sensitivity_check_inlet.json"  # the inlet check's record (scripts/inlet_check.py --json), beside the report


def number_rate_note(summary):
    """The heading's words for the number-rate inlets (raten, dropn) of an inlet_check summary, with
    their controls' feeds as recorded (kg/s for 80 mm); empty without them."""
    feeds = {k: summary[k]["control"]["feed_kg_s"][0] for k in ("raten", "dropn")
             if k in summary and (summary[k].get("control") or {}).get("feed_kg_s")}
    if not feeds:
        return ""
    return ("; " + " and ".join(f"'{k}'" for k in feeds) + ": fed a fixed particle-number rate, so the mass rate scales as "
            "d_p^3, the control's feed " + ", ".join(f"{v:.2f} kg/s ({k})" for k, v in feeds.items()))


def inlet_lines(record):
    """The inlet check (docs/cases/sensitivity.md, session 34) from its record, as
    scripts/inlet_check.py --json writes it: per inlet (box, fixed-rate box, falling stream) and
    variant, the quick ROI's V over seeds, the change paired with that inlet's control, the feed."""
    if not record or not record.get("summary"):
        return []
    from inlet_check import table_lines
    roi = record.get("roi_mm", [35, 65])
    to = record.get("to_s", {})
    win = ", ".join(f"{k} from {v:g}" + (f" to {to[k]:g}" if k in to else "") + " s" for k, v in record.get("from_s", {}).items())
    return ["", f"**Other inlets** (the quick case fed at the fixed 1.20 kg/s (scaled to the strip) from the same box, "
            f"'rate', or from a stream falling onto the plane, 'drop'"
            + number_rate_note(record["summary"]) + f"; V in x in [{roi[0]:g}, {roi[1]:g}] mm; windows {win}"
            + (f"; {record[ABOUT_KEY]}" if record.get(ABOUT_KEY) else "") + "):", ""] + table_lines(record["summary"]) + [""]


LIGGGHTS_CHECK = "sensitivity_check_liggghts.json"  # the LIGGGHTS runs' record (scripts/liggghts_sensitivity.py --analyse --json)


def liggghts_lines(record):
    """The quick strip run in LIGGGHTS 3.8 (docs/cases/sensitivity.md, session 34), from the record
    scripts/liggghts_sensitivity.py --analyse --json writes (and, under "more", records of other
    windows by name, e.g. the falling-stream runs from 0.24 s): per run V, the feed it delivered
    beside the one asked, the particles in the ROI, and each variant's change against the LIGGGHTS
    control of the same inlet and seed, with Table 2.3's change."""
    if not record or not record.get("rows"):
        return []
    from inlet_check import inlet_and_variant, INLETS
    rows = []
    for r in record["rows"] + [x for v in record.get("more", {}).values() for x in v.get("rows", [])]:
        iv = inlet_and_variant(r["case"])
        rows.append(dict(r, inlet=iv[0] if iv else "-", variant=iv[1] if iv else r["case"]))
    ctrl = {(r["inlet"], r["seed"]): r["V_m_s"] for r in rows if r["variant"] == "control"}
    roi = record.get("roi_mm", [35, 65])
    more = "".join(f"; {k}: from {v.get('from_s', 0.09):g} s" for k, v in record.get("more", {}).items())
    out = ["", f"**In LIGGGHTS 3.8** (the fixed-rate quick cases, check_inlet_*, run by scripts/liggghts_sensitivity.py; "
           f"V in x in [{roi[0]:g}, {roi[1]:g}] mm from {record.get('from_s', 0.09):g} s{more}):", "",
           "| inlet | variant | seed | V, m/s | change vs LIGGGHTS control, same inlet and seed | thesis change | feed delivered / asked, kg/s for 80 mm | particles in ROI |",
           "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    order = {k: i for i, k in enumerate(INLETS)}
    for r in sorted(rows, key=lambda r: (order.get(r["inlet"], len(order)), r["variant"] != "control", r["variant"], r["seed"])):
        c = ctrl.get((r["inlet"], r["seed"]))
        ch = "" if r["variant"] == "control" or not c else f"{100.0 * (r['V_m_s'] / c - 1.0):+.2f}%"
        tc = TABLE_2_3.get(r["variant"], (None, None))[1] if r["variant"] != "control" else None
        feed = "-" if r.get("feed_kg_s") is None else f"{r['feed_kg_s']:.3f}"
        asked = "-" if r.get("requested_feed_kg_s") is None else f"{r['requested_feed_kg_s']:.3f}"
        out.append(f"| {r['inlet']} | {r['variant']} | {r['seed']} | {r['V_m_s']:.4f} | {ch} | {'' if tc is None else f'{tc:+.2f}%'} | "
                   f"{feed} / {asked} | {r['n_in_roi']:.0f} |")
    return out + [""]


def section_lines(rec, runs_label, x0, x1, t0, l140=None, e100=None, figure_name=None, length=None, walls=None, inlet=None,
                  liggghts=None):
    """The section's lines after its heading, from the record REC (record() or load_record()), the
    runs' directory as shown, the ROI (m) and window start (s), the L140 and E100 check records (or
    None), the figure's file name (or None), the longer-plane checks' records (a list, or None) and
    the side-wall, inlet and LIGGGHTS checks' records (or None)."""
    ctrl = rec.get("control", {}).get("per_seed_V_m_s", {})
    lines = [f"Runs: `{runs_label}` (cases/sensitivity/quick_*.toml, seeds " +
             ", ".join(str(k) for k in sorted(ctrl)) + "). Observable: mean speed of the particles with centres in "
             f"x in [{x0*1e3:.0f}, {x1*1e3:.0f}] mm over the snapshots (every 0.01 s) from t = {t0} s to "
             "the run's end. 'paired change' is the mean +- sd over seeds of V(variant, seed) / V(control, seed) - 1 "
             "(variant and control share the seed's insertion draws); 'SE' is that sd / sqrt(n)."
             + (f" {rec[ABOUT_KEY]}" if rec.get(ABOUT_KEY) else ""), "",
             "| variant | thesis V, m/s | thesis change | gransol V, m/s | gransol paired change | SE | change / SE |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for name, (tv, tc) in TABLE_2_3.items():
        if name not in rec:
            lines.append(f"| {name} | {tv:.3f} | {tc:+.2f}% | not run | | | |")
            continue
        e = rec[name]
        ch, se = e.get("change_pct"), e.get("change_se_pct")
        if se is not None:
            cells = f"{ch[0]:+.2f}% +- {ch[1]:.2f} ({ch[2]}) | {se:.2f} | {ch[0] / se:+.1f}"
        elif ch:
            cells = f"{ch[0]:+.2f}% (1) | | "
        else:
            cells = "- | | "
        lines.append(f"| {name} | {tv:.3f} | {tc:+.2f}% | {_pm(e['V_m_s'], '{:.3f}')} | {cells} |")
    # The thesis's findings, tested on these numbers (not asserted): which variable moves V most,
    # and whether E, nu and e each move it by less than about 1.2%.
    swing = {}
    for k in ("E", "nu", "mu_s", "e", "d"):
        cs = [rec.get(f"{k}_{t}", {}).get("change_pct") for t in ("plus20", "minus20")]
        if all(cs):
            swing[k] = max(abs(c[0]) for c in cs)
    if swing:
        order = sorted(swing, key=lambda k: -swing[k])
        th_swing = {k: max(abs(TABLE_2_3[f"{k}_plus20"][1]), abs(TABLE_2_3[f"{k}_minus20"][1])) for k in swing}
        lines += ["", "Largest |change| of either +-20% variant, by property (gransol; thesis in brackets): " +
                  ", ".join(f"{k} {swing[k]:.2f}% ({th_swing[k]:.2f}%)" for k in order) + ".",
                  "Thesis: mu_s and d_p move V most; E, nu and e each less than about 1.2%. Here: the two largest are "
                  + " and ".join(order[:2]) + "; " + ", ".join(f"{k} {'<' if swing[k] < 1.2 else '>='} 1.2%" for k in ("E", "nu", "e") if k in swing) + "."]
    # Table 2.3 against itself: a printed change its own V's cannot give (docs/materials.md, item 9).
    off = table_2_3_printed_changes_off()
    if off:
        lines += ["", "Table 2.3 against itself: " + "; ".join(
            f"{n} prints {ch:+.2f}% but its V, {TABLE_2_3[n][0]:.3f} m/s, is {lo:+.2f}% to {hi:+.2f}% of the control's "
            f"{TABLE_2_3['control'][0]:.3f} (the V's rounding)" for n, (ch, (lo, hi)) in off.items())
            + ". The table above keeps the printed change; which of the two is the typo the text does not say."]
    if figure_name:
        lines += ["", f"![Table 2.3: control ROI speed against time, and the changes]({figure_name})"]
    lines += ["", "Per seed V, m/s (window sd over the snapshots in brackets): " + "; ".join(
        f"{n}: " + ", ".join(f"{rec[n]['per_seed_V_m_s'][k]:.4f} ({rec[n]['window_sd_m_s'][k]:.4f})" for k in sorted(rec[n]["per_seed_V_m_s"]))
        for n in TABLE_2_3 if n in rec), ""]
    if l140:
        lines += l140_lines(l140)
    if length:
        lines += length_lines(length, rec)
    lines += walls_lines(walls)
    lines += inlet_lines(inlet)
    lines += liggghts_lines(liggghts)
    if e100:
        lines += [""] + stiffness_check_lines(e100) + [""]
    return lines


def figure(sens, rec, path, t0):
    """The control's ROI speed against time per seed (left) and the changes beside Table 2.3's
    (right), written to PATH. False without matplotlib."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for seed, ser in sorted(sens.get("control", {}).get("series", {}).items()):
        t, v = zip(*ser)
        ax[0].plot(t, v, label=f"control, seed {seed}")
    ax[0].axvline(t0, color="k", ls=":", label="window start")
    ax[0].set_xlabel("t, s"); ax[0].set_ylabel("mean speed in the region of interest, m/s"); ax[0].legend(fontsize=8)
    names = [n for n in TABLE_2_3 if n != "control" and rec.get(n, {}).get("change_pct")]
    y = np.arange(len(names))
    ax[1].barh(y - 0.2, [TABLE_2_3[n][1] for n in names], 0.4, label="thesis (Table 2.3)")
    ax[1].barh(y + 0.2, [rec[n]["change_pct"][0] for n in names], 0.4,
               xerr=[(rec[n]["change_pct"][1] or 0) for n in names], label="gransol quick (+- sd over seeds)")
    ax[1].set_yticks(y); ax[1].set_yticklabels(names); ax[1].set_xlabel("change of V against the control, %")
    ax[1].axvline(0, color="k", lw=0.5); ax[1].legend(fontsize=8)
    fig.tight_layout(); fig.savefig(path, dpi=110)
    return True
