#pragma once
// Contiguous per-thread shares of a parallel loop, re-cut from each thread's measured time.
//
// Why: the two vCPUs of the machines this runs on work at unequal speeds that change from minute
// to minute (docs/performance.md, session 13: in the pair loop the slower thread took 4-12% longer,
// and which one was slower changed between runs). With a static split every step then waits at the
// loop's barrier for the slower thread. Here each thread's share is a fraction of the items, and
// after every window of kWindowSteps steps the fractions move halfway towards shares proportional
// to each thread's measured rate (items per second over the window).
//
// Only which thread evaluates an item moves. Every pair's contact and every particle's sum are
// computed from the data alone, in an order fixed by the lists, so results are bit-identical
// whatever the split, and independent of the thread count (tests/test_energy_neighbors.cpp, "a
// pinned lopsided split"). No locks or atomics: inside the parallel region each thread writes only
// its own cache-line-padded slot; the re-cut runs serially after the region.
#include <cstddef>
#include <vector>

namespace gransol::dem {

class BalancedSplit {
public:
  struct Range {
    size_t lo = 0, hi = 0;  // items [lo, hi)
  };
  static constexpr int kWindowSteps = 16;        // steps between re-cuts
  static constexpr double kMinShareFactor = 0.25;  // no share below a quarter of an even one

  // Serial, before the region: the loop has n items and is planned for `threads` threads. A change
  // of `threads` starts again from an even split; a change of n keeps the fractions.
  void prepare(size_t n, int threads);
  // Inside the region: the items of thread t in a team of `team` threads. A team other than the
  // planned one (a region run serially by its if clause) gets an even split.
  Range range(int t, int team) const;
  // Inside the region, by thread t only: its `items` took `seconds` (s).
  void record(int t, int team, size_t items, double seconds);
  // Serial, after the region: count the step; at the end of a window re-cut the shares.
  void rebalance();

  // The fraction of the items thread t takes now (-).
  double share(int t) const { return cut_[t + 1] - cut_[t]; }
  int threads() const { return threads_; }
  // Pin the shares (fractions summing to 1; one per thread) and stop re-cutting, until prepare()
  // is called with another thread count (which starts again from even, unpinned). For tests: a
  // split, however lopsided, must not change any result; and for `gransol bench --even-split`,
  // which pins even shares (the static schedule) to measure what the re-cutting gains.
  void pin(const std::vector<double>& shares);

  // Load imbalance since reset_statistics() (-): over the steps in which every thread of the
  // planned team recorded a time, sum of the slowest thread's time / sum of the mean time - 1.
  // 0.05 means the loop took 5% longer than if the work had been spread to finish together.
  double imbalance() const { return mean_sum_ > 0 ? max_sum_ / mean_sum_ - 1.0 : 0.0; }
  // The threads' busy time in the loop since reset_statistics(), summed over the threads (s). Set
  // against a 1-thread run's over the same steps it says how much more the same work costs on
  // several cores at once (shared cache and memory), the other bound of the speedup.
  double thread_seconds() const { return threads_ * mean_sum_; }
  long measured_steps() const { return measured_steps_; }
  void reset_statistics() { max_sum_ = mean_sum_ = 0; measured_steps_ = 0; }

private:
  struct alignas(64) Slot {
    double seconds = 0;  // s, over the window
    double items = 0;    // over the window
    double last = -1;    // s, this step (-1: not recorded)
  };
  std::vector<double> cut_{0.0, 1.0};  // cumulative fractions, threads_ + 1 entries
  std::vector<Slot> slot_{Slot{}};
  std::vector<double> scratch_;        // new shares at a re-cut (kept: no allocation per window)
  size_t n_ = 0;
  int threads_ = 1;
  int steps_ = 0;
  bool pinned_ = false;
  double max_sum_ = 0, mean_sum_ = 0;  // s
  long measured_steps_ = 0;
  size_t cut_at(int t) const;
};

}  // namespace gransol::dem
