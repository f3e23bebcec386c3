// Benchmark of the integrator's hot loop: Heun steps per second and ns per particle-step at
// dt = 0.02, gdot = 1e-4, after the start-up relaxation and a warm-up, for the fast kernel and for
// the reference kernel on the same state (the speed-up is reported in the same run), the parts of
// a step (the two force evaluations, the O(N) rest, list builds and reorders), and the cost of the
// full measurement suite every 100 steps relative to the same steps without. Several N give the
// N-scaling table (fewer steps at large N). With --sample: the parts of one sample of the
// measurement suite on a fixed state. With --blocking, instead: the time of blocking_analysis on
// 10^6 correlated samples.
//
//   sphero-bench [--steps S] [--warmup W] [--N N,...] [--case alpha:phi ...] [--sample]
//   sphero-bench --blocking | --help
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "sphero/build_info.hpp"
#include "sphero/core/provenance.hpp"
#include "sphero/core/random.hpp"
#include "sphero/dynamics/heun_integrator.hpp"
#include "sphero/dynamics/initial_state.hpp"
#include "sphero/geometry/particle_order.hpp"
#include "sphero/measure/contact_analysis.hpp"
#include "sphero/measure/orientation.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/measure/stress.hpp"
#include "sphero/stats/block_average.hpp"

using namespace sphero;

