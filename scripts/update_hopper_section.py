#!/usr/bin/python3
"""Rewrites, in place, the hopper part of docs/report/thesis_report.md (from its line "## Figure 2.12"
to the next "## " heading or the end) from docs/report/hopper_quick.json, without the run
directories the rest of the report is built from. With --runs it first recomputes that JSON and the
section's figures from the hopper runs (scripts/hopper_transient.py, with a gransol binary for
Figure 2.12); scripts/report_thesis.py --hopper writes the same lines (hopper_transient.report_section).

Usage: scripts/update_hopper_section.py [--runs DIR --gransol BIN [--seed1-record JSON]] [--json docs/report/hopper_quick.json]
                                        [--report docs/report/thesis_report.md] [--check]
(--check: exit 1 if the report is not what the JSON gives, write nothing)
--seed1-record JSON: a model whose seed 1 has no directory under DIR takes seed 1 from JSON (a
hopper_transient record whose detailed run is seed 1, such as docs/report/hopper_quick.json itself:
it is read before it is rewritten, and the rewrite keeps its seed-1 parts, so the command can be
repeated as more seeds finish; docs/cases/hopper.md "Session 42").
"""
import argparse, json, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hopper_transient  # noqa: E402
from run_series import rewrite_heading_section  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ap = argparse.ArgumentParser()
ap.add_argument("--runs", help="directory of the hopper runs (*cdt*, *epsd2*): recompute the JSON and figures")
ap.add_argument("--gransol", default=os.path.join(ROOT, "build", "gransol"))
ap.add_argument("--json", default=os.path.join(ROOT, "docs", "report", "hopper_quick.json"))
ap.add_argument("--report", default=os.path.join(ROOT, "docs", "report", "thesis_report.md"))
ap.add_argument("--seed1-record", help="with --runs: seed 1 from this record where DIR has no seed-1 directory")
ap.add_argument("--check", action="store_true")
args = ap.parse_args()
if args.seed1_record and not args.runs:
    sys.exit("update_hopper_section.py: --seed1-record goes with --runs")
if args.runs and args.check:
    sys.exit("update_hopper_section.py: --check compares with the JSON as it is; it does not take --runs")

if args.runs:
    _, doc = hopper_transient.hopper_report(args.runs, os.path.dirname(args.report), every=0.25, gransol=args.gransol,
                                            write_text=False, record=args.seed1_record)
    json.dump(doc, open(args.json, "w"), indent=1)
doc = json.load(open(args.json))
ok, msg = rewrite_heading_section(args.report, hopper_transient.SECTION_TITLE, hopper_transient.report_section(doc), "hopper", args.check)
print(msg)
sys.exit(0 if ok else 1)
