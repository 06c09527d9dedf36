// gransol: the command-line program. Subcommands: run, info, bench, materials, plot.
#include "case.hpp"
#include "simulation.hpp"
#include "materials/library.hpp"
#include "analysis/observations.hpp"
#include <CLI/CLI.hpp>
#include <algorithm>
#include "analysis/mass_flow.hpp"
#include "analysis/observables.hpp"
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <omp.h>
#include <chrono>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>

#ifndef GRANSOL_SOURCE_DIR
#define GRANSOL_SOURCE_DIR "."
#endif

using namespace gransol;
using namespace gransol::app;
namespace fs = std::filesystem;

int cmd_bench(bool json, const std::string& case_path, long timed_steps, const std::string& cache_dir, int max_threads, int repeat,
              bool even_split);
int cmd_materials_eval(const std::string& pair, const std::vector<double>& T, bool json, const std::string& interp);
int cmd_materials_list();
int attach_thermal(Simulation& sim);
namespace gransol::app {
int cmd_diagnose(const std::string& spec, const std::string& out, const std::string& obs, int jobs, const std::string& shard);
int cmd_diagnose_selfcheck(const std::string& spec, const std::string& out, int jobs, const std::string& shard, long draw_seed, long truth_seed0);
}  // coupling/ (returns 0 when the case has no thermal section)

static int cmd_info(const std::string& path, const std::vector<std::string>& sets) {
  Case c = load_case(path, sets);
  const double tR = case_rayleigh_time(c);
  const double n0 = estimate_particles(c);
  const double n = c.run.particles_estimate > 0 ? c.run.particles_estimate : n0;
  const long steps = long(std::llround(c.run.duration_s / c.run.dt_s));
  std::cout << "# resolved case: " << path << "\n" << c.text << "\n";
  std::cout << "# ---\n";
  std::cout << "particles (first fill, estimate): " << std::llround(n0) << "\n";
  if (c.run.particles_estimate > 0)
    std::cout << "particles held once steady (run.particles_estimate, used for the cost): " << std::llround(n)
              << (c.run.particles_estimate_source.empty() ? "" : " (" + c.run.particles_estimate_source + ")") << "\n";
  else if (std::any_of(c.inserts.begin(), c.inserts.end(), [](const InsertSpec& in) { return in.region.period > 0; }))
    std::cout << "note: the case inserts periodically and sets no run.particles_estimate, so the cost below counts the "
                 "first fill only and is a lower bound\n";
  std::cout << "Rayleigh time of the smallest particle: " << tR << " s\n";
  std::cout << "time step: " << c.run.dt_s << " s (" << 100 * c.run.dt_s / tR << "% of the Rayleigh time)\n";
  std::cout << "steps: " << steps << "\n";
  const double ps = n * double(steps);
  // The speed measured by `gransol bench` on one thread of this machine kind (docs/performance.md,
  // session 3: 7.65e6 particle-steps/s, the DEM alone; heat transfer adds to it).
  constexpr double kMeasuredRate = 7.65e6;
  std::cout << "cost: " << ps << " particle-steps; at " << kMeasuredRate
            << " particle-steps/s per core (gransol bench, 1 thread, docs/performance.md) about " << ps / kMeasuredRate / 3600
            << " core-hours\n";
  return 0;
}

// Columns of a CSV file with a header row, by name (m: the names wanted).
static std::map<std::string, std::vector<double>> read_csv_columns(const std::string& path, const std::vector<std::string>& names) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  { std::stringstream ss(line); std::string h; while (std::getline(ss, h, ',')) head.push_back(h); }
  std::map<std::string, int> idx;
  for (auto& n : names) {
    auto it = std::find(head.begin(), head.end(), n);
    if (it == head.end()) throw std::runtime_error(path + ":1: no column '" + n + "'");
    idx[n] = int(it - head.begin());
  }
  std::map<std::string, std::vector<double>> out;
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::vector<std::string> f;
    { std::stringstream ss(line); std::string v; while (std::getline(ss, v, ',')) f.push_back(v); }
    for (auto& [n, i] : idx) {
      if (i >= int(f.size())) throw std::runtime_error(path + ":" + std::to_string(lineno) + ": too few columns");
      out[n].push_back(std::strtod(f[size_t(i)].c_str(), nullptr));
    }
  }
  return out;
}

// A number in JSON text: `precision` significant digits, null for NaN and infinities.
static std::string json_number(double x, int precision) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream o;
  o << std::setprecision(precision) << x;
  return o.str();
}

