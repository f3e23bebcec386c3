#include "sphero/io/result_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "h5.hpp"
#include "sphero/core/error.hpp"
#include "sphero/io/atomic_file.hpp"
#include "sphero/io/config_text.hpp"

namespace sphero {
namespace {

using h5::attr_double;
using h5::attr_string;
using h5::Handle;
using H5Checker = h5::Checker;

void dataset_doubles(const H5Checker& ck, hid_t loc, const std::string& name,
                     const std::vector<double>& v) {
  const hsize_t n = v.size();
  Handle sp(ck(H5Screate_simple(1, &n, nullptr), "create a dataspace"), H5Sclose);
  Handle lcpl(ck(H5Pcreate(H5P_LINK_CREATE), "create a property list"), H5Pclose);
  ck(H5Pset_create_intermediate_group(lcpl, 1), "set intermediate groups");
  Handle d(ck(H5Dcreate2(loc, name.c_str(), H5T_NATIVE_DOUBLE, sp, lcpl, H5P_DEFAULT, H5P_DEFAULT),
              ("create dataset " + name).c_str()),
           H5Dclose);
  if (n)
    ck(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
       ("write dataset " + name).c_str());
}

void dataset_strings(const H5Checker& ck, hid_t loc, const std::string& name,
                     const std::vector<std::string>& v) {
  std::vector<const char*> p;
  for (const auto& s : v) p.push_back(s.c_str());
  const hsize_t n = v.size();
  Handle t(ck(H5Tcopy(H5T_C_S1), "copy a string type"), H5Tclose);
  ck(H5Tset_size(t, H5T_VARIABLE), "size a string type");
  Handle sp(ck(H5Screate_simple(1, &n, nullptr), "create a dataspace"), H5Sclose);
  Handle d(ck(H5Dcreate2(loc, name.c_str(), t, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
              ("create dataset " + name).c_str()),
           H5Dclose);
  if (n)
    ck(H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), ("write dataset " + name).c_str());
}

using h5::make_group;

}  // namespace

void write_task_result(const std::string& path, const TaskParams& params, const Provenance& prov,
                       const RunInfo& info, const SampleSeries& series, const Summary& summary,
                       const ArrayMap& measurements) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // The file is built in memory (HDF5's core driver, no backing store) and its image written by
  // AtomicFile like every file of ours. HDF5 itself never writes to the disk here: a write that
  // fails half-way (full disk) would leave an HDF5 file object that cannot be closed, which the
  // library then trips over at exit.
  const H5Checker ck{"result file '" + path + "'"};
  std::string image;
  {
    Handle fapl(ck(H5Pcreate(H5P_FILE_ACCESS), "create a property list"), H5Pclose);
    ck(H5Pset_fapl_core(fapl, 1 << 20, /*backing_store=*/0), "use the in-memory driver");
    Handle f(ck(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "create (in memory)"),
             H5Fclose);
    attr_string(ck, f, "format", "sphero-task-result");
    attr_double(ck, f, "format_version", 2);
    attr_string(ck, f, "code_version", prov.code_version);
    attr_string(ck, f, "version", prov.version);
    attr_string(ck, f, "compiler", prov.compiler);
    attr_string(ck, f, "build_type", prov.build_type);
    attr_string(ck, f, "build_flags", prov.build_flags);
    attr_string(ck, f, "isa", prov.isa);
    attr_string(ck, f, "units",
                "length 2 R_small = 1, energy k_e = 1, time t0 = 1 (k_d = 1); stresses in k_e/"
                "(2R_small)^2; strains dimensionless");
    {
      Handle g(make_group(ck, f, "parameters"), H5Gclose);
      for (const auto& [k, v] : params.to_map()) attr_double(ck, g, k, v[0]);
    }
    {
      Handle g(make_group(ck, f, "run"), H5Gclose);
      attr_double(ck, g, "steps", double(info.steps));
      attr_double(ck, g, "strain", info.strain);
      attr_double(ck, g, "samples", double(series.rows()));
      attr_double(ck, g, "list_builds", double(info.list_builds));
      attr_double(ck, g, "relax_steps", double(info.relax.steps));
      attr_double(ck, g, "relax_min_r_over_d", info.relax.min_r_over_d);
      attr_double(ck, g, "relax_reached", info.relax.reached ? 1 : 0);
      attr_double(ck, g, "wall_seconds", info.wall_seconds);
      attr_double(ck, g, "series_every", double(info.series_every));
      attr_string(ck, g, "status", info.status);
      if (!info.earlier_builds.empty()) attr_string(ck, g, "earlier_builds", info.earlier_builds);
    }
    {
      Handle g(make_group(ck, f, "series"), H5Gclose);
      attr_string(ck, g, "description",
                  "per-sample time series, every series_every-th sample; stress components in "
                  "the lab frame (x flow, y gradient)");
      const std::size_t every = std::size_t(std::max(1LL, info.series_every));
      for (const auto& name : series.names()) {
        const auto& col = series.column(name);
        std::vector<double> thin;
        for (std::size_t k = 0; k < col.size(); k += every) thin.push_back(col[k]);
        dataset_doubles(ck, g, name, thin);
      }
    }
    {
      Handle g(make_group(ck, f, "averages"), H5Gclose);
      attr_string(
          ck, g, "description",
          "value +- error (one standard deviation: the larger of blocking, with a "
          "jackknife over the same blocks for non-linear quantities, and Wolff's Gamma "
          "method); converged = 1: the error is trusted (n_eff >= the calibrated "
          "threshold, the two estimates agree, the run's 16 pieces scatter as the error says); "
          "tau_int, tau_int_error: integrated autocorrelation time in units of strain; "
          "n_eff: effective independent samples; strain_needed: sampled strain (after "
          "the transient) at which converged would be set");
      std::vector<std::string> names;
      std::vector<double> val, err, conv, n, bs, tau, dtau, neff, needed;
      for (const auto& [k, e] : summary) {
        names.push_back(k);
        val.push_back(e.value), err.push_back(e.error), conv.push_back(e.converged ? 1 : 0);
        n.push_back(double(e.samples)), bs.push_back(double(e.block_size));
        tau.push_back(e.tau_int), dtau.push_back(e.tau_int_error);
        neff.push_back(e.n_eff), needed.push_back(e.strain_needed);
      }
      dataset_strings(ck, g, "name", names);
      dataset_doubles(ck, g, "value", val);
      dataset_doubles(ck, g, "error", err);
      dataset_doubles(ck, g, "converged", conv);
      dataset_doubles(ck, g, "samples", n);
      dataset_doubles(ck, g, "block_size", bs);
      dataset_doubles(ck, g, "tau_int", tau);
      dataset_doubles(ck, g, "tau_int_error", dtau);
      dataset_doubles(ck, g, "n_eff", neff);
      dataset_doubles(ck, g, "strain_needed", needed);
    }
    {
      Handle g(make_group(ck, f, "measurements"), H5Gclose);
      for (const auto& [k, v] : measurements)
        if (k.rfind("series/", 0) != 0) dataset_doubles(ck, g, k, v);
    }
    ck(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush (in memory)");
    const ssize_t size = H5Fget_file_image(f, nullptr, 0);
    ck(hid_t(size), "get the size of the file image");
    image.resize(std::size_t(size));
    ck(hid_t(H5Fget_file_image(f, image.data(), image.size())), "get the file image");
  }
  atomic_write_file(path, image, "result file");
}

namespace {
herr_t collect_dataset(hid_t, const char* name, const H5L_info_t*, void* data) {
  auto* out = static_cast<std::vector<std::string>*>(data);
  out->push_back(name);
  return 0;
}
herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}
}  // namespace

