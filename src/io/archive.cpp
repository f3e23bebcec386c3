#include "sphero/io/archive.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <set>

#include "h5.hpp"
#include "sphero/core/error.hpp"
#include "sphero/core/wall_clock.hpp"
#include "sphero/io/atomic_file.hpp"
#include "sphero/io/checkpoint.hpp"
#include "sphero/io/config_text.hpp"
#include "sphero/io/result_file.hpp"

namespace sphero {

const char* to_string(TaskState s) {
  switch (s) {
    case TaskState::Pending:
      return "pending";
    case TaskState::Running:
      return "running";
    case TaskState::Stopped:
      return "stopped";
    case TaskState::Finished:
      return "finished";
    case TaskState::Failed:
      return "failed";
  }
  return "?";
}

namespace {

using h5::Checker;
using h5::Handle;

constexpr const char* kFormat = "sphero-sweep-archive";
// The per-quantity f64 columns of /averages added in version 2, in Estimate's order.
constexpr const char* kAverageDoubles[] = {"tau_int", "tau_int_error", "n_eff", "strain_needed"};
constexpr std::size_t kKeyLength = 64, kMessageLength = 256, kNameLength = 64, kBuildsLength = 512;
constexpr const char* kStatusMeaning = "0 pending, 1 running, 2 stopped, 3 finished, 4 failed";
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Options that differ from task to task, not part of the shared model.
bool per_task(const std::string& k) {
  return k == "alpha" || k == "phi" || k == "gdot" || k == "seed" || k == "strain";
}

enum class Kind { F64, I64, I32, I8, Str };

// One row-indexed dataset: its path, element kind, row length (1: a column of the table) and the
// string length for Str.
struct Column {
  std::string path;
  Kind kind;
  std::size_t width = 1;
  std::size_t strlen = 0;
};

// Every row-indexed dataset of an archive of this spec, in a fixed order (the order is how all
// ranks open them, which must be the same everywhere).
std::vector<Column> columns_of(const ArchiveSpec& s) {
  std::vector<Column> c = {{"tasks/key", Kind::Str, 1, kKeyLength},
                           {"tasks/alpha", Kind::F64},
                           {"tasks/phi", Kind::F64},
                           {"tasks/gdot", Kind::F64},
                           {"tasks/strain", Kind::F64},
                           {"tasks/seed", Kind::I64},
                           {"tasks/total_steps", Kind::I64},
                           {"tasks/status", Kind::I32},
                           {"tasks/attempts", Kind::I64},
                           {"tasks/steps", Kind::I64},
                           {"tasks/samples", Kind::I64},
                           {"tasks/wall_seconds", Kind::F64},
                           {"tasks/ns_per_particle_step", Kind::F64},
                           {"tasks/updated", Kind::F64},
                           {"tasks/message", Kind::Str, 1, kMessageLength}};
  const std::size_t q = s.layout.averages.size();
  c.push_back({"averages/value", Kind::F64, q});
  c.push_back({"averages/error", Kind::F64, q});
  c.push_back({"averages/converged", Kind::I8, q});
  c.push_back({"averages/samples", Kind::I64, q});
  c.push_back({"averages/block_size", Kind::I64, q});
  for (const char* k : kAverageDoubles) c.push_back({std::string("averages/") + k, Kind::F64, q});
  for (const auto& [name, n] : s.layout.measurements)
    c.push_back({"measurements/" + name, Kind::F64, n});
  const std::size_t m = std::size_t(s.series_points);
  for (const std::string& col : s.layout.series) c.push_back({"series/" + col, Kind::F64, m});
  c.push_back({"series/length", Kind::I64});
  c.push_back({"series/stride", Kind::I64});
  const std::size_t n = std::size_t(s.model.N);
  c.push_back({"final/L", Kind::F64});
  c.push_back({"final/gamma", Kind::F64});
  for (const char* k : {"x", "y", "theta", "R", "A"})
    c.push_back({std::string("final/") + k, Kind::F64, n});
  c.push_back({"run/list_builds", Kind::I64});
  c.push_back({"run/relax_steps", Kind::I64});
  c.push_back({"run/relax_min_r_over_d", Kind::F64});
  c.push_back({"run/relax_reached", Kind::I8});
  c.push_back({"run/strain_done", Kind::F64});
  c.push_back({"run/earlier_builds", Kind::Str, 1, kBuildsLength});
  return c;
}

// The memory type of a kind (a fixed-length string type is made per use).
hid_t native(Kind k) {
  switch (k) {
    case Kind::F64:
      return H5T_NATIVE_DOUBLE;
    case Kind::I64:
      return H5T_NATIVE_INT64;
    case Kind::I32:
      return H5T_NATIVE_INT32;
    case Kind::I8:
      return H5T_NATIVE_INT8;
    case Kind::Str:
      break;
  }
  return -1;
}

Handle string_type(const Checker& ck, std::size_t n) {
  Handle t(ck(H5Tcopy(H5T_C_S1), "copy a string type"), H5Tclose);
  ck(H5Tset_size(t, n), "size a string type");
  ck(H5Tset_strpad(t, H5T_STR_NULLTERM), "pad a string type");
  return t;
}

// A fixed-length text field; refused when it does not fit (a key), cut with a mark (a message).
std::string fit(const std::string& s, std::size_t n, bool cut, const std::string& what) {
  if (s.size() < n) return s;
  if (!cut)
    throw Error(what + " '" + s + "' is longer than " + std::to_string(n - 1) + " characters");
  return s.substr(0, n - 4) + "...";
}

Handle file_access(const Checker& ck, MPI_Comm comm) {
  Handle fapl(ck(H5Pcreate(H5P_FILE_ACCESS), "create a property list"), H5Pclose);
  ck(H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL), "use the MPI-IO driver");
  return fapl;
}

// ---- rows ------------------------------------------------------------------------------------

// Selects rows first .. first + count - 1 of a [T] or [T, width] dataset.
Handle select_rows(const Checker& ck, hid_t ds, const Column& c, std::size_t first,
                   std::size_t count) {
  Handle space(ck(H5Dget_space(ds), "get the dataspace of " + c.path), H5Sclose);
  const hsize_t start[2] = {first, 0}, n[2] = {count, c.width};
  ck(H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, n, nullptr),
     "select rows of " + c.path);
  return space;
}

