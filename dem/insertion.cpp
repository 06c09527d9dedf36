#include "insertion.hpp"
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gransol::dem {

double SizeDistribution::max_diameter() const {
  if (kind == Kind::Lognormal) return std::min(d_max, unit * std::exp(ln_mean + 4 * ln_sigma));
  return *std::max_element(diameters.begin(), diameters.end());
}
double SizeDistribution::mean_volume_diameter() const {
  if (kind == Kind::Mono) return diameters[0];
  if (kind == Kind::Lognormal) return unit * std::exp(ln_mean + 1.5 * ln_sigma * ln_sigma);  // E[d^3]^(1/3)
  // number weights n_k ~ w_k / d_k^3; E[d^3] = sum n_k d_k^3 / sum n_k = 1 / sum(w_k / d_k^3)
  double s = 0;
  for (size_t k = 0; k < diameters.size(); ++k) s += mass_fractions[k] / std::pow(diameters[k], 3);
  return std::cbrt(1.0 / s);
}

double SizeSampler::draw(std::mt19937_64& rng) {
  switch (dist_.kind) {
    case SizeDistribution::Kind::Mono: return dist_.diameters[0];
    case SizeDistribution::Kind::Lognormal: {
      std::normal_distribution<double> nd(dist_.ln_mean, dist_.ln_sigma);
      // Truncated at max_diameter() (at most exp(ln_mean + 4 ln_sigma) units, 735 um for Table
      // 2.4's d_eff; 3e-5 of the untruncated draws lie above): the packer's cell size and the
      // Verlet list's largest radius both take it as the largest sphere there is.
      const double d_hi = dist_.max_diameter();
      for (int t = 0; t < 1000; ++t) {
        const double d = dist_.unit * std::exp(nd(rng));
        if (d >= dist_.d_min && d <= d_hi) return d;
      }
      throw std::runtime_error("lognormal truncation leaves no probability mass");
    }
    case SizeDistribution::Kind::Discrete: {
      // Largest deficit against the target share after adding one particle of the class.
      std::uniform_real_distribution<double> u(0, 1e-12);
      int best = 0;
      double best_def = -INFINITY;
      for (size_t k = 0; k < dist_.diameters.size(); ++k) {
        if (dist_.mass_fractions[k] <= 0) continue;
        const double target = dist_.mass_fractions[k] * total_;
        const double def = (target - delivered_[k]) / (std::pow(dist_.diameters[k], 3)) + u(rng);
        if (def > best_def) { best_def = def; best = int(k); }
      }
      const double v = std::pow(dist_.diameters[best], 3);
      delivered_[best] += v;
      total_ += v;
      return dist_.diameters[best];
    }
  }
  return 0;
}

namespace {
// Cell grid for the packing sweeps; per-direction cell widths >= dmax. In a periodic direction the
// grid spans exactly one period and neighbour cells wrap.
struct LocalGrid {
  Vec3 lo;
  double w[3] = {1, 1, 1};
  int n[3] = {1, 1, 1};
  bool wrap[3] = {false, false, false};
  std::vector<std::vector<uint32_t>> cells;
  int coord(const Vec3& x, int d) const { return std::clamp(int((x[d] - lo[d]) / w[d]), 0, n[d] - 1); }
  void build(const Vec3& l, const Vec3& h, double dmax, const bool wr[3], const std::vector<Vec3>& pts) {
    lo = l;
    for (int d = 0; d < 3; ++d) {
      wrap[d] = wr[d];
      n[d] = std::max(1, int((h[d] - l[d]) / dmax));
      w[d] = (h[d] - l[d]) / n[d];
    }
    cells.assign(size_t(n[0]) * n[1] * n[2], {});
    for (size_t i = 0; i < pts.size(); ++i)
      cells[(size_t(coord(pts[i], 2)) * n[1] + coord(pts[i], 1)) * n[0] + coord(pts[i], 0)].push_back(uint32_t(i));
  }
  template <class F> void neighbours(const Vec3& x, F&& f) const {
    int a[3], b[3];
    for (int d = 0; d < 3; ++d) {
      const int c = coord(x, d);
      if (wrap[d] && n[d] >= 3) { a[d] = c - 1; b[d] = c + 1; }
      else if (wrap[d]) { a[d] = 0; b[d] = n[d] - 1; }
      else { a[d] = std::max(0, c - 1); b[d] = std::min(n[d] - 1, c + 1); }
    }
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int xx = a[0]; xx <= b[0]; ++xx) {
          const int cx = (xx + n[0]) % n[0], cy = (y + n[1]) % n[1], cz = (z + n[2]) % n[2];
          for (uint32_t j : cells[(size_t(cz) * n[1] + cy) * n[0] + cx]) f(j);
        }
  }
};
}  // namespace

