// Fast kernel: pairs in blocks of kPairLanes, gathered into lane arrays and evaluated by the pair
// law in a loop that vectorises (pair_lanes.hpp); results are added in pair order, so forces,
// torques and sums have the bits of the reference kernel. Near-parallel touching rods (the
// midpoint rule) go to evaluate_contact, as in the reference kernel.
// The gather is pair_gather.hpp's; with AVX-512 the scatter of ordinary blocks is a transpose back
// to one 256-bit add per particle and pair (same order, same bits as the scalar loop, which
// remains the portable path).
// At large N nothing of one pass over the particles is in cache by the next: the records are
// packed just ahead of the pairs that read them (RecordPacker), and the particles are handed out
// as they are done (ForcesDone), so that the caller's pass over them follows close behind. With
// the list's window (PairWindow) records and sums live in a ring of slots (RingSlots) that stays
// in cache, instead of arrays over all particles.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "kernels.hpp"
#include "sphero/forces/contact.hpp"
#include "sphero/forces/pair_gather.hpp"

namespace sphero::detail {
namespace {

constexpr int kBlock = kPairLanes;

// Force, force, torque of one particle: one 256-bit read-modify-write per particle and pair.
struct alignas(32) Accum {
  double fx, fy, tau, pad;
};

#if defined(__AVX512F__)
// GCC 12 reports the _mm512_undefined_pd() inside some intrinsics as maybe uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// The extras of a block of ordinary lanes. The sums in pair order without branches: a lane that
// does not touch has en = 0 and fx = fy = 0 (as +-0), and adding a zero leaves a sum that is
// never -0 unchanged, so the bits equal those of adding the touching lanes only. The counts and
// the minimum of r/d do not depend on the order: whole vectors (lanes apart have r/d = inf). The
// per-particle gaps, only when asked for, lane by lane (a chain through memory where a particle
// repeats).
inline void add_extras(const PairLanesOut& lo, const std::int32_t* fi, const std::int32_t* se,
                       bool gaps, ForceResult& out) {
  double en = out.energy, wxx = out.wxx, wxy = out.wxy, wyx = out.wyx, wyy = out.wyy;
  for (int k = 0; k < kBlock; ++k) {
    en += lo.en[k];
    wxx += lo.dx[k] * lo.fx[k];
    wxy += lo.dx[k] * lo.fy[k];
    wyx += lo.dy[k] * lo.fx[k];
    wyy += lo.dy[k] * lo.fy[k];
  }
  out.energy = en, out.wxx = wxx, out.wxy = wxy, out.wyx = wyx, out.wyy = wyy;
  const __m512d zero = _mm512_setzero_pd(), deep = _mm512_set1_pd(0.05);
  __m512d min_rod = _mm512_set1_pd(out.min_r_over_d);
  int contacts = 0, deep_contacts = 0;
  for (int g = 0; g < kBlock; g += 8) {
    const __m512d rod = _mm512_load_pd(lo.rod + g);
    contacts += __builtin_popcount(_mm512_cmpneq_pd_mask(_mm512_load_pd(lo.touch + g), zero));
    deep_contacts += __builtin_popcount(_mm512_cmp_pd_mask(rod, deep, _CMP_LT_OQ));
    min_rod = _mm512_min_pd(rod, min_rod);  // the second operand where either is NaN
  }
  out.min_r_over_d = _mm512_reduce_min_pd(min_rod);
  out.contacts += contacts;
  out.deep_contacts += deep_contacts;
  if (!gaps) return;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double* gap = out.min_gap.data();
  for (int k = 0; k < kBlock; ++k) {
    const double r = lo.touch[k] != 0.0 ? lo.r[k] : kInf;
    double& gi = gap[fi[k]];
    gi = r < gi ? r : gi;
    double& gj = gap[se[k]];
    gj = r < gj ? r : gj;
  }
}

// The sums of particles i..i+7 into the result's arrays: the transpose back (Accum is 32-byte
// aligned: unaligned loads); the accumulators cleared for the next evaluation.
inline void unpack8(Accum* acc, double* fx, double* fy, double* tau) {
  double* a = &acc[0].fx;
  const __m512d a0 = _mm512_loadu_pd(a), a1 = _mm512_loadu_pd(a + 8), a2 = _mm512_loadu_pd(a + 16),
                a3 = _mm512_loadu_pd(a + 24);
  const __m512d zero = _mm512_setzero_pd();
  for (int k = 0; k < 32; k += 8) _mm512_storeu_pd(a + k, zero);
  const __m512i f = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13);  // (fx fx fx fx fy fy fy fy)
  const __m512i t = _mm512_setr_epi64(2, 6, 10, 14, 3, 7, 11, 15);
  const __m512d s0 = _mm512_permutex2var_pd(a0, f, a1), s1 = _mm512_permutex2var_pd(a0, t, a1);
  const __m512d s2 = _mm512_permutex2var_pd(a2, f, a3), s3 = _mm512_permutex2var_pd(a2, t, a3);
  _mm512_storeu_pd(fx, _mm512_shuffle_f64x2(s0, s2, 0x44));
  _mm512_storeu_pd(fy, _mm512_shuffle_f64x2(s0, s2, 0xEE));
  _mm512_storeu_pd(tau, _mm512_shuffle_f64x2(s1, s3, 0x44));
}

// Adds the forces and torques of 8 ordinary lanes to the accumulators, in pair order: the lane
// vectors transposed into one (fx, fy, tau, 0) vector per particle and pair.
inline void scatter8(Accum* acc, const std::int32_t* fi, const std::int32_t* se, const double* fx,
                     const double* fy, const double* ti, const double* tj) {
  const __m512d FX = _mm512_load_pd(fx), FY = _mm512_load_pd(fy);
  const __m512d zero = _mm512_setzero_pd();
  const __m512d sign = _mm512_set1_pd(-0.0);
  const __m512d NFX =
      _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(FX), _mm512_castpd_si512(sign)));
  const __m512d NFY =
      _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(FY), _mm512_castpd_si512(sign)));
  const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
  const __m512i hi = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
  // (fx0 fy0 ti0 0 | fx2 fy2 ti2 0), (fx4 ... | fx6 ...) from the even lanes, the same odd.
  auto rows = [&](__m512d a, __m512d b, __m512d t, __m512d* v) {
    const __m512d ab_e = _mm512_unpacklo_pd(a, b), ab_o = _mm512_unpackhi_pd(a, b);
    const __m512d t_e = _mm512_unpacklo_pd(t, zero), t_o = _mm512_unpackhi_pd(t, zero);
    v[0] = _mm512_permutex2var_pd(ab_e, lo, t_e);  // lanes 0, 2
    v[1] = _mm512_permutex2var_pd(ab_o, lo, t_o);  // lanes 1, 3
    v[2] = _mm512_permutex2var_pd(ab_e, hi, t_e);  // lanes 4, 6
    v[3] = _mm512_permutex2var_pd(ab_o, hi, t_o);  // lanes 5, 7
  };
  __m512d vi[4], vj[4];
  rows(FX, FY, _mm512_load_pd(ti), vi);
  rows(NFX, NFY, _mm512_load_pd(tj), vj);
  for (int k = 0; k < 8; ++k) {
    const int q = ((k >> 2) << 1) | (k & 1);  // which of the four vectors holds lane k
    const __m256d di = (k & 2) ? _mm512_extractf64x4_pd(vi[q], 1) : _mm512_castpd512_pd256(vi[q]);
    const __m256d dj = (k & 2) ? _mm512_extractf64x4_pd(vj[q], 1) : _mm512_castpd512_pd256(vj[q]);
    double* ai = &acc[fi[k]].fx;
    _mm256_store_pd(ai, _mm256_add_pd(_mm256_load_pd(ai), di));
    double* aj = &acc[se[k]].fx;
    _mm256_store_pd(aj, _mm256_add_pd(_mm256_load_pd(aj), dj));
  }
}
#pragma GCC diagnostic pop
#endif

