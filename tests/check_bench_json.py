#!/usr/bin/python3
"""`gransol bench --json --repeat 3` on a tiny bed (tests/bench_tiny.toml): the JSON's keys, one
rate per round and thread count, the medians and bests taken over those rounds, and each
thread count's median speedup the median of its per-round ratios, the loops' load imbalance, and
--even-split. Checks the report, not the speed.

Usage: check_bench_json.py GRANSOL CASE CACHE_DIR
"""
import json, shutil, statistics, subprocess, sys

gransol, case, cache = sys.argv[1:4]
shutil.rmtree(cache, ignore_errors=True)
out = subprocess.run([gransol, "bench", "--json", "--case", case, "--cache", cache, "--steps", "20", "--repeat", "3",
                      "--max-threads", "2"], check=True, capture_output=True, text=True).stdout
j = json.loads(out)
failures = []


def check(what, ok):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


check("keys", all(k in j for k in ("particles", "steps", "rounds", "results", "particle_steps_per_s", "speedup_2_over_1")))
check("rounds and steps as asked", j["rounds"] == 3 and j["steps"] == 20 and j["particles"] > 100)
res = {r["threads"]: r for r in j["results"]}
check("one result per thread count", sorted(res) == [1, 2])
for t, r in res.items():
    v = r["rounds_particle_steps_per_s"]
    check(f"{t} thread(s): three rounds, median and best of them", len(v) == 3 and
          abs(r["particle_steps_per_s"] - statistics.median(v)) <= 1e-5 * max(v) and abs(r["best_particle_steps_per_s"] - max(v)) <= 1e-5 * max(v))
    check(f"{t} thread(s): the summary's rate is the median", abs(j["particle_steps_per_s"][str(t)] - r["particle_steps_per_s"]) <= 1e-5 * max(v))
ratios = [b / a for a, b in zip(res[1]["rounds_particle_steps_per_s"], res[2]["rounds_particle_steps_per_s"])]
check("speedup: median of the per-round ratios", abs(j["speedup_2_over_1"] - statistics.median(ratios)) <= 2e-3 * statistics.median(ratios)
      and res[1]["speedup_over_1_median"] == 1)
for t, r in res.items():
    check(f"{t} thread(s): load imbalance of the pair and particle loops reported, >= 0",
          all(k in r and r[k] >= 0 for k in ("pair_loop_imbalance_median", "particle_loop_imbalance_median")))
check("one thread: the loops' thread time over one thread's is 1", res[1].get("loop_thread_time_over_1_median") in (0, 1))
check("one thread: no imbalance", res[1]["pair_loop_imbalance_median"] == 0 and res[1]["particle_loop_imbalance_median"] == 0)
check("shares re-cut by default", j.get("thread_shares") == "balanced")
even = json.loads(subprocess.run([gransol, "bench", "--json", "--case", case, "--cache", cache, "--steps", "5", "--even-split"],
                                 check=True, capture_output=True, text=True).stdout)
check("--even-split reported", even.get("thread_shares") == "even")
bad = subprocess.run([gransol, "bench", "--case", case, "--cache", cache, "--repeat", "0"], capture_output=True, text=True)
check("--repeat 0 refused", bad.returncode != 0 and "repeat" in bad.stderr)
if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all bench checks passed")
