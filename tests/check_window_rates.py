#!/usr/bin/python3
"""scripts/window_rates.py on run directories written by hand, the answers worked out here.
Each run's mass out is piecewise linear, 2 mg/s before t = 1 s and 4 mg/s after, times the seed
(so seeds 1 and 3 give mean 2x and sd sqrt(2)x the seed-1 rate), sampled every 0.04 s (a row at the kink, t = 1 s) so that
window edges fall between rows (linear interpolation is exact on a linear curve); mass in grows
at 5 mg/s. Scale 16 (the strip's full width). Then the refusals: a window past the run's end, a
non-number row, times that do not increase, one seed given twice, a missing column.
Usage: check_window_rates.py SCRIPTS_DIR WORK_DIR"""
import json, math, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from script_checks import ScriptChecks  # noqa: E402

T = ScriptChecks("window_rates")
scripts, work, check = T.scripts, T.work, T.check


def m_out(t, seed):
    """kg: 2e-6 kg/s to t = 1 s, 4e-6 after, times the seed"""
    return seed * (2e-6 * min(t, 1.0) + 4e-6 * max(t - 1.0, 0.0))


def make_run(name, seed, t_end=2.01, interval=0.04, case_name="win_check", bad_row=None, non_increasing=False,
             columns="contacts,mass_in_kg,mass_out_kg,t_s"):
    d = os.path.join(work, name)
    os.makedirs(d)
    with open(os.path.join(d, "case.toml"), "w") as fh:
        fh.write(f'[run]\nname = "{case_name}"\n' + (f"seed = {seed}\n" if seed != 1 else "") +
                 "[output]\nmass_flow_scale = 16.0\n"
                 '[[insert]]\nmaterial = "carbobead_cp"\nperiod_s = 0.0415\nlo_m = [0.0, 0.0, 0.0]\nhi_m = [1e-3, 1e-3, 1e-3]\n')
    with open(os.path.join(d, "timeseries.csv"), "w") as fh:
        fh.write(columns + "\n")
        n = int(t_end / interval)
        for k in range(n + 1):
            t = k * interval
            if non_increasing and k == 5:
                t = 3 * interval
            row = {"contacts": "0", "mass_in_kg": repr(5e-6 * t), "mass_out_kg": repr(m_out(t, seed)), "t_s": repr(t)}
            if bad_row == k:
                row["mass_out_kg"] = "nan?"
            fh.write(",".join(row[c] for c in columns.split(",")) + "\n")
    return d


def run(*args):
    return subprocess.run([sys.executable, os.path.join(scripts, "window_rates.py"), *args], capture_output=True, text=True)


a = make_run("a_s1", 1)
b = make_run("a_s3", 3)
c = make_run("other", 1, case_name="other_case")
js = os.path.join(work, "out.json")
r = run(a, b, c, "--edges", "0.5", "1.0", "1.5", "2.0", "--span", "0.8", "1.6", "--json", js)
check("runs", r.returncode == 0, r.stderr)
if r.returncode == 0:
    res = json.load(open(js))
    rows = {os.path.basename(x["run"]): x for x in res["rows"]}
    # seed 1: 2 mg/s x 16 = 32 mg/s before 1 s, 64 mg/s after; over 0.8-1.6: (0.2 x 2 + 0.6 x 4) / 0.8 x 16 = 56 mg/s
    want = [32e-6, 64e-6, 64e-6]
    got = rows["a_s1"]["out_kg_s"]
    check("seed 1 window rates (interpolated between rows)", all(abs(g - w) < 1e-12 for g, w in zip(got, want)), f"{got}")
    check("seed 1 span rate", abs(rows["a_s1"]["out_span_kg_s"] - 56e-6) < 1e-12, f"{rows['a_s1']['out_span_kg_s']}")
    check("inflow over the span, scaled", abs(rows["a_s1"]["in_span_kg_s"] - 80e-6) < 1e-12, f"{rows['a_s1']['in_span_kg_s']}")
    check("seed read from the case (default 1)", rows["a_s1"]["seed"] == 1 and rows["a_s3"]["seed"] == 3)
    groups = {g["case"]: g for g in res["groups"]}
    check("two groups by case name", set(groups) == {"win_check", "other_case"}, f"{list(groups)}")
    g = groups["win_check"]
    m, s = g["out_span_kg_s"]
    check("group mean over seeds 1 and 3", abs(m - 2 * 56e-6) < 1e-12, f"{m}")
    check("group sample sd over seeds 1 and 3", abs(s - math.sqrt(2) * 56e-6) < 1e-12, f"{s}")
    check("one-run group has no sd", groups["other_case"]["out_span_kg_s"][1] is None)
    check("printed table in g/s", "**0.06**" in r.stdout and "0.11 +- 0.08" in r.stdout, r.stdout)

r = run(a, "--edges", "1.0", "1.5", "2.5")
check("window past the end refused, naming the run's end", r.returncode == 2 and "2.5 s is outside" in r.stderr
      and "timeseries.csv" in r.stderr, r.stderr)
d = make_run("bad_row", 1, bad_row=4)
r = run(d)
check("non-number row refused with file and line", r.returncode == 2 and "timeseries.csv:6:" in r.stderr, r.stderr)
d = make_run("non_increasing", 1, non_increasing=True)
r = run(d, "--edges", "0.1", "0.2")
check("non-increasing times refused with file and line", r.returncode == 2 and "timeseries.csv:7:" in r.stderr
      and "does not increase" in r.stderr, r.stderr)
d = make_run("twice", 1)
r = run(a, d, "--edges", "0.5", "1.0")
check("the same seed of one case twice refused", r.returncode == 2 and "seed given twice" in r.stderr, r.stderr)
d = make_run("no_out", 1, columns="contacts,mass_in_kg,t_s")
r = run(d, "--edges", "0.5", "1.0")
check("missing mass_out_kg column refused", r.returncode == 2 and "needs columns" in r.stderr, r.stderr)
r = run(a, "--edges", "1.0", "0.5")
check("decreasing edges refused", r.returncode == 2 and "increasing" in r.stderr, r.stderr)

T.finish()
