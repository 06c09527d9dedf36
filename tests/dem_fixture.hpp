#pragma once
// Small helpers the DEM tests share: a system with one particle material (0) and one wall material (1).
#include "dem/contact_law.hpp"
#include "dem/system.hpp"
#include <cmath>

namespace gransol::test {
using namespace gransol::dem;

struct Mat {
  double E = 252e9, nu = 0.258, rho = 3270;  // Table 3.4 at 23 C
  double Ew = 360e9, nuw = 0.25;             // Table 3.5 at 23 C
  double e = 0.5, mu_s = 0.5, mu_r = 0.3;    // particle-particle
  double e_w = 0.5, mu_s_w = 0.5, mu_r_w = 0.3;  // particle-wall
};

inline DemSystem make_system(const Mat& m, RollingModel rm, double dt) {
  DemSettings s;
  s.dt = dt;
  s.rolling = rm;
  s.gravity = {0, 0, 0};
  s.box_lo = {-1, -1, -1};
  s.box_hi = {1, 1, 1};
  s.check_every = 0;
  DemSystem sys(s, 2);
  PairPropertyTable pp, pw;
  pp.beta = restitution_beta(m.e); pp.mu_s = m.mu_s; pp.mu_r = m.mu_r;
  pw.beta = restitution_beta(m.e_w); pw.mu_s = m.mu_s_w; pw.mu_r = m.mu_r_w;
  sys.set_pair(0, 0, pp);
  sys.set_pair(0, 1, pw);
  sys.set_pair(1, 1, pp);
  return sys;
}

inline int64_t add_sphere(DemSystem& sys, const Mat& m, double R, const Vec3& x, const Vec3& v) {
  const double mass = m.rho * 4.0 / 3.0 * M_PI * R * R * R;
  return sys.add_particle(0, R, mass, x, v, 296.15, normal_compliance(m.E, m.nu), shear_compliance(m.E, m.nu));
}

inline void add_wall(DemSystem& sys, const Mat& m, const WallElement& w) {
  sys.walls.push_back(w);
  sys.wall_compl_n.push_back(normal_compliance(m.Ew, m.nuw));
  sys.wall_compl_t.push_back(shear_compliance(m.Ew, m.nuw));
}

inline size_t index_of(const DemSystem& sys, int64_t id) {
  for (size_t i = 0; i < sys.p.n_local; ++i)
    if (sys.p.id[i] == id) return i;
  return size_t(-1);
}

}  // namespace gransol::test
