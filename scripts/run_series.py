"""Shared readers of gransol run directories for the report scripts (report_thesis.py,
check_sensitivity_stiffness.py). SI units: positions m, velocities m/s, times s."""
import glob, os, re
import numpy as np
import h5py


def roi_series(d, x0, x1):
    """(t, mean speed of the particles with centres in x0 <= x <= x1) for every snapshot of run d"""
    out = []
    for f in sorted(glob.glob(os.path.join(d, "snapshots", "snap_*.h5"))):
        with h5py.File(f, "r") as h:
            x = h["position"][:, 0]
            v = np.linalg.norm(h["velocity"][()], axis=1)
            sel = (x >= x0) & (x <= x1)
            out.append((float(h.attrs["time_s"]), float(v[sel].mean()) if sel.any() else np.nan))
    return out


def mean_sd(v):
    """[mean, sample sd (None for one value), n] of the finite values of v, or None if there are none"""
    v = np.asarray([x for x in v if x is not None and np.isfinite(x)], dtype=float)
    if not len(v):
        return None
    return [float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else None, int(len(v))]


def stiffness_check_lines(check):
    """Markdown lines for the Table 2.3 stiffness check (scripts/check_sensitivity_stiffness.py's
    JSON: per run V at E/k and at the quick E/1000, and the changes against the control)."""
    f = lambda x, fmt: (fmt.format(x) if x is not None else "-")
    lines = ["**The quick form against stiffer runs** (E / 100 and E / 10 instead of E / 1000, dt at the same fraction of the "
             "Rayleigh time, same seed; scripts/check_sensitivity_stiffness.py):", "",
             "| E | variant, seed | V, m/s | V at E/1000 (quick), m/s | difference | change vs control | change vs control at E/1000 |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for e in sorted(check.values(), key=lambda e: (-e["E_divided_by"], e["variant"] != "control", e["variant"])):
        lines.append(f"| E/{e['E_divided_by']} | {e['variant']}, {e['seed']} | {e['V_m_s']:.4f} | {f(e['V_quick_E1000_m_s'], '{:.4f}')} | "
                     f"{f(e['diff_pct'], '{:+.2f}%')} | {f(e.get('change_vs_control_pct'), '{:+.2f}%')} | "
                     f"{f(e.get('change_vs_control_quick_pct'), '{:+.2f}%')} |")
    return lines


def case_temperature_C(case):
    """The temperature in C that a Chapter 3 case's name ends with (incline_hightemp_quick_800C -> 800), else None"""
    m = re.search(r"_(\d+)C$", case)
    return int(m.group(1)) if m else None


def long_run_lines(long_runs):
    """Markdown lines for the Chapter 3 runs taken past 2.5 s (scripts/long_run_table.py's JSON)."""
    lines = ["**Runs taken past 2.5 s** (seed 1, outlet removal batched within 100 steps; scripts/long_run_table.py, "
             "docs/cases/incline_hightemp.md \"Session 10\" and \"Session 11\"):", "",
             "| case | run ends, s | mass flow, g/s (0.04 s bins: from t_s, else the second half) | inflow, g/s | t_s, 0.04 s bins | t_s, 0.2 s bins |",
             "| --- | --- | --- | --- | --- | --- |"]
    for e in sorted(long_runs.values(), key=lambda e: case_temperature_C(e["case"]) or 0):
        a, b = e["mass_flow"]["bin 0.04 s"], e["mass_flow"]["bin 0.2 s"]
        ts = lambda m: f"{m['t_steady_s']:.2f}" if m.get("t_steady_s") is not None else "not steady"
        lines.append(f"| {e['case']} | {e['t_end_s']:.2f} | {a['mass_flow_g_per_s']:.2f} | {a['mass_inflow_g_per_s']:.2f} | {ts(a)} | {ts(b)} |")
    return lines


def steady_change_lines(long_runs, thesis_beta1):
    """Markdown lines for Table 3.9's change against 23 C from the runs taken to steady state
    (scripts/long_run_table.py's JSON; one seed per temperature). The rate of each run is
    `gransol mass-flow` with 0.2 s bins: from t_s where the steady test finds one, else over the
    run's second half. thesis_beta1: {T in C: the thesis's half-width beta_1, g/s} (Table 3.9)."""
    rate = lambda e: e["mass_flow"]["bin 0.2 s"]
    by_T = {case_temperature_C(e["case"]): e for e in long_runs.values() if case_temperature_C(e["case"]) is not None}
    if 23 not in by_T:
        return []
    r23 = rate(by_T[23])["mass_flow_g_per_s"]
    lines = ["**Table 3.9 from the runs taken to steady state** (one seed each, one contact loop; rate from `gransol mass-flow "
             "--bin 0.2`: from t_s where found, else the run's second half):", "",
             "| T, C | run ends, s | binary | window from, s | mass flow, g/s | change vs 23 C | thesis change |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for T in sorted(by_T):
        e = by_T[T]
        m = rate(e)
        mf = m["mass_flow_g_per_s"]
        ch = "-" if T == 23 else f"{100 * (mf / r23 - 1):+.1f}%"
        th = "-" if T == 23 or T not in thesis_beta1 else f"{100 * (thesis_beta1[T] / thesis_beta1[23] - 1):+.1f}%"
        lines.append(f"| {T} | {e['t_end_s']:.2f} | {e['git_revision']} | {m['mass_flow_window_from_s']:.2f} | {mf:.2f} | {ch} | {th} |")
    return lines
