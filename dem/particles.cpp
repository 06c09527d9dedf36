#include "particles.hpp"

namespace gransol::dem {

void Particles::resize(size_t n) {
  id.resize(n); material.resize(n); radius.resize(n); mass.resize(n); inv_mass.resize(n); inv_inertia.resize(n);
  pos.resize(n); vel.resize(n); omega.resize(n); force.resize(n); torque.resize(n);
  temperature.resize(n); compl_n.resize(n); compl_t.resize(n); pos_at_build.resize(n);
  for (auto& [_, f] : extra) f.resize(n, 0.0);
}

size_t Particles::push_back(int64_t i, int mat, double r, double m, const Vec3& x, const Vec3& v, double T, double cn,
                            double ct) {
  const size_t k = size();
  resize(k + 1);
  id[k] = i; material[k] = mat; radius[k] = r; mass[k] = m; inv_mass[k] = 1.0 / m;
  inv_inertia[k] = 1.0 / (0.4 * m * r * r);
  pos[k] = x; vel[k] = v; omega[k] = {}; force[k] = {}; torque[k] = {};
  temperature[k] = T; compl_n[k] = cn; compl_t[k] = ct; pos_at_build[k] = x;
  n_local = k + 1;
  return k;
}

// A gather: each output item is written once, so a long one runs on the OpenMP team (the serial
// form was 0.3% of the master's samples on the production strip while the other thread waited,
// session 28).
template <class T>
static void apply(std::vector<T>& v, const std::vector<uint32_t>& perm, std::vector<T>& tmp) {
  const size_t n = perm.size();
  tmp.resize(n);
  T* __restrict out = tmp.data();
  const T* __restrict in = v.data();
  const uint32_t* __restrict pm = perm.data();
#pragma omp parallel for schedule(static) if (n > kMinParallel)
  for (size_t i = 0; i < n; ++i) out[i] = in[pm[i]];
  v.swap(tmp);
}

void Particles::permute(const std::vector<uint32_t>& perm) {
  { std::vector<int64_t> t; apply(id, perm, t); }
  { std::vector<int32_t> t; apply(material, perm, t); }
  std::vector<double> td;
  for (auto* f : {&radius, &mass, &inv_mass, &inv_inertia, &temperature, &compl_n, &compl_t}) apply(*f, perm, td);
  std::vector<Vec3> tv;
  for (auto* f : {&pos, &vel, &omega, &force, &torque, &pos_at_build}) apply(*f, perm, tv);
  for (auto& [_, f] : extra) apply(f, perm, td);
}

void Particles::copy_entry(size_t d, size_t s) {
  id[d] = id[s]; material[d] = material[s]; radius[d] = radius[s]; mass[d] = mass[s]; inv_mass[d] = inv_mass[s];
  inv_inertia[d] = inv_inertia[s]; pos[d] = pos[s]; vel[d] = vel[s]; omega[d] = omega[s]; force[d] = force[s];
  torque[d] = torque[s]; temperature[d] = temperature[s]; compl_n[d] = compl_n[s]; compl_t[d] = compl_t[s];
  pos_at_build[d] = pos_at_build[s];
  for (auto& [_, f] : extra) f[d] = f[s];
}

}  // namespace gransol::dem