ArrayMap read_result_group(const std::string& path, const std::string& group) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const H5Checker ck{"result file '" + path + "'"};
  Handle f(ck(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open"), H5Fclose);
  Handle g(ck(H5Gopen2(f, group.c_str(), H5P_DEFAULT), ("open group " + group).c_str()), H5Gclose);
  std::vector<std::string> names;
  ck(H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_dataset, &names), "list a group");
  ArrayMap out;
  for (const auto& n : names) {
    Handle d(H5Dopen2(g, n.c_str(), H5P_DEFAULT), H5Dclose);
    if (d < 0) continue;  // a subgroup
    Handle t(ck(H5Dget_type(d), "get a type"), H5Tclose);
    if (H5Tget_class(t) != H5T_FLOAT) continue;
    Handle sp(ck(H5Dget_space(d), "get a dataspace"), H5Sclose);
    const hssize_t count = H5Sget_simple_extent_npoints(sp);
    std::vector<double> v(std::size_t(std::max<hssize_t>(0, count)));
    if (!v.empty())
      ck(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
         ("read dataset " + n).c_str());
    out[n] = std::move(v);
  }
  return out;
}

ArrayMap read_result_attributes(const std::string& path, const std::string& group) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const H5Checker ck{"result file '" + path + "'"};
  Handle f(ck(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open"), H5Fclose);
  Handle g(ck(H5Oopen(f, group.c_str(), H5P_DEFAULT), ("open " + group).c_str()), H5Oclose);
  std::vector<std::string> names;
  ck(H5Aiterate2(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attr, &names), "list attributes");
  ArrayMap out;
  for (const auto& n : names) {
    Handle a(ck(H5Aopen(g, n.c_str(), H5P_DEFAULT), "open an attribute"), H5Aclose);
    Handle t(ck(H5Aget_type(a), "get a type"), H5Tclose);
    if (H5Tget_class(t) != H5T_FLOAT) continue;
    double v = 0;
    ck(H5Aread(a, H5T_NATIVE_DOUBLE, &v), "read an attribute");
    out[n] = {v};
  }
  return out;
}

std::vector<std::string> read_result_strings(const std::string& path, const std::string& dataset) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const H5Checker ck{"result file '" + path + "'"};
  Handle f(ck(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open"), H5Fclose);
  Handle d(ck(H5Dopen2(f, dataset.c_str(), H5P_DEFAULT), ("open dataset " + dataset).c_str()),
           H5Dclose);
  Handle sp(ck(H5Dget_space(d), "get a dataspace"), H5Sclose);
  Handle t(ck(H5Tcopy(H5T_C_S1), "copy a string type"), H5Tclose);
  ck(H5Tset_size(t, H5T_VARIABLE), "size a string type");
  std::vector<char*> v(std::size_t(std::max<hssize_t>(0, H5Sget_simple_extent_npoints(sp))),
                       nullptr);
  std::vector<std::string> out;
  if (v.empty()) return out;
  ck(H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), ("read dataset " + dataset).c_str());
  for (char* c : v) out.emplace_back(c ? c : "");
  H5Dvlen_reclaim(t, sp, H5P_DEFAULT, v.data());
  return out;
}

namespace {
herr_t collect_datasets(hid_t, const char* name, const H5O_info_t* info, void* data) {
  if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}
}  // namespace

TaskResult read_task_result(const std::string& path, const std::string& final_config) {
  const H5Checker ck{"result file '" + path + "'"};
  if (read_result_string_attribute(path, "/", "format") != "sphero-task-result")
    throw Error(ck.where + ": not a sphero task result (format attribute)");
  TaskResult r;
  r.params = TaskParams::from_map(read_result_attributes(path, "parameters"));
  Provenance& b = r.build;
  b.code_version = read_result_string_attribute(path, "/", "code_version");
  b.version = read_result_string_attribute(path, "/", "version");
  b.compiler = read_result_string_attribute(path, "/", "compiler");
  b.build_type = read_result_string_attribute(path, "/", "build_type");
  b.build_flags = read_result_string_attribute(path, "/", "build_flags");
  b.isa = read_result_string_attribute(path, "/", "isa");
  TaskOutput& o = r.output;
  const ArrayMap run = read_result_attributes(path, "run");
  const auto num = [&](const char* k) { return required(run, k, ck.where + " /run")[0]; };
  o.info.steps = (long long)num("steps");
  o.info.strain = num("strain");
  o.info.list_builds = (long long)num("list_builds");
  o.info.relax.steps = (long long)num("relax_steps");
  o.info.relax.min_r_over_d = num("relax_min_r_over_d");
  o.info.relax.reached = num("relax_reached") != 0;
  o.info.wall_seconds = num("wall_seconds");
  o.info.series_every = (long long)num("series_every");
  o.info.status = read_result_string_attribute(path, "run", "status");
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Handle f(ck(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open"), H5Fclose);
    Handle g(ck(H5Gopen2(f, "run", H5P_DEFAULT), "open group run"), H5Gclose);
    o.info.earlier_builds = h5::read_attr_string(ck, g, "earlier_builds");
  }
  const ArrayMap series = read_result_group(path, "series");
  std::vector<std::string> names = Sampler::columns();
  o.series = SampleSeries(names);
  const std::size_t rows = required(series, names[0], ck.where + " /series").size();
  for (std::size_t k = 0; k < rows; ++k) {
    std::vector<double> row;
    for (const std::string& n : names) {
      const std::vector<double>& c = required(series, n, ck.where + " /series");
      if (c.size() != rows) throw Error(ck.where + ": series column " + n + " has another length");
      row.push_back(c[k]);
    }
    o.series.append(row);
  }
  const std::vector<std::string> av = read_result_strings(path, "averages/name");
  const ArrayMap table = read_result_group(path, "averages");
  for (std::size_t k = 0; k < av.size(); ++k) {
    const auto col = [&](const char* c) {
      const std::vector<double>& v = required(table, c, ck.where + " /averages");
      if (v.size() != av.size()) throw Error(ck.where + ": averages/" + c + " has another length");
      return v[k];
    };
    // Columns of format version 2; a version-1 file has none of them: NaN (unknown).
    const auto optional = [&](const char* c) {
      const auto it = table.find(c);
      if (it == table.end()) return std::nan("");
      if (it->second.size() != av.size())
        throw Error(ck.where + ": averages/" + c + " has another length");
      return it->second[k];
    };
    Estimate& e = o.summary[av[k]];
    e = {col("value"), col("error"), col("converged") != 0, (long long)col("samples"),
         (long long)col("block_size")};
    e.tau_int = optional("tau_int");
    e.tau_int_error = optional("tau_int_error");
    e.n_eff = optional("n_eff");
    e.strain_needed = optional("strain_needed");
  }
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Handle f(ck(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open"), H5Fclose);
    Handle g(ck(H5Gopen2(f, "measurements", H5P_DEFAULT), "open group measurements"), H5Gclose);
    std::vector<std::string> names2;
    ck(H5Ovisit(g, H5_INDEX_NAME, H5_ITER_INC, collect_datasets, &names2), "list measurements");
    for (const std::string& n : names2) {
      Handle d(ck(H5Dopen2(g, n.c_str(), H5P_DEFAULT), "open measurements/" + n), H5Dclose);
      Handle sp(ck(H5Dget_space(d), "get a dataspace"), H5Sclose);
      std::vector<double> v(std::size_t(std::max<hssize_t>(0, H5Sget_simple_extent_npoints(sp))));
      if (!v.empty())
        ck(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
           "read measurements/" + n);
      o.measurements[n] = std::move(v);
    }
  }
  o.final_config = read_configuration(final_config);
  return r;
}

std::string read_result_string_attribute(const std::string& path, const std::string& group,
                                         const std::string& name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const H5Checker ck{"result file '" + path + "'"};
  Handle f(ck(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open"), H5Fclose);
  Handle g(ck(H5Oopen(f, group.c_str(), H5P_DEFAULT), "open " + group), H5Oclose);
  if (H5Aexists(g, name.c_str()) <= 0)
    throw Error(ck.where + ": HDF5 failed to open attribute " + name);
  return h5::read_attr_string(ck, g, name);
}

}  // namespace sphero
