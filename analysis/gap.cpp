#include "gap.hpp"
#include <algorithm>
#include <cmath>

namespace gransol::analysis {

std::vector<double> combined_uncertainty(const std::vector<GapPoint>& pts, int n_seeds) {
  std::map<std::string, std::pair<double, int>> pool;
  for (auto& p : pts) { auto& q = pool[p.observable]; q.first += p.spread * p.spread; q.second += 1; }
  std::vector<double> u(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto& q = pool[pts[i].observable];
    const double s2 = 0.5 * (pts[i].spread * pts[i].spread + q.first / q.second);
    u[i] = std::sqrt(pts[i].sigma * pts[i].sigma + s2 * (1.0 + 1.0 / std::max(1, n_seeds)));
  }
  return u;
}

std::vector<double> signature_at(const Candidate& c, double s) {
  const size_t n = c.sig.empty() ? 0 : c.sig[0].size();
  std::vector<double> out(n, 0.0);
  if (c.levels.empty()) return out;
  // Piecewise linear through (0, 0), (levels[0], sig[0]), ...; clamped beyond the last level.
  double s0 = 0;
  const std::vector<double>* y0 = nullptr;
  for (size_t k = 0; k < c.levels.size(); ++k) {
    const double s1 = c.levels[k];
    if (s <= s1 || k + 1 == c.levels.size()) {
      const double w = s1 > s0 ? std::clamp((s - s0) / (s1 - s0), 0.0, 1.0) : 1.0;
      for (size_t i = 0; i < n; ++i) out[i] = (y0 ? (*y0)[i] : 0.0) * (1 - w) + c.sig[k][i] * w;
      return out;
    }
    s0 = s1;
    y0 = &c.sig[k];
  }
  return out;
}

double chi2(const std::vector<double>& model, const std::vector<GapPoint>& pts, const std::vector<double>& u) {
  double c = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double r = (pts[i].obs - model[i]) / u[i];
    c += r * r;
  }
  return c;
}

std::vector<double> base_of(const std::vector<GapPoint>& pts) {
  std::vector<double> b(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) b[i] = pts[i].base;
  return b;
}

static double chi2_at(const std::vector<double>& sig, const std::vector<GapPoint>& pts, const std::vector<double>& u) {
  double c = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double r = (pts[i].obs - pts[i].base - sig[i]) / u[i];
    c += r * r;
  }
  return c;
}

// Minimises f on [lo, hi]: a 101-point scan, then golden-section search around the best point.
template <class F> static double minimise(F f, double lo, double hi) {
  if (!(hi > lo)) return lo;
  const int n = 100;
  double best = lo, fb = f(lo);
  for (int k = 1; k <= n; ++k) {
    const double s = lo + (hi - lo) * k / n, v = f(s);
    if (v < fb) { fb = v; best = s; }
  }
  double a = std::max(lo, best - (hi - lo) / n), b = std::min(hi, best + (hi - lo) / n);
  const double g = 0.6180339887498949;
  double c = b - g * (b - a), d = a + g * (b - a), fc = f(c), fd = f(d);
  for (int it = 0; it < 40; ++it) {
    if (fc < fd) { b = d; d = c; fd = fc; c = b - g * (b - a); fc = f(c); }
    else { a = c; c = d; fc = fd; d = a + g * (b - a); fd = f(d); }
  }
  const double s = 0.5 * (a + b);
  return f(s) <= fb ? s : best;
}

static double cosine(const std::vector<double>& sig, const std::vector<GapPoint>& pts, const std::vector<double>& u) {
  double sr = 0, ss = 0, rr = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double a = sig[i] / u[i], r = (pts[i].obs - pts[i].base) / u[i];
    sr += a * r; ss += a * a; rr += r * r;
  }
  return ss > 0 && rr > 0 ? sr / std::sqrt(ss * rr) : 0.0;
}

static double sig_norm(const std::vector<double>& sig, const std::vector<double>& u) {
  double a = 0;
  for (size_t i = 0; i < sig.size(); ++i) a += (sig[i] / u[i]) * (sig[i] / u[i]);
  return std::sqrt(a);
}

