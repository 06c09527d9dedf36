// Analytic checks of the contact law: head-on collisions (restitution, Hertz contact time).
#include "dem_fixture.hpp"
#include "dem/contact_batch.hpp"
#include <catch2/catch.hpp>
#include <random>

using namespace gransol::test;

namespace {
struct Outcome { double e_measured; double contact_time; };

// Two equal spheres approaching head-on at relative speed v; returns restitution and contact time.
Outcome pp_collision(double e, double v, double R = 2.0e-4) {
  Mat m;
  m.e = e;
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double Eeff = effective_modulus(m.E, m.nu, m.E, m.nu);
  const double tc = hertz_contact_time(0.5 * mass, 0.5 * R, Eeff, v);
  DemSystem sys = make_system(m, RollingModel::CDT, tc / 2000);
  const double gap = 1e-3 * R;
  const int64_t a = add_sphere(sys, m, R, {-R - gap, 0, 0}, {0.5 * v, 0, 0});
  const int64_t b = add_sphere(sys, m, R, {R + gap, 0, 0}, {-0.5 * v, 0, 0});
  double t_in = -1, t_out = -1;
  for (long s = 0; s < 200000; ++s) {
    sys.step();
    const bool touching = sys.contact_count() > 0;
    if (touching && t_in < 0) t_in = sys.time - 0.5 * sys.settings.dt;
    if (!touching && t_in >= 0) { t_out = sys.time - 0.5 * sys.settings.dt; break; }
  }
  const auto& p = sys.p;
  const double vr = p.vel[index_of(sys, b)].x - p.vel[index_of(sys, a)].x;
  return {vr / v, t_out - t_in};
}

// A sphere falling onto an alumina plane, no gravity, normal speed v.
Outcome wall_collision(double e, double v, double R = 2.0e-4) {
  Mat m;
  m.e_w = e;
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double Eeff = effective_modulus(m.E, m.nu, m.Ew, m.nuw);
  const double tc = hertz_contact_time(mass, R, Eeff, v);
  DemSystem sys = make_system(m, RollingModel::CDT, tc / 2000);
  add_wall(sys, m, make_plane({0, 0, 0}, {0, 0, 1}, 1, 0));
  add_sphere(sys, m, R, {0, 0, R * 1.001}, {0, 0, -v});
  double t_in = -1, t_out = -1;
  for (long s = 0; s < 200000; ++s) {
    sys.step();
    const bool touching = sys.contact_count() > 0;
    if (touching && t_in < 0) t_in = sys.time - 0.5 * sys.settings.dt;
    if (!touching && t_in >= 0) { t_out = sys.time - 0.5 * sys.settings.dt; break; }
  }
  return {sys.p.vel[0].z / v, t_out - t_in};
}
}  // namespace

TEST_CASE("head-on particle-particle restitution matches input e within 2%", "[analytic][collision]") {
  for (double e : {0.3, 0.531, 0.9})
    for (double v : {0.05, 0.3, 2.0}) {
      INFO("e = " << e << ", v = " << v << " m/s");
      const Outcome o = pp_collision(e, v);
      CHECK(o.e_measured == Approx(e).epsilon(0.02));
    }
}

TEST_CASE("head-on particle-wall restitution matches input e within 2%", "[analytic][collision]") {
  for (double e : {0.3, 0.531, 0.9})
    for (double v : {0.05, 0.3, 2.0}) {
      INFO("e = " << e << ", v = " << v << " m/s");
      CHECK(wall_collision(e, v).e_measured == Approx(e).epsilon(0.02));
    }
}

TEST_CASE("elastic Hertz contact lasts as long as Hertz theory says, within 1%", "[analytic][collision]") {
  const double R = 2.0e-4;
  Mat m;
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  for (double v : {0.05, 0.5, 2.0}) {
    INFO("v = " << v);
    const Outcome pp = pp_collision(1.0, v, R);
    CHECK(pp.e_measured == Approx(1.0).epsilon(1e-3));
    CHECK(pp.contact_time ==
          Approx(hertz_contact_time(0.5 * mass, 0.5 * R, effective_modulus(m.E, m.nu, m.E, m.nu), v)).epsilon(0.01));
    const Outcome pw = wall_collision(1.0, v, R);
    CHECK(pw.contact_time ==
          Approx(hertz_contact_time(mass, R, effective_modulus(m.E, m.nu, m.Ew, m.nuw), v)).epsilon(0.01));
  }
}

