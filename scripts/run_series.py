"""Shared readers of gransol run directories for the report scripts (report_thesis.py,
check_sensitivity_stiffness.py). SI units: positions m, velocities m/s, times s."""
import glob, json, math, os, re
import numpy as np

TABLE_2_3 = {  # Table 2.3, variant: (thesis mean velocity V in m/s, its change against the control in %)
    "control": (0.801, 0.0), "E_plus20": (0.792, -1.13), "E_minus20": (0.797, -0.521), "nu_plus20": (0.808, 0.774),
    "nu_minus20": (0.796, -0.678), "mu_s_plus20": (0.785, -5.39), "mu_s_minus20": (0.860, 7.35),
    "e_plus20": (0.798, -0.418), "e_minus20": (0.809, 0.955), "d_plus20": (0.833, 4.00), "d_minus20": (0.789, -1.55),
}
# Table 2.3 lists E = 101 GPa for "+20%" (90 x 1.2 = 108) and d_p = 600/400 um for +-20%: see docs.


def table_2_3_printed_changes_off(table=TABLE_2_3, v_half_ulp=0.0005, change_half_ulp_pct=0.005):
    """Table 2.3's rows whose printed change cannot follow from its printed V's: {variant: (printed
    change %, [lo, hi] %)}, [lo, hi] being V / V_control - 1 over the V's rounding intervals
    (+-V_HALF_ULP m/s, the table's 3 decimals), the printed change allowed +-CHANGE_HALF_ULP_PCT
    (percentage points: the table prints 2 or 3 decimals). One row fails (docs/materials.md, item 9):
    mu_s +20%, printed -5.39% with V = 0.785 m/s, which is -1.87% to -2.12% of 0.801."""
    vc = table["control"][0]
    off = {}
    for name, (v, ch) in table.items():
        if name == "control":
            continue
        lo = 100.0 * ((v - v_half_ulp) / (vc + v_half_ulp) - 1.0)
        hi = 100.0 * ((v + v_half_ulp) / (vc - v_half_ulp) - 1.0)
        if not (lo - change_half_ulp_pct <= ch <= hi + change_half_ulp_pct):
            off[name] = (ch, [lo, hi])
    return off


# The thesis's Chapter 3 numbers the report compares with (half width, as printed).
TABLE_3_9 = {23: (6.34, -18.9), 200: (6.89, -13.3), 400: (7.33, -14.9), 600: (6.88, -22.1), 800: (3.94, -30.4)}  # T C: (beta_1 g/s, beta_0 g)
TABLE_3_10 = {23: (10.0, -1.0), 200: (4.8, 2.3), 400: (4.1, 1.0), 600: (6.7, 0.1), 800: (15.3, 2.1)}  # T C: (t_s s, inlet-outlet difference %)
EXPERIMENT_G_S = 12.7  # Table 3.9: the experiment's mass flow at 23 C, full width, g/s
EXPERIMENT_BETA0_G = -42.1  # Table 3.9: the experiment's trendline intercept, full width, g
DEFAULT_PERIOD_S = 0.03  # s: the reference period of the report's first tables and of the calibration's paired ratios; the period
# of regions 1-3 in cases/incline_hightemp until session 25, which carry CALIBRATED_PERIOD_S["liggghts"] since (the warm cases keep 0.03 s)
# The period the 23 C calibration gives, per form of CDT's torque (docs/contact_models.md): with the
# shear-plane form (gransol's until session 20), 0.0365 s (sessions 18-19: bracketed by 0.036 and
# 0.04 s, checked at 0.0367 s; docs/cases/incline_hightemp.md, "Session 19"). With LIGGGHTS's form,
# the default since session 20, the 23 C flow is faster: 0.0415 s (session 20, bracketed by 0.04 and
# 0.045 s, one seed each; "Session 20"), checked in session 21 on 23 C seeds 1-3: 12.54 +- 0.21 g/s,
# -1.3% ("Session 21"). The cases switch once every temperature has 3 seeds at the period.
CALIBRATED_PERIOD_S = {"shear_plane": 0.0365, "liggghts": 0.0415}
CDT_FORMS = ("shear_plane", "liggghts")  # the report's order


# The rolling-friction forms every binary used until session 20, whose summaries record none.
FORMS_BEFORE_SESSION_20 = {"cdt_normalisation": "shear_plane", "epsd2_stiffness": "ai"}

# The defaults since session 20: LIGGGHTS 3.8's forms (app/case.cpp, docs/contact_models.md).
DEFAULT_FORMS = {"cdt_normalisation": "liggghts", "epsd2_stiffness": "tangential"}


def rolling_form(meta, key):
    """A run's rolling-friction form (docs/contact_models.md): as its summary records it (binaries from
    session 20 on), else as its case text sets it (a --set on an earlier binary), else the form every
    binary used until session 20."""
    if key in meta:
        return meta[key]
    m = re.search(key + r'\s*=\s*"([a-z_]+)"', meta.get("case_text", ""))
    return m.group(1) if m else FORMS_BEFORE_SESSION_20[key]


def run_cdt_form(entry):
    """The CDT torque form of a run in scripts/long_run_table.py's JSON (docs/contact_models.md); runs
    recorded before session 20 carry none and used the shear-plane form."""
    return entry.get("cdt_normalisation", FORMS_BEFORE_SESSION_20["cdt_normalisation"])


def runs_of_form(long_runs, form):
    return {k: e for k, e in long_runs.items() if run_cdt_form(e) == form}


def roi_series(d, x0, x1):
    """(t, mean speed of the particles with centres in x0 <= x <= x1) for every snapshot of run d"""
    import h5py  # only this reader needs it
    out = []
    for f in sorted(glob.glob(os.path.join(d, "snapshots", "snap_*.h5"))):
        with h5py.File(f, "r") as h:
            x = h["position"][:, 0]
            v = np.linalg.norm(h["velocity"][()], axis=1)
            sel = (x >= x0) & (x <= x1)
            out.append((float(h.attrs["time_s"]), float(v[sel].mean()) if sel.any() else np.nan))
    return out


def mass_out_curve(d, scale=1.0):
    """A run's cumulative mass out, from its mass_out.csv (one row per particle that left): exit
    times in s, sorted (stable), and the mass out by each, in g times `scale` (the case's
    output.mass_flow_scale for the full width). The form of the thesis's Figure 3.7."""
    import csv
    with open(os.path.join(d, "mass_out.csv"), newline="") as fh:
        rows = sorted(csv.DictReader(fh), key=lambda r: float(r["t_s"]))
    t = np.array([float(r["t_s"]) for r in rows])
    return t, np.cumsum([float(r["mass_kg"]) for r in rows]) * 1e3 * scale


def mean_sd(v):
    """[mean, sample sd (None for one value), n] of the finite values of v, or None if there are none"""
    v = np.asarray([x for x in v if x is not None and np.isfinite(x)], dtype=float)
    if not len(v):
        return None
    return [float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else None, int(len(v))]


