#!/usr/bin/python3
"""The Chapter 2 hopper's transient, CDT beside EPSD2, from the runs' snapshots (cases/hopper).

Section 2.4.4 of the thesis judges the two rolling-friction models on the transient as well as on
Figure 2.12's velocities: "The EPSD2 model over-predicted velocity in the transient regime ...
The dispersed, high-velocity flow regions for the EPSD2 cases were further upstream compared to the
experiment, clearly indicating a time lag in flow propagation", and CDT showed "receding dispersed
regions ... from t = 2.38 s to t = 5 s". This script measures those words on the runs, at every
snapshot, so a run still in progress can be read too (`gransol surface-velocity` then gives the
Figure 2.12 profiles once the runs reach 2.38, 2.75 and 5 s).

Per snapshot, in the case frame (x down the slope from the gate, z normal to the plane):
- mass in the hopper (x < 0), on the plane (0 <= x < L_flow) and out (the first snapshot's mass
  minus this one's: the fill is one-off and the outlet deletes), per strip in g and scaled to the
  full width by the case's output.mass_flow_scale;
- the solid depth of each 5 mm section of the plane (Appendix A.4's section length): the particle
  volume over the section's area, m. One layer of touching spheres of diameter d holds a solid
  depth of pi d / (3 sqrt 3) = 0.605 d (a hexagonal monolayer), so:
  - dense_front_m: the downstream end of the sections that, from the gate on without a gap, hold at
    least one such layer of the mean diameter;
  - leading_edge_m: the x below which 99.9% of the plane's mass lies (robust to a few bouncers);
  - dispersed_length_m = leading edge - dense front: the "dispersed, high-velocity region";
- mean speed (mass-weighted) of the particles on the plane, of the dense bed and of the dispersed
  region, m/s.

With `--gransol BIN` it adds Figure 2.12: `gransol surface-velocity` over the PIV window (Table 2.1:
x = 103.8-203.8 mm past the gate, drawn as L_p = x + 76.2 mm) at 2.38, 2.75 and 5 s, for the times
each run reached, and section 2.4.4's findings measured as orderings of EPSD2 against CDT
(thesis_findings), each "same ordering", "opposite ordering", "no consistent ordering", "not
reached" or "not testable".

Usage:
  scripts/hopper_transient.py RUNS_DIR [--out DIR] [--every 0.1] [--gransol build/gransol]
RUNS_DIR holds run directories named *cdt* and *epsd2*. Writes DIR/hopper_transient.json, a
Markdown table (DIR/hopper_transient.md) and figures (DIR/hopper_transient.png,
DIR/figure2_12_surface_velocity_quick.png).
"""
import argparse
import glob
import json
import math
import os
import re
import sys
import tomllib

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# The measured steady mass flow of the release: Table 3.9's "Experiment" row (beta_1, beta_0 of
# Eq. 3.11; run_series.py holds it for the Chapter 3 report). Chapter 2 gives no mass flow; section
# 3.5 says the 23 C model "was compared to the room temperature experimental measurement in
# Chapter 2", so that row is taken as this release's (full width, the same 246.4 mm plane).
# docs/cases/hopper.md.
from run_series import DEFAULT_FORMS, EXPERIMENT_G_S, EXPERIMENT_BETA0_G, FORMS_BEFORE_SESSION_20, rolling_form  # noqa: E402

SECTION_M = 0.005                                        # Appendix A.4's 5 mm sections
MONOLAYER_DEPTH_PER_D = math.pi / (3 * math.sqrt(3))     # 0.605: hexagonal layer of spheres
LEADING_EDGE_QUANTILE = 0.999
FIG_2_12_TIMES = (2.38, 2.75, 5.0)                       # section 2.4.4, Figure 2.12
SNAP_TOL_S = 0.011                                       # gransol surface-velocity's default --window
# Figure 2.12's window: Table 2.1 puts the PIV region, L_PIV = 100 mm long, L_stb = 103.8 mm past the
# hopper (the gate, x = 0); Figure 2.12's axis, L_p = 180-280 mm, is that window counted from an origin
# 76.2 mm upstream (docs/cases/hopper.md). The plane ends 246.4 mm past the gate, so 180-280 mm past
# the gate would lie partly off it.
PIV_WINDOW_M = (0.1038, 0.2038)
LP_ORIGIN_SHIFT_M = 0.0762
PIV_95_M_S = 0.0215                                      # section 2.4.4's 95% interval


def read_snapshot(path):
    import h5py
    with h5py.File(path, "r") as f:
        meta = json.loads(f.attrs["metadata"])
        return {"t": float(f.attrs["time_s"]), "x": f["position"][:], "r": f["radius"][:], "m": f["mass"][:],
                "v": f["velocity"][:], "case": tomllib.loads(meta["case_text"])}


def case_geometry(case):
    """Strip width W (m), plane end past the gate L_flow (m), full-width scale, from the case text."""
    lo, hi = case["domain"]["lo_m"], case["domain"]["hi_m"]
    width = hi[1] - lo[1]
    for w in case.get("wall", []):
        if w.get("name") == "plane":
            width = abs(w["edge2_m"][1])
    l_flow = case["outlet"][0]["origin_m"][0] if case.get("outlet") else hi[0]
    scale = case.get("output", {}).get("mass_flow_scale", 1.0)
    return width, l_flow, scale


