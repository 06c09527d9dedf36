#!/usr/bin/python3
"""The Chapter 3 steady-run tables of the report (scripts/run_series.py) on synthetic runs whose
numbers are worked out by hand here, so a wrong mean, spread, seed or error propagation fails.

Usage: check_report_tables.py SCRIPTS_DIR
"""
import json, math, os, sys, tempfile

sys.path.insert(0, sys.argv[1])
import run_series as rs  # noqa: E402


def run(case, seed, rate, from_s, ts, diff, windows, t_end=3.5, rev="abc1234", inflow=None):
    """One entry as scripts/long_run_table.py writes it (only the fields the tables read)."""
    mf = {"mass_flow_g_per_s": rate, "mass_flow_window_from_s": from_s, "t_steady_s": ts,
          "inlet_outlet_diff_pct": diff, "mass_inflow_g_per_s": rate if inflow is None else inflow}
    return {"case": case, "seed": seed, "t_end_s": t_end, "git_revision": rev,
            "windows": [{"from_s": a, "outflow_g_s": o} for a, o in windows],
            "mass_flow": {"bin 0.04 s": mf, "bin 0.2 s": mf}}


failures = []


def check(what, ok):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


# run_seed: recorded seed first, then the directory's _s<seed>, then 1.
check("run_seed: recorded seed wins", rs.run_seed("/r/23C_P0.03_s4", {"seed": 2}) == 2)
check("run_seed: _s<seed> suffix", rs.run_seed("/r/23C_P0.03_s3/", {"seed": None}) == 3)
check("run_seed: no suffix is seed 1", rs.run_seed("/r/23C_P0.03", {}) == 1)

# window_spread: only windows starting at or after from_s.
e = run("incline_hightemp_quick_23C", 1, 13.0, 2.4, 2.4, -1.0, [(2.0, 99.0), (2.5, 13.0), (3.0, 14.0)])
ms = rs.window_spread(e, 2.4)
check("window_spread: mean and sd of the windows from 2.5 s", ms[2] == 2 and abs(ms[0] - 13.5) < 1e-12
      and abs(ms[1] - math.sqrt(0.5)) < 1e-12)

# Two seeds at 23 C (12 and 14 g/s), two at 800 C (2 and 4 g/s), one at 400 C, no t_s at 800 C.
runs = {
    "/r/23C_P0.03": run("incline_hightemp_quick_23C", None, 12.0, 2.4, 2.4, -1.0, [(2.5, 12.0), (3.0, 12.0)]),
    "/r/23C_P0.03_s2": run("incline_hightemp_quick_23C", 2, 14.0, 2.0, 2.0, -3.0, [(2.0, 14.0), (2.5, 14.0)]),
    "/r/800C_P0.03_s2": run("incline_hightemp_quick_800C", 2, 4.0, 2.5, None, 10.0, [(2.5, 4.0)], t_end=5.0, inflow=5.0),
    "/r/800C_P0.03": run("incline_hightemp_quick_800C", 1, 2.0, 2.5, None, 20.0, [(2.5, 2.0)], t_end=5.0),
    "/r/400C_P0.03": run("incline_hightemp_quick_400C", 1, 15.0, 1.0, 1.0, -4.0, [(1.0, 15.0)]),
}
lines = rs.steady_change_lines(runs, {23: 6.0, 400: 7.5, 800: 3.0}, {23: -1.0, 800: 2.1}, {23: 10.0, 800: 15.3})
rows = {int(l.split("|")[1]): [c.strip() for c in l.split("|")[1:-1]] for l in lines if l.startswith("| ") and l[2].isdigit()}
check("steady table: one row per temperature", sorted(rows) == [23, 400, 800])
r23, r400, r800 = rows[23], rows[400], rows[800]
check("23 C: two seeds, mean 13 +- sd sqrt(2)", r23[1] == "2" and r23[5] == "13.00 +- 1.41 (2)")
check("23 C: seed-1 run without a recorded seed is s1", r23[13].startswith("s1 12.00") and "s2 14.00" in r23[13])
# 800 C: mean 3, sd sqrt(2); change 3/13 - 1 = -76.9%; SE = (3/13) hypot(1/3, 1/13) = 0.0790.
se = 3 / 13 * math.hypot(math.sqrt(2) / math.sqrt(2) / 3, math.sqrt(2) / math.sqrt(2) / 13)
check("800 C: change -76.9% +- its standard error", r800[6] == f"-76.9% +- {100 * se:.1f}" and f"{100 * se:.1f}" == "7.9")
check("800 C: thesis change from the beta_1 (3/6 - 1)", r800[7] == "-50.0%")
check("800 C: change of the mean inflow ((2 + 5) / 2 / 13 - 1)", r800[8] == "-73.1%" and r400[8] == "+15.4%" and r23[8] == "-")
check("800 C: no seed steady", r800[9] == "not steady" and r800[10] == "15.3")
check("800 C: seeds in order, ends 5.0/5.0", r800[13].startswith("s1 2.00") and r800[2] == "5.0/5.0")
check("800 C: dm/m_in mean 15 +- sd 7.1", r800[11] == "+15.0% +- 7.1 (2)" and r800[12] == "+2.1%")
# 400 C: one seed, so no error on the change: 15/13 - 1 = +15.4%.
check("400 C: one seed, change without an error", r400[6] == "+15.4%" and r400[5] == "15.00 (1)")
check("23 C: t_s mean 2.2 +- 0.28", r23[9] == "2.20 +- 0.28 (2)")
late = dict(runs, **{"/r/600C_P0.03": run("incline_hightemp_quick_600C", 1, 13.0, 3.9, None, 0.0, [(3.5, 13.0)], t_end=4.0)})
r600 = [l for l in rs.steady_change_lines(late, {}) if l.startswith("| 600 ")]
check("600 C: a rate window with no whole 0.5 s window in it says so", len(r600) == 1 and "(no whole window)" in r600[0])
check("no 23 C run: no table", rs.steady_change_lines({k: v for k, v in runs.items() if "23C" not in k}, {}) == [])

# run_period: recorded period first, then the directory's _P<period>, else None.
check("run_period: recorded period wins", rs.run_period("/r/23C_P0.03", {"insertion_period_s": 0.045}) == 0.045)
check("run_period: _P<period> with a seed suffix", rs.run_period("/r/23C_P0.036_s2/", {}) == 0.036)
check("run_period: _P<period> alone", rs.run_period("/r/23C_P0.03", {"insertion_period_s": None}) == 0.03)
check("run_period: no period in the name", rs.run_period("/r/23C_long", {}) is None)

# Calibration runs at other periods stay out of the steady table and go into the calibration's.
cal = dict(runs, **{
    "/r/23C_P0.036": run("incline_hightemp_quick_23C", 1, 11.4, 2.0, 2.0, 0.0, [(2.0, 11.4)], inflow=11.0),
    "/r/23C_P0.04": run("incline_hightemp_quick_23C", 1, 10.8, 2.0, 2.0, 0.0, [(2.0, 10.8)]),
    "/r/800C_P0.036": run("incline_hightemp_quick_800C", 1, 1.0, 2.5, None, 0.0, [(2.5, 1.0)], t_end=5.0),
})
rows_cal = {int(l.split("|")[1]): [c.strip() for c in l.split("|")[1:-1]]
            for l in rs.steady_change_lines(cal, {23: 6.0, 400: 7.5, 800: 3.0}) if l.startswith("| ") and l[2].isdigit()}
check("steady table: runs at another insertion period left out", rows_cal[23][5] == "13.00 +- 1.41 (2)" and rows_cal[800][5] == "3.00 +- 1.41 (2)")
cl = rs.calibration_lines(cal, 12.7)
crow = {l.split("|")[1].strip(): [c.strip() for c in l.split("|")[1:-1]] for l in cl if l.startswith("| 0.")}
check("calibration: one row per 23 C period", sorted(crow) == ["0.03", "0.036", "0.04"])
# 0.036: paired ratio 11.4 / 12 = 0.95, predicted 13 x 0.95 = 12.35, -2.8% against 12.7; 0.04: 0.9, 11.70.
check("calibration: paired ratio and predicted mean", crow["0.036"][5] == "0.9500 (1)" and crow["0.036"][6] == "12.35"
      and crow["0.036"][7] == "-2.8%" and crow["0.04"][6] == "11.70" and crow["0.03"][6] == "13.00")
check("calibration: per-seed outflow and inflow", crow["0.036"][2] == "s1 11.40" and crow["0.036"][3] == "s1 11.00"
      and crow["0.03"][2] == "s1 12.00, s2 14.00")
