#include "observations.hpp"
#include "io/hdf5_io.hpp"
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace gransol::analysis {

const std::vector<ObservableInfo>& known_observables() {
  static const std::vector<ObservableInfo> k = {
      {"mass_out", "kg", false, "cumulative mass through the outlets up to t (the Eq. 3.11 curve)"},
      {"outlet_temperature", "K", false, "mixing-cup (mass-weighted) temperature of the particles leaving in the window before t"},
      {"surface_velocity", "m/s", true, "mean speed of free-surface particles in the 5 mm section at x (y band +-1 mm if y given)"},
      {"bed_velocity", "m/s", true, "mean speed of all particles in the section"},
      {"bed_thickness", "m", true, "mean height of the bed's top above the plane over 1 mm sub-cells of the section"},
      {"volume_fraction", "-", true, "solid volume / (section area x bed thickness) (Eq. 3.13)"},
      {"mass_flux", "kg/(m2 s)", true, "rho_p phi v_bed (Eq. 3.12)"},
      {"temperature", "K", true, "mean particle temperature in the section (layer z +-0.25 mm if z given)"},
      {"surface_temperature", "K", true, "mean temperature of the free-surface particles in the section"},
      {"surface_diameter", "m", true, "mean diameter of the free-surface particles in the section (sizing from images of the surface)"},
      {"surface_diameter_sd", "m", true, "standard deviation of the free-surface particles' diameters in the section (the same images)"},
      {"surface_velocity_sd", "m/s", true, "standard deviation of the free-surface particles' speeds in the section, whole width (particle tracking: the spread PIV's mean hides)"},
      {"wall_heat_flux", "W/m2", true, "heat from the walls into the section's particles per plane area (positive into the bed)"},
  };
  return k;
}

const ObservableInfo* find_observable(const std::string& name) {
  for (auto& o : known_observables())
    if (name == o.name) return &o;
  return nullptr;
}

static std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

static void check(const Observation& o, const std::string& where, const ObservationLimits& lim) {
  const ObservableInfo* info = find_observable(o.observable);
  if (!info) {
    std::string names;
    for (auto& k : known_observables()) names += std::string(names.empty() ? "" : ", ") + k.name;
    throw ObservationError(where + ": unknown observable '" + o.observable + "' (known: " + names + ")");
  }
  if (!std::isfinite(o.t) || o.t < 0) throw ObservationError(where + ": t must be a finite time >= 0 s");
  if (o.t > lim.t_end * (1 + 1e-9))
    throw ObservationError(where + ": t = " + std::to_string(o.t) + " s is beyond the run's end (" + std::to_string(lim.t_end) + " s)");
  if (info->needs_x && std::isnan(o.x)) throw ObservationError(where + ": observable '" + o.observable + "' needs x");
  const double c[3] = {o.x, o.y, o.z};
  const char* nm[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d)
    if (!std::isnan(c[d]) && (!std::isfinite(c[d]) || c[d] < lim.lo[d] || c[d] > lim.hi[d]))
      throw ObservationError(where + ": " + nm[d] + " = " + std::to_string(c[d]) + " m lies outside the case's domain [" +
                             std::to_string(lim.lo[d]) + ", " + std::to_string(lim.hi[d]) + "] m");
  if (!std::isfinite(o.value)) throw ObservationError(where + ": value is not a finite number");
  if (!(o.sigma > 0) || !std::isfinite(o.sigma)) throw ObservationError(where + ": sigma must be > 0 (the measurement's standard uncertainty)");
}

static double number(const std::string& f, bool allow_empty, const std::string& where, const char* col) {
  const std::string s = trim(f);
  if (s.empty()) {
    if (allow_empty) return NAN;
    throw ObservationError(where + ": column '" + col + "' is empty");
  }
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != 0 || errno == ERANGE)
    throw ObservationError(where + ": column '" + col + "' = '" + s + "' is not a number");
  return v;
}