// The near lanes of a block (the first m) appended to the near list in pair order. With AVX-512,
// 16 lanes at a time compressed in a register and stored whole (the room has kPairLanes to spare;
// Zen 4 runs a compress straight to memory in microcode, far slower); elsewhere without
// branches: every lane is written, the count moves past the near ones.
inline void append_near(const PairLanesOut& lo, const std::int32_t* fi, const std::int32_t* se,
                        int m, NearOut& near) {
  std::size_t q = near.count;
#if defined(__AVX512F__)
  const __m512d zero = _mm512_setzero_pd();
  for (int g = 0; g < m; g += 16) {
    const unsigned lanes = unsigned(std::min(16, m - g));
    const __mmask16 valid = __mmask16((1u << lanes) - 1u);
    const unsigned lo8 = _mm512_cmpneq_pd_mask(_mm512_load_pd(lo.near + g), zero);
    const unsigned hi8 = _mm512_cmpneq_pd_mask(_mm512_load_pd(lo.near + g + 8), zero);
    const __mmask16 keep = __mmask16((lo8 | (hi8 << 8)) & valid);
    // Masked loads: no lane past the list is read.
    const __m512i i = _mm512_maskz_compress_epi32(keep, _mm512_maskz_loadu_epi32(valid, fi + g));
    const __m512i j = _mm512_maskz_compress_epi32(keep, _mm512_maskz_loadu_epi32(valid, se + g));
    _mm512_storeu_si512(near.first + q, i);
    _mm512_storeu_si512(near.second + q, j);
    q += unsigned(__builtin_popcount(keep));
  }
#else
  for (int k = 0; k < m; ++k) {
    near.first[q] = fi[k], near.second[q] = se[k];
    q += lo.near[k] != 0.0;
  }
#endif
  near.count = q;
}

