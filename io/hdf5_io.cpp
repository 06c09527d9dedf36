#include "hdf5_io.hpp"
#include <cstdio>
#include <stdexcept>

namespace gransol::io {

static void check(herr_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error("HDF5: " + what + " failed");
}

H5File H5File::create(const std::string& path) {
  H5File f;
  f.final_ = path;
  f.tmp_ = path + ".tmp";
  f.writing_ = true;
  f.id_ = H5Fcreate(f.tmp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f.id_ < 0) throw std::runtime_error("HDF5: cannot create " + f.tmp_);
  return f;
}

H5File H5File::open_read(const std::string& path) {
  H5File f;
  f.final_ = path;
  H5E_BEGIN_TRY { f.id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT); } H5E_END_TRY;
  if (f.id_ < 0) throw std::runtime_error(path + ": cannot open as HDF5 (missing, or not an HDF5 file)");
  return f;
}

H5File::H5File(H5File&& o) noexcept : id_(o.id_), final_(std::move(o.final_)), tmp_(std::move(o.tmp_)), writing_(o.writing_) {
  o.id_ = -1;
}

H5File::~H5File() {
  if (id_ >= 0) H5Fclose(id_);
  // An uncommitted write leaves only the .tmp file behind, never a half file under the real name.
}

void H5File::commit() {
  if (id_ >= 0) { H5Fflush(id_, H5F_SCOPE_GLOBAL); H5Fclose(id_); id_ = -1; }
  if (writing_ && std::rename(tmp_.c_str(), final_.c_str()) != 0)
    throw std::runtime_error("cannot rename " + tmp_ + " to " + final_);
  writing_ = false;
}

template <class T>
static void write_1d(hid_t f, const std::string& name, const std::vector<T>& v, hid_t type) {
  hsize_t dims[1] = {hsize_t(v.size())};
  hid_t sp = H5Screate_simple(1, dims, nullptr);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t ds = H5Dcreate2(f, name.c_str(), type, sp, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0) throw std::runtime_error("HDF5: cannot create dataset " + name);
  if (!v.empty()) check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "write " + name);
  H5Dclose(ds);
  H5Pclose(lcpl);
  H5Sclose(sp);
}

void H5File::write(const std::string& n, const std::vector<double>& v) { write_1d(id_, n, v, H5T_NATIVE_DOUBLE); }
void H5File::write(const std::string& n, const std::vector<int64_t>& v) { write_1d(id_, n, v, H5T_NATIVE_INT64); }
void H5File::write(const std::string& n, const std::vector<int32_t>& v) { write_1d(id_, n, v, H5T_NATIVE_INT32); }
void H5File::write(const std::string& name, const std::vector<dem::Vec3>& v) {
  static_assert(sizeof(dem::Vec3) == 3 * sizeof(double));
  hsize_t dims[2] = {hsize_t(v.size()), 3};
  hid_t sp = H5Screate_simple(2, dims, nullptr);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t ds = H5Dcreate2(id_, name.c_str(), H5T_NATIVE_DOUBLE, sp, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0) throw std::runtime_error("HDF5: cannot create dataset " + name);
  if (!v.empty()) check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "write " + name);
  H5Dclose(ds);
  H5Pclose(lcpl);
  H5Sclose(sp);
}
void H5File::write_string(const std::string& name, const std::string& s) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, s.size() + 1);
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t ds = H5Dcreate2(id_, name.c_str(), t, sp, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.c_str()), "write " + name);
  H5Dclose(ds);
  H5Pclose(lcpl);
  H5Sclose(sp);
  H5Tclose(t);
}
void H5File::attr(const std::string& name, const std::string& value) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, value.size() + 1);
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(id_, name.c_str(), t, sp, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, t, value.c_str()), "attribute " + name);
  H5Aclose(a);
  H5Sclose(sp);
  H5Tclose(t);
}
void H5File::attr(const std::string& name, double value) {
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(id_, name.c_str(), H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "attribute " + name);
  H5Aclose(a);
  H5Sclose(sp);
}
void H5File::group(const std::string& name) {
  hid_t g = H5Gcreate2(id_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g >= 0) H5Gclose(g);
}
bool H5File::exists(const std::string& name) const {
  htri_t r;
  H5E_BEGIN_TRY { r = H5Lexists(id_, name.c_str(), H5P_DEFAULT); } H5E_END_TRY;
  return r > 0;
}

template <class T>
static std::vector<T> read_1d(hid_t f, const std::string& name, hid_t type) {
  hid_t ds;
  H5E_BEGIN_TRY { ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT); } H5E_END_TRY;
  if (ds < 0) throw std::runtime_error("HDF5: dataset '" + name + "' missing");
  hid_t sp = H5Dget_space(ds);
  hssize_t n = H5Sget_simple_extent_npoints(sp);
  std::vector<T> v(static_cast<size_t>(n));
  if (n > 0) check(H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "read " + name);
  H5Sclose(sp);
  H5Dclose(ds);
  return v;
}
std::vector<double> H5File::read_doubles(const std::string& n) const { return read_1d<double>(id_, n, H5T_NATIVE_DOUBLE); }
std::vector<int64_t> H5File::read_int64(const std::string& n) const { return read_1d<int64_t>(id_, n, H5T_NATIVE_INT64); }
std::vector<int32_t> H5File::read_int32(const std::string& n) const { return read_1d<int32_t>(id_, n, H5T_NATIVE_INT32); }
std::vector<dem::Vec3> H5File::read_vec3(const std::string& n) const {
  auto d = read_1d<double>(id_, n, H5T_NATIVE_DOUBLE);
  std::vector<dem::Vec3> v(d.size() / 3);
  for (size_t i = 0; i < v.size(); ++i) v[i] = {d[3 * i], d[3 * i + 1], d[3 * i + 2]};
  return v;
}
std::string H5File::read_string(const std::string& name) const {
  hid_t ds;
  H5E_BEGIN_TRY { ds = H5Dopen2(id_, name.c_str(), H5P_DEFAULT); } H5E_END_TRY;
  if (ds < 0) throw std::runtime_error("HDF5: dataset '" + name + "' missing");
  hid_t t = H5Dget_type(ds);
  size_t sz = H5Tget_size(t);
  std::string s(sz, '\0');
  hid_t mt = H5Tcopy(H5T_C_S1);
  H5Tset_size(mt, sz);
  check(H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data()), "read " + name);
  H5Tclose(mt);
  H5Tclose(t);
  H5Dclose(ds);
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  return s;
}
std::string H5File::read_attr_string(const std::string& name) const {
  hid_t a = H5Aopen(id_, name.c_str(), H5P_DEFAULT);
  if (a < 0) throw std::runtime_error("HDF5: attribute '" + name + "' missing");
  hid_t t = H5Aget_type(a);
  size_t sz = H5Tget_size(t);
  std::string s(sz, '\0');
  hid_t mt = H5Tcopy(H5T_C_S1);
  H5Tset_size(mt, sz);
  H5Aread(a, mt, s.data());
  H5Tclose(mt);
  H5Tclose(t);
  H5Aclose(a);
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  return s;
}
double H5File::read_attr_double(const std::string& name) const {
  hid_t a = H5Aopen(id_, name.c_str(), H5P_DEFAULT);
  if (a < 0) throw std::runtime_error("HDF5: attribute '" + name + "' missing");
  double v = 0;
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  return v;
}

bool H5File::has_attr(const std::string& name) const { return H5Aexists(id_, name.c_str()) > 0; }

std::string hdf5_version() {
  unsigned a, b, c;
  H5get_libversion(&a, &b, &c);
  return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
}

}  // namespace gransol::io
