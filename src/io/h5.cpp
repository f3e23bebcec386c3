#include "h5.hpp"

namespace sphero::h5 {

std::string read_attr_string(const Checker& ck, hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) return "";
  Handle a(ck(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "open attribute " + name), H5Aclose);
  Handle t(ck(H5Aget_type(a), "get the type of attribute " + name), H5Tclose);
  if (H5Tget_class(t) != H5T_STRING) throw Error(ck.where + ": attribute " + name + " is not text");
  if (H5Tis_variable_str(t) > 0) {
    char* v = nullptr;
    ck(H5Aread(a, t, &v), "read attribute " + name);
    std::string s = v ? v : "";
    H5free_memory(v);
    return s;
  }
  std::string s(H5Tget_size(t), '\0');
  ck(H5Aread(a, t, s.data()), "read attribute " + name);
  if (const auto z = s.find('\0'); z != std::string::npos) s.resize(z);
  return s;
}

}  // namespace sphero::h5
