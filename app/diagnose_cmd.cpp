// gransol diagnose: where a model and a measurement part, which unmodelled effect explains it,
// and how much of the gap closes once that effect is in (docs/diagnosis.md).
//   gransol diagnose SPEC.toml --out DIR [--observations FILE] [--jobs N] [--shard i/n]
//   gransol diagnose selfcheck SPEC.toml --out DIR [--jobs N] [--shard i/n]
// Every run is a `gransol run` child process (one thread each, --jobs at a time) in
// DIR/runs/<label>; a run whose summary.json says "completed" is reused, so shards merge by
// running again without --shard once every shard has finished.
#include "case.hpp"
#include "simulation.hpp"  // git_revision()
#include "checked_toml.hpp"
#include "materials/toml_text.hpp"
#include "effects.hpp"
#include "analysis/gap.hpp"
#include "analysis/observables.hpp"
#include "analysis/observations.hpp"
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <fcntl.h>
#include <spawn.h>
#include <cstring>
#include <functional>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace gransol::app {
namespace fs = std::filesystem;
using analysis::GapPoint;
using analysis::Observation;

namespace {

struct Spec {
  std::string file, dir;
  std::string case_path, case_text, observations;
  std::vector<std::string> case_sets;
  std::vector<long> seeds{1, 2, 3};
  std::vector<std::string> effect_names;  // empty: all built-in
  std::vector<std::string> overlays;
  analysis::ObservableSettings obs;
  double t_split = 0;
  std::vector<double> x_segments;
  double side_wall_y = 0, near_band = 0.002, heated_wall_z = 0.0005;
  EffectSettings eff;
  bool try_pairs = true;
  analysis::Thresholds thr;
  // selfcheck
  int trials_per_effect = 2;
  long sc_seed = 7, truth_seed0 = 1001;
  double strength_lo = 0.4;
  std::vector<double> design_t, design_x;
  std::vector<std::string> design_obs;
  std::vector<double> design_y, design_z;  // extra lateral bands / layers (NaN entries: whole width / depth)
  std::map<std::string, double> sigma;
  std::map<std::string, std::string> excluded;  // effect -> why it is left out of the selfcheck
};

std::string rel(const std::string& dir, const std::string& p) { return p.empty() || p[0] == '/' ? p : dir + "/" + p; }

Spec read_spec(const std::string& path) {
  Spec s;
  s.file = path;
  s.dir = fs::path(path).parent_path().string();
  if (s.dir.empty()) s.dir = ".";
  toml::value root;
  try { root = materials::parse_toml_file(path); } catch (const std::exception& e) {
    throw CaseError(path + ": diagnosis spec does not parse as TOML: " + e.what());
  }
  Section top(root, "", path);
  Section d = top.sub("diagnose");
  s.case_path = rel(s.dir, d.str_req("case"));
  s.observations = d.str("observations", "");
  if (!s.observations.empty()) s.observations = rel(s.dir, s.observations);
  auto strs = [&](Section& sec, const char* k) {
    std::vector<std::string> out;
    if (!sec.raw().contains(k)) return out;
    sec.mark(k);
    try { out = toml::find<std::vector<std::string>>(sec.raw(), k); } catch (const std::exception&) {
      throw CaseError(sec.where(k) + ": expected an array of strings");
    }
    return out;
  };
  s.case_sets = strs(d, "case_sets");
  s.seeds.clear();
  for (double x : d.nums("seeds")) {
    if (x < 0 || x != std::floor(x)) throw CaseError(d.where("seeds") + ": seeds are integers >= 0");
    s.seeds.push_back(long(x));
  }
  if (s.seeds.size() < 2) throw CaseError(d.where("seeds") + ": at least 2 seeds (the model's spread needs replicates)");
  s.effect_names = strs(d, "effects");
  for (auto& o : strs(d, "overlays")) s.overlays.push_back(rel(s.dir, o));
  s.obs.window_s = d.num("window_s", 0.0, 0, 1e6);
  s.obs.section_m = d.num("section_m", 5e-3, 0, 10, true);
  s.obs.outlet_window_s = d.num("outlet_window_s", 0.02, 0, 1e6, true);
  s.t_split = d.num_req("t_split_s", 0, 1e6);
  s.x_segments = d.nums("x_segments_m");
  if (s.x_segments.size() < 2) throw CaseError(d.where("x_segments_m") + ": at least two boundaries");
  for (size_t k = 1; k < s.x_segments.size(); ++k)
    if (!(s.x_segments[k] > s.x_segments[k - 1])) throw CaseError(d.where("x_segments_m") + ": boundaries must increase");
  s.side_wall_y = d.num("side_wall_y_m", 0.0);
  s.near_band = d.num("near_band_m", 0.002, 0, 10, true);
  s.heated_wall_z = d.num("heated_wall_z_m", 0.0005, 0, 10, true);
  s.eff.side_wall_pair = d.str("side_wall_pair", s.eff.side_wall_pair);
  s.eff.distribution = d.str("polydisperse_distribution", s.eff.distribution);
  s.try_pairs = d.flag("try_pairs", true);
  s.thr.z = d.num("gap_z", 4.0, 0, 100, true);
  s.thr.min_removed = d.num("min_removed_chi2", 25.0, 0, 1e9, true);
  s.thr.z_effect = d.num("effect_z", 3.0, 0, 100, true);
  d.finish();
  if (top.has("selfcheck")) {
    Section c = top.sub("selfcheck");
    s.trials_per_effect = int(c.integer("trials_per_effect", 2, 1, 100));
    s.sc_seed = c.integer("seed", 7, 0, 1L << 40);
    s.truth_seed0 = c.integer("truth_seed0", 1001, 0, 1L << 40);
    s.strength_lo = c.num("strength_lo", 0.4, 0, 1);
    s.design_t = c.nums("times_s");
    s.design_x = c.nums("x_m");
    s.design_obs = strs(c, "observables");
    if (c.has("exclude")) {
      Section x = c.sub("exclude");
      for (auto& k : x.keys()) s.excluded[k] = x.str_req(k);
      x.finish();
    }
    if (c.has("y_m")) s.design_y = c.nums("y_m");
    if (c.has("z_m")) s.design_z = c.nums("z_m");
    if (c.has("sigma")) {
      Section g = c.sub("sigma");
      for (auto& k : g.keys()) {
        if (!analysis::find_observable(k)) throw CaseError(g.where(k) + ": unknown observable");
        s.sigma[k] = g.num_req(k, 0, 1e12, true);
      }
      g.finish();
    }
    for (auto& o : s.design_obs) {
      if (!analysis::find_observable(o)) throw CaseError(c.where("observables") + ": unknown observable '" + o + "'");
      if (!s.sigma.count(o)) throw CaseError(c.where("sigma") + ": no sigma for observable '" + o + "'");
    }
    c.finish();
  }
  top.finish();
  std::ifstream f(s.case_path);
  if (!f) throw CaseError(path + ": cannot open the case '" + s.case_path + "'");
  std::stringstream ss;
  ss << f.rdbuf();
  s.case_text = s.case_sets.empty() ? ss.str() : apply_overlay(ss.str(), s.case_path, s.case_sets, {});
  return s;
}

std::string fmt_s(double v) {
  std::ostringstream o;
  o << std::setprecision(6) << v;
  return o.str();
}

// One run of the plan: the case text, where it goes.
struct RunItem { std::string label, text; };

struct Plan {
  std::vector<RunItem> runs;
  std::map<std::string, size_t> index;
  void add(const std::string& label, const std::string& text) {
    if (index.count(label)) return;
    index[label] = runs.size();
    runs.push_back({label, text});
  }
};

std::string with_seed(const std::string& text, const std::string& name, const Overlay& ov, long seed) {
  auto sets = ov.sets;
  sets.push_back("run.seed=" + std::to_string(seed));
  return apply_overlay(text, name, sets, ov.unsets);
}

std::string run_label(const std::string& effect, double s, long seed, bool has_strength) {
  std::string l = effect;
  if (has_strength) l += "_s" + fmt_s(s);
  return l + "_seed" + std::to_string(seed);
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  if (!f) return "";
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A run can be reused when it completed and ran exactly this case text (a changed case reruns).
bool run_done(const std::string& dir, const std::string* text = nullptr) {
  if (slurp(dir + "/summary.json").find("\"status\": \"completed\"") == std::string::npos) return false;
  return !text || slurp(dir + "/case.toml") == *text;
}

// The gransol revision that made a run (summary.json's metadata; "" when it is not there).
std::string run_revision(const std::string& dir) {
  const std::string s = slurp(dir + "/summary.json");
  const std::string key = "\"git_revision\": \"";
  const size_t i = s.find(key);
  if (i == std::string::npos) return "";
  const size_t j = s.find('"', i + key.size());
  return j == std::string::npos ? "" : s.substr(i + key.size(), j - i - key.size());
}

// An earlier attempt at exactly this case that ended unstable (deterministic: not rerun).
bool run_failed_before(const std::string& dir, const std::string& text) {
  return slurp(dir + "/run.json").find("\"status\": \"unstable\"") != std::string::npos && slurp(dir + "/case.toml") == text;
}

// Runs every pending item (this shard's share), jobs at a time. Returns the labels that failed
// (now or in an earlier attempt at the same case).
std::set<std::string> execute(const Plan& plan, const std::string& out, int jobs, int shard_i, int shard_n) {
  std::set<std::string> failed_labels;
  fs::create_directories(out + "/cases");
  fs::create_directories(out + "/runs");
  std::vector<size_t> todo;
  std::map<std::string, std::vector<std::string>> reused_other_rev;  // revision -> labels
  for (size_t k = 0; k < plan.runs.size(); ++k) {
    if (int(k % size_t(shard_n)) != shard_i) continue;
    const std::string d = out + "/runs/" + plan.runs[k].label;
    if (run_failed_before(d, plan.runs[k].text)) { failed_labels.insert(plan.runs[k].label); continue; }
    if (!run_done(d, &plan.runs[k].text)) todo.push_back(k);
    else if (const std::string rev = run_revision(d); rev != git_revision()) reused_other_rev[rev].push_back(plan.runs[k].label);
  }
  // Reuse is by case text alone, so that an analysis-only change can re-read a campaign's runs; say
  // when a reused run was made by another build, since its results may differ from this one's.
  for (const auto& [rev, labels] : reused_other_rev)
    std::cerr << "diagnose: note: " << labels.size() << " reused run(s) were made by gransol " << (rev.empty() ? "(unknown)" : rev)
              << ", not by this binary (" << git_revision() << "), for example " << out << "/runs/" << labels.front()
              << "; delete them to run them again with this binary\n";
  std::cerr << "diagnose: " << plan.runs.size() << " runs in the plan, " << todo.size() << " to run here (shard " << shard_i << "/"
            << shard_n << ", " << jobs << " at a time)\n";
  char self[4096];
  const ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
  if (len <= 0) throw std::runtime_error("cannot find the gransol executable (/proc/self/exe)");
  self[len] = 0;
  std::map<pid_t, size_t> running;
  size_t next = 0;
  int failed = 0, done = 0;
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && int(running.size()) < jobs) {
      const RunItem& r = plan.runs[todo[next]];
      const std::string cf = out + "/cases/" + r.label + ".toml", od = out + "/runs/" + r.label;
      {
        std::ofstream f(cf + ".tmp");
        f << r.text;
      }
      fs::rename(cf + ".tmp", cf);
      std::vector<std::string> args = {self, "run", cf, "--out", od, "--threads", "1", "--quiet", "--overwrite"};
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      const std::string log = out + "/runs/" + r.label + ".log";
      posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&fa, 1, 2);
      pid_t pid;
      const int rc = posix_spawn(&pid, self, &fa, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&fa);
      if (rc != 0) throw std::runtime_error("cannot start a run: " + std::string(strerror(rc)));
      running[pid] = todo[next];
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const RunItem& r = plan.runs[it->second];
    ++done;
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      ++failed;
      failed_labels.insert(r.label);
      std::cerr << "diagnose: run " << r.label << " failed (see " << out << "/runs/" << r.label << ".log)\n";
    } else {
      std::cerr << "diagnose: [" << done << "/" << todo.size() << "] " << r.label << "\n";
    }
    running.erase(it);
  }
  (void)failed;
  return failed_labels;
}

