#include "system.hpp"
#include "fixed_chunk_sum.hpp"
#include "contact_batch.hpp"
#include <omp.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>
#include <type_traits>

namespace gransol::dem {

using clk = std::chrono::steady_clock;
// kMinParallel (particles.hpp): loops shorter than it run on one thread. Results do not depend on
// it (every element is computed the same way on any thread).
static double since(clk::time_point t0) { return std::chrono::duration<double>(clk::now() - t0).count(); }

DemSystem::DemSystem(const DemSettings& s, int n_materials) : settings(s), n_mat_(n_materials) {
  pair_table.resize(size_t(n_materials) * n_materials);
}

bool DemSystem::any_temperature_dependent() const {
  for (auto& t : pair_table)
    if (t.temperature_dependent) return true;
  return false;
}

int64_t DemSystem::add_particle(int mat, double r, double m, const Vec3& x, const Vec3& v, double T, double cn,
                                double ct) {
  static_assert(sizeof(int64_t) == 8);
  if (!(r > 0) || !(m > 0)) throw std::invalid_argument("particle radius and mass must be > 0");
  if (mat < 0 || mat >= n_mat_) throw std::invalid_argument("particle material index out of range");
  p.resize(p.n_local);  // drop ghosts; rebuilt at the next step
  removed.resize(p.n_local, 0);
  int64_t nid = 0;
  if (next_id_ < 0) {
    for (size_t i = 0; i < p.n_local; ++i) nid = std::max(nid, p.id[i] + 1);
  } else {
    nid = next_id_;
  }
  next_id_ = nid + 1;
  p.push_back(nid, mat, r, m, x, v, T, cn, ct);
  removed.push_back(0);
  energy_sources_ += 0.5 * m * norm2(v) - m * dot(settings.gravity, x);
  need_rebuild_ = true;
  return nid;
}

double DemSystem::max_radius() const {
  double r = 0;
  for (size_t i = 0; i < p.n_local; ++i) r = std::max(r, p.radius[i]);
  return r;
}

// ---------------------------------------------------------------- integration
// Whether any particle in [lo, hi) not yet marked may have crossed outlet plane o: branch-free, so
// that the common answer (none) costs one vectorised pass. It errs towards yes: a centre within
// 1e-12 m of the plane counts, so a difference in rounding between this form and apply_outlets'
// test cannot lose a crossing; apply_outlets decides.
static int outlet_scan(const OutletPlane& o, const Vec3* __restrict xp, const char* __restrict rm, size_t lo, size_t hi) {
  const double ox = o.origin.x, oy = o.origin.y, oz = o.origin.z, nx = o.normal.x, ny = o.normal.y, nz = o.normal.z;
  int hit = 0;
#pragma omp simd reduction(| : hit)
  for (size_t i = lo; i < hi; ++i)
    hit |= int(rm[i] == 0) & int((xp[i].x - ox) * nx + (xp[i].y - oy) * ny + (xp[i].z - oz) * nz > -1e-12);
  return hit;
}

void DemSystem::integrate_first_half() {
  const double h = 0.5 * settings.dt, dt = settings.dt;
  const size_t n = p.n_local;
  Vec3* __restrict x = p.pos.data();
  Vec3* __restrict v = p.vel.data();
  Vec3* __restrict w = p.omega.data();
  const Vec3* F = p.force.data();
  const Vec3* T = p.torque.data();
  const double* im = p.inv_mass.data();
  const double* iI = p.inv_inertia.data();
  // The list check of this step (check_rebuild) is folded into the kick, which has each position
  // in a register: the largest displacement since the last build, and the periodic images moved
  // with their owners. Both are skipped when a rebuild is due anyway (an insertion or a batched
  // outlet removal), which also makes the build-time positions and the ghosts stale.
  rebuild_due_ = need_rebuild_ || (pending_removal_step_ >= 0 &&
                                   step_count - pending_removal_step_ >= settings.outlet_delete_within_steps - 1);
  const bool check = !rebuild_due_;
  const Vec3* __restrict xb = p.pos_at_build.data();
  const uint32_t* gown = ghost_owner_.data();
  const Vec3* gshift = ghost_shift_.data();
  const size_t ng = ghost_owner_.size();
  double d2max = 0;  // a max is exact in any order: the same for every thread count
  // The outlets' scan (apply_outlets) runs here, each thread over the positions it has just
  // written: run serially after the step, the master thread read every particle's position, and
  // the next kick's writes to the other thread's positions then had to take those lines back from
  // the master's cache (the second thread's kick took 2.7x the first's on the production strip,
  // docs/performance.md, session 26).
  removed.resize(n, 0);
  const char* __restrict rm = removed.data();
  const OutletPlane* outl = outlets.data();
  const size_t n_outlets = outlets.size();
  int hit = 0;
  // The gather's split (compute_forces): each thread kicks the particles whose forces it summed.
  particle_split_.prepare(n, omp_get_max_threads());
#pragma omp parallel reduction(max : d2max) reduction(| : hit) if (n > kMinParallel)
  {
    const BalancedSplit::Range share = particle_split_.range(omp_get_thread_num(), omp_get_num_threads());
    // One loop, specialised at compile time on whether it also measures the displacement.
    const auto kick = [&](auto measure) {
      double d2 = 0;
      for (size_t i = share.lo; i < share.hi; ++i) {
        v[i] += F[i] * (h * im[i]);
        w[i] += T[i] * (h * iI[i]);
        x[i] += v[i] * dt;
        if constexpr (decltype(measure)::value) d2 = std::max(d2, norm2(x[i] - xb[i]));
      }
      return d2;
    };
    if (check) {
      d2max = kick(std::true_type{});
      // The images of this share's particles (ghosts are sorted by owner, build_ghosts): their
      // owners' new positions are this thread's own writes, so no barrier is needed.
      const size_t g0 = size_t(std::lower_bound(gown, gown + ng, uint32_t(share.lo)) - gown);
      for (size_t g = g0; g < ng && gown[g] < share.hi; ++g) {
        const uint32_t o = gown[g];
        x[n + g] = x[o] + gshift[g];
        v[n + g] = v[o];
        w[n + g] = w[o];
      }
    } else {
      kick(std::false_type{});
    }
    for (size_t o = 0; o < n_outlets; ++o) hit |= outlet_scan(outl[o], x, rm, share.lo, share.hi);
  }
  d2max_at_kick_ = d2max;
  outlet_hit_at_kick_ = hit != 0;
  outlet_scan_valid_ = true;
}

void DemSystem::pin_thread_shares(const std::vector<double>& shares) {
  pair_split_.prepare(0, omp_get_max_threads());
  particle_split_.prepare(0, omp_get_max_threads());
  pair_split_.pin(shares);
  particle_split_.pin(shares);
}

// ---------------------------------------------------------------- neighbour lists
double DemSystem::max_displacement2_since_build() const {
  const size_t n = p.n_local;
  double d2max = 0;  // a max is exact in any order: the same for every thread count
#pragma omp parallel for schedule(static) reduction(max : d2max) if (n > kMinParallel)
  for (size_t i = 0; i < n; ++i) d2max = std::max(d2max, norm2(p.pos[i] - p.pos_at_build[i]));
  return d2max;
}

void DemSystem::check_rebuild() {
  // Particles past an outlet are deleted at a rebuild, at the latest outlet_delete_within_steps
  // steps after the first of them crossed (apply_outlets); rebuild_due_ says so, and the kick
  // measured the displacement and moved the ghosts (integrate_first_half).
  if (rebuild_due_) { rebuild(); return; }
  if (d2max_at_kick_ > 0.25 * settings.skin * settings.skin) rebuild();
  else max_disp_since_build_ = std::max(max_disp_since_build_, std::sqrt(d2max_at_kick_));
}

void DemSystem::update_ghosts() {
  const size_t nl = p.n_local, ng = ghost_owner_.size();
#pragma omp parallel for schedule(static) if (ng > kMinParallel)
  for (size_t g = 0; g < ng; ++g) {
    const uint32_t o = ghost_owner_[g];
    p.pos[nl + g] = p.pos[o] + ghost_shift_[g];
    p.vel[nl + g] = p.vel[o];
    p.omega[nl + g] = p.omega[o];
  }
}

void DemSystem::sync_ghost_properties(bool mechanics_changed) {
  const size_t nl = p.n_local, ng = ghost_owner_.size();
  for (size_t g = 0; g < ng; ++g) {
    const uint32_t o = ghost_owner_[g];
    p.radius[nl + g] = p.radius[o];
    p.temperature[nl + g] = p.temperature[o];
    p.compl_n[nl + g] = p.compl_n[o];
    p.compl_t[nl + g] = p.compl_t[o];
  }
  // Radii may have grown: the gaps of the build shrink by at most the two partners' growth, which
  // the list's sweep bound (active_end) adds.
  double growth = max_growth_since_build_;
  for (size_t i = 0; i < nl && i < radius_at_build_.size(); ++i) growth = std::max(growth, p.radius[i] - radius_at_build_[i]);
  max_growth_since_build_ = growth;
  if (!mechanics_changed) return;  // temperatures only: contacts and the energy check unaffected
  // Radii and compliances may have changed; the contact loop derives the pair constants from them
  // at every evaluation, so nothing per pair needs refreshing.
  // Changed radii (thermal expansion) and stiffnesses do work on the contacts: booked as a source
  // when the energy before the change is known (the overlaps are those of the last force
  // evaluation, so the expansion's own overlap change, ~alpha R dT per update, is not seen: 1e-3
  // of the elastic energy per K); otherwise the check restarts its baseline.
  if (std::isfinite(energy_before_change_) && !need_rebuild_) energy_sources_ += mechanical_energy() - energy_before_change_;
  else { energy_last_ = NAN; energy_sources_ = 0; }
  energy_before_change_ = NAN;
}

void DemSystem::begin_property_change() {
  energy_before_change_ = settings.energy_growth_tolerance > 0 && !need_rebuild_ && std::isfinite(energy_last_) ? mechanical_energy() : NAN;
}

double DemSystem::mechanical_energy() {
  return kinetic_energy() + rotational_energy() + elastic_energy() + potential_energy_gravity();
}

namespace {
struct Grid {
  Vec3 lo;
  double inv_cs;
  int nx, ny, nz;
  int axis[3] = {2, 1, 0};  // slowest to fastest varying axis of the cell index
  std::vector<uint32_t> start, items;  // CSR of particle indices per cell
  int cell_of(const Vec3& x) const {
    const int i[3] = {std::clamp(int((x.x - lo.x) * inv_cs), 0, nx - 1), std::clamp(int((x.y - lo.y) * inv_cs), 0, ny - 1),
                      std::clamp(int((x.z - lo.z) * inv_cs), 0, nz - 1)};
    const int n[3] = {nx, ny, nz};
    return (i[axis[0]] * n[axis[1]] + i[axis[1]]) * n[axis[2]] + i[axis[2]];
  }
};

// Cells of side cs over the n positions, particles listed per cell in index order. The cell index
// runs z slowest (build_pairs relies on that layout), or, with longest_slowest, along the axes by
// the particles' extent, longest slowest: the order of the spatial sort, so that contiguous shares
// of the particles (one per thread) are slabs across the longest extent, whose faces - where a
// thread reads what the other wrote - are the domain's smallest cross-sections.
Grid make_grid(const std::vector<Vec3>& pos, size_t n, double cs, bool longest_slowest = false) {
  Grid g;
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], pos[i][d]); hi[d] = std::max(hi[d], pos[i][d]); }
  if (n == 0) lo = hi = Vec3{0, 0, 0};
  if (longest_slowest) {
    int a[3] = {2, 1, 0};  // equal extents keep z, y, x order
    std::stable_sort(a, a + 3, [&](int u, int v) { return hi[u] - lo[u] > hi[v] - lo[v]; });
    for (int d = 0; d < 3; ++d) g.axis[d] = a[d];
  }
  // Keep the grid no larger than ~8 cells per particle (sparse domains).
  for (;;) {
    double nc = 1;
    for (int d = 0; d < 3; ++d) nc *= std::max(1.0, std::floor((hi[d] - lo[d]) / cs) + 1);
    if (nc <= 8.0 * double(n) + 64) break;
    cs *= 1.5;
  }
  g.lo = lo;
  g.inv_cs = 1.0 / cs;
  g.nx = std::max(1, int(std::floor((hi.x - lo.x) / cs)) + 1);
  g.ny = std::max(1, int(std::floor((hi.y - lo.y) / cs)) + 1);
  g.nz = std::max(1, int(std::floor((hi.z - lo.z) / cs)) + 1);
  const size_t ncell = size_t(g.nx) * g.ny * g.nz;
  g.start.assign(ncell + 1, 0);
  std::vector<int> cell(n);
  for (size_t i = 0; i < n; ++i) { cell[i] = g.cell_of(pos[i]); ++g.start[cell[i] + 1]; }
  for (size_t c = 0; c < ncell; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(n);
  std::vector<uint32_t> fill(g.start.begin(), g.start.end() - 1);
  for (size_t i = 0; i < n; ++i) g.items[fill[cell[i]]++] = uint32_t(i);
  return g;
}

