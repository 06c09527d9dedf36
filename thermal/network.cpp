#include "network.hpp"
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gransol::thermal {

const char* path_name(int p) {
  static const char* names[kNumPaths] = {"contact_solid", "gas_gap", "bed_radiation", "wall_solid", "wall_gas_gap",
                                         "wall_flux", "convection", "radiation_surroundings", "incident_flux", "heater"};
  return (p >= 0 && p < kNumPaths) ? names[p] : "unknown";
}

void Network::finalize() {
  off.assign(n + 1, 0);
  for (auto& e : edges) { ++off[e.i + 1]; ++off[e.j + 1]; }
  for (size_t i = 0; i < n; ++i) off[i + 1] += off[i];
  inc.resize(off[n]);
  std::vector<uint32_t> fill(off.begin(), off.end() - 1);
  for (size_t k = 0; k < edges.size(); ++k) {
    inc[fill[edges[k].i]++] = uint32_t(2 * k);
    inc[fill[edges[k].j]++] = uint32_t(2 * k + 1);
  }
}

void Network::heat_flows(const std::vector<double>& T, std::vector<double>& Q, std::array<double, kNumPaths>* pp) const {
  Q.assign(n, 0.0);
  // Internal: gathered per node in the fixed CSR order; each edge's flow is computed the same way
  // from both ends (H (T_j - T_i) and H (T_i - T_j)), so the sum over nodes cancels exactly.
  for (size_t i = 0; i < n; ++i) {
    double q = 0;
    for (uint32_t c = off[i]; c < off[i + 1]; ++c) {
      const Edge& e = edges[inc[c] >> 1];
      const uint32_t other = (inc[c] & 1u) ? e.i : e.j;
      q += e.H * (T[other] - T[i]);
    }
    Q[i] = q;
  }
  if (pp) {
    for (auto& e : edges) (*pp)[e.path] += std::fabs(e.H * (T[e.j] - T[e.i]));
  }
  for (auto& b : lin) {
    const double q = b.H * (b.T_b - T[b.i]);
    Q[b.i] += q;
    if (pp) (*pp)[b.path] += q;
  }
  for (auto& b : rad) {
    const double q = b.epsA * kStefanBoltzmann * (std::pow(b.T_b, 4) - std::pow(T[b.i], 4));
    Q[b.i] += q;
    if (pp) (*pp)[b.path] += q;
  }
  for (auto& b : flow) {
    Q[b.i] += b.Q;
    if (pp) (*pp)[b.path] += b.Q;
  }
}

double total_enthalpy(const Network& net, const std::vector<double>& T) {
  double h = 0;
  for (size_t i = 0; i < net.n; ++i) h += net.mass[i] * net.cap[i].enthalpy(T[i]);
  return h;
}

double explicit_stable_dt(const Network& net, const std::vector<double>& T) {
  std::vector<double> G(net.n, 0.0);
  for (auto& e : net.edges) { G[e.i] += e.H; G[e.j] += e.H; }
  for (auto& b : net.lin) G[b.i] += b.H;
  for (auto& b : net.rad) G[b.i] += 4 * b.epsA * kStefanBoltzmann * std::pow(std::max(T[b.i], b.T_b), 3);
  double dt = INFINITY;
  for (size_t i = 0; i < net.n; ++i)
    if (G[i] > 0) dt = std::min(dt, net.mass[i] * net.cap[i].cp(T[i]) / G[i]);
  return dt;
}

void explicit_advance(const Network& net, std::vector<double>& T, double dt, int substeps,
                      std::array<double, kNumPaths>& energy, ExplicitStats* stats) {
  std::vector<double> Q;
  std::array<double, kNumPaths> pp;
  const double h = dt / substeps;
  for (int s = 0; s < substeps; ++s) {
    pp.fill(0.0);
    net.heat_flows(T, Q, &pp);
    for (size_t i = 0; i < net.n; ++i) {
      const double H = net.mass[i] * net.cap[i].enthalpy(T[i]) + Q[i] * h;
      T[i] = net.cap[i].temperature(H / net.mass[i]);
    }
    for (int p = 0; p < kNumPaths; ++p) energy[p] += pp[p] * h;
    if (stats) { ++stats->steps; ++stats->rhs_evals; }
  }
}

// ---------------------------------------------------------------- CVODE
namespace {
struct CvCtx {
  const Network* net;
  std::vector<double> T, Q;
  // Jacobian pattern (CSR): per node its neighbours and itself, sorted; boundary states have no columns.
  std::vector<sunindextype> rowptr, cols;
  std::vector<std::vector<std::pair<uint32_t, double>>> nbr;  // (j, H) incl. duplicates merged
};

int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* ud) {
  auto* c = static_cast<CvCtx*>(ud);
  const Network& net = *c->net;
  const double* Y = N_VGetArrayPointer(y);
  double* D = N_VGetArrayPointer(ydot);
  for (size_t i = 0; i < net.n; ++i) c->T[i] = Y[i];
  std::array<double, kNumPaths> pp;
  pp.fill(0.0);
  net.heat_flows(c->T, c->Q, &pp);
  for (size_t i = 0; i < net.n; ++i) D[i] = c->Q[i] / (net.mass[i] * net.cap[i].cp(Y[i]));
  for (int p = 0; p < kNumPaths; ++p) D[net.n + p] = is_internal(p) ? 0.0 : pp[p];
  return 0;
}

int jac(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) {
  auto* c = static_cast<CvCtx*>(ud);
  const Network& net = *c->net;
  const double* Y = N_VGetArrayPointer(y);
  sunindextype* rp = SUNSparseMatrix_IndexPointers(J);
  sunindextype* ci = SUNSparseMatrix_IndexValues(J);
  double* v = SUNSparseMatrix_Data(J);
  std::vector<double> diag(net.n, 0.0);
  for (auto& b : net.lin) diag[b.i] -= b.H;
  for (auto& b : net.rad) diag[b.i] -= 4 * b.epsA * kStefanBoltzmann * std::pow(Y[b.i], 3);
  const size_t N = net.n + kNumPaths;
  for (size_t r = 0; r <= N; ++r) rp[r] = c->rowptr[r];
  for (size_t k = 0; k < c->cols.size(); ++k) ci[k] = c->cols[k];
  for (size_t i = 0; i < net.n; ++i) {
    const double C = net.mass[i] * net.cap[i].cp(Y[i]);
    double d = diag[i];
    for (auto& [j, H] : c->nbr[i]) d -= H;
    for (sunindextype k = rp[i]; k < rp[i + 1]; ++k) {
      const sunindextype j = ci[k];
      if (size_t(j) == i) { v[k] = d / C; continue; }
      double H = 0;
      for (auto& [jj, h] : c->nbr[i]) if (jj == uint32_t(j)) { H = h; break; }
      v[k] = H / C;
    }
  }
  // Boundary-energy rows: derivative of the boundary sums (used only by the Newton iteration).
  for (size_t p = 0; p < size_t(kNumPaths); ++p)
    for (sunindextype k = rp[net.n + p]; k < rp[net.n + p + 1]; ++k) v[k] = 0.0;
  return 0;
}
}  // namespace

