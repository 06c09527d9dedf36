// Case files, run driver, checkpoints and the thermal coupling through the public case interface.
#include "app/case.hpp"
#include "app/simulation.hpp"
#include "coupling/thermal_coupling.hpp"
#include "io/hdf5_io.hpp"
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

using namespace gransol;
using namespace gransol::app;
namespace fs = std::filesystem;

namespace {
// A small heated-bed case: a box of Carbobead CP on an alumina floor, E scaled down 1000x.
std::string bed_case(double T_particles_K, const std::string& thermal) {
  std::ostringstream s;
  s << R"([run]
name = "bed"
duration_s = 0.02
dt_s = 5e-7
seed = 3
[output]
timeseries_interval_s = 0.005
[materials]
temperature_K = )" << T_particles_K << R"(
E_scale = 1e-3
[contact]
rolling = "cdt"
skin_m = 1e-4
[domain]
lo_m = [0.0, 0.0, -0.001]
hi_m = [0.004, 0.004, 0.02]
periodic = [true, true, false]
incline_deg = 0.0
[[wall]]
type = "plane"
material = "alumina_board"
origin_m = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
temperature_K = 296.15
thermal_bc = "temperature"
[[insert]]
lo_m = [0.0, 0.0, 0.0003]
hi_m = [0.004, 0.004, 0.0025]
phi = 0.5
material = "carbobead_cp"
distribution = "table3_8_region1"
temperature_K = )" << T_particles_K << "\n" << thermal;
  return s.str();
}

struct Bed {
  Case c;
  std::unique_ptr<dem::DemSystem> sys;
  std::unique_ptr<coupling::ThermalCoupling> tc;
  explicit Bed(const std::string& text, const std::vector<std::string>& sets = {}) : c(load_case_text(text, "bed.toml", sets)) {
    sys = std::make_unique<dem::DemSystem>(build_system(c));
    std::mt19937_64 rng(7);
    dem::SizeSampler s(c.inserts[0].dist);
    dem::insert_region(*sys, c.inserts[0].region, s, rng);
    if (c.thermal.enabled) {
      tc = std::make_unique<coupling::ThermalCoupling>(c, coupling::options_from_case(c), *sys);
      auto* m = tc.get();
      sys->post_step.push_back([m](dem::DemSystem& d) { m->after_step(d); });
    }
  }
};

std::string error_of(const std::string& text) {
  try { load_case_text(text, "bad.toml"); } catch (const std::exception& e) { return e.what(); }
  return "";
}
}  // namespace

TEST_CASE("a case that is not UTF-8 is refused with its line and column, before the TOML parser", "[input]") {
  // fuzz_case's crash of session 15: toml11 3.7 read past its buffer on a literal string of 0xff
  // bytes. TOML must be UTF-8, so the reader checks that first.
  const std::string crash = "'" + std::string(170, '\xff') + " ' ";
  CHECK_THAT(error_of(crash), Catch::Contains("bad.toml:1:2: not valid UTF-8"));
  CHECK_THAT(error_of("[run]\nname = \"a\xc3\"\n"), Catch::Contains("bad.toml:2:10: not valid UTF-8"));   // truncated sequence
  CHECK_THAT(error_of("[run]\nname = \"\xe0\x80\xaf\"\n"), Catch::Contains("bad.toml:2:9:"));          // overlong '/'
  CHECK_THAT(error_of("[run]\nname = \"\xed\xa0\x80\"\n"), Catch::Contains("bad.toml:2:9:"));          // a UTF-16 surrogate
  // Valid multi-byte text passes this check (and fails later, on the missing keys, not on UTF-8).
  CHECK_THAT(error_of("# 23 \xc2\xb0" "C, \xce\xbc_s, \xf0\x9f\x94\xa5\n[run]\n"), !Catch::Contains("UTF-8"));
  // A --set override goes through toml11 too: the same check, naming --set and the column.
  CHECK_THROWS_WITH(load_case_text(bed_case(296.15, ""), "bed.toml", {"run.name='\xff'"}),
                    Catch::Contains("--set:1:11: not valid UTF-8"));
}