inline uint64_t pair_key(int64_t a, int64_t b) {
  const uint64_t lo = uint64_t(std::min(a, b)), hi = uint64_t(std::max(a, b));
  return (lo << 32) | (hi & 0xffffffffu);
}
struct KeyedHistory {
  uint64_t key;
  Vec3 shear, roll;  // oriented so that the smaller id is 'a' (or the particle, for walls)
  bool operator<(const KeyedHistory& o) const { return key < o.key; }
};
const KeyedHistory* find_key(const std::vector<KeyedHistory>& v, uint64_t k) {
  auto it = std::lower_bound(v.begin(), v.end(), KeyedHistory{k, {}, {}});
  return (it != v.end() && it->key == k) ? &*it : nullptr;
}
}  // namespace

void DemSystem::rebuild() {
  auto t0 = clk::now();
  ++rebuilds;
  outlet_scan_valid_ = false;  // positions wrap and particles move in the arrays below
  const size_t nl_old = p.n_local;
  removed.resize(nl_old, 0);

  // Old history, keyed by particle ids (indices change below).
  // The pairs' records are gathered in fixed chunks on the team, each chunk sorted by key, and the
  // sorted chunks merged pairwise, each level's merges on the team. The keys are unique (one pair
  // of two ids), so any correct sort gives the same array whatever the thread count. Serial until
  // session 28 (with the rest of the rebuild, 3% of the master's samples on the production strip on
  // two threads, while the other waited). libstdc++'s __gnu_parallel::sort was tried: ThreadSanitizer
  // reports a race inside it (scripts/tsan.sh), so it is not used.
  std::vector<KeyedHistory> old_pairs, old_walls;
  {
    const size_t np = pairs_.size(), nc = (np + kFixedSumChunk - 1) / kFixedSumChunk;
    std::vector<std::vector<KeyedHistory>> chunk(nc);
#pragma omp parallel for schedule(static) if (np > kMinParallel)
    for (size_t c = 0; c < nc; ++c)
      for (size_t k = c * kFixedSumChunk; k < std::min(np, (c + 1) * kFixedSumChunk); ++k) {
        if (pair_shear_[k] == Vec3{} && pair_roll_[k] == Vec3{}) continue;
        const int64_t ia = p.id[pairs_[k].a], ib = p.id[owner(pairs_[k].b)];
        const double s = ia < ib ? 1.0 : -1.0;
        chunk[c].push_back({pair_key(ia, ib), pair_shear_[k] * s, pair_roll_[k] * s});
      }
#pragma omp parallel for schedule(static) if (np > kMinParallel)
    for (size_t c = 0; c < nc; ++c) std::sort(chunk[c].begin(), chunk[c].end());
    while (chunk.size() > 1) {
      const size_t m = (chunk.size() + 1) / 2;
      std::vector<std::vector<KeyedHistory>> next(m);
#pragma omp parallel for schedule(static) if (np > kMinParallel && m > 1)
      for (size_t j = 0; j < m; ++j) {
        if (2 * j + 1 == chunk.size()) { next[j] = std::move(chunk[2 * j]); continue; }
        const auto &u = chunk[2 * j], &w = chunk[2 * j + 1];
        next[j].resize(u.size() + w.size());
        std::merge(u.begin(), u.end(), w.begin(), w.end(), next[j].begin());
      }
      chunk.swap(next);
    }
    if (!chunk.empty()) old_pairs = std::move(chunk[0]);
  }
  for (size_t i = 0; i + 1 < wall_off_.size() && i < nl_old; ++i)
    for (uint32_t c = wall_off_[i]; c < wall_off_[i + 1]; ++c) {
      if (wall_shear_[c] == Vec3{} && wall_roll_[c] == Vec3{}) continue;
      old_walls.push_back({(uint64_t(p.id[i]) << 20) | wall_elem_[c], wall_shear_[c], wall_roll_[c]});
    }
  std::sort(old_walls.begin(), old_walls.end());

  // Wrap periodic coordinates; check the domain and the state.
  for (size_t i = 0; i < nl_old; ++i) {
    if (removed[i]) continue;
    for (int d = 0; d < 3; ++d) {
      double& x = p.pos[i][d];
      if (!std::isfinite(x) || !std::isfinite(p.vel[i][d]))
        throw InstabilityError("non-finite position or velocity (NaN/Inf); likely cause: time step too large "
                               "against the Rayleigh time, or an overlapping insertion", step_count, {p.id[i]});
      if (settings.periodic[d]) {
        const double L = settings.box_hi[d] - settings.box_lo[d];
        // A wrap moves the particle by a period, so its gravitational potential -m g.x jumps by
        // -+m g_d L while nothing physical happened: book the jump as a source for the energy
        // check (without this, gravity along a periodic direction reads as energy growth).
        while (x < settings.box_lo[d]) { x += L; p.pos_at_build[i][d] += L; energy_sources_ -= p.mass[i] * settings.gravity[d] * L; }
        while (x >= settings.box_hi[d]) { x -= L; p.pos_at_build[i][d] -= L; energy_sources_ += p.mass[i] * settings.gravity[d] * L; }
      } else if (x < settings.box_lo[d] || x > settings.box_hi[d]) {
        std::ostringstream os;
        os << "particle " << p.id[i] << " left the domain in direction " << "xyz"[d] << " (at " << x
           << " m, domain [" << settings.box_lo[d] << ", " << settings.box_hi[d]
           << "] m) where no outlet is; likely cause: a missing wall or outlet, or an unstable contact";
        throw InstabilityError(os.str(), step_count, {p.id[i]});
      }
    }
  }

  // Compact removed particles and sort the rest spatially (counting sort by cell).
  const double rmax = max_radius();
  cell_size_ = 2.0 * rmax + settings.skin;
  std::vector<uint32_t> keep;
  keep.reserve(nl_old);
  for (size_t i = 0; i < nl_old; ++i)
    if (!removed[i]) keep.push_back(uint32_t(i));
  std::vector<uint32_t> perm;
  if (++rebuilds_since_sort_ >= settings.sort_every_rebuilds) {
    rebuilds_since_sort_ = 0;
    std::vector<Vec3> kp(keep.size());
    for (size_t k = 0; k < keep.size(); ++k) kp[k] = p.pos[keep[k]];
    Grid g = make_grid(kp, kp.size(), cell_size_, true);
    perm.resize(keep.size());
    for (size_t k = 0; k < keep.size(); ++k) perm[k] = keep[g.items[k]];
  } else {
    perm = keep;
  }
  p.resize(nl_old);
  p.permute(perm);
  p.n_local = perm.size();
  removed.assign(p.n_local, 0);

  build_ghosts();
  build_pairs();
  auto find_pair = [&](int64_t ia, int64_t ib, Vec3& s, Vec3& r) {
    if (const KeyedHistory* h = find_key(old_pairs, pair_key(ia, ib))) {
      const double sg = ia < ib ? 1.0 : -1.0;
      s = h->shear * sg;
      r = h->roll * sg;
    }
  };
  // Only the front touches at this build, which is where the next evaluation happens: tail pairs
  // start without history (as a contact that opened loses it).
  if (!old_pairs.empty()) {
#pragma omp parallel for schedule(static) if (pairs_.size() > kMinParallel)
    for (size_t k = 0; k < pairs_.size(); ++k)
      if (in_front(k)) find_pair(p.id[pairs_[k].a], p.id[owner(pairs_[k].b)], pair_shear_[k], pair_roll_[k]);
  }
  build_walls();
  // Per particle, its own wall entries and its own position: no two iterations write one item, so
  // these run on the team (serial until session 28, while the other thread waited).
  const size_t nl = p.n_local;
  if (!old_walls.empty()) {
#pragma omp parallel for schedule(static) if (nl > kMinParallel)
    for (size_t i = 0; i < nl; ++i)
      for (uint32_t c = wall_off_[i]; c < wall_off_[i + 1]; ++c)
        if (const KeyedHistory* h = find_key(old_walls, (uint64_t(p.id[i]) << 20) | wall_elem_[c])) {
          wall_shear_[c] = h->shear;
          wall_roll_[c] = h->roll;
        }
  }
#pragma omp parallel for schedule(static) if (nl > kMinParallel)
  for (size_t i = 0; i < nl; ++i) p.pos_at_build[i] = p.pos[i];
  need_rebuild_ = false;
  pending_removal_step_ = -1;
  timers.neighbor += since(t0);
}