// One row range of a column between memory and the file; `write` picks the direction.
void transfer_rows(const Checker& ck, hid_t ds, const Column& c, std::size_t first,
                   std::size_t count, void* data, bool write) {
  Handle fs = select_rows(ck, ds, c, first, count);
  const hsize_t n[2] = {count, c.width};
  Handle ms(ck(H5Screate_simple(c.width > 1 ? 2 : 1, n, nullptr), "create a dataspace"), H5Sclose);
  Handle str_type = c.kind == Kind::Str ? string_type(ck, c.strlen) : Handle(-1, H5Tclose);
  const hid_t t = c.kind == Kind::Str ? hid_t(str_type) : native(c.kind);
  if (write)
    ck(H5Dwrite(ds, t, ms, fs, H5P_DEFAULT, data), "write " + c.path);
  else
    ck(H5Dread(ds, t, ms, fs, H5P_DEFAULT, data), "read " + c.path);
}

void write_rows(const Checker& ck, hid_t ds, const Column& c, std::size_t first, std::size_t count,
                const void* data) {
  // H5Dwrite takes a const buffer; the cast only shares the code path with reading.
  transfer_rows(ck, ds, c, first, count, const_cast<void*>(data), true);
}

void read_rows(const Checker& ck, hid_t ds, const Column& c, std::size_t first, std::size_t count,
               void* data) {
  transfer_rows(ck, ds, c, first, count, data, false);
}

std::size_t element_size(const Column& c) {
  switch (c.kind) {
    case Kind::F64:
    case Kind::I64:
      return 8;
    case Kind::I32:
      return 4;
    case Kind::I8:
      return 1;
    case Kind::Str:
      return c.strlen;
  }
  return 0;
}

// A text field as a null-terminated buffer of the column's length.
std::vector<char> text_field(const std::string& s, std::size_t n) {
  std::vector<char> b(n, '\0');
  std::memcpy(b.data(), s.data(), std::min(s.size(), n - 1));
  return b;
}
std::string text_of(const char* b, std::size_t n) {
  return std::string(b, strnlen(b, n));
}

// ---- creation --------------------------------------------------------------------------------

void create_dataset(const Checker& ck, hid_t file, const Column& c, std::size_t slots) {
  const hsize_t dims[2] = {slots, c.width};
  Handle space(ck(H5Screate_simple(c.width > 1 ? 2 : 1, dims, nullptr), "create a dataspace"),
               H5Sclose);
  Handle lcpl(ck(H5Pcreate(H5P_LINK_CREATE), "create a property list"), H5Pclose);
  ck(H5Pset_create_intermediate_group(lcpl, 1), "set intermediate groups");
  Handle dcpl(ck(H5Pcreate(H5P_DATASET_CREATE), "create a property list"), H5Pclose);
  // Allocated and filled now, so that later writes never change the file's metadata (nor ask
  // the file system for room).
  ck(H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY), "set the allocation time of " + c.path);
  ck(H5Pset_fill_time(dcpl, H5D_FILL_TIME_ALLOC), "set the fill time of " + c.path);
  const double nan = kNaN;
  const std::int64_t zero64 = c.path == "series/stride" ? -1 : 0;
  const std::int32_t zero32 = 0;
  const std::int8_t zero8 = 0;
  Handle str = string_type(ck, std::max<std::size_t>(1, c.strlen));
  hid_t type = c.kind == Kind::Str ? hid_t(str) : native(c.kind);
  const void* fill = c.kind == Kind::F64   ? static_cast<const void*>(&nan)
                     : c.kind == Kind::I64 ? static_cast<const void*>(&zero64)
                     : c.kind == Kind::I32 ? static_cast<const void*>(&zero32)
                                           : static_cast<const void*>(&zero8);
  if (c.kind != Kind::Str) ck(H5Pset_fill_value(dcpl, type, fill), "set the fill of " + c.path);
  Handle d(ck(H5Dcreate2(file, c.path.c_str(), type, space, lcpl, dcpl, H5P_DEFAULT),
              "create dataset " + c.path),
           H5Dclose);
  if (c.path == "tasks/status") h5::attr_string(ck, d, "meaning", kStatusMeaning);
}

void write_header(const Checker& ck, hid_t f, const ArchiveSpec& s) {
  const Provenance& p = s.build;
  h5::attr_string(ck, f, "format", kFormat);
  h5::attr_double(ck, f, "format_version", kArchiveFormatVersion);
  h5::attr_string(ck, f, "code_version", p.code_version);
  h5::attr_string(ck, f, "version", p.version);
  h5::attr_string(ck, f, "compiler", p.compiler);
  h5::attr_string(ck, f, "build_type", p.build_type);
  h5::attr_string(ck, f, "build_flags", p.build_flags);
  h5::attr_string(ck, f, "isa", p.isa);
  h5::attr_string(ck, f, "units",
                  "length 2 R_small = 1, energy k_e = 1, time t0 = 1 (k_d = 1); stresses in "
                  "k_e/(2R_small)^2; strains dimensionless; angles in degrees (averages) or "
                  "radians (histogram edges, configurations)");
  h5::attr_string(ck, f, "created", iso_utc_now());
  h5::attr_string(ck, f, "description",
                  "sphero sweep archive: one slot per (alpha, phi, gdot, seed) task, first index "
                  "of every dataset; see /tasks/status for which slots hold results");
  Handle g(h5::make_group(ck, f, "parameters"), H5Gclose);
  for (const auto& [k, v] : s.model.to_map())
    if (!per_task(k)) h5::attr_double(ck, g, k, v[0]);
  h5::attr_double(ck, g, "series_points", double(s.series_points));
}