def front_metrics(x, r, m, v, width, l_flow, section=SECTION_M):
    """The fronts and masses of one snapshot (see the module's text). Arrays: x (N, 3) m, r (N,) m,
    m (N,) kg, v (N, 3) m/s; width and l_flow in m. Returns SI values (masses in kg)."""
    on_plane = (x[:, 0] >= 0.0) & (x[:, 0] < l_flow)
    out = {"mass_hopper_kg": float(m[x[:, 0] < 0.0].sum()), "mass_plane_kg": float(m[on_plane].sum()),
           "mass_total_kg": float(m.sum())}
    d_mean = 2.0 * float(np.mean(r))
    n_sec = int(math.ceil(l_flow / section - 1e-9))
    xs, rs, ms, vs = x[on_plane, 0], r[on_plane], m[on_plane], v[on_plane]
    k = np.minimum((xs / section).astype(int), n_sec - 1)
    depth = np.bincount(k, weights=4.0 / 3.0 * math.pi * rs ** 3, minlength=n_sec) / (section * width)
    dense = depth >= MONOLAYER_DEPTH_PER_D * d_mean
    n_dense = int(np.argmin(dense)) if not dense.all() else n_sec   # sections dense from the gate on
    dense_front = n_dense * section
    if ms.size:
        order = np.argsort(xs)
        cum = np.cumsum(ms[order]) / ms.sum()
        leading = float(xs[order][min(np.searchsorted(cum, LEADING_EDGE_QUANTILE), xs.size - 1)])
    else:
        leading = 0.0
    leading = max(leading, dense_front) if n_dense else leading
    speed = np.linalg.norm(vs, axis=1)

    def mean_speed(sel):
        return float(np.sum(ms[sel] * speed[sel]) / ms[sel].sum()) if sel.any() else None

    in_dense = xs < dense_front
    out.update({"d_mean_m": d_mean, "dense_front_m": dense_front, "leading_edge_m": leading,
                "dispersed_length_m": max(0.0, leading - dense_front),
                "speed_plane_m_s": mean_speed(np.ones_like(xs, dtype=bool)),
                "speed_dense_m_s": mean_speed(in_dense), "speed_dispersed_m_s": mean_speed(~in_dense),
                "depth_m": depth.tolist()})
    return out


def snapshot_time(path):
    import h5py
    with h5py.File(path, "r") as f:
        return float(f.attrs["time_s"])


def pick_snapshots(times, every, at_times=(), tol=SNAP_TOL_S):
    """Indices of the snapshots to tabulate: the first, then one every `every` s, the last, and for
    each of `at_times` the nearest snapshot if one lies within `tol` s (the Figure 2.12 times)."""
    chosen, next_t = set(), -1.0
    for i, t in enumerate(times):
        if t + 1e-9 < next_t and i != len(times) - 1:
            continue
        next_t = t + every - 1e-9 if next_t < 0 else next_t + every
        chosen.add(i)
    for ta in at_times:
        if times:
            i = int(np.argmin([abs(t - ta) for t in times]))
            if abs(times[i] - ta) <= tol:
                chosen.add(i)
    return sorted(chosen)


def run_series(run_dir, every, at_times=()):
    snaps = sorted(glob.glob(os.path.join(run_dir, "snapshots", "snap_*.h5")))
    if not snaps:
        raise SystemExit(f"hopper_transient.py: {run_dir}: no snapshots/snap_*.h5")
    times = [snapshot_time(p) for p in snaps]
    rows, m0, geom = [], None, None
    for i in pick_snapshots(times, every, at_times):
        s = read_snapshot(snaps[i])
        if geom is None:  # index 0 is always picked: the fill's mass is the reference
            geom = case_geometry(s["case"])
            m0 = float(s["m"].sum())
        row = front_metrics(s["x"], s["r"], s["m"], s["v"], geom[0], geom[1])
        row["t_s"] = s["t"]
        # The same spheres summed in another (spatially sorted) order differ by rounding: no "-0.00".
        row["mass_out_kg"] = m0 - row["mass_total_kg"] if abs(m0 - row["mass_total_kg"]) > 1e-9 * m0 else 0.0
        row.pop("depth_m")
        rows.append(row)
    return {"run": run_dir, "width_m": geom[0], "l_flow_m": geom[1], "mass_flow_scale": geom[2],
            "t_last_s": times[-1], "rolling_forms": run_rolling_forms(run_dir), "rows": rows}


def run_rolling_forms(run_dir):
    """The run's rolling-friction forms (docs/contact_models.md) from its summary.json, or None while
    it has none (a run in progress: the forms then depend on the binary, which only the summary names)."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as fh:
            meta = json.load(fh)["metadata"]
    except (OSError, KeyError, ValueError):
        return None
    return {k: rolling_form(meta, k) for k in FORMS_BEFORE_SESSION_20}


def forms_line(series):
    """One sentence naming each run's rolling-friction form, so a table of the old forms is not read as
    one of today's defaults (the forms changed in session 20)."""
    key = {"cdt": "cdt_normalisation", "epsd2": "epsd2_stiffness"}
    parts = []
    for m, s in series.items():
        f = s.get("rolling_forms")
        parts.append(f"{m.upper()} run `{key[m]} = \"{f[key[m]]}\"`" if f else f"{m.upper()} run: not recorded")
    defaults = " and ".join(f"`{v}`" for v in DEFAULT_FORMS.values())
    return (f"Rolling-friction forms (docs/contact_models.md; LIGGGHTS's, {defaults}, are the "
            "defaults since session 20): " + ", ".join(parts) + ".")


def row_at(series, t, tol=SNAP_TOL_S):
    """The tabulated row nearest t, if within tol s."""
    rows = series["rows"]
    if not rows:
        return None
    r = min(rows, key=lambda q: abs(q["t_s"] - t))
    return r if abs(r["t_s"] - t) <= tol else None


def window_mean(profile, lo=None):
    """Mean over the sections that hold free-surface particles (of those with x >= lo, if given) of
    one `gransol surface-velocity` profile, m/s; None if none does."""
    v = [q for x, q in zip(profile["x_m"], profile["v_m_s"]) if q is not None and (lo is None or x >= lo)]
    return float(np.mean(v)) if v else None


def ordering(values, thesis_sign):
    """Verdict on signed differences (EPSD2 - CDT, or later - earlier) against the thesis's sign."""
    if all(v * thesis_sign > 0 for v in values):
        return "same ordering"
    if all(v * thesis_sign < 0 for v in values):
        return "opposite ordering"
    return "no consistent ordering"


