#pragma once
// The observables of observations.hpp computed from a run directory (snapshots/*.h5 and
// mass_out.csv), in the plane frame the cases use (x down the slope, z normal to the plane at
// z = 0, or y normal with ObservableSettings::up_axis = 1 as in the Chapter 3 cases). Each observation averages the snapshots within +-window_s of its time.
#include "observations.hpp"
#include "dem/vec3.hpp"
#include <string>
#include <vector>

namespace gransol::analysis {

struct Snapshot {
  double t = 0;  // s
  std::vector<dem::Vec3> pos, vel;            // m, m/s
  std::vector<double> radius, mass, T, q_wall;  // m, kg, K, W (heat from walls into the particle)
};
struct OutletRecord { double t, mass, T; };  // s, kg, K

struct RunData {
  std::string dir;
  std::vector<Snapshot> snaps;
  std::vector<OutletRecord> out;  // sorted by time
};
RunData load_run(const std::string& dir);
// Only the snapshots whose time lies within +-window_s of one of `times` (s): a long run's
// hundreds of snapshots need not all be in memory for a profile at three times.
RunData load_run(const std::string& dir, const std::vector<double>& times, double window_s);


struct ObservableSettings {
  double window_s = 0.0;         // half-width of the snapshot averaging window (s); 0: nearest snapshot
  double section_m = 5e-3;       // section length along x (Appendix A.4's 5 mm sections)
  double y_band_m = 1e-3;        // half-width of the lateral band when y is given
  double z_band_m = 0.25e-3;     // half-width of the layer when z is given (temperature)
  double subcell_m = 1e-3;       // sub-cell size for the free surface and the bed top
  double outlet_window_s = 0.02; // outlet_temperature: particles leaving in (t - this, t]
  // The plane normal: 2 (z, the frame of incline_deg cases, the default) or 1 (y, the Chapter 3
  // cases). The other of y and z runs across the plane; an observation's y is always the
  // across coordinate and its z the height, whichever axes they are.
  int up_axis = 2;
};

// Free-surface velocity along the plane (Figure 2.12's form): the surface_velocity observable in
// consecutive sections of length section_m from x0 to x1 (m), at time t (s), averaged over the
// snapshots within +-window_s (Appendix A.4 averages the model at t - dt, t and t + dt).
struct SurfaceProfile {
  double t = 0;
  std::vector<double> snapshot_t;   // s, the snapshots averaged (snapshots_at)
  std::vector<double> x, v;          // section centres (m) and mean speeds (m/s; NaN: empty)
};
SurfaceProfile surface_velocity_profile(const RunData& run, double t, double x0, double x1, const ObservableSettings& s);

// The snapshots an observation at time t averages: those within +-window_s of t, or the nearest
// one when the window holds none (or is 0).
std::vector<const Snapshot*> snapshots_at(const RunData& run, double t, double window_s);

// The model's value of one observation. Returns NaN where the run has no particle there.
double model_value(const RunData& run, const Observation& o, const ObservableSettings& s);

}  // namespace gransol::analysis
