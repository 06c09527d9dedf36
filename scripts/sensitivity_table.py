#!/usr/bin/python3
"""Table 2.3 from one directory of quick runs, optionally beside an earlier record of the same
table (a rerun with another binary): per variant, V per seed and mean +- sd, the paired change
against the control (common random numbers: variant and control share the seed) with its standard
error, and the thesis's change. The observable and window are report_thesis.py's
(run_series.sensitivity_seeds: mean speed of the particles with centres in x in [35, 65] mm over
the snapshots from 0.09 s; docs/cases/sensitivity.md).

Usage: scripts/sensitivity_table.py RUNS --json OUT.json [--before OLD.json] [--about TEXT]
  RUNS      runs named quick_<variant>_s<seed> (gransol run cases/sensitivity/quick_<variant>.toml
            --out RUNS/quick_<variant>_s<seed> --threads 1 --set run.seed=<seed>)
  --before  a JSON of report_thesis.py (sensitivity_quick*.json) or of this script: its per-seed V
            become before_fix_per_seed_V_m_s and its paired changes before_fix_change_pct
Prints the table in Markdown. Units: V in m/s, changes in per cent.
"""
import argparse, json, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_series import TABLE_2_3, sensitivity_seeds, paired_change_pct, mean_sd  # noqa: E402
from sensitivity_report import variant_stats  # noqa: E402

# Table 2.3: variant -> thesis change of V against the control, % (run_series.TABLE_2_3)
THESIS_CHANGE_PCT = {n: change for n, (_, change) in TABLE_2_3.items()}


def table(per_seed):
    """{variant: {seed: V}} -> {variant: {V_m_s, change_pct, change_se_pct}} (report_thesis.py's keys)"""
    ctrl = per_seed.get("control", {})
    return {n: dict({"per_seed_V_m_s": V}, **variant_stats(n, V, ctrl)) for n, V in per_seed.items()}


def fmt(st):
    """[mean, sd, n] of V as text, m/s"""
    return "-" if not st else f"{st[0]:.4f}" + (f" +- {st[1]:.4f}" if st[1] is not None else "")


def pct(st):
    """[mean, sd, n] of a change as text, %"""
    return "-" if not st else f"{st[0]:+.2f}%" + (f" +- {st[1]:.2f}" if st[1] is not None else "")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs")
    ap.add_argument("--json", required=True)
    ap.add_argument("--before")
    ap.add_argument("--about", default="")
    ap.add_argument("--roi", type=float, nargs=2, default=[0.035, 0.065], help="region of interest in x, m")
    ap.add_argument("--from", dest="t0", type=float, default=0.09, help="start of the averaging window, s")
    a = ap.parse_args()
    now = {}
    for n in THESIS_CHANGE_PCT:
        V, _ = sensitivity_seeds(a.runs, n, a.roi[0], a.roi[1], a.t0)
        if V:
            now[n] = V
    if "control" not in now:
        sys.exit(f"sensitivity_table.py: {a.runs}: no completed quick_control_s<seed> run to pair with")
    rows = table(now)
    before = {}
    if a.before:
        old = json.load(open(a.before))
        # this script's own records keep the earlier values under before_fix_*; report_thesis.py's
        # JSON has them as per_seed_V_m_s. Seeds are JSON strings there.
        before = {n: {int(k): v for k, v in e.get("per_seed_V_m_s", {}).items()} for n, e in old.items()
                  if n in THESIS_CHANGE_PCT and isinstance(e, dict)}
    print("| variant | seeds | V, m/s | paired change | SE | before: V | before: paired change (same seeds) | thesis |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in THESIS_CHANGE_PCT:
        if n not in rows:
            continue
        r = rows[n]
        r["thesis_change_pct"] = THESIS_CHANGE_PCT[n]
        b = before.get(n, {})
        if b:
            # the earlier run of the same seeds only, so the comparison is paired too
            same = {k: v for k, v in b.items() if k in r["per_seed_V_m_s"]}
            r["before_fix_per_seed_V_m_s"] = same
            r["before_fix_V_m_s"] = mean_sd(list(same.values()))
            r["before_fix_change_pct"] = (paired_change_pct(same, before["control"])[0]
                                          if n != "control" and "control" in before else None)
        se_txt = "-" if r["change_se_pct"] is None else f"{r['change_se_pct']:.2f}"
        print(f"| {n} | {','.join(str(k) for k in sorted(r['per_seed_V_m_s']))} | {fmt(r['V_m_s'])} | {pct(r['change_pct'])} | "
              f"{se_txt} | "
              f"{fmt(r.get('before_fix_V_m_s'))} | {pct(r.get('before_fix_change_pct'))} | {THESIS_CHANGE_PCT[n]:+.2f}% |")
    if a.about:
        rows["_about"] = a.about
    with open(a.json, "w") as fh:
        json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