TEST_CASE("clamping the attractive normal force raises restitution (limit_force)", "[analytic][collision]") {
  // With the viscous force allowed to pull at the end of the contact (LIGGGHTS default) the Tsuji
  // damping reproduces e exactly; clamping Fn >= 0 ends the contact early with a higher rebound.
  Mat m;
  m.e = 0.3;
  const double R = 2e-4, v = 0.5;
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double tc = hertz_contact_time(0.5 * mass, 0.5 * R, effective_modulus(m.E, m.nu, m.E, m.nu), v);
  DemSystem sys = make_system(m, RollingModel::None, tc / 2000);
  sys.settings.limit_force = true;
  add_sphere(sys, m, R, {-R * 1.001, 0, 0}, {0.5 * v, 0, 0});
  add_sphere(sys, m, R, {R * 1.001, 0, 0}, {-0.5 * v, 0, 0});
  bool was = false;
  for (long s = 0; s < 100000; ++s) {
    sys.step();
    if (sys.contact_count() > 0) was = true;
    else if (was) break;
  }
  const double e = (sys.p.vel[1].x - sys.p.vel[0].x) / v;
  CHECK(e > 0.33);
}

TEST_CASE("effective moduli follow Eq. 3.2-3.3", "[analytic]") {
  const double E = 252e9, nu = 0.258;
  CHECK(effective_modulus(E, nu, E, nu) == Approx(E / (2 * (1 - nu * nu))));
  CHECK(effective_shear_modulus(E, nu, E, nu) == Approx(E / (4 * (2 - nu) * (1 + nu))));
  CHECK(restitution_beta(1.0) == 0.0);
  CHECK(restitution_beta(0.5) == Approx(std::log(0.5) / std::sqrt(std::log(0.5) * std::log(0.5) + M_PI * M_PI)));
}

#include <filesystem>
#include <fstream>
namespace {
// Steps until the sphere has touched and left the wall (at most 2e5 steps); the largest number of
// contacts seen at once.
size_t most_contacts_through_one_bounce(DemSystem& sys) {
  size_t most = 0;
  bool was = false;
  for (long s = 0; s < 200000; ++s) {
    sys.step();
    const size_t c = sys.contact_count();
    most = std::max(most, c);
    if (c > 0) was = true;
    else if (was) break;
  }
  return most;
}
}  // namespace

TEST_CASE("STL mesh wall: a sphere on a shared triangle edge gets one contact, as on a plane", "[analytic][collision][walls]") {
  // A 2 x 2 mm square in z = 0 split into two triangles along its diagonal; the sphere lands on
  // the diagonal, where both triangles report an edge contact: the group dedup keeps one.
  const auto path = std::filesystem::temp_directory_path() / "gransol_square.stl";
  std::ofstream(path) << "solid sq\nfacet normal 0 0 1\nouter loop\nvertex -1 -1 0\nvertex 1 -1 0\nvertex 1 1 0\nendloop\nendfacet\n"
                         "facet normal 0 0 1\nouter loop\nvertex -1 -1 0\nvertex 1 1 0\nvertex -1 1 0\nendloop\nendfacet\nendsolid sq\n";
  auto tris = read_stl(path.string(), 1e-3, 1, 0);
  REQUIRE(tris.size() == 2);
  CHECK(tris[0].normal.z == Approx(1.0));
  const double e = 0.531, v = 0.3, R = 2.0e-4;
  Mat m;
  m.e_w = e;
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double tc = hertz_contact_time(mass, R, effective_modulus(m.E, m.nu, m.Ew, m.nuw), v);
  DemSystem sys = make_system(m, RollingModel::CDT, tc / 2000);
  for (auto& t : tris) add_wall(sys, m, t);
  add_sphere(sys, m, R, {0.0, 0.0, R * 1.001}, {0, 0, -v});  // on the diagonal x = y
  CHECK(most_contacts_through_one_bounce(sys) == 1);
  CHECK(sys.p.vel[0].z / v == Approx(e).epsilon(0.02));
  std::filesystem::remove(path);
}

