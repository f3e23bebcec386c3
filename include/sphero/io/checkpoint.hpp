#pragma once
// Binary checkpoint of one task: its parameters, its whole RunState and the provenance of the
// build that wrote it. TaskRun(params, state) of a checkpoint read back continues bit for bit.
//
// Format (version 2; version 1, which had no dyn/order, is read with the identity order). All
// integers are unsigned little-endian, doubles are the raw IEEE-754 binary64 bytes, little-endian
// (the code refuses to build on a big-endian host), so every value is restored bit for bit.
//
//   header   8 bytes  magic "SPHEROCK"
//            u32      format version (2)
//            u32      reserved (0)
//            u64      payload length P in bytes
//   payload  P bytes  a sequence of named entries:
//              u32 name length, name bytes (UTF-8, no terminator),
//              u8 type (1: f64 array, 2: i64 array, 3: string), u64 count,
//              count * 8 bytes (f64, i64) or count bytes (string)
//   footer   u64      payload length P (again)
//            u64      FNV-1a 64 checksum of every byte before this field
//            8 bytes  end magic "SPHEROND"
//
// Entries (N = number of particles; every per-particle array must have N entries):
//   params/<name>          f64[1]  each entry of TaskParams::to_map()
//   config/L, config/gamma f64[1]  box
//   config/{x,y,ux,uy,theta,R,A}   f64[N]
//   dyn/strain f64[1], dyn/step i64[1], dyn/dnx, dyn/dny f64[N]
//   dyn/order i64[N]       internal index -> the user's particle label (a permutation; the
//                          per-particle arrays above and below are in the internal order)
//   list/{x,y,ux,uy} f64[N], list/{L,gamma,strain} f64[1], list/builds i64[1]
//   meas/<name>            f64[any] each entry of RunState::measurements
//   relax/steps i64[1], relax/min_r_over_d f64[1], relax/halvings i64[1], relax/reached i64[1]
//   prov/{code_version,version,compiler,build_type,build_flags,isa}  string
//   prov/earlier_builds    string, optional: the other builds this run was continued from
//                          (only when a restart accepted another build; one per line)
// Unknown entries are refused (a newer writer's file needs a newer reader).
//
// A file that is truncated, has a bad magic, an unsupported version, a wrong checksum, a missing
// entry or an array of the wrong length is refused with sphero::Error
// "checkpoint '<path>': <what is wrong>".
//
// Writing goes through AtomicFile with keep_previous: the new file replaces `<path>` atomically
// and the replaced one stays as `<path>.prev`, so a kill mid-write, a full disk or a later
// corruption of `<path>` still leaves a good checkpoint to resume from (find_checkpoint).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "sphero/core/provenance.hpp"
#include "sphero/run/task_params.hpp"
#include "sphero/run/task_run.hpp"

namespace sphero {

inline constexpr unsigned kCheckpointFormatVersion = 2;

struct Checkpoint {
  TaskParams params;
  RunState state;
  Provenance provenance;       // the build that wrote the file
  std::string earlier_builds;  // builds that ran earlier parts of the task, if not this one
};

// Throws IoError when the file cannot be written (the previous checkpoint stays).
void write_checkpoint(const std::string& path, const TaskParams& params, const RunState& state,
                      const Provenance& prov, const std::string& earlier_builds = "");

// Reads and checks `path`; throws sphero::Error on any problem.
Checkpoint read_checkpoint(const std::string& path);

// The checkpoint to resume from: `path` if it reads, else `path.prev` (then *warning, when given,
// says why `path` was not used). nullopt when neither file exists (a fresh start). Throws when a
// checkpoint exists but neither file can be read, naming both problems: silently restarting from
// scratch would discard the run.
std::optional<Checkpoint> find_checkpoint(const std::string& path, std::string* warning = nullptr);

// The byte-level checksum used by the format (FNV-1a 64, offset basis 14695981039346656037).
std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h = 14695981039346656037ULL);

}  // namespace sphero
