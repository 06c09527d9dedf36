#include "case.hpp"
#include "dem/contact_law.hpp"
#include "materials/air.hpp"
#include "materials/toml_text.hpp"
#include <cstdlib>
#include <fstream>
#include <algorithm>
#include <sstream>

namespace gransol::app {

using namespace gransol::dem;
namespace mat = gransol::materials;

int Case::material_index(const std::string& name) {
  for (size_t i = 0; i < material_names.size(); ++i)
    if (material_names[i] == name) return int(i);
  lib.material(name);  // throws if unknown
  material_names.push_back(name);
  return int(material_names.size() - 1);
}

static Vec3 v3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

// A key naming one of a few enum values, spelled by `name` (so the reader, its error message and
// summary.json share one spelling); Section::str rejects any other name with the file and line.
template <class E>
static E read_choice(Section& s, const std::string& key, E def, std::initializer_list<E> options, const char* (*name)(E)) {
  std::vector<std::string> allowed;
  for (E e : options) allowed.push_back(name(e));
  const std::string got = s.str(key, name(def), allowed);
  for (E e : options)
    if (got == name(e)) return e;
  return def;  // not reached: str() has rejected names outside `allowed`
}

// Walks "a.b.2.c" through tables and arrays (an integer part indexes an array of tables, e.g.
// insert.0.diameter_m); creates missing tables on the way when create is set.
static toml::value* walk(toml::value& root, const std::vector<std::string>& parts, const std::string& what, bool create) {
  toml::value* cur = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& k = parts[i];
    if (cur->is_array()) {
      char* end = nullptr;
      const long idx = std::strtol(k.c_str(), &end, 10);
      if (k.empty() || *end != 0 || idx < 0 || size_t(idx) >= cur->as_array().size())
        throw CaseError(what + ": '" + k + "' is not an index of the array before it");
      cur = &cur->as_array()[size_t(idx)];
    } else {
      if (!cur->contains(k)) {
        if (!create) return nullptr;
        (*cur)[k] = toml::table{};
      }
      cur = &(*cur)[k];
    }
    if (!cur->is_table() && !cur->is_array()) throw CaseError(what + ": '" + k + "' is not a table");
  }
  if (!cur->is_table()) throw CaseError(what + ": the key's parent is not a table");
  return cur;
}

static std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ks(key);
  std::string part;
  while (std::getline(ks, part, '.')) parts.push_back(part);
  return parts;
}

// Applies "a.b.c=value" to the TOML tree; the value is parsed as a TOML literal.
static void apply_override(toml::value& root, const std::string& ov) {
  auto eq = ov.find('=');
  if (eq == std::string::npos) throw CaseError("--set '" + ov + "': expected key=value");
  std::string key = ov.substr(0, eq), val = ov.substr(eq + 1);
  std::istringstream ss("x = " + val);
  toml::value parsed;
  try { materials::require_utf8(ov, kSetSourceName); } catch (const materials::TomlTextError& e) { throw CaseError(e.what()); }
  try { parsed = toml::parse(ss, kSetSourceName); } catch (const std::exception& e) {
    throw CaseError("--set '" + ov + "': value is not a TOML literal: " + e.what());
  }
  const auto parts = split_key(key);
  toml::value* cur = walk(root, parts, "--set '" + ov + "'", true);
  (*cur)[parts.back()] = parsed.at("x");
}

toml::value parse_case_toml(const std::string& text, const std::string& name) {
  // UTF-8 first: toml11 3.7 overreads its buffer on some invalid sequences (materials/toml_text.hpp).
  try { materials::require_utf8(text, name); } catch (const materials::TomlTextError& e) { throw CaseError(e.what()); }
  try {
    std::istringstream ss(text);
    return toml::parse(ss, name);
  } catch (const std::exception& e) {
    throw CaseError(std::string("case file does not parse as TOML: ") + e.what());
  }
}

std::string apply_overlay(const std::string& text, const std::string& name, const std::vector<std::string>& sets,
                          const std::vector<std::string>& unsets) {
  toml::value root = parse_case_toml(text, name);
  for (auto& k : unsets) {
    const auto parts = split_key(k);
    toml::value* cur = walk(root, parts, "unset '" + k + "'", false);
    if (cur && cur->contains(parts.back())) cur->as_table().erase(parts.back());
  }
  for (auto& ov : sets) apply_override(root, ov);
  std::ostringstream os;
  os << root;
  return os.str();
}