// The steady mass flow of a finished (or checkpointed-and-stopped) run directory, recomputed from its
// mass_out.csv and timeseries.csv: the same figures as summary.json (analysis/mass_flow.hpp).
static int cmd_mass_flow(const std::string& dir, double scale, const analysis::SteadyCriteria& crit, double until) {
  auto out = read_csv_columns(dir + "/mass_out.csv", {"t_s", "mass_kg"});
  auto ts = read_csv_columns(dir + "/timeseries.csv", {"t_s", "mass_in_kg"});
  if (until > 0) {  // the run as if it had ended at `until` (runs of different lengths on a common window)
    for (auto* tab : {&out, &ts}) {
      std::map<std::string, std::vector<double>> cut;
      const auto& t = (*tab)["t_s"];
      for (auto& [k, col] : *tab)
        for (size_t i = 0; i < col.size(); ++i)
          if (t[i] <= until + 1e-9) cut[k].push_back(col[i]);
      *tab = cut;
    }
  }
  if (!(scale > 0)) {
    scale = 1;
    try {
      scale = load_case(dir + "/case.toml", {}).output.mass_flow_scale;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gransol mass-flow: the run's case does not load (%s); rates are of the modelled domain (scale 1)\n", e.what());
    }
  }
  const double t_end = ts["t_s"].empty() ? 0 : ts["t_s"].back();
  if (std::isfinite(crit.window_from_s) && !(crit.window_from_s >= 0 && crit.window_from_s + 3 * crit.bin_s <= t_end)) {
    std::fprintf(stderr, "gransol mass-flow: --from %g: the window must start at 0 s or later and leave at least three "
                 "%g s bins before the run's end, %g s (%s/timeseries.csv)\n", crit.window_from_s, crit.bin_s, t_end, dir.c_str());
    return 2;
  }
  const auto f = analysis::steady_mass_flow(out["t_s"], out["mass_kg"], ts["t_s"], ts["mass_in_kg"], t_end, crit);
  auto j = [](double x) { return json_number(x, 10); };
  std::cout << "{\"dir\": \"" << dir << "\", \"t_end_s\": " << j(t_end) << ", \"steady_bin_s\": " << j(crit.bin_s)
            << ", \"steady_band\": " << j(crit.band) << ", \"events\": " << f.events;
  if (std::isfinite(crit.window_from_s)) std::cout << ", \"window_given_from_s\": " << j(crit.window_from_s);
  for (auto& [key, val] : analysis::mass_flow_summary(f, scale)) std::cout << ", \"" << key << "\": " << j(val);
  std::cout << "}\n";
  return 0;
}

// Figure 2.12's free-surface velocity along the plane at given times, as JSON.
static int cmd_surface_velocity(const std::string& dir, const std::vector<double>& times, double x0, double x1,
                                const analysis::ObservableSettings& st) {
  if (!(x1 > x0) || !(st.section_m > 0)) throw std::invalid_argument("surface-velocity: need --to > --from and --section > 0");
  const auto run = analysis::load_run(dir, times, st.window_s);
  auto j = [](double x) { return json_number(x, 8); };
  std::vector<analysis::SurfaceProfile> profiles;  // all checked before anything is printed
  for (double t : times) {
    profiles.push_back(analysis::surface_velocity_profile(run, t, x0, x1, st));
    const auto& p = profiles.back();
    // (the nearest snapshot stands in when the window holds none: refuse one from elsewhere in the run)
    if (p.snapshot_t.empty() || std::fabs(p.snapshot_t[0] - t) > st.window_s + 1e-9)
      throw std::runtime_error(dir + ": no snapshot within " + j(st.window_s) + " s of t = " + j(t) + " s");
  }
  std::cout << "{\"dir\": \"" << dir << "\", \"section_m\": " << j(st.section_m) << ", \"window_s\": " << j(st.window_s)
            << ", \"profiles\": [";
  for (size_t k = 0; k < profiles.size(); ++k) {
    const auto& p = profiles[k];
    std::cout << (k ? ", " : "") << "{\"t_s\": " << j(p.t) << ", \"snapshot_t_s\": [";
    for (size_t i = 0; i < p.snapshot_t.size(); ++i) std::cout << (i ? ", " : "") << j(p.snapshot_t[i]);
    std::cout << "], \"x_m\": [";
    for (size_t i = 0; i < p.x.size(); ++i) std::cout << (i ? ", " : "") << j(p.x[i]);
    std::cout << "], \"v_m_s\": [";
    for (size_t i = 0; i < p.v.size(); ++i) std::cout << (i ? ", " : "") << j(p.v[i]);
    std::cout << "]}";
  }
  std::cout << "]}\n";
  return 0;
}