// ---- reading the header ----------------------------------------------------------------------

std::vector<std::string> read_strings(const Checker& ck, hid_t f, const std::string& path,
                                      std::size_t len) {
  Handle d(ck(H5Dopen2(f, path.c_str(), H5P_DEFAULT), "open " + path), H5Dclose);
  Handle sp(ck(H5Dget_space(d), "get the dataspace of " + path), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(sp);
  std::vector<char> buf(std::size_t(std::max<hssize_t>(0, n)) * len);
  Handle t = string_type(ck, len);
  if (n > 0) ck(H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "read " + path);
  std::vector<std::string> out;
  for (hssize_t k = 0; k < n; ++k) out.push_back(text_of(buf.data() + std::size_t(k) * len, len));
  return out;
}

// Shape of a dataset: rows and row width.
std::pair<std::size_t, std::size_t> shape(const Checker& ck, hid_t f, const std::string& path) {
  Handle d(ck(H5Dopen2(f, path.c_str(), H5P_DEFAULT), "open " + path), H5Dclose);
  Handle sp(ck(H5Dget_space(d), "get the dataspace of " + path), H5Sclose);
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_ndims(sp);
  if (rank < 1 || rank > 2) throw Error(ck.where + ": " + path + " is not a table");
  H5Sget_simple_extent_dims(sp, dims, nullptr);
  return {std::size_t(dims[0]), rank == 2 ? std::size_t(dims[1]) : 1};
}

herr_t collect_names(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}
std::vector<std::string> group_names(const Checker& ck, hid_t f, const std::string& group) {
  Handle g(ck(H5Gopen2(f, group.c_str(), H5P_DEFAULT), "open group " + group), H5Gclose);
  std::vector<std::string> names;
  ck(H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_names, &names),
     "list group " + group);
  return names;
}
bool is_group(hid_t f, const std::string& path) {
  H5O_info_t info;
  if (H5Oget_info_by_name(f, path.c_str(), &info, H5P_DEFAULT) < 0) return false;
  return info.type == H5O_TYPE_GROUP;
}
// Datasets under a group, recursively, as paths relative to it ("contacts/P_all").
void datasets_under(const Checker& ck, hid_t f, const std::string& group, const std::string& rel,
                    std::vector<std::string>& out) {
  for (const std::string& n : group_names(ck, f, group)) {
    const std::string path = group + "/" + n, r = rel.empty() ? n : rel + "/" + n;
    if (is_group(f, path))
      datasets_under(ck, f, path, r, out);
    else
      out.push_back(r);
  }
}

ArchiveHeader read_header(const Checker& ck, hid_t f) {
  ArchiveHeader h;
  if (h5::read_attr_string(ck, f, "format") != kFormat)
    throw Error(ck.where + ": not a sphero sweep archive (its format attribute is not '" +
                std::string(kFormat) + "')");
  double version = 0;
  {
    Handle a(ck(H5Aopen(f, "format_version", H5P_DEFAULT), "open format_version"), H5Aclose);
    ck(H5Aread(a, H5T_NATIVE_DOUBLE, &version), "read format_version");
  }
  if (version == 1)
    throw Error(ck.where +
                ": archive format version 1 (written before the averages had tau_int, n_eff and "
                "the calibrated converged flag), this build reads version 2: finish or rebuild "
                "it with the build that made it, or run the sweep into a new archive (the "
                "Python analysis reads both)");
  if (version != kArchiveFormatVersion)
    throw Error(ck.where + ": archive format version " + to_text(version) +
                ", this build reads version " + std::to_string(kArchiveFormatVersion));
  ArchiveSpec& s = h.spec;
  s.build = {h5::read_attr_string(ck, f, "code_version"), h5::read_attr_string(ck, f, "version"),
             h5::read_attr_string(ck, f, "compiler"),     h5::read_attr_string(ck, f, "build_type"),
             h5::read_attr_string(ck, f, "build_flags"),  h5::read_attr_string(ck, f, "isa")};
  h.created = h5::read_attr_string(ck, f, "created");
  {
    Handle g(ck(H5Gopen2(f, "parameters", H5P_DEFAULT), "open group parameters"), H5Gclose);
    ArrayMap m = TaskParams{}.to_map();
    const auto get = [&](const std::string& k) {
      double v = 0;
      Handle a(ck(H5Aopen(g, k.c_str(), H5P_DEFAULT), "open parameter " + k), H5Aclose);
      ck(H5Aread(a, H5T_NATIVE_DOUBLE, &v), "read parameter " + k);
      return v;
    };
    for (auto& [k, v] : m)
      if (!per_task(k)) v = {get(k)};
    s.model = TaskParams::from_map(m);
    s.series_points = (long long)get("series_points");
  }
  s.layout.averages = read_strings(ck, f, "averages/name", kNameLength);
  s.layout.series.clear();
  for (const std::string& n : group_names(ck, f, "series"))
    if (n != "length" && n != "stride") s.layout.series.push_back(n);
  std::vector<std::string> meas;
  datasets_under(ck, f, "measurements", "", meas);
  for (const std::string& m : meas)
    s.layout.measurements.emplace_back(m, shape(ck, f, "measurements/" + m).second);
  // The series columns in the order of the layout the writer had (group listing is by name).
  const OutputLayout ref = output_layout(s.model);
  if (std::is_permutation(ref.series.begin(), ref.series.end(), s.layout.series.begin(),
                          s.layout.series.end()))
    s.layout.series = ref.series;

  // The task table.
  const std::size_t T = shape(ck, f, "tasks/key").first;
  const std::vector<std::string> keys = read_strings(ck, f, "tasks/key", kKeyLength);
  const std::vector<std::string> messages = read_strings(ck, f, "tasks/message", kMessageLength);
  const auto f64 = [&](const char* path) {
    std::vector<double> v(T);
    Handle d(ck(H5Dopen2(f, path, H5P_DEFAULT), std::string("open ") + path), H5Dclose);
    if (T)
      ck(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
         std::string("read ") + path);
    return v;
  };
  const auto i64 = [&](const char* path) {
    std::vector<long long> v(T);
    Handle d(ck(H5Dopen2(f, path, H5P_DEFAULT), std::string("open ") + path), H5Dclose);
    if (T)
      ck(H5Dread(d, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
         std::string("read ") + path);
    return v;
  };
  const auto alpha = f64("tasks/alpha"), phi = f64("tasks/phi"), gdot = f64("tasks/gdot"),
             strain = f64("tasks/strain"), wall = f64("tasks/wall_seconds"),
             ns = f64("tasks/ns_per_particle_step"), updated = f64("tasks/updated");
  const auto seed = i64("tasks/seed"), total = i64("tasks/total_steps"),
             status = i64("tasks/status"), attempts = i64("tasks/attempts"),
             steps = i64("tasks/steps"), samples = i64("tasks/samples");
  for (std::size_t k = 0; k < T; ++k) {
    ArchiveTask t;
    t.key = keys[k];
    t.alpha = alpha[k], t.phi = phi[k], t.gdot = gdot[k], t.strain = strain[k];
    t.seed = seed[k], t.total_steps = total[k];
    if (status[k] < 0 || status[k] > 4)
      throw Error(ck.where + ": task " + t.key + " has an unknown status " +
                  std::to_string(status[k]));
    t.state = TaskState(status[k]);
    t.attempts = attempts[k], t.steps = steps[k], t.samples = samples[k];
    t.wall_seconds = wall[k], t.ns_per_particle_step = ns[k], t.updated = updated[k];
    t.message = messages[k];
    h.tasks.push_back(t);
  }
  {
    Handle d(ck(H5Dopen2(f, "last_update", H5P_DEFAULT), "open last_update"), H5Dclose);
    ck(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &h.last_update),
       "read last_update");
  }
  return h;
}

