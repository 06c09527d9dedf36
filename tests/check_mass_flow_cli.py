#!/usr/bin/python3
"""`gransol mass-flow` on a run directory built by hand (mass_out.csv, timeseries.csv; --scale 1,
so no case.toml is read): a constant outflow of R = 1e-3 kg/s (1 g/s) over 2 s in events of
1e-6 kg, and a one-off fill. Checks
1. the search finds it steady and its trendline is 1 g/s;
2. `--from 0.5` fits that window, says it was given, and passes the steady test;
3. a window that leaves fewer than three bins, or starts before 0 s, is refused (exit 2) with a
   message naming --from and the run's timeseries.csv, before any JSON is printed.
Usage: check_mass_flow_cli.py GRANSOL WORK_DIR"""
import json, os, shutil, subprocess, sys

gransol, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
R, m, t_end = 1e-3, 1e-6, 2.0
with open(os.path.join(work, "mass_out.csv"), "w") as f:
    f.write("t_s,id,mass_kg\n")
    for k in range(1, int(R * t_end / m)):
        f.write(f"{k * m / R!r},{k},{m!r}\n")
with open(os.path.join(work, "timeseries.csv"), "w") as f:
    f.write("t_s,mass_in_kg\n")
    for i in range(201):
        f.write(f"{i * 0.01!r},0.01\n")
failures = []


def check(what, ok, out=""):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)
        print(out)


def run(*args):
    p = subprocess.run([gransol, "mass-flow", work, "--scale", "1", *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


rc, out, err = run()
js = json.loads(out) if rc == 0 else {}
check("the search: steady, 1 g/s", rc == 0 and js.get("steady_found") == 1 and abs(js["mass_flow_g_per_s"] - 1.0) < 0.01
      and "window_given_from_s" not in js, out + err)
rc, out, err = run("--from", "0.5")
js = json.loads(out) if rc == 0 else {}
check("--from 0.5: that window, said to be given, steady, 1 g/s", rc == 0 and js.get("window_given_from_s") == 0.5
      and js.get("mass_flow_window_from_s") == 0.5 and js.get("t_steady_s") == 0.5 and js.get("steady_found") == 1
      and abs(js["mass_flow_g_per_s"] - 1.0) < 0.01, out + err)
for bad in ("1.95", "-1"):
    rc, out, err = run("--from", bad)
    check(f"--from {bad}: refused, naming --from and the file, no JSON", rc == 2 and out == "" and "--from" in err
          and os.path.join(work, "timeseries.csv") in err, out + err)
if failures:
    sys.exit(f"{len(failures)} mass-flow CLI check(s) failed")
print("all mass-flow CLI checks passed")