PackResult pack_region(const InsertionRegion& reg, SizeSampler& sizes, const DemSystem* sys, std::mt19937_64& rng,
                       double tol, int max_iter, double add_volume) {
  PackResult res;
  // A region spanning a whole periodic direction of the system is packed periodically in it.
  bool wrap[3] = {false, false, false};
  double period[3] = {0, 0, 0};
  if (sys)
    for (int d = 0; d < 3; ++d)
      if (sys->settings.periodic[d] && std::fabs(reg.lo[d] - sys->settings.box_lo[d]) < 1e-12 &&
          std::fabs(reg.hi[d] - sys->settings.box_hi[d]) < 1e-12) {
        wrap[d] = true;
        period[d] = reg.hi[d] - reg.lo[d];
      }
  auto min_image = [&](Vec3 dv) {
    for (int d = 0; d < 3; ++d)
      if (wrap[d]) dv[d] -= period[d] * std::round(dv[d] / period[d]);
    return dv;
  };
  const Vec3 L = reg.hi - reg.lo;
  if (!(L.x > 0 && L.y > 0 && L.z > 0)) throw std::invalid_argument("insertion region '" + reg.name + "' has zero volume");
  if (!(reg.phi > 0 && reg.phi <= 0.64))
    throw std::invalid_argument("insertion region '" + reg.name + "': phi must lie in (0, 0.64] (random close packing)");
  const double V = L.x * L.y * L.z;
  const double dmax = sizes.distribution().max_diameter();

  // Existing particles near the box stay fixed; those with centres inside count toward phi.
  std::vector<Vec3> fx;
  std::vector<double> fr;
  double solid = 0;
  if (sys) {
    for (size_t i = 0; i < sys->p.n_local; ++i) {
      const Vec3& x = sys->p.pos[i];
      const double r = sys->p.radius[i];
      bool near = true, inside = true;
      for (int d = 0; d < 3; ++d) {
        if (x[d] < reg.lo[d] - r - dmax || x[d] > reg.hi[d] + r + dmax) near = false;
        if (x[d] < reg.lo[d] || x[d] > reg.hi[d]) inside = false;
      }
      if (near) { fx.push_back(x); fr.push_back(r); }
      if (inside) solid += 4.0 / 3.0 * M_PI * r * r * r;
    }
  }
  // Walls near the box are obstacles too: a sphere placed across a wall would start with an
  // overlap whose elastic energy nobody booked (found in session 4: with the Table 3.8 mix, whose
  // largest particles (r up to 0.3 mm) exceed the 0.25 mm margin between the diagnosis inlet
  // and its side walls, every run stopped on the energy-growth alarm right after a top-up).
  std::vector<const WallElement*> near_walls;
  if (sys)
    for (const auto& w : sys->walls) {
      if (w.infinite) { near_walls.push_back(&w); continue; }
      bool near = true;
      for (int d = 0; d < 3 && near; ++d) {
        double lo = INFINITY, hi = -INFINITY;
        for (const auto& v : w.vertices) { lo = std::min(lo, v[d]); hi = std::max(hi, v[d]); }
        near = hi >= reg.lo[d] - dmax && lo <= reg.hi[d] + dmax;
      }
      if (near) near_walls.push_back(&w);
    }
  // Overlap of a sphere (c, r) with the walls: the push that clears it, returns the largest
  // overlap / r. A centre on or behind an element (an infinite plane, or a finite element within r)
  // is pushed to the front.
  auto wall_overlap = [&](const Vec3& c, double r, Vec3* push) {
    double worst_w = 0;
    for (const WallElement* w : near_walls) {
      Vec3 dir;
      double ov;
      if (w->infinite) {
        const double h = dot(c - w->origin, w->normal);
        if (h >= r) continue;
        dir = w->normal;
        ov = r - h;
      } else {
        ClosestPoint cp;
        const double h = closest_point_either_side(*w, c, cp);
        if (cp.dist >= r) continue;
        if (h > 0) {
          dir = (c - cp.point) * (1.0 / cp.dist);
          ov = r - cp.dist;
        } else {
          // A centre on or behind a one-sided element, within r of it: the contact loop sees no
          // contact there, so nothing would push the sphere out, and the first nudge to the front
          // meets an overlap near r. Found in session 25: the relaxation's clamp to the region's
          // face put a sphere's centre exactly on check_spread's channel side wall (z = 0.0144 m,
          // the regions' lower face), where it slid untouched for 3 ms until a neighbour pushed it
          // to the front and the overlap alarm stopped the run (800 C, seed 2, t = 3.904 s).
          // Push it to the front, as for an infinite plane.
          dir = w->normal;
          ov = r - h;
        }
      }
      if (push) *push += dir * ov;
      worst_w = std::max(worst_w, ov / r);
    }
    return worst_w;
  };
  const double target = add_volume >= 0 ? std::min(solid + add_volume, reg.phi * V) : reg.phi * V;
  std::vector<double> rad;
  while (solid < target) {
    const double d = sizes.draw(rng);
    const double v = M_PI / 6 * d * d * d;
    // Stop at the particle that lands nearest the target.
    if (solid + v > target && (solid + v - target) > (target - solid)) break;
    rad.push_back(0.5 * d);
    solid += v;
  }
  res.phi_achieved = solid / V;
  const size_t n = rad.size();
  if (n == 0) return res;

  Vec3 clo = reg.lo, chi = reg.hi;
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<Vec3> x(n);
  auto clamp_in = [&](Vec3& c, double r) {
    for (int d = 0; d < 3; ++d) {
      if (wrap[d]) {
        c[d] = reg.lo[d] + std::fmod(std::fmod(c[d] - reg.lo[d], period[d]) + period[d], period[d]);
        continue;
      }
      const double a = reg.all_in ? clo[d] + r : clo[d], b = reg.all_in ? chi[d] - r : chi[d];
      c[d] = a <= b ? std::clamp(c[d], a, b) : 0.5 * (clo[d] + chi[d]);
    }
  };

  // Fixed particles' grid, once.
  LocalGrid fgrid;
  Vec3 pad{dmax, dmax, dmax};
  for (int d = 0; d < 3; ++d)
    if (wrap[d]) pad[d] = 0;
  auto build_grid = [&](LocalGrid& g, const std::vector<Vec3>& pts) { g.build(reg.lo - pad, reg.hi + pad, dmax, wrap, pts); };
  build_grid(fgrid, fx);
  // Score of a candidate spot c for a sphere of radius r: its total overlap (m) with the fixed
  // particles, with the new spheres of grid g that counts(j) admits, and with the walls.
  auto overlap_at = [&](const Vec3& c, double r, const LocalGrid& g, auto counts) {
    double ov = 0;
    fgrid.neighbours(c, [&](uint32_t j) {
      const double d = norm(min_image(c - fx[j])), s2 = r + fr[j];
      if (d < s2) ov += s2 - d;
    });
    g.neighbours(c, [&](uint32_t j) {
      if (!counts(j)) return;
      const double d = norm(min_image(c - x[j])), s2 = r + rad[j];
      if (d < s2) ov += s2 - d;
    });
    return ov + r * wall_overlap(c, r, nullptr);
  };
  // The best of `tries` random spots in the region for new sphere i (the first free one, else the
  // least overlapped).
  auto best_spot = [&](size_t i, int tries, const LocalGrid& g, auto counts) {
    Vec3 best;
    double best_ov = INFINITY;
    for (int k = 0; k < tries && best_ov > 0; ++k) {
      Vec3 c;
      for (int d = 0; d < 3; ++d) c[d] = reg.lo[d] + U(rng) * L[d];
      clamp_in(c, rad[i]);
      const double ov = overlap_at(c, rad[i], g, counts);
      if (ov < best_ov) { best_ov = ov; best = c; }
    }
    return best;
  };
  // Initial centres: best of 24 random candidates against the fixed particles and those already
  // placed, so relaxation starts from small overlaps even in a half-full box.
  {
    LocalGrid placed;
    std::vector<Vec3> none;
    build_grid(placed, none);
    for (size_t i = 0; i < n; ++i) {
      const Vec3 best = best_spot(i, 24, placed, [&](uint32_t j) { return j < i; });
      x[i] = best;
      placed.cells[(size_t(placed.coord(best, 2)) * placed.n[1] + placed.coord(best, 1)) * placed.n[0] + placed.coord(best, 0)]
          .push_back(uint32_t(i));
    }
  }
  std::vector<Vec3> disp(n);
  LocalGrid grid;
  double worst = INFINITY;
  int it = 0;
  // Relaxation in rounds. The first gets half the sweeps; if it leaves spheres jammed (caged by
  // particles already there, which do not move: in the Chapter 3 quick strip region 5 shares
  // x = 49-50 mm with region 2's fill), each jammed sphere is placed afresh at the best of 64
  // random spots and the next round, an eighth of the sweeps, relaxes again. A box that relaxes
  // within the first round is packed exactly as with plain relaxation.
  std::vector<double> ovmax(n, 0.0);
  auto jam_levels = [&]() {  // per sphere: its worst overlap / radius with spheres, fixed ones and walls
    grid.build(reg.lo - pad, reg.hi + pad, dmax, wrap, x);
    for (size_t i = 0; i < n; ++i) {
      ovmax[i] = 0;
      grid.neighbours(x[i], [&](uint32_t j) {
        if (j == i) return;
        const double d = norm(min_image(x[i] - x[j]));
        if (d < rad[i] + rad[j]) ovmax[i] = std::max(ovmax[i], (rad[i] + rad[j] - d) / std::min(rad[i], rad[j]));
      });
      fgrid.neighbours(x[i], [&](uint32_t j) {
        const double d = norm(min_image(x[i] - fx[j]));
        if (d < rad[i] + fr[j]) ovmax[i] = std::max(ovmax[i], (rad[i] + fr[j] - d) / std::min(rad[i], fr[j]));
      });
      ovmax[i] = std::max(ovmax[i], wall_overlap(x[i], rad[i], nullptr));
    }
  };
  const int first_round = reg.period > 0 ? max_iter : max_iter / 2, later_round = std::max(1, max_iter / 8);
  int round_end = first_round;
  for (; it < max_iter; ++it) {
    if (it == round_end) {
      jam_levels();
      for (size_t i = 0; i < n; ++i)
        if (ovmax[i] >= tol) x[i] = best_spot(i, 64, grid, [&](uint32_t j) { return j != i; });
      round_end += later_round;
    }
    build_grid(grid, x);
    worst = 0;
    for (size_t i = 0; i < n; ++i) {
      Vec3 dsum{0, 0, 0};
      grid.neighbours(x[i], [&](uint32_t j) {
        if (j == i) return;
        Vec3 dv = min_image(x[i] - x[j]);
        double r2 = norm2(dv), rs = rad[i] + rad[j];
        if (r2 >= rs * rs) return;
        double r = std::sqrt(r2);
        if (r < 1e-15) { dv = Vec3{U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5}; r = norm(dv); }
        const double ov = rs - r;
        worst = std::max(worst, ov / std::min(rad[i], rad[j]));
        dsum += dv * (0.5 * ov / r);
      });
      fgrid.neighbours(x[i], [&](uint32_t j) {
        Vec3 dv = min_image(x[i] - fx[j]);
        double r2 = norm2(dv), rs = rad[i] + fr[j];
        if (r2 >= rs * rs) return;
        double r = std::sqrt(r2);
        if (r < 1e-15) { dv = Vec3{0, 0, 1}; r = 1; }
        const double ov = rs - r;
        worst = std::max(worst, ov / std::min(rad[i], fr[j]));
        dsum += dv * (ov / r);
      });
      worst = std::max(worst, wall_overlap(x[i], rad[i], &dsum));  // walls push the whole overlap
      disp[i] = dsum;
    }
    if (worst < tol) break;
    // Slight over-relaxation speeds the sweep up in dense packings.
    for (size_t i = 0; i < n; ++i) {
      x[i] += disp[i] * 1.1;
      clamp_in(x[i], rad[i]);
    }
  }
  res.iterations = it;
  res.max_overlap_ratio = worst;
  if (worst >= tol) {  // (the relaxation only stops short of tol after max_iter sweeps)
    // A top-up into a region the flow already crowds: keep the particles that fit, drop the rest
    // (LIGGGHTS likewise inserts fewer than asked and warns). The achieved phi is reported. A
    // one-off fill may do the same when only a few spheres stay jammed (between a wall and the
    // particles already there: the Chapter 3 region 5 under Plane A, once walls count), as long
    // as what is dropped is under 1% of the solid asked for; otherwise it is refused below.
    jam_levels();
    std::vector<Vec3> kx;
    std::vector<double> kr;
    double dropped = 0;
    // Drop every particle in an overlap above tol (both partners of a new-new overlap go: safe side).
    for (size_t i = 0; i < n; ++i) {
      if (ovmax[i] < tol) { kx.push_back(x[i]); kr.push_back(rad[i]); }
      else dropped += 4.0 / 3.0 * M_PI * rad[i] * rad[i] * rad[i];
    }
    if (reg.period <= 0 && dropped > 0.01 * target) {
      std::ostringstream os;
      os << "insertion region '" << reg.name << "' cannot reach phi = " << reg.phi << ": overlaps stay at "
         << 100 * worst << "% of a radius after " << it << " relaxation sweeps and dropping the jammed spheres would lose "
         << 100 * dropped / target << "% of the solid (box too thin for the particle size, or phi too close to random close packing)";
      throw std::runtime_error(os.str());
    }
    res.phi_achieved -= dropped / V;
    res.iterations = it;
    res.max_overlap_ratio = 0;
    for (size_t i = 0; i < n; ++i) if (ovmax[i] < tol) res.max_overlap_ratio = std::max(res.max_overlap_ratio, ovmax[i]);
    res.pos = std::move(kx);
    for (double r : kr) res.diameter.push_back(2 * r);
    return res;
  }
  res.pos = std::move(x);
  res.diameter.resize(n);
  for (size_t i = 0; i < n; ++i) res.diameter[i] = 2 * rad[i];
  return res;
}

