#!/usr/bin/python3
"""Runs the quick heated-plane study and writes docs/report/heated_quick.json (issue 7's checks).

Runs (two at a time, one thread each): the three cases x {two_way, one_way, off}; for the heated
strip also the coupling interval refined 4x (24 -> 6 steps), seeds 2 and 3 (the seed spread), and
the attribution runs with only friction (mu_s, mu_r) or only elasticity (E, nu) following
temperature. Then heated_report.py on each, and the comparisons:
  - one-way against off: the flow (outlet events: time, id, position, velocity) bit for bit;
  - two-way against one-way and off: steady mass flow, t_s, outlet mixing-cup temperature;
  - refinement: |dT_outlet| < 1 K and |d mass flow| < the seed-to-seed spread;
  - attribution: the share of the two-way change in mass flow that each property group carries.
Also the quick form against a less-reduced run (E / 1e3 instead of E / 1e4), three seeds of the
attribution runs and of the fixed-temperature strip run (so the shares carry a seed spread), the
hot-particle case on an adiabatic plane and the heated strip given a heat flux instead of 800 C.
--continue-from OLD: a run whose directory in OLD holds checkpoints/final.h5 of a shorter run of
the same case is copied and continued from it (gransol run --restart; a restart is bit-identical
to the uninterrupted run, tests kill_restart and "restart from a checkpoint").
Usage: run_quick.py OUT_DIR [--gransol build/gransol] [--jobs 2] [--continue-from OLD]
"""
import argparse, csv, json, os, shutil, subprocess
from concurrent.futures import ThreadPoolExecutor
import numpy as np
from outlet import outlet_window

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--gransol", default=os.path.join(ROOT, "build", "gransol"))
ap.add_argument("--jobs", type=int, default=2)
ap.add_argument("--continue-from", dest="cont", default=None)
ap.add_argument("--no-variants", action="store_true", help="skip the adiabatic-plane and flux-strip runs")
ap.add_argument("--duration", type=float, default=0.8, help="run length, s (the case files say 0.8; longer runs by restart)")
ap.add_argument("--only", default=None, help="comma-separated run names: run and compare only these")
ap.add_argument("--report", default=os.path.join(ROOT, "docs", "report", "heated_quick.json"))
a = ap.parse_args()
WALL_T = {"hot_particles": 296.15, "heated_strip": 1073.15, "irradiated": 296.15, "hot_particles_adiabatic": 296.15,
          "heated_strip_flux": 1073.15}  # (flux run: no wall temperature is modelled, its h is not reported)
DURATION = a.duration  # s; the case files say 0.8 s, the 10-minute quick form
runs = {}
for case in ("hot_particles", "heated_strip", "irradiated"):
    for c in ("twoway", "oneway", "off"):
        runs[f"{case}_{c}"] = (f"quick_{case}_{c}.toml", [])
# The less-reduced run the quick form is checked against: E / 1e3 (dt 0.5 us, same 48 us coupling interval).
runs["heated_strip_twoway_E1e-3"] = ("quick_heated_strip_twoway.toml", ["materials.E_scale=1e-3", "run.dt_s=5e-7", "thermal.real_E_scale=1e3",
                                                                          "thermal.coupling_interval_steps=96", "contact.max_overlap_fraction=0.05"])
runs["heated_strip_twoway_interval6"] = ("quick_heated_strip_twoway.toml", ["thermal.coupling_interval_steps=6"])
# One-way, the flow is the same bit for bit at either interval, so this isolates the interval's
# effect on the temperatures from the flow's chaotic divergence that a two-way refinement adds.
runs["heated_strip_oneway_interval6"] = ("quick_heated_strip_oneway.toml", ["thermal.coupling_interval_steps=6"])
for s in (2, 3):
    runs[f"heated_strip_twoway_seed{s}"] = ("quick_heated_strip_twoway.toml", [f"run.seed={s}"])
    runs[f"heated_strip_off_seed{s}"] = ("quick_heated_strip_off.toml", [f"run.seed={s}"])
# Attribution: friction only (mu_s, mu_r follow temperature) and elasticity only (E, nu), three seeds each.
ATTR_SEEDS = {"friction_only": ("", "_seed2", "_seed3"), "elastic_only": ("", "_seed2", "_seed3")}
for g, seeds in ATTR_SEEDS.items():
    for s in seeds:
        runs[f"heated_strip_twoway_{g}{s}"] = ("quick_heated_strip_twoway.toml", [f'thermal.follow="{g}"'] + ([f"run.seed={s[-1]}"] if s else []))
# Case 1's other floor: adiabatic instead of held at 23 C; case 2's other heating: 300 kW/m2 through the strip.
if not a.no_variants:
    runs["hot_particles_adiabatic_twoway"] = ("quick_hot_particles_twoway.toml", ['wall.0.thermal_bc="adiabatic"'])
    runs["heated_strip_flux_twoway"] = ("quick_heated_strip_twoway.toml", ['wall.0.thermal_bc="flux"', "wall.0.heat_flux_W_m2=3e5"])
if a.only:
    keep = a.only.split(",")
    runs = {n: v for n, v in runs.items() if n in keep}


