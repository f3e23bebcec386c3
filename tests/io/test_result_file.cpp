// The HDF5 result file: a hand-made series, summary and measurements written and read back bit
// for bit (with the documented layout: root provenance, /parameters, /run, /series thinned by
// series_every, /averages as a table, /measurements without the series' state); the atomic write
// (no .tmp left behind, an old file replaced whole or not at all); errors that name the file.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "sphero/core/error.hpp"
#include "sphero/io/config_text.hpp"
#include "sphero/io/result_file.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

namespace fs = std::filesystem;

class ResultFile : public test::TempDirTest {
 protected:
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    return out;
  }
};

using test::error_of;

using test::expect_bits;

// A small hand-made result.
struct Result {
  TaskParams params;
  Provenance prov;
  RunInfo info;
  SampleSeries series{{"strain", "pxy_el", "z"}};
  Summary summary;
  ArrayMap measurements;

  Result() {
    params.N = 64;
    params.alpha = 1.25;
    params.phi = 0.8125;
    params.seed = 123456789012345ULL;
    prov = {"abc1234-dirty", "9.8.7", "GNU 99", "Release", "-O3 -ffp-contract=off", "x86-64 avx2"};
    info.steps = 5000;
    info.strain = 1.0000000000000002;
    info.list_builds = 29;
    info.relax.steps = 313;
    info.relax.min_r_over_d = 0.5000000000000001;
    info.relax.reached = true;
    info.wall_seconds = 0.125;
    const double special[7] = {-0.0,
                               std::numeric_limits<double>::denorm_min(),
                               std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity(),
                               0.1,
                               1e300,
                               -2.5};
    for (int k = 0; k < 7; ++k) series.append({0.2 + 0.02 * k, special[k], 4.0 + 1.0 / (k + 3)});
    summary["p"] = {0.0106938, 0.0004, false, 40, 4};
    summary["mean/z"] = {3.5, std::numeric_limits<double>::quiet_NaN(), true, 39, 8};
    summary["sigma"] = {1.0 / 3.0, 1e-17, true, 40, 5, 0.125, 1e-3, 321.5, 17.25};
    summary["p"].tau_int = 2.5, summary["p"].n_eff = 8, summary["p"].strain_needed = 1e300;
    measurements["contacts/P_all"] = {0.5, 0.25, 0.25};
    measurements["contacts/edges"] = {0, 1, 2, 3};
    measurements["top"] = {42};
    measurements["empty"] = {};
    measurements["series/strain"] = {9, 9};  // the sampler's state of the series: not written
  }
  void write(const std::string& path) const {
    write_task_result(path, params, prov, info, series, summary, measurements);
  }
};

// The names of /averages (strings, which read_result_group leaves out).
std::vector<std::string> average_names(const std::string& path) {
  return read_result_strings(path, "averages/name");
}

bool link_exists(const std::string& path, const std::string& link) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return false;
  const bool yes = H5Lexists(f, link.c_str(), H5P_DEFAULT) > 0;
  H5Fclose(f);
  return yes;
}

