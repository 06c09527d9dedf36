#!/usr/bin/python3
"""How full the periodic insertion regions still are when they are topped up.

A periodic region (`[[insert]]` with `period_s`) is filled at each event to its volume fraction
phi, counting the particles already in it (dem/insertion.hpp pack_region). So the mass one event
adds is the region's capacity, phi V rho summed over the regions topped up together, less the
mass still inside from before. Its refill fraction (mass per event / capacity) says what sets
the inflow:
  - near 1: the regions empty between events, and the inflow is capacity / period (set by the
    insertion period);
  - well below 1: the flow has not carried the last fill away, and the inflow is what the bed
    below the inlet takes (set by the flow, not by the period).
This is the test of the reason given in docs/cases/incline_hightemp.md (session 21) for the
period acting less at 800 C than at 23 C.

Reads each run directory's case.toml and timeseries.csv (`mass_in_kg`, cumulative). The events
are the rises of `mass_in_kg` after t = 0 (the first row holds every region's first fill); the
timeseries interval must be shorter than the period, so that no two events share a row.
Densities: the case's `[materials.define.<name>]` if it defines the material, else the
library (materials/data/library.toml). Masses in kg, times in s; the printed table in mg and g/s.

    insertion_fill.py RUN_DIR [RUN_DIR ...] [--from T] [--to T] [--json FILE]

--from defaults to each run's half time (the window of a run's second half), --to to its end.
"""
import argparse
import csv
import json
import math
import os
import sys
import tomllib

LIBRARY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "materials", "data", "library.toml")


class InputError(Exception):
    pass


def material_density(case, name, library_path=LIBRARY):
    """Density of material `name` in kg/m^3: the case's own definition, else the library's."""
    define = case.get("materials", {}).get("define", {})
    if name in define and "density_kg_m3" in define[name]:
        return float(define[name]["density_kg_m3"])
    with open(library_path, "rb") as fh:
        lib = tomllib.load(fh)
    m = lib.get("materials", {}).get(name)
    if m is None or "density_kg_m3" not in m:
        raise InputError(f"material '{name}': no density_kg_m3 in the case or in {library_path}")
    return float(m["density_kg_m3"])


def periodic_regions(case, case_path, library_path=LIBRARY):
    """The periodic insertion regions: (index, period_s, t_start_s, capacity_kg)."""
    out = []
    for i, r in enumerate(case.get("insert", [])):
        if not r.get("period_s"):
            continue
        vol = math.prod(h - l for l, h in zip(r["lo_m"], r["hi_m"]))
        if vol <= 0:
            raise InputError(f"{case_path}: insert[{i}] has no volume")
        cap = float(r.get("phi", 0.5)) * vol * material_density(case, r["material"], library_path)
        out.append((i, float(r["period_s"]), float(r.get("t_start_s", 0.0)), cap))
    if not out:
        raise InputError(f"{case_path}: no [[insert]] region with period_s")
    periods = {round(p, 12) for _, p, _, _ in out}
    starts = {round(s, 12) for _, _, s, _ in out}
    if len(periods) > 1 or len(starts) > 1:
        raise InputError(f"{case_path}: the periodic regions do not share one period and start "
                         f"(periods {sorted(periods)}, starts {sorted(starts)}); their events cannot be told apart in mass_in_kg")
    return out


def events(times, mass_in):
    """(t, mass) of each rise of the cumulative inserted mass after the first row."""
    return [(times[k], mass_in[k] - mass_in[k - 1]) for k in range(1, len(times)) if mass_in[k] > mass_in[k - 1]]


def read_columns(path, names, increasing=None):
    """The named columns of a run's timeseries.csv as lists of floats (one per row), in `names`'
    order. A non-number is refused naming file and line; with `increasing` (a column name), so is
    a row whose value there does not exceed the previous row's. Shared with window_rates.py."""
    cols = [[] for _ in names]
    with open(path, newline="") as fh:
        rd = csv.DictReader(fh)
        if rd.fieldnames is None or any(k not in rd.fieldnames for k in names):
            raise InputError(f"{path}: needs columns {', '.join(names)}")
        for line, row in enumerate(rd, start=2):
            try:
                vals = [float(row[k]) for k in names]
            except (TypeError, ValueError):
                raise InputError(f"{path}:{line}: {' or '.join(names)} is not a number")
            if increasing is not None and cols[0]:
                c = names.index(increasing)
                if vals[c] <= cols[c][-1]:
                    raise InputError(f"{path}:{line}: {increasing} {vals[c]} does not increase (previous row {cols[c][-1]})")
            for col, v in zip(cols, vals):
                col.append(v)
    if len(cols[0]) < 2:
        raise InputError(f"{path}: fewer than two rows")
    return cols


