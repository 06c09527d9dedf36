#!/usr/bin/python3
"""Runs a quick Table 2.3 sensitivity case in LIGGGHTS 3.8, the program the thesis ran, to tell a
disagreement of gransol with Table 2.3 that comes from the contact model or integrator (LIGGGHTS
would then agree with the thesis) from one that comes from the set-up (LIGGGHTS would agree with
gransol). Debian 12 packages LIGGGHTS-PUBLIC 3.8.0 (`apt-get install liggghts`); gransol neither
links nor calls it, and CI does not install it (docs/dependencies.md).

  liggghts_sensitivity.py CASE.toml --out DIR [--seed S] [--liggghts PATH] [--write-only]
  liggghts_sensitivity.py --analyse DIR [DIR ...] [--roi-mm 35 65] [--from-s 0.09] [--json OUT]
                          [--more NAME=JSON ...]

CASE is a cases/sensitivity check_inlet_<rate|drop|raten|dropn>_<variant>.toml (the quick strip
fed a fixed mass rate; for the monodisperse number-rate sets, raten and dropn, that mass rate is
their fixed particle rate times one sphere's mass, so massrate carries it).
The LIGGGHTS input carries the case's physics one for one:
- domain, incline (gravity tilted about y: g (sin a, 0, -cos a), as gransol's plane frame), periodic y;
- the floor z = 0 and the back wall x = 0 (fix wall/gran, primitive planes, the particle-wall set);
- Hertz with tangential history and no rolling friction (pair gran model hertz tangential history;
  the study excluded rolling friction, section 2.3.3), E times the case's E_scale, nu, e, mu_s;
- the inlet box fed the case's mass_rate_kg_s at its velocity (fix insert/rate/region massrate;
  its insert_every is 1 ms rather than the case's period, since LIGGGHTS places spheres by random
  sequential addition, which stalls near phi 0.3, while the case's 10 ms asks for 0.27 at once);
- the outlet plane as the box's x face: the boundary is fixed in x and a particle crossing it is
  lost (thermo_modify lost ignore), where gransol deletes it within outlet_delete_within_steps;
- the case's dt, skin and duration; a dump of id, radius, position and velocity at every snapshot
  interval.
--analyse reads the dumps: per snapshot the mean speed (m/s) of the particles with centres in the
ROI (x in [x0, x1] mm, inclusive as run_series.roi_series), V their mean over the snapshots at
t >= T0 (s): Table 2.3's observable as gransol's reports take it; and from log.liggghts the feed
LIGGGHTS delivered over the same window (kg/s for the 80 mm width), which falls short of the rate
asked when the inlet box is crowded (LIGGGHTS warns and does not carry the shortfall).
"""
import argparse, glob, json, math, os, re, subprocess, sys, tomllib
import numpy as np

# Seeds for LIGGGHTS's random streams: primes above 10000, as its fixes demand, one triple per seed.
PRIMES = [(15485863, 32452843, 86028157), (49979687, 67867967, 86028121), (104395301, 122949823, 141650939),
          (160481183, 179424673, 198491317)]


