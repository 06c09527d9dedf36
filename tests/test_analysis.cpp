// The diagnosis's parts, each against a planted answer: the observation reader (good and bad
// files), observables of a hand-built run, the gap statistics, and the effect library.
#include "analysis/gap.hpp"
#include "analysis/mass_flow.hpp"
#include "analysis/observables.hpp"
#include "analysis/observations.hpp"
#include "app/case.hpp"
#include "app/effects.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

using namespace gransol;
using namespace gransol::analysis;

namespace {
ObservationLimits box() {
  ObservationLimits L;
  for (int d = 0; d < 3; ++d) { L.lo[d] = 0; L.hi[d] = 0.03; }
  L.t_end = 0.2;
  return L;
}
std::string error_of(const std::string& text) {
  try { parse_observations_csv(text, "obs.csv", box()); } catch (const ObservationError& e) { return e.what(); }
  return "";
}
const char* kHead = "observable,t,x,y,z,value,sigma\n";
}  // namespace

TEST_CASE("observations: a valid file reads with empty coordinates as NaN", "[analysis][observations]") {
  const auto o = parse_observations_csv(std::string(kHead) + "# comment\nsurface_velocity,0.1,0.01,,,0.31,0.011\nmass_out,0.2,,,,1e-4,2e-6\n",
                                        "obs.csv", box());
  REQUIRE(o.size() == 2);
  CHECK(o[0].observable == "surface_velocity");
  CHECK(o[0].x == 0.01);
  CHECK(std::isnan(o[0].y));
  CHECK(o[0].line == 3);
  CHECK(o[1].value == 1e-4);
}

TEST_CASE("observations: bad input names the file and line", "[analysis][observations][badinput]") {
  CHECK_THAT(error_of(std::string(kHead) + "surface_speed,0.1,0.01,,,0.3,0.01\n"),
             Catch::Contains("obs.csv:2") && Catch::Contains("unknown observable 'surface_speed'"));
  CHECK_THAT(error_of(std::string(kHead) + "surface_velocity,0.1,0.05,,,0.3,0.01\n"),
             Catch::Contains("obs.csv:2") && Catch::Contains("outside the case's domain"));
  CHECK_THAT(error_of(std::string(kHead) + "surface_velocity,0.1,0.01,,,0.3,0\n"), Catch::Contains("obs.csv:2") && Catch::Contains("sigma must be > 0"));
  CHECK_THAT(error_of(std::string(kHead) + "surface_velocity,0.1,0.01,,,0.3,\n"), Catch::Contains("obs.csv:2") && Catch::Contains("'sigma' is empty"));
  CHECK_THAT(error_of(std::string(kHead) + "surface_velocity,0.5,0.01,,,0.3,0.01\n"), Catch::Contains("beyond the run's end"));
  CHECK_THAT(error_of(std::string(kHead) + "\nbed_thickness,0.1,,,,0.002,1e-4\n"), Catch::Contains("obs.csv:3") && Catch::Contains("needs x"));
  CHECK_THAT(error_of(std::string(kHead) + "mass_out,0.1,,,,abc,1e-4\n"), Catch::Contains("'value' = 'abc' is not a number"));
  CHECK_THAT(error_of(std::string(kHead) + "mass_out,0.1,,,1e-4\n"), Catch::Contains("expected 7 columns"));
  CHECK_THAT(error_of("observable,time,x,y,z,value,sigma\n"), Catch::Contains("obs.csv:1") && Catch::Contains("expected 't'"));
  CHECK_THAT(error_of(kHead), Catch::Contains("no observations"));
}

