#pragma once
// The definition of a sweep: lists of asphericities, packing fractions, strain rates and seeds
// whose Cartesian product is the sweep's tasks, plus the options every task shares. Pure: no MPI,
// HDF5 or PETSc; the app layer reads the option texts and hands them here.
//
// List syntax (-alpha, -phi, -gdot): comma-separated items, each a number (0.85, 1e-5, 4E-6) or a
// range start:stop:step (0.80:0.90:0.01). A range is computed in scaled integers of its decimal
// digits, so every value is the double nearest to its exact decimal (0.9, never 0.8999999999), as
// if it had been written out; its step must be > 0 and divide stop - start exactly (a grid that
// would end short of the written stop is refused, not silently shortened); start == stop gives one
// value. Seeds (-seed): integers 0 .. 2^53 and ranges start:stop or start:stop:step, same rules.
// Blanks around items are ignored; a value twice (0.85 and 0.850) is refused; values keep the
// written order.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sphero/run/task_params.hpp"

namespace sphero {

// At most this many values in one list, and tasks in one sweep.
inline constexpr std::size_t kMaxListValues = 10000;
inline constexpr std::size_t kMaxSweepTasks = 1000000;

// Parse an option's list; `option` ("-phi") names it in messages. Throws sphero::Error naming the
// option, the offending item and what is allowed.
std::vector<double> parse_real_list(const std::string& option, const std::string& text);
std::vector<std::uint64_t> parse_seed_list(const std::string& option, const std::string& text);

// A strain rate that shears to its own total strain (the paper stops short at its slowest rates).
struct GdotStrain {
  double gdot = 0;
  double strain = 0;
};
// Pairs gdot:strain, comma-separated ("1e-6:50,1e-7:50"); an empty text gives none. Refuses
// malformed pairs, non-numbers, strain <= 0 and a gdot named twice.
std::vector<GdotStrain> parse_strain_for_gdot(const std::string& option, const std::string& text);

struct SweepSpec {
  std::vector<double> alpha{0.01};
  std::vector<double> phi{0.845};
  std::vector<double> gdot{1e-4};
  std::vector<std::uint64_t> seed{1};
  // Tasks whose gdot equals one of these take its strain; the others take base.strain.
  std::vector<GdotStrain> strain_for_gdot;
  // Every other task option (N, size_ratio, dt, strain, transient, ...); its alpha, phi, gdot and
  // seed are ignored.
  TaskParams base;

  std::size_t task_count() const { return alpha.size() * phi.size() * gdot.size() * seed.size(); }
  // Refuses empty lists, lists longer than kMaxListValues, repeated or non-finite values, more
  // than kMaxSweepTasks tasks, and a -strain_for_gdot rate that is not one of the sweep's rates
  // or whose strain is not > 0. The tasks themselves are checked by plan_tasks.
  void check() const;
};

struct PlannedTask {
  std::string key;
  TaskParams params;
};

// The key of a task: "a<alpha>_p<phi>_g<gdot>_s<seed>", each double as its shortest round-trip
// text (sphero::to_text), e.g. a1_p0.85_g0.001_s1, a0.01_p0.8454_g1e-05_s3. It names the task's
// files and its archive slot, so this format must never change; it depends on the four values
// only (0.850 and 0.85 are one double, one key; -0 is written as 0). Characters: 0-9 a e g p s . _
// - + (filesystem- and HDF5-safe).
std::string task_key(double alpha, double phi, double gdot, std::uint64_t seed);
inline std::string task_key(const TaskParams& p) {
  return task_key(p.alpha, p.phi, p.gdot, p.seed);
}

// Every task of the sweep in Cartesian order (alpha outermost, then phi, then gdot, seed
// innermost, each list in its written order), each validated (TaskParams::validate and
// validate_box); an error names the task's key. Calls spec.check() first.
std::vector<PlannedTask> plan_tasks(const SweepSpec& spec);

}  // namespace sphero