static SizeDistribution read_distribution(Section& s, const std::string& data_dir) {
  SizeDistribution d;
  if (s.has("distribution")) {
    const std::string name = s.str("distribution", "");
    toml::value sd = materials::parse_toml_file(data_dir + "/size_distributions.toml");
    if (sd.contains("discrete") && sd.at("discrete").contains(name)) {
      const auto& t = sd.at("discrete").at(name);
      d.kind = SizeDistribution::Kind::Discrete;
      d.diameters = toml::find<std::vector<double>>(t, "d_m");
      for (double x : toml::find<std::vector<double>>(t, "mass_percent")) d.mass_fractions.push_back(x / 100);
    } else if (sd.contains("lognormal") && sd.at("lognormal").contains(name)) {
      const auto& t = sd.at("lognormal").at(name);
      d.kind = SizeDistribution::Kind::Lognormal;
      d.ln_mean = toml::find<double>(t, "phi");
      d.ln_sigma = toml::find<double>(t, "omega");
      d.unit = toml::find<double>(t, "unit_m");
    } else {
      throw CaseError(s.where("distribution") + ": unknown size distribution '" + name +
                      "' (see materials/data/size_distributions.toml)");
    }
  } else if (s.has("diameters_m")) {
    d.kind = SizeDistribution::Kind::Discrete;
    d.diameters = s.nums("diameters_m");
    auto pct = s.nums("mass_percent");
    if (pct.size() != d.diameters.size()) throw CaseError(s.where("mass_percent") + ": one percentage per diameter");
    double sum = 0;
    for (double x : pct) { if (x < 0) throw CaseError(s.where("mass_percent") + ": negative"); sum += x; }
    if (std::fabs(sum - 100) > 0.5) throw CaseError(s.where("mass_percent") + ": percentages must add up to 100");
    for (double x : pct) d.mass_fractions.push_back(x / sum);
  } else {
    d.kind = SizeDistribution::Kind::Mono;
    d.diameters = {s.num_req("diameter_m", 0, 1, true)};
  }
  for (double x : d.diameters)
    if (!(x > 0)) throw CaseError(s.where("diameters_m") + ": diameters must be > 0 m");
  return d;
}

// Walls are one-sided (dem/walls.hpp): a particle behind a finite element sees no contact. A region
// that abuts a wall's back side and has no part in front of it is almost surely a wall whose edge
// order (normal = edge1 x edge2) was swapped: its particles start inside the wall's plane and the
// first contact from the front throws them out at hundreds of m/s. The Chapter 3 inlet planes had
// exactly this error until session 5. Refused before any work, naming both tables.
static void check_region_faces_walls(const Case& c, const InsertSpec& in, const std::vector<std::string>& wall_where,
                                     const std::string& where) {
  const double tol = in.dist.max_diameter();  // m
  const Vec3 lo = in.region.lo, L = in.region.hi - in.region.lo;
  constexpr int K = 7;
  for (size_t w = 0; w < c.walls.size(); ++w) {
    const WallElement& e = c.walls[w];
    if (e.infinite) continue;
    // Extent of the box along the wall normal: entirely behind (or on) the plane, and within a
    // diameter of it?
    double hmin = INFINITY, hmax = -INFINITY;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 p = lo + Vec3{corner & 1 ? L.x : 0, corner & 2 ? L.y : 0, corner & 4 ? L.z : 0};
      const double h = dot(p - e.origin, e.normal);
      hmin = std::min(hmin, h);
      hmax = std::max(hmax, h);
    }
    if (hmax > 1e-9 || hmax < -tol) continue;
    // ... and over the polygon: project a grid of the box's points just in front of the plane.
    bool over = false;
    for (int i = 0; i < K && !over; ++i)
      for (int j = 0; j < K && !over; ++j)
        for (int k = 0; k < K && !over; ++k) {
          const Vec3 p = lo + Vec3{L.x * i / (K - 1), L.y * j / (K - 1), L.z * k / (K - 1)};
          const double h = dot(p - e.origin, e.normal);
          ClosestPoint cp;
          over = closest_point(e, p + e.normal * (1e-9 - h), cp) && cp.feature == Feature::Face;
        }
    if (over)
      throw CaseError(where + ": insertion region '" + in.region.name + "' lies against the back of wall '" +
                      c.wall_names[w] + "' (" + wall_where[w] + "); walls are one-sided (particles live on the +normal side, " +
                      "normal = edge1 x edge2), so it would not confine them: swap edge1_m and edge2_m, or reverse the vertices");
  }
}

