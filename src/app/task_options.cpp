#include "sphero/app/task_options.hpp"

#include <petscsys.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sphero/app/petsc_options.hpp"
#include "sphero/core/error.hpp"

namespace sphero {
namespace {

// A model option and the TaskParams field it sets (exactly one of the three pointers).
struct Field {
  ModelOption option;
  double TaskParams::*real;
  long long TaskParams::*wide;
  int TaskParams::*narrow;
};

Field real(const char* name, const char* help, double TaskParams::*f) {
  return {{name, help, false}, f, nullptr, nullptr};
}
Field wide(const char* name, const char* help, long long TaskParams::*f) {
  return {{name, help, true}, nullptr, f, nullptr};
}
Field narrow(const char* name, const char* help, int TaskParams::*f) {
  return {{name, help, true}, nullptr, nullptr, f};
}

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      wide("-N", "Number of particles (even: half small, half big)", &TaskParams::N),
      real("-size_ratio", "Radius ratio R_big/R_small (1: monodisperse)", &TaskParams::size_ratio),
      real("-dt", "Heun time step (units t0)", &TaskParams::dt),
      real("-strain", "Total shear strain of the run", &TaskParams::strain),
      real("-transient", "Strain discarded before sampling starts", &TaskParams::transient),
      real("-sample_every", "Strain between samples (statistics use every one)",
           &TaskParams::sample_every),
      real("-skin", "Neighbour-list skin (units 2 R_small)", &TaskParams::skin),
      real("-relax_max_motion", "Start-up relaxation: largest motion of a particle per step",
           &TaskParams::relax_max_motion),
      real("-relax_target", "Start-up relaxation: stop when every contact has r/d above this",
           &TaskParams::relax_target),
      wide("-relax_max_steps", "Start-up relaxation: most steps", &TaskParams::relax_max_steps),
      narrow("-side_weight", "Weight of a side-to-side contact in the rattler rule (1 or 2)",
             &TaskParams::side_weight),
      narrow("-cap_bins", "P(vartheta) bins on each cap (uniform in arc length)",
             &TaskParams::cap_bins),
      narrow("-flat_bins", "P(vartheta) bins on the flat side", &TaskParams::flat_bins),
      narrow("-theta_bins", "P(theta) bins of the spine orientation", &TaskParams::theta_bins),
      wide("-block_samples", "Samples per block of the histograms (their error bars)",
           &TaskParams::block_samples),
  };
  return f;
}

PetscErrorCode declare_task(TaskParams* p, char* seed, size_t seed_len) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, nullptr, "Task: one (alpha, phi, gdot, seed) run", "sphero");
  PetscCall(PetscOptionsReal("-alpha", "Asphericity A/R of every particle (0: disks)", "", p->alpha,
                             &p->alpha, nullptr));
  PetscCall(PetscOptionsReal("-phi", "Packing fraction, sum of areas / L^2", "", p->phi, &p->phi,
                             nullptr));
  PetscCall(
      PetscOptionsReal("-gdot", "Shear strain rate (units 1/t0)", "", p->gdot, &p->gdot, nullptr));
  PetscCall(PetscOptionsString("-seed", "Seed of the random initial placement (0 .. 2^53)", "",
                               seed, seed, seed_len, nullptr));
  PetscCall(declare_model_options(PetscOptionsObject, p));
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}

std::uint64_t parse_seed(const std::string& s) {
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (s.empty() || s[0] == '-' || *end != '\0' || errno == ERANGE || v > (1ULL << 53))
    throw Error("option -seed " + s + " is out of range: allowed an integer 0 <= seed <= 2^53");
  return v;
}

}  // namespace

const std::vector<ModelOption>& model_options() {
  static const std::vector<ModelOption> list = [] {
    std::vector<ModelOption> l;
    for (const Field& f : fields()) l.push_back(f.option);
    return l;
  }();
  return list;
}

PetscErrorCode declare_model_options(PetscOptionItems* PetscOptionsObject, TaskParams* p) {
  PetscFunctionBeginUser;
  for (const Field& f : fields()) {
    const char* name = f.option.name;
    const char* help = f.option.help;
    if (f.real) {
      PetscCall(PetscOptionsReal(name, help, "", p->*f.real, &(p->*f.real), nullptr));
    } else {
      PetscInt v = f.wide ? PetscInt(p->*f.wide) : PetscInt(p->*f.narrow);
      PetscCall(PetscOptionsInt(name, help, "", v, &v, nullptr));
      // require_model_numbers() has checked that a given value fits an int.
      if (f.wide)
        p->*f.wide = v;
      else
        p->*f.narrow = int(v);
    }
  }
  PetscFunctionReturn(0);
}

void require_model_numbers() {
  // Reals first, then integers, as one require_numbers call would.
  for (const Field& f : fields())
    if (f.real) require_numbers({f.option.name}, {});
  for (const Field& f : fields())
    if (!f.real) require_numbers({}, {f.option.name});
}

TaskParams read_task_options(const TaskParams& defaults) {
  require_numbers({"-alpha", "-phi", "-gdot"}, {});
  require_model_numbers();
  TaskParams p = defaults;
  char seed[64];
  std::snprintf(seed, sizeof seed, "%llu", (unsigned long long)p.seed);
  petsc_check(declare_task(&p, seed, sizeof seed), "task options");
  p.seed = parse_seed(seed);
  p.validate();
  return p;
}

}  // namespace sphero
