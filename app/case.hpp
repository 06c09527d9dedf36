#pragma once
// A case: one TOML file (plus --set overrides) resolved into everything a run needs, checked in
// full before any step runs. Keys carry their SI unit in their name (_m, _s, _K, _Pa, _kg_m3).
#include "checked_toml.hpp"
#include "dem/insertion.hpp"
#include "dem/system.hpp"
#include "materials/library.hpp"
#include <map>
#include <string>
#include <vector>

namespace gransol::app {

struct RunSpec {
  std::string name = "run";
  double duration_s = 0.1;
  double dt_s = 1e-6;
  uint64_t seed = 1;
  double dt_max_rayleigh_fraction = 0.25;  // refuse dt above this fraction of the Rayleigh time
  bool force_dt = false;
  // Particles the run holds once it is steady, if known (for `gransol info`'s cost only; 0 = use
  // the first fill). A continuous inflow fills the plane far beyond the first fill (Chapter 3: the
  // first fill is 22k particles, the steady bed about 190k), so the first fill alone under-prices it.
  double particles_estimate = 0;
  std::string particles_estimate_source;  // where the estimate comes from (free text, printed)
  // A checkpoint whose particles and contact history start the run at t = 0 (a warm start), or ""
  // to start empty. Path relative to the case file. The particles keep their positions,
  // velocities, sizes, masses and contact history; their temperature and elastic compliances are
  // this case's (so a bed settled at 23 C can start a run at 800 C); one-off insertions are
  // skipped, repeating ones run from t = 0. (docs/cases/incline_hightemp.md, "Warm start")
  std::string initial_state_file;
};

struct OutputSpec {
  double snapshot_interval_s = 0;    // 0: none
  double timeseries_interval_s = 1e-3;
  double checkpoint_interval_s = 0;  // 0: none (a final checkpoint is still written)
  double progress_interval_s = 10;   // wall-clock seconds
  // Factor from the modelled domain to the one a measurement saw, for the mass flows in
  // summary.json (dimensionless): 2 for the thesis's half-width Chapter 3 model (section 3.4:
  // "multiplied by two"), b_in / strip width for the quick strip.
  double mass_flow_scale = 1;
};

struct InsertSpec {
  dem::InsertionRegion region;
  dem::SizeDistribution dist;
  std::string material;
};

// Thermal settings read here so that the whole case is checked at once; used by coupling/.
struct ThermalSpec {
  bool enabled = false;
  std::map<std::string, double> num;       // validated numeric settings (see case.cpp for the list)
  std::map<std::string, std::string> str;  // validated string settings
  std::map<std::string, bool> flag;
  std::vector<std::map<std::string, double>> wall_bc;  // per wall
  std::vector<std::string> wall_bc_kind;               // adiabatic | temperature | flux
};

struct Case {
  std::string file, text;  // the resolved case text (after --set), kept in every output file
  RunSpec run;
  OutputSpec output;
  dem::DemSettings dem;
  materials::MaterialLibrary lib;
  materials::Interp interp = materials::Interp::Linear;
  materials::OutOfRange out_of_range = materials::OutOfRange::Clamp;
  double temperature_K = 296.15;  // temperature of the fixed-temperature properties
  double E_scale = 1.0;           // all Young's moduli multiplied by this (quick variants)
  std::vector<std::string> material_names;  // index -> library name
  std::vector<dem::WallElement> walls;
  std::vector<std::string> wall_names;
  std::vector<InsertSpec> inserts;
  std::vector<dem::OutletPlane> outlets;
  ThermalSpec thermal;
  int material_index(const std::string& name);
};

// Reads and checks a case. overrides: "section.key=value" (TOML literal value).
Case load_case(const std::string& path, const std::vector<std::string>& overrides = {});
Case load_case_text(const std::string& text, const std::string& name, const std::vector<std::string>& overrides = {});

// The case-file names of the rolling-friction forms (contact.cdt_normalisation,
// contact.epsd2_stiffness; dem/contact_law.hpp), as the reader takes them and summary.json records them.
inline const char* cdt_normalisation_name(dem::CdtNormalisation c) {
  return c == dem::CdtNormalisation::Liggghts ? "liggghts" : "shear_plane";
}
inline const char* epsd2_stiffness_name(dem::Epsd2Stiffness s) { return s == dem::Epsd2Stiffness::Tangential ? "tangential" : "ai"; }

// A case text parsed as TOML; a parse error is a CaseError.
toml::value parse_case_toml(const std::string& text, const std::string& name);

// The case text with keys removed (unsets, "a.b.c" or "insert.0.key") and then set ("a.b.c=value",
// TOML literal): how `gransol diagnose` applies a candidate effect. Returns TOML text.
std::string apply_overlay(const std::string& text, const std::string& name, const std::vector<std::string>& sets,
                          const std::vector<std::string>& unsets);

// Builds the DEM system of a case (materials resolved at the case temperature), without inserting.
dem::DemSystem build_system(Case& c);
// Compliance pair (1-nu^2)/E, 2(2-nu)(1+nu)/E of a material at T with the case's E scale.
std::pair<double, double> compliances(const Case& c, const std::string& material, double T_K);
// Smallest Rayleigh time over the particle materials and sizes of the case (s).
double case_rayleigh_time(const Case& c);
// Particle count of the first fill (estimate from the insertion volumes and phi).
double estimate_particles(const Case& c);

}  // namespace gransol::app
