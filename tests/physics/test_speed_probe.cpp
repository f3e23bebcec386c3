// The speed probe: a short representative run that measures ns per particle-step.
#include <gtest/gtest.h>

#include <cmath>

#include "sphero/core/error.hpp"
#include "sphero/run/speed_probe.hpp"

namespace sphero {
namespace {

TEST(SpeedProbe, MeasuresChunksQuickly) {
  const SpeedProbe r = probe_speed();
  const SpeedProbeParams p;
  EXPECT_EQ(r.N, 256);
  ASSERT_EQ(r.chunk_ns.size(), std::size_t(p.chunks));
  EXPECT_EQ(r.timed_steps, p.chunks * p.chunk_steps);
  EXPECT_GT(r.relax_steps, 0);  // the placement at phi = 0.85 overlaps
  EXPECT_TRUE(std::isfinite(r.ns_per_particle_step));
  EXPECT_GT(r.min_ns, 0);
  EXPECT_LE(r.min_ns, r.ns_per_particle_step);
  EXPECT_LE(r.ns_per_particle_step, r.max_ns);
#ifdef NDEBUG
  // 0.25 to 0.35 s measured for an optimised build with the machine's two cores busy;
  // unoptimised and sanitizer builds are far slower and not held to it.
  EXPECT_LT(r.seconds, 2);
#endif
  EXPECT_LE(r.setup_seconds, r.seconds);
}

TEST(SpeedProbe, RefusesEmptyChunks) {
  SpeedProbeParams p;
  p.chunks = 0;
  EXPECT_THROW(probe_speed(p), Error);
}

}  // namespace
}  // namespace sphero