TEST_CASE("hot bed on a cold floor: the bottom layer cools and its contacts' friction follows", "[coupling]") {
  Bed b(bed_case(1073.15, "[thermal]\ncoupling_interval_steps = 20\nconvection = false\nradiation_surroundings = false\n"));
  b.sys->run(60000);  // 0.03 s
  auto& p = b.sys->p;
  double Tb = 0, Tt = 0;
  int nb = 0, nt = 0;
  for (size_t i = 0; i < p.n_local; ++i) {
    if (p.pos[i].z < 1.2 * p.radius[i]) { Tb += p.temperature[i]; ++nb; }
    else if (p.pos[i].z > 1.2e-3) { Tt += p.temperature[i]; ++nt; }
  }
  Tb /= nb;
  Tt /= nt;
  INFO("bottom " << Tb << " K (" << nb << "), top " << Tt << " K (" << nt << ")");
  CHECK(nb > 10);
  CHECK(Tb < Tt - 10);
  CHECK(Tt > 1070);
  // Contact friction at the contacts' own temperatures
  const int cp = b.c.material_index("carbobead_cp");
  const auto& tab = b.sys->pair(cp, cp);
  REQUIRE(tab.temperature_dependent);
  CHECK(tab.mu_s_T(Tt) == Approx(0.797).margin(0.01));
  CHECK(tab.mu_s_T(Tt) - tab.mu_s_T(Tb) > 0.01);
  // Heat left through the floor, and the books close
  CHECK(b.tc->energy_by_path()[thermal::kWallSolid] + b.tc->energy_by_path()[thermal::kWallGasGap] < 0);
  CHECK(b.tc->closure_error(*b.sys) < 1e-6);
  // Radii followed temperature (thermal expansion, mass kept)
  double rmax = 0;
  for (size_t i = 0; i < p.n_local; ++i) rmax = std::max(rmax, p.radius[i]);
  CHECK(rmax > 0.5 * 610e-6 * (1 + 2.34e-6 * 700));
}

TEST_CASE("enthalpy books close when hot particles leave through an outlet (wall material listed first)", "[coupling][conservation]") {
  // The floor's alumina is material 0 here; the leaving particles' enthalpy must use their own
  // heat capacity (it once used material 0's, which broke the closure by 200%).
  Bed b(bed_case(1073.15, "[thermal]\ncoupling_interval_steps = 20\n[[outlet]]\norigin_m = [0.003, 0.0, 0.0]\nnormal = [1.0, 0.0, 0.0]\n"));
  REQUIRE(b.c.material_index("alumina_board") == 0);
  b.sys->run(2000);
  REQUIRE(b.sys->outlet_events.size() > 10);
  CHECK(b.sys->outlet_events[0].material == b.c.material_index("carbobead_cp"));
  CHECK(b.tc->closure_error(*b.sys) < 1e-6);
}

TEST_CASE("a particle past the outlet, awaiting deletion, exchanges no heat: the books close to rounding", "[coupling][conservation]") {
  // With contact.outlet_delete_within_steps > 1 a particle that crossed the outlet stays in the
  // arrays for up to that many steps (docs/performance.md, session 8). Its enthalpy left the books
  // at the crossing, at its temperature then (book_inflow_outflow), so it must take no part in a
  // thermal update until it is deleted. Before session 29 it kept exchanging heat with the bed,
  // the wall and the surroundings: the heated strip (75 steps) closed to 1.9e-6 instead of 5e-12.
  const std::string th = "[thermal]\ncoupling_interval_steps = 5\n[[outlet]]\norigin_m = [0.003, 0.0, 0.0]\nnormal = [1.0, 0.0, 0.0]\n";
  Bed b(bed_case(1073.15, th), {"contact.outlet_delete_within_steps=400"});
  size_t pending_seen = 0;
  for (int k = 0; k < 400; ++k) {
    b.sys->run(5);
    const thermal::Network net = b.tc->build_network(*b.sys);
    auto gone = [&](uint32_t i) { return b.sys->crossed(i); };
    size_t pending = 0;
    for (size_t i = 0; i < b.sys->p.n_local; ++i) pending += gone(uint32_t(i));
    pending_seen = std::max(pending_seen, pending);
    size_t touching = 0;
    for (const auto& e : net.edges) touching += gone(e.i) || gone(e.j);
    for (const auto& l : net.lin) touching += gone(l.i);
    for (const auto& r : net.rad) touching += gone(r.i);
    for (const auto& f : net.flow) touching += gone(f.i);
    CHECK(touching == 0);
  }
  REQUIRE(pending_seen > 0);  // the window held crossed particles while updates ran
  REQUIRE(b.sys->outlet_events.size() > 10);
  CHECK(b.tc->closure_error(*b.sys) < 1e-9);
}

TEST_CASE("the energy check keeps watching through two-way coupling updates", "[coupling][reliability]") {
  // A two-way coupled hot bed: stiffness and radii change at every update (every 5 steps, more
  // often than the check every 10). Energy injected behind the books' back (every velocity
  // doubled plus 0.05 m/s) must still be caught; before, each update restarted the check's
  // baseline, so it never saw anything in a coupled run.
  const std::string th = "[thermal]\ncoupling = \"two_way\"\ncoupling_interval_steps = 5\n";
  Bed b(bed_case(1073.15, th), {"contact.check_every=10"});
  CHECK_NOTHROW(b.sys->run(200));  // the updates themselves are booked: no false alarm
  for (size_t i = 0; i < b.sys->p.n_local; ++i) b.sys->p.vel[i] = b.sys->p.vel[i] * 2.0 + dem::Vec3{0.05, 0, 0};
  std::string what;
  try { b.sys->run(40); } catch (const dem::InstabilityError& e) { what = e.what(); }
  CHECK_THAT(what, Catch::Contains("mechanical energy grew"));
}

