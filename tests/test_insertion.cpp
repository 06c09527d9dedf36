// Insertion: size distribution and volume fraction of a packed region; bad regions refused.
#include "dem/insertion.hpp"
#include "dem_fixture.hpp"
#include <catch2/catch.hpp>

using namespace gransol::test;

static SizeDistribution table3_8_region1() {
  SizeDistribution d;
  d.kind = SizeDistribution::Kind::Discrete;
  d.diameters = {274e-6, 381e-6, 471e-6, 610e-6};  // Table 3.8, region 1
  d.mass_fractions = {0.006, 0.515, 0.474, 0.005};
  return d;
}

// A box region of the test material's compliances.
static InsertionRegion region_of(const Mat& m, const char* name, double phi, const Vec3& lo, const Vec3& hi) {
  InsertionRegion reg;
  reg.name = name;
  reg.phi = phi;
  reg.lo = lo;
  reg.hi = hi;
  reg.compl_n = normal_compliance(m.E, m.nu);
  reg.compl_t = shear_compliance(m.E, m.nu);
  return reg;
}

TEST_CASE("packing 1e4 particles of Table 3.8 region 1 at phi = 0.6", "[insertion]") {
  SizeSampler sampler(table3_8_region1());
  InsertionRegion reg;
  reg.name = "test";
  reg.phi = 0.6;
  // ~1e4 particles: mean particle volume ~ 3.7e-11 m^3
  reg.lo = {0, 0, 0};
  reg.hi = {0.0100, 0.0100, 0.0062};
  std::mt19937_64 rng(3);
  PackResult pr = pack_region(reg, sampler, nullptr, rng);
  INFO("particles " << pr.pos.size() << ", sweeps " << pr.iterations << ", residual overlap " << pr.max_overlap_ratio);
  CHECK(pr.pos.size() > 9000);
  CHECK(pr.pos.size() < 12000);
  CHECK(pr.phi_achieved == Approx(0.6).epsilon(0.05));
  // Solid volume from the actual particles
  double V = 0;
  std::vector<double> mass_by_class(4, 0);
  const auto& d = sampler.distribution().diameters;
  for (double di : pr.diameter) {
    const double v = M_PI / 6 * di * di * di;
    V += v;
    for (size_t k = 0; k < d.size(); ++k)
      if (di == d[k]) mass_by_class[k] += v;
  }
  const double box = 0.01 * 0.01 * 0.0062;
  CHECK(V / box == Approx(0.6).epsilon(0.05));
  const double target[4] = {0.6, 51.5, 47.4, 0.5};
  for (int k = 0; k < 4; ++k) {
    INFO("class " << d[k] * 1e6 << " um");
    CHECK(std::fabs(100 * mass_by_class[k] / V - target[k]) < 1.0);
  }
  // Centres inside the box, overlaps relaxed
  for (auto& x : pr.pos) {
    CHECK(x.x >= 0);
    CHECK(x.x <= 0.01);
  }
  CHECK(pr.max_overlap_ratio < 2e-3);
}

TEST_CASE("an insertion region that cannot reach its phi is refused", "[insertion][bad-input]") {
  SizeSampler sampler(table3_8_region1());
  InsertionRegion reg;
  reg.name = "too_dense";
  reg.phi = 0.7;
  reg.lo = {0, 0, 0};
  reg.hi = {0.003, 0.003, 0.003};
  std::mt19937_64 rng(1);
  CHECK_THROWS_WITH(pack_region(reg, sampler, nullptr, rng), Catch::Contains("too_dense"));
  reg.phi = 0.62;
  reg.all_in = true;
  reg.hi = {0.0008, 0.003, 0.003};  // thinner than two particles, all_in
  CHECK_THROWS_WITH(pack_region(reg, sampler, nullptr, rng, 2e-3, 300), Catch::Contains("cannot reach phi"));
}

