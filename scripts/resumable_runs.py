"""Runs too long for one sitting, taken in restartable segments (scripts/steady_seeds.py,
scripts/hopper_seeds.py).

A run directory is in one of three states: completed (its summary.json says so), stopped part-way
with a checkpoint (RUN/checkpoints/checkpoint.h5, written at every checkpoint interval and on
SIGTERM; `gransol run --restart` continues from it bit-exactly), or neither, which `gransol run`
refuses to write into. `run_all` runs the commands of the runs still to do a few at a time, each
gransol child with one OpenMP thread, and passes a SIGTERM or SIGINT on to the children, so that
each writes its checkpoint before it exits; runs not yet begun are left for the next call.
"""
import json
import os
import signal
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

STOPPED_EXIT = 3   # gransol run's exit code after a SIGTERM or SIGINT: checkpoint written (docs/reliability.md)


def completed(d):
    """True if run directory d holds a summary.json whose status is completed"""
    try:
        with open(os.path.join(d, "summary.json")) as fh:
            return json.load(fh).get("status") == "completed"
    except (OSError, ValueError):
        return False


def checkpoint(d):
    """the checkpoint a stopped run left (None if it left none)"""
    f = os.path.join(d, "checkpoints", "checkpoint.h5")
    return f if os.path.isfile(f) else None


def resume_options(d):
    """the `gransol run` options that continue run d from its checkpoint (none if it has none)"""
    return ["--restart", checkpoint(d)] if checkpoint(d) else []


def running_in(d, proc="/proc"):
    """pids of the processes on this machine whose command line has `--out d` (a run still writing
    d: resuming it beside itself would make two runs write one directory); Linux's /proc"""
    want = os.path.realpath(d)
    pids = []
    for pid in os.listdir(proc) if os.path.isdir(proc) else []:
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            with open(os.path.join(proc, pid, "cmdline"), "rb") as fh:
                argv = fh.read().decode(errors="replace").split("\0")
        except OSError:
            continue
        if any(a == "--out" and i + 1 < len(argv) and os.path.realpath(argv[i + 1]) == want for i, a in enumerate(argv)):
            pids.append(int(pid))
    return pids


def refuse_unresumable(dirs, who):
    """exit, naming it, if one of the run directories to do can be neither resumed nor started, or
    is being written by a run still going on this machine"""
    for d in dirs:
        pids = running_in(d)
        if pids:
            sys.exit(f"{who}: {d} is still being written by process {', '.join(map(str, pids))}; "
                     "let it finish or stop it (SIGTERM writes its checkpoint) before resuming")
        if os.path.exists(d) and not checkpoint(d):
            sys.exit(f"{who}: {d} exists but holds neither a completed run nor a checkpoint to "
                     "resume from; move it away (gransol run refuses to write into it)")


def run_all(jobs, work):
    """work: (label, run directory, command) per run. Runs them `jobs` at a time, each logging to
    <run directory>.log (appended to when resumed), and returns their exit codes in order."""
    children, stopping = [], []

    def one(item):
        label, d, cmd = item
        if stopping:                      # told to stop before this run began: leave it for the next call
            print(f"{label}: not started (stopping)", flush=True)
            return 0
        with open(d + ".log", "a" if checkpoint(d) else "w") as log:
            p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env={**os.environ, "OMP_NUM_THREADS": "1"})
            children.append(p)
            rc = p.wait()
        what = {0: "completed", STOPPED_EXIT: "stopped, checkpoint written"}.get(rc, "failed")
        print(f"{label}: exit {rc}, {what} (log {d}.log)", flush=True)
        return rc

    def stop(signum, _frame):
        stopping.append(signum)
        for p in children:
            if p.poll() is None:
                p.send_signal(signum)

    old = {s: signal.signal(s, stop) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            return list(pool.map(one, work))
    finally:
        for s, h in old.items():
            signal.signal(s, h)
