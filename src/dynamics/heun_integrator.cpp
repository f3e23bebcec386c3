#include "sphero/dynamics/heun_integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>

#include "sphero/core/error.hpp"
#include "sphero/core/lane_math.hpp"
#include "sphero/geometry/particle_order.hpp"

namespace sphero {

namespace {

// The small-angle rotation of rotate_unit (|a| < 0.05; the caller redoes larger angles).
inline void rotate_small(double ux, double uy, double a, double& ox, double& oy) {
  const double a2 = a * a;
  constexpr double k6 = 1.0 / 6, k20 = 1.0 / 20, k42 = 1.0 / 42, k72 = 1.0 / 72;
  constexpr double k2 = 0.5, k12 = 1.0 / 12, k30 = 1.0 / 30, k56 = 1.0 / 56, k90 = 1.0 / 90;
  const double s = a * (1 - a2 * k6 * (1 - a2 * k20 * (1 - a2 * k42 * (1 - a2 * k72))));
  const double c = 1 - a2 * k2 * (1 - a2 * k12 * (1 - a2 * k30 * (1 - a2 * k56 * (1 - a2 * k90))));
  const double x = c * ux - s * uy, y = s * ux + c * uy;
  const double fix = 0.5 * (3.0 - (x * x + y * y));
  ox = x * fix;
  oy = y * fix;
}

}  // namespace

void rotate_all(const double* ux, const double* uy, const double* a, double* ox, double* oy,
                std::size_t n) {
  int big = 0;
  for (std::size_t i = 0; i < n; ++i) {
    rotate_small(ux[i], uy[i], a[i], ox[i], oy[i]);
    big |= !(std::abs(a[i]) < 0.05);  // also catches NaN
  }
  if (!big) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(a[i]) < 0.05) continue;
    ox[i] = ux[i], oy[i] = uy[i];
    rotate_unit(ox[i], oy[i], a[i]);
  }
}

HeunIntegrator::HeunIntegrator(const IntegratorParams& p, const Configuration& initial,
                               double strain, long long step)
    : p_(p), cfg_(initial), nl_(p.skin), strain_(strain), step_(step) {
  init_workspace();
  order_ = identity_order(cfg_.size());
  if (p_.reorder != IntegratorParams::Reorder::Off) reorder(cfg_);
  nl_.build(cfg_, strain_);
  list_built();
}

HeunIntegrator::HeunIntegrator(const IntegratorParams& p, const DynamicState& s)
    : p_(p), cfg_(s.config), nl_(p.skin), strain_(s.strain), step_(s.step) {
  init_workspace();
  dnx_ = s.dnx;
  dny_ = s.dny;
  order_ = s.order.empty() ? identity_order(cfg_.size()) : s.order;
  if (!is_permutation(order_, cfg_.size()))
    throw Error("integrator: the saved particle order is not a permutation of the " +
                std::to_string(cfg_.size()) + " particles");
  nl_.restore(cfg_, s.list_ref);
  list_built();
}

// The pair windows (PairWindow) of the lists, for the force evaluations that hand out
// particles in slabs: of the neighbour list after each build, of the near list after each take.
void HeunIntegrator::list_built() {
  const std::size_t n = cfg_.size();
  nl_window_ = n > p_.slabs_above ? pair_window(nl_.first(), nl_.second(), n) : PairWindow{};
  near_window_ = PairWindow{};
}

void HeunIntegrator::near_taken() {
  const std::size_t n = cfg_.size();
  near_window_ = n > p_.slabs_above ? pair_window(near_.first, near_.second, n) : PairWindow{};
}

void HeunIntegrator::init_workspace() {
  const std::size_t n = cfg_.size();
  mob_ = Mobility::of(cfg_);
  pred_ = cfg_;
  dnx_.assign(n, 0.0), dny_.assign(n, 0.0), pdnx_.assign(n, 0.0), pdny_.assign(n, 0.0);
  f1_.resize(n), f2_.resize(n), k1_.resize(n), k2_.resize(n);
  motion_.assign(n, 0.0);
  near_.reach = p_.near_reach;
  near_.valid = false;
}