TEST_CASE("a radiant heater heats the free surface through the coaxial-disk view factor", "[coupling]") {
  Bed b(bed_case(296.15, "[thermal]\nheater_T_K = 1673.15\nheater_radius_m = 0.0445\nheater_distance_m = 0.0572\n"));
  b.sys->run(200);
  thermal::Network net = b.tc->build_network(*b.sys);
  int n = 0;
  for (auto& r : net.rad)
    if (r.path == thermal::kHeater) {
      const double R = b.sys->p.radius[r.i];
      CHECK(r.epsA == Approx(0.85 * M_PI * 0.0445 * 0.0445 * thermal::view_factor_coaxial_disks(0.0445, R, 0.0572)));
      CHECK(r.T_b == 1673.15);
      ++n;
    }
  CHECK(n > 10);                            // the free-surface particles, found from the geometry
  CHECK(size_t(n) < b.sys->p.n_local / 2);  // ...not the buried ones
}

TEST_CASE("a wall heat flux over a strip goes only into the particles touching the strip", "[coupling][conservation]") {
  // q'' = 1e5 W/m2 through the floor; each touching particle takes q'' pi R^2, so the power is
  // q'' x (the projected area of the touching layer): between 0.5 and 1 of the wall area it covers.
  const double q = 1e5, L = 0.004;
  const std::string th = "[thermal]\ncoupling_interval_steps = 20\nconvection = false\nradiation_surroundings = false\n"
                         "gas_gap_conduction = false\ncontact_conduction = false\nradiation_in_bed = false\n";
  auto heat_in = [&](const std::vector<std::string>& sets, double& T_in, double& T_out) {
    Bed b(bed_case(296.15, th), sets);
    b.sys->run(30000);  // fall onto the floor and settle, 15 ms
    const double E0 = b.tc->energy_by_path()[thermal::kWallFlux];
    b.sys->run(4000);
    const double Q = b.tc->energy_by_path()[thermal::kWallFlux] - E0;
    T_in = T_out = 0;
    int ni = 0, no = 0;
    for (size_t i = 0; i < b.sys->p.n_local; ++i)
      if (b.sys->p.pos[i].z < 1.1 * b.sys->p.radius[i]) {
        (b.sys->p.pos[i].x < 0.5 * L ? T_in : T_out) += b.sys->p.temperature[i];
        ++(b.sys->p.pos[i].x < 0.5 * L ? ni : no);
      }
    T_in /= ni;
    T_out /= no;
    CHECK(b.tc->closure_error(*b.sys) < 1e-6);
    return Q / (4000 * 5e-7);  // W
  };
  double Ti, To;
  const double P_all = heat_in({"wall.0.thermal_bc=\"flux\"", "wall.0.heat_flux_W_m2=1e5"}, Ti, To);
  CHECK(P_all > 0.5 * q * L * L);
  CHECK(P_all < 1.0 * q * L * L);
  const double P_strip = heat_in({"wall.0.thermal_bc=\"flux\"", "wall.0.heat_flux_W_m2=1e5", "wall.0.strip_x0_m=0.0",
                                  "wall.0.strip_x1_m=0.002"}, Ti, To);
  INFO("whole wall " << P_all << " W, strip " << P_strip << " W; bottom layer " << Ti << " K in, " << To << " K out");
  CHECK(P_strip == Approx(0.5 * P_all).epsilon(0.2));
  CHECK(To == Approx(296.15).margin(1e-9));  // no heat outside the strip (every other path off)
  CHECK(Ti > 296.15 + 0.1);
}

TEST_CASE("one-way heat transfer leaves the flow bit for bit as the fixed-temperature run", "[coupling][determinism]") {
  Bed fixed(bed_case(1073.15, ""));
  Bed oneway(bed_case(1073.15, "[thermal]\ncoupling = \"one_way\"\ncoupling_interval_steps = 10\n"));
  fixed.sys->run(4000);
  oneway.sys->run(4000);
  REQUIRE(fixed.sys->p.n_local == oneway.sys->p.n_local);
  bool same = true, T_changed = false;
  for (size_t i = 0; i < fixed.sys->p.n_local; ++i) {
    same = same && fixed.sys->p.pos[i] == oneway.sys->p.pos[i] && fixed.sys->p.vel[i] == oneway.sys->p.vel[i];
    T_changed = T_changed || oneway.sys->p.temperature[i] != 1073.15;
  }
  CHECK(same);
  CHECK(T_changed);
}

