// Conservation and bookkeeping: energy without dissipation, the neighbour list against brute
// force across rebuilds, bit-identical results for 1 and 2 threads.
#include "dem_fixture.hpp"
#include "dem/fixed_chunk_sum.hpp"
#include <catch2/catch.hpp>
#include <omp.h>
#include <map>
#include <random>

using namespace gransol::test;

namespace {
// A periodic polydisperse box of n particles at volume fraction phi with random velocities.
DemSystem random_box(const Mat& m, RollingModel rm, double dt, int n, double phi, double vrms, uint64_t seed,
                     double L = 0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N(0, 1);
  std::vector<double> R(n);
  double vs = 0;
  for (auto& r : R) { r = (1.5e-4 + 1.0e-4 * U(rng)); vs += 4.0 / 3.0 * M_PI * r * r * r; }
  if (L == 0) L = std::cbrt(vs / phi);
  DemSystem sys = make_system(m, rm, dt);
  sys.settings.periodic = {true, true, true};
  sys.settings.box_lo = {0, 0, 0};
  sys.settings.box_hi = {L, L, L};
  sys.settings.skin = 0.5e-4;
  // Lattice start (no initial overlap), then random velocities.
  const int k = int(std::ceil(std::cbrt(double(n))));
  const double a = L / k;
  int c = 0;
  for (int ix = 0; ix < k && c < n; ++ix)
    for (int iy = 0; iy < k && c < n; ++iy)
      for (int iz = 0; iz < k && c < n; ++iz, ++c)
        add_sphere(sys, m, std::min(R[c], 0.49 * a), {(ix + 0.5) * a, (iy + 0.5) * a, (iz + 0.5) * a},
                   {vrms * N(rng), vrms * N(rng), vrms * N(rng)});
  return sys;
}
}  // namespace

TEST_CASE("no damping, no friction: total energy drifts < 1e-4 over 1e5 steps", "[conservation]") {
  Mat m;
  m.E = 2.52e8;  // softened: the law is unchanged, the box stays dense and collisional
  m.e = 1.0;
  m.mu_s = 0;
  m.mu_r = 0;
  const double R = 1.5e-4, vrms = 0.1;
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double tc = hertz_contact_time(0.5 * mass, 0.5 * R, effective_modulus(m.E, m.nu, m.E, m.nu), 2 * vrms);
  DemSystem sys = random_box(m, RollingModel::None, tc / 50, 216, 0.45, vrms, 7);
  sys.step();
  const double E0 = sys.kinetic_energy() + sys.rotational_energy() + sys.elastic_energy();
  double worst = 0;
  size_t max_contacts = 0;
  for (int s = 0; s < 100000; ++s) {
    sys.step();
    if (s % 100 == 0) {
      const double E = sys.kinetic_energy() + sys.rotational_energy() + sys.elastic_energy();
      worst = std::max(worst, std::fabs(E - E0) / E0);
      max_contacts = std::max(max_contacts, sys.contact_count());
    }
  }
  INFO("rebuilds " << sys.rebuilds << ", max contacts " << max_contacts << ", worst drift " << worst);
  CHECK(max_contacts > 20);  // collisional: many contacts at once
  CHECK(sys.rebuilds > 10);
  CHECK(worst < 1e-4);
}

TEST_CASE("contact set equals brute force at every step across rebuilds", "[neighbors]") {
  Mat m;
  m.E = 2.52e8;
  const double dt = 2e-6;
  DemSystem sys = random_box(m, RollingModel::CDT, dt, 400, 0.4, 0.3, 11);
  sys.settings.gravity = {0, 0, -9.81};
  long mismatches = 0;
  for (int s = 0; s < 1000; ++s) {
    sys.step();
    if (sys.list_contacts() != sys.brute_force_contacts()) ++mismatches;
  }
  INFO("rebuilds: " << sys.rebuilds);
  CHECK(sys.rebuilds >= 5);
  CHECK(mismatches == 0);
  CHECK(sys.contact_count() > 0);
}

