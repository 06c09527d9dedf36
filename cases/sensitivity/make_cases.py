#!/usr/bin/env python3
"""Writes the Table 2.3 sensitivity study (thesis section 2.3.3): the control set and ten +-20%
variations of E, nu, mu_s, e and d_p on an 80 x 410 mm plane at 31 degrees fed 1.20 kg/s.

The thesis gives no wall properties, no rolling friction ("aside from the coefficient of rolling
friction") and no inlet geometry for this study. Assumptions, listed in docs/cases/sensitivity.md:
particle-wall properties equal the particle-particle set; no rolling friction; the inlet stream is
a 20 mm long box across the width, topped up every 10 ms to the volume fraction that carries
1.20 kg/s at 1 m/s; the full case's side walls carry the particle-wall set (mu_s included).
Observable: mean velocity magnitude in the region of interest x in [200, 300] mm once steady.
full: the whole 80 mm width, real E, region of interest x in [200, 300] mm.
quick (session 8): a 4 mm periodic strip of the width, E / 1000, the first 70 mm of the plane,
region of interest x in [35, 65] mm, 0.16 s (steady from about 0.09 s); one time step (1.25 us,
<= 20% of the Rayleigh time of every variant) for all variants so dt is not a confounder. A quick
run costs about 6 core-minutes.
Both: a particle past the outlet is deleted within 100 us (contact.outlet_delete_within_steps):
deleting each one at the next step rebuilt the lists every few steps (75% of the run time).
check_walls_W<w>_<variant> (session 33): the quick case on a strip w mm wide bounded by two side
walls with the particle-wall set instead of periodic in y, to measure how far side-wall friction
slows the flow and whether it turns d_p's sign (docs/cases/sensitivity.md "Session 33").
check_inlet_<inlet>_<variant> (session 34): the quick case with another inlet, the thesis's being
"a continuous stream above the incline" at "an initial mass flow rate of 1.20 kg/s" (section 2.3.3)
with no geometry or speed: "rate" is the quick box fed at the fixed mass rate (1.20 kg/s scaled to
the strip's width, as LIGGGHTS's insert/rate/region) instead of topped up to phi; "drop" feeds that
rate from a box 22-30 mm above the plane whose particles fall onto it at 1 m/s (normal to it) with
no speed along the slope, run for 0.32 s since that flow starts from rest (docs/cases/sensitivity.md
"Session 34").
"""
import math
import os
HERE = os.path.dirname(os.path.abspath(__file__))
CONTROL = dict(E=90e9, nu=0.15, mu_s=0.6, e=0.45, d=500e-6)
VARIANTS = [("control", {})] + [
    (f"{k}_{tag}", {k: CONTROL[k] * f}) for k in ("E", "nu", "mu_s", "e", "d") for tag, f in (("plus20", 1.2), ("minus20", 0.8))
]


# Residence time on the full case's 410 mm plane, s: the integral of dx / V(x), V per 20 mm segment
# over 0-300 mm from the 310 mm plane's control (session 32, seed 1, 0.30-0.45 s;
# docs/report/sensitivity_check_L320.json), held at its last segment's 1.348 m/s beyond 300 mm (V
# still rises there, which overstates the time). A steady plane then holds mdot x RESIDENCE_S of
# mass (mass balance: the mass per unit length is mdot / V). The quick strip it comes from is
# E / 1000 and periodic in y; side walls 80 mm apart slow it by about 2% (docs/cases/sensitivity.md
# "Session 33"), which understates the time. tests/check_cases.py recomputes it from the record.
RESIDENCE_S = 0.3400


