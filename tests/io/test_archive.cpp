// The sweep archive: its layout and self-description, a task's data written and read back bit for
// bit (the series down-sampled as documented), writes that touch no byte but their rows (so a
// kill can only leave a half-written row, never a damaged file), copying slots into a larger
// archive, rebuilding from per-task files, and clear refusals of files that are not archives.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "mpi_session.hpp"
#include "sphero/io/archive.hpp"
#include "sphero/io/checkpoint.hpp"
#include "sphero/io/config_text.hpp"
#include "sphero/io/result_file.hpp"
#include "sphero/run/summary.hpp"
#include "sphero/run/task_run.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

namespace fs = std::filesystem;
using test::error_of;
using test::expect_bits;
using test::slurp;

TaskParams model() {
  TaskParams p;
  p.N = 64, p.alpha = 1, p.phi = 0.8, p.gdot = 1e-2;
  p.strain = 0.6, p.transient = 0.1, p.sample_every = 0.01;  // 50 samples
  p.block_samples = 8;
  return p;
}

ArchiveSpec spec_of(const TaskParams& p, long long series_points) {
  ArchiveSpec s;
  s.model = p;
  s.series_points = series_points;
  s.build = provenance();
  s.layout = output_layout(p);
  return s;
}

std::vector<ArchiveTask> three_tasks() {
  std::vector<ArchiveTask> t;
  for (int k = 0; k < 3; ++k) {
    TaskParams p = model();
    p.phi = 0.78 + 0.01 * k;
    p.seed = std::uint64_t(k + 1);
    t.push_back(archive_task("t" + std::to_string(k), p));
  }
  return t;
}

// A finished task's output, computed here.
TaskOutput output_of(const TaskParams& p) {
  TaskRun run(p);
  run.advance(1 << 30);
  TaskOutput o;
  o.info.steps = run.integrator().steps();
  o.info.strain = run.integrator().strain();
  o.info.list_builds = run.integrator().list_builds();
  o.info.relax = run.relax_report();
  o.series = run.sampler().series();
  o.summary = summarize(o.series, p.gdot);
  run.sampler().results(o.measurements);
  o.final_config = run.integrator().configuration();
  return o;
}

// The byte ranges of one slot's rows in the file (contiguous datasets: offset + row * row size).
std::vector<std::pair<haddr_t, haddr_t>> row_ranges(const std::string& path, std::size_t slot) {
  std::vector<std::pair<haddr_t, haddr_t>> out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const auto visit = [](hid_t loc, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    if (info->type != H5O_TYPE_DATASET) return 0;
    auto* ctx =
        static_cast<std::pair<std::size_t, std::vector<std::pair<haddr_t, haddr_t>>*>*>(data);
    const hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    const hid_t sp = H5Dget_space(d), t = H5Dget_type(d);
    hsize_t dims[2] = {0, 1};
    const int rank = H5Sget_simple_extent_ndims(sp);
    H5Sget_simple_extent_dims(sp, dims, nullptr);
    if (rank >= 1 && std::string(name) != "averages/name") {
      const haddr_t row = (rank == 2 ? dims[1] : 1) * H5Tget_size(t);
      const haddr_t at = H5Dget_offset(d) + ctx->first * row;
      ctx->second->push_back({at, at + row});
    }
    H5Tclose(t), H5Sclose(sp), H5Dclose(d);
    return 0;
  };
  std::pair<std::size_t, std::vector<std::pair<haddr_t, haddr_t>>*> ctx{slot, &out};
  H5Ovisit(f, H5_INDEX_NAME, H5_ITER_INC, visit, &ctx);
  H5Fclose(f);
  return out;
}

class Archive : public test::TempDirTest {};