TEST_CASE("contact set equals brute force in a list of many blocks, and when radii grow between builds", "[neighbors]") {
  // The contact loop sweeps each block of the list only up to the gap twice the largest
  // displacement since the build (dem/system.cpp build_pairs). Grown radii void that bound until the
  // next build: pairs apart at the build by less than the growth must still be found.
  Mat m;
  m.E = 2.52e8;
  SECTION("a flowing box: many rebuilds") {
    DemSystem sys = random_box(m, RollingModel::CDT, 2e-6, 3000, 0.42, 0.3, 13);
    sys.settings.gravity = {0, 0, -9.81};
    sys.settings.skin = 1.0e-4;
    long mismatches = 0;
    for (int s = 0; s < 300; ++s) {
      sys.step();
      if (s % 3 == 0) mismatches += sys.list_contacts() != sys.brute_force_contacts();  // O(n^2): every third
    }
    INFO("rebuilds: " << sys.rebuilds << ", pairs " << sys.pairs().size());
    CHECK(sys.pairs().size() > 3 * 2048);  // several blocks
    CHECK(sys.rebuilds >= 3);
    CHECK(mismatches == 0);
  }
  SECTION("a nearly still box whose radii grow: one build, contacts made by the growth alone") {
    // 1 mm/s moves a sphere 2 nm per step, so the displacement bound stays far below the 0.3 um
    // each growth adds to a radius; the skin (100 um) is never used up, so no rebuild resets it.
    DemSystem sys = random_box(m, RollingModel::CDT, 2e-6, 3000, 0.42, 1e-3, 17);
    sys.settings.gravity = {0, 0, 0};
    sys.settings.skin = 1.0e-4;
    long mismatches = 0;
    size_t contacts_before = 0;
    for (int s = 0; s < 200; ++s) {
      if (s == 20) contacts_before = sys.contact_count();
      if (s >= 20 && s % 10 == 0) {
        sys.begin_property_change();
        for (size_t i = 0; i < sys.p.n_local; ++i) sys.p.radius[i] *= 1.0015;  // 0.15%, about 0.3 um
        sys.sync_ghost_properties(true);
      }
      sys.step();
      if (s >= 20) mismatches += sys.list_contacts() != sys.brute_force_contacts();
    }
    INFO("rebuilds: " << sys.rebuilds << ", contacts " << contacts_before << " -> " << sys.contact_count());
    CHECK(sys.rebuilds == 1);
    CHECK(sys.contact_count() > contacts_before + 100);  // the growth made contacts
    CHECK(mismatches == 0);
  }
}

// The determinism tests' flow: 4000 spheres (above the serial threshold) sliding on a floor for
// 1500 steps, which cross list rebuilds; `shares` pins the threads' split of the work (empty: the
// split re-cut from measured times, as in a run).
static DemSystem determinism_box(int threads, const std::vector<double>& shares = {}, bool outlet = false) {
  omp_set_num_threads(threads);
  Mat m;
  m.E = 2.52e8;
  DemSystem sys = random_box(m, RollingModel::CDT, 2e-6, 4000, 0.45, 0.3, 5);
  sys.settings.gravity = {3, 0, -9.81};
  add_wall(sys, m, make_plane({0, 0, 0}, {0, 0, 1}, 1, 0));
  sys.settings.periodic[2] = false;
  sys.settings.box_lo.z = -0.01;
  sys.settings.box_hi.z = 0.05;
  if (outlet) {
    // A plane across the flow at 80% of the box: the particles beyond it leave at the first step,
    // others cross it later; each is deleted within 50 steps (the batched removal's path).
    sys.outlets.push_back({{0.8 * sys.settings.box_hi.x, 0, 0}, {1, 0, 0}, "across"});
    sys.settings.outlet_delete_within_steps = 50;
  }
  if (!shares.empty()) sys.pin_thread_shares(shares);
  sys.run(1500);
  omp_set_num_threads(omp_get_num_procs());
  return sys;
}

// Every local particle's id, position, velocity and spin equal bit for bit, and the same rebuilds.
static void check_bit_identical(const DemSystem& a, const DemSystem& b) {
  REQUIRE(a.p.n_local == b.p.n_local);
  bool same = true;
  for (size_t i = 0; i < a.p.n_local; ++i)
    same = same && a.p.id[i] == b.p.id[i] && a.p.pos[i] == b.p.pos[i] && a.p.vel[i] == b.p.vel[i] &&
           a.p.omega[i] == b.p.omega[i];
  CHECK(same);
  CHECK(a.rebuilds == b.rebuilds);
}

