// Thermal: analytic checks first (two spheres in contact, convective and radiative cooling of a
// lone sphere, the gas-gap integral), then conservation (enthalpy), then CVODE against explicit,
// then the thesis's drop model. The resistance networks are written out literally, node by node.
#include "thermal/drop_model.hpp"
#include "thermal/heat_paths.hpp"
#include "thermal/network.hpp"
#include <catch2/catch.hpp>
#include <cmath>

using namespace gransol::thermal;

namespace {
HeatCapacity constant_cp(double c) { HeatCapacity h; h.c_const = c; return h; }
}  // namespace

TEST_CASE("two spheres in contact relax exponentially at (1/C1 + 1/C2) H", "[analytic][thermal]") {
  // Network: node 0 --[H_contact]-- node 1, no boundaries.
  const double R = 2e-4, rho = 3270, cp = 900, k = 2.0;
  const double m1 = rho * 4.0 / 3.0 * M_PI * R * R * R, m2 = 2 * m1;
  // Contact spot from Hertz at F = 1 mN, E* = 140 GPa, R* = R/2.
  const double a = hertz_contact_radius(1e-3, R / 2, 140e9);
  const double H = contact_conductance(k, k, a);
  CHECK(H == Approx(2.0 * a * k));  // Batchelor-O'Brien, equal conductivities
  Network net;
  net.n = 2;
  net.mass = {m1, m2};
  net.cap = {constant_cp(cp), constant_cp(cp)};
  net.edges = {{0, 1, H, kContactSolid}};
  net.finalize();
  std::vector<double> T = {1073.15, 296.15};
  const double C1 = m1 * cp, C2 = m2 * cp;
  const double lambda = H * (1 / C1 + 1 / C2);
  const double t = 1.0 / lambda;  // one time constant
  std::array<double, kNumPaths> e{};
  explicit_advance(net, T, t, 20000, e);
  const double expect = (1073.15 - 296.15) * std::exp(-lambda * t);
  CHECK(T[0] - T[1] == Approx(expect).epsilon(0.005));
  // Mixing temperature conserved
  CHECK((C1 * T[0] + C2 * T[1]) / (C1 + C2) == Approx((C1 * 1073.15 + C2 * 296.15) / (C1 + C2)).epsilon(1e-12));
  // CVODE gives the same
  std::vector<double> T2 = {1073.15, 296.15};
  std::array<double, kNumPaths> e2{};
  CvodeStats st;
  cvode_advance(net, T2, t, 1e-10, 1e-8, e2, &st);
  CHECK(T2[0] - T2[1] == Approx(expect).epsilon(0.005));
  CHECK(st.steps > 0);
}

TEST_CASE("a lone sphere cooling by convection follows the exact exponential", "[analytic][thermal]") {
  const double R = 2e-4, rho = 3270, cp = 1000, m = rho * 4.0 / 3.0 * M_PI * R * R * R;
  // Ranz-Marshall at rest: Nu = 2, h = 2 k / d.
  const double h = ranz_marshall_h(0.0, 2 * R, 0.05, 3e-5, 0.5, 0.7);
  CHECK(h == Approx(2 * 0.05 / (2 * R)));
  const double A = 4 * M_PI * R * R;
  Network net;
  net.n = 1;
  net.mass = {m};
  net.cap = {constant_cp(cp)};
  net.lin = {{0, h * A, 300.0, kConvection}};
  net.finalize();
  std::vector<double> T = {1000.0};
  std::array<double, kNumPaths> e{};
  const double tau = m * cp / (h * A), t = 2 * tau;
  explicit_advance(net, T, t, 20000, e);
  CHECK(T[0] - 300 == Approx(700 * std::exp(-2.0)).epsilon(0.005));
  // Energy books: the heat lost equals the enthalpy change
  CHECK(e[kConvection] == Approx(m * cp * (T[0] - 1000.0)).epsilon(1e-9));
}

