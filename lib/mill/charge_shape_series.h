// The charge shape of a drum over many frames: `mill run` measures it at regular times while it
// samples, `mill shape` from a run's snapshots. One frame's shape scatters (chamber 1's frames by
// ±5 % in Morrell's power); the mean over the frames is what the power check should take.
//
// The mean shape: each scalar's mean over the frames (toe and shoulder as angles, FrameMean),
// Morrell's z as the mean zero-speed radius r_0 over the mean inner radius r_i (not the mean of
// the frames' ratios), the speed profile pooled per radial bin (mass-weighted), and the mean of
// the frames' R².
#pragma once

#include <array>
#include <string>
#include <vector>

#include "dem/checkpoint.h"
#include "mill/charge_shape.h"

namespace clinker::mill {

class ChargeShapeSeries {
 public:
  void add(const ChargeShape& frame);
  // A frame without a measurable shape (ConfigError from measure_charge_shape): counted, and
  // its reason kept for the one warning a run gives.
  void skip(std::string why);

  int frames() const { return static_cast<int>(rows_.size()); }
  int skipped() const { return skipped_; }
  const std::string& last_skip_reason() const { return why_; }

  // The mean shape; frames() > 0.
  ChargeShape mean() const;
  // Frame k's scalars (0 <= k < frames(); no speed profile): for the frame-to-frame spread.
  ChargeShape frame(int k) const;

  // For the run's checkpoint (section "mill.run").
  void save(dem::CheckpointWriter& out) const;
  void restore(dem::CheckpointReader& in);

 private:
  // toe, shoulder, r_i, r_0, slip, β, bed density, R², x_c, angle resolution
  static constexpr int kFields = 10;
  using Row = std::array<double, kFields>;
  static ChargeShape shape_of(const Row& row);  // the scalars, no profile
  double column_mean(int field) const;

  std::vector<Row> rows_;
  std::vector<RadialSpeed> pooled_;  // per bin from the shell: sums of m, m r, m v
  int skipped_ = 0;
  std::string why_;
};

}  // namespace clinker::mill