TEST_CASE("a 2-thread run equals a 1-thread run bit for bit", "[determinism]") {
  check_bit_identical(determinism_box(1), determinism_box(2));
}

TEST_CASE("with an outlet, a 2-thread run equals a 1-thread run bit for bit, outflow events included", "[determinism][outlet]") {
  // The outlets' scan runs inside the first half-kick, each thread over its own share
  // (integrate_first_half), and serially only after a rebuild: the events and the state must not
  // depend on which of the two found a crossing, or on the thread count.
  const DemSystem a = determinism_box(1, {}, true), b = determinism_box(2, {}, true),
                  c = determinism_box(2, {0.1, 0.9}, true);
  REQUIRE(a.outlet_events.size() > 100);  // the first step's removals and later crossings
  for (const DemSystem* o : {&b, &c}) {
    REQUIRE(o->outlet_events.size() == a.outlet_events.size());
    bool same = true;
    for (size_t k = 0; k < a.outlet_events.size(); ++k)
      same = same && o->outlet_events[k].t == a.outlet_events[k].t && o->outlet_events[k].id == a.outlet_events[k].id &&
             o->outlet_events[k].pos == a.outlet_events[k].pos && o->outlet_events[k].vel == a.outlet_events[k].vel;
    CHECK(same);
    check_bit_identical(a, *o);
  }
  // Crossings after the first step: the scan in the kick found them, not only the first step's.
  CHECK(a.outlet_events.back().t > a.outlet_events.front().t);
}

TEST_CASE("a pinned lopsided split of the threads' work changes no result", "[determinism]") {
  // The pair loop's blocks and the particle loops are cut into per-thread shares that move with the
  // threads' measured speeds (balanced_split.hpp). Only which thread computes an item may move, never
  // the item's result or the order of a sum: pinned at 85/15 and at 10/90, a 2-thread run must equal
  // the 1-thread run bit for bit. The 1500 steps cross list rebuilds, so the pair blocks are re-cut.
  const DemSystem a = determinism_box(1);
  for (const std::vector<double>& shares : {std::vector<double>{0.85, 0.15}, std::vector<double>{0.1, 0.9}}) {
    const DemSystem b = determinism_box(2, shares);
    INFO("pinned shares " << shares[0] << " / " << shares[1]);
    CHECK(b.pair_split().share(0) == Approx(shares[0]));
    CHECK(b.particle_split().share(0) == Approx(shares[0]));
    check_bit_identical(a, b);
  }
}

TEST_CASE("fixed_chunk_sum gives the same bits on any thread count, and the serial chunked sum", "[determinism]") {
  // Terms whose sum depends on the order of addition (random signs, magnitudes from 1e-8 to 1e8),
  // so a reduction(+) would round differently with each split of the threads.
  const size_t n = 3 * kFixedSumChunk + 17;
  std::vector<double> v(n);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (size_t i = 0; i < n; ++i) v[i] = u(rng) * std::pow(10.0, 8.0 * u(rng));
  // The reference, written out: each chunk in index order, then the chunks in order.
  double ref = 0;
  for (size_t c0 = 0; c0 < n; c0 += kFixedSumChunk) {
    double s = 0;
    for (size_t i = c0; i < std::min(n, c0 + kFixedSumChunk); ++i) s += v[i];
    ref += s;
  }
  double plain = 0;
  for (double x : v) plain += x;
  INFO("the plain sum differs from the chunked one by " << plain - ref << ": the test's terms are order-sensitive");
  CHECK(plain != ref);
  std::vector<double> scratch;
  for (int threads : {1, 2, 3, 4}) {
    omp_set_num_threads(threads);
    CHECK(fixed_chunk_sum(n, scratch, true, [&](size_t i) { return v[i]; }) == ref);
    CHECK(fixed_chunk_sum(n, scratch, false, [&](size_t i) { return v[i]; }) == ref);
  }
  omp_set_num_threads(omp_get_num_procs());
  CHECK(fixed_chunk_sum(0, scratch, true, [&](size_t i) { return v[i]; }) == 0.0);
}