TEST_CASE("a lone sphere cooling by radiation follows the closed-form T(t)", "[analytic][thermal]") {
  const double R = 2e-4, rho = 3270, cp = 1000, m = rho * 4.0 / 3.0 * M_PI * R * R * R, eps = 0.85;
  const double A = 4 * M_PI * R * R;
  for (double Ts : {0.0, 300.0}) {
    Network net;
    net.n = 1;
    net.mass = {m};
    net.cap = {constant_cp(cp)};
    net.rad = {{0, eps * A, Ts, kRadiationSurroundings}};
    net.finalize();
    const double T0 = 1073.15, T1 = 700.0;
    const double t = radiative_cooling_time(m * cp, eps, A, T0, T1, Ts);
    CHECK(t > 0);
    std::vector<double> T = {T0};
    std::array<double, kNumPaths> e{};
    explicit_advance(net, T, t, 50000, e);
    INFO("Ts = " << Ts << ", t = " << t);
    CHECK(T[0] - Ts == Approx(T1 - Ts).epsilon(0.005));
  }
}

TEST_CASE("gas-gap conductance: closed form equals the numerical integral", "[analytic][thermal]") {
  const double kg = 0.05, R = 2e-4, zeta = 0.4, lmin = 1e-7;
  for (double h : {0.999 * R, 1.0005 * R, 1.05 * R, 1.3 * R}) {
    // Midpoint rule over r of 2 pi kg r / max(h - sqrt(R^2 - r^2), lmin)
    const double Rf = R * (1 + zeta);
    const double r_out = std::min(R, std::sqrt(std::max(0.0, Rf * Rf - h * h)));
    const double r_in = h < R ? std::sqrt(R * R - h * h) : 0.0;
    double H = 0;
    const int n = 2000000;
    for (int i = 0; i < n; ++i) {
      const double r = r_in + (r_out - r_in) * (i + 0.5) / n;
      H += 2 * M_PI * kg * r / std::max(h - std::sqrt(R * R - r * r), lmin) * (r_out - r_in) / n;
    }
    INFO("h/R = " << h / R);
    CHECK(gas_gap_conductance_sphere_plane(kg, R, h, zeta, lmin) == Approx(H).epsilon(2e-3));
  }
  CHECK(gas_gap_conductance_sphere_plane(kg, R, 1.5 * R, zeta, lmin) == 0.0);  // beyond the fluid layer
  // Sphere-sphere is two sphere-plane halves in series
  CHECK(gas_gap_conductance_sphere_sphere(kg, R, 2.1 * R, zeta, lmin) ==
        Approx(0.5 * gas_gap_conductance_sphere_plane(kg, R, 1.05 * R, zeta, lmin)));
}

TEST_CASE("coaxial-disk view factor (Eq. 3.8-3.9) limits", "[analytic][thermal]") {
  // Equal disks very close: F -> 1; far apart: F -> r_j^2 / l^2 (small-disk limit).
  CHECK(view_factor_coaxial_disks(1.0, 1.0, 1e-4) == Approx(1.0).epsilon(1e-3));
  CHECK(view_factor_coaxial_disks(0.01, 0.01, 1.0) == Approx(1e-4).epsilon(1e-3));
}

namespace {
// A cubic lattice bed of n^3 particles: nearest neighbours linked by contact and gas-gap
// conductances, the bottom layer to a floor, the top layer to the surroundings.
Network lattice_bed(int n, bool boundaries, double T_floor) {
  Network net;
  net.n = size_t(n) * n * n;
  const double R = 2e-4, m = 3270 * 4.0 / 3.0 * M_PI * R * R * R;
  HeatCapacity hc;
  hc.a = 148.2;
  hc.b = 0.3093;
  net.mass.assign(net.n, m);
  net.cap.assign(net.n, hc);
  auto id = [n](int x, int y, int z) { return uint32_t((z * n + y) * n + x); };
  const double Hc = contact_conductance(2, 2, 1e-5), Hg = gas_gap_conductance_sphere_sphere(0.05, R, 2 * R * 0.9999, 0.4, 1e-7);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        if (x + 1 < n) { net.edges.push_back({id(x, y, z), id(x + 1, y, z), Hc, kContactSolid}); net.edges.push_back({id(x, y, z), id(x + 1, y, z), Hg, kGasGap}); }
        if (y + 1 < n) { net.edges.push_back({id(x, y, z), id(x, y + 1, z), Hc, kContactSolid}); net.edges.push_back({id(x, y, z), id(x, y + 1, z), Hg, kGasGap}); }
        if (z + 1 < n) { net.edges.push_back({id(x, y, z), id(x, y, z + 1), Hc, kContactSolid}); net.edges.push_back({id(x, y, z), id(x, y, z + 1), Hg, kGasGap}); }
        if (boundaries && z == 0) net.lin.push_back({id(x, y, z), Hc + 2 * Hg, T_floor, kWallSolid});
        if (boundaries && z == n - 1) {
          net.rad.push_back({id(x, y, z), 0.85 * M_PI * R * R, 296.15, kRadiationSurroundings});
          net.lin.push_back({id(x, y, z), 30.0 * 2 * M_PI * R * R, 296.15, kConvection});
        }
      }
  net.finalize();
  return net;
}
}  // namespace

