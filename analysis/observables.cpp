#include "observables.hpp"
#include "io/hdf5_io.hpp"
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace gransol::analysis {
namespace fs = std::filesystem;

RunData load_run(const std::string& dir) { return load_run(dir, {}, INFINITY); }

RunData load_run(const std::string& dir, const std::vector<double>& times, double window_s) {
  RunData r;
  r.dir = dir;
  std::vector<std::string> files;
  if (fs::is_directory(dir + "/snapshots"))
    for (auto& e : fs::directory_iterator(dir + "/snapshots"))
      if (e.path().extension() == ".h5") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  for (auto& f : files) {
    auto h = io::H5File::open_read(f);
    Snapshot s;
    s.t = h.read_attr_double("time_s");
    if (!times.empty() && std::none_of(times.begin(), times.end(), [&](double t) { return std::fabs(s.t - t) <= window_s + 1e-9; }))
      continue;
    s.pos = h.read_vec3("position");
    s.vel = h.read_vec3("velocity");
    s.radius = h.read_doubles("radius");
    s.mass = h.read_doubles("mass");
    s.T = h.read_doubles("temperature");
    if (h.exists("heat_flow_wall")) s.q_wall = h.read_doubles("heat_flow_wall");
    else s.q_wall.assign(s.radius.size(), 0.0);
    r.snaps.push_back(std::move(s));
  }
  std::ifstream m(dir + "/mass_out.csv");
  std::string line;
  std::vector<std::string> head;
  if (std::getline(m, line)) {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) head.push_back(c);
  }
  auto col = [&](const char* n) { return int(std::find(head.begin(), head.end(), n) - head.begin()); };
  const int ct = col("t_s"), cm = col("mass_kg"), cT = col("temperature_K");
  while (std::getline(m, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(std::atof(c.c_str()));
    if (int(v.size()) <= std::max(ct, cm)) continue;
    r.out.push_back({v[ct], v[cm], cT < int(v.size()) ? v[cT] : NAN});
  }
  std::sort(r.out.begin(), r.out.end(), [](auto& a, auto& b) { return a.t < b.t; });
  return r;
}

namespace {
// Per-snapshot value of a section observable; NaN when the section is empty.
double section_value(const Snapshot& s, const Observation& o, const ObservableSettings& st) {
  const double x0 = o.x - 0.5 * st.section_m, x1 = o.x + 0.5 * st.section_m;
  const int up = st.up_axis, ac = 3 - st.up_axis;  // the plane normal and the across-plane axis (x runs down the slope)
  std::vector<size_t> in;
  for (size_t i = 0; i < s.pos.size(); ++i) {
    const auto& p = s.pos[i];
    if (p.x < x0 || p.x >= x1) continue;
    if (!std::isnan(o.y) && std::fabs(p[ac] - o.y) > st.y_band_m) continue;
    in.push_back(i);
  }
  if (in.empty()) return NAN;
  // Sub-cells of the section (x, y) for the bed top and the free surface.
  std::map<std::pair<long, long>, double> top;
  auto key = [&](size_t i) {
    return std::make_pair(long(std::floor(s.pos[i].x / st.subcell_m)), long(std::floor(s.pos[i][ac] / st.subcell_m)));
  };
  for (size_t i : in) {
    double& h = top[key(i)];
    h = std::max(h, s.pos[i][up] + s.radius[i]);
  }
  // Free surface: tops within one diameter of the sub-cell's top (strictly: the layer below a
  // particle resting on another is not surface).
  auto surface = [&](size_t i) { return s.pos[i][up] + s.radius[i] > top[key(i)] - 2 * s.radius[i]; };
  const std::string& ob = o.observable;
  double sum = 0, w = 0;
  const bool spread = ob == "surface_diameter_sd" || ob == "surface_velocity_sd";
  if (ob == "surface_velocity" || ob == "surface_temperature" || ob == "surface_diameter" || spread) {
    // One pass over the free-surface particles: the mean of the quantity, or for the *_sd
    // observables the population standard deviation (of their diameters, or of their speeds).
    const bool speed = ob == "surface_velocity" || ob == "surface_velocity_sd";
    const auto value = [&](size_t i) { return speed ? norm(s.vel[i]) : ob == "surface_temperature" ? s.T[i] : 2.0 * s.radius[i]; };
    double s2 = 0;
    for (size_t i : in)
      if (surface(i)) { const double q = value(i); sum += q; s2 += q * q; w += 1; }
    if (w == 0) return NAN;
    const double mean = sum / w;
    return spread ? std::sqrt(std::max(0.0, s2 / w - mean * mean)) : mean;
  }
  if (ob == "bed_velocity") {
    for (size_t i : in) { sum += norm(s.vel[i]); w += 1; }
    return sum / w;
  }
  if (ob == "temperature") {
    for (size_t i : in)
      if (std::isnan(o.z) || std::fabs(s.pos[i][up] - o.z) <= st.z_band_m) { sum += s.T[i]; w += 1; }
    return w > 0 ? sum / w : NAN;
  }
  double hmean = 0;
  for (auto& [k, h] : top) hmean += h;
  hmean /= double(top.size());
  if (ob == "bed_thickness") return hmean;
  // Section area: the sub-cells that hold particles (the bed's footprint), m2.
  const double area = double(top.size()) * st.subcell_m * st.subcell_m;
  if (ob == "wall_heat_flux") {
    for (size_t i : in) sum += s.q_wall[i];
    return sum / area;
  }
  double vol = 0, mass = 0, v = 0;
  for (size_t i : in) {
    const double r = s.radius[i];
    vol += 4.0 / 3.0 * M_PI * r * r * r;
    mass += s.mass[i];
    v += norm(s.vel[i]);
  }
  const double phi = vol / (area * hmean);  // Eq. 3.13
  if (ob == "volume_fraction") return phi;
  if (ob == "mass_flux") return (mass / vol) * phi * (v / double(in.size()));  // Eq. 3.12: rho phi v
  return NAN;
}
}  // namespace

std::vector<const Snapshot*> snapshots_at(const RunData& run, double t, double window_s) {
  std::vector<const Snapshot*> use;
  for (auto& s : run.snaps)
    if (std::fabs(s.t - t) <= window_s + 1e-9) use.push_back(&s);
  if (use.empty()) {
    const Snapshot* best = nullptr;
    for (auto& s : run.snaps)
      if (!best || std::fabs(s.t - t) < std::fabs(best->t - t)) best = &s;
    if (best) use.push_back(best);
  }
  return use;
}

double model_value(const RunData& run, const Observation& o, const ObservableSettings& st) {
  if (o.observable == "mass_out") {
    double m = 0;
    for (auto& e : run.out) {
      if (e.t > o.t) break;
      m += e.mass;
    }
    return m;
  }
  if (o.observable == "outlet_temperature") {
    double mT = 0, m = 0;
    for (auto& e : run.out)
      if (e.t > o.t - st.outlet_window_s && e.t <= o.t) { mT += e.mass * e.T; m += e.mass; }
    return m > 0 ? mT / m : NAN;
  }
  const std::vector<const Snapshot*> use = snapshots_at(run, o.t, st.window_s);
  double sum = 0;
  int n = 0;
  for (auto* s : use) {
    const double v = section_value(*s, o, st);
    if (!std::isnan(v)) { sum += v; ++n; }
  }
  return n > 0 ? sum / n : NAN;
}

SurfaceProfile surface_velocity_profile(const RunData& run, double t, double x0, double x1, const ObservableSettings& st) {
  SurfaceProfile p;
  p.t = t;
  for (const Snapshot* s : snapshots_at(run, t, st.window_s)) p.snapshot_t.push_back(s->t);
  const int n = int(std::floor((x1 - x0) / st.section_m + 1e-9));
  for (int k = 0; k < n; ++k) {
    Observation o;
    o.observable = "surface_velocity";
    o.t = t;
    o.x = x0 + (k + 0.5) * st.section_m;
    p.x.push_back(o.x);
    p.v.push_back(model_value(run, o, st));
  }
  return p;
}

}  // namespace gransol::analysis
