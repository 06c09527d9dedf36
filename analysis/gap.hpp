#pragma once
// The statistics of `gransol diagnose` (docs/diagnosis.md), as pure functions over vectors so a
// test can plant a signature and check it is found:
//  - standardised residuals r_i = (obs_i - base_i) / u_i, u_i^2 = sigma_i^2 + s_i^2 (1 + 1/n_seeds),
//    s_i the model's seed-to-seed spread (pooled with its observable's mean spread);
//  - chi2 = sum r_i^2 and its shares by observable, region and time window (where the gap lies);
//  - a candidate effect's prediction base + signature(strength), the signature interpolated
//    linearly in strength between runs at the effect's strength levels (0 -> no signature),
//    the strength fitted by least squares; chi2 after, the gap removed, and the cosine between
//    the signature and the residual pattern;
//  - pairs of effects, assumed additive (checked by a pair run when diagnosing real data).
#include <map>
#include <string>
#include <vector>

namespace gransol::analysis {

struct GapPoint {
  double obs = 0, sigma = 0;   // measured value and its uncertainty
  double base = 0, spread = 0; // baseline mean over seeds and its seed-to-seed sd
  std::string observable, region, window;
};

// Combined uncertainties, with the per-point spread pooled with its observable's RMS spread
// (s^2 = (s_i^2 + s_pool^2) / 2): few seeds give a noisy s_i.
std::vector<double> combined_uncertainty(const std::vector<GapPoint>& pts, int n_seeds);

struct Candidate {
  std::string name;
  std::vector<double> levels;            // strengths the effect was run at (one level for a switch)
  std::vector<std::vector<double>> sig;  // [level][point]: mean over seeds of (effect run - baseline run, same seed)
};
std::vector<double> signature_at(const Candidate& c, double s);

struct Fit {
  std::string name;
  double strength = 0, strength_b = 0;  // fitted strength(s); a pair has two
  std::string name_b;                   // second effect of a pair
  double chi2_before = 0, chi2_after = 0;
  double removed = 0;                   // chi2_before - chi2_after
  double cosine = 0;                    // signature . residual / (|signature| |residual|), both / u
  double sig_norm = 0;                  // |signature / u| at the fitted strength
  // Significance of the improvement: z = removed / (2 |signature / u|). With obs = truth + noise
  // of sd u, chi2(base) - chi2(base + sig) = sum sig_i (2 eps_i - sig_i) / u_i^2 + ..., whose sd
  // is 2 |sig/u|: an improvement that large is what noise alone gives a candidate of that size.
  double z = 0;
  std::vector<double> pred;             // base + signature
};
Fit fit_candidate(const Candidate& c, const std::vector<GapPoint>& pts, const std::vector<double>& u);
Fit fit_pair(const Candidate& a, const Candidate& b, const std::vector<GapPoint>& pts, const std::vector<double>& u);

// The baseline means of the points, as a model vector.
std::vector<double> base_of(const std::vector<GapPoint>& pts);
double chi2(const std::vector<double>& model, const std::vector<GapPoint>& pts, const std::vector<double>& u);

// Shares of chi2 by a label (observable, region, window, or all three joined).
struct Share { std::string label; double chi2 = 0, fraction = 0; int n = 0; double mean_r = 0; };
std::vector<Share> gap_shares(const std::vector<double>& model, const std::vector<GapPoint>& pts, const std::vector<double>& u,
                              int by);  // by: 0 observable, 1 region, 2 window, 3 observable|region|window

// Decision thresholds: a gap is significant when chi2 - N > z sqrt(2N) with z = 4 (the omnibus
// test), or when a candidate's improvement is significant on its own (it removes more than
// min_removed = 25 and its z = removed / (2 |sig/u|) is at least z_effect = 3: the targeted test,
// far more powerful than the omnibus one for a gap with a known shape).
struct Thresholds { double z = 4.0, min_removed = 25.0, z_effect = 3.0; };
bool effect_significant(const Fit& f, const Thresholds& t);
bool gap_significant(double chi2, size_t n, const Thresholds& t);

}  // namespace gransol::analysis
