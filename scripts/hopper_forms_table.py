#!/usr/bin/python3
"""The hopper pair with two sets of rolling-friction forms side by side (docs/cases/hopper.md,
"Session 36"): per time and model, the hopper's discharge over the preceding 0.5 s (from the last
half-second mark when no row lies at t - 0.5 s: 2.0-2.38 s for 2.38 s on 0.25 s rows), the mass out, the
dense front / leading edge and the mean speed on the plane, full width. Uses hopper_transient.py's
readers (run_series, row_at, discharge_between) on the runs and on a stored hopper_transient JSON.

Usage: scripts/hopper_forms_table.py NEW_RUNS OLD_JSON [--times 0.5 1 1.5 2 2.38 2.75]
           [--labels "old (session 14-18)" "LIGGGHTS (session 36)"]
"""
import argparse, json, math, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hopper_transient as ht  # noqa: E402


def start_row(series, t, span=0.5):
    """the tabulated row at t - span, else the one at the last multiple of span below t"""
    return ht.row_at(series, t - span) or ht.row_at(series, span * math.floor(t / span - 1e-9))


def table(new, old, times, labels):
    lines = ["| t, s | model | forms | hopper discharge over the last 0.5 s, g/s | out, g | dense front / leading edge, mm "
             "| speed on the plane, m/s |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for t in times:
        for m in ("cdt", "epsd2"):
            for label, s in ((labels[0], old.get(m)), (labels[1], new.get(m))):
                a, b = (start_row(s, t), ht.row_at(s, t)) if s else (None, None)
                if not (a and b) or b["t_s"] <= a["t_s"]:
                    continue
                sc = 1e3 * s["mass_flow_scale"]
                lines.append(f"| {t:g} | {m.upper()} | {label} | {ht.discharge_between(s, a, b):.1f} | {sc * b['mass_out_kg']:.2f} "
                             f"| {1e3 * b['dense_front_m']:.0f} / {1e3 * b['leading_edge_m']:.0f} | {b['speed_plane_m_s']:.3f} |")
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("new_runs")
    ap.add_argument("old_json")
    ap.add_argument("--times", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0, 2.38, 2.75])
    ap.add_argument("--labels", nargs=2, default=["old (session 14-18)", "LIGGGHTS (session 36)"])
    a = ap.parse_args(argv)
    new = {m: ht.run_series(d, 0.05, ht.FIG_2_12_TIMES) for m, d in ht.find_runs(a.new_runs).items()}
    with open(a.old_json) as fh:
        old = json.load(fh)["series"]
    print("\n".join(table(new, old, a.times, a.labels)))


if __name__ == "__main__":
    main()
