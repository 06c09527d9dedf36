// Material tables: exact at nodes, linear midpoints, PCHIP monotone, clamp/refuse, Spriggs,
// thermal expansion, and bad tables refused with file, row and column.
#include "materials/correlations.hpp"
#include "materials/library.hpp"
#include "materials/toml_text.hpp"
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

using namespace gransol::materials;
namespace fs = std::filesystem;

static MaterialLibrary lib() { return MaterialLibrary::load(MaterialLibrary::default_dir()); }
static double K(double C) { return C + 273.15; }

// Table 3.4 and 3.5 as printed (the e at 600 C of the alumina pair: see the data file).
static const double T34[5][6] = {{23, 252e9, 0.258, 0.531, 0.509, 0.371}, {200, 248e9, 0.258, 0.512, 0.529, 0.284},
                                 {400, 243e9, 0.260, 0.502, 0.552, 0.286}, {600, 238e9, 0.261, 0.461, 0.631, 0.277},
                                 {800, 229e9, 0.263, 0.447, 0.797, 0.335}};
static const double T35[5][6] = {{23, 360e9, 0.250, 0.522, 1.016, 0.403}, {200, 352e9, 0.253, 0.530, 1.110, 0.323},
                                 {400, 343e9, 0.256, 0.502, 1.045, 0.297}, {600, 335e9, 0.260, 0.491, 0.958, 0.322},
                                 {800, 327e9, 0.263, 0.487, 0.948, 0.356}};

TEST_CASE("exact at every node of Tables 3.4 and 3.5, linear and PCHIP", "[materials]") {
  for (Interp m : {Interp::Linear, Interp::Pchip}) {
    MaterialLibrary L = lib();
    L.set_interp(m);
    const auto& cp = L.material("carbobead_cp");
    const auto& al = L.material("alumina_board");
    const auto& pp = L.pair("carbobead_cp", "carbobead_cp");
    const auto& pa = L.pair("alumina_board", "carbobead_cp");  // order-free
    for (int r = 0; r < 5; ++r) {
      const double T = K(T34[r][0]);
      CHECK(cp.E.eval(T) == Approx(T34[r][1]).epsilon(1e-14));
      CHECK(cp.nu.eval(T) == Approx(T34[r][2]).epsilon(1e-14));
      CHECK(pp.e.eval(T) == Approx(T34[r][3]).epsilon(1e-14));
      CHECK(pp.mu_s.eval(T) == Approx(T34[r][4]).epsilon(1e-14));
      CHECK(pp.mu_r.eval(T) == Approx(T34[r][5]).epsilon(1e-14));
      CHECK(al.E.eval(T) == Approx(T35[r][1]).epsilon(1e-14));
      CHECK(al.nu.eval(T) == Approx(T35[r][2]).epsilon(1e-14));
      CHECK(pa.e.eval(T) == Approx(T35[r][3]).epsilon(1e-14));
      CHECK(pa.mu_s.eval(T) == Approx(T35[r][4]).epsilon(1e-14));
      CHECK(pa.mu_r.eval(T) == Approx(T35[r][5]).epsilon(1e-14));
    }
  }
}

TEST_CASE("linear midpoints are exact", "[materials]") {
  MaterialLibrary L = lib();
  const auto& pp = L.pair("carbobead_cp", "carbobead_cp");
  for (int r = 0; r < 4; ++r) {
    const double Tm = K(0.5 * (T34[r][0] + T34[r + 1][0]));
    CHECK(pp.mu_s.eval(Tm) == Approx(0.5 * (T34[r][4] + T34[r + 1][4])).epsilon(1e-14));
    CHECK(L.material("carbobead_cp").E.eval(Tm) == Approx(0.5 * (T34[r][1] + T34[r + 1][1])).epsilon(1e-14));
  }
}

