#pragma once
// The starting configuration of a run.
//
// Placement (SPEC section 1): particles one by one at random positions and orientations, a
// placement retried whenever its spine would cross an already placed spine; bounded tries.
//
// Start-up relaxation (our addition; the paper starts shearing from the random placement): a
// random start at high density has overlaps so deep that the first steps of full-size dynamics can
// push one spine through another. Before the shearing clock starts, the configuration is relaxed
// without shear by overdamped steps whose per-particle motion is capped (centre displacement
// plus spine-tip sweep at most `max_motion`), until no pair is closer than `target_r_over_d`
// times its contact distance or `max_steps` is reached. A step that would cross spines is undone
// and repeated with half the cap. A pair deeper than half its contact distance repels with its
// force scaled by d / (2 r), a barrier that diverges at r = 0, so that a pair's other contacts
// cannot press its spines through each other step after step (initial_state.cpp). The relaxed
// state is a deterministic function of the seed.
#include <cstdint>
#include <functional>

#include "sphero/geometry/configuration.hpp"

namespace sphero {

struct PlacementParams {
  std::size_t N = 1024;
  double alpha = 0.01;
  double phi = 0.845;
  double size_ratio = 1.4;
  std::uint64_t seed = 1;
  long long max_tries = 1000000;  // placement attempts in all before giving up
};

// Throws sphero::Error when the placement cannot be completed within max_tries.
Configuration random_placement(const PlacementParams& p);

struct RelaxParams {
  double dt = 0.02;
  double max_motion = 0.01;      // cap on a particle's motion per step (units of 2 R_small)
  double target_r_over_d = 0.5;  // stop when every touching pair has r >= this * d
  long long max_steps = 200000;
  double skin = 0.3;
  // Asked every 64 steps; true stops the relaxation with sphero::Interrupted (it is deterministic,
  // so a later start redoes it bit for bit). Empty: never stop.
  std::function<bool()> stop;
};

struct RelaxReport {
  long long steps = 0;
  double min_r_over_d = 0;  // at the end
  int halvings = 0;         // steps repeated with a smaller cap
  bool reached = false;
};

// Relaxes c in place (gamma and positions wrapped at the end). Throws sphero::Error if the
// configuration has crossed spines that the relaxation cannot undo.
RelaxReport startup_relaxation(Configuration& c, const RelaxParams& p);

}  // namespace sphero
