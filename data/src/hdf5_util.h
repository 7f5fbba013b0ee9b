// Private to data/src: thin RAII and error helpers over the HDF5 C API.
// HDF5's automatic error printing is switched off; every failure is turned
// into a C++ exception whose message names the file and the HDF5 path and
// ends with HDF5's own innermost error description.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "impactfit/data/dataset.h"

namespace impactfit::data::h5 {

// The serial HDF5 library is not thread-safe: every HDF5 call in data/ runs
// under this lock (the campaign runner writes from several threads).
std::recursive_mutex& Mutex();

// Turns the automatic error stack printing off (once per thread: HDF5
// keeps that setting per thread).
void SilenceErrorStack();

// HDF5's innermost error message of the current stack ("" if none), then
// clears the stack.
std::string TakeErrorMessage();

// An owned hid_t closed by the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { Reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      Reset();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports whether HDF5 accepted the close.
  bool Close() {
    if (id_ < 0) return true;
    const herr_t rc = closer_(id_);
    id_ = H5I_INVALID_HID;
    return rc >= 0;
  }
  void Reset() { Close(); }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Where an operation happens, for messages: "<file>: HDF5 path <path>".
struct Where {
  std::string file;
  std::string path;
  std::string Describe() const;
};

// Writing (failures throw std::runtime_error).
Handle CreateGroup(hid_t loc, const std::string& name, const Where& w);
void WriteAttr(hid_t loc, const std::string& name, const ConfigValue& value, const Where& w);
// A dataset of doubles with `rows` x `cols` (cols = 1: one-dimensional) and
// the attributes `unit` (and `source_unit` when non-empty) and, for other
// programs (NeXus, netCDF conventions), `units` (the same) and `long_name`.
void WriteArray(hid_t loc, const std::string& name, const std::vector<double>& values,
                std::size_t rows, std::size_t cols, const std::string& unit,
                const std::string& source_unit, const std::string& long_name, const Where& w);
// Makes the dataset `name` in `loc` a dimension scale (H5DS) named after itself.
void MakeDimensionScale(hid_t loc, const std::string& name, const Where& w);
// Attaches the dimension scale `scale` (a name in `loc` or an absolute path)
// to dimension `dim` of each of `datasets` (in `loc`).
void AttachDimensionScale(hid_t loc, const std::string& scale,
                          const std::vector<std::string>& datasets, unsigned dim, const Where& w);

// Reading (failures throw InputError).
bool Exists(hid_t loc, const std::string& name);
bool AttrExists(hid_t loc, const std::string& name);
Handle OpenGroup(hid_t loc, const std::string& name, const Where& w);
ConfigValue ReadAttr(hid_t loc, const std::string& name, const Where& w);
std::string ReadStringAttr(hid_t loc, const std::string& name, const Where& w);
double ReadNumberAttr(hid_t loc, const std::string& name, const Where& w);
std::optional<double> ReadOptionalNumberAttr(hid_t loc, const std::string& name, const Where& w);
std::vector<std::string> AttrNames(hid_t loc, const Where& w);
std::vector<std::string> ChildNames(hid_t group, const Where& w);  // creation order if tracked
struct Array {
  std::vector<double> values;
  std::size_t rows = 0, cols = 1;
  std::string unit, source_unit;
};
Array ReadArray(hid_t loc, const std::string& name, const Where& w);

}  // namespace impactfit::data::h5