// Everything a fit reports once its signature is chosen.
static void finish_fit(Fit& f, const std::vector<double>& sig, const std::vector<GapPoint>& pts, const std::vector<double>& u) {
  f.chi2_after = chi2_at(sig, pts, u);
  f.removed = f.chi2_before - f.chi2_after;
  f.cosine = cosine(sig, pts, u);
  f.sig_norm = sig_norm(sig, u);
  f.z = f.sig_norm > 0 ? f.removed / (2 * f.sig_norm) : 0.0;
  f.pred.resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) f.pred[i] = pts[i].base + sig[i];
}

Fit fit_candidate(const Candidate& c, const std::vector<GapPoint>& pts, const std::vector<double>& u) {
  Fit f;
  f.name = c.name;
  f.chi2_before = chi2(base_of(pts), pts, u);
  const double hi = c.levels.empty() ? 0.0 : c.levels.back();
  if (c.levels.size() == 1) f.strength = hi;  // a switch: on
  else f.strength = minimise([&](double s) { return chi2_at(signature_at(c, s), pts, u); }, 0.0, hi);
  const auto sig = signature_at(c, f.strength);
  finish_fit(f, sig, pts, u);
  return f;
}

Fit fit_pair(const Candidate& a, const Candidate& b, const std::vector<GapPoint>& pts, const std::vector<double>& u) {
  Fit f;
  f.name = a.name;
  f.name_b = b.name;
  f.chi2_before = chi2(base_of(pts), pts, u);
  const double ha = a.levels.empty() ? 0 : a.levels.back(), hb = b.levels.empty() ? 0 : b.levels.back();
  double sa = ha, sb = hb;
  auto total = [&](double x, double y) {
    auto s1 = signature_at(a, x), s2 = signature_at(b, y);
    for (size_t i = 0; i < s1.size(); ++i) s1[i] += s2[i];
    return s1;
  };
  for (int round = 0; round < 4; ++round) {  // coordinate descent
    if (a.levels.size() > 1) sa = minimise([&](double x) { return chi2_at(total(x, sb), pts, u); }, 0.0, ha);
    if (b.levels.size() > 1) sb = minimise([&](double y) { return chi2_at(total(sa, y), pts, u); }, 0.0, hb);
  }
  f.strength = sa;
  f.strength_b = sb;
  const auto sig = total(sa, sb);
  finish_fit(f, sig, pts, u);
  return f;
}

std::vector<Share> gap_shares(const std::vector<double>& model, const std::vector<GapPoint>& pts, const std::vector<double>& u, int by) {
  std::map<std::string, Share> m;
  double tot = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const std::string l = by == 0 ? pts[i].observable : by == 1 ? pts[i].region : by == 2 ? pts[i].window
                                  : pts[i].observable + " | " + pts[i].region + " | " + pts[i].window;
    const double r = (pts[i].obs - model[i]) / u[i];
    Share& s = m[l];
    s.label = l;
    s.chi2 += r * r;
    s.mean_r += r;
    s.n += 1;
    tot += r * r;
  }
  std::vector<Share> out;
  for (auto& [k, s] : m) {
    s.fraction = tot > 0 ? s.chi2 / tot : 0;
    s.mean_r /= s.n;
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](auto& a, auto& b) { return a.chi2 > b.chi2; });
  return out;
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

std::vector<std::vector<double>> seed_signatures_at(const Candidate& c, double s) {
  std::vector<std::vector<double>> out;
  if (c.seed_sig.empty() || c.seed_sig.size() != c.levels.size()) return out;
  const size_t n_seeds = c.seed_sig[0].size();
  for (size_t k = 0; k < n_seeds; ++k) {
    Candidate one{c.name, c.levels, {}, {}};
    for (size_t l = 0; l < c.levels.size(); ++l) one.sig.push_back(c.seed_sig[l][k]);
    out.push_back(signature_at(one, s));
  }
  return out;
}

// V(x) = sum over points of var(seed mean of x) / u^2, from per-seed vectors (n >= 2; 0 otherwise).
static double var_mean_u2(const std::vector<std::vector<double>>& x, const std::vector<double>& u) {
  const size_t n = x.size();
  if (n < 2) return 0.0;
  double acc = 0;
  for (size_t i = 0; i < u.size(); ++i) {
    double m = 0;
    for (size_t k = 0; k < n; ++k) m += x[k][i];
    m /= double(n);
    double v = 0;
    for (size_t k = 0; k < n; ++k) v += (x[k][i] - m) * (x[k][i] - m);
    acc += v / double(n - 1) / double(n) / (u[i] * u[i]);
  }
  return acc;
}

