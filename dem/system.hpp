#pragma once
// The DEM driver: velocity Verlet over particles, a Verlet neighbour list with skin built from
// linked cells, contact history that survives rebuilds, periodic images as ghosts, walls and
// outlets. One driver, specialised once per run on the rolling model and on whether contact
// properties follow temperature (HOOMD-style: choose at the case boundary, run a tight loop).
#include "balanced_split.hpp"
#include "contact_law.hpp"
#include "particles.hpp"
#include "walls.hpp"
#include "materials/interpolation.hpp"
#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gransol::dem {

// A run that has gone wrong: NaN, excessive overlap, a particle outside the domain.
struct InstabilityError : std::runtime_error {
  long step;
  std::vector<int64_t> particles;
  InstabilityError(const std::string& m, long s, std::vector<int64_t> p)
      : std::runtime_error(m), step(s), particles(std::move(p)) {}
};

// Contact properties of one material pair: constant, or sampled on a uniform temperature grid
// and looked up at the contact temperature (mean of the two partners').
struct PairPropertyTable {
  bool temperature_dependent = false;
  double beta = 0, mu_s = 0, mu_r = 0;  // constant values (beta from Eq. 3.1)
  materials::UniformTable beta_T, mu_s_T, mu_r_T;
};

struct DemSettings {
  double dt = 1e-6;          // s
  double skin = 1e-4;        // m, Verlet skin s of Eq. 3.10
  Vec3 gravity{0, 0, -9.81}; // m/s^2
  RollingModel rolling = RollingModel::CDT;
  // The rolling-friction forms of LIGGGHTS 3.8, which the thesis ran (contact_law.hpp; the other
  // forms were gransol's defaults until session 20: docs/contact_models.md).
  CdtNormalisation cdt_normalisation = CdtNormalisation::Liggghts;  // contact_law.hpp: CDT's torque direction
  Epsd2Stiffness epsd2_stiffness = Epsd2Stiffness::Tangential;      // contact_law.hpp: EPSD2's rolling stiffness
  std::array<bool, 3> periodic{false, false, false};
  Vec3 box_lo{-1, -1, -1}, box_hi{1, 1, 1};  // m: periodic box; in other directions the domain, outside which particles are an error
  bool limit_force = false;  // clamp attractive Hertz normal force (LIGGGHTS default: off)
  int check_every = 100;     // steps between stability checks
  double max_overlap_fraction = 0.05;  // of the smaller radius
  int sort_every_rebuilds = 1;         // spatial sort at every n-th rebuild
  // Steps within which a particle past an outlet is deleted (>= 1). It is recorded (time, mass,
  // state) and leaves the energy and enthalpy ledgers at the step it crosses; the deletion itself
  // needs a list rebuild. 1: rebuild at the next step (a fast outflow then rebuilds the lists
  // every few steps: 75% of the run time in the Table 2.3 quick case, session 8). N > 1: delete
  // at the next rebuild the flow needs anyway, at the latest N steps after the first crossing; in
  // between the crossed particle moves on past the outlet and still touches its neighbours.
  int outlet_delete_within_steps = 1;
  double cohesion_bond_number = 0;  // -, Bo of cohesion_force() (0: no cohesion)
  double drag_viscosity = 0;        // Pa s, still-air drag (drag_force_schiller_naumann; 0: no drag)
  double drag_gas_density = 0;      // kg/m3
  double energy_growth_tolerance = 0.05;  // allowed rise of mechanical energy between checks, as a fraction of the kinetic + elastic energy (0: off)
};

struct OutletPlane {
  Vec3 origin, normal;  // a particle whose centre passes to the +normal side is removed (m, -)
  std::string name;
};
struct OutletEvent {
  double t;  // s
  int64_t id;
  double mass;  // kg
  Vec3 pos, vel;
  int outlet;
  double temperature = 0;  // K, the particle's material temperature when it left
  int material = 0;        // material index (the outflow's enthalpy needs its heat capacity)
};

