// Validation (label "validation", not part of the default suite): are the reported errors right on
// real runs of the model, and does the converged flag tell the trusted ones apart? Several seeds
// of sphero-run -N 256 -gdot 1e-3 -strain 150 -transient 20 at alpha 1 (phi 0.85) and alpha 4
// (phi 0.90, near the paper's phi_J = 0.906), each summarised twice: over its whole sampled strain
// (130) and over the first half of its samples (65, a run of -strain 85). Per quantity and length:
// the spread of the values over seeds against the rms reported error, and how many seeds flag the
// error converged, at the default threshold and at others (the calibration of min_n_eff). The
// columns r_blk and r_gam are the ratio over all seeds with each of the two estimates alone.
//
// Goals (issue 12): spread / error between 0.8 and 1.25 for every quantity the flag calls
// converged, and the flag unset for every quantity whose ratio is above 1.4. A row is "called
// converged" when at least half its seeds flag it; its ratio is then taken over the flagged seeds.
// Statistical slack: the spread of k seeds is uncertain by u = 1/sqrt(2 (k - 1)) (21% for 12,
// k the seeds the ratio is taken over). The table has some 15-30 called rows, so a per-row test at
// 2u (5% two-sided) would fail about one row by chance: a row fails when ratio (1 +- 3u) misses
// [0.8, 1.25] (3u: about 5% for the whole table, Bonferroni over ~20 rows); rows outside at 2u
// are marked, not failed. A row counts as above 1.4 when its ratio exceeds 1.4 (1 + u). The pooled
// ratio over all called-converged rows of one length and alpha (rows are correlated, p with sigma
// and so on, so this is not much tighter) is printed too.
// Printed, not asserted (diagnostics for the README): per threshold, the ratio of every flagged
// value against the mean of all seeds (what one run's flag is worth), and per alpha the drift
// between the two halves of the runs.
//
// The runs are cached in <build>/validation_errors (alpha<a>_seed<s>.h5 and its .final.txt):
// a rerun only re-analyses them. Environment: SPHERO_CALIBRATION_SEEDS (default 12),
// SPHERO_CALIBRATION_JOBS (default: hardware threads) runs in parallel,
// SPHERO_CALIBRATION_DIR another cache folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sphero/io/result_file.hpp"
#include "sphero/run/summary.hpp"