// Sorts every per-particle array along the cell grid of `by` (the configuration the list is built
// from next, in the new order): at the start of a step, or at the predictor, where the first
// stage's forces are carried along (the observer has seen them already).
void HeunIntegrator::reorder(const Configuration& by) {
  const std::vector<std::int32_t> perm = cell_order(by, p_.skin);
  if (perm.empty()) return;
  bool moved = false;
  for (std::size_t k = 0; k < perm.size() && !moved; ++k) moved = perm[k] != std::int32_t(k);
  if (!moved) return;
  gather(cfg_, perm);
  gather(pred_, perm);
  gather(order_, perm);
  std::vector<double> s;
  for (std::vector<double>* v : {&dnx_, &dny_, &pdnx_, &pdny_, &f1_.fx, &f1_.fy, &f1_.tau})
    gather(*v, perm, s);
  mob_ = Mobility::of(cfg_);  // a function of each particle's shape: the same bits as gathered
  have_motion_ = false;
  ++reorders_;
}

DynamicState HeunIntegrator::state() const {
  return {cfg_, strain_, step_, dnx_, dny_, nl_.reference(), order_};
}

Configuration HeunIntegrator::user_configuration() const {
  return in_user_labels(cfg_, order_);
}

void HeunIntegrator::check_finite_for_build(const Configuration& c, const std::vector<double>& dnx,
                                            const std::vector<double>& dny, int stage) const {
  // Guards the build against non-finite input. The bound does not see every NaN (it does not read
  // positions): step() checks every stage as well.
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c.x[i]) || !std::isfinite(c.y[i]) || !std::isfinite(c.ux[i]) ||
        !std::isfinite(c.uy[i]) || !std::isfinite(dnx[i]) || !std::isfinite(dny[i])) {
      std::ostringstream m;
      m.precision(17);
      m << "integrator: non-finite state of particle " << order_[i] << " (x=" << c.x[i]
        << ", y=" << c.y[i] << ", ux=" << c.ux[i] << ", uy=" << c.uy[i] << ") at step " << step_
        << " (stage " << stage << "), strain " << strain_;
      throw RunError(m.str(), step_, strain_);
    }
  }
}

