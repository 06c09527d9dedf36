#pragma once
// The thermal resistance network of a particle assembly at one instant: nodes (particles) with
// heat capacities, linear conductances between nodes, and boundary terms (conductance to a fixed
// temperature, grey radiation to a fixed temperature, a fixed heat flow). Every term is tagged by
// its path so a run reports where its energy went. Built by coupling/ from the DEM contact state;
// this header knows nothing of DEM.
#include "heat_paths.hpp"
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace gransol::thermal {

enum Path : int {
  kContactSolid = 0,   // particle-particle conduction through the contact spot
  kGasGap,             // particle-fluid-particle conduction
  kBedRadiation,       // short-range radiation between neighbours
  kWallSolid,          // particle-wall conduction through the contact spot
  kWallGasGap,         // particle-fluid-wall conduction
  kWallFlux,           // prescribed wall heat flux
  kConvection,         // Ranz-Marshall convection to air
  kRadiationSurroundings,  // grey radiation to the surroundings / enclosure
  kIncidentFlux,       // concentrated flux on the free surface
  kHeater,             // radiation from a heater (coaxial-disk view factor)
  kNumPaths
};
const char* path_name(int p);
inline bool is_internal(int p) { return p == kContactSolid || p == kGasGap || p == kBedRadiation; }

struct Edge { uint32_t i, j; double H; int path; };              // W/K between nodes i and j
struct BoundaryLinear { uint32_t i; double H, T_b; int path; };  // Q = H (T_b - T_i)
struct BoundaryRadiative { uint32_t i; double epsA, T_b; int path; };  // Q = eps A sigma (T_b^4 - T_i^4)
struct BoundaryFlow { uint32_t i; double Q; int path; };         // W

struct Network {
  size_t n = 0;
  std::vector<double> mass;          // kg
  std::vector<HeatCapacity> cap;     // per node
  std::vector<Edge> edges;
  std::vector<BoundaryLinear> lin;
  std::vector<BoundaryRadiative> rad;
  std::vector<BoundaryFlow> flow;
  // CSR of edges per node (built by finalize): fixed summation order, thread-count independent.
  std::vector<uint32_t> off, inc;
  void finalize();
  // Heat flow into each node (W) at temperatures T; per_path (optional) gets the boundary sums
  // (signed, into the particles) and, for internal paths, the sum of |Q| over edges.
  void heat_flows(const std::vector<double>& T, std::vector<double>& Q, std::array<double, kNumPaths>* per_path = nullptr) const;
};

// Explicit update of the enthalpy over dt: H_i += Q_i(T) dt; T from the inverted enthalpy, so the
// sum of stored energy changes equals the sum of boundary heat exactly (to rounding).
struct ExplicitStats { long steps = 0, rhs_evals = 0; };
void explicit_advance(const Network& net, std::vector<double>& T, double dt, int substeps,
                      std::array<double, kNumPaths>& energy_by_path, ExplicitStats* stats = nullptr);

// Largest stable explicit step of the network: min_i C_i / (sum of conductances at i, radiation linearised).
double explicit_stable_dt(const Network& net, const std::vector<double>& T);

// Implicit BDF integration (SUNDIALS CVODE) of dT/dt = Q(T)/C(T) over [0, t_end] with an analytic
// sparse Jacobian built from the contact graph, solved by KLU. The boundary heat by path is
// integrated alongside as extra states, so the energy books close to the solver tolerance.
struct CvodeStats { long steps = 0, rhs_evals = 0, jac_evals = 0, newton_iters = 0, lin_setups = 0; };
void cvode_advance(const Network& net, std::vector<double>& T, double t_end, double rtol, double atol,
                   std::array<double, kNumPaths>& energy_by_path, CvodeStats* stats = nullptr);

// Total enthalpy of the nodes (J) at temperatures T.
double total_enthalpy(const Network& net, const std::vector<double>& T);

}  // namespace gransol::thermal