TEST_CASE("the energies and the largest overlap are the same bits on 1, 2 and 3 threads", "[determinism]") {
  // The stability check's sums run on the team (session 28); they must not depend on its size.
  DemSystem sys = determinism_box(1);
  // Above the serial threshold (2048 items), so the sums run on the team.
  REQUIRE(sys.pair_list_size() > 2048);
  REQUIRE(sys.p.n_local > 2048);
  struct E { double k, r, g, u, ov; };
  std::vector<E> e;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    e.push_back({sys.kinetic_energy(), sys.rotational_energy(), sys.potential_energy_gravity(), sys.elastic_energy(),
                 sys.max_overlap_ratio()});
  }
  omp_set_num_threads(omp_get_num_procs());
  for (size_t t = 1; t < e.size(); ++t) {
    CHECK(e[t].k == e[0].k);
    CHECK(e[t].r == e[0].r);
    CHECK(e[t].g == e[0].g);
    CHECK(e[t].u == e[0].u);
    CHECK(e[t].ov == e[0].ov);
  }
  // And they are the sums they claim to be: the kinetic energy against a plain serial sum.
  double k = 0;
  for (size_t i = 0; i < sys.p.n_local; ++i) k += 0.5 * sys.p.mass[i] * norm2(sys.p.vel[i]);
  CHECK(e[0].k == Approx(k).epsilon(1e-12));
  CHECK(e[0].k > 0);
  CHECK(e[0].u > 0);
  CHECK(e[0].ov > 0);
}

TEST_CASE("the threads' shares follow their measured speeds", "[determinism][balance]") {
  // Synthetic timings: each thread's time is the sum of its items' costs divided by its speed.
  using gransol::dem::BalancedSplit;
  auto drive = [](BalancedSplit& sp, size_t n, const std::vector<double>& speed, auto cost, int windows) {
    const int T = int(speed.size());
    std::vector<double> t(T);
    for (int s = 0; s < windows * BalancedSplit::kWindowSteps; ++s) {
      sp.prepare(n, T);
      for (int th = 0; th < T; ++th) {
        const auto r = sp.range(th, T);
        double c = 0;
        for (size_t i = r.lo; i < r.hi; ++i) c += cost(i);
        t[th] = c / speed[th];
        sp.record(th, T, r.hi - r.lo, t[th]);
      }
      sp.rebalance();
    }
    return t;  // the last step's times (s)
  };
  SECTION("uniform items, one thread 1.5x slower: shares 0.6 / 0.4, equal times") {
    BalancedSplit sp;
    const auto t = drive(sp, 100000, {1.0, 1.0 / 1.5}, [](size_t) { return 1e-6; }, 20);
    CHECK(sp.share(0) == Approx(1.5 / (1.0 + 1.5)).margin(0.002));  // shares in proportion to the speeds
    CHECK(t[1] / t[0] == Approx(1.0).margin(0.01));
  }
  SECTION("equal threads, items whose cost grows along the loop: the cut moves towards the costly end") {
    // cost(i) = 1 + 3 i / n: equal halves of the work where c + 1.5 c^2 = 1.25, c = (sqrt(8.5) - 1) / 3 = 0.6385
    BalancedSplit sp;
    const size_t n = 100000;
    const auto t = drive(sp, n, {1.0, 1.0}, [n](size_t i) { return 1e-7 * (1.0 + 3.0 * double(i) / double(n)); }, 30);
    CHECK(sp.share(0) == Approx((std::sqrt(8.5) - 1.0) / 3.0).margin(0.003));
    CHECK(t[1] / t[0] == Approx(1.0).margin(0.02));
  }
  SECTION("three threads: the ranges stay contiguous, ordered and cover every item") {
    BalancedSplit sp;
    drive(sp, 1000, {1.0, 0.3, 2.0}, [](size_t) { return 1e-6; }, 10);
    for (size_t n : {size_t(0), size_t(1), size_t(2), size_t(7), size_t(1000), size_t(123457)}) {
      sp.prepare(n, 3);
      size_t next = 0;
      for (int th = 0; th < 3; ++th) {
        const auto r = sp.range(th, 3);
        CHECK(r.lo == next);
        CHECK(r.hi >= r.lo);
        next = r.hi;
      }
      CHECK(next == n);
    }
    // a region run serially by its if clause: one thread takes everything
    sp.prepare(50, 3);
    CHECK(sp.range(0, 1).lo == 0);
    CHECK(sp.range(0, 1).hi == 50);
  }
  SECTION("a thread that stalls keeps at least a quarter of an even share") {
    BalancedSplit sp;
    drive(sp, 10000, {1.0, 1e-4}, [](size_t) { return 1e-6; }, 20);
    CHECK(sp.share(1) == Approx(0.25 / 2));  // kMinShareFactor / threads
  }
  SECTION("the imbalance and the thread time count what the threads recorded") {
    BalancedSplit sp;
    sp.prepare(100, 2);
    sp.record(0, 2, 50, 1.0);
    sp.record(1, 2, 50, 3.0);
    sp.rebalance();
    sp.record(0, 2, 50, 1.0);  // a step in which thread 1 recorded nothing is not counted
    sp.rebalance();
    CHECK(sp.measured_steps() == 1);
    CHECK(sp.imbalance() == Approx(0.5));  // slowest 3 s over the mean 2 s
    CHECK(sp.thread_seconds() == Approx(4.0));
    BalancedSplit one;
    one.prepare(100, 1);
    one.record(0, 1, 100, 2.0);
    one.rebalance();
    CHECK(one.imbalance() == 0);
    CHECK(one.thread_seconds() == Approx(2.0));
  }
  SECTION("a window without a measurement keeps the split") {
    BalancedSplit sp;
    sp.prepare(100, 2);
    for (int s = 0; s < 3 * BalancedSplit::kWindowSteps; ++s) sp.rebalance();
    CHECK(sp.share(0) == 0.5);
  }
}