void DemSystem::build_ghosts() {
  ghost_owner_.clear();
  ghost_shift_.clear();
  const size_t nl = p.n_local;
  n_local_at_build_ = nl;
  p.resize(nl);
  const double w = cell_size_;
  for (int d = 0; d < 3; ++d) {
    if (!settings.periodic[d]) continue;
    const double L = settings.box_hi[d] - settings.box_lo[d];
    if (L < 2.0 * w) {
      std::ostringstream os;
      os << "periodic length in " << "xyz"[d] << " (" << L << " m) is below twice the neighbour cutoff (" << 2 * w
         << " m); enlarge the box";
      throw std::invalid_argument(os.str());
    }
    const size_t n_now = p.size();
    for (size_t i = 0; i < n_now; ++i) {
      for (int side = 0; side < 2; ++side) {
        const double x = p.pos[i][d];
        const bool make = side == 0 ? (x < settings.box_lo[d] + w) : (x >= settings.box_hi[d] - w);
        if (!make) continue;
        Vec3 shift{0, 0, 0};
        shift[d] = side == 0 ? L : -L;
        const uint32_t o = i < nl ? uint32_t(i) : ghost_owner_[i - nl];
        const Vec3 base_shift = i < nl ? Vec3{0, 0, 0} : ghost_shift_[i - nl];
        const size_t g = p.size();
        p.resize(g + 1);
        p.copy_entry(g, i);
        p.pos[g] = p.pos[i] + shift;
        ghost_owner_.push_back(o);
        ghost_shift_.push_back(base_shift + shift);
      }
    }
  }
  // Ghosts in their owners' order (stable: an owner's images keep the order they were made in).
  // The locals are sorted by cell with the longest axis slowest (make_grid), so a thread's share
  // is a slab across that axis, and an image along any other periodic direction lies in its
  // owner's slab: the thread whose share holds an owner also moves its images (integrate_first_half:
  // the images of its own share, found by owner) and evaluates the pairs that reach them, so the images' data stay in
  // that thread's cache instead of passing between cores at every step.
  const size_t ng = ghost_owner_.size();
  if (ng > 1) {
    std::vector<uint32_t> order(ng);
    for (size_t g = 0; g < ng; ++g) order[g] = uint32_t(g);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t u, uint32_t v) { return ghost_owner_[u] < ghost_owner_[v]; });
    std::vector<uint32_t> perm(nl + ng);
    for (size_t i = 0; i < nl; ++i) perm[i] = uint32_t(i);
    std::vector<uint32_t> owner2(ng);
    std::vector<Vec3> shift2(ng);
    for (size_t g = 0; g < ng; ++g) {
      perm[nl + g] = uint32_t(nl + order[g]);
      owner2[g] = ghost_owner_[order[g]];
      shift2[g] = ghost_shift_[order[g]];
    }
    p.permute(perm);
    ghost_owner_.swap(owner2);
    ghost_shift_.swap(shift2);
  }
}