static std::vector<std::vector<double>> combine(const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& y,
                                                double sign) {
  std::vector<std::vector<double>> out;
  if (x.size() != y.size()) return out;
  for (size_t k = 0; k < x.size(); ++k) {
    out.push_back(x[k]);
    for (size_t i = 0; i < out[k].size(); ++i) out[k][i] += sign * y[k][i];
  }
  return out;
}

Power power_of(const Candidate& a, double strength, const std::vector<Candidate>& others,
               const std::vector<std::vector<double>>& base_seeds, const std::vector<double>& u, const Thresholds& t) {
  Power p;
  p.name = a.name;
  p.strength = strength;
  const auto sig = signature_at(a, strength);
  const auto seeds_a = seed_signatures_at(a, strength);
  const bool runs = !seeds_a.empty() && seeds_a.size() == base_seeds.size();
  const double v_sig = var_mean_u2(seeds_a, u);
  const double v_base = runs ? var_mean_u2(base_seeds, u) : 0.0;
  const double v_xa = runs ? var_mean_u2(combine(base_seeds, seeds_a, 1.0), u) : 0.0;
  p.sig_norm = sig_norm(sig, u);
  p.noise_norm = std::sqrt(v_sig);
  if (p.sig_norm > 0) {
    const double removed_mean = p.sig_norm * p.sig_norm - v_sig + v_base - v_xa;
    p.z_expected = removed_mean / (2 * p.sig_norm);
    // detected: z >= z_effect and removed >= min_removed, i.e. z >= min_removed / (2 |sig|)
    p.p_detect = normal_cdf(p.z_expected - std::max(t.z_effect, t.min_removed / (2 * p.sig_norm)));
  }
  p.p_first = p.p_detect;
  for (const auto& b : others) {
    if (b.name == a.name) continue;
    auto dist = [&](double s) {
      const auto sb = signature_at(b, s);
      double acc = 0;
      for (size_t i = 0; i < sig.size(); ++i) { const double d = (sig[i] - sb[i]) / u[i]; acc += d * d; }
      return acc;
    };
    const double hb = b.levels.empty() ? 0.0 : b.levels.back();
    const double sb = b.levels.size() == 1 ? hb : minimise(dist, 0.0, hb);
    const auto seeds_b = seed_signatures_at(b, sb);
    Confusion c;
    c.name = b.name;
    c.distance = std::sqrt(dist(sb));
    const double d2 = c.distance * c.distance;
    const bool both = !seeds_a.empty() && seeds_b.size() == seeds_a.size();
    const double v_d = both ? var_mean_u2(combine(seeds_a, seeds_b, -1.0), u) : 0.0;
    const double v_runs = runs && seeds_b.size() == base_seeds.size() ? var_mean_u2(combine(base_seeds, seeds_b, 1.0), u) - v_xa : 0.0;
    c.p_confused = c.distance > 0 ? normal_cdf(-(d2 - v_d + v_runs) / (2 * c.distance)) : 0.5;
    if (both) {
      const double real2 = d2 - v_d, n0 = double(seeds_a.size());
      c.seeds_to_separate = -1;
      for (int n = 2; n <= 100 && real2 > 0; ++n) {
        const double f = n0 / n, dn = std::sqrt(real2 + f * v_d);
        if (normal_cdf(-(real2 + f * v_runs) / (2 * dn)) <= 0.05) { c.seeds_to_separate = n; break; }
      }
    }
    p.p_first *= 1 - c.p_confused;
    p.confusions.push_back(c);
  }
  std::sort(p.confusions.begin(), p.confusions.end(), [](auto& x, auto& y) { return x.p_confused > y.p_confused; });
  return p;
}

std::vector<Power> design_power(const std::vector<Candidate>& cands, const std::vector<std::vector<double>>& base_seeds,
                                const std::vector<double>& u, const Thresholds& t) {
  std::vector<Power> out;
  for (const auto& c : cands) out.push_back(power_of(c, c.levels.empty() ? 0.0 : c.levels.back(), cands, base_seeds, u, t));
  return out;
}

bool gap_significant(double c, size_t n, const Thresholds& t) { return c - double(n) > t.z * std::sqrt(2.0 * double(n)); }
bool effect_significant(const Fit& f, const Thresholds& t) { return f.removed >= t.min_removed && f.z >= t.z_effect; }

}  // namespace gransol::analysis
