#!/usr/bin/python3
"""scripts/hopper_transient.py on two synthetic hopper runs whose fronts, masses and speeds are set
by construction here, so a wrong section depth, front rule, quantile or mass balance fails.

Usage: check_hopper_transient.py SCRIPTS_DIR WORK_DIR
"""
import json
import math
import os
import shutil
import sys

import h5py
import numpy as np

sys.path.insert(0, sys.argv[1])
import hopper_transient as ht  # noqa: E402

WORK = sys.argv[2]
failures = []


def check(what, ok):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


W, R, L_FLOW, SCALE = 0.002, 0.0002, 0.2464, 25.4
CASE_TEXT = f"""
[domain]
lo_m = [-0.114, 0.0, -0.002]
hi_m = [0.2514, {W}, 0.0812]
[[wall]]
name = "plane"
edge2_m = [0.0, {W}, 0.0]
[[outlet]]
origin_m = [{L_FLOW}, 0.0, 0.0]
[output]
mass_flow_scale = {SCALE}
"""
# The monolayer's solid depth over a 5 mm x 2 mm section, in spheres of radius R:
# 0.605 * 0.4 mm * 1e-5 m2 / (4/3 pi R^3) = 72.2; so 100 per section is dense and 20 is not.
V_P = 4.0 / 3.0 * math.pi * R ** 3
N_LAYER = ht.MONOLAYER_DEPTH_PER_D * 2 * R * ht.SECTION_M * W / V_P
M_P = 1.0e-7


def bed(dense_sections, sparse_sections, hopper=500, removed=0, tip=(0.079, 0.0793)):
    """Positions and velocities: `hopper` spheres at x < 0; 100 per 5 mm section in the first
    `dense_sections` (0.1 m/s), then 20 per section in the next `sparse_sections` (0.5 m/s), the
    last two of them at `tip`; `removed` of the dense ones gone through the outlet."""
    rng = np.random.default_rng(1)
    xs, vs = [], []
    xs += list(rng.uniform(-0.06, -0.001, hopper)); vs += [0.0] * hopper
    for k in range(dense_sections):
        xs += list(ht.SECTION_M * (k + rng.uniform(0.01, 0.99, 100))); vs += [0.1] * 100
    x0 = dense_sections * ht.SECTION_M
    for k in range(sparse_sections):
        n = 20 if k < sparse_sections - 1 else 18
        xs += list(x0 + ht.SECTION_M * (k + rng.uniform(0.01, 0.5, n))); vs += [0.5] * n
    xs += list(tip); vs += [0.5, 0.5]
    xs, vs = np.array(xs), np.array(vs)
    if removed:
        keep = np.ones(xs.size, bool)
        keep[hopper:hopper + removed] = False
        xs, vs = xs[keep], vs[keep]
    n = xs.size
    pos = np.column_stack([xs, rng.uniform(R, W - R, n), rng.uniform(R, 0.003, n)])
    vel = np.column_stack([vs, np.zeros(n), np.zeros(n)])
    return pos, vel


def write_snap(path, t, pos, vel):
    n = pos.shape[0]
    with h5py.File(path, "w") as f:
        f.attrs["metadata"] = json.dumps({"case_text": CASE_TEXT})
        f.attrs["time_s"] = t
        f["position"] = pos
        f["velocity"] = vel
        f["radius"] = np.full(n, R)
        f["mass"] = np.full(n, M_P)


shutil.rmtree(WORK, ignore_errors=True)
for model, dense in (("quick_cdt", 10), ("quick_epsd2", 6)):
    os.makedirs(os.path.join(WORK, model, "snapshots"))
    p0, v0 = bed(dense, 6)
    write_snap(os.path.join(WORK, model, "snapshots", "snap_000000.h5"), 0.0, p0, v0)
    p1, v1 = bed(dense, 6, removed=10)
    write_snap(os.path.join(WORK, model, "snapshots", "snap_000001.h5"), 0.1, p1, v1)
    open(os.path.join(WORK, model, "mass_out.csv"), "w").close()  # what `gransol mass-flow` reads (the fake below does not)

