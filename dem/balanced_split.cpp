#include "balanced_split.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gransol::dem {

void BalancedSplit::prepare(size_t n, int threads) {
  threads = std::max(threads, 1);
  if (threads != threads_) {
    threads_ = threads;
    cut_.assign(size_t(threads) + 1, 0.0);
    for (int t = 0; t <= threads; ++t) cut_[t] = double(t) / threads;
    slot_.assign(size_t(threads), Slot{});
    steps_ = 0;
    pinned_ = false;
  }
  n_ = n;
}

size_t BalancedSplit::cut_at(int t) const {
  if (t <= 0) return 0;
  if (t >= threads_) return n_;
  return std::min(n_, size_t(std::llround(cut_[t] * double(n_))));
}

BalancedSplit::Range BalancedSplit::range(int t, int team) const {
  if (team != threads_) return {n_ * size_t(t) / size_t(team), n_ * size_t(t + 1) / size_t(team)};
  return {cut_at(t), cut_at(t + 1)};
}

void BalancedSplit::record(int t, int team, size_t items, double seconds) {
  if (team != threads_) return;
  slot_[t].seconds += seconds;
  slot_[t].items += double(items);
  slot_[t].last = seconds;
}

void BalancedSplit::rebalance() {
  // This step's imbalance and busy time, if every thread recorded
  double step_max = 0, step_sum = 0;
  bool all = true;
  for (Slot& s : slot_) {
    all = all && s.last >= 0;
    step_max = std::max(step_max, s.last);
    step_sum += s.last;
    s.last = -1;
  }
  if (all) {
    max_sum_ += step_max;
    mean_sum_ += step_sum / threads_;
    ++measured_steps_;
  }
  // One thread, or a pinned split: nothing to re-cut; the window's sums are not needed
  if (threads_ < 2 || pinned_) {
    for (Slot& s : slot_) s.seconds = s.items = 0;
    return;
  }
  if (++steps_ < kWindowSteps) return;
  steps_ = 0;
  // A thread with no items or no measured time gives no rate: keep the split for this window.
  bool measured = true;
  double rate_sum = 0;
  for (const Slot& s : slot_) {
    measured = measured && s.items > 0 && s.seconds > 0;
    if (measured) rate_sum += s.items / s.seconds;
  }
  if (measured && rate_sum > 0) {
    // Halfway from the present shares to the measured-rate ones (damps the timings' noise), then
    // no share below the floor: the floored ones are held there and the rest scaled to fill 1.
    scratch_.resize(size_t(threads_));
    for (int t = 0; t < threads_; ++t) scratch_[t] = 0.5 * (share(t) + slot_[t].items / slot_[t].seconds / rate_sum);
    const double floor_share = kMinShareFactor / threads_;
    for (int pass = 0; pass < threads_; ++pass) {
      double free_sum = 0;
      int n_floored = 0;
      for (double x : scratch_) {
        if (x <= floor_share) ++n_floored;
        else free_sum += x;
      }
      const double scale = free_sum > 0 ? (1.0 - n_floored * floor_share) / free_sum : 1.0;
      bool moved = false;
      for (double& x : scratch_) {
        if (x <= floor_share) x = floor_share;
        else {
          x *= scale;
          moved = moved || x < floor_share;
        }
      }
      if (!moved) break;
    }
    for (int t = 0; t < threads_; ++t) cut_[t + 1] = cut_[t] + scratch_[t];
    cut_[threads_] = 1.0;
  }
  for (Slot& s : slot_) s.seconds = s.items = 0;
}

void BalancedSplit::pin(const std::vector<double>& shares) {
  if (int(shares.size()) != threads_) throw std::invalid_argument("BalancedSplit::pin: one share per thread expected");
  double sum = 0;
  for (double s : shares) {
    if (!(s >= 0)) throw std::invalid_argument("BalancedSplit::pin: shares must be >= 0");
    sum += s;
  }
  if (!(sum > 0)) throw std::invalid_argument("BalancedSplit::pin: shares must not all be 0");
  for (int t = 0; t < threads_; ++t) cut_[t + 1] = cut_[t] + shares[t] / sum;
  cut_[threads_] = 1.0;
  pinned_ = true;
}

}  // namespace gransol::dem