// Opens for reading with the default driver, with a clear message for a file that is not HDF5.
Handle open_read(const Checker& ck, const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw Error(ck.where + ": cannot open: " + std::strerror(errno));
  if (H5Fis_hdf5(path.c_str()) <= 0) throw Error(ck.where + ": not an HDF5 file");
  return Handle(ck(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open"), H5Fclose);
}

}  // namespace

// ---- spec ------------------------------------------------------------------------------------

std::string ArchiveSpec::difference(const ArchiveSpec& o) const {
  const ArrayMap a = model.to_map(), b = o.model.to_map();
  for (const auto& [k, v] : b) {
    if (per_task(k)) continue;
    if (a.at(k) != v)
      return "-" + k + " is " + to_text(a.at(k)[0]) + " but the archive has " + to_text(v[0]);
  }
  if (series_points != o.series_points)
    return "-archive_series is " + std::to_string(series_points) + " but the archive has " +
           std::to_string(o.series_points);
  if (!(layout == o.layout))
    return "the output layout differs (another version of the measurements)";
  return {};
}

ArchiveTask archive_task(const std::string& key, const TaskParams& p) {
  ArchiveTask t;
  t.key = key;
  t.alpha = p.alpha, t.phi = p.phi, t.gdot = p.gdot, t.strain = p.strain;
  t.seed = (long long)p.seed;
  t.total_steps = p.total_steps();
  return t;
}

std::string task_result_path(const std::string& task_dir, const std::string& key) {
  return task_dir + "/" + key + ".h5";
}

// ---- create ----------------------------------------------------------------------------------

void create_archive(const std::string& path, const ArchiveSpec& spec,
                    const std::vector<ArchiveTask>& tasks) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const Checker ck{"archive '" + path + "'"};
  std::set<std::string> keys;
  for (const ArchiveTask& t : tasks) {
    fit(t.key, kKeyLength, false, ck.where + ": task key");
    if (!keys.insert(t.key).second) throw Error(ck.where + ": task " + t.key + " twice");
  }
  for (const std::string& n : spec.layout.averages) fit(n, kNameLength, false, "average name");
  const std::string tmp = temp_path(path);
  std::remove(tmp.c_str());
  {
    Handle fapl = file_access(ck, MPI_COMM_SELF);
    Handle f(ck(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "create " + tmp),
             H5Fclose);
    try {
      write_header(ck, f, spec);
      const std::vector<Column> cols = columns_of(spec);
      for (const Column& c : cols) create_dataset(ck, f, c, tasks.size());
      // What each group holds, for a reader without our code.
      const std::pair<const char*, const char*> groups[] = {
          {"tasks",
           "the task table, one row per slot: key and parameters, status (see its meaning), "
           "attempts, steps done, samples, wall seconds summed over attempts, measured ns per "
           "particle-step, last update (unix seconds), message of a failure or stop"},
          {"averages",
           "per task (rows) and quantity (columns, names in name): value +- error (one standard "
           "deviation: the larger of blocking (jackknife over blocks for non-linear quantities) "
           "and Wolff's Gamma method), converged (1: the error is trusted: enough effective "
           "samples, the two estimates agree, no drift), samples, block_size, tau_int and "
           "tau_int_error (integrated autocorrelation time, units of strain), n_eff (effective "
           "independent samples), strain_needed (sampled strain at which converged would be "
           "set); stresses in k_e/(2R_small)^2, angles theta_minus and theta2 in degrees"},
          {"measurements",
           "per task: the histogram-type results of a task result's /measurements (P(vartheta), "
           "R(vartheta), C_m, vartheta_m in radians, P_side, P(theta), S2, ...) with their bin "
           "edges and errors"},
          {"series",
           "per task: every stride-th sample of its time series (stress tensor parts in the lab "
           "frame, x flow, y gradient), length rows used, NaN beyond; the task's result file has "
           "every sample"},
          {"final",
           "per task: the final configuration, box L and Lees-Edwards gamma, centres x, y (y from "
           "the box centre), spine angle theta (radians, unwrapped), cap radius R, spine "
           "half-length A; units 2 R_small = 1"},
          {"run",
           "per task: neighbour-list builds, start-up relaxation steps, smallest r/d after it and "
           "whether it reached its target, total strain done, earlier builds (if any)"}};
      for (const auto& [g, text] : groups) {
        Handle h(ck(H5Gopen2(f, g, H5P_DEFAULT), std::string("open group ") + g), H5Gclose);
        h5::attr_string(ck, h, "description", text);
      }
      {  // names of the averages
        const hsize_t q = spec.layout.averages.size();
        Handle sp(ck(H5Screate_simple(1, &q, nullptr), "create a dataspace"), H5Sclose);
        Handle t = string_type(ck, kNameLength);
        Handle d(ck(H5Dcreate2(f, "averages/name", t, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                    "create averages/name"),
                 H5Dclose);
        std::vector<char> buf(q * kNameLength, '\0');
        for (std::size_t k = 0; k < q; ++k)
          std::memcpy(&buf[k * kNameLength], spec.layout.averages[k].data(),
                      spec.layout.averages[k].size());
        if (q) ck(H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "write averages/name");
      }
      {
        Handle sp(ck(H5Screate(H5S_SCALAR), "create a dataspace"), H5Sclose);
        Handle d(ck(H5Dcreate2(f, "last_update", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT),
                    "create last_update"),
                 H5Dclose);
        const double now = unix_seconds();
        ck(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &now),
           "write last_update");
        h5::attr_string(ck, d, "units", "seconds since 1970-01-01 UTC");
      }
      // The static columns of the task table, then the dynamic ones.
      const std::size_t T = tasks.size();
      std::vector<char> key(T * kKeyLength, '\0'), msg(T * kMessageLength, '\0');
      std::vector<double> alpha(T), phi(T), gdot(T), strain(T), wall(T), ns(T), upd(T);
      std::vector<std::int64_t> seed(T), total(T), attempts(T), steps(T), samples(T);
      std::vector<std::int32_t> status(T);
      for (std::size_t k = 0; k < T; ++k) {
        const ArchiveTask& t = tasks[k];
        std::memcpy(&key[k * kKeyLength], t.key.data(), t.key.size());
        const std::string m = fit(t.message, kMessageLength, true, "message");
        std::memcpy(&msg[k * kMessageLength], m.data(), m.size());
        alpha[k] = t.alpha, phi[k] = t.phi, gdot[k] = t.gdot, strain[k] = t.strain;
        wall[k] = t.wall_seconds, ns[k] = t.ns_per_particle_step, upd[k] = t.updated;
        seed[k] = t.seed, total[k] = t.total_steps, attempts[k] = t.attempts;
        steps[k] = t.steps, samples[k] = t.samples, status[k] = std::int32_t(t.state);
      }
      if (T) {
        const auto put = [&](const Column& c, const void* data) {
          Handle d(ck(H5Dopen2(f, c.path.c_str(), H5P_DEFAULT), "open " + c.path), H5Dclose);
          write_rows(ck, d, c, 0, T, data);
        };
        for (const Column& c : cols) {
          const std::string& p = c.path;
          if (p == "tasks/key") put(c, key.data());
          if (p == "tasks/message") put(c, msg.data());
          if (p == "tasks/alpha") put(c, alpha.data());
          if (p == "tasks/phi") put(c, phi.data());
          if (p == "tasks/gdot") put(c, gdot.data());
          if (p == "tasks/strain") put(c, strain.data());
          if (p == "tasks/wall_seconds") put(c, wall.data());
          if (p == "tasks/ns_per_particle_step") put(c, ns.data());
          if (p == "tasks/updated") put(c, upd.data());
          if (p == "tasks/seed") put(c, seed.data());
          if (p == "tasks/total_steps") put(c, total.data());
          if (p == "tasks/attempts") put(c, attempts.data());
          if (p == "tasks/steps") put(c, steps.data());
          if (p == "tasks/samples") put(c, samples.data());
          if (p == "tasks/status") put(c, status.data());
        }
      }
    } catch (const Error& e) {
      f.close();
      std::remove(tmp.c_str());
      throw IoError(e.what());
    }
    if (f.close() < 0) {
      std::remove(tmp.c_str());
      throw IoError(ck.where + ": HDF5 failed to close " + tmp);
    }
  }
  commit_temp_file(path, "archive", /*keep_previous=*/true);
}

