// gransol bench: the standard case of issue 2, poured and settled once (cached as a checkpoint),
// then 10,000 timed steps of the settled bed on 1 and on 2 threads.
#include "case.hpp"
#include "simulation.hpp"
#include <omp.h>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace fs = std::filesystem;
using namespace gransol::app;

int cmd_bench(bool json, const std::string& case_path, long timed_steps, const std::string& cache_dir, int max_threads) {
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
  std::vector<std::pair<int, double>> rates;
  size_t n = 0, pairs = 0;
  long rebuilds = 0;
  double contacts = 0;
  for (int t = 1; t <= max_threads; ++t) {
    RunOptions o;
    o.out_dir = cache_dir;
    o.threads = t;
    Simulation sim(load_case(case_path), o);
    sim.read_checkpoint(ckpt);
    auto& sys = sim.system();
    sys.timers = {};
    const long r0 = sys.rebuilds;
    auto t0 = std::chrono::steady_clock::now();
    sys.run(timed_steps);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    n = sys.p.n_local;
    pairs = sys.pair_list_size();
    rebuilds = sys.rebuilds - r0;
    contacts = double(sys.contact_count());
    rates.emplace_back(t, double(n) * timed_steps / s);
    std::fprintf(stderr, "bench: %d thread(s): %.3f s, neighbour %.3f s, force %.3f s, integrate %.3f s\n", t, s,
                 sys.timers.neighbor, sys.timers.force, sys.timers.integrate);
  }
  if (json) {
    std::printf("{\"particles\": %zu, \"steps\": %ld, \"half_list_pairs_per_particle\": %.3f, \"contacts_per_particle\": %.3f, "
                "\"rebuilds\": %ld, \"results\": [",
                n, timed_steps, double(pairs) / n, contacts / n, rebuilds);
    for (size_t i = 0; i < rates.size(); ++i)
      std::printf("%s{\"threads\": %d, \"particle_steps_per_s\": %.6g}", i ? ", " : "", rates[i].first, rates[i].second);
    std::printf("], \"particle_steps_per_s\": {");
    for (size_t i = 0; i < rates.size(); ++i) std::printf("%s\"%d\": %.6g", i ? ", " : "", rates[i].first, rates[i].second);
    std::printf("}, \"speedup_2_over_1\": %.4g}\n", rates.size() > 1 ? rates[1].second / rates[0].second : 1.0);
  } else {
    for (auto& [t, r] : rates) std::printf("%d thread(s): %.4g particle-steps/s (%.1f ns per particle-step)\n", t, r, 1e9 / r);
  }
  return 0;
}