TEST_CASE("observables: mass out, outlet temperature and section values of a hand-built run", "[analysis][observables]") {
  RunData r;
  r.out = {{0.05, 1e-6, 1000}, {0.10, 2e-6, 1010}, {0.15, 3e-6, 1040}};
  Snapshot s;
  s.t = 0.1;
  // Two stacked particles in one sub-cell of the section at x = 10 mm, and one outside it.
  const double R = 2e-4, m = 1e-7;
  s.pos = {{0.0101, 0.0015, R}, {0.0101, 0.0015, 3 * R}, {0.02, 0.0015, R}};
  s.vel = {{0.1, 0, 0}, {0.3, 0, 0}, {1, 0, 0}};
  s.radius = {R, R, R};
  s.mass = {m, m, m};
  s.T = {900, 1000, 500};
  s.q_wall = {-0.5, 0, 0};
  r.snaps = {s};
  ObservableSettings st;
  auto val = [&](const char* ob, double t, double x = NAN, double z = NAN) {
    Observation o;
    o.observable = ob; o.t = t; o.x = x; o.z = z; o.sigma = 1;
    return model_value(r, o, st);
  };
  CHECK(val("mass_out", 0.12) == Approx(3e-6));
  CHECK(val("outlet_temperature", 0.15) == Approx(1040));  // leaving in (0.13, 0.15]
  st.outlet_window_s = 0.06;
  CHECK(val("outlet_temperature", 0.15) == Approx((2e-6 * 1010 + 3e-6 * 1040) / 5e-6));  // (0.09, 0.15]
  st.outlet_window_s = 0.02;
  CHECK(val("surface_velocity", 0.1, 0.01) == Approx(0.3));      // only the top particle is within 2r of the top
  CHECK(val("bed_velocity", 0.1, 0.01) == Approx(0.2));
  CHECK(val("bed_thickness", 0.1, 0.01) == Approx(4 * R));
  CHECK(val("temperature", 0.1, 0.01, R) == Approx(900));         // the bottom layer
  CHECK(val("temperature", 0.1, 0.01) == Approx(950));
  CHECK(val("wall_heat_flux", 0.1, 0.01) == Approx(-0.5 / 1e-6));  // one 1 mm x 1 mm sub-cell
  const double phi = 2 * (4.0 / 3.0 * M_PI * R * R * R) / (1e-6 * 4 * R);
  CHECK(val("volume_fraction", 0.1, 0.01) == Approx(phi));
  CHECK(std::isnan(val("surface_velocity", 0.1, 0.027)));          // no particle there
}

TEST_CASE("observables: surface diameter and speed spread count the free-surface particles only", "[analysis][observables]") {
  // Sub-cell (10, 1) mm: a 150 um-radius sphere under a 250 um one (its top lies 2 x 250 um under
  // the cell's top: not surface); sub-cell (10, 2) mm: one 200 um sphere. Surface mean diameter:
  // (500 + 400) / 2 um; with the buried sphere counted it would be 400 um.
  RunData r;
  Snapshot s;
  s.t = 0.1;
  const double Rb = 1.5e-4, Rt = 2.5e-4, Rc = 2e-4;
  s.pos = {{0.0101, 0.0015, Rb}, {0.0101, 0.0015, 2 * Rb + Rt}, {0.0101, 0.0025, Rc}};
  s.vel.assign(3, {0.1, 0, 0});
  s.radius = {Rb, Rt, Rc};
  s.mass = {1e-7, 1e-7, 1e-7};
  s.T = {900, 1000, 500};
  s.q_wall = {0, 0, 0};
  r.snaps = {s};
  Observation o;
  o.observable = "surface_diameter"; o.t = 0.1; o.x = 0.01; o.sigma = 5e-6;
  CHECK(model_value(r, o, ObservableSettings{}) == Approx(4.5e-4));
  o.observable = "surface_diameter_sd";
  CHECK(model_value(r, o, ObservableSettings{}) == Approx(0.5e-4));  // 500 and 400 um: sd 50 um (with the buried 300 um: 82 um)
  // Speeds: the buried sphere moves at 1 m/s and would widen the spread; the two surface ones
  // move at 0.1 and 0.3 m/s: sd 0.1 m/s.
  r.snaps[0].vel = {{1.0, 0, 0}, {0.1, 0, 0}, {0, 0.3, 0}};
  o.observable = "surface_velocity_sd";
  CHECK(model_value(r, o, ObservableSettings{}) == Approx(0.1));
  o.observable = "surface_velocity";
  CHECK(model_value(r, o, ObservableSettings{}) == Approx(0.2));
  o.observable = "surface_diameter";
  o.x = 0.027;
  CHECK(std::isnan(model_value(r, o, ObservableSettings{})));  // no particle in that section
  CHECK(find_observable("surface_diameter")->needs_x);
}

