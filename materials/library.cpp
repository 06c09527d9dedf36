#include "library.hpp"
#include "toml_text.hpp"
#include <toml.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#ifndef GRANSOL_DATA_DIR
#define GRANSOL_DATA_DIR "materials/data"
#endif

namespace gransol::materials {

static constexpr double kCelsius = 273.15;

static std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

int CsvTable::column(const std::string& name, bool required) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return int(i);
  if (required) throw TableError(file + ": missing column '" + name + "'");
  return -1;
}

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw TableError(path + ": cannot open table");
  CsvTable t;
  t.file = path;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(s);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(trim(c));
    if (!s.empty() && s.back() == ',') cells.push_back("");
    if (t.header.empty()) { t.header = cells; continue; }
    if (cells.size() != t.header.size()) {
      std::ostringstream os;
      os << path << ":" << lineno << ": row has " << cells.size() << " cells, header has " << t.header.size();
      throw TableError(os.str());
    }
    std::vector<double> row;
    for (size_t k = 0; k < cells.size(); ++k) {
      const std::string& cell = cells[k];
      char* end = nullptr;
      double v = cell.empty() ? NAN : std::strtod(cell.c_str(), &end);
      if (cell.empty() || end == cell.c_str() || *end != '\0' || !std::isfinite(v)) {
        std::ostringstream os;
        os << path << ":" << lineno << ": column " << (k + 1) << " ('" << t.header[k] << "'): "
           << (cell.empty() ? "empty cell" : "not a finite number: '" + cell + "'");
        throw TableError(os.str());
      }
      row.push_back(v);
    }
    t.rows.push_back(row);
    t.line_of_row.push_back(lineno);
  }
  if (t.header.empty() || t.rows.empty()) throw TableError(path + ": table has no data rows");
  return t;
}

static std::string where_cell(const CsvTable& t, size_t r, int c) {
  std::ostringstream os;
  os << t.file << ":" << t.line_of_row[r] << ": column " << (c + 1) << " ('" << t.header[c] << "')";
  return os.str();
}

void check_E(double v, const std::string& w) { if (!(v > 0)) throw TableError(w + ": E must be > 0 Pa"); }
void check_nu(double v, const std::string& w) {
  if (!(v > -1 && v < 0.5)) throw TableError(w + ": Poisson ratio must lie in (-1, 0.5)");
}
void check_e(double v, const std::string& w) {
  if (!(v > 0 && v <= 1)) throw TableError(w + ": restitution e must lie in (0, 1]");
}
void check_mu(double v, const std::string& w) { if (!(v >= 0)) throw TableError(w + ": friction coefficient must be >= 0"); }

// Temperature column of a table: T_C (degrees C, as the thesis prints them) or T_K; returns K.
static std::vector<double> temperature_nodes(const CsvTable& t) {
  int c = t.column("T_C", false);
  double off = kCelsius;
  if (c < 0) { c = t.column("T_K", false); off = 0; }
  if (c < 0) throw TableError(t.file + ": needs a temperature column 'T_C' or 'T_K'");
  std::vector<double> T;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    double v = t.rows[r][c] + off;
    if (!(v > 0)) throw TableError(where_cell(t, r, c) + ": temperature at or below 0 K");
    if (r > 0 && !(v > T.back()))
      throw TableError(where_cell(t, r, c) + ": temperatures must be strictly increasing (duplicate or out of order)");
    T.push_back(v);
  }
  return T;
}

static TabulatedProperty column_property(const CsvTable& t, const std::vector<double>& T, const std::string& col,
                                         const std::string& pname, void (*check)(double, const std::string&)) {
  int c = t.column(col);
  std::vector<double> y;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    double v = t.rows[r][c];
    if (check) check(v, where_cell(t, r, c));
    y.push_back(v);
  }
  return TabulatedProperty(pname, T, y);
}

double Material::cp(double T) const { return cp_a > 0 ? cp_a * std::pow(T, cp_b) : cp_const; }

std::string MaterialLibrary::default_dir() {
  if (const char* e = std::getenv("GRANSOL_DATA")) return e;
  return GRANSOL_DATA_DIR;
}