def sensitivity_seeds(runs_dir, name, x0, x1, t0):
    """Table 2.3's observable for every completed run RUNS/quick_<name>_s<seed>: {seed: V}, V the
    mean over the snapshots at t >= t0 (s) of roi_series(x0, x1) (m, m), in m/s; and {seed: the
    series}. A run without summary.json status "completed" is left out."""
    V, series = {}, {}
    for d in sorted(glob.glob(os.path.join(runs_dir, f"quick_{name}_s*"))):
        summ = os.path.join(d, "summary.json")
        if not (os.path.exists(summ) and json.load(open(summ)).get("status") == "completed"):
            continue
        seed = int(d.rsplit("_s", 1)[1])
        ser = roi_series(d, x0, x1)
        win = [v for t, v in ser if t >= t0 - 1e-9]
        V[seed] = float(np.nanmean(win)) if win else None
        series[seed] = ser
    return V, series


def paired_change_pct(variant, control):
    """Table 2.3's change with common random numbers: the per-seed 100 (V(variant, s) / V(control, s)
    - 1) over the seeds both have, as mean_sd's [mean, sd, n] (%), and its standard error sd/sqrt(n)
    (None for one seed). (None, None) when no seed is shared."""
    rel = [100 * (variant[k] / control[k] - 1) for k in variant if k in control and control[k] and variant[k]]
    ch = mean_sd(rel)
    if ch is None:
        return None, None
    return ch, (ch[1] / np.sqrt(ch[2]) if ch[1] is not None else None)


def stiffness_check_lines(check):
    """Markdown lines for the Table 2.3 stiffness check (scripts/check_sensitivity_stiffness.py's
    JSON: per run V at E/k and at the quick E/1000, and the changes against the control; an optional
    "_about" string, a note on the runs' build, goes into the heading)."""
    f = lambda x, fmt: (fmt.format(x) if x is not None else "-")
    about = check.get("_about")
    check = {k: e for k, e in check.items() if isinstance(e, dict)}
    lines = ["**The quick form against stiffer runs** (E / 100 and E / 10 instead of E / 1000, dt at the same fraction of the "
             "Rayleigh time, same seed; scripts/check_sensitivity_stiffness.py" + (f"; {about}" if about else "") + "):", "",
             "| E | variant, seed | V, m/s | V at E/1000 (quick), m/s | difference | change vs control | change vs control at E/1000 |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for e in sorted(check.values(), key=lambda e: (-e["E_divided_by"], e["variant"] != "control", e["variant"])):
        lines.append(f"| E/{e['E_divided_by']} | {e['variant']}, {e['seed']} | {e['V_m_s']:.4f} | {f(e['V_quick_E1000_m_s'], '{:.4f}')} | "
                     f"{f(e['diff_pct'], '{:+.2f}%')} | {f(e.get('change_vs_control_pct'), '{:+.2f}%')} | "
                     f"{f(e.get('change_vs_control_quick_pct'), '{:+.2f}%')} |")
    return lines


def case_temperature_C(case):
    """The temperature in C that a Chapter 3 case's name ends with (incline_hightemp_quick_800C -> 800), else None"""
    m = re.search(r"_(\d+)C$", case)
    return int(m.group(1)) if m else None


def long_run_lines(long_runs):
    """Markdown lines for the Chapter 3 runs taken past 2.5 s (scripts/long_run_table.py's JSON)."""
    lines = ["**Runs taken past 2.5 s** (outlet removal batched within 100 steps; scripts/long_run_table.py, "
             "docs/cases/incline_hightemp.md \"Session 10\" onwards):", "",
             "| case | insertion period, s | seed | CDT torque form | run ends, s | mass flow, g/s (0.04 s bins: from t_s, else the second half) | inflow, g/s | t_s, 0.04 s bins | t_s, 0.2 s bins |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for k, e in sorted(long_runs.items(), key=lambda ke: (CDT_FORMS.index(run_cdt_form(ke[1])), case_temperature_C(ke[1]["case"]) or 0,
                                                          run_period(*ke) or 0, run_seed(*ke))):
        a, b = e["mass_flow"]["bin 0.04 s"], e["mass_flow"]["bin 0.2 s"]
        ts = lambda m: f"{m['t_steady_s']:.2f}" if m.get("t_steady_s") is not None else "not steady"
        per = run_period(k, e)
        lines.append(f"| {e['case']} | {'-' if per is None else f'{per:g}'} | {run_seed(k, e)} | {run_cdt_form(e)} | {e['t_end_s']:.2f} | "
                     f"{a['mass_flow_g_per_s']:.2f} | {a['mass_inflow_g_per_s']:.2f} | {ts(a)} | {ts(b)} |")
    return lines


def run_seed(key, entry):
    """The seed of a run in scripts/long_run_table.py's JSON: its recorded seed, else the _s<seed>
    suffix of its directory, else 1 (the report's naming: <T>C_P<period> is seed 1)."""
    if entry.get("seed") is not None:
        return int(entry["seed"])
    m = re.search(r"_s(\d+)$", key.rstrip("/"))
    return int(m.group(1)) if m else 1


def run_period(key, entry):
    """The insertion period (s) of regions 1-3 of a run in scripts/long_run_table.py's JSON: its
    recorded one, else the _P<period> of its directory name (<T>C_P<period>[_s<seed>]), else None."""
    if entry.get("insertion_period_s") is not None:
        return float(entry["insertion_period_s"])
    m = re.search(r"_P(\d+(?:\.\d*)?)(?:_s\d+)?$", key.rstrip("/"))
    return float(m.group(1)) if m else None


def same_period(a, b):
    return a is not None and b is not None and abs(a - b) <= 1e-9 * max(abs(a), abs(b))


def window_spread(entry, from_s):
    """[mean, sd, n] of a long run's full-width outflow over its 0.5 s windows (scripts/long_run_table.py)
    that start at or after from_s: the spread of the steady rate within one run, which a single
    seed's trendline does not show. Consecutive windows are correlated (the 23 C strip holds about
    1.15 g, some 1.4 s of its 0.82 g/s outflow), so the sd is a rough guide, not a standard error."""
    return mean_sd([w["outflow_g_s"] for w in entry["windows"] if w["from_s"] >= from_s - 1e-6])


def steady_rate(entry):
    """The steady-rate form the report's Chapter 3 tables read from a long run (scripts/long_run_table.py's
    JSON): `gransol mass-flow --bin 0.2` (mass_flow_g_per_s, mass_inflow_g_per_s, t_steady_s, ...)."""
    return entry["mass_flow"]["bin 0.2 s"]


