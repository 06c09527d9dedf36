#pragma once
// A run of a case: the DEM system, its insertion schedules, an optional thermal coupling, and the
// files a run writes (time series, snapshots + XDMF, checkpoints, summary.json).
#include "case.hpp"
#include "dem/insertion.hpp"
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace gransol::app {

// A module that advances with the flow at the end of each step (thermal coupling).
struct StepModule {
  virtual ~StepModule() = default;
  virtual void after_step(dem::DemSystem& sys) = 0;
  virtual void add_timeseries(std::map<std::string, double>& row) const = 0;
  virtual void add_summary(std::map<std::string, double>& s) const = 0;
  // Scalar state (accumulated heat by path) saved in checkpoints; per-particle fields live in Particles::extra.
  virtual std::map<std::string, double> state() const = 0;
  virtual void restore_state(const std::map<std::string, double>& s) = 0;
  virtual double seconds() const = 0;  // time spent, for the timing breakdown
};

struct RunOptions {
  std::string out_dir;
  int threads = 0;          // 0: all cores
  bool overwrite = false;
  bool quiet = false;
  bool progress = false;    // force the progress line when stdout is not a terminal
  std::string restart;      // checkpoint to continue from
  double stop_after_s = -1; // wall-clock: stop with a checkpoint after this (tests)
  // Every this many steps, compare the contact set of the Verlet lists with an O(n^2) brute-force
  // search over all particle pairs (minimum image) and stop with an error at the first mismatch;
  // 0: never. A debugging check of the list logic on a real case (the unit tests do it on boxes).
  long check_contacts_every = 0;
};

class Simulation {
public:
  Simulation(Case c, RunOptions o);
  ~Simulation();
  // Runs to the case's duration; returns the exit code (0 done, 3 interrupted by a signal, 4 unstable).
  int run();
  dem::DemSystem& system() { return *sys_; }
  const Case& the_case() const { return case_; }
  long contact_checks_passed() const { return contact_checks_; }
  // Checkpoint I/O
  void write_checkpoint(const std::string& path);
  void read_checkpoint(const std::string& path);
  std::vector<std::map<std::string, double>> timeseries;
  std::unique_ptr<StepModule> module;  // thermal, when the case asks for it
  std::function<void(Simulation&)> attach_module;  // set by the caller before run()

  static std::atomic<int> signal_received;

private:
  void prepare_output_dir();
  // The warm start of RunSpec::initial_state_file: particles and contact history from a checkpoint,
  // with this case's temperature and compliances, at t = 0.
  void load_initial_state(const std::string& path);
  std::pair<double, double> mass_in_out() const;  // kg inserted, kg out through outlets
  void record_timeseries();
  void write_snapshot();
  void write_outputs(bool final_state, const std::string& status);
  void progress_line(double wall);
  std::string metadata_json() const;

  Case case_;
  RunOptions opt_;
  std::unique_ptr<dem::DemSystem> sys_;
  std::vector<std::unique_ptr<dem::InsertionSchedule>> inserts_;
  long next_ts_step_ = 0, next_snap_step_ = -1, next_ckpt_step_ = -1;
  long ts_every_ = 1, snap_every_ = 0, ckpt_every_ = 0;
  int snapshot_index_ = 0;
  std::vector<double> snapshot_times_;
  std::string start_time_;
  double wall_elapsed_ = 0, output_seconds_ = 0;
  long contact_checks_ = 0;  // brute-force contact-set checks passed (RunOptions::check_contacts_every)
  int threads_ = 1;
};

std::string git_revision();
std::string library_versions();
std::string iso_now();

}  // namespace gransol::app
