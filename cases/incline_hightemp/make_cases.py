#!/usr/bin/env python3
"""Writes the Chapter 3 high-temperature inclined-plane cases (thesis sections 3.3-3.4).

Geometry as reconstructed from Tables 3.6-3.7 (see docs/cases/incline_hightemp.md): plane frame
with x down the 27.3 degree slope, y normal to the plane (plane surface at y = 0.0470 m, the base
of insertion regions 3 and 6), z across the width. The symmetry plane A is at z = 0.0398 m (the
inner edge of every insertion region, so the inlet half-width is 25.4 mm = b_in / 2 of Table 2.1);
the alumina side wall B is at z = 0.0398 - W = -0.0002 m (W = 40.0 mm, Table 3.6). The resin inlet
planes bound the inlet channel x < L1 = 65.1 mm at z = 0.0144 m and at x = 0.046 m. The plane ends at
x = L1 + L2 = 0.3114 m (Table 3.6, L_plane,total of Table 2.1), where the outlet removes particles.
"""
import math
import os

T_C = [23, 200, 400, 600, 800]
HERE = os.path.dirname(os.path.abspath(__file__))

# Table 3.7: region, C_min, C_max, velocity x, phi, size mix (Table 3.8 column), periodic?
REGIONS = [
    (1, (0.0500, 0.0486, 0.0144), (0.0520, 0.0504, 0.0398), 0.0762, 0.6, "table3_8_region1", True),
    (2, (0.0480, 0.0479, 0.0144), (0.0500, 0.0491, 0.0398), 0.0492, 0.5, "table3_8_region2", True),
    (3, (0.0460, 0.0470, 0.0144), (0.0480, 0.0479, 0.0398), 0.0180, 0.188, "table3_8_region3", True),
    (4, (0.0520, 0.0491, 0.0144), (0.0651, 0.0509, 0.0398), 0.0762, 0.55, "table3_8_region1", False),
    (5, (0.0490, 0.0479, 0.0144), (0.0651, 0.0491, 0.0398), 0.0492, 0.5, "table3_8_region2", False),
    (6, (0.0470, 0.0470, 0.0144), (0.0651, 0.0479, 0.0398), 0.0180, 0.188, "table3_8_region3", False),
]

# The thesis does not give the insertion period of regions 1-3. It is calibrated once, at 23 C, so
# that the full-width steady mass flow matches the experiment's 12.7 g/s (Table 3.9), and kept for
# every other temperature. Calibrated on the quick strip (session 5): two 1 s trial runs at 23 C
# inserted 0.78 g/s (period 0.03 s) and 0.68 g/s (0.045 s) per strip against the target
# 12.7 g/s x STRIP_W / b_in = 0.794 g/s, so 0.03 s; the steady outflow of the 3 s run is the check
# (docs/cases/incline_hightemp.md). The full cases carry the same period, not calibrated at full
# fidelity (that costs ~7,400 core-hours per run, gransol info).
INSERT_PERIOD_S = 0.03
# The 23 C calibration with LIGGGHTS's CDT torque form (the default since session 20): 0.0415 s
# (scripts/run_series.py CALIBRATED_PERIOD_S). The quick, full and check_wide cases carry it since
# session 25, when every temperature had 3 seeds at it on the strip (and on check_spread, which
# carried it from the start, as check_halfwidth does). 0.03 s (INSERT_PERIOD_S) was the calibration
# with gransol's earlier CDT form (shear_plane): with LIGGGHTS's form it gives 15.5 g/s at 23 C
# (+22%). The warm cases keep 0.03 s: their initial state (states/steady_23C.h5) is a 0.03 s run's.
CALIBRATED_PERIOD_S = 0.0415