TEST_CASE("restart from a checkpoint equals the uninterrupted run bit for bit", "[outputs][restart]") {
  const fs::path base = fs::temp_directory_path() / ("gransol_restart_" + std::to_string(::getpid()));
  fs::remove_all(base);
  const std::string text = bed_case(296.15, "") + "";
  std::vector<std::string> sets = {"output.checkpoint_interval_s=0.012", "run.duration_s=0.02", "output.snapshot_interval_s=0.005"};
  {
    RunOptions o;
    o.out_dir = (base / "a").string();
    o.quiet = true;
    Simulation a(load_case_text(text, "bed.toml", sets), o);
    REQUIRE(a.run() == 0);
  }
  {
    RunOptions o;
    o.out_dir = (base / "b").string();
    o.quiet = true;
    o.restart = (base / "a/checkpoints/checkpoint.h5").string();
    Simulation b(load_case_text(text, "bed.toml", sets), o);
    REQUIRE(b.run() == 0);
  }
  auto fa = io::H5File::open_read((base / "a/checkpoints/final.h5").string());
  auto fb = io::H5File::open_read((base / "b/checkpoints/final.h5").string());
  CHECK(fa.read_attr_double("step") == fb.read_attr_double("step"));
  CHECK(fa.read_int64("id") == fb.read_int64("id"));
  const auto xa = fa.read_vec3("position"), xb = fb.read_vec3("position");
  const auto va = fa.read_vec3("velocity"), vb = fb.read_vec3("velocity");
  REQUIRE(xa.size() == xb.size());
  bool same = true;
  for (size_t i = 0; i < xa.size(); ++i) same = same && xa[i] == xb[i] && va[i] == vb[i];
  CHECK(same);
  // Time series of the restarted run holds the whole history
  std::ifstream ta(base / "a/timeseries.csv"), tb(base / "b/timeseries.csv");
  std::string sa((std::istreambuf_iterator<char>(ta)), {}), sb((std::istreambuf_iterator<char>(tb)), {});
  CHECK(sa == sb);
  // A run continued from another's final state (final.h5 at 0.01 s, on the output grid) to 0.02 s
  // writes the uninterrupted run's rows and snapshots, each time once: the final row and snapshot
  // of the first part are not written again when the second starts.
  {
    RunOptions o;
    o.out_dir = (base / "c").string();
    o.quiet = true;
    std::vector<std::string> half = sets;
    half[1] = "run.duration_s=0.01";
    Simulation c1(load_case_text(text, "bed.toml", half), o);
    REQUIRE(c1.run() == 0);
    o.restart = (base / "c/checkpoints/final.h5").string();
    Simulation c2(load_case_text(text, "bed.toml", sets), o);
    REQUIRE(c2.run() == 0);
  }
  std::ifstream tc(base / "c/timeseries.csv");
  std::string sc((std::istreambuf_iterator<char>(tc)), {});
  CHECK(sc == sa);
  auto snapshot_times = [&](const char* run) {
    std::vector<double> t;
    for (int k = 0;; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "snap_%06d.h5", k);
      const fs::path snap = base / run / "snapshots" / name;
      if (!fs::exists(snap)) break;
      t.push_back(io::H5File::open_read(snap.string()).read_attr_double("time_s"));
    }
    return t;
  };
  const auto snap_a = snapshot_times("a"), snap_c = snapshot_times("c");
  CHECK(snap_a.size() == 5);  // 0, 0.005, ..., 0.02 s
  CHECK(snap_c == snap_a);
  // A directory that already holds a run is refused without --overwrite
  RunOptions o;
  o.out_dir = (base / "a").string();
  o.quiet = true;
  Simulation again(load_case_text(text, "bed.toml", sets), o);
  CHECK_THROWS_WITH(again.run(), Catch::Contains("already holds a run"));
  // --overwrite replaces it, leaving no file of the earlier run behind
  std::ofstream(base / "a/snapshots/snap_000099.h5") << "stale";
  RunOptions ow = o;
  ow.overwrite = true;
  Simulation replaced(load_case_text(text, "bed.toml", {"run.duration_s=0.002"}), ow);
  REQUIRE(replaced.run() == 0);
  CHECK_FALSE(fs::exists(base / "a/snapshots/snap_000099.h5"));
  CHECK_FALSE(fs::exists(base / "a/checkpoints/checkpoint.h5"));
  fs::remove_all(base);
}