TEST_CASE("observables: the free-surface velocity profile of Figure 2.12 over a hand-built bed", "[analysis][observables]") {
  // A two-layer bed along x in [0, 30) mm: top-layer speed 1 + 10 x (m/s, x in m), bottom layer
  // at rest (not surface: it lies 2r under the top). Snapshots at 0.99, 1.00 and 1.01 s move at
  // 0.9, 1.0 and 1.1 times that; one at 1.05 s at 5 times. Averaged over +-0.011 s (t - dt, t,
  // t + dt, Appendix A.4) a 5 mm section's mean is the top speed at its particles' mean x.
  const double R = 2e-4, m = 1e-7;
  RunData r;
  std::vector<double> xs;
  for (double x = 0.00025; x < 0.030; x += 0.0005) xs.push_back(x);
  for (double t : {0.99, 1.00, 1.01, 1.05}) {
    const double f = t == 1.05 ? 5.0 : 1.0 + (t - 1.0) * 10.0;
    Snapshot s;
    s.t = t;
    for (double x : xs) {
      for (int layer = 0; layer < 2; ++layer) {
        s.pos.push_back({x, 0.0005, R * (1 + 2 * layer)});
        s.vel.push_back({layer ? f * (1 + 10 * x) : 0.0, 0, 0});
        s.radius.push_back(R); s.mass.push_back(m); s.T.push_back(300); s.q_wall.push_back(0);
      }
    }
    r.snaps.push_back(s);
  }
  ObservableSettings st;
  st.window_s = 0.011;
  const SurfaceProfile p = surface_velocity_profile(r, 1.0, 0.005, 0.030, st);
  REQUIRE(p.snapshot_t.size() == 3);  // 1.05 s is outside the window
  REQUIRE(p.x.size() == 5);
  for (size_t k = 0; k < p.x.size(); ++k) {
    double xm = 0; int n = 0;
    for (double x : xs) if (x >= p.x[k] - 0.0025 && x < p.x[k] + 0.0025) { xm += x; ++n; }
    xm /= n;
    INFO("section at " << p.x[k]);
    CHECK(p.x[k] == Approx(0.0075 + 0.005 * k));
    CHECK(p.v[k] == Approx(1 + 10 * xm).epsilon(1e-9));  // (0.9 + 1.0 + 1.1) / 3 = 1
  }
  st.window_s = 0;  // the nearest snapshot alone
  CHECK(surface_velocity_profile(r, 1.04, 0.005, 0.010, st).v[0] == Approx(5 * (1 + 10 * 0.0075)));
  // The same bed in the Chapter 3 frame (y the plane normal): with up_axis = 1 the same profile,
  // with the default z-normal frame the bed is one particle high in z and every particle counts.
  RunData ry = r;
  for (auto& sn : ry.snaps)
    for (auto& p : sn.pos) std::swap(p.y, p.z);
  st.window_s = 0.011;
  st.up_axis = 1;
  const SurfaceProfile py = surface_velocity_profile(ry, 1.0, 0.005, 0.030, st);
  for (size_t k = 0; k < p.x.size(); ++k) CHECK(py.v[k] == Approx(p.v[k]).epsilon(1e-12));
  st.up_axis = 2;
  CHECK(surface_velocity_profile(ry, 1.0, 0.005, 0.010, st).v[0] == Approx(0.5 * p.v[0]).epsilon(1e-9));
}

namespace {
// A planted gap: 60 points, signature A scales linearly with strength, B and C unrelated.
struct Planted {
  std::vector<GapPoint> pts;
  std::vector<Candidate> cands;
};
Planted plant(double true_strength, bool use_effect, uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> n(0, 1);
  Planted P;
  Candidate A{"A", {0.5, 1.0}, {}}, B{"B", {1.0}, {}}, C{"C", {0.5, 1.0}, {}};
  std::vector<double> a1, b1, c1;
  for (int i = 0; i < 60; ++i) {
    a1.push_back(i < 30 ? 4.0 : 0.0);
    b1.push_back(i % 2 ? 3.0 : -3.0);
    c1.push_back(i >= 30 ? 3.0 : 0.0);
  }
  auto half = [](std::vector<double> v) { for (double& x : v) x *= 0.5; return v; };
  A.sig = {half(a1), a1};
  B.sig = {b1};
  C.sig = {half(c1), c1};
  for (int i = 0; i < 60; ++i) {
    GapPoint p;
    p.base = 10;
    p.sigma = 1;
    p.spread = 0;
    p.obs = p.base + (use_effect ? true_strength * a1[i] : 0.0) + n(g);
    p.observable = i < 30 ? "surface_velocity" : "temperature";
    p.region = i % 3 ? "x 0-15 mm" : "x 15-30 mm";
    p.window = "steady";
    P.pts.push_back(p);
  }
  P.cands = {A, B, C};
  return P;
}
}  // namespace

TEST_CASE("gap: signature interpolation is linear in strength through zero", "[analysis][gap]") {
  Candidate c{"A", {0.5, 1.0}, {{1.0}, {3.0}}};
  CHECK(signature_at(c, 0.25)[0] == Approx(0.5));
  CHECK(signature_at(c, 0.75)[0] == Approx(2.0));
  CHECK(signature_at(c, 2.0)[0] == Approx(3.0));  // clamped at the last level
}

