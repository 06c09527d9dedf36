#pragma once
// Air properties against temperature (Incropera Table A.4, materials/data/air_incropera_a4.csv).
#include "interpolation.hpp"
#include <string>

namespace gransol::materials {
struct AirProperties {
  TabulatedProperty k, mu, Pr;  // W/(m K), Pa s, -
  static AirProperties load(const std::string& dir);
  double conductivity(double T) const { return k.eval(T); }
  double viscosity(double T) const { return mu.eval(T); }
  double prandtl(double T) const { return Pr.eval(T); }
};
}  // namespace gransol::materials
