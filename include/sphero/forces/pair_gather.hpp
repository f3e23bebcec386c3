#pragma once
// The particle data of a block of pairs, gathered into lane arrays (pair_lanes.hpp): the fast
// force kernel's and the contact analysis' way in. Each particle's data is first packed into one
// 64-byte record, so that a lane needs one cache line per particle; with AVX-512 the gather is an
// 8x8 transpose of 8 records into 8 lanes, elsewhere a scalar copy (the same values either way).
#include <cstdint>
#include <vector>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "sphero/core/lane_math.hpp"
#include "sphero/forces/pair_lanes.hpp"
#include "sphero/geometry/configuration.hpp"

namespace sphero {

struct alignas(64) ParticleRecord {
  double x, y, ux, uy, A, R, pad0, pad1;
};

namespace lane_gather {
#if defined(__AVX512F__)
// GCC 12 reports the _mm512_undefined_pd() inside some intrinsics as maybe uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// Loads the 64-byte records of 8 particles and transposes them (8x8, the two pad rows dropped)
// into 8 lanes of the lane arrays: whole-vector stores, so the compute loop's vector loads are
// forwarded (scalar stores read back as a vector stall on store forwarding).
inline void gather8(const ParticleRecord* p, const std::int32_t* idx, double* x, double* y,
                    double* ux, double* uy, double* A, double* R) {
  __m512d r[8];
  for (int k = 0; k < 8; ++k) r[k] = _mm512_load_pd(&p[idx[k]].x);
  // Stage 1: interleave pairs of records: t0 = (x0 x1 ux0 ux1 A0 A1 . .), t1 = (y0 y1 uy0 ...).
  __m512d t[8];
  for (int k = 0; k < 8; k += 2) {
    t[k] = _mm512_unpacklo_pd(r[k], r[k + 1]);
    t[k + 1] = _mm512_unpackhi_pd(r[k], r[k + 1]);
  }
  // Stage 2: four records: a0 = (x0..x3 A0..A3), a1 = (ux0..ux3 . .), a2/a3 the same for y, R, uy.
  const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  const __m512d a0 = _mm512_permutex2var_pd(t[0], lo, t[2]);
  const __m512d a1 = _mm512_permutex2var_pd(t[0], hi, t[2]);
  const __m512d a2 = _mm512_permutex2var_pd(t[1], lo, t[3]);
  const __m512d a3 = _mm512_permutex2var_pd(t[1], hi, t[3]);
  const __m512d b0 = _mm512_permutex2var_pd(t[4], lo, t[6]);
  const __m512d b1 = _mm512_permutex2var_pd(t[4], hi, t[6]);
  const __m512d b2 = _mm512_permutex2var_pd(t[5], lo, t[7]);
  const __m512d b3 = _mm512_permutex2var_pd(t[5], hi, t[7]);
  // Stage 3: the low 256 bits of a with the low (0x44) or high (0xEE) 256 bits of b.
  _mm512_store_pd(x, _mm512_shuffle_f64x2(a0, b0, 0x44));
  _mm512_store_pd(A, _mm512_shuffle_f64x2(a0, b0, 0xEE));
  _mm512_store_pd(ux, _mm512_shuffle_f64x2(a1, b1, 0x44));
  _mm512_store_pd(y, _mm512_shuffle_f64x2(a2, b2, 0x44));
  _mm512_store_pd(R, _mm512_shuffle_f64x2(a2, b2, 0xEE));
  _mm512_store_pd(uy, _mm512_shuffle_f64x2(a3, b3, 0x44));
}

// The records of particles i..i+7 from the configuration's arrays: an 8x8 transpose (the pad
// rows zero) with whole-record stores; the scalar loop of 8-double stores costs about twice as
// much per particle.
inline void pack8(const double* x, const double* y, const double* ux, const double* uy,
                  const double* A, const double* R, ParticleRecord* out) {
  const __m512d zero = _mm512_setzero_pd();
  const __m512d r0 = _mm512_loadu_pd(x), r1 = _mm512_loadu_pd(y), r2 = _mm512_loadu_pd(ux),
                r3 = _mm512_loadu_pd(uy), r4 = _mm512_loadu_pd(A), r5 = _mm512_loadu_pd(R);
  // Stage 1: t0 = (x0 y0 x2 y2 x4 y4 x6 y6), t1 = (x1 y1 x3 y3 ...), the same for (ux, uy),
  // (A, R) and the pad rows.
  const __m512d t0 = _mm512_unpacklo_pd(r0, r1), t1 = _mm512_unpackhi_pd(r0, r1);
  const __m512d t2 = _mm512_unpacklo_pd(r2, r3), t3 = _mm512_unpackhi_pd(r2, r3);
  const __m512d t4 = _mm512_unpacklo_pd(r4, r5), t5 = _mm512_unpackhi_pd(r4, r5);
  // Stage 2: u0 = (x0 y0 x4 y4 ux0 uy0 ux4 uy4), u2 = the same for particles 2 and 6, ...
  const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t1, t3, 0x88);
  const __m512d u2 = _mm512_shuffle_f64x2(t0, t2, 0xdd), u3 = _mm512_shuffle_f64x2(t1, t3, 0xdd);
  const __m512d u4 = _mm512_shuffle_f64x2(t4, zero, 0x88),
                u5 = _mm512_shuffle_f64x2(t5, zero, 0x88);
  const __m512d u6 = _mm512_shuffle_f64x2(t4, zero, 0xdd),
                u7 = _mm512_shuffle_f64x2(t5, zero, 0xdd);
  // Stage 3: whole records (x y ux uy A R 0 0) of particles 0, 4, 1, 5, 2, 6, 3, 7.
  double* o = &out[0].x;
  _mm512_store_pd(o + 0, _mm512_shuffle_f64x2(u0, u4, 0x88));
  _mm512_store_pd(o + 32, _mm512_shuffle_f64x2(u0, u4, 0xdd));
  _mm512_store_pd(o + 8, _mm512_shuffle_f64x2(u1, u5, 0x88));
  _mm512_store_pd(o + 40, _mm512_shuffle_f64x2(u1, u5, 0xdd));
  _mm512_store_pd(o + 16, _mm512_shuffle_f64x2(u2, u6, 0x88));
  _mm512_store_pd(o + 48, _mm512_shuffle_f64x2(u2, u6, 0xdd));
  _mm512_store_pd(o + 24, _mm512_shuffle_f64x2(u3, u7, 0x88));
  _mm512_store_pd(o + 56, _mm512_shuffle_f64x2(u3, u7, 0xdd));
}

#pragma GCC diagnostic pop
#endif
}  // namespace lane_gather