// The last line of a run's log (its error), for the report.
std::string last_line(const std::string& path) {
  std::istringstream in(slurp(path));
  std::string l, last;
  while (std::getline(in, l))
    if (!l.empty() && l[0] != ' ') last = l;
  return last;
}

// Model values at the points, per run label (cached: a run is read once).
struct ValueCache {
  std::string out;
  const std::vector<Observation>* pts = nullptr;
  const analysis::ObservableSettings* st = nullptr;
  std::map<std::string, std::vector<double>> v;
  const std::vector<double>& at(const std::string& label) {
    auto it = v.find(label);
    if (it != v.end()) return it->second;
    const std::string dir = out + "/runs/" + label;
    if (!run_done(dir)) throw std::runtime_error("run " + label + " is missing or did not complete (run all shards first)");
    const auto run = analysis::load_run(dir);
    std::vector<double> vals(pts->size());
    for (size_t i = 0; i < pts->size(); ++i) vals[i] = analysis::model_value(run, (*pts)[i], *st);
    return v[label] = vals;
  }
};

std::string region_of(const Observation& o, const Spec& s) {
  std::string r;
  if (!std::isnan(o.x)) {
    size_t k = 0;
    while (k + 2 < s.x_segments.size() && o.x >= s.x_segments[k + 1]) ++k;
    r = "x " + fmt_s(s.x_segments[k] * 1e3) + "-" + fmt_s(s.x_segments[k + 1] * 1e3) + " mm";
  } else {
    r = "outlet";
  }
  if (!std::isnan(o.y)) r += std::fabs(o.y - s.side_wall_y) < s.near_band ? ", near side wall" : ", symmetry side";
  if (o.observable.rfind("surface_", 0) == 0) r += ", free surface";
  else if (!std::isnan(o.z)) r += o.z < s.heated_wall_z ? ", near plane" : ", upper layer";
  return r;
}