namespace {

// v is infinite or NaN (a compare, so that the loops below vectorise). The loops test the sum of
// a particle's new values: it is inf or NaN when any of them is (they are far below overflow).
inline int nonfinite(double v) {
  return !(std::abs(v) <= std::numeric_limits<double>::max());
}

// A particle's motion since the list build (the list bound's m_i): non-affine displacement plus
// the sweep of its spine tips.
inline double motion(double dnx, double dny, double A, double ux, double uy, double rx, double ry) {
  const double ex = ux - rx, ey = uy - ry;
  return std::sqrt(dnx * dnx + dny * dny) + A * std::sqrt(ex * ex + ey * ey);
}

// Flags of the fused loops: a non-finite result, a rotation angle beyond the polynomial's range,
// a position outside the box.
constexpr int kBad = 1, kBigAngle = 2, kOut = 4;

// The near list's motion of a particle in a stage or step: |non-affine displacement| (bounded by
// |dx| + |dy|) plus A |angle| (the tips' sweep: a chord is no longer than its arc), as an unsigned
// bit pattern: for values >= +0 (a sum of them is never -0; NaN, of either sign, above all) its
// maximum is the floating-point one, and an integer maximum vectorises where a floating-point one
// does not without -ffinite-math-only.
inline std::uint64_t motion_bits(double sx, double sy, double A, double angle) {
  return lane::bits_of(std::abs(sx) + std::abs(sy) + A * std::abs(angle));
}
// Added to each stage's largest motion for what the motions above leave out: the rounding of
// positions (about 1e-16 L per operation), of the rotation (about 1e-16 A) and of the
// displacements themselves.
constexpr double kStepRounding = 1e-11;

// Particles a pass takes at a time: their motions stay in a buffer in the first-level cache.
constexpr std::size_t kMotionChunk = 1024;

// A particle's 1/Area, 1/(I Area) and e in a pass: from the arrays, or (kByKind) from its kind's
// entry in the table (Mobility::kind), the same bits with 4 bytes streamed instead of 24.
template <bool kByKind>
SPHERO_ALWAYS_INLINE void mobility_at(std::size_t i, const double* inv_area, const double* inv_ia,
                                      const double* aniso, const std::int32_t* kind,
                                      const Mobility::Kinds& t, double& a, double& ia, double& e) {
  if constexpr (kByKind) {
    const bool b = kind[i] != 0;
    a = b ? t.inv_area[1] : t.inv_area[0];
    ia = b ? t.inv_inertia_area[1] : t.inv_inertia_area[0];
    e = b ? t.anisotropy[1] : t.anisotropy[0];
  } else {
    a = inv_area[i], ia = inv_ia[i], e = aniso[i];
  }
}

// Stage 1 after the first force evaluation, one pass: the rates k1, the predictor
// x* = x + dt k1 (unwrapped), the rotated spines, each particle's motion for the second list
// check and the largest motion of this stage (motion_bits) for the near list's.
// The arrays do not overlap (restrict: the loop vectorises).
template <bool kByKind>
int stage1(std::size_t n, double dt, double gdot, const double* __restrict x,
           const double* __restrict y, const double* __restrict ux, const double* __restrict uy,
           const double* __restrict A, const double* __restrict dnx, const double* __restrict dny,
           const double* __restrict fx, const double* __restrict fy, const double* __restrict tau,
           const double* __restrict inv_area, const double* __restrict inv_ia,
           const double* __restrict aniso, const std::int32_t* __restrict kind,
           const Mobility::Kinds kinds, const double* __restrict rx, const double* __restrict ry,
           double* __restrict px, double* __restrict py, double* __restrict pux,
           double* __restrict puy, double* __restrict mot, std::uint64_t& most) {
  int bad = 0, big = 0;
  std::uint64_t top = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double v1x, v1y, w1, ma, mia, me;
    mobility_at<kByKind>(i, inv_area, inv_ia, aniso, kind, kinds, ma, mia, me);
    rates_of(gdot, y[i], ux[i], uy[i], fx[i], fy[i], tau[i], ma, mia, me, v1x, v1y, w1);
    const double a = dt * w1;
    px[i] = x[i] + dt * v1x;
    py[i] = y[i] + dt * v1y;
    // The predictor's non-affine displacements, kept in registers (predicted_displacements()
    // stores them where they are needed).
    const double sx = dt * fx[i] * ma, sy = dt * fy[i] * ma;
    const double ddx = dnx[i] + sx, ddy = dny[i] + sy;
    double ox, oy;
    rotate_small(ux[i], uy[i], a, ox, oy);
    pux[i] = ox, puy[i] = oy;
    mot[i] = motion(ddx, ddy, A[i], ox, oy, rx[i], ry[i]);
    const std::uint64_t m = motion_bits(sx, sy, A[i], a);
    top = m > top ? m : top;
    bad |= nonfinite(px[i] + py[i] + a + ddx + ddy);
    big |= !(std::abs(a) < 0.05);  // also catches NaN
  }
  most = top;
  return (bad ? kBad : 0) | (big ? kBigAngle : 0);
}

