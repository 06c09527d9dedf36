#!/usr/bin/python3
"""Writes the Chapter 2 hopper-release study (thesis sections 2.3-2.4): CDT against EPSD2 rolling
friction for the 30 degree resin hopper over the 27.3 degree alumina plane, Table 2.1 geometry,
Table 2.9 properties, the d_eff lognormal of Table 2.4, 187,890 particles poured at phi = 0.5 with
no velocity, observed as free-surface velocity along L_p (Figure 2.12) and mass out.

Frame (as cases/sensitivity and analysis/observables): x down the slope from the hopper's gate,
y across the strip, z normal to the plane (plane at z = 0); gravity from domain.incline_deg.

Figure 2.5, which draws the hopper, is not in the text; Table 2.1's dimensions leave its shape
open. What the cases assume, listed in docs/cases/hopper.md:
- the hopper sits on the first L_plane,total - L_flow = 65.0 mm of the plane (Chapter 3's
  L1 = 65.1 mm is the same length), so its floor is the alumina plane itself;
- its gate is a resin plate 1 mm thick, from x = 0, whose lower edge stands h_gap = 3.5 mm above
  the plane and whose top is at h_out = 76.2 mm; particles leave through the gap;
- its back wall is a resin plate from the plane at x = -65.0 mm, leaning back by theta_hopper =
  30 degrees from the plane normal, up to h_out;
- the model strip is the 8 mm centre strip of section 2.3.3, bounded across by
  frictionless walls (there: particle-particle e, no friction);
- the fill is the box x in [-65.0, 0] mm, z from the plane up to the height that holds 187,890
  spheres of the Table 2.4 d_eff at phi = 0.5 (section 2.3.3);
- the plane ends at L_flow = 246.4 mm past the gate, where particles leave (the outlet).
Unused (they describe the 80 mm experimental hopper outside the strip, or need Figure 2.5):
b_in, b_out = w_out, h_bot, h_in, w_gap, w_in, delta_in, delta_out.

Fidelities: full = the thesis's model (8 mm strip, real E, 5 s); quick = a 2 mm strip (4.7 mean
diameters, the frictionless side walls kept), E / 1e4 with the resin walls stiffened 100x (below),
5 s. Neither runs in 10 minutes here:
`gransol info` prices both (docs/cases/hopper.md).
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))

# Table 2.1 (m, degrees)
L_PLANE_TOTAL, L_FLOW = 0.3114, 0.2464
H_GAP, H_OUT = 0.0035, 0.0762
THETA_HOPPER, THETA_PLANE = 30.0, 27.3
L_HOPPER = L_PLANE_TOTAL - L_FLOW            # 65.0 mm
T_LAST_FIGURE = 5.0                          # s: Figure 2.12's last time
SNAPSHOT_DT = 0.01                           # s: Appendix A.4 averages the model at t - dt, t, t + dt
# Run past t + dt by half a snapshot, so the 5.01 s snapshot exists and the run's final one (5.015 s)
# stays outside the +-0.011 s averaging window of `gransol surface-velocity`.
DURATION = T_LAST_FIGURE + 1.5 * SNAPSHOT_DT
T_GATE = 0.001                                # gate plate thickness, m (assumed: Table 2.1 gives none for it)
N_THESIS = 187890                             # section 2.3.3
PHI_FILL = 0.5                                # section 2.3.3
# Table 2.4, d_eff: ln(d / 1 um) ~ N(6.04, 0.14^2), drawn truncated at exp(phi + 4 omega)
# (dem/insertion.cpp). E[d^3] of the truncated draw, by quadrature.
LN_MEAN, LN_SIGMA = 6.04, 0.14


def mean_sphere_volume():
    n, s, w = 4000, 0.0, 0.0
    for k in range(n):
        u = -8.0 + (4.0 + 8.0) * (k + 0.5) / n       # standard normal from -8 to the 4-sigma cut
        pdf = math.exp(-0.5 * u * u)
        d = 1e-6 * math.exp(LN_MEAN + LN_SIGMA * u)
        s += pdf * math.pi / 6 * d ** 3
        w += pdf
    return s / w


def write(fid, rolling):
    quick = fid == "quick"
    W = 0.002 if quick else 0.008             # strip width across the plane, m
    n_fill = N_THESIS * W / 0.008              # the quick strip holds its share
    H_fill = n_fill * mean_sphere_volume() / PHI_FILL / (L_HOPPER * W)
    tan_h = math.tan(math.radians(THETA_HOPPER))
    back_len = H_OUT / math.cos(math.radians(THETA_HOPPER))
    bx = -math.sin(math.radians(THETA_HOPPER)) * back_len
    bz = math.cos(math.radians(THETA_HOPPER)) * back_len
    x_lo = -L_HOPPER - H_OUT * tan_h - 0.005
    E_scale = 1e-4 if quick else 1.0
    dt = 1.5e-6 if quick else 1.5e-8
    L = [f"# Chapter 2 hopper release, {fid} fidelity, {rolling.upper()} rolling friction (thesis sections 2.3-2.4).",
         "# Written by make_cases.py; regenerate rather than edit. Tables cited inline; the hopper's shape is an",
         "# assumption (Figure 2.5 is not in the text): see make_cases.py and docs/cases/hopper.md.",
         "[run]", f'name = "hopper_{fid}_{rolling}"', f"duration_s = {DURATION:g}            # Figure 2.12's last time, 5 s, and its t + dt snapshot (5.01 s) for the Appendix A.4 average",
         f"dt_s = {dt:g}", "seed = 1",
         f"particles_estimate = {round(n_fill)}",
         f'particles_estimate_source = "the fill: {N_THESIS} particles (section 2.3.3) x strip width / 8 mm; it only drains"',
         "", "[output]", "timeseries_interval_s = 0.01",
         f"snapshot_interval_s = {SNAPSHOT_DT:g}            # Appendix A.4 averages the model at t - dt, t, t + dt",
         "checkpoint_interval_s = 0.5", f"mass_flow_scale = {0.0508 / W:.4f}   # to the 50.8 mm inlet width b_in (Table 2.1)",
         "", "[materials]", f"E_scale = {E_scale:g}" + ("                  # quick: E / 1e4" if quick else ""),
         "", "[materials.define.symmetry]", "E_Pa = 360e9                        # frictionless side walls with the alumina's stiffness",
         "nu = 0.25", "density_kg_m3 = 3900.0",
         '[materials.pair."carbobead_cp_rt:symmetry"]',
         "e = 0.52                            # particle-particle e (Table 2.9): collisions at the boundary, no shear",
         "mu_s = 0.0", "mu_r = 0.0"]
    # The quick form's resin: E / 1e4 takes the resin (2.8 GPa, Table 2.9) to 0.28 MPa, and the
    # hopper's head then pressed the fill into the gate by 5.2% of a radius at t = 5.4 ms, past the
    # 5% alarm (the first quick run, session 14); stiffened 10x it still reached 3.0% by 0.02 s.
    # Stiffened 100x, the particle-resin contact (E* = 1.34e7 Pa after E / 1e4) is about as stiff
    # as the particle-alumina one (1.43e7 Pa), so the time step stays set by contacts the case
    # already has. Table 2.3 finds E moving the velocity by under 1.2% (section 2.3.3); the
    # reduction is listed in docs/cases/hopper.md.
    resin = "resin"
    if quick:
        resin = "resin_quick"
        L += ["", "[materials.define.resin_quick]",
              "E_Pa = 2.80e11                      # 100 x the resin's 2.80 GPa (Table 2.9): see make_cases.py",
              "nu = 0.38                           # Table 2.9", "density_kg_m3 = 1200.0",
              '[materials.pair."carbobead_cp_rt:resin_quick"]',
              "e = 0.70                            # Table 2.9, particle-hopper", "mu_s = 0.80", "mu_r = 0.40"]
    L += ["", "[contact]", f'rolling = "{rolling}"                  # section 2.4.4: CDT against EPSD2',
         "skin_m = 235.6e-6                   # Chapter 3's skin (section 3.3.1); Chapter 2 gives none",
         "", "[domain]", f"lo_m = [{x_lo:.4f}, 0.0, -0.002]", f"hi_m = [{L_FLOW + 0.005:.4f}, {W}, {H_OUT + 0.005:.4f}]",
         "periodic = [false, false, false]", f"incline_deg = {THETA_PLANE}                 # Table 2.1",
         "", "[[wall]]", 'name = "plane"', 'type = "rectangle"', 'material = "alumina_rt"       # Table 2.9',
         f"corner_m = [{-L_HOPPER:.4f}, 0.0, 0.0]", "# normal = edge1 x edge2 = +z",
         f"edge1_m = [{L_PLANE_TOTAL:.4f}, 0.0, 0.0]", f"edge2_m = [0.0, {W}, 0.0]",
         "", "[[wall]]", 'name = "side_y0"', 'type = "plane"', 'material = "symmetry"',
         "origin_m = [0.0, 0.0, 0.0]", "normal = [0.0, 1.0, 0.0]",
         "", "[[wall]]", 'name = "side_yW"', 'type = "plane"', 'material = "symmetry"',
         f"origin_m = [0.0, {W}, 0.0]", "normal = [0.0, -1.0, 0.0]",
         "", "[[wall]]", 'name = "hopper_back"', 'type = "rectangle"', f'material = "{resin}"             # Table 2.9',
         f"corner_m = [{-L_HOPPER:.4f}, 0.0, 0.0]",
         f"# leaning back theta_hopper = {THETA_HOPPER} degrees from the plane normal; normal = edge1 x edge2 = (cos, 0, sin), into the hopper",
         f"edge1_m = [0.0, {W}, 0.0]", f"edge2_m = [{bx:.5f}, 0.0, {bz:.5f}]",
         "", "[[wall]]", 'name = "hopper_gate_inside"', 'type = "rectangle"', f'material = "{resin}"',
         f"corner_m = [0.0, 0.0, {H_GAP}]", "# normal -x, facing the hopper; the gap under it is h_gap (Table 2.1)",
         f"edge1_m = [0.0, 0.0, {H_OUT - H_GAP:.4f}]", f"edge2_m = [0.0, {W}, 0.0]",
         "", "[[wall]]", 'name = "hopper_gate_outside"', 'type = "rectangle"', f'material = "{resin}"',
         f"corner_m = [{T_GATE}, 0.0, {H_GAP}]", f"# normal +x, facing the plane downstream (walls are one-sided; the gate is {T_GATE * 1e3:g} mm thick, assumed)",
         f"edge1_m = [0.0, {W}, 0.0]", f"edge2_m = [0.0, 0.0, {H_OUT - H_GAP:.4f}]",
         "", "[[wall]]", 'name = "hopper_gate_lip"', 'type = "rectangle"', f'material = "{resin}"',
         f"corner_m = [0.0, 0.0, {H_GAP}]", "# the gate's lower edge, normal -z, over the particles leaving through the gap",
         f"edge1_m = [0.0, {W}, 0.0]", f"edge2_m = [{T_GATE}, 0.0, 0.0]",
         "", "[[insert]]", 'name = "hopper_fill"                # section 2.3.3: phi 0.5, no initial velocity',
         f"lo_m = [{-L_HOPPER:.4f}, 0.0, 0.0]", f"hi_m = [0.0, {W}, {H_fill:.5f}]",
         f"phi = {PHI_FILL}", "velocity_m_s = [0.0, 0.0, 0.0]", 'material = "carbobead_cp_rt"',
         'distribution = "table2_4_deff"       # Table 2.4 d_eff lognormal',
         "", "[[outlet]]", f"origin_m = [{L_FLOW}, 0.0, 0.0]           # the plane's end, L_flow past the gate", "normal = [1.0, 0.0, 0.0]"]
    with open(os.path.join(HERE, f"{fid}_{rolling}.toml"), "w") as f:
        f.write("\n".join(L) + "\n")


if __name__ == "__main__":
    for fid in ("quick", "full"):
        for rolling in ("cdt", "epsd2"):
            write(fid, rolling)
