#!/usr/bin/python3
"""gransol plot DIR: PNG plots of a run directory, and the gridded maps it derives (maps.h5).

Draws: the mass-out curve with its steady trendline (Eq. 3.11, Table 3.9 form; Figure 3.7), the
velocity along the flow direction (Figure 2.12 form), and maps on a grid of 3.7 mm cells in the
plane (Figures 3.8-3.12 forms) of free-surface velocity magnitude, volume fraction (Eq. 3.13),
bed-averaged velocity, non-dimensional bed thickness (Eq. 3.14), mass flux (Eq. 3.12) and
temperature, averaged over the snapshots of the second half of the run (or --from T). Uses Debian's
python3-matplotlib, python3-h5py and python3-numpy.
"""
import argparse, csv, glob, json, os, sys
import numpy as np
import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read_case_frame(d):
    # The plane normal: the axis along which gravity has its largest negative component, unless
    # the run is in the z-normal plane frame. x is always down the slope.
    import tomllib  # the run's case.toml is the resolved case, arrays one value per line
    with open(os.path.join(d, "case.toml"), "rb") as fh:
        dom = tomllib.load(fh).get("domain", {})
    normal = 2
    if "gravity_m_s2" in dom:
        g = [float(v) for v in dom["gravity_m_s2"]]
        normal = int(np.argmin(g[1:]) + 1) if g[1] < g[2] else 2
        if abs(g[1]) > abs(g[2]):
            normal = 1
    return normal


def mass_out(d, ax):
    rows = list(csv.DictReader(open(os.path.join(d, "mass_out.csv"))))
    if not rows:
        ax.text(0.5, 0.5, "no particle left through an outlet", ha="center", transform=ax.transAxes)
        return None
    t = np.array([float(r["t_s"]) for r in rows])
    m = np.cumsum([float(r["mass_kg"]) for r in rows]) * 1e3
    ax.plot(t, m, label="model")
    fit = None
    if len(t) > 10:
        sel = t >= t[0] + 0.5 * (t[-1] - t[0])
        b1, b0 = np.polyfit(t[sel], m[sel], 1)
        ax.plot(t[sel], b1 * t[sel] + b0, "k--", label=f"trend: {b1:.3g} g/s, {b0:.3g} g")
        fit = (b1, b0)
    ax.set_xlabel("t, s")
    ax.set_ylabel("mass out, g")
    ax.legend()
    return fit


def snapshots(d, t_from):
    out = []
    for f in sorted(glob.glob(os.path.join(d, "snapshots", "snap_*.h5"))):
        with h5py.File(f, "r") as h:
            t = float(h.attrs["time_s"])
            if t < t_from:
                continue
            out.append({k: h[k][()] for k in h.keys()} | {"t": t})
    return out


def domain_across(d, lateral):
    import re
    text = open(os.path.join(d, "case.toml")).read()
    lo = re.search(r"lo_m\s*=\s*\[([^\]]*)\]", text)
    hi = re.search(r"hi_m\s*=\s*\[([^\]]*)\]", text)
    if not lo or not hi:
        return None
    return float(lo.group(1).split(",")[lateral]), float(hi.group(1).split(",")[lateral])