def gransol_json(gransol, *args):
    """The JSON a gransol subcommand prints (surface-velocity, mass-flow); its stderr if it fails."""
    import subprocess
    r = subprocess.run([gransol, *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"gransol {' '.join(args[:2])}: {r.stderr.strip()}")
    return json.loads(r.stdout)


def surface_profiles(gransol, run_dir, t_last, times=FIG_2_12_TIMES, window=PIV_WINDOW_M):
    """{t: profile} from `gransol surface-velocity` over the PIV window, for the times the run
    reached (a snapshot within SNAP_TOL_S)."""
    reached = [t for t in times if t <= t_last + SNAP_TOL_S]
    if not reached:
        return {}
    js = gransol_json(gransol, "surface-velocity", run_dir, "--from", str(window[0]), "--to", str(window[1]),
                      "--times", *map(str, reached))
    return {t: next(p for p in js["profiles"] if abs(p["t_s"] - t) < 1e-9) for t in reached}


# The plane's steady window (session 38). `gransol mass-flow`'s search for t_s takes the mean rate
# of the run's second half as its reference, so a plane that settles at about 4.75 s of a 6 s run
# can never pass it (analysis/mass_flow.hpp). The thesis chose t_s by eye and its Appendix A.5.1
# hard-codes the fit windows; this window was chosen by eye the same way, from seed 1 CDT's outflow
# in 0.25 s windows (3.0, 5.0, 7.2, 11.4 g/s from 3.75 s, then 14.8, 13.0, 15.2, 13.0, 15.3 g/s
# from 4.75 to 6 s), and `gransol mass-flow --from` then tests it: every bin from it within 15% of
# the window's mean and a linear trend under 5%. It passed to 6 s (14.06 g/s) and failed once the
# run went on to 7 s (14.6 g/s over 4.75-7 s, 15.5 over 6-7 s, the plane's bed still draining):
# the test decides, the window only says where to look (docs/cases/hopper.md, "Session 38"). The bins are 0.2 s, as for the Chapter 3 strip's
# long runs (scripts/long_run_table.py): in the 2 mm strip a 0.04 s bin holds about 136 spheres at
# 14 g/s full width, a Poisson spread of 8.6%, so the 15% band is under 2 sd of counting noise (seen:
# 8 of 31 bins outside it, and none of 6 with 0.2 s bins, over 4.75-6 s).
PLANE_STEADY_FROM_S = 4.75
PLANE_STEADY_BIN_S = 0.2


def mass_flow(gransol, run_dir):
    """`gransol mass-flow RUN --from PLANE_STEADY_FROM_S --bin PLANE_STEADY_BIN_S`: the Eq. 3.11
    trendline over the plane's steady window, full width, and whether that window passes the steady
    test; for a run too short for that window (gransol refuses it), the search for an onset, which
    such a run does not pass; or {"in_progress": True} for a run still going (no mass_out.csv yet)."""
    if not os.path.isfile(os.path.join(run_dir, "mass_out.csv")):
        return {"in_progress": True}
    try:
        return gransol_json(gransol, "mass-flow", run_dir, "--from", repr(PLANE_STEADY_FROM_S), "--bin", repr(PLANE_STEADY_BIN_S))
    except RuntimeError as e:
        if "--from" not in str(e):
            raise
        return gransol_json(gransol, "mass-flow", run_dir)


def mass_flow_finding(flows):
    """The steady outflow against Table 3.9's experiment: a number per model, not an ordering."""
    row = {"finding": "Steady mass flow out of the plane",
           "thesis": f"Table 3.9 'Experiment': beta_1 = {EXPERIMENT_G_S} g/s, beta_0 = {EXPERIMENT_BETA0_G} g "
                     "(taken as this release's)"}
    if any(f.get("in_progress") for f in flows.values()):
        going = " and ".join(m.upper() for m, f in flows.items() if f.get("in_progress"))
        row.update(measured=f"not steady yet ({going} still running: no mass_out.csv yet)", verdict="not reached")
        return row
    if not flows or not any(f.get("steady_found") for f in flows.values()):
        ends = ", ".join(f"{m.upper()} {f.get('mass_flow_g_per_s', 0):.2f} g/s over {f.get('mass_flow_window_from_s', 0):.2f}-"
                         f"{f.get('t_end_s', 0):.2f} s" for m, f in flows.items())
        row.update(measured=f"not steady yet ({ends})" if flows else "-", verdict="not reached")
        return row
    # One model steady and the other still filling is a result too (session 38, to 6 s: CDT's
    # plane window passed, EPSD2's slower bed had not reached the outlet): the number for the one,
    # "not steady yet" with its rate so far for the other.
    def onset(f):
        if f.get("window_given_from_s") is not None:
            return (f"over {f['t_steady_s']:.2f}-{f.get('t_end_s', 0):.2f} s (window chosen by eye, as the thesis's; "
                    f"passes the steady test at {f.get('steady_bin_s', 0):g} s bins)")
        return f"steady from {f['t_steady_s']:.2f} s"
    cells = [f"{m.upper()} {f['mass_flow_g_per_s']:.2f} g/s ({100 * (f['mass_flow_g_per_s'] / EXPERIMENT_G_S - 1):+.1f}%), "
             f"beta_0 {f['beta0_g']:.1f} g, {onset(f)}" if f.get("steady_found") else
             f"{m.upper()} not steady yet ({f.get('mass_flow_g_per_s', 0):.2f} g/s over "
             f"{f.get('mass_flow_window_from_s', 0):.2f}-{f.get('t_end_s', 0):.2f} s)" for m, f in flows.items()]
    steady = [m.upper() for m, f in flows.items() if f.get("steady_found")]
    verdict = ("measured (one seed; see the spread caveat)" if len(steady) == len(flows) else
               f"measured for {' and '.join(steady)} only (one seed; see the spread caveat)")
    row.update(measured="; ".join(cells), verdict=verdict)
    return row


def thesis_findings(series, profiles, times=FIG_2_12_TIMES):
    """Section 2.4.4's findings, each measured as an ordering of CDT against EPSD2 (the measured
    velocities are not in the text, and CDT is the thesis's stand-in for them: "within 95%
    confidence interval of the measured velocities" at 5 s).

    series: model -> run_series(); profiles: model -> {t: surface-velocity profile} (only the times
    the run reached). Returns a list of dicts: finding, thesis (its words), measured, verdict, where
    verdict is "same ordering", "opposite ordering", "no consistent ordering", "not reached" or
    "not testable"."""
    t_tr, t_ss = times[:-1], times[-1]
    out = []

    def have(model, t):
        return model in profiles and t in profiles[model]

    # 1. EPSD2 faster than the measurement (so than CDT) in the transient.
    diffs = []
    for t in t_tr:
        if have("cdt", t) and have("epsd2", t):
            a, b = window_mean(profiles["cdt"][t]), window_mean(profiles["epsd2"][t])
            if a is not None and b is not None:
                diffs.append((t, b - a))
    row = {"finding": "EPSD2 over-predicts the transient's velocity",
           "thesis": "\"The EPSD2 model over-predicted velocity in the transient regime\" (t = 2.38, 2.75 s)"}
    if len(diffs) < len(t_tr):
        row.update(measured="-", verdict="not reached")
    else:
        row.update(measured="; ".join(f"EPSD2 - CDT {d:+.3f} m/s at {t} s" for t, d in diffs),
                   verdict=ordering([d for _, d in diffs], +1))
    out.append(row)

    # 2. EPSD2's dispersed region further upstream: its dense bed ends upstream of CDT's.
    fr = []
    for t in t_tr:
        rc = row_at(series["cdt"], t) if "cdt" in series else None
        re = row_at(series["epsd2"], t) if "epsd2" in series else None
        if rc and re:
            fr.append((t, rc["dense_front_m"], re["dense_front_m"]))
    row = {"finding": "EPSD2's dispersed region lies further upstream (a lag)",
           "thesis": "\"The dispersed, high-velocity flow regions for the EPSD2 cases were further upstream\""}
    if len(fr) < len(t_tr):
        row.update(measured="-", verdict="not reached")
    else:
        row.update(measured="; ".join(f"dense bed ends at {1e3 * c:.0f} (CDT) / {1e3 * e:.0f} mm (EPSD2) at {t} s"
                                      for t, c, e in fr),
                   verdict=ordering([e - c for _, c, e in fr], -1))
    out.append(row)

    # 3. EPSD2 under-predicts at steady state (5 s).
    row = {"finding": "EPSD2 under-predicts the steady velocity",
           "thesis": "\"systematically under-predicting the velocities during steady flow\" (t = 5 s)"}
    if have("cdt", t_ss) and have("epsd2", t_ss):
        a, b = window_mean(profiles["cdt"][t_ss]), window_mean(profiles["epsd2"][t_ss])
        row.update(measured=f"EPSD2 - CDT {b - a:+.3f} m/s at {t_ss} s",
                   verdict=ordering([b - a], -1))
    else:
        row.update(measured="-", verdict="not reached")
    out.append(row)

    # 4. CDT's dispersed region recedes: downstream velocities fall from 2.38 to 5 s.
    row = {"finding": "CDT's dispersed region recedes from 2.38 to 5 s",
           "thesis": "\"receding dispersed regions characterized by decreased downstream velocities\""}
    if have("cdt", t_tr[0]) and have("cdt", t_ss):
        x = profiles["cdt"][t_ss]["x_m"]
        mid = 0.5 * (x[0] + x[-1])
        a, b = window_mean(profiles["cdt"][t_tr[0]], mid), window_mean(profiles["cdt"][t_ss], mid)
        if a is None or b is None:
            row.update(measured="no free surface in the window's downstream half", verdict="not reached")
        else:
            row.update(measured=f"CDT downstream-half mean {a:.3f} m/s at {t_tr[0]} s, {b:.3f} m/s at {t_ss} s",
                       verdict=ordering([b - a], -1))
    else:
        row.update(measured="-", verdict="not reached")
    out.append(row)

    out.append({"finding": "CDT at 5 s within the PIV 95% interval, mean difference < 10%",
                "thesis": "\"within 95% confidence interval of the measured velocities ... <10%\"",
                "measured": "-", "verdict": "not testable (the measured velocities are not in the text)"})
    return out


def findings_lines(findings, several_seeds=False):
    """several_seeds: the findings are read on each model's lowest seed, the spread is in the table over seeds"""
    who = "the lowest seed of each model; the spread: the table over seeds" if several_seeds else "one seed per model"
    lines = [f"| finding (section 2.4.4) | the thesis | this project ({who}) | verdict |",
             "| --- | --- | --- | --- |"]
    lines += [f"| {f['finding']} | {f['thesis']} | {f['measured']} | {f['verdict']} |" for f in findings]
    return lines


def span_rows(series, span=0.5):
    """The first and last tabulated rows of the last `span` s past t = 0 (the row nearest
    t_last - span, and the last); None with fewer than two rows past t = 0."""
    rows = [r for r in series["rows"] if r["t_s"] > 0]
    if len(rows) < 2:
        return None
    b = rows[-1]
    return min(rows[:-1], key=lambda r: abs(r["t_s"] - (b["t_s"] - span))), b


def discharge_between(series, a, b):
    """Mass leaving the hopper (x < 0) between rows a and b, full width, g/s."""
    return 1e3 * series["mass_flow_scale"] * (a["mass_hopper_kg"] - b["mass_hopper_kg"]) / (b["t_s"] - a["t_s"])


def discharge_rate(series, span=0.5):
    """Mass leaving the hopper (x < 0), full width, g/s, over the last `span` s of tabulated rows
    (or the whole run if shorter), with that window; None with fewer than two rows past t = 0."""
    ab = span_rows(series, span)
    if ab is None:
        return None
    a, b = ab
    return discharge_between(series, a, b), a["t_s"], b["t_s"]


def plane_budget(series, span=0.5):
    """The plane's mass budget over the last `span` s of tabulated rows (the rows discharge_rate
    uses), full width: the hopper's discharge in, the outflow past the plane's end, their
    difference (what the plane still gains), g/s; the plane's mass at the end, g; and the dense
    front's advance, m/s. Steady flow has outflow = discharge and a front at rest. None with fewer
    than two rows past t = 0."""
    ab = span_rows(series, span)
    if ab is None:
        return None
    a, b = ab
    sc, dt = 1e3 * series["mass_flow_scale"], b["t_s"] - a["t_s"]
    d = discharge_between(series, a, b)
    out = sc * (b["mass_out_kg"] - a["mass_out_kg"]) / dt
    return {"t0_s": a["t_s"], "t1_s": b["t_s"], "discharge_g_s": d, "outflow_g_s": out, "gain_g_s": d - out,
            "plane_g": sc * b["mass_plane_kg"], "front_speed_m_s": (b["dense_front_m"] - a["dense_front_m"]) / dt}


def lead_summary(series):
    """How often, over the snapshots both runs tabulate, EPSD2's dense front and leading edge are
    downstream of CDT's, and the range of the differences, m."""
    if "cdt" not in series or "epsd2" not in series:
        return None
    pairs = [(r, row_at(series["epsd2"], r["t_s"], 1e-3)) for r in series["cdt"]["rows"] if r["t_s"] > 0]
    pairs = [(c, e) for c, e in pairs if e]
    if not pairs:
        return None
    df = [e["dense_front_m"] - c["dense_front_m"] for c, e in pairs]
    dl = [e["leading_edge_m"] - c["leading_edge_m"] for c, e in pairs]
    return {"snapshots": len(pairs), "t_last_s": max(c["t_s"] for c, _ in pairs),
            "epsd2_front_ahead": sum(d > 0 for d in df), "epsd2_front_behind": sum(d < 0 for d in df),
            "front_diff_m": [min(df), max(df)], "epsd2_edge_ahead": sum(d > 0 for d in dl),
            "edge_diff_m": [min(dl), max(dl)]}


def table_lines(series):
    models = list(series)
    lines = ["| t, s | " + " | ".join(f"{m.upper()} out, g (full width)" for m in models) + " | "
             + " | ".join(f"{m.upper()} dense front / leading edge, mm" for m in models) + " | "
             + " | ".join(f"{m.upper()} speed on the plane, m/s" for m in models) + " |",
             "| --- |" + " --- |" * (3 * len(models))]
    times = sorted({round(r["t_s"], 4) for s in series.values() for r in s["rows"]})
    for t in times:
        cells_m, cells_f, cells_v = [], [], []
        for m in models:
            row = next((r for r in series[m]["rows"] if abs(r["t_s"] - t) < 1e-4), None)
            sc = series[m]["mass_flow_scale"]
            cells_m.append(f"{1e3 * sc * row['mass_out_kg']:.2f}" if row else "-")
            cells_f.append(f"{1e3 * row['dense_front_m']:.0f} / {1e3 * row['leading_edge_m']:.0f}" if row else "-")
            cells_v.append(f"{row['speed_plane_m_s']:.3f}" if row and row["speed_plane_m_s"] is not None else "-")
        lines.append(f"| {t:g} | " + " | ".join(cells_m + cells_f + cells_v) + " |")
    return lines


def report_lines(doc):
    """The Markdown of a hopper_report() document (also read back from its JSON, so the thesis
    report's section can be checked against it without the runs: scripts/update_hopper_section.py)."""
    series, lead = doc["series"], doc["lead"]
    reached = ", ".join(f"{m.upper()} to t = {s['t_last_s']:.3f} s" for m, s in series.items())
    seeds = doc.get("seeds")
    several = bool(seeds) and any(len(v) > 1 for v in seeds["seeds"].values())
    if several:
        first = {m: os.path.basename(os.path.normpath(s["run"])) for m, s in series.items()}
        lines = [f"Runs: {reached} in the detailed table ({', '.join(first.values())}); every seed's in the table over seeds "
                 "below (the release lasts 5 s).", "", forms_line(series), ""]
    else:
        lines = [f"Runs: {reached} (one seed each; the release lasts 5 s).", "", forms_line(series), ""]
    if lead:
        lines += [f"EPSD2's dense front is downstream of CDT's at {lead['epsd2_front_ahead']} of {lead['snapshots']} "
                  f"snapshots and upstream at {lead['epsd2_front_behind']} (EPSD2 - CDT: "
                  f"{1e3 * lead['front_diff_m'][0]:+.0f} to {1e3 * lead['front_diff_m'][1]:+.0f} mm, 5 mm sections); "
                  f"its leading edge is downstream at {lead['epsd2_edge_ahead']} ({1e3 * lead['edge_diff_m'][0]:+.0f} to "
                  f"{1e3 * lead['edge_diff_m'][1]:+.0f} mm), up to t = {lead['t_last_s']:.2f} s.", ""]
    dis = {m: discharge_rate(s) for m, s in series.items()}
    if all(dis.values()):
        lines += ["The hopper discharges (mass leaving x < 0, full width) " + ", ".join(
            f"{d[0]:.1f} g/s ({m.upper()}, {d[1]:.2f}-{d[2]:.2f} s)" for m, d in dis.items())
            + f"; the measured steady outflow of the plane is {EXPERIMENT_G_S} g/s (Table 3.9's experiment).", ""]
        bud = {m: plane_budget(s) for m, s in series.items()}
        j = lambda key, scale=1.0, nd=1: " and ".join(f"{scale * b[key]:.{nd}f}" for b in bud.values())
        lines += [f"The plane's budget over the same span ({' and '.join(m.upper() for m in bud)}, full width): "
                  f"{j('outflow_g_s')} g/s leave it, so it still gains {j('gain_g_s')} g/s; it holds {j('plane_g')} g, "
                  f"and the dense front advances {j('front_speed_m_s', 1e3, 0)} mm/s. Steady flow needs the outflow "
                  "to equal the discharge and the front to stop.", ""]
    lines += ["Dense front: the end of the 5 mm sections holding at least one layer of spheres from the gate on; "
              "leading edge: 99.9% of the plane's mass lies upstream of it.", ""] + table_lines(series)
    if several and seeds["rows"]:
        lines += [""] + seed_table_lines(seeds)
    if "findings" in doc:
        fig = doc["figure2_12"]
        lines += ["", f"Figure 2.12 over the PIV window, x = {1e3 * PIV_WINDOW_M[0]:.1f}-{1e3 * PIV_WINDOW_M[1]:.1f} mm "
                  f"past the gate (Table 2.1; the figure's L_p = x + {1e3 * LP_ORIGIN_SHIFT_M:.1f} mm), 5 mm sections, "
                  "snapshots within +-0.011 s (`gransol surface-velocity`):", "",
                  "| t, s | CDT mean over the window, m/s | EPSD2 | EPSD2 - CDT |", "| --- | --- | --- | --- |"]
        for t in FIG_2_12_TIMES:
            v = {m: window_mean(fig[m][str(t)]) if str(t) in fig.get(m, {}) else None for m in ("cdt", "epsd2")}
            f = lambda q: f"{q:.3f}" if q is not None else "not reached"
            d = f"{v['epsd2'] - v['cdt']:+.3f}" if None not in v.values() else "-"
            lines.append(f"| {t} | {f(v['cdt'])} | {f(v['epsd2'])} | {d} |")
        lines += [""] + findings_lines(doc["findings"], several)
    return lines


SECTION_TITLE = "## Figure 2.12 (hopper, CDT against EPSD2)"


def report_section(doc):
    """The thesis report's hopper section (scripts/report_thesis.py, scripts/update_hopper_section.py)."""
    lines = [SECTION_TITLE, "", f"Run directories under `{doc['runs']}`. Cases `cases/hopper/quick_{{cdt,epsd2}}.toml` "
             "(docs/cases/hopper.md: the hopper's shape is assumed, Figure 2.5 not being in the text)."]
    if doc.get("seed1_record"):
        rec = doc["seed1_record"]
        lines += ["", f"Seed 1 of {' and '.join(m.upper() for m in rec)} from the record "
                  f"`{next(iter(rec.values()))['record']}` "
                  "(its runs: " + ", ".join("`" + r["run"] + "`" for r in rec.values()) + "): the rows, Figure 2.12 profiles and mass flow "
                  "as recorded there; the later seeds from their run directories."]
    lines += report_lines(doc) + ["", "![The transient](hopper_transient.png)", ""]
    if any(doc.get("figure2_12", {}).values()):
        lines += ["![Figure 2.12 form](figure2_12_surface_velocity_quick.png)", ""]
    return lines


SEED_SUFFIX = re.compile(r"_s(\d+)$")
# The times of the over-seeds table: every 0.5 s of the release, and Figure 2.12's.
SEED_TIMES = (0.5, 1.0, 1.5, 2.0, 2.38, 2.5, 2.75, 3.0, 3.5, 4.0, 4.5, 5.0)


def run_seed(run_dir):
    """A run's seed from its directory's name: RUNS/quick_<model> is seed 1, RUNS/quick_<model>_s<N>
    seed N (scripts/hopper_seeds.py)."""
    m = SEED_SUFFIX.search(os.path.basename(os.path.normpath(run_dir)))
    return int(m.group(1)) if m else 1


def find_seed_runs(runs):
    """model -> {seed: run directory} over the directories named *<model>* with snapshots; exits
    if two directories claim one model's seed."""
    found = {}
    for model in ("cdt", "epsd2"):
        ds = sorted(d for d in glob.glob(os.path.join(runs, f"*{model}*")) if os.path.isdir(os.path.join(d, "snapshots")))
        by_seed = {}
        for d in ds:
            k = run_seed(d)
            if k in by_seed:
                sys.exit(f"hopper_transient.py: {by_seed[k]} and {d} are both {model} seed {k}")
            by_seed[k] = d
        if by_seed:
            found[model] = dict(sorted(by_seed.items()))
    return found


def find_runs(runs):
    """model -> its lowest seed's run directory (seed 1 when there): the run of the detailed table."""
    return {m: next(iter(by_seed.values())) for m, by_seed in find_seed_runs(runs).items()}


def mean_sd(values):
    """[mean, sample sd (None for one value), n] of the values that are not None; None if none is."""
    v = [q for q in values if q is not None]
    if not v:
        return None
    return [float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else None, len(v)]


def seed_summary(seed_series, seed_windows=None, times=SEED_TIMES):
    """The hopper pair over its seeds, at each of `times` a seed's run reached (a tabulated row
    within SNAP_TOL_S).

    seed_series: model -> {seed: run_series()}; seed_windows: model -> {seed: {t: mean free-surface
    speed over the PIV window, m/s}} (with a gransol binary). Returns {"seeds": model -> [seeds],
    "rows": [{"t_s", model -> {quantity -> [mean, sd, n]}, "paired" -> {difference -> [mean, sd, n]}}]}:
    mass out (full width, g), dense front (m), mean speed on the plane (m/s) and the PIV-window speed,
    and the EPSD2 - CDT differences of the seeds both models reached (paired by seed: the two share
    the seed's fill). Times no seed reached are left out."""
    seed_windows = seed_windows or {}
    rows = []
    for t in times:
        row, per = {"t_s": t}, {}
        for m, by_seed in seed_series.items():
            vals = {}
            for k, ser in by_seed.items():
                r = row_at(ser, t)
                if r is None:
                    continue
                vals[k] = {"mass_out_g": 1e3 * ser["mass_flow_scale"] * r["mass_out_kg"], "dense_front_m": r["dense_front_m"],
                           "speed_plane_m_s": r["speed_plane_m_s"],
                           "window_speed_m_s": seed_windows.get(m, {}).get(k, {}).get(t)}
            per[m] = vals
            if vals:
                row[m] = {q: mean_sd([v[q] for v in vals.values()])
                          for q in ("mass_out_g", "dense_front_m", "speed_plane_m_s", "window_speed_m_s")}
        if not any(per.values()):
            continue
        both = sorted(set(per.get("cdt", {})) & set(per.get("epsd2", {})))
        if both:
            def diff(q):
                return mean_sd([per["epsd2"][k][q] - per["cdt"][k][q] if None not in (per["epsd2"][k][q], per["cdt"][k][q])
                                else None for k in both])
            row["paired"] = {q: diff(q) for q in ("dense_front_m", "speed_plane_m_s", "window_speed_m_s")}
        rows.append(row)
    return {"seeds": {m: sorted(by_seed) for m, by_seed in seed_series.items()}, "rows": rows}


def seed_table_lines(summary):
    """The over-seeds table: mean +- sd (n) per model, and the paired EPSD2 - CDT difference as mean
    +- its standard error (n)."""
    def cell(ms, scale=1.0, nd=2, se=False):
        """se: a paired difference, signed, with its standard error"""
        if ms is None:
            return "-"
        mu, sd, n = ms
        m = f"{scale * mu:+.{nd}f}" if se else f"{scale * mu:.{nd}f}"
        if sd is None:
            return f"{m} (1)"
        return f"{m} +- {scale * (sd / math.sqrt(n) if se else sd):.{nd}f} ({n})"
    models = [m for m in ("cdt", "epsd2") if m in summary["seeds"]]
    seeds = "; ".join(f"{m.upper()} seeds {', '.join(map(str, summary['seeds'][m]))}" for m in models)
    lines = [f"Over seeds ({seeds}): mean +- sd (number of seeds that reached t); EPSD2 - CDT paired by seed, mean +- its "
             "standard error. PIV window: the mean free-surface speed over x = 103.8-203.8 mm.", "",
             "| t, s | " + " | ".join(f"{m.upper()} out, g" for m in models) + " | "
             + " | ".join(f"{m.upper()} dense front, mm" for m in models) + " | "
             + " | ".join(f"{m.upper()} speed on the plane, m/s" for m in models) + " | "
             + " | ".join(f"{m.upper()} PIV window, m/s" for m in models)
             + " | EPSD2 - CDT dense front, mm | EPSD2 - CDT speed on the plane, m/s | EPSD2 - CDT PIV window, m/s |",
             "| --- |" + " --- |" * (4 * len(models) + 3)]
    for r in summary["rows"]:
        c = [cell(r.get(m, {}).get("mass_out_g")) for m in models]
        c += [cell(r.get(m, {}).get("dense_front_m"), 1e3, 0) for m in models]
        c += [cell(r.get(m, {}).get("speed_plane_m_s"), 1.0, 3) for m in models]
        c += [cell(r.get(m, {}).get("window_speed_m_s"), 1.0, 3) for m in models]
        pd = r.get("paired", {})
        c += [cell(pd.get("dense_front_m"), 1e3, 0, True), cell(pd.get("speed_plane_m_s"), 1.0, 3, True),
              cell(pd.get("window_speed_m_s"), 1.0, 3, True)]
        lines.append(f"| {r['t_s']:g} | " + " | ".join(c) + " |")
    return lines


def seed1_from_record(record, seed_dirs):
    """{model: the seed-1 parts of a hopper_report() JSON (series, Figure 2.12 profiles keyed by
    float t, mass_flow)} for the models whose seed 1 has no run directory in seed_dirs. A seed-1 run
    costs 4.5-5 hours of one core; its record (docs/report/hopper_quick.json) holds everything the
    report reads of it, so seeds 2-3 run on another machine can join it without rerunning it, as
    long as the code between the two binaries gives the same steps (docs/cases/hopper.md, "Session
    42", checks that on the first 0.26 s). Exits if the record's detailed run is not seed 1 (its
    seeds table would then be the one to merge, which this does not do)."""
    rec = json.load(open(record))
    out = {}
    for m, ser in rec.get("series", {}).items():
        if 1 in seed_dirs.get(m, {}):
            continue
        if run_seed(ser["run"]) != 1:
            sys.exit(f"hopper_transient.py: {record}: the {m} series is {ser['run']}, not seed 1")
        prof = {float(t): p for t, p in rec.get("figure2_12", {}).get(m, {}).items()}
        out[m] = {"series": ser, "profiles": prof, "mass_flow": rec.get("mass_flow", {}).get(m), "record": record}
    return out


def hopper_report(runs, out, every=0.1, gransol=None, plot=True, write_text=True, seed_times=SEED_TIMES, record=None):
    """The transient (and, with a gransol binary, Figure 2.12 over the PIV window and section 2.4.4's
    findings) of the runs under `runs`; with several seeds of a model (scripts/hopper_seeds.py's
    names), also the table over seeds at seed_times. RECORD (a JSON this function wrote before)
    stands in for a model's seed 1 where `runs` has no seed-1 directory (seed1_from_record).
    Writes out/hopper_transient.{json,md,png} (and figure2_12_surface_velocity_quick.png;
    write_text=False: the figures only); returns (Markdown lines, the JSON dict)."""
    os.makedirs(out, exist_ok=True)
    seed_dirs = find_seed_runs(runs)
    recorded = seed1_from_record(record, seed_dirs) if record else {}
    dirs = {m: d for m, d in find_runs(runs).items() if m not in recorded}
    if not dirs and not recorded:
        sys.exit(f"hopper_transient.py: {runs}: no run directory named *cdt* or *epsd2* with snapshots")
    series = {m: (recorded[m]["series"] if m in recorded else run_series(dirs[m], every, FIG_2_12_TIMES))
              for m in ("cdt", "epsd2") if m in recorded or m in dirs}
    profiles = ({m: (recorded[m]["profiles"] if m in recorded else surface_profiles(gransol, dirs[m], series[m]["t_last_s"]))
                 for m in series} if gransol else {})
    doc = {"runs": runs, "series": series, "lead": lead_summary(series)}
    if recorded:
        doc["seed1_record"] = {m: {"record": r["record"], "run": r["series"]["run"]} for m, r in recorded.items()}
    seed_series = {m: {k: (series[m] if d == dirs.get(m) else run_series(d, every, FIG_2_12_TIMES)) for k, d in by_seed.items()}
                   for m, by_seed in seed_dirs.items()}
    for m in recorded:
        seed_series[m] = dict(sorted({**seed_series.get(m, {}), 1: series[m]}.items()))
    seed_windows = {}
    if gransol:
        for m, by_seed in seed_series.items():
            seed_windows[m] = {}
            for k, ser in by_seed.items():
                d = seed_dirs.get(m, {}).get(k)
                pr = profiles[m] if (m in recorded and k == 1) or d == dirs.get(m) else surface_profiles(gransol, d, ser["t_last_s"])
                seed_windows[m][k] = {t: window_mean(p) for t, p in pr.items()}
    doc["seeds"] = seed_summary(seed_series, seed_windows, seed_times)
    doc["seeds"]["t_last_s"] = {m: {str(k): ser["t_last_s"] for k, ser in by_seed.items()} for m, by_seed in seed_series.items()}
    if gransol:
        doc["mass_flow"] = {m: (recorded[m]["mass_flow"] if m in recorded else mass_flow(gransol, dirs[m])) for m in series}
        doc["findings"] = thesis_findings(series, profiles) + [mass_flow_finding(doc["mass_flow"])]
        doc["figure2_12"] = {m: {str(t): p for t, p in pr.items()} for m, pr in profiles.items()}
        doc["piv_window_m"] = list(PIV_WINDOW_M)
    lines = report_lines(doc)
    if write_text:
        json.dump(doc, open(os.path.join(out, "hopper_transient.json"), "w"), indent=1)
        open(os.path.join(out, "hopper_transient.md"), "w").write(
            "\n".join(["# The hopper's transient, CDT beside EPSD2 (scripts/hopper_transient.py)", ""] + lines) + "\n")
    if plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axs = plt.subplots(1, 3, figsize=(12, 3.5))
        for model, s in series.items():
            t = np.array([r["t_s"] for r in s["rows"]])
            axs[0].plot(t, [1e3 * s["mass_flow_scale"] * r["mass_out_kg"] for r in s["rows"]], label=model.upper())
            p = axs[1].plot(t, [1e3 * r["dense_front_m"] for r in s["rows"]], label=f"{model.upper()} dense front")
            axs[1].plot(t, [1e3 * r["leading_edge_m"] for r in s["rows"]], ls="--", color=p[0].get_color(),
                        label=f"{model.upper()} leading edge")
            axs[2].plot(t, [r["speed_plane_m_s"] or np.nan for r in s["rows"]], label=model.upper())
        axs[0].set_ylabel("mass out, g (full width)")
        axs[1].set_ylabel("x past the gate, mm")
        axs[2].set_ylabel("mean speed on the plane, m/s")
        for ax in axs:
            ax.set_xlabel("t, s")
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "hopper_transient.png"), dpi=120)
        plt.close(fig)
        if any(profiles.values()):
            fig, axs = plt.subplots(1, 3, figsize=(11, 3.4), sharey=True)
            for ax, t in zip(axs, FIG_2_12_TIMES):
                for model, pr in profiles.items():
                    if t not in pr:
                        continue
                    x = 1e3 * (np.array(pr[t]["x_m"]) + LP_ORIGIN_SHIFT_M)
                    v = np.array([np.nan if q is None else q for q in pr[t]["v_m_s"]])
                    # The PIV 95% interval (+-0.0215 m/s, section 2.4.4) on CDT for scale.
                    ax.errorbar(x, v, yerr=PIV_95_M_S if model == "cdt" else None, label=model.upper(), marker="o", ms=3, lw=1)
                ax.set_title(f"t = {t} s" + ("" if all(t in pr for pr in profiles.values()) else " (not reached)"))
                ax.set_xlabel("L_p = x + 76.2 mm, mm")
            axs[0].set_ylabel("free-surface velocity, m/s")
            axs[0].legend()
            fig.tight_layout()
            fig.savefig(os.path.join(out, "figure2_12_surface_velocity_quick.png"), dpi=120)
            plt.close(fig)
    return lines, doc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", help="directory holding run directories named *cdt* and *epsd2*")
    ap.add_argument("--out", default=None, help="output directory (default: RUNS)")
    ap.add_argument("--every", type=float, default=0.1, help="tabulate a snapshot every this many s (default 0.1)")
    ap.add_argument("--gransol", default=None, help="gransol binary: adds Figure 2.12 and section 2.4.4's findings")
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument("--seed1-record", default=None, help="a hopper_transient JSON (docs/report/hopper_quick.json) whose "
                    "seed 1 stands in for a model's missing seed-1 directory")
    a = ap.parse_args(argv)
    lines, _ = hopper_report(a.runs, a.out or a.runs, a.every, a.gransol, not a.no_plot, record=a.seed1_record)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