// Stage 2 after the second force evaluation, one pass: the rates k1 again (rates_of from the
// stage-1 forces and the state as the step began: the bits of stage 1, and three arrays fewer to
// stream than reading them back) and k2 at the predictor, the corrector
// x += h (k1 + k2) (h = dt/2) with theta and the non-affine displacements, the rotated
// spines (over the predictor's, pux and puy, once read: one pair of arrays less to stream), each
// particle's motion for the next step's first list check and the largest motion of the step
// (motion_bits); whether a position left the box (kOut).
template <bool kByKind>
int stage2(std::size_t n, double h, double gdot, double L, const double* __restrict py,
           double* __restrict pux, double* __restrict puy, const double* __restrict A,
           const double* __restrict f1x, const double* __restrict f1y,
           const double* __restrict tau1, const double* __restrict f2x,
           const double* __restrict f2y, const double* __restrict tau2,
           const double* __restrict inv_area, const double* __restrict inv_ia,
           const double* __restrict aniso, const std::int32_t* __restrict kind,
           const Mobility::Kinds kinds, const double* __restrict rx, const double* __restrict ry,
           const double* __restrict ux, const double* __restrict uy, double* __restrict x,
           double* __restrict y, double* __restrict theta, double* __restrict dnx,
           double* __restrict dny, double* __restrict mot, std::uint64_t& most) {
  int bad = 0, big = 0, out = 0;
  std::uint64_t top = 0;
  const double half = 0.5 * L;
  for (std::size_t i = 0; i < n; ++i) {
    double v1x, v1y, w1, v2x, v2y, w2, ma, mia, me;
    mobility_at<kByKind>(i, inv_area, inv_ia, aniso, kind, kinds, ma, mia, me);
    rates_of(gdot, y[i], ux[i], uy[i], f1x[i], f1y[i], tau1[i], ma, mia, me, v1x, v1y, w1);
    rates_of(gdot, py[i], pux[i], puy[i], f2x[i], f2y[i], tau2[i], ma, mia, me, v2x, v2y, w2);
    const double xi = x[i] + h * (v1x + v2x);
    const double yi = y[i] + h * (v1y + v2y);
    const double dth = h * (w1 + w2);
    theta[i] += dth;
    const double sx = h * (f1x[i] + f2x[i]) * ma;
    const double sy = h * (f1y[i] + f2y[i]) * ma;
    const double ddx = dnx[i] + sx, ddy = dny[i] + sy;
    dnx[i] = ddx, dny[i] = ddy;
    const std::uint64_t m = motion_bits(sx, sy, A[i], dth);
    top = m > top ? m : top;
    bad |= nonfinite(xi + yi + dth + ddx + ddy);
    big |= !(std::abs(dth) < 0.05);
    // Box::wrap leaves a point with 0 < x < L, -L/2 <= y < L/2 as it is (bit for bit); the rare
    // others (at gdot = 1e-4 about one in 10^6 particle-steps) are wrapped after the loop.
    out |= !((xi > 0) & (xi < L) & (yi >= -half) & (yi < half));
    x[i] = xi, y[i] = yi;
    double ox, oy;
    rotate_small(ux[i], uy[i], dth, ox, oy);
    pux[i] = ox, puy[i] = oy;  // read above, and by no other particle's rates
    mot[i] = motion(ddx, ddy, A[i], ox, oy, rx[i], ry[i]);
  }
  most = top;
  return (bad ? kBad : 0) | (big ? kBigAngle : 0) | (out ? kOut : 0);
}

// A spine rotated by a as the passes and their fix-ups rotate it: the polynomial below 0.05, the
// exact rotation beyond (and for NaN).
inline void rotated(double ux, double uy, double a, double& ox, double& oy) {
  if (std::abs(a) < 0.05) return rotate_small(ux, uy, a, ox, oy);
  ox = ux, oy = uy;
  rotate_unit(ox, oy, a);
}

// The spin of a particle (rates_of's w, which does not depend on y).
inline double spin_of(double gdot, double ux, double uy, double tau, double inv_ia, double aniso) {
  double vx, vy, w;
  rates_of(gdot, 0.0, ux, uy, 0.0, 0.0, tau, 1.0, inv_ia, aniso, vx, vy, w);
  return w;
}

class Clock {
 public:
  explicit Clock(bool on) : on_(on) {
    if (on_) t_ = std::chrono::steady_clock::now();
  }
  // Adds the time since the last lap to *into.
  void lap(double* into) {
    if (!on_) return;
    const auto t = std::chrono::steady_clock::now();
    *into += std::chrono::duration<double>(t - t_).count();
    t_ = t;
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point t_;
};

}  // namespace

