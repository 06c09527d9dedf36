// Analytic checks of the two body/contact effects `gransol diagnose` can add: still-air drag
// (Schiller-Naumann) and the constant-force cohesion model (Bond number).
#include "dem_fixture.hpp"
#include <catch2/catch.hpp>

using namespace gransol::test;

TEST_CASE("drag: a small sphere falls at its Stokes terminal velocity", "[analytic][drag]") {
  // d = 20 um in air at 300 K: Re ~ 0.05, so the terminal speed is the Stokes value
  // v = rho d^2 g / (18 mu) within the Schiller-Naumann correction 0.15 Re^0.687 (~2%).
  Mat m;
  const double R = 1e-5, mu = 1.846e-5, rho_g = 1.161;  // Incropera Table A.4, 300 K
  DemSystem sys = make_system(m, RollingModel::None, 1e-5);
  sys.settings.gravity = {0, 0, -9.81};
  sys.settings.drag_viscosity = mu;
  sys.settings.drag_gas_density = rho_g;
  add_sphere(sys, m, R, {0, 0, 0}, {0, 0, 0});
  for (int s = 0; s < 20000; ++s) sys.step();  // 0.2 s = 50 relaxation times (tau = v_t / g = 4 ms)
  const double v = -sys.p.vel[0].z;
  const double d = 2 * R;
  const double v_stokes = m.rho * d * d * 9.81 / (18 * mu);
  // Terminal speed of the full law, solved by fixed-point iteration of m g = 3 pi mu d v (1 + 0.15 Re^0.687).
  double vt = v_stokes;
  for (int k = 0; k < 50; ++k) vt = v_stokes / (1 + 0.15 * std::pow(rho_g * vt * d / mu, 0.687));
  CHECK(v == Approx(vt).epsilon(1e-4));
  CHECK(v < v_stokes);
  CHECK(v > 0.97 * v_stokes);
}

TEST_CASE("drag: a 0.4 mm particle at 1 m/s loses speed at the Schiller-Naumann rate", "[analytic][drag]") {
  Mat m;
  const double R = 2e-4, mu = 4.49e-5, rho_g = 0.3289;  // air at 1100 K (Incropera Table A.4)
  const double dt = 1e-6;
  DemSystem sys = make_system(m, RollingModel::None, dt);
  sys.settings.drag_viscosity = mu;
  sys.settings.drag_gas_density = rho_g;
  add_sphere(sys, m, R, {0, 0, 0}, {1, 0, 0});
  sys.step();
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double Re = rho_g * 1.0 * 2 * R / mu;
  const double a = 3 * M_PI * mu * 2 * R * (1 + 0.15 * std::pow(Re, 0.687)) / mass;
  CHECK((1.0 - sys.p.vel[0].x) / dt == Approx(a).epsilon(0.01));
}

namespace {
// One soft sphere (R = 0.2 mm, E / 1000) above a plane wall at z = 0, under 1 g, with cohesion.
const double kR = 2e-4;
Mat soft() {
  Mat m;
  m.E = 2.52e8;
  m.Ew = 3.6e8;
  return m;
}
DemSystem sphere_on_wall(const Mat& m, double bond, double z0, double vz0) {
  DemSystem sys = make_system(m, RollingModel::None, 0.05 * rayleigh_time(kR, m.rho, m.E, m.nu));
  sys.settings.gravity = {0, 0, -9.81};
  sys.settings.cohesion_bond_number = bond;
  add_wall(sys, m, make_plane({0, 0, 0}, {0, 0, 1}, 1, 0));
  add_sphere(sys, m, kR, {0, 0, z0}, {0, 0, vz0});
  return sys;
}
}  // namespace

TEST_CASE("cohesion: a sphere at rest on a wall sinks to the Hertz overlap of (1 + Bo) m g", "[analytic][cohesion]") {
  for (double bond : {0.0, 1.0, 4.0}) {
    const Mat m = soft();
    const double R = kR;
    DemSystem sys = sphere_on_wall(m, bond, R * 0.999, 0.0);
    for (int s = 0; s < 40000; ++s) sys.step();  // damped (e = 0.5) to rest
    const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
    const double Eeff = effective_modulus(m.E, m.nu, m.Ew, m.nuw);
    const double delta_eq = std::pow(3 * (1 + bond) * mass * 9.81 / (4 * Eeff * std::sqrt(R)), 2.0 / 3.0);
    CHECK(R - sys.p.pos[0].z == Approx(delta_eq).epsilon(1e-3));
  }
}

TEST_CASE("cohesion: a slow rebound is captured only when Bo is large enough", "[analytic][cohesion]") {
  // A sphere dropped at 5 mm/s onto a wall: without cohesion it rebounds (e = 0.5); with a Bond
  // number large enough that the well F_c delta exceeds the rebound energy it stays in contact.
  auto rebound = [](double bond) {
    const double R = kR;
    DemSystem sys = sphere_on_wall(soft(), bond, R * 1.0001, -0.005);
    double zmax_after = 0;
    bool touched = false;
    for (int s = 0; s < 100000; ++s) {
      sys.step();
      const double gap = sys.p.pos[0].z - R;
      if (gap < 0) touched = true;
      if (touched) zmax_after = std::max(zmax_after, gap);
    }
    return zmax_after;
  };
  CHECK(rebound(0.0) > 1e-7);  // e v = 2.5 mm/s rebound: h = v^2 / 2g = 3.2e-7 m
  CHECK(rebound(500.0) <= 0.0);
}

TEST_CASE("cohesion: the cohesive potential is booked in the elastic energy", "[analytic][cohesion]") {
  Mat m;
  m.E = 2.52e8;
  m.Ew = 3.6e8;
  const double R = 2e-4;
  DemSystem sys = make_system(m, RollingModel::None, 1e-7);
  sys.settings.gravity = {0, 0, -9.81};
  sys.settings.cohesion_bond_number = 1.0;
  add_wall(sys, m, make_plane({0, 0, 0}, {0, 0, 1}, 1, 0));
  add_sphere(sys, m, R, {0, 0, R * 0.999}, {0, 0, 0});
  sys.step();
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double delta = R - sys.p.pos[0].z;
  const double Eeff = effective_modulus(m.E, m.nu, m.Ew, m.nuw);
  CHECK(sys.elastic_energy() == Approx(hertz_energy(Eeff, R, delta) - 9.81 * mass * delta).epsilon(1e-9));
}