# The CDT run finished with a binary that records its forms; the EPSD2 run is still going (no summary).
with open(os.path.join(WORK, "quick_cdt", "summary.json"), "w") as fh:
    json.dump({"metadata": {"cdt_normalisation": "liggghts", "epsd2_stiffness": "tangential"}}, fh)

check(f"the layer threshold lies between 20 and 100 spheres per section ({N_LAYER:.1f})", 20 < N_LAYER < 100)
ht.main([WORK, "--out", os.path.join(WORK, "out")])
doc0 = json.load(open(os.path.join(WORK, "out", "hopper_transient.json")))
js = doc0["series"]
check("both models read", set(js) == {"cdt", "epsd2"})
check("geometry from the case text", js["cdt"]["width_m"] == W and js["cdt"]["l_flow_m"] == L_FLOW
      and js["cdt"]["mass_flow_scale"] == SCALE)
for model, dense in (("cdt", 10), ("epsd2", 6)):
    r0, r1 = js[model]["rows"]
    n_plane = 100 * dense + 20 * 6
    check(f"{model}: dense front at {dense} sections", abs(r0["dense_front_m"] - dense * ht.SECTION_M) < 1e-12)
    # 99.9% of n_plane equal masses: the sphere at sorted index ceil(0.999 n) - 1. CDT, 1,120 on the
    # plane: index 1118, the nearer tip (0.079 m); EPSD2, 720: index 719, the farther one (0.0793 m).
    tip = 0.079 if math.ceil(0.999 * n_plane) - 1 == n_plane - 2 else 0.0793
    check(f"{model}: leading edge at the 99.9% sphere ({tip} m)", abs(r0["leading_edge_m"] - tip) < 1e-12)
    check(f"{model}: dispersed length", abs(r0["dispersed_length_m"] - (tip - dense * ht.SECTION_M)) < 1e-12)
    check(f"{model}: masses in hopper and on the plane",
          abs(r0["mass_hopper_kg"] - 500 * M_P) < 1e-15 and abs(r0["mass_plane_kg"] - n_plane * M_P) < 1e-15)
    check(f"{model}: speeds dense 0.1, dispersed 0.5, plane mass-weighted",
          abs(r0["speed_dense_m_s"] - 0.1) < 1e-12 and abs(r0["speed_dispersed_m_s"] - 0.5) < 1e-12
          and abs(r0["speed_plane_m_s"] - (100 * dense * 0.1 + 120 * 0.5) / n_plane) < 1e-12)
    check(f"{model}: mass out is the 10 spheres removed", abs(r1["mass_out_kg"] - 10 * M_P) < 1e-15
          and r0["mass_out_kg"] == 0.0)
md = open(os.path.join(WORK, "out", "hopper_transient.md")).read()
check("the table's full-width mass out at 0.1 s (10 spheres x 0.1 mg x 25.4 = 0.03 g)", "| 0.1 | 0.03 | 0.03 |" in md)
check("the table's fronts (CDT 50 / 79 mm, EPSD2 30 / 79 mm)", "| 50 / 79 | 30 / 79 |" in md)
check("the forms as the CDT run's summary records them",
      js["cdt"]["rolling_forms"] == {"cdt_normalisation": "liggghts", "epsd2_stiffness": "tangential"})
check("a run without a summary: forms not recorded", js["epsd2"]["rolling_forms"] is None)
check("the report names each run's form, and says which it does not know",
      'CDT run `cdt_normalisation = "liggghts"`, EPSD2 run: not recorded.' in md)
os.makedirs(os.path.join(WORK, "old_binary"))
with open(os.path.join(WORK, "old_binary", "summary.json"), "w") as fh:
    json.dump({"metadata": {"case_text": "[contact]\nrolling = \"epsd2\"\n"}}, fh)
check("a summary of a binary before session 20 (no form recorded): the forms it had, shear-plane and Ai",
      ht.run_rolling_forms(os.path.join(WORK, "old_binary")) == {"cdt_normalisation": "shear_plane", "epsd2_stiffness": "ai"})