TEST_CASE("PCHIP is monotone with no overshoot on every table", "[materials]") {
  MaterialLibrary L = lib();
  L.set_interp(Interp::Pchip);
  std::vector<const TabulatedProperty*> props;
  for (auto& n : L.material_names()) { props.push_back(&L.material(n).E); props.push_back(&L.material(n).nu); }
  for (auto& n : L.pair_names()) {
    auto c = n.find(':');
    const auto& p = L.pair(n.substr(0, c), n.substr(c + 1));
    props.push_back(&p.e); props.push_back(&p.mu_s); props.push_back(&p.mu_r);
  }
  int checked = 0;
  for (auto* p : props) {
    if (p->is_constant()) continue;
    const auto& T = p->nodes();
    const auto& y = p->values();
    for (size_t i = 0; i + 1 < T.size(); ++i) {
      const double lo = std::min(y[i], y[i + 1]), hi = std::max(y[i], y[i + 1]);
      double prev = y[i];
      for (int k = 1; k <= 200; ++k) {
        const double v = p->eval(T[i] + (T[i + 1] - T[i]) * k / 200.0);
        INFO(p->name() << " interval " << i);
        CHECK(v >= lo - 1e-12 * std::fabs(hi));
        CHECK(v <= hi + 1e-12 * std::fabs(hi));
        if (y[i + 1] >= y[i]) CHECK(v >= prev - 1e-12 * std::fabs(hi));
        else CHECK(v <= prev + 1e-12 * std::fabs(hi));
        prev = v;
      }
    }
    ++checked;
  }
  CHECK(checked >= 10);
}

TEST_CASE("out of range: clamp warns once per property, refuse throws", "[materials]") {
  MaterialLibrary L = lib();
  const auto& pp = L.pair("carbobead_cp", "carbobead_cp");
  PropertyEvaluator clamp(OutOfRange::Clamp);
  CHECK(clamp(pp.mu_s, K(900), "p") == Approx(0.797));
  CHECK(clamp(pp.mu_s, K(950), "p") == Approx(0.797));
  CHECK(clamp(pp.mu_s, K(0), "p") == Approx(0.509));
  CHECK(clamp.warnings().size() == 1);
  clamp(pp.mu_r, K(900), "p");
  CHECK(clamp.warnings().size() == 2);
  PropertyEvaluator refuse(OutOfRange::Refuse);
  CHECK_THROWS_AS(refuse(pp.mu_s, K(900), "p"), OutOfRangeError);
  CHECK(refuse(pp.mu_s, K(500), "p") == Approx(0.5 * (0.552 + 0.631)));
}

TEST_CASE("uniform lookup table tracks the exact interpolation", "[materials]") {
  MaterialLibrary L = lib();
  const auto& p = L.pair("carbobead_cp", "carbobead_cp").mu_s;
  UniformTable u = UniformTable::sample(p, K(23), K(800), 0.5);
  double worst = 0;
  for (double T = K(23); T <= K(800); T += 0.37) worst = std::max(worst, std::fabs(u(T) - p.eval(T)));
  // bound: slope jump * dT / 4 at a node
  CHECK(worst < 1e-4);
}

TEST_CASE("Spriggs' correlations (Table 2.7, nu0 = 0.307) land within 2 sd of Table 2.6", "[materials]") {
  const SpriggsParams s = spriggs_table2_7();
  const double p = porosity(3.28, 3.54);
  CHECK(std::fabs(spriggs_E(s, p) - 209e9) < 2 * 5.51e9);
  CHECK(std::fabs(spriggs_G(s, p) - 81.6e9) < 2 * 3.05e9);
  CHECK(std::fabs(spriggs_nu(s, p) - 0.28) < 2 * 0.033);
  // As printed (nu0 = 3.07) the Poisson ratio comes out near 3.6: not a Poisson ratio.
  SpriggsParams printed = s;
  printed.nu0 = 3.07;
  CHECK(spriggs_nu(printed, p) > 0.5);
}

TEST_CASE("thermal expansion at 800 C grows the effective diameter by about 0.18%", "[materials]") {
  const MaterialLibrary L = lib();
  const auto& m = L.material("carbobead_cp");
  const double d0 = 418e-6;  // Table 2.5 mean d_eff
  const double growth = expanded_deff(d0, m.thermal_expansion, 800 - 23) / d0 - 1;
  CHECK(growth == Approx(0.0018).epsilon(0.02));
  CHECK(expanded_diameter(d0, m.thermal_expansion, K(800), K(23)) / d0 - 1 == Approx(0.00182).epsilon(0.01));
}