TEST_CASE("gap: a planted effect is ranked first, its strength and shrinkage recovered", "[analysis][gap]") {
  const Planted P = plant(0.7, true, 3);
  const auto u = combined_uncertainty(P.pts, 3);
  const Fit a = fit_candidate(P.cands[0], P.pts, u), b = fit_candidate(P.cands[1], P.pts, u), c = fit_candidate(P.cands[2], P.pts, u);
  // Least squares with unit noise: sd(strength) = 1 / |signature at strength 1| = 1 / sqrt(30 * 16).
  const double sd = 1.0 / std::sqrt(30.0 * 16.0);
  CHECK(a.strength == Approx(0.7).margin(3 * sd));
  CHECK(a.removed > b.removed);
  CHECK(a.removed > c.removed);
  // Expected cosine: |signal| / sqrt(|signal|^2 + |noise|^2) = sqrt(235 / (235 + 60)) = 0.89.
  CHECK(a.cosine > 0.8);
  Thresholds t;
  CHECK(gap_significant(a.chi2_before, P.pts.size(), t));
  CHECK_FALSE(gap_significant(a.chi2_after, P.pts.size(), t));
  // Where: the planted signature lives in the surface-velocity half.
  std::vector<double> base(P.pts.size(), 10.0);
  const auto sh = gap_shares(base, P.pts, u, 0);
  CHECK(sh[0].label == "surface_velocity");
  CHECK(sh[0].fraction > 0.8);  // expected (235 + 30) / (235 + 60) = 0.90
}

TEST_CASE("gap: pure noise is not a significant gap", "[analysis][gap]") {
  int sig = 0;
  for (uint64_t s = 1; s <= 20; ++s) {
    const Planted P = plant(0, false, s);
    const auto u = combined_uncertainty(P.pts, 3);
    std::vector<double> base(P.pts.size(), 10.0);
    sig += gap_significant(chi2(base, P.pts, u), P.pts.size(), Thresholds{});
  }
  CHECK(sig == 0);
}

TEST_CASE("gap: the targeted test flags a planted effect and not a noise-only candidate", "[analysis][gap]") {
  // A candidate whose "signature" is pure noise (as a chaotic flow effect with no real influence
  // gives) may lower chi2 by chance; its z = removed / (2 |sig/u|) stays small. The planted
  // effect's z is large.
  std::mt19937_64 g(17);
  std::normal_distribution<double> n(0, 1);
  int false_alarms = 0;
  for (uint64_t s = 1; s <= 20; ++s) {
    const Planted P = plant(0, false, s);
    Candidate noise{"noise", {1.0}, {std::vector<double>(P.pts.size())}};
    for (double& x : noise.sig[0]) x = 0.5 * n(g);
    const auto u = combined_uncertainty(P.pts, 3);
    false_alarms += effect_significant(fit_candidate(noise, P.pts, u), Thresholds{});
  }
  CHECK(false_alarms == 0);
  const Planted Q = plant(0.7, true, 3);
  const auto u = combined_uncertainty(Q.pts, 3);
  const Fit a = fit_candidate(Q.cands[0], Q.pts, u);
  CHECK(a.z > 3);
  CHECK(effect_significant(a, Thresholds{}));
}

TEST_CASE("gap: two planted effects are found as a pair", "[analysis][gap]") {
  Planted P = plant(0.6, true, 5);
  for (size_t i = 0; i < P.pts.size(); ++i) P.pts[i].obs += 0.8 * P.cands[2].sig[1][i];
  const auto u = combined_uncertainty(P.pts, 3);
  const Fit pr = fit_pair(P.cands[0], P.cands[2], P.pts, u);
  // The two signatures do not overlap: sd = 1 / sqrt(30 * 16) and 1 / sqrt(30 * 9); 3 sd margins.
  CHECK(pr.strength == Approx(0.6).margin(3 / std::sqrt(30.0 * 16.0)));
  CHECK(pr.strength_b == Approx(0.8).margin(3 / std::sqrt(30.0 * 9.0)));
  CHECK_FALSE(gap_significant(pr.chi2_after, P.pts.size(), Thresholds{}));
}