void DemSystem::build_pairs() {
  const size_t nl = p.n_local, nall = p.size();
  Grid g = make_grid(p.pos, nall, cell_size_);
  const double skin = settings.skin;
  constexpr size_t kChunk = 256;  // fixed chunking keeps the list order independent of thread count
  const size_t nchunks = (nl + kChunk - 1) / kChunk;
  std::vector<std::vector<PairEntry>> chunk_pairs(nchunks);
  const auto& pos = p.pos;
  const auto& rad = p.radius;
  const auto& ids = p.id;
#pragma omp parallel for schedule(dynamic, 4) if (nchunks > 2)
  for (size_t c = 0; c < nchunks; ++c) {
    auto& out = chunk_pairs[c];
    const size_t i1 = std::min(nl, (c + 1) * kChunk);
    for (size_t i = c * kChunk; i < i1; ++i) {
      const Vec3 xi = pos[i];
      const int ix = std::clamp(int((xi.x - g.lo.x) * g.inv_cs), 0, g.nx - 1);
      const int iy = std::clamp(int((xi.y - g.lo.y) * g.inv_cs), 0, g.ny - 1);
      const int iz = std::clamp(int((xi.z - g.lo.z) * g.inv_cs), 0, g.nz - 1);
      for (int dz = -1; dz <= 1; ++dz) {
        const int cz = iz + dz;
        if (cz < 0 || cz >= g.nz) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int cy = iy + dy;
          if (cy < 0 || cy >= g.ny) continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const int cx = ix + dx;
            if (cx < 0 || cx >= g.nx) continue;
            const int cell = (cz * g.ny + cy) * g.nx + cx;
            for (uint32_t q = g.start[cell]; q < g.start[cell + 1]; ++q) {
              const uint32_t j = g.items[q];
              if (j < nl) {
                if (j <= i) continue;
              } else {
                const uint32_t o = ghost_owner_[j - nl];
                if (!(ids[i] < ids[o])) continue;
              }
              const double cut = rad[i] + rad[j] + skin;  // Eq. 3.10
              if (norm2(xi - pos[j]) < cut * cut) out.push_back({uint32_t(i), j});
            }
          }
        }
      }
    }
  }
  pairs_.clear();
  for (auto& v : chunk_pairs) pairs_.insert(pairs_.end(), v.begin(), v.end());
  // Order of the list (set by the positions at this build alone, so a restart lays it out again).
  // The build order (by first particle) is cut into blocks of kBlockPairs; within each block:
  // 1. the front: pairs touching now, in build order. About a fifth of the list touches and most
  //    of those contacts last until the next build, so the contact loop's per-pair reads and
  //    writes run through a dense front instead of every fifth record, and the gather sums the
  //    front's records without a test;
  // 2. the tail: pairs apart now, by their gap g0 = |x_a - x_b| - (R_a + R_b) at this build,
  //    smallest first. A pair can touch only once g0 < |dx_a| + |dx_b| <= 2 max_i |dx_i| (dx the
  //    displacement since the build), so each evaluation sweeps a block's tail only up to the gap
  //    2 max|dx| (running maximum since the build); the rest cannot touch and is not read.
  // Blocks keep each part of the list near the particles it belongs to, so the thread that
  // evaluates a block is mostly the one that gathers its results.
  const size_t np = pairs_.size();
  {
    // Blocks are laid out independently, so the threads take whole blocks; the order within a
    // block is set by the data alone (gap, then build order), whatever the thread count. Serial,
    // this took 4 ms of a rebuild's 10 on the production strip (62,000 pairs; session 26).
    const size_t nb = (np + kBlockPairs - 1) / kBlockPairs;
    std::vector<double> gap(np);
    std::vector<uint32_t> order(np);
    std::vector<PairEntry> sorted(np);
    pair_gap_.resize(np);
    block_front_end_.resize(nb);
    block_active_end_.resize(nb);
#pragma omp parallel for schedule(static) if (nb > 2)
    for (size_t bl = 0; bl < nb; ++bl) {
      const size_t k0 = bl * kBlockPairs, k1 = std::min(np, (bl + 1) * kBlockPairs);
      for (size_t k = k0; k < k1; ++k) {
        const uint32_t a = pairs_[k].a, b = pairs_[k].b;
        const double rs = rad[a] + rad[b], d2 = norm2(pos[a] - pos[b]);
        gap[k] = d2 < rs * rs ? -1.0 : std::sqrt(d2) - rs;  // -1: touching (the front)
        order[k] = uint32_t(k);
      }
      // The front (touching) in build order, then the tail by gap, ties in build order: the order
      // a stable sort by gap gives.
      const auto b0 = order.begin() + k0, b1 = order.begin() + k1;
      std::stable_sort(b0, b1, [&](uint32_t u, uint32_t w) { return gap[u] < gap[w]; });
      block_front_end_[bl] = uint32_t(std::partition_point(b0, b1, [&](uint32_t u) { return gap[u] < 0; }) - order.begin());
      for (size_t k = k0; k < k1; ++k) {
        sorted[k] = pairs_[order[k]];
        pair_gap_[k] = gap[order[k]];
      }
    }
    pairs_.swap(sorted);
  }
  max_disp_since_build_ = 0;
  max_growth_since_build_ = 0;
  radius_at_build_.assign(rad.begin(), rad.begin() + nl);
  pair_shear_.assign(np, Vec3{});
  pair_roll_.assign(np, Vec3{});
  pair_out_.assign(np, PairOut{});
  // Readers take delta <= 0 as "not touching"; the flag pair_touch_ (below) holds the contact
  // state of the last evaluation, which the sweep uses to clear contacts that opened.
  pair_delta_.assign(np, 0.0);
  pair_fn_.assign(np, 0.0);
  // CSR of pairs per local particle: the fixed summation order of the gather. Each particle's
  // front entries come first (in pair order), then its tail entries (in pair order); part_mid_
  // marks where the tail's begin.
  part_off_.assign(nl + 1, 0);
  part_mid_.assign(nl, 0);
  for (size_t k = 0; k < np; ++k) {
    const uint32_t a = pairs_[k].a, b = owner(pairs_[k].b);
    ++part_off_[a + 1];
    ++part_off_[b + 1];
    if (in_front(k)) { ++part_mid_[a]; ++part_mid_[b]; }
  }
  for (size_t i = 0; i < nl; ++i) {
    part_off_[i + 1] += part_off_[i];
    part_mid_[i] += part_off_[i];
  }
  part_pairs_.resize(part_off_[nl]);
  std::vector<uint32_t> fill_front(part_off_.begin(), part_off_.end() - 1), fill_tail(part_mid_);
  for (size_t k = 0; k < np; ++k) {
    auto& fill = in_front(k) ? fill_front : fill_tail;
    part_pairs_[fill[pairs_[k].a]++] = uint32_t(2 * k);
    part_pairs_[fill[owner(pairs_[k].b)]++] = uint32_t(2 * k + 1);
  }
  // Per local particle, the first and last block holding one of its pairs (kNoBlock: none). A
  // particle whose blocks all fall in one thread's share of the pair loop is "interior" to that
  // thread, which sums its contacts straight into its force as it evaluates them (compute_forces).
  // Read from each particle's own CSR entries (entry e is pair e / 2), so the particles run on
  // the team; scattered from the pair list, this was a serial loop (session 28).
  part_block_lo_.assign(nl, kNoBlock);
  part_block_hi_.assign(nl, 0);
#pragma omp parallel for schedule(static) if (nl > kMinParallel)
  for (size_t i = 0; i < nl; ++i) {
    uint32_t lo = kNoBlock, hi = 0;
    for (uint32_t q = part_off_[i]; q < part_off_[i + 1]; ++q) {
      const uint32_t bl = uint32_t((part_pairs_[q] >> 1) / kBlockPairs);
      lo = std::min(lo, bl);
      hi = std::max(hi, bl);
    }
    part_block_lo_[i] = lo;
    part_block_hi_[i] = hi;
  }
  // Front pairs count as touching at the "last evaluation": the first evaluation clears those it
  // finds apart. The tail is apart at this build; rebuild() clears its history (restored by key),
  // restore_lists() flags the tail pairs whose history it restores.
  pair_touch_.assign(np, 0);
  for (size_t k = 0; k < np; ++k) pair_touch_[k] = in_front(k);
}

uint32_t DemSystem::active_end(size_t bl) const {
  // End of block bl's pairs that may touch now: its front and its tail up to the gap
  // 2 (max|dx| + max dR) (build_pairs), dR the growth of a radius since the build (thermal
  // expansion, sync_ghost_properties); the margin covers rounding.
  const size_t b1 = std::min(pairs_.size(), (bl + 1) * kBlockPairs);
  const double lim = 2.0 * (max_disp_since_build_ + max_growth_since_build_) * (1.0 + 1e-12) + 1e-15;
  return uint32_t(std::lower_bound(pair_gap_.begin() + block_front_end_[bl], pair_gap_.begin() + b1, lim) - pair_gap_.begin());
}

void DemSystem::build_walls() {
  const size_t nl = p.n_local;
  wall_off_.assign(nl + 1, 0);
  wall_elem_.clear();
  if (walls.empty() || nl == 0) {
    wall_shear_.clear(); wall_roll_.clear(); wall_delta_.clear(); wall_fn_.clear();
    return;
  }
  if (walls.size() >= (1u << 20)) throw std::invalid_argument("more than 2^20 wall elements");
  const double skin = settings.skin;
  // Per particle, every element within r + skin (elements are few or are mesh triangles with
  // bounding boxes; the AABB test skips distant triangles cheaply).
  std::vector<Vec3> lo(walls.size()), hi(walls.size());
  const double pad = max_radius() + skin;
  for (size_t w = 0; w < walls.size(); ++w) {
    if (walls[w].infinite) { lo[w] = {-INFINITY, -INFINITY, -INFINITY}; hi[w] = {INFINITY, INFINITY, INFINITY}; continue; }
    lo[w] = {INFINITY, INFINITY, INFINITY};
    hi[w] = {-INFINITY, -INFINITY, -INFINITY};
    for (auto& v : walls[w].vertices)
      for (int d = 0; d < 3; ++d) { lo[w][d] = std::min(lo[w][d], v[d] - pad); hi[w][d] = std::max(hi[w][d], v[d] + pad); }
  }
  std::vector<std::vector<uint32_t>> per(nl);
#pragma omp parallel for schedule(static) if (nl > kMinParallel)
  for (size_t i = 0; i < nl; ++i) {
    const Vec3 x = p.pos[i];
    for (size_t w = 0; w < walls.size(); ++w) {
      if (x.x < lo[w].x || x.x > hi[w].x || x.y < lo[w].y || x.y > hi[w].y || x.z < lo[w].z || x.z > hi[w].z) continue;
      ClosestPoint cp;
      if (!closest_point(walls[w], x, cp)) {
        // Behind a one-sided element, but close to its plane: still a candidate (it may cross).
        if (std::fabs(dot(x - walls[w].origin, walls[w].normal)) > p.radius[i] + skin) continue;
        per[i].push_back(uint32_t(w));
        continue;
      }
      if (cp.dist < p.radius[i] + skin) per[i].push_back(uint32_t(w));
    }
  }
  max_wall_candidates_ = 0;
  for (size_t i = 0; i < nl; ++i) {
    wall_off_[i + 1] = wall_off_[i] + uint32_t(per[i].size());
    wall_elem_.insert(wall_elem_.end(), per[i].begin(), per[i].end());
    max_wall_candidates_ = std::max(max_wall_candidates_, per[i].size());
  }
  const size_t nc = wall_elem_.size();
  wall_shear_.assign(nc, Vec3{});
  wall_roll_.assign(nc, Vec3{});
  wall_delta_.assign(nc, 0.0);
  wall_fn_.assign(nc, 0.0);
}

