#!/usr/bin/python3
"""The coupling-interval check of issue 7 with three seeds, paired by the state they start from.

Each seed's two-way heated-strip run at 0.8 s (its checkpoint in BASE_08) is continued to 1.2 s
twice: at the case's interval (24 steps; the 1.2 s study's runs in BASE_12) and at a 4x finer one
(6 steps; REFINED, made by `gransol run ... --restart .../final.h5 --set thermal.coupling_interval_steps=6
--set run.duration_s=1.2`). The pairs start from the same particles and temperatures, so the
difference over 1.0-1.2 s (after the continuations have decorrelated, ~0.1 s) estimates the
interval's effect with the flow's seed-to-seed spread taken out of the mean and left in its
standard error. Prints, per seed and as mean +- standard error, the change in outlet mixing-cup
temperature and mass rate over 1.0-1.2 s and 0.9-1.2 s, and the two-way seed sd of the mass rate.
Usage: refine_paired.py BASE_12 REFINED   (REFINED/i6, i6_seed2, i6_seed3)
"""
import os, sys
import numpy as np
from outlet import outlet_window

base, ref = sys.argv[1], sys.argv[2]


for t0 in (1.0, 0.9):
    dT, dm, m24 = [], [], []
    for s in ("", "_seed2", "_seed3"):
        T24, r24 = outlet_window(os.path.join(base, f"heated_strip_twoway{s}"), t0, 1.2)
        T6, r6 = outlet_window(os.path.join(ref, f"i6{s}"), t0, 1.2)
        dT.append(T6 - T24); dm.append(r6 - r24); m24.append(r24)
        print(f"window {t0:.1f}-1.2 s, seed{s or '_seed1'}: T {T24:.2f} -> {T6:.2f} K ({T6 - T24:+.2f}), "
              f"rate {1e3 * r24:.3f} -> {1e3 * r6:.3f} g/s ({1e3 * (r6 - r24):+.3f})")
    n = len(dT)
    print(f"window {t0:.1f}-1.2 s: dT = {np.mean(dT):+.2f} +- {np.std(dT, ddof=1) / np.sqrt(n):.2f} K, "
          f"d rate = {1e3 * np.mean(dm):+.3f} +- {1e3 * np.std(dm, ddof=1) / np.sqrt(n):.3f} g/s; "
          f"seed sd of the 24-step rate {1e3 * np.std(m24, ddof=1):.3f} g/s")
