#!/usr/bin/python3
"""scripts/steady_seeds.py's choice of runs, on a run directory laid out by hand (--dry-run only,
so gransol never runs): a missing run is started from t = 0; a run stopped part-way with its
checkpoint is resumed from it (`--restart`); a completed run is left alone; a directory with
neither a completed summary nor a checkpoint is refused, naming it.
Usage: check_steady_seeds.py SCRIPTS_DIR WORK_DIR"""
import json, os, shutil, subprocess, sys

scripts, work = sys.argv[1], sys.argv[2]
sys.path.insert(0, scripts)
import run_series as rs  # noqa: E402  (the calibrated period the cases carry)
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def dry(*temps):
    p = subprocess.run([sys.executable, os.path.join(scripts, "steady_seeds.py"), work, "--temperatures", *map(str, temps),
                        "--seeds", "1", "2", "--period", "0.0365", "--gransol", "/nonexistent/gransol", "--dry-run"],
                       capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def check(what, cond, out):
    if not cond:
        failures.append(what)
        print(f"FAILED: {what}\n{out}")


# nothing there: both seeds from t = 0
rc, out = dry(23)
cmds = [l for l in out.splitlines() if " run " in l]
check("empty: two runs, exit 0", rc == 0 and len(cmds) == 2, out)
check("empty: no --restart", all("--restart" not in c for c in cmds), out)
check("empty: period set on regions 0-2", all(f"insert.{i}.period_s=0.0365" in c for c in cmds for i in range(3)), out)

# without --period: the case's own period (quick_23C.toml's, 0.0415 s since session 25) names the
# directory, and no --set changes it
p = subprocess.run([sys.executable, os.path.join(scripts, "steady_seeds.py"), work, "--temperatures", "23", "--seeds", "1",
                    "--gransol", "/nonexistent/gransol", "--dry-run"], capture_output=True, text=True)
out = p.stdout + p.stderr
cmds = [l for l in out.splitlines() if " run " in l]
check("no --period: the case's period names the run", p.returncode == 0 and len(cmds) == 1 and
      os.path.join(work, f"23C_P{rs.CALIBRATED_PERIOD_S['liggghts']:g} ") in cmds[0] + " " and "period_s=" not in cmds[0], out)

# seed 1 completed, seed 2 stopped with a checkpoint
d1, d2 = os.path.join(work, "23C_P0.0365"), os.path.join(work, "23C_P0.0365_s2")
os.makedirs(d1)
json.dump({"status": "completed"}, open(os.path.join(d1, "summary.json"), "w"))
os.makedirs(os.path.join(d2, "checkpoints"))
open(os.path.join(d2, "checkpoints", "checkpoint.h5"), "w").close()
rc, out = dry(23)
cmds = [l for l in out.splitlines() if " run " in l]
check("stopped: one run (the completed one left alone)", rc == 0 and len(cmds) == 1 and "--out " + d2 + " " in cmds[0], out)
check("stopped: resumed from its checkpoint", len(cmds) == 1 and cmds[0].endswith("--restart " + os.path.join(d2, "checkpoints", "checkpoint.h5")), out)
check("stopped: listed as resumed", "23 C seed 2 (resumed)" in out, out)

# a directory with neither: refused, named
os.makedirs(os.path.join(work, "800C_P0.0365"))
rc, out = dry(800)
check("neither summary nor checkpoint: refused", rc != 0 and "800C_P0.0365" in out and "checkpoint" in out, out)

if failures:
    sys.exit(f"{len(failures)} steady_seeds check(s) failed")
print("all steady_seeds checks passed")
