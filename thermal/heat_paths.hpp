#pragma once
// Heat-transfer paths of a particle, one small documented function each, with its source.
// SI units: W, W/K, W/(m K), m, K. Nothing here knows about DEM data structures.
#include <cmath>

namespace gransol::thermal {

constexpr double kStefanBoltzmann = 5.670374419e-8;  // W/(m^2 K^4), CODATA 2018

// Harmonic mean of two solid conductivities (series combination of the two halves of a contact).
inline double harmonic_conductivity(double k1, double k2) { return 2.0 * k1 * k2 / (k1 + k2); }

// Solid conduction through a contact spot of radius a: H = 2 k_s a (Batchelor & O'Brien,
// Proc. R. Soc. A 355 (1977) 313, Eq. 4.10 for a << R), k_s the harmonic mean of both sides.
inline double contact_conductance(double k1, double k2, double a) { return 2.0 * harmonic_conductivity(k1, k2) * a; }

// Hertz contact radius at normal force F: a = (3 F R* / (4 E*))^(1/3) (Johnson 1985, Eq. 4.22).
inline double hertz_contact_radius(double F, double R_eff, double E_eff) {
  return F > 0 ? std::cbrt(3.0 * F * R_eff / (4.0 * E_eff)) : 0.0;
}

// When E was scaled down to speed the flow up, the simulated contact spot is too large. At the
// same force the real spot is a_real = a_sim (E*_sim / E*_real)^(1/3) (Morris, Pannala, Ma & Hrenya,
// Int. J. Heat Mass Transf. 89 (2015/2016) correction), which is the a_real of Eq. above at E*_real.
inline double corrected_contact_radius(double a_sim, double E_sim, double E_real) {
  return a_sim * std::cbrt(E_sim / E_real);
}

// Particle-fluid-particle conduction across the gas lens near a sphere and a plane
// (surrounding-fluid-layer model: Rong & Horio, 2nd Int. Conf. CFD in Minerals and Process
// Industries, 1999; Morris et al. 2015). The sphere (radius R, centre at height h above the
// plane, h may be < R when touching) is wrapped in a fluid layer of outer radius R_f = R (1 + zeta);
// heat crosses the gap d(r) = h - sqrt(R^2 - r^2) (floored at l_min, of the order of the gas mean
// free path or the surface roughness) for r from the contact-spot radius to the radius where the
// layer meets the plane. H = int 2 pi k_g r dr / max(d(r), l_min), integrated in closed form with
// u = sqrt(R^2 - r^2): int u du / (h - u) = -u - h ln(h - u).
double gas_gap_conductance_sphere_plane(double k_g, double R, double h, double zeta, double l_min);

// Two spheres of radius R (use R = 2 R* for unequal spheres, an approximation) at centre distance
// D: by symmetry the mid-plane is isothermal and each half is a sphere-plane gap at h = D/2, in
// series: H = H_sp(h = D/2) / 2.
inline double gas_gap_conductance_sphere_sphere(double k_g, double R, double D, double zeta, double l_min) {
  return 0.5 * gas_gap_conductance_sphere_plane(k_g, R, 0.5 * D, zeta, l_min);
}

// Convection to air, Ranz & Marshall (1952), thesis Eq. 3.6-3.7: Nu = 2 + 0.6 Re^(1/2) Pr^(1/3),
// Re = |v| d / nu_air; returns the coefficient h = Nu k_air / d (W/(m^2 K)).
inline double ranz_marshall_h(double speed, double d, double k_air, double mu_air, double rho_air, double Pr) {
  const double Re = rho_air * speed * d / mu_air;
  return (2.0 + 0.6 * std::sqrt(Re) * std::cbrt(Pr)) * k_air / d;
}

// Grey-body exchange with large surroundings: Q = eps sigma A (T_s^4 - T^4) (W, into the particle).
inline double radiation_to_surroundings(double eps, double A, double T, double T_s) {
  return eps * kStefanBoltzmann * A * (T_s * T_s * T_s * T_s - T * T * T * T);
}

// View factor between coaxial parallel disks, thesis Eq. 3.8-3.9 (Incropera Table 13.2):
// F_ij = 1/2 (S - sqrt(S^2 - 4 (r_j / r_i)^2)), S = 1 + (1 + R_j^2) / R_i^2, R_i = r_i / l, R_j = r_j / l.
inline double view_factor_coaxial_disks(double r_i, double r_j, double l) {
  const double Ri = r_i / l, Rj = r_j / l;
  const double S = 1.0 + (1.0 + Rj * Rj) / (Ri * Ri);
  return 0.5 * (S - std::sqrt(S * S - 4.0 * (r_j / r_i) * (r_j / r_i)));
}

// Short-range radiation between neighbouring particles inside a bed. Damkoehler's radiative
// conductivity of a packed bed, k_r = 4 sigma eps / (2 - eps) d T^3 (Damkoehler 1937, as quoted by
// Kunii & Smith, AIChE J. 6 (1960) 71), converted to a conductance per neighbour pair by the
// cubic-lattice equivalence k = H / d: H_rad = k_r d.
inline double bed_radiation_conductance(double eps, double d, double T_mean) {
  const double kr = 4.0 * kStefanBoltzmann * eps / (2.0 - eps) * d * T_mean * T_mean * T_mean;
  return kr * d;
}

// Specific heat and enthalpy of the power-law fit cp = a T^b (J/(kg K)); h(T) = a T^(b+1)/(b+1) (J/kg).
struct HeatCapacity {
  double a = 0, b = 0, c_const = 0;  // cp = a T^b if a > 0, else c_const
  double cp(double T) const { return a > 0 ? a * std::pow(T, b) : c_const; }
  double enthalpy(double T) const { return a > 0 ? a * std::pow(T, b + 1) / (b + 1) : c_const * T; }
  double temperature(double h) const { return a > 0 ? std::pow(h * (b + 1) / a, 1.0 / (b + 1)) : h / c_const; }
};

// Closed-form temperature of a body cooling by radiation only (no convection), C dT/dt =
// -eps sigma A (T^4 - Ts^4), with constant C: t(T) = C/(4 eps sigma A Ts^3) [ln((T+Ts)/(T-Ts)) - ln((T0+Ts)/(T0-Ts))
// + 2 (atan(T/Ts) - atan(T0/Ts))]. Returns t for a given T (invert numerically if needed).
double radiative_cooling_time(double C, double eps, double A, double T0, double T, double Ts);

}  // namespace gransol::thermal