TEST_CASE("effects: overlays on the diagnosis baseline, and what does not apply", "[analysis][effects]") {
  std::ifstream f(std::string(GRANSOL_SOURCE_DIR) + "/cases/diagnosis/baseline.toml");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const std::string name = std::string(GRANSOL_SOURCE_DIR) + "/cases/diagnosis/baseline.toml";
  app::EffectSettings st;
  for (const auto& e : app::builtin_effects()) {
    const auto o = app::make_overlay(e, text, name, e.levels.back(), st);
    INFO(e.name << ": " << o.not_applicable);
    CHECK(o.not_applicable.empty());  // every effect of the library applies to the baseline
  }
  // The polydispersity overlay removes the single diameter and names the mix.
  auto lib = app::builtin_effects();
  auto poly = *std::find_if(lib.begin(), lib.end(), [](auto& e) { return e.name == "polydispersity"; });
  const auto o = app::make_overlay(poly, text, name, 1.0, st);
  const auto c = app::load_case_text(app::apply_overlay(text, name, o.sets, o.unsets), "poly");
  CHECK(c.inserts[0].dist.diameters.size() == 4);
  // Without [thermal], the thermal effects are reported as not applicable, with the reason.
  const std::string cold = app::apply_overlay(text, name, {"thermal.enabled=false"}, {});
  auto gas = *std::find_if(lib.begin(), lib.end(), [](auto& e) { return e.name == "gas_gap_conduction"; });
  CHECK_THAT(app::make_overlay(gas, cold, name, 1.0, st).not_applicable, Catch::Contains("no heat transfer"));
  // Already in the case: not applicable either.
  const std::string with_coh = app::apply_overlay(text, name, {"contact.cohesion_bond_number=0.5"}, {});
  auto coh = *std::find_if(lib.begin(), lib.end(), [](auto& e) { return e.name == "cohesion"; });
  CHECK_THAT(app::make_overlay(coh, with_coh, name, 1.0, st).not_applicable, Catch::Contains("already"));
}

TEST_CASE("effects: the shipped CDT-form overlay turns a shear-plane baseline into LIGGGHTS's form", "[analysis][effects]") {
  // cases/diagnosis/examples/effect_cdt_torque_form.toml (docs/diagnosis.md): a switch whose one
  // set changes contact.cdt_normalisation; on the diagnosis baseline set to the shear-plane form,
  // the overlaid case loads with LIGGGHTS's form and nothing else of [contact] changes.
  const std::string src = GRANSOL_SOURCE_DIR;
  const auto e = app::read_effect_file(src + "/cases/diagnosis/examples/effect_cdt_torque_form.toml");
  CHECK(e.name == "cdt_torque_form_liggghts");
  CHECK_FALSE(e.has_strength());
  std::ifstream f(src + "/cases/diagnosis/baseline.toml");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string name = src + "/cases/diagnosis/baseline.toml";
  const std::string base = app::apply_overlay(ss.str(), name, {"contact.cdt_normalisation=\"shear_plane\""}, {});
  const auto c0 = app::load_case_text(base, name);
  CHECK(c0.dem.cdt_normalisation == dem::CdtNormalisation::ShearPlane);
  const auto o = app::make_overlay(e, base, name, 1.0, app::EffectSettings{});
  CHECK(o.not_applicable.empty());
  const auto c1 = app::load_case_text(app::apply_overlay(base, name, o.sets, o.unsets), name);
  CHECK(c1.dem.cdt_normalisation == dem::CdtNormalisation::Liggghts);
  CHECK(c1.dem.rolling == c0.dem.rolling);
  CHECK(c1.dem.skin == c0.dem.skin);
}

TEST_CASE("effects: a user overlay file is read and checked", "[analysis][effects][badinput]") {
  const std::string p = (std::filesystem::temp_directory_path() / "gransol_test_user_effect.toml").string();
  { std::ofstream f(p); f << "[effect]\nname = \"stiffer\"\nset = [\"materials.E_scale={s}\"]\nstrength_levels = [1e-4, 2e-4]\n"; }
  const auto e = app::read_effect_file(p);
  CHECK(e.name == "stiffer");
  CHECK(e.has_strength());
  { std::ofstream f(p); f << "[effect]\nname = \"x\"\nset = [\"materials.E_scale\"]\n"; }
  CHECK_THROWS_WITH(app::read_effect_file(p), Catch::Contains("is not key=value"));
  { std::ofstream f(p); f << "[effect]\nname = \"x\"\nsett = [\"a.b=1\"]\n"; }
  CHECK_THROWS_WITH(app::read_effect_file(p), Catch::Contains("sett"));
  // Not UTF-8 (TOML requires it; toml11 3.7 overreads on some such bytes): refused with line and column.
  { std::ofstream f(p); f << "[effect]\nname = \"\xff\"\n"; }
  CHECK_THROWS_WITH(app::read_effect_file(p), Catch::Contains(p + ":2:9: not valid UTF-8"));
  std::filesystem::remove(p);
}

