#pragma once
// Interpolation of tabulated material properties in temperature.
// Piecewise-linear (default) or monotone cubic Hermite (PCHIP; Fritsch & Carlson, SIAM J. Numer.
// Anal. 17 (1980) 238, with the Fritsch-Butland harmonic-mean slopes used by MATLAB's pchip).
#include <string>
#include <vector>
#include <stdexcept>

namespace gransol::materials {

enum class Interp { Linear, Pchip };
enum class OutOfRange { Clamp, Refuse };

Interp parse_interp(const std::string& s);          // "linear" | "pchip"
OutOfRange parse_out_of_range(const std::string& s); // "clamp" | "refuse"

struct OutOfRangeError : std::runtime_error { using std::runtime_error::runtime_error; };

// One property tabulated against temperature (K). Nodes strictly increasing.
class TabulatedProperty {
public:
  TabulatedProperty() = default;
  TabulatedProperty(std::string name, std::vector<double> T_K, std::vector<double> values,
                    Interp method = Interp::Linear);
  static TabulatedProperty constant(std::string name, double value);

  // Value at T (K). Outside [Tmin, Tmax]: clamp to the end value (and report through the
  // warn flag) or throw OutOfRangeError, as `policy` says.
  double eval(double T_K, OutOfRange policy = OutOfRange::Clamp, bool* clamped = nullptr) const;
  double T_min() const { return T_.front(); }
  double T_max() const { return T_.back(); }
  bool is_constant() const { return T_.size() == 1; }
  const std::string& name() const { return name_; }
  const std::vector<double>& nodes() const { return T_; }
  const std::vector<double>& values() const { return y_; }
  Interp method() const { return method_; }
  void set_method(Interp m);

private:
  void build_slopes();
  std::string name_;
  std::vector<double> T_, y_, d_;  // d_: PCHIP node derivatives
  Interp method_ = Interp::Linear;
};

// A property resampled on a uniform grid so the contact loop looks it up without a search:
// index = (T - T0) / dT, then one linear blend. Spacing 0.5 K by default: for a linear table the
// resampling error is at most |slope jump| * dT / 4 at a node, e.g. 2e-5 for mu_s of Table 3.4.
struct UniformTable {
  double T0 = 0, inv_dT = 1;
  std::vector<double> v;
  static UniformTable sample(const TabulatedProperty& p, double T_lo, double T_hi, double dT = 0.5);
  inline double operator()(double T) const {
    double s = (T - T0) * inv_dT;
    if (s <= 0) return v.front();
    const double smax = double(v.size() - 1);
    if (s >= smax) return v.back();
    const int i = int(s);
    const double f = s - i;
    return v[i] + f * (v[i + 1] - v[i]);
  }
};

}  // namespace gransol::materials