def liggghts_input(case, seed=1):
    """The LIGGGHTS input text for a sensitivity case (the parsed TOML); raises ValueError for a case
    it cannot carry (side walls, rolling friction, no mass rate)."""
    dom, run, con = case["domain"], case["run"], case.get("contact", {})
    if con.get("rolling", "none") != "none":
        raise ValueError("only cases without rolling friction (the sensitivity study's) are carried")
    if not dom.get("periodic", [False, False, False])[1]:
        raise ValueError("only the periodic strip is carried (a walled case needs side walls)")
    ins = case["insert"]
    if len(ins) != 1 or "mass_rate_kg_s" not in ins[0]:
        raise ValueError("the case needs one [[insert]] with mass_rate_kg_s (a check_inlet_rate_* case)")
    ins, out = ins[0], case["outlet"]
    if len(out) != 1 or [float(v) for v in out[0]["normal"]] != [1.0, 0.0, 0.0]:
        raise ValueError("the case needs one outlet with normal +x")
    walls = case.get("wall", [])
    planes = {(tuple(float(v) for v in w["normal"]), tuple(float(v) for v in w["origin_m"])) for w in walls}
    if planes != {((0.0, 0.0, 1.0), (0.0, 0.0, 0.0)), ((1.0, 0.0, 0.0), (0.0, 0.0, 0.0))}:
        raise ValueError("the case's walls must be the floor z = 0 and the back wall x = 0")
    mats = case["materials"]
    Es = float(mats.get("E_scale", 1.0))
    part, wall = mats["define"]["sens_particle"], mats["define"]["sens_wall"]
    pp, pw = mats["pair"]["sens_particle:sens_particle"], mats["pair"]["sens_particle:sens_wall"]
    if pp.get("mu_r", 0) or pw.get("mu_r", 0):
        raise ValueError("rolling friction coefficients must be 0")
    theta = math.radians(float(dom["incline_deg"]))
    g = float(dom.get("gravity_magnitude_m_s2", 9.81))
    dt = float(run["dt_s"])
    steps = int(round(float(run["duration_s"]) / dt))
    dump_every = int(round(float(case["output"]["snapshot_interval_s"]) / dt))
    ins_every = int(round(1e-3 / dt))
    lo, hi = dom["lo_m"], dom["hi_m"]
    x_out = float(out[0]["origin_m"][0])
    d = float(ins["diameter_m"])
    rho = float(part["density_kg_m3"])
    v = ins.get("velocity_m_s", [0.0, 0.0, 0.0])
    s1, s2, s3 = PRIMES[(seed - 1) % len(PRIMES)]
    ilo, ihi = ins["lo_m"], ins["hi_m"]
    return f"""# {run['name']} in LIGGGHTS 3.8, written by scripts/liggghts_sensitivity.py (seed {seed})
atom_style granular
atom_modify map array
boundary f p f
newton off
communicate single vel yes
units si
region domain block {lo[0]:.10g} {x_out:.10g} {lo[1]:.10g} {hi[1]:.10g} {lo[2]:.10g} {hi[2]:.10g} units box
create_box 2 domain
neighbor {float(con.get('skin_m', 0.5 * d)):.10g} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {float(part['E_Pa']) * Es:.10g} {float(wall['E_Pa']) * Es:.10g}
fix m2 all property/global poissonsRatio peratomtype {float(part['nu']):.10g} {float(wall['nu']):.10g}
fix m3 all property/global coefficientRestitution peratomtypepair 2 {pp['e']:.10g} {pw['e']:.10g} {pw['e']:.10g} {pw['e']:.10g}
fix m4 all property/global coefficientFriction peratomtypepair 2 {pp['mu_s']:.10g} {pw['mu_s']:.10g} {pw['mu_s']:.10g} {pw['mu_s']:.10g}
pair_style gran model hertz tangential history
pair_coeff * *
timestep {dt:.10g}
fix grav all gravity {g:.10g} vector {math.sin(theta):.12g} 0 {-math.cos(theta):.12g}
fix floor all wall/gran model hertz tangential history primitive type 2 zplane 0.0
fix back all wall/gran model hertz tangential history primitive type 2 xplane 0.0
fix pts all particletemplate/sphere {s1} atom_type 1 density constant {rho:.10g} radius constant {0.5 * d:.10g}
fix pdd all particledistribution/discrete {s2} 1 pts 1.0
region inlet block {ilo[0]:.10g} {ihi[0]:.10g} {ilo[1]:.10g} {ihi[1]:.10g} {ilo[2]:.10g} {ihi[2]:.10g} units box
fix ins all insert/rate/region seed {s3} distributiontemplate pdd nparticles INF massrate {float(ins['mass_rate_kg_s']):.10g} insert_every {ins_every} overlapcheck yes maxattempt 200 vel constant {v[0]:.10g} {v[1]:.10g} {v[2]:.10g} region inlet ntry_mc 10000
fix integr all nve/sphere
compute ke all ke
thermo_style custom step atoms c_ke
thermo_modify lost ignore norm no
thermo {dump_every}
dump snap all custom {dump_every} dump/snap_*.txt id radius mass x y z vx vy vz
run {steps}
"""


def read_dump(path):
    """(timestep, {column: array}) from one LAMMPS text dump file."""
    with open(path) as f:
        lines = f.read().splitlines()
    step = int(lines[lines.index("ITEM: TIMESTEP") + 1])
    k = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[k].split()[2:]
    data = np.loadtxt(lines[k + 1:], ndmin=2) if len(lines) > k + 1 else np.zeros((0, len(cols)))
    return step, {c: data[:, j] for j, c in enumerate(cols)}


def roi_series(run_dir, dt, x0, x1):
    """[(t s, mean speed m/s of the particles with x0 <= x <= x1 (m), nan if none, particles in it)]
    over RUN/dump/snap_*.txt in time order."""
    out = []
    for p in glob.glob(os.path.join(run_dir, "dump", "snap_*.txt")):
        step, c = read_dump(p)
        sel = (c["x"] >= x0) & (c["x"] <= x1) if len(c["x"]) else np.zeros(0, bool)
        sp = np.sqrt(c["vx"] ** 2 + c["vy"] ** 2 + c["vz"] ** 2) if len(c["x"]) else np.zeros(0)
        out.append((step * dt, float(sp[sel].mean()) if sel.any() else float("nan"), int(sel.sum())))
    return sorted(out)


def inserted_mass(log_text):
    """[(step, cumulative mass inserted, kg)] from a LIGGGHTS log's insertion lines ("inserted N
    particle templates (mass m) at step S" then "a total of K particle templates (mass M) inserted
    so far"). LIGGGHTS inserts fewer than a rate asks when the region is crowded, and warns; it
    does not carry the shortfall, so the delivered feed is this, not the case's mass_rate_kg_s."""
    return [(int(m.group(1)), float(m.group(2))) for m in re.finditer(
        r"at step (\d+)\s*\n\s*- a total of \d+ particle templates \(mass ([0-9.eE+-]+)\) inserted so far", log_text)]


