#!/usr/bin/python3
"""Times LIGGGHTS 3.8 on the same settled bed that `gransol bench` times, on this machine.

Issue 2 sets gransol's speed target against LIGGGHTS-PUBLIC 3.8 (serial, -O2: 6.1e6 particle-steps/s
"on this machine's kind"). The kind's hosts differ: gransol ran 2.0-3.1x slower on session 27's
AMD host than on session 26's Intel one, LIGGGHTS 1.9-2.6x slower than the issue's figure
(docs/performance.md, session 27), so a ratio is only fair when both programs run on one host.
Debian 12 packages LIGGGHTS 3.8.0 (`apt-get install liggghts`, a benchmarking tool only: gransol
neither links nor calls it). This script:

1. reads the settled bed `gransol bench` caches (build/bench_cache/checkpoints/final.h5: positions,
   velocities, spins, radii, masses after the 0.15 s pour and settle);
2. writes it as a LAMMPS data file (atom_style granular: id type diameter density x y z) and a
   LIGGGHTS input with the standard case's physics: Hertz + tangential history + CDT rolling
   friction (pair gran, the thesis's LIGGGHTS model, section 3.3.1), the particle-particle and
   particle-floor properties that `gransol materials eval` gives at 23 C (Tables 3.4-3.5) with the
   case's E_scale, dt and skin, gravity tilted by the case's incline about y, periodic in x and y;
3. runs `--warmup` steps (LIGGGHTS starts without the shear history gransol carries), then times
   `--steps` steps and reads LIGGGHTS's own "Loop time".

Prints JSON: particles, steps, loop_time_s, particle_steps_per_s, neighbour list builds, and the
host. Usage (after `gransol bench` has made the cache):

    scripts/liggghts_bench.py --gransol build/gransol --cache build/bench_cache --out /tmp/lig [--steps 10000]
"""
import argparse
import json
import math
import os
import platform
import re
import subprocess
import sys
import tomllib

import h5py
import numpy as np