TEST_CASE("a warm start carries a checkpoint's bed into a hotter case: same spheres and contact history, this case's compliances, no second fill", "[outputs][restart][warm-start]") {
  using Catch::Contains;
  const fs::path base = fs::temp_directory_path() / ("gransol_warm_" + std::to_string(::getpid()));
  fs::remove_all(base);
  {  // the source: the bed settled for 0.02 s at 23 C
    RunOptions o;
    o.out_dir = (base / "src").string();
    o.quiet = true;
    Simulation a(load_case_text(bed_case(296.15, ""), "bed.toml"), o);
    REQUIRE(a.run() == 0);
  }
  const std::string state = (base / "src/checkpoints/final.h5").string();
  // The same bed case at 800 C, warm-started; 2e-7 s is zero steps of 5e-7 s, so the final
  // checkpoint holds the state as loaded (after the t = 0 insertions, of which there are none:
  // the case's insertions are one-off fills).
  const std::vector<std::string> sets = {"run.initial_state_file=\"" + state + "\"", "run.duration_s=2e-7"};
  RunOptions o;
  o.out_dir = (base / "warm").string();
  o.quiet = true;
  // A second one-off fill, in the empty space above the bed: a warm start that ran it would add spheres.
  const std::string second_fill = "[[insert]]\nlo_m = [0.0, 0.0, 0.010]\nhi_m = [0.004, 0.004, 0.012]\nphi = 0.3\n"
                                  "material = \"carbobead_cp\"\ndistribution = \"table3_8_region1\"\n";
  Case hot = load_case_text(bed_case(1073.15, "") + second_fill, "bed.toml", sets);
  REQUIRE(hot.inserts.size() == 2);
  Simulation w(hot, o);
  REQUIRE(w.run() == 0);
  auto fs_ = io::H5File::open_read(state);
  auto fw = io::H5File::open_read((base / "warm/checkpoints/final.h5").string());
  CHECK(fw.read_attr_double("time_s") == 0.0);
  CHECK(fw.read_attr_double("step") == 0.0);
  CHECK(fw.read_int64("id") == fs_.read_int64("id"));  // no second fill: a fill would add spheres
  const auto xs = fs_.read_vec3("position"), xw = fw.read_vec3("position");
  const auto vs = fs_.read_vec3("velocity"), vw = fw.read_vec3("velocity");
  REQUIRE(xs.size() == xw.size());
  REQUIRE(xs.size() > 100);
  bool same = true;
  for (size_t i = 0; i < xs.size(); ++i) same = same && xs[i] == xw[i] && vs[i] == vw[i];
  CHECK(same);
  CHECK(fw.read_doubles("radius") == fs_.read_doubles("radius"));
  // Contact history by key: every touching pair's tangential spring carried over
  const auto as = fs_.read_int64("pair_history/a"), aw = fw.read_int64("pair_history/a");
  const auto bs = fs_.read_int64("pair_history/b"), bw = fw.read_int64("pair_history/b");
  const auto ss = fs_.read_vec3("pair_history/shear"), sw = fw.read_vec3("pair_history/shear");
  REQUIRE(as.size() > 50);
  std::map<std::pair<int64_t, int64_t>, dem::Vec3> hs, hw;
  for (size_t k = 0; k < as.size(); ++k) hs[{as[k], bs[k]}] = ss[k];
  for (size_t k = 0; k < aw.size(); ++k) hw[{aw[k], bw[k]}] = sw[k];
  CHECK(hs.size() == hw.size());
  bool hist_same = true;
  for (auto& [key, sh] : hs) hist_same = hist_same && hw.count(key) && hw[key] == sh;
  CHECK(hist_same);
  CHECK(fw.read_int64("wall_history/a").size() == fs_.read_int64("wall_history/a").size());
  // The hot case's temperature and compliances (Table 3.4 E and nu at 800 C, E / 1e3), not the source's
  const auto [cn800, ct800] = compliances(hot, "carbobead_cp", 1073.15);
  const auto [cn23, ct23] = compliances(hot, "carbobead_cp", 296.15);
  REQUIRE(cn800 != cn23);
  const auto cnw = fw.read_doubles("compl_n"), ctw = fw.read_doubles("compl_t"), cns = fs_.read_doubles("compl_n");
  const auto Tw = fw.read_doubles("temperature");
  bool hot_props = true;
  for (size_t i = 0; i < cnw.size(); ++i) hot_props = hot_props && cnw[i] == cn800 && ctw[i] == ct800 && Tw[i] == 1073.15 && cns[i] == cn23;
  CHECK(hot_props);
  // A run on from the warm state moves: the loaded lists and forces are usable
  RunOptions o2;
  o2.out_dir = (base / "warm2").string();
  o2.quiet = true;
  Simulation w2(load_case_text(bed_case(1073.15, ""), "bed.toml", {sets[0], "run.duration_s=0.002"}), o2);
  REQUIRE(w2.run() == 0);
  // A relative path is the case file's; the resolved text (a run's case.toml) names it in full
  { std::ofstream(base / "hot.toml") << bed_case(1073.15, ""); }
  const Case rel = load_case((base / "hot.toml").string(), {"run.initial_state_file=\"src/checkpoints/final.h5\""});
  CHECK(rel.run.initial_state_file == state);
  CHECK_THAT(rel.text, Contains(state));
  CHECK(load_case_text(rel.text, "again.toml").run.initial_state_file == state);
  // Bad input, refused before anything is written: a missing file (at case load, naming the key)
  try {
    load_case_text(bed_case(1073.15, ""), "bed.toml", {"run.initial_state_file=\"no_such_state.h5\""});
    FAIL("a missing initial state was accepted");
  } catch (const CaseError& e) {
    CHECK_THAT(e.what(), Contains("run.initial_state_file") && Contains("no_such_state.h5"));
  }
  // ... a state whose spheres are of a material the case does not have
  std::string rt = bed_case(296.15, "");
  rt.replace(rt.find("material = \"carbobead_cp\""), 25, "material = \"carbobead_cp_rt\"");
  rt.replace(rt.find("material = \"alumina_board\""), 26, "material = \"alumina_rt\"");
  RunOptions orr;
  orr.out_dir = (base / "rt").string();
  orr.quiet = true;
  Simulation wrong(load_case_text(rt, "rt.toml", sets), orr);
  CHECK_THROWS_WITH(wrong.run(), Contains("carbobead_cp") && Contains("not one of this case's"));
  CHECK_FALSE(fs::exists(base / "rt/summary.json"));
  // ... and a thermal case, whose per-sphere thermal state a checkpoint of this kind does not carry
  try {
    load_case_text(bed_case(1073.15, "[thermal]\ncoupling_interval_steps = 20\n"), "bed.toml", sets);
    FAIL("a thermal warm start was accepted");
  } catch (const CaseError& e) {
    CHECK_THAT(e.what(), Contains("run.initial_state_file") && Contains("fixed-temperature"));
  }
  fs::remove_all(base);
}