// Names the first particle with a non-finite state (c, dnx, dny) or, failing that, rate (k).
void HeunIntegrator::nonfinite_error(const Configuration& c, const std::vector<double>& dnx,
                                     const std::vector<double>& dny, const Rates& k,
                                     int stage) const {
  std::ostringstream m;
  m.precision(17);
  m << "integrator: ";
  std::size_t i = 0;
  auto fin = [](double v) { return std::isfinite(v); };
  while (i < c.size() && fin(c.x[i]) && fin(c.y[i]) && fin(c.ux[i]) && fin(c.uy[i]) &&
         fin(dnx[i]) && fin(dny[i]))
    ++i;
  if (i < c.size()) {
    m << "non-finite state of particle " << order_[i] << " (x=" << c.x[i] << ", y=" << c.y[i]
      << ", ux=" << c.ux[i] << ", uy=" << c.uy[i] << ")";
  } else {
    i = 0;
    while (i < c.size() && fin(k.vx[i]) && fin(k.vy[i]) && fin(k.w[i])) ++i;
    m << "non-finite rate of particle " << (i < c.size() ? order_[i] : std::int32_t(i));
    if (i < c.size()) m << " (vx=" << k.vx[i] << ", vy=" << k.vy[i] << ", w=" << k.w[i] << ")";
  }
  m << " at step " << step_ << " (stage " << stage << "), strain " << strain_;
  throw RunError(m.str(), step_, strain_);
}

void HeunIntegrator::check_forces(const ForceResult& f, int stage) const {
  if (!f.crossed()) return;
  const std::int32_t a = order_[std::size_t(f.crossed_i)], b = order_[std::size_t(f.crossed_j)];
  std::ostringstream m;
  m.precision(17);
  m << "integrator: spines of particles " << std::min(a, b) << " and " << std::max(a, b)
    << " cross at step " << step_ << " (stage " << stage << "), strain " << strain_
    << "; the contact barrier is finite and the step pushed one rod through the other";
  throw RunError(m.str(), step_, strain_);
}

// The predictor's non-affine displacements into pdnx_, pdny_, as stage1 computes them (for the
// rare readers: the second-stage build's check and the big-angle fix). Reads the stage-1 forces and
// dnx_, dny_ as the step started (so only before the second stage changes them).
void HeunIntegrator::predicted_displacements() {
  const double dt = p_.dt;
  for (std::size_t i = 0; i < cfg_.size(); ++i) {
    pdnx_[i] = dnx_[i] + dt * f1_.fx[i] * mob_.inv_area[i];
    pdny_[i] = dny_[i] + dt * f1_.fy[i] * mob_.inv_area[i];
  }
}

// The reach of the next near list: IntegratorParams::near_reach.
double HeunIntegrator::near_reach() const {
  const double least = p_.near_reach, most = std::max(least, 0.5 * p_.skin);
  const double r = p_.near_steps * last_step_motion_;
  return r > least ? (r < most ? r : most) : least;  // least where r is NaN
}