thread_local long long ring_count = 0;  // ring_evaluations()

// What a ring needs beyond a window's span: room for the particles not yet written out (the
// slab and the 8 of a transpose) and for the chunk of records packed ahead.
constexpr std::size_t kRingRoom = kForcesDoneSlab + 8 + PairWindow::kAlign + 8;

// Where a particle's record and sums are during an evaluation: in a ring of `size` slots (a
// power of two) for the particles below far_from, and in slots of their own above the ring for
// the rest (ForcesDone, PairWindow); every index of a block below far_from is at most limit (the
// window's span) above the block's first particle, which is checked: the ring is sized for it
// (kRingRoom). Or, with far_from = n and size >= n, at its index.
class RingSlots {
 public:
  RingSlots(std::size_t far_from, std::size_t size, std::size_t limit)
      : far_from_(far_from), size_(size), mask_(size - 1), limit_(limit) {}
  alignas(64) std::int32_t fi[kBlock], se[kBlock];
  std::int32_t top = 0;  // the largest index of the block below far_from (or 0)

  void block(const std::int32_t* first, const std::int32_t* second, int m) {
    const std::int32_t ff = std::int32_t(far_from_), off = std::int32_t(size_) - ff;
#if defined(__AVX512F__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12, inside the reduction
    const __m512i vff = _mm512_set1_epi32(ff), voff = _mm512_set1_epi32(off),
                  vmask = _mm512_set1_epi32(std::int32_t(mask_));
    __m512i most = _mm512_setzero_si512();
    for (int g = 0; g < m; g += 16) {
      const __mmask16 valid = __mmask16((1u << std::min(16, m - g)) - 1u);
      const __m512i i = _mm512_maskz_loadu_epi32(valid, first + g);
      const __m512i j = _mm512_maskz_loadu_epi32(valid, second + g);
      const __mmask16 fari = _mm512_cmpge_epi32_mask(i, vff),
                      farj = _mm512_cmpge_epi32_mask(j, vff);
      _mm512_store_si512(fi + g, _mm512_mask_add_epi32(_mm512_and_si512(i, vmask), fari, i, voff));
      _mm512_store_si512(se + g, _mm512_mask_add_epi32(_mm512_and_si512(j, vmask), farj, j, voff));
      most = _mm512_mask_max_epi32(most, valid & ~fari, most, i);
      most = _mm512_mask_max_epi32(most, valid & ~farj, most, j);
    }
    top = _mm512_reduce_max_epi32(most);
#pragma GCC diagnostic pop
#else
    top = 0;
    for (int k = 0; k < m; ++k) {
      const std::int32_t i = first[k], j = second[k];
      fi[k] = i < ff ? (i & std::int32_t(mask_)) : i + off;
      se[k] = j < ff ? (j & std::int32_t(mask_)) : j + off;
      top = std::max(top, std::max(i < ff ? i : 0, j < ff ? j : 0));
    }
#endif
    if (std::int64_t(top) - first[0] > std::int64_t(limit_))
      throw std::logic_error("fast kernel: the pairs of a block span particles " +
                             std::to_string(first[0]) + " to " + std::to_string(top) +
                             ", beyond the pair window it was given");
  }
  std::size_t of(std::size_t i) const {
    return i < far_from_ ? (i & mask_) : i - far_from_ + size_;
  }
  std::size_t far_from() const {
    return far_from_;
  }
  std::size_t size() const {
    return size_;
  }

