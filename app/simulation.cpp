#include "simulation.hpp"
#include "analysis/mass_flow.hpp"
#include "io/hdf5_io.hpp"
#include <Eigen/Core>
#include <sundials/sundials_config.h>
#include <omp.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <sstream>

#include "git_revision.hpp"  // GRANSOL_GIT_REV, generated at build time (cmake/git_revision.cmake)

namespace gransol::app {

namespace fs = std::filesystem;
using namespace gransol::dem;

std::atomic<int> Simulation::signal_received{0};
static void on_signal(int s) { Simulation::signal_received = s; }

std::string git_revision() { return GRANSOL_GIT_REV; }
std::string library_versions() {
  std::ostringstream os;
  os << "Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << "; SUNDIALS "
     << SUNDIALS_VERSION << "; HDF5 " << io::hdf5_version();
  return os.str();
}
std::string iso_now() {
  std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

static std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if ((unsigned char)c < 0x20) { char b[8]; std::snprintf(b, sizeof b, "\\u%04x", c); o += b; }
        else o += c;
    }
  }
  return o;
}
static std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream os;
  os << std::setprecision(17) << x;
  return os.str();
}

// Writes text to path via a temporary file and a rename.
static void write_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    f << text;
  }
  fs::rename(tmp, path);
}

Simulation::Simulation(Case c, RunOptions o) : case_(std::move(c)), opt_(std::move(o)) {
  threads_ = opt_.threads > 0 ? opt_.threads : omp_get_num_procs();
  omp_set_num_threads(threads_);
  sys_ = std::make_unique<DemSystem>(build_system(case_));
  uint64_t k = 0;
  for (auto& in : case_.inserts)
    inserts_.push_back(std::make_unique<InsertionSchedule>(in.region, in.dist, case_.run.seed * 1000003ULL + (k++)));
  const double dt = case_.run.dt_s;
  ts_every_ = std::max(1L, long(std::llround(case_.output.timeseries_interval_s / dt)));
  snap_every_ = case_.output.snapshot_interval_s > 0 ? std::max(1L, long(std::llround(case_.output.snapshot_interval_s / dt))) : 0;
  ckpt_every_ = case_.output.checkpoint_interval_s > 0 ? std::max(1L, long(std::llround(case_.output.checkpoint_interval_s / dt))) : 0;
}
Simulation::~Simulation() = default;

void Simulation::prepare_output_dir() {
  if (opt_.out_dir.empty()) throw CaseError("no output directory (--out DIR)");
  fs::path d(opt_.out_dir);
  if (fs::exists(d / "summary.json") || fs::exists(d / "run.json") || fs::exists(d / "timeseries.csv")) {
    if (!opt_.overwrite && opt_.restart.empty())
      throw CaseError(opt_.out_dir + ": already holds a run; pass --overwrite to replace it");
  }
  if (opt_.overwrite && opt_.restart.empty()) {
    // Replace the earlier run: remove gransol's own files only, so no stale snapshot or checkpoint
    // of a longer earlier run is mistaken for part of this one.
    for (const char* f : {"summary.json", "run.json", "diagnostic.json", "timeseries.csv", "timeseries.h5", "mass_out.csv",
                          "particles.xdmf", "walls.vtk", "case.toml", "maps.h5", "heated_report.json", "run.previous_attempt.json",
                          "diagnostic.previous_attempt.json"})
      fs::remove(d / f);
    for (const char* sub : {"snapshots", "checkpoints", "plots"}) fs::remove_all(d / sub);
  }
  fs::create_directories(d / "snapshots");
  fs::create_directories(d / "checkpoints");
}

std::pair<double, double> Simulation::mass_in_out() const {
  double min = 0, mout = 0;
  for (auto& s : inserts_) min += s->inserted_mass;
  for (auto& e : sys_->outlet_events) mout += e.mass;
  return {min, mout};
}

void Simulation::record_timeseries() {
  std::map<std::string, double> row;
  const auto [min, mout] = mass_in_out();
  row["t_s"] = sys_->time;
  row["step"] = double(sys_->step_count);
  row["particles"] = double(sys_->particles_in_flow());
  row["mass_out_kg"] = mout;
  row["mass_in_kg"] = min;
  row["kinetic_energy_J"] = sys_->kinetic_energy();
  row["rotational_energy_J"] = sys_->rotational_energy();
  row["contacts"] = double(sys_->contact_count());
  row["max_overlap_ratio"] = sys_->max_overlap_ratio();
  if (module) module->add_timeseries(row);
  timeseries.push_back(row);
}