TEST_CASE("outlet deletion within N steps: restart bit for bit, snapshots and summary hold only the particles in the flow", "[outputs][restart][outlet]") {
  // A short flow down a 30 degree strip through an outlet at x = 8 mm. Crossed particles wait for
  // the next rebuild, at most 300 steps (contact.outlet_delete_within_steps); a 0.3 mm skin makes
  // the flow's own rebuilds rarer than that, so the bound (and the pending step a checkpoint
  // keeps) decides when they go, and most of the time some await deletion. Whether one does at a
  // given checkpoint depends on the chaotic flow and so on the build (FMA contraction): the test
  // tries checkpoint times until it finds one inside a pending window.
  const fs::path base = fs::temp_directory_path() / ("gransol_outlet_" + std::to_string(::getpid()));
  fs::remove_all(base);
  const std::string text = R"([run]
name = "outflow"
duration_s = 0.03
dt_s = 5e-7
seed = 5
[output]
timeseries_interval_s = 0.002
snapshot_interval_s = 0.001
[materials]
E_scale = 1e-3
[contact]
rolling = "cdt"
skin_m = 3e-4
outlet_delete_within_steps = 300
[domain]
lo_m = [-0.001, 0.0, -0.001]
hi_m = [0.01, 0.003, 0.01]
periodic = [false, true, false]
incline_deg = 30.0
[[wall]]
type = "plane"
material = "alumina_board"
origin_m = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[wall]]
type = "plane"
material = "alumina_board"
origin_m = [0.0, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
[[insert]]
lo_m = [0.0003, 0.0, 0.0003]
hi_m = [0.004, 0.003, 0.0025]
phi = 0.4
velocity_m_s = [0.6, 0.0, 0.0]
period_s = 0.005
material = "carbobead_cp"
distribution = "table3_8_region1"
[[outlet]]
origin_m = [0.008, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
)";
  std::string ckpt_set;
  auto run = [&](const std::string& dir, const std::string& restart) {
    RunOptions o;
    o.out_dir = (base / dir).string();
    o.quiet = true;
    o.overwrite = true;
    o.restart = restart;
    Simulation s(load_case_text(text, "outflow.toml", {ckpt_set}), o);
    REQUIRE(s.run() == 0);
  };
  int pending = 0;
  for (double tc : {0.017, 0.0177, 0.0184, 0.0191, 0.0198, 0.0205, 0.0212, 0.0219}) {
    ckpt_set = "output.checkpoint_interval_s=" + std::to_string(tc);
    run("a", "");
    auto ck = io::H5File::open_read((base / "a/checkpoints/checkpoint.h5").string());
    pending = 0;
    for (int r : ck.read_int32("removed")) pending += r;
    if (pending > 0) break;
  }
  INFO("crossed particles awaiting deletion at the checkpoint: " << pending << " (" << ckpt_set << ")");
  REQUIRE(pending > 0);  // the checkpoint falls inside a pending window, so the restart must restore it
  run("b", (base / "a/checkpoints/checkpoint.h5").string());
  auto fa = io::H5File::open_read((base / "a/checkpoints/final.h5").string());
  auto fb = io::H5File::open_read((base / "b/checkpoints/final.h5").string());
  CHECK(fa.read_int64("id") == fb.read_int64("id"));
  const auto xa = fa.read_vec3("position"), xb = fb.read_vec3("position");
  REQUIRE(xa.size() == xb.size());
  bool same = true;
  for (size_t i = 0; i < xa.size(); ++i) same = same && xa[i] == xb[i];
  CHECK(same);
  auto slurp = [](const fs::path& f) { std::ifstream i(f); return std::string((std::istreambuf_iterator<char>(i)), {}); };
  CHECK(slurp(base / "a/mass_out.csv") == slurp(base / "b/mass_out.csv"));
  CHECK(slurp(base / "a/timeseries.csv") == slurp(base / "b/timeseries.csv"));
  // The flow reached the outlet, and no snapshot holds a particle past it.
  const auto mout = slurp(base / "a/mass_out.csv");
  CHECK(std::count(mout.begin(), mout.end(), '\n') > 50);
  int past = 0, snaps = 0;
  for (auto& e : fs::directory_iterator(base / "a/snapshots")) {
    auto f = io::H5File::open_read(e.path().string());
    for (const auto& x : f.read_vec3("position")) past += x.x > 0.008;
    ++snaps;
  }
  CHECK(snaps == 31);
  CHECK(past == 0);
  fs::remove_all(base);
}