TEST_CASE("lognormal d_eff of Table 2.4 has the expected mean", "[insertion]") {
  SizeDistribution d;
  d.kind = SizeDistribution::Kind::Lognormal;
  d.ln_mean = 6.04;
  d.ln_sigma = 0.14;
  d.unit = 1e-6;
  SizeSampler s(d);
  std::mt19937_64 rng(2);
  double sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) sum += s.draw(rng);
  // Eq. 2.18: E(d) = exp(phi + omega^2/2) um = 424.0 um
  CHECK(sum / n == Approx(std::exp(6.04 + 0.5 * 0.14 * 0.14) * 1e-6).epsilon(0.005));
  // Truncated at exp(phi + 4 omega) = 735 um, the largest sphere the packer and the Verlet list
  // expect: of 2e5 untruncated draws about 6 would lie above it.
  double dmax = 0;
  for (int i = 0; i < 200000; ++i) dmax = std::max(dmax, s.draw(rng));
  CHECK(dmax <= d.max_diameter());
  CHECK(d.max_diameter() == Approx(std::exp(6.04 + 4 * 0.14) * 1e-6));
}

TEST_CASE("top-up insertion adds particles only where the region is below phi", "[insertion]") {
  Mat m;
  DemSystem sys = make_system(m, RollingModel::CDT, 1e-6);
  InsertionRegion reg = region_of(m, "r", 0.3, {0, 0, 0}, {0.004, 0.004, 0.004});
  SizeSampler sampler(table3_8_region1());
  std::mt19937_64 rng(5);
  const size_t n1 = insert_region(sys, reg, sampler, rng);
  CHECK(n1 > 100);
  const size_t n2 = insert_region(sys, reg, sampler, rng);  // already full
  CHECK(n2 <= 1);
}

// The thesis's inlet (section 2.3.3): a continuous stream of 1.20 kg/s, i.e. LIGGGHTS's
// insert/rate/region. Over k periods the schedule must have delivered rate x k x period to within
// half a particle: it asks each time for the whole debt, so rounding cannot pile up, and the count
// of particles follows the size (600 um spheres: (5/6)^3 as many as 500 um for the same mass).
TEST_CASE("a mass-rate inlet delivers rate x time to within half a particle, whatever the size", "[insertion]") {
  Mat m;
  for (double d : {500e-6, 600e-6}) {
    DemSystem sys = make_system(m, RollingModel::CDT, 1e-6);
    InsertionRegion reg = region_of(m, "stream", 0.5, {0, 0, 0}, {0.004, 0.004, 0.010});
    reg.density = m.rho;
    reg.period = 0.005;
    reg.mass_rate = 0.006;  // kg/s: 3e-5 kg a period, 5 periods well under the box's cap (2.6e-4 kg)
    SizeDistribution mono;
    mono.diameters = {d};
    InsertionSchedule q(reg, mono, 7);
    const double mp = m.rho * M_PI / 6 * d * d * d;
    for (int k = 1; k <= 5; ++k) {
      sys.time = (k - 1) * reg.period;
      q(sys);
      INFO("d = " << d * 1e6 << " um, period " << k << ": inserted " << q.inserted_mass << " kg, owed " << q.mass_owed_kg());
      CHECK(q.mass_owed_kg() == Approx(reg.mass_rate * k * reg.period).epsilon(1e-12));
      CHECK(std::fabs(q.mass_behind_kg()) <= 0.5 * mp * (1 + 1e-9));
      CHECK(q.inserted == sys.p.n_local);
      q(sys);  // same time again: nothing is due
      CHECK(q.inserted == sys.p.n_local);
    }
    const double n_expected = reg.mass_rate * 5 * reg.period / mp;
    CHECK(std::fabs(double(sys.p.n_local) - n_expected) <= 0.5 + 1e-9);
  }
}

// A box too small for the rate fills to its phi cap and owes the rest; once the flow has carried
// its particles away, the next period takes the backlog (up to the cap again).
TEST_CASE("a mass-rate inlet at its phi cap carries the mass it could not insert", "[insertion]") {
  Mat m;
  DemSystem sys = make_system(m, RollingModel::CDT, 1e-6);
  InsertionRegion reg = region_of(m, "crowded", 0.4, {0, 0, 0}, {0.004, 0.004, 0.004});
  reg.density = m.rho;
  reg.period = 0.01;
  reg.mass_rate = 0.02;  // 2e-4 kg a period against a cap of 0.4 x 64 mm^3 x rho
  SizeDistribution mono;
  mono.diameters = {500e-6};
  InsertionSchedule q(reg, mono, 3);
  const double cap = reg.phi * 6.4e-8 * m.rho, mp = m.rho * M_PI / 6 * 125e-12;
  REQUIRE(cap < 0.5 * reg.mass_rate * reg.period);
  q(sys);
  INFO("cap " << cap << " kg, inserted " << q.inserted_mass << " kg, behind " << q.mass_behind_kg() << " kg");
  CHECK(std::fabs(q.inserted_mass - cap) <= mp);
  CHECK(q.mass_behind_kg() == Approx(reg.mass_rate * reg.period - q.inserted_mass).epsilon(1e-12));
  sys.time = reg.period;  // the box is still full: nothing fits, the debt grows by a period
  const double before = q.inserted_mass;
  q(sys);
  CHECK(q.inserted_mass - before <= mp);
  CHECK(q.mass_behind_kg() > 1.9 * reg.mass_rate * reg.period - 2 * cap);
  for (size_t i = 0; i < sys.p.n_local; ++i) sys.p.pos[i].z += 0.01;  // carried away by the flow
  sys.time = 2 * reg.period;
  const double before2 = q.inserted_mass;
  q(sys);
  CHECK(std::fabs(q.inserted_mass - before2 - cap) <= mp);  // the box refilled to its cap
  CHECK(q.mass_behind_kg() == Approx(3 * reg.mass_rate * reg.period - q.inserted_mass).epsilon(1e-12));
}

