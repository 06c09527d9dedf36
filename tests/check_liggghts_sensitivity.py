#!/usr/bin/python3
"""scripts/liggghts_sensitivity.py without LIGGGHTS (CI does not install it): the input it writes
from the shipped check_inlet_rate_control case carries that case's numbers (the mass rate, E times
E_scale, the tilted gravity, the strip, the outlet as the box's x face, the step count), a case it
cannot carry is refused, and --analyse takes Table 2.3's observable from hand-written dumps.

Usage: check_liggghts_sensitivity.py SCRIPTS_DIR WORK_DIR
"""
import json, math, os, subprocess, sys, tomllib
from script_checks import ScriptChecks

c = ScriptChecks("liggghts_sensitivity")
sys.path.insert(0, c.scripts)
import liggghts_sensitivity as ls  # noqa: E402

cases = os.path.join(os.path.dirname(c.scripts), "cases", "sensitivity")
with open(os.path.join(cases, "check_inlet_rate_control.toml"), "rb") as f:
    case = tomllib.load(f)
txt = ls.liggghts_input(case, seed=2)
lines = txt.splitlines()
has = lambda s: any(l.strip() == s for l in lines)
c.check("the inlet is fed the case's 0.06 kg/s every 1 ms (800 steps of 1.25 us) at 1 m/s down the slope",
        any(l.startswith("fix ins all insert/rate/region") and " massrate 0.06 " in l and " insert_every 800 " in l
            and " vel constant 1 0 0 " in l for l in lines), txt)
c.check("E is the case's 90 GPa times E_scale 1e-3, for particle and wall",
        has("fix m1 all property/global youngsModulus peratomtype 90000000 90000000"), txt)
c.check("gravity is tilted by 31 degrees about y", has(f"fix grav all gravity 9.81 vector {math.sin(math.radians(31)):.12g} 0 {-math.cos(math.radians(31)):.12g}"), txt)
c.check("the box ends at the outlet x = 0.07 m and is periodic in y only",
        has("region domain block -0.001 0.07 0 0.004 -0.001 0.05 units box") and has("boundary f p f"), txt)
c.check("0.16 s of 1.25 us steps, a dump every 0.01 s, no rolling friction",
        has("run 128000") and any(l.startswith("dump snap all custom 8000 ") for l in lines)
        and "rolling_friction" not in txt, txt)
c.check("seed 2 takes the second triple of primes", ("seed %d " % ls.PRIMES[1][2]) in txt, txt)
def refusal(bad_case):
    """the ValueError text liggghts_input gives for BAD_CASE ("" when it takes it)"""
    try:
        ls.liggghts_input(bad_case)
        return ""
    except ValueError as e:
        return str(e)
walled = dict(case, domain=dict(case["domain"], periodic=[False, False, False]))
c.check("a walled strip is refused", "periodic" in refusal(walled))
box = dict(case, insert=[{k: v for k, v in case["insert"][0].items() if k != "mass_rate_kg_s"}])
c.check("a case without a mass rate is refused", "mass_rate_kg_s" in refusal(box))

# --analyse: two dumps at steps 72000 (0.09 s) and 80000 (0.1 s) and one before the window; the ROI
# [35, 65] mm holds speeds 3 and 4 (|(0, 3, 4)| = 5 and 5) at 0.09 s, 1 at 0.1 s; outside it 100.
run = os.path.join(c.work, "run")
os.makedirs(os.path.join(run, "dump"))
json.dump({"case": "sensitivity_check_inlet_rate_control", "seed": 1, "dt_s": 1.25e-6, "loop_time_s": 9.0},
          open(os.path.join(run, "liggghts_run.json"), "w"))
def dump(step, rows):
    with open(os.path.join(run, "dump", f"snap_{step}.txt"), "w") as f:
        f.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(rows)}\nITEM: BOX BOUNDS ff pp ff\n0 1\n0 1\n0 1\n")
        f.write("ITEM: ATOMS id radius mass x y z vx vy vz\n")
        for i, (x, v) in enumerate(rows):
            f.write(f"{i + 1} 0.00025 2e-7 {x} 0.001 0.001 {v[0]} {v[1]} {v[2]}\n")
dump(8000, [(0.05, (50.0, 0, 0))])
dump(72000, [(0.04, (3.0, 4.0, 0)), (0.06, (0, 3.0, 4.0)), (0.069, (100.0, 0, 0))])
dump(80000, [(0.035, (1.0, 0, 0))])
# The log: LIGGGHTS's insertion lines at steps 72001 and 80001 (0.09 and 0.1 s), 1e-4 kg between them
# on a strip a twentieth of 80 mm: 0.01 kg/s, 0.2 kg/s for 80 mm; one before the window, ignored.
with open(os.path.join(run, "log.liggghts"), "w") as f:
    for st, m in ((8001, 1e-5), (72001, 5e-4), (80001, 6e-4)):
        f.write(f"INFO: Particle insertion ins: inserted 10 particle templates (mass 1e-6) at step {st}\n"
                f" - a total of 99 particle templates (mass {m:e}) inserted so far.\n")
        if st == 72001:
            f.write("WARNING: Particle insertion: Less insertions than requested (./src/fix_insert.cpp:814)\n")
meta = json.load(open(os.path.join(run, "liggghts_run.json")))
json.dump(dict(meta, mass_rate_kg_s=0.06, width_scale=20.0), open(os.path.join(run, "liggghts_run.json"), "w"))
c.check("inserted_mass: the cumulative mass at each insertion step",
        ls.inserted_mass(open(os.path.join(run, "log.liggghts")).read()) == [(8001, 1e-5), (72001, 5e-4), (80001, 6e-4)])
r = ls.analyse(run, 0.035, 0.065, 0.09)
c.check("analyse: the feed LIGGGHTS delivered over the window (0.2 kg/s for 80 mm) beside the 1.2 asked",
        r is not None and abs(r["feed_kg_s"] - 0.2) < 1e-9 and abs(r["requested_feed_kg_s"] - 1.2) < 1e-12, str(r))
c.check("analyse: V = mean over the window's snapshots of the ROI mean speed (5 and 1: 3), 1.5 particles",
        r is not None and abs(r["V_m_s"] - 3.0) < 1e-12 and abs(r["n_in_roi"] - 1.5) < 1e-12
        and [round(t, 9) for t in r["snapshots"]] == [0.09, 0.1] and len(r["series"]) == 3, str(r))
out = subprocess.run([sys.executable, os.path.join(c.scripts, "liggghts_sensitivity.py"), "--analyse", run,
                      "--json", os.path.join(c.work, "a.json")], capture_output=True, text=True)
c.check("--analyse writes the rows", out.returncode == 0 and json.load(open(os.path.join(c.work, "a.json")))["rows"][0]["V_m_s"] == 3.0,
        out.stdout + out.stderr)
out = subprocess.run([sys.executable, os.path.join(c.scripts, "liggghts_sensitivity.py"), "--analyse", run, "--from-s", "0.1",
                      "--json", os.path.join(c.work, "b.json"), "--more", "first=" + os.path.join(c.work, "a.json")],
                     capture_output=True, text=True)
b = json.load(open(os.path.join(c.work, "b.json"))) if out.returncode == 0 else {}
c.check("--more embeds another window's record by name (V 1 from 0.1 s; the embedded one 3 from 0.09 s)",
        b.get("rows", [{}])[0].get("V_m_s") == 1.0 and b.get("more", {}).get("first", {}).get("rows", [{}])[0].get("V_m_s") == 3.0,
        out.stdout + out.stderr)
c.finish()