int main(int argc, char** argv) {
  CLI::App app{"gransol: DEM granular flow coupled to per-particle heat transfer"};
  app.require_subcommand(1);

  auto* run = app.add_subcommand("run", "run a case");
  std::string case_path, out_dir, restart;
  int threads = 0;
  std::vector<std::string> sets;
  bool overwrite = false, quiet = false, progress = false;
  double stop_after = -1;
  long check_contacts = 0;
  run->add_option("case", case_path, "case file (TOML)")->required();
  run->add_option("--out", out_dir, "output directory")->required();
  run->add_option("--threads", threads, "OpenMP threads (default: all cores)");
  run->add_option("--set", sets, "override a case key: section.key=value (TOML literal)");
  run->add_option("--restart", restart, "continue from a checkpoint file");
  run->add_flag("--overwrite", overwrite, "replace a run already in --out");
  run->add_flag("--quiet", quiet, "no progress line and no timing breakdown");
  run->add_flag("--progress", progress, "progress line even when stderr is not a terminal");
  run->add_option("--stop-after", stop_after, "wall-clock seconds after which to checkpoint and stop (testing)");
  run->add_option("--check-contacts", check_contacts,
                  "every N steps compare the Verlet lists' contacts with an O(n^2) brute-force search; stop at a mismatch (debugging)")
      ->check(CLI::NonNegativeNumber);

  auto* info = app.add_subcommand("info", "print the resolved case, particle estimate, Rayleigh time, dt and cost");
  info->add_option("case", case_path)->required();
  info->add_option("--set", sets);

  auto* bench = app.add_subcommand("bench", "benchmark the standard case (1 and 2 threads)");
  bool bjson = false;
  long bsteps = 10000;
  std::string bcase = std::string(GRANSOL_SOURCE_DIR) + "/cases/bench/standard.toml", bcache = "build/bench_cache";
  int bthreads = 2, brepeat = 1;
  bench->add_flag("--json", bjson, "print JSON");
  bench->add_option("--repeat", brepeat, "rounds of timed runs, thread counts alternated (medians reported)")->check(CLI::PositiveNumber);
  bench->add_option("--case", bcase, "benchmark case");
  bench->add_option("--steps", bsteps, "timed steps");
  bench->add_option("--cache", bcache, "directory for the settled-bed checkpoint");
  bench->add_option("--max-threads", bthreads, "largest thread count to time");
  bool beven = false;
  bench->add_flag("--even-split", beven,
                  "pin the threads' shares of the contact and particle loops even (a static schedule) instead of re-cutting them from "
                  "their measured times");

  auto* mats = app.add_subcommand("materials", "material library");
  mats->require_subcommand(1);
  auto* mlist = mats->add_subcommand("list", "name every material and pair");
  auto* meval = mats->add_subcommand("eval", "interpolated properties of a pair at temperatures");
  std::string pair, interp = "linear";
  std::vector<double> Ts;
  bool mjson = false;
  meval->add_option("--pair", pair, "A:B")->required();
  meval->add_option("--T", Ts, "temperatures in K (comma or space separated)")->required()->delimiter(',');
  meval->add_option("--interp", interp, "linear | pchip");
  meval->add_flag("--json", mjson);

  auto* plot = app.add_subcommand("plot", "draw the plots of a run directory (PNG)");
  std::string plot_dir;
  plot->add_option("dir", plot_dir)->required();

  auto* mflow = app.add_subcommand("mass-flow", "steady mass flow of a run directory (Eq. 3.11 trendline, t_s, inlet-outlet difference) as JSON");
  std::string mflow_dir;
  double mflow_scale = 0;
  mflow->add_option("dir", mflow_dir)->required();
  mflow->add_option("--scale", mflow_scale, "factor to the measured domain (default: the run's output.mass_flow_scale)");
  analysis::SteadyCriteria mflow_crit;
  double mflow_until = 0;
  mflow->add_option("--until", mflow_until, "treat the run as ended at this time, s (compare runs on a common window)");
  mflow->add_option("--bin", mflow_crit.bin_s, "steady test: outlet-rate bin width, s (default 0.04)");
  mflow->add_option("--band", mflow_crit.band, "steady test: every later bin within this fraction of the final-half mean (with --from: of the window's own mean) (default 0.15)");
  mflow->add_option("--from", mflow_crit.window_from_s, "fit window from this time, s, instead of the searched t_s (Appendix A.5.1's fixed windows); steady_found then says whether that window passes the band and trend test");
  mflow->add_option("--trend", mflow_crit.trend, "steady test: largest linear trend of the rate over the rest of the run (default 0.05)");

  auto* sprof = app.add_subcommand("surface-velocity", "free-surface velocity along the plane in sections at given times (Figure 2.12) as JSON");
  std::string sprof_dir;
  std::vector<double> sprof_times;
  // Default window: Table 2.1's PIV region in the hopper case's frame (L_stb = 103.8 mm past the gate,
  // L_PIV = 100 mm), which Figure 2.12 draws as L_p = 180-280 mm (docs/cases/hopper.md).
  double sprof_x0 = 0.1038, sprof_x1 = 0.2038;
  analysis::ObservableSettings sprof_st;
  sprof_st.window_s = 0.011;
  sprof->add_option("dir", sprof_dir)->required();
  sprof->add_option("--times", sprof_times, "times, s (Figure 2.12: 2.38 2.75 5)")->required();
  sprof->add_option("--from", sprof_x0, "first section's start along x, m (default 0.1038: Table 2.1's PIV window past the hopper gate)");
  sprof->add_option("--to", sprof_x1, "last section's end along x, m (default 0.2038; Figure 2.12 draws the window as L_p = x + 0.0762)");
  sprof->add_option("--section", sprof_st.section_m, "section length, m (default 0.005, Appendix A.4)");
  std::string sprof_up = "z";
  sprof->add_option("--up", sprof_up, "the plane normal: z (incline_deg cases, cases/hopper; default) or y (the Chapter 3 cases)")
      ->check(CLI::IsMember({"y", "z"}));
  sprof->add_option("--window", sprof_st.window_s, "average the snapshots within +- this of each time, s (default 0.011: t - dt, t, t + dt at 0.01 s snapshots)");

  auto* diag = app.add_subcommand("diagnose", "locate a model-measurement gap and rank the unmodelled effects that explain it");
  std::string dspec, dout, dobs, dshard;
  int djobs = 2;
  diag->add_option("spec", dspec, "diagnosis spec (TOML, see cases/diagnosis/diagnose.toml)");
  diag->add_option("--out", dout, "output directory (runs are reused from it)");
  diag->add_option("--observations", dobs, "observation file (CSV or HDF5), instead of the spec's");
  diag->add_option("--jobs", djobs, "runs at a time on this machine (one thread each)");
  diag->add_option("--shard", dshard, "i/n: run only this share of the runs (cluster job arrays); merge by running without it");
  auto* selfcheck = diag->add_subcommand("selfcheck", "blind trials on synthetic observations with a withheld effect");
  std::string sspec, sout, sshard;
  int sjobs = 2;
  selfcheck->add_option("spec", sspec)->required();
  selfcheck->add_option("--out", sout)->required();
  selfcheck->add_option("--jobs", sjobs);
  selfcheck->add_option("--shard", sshard);
  long sdraw = -1, struth = -1;
  selfcheck->add_option("--draw-seed", sdraw, "seed of the strength and noise draws (default: the spec's)");
  selfcheck->add_option("--truth-seed0", struth, "first seed of the synthetic measurements (default: the spec's)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run) {
      Case c = load_case(case_path, sets);
      RunOptions o;
      o.out_dir = out_dir;
      o.threads = threads;
      o.overwrite = overwrite;
      o.quiet = quiet;
      o.progress = progress;
      o.restart = restart;
      o.stop_after_s = stop_after;
      o.check_contacts_every = check_contacts;
      Simulation sim(std::move(c), o);
      sim.attach_module = [](Simulation& s) { attach_thermal(s); };
      const int code = sim.run();
      if (check_contacts > 0)
        std::cerr << "--check-contacts: " << sim.contact_checks_passed() << " checks, the Verlet lists' contacts equal brute force at each\n";
      if (code == 0 && !quiet) std::cerr << "results in " << out_dir << " (summary.json, timeseries.csv, particles.xdmf)\n";
      return code;
    }
    if (*info) return cmd_info(case_path, sets);
    if (*selfcheck) return cmd_diagnose_selfcheck(sspec, sout, sjobs, sshard, sdraw, struth);
    if (*diag) {
      if (dspec.empty() || dout.empty()) { std::cerr << "gransol diagnose: SPEC and --out are required\n"; return 2; }
      return cmd_diagnose(dspec, dout, dobs, djobs, dshard);
    }
    if (*sprof) {
      sprof_st.up_axis = sprof_up == "y" ? 1 : 2;
      return cmd_surface_velocity(sprof_dir, sprof_times, sprof_x0, sprof_x1, sprof_st);
    }
    if (*mflow) return cmd_mass_flow(mflow_dir, mflow_scale, mflow_crit, mflow_until);
    if (*bench) return cmd_bench(bjson, bcase, bsteps, bcache, bthreads, brepeat, beven);
    if (*mlist) return cmd_materials_list();
    if (*meval) return cmd_materials_eval(pair, Ts, mjson, interp);
    if (*plot) {
      const std::string script = std::string(GRANSOL_SOURCE_DIR) + "/scripts/plot_run.py";
      const std::string cmd = "/usr/bin/python3 '" + script + "' '" + plot_dir + "'";
      return std::system(cmd.c_str()) == 0 ? 0 : 1;
    }
  } catch (const CaseError& e) {
    std::cerr << "gransol: error: " << e.what() << "\n";
    return 2;
  } catch (const analysis::ObservationError& e) {
    std::cerr << "gransol: error: " << e.what() << "\n";
    return 2;
  } catch (const materials::TableError& e) {
    std::cerr << "gransol: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gransol: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