def maps(snaps, normal, cell=3.7e-3, rho=3270.0, across=None):
    lateral = 2 if normal == 1 else 1
    xs = np.concatenate([s["position"][:, 0] for s in snaps])
    zs = np.concatenate([s["position"][:, lateral] for s in snaps])
    if xs.size == 0:
        return None
    x0, x1, z0, z1 = xs.min(), xs.max(), zs.min(), zs.max()
    if across is not None:
        z0, z1 = max(across[0], z0 - cell), min(across[1], z1 + cell)
    nx, nz = max(1, int((x1 - x0) / cell) + 1), max(1, int(np.ceil((z1 - z0) / cell)))
    # Cells across are clipped to the domain: the last row may be narrower than 3.7 mm.
    width = np.array([min(cell, z1 - (z0 + j * cell)) for j in range(nz)])[:, None]
    acc = {k: np.zeros((nz, nx)) for k in ("phi", "v_bed", "v_surf", "h", "flux", "T", "n", "nsurf")}
    base = min(s["position"][:, normal].min() - s["radius"].max() for s in snaps)
    for s in snaps:
        p, r, v = s["position"], s["radius"], s["velocity"]
        vm = np.linalg.norm(v, axis=1)
        ix = np.clip(((p[:, 0] - x0) / cell).astype(int), 0, nx - 1)
        iz = np.clip(((p[:, lateral] - z0) / cell).astype(int), 0, nz - 1)
        height = p[:, normal] + r - base
        hmax = np.zeros((nz, nx))
        np.maximum.at(hmax, (iz, ix), height)
        vol = np.zeros((nz, nx)); np.add.at(vol, (iz, ix), 4 / 3 * np.pi * r ** 3)
        vs = np.zeros((nz, nx)); np.add.at(vs, (iz, ix), vm)
        cnt = np.zeros((nz, nx)); np.add.at(cnt, (iz, ix), 1)
        Ts = np.zeros((nz, nx)); np.add.at(Ts, (iz, ix), s.get("temperature", np.zeros_like(r)))
        # Free surface: particles within one diameter of the cell's top
        surf = height >= hmax[iz, ix] - 2 * r
        vsurf = np.zeros((nz, nx)); np.add.at(vsurf, (iz, ix), vm * surf)
        ns = np.zeros((nz, nx)); np.add.at(ns, (iz, ix), surf)
        with np.errstate(invalid="ignore", divide="ignore"):
            phi = np.where(hmax > 0, vol / (cell * width * np.maximum(hmax, 1e-12)), 0)  # Eq. 3.13 over the bed
            vb = np.where(cnt > 0, vs / np.maximum(cnt, 1), 0)
        acc["phi"] += phi; acc["v_bed"] += vb; acc["h"] += hmax; acc["flux"] += phi * rho * vb  # Eq. 3.12
        acc["v_surf"] += vsurf; acc["nsurf"] += ns; acc["T"] += Ts; acc["n"] += cnt
    k = len(snaps)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = {
            "volume_fraction": acc["phi"] / k,
            "bed_velocity_m_s": acc["v_bed"] / k,
            "surface_velocity_m_s": np.where(acc["nsurf"] > 0, acc["v_surf"] / np.maximum(acc["nsurf"], 1), np.nan),
            "bed_thickness_nondim": (acc["h"] / k) / max((acc["h"] / k).max(), 1e-12),  # Eq. 3.14
            "mass_flux_kg_m2_s": acc["flux"] / k,
            "temperature_K": np.where(acc["n"] > 0, acc["T"] / np.maximum(acc["n"], 1), np.nan),
        }
    out["extent"] = np.array([x0, x0 + nx * cell, z0, z1])
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--from", dest="t_from", type=float, default=None, help="average snapshots from this time (s)")
    a = ap.parse_args()
    d = a.dir
    os.makedirs(os.path.join(d, "plots"), exist_ok=True)
    fig, ax = plt.subplots(figsize=(6, 4))
    fit = mass_out(d, ax)
    fig.tight_layout(); fig.savefig(os.path.join(d, "plots", "mass_out.png"), dpi=120); plt.close(fig)
    normal = read_case_frame(d)
    allsnaps = sorted(glob.glob(os.path.join(d, "snapshots", "snap_*.h5")))
    if allsnaps:
        with h5py.File(allsnaps[-1], "r") as h:
            t_end = float(h.attrs["time_s"])
        snaps = snapshots(d, a.t_from if a.t_from is not None else 0.5 * t_end)
        if snaps:
            m = maps(snaps, normal, across=domain_across(d, 2 if normal == 1 else 1))
            with h5py.File(os.path.join(d, "maps.h5.tmp"), "w") as h:
                for k, v in m.items():
                    h[k] = v
                h.attrs["cell_m"] = 3.7e-3
                h.attrs["snapshots_averaged"] = len(snaps)
                with h5py.File(allsnaps[-1], "r") as last:  # the run's metadata travels with its maps
                    if "metadata" in last.attrs:
                        h.attrs["metadata"] = last.attrs["metadata"]
            os.replace(os.path.join(d, "maps.h5.tmp"), os.path.join(d, "maps.h5"))
            for k, v in m.items():
                if k == "extent":
                    continue
                fig, ax = plt.subplots(figsize=(8, 2.6))
                im = ax.imshow(v, origin="lower", extent=m["extent"] * 1e3, aspect="auto", cmap="viridis")
                fig.colorbar(im, ax=ax, label=k)
                ax.set_xlabel("x along the plane, mm"); ax.set_ylabel("across, mm")
                fig.tight_layout(); fig.savefig(os.path.join(d, "plots", f"map_{k}.png"), dpi=120); plt.close(fig)
            # Velocity along the plane: free-surface velocity per 5 mm section (Appendix A.4 averaging)
            fig, ax = plt.subplots(figsize=(6, 4))
            x = np.concatenate([s["position"][:, 0] for s in snaps])
            v = np.concatenate([np.linalg.norm(s["velocity"], axis=1) for s in snaps])
            edges = np.arange(x.min(), x.max() + 5e-3, 5e-3)
            idx = np.digitize(x, edges)
            vm = [v[idx == i].mean() if np.any(idx == i) else np.nan for i in range(1, len(edges))]
            ax.plot(0.5 * (edges[1:] + edges[:-1]) * 1e3, vm, "o-")
            ax.set_xlabel("x, mm"); ax.set_ylabel("mean velocity, m/s")
            fig.tight_layout(); fig.savefig(os.path.join(d, "plots", "velocity_along_plane.png"), dpi=120); plt.close(fig)
    ts = os.path.join(d, "timeseries.csv")
    if os.path.exists(ts):
        rows = list(csv.DictReader(open(ts)))
        t = [float(r["t_s"]) for r in rows]
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(t, [float(r["kinetic_energy_J"]) for r in rows], label="kinetic")
        ax.plot(t, [float(r["rotational_energy_J"]) for r in rows], label="rotational")
        ax.set_xlabel("t, s"); ax.set_ylabel("energy, J"); ax.legend()
        fig.tight_layout(); fig.savefig(os.path.join(d, "plots", "energy.png"), dpi=120); plt.close(fig)
    print(json.dumps({"plots": sorted(os.listdir(os.path.join(d, "plots"))), "trend_g_s": fit[0] if fit else None}))


if __name__ == "__main__":
    main()
