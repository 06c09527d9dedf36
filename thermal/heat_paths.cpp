#include "heat_paths.hpp"
#include <algorithm>

namespace gransol::thermal {

double gas_gap_conductance_sphere_plane(double k_g, double R, double h, double zeta, double l_min) {
  const double Rf = R * (1.0 + zeta);
  if (h >= Rf) return 0.0;  // the fluid layer does not reach the plane
  // Outer radius: where the layer sphere meets the plane, at most R.
  const double r_out = std::min(R, std::sqrt(Rf * Rf - h * h));
  // Inner radius: the contact spot (geometric chord) when touching.
  const double r_in = h < R ? std::sqrt(R * R - h * h) : 0.0;
  if (r_out <= r_in) return 0.0;
  // Gap d(r) = h - sqrt(R^2 - r^2) >= l_min  <=>  r >= r_min.
  const double u_min_gap = h - l_min;  // u where the gap equals l_min
  double r_min = r_in;
  if (u_min_gap < R) r_min = std::max(r_in, std::sqrt(std::max(0.0, R * R - u_min_gap * u_min_gap)));
  r_min = std::min(r_min, r_out);
  double H = 0;
  // Flat part: gap floored at l_min for r in [r_in, r_min].
  H += M_PI * k_g * (r_min * r_min - r_in * r_in) / l_min;
  // Curved part: 2 pi k_g int_{r_min}^{r_out} r dr / (h - sqrt(R^2 - r^2)).
  if (r_out > r_min) {
    auto F = [h](double u) { return -u - h * std::log(h - u); };
    const double u_a = std::sqrt(std::max(0.0, R * R - r_min * r_min));  // larger u at smaller r
    const double u_b = std::sqrt(std::max(0.0, R * R - r_out * r_out));
    H += 2.0 * M_PI * k_g * (F(u_a) - F(u_b));
  }
  return H;
}

double radiative_cooling_time(double C, double eps, double A, double T0, double T, double Ts) {
  const double k = eps * kStefanBoltzmann * A;
  if (Ts <= 0) return C / (3.0 * k) * (1.0 / (T * T * T) - 1.0 / (T0 * T0 * T0));
  auto G = [Ts](double x) { return std::log((x + Ts) / (x - Ts)) + 2.0 * std::atan(x / Ts); };
  return C / (4.0 * k * Ts * Ts * Ts) * (G(T) - G(T0));
}

}  // namespace gransol::thermal
