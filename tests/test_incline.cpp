// Analytic checks of friction: a sphere on an incline with CDT rolling friction.
#include "dem_fixture.hpp"
#include <catch2/catch.hpp>

using namespace gransol::test;

namespace {
struct InclineRun {
  double accel;        // m/s^2 along the slope, from the last half of the run
  double travel;       // m
  double slip_speed;   // |v - omega R| at the end, m/s
  double speed;        // m/s at the end
};

// Gravity tilted by theta about y; plane z = 0. E scaled down 100x keeps the run short (the
// friction laws do not depend on E).
InclineRun roll(double theta, double mu_s, double mu_r, RollingModel rm, double T = 0.1) {
  Mat m;
  m.E = 2.52e9;
  m.Ew = 3.6e9;
  m.mu_s_w = mu_s;
  m.mu_r_w = mu_r;
  m.e_w = 0.5;
  const double R = 2.5e-4;
  const double dt = 0.1 * rayleigh_time(R, m.rho, m.E, m.nu);
  DemSystem sys = make_system(m, rm, dt);
  sys.settings.gravity = {9.81 * std::sin(theta), 0, -9.81 * std::cos(theta)};
  add_wall(sys, m, make_plane({0, 0, 0}, {0, 0, 1}, 1, 0));
  // Start resting at the static overlap so no bounce precedes the measurement.
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double Eeff = effective_modulus(m.E, m.nu, m.Ew, m.nuw);
  const double Fn = mass * 9.81 * std::cos(theta);
  const double delta = std::pow(3 * Fn / (4 * Eeff * std::sqrt(R)), 2.0 / 3.0);
  add_sphere(sys, m, R, {0, 0, R - delta}, {0, 0, 0});
  const long n = long(T / dt);
  double v_half = 0, t_half = 0;
  for (long s = 0; s < n; ++s) {
    sys.step();
    if (s == n / 2) { v_half = sys.p.vel[0].x; t_half = sys.time; }
  }
  InclineRun r;
  r.accel = (sys.p.vel[0].x - v_half) / (sys.time - t_half);
  r.travel = sys.p.pos[0].x;
  r.speed = sys.p.vel[0].x;
  r.slip_speed = std::fabs(sys.p.vel[0].x - sys.p.omega[0].y * R);
  return r;
}
}  // namespace

TEST_CASE("CDT: a sphere rolls without slip at a = 5/7 g (sin - mu_r cos)", "[analytic][incline]") {
  const double mu_s = 0.5, mu_r = 0.1;
  for (double deg : {10.0, 20.0}) {
    const double th = deg * M_PI / 180;
    INFO("theta = " << deg << " deg");
    const InclineRun r = roll(th, mu_s, mu_r, RollingModel::CDT);
    CHECK(r.accel == Approx(5.0 / 7.0 * 9.81 * (std::sin(th) - mu_r * std::cos(th))).epsilon(0.01));
    CHECK(r.slip_speed < 1e-3 * r.speed);
  }
}

TEST_CASE("no rolling friction: rolls at a = 5/7 g sin", "[analytic][incline]") {
  const double th = 15 * M_PI / 180;
  const InclineRun r = roll(th, 0.5, 0.3, RollingModel::None);
  CHECK(r.accel == Approx(5.0 / 7.0 * 9.81 * std::sin(th)).epsilon(0.01));
}

TEST_CASE("CDT: a sphere stays put when tan(theta) < mu_r", "[analytic][incline]") {
  const double mu_r = 0.3, th = std::atan(0.8 * mu_r);
  const InclineRun r = roll(th, 0.5, mu_r, RollingModel::CDT);
  // Free rolling would cover 5/14 g (sin th) T^2 ~ 4 mm here; the CDT sphere moves < 1% of a radius.
  CHECK(std::fabs(r.travel) < 2.5e-6);
  // ...and with a rolling-friction coefficient just below tan(theta) it rolls away.
  const InclineRun r2 = roll(th, 0.5, 0.9 * std::tan(th), RollingModel::CDT);
  CHECK(r2.travel > 1e-4);
}

TEST_CASE("slip threshold tan(theta) = 3.5 mu_s - 2.5 mu_r", "[analytic][incline]") {
  const double mu_s = 0.3, mu_r = 0.1;
  const double thr = 3.5 * mu_s - 2.5 * mu_r;  // 0.8
  const InclineRun below = roll(std::atan(0.9 * thr), mu_s, mu_r, RollingModel::CDT);
  CHECK(below.slip_speed < 1e-3 * below.speed);
  const double th = std::atan(1.1 * thr);
  const InclineRun above = roll(th, mu_s, mu_r, RollingModel::CDT);
  CHECK(above.slip_speed > 0.05 * above.speed);
  // Sliding: the centre accelerates at g (sin - mu_s cos).
  CHECK(above.accel == Approx(9.81 * (std::sin(th) - mu_s * std::cos(th))).epsilon(0.01));
  // Without rolling friction the threshold is 3.5 mu_s.
  const InclineRun nr_below = roll(std::atan(0.9 * 3.5 * mu_s), mu_s, 0, RollingModel::None);
  CHECK(nr_below.slip_speed < 1e-3 * nr_below.speed);
  const InclineRun nr_above = roll(std::atan(1.1 * 3.5 * mu_s), mu_s, 0, RollingModel::None);
  CHECK(nr_above.slip_speed > 0.05 * nr_above.speed);
}

TEST_CASE("EPSD2: rolling resistance torque is capped at mu_r R Fn", "[analytic][incline]") {
  // Once the spring saturates, EPSD2 acts like CDT on a steadily rolling sphere.
  const double mu_s = 0.5, mu_r = 0.1, th = 20 * M_PI / 180;
  const InclineRun r = roll(th, mu_s, mu_r, RollingModel::EPSD2);
  CHECK(r.accel == Approx(5.0 / 7.0 * 9.81 * (std::sin(th) - mu_r * std::cos(th))).epsilon(0.01));
  const InclineRun still = roll(std::atan(0.8 * mu_r), mu_s, mu_r, RollingModel::EPSD2);
  CHECK(std::fabs(still.travel) < 2.5e-6);
}
