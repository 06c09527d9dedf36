"""Outlet quantities of a heated-plane run directory, shared by run_quick.py and refine_paired.py."""
import csv, os
import numpy as np


def outlet_window(run_dir, t0, t1):
    """Outlet mixing-cup temperature (K) and mass rate (kg/s) of the particles leaving in [t0, t1) s,
    from the run's mass_out.csv."""
    rows = list(csv.DictReader(open(os.path.join(run_dir, "mass_out.csv"))))
    t = np.array([float(r["t_s"]) for r in rows]); m = np.array([float(r["mass_kg"]) for r in rows])
    T = np.array([float(r["temperature_K"]) for r in rows])
    s = (t >= t0) & (t < t1)
    return float((m[s] * T[s]).sum() / m[s].sum()), float(m[s].sum() / (t1 - t0))