// One pair of the neighbour list. a is local; b is local or ghost.
struct PairEntry {
  uint32_t a, b;
};

struct Timers {
  double neighbor = 0, force = 0, integrate = 0, other = 0;  // s
};

class DemSystem {
public:
  DemSystem(const DemSettings& s, int n_materials);

  // Set-up. Materials are indices 0..n_materials-1; the caller fills pair tables and compliances.
  DemSettings settings;
  Particles p;
  std::vector<WallElement> walls;
  std::vector<double> wall_compl_n, wall_compl_t;  // per wall element (1/Pa)
  std::vector<OutletPlane> outlets;
  std::vector<OutletEvent> outlet_events;

  int n_materials() const { return n_mat_; }
  const PairPropertyTable& pair(int a, int b) const { return pair_table[a * n_mat_ + b]; }
  void set_pair(int a, int b, const PairPropertyTable& t) {
    pair_table[a * n_mat_ + b] = t;
    pair_table[b * n_mat_ + a] = t;
  }
  bool any_temperature_dependent() const;

  int64_t add_particle(int mat, double radius, double mass, const Vec3& x, const Vec3& v, double T, double cn, double ct);
  void request_rebuild() { need_rebuild_ = true; }
  // False between an insertion or removal and the next step's rebuild: pair and wall lists are stale.
  bool lists_valid() const { return !need_rebuild_; }

  // Advance one step / n steps.
  void step();
  void run(long n);
  // Hook run after each step (insertion schedules, thermal coupling); the driver stays unaware.
  std::vector<std::function<void(DemSystem&)>> post_step;

  double time = 0;  // s
  long step_count = 0;
  long rebuilds = 0;
  Timers timers;

  // Observables
  double kinetic_energy() const;     // J, translational
  double rotational_energy() const;  // J
  double potential_energy_gravity() const;  // J, -m g.x
  double elastic_energy();           // J, Hertz normal springs of current contacts
  size_t contact_count() const;      // pair + wall contacts with overlap > 0
  double max_overlap_ratio() const;  // max delta / min(R_i, R_j)
  size_t pair_list_size() const { return pairs_.size(); }
  double total_mass() const;

  // Current contacts for observers (thermal): pair index range, partner, overlap. Valid after step().
  const std::vector<PairEntry>& pairs() const { return pairs_; }
  const std::vector<double>& pair_overlap() const { return pair_delta_; }
  const std::vector<double>& pair_normal_force() const { return pair_fn_; }
  const std::vector<uint32_t>& ghost_owner() const { return ghost_owner_; }
  // Wall contacts of local particle i: [wall_offset[i], wall_offset[i+1]) into wall_* arrays.
  const std::vector<uint32_t>& wall_offset() const { return wall_off_; }
  const std::vector<uint32_t>& wall_element() const { return wall_elem_; }
  const std::vector<double>& wall_overlap() const { return wall_delta_; }
  const std::vector<double>& wall_normal_force() const { return wall_fn_; }
  const std::vector<uint32_t>& particle_pair_offsets() const { return part_off_; }
  // The local particle that pair-list index j stands for: j itself, or a ghost's owner. Ghost
  // indices count from the number of locals at the last build: an insertion (add_particle) appends
  // locals and drops the ghosts before the next rebuild, and until then the lists still name the
  // ghosts by their old indices. Counted from the grown p.n_local, the rebuild's history gather
  // took the new particles, or other ghosts' owners, for the owners of every pair across a
  // periodic boundary: those contacts lost their tangential history at each insertion, and a
  // few had another pair's history restored to them (session 28; test "an insertion keeps the
  // history of contacts across a periodic boundary").
  uint32_t owner(uint32_t j) const { return j < n_local_at_build_ ? j : ghost_owner_[j - n_local_at_build_]; }

