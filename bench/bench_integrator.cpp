// Benchmark of the integrator's hot loop: Heun steps per second and ns per particle-step at
// N = 1024, dt = 0.02, gdot = 1e-4, after the start-up relaxation and a warm-up, for the fast
// kernel and for the reference kernel on the same state (the speed-up is reported in the same run),
// and the cost of the full measurement suite every 100 steps relative to the same steps without.
// With --blocking, instead: the time of blocking_analysis on 10^6 correlated samples.
//
//   sphero-bench [--steps S] [--warmup W] [--N N] [--case alpha:phi ...] | --blocking | --help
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
#include "sphero/measure/sampler.hpp"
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
    "usage: sphero-bench [--steps S] [--warmup W] [--N N] [--case alpha:phi ...]\n"
    "       sphero-bench --blocking\n"
    "\n"
    "Integrator (default): Heun steps per second and ns per particle-step for each case, fast and\n"
    "reference kernels on the same state, and the extra cost of the measurement suite every 100\n"
    "steps.\n"
    "  --steps S        timed steps per case (default 20000; the reference kernel runs S/4)\n"
    "  --warmup W       steps after the start-up relaxation before timing (default 5000)\n"
    "  --N N            particles (default 1024)\n"
    "  --case alpha:phi a case to run, repeatable (default 0:0.84 0.01:0.845 1:0.88 4:0.905)\n"
    "\n"
    "  --blocking       only time blocking_analysis (the error of a run's series) on 10^6\n"
    "                   samples of a unit-variance AR(1) series with rho = 0.9: best and median\n"
    "                   wall-clock ms of 21 calls\n"
    "  --help           this text\n";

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
  std::printf("%10.2f %10.2f %6zu %10.2f %10s\n", ms.front(), ms[ms.size() / 2], b.level, b.tau_int,
              b.converged ? "yes" : "no");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  long long steps = 20000, warmup = 5000;
  std::size_t N = 1024;
  std::vector<Case> cases;
  bool blocking = false;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    if (k == "--help" || k == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (k == "--blocking")
      blocking = true;
    else if (k == "--steps" && a + 1 < argc)
      steps = std::atoll(argv[++a]);
    else if (k == "--warmup" && a + 1 < argc)
      warmup = std::atoll(argv[++a]);
    else if (k == "--N" && a + 1 < argc)
      N = std::size_t(std::atoll(argv[++a]));
    else if (k == "--case" && a + 1 < argc) {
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

  std::printf("# N = %zu, dt = 0.02, gdot = 1e-4, %lld timed steps after %lld warm-up steps\n", N,
              steps, warmup);
  std::printf("%6s %6s %9s %12s %12s %12s %9s %9s %12s %10s\n", "alpha", "phi", "pairs/N",
              "steps/s", "ns/(N step)", "ref ns/(N s)", "speed-up", "rebuilds", "measure/100",
              "us/sample");
  for (const Case& c : cases) {
    PlacementParams pp;
    pp.N = N;
    pp.alpha = c.alpha;
    pp.phi = c.phi;
    pp.seed = 7;
    Configuration cfg = random_placement(pp);
    startup_relaxation(cfg, RelaxParams{});
    IntegratorParams ip;
    ip.gdot = 1e-4;
    HeunIntegrator fast(ip, cfg);
    for (long long s = 0; s < warmup; ++s) fast.step();
    IntegratorParams rp = ip;
    rp.kernel = KernelKind::Reference;
    HeunIntegrator ref(rp, fast.state());
    const long long b0 = fast.list_builds();
    const double tf = time_steps(fast, steps);
    const long long rebuilds = fast.list_builds() - b0;
    const double tr = time_steps(ref, steps / 4);
    // The same steps again with the full sampler every 100 steps (stress, contacts, histograms),
    // timed in pairs of 100-step chunks with and without it: the two runs go through the same
    // states (measuring does not change the trajectory), and a slow spell of a shared machine
    // hits both alike.
    HeunIntegrator measured(ip, fast.state());
    Sampler sampler(measured.mobility(), ip.gdot, c.alpha, ContactMeasurementOptions{});
    HeunIntegrator unmeasured(ip, fast.state());
    double tu = 0, tm = 0;
    for (long long done = 0; done < steps; done += 100) {
      tu += time_steps(unmeasured, 100);
      tm += time_steps(measured, 100, &sampler, 100);
    }
    const double samples = double((steps + 99) / 100);
    const double ns_fast = tf / double(steps) / double(N) * 1e9;
    const double ns_ref = tr / double(steps / 4) / double(N) * 1e9;
    std::printf("%6.3g %6.3f %9.2f %12.0f %12.1f %12.1f %9.2f %9lld %+11.1f%% %10.0f\n", c.alpha,
                c.phi, double(fast.neighbor_list().size()) / double(N), double(steps) / tf, ns_fast,
                ns_ref, ns_ref / ns_fast, rebuilds, 100.0 * (tm - tu) / tu,
                (tm - tu) / samples * 1e6);
    std::fflush(stdout);
  }
  return 0;
}
