#include "interpolation.hpp"
#include <algorithm>
#include <cmath>
#include <sstream>

namespace gransol::materials {

Interp parse_interp(const std::string& s) {
  if (s == "linear") return Interp::Linear;
  if (s == "pchip") return Interp::Pchip;
  throw std::invalid_argument("unknown interpolation '" + s + "' (expected 'linear' or 'pchip')");
}
OutOfRange parse_out_of_range(const std::string& s) {
  if (s == "clamp") return OutOfRange::Clamp;
  if (s == "refuse") return OutOfRange::Refuse;
  throw std::invalid_argument("unknown out_of_range policy '" + s + "' (expected 'clamp' or 'refuse')");
}

TabulatedProperty::TabulatedProperty(std::string name, std::vector<double> T_K, std::vector<double> values,
                                     Interp method)
    : name_(std::move(name)), T_(std::move(T_K)), y_(std::move(values)), method_(method) {
  if (T_.empty() || T_.size() != y_.size())
    throw std::invalid_argument("property '" + name_ + "': node and value counts differ or are zero");
  for (size_t i = 1; i < T_.size(); ++i)
    if (!(T_[i] > T_[i - 1]))
      throw std::invalid_argument("property '" + name_ + "': temperatures not strictly increasing");
  build_slopes();
}

TabulatedProperty TabulatedProperty::constant(std::string name, double value) {
  return TabulatedProperty(std::move(name), {293.15}, {value});
}

void TabulatedProperty::set_method(Interp m) { method_ = m; build_slopes(); }

// Fritsch-Carlson monotone slopes: interior d_i = 0 where the secants change sign or one is zero,
// else the weighted harmonic mean; end slopes by the one-sided three-point formula, limited so
// that the interpolant stays monotone (as in MATLAB pchip / SciPy PchipInterpolator).
void TabulatedProperty::build_slopes() {
  const size_t n = T_.size();
  d_.assign(n, 0.0);
  if (n < 2) return;
  std::vector<double> h(n - 1), del(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) { h[i] = T_[i + 1] - T_[i]; del[i] = (y_[i + 1] - y_[i]) / h[i]; }
  if (n == 2) { d_[0] = d_[1] = del[0]; return; }
  for (size_t i = 1; i + 1 < n; ++i) {
    if (del[i - 1] * del[i] <= 0) { d_[i] = 0; continue; }
    const double w1 = 2 * h[i] + h[i - 1], w2 = h[i] + 2 * h[i - 1];
    d_[i] = (w1 + w2) / (w1 / del[i - 1] + w2 / del[i]);
  }
  auto end_slope = [](double h0, double h1, double d0, double d1) {
    double d = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (d * d0 <= 0) d = 0;
    else if (d0 * d1 <= 0 && std::fabs(d) > std::fabs(3 * d0)) d = 3 * d0;
    return d;
  };
  d_[0] = end_slope(h[0], h[1], del[0], del[1]);
  d_[n - 1] = end_slope(h[n - 2], h[n - 3], del[n - 2], del[n - 3]);
}

double TabulatedProperty::eval(double T, OutOfRange policy, bool* clamped) const {
  if (clamped) *clamped = false;
  if (T_.size() == 1) return y_[0];
  if (!(T >= T_.front() && T <= T_.back())) {
    if (policy == OutOfRange::Refuse || std::isnan(T)) {
      std::ostringstream os;
      os << "property '" << name_ << "': temperature " << T << " K outside its table [" << T_.front()
         << ", " << T_.back() << "] K and the case asks to refuse";
      throw OutOfRangeError(os.str());
    }
    if (clamped) *clamped = true;
    return T < T_.front() ? y_.front() : y_.back();
  }
  size_t i = std::upper_bound(T_.begin(), T_.end(), T) - T_.begin();
  if (i == T_.size()) return y_.back();
  i = i == 0 ? 0 : i - 1;
  const double h = T_[i + 1] - T_[i], t = (T - T_[i]) / h;
  if (method_ == Interp::Linear) return y_[i] + t * (y_[i + 1] - y_[i]);
  const double t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  return h00 * y_[i] + h10 * h * d_[i] + h01 * y_[i + 1] + h11 * h * d_[i + 1];
}

UniformTable UniformTable::sample(const TabulatedProperty& p, double T_lo, double T_hi, double dT) {
  UniformTable u;
  if (T_hi <= T_lo) T_hi = T_lo + dT;
  const int n = int(std::ceil((T_hi - T_lo) / dT)) + 1;
  u.T0 = T_lo;
  u.inv_dT = 1.0 / dT;
  u.v.resize(n);
  for (int i = 0; i < n; ++i) u.v[i] = p.eval(T_lo + i * dT, OutOfRange::Clamp);
  return u;
}

}  // namespace gransol::materials
