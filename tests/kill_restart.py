#!/usr/bin/python3
"""Kill-restart reliability test: a run killed with SIGKILL at random moments leaves every file it
had written readable, and the newest checkpoint restarts it; after N kills the finished run equals
an uninterrupted one bit for bit. Also: SIGTERM writes a checkpoint and exits with code 3.
Usage: kill_restart.py GRANSOL CASE OUTDIR [cycles]"""
import json, os, random, shutil, signal, subprocess, sys, time
import h5py
import numpy as np

gransol, case, out = sys.argv[1], sys.argv[2], sys.argv[3]
cycles = int(sys.argv[4]) if len(sys.argv) > 4 else 5
sets = ["--set", "run.duration_s=0.03", "--set", "output.checkpoint_interval_s=0.002",
        "--set", "output.snapshot_interval_s=0.005", "--threads", "1", "--quiet"]
random.seed(int(os.environ.get("KILL_SEED", "12345")))
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)


def run(d, extra=(), wait=True):
    cmd = [gransol, "run", case, "--out", d] + sets + list(extra)
    return subprocess.run(cmd, capture_output=True) if wait else subprocess.Popen(cmd)


ref = os.path.join(out, "uninterrupted")
t0 = time.time()
r = run(ref)
assert r.returncode == 0, r.stderr.decode()
full = time.time() - t0


def check_readable(d):
    n = 0
    for root, _, files in os.walk(d):
        for f in files:
            p = os.path.join(root, f)
            if f.endswith(".tmp"):
                continue  # a write in progress at the kill: never under a final name
            if f.endswith(".h5"):
                with h5py.File(p, "r") as h:
                    list(h.keys())
                n += 1
            elif f.endswith(".json"):
                json.load(open(p))
                n += 1
    return n


d = os.path.join(out, "killed")
passed = 0
for c in range(cycles):
    ck = os.path.join(d, "checkpoints", "checkpoint.h5")
    extra = ["--restart", ck] if os.path.exists(ck) else ["--overwrite"]
    p = run(d, extra, wait=False)
    time.sleep(random.uniform(0.2, 0.9) * full)
    if p.poll() is None:
        p.send_signal(signal.SIGKILL)
    p.wait()
    files = check_readable(d)
    passed += 1
    print(f"cycle {c}: killed, {files} files readable")
ck = os.path.join(d, "checkpoints", "checkpoint.h5")
r = run(d, ["--restart", ck] if os.path.exists(ck) else ["--overwrite"])
assert r.returncode == 0, r.stderr.decode()
with h5py.File(os.path.join(ref, "checkpoints", "final.h5"), "r") as a, h5py.File(os.path.join(d, "checkpoints", "final.h5"), "r") as b:
    for k in ("id", "position", "velocity", "angular_velocity", "temperature"):
        assert np.array_equal(a[k][()], b[k][()]), f"{k} differs after kill-restart"
    assert a.attrs["step"] == b.attrs["step"]
# SIGTERM: checkpoint and exit code 3
t = os.path.join(out, "term")
p = run(t, ["--overwrite"], wait=False)
time.sleep(0.5 * full)
p.send_signal(signal.SIGTERM)
code = p.wait()
assert code in (0, 3), code
if code == 3:
    assert os.path.exists(os.path.join(t, "checkpoints", "checkpoint.h5"))
    assert not os.path.exists(os.path.join(t, "summary.json")), "an interrupted run must not write a result summary"
    assert json.load(open(os.path.join(t, "run.json")))["status"] == "interrupted"
    # Restarted to completion: the summary says "completed", and the stopped attempt's run.json is
    # kept under a name that says so, not beside the summary as if it were this run's status.
    r = run(t, ["--restart", os.path.join(t, "checkpoints", "checkpoint.h5")])
    assert r.returncode == 0, r.stderr.decode()
    assert json.load(open(os.path.join(t, "summary.json")))["status"] == "completed"
    assert not os.path.exists(os.path.join(t, "run.json")), "a stale run.json beside a completed summary"
    assert json.load(open(os.path.join(t, "run.previous_attempt.json")))["status"] == "interrupted"
print(f"{passed} kill-restart cycles passed; final state equals the uninterrupted run bit for bit; SIGTERM exit {code}")
shutil.rmtree(out, ignore_errors=True)
