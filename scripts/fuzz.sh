#!/usr/bin/env bash
# Fuzzes the case reader and the observation reader with libFuzzer (clang 14, ASan + UBSan) for a
# bounded time each. Usage: scripts/fuzz.sh [seconds per target]   (default 60).
# Seed corpora: tests/fuzz/corpus (cases) and tests/fuzz/corpus_observations; inputs the fuzzer
# finds go to build-fuzz/corpus* (not committed). Exits non-zero on a crash, leak or hang.
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-60}
CXX=clang++ CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DGRANSOL_FUZZ=ON -DGRANSOL_FUZZ_INSTRUMENT=ON >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target fuzz_case fuzz_observations
mkdir -p build-fuzz/corpus build-fuzz/corpus_observations build-fuzz/artifacts
run() {  # target, generated corpus, seed corpus
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ./build-fuzz/"$1" -seed=1 -max_total_time="$T" -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
    -artifact_prefix=build-fuzz/artifacts/ "$2" "$3" 2>&1 | tee build-fuzz/"$1".log | tail -25
  echo "$1: $(grep -E "stat::number_of_executed_units" build-fuzz/"$1".log)"
}
run fuzz_case build-fuzz/corpus tests/fuzz/corpus
run fuzz_observations build-fuzz/corpus_observations tests/fuzz/corpus_observations
