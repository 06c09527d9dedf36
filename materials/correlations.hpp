#pragma once
// Closed-form material correlations, each a free function with its source.
#include <cmath>
#include <vector>

namespace gransol::materials {

// Spriggs' porosity correlations, thesis Eq. 2.6-2.9.
struct SpriggsParams {
  double E0_Pa, G0_Pa, nu0, b_e, b_g;
};
// Table 2.7 as fitted. The table prints nu0 = 3.07, which cannot be a Poisson ratio; 0.307 is
// consistent with Eq. 2.8 and Table 2.6 (see docs/materials.md), and is what this default holds.
inline SpriggsParams spriggs_table2_7() { return {288.84e9, 111.19e9, 0.307, 5.11, 4.63}; }
inline double porosity(double rho_specimen, double rho_theoretical) { return 1.0 - rho_specimen / rho_theoretical; }  // Eq. 2.9
inline double spriggs_E(const SpriggsParams& s, double p) { return s.E0_Pa * std::exp(-s.b_e * p); }             // Eq. 2.6
inline double spriggs_G(const SpriggsParams& s, double p) { return s.G0_Pa * std::exp(-s.b_g * p); }             // Eq. 2.7
inline double spriggs_nu(const SpriggsParams& s, double p) {                                                     // Eq. 2.8
  return (s.nu0 + 1.0) * std::exp(-(s.b_e - s.b_g) * p) - 1.0;
}

// Diameter change by linear thermal expansion (section 3.2.2.1): d = d0 (1 + alpha (T - T0)).
inline double expanded_diameter(double d0, double alpha, double T, double T0) { return d0 * (1.0 + alpha * (T - T0)); }

// Effective diameter d_eff = 4A/P (Eq. 2.1) of a thermally expanded particle, with
// A = A0 (1 + 2 alpha dT) (Eq. 3.5) and P = P0 (1 + alpha dT) (Eq. 3.4).
inline double expanded_deff(double deff0, double alpha, double dT) {
  return deff0 * (1.0 + 2.0 * alpha * dT) / (1.0 + alpha * dT);
}

// Dry air at 1 atm as an ideal gas: rho = p M / (R T), M = 0.028964 kg/mol.
inline double air_density(double T_K, double p_Pa = 101325.0) { return p_Pa * 0.028964 / (8.314462618 * T_K); }

}  // namespace gransol::materials
