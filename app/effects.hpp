#pragma once
// The candidate-effect library of `gransol diagnose` (docs/diagnosis.md): each effect is a named,
// documented change to a case (keys set and removed), with strength levels where it has a
// strength, and a test of whether it applies to the case at hand.
#include <string>
#include <vector>

namespace gransol::app {

struct EffectSettings {
  std::string side_wall_pair = "carbobead_cp:side_wall";  // pair whose mu_s the side-wall-friction effect sets
  std::string distribution = "table3_8_region1";         // size mix the polydispersity effect restores
};

struct Effect {
  std::string name, description, strength_name, strength_unit;
  std::vector<double> levels;  // strengths run for the fit; one level {1} for a switch
  bool has_strength() const { return levels.size() > 1; }
  // Filled by make_overlay.
  std::vector<std::string> sets, unsets;  // with "{s}" standing for the strength in sets
};

// The built-in library (at least the eleven of issue 8; "rolling" covers model and mu_r).
std::vector<Effect> builtin_effects();
// A user effect from an overlay file:
//   [effect] name, description, set = ["a.b=value", ...] ("{s}" = strength), unset = [...],
//            strength_levels = [..] (optional; a switch without), strength_name, strength_unit
Effect read_effect_file(const std::string& path);

// The case keys an effect sets and removes on a given case text, at strength s; a non-empty
// reason when it cannot apply (e.g. gas-gap conduction in a run without heat transfer) or when
// the case already has it.
struct Overlay { std::vector<std::string> sets, unsets; std::string not_applicable; };
Overlay make_overlay(const Effect& e, const std::string& case_text, const std::string& case_name, double s,
                     const EffectSettings& st);

}  // namespace gransol::app
