#pragma once
// Contact laws as small stateless kernels over named parameter structs, so a test can call each
// one directly. They follow LIGGGHTS 3.8 "hertz tangential history" with CDT or EPSD2 rolling
// friction, which the thesis used (sections 2.3.2, 3.2.1). SI units: m, kg, s, N, Pa.
#include "vec3.hpp"
#include <cmath>
#include <limits>

namespace gransol::dem {

enum class RollingModel { None, CDT, EPSD2 };

// Effective (contact) Young's modulus, thesis Eq. 3.2: 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j.
// Written with per-body compliances so per-particle values can be precomputed.
inline double normal_compliance(double E, double nu) { return (1.0 - nu * nu) / E; }
// Effective shear modulus, thesis Eq. 3.3: 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j.
inline double shear_compliance(double E, double nu) { return 2.0 * (2.0 - nu) * (1.0 + nu) / E; }
inline double effective_modulus(double Ei, double nui, double Ej, double nuj) {
  return 1.0 / (normal_compliance(Ei, nui) + normal_compliance(Ej, nuj));
}
inline double effective_shear_modulus(double Ei, double nui, double Ej, double nuj) {
  return 1.0 / (shear_compliance(Ei, nui) + shear_compliance(Ej, nuj));
}
// Equivalent radius, thesis Eq. 2.14 (a wall has infinite radius: R* = R_i).
inline double effective_radius(double Ri, double Rj) { return Ri * Rj / (Ri + Rj); }
inline double effective_mass(double mi, double mj) { return mi * mj / (mi + mj); }

// Damping ratio from restitution, thesis Eq. 3.1: beta = ln(e) / sqrt(ln^2(e) + pi^2) (<= 0).
inline double restitution_beta(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return l / std::sqrt(l * l + M_PI * M_PI);
}

// Hertz-Mindlin coefficients at overlap delta, as LIGGGHTS normal_model_hertz and
// tangential_model_history compute them (Di Renzo & Di Maio 2004; Tsuji et al. 1992 damping):
//   Sn = 2 E* sqrt(R* delta), St = 8 G* sqrt(R* delta), kn = 4/3 E* sqrt(R* delta), kt = St,
//   gamma_n = -2 sqrt(5/6) beta sqrt(Sn m*), gamma_t = -2 sqrt(5/6) beta sqrt(St m*).
struct HertzCoeffs {
  double kn, kt, gamma_n, gamma_t;  // N/m, N/m, kg/s, kg/s
};
inline HertzCoeffs hertz_coefficients(double E_eff, double G_eff, double R_eff, double m_eff, double beta,
                                      double delta) {
  const double sq = std::sqrt(R_eff * delta);
  const double Sn = 2.0 * E_eff * sq, St = 8.0 * G_eff * sq;
  constexpr double c = 1.8257418583505538;  // 2 sqrt(5/6)
  return {4.0 / 3.0 * E_eff * sq, St, -c * beta * std::sqrt(Sn * m_eff), -c * beta * std::sqrt(St * m_eff)};
}

// Rayleigh time of the smallest particle (LIGGGHTS's time-step check; Li et al. 2005):
// t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)).
inline double rayleigh_time(double R, double rho, double E, double nu) {
  const double G = E / (2.0 * (1.0 + nu));
  return M_PI * R * std::sqrt(rho / G) / (0.1631 * nu + 0.8766);
}
// Duration of an undamped Hertz impact (Johnson, Contact Mechanics, Eq. 11.24):
// t_c = 2.8683 (m*^2 / (R* E*^2 v))^(1/5), v the normal approach speed.
inline double hertz_contact_time(double m_eff, double R_eff, double E_eff, double v) {
  return 2.868265 * std::pow(m_eff * m_eff / (R_eff * E_eff * E_eff * v), 0.2);
}
// Elastic energy stored in a Hertz contact: U = 8/15 E* sqrt(R*) delta^(5/2).
inline double hertz_energy(double E_eff, double R_eff, double delta) {
  return 8.0 / 15.0 * E_eff * std::sqrt(R_eff) * std::pow(delta, 2.5);
}

// Simple cohesion (issue 8's candidate effect for high-temperature agglomeration): a constant
// attraction F_c = Bo m_c |g| while two bodies overlap, Bo the granular Bond number (ratio of the
// cohesive force to the weight; Nase et al. 2001, Powder Technol. 116, 214) and m_c = 2 m* (the
// mass of either partner for equal spheres, m_i for a wall). It is conservative with potential
// -F_c delta, so elastic_energy() books it.
inline double cohesion_force(double bond_number, double gravity, double m_c) { return bond_number * gravity * m_c; }

// Drag of still air on a sphere (Schiller & Naumann 1933, as given by Clift, Grace & Weber 1978,
// Table 5.2; Re < 800): F = -3 pi mu d v (1 + 0.15 Re^0.687), Re = rho_g |v| d / mu.
// v in m/s, d in m, mu in Pa s, rho_g in kg/m3; returns N.
inline Vec3 drag_force_schiller_naumann(const Vec3& v, double d, double mu, double rho_g) {
  const double vm = std::sqrt(norm2(v));
  const double Re = rho_g * vm * d / mu;
  return v * (-3.0 * M_PI * mu * d * (1.0 + 0.15 * std::pow(Re, 0.687)));
}

// Everything the contact kernel needs about one contact, all in one place.
struct ContactGeometry {
  Vec3 n;          // unit normal, from partner j to particle i
  double delta;    // overlap (m), > 0
  Vec3 v_rel;      // v_i - v_j (m/s)
  Vec3 omega_i, omega_j;  // rad/s (omega_j = 0 for a wall)
  double R_i, R_j;        // contact lever arms (m): particle radii; R_j = 0 for a wall
};
// The parts of the Hertz-Mindlin coefficients that depend only on the two bodies (not on the
// overlap): walls compute them per contact, the particle batch per evaluation (contact_batch.hpp).
// With q = (R* delta)^(1/4): gamma_n = -2 sqrt(5/6) beta An q, gamma_t = -2 sqrt(5/6) beta At q.
struct ContactConstants {
  double E_eff, G_eff, R_eff;  // Pa, Pa, m
  double An, At;               // sqrt(2 E* m*), sqrt(8 G* m*)  (kg^(1/2) Pa^(1/2))
};
inline ContactConstants contact_constants(double E_eff, double G_eff, double R_eff, double m_eff) {
  return {E_eff, G_eff, R_eff, std::sqrt(2.0 * E_eff * m_eff), std::sqrt(8.0 * G_eff * m_eff)};
}

// How the CDT torque of Eq. 2.13 takes its direction. The thesis (after Eq. 2.14) calls w_rs the
// relative angular velocity's projection into the shear plane, as LIGGGHTS's documentation does;
// LIGGGHTS's code, which produced the thesis's numbers, normalises before projecting:
// - ShearPlane: w_rs = (w_i - w_j) with its normal part removed, then normalised, so
//   |tau| = mu_r kn delta R* whenever the partners roll relative to each other;
// - Liggghts: LIGGGHTS 3.8 (src/rolling_model_cdt.h, which the thesis ran) normalises the whole
//   w_i - w_j and removes the normal part of the torque after, so |tau| = mu_r kn delta R* |w_t|/|w|,
//   less than ShearPlane's by the factor |w_t|/|w| (the rolling part of the relative spin) when the
//   partners also twist about the normal. A pure roll (w along the shear plane) gives the same torque.
// Both are one formula: tau = mu_r kn delta R* w_t / sqrt(|w_t|^2 + twist_weight (w.n)^2), with
// twist_weight 0 (ShearPlane) or 1 (Liggghts), so the batch needs no branch for it.
enum class CdtNormalisation { ShearPlane, Liggghts };
inline double cdt_twist_weight(CdtNormalisation c) { return c == CdtNormalisation::Liggghts ? 1.0 : 0.0; }

// The EPSD2 spring's rolling stiffness k_r (N m/rad). Eq. 2.15 prints "k_t R_e", which is a force,
// not a torque stiffness:
// - Ai: k_r = 2.25 kn mu_r^2 R*^2 (Ai et al., Powder Technol. 206 (2011) 269), which is LIGGGHTS
//   3.8's *epsd* model (src/rolling_model_epsd.h, with its dashpot) and gransol's EPSD2 until
//   session 20, when docs/contact_models.md said wrongly that LIGGGHTS's epsd2 used it;
// - Tangential: k_r = kt R*^2, what LIGGGHTS 3.8's *epsd2* computes (src/rolling_model_epsd2.h,
//   "const double kr = cdata.kt*reff*reff", no dashpot): Eq. 2.15 with the square of R_e it drops.
// With kt = 8 G* a and kn = 4/3 E* a (a = sqrt(R* delta)) their ratio is 8 G*/(3 E* mu_r^2): 4.1
// for Carbobead CP on itself at 23 C (nu 0.258 so G*/E* = 0.213, mu_r 0.371; Eq. 3.2-3.3), so
// Tangential reaches the cap mu_r R* Fn after a relative rotation 4.1 times smaller. One formula, k_r = w kt R*^2 + (1 - w) 2.25 kn mu_r^2 R*^2
// with w = 0 (Ai) or 1 (Tangential), so the batch needs no branch for it.
enum class Epsd2Stiffness { Ai, Tangential };
inline double epsd2_tangential_weight(Epsd2Stiffness s) { return s == Epsd2Stiffness::Tangential ? 1.0 : 0.0; }

struct ContactParams {
  ContactConstants k;                 // per-pair constants
  double beta, mu_s, mu_r;            // -, -, -
  double dt;                          // s
  bool limit_force;                   // clamp attractive normal force to zero (LIGGGHTS limitForce)
  double f_cohesion = 0;              // N, constant attraction while overlapping (cohesion_force())
  double cdt_twist_weight = 1;        // -, 0 or 1: CdtNormalisation (ShearPlane, Liggghts); LIGGGHTS's by default
  double epsd2_tangential_weight = 1; // -, 0 or 1: Epsd2Stiffness (Ai, Tangential); LIGGGHTS's by default
};
struct ContactResult {
  Vec3 force_i;     // force on i (N); on j it is -force_i
  Vec3 torque_i, torque_j;  // N m
  double Fn;        // normal force magnitude used by friction (N)
  double Fn_elastic;  // kn * delta (N)
};

// Hertz normal + Mindlin tangential spring with history (thesis Eq. 2.11-2.12) + rolling friction.
// shear (m) and roll_torque (N m) are this contact's history, updated in place.
template <RollingModel RM>
[[gnu::always_inline]] inline ContactResult contact_force(const ContactGeometry& g, const ContactParams& p, Vec3& shear,
                                                          Vec3& roll_torque) {
  ContactResult r;
  // Same coefficients as hertz_coefficients(), arranged so only two square roots remain.
  const double sq = std::sqrt(p.k.R_eff * g.delta), q = std::sqrt(sq);
  constexpr double c5 = 1.8257418583505538;  // 2 sqrt(5/6)
  HertzCoeffs c;
  c.kn = 4.0 / 3.0 * p.k.E_eff * sq;
  c.kt = 8.0 * p.k.G_eff * sq;
  c.gamma_n = -c5 * p.beta * p.k.An * q;
  c.gamma_t = -c5 * p.beta * p.k.At * q;
  const double vn = dot(g.v_rel, g.n);
  double Fn = c.kn * g.delta - c.gamma_n * vn;
  if (p.limit_force && Fn < 0) Fn = 0;
  r.Fn = Fn;
  r.Fn_elastic = c.kn * g.delta;
  Vec3 F = g.n * Fn;

  // Relative tangential velocity at the contact point: v_t + n x (R_i w_i + R_j w_j).
  const Vec3 vt = g.v_rel - g.n * vn;
  const Vec3 wsum = g.omega_i * g.R_i + g.omega_j * g.R_j;
  const Vec3 vtr = vt + cross(g.n, wsum);

  Vec3 Ft{0, 0, 0};
  if (p.mu_s > 0) {
    // Rotate the stored spring into the current tangent plane, keeping its length (as LAMMPS's
    // granular history does). LIGGGHTS 3.8 projects it without rescaling (docs/contact_models.md):
    // a second-order difference in the normal's turn per step.
    const double s2_old = norm2(shear);
    shear -= g.n * dot(shear, g.n);
    const double s2_new = norm2(shear);
    if (s2_new > 0) shear *= std::sqrt(s2_old / s2_new);
    shear += vtr * p.dt;
    const Vec3 Ft_spring = shear * (-c.kt);
    const double Ffric = p.mu_s * std::fabs(Fn);
    const double Fs2 = norm2(Ft_spring);
    if (Fs2 > Ffric * Ffric) {
      // Coulomb limit (Eq. 2.12): spring truncated to the sliding force, no damping while sliding.
      const double scale = Fs2 > 0 ? Ffric / std::sqrt(Fs2) : 0.0;
      Ft = Ft_spring * scale;
      shear = Ft * (-1.0 / c.kt);
    } else {
      Ft = Ft_spring - vtr * c.gamma_t;
    }
  }
  F += Ft;
  // Cohesion pulls i towards j; applied after the Coulomb limit, which uses the repulsive Fn only.
  // A choice: this constant attraction is the diagnosis library's, not one of LIGGGHTS's cohesion
  // models (which LIGGGHTS 3.8 calls before its tangential model, src/contact_models.h).
  F -= g.n * p.f_cohesion;
  r.force_i = F;
  // Tangential force acts at -R_i n on i and at +R_j n on j (with force -F there).
  const Vec3 nxFt = cross(g.n, Ft);
  r.torque_i = nxFt * (-g.R_i);
  r.torque_j = nxFt * (-g.R_j);

  if constexpr (RM == RollingModel::CDT) {
    // Thesis Eq. 2.13: tau = mu_r kn delta R* w_rs / |w_rs|, opposing the relative rolling; w_rs
    // the relative angular velocity's shear-plane part, normalised as CdtNormalisation says.
    Vec3 wr = g.omega_i - g.omega_j;
    const double wn = dot(wr, g.n);
    wr -= g.n * wn;
    const double wm2 = norm2(wr);
    if (wm2 > 0) {
      const Vec3 t = wr * (p.mu_r * r.Fn_elastic * p.k.R_eff / std::sqrt(wm2 + p.cdt_twist_weight * (wn * wn)));
      r.torque_i -= t;
      r.torque_j += t;
    }
  } else if constexpr (RM == RollingModel::EPSD2) {
    // Thesis Eq. 2.15-2.16 as LIGGGHTS rolling_model_epsd2 implements it: an elastic spring
    // torque with stiffness k_r = 2.25 kn mu_r^2 R*^2 (Wensrich & Katterfeld 2012) accumulated from
    // the incremental relative rotation, capped at mu_r R* Fn. (Eq. 2.15 prints k_t R_e, which is
    // not a torque stiffness; see docs/contact_models.md.)
    Vec3 wr = g.omega_i - g.omega_j;
    wr -= g.n * dot(wr, g.n);
    roll_torque -= g.n * dot(roll_torque, g.n);
    const double w = p.epsd2_tangential_weight;
    const double kr = w * (c.kt * p.k.R_eff * p.k.R_eff) + (1.0 - w) * (2.25 * c.kn * p.mu_r * p.mu_r * p.k.R_eff * p.k.R_eff);
    roll_torque -= wr * (kr * p.dt);
    const double Mmax = p.mu_r * p.k.R_eff * std::fabs(Fn);
    const double M2 = norm2(roll_torque);
    if (M2 > Mmax * Mmax) roll_torque *= Mmax / std::sqrt(M2);
    r.torque_i += roll_torque;
    r.torque_j -= roll_torque;
  }
  return r;
}

}  // namespace gransol::dem