TEST_CASE("a floor of 120 narrow strips: the sphere's one face contact is found past its 32nd wall candidate", "[analytic][collision][walls]") {
  // A fine mesh gives a sphere dozens of wall candidates (every element within R + skin). The
  // floor here is 120 coplanar strips 0.02 R wide, one group, laid along x; the sphere lands on
  // the middle one, about its 56th candidate (strips 4-116 lie within R + skin). Until session 15
  // the force loop looked at a particle's first 32 candidates only, so this sphere fell through
  // (no contact). Now it must bounce as off one plane: one contact at a time (the edges of the
  // strips beside the face under it lose to that face) and the restitution of the input e.
  const double e = 0.531, v = 0.3, R = 2.0e-4, w = 0.02 * R;
  Mat m;
  m.e_w = e;
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double tc = hertz_contact_time(mass, R, effective_modulus(m.E, m.nu, m.Ew, m.nuw), v);
  DemSystem sys = make_system(m, RollingModel::CDT, tc / 2000);
  const int n_strips = 120;
  for (int k = 0; k < n_strips; ++k)  // normal e1 x e2 = +z
    add_wall(sys, m, make_rectangle({(k - n_strips / 2) * w, -2 * R, 0.0}, {w, 0, 0}, {0, 4 * R, 0}, 1, 0));
  add_sphere(sys, m, R, {0.5 * w, 0.0, R * 1.001}, {0, 0, -v});  // over the middle of strip 60
  sys.step();
  CHECK(sys.wall_offset()[1] - sys.wall_offset()[0] > 64);  // the candidates: far past 32
  CHECK(most_contacts_through_one_bounce(sys) == 1);
  CHECK(sys.p.vel[0].z / v == Approx(e).epsilon(0.02));
}

