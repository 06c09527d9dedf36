// Analytic checks of the contact law: head-on collisions (restitution, Hertz contact time).
#include "dem_fixture.hpp"
#include <catch2/catch.hpp>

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
  size_t max_contacts = 0;
  bool was = false;
  for (long s = 0; s < 200000; ++s) {
    sys.step();
    const size_t c = sys.contact_count();
    max_contacts = std::max(max_contacts, c);
    if (c > 0) was = true;
    else if (was) break;
  }
  CHECK(max_contacts == 1);
  CHECK(sys.p.vel[0].z / v == Approx(e).epsilon(0.02));
  std::filesystem::remove(path);
}