TEST_CASE("gap: design power predicts detection and confusion rates (Monte Carlo)", "[analysis][gap][power]") {
  // Two switch candidates on 64 points with u = 1: A = 2 on the first 16 points (|s| = 8,
  // z_expected 4, p_detect = Phi(4 - 3) = 0.841), B = A but 2 larger at point 0 (|d| = 2,
  // p_confused = Phi(-1) = 0.159). Truth = A + unit noise; 4000 trials; the counted rates must
  // match within 4 binomial sd (0.023 at p = 0.84).
  const size_t N = 64;
  std::vector<GapPoint> pts(N);
  for (auto& p : pts) { p.sigma = 1.0; p.base = 0.0; p.spread = 0.0; p.observable = "x"; }
  Candidate A{"A", {1.0}, {std::vector<double>(N, 0.0)}};
  for (size_t i = 0; i < 16; ++i) A.sig[0][i] = 2.0;
  Candidate B = A;
  B.name = "B";
  B.sig[0][0] += 2.0;
  const auto u = combined_uncertainty(pts, 3);
  REQUIRE(u[0] == Approx(1.0));
  const Thresholds t;
  const auto P = design_power({A, B}, {}, u, t);
  REQUIRE(P.size() == 2);
  CHECK(P[0].sig_norm == Approx(8.0));
  CHECK(P[0].p_detect == Approx(normal_cdf(1.0)).epsilon(1e-12));
  CHECK(P[0].confusions[0].name == "B");
  CHECK(P[0].confusions[0].distance == Approx(2.0));
  CHECK(P[0].confusions[0].p_confused == Approx(normal_cdf(-1.0)).epsilon(1e-12));
  std::mt19937_64 g(2026);
  std::normal_distribution<double> n01(0, 1);
  const int trials = 4000;
  int detected = 0, confused = 0;
  for (int k = 0; k < trials; ++k) {
    for (size_t i = 0; i < N; ++i) pts[i].obs = A.sig[0][i] + n01(g);
    const Fit fa = fit_candidate(A, pts, u), fb = fit_candidate(B, pts, u);
    detected += effect_significant(fa, t);
    confused += fb.removed > fa.removed;
  }
  const double pd = double(detected) / trials, pc = double(confused) / trials;
  CHECK(std::fabs(pd - P[0].p_detect) < 4 * std::sqrt(P[0].p_detect * (1 - P[0].p_detect) / trials));
  CHECK(std::fabs(pc - P[0].confusions[0].p_confused) < 4 * std::sqrt(0.159 * 0.841 / trials));
  // A candidate with a strength is compared at its best strength: 2 x A at level 1 matches A at
  // strength 0.5 exactly, so it cannot be told from A at all.
  Candidate C{"C", {1.0, 2.0}, {std::vector<double>(N), std::vector<double>(N)}};
  for (size_t i = 0; i < N; ++i) { C.sig[0][i] = 2 * A.sig[0][i]; C.sig[1][i] = 4 * A.sig[0][i]; }
  const Power pa = power_of(A, 1.0, {B, C}, {}, u, t);
  CHECK(pa.confusions[0].name == "C");
  CHECK(pa.confusions[0].distance == Approx(0.0).margin(1e-6));
  CHECK(pa.p_first < 0.5 * pa.p_detect);  // C takes A's place half the time or more
}

