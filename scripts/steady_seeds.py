#!/usr/bin/python3
"""The Chapter 3 quick-strip runs taken to steady state, for every temperature and seed asked:
runs the ones whose directory holds no completed summary.json, a few at a time on the local
cores (one OpenMP thread each), then tabulates them all with scripts/long_run_table.py --merge.

Each run is the quick case with the long-run settings of docs/cases/incline_hightemp.md
("Session 10"): outlet removal batched within 100 steps, and a duration long enough for the
outflow to settle at that temperature (23-400 C: 3.5 s; 600 C: 4 s; 800 C: 5 s, where the held
mass settles only from about 2.5 s). Directories: RUNS/<T>C_P0.03 (seed 1), RUNS/<T>C_P0.03_s<seed>.

Usage: scripts/steady_seeds.py RUNS [--temperatures 23 800] [--seeds 1 2 3] [--jobs 2] [--period P]
                               [--gransol build/gransol] [--json docs/report/incline_long.json] [--dry-run]
A run stopped part-way (SIGTERM, a session's end) left its checkpoint in RUNS/<dir>/checkpoints;
the next call resumes it from there (`gransol run --restart`, bit-exact) instead of refusing the
directory; its log is appended to; a directory a live process still writes is refused
(scripts/resumable_runs.py). The case checkpoints every 0.5 s of simulated time.
--period P sets period_s of every repeating insertion region of the case (regions 1-3) to P
seconds, in directories RUNS/<T>C_P<P>[_s<seed>] (the 23 C calibration of the period; without it
the case's own period, 0.03 s).
Cost, measured (sessions 10-12, one thread each, both cores busy): 31-44 min a run; 15 runs (5
temperatures x 3 seeds) are about 9 core-hours.
"""
import argparse, functools, os, subprocess, sys, tomllib

DURATION_S = {23: 3.5, 200: 3.5, 400: 3.5, 600: 4.0, 800: 5.0}
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from resumable_runs import checkpoint, completed, refuse_unresumable, resume_options, run_all  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("runs")
ap.add_argument("--temperatures", type=int, nargs="+", default=sorted(DURATION_S))
ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
ap.add_argument("--jobs", type=int, default=2)
ap.add_argument("--gransol", default=os.path.join(ROOT, "build", "gransol"))
ap.add_argument("--json", default=os.path.join(ROOT, "docs", "report", "incline_long.json"))
ap.add_argument("--dry-run", action="store_true", help="print the commands of the missing runs and stop")
ap.add_argument("--period", type=float, help="insertion period of regions 1-3, s (default: the case's)")
args = ap.parse_args()
if args.period is not None and not args.period > 0:
    sys.exit(f"steady_seeds.py: --period {args.period}: must be a positive time in seconds")

for T in args.temperatures:
    if T not in DURATION_S:
        sys.exit(f"steady_seeds.py: --temperatures {T}: no case cases/incline_hightemp/quick_{T}C.toml "
                 f"(the thesis's temperatures are {sorted(DURATION_S)})")
if any(s < 1 for s in args.seeds):
    sys.exit("steady_seeds.py: --seeds must be 1 or more")


def case_path(T):
    return os.path.join(ROOT, "cases", "incline_hightemp", f"quick_{T}C.toml")


@functools.cache
def case_inserts(T):
    """the case's [[insert]] tables, read once"""
    with open(case_path(T), "rb") as fh:
        return tomllib.load(fh).get("insert", [])


def period_sets(T):
    """--set options giving every insertion region with a period_s the period asked (none without --period)"""
    if args.period is None:
        return []
    idx = [i for i, r in enumerate(case_inserts(T)) if "period_s" in r]
    if not idx:
        sys.exit(f"steady_seeds.py: {case_path(T)} has no repeating insertion region (period_s) for --period")
    return [x for i in idx for x in ("--set", f"insert.{i}.period_s={args.period!r}")]


def case_period(T):
    """the insertion period of the case's repeating regions, s (they share one)"""
    periods = {r["period_s"] for r in case_inserts(T) if "period_s" in r}
    if len(periods) != 1:
        sys.exit(f"steady_seeds.py: {case_path(T)}: expected one period_s over its repeating regions, found {sorted(periods)}")
    return periods.pop()


def run_dir(T, seed):
    # Named by the period the run uses: --period, else the case's own (0.0415 s since session 25)
    return os.path.join(args.runs, f"{T}C_P{case_period(T) if args.period is None else args.period:g}" + ("" if seed == 1 else f"_s{seed}"))


def command(T, seed):
    d = run_dir(T, seed)
    return [args.gransol, "run", case_path(T), "--out", d,
            "--threads", "1", "--set", f"run.duration_s={DURATION_S[T]}", "--set", "contact.outlet_delete_within_steps=100",
            "--set", f"run.seed={seed}"] + period_sets(T) + resume_options(d)


todo = [(T, s) for T in args.temperatures for s in args.seeds if not completed(run_dir(T, s))]
refuse_unresumable([run_dir(T, s) for T, s in todo], "steady_seeds.py")
print(f"{len(todo)} run(s) to do: " + (", ".join(f"{T} C seed {s}" + (" (resumed)" if checkpoint(run_dir(T, s)) else "")
                                                 for T, s in todo) or "none"))
if args.dry_run:
    for T, s in todo:
        print(" ".join(command(T, s)))
    sys.exit(0)
os.makedirs(args.runs, exist_ok=True)
rcs = run_all(args.jobs, [(f"{T} C seed {s}", run_dir(T, s), command(T, s)) for T, s in todo])
done = [run_dir(T, s) for T in args.temperatures for s in args.seeds if completed(run_dir(T, s))]
if done:
    subprocess.run([sys.executable, os.path.join(HERE, "long_run_table.py"), "--gransol", args.gransol, "--until", "2.5",
                    "--merge", "--json", args.json] + done, check=True)
sys.exit(1 if any(rcs) else 0)