TEST_CASE("an insertion keeps the history of contacts across a periodic boundary", "[neighbors]") {
  // After add_particle the lists still name the ghosts by their indices counted from the old
  // number of locals, until the next rebuild gathers the history by particle ids. Counted from the
  // grown number (before session 28), every pair across a periodic boundary was keyed to the new
  // particle or to another ghost's owner: its tangential spring was lost at each insertion.
  // A simple cubic lattice of touching spheres (overlap 0.1% of a diameter), periodic in x, y and
  // z, its layers sliding past each other in x: every contact builds a tangential spring, and the
  // lattice's faces touch across each boundary.
  Mat m;
  m.E = 2.52e8;
  DemSystem sys = make_system(m, RollingModel::CDT, 2e-6);
  const int k = 10;
  const double R = 2e-4, a = 2 * R * (1 - 1e-3), L = k * a;
  sys.settings.periodic = {true, true, true};
  sys.settings.box_lo = {0, 0, 0};
  sys.settings.box_hi = {L, L, L};
  sys.settings.skin = 0.5e-4;
  for (int ix = 0; ix < k; ++ix)
    for (int iy = 0; iy < k; ++iy)
      for (int iz = 0; iz < k; ++iz)
        add_sphere(sys, m, R, {(ix + 0.5) * a, (iy + 0.5) * a, (iz + 0.5) * a}, {iz % 2 ? 1e-3 : -1e-3, 0, 0});
  sys.run(20);
  const auto normalised = [](const DemSystem& s) {
    std::map<std::pair<int64_t, int64_t>, std::pair<Vec3, Vec3>> h;
    for (const auto& r : s.pair_history()) {
      if (r.a < r.b) h[{r.a, r.b}] = {r.shear, r.roll};
      else h[{r.b, r.a}] = {r.shear * -1.0, r.roll * -1.0};  // the stored orientation is the list's
    }
    return h;
  };
  const auto before = normalised(sys);
  // Pairs across a periodic boundary: centres more than half a period apart along an axis.
  std::map<int64_t, size_t> index;
  for (size_t i = 0; i < sys.p.n_local; ++i) index[sys.p.id[i]] = i;
  size_t across = 0;
  for (const auto& [ids, h] : before) {
    const Vec3 d = sys.p.pos[index[ids.first]] - sys.p.pos[index[ids.second]];
    across += std::abs(d.x) > 0.5 * L || std::abs(d.y) > 0.5 * L || std::abs(d.z) > 0.5 * L;
  }
  INFO(before.size() << " contacts with history, " << across << " across a periodic boundary");
  REQUIRE(across > 20);
  // One sphere added, then the rebuild that the next step would make.
  const int64_t added = sys.add_particle(0, 0.5 * R, sys.p.mass[0] / 8, {a, a, a}, {0, 0, 0}, 293.15,
                                         sys.p.compl_n[0], sys.p.compl_t[0]);  // at a cube centre, clear of the lattice
  sys.rebuild();
  auto after = normalised(sys);
  for (auto it = after.begin(); it != after.end();)
    it = (it->first.first == added || it->first.second == added) ? after.erase(it) : std::next(it);
  size_t lost = 0, changed = 0;
  for (const auto& [ids, h] : before) {
    const auto it = after.find(ids);
    if (it == after.end()) ++lost;
    else changed += !(it->second.first == h.first) || !(it->second.second == h.second);
  }
  CHECK(lost == 0);
  CHECK(changed == 0);
  CHECK(after.size() == before.size());  // and no history appeared on a pair that had none
}