TEST_F(Archive, DescribesItselfAndItsTasks) {
  const std::string path = file("a.h5");
  const ArchiveSpec spec = spec_of(model(), 16);
  create_archive(path, spec, three_tasks());
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const ArchiveHeader h = read_archive_header(path);
  EXPECT_EQ(h.spec.difference(spec), "");
  EXPECT_EQ(h.spec.build.code_version, provenance().code_version);
  EXPECT_EQ(h.spec.layout.series, spec.layout.series);
  ASSERT_EQ(h.tasks.size(), 3u);
  const std::vector<ArchiveTask> t = three_tasks();
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(h.tasks[k].key, t[k].key);
    EXPECT_EQ(h.tasks[k].phi, t[k].phi);
    EXPECT_EQ(h.tasks[k].seed, t[k].seed);
    EXPECT_EQ(h.tasks[k].total_steps, model().total_steps());
    EXPECT_EQ(h.tasks[k].state, TaskState::Pending);
  }
  EXPECT_FALSE(h.created.empty());
  EXPECT_GT(h.last_update, 1.7e9);
  // Readable as plain HDF5: the status column says what its numbers mean.
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, "tasks/status", H5P_DEFAULT);
  EXPECT_GT(H5Aexists(d, "meaning"), 0);
  H5Dclose(d);
  for (const char* g : {"tasks", "averages", "measurements", "series", "final", "run"}) {
    const hid_t grp = H5Gopen2(f, g, H5P_DEFAULT);
    EXPECT_GT(H5Aexists(grp, "description"), 0) << g;
    H5Gclose(grp);
  }
  EXPECT_GT(H5Aexists(f, "units"), 0);
  H5Fclose(f);
  // Another model is told apart, naming the option.
  TaskParams other = model();
  other.N = 128;
  EXPECT_EQ(spec_of(other, 16).difference(spec), "-N is 128 but the archive has 64");
  EXPECT_EQ(spec_of(model(), 32).difference(spec), "-archive_series is 32 but the archive has 16");
}

TEST_F(Archive, ATaskWrittenIsReadBackBitForBitWithTheSeriesDownSampled) {
  const std::string path = file("a.h5");
  create_archive(path, spec_of(model(), 16), three_tasks());
  TaskParams p = model();
  p.phi = 0.79, p.seed = 2;
  const TaskOutput out = output_of(p);
  ASSERT_EQ(out.series.rows(), 50u);
  {
    ArchiveWriter w(path, MPI_COMM_SELF);
    w.write_output(1, out);
    ArchiveTask t = w.header().tasks[1];
    t.state = TaskState::Finished;
    t.steps = out.info.steps, t.samples = 50, t.attempts = 1, t.message = "done";
    w.write_task(1, t);
    w.close();
  }
  const TaskOutput back = read_archive_output(path, 1);
  // 50 samples into at most 16 points: every 4th, 13 points.
  ASSERT_EQ(back.series.rows(), 13u);
  EXPECT_EQ(back.info.series_every, 4);
  for (const std::string& c : out.series.names()) {
    std::vector<double> thin;
    for (std::size_t r = 0; r < 50; r += 4) thin.push_back(out.series.column(c)[r]);
    expect_bits(back.series.column(c), thin, c);
  }
  ASSERT_EQ(back.summary.size(), out.summary.size());
  for (const auto& [k, e] : out.summary) {
    expect_bits({back.summary.at(k).value, back.summary.at(k).error}, {e.value, e.error}, k);
    EXPECT_EQ(back.summary.at(k).converged, e.converged) << k;
    EXPECT_EQ(back.summary.at(k).samples, e.samples) << k;
    const Estimate& b = back.summary.at(k);
    expect_bits({b.tau_int, b.tau_int_error, b.n_eff, b.strain_needed},
                {e.tau_int, e.tau_int_error, e.n_eff, e.strain_needed}, k);
  }
  for (const auto& [k, v] : out.measurements) expect_bits(back.measurements.at(k), v, k);
  expect_bits(back.final_config.x, out.final_config.x, "x");
  expect_bits(back.final_config.theta, out.final_config.theta, "theta");
  expect_bits({back.final_config.box.L, back.final_config.box.gamma},
              {out.final_config.box.L, out.final_config.box.gamma}, "box");
  EXPECT_EQ(back.info.list_builds, out.info.list_builds);
  const ArchiveHeader h = read_archive_header(path);
  EXPECT_EQ(h.tasks[1].state, TaskState::Finished);
  EXPECT_EQ(h.tasks[1].message, "done");
  EXPECT_EQ(h.tasks[0].state, TaskState::Pending);
  EXPECT_NE(error_of([&] { read_archive_output(path, 0); }).find("pending, not finished"),
            std::string::npos);
}