def analyse(run_dir, x0, x1, t0):
    """Table 2.3's observable of a LIGGGHTS run directory written by main(): {"V_m_s", "n_in_roi",
    "snapshots", "series", "case", "seed", "loop_time_s"}; V over the snapshots at t >= t0 (s)."""
    meta = json.load(open(os.path.join(run_dir, "liggghts_run.json")))
    ser = roi_series(run_dir, meta["dt_s"], x0, x1)
    win = [(t, v, n) for t, v, n in ser if t >= t0 - 1e-9 and np.isfinite(v)]
    if not win:
        return None
    feed = None
    logf = os.path.join(run_dir, "log.liggghts")
    if os.path.exists(logf):
        ins = inserted_mass(open(logf).read())
        # LIGGGHTS inserts one step after the dump's step (at step 72001 for the 72000 dump): two steps of slack.
        slack = 2 * meta["dt_s"]
        tw = [(st * meta["dt_s"], m) for st, m in ins if win[0][0] - slack <= st * meta["dt_s"] <= win[-1][0] + slack]
        if len(tw) >= 2:
            feed = (tw[-1][1] - tw[0][1]) / (tw[-1][0] - tw[0][0]) * meta.get("width_scale", 1.0)
    return {"case": meta["case"], "seed": meta["seed"], "loop_time_s": meta.get("loop_time_s"),
            "V_m_s": float(np.mean([v for _, v, _ in win])), "n_in_roi": float(np.mean([n for _, _, n in win])),
            "snapshots": [t for t, _, _ in win], "series": [[t, v] for t, v, _ in ser], "feed_kg_s": feed,
            "requested_feed_kg_s": meta.get("mass_rate_kg_s", 0.0) * meta.get("width_scale", 1.0) or None}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("case", nargs="?")
    ap.add_argument("--out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--liggghts", default="liggghts")
    ap.add_argument("--write-only", action="store_true", help="write the input, do not run it")
    ap.add_argument("--analyse", nargs="+", metavar="DIR")
    ap.add_argument("--roi-mm", nargs=2, type=float, default=[35.0, 65.0])
    ap.add_argument("--from-s", type=float, default=0.09)
    ap.add_argument("--json")
    ap.add_argument("--more", nargs="+", default=[], metavar="NAME=JSON",
                    help="with --analyse --json: embed other --analyse records (another window) under 'more' by name")
    a = ap.parse_args()
    if a.analyse:
        rows = []
        for d in a.analyse:
            r = analyse(d, a.roi_mm[0] * 1e-3, a.roi_mm[1] * 1e-3, a.from_s)
            if r is None:
                sys.exit(f"liggghts_sensitivity.py: {d}: no snapshot at t >= {a.from_s} s with particles in the ROI")
            r["run"] = d
            rows.append(r)
            print(f"{d}: {r['case']} seed {r['seed']}: V {r['V_m_s']:.4f} m/s over {len(r['snapshots'])} snapshots, "
                  f"{r['n_in_roi']:.0f} particles in the ROI, feed {r['feed_kg_s']} kg/s for 80 mm "
                  f"(asked {r['requested_feed_kg_s']}), loop {r['loop_time_s']} s")
        if a.json:
            rec = {"roi_mm": a.roi_mm, "from_s": a.from_s, "rows": rows}
            for m in a.more:
                name, _, path = m.partition("=")
                if not name or not path:
                    sys.exit(f"liggghts_sensitivity.py: --more {m!r}: give NAME=JSON")
                rec.setdefault("more", {})[name] = json.load(open(path))
            json.dump(rec, open(a.json, "w"), indent=1)
        return
    if not a.case or not a.out:
        sys.exit("liggghts_sensitivity.py: give CASE.toml and --out DIR (or --analyse DIR ...)")
    with open(a.case, "rb") as f:
        case = tomllib.load(f)
    try:
        text = liggghts_input(case, a.seed)
    except (ValueError, KeyError) as e:
        sys.exit(f"liggghts_sensitivity.py: {a.case}: {e}")
    os.makedirs(os.path.join(a.out, "dump"), exist_ok=True)
    with open(os.path.join(a.out, "in.sensitivity"), "w") as f:
        f.write(text)
    width = float(case["domain"]["hi_m"][1]) - float(case["domain"]["lo_m"][1])
    meta = {"case": case["run"]["name"], "case_file": a.case, "seed": a.seed, "dt_s": float(case["run"]["dt_s"]),
            "mass_rate_kg_s": float(case["insert"][0]["mass_rate_kg_s"]),
            "width_scale": 0.080 / width}  # feeds are reported for the thesis's 80 mm width
    if not a.write_only:
        r = subprocess.run([a.liggghts, "-in", "in.sensitivity", "-log", "log.liggghts", "-nocite"], cwd=a.out,
                           capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"liggghts failed (exit {r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
        m = re.search(r"Loop time of ([0-9.eE+-]+) on", r.stdout)
        meta["loop_time_s"] = float(m.group(1)) if m else None
        meta["insertion_warnings"] = len(re.findall(r"WARNING:.*[Ii]nsert", r.stdout))
    json.dump(meta, open(os.path.join(a.out, "liggghts_run.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