struct EffectRuns {
  Effect e;
  std::string not_applicable;
  std::vector<Overlay> ov;  // per level
};

std::vector<EffectRuns> library(const Spec& s) {
  std::vector<Effect> all = builtin_effects();
  for (auto& f : s.overlays) all.push_back(read_effect_file(f));
  std::vector<Effect> use;
  if (s.effect_names.empty()) use = all;
  else
    for (auto& n : s.effect_names) {
      auto it = std::find_if(all.begin(), all.end(), [&](const Effect& e) { return e.name == n; });
      if (it == all.end()) {
        std::vector<std::string> names;
        for (auto& e : all) names.push_back(e.name);
        throw CaseError(s.file + ": unknown effect '" + n + "' (did you mean '" + nearest(n, names) + "'?)");
      }
      use.push_back(*it);
    }
  std::vector<EffectRuns> out;
  for (auto& e : use) {
    EffectRuns r;
    r.e = e;
    for (double lv : e.levels) {
      r.ov.push_back(make_overlay(e, s.case_text, s.case_path, lv, s.eff));
      if (!r.ov.back().not_applicable.empty()) r.not_applicable = r.ov.back().not_applicable;
    }
    out.push_back(r);
  }
  return out;
}

void plan_candidates(Plan& plan, const Spec& s, const std::vector<EffectRuns>& lib) {
  for (long seed : s.seeds) plan.add("baseline_seed" + std::to_string(seed), with_seed(s.case_text, s.case_path, Overlay{}, seed));
  for (auto& r : lib) {
    if (!r.not_applicable.empty()) continue;
    for (size_t k = 0; k < r.e.levels.size(); ++k)
      for (long seed : s.seeds)
        plan.add(run_label(r.e.name, r.e.levels[k], seed, r.e.has_strength()), with_seed(s.case_text, s.case_path, r.ov[k], seed));
  }
}

// Mean over seeds of label-at-seed values.
std::vector<double> seed_mean(ValueCache& vc, const std::vector<long>& seeds, const std::function<std::string(long)>& lab,
                              std::vector<double>* sd = nullptr) {
  const size_t n = vc.pts->size();
  std::vector<double> m(n, 0.0), m2(n, 0.0);
  for (long sd_ : seeds) {
    const auto& v = vc.at(lab(sd_));
    for (size_t i = 0; i < n; ++i) { m[i] += v[i]; m2[i] += v[i] * v[i]; }
  }
  const double k = double(seeds.size());
  for (size_t i = 0; i < n; ++i) m[i] /= k;
  if (sd) {
    sd->assign(n, 0.0);
    for (size_t i = 0; i < n; ++i) (*sd)[i] = std::sqrt(std::max(0.0, (m2[i] - k * m[i] * m[i]) / std::max(1.0, k - 1)));
  }
  return m;
}

struct Diagnosis {
  std::vector<GapPoint> pts;
  std::vector<size_t> used;  // indices into the observations
  std::vector<double> u;
  double chi2_before = 0;
  bool significant = false;
  std::vector<analysis::Fit> ranked;  // by removed chi2
  std::vector<std::string> ranked_strength_names;
  analysis::Fit pair;
  bool has_pair = false;
  std::string verdict, top_effect;
  std::vector<std::pair<std::string, std::string>> not_applicable;
  std::vector<analysis::Share> by_obs, by_region, by_window, by_cell;
  std::string location;
  std::vector<analysis::Candidate> cands;  // the applicable candidates' signatures at these points
  std::vector<std::vector<double>> base_seeds;  // [seed][point] the baseline runs at these points
  std::vector<analysis::Power> power;      // what this design can see of each (analysis/gap.hpp)
  std::vector<analysis::Confusion> alike;  // candidates this design cannot tell from the top effect
};

// A candidate ranked above the true one at least this often (Phi(-1) = 0.159: two exact
// signatures 2 u apart; analysis/gap.hpp) is one the design cannot tell from it.
const double kIndistinguishable = analysis::normal_cdf(-1.0);