def run(name):
    case, sets = runs[name]
    d = os.path.join(a.out, name)
    if os.path.exists(os.path.join(d, "summary.json")):  # done already (not a shorter run copied in)
        sm = json.load(open(os.path.join(d, "summary.json")))
        if sm["observables"]["t_end_s"] >= DURATION - 1e-9:
            return name, sm["timing_s"]["total"]
    cmd = [a.gransol, "run", os.path.join(HERE, case), "--out", d, "--threads", "1", "--quiet"]
    old = os.path.join(a.cont, name) if a.cont else None
    if old and os.path.exists(os.path.join(old, "checkpoints", "final.h5")):
        shutil.rmtree(d, ignore_errors=True)
        shutil.copytree(old, d)
        cmd += ["--restart", os.path.join(d, "checkpoints", "final.h5")]
    else:
        cmd += ["--overwrite"]
    for s in sets:
        cmd += ["--set", s]
    if abs(DURATION - 0.8) > 1e-9:
        cmd += ["--set", f"run.duration_s={DURATION}"]
    subprocess.run(cmd, check=True)
    return name, json.load(open(os.path.join(d, "summary.json")))["timing_s"]["total"]


os.makedirs(a.out, exist_ok=True)
with ThreadPoolExecutor(a.jobs) as ex:
    order = [n for n in runs if n == "heated_strip_twoway_E1e-3"] + [n for n in runs if n != "heated_strip_twoway_E1e-3"]
    for name, sec in ex.map(run, order):
        print(f"{name}: {sec:.0f} s", flush=True)
rep = {}
for name in runs:
    d = os.path.join(a.out, name)
    case = name.split("_twoway")[0].split("_oneway")[0].split("_off")[0]
    if "_off" in name:  # no thermal module: only the flow part of the report applies
        out = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts", "heated_report.py"), d, "--wall-T", str(WALL_T[case])],
                             capture_output=True, text=True)
    else:
        out = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts", "heated_report.py"), d, "--wall-T", str(WALL_T[case])],
                             capture_output=True, text=True, check=True)
    r = json.load(open(os.path.join(d, "heated_report.json"))) if os.path.exists(os.path.join(d, "heated_report.json")) else {}
    s = json.load(open(os.path.join(d, "summary.json")))
    keep = {k: r.get(k) for k in ("t_steady_s", "steady_mass_flow_kg_s", "beta0_kg", "outlet_mixing_cup_T_steady_K",
                                  "outlet_T_spread_steady_K", "h_mean_strip_W_m2K", "h_sullivan_sabersky_W_m2K", "thermal_closure_rel")}
    keep["wall_clock_s"] = s["timing_s"]["total"]
    keep["particles_end"] = s["observables"]["particles_end"]
    keep["heat_by_path_J"] = r.get("heat_by_path_J")
    keep["T_by_layer_K"] = r.get("T_by_layer_K")
    rep[name] = keep


def events(name):
    rows = list(csv.DictReader(open(os.path.join(a.out, name, "mass_out.csv"))))
    return [(r["t_s"], r["id"], r["x_m"], r["y_m"], r["z_m"], r["vx_m_s"], r["vy_m_s"], r["vz_m_s"]) for r in rows]


def window(name, t0=DURATION - 0.2, t1=DURATION):
    """Outlet mixing-cup temperature (K) and mass rate (kg/s) over a window common to every run. The
    outlet temperature of the heated cases still rises at 0.8 s (~75 K/s in the strip case) after the
    mass flow has settled (t_s 0.36-0.68 s), so temperatures are compared over the same window."""
    return outlet_window(os.path.join(a.out, name), t0, t1)


WT, WM = f"outlet_T_window_{DURATION - 0.2:.1f}_{DURATION:.1f}_K", f"mass_rate_window_{DURATION - 0.2:.1f}_{DURATION:.1f}_kg_s"
for n in rep:
    rep[n][WT], rep[n][WM] = window(n)
checks = {}


def check(fn):
    """Runs one group of comparisons; a group whose runs are not in this study (--only) is skipped."""
    try:
        fn()
    except (KeyError, FileNotFoundError) as e:
        print(f"skipped {fn.__name__}: a run is not in this study ({e})")
    except TypeError as e:  # a quantity the report could not form (e.g. no steady window)
        print(f"skipped {fn.__name__}: {e}")


for case in ("hot_particles", "heated_strip", "irradiated"):
    def g_oneway_vs_off():
        checks[f"{case}_oneway_flow_equals_off_bitwise"] = events(f"{case}_oneway") == events(f"{case}_off")

    def g_vs_off():
        for c in [c for c in ("twoway", "oneway") if f"{case}_{c}" in rep]:
            m, m0 = rep[f"{case}_{c}"]["steady_mass_flow_kg_s"], rep[f"{case}_off"]["steady_mass_flow_kg_s"]
            checks[f"{case}_{c}_mass_flow_change_vs_off_pct"] = 100 * (m - m0) / m0 if m and m0 else None

    check(g_oneway_vs_off)
    check(g_vs_off)