check("the figure written", os.path.getsize(os.path.join(WORK, "out", "hopper_transient.png")) > 10000)

# Which snapshots are tabulated: the first, one per `every`, the last, and the nearest to each
# Figure 2.12 time when within 0.011 s.
times = [0.0, 0.01, 0.02, 0.05, 0.1, 0.11, 0.2, 0.23, 0.3]
check("picked: 0, 0.1, 0.2, 0.3 and 0.23 for t = 0.22", ht.pick_snapshots(times, 0.1, (0.22,)) == [0, 4, 6, 7, 8])
check("a time 0.02 s from every snapshot adds none", ht.pick_snapshots(times, 0.1, (0.15,)) == [0, 4, 6, 8])
check("the run's last time recorded", js["cdt"]["t_last_s"] == 0.1)
check("EPSD2's front behind CDT's by 20 mm at the one snapshot past t = 0", doc0["lead"]["snapshots"] == 1
      and doc0["lead"]["epsd2_front_behind"] == 1 and abs(doc0["lead"]["front_diff_m"][0] + 0.02) < 1e-12)


# Section 2.4.4's findings as orderings, on hand-made rows and profiles.
def series_of(fronts):
    return {"rows": [{"t_s": t, "dense_front_m": f} for t, f in fronts.items()], "t_last_s": max(fronts)}


def prof(vs, x0=0.1063):
    return {"x_m": [x0 + 0.005 * k for k in range(len(vs))], "v_m_s": vs}


T1, T2, T3 = ht.FIG_2_12_TIMES
ser = {"cdt": series_of({T1: 0.15, T2: 0.17, T3: 0.2}), "epsd2": series_of({T1: 0.12, T2: 0.14, T3: 0.2})}
pro = {"cdt": {T1: prof([0.2, 0.3, 0.5, 0.7]), T2: prof([0.2, 0.3, 0.4, 0.5]), T3: prof([0.2, 0.25, 0.3, 0.3])},
       "epsd2": {T1: prof([0.3, 0.4, None, 0.8]), T2: prof([0.3, 0.3, 0.5, 0.5]), T3: prof([0.1, 0.2, 0.2, 0.2])}}
fd = ht.thesis_findings(ser, pro)
check("five findings", len(fd) == 5)
check("EPSD2 faster at 2.38 and 2.75 s: same ordering (means skip empty sections: 0.5 vs 0.425)",
      fd[0]["verdict"] == "same ordering" and "+0.075 m/s at 2.38" in fd[0]["measured"])
check("EPSD2's dense bed ends upstream at both: same ordering", fd[1]["verdict"] == "same ordering")
check("EPSD2 slower at 5 s: same ordering", fd[2]["verdict"] == "same ordering" and "-0.088" in fd[2]["measured"])
check("CDT's downstream half slows from 0.6 to 0.3 m/s: same ordering",
      fd[3]["verdict"] == "same ordering" and "0.600 m/s at 2.38" in fd[3]["measured"])
check("the PIV comparison is not testable", fd[4]["verdict"].startswith("not testable"))
ser["epsd2"]["rows"][1]["dense_front_m"] = 0.2
pro["epsd2"][T3] = prof([0.3, 0.3, 0.3, 0.3])
fd = ht.thesis_findings(ser, pro)
check("ahead at one time, behind at the other: no consistent ordering", fd[1]["verdict"] == "no consistent ordering")
check("EPSD2 faster at 5 s: opposite ordering", fd[2]["verdict"] == "opposite ordering")
del pro["epsd2"][T2], pro["cdt"][T3]
ser["epsd2"]["rows"] = ser["epsd2"]["rows"][:1]
fd = ht.thesis_findings(ser, pro)
check("times not reached are said so", [f["verdict"] for f in fd[:4]] == ["not reached"] * 4)