void HeunIntegrator::step(StepObserver* obs) {
  const std::size_t n = cfg_.size();
  const double dt = p_.dt, gdot = p_.gdot;
  Clock clock(times_ != nullptr);
  double t_lists = 0, t_f1 = 0, t_f2 = 0, t_on = 0;

  // First list check, on the motions the previous step's corrector loop left.
  if (!have_motion_) {
    for (std::size_t i = 0; i < n; ++i)
      motion_[i] = motion(dnx_[i], dny_[i], cfg_.A[i], cfg_.ux[i], cfg_.uy[i],
                          nl_.reference().ux[i], nl_.reference().uy[i]);
    next_motion_ = top_two(motion_.data(), n);
  }
  have_motion_ = false;
  const bool every = p_.reorder == IntegratorParams::Reorder::EveryStep;
  if (every || nl_.bound_reached(next_motion_.m1, next_motion_.m2, strain_)) {
    check_finite_for_build(cfg_, dnx_, dny_, 1);
    if (p_.reorder != IntegratorParams::Reorder::Off) reorder(cfg_);
    nl_.build(cfg_, strain_);
    list_built();
    near_.valid = false;
    std::fill(dnx_.begin(), dnx_.end(), 0.0);
    std::fill(dny_.begin(), dny_.end(), 0.0);
  }
  clock.lap(&t_lists);
  // The near list where it will, by the bound, still hold at the predictor if that moves twice as
  // much as the last step did (stage 2 checks again with the predictor's own motion; with once,
  // half the lists ran out at stage 2, which then evaluated the whole list as well as the next
  // stage 1); else the whole list, taking the near list.
  const Extras ex1 = obs ? Extras::Yes : Extras::No;
  const bool near_on = p_.near_reach > 0;
  const double rc = nl_.interaction_range(), strain_pred = strain_ + gdot * dt;
  const bool near1 = near_on && near_.holds(2 * last_step_motion_, strain_pred, rc);
  if (hook_) hook_(cfg_, nl_, near1 ? &near_ : nullptr, 1);

  // Predictor, by slabs of particles as the first evaluation finishes them (ForcesDone) or
  // after it. It inherits any non-finite value of the state or of the stage-1 rates: checked
  // after the pass, before the state is moved. (The list bound does not see every NaN, and the
  // force kernel spreads one to every neighbour, so it is named here by its source in the state.)
  pred_.box = cfg_.box;
  pred_.box.advance_strain(gdot * dt);
  const NeighborList::Reference& ref = nl_.reference();
  std::uint64_t most = 0;
  int flags = 0;
  const bool by_kind = p_.mobility_kinds && mob_.by_kind();
  TopTwo pm;          // the two largest motions at the predictor
  double t_pass = 0;  // of the passes run inside an evaluation
  // The passes take each particle's motion into a buffer of kMotionChunk, whose two largest are
  // kept: no array of motions goes to memory (the rare fix-ups below recompute them all).
  alignas(64) double mot[kMotionChunk];
  auto pass1 = [&](std::size_t from, std::size_t to) {
    Clock c(times_ != nullptr);
    for (std::size_t lo = from; lo < to; lo += kMotionChunk) {
      const std::size_t hi = std::min(to, lo + kMotionChunk);
      std::uint64_t m = 0;
      const std::int32_t* kind = by_kind ? mob_.kind.data() + lo : nullptr;
      auto pass = by_kind ? stage1<true> : stage1<false>;
      flags |= pass(hi - lo, dt, gdot, cfg_.x.data() + lo, cfg_.y.data() + lo, cfg_.ux.data() + lo,
                    cfg_.uy.data() + lo, cfg_.A.data() + lo, dnx_.data() + lo, dny_.data() + lo,
                    f1_.fx.data() + lo, f1_.fy.data() + lo, f1_.tau.data() + lo,
                    mob_.inv_area.data() + lo, mob_.inv_inertia_area.data() + lo,
                    mob_.anisotropy.data() + lo, kind, mob_.kinds, ref.ux.data() + lo,
                    ref.uy.data() + lo, pred_.x.data() + lo, pred_.y.data() + lo,
                    pred_.ux.data() + lo, pred_.uy.data() + lo, mot, m);
      most = m > most ? m : most;
      pm = merge(pm, top_two(mot, hi - lo));
    }
    c.lap(&t_pass);
  };
  // In slabs or once, after the evaluation.
  const ForcesDone done1(pass1, p_.slabs_above, near1 ? &near_window_ : &nl_window_);
  if (near1) {
    compute_forces(cfg_, near_, p_.kernel, ex1, f1_, &done1);
    ++near_evaluations_;
  } else {
    near_.valid = false;  // rewritten by the take: not valid until it completes
    if (near_on) near_.reach = near_reach();
    compute_forces(cfg_, nl_, p_.kernel, ex1, f1_, near_on ? &near_ : nullptr, &done1);
    if (near_on) near_.taken(strain_), near_taken();
  }
  check_forces(f1_, 1);  // a crossing first: the pass has moved only the predictor
  clock.lap(&t_f1);
  t_f1 -= t_pass, t_on += t_pass;  // the pass is not part of the evaluation
  const double pred_motion = lane::double_of(most) + kStepRounding;
  // The stage-1 rates as arrays only where they are read: the observer, the error, the fix.
  if (obs || flags) compute_rates(cfg_, f1_, mob_, gdot, k1_);
  if (flags & kBad) nonfinite_error(cfg_, dnx_, dny_, k1_, 1);
  if (flags & kBigAngle) {
    // The rotations beyond the polynomial's range redone, and every motion as stage1 has it.
    predicted_displacements();
    for (std::size_t i = 0; i < n; ++i) {
      const double a = dt * k1_.w[i];  // as in stage1
      if (!(std::abs(a) < 0.05)) rotated(cfg_.ux[i], cfg_.uy[i], a, pred_.ux[i], pred_.uy[i]);
      motion_[i] =
          motion(pdnx_[i], pdny_[i], cfg_.A[i], pred_.ux[i], pred_.uy[i], ref.ux[i], ref.uy[i]);
    }
    pm = top_two(motion_.data(), n);
  }
  clock.lap(&t_on);
  if (obs) {
    obs->observe(cfg_, nl_, near_on ? &near_ : nullptr, f1_, k1_, strain_, step_);
    double t_obs = 0;  // not a part of the step
    clock.lap(&t_obs);
  }

  // The predictor takes the state's shapes (equal arrays) for the rest of the step, so that the
  // step streams one copy of them.
  pred_.A.swap(cfg_.A);
  pred_.R.swap(cfg_.R);
  predictor_motions_ = pm;
  if (nl_.bound_reached(pm.m1, pm.m2, strain_pred)) {
    predicted_displacements();
    check_finite_for_build(pred_, pdnx_, pdny_, 2);
    if (p_.reorder != IntegratorParams::Reorder::Off) reorder(pred_);
    nl_.build(pred_, strain_pred);
    list_built();
    near_.valid = false;  // of the old list's pairs and order
    // The list now starts at the predictor: measure the rest of the step from there.
    for (std::size_t i = 0; i < n; ++i) {
      dnx_[i] = -dt * f1_.fx[i] * mob_.inv_area[i];
      dny_[i] = -dt * f1_.fy[i] * mob_.inv_area[i];
    }
  }
  clock.lap(&t_lists);
  const bool near2 = near_on && near_.holds(pred_motion, strain_pred, rc);
  if (hook_) hook_(pred_, nl_, near2 ? &near_ : nullptr, 2);

  // Corrector, by slabs as the second evaluation finishes them or after it. A finite predictor
  // can only give non-finite stage-2 rates, or a crossing, through the force law itself; the run
  // stops after the pass (the state is then part-updated), naming the particles.
  const NeighborList::Reference& ref2 = nl_.reference();
  most = 0, flags = 0, t_pass = 0;
  next_motion_ = TopTwo{};
  // The stage-2 forces of [from, to) are at f2_[0, to - from) (SlabSums): they stay in cache.
  bool f2_whole = true;  // handed out at once: f2_ holds every particle's
  auto pass2 = [&](std::size_t from, std::size_t to) {
    Clock c(times_ != nullptr);
    f2_whole = f2_whole && from == 0 && to == n;
    for (std::size_t lo = from; lo < to; lo += kMotionChunk) {
      const std::size_t hi = std::min(to, lo + kMotionChunk);
      std::uint64_t m = 0;
      const std::int32_t* kind = by_kind ? mob_.kind.data() + lo : nullptr;
      auto pass = by_kind ? stage2<true> : stage2<false>;
      flags |=
          pass(hi - lo, 0.5 * dt, gdot, pred_.box.L, pred_.y.data() + lo, pred_.ux.data() + lo,
               pred_.uy.data() + lo, pred_.A.data() + lo, f1_.fx.data() + lo, f1_.fy.data() + lo,
               f1_.tau.data() + lo, f2_.fx.data() + (lo - from), f2_.fy.data() + (lo - from),
               f2_.tau.data() + (lo - from), mob_.inv_area.data() + lo,
               mob_.inv_inertia_area.data() + lo, mob_.anisotropy.data() + lo, kind, mob_.kinds,
               ref2.ux.data() + lo, ref2.uy.data() + lo, cfg_.ux.data() + lo, cfg_.uy.data() + lo,
               cfg_.x.data() + lo, cfg_.y.data() + lo, cfg_.theta.data() + lo, dnx_.data() + lo,
               dny_.data() + lo, mot, m);
      most = m > most ? m : most;
      next_motion_ = merge(next_motion_, top_two(mot, hi - lo));
    }
    c.lap(&t_pass);
  };
  const ForcesDone done2(pass2, p_.slabs_above, near2 ? &near_window_ : &nl_window_, SlabSums::Yes);
  if (near2) {
    compute_forces(pred_, near_, p_.kernel, Extras::No, f2_, &done2);
    ++near_evaluations_;
  } else {
    compute_forces(pred_, nl_, p_.kernel, Extras::No, f2_, nullptr, &done2);
  }
  check_forces(f2_, 2);
  clock.lap(&t_f2);
  t_f2 -= t_pass, t_on += t_pass;
  last_step_motion_ = lane::double_of(most) + kStepRounding;
  near_.motion += last_step_motion_;
  if (flags & (kBad | kBigAngle)) {
    // The pass has rotated the predictor's spines (pred_.ux, uy) to the step's end: recomputed as
    // stage 1 made them, from the state's spines and the stage-1 torques, with the step's angle
    // as stage2 takes it.
    std::vector<double> pux(n), puy(n), w1(n), angle(n);
    const double h = 0.5 * dt;
    for (std::size_t i = 0; i < n; ++i) {
      w1[i] = spin_of(gdot, cfg_.ux[i], cfg_.uy[i], f1_.tau[i], mob_.inv_inertia_area[i],
                      mob_.anisotropy[i]);
      rotated(cfg_.ux[i], cfg_.uy[i], dt * w1[i], pux[i], puy[i]);
    }
    if (!f2_whole) {
      // The stage-2 forces again, at the predictor as it was: the pass had them a slab at a
      // time. Over the whole list: the bits of the near list's, where that held.
      pred_.ux.swap(pux);
      pred_.uy.swap(puy);
      compute_forces(pred_, nl_, p_.kernel, Extras::No, f2_);
      pred_.ux.swap(pux);
      pred_.uy.swap(puy);
    }
    for (std::size_t i = 0; i < n; ++i)
      angle[i] = h * (w1[i] + spin_of(gdot, pux[i], puy[i], f2_.tau[i], mob_.inv_inertia_area[i],
                                      mob_.anisotropy[i]));
    if (flags & kBad) {
      pred_.ux.swap(pux);
      pred_.uy.swap(puy);
      compute_rates(pred_, f2_, mob_, gdot, k2_);
      // The predictor's displacements were finite (stage 1 checks them): named by the
      // predictor's state or its rates.
      std::fill(pdnx_.begin(), pdnx_.end(), 0.0);
      std::fill(pdny_.begin(), pdny_.end(), 0.0);
      nonfinite_error(pred_, pdnx_, pdny_, k2_, 2);
    }
    // The rotations beyond the polynomial's range redone, and every motion as stage2 has it.
    for (std::size_t i = 0; i < n; ++i) {
      if (!(std::abs(angle[i]) < 0.05))
        rotated(cfg_.ux[i], cfg_.uy[i], angle[i], pred_.ux[i], pred_.uy[i]);
      motion_[i] =
          motion(dnx_[i], dny_[i], pred_.A[i], pred_.ux[i], pred_.uy[i], ref2.ux[i], ref2.uy[i]);
    }
    next_motion_ = top_two(motion_.data(), n);
  }
  if (flags & kOut)
    for (std::size_t i = 0; i < n; ++i) pred_.box.wrap(cfg_.x[i], cfg_.y[i]);
  have_motion_ = true;
  cfg_.ux.swap(pred_.ux);
  cfg_.uy.swap(pred_.uy);
  cfg_.A.swap(pred_.A);
  cfg_.R.swap(pred_.R);
  cfg_.box = pred_.box;
  strain_ = strain_pred;
  ++step_;
  clock.lap(&t_on);
  if (times_) {
    times_->lists += t_lists;
    times_->forces1 += t_f1;
    times_->forces2 += t_f2;
    times_->on += t_on;
    ++times_->steps;
  }
}

}  // namespace sphero