// ---- read ------------------------------------------------------------------------------------

ArchiveHeader read_archive_header(const std::string& path) {
  const Checker ck{"archive '" + path + "'"};
  Handle f = open_read(ck, path);
  return read_header(ck, f);
}

TaskOutput read_archive_output(const std::string& path, std::size_t slot) {
  const Checker ck{"archive '" + path + "'"};
  Handle f = open_read(ck, path);
  const ArchiveHeader h = read_header(ck, f);
  if (slot >= h.tasks.size()) throw Error(ck.where + ": no slot " + std::to_string(slot));
  if (h.tasks[slot].state != TaskState::Finished)
    throw Error(ck.where + ": task " + h.tasks[slot].key + " is " + to_string(h.tasks[slot].state) +
                ", not finished");
  const std::vector<Column> cols = columns_of(h.spec);
  std::map<std::string, std::vector<double>> d;
  std::map<std::string, std::vector<std::int64_t>> i;
  std::map<std::string, std::string> s;
  for (const Column& c : cols) {
    Handle ds(ck(H5Dopen2(f, c.path.c_str(), H5P_DEFAULT), "open " + c.path), H5Dclose);
    if (c.kind == Kind::F64) {
      d[c.path].resize(c.width);
      read_rows(ck, ds, c, slot, 1, d[c.path].data());
    } else if (c.kind == Kind::Str) {
      std::vector<char> b(c.strlen);
      read_rows(ck, ds, c, slot, 1, b.data());
      s[c.path] = text_of(b.data(), c.strlen);
    } else {
      std::vector<std::int64_t> v(c.width);
      Handle fs = select_rows(ck, ds, c, slot, 1);
      const hsize_t n[2] = {1, c.width};
      Handle ms(ck(H5Screate_simple(c.width > 1 ? 2 : 1, n, nullptr), "create a dataspace"),
                H5Sclose);
      ck(H5Dread(ds, H5T_NATIVE_INT64, ms, fs, H5P_DEFAULT, v.data()), "read " + c.path);
      i[c.path] = v;
    }
  }
  TaskOutput out;
  const auto& names = h.spec.layout.averages;
  for (std::size_t q = 0; q < names.size(); ++q) {
    Estimate e;
    e.value = d["averages/value"][q];
    e.error = d["averages/error"][q];
    e.converged = i["averages/converged"][q] != 0;
    e.samples = i["averages/samples"][q];
    e.block_size = i["averages/block_size"][q];
    e.tau_int = d["averages/tau_int"][q];
    e.tau_int_error = d["averages/tau_int_error"][q];
    e.n_eff = d["averages/n_eff"][q];
    e.strain_needed = d["averages/strain_needed"][q];
    out.summary[names[q]] = e;
  }
  for (const auto& [name, n] : h.spec.layout.measurements)
    out.measurements[name] = d["measurements/" + name];
  const std::size_t len = std::size_t(i["series/length"][0]);
  out.series = SampleSeries(h.spec.layout.series);
  for (std::size_t r = 0; r < len; ++r) {
    std::vector<double> row;
    for (const std::string& col : h.spec.layout.series) row.push_back(d["series/" + col][r]);
    out.series.append(row);
  }
  Configuration& c = out.final_config;
  c.box.L = d["final/L"][0];
  c.box.gamma = d["final/gamma"][0];
  c.x = d["final/x"], c.y = d["final/y"], c.theta = d["final/theta"];
  c.R = d["final/R"], c.A = d["final/A"];
  c.ux.resize(c.x.size()), c.uy.resize(c.x.size());
  for (std::size_t k = 0; k < c.x.size(); ++k) c.set_angle(k, c.theta[k]);
  out.info.steps = h.tasks[slot].steps;
  out.info.strain = d["run/strain_done"][0];
  out.info.list_builds = i["run/list_builds"][0];
  out.info.relax.steps = i["run/relax_steps"][0];
  out.info.relax.min_r_over_d = d["run/relax_min_r_over_d"][0];
  out.info.relax.reached = i["run/relax_reached"][0] != 0;
  out.info.wall_seconds = h.tasks[slot].wall_seconds;
  out.info.series_every = i["series/stride"][0];
  out.info.earlier_builds = s["run/earlier_builds"];
  return out;
}