TEST_CASE("contact history survives list rebuilds", "[neighbors]") {
  // A sphere resting on a slope below its sliding limit holds still only if its tangential spring
  // is kept; forcing a rebuild every step must not change that.
  Mat m;
  m.E = 2.52e9;
  m.Ew = 3.6e9;
  const double R = 2.5e-4, th = std::atan(0.2);
  const double dt = 0.1 * rayleigh_time(R, m.rho, m.E, m.nu);
  DemSystem sys = make_system(m, RollingModel::CDT, dt);
  sys.settings.gravity = {9.81 * std::sin(th), 0, -9.81 * std::cos(th)};
  add_wall(sys, m, make_plane({0, 0, 0}, {0, 0, 1}, 1, 0));
  add_sphere(sys, m, R, {0, 0, R * 0.9999}, {0, 0, 0});
  for (int s = 0; s < 20000; ++s) { sys.request_rebuild(); sys.step(); }
  CHECK(std::fabs(sys.p.pos[0].x) < 2.5e-6);
}

TEST_CASE("periodic images: a pair across the boundary feels the same force as inside", "[neighbors]") {
  Mat m;
  m.E = 2.52e8;
  auto pair_at = [&](double x0) {
    DemSystem sys = make_system(m, RollingModel::None, 1e-7);
    sys.settings.periodic = {true, true, true};
    sys.settings.box_lo = {0, 0, 0};
    sys.settings.box_hi = {0.01, 0.01, 0.01};
    const double R = 2e-4;
    add_sphere(sys, m, R, {x0, 0.005, 0.005}, {0, 0, 0});
    double x1 = x0 + 1.9 * R;
    if (x1 >= 0.01) x1 -= 0.01;
    add_sphere(sys, m, R, {x1, 0.005, 0.005}, {0, 0, 0});
    sys.step();
    return sys.p.force[index_of(sys, 0)].x;
  };
  const double inside = pair_at(0.004), across = pair_at(0.0099);
  CHECK(inside < 0);
  CHECK(across == Approx(inside).epsilon(1e-9));
}

TEST_CASE("an unstable run is caught: a time step far above the Rayleigh time", "[reliability]") {
  Mat m;
  m.E = 2.52e8;
  m.e = 0.9;
  const double R = 1.5e-4;
  const double tR = rayleigh_time(R, m.rho, m.E, m.nu);
  DemSystem sys = random_box(m, RollingModel::CDT, 3.0 * tR, 216, 0.5, 0.5, 9);
  sys.settings.check_every = 10;
  sys.settings.max_overlap_fraction = 1e9;  // leave it to the energy check
  CHECK_THROWS_AS(sys.run(20000), InstabilityError);
  // The same box at a sound step runs clean under both checks.
  DemSystem ok = random_box(m, RollingModel::CDT, 0.1 * tR, 216, 0.5, 0.5, 9);
  ok.settings.check_every = 10;
  CHECK_NOTHROW(ok.run(5000));
}

