#!/usr/bin/env bash
# Fuzzes the case reader with libFuzzer (clang 14, ASan + UBSan) for a bounded time.
# Usage: scripts/fuzz.sh [seconds]   (default 60). The seed corpus is tests/fuzz/corpus; inputs the
# fuzzer finds go to build-fuzz/corpus (not committed). Exits non-zero on a crash, leak or hang.
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-60}
CXX=clang++ CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DGRANSOL_FUZZ=ON -DGRANSOL_FUZZ_INSTRUMENT=ON >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target fuzz_case
mkdir -p build-fuzz/corpus build-fuzz/artifacts
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ./build-fuzz/fuzz_case -seed=1 -max_total_time="$T" -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
  -artifact_prefix=build-fuzz/artifacts/ build-fuzz/corpus tests/fuzz/corpus 2>&1 | tee build-fuzz/fuzz.log | tail -25
grep -E "stat::number_of_executed_units" build-fuzz/fuzz.log
