#include "air.hpp"
#include "library.hpp"

namespace gransol::materials {
AirProperties AirProperties::load(const std::string& dir) {
  CsvTable t = read_csv(dir + "/air_incropera_a4.csv");
  int cT = t.column("T_K"), ck = t.column("k_W_mK"), cm = t.column("mu_Pa_s"), cp = t.column("Pr");
  std::vector<double> T, k, mu, Pr;
  for (auto& r : t.rows) { T.push_back(r[cT]); k.push_back(r[ck]); mu.push_back(r[cm]); Pr.push_back(r[cp]); }
  return {TabulatedProperty("air.k", T, k), TabulatedProperty("air.mu", T, mu), TabulatedProperty("air.Pr", T, Pr)};
}
}  // namespace gransol::materials