TEST_CASE("gap: design power with noisy signatures (Monte Carlo)", "[analysis][gap][power]") {
  // The structure of a diagnosis: 3 baseline runs B_s = e0_s and, per candidate, 3 effect runs
  // X_s = x + eX_s on the same seeds (e ~ N(0, 0.6): each run's own randomness, independent as
  // in a chaotic flow); the baseline is the mean of B_s, the signature the mean of X_s - B_s; the
  // truth is a + (its own run's randomness, sd 0.6) + measurement noise (sd 1), and u covers both
  // plus the baseline mean's noise. The prediction, made from each trial's own runs (as the
  // diagnosis makes it) and averaged over trials, must match the counted rates within 0.05 (the
  // formulas are first order). A candidate that changes nothing (its signature is only noise)
  // must be predicted almost never detected.
  const size_t N = 64;
  const int n_seeds = 3, trials = 3000;
  const double run_sd = 0.6;
  std::vector<GapPoint> pts(N);
  for (auto& p : pts) { p.sigma = 1.0; p.spread = run_sd; p.observable = "x"; }
  std::vector<double> a(N, 0.0), b(N, 0.0);
  for (size_t i = 0; i < 16; ++i) a[i] = b[i] = 1.8;
  for (size_t i = 0; i < 4; ++i) b[i] += 1.5;  // |a - b| = 3 / u
  std::mt19937_64 g(77);
  std::normal_distribution<double> n01(0, 1);
  const Thresholds t;
  double pred_det = 0, pred_conf = 0, pred_noise_det = 0, u0 = 0;
  int det = 0, conf = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<std::vector<double>> base_runs(n_seeds, std::vector<double>(N));
    for (auto& v : base_runs) for (double& x : v) x = run_sd * n01(g);
    auto estimate = [&](const std::string& name, const std::vector<double>& truth) {
      Candidate c{name, {1.0}, {std::vector<double>(N, 0.0)}, {{}}};
      for (int s = 0; s < n_seeds; ++s) {
        std::vector<double> d(N);
        for (size_t i = 0; i < N; ++i) d[i] = truth[i] + run_sd * n01(g) - base_runs[s][i];
        for (size_t i = 0; i < N; ++i) c.sig[0][i] += d[i] / n_seeds;
        c.seed_sig[0].push_back(d);
      }
      return c;
    };
    const Candidate A = estimate("A", a), B = estimate("B", b), Z = estimate("Z", std::vector<double>(N, 0.0));
    for (size_t i = 0; i < N; ++i) {
      pts[i].base = 0;
      for (int s = 0; s < n_seeds; ++s) pts[i].base += base_runs[s][i] / n_seeds;
      pts[i].obs = a[i] + run_sd * n01(g) + n01(g);
    }
    const auto u = combined_uncertainty(pts, n_seeds);  // sqrt(1 + 0.36 (1 + 1/3))
    u0 = u[0];
    const Fit fa = fit_candidate(A, pts, u), fb = fit_candidate(B, pts, u);
    det += effect_significant(fa, t);
    conf += fb.removed > fa.removed;
    const Power pa = power_of(A, 1.0, {B}, base_runs, u, t);
    pred_det += pa.p_detect;
    pred_conf += pa.confusions.at(0).p_confused;
    pred_noise_det += power_of(Z, 1.0, {}, base_runs, u, t).p_detect;
  }
  CHECK(u0 == Approx(std::sqrt(1 + 0.36 * 4.0 / 3.0)));
  INFO("detected " << double(det) / trials << " predicted " << pred_det / trials);
  INFO("confused " << double(conf) / trials << " predicted " << pred_conf / trials);
  CHECK(std::fabs(double(det) / trials - pred_det / trials) < 0.05);
  CHECK(std::fabs(double(conf) / trials - pred_conf / trials) < 0.05);
  CHECK(pred_noise_det / trials < 0.01);
}

// Eq. 3.11 on a constructed mass-out signal: the outlet rate ramps linearly from 0 to R over the
// first second, then holds R to the end (3 s), in events of 1e-7 kg (one particle). Analytically the
// mass out after the ramp is R t - R/2, so beta_1 = R and beta_0 = -R/2; the inflow is R throughout.
TEST_CASE("steady mass flow: t_s, the Eq. 3.11 trendline and the inlet-outlet difference on a ramp-then-plateau signal", "[analysis]") {
  const double R = 0.8e-3, m = 1e-7, t_end = 3.0;
  std::vector<double> ot, om, it, im;
  // Events where the cumulative mass crosses k m: cumulative M(t) = R t^2 / 2 (t < 1), R t - R / 2 after.
  for (long k = 1;; ++k) {
    const double M = double(k) * m;
    const double t = M < 0.5 * R ? std::sqrt(2 * M / R) : (M + 0.5 * R) / R;
    if (t >= t_end) break;
    ot.push_back(t);
    om.push_back(m);
  }
  for (double t = 0; t <= t_end + 1e-12; t += 0.01) { it.push_back(t); im.push_back(1e-3 + R * t); }
  const auto f = analysis::steady_mass_flow(ot, om, it, im, t_end);
  REQUIRE(f.steady);
  // The 15% band opens at 0.85 s; the ramp's last bins then still fail the 5% trend test.
  CHECK(f.t_steady_s >= 0.84);
  CHECK(f.t_steady_s <= 1.2);
  CHECK(f.beta1_kg_s == Approx(R).epsilon(0.01));
  CHECK(f.beta0_kg == Approx(-0.5 * R).epsilon(0.03));
  CHECK(std::fabs(f.inlet_outlet_diff_pct) < 1.0);
  // A rate that doubles over the run is not steady: the fit falls back to the final half.
  std::vector<double> ot2, om2;
  for (long k = 1;; ++k) {
    // rate = R (1 + t / t_end): M = R (t + 0.5 t^2 / t_end)
    const double M = double(k) * m, a = 0.5 * R / t_end, b = R;
    const double t = (-b + std::sqrt(b * b + 4 * a * M)) / (2 * a);
    if (t >= t_end) break;
    ot2.push_back(t);
    om2.push_back(m);
  }
  const auto g = analysis::steady_mass_flow(ot2, om2, it, im, t_end);
  CHECK_FALSE(g.steady);
  CHECK(g.window_from_s == Approx(1.5));
  // A one-off fill (the hopper): the inserted mass is constant after t = 0, a value whose mean over the
  // rows is not exactly itself in floating point. No inflow then, and no inlet-outlet difference.
  std::vector<double> im_fill(it.size(), 0.1 * 0.7 * 3.0 / 0.9);
  const auto h = analysis::steady_mass_flow(ot, om, it, im_fill, t_end);
  CHECK(h.steady);
  CHECK(h.beta1_kg_s == Approx(R).epsilon(0.01));
  CHECK(h.inflow_kg_s == 0.0);
  CHECK(std::isnan(h.inlet_outlet_diff_pct));
}