// The promise behind crash safety: opening and closing changes no byte, and writing a task
// changes only bytes inside that task's rows.
TEST_F(Archive, WritesTouchNoByteButTheirRows) {
  const std::string path = file("a.h5");
  create_archive(path, spec_of(model(), 16), three_tasks());
  const std::string before = slurp(path);
  {
    ArchiveWriter w(path, MPI_COMM_SELF);
    w.close();
  }
  ASSERT_EQ(slurp(path), before) << "opening and closing changed the file";
  const TaskOutput out = output_of(model());
  {
    ArchiveWriter w(path, MPI_COMM_SELF);
    w.write_output(2, out);
    ArchiveTask t = w.header().tasks[2];
    t.state = TaskState::Finished;
    t.message = "a message";
    w.write_task(2, t);
    w.close();
  }
  const std::string after = slurp(path);
  ASSERT_EQ(after.size(), before.size());
  const auto rows = row_ranges(path, 2);
  EXPECT_GT(rows.size(), 50u);
  std::size_t changed = 0, outside = 0;
  for (std::size_t b = 0; b < after.size(); ++b) {
    if (after[b] == before[b]) continue;
    ++changed;
    bool in = false;
    for (const auto& [lo, hi] : rows) in = in || (b >= lo && b < hi);
    if (!in) ++outside;
  }
  EXPECT_GT(changed, 1000u);
  EXPECT_EQ(outside, 0u) << "bytes outside the task's rows changed";
}

TEST_F(Archive, SlotsAreCopiedIntoALargerArchive) {
  const std::string small = file("small.h5"), big = file("big.h5");
  create_archive(small, spec_of(model(), 16), three_tasks());
  const TaskOutput out = output_of(model());
  {
    ArchiveWriter w(small, MPI_COMM_SELF);
    w.write_output(0, out);
    ArchiveTask t = w.header().tasks[0];
    t.state = TaskState::Finished;
    w.write_task(0, t);
  }
  std::vector<ArchiveTask> more = three_tasks();
  TaskParams p = model();
  p.phi = 0.9;
  more.push_back(archive_task("t3", p));
  create_archive(big, spec_of(model(), 16), more);
  {
    ArchiveWriter w(big, MPI_COMM_SELF);
    w.copy_slots_from(small, 0);
  }
  const auto a = read_archive_numbers(small), b = read_archive_numbers(big);
  for (const auto& [k, v] : a) {
    const std::vector<double>& w = b.at(k);
    ASSERT_EQ(w.size() * 3, v.size() * 4) << k;
    expect_bits(std::vector<double>(w.begin(), w.begin() + long(v.size())), v, k);
  }
  EXPECT_EQ(read_archive_header(big).tasks[3].state, TaskState::Pending);
  // Another model is refused, naming the difference.
  TaskParams other = model();
  other.cap_bins = 9;
  const std::string third = file("third.h5");
  create_archive(third, spec_of(other, 16), three_tasks());
  ArchiveWriter w(third, MPI_COMM_SELF);
  const std::string msg = error_of([&] { w.copy_slots_from(small, 0); });
  EXPECT_NE(msg.find("-cap_bins is 9 but the archive has 45"), std::string::npos) << msg;
}

