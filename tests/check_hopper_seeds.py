#!/usr/bin/python3
"""scripts/hopper_seeds.py and scripts/resumable_runs.py, without gransol.
1. The plan (--dry-run on a run directory laid out by hand): missing runs start from t = 0 with
   their seed and the checkpoint interval; a run stopped with its checkpoint is resumed from it; a
   completed run is left alone; a directory with neither is refused, naming it.
   A directory a process on this machine still writes (`--out DIR` in its command line) is refused.
   --duration-s: a run completed shorter is continued from its final.h5 with the longer duration
   (or from its checkpoint.h5 when that is newer: the continuation was stopped), one completed as
   far is left alone, and a duration that is not positive is refused.
2. The stop: run_all on stand-in children (this file run as a child: it sleeps, and on SIGTERM
   writes the checkpoint and exits 3, as gransol does). A SIGTERM to the parent reaches every
   running child, each leaves its checkpoint, and the runs not yet begun are not started.
Usage: check_hopper_seeds.py SCRIPTS_DIR WORK_DIR"""
import json, os, shutil, signal, subprocess, sys, time

if len(sys.argv) == 3 and sys.argv[1] == "--child":            # the stand-in gransol
    d = sys.argv[2]

    def leave(_s, _f):
        os.makedirs(os.path.join(d, "checkpoints"), exist_ok=True)
        open(os.path.join(d, "checkpoints", "checkpoint.h5"), "w").close()
        sys.exit(3)
    signal.signal(signal.SIGTERM, leave)
    open(d + ".started", "w").close()
    time.sleep(60)
    sys.exit(5)                                                # not stopped: a failure the parent sees

scripts, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(what, cond, out=""):
    if not cond:
        failures.append(what)
        print(f"FAILED: {what}\n{out}")


def dry(*extra):
    p = subprocess.run([sys.executable, os.path.join(scripts, "hopper_seeds.py"), work, "--seeds", "1", "2",
                        "--gransol", "/nonexistent/gransol", "--dry-run", *extra], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr, [l for l in p.stdout.splitlines() if " run " in l]


# 1. the plan
rc, out, cmds = dry()
check("empty: four runs, exit 0", rc == 0 and len(cmds) == 4, out)
check("empty: no --restart", all("--restart" not in c for c in cmds), out)
check("empty: seed-major order, seed 1 in quick_<model>", len(cmds) == 4 and
      [c.split("--out ")[1].split()[0] for c in cmds] ==
      [os.path.join(work, n) for n in ("quick_cdt", "quick_epsd2", "quick_cdt_s2", "quick_epsd2_s2")], out)
check("empty: the seed and the checkpoint interval are set", len(cmds) == 4 and "run.seed=2" in cmds[2] and
      all("output.checkpoint_interval_s=0.05" in c for c in cmds), out)
check("empty: each model's case", len(cmds) == 4 and cmds[1].split()[2].endswith(os.path.join("cases", "hopper", "quick_epsd2.toml")), out)
rc, out, cmds = dry("--checkpoint-every", "0")
check("--checkpoint-every 0: refused", rc != 0 and "--checkpoint-every" in out, out)

done, stopped = os.path.join(work, "quick_cdt"), os.path.join(work, "quick_epsd2")
os.makedirs(done)
json.dump({"status": "completed"}, open(os.path.join(done, "summary.json"), "w"))
os.makedirs(os.path.join(stopped, "checkpoints"))
open(os.path.join(stopped, "checkpoints", "checkpoint.h5"), "w").close()
rc, out, cmds = dry()
check("layout: three runs (the completed one left alone)", rc == 0 and len(cmds) == 3 and all(done + " " not in c for c in cmds), out)
check("layout: the stopped run resumed from its checkpoint", len(cmds) == 3 and
      cmds[0].endswith("--restart " + os.path.join(stopped, "checkpoints", "checkpoint.h5")), out)
check("layout: listed as resumed", "epsd2 seed 1 (resumed)" in out, out)
os.makedirs(os.path.join(work, "quick_cdt_s2"))
rc, out, cmds = dry()
check("neither summary nor checkpoint: refused, named", rc != 0 and "quick_cdt_s2" in out and "checkpoint" in out, out)

# a run still writing its directory on this machine (a process with `--out DIR` in its command
# line): refused, with its pid, instead of a second run beside it
live = os.path.join(work, "quick_epsd2_s2")
holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)", "--out", live])
try:
    time.sleep(0.2)
    rc, out, cmds = dry("--models", "epsd2")
    check("a run still going: refused, naming its process", rc != 0 and "still being written" in out
          and str(holder.pid) in out, out)
finally:
    holder.kill()
    holder.wait()
rc, out, cmds = dry("--models", "epsd2")
check("the same directory once that process is gone: planned", rc == 0 and any("--out " + live + " " in c for c in cmds), out)

# --duration-s: take completed runs further
ext = os.path.join(work, "ext")
os.makedirs(ext)


