#!/usr/bin/env python3
"""The shipped cases are sound and are what their generators write.

usage: check_cases.py GRANSOL CASES_DIR WORK_DIR

1. Every run case under CASES_DIR (a TOML file with a [run] table; the diagnosis specs and effect
   overlays under cases/diagnosis are not run cases) passes `gransol info`: it parses, every key
   is known, and its cost estimate prints ("steps:" and "cost:"). A typo in a case that nobody
   runs in the suite would otherwise only show on a user's machine.
2. Each generator, cases/<study>/make_cases.py, run on a copy of the whole cases tree (the
   heated-plane generator reads the Chapter 3 cases), writes exactly the files that are shipped,
   byte for byte. "Regenerate rather than edit" (the cases' headers) holds only if the shipped
   files are the generator's output: an edit by hand, or a generator change whose output was not
   committed, fails here.

3. The number-rate inlet cases (cases/sensitivity/check_inlet_{raten,dropn}_*, session 35) are fed
   a fixed particle-number rate: mass_rate_kg_s / m_p is the same for every size in a set, and it
   is the control's half feed (0.60 kg/s over 80 mm, scaled to the strip) at 500 um.

4. The full Table 2.3 cases' particles_estimate (what `gransol info` costs them by) is the mass
   balance mdot x RESIDENCE_S / m_p, and RESIDENCE_S is the integral of dx / V over the 410 mm plane
   recomputed from the record it cites (docs/report/sensitivity_check_L320.json).

Prints "all case checks passed" at the end; any failure is listed and the exit status is 1.
"""
import filecmp
import math
import os
import re
import shutil
import subprocess
import sys


def run_cases(cases_dir):
    out = []
    for root, _, files in os.walk(cases_dir):
        for f in files:
            if not f.endswith(".toml"):
                continue
            path = os.path.join(root, f)
            with open(path) as fh:
                if re.search(r"^\[run\]\s*$", fh.read(), re.M):
                    out.append(path)
    return sorted(out)


def number_rate_failures(sens_dir):
    """Check 3: per number-rate set, each case's particles per second (mass_rate_kg_s over one
    sphere's mass), against the control's half feed."""
    import tomllib
    out = []
    for inlet in ("raten", "dropn"):
        rates = {}
        for v in ("control", "d_plus20", "d_minus20"):
            path = os.path.join(sens_dir, f"check_inlet_{inlet}_{v}.toml")
            if not os.path.exists(path):
                out.append(f"{path} is missing")
                continue
            with open(path, "rb") as fh:
                c = tomllib.load(fh)
            ins, rho = c["insert"][0], c["materials"]["define"]["sens_particle"]["density_kg_m3"]
            m_p = rho * math.pi / 6.0 * ins["diameter_m"] ** 3
            width = c["domain"]["hi_m"][1] - c["domain"]["lo_m"][1]
            rates[v] = (ins["mass_rate_kg_s"] / m_p, ins["mass_rate_kg_s"] * 0.080 / width)
        if "control" in rates and not math.isclose(rates["control"][1], 0.60, rel_tol=1e-9):
            out.append(f"{inlet}: the control is fed {rates['control'][1]:.4g} kg/s over 80 mm, not 0.60")
        for v, (n, _) in rates.items():
            if "control" in rates and not math.isclose(n, rates["control"][0], rel_tol=1e-5):
                out.append(f"{inlet}_{v}: {n:.6g} particles/s against the control's {rates['control'][0]:.6g}")
    print(f"number-rate inlets: {len(out)} failures")
    return out