def g_E1e3():
    for k in ("steady_mass_flow_kg_s", "outlet_mixing_cup_T_steady_K", WT, "h_mean_strip_W_m2K", "t_steady_s"):
        q, r = rep["heated_strip_twoway"][k], rep["heated_strip_twoway_E1e-3"][k]
        checks[f"E1e-4_vs_E1e-3_{k}"] = [q, r]


check(g_E1e3)


def g_refine():
    flows = [rep[n]["steady_mass_flow_kg_s"] for n in ("heated_strip_twoway", "heated_strip_twoway_seed2", "heated_strip_twoway_seed3")]
    Ts = [rep[n]["outlet_mixing_cup_T_steady_K"] for n in ("heated_strip_twoway", "heated_strip_twoway_seed2", "heated_strip_twoway_seed3")]
    checks["heated_strip_twoway_seed_sd_mass_flow_kg_s"] = float(np.std(flows, ddof=1))
    checks["heated_strip_twoway_seed_sd_outlet_T_K"] = float(np.std(Ts, ddof=1))
    dT = rep["heated_strip_twoway_interval6"]["outlet_mixing_cup_T_steady_K"] - rep["heated_strip_twoway"]["outlet_mixing_cup_T_steady_K"]
    dm = rep["heated_strip_twoway_interval6"]["steady_mass_flow_kg_s"] - rep["heated_strip_twoway"]["steady_mass_flow_kg_s"]
    checks["refine4x_outlet_T_change_K"] = dT
    checks["refine4x_mass_flow_change_kg_s"] = dm
    checks["refine4x_outlet_T_change_common_window_K"] = (rep["heated_strip_twoway_interval6"][WT] -
                                                         rep["heated_strip_twoway"][WT])
    checks["refine4x_outlet_T_common_window_below_1K"] = abs(checks["refine4x_outlet_T_change_common_window_K"]) < 1.0
    checks["heated_strip_twoway_seed_sd_outlet_T_common_window_K"] = float(np.std(
        [rep[f"heated_strip_twoway{s}"][WT] for s in ("", "_seed2", "_seed3")], ddof=1))
    checks["refine4x_oneway_outlet_T_change_K"] = (rep["heated_strip_oneway_interval6"]["outlet_mixing_cup_T_steady_K"] -
                                                  rep["heated_strip_oneway"]["outlet_mixing_cup_T_steady_K"])
    checks["refine4x_oneway_flow_bitwise_same"] = events("heated_strip_oneway_interval6") == events("heated_strip_oneway")
    checks["refine4x_outlet_T_below_1K"] = abs(dT) < 1.0
    checks["refine4x_mass_flow_below_seed_sd"] = abs(dm) < checks["heated_strip_twoway_seed_sd_mass_flow_kg_s"]


check(g_refine)
SEEDS = ("", "_seed2", "_seed3")
flow = lambda n: rep[n]["steady_mass_flow_kg_s"]
f0 = d20 = None


def g_flow():
    global f0, d20
    # Flow response with its seed spread: three seeds each of two-way and off (common random numbers:
    # seed s of every variant inserts the same particles at the same times).
    f2 = np.array([flow(f"heated_strip_twoway{s}") for s in SEEDS])
    f0 = np.array([flow(f"heated_strip_off{s}") for s in SEEDS])
    checks["heated_strip_off_seed_sd_mass_flow_kg_s"] = float(np.std(f0, ddof=1))
    d20 = f2 - f0
    checks["heated_strip_twoway_minus_off_per_seed_kg_s"] = d20.tolist()
    checks["heated_strip_twoway_minus_off_mean_kg_s"] = float(d20.mean())
    checks["heated_strip_twoway_minus_off_sem_kg_s"] = float(np.std(d20, ddof=1) / np.sqrt(len(d20)))
    checks["heated_strip_twoway_vs_off_pct"] = float(100 * d20.mean() / f0.mean())


check(g_flow)


def g_attr():
    # Attribution: the share of the two-way change each property group carries, paired by seed.
    for g, seeds in ATTR_SEEDS.items():
        fg = np.array([flow(f"heated_strip_twoway_{g}{s}") for s in seeds])
        dg = fg - f0[:len(seeds)]
        d20s = d20[:len(seeds)]
        share = dg.mean() / d20s.mean() if d20s.mean() != 0 else None
        checks[f"attribution_{g}_share_of_twoway_change"] = float(share) if share is not None else None
        # delta-method sd of a ratio of two means of paired differences (needs more than one seed)
        if share is not None and len(dg) > 1:
            n = len(dg)
            c = np.cov(dg, d20s, ddof=1) / n
            var = (c[0, 0] - 2 * share * c[0, 1] + share ** 2 * c[1, 1]) / d20s.mean() ** 2
            checks[f"attribution_{g}_share_sd"] = float(np.sqrt(max(var, 0.0)))
        checks[f"attribution_{g}_change_per_seed_kg_s"] = dg.tolist()


check(g_attr)
for n in rep:
    checks.setdefault("t_steady_s", {})[n] = rep[n]["t_steady_s"]
json.dump({"runs": rep, "checks": checks}, open(a.report, "w"), indent=1)
print(json.dumps(checks, indent=1))
