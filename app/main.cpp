// gransol: the command-line program. Subcommands: run, info, bench, materials, plot.
#include "case.hpp"
#include "simulation.hpp"
#include "materials/library.hpp"
#include "analysis/observations.hpp"
#include <CLI/CLI.hpp>
#include <omp.h>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#ifndef GRANSOL_SOURCE_DIR
#define GRANSOL_SOURCE_DIR "."
#endif

using namespace gransol;
using namespace gransol::app;
namespace fs = std::filesystem;

int cmd_bench(bool json, const std::string& case_path, long timed_steps, const std::string& cache_dir, int max_threads);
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
  const double n = estimate_particles(c);
  const long steps = long(std::llround(c.run.duration_s / c.run.dt_s));
  std::cout << "# resolved case: " << path << "\n" << c.text << "\n";
  std::cout << "# ---\n";
  std::cout << "particles (first fill, estimate): " << std::llround(n) << "\n";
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

int main(int argc, char** argv) {
  CLI::App app{"gransol: DEM granular flow coupled to per-particle heat transfer"};
  app.require_subcommand(1);

  auto* run = app.add_subcommand("run", "run a case");
  std::string case_path, out_dir, restart;
  int threads = 0;
  std::vector<std::string> sets;
  bool overwrite = false, quiet = false, progress = false;
  double stop_after = -1;
  run->add_option("case", case_path, "case file (TOML)")->required();
  run->add_option("--out", out_dir, "output directory")->required();
  run->add_option("--threads", threads, "OpenMP threads (default: all cores)");
  run->add_option("--set", sets, "override a case key: section.key=value (TOML literal)");
  run->add_option("--restart", restart, "continue from a checkpoint file");
  run->add_flag("--overwrite", overwrite, "replace a run already in --out");
  run->add_flag("--quiet", quiet, "no progress line and no timing breakdown");
  run->add_flag("--progress", progress, "progress line even when stderr is not a terminal");
  run->add_option("--stop-after", stop_after, "wall-clock seconds after which to checkpoint and stop (testing)");

  auto* info = app.add_subcommand("info", "print the resolved case, particle estimate, Rayleigh time, dt and cost");
  info->add_option("case", case_path)->required();
  info->add_option("--set", sets);

  auto* bench = app.add_subcommand("bench", "benchmark the standard case (1 and 2 threads)");
  bool bjson = false;
  long bsteps = 10000;
  std::string bcase = std::string(GRANSOL_SOURCE_DIR) + "/cases/bench/standard.toml", bcache = "build/bench_cache";
  int bthreads = 2;
  bench->add_flag("--json", bjson, "print JSON");
  bench->add_option("--case", bcase, "benchmark case");
  bench->add_option("--steps", bsteps, "timed steps");
  bench->add_option("--cache", bcache, "directory for the settled-bed checkpoint");
  bench->add_option("--max-threads", bthreads, "largest thread count to time");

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
      Simulation sim(std::move(c), o);
      sim.attach_module = [](Simulation& s) { attach_thermal(s); };
      const int code = sim.run();
      if (code == 0 && !quiet) std::cerr << "results in " << out_dir << " (summary.json, timeseries.csv, particles.xdmf)\n";
      return code;
    }
    if (*info) return cmd_info(case_path, sets);
    if (*selfcheck) return cmd_diagnose_selfcheck(sspec, sout, sjobs, sshard, sdraw, struth);
    if (*diag) {
      if (dspec.empty() || dout.empty()) { std::cerr << "gransol diagnose: SPEC and --out are required\n"; return 2; }
      return cmd_diagnose(dspec, dout, dobs, djobs, dshard);
    }
    if (*bench) return cmd_bench(bjson, bcase, bsteps, bcache, bthreads);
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
