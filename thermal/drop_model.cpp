#include "drop_model.hpp"
#include <numeric>

namespace gransol::thermal {

DropResult thesis_drop_model(const DropInputs& in) {
  DropResult r;
  const double V = std::accumulate(in.V.begin(), in.V.end(), 0.0) / in.V.size();
  const double m = 4.0 / 3.0 * M_PI * std::pow(in.D_p / 2, 3) * in.rho;
  const double As = 4 * M_PI * std::pow(in.D_p / 2, 2);
  r.Re = V * in.D_p / in.nu_air;
  r.Nu = 2 + 0.6 * std::sqrt(r.Re) * std::cbrt(in.Pr_air);
  r.h = r.Nu * in.k_air / in.D_p;
  // Eq. 3.8-3.9 as the appendix codes them: R1 = D_heater/(2 l), R2 = D_p/(2 l), ratio (D_p/D_heater).
  r.F_heater = view_factor_coaxial_disks(in.D_heater / 2, in.D_p / 2, in.l);
  r.q_rad = in.A_heater * r.F_heater * 5.67e-8 * (std::pow(in.T_heater_K, 4) - std::pow(in.T_rad_particle_K, 4));
  r.q_conv = r.h * As * (in.T_p_drop - in.T_air);
  r.T_p_impact = (r.q_rad + r.q_conv) * in.dt / (m * in.cp) + in.T_air;
  return r;
}

double lumped_drop_model(const DropInputs& in, bool with_emission) {
  const DropResult base = thesis_drop_model(in);
  const double m = 4.0 / 3.0 * M_PI * std::pow(in.D_p / 2, 3) * in.rho;
  const double As = 4 * M_PI * std::pow(in.D_p / 2, 2);
  const double C = m * in.cp;
  const double Ta = in.T_air + 273.15;
  auto f = [&](double T) {
    double q = base.h * As * (Ta - T) + in.A_heater * base.F_heater * kStefanBoltzmann * (std::pow(in.T_heater_K, 4) - std::pow(T, 4));
    if (with_emission) q -= in.eps_p * As * kStefanBoltzmann * (std::pow(T, 4) - std::pow(Ta, 4));
    return q / C;
  };
  double T = in.T_p_drop + 273.15;
  const int n = 1000;
  const double h = in.dt / n;
  for (int k = 0; k < n; ++k) {
    const double k1 = f(T), k2 = f(T + 0.5 * h * k1), k3 = f(T + 0.5 * h * k2), k4 = f(T + h * k3);
    T += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return T - 273.15;
}

}  // namespace gransol::thermal