TEST_CASE("specific heat follows the cited power law", "[materials]") {
  const MaterialLibrary L = lib();
  const auto& m = L.material("carbobead_cp");
  CHECK(m.cp(300) == Approx(148.2 * std::pow(300.0, 0.3093)));
  CHECK(m.cp(1073) > m.cp(300));
}

namespace {
struct TmpLib {
  fs::path dir;
  explicit TmpLib(const std::string& table, const std::string& extra_mat = "") {
    dir = fs::temp_directory_path() / ("gransol_lib_" + std::to_string(::getpid()) + "_" + std::to_string(rand()));
    fs::create_directories(dir);
    std::ofstream(dir / "t.csv") << table;
    std::ofstream(dir / "library.toml") << "[materials.a]\ntable = \"t.csv\"\ndensity_kg_m3 = 3000.0\n" << extra_mat;
  }
  ~TmpLib() { fs::remove_all(dir); }
};
std::string load_error(const std::string& table, const std::string& extra = "") {
  TmpLib t(table, extra);
  try { MaterialLibrary::load(t.dir.string()); } catch (const TableError& e) { return e.what(); }
  return "";
}
}  // namespace

TEST_CASE("bad tables are refused naming file, row and column", "[materials][bad-input]") {
  using Catch::Contains;
  CHECK_THAT(load_error("T_C,E_Pa,nu\n23,1e9,0.2\n23,1e9,0.2\n"), Contains("t.csv:3") && Contains("strictly increasing"));
  CHECK_THAT(load_error("T_C,E_Pa,nu\n200,1e9,0.2\n100,1e9,0.2\n"), Contains("t.csv:3") && Contains("column 1"));
  CHECK_THAT(load_error("T_C,E_Pa,nu\n23,nan,0.2\n"), Contains("t.csv:2") && Contains("column 2"));
  CHECK_THAT(load_error("T_C,E_Pa,nu\n23,,0.2\n"), Contains("empty cell"));
  CHECK_THAT(load_error("T_C,E_Pa,nu\n23,-1e9,0.2\n"), Contains("E must be > 0"));
  CHECK_THAT(load_error("T_C,E_Pa,nu\n23,1e9,0.5\n"), Contains("column 3") && Contains("Poisson"));
  CHECK_THAT(load_error("T_C,E_Pa,nu\n23,1e9,-1.2\n"), Contains("Poisson"));
  const std::string ok = "T_C,E_Pa,nu\n23,1e9,0.2\n";
  CHECK_THAT(load_error(ok, "[pairs.\"a:a\"]\ne = 1.2\nmu_s = 0.5\nmu_r = 0.1\n"), Contains("restitution"));
  CHECK_THAT(load_error(ok, "[pairs.\"a:a\"]\ne = 0.0\nmu_s = 0.5\nmu_r = 0.1\n"), Contains("restitution"));
  CHECK_THAT(load_error(ok, "[pairs.\"a:a\"]\ne = 0.5\nmu_s = -0.5\nmu_r = 0.1\n"), Contains("friction"));
  CHECK_THAT(load_error(ok, "[pairs.\"a:b\"]\ne = 0.5\nmu_s = 0.5\nmu_r = 0.1\n"), Contains("unknown material 'b'"));
  // Unknown material, undefined pair at lookup
  MaterialLibrary L = lib();
  CHECK_THROWS_WITH(L.material("bauxite"), Contains("unknown material 'bauxite'"));
  CHECK_THROWS_WITH(L.pair("resin", "alumina_board"), Contains("not defined"));
}