namespace {
template <RollingModel RM>
void batch_matches_scalar(uint64_t seed, double cdt_twist_weight = 0.0, double epsd2_tangential_weight = 0.0) {
  // Random contacts of the bench's kind (particle-particle and particle-wall, R 0.14-0.31 mm,
  // overlaps up to 1% of R, speeds 0-1 m/s, spins 0-1e3 rad/s) with random history, a share of
  // them far past the Coulomb or rolling cap, some with no history and some with mu_s = 0.
  constexpr int W = 8;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), P(0, 1);
  int n_slide = 0, n_stick = 0;
  for (int trial = 0; trial < 400; ++trial) {
    ContactBatch<W> b;
    ContactGeometry g[W];
    ContactParams cp[W];
    Vec3 sh[W], ro[W];
    for (int l = 0; l < W; ++l) {
      const bool wall = P(rng) < 0.3;
      const double Ri = 1.4e-4 + 1.7e-4 * P(rng), Rj = wall ? 0.0 : 1.4e-4 + 1.7e-4 * P(rng);
      const double delta = 1e-2 * Ri * P(rng) + 1e-9;
      Vec3 n{U(rng), U(rng), U(rng)};
      n *= 1.0 / std::sqrt(norm2(n));
      const double dist = (wall ? Ri : Ri + Rj) - delta;
      const Vec3 d = n * dist;
      b.dx[l] = d.x; b.dy[l] = d.y; b.dz[l] = d.z;
      b.rsum[l] = wall ? Ri : Ri + Rj;
      g[l].n = d * (1.0 / std::sqrt(norm2(d)));
      g[l].delta = b.rsum[l] - std::sqrt(norm2(d));
      g[l].v_rel = {U(rng), U(rng), U(rng)};
      g[l].omega_i = Vec3{U(rng), U(rng), U(rng)} * 1e3;
      g[l].omega_j = wall ? Vec3{} : Vec3{U(rng), U(rng), U(rng)} * 1e3;
      g[l].R_i = Ri; g[l].R_j = Rj;
      const double Ee = 1.26e8 * (0.5 + P(rng)), Ge = 0.4 * Ee, Re = wall ? Ri : Ri * Rj / (Ri + Rj);
      const double me = 3270 * 4.0 / 3.0 * M_PI * Ri * Ri * Ri * (wall ? 1.0 : 0.5);
      cp[l].k = contact_constants(Ee, Ge, Re, me);
      cp[l].beta = restitution_beta(0.3 + 0.6 * P(rng));
      cp[l].mu_s = P(rng) < 0.1 ? 0.0 : 0.8 * P(rng);
      cp[l].mu_r = 0.4 * P(rng);
      cp[l].dt = 5e-7;
      cp[l].limit_force = false;
      cp[l].f_cohesion = P(rng) < 0.2 ? 1e-6 * P(rng) : 0.0;
      cp[l].cdt_twist_weight = cdt_twist_weight;
      cp[l].epsd2_tangential_weight = epsd2_tangential_weight;
      const double sscale = P(rng) < 0.2 ? 0.0 : std::pow(10.0, -9 + 4 * P(rng));  // none, small or far past the cap
      sh[l] = Vec3{U(rng), U(rng), U(rng)} * sscale;
      ro[l] = Vec3{U(rng), U(rng), U(rng)} * (P(rng) < 0.3 ? 0.0 : std::pow(10.0, -12 + 4 * P(rng)));
      b.vx[l] = g[l].v_rel.x; b.vy[l] = g[l].v_rel.y; b.vz[l] = g[l].v_rel.z;
      b.wix[l] = g[l].omega_i.x; b.wiy[l] = g[l].omega_i.y; b.wiz[l] = g[l].omega_i.z;
      b.wjx[l] = g[l].omega_j.x; b.wjy[l] = g[l].omega_j.y; b.wjz[l] = g[l].omega_j.z;
      b.Ri[l] = Ri; b.Rj[l] = Rj;
      b.E_eff[l] = cp[l].k.E_eff; b.G_eff[l] = cp[l].k.G_eff; b.R_eff[l] = cp[l].k.R_eff; b.An[l] = cp[l].k.An; b.At[l] = cp[l].k.At;
      b.beta[l] = cp[l].beta; b.mu_s[l] = cp[l].mu_s; b.mu_r[l] = cp[l].mu_r; b.f_coh[l] = cp[l].f_cohesion;
      b.sx[l] = sh[l].x; b.sy[l] = sh[l].y; b.sz[l] = sh[l].z;
      b.mx[l] = ro[l].x; b.my[l] = ro[l].y; b.mz[l] = ro[l].z;
    }
    contact_force_batch<RM, W>(b, 5e-7, false, cdt_twist_weight, epsd2_tangential_weight);
    for (int l = 0; l < W; ++l) {
      const ContactResult r = contact_force<RM>(g[l], cp[l], sh[l], ro[l]);
      const Vec3 Ft = r.force_i - g[l].n * dot(r.force_i, g[l].n);  // tangential part
      if (cp[l].mu_s > 0) ++(std::sqrt(norm2(Ft)) >= 0.999999 * cp[l].mu_s * std::fabs(r.Fn) ? n_slide : n_stick);
      auto same = [](const Vec3& a, const Vec3& bb) {
        const double s = std::max(std::sqrt(norm2(a)), 1e-300);
        return std::sqrt(norm2(a - bb)) <= 1e-12 * s + 1e-300;
      };
      CHECK(b.delta[l] == Approx(g[l].delta).epsilon(1e-12));
      CHECK(b.Fn[l] == Approx(r.Fn).epsilon(1e-12));
      CHECK(same(r.force_i, {b.Fx[l], b.Fy[l], b.Fz[l]}));
      CHECK(same(r.torque_i, {b.Tix[l], b.Tiy[l], b.Tiz[l]}));
      CHECK(same(r.torque_j, {b.Tjx[l], b.Tjy[l], b.Tjz[l]}));
      CHECK(same(sh[l], {b.sx[l], b.sy[l], b.sz[l]}));
      CHECK(same(ro[l], {b.mx[l], b.my[l], b.mz[l]}));
    }
  }
  CHECK(n_slide > 100);  // both branches of the Coulomb limit were exercised
  CHECK(n_stick > 100);
}
}  // namespace

TEST_CASE("the vectorised contact batch equals the scalar contact law on random contacts", "[analytic][collision]") {
  SECTION("CDT") { batch_matches_scalar<RollingModel::CDT>(11); }
  SECTION("CDT, LIGGGHTS normalisation") { batch_matches_scalar<RollingModel::CDT>(14, cdt_twist_weight(CdtNormalisation::Liggghts)); }
  SECTION("EPSD2") { batch_matches_scalar<RollingModel::EPSD2>(12); }
  SECTION("EPSD2, tangential stiffness") { batch_matches_scalar<RollingModel::EPSD2>(15, 0.0, epsd2_tangential_weight(Epsd2Stiffness::Tangential)); }
  SECTION("none") { batch_matches_scalar<RollingModel::None>(13); }
}

