// Snapshots of a mill charge for ParaView (or any VTK reader), like the paper's Fig. 5a: one
// legacy-VTK polydata file per frame, particles as points with their radius, speed, velocity and
// group, plus a `.vtk.series` index (ParaView's JSON file-series format) that gives each frame its
// mill time. Frames are written atomically (.tmp + rename), so a killed run leaves whole frames
// only.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "dem/simulation.h"
#include "mill/charge_shape.h"

namespace clinker::mill {

class SnapshotWriter {
 public:
  // Frames go to `directory` (created if missing) as `<stem>_NNNNN.vtk`.
  SnapshotWriter(std::filesystem::path directory, std::string stem = "charge");

  void write(const dem::Simulation& sim);
  // Writes the series index; call once after the last frame.
  void finish();

  std::size_t frames() const { return times_.size(); }
  // For checkpoints: the mill times of the frames written so far, and taking them back after a
  // restart (the frame files are on disk already).
  const std::vector<double>& times() const { return times_; }
  void resume(std::vector<double> times) { times_ = std::move(times); }

 private:
  std::filesystem::path directory_;
  std::string stem_;
  std::vector<double> times_;
};

// Reads a frame this writer wrote back: positions, velocities (frames written before the
// velocity was added lack it: FileError), radii and groups (when the frame has them); masses from
// the radii and `density` (kg/m³). Throws FileError naming the file and what is missing or
// malformed.
ChargeFrame read_snapshot_frame(const std::filesystem::path& path, double density);

// The particles of one group (kBallGroup: the balls, whose shape Morrell's model describes; the
// clinker rides in their voids). A frame without groups (written before they were) is all balls.
ChargeFrame particles_of_group(const ChargeFrame& frame, int group);

}  // namespace clinker::mill
