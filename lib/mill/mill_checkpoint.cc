#include "mill/mill_checkpoint.h"

#include <fmt/format.h>

#include "core/error.h"

namespace clinker::mill {

void SpectrumAccumulator::resume(const Spectrum& s) {
  if (s.bin_edges != spectrum_.bin_edges) {
    throw FileError("checkpoint: the spectrum's bins differ from this run's");
  }
  spectrum_ = s;
}

namespace {

void save_histogram(dem::CheckpointWriter& out, const Histogram& h) {
  out.vec(h.count);
  out.vec(h.energy);
  out.pod(h.underflow_count);
  out.pod(h.overflow_count);
  out.pod(h.underflow_energy);
  out.pod(h.overflow_energy);
}

void restore_histogram(dem::CheckpointReader& in, Histogram& h, std::size_t bins) {
  in.vec(h.count);
  in.vec(h.energy);
  if (h.count.size() != bins || h.energy.size() != bins) in.fail("a histogram has other bins");
  in.pod(h.underflow_count);
  in.pod(h.overflow_count);
  in.pod(h.underflow_energy);
  in.pod(h.overflow_energy);
}

}  // namespace

std::shared_ptr<dem::CheckpointState> make_run_checkpoint_state(
    RunLoopState& loop, MillRunResult& result, SpectrumAccumulator& spectrum,
    ContinuingPairs& continuing, const std::optional<SnapshotWriter>& snapshots) {
  auto save = [&](dem::CheckpointWriter& out) {
    out.pod(uint8_t(loop.sampling));
    out.pod(loop.revolution);
    out.pod(loop.step);
    out.pod(loop.work);
    out.pod(loop.revolution_work);
    out.pod(loop.dissipated);
    out.vec(snapshots ? snapshots->times() : std::vector<double>{});
    out.vec(result.revolution_power);
    out.pod(uint8_t(result.steady));
    out.pod(result.warmup_time);
    out.pod(result.max_overlap_ratio);
    for (double ratio : result.max_overlap_ratio_by_kind) out.pod(ratio);
    out.pod(result.collisions);
    out.pairs(std::set<std::pair<int64_t, int64_t>>(continuing.begin(), continuing.end()));
    const Spectrum& s = spectrum.so_far();
    out.vec(s.bin_edges);
    for (const auto& per_mode : s.histograms) {
      for (const Histogram& h : per_mode) save_histogram(out, h);
    }
    result.charge_shape.save(out);
  };
  auto restore = [&](dem::CheckpointReader& in) {
    loop.sampling = in.get<uint8_t>() != 0;
    in.pod(loop.revolution);
    in.pod(loop.step);
    in.pod(loop.work);
    in.pod(loop.revolution_work);
    in.pod(loop.dissipated);
    in.vec(loop.snapshot_times);
    in.vec(result.revolution_power);
    result.steady = in.get<uint8_t>() != 0;
    in.pod(result.warmup_time);
    in.pod(result.max_overlap_ratio);
    for (double& ratio : result.max_overlap_ratio_by_kind) in.pod(ratio);
    in.pod(result.collisions);
    std::set<std::pair<int64_t, int64_t>> pairs;
    in.pairs(pairs);
    continuing = ContinuingPairs(pairs.begin(), pairs.end());
    Spectrum s;
    in.vec(s.bin_edges);
    if (s.bin_edges != spectrum.so_far().bin_edges) {
      in.fail(fmt::format("the spectrum has {} bin edges from {:.4g} J, this run {} from {:.4g} J",
                          s.bin_edges.size(), s.bin_edges.empty() ? 0.0 : s.bin_edges[0],
                          spectrum.so_far().bin_edges.size(), spectrum.so_far().bin_edges[0]));
    }
    for (auto& per_mode : s.histograms) {
      for (Histogram& h : per_mode) restore_histogram(in, h, s.bin_edges.size() - 1);
    }
    spectrum.resume(s);
    result.charge_shape.restore(in);
  };
  // Version 2: the largest overlap per pair kind after the overall one. Version 3: `dissipated`
  // is the sampled records' totals minus the lives at the sample's start (version 2 summed each
  // step's dissipation), so a version-2 state is refused. Version 4: the charge-shape frames
  // measured so far, at the end.
  return std::make_shared<dem::FunctionCheckpointState>(kRunCheckpointName, 4, save, restore);
}

}  // namespace clinker::mill