size_t insert_region(DemSystem& sys, const InsertionRegion& reg, SizeSampler& sizes, std::mt19937_64& rng,
                     double add_volume) {
  // A top-up gives up early and keeps what fits (see pack_region); a one-off fill tries hard.
  PackResult pr = pack_region(reg, sizes, &sys, rng, 2e-3, reg.period > 0 ? 300 : 4000, add_volume);
  for (size_t i = 0; i < pr.pos.size(); ++i) {
    const double r = 0.5 * pr.diameter[i];
    const double m = reg.density * 4.0 / 3.0 * M_PI * r * r * r;
    sys.add_particle(reg.material, r, m, pr.pos[i], reg.velocity, reg.temperature_K, reg.compl_n, reg.compl_t);
  }
  return pr.pos.size();
}

void InsertionSchedule::operator()(DemSystem& sys) {
  if (next_time < 0) next_time = region.t_start;
  // Insert when the clock passes the next insertion time (half a step of tolerance).
  if (sys.time + 0.5 * sys.settings.dt < next_time || next_time > region.t_end) return;
  const size_t before = sys.p.n_local;
  // Mass-rate mode: the insertion at next_time owes rate x (next_time - t_start + period) in all.
  // Asking for the whole debt (not one period's share) keeps the cumulative error within half a
  // particle instead of letting the per-period rounding add up, and carries what a crowded box
  // could not take into the next period.
  double add_volume = -1;
  if (region.mass_rate > 0) {
    const double owed = region.mass_rate * (next_time - region.t_start + region.period);
    add_volume = std::max(0.0, owed - inserted_mass) / region.density;
  }
  const size_t k = insert_region(sys, region, sampler, rng, add_volume);
  inserted += k;
  for (size_t i = before; i < sys.p.n_local; ++i) inserted_mass += sys.p.mass[i];
  next_time = region.period > 0 ? next_time + region.period : INFINITY;
}

double InsertionSchedule::mass_owed_kg() const {
  if (region.mass_rate <= 0 || next_time < 0) return 0;
  // next_time is one period past the last insertion (it stops there once t_end has passed), and
  // that insertion owed up to next_time; before the first one, next_time = t_start owes nothing.
  return region.mass_rate * std::max(0.0, next_time - region.t_start);
}

}  // namespace gransol::dem