std::map<std::string, std::vector<double>> read_archive_numbers(const std::string& path) {
  const Checker ck{"archive '" + path + "'"};
  Handle f = open_read(ck, path);
  const ArchiveHeader h = read_header(ck, f);
  std::map<std::string, std::vector<double>> out;
  const std::size_t T = h.tasks.size();
  for (const Column& c : columns_of(h.spec)) {
    Handle ds(ck(H5Dopen2(f, c.path.c_str(), H5P_DEFAULT), "open " + c.path), H5Dclose);
    std::vector<double>& v = out[c.path];
    if (c.kind == Kind::Str) {
      // Strings as their bytes, so that equal texts compare equal.
      std::vector<char> b(T * c.strlen);
      if (T) read_rows(ck, ds, c, 0, T, b.data());
      v.assign(b.begin(), b.end());
    } else {
      v.resize(T * c.width);
      if (T)
        ck(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
           "read " + c.path);
    }
  }
  return out;
}

// ---- the writer ------------------------------------------------------------------------------

struct ArchiveWriter::Impl {
  explicit Impl(std::string where) : ck{std::move(where)} {}
  Checker ck;
  Handle file{-1, H5Fclose};
  std::vector<Column> cols;
  std::map<std::string, std::size_t> index;
  std::vector<Handle> ds;
  Handle last_update{-1, H5Dclose};

  hid_t at(const std::string& path) const { return ds[index.at(path)]; }
  const Column& col(const std::string& path) const { return cols[index.at(path)]; }
  void put(std::size_t slot, const std::string& path, const void* data) {
    write_rows(ck, at(path), col(path), slot, 1, data);
  }
};

ArchiveWriter::ArchiveWriter(const std::string& path, MPI_Comm comm)
    : impl_(std::make_unique<Impl>("archive '" + path + "'")), path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Impl& m = *impl_;
  {
    Handle fapl = file_access(m.ck, comm);
    m.file = Handle(m.ck(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl), "open for writing"), H5Fclose);
  }
  header_ = read_header(m.ck, m.file);
  m.cols = columns_of(header_.spec);
  for (std::size_t k = 0; k < m.cols.size(); ++k) {
    m.index[m.cols[k].path] = k;
    m.ds.emplace_back(
        m.ck(H5Dopen2(m.file, m.cols[k].path.c_str(), H5P_DEFAULT), "open " + m.cols[k].path),
        H5Dclose);
  }
  m.last_update =
      Handle(m.ck(H5Dopen2(m.file, "last_update", H5P_DEFAULT), "open last_update"), H5Dclose);
}

ArchiveWriter::~ArchiveWriter() {
  if (impl_) {
    try {
      close();
    } catch (const Error&) {
      // A close that fails in a destructor has nowhere to report to; close() reports it.
    }
  }
}

