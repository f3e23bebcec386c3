#include "sphero/run/task_params.hpp"

#include <cmath>
#include <sstream>

#include "sphero/core/error.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/geometry/neighbor_list.hpp"

namespace sphero {
namespace {

[[noreturn]] void refuse(const char* option, double value, const char* range) {
  throw Error(std::string("option -") + option + " " + to_text(value) +
              " is out of range: allowed " + range);
}

constexpr double kMaxSteps = 0x1p50;  // 1.1e15 steps: far beyond any run, far below overflow

// Steps for a strain; saturates above kMaxSteps (llround of a larger quotient would overflow,
// which is undefined and in practice gave 0 steps): validate() refuses such tasks.
long long steps_for(double strain, double gdot, double dt) {
  const double q = strain / (gdot * dt);
  if (!(q <= kMaxSteps)) return (long long)kMaxSteps + 1;
  return (long long)std::llround(q);
}

}  // namespace

void TaskParams::validate() const {
  if (!(alpha >= 0 && alpha <= 100)) refuse("alpha", alpha, "0 <= alpha <= 100");
  if (!(phi > 0 && phi < 1)) refuse("phi", phi, "0 < phi < 1");
  if (!(gdot > 0 && gdot <= 1)) refuse("gdot", gdot, "0 < gdot <= 1");
  if (!(N >= 2 && N % 2 == 0 && N <= (1LL << 24)))
    refuse("N", double(N), "an even number, 2 <= N <= 16777216");
  if (!(size_ratio >= 1 && size_ratio <= 10)) refuse("size_ratio", size_ratio, "1 <= ratio <= 10");
  if (!(dt > 0 && dt <= 0.1)) refuse("dt", dt, "0 < dt <= 0.1");
  if (!(strain > 0 && std::isfinite(strain))) refuse("strain", strain, "strain > 0");
  if (!(transient >= 0 && transient < strain))
    refuse("transient", transient, "0 <= transient < strain");
  if (!(sample_every > 0 && sample_every <= strain - transient))
    refuse("sample_every", sample_every, "0 < sample_every <= strain - transient");
  if (!(skin > 0 && skin <= 10)) refuse("skin", skin, "0 < skin <= 10");
  if (!(relax_max_motion > 0 && relax_max_motion <= 1))
    refuse("relax_max_motion", relax_max_motion, "0 < relax_max_motion <= 1");
  if (!(relax_target >= 0 && relax_target < 1))
    refuse("relax_target", relax_target, "0 <= relax_target < 1");
  if (!(relax_max_steps >= 0)) refuse("relax_max_steps", double(relax_max_steps), ">= 0");
  if (!(side_weight == 1 || side_weight == 2)) refuse("side_weight", side_weight, "1 or 2");
  if (!(cap_bins >= 1 && cap_bins <= 100000)) refuse("cap_bins", cap_bins, "1 .. 100000");
  if (!(flat_bins >= 1 && flat_bins <= 100000)) refuse("flat_bins", flat_bins, "1 .. 100000");
  if (!(theta_bins >= 1 && theta_bins <= 100000)) refuse("theta_bins", theta_bins, "1 .. 100000");
  if (!(block_samples >= 1)) refuse("block_samples", double(block_samples), ">= 1");
  if (seed > (1ULL << 53)) refuse("seed", double(seed), "0 <= seed <= 2^53");
  if (!(strain / (gdot * dt) <= kMaxSteps)) {
    std::ostringstream m;
    m << "option -strain " << to_text(strain) << " with -gdot " << to_text(gdot) << " and -dt "
      << to_text(dt) << " is out of range: strain / (gdot dt) = " << strain / (gdot * dt)
      << " steps, allowed at most 2^50 (" << kMaxSteps << ")";
    throw Error(m.str());
  }
  // Error bars need at least two samples (blocking, jackknife); refused here, not after the run.
  if (sample_count() < 2) {
    std::ostringstream m;
    m << "option -sample_every " << to_text(sample_every) << " is out of range: with -strain "
      << to_text(strain) << " and -transient " << to_text(transient) << " it gives "
      << sample_count() << " sample" << (sample_count() == 1 ? "" : "s")
      << "; allowed: a value that gives at least 2 (samples are taken at the steps from "
         "transient / (gdot dt) on, every sample_every / (gdot dt) steps, before the last step)";
    throw Error(m.str());
  }
}

long long TaskParams::sample_count() const {
  const long long first = transient_steps(), total = total_steps();
  return total > first ? (total - first - 1) / sample_interval() + 1 : 0;
}

void TaskParams::validate_box() const {
  const Configuration c = make_bidisperse(std::size_t(N), alpha, phi, size_ratio);
  const double need = NeighborList::min_box_length(c.max_reach(), skin);
  if (c.box.L >= need) return;
  // L^2 = N <Area> / phi grows linearly in N: smallest even N with L >= need.
  const double area_per_particle = c.total_area() / double(N);
  long long n_min = (long long)std::ceil(need * need * phi / area_per_particle);
  if (n_min % 2) ++n_min;
  std::ostringstream m;
  m << "option -N " << N << " is too small at phi = " << phi << ", alpha = " << alpha
    << ": the box (L = " << c.box.L << ") must be at least " << need
    << " long for the nearest-image rule (twice 2 (A + R)_max + skin); the smallest N that works "
       "is "
    << n_min;
  throw Error(m.str());
}

long long TaskParams::total_steps() const {
  return steps_for(strain, gdot, dt);
}
long long TaskParams::transient_steps() const {
  return steps_for(transient, gdot, dt);
}
long long TaskParams::sample_interval() const {
  return std::max(1LL, steps_for(sample_every, gdot, dt));
}

ArrayMap TaskParams::to_map() const {
  return {{"alpha", {alpha}},
          {"phi", {phi}},
          {"gdot", {gdot}},
          {"seed", {double(seed)}},
          {"N", {double(N)}},
          {"size_ratio", {size_ratio}},
          {"dt", {dt}},
          {"strain", {strain}},
          {"transient", {transient}},
          {"sample_every", {sample_every}},
          {"skin", {skin}},
          {"relax_max_motion", {relax_max_motion}},
          {"relax_target", {relax_target}},
          {"relax_max_steps", {double(relax_max_steps)}},
          {"side_weight", {double(side_weight)}},
          {"cap_bins", {double(cap_bins)}},
          {"flat_bins", {double(flat_bins)}},
          {"theta_bins", {double(theta_bins)}},
          {"block_samples", {double(block_samples)}}};
}

TaskParams TaskParams::from_map(const ArrayMap& m) {
  auto get = [&](const char* k) {
    const auto it = m.find(k);
    if (it == m.end() || it->second.size() != 1)
      throw Error(std::string("task parameters: missing '") + k + "'");
    return it->second[0];
  };
  TaskParams p;
  p.alpha = get("alpha");
  p.phi = get("phi");
  p.gdot = get("gdot");
  p.seed = std::uint64_t(get("seed"));
  p.N = (long long)get("N");
  p.size_ratio = get("size_ratio");
  p.dt = get("dt");
  p.strain = get("strain");
  p.transient = get("transient");
  p.sample_every = get("sample_every");
  p.skin = get("skin");
  p.relax_max_motion = get("relax_max_motion");
  p.relax_target = get("relax_target");
  p.relax_max_steps = (long long)get("relax_max_steps");
  p.side_weight = int(get("side_weight"));
  p.cap_bins = int(get("cap_bins"));
  p.flat_bins = int(get("flat_bins"));
  p.theta_bins = int(get("theta_bins"));
  p.block_samples = (long long)get("block_samples");
  return p;
}

std::string TaskParams::model_difference(const TaskParams& o) const {
  const ArrayMap a = to_map(), b = o.to_map();
  // Only the schedule's end may change between restarts (a run can be extended).
  for (const auto& [k, v] : a) {
    if (k == "strain") continue;
    if (b.count(k) == 0 || b.at(k) != v) {
      return "-" + k + " is " + (b.count(k) ? to_text(b.at(k)[0]) : std::string("missing")) +
             " but the saved run has " + to_text(v[0]);
    }
  }
  return {};
}

}  // namespace sphero