def write(fid, name, over, wall_width=None, inlet="box"):
    """wall_width (m): None for the study's own cases; otherwise a quick case walled at 0 and
    wall_width in y, written as check_walls_W<mm>_<name>.toml. inlet: "box" (the study's own),
    or "rate" / "drop" for a quick case written as check_inlet_<inlet>_<name>.toml; "raten" and
    "dropn" are those inlets fed a fixed particle-number rate (the control's at half its feed)."""
    p = dict(CONTROL, **over)
    quick = fid != "full"
    walled = (not quick) or wall_width is not None
    width = wall_width if wall_width is not None else (0.004 if quick else 0.080)
    length = 0.070 if quick else 0.410
    Es = 1e-3 if quick else 1.0
    # The inlet: a box 20 mm long and 8.5 mm tall (z 0.5-9.0 mm) across the width, its particles
    # moving at 1 m/s down the slope, topped up to phi every 10 ms. Particles cross it at about
    # 1 m/s, so it delivers mdot = phi rho v A (A = width x 8.5 mm): phi = 0.524 gives 1.20 kg/s
    # over the 80 mm width, as Table 2.3's study was fed (measured on the quick control: 0.55 gave
    # 126 g/s per 8 mm, i.e. 1.26 kg/s full width).
    phi = 0.524
    stem = f"check_walls_W{round(width * 1e3)}_{name}" if wall_width is not None else f"{fid}_{name}"
    what = f"quick with side walls {width * 1e3:g} mm apart" if wall_width is not None else fid
    if inlet != "box":
        stem, what = f"check_inlet_{inlet}_{name}", f"quick with the '{inlet}' inlet"
    # Table 2.3's 1.20 kg/s over the 80 mm width, scaled to this strip's (kg/s).
    mass_rate = 1.20 * width / 0.080
    if inlet in ("raten", "dropn"):
        # The thesis specifies "an initial mass flow rate of 1.20 kg/s" (section 2.3.3) for the
        # control. An inlet set as a particle rate (LIGGGHTS insert/rate/region nparticles ...
        # particlerate, fixed from the control's mass rate) keeps the number per second when d_p
        # changes, so the mass rate scales as (d_p / 500 um)^3: x1.728 at 600 um, x0.512 at
        # 400 um. Neither inlet delivers 1.728 x 1.20 kg/s: the box at 1 m/s jams (asked 1.44 it
        # gave 1.00), and under the falling stream, which starts at rest along the slope, the heap
        # at the back wall grows into its box (600 um at 2.07 kg/s was owed 5.1 of 16.6 g by 0.16 s
        # from this box, 2.4 of 23.9 g by 0.23 s from one 26-34 mm up; from 40-48 mm at 2 m/s the
        # impacts overlapped 5% of a radius at E/1000). So the number-rate sets run at half the feed: the control at 0.60 kg/s, 600 um
        # at 1.037 and 400 um at 0.307, each inlet's own geometry and speed unchanged.
        mass_rate *= 0.5 * (p["d"] / CONTROL["d"]) ** 3
    L = [f"# Table 2.3 sensitivity study, {what}: {name}. Written by make_cases.py.",
         "[run]", f'name = "sensitivity_{stem}"', f"duration_s = {(0.32 if inlet in ('drop', 'dropn') else 0.16) if quick else 3.0}",
         f"dt_s = {1.25e-6 if quick else 2e-8}", "seed = 1"]
    if not quick:
        # For `gransol info`'s cost: the steady plane's count by mass balance; the first fill (the
        # inlet box alone) would undercount it about 18-fold.
        m_p = 3270.0 * math.pi / 6.0 * p["d"] ** 3
        L += [f"particles_estimate = {mass_rate * RESIDENCE_S / m_p:.0f}",
              f'particles_estimate_source = "mass balance: {mass_rate:g} kg/s x {RESIDENCE_S} s on the plane (the integral of dx / V '
              f'along the 310 mm quick plane of session 32, held at its last V to 410 mm) over {m_p:.4g} kg a sphere"']
    L += [
         "[output]", "timeseries_interval_s = 0.01", f"snapshot_interval_s = {0.01 if quick else 0.05}",
         "[materials]", f"E_scale = {Es}",
         "[materials.define.sens_particle]", f"E_Pa = {p['E']:.6g}", f"nu = {p['nu']:.6g}", "density_kg_m3 = 3270.0",
         "[materials.define.sens_wall]", f"E_Pa = {p['E']:.6g}", f"nu = {p['nu']:.6g}", "density_kg_m3 = 3270.0",
         '[materials.pair."sens_particle:sens_particle"]', f"e = {p['e']:.6g}", f"mu_s = {p['mu_s']:.6g}", "mu_r = 0.0",
         '[materials.pair."sens_particle:sens_wall"]', f"e = {p['e']:.6g}", f"mu_s = {p['mu_s']:.6g}", "mu_r = 0.0",
         "[contact]", 'rolling = "none"', f"skin_m = {(0.5 if quick else 0.25) * p['d']:.6g}",
         f"outlet_delete_within_steps = {100 if quick else 5000}",
         "[domain]", "lo_m = [-0.001, 0.0, -0.001]", f"hi_m = [{length + 0.01}, {width}, 0.05]",
         f"periodic = [false, {'false' if walled else 'true'}, false]", "incline_deg = 31.0",
         "[[wall]]", 'name = "plane"', 'type = "plane"', 'material = "sens_wall"', "origin_m = [0.0, 0.0, 0.0]", "normal = [0.0, 0.0, 1.0]",
         "[[wall]]", 'name = "back"', 'type = "plane"', 'material = "sens_wall"', "origin_m = [0.0, 0.0, 0.0]", "normal = [1.0, 0.0, 0.0]"]
    if walled:
        L += ["[[wall]]", 'name = "side_left"', 'type = "plane"', 'material = "sens_wall"', "origin_m = [0.0, 0.0, 0.0]", "normal = [0.0, 1.0, 0.0]",
              "[[wall]]", 'name = "side_right"', 'type = "plane"', 'material = "sens_wall"', f"origin_m = [0.0, {width}, 0.0]", "normal = [0.0, -1.0, 0.0]"]
    if inlet == "box":
        L += ["[[insert]]", 'name = "inlet_stream"', f"lo_m = [0.001, 0.0, 0.0005]", f"hi_m = [0.021, {width}, 0.009]",
              f"phi = {phi:.4f}", "velocity_m_s = [1.0, 0.0, 0.0]", "period_s = 0.01"]
    elif inlet in ("rate", "raten"):
        # The same box and speed, fed the fixed rate; phi = 0.6 is only the cap (never reached
        # while the flow carries the feed away: the summary's insert_inlet_stream_mass_behind_kg).
        L += ["[[insert]]", 'name = "inlet_stream"', f"lo_m = [0.001, 0.0, 0.0005]", f"hi_m = [0.021, {width}, 0.009]",
              "phi = 0.6", "velocity_m_s = [1.0, 0.0, 0.0]", "period_s = 0.01", f"mass_rate_kg_s = {mass_rate:.6g}"]
    elif inlet in ("drop", "dropn"):
        # A stream falling onto the plane at 1 m/s (normal to it), at rest along the slope, from a
        # box 22-30 mm above it: a first try at 1.5-9.5 mm was buried by the bed it fed (the flow,
        # starting from rest at mu_s = tan 31 deg, piles up near the inlet: 10 of 14 g owed by
        # 0.24 s with 600 um spheres). At 1 m/s a particle crosses the 8 mm box in about 8 ms, so
        # the stream holds phi of about 0.23 there; every 2 ms adds 0.06 of it (0.6 is the cap).
        L += ["[[insert]]", 'name = "inlet_stream"', f"lo_m = [0.001, 0.0, 0.022]", f"hi_m = [0.021, {width}, 0.030]",
              "phi = 0.6", "velocity_m_s = [0.0, 0.0, -1.0]", "period_s = 0.002", f"mass_rate_kg_s = {mass_rate:.6g}"]
    else:
        raise ValueError(f"unknown inlet {inlet!r}")
    L += ['material = "sens_particle"', f"diameter_m = {p['d']:.6g}",
          "[[outlet]]", f"origin_m = [{length}, 0.0, 0.0]", "normal = [1.0, 0.0, 0.0]"]
    with open(os.path.join(HERE, f"{stem}.toml"), "w") as f:
        f.write("\n".join(L) + "\n")


