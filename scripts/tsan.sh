#!/usr/bin/env bash
# ThreadSanitizer on the OpenMP paths: clang 14 with -fsanitize=thread and LLVM's OpenMP runtime
# (libomp), with Archer (libarcher.so, Debian's libomp5-14) loaded as the OMPT tool so TSan sees
# OpenMP's own synchronisation (barriers, reductions) instead of reporting it as races.
# Runs the DEM tests that exercise the parallel loops with 2 threads (the thread-count determinism
# tests, the neighbour list, the force loop) and the coupling tests.
# Usage: scripts/tsan.sh [ctest args]
set -euo pipefail
cd "$(dirname "$0")/.."
ARCHER=/usr/lib/llvm-14/lib/libarcher.so
[ -f "$ARCHER" ] || { echo "tsan.sh: $ARCHER not found (Debian package libomp5-14)"; exit 1; }
CXX=clang++ CC=clang cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -fsanitize=thread" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -fsanitize=thread" \
  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread" "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread" >/dev/null
cmake --build build-tsan -j"$(nproc)" --target test_dem test_app
export OMP_TOOL_LIBRARIES="$ARCHER" ARCHER_OPTIONS="verbose=1" TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp:ignore_noninstrumented_modules=1"
export OMP_NUM_THREADS=2
./build-tsan/tests/test_dem "[determinism],[neighbors]" "$@"
./build-tsan/tests/test_app "[coupling],[determinism]" "$@"
