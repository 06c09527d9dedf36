#!/usr/bin/python3
"""Designer's report of a heated-plane run (cases/heated_plane): writes heated_report.json and PNGs.

- outlet mixing-cup temperature T_mc = sum(m T) / sum(m) over mass_out.csv, and its mass-weighted spread;
- particle temperature along the plane (5 mm bins) and through the bed depth (one-diameter layers);
- wall heat flux q''(x) = (heat into particles from the wall in the bin) / (bin length x strip width),
  h(x) = q'' / (T_wall - T_bulk(x)), T_bulk the mass-mean bed temperature of the bin, and the
  Nusselt number Nu = h d / k_bed against the Peclet number Pe = U L / alpha of the flow, beside
  the Sullivan-Sabersky correlation for a plate under a flowing granular layer
  (Sullivan & Sabersky, Int. J. Heat Mass Transf. 18 (1975) 97): 1/h = chi d / (2 k_g) + 1/h_bed,
  h_bed = (2/sqrt(pi)) sqrt(k rho c_p U / L), with chi = 0.085 (their fitted wall-gap parameter);
- the energy balance (heat by path from summary.json).
- steady state: t_s where the outlet rate (40 ms bins) first stays within 15% of its final-half mean and its
  linear trend over the rest of the run stays below 5% (without the trend test a flow still rising 8% passed), the steady
  mass flow (trendline of Eq. 3.11 after t_s; kg/s for the modelled strip), and the mixing-cup
  outlet temperature over the steady window only.
Usage: heated_report.py RUN_DIR [--wall-T K] [--strip x0 x1] [--from T]
"""
import argparse, csv, glob, json, os
import numpy as np
import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