for fid in ("quick", "full"):
    for name, over in VARIANTS:
        write(fid, name, over)
# The side-wall check (session 33): 8 and 16 mm walled strips for the control, and the two
# variants whose Table 2.3 changes the quick strip misses most (mu_s -20%, d_p 600 um) at 8 mm.
for w, names in ((0.008, ("control", "mu_s_minus20", "d_plus20")), (0.016, ("control",))):
    for name, over in VARIANTS:
        if name in names:
            write("quick", name, over, wall_width=w)
# The inlet check (session 34): the fixed-rate box and the falling stream, for the control and the
# variants whose Table 2.3 changes the quick strip misses most (mu_s -20%, d_p 600 and 400 um).
for inlet in ("rate", "drop"):
    for name, over in VARIANTS:
        if name in ("control", "mu_s_minus20", "d_plus20", "d_minus20"):
            write("quick", name, over, inlet=inlet)
# Session 37: e +-20% and mu_s +20% on the falling stream. The quick strip's e +20% runs 0.20%
# faster where Table 2.3 has 0.42% slower; a stream that lands on the plane is fed by impacts,
# which the box at 1 m/s along the slope is not, so e might act there with the thesis's sign. Measured
# (2 seeds): it does not, V rises with e on both sides (docs/cases/sensitivity.md "Session 37").
for name, over in VARIANTS:
    if name in ("e_plus20", "e_minus20", "mu_s_plus20"):
        write("quick", name, over, inlet="drop")
# Session 35: both inlets fed a fixed particle-number rate, for the control and the two d_p variants.
for inlet in ("raten", "dropn"):
    for name, over in VARIANTS:
        if name in ("control", "d_plus20", "d_minus20"):
            write("quick", name, over, inlet=inlet)
