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
  // [level][seed][point]: the per-seed differences whose mean is sig (optional: without them the
  // signature is taken as exact). Their spread is the signature's estimation noise.
  std::vector<std::vector<std::vector<double>>> seed_sig;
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

// What an observation design can see, before any measurement: for a candidate A whose signature
// (at a given strength) were the whole truth, with noise of sd u at every point,
//  - the fit of A removes |s|^2 + 2 s.eps (s = sig_A / u), so removed ~ N(|s|^2, (2|s|)^2) and
//    z = removed / (2|s|) ~ N(|s|/2, 1): A is detected (removed >= min_removed and z >= z_effect)
//    with probability p_detect = Phi(|s|/2 - max(z_effect, min_removed / (2|s|)));
//  - another candidate B beats A when chi2(B) < chi2(A); with d = (sig_A - sig_B(s_B)) / u at B's
//    best strength, chi2(B) - chi2(A) = |d|^2 + 2 d.eps ~ N(|d|^2, (2|d|)^2), so
//    p_confused = Phi(-|d| / 2); distance = |d| (in units of u; < 2 means confused > 16% of the time);
//  - p_first = p_detect x prod over B of (1 - p_confused(B)) (independence assumed).
// A signature estimated from n seeds carries estimation noise (the chaotic flow's divergence
// between effect and baseline runs). Write the truth as base0 + a + T (T: the truth run's own
// randomness and the measurement noise, variance u^2 by construction of u), the baseline mean as
// base0 + B (B its noise over the n seeds) and an effect's mean run as base0 + a + E_A. The
// residual after A is T - E_A (the baseline noise cancels), before any effect a + T - B, so
//  - removed(A) has mean |a|^2 + |B|^2 - |E_A|^2 = |sig_A|^2 - V(sig_A) + V(base) - V(X_A) and sd
//    about 2 |sig_A|, hence z ~ N(mean / (2 |sig_A|), 1);
//  - chi2(B) - chi2(A) has mean |d|^2 - V(sig_A - sig_B) + V(X_B) - V(X_A), d = (sig_A - sig_B(s_B))
//    at B's best strength, sd 2 |d|;
// where V(x) = sum_i var_i / u_i^2 of the seed mean of x, estimated from the per-seed values
// (X_A,s = base_s + sig_A,s, the effect run of seed s). A signature that is mostly seed noise is
// thus predicted undetectable, as it is. Approximations: Gaussian noise, the fitted strength of A
// taken as its true strength, confusions independent of each other.
// seeds_to_separate: with n seeds instead of n0 the V terms scale by n0 / n while the real part
// |a - b|^2 = |d|^2 - V(sig_A - sig_B) stays; the smallest n <= 100 with p_confused <= 5%
// (-1: none, the real difference is too small for more seeds to resolve; 0: no seed signatures).
struct Confusion { std::string name; double distance = 0, p_confused = 0; int seeds_to_separate = 0; };
struct Power {
  std::string name;
  double strength = 0;       // the strength the signature was taken at
  double sig_norm = 0;       // |sig / u|
  double noise_norm = 0;     // sqrt V(sig): the signature's estimation noise, in u (0 without seed signatures)
  double z_expected = 0;     // |sig / u| / 2
  double p_detect = 0;
  double p_first = 0;
  std::vector<Confusion> confusions;  // every other candidate, most often confused first
};
double normal_cdf(double x);
// The candidate's per-seed signatures at strength s (empty without seed_sig).
std::vector<std::vector<double>> seed_signatures_at(const Candidate& c, double s);
// base_seeds: [seed][point] the baseline runs (empty: the run-variance terms are left out).
Power power_of(const Candidate& a, double strength, const std::vector<Candidate>& others,
               const std::vector<std::vector<double>>& base_seeds, const std::vector<double>& u, const Thresholds& t);
// Each candidate at its top strength (switches: on) against all the others.
std::vector<Power> design_power(const std::vector<Candidate>& cands, const std::vector<std::vector<double>>& base_seeds,
                                const std::vector<double>& u, const Thresholds& t);

}  // namespace gransol::analysis
