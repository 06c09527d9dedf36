#include "thermal_coupling.hpp"
#include "dem/contact_law.hpp"
#include "materials/correlations.hpp"
#include "thermal/heat_paths.hpp"
#include <chrono>
#include <cmath>
#include <iostream>

namespace gransol::coupling {

using namespace gransol::dem;
using namespace gransol::thermal;

ThermalOptions options_from_case(const app::Case& c) {
  const auto& t = c.thermal;
  ThermalOptions o;
  o.interval_steps = long(t.num.at("coupling_interval_steps"));
  o.two_way = t.str.at("coupling") == "two_way";
  const std::string f = t.str.at("follow");
  o.follow_elastic = f == "all" || f == "elastic_only";
  o.follow_restitution = f == "all" || f == "restitution_only";
  o.follow_friction = f == "all" || f == "friction_only";
  // "expansion_only": no contact property follows temperature; radii still expand (when
  // thermal_expansion is on), so expansion's effect on the flow can be isolated.
  o.use_cvode = t.str.at("integrator") == "cvode";
  o.contact_conduction = t.flag.at("contact_conduction");
  o.gas_gap = t.flag.at("gas_gap_conduction");
  o.convection = t.flag.at("convection");
  o.radiation_surroundings = t.flag.at("radiation_surroundings");
  o.radiation_bed = t.flag.at("radiation_in_bed");
  o.expansion = t.flag.at("thermal_expansion");
  o.ambient_T = t.num.at("ambient_T_K");
  o.surroundings_T = t.num.at("surroundings_T_K");
  o.gas_velocity = t.num.at("gas_velocity_m_s");
  o.real_E_scale = t.num.at("real_E_scale");
  o.incident_flux = t.num.at("incident_flux_W_m2");
  o.flux_x0 = t.num.at("flux_x0_m");
  o.up = {t.num.at("up_x"), t.num.at("up_y"), t.num.at("up_z")};
  o.flux_x1 = t.num.at("flux_x1_m");
  o.zeta = t.num.at("gas_gap_cutoff_ratio");
  o.heater_T = t.num.at("heater_T_K");
  o.heater_radius = t.num.at("heater_radius_m");
  o.heater_distance = t.num.at("heater_distance_m");
  o.k_override = t.num.at("conductivity_override_W_mK");
  o.eps_override = t.num.at("emissivity_override");
  return o;
}

ThermalCoupling::ThermalCoupling(const app::Case& c, ThermalOptions o, DemSystem& sys)
    : opt(o), case_(c), air_(materials::AirProperties::load(materials::MaterialLibrary::default_dir())) {
  for (auto& name : c.material_names) {
    const auto& m = c.lib.material(name);
    HeatCapacity hc;
    hc.a = m.cp_a;
    hc.b = m.cp_b;
    hc.c_const = m.cp_const > 0 ? m.cp_const : 1000.0;
    cap_.push_back(hc);
    k_solid_.push_back(opt.k_override > 0 ? opt.k_override : m.k_solid.eval(300));
    eps_.push_back(opt.eps_override > 0 ? opt.eps_override : m.emissivity.eval(300));
  }
  wall_bc_ = c.thermal.wall_bc_kind;
  sys.p.field("heat_flow");
  sys.p.field("heat_flow_wall");  // W into the particle from walls (conduction solid + gas gap, flux)
  sys.p.field("radius_ref");  // radius at T_ref, set when first seen
  // Two-way: contact properties follow the contact temperature through uniform tables.
  T_table_lo_ = 0;
  T_table_hi_ = 1e300;
  for (size_t a = 0; a < c.material_names.size(); ++a)
    for (size_t b = a; b < c.material_names.size(); ++b) {
      if (!c.lib.has_pair(c.material_names[a], c.material_names[b])) continue;
      const auto& P = c.lib.pair(c.material_names[a], c.material_names[b]);
      if (!P.e.is_constant()) { T_table_lo_ = std::max(T_table_lo_, P.e.T_min()); T_table_hi_ = std::min(T_table_hi_, P.e.T_max()); }
      if (!opt.two_way || (!opt.follow_friction && !opt.follow_restitution)) continue;
      PairPropertyTable t = sys.pair(int(a), int(b));
      const double lo = 200, hi = 1500;
      materials::TabulatedProperty beta("beta", P.e.nodes(), [&] {
        std::vector<double> v;
        for (double e : P.e.values()) v.push_back(restitution_beta(e));
        return v;
      }(), P.e.method());
      t.temperature_dependent = true;
      // Properties that do not follow temperature stay at the case (inlet) temperature.
      const double T0 = c.temperature_K;
      auto fixed = [&](double v) { return materials::TabulatedProperty::constant("fixed", v); };
      t.beta_T = materials::UniformTable::sample(opt.follow_restitution ? beta : fixed(t.beta), lo, hi);
      t.mu_s_T = materials::UniformTable::sample(opt.follow_friction ? P.mu_s : fixed(P.mu_s.eval(T0)), lo, hi);
      t.mu_r_T = materials::UniformTable::sample(opt.follow_friction ? P.mu_r : fixed(P.mu_r.eval(T0)), lo, hi);
      sys.set_pair(int(a), int(b), t);
    }
}

double ThermalCoupling::stored_enthalpy(const DemSystem& sys) const {
  double H = 0;
  for (size_t i = 0; i < sys.p.n_local; ++i)
    if (!sys.crossed(i)) H += sys.p.mass[i] * cap_[sys.p.material[i]].enthalpy(sys.p.temperature[i]);
  return H;
}

Network ThermalCoupling::build_network(const DemSystem& sys) const {
  const auto& p = sys.p;
  Network net;
  net.n = p.n_local;
  net.mass.assign(p.mass.begin(), p.mass.begin() + net.n);
  net.cap.resize(net.n);
  for (size_t i = 0; i < net.n; ++i) net.cap[i] = cap_[p.material[i]];
  const auto& pairs = sys.pairs();
  const auto& delta = sys.pair_overlap();
  const auto& fn = sys.pair_normal_force();
  std::vector<char> covered(net.n, 0);
  // A particle past an outlet that waits for its deletion (contact.outlet_delete_within_steps > 1)
  // has left the books at its crossing, at its temperature then (book_inflow_outflow): it takes no
  // part in the network, or the heat it exchanged would vanish with it (before session 29: closure
  // 1.9e-6 on the heated strip's 75-step window, 5% on a 400-step one; test "a particle past the
  // outlet, awaiting deletion, exchanges no heat"). DemSystem::crossed says which they are.
  for (size_t k = 0; k < pairs.size(); ++k) {
    const uint32_t a = pairs[k].a, bb = pairs[k].b, b = sys.owner(bb);
    if (sys.crossed(a) || sys.crossed(b)) continue;
    const Vec3 d = p.pos[bb] - p.pos[a];
    const double D = norm(d);
    const double Ra = p.radius[a], Rb = p.radius[bb];
    // Free-surface test from geometry: a particle with a neighbour clearly above it is covered.
    const double up = dot(d, opt.up);
    if (up > 0.4 * (Ra + Rb)) covered[a] = 1;
    if (-up > 0.4 * (Ra + Rb)) covered[b] = 1;
    if (a == b) continue;
    const double Reff = Ra * Rb / (Ra + Rb);
    const double Tm = 0.5 * (p.temperature[a] + p.temperature[b]);
    const int ma = p.material[a], mb = p.material[b];
    if (opt.contact_conduction && delta[k] > 0 && fn[k] > 0) {
      const double Esim = 1.0 / (p.compl_n[a] + p.compl_n[bb]);
      const double a_sim = hertz_contact_radius(fn[k], Reff, Esim);
      const double a_real = corrected_contact_radius(a_sim, Esim, Esim * opt.real_E_scale);
      net.edges.push_back({a, b, contact_conductance(k_solid_[ma], k_solid_[mb], a_real), kContactSolid});
    }
    if (opt.gas_gap) {
      const double kg = air_.k.eval(std::clamp(Tm, 300.0, 1100.0));
      const double H = gas_gap_conductance_sphere_sphere(kg, 2 * Reff, D, opt.zeta, opt.l_min);
      if (H > 0) net.edges.push_back({a, b, H, kGasGap});
    }
    if (opt.radiation_bed && D < Ra + Rb + 0.5 * std::min(Ra, Rb)) {
      const double eps = 0.5 * (eps_[ma] + eps_[mb]);
      net.edges.push_back({a, b, bed_radiation_conductance(eps, Ra + Rb, Tm), kBedRadiation});
    }
  }
  // Walls
  const auto& woff = sys.wall_offset();
  const auto& welem = sys.wall_element();
  const auto& wdelta = sys.wall_overlap();
  const auto& wfn = sys.wall_normal_force();
  for (uint32_t i = 0; i < net.n && i + 1 < woff.size(); ++i) {
    if (sys.crossed(i)) continue;
    for (uint32_t c = woff[i]; c < woff[i + 1]; ++c) {
      const uint32_t w = welem[c];
      const WallElement& we = sys.walls[w];
      const int grp = we.group;
      const std::string& kind = wall_bc_[grp];
      if (kind == "adiabatic") continue;
      ClosestPoint cp;
      if (!closest_point(we, p.pos[i], cp)) continue;
      const auto& bc = case_.thermal.wall_bc[grp];
      double Tw = bc.at("T_K");
      if (kind == "strip") {
        if (cp.point.x < bc.at("strip_x0_m") || cp.point.x > bc.at("strip_x1_m")) continue;
        Tw = bc.at("strip_T_K");
      }
      const double R = p.radius[i];
      if (kind == "flux") {
        // Heat flux q'' (W/m2) through the wall into the particles touching it, each taking
        // q'' pi R^2 (its projected area: a dense monolayer covers ~0.9 of the wall, so the power
        // delivered is ~0.9 q'' A). Limited to strip_x0_m <= x <= strip_x1_m when a strip is given.
        const bool strip = bc.at("strip_x1_m") > bc.at("strip_x0_m");
        if (strip && (cp.point.x < bc.at("strip_x0_m") || cp.point.x > bc.at("strip_x1_m"))) continue;
        if (wdelta[c] > 0) net.flow.push_back({i, bc.at("flux_W_m2") * M_PI * R * R, kWallFlux});
        continue;
      }
      const int mw = we.material, mp = p.material[i];
      if (opt.contact_conduction && wdelta[c] > 0 && wfn[c] > 0) {
        const double Esim = 1.0 / (p.compl_n[i] + sys.wall_compl_n[w]);
        const double a_real = corrected_contact_radius(hertz_contact_radius(wfn[c], R, Esim), Esim, Esim * opt.real_E_scale);
        net.lin.push_back({i, contact_conductance(k_solid_[mp], k_solid_[mw], a_real), Tw, kWallSolid});
      }
      if (opt.gas_gap) {
        const double kg = air_.k.eval(std::clamp(0.5 * (Tw + p.temperature[i]), 300.0, 1100.0));
        const double H = gas_gap_conductance_sphere_plane(kg, R, cp.dist, opt.zeta, opt.l_min);
        if (H > 0) net.lin.push_back({i, H, Tw, kWallGasGap});
      }
    }
  }
  // Free-surface particles: convection, radiation to the surroundings, incident flux.
  for (uint32_t i = 0; i < net.n; ++i) {
    if (covered[i] || sys.crossed(i)) continue;
    const double R = p.radius[i], d = 2 * R, T = p.temperature[i];
    const int m = p.material[i];
    if (opt.convection) {
      const double Tf = std::clamp(0.5 * (T + opt.ambient_T), 300.0, 1100.0);
      const double speed = norm(p.vel[i] - Vec3{opt.gas_velocity, 0, 0});
      const double h = ranz_marshall_h(speed, d, air_.k.eval(Tf), air_.mu.eval(Tf), materials::air_density(Tf), air_.Pr.eval(Tf));
      net.lin.push_back({i, h * 2 * M_PI * R * R, opt.ambient_T, kConvection});  // exposed hemisphere
    }
    if (opt.radiation_surroundings) net.rad.push_back({i, eps_[m] * M_PI * R * R, opt.surroundings_T, kRadiationSurroundings});
    if (opt.heater_T > 0) {
      // Heater disk to particle, as Appendix A.3.2.1 writes it: Q = eps A_h F_h->p sigma (T_h^4 - T^4),
      // F from the coaxial-disk view factor (Eq. 3.8-3.9) with the particle as the small disk.
      const double F = view_factor_coaxial_disks(opt.heater_radius, R, opt.heater_distance);
      net.rad.push_back({i, eps_[m] * M_PI * opt.heater_radius * opt.heater_radius * F, opt.heater_T, kHeater});
    }
    if (opt.incident_flux > 0 && p.pos[i].x >= opt.flux_x0 && p.pos[i].x <= opt.flux_x1)
      net.flow.push_back({i, eps_[m] * opt.incident_flux * M_PI * R * R, kIncidentFlux});
  }
  net.finalize();
  return net;
}

void ThermalCoupling::book_inflow_outflow(const DemSystem& sys) {
  const auto& p = sys.p;
  const int64_t seen = max_id_seen_;  // ids are handed out in increasing order
  // Outflow first: a particle that came in and left between two updates was never seen here; it
  // exchanged no heat, so it is booked as inflow and outflow at its one temperature.
  for (; outlet_seen_ < sys.outlet_events.size(); ++outlet_seen_) {
    const auto& e = sys.outlet_events[outlet_seen_];
    // With the leaving particle's own heat capacity (a wall material listed first has another).
    const double H = e.mass * cap_[e.material].enthalpy(e.temperature);
    E_out_ += H;
    if (e.id > seen) E_in_ += H;
    max_id_seen_ = std::max(max_id_seen_, e.id);
  }
  // Present particles not yet seen (one marked for removal is booked through its outlet event).
  for (size_t i = 0; i < p.n_local; ++i)
    if (p.id[i] > seen && !sys.crossed(i)) {
      E_in_ += p.mass[i] * cap_[p.material[i]].enthalpy(p.temperature[i]);
    }
  for (size_t i = 0; i < p.n_local; ++i) max_id_seen_ = std::max(max_id_seen_, p.id[i]);
}

void ThermalCoupling::advance(DemSystem& sys, double dt) {
  auto t0 = std::chrono::steady_clock::now();
  book_inflow_outflow(sys);
  auto& p = sys.p;
  Network net = build_network(sys);
  std::vector<double> T(p.temperature.begin(), p.temperature.begin() + net.n);
  if (opt.use_cvode) {
    cvode_advance(net, T, dt, 1e-8, 1e-6, energy_, &cvode_stats);
  } else {
    const double dts = explicit_stable_dt(net, T);
    const int sub = std::max(1, int(std::ceil(dt / (0.5 * dts))));
    explicit_advance(net, T, dt, sub, energy_, &explicit_stats);
  }
  std::vector<double> Q;
  net.heat_flows(T, Q);
  auto& hw = p.field("heat_flow_wall");
  std::fill(hw.begin(), hw.end(), 0.0);
  for (auto& b : net.lin)
    if (b.path == kWallSolid || b.path == kWallGasGap) hw[b.i] += b.H * (b.T_b - T[b.i]);
  for (auto& b : net.flow)
    if (b.path == kWallFlux) hw[b.i] += b.Q;
  auto& hf = p.field("heat_flow");
  for (size_t i = 0; i < net.n; ++i) {
    if (!(T[i] > 0)) throw std::runtime_error("thermal update produced a temperature at or below 0 K");
    p.temperature[i] = T[i];
    hf[i] = Q[i];
    T_min_ = std::min(T_min_, T[i]);
    T_max_ = std::max(T_max_, T[i]);
  }
  if (opt.two_way) {
    sys.begin_property_change();
    refresh_properties(sys);
  }
  sys.sync_ghost_properties(opt.two_way);
  closure_last_ = closure_error(sys);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void ThermalCoupling::refresh_properties(DemSystem& sys) {
  auto& p = sys.p;
  auto& rref = p.field("radius_ref");
  if ((T_min_ < T_table_lo_ - 1e-6 || T_max_ > T_table_hi_ + 1e-6) && !warned_range_) {
    if (case_.out_of_range == materials::OutOfRange::Refuse)
      throw std::runtime_error("particle temperatures left the material tables' range and the case refuses");
    std::cerr << "warning: particle temperatures [" << T_min_ << ", " << T_max_ << "] K leave the material tables' range ["
              << T_table_lo_ << ", " << T_table_hi_ << "] K; properties clamped (reported once)\n";
    warned_range_ = true;
  }
  for (size_t i = 0; i < p.n_local; ++i) {
    const auto& M = case_.lib.material(case_.material_names[p.material[i]]);
    const double T = p.temperature[i];
    if (opt.follow_elastic) {
      const double E = M.E.eval(T) * case_.E_scale, nu = M.nu.eval(T);
      p.compl_n[i] = normal_compliance(E, nu);
      p.compl_t[i] = shear_compliance(E, nu);
    }
    if (opt.expansion && M.thermal_expansion > 0) {
      // First sight: the inserted radius is the size-table radius, measured at T_ref (ambient).
      if (rref[i] == 0) rref[i] = p.radius[i];
      const double R = rref[i] * (1 + M.thermal_expansion * (T - opt.T_ref));
      p.radius[i] = R;
      p.inv_inertia[i] = 1.0 / (0.4 * p.mass[i] * R * R);
    }
  }
}

void ThermalCoupling::after_step(DemSystem& sys) {
  // Inflow and outflow are booked every step (cheap: only when particles came or went), so a
  // particle that enters and leaves between two updates is booked once each way, exactly.
  if (sys.next_id() - 1 > max_id_seen_ || outlet_seen_ < sys.outlet_events.size()) book_inflow_outflow(sys);
  if (++steps_since_ < opt.interval_steps) return;
  if (!sys.lists_valid()) { steps_since_ = opt.interval_steps - 1; return; }  // after an insertion: next step
  steps_since_ = 0;
  advance(sys, opt.interval_steps * sys.settings.dt);
}

double ThermalCoupling::closure_error(const DemSystem& sys) const {
  double boundary = 0, gross = 0;
  for (int k = 0; k < kNumPaths; ++k)
    if (!is_internal(k)) { boundary += energy_[k]; gross += std::fabs(energy_[k]); }
  const double H = stored_enthalpy(sys);
  // Stored now = inflow - outflow + boundary heat (H0 is folded into E_in: particles present at the
  // first update are booked as inflow then).
  const double resid = H - (E_in_ - E_out_ + boundary);
  return std::fabs(resid) / std::max(gross, 1e-300);
}

void ThermalCoupling::add_timeseries(std::map<std::string, double>& row) const {
  for (int k = 0; k < kNumPaths; ++k) row[std::string("heat_") + path_name(k) + "_J"] = energy_[k];
}

void ThermalCoupling::add_summary(std::map<std::string, double>& s) const {
  for (int k = 0; k < kNumPaths; ++k) s[std::string("heat_") + path_name(k) + "_J"] = energy_[k];
  s["thermal_enthalpy_in_J"] = E_in_;
  s["thermal_enthalpy_out_J"] = E_out_;
  s["thermal_closure_rel"] = closure_last_;  // |stored - (in - out + boundary)| / sum |boundary|
  s["thermal_T_min_K"] = T_min_;
  s["thermal_T_max_K"] = T_max_;
  s["thermal_cvode_steps"] = double(cvode_stats.steps);
  s["thermal_cvode_rhs"] = double(cvode_stats.rhs_evals);
  s["thermal_explicit_steps"] = double(explicit_stats.steps);
}

std::map<std::string, double> ThermalCoupling::state() const {
  std::map<std::string, double> s;
  for (int k = 0; k < kNumPaths; ++k) s[std::string("E_") + path_name(k)] = energy_[k];
  s["E_in"] = E_in_;
  s["E_out"] = E_out_;
  s["max_id_seen"] = double(max_id_seen_);
  s["outlet_seen"] = double(outlet_seen_);
  s["steps_since"] = double(steps_since_);
  s["T_min"] = T_min_;
  s["T_max"] = T_max_;
  return s;
}
void ThermalCoupling::restore_state(const std::map<std::string, double>& s) {
  for (int k = 0; k < kNumPaths; ++k) energy_[k] = s.at(std::string("E_") + path_name(k));
  E_in_ = s.at("E_in");
  E_out_ = s.at("E_out");
  max_id_seen_ = int64_t(s.at("max_id_seen"));
  outlet_seen_ = size_t(s.at("outlet_seen"));
  steps_since_ = long(s.at("steps_since"));
  T_min_ = s.at("T_min");
  T_max_ = s.at("T_max");
}

int attach(app::Simulation& sim) {
  const app::Case& c = sim.the_case();
  if (!c.thermal.enabled) return 0;
  sim.module = std::make_unique<ThermalCoupling>(c, options_from_case(c), sim.system());
  return 1;
}

}  // namespace gransol::coupling

int attach_thermal(gransol::app::Simulation& sim) { return gransol::coupling::attach(sim); }