// A path a case names (an STL mesh, a warm-start checkpoint): relative paths are the case file's.
static std::string beside_case_file(const std::string& case_file, const std::string& f) {
  if (f.empty() || f[0] == '/') return f;
  const auto slash = case_file.find_last_of('/');
  return slash == std::string::npos ? f : case_file.substr(0, slash + 1) + f;
}

Case load_case_text(const std::string& text, const std::string& name, const std::vector<std::string>& overrides) {
  Case c;
  c.file = name;
  toml::value root = parse_case_toml(text, name);
  for (auto& ov : overrides) apply_override(root, ov);
  {
    std::ostringstream os;
    os << toml::value(root);
    c.text = overrides.empty() ? text : os.str();
  }
  Section top(root, "", name);

  // [run]
  {
    Section s = top.sub("run");
    c.run.name = s.str("name", "run");
    c.run.duration_s = s.num_req("duration_s", 0, 1e6, true);
    c.run.dt_s = s.num_req("dt_s", 0, 1, true);
    c.run.seed = uint64_t(s.integer("seed", 1, 0, (1L << 62)));
    c.run.dt_max_rayleigh_fraction = s.num("dt_max_rayleigh_fraction", 0.25, 0, 1, true);
    c.run.force_dt = s.flag("force_dt", false);
    c.run.particles_estimate = s.num("particles_estimate", 0, 0, 1e12);
    c.run.particles_estimate_source = s.str("particles_estimate_source", "");
    c.run.initial_state_file = s.str("initial_state_file", "");
    if (!c.run.initial_state_file.empty()) {
      const std::string f = beside_case_file(c.file, c.run.initial_state_file);
      std::ifstream probe(f, std::ios::binary);
      if (!probe) throw CaseError(s.where("initial_state_file") + ": cannot open the checkpoint '" + f + "'");
      if (f != c.run.initial_state_file) {
        // The resolved case text (a run directory's case.toml) names the state by the path found
        // here, so that it can be read again from anywhere.
        c.run.initial_state_file = f;
        toml::value again = parse_case_toml(c.text, name);
        again.as_table()["run"].as_table()["initial_state_file"] = f;
        std::ostringstream os;
        os << again;
        c.text = os.str();
      }
    }
    s.finish();
  }
  // [output]
  if (top.has("output")) {
    Section s = top.sub("output");
    c.output.snapshot_interval_s = s.num("snapshot_interval_s", 0, 0, 1e6);
    c.output.mass_flow_scale = s.num("mass_flow_scale", 1, 0, 1e6, true);
    c.output.timeseries_interval_s = s.num("timeseries_interval_s", 1e-3, 0, 1e6, true);
    c.output.checkpoint_interval_s = s.num("checkpoint_interval_s", 0, 0, 1e6);
    c.output.progress_interval_s = s.num("progress_interval_s", 10, 0, 1e6, true);
    s.finish();
  }
  // [materials]
  std::string data_dir = mat::MaterialLibrary::default_dir();
  double mu_r_scale = 1.0;
  {
    Section s = top.sub("materials");
    std::string libdir = s.str("library_dir", "");
    if (!libdir.empty()) data_dir = libdir;
    try { c.lib = mat::MaterialLibrary::load(data_dir); } catch (const mat::TableError& e) {
      throw CaseError(s.where("library_dir") + ": " + e.what());
    }
    c.interp = mat::parse_interp(s.str("interpolation", "linear", {"linear", "pchip"}));
    c.lib.set_interp(c.interp);
    c.out_of_range = mat::parse_out_of_range(s.str("out_of_range", "clamp", {"clamp", "refuse"}));
    c.temperature_K = s.num("temperature_K", 296.15, 0, 5000, true);
    c.E_scale = s.num("E_scale", 1.0, 0, 1, true);
    // Every pair's rolling friction coefficient multiplied by this (-): the strength of the
    // rolling-friction candidate effect of `gransol diagnose`; 1 keeps the tables' values.
    mu_r_scale = s.num("mu_r_scale", 1.0, 0, 100);
    if (s.has("define")) {
      Section d = s.sub("define");
      for (auto& nm : d.keys()) {
        Section m = d.sub(nm);
        mat::Material M;
        M.name = nm;
        const double E = m.num_req("E_Pa", 0, 1e13, true);
        const double nu = m.num_req("nu", -1, 0.5, true);
        if (!(nu < 0.5)) throw CaseError(m.where("nu") + ": Poisson ratio must be < 0.5");
        M.E = mat::TabulatedProperty::constant(nm + ".E", E);
        M.nu = mat::TabulatedProperty::constant(nm + ".nu", nu);
        M.density = m.num("density_kg_m3", 3270, 0, 1e5, true);
        M.thermal_expansion = m.num("thermal_expansion_1_K", 0, 0, 1e-3);
        M.cp_const = m.num("cp_J_kgK", 1000, 0, 1e5, true);
        M.k_solid = mat::TabulatedProperty::constant(nm + ".k", m.num("conductivity_W_mK", 2, 0, 1e4, true));
        M.emissivity = mat::TabulatedProperty::constant(nm + ".eps", m.num("emissivity", 0.85, 0, 1, true));
        m.finish();
        c.lib.add_material(M);
      }
    }
    if (s.has("pair")) {
      Section d = s.sub("pair");
      for (auto& nm : d.keys()) {
        Section m = d.sub(nm);
        auto colon = nm.find(':');
        if (colon == std::string::npos) throw CaseError(m.where("e") + ": pair name must be 'A:B'");
        mat::PairProps P;
        P.a = nm.substr(0, colon);
        P.b = nm.substr(colon + 1);
        try { c.lib.material(P.a); c.lib.material(P.b); } catch (const mat::TableError& e) {
          throw CaseError(d.where(nm) + ": " + e.what());
        }
        const double e = m.num_req("e", 0, 1, true);
        P.e = mat::TabulatedProperty::constant(nm + ".e", e);
        P.mu_s = mat::TabulatedProperty::constant(nm + ".mu_s", m.num_req("mu_s", 0, 100));
        P.mu_r = mat::TabulatedProperty::constant(nm + ".mu_r", m.num_req("mu_r", 0, 100));
        m.finish();
        c.lib.add_pair(P);
      }
    }
    s.finish();
    if (mu_r_scale != 1.0) c.lib.scale_mu_r(mu_r_scale);  // case-defined pairs included
  }
  // [contact]
  {
    Section s = top.sub("contact");
    const std::string rm = s.str("rolling", "cdt", {"cdt", "epsd2", "none"});
    c.dem.rolling = rm == "cdt" ? RollingModel::CDT : rm == "epsd2" ? RollingModel::EPSD2 : RollingModel::None;
    // CDT's torque direction (dem/contact_law.hpp CdtNormalisation): "liggghts" (normalised by the
    // whole relative spin, as LIGGGHTS 3.8 rolling_model_cdt.h; the default since session 20) or
    // "shear_plane" (the relative spin's shear-plane part normalised alone; the default before).
    c.dem.cdt_normalisation = read_choice(s, "cdt_normalisation", CdtNormalisation::Liggghts,
                                          {CdtNormalisation::ShearPlane, CdtNormalisation::Liggghts}, cdt_normalisation_name);
    // EPSD2's rolling stiffness (dem/contact_law.hpp Epsd2Stiffness): "tangential" (kt R*^2, as
    // LIGGGHTS 3.8 rolling_model_epsd2.h; the default since session 20) or "ai" (2.25 kn mu_r^2
    // R*^2; the default before).
    c.dem.epsd2_stiffness = read_choice(s, "epsd2_stiffness", Epsd2Stiffness::Tangential,
                                        {Epsd2Stiffness::Ai, Epsd2Stiffness::Tangential}, epsd2_stiffness_name);
    c.dem.skin = s.num_req("skin_m", 0, 1, true);
    c.dem.limit_force = s.flag("limit_force", false);
    c.dem.max_overlap_fraction = s.num("max_overlap_fraction", 0.05, 0, 1, true);
    c.dem.check_every = int(s.integer("check_every", 100, 1, 1000000));
    c.dem.sort_every_rebuilds = int(s.integer("sort_every_rebuilds", 1, 1, 1000000));
    // Steps within which an outlet's crossed particles are deleted (dem/system.hpp), -.
    c.dem.outlet_delete_within_steps = int(s.integer("outlet_delete_within_steps", 1, 1, 1000000));
    c.dem.energy_growth_tolerance = s.num("energy_growth_tolerance", 0.05, 0, 1e6);
    // Simple cohesion (dem/contact_law.hpp cohesion_force): Bond number, - (0: none).
    c.dem.cohesion_bond_number = s.num("cohesion_bond_number", 0, 0, 1e3);
    s.finish();
  }
  // [drag]: still-air drag on every particle (Schiller-Naumann), air at air_T_K and pressure_Pa.
  if (top.has("drag")) {
    Section s = top.sub("drag");
    if (s.flag("enabled", true)) {
      const double Ta = s.num("air_T_K", c.temperature_K, 0, 5000, true);
      const double pa = s.num("pressure_Pa", 101325.0, 0, 1e8, true);
      try {
        const auto air = mat::AirProperties::load(data_dir);
        c.dem.drag_viscosity = air.viscosity(Ta);
      } catch (const std::exception& e) {
        throw CaseError(s.where("air_T_K") + ": " + e.what());
      }
      c.dem.drag_gas_density = pa / (287.05 * Ta);  // ideal gas, R_air = 287.05 J/(kg K) (Incropera Table A.4 basis)
    } else {
      s.num("air_T_K", 0); s.num("pressure_Pa", 0);
    }
    s.finish();
  }
  // [domain]
  {
    Section s = top.sub("domain");
    c.dem.box_lo = v3(s.vec("lo_m", 3));
    c.dem.box_hi = v3(s.vec("hi_m", 3));
    for (int d = 0; d < 3; ++d)
      if (!(c.dem.box_hi[d] > c.dem.box_lo[d])) throw CaseError(s.where("hi_m") + ": hi_m must exceed lo_m in every direction");
    auto per = s.bools("periodic", 3, {false, false, false});
    for (int d = 0; d < 3; ++d) c.dem.periodic[d] = per[d];
    if (s.has("gravity_m_s2")) {
      c.dem.gravity = v3(s.vec("gravity_m_s2", 3));
    } else {
      // Plane frame: x down the slope, z normal to the plane; the incline tilts gravity about y.
      const double g = s.num("gravity_magnitude_m_s2", 9.81, 0, 1e3);
      const double th = s.num("incline_deg", 0, -90, 90) * M_PI / 180;
      c.dem.gravity = {g * std::sin(th), 0, -g * std::cos(th)};
    }
    s.finish();
  }
  c.dem.dt = c.run.dt_s;
  // [[wall]]
  int group = 0;
  std::vector<std::string> wall_where;  // file:line of each element's [[wall]] table
  for (Section& s : top.array("wall")) {
    const std::string type = s.str("type", "", {"plane", "rectangle", "polygon", "stl"});
    if (type.empty()) throw CaseError(s.where("type") + ": required key is missing");
    const std::string mname = s.str_req("material");
    int mi;
    try { mi = c.material_index(mname); } catch (const mat::TableError& e) { throw CaseError(s.where("material") + ": " + e.what()); }
    const double Tw = s.num("temperature_K", c.temperature_K, 0, 5000, true);
    const std::string wname = s.str("name", s.path());
    const std::string wwhere = s.where("type");
    std::vector<WallElement> els;
    try {
      if (type == "plane") els.push_back(make_plane(v3(s.vec("origin_m", 3)), v3(s.vec("normal", 3)), mi, group));
      else if (type == "rectangle")
        els.push_back(make_rectangle(v3(s.vec("corner_m", 3)), v3(s.vec("edge1_m", 3)), v3(s.vec("edge2_m", 3)), mi, group));
      else if (type == "polygon") {
        std::vector<Vec3> vs;
        for (auto& v : s.vec_list("vertices_m", 3)) vs.push_back(v3(v));
        els.push_back(make_polygon(vs, mi, group));
      } else {
        const std::string f = beside_case_file(c.file, s.str_req("file"));
        els = read_stl(f, s.num("scale", 1.0, 0, 1e6, true), mi, group);
      }
    } catch (const CaseError&) {
      throw;
    } catch (const std::exception& e) {
      throw CaseError(s.where("type") + ": " + e.what());
    }
    // Thermal boundary of this wall (used when [thermal] is on).
    std::string bc = s.str("thermal_bc", "adiabatic", {"adiabatic", "temperature", "flux", "strip"});
    std::map<std::string, double> bcv;
    bcv["T_K"] = Tw;
    bcv["flux_W_m2"] = s.num("heat_flux_W_m2", 0, -1e8, 1e8);
    bcv["strip_x0_m"] = s.num("strip_x0_m", 0, -1e3, 1e3);
    bcv["strip_x1_m"] = s.num("strip_x1_m", 0, -1e3, 1e3);
    bcv["strip_T_K"] = s.num("strip_T_K", Tw, 0, 5000, true);
    c.thermal.wall_bc.push_back(bcv);
    c.thermal.wall_bc_kind.push_back(bc);
    for (auto& e : els) {
      e.temperature_K = Tw;
      if (!e.infinite && !(element_area(e) > 0)) throw CaseError(s.where("type") + ": wall of zero area");
      c.walls.push_back(e);
      c.wall_names.push_back(wname);
      wall_where.push_back(wwhere);
    }
    ++group;
    s.finish();
  }
  // [[insert]]
  for (Section& s : top.array("insert")) {
    InsertSpec in;
    in.region.name = s.str("name", s.path());
    in.region.lo = v3(s.vec("lo_m", 3));
    in.region.hi = v3(s.vec("hi_m", 3));
    for (int d = 0; d < 3; ++d)
      if (!(in.region.hi[d] > in.region.lo[d])) throw CaseError(s.where("hi_m") + ": insertion region of zero volume");
    in.region.phi = s.num_req("phi", 0, 0.64, true);
    in.region.velocity = v3(s.vec("velocity_m_s", 3, {0, 0, 0}));
    in.region.period = s.num("period_s", 0, 0, 1e6);
    in.region.mass_rate = s.num("mass_rate_kg_s", 0, 0, 1e6);
    if (in.region.mass_rate > 0 && !(in.region.period > 0))
      throw CaseError(s.where("mass_rate_kg_s") + ": a mass rate needs period_s > 0 (the mass is inserted once per period)");
    in.region.t_start = s.num("start_s", 0, 0, 1e6);
    in.region.t_end = s.num("end_s", INFINITY, 0, INFINITY);
    in.region.all_in = s.flag("all_in", false);
    in.material = s.str_req("material");
    try { in.region.material = c.material_index(in.material); } catch (const mat::TableError& e) {
      throw CaseError(s.where("material") + ": " + e.what());
    }
    in.region.density = c.lib.material(in.material).density;
    in.region.temperature_K = s.num("temperature_K", c.temperature_K, 0, 5000, true);
    in.dist = read_distribution(s, data_dir);
    s.finish();
    check_region_faces_walls(c, in, wall_where, s.where("lo_m"));
    c.inserts.push_back(in);
  }
  // [[outlet]]
  for (Section& s : top.array("outlet")) {
    OutletPlane o;
    o.name = s.str("name", s.path());
    o.origin = v3(s.vec("origin_m", 3));
    o.normal = v3(s.vec("normal", 3));
    const double n = norm(o.normal);
    if (!(n > 0)) throw CaseError(s.where("normal") + ": zero normal");
    o.normal = o.normal / n;
    s.finish();
    c.outlets.push_back(o);
  }
  // [thermal] is checked here in full; coupling/ uses it.
  if (top.has("thermal")) {
    Section s = top.sub("thermal");
    auto& t = c.thermal;
    t.enabled = s.flag("enabled", true);
    t.str["coupling"] = s.str("coupling", "two_way", {"two_way", "one_way"});
    t.str["integrator"] = s.str("integrator", "explicit", {"explicit", "cvode"});
    t.num["coupling_interval_steps"] = double(s.integer("coupling_interval_steps", 100, 1, 100000000));
    t.num["ambient_T_K"] = s.num("ambient_T_K", 296.15, 0, 5000, true);
    t.num["surroundings_T_K"] = s.num("surroundings_T_K", t.num["ambient_T_K"], 0, 5000, true);
    t.num["gas_velocity_m_s"] = s.num("gas_velocity_m_s", 0, 0, 1e3);
    t.num["real_E_scale"] = s.num("real_E_scale", 1.0, 0, 1e6, true);
    t.num["incident_flux_W_m2"] = s.num("incident_flux_W_m2", 0, 0, 1e8);
    // The direction away from the bed, for the free-surface test (convection, radiation to the
    // surroundings, incident flux). Default: the coordinate axis most opposed to gravity, +z for
    // the plane frame of `incline_deg`, +y for the Chapter 3 geometry whose plane normal is y.
    {
      Vec3 up;
      if (s.has("up")) {
        up = v3(s.vec("up", 3));
        const double n = norm(up);
        if (!(n > 0)) throw CaseError(s.where("up") + ": the up direction must be a non-zero vector");
        up = up * (1.0 / n);
      } else {
        const Vec3 g = c.dem.gravity;
        int k = 2;
        for (int d = 0; d < 3; ++d)
          if (std::fabs(g[d]) > std::fabs(g[k])) k = d;
        up[k] = g[k] > 0 ? -1.0 : 1.0;
      }
      t.num["up_x"] = up.x; t.num["up_y"] = up.y; t.num["up_z"] = up.z;
    }
    t.num["flux_x0_m"] = s.num("flux_x0_m", -1e3, -1e3, 1e3);
    t.num["flux_x1_m"] = s.num("flux_x1_m", 1e3, -1e3, 1e3);
    t.num["gas_gap_cutoff_ratio"] = s.num("gas_gap_cutoff_ratio", 0.4, 0, 10);
    // A radiant heater facing the free surface (thesis Eq. 3.8-3.9): temperature (0 = none), effective
    // radius and its distance from the particles.
    t.num["heater_T_K"] = s.num("heater_T_K", 0, 0, 5000);
    t.num["heater_radius_m"] = s.num("heater_radius_m", 0.0445, 0, 10, true);
    t.num["heater_distance_m"] = s.num("heater_distance_m", 0.0572, 0, 100, true);
    t.num["conductivity_override_W_mK"] = s.num("conductivity_W_mK", 0, 0, 1e4);
    t.num["emissivity_override"] = s.num("emissivity", 0, 0, 1);
    if (s.has("emissivity") && !(t.num["emissivity_override"] > 0)) throw CaseError(s.where("emissivity") + ": emissivity must lie in (0, 1]");
    if (s.has("conductivity_W_mK") && !(t.num["conductivity_override_W_mK"] > 0))
      throw CaseError(s.where("conductivity_W_mK") + ": conductivity must be > 0");
    t.flag["contact_conduction"] = s.flag("contact_conduction", true);
    t.flag["gas_gap_conduction"] = s.flag("gas_gap_conduction", true);
    t.flag["convection"] = s.flag("convection", true);
    t.flag["radiation_surroundings"] = s.flag("radiation_surroundings", true);
    t.flag["radiation_in_bed"] = s.flag("radiation_in_bed", true);
    t.flag["thermal_expansion"] = s.flag("thermal_expansion", true);
    t.flag["properties_follow_T"] = t.str["coupling"] == "two_way";
    t.str["follow"] = s.str("follow", "all", {"all", "friction_only", "elastic_only", "restitution_only", "expansion_only"});
    s.finish();
  }
  top.finish();

  // Every pair a contact can need must be defined.
  std::set<int> pmats;
  for (auto& in : c.inserts) pmats.insert(in.region.material);
  for (int a : pmats) {
    for (int b : pmats)
      if (!c.lib.has_pair(c.material_names[a], c.material_names[b]))
        throw CaseError(name + ": pair '" + c.material_names[a] + ":" + c.material_names[b] + "' is asked for but not defined");
    for (size_t w = 0; w < c.walls.size(); ++w)
      if (!c.lib.has_pair(c.material_names[a], c.material_names[c.walls[w].material]))
        throw CaseError(name + ": wall '" + c.wall_names[w] + "' needs pair '" + c.material_names[a] + ":" +
                        c.material_names[c.walls[w].material] + "', which is not defined");
  }
  // A warm start carries no per-particle thermal state (the thermal module's fields).
  if (c.thermal.enabled && !c.run.initial_state_file.empty())
    throw CaseError(name + ": key 'run.initial_state_file' starts a fixed-temperature case only; this case has [thermal] enabled");
  // Time step against the Rayleigh time.
  const double tR = case_rayleigh_time(c);
  if (std::isfinite(tR) && c.run.dt_s > c.run.dt_max_rayleigh_fraction * tR && !c.run.force_dt) {
    std::ostringstream os;
    os << name << ": key 'run.dt_s' = " << c.run.dt_s << " s exceeds " << c.run.dt_max_rayleigh_fraction
       << " of the Rayleigh time " << tR << " s of the smallest particle; lower dt_s or set run.force_dt = true";
    throw CaseError(os.str());
  }
  return c;
}