TEST_CASE("insertion keeps spheres out of the walls next to the region", "[insertion]") {
  // A region whose faces lie 0.1 mm from a floor (z = 0) and a side wall (y = 0), filled from a
  // mix whose largest spheres have r = 305 um: a centre placed by the region alone could sit
  // 0.1 mm from a wall, i.e. 67% of a radius inside it, and the elastic energy of that overlap
  // would appear from nowhere at the first step (the energy-growth alarm of the session-4
  // polydisperse runs). Every sphere must clear both walls to the packing tolerance, once and
  // on a top-up into the same region.
  Mat m;
  DemSystem sys = make_system(m, RollingModel::CDT, 1e-6);
  add_wall(sys, m, make_plane({0, 0, 0}, {0, 0, 1}, 1, 0));
  add_wall(sys, m, make_plane({0, 0, 0}, {0, 1, 0}, 1, 1));
  InsertionRegion reg = region_of(m, "near walls", 0.45, {0.0, 0.0001, 0.0001}, {0.004, 0.004, 0.003});
  SizeDistribution big;
  big.kind = SizeDistribution::Kind::Discrete;
  big.diameters = {381e-6, 610e-6};
  big.mass_fractions = {0.5, 0.5};
  SizeSampler sampler(big);
  std::mt19937_64 rng(11);
  const size_t n1 = insert_region(sys, reg, sampler, rng);
  REQUIRE(n1 > 50);
  reg.period = 0.01;  // a top-up: keeps what fits
  insert_region(sys, reg, sampler, rng);
  double worst = 0;
  for (size_t i = 0; i < sys.p.n_local; ++i) {
    const double r = sys.p.radius[i];
    worst = std::max(worst, (r - sys.p.pos[i].z) / r);
    worst = std::max(worst, (r - sys.p.pos[i].y) / r);
  }
  INFO("particles " << sys.p.n_local << ", worst wall overlap / r " << worst);
  CHECK(worst < 2e-3);
}

TEST_CASE("insertion keeps centres off the back of a one-sided finite wall", "[insertion]") {
  // A finite one-sided rectangle (normal +z) under a region whose lower face lies on its plane
  // (region A, as check_spread's inlet regions lie on its channel side wall) or 0.1 mm behind it
  // (region B). The contact loop sees no contact for a centre on or behind a finite element, so a
  // sphere placed there slides untouched until a neighbour nudges it to the front, where it meets
  // an overlap near its radius: check_spread 800 C seed 2 stopped on the overlap alarm at
  // t = 3.904 s that way (session 25; the relaxation's clamp had put a centre at z = 0.0144 m, on
  // the wall). Every sphere must stand in front of the wall and clear it, one-off and top-up.
  Mat m;
  DemSystem sys = make_system(m, RollingModel::CDT, 1e-6);
  add_wall(sys, m, make_rectangle({-0.001, -0.001, 0.0}, {0.012, 0, 0}, {0, 0.012, 0}, 1, 0));
  REQUIRE(sys.walls.back().normal.z == Approx(1.0));
  SizeSampler sampler(table3_8_region1());
  std::mt19937_64 rng(5);
  InsertionRegion a = region_of(m, "on the wall", 0.55, {0.0, 0.0, 0.0}, {0.004, 0.004, 0.0015});
  InsertionRegion b = region_of(m, "behind the wall", 0.55, {0.005, 0.0, -0.0001}, {0.009, 0.004, 0.0015});
  for (InsertionRegion* reg : {&a, &b}) {
    REQUIRE(insert_region(sys, *reg, sampler, rng) > 50);
    reg->period = 0.01;  // top-ups into the same region keep what fits
  }
  for (int k = 0; k < 3; ++k)
    for (InsertionRegion* reg : {&a, &b}) {
      // make room, as a flow would: drop a third of each region's spheres, then top it up
      for (size_t i = 0; i < sys.p.n_local; ++i)
        if (i % 3 == size_t(k)) sys.p.pos[i].z += 1.0;
      insert_region(sys, *reg, sampler, rng);
    }
  size_t near = 0, behind = 0;
  double worst = 0;
  for (size_t i = 0; i < sys.p.n_local; ++i) {
    const double r = sys.p.radius[i], z = sys.p.pos[i].z;
    if (z > 0.5) continue;  // moved away above
    ++near;
    if (z <= 0) ++behind;
    worst = std::max(worst, (r - z) / r);
  }
  INFO("spheres by the wall " << near << ", centres on or behind it " << behind << ", worst overlap / r " << worst);
  REQUIRE(near > 200);
  CHECK(behind == 0);
  CHECK(worst < 2e-3);
}

