#!/usr/bin/python3
"""scripts/figure3_7.py on two 800 C run directories written by hand: particles of 1 mg leave
every 0.01 s (seed 1) or every 0.02 s (seed 2) on a strip scaled by 16, so the full-width rates
over 1-2 s are 1.6 and 0.8 g/s, mean 1.2 g/s against the thesis's 2 beta_1 = 7.88 g/s at 800 C
(Table 3.9); a third, stopped run is left out; a PNG is written; an anchor past the runs' end is refused.
Usage: check_figure3_7.py SCRIPTS_DIR WORK_DIR"""
import json, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from script_checks import ScriptChecks  # noqa: E402

T = ScriptChecks("figure3_7")
scripts, work, check = T.scripts, T.work, T.check


def make_run(name, every, complete=True):
    d = os.path.join(work, name)
    os.makedirs(d)
    open(os.path.join(d, "case.toml"), "w").write("[materials]\ntemperature_K = 1073.15\n[output]\nmass_flow_scale = 16.0\n")
    with open(os.path.join(d, "mass_out.csv"), "w") as fh:
        fh.write("t_s,id,mass_kg\n")
        n = int(round(2.0 / every))
        for k in range(n, 0, -1):  # written out of time order: the script sorts
            fh.write(f"{k * every - 1e-9!r},{k},1e-6\n")
    json.dump({"status": "completed" if complete else "interrupted"}, open(os.path.join(d, "summary.json"), "w"))
    with open(os.path.join(d, "timeseries.csv"), "w") as fh:
        fh.write("t_s,mass_in_kg\n0,0\n1.0,0\n2.0,0\n")
    return d


a, b = make_run("800C_s1", 0.01), make_run("800C_s2", 0.02)
c = make_run("800C_s3", 0.001, complete=False)  # stopped part-way: left out, else the mean would move
js, png = os.path.join(work, "f.json"), os.path.join(work, "f.png")
p = subprocess.run([sys.executable, os.path.join(scripts, "figure3_7.py"), a, b, c, "--out", png, "--anchor", "1.0", "--json", js],
                   capture_output=True, text=True)
out = p.stdout + p.stderr
check("exit 0", p.returncode == 0, out)
r = json.load(open(js)).get("800", {}) if p.returncode == 0 else {}
check("mean rate over 1-2 s: (1.6 + 0.8) / 2 = 1.2 g/s", abs(r.get("mean_rate_g_s", 0) - 1.2) < 1e-9, out)
check("thesis slope at 800 C: 2 x 3.94 g/s", abs(r.get("thesis_2beta1_g_s", 0) - 7.88) < 1e-12, out)
check("ratio to the thesis", abs(r.get("rate_over_thesis", 0) - 1.2 / 7.88) < 1e-9, out)
check("a run not completed: left out, and said", "800C_s3: not a completed run" in out and len(r.get("runs", [])) == 2, out)
check("PNG written", os.path.exists(png) and os.path.getsize(png) > 1000, out)
p = subprocess.run([sys.executable, os.path.join(scripts, "figure3_7.py"), a, "--out", png, "--anchor", "2.5"], capture_output=True, text=True)
check("anchor past the end: refused", p.returncode != 0 and "not before" in p.stderr, p.stdout + p.stderr)
T.finish()