Case load_case(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw CaseError(path + ": cannot open case file");
  std::stringstream ss;
  ss << in.rdbuf();
  Case c = load_case_text(ss.str(), path, overrides);
  return c;
}

std::pair<double, double> compliances(const Case& c, const std::string& m, double T) {
  const auto& M = c.lib.material(m);
  const double E = M.E.eval(T) * c.E_scale, nu = M.nu.eval(T);
  return {normal_compliance(E, nu), shear_compliance(E, nu)};
}

double case_rayleigh_time(const Case& c) {
  double t = INFINITY;
  for (auto& in : c.inserts) {
    const auto& M = c.lib.material(in.material);
    const double E = M.E.eval(c.temperature_K) * c.E_scale, nu = M.nu.eval(c.temperature_K);
    double dmin = in.dist.kind == SizeDistribution::Kind::Lognormal ? in.dist.unit * std::exp(in.dist.ln_mean - 3 * in.dist.ln_sigma)
                                                                     : *std::min_element(in.dist.diameters.begin(), in.dist.diameters.end());
    t = std::min(t, rayleigh_time(0.5 * dmin, M.density, E, nu));
  }
  return t;
}

double estimate_particles(const Case& c) {
  double n = 0;
  for (auto& in : c.inserts) {
    const Vec3 L = in.region.hi - in.region.lo;
    const double dv = in.dist.mean_volume_diameter();
    double solid = in.region.phi * L.x * L.y * L.z;
    // A mass-rate inlet's first insertion is one period's mass, up to the phi cap.
    if (in.region.mass_rate > 0) solid = std::min(solid, in.region.mass_rate * in.region.period / in.region.density);
    n += solid / (M_PI / 6 * dv * dv * dv);
  }
  return n;
}