// The records of particles [lo, hi) of c into to[0, hi - lo).
inline void pack_into(const Configuration& c, std::size_t lo, std::size_t hi, ParticleRecord* to) {
  std::size_t i = lo;
#if defined(__AVX512F__)
  for (; i + 8 <= hi; i += 8)
    lane_gather::pack8(&c.x[i], &c.y[i], &c.ux[i], &c.uy[i], &c.A[i], &c.R[i], &to[i - lo]);
#endif
  for (; i < hi; ++i) to[i - lo] = {c.x[i], c.y[i], c.ux[i], c.uy[i], c.A[i], c.R[i], 0.0, 0.0};
}

// The records of particles [lo, hi) of c into out[lo, hi).
inline void pack_range(const Configuration& c, ParticleRecord* out, std::size_t lo,
                       std::size_t hi) {
  pack_into(c, lo, hi, out + lo);
}

// The records of every particle of c.
inline void pack_records(const Configuration& c, std::vector<ParticleRecord>& out) {
  out.resize(c.size());
  pack_range(c, out.data(), 0, c.size());
}

// Lanes 0..kPairLanes-1 from pairs first[k], second[k], k < m (1 <= m <= kPairLanes): padding
// lanes repeat the first pair (callers read back only the first m).
SPHERO_ALWAYS_INLINE void gather_block(const ParticleRecord* p, const std::int32_t* first,
                                       const std::int32_t* second, int m, PairLanesIn& l) {
#if defined(__AVX512F__)
  const std::int32_t* fi = first;
  const std::int32_t* se = second;
  std::int32_t pad_i[kPairLanes], pad_j[kPairLanes];
  if (m < kPairLanes) {
    for (int k = 0; k < kPairLanes; ++k) pad_i[k] = fi[k < m ? k : 0], pad_j[k] = se[k < m ? k : 0];
    fi = pad_i, se = pad_j;
  }
  for (int g = 0; g < kPairLanes; g += 8) {
    lane_gather::gather8(p, fi + g, l.xi + g, l.yi + g, l.uxi + g, l.uyi + g, l.Ai + g, l.Ri + g);
    lane_gather::gather8(p, se + g, l.xj + g, l.yj + g, l.uxj + g, l.uyj + g, l.Aj + g, l.Rj + g);
  }
#else
  for (int k = 0; k < kPairLanes; ++k) {
    const int q = k < m ? k : 0;
    const ParticleRecord& pi = p[first[q]];
    const ParticleRecord& pj = p[second[q]];
    l.xi[k] = pi.x, l.yi[k] = pi.y, l.uxi[k] = pi.ux, l.uyi[k] = pi.uy, l.Ai[k] = pi.A,
    l.Ri[k] = pi.R;
    l.xj[k] = pj.x, l.yj[k] = pj.y, l.uxj[k] = pj.ux, l.uyj[k] = pj.uy, l.Aj[k] = pj.A,
    l.Rj[k] = pj.R;
  }
#endif
}

}  // namespace sphero
