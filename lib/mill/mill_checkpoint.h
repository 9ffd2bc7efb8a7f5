// The mill run's part of the engine's checkpoint (section "mill.run"; docs/mill.md,
// "Checkpoints"): where the run loop is, the spectrum and power sums so far, the ledger
// consumer's memory of split contacts, the snapshot frames written and the charge-shape frames
// measured. Internal to run_mill.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <unordered_set>
#include <utility>
#include <vector>

#include "dem/checkpoint.h"
#include "mill/mill_run.h"
#include "mill/snapshots.h"
#include "mill/spectrum.h"

namespace clinker::mill {

struct RunLoopState {
  bool sampling = false;
  int64_t revolution = 0;  // warm-up revolutions done
  int64_t step = 0;        // steps done in this warm-up revolution, or in the sampling
  double work = 0;         // J the walls did in this warm-up revolution, or while sampling
  // J, while sampling; `dissipated`: the sampled records' totals minus the contacts' lives at the
  // sample's start (MillModel::live_dissipation), to which the lives at its end are added.
  double revolution_work = 0, dissipated = 0;
  std::vector<double> snapshot_times;  // frames written before the checkpoint
};

// The pairs whose last ledger piece said `continued` (a contact longer than the ledger's maximum
// duration, split): looked up for every record, so hashed; checkpoints hold them sorted.
struct PairHash {
  std::size_t operator()(const std::pair<int64_t, int64_t>& p) const noexcept {
    return std::size_t(uint64_t(p.first) * 0x9E3779B97F4A7C15ull ^ uint64_t(p.second));
  }
};
using ContinuingPairs = std::unordered_set<std::pair<int64_t, int64_t>, PairHash>;

// References to run_mill's locals: valid while run_mill runs (it removes the state on exit).
std::shared_ptr<dem::CheckpointState> make_run_checkpoint_state(
    RunLoopState& loop, MillRunResult& result, SpectrumAccumulator& spectrum,
    ContinuingPairs& continuing, const std::optional<SnapshotWriter>& snapshots);

inline constexpr const char* kRunCheckpointName = "mill.run";

}  // namespace clinker::mill