# Width of the quick form's periodic strip across the inlet (m): an eighth of the half-width inlet
# w = 25.4 mm (Table 3.6), about 7.5 diameters of the 381-471 um sizes (Table 3.8).
STRIP_W = 0.003175
# check_spread's lane beside the strip's inlet channel: the strip times (40.0 / 25.4 - 1), so the
# flow spreads by the thesis's ratio of half width to inlet half width (Table 3.6).
SPREAD_LANE_W = STRIP_W * (0.0400 / 0.0254 - 1.0)
# Full-width inlet b_in = 50.8 mm (Table 2.1): the strip's mass flow times b_in / strip width is
# the full-width figure compared with Table 3.9's 12.7 g/s (experiment) and 2 x beta_1 (model).


OUTLET_DELETE_WITHIN_S = 150e-6  # s: contact.outlet_delete_within_steps x dt (100 steps of the quick forms)


def fidelity(name):
    if name == "full":
        return dict(E_scale=1.0, dt=2.0e-8, duration=20.0, L2=0.2463, strip=False, period=CALIBRATED_PERIOD_S,
                    note="real stiffness, full plane, 20 s (Table 3.10's t_s up to 15.3 s)")
    # quick: a periodic strip STRIP_W wide cut across the inlet (no side wall B, no symmetry plane
    # A, no lateral spreading beyond L1), E / 1e4, the first 80 mm of the plane, 3 s. E / 1e5 was
    # tried first: overlaps reached 5.3% of a radius at 0.67 s and the run stopped. The reductions
    # are listed in docs/cases/incline_hightemp.md.
    if name == "check_wide":
        # The quick form's check against a less-reduced run (issue 5): the strip twice as wide
        # (6.35 mm, about 15 diameters), everything else as quick. Written for 23 C and 800 C, where
        # the quick strip nearly arrests.
        return dict(E_scale=1e-4, dt=1.5e-6, duration=3.0, L2=0.080, strip=True, strip_w=2 * STRIP_W,
                    period=CALIBRATED_PERIOD_S, note=f"periodic strip {2 * STRIP_W * 1e3:.3f} mm wide (twice the quick strip), E/1e4, first 80 mm of the plane, 3 s")
    if name == "check_stiff":
        # The quick form's other check against a less-reduced run (issue 5): the strip ten times
        # stiffer (E / 1e3), everything else as quick, to 3.5 s so that the 2.5-3.5 s window
        # (800 C steady from about 2.5 s) compares with the strip's seeds and check_wide. Session 6
        # ran this to 1.0 s only, with the shear-plane CDT form. dt 5e-7 s keeps the step near the
        # quick form's fraction of the Rayleigh time (t_R scales as E^-1/2: 17.8% against 16.9%),
        # so the run costs 3x a strip run of the same length.
        return dict(E_scale=1e-3, dt=5.0e-7, duration=3.5, L2=0.080, strip=True, strip_w=STRIP_W,
                    period=CALIBRATED_PERIOD_S, note=f"periodic strip {STRIP_W * 1e3:.3f} mm wide across the inlet, E/1e3 (ten times the quick form), first 80 mm of the plane, 3.5 s")
    if name == "check_halfwidth":
        # The strip against the thesis's own domain (session 22): the half width with side wall B,
        # symmetry plane A, the resin inlet channel to x = L1 and the lateral spreading beyond it
        # (docs/cases/incline_hightemp.md, "Session 22"), with the quick form's other reductions
        # (E/1e4, the first 80 mm of the plane) and 5 s, as the quick strip's steady runs. The
        # strip's inlet is flow-limited at 800 C; this tests whether the spreading beyond the
        # channel, which the strip lacks, is what drains the thesis's inlet faster. About 13x a
        # strip run (gransol info): meant for a bigger machine, at 23 C and 800 C.
        return dict(E_scale=1e-4, dt=1.5e-6, duration=5.0, L2=0.080, strip=False, period=CALIBRATED_PERIOD_S,
                    note="half-width domain of the full case (side wall B, symmetry plane A, spreading beyond the inlet channel), "
                         "E/1e4, first 80 mm of the plane, 5 s")
    if name == "check_spread":
        # The cheap form of check_halfwidth (session 22): the quick strip's 3.175 mm inlet channel,
        # bounded by a side wall to x = L1 as in the thesis, and beyond it a lane that lets
        # the flow spread sideways by the thesis's ratio, half width / inlet half width = 40.0 /
        # 25.4 (Table 3.6), so the lane is 1.825 mm. Every side wall is frictionless (the symmetry
        # material): the thesis's alumina wall B and resin channel wall would add friction, which is
        # not the effect tested here. E/1e4, the first 80 mm of the plane, 3.5 s: the first second of the
        # 800 C steady state (from about 2.5 s) against the quick strip's seeds.
        return dict(E_scale=1e-4, dt=1.5e-6, duration=3.5, L2=0.080, strip=False, spread=True, strip_w=STRIP_W,
                    period=CALIBRATED_PERIOD_S,
                    note=f"inlet channel {STRIP_W * 1e3:.3f} mm wide with a {SPREAD_LANE_W * 1e3:.3f} mm lane to spread into beyond x = L1, "
                         "frictionless long sides, E/1e4, first 80 mm of the plane, 3.5 s")
    if name == "warm":
        # The quick strip warm-started (session 14): from the 23 C strip at steady state (seed 3 at
        # 3.5 s, states/steady_23C.h5) with this temperature's properties, for 1.5 s. Meant as a
        # quicker route to the steady rate; it is not one (the flow needs 0.75 to over 1.5 s to
        # settle from the 23 C state, and at 800 C the inlet jams). Kept as that study and as a
        # tool: docs/cases/incline_hightemp.md, "Session 14: a warm start". It measures no t_s or
        # beta_0: those belong to a start from the empty plane.
        return dict(E_scale=1e-4, dt=1.5e-6, duration=1.5, L2=0.080, strip=True, strip_w=STRIP_W,
                    initial_state="states/steady_23C.h5", period=INSERT_PERIOD_S,
                    note=f"warm start from the 23 C steady strip, periodic strip {STRIP_W * 1e3:.3f} mm wide, E/1e4, first 80 mm of the plane, 1.5 s")
    return dict(E_scale=1e-4, dt=1.5e-6, duration=3.0, L2=0.080, strip=True, strip_w=STRIP_W,
                period=CALIBRATED_PERIOD_S, note=f"periodic strip {STRIP_W * 1e3:.3f} mm wide across the inlet, E/1e4, first 80 mm of the plane, 3 s")