TEST_F(ResultFile, RoundTripIsBitExact) {
  const Result r;
  const std::string path = file("r.h5");
  r.write(path);

  // Root: provenance and units.
  EXPECT_EQ(read_result_string_attribute(path, "/", "format"), "sphero-task-result");
  EXPECT_EQ(read_result_string_attribute(path, "/", "code_version"), r.prov.code_version);
  EXPECT_EQ(read_result_string_attribute(path, "/", "version"), r.prov.version);
  EXPECT_EQ(read_result_string_attribute(path, "/", "compiler"), r.prov.compiler);
  EXPECT_EQ(read_result_string_attribute(path, "/", "build_type"), r.prov.build_type);
  EXPECT_EQ(read_result_string_attribute(path, "/", "build_flags"), r.prov.build_flags);
  EXPECT_EQ(read_result_string_attribute(path, "/", "isa"), r.prov.isa);
  EXPECT_FALSE(read_result_string_attribute(path, "/", "units").empty());
  const ArrayMap root = read_result_attributes(path, "/");
  ASSERT_EQ(root.size(), 1u) << "only format_version is numeric";
  EXPECT_EQ(root.at("format_version"), std::vector<double>{2});

  // Every parameter, bit for bit (the seed below 2^53 is exact as a double).
  const ArrayMap params = read_result_attributes(path, "parameters");
  const ArrayMap want = r.params.to_map();
  ASSERT_EQ(params.size(), want.size());
  for (const auto& [k, v] : want) {
    ASSERT_EQ(params.count(k), 1u) << k;
    expect_bits(params.at(k), v, "parameter " + k);
  }
  EXPECT_EQ(TaskParams::from_map(params).model_difference(r.params), "");

  const ArrayMap run = read_result_attributes(path, "run");
  const ArrayMap want_run = {
      {"steps", {5000}},      {"strain", {r.info.strain}},
      {"samples", {7}},       {"list_builds", {29}},
      {"relax_steps", {313}}, {"relax_min_r_over_d", {r.info.relax.min_r_over_d}},
      {"relax_reached", {1}}, {"wall_seconds", {0.125}},
      {"series_every", {1}}};
  ASSERT_EQ(run.size(), want_run.size());
  for (const auto& [k, v] : want_run) {
    ASSERT_EQ(run.count(k), 1u) << k;
    expect_bits(run.at(k), v, "run " + k);
  }
  EXPECT_EQ(read_result_string_attribute(path, "run", "status"), "finished");

  // The series, every value bit for bit (-0, a denormal, NaN and infinity included).
  const ArrayMap series = read_result_group(path, "series");
  ASSERT_EQ(series.size(), 3u);
  for (const std::string& name : r.series.names())
    expect_bits(series.at(name), r.series.column(name), "series " + name);

  // The averages as a table in the summary's (name) order.
  const std::vector<std::string> names = average_names(path);
  ASSERT_EQ(names, (std::vector<std::string>{"mean/z", "p", "sigma"}));
  const ArrayMap av = read_result_group(path, "averages");
  // value, error, converged, samples, block_size, tau_int, tau_int_error, n_eff, strain_needed
  ASSERT_EQ(av.size(), 9u);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Estimate& e = r.summary.at(names[i]);
    expect_bits({av.at("value")[i], av.at("error")[i]}, {e.value, e.error}, names[i]);
    expect_bits({av.at("tau_int")[i], av.at("tau_int_error")[i], av.at("n_eff")[i],
                 av.at("strain_needed")[i]},
                {e.tau_int, e.tau_int_error, e.n_eff, e.strain_needed}, names[i]);
    EXPECT_EQ(av.at("converged")[i], e.converged ? 1 : 0) << names[i];
    EXPECT_EQ(av.at("samples")[i], double(e.samples)) << names[i];
    EXPECT_EQ(av.at("block_size")[i], double(e.block_size)) << names[i];
  }

  // Measurements: "contacts/x" lands in the subgroup contacts; the series' state is left out.
  const ArrayMap m = read_result_group(path, "measurements");
  ASSERT_EQ(m.size(), 2u);
  expect_bits(m.at("top"), {42}, "top");
  EXPECT_TRUE(m.at("empty").empty());
  const ArrayMap mc = read_result_group(path, "measurements/contacts");
  ASSERT_EQ(mc.size(), 2u);
  expect_bits(mc.at("P_all"), r.measurements.at("contacts/P_all"), "P_all");
  expect_bits(mc.at("edges"), r.measurements.at("contacts/edges"), "edges");
  EXPECT_TRUE(link_exists(path, "measurements/contacts"));
  EXPECT_FALSE(link_exists(path, "measurements/series"));
}

// A format-1 file (before tau_int, n_eff, strain_needed) reads back with NaN in those.
TEST_F(ResultFile, AVersionOneFileReadsWithoutTheNewColumns) {
  Result r;
  r.series = SampleSeries(Sampler::columns());  // read_task_result wants every column
  for (int k = 0; k < 3; ++k) r.series.append(std::vector<double>(r.series.names().size(), k));
  const std::string path = file("r.h5");
  r.write(path);
  Configuration c;
  c.box.L = 3;
  c.resize(1);
  c.R[0] = 0.5;
  c.set_angle(0, 0.0);
  write_configuration(file("r.final.txt"), c);
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    for (const char* k : {"tau_int", "tau_int_error", "n_eff", "strain_needed"})
      ASSERT_GE(H5Ldelete(f, (std::string("averages/") + k).c_str(), H5P_DEFAULT), 0);
    const double one = 1;
    const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &one);
    H5Aclose(a);
    H5Fclose(f);
  }
  const TaskResult back = read_task_result(path, file("r.final.txt"));
  ASSERT_EQ(back.output.summary.size(), 3u);
  for (const auto& [k, e] : r.summary) {
    const Estimate& b = back.output.summary.at(k);
    expect_bits({b.value, b.error}, {e.value, e.error}, k);
    EXPECT_EQ(b.converged, e.converged) << k;
    EXPECT_TRUE(std::isnan(b.tau_int) && std::isnan(b.n_eff) && std::isnan(b.strain_needed) &&
                std::isnan(b.tau_int_error))
        << k;
  }
}

