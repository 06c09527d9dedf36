#!/usr/bin/env python3
"""Writes the heated-plane coupled cases (the thesis's future work, section 4.2) in quick form.

Full form (full_*.toml): the Chapter 3 geometry of cases/incline_hightemp, written below.
Quick geometry (every reduction listed; docs/cases/heated_plane.md): a 5 mm periodic strip across
the width of the Chapter 3 plane (no side wall), a 50 mm long alumina plane at 27.3 degrees (plane
frame: x down the slope, z normal), a resin back wall at x = 0, particles of the Table 3.8 region-1
mix topped up every 20 ms in a 10 mm inlet box at phi = 0.5 with 0.1 m/s, an outlet at x = 50 mm,
E / 1e4 (Table 2.3: E moves the mean velocity by ~1% per 20%; here the reduction is checked against
E / 1e3 in docs), dt = 2 us (16% of the smallest particle's Rayleigh time), an overlap limit of 10%
of a radius (soft contacts), 0.8 s of flow (the outlet rate settles after about 0.4-0.5 s). Heated window (strip or
flux) from x = 15 to 35 mm. Full form: the Chapter 3 geometry
of cases/incline_hightemp with the same [thermal] tables (see docs for its cost).
Variants: coupling = two_way | one_way | off (the fixed-temperature run).
"""
import os
import sys
HERE = os.path.dirname(os.path.abspath(__file__))
DT_TEXT = "2e-6"  # s, the quick forms' time step (16% of the smallest particle's Rayleigh time), as written
DT_S = float(DT_TEXT)
# s: a particle past the outlet is deleted within this time of crossing, not at the next step (each
# deletion forces a list rebuild): the window of cases/incline_hightemp/make_cases.py, imported from
# it (docs/performance.md sessions 8 and 26; measured on these cases in docs/cases/heated_plane.md,
# session 27). The records of sessions 1-9 were made deleting at the next step:
# --set contact.outlet_delete_within_steps=1.
sys.path.insert(0, os.path.join(HERE, "..", "incline_hightemp"))
from make_cases import OUTLET_DELETE_WITHIN_S  # noqa: E402  (the incline generator writes nothing on import)

CASES = {
    # name: (particle T K, floor bc lines, thermal extra lines)
    "hot_particles": (1073.15, ['thermal_bc = "temperature"', "temperature_K = 296.15"], []),
    "heated_strip": (296.15, ['thermal_bc = "strip"', "temperature_K = 296.15", "strip_x0_m = 0.015", "strip_x1_m = 0.035",
                              "strip_T_K = 1073.15"], []),
    "irradiated": (296.15, ['thermal_bc = "adiabatic"', "temperature_K = 296.15"],
                   ["incident_flux_W_m2 = 600e3          # 600 kW/m2 on the free surface", "flux_x0_m = 0.015", "flux_x1_m = 0.035"]),
}