TEST_CASE("the energy check books periodic wraps along gravity (no false alarm, real growth still caught)",
          "[reliability]") {
  // Gravity along the periodic x direction: each wrap moves a particle by -L and so lifts its
  // potential -m g.x by m g L although nothing physical happened. Before the wrap was booked, the
  // standard bench case (gravity tilted 27.3 degrees, periodic in x) stopped at step 5400 of its pour.
  Mat m;
  m.E = 2.52e8;
  const double R = 1.5e-4, L = 2e-3;
  DemSystem sys = make_system(m, RollingModel::CDT, 1e-6);
  sys.settings.gravity = {9.81, 0, 0};
  sys.settings.periodic = {true, true, true};
  sys.settings.box_lo = {0, 0, 0};
  sys.settings.box_hi = {L, L, L};
  sys.settings.skin = 0.5e-4;
  sys.settings.check_every = 10;
  add_sphere(sys, m, R, {0.5e-3, 1e-3, 1e-3}, {0, 0, 0});
  add_sphere(sys, m, R, {1.5e-3, 1e-3, 1.4e-3}, {0.05, 0, 0});
  // 0.1 s of free fall along x: v = 0.98 m/s, travel 49 mm, about 24 wraps of the 2 mm period.
  CHECK_NOTHROW(sys.run(100000));
  CHECK(sys.p.vel[0].x == Approx(0.981).epsilon(1e-3));
  // Energy put in by hand between checks is still caught with the same wraps going on.
  sys.p.vel[0].x *= 1.5;
  CHECK_THROWS_AS(sys.run(20), InstabilityError);
}

TEST_CASE("outlet: a crossed particle is recorded at its crossing step, leaves the energy ledger at once and is deleted within outlet_delete_within_steps", "[outlet]") {
  // Twenty spheres, far apart (no contacts, no gravity), fly in +x at staggered speeds through an
  // outlet plane at x = 0: particle k crosses it when its x_k(t) = x0 + v_k t passes 0.
  Mat m;
  const double dt = 1e-6, R = 2e-4;
  for (int D : {1, 7, 50}) {
    DemSystem sys = make_system(m, RollingModel::None, dt);
    sys.settings.skin = 1e-2;  // no rebuild for displacement within the 3 ms: only crossings rebuild
    sys.settings.outlet_delete_within_steps = D;
    sys.outlets.push_back({{0, 0, 0}, {1, 0, 0}, "out"});
    for (int k = 0; k < 20; ++k) add_sphere(sys, m, R, {-1e-3, 0.002 * k, 0}, {0.5 + 0.05 * k, 0, 0});
    long max_age = 0;
    std::map<int64_t, long> crossed_at;
    for (long s = 1; s <= 3000; ++s) {
      sys.step();
      // Every crossed particle is still in the system for at most D steps.
      for (size_t i = 0; i < sys.p.n_local; ++i)
        if (sys.crossed(i)) {
          auto it = crossed_at.emplace(sys.p.id[i], s).first;
          max_age = std::max(max_age, s - it->second);
        }
      // The energy ledger counts only the particles not yet past the outlet.
      double ke = 0;
      for (size_t i = 0; i < sys.p.n_local; ++i)
        if (!sys.crossed(i)) ke += 0.5 * sys.p.mass[i] * norm2(sys.p.vel[i]);
      REQUIRE(sys.kinetic_energy() == Approx(ke).margin(1e-30));
    }
    INFO("D = " << D);
    CHECK(max_age <= D - 1);
    if (D > 1) CHECK(max_age == D - 1);  // the first of a batch waits the full bound here (no other rebuild)
    REQUIRE(sys.outlet_events.size() == 20);
    CHECK(sys.p.n_local == 0);
    for (const auto& e : sys.outlet_events) {
      // Recorded at the end of the step in which x = -1 mm + v t passes 0.
      const double vk = e.vel.x;
      const double t_cross = 1e-3 / vk;
      CHECK(e.t >= t_cross - 1e-12);
      CHECK(e.t < t_cross + dt + 1e-12);
    }
    // Fewer rebuilds when crossings share them: each crossing rebuilds with D = 1.
    if (D == 1) CHECK(sys.rebuilds >= 20);
    if (D == 50) CHECK(sys.rebuilds < 20);
  }
}