TEST_CASE("snapshots, XDMF and checkpoint round trip", "[outputs]") {
  const fs::path base = fs::temp_directory_path() / ("gransol_out_" + std::to_string(::getpid()));
  fs::remove_all(base);
  RunOptions o;
  o.out_dir = base.string();
  o.quiet = true;
  Simulation s(load_case_text(bed_case(296.15, ""), "bed.toml", {"output.snapshot_interval_s=0.005", "run.duration_s=0.01"}), o);
  REQUIRE(s.run() == 0);
  // XDMF names the datasets that exist in the snapshot files
  std::ifstream x(base / "particles.xdmf");
  std::string xs((std::istreambuf_iterator<char>(x)), {});
  CHECK(xs.find("snapshots/snap_000000.h5:/position") != std::string::npos);
  auto f = io::H5File::open_read((base / "snapshots/snap_000000.h5").string());
  for (const char* ds : {"position", "velocity", "angular_velocity", "radius", "mass", "id", "type", "temperature"})
    CHECK(f.exists(ds));
  CHECK(xs.find("snap_000002.h5") != std::string::npos);
  // Checkpoint written and read back equal bit for bit
  const std::string c1 = (base / "c1.h5").string();
  s.write_checkpoint(c1);
  Simulation s2(load_case_text(bed_case(296.15, ""), "bed.toml"), o);
  s2.read_checkpoint(c1);
  const size_t n = s.system().p.n_local;
  REQUIRE(s2.system().p.n_local == n);
  bool same = true;
  for (size_t i = 0; i < n; ++i)
    same = same && s2.system().p.pos[i] == s.system().p.pos[i] && s2.system().p.omega[i] == s.system().p.omega[i] &&
           s2.system().p.id[i] == s.system().p.id[i];
  CHECK(same);
  CHECK(fs::exists(base / "summary.json"));
  CHECK(fs::exists(base / "walls.vtk"));
  fs::remove_all(base);
}