def steady_change_lines(long_runs, thesis_beta1, thesis_diff_pct=None, thesis_ts=None, period=DEFAULT_PERIOD_S):
    """Markdown lines for Tables 3.9 and 3.10 from the runs taken to steady state
    (scripts/long_run_table.py's JSON; one or more seeds per temperature). The rate of each run is
    `gransol mass-flow` with 0.2 s bins: from t_s where the steady test finds one, else over the
    run's second half. Cells give mean +- sample sd over the seeds (n); the change against 23 C
    gives +- its standard error from both temperatures' seed spreads (first-order propagation
    of the two means' standard errors; shown only where both have 2 or more seeds).
    thesis_beta1: {T in C: the thesis's half-width beta_1, g/s} (Table 3.9);
    thesis_diff_pct: {T in C: the thesis's inlet-outlet difference, %} (Table 3.10);
    thesis_ts: {T in C: the thesis's steady onset t_s, s} (Table 3.10; picked by eye there);
    period: the insertion period (s) whose runs are tabulated (runs at other periods are left out:
    the calibration's, calibration_lines)."""
    rate = steady_rate
    by_T = {}
    for k, e in long_runs.items():
        T = case_temperature_C(e["case"])
        if T is not None and same_period(run_period(k, e), period):
            by_T.setdefault(T, []).append((run_seed(k, e), e))
    if 23 not in by_T:
        return []
    for runs in by_T.values():
        runs.sort(key=lambda r: r[0])  # by seed
    stats = {T: mean_sd([rate(e)["mass_flow_g_per_s"] for _, e in runs]) for T, runs in by_T.items()}
    cell = lambda ms, fmt="{:.2f}", sdfmt="{:.2f}", unit="": (fmt.format(ms[0]) + unit + (f" +- {sdfmt.format(ms[1])}" if ms[1] is not None else "")
                                                               + f" ({ms[2]})")
    lines = [f"**Tables 3.9 and 3.10 from the runs taken to steady state** (insertion period {period:g} s; one contact loop; rate from `gransol mass-flow "
             "--bin 0.2`: from t_s where found, else the run's second half; mean +- sd over the seeds (n); the change "
             "against 23 C +- its standard error where both temperatures have 2 or more seeds):", "",
             "| T, C | seeds | run ends, s | binaries | window from, s | mass flow, g/s | change vs 23 C | thesis change "
             "| change of the inflow | t_s, s (seeds steady) | thesis t_s, s | dm/m_in | thesis dm/m_in | per seed, g/s (0.5 s windows from the rate's start: mean +- sd (n)) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    m23 = stats[23]
    # The inflow over the same window: where the strip still fills or drains (dm/m_in away from 0)
    # the outflow's change and the inflow's bracket the steady one (docs/cases/incline_hightemp.md, "Session 12").
    inflow = {T: mean_sd([rate(e)["mass_inflow_g_per_s"] for _, e in runs])[0] for T, runs in by_T.items()}
    for T in sorted(by_T):
        runs = by_T[T]
        ms = stats[T]
        if T == 23:
            ch = "-"
        else:
            c, se = ratio_change(ms, m23)
            ch = f"{c:+.1f}%"
            if ms[1] is not None and m23[1] is not None:
                ch += f" +- {se:.1f}"
        ich = "-" if T == 23 else f"{100 * (inflow[T] / inflow[23] - 1):+.1f}%"
        th = "-" if T == 23 or T not in thesis_beta1 else f"{100 * (thesis_beta1[T] / thesis_beta1[23] - 1):+.1f}%"
        dm = mean_sd([rate(e)["inlet_outlet_diff_pct"] for _, e in runs])
        thd = f"{thesis_diff_pct[T]:+.1f}%" if thesis_diff_pct and T in thesis_diff_pct else "-"
        ts = mean_sd([rate(e).get("t_steady_s") for _, e in runs])
        tsc = cell(ts) if ts else "not steady"
        tht = f"{thesis_ts[T]:.1f}" if thesis_ts and T in thesis_ts else "-"
        ends = "/".join(f"{e['t_end_s']:.1f}" for _, e in runs)
        bins = ", ".join(sorted({e["git_revision"] for _, e in runs}))
        froms = "/".join(f"{rate(e)['mass_flow_window_from_s']:.2f}" for _, e in runs)
        wcell = lambda e: (lambda ws: cell(ws) if ws else "no whole window")(window_spread(e, rate(e)["mass_flow_window_from_s"]))
        per = ", ".join(f"s{sd} {rate(e)['mass_flow_g_per_s']:.2f} ({wcell(e)})" for sd, e in runs)
        lines.append(f"| {T} | {len(runs)} | {ends} | {bins} | {froms} | {cell(ms)} | {ch} | {th} | {ich} | {tsc} | {tht} | {cell(dm, '{:+.1f}', '{:.1f}', '%')} | {thd} | {per} |")
    return lines


def calibration_lines(long_runs, target_g_s=EXPERIMENT_G_S, reference_period=DEFAULT_PERIOD_S):
    """Markdown lines for the insertion period's calibration at 23 C (issue: choose the period of
    regions 1-3 so the 23 C run gives the experiment's 12.7 g/s). Per period: the steady outflow of
    each seed (`gransol mass-flow --bin 0.2`, as in steady_change_lines), its mean, and the ratio to
    the reference period's run of the same seed (common random numbers: the seeds' spread, 2% at
    23 C, cancels from a ratio of paired runs). The period's predicted mean is the reference
    period's mean over all its seeds times the mean paired ratio. The period giving target_g_s is
    interpolated linearly between the two periods whose predicted means bracket it; none is given
    when no two do (extrapolating a flow-limited inlet is not safe)."""
    rate = steady_rate
    by_P = {}
    for k, e in long_runs.items():
        P = run_period(k, e)
        if case_temperature_C(e["case"]) == 23 and P is not None:
            by_P.setdefault(round(P, 9), {})[run_seed(k, e)] = e
    ref = next((by_P[P] for P in by_P if same_period(P, reference_period)), None)
    if ref is None or len(by_P) < 2:
        return []
    ref_mean = mean_sd([rate(e)["mass_flow_g_per_s"] for e in ref.values()])
    lines = [f"**The insertion period at 23 C** (regions 1-3; target {target_g_s:g} g/s, Table 3.9's experiment; steady outflow "
             "from `gransol mass-flow --bin 0.2`; paired ratio: against the same seed at the reference period "
             f"{reference_period:g} s; predicted mean: the reference's mean over its seeds times that ratio):", "",
             "| period, s | seeds | outflow per seed, g/s | inflow per seed, g/s | mean outflow, g/s | paired ratio | predicted mean, g/s | against the target |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    pred = {}
    for P in sorted(by_P):
        runs = by_P[P]
        seeds = sorted(runs)
        out = ", ".join(f"s{s} {rate(runs[s])['mass_flow_g_per_s']:.2f}" for s in seeds)
        inn = ", ".join(f"s{s} {rate(runs[s])['mass_inflow_g_per_s']:.2f}" for s in seeds)
        ms = mean_sd([rate(runs[s])["mass_flow_g_per_s"] for s in seeds])
        paired = [rate(runs[s])["mass_flow_g_per_s"] / rate(ref[s])["mass_flow_g_per_s"] for s in seeds if s in ref]
        if same_period(P, reference_period):
            r, pm = 1.0, ref_mean[0]
        elif paired:
            r = float(np.mean(paired))
            pm = ref_mean[0] * r
        else:
            r, pm = None, None
        if pm is not None:
            pred[P] = pm
        msd = f"{ms[0]:.2f}" + (f" +- {ms[1]:.2f}" if ms[1] is not None else "") + f" ({ms[2]})"
        lines.append(f"| {P:g} | {len(seeds)} | {out} | {inn} | {msd} | {'-' if r is None else f'{r:.4f} ({len(paired)})'} | "
                     f"{'-' if pm is None else f'{pm:.2f}'} | {'-' if pm is None else f'{100 * (pm / target_g_s - 1):+.1f}%'} |")
    Ps = sorted(pred)
    best = None
    for a, b in zip(Ps, Ps[1:]):
        ya, yb = pred[a] - target_g_s, pred[b] - target_g_s
        if ya == 0:
            best = a
        elif ya * yb < 0:
            best = a + (b - a) * ya / (ya - yb)
        if best is not None:
            break
    if best is None and Ps and pred[Ps[-1]] == target_g_s:
        best = Ps[-1]
    lines += ["", f"Period for {target_g_s:g} g/s by linear interpolation of the predicted means: "
              + (f"**{best:.4f} s**." if best is not None else "not bracketed by the periods run.")]
    return lines


def period_effect_lines(long_runs, reference_period=DEFAULT_PERIOD_S):
    """Markdown lines for the question the calibration leaves (docs/cases/incline_hightemp.md): does a
    change of the insertion period act alike at every temperature, so that Table 3.9's changes
    (ratios against 23 C) survive it? Per temperature T other than 23 C and period P other than the
    reference, over the seeds run at T and at 23 C at both periods (common random numbers, as in
    calibration_lines): the paired outflow ratio P / reference at T and at 23 C, their quotient
    (1 where the period acts alike), and the change against 23 C at each period. Rates as in
    steady_change_lines (`gransol mass-flow --bin 0.2`); none when no such quadruple of runs exists."""
    rate = lambda e: steady_rate(e)["mass_flow_g_per_s"]
    runs = {}
    for k, e in long_runs.items():
        T, P = case_temperature_C(e["case"]), run_period(k, e)
        if T is not None and P is not None:
            runs[(T, round(P, 9), run_seed(k, e))] = rate(e)
    ref = next((P for (_, P, _) in runs if same_period(P, reference_period)), None)
    if ref is None:
        return []
    rows = []
    for (T, P, s) in sorted(runs):
        if T == 23 or same_period(P, ref) or any(q not in runs for q in ((T, ref, s), (23, P, s), (23, ref, s))):
            continue
        rT, r23 = runs[(T, P, s)] / runs[(T, ref, s)], runs[(23, P, s)] / runs[(23, ref, s)]
        rows.append(f"| {T} | {P:g} | {s} | {runs[(T, P, s)]:.2f} | {runs[(T, ref, s)]:.2f} | {rT:.4f} | {r23:.4f} | {rT / r23:.4f} | "
                    f"{100 * (runs[(T, ref, s)] / runs[(23, ref, s)] - 1):+.1f}% | {100 * (runs[(T, P, s)] / runs[(23, P, s)] - 1):+.1f}% |")
    if not rows:
        return []
    return [f"**The insertion period at other temperatures** (paired by seed against the reference period {ref:g} s and against "
            "23 C; steady outflow from `gransol mass-flow --bin 0.2`, full width; quotient 1: the period acts alike at T and at 23 C):", "",
            "| T, C | period, s | seed | outflow at the period, g/s | outflow at the reference, g/s | ratio at T | ratio at 23 C | "
            "quotient | change vs 23 C at the reference | change vs 23 C at the period |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"] + rows


def calibrated_figure_name(form, period):
    """The file name of scripts/figure3_7.py's plot of a form's runs at its calibrated period."""
    return f"figure3_7_{form}_P{period:g}.png"


SPREAD_JSON = "incline_spread.json"  # scripts/window_rates.py --json output, beside the report
# scripts/long_run_table.py --json output for the check_spread runs, beside the report: their steady
# Tables 3.9-3.10 (t_s, dm/m_in), kept apart from incline_long.json (the strip's) since both group by
# the case's temperature
SPREAD_LONG_JSON = "incline_spread_long.json"
# scripts/figure3_7.py of the check_spread runs, beside the report (they run at the LIGGGHTS form's calibrated period)
SPREAD_FIGURE = f"figure3_7_spread_P{CALIBRATED_PERIOD_S['liggghts']:g}.png"
GEOMETRY_NAMES = {"quick": "strip (quick form)", "check_spread": "check_spread (lane beyond L1)"}


def spread_lines(spread):
    """The report's lines for the lateral-spreading check (docs/cases/incline_hightemp.md, sessions
    22-23): per geometry and temperature, the outflow and inflow over one fixed window (mean +- sd
    over the seeds, scripts/window_rates.py), and the change against 23 C of the same geometry
    (+- its standard error where both have 2 or more seeds) beside the thesis's Table 3.9 change.
    `spread` is window_rates.py's JSON ({"rows", "groups"})."""
    groups = []
    for g in spread["groups"]:
        m = re.match(r"incline_hightemp_(\w+?)_(\d+)C$", g["case"] or "")
        if m and m.group(1) in GEOMETRY_NAMES:
            groups.append((m.group(1), int(m.group(2)), g))
    if not groups:
        return []
    span = spread["rows"][0]["span_s"]
    b1 = {T: v[0] for T, v in TABLE_3_9.items()}
    lines = [f"**The lateral-spreading check** (mass out and in over {span[0]:g}-{span[1]:g} s, full width, g/s; "
             "mean +- sd over the seeds (n); one window for every run, since the slow 800 C runs have no steady onset; "
             "`scripts/window_rates.py --json docs/report/" + SPREAD_JSON + "`, docs/cases/incline_hightemp.md "
             "\"check_spread\"):", "",
             "| geometry | T, C | period, s | seeds | out, g/s | in, g/s | change vs 23 C (same geometry) | thesis change |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    ref = {(geo, tuple(g["period_s"])): g for geo, T, g in groups if T == 23}
    for geo, T, g in sorted(groups, key=lambda x: (list(GEOMETRY_NAMES).index(x[0]), x[1])):
        (mo, so), (mi, si), n = g["out_span_kg_s"], g["in_span_kg_s"], g["n"]
        cell = lambda m, s: f"{m * 1e3:.2f}" + (f" +- {s * 1e3:.2f}" if s is not None else "") + f" ({n})"
        r = ref.get((geo, tuple(g["period_s"])))
        change = "-"
        if T != 23 and r is not None:
            (m0, s0), n0 = r["out_span_kg_s"], r["n"]
            c, se = ratio_change([mo, so, n], [m0, s0, n0])
            change = f"{c:+.1f}%"
            if so is not None and s0 is not None:
                change += f" +- {se:.1f}"
        thesis = f"{(b1[T] / b1[23] - 1) * 100:+.1f}%" if T != 23 and T in b1 else "-"
        lines.append(f"| {GEOMETRY_NAMES[geo]} | {T} | {' '.join(f'{p:g}' for p in g['period_s'])} | "
                     f"{','.join(map(str, g['seeds']))} | {cell(mo, so)} | {cell(mi, si)} | {change} | {thesis} |")
    return lines


def thesis_steady_values():
    """The thesis's Tables 3.9-3.10 in steady_change_lines's argument form: ({T: beta_1}, {T: dm/m_in %}, {T: t_s})."""
    return ({T: b1 for T, (b1, _) in TABLE_3_9.items()}, {T: d for T, (_, d) in TABLE_3_10.items()},
            {T: ts for T, (ts, _) in TABLE_3_10.items()})


def slope_figure_lines(what, fig, alt):
    """The report's lines linking a scripts/figure3_7.py plot: a caption naming `what`, then the image."""
    return ["", f"{what}, per seed, beside the thesis's slopes (dashed: 2 beta_1 of Table 3.9 "
            "through the seeds' mean at 2.5 s; intercepts not compared; `scripts/figure3_7.py`):", "", f"![{alt}]({fig})"]


def steady_section(long_runs, figures_dir=None):
    """The report's lines for the runs taken past 2.5 s: their table, then per form of CDT's torque
    (docs/contact_models.md; the shear-plane form's runs first, without a heading when they are the
    only ones) Tables 3.9-3.10 at the default insertion period and (where its 23 C runs exist) at
    that form's calibrated one, the period's calibration at 23 C where other periods were run, and
    the period's effect at other temperatures.
    figures_dir: where the report lives; a calibrated period's table is followed by its Figure 3.7
    plot (calibrated_figure_name) when that file is there.
    scripts/report_thesis.py writes them; scripts/update_steady_section.py rewrites them in place."""
    lines = long_run_lines(long_runs)
    th = thesis_steady_values()
    forms = [f for f in CDT_FORMS if runs_of_form(long_runs, f)]
    for form in forms:
        runs = runs_of_form(long_runs, form)
        if forms != ["shear_plane"]:
            lines += ["", f"**CDT torque form `{form}`** (`contact.cdt_normalisation`, docs/contact_models.md"
                      + ("; gransol's form until session 20, every run before it" if form == "shear_plane" else
                         "; LIGGGHTS 3.8's, the default since session 20") + "):"]
        steady = steady_change_lines(runs, *th)
        if steady:
            lines += [""] + steady
        P = CALIBRATED_PERIOD_S.get(form)
        steady_cal = steady_change_lines(runs, *th, period=P) if P is not None else []
        if steady_cal:
            n = {T: sum(1 for k, e in runs.items() if case_temperature_C(e["case"]) == T
                        and same_period(run_period(k, e), P)) for T in TABLE_3_9}
            todo = [f"{T} C ({3 - n[T]})" for T in sorted(n) if n[T] < 3]
            lines += ["", f"At the calibrated period, {P:g} s (the 23 C calibration below; every temperature "
                      "rerun at it, 3 seeds each, before the cases switch to it): "
                      + ("all 5 temperatures have 3 seeds." if not todo else "rerun in progress, seeds still to run: " + ", ".join(todo) + "."), ""]
            lines += steady_cal
            fig = calibrated_figure_name(form, P)
            if figures_dir is not None and os.path.exists(os.path.join(figures_dir, fig)):
                lines += slope_figure_lines(f"Mass out at {P:g} s", fig, f"mass out at the calibrated period, {form} form")
        cal = calibration_lines(runs)
        if cal:
            lines += [""] + cal
        pe = period_effect_lines(runs)
        if pe:
            lines += [""] + pe
    if figures_dir is not None and os.path.exists(os.path.join(figures_dir, SPREAD_JSON)):
        with open(os.path.join(figures_dir, SPREAD_JSON)) as fh:
            sp = spread_lines(json.load(fh))
        if sp:
            lines += [""] + sp
    if figures_dir is not None and os.path.exists(os.path.join(figures_dir, SPREAD_LONG_JSON)):
        with open(os.path.join(figures_dir, SPREAD_LONG_JSON)) as fh:
            ssl = spread_steady_lines(json.load(fh))
        lines += ssl
        if ssl and os.path.exists(os.path.join(figures_dir, SPREAD_FIGURE)):
            lines += slope_figure_lines("Mass out of the check_spread runs", SPREAD_FIGURE, "mass out of the check_spread runs")
    return lines


def spread_steady_lines(spread_long):
    """The report's steady-state Tables 3.9-3.10 for the check_spread runs (scripts/long_run_table.py's
    JSON of them, at the calibrated period of LIGGGHTS's CDT form), in steady_change_lines's form,
    under a heading; none when the JSON has no 23 C run at that period."""
    runs = {k: e for k, e in spread_long.items() if "check_spread" in e["case"]}
    steady = steady_change_lines(runs, *thesis_steady_values(), period=CALIBRATED_PERIOD_S["liggghts"])
    if not steady:
        return []
    return ["", "**The check_spread runs at steady state** (the lane beyond L1; `scripts/long_run_table.py --until 2.5 --json docs/report/"
            + SPREAD_LONG_JSON + "`; a run whose dm/m_in is well below 0 still fills its lane, and its outflow is a lower bound):", ""] + steady


def rewrite_heading_section(report, title, section, what, check=False):
    """Replaces, in the Markdown file REPORT, the section from its line TITLE (exactly one such line)
    to the next "## " heading or the end by the lines SECTION (its heading first). With CHECK, writes
    nothing and returns whether the file already says that. WHAT names the section in the messages.
    Returns (ok, message); a report without exactly one TITLE line raises SystemExit."""
    text = open(report).read().rstrip("\n").split("\n")
    starts = [i for i, l in enumerate(text) if l == title]
    if len(starts) != 1:
        raise SystemExit(f"{report}: expected one line '{title}', found {len(starts)}")
    a = starts[0]
    b = next((i for i in range(a + 1, len(text)) if text[i].startswith("## ")), len(text))
    section = list(section)
    while section and section[-1] == "":
        section.pop()
    new = text[:a] + section + ([""] + text[b:] if b < len(text) else [])
    if check:
        same = new == text
        return same, f"report's {what} section {'matches' if same else 'differs from'} the JSON"
    open(report, "w").write("\n".join(new) + "\n")
    return True, f"rewrote lines {a + 1}-{b} of {report}"


def rewrite_marked_block(report, start, end, block, what, check=False, insert=False):
    """Replaces, in the Markdown file REPORT, the lines from the one starting with START up to (not
    including) the first line after it starting with END by the lines BLOCK. With INSERT, a report
    without a START line gets BLOCK inserted before its one END line. With CHECK, writes nothing and
    returns whether the file already says that. WHAT names the block in the messages. Returns (ok,
    message); a report whose markers are missing or repeated raises SystemExit."""
    text = open(report).read().rstrip("\n").split("\n")
    starts = [i for i, l in enumerate(text) if l.startswith(start)]
    if len(starts) > 1 or (not starts and not insert):
        raise SystemExit(f"{report}: expected one line starting '{start}', found {len(starts)}")
    if starts:
        a = starts[0]
        ends = [i for i in range(a, len(text)) if text[i].startswith(end)]
        if not ends:
            raise SystemExit(f"{report}: no line starting '{end}' after line {a + 1}")
    else:
        ends = [i for i, l in enumerate(text) if l.startswith(end)]
        if len(ends) != 1:
            raise SystemExit(f"{report}: expected one line starting '{end}', found {len(ends)}")
        a = ends[0]
    b = ends[0]
    new = text[:a] + list(block) + text[b:]
    if check:
        same = new == text
        return same, f"report's {what} {'matches' if same else 'differs from'} the JSON"
    open(report, "w").write("\n".join(new) + "\n")
    return True, f"rewrote lines {a + 1}-{b} of {report}"

# The E/1e3 check from t = 0 against the quick strip (docs/cases/incline_hightemp.md, "Session 31"
# and "Session 39"): both read from scripts/long_run_table.py's records, so the tables outlive the
# run directories. STIFF_TITLE starts the report's block; it ends before STIFF_END.
STIFF_TITLE = "**The quick form (E/1e4) against E/1e3 from t = 0**"
STIFF_END = "**Runs taken past 2.5 s**"
STIFF_WINDOW_EDGES = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5)
STIFF_SPAN_S = (2.5, 3.5)  # the steady window every run of the check reaches (the cases' duration 3.5 s)
STIFF_LATE_SPAN_S = (3.5, 5.0)  # past it, where the 800 C quick seeds were taken (session 29)
STIFF_RECORD = "incline_stiff.json"
STIFF_LATE_RECORD = "incline_stiff_late.json"  # E/1e3 runs continued past 3.5 s, in directories of their own
SPREAD_STIFF_RECORD = "incline_spread_stiff.json"  # check_spread at E/1e3 (run.name check_spread_stiff_<T>C)
SPREAD_RECORD = "incline_spread_long.json"  # check_spread at E/1e4 (sessions 23-25)


def quick_records(report_dir):
    """The quick-strip records the E/1e3 block compares with: incline_long_<T>C_history_fix.json"""
    return sorted(glob.glob(os.path.join(report_dir, "incline_long_*C_history_fix.json")))


def load_records(paths):
    """One dict of scripts/long_run_table.py records from several JSON files; a run directory in two is an error"""
    out = {}
    for p in paths:
        for k, v in json.load(open(p)).items():
            if k in out:
                raise SystemExit(f"{p}: run {k} is already in another record")
            out[k] = v
    return out


def record_windows(entry):
    """(start, end, window) of a scripts/long_run_table.py record's windows in time order, start and end
    the rows' own times (s): a window's rate is taken between the first rows at or after its edges, so
    its start is the previous window's to_s (0 for the first), which may differ from its nominal
    from_s by a fraction of a row interval."""
    ws = sorted(entry["windows"], key=lambda w: w["from_s"])
    return [(ws[i - 1]["to_s"] if i else 0.0, w["to_s"], w) for i, w in enumerate(ws)]


EDGE_TOL_S = 1e-3  # a window edge matches a time within this (the rows are 0.01 s apart)


def window_rate(entry, a, b, key="outflow_g_s"):
    """Full-width rate (g/s) over [a, b] (s) from a record's windows: their rates weighted by their
    durations, over the windows lying inside [a, b], which must cover it; else None."""
    ws = [(s, e, w) for s, e, w in record_windows(entry) if s >= a - EDGE_TOL_S and e <= b + EDGE_TOL_S]
    if not ws or abs(ws[0][0] - a) > EDGE_TOL_S or abs(ws[-1][1] - b) > EDGE_TOL_S:
        return None
    return sum(w[key] * (e - s) for s, e, w in ws) / (ws[-1][1] - ws[0][0])


def mass_out_at(entry, t):
    """Full-width mass out (g) at time t (s), the sum of the record's windows' outflow x duration up
    to t, which must be a window's end; else None."""
    m = 0.0
    for s, e, w in record_windows(entry):
        m += w["outflow_g_s"] * (e - s)
        if abs(e - t) <= EDGE_TOL_S:
            return m
        if e > t:
            return None
    return None


def ratio_change(a, b):
    """100 (a / b - 1) and its standard error in points, a and b [mean, sd, n] of independent seed
    sets: first-order error propagation, SE(a/b) = (a/b) sqrt(sd_a^2 / (n_a a^2) + sd_b^2 / (n_b b^2))."""
    r = a[0] / b[0]
    v = (a[1] ** 2 / a[2] / a[0] ** 2 if a[1] is not None else 0.0) + (b[1] ** 2 / b[2] / b[0] ** 2 if b[1] is not None else 0.0)
    return 100 * (r - 1), 100 * r * math.sqrt(v)


def difference_in_se(a, b):
    """(a - b) / SE of the difference for two independent seed sets [mean, sd, n]; None without both spreads"""
    if a[1] is None or b[1] is None:
        return None
    return (a[0] - b[0]) / math.sqrt(a[1] ** 2 / a[2] + b[1] ** 2 / b[2])


def _stiff_groups(records, kind):
    """{(T in C, insertion period in s): [records sorted by seed]} of the records whose case name ends
    with _KIND_<T>C"""
    g = {}
    for k, e in records.items():
        if not re.search(rf"_{re.escape(kind)}_\d+C$", e["case"]):  # check_spread must not take check_spread_stiff
            continue
        T = case_temperature_C(e["case"])
        if T is not None:
            g.setdefault((T, run_period(k, e)), []).append(dict(e, seed=run_seed(k, e)))
    return {key: sorted(v, key=lambda e: e["seed"]) for key, v in g.items()}


def _stiff_table(gs, gq, edges, span, with_mass_out, names=("E/1e3", "quick (E/1e4)")):
    """The rows of one E/1e3-against-quick table (see stiff_check_lines) over the 0.5 s windows
    between EDGES and the span SPAN; returns (lines, {T: {"stiff"/"quick": [mean, sd, n]}}) of the
    outflow over SPAN."""
    a, b = span
    wins = list(zip(edges[:-1], edges[1:]))
    f2 = lambda v: "-" if v is None else f"{v:.2f}"
    ms = lambda v: "-" if v is None else (f"{v[0]:.2f} +- {v[1]:.2f}" if v[1] is not None else f"{v[0]:.2f}")
    head = (["T, C", "run", "seeds"] + [f"out {x:g}-{y:g} s" for x, y in wins]
            + [f"**out {a:g}-{b:g} s**", f"in {a:g}-{b:g} s"] + (["mass out at 1.0 / 2.0 s, g"] if with_mass_out else [])
            + [f"held at {b:g} s, g", "`mass-flow --bin 0.2` (t_s; run end)"])
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    summary = {}
    for key in sorted(gs):
        T, period = key
        quick_runs = next((v for k, v in gq.items() if k[0] == T and same_period(k[1], period)), [])
        rows = [(f"{names[0]} seed {e['seed']}", [e]) for e in gs[key]] + ([(f"**{names[0]}**", gs[key])] if len(gs[key]) > 1 else [])
        if quick_runs:
            rows.append((names[1], quick_runs))
        for form, runs in (("stiff", gs[key]), ("quick", quick_runs)):
            if runs:
                summary.setdefault(T, {})[form] = mean_sd([window_rate(e, a, b) for e in runs])
                summary[T][form + "_in"] = mean_sd([window_rate(e, a, b, "inflow_g_s") for e in runs])
        for label, runs in rows:
            one = len(runs) == 1
            cell = (lambda vals: f2(vals[0])) if one else (lambda vals: ms(mean_sd(vals)))
            c = [str(T), label, ", ".join(str(e["seed"]) for e in runs)]
            c += [cell([window_rate(e, x, y) for e in runs]) for x, y in wins]
            span_out = [window_rate(e, a, b) for e in runs]
            c += [cell(span_out) if one else "**" + cell(span_out) + "**", cell([window_rate(e, a, b, "inflow_g_s") for e in runs])]
            if with_mass_out:
                c += [cell([mass_out_at(e, 1.0) for e in runs]) + " / " + cell([mass_out_at(e, 2.0) for e in runs])]
            c += [cell([next((w["held_g"] for w in e["windows"] if abs(w["to_s"] - b) <= EDGE_TOL_S), None) for e in runs])]
            mf = [steady_rate(e) for e in runs]
            if one:
                ts = mf[0]["t_steady_s"]
                c += [f"{mf[0]['mass_flow_g_per_s']:.2f} ({'not steady' if ts is None else f'{ts:.2f} s'}; {runs[0]['t_end_s']:.1f} s)"]
            else:
                ends = sorted({round(e["t_end_s"], 1) for e in runs})
                c += [ms(mean_sd([m["mass_flow_g_per_s"] for m in mf])) + f" ({sum(m['t_steady_s'] is not None for m in mf)} of "
                      f"{len(mf)} steady; {'/'.join(f'{x:.1f}' for x in ends)} s)"]
            lines.append("| " + " | ".join(c) + " |")
    return lines, summary


def _against_quick_lines(summary, span, names=("E/1e3", "quick")):
    """E/1e3 against quick (NAMES), per temperature, for the outflow and the inflow over SPAN"""
    out = []
    for T, s in sorted(summary.items()):
        for what, suffix in (("out", ""), ("in", "_in")):
            if s.get("stiff" + suffix) and s.get("quick" + suffix):
                c, err = _difference_and_se_words(s["stiff" + suffix], s["quick" + suffix], names)
                out.append(f"- {T} C, {what} {span[0]:g}-{span[1]:g} s: {names[0]} against {names[1]} {c:+.1f}% ({err}).")
    return out


def _difference_and_se_words(a, b, names):
    """(100 (a / b - 1), the words for its SE) for [mean, sd, n] of the forms NAMES: the difference
    in standard errors where both sides have a seed spread, no SE with one seed on each side, and
    which side has one seed otherwise."""
    c, se = ratio_change(a, b)
    z = difference_in_se(a, b)
    one = [n for n, v in zip(names, (a, b)) if v[1] is None]
    err = ("one seed each, so no SE" if len(one) == 2 else f"SE {se:.1f} points"
           + (f"; the difference is {z:+.1f} standard errors" if z is not None else
              f"; one seed of {one[0]}, so the SE holds only the other side's seed spread"))
    return c, err


def _change_from_23C(T, hot, cold):
    """(100 (hot / cold - 1), the words for its SE) for [mean, sd, n] at T and at 23 C: no SE with
    one seed on each side, and said so where only one side has a seed spread."""
    c, se = ratio_change(hot, cold)
    spread = [t for t, v in ((T, hot), (23, cold)) if v[1] is not None]
    err = ("one seed each, so no SE" if not spread else f"SE {se:.1f} points" +
           ("" if len(spread) == 2 else f", from the seed spread at {spread[0]} C alone"))
    return c, err


def _against_23C_lines(summary, span, names=("E/1e3", "quick (E/1e4)")):
    """Each form's outflow change over SPAN from 23 C to every other temperature in SUMMARY (of
    _stiff_table), the quick form (NAMES[1]) first: Table 3.9's column; nothing without 23 C."""
    if 23 not in summary:
        return []
    out = []
    for T, s in sorted(summary.items()):
        if T == 23:
            continue
        for form, name in (("quick", names[1]), ("stiff", names[0])):
            if s.get(form) and summary[23].get(form):
                hot, cold = s[form], summary[23][form]
                c, err = _change_from_23C(T, hot, cold)
                out.append(f"- {T} C against 23 C, out {span[0]:g}-{span[1]:g} s, {name}: {c:+.1f}% ({err}; "
                           f"{hot[2]} and {cold[2]} seeds).")
    return out


def stiff_check_lines(stiff, quick, span=STIFF_SPAN_S, late=None, late_span=STIFF_LATE_SPAN_S, spread_stiff=None, spread=None):
    """The block of the report comparing the E/1e3 strip from t = 0 (check_stiff_<T>C, records in
    STIFF) with the quick strip's seeds (quick_<T>C at the same insertion period, records in QUICK),
    per temperature: each E/1e3 seed's full-width outflow per 0.5 s window and over SPAN (s), the
    inflow over SPAN, the mass out at 1 and 2 s, the mass held at SPAN's end and `mass-flow --bin 0.2`;
    mean +- sample sd per form; then the E/1e3 - quick difference in standard errors and each form's
    change from 23 C. LATE (records of E/1e3 runs continued past SPAN, in their own directories) adds
    a table over LATE_SPAN against the quick seeds that reach it. SPREAD_STIFF (check_spread at E/1e3,
    case names check_spread_stiff_<T>C) adds a table over SPAN against check_spread's E/1e4 runs in SPREAD.
    Runs are grouped by temperature (the case name's _<T>C) and insertion period."""
    gs, gq = _stiff_groups(stiff, "check_stiff"), _stiff_groups(quick, "quick")
    a, b = span
    lines = [STIFF_TITLE + f" (the Chapter 3 strip ten times stiffer, dt 5e-7 s, against the quick strip's E/1e4; "
             "every run from the empty plane; full width, g/s; `scripts/long_run_table.py` records "
             "docs/report/incline_stiff.json and incline_long_<T>C_history_fix.json; mean +- sample sd over the seeds; "
             "`scripts/update_stiff_section.py`, docs/cases/incline_hightemp.md \"Session 39\" to \"Session 43\"):", ""]
    table, summary = _stiff_table(gs, gq, [x for x in STIFF_WINDOW_EDGES if x <= b + 1e-9], span, True)
    lines += table + [""] + _against_quick_lines(summary, span) + _against_23C_lines(summary, span)
    if late:
        la, lb = late_span
        gl = _stiff_groups(late, "check_stiff")
        gq_late = {k: [e for e in v if e["t_end_s"] >= lb - EDGE_TOL_S] for k, v in gq.items()}
        edges = [round(la + 0.5 * i, 6) for i in range(int(round((lb - la) / 0.5)) + 1)]
        table, late_summary = _stiff_table(gl, {k: v for k, v in gq_late.items() if v}, edges, late_span, False)
        lines += ["", f"Past {b:g} s: E/1e3 runs continued from their {b:g} s checkpoints to {lb:g} s "
                  "(docs/report/incline_stiff_late.json), against the quick seeds that reach it:", ""]
        lines += table + [""] + _against_quick_lines(late_summary, late_span)
    if spread_stiff:
        gss = _stiff_groups(spread_stiff, "check_spread_stiff")
        gsq = _stiff_groups(spread or {}, "check_spread")
        table, sp_summary = _stiff_table(gss, gsq, [x for x in STIFF_WINDOW_EDGES if x <= b + 1e-9], span, True,
                                         ("check_spread E/1e3", "check_spread E/1e4"))
        revs = lambda groups: ", ".join(sorted({str(e.get("git_revision")) for k, v in groups.items()
                                                 if any(k[0] == g[0] for g in gss) for e in v}))
        lines += ["", "With room to spread (`check_spread_<T>C.toml` at E/1e3, dt 5e-7 s, outlet removal within 300 steps, "
                  f"run as `check_spread_stiff_<T>C` (docs/report/incline_spread_stiff.json; binary {revs(gss)}), against "
                  f"check_spread at E/1e4 (docs/report/incline_spread_long.json; binaries {revs(gsq)}):", ""]
        sp_names = ("check_spread E/1e3", "check_spread E/1e4")
        lines += table + [""] + _against_quick_lines(sp_summary, span, sp_names) + _against_23C_lines(sp_summary, span, sp_names)
        lines += _spread_late_lines(gss, gsq, span, late_span, sp_summary, sp_names)
    return lines + [""]


def _spread_late_lines(gss, gsq, span, late_span, sp_summary, names):
    """check_spread at E/1e3 past SPAN: the runs that reach LATE_SPAN's end (continued in their own
    directories from SPAN's end, their records' windows running on, or run to it from the start),
    against the E/1e4 check_spread seeds that reach it; where no E/1e4 seed does (they ended with
    SPAN), the E/1e3 late rate against the E/1e4 rate over SPAN, said to be two windows. [] when no E/1e3 check_spread run reaches LATE_SPAN's end."""
    la, lb = late_span
    reach = lambda groups: {k: r for k, r in ((k, [e for e in v if e["t_end_s"] >= lb - EDGE_TOL_S]) for k, v in groups.items()) if r}
    gl = reach(gss)
    if not gl:
        return []
    edges = [round(la + 0.5 * i, 6) for i in range(int(round((lb - la) / 0.5)) + 1)]
    table, late_summary = _stiff_table(gl, reach(gsq), edges, late_span, False, names)
    out = ["", f"check_spread at E/1e3 past {span[1]:g} s: the runs that reach {lb:g} s (continued in their directories "
           f"from their {span[1]:g} s final.h5, or run to {lb:g} s from the start), against the E/1e4 check_spread seeds "
           "that reach it:", ""]
    out += table + [""] + _against_quick_lines(late_summary, late_span, names)
    for T, s in sorted(late_summary.items()):
        early = sp_summary.get(T, {}).get("quick")
        if s.get("quick") or not s.get("stiff") or not early:
            continue
        c, err = _difference_and_se_words(s["stiff"], early, names)
        out.append(f"- {T} C: {names[0]} over {la:g}-{lb:g} s against {names[1]} over {span[0]:g}-{span[1]:g} s (its runs end "
                   f"at {span[1]:g} s): {c:+.1f}% ({err}; {s['stiff'][2]} and {early[2]} seeds).")
    out += _against_23C_lines(late_summary, late_span, names)  # the same late window on both sides, where a hot run reaches it
    out += _against_late_23C_lines(sp_summary, late_summary, span, late_span, names[0])
    return out


def _against_late_23C_lines(summary, late_summary, span, late_span, name):
    """Table 3.9's changes read with the 23 C plane no longer filling: each temperature's NAME rate
    over SPAN (SUMMARY, of _stiff_table) against the 23 C NAME rate over LATE_SPAN (LATE_SUMMARY).
    At E/1e3 the 23 C check_spread outflow is further under its inflow over 2.5-3.5 s than over
    3.5-5 s (the report's block has both; docs/cases/incline_hightemp.md, "Session 42"). The two
    windows differ: a hotter strip still filling over SPAN (600 C, "Session 43") is read low
    against the later 23 C rate. [] without a 23 C NAME run that reaches LATE_SPAN's end."""
    cold = late_summary.get(23, {}).get("stiff")
    if not cold:
        return []
    out = []
    for T, s in sorted(summary.items()):
        hot = s.get("stiff")
        if T == 23 or not hot:
            continue
        c, err = _change_from_23C(T, hot, cold)
        out.append(f"- {T} C over {span[0]:g}-{span[1]:g} s against 23 C over {late_span[0]:g}-{late_span[1]:g} s, {name}: "
                   f"{c:+.1f}% ({err}; {hot[2]} and {cold[2]} seeds).")
    return out


def stiff_block(report_dir, stiff=None, quick=None, late=None, spread_stiff=None, spread=None,
                span=STIFF_SPAN_S, late_span=STIFF_LATE_SPAN_S):
    """stiff_check_lines from the record files (paths; each defaults to its name in REPORT_DIR, and
    QUICK to quick_records(REPORT_DIR)); the late and check_spread tables only where their records
    exist. [] without the E/1e3 record or a quick one. The one reader of those files for
    scripts/update_stiff_section.py and scripts/report_thesis.py."""
    path = lambda given, name: given or os.path.join(report_dir, name)
    opt = lambda p: json.load(open(p)) if os.path.exists(p) else None
    stiff_rec, quick = opt(path(stiff, STIFF_RECORD)), quick or quick_records(report_dir)
    if stiff_rec is None or not quick:
        return []
    spread_stiff_rec = opt(path(spread_stiff, SPREAD_STIFF_RECORD))
    return stiff_check_lines(stiff_rec, load_records(quick), span, opt(path(late, STIFF_LATE_RECORD)), late_span,
                             spread_stiff_rec, opt(path(spread, SPREAD_RECORD)) if spread_stiff_rec else None)