// The per-task files are the ground truth: an archive rebuilt from them holds every finished
// task bit for bit as one written directly, and knows the unfinished ones by their checkpoints.
TEST_F(Archive, RebuiltFromTaskFilesItHoldsTheSameData) {
  const std::string dir = file("tasks");
  fs::create_directories(dir);
  std::vector<ArchiveTask> planned = three_tasks();
  const ArchiveSpec spec = spec_of(model(), 16);
  TaskParams p0 = model(), p1 = model();
  p0.phi = 0.78, p0.seed = 1;
  p1.phi = 0.79, p1.seed = 2;
  // Task 0 finished: checkpoint, result and final configuration.
  const TaskOutput out = output_of(p0);
  {
    TaskRun run(p0);
    run.advance(1 << 30);
    const std::string res = task_result_path(dir, "t0");
    write_checkpoint(res + ".chk", p0, run.state(), provenance());
    write_task_result(res, p0, provenance(), out.info, out.series, out.summary, out.measurements);
    write_configuration(res + ".final.txt", out.final_config);
  }
  // Task 1 stopped at step 700.
  {
    TaskRun run(p1);
    run.advance(700);
    write_checkpoint(task_result_path(dir, "t1") + ".chk", p1, run.state(), provenance());
  }
  // Task 2's only checkpoint is garbage: kept as stopped (its session will report the damage).
  test::spit(task_result_path(dir, "t2") + ".chk", "not a checkpoint");
  // A result file without a checkpoint is not a sweep task's: left out.
  test::spit(task_result_path(dir, "stray"), "x");
  const std::string path = file("rebuilt.h5");
  EXPECT_EQ(rebuild_archive(path, dir, spec, planned), 1u);
  const ArchiveHeader h = read_archive_header(path);
  ASSERT_EQ(h.tasks.size(), 3u);
  EXPECT_EQ(h.tasks[0].state, TaskState::Finished);
  EXPECT_EQ(h.tasks[1].state, TaskState::Stopped);
  EXPECT_EQ(h.tasks[1].steps, 700);
  EXPECT_EQ(h.tasks[2].state, TaskState::Stopped);

  const std::string direct = file("direct.h5");
  create_archive(direct, spec, planned);
  {
    ArchiveWriter w(direct, MPI_COMM_SELF);
    w.write_output(0, out);
  }
  const auto a = read_archive_numbers(path), b = read_archive_numbers(direct);
  for (const auto& [k, v] : b) {
    if (k.rfind("tasks/", 0) == 0) continue;  // the table differs: states, times
    expect_bits(a.at(k), v, k);
  }
}

TEST_F(Archive, FilesThatAreNotArchivesAreRefusedClearly) {
  const std::string text = file("x.h5");
  test::spit(text, "not an HDF5 file\n");
  std::string msg = error_of([&] { read_archive_header(text); });
  EXPECT_NE(msg.find("archive '" + text + "': not an HDF5 file"), std::string::npos) << msg;
  msg = error_of([&] { read_archive_header(file("missing.h5")); });
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
  const std::string result = file("r.h5");
  const TaskOutput out = output_of(model());
  write_task_result(result, model(), provenance(), out.info, out.series, out.summary,
                    out.measurements);
  msg = error_of([&] { read_archive_header(result); });
  EXPECT_NE(msg.find("not a sphero sweep archive"), std::string::npos) << msg;
  // A version-1 archive (before the tau_int columns) is refused saying what to do.
  const std::string old = file("old.h5");
  create_archive(old, spec_of(model(), 16), three_tasks());
  {
    const hid_t f = H5Fopen(old.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const double one = 1;
    const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &one);
    H5Aclose(a);
    H5Fclose(f);
  }
  msg = error_of([&] { read_archive_header(old); });
  EXPECT_NE(msg.find("archive format version 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("into a new archive"), std::string::npos) << msg;
  std::vector<ArchiveTask> twice = three_tasks();
  twice[2].key = twice[0].key;
  msg = error_of([&] { create_archive(file("b.h5"), spec_of(model(), 16), twice); });
  EXPECT_NE(msg.find("task t0 twice"), std::string::npos) << msg;
}

}  // namespace
}  // namespace sphero