def read_timeseries(path):
    """times (s) and cumulative inserted mass (kg)"""
    return read_columns(path, ("t_s", "mass_in_kg"))


def analyse(run_dir, t_from=None, t_to=None, library_path=LIBRARY):
    case_path = os.path.join(run_dir, "case.toml")
    with open(case_path, "rb") as fh:
        case = tomllib.load(fh)
    regions = periodic_regions(case, case_path, library_path)
    period = regions[0][1]
    capacity = sum(c for *_, c in regions)
    ts_path = os.path.join(run_dir, "timeseries.csv")
    times, mass_in = read_timeseries(ts_path)
    interval = (times[-1] - times[0]) / (len(times) - 1)
    if interval >= period:
        raise InputError(f"{ts_path}: the timeseries interval ({interval:.4g} s) is not shorter than the insertion "
                         f"period ({period:.4g} s), so events would share rows; rerun with a shorter output.timeseries_interval_s")
    t_end = times[-1]
    lo = t_end / 2 if t_from is None else t_from
    hi = t_end if t_to is None else t_to
    ev = [(t, m) for t, m in events(times, mass_in) if lo <= t <= hi]
    if len(ev) < 2:
        raise InputError(f"{run_dir}: fewer than two insertion events in [{lo}, {hi}] s")
    ms = [m for _, m in ev]
    mean = sum(ms) / len(ms)
    sd = math.sqrt(sum((m - mean) ** 2 for m in ms) / (len(ms) - 1))
    scale = float(case.get("output", {}).get("mass_flow_scale", 1.0))
    inflow = mean / period  # each event serves one period
    return {
        "run": run_dir,
        "case": case.get("run", {}).get("name"),
        "temperature_K": case.get("materials", {}).get("temperature_K"),
        "period_s": period,
        "regions": [i for i, *_ in regions],
        "capacity_kg": capacity,
        "window_s": [lo, hi],
        "events": len(ms),
        "mass_per_event_kg": mean,
        "mass_per_event_sd_kg": sd,
        "mass_per_event_min_kg": min(ms),
        "mass_per_event_max_kg": max(ms),
        "refill_fraction": mean / capacity,
        "inflow_kg_s": inflow,
        "mass_flow_scale": scale,
        "inflow_scaled_kg_s": inflow * scale,
        "inflow_if_emptied_scaled_kg_s": capacity / period * scale,
    }


def table(rows):
    head = ("| run | T, C | period, s | window, s | events | capacity, mg | mass per event, mg (mean +- sd; min-max) "
            "| refill fraction | inflow, g/s (scaled) | capacity / period, g/s (scaled) |")
    lines = [head, "| " + " | ".join(["---"] * 10) + " |"]
    for r in rows:
        T = f"{r['temperature_K'] - 273.15:.0f}" if r["temperature_K"] is not None else "-"
        lines.append(
            f"| {os.path.basename(os.path.normpath(r['run']))} | {T} | {r['period_s']:g} | {r['window_s'][0]:.2f}-{r['window_s'][1]:.2f} "
            f"| {r['events']} | {r['capacity_kg'] * 1e6:.2f} | {r['mass_per_event_kg'] * 1e6:.2f} +- {r['mass_per_event_sd_kg'] * 1e6:.2f}; "
            f"{r['mass_per_event_min_kg'] * 1e6:.2f}-{r['mass_per_event_max_kg'] * 1e6:.2f} | {r['refill_fraction']:.3f} "
            f"| {r['inflow_scaled_kg_s'] * 1e3:.2f} | {r['inflow_if_emptied_scaled_kg_s'] * 1e3:.2f} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--from", dest="t_from", type=float, help="window start, s (default: each run's half time)")
    ap.add_argument("--to", dest="t_to", type=float, help="window end, s (default: each run's end)")
    ap.add_argument("--json", help="write the rows to this file")
    a = ap.parse_args(argv)
    try:
        rows = [analyse(d, a.t_from, a.t_to) for d in a.runs]
    except (InputError, OSError, KeyError, tomllib.TOMLDecodeError) as e:
        print(f"insertion_fill.py: error: {e}", file=sys.stderr)
        return 2
    print(table(rows))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