TEST_CASE("CDT torque: shear-plane and LIGGGHTS normalisations of Eq. 2.13, worked by hand", "[analytic][collision]") {
  // Contact normal n = +z, partner j still, particle i spinning w_i = (w_t, 0, w_n): a roll about x
  // plus a twist about the normal. Eq. 2.13 with the shear-plane normalisation gives
  // |tau| = mu_r kn delta R* = mu_r Fn_el R* whatever the twist; LIGGGHTS 3.8's rolling_model_cdt.h
  // normalises the whole w_i - w_j and then drops the torque's normal part, giving
  // mu_r Fn_el R* w_t / sqrt(w_t^2 + w_n^2): 3/5 of it for (w_t, w_n) = (3, 4) rad/s. Both point
  // along -x on i (opposing the roll) and +x on j. A pure roll (w_n = 0) gives the same torque.
  const double R = 2e-4, delta = 1e-6, mu_r = 0.3;
  ContactGeometry g;
  g.n = {0, 0, 1};
  g.delta = delta;
  g.v_rel = {};
  g.omega_j = {};
  g.R_i = R; g.R_j = R;
  ContactParams cp;
  cp.k = contact_constants(1e8, 4e7, 0.5 * R, 1e-7);
  cp.beta = restitution_beta(0.5);
  cp.mu_s = 0.5; cp.mu_r = mu_r; cp.dt = 1e-7; cp.limit_force = false;
  const double Fn_el = 4.0 / 3.0 * 1e8 * std::sqrt(0.5 * R * delta) * delta;  // Hertz kn delta
  auto torque = [&](Vec3 w, CdtNormalisation c) {
    g.omega_i = w;
    cp.cdt_twist_weight = cdt_twist_weight(c);
    Vec3 sh{}, ro{};
    const ContactResult r = contact_force<RollingModel::CDT>(g, cp, sh, ro);
    CHECK(r.Fn_elastic == Approx(Fn_el).epsilon(1e-12));
    // The spin also slides the contact point, so there is a tangential force Ft, whose torques
    // -R n x Ft (contact_force) are taken off to leave the rolling torques.
    const Vec3 Ft = r.force_i - g.n * dot(r.force_i, g.n);
    const Vec3 nxFt = cross(g.n, Ft);
    return std::pair{r.torque_i + nxFt * g.R_i, r.torque_j + nxFt * g.R_j};
  };
  const double full = mu_r * Fn_el * 0.5 * R;
  auto [ti_s, tj_s] = torque({3, 0, 4}, CdtNormalisation::ShearPlane);
  CHECK(ti_s.x == Approx(-full).epsilon(1e-12));
  CHECK(tj_s.x == Approx(full).epsilon(1e-12));
  CHECK(std::fabs(ti_s.y) + std::fabs(ti_s.z) <= 1e-15 * full);
  auto [ti_l, tj_l] = torque({3, 0, 4}, CdtNormalisation::Liggghts);
  CHECK(ti_l.x == Approx(-0.6 * full).epsilon(1e-12));
  CHECK(tj_l.x == Approx(0.6 * full).epsilon(1e-12));
  CHECK(std::fabs(ti_l.y) + std::fabs(ti_l.z) <= 1e-15 * full);
  auto [ti_r, tj_r] = torque({3, 0, 0}, CdtNormalisation::Liggghts);  // pure roll: the two agree
  CHECK(ti_r.x == Approx(-full).epsilon(1e-12));
  auto [ti_t, tj_t] = torque({0, 0, 4}, CdtNormalisation::Liggghts);  // pure twist: no rolling torque
  CHECK(norm2(ti_t) == 0.0);
}