// ---------------------------------------------------------------- forces
// Damping ratio, sliding and rolling friction of a contact: at the contact temperature Tc (K, the
// mean of the partners') when the pair's table follows temperature, else the constants.
template <bool VarT>
[[gnu::always_inline]] inline void contact_properties(const PairPropertyTable& t, double Tc, double& beta, double& mu_s,
                                                      double& mu_r) {
  if (VarT && t.temperature_dependent) {
    beta = t.beta_T(Tc);
    mu_s = t.mu_s_T(Tc);
    mu_r = t.mu_r_T(Tc);
  } else {
    beta = t.beta;
    mu_s = t.mu_s;
    mu_r = t.mu_r;
  }
}

template <RollingModel RM, bool VarT>
void DemSystem::compute_forces() {
  const size_t nl = p.n_local;
  const PairEntry* __restrict pr = pairs_.data();
  const Vec3* __restrict x = p.pos.data();
  const Vec3* __restrict v = p.vel.data();
  const Vec3* __restrict w = p.omega.data();
  const double* __restrict R = p.radius.data();
  const double* __restrict m = p.mass.data();
  const double* __restrict cn = p.compl_n.data();
  const double* __restrict ct = p.compl_t.data();
  const double* __restrict T = p.temperature.data();
  const int32_t* __restrict mat = p.material.data();
  const PairPropertyTable* tab = pair_table.data();
  const int nm = n_mat_;
  const double dt = settings.dt;
  const bool limit = settings.limit_force;
  const double cdt_tw = cdt_twist_weight(settings.cdt_normalisation);
  const double epsd2_tw = epsd2_tangential_weight(settings.epsd2_stiffness);
  Vec3* __restrict shear = pair_shear_.data();
  Vec3* __restrict roll = pair_roll_.data();
  PairOut* __restrict po = pair_out_.data();
  double* __restrict od = pair_delta_.data();
  double* __restrict ofn = pair_fn_.data();
  unsigned char* __restrict tf = pair_touch_.data();
  const double coh = settings.cohesion_bond_number * std::sqrt(norm2(settings.gravity));  // F_c / m_c (N/kg)

  // Pairs in fixed chunks (so the work split never depends on the thread count): first a sweep
  // that finds the touching pairs of the chunk without a data-dependent branch (clearing the
  // others' history and results), then the contact law on the touching ones, kLanes at a time
  // (contact_batch.hpp) so square roots and divisions run in vector registers.
  constexpr size_t kChunkPairs = 512;
  constexpr int kLanes = 8;
  constexpr bool kRollHistory = RM == RollingModel::EPSD2;  // only EPSD2 keeps a torque per contact
  // Per block of the list (build_pairs), the pairs that may touch now (active_end): the front and
  // the tail up to the gap 2 (max|dx| + max dR); the rest cannot touch and is not read.
  // Each thread finds the active ends of its own blocks at the region's start (a binary search
  // per block: run serially before the region, it took 0.4% of the master's samples on two threads
  // while the other waited, session 28). The region runs on one thread for a short pair list.
  const size_t nblocks = block_active_end_.size();
  uint32_t* const act_end = block_active_end_.data();
  // Blocks in contiguous shares per thread, so that most particles have all their pairs in one
  // share (below). The shares are re-cut from the threads' measured times (balanced_split.hpp);
  // which thread evaluates a block never changes its results.
  pair_split_.prepare(nblocks, omp_get_max_threads());
  particle_split_.prepare(nl, omp_get_max_threads());
  // Where each contact's result goes. The thread whose share of blocks holds every pair of a
  // particle (an "interior" particle, most of them) adds the contacts straight into its force and
  // torque as it evaluates them; only a particle with pairs in two threads' shares is "gathered":
  // its contacts write per-pair records that the per-particle loop sums. Both sum a particle's
  // contacts in one fixed order, its front pairs then its tail pairs, each in pair order (the
  // order of its CSR entries, build_pairs), starting from gravity and drag: a thread evaluates
  // its blocks' fronts, then their tails. So which particles are gathered (set by the shares,
  // re-cut from measured times) changes no bit of any result, and one thread gathers none. This
  // saves the records' writes and the gather's reads for all but the particles at the shares'
  // edges (docs/performance.md, session 23).
  part_gathered_.resize(nl);
  block_thread_.resize(nblocks);
  unsigned char* __restrict gath = part_gathered_.data();
  int* __restrict bthr = block_thread_.data();
  const uint32_t* __restrict blo = part_block_lo_.data();
  const uint32_t* __restrict bhi = part_block_hi_.data();
  const uint32_t* __restrict gown = ghost_owner_.data();
  const uint32_t* __restrict front_end = block_front_end_.data();
  Vec3* __restrict F = p.force.data();
  Vec3* __restrict Tq = p.torque.data();
  const Vec3 grav = settings.gravity;
  const double drag_mu = settings.drag_viscosity, drag_rho = settings.drag_gas_density;
#pragma omp parallel if (pairs_.size() > kMinParallel)
  {
  const int pair_tid = omp_get_thread_num(), pair_team = omp_get_num_threads();
  const BalancedSplit::Range pair_share = pair_split_.range(pair_tid, pair_team);
  for (size_t bl = pair_share.lo; bl < pair_share.hi; ++bl) {
    bthr[bl] = pair_tid;
    act_end[bl] = active_end(bl);
  }
#pragma omp barrier
  {
    // In the particle loops' shares (the first half-kick's and the per-particle loop's), so that a
    // particle's force stays in the cache of the thread that kicks it.
    const BalancedSplit::Range ps = particle_split_.range(pair_tid, pair_team);
    for (size_t i = ps.lo; i < ps.hi; ++i) {
      Vec3 f = grav * m[i];
      if (drag_mu > 0) f += drag_force_schiller_naumann(v[i], 2.0 * R[i], drag_mu, drag_rho);
      F[i] = f;
      Tq[i] = Vec3{0, 0, 0};
      gath[i] = blo[i] != kNoBlock && bthr[blo[i]] != bthr[bhi[i]];
    }
  }
#pragma omp barrier
  const double pair_t0 = omp_get_wtime();
  for (int part = 0; part < 2; ++part)  // the share's fronts, then its tails (the summation order)
  for (size_t bl = pair_share.lo; bl < pair_share.hi; ++bl) {
   const size_t kb = part == 0 ? bl * kBlockPairs : front_end[bl], ke = part == 0 ? front_end[bl] : act_end[bl];
   for (size_t k0 = kb; k0 < ke; k0 += kChunkPairs) {
    const size_t k1 = std::min<size_t>(ke, k0 + kChunkPairs);
    uint32_t touching[kChunkPairs];
    unsigned char is_touching[kChunkPairs], opened[kChunkPairs];
    const int nk = int(k1 - k0);
#pragma omp simd
    for (int q = 0; q < nk; ++q) {  // vectorised with gathers
      const uint32_t a = pr[k0 + q].a, b = pr[k0 + q].b;
      const double rs = R[a] + R[b];
      const double dx = x[a].x - x[b].x, dy = x[a].y - x[b].y, dz = x[a].z - x[b].z;
      const bool t = dx * dx + dy * dy + dz * dz < rs * rs;
      is_touching[q] = t;
      // A contact that opened since the last evaluation loses its history and result; pairs apart
      // at the last evaluation are clear already, so they cost no writes.
      opened[q] = (!t) & tf[k0 + q];
      tf[k0 + q] = t;
    }
    int nt = 0;
    for (int q = 0; q < nk; ++q) {
      touching[nt] = uint32_t(k0 + q);
      nt += is_touching[q];
      if (opened[q]) {  // rare, and so well predicted
        const size_t k = k0 + q;
        shear[k] = Vec3{};
        if constexpr (kRollHistory) roll[k] = Vec3{};
        od[k] = 0;
        ofn[k] = 0;
      }
    }
    ContactBatch<kLanes> bt;
    for (int s0 = 0; s0 < nt; s0 += kLanes) {
      const int nv = std::min(kLanes, nt - s0);
      // The lanes' indices first, then the loads as one vectorisable loop over the lanes (AVX-512
      // gathers), then the per-pair properties, whose table lookup stays scalar. Filled lane by lane,
      // the batch's arrays were 8 scalar stores read back as one vector load, which the store buffer
      // cannot forward; this form measured +2.5% (1 thread) and +3.8% (2 threads), docs/performance.md.
      alignas(64) uint32_t la[kLanes], lb[kLanes], lk[kLanes];
      for (int l = 0; l < kLanes; ++l) {
        const uint32_t k = touching[s0 + std::min(l, nv - 1)];  // spare lanes repeat the last contact, unsaved
        lk[l] = k; la[l] = pr[k].a; lb[l] = pr[k].b;
      }
#pragma omp simd
      for (int l = 0; l < kLanes; ++l) {
        const uint32_t a = la[l], b = lb[l], k = lk[l];
        bt.dx[l] = x[a].x - x[b].x; bt.dy[l] = x[a].y - x[b].y; bt.dz[l] = x[a].z - x[b].z;
        bt.rsum[l] = R[a] + R[b];
        bt.vx[l] = v[a].x - v[b].x; bt.vy[l] = v[a].y - v[b].y; bt.vz[l] = v[a].z - v[b].z;
        bt.wix[l] = w[a].x; bt.wiy[l] = w[a].y; bt.wiz[l] = w[a].z;
        bt.wjx[l] = w[b].x; bt.wjy[l] = w[b].y; bt.wjz[l] = w[b].z;
        bt.Ri[l] = R[a]; bt.Rj[l] = R[b];
        bt.cn_sum[l] = cn[a] + cn[b]; bt.ct_sum[l] = ct[a] + ct[b];
        bt.mi[l] = m[a]; bt.mj[l] = m[b];
        bt.coh_per_mass[l] = coh;
        bt.sx[l] = shear[k].x; bt.sy[l] = shear[k].y; bt.sz[l] = shear[k].z;
        if constexpr (kRollHistory) { bt.mx[l] = roll[k].x; bt.my[l] = roll[k].y; bt.mz[l] = roll[k].z; }
      }
      for (int l = 0; l < kLanes; ++l) {
        const uint32_t a = la[l], b = lb[l];
        contact_properties<VarT>(tab[mat[a] * nm + mat[b]], VarT ? 0.5 * (T[a] + T[b]) : 0.0, bt.beta[l], bt.mu_s[l], bt.mu_r[l]);
      }
      pair_constants_batch<kLanes>(bt);
      contact_force_batch<RM, kLanes>(bt, dt, limit, cdt_tw, epsd2_tw);
      for (int l = 0; l < nv; ++l) {
        const uint32_t k = touching[s0 + l];
        const uint32_t a = la[l], b = lb[l] < nl ? lb[l] : gown[lb[l] - nl];  // a ghost's force goes to its owner
        const Vec3 Fk{bt.Fx[l], bt.Fy[l], bt.Fz[l]}, Ti{bt.Tix[l], bt.Tiy[l], bt.Tiz[l]}, Tj{bt.Tjx[l], bt.Tjy[l], bt.Tjz[l]};
        if (gath[a] | gath[b]) po[k] = PairOut{Fk, {Ti, Tj}};
        // The gather's arithmetic exactly (add_pair below): f + F * 1 on side a, f + F * -1 on side b.
        if (!gath[a]) { F[a] += Fk; Tq[a] += Ti; }
        if (!gath[b]) { F[b] += Fk * (-1.0); Tq[b] += Tj; }
        od[k] = bt.delta[l];
        ofn[k] = bt.Fn[l];
        shear[k] = {bt.sx[l], bt.sy[l], bt.sz[l]};
        if constexpr (kRollHistory) roll[k] = {bt.mx[l], bt.my[l], bt.mz[l]};
      }
    }
   }
  }

  pair_split_.record(pair_tid, pair_team, pair_share.hi - pair_share.lo, omp_get_wtime() - pair_t0);
  }
  pair_split_.rebalance();

  // Per particle: gather the pair results of a gathered particle in its fixed order, add walls,
  // second half-kick.
  const uint32_t* __restrict off = part_off_.data();
  const uint32_t* __restrict pp = part_pairs_.data();
  const uint32_t* __restrict woff = wall_off_.data();
  const uint32_t* __restrict welem = wall_elem_.data();
  const WallElement* walls_p = walls.data();
  const double* wcn = wall_compl_n.data();
  const double* wct = wall_compl_t.data();
  const bool kick = do_kick_;
  const double h = 0.5 * dt;
  Vec3* __restrict vv = p.vel.data();
  Vec3* __restrict ww = p.omega.data();
  const double* im = p.inv_mass.data();
  const double* iI = p.inv_inertia.data();
  // The wall candidates' closest points live in per-thread scratch, max_wall_candidates_ (counted
  // by build_walls) per thread, grown here only when the candidates or the team grew: declared in
  // the loop as a 32-entry array, they were cleared for every particle with a wall candidate, 768
  // bytes of stores each (12% of this loop's time in the quick hopper, session 15, perf annotate),
  // and a particle's candidates past the 32nd were ignored. The particles are split in contiguous
  // shares re-cut from the threads' measured times, as the pairs are (balanced_split.hpp).
  //
  // Each thread's scratch is followed by at least one cache line (64 bytes) no thread writes, so no
  // line holds two threads' entries. Packed end to end, the two threads' few entries (a strip's
  // particles have 2-3 wall candidates) shared lines that both wrote for every particle near a
  // wall: on the production strip that false sharing made this loop cost 3.9x the CPU time on 2
  // threads that it costs on 1, and the whole step no faster on 2 threads than on 1
  // (docs/performance.md, session 26).
  const size_t n_cand_max = max_wall_candidates_;
  constexpr size_t kLine = 64;
  const size_t cp_stride = n_cand_max + (kLine + sizeof(ClosestPoint) - 1) / sizeof(ClosestPoint);
  const size_t touch_stride = n_cand_max + kLine;
  if (wall_cp_scratch_.size() < cp_stride * size_t(omp_get_max_threads()) ||
      wall_touch_scratch_.size() < touch_stride * size_t(omp_get_max_threads())) {
    wall_cp_scratch_.resize(cp_stride * size_t(omp_get_max_threads()));
    wall_touch_scratch_.resize(touch_stride * size_t(omp_get_max_threads()));
  }
  particle_split_.prepare(nl, omp_get_max_threads());
  ClosestPoint* const cp_scratch = wall_cp_scratch_.data();
  unsigned char* const touch_scratch = wall_touch_scratch_.data();
#pragma omp parallel if (nl > kMinParallel)
  {
  const int tid = omp_get_thread_num(), team = omp_get_num_threads();
  ClosestPoint* const cps = cp_scratch + size_t(tid) * cp_stride;
  unsigned char* const touch = touch_scratch + size_t(tid) * touch_stride;
  const BalancedSplit::Range share = particle_split_.range(tid, team);
  const double t0 = omp_get_wtime();
  for (size_t i = share.lo; i < share.hi; ++i) {
    Vec3 f = F[i], tq = Tq[i];  // gravity, drag and, unless gathered, the contacts (the pair loop)
    if (gath[i]) {
      // The partner side (bit 0 of the entry) picks the sign of F and which torque; the flag skips
      // pairs apart (or past their block's active end), whose records are not written. Few
      // particles take this branch, so its mispredictions (session 6) no longer matter.
      const auto add_pair = [&](uint32_t e) {
        const uint32_t k = e >> 1, side = e & 1u;
        const PairOut& o = po[k];
        f += o.F * (1.0 - 2.0 * double(side));
        tq += o.T[side];
      };
      for (uint32_t q = off[i], q1 = off[i + 1]; q < q1; ++q)
        if (tf[pp[q] >> 1]) add_pair(pp[q]);
    }
    const uint32_t c0 = woff[i], c1 = woff[i + 1];
    if (c1 > c0) {
      // Closest points first, then one contact per dedup group: faces win over edges/vertices; among
      // edge/vertex contacts of a group only the deepest counts (a sphere over a shared mesh edge).
      const int nc = int(c1 - c0);
      for (int q = 0; q < nc; ++q) {
        const WallElement& we = walls_p[welem[c0 + q]];
        touch[q] = touches_within(we, x[i], R[i], cps[q]);
      }
      for (int q = 0; q < nc; ++q) {
        if (!touch[q]) continue;
        const int grp = walls_p[welem[c0 + q]].group;
        for (int s = 0; s < nc; ++s) {
          if (s == q || !touch[s] || walls_p[welem[c0 + s]].group != grp) continue;
          // The same contact point seen by two elements (a point on a shared edge counts as inside
          // both faces): keep the first element's.
          if (s < q && norm2(cps[s].point - cps[q].point) < 1e-12 * R[i] * R[i]) { touch[q] = false; break; }
          if (cps[q].feature != Feature::Face) {
            if (cps[s].feature == Feature::Face) { touch[q] = false; break; }
            if (cps[s].dist < cps[q].dist || (cps[s].dist == cps[q].dist && s < q)) { touch[q] = false; break; }
          }
        }
      }
      for (int q = 0; q < nc; ++q) {
        const uint32_t c = c0 + q;
        const uint32_t we_i = welem[c];
        if (!touch[q]) {
          wall_shear_[c] = Vec3{};
          wall_roll_[c] = Vec3{};
          wall_delta_[c] = 0;
          wall_fn_[c] = 0;
          continue;
        }
        const WallElement& we = walls_p[we_i];
        ContactGeometry g;
        g.n = (x[i] - cps[q].point) * (1.0 / cps[q].dist);
        g.delta = R[i] - cps[q].dist;
        g.v_rel = v[i];
        g.omega_i = w[i];
        g.omega_j = Vec3{};
        g.R_i = R[i];
        g.R_j = 0;
        ContactParams cp;
        cp.k = contact_constants(1.0 / (cn[i] + wcn[we_i]), 1.0 / (ct[i] + wct[we_i]), R[i], m[i]);
        contact_properties<VarT>(tab[mat[i] * nm + we.material], VarT ? 0.5 * (T[i] + we.temperature_K) : 0.0, cp.beta, cp.mu_s,
                                 cp.mu_r);
        cp.dt = dt;
        cp.limit_force = limit;
        cp.cdt_twist_weight = cdt_tw;
        cp.epsd2_tangential_weight = epsd2_tw;
        cp.f_cohesion = coh * m[i];
        const ContactResult res = contact_force<RM>(g, cp, wall_shear_[c], wall_roll_[c]);
        f += res.force_i;
        tq += res.torque_i;
        wall_delta_[c] = g.delta;
        wall_fn_[c] = res.Fn;
      }
    }
    F[i] = f;
    Tq[i] = tq;
    if (kick) {
      vv[i] += f * (h * im[i]);
      ww[i] += tq * (h * iI[i]);
    }
  }
  particle_split_.record(tid, team, share.hi - share.lo, omp_get_wtime() - t0);
  }
  particle_split_.rebalance();
}

