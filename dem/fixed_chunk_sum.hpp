#pragma once
// A parallel sum whose bits do not depend on the thread count.
//
// Why: an OpenMP reduction(+) adds each thread's partial sum, so where the partial sums start
// depends on how many threads there are, and so does the rounding of the total. gransol promises
// results independent of the thread count (issue 2), and the energies feed the energy-growth alarm
// (DemSystem::stability_check) and the time series. Here the items are summed in fixed chunks of
// kFixedSumChunk in index order, the chunks in parallel, and then the chunk sums in chunk order:
// the same additions in the same order on 1 thread or 64.
//
// Before session 28 these sums ran serially on the master thread every check_every steps; on two
// threads the other thread waited (perf, bench case: elastic_energy, max_overlap_ratio, pow and
// stability_check took 0.9% of the master's samples while the worker sat in libgomp).
#include <cstddef>
#include <vector>

namespace gransol::dem {

inline constexpr size_t kFixedSumChunk = 4096;  // items per chunk (fixed: never depends on threads)

// Sum of term(i) for i in [0, n). `scratch` holds the chunk sums (grown, never shrunk, so repeated
// calls do not allocate). `parallel`: whether to run the chunks on the OpenMP team (a short sum is
// cheaper on one thread); either way the result is bit-identical.
template <class Term>
double fixed_chunk_sum(size_t n, std::vector<double>& scratch, bool parallel, const Term& term) {
  const size_t nc = (n + kFixedSumChunk - 1) / kFixedSumChunk;
  if (scratch.size() < nc) scratch.resize(nc);
  double* __restrict part = scratch.data();
#pragma omp parallel for schedule(static) if (parallel)
  for (size_t c = 0; c < nc; ++c) {
    const size_t i1 = (c + 1) * kFixedSumChunk < n ? (c + 1) * kFixedSumChunk : n;
    double s = 0;
    for (size_t i = c * kFixedSumChunk; i < i1; ++i) s += term(i);
    part[c] = s;
  }
  double total = 0;
  for (size_t c = 0; c < nc; ++c) total += part[c];
  return total;
}

}  // namespace gransol::dem