# 12.7 lies between 13.00 (0.03 s) and 12.35 (0.036 s): 0.03 + 0.006 x 0.30 / 0.65 = 0.03277 s.
check("calibration: interpolated period", cl[-1].endswith(f"**{0.03 + 0.006 * 0.3 / 0.65:.4f} s**.") and "0.0328" in cl[-1])
check("calibration: a target no two periods bracket", rs.calibration_lines(cal, 20.0)[-1].endswith("not bracketed by the periods run."))
check("calibration: none without a second period", rs.calibration_lines(runs, 12.7) == [])
sec = rs.steady_section(cal)
heads = [next((i for i, l in enumerate(sec) if l.startswith(h)), -1) for h in ("**Runs taken", "**Tables 3.9", "**The insertion period")]
check("steady section: long-run table, steady table and calibration, in order", -1 < heads[0] < heads[1] < heads[2])
check("steady section: no calibrated-period table without its 23 C runs", not any("calibrated period" in l for l in sec))
# The calibrated period's table: 23 C seeds 1-2 (12.5, 12.9 -> 12.70 +- 0.28) and 800 C seed 1 (2.54: -80.0%);
# the rest of the 5 x 3 runs are listed as still to run.
calp = rs.CALIBRATED_PERIOD_S["shear_plane"]
cal2 = dict(cal, **{
    f"/r/23C_P{calp:g}": run("incline_hightemp_quick_23C", 1, 12.5, 2.0, 2.0, 0.0, [(2.0, 12.5)]),
    f"/r/23C_P{calp:g}_s2": run("incline_hightemp_quick_23C", 2, 12.9, 2.0, 2.0, 0.0, [(2.0, 12.9)]),
    f"/r/800C_P{calp:g}": run("incline_hightemp_quick_800C", 1, 2.54, 2.5, None, 0.0, [(2.5, 2.54)], t_end=5.0),
})
sec2 = rs.steady_section(cal2)
tabs = [i for i, l in enumerate(sec2) if l.startswith("**Tables 3.9")]
check("steady section: a second Tables 3.9-3.10 at the calibrated period", len(tabs) == 2 and f"period {calp:g} s" in sec2[tabs[1]])
def rows_in(lines, lo, hi):
    """the table rows of lines[lo:hi] keyed by their first cell, a temperature in C"""
    return {int(l.split("|")[1]): [c.strip() for c in l.split("|")[1:-1]] for l in lines[lo:hi]
            if l.startswith("| ") and l.split("|")[1].strip().isdigit()}
rows_p = rows_in(sec2, tabs[1], sec2.index("", tabs[1] + 2))
check("calibrated-period table: its runs only", sorted(rows_p) == [23, 800] and rows_p[23][5] == "12.70 +- 0.28 (2)"
      and rows_p[800][6] == "-80.0%")
todo = next((l for l in sec2 if "rerun in progress" in l), "")
check("calibrated-period table: the seeds still to run", todo.endswith("23 C (1), 200 C (3), 400 C (3), 600 C (3), 800 C (2)."))
import os, tempfile
with tempfile.TemporaryDirectory() as figs:
    check("calibrated-period figure: no line while its PNG is absent", not any("figure3_7_" in l for l in rs.steady_section(cal2, figs)))
    open(os.path.join(figs, rs.calibrated_figure_name("shear_plane", calp)), "wb").close()
    sec2f = rs.steady_section(cal2, figs)
    img = [i for i, l in enumerate(sec2f) if l.startswith("![") and rs.calibrated_figure_name("shear_plane", calp) in l]
    check("calibrated-period figure: linked after the calibrated table once its PNG is there",
          len(img) == 1 and img[0] > [i for i, l in enumerate(sec2f) if l.startswith("**Tables 3.9")][1]
          and not sec2f[img[0]].startswith("![Figure 3.7 form"))  # that prefix ends update_steady_section's part

# Runs of LIGGGHTS's CDT form (docs/contact_models.md) are tabulated apart: 23 C 15.0 and 800 C 9.0 g/s at
# 0.03 s (change -40.0%), 23 C 12.0 at 0.04 s (paired ratio 0.8, predicted 15.0 x 0.8 = 12.00). The
# shear-plane tables keep their numbers (23 C 13.00 +- 1.41 (2), 800 C 3.00 +- 1.41 (2)).
def lig(e):
    return dict(e, cdt_normalisation="liggghts")
cal3 = dict(cal, **{
    "/L/23C_P0.03": lig(run("incline_hightemp_quick_23C", 1, 15.0, 2.0, 2.0, 0.0, [(2.0, 15.0)])),
    "/L/800C_P0.03": lig(run("incline_hightemp_quick_800C", 1, 9.0, 2.5, None, 0.0, [(2.5, 9.0)], t_end=5.0)),
    "/L/23C_P0.04": lig(run("incline_hightemp_quick_23C", 1, 12.0, 2.0, 2.0, 0.0, [(2.0, 12.0)])),
})
sec3 = rs.steady_section(cal3)
heads3 = [i for i, l in enumerate(sec3) if l.startswith("**CDT torque form")]
check("forms: one heading per form, shear-plane first", len(heads3) == 2 and "`shear_plane`" in sec3[heads3[0]] and "`liggghts`" in sec3[heads3[1]])
tabs3 = [i for i, l in enumerate(sec3) if l.startswith("**Tables 3.9")]
sp = rows_in(sec3, tabs3[0], sec3.index("", tabs3[0] + 2))
lg = rows_in(sec3, tabs3[1], sec3.index("", tabs3[1] + 2))
check("forms: the shear-plane table without the LIGGGHTS runs", heads3[0] < tabs3[0] < heads3[1] and sp[23][5] == "13.00 +- 1.41 (2)" and sp[800][5] == "3.00 +- 1.41 (2)")
check("forms: the LIGGGHTS table with its own runs", tabs3[1] > heads3[1] and lg[23][5] == "15.00 (1)" and lg[800][6] == "-40.0%" and sorted(lg) == [23, 800])
cal_l = next(i for i, l in enumerate(sec3) if l.startswith("**The insertion period at 23 C") and i > heads3[1])
crow3 = {l.split("|")[1].strip(): [c.strip() for c in l.split("|")[1:-1]] for l in sec3[cal_l:] if l.startswith("| 0.")}
check("forms: the LIGGGHTS calibration pairs its own runs", crow3["0.04"][5] == "0.8000 (1)" and crow3["0.04"][6] == "12.00" and sorted(crow3) == ["0.03", "0.04"])
lt = [l for l in rs.long_run_lines(cal3) if l.startswith("| incline")]
check("forms: the long-run table names each run's form, LIGGGHTS's after", lt[-1].split("|")[4].strip() == "liggghts" and lt[0].split("|")[4].strip() == "shear_plane")
check("forms: no heading when every run is of the shear-plane form", not any(l.startswith("**CDT torque form") for l in sec2))

# The period at other temperatures: 800 C seed 1 at 0.036 s (1.0 g/s) against 0.03 s (2.0): ratio 0.5; 23 C seed 1:
# 11.4 / 12 = 0.95; quotient 0.5 / 0.95 = 0.5263; changes vs 23 C 2 / 12 - 1 = -83.3% and 1 / 11.4 - 1 = -91.2%.
# 800 C seed 2 has no 0.036 s run, 400 C no 0.036 s run: no rows for them.
pe = rs.period_effect_lines(cal)
prow = [[c.strip() for c in l.split("|")[1:-1]] for l in pe if l.startswith("| 8")]
check("period at other temperatures: one paired row", len(prow) == 1 and prow[0][:3] == ["800", "0.036", "1"])
check("period at other temperatures: ratios, quotient, changes", prow[0][3:] == ["1.00", "2.00", "0.5000", "0.9500", "0.5263", "-83.3%", "-91.2%"])
check("period at other temperatures: none without a paired 23 C run",
      rs.period_effect_lines({k: v for k, v in cal.items() if k != "/r/23C_P0.036"}) == [])
check("period at other temperatures: in the steady section, after the calibration",
      next(i for i, l in enumerate(sec) if l.startswith("**The insertion period at other")) > heads[2])

ll = rs.long_run_lines(runs)
body = [l for l in ll if l.startswith("| incline")]
check("long-run table: sorted by temperature, then seed",
      [(l.split("|")[1].strip()[-4:].strip("_"), l.split("|")[3].strip()) for l in body]
      == [("23C", "1"), ("23C", "2"), ("400C", "1"), ("800C", "1"), ("800C", "2")])

# scripts/warm_table.py: warm runs' window means from 0.5 s against the quick runs above (23 C 13 +- 1.41,
# 400 C 15, 800 C 3 +- 1.41). Windows (from, to, out, in, held): 23 C out 12 and 14 -> 13; 800 C out 4 and
# 2 -> 3, in 1 and 0 -> 0.5, held 0.30 -> 0.10 g = -200 mg; 400 C out 13 and 13 -> 13.
import warm_table as wt  # noqa: E402


def warm(case, ws, t_end=1.5, wall=600.0):
    return {"case": case, "t_end_s": t_end, "wall_s": wall,
            "windows": [{"from_s": a, "to_s": b, "outflow_g_s": o, "inflow_g_s": i, "held_g": h} for a, b, o, i, h in ws]}


wr = {"/w/warm_23C": warm("incline_hightemp_warm_23C", [(0.0, 0.5, 99.0, 99.0, 0.0), (0.5, 1.0, 12.0, 13.0, 0.1), (1.0, 1.5, 14.0, 13.0, 0.1)]),
      "/w/warm_800C": warm("incline_hightemp_warm_800C", [(0.0, 0.5, 9.0, 5.0, 0.5), (0.5, 1.0, 4.0, 1.0, 0.3), (1.0, 1.5, 2.0, 0.0, 0.1)], wall=900.0),
      "/w/warm_400C": warm("incline_hightemp_warm_400C", [(0.5, 1.0, 13.0, 13.0, 0.0), (1.0, 1.5, 13.0, 13.0, 0.0)])}
