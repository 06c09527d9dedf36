#pragma once
// Thin RAII helpers over the HDF5 C API: files, groups, 1-D and N x 3 datasets, string attributes.
// Every file is written to "<name>.tmp" and renamed when complete, so a crash never leaves a
// half-written file under the final name.
#include "dem/vec3.hpp"
#include <hdf5.h>
#include <cstdint>
#include <string>
#include <vector>

namespace gransol::io {

class H5File {
public:
  static H5File create(const std::string& path);  // writes to path + ".tmp"; commit() renames
  static H5File open_read(const std::string& path);
  ~H5File();
  H5File(H5File&& o) noexcept;
  H5File(const H5File&) = delete;
  void commit();  // close and rename the temporary file to its final name
  hid_t id() const { return id_; }

  void write(const std::string& name, const std::vector<double>& v);
  void write(const std::string& name, const std::vector<int64_t>& v);
  void write(const std::string& name, const std::vector<int32_t>& v);
  void write(const std::string& name, const std::vector<dem::Vec3>& v);  // N x 3
  void write_string(const std::string& name, const std::string& s);      // a scalar string dataset
  void attr(const std::string& name, const std::string& value);          // on the root group
  void attr(const std::string& name, double value);
  void group(const std::string& name);

  bool exists(const std::string& name) const;
  std::vector<double> read_doubles(const std::string& name) const;
  std::vector<int64_t> read_int64(const std::string& name) const;
  std::vector<int32_t> read_int32(const std::string& name) const;
  std::vector<dem::Vec3> read_vec3(const std::string& name) const;
  std::string read_string(const std::string& name) const;
  std::string read_attr_string(const std::string& name) const;
  double read_attr_double(const std::string& name) const;
  bool has_attr(const std::string& name) const;  // on the root group

private:
  H5File() = default;
  hid_t id_ = -1;
  std::string final_, tmp_;
  bool writing_ = false;
};

std::string hdf5_version();

}  // namespace gransol::io