TEST_CASE("every TOML file is checked for UTF-8 before toml11 reads it", "[materials][bad-input]") {
  // toml11 3.7 reads past its buffer on some invalid sequences (fuzz_case, session 15), so the check
  // must find the first bad byte exactly. Offsets of the first invalid sequence:
  CHECK(first_invalid_utf8("plain ASCII\n") == std::string::npos);
  CHECK(first_invalid_utf8("23 \xc2\xb0" "C \xce\xbc_s \xe2\x82\xac \xf0\x9f\x94\xa5 \xf4\x8f\xbf\xbf") == std::string::npos);  // 2-, 3-, 4-byte, U+10FFFF
  CHECK(first_invalid_utf8("ab\x80") == 2);              // a stray continuation byte
  CHECK(first_invalid_utf8("a\xc3") == 1);               // truncated at the end
  CHECK(first_invalid_utf8("a\xc3(") == 1);              // lead byte followed by a non-continuation
  CHECK(first_invalid_utf8("\xc0\xaf") == 0);            // overlong '/' (2-byte)
  CHECK(first_invalid_utf8("x\xe0\x80\xaf") == 1);       // overlong '/' (3-byte)
  CHECK(first_invalid_utf8("xy\xf0\x80\x80\xaf") == 2);  // overlong '/' (4-byte)
  CHECK(first_invalid_utf8("\xed\xa0\x80") == 0);        // a UTF-16 surrogate, U+D800
  CHECK(first_invalid_utf8("\xf4\x90\x80\x80") == 0);    // U+110000, past the last code point
  CHECK(first_invalid_utf8("ok\xff") == 2);
  // A file: refused naming file, line and column; a missing file names the file.
  const fs::path f = fs::temp_directory_path() / ("gransol_utf8_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(f) << "# fine\n[a]\nb = '\xff\xff'\n";
  CHECK_THROWS_WITH(parse_toml_file(f.string()), Catch::Contains(f.string() + ":3:6: not valid UTF-8"));
  std::ofstream(f) << "# 23 \xc2\xb0" "C\n[a]\nb = 1.5\n";
  CHECK(toml::find<double>(parse_toml_file(f.string()), "a", "b") == 1.5);
  fs::remove(f);
  CHECK_THROWS_WITH(parse_toml_file(f.string()), Catch::Contains(f.string() + ": cannot open"));
  // The material library's index goes through the same check (TableError, with file:line:col).
  TmpLib t("T_C,E_Pa,nu\n23,1e9,0.2\n", "description = \"caf\xe9\"\n");  // Latin-1 e-acute, not UTF-8
  try {
    MaterialLibrary::load(t.dir.string());
    FAIL("a library.toml that is not UTF-8 was accepted");
  } catch (const TableError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("library.toml:4:19: not valid UTF-8"));
  }
}

#include <toml.hpp>
TEST_CASE("size and shape tables of Tables 2.4, 2.5 and 3.8 are consistent", "[materials]") {
  auto t = toml::parse(MaterialLibrary::default_dir() + "/size_distributions.toml");
  // Table 3.8 columns sum to 100%
  for (const char* r : {"table3_8_region1", "table3_8_region2", "table3_8_region3"}) {
    auto pct = toml::find<std::vector<double>>(t, "discrete", r, "mass_percent");
    double s = 0;
    for (double x : pct) s += x;
    INFO(r);
    CHECK(s == Approx(100).margin(0.11));
  }
  // Table 2.4's lognormal d_eff mean (Eq. 2.18) lies within one sd of Table 2.5's 30/60 d_eff
  const double phi = toml::find<double>(t, "lognormal", "table2_4_deff", "phi");
  const double om = toml::find<double>(t, "lognormal", "table2_4_deff", "omega");
  auto st = toml::find<std::vector<double>>(t, "stats_table2_5", "30/60", "d_eff_m");
  CHECK(std::fabs(std::exp(phi + 0.5 * om * om) * 1e-6 - st[0]) < st[1]);
  // Weibull circularity mean (Eq. 2.21) vs Table 2.5
  const double g = toml::find<double>(t, "shape_table2_4", "circularity", "gamma");
  const double k = toml::find<double>(t, "shape_table2_4", "circularity", "kappa");
  auto c = toml::find<std::vector<double>>(t, "stats_table2_5", "30/60", "circularity");
  CHECK(std::fabs(k * std::tgamma(1 + 1 / g) - c[0]) < c[1]);
}