std::vector<Observation> parse_observations_csv(const std::string& text, const std::string& name, const ObservationLimits& lim) {
  std::istringstream in(text);
  std::string line;
  int ln = 0;
  bool header = false;
  std::vector<Observation> out;
  static const char* cols[] = {"observable", "t", "x", "y", "z", "value", "sigma"};
  while (std::getline(in, line)) {
    ++ln;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(t);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (!t.empty() && t.back() == ',') f.push_back("");
    const std::string where = name + ":" + std::to_string(ln);
    if (!header) {
      if (f.size() != 7) throw ObservationError(where + ": header must be observable,t,x,y,z,value,sigma");
      for (int c = 0; c < 7; ++c)
        if (trim(f[c]) != cols[c])
          throw ObservationError(where + ": header column " + std::to_string(c + 1) + " is '" + trim(f[c]) + "', expected '" + cols[c] + "'");
      header = true;
      continue;
    }
    if (f.size() != 7) throw ObservationError(where + ": expected 7 columns, found " + std::to_string(f.size()));
    Observation o;
    o.observable = trim(f[0]);
    o.t = number(f[1], false, where, "t");
    o.x = number(f[2], true, where, "x");
    o.y = number(f[3], true, where, "y");
    o.z = number(f[4], true, where, "z");
    o.value = number(f[5], false, where, "value");
    o.sigma = number(f[6], false, where, "sigma");
    o.line = ln;
    check(o, where, lim);
    out.push_back(o);
  }
  if (!header) throw ObservationError(name + ": no header line (observable,t,x,y,z,value,sigma)");
  if (out.empty()) throw ObservationError(name + ": no observations");
  return out;
}

std::vector<Observation> read_observations(const std::string& path, const ObservationLimits& lim) {
  const bool h5 = path.size() > 3 && (path.substr(path.size() - 3) == ".h5" || path.substr(path.size() - 5) == ".hdf5");
  if (!h5) {
    std::ifstream f(path);
    if (!f) throw ObservationError(path + ": cannot open the observation file");
    std::stringstream ss;
    ss << f.rdbuf();
    return parse_observations_csv(ss.str(), path, lim);
  }
  std::vector<Observation> out;
  try {
    auto f = io::H5File::open_read(path);
    for (const char* c : {"observable", "t", "x", "y", "z", "value", "sigma"})
      if (!f.exists(c)) throw ObservationError(path + ": dataset '" + std::string(c) + "' is missing");
    // observable: one string with the names separated by newlines (H5File's scalar string dataset).
    std::stringstream names(f.read_string("observable"));
    auto t = f.read_doubles("t"), x = f.read_doubles("x"), y = f.read_doubles("y"), z = f.read_doubles("z");
    auto v = f.read_doubles("value"), s = f.read_doubles("sigma");
    std::string nm;
    size_t i = 0;
    while (std::getline(names, nm)) {
      const std::string where = path + ": row " + std::to_string(i + 1);
      if (i >= t.size() || i >= x.size() || i >= y.size() || i >= z.size() || i >= v.size() || i >= s.size())
        throw ObservationError(where + ": datasets have different lengths");
      Observation o{trim(nm), t[i], x[i], y[i], z[i], v[i], s[i], int(i + 1)};
      check(o, where, lim);
      out.push_back(o);
      ++i;
    }
    if (i != t.size()) throw ObservationError(path + ": datasets have different lengths");
  } catch (const ObservationError&) {
    throw;
  } catch (const std::exception& e) {
    throw ObservationError(path + ": " + e.what());
  }
  if (out.empty()) throw ObservationError(path + ": no observations");
  return out;
}

void write_observations_csv(const std::string& path, const std::vector<Observation>& obs) {
  std::ostringstream o;
  o << "observable,t,x,y,z,value,sigma\n" << std::setprecision(10);
  auto c = [&](double v) { if (!std::isnan(v)) o << v; };
  for (auto& b : obs) {
    o << b.observable << "," << b.t << ",";
    c(b.x); o << ","; c(b.y); o << ","; c(b.z);
    o << "," << b.value << "," << b.sigma << "\n";
  }
  const std::string tmp = path + ".tmp";
  { std::ofstream f(tmp); f << o.str(); }
  std::rename(tmp.c_str(), path.c_str());
}

}  // namespace gransol::analysis
