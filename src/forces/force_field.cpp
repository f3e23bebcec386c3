#include "sphero/forces/force_field.hpp"

#include <algorithm>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "kernels.hpp"
#include "sphero/core/error.hpp"
#include "sphero/forces/pair_lanes.hpp"

namespace sphero {

namespace {

void forces_over(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                 std::size_t npairs, KernelKind kernel, Extras extras, ForceResult& out,
                 NearList* take, bool ordered, const ForcesDone* done) {
  // The fast kernel writes every entry (its per-particle sums start at +0, so they are never -0
  // and equal 0 + sum bit for bit): clearing first would be a pass over 3 arrays for nothing.
  if (kernel == KernelKind::Reference)
    out.resize(c.size());
  else
    out.size_to(c.size());
  out.energy = out.wxx = out.wxy = out.wyx = out.wyy = 0;
  out.contacts = out.deep_contacts = 0;
  out.min_r_over_d = std::numeric_limits<double>::infinity();
  out.crossed_i = out.crossed_j = -1;
  const bool ex = extras != Extras::No, gaps = extras == Extras::Gaps;
  if (gaps)
    out.min_gap.assign(c.size(), std::numeric_limits<double>::infinity());
  else
    out.min_gap.clear();
  // The near list is written in place (at most every pair is near, and a kernel may store a
  // block's worth past the last): sized to the pairs and a block first, cut to what was taken
  // after.
  detail::NearOut near;
  // (Empty lists may share a null data pointer: no pair is read then.)
  if (take && npairs > 0 && (take->first.data() == first || take->second.data() == second))
    throw Error(
        "compute_forces: the near list to take is the pair list being evaluated (it is "
        "rewritten while read)");
  if (take) {
    take->first.resize(npairs + kPairLanes), take->second.resize(npairs + kPairLanes);
    near = {take->reach, take->first.data(), take->second.data(), 0};
  }
  const bool as_it_goes = done && ordered && kernel == KernelKind::Fast && c.size() > done->above();
  if (kernel == KernelKind::Reference)
    detail::reference_forces(c, first, second, npairs, ex, gaps, out, take ? &near : nullptr);
  else
    detail::fast_forces(c, first, second, npairs, ex, gaps, out, take ? &near : nullptr,
                        as_it_goes ? done : nullptr);
  if (take) {
    take->first.resize(near.count), take->second.resize(near.count);
    take->ordered = ordered;
  }
  if (done && !as_it_goes) (*done)(0, c.size());
}

}  // namespace

PairWindow pair_window(const std::vector<std::int32_t>& first,
                       const std::vector<std::int32_t>& second, std::size_t n) {
  PairWindow w;
  const std::size_t np = std::min(first.size(), second.size());
  if (n > std::size_t(std::numeric_limits<std::int32_t>::max())) return w;
  const std::int32_t* f = first.data();
  const std::int32_t* s = second.data();
  // Branch-free loops that vectorise (at a take this runs over the new near list: one pass of
  // 8 bytes a pair). Partners more than half the particles apart: across the box's edge in y.
  const std::int32_t nn = std::int32_t(n), half = nn / 2;
  std::int32_t far = nn, bad = 0;
  for (std::size_t p = 0; p < np; ++p) {
    far = std::min(far, std::int64_t(s[p]) - f[p] > half ? s[p] : nn);  // no overflow on bad input
    bad |= (f[p] < 0) | (s[p] < 0) | (f[p] >= nn) | (s[p] >= nn);
  }
  if (bad) return w;
  if (far < nn) far = far / std::int32_t(PairWindow::kAlign) * std::int32_t(PairWindow::kAlign);
  std::int32_t span = 0;
  // The indices below far of pairs [0, m) of a block: largest and smallest.
  const auto extent = [far, nn](const std::int32_t* bf, const std::int32_t* bs, std::size_t m,
                                std::int32_t& top, std::int32_t& low) {
    top = 0, low = nn;
    for (std::size_t k = 0; k < m; ++k) {
      top = std::max(top, std::max(bf[k] < far ? bf[k] : 0, bs[k] < far ? bs[k] : 0));
      low = std::min(low, std::min(bf[k] < far ? bf[k] : nn, bs[k] < far ? bs[k] : nn));
    }
  };
  std::size_t b = 0;
#if defined(__AVX512F__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12, inside the intrinsics
  // Whole blocks 16 lanes at a time, the largest span and any index below its block's first
  // kept per lane (no reduction per block).
  static_assert(kPairLanes % 16 == 0, "blocks of whole vectors");
  const __m512i vfar = _mm512_set1_epi32(far), vnn = _mm512_set1_epi32(nn);
  __m512i most = _mm512_setzero_si512();
  __mmask16 below = 0;
  for (; b + kPairLanes <= np; b += kPairLanes) {
    const __m512i lo = _mm512_set1_epi32(f[b]);
    __m512i top = _mm512_setzero_si512(), low = vnn;
    for (std::size_t g = 0; g < std::size_t(kPairLanes); g += 16) {
      const __m512i vf = _mm512_loadu_si512(f + b + g), vs = _mm512_loadu_si512(s + b + g);
      const __mmask16 mf = _mm512_cmplt_epi32_mask(vf, vfar),
                      ms = _mm512_cmplt_epi32_mask(vs, vfar);
      top = _mm512_mask_max_epi32(_mm512_mask_max_epi32(top, mf, top, vf), ms, top, vs);
      low = _mm512_mask_min_epi32(_mm512_mask_min_epi32(low, mf, low, vf), ms, low, vs);
    }
    most = _mm512_max_epi32(most, _mm512_sub_epi32(top, lo));
    below |= _mm512_cmplt_epi32_mask(low, lo);
  }
  if (below) return w;  // not ordered
  span = _mm512_reduce_max_epi32(most);
#pragma GCC diagnostic pop
#endif
  for (; b < np; b += kPairLanes) {
    std::int32_t top, low;
    extent(f + b, s + b, std::min<std::size_t>(kPairLanes, np - b), top, low);
    if (low < f[b]) return w;  // not ordered
    span = std::max(span, top - f[b]);
  }
  w.far_from = std::size_t(far), w.span = std::size_t(span);
  return w;
}

void compute_forces(const Configuration& c, const std::vector<std::int32_t>& first,
                    const std::vector<std::int32_t>& second, KernelKind kernel, Extras extras,
                    ForceResult& out, NearList* take) {
  forces_over(c, first.data(), second.data(), first.size(), kernel, extras, out, take, false,
              nullptr);
}

void compute_forces(const Configuration& c, const NeighborList& nl, KernelKind kernel,
                    Extras extras, ForceResult& out, NearList* take, const ForcesDone* done) {
  forces_over(c, nl.first().data(), nl.second().data(), nl.size(), kernel, extras, out, take, true,
              done);
}

void compute_forces(const Configuration& c, const NearList& near, KernelKind kernel, Extras extras,
                    ForceResult& out, const ForcesDone* done) {
  forces_over(c, near.first.data(), near.second.data(), near.size(), kernel, extras, out, nullptr,
              near.ordered, done);
}

}  // namespace sphero
