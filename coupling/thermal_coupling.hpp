#pragma once
// Two-way coupling of per-particle heat transfer to the DEM flow. Every `interval` DEM steps:
//  1. build the thermal network from the current contacts and geometry (thermal/network.hpp),
//  2. advance temperatures over interval * dt (explicit enthalpy update, or CVODE),
//  3. two-way only: refresh each particle's E(T), nu(T) compliances, grow or shrink its radius by
//     thermal expansion (mass kept), and let contacts look e, mu_s, mu_r up at the contact
//     temperature (uniform tables set up once at attach time).
// One-way: temperatures evolve, properties stay at the inlet values. Off: nothing runs, nothing is paid.
#include "app/case.hpp"
#include "app/simulation.hpp"
#include "materials/air.hpp"
#include "thermal/network.hpp"
#include <array>
#include <map>
#include <string>

namespace gransol::coupling {

struct ThermalOptions {
  long interval_steps = 100;
  bool two_way = true;
  bool follow_elastic = true, follow_restitution = true, follow_friction = true;
  bool expansion = true;
  bool use_cvode = false;
  bool contact_conduction = true, gas_gap = true, convection = true, radiation_surroundings = true, radiation_bed = true;
  double ambient_T = 296.15, surroundings_T = 296.15;
  double gas_velocity = 0;        // m/s, air velocity (air at rest by default)
  double real_E_scale = 1.0;      // E_real / E_simulated, for the contact-radius correction
  double incident_flux = 0, flux_x0 = -1e3, flux_x1 = 1e3;  // W/m2 and the window in x (m)
  double zeta = 0.4;              // fluid-layer thickness / R for the gas gap
  double heater_T = 0, heater_radius = 0.0445, heater_distance = 0.0572;  // K (0: none), m, m
  double l_min = 1e-7;            // m, minimum gas gap (order of the mean free path of air)
  double T_ref = 296.15;          // K, reference temperature of the inserted radii
  double k_override = 0, eps_override = 0;
  dem::Vec3 up{0, 0, 1};          // direction away from the bed (free-surface test)
};
ThermalOptions options_from_case(const app::Case& c);

class ThermalCoupling : public app::StepModule {
public:
  ThermalCoupling(const app::Case& c, ThermalOptions o, dem::DemSystem& sys);
  void after_step(dem::DemSystem& sys) override;
  void add_timeseries(std::map<std::string, double>& row) const override;
  void add_summary(std::map<std::string, double>& s) const override;
  std::map<std::string, double> state() const override;
  void restore_state(const std::map<std::string, double>& s) override;
  double seconds() const override { return seconds_; }

  // Builds the network of the current state (public for tests).
  thermal::Network build_network(const dem::DemSystem& sys) const;
  void advance(dem::DemSystem& sys, double dt);  // one coupling update over dt
  const std::array<double, thermal::kNumPaths>& energy_by_path() const { return energy_; }
  double stored_enthalpy(const dem::DemSystem& sys) const;
  double closure_error(const dem::DemSystem& sys) const;  // relative
  thermal::CvodeStats cvode_stats;
  thermal::ExplicitStats explicit_stats;
  ThermalOptions opt;

private:
  void refresh_properties(dem::DemSystem& sys);
  void book_inflow_outflow(const dem::DemSystem& sys);
  const app::Case& case_;
  materials::AirProperties air_;
  std::vector<thermal::HeatCapacity> cap_;   // per material
  std::vector<double> k_solid_, eps_;        // per material
  std::vector<std::string> wall_bc_;
  std::array<double, thermal::kNumPaths> energy_{};
  double E_in_ = 0, E_out_ = 0, closure_last_ = NAN;
  int64_t max_id_seen_ = -1;
  size_t outlet_seen_ = 0;
  long steps_since_ = 0;
  double seconds_ = 0;
  double T_min_ = 1e300, T_max_ = 0, T_table_lo_ = 0, T_table_hi_ = 1e300;
  bool warned_range_ = false;
};

// Attaches the thermal module to a run when its case has [thermal] enabled = true.
int attach(app::Simulation& sim);

}  // namespace gransol::coupling