# surface_profiles asks the binary only for the times the run reached, over the PIV window.
fake = os.path.join(WORK, "fake_gransol")
with open(fake, "w") as f:
    f.write("#!/usr/bin/python3\nimport json, sys\na = sys.argv[1:]\n"
            "if a[0] == 'mass-flow':\n    print(json.dumps({'steady_found': 0, 'mass_flow_g_per_s': 0.25, "
            "'mass_flow_window_from_s': 0.05, 't_end_s': 0.1}))\n    sys.exit(0)\n"
            "ts = [float(t) for t in a[a.index('--times') + 1:]]\n"
            "open(sys.argv[0] + '.args', 'w').write(' '.join(a))\n"
            "print(json.dumps({'profiles': [{'t_s': t, 'x_m': [0.1063], 'v_m_s': [t]} for t in ts]}))\n")
os.chmod(fake, 0o755)
pr = ht.surface_profiles(fake, "RUN", 2.76)
args = open(fake + ".args").read()
check("profiles for 2.38 and 2.75 s only (run at 2.76 s)", sorted(pr) == [T1, T2] and pr[T2]["v_m_s"] == [T2])
check("asked over the PIV window 103.8-203.8 mm", "--from 0.1038 --to 0.2038" in args and args.startswith("surface-velocity RUN"))
check("a run short of 2.38 s asks nothing", ht.surface_profiles(fake, "RUN", 1.0) == {})
lines, doc = ht.hopper_report(WORK, os.path.join(WORK, "out2"), 0.1, fake, plot=False)
check("the report with a binary: a Figure 2.12 table marked not reached, and the findings",
      "| 2.38 | not reached | not reached | - |" in lines and len(doc["findings"]) == 6)
check("the mass flow not steady is said so, with the rate so far",
      doc["findings"][5]["verdict"] == "not reached" and "CDT 0.25 g/s over 0.05-0.10 s" in doc["findings"][5]["measured"])
check("a run still going (no mass_out.csv): its mass flow is not asked for", ht.mass_flow(fake, os.path.join(WORK, "old_binary")) == {"in_progress": True})
# The plane's steady window: asked with --from 4.75 --bin 0.2; a run too short for it (gransol
# refuses the window, exit 2, naming --from) is asked for the search instead.
for refuses in (False, True):
    fk = os.path.join(WORK, f"fake_mass_flow_{int(refuses)}")
    with open(fk, "w") as f:
        f.write("#!/usr/bin/python3\nimport json, sys\na = sys.argv[1:]\n"
                "open(sys.argv[0] + '.args', 'a').write(' '.join(a) + '\\n')\n"
                + ("if '--from' in a:\n    sys.stderr.write('gransol mass-flow: --from 4.75: the window must start ...')\n    sys.exit(2)\n"
                   if refuses else "") +
                "print(json.dumps({'steady_found': 0, 'mass_flow_g_per_s': 1.0}))\n")
    os.chmod(fk, 0o755)
    ht.mass_flow(fk, os.path.join(WORK, "quick_cdt"))
    asked = open(fk + ".args").read().splitlines()
    if refuses:
        check("a run too short for the window: the search asked next", len(asked) == 2 and "--from" in asked[0]
              and asked[1] == "mass-flow " + os.path.join(WORK, "quick_cdt"))
    else:
        check("the plane's window asked: --from 4.75 --bin 0.2", asked == ["mass-flow " + os.path.join(WORK, "quick_cdt") + " --from 4.75 --bin 0.2"])
mfw = ht.mass_flow_finding({"cdt": {"steady_found": 1, "mass_flow_g_per_s": 14.06, "beta0_g": -57.0, "t_steady_s": 4.75,
                                    "window_given_from_s": 4.75, "t_end_s": 6.015, "steady_bin_s": 0.2}})
check("a window given: said so, with its span and bins", "CDT 14.06 g/s (+10.7%)" in mfw["measured"]
      and "over 4.75-6.01 s (window chosen by eye" in mfw["measured"] and "0.2 s bins" in mfw["measured"])
mfp = ht.mass_flow_finding({"cdt": {"steady_found": 0, "mass_flow_g_per_s": 0.25}, "epsd2": {"in_progress": True}})
check("a run still going: the mass-flow finding says so", mfp["verdict"] == "not reached" and "EPSD2 still running" in mfp["measured"])
mf = ht.mass_flow_finding({"cdt": {"steady_found": 1, "mass_flow_g_per_s": 11.43, "beta0_g": -30.0, "t_steady_s": 2.5},
                           "epsd2": {"steady_found": 1, "mass_flow_g_per_s": 13.97, "beta0_g": -40.0, "t_steady_s": 3.0}})
