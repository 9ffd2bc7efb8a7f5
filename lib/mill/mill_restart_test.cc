// Mill checkpoints: a run interrupted at checkpoints (one in the warm-up, one while sampling) and
// continued from them gives bitwise the spectrum, powers, charge and charge shape of the
// uninterrupted run.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/config.h"
#include "mill/mill_config.h"
#include "mill/mill_model.h"
#include "mill/mill_run.h"

namespace clinker::mill {
namespace {

namespace fs = std::filesystem;

struct Interrupted {};

// The small drum of tests/data/restart_drum.toml: 1.3 revolutions, about 7000 steps.
MillConfig drum() {
  auto doc = config::Document::from_file(CLINKER_TESTS_DATA_DIR "/restart_drum.toml");
  MillConfig c = read_mill_config(doc.root());
  doc.finish();
  return c;
}

std::vector<double> charge_by_id(const MillModel& m) {
  const auto& sim = *m.simulation;
  const auto& p = sim.particles();
  std::vector<double> out;
  for (std::size_t id = 0; id < p.size(); ++id) {
    const int64_t i = sim.index_of(int64_t(id));
    for (const auto& v : {p.position[i], p.velocity[i], p.angular_velocity[i]}) {
      out.insert(out.end(), {v.x, v.y, v.z});
    }
  }
  return out;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

TEST(MillRestart, ContinuesBitForBitFromCheckpointsInTheWarmUpAndTheSampling) {
  const MillConfig c = drum();
  MillModel straight_model = build_mill(c);
  const MillRunResult straight = run_mill(straight_model, c.run);
  const int64_t steps = straight.steps;
  ASSERT_GT(straight.collisions, 100);
  const int64_t warmup_steps = std::llround(straight.warmup_time / straight.dt);

  const fs::path path =
      fs::temp_directory_path() / ("clinker_mill_restart_" + std::to_string(::getpid()));
  dem::CheckpointSchedule ck;
  ck.path = path;
  ck.every_steps = steps / 5;
  ck.identity = "drum test";
  // Killed after every checkpoint and restarted from it, until one past the middle of the
  // sampling has been taken (the one at its start holds no charge-shape frame yet); then run to
  // the end.
  ASSERT_LT(ck.every_steps, warmup_steps);
  int64_t killed_at = 0;
  ck.written = [&](const fs::path&) { throw Interrupted{}; };
  {
    MillModel m = build_mill(c);
    EXPECT_THROW(run_mill(m, c.run, {}, ck), Interrupted);
    killed_at = m.simulation->step_count();
  }
  EXPECT_EQ(killed_at, ck.every_steps);
  ck.restart = path;
  while (killed_at <= warmup_steps + (steps - warmup_steps) / 2) {
    MillModel m = build_mill(c);
    EXPECT_THROW(run_mill(m, c.run, {}, ck), Interrupted);
    ASSERT_GT(m.simulation->step_count(), killed_at);
    killed_at = m.simulation->step_count();
  }
  ck.written = nullptr;
  MillModel m = build_mill(c);
  const MillRunResult resumed = run_mill(m, c.run, {}, ck);
  EXPECT_EQ(resumed.restarted_from_step, killed_at);  // it did continue, not start afresh
  EXPECT_EQ(resumed.steps, steps);
  EXPECT_EQ(resumed.collisions, straight.collisions);
  EXPECT_EQ(resumed.power_mean, straight.power_mean);
  EXPECT_EQ(resumed.dissipation_mean, straight.dissipation_mean);
  EXPECT_EQ(resumed.warmup_time, straight.warmup_time);
  EXPECT_EQ(resumed.max_overlap_ratio, straight.max_overlap_ratio);
  EXPECT_EQ(resumed.max_overlap_ratio_by_kind, straight.max_overlap_ratio_by_kind);
  EXPECT_TRUE(same_bits(resumed.revolution_power, straight.revolution_power));
  for (int mode = 0; mode < kModes; ++mode) {
    for (int kind = 0; kind < kPairKinds; ++kind) {
      const Histogram& a = straight.spectrum.histograms[mode][kind];
      const Histogram& b = resumed.spectrum.histograms[mode][kind];
      EXPECT_EQ(a.count, b.count) << mode << " " << kind;
      EXPECT_TRUE(same_bits(a.energy, b.energy)) << mode << " " << kind;
      EXPECT_EQ(a.underflow_energy, b.underflow_energy);
      EXPECT_EQ(a.overflow_count, b.overflow_count);
    }
  }
  EXPECT_TRUE(same_bits(charge_by_id(straight_model), charge_by_id(m)));
  // The charge-shape frames measured before the last checkpoint came back with it (all 4 of the
  // 0.3 revolutions sampled at 16 frames a revolution), and their mean is bitwise the same.
  EXPECT_EQ(straight.charge_shape.frames() + straight.charge_shape.skipped(),
            std::llround(std::floor(0.3 * kShapeFramesPerRevolution)));
  EXPECT_EQ(resumed.charge_shape.frames(), straight.charge_shape.frames());
  EXPECT_EQ(resumed.charge_shape.skipped(), straight.charge_shape.skipped());
  ASSERT_GT(straight.charge_shape.frames(), 1);
  const ChargeShape a = straight.charge_shape.mean(), b = resumed.charge_shape.mean();
  EXPECT_EQ(a.morrell.toe_angle, b.morrell.toe_angle);
  EXPECT_EQ(a.morrell.shoulder_angle, b.morrell.shoulder_angle);
  EXPECT_EQ(a.morrell.inner_radius, b.morrell.inner_radius);
  EXPECT_EQ(a.morrell.zero_speed_factor, b.morrell.zero_speed_factor);
  EXPECT_EQ(a.speed_profile_r2, b.speed_profile_r2);
  ASSERT_EQ(a.speed_profile.size(), b.speed_profile.size());
  for (std::size_t k = 0; k < a.speed_profile.size(); ++k) {
    EXPECT_EQ(a.speed_profile[k].speed, b.speed_profile[k].speed) << k;
  }
  fs::remove(path);
}

}  // namespace
}  // namespace clinker::mill