ap = argparse.ArgumentParser()
ap.add_argument("dir")
ap.add_argument("--wall-T", type=float, default=1073.15)
ap.add_argument("--strip", type=float, nargs=2, default=[0.015, 0.035])
ap.add_argument("--from", dest="t_from", type=float, default=None, help="start of the steady window, s (default: t_s)")
ap.add_argument("--trend", type=float, default=0.05, help="steady: the rate's linear trend over the rest of the run below this fraction")
ap.add_argument("--width", type=float, default=0.005, help="strip width across the flow, m")
a = ap.parse_args()
d = a.dir
rep = {}
rows = list(csv.DictReader(open(os.path.join(d, "mass_out.csv"))))
if rows:
    m = np.array([float(r["mass_kg"]) for r in rows]); T = np.array([float(r["temperature_K"]) for r in rows])
    rep["outlet_mixing_cup_T_K"] = float((m * T).sum() / m.sum())
    rep["outlet_T_spread_K"] = float(np.sqrt((m * (T - rep["outlet_mixing_cup_T_K"]) ** 2).sum() / m.sum()))
    rep["outlet_mass_kg"] = float(m.sum())
    t = np.array([float(r["t_s"]) for r in rows])
    t_end = json.load(open(os.path.join(d, "summary.json")))["observables"]["t_end_s"]
    # Outlet rate in 40 ms bins. t_s: the start of the first bin after which (a) every bin stays
    # within 15% of the mean rate of the second half of the run (a single 40 ms bin holds ~400
    # particles, so its Poisson scatter alone is ~5%) and (b) the linear trend of the rate over the
    # rest of the run changes it by less than TREND (5%). Criterion (a) alone (sessions 2-3) passed
    # the one-way strip run as steady at 0.48 s while its rate rose another 8% between 0.8 and
    # 1.2 s (runs extended by restart); with (b) that run settles at 0.76 s.
    bw = 0.04
    bins = np.arange(0.0, t_end + 1e-9, bw)
    rate = np.histogram(t, bins=bins, weights=m)[0] / bw
    half = rate[len(rate) // 2:].mean()
    ts = None
    for k in range(len(rate) - 3):
        tc = 0.5 * (bins[k:-1] + bins[k + 1:])
        trend = abs(np.polyfit(tc, rate[k:], 1)[0]) * (t_end - bins[k]) / max(rate[k:].mean(), 1e-30)
        if half > 0 and np.all(np.abs(rate[k:] - half) <= 0.15 * half) and trend <= a.trend:
            ts = bins[k]; break
    rep["t_steady_s"] = float(ts) if ts is not None else None
    t0 = a.t_from if a.t_from is not None else (ts if ts is not None else 0.5 * t_end)
    sel = t >= t0
    rep["steady_window_s"] = [float(t0), float(t_end)]
    if sel.sum() > 10:
        cm = np.cumsum(m)
        b1, b0 = np.polyfit(t[sel], cm[sel], 1)
        rep["steady_mass_flow_kg_s"] = float(b1)
        rep["beta0_kg"] = float(b0)
        rep["outlet_mixing_cup_T_steady_K"] = float((m[sel] * T[sel]).sum() / m[sel].sum())
        rep["outlet_T_spread_steady_K"] = float(np.sqrt((m[sel] * (T[sel] - rep["outlet_mixing_cup_T_steady_K"]) ** 2).sum() / m[sel].sum()))
snaps = sorted(glob.glob(os.path.join(d, "snapshots", "snap_*.h5")))
S = []
for f in snaps[len(snaps) // 2:]:
    with h5py.File(f, "r") as h:
        S.append({k: h[k][()] for k in ("position", "velocity", "mass", "radius", "temperature")} |
                 {"q_wall": h["heat_flow_wall"][()] if "heat_flow_wall" in h else None})
if S:
    x = np.concatenate([s["position"][:, 0] for s in S]); z = np.concatenate([s["position"][:, 2] for s in S])
    m = np.concatenate([s["mass"] for s in S]); T = np.concatenate([s["temperature"] for s in S])
    u = np.concatenate([s["velocity"][:, 0] for s in S])
    qw = np.concatenate([s["q_wall"] for s in S]) if S[0]["q_wall"] is not None else np.zeros_like(x)
    edges = np.arange(0.0, x.max() + 0.005, 0.005); xc = 0.5 * (edges[1:] + edges[:-1])
    idx = np.digitize(x, edges) - 1
    Tb, qpp, h = [], [], []
    for i in range(len(xc)):
        s = idx == i
        if not s.any():
            Tb.append(np.nan); qpp.append(np.nan); h.append(np.nan); continue
        Tb.append(float((m[s] * T[s]).sum() / m[s].sum()))
        q = qw[s].sum() / len(S) / (0.005 * a.width)
        qpp.append(float(q))
        h.append(float(q / (a.wall_T - Tb[-1])) if a.strip[0] <= xc[i] <= a.strip[1] else np.nan)
    rep["x_m"] = xc.tolist(); rep["T_bulk_K"] = Tb; rep["q_wall_W_m2"] = qpp; rep["h_W_m2K"] = h
    dz = 2 * np.concatenate([s["radius"] for s in S]).mean()
    layers = np.floor(z / dz).astype(int)
    rep["T_by_layer_K"] = [float(T[layers == k].mean()) for k in range(layers.max() + 1) if (layers == k).any()]
    # Nu-Pe beside Sullivan-Sabersky in the strip
    U = float(np.mean(u[(x >= a.strip[0]) & (x <= a.strip[1])])) if ((x >= a.strip[0]) & (x <= a.strip[1])).any() else np.nan
    k_bed, rho_b, cp, kg, dp, chi = 0.3, 0.6 * 3270.0, 1000.0, 0.05, 4.2e-4, 0.085  # bed values: assumptions, see docs
    L = a.strip[1] - a.strip[0]
    h_bed = 2 / np.sqrt(np.pi) * np.sqrt(k_bed * rho_b * cp * U / L)
    h_ss = 1 / (chi * dp / (2 * kg) + 1 / h_bed)
    rep["U_strip_m_s"] = U
    rep["Pe"] = float(U * L / (k_bed / (rho_b * cp)))
    hs = [v for v in h if v == v]
    rep["h_mean_strip_W_m2K"] = float(np.mean(hs)) if hs else None
    rep["Nu_model"] = rep["h_mean_strip_W_m2K"] * L / k_bed if hs else None
    rep["h_sullivan_sabersky_W_m2K"] = float(h_ss)
    rep["Nu_sullivan_sabersky"] = float(h_ss * L / k_bed)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    ax[0].plot(xc * 1e3, Tb, "o-"); ax[0].set_xlabel("x, mm"); ax[0].set_ylabel("bulk T, K")
    ax[1].plot(xc * 1e3, np.array(qpp) / 1e3, "s-"); ax[1].set_xlabel("x, mm"); ax[1].set_ylabel("q'' wall, kW/m2")
    fig.tight_layout(); os.makedirs(os.path.join(d, "plots"), exist_ok=True)
    fig.savefig(os.path.join(d, "plots", "heated_plane.png"), dpi=120)
summ = json.load(open(os.path.join(d, "summary.json")))["observables"]
rep["heat_by_path_J"] = {k: v for k, v in summ.items() if k.startswith("heat_")}
for k in ("thermal_closure_rel", "thermal_enthalpy_in_J", "thermal_enthalpy_out_J"):
    if k in summ:
        rep[k] = summ[k]
json.dump(rep, open(os.path.join(d, "heated_report.json"), "w"), indent=1)
print(json.dumps({k: v for k, v in rep.items() if not isinstance(v, list)}, indent=1))