check("steady flows against 12.7 g/s: -10.0% and +10.0%", "11.43 g/s (-10.0%)" in mf["measured"]
      and "13.97 g/s (+10.0%)" in mf["measured"] and mf["verdict"].startswith("measured"))
mfm = ht.mass_flow_finding({"cdt": {"steady_found": 1, "mass_flow_g_per_s": 12.7, "beta0_g": -42.1, "t_steady_s": 5.2},
                            "epsd2": {"steady_found": 0, "mass_flow_g_per_s": 1.7, "mass_flow_window_from_s": 3.0, "t_end_s": 6.0}})
check("one model steady, the other not: the number for the one, 'not steady yet' with its rate for the other",
      "CDT 12.70 g/s (+0.0%)" in mfm["measured"] and "steady from 5.20 s" in mfm["measured"]
      and "EPSD2 not steady yet (1.70 g/s over 3.00-6.00 s)" in mfm["measured"]
      and mfm["verdict"] == "measured for CDT only (one seed; see the spread caveat)")
# Hopper discharge: the synthetic runs have one row past t = 0, too few for a rate.
check("one row past t = 0: no discharge rate", ht.discharge_rate(js["cdt"]) is None)
ser_d = {"mass_flow_scale": 25.4, "rows": [{"t_s": 0.0, "mass_hopper_kg": 5e-5}, {"t_s": 0.5, "mass_hopper_kg": 5e-5},
                                           {"t_s": 0.9, "mass_hopper_kg": 4.5e-5}, {"t_s": 1.0, "mass_hopper_kg": 4e-5}]}
dr = ht.discharge_rate(ser_d)
check("discharge over the last 0.5 s: 1e-5 kg x 25.4 / 0.5 s = 0.508 g/s", abs(dr[0] - 0.508) < 1e-9 and dr[1:] == (0.5, 1.0))
# The plane's budget over the same rows: in 0.508 g/s, out 2e-6 kg x 25.4 / 0.5 s = 0.1016 g/s, the
# plane at 3e-5 kg x 25.4 = 0.762 g, the dense front from 40 to 60 mm in 0.5 s = 40 mm/s.
for r, (mo, mp, fr) in zip(ser_d["rows"], [(0, 0, 0), (1e-6, 2e-5, 0.04), (2e-6, 2.5e-5, 0.05), (3e-6, 3e-5, 0.06)]):
    r.update(mass_out_kg=mo, mass_plane_kg=mp, dense_front_m=fr, leading_edge_m=fr, speed_plane_m_s=None)
ser_d["t_last_s"] = 1.0
pb = ht.plane_budget(ser_d)
check("plane budget: in 0.508, out 0.1016, gain 0.4064 g/s, holds 0.762 g, front 40 mm/s",
      abs(pb["discharge_g_s"] - 0.508) < 1e-9 and abs(pb["outflow_g_s"] - 0.1016) < 1e-9
      and abs(pb["gain_g_s"] - 0.4064) < 1e-9 and abs(pb["plane_g"] - 0.762) < 1e-9
      and abs(pb["front_speed_m_s"] - 0.04) < 1e-12 and (pb["t0_s"], pb["t1_s"]) == (0.5, 1.0))
lb = ht.report_lines({"series": {"cdt": ser_d, "epsd2": ser_d}, "lead": None, "runs": "R"})
check("the report states the budget for both models",
      any("0.1 and 0.1 g/s leave it, so it still gains 0.4 and 0.4 g/s; it holds 0.8 and 0.8 g" in l
          and "advances 40 and 40 mm/s" in l for l in lb))
check("no budget with one row past t = 0", ht.plane_budget(js["cdt"]) is None)
check("the report's lines are the same read back from its JSON (update_hopper_section.py --check)",
      ht.report_lines(json.loads(json.dumps(doc))) == lines and ht.report_section(doc)[0] == ht.SECTION_TITLE)