def materials_eval(gransol, pair, T):
    out = subprocess.run([gransol, "materials", "eval", "--pair", pair, "--T", str(T), "--json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["values"][0]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--gransol", default="build/gransol")
    ap.add_argument("--cache", default="build/bench_cache", help="the bench's cache directory (gransol bench makes it)")
    ap.add_argument("--out", required=True, help="directory for the data file, input and log")
    ap.add_argument("--liggghts", default="/usr/bin/liggghts")
    ap.add_argument("--steps", type=int, default=10000, help="timed steps (the bench's 10,000)")
    ap.add_argument("--warmup", type=int, default=1000, help="untimed steps first, to build the shear history")
    ap.add_argument("--repeat", type=int, default=1, help="timed runs, one after the other; the median is reported")
    a = ap.parse_args()

    ck = h5py.File(os.path.join(a.cache, "checkpoints", "final.h5"), "r")
    case = tomllib.loads(ck.attrs["case_text"].decode())
    keep = ck["removed"][()] == 0
    pos, vel, omg = ck["position"][()][keep], ck["velocity"][()][keep], ck["angular_velocity"][()][keep]
    rad, mass = ck["radius"][()][keep], ck["mass"][()][keep]
    density = mass / (4.0 / 3.0 * math.pi * rad ** 3)
    n = len(rad)

    T = case["materials"]["temperature_K"]
    Es = case["materials"].get("E_scale", 1.0)
    pp = materials_eval(a.gransol, "carbobead_cp:carbobead_cp", T)
    pw = materials_eval(a.gransol, "carbobead_cp:alumina_board", T)
    lo, hi = case["domain"]["lo_m"], case["domain"]["hi_m"]
    theta = math.radians(case["domain"]["incline_deg"])
    g = case["domain"].get("gravity_magnitude_m_s2", 9.81)
    dt, skin = case["run"]["dt_s"], case["contact"]["skin_m"]
    if case["contact"].get("rolling", "cdt") != "cdt":
        sys.exit("liggghts_bench.py: the standard case uses CDT rolling friction; this case does not")

    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "bed.data"), "w") as f:
        f.write(f"LIGGGHTS data: gransol bench's settled bed ({a.cache}), SI units\n\n")
        f.write(f"{n} atoms\n2 atom types\n\n")
        for d, ax in enumerate("xyz"):
            f.write(f"{lo[d]:.10g} {hi[d]:.10g} {ax}lo {ax}hi\n")
        f.write("\nAtoms\n\n")
        for i in range(n):  # atom_style granular: id type diameter density x y z
            f.write(f"{i + 1} 1 {2 * rad[i]:.17g} {density[i]:.17g} {pos[i, 0]:.17g} {pos[i, 1]:.17g} {pos[i, 2]:.17g}\n")
        f.write("\nVelocities\n\n")
        for i in range(n):  # id vx vy vz wx wy wz
            f.write(f"{i + 1} {vel[i, 0]:.17g} {vel[i, 1]:.17g} {vel[i, 2]:.17g} {omg[i, 0]:.17g} {omg[i, 1]:.17g} {omg[i, 2]:.17g}\n")

    # Type 1: Carbobead CP; type 2: the alumina floor (no atoms). Pair values from the table lookups.
    E1, E2 = pp["E_a_Pa"] * Es, pw["E_b_Pa"] * Es
    inp = f"""# gransol's standard bench case in LIGGGHTS 3.8 (written by scripts/liggghts_bench.py)
atom_style granular
atom_modify map array
boundary p p f
newton off
communicate single vel yes
units si
read_data bed.data
neighbor {skin:.10g} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {E1:.10g} {E2:.10g}
fix m2 all property/global poissonsRatio peratomtype {pp['nu_a']:.10g} {pw['nu_b']:.10g}
fix m3 all property/global coefficientRestitution peratomtypepair 2 {pp['e']:.10g} {pw['e']:.10g} {pw['e']:.10g} {pw['e']:.10g}
fix m4 all property/global coefficientFriction peratomtypepair 2 {pp['mu_s']:.10g} {pw['mu_s']:.10g} {pw['mu_s']:.10g} {pw['mu_s']:.10g}
fix m5 all property/global coefficientRollingFriction peratomtypepair 2 {pp['mu_r']:.10g} {pw['mu_r']:.10g} {pw['mu_r']:.10g} {pw['mu_r']:.10g}
pair_style gran model hertz tangential history rolling_friction cdt
pair_coeff * *
timestep {dt:.10g}
fix grav all gravity {g:.10g} vector {math.sin(theta):.12g} 0 {-math.cos(theta):.12g}
fix floor all wall/gran model hertz tangential history rolling_friction cdt primitive type 2 zplane 0.0
fix integr all nve/sphere
thermo_style custom step atoms ke
thermo {max(a.steps, 1000)}
run {a.warmup}
"""
    inp += f"run {a.steps}\n" * a.repeat
    with open(os.path.join(a.out, "in.bench"), "w") as f:
        f.write(inp)
    r = subprocess.run([a.liggghts, "-in", "in.bench", "-log", "log.liggghts", "-nocite"], cwd=a.out,
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"liggghts failed (exit {r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    loops = [(float(m.group(1)), int(m.group(2)), int(m.group(3)))
             for m in re.finditer(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", r.stdout)]
    builds = [int(x) for x in re.findall(r"Neighbor list builds = (\d+)", r.stdout)]
    neighs = [float(x) for x in re.findall(r"Ave neighs/atom = ([0-9.eE+-]+)", r.stdout)]
    timed = loops[1:]
    rates = [s * na / t for t, s, na in timed]
    med = float(np.median(rates))
    out = {
        "program": "LIGGGHTS-PUBLIC 3.8.0 (Debian package liggghts)",
        "host_cpu": platform.processor() or open("/proc/cpuinfo").read().split("model name")[1].split("\n")[0].strip(": \t"),
        "particles": timed[0][2], "steps": timed[0][1],
        "loop_time_s": [t for t, _, _ in timed],
        "rounds_particle_steps_per_s": rates,
        "particle_steps_per_s": med,
        "ns_per_particle_step": 1e9 / med,
        "neighbor_list_builds": builds[1:],
        "ave_neighs_per_atom": neighs[1:],
        "atoms_lost": n - timed[-1][2],
    }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