DemSystem build_system(Case& c) {
  DemSystem sys(c.dem, int(c.material_names.size()));
  const size_t nm = c.material_names.size();
  for (size_t a = 0; a < nm; ++a)
    for (size_t b = a; b < nm; ++b) {
      if (!c.lib.has_pair(c.material_names[a], c.material_names[b])) continue;
      const auto& P = c.lib.pair(c.material_names[a], c.material_names[b]);
      PairPropertyTable t;
      t.beta = restitution_beta(P.e.eval(c.temperature_K, c.out_of_range));
      t.mu_s = P.mu_s.eval(c.temperature_K, c.out_of_range);
      t.mu_r = P.mu_r.eval(c.temperature_K, c.out_of_range);
      sys.set_pair(int(a), int(b), t);
    }
  for (auto& w : c.walls) {
    auto [cn, ct] = compliances(c, c.material_names[w.material], w.temperature_K);
    sys.walls.push_back(w);
    sys.wall_compl_n.push_back(cn);
    sys.wall_compl_t.push_back(ct);
  }
  sys.outlets = c.outlets;
  for (auto& in : c.inserts) {
    auto [cn, ct] = compliances(c, in.material, in.region.temperature_K);
    in.region.compl_n = cn;
    in.region.compl_t = ct;
  }
  return sys;
}

}  // namespace gransol::app
