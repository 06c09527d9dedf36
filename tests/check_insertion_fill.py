#!/usr/bin/python3
"""scripts/insertion_fill.py on run directories written by hand, the answers worked out here:
two periodic regions (capacities 0.5 x 1e-9 m^3 x 3000 kg/m^3 = 1.5 ug and 0.25 x 2e-9 x 3270 =
1.635 ug), a one-off region that must not count, a top-up every 0.02 s sampled every 0.005 s
adding 2.0 ug until t = 0.1 s and 1.0 ug after; then the refusals (a period the timeseries cannot
resolve, two periods, no periodic region, a non-number row), each naming the file.
Usage: check_insertion_fill.py SCRIPTS_DIR WORK_DIR"""
import json, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from script_checks import ScriptChecks  # noqa: E402

T = ScriptChecks("insertion_fill")
scripts, work, check = T.scripts, T.work, T.check


CASE = """[run]
name = "fill_check"
[output]
mass_flow_scale = 4.0
[materials]
temperature_K = 1073.15
[materials.define.dense]
density_kg_m3 = 3000.0
[[insert]]
material = "dense"
phi = 0.5
period_s = {p0}
lo_m = [0.0, 0.0, 0.0]
hi_m = [1e-3, 1e-3, 1e-3]
[[insert]]
material = "carbobead_cp"
phi = 0.25
period_s = {p1}
lo_m = [0.0, 0.0, 0.0]
hi_m = [2e-3, 1e-3, 1e-3]
[[insert]]
material = "carbobead_cp"
phi = 0.6
lo_m = [0.0, 0.0, 0.0]
hi_m = [5e-3, 1e-3, 1e-3]
"""


def make_run(name, p0=0.02, p1=0.02, interval=0.005, t_end=0.2, bad_row=None):
    d = os.path.join(work, name)
    os.makedirs(d)
    with open(os.path.join(d, "case.toml"), "w") as fh:
        fh.write(CASE.format(p0=p0, p1=p1))
    with open(os.path.join(d, "timeseries.csv"), "w") as fh:
        fh.write("contacts,mass_in_kg,t_s\n")
        m = 7.0e-9  # every region's first fill, at t = 0
        n = int(round(t_end / interval))
        for k in range(n + 1):
            t = k * interval
            # an event at 0.02 j lands in the row at or after it
            if k > 0 and any(abs(t - 0.02 * j) < 1e-12 for j in range(1, 100)):
                m += 2.0e-9 if t <= 0.1 + 1e-12 else 1.0e-9
            row = f"0,{m!r},{t!r}\n" if k != bad_row else "0,oops,0.1\n"
            fh.write(row)
    return d


def run(*args):
    p = subprocess.run([sys.executable, os.path.join(scripts, "insertion_fill.py"), *args], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


d = make_run("good")
js = os.path.join(work, "good.json")
rc, out = run(d, "--json", js)
check("good run: exit 0", rc == 0, out)
r = json.load(open(js))[0] if rc == 0 else {}
cap = 0.5 * 1e-9 * 3000.0 + 0.25 * 2e-9 * 3270.0
check("capacity: the case's own density for 'dense', the library's 3270 for carbobead_cp; the one-off region left out",
      abs(r.get("capacity_kg", 0) - cap) < 1e-20, out)
check("regions: the two periodic ones", r.get("regions") == [0, 1], out)
check("default window: the run's second half, 0.1-0.2 s", r.get("window_s") == [0.1, 0.2], out)
# events at 0.10 (2.0 ug) and 0.12 ... 0.20 (1.0 ug each): 6 events
check("events in the window: 6", r.get("events") == 6, out)
mean = (2.0 + 5 * 1.0) / 6 * 1e-9
check("mass per event: the window's mean", abs(r.get("mass_per_event_kg", 0) - mean) < 1e-22, out)
check("refill fraction = mean / capacity", abs(r.get("refill_fraction", 0) - mean / cap) < 1e-12, out)
check("inflow = mean / period, scaled by output.mass_flow_scale",
      abs(r.get("inflow_scaled_kg_s", 0) - 4.0 * mean / 0.02) < 1e-15, out)
check("capacity / period, scaled", abs(r.get("inflow_if_emptied_scaled_kg_s", 0) - 4.0 * cap / 0.02) < 1e-15, out)

rc, out = run(d, "--from", "0.11")
check("--from 0.11: 5 events of 1.0 ug, refill 1/3.135", rc == 0 and "| 5 |" in out and f"{1e-9 / cap:.3f}" in out, out)

rc, out = run(make_run("coarse", interval=0.025, t_end=0.2))
check("timeseries coarser than the period: refused naming the file and the key to change",
      rc == 2 and "coarse/timeseries.csv" in out and "output.timeseries_interval_s" in out, out)
rc, out = run(make_run("two_periods", p1=0.03))
check("two periods: refused naming case.toml", rc == 2 and "two_periods/case.toml" in out and "one period" in out, out)
d_none = make_run("no_periodic")
with open(os.path.join(d_none, "case.toml")) as fh:
    text = fh.read().replace("period_s = 0.02\n", "")
with open(os.path.join(d_none, "case.toml"), "w") as fh:
    fh.write(text)
rc, out = run(d_none)
check("no periodic region: refused", rc == 2 and "no [[insert]] region with period_s" in out, out)
rc, out = run(make_run("bad_row", bad_row=20))
check("a non-number row: refused naming file and line", rc == 2 and "bad_row/timeseries.csv:22" in out, out)

T.finish()
