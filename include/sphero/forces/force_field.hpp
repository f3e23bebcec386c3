#pragma once
// Elastic forces, torques, energy and virial of a configuration over a neighbour list.
// Two kernels compute the same physics: the reference kernel calls the contact law pair by pair
// (tests compare everything against it); the fast kernel gathers pairs in blocks and evaluates
// the whole pair law branch-free under a contact mask so the compiler vectorises it. Runs use the
// fast kernel only, so a run's bits do not depend on anything but its parameters.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "sphero/forces/near_list.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/geometry/neighbor_list.hpp"

namespace sphero {

enum class KernelKind { Reference, Fast };

struct ForceResult {
  std::vector<double> fx, fy, tau;  // elastic force and torque on each particle
  // Filled only when extras are requested:
  double energy = 0;                          // total elastic energy sum (1/2)(1 - r/d)^2
  double wxx = 0, wxy = 0, wyx = 0, wyy = 0;  // W = sum_pairs (r_i - r_j) (x) F_ij; p_el = W / L^2
  long long contacts = 0;                     // touching pairs
  long long deep_contacts = 0;                // pairs with r < 0.05 d (the barrier is finite)
  double min_r_over_d = std::numeric_limits<double>::infinity();
  // Only with Extras::Gaps (empty otherwise): per particle, the smallest spine distance r of its
  // contacts (inf: none).
  std::vector<double> min_gap;
  // A crossing of spines: the first offending pair (i < j), or -1.
  std::int32_t crossed_i = -1, crossed_j = -1;

  void resize(std::size_t n) { fx.assign(n, 0.0), fy.assign(n, 0.0), tau.assign(n, 0.0); }
  // Sized to n without clearing: for a kernel that writes every entry.
  void size_to(std::size_t n) { fx.resize(n), fy.resize(n), tau.resize(n); }
  bool crossed() const { return crossed_i >= 0; }
};

// Yes: energy, virial, contact counts (what a sample reads). Gaps: those and min_gap (the
// start-up relaxation's caps), a per-particle minimum that costs more than the rest together.
enum class Extras { No, Yes, Gaps };

// How far apart the indices of an ordered pair list are, in the fast kernel's blocks of
// kPairLanes pairs. After a reorder along the cell grid a pair's partners are a row or two of
// cells apart in index, but for the first rows' partners across the box's edge in y: those (from
// far_from on, a multiple of kAlign, or n where there are none) are set apart, and every other
// index of a block is at most `span` above the block's first particle. Computed from the list (a
// pass over it): valid for that list only, and checked by the kernel block by block.
struct PairWindow {
  static constexpr std::size_t kAlign = 64;  // of far_from: the kernel's chunks of records
  std::size_t far_from = 0;
  std::size_t span = std::numeric_limits<std::size_t>::max();  // none: not an ordered list
  bool any() const { return span != std::numeric_limits<std::size_t>::max(); }
};
PairWindow pair_window(const std::vector<std::int32_t>& first,
                       const std::vector<std::int32_t>& second, std::size_t n);
// The ring of slots (a power of two) the fast kernel keeps for a list of n particles with window
// w, or 0 where it keeps whole arrays: where the ring and the particles set apart are not well
// under n.
std::size_t ring_slots(std::size_t n, const PairWindow& w);
// Evaluations on this thread so far that kept the fast kernel's scratch in a ring (statistics,
// tests).
long long ring_evaluations();

// Called by an evaluation with ranges [lo, hi) of particles that follow each other and cover
// them all, each as soon as the forces and torques of its particles (out.fx, fy, tau; min_gap
// too) are final; the sums and the crossing only after the last. A pass over the particles that
// runs from it finds their forces, and much of the rest, still in cache (the integrator's stages:
// at N = 65536 its arrays are far larger than the caches). The fast kernel calls it every
// kForcesDoneSlab particles or more over a neighbour list or a near list taken from one (their
// pairs come with first nondecreasing and first < second, so the particles below the first
// particle of the next pair are done) of more than `above` particles, and then also packs its
// records just ahead of the pairs that read them; otherwise once, after the evaluation. The
// default was measured on this project's machine (L2 1 MiB, L3 32 MiB shared): with the
// integrator's passes, 1.5-2.7% slower at N = 1024 and 5-10% at 16384 (a pass inside the
// evaluation evicts the pair loop's lines from the first-level cache, while the rest is in the
// caches anyway), 5-10% faster at 32768 and 12-22% at 65536. It refers to the callable, which
// must outlive the evaluation and must not evaluate forces itself (the kernel's workspace is in
// use).
// With the pair window of the list evaluated (pair_window; ring_slots says where it serves), the
// kernel keeps its records and sums in a ring of slots a few thousand particles long, plus slots
// for the particles from window.far_from on, instead of arrays over all particles (the same
// bits): at N = 65536 those arrays are 96 bytes a particle of traffic to memory. A block of pairs
// beyond the window (not the list's) stops the evaluation with std::logic_error.
// With SlabSums::Yes, the forces and torques of each range [lo, hi) are at out.fx[i - lo] (fy,
// tau alike) while it is handed out, and out.fx, fy, tau hold nothing meaningful after the
// evaluation (min_gap and the sums are as without): a caller that reads the forces only in its
// pass keeps them out of memory. An evaluation that hands out once, at the end, hands out
// [0, n): the same place as without.
enum class SlabSums { No, Yes };
class ForcesDone {
 public:
  static constexpr std::size_t kDefaultAbove = 16384;
  template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, ForcesDone>>>
  explicit ForcesDone(F& f, std::size_t above = kDefaultAbove, const PairWindow* window = nullptr,
                      SlabSums slab_sums = SlabSums::No)
      : obj_(&f),
        call_([](void* o, std::size_t lo, std::size_t hi) { (*static_cast<F*>(o))(lo, hi); }),
        above_(above),
        window_(window),
        slab_sums_(slab_sums == SlabSums::Yes) {}
  void operator()(std::size_t lo, std::size_t hi) const { call_(obj_, lo, hi); }
  std::size_t above() const { return above_; }
  const PairWindow* window() const { return window_; }
  bool slab_sums() const { return slab_sums_; }

 private:
  void* obj_;
  void (*call_)(void*, std::size_t, std::size_t);
  std::size_t above_;
  const PairWindow* window_;
  bool slab_sums_;
};
inline constexpr std::size_t kForcesDoneSlab = 512;

// With `take`, the evaluation also takes the near list of the pairs (near_list.hpp: those with
// spine distance below d + take->reach, or crossed, in list order) into *take (its first and
// second; the caller marks it taken). `done`: see ForcesDone.
void compute_forces(const Configuration& c, const NeighborList& nl, KernelKind kernel,
                    Extras extras, ForceResult& out, NearList* take = nullptr,
                    const ForcesDone* done = nullptr);

// The same over explicit pair arrays (brute-force lists in tests).
void compute_forces(const Configuration& c, const std::vector<std::int32_t>& first,
                    const std::vector<std::int32_t>& second, KernelKind kernel, Extras extras,
                    ForceResult& out, NearList* take = nullptr);

// Over the pairs of a near list (the same bits as over the whole list while it holds).
void compute_forces(const Configuration& c, const NearList& near, KernelKind kernel, Extras extras,
                    ForceResult& out, const ForcesDone* done = nullptr);

}  // namespace sphero
