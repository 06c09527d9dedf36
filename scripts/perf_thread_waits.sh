#!/bin/bash
# Where the two threads of a gransol run wait (docs/performance.md, "Session 28").
# usage: perf record -F 1999 -o P.data build/gransol bench --steps 5000 --max-threads 2 --repeat 1
#        scripts/perf_thread_waits.sh P.data
# Over the worker thread's lifetime (the thread with fewer samples), per thread: the share of its
# samples in libgomp (spin-waits at barriers and joins) and outside the three parallel loops
# (compute_forces, integrate_first_half, build_pairs). The master's share outside the loops less
# the worker's estimates the serial remainder f; the 2-thread speedup is at most 2 - f.
perf script -i "$1" -F tid,time,ip,sym,dso -G 2>/dev/null | awk '
{tid=$1; t=$2; sub(":","",t); dso=$NF; sym=$4; n[tid]++; if(!(tid in t0)) t0[tid]=t; t1[tid]=t; T[NR]=t; TID[NR]=tid; S[NR]=sym; D[NR]=dso}
END{ for (k in n) if (!w || n[k]<n[w]) w=k;
 for (i=1;i<=NR;i++){ if (T[i]<t0[w]||T[i]>t1[w]) continue; k=TID[i]; tot[k]++;
   if (D[i] ~ /libgomp/) gomp[k]++; else if (S[i] !~ /compute_forces|integrate_first_half|build_pairs/) other[k]++ }
 for (k in tot) printf "%s: samples %d, in libgomp %.2f%%, outside the three loops %.2f%%\n", (k==w?"worker":"master"), tot[k], 100*gomp[k]/tot[k], 100*other[k]/tot[k]}'
