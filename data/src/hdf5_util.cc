#include "hdf5_util.h"

#include <hdf5_hl.h>

#include <stdexcept>

#include "impactfit/core/error.h"

namespace impactfit::data::h5 {

std::recursive_mutex& Mutex() {
  static std::recursive_mutex m;
  return m;
}

void SilenceErrorStack() {
  // HDF5 keeps the error-printing setting per thread (thread-safe build):
  // every thread that calls HDF5 turns it off for itself.
  thread_local bool silenced = false;
  if (!silenced) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    silenced = true;
  }
}

namespace {

herr_t CollectInnermost(unsigned /*n*/, const H5E_error2_t* err, void* data) {
  // Walking downward visits the API call first and the innermost cause last.
  if (err != nullptr && err->desc != nullptr && err->desc[0] != '\0')
    *static_cast<std::string*>(data) = err->desc;
  return 0;
}

[[noreturn]] void FailWrite(const Where& w, const std::string& what) {
  std::string msg = "cannot write " + w.Describe() + ": " + what;
  const std::string cause = TakeErrorMessage();
  if (!cause.empty()) msg += " (HDF5: " + cause + ")";
  throw std::runtime_error(msg);
}

[[noreturn]] void FailRead(const Where& w, const std::string& what) {
  std::string msg = w.Describe() + ": " + what;
  const std::string cause = TakeErrorMessage();
  if (!cause.empty()) msg += " (HDF5: " + cause + ")";
  throw InputError(msg);
}

std::string Child(const Where& w, const std::string& name) {
  return w.path == "/" ? "/" + name : w.path + "/" + name;
}

Handle StringType() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  if (t.valid()) {
    H5Tset_size(t.get(), H5T_VARIABLE);
    H5Tset_cset(t.get(), H5T_CSET_UTF8);
  }
  return t;
}

}  // namespace

std::string TakeErrorMessage() {
  std::string innermost;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, CollectInnermost, &innermost);
  H5Eclear2(H5E_DEFAULT);
  return innermost;
}

std::string Where::Describe() const {
  if (path.empty()) return file;
  return file + ": HDF5 path " + path;
}

Handle CreateGroup(hid_t loc, const std::string& name, const Where& w) {
  const Where here{w.file, Child(w, name)};
  // Track creation order so channels read back in the order they were written.
  Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  if (!gcpl.valid() ||
      H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED) < 0)
    FailWrite(here, "cannot set up the group");
  Handle g(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) FailWrite(here, "cannot create the group");
  return g;
}

void WriteAttr(hid_t loc, const std::string& name, const ConfigValue& value, const Where& w) {
  const Where here{w.file, w.path + " attribute " + name};
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  if (!space.valid()) FailWrite(here, "cannot create a dataspace");
  Handle type;
  const void* buffer = nullptr;
  const char* text = nullptr;
  if (const auto* i = std::get_if<std::int64_t>(&value)) {
    type = Handle(H5Tcopy(H5T_NATIVE_INT64), H5Tclose);
    buffer = i;
  } else if (const auto* d = std::get_if<double>(&value)) {
    type = Handle(H5Tcopy(H5T_NATIVE_DOUBLE), H5Tclose);
    buffer = d;
  } else {
    type = StringType();
    text = std::get<std::string>(value).c_str();
    buffer = &text;
  }
  if (!type.valid()) FailWrite(here, "cannot create the type");
  Handle attr(H5Acreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
  if (!attr.valid()) FailWrite(here, "cannot create the attribute");
  if (H5Awrite(attr.get(), type.get(), buffer) < 0) FailWrite(here, "cannot write the attribute");
}

void WriteArray(hid_t loc, const std::string& name, const std::vector<double>& values,
                std::size_t rows, std::size_t cols, const std::string& unit,
                const std::string& source_unit, const std::string& long_name, const Where& w) {
  const Where here{w.file, Child(w, name)};
  if (rows * cols != values.size()) FailWrite(here, "array size does not match its shape");
  const hsize_t dims[2] = {rows, cols};
  Handle space(H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), H5Sclose);
  if (!space.valid()) FailWrite(here, "cannot create a dataspace");
  Handle ds(H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                       H5P_DEFAULT),
            H5Dclose);
  if (!ds.valid()) FailWrite(here, "cannot create the dataset");
  if (!values.empty() &&
      H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    FailWrite(here, "cannot write the dataset");
  WriteAttr(ds.get(), "unit", unit, here);
  if (!source_unit.empty()) WriteAttr(ds.get(), "source_unit", source_unit, here);
  WriteAttr(ds.get(), "units", unit, here);
  WriteAttr(ds.get(), "long_name", long_name, here);
}