namespace sphero {
namespace {

namespace fs = std::filesystem;

long env_or(const char* name, long fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  const long n = std::strtol(v, nullptr, 10);
  return n > 0 ? n : fallback;
}

struct Case {
  double alpha, phi;
};
constexpr Case kCases[] = {{1.0, 0.85}, {4.0, 0.90}};
constexpr double kGdot = 1e-3;

const char* kQuantities[] = {"p",
                             "p_el",
                             "p_dis",
                             "sigma",
                             "sigma_xy",
                             "N1",
                             "mu",
                             "theta_minus",
                             "mean/energy",
                             "mean/z",
                             "mean/z_no_rattlers",
                             "mean/spin",
                             "mean/frac_side_side",
                             "mean/s2",
                             "mean/cos2",
                             "theta2"};
constexpr double kThresholds[] = {25, 50, 100, 200, 400};

fs::path cache_dir() {
  if (const char* d = std::getenv("SPHERO_CALIBRATION_DIR"); d && *d) return d;
  return fs::path(SPHERO_RUN_EXE).parent_path().parent_path() / "validation_errors";
}

std::string stem(const Case& c, long seed) {
  char b[64];
  std::snprintf(b, sizeof b, "alpha%g_seed%ld", c.alpha, seed);
  return b;
}

// Runs sphero-run for every (case, seed) whose result is not cached yet, jobs at a time.
void make_runs(const fs::path& dir, long seeds, long jobs) {
  fs::create_directories(dir);
  std::vector<std::string> commands;
  for (const Case& c : kCases)
    for (long s = 1; s <= seeds; ++s) {
      const fs::path out = dir / (stem(c, s) + ".h5");
      if (fs::exists(out)) continue;
      char b[1024];
      std::snprintf(b, sizeof b,
                    "'%s' -N 256 -alpha %g -phi %g -gdot %g -strain 150 -transient 20 -seed %ld "
                    "-output '%s' -progress_every 1e9 > '%s.log' 2>&1",
                    SPHERO_RUN_EXE, c.alpha, c.phi, kGdot, s, out.c_str(), out.c_str());
      commands.push_back(b);
    }
  if (commands.empty()) return;
  std::cout << "running " << commands.size() << " tasks, " << jobs << " at a time (about 2 "
            << "CPU-minutes each) into " << dir << std::endl;
  std::mutex mu;
  std::size_t next = 0;
  std::vector<std::thread> pool;
  for (long j = 0; j < jobs; ++j)
    pool.emplace_back([&] {
      for (;;) {
        std::string cmd;
        {
          std::lock_guard<std::mutex> lock(mu);
          if (next >= commands.size()) return;
          cmd = commands[next++];
        }
        const int rc = std::system(cmd.c_str());
        std::lock_guard<std::mutex> lock(mu);
        if (rc != 0) std::cout << "failed (" << rc << "): " << cmd << std::endl;
      }
    });
  for (auto& t : pool) t.join();
}

// Rows [begin, end) of a series.
SampleSeries rows(const SampleSeries& s, std::size_t begin, std::size_t end) {
  SampleSeries out(s.names());
  std::vector<const std::vector<double>*> cols;
  for (const std::string& n : s.names()) cols.push_back(&s.column(n));
  std::vector<double> row(cols.size());
  for (std::size_t r = begin; r < end; ++r) {
    for (std::size_t c = 0; c < row.size(); ++c) row[c] = (*cols[c])[r];
    out.append(row);
  }
  return out;
}

struct SeedEstimate {
  double value, error, n_eff;
  double error_blocking, error_gamma;  // the two estimates the error is the larger of
  bool rest;                           // every condition of the flag but n_eff >= min_n_eff
};

struct Row {
  double ratio_all = 0;      // sd over all seeds / rms error
  double ratio_flagged = 0;  // the same over the flagged seeds (NaN for fewer than 3)
  int flagged = 0;
  double median_tau = 0, median_n_eff = 0;
};

double ratio_of(const std::vector<const SeedEstimate*>& e,
                double SeedEstimate::*error = &SeedEstimate::error) {
  if (e.size() < 3) return std::nan("");
  double m = 0, err2 = 0;
  for (const auto* x : e) m += x->value, err2 += x->*error * x->*error;
  m /= double(e.size());
  double v = 0;
  for (const auto* x : e) v += (x->value - m) * (x->value - m);
  return std::sqrt(v / double(e.size() - 1)) / std::sqrt(err2 / double(e.size()));
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(ErrorCalibration, SpreadOverErrorAndTheFlagOnRealRuns) {
  const long seeds = env_or("SPHERO_CALIBRATION_SEEDS", 12);
  const long jobs =
      env_or("SPHERO_CALIBRATION_JOBS", long(std::max(1u, std::thread::hardware_concurrency())));
  const fs::path dir = cache_dir();
  make_runs(dir, seeds, jobs);

  const double u = 1.0 / std::sqrt(2.0 * double(seeds - 1));
  const double min_n_eff = SummaryOptions{}.min_n_eff;
  SummaryOptions no_threshold;
  no_threshold.min_n_eff = 0;
  int failures = 0;
  std::printf(
      "\nspread/error over %ld seeds (u = %.2f); flag: seeds with converged at min_n_eff "
      "%.0f; tau_int (strain), n_eff: medians\n",
      seeds, u, min_n_eff);
  // Per threshold: flagged (seed, quantity) pairs, of them in rows above 1.4 (1 + u) (false
  // alarms), rows called converged, of them outside the goal, rows above 1.4 (1 + u) called, and
  // the pooled sum of squared normalised deviations over the flagged seeds of called rows.
  struct Sweep {
    int flags = 0, false_alarms = 0, called = 0, outside = 0, above_called = 0, pooled_n = 0;
    double pooled_z2 = 0;
    // Every flagged value, called row or not, against the mean of all seeds: the ratio a user
    // sees who trusts the flag of one run (seeds near the threshold that flag are those whose
    // error came out low).
    int every_n = 0;
    double every_z2 = 0;
  };
  std::map<double, Sweep> sweep;
  int pairs = 0;
  for (const Case& c : kCases) {
    std::vector<TaskResult> runs;
    for (long s = 1; s <= seeds; ++s) {
      const fs::path out = dir / (stem(c, s) + ".h5");
      ASSERT_TRUE(fs::exists(out)) << out << " (see its .log)";
      runs.push_back(read_task_result(out.string(), out.string() + ".final.txt"));
      ASSERT_EQ(runs.back().params.N, 256);
      ASSERT_EQ(runs.back().params.alpha, c.alpha);
    }
    // A drift common to all seeds (the state still ageing after the transient) enters a run's
    // own error but not the spread between seeds: the mean over seeds of (second half - first
    // half) against its standard error from the seeds themselves (t), and the spread of the
    // differences against their rms reported error.
    {
      std::map<std::string, std::vector<double>> diff, err2;
      for (const TaskResult& r : runs) {
        const SampleSeries& full = r.output.series;
        const std::size_t h = full.rows() / 2;
        const Summary a = summarize(rows(full, 0, h), kGdot, no_threshold);
        const Summary b = summarize(rows(full, h, 2 * h), kGdot, no_threshold);
        for (const char* q : kQuantities) {
          diff[q].push_back(b.at(q).value - a.at(q).value);
          err2[q].push_back(a.at(q).error * a.at(q).error + b.at(q).error * b.at(q).error);
        }
      }
      std::printf(
          "\nalpha %g: second half - first half over %ld seeds: t of the mean "
          "difference (seed spread), spread / rms reported error of the difference\n",
          c.alpha, seeds);
      for (const char* q : kQuantities) {
        const std::vector<double>& d = diff[q];
        double m = 0, e2 = 0;
        for (std::size_t k = 0; k < d.size(); ++k) m += d[k], e2 += err2[q][k];
        m /= double(d.size());
        double v = 0;
        for (const double x : d) v += (x - m) * (x - m);
        const double sd = std::sqrt(v / double(d.size() - 1));
        std::printf("  %-22s t %6.2f   ratio %5.2f\n", q, m / (sd / std::sqrt(double(d.size()))),
                    sd / std::sqrt(e2 / double(d.size())));
      }
    }
    for (const int half : {1, 0}) {
      std::map<std::string, std::vector<SeedEstimate>> est;
      std::map<std::string, std::vector<double>> taus;
      double sampled = 0;
      for (const TaskResult& r : runs) {
        const SampleSeries& full = r.output.series;
        const SampleSeries s = rows(full, 0, half ? full.rows() / 2 : full.rows());
        sampled = double(s.rows()) * r.params.sample_every;
        const Summary sum = summarize(s, kGdot, no_threshold);
        for (const char* q : kQuantities) {
          const Estimate& e = sum.at(q);
          est[q].push_back(
              {e.value, e.error, e.n_eff, e.error_blocking, e.error_gamma, e.converged});
          taus[q].push_back(e.tau_int);
        }
      }
      std::printf("\nalpha %g, phi %g, sampled strain %.0f (-strain %.0f)\n", c.alpha, c.phi,
                  sampled, sampled + 20);
      std::printf("  %-22s %8s %8s %6s %9s %8s %6s %6s   flagged at min_n_eff", "quantity", "ratio",
                  "flagged", "flag", "tau_int", "n_eff", "r_blk", "r_gam");
      for (double t : kThresholds) std::printf(" %4.0f", t);
      std::printf("\n");
      double pooled_z2 = 0;
      int pooled_n = 0;
      for (const char* q : kQuantities) {
        const std::vector<SeedEstimate>& e = est[q];
        std::vector<const SeedEstimate*> all, flagged;
        std::vector<double> neffs;
        for (const auto& x : e) {
          all.push_back(&x);
          neffs.push_back(x.n_eff);
          if (x.rest && x.n_eff >= min_n_eff) flagged.push_back(&x);
        }
        const double r_all = ratio_of(all), r_flag = ratio_of(flagged);
        const bool called = 2 * flagged.size() >= e.size();
        std::printf("  %-22s %8.2f %8.2f %3zu/%-2zu %9.3g %8.0f %6.2f %6.2f   %20s", q, r_all,
                    r_flag, flagged.size(), e.size(), median(taus[q]), median(neffs),
                    ratio_of(all, &SeedEstimate::error_blocking),
                    ratio_of(all, &SeedEstimate::error_gamma), "");
        pairs += int(e.size());
        double mean_all = 0;
        for (const auto& x : e) mean_all += x.value;
        mean_all /= double(e.size());
        for (double t : kThresholds) {
          std::vector<const SeedEstimate*> f;
          for (const auto& x : e)
            if (x.rest && x.n_eff >= t) f.push_back(&x);
          std::printf(" %4zu", f.size());
          Sweep& w = sweep[t];
          w.flags += int(f.size());
          for (const auto* x : f) {
            w.every_z2 += (x->value - mean_all) * (x->value - mean_all) / (x->error * x->error) *
                          double(e.size()) / double(e.size() - 1);
            ++w.every_n;
          }
          if (r_all > 1.4 * (1 + u)) w.false_alarms += int(f.size());
          if (2 * f.size() >= e.size()) {
            ++w.called;
            const double r = ratio_of(f);
            const double uf = 1.0 / std::sqrt(2.0 * double(f.size() - 1));
            if (!(r * (1 + 3 * uf) >= 0.8 && r * (1 - 3 * uf) <= 1.25)) ++w.outside;
            if (r_all > 1.4 * (1 + u)) ++w.above_called;
            double m = 0;
            for (const auto* x : f) m += x->value;
            m /= double(f.size());
            for (const auto* x : f) {
              w.pooled_z2 += (x->value - m) * (x->value - m) / (x->error * x->error) *
                             double(f.size()) / double(f.size() - 1);
              ++w.pooled_n;
            }
          }
        }
        std::string verdict;
        if (called) {
          const double uf = 1.0 / std::sqrt(2.0 * double(flagged.size() - 1));
          if (!(r_flag * (1 + 3 * uf) >= 0.8 && r_flag * (1 - 3 * uf) <= 1.25)) {
            verdict = "  <- ratio outside 0.8-1.25 beyond 3u: fails";
            ++failures;
          } else if (!(r_flag * (1 + 2 * uf) >= 0.8 && r_flag * (1 - 2 * uf) <= 1.25)) {
            verdict = "  <- ratio outside 0.8-1.25 beyond 2u (within 3u)";
          }
          double m = 0;
          for (const auto* x : flagged) m += x->value;
          m /= double(flagged.size());
          for (const auto* x : flagged) {
            pooled_z2 += (x->value - m) * (x->value - m) / (x->error * x->error) *
                         double(flagged.size()) / double(flagged.size() - 1);
            ++pooled_n;
          }
        }
        if (r_all > 1.4 * (1 + u) && called) {
          verdict = "  <- above 1.4 and called converged";
          ++failures;
        }
        std::printf("%s\n", verdict.c_str());
      }
      if (pooled_n)
        std::printf("  pooled ratio over the called-converged rows: %.2f (%d seed values)\n",
                    std::sqrt(pooled_z2 / pooled_n), pooled_n);
    }
  }
  std::printf(
      "\ncalibration of min_n_eff over both alphas and lengths (%d seed-quantity pairs): "
      "flags set, false alarms (flags in rows whose ratio is above 1.4 (1 + u)), rows "
      "called converged, of them outside 0.8-1.25 beyond 3u, rows above 1.4 (1 + u) "
      "called, pooled ratio of the called rows and of every flagged value (against the mean "
      "of all seeds)\n",
      pairs);
  for (const auto& [t, w] : sweep)
    std::printf(
        "  min_n_eff %4.0f: %4d flags, %3d false alarms, %3d rows called, %2d outside, %2d "
        "above 1.4 called, pooled %.2f, every flagged value %.2f\n",
        t, w.flags, w.false_alarms, w.called, w.outside, w.above_called,
        w.pooled_n ? std::sqrt(w.pooled_z2 / w.pooled_n) : std::nan(""),
        w.every_n ? std::sqrt(w.every_z2 / w.every_n) : std::nan(""));
  EXPECT_EQ(failures, 0) << "rows against the goals: see the table";
}

}  // namespace
}  // namespace sphero