# Several seeds (scripts/hopper_seeds.py's names): seed 2 of each model beside the runs above, with
# dense beds of 8 (CDT) and 7 (EPSD2) sections and 20 and 25 spheres out at 0.1 s (taken from the
# first section, which keeps 80 and 75 spheres, still a layer).
check("seed from the name: quick_cdt is 1, quick_cdt_s2 is 2, quick_epsd2_s13/ is 13",
      ht.run_seed("R/quick_cdt") == 1 and ht.run_seed("R/quick_cdt_s2") == 2 and ht.run_seed("R/quick_epsd2_s13/") == 13)
for model, dense, gone in (("quick_cdt_s2", 8, 20), ("quick_epsd2_s2", 7, 25)):
    os.makedirs(os.path.join(WORK, model, "snapshots"))
    p0, v0 = bed(dense, 6)
    write_snap(os.path.join(WORK, model, "snapshots", "snap_000000.h5"), 0.0, p0, v0)
    p1, v1 = bed(dense, 6, removed=gone)
    write_snap(os.path.join(WORK, model, "snapshots", "snap_000001.h5"), 0.1, p1, v1)
fs = ht.find_seed_runs(WORK)
check("seed runs found, seed 1 first; the detailed table keeps seed 1",
      {m: list(v) for m, v in fs.items()} == {"cdt": [1, 2], "epsd2": [1, 2]}
      and ht.find_runs(WORK)["cdt"] == os.path.join(WORK, "quick_cdt"))
ss = {m: {k: ht.run_series(d, 0.1) for k, d in v.items()} for m, v in fs.items()}
summ = ht.seed_summary(ss, {"cdt": {1: {0.1: 0.30}, 2: {0.1: 0.34}}, "epsd2": {1: {0.1: 0.25}}}, times=(0.1, 0.7))
check("one row (0.7 s reached by no seed is left out)", [r["t_s"] for r in summ["rows"]] == [0.1])
r = summ["rows"][0]
gram = 1e3 * SCALE * M_P
check("mass out over seeds: CDT 10 and 20 spheres, EPSD2 10 and 25 (mean, sd, n)",
      abs(r["cdt"]["mass_out_g"][0] - 15 * gram) < 1e-12 and abs(r["cdt"]["mass_out_g"][1] - math.sqrt(50) * gram) < 1e-12
      and r["cdt"]["mass_out_g"][2] == 2 and abs(r["epsd2"]["mass_out_g"][0] - 17.5 * gram) < 1e-12)
check("dense fronts over seeds: CDT 50 and 40 mm, EPSD2 30 and 35 mm",
      abs(r["cdt"]["dense_front_m"][0] - 0.045) < 1e-12 and abs(r["epsd2"]["dense_front_m"][0] - 0.0325) < 1e-12)
check("paired EPSD2 - CDT front: -20 and -5 mm, mean -12.5 mm, sd 10.6 mm",
      abs(r["paired"]["dense_front_m"][0] + 0.0125) < 1e-12 and abs(r["paired"]["dense_front_m"][1] - math.sqrt(2) * 0.0075) < 1e-12)
check("PIV window: CDT 0.32 +- 0.028 (2), EPSD2 one seed, paired only where both have it",
      abs(r["cdt"]["window_speed_m_s"][0] - 0.32) < 1e-12 and r["epsd2"]["window_speed_m_s"] == [0.25, None, 1]
      and abs(r["paired"]["window_speed_m_s"][0] + 0.05) < 1e-12 and r["paired"]["window_speed_m_s"][2] == 1)
tl = ht.seed_table_lines(summ)
check("the table: paired front as mean +- SE (10.6 / sqrt 2 = 7.5 mm)", any(l.startswith("| 0.1 |") and "| -12 +- 8 (2) |" in l for l in tl))
lines2, doc2 = ht.hopper_report(WORK, os.path.join(WORK, "out3"), 0.1, plot=False, seed_times=(0.1,))
check("the report with two seeds: the over-seeds table, each model's seeds named",
      any(l.startswith("Over seeds (CDT seeds 1, 2; EPSD2 seeds 1, 2)") for l in lines2)
      and doc2["seeds"]["t_last_s"] == {"cdt": {"1": 0.1, "2": 0.1}, "epsd2": {"1": 0.1, "2": 0.1}})