void MakeDimensionScale(hid_t loc, const std::string& name, const Where& w) {
  const Where here{w.file, Child(w, name)};
  Handle s(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!s.valid()) FailWrite(here, "cannot open the dimension scale");
  if (H5DSset_scale(s.get(), name.c_str()) < 0) FailWrite(here, "cannot make a dimension scale");
}

void AttachDimensionScale(hid_t loc, const std::string& scale,
                          const std::vector<std::string>& datasets, unsigned dim, const Where& w) {
  if (datasets.empty()) return;
  Handle s(H5Dopen2(loc, scale.c_str(), H5P_DEFAULT), H5Dclose);
  if (!s.valid()) FailWrite({w.file, Child(w, scale)}, "cannot open the dimension scale");
  for (const std::string& name : datasets) {
    const Where there{w.file, Child(w, name)};
    Handle d(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.valid()) FailWrite(there, "cannot open the dataset");
    if (H5DSattach_scale(d.get(), s.get(), dim) < 0)
      FailWrite(there, "cannot attach the dimension scale " + scale);
  }
}

bool Exists(hid_t loc, const std::string& name) {
  const htri_t r = H5Lexists(loc, name.c_str(), H5P_DEFAULT);
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

bool AttrExists(hid_t loc, const std::string& name) {
  const htri_t r = H5Aexists(loc, name.c_str());
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

Handle OpenGroup(hid_t loc, const std::string& name, const Where& w) {
  const Where here{w.file, Child(w, name)};
  if (!Exists(loc, name)) FailRead(here, "missing group");
  H5O_type_t type = H5O_TYPE_UNKNOWN;
  {
    Handle obj(H5Oopen(loc, name.c_str(), H5P_DEFAULT), H5Oclose);
    if (!obj.valid()) FailRead(here, "cannot open");
    H5I_type_t it = H5Iget_type(obj.get());
    type = it == H5I_GROUP ? H5O_TYPE_GROUP : H5O_TYPE_UNKNOWN;
  }
  if (type != H5O_TYPE_GROUP) FailRead(here, "is not a group");
  Handle g(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) FailRead(here, "cannot open the group");
  return g;
}

ConfigValue ReadAttr(hid_t loc, const std::string& name, const Where& w) {
  const Where here{w.file, w.path + " attribute " + name};
  if (!AttrExists(loc, name)) FailRead(here, "missing");
  Handle attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) FailRead(here, "cannot open");
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (!space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1)
    FailRead(here, "must hold exactly one value");
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (!type.valid()) FailRead(here, "cannot read the type");
  switch (H5Tget_class(type.get())) {
    case H5T_INTEGER: {
      std::int64_t v = 0;
      if (H5Aread(attr.get(), H5T_NATIVE_INT64, &v) < 0) FailRead(here, "cannot read");
      return v;
    }
    case H5T_FLOAT: {
      double v = 0;
      if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0) FailRead(here, "cannot read");
      return v;
    }
    case H5T_STRING: {
      const htri_t is_vlen = H5Tis_variable_str(type.get());
      if (is_vlen < 0) FailRead(here, "cannot read the string type");
      if (is_vlen > 0) {
        Handle mem = StringType();
        char* p = nullptr;
        if (!mem.valid() || H5Aread(attr.get(), mem.get(), &p) < 0) FailRead(here, "cannot read");
        std::string s = p != nullptr ? std::string(p) : std::string();
        if (p != nullptr) H5free_memory(p);
        return s;
      }
      const std::size_t size = H5Tget_size(type.get());
      if (size == 0 || size > (1u << 20)) FailRead(here, "implausible string size");
      Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      if (!mem.valid() || H5Tset_size(mem.get(), size + 1) < 0) FailRead(here, "cannot read");
      std::string buf(size + 1, '\0');
      if (H5Aread(attr.get(), mem.get(), buf.data()) < 0) FailRead(here, "cannot read");
      buf.resize(buf.find('\0') == std::string::npos ? buf.size() : buf.find('\0'));
      return buf;
    }
    default:
      FailRead(here, "must be an integer, a real number or a string");
  }
}