Diagnosis diagnose(const Spec& s, const std::vector<Observation>& obs, ValueCache& vc, const std::vector<EffectRuns>& lib) {
  Diagnosis D;
  std::vector<double> spread;
  auto base = seed_mean(vc, s.seeds, [](long sd) { return "baseline_seed" + std::to_string(sd); }, &spread);
  for (size_t i = 0; i < obs.size(); ++i) {
    if (std::isnan(base[i])) continue;  // the model has no particle there: reported, not used
    GapPoint p;
    p.obs = obs[i].value;
    p.sigma = obs[i].sigma;
    p.base = base[i];
    p.spread = spread[i];
    p.observable = obs[i].observable;
    p.region = region_of(obs[i], s);
    p.window = obs[i].t < s.t_split ? "transient (t < " + fmt_s(s.t_split) + " s)" : "steady (t >= " + fmt_s(s.t_split) + " s)";
    D.pts.push_back(p);
    D.used.push_back(i);
  }
  if (D.pts.empty()) throw std::runtime_error("no observation falls where the model has particles");
  D.u = analysis::combined_uncertainty(D.pts, int(s.seeds.size()));
  const std::vector<double> bvec = analysis::base_of(D.pts);
  D.chi2_before = analysis::chi2(bvec, D.pts, D.u);
  D.significant = analysis::gap_significant(D.chi2_before, D.pts.size(), s.thr);
  D.by_obs = analysis::gap_shares(bvec, D.pts, D.u, 0);
  D.by_region = analysis::gap_shares(bvec, D.pts, D.u, 1);
  D.by_window = analysis::gap_shares(bvec, D.pts, D.u, 2);
  D.by_cell = analysis::gap_shares(bvec, D.pts, D.u, 3);
  if (!D.by_cell.empty()) {
    const auto& c = D.by_cell[0];
    std::ostringstream o;
    o << std::fixed << std::setprecision(0) << 100 * c.fraction << "% of the gap (chi2 " << std::setprecision(1) << c.chi2
      << " of " << D.chi2_before << " over " << D.pts.size() << " points) is " << c.label << " (model "
      << (c.mean_r > 0 ? "below" : "above") << " the data by " << std::setprecision(2) << std::fabs(c.mean_r) << " u on average)";
    D.location = o.str();
  }
  // Candidates: signatures from common-random-number differences.
  std::vector<analysis::Candidate> cands;
  for (auto& r : lib) {
    if (!r.not_applicable.empty()) { D.not_applicable.push_back({r.e.name, r.not_applicable}); continue; }
    analysis::Candidate c;
    c.name = r.e.name;
    c.levels = r.e.levels;
    for (double lv : r.e.levels) {
      auto m = seed_mean(vc, s.seeds, [&](long sd) { return run_label(r.e.name, lv, sd, r.e.has_strength()); });
      std::vector<double> sig;
      for (size_t q = 0; q < D.used.size(); ++q) {
        const size_t i = D.used[q];
        const double d = m[i] - base[i];
        sig.push_back(std::isnan(d) ? 0.0 : d);  // no particle there in the effect run: no signature
      }
      c.sig.push_back(sig);
      // Per-seed differences (common random numbers: effect and baseline of the same seed), whose
      // spread is the signature's estimation noise (analysis/gap.hpp, design power).
      std::vector<std::vector<double>> per_seed;
      for (long sd : s.seeds) {
        const auto& ve = vc.at(run_label(r.e.name, lv, sd, r.e.has_strength()));
        const auto& vb = vc.at("baseline_seed" + std::to_string(sd));
        std::vector<double> dv;
        for (size_t q = 0; q < D.used.size(); ++q) {
          const size_t i = D.used[q];
          const double d = ve[i] - vb[i];
          dv.push_back(std::isnan(d) ? 0.0 : d);
        }
        per_seed.push_back(dv);
      }
      c.seed_sig.push_back(per_seed);
    }
    cands.push_back(c);
    D.ranked.push_back(analysis::fit_candidate(c, D.pts, D.u));
  }
  std::vector<size_t> order(D.ranked.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (D.ranked[a].removed != D.ranked[b].removed) return D.ranked[a].removed > D.ranked[b].removed;
    return D.ranked[a].cosine > D.ranked[b].cosine;
  });
  std::vector<analysis::Fit> sorted;
  std::vector<analysis::Candidate> sorted_c;
  for (size_t k : order) { sorted.push_back(D.ranked[k]); sorted_c.push_back(cands[k]); }
  D.ranked = sorted;
  D.cands = sorted_c;
  for (long sd : s.seeds) {
    const auto& vb = vc.at("baseline_seed" + std::to_string(sd));
    std::vector<double> v;
    for (size_t i : D.used) v.push_back(vb[i]);
    D.base_seeds.push_back(v);
  }
  D.power = analysis::design_power(sorted_c, D.base_seeds, D.u, s.thr);
  const size_t N = D.pts.size();
  // A targeted test: the best candidate's improvement on its own (see analysis/gap.hpp).
  const bool targeted = !D.ranked.empty() && analysis::effect_significant(D.ranked[0], s.thr);
  D.significant = D.significant || targeted;
  if (!D.significant) {
    D.verdict = "no significant gap";
  } else if (!targeted) {
    D.verdict = "significant gap, not explained by any candidate effect";
  } else {
    D.top_effect = D.ranked[0].name;
    const bool rest = analysis::gap_significant(D.ranked[0].chi2_after, N, s.thr);
    D.verdict = rest ? "partly explained by " + D.top_effect : "explained by " + D.top_effect;
    // Which other candidates would fit as well, judged from the signatures alone (not the data).
    const auto pw = analysis::power_of(sorted_c[0], D.ranked[0].strength, sorted_c, D.base_seeds, D.u, s.thr);
    for (auto& c : pw.confusions)
      if (c.p_confused >= kIndistinguishable) D.alike.push_back(c);
    if (!D.alike.empty()) {
      std::ostringstream o;
      o << " (this design cannot tell it from";
      for (size_t k = 0; k < D.alike.size(); ++k)
        o << (k ? "," : "") << " " << D.alike[k].name << " (signature distance " << std::fixed << std::setprecision(1)
          << D.alike[k].distance << " u, confused " << std::setprecision(0) << 100 * D.alike[k].p_confused << "% of the time; "
          << (D.alike[k].seeds_to_separate > 0 ? "separable below 5% with " + std::to_string(D.alike[k].seeds_to_separate) + " seeds per run set"
                                                : std::string("more seeds would not separate them")) << ")";
      D.verdict += o.str() + ")";
    }
    if (rest && s.try_pairs && sorted_c.size() >= 2) {
      const size_t m = std::min<size_t>(4, sorted_c.size());
      for (size_t a = 0; a < m; ++a)
        for (size_t b = a + 1; b < m; ++b) {
          auto f = analysis::fit_pair(sorted_c[a], sorted_c[b], D.pts, D.u);
          if (!D.has_pair || f.chi2_after < D.pair.chi2_after) { D.pair = f; D.has_pair = true; }
        }
      if (D.has_pair && D.ranked[0].chi2_after - D.pair.chi2_after >= s.thr.min_removed)
        D.verdict = std::string(analysis::gap_significant(D.pair.chi2_after, N, s.thr) ? "partly explained" : "explained") +
                    " by the pair " + D.pair.name + " + " + D.pair.name_b;
      else
        D.has_pair = false;
    }
  }
  return D;
}

std::string verdict_of(const analysis::Fit& f, size_t n, const Spec& s) {
  if (!analysis::effect_significant(f, s.thr)) return "does not explain the gap";
  return analysis::gap_significant(f.chi2_after, n, s.thr) ? "explains part of the gap" : "explains the gap";
}

std::string jstr(const std::string& x) {
  std::string o = "\"";
  for (char c : x) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') { o += "\\n"; continue; }
    o += c;
  }
  return o + "\"";
}
std::string jnum(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream o;
  o << std::setprecision(8) << v;
  return o.str();
}

