#!/usr/bin/python3
"""Rewrites, in place, the block of docs/report/thesis_report.md that compares the quick Chapter 3
strip (E/1e4) with the E/1e3 strip, both run from the empty plane (run_series.stiff_check_lines),
from the run records beside the report, without the run directories (they do not outlive a
session): docs/report/incline_stiff.json (check_stiff_<T>C runs) and
docs/report/incline_long_<T>C_history_fix.json (the quick seeds) and, if it exists,
docs/report/incline_stiff_late.json (E/1e3 runs continued past 3.5 s) and
docs/report/incline_spread_stiff.json (check_spread at E/1e3, against incline_spread_long.json), all written by
scripts/long_run_table.py. The block starts at its title line and ends before the line
"**Runs taken past 2.5 s**"; a report without the block gets it inserted before that line.
scripts/report_thesis.py writes the same lines.

Usage: scripts/update_stiff_section.py [--stiff docs/report/incline_stiff.json]
                                       [--quick docs/report/incline_long_23C_history_fix.json ...]
                                       [--late docs/report/incline_stiff_late.json]
                                       [--spread-stiff docs/report/incline_spread_stiff.json] [--spread docs/report/incline_spread_long.json]
                                       [--span 2.5 3.5] [--late-span 3.5 5.0] [--report docs/report/thesis_report.md] [--check]
(--span: the steady window, s; --late-span: the window past it, s; --check: exit 1 if the report is not what the records give, write nothing)
"""
import argparse, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_series as rs  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REPORT_DIR = os.path.join(ROOT, "docs", "report")
ap = argparse.ArgumentParser()
ap.add_argument("--stiff", help=f"check_stiff records (default: docs/report/{rs.STIFF_RECORD})")
ap.add_argument("--quick", nargs="+", help="quick-strip records (default: docs/report/incline_long_*_history_fix.json)")
ap.add_argument("--late", help=f"records of E/1e3 runs continued past the span (default: docs/report/{rs.STIFF_LATE_RECORD}, if it exists)")
ap.add_argument("--spread-stiff", help=f"records of check_spread at E/1e3 (default: docs/report/{rs.SPREAD_STIFF_RECORD}, if it exists)")
ap.add_argument("--spread", help=f"records of check_spread at E/1e4 (default: docs/report/{rs.SPREAD_RECORD})")
ap.add_argument("--span", type=float, nargs=2, default=list(rs.STIFF_SPAN_S))
ap.add_argument("--late-span", type=float, nargs=2, default=list(rs.STIFF_LATE_SPAN_S))
ap.add_argument("--report", default=os.path.join(REPORT_DIR, "thesis_report.md"))
ap.add_argument("--check", action="store_true")
args = ap.parse_args()

block = rs.stiff_block(REPORT_DIR, args.stiff, args.quick, args.late, args.spread_stiff, args.spread,
                       tuple(args.span), tuple(args.late_span))
if not block:
    sys.exit("update_stiff_section.py: no check_stiff record or no quick-strip record")
ok, msg = rs.rewrite_marked_block(args.report, rs.STIFF_TITLE, rs.STIFF_END, block, "E/1e3 block", args.check, insert=True)
print(msg)
sys.exit(0 if ok else 1)