void DemSystem::dispatch_forces() {
  const bool varT = any_temperature_dependent();
  switch (settings.rolling) {
    case RollingModel::None:
      varT ? compute_forces<RollingModel::None, true>() : compute_forces<RollingModel::None, false>();
      break;
    case RollingModel::CDT:
      varT ? compute_forces<RollingModel::CDT, true>() : compute_forces<RollingModel::CDT, false>();
      break;
    case RollingModel::EPSD2:
      varT ? compute_forces<RollingModel::EPSD2, true>() : compute_forces<RollingModel::EPSD2, false>();
      break;
  }
}

void DemSystem::step() {
  if (wall_compl_n.size() != walls.size() || wall_compl_t.size() != walls.size())
    throw std::invalid_argument("wall compliances not set for every wall element");
  if (!forces_valid_) {
    // Velocity Verlet needs F(t0): compute it once without a kick.
    rebuild();
    do_kick_ = false;
    dispatch_forces();
    do_kick_ = true;
    forces_valid_ = true;
  }
  auto t0 = clk::now();
  integrate_first_half();
  timers.integrate += since(t0);
  check_rebuild();
  t0 = clk::now();
  dispatch_forces();
  timers.force += since(t0);
  time += settings.dt;
  ++step_count;
  t0 = clk::now();
  apply_outlets();
  for (auto& f : post_step) f(*this);
  if (settings.check_every > 0 && step_count % settings.check_every == 0) stability_check();
  timers.other += since(t0);
}