std::string diagnosis_json(const Diagnosis& D, const Spec& s, const std::vector<EffectRuns>& lib) {
  const size_t N = D.pts.size();
  const double gb = std::sqrt(D.chi2_before / double(N));
  std::ostringstream o;
  o << "{\n  \"n_points\": " << N << ",\n  \"chi2_before\": " << jnum(D.chi2_before) << ",\n  \"gap_significant\": "
    << (D.significant ? "true" : "false") << ",\n  \"verdict\": " << jstr(D.verdict) << ",\n";
  auto shares = [&](const char* k, const std::vector<analysis::Share>& v) {
    o << "    " << jstr(k) << ": [";
    for (size_t i = 0; i < v.size(); ++i)
      o << (i ? ", " : "") << "{\"label\": " << jstr(v[i].label) << ", \"fraction\": " << jnum(v[i].fraction)
        << ", \"chi2\": " << jnum(v[i].chi2) << ", \"n\": " << v[i].n << ", \"mean_residual\": " << jnum(v[i].mean_r) << "}";
    o << "]";
  };
  o << "  \"location\": {\n    \"statement\": " << jstr(D.location) << ",\n";
  shares("by_observable", D.by_obs); o << ",\n";
  shares("by_region", D.by_region); o << ",\n";
  shares("by_window", D.by_window); o << ",\n";
  shares("by_cell", D.by_cell); o << "\n  },\n";
  o << "  \"ranked_effects\": [\n";
  for (size_t k = 0; k < D.ranked.size(); ++k) {
    const auto& f = D.ranked[k];
    std::string sn;
    for (auto& r : lib) if (r.e.name == f.name) sn = r.e.has_strength() ? r.e.strength_name : "";
    o << "    {\"name\": " << jstr(f.name) << ", \"strength\": " << (sn.empty() ? "null" : jnum(f.strength))
      << ", \"strength_name\": " << jstr(sn) << ", \"gap_before\": " << jnum(gb)
      << ", \"gap_after\": " << jnum(std::sqrt(f.chi2_after / double(N))) << ", \"chi2_after\": " << jnum(f.chi2_after)
      << ", \"removed_chi2\": " << jnum(f.removed) << ", \"shrink_fraction\": " << jnum(f.removed / D.chi2_before)
      << ", \"signature_cosine\": " << jnum(f.cosine) << ", \"z\": " << jnum(f.z) << ", \"verdict\": " << jstr(verdict_of(f, N, s)) << "}"
      << (k + 1 < D.ranked.size() ? "," : "") << "\n";
  }
  o << "  ],\n";
  if (D.has_pair)
    o << "  \"best_pair\": {\"names\": [" << jstr(D.pair.name) << ", " << jstr(D.pair.name_b) << "], \"strengths\": ["
      << jnum(D.pair.strength) << ", " << jnum(D.pair.strength_b) << "], \"gap_after\": " << jnum(std::sqrt(D.pair.chi2_after / double(N)))
      << ", \"shrink_fraction\": " << jnum(D.pair.removed / D.chi2_before) << ", \"assumes\": \"additive signatures\"},\n";
  o << "  \"not_applicable\": [";
  for (size_t k = 0; k < D.not_applicable.size(); ++k)
    o << (k ? ", " : "") << "{\"name\": " << jstr(D.not_applicable[k].first) << ", \"reason\": " << jstr(D.not_applicable[k].second) << "}";
  o << "],\n  \"indistinguishable_from_top\": [";
  for (size_t k = 0; k < D.alike.size(); ++k)
    o << (k ? ", " : "") << "{\"name\": " << jstr(D.alike[k].name) << ", \"distance_u\": " << jnum(D.alike[k].distance)
      << ", \"p_confused\": " << jnum(D.alike[k].p_confused) << ", \"seeds_to_separate\": " << D.alike[k].seeds_to_separate << "}";
  o << "],\n  \"design_power\": [\n";
  for (size_t k = 0; k < D.power.size(); ++k) {
    const auto& p = D.power[k];
    o << "    {\"name\": " << jstr(p.name) << ", \"strength\": " << jnum(p.strength) << ", \"signature_norm_u\": " << jnum(p.sig_norm)
      << ", \"noise_norm_u\": " << jnum(p.noise_norm)
      << ", \"z_expected\": " << jnum(p.z_expected) << ", \"p_detect\": " << jnum(p.p_detect) << ", \"p_first\": " << jnum(p.p_first);
    if (!p.confusions.empty())
      o << ", \"closest\": " << jstr(p.confusions[0].name) << ", \"closest_distance_u\": " << jnum(p.confusions[0].distance)
        << ", \"p_confused_with_closest\": " << jnum(p.confusions[0].p_confused)
        << ", \"seeds_to_separate_from_closest\": " << p.confusions[0].seeds_to_separate;
    o << "}" << (k + 1 < D.power.size() ? "," : "") << "\n";
  }
  o << "  ],\n  \"seeds\": [";
  for (size_t k = 0; k < s.seeds.size(); ++k) o << (k ? ", " : "") << s.seeds[k];
  o << "],\n  \"thresholds\": {\"gap_z\": " << jnum(s.thr.z) << ", \"min_removed_chi2\": " << jnum(s.thr.min_removed)
    << ", \"effect_z\": " << jnum(s.thr.z_effect) << "}\n}\n";
  return o.str();
}

// Before/after residual map: mean standardised residual per (observable, region) and window.
std::string residual_table(const Diagnosis& D, const std::vector<double>& model, const char* title) {
  std::map<std::string, std::map<std::string, std::pair<double, int>>> m;
  std::set<std::string> wins;
  for (size_t i = 0; i < D.pts.size(); ++i) {
    const auto& p = D.pts[i];
    auto& c = m[p.observable + " | " + p.region][p.window];
    c.first += (p.obs - model[i]) / D.u[i];
    c.second += 1;
    wins.insert(p.window);
  }
  std::ostringstream o;
  o << "**" << title << "** (mean standardised residual (data - model)/u; |r| > 2 in bold)\n\n| observable, region |";
  for (auto& w : wins) o << " " << w << " |";
  o << "\n|---|";
  for (size_t k = 0; k < wins.size(); ++k) o << "---|";
  o << "\n";
  for (auto& [row, cols] : m) {
    o << "| " << row << " |";
    for (auto& w : wins) {
      auto it = cols.find(w);
      if (it == cols.end()) { o << " |"; continue; }
      const double r = it->second.first / it->second.second;
      std::ostringstream v;
      v << std::fixed << std::setprecision(2) << r;
      o << " " << (std::fabs(r) > 2 ? "**" + v.str() + "**" : v.str()) << " |";
    }
    o << "\n";
  }
  return o.str() + "\n";
}