TEST_CASE("EPSD2 spring: Ai's and LIGGGHTS epsd2's rolling stiffness (Eq. 2.15), worked by hand", "[analytic][collision]") {
  // One step of a contact below the cap, from no history: the torque is -k_r w_t dt on i, with
  // k_r = 2.25 kn mu_r^2 R*^2 (Ai) or kt R*^2 (Tangential), kn = 4/3 E* a, kt = 8 G* a, a = sqrt(R* delta).
  // Normal n = +z, w_i = (w, 0, 0) rad/s, partner still; small enough that neither form reaches the cap.
  const double R = 2e-4, delta = 1e-6, mu_r = 0.3, E = 1e8, G = 4e7, dt = 1e-7, w = 1e-3;
  ContactGeometry g;
  g.n = {0, 0, 1};
  g.delta = delta;
  g.v_rel = {};
  g.omega_i = {w, 0, 0};
  g.omega_j = {};
  g.R_i = R; g.R_j = R;
  ContactParams cp;
  const double Re = 0.5 * R, a = std::sqrt(Re * delta);
  cp.k = contact_constants(E, G, Re, 1e-7);
  cp.beta = restitution_beta(0.5);
  cp.mu_s = 0.5; cp.mu_r = mu_r; cp.dt = dt; cp.limit_force = false;
  auto spring = [&](Epsd2Stiffness s) {
    cp.epsd2_tangential_weight = epsd2_tangential_weight(s);
    Vec3 sh{}, ro{};
    contact_force<RollingModel::EPSD2>(g, cp, sh, ro);
    return ro;  // the spring torque's history: the rolling torque on i
  };
  const double kr_ai = 2.25 * (4.0 / 3.0 * E * a) * mu_r * mu_r * Re * Re, kr_t = 8.0 * G * a * Re * Re;
  CHECK(spring(Epsd2Stiffness::Ai).x == Approx(-kr_ai * w * dt).epsilon(1e-12));
  CHECK(spring(Epsd2Stiffness::Tangential).x == Approx(-kr_t * w * dt).epsilon(1e-12));
  CHECK(kr_t * w * dt < mu_r * Re * (4.0 / 3.0 * E * a * delta) * 0.5);  // below the cap, as assumed
  // The ratio contact_law.hpp states, from the code's two torques (not the two formulas above).
  CHECK(spring(Epsd2Stiffness::Tangential).x / spring(Epsd2Stiffness::Ai).x == Approx(8.0 * G / (3.0 * E * mu_r * mu_r)).epsilon(1e-12));
}

TEST_CASE("the batch's pair constants equal Eq. 3.2, 3.3 and 2.14 from the scalar functions", "[analytic][collision]") {
  // The contact loop derives E*, G*, R*, m* and the damping prefactors from the two particles'
  // compliances, radii and masses at every evaluation (pair_constants_batch); the scalar reference
  // is effective_modulus(), effective_shear_modulus(), effective_radius(), effective_mass() and
  // contact_constants() of contact_law.hpp, for random unlike partners (E 0.1-400 GPa, nu 0-0.45).
  constexpr int W = 8;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> P(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    ContactBatch<W> b;
    ContactConstants ref[W];
    double Fc_ref[W];
    for (int l = 0; l < W; ++l) {
      const double Ei = 1e8 * std::pow(4000.0, P(rng)), Ej = 1e8 * std::pow(4000.0, P(rng));
      const double nui = 0.45 * P(rng), nuj = 0.45 * P(rng);
      const double Ri = 1e-4 + 3e-4 * P(rng), Rj = 1e-4 + 3e-4 * P(rng);
      const double mi = 3270 * 4.0 / 3.0 * M_PI * Ri * Ri * Ri, mj = 2000 * 4.0 / 3.0 * M_PI * Rj * Rj * Rj;
      b.cn_sum[l] = normal_compliance(Ei, nui) + normal_compliance(Ej, nuj);
      b.ct_sum[l] = shear_compliance(Ei, nui) + shear_compliance(Ej, nuj);
      b.Ri[l] = Ri; b.Rj[l] = Rj; b.mi[l] = mi; b.mj[l] = mj;
      const double fc = P(rng) < 0.5 ? 0.0 : 9.81 * P(rng);  // N/kg
      b.coh_per_mass[l] = fc;
      ref[l] = contact_constants(effective_modulus(Ei, nui, Ej, nuj), effective_shear_modulus(Ei, nui, Ej, nuj),
                                 effective_radius(Ri, Rj), effective_mass(mi, mj));
      Fc_ref[l] = cohesion_force(fc / 9.81, 9.81, 2.0 * effective_mass(mi, mj));
    }
    pair_constants_batch<W>(b);
    for (int l = 0; l < W; ++l) {
      CHECK(b.E_eff[l] == Approx(ref[l].E_eff).epsilon(1e-13));
      CHECK(b.G_eff[l] == Approx(ref[l].G_eff).epsilon(1e-13));
      CHECK(b.R_eff[l] == Approx(ref[l].R_eff).epsilon(1e-13));
      CHECK(b.An[l] == Approx(ref[l].An).epsilon(1e-13));
      CHECK(b.At[l] == Approx(ref[l].At).epsilon(1e-13));
      CHECK(b.f_coh[l] == Approx(Fc_ref[l]).epsilon(1e-13).margin(1e-300));
    }
  }
}