void DemSystem::run(long n) {
  for (long s = 0; s < n; ++s) step();
}

void DemSystem::apply_outlets() {
  if (outlets.empty()) return;
  removed.resize(p.n_local, 0);
  // A branch-free scan first (outlet_scan): on most steps no particle crosses, and the loop below
  // (which books the events in index order) is skipped. As a scalar loop it took 3.3% of a
  // check_spread run's samples (perf, session 24). The scan ran in this step's kick
  // (integrate_first_half) over the same positions, unless a rebuild since has wrapped periodic
  // coordinates or reordered the particles, or this is called outside step(): then it runs here.
  const bool scanned = outlet_scan_valid_;  // nothing adds or removes particles between the kick and here but a rebuild
  outlet_scan_valid_ = false;
  if (scanned) {
    if (!outlet_hit_at_kick_) return;
  } else {
    int hit = 0;
    for (const OutletPlane& o : outlets) hit |= outlet_scan(o, p.pos.data(), removed.data(), 0, p.n_local);
    if (!hit) return;
  }
  bool any = false;
  for (size_t i = 0; i < p.n_local; ++i) {
    if (removed[i]) continue;
    for (size_t o = 0; o < outlets.size(); ++o)
      if (dot(p.pos[i] - outlets[o].origin, outlets[o].normal) > 0) {
        removed[i] = 1;
        any = true;
        outlet_events.push_back({time, p.id[i], p.mass[i], p.pos[i], p.vel[i], int(o), p.temperature[i], p.material[i]});
        energy_sources_ -= 0.5 * p.mass[i] * norm2(p.vel[i]) + 0.5 / p.inv_inertia[i] * norm2(p.omega[i]) -
                           p.mass[i] * dot(settings.gravity, p.pos[i]);
        break;
      }
  }
  if (!any) return;
  if (settings.outlet_delete_within_steps <= 1) need_rebuild_ = true;
  else if (pending_removal_step_ < 0) pending_removal_step_ = step_count;
}

void DemSystem::stability_check() {
  // Particles inserted or removed since the last build: the lists are stale until the next step's
  // rebuild. Check then, and restart the energy baseline (the insertion is accounted anyway).
  if (need_rebuild_) {
    energy_last_ = NAN;
    energy_sources_ = 0;
    return;
  }
  const double ratio = max_overlap_ratio();
  if (ratio > settings.max_overlap_fraction) {
    // Name the worst contact's particles.
    std::vector<int64_t> who;
    double worst = 0;
    for (size_t k = 0; k < pairs_.size(); ++k) {
      const double rr = pair_delta_[k] / std::min(p.radius[pairs_[k].a], p.radius[pairs_[k].b]);
      if (rr > worst) { worst = rr; who = {p.id[pairs_[k].a], p.id[owner(pairs_[k].b)]}; }
    }
    for (size_t i = 0; i < p.n_local; ++i)
      for (uint32_t c = wall_off_[i]; c < wall_off_[i + 1]; ++c)
        if (wall_delta_[c] / p.radius[i] > worst) { worst = wall_delta_[c] / p.radius[i]; who = {p.id[i]}; }
    std::ostringstream os;
    os << "overlap of " << 100 * ratio << "% of a radius exceeds the limit of " << 100 * settings.max_overlap_fraction
       << "% at step " << step_count << " (t = " << time
       << " s); likely cause: time step too large against the Rayleigh time, impact speed too high for the"
          " stiffness, or E scaled down too far";
    throw InstabilityError(os.str(), step_count, who);
  }
  // Energy growing without a source: contacts only dissipate, so kinetic + rotational + gravity
  // potential + Hertz elastic energy may rise only by what inserted particles brought in.
  if (settings.energy_growth_tolerance > 0) {
    const double U = elastic_energy();
    const double K = kinetic_energy() + rotational_energy() + U;  // the scale of the active energy
    const double E = K + potential_energy_gravity();
    if (std::isfinite(energy_last_)) {
      const double growth = E - energy_last_ - energy_sources_;
      if (growth > settings.energy_growth_tolerance * K + 1e-15) {
        std::ostringstream os;
        os << "mechanical energy grew by " << growth << " J (" << 100 * growth / std::max(K, 1e-300)
           << "% of the kinetic + elastic energy) between steps " << step_count - settings.check_every << " and " << step_count
           << " without a source; likely cause: time step too large against the Rayleigh time, or an overlap"
              " that appeared at once (a sphere started across a wall, or pushed to the front of a one-sided"
              " wall from its plane or behind it: docs/reliability.md)";
        throw InstabilityError(os.str(), step_count, {});
      }
    }
    energy_last_ = E;
    energy_sources_ = 0;
  }
  // The state is finite: a parallel scan first, then, only if it found something, the serial
  // search for the first such particle (the one named).
  const auto finite = [&](size_t i) {
    return std::isfinite(p.pos[i].x + p.pos[i].y + p.pos[i].z + p.vel[i].x + p.vel[i].y + p.vel[i].z + p.omega[i].x +
                         p.omega[i].y + p.omega[i].z);
  };
  const size_t n = p.n_local;
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad) if (n > kMinParallel)
  for (size_t i = 0; i < n; ++i) bad |= !finite(i);
  if (bad)
    for (size_t i = 0; i < n; ++i)
      if (!finite(i))
        throw InstabilityError("non-finite state (NaN/Inf) at step " + std::to_string(step_count) +
                                 "; likely cause: time step too large against the Rayleigh time",
                             step_count, {p.id[i]});
}

