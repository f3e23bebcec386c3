#include "sphero/app/archive_program.hpp"

#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sphero/app/sweep_setup.hpp"
#include "sphero/core/error.hpp"
#include "sphero/io/archive.hpp"
#include "sphero/io/checkpoint.hpp"
#include "sphero/io/result_file.hpp"
#include "sphero/io/xyz_export.hpp"

namespace sphero {
namespace {

const char* kUsage =
    "usage: sphero-archive <command> ...\n"
    "  show ARCHIVE                 the task table: status, p, sigma, mu, Z with errors\n"
    "                               (* marks an error that is not converged)\n"
    "  rebuild ARCHIVE TASK_DIR [--series M]\n"
    "                               recreate the archive from the per-task files (results,\n"
    "                               final configurations, checkpoints); the one it replaces is\n"
    "                               kept as ARCHIVE.prev. M: series rows per task (500)\n"
    "  merge OUT IN [IN ...] [--accept-other-build]\n"
    "                               one archive of the tasks of several (shards of a sweep);\n"
    "                               inputs of another model or build are refused\n"
    "  export ARCHIVE KEY OUT.xyz   a finished task's final configuration as extended XYZ for\n"
    "                               OVITO (set the particle types' shape to Spherocylinder)\n"
    "Exit status: 0 done, 1 bad arguments or files, 74 a write failed.\n";

[[noreturn]] void usage_error(const std::string& why) {
  throw Error(why + "\n" + kUsage);
}

std::string estimate(const TaskOutput& o, const char* name) {
  const auto it = o.summary.find(name);
  char b[64];
  if (it == o.summary.end() || !std::isfinite(it->second.value)) return "-";
  std::snprintf(b, sizeof b, "%.4g +- %.2g%s", it->second.value, it->second.error,
                it->second.converged ? "" : "*");
  return b;
}

int show(const std::string& path) {
  const ArchiveHeader h = read_archive_header(path);
  std::size_t done = 0, failed = 0;
  std::printf("%s: %zu tasks, N = %lld, created %s by %s\n", path.c_str(), h.tasks.size(),
              h.spec.model.N, h.created.c_str(), h.spec.build.code_version.c_str());
  std::printf("%-28s %-9s %-22s %-22s %-22s %-22s\n", "task", "status", "p", "sigma", "mu", "Z");
  for (std::size_t k = 0; k < h.tasks.size(); ++k) {
    const ArchiveTask& t = h.tasks[k];
    if (t.state == TaskState::Finished) {
      const TaskOutput o = read_archive_output(path, k);
      std::printf("%-28s %-9s %-22s %-22s %-22s %-22s\n", t.key.c_str(), "finished",
                  estimate(o, "p").c_str(), estimate(o, "sigma").c_str(), estimate(o, "mu").c_str(),
                  estimate(o, "mean/z").c_str());
      ++done;
    } else {
      if (t.state == TaskState::Failed) ++failed;
      char progress[64];
      std::snprintf(progress, sizeof progress, "%.1f%% of %lld steps",
                    t.total_steps > 0 ? 100.0 * double(t.steps) / double(t.total_steps) : 0.0,
                    t.total_steps);
      std::printf("%-28s %-9s %s%s%s\n", t.key.c_str(), to_string(t.state), progress,
                  t.message.empty() ? "" : ": ", t.message.c_str());
    }
  }
  std::printf(
      "%zu finished, %zu failed, %zu to run; * error not converged (too few effective samples, "
      "or the error estimates disagree: run longer)\n",
      done, failed, h.tasks.size() - done - failed);
  return 0;
}

int rebuild(const std::vector<std::string>& args) {
  if (args.size() != 2 && args.size() != 4) usage_error("rebuild: ARCHIVE TASK_DIR [--series M]");
  long long series = 500;
  if (args.size() == 4) {
    if (args[2] != "--series") usage_error("rebuild: unknown argument '" + args[2] + "'");
    char* end = nullptr;
    series = std::strtoll(args[3].c_str(), &end, 10);
    if (*end || series < 0 || series > 1000000)
      usage_error("rebuild: --series '" + args[3] + "' must be an integer 0 .. 1000000");
  }
  const std::string& path = args[0];
  const std::string& dir = args[1];
  // The model is that of the task files (every task of a sweep shares it).
  std::optional<TaskParams> model;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string p = e.path().string();
    if (p.size() > 7 && p.compare(p.size() - 7, 7, ".h5.chk") == 0) {
      model = read_checkpoint(p).params;
      break;
    }
  }
  if (ec) throw Error("task folder '" + dir + "': " + ec.message());
  if (!model) throw Error("task folder '" + dir + "': no task checkpoint (*.h5.chk) in it");
  const std::size_t filled = rebuild_archive(path, dir, sweep_archive_spec(*model, series), {});
  const ArchiveHeader h = read_archive_header(path);
  std::printf("sphero-archive: rebuilt %s from %s: %zu tasks, %zu finished\n", path.c_str(),
              dir.c_str(), h.tasks.size(), filled);
  return 0;
}

int merge(std::vector<std::string> args) {
  bool accept = false;
  for (auto it = args.begin(); it != args.end();) {
    if (*it == "--accept-other-build") {
      accept = true;
      it = args.erase(it);
    } else if (it->rfind("--", 0) == 0) {
      usage_error("merge: unknown option '" + *it + "'");
    } else {
      ++it;
    }
  }
  if (args.size() < 2) usage_error("merge: OUT IN [IN ...]");
  const std::string out = args[0];
  const std::vector<std::string> in(args.begin() + 1, args.end());
  merge_archives(out, in, accept);
  std::printf("sphero-archive: merged %zu archives into %s: %zu tasks\n", in.size(), out.c_str(),
              read_archive_header(out).tasks.size());
  return 0;
}

int export_xyz(const std::vector<std::string>& args) {
  if (args.size() != 3) usage_error("export: ARCHIVE KEY OUT.xyz");
  const ArchiveHeader h = read_archive_header(args[0]);
  for (std::size_t k = 0; k < h.tasks.size(); ++k) {
    if (h.tasks[k].key != args[1]) continue;
    const TaskOutput o = read_archive_output(args[0], k);
    const ArchiveTask& t = h.tasks[k];
    char comment[256];
    std::snprintf(comment, sizeof comment,
                  "sphero task %s: alpha %g phi %g gdot %g seed %lld, final configuration at "
                  "strain %g",
                  t.key.c_str(), t.alpha, t.phi, t.gdot, t.seed, o.info.strain);
    write_extended_xyz(args[2], o.final_config, comment);
    std::printf("sphero-archive: wrote %s (%zu particles)\n", args[2].c_str(),
                o.final_config.size());
    return 0;
  }
  throw Error("archive '" + args[0] + "': no task " + args[1] +
              " (sphero-archive show lists them)");
}

}  // namespace

int archive_program(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int code = 0;
  try {
    const std::vector<std::string> a(argv + 1, argv + argc);
    if (a.empty() || a[0] == "-h" || a[0] == "--help" || a[0] == "help") {
      std::fputs(kUsage, a.empty() ? stderr : stdout);
      code = a.empty() ? 1 : 0;
    } else {
      const std::vector<std::string> rest(a.begin() + 1, a.end());
      if (a[0] == "show") {
        if (rest.size() != 1) usage_error("show: ARCHIVE");
        code = show(rest[0]);
      } else if (a[0] == "rebuild") {
        code = rebuild(rest);
      } else if (a[0] == "merge") {
        code = merge(rest);
      } else if (a[0] == "export") {
        code = export_xyz(rest);
      } else {
        usage_error("unknown command '" + a[0] + "'");
      }
    }
  } catch (const IoError& e) {
    std::fprintf(stderr, "sphero-archive: %s\n", e.what());
    code = 74;
  } catch (const Error& e) {
    std::fprintf(stderr, "sphero-archive: %s\n", e.what());
    code = 1;
  }
  MPI_Finalize();
  return code;
}

}  // namespace sphero