TEST_CASE("a one-off fill next to an earlier fill keeps phi and clears every overlap", "[insertion]") {
  // The Chapter 3 quick strip's region 5 (Table 3.7) shares x = 49-50 mm with region 2, filled
  // first. Relaxation alone left up to 12 spheres caged between the fixed particles (overlaps of
  // 42-67% of a radius after 4000 sweeps) for seeds 2 and 3, and the fill was refused for losing
  // 1.1-1.3% of its solid (session 6); the ctests quick_strip_fills_for_seed_1..3 run that
  // case. Here the layout in miniature (a 1.2 mm layer, region A at phi 0.5, then region B
  // overlapping A's last millimetre), where the re-placement rounds run for most seeds: they
  // must keep B's phi within 1% and leave no overlap above the tolerance, checked pair by pair.
  Mat m;
  SizeDistribution mix;  // Table 3.8, region 2
  mix.kind = SizeDistribution::Kind::Discrete;
  mix.diameters = {274e-6, 381e-6, 471e-6};
  mix.mass_fractions = {0.021, 0.689, 0.290};
  int jammed_first_round = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    DemSystem sys = make_system(m, RollingModel::CDT, 1e-6);
    SizeSampler sampler(mix);
    std::mt19937_64 rng(seed);
    InsertionRegion a = region_of(m, "A", 0.5, {0.0, 0.0, 0.0}, {0.002, 0.0012, 0.00318});
    insert_region(sys, a, sampler, rng);
    const size_t na = sys.p.n_local;
    InsertionRegion b = region_of(m, "B", 0.5, {0.001, 0.0, 0.0}, {0.0161, 0.0012, 0.00318});
    PackResult pr;
    constexpr int kSweeps = 4000;  // insert_region's one-off budget; its first round is half of it
    REQUIRE_NOTHROW(pr = pack_region(b, sampler, &sys, rng, 2e-3, kSweeps));
    INFO("seed " << seed << ": " << pr.pos.size() << " spheres, phi " << pr.phi_achieved << ", sweeps " << pr.iterations);
    if (pr.iterations > kSweeps / 2) ++jammed_first_round;
    CHECK(pr.phi_achieved > 0.99 * 0.5);
    CHECK(pr.max_overlap_ratio < 2e-3);
    double worst = 0;
    for (size_t i = 0; i < pr.pos.size(); ++i) {
      const double ri = 0.5 * pr.diameter[i];
      for (size_t j = 0; j < na; ++j) {
        const double d = norm(pr.pos[i] - sys.p.pos[j]), rj = sys.p.radius[j];
        if (d < ri + rj) worst = std::max(worst, (ri + rj - d) / std::min(ri, rj));
      }
      for (size_t j = 0; j < i; ++j) {
        const double rj = 0.5 * pr.diameter[j], d = norm(pr.pos[i] - pr.pos[j]);
        if (d < ri + rj) worst = std::max(worst, (ri + rj - d) / std::min(ri, rj));
      }
    }
    CHECK(worst < 2e-3);
  }
  WARN("seeds whose fill needed re-placement rounds: " << jammed_first_round << " of 6");
}