std::string MaterialLibrary::key(const std::string& a, const std::string& b) { return a < b ? a + ":" + b : b + ":" + a; }

static std::string loc(const toml::value& v, const std::string& file) {
  auto l = v.location();
  std::ostringstream os;
  os << file << ":" << l.line();
  return os.str();
}

MaterialLibrary MaterialLibrary::load(const std::string& dir) {
  const std::string file = dir + "/library.toml";
  toml::value root;
  try { root = parse_toml_file(file); } catch (const std::exception& e) { throw TableError(std::string(e.what())); }
  MaterialLibrary lib;
  const std::set<std::string> mat_keys = {"description", "table", "E_Pa", "nu", "density_kg_m3", "thermal_expansion_1_K",
                                          "cp_power_law", "cp_J_kgK", "conductivity_W_mK", "emissivity"};
  if (root.contains("materials")) {
    for (const auto& [name, mv] : toml::find(root, "materials").as_table()) {
      Material m;
      m.name = name;
      const std::string w = loc(mv, file) + ": material '" + name + "'";
      for (const auto& [k, _] : mv.as_table())
        if (!mat_keys.count(k)) throw TableError(w + ": unknown key '" + k + "'");
      m.description = toml::find_or<std::string>(mv, "description", "");
      if (mv.contains("table")) {
        CsvTable t = read_csv(dir + "/" + toml::find<std::string>(mv, "table"));
        auto T = temperature_nodes(t);
        m.E = column_property(t, T, "E_Pa", name + ".E", check_E);
        m.nu = column_property(t, T, "nu", name + ".nu", check_nu);
      } else {
        if (!mv.contains("E_Pa") || !mv.contains("nu")) throw TableError(w + ": needs 'table' or both 'E_Pa' and 'nu'");
        double E = toml::find<double>(mv, "E_Pa"), nu = toml::find<double>(mv, "nu");
        check_E(E, w + " E_Pa");
        check_nu(nu, w + " nu");
        m.E = TabulatedProperty::constant(name + ".E", E);
        m.nu = TabulatedProperty::constant(name + ".nu", nu);
      }
      m.density = toml::find_or<double>(mv, "density_kg_m3", 0.0);
      if (!(m.density > 0)) throw TableError(w + ": density_kg_m3 must be > 0");
      m.thermal_expansion = toml::find_or<double>(mv, "thermal_expansion_1_K", 0.0);
      if (mv.contains("cp_power_law")) {
        const auto& c = toml::find(mv, "cp_power_law");
        m.cp_a = toml::find<double>(c, "a");
        m.cp_b = toml::find<double>(c, "b");
      }
      m.cp_const = toml::find_or<double>(mv, "cp_J_kgK", 0.0);
      double k = toml::find_or<double>(mv, "conductivity_W_mK", 1.0);
      if (!(k > 0)) throw TableError(w + ": conductivity_W_mK must be > 0");
      double eps = toml::find_or<double>(mv, "emissivity", 0.9);
      if (!(eps > 0 && eps <= 1)) throw TableError(w + ": emissivity must lie in (0, 1]");
      m.k_solid = TabulatedProperty::constant(name + ".k_solid", k);
      m.emissivity = TabulatedProperty::constant(name + ".emissivity", eps);
      lib.materials_[name] = std::move(m);
    }
  }
  if (root.contains("pairs")) {
    for (const auto& [pname, pv] : toml::find(root, "pairs").as_table()) {
      const std::string w = loc(pv, file) + ": pair '" + pname + "'";
      auto colon = pname.find(':');
      if (colon == std::string::npos) throw TableError(w + ": pair name must be 'A:B'");
      PairProps p;
      p.a = pname.substr(0, colon);
      p.b = pname.substr(colon + 1);
      for (auto* n : {&p.a, &p.b})
        if (!lib.materials_.count(*n)) throw TableError(w + ": unknown material '" + *n + "'");
      if (pv.contains("table")) {
        CsvTable t = read_csv(dir + "/" + toml::find<std::string>(pv, "table"));
        auto T = temperature_nodes(t);
        p.e = column_property(t, T, "e", pname + ".e", check_e);
        p.mu_s = column_property(t, T, "mu_s", pname + ".mu_s", check_mu);
        p.mu_r = column_property(t, T, "mu_r", pname + ".mu_r", check_mu);
        if (t.column("e_sd", false) >= 0) p.e_sd = column_property(t, T, "e_sd", pname + ".e_sd", check_mu);
      } else {
        for (const char* k : {"e", "mu_s", "mu_r"})
          if (!pv.contains(k)) throw TableError(w + ": needs 'table' or e, mu_s and mu_r (missing '" + k + "')");
        double e = toml::find<double>(pv, "e"), ms = toml::find<double>(pv, "mu_s"), mr = toml::find<double>(pv, "mu_r");
        check_e(e, w + " e");
        check_mu(ms, w + " mu_s");
        check_mu(mr, w + " mu_r");
        p.e = TabulatedProperty::constant(pname + ".e", e);
        p.mu_s = TabulatedProperty::constant(pname + ".mu_s", ms);
        p.mu_r = TabulatedProperty::constant(pname + ".mu_r", mr);
      }
      lib.pairs_[key(p.a, p.b)] = std::move(p);
    }
  }
  return lib;
}