void ArchiveWriter::close() {
  if (!impl_) return;
  Impl& m = *impl_;
  m.last_update.close();
  m.ds.clear();
  const herr_t r = m.file.close();
  impl_.reset();
  if (r < 0) throw IoError("archive '" + path_ + "': HDF5 failed to close it");
}

void ArchiveWriter::write_task(std::size_t slot, const ArchiveTask& t) {
  Impl& m = *impl_;
  if (slot >= slots()) throw Error(m.ck.where + ": no slot " + std::to_string(slot));
  try {
    const std::int32_t status = std::int32_t(t.state);
    const std::int64_t attempts = t.attempts, steps = t.steps, samples = t.samples;
    m.put(slot, "tasks/status", &status);
    m.put(slot, "tasks/attempts", &attempts);
    m.put(slot, "tasks/steps", &steps);
    m.put(slot, "tasks/samples", &samples);
    m.put(slot, "tasks/wall_seconds", &t.wall_seconds);
    m.put(slot, "tasks/ns_per_particle_step", &t.ns_per_particle_step);
    m.put(slot, "tasks/updated", &t.updated);
    m.put(slot, "tasks/message",
          text_field(fit(t.message, kMessageLength, true, ""), kMessageLength).data());
  } catch (const IoError&) {
    throw;
  } catch (const Error& e) {
    throw IoError(e.what());
  }
  header_.tasks[slot] = t;
}

void ArchiveWriter::write_output(std::size_t slot, const TaskOutput& out) {
  Impl& m = *impl_;
  const ArchiveSpec& s = header_.spec;
  const std::string at = m.ck.where + ", task " + header_.tasks.at(slot).key + ": ";
  // Check everything before the first write.
  for (const auto& [name, n] : s.layout.measurements) {
    const auto it = out.measurements.find(name);
    if (it == out.measurements.end() || it->second.size() != n)
      throw Error(at + "the measurement '" + name + "' does not have the archive's layout");
  }
  if (out.series.names() != s.layout.series)
    throw Error(at + "the series columns differ from the archive's");
  if ((long long)out.final_config.size() != s.model.N)
    throw Error(at + "the final configuration has " + std::to_string(out.final_config.size()) +
                " particles, the archive " + std::to_string(s.model.N));
  try {
    const std::size_t q = s.layout.averages.size();
    std::vector<double> value(q, kNaN), error(q, kNaN);
    std::vector<std::int8_t> conv(q, 0);
    std::vector<std::int64_t> samples(q, 0), block(q, 0);
    std::vector<double> tau(q, kNaN), dtau(q, kNaN), neff(q, kNaN), needed(q, kNaN);
    for (std::size_t k = 0; k < q; ++k) {
      const auto it = out.summary.find(s.layout.averages[k]);
      if (it == out.summary.end()) continue;
      value[k] = it->second.value, error[k] = it->second.error;
      conv[k] = it->second.converged ? 1 : 0;
      samples[k] = it->second.samples, block[k] = it->second.block_size;
      tau[k] = it->second.tau_int, dtau[k] = it->second.tau_int_error;
      neff[k] = it->second.n_eff, needed[k] = it->second.strain_needed;
    }
    m.put(slot, "averages/value", value.data());
    m.put(slot, "averages/error", error.data());
    m.put(slot, "averages/converged", conv.data());
    m.put(slot, "averages/samples", samples.data());
    m.put(slot, "averages/block_size", block.data());
    m.put(slot, "averages/tau_int", tau.data());
    m.put(slot, "averages/tau_int_error", dtau.data());
    m.put(slot, "averages/n_eff", neff.data());
    m.put(slot, "averages/strain_needed", needed.data());
    for (const auto& [name, n] : s.layout.measurements)
      m.put(slot, "measurements/" + name, out.measurements.at(name).data());
    // Every stride-th sample, the fewest strides that fit in M points.
    const std::size_t rows = out.series.rows(), M = std::size_t(s.series_points);
    const std::size_t stride = M == 0 ? 0 : std::max<std::size_t>(1, (rows + M - 1) / M);
    const std::size_t len = stride == 0 ? 0 : (rows + stride - 1) / stride;
    std::vector<double> thin(M, kNaN);
    for (const std::string& col : s.layout.series) {
      const std::vector<double>& v = out.series.column(col);
      for (std::size_t r = 0; r < len; ++r) thin[r] = v[r * stride];
      if (M) m.put(slot, "series/" + col, thin.data());
    }
    const std::int64_t length = std::int64_t(len), stride64 = std::int64_t(stride);
    m.put(slot, "series/length", &length);
    m.put(slot, "series/stride", &stride64);
    const Configuration& c = out.final_config;
    m.put(slot, "final/L", &c.box.L);
    m.put(slot, "final/gamma", &c.box.gamma);
    m.put(slot, "final/x", c.x.data());
    m.put(slot, "final/y", c.y.data());
    m.put(slot, "final/theta", c.theta.data());
    m.put(slot, "final/R", c.R.data());
    m.put(slot, "final/A", c.A.data());
    const std::int64_t builds = out.info.list_builds, relax = out.info.relax.steps;
    const std::int8_t reached = out.info.relax.reached ? 1 : 0;
    m.put(slot, "run/list_builds", &builds);
    m.put(slot, "run/relax_steps", &relax);
    m.put(slot, "run/relax_min_r_over_d", &out.info.relax.min_r_over_d);
    m.put(slot, "run/relax_reached", &reached);
    m.put(slot, "run/strain_done", &out.info.strain);
    m.put(slot, "run/earlier_builds",
          text_field(fit(out.info.earlier_builds, kBuildsLength, true, ""), kBuildsLength).data());
  } catch (const IoError&) {
    throw;
  } catch (const Error& e) {
    throw IoError(e.what());
  }
}