def dry_ext(*extra):
    p = subprocess.run([sys.executable, os.path.join(scripts, "hopper_seeds.py"), ext, "--seeds", "1",
                        "--gransol", "/nonexistent/gransol", "--dry-run", *extra], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr, [l for l in p.stdout.splitlines() if " run " in l]


def completed_run(d, t_end_s):
    os.makedirs(os.path.join(d, "checkpoints"), exist_ok=True)
    json.dump({"status": "completed", "observables": {"t_end_s": t_end_s}}, open(os.path.join(d, "summary.json"), "w"))
    for name, mtime in (("checkpoint.h5", 1000), ("final.h5", 2000)):   # final.h5 written last, as gransol does
        f = os.path.join(d, "checkpoints", name)
        open(f, "w").close()
        os.utime(f, (mtime, mtime))


short, far = os.path.join(ext, "quick_cdt"), os.path.join(ext, "quick_epsd2")
completed_run(short, 5.0149995001055663)
completed_run(far, 6.0149995)
rc, out, cmds = dry_ext()
check("no --duration-s: completed runs left alone", rc == 0 and cmds == [] and "0 run(s) to do" in out, out)
rc, out, cmds = dry_ext("--duration-s", "5.015")
check("--duration-s 5.015: a run that reached 5.015 s (to within a step) is left alone", rc == 0 and cmds == [], out)
rc, out, cmds = dry_ext("--duration-s", "6.015")
check("--duration-s 6.015: only the shorter run, continued from final.h5 with the longer duration",
      rc == 0 and len(cmds) == 1 and ("--out " + short + " ") in cmds[0] and "run.duration_s=6.015" in cmds[0]
      and cmds[0].endswith("--restart " + os.path.join(short, "checkpoints", "final.h5")), out)
check("--duration-s 6.015: listed as continued", "cdt seed 1 (continued to 6.015 s)" in out, out)
os.utime(os.path.join(short, "checkpoints", "checkpoint.h5"), (3000, 3000))   # the continuation was stopped part-way
rc, out, cmds = dry_ext("--duration-s", "6.015")
check("--duration-s: a stopped continuation resumes from its newer checkpoint.h5", len(cmds) == 1 and
      cmds[0].endswith("--restart " + os.path.join(short, "checkpoints", "checkpoint.h5")), out)
rc, out, cmds = dry_ext("--duration-s", "7")
check("--duration-s 7: both runs continued", rc == 0 and len(cmds) == 2 and all("run.duration_s=7.0" in c for c in cmds), out)
rc, out, cmds = dry_ext("--duration-s", "-1")
check("--duration-s -1: refused", rc != 0 and "--duration-s" in out, out)
stopped_ext = os.path.join(ext, "quick_cdt_s2")
os.makedirs(os.path.join(stopped_ext, "checkpoints"))
open(os.path.join(stopped_ext, "checkpoints", "checkpoint.h5"), "w").close()
rc, out, cmds = dry_ext("--seeds", "2", "--models", "cdt", "--duration-s", "6.015")
check("--duration-s: a run stopped before its first end resumes from checkpoint.h5 with the duration",
      rc == 0 and len(cmds) == 1 and "run.duration_s=6.015" in cmds[0] and
      cmds[0].endswith("--restart " + os.path.join(stopped_ext, "checkpoints", "checkpoint.h5")), out)

# 2. the stop
stop_dir = os.path.join(work, "stop")
os.makedirs(stop_dir)
driver = f"""
import os, sys
sys.path.insert(0, {scripts!r})
from resumable_runs import run_all
d = {stop_dir!r}
work = [(f"r{{i}}", os.path.join(d, f"r{{i}}"), [sys.executable, {os.path.abspath(__file__)!r}, "--child", os.path.join(d, f"r{{i}}")])
        for i in range(3)]
rcs = run_all(2, work)
print("rcs", rcs)
"""
p = subprocess.Popen([sys.executable, "-c", driver], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
t0 = time.time()
while time.time() - t0 < 20 and not all(os.path.exists(os.path.join(stop_dir, f"r{i}.started")) for i in range(2)):
    time.sleep(0.05)
p.send_signal(signal.SIGTERM)
try:
    out, _ = p.communicate(timeout=30)
except subprocess.TimeoutExpired:                              # the stop did not reach the children
    p.kill()
    out = p.communicate()[0] + "\n(the parent was still running 30 s after its SIGTERM)"
check("stop: the parent returns the children's codes (3: stopped; 0: the run not begun)", p.returncode == 0
      and "rcs [3, 3, 0]" in out and out.count("exit 3, stopped, checkpoint written") == 2, out)
check("stop: both running children left a checkpoint",
      all(os.path.isfile(os.path.join(stop_dir, f"r{i}", "checkpoints", "checkpoint.h5")) for i in range(2)), out)
check("stop: the third run was not started", not os.path.exists(os.path.join(stop_dir, "r2.started")) and
      "r2: not started (stopping)" in out, out)
check("stop: each child logged to <run>.log", all(os.path.isfile(os.path.join(stop_dir, f"r{i}.log")) for i in range(2)), out)

if failures:
    sys.exit(f"{len(failures)} hopper_seeds check(s) failed")
print("all hopper_seeds checks passed")
