#pragma once
// Measured (or synthetic) observations that `gransol diagnose` sets beside a model run.
// File format (docs/diagnosis.md): CSV with the header  observable,t,x,y,z,value,sigma
//   observable  one of known_observables() (each documented with its unit there)
//   t           s, time of the observation (the model averages snapshots within the window)
//   x, y, z     m, case coordinates (plane frame: x down the slope, y across, z normal to the plane);
//               an empty y or z means "whole width" / "whole depth"; x is empty for whole-run
//               observables (mass_out, outlet_temperature)
//   value       in the observable's SI unit
//   sigma       > 0, the measurement's standard uncertainty in the same unit
// or HDF5 with one dataset per column (observable as a string array; NaN for an empty coordinate).
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace gransol::analysis {

struct ObservationError : std::runtime_error { using std::runtime_error::runtime_error; };

struct Observation {
  std::string observable;
  double t = 0, x = NAN, y = NAN, z = NAN;  // s, m, m, m (NaN: not given)
  double value = 0, sigma = 0;              // observable's unit
  int line = 0;                             // where it came from (1-based line or row)
};

// Known observables and their SI units.
struct ObservableInfo { const char* name; const char* unit; bool needs_x; const char* doc; };
const std::vector<ObservableInfo>& known_observables();
const ObservableInfo* find_observable(const std::string& name);

// Limits an observation must respect: the case's domain and duration.
struct ObservationLimits {
  double lo[3] = {-INFINITY, -INFINITY, -INFINITY}, hi[3] = {INFINITY, INFINITY, INFINITY};  // m
  double t_end = INFINITY;                                                                      // s
};

// Reads and checks every line; errors name the file and line.
std::vector<Observation> read_observations(const std::string& path, const ObservationLimits& lim);
std::vector<Observation> parse_observations_csv(const std::string& text, const std::string& name, const ObservationLimits& lim);
void write_observations_csv(const std::string& path, const std::vector<Observation>& obs);

}  // namespace gransol::analysis
