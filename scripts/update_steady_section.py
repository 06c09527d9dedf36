#!/usr/bin/python3
"""Rewrites, in place, the steady-state part of docs/report/thesis_report.md (the runs taken past
2.5 s, Tables 3.9-3.10 at steady state, the insertion period's calibration) from
docs/report/incline_long.json, without the run directories the rest of the report is built from
(they do not outlive a session). The part starts at the line "**Runs taken past 2.5 s**" and ends
before the Figure 3.7 image; scripts/report_thesis.py writes the same lines (run_series.steady_section).

Usage: scripts/update_steady_section.py [--json docs/report/incline_long.json] [--report docs/report/thesis_report.md] [--check]
(--check: exit 1 if the report is not what the JSON gives, write nothing)
"""
import argparse, json, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_series import rewrite_marked_block, steady_section  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ap = argparse.ArgumentParser()
ap.add_argument("--json", default=os.path.join(ROOT, "docs", "report", "incline_long.json"))
ap.add_argument("--report", default=os.path.join(ROOT, "docs", "report", "thesis_report.md"))
ap.add_argument("--check", action="store_true")
args = ap.parse_args()

START, END = "**Runs taken past 2.5 s**", "![Figure 3.7 form"
section = steady_section(json.load(open(args.json)), os.path.dirname(os.path.abspath(args.report))) + [""]
ok, msg = rewrite_marked_block(args.report, START, END, section, "steady section", args.check)
print(msg)
sys.exit(0 if ok else 1)
