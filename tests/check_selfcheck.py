#!/usr/bin/python3
"""ctest: the small diagnosis selfcheck (cases/diagnosis/selfcheck_small.toml) must rank the
withheld effect first in every trial, answer 'no significant gap' for the no-effect trial, and
report the shrinkage within 15% of the true value; and the design-power prediction (analysis/gap.hpp)
must call each of these trials' effects likely to be found (p_first > 0.5), as they are."""
import json, shutil, subprocess, sys
gransol, spec, out = sys.argv[1:4]
# `gransol diagnose` reuses the completed runs it finds in OUT (a resumable campaign); a test must not
# pass on runs an earlier binary made, so it starts from an empty directory every time.
shutil.rmtree(out, ignore_errors=True)
subprocess.run([gransol, "diagnose", "selfcheck", spec, "--out", out, "--jobs", "2"], check=True)
r = json.load(open(out + "/selfcheck.json"))
for t in r["trial_results"]:
    print(t["withheld"], "->", t["answer"], "| shrink reported", t["reported_shrink"], "true", t["true_shrink"],
          "| predicted p_first", t.get("predicted_p_first"))
ok = r["ranked_first_fraction"] == 1.0 and r["no_gap_fraction"] == 1.0 and r["shrink_within_15pct_fraction"] == 1.0
ok = ok and all(t["predicted_p_first"] is not None and t["predicted_p_first"] > 0.5
                for t in r["trial_results"] if t["withheld"] != "none")
sys.exit(0 if ok else 1)