std::string diagnosis_md(const Diagnosis& D, const Spec& s) {
  const size_t N = D.pts.size();
  std::ostringstream o;
  o << "# Diagnosis\n\nCase: `" << s.case_path << "`; " << N << " observations used; seeds";
  for (long sd : s.seeds) o << " " << sd;
  o << ".\n\n**Verdict: " << D.verdict << ".**\n\n## Where\n\n" << D.location << ".\n\nchi2 = " << std::fixed << std::setprecision(1)
    << D.chi2_before << " over N = " << N << " (significant when chi2 - N > " << s.thr.z << " sqrt(2N) = "
    << s.thr.z * std::sqrt(2.0 * N) << ").\n\n| by observable | share | by window | share |\n|---|---|---|---|\n";
  for (size_t k = 0; k < std::max(D.by_obs.size(), D.by_window.size()); ++k) {
    o << "| ";
    if (k < D.by_obs.size()) o << D.by_obs[k].label << " | " << std::setprecision(0) << 100 * D.by_obs[k].fraction << "%";
    else o << " | ";
    o << " | ";
    if (k < D.by_window.size()) o << D.by_window[k].label << " | " << 100 * D.by_window[k].fraction << "%";
    else o << " | ";
    o << " |\n";
  }
  o << "\n## Which effect\n\n| rank | effect | strength | gap before (rms r) | gap after | shrink | signature cosine | z | verdict |\n"
       "|---|---|---|---|---|---|---|---|---|\n";
  for (size_t k = 0; k < D.ranked.size(); ++k) {
    const auto& f = D.ranked[k];
    o << "| " << k + 1 << " | " << f.name << " | " << std::setprecision(3) << f.strength << " | " << std::sqrt(D.chi2_before / N)
      << " | " << std::sqrt(f.chi2_after / N) << " | " << std::setprecision(1) << 100 * f.removed / D.chi2_before << "% | "
      << std::setprecision(2) << f.cosine << " | " << std::setprecision(1) << f.z << " | " << verdict_of(f, N, s) << " |\n";
  }
  for (auto& [n, r] : D.not_applicable) o << "\nNot applicable: " << n << " (" << r << ").";
  if (D.has_pair)
    o << "\n\nBest pair (additive signatures assumed): " << D.pair.name << " (" << D.pair.strength << ") + " << D.pair.name_b << " ("
      << D.pair.strength_b << "): gap after " << std::sqrt(D.pair.chi2_after / N) << ".";
  o << "\n\n## What this design can see\n\nEach candidate's signature as if it were the whole truth (analysis/gap.hpp): "
       "|sig/u| and the part of it that is seed noise (sqrt V(sig)), the expected z of its fit ((|sig|^2 - V(sig) + V(base) - V(X)) / (2|sig|)), the chance it is detected (removed >= "
    << std::setprecision(0) << s.thr.min_removed << ", z >= " << s.thr.z_effect
    << "), the rival most often ranked above it and how often, and the chance it is ranked first.\n\n"
       "| effect | strength | abs(sig/u) | of it seed noise | z expected | p detect | most confused with | distance (u) | p confused | p first |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  for (auto& p : D.power) {
    o << "| " << p.name << " | " << std::setprecision(3) << p.strength << " | " << std::setprecision(1) << p.sig_norm << " | "
      << p.noise_norm << " | " << p.z_expected << " | " << std::setprecision(2) << p.p_detect << " | ";
    if (!p.confusions.empty())
      o << p.confusions[0].name << " | " << std::setprecision(1) << p.confusions[0].distance << " | " << std::setprecision(2)
        << p.confusions[0].p_confused;
    else
      o << " - | - | -";
    o << " | " << std::setprecision(2) << p.p_first << " |\n";
  }
  o << "\n## How far it shrinks\n\n";
  o << residual_table(D, analysis::base_of(D.pts), "Before (baseline)");
  if (!D.ranked.empty()) {
    const auto& best = D.has_pair ? D.pair : D.ranked[0];
    o << residual_table(D, best.pred, ("After (" + best.name + (D.has_pair ? " + " + best.name_b : "") + ")").c_str());
    const auto after = analysis::gap_shares(best.pred, D.pts, D.u, 3);
    o << "What remains unexplained: chi2 " << std::setprecision(1) << best.chi2_after << " over N = " << N;
    if (!after.empty()) o << "; largest remaining share " << std::setprecision(0) << 100 * after[0].fraction << "% in " << after[0].label;
    o << ".\n";
  }
  return o.str();
}

void write_text(const std::string& path, const std::string& text) {
  { std::ofstream f(path + ".tmp"); f << text; }
  fs::rename(path + ".tmp", path);
}

analysis::ObservationLimits limits_of(const Spec& s) {
  Case c = load_case_text(s.case_text, s.case_path);
  analysis::ObservationLimits L;
  for (int d = 0; d < 3; ++d) { L.lo[d] = c.dem.box_lo[d]; L.hi[d] = c.dem.box_hi[d]; }
  L.t_end = c.run.duration_s;
  return L;
}

void parse_shard(const std::string& sh, int& i, int& n) {
  i = 0; n = 1;
  if (sh.empty()) return;
  if (std::sscanf(sh.c_str(), "%d/%d", &i, &n) != 2 || n < 1 || i < 0 || i >= n)
    throw CaseError("--shard '" + sh + "': expected i/n with 0 <= i < n");
}

}  // namespace

int cmd_diagnose(const std::string& spec_path, const std::string& out, const std::string& obs_override, int jobs,
                 const std::string& shard) {
  Spec s = read_spec(spec_path);
  if (!obs_override.empty()) s.observations = obs_override;
  if (s.observations.empty()) throw CaseError(spec_path + ": no observations (diagnose.observations or --observations)");
  // Everything checked before any run starts.
  const auto L = limits_of(s);
  const auto obs = analysis::read_observations(s.observations, L);
  const auto lib = library(s);
  int si, sn;
  parse_shard(shard, si, sn);
  Plan plan;
  plan_candidates(plan, s, lib);
  const auto failed = execute(plan, out, jobs, si, sn);
  for (long sd : s.seeds)
    if (failed.count("baseline_seed" + std::to_string(sd))) {
      std::cerr << "diagnose: the baseline run for seed " << sd << " failed: " << last_line(out + "/runs/baseline_seed" + std::to_string(sd) + ".log") << "\n";
      return 1;
    }
  if (sn > 1) { std::cerr << "diagnose: shard " << si << "/" << sn << " done; run again without --shard to merge\n"; return 0; }
  // An effect whose runs fail (e.g. unstable) is reported as not applicable, with the run's error.
  auto lib2 = lib;
  for (auto& r : lib2)
    for (size_t k = 0; k < r.e.levels.size() && r.not_applicable.empty(); ++k)
      for (long sd : s.seeds) {
        const std::string l = run_label(r.e.name, r.e.levels[k], sd, r.e.has_strength());
        if (failed.count(l)) { r.not_applicable = "its run " + l + " failed: " + last_line(out + "/runs/" + l + ".log"); break; }
      }
  const auto& libu = lib2;
  ValueCache vc{out, &obs, &s.obs, {}};
  const Diagnosis D = diagnose(s, obs, vc, libu);
  write_text(out + "/diagnosis.json", diagnosis_json(D, s, libu));
  write_text(out + "/diagnosis.md", diagnosis_md(D, s));
  std::cout << "verdict: " << D.verdict << "\nwhere: " << D.location << "\n";
  for (size_t k = 0; k < std::min<size_t>(3, D.ranked.size()); ++k)
    std::cout << "  " << k + 1 << ". " << D.ranked[k].name << ": shrink " << std::fixed << std::setprecision(1)
              << 100 * D.ranked[k].removed / D.chi2_before << "%\n";
  std::cout << "wrote " << out << "/diagnosis.json and diagnosis.md\n";
  return 0;
}

// ---- selfcheck ---------------------------------------------------------------------------------

