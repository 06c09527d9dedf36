#pragma once
// The contact law of contact_law.hpp (Hertz + Mindlin with history + rolling friction; thesis
// Eq. 2.11-2.16) evaluated for W contacts at once, lane by lane, on structure-of-arrays inputs,
// so the compiler can keep all W lanes in vector registers (square roots and divisions dominate
// the scalar kernel's time; the vector units do 4-8 of them for the cost of one). Every branch of
// the scalar kernel is a per-lane select here. The scalar contact_force() stays the reference:
// tests/test_collisions.cpp checks this batch against it on random contacts (sticking, sliding,
// zero history, EPSD2 at its cap). SI units as in contact_law.hpp.
#include "contact_law.hpp"
#include <cmath>

namespace gransol::dem {

template <int W>
struct ContactBatch {
  // geometry (inputs): d = x_i - x_j (or x_i - the wall's closest point) (m), rsum = R_i + R_j (R_i for a
  // wall) (m), v_i - v_j (m/s), omega (rad/s), lever arms (m); overlap delta = rsum - |d| is an output (m)
  double dx[W], dy[W], dz[W], rsum[W], delta[W];
  double vx[W], vy[W], vz[W];
  double wix[W], wiy[W], wiz[W], wjx[W], wjy[W], wjz[W];
  double Ri[W], Rj[W];
  // the two bodies' compliances summed (1/Pa; contact_law.hpp normal_compliance, shear_compliance)
  // and masses (kg), and the cohesion force per unit contact mass 2 m* (N/kg): inputs of
  // pair_constants_batch()
  double cn_sum[W], ct_sum[W], mi[W], mj[W], coh_per_mass[W];
  // per-pair constants (pair_constants_batch(), or set directly): Pa, Pa, m, kg^1/2 Pa^1/2 (x2)
  double E_eff[W], G_eff[W], R_eff[W], An[W], At[W];
  // properties: -, -, -, cohesion force (N; contact_law.hpp cohesion_force())
  double beta[W], mu_s[W], mu_r[W], f_coh[W];
  // history (in/out): shear spring (m), EPSD2 rolling torque (N m)
  double sx[W], sy[W], sz[W], mx[W], my[W], mz[W];
  // results (out): force on i (N), torques on i and j (N m), normal force (N)
  double Fx[W], Fy[W], Fz[W], Tix[W], Tiy[W], Tiz[W], Tjx[W], Tjy[W], Tjz[W], Fn[W];
};

// The overlap-free parts of the Hertz-Mindlin coefficients (contact_law.hpp contact_constants():
// E* of Eq. 3.2, G* of Eq. 3.3, R* of Eq. 2.14, m*) for each lane, from the two bodies'
// compliances, radii and masses. Computed at every evaluation rather than stored per pair: a stored
// record per pair is a cache miss per contact (the pairs that touch are a sparse fifth of the list),
// while the inputs are per-particle arrays that stay in cache. The cohesion force is
// F_c = coh_per_mass 2 m* (N, contact_law.hpp cohesion_force()).
template <int W>
[[gnu::always_inline]] inline void pair_constants_batch(ContactBatch<W>& b) {
#pragma omp simd
  for (int l = 0; l < W; ++l) {
    const double E = 1.0 / b.cn_sum[l], G = 1.0 / b.ct_sum[l];
    const double m_eff = b.mi[l] * b.mj[l] / (b.mi[l] + b.mj[l]);
    b.E_eff[l] = E;
    b.G_eff[l] = G;
    b.R_eff[l] = b.Ri[l] * b.Rj[l] / (b.Ri[l] + b.Rj[l]);
    b.An[l] = std::sqrt(2.0 * E * m_eff);
    b.At[l] = std::sqrt(8.0 * G * m_eff);
    b.f_coh[l] = b.coh_per_mass[l] > 0 ? b.coh_per_mass[l] * 2.0 * m_eff : 0.0;
  }
}

// Same arithmetic, in the same order, as contact_force<RM>() for each lane l < W.
// cdt_twist_weight, epsd2_tangential_weight: 0 or 1, contact_law.hpp CdtNormalisation and Epsd2Stiffness.
template <RollingModel RM, int W>
[[gnu::always_inline]] inline void contact_force_batch(ContactBatch<W>& b, double dt, bool limit_force, double cdt_twist_weight,
                                double epsd2_tangential_weight) {
  constexpr double c5 = 1.8257418583505538;  // 2 sqrt(5/6)
#pragma omp simd
  for (int l = 0; l < W; ++l) {
    const double r = std::sqrt(b.dx[l] * b.dx[l] + b.dy[l] * b.dy[l] + b.dz[l] * b.dz[l]);
    const double ir = 1.0 / r;
    const double nx = b.dx[l] * ir, ny = b.dy[l] * ir, nz = b.dz[l] * ir, delta = b.rsum[l] - r;
    b.delta[l] = delta;
    const double sq = std::sqrt(b.R_eff[l] * delta), q = std::sqrt(sq);
    const double kn = 4.0 / 3.0 * b.E_eff[l] * sq;
    const double kt = 8.0 * b.G_eff[l] * sq;
    const double gamma_n = -c5 * b.beta[l] * b.An[l] * q;
    const double gamma_t = -c5 * b.beta[l] * b.At[l] * q;
    const double vn = b.vx[l] * nx + b.vy[l] * ny + b.vz[l] * nz;
    double Fn = kn * delta - gamma_n * vn;
    Fn = (limit_force && Fn < 0) ? 0.0 : Fn;
    const double Fn_el = kn * delta;
    // relative tangential velocity at the contact point: v_t + n x (R_i w_i + R_j w_j)
    const double vtx = b.vx[l] - nx * vn, vty = b.vy[l] - ny * vn, vtz = b.vz[l] - nz * vn;
    const double Ri = b.Ri[l], Rj = b.Rj[l];
    const double wsx = b.wix[l] * Ri + b.wjx[l] * Rj, wsy = b.wiy[l] * Ri + b.wjy[l] * Rj,
                 wsz = b.wiz[l] * Ri + b.wjz[l] * Rj;
    const double vrx = vtx + (ny * wsz - nz * wsy), vry = vty + (nz * wsx - nx * wsz), vrz = vtz + (nx * wsy - ny * wsx);
    // shear spring rotated into the tangent plane keeping its length, then advanced (contact_law.hpp)
    double sx = b.sx[l], sy = b.sy[l], sz = b.sz[l];
    const double s2_old = sx * sx + sy * sy + sz * sz;
    const double sn = sx * nx + sy * ny + sz * nz;
    sx -= nx * sn; sy -= ny * sn; sz -= nz * sn;
    const double s2_new = sx * sx + sy * sy + sz * sz;
    const double rs = s2_new > 0 ? std::sqrt(s2_old / (s2_new > 0 ? s2_new : 1.0)) : 1.0;
    sx *= rs; sy *= rs; sz *= rs;
    sx += vrx * dt; sy += vry * dt; sz += vrz * dt;
    const double Fsx = sx * (-kt), Fsy = sy * (-kt), Fsz = sz * (-kt);
    const double Ffric = b.mu_s[l] * std::fabs(Fn);
    const double Fs2 = Fsx * Fsx + Fsy * Fsy + Fsz * Fsz;
    const bool slide = Fs2 > Ffric * Ffric;
    // Coulomb limit (Eq. 2.12): spring truncated to the sliding force, no damping while sliding
    const double scale = (slide && Fs2 > 0) ? Ffric / std::sqrt(Fs2 > 0 ? Fs2 : 1.0) : 0.0;
    const double on = b.mu_s[l] > 0 ? 1.0 : 0.0;  // no tangential force (and history kept) when mu_s = 0
    double Ftx = slide ? Fsx * scale : Fsx - vrx * gamma_t;
    double Fty = slide ? Fsy * scale : Fsy - vry * gamma_t;
    double Ftz = slide ? Fsz * scale : Fsz - vrz * gamma_t;
    const double ikt = -1.0 / kt;
    b.sx[l] = on > 0 ? (slide ? Ftx * ikt : sx) : b.sx[l];
    b.sy[l] = on > 0 ? (slide ? Fty * ikt : sy) : b.sy[l];
    b.sz[l] = on > 0 ? (slide ? Ftz * ikt : sz) : b.sz[l];
    Ftx *= on; Fty *= on; Ftz *= on;
    const double fc = b.f_coh[l];
    b.Fx[l] = nx * Fn + Ftx - nx * fc;
    b.Fy[l] = ny * Fn + Fty - ny * fc;
    b.Fz[l] = nz * Fn + Ftz - nz * fc;
    b.Fn[l] = Fn;
    // tangential force acts at -R_i n on i and at +R_j n on j
    const double cx = ny * Ftz - nz * Fty, cy = nz * Ftx - nx * Ftz, cz = nx * Fty - ny * Ftx;
    double tix = cx * (-Ri), tiy = cy * (-Ri), tiz = cz * (-Ri);
    double tjx = cx * (-Rj), tjy = cy * (-Rj), tjz = cz * (-Rj);
    if constexpr (RM == RollingModel::CDT) {
      // Eq. 2.13: tau = mu_r kn delta R* w_rs / |w_rs|, normalised as contact_law.hpp CdtNormalisation says
      double wrx = b.wix[l] - b.wjx[l], wry = b.wiy[l] - b.wjy[l], wrz = b.wiz[l] - b.wjz[l];
      const double wn = wrx * nx + wry * ny + wrz * nz;
      wrx -= nx * wn; wry -= ny * wn; wrz -= nz * wn;
      const double wm2 = wrx * wrx + wry * wry + wrz * wrz;
      const double c = wm2 > 0 ? b.mu_r[l] * Fn_el * b.R_eff[l] / std::sqrt(wm2 > 0 ? wm2 + cdt_twist_weight * (wn * wn) : 1.0) : 0.0;
      tix -= wrx * c; tiy -= wry * c; tiz -= wrz * c;
      tjx += wrx * c; tjy += wry * c; tjz += wrz * c;
    } else if constexpr (RM == RollingModel::EPSD2) {
      // Eq. 2.15-2.16 (LIGGGHTS rolling_model_epsd2): spring torque k_r = 2.25 kn mu_r^2 R*^2, capped at mu_r R* Fn
      double wrx = b.wix[l] - b.wjx[l], wry = b.wiy[l] - b.wjy[l], wrz = b.wiz[l] - b.wjz[l];
      const double wn = wrx * nx + wry * ny + wrz * nz;
      wrx -= nx * wn; wry -= ny * wn; wrz -= nz * wn;
      double mx = b.mx[l], my = b.my[l], mz = b.mz[l];
      const double mn = mx * nx + my * ny + mz * nz;
      mx -= nx * mn; my -= ny * mn; mz -= nz * mn;
      const double kr = epsd2_tangential_weight * (kt * b.R_eff[l] * b.R_eff[l])
                        + (1.0 - epsd2_tangential_weight) * (2.25 * kn * b.mu_r[l] * b.mu_r[l] * b.R_eff[l] * b.R_eff[l]);
      mx -= wrx * (kr * dt); my -= wry * (kr * dt); mz -= wrz * (kr * dt);
      const double Mmax = b.mu_r[l] * b.R_eff[l] * std::fabs(Fn);
      const double M2 = mx * mx + my * my + mz * mz;
      const double cap = M2 > Mmax * Mmax ? Mmax / std::sqrt(M2 > 0 ? M2 : 1.0) : 1.0;
      mx *= cap; my *= cap; mz *= cap;
      b.mx[l] = mx; b.my[l] = my; b.mz[l] = mz;
      tix += mx; tiy += my; tiz += mz;
      tjx -= mx; tjy -= my; tjz -= mz;
    }
    b.Tix[l] = tix; b.Tiy[l] = tiy; b.Tiz[l] = tiz;
    b.Tjx[l] = tjx; b.Tjy[l] = tjy; b.Tjz[l] = tjz;
  }
}

}  // namespace gransol::dem
