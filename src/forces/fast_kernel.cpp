// Fast kernel: pairs in blocks of kBlock, gathered into lane arrays, the whole pair law evaluated
// branch-free (four-candidate distance, crossing test, force, torques) so that the compute loop
// vectorises; results are scattered in pair order, so sums are in the same order as the
// reference kernel. Near-parallel touching rods (the midpoint rule) go to the contact law.
#include <algorithm>
#include <cmath>

#include "kernels.hpp"
#include "sphero/forces/contact.hpp"

namespace sphero::detail {
namespace {

constexpr int kBlock = 16;

struct alignas(64) Packed {
  double x, y, ux, uy, A, R, pad0, pad1;
};
// Force, force, torque of one particle: one 256-bit read-modify-write per particle and pair.
struct alignas(32) Accum {
  double fx, fy, tau, pad;
};

// Round to nearest (even) without a library call: valid for |v| < 2^51.
inline double round_fast(double v) {
  constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52
  return (v + kMagic) - kMagic;
}
inline double clampd(double v, double lo, double hi) {
  return std::min(std::max(v, lo), hi);
}

struct LanesIn {
  alignas(64) double xi[kBlock], yi[kBlock], uxi[kBlock], uyi[kBlock], Ai[kBlock], Ri[kBlock];
  alignas(64) double xj[kBlock], yj[kBlock], uxj[kBlock], uyj[kBlock], Aj[kBlock], Rj[kBlock];
  alignas(64) double valid[kBlock];
};
// flag: 0 ordinary lane (forces already masked to zero when apart), kSpecial near-parallel
// touching rods (the contact law's midpoint rule), kCrossed crossed spines. The energy, distance,
// image and contact outputs are written only when the extras are wanted.
constexpr double kSpecial = 1.0, kCrossed = 2.0;
struct LanesOut {
  alignas(64) double fx[kBlock], fy[kBlock], ti[kBlock], tj[kBlock], flag[kBlock];
  alignas(64) double en[kBlock], dxo[kBlock], dyo[kBlock], r[kBlock], touch[kBlock];
};

// Separate input and output blocks behind restrict pointers: the compiler then vectorises the
// loop without a run-time alias check (which it otherwise fails, falling back to scalar code).
template <bool kExtras>
void compute_lanes(const LanesIn* __restrict in, LanesOut* __restrict out, double L, double invL,
                   double gL) {
  const LanesIn& l = *in;
  LanesOut& o = *out;
  for (int k = 0; k < kBlock; ++k) {
    double dy = l.yi[k] - l.yj[k];
    const double kk = round_fast(dy * invL);
    dy -= kk * L;
    double dx = l.xi[k] - l.xj[k] - kk * gL;
    dx -= L * round_fast(dx * invL);
    const double uxi = l.uxi[k], uyi = l.uyi[k], uxj = l.uxj[k], uyj = l.uyj[k];
    const double Ai = l.Ai[k], Aj = l.Aj[k];
    const double sin_ij = uxi * uyj - uyi * uxj;
    const double cos_ij = uxi * uxj + uyi * uyj;
    const double asin = std::abs(sin_ij);
    const double cj = uxj * dy - uyj * dx;
    const double ci = uxi * dy - uyi * dx;
    const bool x_cross = (std::abs(cj) < Ai * asin) & (std::abs(ci) < Aj * asin);
    const double dj = dx * uxj + dy * uyj;  // d . u_j
    const double di = dx * uxi + dy * uyi;  // d . u_i
    // Candidates 1, 2: the ends s = +-A_i of i against spine j.
    const double t1 = clampd(dj + Ai * cos_ij, -Aj, Aj);
    const double w1x = dx + Ai * uxi - t1 * uxj, w1y = dy + Ai * uyi - t1 * uyj;
    const double q1 = w1x * w1x + w1y * w1y;
    const double t2 = clampd(dj - Ai * cos_ij, -Aj, Aj);
    const double w2x = dx - Ai * uxi - t2 * uxj, w2y = dy - Ai * uyi - t2 * uyj;
    const double q2 = w2x * w2x + w2y * w2y;
    // Candidates 3, 4: the ends t = +-A_j of j against spine i.
    const double s3 = clampd(-di + Aj * cos_ij, -Ai, Ai);
    const double w3x = dx + s3 * uxi - Aj * uxj, w3y = dy + s3 * uyi - Aj * uyj;
    const double q3 = w3x * w3x + w3y * w3y;
    const double s4 = clampd(-di - Aj * cos_ij, -Ai, Ai);
    const double w4x = dx + s4 * uxi + Aj * uxj, w4y = dy + s4 * uyi + Aj * uyj;
    const double q4 = w4x * w4x + w4y * w4y;
    double q = q1, s = Ai, t = t1, wx = w1x, wy = w1y;
    const bool b2 = q2 < q;
    q = b2 ? q2 : q, s = b2 ? -Ai : s, t = b2 ? t2 : t, wx = b2 ? w2x : wx, wy = b2 ? w2y : wy;
    const bool b3 = q3 < q;
    q = b3 ? q3 : q, s = b3 ? s3 : s, t = b3 ? Aj : t, wx = b3 ? w3x : wx, wy = b3 ? w3y : wy;
    const bool b4 = q4 < q;
    q = b4 ? q4 : q, s = b4 ? s4 : s, t = b4 ? -Aj : t, wx = b4 ? w4x : wx, wy = b4 ? w4y : wy;
    const double r = std::sqrt(q);
    const bool valid = l.valid[k] != 0.0;
    // Touching or collinear overlap to rounding (as closest_points: r <= crossing_distance).
    const double tol = kCrossingTolerance * (1.0 + std::abs(dx) + std::abs(dy) + Ai + Aj);
    const bool cross = valid & (x_cross | (r <= tol));
    const double dd = l.Ri[k] + l.Rj[k];
    const bool touching = valid & !cross & (r < dd);
    const double rs = touching ? r : 1.0;  // keeps the masked lanes finite
    const double inv_r = 1.0 / rs, inv_d = 1.0 / dd;
    const double nx = wx * inv_r, ny = wy * inv_r;
    const double ov = 1.0 - r * inv_d;
    const double fm = touching ? ov * inv_d : 0.0;
    const double fx = fm * nx, fy = fm * ny;
    o.fx[k] = fx;
    o.fy[k] = fy;
    o.ti[k] = s * (uxi * fy - uyi * fx);
    o.tj[k] = -t * (uxj * fy - uyj * fx);
    const bool special = touching & (asin < kParallelSin) & (Ai > 0.0) & (Aj > 0.0);
    o.flag[k] = cross ? kCrossed : (special ? kSpecial : 0.0);
    if (kExtras) {
      o.en[k] = touching ? 0.5 * ov * ov : 0.0;
      o.dxo[k] = dx;
      o.dyo[k] = dy;
      o.r[k] = r;
      o.touch[k] = touching ? 1.0 : 0.0;
    }
  }
}

}  // namespace

void fast_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                 std::size_t npairs, bool extras, ForceResult& out) {
  const std::size_t n = c.size();
  thread_local std::vector<Packed> packed;
  packed.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    packed[i] = {c.x[i], c.y[i], c.ux[i], c.uy[i], c.A[i], c.R[i], 0.0, 0.0};
  const double L = c.box.L, invL = 1.0 / L, gL = c.box.gamma * L;
  LanesIn l;
  LanesOut lo;
  thread_local std::vector<Accum> acc;
  acc.assign(n, Accum{0.0, 0.0, 0.0, 0.0});
  for (std::size_t b = 0; b < npairs; b += kBlock) {
    const int m = int(std::min<std::size_t>(kBlock, npairs - b));
    for (int k = 0; k < kBlock; ++k) {
      // Padding lanes repeat the block's first pair, masked off.
      const std::size_t pk = b + std::size_t(k < m ? k : 0);
      const Packed& pi = packed[first[pk]];
      const Packed& pj = packed[second[pk]];
      l.xi[k] = pi.x, l.yi[k] = pi.y, l.uxi[k] = pi.ux, l.uyi[k] = pi.uy, l.Ai[k] = pi.A,
      l.Ri[k] = pi.R;
      l.xj[k] = pj.x, l.yj[k] = pj.y, l.uxj[k] = pj.ux, l.uyj[k] = pj.uy, l.Aj[k] = pj.A,
      l.Rj[k] = pj.R;
      l.valid[k] = k < m ? 1.0 : 0.0;
    }
    if (extras)
      compute_lanes<true>(&l, &lo, L, invL, gL);
    else
      compute_lanes<false>(&l, &lo, L, invL, gL);
    for (int k = 0; k < m; ++k) {
      const std::int32_t i = first[b + k], j = second[b + k];
      double fx = lo.fx[k], fy = lo.fy[k], ti = lo.ti[k], tj = lo.tj[k];
      double en = 0, r = 0, dx = 0, dy = 0;
      if (lo.flag[k] != 0.0) {
        if (lo.flag[k] == kCrossed) {
          if (out.crossed_i < 0) out.crossed_i = i, out.crossed_j = j;
          continue;
        }
        dx = l.xi[k] - l.xj[k], dy = l.yi[k] - l.yj[k];
        c.box.nearest_image(dx, dy);
        Contact ct;
        const ContactStatus st = evaluate_contact(
            {dx, dy, l.uxi[k], l.uyi[k], l.uxj[k], l.uyj[k], l.Ai[k], l.Aj[k]}, l.Ri[k], l.Rj[k],
            ct);
        if (st == ContactStatus::Crossed) {
          if (out.crossed_i < 0) out.crossed_i = i, out.crossed_j = j;
          continue;
        }
        if (st == ContactStatus::Apart) continue;
        fx = ct.fx, fy = ct.fy, ti = ct.torque_i, tj = ct.torque_j, en = ct.energy, r = ct.r;
      } else if (extras) {
        en = lo.en[k], r = lo.r[k], dx = lo.dxo[k], dy = lo.dyo[k];
      }
      Accum& ai = acc[i];
      ai.fx += fx, ai.fy += fy, ai.tau += ti, ai.pad += 0.0;
      Accum& aj = acc[j];
      aj.fx -= fx, aj.fy -= fy, aj.tau += tj, aj.pad -= 0.0;
      if (extras && (lo.touch[k] != 0.0 || lo.flag[k] == kSpecial)) {
        out.energy += en;
        out.wxx += dx * fx;
        out.wxy += dx * fy;
        out.wyx += dy * fx;
        out.wyy += dy * fy;
        ++out.contacts;
        const double rod = r / (l.Ri[k] + l.Rj[k]);
        if (rod < 0.05) ++out.deep_contacts;
        if (rod < out.min_r_over_d) out.min_r_over_d = rod;
        if (r < out.min_gap[i]) out.min_gap[i] = r;
        if (r < out.min_gap[j]) out.min_gap[j] = r;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    out.fx[i] += acc[i].fx;
    out.fy[i] += acc[i].fy;
    out.tau[i] += acc[i].tau;
  }
}

}  // namespace sphero::detail
