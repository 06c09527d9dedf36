#include "mass_flow.hpp"
#include <algorithm>
#include <cmath>

namespace gransol::analysis {

namespace {
// Least-squares line y = a x + b; returns {a, b}.
std::pair<double, double> line_fit(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 2) return {0, n ? y[0] : 0};
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) { mx += x[i]; my += y[i]; }
  mx /= double(n);
  my /= double(n);
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) { sxx += (x[i] - mx) * (x[i] - mx); sxy += (x[i] - mx) * (y[i] - my); }
  const double a = sxx > 0 ? sxy / sxx : 0;
  return {a, my - a * mx};
}
}  // namespace

SteadyMassFlow steady_mass_flow(const std::vector<double>& out_t_any, const std::vector<double>& out_m_any,
                                const std::vector<double>& in_t, const std::vector<double>& in_cum, double t_end,
                                const SteadyCriteria& c) {
  // Events by time (outlets record them per step in particle order; restarts append).
  std::vector<size_t> order(out_t_any.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return out_t_any[a] < out_t_any[b]; });
  std::vector<double> out_t, out_m;
  for (size_t i : order) { out_t.push_back(out_t_any[i]); out_m.push_back(out_m_any[i]); }
  SteadyMassFlow r;
  const size_t nb = size_t(std::floor(t_end / c.bin_s + 1e-9));
  std::vector<double> rate(nb, 0.0);
  for (size_t i = 0; i < out_t.size(); ++i) {
    const size_t b = size_t(out_t[i] / c.bin_s);
    if (b < nb) rate[b] += out_m[i] / c.bin_s;
  }
  double half = 0;
  for (size_t b = nb / 2; b < nb; ++b) half += rate[b];
  half = nb - nb / 2 > 0 ? half / double(nb - nb / 2) : 0;
  r.window_from_s = 0.5 * t_end;
  // The band and trend test on the bins from k on, against `ref`.
  auto passes = [&](size_t k, double ref) {
    bool in_band = true;
    for (size_t b = k; b < nb && in_band; ++b) in_band = std::fabs(rate[b] - ref) <= c.band * ref;
    if (!in_band) return false;
    std::vector<double> tc, rr;
    double mean = 0;
    for (size_t b = k; b < nb; ++b) { tc.push_back((double(b) + 0.5) * c.bin_s); rr.push_back(rate[b]); mean += rate[b]; }
    mean /= double(rr.size());
    const double change = std::fabs(line_fit(tc, rr).first) * (t_end - double(k) * c.bin_s) / std::max(mean, 1e-300);
    return change <= c.trend;
  };
  if (std::isfinite(c.window_from_s)) {
    // The window given: its first whole bin, its bins' own mean as the reference.
    const size_t k = size_t(std::max(0.0, std::ceil(c.window_from_s / c.bin_s - 1e-9)));
    double mean = 0;
    for (size_t b = k; b < nb; ++b) mean += rate[b];
    if (k + 3 <= nb) mean /= double(nb - k);
    r.steady = k + 3 <= nb && mean > 0 && passes(k, mean);
    r.t_steady_s = c.window_from_s;
    r.window_from_s = c.window_from_s;
  }
  for (size_t k = 0; !std::isfinite(c.window_from_s) && half > 0 && k + 3 < nb && double(nb - k) * c.bin_s >= c.min_window * t_end; ++k) {
    if (passes(k, half)) {
      r.steady = true;
      r.t_steady_s = double(k) * c.bin_s;
      r.window_from_s = r.t_steady_s;
      break;
    }
  }
  r.window_to_s = t_end;
  // Cumulative mass out on the grid (Appendix A.5.1 sums the events of each 0.01 s step).
  std::vector<double> tg, mg;
  double cum = 0;
  size_t e = 0;
  for (double t = 0; t <= t_end + 1e-12; t += c.grid_s) {
    while (e < out_t.size() && out_t[e] < t) cum += out_m[e++];
    if (t >= r.window_from_s - 1e-12) { tg.push_back(t); mg.push_back(cum); }
  }
  for (double t : out_t) r.events += (t >= r.window_from_s) ? 1 : 0;
  const auto [b1, b0] = line_fit(tg, mg);
  r.beta1_kg_s = b1;
  r.beta0_kg = b0;
  std::vector<double> ti, mi;
  for (size_t i = 0; i < in_t.size(); ++i)
    if (in_t[i] >= r.window_from_s - 1e-12) { ti.push_back(in_t[i]); mi.push_back(in_cum[i]); }
  // A case filled once before the window (the Chapter 2 hopper) inserts nothing in it: its cumulative
  // inserted mass is constant there, and the fit would return round-off (1e-32 kg/s, not 0), which made
  // the inlet-outlet difference 5e29%. No insertion in the window: no inflow, no difference (NaN, null).
  const bool inserted_in_window = mi.size() >= 2 && mi.back() != mi.front();
  r.inflow_kg_s = inserted_in_window ? line_fit(ti, mi).first : 0.0;
  r.inlet_outlet_diff_pct = r.inflow_kg_s > 0 ? 100.0 * (r.beta1_kg_s - r.inflow_kg_s) / r.inflow_kg_s : NAN;
  return r;
}

std::map<std::string, double> mass_flow_summary(const SteadyMassFlow& f, double scale) {
  return {{"mass_flow_scale", scale},
          {"steady_found", f.steady ? 1.0 : 0.0},
          {"t_steady_s", f.steady ? f.t_steady_s : NAN},
          {"mass_flow_window_from_s", f.window_from_s},
          {"mass_flow_g_per_s", 1e3 * scale * f.beta1_kg_s},
          {"beta0_g", 1e3 * scale * f.beta0_kg},
          {"mass_inflow_g_per_s", 1e3 * scale * f.inflow_kg_s},
          {"inlet_outlet_diff_pct", f.inlet_outlet_diff_pct}};
}

}  // namespace gransol::analysis
