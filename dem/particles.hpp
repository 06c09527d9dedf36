#pragma once
// Particle storage: structure of arrays, one contiguous array per labelled field. Local particles
// occupy [0, n_local); periodic-image ghosts follow in [n_local, size()). The contact loop reads
// any index and never asks which kind it is: a later MPI decomposition adds its ghosts the same way.
#include "vec3.hpp"
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace gransol::dem {

// Loops over fewer items than this run on one thread: below it an OpenMP fork costs more than it
// saves. One threshold for the whole DEM core (system.cpp, particles.cpp).
inline constexpr size_t kMinParallel = 2048;

struct Particles {
  // Identity and material
  std::vector<int64_t> id;       // unique, never reused in a run
  std::vector<int32_t> material; // index into the run's material set
  // Geometry and inertia
  std::vector<double> radius;    // m
  std::vector<double> mass;      // kg (kept when the radius changes by thermal expansion)
  std::vector<double> inv_mass;  // 1/kg
  std::vector<double> inv_inertia;  // 1/(kg m^2), solid sphere I = 2/5 m R^2
  // Kinematics
  std::vector<Vec3> pos;         // m
  std::vector<Vec3> vel;         // m/s
  std::vector<Vec3> omega;       // rad/s
  std::vector<Vec3> force;       // N
  std::vector<Vec3> torque;      // N m
  // Material state: temperature (K) and the elastic compliances at it (1/Pa), see contact_law.hpp
  std::vector<double> temperature;
  std::vector<double> compl_n;   // (1 - nu^2) / E
  std::vector<double> compl_t;   // 2 (2 - nu)(1 + nu) / E
  // Bookkeeping
  std::vector<Vec3> pos_at_build;  // m, for the Verlet-skin rebuild criterion
  // Extra per-particle scalar fields registered by other modules (thermal); permuted together.
  std::map<std::string, std::vector<double>> extra;

  size_t n_local = 0;
  size_t size() const { return id.size(); }

  std::vector<double>& field(const std::string& name) {
    auto& f = extra[name];
    f.resize(size(), 0.0);
    return f;
  }
  void resize(size_t n);
  // Appends one local particle (call only when there are no ghosts).
  size_t push_back(int64_t id, int mat, double r, double m, const Vec3& x, const Vec3& v, double T, double cn, double ct);
  // Applies a permutation to the first perm.size() entries: new[i] = old[perm[i]]; size becomes perm.size().
  void permute(const std::vector<uint32_t>& perm);
  void copy_entry(size_t dst, size_t src);
};

}  // namespace gransol::dem