void ArchiveWriter::copy_slots_from(const std::string& src, std::size_t first) {
  Impl& m = *impl_;
  const Checker sck{"archive '" + src + "'"};
  Handle f = open_read(sck, src);
  const ArchiveHeader h = read_header(sck, f);
  const std::string diff = header_.spec.difference(h.spec);
  if (!diff.empty()) throw Error(sck.where + ": cannot be copied into '" + path_ + "': " + diff);
  const std::size_t count = h.tasks.size();
  if (first + count > slots())
    throw Error(m.ck.where + ": no room for the " + std::to_string(count) + " slots of '" + src +
                "'");
  if (count == 0) return;
  for (const Column& c : m.cols) {
    std::vector<char> buf(count * c.width * element_size(c));
    Handle ds(sck(H5Dopen2(f, c.path.c_str(), H5P_DEFAULT), "open " + c.path), H5Dclose);
    read_rows(sck, ds, c, 0, count, buf.data());
    write_rows(m.ck, m.at(c.path), c, first, count, buf.data());
  }
  for (std::size_t k = 0; k < count; ++k) header_.tasks[first + k] = h.tasks[k];
}

void ArchiveWriter::touch(double unix_seconds) {
  Impl& m = *impl_;
  m.ck(H5Dwrite(m.last_update, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &unix_seconds),
       "write last_update");
  header_.last_update = unix_seconds;
}

// ---- rebuild ---------------------------------------------------------------------------------

std::size_t rebuild_archive(const std::string& path, const std::string& task_dir,
                            const ArchiveSpec& spec, const std::vector<ArchiveTask>& planned) {
  namespace fs = std::filesystem;
  struct Found {
    ArchiveTask row;
    std::string result;
  };
  std::map<std::string, Found> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(task_dir, ec)) {
    const std::string name = e.path().filename().string();
    const auto ends = [&](const std::string& s) {
      return name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
    };
    std::string key;
    if (ends(".h5.chk")) key = name.substr(0, name.size() - 7);
    if (ends(".h5")) key = name.substr(0, name.size() - 3);
    if (key.empty() || found.count(key)) continue;
    const std::string result = task_result_path(task_dir, key);
    const std::string chk = result + ".chk";
    std::optional<Checkpoint> ck;
    if (!fs::exists(chk) && !fs::exists(previous_path(chk))) continue;  // not a sweep task's
    try {
      ck = find_checkpoint(chk);
    } catch (const Error&) {
      // Unreadable: a planned task is kept as stopped, so that its session reports the damage
      // (and the task fails with that message); anything else is left out.
      for (const ArchiveTask& t : planned)
        if (t.key == key) {
          Found f;
          f.row = t;
          f.row.state = TaskState::Stopped;
          found[key] = f;
        }
      continue;
    }
    if (!ck) continue;
    Found f;
    f.row = archive_task(key, ck->params);
    f.row.steps = ck->state.dyn.step;
    f.row.state = TaskState::Stopped;
    if (ck->state.dyn.step >= ck->params.total_steps() && fs::exists(result) &&
        fs::exists(result + ".final.txt")) {
      f.row.state = TaskState::Finished;
      f.result = result;
    }
    found[key] = f;
  }
  if (ec) throw Error("task folder '" + task_dir + "': " + ec.message());
  std::vector<ArchiveTask> rows;
  std::set<std::string> seen;
  for (const ArchiveTask& t : planned) {
    const auto it = found.find(t.key);
    rows.push_back(it == found.end() ? t : it->second.row);
    seen.insert(t.key);
  }
  for (const auto& [key, f] : found)
    if (!seen.count(key)) rows.push_back(f.row);
  create_archive(path, spec, rows);
  ArchiveWriter w(path, MPI_COMM_SELF);
  std::size_t filled = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto it = found.find(rows[k].key);
    if (it == found.end() || it->second.result.empty()) continue;
    const TaskResult r = read_task_result(it->second.result, it->second.result + ".final.txt");
    w.write_output(k, r.output);
    ArchiveTask t = rows[k];
    t.samples = (long long)r.output.series.rows();
    t.wall_seconds = r.output.info.wall_seconds;
    t.updated = unix_seconds();
    w.write_task(k, t);
    ++filled;
  }
  w.touch(unix_seconds());
  w.close();
  return filled;
}

void merge_archives(const std::string& out, const std::vector<std::string>& inputs,
                    bool accept_other_build) {
  namespace fs = std::filesystem;
  if (inputs.empty()) throw Error("merge: no input archives");
  std::vector<ArchiveHeader> h;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (fs::exists(out) && fs::equivalent(out, in, ec))
      throw Error("merge: the output '" + out + "' is one of the inputs");
    h.push_back(read_archive_header(in));
  }
  std::map<std::string, std::string> owner;
  std::vector<ArchiveTask> rows;
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const std::string at = "archive '" + inputs[k] + "'";
    if (k > 0) {
      const std::string diff = h[k].spec.difference(h[0].spec);
      if (!diff.empty()) throw Error(at + " cannot be merged with '" + inputs[0] + "': " + diff);
      const std::string other = build_difference(h[k].spec.build, h[0].spec.build);
      if (!other.empty() && !accept_other_build)
        throw Error(at + " was created by another build than '" + inputs[0] + "' (" + other +
                    "): results are bit-for-bit reproducible only within one build; "
                    "--accept-other-build merges them anyway");
    }
    for (const ArchiveTask& t : h[k].tasks) {
      const auto [it, fresh] = owner.emplace(t.key, inputs[k]);
      if (!fresh)
        throw Error("merge: task " + t.key + " is in both '" + it->second + "' and '" + inputs[k] +
                    "'");
      rows.push_back(t);
    }
  }
  create_archive(out, h[0].spec, rows);
  ArchiveWriter w(out, MPI_COMM_SELF);
  std::size_t first = 0;
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    w.copy_slots_from(inputs[k], first);
    first += h[k].tasks.size();
  }
  w.touch(unix_seconds());
  w.close();
}

}  // namespace sphero
