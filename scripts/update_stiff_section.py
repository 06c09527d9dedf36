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
import argparse, json, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_series as rs  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REPORT_DIR = os.path.join(ROOT, "docs", "report")
ap = argparse.ArgumentParser()
ap.add_argument("--stiff", default=os.path.join(REPORT_DIR, rs.STIFF_RECORD))
ap.add_argument("--quick", nargs="+", help="quick-strip records (default: docs/report/incline_long_*_history_fix.json)")
ap.add_argument("--late", default=os.path.join(REPORT_DIR, rs.STIFF_LATE_RECORD),
                help="records of E/1e3 runs continued past the span (used if the file exists)")
ap.add_argument("--spread-stiff", default=os.path.join(REPORT_DIR, rs.SPREAD_STIFF_RECORD),
                help="records of check_spread at E/1e3 (used if the file exists)")
ap.add_argument("--spread", default=os.path.join(REPORT_DIR, rs.SPREAD_RECORD), help="records of check_spread at E/1e4")
ap.add_argument("--span", type=float, nargs=2, default=list(rs.STIFF_SPAN_S))
ap.add_argument("--late-span", type=float, nargs=2, default=list(rs.STIFF_LATE_SPAN_S))
ap.add_argument("--report", default=os.path.join(REPORT_DIR, "thesis_report.md"))
ap.add_argument("--check", action="store_true")
args = ap.parse_args()

stiff = json.load(open(args.stiff))
quick = rs.load_records(args.quick if args.quick else rs.quick_records(REPORT_DIR))
late = json.load(open(args.late)) if os.path.exists(args.late) else None
spread_stiff = json.load(open(args.spread_stiff)) if os.path.exists(args.spread_stiff) else None
spread = json.load(open(args.spread)) if spread_stiff else None
block = rs.stiff_check_lines(stiff, quick, tuple(args.span), late, tuple(args.late_span), spread_stiff, spread)
text = open(args.report).read().rstrip("\n").split("\n")
ends = [i for i, l in enumerate(text) if l.startswith(rs.STIFF_END)]
if len(ends) != 1:
    sys.exit(f"update_stiff_section.py: {args.report}: expected one line starting '{rs.STIFF_END}', found {len(ends)}")
starts = [i for i, l in enumerate(text) if l.startswith(rs.STIFF_TITLE)]
if len(starts) > 1 or (starts and starts[0] > ends[0]):
    sys.exit(f"update_stiff_section.py: {args.report}: expected at most one line starting '{rs.STIFF_TITLE}', before line {ends[0] + 1}")
a, b = (starts[0] if starts else ends[0]), ends[0]
new = text[:a] + block + text[b:]
if args.check:
    same = new == text
    print(f"report's E/1e3 block {'matches' if same else 'differs from'} the JSON")
    sys.exit(0 if same else 1)
open(args.report, "w").write("\n".join(new) + "\n")
print(f"rewrote lines {a + 1}-{b} of {args.report}")
