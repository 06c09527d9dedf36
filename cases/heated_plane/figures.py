#!/usr/bin/python3
"""Figures of the quick heated-plane study (run_quick.py OUT first): one set per case, in docs/figures.

Per case (hot_particles, heated_strip, irradiated), the two-way, one-way and off (fixed-temperature)
runs side by side:
  1. mass-out curves m(t) for the modelled 5 mm strip, as Figure 3.7 draws them, with t_s marked
     (heated_report.json: the first 40 ms bin after which the rate stays within 15% of the
     second-half mean and its linear trend over the rest of the run below 5%);
  2. the flow along the plane over the steady window (snapshots after t_s): bed-averaged velocity
     u(x), free-surface velocity and bed height (the quick strip is 5 mm wide, about one 3.7 mm cell of
     the thesis grid, so the maps of Figures 3.8-3.12 reduce to profiles along x);
  3. temperature: bulk T(x) along the plane and T through the depth (one-diameter layers);
     for the heated strip also q''(x) and h(x).
Usage: figures.py OUT_DIR [--docs docs/figures] [--suffix _1p2s]  (cases without runs in OUT_DIR are skipped)
"""
import argparse, csv, glob, json, os
import numpy as np
import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--docs", default=os.path.join(ROOT, "docs", "figures"))
ap.add_argument("--suffix", default="", help="appended to the figure names (e.g. _1p2s for the 1.2 s study)")
a = ap.parse_args()
BIN = 0.0037  # m, the thesis's map cell (section 3.4)
COUPLINGS = (("twoway", "two-way", "C3"), ("oneway", "one-way", "C0"), ("off", "off (fixed T)", "k"))


def load(run):
    d = os.path.join(a.out, run)
    rows = list(csv.DictReader(open(os.path.join(d, "mass_out.csv"))))
    t = np.array([float(r["t_s"]) for r in rows]); m = np.array([float(r["mass_kg"]) for r in rows])
    rep = json.load(open(os.path.join(d, "heated_report.json"))) if os.path.exists(os.path.join(d, "heated_report.json")) else {}
    ts = rep.get("t_steady_s")
    snaps = sorted(glob.glob(os.path.join(d, "snapshots", "snap_*.h5")))
    S = []
    for f in snaps:
        with h5py.File(f, "r") as h:
            if float(h.attrs["time_s"]) < (ts if ts is not None else 0.4) - 1e-9:
                continue
            S.append({k: h[k][()] for k in ("position", "velocity", "radius", "mass", "temperature")})
    return t, m, rep, S


def profiles(S):
    x = np.concatenate([s["position"][:, 0] for s in S]); z = np.concatenate([s["position"][:, 2] for s in S])
    u = np.concatenate([s["velocity"][:, 0] for s in S]); r = np.concatenate([s["radius"] for s in S])
    mm = np.concatenate([s["mass"] for s in S]); T = np.concatenate([s["temperature"] for s in S])
    edges = np.arange(0.0, 0.05 + 1e-9, BIN); xc = 0.5 * (edges[1:] + edges[:-1])
    ub, us, hb, Tb = [], [], [], []
    for i in range(len(xc)):
        s = (x >= edges[i]) & (x < edges[i + 1])
        if s.sum() < 5:
            ub.append(np.nan); us.append(np.nan); hb.append(np.nan); Tb.append(np.nan); continue
        top = np.percentile(z[s] + r[s], 98)
        surf = s & (z + r > top - 2 * r.mean())
        ub.append(float((mm[s] * u[s]).sum() / mm[s].sum())); us.append(float(u[surf].mean()))
        hb.append(float(top)); Tb.append(float((mm[s] * T[s]).sum() / mm[s].sum()))
    dz = 2 * r.mean(); lay = np.floor(z / dz).astype(int)
    Tz = [(k * dz + 0.5 * dz, float(T[lay == k].mean())) for k in range(lay.max() + 1) if (lay == k).sum() > 5]
    return xc, np.array(ub), np.array(us), np.array(hb), np.array(Tb), np.array(Tz)


os.makedirs(a.docs, exist_ok=True)
for case in ("hot_particles", "heated_strip", "irradiated"):
    if not os.path.exists(os.path.join(a.out, f"{case}_twoway", "mass_out.csv")):
        continue
    fig, ax = plt.subplots(2, 3, figsize=(14, 7))
    for key, label, col in COUPLINGS:
        run = f"{case}_{key}"
        if not os.path.exists(os.path.join(a.out, run, "mass_out.csv")):
            continue
        t, m, rep, S = load(run)
        ax[0, 0].plot(t, np.cumsum(m) * 1e3, color=col, label=label, lw=1.2)
        if rep.get("t_steady_s") is not None:
            ax[0, 0].axvline(rep["t_steady_s"], color=col, ls=":", lw=0.8)
        if not S:
            continue
        xc, ub, us, hb, Tb, Tz = profiles(S)
        ax[0, 1].plot(xc * 1e3, ub, "o-", color=col, label=f"{label}, bed mean")
        ax[0, 1].plot(xc * 1e3, us, "s--", color=col, ms=3, label=f"{label}, free surface")
        ax[0, 2].plot(xc * 1e3, hb * 1e3, "o-", color=col, label=label)
        if key != "off":
            ax[1, 0].plot(xc * 1e3, Tb, "o-", color=col, label=label)
            ax[1, 1].plot(Tz[:, 1], Tz[:, 0] * 1e3, "o-", color=col, label=label)
            if case == "heated_strip" and rep.get("q_wall_W_m2"):
                xr = np.array(rep["x_m"]) * 1e3
                ax[1, 2].plot(xr, np.array(rep["q_wall_W_m2"]) / 1e3, "o-", color=col, label=f"{label}: q''")
    ax[0, 0].set_xlabel("t, s"); ax[0, 0].set_ylabel("mass out (5 mm strip), g"); ax[0, 0].set_title("mass-out curve (dotted: t_s)")
    ax[0, 1].set_xlabel("x, mm"); ax[0, 1].set_ylabel("u_x, m/s"); ax[0, 1].set_title("velocity along the plane (steady window)")
    ax[0, 2].set_xlabel("x, mm"); ax[0, 2].set_ylabel("bed height, mm"); ax[0, 2].set_title("bed height (98th pct of z + r)")
    ax[1, 0].set_xlabel("x, mm"); ax[1, 0].set_ylabel("bulk T, K"); ax[1, 0].set_title("mass-mean temperature along the plane")
    ax[1, 1].set_xlabel("T, K"); ax[1, 1].set_ylabel("height above the plane, mm"); ax[1, 1].set_title("temperature through the depth")
    if case == "heated_strip":
        ax[1, 2].set_xlabel("x, mm"); ax[1, 2].set_ylabel("wall heat flux, kW/m2"); ax[1, 2].set_title("q''(x) (strip 15-35 mm)")
    else:
        ax[1, 2].axis("off")
    for x_ in ax.flat:
        if x_.lines:
            x_.legend(fontsize=7)
    fig.suptitle(f"heated plane, quick: {case.replace('_', ' ')}" + (f" ({a.suffix.strip('_').replace('p', '.')})" if a.suffix else ""))
    fig.tight_layout()
    fig.savefig(os.path.join(a.docs, f"heated_{case}_quick{a.suffix}.png"), dpi=110)
    plt.close(fig)
    print("wrote", os.path.join(a.docs, f"heated_{case}_quick{a.suffix}.png"))
