#pragma once
// Small HDF5 helpers shared by the result file and the sweep archive (internal to the io layer):
// a checker that turns HDF5's negative return codes into an Error naming the file and the
// operation, an owning handle, and scalar attributes.
#include <hdf5.h>

#include <string>

#include "sphero/core/error.hpp"

namespace sphero::h5 {

// `where` starts every message: "result file 'r.h5'", "archive 'sweep.h5'".
struct Checker {
  std::string where;
  template <class Id>
  Id operator()(Id id, const std::string& what) const {
    if (id < 0) throw Error(where + ": HDF5 failed to " + what);
    return id;
  }
};

class Handle {
 public:
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), close_(closer) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      if (id_ >= 0) close_(id_);
      id_ = o.id_, close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  operator hid_t() const { return id_; }
  // Closes now and reports the status (a file's close writes its last metadata).
  herr_t close() {
    const herr_t r = id_ >= 0 ? close_(id_) : 0;
    id_ = -1;
    return r;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

inline void attr_double(const Checker& ck, hid_t obj, const std::string& name, double v) {
  Handle sp(ck(H5Screate(H5S_SCALAR), "create a dataspace"), H5Sclose);
  Handle a(ck(H5Acreate2(obj, name.c_str(), H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT),
              "create attribute " + name),
           H5Aclose);
  ck(H5Awrite(a, H5T_NATIVE_DOUBLE, &v), "write attribute " + name);
}

inline void attr_string(const Checker& ck, hid_t obj, const std::string& name,
                        const std::string& v) {
  Handle t(ck(H5Tcopy(H5T_C_S1), "copy a string type"), H5Tclose);
  ck(H5Tset_size(t, v.size() + 1), "size a string type");
  Handle sp(ck(H5Screate(H5S_SCALAR), "create a dataspace"), H5Sclose);
  Handle a(ck(H5Acreate2(obj, name.c_str(), t, sp, H5P_DEFAULT, H5P_DEFAULT),
              "create attribute " + name),
           H5Aclose);
  ck(H5Awrite(a, t, v.c_str()), "write attribute " + name);
}

inline hid_t make_group(const Checker& ck, hid_t loc, const std::string& name) {
  return ck(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            "create group " + name);
}

// A string attribute of any fixed length ("" if absent).
std::string read_attr_string(const Checker& ck, hid_t obj, const std::string& name);

}  // namespace sphero::h5