namespace {

struct Case {
  double alpha, phi;
};

double time_steps(HeunIntegrator& integ, long long steps, StepObserver* obs = nullptr,
                  long long every = 0) {
  const auto t0 = std::chrono::steady_clock::now();
  for (long long s = 0; s < steps; ++s) integ.step(obs && s % every == 0 ? obs : nullptr);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(t1 - t0).count();
}

constexpr char kUsage[] =
    "usage: sphero-bench [--steps S] [--warmup W] [--N N,...] [--case alpha:phi ...]\n"
    "       sphero-bench [--warmup W] [--N N,...] [--case alpha:phi ...] --sample\n"
    "       sphero-bench --blocking\n"
    "\n"
    "Integrator (default): Heun steps per second and ns per particle-step for each N and case,\n"
    "the pairs per particle of the neighbour list and of the near list the forces run over,\n"
    "the fastest 100-step chunk of the same steps (best, ns per particle-step),\n"
    "fast and reference kernels on the same state, the parts of a step in ns per particle-step\n"
    "(force evaluations 1 and 2, the O(N) rest: rates, predictor, corrector, rotation, wrap and\n"
    "the list bound; list builds with reorders), and the extra cost of the measurement suite\n"
    "every 100 steps (the median over pairs of 100-step chunks with and without a sample; and\n"
    "best/100: the fastest sampled step less the fastest plain one, over 100 plain steps).\n"
    "At N other than 1024, x1024: the cost per particle-step against N = 1024's of the same\n"
    "case (warmed up alike), from chunks of about 10^5 particle-steps of each in turn in one\n"
    "process, the median over 15 pairs: both see the same machine speed.\n"
    "  --steps S        timed steps per case at N <= 1024 (default 20000; S 1024/N above, at\n"
    "                   least 200; the reference kernel runs a quarter of them)\n"
    "  --warmup W       steps after the start-up relaxation before timing, at every N (default\n"
    "                   5000: right after the relaxation particles move fast, and the largest\n"
    "                   motion of many particles rebuilds the list often)\n"
    "  --N N,...        particles, one or more (default 1024), e.g. 256,1024,4096,16384,65536\n"
    "  --case alpha:phi a case to run, repeatable (default 0:0.84 0.01:0.845 1:0.88 4:0.905)\n"
    "\n"
    "  --sample         instead of the steps: the parts of one sample of the measurement suite\n"
    "                   on the state after the warm-up, in us (median of 201 calls each, warm):\n"
    "                   the whole sample (Sampler::observe), its contact measurement, the contact\n"
    "                   analysis in it (with the rattlers), the rattlers alone, the histograms\n"
    "                   (the measurement less the analysis: contact locations, orientations and\n"
    "                   the series' values), the orientation histogram alone and the stress;\n"
    "                   with the state's contacts per particle and rattler rounds. Then as in\n"
    "                   a run (in run): a sampled step right after 94 plain steps less a plain\n"
    "                   step there, medians of 60 in turns, and that over 100 plain steps\n"
    "                   (run/100): the measurement suite's cost every 100 steps\n"
    "  --blocking       only time blocking_analysis (the error of a run's series) on 10^6\n"
    "                   samples of a unit-variance AR(1) series with rho = 0.9: best and median\n"
    "                   wall-clock ms of 21 calls\n"
    "  --help           this text\n";

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// Blocking analysis of 10^6 samples: the cost of each series' error in a run's summary.
int bench_blocking() {
  const std::size_t n = 1000000;
  const double rho = 0.9, c = std::sqrt(1 - rho * rho);
  Random rng(7);
  std::vector<double> x(n);
  double v = 0;
  for (double& xi : x) {
    v = rho * v + c * std::sqrt(3.0) * rng.uniform(-1, 1);  // unit-variance noise
    xi = v;
  }
  const int runs = 21;
  std::vector<double> ms;
  BlockingResult b;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    b = blocking_analysis(x);
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("# blocking_analysis of %zu samples, AR(1) rho = %g, %d calls\n", n, rho, runs);
  std::printf("%10s %10s %6s %10s %10s\n", "best ms", "median ms", "level", "tau_int", "converged");
  std::printf("%10.2f %10.2f %6zu %10.2f %10s\n", ms.front(), median(ms), b.level, b.tau_int,
              b.converged ? "yes" : "no");
  return 0;
}

struct Parts {
  double f1, f2, on, lists;  // ns per particle-step
};

Parts parts_of(const StepTimes& t, std::size_t N) {
  const double k = 1e9 / double(t.steps) / double(N);
  return {t.forces1 * k, t.forces2 * k, t.on * k, t.lists * k};
}

bool parse_sizes(const char* text, std::vector<std::size_t>& out) {
  out.clear();
  for (const char* p = text; *p;) {
    char* end = nullptr;
    const long long v = std::strtoll(p, &end, 10);
    if (end == p || v < 2) return false;
    out.push_back(std::size_t(v));
    p = end;
    if (*p == ',')
      ++p;
    else if (*p)
      return false;
  }
  return !out.empty();
}

// The case's start at N particles: placement and start-up relaxation.
Configuration start_of(const Case& c, std::size_t N) {
  PlacementParams pp;
  pp.N = N;
  pp.alpha = c.alpha;
  pp.phi = c.phi;
  pp.seed = 7;
  Configuration cfg = random_placement(pp);
  // The relaxation runs in placement order, which at large N misses the caches for minutes:
  // sorted first (labels do not matter here).
  const std::vector<std::int32_t> perm = cell_order(cfg, RelaxParams{}.skin);
  if (!perm.empty()) gather(cfg, perm);
  startup_relaxation(cfg, RelaxParams{});
  return cfg;
}

// The cost per particle-step of `big` against that of `small` (N = 1024), in one process:
// chunks of about 10^5 particle-steps of each in turn, so that both see the same machine
// speed; the median over 15 pairs of chunks of the ratio. A shared machine's speed (and its
// memory's load) moves both alike within a pair, where tables made at different times differ
// by more than the effect.
double paired_ratio(HeunIntegrator& big, HeunIntegrator& small) {
  const double nb = double(big.configuration().size()), ns = double(small.configuration().size());
  const long long kb = std::max(1LL, std::llround(1e5 / nb)), ks = std::llround(1e5 / ns);
  std::vector<double> r;
  for (int k = 0; k < 15; ++k) {
    const double ts = time_steps(small, ks) / double(ks) / ns;
    const double tb = time_steps(big, kb) / double(kb) / nb;
    r.push_back(tb / ts);
  }
  return median(r);
}

void run_case(const Case& c, std::size_t N, long long steps, long long warmup) {
  IntegratorParams ip;
  ip.gdot = 1e-4;
  HeunIntegrator fast(ip, start_of(c, N));
  for (long long s = 0; s < warmup; ++s) fast.step();
  IntegratorParams rp = ip;
  rp.kernel = KernelKind::Reference;
  HeunIntegrator ref(rp, fast.state());
  const long long b0 = fast.list_builds(), r0 = fast.reorders();
  // The parts of the same steps (the integrator's clock reads cost about 0.2 ns per
  // particle-step at N = 1024, less above).
  StepTimes times;
  fast.set_step_times(&times);
  // In chunks of 100 steps: the fastest chunk is the step at the machine's best speed (a shared
  // machine changes speed within seconds; the whole time moved by 10-20% between runs).
  double tf = 0, best_chunk = INFINITY;
  for (long long done = 0; done < steps; done += 100) {
    const long long k = std::min(100LL, steps - done);
    const double t = time_steps(fast, k);
    tf += t;
    best_chunk = std::min(best_chunk, t / double(k));
  }
  const long long rebuilds = fast.list_builds() - b0, reorders = fast.reorders() - r0;
  StepTimes ref_times;
  ref.set_step_times(&ref_times);
  const long long ref_steps = std::max(1LL, steps / 4);
  const double tr = time_steps(ref, ref_steps);
  // The same steps again with the full sampler every 100 steps (stress, contacts, histograms),
  // timed in pairs of 100-step chunks with and without it: the two runs go through the same
  // states (measuring does not change the trajectory). The cost is the median over the pairs of
  // the difference, relative to the median unmeasured chunk: a shared machine's slow spells,
  // which change the speed of whole chunks by up to 40%, then move it little (a sum over the
  // chunks moved by several points between runs).
  HeunIntegrator measured(ip, fast.state());
  Sampler sampler(measured.mobility(), ip.gdot, c.alpha, ContactMeasurementOptions{});
  HeunIntegrator unmeasured(ip, fast.state());
  // best/100 takes the fastest sampled step against the fastest first step of an unsampled
  // chunk, over 100 plain steps: the cost at the machine's best speed, which a machine that
  // changes speed within a chunk moves less than the medians.
  std::vector<double> extra, plain;
  double best_sampled = INFINITY, best_plain = INFINITY;
  for (long long done = 0; done < steps; done += 100) {
    const double pu = time_steps(unmeasured, 1);
    const double tu = pu + time_steps(unmeasured, 99);
    const double ps = time_steps(measured, 1, &sampler, 1);
    const double tm = ps + time_steps(measured, 99);
    extra.push_back(tm - tu), plain.push_back(tu);
    best_sampled = std::min(best_sampled, ps), best_plain = std::min(best_plain, pu);
  }
  const double sample_cost = median(extra), chunk = median(plain);
  double vs1024 = 1.0;
  if (N != 1024) {
    HeunIntegrator small(ip, start_of(c, 1024));
    for (long long s = 0; s < warmup; ++s) small.step();
    vs1024 = paired_ratio(unmeasured, small);
  }
  const double best = (best_sampled - best_plain) / (100 * best_plain);
  const double ns_fast = tf / double(steps) / double(N) * 1e9;
  const double ns_ref = tr / double(ref_steps) / double(N) * 1e9;
  const Parts pf = parts_of(times, N), pr = parts_of(ref_times, N);
  const double kernel_speedup = (pr.f1 + pr.f2) / (pf.f1 + pf.f2);
  std::printf(
      "%6.3g %6.3f %6zu %7.2f %6.2f %9.0f %8.1f %6.1f %7.1f %7.1f %7.1f %7.2f %8.1f %7.2f %7.2f "
      "%6lld "
      "%5lld "
      "%+10.1f%% %9.0f %+8.1f%% %7.3f\n",
      c.alpha, c.phi, N, double(fast.neighbor_list().size()) / double(N),
      double(fast.near_list().size()) / double(N), double(steps) / tf, ns_fast,
      best_chunk / double(N) * 1e9, pf.f1, pf.f2, pf.on, pf.lists, ns_ref, ns_ref / ns_fast,
      kernel_speedup, rebuilds, reorders, 100.0 * sample_cost / chunk, sample_cost * 1e6,
      100.0 * best, vs1024);
  std::fflush(stdout);
}

// The configuration, lists, forces and rates of one sampled step.
struct SampledStep : StepObserver {
  Configuration c;
  NearList near;
  ForceResult f;
  Rates r;
  void observe(const Configuration& cc, const NeighborList&, const NearList* nl,
               const ForceResult& ff, const Rates& rr, double, long long) override {
    c = cc, f = ff, r = rr;
    if (nl) near = *nl;
  }
};

// Median wall-clock microseconds of 201 calls of fn.
template <class F>
double median_us(F&& fn) {
  std::vector<double> t;
  for (int k = 0; k < 201; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    t.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  return median(t);
}

// --sample: the parts of one sample on the state after the warm-up.
void sample_case(const Case& c, std::size_t N, long long warmup) {
  IntegratorParams ip;
  ip.gdot = 1e-4;
  HeunIntegrator integ(ip, start_of(c, N));
  for (long long s = 0; s < warmup; ++s) integ.step();
  SampledStep st;
  integ.step(&st);
  const std::vector<std::int32_t>& first =
      st.near.valid ? st.near.first : integ.neighbor_list().first();
  const std::vector<std::int32_t>& second =
      st.near.valid ? st.near.second : integ.neighbor_list().second();
  const ContactMeasurementOptions opts;
  long long k1 = 0, k2 = 0, k3 = 0;
  Sampler sampler(integ.mobility(), ip.gdot, c.alpha, opts);
  const double whole = median_us([&] {
    sampler.observe(st.c, integ.neighbor_list(), st.near.valid ? &st.near : nullptr, st.f, st.r,
                    0.0, k1++);
  });
  ContactMeasurement cm(c.alpha, opts);
  const double measurement = median_us([&] { cm.observe(st.c, first, second, k2++); });
  ContactSample cs;
  const double analysis = median_us([&] { analyze_contacts(st.c, first, second, {}, cs); });
  const double rattlers =
      median_us([&] { find_rattlers(cs, ContactAnalysisOptions{}.side_weight); });
  OrientationHistogram orient(opts.theta_bins, opts.block_samples);
  const double orientation = median_us([&] { orient.add_sample(k3++, st.c); });
  volatile double sink = 0;
  const double stress =
      median_us([&] { sink = sample_stress(st.c, st.f, st.r, integ.mobility(), ip.gdot).el.xy; });
  (void)sink;
  // As in a run: a sampled step right after 94 plain steps (code and branch history cold, a new
  // state each time) against a plain step there, in turns; the 5 steps after each let the
  // caches settle. The difference of the medians of 60 each, and that over 100 plain steps.
  std::vector<double> sampled, plain;
  Sampler in_run(integ.mobility(), ip.gdot, c.alpha, opts);
  for (int rep = 0; rep < 120; ++rep) {
    for (int s = 0; s < 94; ++s) integ.step();
    const bool with = rep % 2 == 0;
    const auto t0 = std::chrono::steady_clock::now();
    integ.step(with ? &in_run : nullptr);
    (with ? sampled : plain)
        .push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0)
                       .count());
    for (int s = 0; s < 5; ++s) integ.step();
  }
  const double cold = median(sampled) - median(plain), step = median(plain);
  std::printf(
      "%6.3g %6.3f %6zu %10.2f %6d %8.1f %8.1f %8.1f %8.1f %10.1f %8.1f %7.1f %8.1f %+9.1f%%\n",
      c.alpha, c.phi, N, double(cs.contacts.size()) / double(N), cs.rounds, whole, measurement,
      analysis, rattlers, measurement - analysis, orientation, stress, cold,
      cold / step);  // per cent of 100 plain steps: 100 cold / (100 step)
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  long long steps = 20000, warmup = 5000;
  std::vector<std::size_t> sizes = {1024};
  std::vector<Case> cases;
  bool blocking = false, sample = false;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    if (k == "--help" || k == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (k == "--blocking") {
      blocking = true;
    } else if (k == "--sample") {
      sample = true;
    } else if ((k == "--steps" || k == "--warmup") && a + 1 < argc) {
      const char* text = argv[++a];
      char* end = nullptr;
      const long long v = std::strtoll(text, &end, 10);
      const long long lo = k == "--steps" ? 1 : 0;
      if (end == text || *end || v < lo || v > 1000000000LL) {
        std::fprintf(stderr, "sphero-bench: %s wants an integer in [%lld, 1e9], got '%s'\n",
                     k.c_str(), lo, text);
        return 2;
      }
      (k == "--steps" ? steps : warmup) = v;
    } else if (k == "--N" && a + 1 < argc) {
      if (!parse_sizes(argv[++a], sizes)) {
        std::fprintf(stderr, "sphero-bench: --N wants particle counts N,N,..., got '%s'\n",
                     argv[a]);
        return 2;
      }
    } else if (k == "--case" && a + 1 < argc) {
      Case c{};
      if (std::sscanf(argv[++a], "%lf:%lf", &c.alpha, &c.phi) != 2) {
        std::fprintf(stderr, "sphero-bench: --case wants alpha:phi, got '%s'\n", argv[a]);
        return 2;
      }
      cases.push_back(c);
    } else {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  std::printf("# sphero-bench %s (%s), %s\n", SPHERO_GIT_VERSION, provenance_isa().c_str(),
              SPHERO_BUILD_FLAGS);
  if (blocking) return bench_blocking();
  if (cases.empty()) cases = {{0.0, 0.84}, {0.01, 0.845}, {1.0, 0.88}, {4.0, 0.905}};

  if (sample) {
    std::printf(
        "# one sample of the measurement suite after %lld warm-up steps (dt = 0.02, gdot = "
        "1e-4), us: median of 201 calls each on that state; in run: the sampled step's extra "
        "after 94 plain steps, median of 60\n",
        warmup);
    std::printf("%6s %6s %6s %10s %6s %8s %8s %8s %8s %10s %8s %7s %8s %10s\n", "alpha", "phi", "N",
                "contacts/N", "rounds", "sample", "contacts", "analysis", "rattlers", "histograms",
                "orient", "stress", "in run", "run/100");
    for (const std::size_t N : sizes)
      for (const Case& c : cases) sample_case(c, N, warmup);
    return 0;
  }
  std::printf(
      "# dt = 0.02, gdot = 1e-4; %lld timed steps at N <= 1024, scaled by 1024/N above (at "
      "least 200), after %lld warm-up steps\n"
      "# ns per particle-step: whole step; force evaluations 1 and 2, the O(N) rest (rates,\n"
      "# predictor, corrector, rotation, wrap, list bound) and list builds with reorders; the\n"
      "# reference kernel's whole step, the speed-up of the step and of the force evaluations;\n"
      "# pairs/N: the neighbour list, near/N: the near list the forces run over; x1024: the cost\n"
      "# per particle-step against N = 1024's of the same case, timed in turns in one process\n",
      steps, warmup);
  std::printf(
      "%6s %6s %6s %7s %6s %9s %8s %6s %7s %7s %7s %7s %8s %7s %7s %6s %5s %11s %9s %9s %7s\n",
      "alpha", "phi", "N", "pairs/N", "near/N", "steps/s", "ns/(N s)", "best", "force1", "force2",
      "O(N)", "lists", "ref step", "step x", "force x", "builds", "sorts", "measure/100",
      "us/sample", "best/100", "x1024");
  for (const std::size_t N : sizes) {
    const double scale = N > 1024 ? 1024.0 / double(N) : 1.0;
    const long long s = std::max(200LL, std::llround(double(steps) * scale));
    for (const Case& c : cases) run_case(c, N, s, warmup);
  }
  return 0;
}