def write(name, coupling):
    Tp, floor, extra = CASES[name]
    L = [
        f"# Heated plane, quick: {name}, coupling {coupling}. Written by make_cases.py.",
        "[run]",
        f'name = "heated_plane_quick_{name}_{coupling}"',
        "duration_s = 0.8",
        f"dt_s = {DT_TEXT}",
        "seed = 1",
        "[output]",
        "timeseries_interval_s = 0.005",
        "snapshot_interval_s = 0.02",
        "[materials]",
        f"temperature_K = {Tp}            # properties of the inlet temperature (Tables 3.4-3.5)",
        "E_scale = 1e-4",
        "[contact]",
        'rolling = "cdt"',
        "skin_m = 117.8e-6",
        "max_overlap_fraction = 0.1         # soft contacts (E / 1e4)",
        f"outlet_delete_within_steps = {round(OUTLET_DELETE_WITHIN_S / DT_S)}    # 150 us / dt (as cases/incline_hightemp, docs/performance.md sessions 8, 26)",
        "[domain]",
        "lo_m = [-0.001, 0.0, -0.001]",
        "hi_m = [0.055, 0.005, 0.03]",
        "periodic = [false, true, false]",
        "incline_deg = 27.3",
        "[[wall]]",
        'name = "plane"',
        'type = "plane"',
        'material = "alumina_board"',
        "origin_m = [0.0, 0.0, 0.0]",
        "normal = [0.0, 0.0, 1.0]",
    ] + floor + [
        "[[wall]]",
        'name = "back"',
        'type = "plane"',
        'material = "resin"',
        "origin_m = [0.0, 0.0, 0.0]",
        "normal = [1.0, 0.0, 0.0]",
        "[[insert]]",
        'name = "inlet"',
        "lo_m = [0.0005, 0.0, 0.0003]",
        "hi_m = [0.0105, 0.005, 0.004]",
        "phi = 0.5",
        "velocity_m_s = [0.1, 0.0, 0.0]",
        "period_s = 0.02",
        'material = "carbobead_cp"',
        'distribution = "table3_8_region1"',
        f"temperature_K = {Tp}",
        "[[outlet]]",
        "origin_m = [0.05, 0.0, 0.0]",
        "normal = [1.0, 0.0, 0.0]",
    ]
    if coupling != "off":
        L += [
            "[thermal]",
            f'coupling = "{coupling}"',
            "coupling_interval_steps = 24     # 48 us (the 4x refinement check uses 6)",
            "ambient_T_K = 296.15",
            "real_E_scale = 1e4               # contact radii corrected back to the real E (Morris et al.)",
        ] + extra
    with open(os.path.join(HERE, f"quick_{name}_{coupling.replace('_', '')}.toml"), "w") as f:
        f.write("\n".join(L) + "\n")


# Full form: the Chapter 3 geometry and fidelity of cases/incline_hightemp/full_*C.toml (real E,
# dt 2e-8 s, 20 s, the six Table 3.7 inlet regions, Plane A symmetry, Plane B side wall; plane
# normal +y there, x down the slope), the particles at the case's inlet temperature, and the same
# [thermal] section; the heated window is x = 140-240 mm of the plane (which runs x = 40-316 mm),
# the coupling interval the quick form's 48 us (2400 steps of 2e-8 s). `gransol info` prints the cost.
FULL = {  # name: (source case, floor lines, thermal extra lines)
    "hot_particles": ("full_800C.toml", ['thermal_bc = "temperature"', "temperature_K = 296.15"], []),
    "heated_strip": ("full_23C.toml", ['thermal_bc = "strip"', "temperature_K = 296.15", "strip_x0_m = 0.140", "strip_x1_m = 0.240",
                                       "strip_T_K = 1073.15"], []),
    "irradiated": ("full_23C.toml", ['thermal_bc = "adiabatic"', "temperature_K = 296.15"],
                   ["incident_flux_W_m2 = 600e3          # 600 kW/m2 on the free surface", "flux_x0_m = 0.140", "flux_x1_m = 0.240"]),
}


def write_full(name, coupling):
    src, floor, extra = FULL[name]
    Tp = CASES[name][0]
    text = open(os.path.join(HERE, "..", "incline_hightemp", src)).read().split("\n")
    out = [f"# Heated plane, full: {name}, coupling {coupling}. Written by cases/heated_plane/make_cases.py from",
           f"# cases/incline_hightemp/{src} (its geometry, stiffness, time step and duration; see docs/cases/heated_plane.md)."]
    in_plane = False
    for line in text:
        if line.startswith("#"):
            continue
        if line.startswith("name = \"incline_hightemp_full_"):
            line = f'name = "heated_plane_full_{name}_{coupling}"'
        if line.startswith("temperature_K = ") and not in_plane:
            line = f"temperature_K = {Tp}            # properties of the inlet temperature (Tables 3.4-3.5)"
        out.append(line)
        if line.startswith('name = "plane"'):
            in_plane = True
        elif in_plane and line.strip() == "":
            out[-1:] = floor + [""]
            in_plane = False
        if line.startswith("distribution = "):
            out.append(f"temperature_K = {Tp}")
    if coupling != "off":
        out += [
            "[thermal]",
            f'coupling = "{coupling}"',
            "coupling_interval_steps = 2400   # 48 us, as the quick form",
            "ambient_T_K = 296.15",
        ] + extra
    with open(os.path.join(HERE, f"full_{name}_{coupling.replace('_', '')}.toml"), "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    for n in CASES:
        for c in ("two_way", "one_way", "off"):
            write(n, c)
            write_full(n, c)