wl = wt.lines(wr, runs, 0.5)
wrow = {int(l.split("|")[1]): [c.strip() for c in l.split("|")[1:-1]] for l in wl if l.startswith("| ") and l[2].isdigit()}
check("warm table: one row per temperature", sorted(wrow) == [23, 400, 800])
check("warm table: window means from 0.5 s", wrow[23][3] == "13.00" and wrow[23][4] == "13.00" and wrow[800][3] == "3.00"
      and wrow[800][4] == "0.50")
check("warm table: held mass change in mg", wrow[800][5] == "-200" and wrow[23][5] == "+0")
check("warm table: against the quick mean (3 / 3 - 1; 13 / 15 - 1)", wrow[800][7] == "+0.0%" and wrow[400][7] == "-13.3%"
      and wrow[800][6] == "3.00 +- 1.41 (2)")
check("warm table: changes vs 23 C, warm (3/13 - 1) and quick (15/13 - 1) and Table 3.9 (7.33/6.34 - 1)", wrow[800][8] == "-76.9%"
      and wrow[400][9] == "+15.4%" and wrow[400][10] == "+15.6%" and wrow[23][8] == "-")
check("warm table: wall time in minutes", wrow[800][2] == "15.0")

# The lateral-spreading table (run_series.spread_lines) from a window_rates.py JSON written by hand:
# strip 23 C seeds at 12 and 14 g/s (mean 13, sd 1.414), strip 800 C at 6.5 (one seed), check_spread
# 23 C at 12 and 800 C at 7.5 and 8.5 (sd 0.707); an unknown case name is left out.
def grp(case, seeds, outs, ins):
    ms = lambda v: [sum(v) / len(v), (math.sqrt(sum((x - sum(v) / len(v)) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else None)]
    return {"case": case, "period_s": [0.0415], "seeds": seeds, "n": len(seeds), "out_kg_s": [],
            "out_span_kg_s": ms([x * 1e-3 for x in outs]), "in_span_kg_s": ms([x * 1e-3 for x in ins])}
sp = {"rows": [{"span_s": [2.5, 3.5]}],
      "groups": [grp("incline_hightemp_check_spread_800C", [1, 2], [7.5, 8.5], [8.0, 8.0]),
                 grp("incline_hightemp_quick_23C", [1, 2], [12.0, 14.0], [13.0, 13.0]),
                 grp("incline_hightemp_quick_800C", [1], [6.5], [6.0]),
                 grp("incline_hightemp_check_spread_23C", [1], [12.0], [12.5]),
                 grp("other_case", [1], [1.0], [1.0])]}
sl = rs.spread_lines(sp)
srow = [[c.strip() for c in l.split("|")[1:-1]] for l in sl if l.startswith("| ") and l[2] in "sc"]
check("spread table: four rows, strip first, by temperature", [(r[0].split()[0], r[1]) for r in srow] ==
      [("strip", "23"), ("strip", "800"), ("check_spread", "23"), ("check_spread", "800")])
check("spread table: mean +- sd (n) over 2.5-3.5 s", srow[0][4] == "13.00 +- 1.41 (2)" and srow[3][4] == "8.00 +- 0.71 (2)"
      and srow[1][4] == "6.50 (1)" and "2.5-3.5 s" in sl[0])
check("spread table: change against the same geometry's 23 C (6.5/13 - 1; 8/12 - 1) and no se with one seed",
      srow[1][6] == "-50.0%" and srow[3][6] == "-33.3%")
# se of 8/13: (8/13) sqrt((0.707/8)^2/2 + (1.414/13)^2/2) = 0.0609 -> with the strip's 23 C it would be 6.1; here the
# spread 23 C has one seed, so no se; give check_spread 23 C two seeds to see it
sp["groups"][3] = grp("incline_hightemp_check_spread_23C", [1, 2], [12.0, 14.0], [12.5, 12.5])
srow = [[c.strip() for c in l.split("|")[1:-1]] for l in rs.spread_lines(sp) if l.startswith("| ") and l[2] in "sc"]
check("spread table: change +- standard error from both seed spreads", srow[3][6] == "-38.5% +- 6.1")
check("spread table: thesis change from Table 3.9 (3.94/6.34 - 1)", srow[3][7] == "-37.9%" and srow[2][7] == "-")
check("spread table: nothing when no group is a known geometry", rs.spread_lines({"rows": [{"span_s": [0, 1]}], "groups": [grp("x", [1], [1.0], [1.0])]}) == [])

# The check_spread runs' steady table (run_series.spread_steady_lines, read by steady_section from
# incline_spread_long.json beside the report): check_spread 23 C seeds 1-2 at 12 and 13 g/s, 600 C
# seed 1 at 11.7 still filling (dm/m_in -7.0%), a strip run and a run at another period left out;
# change 11.7 / 12.5 - 1 = -6.4%, no se with one 600 C seed.
lig = lambda e: dict(e, cdt_normalisation="liggghts", insertion_period_s=rs.CALIBRATED_PERIOD_S["liggghts"])
spl = {"/s/23C": lig(run("incline_hightemp_check_spread_23C", 1, 12.0, 1.6, 1.6, 0.5, [(2.0, 12.0)])),
       "/s/23C_s2": lig(run("incline_hightemp_check_spread_23C", 2, 13.0, 1.6, 1.6, -0.5, [(2.0, 13.0)])),
       "/s/600C": lig(run("incline_hightemp_check_spread_600C", 1, 11.7, 1.8, None, -7.0, [(2.0, 11.7)], inflow=13.0)),
       "/s/800C_strip": lig(run("incline_hightemp_quick_800C", 1, 1.0, 1.8, None, 0.0, [(2.0, 1.0)])),
       "/s/800C_P0.03": dict(run("incline_hightemp_check_spread_800C", 1, 2.0, 1.8, None, 0.0, [(2.0, 2.0)]),
                             insertion_period_s=0.03)}
ssl = rs.spread_steady_lines(spl)
srow = rows_in(ssl, 0, len(ssl))
check("spread steady table: check_spread runs at the calibrated period only", sorted(srow) == [23, 600]
      and any(l.startswith("**The check_spread runs at steady state") for l in ssl))
check("spread steady table: 23 C mean +- sd (12.5 +- 0.71) and 600 C change (11.7/12.5 - 1) against the thesis's +8.5%",
      srow[23][5] == "12.50 +- 0.71 (2)" and srow[600][6] == "-6.4%" and srow[600][7] == "+8.5%")
check("spread steady table: 600 C's inflow change (13/12.5 - 1) and dm/m_in", srow[600][8] == "+4.0%" and srow[600][11] == "-7.0% (1)")
check("spread steady table: nothing without a 23 C check_spread run", rs.spread_steady_lines({"/s/600C": spl["/s/600C"]}) == [])
with tempfile.TemporaryDirectory() as figs:
    with open(os.path.join(figs, rs.SPREAD_LONG_JSON), "w") as fh:
        json.dump(spl, fh)
    secs = rs.steady_section(cal2, figs)
    check("steady section: the check_spread steady table once its JSON is beside the report",
          sum(l.startswith("**The check_spread runs at steady state") for l in secs) == 1)
    check("steady section: no check_spread figure line while its PNG is absent", not any(rs.SPREAD_FIGURE in l for l in secs))
    open(os.path.join(figs, rs.SPREAD_FIGURE), "wb").close()
    secs = rs.steady_section(cal2, figs)
    img = [i for i, l in enumerate(secs) if l.startswith("![") and rs.SPREAD_FIGURE in l]
    check("steady section: the check_spread figure after its table once the PNG is there",
          len(img) == 1 and img[0] > next(i for i, l in enumerate(secs) if l.startswith("**The check_spread runs at steady state"))
          and not secs[img[0]].startswith("![Figure 3.7 form"))

# paired_change_pct (Table 2.3, common random numbers): per seed 100 (V / V_control - 1), only the
# seeds both have. Seeds 1, 2: +2% and -1%, so mean +0.5, sd sqrt(4.5) = 2.1213, SE 1.5.
ch, se = rs.paired_change_pct({1: 1.02, 2: 1.98, 7: 3.0}, {1: 1.0, 2: 2.0, 3: 5.0})
check("paired change: mean and sd over the shared seeds", ch[2] == 2 and abs(ch[0] - 0.5) < 1e-9
      and abs(ch[1] - math.sqrt(4.5)) < 1e-9)
check("paired change: standard error sd / sqrt(n)", abs(se - 1.5) < 1e-9)
ch1, se1 = rs.paired_change_pct({3: 4.0}, {3: 5.0})
check("paired change: one seed, -20%, no error", abs(ch1[0] + 20) < 1e-9 and ch1[1] is None and se1 is None)
check("paired change: no shared seed", rs.paired_change_pct({4: 1.0}, {3: 5.0}) == (None, None))

# sensitivity_report.section_lines (the report's Table 2.3) on a hand-made record: control 1.0 and
# 2.0 m/s on seeds 1, 2; mu_s +20% at 0.98, 1.94 (-2%, -3%: mean -2.5, sd 0.7071, SE 0.5, 5.0 SE);
# d_p 600 um on seed 1 only (+1%); E +20% absent, so "not run".
import sensitivity_report as sr  # noqa: E402
srec = sr.record({"control": {"seeds": {1: 1.0, 2: 2.0}, "series": {}, "window_sd": {1: 0.001, 2: 0.002}},
                  "mu_s_plus20": {"seeds": {1: 0.98, 2: 1.94}, "series": {}, "window_sd": {1: 0.003, 2: 0.004}},
                  "d_plus20": {"seeds": {1: 1.01}, "series": {}, "window_sd": {1: 0.005}}}, about="Built by abc1234.")
slines = sr.section_lines(srec, "/r/sens", 0.035, 0.065, 0.09)
srow = {l.split("|")[1].strip(): [c.strip() for c in l.split("|")[1:-1]] for l in slines if l.startswith("| ") and not l.startswith("| variant")}
check("Table 2.3 section: mu_s +20% paired change, SE and change/SE", srow["mu_s_plus20"][4] == "-2.50% +- 0.71 (2)"
      and srow["mu_s_plus20"][5] == "0.50" and srow["mu_s_plus20"][6] == "-5.0")
check("Table 2.3 section: V mean +- sd (n) and the thesis's numbers", srow["control"][3] == "1.500 +- 0.707 (2)"
      and srow["mu_s_plus20"][1] == "0.785" and srow["mu_s_plus20"][2] == "-5.39%")
check("Table 2.3 section: one seed, no error", srow["d_plus20"][4] == "+1.00% (1)" and srow["d_plus20"][5] == "")
check("Table 2.3 section: a variant without runs says not run", srow["E_plus20"][3] == "not run")
check("Table 2.3 section: seeds and the record's note in the first paragraph",
      slines[0].startswith("Runs: `/r/sens` (cases/sensitivity/quick_*.toml, seeds 1, 2)") and slines[0].endswith(" Built by abc1234."))
check("Table 2.3 section: no swing line without both variants of a property", not any(l.startswith("Largest |change|") for l in slines))
check("Table 2.3 section: per-seed V with the window sd", any(l.startswith("Per seed V") and "mu_s_plus20: 0.9800 (0.0030), 1.9400 (0.0040)" in l for l in slines))
with tempfile.TemporaryDirectory() as d:
    json.dump(srec, open(os.path.join(d, "r.json"), "w"))
    check("Table 2.3 section: the same lines from the record read back from JSON",
          sr.section_lines(sr.load_record(os.path.join(d, "r.json")), "/r/sens", 0.035, 0.065, 0.09) == slines)
# The 140 mm check: control 1.0 / 1.1, mu_s -20% 1.02 / 1.1; the 70 mm quick control 0.98 (+2.04%).
l140 = sr.l140_lines({"control x 0.035-0.065 m": 1.0, "control x 0.105-0.135 m": 1.1, "mu_s_minus20 x 0.035-0.065 m": 1.02,
                      "mu_s_minus20 x 0.105-0.135 m": 1.1, "quick control seed 1 m/s": 0.98, "_about": "before the fix"})
check("L140 check: rows per region, change, the note and the length's effect",
      "| x in [35, 65] mm | 1.0000 | 1.0200 | +2.00% |" in l140 and "| x in [105, 135] mm | 1.1000 | 1.1000 | +0.00% |" in l140
      and any("t 0.16-0.24 s; before the fix):" in l for l in l140) and any("moves it by +2.04%" in l for l in l140))
check("L140 check: nothing without all four values", sr.l140_lines({"control x 0.035-0.065 m": 1.0}) == [])

# stiffness_check_lines: the "_about" note goes into the heading and is not a row.
stl = rs.stiffness_check_lines({"E/100 control_s1": {"E_divided_by": 100, "variant": "control", "seed": 1, "V_m_s": 1.0,
                                                      "V_quick_E1000_m_s": 1.01, "diff_pct": -0.99}, "_about": "old build"})
check("stiffness check: one row, the note in the heading", sum(l.startswith("| E/") for l in stl) == 1
      and stl[0].endswith("scripts/check_sensitivity_stiffness.py; old build):") and "| E/100 | control, 1 | 1.0000 | 1.0100 | -0.99% | - | - |" in stl)

# sensitivity_length (Table 2.3's change along a longer plane): bins [0, 1), [1, 2), [2, 3) m.
import numpy as np  # noqa: E402
import sensitivity_length as sl  # noqa: E402
m, n = sl.bin_mean_speed([0.5, 0.7, 1.0, 2.9, 3.0, -0.1], [1.0, 2.0, 4.0, 6.0, 99.0, 99.0], [0.0, 1.0, 2.0, 3.0])
check("bin_mean_speed: a bin's mean, left edge in, right edge and outside out",
      np.allclose(m, [1.5, 4.0, 6.0]) and list(n) == [2, 1, 1])
m, n = sl.bin_mean_speed([0.5], [1.0], [0.0, 1.0, 2.0])
check("bin_mean_speed: an empty bin is nan", m[0] == 1.0 and np.isnan(m[1]) and n[1] == 0)
# Three snapshots at 0.1, 0.2, 0.3 s; the window from 0.2 s. Bin 0: 2.0 then 4.0 -> 3.0 (a mean of the
# snapshot means, not of the particles: 1 particle then 3); bin 1 empty at 0.2 s -> its 0.3 s value.
snaps = [(0.1, [0.5], [100.0]), (0.2, [0.5], [2.0]), (0.3, [0.2, 0.4, 0.6, 1.5], [4.0, 4.0, 4.0, 8.0])]
prof, times, rows = sl.window_profile(snaps, [0.0, 1.0, 2.0], 0.2)
check("window_profile: mean over the window's snapshots of the per-snapshot means",
      np.allclose(prof, [3.0, 8.0]) and times == [0.2, 0.3] and rows.shape == (2, 2))
check("window_profile: no snapshot in the window gives nan", np.isnan(sl.window_profile(snaps, [0.0, 1.0], 0.5)[0][0]))
check("variant_of: the variant from the quick and the walled case names, others unchanged",
      [sl.variant_of(c) for c in ("sensitivity_quick_mu_s_minus20", "sensitivity_check_walls_W16_d_plus20", "sensitivity_full_control")]
      == ["mu_s_minus20", "d_plus20", "sensitivity_full_control"])
check("change_pct: 100 (variant / control - 1)", np.allclose(sl.change_pct([1.0, 2.0], [1.1, 1.5]), [10.0, -25.0]))

# wall_check (the side-wall check): the distance from the nearer wall folds both walls, and the
# window's V is a mean of snapshot means (not of particles), its halves split the snapshots, and the
# profile bins the distance. Snapshot 1 (t 0.1): ROI particles at y 0.5, 7.5, 4 mm of an 8 mm strip,
# speeds 1, 3, 5 (one particle outside the ROI, speed 100); snapshot 2 (t 0.2): y 1.0, speed 2; the
# 0.05 s snapshot lies before the window.
import wall_check as wc
check("wall_distance: min(y, W - y)", np.allclose(wc.wall_distance([0.0005, 0.0075, 0.004], 0.008), [0.0005, 0.0005, 0.004]))
P = lambda xs, ys: np.array([[x, y, 0.001] for x, y in zip(xs, ys)])
wsnaps = [(0.05, P([0.05], [0.004]), np.array([50.0])),
          (0.1, P([0.04, 0.05, 0.06, 0.09], [0.0005, 0.0075, 0.004, 0.004]), np.array([1.0, 3.0, 5.0, 100.0])),
          (0.2, P([0.05], [0.001]), np.array([2.0]))]
ws = wc.window_stats(wsnaps, 0.035, 0.065, 0.09, 0.008, [0.0, 0.002, 0.006])
check("window_stats: V = mean of the snapshot means (3 and 2), halves, count and profile by wall distance",
      ws is not None and np.isclose(ws["V_m_s"], 2.5) and np.isclose(ws["V_first_half_m_s"], 3.0)
      and np.isclose(ws["V_second_half_m_s"], 2.0) and np.isclose(ws["n_in_roi"], 2.0) and ws["snapshots"] == [0.1, 0.2]
      and np.allclose(ws["profile_m_s"], [(2.0 + 2.0) / 2, 5.0]))
check("window_stats: t1 ends the window", wc.window_stats(wsnaps, 0.035, 0.065, 0.09, t1=0.15)["snapshots"] == [0.1])
# table_lines: a variant's row gets its change against the control row of the same width, walls and
# window (not against the periodic control, nor the control's other window).
row = lambda case, w, walled, t0, V: {"case": case, "width_mm": w, "walled": walled, "from_s": t0, "V_m_s": V, "snapshots": [t0, 0.32],
                                      "V_first_half_m_s": V, "V_second_half_m_s": V, "n_in_roi": 10.0,
                                      "profile_m_s": [V, None] if walled else None}
tl = wc.table_lines({"roi_mm": [35, 65], "wall_edges_mm": [0, 0.5, 4], "rows": [
    row("sensitivity_quick_control", 4, False, 0.09, 1.0), row("sensitivity_check_walls_W8_control", 8, True, 0.09, 0.8),
    row("sensitivity_check_walls_W8_control", 8, True, 0.27, 0.5), row("sensitivity_check_walls_W8_d_plus20", 8, True, 0.27, 0.45)]})
check("table_lines: the variant's change against its own width's and window's control; the profile's bins",
      tl[-1].startswith("| sensitivity_check_walls_W8_d_plus20 | 8 | 0.27-0.32 | 0.4500 | 0.4500 / 0.4500 | 10 | -10.00% | 0.450 / - |")
      and "| sensitivity_quick_control | 4 (periodic) | 0.09-0.32 | 1.0000 |" in tl[2] and "| - |" in tl[2]
      and "(0-0.5 / 0.5-4 mm)" in tl[0] and all("%" not in l for l in tl[2:5]))
wl = sr.walls_lines({"roi_mm": [35, 65], "wall_edges_mm": [0, 0.5, 4], "_about": "b1", "rows": [row("sensitivity_quick_control", 4, False, 0.09, 1.0)]})
check("walls_lines: the heading with the ROI and the note, then table_lines' table; nothing without rows",
      any("**Between side walls**" in l and "[35, 65] mm; one seed; b1):" in l for l in wl) and tl[0] in wl
      and sr.walls_lines(None) == [] and sr.walls_lines({"rows": []}) == [])
check("window_stats: no profile for a periodic run, None for an empty window",
      wc.window_stats(wsnaps, 0.035, 0.065, 0.09)["profile_m_s"] is None and wc.window_stats(wsnaps, 0.035, 0.065, 0.5) is None)

# length_lines: the longer-plane checks' records as sensitivity_length.py writes them, one row each in
# Table 2.3's order (mu_s_plus20 before d_plus20 whatever the input order), the quick paired change
# from the section's record, a blank cell where a record lacks a region, and each record's largest
# |binned change| with its bin; the regions' columns in order of x.
rec_q = {"mu_s_plus20": {"change_pct": [-0.99, 0.12, 3]}}
base = {"from_s": 0.3, "to_s": 0.45, "plane_length_mm": 310, "_about": "b1", "edges_m": [0.0, 0.1, 0.2, 0.3]}
ll = sr.length_lines([dict(base, variant_name="d_plus20", seeds=[1, 1], change_pct=[0.5, None, -0.7],
                           roi={"200-300 mm": {"change_pct": -0.56}}),
                      dict(base, variant_name="mu_s_plus20", seeds=[2, 2], change_pct=[1.0, -4.0, None],
                           roi={"35-65 mm": {"change_pct": -1.12}, "200-300 mm": {"change_pct": -3.58}})], rec_q)
rows = [l for l in ll if l.startswith("| mu_s_plus20") or l.startswith("| d_plus20")]
check("length_lines: one row per record in Table 2.3's order, thesis and quick changes beside the regions",
      rows == ["| mu_s_plus20 | 2 | -5.39% | -0.99% +- 0.12 | -1.12% | -3.58% |",
               "| d_plus20 | 1 | +4.00% |  |  | -0.56% |"]
      and "| variant | seed | thesis change | quick paired change | x in [35, 65] mm | x in [200, 300] mm |" in ll
      and any("310 mm long instead of 70; t 0.30-0.45 s; b1)" in l for l in ll))
check("length_lines: each record's largest |binned change| with its bin",
      any("mu_s_plus20 -4.00% in x in [100, 200] mm (of 3 bins); d_plus20 -0.70% in x in [200, 300] mm" in l for l in ll))
check("length_lines: nothing without regions", sr.length_lines([{"from_s": 0.3, "to_s": 0.4}]) == [] and sr.length_lines(None) == [])

# Table 2.3 against itself: only mu_s +20% (-5.39% printed, V 0.785 of 0.801 is -2.0%) fails; a
# change at the edge of the V's rounding passes, one just past it fails.
off = rs.table_2_3_printed_changes_off()
check("table_2_3_printed_changes_off: the thesis's table fails on mu_s_plus20 alone, at -1.87% to -2.12%",
      list(off) == ["mu_s_plus20"] and off["mu_s_plus20"][0] == -5.39
      and np.allclose(off["mu_s_plus20"][1], [100 * (0.7845 / 0.8015 - 1), 100 * (0.7855 / 0.8005 - 1)]))
edge = 100 * (1.0105 / 0.9995 - 1)  # V 1.010 against 1.000: the largest change the rounding allows
check("table_2_3_printed_changes_off: within the rounding passes, 0.01 points past it fails",
      rs.table_2_3_printed_changes_off({"control": (1.0, 0.0), "a": (1.010, edge)}) == {}
      and list(rs.table_2_3_printed_changes_off({"control": (1.0, 0.0), "a": (1.010, edge + 0.01)})) == ["a"])

# inlet_check (the inlet check): the inlet and variant from the case names; a window's rate from the
# rows nearest its ends only; the change paired by seed against the same inlet's control (a seed
# without a control run, and another inlet's control, left out); the feed's mean over seeds.
import inlet_check as ic
check("inlet_and_variant: box from the quick case, rate/drop from the check cases, None otherwise",
      [ic.inlet_and_variant(c) for c in ("sensitivity_quick_d_plus20", "sensitivity_check_inlet_drop_mu_s_minus20",
                                          "sensitivity_check_inlet_rate_control", "sensitivity_check_walls_W8_control",
                                          "sensitivity_check_inlet_dropn_d_minus20", "sensitivity_check_inlet_raten_control")]
      == [("box", "d_plus20"), ("drop", "mu_s_minus20"), ("rate", "control"), None, ("dropn", "d_minus20"), ("raten", "control")])
check("window_rate: (m(t1) - m(t0)) / (t1 - t0) over the rows in the window; None for one row",
      np.isclose(ic.window_rate([0.0, 0.1, 0.2, 0.3], [0.0, 5.0, 6.0, 8.0], 0.1, 0.3), 15.0)
      and ic.window_rate([0.0, 0.1], [0.0, 1.0], 0.05, 0.1) is None)
irow = lambda inlet, v, seed, V, feed: {"inlet": inlet, "variant": v, "seed": seed, "V_m_s": V, "feed_kg_s": feed, "n_in_roi": 100.0}
isum = ic.summarise([irow("drop", "control", 1, 1.0, 1.2), irow("drop", "control", 2, 0.8, 1.0), irow("box", "control", 3, 5.0, 1.2),
                     irow("drop", "d_plus20", 1, 1.05, 1.2), irow("drop", "d_plus20", 2, 0.76, 1.2), irow("drop", "d_plus20", 3, 9.0, 1.2)])
ch = isum["drop"]["d_plus20"]["change_pct"]
check("summarise: paired by seed with the same inlet's control (+5% and -5%: mean 0, sd 7.07, 2 seeds)",
      ch is not None and ch[2] == 2 and abs(ch[0]) < 1e-9 and np.isclose(ch[1], 50 ** 0.5)
      and isum["drop"]["d_plus20"]["thesis_change_pct"] == 4.0 and isum["drop"]["control"]["change_pct"] is None
      and np.isclose(isum["drop"]["control"]["feed_kg_s"][0], 1.1) and isum["box"]["control"]["feed_kg_s"][1] is None)
itl = ic.table_lines(isum)
check("table_lines: box before drop, the control first, the paired change with its seeds",
      [l.split(" | ")[0:2] for l in itl[2:]] == [["| box", "control"], ["| drop", "control"], ["| drop", "d_plus20"]]
      and "+0.00% +- 7.07 (2)" in itl[-1] and "+4.00%" in itl[-1] and "0.9000 +- 0.1414 (2)" in itl[3])
# merge_rows: an earlier record's rows kept, a new run replacing the row of its own (inlet,
# variant, seed) only; refused when the record was read over another ROI or window, or when two
# new runs claim one seed.
mrec = {"roi_mm": [35, 65], "from_s": {"drop": 0.24}, "to_s": {"drop": 0.32},
        "rows": [dict(irow("drop", "control", 1, 1.0, 1.2), run="old/c1"), dict(irow("drop", "d_minus20", 1, 1.01, 1.2), run="old/d1")]}
mnew = [dict(irow("drop", "d_minus20", 2, 1.02, 1.2), run="new/d2"), dict(irow("drop", "control", 1, 0.99, 1.2), run="new/c1")]
mrows = ic.merge_rows(mrec, mnew, [35.0, 65.0], {"drop": 0.24}, {"drop": 0.32})
def merge_refused(*args):
    try:
        ic.merge_rows(*args)
    except ValueError:
        return True
    return False
check("merge_rows: recorded rows kept, a new run replaces its seed's row and no other",
      [r["run"] for r in mrows] == ["old/d1", "new/d2", "new/c1"])
check("merge_rows: another ROI, window start or end, or two new runs of one seed, refused",
      merge_refused(mrec, mnew, [30.0, 65.0], {"drop": 0.24}, {"drop": 0.32})
      and merge_refused(mrec, mnew, [35.0, 65.0], {"drop": 0.20}, {"drop": 0.32})
      and merge_refused(mrec, mnew, [35.0, 65.0], {"drop": 0.24}, {})
      and merge_refused(mrec, mnew + [dict(mnew[0], run="new/d2b")], [35.0, 65.0], {"drop": 0.24}, {"drop": 0.32})
      and not merge_refused(mrec, [], [35, 65], {"drop": 0.24}, {"drop": 0.32}))
il = sr.inlet_lines({"roi_mm": [35, 65], "from_s": {"box": 0.09, "drop": 0.2}, "to_s": {"drop": 0.32}, "_about": "b2", "summary": isum})
check("inlet_lines: the heading with the ROI, the windows and the note, then table_lines' table; nothing without a summary",
      any("**Other inlets**" in l and "[35, 65] mm; windows box from 0.09 s, drop from 0.2 to 0.32 s; b2):" in l for l in il)
      and all(l in il for l in itl) and sr.inlet_lines(None) == [] and sr.inlet_lines({"summary": {}}) == [])
check("number_rate_note: the number-rate inlets' control feeds as recorded; empty without them",
      sr.number_rate_note({"dropn": {"control": {"feed_kg_s": [0.6001, 0.0, 3]}}, "drop": {}})
      == "; 'dropn': fed a fixed particle-number rate, so the mass rate scales as d_p^3, the control's feed 0.60 kg/s (dropn)"
      and sr.number_rate_note(isum) == "")
# liggghts_lines: each variant against the LIGGGHTS control of its own seed (not another seed's),
# the control first, the feed delivered beside the one asked.
lrow = lambda case, seed, V: {"case": case, "seed": seed, "V_m_s": V, "n_in_roi": 5925.4, "feed_kg_s": 0.8722, "requested_feed_kg_s": 1.2}
ll = sr.liggghts_lines({"roi_mm": [35, 65], "from_s": 0.09, "rows": [
    lrow("sensitivity_check_inlet_rate_d_plus20", 1, 1.0264), lrow("sensitivity_check_inlet_rate_control", 1, 1.0333),
    lrow("sensitivity_check_inlet_rate_control", 2, 2.0)],
    "more": {"drop": {"from_s": 0.24, "rows": [lrow("sensitivity_check_inlet_drop_d_plus20", 1, 0.99), lrow("sensitivity_check_inlet_drop_control", 1, 1.0)]}}})
check("liggghts_lines: the change against the same inlet's and seed's LIGGGHTS control, the thesis's beside it, feeds delivered / asked",
      ll[5] == "| rate | control | 1 | 1.0333 |  |  | 0.872 / 1.200 | 5925 |" and ll[6].startswith("| rate | control | 2 | 2.0000 |")
      and ll[7] == "| rate | d_plus20 | 1 | 1.0264 | -0.67% | +4.00% | 0.872 / 1.200 | 5925 |"
      and ll[8].startswith("| drop | control | 1 | 1.0000 |  |") and ll[9].startswith("| drop | d_plus20 | 1 | 0.9900 | -1.00% |")
      and any("**In LIGGGHTS 3.8**" in l and "[35, 65] mm from 0.09 s; drop: from 0.24 s)" in l for l in ll)
      and sr.liggghts_lines(None) == [] and sr.liggghts_lines({"rows": []}) == [])

# The E/1e3 block (run_series.stiff_check_lines): rates from the records' windows weighted by the
# rows' own durations, mass out summed from them, the change of a ratio with its propagated error.
def srec(case, seed, outs, ins=None, period=0.0415, drift=0.0, t_end=3.5, ts=1.2, mf=10.0):
    """A record with 0.5 s windows from 0 whose row times run DRIFT s late per window"""
    ws = [{"from_s": 0.5 * i, "to_s": 0.5 * (i + 1) + drift * (i + 1), "outflow_g_s": o,
           "inflow_g_s": (ins or outs)[i], "held_g": 1.0 + 0.01 * seed} for i, o in enumerate(outs)]
    m = {"mass_flow_g_per_s": mf, "t_steady_s": ts}
    return {"case": case, "seed": seed, "t_end_s": t_end, "insertion_period_s": period, "windows": ws,
            "mass_flow": {"bin 0.04 s": m, "bin 0.2 s": m}}


wr = srec("incline_hightemp_check_stiff_23C", 1, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0], drift=0.0001)
# window 5 runs 2.5006-3.0007 s (0.5001 s), window 6 3.0007-3.5008 s (0.5001 s): the mean of 6 and 7
check("window_rate: the windows' rates weighted by their rows' durations over the span; None off the edges",
      abs(rs.window_rate(wr, 2.5, 3.5) - 6.5) < 1e-12 and rs.window_rate(wr, 2.4, 3.5) is None
      and rs.window_rate(wr, 2.5, 3.6) is None
      and abs(rs.window_rate(srec("x_check_stiff_23C", 1, [0, 0, 0, 0, 0, 2.0, 8.0], drift=0.0), 2.5, 3.5) - 5.0) < 1e-12)
wu = {"windows": [{"from_s": 0.0, "to_s": 0.5, "outflow_g_s": 2.0}, {"from_s": 0.5, "to_s": 1.1, "outflow_g_s": 1.0}]}
check("window_rate: unequal windows weigh by duration ((2 x 0.5 + 1 x 0.6) / 1.1)",
      abs(rs.window_rate(wu, 0.0, 1.1) - 1.6 / 1.1) < 1e-12)
check("mass_out_at: outflow x duration summed to a window's end; None between ends",
      abs(rs.mass_out_at(wu, 0.5) - 1.0) < 1e-12 and abs(rs.mass_out_at(wu, 1.1) - 1.6) < 1e-12
      and rs.mass_out_at(wu, 0.8) is None and rs.mass_out_at(wu, 2.0) is None)
c, se = rs.ratio_change([6.0, 1.2, 2], [12.0, 0.3, 3])
check("ratio_change: 100 (a/b - 1) and 100 (a/b) sqrt(sd_a^2/(n_a a^2) + sd_b^2/(n_b b^2))",
      abs(c + 50.0) < 1e-12 and abs(se - 50.0 * math.sqrt(1.44 / 2 / 36 + 0.09 / 3 / 144)) < 1e-12)
check("difference_in_se: (a - b) / sqrt(sd_a^2/n_a + sd_b^2/n_b); None without a spread",
      abs(rs.difference_in_se([12.0, 0.3, 3], [12.6, 0.3, 3]) + 0.6 / math.sqrt(0.06)) < 1e-12
      and rs.difference_in_se([12.0, None, 1], [12.6, 0.3, 3]) is None)
stiff_recs = {"/r/stiff_23C_P0.0415": srec("incline_hightemp_check_stiff_23C", 1, [0, 1, 2, 3, 4, 12.0, 12.0]),
              "/r/stiff_23C_P0.0415_s2": srec("incline_hightemp_check_stiff_23C", 2, [0, 1, 2, 3, 4, 13.0, 13.0]),
              "/r/stiff_800C_P0.0415": srec("incline_hightemp_check_stiff_800C", 1, [0, 1, 2, 3, 4, 6.0, 6.0], ts=None, mf=6.0),
              "/r/stiff_800C_P0.0415_s2": srec("incline_hightemp_check_stiff_800C", 2, [0, 1, 2, 3, 4, 7.0, 7.0], mf=7.0)}
quick_recs = {"/q/23C_P0.0415": srec("incline_hightemp_quick_23C", 1, [0, 1, 2, 3, 4, 12.0, 14.0]),
              "/q/23C_P0.0415_s2": srec("incline_hightemp_quick_23C", 2, [0, 1, 2, 3, 4, 13.0, 15.0]),
              "/q/23C_P0.03": srec("incline_hightemp_quick_23C", 1, [0, 1, 2, 3, 4, 99.0, 99.0], period=0.03),
              "/q/800C_P0.0415": srec("incline_hightemp_quick_800C", 1, [0, 1, 2, 3, 4, 5.0, 5.0, 5.0, 5.0], t_end=4.5),
              "/q/800C_P0.0415_s2": srec("incline_hightemp_quick_800C", 2, [0, 1, 2, 3, 4, 6.0, 6.0, 6.0, 6.0], t_end=4.5)}
sl = rs.stiff_check_lines(stiff_recs, quick_recs)
row = lambda T, label: next((l for l in sl if l.startswith(f"| {T} | {label} |")), None)
z23 = (12.5 - 13.5) / math.sqrt(0.5 / 2 + 0.5 / 2)  # sd of (12, 13) and (13, 14) are both sqrt(0.5)
check("stiff_check_lines: per seed and mean rows, the quick seeds of the same period only, the span from the windows",
      sl[0].startswith(rs.STIFF_TITLE) and row(23, "E/1e3 seed 2").split(" | ")[9] == "13.00"
      and row(23, "**E/1e3**").split(" | ")[9] == "**12.50 +- 0.71**"
      and row(23, "quick (E/1e4)").split(" | ")[2] == "1, 2" and row(23, "quick (E/1e4)").split(" | ")[9] == "**13.50 +- 0.71**"
      and row(800, "E/1e3 seed 1").endswith("| 6.00 (not steady; 3.5 s) |")
      and row(800, "quick (E/1e4)").endswith("(2 of 2 steady; 4.5 s) |")
      and f"- 23 C, out 2.5-3.5 s: E/1e3 against quick {100 * (12.5 / 13.5 - 1):+.1f}% (SE {100 * 12.5 / 13.5 * math.sqrt(0.5 / 2 / 12.5 ** 2 + 0.5 / 2 / 13.5 ** 2):.1f} points; the difference is {z23:+.1f} standard errors)." in sl
      and f"- 800 C against 23 C, out 2.5-3.5 s, E/1e3: {100 * (6.5 / 12.5 - 1):+.1f}% (SE {100 * 6.5 / 12.5 * math.sqrt(0.5 / 2 / 6.5 ** 2 + 0.5 / 2 / 12.5 ** 2):.1f} points; 2 and 2 seeds)." in sl)

late_recs = {"/r/stiff_800C_P0.0415_5s": srec("incline_hightemp_check_stiff_800C", 1, [0, 1, 2, 3, 4, 6.0, 6.0, 4.0, 5.0, 6.0], t_end=5.0),
             "/r/stiff_800C_P0.0415_s2_5s": srec("incline_hightemp_check_stiff_800C", 2, [0, 1, 2, 3, 4, 7.0, 7.0, 5.0, 6.0, 7.0], t_end=5.0)}
quick_late = dict(quick_recs, **{
    "/q/800C_P0.0415": srec("incline_hightemp_quick_800C", 1, [0, 1, 2, 3, 4, 5.0, 5.0, 5.0, 5.0, 6.0], t_end=5.0),
    "/q/800C_P0.0415_s2": srec("incline_hightemp_quick_800C", 2, [0, 1, 2, 3, 4, 6.0, 6.0, 4.0, 5.0, 6.0], t_end=5.0),
    "/q/800C_P0.0415_s3": srec("incline_hightemp_quick_800C", 3, [0, 1, 2, 3, 4, 9.0, 9.0], t_end=3.5)})
sll = rs.stiff_check_lines(stiff_recs, quick_late, late=late_recs, late_span=(3.5, 5.0))
i_late = next(i for i, l in enumerate(sll) if l.startswith("Past 3.5 s: E/1e3 runs continued from their 3.5 s checkpoints to 5 s"))
lrow = lambda label: next((l for l in sll[i_late:] if l.startswith(f"| 800 | {label} |")), None)
# late span: E/1e3 seeds 5.0 and 6.0 g/s (sd sqrt(0.5)); quick seeds 1-2 (16/3 and 5) g/s, seed 3 ends at 3.5 s
q_late = [16.0 / 3, 5.0]
q_sd = math.sqrt(sum((x - sum(q_late) / 2) ** 2 for x in q_late))
c_late = 100 * (5.5 / (sum(q_late) / 2) - 1)
se_late = 100 * 5.5 / (sum(q_late) / 2) * math.sqrt(0.5 / 2 / 5.5 ** 2 + q_sd ** 2 / 2 / (sum(q_late) / 2) ** 2)
z_late = (5.5 - sum(q_late) / 2) / math.sqrt(0.5 / 2 + q_sd ** 2 / 2)
check("stiff_check_lines, late table: windows past 3.5 s, the quick seeds that reach its end only, no 23 C rows",
      lrow("E/1e3 seed 2").split(" | ")[3:7] == ["5.00", "6.00", "7.00", "6.00"]
      and lrow("**E/1e3**").split(" | ")[6] == "**5.50 +- 0.71**"
      and lrow("quick (E/1e4)").split(" | ")[2] == "1, 2"
      and lrow("quick (E/1e4)").split(" | ")[6] == f"**{sum(q_late) / 2:.2f} +- {q_sd:.2f}**"
      and not any(l.startswith("| 23 |") for l in sll[i_late:])
      and f"- 800 C, out 3.5-5 s: E/1e3 against quick {c_late:+.1f}% (SE {se_late:.1f} points; the difference is {z_late:+.1f} standard errors)." in sll
      and next(l for l in sll[:i_late] if l.startswith("| 800 | quick (E/1e4) |")).split(" | ")[2] == "1, 2, 3")

sin = rs.stiff_check_lines(
    {"/r/a": srec("incline_hightemp_check_stiff_800C", 1, [0] * 5 + [6.0, 6.0], ins=[0] * 5 + [8.0, 8.0]),
     "/r/a_s2": srec("incline_hightemp_check_stiff_800C", 2, [0] * 5 + [7.0, 7.0], ins=[0] * 5 + [9.0, 9.0])},
    {"/q/b": srec("incline_hightemp_quick_800C", 1, [0] * 5 + [6.0, 6.0], ins=[0] * 5 + [4.0, 4.0]),
     "/q/b_s2": srec("incline_hightemp_quick_800C", 2, [0] * 5 + [7.0, 7.0], ins=[0] * 5 + [5.0, 5.0])})
check("stiff_check_lines: the inflow's E/1e3 - quick line from the windows' inflow (8.5 against 4.5 g/s), the outflow's beside it",
      f"- 800 C, in 2.5-3.5 s: E/1e3 against quick {100 * (8.5 / 4.5 - 1):+.1f}% (SE {100 * 8.5 / 4.5 * math.sqrt(0.25 / 8.5 ** 2 + 0.25 / 4.5 ** 2):.1f} points; the difference is {4.0 / math.sqrt(0.5):+.1f} standard errors)." in sin
      and "- 800 C, out 2.5-3.5 s: E/1e3 against quick +0.0% (SE 10.9 points; the difference is +0.0 standard errors)." in sin)

sps = rs.stiff_check_lines(stiff_recs, quick_recs,
    spread_stiff={"/s/a": srec("incline_hightemp_check_spread_stiff_800C", 1, [0] * 5 + [9.0, 9.0])},
    spread={"/s/b": srec("incline_hightemp_check_spread_800C", 1, [0] * 5 + [8.0, 8.0]),
            "/s/b_s2": srec("incline_hightemp_check_spread_800C", 2, [0] * 5 + [7.0, 7.0]),
            "/s/c": srec("incline_hightemp_check_spread_stiff_800C", 2, [0] * 5 + [99.0, 99.0])})
i_sp = next(i for i, l in enumerate(sps) if l.startswith("With room to spread"))
check("stiff_check_lines, check_spread table: E/1e3 against E/1e4 check_spread; a check_spread_stiff run is not an E/1e4 one; one seed, no mean row",
      next(l for l in sps[i_sp:] if l.startswith("| 800 | check_spread E/1e4 |")).split(" | ")[2] == "1, 2"
      and next(l for l in sps[i_sp:] if l.startswith("| 800 | check_spread E/1e4 |")).split(" | ")[9] == "**7.50 +- 0.71**"
      and any(l.startswith("| 800 | check_spread E/1e3 seed 1 | 1 |") for l in sps[i_sp:])
      and not any(l.startswith("| 800 | **check_spread E/1e3** |") for l in sps[i_sp:])  # no mean row for one seed
      and "- 800 C, out 2.5-3.5 s: check_spread E/1e3 against check_spread E/1e4 +20.0% (SE 8.0 points; one seed of check_spread E/1e3, so the SE holds only the other side's seed spread)." in sps
      and not any("check_spread" in l for l in sl))

sp23 = rs.stiff_check_lines(stiff_recs, quick_recs,
    spread_stiff={"/s/a": srec("incline_hightemp_check_spread_stiff_800C", 1, [0] * 5 + [9.0, 9.0]),
                  "/s/a_s2": srec("incline_hightemp_check_spread_stiff_800C", 2, [0] * 5 + [8.0, 8.0]),
                  "/s/d": srec("incline_hightemp_check_spread_stiff_23C", 1, [0] * 5 + [12.0, 12.0])},
    spread={"/s/b": srec("incline_hightemp_check_spread_800C", 1, [0] * 5 + [8.0, 8.0]),
            "/s/b_s2": srec("incline_hightemp_check_spread_800C", 2, [0] * 5 + [7.0, 7.0]),
            "/s/e": srec("incline_hightemp_check_spread_23C", 1, [0] * 5 + [12.0, 12.0]),
            "/s/e_s2": srec("incline_hightemp_check_spread_23C", 2, [0] * 5 + [13.0, 13.0])})
i_sp23 = next(i for i, l in enumerate(sp23) if l.startswith("With room to spread"))
# E/1e4: 7.5 +- sqrt(0.5) (2) against 12.5 +- sqrt(0.5) (2); E/1e3: 8.5 +- sqrt(0.5) (2) against 12 (1 seed, no spread)
se_q = 100 * 7.5 / 12.5 * math.sqrt(0.5 / 2 / 7.5 ** 2 + 0.5 / 2 / 12.5 ** 2)
se_s = 100 * 8.5 / 12.0 * math.sqrt(0.5 / 2 / 8.5 ** 2)
check("stiff_check_lines, check_spread table: each form's 800 C change from 23 C, E/1e4 first; the E/1e3 strip's own lines untouched",
      sp23[i_sp23:].count(f"- 800 C against 23 C, out 2.5-3.5 s, check_spread E/1e4: {100 * (7.5 / 12.5 - 1):+.1f}% (SE {se_q:.1f} points; 2 and 2 seeds).") == 1
      and sp23[i_sp23:].index(f"- 800 C against 23 C, out 2.5-3.5 s, check_spread E/1e3: {100 * (8.5 / 12.0 - 1):+.1f}% (SE {se_s:.1f} points, from the seed spread at 800 C alone; 2 and 1 seeds).")
      > sp23[i_sp23:].index(f"- 800 C against 23 C, out 2.5-3.5 s, check_spread E/1e4: {100 * (7.5 / 12.5 - 1):+.1f}% (SE {se_q:.1f} points; 2 and 2 seeds).")
      and [l for l in sp23[:i_sp23] if "against 23 C" in l] == [l for l in sl if "against 23 C" in l]
      and not any("against 23 C" in l for l in sps[i_sp:]))  # no 23 C check_spread_stiff run, no line
# check_spread E/1e3 runs continued in place past 3.5 s: a late table from the same records, against
# the E/1e4 seeds that reach 5 s (800 C), and where none does (23 C) the late rate against E/1e4's
# 2.5-3.5 s rate, said to be two windows.
spl = rs.stiff_check_lines(stiff_recs, quick_recs,
    spread_stiff={"/s/d": srec("incline_hightemp_check_spread_stiff_23C", 1, [0] * 5 + [11.0, 11.0, 12.0, 12.0, 12.0], t_end=5.0),
                  "/s/d_s2": srec("incline_hightemp_check_spread_stiff_23C", 2, [0] * 5 + [11.0, 11.0, 13.0, 13.0, 13.0], t_end=5.0),
                  "/s/f": srec("incline_hightemp_check_spread_stiff_800C", 1, [0] * 5 + [8.0, 8.0, 6.0, 6.0, 6.0], t_end=5.0),
                  "/s/g": srec("incline_hightemp_check_spread_stiff_800C", 2, [0] * 5 + [8.0, 8.0])},
    spread={"/s/e": srec("incline_hightemp_check_spread_23C", 1, [0] * 5 + [12.0, 12.0]),
            "/s/e_s2": srec("incline_hightemp_check_spread_23C", 2, [0] * 5 + [13.0, 13.0]),
            "/s/h": srec("incline_hightemp_check_spread_800C", 1, [0] * 5 + [7.0, 7.0, 5.0, 5.0, 5.0], t_end=5.0),
            "/s/h_s2": srec("incline_hightemp_check_spread_800C", 2, [0] * 5 + [6.0, 6.0, 4.0, 4.0, 4.0], t_end=5.0)})
i_spl = next((i for i, l in enumerate(spl) if l.startswith("check_spread at E/1e3 past 3.5 s")), None)
late_rows = spl[i_spl:] if i_spl is not None else []
z_cross = (12.5 - 12.5) / math.sqrt(0.5 / 2 + 0.5 / 2)
check("stiff_check_lines, check_spread past 3.5 s: the late table from the same records; 800 C against the E/1e4 seeds "
      "that reach 5 s; 23 C (no E/1e4 seed past 3.5 s) against E/1e4's 2.5-3.5 s rate, said so; the 3.5 s-only seed left out",
      i_spl is not None
      and next(l for l in late_rows if l.startswith("| 23 | **check_spread E/1e3** |")).split(" | ")[6] == "**12.50 +- 0.71**"
      and not any(l.startswith("| 23 | check_spread E/1e4") for l in late_rows)
      and next(l for l in late_rows if l.startswith("| 800 | check_spread E/1e3 seed 1 |")).split(" | ")[6] == "6.00"
      and not any(l.startswith("| 800 | check_spread E/1e3 seed 2 |") for l in late_rows)
      and next(l for l in late_rows if l.startswith("| 800 | check_spread E/1e4 |")).split(" | ")[6] == "**4.50 +- 0.71**"
      and f"- 800 C, out 3.5-5 s: check_spread E/1e3 against check_spread E/1e4 {100 * (6.0 / 4.5 - 1):+.1f}% (SE {100 * 6.0 / 4.5 * math.sqrt(0.5 / 2 / 4.5 ** 2):.1f} points; one seed of check_spread E/1e3, so the SE holds only the other side's seed spread)." in late_rows
      and f"- 23 C: check_spread E/1e3 over 3.5-5 s against check_spread E/1e4 over 2.5-3.5 s (its runs end at 3.5 s): +0.0% (SE {100 * math.sqrt(0.5 / 2 / 12.5 ** 2 + 0.5 / 2 / 12.5 ** 2):.1f} points; the difference is {z_cross:+.1f} standard errors; 2 and 2 seeds)." in late_rows
      and not any(l.startswith("check_spread at E/1e3 past") for l in sp23))
# ... and Table 3.9's changes against the 23 C E/1e3 rate over 3.5-5 s (12.5 +- 0.71, 2 seeds):
# 800 C's two seeds give 8.0 +- 0 over 2.5-3.5 s, so -36.0%, SE 100 * (8.0 / 12.5) * sqrt(0.5 / 2) / 12.5.
check("stiff_check_lines, check_spread past 3.5 s: each temperature's 2.5-3.5 s E/1e3 rate against the 23 C E/1e3 rate "
      "over 3.5-5 s, worked by hand; only for E/1e3, and only with a 23 C run reaching 5 s",
      f"- 800 C over 2.5-3.5 s against 23 C over 3.5-5 s, check_spread E/1e3: {100 * (8.0 / 12.5 - 1):+.1f}% "
      f"(SE {100 * 8.0 / 12.5 * math.sqrt(0.5 / 2) / 12.5:.1f} points; 2 and 2 seeds)." in late_rows
      and sum(" against 23 C over 3.5-5 s" in l for l in late_rows) == 1
      # the same window on both sides where the hot run reaches 5 s: 800 C seed 1's 6.0 against 12.5 +- 0.71
      and f"- 800 C against 23 C, out 3.5-5 s, check_spread E/1e3: {100 * (6.0 / 12.5 - 1):+.1f}% (SE "
          f"{100 * 6.0 / 12.5 * math.sqrt(0.5 / 2) / 12.5:.1f} points, from the seed spread at 23 C alone; 1 and 2 seeds)." in late_rows
      and rs._against_late_23C_lines({800: {"stiff": [8.0, 0.0, 2]}}, {800: {"stiff": [6.0, 0.0, 1]}}, (2.5, 3.5), (3.5, 5.0), "x") == []
      and rs._against_late_23C_lines({800: {"stiff": [8.0, None, 1]}}, {23: {"stiff": [10.0, None, 1]}}, (2.5, 3.5), (3.5, 5.0), "x")
      == ["- 800 C over 2.5-3.5 s against 23 C over 3.5-5 s, x: -20.0% (one seed each, so no SE; 1 and 1 seeds)."])
check("_against_quick_lines: one seed of each form gives no SE, not SE 0.0 with 'the other side's' spread",
      rs._against_quick_lines({800: {"stiff": [8.0, None, 1], "quick": [10.0, None, 1]}}, (2.5, 3.5))
      == ["- 800 C, out 2.5-3.5 s: E/1e3 against quick -20.0% (one seed each, so no SE)."])
# the cross-window line of _spread_late_lines words its SE as _against_quick_lines does: here one
# 23 C E/1e3 seed reaches 5 s (12.0) against two E/1e4 seeds over 2.5-3.5 s (12.5 +- sqrt(0.5))
one_late = rs.stiff_check_lines(stiff_recs, quick_recs,
    spread_stiff={"/s/d": srec("incline_hightemp_check_spread_stiff_23C", 1, [0] * 5 + [11.0, 11.0, 12.0, 12.0, 12.0], t_end=5.0)},
    spread={"/s/e": srec("incline_hightemp_check_spread_23C", 1, [0] * 5 + [12.0, 12.0]),
            "/s/e_s2": srec("incline_hightemp_check_spread_23C", 2, [0] * 5 + [13.0, 13.0])})
check("_spread_late_lines: a cross-window change with one seed on one side names that side, as _against_quick_lines does",
      f"- 23 C: check_spread E/1e3 over 3.5-5 s against check_spread E/1e4 over 2.5-3.5 s (its runs end at 3.5 s): "
      f"{100 * (12.0 / 12.5 - 1):+.1f}% (SE {100 * 12.0 / 12.5 * math.sqrt(0.5 / 2 / 12.5 ** 2):.1f} points; one seed of "
      "check_spread E/1e3, so the SE holds only the other side's seed spread; 1 and 2 seeds)." in one_late)
one_each = rs._against_23C_lines({23: {"stiff": [12.0, None, 1]}, 800: {"stiff": [8.0, None, 1]}}, (2.5, 3.5))
check("_against_23C_lines: one seed on each side gives no SE, not SE 0.0",
      one_each == ["- 800 C against 23 C, out 2.5-3.5 s, E/1e3: -33.3% (one seed each, so no SE; 1 and 1 seeds)."])

with tempfile.TemporaryDirectory() as tmp:
    rpt = os.path.join(tmp, "r.md")
    open(rpt, "w").write("a\n**T** old\nold 2\n**E** end\nz\n")
    same_before = rs.rewrite_marked_block(rpt, "**T**", "**E**", ["**T** old", "old 2"], "block", check=True)[0]
    differs = not rs.rewrite_marked_block(rpt, "**T**", "**E**", ["**T** new"], "block", check=True)[0]
    rs.rewrite_marked_block(rpt, "**T**", "**E**", ["**T** new", ""], "block")
    replaced = open(rpt).read() == "a\n**T** new\n\n**E** end\nz\n"
    open(rpt, "w").write("a\n**E** end\n")
    rs.rewrite_marked_block(rpt, "**T**", "**E**", ["**T** ins"], "block", insert=True)
    inserted = open(rpt).read() == "a\n**T** ins\n**E** end\n"
    def refused(text, **kw):
        open(rpt, "w").write(text)
        try:
            rs.rewrite_marked_block(rpt, "**T**", "**E**", ["x"], "block", **kw)
        except SystemExit:
            return True
        return False
    check("rewrite_marked_block: check mode, replacement up to the end marker, insertion before it; missing or repeated markers refused",
          same_before and differs and replaced and inserted and refused("a\n**E**\n") and refused("**T**\n**T**\n**E**\n", insert=True)
          and refused("**T**\nz\n") and refused("a\n**E**\n**E**\n", insert=True))

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all report-table checks passed")
