#!/usr/bin/env bash
# Builds the tests with AddressSanitizer + UndefinedBehaviorSanitizer (GCC) and runs them clean.
# ThreadSanitizer runs separately (scripts/tsan.sh: clang, libomp and its Archer tool).
set -euo pipefail
cd "$(dirname "$0")/.."
# -g1 (line tables) keeps stack traces readable without the 100 MB assembler files of -g.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DGRANSOL_SANITIZE=ON >/dev/null
cmake --build build-asan -j"$(nproc)"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE "long|diagnosis" "$@"
