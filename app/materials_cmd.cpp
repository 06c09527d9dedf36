// gransol materials list | eval
#include "dem/contact_law.hpp"
#include "materials/library.hpp"
#include <cstdio>
#include <iostream>

using namespace gransol::materials;

int cmd_materials_list() {
  auto lib = MaterialLibrary::load(MaterialLibrary::default_dir());
  std::cout << "materials:\n";
  for (auto& n : lib.material_names()) {
    const auto& m = lib.material(n);
    std::cout << "  " << n << "  (" << m.description << "; E over " << m.E.nodes().size() << " temperature(s) "
              << m.E.T_min() << "-" << m.E.T_max() << " K)\n";
  }
  std::cout << "pairs:\n";
  for (auto& n : lib.pair_names()) std::cout << "  " << n << "\n";
  return 0;
}

int cmd_materials_eval(const std::string& pair, const std::vector<double>& Ts, bool json, const std::string& interp) {
  auto lib = MaterialLibrary::load(MaterialLibrary::default_dir());
  lib.set_interp(parse_interp(interp));
  auto c = pair.find(':');
  if (c == std::string::npos) { std::cerr << "gransol: error: --pair must be A:B\n"; return 2; }
  const std::string a = pair.substr(0, c), b = pair.substr(c + 1);
  const auto& A = lib.material(a);
  const auto& B = lib.material(b);
  const auto& P = lib.pair(a, b);
  PropertyEvaluator ev(OutOfRange::Clamp);
  if (json) std::printf("{\"pair\": \"%s\", \"interpolation\": \"%s\", \"values\": [", pair.c_str(), interp.c_str());
  for (size_t i = 0; i < Ts.size(); ++i) {
    const double T = Ts[i];
    const double Ea = ev(A.E, T, a), nua = ev(A.nu, T, a), Eb = ev(B.E, T, b), nub = ev(B.nu, T, b);
    const double e = ev(P.e, T, pair), ms = ev(P.mu_s, T, pair), mr = ev(P.mu_r, T, pair);
    const double Ee = gransol::dem::effective_modulus(Ea, nua, Eb, nub), Ge = gransol::dem::effective_shear_modulus(Ea, nua, Eb, nub);
    if (json)
      std::printf("%s{\"T_K\": %.10g, \"E_a_Pa\": %.10g, \"nu_a\": %.10g, \"E_b_Pa\": %.10g, \"nu_b\": %.10g, \"e\": %.10g, "
                  "\"mu_s\": %.10g, \"mu_r\": %.10g, \"E_eff_Pa\": %.10g, \"G_eff_Pa\": %.10g}",
                  i ? ", " : "", T, Ea, nua, Eb, nub, e, ms, mr, Ee, Ge);
    else
      std::printf("T = %g K: E_%s = %.4g Pa, nu_%s = %.4g, E_%s = %.4g Pa, nu_%s = %.4g, e = %.4g, mu_s = %.4g, mu_r = %.4g\n", T,
                  a.c_str(), Ea, a.c_str(), nua, b.c_str(), Eb, b.c_str(), nub, e, ms, mr);
  }
  if (json) std::printf("]}\n");
  return 0;
}