static void write_xdmf(const std::string& dir, const std::vector<double>& times, const std::vector<size_t>& counts,
                       bool thermal) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n  <Grid Name=\"particles\" GridType=\"Collection\" "
       "CollectionType=\"Temporal\">\n";
  for (size_t k = 0; k < times.size(); ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "snapshots/snap_%06zu.h5", k);
    const size_t n = counts[k];
    x << "   <Grid Name=\"step" << k << "\" GridType=\"Uniform\">\n    <Time Value=\"" << num(times[k]) << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\">\n     <DataItem Dimensions=\"" << n << " 3\" Format=\"HDF\" NumberType=\"Float\" "
         "Precision=\"8\">" << name << ":/position</DataItem>\n    </Geometry>\n";
    auto scalar = [&](const char* a, const char* ds, const char* type, int prec) {
      x << "    <Attribute Name=\"" << a << "\" AttributeType=\"Scalar\" Center=\"Node\">\n     <DataItem Dimensions=\"" << n
        << "\" Format=\"HDF\" NumberType=\"" << type << "\" Precision=\"" << prec << "\">" << name << ":/" << ds
        << "</DataItem>\n    </Attribute>\n";
    };
    auto vector = [&](const char* a, const char* ds) {
      x << "    <Attribute Name=\"" << a << "\" AttributeType=\"Vector\" Center=\"Node\">\n     <DataItem Dimensions=\"" << n
        << " 3\" Format=\"HDF\" NumberType=\"Float\" Precision=\"8\">" << name << ":/" << ds << "</DataItem>\n    </Attribute>\n";
    };
    scalar("id", "id", "Int", 8);
    scalar("type", "type", "Int", 4);
    scalar("radius", "radius", "Float", 8);
    scalar("mass", "mass", "Float", 8);
    vector("velocity", "velocity");
    vector("angular_velocity", "angular_velocity");
    scalar("temperature", "temperature", "Float", 8);
    if (thermal) scalar("heat_flow", "heat_flow", "Float", 8);
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_atomic(dir + "/particles.xdmf", x.str());
}

static std::vector<size_t> g_snapshot_counts;

