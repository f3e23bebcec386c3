// The output layout a sweep archive allocates from: the same as what a real task writes, and the
// same for every alpha, phi, gdot and seed (only the shared bin options change it).
#include <gtest/gtest.h>

#include "sphero/run/output_layout.hpp"
#include "sphero/run/summary.hpp"
#include "sphero/run/task_run.hpp"

namespace sphero {
namespace {

TaskParams tiny(double alpha) {
  TaskParams p;
  p.N = 64, p.alpha = alpha, p.phi = 0.8, p.gdot = 1e-2;
  p.strain = 0.2, p.transient = 0.1, p.sample_every = 0.01;
  p.block_samples = 4;
  return p;
}

TEST(OutputLayout, IsWhatARealTaskProduces) {
  for (const double alpha : {0.0, 1.0}) {
    TaskRun run(tiny(alpha));
    run.advance(1 << 20);
    ASSERT_TRUE(run.finished());
    const OutputLayout layout = output_layout(tiny(alpha));
    OutputLayout real;
    real.series = run.sampler().series().names();
    for (const auto& kv : summarize(run.sampler().series(), 1e-2))
      real.averages.push_back(kv.first);
    ArrayMap m;
    run.sampler().results(m);
    for (const auto& [k, v] : m) real.measurements.emplace_back(k, v.size());
    EXPECT_EQ(layout.averages, real.averages) << alpha;
    EXPECT_EQ(layout.series, real.series) << alpha;
    EXPECT_EQ(layout.measurements, real.measurements) << alpha;
    EXPECT_GT(layout.averages.size(), 40u);
    EXPECT_GT(layout.measurements.size(), 20u);
  }
}

TEST(OutputLayout, DependsOnlyOnTheSharedOptions) {
  const OutputLayout ref = output_layout(tiny(1));
  for (const double alpha : {0.0, 0.001, 4.0, 100.0}) {
    TaskParams p = tiny(alpha);
    p.phi = 0.9, p.gdot = 1e-6, p.seed = 77;
    EXPECT_TRUE(output_layout(p) == ref) << alpha;
  }
  TaskParams bins = tiny(1);
  bins.cap_bins = 10;
  EXPECT_FALSE(output_layout(bins) == ref);
}

}  // namespace
}  // namespace sphero