 private:
  std::size_t far_from_, size_, mask_, limit_;
};

// The sums of particles [lo, hi) into the result's arrays (lo a multiple of 8) from index
// i - base on, the accumulators cleared. Particles i..i+7 (i a multiple of 8) have slots that
// follow each other.
void write_out(Accum* acc, const RingSlots& sl, std::size_t lo, std::size_t hi, std::size_t base,
               ForceResult& out) {
  std::size_t i = lo;
  double *fx = out.fx.data(), *fy = out.fy.data(), *tau = out.tau.data();
#if defined(__AVX512F__)
  for (; i + 8 <= hi; i += 8)
    unpack8(&acc[sl.of(i)], fx + (i - base), fy + (i - base), tau + (i - base));
#endif
  for (; i < hi; ++i) {
    Accum& a = acc[sl.of(i)];
    fx[i - base] = a.fx;
    fy[i - base] = a.fy;
    tau[i - base] = a.tau;
    a = Accum{0.0, 0.0, 0.0, 0.0};
  }
}

// The records (pair_gather.hpp), packed all at once, or (ahead: at large N, where the particles
// are handed out as they are done) just ahead of the pairs that read them: a record is then read
// back while it is in cache, and the configuration's lines it came from are still there for the
// caller's pass (ForcesDone). Particles below ahead_ are packed, and a particle beyond ahead_ +
// kFar (a partner across the box's edge in y) is packed with its chunk alone. Any order of pairs
// works, and a record packed twice is the same record. With a ring (RingSlots) the particles
// from far_from on are packed first, into their own slots, and the others ahead into the ring,
// each over the slot of the particle one ring before it, which no later pair reads.
class RecordPacker {
 public:
  static constexpr std::size_t kChunk = PairWindow::kAlign, kFar = 4096;

  RecordPacker(const Configuration& c, std::vector<ParticleRecord>& records, bool ahead,
               const RingSlots* ring = nullptr)
      : c_(c), rec_(records), n_(c.size()), ring_(ring) {
    const std::size_t slots = ring ? ring->size() + (n_ - ring->far_from()) : n_;
    if (rec_.size() < slots) rec_.resize(slots);
    if (ring) {
      pack_into(c_, ring->far_from(), n_, &rec_[ring->size()]);
      end_ = ring->far_from();
    } else if (!ahead) {
      pack_range(c_, rec_.data(), 0, n_);
      ahead_ = n_;
    } else {
      far_.assign(n_ / kChunk + 1, 0);
    }
  }
  const ParticleRecord* data() const { return rec_.data(); }

  // Before the block whose largest index below far_from is top (with a ring).
  void before_ring(std::int32_t top) {
    const std::size_t to = std::min(end_, (std::size_t(top) + kChunk) / kChunk * kChunk);
    for (std::size_t q = ahead_; q < to; q += kChunk)
      pack_into(c_, q, std::min(end_, q + kChunk), &rec_[ring_->of(q)]);
    ahead_ = std::max(ahead_, to);
  }

  // Before the m pairs (first[k], second[k]) are gathered.
  void before(const std::int32_t* first, const std::int32_t* second, int m) {
    if (ahead_ >= n_) return;
    std::int32_t top = 0;
#if defined(__AVX512F__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12, inside the reduction
    __m512i most = _mm512_setzero_si512();
    for (int g = 0; g < m; g += 16) {
      const __mmask16 valid = __mmask16((1u << std::min(16, m - g)) - 1u);
      most = _mm512_max_epi32(most, _mm512_max_epi32(_mm512_maskz_loadu_epi32(valid, first + g),
                                                     _mm512_maskz_loadu_epi32(valid, second + g)));
    }
    top = _mm512_reduce_max_epi32(most);
#pragma GCC diagnostic pop
#else
    for (int k = 0; k < m; ++k) top = std::max(top, std::max(first[k], second[k]));
#endif
    const std::size_t t = std::size_t(top);
    if (t < ahead_) return;
    if (t < ahead_ + kFar) return advance(t + 1);
    std::size_t need = 0;
    for (int k = 0; k < 2 * m; ++k) {
      const std::size_t i = std::size_t(k < m ? first[k] : second[k - m]);
      if (i < ahead_) continue;
      if (i < ahead_ + kFar) {
        need = std::max(need, i + 1);
      } else if (!far_[i / kChunk]) {
        far_[i / kChunk] = 1;
        pack_chunk(i / kChunk * kChunk);
      }
    }
    if (need > 0) advance(need);
  }