void cvode_advance(const Network& net, std::vector<double>& T, double t_end, double rtol, double atol,
                   std::array<double, kNumPaths>& energy, CvodeStats* stats) {
  SUNContext sctx;
  if (SUNContext_Create(nullptr, &sctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  const sunindextype N = sunindextype(net.n + kNumPaths);
  CvCtx c;
  c.net = &net;
  c.T.assign(net.n, 0);
  c.nbr.assign(net.n, {});
  for (auto& e : net.edges) {
    auto add = [&](uint32_t a, uint32_t b, double H) {
      for (auto& pr : c.nbr[a]) if (pr.first == b) { pr.second += H; return; }
      c.nbr[a].push_back({b, H});
    };
    add(e.i, e.j, e.H);
    add(e.j, e.i, e.H);
  }
  c.rowptr.assign(N + 1, 0);
  for (size_t i = 0; i < net.n; ++i) {
    std::vector<sunindextype> row{sunindextype(i)};
    for (auto& pr : c.nbr[i]) row.push_back(pr.first);
    std::sort(row.begin(), row.end());
    c.cols.insert(c.cols.end(), row.begin(), row.end());
    c.rowptr[i + 1] = sunindextype(c.cols.size());
  }
  for (size_t p = 0; p < size_t(kNumPaths); ++p) {
    c.cols.push_back(sunindextype(net.n + p));  // a (zero) diagonal keeps KLU's pattern non-singular
    c.rowptr[net.n + p + 1] = sunindextype(c.cols.size());
  }
  N_Vector y = N_VNew_Serial(N, sctx);
  double* Y = N_VGetArrayPointer(y);
  for (size_t i = 0; i < net.n; ++i) Y[i] = T[i];
  for (int p = 0; p < kNumPaths; ++p) Y[net.n + p] = 0.0;
  void* mem = CVodeCreate(CV_BDF, sctx);
  CVodeInit(mem, rhs, 0.0, y);
  N_Vector abstol = N_VNew_Serial(N, sctx);
  double* A = N_VGetArrayPointer(abstol);
  for (sunindextype k = 0; k < N; ++k) A[k] = k < sunindextype(net.n) ? atol : 1e30;  // energy rows: no error control
  CVodeSVtolerances(mem, rtol, abstol);
  CVodeSetUserData(mem, &c);
  CVodeSetMaxNumSteps(mem, 1000000);
  SUNMatrix J = SUNSparseMatrix(N, N, sunindextype(c.cols.size()), CSR_MAT, sctx);
  SUNLinearSolver LS = SUNLinSol_KLU(y, J, sctx);
  CVodeSetLinearSolver(mem, LS, J);
  CVodeSetJacFn(mem, jac);
  sunrealtype tret = 0;
  const int flag = CVode(mem, t_end, y, &tret, CV_NORMAL);
  if (flag < 0) throw std::runtime_error("CVODE failed with flag " + std::to_string(flag));
  for (size_t i = 0; i < net.n; ++i) T[i] = Y[i];
  for (int p = 0; p < kNumPaths; ++p) energy[p] += Y[net.n + p];
  // Internal paths: the mean |Q| over the interval is not integrated; record the end-of-step value times t_end.
  std::array<double, kNumPaths> pp;
  pp.fill(0.0);
  std::vector<double> Q;
  net.heat_flows(T, Q, &pp);
  for (int p = 0; p < kNumPaths; ++p)
    if (is_internal(p)) energy[p] += pp[p] * t_end;
  if (stats) {
    long v;
    CVodeGetNumSteps(mem, &v); stats->steps += v;
    CVodeGetNumRhsEvals(mem, &v); stats->rhs_evals += v;
    CVodeGetNumJacEvals(mem, &v); stats->jac_evals += v;
    CVodeGetNumNonlinSolvIters(mem, &v); stats->newton_iters += v;
    CVodeGetNumLinSolvSetups(mem, &v); stats->lin_setups += v;
  }
  CVodeFree(&mem);
  SUNLinSolFree(LS);
  SUNMatDestroy(J);
  N_VDestroy(y);
  N_VDestroy(abstol);
  SUNContext_Free(&sctx);
}

}  // namespace gransol::thermal