  // Contact history, exposed for checkpoints: key = (id_a, id_b) or (id, wall element).
  struct HistoryRecord { int64_t a, b; Vec3 shear, roll; };
  std::vector<HistoryRecord> pair_history() const;
  std::vector<HistoryRecord> wall_history() const;
  // Restart: lay out the lists exactly as the last rebuild did (from pos_at_build, stored order)
  // and fill their history, so a restarted run continues bit for bit.
  void restore_lists(const std::vector<HistoryRecord>& pair_h, const std::vector<HistoryRecord>& wall_h);
  int64_t next_id() const { return next_id_; }
  void set_next_id(int64_t n) { next_id_ = n; }

  // Refresh ghost copies of per-particle properties after a module changed them (radius, T,
  // compliances). mechanics_changed = false when only temperatures changed (one-way coupling):
  // then the energy check keeps its baseline (with true, radius growth also widens the list's sweep bound).
  void sync_ghost_properties(bool mechanics_changed = true);
  // Call before a module changes radii or compliances (two-way coupling): the mechanical energy
  // then, so sync_ghost_properties(true) books the change as a source and the energy check goes on
  // (without it, the check restarts its baseline).
  void begin_property_change();
  // Kinetic + rotational + gravitational + elastic (incl. cohesion) energy (J); lists must be valid.
  double mechanical_energy();
  // Copies particle positions etc. to ghosts (done each step; public for tests).
  void update_ghosts();
  // Rebuilds now: wraps periodic coordinates, removes deleted, sorts, ghosts, lists.
  void rebuild();
  // Brute-force contact set (overlapping pairs by owner id) for testing the neighbour list.
  std::vector<std::pair<int64_t, int64_t>> brute_force_contacts() const;
  std::vector<std::pair<int64_t, int64_t>> list_contacts() const;
  double max_radius() const;
  std::vector<char> removed;  // per local particle: marked for deletion by an outlet
  bool crossed(size_t i) const { return i < removed.size() && removed[i]; }
  size_t particles_in_flow() const {  // local particles not past an outlet
    size_t n = 0;
    for (size_t i = 0; i < p.n_local; ++i) n += !crossed(i);
    return n;
  }
  // Outlet crossings awaiting deletion (DemSettings::outlet_delete_within_steps); a checkpoint keeps it.
  long pending_removal_step() const { return pending_removal_step_; }
  void set_pending_removal_step(long s) { pending_removal_step_ = s; }
  // Pin the threads' shares of the pair loop and of the particle loops (fractions, one per thread
  // of omp_get_max_threads()) and stop re-cutting them. For tests: no split may change a result.
  void pin_thread_shares(const std::vector<double>& shares);
  // The threads' current shares (-): of the pair loop's blocks, and of the local particles.
  const BalancedSplit& pair_split() const { return pair_split_; }
  const BalancedSplit& particle_split() const { return particle_split_; }

private:
  template <RollingModel RM, bool VarT> void compute_forces();
  void dispatch_forces();
  void integrate_first_half();
  void integrate_second_half();
  void check_rebuild();
  void build_ghosts();
  void build_pairs();
  void build_walls();
  void apply_outlets();
  void stability_check();

  int n_mat_;
  std::vector<PairPropertyTable> pair_table;  // n_mat * n_mat, symmetric; changed through set_pair() only
  int64_t next_id_ = -1;
  double energy_last_ = NAN;      // mechanical energy at the last stability check (J)
  double energy_sources_ = 0;     // energy brought in by inserted particles since then, minus that taken out (J)
  double energy_before_change_ = NAN;  // mechanical energy before a property change (begin_property_change)
  bool forces_valid_ = false;
  bool do_kick_ = true;
  mutable double last_max_overlap_ = 0;
  size_t n_local_at_build_ = 0;  // p.n_local when the ghosts and lists were built (owner())
  mutable std::vector<double> sum_scratch_;  // the chunk sums of the energies (fixed_chunk_sum.hpp)
  long pending_removal_step_ = -1;  // step of the first outlet crossing not yet deleted (-1: none)
  bool need_rebuild_ = true;
  int rebuilds_since_sort_ = 0;
  double cell_size_ = 0;

