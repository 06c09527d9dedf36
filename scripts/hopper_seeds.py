#!/usr/bin/python3
"""The Chapter 2 quick hopper pair (cases/hopper/quick_{cdt,epsd2}.toml) on several seeds, run in
restartable segments: a 5 s release is 4.1-4.3 hours of one core here (session 37, docs/cases/hopper.md),
longer than what a session leaves free, so each call runs or resumes the runs asked for and stops cleanly when told to.

For every model and seed whose directory holds no completed summary.json it starts the case
(seed 1 in RUNS/quick_<model>, seed s in RUNS/quick_<model>_s<s>), or resumes it from the
checkpoint a stopped run left (`gransol run --restart`, bit-exact; the log is appended to), a few
at a time on the local cores, one OpenMP thread each. The runs checkpoint every
--checkpoint-every seconds of simulated time (default 0.05 s, about 2.5 minutes of one core in
session 36), so a machine that goes away loses little; SIGTERM to a run (or to this script, which passes it on)
writes a checkpoint at once (docs/reliability.md).

--duration-s D runs each release to D seconds instead of the case's 5.015 s: a run that completed
shorter is continued from its checkpoints/final.h5 (`--restart` with a longer run.duration_s,
bit-exact, docs/reliability.md), and one stopped part-way through such a continuation from whichever
of its checkpoint.h5 and final.h5 is newer. Session 38 took seed 1 on to 6.015 s this way, to see
whether the plane's outflow settles after 5 s (docs/cases/hopper.md).

Usage: scripts/hopper_seeds.py RUNS [--models cdt epsd2] [--seeds 1 2 3] [--jobs 2]
                               [--checkpoint-every 0.05] [--duration-s D] [--gransol build/gransol] [--dry-run]
Then scripts/hopper_transient.py RUNS reads the runs, finished or not.
"""
import argparse, json, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from resumable_runs import checkpoint, completed, refuse_unresumable, run_all  # noqa: E402

MODELS = ("cdt", "epsd2")
# a completed run whose summary's t_end_s is within this of --duration-s reached it: t_end is a whole
# number of 1.5e-6 s steps, and durations asked for differ by hundredths of a second
REACHED_TOL_S = 1e-4


def run_dir(runs, model, seed):
    """seed 1 keeps the name the single-seed runs had (hopper_transient.py reads *cdt* / *epsd2*)"""
    return os.path.join(runs, f"quick_{model}" + ("" if seed == 1 else f"_s{seed}"))


def t_end(d):
    """the simulated time a completed run's summary.json reached (None if it has none)"""
    try:
        with open(os.path.join(d, "summary.json")) as fh:
            return float(json.load(fh)["observables"]["t_end_s"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def done(d, duration_s):
    """completed, and (with --duration-s) as far as asked"""
    if not completed(d):
        return False
    if duration_s is None:
        return True
    t = t_end(d)
    return t is not None and t >= duration_s - REACHED_TOL_S


def restart_file(d, duration_s):
    """the checkpoint to continue d from: a stopped run's checkpoint.h5; for a completed run taken
    further (--duration-s), the newer of its final.h5 and checkpoint.h5 (the latter is newer when
    the continuation itself was stopped part-way)"""
    final = os.path.join(d, "checkpoints", "final.h5")
    if duration_s is not None and completed(d) and os.path.isfile(final):
        ck = checkpoint(d)
        return ck if ck and os.path.getmtime(ck) > os.path.getmtime(final) else final
    return checkpoint(d)


def command(gransol, runs, model, seed, every_s, duration_s=None):
    d = run_dir(runs, model, seed)
    f = restart_file(d, duration_s)
    return ([gransol, "run", os.path.join(ROOT, "cases", "hopper", f"quick_{model}.toml"), "--out", d,
             "--threads", "1", "--set", f"run.seed={seed}",
             "--set", f"output.checkpoint_interval_s={every_s!r}"] +
            (["--set", f"run.duration_s={duration_s!r}"] if duration_s is not None else []) +
            (["--restart", f] if f else []))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("runs")
    ap.add_argument("--models", nargs="+", default=list(MODELS), choices=MODELS)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--checkpoint-every", type=float, default=0.05, help="simulated seconds between checkpoints")
    ap.add_argument("--duration-s", type=float, default=None,
                    help="simulated seconds of release (default: the case's 5.015 s); completed shorter runs are continued")
    ap.add_argument("--gransol", default=os.path.join(ROOT, "build", "gransol"))
    ap.add_argument("--dry-run", action="store_true", help="print the commands of the runs to do and stop")
    a = ap.parse_args(argv)
    if any(s < 1 for s in a.seeds):
        sys.exit("hopper_seeds.py: --seeds must be 1 or more")
    if not a.checkpoint_every > 0:
        sys.exit(f"hopper_seeds.py: --checkpoint-every {a.checkpoint_every}: must be a positive time in seconds")
    if a.duration_s is not None and not a.duration_s > 0:
        sys.exit(f"hopper_seeds.py: --duration-s {a.duration_s}: must be a positive time in seconds")
    # seed-major order: both models of a seed run side by side, so a pair is complete first
    todo = [(m, s) for s in a.seeds for m in a.models if not done(run_dir(a.runs, m, s), a.duration_s)]
    refuse_unresumable([run_dir(a.runs, m, s) for m, s in todo], "hopper_seeds.py")
    print(f"{len(todo)} run(s) to do: " + (", ".join(
        f"{m} seed {s}" + (f" (continued to {a.duration_s:g} s)" if completed(run_dir(a.runs, m, s)) else
                           " (resumed)" if checkpoint(run_dir(a.runs, m, s)) else "") for m, s in todo) or "none"),
        flush=True)
    if a.dry_run:
        for m, s in todo:
            print(" ".join(command(a.gransol, a.runs, m, s, a.checkpoint_every, a.duration_s)))
        return 0
    os.makedirs(a.runs, exist_ok=True)
    rcs = run_all(a.jobs, [(f"{m} seed {s}", run_dir(a.runs, m, s), command(a.gransol, a.runs, m, s, a.checkpoint_every, a.duration_s))
                           for m, s in todo])
    return 1 if any(rcs) else 0


if __name__ == "__main__":
    sys.exit(main())