// A flow that settles late in its run, shaped as the Chapter 2 hopper's plane (session 38): outflow
// 0.1 R until 3.75 s, rising linearly to R at 4.75 s, then R to the end (6 s), in events of 1e-7 kg.
// Analytically the mass out after 4.75 s is R t + (0.375 + 0.1 + 0.45 - 4.75) R = R t - 3.825 R.
// The search cannot find it: its reference, the mean rate over 3-6 s, is 0.625 R, and the plateau
// is 60% above it. A window given at 4.75 s passes the same band and trend test against its own
// mean and fits the plateau; one given at 4 s holds the ramp and does not pass.
TEST_CASE("steady mass flow: a window given instead of searched for (Appendix A.5.1's fixed windows)", "[analysis]") {
  const double R = 0.8e-3, m = 1e-7, t_end = 6.0, dt = 1e-5;
  auto rate = [&](double t) { return t < 3.75 ? 0.1 * R : t < 4.75 ? R * (0.1 + 0.9 * (t - 3.75)) : R; };
  std::vector<double> ot, om, it, im;
  double cum = 0;
  long k = 1;
  for (double t = 0; t < t_end; t += dt) {
    cum += rate(t + 0.5 * dt) * dt;  // midpoint rule: exact for the piecewise-linear rate but at the two kinks
    while (cum >= double(k) * m) { ot.push_back(t + dt); om.push_back(m); ++k; }
  }
  for (double t = 0; t <= t_end + 1e-12; t += 0.01) { it.push_back(t); im.push_back(0.02); }  // a one-off fill
  const auto searched = analysis::steady_mass_flow(ot, om, it, im, t_end);
  CHECK_FALSE(searched.steady);
  CHECK(searched.window_from_s == Approx(3.0));
  analysis::SteadyCriteria given;
  given.window_from_s = 4.75;
  const auto f = analysis::steady_mass_flow(ot, om, it, im, t_end, given);
  CHECK(f.steady);
  CHECK(f.t_steady_s == 4.75);
  CHECK(f.window_from_s == 4.75);
  CHECK(f.beta1_kg_s == Approx(R).epsilon(0.005));
  CHECK(f.beta0_kg == Approx(-3.825 * R).epsilon(0.005));
  CHECK(f.events == Approx(R * 1.25 / m).epsilon(0.01));
  given.window_from_s = 4.0;  // the ramp's upper 3/4 inside: its first bins are far below the window's mean
  const auto g = analysis::steady_mass_flow(ot, om, it, im, t_end, given);
  CHECK_FALSE(g.steady);
  CHECK(g.window_from_s == 4.0);
  // The fit still runs on the window given, steady or not: the ramp's slower outflow pulls its slope below R.
  CHECK(g.beta1_kg_s < 0.98 * R);
  given.window_from_s = 5.9;  // fewer than three bins left: not steady (the CLI refuses such a window)
  CHECK_FALSE(analysis::steady_mass_flow(ot, om, it, im, t_end, given).steady);
}
