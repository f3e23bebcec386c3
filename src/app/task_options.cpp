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

PetscErrorCode declare(TaskParams* p, char* seed, size_t seed_len) {
  PetscInt N = PetscInt(p->N), relax_steps = PetscInt(p->relax_max_steps);
  PetscInt side_weight = p->side_weight, cap_bins = p->cap_bins, flat_bins = p->flat_bins,
           theta_bins = p->theta_bins, block_samples = PetscInt(p->block_samples);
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
  PetscCall(PetscOptionsInt("-N", "Number of particles (even: half small, half big)", "", N, &N,
                            nullptr));
  PetscCall(PetscOptionsReal("-size_ratio", "Radius ratio R_big/R_small (1: monodisperse)", "",
                             p->size_ratio, &p->size_ratio, nullptr));
  PetscCall(PetscOptionsReal("-dt", "Heun time step (units t0)", "", p->dt, &p->dt, nullptr));
  PetscCall(PetscOptionsReal("-strain", "Total shear strain of the run", "", p->strain, &p->strain,
                             nullptr));
  PetscCall(PetscOptionsReal("-transient", "Strain discarded before sampling starts", "",
                             p->transient, &p->transient, nullptr));
  PetscCall(PetscOptionsReal("-sample_every", "Strain between samples (statistics use every one)",
                             "", p->sample_every, &p->sample_every, nullptr));
  PetscCall(PetscOptionsReal("-skin", "Neighbour-list skin (units 2 R_small)", "", p->skin,
                             &p->skin, nullptr));
  PetscCall(PetscOptionsReal("-relax_max_motion",
                             "Start-up relaxation: largest motion of a particle per step", "",
                             p->relax_max_motion, &p->relax_max_motion, nullptr));
  PetscCall(PetscOptionsReal("-relax_target",
                             "Start-up relaxation: stop when every contact has r/d above this", "",
                             p->relax_target, &p->relax_target, nullptr));
  PetscCall(PetscOptionsInt("-relax_max_steps", "Start-up relaxation: most steps", "", relax_steps,
                            &relax_steps, nullptr));
  PetscCall(PetscOptionsInt("-side_weight",
                            "Weight of a side-to-side contact in the rattler rule (1 or 2)", "",
                            side_weight, &side_weight, nullptr));
  PetscCall(PetscOptionsInt("-cap_bins", "P(vartheta) bins on each cap (uniform in arc length)", "",
                            cap_bins, &cap_bins, nullptr));
  PetscCall(PetscOptionsInt("-flat_bins", "P(vartheta) bins on the flat side", "", flat_bins,
                            &flat_bins, nullptr));
  PetscCall(PetscOptionsInt("-theta_bins", "P(theta) bins of the spine orientation", "", theta_bins,
                            &theta_bins, nullptr));
  PetscCall(PetscOptionsInt("-block_samples",
                            "Samples per block of the histograms (their error bars)", "",
                            block_samples, &block_samples, nullptr));
  PetscOptionsEnd();
  p->side_weight = int(side_weight);
  p->cap_bins = int(cap_bins);
  p->flat_bins = int(flat_bins);
  p->theta_bins = int(theta_bins);
  p->block_samples = block_samples;
  p->N = N;
  p->relax_max_steps = relax_steps;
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

TaskParams read_task_options(const TaskParams& defaults) {
  require_numbers({"-alpha", "-phi", "-gdot", "-size_ratio", "-dt", "-strain", "-transient",
                   "-sample_every", "-skin", "-relax_max_motion", "-relax_target"},
                  {"-N", "-relax_max_steps", "-side_weight", "-cap_bins", "-flat_bins",
                   "-theta_bins", "-block_samples"});
  TaskParams p = defaults;
  char seed[64];
  std::snprintf(seed, sizeof seed, "%llu", (unsigned long long)p.seed);
  petsc_check(declare(&p, seed, sizeof seed), "task options");
  p.seed = parse_seed(seed);
  p.validate();
  return p;
}

}  // namespace sphero