 private:
  void pack_chunk(std::size_t lo) {
    pack_range(c_, rec_.data(), lo, std::min(n_, lo + kChunk));
  }
  void advance(std::size_t need) {
    const std::size_t to = std::min(n_, (need + kChunk - 1) / kChunk * kChunk);
    for (std::size_t q = ahead_; q < to; q += kChunk)
      if (!far_[q / kChunk]) pack_chunk(q);
    ahead_ = to;
  }

  const Configuration& c_;
  std::vector<ParticleRecord>& rec_;
  const std::size_t n_;
  const RingSlots* ring_;
  std::size_t ahead_ = 0;
  std::size_t end_ = 0;             // with a ring: far_from
  std::vector<unsigned char> far_;  // chunks packed as far ones
};

// The pair loop, with the records and sums where `sl` keeps them (in the ring or not).
void run_pairs(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
               std::size_t npairs, bool extras, bool gaps, ForceResult& out, NearOut* near,
               const ForcesDone* done, bool ring, RingSlots& sl, RecordPacker& packer,
               std::vector<Accum>& accs) {
  const std::size_t n = c.size();
  const ImageFrame frame(c.box);
  PairLanesIn l;
  PairLanesOut lo;
  Accum* acc = accs.data();
  // Particles [0, written) are written out (and handed to done).
  std::size_t written = 0;
  const bool slab_sums = done && done->slab_sums();
  for (std::size_t b = 0; b < npairs; b += kBlock) {
    const int m = int(std::min<std::size_t>(kBlock, npairs - b));
    if (done) {
      // The pairs left have first >= first[b] and second > first: particles below are done.
      const std::size_t upto = std::size_t(first[b]) & ~std::size_t(7);
      if (upto >= written + kForcesDoneSlab) {
        write_out(acc, sl, written, upto, slab_sums ? written : 0, out);
        (*done)(written, upto);
        written = upto;
      }
    }
    // The slots of the block's pairs: their indices but in a ring.
    const std::int32_t* fi = first + b;
    const std::int32_t* se = second + b;
    if (ring) {
      sl.block(fi, se, m);
      packer.before_ring(sl.top);
      fi = sl.fi, se = sl.se;
    } else {
      packer.before(fi, se, m);
    }
    gather_block(packer.data(), fi, se, m, l);
    if (near) {
      if (extras)
        evaluate_lanes<true, true>(&l, &lo, frame, near->reach);
      else
        evaluate_lanes<false, true>(&l, &lo, frame, near->reach);
      append_near(lo, first + b, second + b, m, *near);
    } else if (extras) {
      evaluate_lanes<true>(&l, &lo, frame);
    } else {
      evaluate_lanes<false>(&l, &lo, frame);
    }
#if defined(__AVX512F__)
    if (m == kBlock) {
      // Blocks with only ordinary lanes (nearly all): no per-lane tests.
      __mmask8 special = 0;
      for (int g = 0; g < kBlock; g += 8)
        special |= _mm512_cmpneq_pd_mask(_mm512_load_pd(lo.flag + g), _mm512_setzero_pd());
      if (!special) {
        for (int g = 0; g < kBlock; g += 8)
          scatter8(acc, fi + g, se + g, lo.fx + g, lo.fy + g, lo.ti + g, lo.tj + g);
        if (extras) add_extras(lo, first + b, second + b, gaps, out);
        continue;
      }
    }
#endif
    for (int k = 0; k < m; ++k) {
      const std::int32_t i = first[b + k], j = second[b + k];
      double fx = lo.fx[k], fy = lo.fy[k], ti = lo.ti[k], tj = lo.tj[k];
      double en = 0, r = 0, dx = 0, dy = 0;
      bool touch = false;
      if (lo.flag[k] == kLaneCrossed) {
        if (out.crossed_i < 0) out.crossed_i = i, out.crossed_j = j;
        continue;
      }
      if (lo.flag[k] == kLaneSpecial) {
        dx = l.xi[k] - l.xj[k], dy = l.yi[k] - l.yj[k];
        frame.nearest_image(dx, dy);
        Contact ct;
        const ContactStatus st =
            evaluate_contact({dx, dy, l.uxi[k], l.uyi[k], l.uxj[k], l.uyj[k], l.Ai[k], l.Aj[k]},
                             l.Ri[k], l.Rj[k], ct);
        if (st == ContactStatus::Crossed) {
          if (out.crossed_i < 0) out.crossed_i = i, out.crossed_j = j;
          continue;
        }
        fx = ct.fx, fy = ct.fy, ti = ct.torque_i, tj = ct.torque_j, en = ct.energy, r = ct.r;
        touch = true;
      } else if (extras) {
        en = lo.en[k], r = lo.r[k], dx = lo.dx[k], dy = lo.dy[k], touch = lo.touch[k] != 0.0;
      }
      Accum& ai = acc[fi[k]];
      ai.fx += fx, ai.fy += fy, ai.tau += ti;
      Accum& aj = acc[se[k]];
      aj.fx -= fx, aj.fy -= fy, aj.tau += tj;
      if (extras && touch) {
        out.energy += en;
        out.wxx += dx * fx;
        out.wxy += dx * fy;
        out.wyx += dy * fx;
        out.wyy += dy * fy;
        ++out.contacts;
        const double rod = r / (l.Ri[k] + l.Rj[k]);
        if (rod < 0.05) ++out.deep_contacts;
        if (rod < out.min_r_over_d) out.min_r_over_d = rod;
        if (gaps && r < out.min_gap[i]) out.min_gap[i] = r;
        if (gaps && r < out.min_gap[j]) out.min_gap[j] = r;
      }
    }
  }
  write_out(acc, sl, written, n, slab_sums ? written : 0, out);
  if (done) (*done)(written, n);
}

}  // namespace

