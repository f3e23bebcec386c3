#include "sphero/app/sweep_options.hpp"

#include <petscsys.h>

#include <string>
#include <type_traits>
#include <vector>

#include "sphero/app/list_option.hpp"
#include "sphero/app/petsc_options.hpp"
#include "sphero/app/task_options.hpp"
#include "sphero/core/error.hpp"

namespace sphero {
namespace {

template <class V>
std::string list_text(const std::vector<V>& values) {
  std::string s;
  for (const V& v : values) {
    if (!s.empty()) s += ",";
    if constexpr (std::is_integral_v<V>)
      s += std::to_string(v);
    else
      s += to_text(v);
  }
  return s;
}

std::string pairs_text(const std::vector<GdotStrain>& pairs) {
  std::string s;
  for (const GdotStrain& g : pairs)
    s += (s.empty() ? "" : ",") + to_text(g.gdot) + ":" + to_text(g.strain);
  return s;
}

PetscErrorCode declare_sweep(SweepSpec* s) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, nullptr,
                    "Sweep: every (alpha, phi, gdot, seed) of the lists, one model for all",
                    "sphero");
  PetscCall(declare_list_option(
      PetscOptionsObject, "-alpha",
      "Asphericities A/R (0: disks); a list of numbers and ranges start:stop:step (0,0.5:2:0.5)",
      list_text(s->alpha)));
  PetscCall(declare_list_option(
      PetscOptionsObject, "-phi",
      "Packing fractions; a list of numbers and ranges start:stop:step (0.80:0.90:0.01,0.905)",
      list_text(s->phi)));
  PetscCall(declare_list_option(PetscOptionsObject, "-gdot",
                                "Shear strain rates (units 1/t0); a list of numbers and ranges "
                                "start:stop:step (1e-4,4e-5,1e-5)",
                                list_text(s->gdot)));
  PetscCall(declare_list_option(PetscOptionsObject, "-seed",
                                "Seeds of the random initial placement; a list of integers 0 .. "
                                "2^53 and ranges start:stop[:step] (1:8)",
                                list_text(s->seed)));
  PetscCall(declare_list_option(PetscOptionsObject, "-strain_for_gdot",
                                "Total strain of the tasks at some rates, pairs gdot:strain "
                                "(1e-6:50,1e-7:50); tasks at other rates take -strain",
                                pairs_text(s->strain_for_gdot)));
  PetscCall(declare_model_options(PetscOptionsObject, &s->base));
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}

}  // namespace

SweepSpec read_sweep_options(const SweepSpec& defaults) {
  require_model_numbers();
  SweepSpec s = defaults;
  petsc_check(declare_sweep(&s), "sweep options");
  if (const auto t = list_option_text("-alpha")) s.alpha = parse_real_list("-alpha", *t);
  if (const auto t = list_option_text("-phi")) s.phi = parse_real_list("-phi", *t);
  if (const auto t = list_option_text("-gdot")) s.gdot = parse_real_list("-gdot", *t);
  if (const auto t = list_option_text("-seed")) s.seed = parse_seed_list("-seed", *t);
  if (const auto t = list_option_text("-strain_for_gdot"))
    s.strain_for_gdot = parse_strain_for_gdot("-strain_for_gdot", *t);
  s.check();
  return s;
}

}  // namespace sphero
