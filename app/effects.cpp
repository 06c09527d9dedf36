#include "effects.hpp"
#include "case.hpp"
#include "checked_toml.hpp"
#include "materials/toml_text.hpp"
#include "materials/library.hpp"
#include <cmath>
#include <fstream>
#include <sstream>

namespace gransol::app {

std::vector<Effect> builtin_effects() {
  std::vector<Effect> v;
  auto add = [&](std::string n, std::string d, std::vector<double> lv, std::string sn = "", std::string su = "") {
    Effect e;
    e.name = std::move(n);
    e.description = std::move(d);
    e.levels = std::move(lv);
    e.strength_name = std::move(sn);
    e.strength_unit = std::move(su);
    v.push_back(e);
  };
  add("rolling_friction", "CDT rolling friction (thesis Eq. 2.13) replaces none or EPSD2; strength: mu_r as a multiple of Tables 3.4-3.5",
      {0.5, 1.0}, "mu_r_scale", "-");
  add("property_temperature_dependence", "properties from Tables 3.4-3.5 at the inlet temperature instead of room-temperature constants",
      {1.0});
  add("two_way_coupling", "contact properties follow each contact's temperature (two-way coupling) instead of staying fixed", {1.0});
  add("gas_gap_conduction", "particle-fluid-particle and particle-fluid-wall conduction through the gas lens (thermal/heat_paths.hpp)", {1.0});
  add("side_wall_friction", "the side wall gets sliding friction (frictionless in the baseline); strength: particle-wall mu_s", {0.5, 1.016},
      "mu_s", "-");
  add("polydispersity", "the measured size mix (Table 3.8) replaces the mean diameter (dt scaled by d_min / d_mean to keep dt / t_R)", {1.0});
  add("thermal_expansion", "radii follow temperature by the linear expansion coefficient (Table 2.7 basis, +0.18% at 800 C)", {1.0});
  add("air_drag", "still-air drag on every particle (Schiller-Naumann), air at the ambient temperature", {1.0});
  add("radiation", "radiation to the surroundings from the free surface and through the bed (Eq. 3.8-3.9; Damkoehler)", {1.0});
  add("cohesion", "constant-force cohesion while in contact (agglomeration at high temperature); strength: Bond number", {1.0, 2.0},
      "cohesion_bond_number", "-");
  return v;
}

Effect read_effect_file(const std::string& path) {
  toml::value root;
  try { root = materials::parse_toml_file(path); } catch (const std::exception& e) {
    throw CaseError(path + ": effect file does not parse as TOML: " + e.what());
  }
  Section top(root, "", path);
  Section s = top.sub("effect");
  Effect e;
  e.name = s.str_req("name");
  e.description = s.str("description", "user effect from " + path);
  std::vector<double> lv;
  if (s.has("strength_levels")) lv = s.nums("strength_levels");
  e.levels = lv.empty() ? std::vector<double>{1.0} : lv;
  for (size_t k = 1; k < e.levels.size(); ++k)
    if (!(e.levels[k] > e.levels[k - 1]) || !(e.levels[0] > 0))
      throw CaseError(s.where("strength_levels") + ": strength levels must be positive and increasing");
  e.strength_name = s.str("strength_name", "");
  e.strength_unit = s.str("strength_unit", "");
  const auto& raw = s.raw();
  auto strings = [&](const char* k) {
    std::vector<std::string> out;
    if (!raw.contains(k)) return out;
    s.mark(k);
    try { out = toml::find<std::vector<std::string>>(raw, k); } catch (const std::exception&) {
      throw CaseError(s.where(k) + ": expected an array of strings");
    }
    return out;
  };
  e.sets = strings("set");
  e.unsets = strings("unset");
  for (auto& x : e.sets)
    if (x.find('=') == std::string::npos) throw CaseError(s.where("set") + ": '" + x + "' is not key=value");
  s.finish();
  top.finish();
  if (e.sets.empty() && e.unsets.empty()) throw CaseError(s.where("set") + ": an effect must set or unset at least one key");
  return e;
}

namespace {
std::string fmt(double v) {
  std::ostringstream o;
  o.precision(12);
  o << v;
  std::string s = o.str();
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}
std::string str_at(const toml::value& root, const std::string& sec, const std::string& key, const std::string& def) {
  if (!root.contains(sec) || !root.at(sec).is_table() || !root.at(sec).contains(key)) return def;
  const auto& v = root.at(sec).at(key);
  return v.is_string() ? v.as_string().str : def;
}
bool flag_at(const toml::value& root, const std::string& sec, const std::string& key, bool def) {
  if (!root.contains(sec) || !root.at(sec).is_table() || !root.at(sec).contains(key)) return def;
  const auto& v = root.at(sec).at(key);
  return v.is_boolean() ? v.as_boolean() : def;
}
double num_at(const toml::value& v, const std::string& key, double def) {
  if (!v.is_table() || !v.contains(key)) return def;
  const auto& x = v.at(key);
  return x.is_floating() ? x.as_floating() : x.is_integer() ? double(x.as_integer()) : def;
}
}  // namespace

Overlay make_overlay(const Effect& e, const std::string& case_text, const std::string& case_name, double s, const EffectSettings& st) {
  Overlay o;
  const toml::value root = parse_case_toml(case_text, case_name);
  const bool thermal = root.contains("thermal") && flag_at(root, "thermal", "enabled", true);
  const std::string coupling = str_at(root, "thermal", "coupling", "two_way");
  const double T_case = root.contains("materials") ? num_at(root.at("materials"), "temperature_K", 296.15) : 296.15;
  const std::string S = fmt(s);
  auto need_thermal = [&]() {
    if (!thermal) o.not_applicable = "the case has no heat transfer ([thermal] absent or disabled)";
    return thermal;
  };
  const std::string& n = e.name;
  if (n == "rolling_friction") {
    if (str_at(root, "contact", "rolling", "cdt") == "cdt" && s == 1.0) o.not_applicable = "the case already uses CDT at the tables' mu_r";
    o.sets = {"contact.rolling=\"cdt\"", "materials.mu_r_scale=" + S};
  } else if (n == "property_temperature_dependence") {
    // The inlet temperature: the first insertion region's.
    double T_in = T_case;
    if (root.contains("insert") && root.at("insert").is_array() && !root.at("insert").as_array().empty())
      T_in = num_at(root.at("insert").as_array()[0], "temperature_K", T_case);
    if (std::fabs(T_in - T_case) < 1e-9) o.not_applicable = "the case's properties are already those of the inlet temperature";
    o.sets = {"materials.temperature_K=" + fmt(T_in)};
  } else if (n == "two_way_coupling") {
    if (need_thermal() && coupling == "two_way") o.not_applicable = "the case is already two-way coupled";
    o.sets = {"thermal.coupling=\"two_way\"", "thermal.thermal_expansion=false"};
    if (coupling == "two_way") o.sets.pop_back();
  } else if (n == "gas_gap_conduction") {
    if (need_thermal() && flag_at(root, "thermal", "gas_gap_conduction", true)) o.not_applicable = "gas-gap conduction is already on";
    o.sets = {"thermal.gas_gap_conduction=true"};
  } else if (n == "side_wall_friction") {
    bool has = false;
    if (root.contains("materials") && root.at("materials").contains("pair") && root.at("materials").at("pair").contains(st.side_wall_pair))
      has = true;
    if (!has) o.not_applicable = "the case defines no pair '" + st.side_wall_pair + "' for a side wall";
    o.sets = {"materials.pair." + st.side_wall_pair + ".mu_s=" + S};
  } else if (n == "polydispersity") {
    bool any = false;
    if (root.contains("insert") && root.at("insert").is_array()) {
      const auto& arr = root.at("insert").as_array();
      for (size_t k = 0; k < arr.size(); ++k)
        if (arr[k].contains("diameter_m")) {
          any = true;
          o.unsets.push_back("insert." + std::to_string(k) + ".diameter_m");
          o.sets.push_back("insert." + std::to_string(k) + ".distribution=\"" + st.distribution + "\"");
        }
    }
    if (!any) o.not_applicable = "no insertion region uses a single diameter";
    // The mix's smallest particles have a shorter Rayleigh time (t_R ~ R): the time step shrinks
    // by d_min / d_single so that dt / t_R of the smallest particle stays what the case chose for
    // its single diameter (the mix at the case's dt was found unstable: 20% overlaps).
    if (any) {
      double d_single = INFINITY;
      for (auto& in : root.at("insert").as_array()) d_single = std::min(d_single, num_at(in, "diameter_m", INFINITY));
      double d_min = INFINITY;
      try {
        const auto sd = materials::parse_toml_file(materials::MaterialLibrary::default_dir() + "/size_distributions.toml");
        if (sd.contains("discrete") && sd.at("discrete").contains(st.distribution))
          for (double d : toml::find<std::vector<double>>(sd.at("discrete").at(st.distribution), "d_m")) d_min = std::min(d_min, d);
      } catch (const std::exception&) {
      }
      const double dt = root.contains("run") ? num_at(root.at("run"), "dt_s", NAN) : NAN;
      if (std::isfinite(d_min) && std::isfinite(d_single) && d_min < d_single && std::isfinite(dt))
        o.sets.push_back("run.dt_s=" + fmt(dt * d_min / d_single));
    }
  } else if (n == "thermal_expansion") {
    if (need_thermal() && coupling == "two_way" && flag_at(root, "thermal", "thermal_expansion", true))
      o.not_applicable = "thermal expansion is already on";
    o.sets = {"thermal.thermal_expansion=true"};
    if (coupling != "two_way") o.sets.insert(o.sets.end(), {"thermal.coupling=\"two_way\"", "thermal.follow=\"expansion_only\""});
  } else if (n == "air_drag") {
    if (root.contains("drag") && flag_at(root, "drag", "enabled", true)) o.not_applicable = "the case already has air drag";
    double Ta = T_case;
    if (thermal) Ta = num_at(root.at("thermal"), "ambient_T_K", T_case);
    o.sets = {"drag.enabled=true", "drag.air_T_K=" + fmt(Ta)};
  } else if (n == "radiation") {
    if (need_thermal() && flag_at(root, "thermal", "radiation_surroundings", true) && flag_at(root, "thermal", "radiation_in_bed", true))
      o.not_applicable = "radiation is already on";
    o.sets = {"thermal.radiation_surroundings=true", "thermal.radiation_in_bed=true"};
  } else if (n == "cohesion") {
    if (root.contains("contact") && num_at(root.at("contact"), "cohesion_bond_number", 0) > 0) o.not_applicable = "the case already has cohesion";
    o.sets = {"contact.cohesion_bond_number=" + S};
  } else {
    // A user effect: substitute the strength.
    for (auto x : e.sets) {
      for (size_t p; (p = x.find("{s}")) != std::string::npos;) x.replace(p, 3, S);
      o.sets.push_back(x);
    }
    o.unsets = e.unsets;
  }
  if (o.not_applicable.empty()) {
    // The changed case must still be a valid case, and must differ from the original.
    try {
      const std::string t = apply_overlay(case_text, case_name, o.sets, o.unsets);
      load_case_text(t, case_name + " + " + e.name);
    } catch (const std::exception& ex) {
      o.not_applicable = std::string("the changed case is not valid: ") + ex.what();
    }
  }
  return o;
}

}  // namespace gransol::app