TEST_CASE("bad case input is refused naming key, file and line", "[bad-input]") {
  using Catch::Contains;
  const std::string ok = bed_case(296.15, "");
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = ok;
    auto p = s.find(from);
    REQUIRE(p != std::string::npos);
    return s.replace(p, from.size(), to);
  };
  CHECK_THAT(error_of(with("skin_m = 1e-4", "skinn_m = 1e-4")), Contains("bad.toml:13") && Contains("did you mean 'skin_m'"));
  CHECK_THAT(error_of(with("rolling = \"cdt\"", "rolling = \"cdtt\"")), Contains("contact.rolling") && Contains("did you mean 'cdt'"));
  CHECK_THAT(error_of(with("phi = 0.5", "phi = 0.7")), Contains("insert[0].phi") && Contains("outside"));
  CHECK_THAT(error_of(with("phi = 0.5", "phi = 0.5\nmass_rate_kg_s = 0.01")), Contains("insert[0].mass_rate_kg_s") && Contains("period_s"));
  CHECK_THAT(error_of(with("phi = 0.5", "phi = 0.5\nmass_rate_kg_s = -0.01\nperiod_s = 0.01")), Contains("insert[0].mass_rate_kg_s"));
  CHECK_THAT(error_of(with("dt_s = 5e-7", "dt_s = 5e-6")), Contains("run.dt_s") && Contains("Rayleigh"));
  CHECK_THAT(error_of(with("dt_s = 5e-7", "dt_s = -5e-7")), Contains("run.dt_s"));
  CHECK_THAT(error_of(with("material = \"carbobead_cp\"", "material = \"bauxite\"")), Contains("insert[0].material") && Contains("unknown material"));
  CHECK_THAT(error_of(ok + "[thermal]\ncoupling_interval_steps = 2.5\n"), Contains("thermal.coupling_interval_steps") && Contains("integer"));
  CHECK_THAT(error_of(ok + "[thermal]\nconductivity_W_mK = -1.0\n"), Contains("thermal.conductivity_W_mK"));
  CHECK_THAT(error_of(ok + "[thermal]\nemissivity = 1.5\n"), Contains("thermal.emissivity"));
  CHECK_THAT(error_of(ok + "[thermal]\nambient_T_K = 0.0\n"), Contains("thermal.ambient_T_K"));
  CHECK_THAT(error_of(with("E_scale = 1e-3", "E_scale = 1e-3\n[materials.define.x]\nE_Pa = 1e9\nnu = 0.5\n")), Contains("nu"));
  CHECK_THAT(error_of(with("E_scale = 1e-3", "E_scale = 1e-3\n[materials.pair.\"carbobead_cp:alumina_board\"]\ne = 1.3\nmu_s = 0.5\nmu_r = 0.1\n")),
             Contains("pair") && Contains("e"));
  CHECK_THAT(error_of(with("type = \"plane\"", "type = \"rectangle\"\ncorner_m = [0.0, 0.0, 0.0]\nedge1_m = [0.0, 0.0, 0.0]\nedge2_m = [0.0, 0.01, 0.0]")),
             Contains("wall[0]") && Contains("zero area"));
  CHECK_THAT(error_of(with("hi_m = [0.004, 0.004, 0.0025]", "hi_m = [0.004, 0.004, 0.0003]")), Contains("zero volume"));
  CHECK_THAT(error_of(with("material = \"alumina_board\"", "material = \"carbobead_cp_rt\"")), Contains("not defined"));
  // A side wall at x = 0 beside the region (x in [0, 4] mm): one-sided, so only +x confines it. The
  // Chapter 3 inlet planes had their edges in the wrong order (particles thrown out at 413 m/s).
  const std::string side_wall = "[[wall]]\nname = \"side\"\ntype = \"rectangle\"\nmaterial = \"alumina_board\"\n"
                                "corner_m = [0.0, 0.0, 0.0]\n";
  const std::string facing_away = ok + side_wall + "edge1_m = [0.0, 0.0, 0.01]\nedge2_m = [0.0, 0.004, 0.0]\n";  // z x y = -x
  const std::string facing_in = ok + side_wall + "edge1_m = [0.0, 0.004, 0.0]\nedge2_m = [0.0, 0.0, 0.01]\n";    // y x z = +x
  CHECK_THAT(error_of(facing_away), Contains("back of wall 'side'") && Contains("bad.toml:") && Contains("swap edge1_m and edge2_m"));
  CHECK(error_of(facing_in) == "");
}

TEST_CASE("the rolling-friction form keys: LIGGGHTS's forms by default, each name read, a wrong one refused with its line", "[bad-input]") {
  using Catch::Contains;
  const std::string ok = bed_case(296.15, "");
  const Case d = load_case_text(ok, "forms.toml");
  // The defaults since session 20 (docs/contact_models.md; scripts/run_series.py DEFAULT_FORMS says the same).
  CHECK(d.dem.cdt_normalisation == dem::CdtNormalisation::Liggghts);
  CHECK(d.dem.epsd2_stiffness == dem::Epsd2Stiffness::Tangential);
  CHECK(std::string(cdt_normalisation_name(d.dem.cdt_normalisation)) == "liggghts");
  CHECK(std::string(epsd2_stiffness_name(d.dem.epsd2_stiffness)) == "tangential");
  const Case o = load_case_text(ok, "forms.toml", {"contact.cdt_normalisation=\"shear_plane\"", "contact.epsd2_stiffness=\"ai\""});
  CHECK(o.dem.cdt_normalisation == dem::CdtNormalisation::ShearPlane);
  CHECK(o.dem.epsd2_stiffness == dem::Epsd2Stiffness::Ai);
  auto with_line = [&](const std::string& line) {
    std::string s = ok;
    const std::string at = "rolling = \"cdt\"\n";
    return s.replace(s.find(at), at.size(), at + line + "\n");
  };
  CHECK_THAT(error_of(with_line("cdt_normalisation = \"lammps\"")),
             Contains("bad.toml:13") && Contains("contact.cdt_normalisation") && Contains("liggghts"));
  CHECK_THAT(error_of(with_line("epsd2_stiffness = \"tangentail\"")),
             Contains("bad.toml:13") && Contains("contact.epsd2_stiffness") && Contains("did you mean 'tangential'"));
}

TEST_CASE("a bad value given by --set is blamed on --set, not on a line of the case file", "[bad-input]") {
  using Catch::Contains;
  std::string msg;
  try { load_case_text(bed_case(296.15, ""), "over.toml", {"contact.epsd2_stiffness=\"stiff\""}); } catch (const std::exception& e) { msg = e.what(); }
  CHECK_THAT(msg, Contains("over.toml (the value given by --set): key 'contact.epsd2_stiffness'") && Contains("unknown value 'stiff'"));
  msg.clear();
  try { load_case_text(bed_case(296.15, ""), "over.toml", {"run.dt_s=-1.0"}); } catch (const std::exception& e) { msg = e.what(); }
  CHECK_THAT(msg, Contains("(the value given by --set): key 'run.dt_s'"));
  CHECK_THAT(msg, !Contains("over.toml:"));
}