// ---------------------------------------------------------------- observables
// The energies count the particles in the flow: one past an outlet left the ledger when it
// crossed (apply_outlets books its energy out) even while it awaits deletion.
// Each is a fixed-chunk sum (fixed_chunk_sum.hpp): parallel, and the same bits on any thread count.
double DemSystem::kinetic_energy() const {
  const size_t n = p.n_local;
  return fixed_chunk_sum(n, sum_scratch_, n > kMinParallel, [&](size_t i) {
    return crossed(i) ? 0.0 : 0.5 * p.mass[i] * norm2(p.vel[i]);
  });
}
double DemSystem::rotational_energy() const {
  const size_t n = p.n_local;
  return fixed_chunk_sum(n, sum_scratch_, n > kMinParallel, [&](size_t i) {
    return crossed(i) ? 0.0 : 0.5 / p.inv_inertia[i] * norm2(p.omega[i]);
  });
}
double DemSystem::potential_energy_gravity() const {
  const size_t n = p.n_local;
  const Vec3 g = settings.gravity;
  return fixed_chunk_sum(n, sum_scratch_, n > kMinParallel, [&](size_t i) {
    return crossed(i) ? 0.0 : -p.mass[i] * dot(g, p.pos[i]);
  });
}
double DemSystem::elastic_energy() {
  if (need_rebuild_) throw std::logic_error("elastic_energy: contact lists are stale (particles added or removed)");
  const double coh = settings.cohesion_bond_number * std::sqrt(norm2(settings.gravity));
  // Hertz: U = 8/15 E* sqrt(R*) delta^5/2 (hertz_energy); the constant cohesion force's potential
  // is -F_c delta (contact_law.hpp).
  const double e_pairs = fixed_chunk_sum(pairs_.size(), sum_scratch_, pairs_.size() > kMinParallel, [&](size_t k) {
    if (pair_delta_[k] <= 0) return 0.0;
    const uint32_t a = pairs_[k].a, b = pairs_[k].b;
    if (crossed(a) || crossed(owner(b))) return 0.0;
    return hertz_energy(1.0 / (p.compl_n[a] + p.compl_n[b]), effective_radius(p.radius[a], p.radius[b]), pair_delta_[k]) -
           coh * 2.0 * p.mass[a] * p.mass[b] / (p.mass[a] + p.mass[b]) * pair_delta_[k];  // cohesion potential
  });
  const size_t n = p.n_local;
  const double e_walls = fixed_chunk_sum(n, sum_scratch_, n > kMinParallel, [&](size_t i) {
    double e = 0;
    for (uint32_t c = wall_off_[i]; c < wall_off_[i + 1]; ++c)
      if (wall_delta_[c] > 0 && !crossed(i))
        e += hertz_energy(1.0 / (p.compl_n[i] + wall_compl_n[wall_elem_[c]]), p.radius[i], wall_delta_[c]) -
             coh * p.mass[i] * wall_delta_[c];
    return e;
  });
  return e_pairs + e_walls;
}
size_t DemSystem::contact_count() const {
  size_t c = 0;
  for (double d : pair_delta_) c += d > 0;
  for (double d : wall_delta_) c += d > 0;
  return c;
}
double DemSystem::max_overlap_ratio() const {
  if (need_rebuild_) return last_max_overlap_;  // lists stale after an insertion or removal
  double r = 0;  // a max is exact in any order: the same for every thread count
  const size_t np = pairs_.size();
#pragma omp parallel for schedule(static) reduction(max : r) if (np > kMinParallel)
  for (size_t k = 0; k < np; ++k)
    if (pair_delta_[k] > 0) r = std::max(r, pair_delta_[k] / std::min(p.radius[pairs_[k].a], p.radius[pairs_[k].b]));
  const size_t nw = std::min(p.n_local, wall_off_.empty() ? size_t(0) : wall_off_.size() - 1);
#pragma omp parallel for schedule(static) reduction(max : r) if (nw > kMinParallel)
  for (size_t i = 0; i < nw; ++i)
    for (uint32_t c = wall_off_[i]; c < wall_off_[i + 1]; ++c) r = std::max(r, wall_delta_[c] / p.radius[i]);
  last_max_overlap_ = r;
  return r;
}
double DemSystem::total_mass() const {
  double m = 0;
  for (size_t i = 0; i < p.n_local; ++i) m += p.mass[i];
  return m;
}

std::vector<std::pair<int64_t, int64_t>> DemSystem::brute_force_contacts() const {
  std::vector<std::pair<int64_t, int64_t>> out;
  for (size_t i = 0; i < p.n_local; ++i)
    for (size_t j = i + 1; j < p.n_local; ++j) {
      Vec3 d = p.pos[i] - p.pos[j];
      for (int k = 0; k < 3; ++k)
        if (settings.periodic[k]) {
          const double L = settings.box_hi[k] - settings.box_lo[k];
          d[k] -= L * std::round(d[k] / L);
        }
      const double rs = p.radius[i] + p.radius[j];
      if (norm2(d) < rs * rs) out.emplace_back(std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j]));
    }
  std::sort(out.begin(), out.end());
  return out;
}
std::vector<std::pair<int64_t, int64_t>> DemSystem::list_contacts() const {
  std::vector<std::pair<int64_t, int64_t>> out;
  for (size_t k = 0; k < pairs_.size(); ++k)
    if (pair_delta_[k] > 0) {
      const int64_t a = p.id[pairs_[k].a], b = p.id[owner(pairs_[k].b)];
      out.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<DemSystem::HistoryRecord> DemSystem::pair_history() const {
  std::vector<HistoryRecord> h;
  for (size_t k = 0; k < pairs_.size(); ++k)
    if (!(pair_shear_[k] == Vec3{}) || !(pair_roll_[k] == Vec3{}))
      h.push_back({p.id[pairs_[k].a], p.id[owner(pairs_[k].b)], pair_shear_[k], pair_roll_[k]});
  return h;
}
std::vector<DemSystem::HistoryRecord> DemSystem::wall_history() const {
  std::vector<HistoryRecord> h;
  for (size_t i = 0; i < p.n_local && i + 1 < wall_off_.size(); ++i)
    for (uint32_t c = wall_off_[i]; c < wall_off_[i + 1]; ++c)
      if (!(wall_shear_[c] == Vec3{}) || !(wall_roll_[c] == Vec3{}))
        h.push_back({p.id[i], int64_t(wall_elem_[c]), wall_shear_[c], wall_roll_[c]});
  return h;
}

void DemSystem::restore_lists(const std::vector<HistoryRecord>& ph, const std::vector<HistoryRecord>& wh) {
  // Rebuild the lists exactly as the last rebuild laid them out: from the positions at that build,
  // in the stored particle order, without sorting. Then fill history by key and restore positions.
  std::vector<Vec3> cur(p.pos.begin(), p.pos.begin() + p.n_local);
  p.resize(p.n_local);
  for (size_t i = 0; i < p.n_local; ++i) p.pos[i] = p.pos_at_build[i];
  cell_size_ = 2.0 * max_radius() + settings.skin;
  build_ghosts();
  build_pairs();
  build_walls();
  std::vector<KeyedHistory> kp, kw;
  for (auto& r : ph) {
    const double s = r.a < r.b ? 1.0 : -1.0;
    kp.push_back({pair_key(r.a, r.b), r.shear * s, r.roll * s});
  }
  for (auto& r : wh) kw.push_back({(uint64_t(r.a) << 20) | uint64_t(r.b), r.shear, r.roll});
  std::sort(kp.begin(), kp.end());
  std::sort(kw.begin(), kw.end());
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const int64_t ia = p.id[pairs_[k].a], ib = p.id[owner(pairs_[k].b)];
    if (const KeyedHistory* h = find_key(kp, pair_key(ia, ib))) {
      const double s = ia < ib ? 1.0 : -1.0;
      pair_shear_[k] = h->shear * s;
      pair_roll_[k] = h->roll * s;
      pair_touch_[k] = 1;  // touching at the checkpoint's evaluation
    }
  }
  for (size_t i = 0; i < p.n_local; ++i)
    for (uint32_t c = wall_off_[i]; c < wall_off_[i + 1]; ++c)
      if (const KeyedHistory* h = find_key(kw, (uint64_t(p.id[i]) << 20) | wall_elem_[c])) {
        wall_shear_[c] = h->shear;
        wall_roll_[c] = h->roll;
      }
  for (size_t i = 0; i < p.n_local; ++i) p.pos[i] = cur[i];
  // The displacement bound of active_end() at the checkpoint's positions: every pair that
  // touched there lies inside it.
  max_disp_since_build_ = std::max(max_disp_since_build_, std::sqrt(max_displacement2_since_build()));
  update_ghosts();
  removed.assign(p.n_local, 0);
  need_rebuild_ = false;
  forces_valid_ = true;
}

}  // namespace gransol::dem
