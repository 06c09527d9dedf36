#include "checked_toml.hpp"
#include <algorithm>
#include <cmath>
#include <sstream>

namespace gransol::app {

static size_t levenshtein(const std::string& a, const std::string& b) {
  std::vector<size_t> d(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t prev = d[0];
    d[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

std::string nearest(const std::string& k, const std::vector<std::string>& known) {
  std::string best;
  size_t bd = SIZE_MAX;
  for (auto& c : known) {
    size_t d = levenshtein(k, c);
    if (d < bd) { bd = d; best = c; }
  }
  return best;
}

std::string Section::where(const std::string& k) const {
  std::ostringstream os;
  os << file_;
  if (has(k)) {
    const auto loc = v_->at(k).location();
    // A value given on the command line (parsed as a one-line TOML text named kSetSourceName) has
    // no line in the case file: say where it came from instead.
    if (loc.file_name() == kSetSourceName) os << " (the value given by --set)";
    else if (loc.line() > 0) os << ":" << loc.line();
  } else if (v_->location().line() > 0) {
    os << ":" << v_->location().line();
  }
  os << ": key '" << (path_.empty() ? "" : path_ + ".") << k << "'";
  return os.str();
}

const toml::value& Section::get(const std::string& k) {
  read_.insert(k);
  known_.push_back(k);
  return v_->at(k);
}

static double as_number(const toml::value& v, const std::string& w) {
  if (v.is_floating()) return v.as_floating();
  if (v.is_integer()) return double(v.as_integer());
  throw CaseError(w + ": expected a number");
}

double Section::num(const std::string& k, double def, double lo, double hi, bool lo_open) {
  known_.push_back(k);
  if (!has(k)) return def;
  const double x = as_number(get(k), where(k));
  if (!std::isfinite(x) || x < lo || x > hi || (lo_open && x == lo)) {
    std::ostringstream os;
    os << where(k) << ": value " << x << " outside the allowed range " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
    throw CaseError(os.str());
  }
  return x;
}
// A required key is missing: if the table holds a near miss, report that key as misspelt.
static void missing(const Section& s, const std::string& k) {
  for (auto& present : s.keys())
    if (present != k && levenshtein(present, k) <= 2)
      throw CaseError(s.where(present) + ": unknown key (did you mean '" + k + "'?)");
  throw CaseError(s.where(k) + ": required key is missing");
}

double Section::num_req(const std::string& k, double lo, double hi, bool lo_open) {
  if (!has(k)) missing(*this, k);
  return num(k, 0, lo, hi, lo_open);
}
long Section::integer(const std::string& k, long def, long lo, long hi) {
  known_.push_back(k);
  if (!has(k)) return def;
  const auto& v = get(k);
  if (!v.is_integer()) throw CaseError(where(k) + ": expected an integer");
  const long x = long(v.as_integer());
  if (x < lo || x > hi) {
    std::ostringstream os;
    os << where(k) << ": value " << x << " outside [" << lo << ", " << hi << "]";
    throw CaseError(os.str());
  }
  return x;
}
bool Section::flag(const std::string& k, bool def) {
  known_.push_back(k);
  if (!has(k)) return def;
  const auto& v = get(k);
  if (!v.is_boolean()) throw CaseError(where(k) + ": expected true or false");
  return v.as_boolean();
}
std::string Section::str(const std::string& k, const std::string& def, const std::vector<std::string>& allowed) {
  known_.push_back(k);
  if (!has(k)) return def;
  const auto& v = get(k);
  if (!v.is_string()) throw CaseError(where(k) + ": expected a string");
  std::string s = v.as_string();
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
    std::string list;
    for (auto& a : allowed) list += (list.empty() ? "" : ", ") + ("'" + a + "'");
    throw CaseError(where(k) + ": unknown value '" + s + "' (expected one of " + list + "; did you mean '" +
                    nearest(s, allowed) + "'?)");
  }
  return s;
}
std::string Section::str_req(const std::string& k) {
  if (!has(k)) missing(*this, k);
  return str(k, "");
}
std::vector<double> Section::nums(const std::string& k) {
  known_.push_back(k);
  if (!has(k)) return {};
  const auto& v = get(k);
  if (!v.is_array()) throw CaseError(where(k) + ": expected an array of numbers");
  std::vector<double> out;
  for (auto& e : v.as_array()) {
    const double x = as_number(e, where(k));
    if (!std::isfinite(x)) throw CaseError(where(k) + ": non-finite number");
    out.push_back(x);
  }
  return out;
}
std::vector<double> Section::vec(const std::string& k, size_t n, const std::vector<double>& def) {
  known_.push_back(k);
  if (!has(k)) {
    if (def.empty()) missing(*this, k);
    return def;
  }
  auto v = nums(k);
  if (v.size() != n) throw CaseError(where(k) + ": expected " + std::to_string(n) + " numbers");
  return v;
}
std::vector<std::vector<double>> Section::vec_list(const std::string& k, size_t n) {
  if (!has(k)) throw CaseError(where(k) + ": required key is missing");
  const auto& v = get(k);
  if (!v.is_array()) throw CaseError(where(k) + ": expected an array of " + std::to_string(n) + "-vectors");
  std::vector<std::vector<double>> out;
  for (auto& e : v.as_array()) {
    if (!e.is_array() || e.as_array().size() != n) throw CaseError(where(k) + ": each entry must hold " + std::to_string(n) + " numbers");
    std::vector<double> row;
    for (auto& x : e.as_array()) row.push_back(as_number(x, where(k)));
    out.push_back(row);
  }
  return out;
}
std::vector<bool> Section::bools(const std::string& k, size_t n, const std::vector<bool>& def) {
  known_.push_back(k);
  if (!has(k)) return def;
  const auto& v = get(k);
  if (!v.is_array() || v.as_array().size() != n) throw CaseError(where(k) + ": expected " + std::to_string(n) + " booleans");
  std::vector<bool> out;
  for (auto& e : v.as_array()) {
    if (!e.is_boolean()) throw CaseError(where(k) + ": expected booleans");
    out.push_back(e.as_boolean());
  }
  return out;
}
Section Section::sub(const std::string& k) {
  known_.push_back(k);
  if (!has(k)) missing(*this, k);
  const auto& v = get(k);
  if (!v.is_table()) throw CaseError(where(k) + ": expected a table");
  return Section(v, path_.empty() ? k : path_ + "." + k, file_);
}
std::vector<Section> Section::array(const std::string& k) {
  known_.push_back(k);
  std::vector<Section> out;
  if (!has(k)) return out;
  const auto& v = get(k);
  if (!v.is_array()) throw CaseError(where(k) + ": expected an array of tables ([[" + k + "]])");
  size_t i = 0;
  for (auto& e : v.as_array()) {
    if (!e.is_table()) throw CaseError(where(k) + ": expected tables");
    out.emplace_back(e, (path_.empty() ? k : path_ + "." + k) + "[" + std::to_string(i++) + "]", file_);
  }
  return out;
}
std::vector<std::string> Section::keys() const {
  std::vector<std::string> k;
  if (v_->is_table())
    for (auto& [n, _] : v_->as_table()) k.push_back(n);
  return k;
}
void Section::finish(const std::vector<std::string>& extra) const {
  std::vector<std::string> known = known_;
  known.insert(known.end(), extra.begin(), extra.end());
  for (auto& k : keys())
    if (!read_.count(k) && std::find(extra.begin(), extra.end(), k) == extra.end())
      throw CaseError(where(k) + ": unknown key (did you mean '" + nearest(k, known) + "'?)");
}

}  // namespace gransol::app
