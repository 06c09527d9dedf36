#pragma once
// Reading a case file with every key checked: known key, right type, value in range, SI unit in
// its name. An unknown or misspelt key is an error naming file, line and the nearest valid key.
#include <toml.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace gransol::app {

// The source name a `--set section.key=value` is parsed under (app/case.cpp apply_override), so that
// Section::where can tell a command-line value from a line of the case file.
inline constexpr const char* kSetSourceName = "--set";

struct CaseError : std::runtime_error { using std::runtime_error::runtime_error; };

std::string nearest(const std::string& k, const std::vector<std::string>& known);

class Section {
public:
  Section(const toml::value& v, std::string path, std::string file) : v_(&v), path_(std::move(path)), file_(std::move(file)) {}
  bool has(const std::string& k) const { return v_->is_table() && v_->contains(k); }
  double num(const std::string& k, double def, double lo = -INFINITY, double hi = INFINITY, bool lo_open = false);
  double num_req(const std::string& k, double lo = -INFINITY, double hi = INFINITY, bool lo_open = false);
  long integer(const std::string& k, long def, long lo, long hi);
  bool flag(const std::string& k, bool def);
  std::string str(const std::string& k, const std::string& def, const std::vector<std::string>& allowed = {});
  std::string str_req(const std::string& k);
  std::vector<double> vec(const std::string& k, size_t n, const std::vector<double>& def = {});
  std::vector<std::vector<double>> vec_list(const std::string& k, size_t n);
  std::vector<bool> bools(const std::string& k, size_t n, const std::vector<bool>& def);
  std::vector<double> nums(const std::string& k);
  Section sub(const std::string& k);              // a sub-table (must exist)
  std::vector<Section> array(const std::string& k);  // an array of tables (may be absent)
  std::vector<std::string> keys() const;
  // Marks keys read; call at the end: every key of this table must have been read.
  void finish(const std::vector<std::string>& extra_known = {}) const;
  std::string where(const std::string& k) const;  // "file:line: key 'path.k'"
  const toml::value& raw() const { return *v_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  void mark(const std::string& k) { read_.insert(k); }

private:
  const toml::value& get(const std::string& k);
  const toml::value* v_;
  std::string path_, file_;
  std::set<std::string> read_;
  std::vector<std::string> known_;
};

}  // namespace gransol::app
