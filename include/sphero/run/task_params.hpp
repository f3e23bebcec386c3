#pragma once
// One task: (alpha, phi, gdot, seed) plus N, dt and the strains. A task's result depends only on
// these. Strains and the sampling interval are in units of strain; the defaults are the paper's.
#include <cstdint>
#include <string>

#include "sphero/core/array_map.hpp"

namespace sphero {

struct TaskParams {
  double alpha = 0.01;         // asphericity A/R
  double phi = 0.845;          // packing fraction
  double gdot = 1e-4;          // strain rate
  std::uint64_t seed = 1;      // initial placement
  long long N = 1024;          // particles (even: half small, half big)
  double size_ratio = 1.4;     // R_big / R_small
  double dt = 0.02;            // Heun time step
  double strain = 150;         // total strain
  double transient = 20;       // strain discarded before sampling
  double sample_every = 0.01;  // strain between samples
  double skin = 0.3;           // neighbour-list skin
  // Start-up relaxation (see dynamics/initial_state.hpp).
  double relax_max_motion = 0.01;
  double relax_target = 0.5;
  long long relax_max_steps = 200000;
  // Contact statistics (see measure/contact_measurement.hpp).
  int side_weight = 2;            // weight of a side-to-side contact in the rattler rule (1 or 2)
  int cap_bins = 45;              // P(vartheta) bins on each cap
  int flat_bins = 30;             // P(vartheta) bins on the flat side
  int theta_bins = 90;            // P(theta) bins
  long long block_samples = 100;  // samples per block row of the histograms (their errors)

  // Refuses values outside their ranges, naming the option ("-phi"), the value and the range.
  void validate() const;
  // Also refuses a box too small for the nearest-image rule, naming the smallest N that works.
  void validate_box() const;

  long long total_steps() const;      // round(strain / (gdot dt))
  long long transient_steps() const;  // round(transient / (gdot dt))
  long long sample_interval() const;  // max(1, round(sample_every / (gdot dt))) steps
  bool is_sample_step(long long step) const {
    return step >= transient_steps() && (step - transient_steps()) % sample_interval() == 0;
  }
  long long sample_count() const;  // sample steps among 0 .. total_steps() - 1

  // As named numbers (for checkpoints and result attributes) and back; the model options are
  // the ones a restart must not change.
  ArrayMap to_map() const;
  static TaskParams from_map(const ArrayMap& m);
  // Empty when the model of `other` is the same; else a message naming the first difference.
  std::string model_difference(const TaskParams& other) const;
};

}  // namespace sphero
