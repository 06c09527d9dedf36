// gransol bench: the standard case of issue 2, poured and settled once (cached as a checkpoint),
// then 10,000 timed steps of the settled bed on 1 and on 2 threads, --repeat rounds of them.
#include "case.hpp"
#include "simulation.hpp"
#include <omp.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace fs = std::filesystem;
using namespace gransol::app;

// Timed runs alternate the thread counts round by round (1, 2, ..., max, then again), so a drift
// of this host's speed between minutes (docs/performance.md: up to 1.8x) hits every count alike;
// each round's speedup is a ratio of runs minutes apart at most, and the reported figures are the
// medians over the rounds (and the best, which is what earlier sessions quoted).
static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int cmd_bench(bool json, const std::string& case_path, long timed_steps, const std::string& cache_dir, int max_threads, int repeat,
              bool even_split) {
  if (timed_steps < 1 || max_threads < 1 || repeat < 1) {
    std::fprintf(stderr, "gransol: error: bench: --steps, --max-threads and --repeat must be 1 or more\n");
    return 2;
  }
  const std::string ckpt = cache_dir + "/checkpoints/final.h5";
  if (!fs::exists(ckpt)) {
    std::fprintf(stderr, "bench: pouring and settling the standard bed (once; cached in %s)\n", cache_dir.c_str());
    RunOptions o;
    o.out_dir = cache_dir;
    o.overwrite = true;
    o.quiet = false;
    o.progress = true;
    Simulation settle(load_case(case_path), o);
    if (settle.run() != 0) return 1;
  }
  std::vector<std::vector<double>> rate(max_threads);  // [threads - 1][round], particle-steps/s
  // [threads - 1][round]: the contact (pair) loop's and the particle loop's load imbalance (-),
  // slowest thread's time over the mean thread's, minus 1 (dem/balanced_split.hpp)
  std::vector<std::vector<double>> pair_imb(max_threads), part_imb(max_threads);
  // [threads - 1][round]: both loops' busy time summed over the threads (s)
  std::vector<std::vector<double>> loop_thread_s(max_threads);
  size_t n = 0, pairs = 0;
  long rebuilds = 0;
  double contacts = 0;
  for (int r = 0; r < repeat; ++r)
    for (int t = 1; t <= max_threads; ++t) {
      RunOptions o;
      o.out_dir = cache_dir;
      o.threads = t;
      Simulation sim(load_case(case_path), o);
      sim.read_checkpoint(ckpt);
      auto& sys = sim.system();
      sys.timers = {};
      if (even_split) sys.pin_thread_shares(std::vector<double>(size_t(t), 1.0 / t));
      const long r0 = sys.rebuilds;
      auto t0 = std::chrono::steady_clock::now();
      sys.run(timed_steps);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      n = sys.p.n_local;
      pairs = sys.pair_list_size();
      rebuilds = sys.rebuilds - r0;
      contacts = double(sys.contact_count());
      rate[t - 1].push_back(double(n) * timed_steps / s);
      pair_imb[t - 1].push_back(sys.pair_split().imbalance());
      part_imb[t - 1].push_back(sys.particle_split().imbalance());
      loop_thread_s[t - 1].push_back(sys.pair_split().thread_seconds() + sys.particle_split().thread_seconds());
      std::fprintf(stderr,
                   "bench: round %d, %d thread(s): %.3f s, neighbour %.3f s, force %.3f s, integrate %.3f s; imbalance: pair loop %.1f%%, "
                   "particle loop %.1f%%; thread 0's share: %.3f of the blocks, %.3f of the particles; the loops' thread time %.3f s\n",
                   r + 1, t, s, sys.timers.neighbor, sys.timers.force, sys.timers.integrate, 100 * pair_imb[t - 1].back(),
                   100 * part_imb[t - 1].back(), sys.pair_split().share(0), sys.particle_split().share(0), loop_thread_s[t - 1].back());
    }
  // Per round, the speedup of t threads over 1 thread of the same round, and the loops' thread time
  // at t threads over that at 1 thread (1: the work costs the same on t cores as on one).
  std::vector<std::vector<double>> speedup(max_threads), time_ratio(max_threads);
  for (int t = 1; t <= max_threads; ++t)
    for (int r = 0; r < repeat; ++r) {
      speedup[t - 1].push_back(rate[t - 1][r] / rate[0][r]);
      time_ratio[t - 1].push_back(loop_thread_s[0][r] > 0 ? loop_thread_s[t - 1][r] / loop_thread_s[0][r] : 0.0);
    }
  auto best = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  if (json) {
    std::printf("{\"particles\": %zu, \"steps\": %ld, \"rounds\": %d, \"half_list_pairs_per_particle\": %.3f, "
                "\"contacts_per_particle\": %.3f, \"rebuilds\": %ld, \"thread_shares\": \"%s\", \"results\": [",
                n, timed_steps, repeat, double(pairs) / n, contacts / n, rebuilds, even_split ? "even" : "balanced");
    for (int t = 1; t <= max_threads; ++t) {
      std::printf("%s{\"threads\": %d, \"particle_steps_per_s\": %.6g, \"best_particle_steps_per_s\": %.6g, \"rounds_particle_steps_per_s\": [",
                  t > 1 ? ", " : "", t, median(rate[t - 1]), best(rate[t - 1]));
      for (int r = 0; r < repeat; ++r) std::printf("%s%.6g", r ? ", " : "", rate[t - 1][r]);
      std::printf("], \"speedup_over_1_median\": %.4g, \"pair_loop_imbalance_median\": %.4g, \"particle_loop_imbalance_median\": %.4g, "
                  "\"loop_thread_time_over_1_median\": %.4g}",
                  median(speedup[t - 1]), median(pair_imb[t - 1]), median(part_imb[t - 1]), median(time_ratio[t - 1]));
    }
    std::printf("], \"particle_steps_per_s\": {");
    for (int t = 1; t <= max_threads; ++t) std::printf("%s\"%d\": %.6g", t > 1 ? ", " : "", t, median(rate[t - 1]));
    std::printf("}, \"speedup_2_over_1\": %.4g}\n", max_threads > 1 ? median(speedup[1]) : 1.0);
  } else {
    for (int t = 1; t <= max_threads; ++t)
      std::printf("%d thread(s): %.4g particle-steps/s (%.1f ns per particle-step; median of %d round(s), best %.4g), speedup %.3gx; "
                  "imbalance: pair loop %.1f%%, particle loop %.1f%%; the loops' thread time %.3fx one thread's\n",
                  t, median(rate[t - 1]), 1e9 / median(rate[t - 1]), repeat, best(rate[t - 1]), median(speedup[t - 1]),
                  100 * median(pair_imb[t - 1]), 100 * median(part_imb[t - 1]), median(time_ratio[t - 1]));
  }
  return 0;
}