void Simulation::write_snapshot() {
  auto t0 = std::chrono::steady_clock::now();
  char name[64];
  std::snprintf(name, sizeof name, "snap_%06d.h5", snapshot_index_);
  auto f = io::H5File::create(opt_.out_dir + "/snapshots/" + name);
  // The particles in the flow: one past an outlet that awaits deletion
  // (contact.outlet_delete_within_steps) is in mass_out.csv already, not in the snapshot.
  auto& p = sys_->p;
  std::vector<size_t> keep;
  keep.reserve(p.n_local);
  for (size_t i = 0; i < p.n_local; ++i)
    if (!sys_->crossed(i)) keep.push_back(i);
  const size_t n = keep.size();
  auto pick = [&](const auto& v) {
    std::vector<std::decay_t<decltype(v[0])>> out(n);
    for (size_t k = 0; k < n; ++k) out[k] = v[keep[k]];
    return out;
  };
  f.write("id", pick(p.id));
  f.write("type", pick(p.material));
  f.write("radius", pick(p.radius));
  f.write("mass", pick(p.mass));
  f.write("position", pick(p.pos));
  f.write("velocity", pick(p.vel));
  f.write("angular_velocity", pick(p.omega));
  f.write("temperature", pick(p.temperature));
  for (auto& [k, v] : p.extra) f.write(k, pick(v));
  f.attr("time_s", sys_->time);
  f.attr("step", double(sys_->step_count));
  f.attr("metadata", metadata_json());
  f.commit();
  snapshot_times_.push_back(sys_->time);
  g_snapshot_counts.resize(snapshot_times_.size());
  g_snapshot_counts.back() = n;
  write_xdmf(opt_.out_dir, snapshot_times_, g_snapshot_counts, p.extra.count("heat_flow") != 0);
  ++snapshot_index_;
  output_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string Simulation::metadata_json() const {
  std::ostringstream m;
  m << "{\"case_file\": \"" << json_escape(case_.file) << "\", \"seed\": " << case_.run.seed << ", \"threads\": " << threads_
    << ", \"git_revision\": \"" << git_revision() << "\", \"libraries\": \"" << json_escape(library_versions())
    << "\", \"start_time\": \"" << start_time_ << "\", \"end_time\": \"" << iso_now() << "\", \"case_text\": \""
    << json_escape(case_.text) << "\""
    // The rolling-friction forms as resolved (defaults included; docs/contact_models.md): runs before
    // session 20 had no such key and used "shear_plane" and "ai".
    << ", \"cdt_normalisation\": \"" << cdt_normalisation_name(case_.dem.cdt_normalisation)
    << "\", \"epsd2_stiffness\": \"" << epsd2_stiffness_name(case_.dem.epsd2_stiffness) << "\"}";
  return m.str();
}

// Walls as a triangle mesh ParaView opens (legacy VTK polydata).
static void write_walls_vtk(const std::string& path, const std::vector<WallElement>& walls, const Vec3& lo, const Vec3& hi) {
  std::vector<Vec3> pts;
  std::vector<std::vector<int>> polys;
  for (auto& w : walls) {
    std::vector<Vec3> vs = w.vertices;
    if (w.infinite) {
      // Clip the infinite plane to the domain box as a quad for display.
      Vec3 a = std::fabs(w.normal.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
      Vec3 u = cross(w.normal, a);
      u = u / norm(u);
      Vec3 v = cross(w.normal, u);
      const double L = norm(hi - lo);
      vs = {w.origin - u * L - v * L, w.origin + u * L - v * L, w.origin + u * L + v * L, w.origin - u * L + v * L};
    }
    std::vector<int> idx;
    for (auto& q : vs) { idx.push_back(int(pts.size())); pts.push_back(q); }
    polys.push_back(idx);
  }
  std::ostringstream o;
  o << "# vtk DataFile Version 3.0\ngransol walls\nASCII\nDATASET POLYDATA\nPOINTS " << pts.size() << " double\n";
  for (auto& q : pts) o << num(q.x) << " " << num(q.y) << " " << num(q.z) << "\n";
  size_t sz = 0;
  for (auto& pl : polys) sz += pl.size() + 1;
  o << "POLYGONS " << polys.size() << " " << sz << "\n";
  for (auto& pl : polys) {
    o << pl.size();
    for (int i : pl) o << " " << i;
    o << "\n";
  }
  write_atomic(path, o.str());
}

void Simulation::write_checkpoint(const std::string& path) {
  auto t0 = std::chrono::steady_clock::now();
  auto f = io::H5File::create(path);
  auto& p = sys_->p;
  const size_t n = p.n_local;
  auto cut = [n](const auto& v) { return std::vector<typename std::decay_t<decltype(v)>::value_type>(v.begin(), v.begin() + n); };
  f.write("id", cut(p.id));
  f.write("material", cut(p.material));
  f.write("radius", cut(p.radius));
  f.write("mass", cut(p.mass));
  f.write("inv_mass", cut(p.inv_mass));
  f.write("inv_inertia", cut(p.inv_inertia));
  f.write("position", cut(p.pos));
  f.write("velocity", cut(p.vel));
  f.write("angular_velocity", cut(p.omega));
  f.write("force", cut(p.force));
  f.write("torque", cut(p.torque));
  f.write("temperature", cut(p.temperature));
  f.write("compl_n", cut(p.compl_n));
  f.write("compl_t", cut(p.compl_t));
  f.write("pos_at_build", cut(p.pos_at_build));
  std::string extra_names;
  for (auto& [k, v] : p.extra) { f.write("extra/" + k, cut(v)); extra_names += k + "\n"; }
  f.write_string("extra_names", extra_names);
  auto hist = [&](const std::string& g, const std::vector<DemSystem::HistoryRecord>& h) {
    std::vector<int64_t> a, b;
    std::vector<Vec3> s, r;
    for (auto& x : h) { a.push_back(x.a); b.push_back(x.b); s.push_back(x.shear); r.push_back(x.roll); }
    f.write(g + "/a", a); f.write(g + "/b", b); f.write(g + "/shear", s); f.write(g + "/roll", r);
  };
  hist("pair_history", sys_->pair_history());
  hist("wall_history", sys_->wall_history());
  // Outlet events
  {
    std::vector<double> t, m, T; std::vector<int64_t> id; std::vector<int32_t> o; std::vector<Vec3> x, v;
    std::vector<int32_t> mat;
    for (auto& e : sys_->outlet_events) { t.push_back(e.t); m.push_back(e.mass); T.push_back(e.temperature); id.push_back(e.id); o.push_back(e.outlet); x.push_back(e.pos); v.push_back(e.vel); mat.push_back(e.material); }
    f.write("outlet/material", mat);
    f.write("outlet/t", t); f.write("outlet/mass", m); f.write("outlet/temperature", T); f.write("outlet/id", id); f.write("outlet/outlet", o);
    f.write("outlet/pos", x); f.write("outlet/vel", v);
  }
  // Insertion schedules: RNG state, size-sampler state, next time, counters.
  for (size_t k = 0; k < inserts_.size(); ++k) {
    std::ostringstream rs;
    rs << inserts_[k]->rng;
    const std::string g = "insert/" + std::to_string(k);
    f.write_string(g + "/rng", rs.str());
    f.write(g + "/state", std::vector<double>{inserts_[k]->next_time, double(inserts_[k]->inserted), inserts_[k]->inserted_mass});
    f.write(g + "/sampler", inserts_[k]->sampler.state());
  }
  // Time series so far
  std::string cols;
  if (!timeseries.empty()) {
    for (auto& [k, _] : timeseries.front()) cols += k + "\n";
    for (auto& [k, _] : timeseries.front()) {
      std::vector<double> col;
      for (auto& r : timeseries) col.push_back(r.count(k) ? r.at(k) : NAN);
      f.write("timeseries/" + k, col);
    }
  }
  f.write_string("timeseries_columns", cols);
  std::vector<double> snap(snapshot_times_);
  f.write("snapshot_times", snap);
  std::vector<int64_t> snapn(g_snapshot_counts.begin(), g_snapshot_counts.end());
  f.write("snapshot_counts", snapn);
  if (module) {
    std::string names;
    std::vector<double> vals;
    for (auto& [k, v] : module->state()) { names += k + "\n"; vals.push_back(v); }
    f.write_string("module_state_names", names);
    f.write("module_state", vals);
  }
  // A checkpoint taken right after an insertion or an outlet removal must make the restarted run
  // rebuild at its next step exactly as the uninterrupted one does.
  std::vector<int32_t> rem(n, 0);
  for (size_t i = 0; i < n && i < sys_->removed.size(); ++i) rem[i] = sys_->removed[i];
  f.write("removed", rem);
  f.attr("rebuild_pending", sys_->lists_valid() ? 0.0 : 1.0);
  f.attr("pending_removal_step", double(sys_->pending_removal_step()));
  f.attr("time_s", sys_->time);
  f.attr("step", double(sys_->step_count));
  f.attr("rebuilds", double(sys_->rebuilds));
  f.attr("next_id", double(sys_->next_id()));
  f.attr("next_ts_step", double(next_ts_step_));
  f.attr("next_snap_step", double(next_snap_step_));
  f.attr("next_ckpt_step", double(next_ckpt_step_));
  f.attr("snapshot_index", double(snapshot_index_));
  f.attr("case_text", case_.text);
  // What a warm start (RunSpec::initial_state_file) needs to map the particles onto another case.
  std::string mat_names;
  for (auto& m : case_.material_names) mat_names += m + "\n";
  f.write_string("material_names", mat_names);
  f.attr("wall_elements", double(sys_->walls.size()));
  f.attr("metadata", metadata_json());
  f.commit();
  output_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A checkpoint's contact history (pair_history or wall_history): keys a, b, shear spring, rolling torque.
static std::vector<DemSystem::HistoryRecord> read_history(const io::H5File& f, const std::string& g) {
  std::vector<DemSystem::HistoryRecord> h;
  auto a = f.read_int64(g + "/a"), b = f.read_int64(g + "/b");
  auto s = f.read_vec3(g + "/shear"), r = f.read_vec3(g + "/roll");
  for (size_t i = 0; i < a.size(); ++i) h.push_back({a[i], b[i], s[i], r[i]});
  return h;
}

static std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream ss(s);
  std::string l;
  while (std::getline(ss, l)) if (!l.empty()) out.push_back(l);
  return out;
}

void Simulation::read_checkpoint(const std::string& path) {
  auto f = io::H5File::open_read(path);
  auto& p = sys_->p;
  auto ids = f.read_int64("id");
  const size_t n = ids.size();
  p.resize(0);
  p.extra.clear();
  for (auto& k : split_lines(f.read_string("extra_names"))) p.extra[k] = {};
  p.resize(n);
  p.n_local = n;
  p.id = ids;
  p.material = f.read_int32("material");
  p.radius = f.read_doubles("radius");
  p.mass = f.read_doubles("mass");
  p.inv_mass = f.read_doubles("inv_mass");
  p.inv_inertia = f.read_doubles("inv_inertia");
  p.pos = f.read_vec3("position");
  p.vel = f.read_vec3("velocity");
  p.omega = f.read_vec3("angular_velocity");
  p.force = f.read_vec3("force");
  p.torque = f.read_vec3("torque");
  p.temperature = f.read_doubles("temperature");
  p.compl_n = f.read_doubles("compl_n");
  p.compl_t = f.read_doubles("compl_t");
  p.pos_at_build = f.read_vec3("pos_at_build");
  for (auto& [k, v] : p.extra) v = f.read_doubles("extra/" + k);
  sys_->removed.assign(n, 0);
  auto hist = [&](const std::string& g) { return read_history(f, g); };
  sys_->time = f.read_attr_double("time_s");
  sys_->step_count = long(f.read_attr_double("step"));
  sys_->rebuilds = long(f.read_attr_double("rebuilds"));
  sys_->set_next_id(int64_t(f.read_attr_double("next_id")));
  sys_->restore_lists(hist("pair_history"), hist("wall_history"));
  if (f.exists("removed")) {
    auto rem = f.read_int32("removed");
    for (size_t i = 0; i < n && i < rem.size(); ++i) sys_->removed[i] = char(rem[i]);
  }
  if (f.exists("removed") && f.read_attr_double("rebuild_pending") > 0) sys_->request_rebuild();
  if (f.has_attr("pending_removal_step")) sys_->set_pending_removal_step(long(f.read_attr_double("pending_removal_step")));
  {
    auto t = f.read_doubles("outlet/t"), m = f.read_doubles("outlet/mass"), T = f.exists("outlet/temperature") ? f.read_doubles("outlet/temperature") : std::vector<double>(f.read_doubles("outlet/t").size(), 0.0);
    auto id = f.read_int64("outlet/id");
    auto o = f.read_int32("outlet/outlet");
    auto x = f.read_vec3("outlet/pos"), v = f.read_vec3("outlet/vel");
    // Checkpoints before the material was recorded: the first particle material of the case.
    std::vector<int32_t> mat = f.exists("outlet/material") ? f.read_int32("outlet/material")
                                                           : std::vector<int32_t>(t.size(), case_.inserts.empty() ? 0 : case_.inserts[0].region.material);
    sys_->outlet_events.clear();
    for (size_t i = 0; i < t.size(); ++i) sys_->outlet_events.push_back({t[i], id[i], m[i], x[i], v[i], o[i], T[i], mat[i]});
  }
  for (size_t k = 0; k < inserts_.size(); ++k) {
    const std::string g = "insert/" + std::to_string(k);
    std::istringstream rs(f.read_string(g + "/rng"));
    rs >> inserts_[k]->rng;
    auto st = f.read_doubles(g + "/state");
    inserts_[k]->next_time = st[0];
    inserts_[k]->inserted = size_t(st[1]);
    inserts_[k]->inserted_mass = st[2];
    inserts_[k]->sampler.set_state(f.read_doubles(g + "/sampler"));
  }
  timeseries.clear();
  auto cols = split_lines(f.read_string("timeseries_columns"));
  if (!cols.empty()) {
    std::map<std::string, std::vector<double>> c;
    for (auto& k : cols) c[k] = f.read_doubles("timeseries/" + k);
    const size_t rows = c.begin()->second.size();
    for (size_t r = 0; r < rows; ++r) {
      std::map<std::string, double> row;
      for (auto& [k, v] : c) row[k] = v[r];
      timeseries.push_back(row);
    }
  }
  snapshot_times_ = f.read_doubles("snapshot_times");
  auto sc = f.read_int64("snapshot_counts");
  g_snapshot_counts.assign(sc.begin(), sc.end());
  if (module && f.exists("module_state")) {
    auto names = split_lines(f.read_string("module_state_names"));
    auto vals = f.read_doubles("module_state");
    std::map<std::string, double> st;
    for (size_t i = 0; i < names.size(); ++i) st[names[i]] = vals[i];
    module->restore_state(st);
  }
  next_ts_step_ = long(f.read_attr_double("next_ts_step"));
  next_snap_step_ = long(f.read_attr_double("next_snap_step"));
  next_ckpt_step_ = long(f.read_attr_double("next_ckpt_step"));
  snapshot_index_ = int(f.read_attr_double("snapshot_index"));
}

void Simulation::progress_line(double wall) {
  const double T = case_.run.duration_s;
  const double frac = std::min(1.0, sys_->time / T);
  const double sps = sys_->step_count / std::max(wall, 1e-9);
  const double pps = sps * double(sys_->p.n_local);
  const double eta = frac > 0 ? wall * (1 - frac) / frac : 0;
  std::fprintf(stderr, "t = %.4g s (%5.1f%%)  %.3g steps/s  %.3g particle-steps/s  ETA %.0f s  N = %zu  contacts = %zu  max overlap = %.2f%% R\n",
               sys_->time, 100 * frac, sps, pps, eta, sys_->p.n_local, sys_->contact_count(), 100 * sys_->max_overlap_ratio());
}

void Simulation::write_outputs(bool final_state, const std::string& status) {
  auto t0 = std::chrono::steady_clock::now();
  const std::string d = opt_.out_dir;
  // Time series: CSV and HDF5
  if (!timeseries.empty()) {
    std::ostringstream csv;
    bool first = true;
    for (auto& [k, _] : timeseries.front()) { csv << (first ? "" : ",") << k; first = false; }
    csv << "\n";
    for (auto& r : timeseries) {
      first = true;
      for (auto& [k, _] : timeseries.front()) { csv << (first ? "" : ",") << num(r.count(k) ? r.at(k) : NAN); first = false; }
      csv << "\n";
    }
    write_atomic(d + "/timeseries.csv", csv.str());
    auto f = io::H5File::create(d + "/timeseries.h5");
    for (auto& [k, _] : timeseries.front()) {
      std::vector<double> col;
      for (auto& r : timeseries) col.push_back(r.count(k) ? r.at(k) : NAN);
      f.write(k, col);
    }
    f.attr("metadata", metadata_json());
    f.commit();
  }
  // Mass-out events (the mass-out curve of Eq. 3.11)
  {
    std::ostringstream csv;
    csv << "t_s,id,mass_kg,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,outlet,temperature_K\n";
    for (auto& e : sys_->outlet_events)
      csv << num(e.t) << "," << e.id << "," << num(e.mass) << "," << num(e.pos.x) << "," << num(e.pos.y) << "," << num(e.pos.z)
          << "," << num(e.vel.x) << "," << num(e.vel.y) << "," << num(e.vel.z) << "," << e.outlet << "," << num(e.temperature) << "\n";
    write_atomic(d + "/mass_out.csv", csv.str());
  }
  write_walls_vtk(d + "/walls.vtk", sys_->walls, case_.dem.box_lo, case_.dem.box_hi);
  write_atomic(d + "/case.toml", case_.text);
  // Summary: observables of a completed run only; an unstable or interrupted run says so instead.
  std::map<std::string, double> s;
  const auto [min, mout] = mass_in_out();
  s["t_end_s"] = sys_->time;
  s["steps"] = double(sys_->step_count);
  s["particles_end"] = double(sys_->particles_in_flow());
  s["mass_out_kg"] = mout;
  s["mass_in_kg"] = min;
  s["rebuilds"] = double(sys_->rebuilds);
  if (opt_.check_contacts_every > 0) s["contact_checks_passed"] = double(contact_checks_);
  // A mass-rate inlet that could not deliver its rate (the box at its phi cap) says by how much.
  for (auto& q : inserts_)
    if (q->region.mass_rate > 0) s["insert_" + q->region.name + "_mass_behind_kg"] = q->mass_behind_kg();
  s["kinetic_energy_J"] = sys_->kinetic_energy();
  if (!sys_->outlet_events.empty()) {
    // Steady mass flow, Eq. 3.11 and Tables 3.9-3.10, scaled to the measured domain.
    std::vector<double> ot, om, it, im;
    for (auto& e : sys_->outlet_events) { ot.push_back(e.t); om.push_back(e.mass); }
    for (auto& row : timeseries) { it.push_back(row.at("t_s")); im.push_back(row.at("mass_in_kg")); }
    const auto f = analysis::steady_mass_flow(ot, om, it, im, sys_->time);
    for (auto& [key, val] : analysis::mass_flow_summary(f, case_.output.mass_flow_scale)) s[key] = val;
  }
  if (module) module->add_summary(s);
  std::ostringstream js;
  js << "{\n  \"status\": \"" << status << "\",\n  \"case\": \"" << json_escape(case_.run.name) << "\",\n";
  js << "  \"observables\": {";
  bool first = true;
  for (auto& [k, v] : s) { js << (first ? "\n" : ",\n") << "    \"" << json_escape(k) << "\": " << num(v); first = false; }
  js << "\n  },\n  \"timing_s\": {\"neighbor\": " << num(sys_->timers.neighbor) << ", \"force\": " << num(sys_->timers.force)
     << ", \"integrate\": " << num(sys_->timers.integrate) << ", \"thermal\": " << num(module ? module->seconds() : 0.0)
     << ", \"output\": " << num(output_seconds_) << ", \"total\": " << num(wall_elapsed_) << "},\n";
  js << "  \"metadata\": " << metadata_json() << "\n}\n";
  const std::string fname = status == "completed" ? "summary.json" : "run.json";
  write_atomic(d + "/" + fname, js.str());
  if (status == "completed")
    // A run restarted here after an earlier attempt stopped (unstable, interrupted) leaves that
    // attempt's run.json and diagnostic.json beside its summary, which would say two things about
    // one directory (session 25: 800 C seed 2's completed extension beside an "unstable" run.json).
    // Keep them, under names that say they are the earlier attempt's.
    for (const char* stem : {"run", "diagnostic"}) {
      const fs::path old_f = fs::path(d) / (std::string(stem) + ".json");
      if (fs::exists(old_f)) fs::rename(old_f, fs::path(d) / (std::string(stem) + ".previous_attempt.json"));
    }
  (void)final_state;
  output_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void Simulation::load_initial_state(const std::string& path) {
  const std::string what = "run.initial_state_file '" + path + "'";
  auto f = io::H5File::open_read(path);
  // The checkpoint's material names and wall count: written since session 14; older checkpoints
  // carry their case text, which says the same.
  std::vector<std::string> names;
  double src_walls = -1;
  if (f.exists("material_names")) {
    names = split_lines(f.read_string("material_names"));
    if (f.has_attr("wall_elements")) src_walls = f.read_attr_double("wall_elements");
  } else if (f.has_attr("case_text")) {
    Case src = load_case_text(f.read_attr_string("case_text"), path + " (the case text it was written with)");
    names = src.material_names;
    src_walls = double(src.walls.size());
  } else {
    throw CaseError(what + ": the checkpoint names neither its materials nor its case");
  }
  auto mat_src = f.read_int32("material");
  std::vector<int32_t> to_case(names.size(), -1);
  for (size_t k = 0; k < names.size(); ++k)
    for (size_t j = 0; j < case_.material_names.size(); ++j)
      if (case_.material_names[j] == names[k]) to_case[k] = int32_t(j);
  auto ids = f.read_int64("id");
  const size_t n_src = ids.size();
  std::vector<int32_t> rem(n_src, 0);
  if (f.exists("removed")) rem = f.read_int32("removed");
  // Particles already past an outlet and awaiting deletion stay behind.
  std::vector<size_t> keep;
  for (size_t i = 0; i < n_src; ++i)
    if (!(i < rem.size() && rem[i])) keep.push_back(i);
  auto radius = f.read_doubles("radius"), mass = f.read_doubles("mass"), inv_mass = f.read_doubles("inv_mass"),
       inv_inertia = f.read_doubles("inv_inertia");
  auto pos = f.read_vec3("position"), vel = f.read_vec3("velocity"), omega = f.read_vec3("angular_velocity"),
       force = f.read_vec3("force"), torque = f.read_vec3("torque"), pos_at_build = f.read_vec3("pos_at_build");
  auto& p = sys_->p;
  p.resize(0);
  p.extra.clear();
  p.resize(keep.size());
  p.n_local = keep.size();
  int64_t max_id = -1;
  for (size_t j = 0; j < keep.size(); ++j) {
    const size_t i = keep[j];
    const int32_t ms = mat_src[i];
    if (ms < 0 || size_t(ms) >= names.size()) throw CaseError(what + ": particle material index out of range");
    if (to_case[ms] < 0) throw CaseError(what + ": its particles' material '" + names[ms] + "' is not one of this case's");
    const auto [cn, ct] = compliances(case_, names[ms], case_.temperature_K);
    p.id[j] = ids[i];
    p.material[j] = to_case[ms];
    p.radius[j] = radius[i]; p.mass[j] = mass[i]; p.inv_mass[j] = inv_mass[i]; p.inv_inertia[j] = inv_inertia[i];
    p.pos[j] = pos[i]; p.vel[j] = vel[i]; p.omega[j] = omega[i]; p.force[j] = force[i]; p.torque[j] = torque[i];
    p.pos_at_build[j] = pos_at_build[i];
    p.temperature[j] = case_.temperature_K;
    p.compl_n[j] = cn;
    p.compl_t[j] = ct;
    max_id = std::max(max_id, ids[i]);
  }
  sys_->removed.assign(p.n_local, 0);
  auto hist = [&](const std::string& g) { return read_history(f, g); };
  // Wall history is keyed by wall element: kept only if the walls are as many as the checkpoint's
  // (the same case family); otherwise the tangential springs start from zero.
  const bool same_walls = src_walls == double(sys_->walls.size());
  if (!same_walls && !opt_.quiet)
    std::fprintf(stderr, "gransol: %s has %g wall elements against this case's %zu: wall contact history not carried over\n",
                 what.c_str(), src_walls, sys_->walls.size());
  sys_->time = 0;
  sys_->step_count = 0;
  sys_->rebuilds = 0;
  sys_->set_next_id(max_id + 1);
  sys_->restore_lists(hist("pair_history"), same_walls ? hist("wall_history") : std::vector<DemSystem::HistoryRecord>{});
  sys_->outlet_events.clear();
}

int Simulation::run() {
  start_time_ = iso_now();
  // A warm start's checkpoint is read and mapped onto this case before anything is written.
  if (opt_.restart.empty() && !case_.run.initial_state_file.empty()) load_initial_state(case_.run.initial_state_file);
  prepare_output_dir();
  if (attach_module) attach_module(*this);
  // The thermal module runs before the insertions of the same step, while the contact lists are valid.
  if (module) {
    StepModule* m = module.get();
    sys_->post_step.push_back([m](DemSystem& d) { m->after_step(d); });
  }
  if (opt_.check_contacts_every > 0) {
    // Before the insertions of the step, while the lists hold the forces just evaluated; skipped
    // when an insertion or an outlet removal has left them stale until the next step's rebuild.
    const long every = opt_.check_contacts_every;
    sys_->post_step.push_back([every, this](DemSystem& d) {
      if (d.step_count % every != 0 || !d.lists_valid()) return;
      const auto listed = d.list_contacts(), brute = d.brute_force_contacts();
      if (listed == brute) { ++contact_checks_; return; }
      std::vector<std::pair<int64_t, int64_t>> missed, extra;
      std::set_difference(brute.begin(), brute.end(), listed.begin(), listed.end(), std::back_inserter(missed));
      std::set_difference(listed.begin(), listed.end(), brute.begin(), brute.end(), std::back_inserter(extra));
      std::ostringstream os;
      os << "--check-contacts: at step " << d.step_count << " (t = " << d.time << " s) the Verlet lists miss "
         << missed.size() << " of " << brute.size() << " touching pairs and list " << extra.size() << " that do not touch";
      if (!missed.empty()) os << "; first missed: ids " << missed[0].first << ", " << missed[0].second;
      if (!extra.empty()) os << "; first extra: ids " << extra[0].first << ", " << extra[0].second;
      throw std::runtime_error(os.str());
    });
  }
  for (auto& s : inserts_) {
    InsertionSchedule* q = s.get();
    sys_->post_step.push_back([q](DemSystem& d) { (*q)(d); });
  }
  if (!opt_.restart.empty()) {
    read_checkpoint(opt_.restart);
  } else {
    if (!case_.run.initial_state_file.empty()) {
      // The state was loaded (and checked) before the output directory was touched, above.
      // One-off fills (Chapter 3's regions 4-6) are in the state already; repeating ones run.
      for (auto& s : inserts_)
        if (s->region.period <= 0) s->next_time = INFINITY;
    }
    // Initial insertions at t = 0 happen before the first step.
    for (auto& s : inserts_) (*s)(*sys_);
    next_ts_step_ = 0;
    next_snap_step_ = snap_every_ > 0 ? 0 : -1;
    next_ckpt_step_ = ckpt_every_ > 0 ? ckpt_every_ : -1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const long n_total = long(std::llround(case_.run.duration_s / case_.run.dt_s));
  const bool show = !opt_.quiet && (opt_.progress || isatty(fileno(stderr)));
  auto w0 = std::chrono::steady_clock::now();
  double last_progress = 0;
  const double wall_before = wall_elapsed_;
  int code = 0;
  std::string status = "completed";
  try {
    while (sys_->step_count < n_total) {
      if (sys_->step_count >= next_ts_step_) { record_timeseries(); next_ts_step_ += ts_every_; }
      if (next_snap_step_ >= 0 && sys_->step_count >= next_snap_step_) { write_snapshot(); next_snap_step_ += snap_every_; }
      sys_->step();
      if (next_ckpt_step_ >= 0 && sys_->step_count >= next_ckpt_step_) {
        next_ckpt_step_ += ckpt_every_;
        write_checkpoint(opt_.out_dir + "/checkpoints/checkpoint.h5");
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      if (show && wall - last_progress > case_.output.progress_interval_s) { progress_line(wall); last_progress = wall; }
      if (signal_received || (opt_.stop_after_s >= 0 && wall > opt_.stop_after_s)) {
        write_checkpoint(opt_.out_dir + "/checkpoints/checkpoint.h5");
        std::fprintf(stderr, "gransol: %s at t = %g s; checkpoint written to %s/checkpoints/checkpoint.h5\n",
                     signal_received ? "interrupted by a signal" : "stopped", sys_->time, opt_.out_dir.c_str());
        status = "interrupted";
        code = 3;
        break;
      }
    }
    if (code == 0) {
      // The final row and snapshot. When the last step falls on the output grid they are the ones
      // the grid owes at this step, so the counters move past it: a run continued from final.h5
      // must not write this time a second time (it did until session 33: a duplicated snapshot).
      record_timeseries();
      if (sys_->step_count >= next_ts_step_) next_ts_step_ += ts_every_;
      if (snap_every_ > 0) {
        write_snapshot();
        if (next_snap_step_ >= 0 && sys_->step_count >= next_snap_step_) next_snap_step_ += snap_every_;
      }
      write_checkpoint(opt_.out_dir + "/checkpoints/final.h5");
    }
  } catch (const InstabilityError& e) {
    std::ostringstream ids;
    for (auto i : e.particles) ids << " " << i;
    const double tR = case_rayleigh_time(case_);
    std::fprintf(stderr, "gransol: UNSTABLE RUN at step %ld: %s\n  particles:%s\n  dt = %g s is %.1f%% of the Rayleigh time %g s\n",
                 e.step, e.what(), ids.str().c_str(), case_.run.dt_s, 100 * case_.run.dt_s / tR, tR);
    try { write_checkpoint(opt_.out_dir + "/checkpoints/unstable.h5"); } catch (...) {}
    std::ostringstream diag;
    diag << "{\"status\": \"unstable\", \"step\": " << e.step << ", \"message\": \"" << json_escape(e.what())
         << "\", \"particles\": [";
    for (size_t i = 0; i < e.particles.size(); ++i) diag << (i ? ", " : "") << e.particles[i];
    diag << "], \"dt_s\": " << num(case_.run.dt_s) << ", \"rayleigh_time_s\": " << num(tR) << "}\n";
    write_atomic(opt_.out_dir + "/diagnostic.json", diag.str());
    status = "unstable";
    code = 4;
  }
  wall_elapsed_ = wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  write_outputs(code == 0, status);
  if (!opt_.quiet) {
    const auto& t = sys_->timers;
    const double other = std::max(0.0, wall_elapsed_ - t.neighbor - t.force - t.integrate - output_seconds_ -
                                           (module ? module->seconds() : 0.0));
    std::fprintf(stderr, "Loop time %.3f s on %d threads for %ld steps with %zu particles\n", wall_elapsed_, threads_,
                 sys_->step_count, sys_->p.n_local);
    auto line = [&](const char* n, double v) {
      std::fprintf(stderr, "  %-10s %10.3f s  %5.1f%%\n", n, v, 100 * v / std::max(wall_elapsed_, 1e-12));
    };
    line("Neighbor", t.neighbor);
    line("Force", t.force);
    line("Integrate", t.integrate);
    line("Thermal", module ? module->seconds() : 0.0);
    line("Output", output_seconds_);
    line("Other", other);
    if (threads_ > 1 && sys_->pair_split().measured_steps() > 0)
      std::fprintf(stderr, "  Imbalance (slowest thread over the mean): contact loop %.1f%%, particle loop %.1f%%\n",
                   100 * sys_->pair_split().imbalance(), 100 * sys_->particle_split().imbalance());
  }
  return code;
}

}  // namespace gransol::app