# Table 3.9's beta_0 (g, half width): the steady mass-out line m = beta_1 t + beta_0 lags the inflow,
# so the plane holds about (first fill - beta_0) once steady. gransol info prices the full cases
# with that holdup, not with the first fill alone (which under-prices them about 9x).
BETA0_G = {23: -18.9, 200: -13.3, 400: -14.9, 600: -22.1, 800: -30.4}
RHO = 3270.0           # kg/m3, Carbobead CP (Table 2.6 / section 3.3)
# Number-mean particle mass of the Table 3.8 region 2/5 mix (mass %: 274 um 2.1, 381 um 68.9, 471 um 29.0):
# sum(w) / sum(w / m_i), m_i = RHO pi d_i^3 / 6.
_MIX_2 = [(274e-6, 2.1), (381e-6, 68.9), (471e-6, 29.0)]
M_MEAN_KG = sum(w for _, w in _MIX_2) / sum(w / (RHO * math.pi / 6 * d ** 3) for d, w in _MIX_2)


def first_fill_mass_kg():
    m = 0.0
    for (_, lo, hi, _, phi, _, _) in REGIONS:
        m += phi * RHO * (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
    return m


def inlet_side_wall(name, material, y0, L1):
    """The side wall of the inlet channel, z = 0.0144 m from x = 0.046 m to L1 (the resin plane of
    section 3.3's inlet), as case-file lines; `name` is the quoted name and any comment."""
    return [
        "[[wall]]",
        f"name = {name}",
        'type = "rectangle"',
        f'material = "{material}"',
        f"corner_m = [0.046, {y0}, 0.0144]",
        "# normal = edge1 x edge2 = +z, towards the inlet channel (walls are one-sided)",
        f"edge1_m = [{L1 - 0.046:.4f}, 0.0, 0.0]",
        "edge2_m = [0.0, 0.030, 0.0]",
        "",
    ]


def write(fid, T):
    f = fidelity(fid)
    TK = T + 273.15
    L1, y0 = 0.0651, 0.0470
    x_end = L1 + f["L2"]
    lines = [
        f"# Chapter 3 inclined plane at {T} C, {fid} fidelity ({f['note']}).",
        "# Written by make_cases.py; regenerate rather than edit. Tables cited inline.",
        "[run]",
        f'name = "incline_hightemp_{fid}_{T}C"',
        f"duration_s = {f['duration']}",
        f"dt_s = {f['dt']}",
        "seed = 1",
    ]
    if f.get("initial_state"):
        lines += [f'initial_state_file = "{f["initial_state"]}"   # the 23 C quick strip at 3.5 s (seed 3); one-off regions 4-6 skipped']
    if f["strip"]:
        k = f["strip_w"] / STRIP_W
        lines += [f"particles_estimate = {10500 * k:.0f}",
                  'particles_estimate_source = "measured: the 23 C quick run held 10,400-10,700 particles from 1.5 s on (session 5)'
                  + (f', times the width ratio {k:g}"' if k != 1 else '"')]
    if f.get("spread"):
        k = (STRIP_W + SPREAD_LANE_W) / STRIP_W
        lines += [f"particles_estimate = {10500 * k:.0f}",
                  f'particles_estimate_source = "the quick strip\'s 10,500 (session 5) times the width ratio {k:.3f}: an upper bound"']
    if fid == "check_halfwidth":
        k = 0.0400 / STRIP_W
        lines += [f"particles_estimate = {10500 * k:.0f}",
                  f'particles_estimate_source = "the quick strip\'s 10,500 (session 5) times the half width over the strip width, {k:.1f}: '
                  'an upper bound, since beyond the inlet channel the flow spreads thinner"']
    if fid == "full":
        n_hold = (first_fill_mass_kg() - BETA0_G[T] * 1e-3) / M_MEAN_KG
        lines += [f"particles_estimate = {n_hold:.0f}",
                  f'particles_estimate_source = "first fill {first_fill_mass_kg() * 1e3:.2f} g minus Table 3.9 beta_0 = {BETA0_G[T]} g, over a mean particle mass of {M_MEAN_KG:.4g} kg"']
    lines += [
        "",
        "[output]",
        "timeseries_interval_s = 0.01",
        "snapshot_interval_s = 0.5",
        "checkpoint_interval_s = 0.5",
        f"mass_flow_scale = {(0.0508 / f['strip_w'] if f['strip'] or f.get('spread') else 2.0):.4f}   # to the full width: "
        + ("b_in / inlet channel width (Table 2.1)" if f.get("spread") else
           "b_in / strip width (Table 2.1)" if f["strip"] else "x2 for the symmetry plane, as section 3.4 did"),
        "",
        "[materials]",
        f"temperature_K = {TK:.2f}              # Tables 3.4-3.5 at {T} C",
        f"E_scale = {f['E_scale']}",
        "",
        "[contact]",
        'rolling = "cdt"                     # section 3.2.1: CDT only',
        "skin_m = 235.6e-6                   # section 3.3.1",
        # A particle past the outlet is deleted within 150 us (100 steps at the E/1e4 forms' 1.5 us):
        # every reported run of these cases used it (as `--set`, sessions 8-25). Deleting each at
        # the next step rebuilt the lists at almost every outflow event: 21% of a quick run's time
        # on 2 threads (docs/performance.md, session 26). The deleted sphere is past the plane's
        # end, falling, and touches nothing on the plane.
        f"outlet_delete_within_steps = {max(1, round(OUTLET_DELETE_WITHIN_S / f['dt']))}"
        + "    # within 150 us of crossing, as every reported run (docs/performance.md, sessions 8 and 26)",
    ] + [
        "",
        "[domain]",
    ]
    z0, z1 = (0.0144, 0.0144 + f["strip_w"]) if f["strip"] else (-0.0002, 0.0398)
    if f.get("spread"):
        z0, z1 = 0.0144 - SPREAD_LANE_W, 0.0144 + f["strip_w"]  # wall B's place, the symmetry plane's
        lines += [f"lo_m = [0.040, {y0 - 0.002}, {z0 - 0.001:.6f}]",
                  f"hi_m = [{x_end + 0.01:.4f}, 0.080, {z1 + 0.001:.6f}]"]
    elif f["strip"]:
        lines += [f"lo_m = [0.040, {y0 - 0.002}, {z0}]",
                  f"hi_m = [{x_end + 0.01:.4f}, 0.080, {z1:.5f}]",
                  "periodic = [false, false, true]     # the strip repeats across the width"]
    else:
        lines += [f"lo_m = [0.040, {y0 - 0.002}, -0.002]",
                  f"hi_m = [{x_end + 0.01:.4f}, 0.080, 0.042]"]
    lines += [
        "# plane inclined 27.3 degrees (Table 2.1, section 3.3.2); y is the plane normal:",

        f"gravity_m_s2 = [{9.81 * 0.458649:.6f}, {-9.81 * 0.888617:.6f}, 0.0]",
        "",
        "[[wall]]",
        'name = "plane"',
        'type = "rectangle"',
        'material = "alumina_board"',
        f"corner_m = [0.040, {y0}, {z0}]",
        f"edge1_m = [0.0, 0.0, {z1 - z0:.5f}]",
        f"edge2_m = [{x_end - 0.040 + 0.005:.4f}, 0.0, 0.0]",
        "",
    ]
    # The resin inlet side wall at E/1e4 is 0.28 MPa, 35x softer than the spheres. In the first
    # check_spread try (session 22; a resin side wall along its 3.175 mm channel) the bed pressed a
    # sphere into it by 5.1% of a radius at t = 8 ms, past the 5% alarm, as the hopper's resin walls
    # did (cases/hopper/make_cases.py). check_halfwidth's first 12 ms stay below the alarm with the
    # resin's own stiffness too, so there the 100x stiffening (as the hopper's) is a precaution for
    # its 5 s. The back wall stays the strip's resin, so that the inlet's back matches the strip's.
    side_resin = "resin_quick" if f["E_scale"] < 1.0 else "resin"
    if f.get("spread"):
        # check_spread's channel is 3.175 mm (8 diameters) wide, so a side wall with the resin's mu_s
        # 0.80 would brake it 8x more than the thesis's 25.4 mm channel is braked: frictionless
        # instead, so that the spreading is the one change from the strip.
        side_resin = "symmetry"
    if f.get("spread"):
        lines += [
        "[[wall]]",
        'name = "side_lane_wall"             # frictionless: the lane\'s outer edge, where the thesis has side wall B',
        'type = "rectangle"',
        'material = "symmetry"',
        f"corner_m = [0.040, {y0}, {z0:.6f}]",
        "# normal = edge1 x edge2 = +z, into the domain",
        f"edge1_m = [{x_end - 0.040 + 0.005:.4f}, 0.0, 0.0]",
        "edge2_m = [0.0, 0.030, 0.0]",
        "",
        "[[wall]]",
        'name = "channel_symmetry"           # frictionless, at the inlet channel\'s inner edge, as plane A',
        'type = "plane"',
        'material = "symmetry"',
        f"origin_m = [0.0, 0.0, {z1:.6f}]",
        "normal = [0.0, 0.0, -1.0]",
        "",
        ] + inlet_side_wall('"channel_side_wall"          # frictionless, where the thesis has the resin inlet side wall',
                            side_resin, y0, L1)
    if not f["strip"] and not f.get("spread"):
        lines += [
        "[[wall]]",
        'name = "plane_B_side_wall"',
        'type = "rectangle"',
        'material = "alumina_board"',
        f"corner_m = [0.040, {y0}, -0.0002]",
        f"edge1_m = [{x_end - 0.040 + 0.005:.4f}, 0.0, 0.0]",
        "edge2_m = [0.0, 0.030, 0.0]",
        "",
        "[[wall]]",
        'name = "plane_A_symmetry"           # frictionless: particle-particle collisions without shear',
        'type = "plane"',
        'material = "symmetry"',
        "origin_m = [0.0, 0.0, 0.0398]",
        "normal = [0.0, 0.0, -1.0]",
        "",
        ] + inlet_side_wall('"resin_inlet_side"', side_resin, y0, L1)
    lines += [
        "[[wall]]",
        'name = "resin_inlet_back"',
        'type = "rectangle"',
        'material = "resin"',
        f"corner_m = [0.046, {y0}, 0.0144]",
        "# normal = edge1 x edge2 = +x, down the slope into the inlet channel",
        "edge1_m = [0.0, 0.030, 0.0]",
        f"edge2_m = [0.0, 0.0, {z1 - 0.0144:.5f}]",
        "",
        "[[outlet]]",
        'name = "plane_end"',
        f"origin_m = [{x_end:.4f}, 0.0, 0.0]",
        "normal = [1.0, 0.0, 0.0]",
        "",
        "[materials.define.symmetry]",
        "E_Pa = 360e9                        # a frictionless wall with the alumina's stiffness",
        "nu = 0.25",
        "density_kg_m3 = 3900.0",
        '[materials.pair."carbobead_cp:symmetry"]',
        "e = 0.531",
        "mu_s = 0.0",
        "mu_r = 0.0",
    ]
    if side_resin == "resin_quick" and not f["strip"]:
        lines += [
        "[materials.define.resin_quick]",
        "E_Pa = 2.80e11                      # 100 x the resin's 2.80 GPa (Table 2.9): see make_cases.py",
        "nu = 0.38                           # Table 2.9",
        "density_kg_m3 = 1200.0",
        '[materials.pair."carbobead_cp:resin_quick"]',
        "e = 0.70                            # Table 2.9, particle-hopper, as the library's carbobead_cp:resin",
        "mu_s = 0.80",
        "mu_r = 0.40",
        ]
    for (r, lo, hi, vx, phi, dist, periodic) in REGIONS:
        lines += [
            "",
            "[[insert]]",
            f'name = "region_{r}"                 # Table 3.7 row {r}, Table 3.8 column {r}',
            f"lo_m = [{lo[0]}, {lo[1]}, {lo[2]}]",
            # (six decimals for check_spread, whose symmetry wall sits at 0.017575 m; the other cases
            # keep the five their runs were made with)
            f"hi_m = [{hi[0]}, {hi[1]}, {min(hi[2], z1):.{6 if f.get('spread') else 5}f}]",
            f"velocity_m_s = [{vx}, 0.0, 0.0]",
            f"phi = {phi}",
            'material = "carbobead_cp"',
            f'distribution = "{dist}"',
        ]
        if periodic:
            why = ("the 23 C calibration with LIGGGHTS's CDT form (session 20-21), see docs" if f["period"] == CALIBRATED_PERIOD_S
                   else "the earlier calibration (shear_plane CDT form): the warm start's state was run at it")
            lines.append(f"period_s = {f['period']}          # {why}")
    path = os.path.join(HERE, f"{fid}_{T}C.toml")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def main():
    for fid in ("full", "quick", "warm"):
        for T in T_C:
            write(fid, T)
    for T in (23, 800):
        write("check_wide", T)
        write("check_halfwidth", T)
        write("check_stiff", T)
    # check_spread at every temperature (session 23): its 23 and 800 C runs moved 800 C by 16 points
    # and 23 C by none, so the 200-600 C rows are to be measured on it too
    for T in T_C:
        write("check_spread", T)


# (a module too: cases/heated_plane/make_cases.py imports its constants without writing files)
if __name__ == "__main__":
    main()