const Material& MaterialLibrary::material(const std::string& n) const {
  auto it = materials_.find(n);
  if (it == materials_.end()) {
    std::string known;
    for (auto& [k, _] : materials_) known += " " + k;
    throw TableError("unknown material '" + n + "' (known:" + known + ")");
  }
  return it->second;
}
bool MaterialLibrary::has_pair(const std::string& a, const std::string& b) const { return pairs_.count(key(a, b)) != 0; }
const PairProps& MaterialLibrary::pair(const std::string& a, const std::string& b) const {
  material(a);
  material(b);
  auto it = pairs_.find(key(a, b));
  if (it == pairs_.end()) throw TableError("pair '" + a + ":" + b + "' is asked for but not defined in the material library");
  return it->second;
}
std::vector<std::string> MaterialLibrary::material_names() const {
  std::vector<std::string> v;
  for (auto& [k, _] : materials_) v.push_back(k);
  return v;
}
std::vector<std::string> MaterialLibrary::pair_names() const {
  std::vector<std::string> v;
  for (auto& [k, _] : pairs_) v.push_back(k);
  return v;
}
void MaterialLibrary::set_interp(Interp m) {
  for (auto& [_, mat] : materials_) { mat.E.set_method(m); mat.nu.set_method(m); }
  for (auto& [_, p] : pairs_) { p.e.set_method(m); p.mu_s.set_method(m); p.mu_r.set_method(m); }
}
void MaterialLibrary::add_material(Material m) { materials_[m.name] = std::move(m); }
void MaterialLibrary::add_pair(PairProps p) { pairs_[key(p.a, p.b)] = std::move(p); }
void MaterialLibrary::scale_mu_r(double f) {
  for (auto& [k, P] : pairs_) {
    std::vector<double> v = P.mu_r.values();
    for (double& x : v) x *= f;
    const Interp m = P.mu_r.method();
    P.mu_r = P.mu_r.is_constant() ? TabulatedProperty::constant(P.mu_r.name(), v[0])
                                  : TabulatedProperty(P.mu_r.name(), P.mu_r.nodes(), v, m);
  }
}

double PropertyEvaluator::operator()(const TabulatedProperty& prop, double T, const std::string& owner) {
  bool clamped = false;
  double v = prop.eval(T, policy_, &clamped);
  if (clamped && !warned_.count(prop.name())) {
    warned_.insert(prop.name());
    std::ostringstream os;
    os << "warning: " << prop.name() << " evaluated at " << T << " K outside its table [" << prop.T_min() << ", "
       << prop.T_max() << "] K; clamped to the end value (reported once per property)";
    warnings_.push_back(os.str());
    std::cerr << os.str() << "\n";
  }
  return v;
}

}  // namespace gransol::materials