std::string ReadStringAttr(hid_t loc, const std::string& name, const Where& w) {
  ConfigValue v = ReadAttr(loc, name, w);
  if (auto* s = std::get_if<std::string>(&v)) return std::move(*s);
  FailRead({w.file, w.path + " attribute " + name}, "must be a string");
}

double ReadNumberAttr(hid_t loc, const std::string& name, const Where& w) {
  const ConfigValue v = ReadAttr(loc, name, w);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  FailRead({w.file, w.path + " attribute " + name}, "must be a number");
}

std::optional<double> ReadOptionalNumberAttr(hid_t loc, const std::string& name, const Where& w) {
  if (!AttrExists(loc, name)) return std::nullopt;
  return ReadNumberAttr(loc, name, w);
}

namespace {
herr_t CollectAttrName(hid_t /*loc*/, const char* name, const H5A_info_t* /*info*/, void* data) {
  static_cast<std::vector<std::string>*>(data)->emplace_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> AttrNames(hid_t loc, const Where& w) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Aiterate2(loc, H5_INDEX_NAME, H5_ITER_INC, &idx, CollectAttrName, &names) < 0)
    FailRead(w, "cannot list the attributes");
  return names;
}

std::vector<std::string> ChildNames(hid_t group, const Where& w) {
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) FailRead(w, "cannot list the group");
  const H5_index_t index = H5_INDEX_CRT_ORDER;
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    H5_index_t use = index;
    ssize_t len = H5Lget_name_by_idx(group, ".", use, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) {  // no creation-order index (file not written by us): by name
      H5Eclear2(H5E_DEFAULT);
      use = H5_INDEX_NAME;
      len = H5Lget_name_by_idx(group, ".", use, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    }
    if (len < 0) FailRead(w, "cannot list the group");
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    if (H5Lget_name_by_idx(group, ".", use, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT) <
        0)
      FailRead(w, "cannot list the group");
    name.resize(static_cast<std::size_t>(len));
    names.push_back(std::move(name));
  }
  return names;
}

Array ReadArray(hid_t loc, const std::string& name, const Where& w) {
  const Where here{w.file, Child(w, name)};
  if (!Exists(loc, name)) FailRead(here, "missing dataset");
  Handle ds(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) FailRead(here, "cannot open (not a dataset?)");
  Handle type(H5Dget_type(ds.get()), H5Tclose);
  if (!type.valid()) FailRead(here, "cannot read the type");
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) FailRead(here, "must hold numbers");
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  if (!space.valid()) FailRead(here, "cannot read the shape");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank != 1 && rank != 2) FailRead(here, "must be one- or two-dimensional");
  hsize_t dims[2] = {0, 1};
  if (H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0)
    FailRead(here, "cannot read the shape");
  Array a;
  a.rows = dims[0];
  a.cols = rank == 2 ? dims[1] : 1;
  // A corrupt header can claim absurd sizes: refuse before allocating.
  constexpr std::size_t kMaxValues = std::size_t{1} << 32;
  if (a.cols == 0 || a.rows > kMaxValues / a.cols) FailRead(here, "implausible shape");
  a.values.resize(a.rows * a.cols);
  if (!a.values.empty() &&
      H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.values.data()) < 0)
    FailRead(here, "cannot read the data (file truncated or corrupt?)");
  if (!AttrExists(ds.get(), "unit")) FailRead(here, "missing attribute unit");
  a.unit = ReadStringAttr(ds.get(), "unit", here);
  if (AttrExists(ds.get(), "source_unit"))
    a.source_unit = ReadStringAttr(ds.get(), "source_unit", here);
  return a;
}

}  // namespace impactfit::data::h5