TEST_CASE("adiabatic bed conserves total enthalpy to 1e-9", "[conservation][thermal]") {
  Network net = lattice_bed(8, false, 0);
  std::vector<double> T(net.n);
  for (size_t i = 0; i < net.n; ++i) T[i] = 300 + 700.0 * double((i * 7919) % 101) / 100;
  const double H0 = total_enthalpy(net, T);
  std::array<double, kNumPaths> e{};
  explicit_advance(net, T, 5.0, 2000, e);
  CHECK(std::fabs(total_enthalpy(net, T) - H0) / H0 < 1e-9);
}

TEST_CASE("with walls and surroundings, stored energy change equals the recorded boundary heat", "[conservation][thermal]") {
  Network net = lattice_bed(8, true, 1073.15);
  std::vector<double> T(net.n, 500.0);
  const double H0 = total_enthalpy(net, T);
  std::array<double, kNumPaths> e{};
  explicit_advance(net, T, 5.0, 2000, e);
  double boundary = 0, gross = 0;
  for (int p = 0; p < kNumPaths; ++p)
    if (!is_internal(p)) { boundary += e[p]; gross += std::fabs(e[p]); }
  CHECK(gross > 0);
  CHECK(std::fabs(total_enthalpy(net, T) - H0 - boundary) / gross < 1e-6);
  CHECK(e[kWallSolid] > 0);
  CHECK(e[kRadiationSurroundings] < 0);
}

TEST_CASE("frozen 1000-particle bed, hot floor, 60 s: CVODE agrees with fine explicit Euler within 0.01 K",
          "[thermal][integrator]") {
  Network net = lattice_bed(10, true, 1073.15);
  std::vector<double> Te(net.n, 296.15), Tc = Te;
  std::array<double, kNumPaths> ee{}, ec{};
  const double dts = explicit_stable_dt(net, Te);
  ExplicitStats xs;
  const int sub = int(std::ceil(60.0 / (0.02 * dts)));
  explicit_advance(net, Te, 60.0, sub, ee, &xs);
  CvodeStats cs;
  cvode_advance(net, Tc, 60.0, 1e-9, 1e-7, ec, &cs);
  double worst = 0;
  for (size_t i = 0; i < net.n; ++i) worst = std::max(worst, std::fabs(Te[i] - Tc[i]));
  std::printf("frozen bed 60 s: explicit %ld steps / %ld rhs (dt = %.3g s, stable limit %.3g s); "
              "CVODE %ld steps / %ld rhs / %ld jac; max |dT| = %.3g K; T(bottom) = %.1f K, T(top) = %.1f K\n",
              xs.steps, xs.rhs_evals, 60.0 / sub, dts, cs.steps, cs.rhs_evals, cs.jac_evals, worst, Tc[0], Tc[net.n - 1]);
  CHECK(Tc[0] > 400);  // the floor heated the bed
  CHECK(worst < 0.01);
  CHECK(cs.rhs_evals < xs.rhs_evals);
}

TEST_CASE("the thesis's drop model (Appendix A.3.2.1) and a time-integrated lumped model", "[thermal][thesis]") {
  DropInputs in;
  const DropResult r = thesis_drop_model(in);
  // The appendix's inputs are those of the 600 C particle-alumina test: Table 3.3 prints 349 C.
  CHECK(r.T_p_impact == Approx(349).margin(0.6));
  // Integrated from the release temperature, the particle loses a few kelvin in 10 ms of fall:
  const double T_lumped = lumped_drop_model(in);
  CHECK(T_lumped < in.T_p_drop);
  CHECK(T_lumped > in.T_p_drop - 15);
  std::printf("drop model: appendix formula T_p,impact = %.1f C (Table 3.3: 349 C); lumped integration from "
              "T_p,drop = %.1f C over %.0f ms: %.1f C (without emission: %.1f C)\n",
              r.T_p_impact, in.T_p_drop, in.dt * 1e3, T_lumped, lumped_drop_model(in, false));
}