TEST_F(ResultFile, SeriesEveryKeepsEveryKthSampleAndCountsThemAll) {
  Result r;
  r.info.series_every = 3;
  const std::string path = file("r.h5");
  r.write(path);
  const ArrayMap series = read_result_group(path, "series");
  for (const std::string& name : r.series.names()) {
    const std::vector<double>& col = r.series.column(name);
    expect_bits(series.at(name), {col[0], col[3], col[6]}, name);
  }
  const ArrayMap run = read_result_attributes(path, "run");
  EXPECT_EQ(run.at("samples")[0], 7);
  EXPECT_EQ(run.at("series_every")[0], 3);
}

TEST_F(ResultFile, WriteIsAtomicAndReplacesAnOldFile) {
  Result r;
  const std::string path = file("r.h5");
  r.write(path);
  EXPECT_EQ(files(), std::vector<std::string>{"r.h5"}) << "no .tmp left behind";
  r.summary["p"].value = 2.5;
  r.info.steps = 6000;
  r.write(path);
  EXPECT_EQ(files(), std::vector<std::string>{"r.h5"});
  EXPECT_EQ(read_result_attributes(path, "run").at("steps")[0], 6000);
  EXPECT_EQ(read_result_group(path, "averages").at("value")[1], 2.5);
}

TEST_F(ResultFile, WriteIntoAMissingDirectoryThrowsNamingTheFile) {
  const Result r;
  const std::string path = file("no/such/dir/r.h5");
  const std::string msg = error_of([&] { r.write(path); });
  EXPECT_NE(msg.find("result file '" + path + "'"), std::string::npos) << msg;
  EXPECT_TRUE(files().empty());
}

TEST_F(ResultFile, FailedWriteKeepsTheOldFileAndLeavesNoTmp) {
  Result r;
  const std::string path = file("r.h5");
  r.write(path);
  // "a" is a dataset, so "a/b" cannot be written below it: the write fails half-way.
  Result bad = r;
  bad.info.steps = 1;
  bad.measurements["a"] = {1};
  bad.measurements["a/b"] = {2};
  const std::string msg = error_of([&] { bad.write(path); });
  EXPECT_NE(msg.find("result file '" + path + "'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("a/b"), std::string::npos) << msg;
  EXPECT_EQ(files(), std::vector<std::string>{"r.h5"}) << "a failed write left a .tmp";
  EXPECT_EQ(read_result_attributes(path, "run").at("steps")[0], 5000) << "the old file is gone";

  // The file cannot be renamed into place (a directory is there): the same.
  const std::string blocked = file("blocked.h5");
  fs::create_directories(blocked + "/inside");
  const std::string msg2 = error_of([&] { r.write(blocked); });
  EXPECT_NE(msg2.find("result file '" + blocked + "'"), std::string::npos) << msg2;
  EXPECT_FALSE(fs::exists(blocked + ".tmp"));
  EXPECT_TRUE(fs::is_directory(blocked + "/inside"));
}

// A write that fails for lack of room (here a file-size limit, as a full disk) is an IoError naming
// the file and the cause: the old file stays whole, and no temporary file is left.
TEST_F(ResultFile, AFullDiskIsAnIoErrorThatKeepsTheOldFile) {
  Result r;
  r.measurements["big"] = std::vector<double>(20000, 1.5);  // 160 kB
  const std::string path = file("r.h5");
  Result small = r;
  small.measurements.erase("big");
  small.write(path);
  const std::string old = test::slurp(path);
  std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit lim {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &lim), 0);
  const struct rlimit saved = lim;
  lim.rlim_cur = 65536;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &lim), 0);
  bool io_error = false;
  std::string msg;
  try {
    r.write(path);
  } catch (const IoError& e) {
    io_error = true;
    msg = e.what();
  } catch (const Error& e) {
    msg = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  EXPECT_TRUE(io_error) << msg;
  EXPECT_NE(msg.find("result file '" + path + "'"), std::string::npos) << msg;
  EXPECT_EQ(files(), std::vector<std::string>{"r.h5"}) << "a failed write left a .tmp";
  EXPECT_EQ(test::slurp(path), old);
}

TEST_F(ResultFile, ReadingErrorsNameTheFile) {
  const std::string missing = file("missing.h5");
  EXPECT_NE(
      error_of([&] { read_result_group(missing, "series"); }).find("result file '" + missing + "'"),
      std::string::npos);
  EXPECT_NE(error_of([&] {
              read_result_attributes(missing, "run");
            }).find("result file '" + missing + "'"),
            std::string::npos);
  const Result r;
  const std::string path = file("r.h5");
  r.write(path);
  const std::string msg = error_of([&] { read_result_group(path, "nope"); });
  EXPECT_NE(msg.find("result file '" + path + "'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nope"), std::string::npos) << msg;
  const std::string msg2 = error_of([&] { read_result_string_attribute(path, "/", "nope"); });
  EXPECT_NE(msg2.find("nope"), std::string::npos) << msg2;
}

}  // namespace
}  // namespace sphero