int cmd_diagnose_selfcheck(const std::string& spec_path, const std::string& out, int jobs, const std::string& shard, long draw_seed,
                           long truth_seed0) {
  Spec s = read_spec(spec_path);
  if (draw_seed >= 0) s.sc_seed = draw_seed;
  if (truth_seed0 >= 0) s.truth_seed0 = truth_seed0;
  if (s.design_obs.empty() || s.design_t.empty()) throw CaseError(spec_path + ": [selfcheck] needs observables and times_s");
  const auto L = limits_of(s);
  // Trials are drawn over the whole library (so excluding an effect does not reshuffle the other
  // trials' strengths and seeds); excluded effects are then dropped from the candidates and their
  // trials reported as not run, with the reason.
  const auto lib_all = library(s);
  std::vector<EffectRuns> lib;
  for (auto& r : lib_all)
    if (!s.excluded.count(r.e.name)) lib.push_back(r);
  for (auto& ex : s.excluded) {
    const std::string n = ex.first;  // (clang 14 cannot capture a structured binding)
    if (std::none_of(lib_all.begin(), lib_all.end(), [&](const EffectRuns& r) { return r.e.name == n; }))
      throw CaseError(spec_path + ": [selfcheck.exclude] names '" + n + "', which is not in the library");
  }
  int si, sn;
  parse_shard(shard, si, sn);
  // The observation design (the same points in every trial).
  std::vector<Observation> design;
  std::vector<double> ys = s.design_y.empty() ? std::vector<double>{NAN} : s.design_y;
  std::vector<double> zs = s.design_z.empty() ? std::vector<double>{NAN} : s.design_z;
  for (auto& ob : s.design_obs) {
    const auto* info = analysis::find_observable(ob);
    for (double t : s.design_t) {
      if (!info->needs_x) { Observation o; o.observable = ob; o.t = t; o.sigma = s.sigma[ob]; design.push_back(o); continue; }
      for (double x : s.design_x) {
        const bool lateral = ob == "surface_velocity";
        const bool layered = ob == "temperature";
        for (double y : lateral ? ys : std::vector<double>{NAN})
          for (double z : layered ? zs : std::vector<double>{NAN}) {
            Observation o;
            o.observable = ob; o.t = t; o.x = x; o.y = y; o.z = z; o.sigma = s.sigma[ob];
            design.push_back(o);
          }
      }
    }
  }
  // Trials: trials_per_effect per applicable effect and for "none", strengths drawn at random.
  struct Trial { std::string effect; double strength; bool has_strength; long seed; size_t lib_index; };
  std::vector<Trial> trials;
  std::mt19937_64 rng(uint64_t(s.sc_seed));
  std::uniform_real_distribution<double> U(0, 1);
  long ts = s.truth_seed0;
  for (int k = 0; k < s.trials_per_effect; ++k) {
    for (size_t e = 0; e < lib_all.size(); ++e) {
      if (!lib_all[e].not_applicable.empty()) continue;
      const auto& ef = lib_all[e].e;
      const double hi = ef.levels.back();
      const double st = ef.has_strength() ? hi * (s.strength_lo + (1 - s.strength_lo) * U(rng)) : 1.0;
      const long seed = ts++;
      if (s.excluded.count(ef.name)) continue;
      trials.push_back({ef.name, st, ef.has_strength(), seed, e});
    }
    trials.push_back({"none", 0, false, ts++, size_t(-1)});
  }
  Plan plan;
  plan_candidates(plan, s, lib);
  auto truth_label = [&](const Trial& t, long seed) {
    return t.effect == "none" ? "baseline_seed" + std::to_string(seed) : run_label(t.effect, t.strength, seed, t.has_strength);
  };
  for (auto& t : trials) {
    Overlay ov;
    if (t.effect != "none") ov = make_overlay(lib_all[t.lib_index].e, s.case_text, s.case_path, t.strength, s.eff);
    plan.add(truth_label(t, t.seed), with_seed(s.case_text, s.case_path, ov, t.seed));
    // The true shrinkage needs the withheld effect at its true strength on the candidates' seeds.
    if (t.has_strength)
      for (long seed : s.seeds) plan.add(truth_label(t, seed), with_seed(s.case_text, s.case_path, ov, seed));
  }
  const auto failed = execute(plan, out, jobs, si, sn);
  if (!failed.empty()) {
    std::cerr << "selfcheck: " << failed.size() << " runs failed (first: " << *failed.begin() << "); exclude the effect in [selfcheck.exclude]\n";
    return 1;
  }
  if (sn > 1) { std::cerr << "selfcheck: shard " << si << "/" << sn << " done; run again without --shard to merge\n"; return 0; }

  ValueCache vc{out, &design, &s.obs, {}};
  std::normal_distribution<double> N01(0, 1);
  std::vector<std::string> cats;
  for (auto& r : lib) if (r.not_applicable.empty()) cats.push_back(r.e.name);
  cats.push_back("none");
  std::map<std::string, std::map<std::string, int>> confusion;
  int n_eff = 0, n_first = 0, n_none = 0, n_none_ok = 0, n_shrink = 0, n_shrink_ok = 0, n_alike = 0;
  double p_first_sum = 0;  // the design-power prediction of n_first (analysis/gap.hpp)
  std::map<std::string, std::pair<double, int>> pred_by_effect;  // sum of p_first, trials
  std::map<std::string, int> hits_by_effect;
  std::ostringstream rows, tj;
  rows << "| trial | withheld | strength | verdict | ranked first | predicted p first | reported shrink | true shrink |\n"
          "|---|---|---|---|---|---|---|---|\n";
  fs::create_directories(out + "/trials");
  for (size_t k = 0; k < trials.size(); ++k) {
    const Trial& t = trials[k];
    const auto& truth = vc.at(truth_label(t, t.seed));
    // Each trial's measurement noise from its own stream (draw seed, truth seed), so that leaving
    // an effect out of the selfcheck, or adding one, does not change any other trial's noise.
    std::mt19937_64 nrng(uint64_t(s.sc_seed) * 1000003ULL + uint64_t(t.seed));
    std::vector<Observation> obs;
    for (size_t i = 0; i < design.size(); ++i) {
      if (std::isnan(truth[i])) continue;
      Observation o = design[i];
      o.value = truth[i] + o.sigma * N01(nrng);  // added measurement noise
      obs.push_back(o);
    }
    const std::string tdir = out + "/trials/" + std::to_string(k);
    fs::create_directories(tdir);
    analysis::write_observations_csv(tdir + "/observations.csv", obs);
    // The diagnosis reads them back as a user's file would be read (and checked).
    const auto obs_read = analysis::read_observations(tdir + "/observations.csv", L);
    ValueCache tvc{out, &obs_read, &s.obs, {}};
    const Diagnosis D = diagnose(s, obs_read, tvc, lib);
    write_text(tdir + "/diagnosis.json", diagnosis_json(D, s, lib));
    const std::string answer = D.top_effect.empty() ? "none" : D.top_effect;
    confusion[t.effect][answer] += 1;
    double rep = NAN, tru = NAN, p_pred = NAN;
    if (t.effect == "none") {
      ++n_none;
      n_none_ok += answer == "none";
    } else {
      ++n_eff;
      n_first += answer == t.effect;
      // Named first, or named first with the withheld effect among those the design cannot tell
      // from the answer (decided from the candidates' signatures, never from the truth).
      n_alike += answer == t.effect ||
                 std::any_of(D.alike.begin(), D.alike.end(), [&](const analysis::Confusion& c) { return c.name == t.effect; });
      for (auto& c : D.cands)
        if (c.name == t.effect) {
          const auto pw = analysis::power_of(c, t.strength, D.cands, D.base_seeds, D.u, s.thr);
          p_pred = pw.p_first;
        }
      p_first_sum += p_pred;
      pred_by_effect[t.effect].first += p_pred;
      pred_by_effect[t.effect].second += 1;
      hits_by_effect[t.effect] += answer == t.effect;
      // True shrinkage: the withheld effect at its true strength, on the candidates' seeds.
      auto m = seed_mean(tvc, s.seeds, [&](long sd) { return truth_label(t, sd); });
      std::vector<double> model;
      for (size_t q = 0; q < D.used.size(); ++q) model.push_back(std::isnan(m[D.used[q]]) ? D.pts[q].base : m[D.used[q]]);
      const double c_true = analysis::chi2(model, D.pts, D.u);
      tru = 1 - c_true / D.chi2_before;
      for (auto& f : D.ranked)
        if (f.name == t.effect) rep = f.removed / D.chi2_before;
      if (answer == t.effect) {
        ++n_shrink;
        n_shrink_ok += std::fabs(rep - tru) <= 0.15 * std::fabs(tru);
      }
    }
    rows << "| " << k << " | " << t.effect << " | " << (t.has_strength ? fmt_s(t.strength) : "-") << " | " << D.verdict << " | " << answer
         << " | " << (std::isnan(p_pred) ? "-" : fmt_s(std::round(p_pred * 100) / 100)) << " | " << (std::isnan(rep) ? "-" : fmt_s(std::round(rep * 1000) / 10) + "%") << " | "
         << (std::isnan(tru) ? "-" : fmt_s(std::round(tru * 1000) / 10) + "%") << " |\n";
    tj << (k ? ",\n" : "") << "    {\"trial\": " << k << ", \"withheld\": " << jstr(t.effect) << ", \"strength\": "
       << (t.has_strength ? jnum(t.strength) : "null") << ", \"truth_seed\": " << t.seed << ", \"answer\": " << jstr(answer)
       << ", \"verdict\": " << jstr(D.verdict) << ", \"predicted_p_first\": " << jnum(p_pred) << ", \"reported_shrink\": " << jnum(rep) << ", \"true_shrink\": " << jnum(tru)
       << ", \"chi2_before\": " << jnum(D.chi2_before) << ", \"n_points\": " << D.pts.size() << "}";
    std::cerr << "selfcheck: trial " << k << ": withheld " << t.effect << ", answered " << answer << "\n";
  }
  const double f_first = n_eff ? double(n_first) / n_eff : NAN, f_none = n_none ? double(n_none_ok) / n_none : NAN,
               f_shrink = n_shrink ? double(n_shrink_ok) / n_shrink : NAN;
  std::ostringstream j;
  j << "{\n  \"trials\": " << trials.size() << ",\n  \"effect_trials\": " << n_eff << ",\n  \"ranked_first_fraction\": " << jnum(f_first)
    << ",\n  \"predicted_ranked_first\": " << jnum(n_eff ? p_first_sum / n_eff : NAN)
    << ",\n  \"ranked_first_or_indistinguishable_fraction\": " << jnum(n_eff ? double(n_alike) / n_eff : NAN)
    << ",\n  \"none_trials\": " << n_none << ",\n  \"no_gap_fraction\": " << jnum(f_none)
    << ",\n  \"shrink_within_15pct_fraction\": " << jnum(f_shrink) << ",\n  \"targets\": {\"ranked_first\": 0.9, \"no_gap\": 0.9, \"shrink_within_15pct\": true},\n"
    << "  \"confusion\": {";
  bool first = true;
  for (auto& a : cats) {
    j << (first ? "" : ",") << "\n    " << jstr(a) << ": {";
    first = false;
    bool f2 = true;
    for (auto& b : cats) { j << (f2 ? "" : ", ") << jstr(b) << ": " << confusion[a][b]; f2 = false; }
    j << "}";
  }
  j << "\n  },\n  \"excluded\": {";
  {
    bool f3 = true;
    for (auto& [n, why] : s.excluded) { j << (f3 ? "" : ", ") << jstr(n) << ": " << jstr(why); f3 = false; }
  }
  j << "},\n  \"trial_results\": [\n" << tj.str() << "\n  ]\n}\n";
  write_text(out + "/selfcheck.json", j.str());
  std::ostringstream md;
  md << "# Diagnosis selfcheck\n\nSpec `" << spec_path << "` (draw seed " << s.sc_seed << "); " << trials.size() << " blind trials, " << design.size()
     << " observation points each, seeds";
  for (long sd : s.seeds) md << " " << sd;
  md << " for the candidates, truth seeds from " << s.truth_seed0 << ".\n\n- withheld effect ranked first: " << n_first << "/" << n_eff
     << " (design-power prediction " << std::fixed << std::setprecision(1) << p_first_sum << ")" << std::defaultfloat
     << "\n- withheld effect ranked first, or among the candidates the design cannot tell from the answer (confused at least "
     << std::fixed << std::setprecision(0) << 100 * kIndistinguishable << std::defaultfloat << "% of the time): " << n_alike << "/" << n_eff
     << "\n- no-effect trials answered \"no significant gap\": " << n_none_ok << "/" << n_none
     << "\n- reported shrinkage within 15% of the true value (trials ranked correctly): " << n_shrink_ok << "/" << n_shrink
     << "\n\n## Confusion matrix (rows: withheld; columns: ranked first, 'none' = no effect named)\n\n| withheld \\ answer |";
  for (auto& b : cats) md << " " << b << " |";
  md << "\n|---|";
  for (size_t k = 0; k < cats.size(); ++k) md << "---|";
  md << "\n";
  for (auto& a : cats) {
    md << "| " << a << " |";
    for (auto& b : cats) md << " " << confusion[a][b] << " |";
    md << "\n";
  }
  md << "\n## Predicted against found, per effect\n\nPredicted: the sum over its trials of the design-power p_first at the trial's "
        "strength; found: trials where it was ranked first.\n\n| withheld | trials | predicted | found |\n|---|---|---|---|\n";
  for (auto& [n, pr] : pred_by_effect)
    md << "| " << n << " | " << pr.second << " | " << std::fixed << std::setprecision(2) << pr.first << std::defaultfloat << " | "
       << hits_by_effect[n] << " |\n";
  for (auto& [n, why] : s.excluded) md << "\nExcluded from the selfcheck: " << n << " (" << why << ").\n";
  md << "\n## Trials\n\n" << rows.str();
  write_text(out + "/selfcheck.md", md.str());
  std::cout << "selfcheck: ranked first " << n_first << "/" << n_eff << ", no-gap " << n_none_ok << "/" << n_none << ", shrink within 15% "
            << n_shrink_ok << "/" << n_shrink << "\nwrote " << out << "/selfcheck.json and selfcheck.md\n";
  return 0;
}

}  // namespace gransol::app
