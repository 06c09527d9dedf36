#!/usr/bin/python3
"""ctest: the small diagnosis selfcheck (cases/diagnosis/selfcheck_small.toml) must rank the
withheld effect first in every trial, answer 'no significant gap' for the no-effect trial, and
report the shrinkage within 15% of the true value."""
import json, subprocess, sys
gransol, spec, out = sys.argv[1:4]
subprocess.run([gransol, "diagnose", "selfcheck", spec, "--out", out, "--jobs", "2"], check=True)
r = json.load(open(out + "/selfcheck.json"))
for t in r["trial_results"]:
    print(t["withheld"], "->", t["answer"], "| shrink reported", t["reported_shrink"], "true", t["true_shrink"])
ok = r["ranked_first_fraction"] == 1.0 and r["no_gap_fraction"] == 1.0 and r["shrink_within_15pct_fraction"] == 1.0
sys.exit(0 if ok else 1)