def full_estimate_failures(sens_dir, record):
    """Check 4: RESIDENCE_S against the 310 mm plane's record, each full case's count against the
    mass balance of its own feed, density and diameter."""
    import json
    import tomllib
    out = []
    rec = json.load(open(record))
    e, V = rec["edges_m"], rec["V_control_m_s"]
    tau = sum((b - a) / v for a, b, v in zip(e[:-1], e[1:], V)) + (0.410 - e[-1]) / V[-1]
    src = open(os.path.join(sens_dir, "make_cases.py")).read()
    given = float(re.search(r"^RESIDENCE_S = ([0-9.]+)", src, re.M).group(1))
    if abs(given - tau) > 5e-5:
        out.append(f"make_cases.py RESIDENCE_S = {given} s, but {record} gives {tau:.5f} s")
    fulls = sorted(f for f in os.listdir(sens_dir) if f.startswith("full_") and f.endswith(".toml"))
    if len(fulls) != 11:
        out.append(f"{len(fulls)} full Table 2.3 cases, not 11")
    for f in fulls:
        with open(os.path.join(sens_dir, f), "rb") as fh:
            c = tomllib.load(fh)
        ins = c["insert"][0]
        rho = c["materials"]["define"]["sens_particle"]["density_kg_m3"]
        width = c["domain"]["hi_m"][1] - c["domain"]["lo_m"][1]
        n = 1.20 * width / 0.080 * tau / (rho * math.pi / 6.0 * ins["diameter_m"] ** 3)
        got = c["run"].get("particles_estimate")
        if got is None or abs(got / n - 1) > 1e-3:
            out.append(f"{f}: particles_estimate {got}, the mass balance gives {n:.0f}")
    return out


def main():
    gransol, cases_dir, work = sys.argv[1:4]
    failures = []

    cases = run_cases(cases_dir)
    if len(cases) < 60:  # 73 run cases when this check was written (session 28)
        failures.append(f"only {len(cases)} run cases found under {cases_dir}")
    for path in cases:
        r = subprocess.run([gransol, "info", path], capture_output=True, text=True)
        if r.returncode != 0 or "steps:" not in r.stdout or "cost:" not in r.stdout:
            failures.append(f"gransol info {path}: exit {r.returncode}: {(r.stderr or r.stdout).strip()[:300]}")
    print(f"gransol info: {len(cases)} run cases checked")

    shutil.rmtree(work, ignore_errors=True)
    copy = os.path.join(work, "cases")
    shutil.copytree(cases_dir, copy)
    generators = sorted(d for d in os.listdir(cases_dir) if os.path.isfile(os.path.join(cases_dir, d, "make_cases.py")))
    if len(generators) < 4:  # sensitivity, hopper, incline_hightemp, heated_plane
        failures.append(f"only {len(generators)} generators found: {generators}")
    # The heated-plane generator reads the Chapter 3 cases: run it after incline_hightemp.
    order = sorted(generators, key=lambda d: d == "heated_plane")
    for study in order:
        d = os.path.join(copy, study)
        before = {f for f in os.listdir(d) if f.endswith(".toml")}
        for f in before:  # the generator must write them afresh, not leave the shipped ones
            os.remove(os.path.join(d, f))
        r = subprocess.run([sys.executable, "make_cases.py"], cwd=d, capture_output=True, text=True)
        if r.returncode != 0:
            failures.append(f"{study}/make_cases.py: exit {r.returncode}: {r.stderr.strip()[:300]}")
            continue
        after = {f for f in os.listdir(d) if f.endswith(".toml")}
        for f in sorted(before - after):
            failures.append(f"{study}/{f} is shipped but its generator does not write it")
        for f in sorted(after - before):
            failures.append(f"{study}/make_cases.py writes {f}, which is not shipped")
        differ = [f for f in sorted(before & after)
                  if not filecmp.cmp(os.path.join(d, f), os.path.join(cases_dir, study, f), shallow=False)]
        for f in differ:
            failures.append(f"{study}/{f} differs from what make_cases.py writes (regenerate it, or fix the generator)")
        print(f"{study}/make_cases.py: {len(after)} files written, {len(differ)} differ")

    failures += number_rate_failures(os.path.join(cases_dir, "sensitivity"))
    failures += full_estimate_failures(os.path.join(cases_dir, "sensitivity"),
                                       os.path.join(cases_dir, "..", "docs", "report", "sensitivity_check_L320.json"))

    for f in failures:
        print("FAIL:", f)
    if failures:
        sys.exit(1)
    print("all case checks passed")


if __name__ == "__main__":
    main()
