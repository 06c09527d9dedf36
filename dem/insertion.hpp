#pragma once
// Particle insertion: size distributions and packing of a box region to a target volume fraction.
#include "system.hpp"
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

namespace gransol::dem {

// Discrete sizes with mass fractions (Table 3.8) or a lognormal in diameter (Table 2.4, Eq. 2.17).
struct SizeDistribution {
  enum class Kind { Discrete, Lognormal, Mono } kind = Kind::Mono;
  std::vector<double> diameters;        // m (Discrete, Mono)
  std::vector<double> mass_fractions;   // sum 1 (Discrete)
  double ln_mean = 0, ln_sigma = 0, unit = 1e-6;  // Lognormal: ln(d/unit) ~ N(ln_mean, ln_sigma^2)
  double d_min = 0, d_max = INFINITY;   // m, truncation of the lognormal
  double max_diameter() const;
  double mean_volume_diameter() const;  // m, (E[d^3])^(1/3) by number
};

// Draws diameters so that the delivered mass of each discrete class tracks its mass fraction:
// each draw takes the class furthest below its target share (ties broken by the RNG). Over any
// number of insertions the class shares then stay within one particle of the target, where plain
// random draws scatter by sqrt(N). Lognormal sizes are drawn at random (inverse CDF).
class SizeSampler {
public:
  explicit SizeSampler(SizeDistribution d) : dist_(std::move(d)), delivered_(dist_.diameters.size(), 0.0) {}
  double draw(std::mt19937_64& rng);
  const SizeDistribution& distribution() const { return dist_; }
  const std::vector<double>& delivered_volume() const { return delivered_; }
  // For checkpoints: delivered volume per class, then the total.
  std::vector<double> state() const { auto s = delivered_; s.push_back(total_); return s; }
  void set_state(const std::vector<double>& s) {
    if (s.size() != delivered_.size() + 1) throw std::runtime_error("size-sampler state does not match the case");
    delivered_.assign(s.begin(), s.end() - 1);
    total_ = s.back();
  }
private:
  SizeDistribution dist_;
  std::vector<double> delivered_;  // m^3 per class
  double total_ = 0;
};

struct InsertionRegion {
  Vec3 lo, hi;            // m, box
  double phi = 0.5;       // target solid volume fraction (volume of particles whose centres lie in the box)
  Vec3 velocity{0, 0, 0}; // m/s, initial velocity
  double period = 0;      // s; 0 = insert once at t_start
  // kg/s. 0: each insertion tops the box up to phi (a reservoir: the flow through it sets the
  // feed). > 0: each period inserts the mass the rate has owed since t_start, as LIGGGHTS's
  // fix insert/rate/region with massrate (the thesis's "continuous stream" of 1.20 kg/s, section
  // 2.3.3); phi is then the cap on the box's solid fraction, and mass the box cannot take at the
  // cap is carried to the next period (InsertionSchedule::mass_behind_kg says how much).
  double mass_rate = 0;
  double t_start = 0, t_end = INFINITY;  // s
  int material = 0;
  double density = 3270;  // kg/m3
  double temperature_K = 296.15;
  double compl_n = 0, compl_t = 0;  // elastic compliances at the insertion temperature (1/Pa)
  bool all_in = false;    // whole sphere inside the box (else only the centre, as LIGGGHTS' default)
  std::string name;
};

struct PackResult {
  std::vector<Vec3> pos;
  std::vector<double> diameter;
  double phi_achieved = 0;
  double max_overlap_ratio = 0;
  int iterations = 0;
};

// Fills the region to phi: sizes from the sampler until the solid volume (including particles of
// `sys` already in the box) reaches phi V; random centres; then overlaps are relaxed by repeated
// push-apart sweeps (new-new pairs move half each, new-existing pairs move the new one only),
// keeping centres in the box. Random sequential addition stalls near phi = 0.38; this reaches 0.6.
// Throws std::runtime_error naming the region if overlaps cannot be relaxed below `tol` (of radius).
// add_volume >= 0 (m^3) asks for that much new solid instead, never above phi V in all.
PackResult pack_region(const InsertionRegion& reg, SizeSampler& sizes, const DemSystem* sys, std::mt19937_64& rng,
                       double tol = 2e-3, int max_iter = 4000, double add_volume = -1);

// Inserts a packed region into the system; returns the number of particles added.
size_t insert_region(DemSystem& sys, const InsertionRegion& reg, SizeSampler& sizes, std::mt19937_64& rng,
                     double add_volume = -1);

// Schedules an insertion region on the system (once, or topped up every `period`).
class InsertionSchedule {
public:
  InsertionSchedule(InsertionRegion r, SizeDistribution d, uint64_t seed)
      : region(std::move(r)), sampler(std::move(d)), rng(seed) {}
  void operator()(DemSystem& sys);
  InsertionRegion region;
  SizeSampler sampler;
  std::mt19937_64 rng;
  double next_time = -1;
  size_t inserted = 0;
  double inserted_mass = 0;  // kg
  // Mass-rate mode: the mass owed by the insertions done so far (rate x periods elapsed, counting
  // the one at t_start), kg; mass_behind_kg() = owed - inserted, within half a particle of 0 while
  // the box takes what it is asked for.
  double mass_owed_kg() const;
  double mass_behind_kg() const { return mass_owed_kg() - inserted_mass; }
};

}  // namespace gransol::dem
