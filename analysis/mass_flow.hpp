#pragma once
// The steady mass flow of a run with an outlet: the onset of steady state t_s, the trendline
// m(t) = beta_1 t + beta_0 of the mass out after t_s (thesis Eq. 3.11, Table 3.9) and the
// inlet-outlet mass-rate difference over the same window (Table 3.10). Free functions over plain
// vectors so a test can call them on a constructed signal.
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace gransol::analysis {

struct SteadyCriteria {
  double bin_s = 0.04;     // outlet rate in bins of this width (s)
  double band = 0.15;      // every later bin within this fraction of the final-half mean rate
  double trend = 0.05;     // and the rate's linear trend over the rest of the run below this fraction
  double min_window = 0.25; // the steady window must cover at least this fraction of the run (else any
                            // smoothly rising rate looks flat over its last few bins)
  double grid_s = 0.01;    // the cumulative mass is sampled on this grid for the fit (Appendix A.5.1: dt = 0.01 s)
  // A fit window given instead of searched for (s; NaN: search). Appendix A.5.1 hard-codes its fit
  // windows and the thesis chose t_s by eye; a flow that settles late in its run (the Chapter 2
  // hopper's plane, session 38: its outflow levels off at about 4.75 s of a 6 s run) can never pass the search above,
  // whose reference is the mean of the run's second half. With a window given, the same band and
  // trend test is applied to the bins starting at or after it, against their own mean, and
  // min_window does not apply: `steady` then says whether the given window passes.
  double window_from_s = std::numeric_limits<double>::quiet_NaN();
};

struct SteadyMassFlow {
  bool steady = false;     // a t_s was found; otherwise the fit uses the final half of the run
  double t_steady_s = 0;   // s
  double window_from_s = 0, window_to_s = 0;  // fit window (s)
  double beta1_kg_s = 0;   // slope of the mass-out trendline (kg/s)
  double beta0_kg = 0;     // its intercept (kg)
  double inflow_kg_s = 0;  // slope of the inserted mass over the same window (kg/s); 0 if none was inserted in it
  double inlet_outlet_diff_pct = 0;  // 100 (beta_1 - inflow) / inflow (%); NaN (null in JSON) without inflow
  int events = 0;          // outlet events in the window
};

// out_t, out_m: outlet event times (s, any order) and masses (kg). in_t, in_cum: times (s) and the
// cumulative inserted mass (kg) at those times. t_end: end of the run (s).
// t_s is the start of the first bin after which (a) every bin stays within `band` of the mean rate
// of the run's second half and (b) the linear trend of the rate over the rest of the run changes it
// by less than `trend` (the test of scripts/heated_report.py; the thesis chose t_s by eye, its
// Appendix A.5.1 hard-codes the fit windows).
SteadyMassFlow steady_mass_flow(const std::vector<double>& out_t, const std::vector<double>& out_m,
                                const std::vector<double>& in_t, const std::vector<double>& in_cum, double t_end,
                                const SteadyCriteria& c = {});

// The summary.json keys of a result, mass flows times `scale` (to the measured domain) in g and g/s:
// mass_flow_scale, steady_found, t_steady_s (NaN when not steady), mass_flow_window_from_s,
// mass_flow_g_per_s, beta0_g, mass_inflow_g_per_s, inlet_outlet_diff_pct.
std::map<std::string, double> mass_flow_summary(const SteadyMassFlow& f, double scale);

}  // namespace gransol::analysis