check("the two-seed report reads back from its JSON", ht.report_lines(json.loads(json.dumps(doc2))) == lines2)
check("one seed each: no over-seeds table", not any(l.startswith("Over seeds") for l in lines))
check("the findings' header says which seed they read", "this project (one seed per model)" in ht.findings_lines([])[0]
      and "the lowest seed of each model" in ht.findings_lines([], True)[0])
# Seed 1 from a record (hopper_transient --seed1-record): seeds 2 run elsewhere, seed 1's directory
# gone, its JSON kept. The over-seeds table must come out as it did with seed 1's directory there.
rec_path = os.path.join(WORK, "seed1_record.json")
os.makedirs(os.path.join(WORK, "seed1_only"), exist_ok=True)
os.makedirs(os.path.join(WORK, "seeds2_only"), exist_ok=True)
for model in ("quick_cdt", "quick_epsd2"):
    shutil.copytree(os.path.join(WORK, model), os.path.join(WORK, "seed1_only", model))
    shutil.copytree(os.path.join(WORK, model + "_s2"), os.path.join(WORK, "seeds2_only", model + "_s2"))
_, doc1 = ht.hopper_report(os.path.join(WORK, "seed1_only"), os.path.join(WORK, "out4"), 0.1, plot=False, seed_times=(0.1,))
json.dump(doc1, open(rec_path, "w"))
lines5, doc5 = ht.hopper_report(os.path.join(WORK, "seeds2_only"), os.path.join(WORK, "out5"), 0.1, plot=False,
                                seed_times=(0.1,), record=rec_path)
check("seed 1 from the record: the over-seeds table as with seed 1's directory (seeds 1, 2; same numbers)",
      json.loads(json.dumps(doc5["seeds"]["rows"])) == json.loads(json.dumps(doc2["seeds"]["rows"]))
      and doc5["seeds"]["seeds"] == {"cdt": [1, 2], "epsd2": [1, 2]})
check("seed 1 from the record: the detailed table is seed 1's, and the JSON says where it came from",
      doc5["series"]["cdt"]["run"].endswith(os.path.join("seed1_only", "quick_cdt"))
      and doc5["seed1_record"]["epsd2"]["record"] == rec_path)
check("the section names the record", any("Seed 1 of CDT and EPSD2 from the record" in l for l in ht.report_section(doc5)))
check("a record beside a seed-1 directory is not used for that model",
      "seed1_record" not in ht.hopper_report(os.path.join(WORK, "seed1_only"), os.path.join(WORK, "out6"), 0.1, plot=False,
                                             seed_times=(0.1,), record=rec_path)[1])
bad = dict(doc1, series={"cdt": dict(doc1["series"]["cdt"], run=os.path.join(WORK, "quick_cdt_s2"))})
json.dump(bad, open(rec_path + ".bad", "w"))
try:
    ht.hopper_report(os.path.join(WORK, "seeds2_only"), os.path.join(WORK, "out7"), 0.1, plot=False, record=rec_path + ".bad")
    check("a record whose detailed run is seed 2: refused", False)
except SystemExit as e:
    check("a record whose detailed run is seed 2: refused, naming it", "not seed 1" in str(e) and "quick_cdt_s2" in str(e))

os.makedirs(os.path.join(WORK, "other_cdt_s2", "snapshots"))
try:
    ht.find_seed_runs(WORK)
    check("two directories for CDT seed 2: refused", False)
except SystemExit as e:
    check("two directories for CDT seed 2: refused, both named", "quick_cdt_s2" in str(e) and "other_cdt_s2" in str(e))

if failures:
    print(f"{len(failures)} hopper-transient check(s) failed")
    sys.exit(1)
print("all hopper-transient checks passed")
