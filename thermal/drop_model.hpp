#pragma once
// The drop-test heat-loss estimate of thesis section 3.2.2.3 (MATLAB in Appendix A.3.2.1), and a
// time-integrated lumped-capacitance model of the same fall for comparison.
#include "heat_paths.hpp"
#include <vector>

namespace gransol::thermal {

struct DropInputs {
  // Defaults: the inputs printed in Appendix A.3.2.1 (the 600 C particle-alumina test).
  double T_p_drop = 629.844;      // particle temperature at release (printed; degrees C)
  double T_impact = 592.318;      // impact-plane temperature (degrees C), unused by the model
  double T_air = 343.344;         // air temperature (degrees C)
  double dt = 10e-3;              // s, fall time
  double D_heater = 3.5 * 0.0254; // m, effective heater diameter
  double l = 2.25 * 0.0254;       // m, heater-particle distance
  double nu_air = 76.37e-6;       // m2/s
  double Pr_air = 0.702;
  double k_air = 54.9e-3;         // W/(m K)
  double cp = 1100;               // J/(kg K)
  std::vector<double> V = {0.8183, 0.9610, 1.1033, 1.0193, 1.0338, 1.04, 1.0581, 1.0193, 1.082, 1.0411};  // m/s
  double D_p = 425.2183e-6;       // m
  double rho = 3270;              // kg/m3
  double A_heater = 0.00258064;   // m2
  double T_heater_K = 1673.15;    // K
  double T_rad_particle_K = 512.15;  // K, the particle temperature the appendix puts in the radiation term
  double eps_p = 0.85;            // emissivity for the lumped model's own emission (not in the appendix)
};

struct DropResult {
  double h, Re, Nu, F_heater, q_rad, q_conv, T_p_impact;  // W/(m2 K), -, -, -, W, W, degrees C
};

// Exactly what the appendix computes: T_p,impact = (q_rad + q_conv) dt / (m cp) + T_air, with
// q_conv = h A_s (T_p,drop - T_air) and q_rad = A_heater F sigma (T_heater^4 - 512.15^4).
DropResult thesis_drop_model(const DropInputs& in);

// m cp dT/dt = h A_s (T_air - T) + A_heater F sigma (T_heater^4 - T^4) * (A_s-weighted reciprocity)
//            - eps A_s sigma (T^4 - T_air^4), integrated from T_p,drop over dt (RK4, 1000 steps).
// Radiation from the heater enters as A_heater F_heater->particle sigma (T_h^4 - T^4), as the
// appendix writes it. Returns the impact temperature in degrees C.
double lumped_drop_model(const DropInputs& in, bool with_emission = true);

}  // namespace gransol::thermal