  // Ghosts: owner index and image shift
  std::vector<uint32_t> ghost_owner_;
  std::vector<Vec3> ghost_shift_;

  // Pair list, its history, and per-pair results of the current step
  std::vector<PairEntry> pairs_;
  std::vector<Vec3> pair_shear_, pair_roll_;
  // Per-pair results of this step, one record per pair, written only for pairs with a gathered
  // partner (compute_forces): the gather reads a record with one or two cache-line loads.
  struct PairOut { Vec3 F; Vec3 T[2]; };  // force on a; torques on a (T[0]) and b (T[1])
  std::vector<PairOut> pair_out_;
  std::vector<double> pair_delta_, pair_fn_;
  // Per local particle: the pairs it takes part in (CSR); entry = pair index * 2 + (0 if a, 1 if b)
  std::vector<uint32_t> part_off_, part_pairs_;
  std::vector<uint32_t> part_mid_;  // per local particle: its first entry of a tail pair (lays out the CSR)
  // Per local particle: the first and last block of the list holding one of its pairs (build_pairs;
  // kNoBlock: it has none), and whether it is summed by the gather this step (its blocks lie in two
  // threads' shares) or straight in the pair loop (compute_forces).
  static constexpr uint32_t kNoBlock = 0xffffffffu;
  std::vector<uint32_t> part_block_lo_, part_block_hi_;
  std::vector<unsigned char> part_gathered_;
  std::vector<int> block_thread_;  // per block: the thread whose share holds it this step
  // The list's blocks (build_pairs): pairs [bl B, (bl + 1) B) with B = kBlockPairs, front first
  static constexpr size_t kBlockPairs = 2048;
  std::vector<double> pair_gap_;    // m, per pair: gap at the last build (-1: touching, the front)
  std::vector<uint32_t> block_front_end_, block_active_end_;  // per block: end of the front; of the pairs swept now
  double max_disp_since_build_ = 0; // m, running maximum over steps of max_i |x_i - x_i at build|
  double max_growth_since_build_ = 0;  // m, max_i (R_i - R_i at build), running maximum
  std::vector<double> radius_at_build_;  // m, per local particle
  uint32_t active_end(size_t block) const;
  bool in_front(size_t k) const { return pair_gap_[k] < 0; }  // pair k touched at the last build
  double max_displacement2_since_build() const;  // m^2, max_i |x_i - x_i at build|^2
  // This step's list check, measured in the first half-kick (integrate_first_half): a rebuild is
  // due regardless of the displacements, else the largest displacement since the build (m^2).
  bool rebuild_due_ = true;
  double d2max_at_kick_ = 0;
  // The outlets' scan of this step's kick (integrate_first_half): whether a particle may have
  // crossed, valid until a rebuild moves the particles (apply_outlets).
  bool outlet_hit_at_kick_ = true, outlet_scan_valid_ = false;
  std::vector<unsigned char> pair_touch_;  // per pair: touching at this evaluation (the sweep's flag)

  // The threads' shares of the pair loop (by block) and of the per-particle loops (the gather and
  // the first half-kick), re-cut from their measured times (balanced_split.hpp).
  BalancedSplit pair_split_, particle_split_;

  // Wall contact list (sorted by particle), history and results
  std::vector<uint32_t> wall_off_, wall_elem_;
  // Per-thread scratch for one particle's wall candidates in compute_forces (closest points and
  // touch flags), max_wall_candidates_ (the most any particle has, counted by build_walls) per
  // thread, grown before the particle loop when short: no cap on a particle's candidates (a fine
  // mesh can give dozens) and no allocation inside the loop.
  std::vector<ClosestPoint> wall_cp_scratch_;
  std::vector<unsigned char> wall_touch_scratch_;
  size_t max_wall_candidates_ = 0;
  std::vector<Vec3> wall_shear_, wall_roll_;
  std::vector<double> wall_delta_, wall_fn_;
};

}  // namespace gransol::dem
