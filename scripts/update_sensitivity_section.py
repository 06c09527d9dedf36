#!/usr/bin/python3
"""Rewrites, in place, the Table 2.3 part of docs/report/thesis_report.md (from its line "## Table 2.3"
to the next "## " heading) from docs/report/sensitivity_quick.json, without the run directories the
rest of the report is built from. With --runs it first recomputes that JSON and the section's
figure from the quick runs (scripts/sensitivity_report.py: the same functions report_thesis.py
--sensitivity calls). The L140, E100, L320 and side-wall checks come from their records beside the
report (sensitivity_check_L140.json, sensitivity_check_E100.json, sensitivity_check_L320*.json,
sensitivity_check_walls.json, sensitivity_check_inlet.json,
sensitivity_check_liggghts.json).

Usage: scripts/update_sensitivity_section.py [--runs DIR [--about TEXT] [--roi X0 X1] [--from T0]]
                                             [--json docs/report/sensitivity_quick.json]
                                             [--report docs/report/thesis_report.md] [--check]
(--check: exit 1 if the report is not what the JSON gives, write nothing.) Units: ROI in m, T0 in s.
"""
import argparse, json, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sensitivity_report as sr  # noqa: E402
from run_series import rewrite_heading_section  # noqa: E402

SECTION_TITLE = sr.SECTION_TITLE
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ap = argparse.ArgumentParser()
ap.add_argument("--runs", help="directory of quick_<variant>_s<seed> runs: recompute the JSON and the figure")
ap.add_argument("--about", help="with --runs: a note on the runs (their build), printed after the section's first paragraph")
ap.add_argument("--roi", type=float, nargs=2, default=[0.035, 0.065], help="with --runs: region of interest in x, m")
ap.add_argument("--from", dest="t0", type=float, default=0.09, help="with --runs: start of the averaging window, s")
ap.add_argument("--json", default=os.path.join(ROOT, "docs", "report", "sensitivity_quick.json"))
ap.add_argument("--report", default=os.path.join(ROOT, "docs", "report", "thesis_report.md"))
ap.add_argument("--check", action="store_true")
args = ap.parse_args()
if args.runs and args.check:
    sys.exit("update_sensitivity_section.py: --check compares with the JSON as it is; it does not take --runs")

out_dir = os.path.dirname(os.path.abspath(args.report))
figure_name = "table2_3_sensitivity_quick.png"
if args.runs:
    sens = sr.collect(args.runs, args.roi[0], args.roi[1], args.t0)
    if "control" not in sens:
        sys.exit(f"update_sensitivity_section.py: {args.runs}: no completed quick_control_s<seed> run")
    rec = sr.record(sens, args.about)
    rec[sr.SECTION_KEY] = {"runs": args.runs, "roi_m": args.roi, "from_s": args.t0,
                           "figure": figure_name if sr.figure(sens, rec, os.path.join(out_dir, figure_name), args.t0) else None}
    json.dump(rec, open(args.json, "w"), indent=1)
rec = sr.load_record(args.json)
meta = rec.get(sr.SECTION_KEY)
if not meta:
    sys.exit(f"update_sensitivity_section.py: {args.json}: no '{sr.SECTION_KEY}' entry (runs, roi_m, from_s); "
             "rebuild it with --runs DIR or scripts/report_thesis.py --sensitivity DIR")
checks = {}
for k in ("L140", "E100"):
    p = os.path.join(out_dir, f"sensitivity_check_{k}.json")
    checks[k] = json.load(open(p)) if os.path.exists(p) else None
section = [SECTION_TITLE, ""] + sr.section_lines(rec, meta["runs"], meta["roi_m"][0], meta["roi_m"][1], meta["from_s"],
                                                 checks["L140"], checks["E100"], meta.get("figure"),
                                                 sr.load_length_checks(out_dir), sr.load_check(out_dir, sr.WALLS_CHECK),
                                                 sr.load_check(out_dir, sr.INLET_CHECK), sr.load_check(out_dir, sr.LIGGGHTS_CHECK))
ok, msg = rewrite_heading_section(args.report, SECTION_TITLE, section, "Table 2.3", args.check)
print(msg)
sys.exit(0 if ok else 1)