void fast_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                 std::size_t npairs, bool extras, bool gaps, ForceResult& out, NearOut* near,
                 const ForcesDone* done) {
  const std::size_t n = c.size();
  const PairWindow* w = done ? done->window() : nullptr;
  const std::size_t ring = w ? ring_slots(n, *w) : 0;
  thread_local std::vector<ParticleRecord> records;
  // Every accumulator is +0 after a completed evaluation (write_out clears what it reads): a
  // pass over them is needed only where the last one stopped early.
  thread_local std::vector<Accum> acc;
  thread_local bool acc_clear = false;
  const std::size_t slots = ring ? ring + (n - w->far_from) : n;
  if (!acc_clear)
    acc.assign(std::max(slots, acc.size()), Accum{0.0, 0.0, 0.0, 0.0});
  else if (acc.size() < slots)
    acc.resize(slots, Accum{0.0, 0.0, 0.0, 0.0});
  acc_clear = false;
  std::size_t whole = 1;
  while (whole < n) whole *= 2;
  RingSlots sl = ring ? RingSlots(w->far_from, ring, w->span)
                      : RingSlots(n, whole, std::numeric_limits<std::int32_t>::max());
  RecordPacker packer(c, records, done != nullptr, ring ? &sl : nullptr);
  ring_count += ring != 0;
  run_pairs(c, first, second, npairs, extras, gaps, out, near, done, ring != 0, sl, packer, acc);
  acc_clear = true;
}

}  // namespace sphero::detail

namespace sphero {

std::size_t ring_slots(std::size_t n, const PairWindow& w) {
  using detail::kRingRoom;
  if (!w.any() || w.far_from > n || (w.far_from % PairWindow::kAlign != 0 && w.far_from != n))
    return 0;
  std::size_t ring = 1024;
  while (ring < w.span + kRingRoom) ring *= 2;
  return ring + (n - w.far_from) <= n / 2 ? ring : 0;  // else whole arrays are about as small
}

long long ring_evaluations() {
  return detail::ring_count;
}

}  // namespace sphero
