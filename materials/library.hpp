#pragma once
// Material library: intrinsic properties per material and contact properties per material pair,
// each tabulated against temperature and loaded from the CSV/TOML files in materials/data.
// Units: E in Pa, density kg/m3, expansion 1/K, conductivity W/(m K), cp J/(kg K), T in K.
#include "interpolation.hpp"
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace gransol::materials {

struct TableError : std::runtime_error { using std::runtime_error::runtime_error; };

// A parsed CSV table: header names and numeric rows; comment lines start with '#'.
struct CsvTable {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  // rows[r][c]
  std::vector<int> line_of_row;           // 1-based line number in the file
  int column(const std::string& name, bool required = true) const;
};
CsvTable read_csv(const std::string& path);

struct Material {
  std::string name, description;
  TabulatedProperty E, nu;      // Pa, -
  double density = 0;           // kg/m3
  double thermal_expansion = 0; // 1/K (linear)
  // Thermal: cp(T) = a T^b (J/(kg K), T in K) or constant; solid conductivity; emissivity.
  double cp_a = 0, cp_b = 0, cp_const = 0;
  TabulatedProperty k_solid, emissivity;
  double cp(double T_K) const;
};

struct PairProps {
  std::string a, b;
  TabulatedProperty e, mu_s, mu_r;
  std::optional<TabulatedProperty> e_sd;
};

// Checks of physical admissibility shared by the loader and the case reader.
void check_E(double v, const std::string& where);
void check_nu(double v, const std::string& where);
void check_e(double v, const std::string& where);
void check_mu(double v, const std::string& where);

class MaterialLibrary {
public:
  // Loads library.toml in `dir`. Every problem throws TableError naming file, row and column.
  static MaterialLibrary load(const std::string& dir);
  static std::string default_dir();  // $GRANSOL_DATA or the source tree's materials/data

  const Material& material(const std::string& name) const;
  const PairProps& pair(const std::string& a, const std::string& b) const;  // order-free
  bool has_material(const std::string& n) const { return materials_.count(n) != 0; }
  bool has_pair(const std::string& a, const std::string& b) const;
  std::vector<std::string> material_names() const;
  std::vector<std::string> pair_names() const;
  void set_interp(Interp m);  // every property of every table

  // Programmatic additions (case-defined materials, e.g. the Table 2.3 sensitivity set).
  void add_material(Material m);
  void add_pair(PairProps p);
  // Multiplies every pair's rolling friction table by f (a case's materials.mu_r_scale).
  void scale_mu_r(double f);

private:
  static std::string key(const std::string& a, const std::string& b);
  std::map<std::string, Material> materials_;
  std::map<std::string, PairProps> pairs_;
};

// Evaluates properties under a run's out-of-range policy, warning once per property.
class PropertyEvaluator {
public:
  explicit PropertyEvaluator(OutOfRange p) : policy_(p) {}
  double operator()(const TabulatedProperty& prop, double T_K, const std::string& owner);
  OutOfRange policy() const { return policy_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
private:
  OutOfRange policy_;
  std::set<std::string> warned_;
  std::vector<std::string> warnings_;
};

}  // namespace gransol::materials
