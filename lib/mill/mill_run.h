// Runs a mill model: warm-up to a steady state, then sampling of the collision ledger into
// spectra, of the wall loads into the mill power and (drums) of the charge's shape.
//
// Steady state: the power the walls put into the charge, averaged over each revolution, changes
// by less than `power_tolerance` between two consecutive revolutions (after at least
// `warmup_revolutions_min`, at most `warmup_revolutions_max`; the result says whether it was
// reached). Power is checked against the dissipation in the contacts over the sampling window:
// at steady state the two agree, apart from the kinetic energy change of the charge.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "dem/checkpoint.h"
#include "mill/charge_shape_series.h"
#include "mill/mill_config.h"
#include "mill/mill_model.h"
#include "mill/spectrum.h"

namespace clinker::mill {

struct MillRunResult {
  Spectrum spectrum;
  double power_mean = 0;                 // W, work rate of the walls on the charge while sampling
  double dissipation_mean = 0;           // W, energy removed in the contacts while sampling
  std::vector<double> revolution_power;  // W, per revolution, warm-up then sampling
  bool steady = false;
  double warmup_time = 0, sample_time = 0;  // s of mill time
  double max_overlap_ratio = 0;  // largest overlap / radius of the smaller body in any contact
  // The same per pair kind (PairKind order), warm-up and sampling: which contacts are too soft.
  std::array<double, kPairKinds> max_overlap_ratio_by_kind = {};
  int64_t steps = 0, collisions = 0;
  int64_t restarted_from_step = -1;  // the checkpoint's step when continued from one
  double dt = 0;
  double wall_seconds = 0;  // run time
  double particle_steps_per_second = 0;
  std::size_t snapshot_frames = 0;
  // Drums: the ball charge's shape, measured kShapeFramesPerRevolution times a revolution while
  // sampling (at least once, at the end).
  ChargeShapeSeries charge_shape;
};

// Our choice: 16 frames a revolution, a frame every 22.5° of the shell's turn, so that a sample of
// one revolution averages over 16 states of the cascade (one frame's Morrell power scatters by
// ±5 % in chamber 1); a measurement costs one pass over the balls, far less than a step.
inline constexpr double kShapeFramesPerRevolution = 16;

// Snapshots of the charge while sampling (none when `directory` is empty).
struct SnapshotOptions {
  std::filesystem::path directory;
  double per_revolution = 8;  // frames per revolution of the disk or shell
};

// With `checkpoint` (docs/mill.md, "Checkpoints"): writes checkpoints at its interval and, when
// it names a restart file, continues from it; the result is then bitwise that of the
// uninterrupted run.
MillRunResult run_mill(MillModel& model, const RunParameters& run,
                       const SnapshotOptions& snapshots = {},
                       const dem::CheckpointSchedule& checkpoint = {});

}  // namespace clinker::mill
