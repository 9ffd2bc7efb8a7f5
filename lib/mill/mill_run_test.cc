// Mill DEM runs checked against what the physics requires (label: regression; ~1 min in all).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include <unistd.h>

#include "core/error.h"

#include "core/config.h"
#include "mill/mill_config.h"
#include "mill/mill_model.h"
#include "mill/mill_run.h"
#include "mill/power_correlation.h"

namespace clinker::mill {
namespace {

constexpr PairKind kBallKinds[] = {PairKind::kBallBall, PairKind::kBallWall};

MillConfig config_of(std::string_view toml) {
  auto doc = config::Document::from_string(toml, "test.toml");
  MillConfig c = read_mill_config(doc.root());
  doc.finish();
  return c;
}

MillRunResult run_p6(double rpm, double dt_fraction, double sample_revolutions) {
  MillConfig c = config_of(fmt::format(R"([mill]
kind = "planetary"
disk_speed = "{} rpm"
[run]
time_step_fraction = {}
warmup_revolutions_min = 3
warmup_revolutions_max = 30
sample_revolutions = {}
)",
                                       rpm, dt_fraction, sample_revolutions));
  MillModel m = build_mill(c);
  return run_mill(m, c.run);
}

// The paper (Fig. 6): the energy of the planetary mill's collisions rises with the disk speed.
// Each spectrum holds thousands of collisions, so the energy-weighted mean energy is a stable
// statistic; speeds 1.5x apart move it by well over its run-to-run scatter (a few %).
TEST(MillRun, PlanetaryCollisionEnergyGrowsWithDiskSpeed) {
  double previous = 0;
  for (double rpm : {250.0, 400.0, 600.0}) {
    MillRunResult r = run_p6(rpm, 0.04, 5);
    ASSERT_TRUE(r.steady) << rpm << " rpm";
    EXPECT_GT(r.collisions, 2000);
    double mean = r.spectrum.energy_weighted_mean(Mode::kTotal, kBallKinds);
    EXPECT_GT(mean, 1.3 * previous) << rpm << " rpm";
    previous = mean;
  }
}

// A drum's revolution can take an hour: the log gets each revolution's power as it ends, the
// warm-up's with its distance from the one before, and says when the power is steady.
TEST(MillRun, LogsEveryRevolutionsPowerAndWhenItIsSteady) {
  std::ostringstream log;
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "capture", std::make_shared<spdlog::sinks::ostream_sink_st>(log)));
  // A loose tolerance, so that the warm-up ends at its second revolution of at most 5.
  MillConfig c = config_of(R"([mill]
kind = "planetary"
[run]
time_step_fraction = 0.04
warmup_revolutions_min = 2
warmup_revolutions_max = 5
power_tolerance = "90 %"
sample_revolutions = 2
)");
  MillModel m = build_mill(c);
  const MillRunResult r = run_mill(m, c.run);
  spdlog::set_default_logger(previous);
  ASSERT_TRUE(r.steady);
  ASSERT_EQ(r.revolution_power.size(), 4u);
  const std::vector<double>& p = r.revolution_power;
  const std::string text = log.str();
  for (const std::string& line :
       {fmt::format("mill: warm-up revolution 1 of at most 5: {:.4g} W\n", p[0]),
        fmt::format("mill: warm-up revolution 2 of at most 5: {:.4g} W ({:+.2f} % from the one "
                    "before; steady within 90 %)\n",
                    p[1], 100 * (p[1] - p[0]) / p[1]),
        fmt::format("mill: steady after 2 warm-up revolutions; sampling {:.4g} s\n",
                    2 * m.revolution_period),
        fmt::format("mill: sampled revolution 1: {:.4g} W\n", p[2]),
        fmt::format("mill: sampled revolution 2: {:.4g} W\n", p[3])}) {
    EXPECT_NE(text.find(line), std::string::npos) << line << " not in:\n" << text;
  }
  EXPECT_EQ(text.find("revolution 3 of"), std::string::npos) << text;
}

// At steady state the power the bowl walls put into the charge is what the contacts dissipate.
// The measured gap is first order in dt (2.5 % at t_c/25, 0.85 % at t_c/50); the issue asks for
// 2 % over >= 5 revolutions, which the default t_c/50 meets.
TEST(MillRun, WallPowerEqualsDissipationAtSteadyState) {
  MillRunResult r = run_p6(400, 0.02, 6);
  ASSERT_TRUE(r.steady);
  EXPECT_NEAR(r.dissipation_mean / r.power_mean, 1.0, 0.02);
  // Each of the 6 sampled revolutions has its power, and they average to the sample's (T/dt is
  // not a whole number here, so the revolutions differ by a step: relative 1e-4 covers that).
  const double period = r.sample_time / 6;
  const auto warmup = static_cast<std::size_t>(std::lround(r.warmup_time / period));
  ASSERT_EQ(r.revolution_power.size(), warmup + 6);
  double sum = 0;
  for (std::size_t k = warmup; k < warmup + 6; ++k) sum += r.revolution_power[k];
  EXPECT_NEAR(sum / 6 / r.power_mean, 1.0, 1e-4);
  // And the spectrum's total power is the dissipation the ledger saw, to the few contacts still
  // open at the end of sampling (< 3 % here).
  EXPECT_NEAR(r.spectrum.total_power(Mode::kTotal) / r.dissipation_mean, 1.0, 0.03);
}

// A drum's regime follows its Froude number Ω²R/g (the fraction of critical speed squared):
// above critical the charge centrifuges and rides round with the shell; well below, it stays in
// the lower part of the drum. A small drum (tests/data/small_lifter_drum.toml: 0.5 m, 20 mm
// balls, soft contacts, rough lifters) keeps this quick.
MillModel small_drum(double critical_fraction, MillRunResult* result) {
  auto doc = config::Document::from_file(CLINKER_TESTS_DATA_DIR "/small_lifter_drum.toml");
  doc.apply_override(fmt::format("mill.critical_fraction={}", critical_fraction));
  MillConfig c = read_mill_config(doc.root());
  doc.finish();
  MillModel m = build_mill(c);
  *result = run_mill(m, c.run);
  return m;
}

// Distance of the charge's centre of mass from the drum axis.
double centre_of_mass_offset(const MillModel& m) {
  const auto& p = m.simulation->particles();
  double x = 0, y = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    x += p.position[i].x;
    y += p.position[i].y;
  }
  return std::hypot(x, y) / static_cast<double>(p.size());
}

TEST(MillRun, DrumCentrifugesAboveCriticalSpeedAndCascadesBelow) {
  // Centrifuging spreads the charge into a ring round the shell: its centre of mass moves to the
  // axis. Cascading keeps a bed at the bottom: a 30 % segment has its centroid about 0.55 R from
  // the axis, whatever angle the bed takes. Thresholds: < 0.3 R and > 0.35 R. (Measured with
  // the staggered 3-D charge: 0.24 R at 1.45 critical after 1.5 warm-up revolutions, still
  // gathering into the ring: 0.21 R after 3, 0.18 R after 5; 0.53 R at 0.4 critical. The 2-D
  // monolayers of the old cubic lattice reached < 0.15 R within 1.5 revolutions.)
  const double R = 0.25;
  MillRunResult fast_result, slow_result;
  MillModel fast = small_drum(1.45, &fast_result);
  MillModel slow = small_drum(0.4, &slow_result);
  EXPECT_LT(centre_of_mass_offset(fast), 0.3 * R);
  EXPECT_GT(centre_of_mass_offset(slow), 0.35 * R);
}

// The run reports the largest overlap per pair kind, relative to the smaller radius. With the
// The P6 for half a revolution of warm-up and of sampling, with or without the clinker.
MillConfig short_p6(std::string_view clinker) {
  return config_of(fmt::format(R"([mill]
kind = "planetary"
{}
[run]
time_step_fraction = 0.1
warmup_revolutions_min = 0.5
warmup_revolutions_max = 0.5
sample_revolutions = 0.5
)",
                               clinker));
}

// No two particles of a drum slice of length L overlap, across its periodic ends too, and every
// one lies inside radius `inner` (the lifters' tops, or the shell).
void expect_apart_and_inside(const MillModel& m, double length, double inner) {
  const auto& p = m.simulation->particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_LE(std::hypot(p.position[i].x, p.position[i].y) + p.radius[i], inner) << i;
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      dem::Vec3 d = p.position[j] - p.position[i];
      d.z -= length * std::round(d.z / length);
      ASSERT_GE(dem::norm(d), p.radius[i] + p.radius[j]) << i << " and " << j;
    }
  }
}

// Clinker in a drum slice: the requested mass (to within one particle: the draw stops at the
// first particle past it), placed without an overlap (across the periodic ends too) and clear of
// the lifters, from the bottom up, so in and over the ball bed; within 0.1 s of falling it
// meets balls, clinker and the liner, each pair kind in the spectrum. Without clinker.mass a
// drum's clinker is refused by name (a slice has no default charge). 400 g (~2200 particles)
// reach into the ball bed, where sites next to a ball across the periodic ends are met: a
// placement that ignores the ends overlaps there. (2 s.)
TEST(MillRun, DrumTakesClinkerInAndOverTheBallBed) {
  const std::string drum = R"([mill]
kind = "drum"
diameter = "0.5 m"
slice_length = "0.08 m"
liner = "lifting"
lifters = 16
lifter_height = "20 mm"
lifter_width = "20 mm"
[balls]
diameter_min = "20 mm"
diameter_max = "20 mm"
[run]
time_step_fraction = 0.1
warmup_revolutions_min = 0
warmup_revolutions_max = 0
sample_time = "0.1 s"
[clinker]
enabled = true
diameter_min = "4 mm"
diameter_max = "6 mm"
)";
  try {
    config_of(drum);
    ADD_FAILURE() << "a drum's clinker without a mass was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("clinker.mass"), std::string::npos) << e.what();
  }
  const MillConfig c = config_of(drum + "mass = \"400 g\"\n");
  MillModel m = build_mill(c);
  const double m_largest = 3150.0 * std::numbers::pi / 6.0 * std::pow(0.006, 3);
  EXPECT_GE(m.clinker_mass, 0.400);
  EXPECT_LT(m.clinker_mass, 0.400 + m_largest);
  EXPECT_GT(m.clinker_particles, 1500);
  const auto& p = m.simulation->particles();
  ASSERT_EQ(static_cast<int64_t>(p.size()), m.balls + m.clinker_particles);
  expect_apart_and_inside(m, 0.08, 0.25 - 0.02);  // inside the lifters' tops, R - h
  double clinker_y = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.group[i] != kBallGroup) clinker_y += p.position[i].y / double(m.clinker_particles);
  }
  EXPECT_LT(clinker_y, 0.0);  // the lower half, with the balls
  const MillRunResult r = run_mill(m, c.run);
  for (auto k : {PairKind::kBallClinker, PairKind::kClinkerClinker, PairKind::kClinkerWall}) {
    int64_t collisions = 0;
    for (auto n : r.spectrum.histograms[static_cast<int>(Mode::kTotal)][static_cast<int>(k)].count)
      collisions += n;
    EXPECT_GT(collisions, 0) << name(k);
  }
}

// A wide ball-size range sets the drum's lattice by its largest ball, and Bond's mill as a whole
// 305 mm slice (15.2-44.4 mm balls at 19.2 %) needs 145 balls where the lattice has 144 sites:
// the charge is then placed at random instead, its whole mass, none overlapping, inside the
// smooth shell. A slice that holds the lattice keeps it (the 100 mm Bond slice: its balls sit in
// the lattice's 2 planes, staggered, so at 4 heights z; at random they take 145).
TEST(MillModel, DrumChargeTooWideForItsLatticeIsPlacedAtRandom) {
  auto bond = [](double slice) {
    return config_of(fmt::format(R"([mill]
kind = "drum"
diameter = "305 mm"
slice_length = "{} mm"
speed = "70 rpm"
liner = "smooth"
filling_fraction = "19.2 %"
[balls]
diameter_min = "15.2 mm"
diameter_max = "44.4 mm"
)",
                                 slice));
  };
  auto heights = [](const MillModel& m) {
    std::vector<double> z;
    for (const auto& x : m.simulation->particles().position) z.push_back(std::round(x.z * 1e9));
    std::sort(z.begin(), z.end());
    return std::unique(z.begin(), z.end()) - z.begin();
  };
  const MillModel whole = build_mill(bond(305));
  EXPECT_EQ(whole.balls, 145);
  // The requested solid volume, to within the last ball drawn.
  const double solid = 0.6 * 0.192 * std::numbers::pi * 0.1525 * 0.1525 * 0.305 * 7850;
  EXPECT_GE(whole.ball_mass, solid);
  EXPECT_LT(whole.ball_mass, solid + 7850 * std::numbers::pi / 6 * std::pow(0.0444, 3));
  expect_apart_and_inside(whole, 0.305, 0.1525);
  EXPECT_EQ(heights(whole), 145);
  const MillModel slice = build_mill(bond(100));
  expect_apart_and_inside(slice, 0.100, 0.1525);
  EXPECT_EQ(heights(slice), 4);
}

// P6's balls on 1e7 N/m and 4-8 mm clinker on the soft 1e5 N/m default, a clinker pair at the
// same approach speed overlaps about 7x more of its radius than two balls (δ/r = v sqrt(m*/k)/r:
// 0.027 v against 0.004 v, v in m/s), so the clinker-clinker figure is well above ball-ball's;
// the overall figure is the largest of the kinds, and a kind with a collision has a figure
// (measured: clinker-clinker 9.5 %, ball-ball 1.6 %; < 1 s).
TEST(MillRun, LargestOverlapIsReportedPerPairKind) {
  MillConfig c = short_p6(R"([clinker]
enabled = true
mass = "20 g"
diameter_min = "4 mm"
diameter_max = "8 mm")");
  MillModel m = build_mill(c);
  const MillRunResult r = run_mill(m, c.run);
  double largest = 0;
  for (int k = 0; k < kPairKinds; ++k) {
    const double ratio = r.max_overlap_ratio_by_kind[k];
    largest = std::max(largest, ratio);
    const auto& h = r.spectrum.histograms[static_cast<int>(Mode::kTotal)][k];
    int64_t collisions = 0;
    for (auto n : h.count) collisions += n;
    if (collisions > 0) {
      EXPECT_GT(ratio, 0) << name(static_cast<PairKind>(k));
    }
  }
  EXPECT_EQ(largest, r.max_overlap_ratio);
  const auto& by_kind = r.max_overlap_ratio_by_kind;
  EXPECT_GT(by_kind[static_cast<int>(PairKind::kClinkerClinker)],
            2 * by_kind[static_cast<int>(PairKind::kBallBall)]);
  EXPECT_GT(by_kind[static_cast<int>(PairKind::kBallBall)], 0);

  // Balls only: the clinker kinds never touch, so their figures stay 0.
  MillConfig balls = short_p6("");
  MillModel mb = build_mill(balls);
  const MillRunResult rb = run_mill(mb, balls.run);
  EXPECT_GT(rb.max_overlap_ratio_by_kind[static_cast<int>(PairKind::kBallWall)], 0);
  for (auto k : {PairKind::kBallClinker, PairKind::kClinkerClinker, PairKind::kClinkerWall}) {
    EXPECT_EQ(rb.max_overlap_ratio_by_kind[static_cast<int>(k)], 0) << name(k);
  }
}

// A NaN never leaves a DEM state again, so a run whose state stops being finite must stop (a
// 1-2 mm P6 feed ran for two hours to NaN powers before this check). A ball is given a NaN
// velocity just after the first checkpoint: the run throws DivergedError within 1000 steps,
// names the ball and the last good checkpoint, and writes no checkpoint of the bad state.
// A restart from a checkpoint of a bad state stops at its first check.
TEST(MillRun, StopsWhenTheStateIsNoLongerFinite) {
  MillConfig c = short_p6("");
  MillModel m = build_mill(c);
  const auto path = std::filesystem::temp_directory_path() /
                    ("clinker_mill_diverged_" + std::to_string(::getpid()));
  const auto bad_path = std::filesystem::path(path.string() + "_bad");
  dem::CheckpointSchedule ck;
  ck.path = path;
  ck.every_steps = 1500;
  ck.identity = "diverging test";
  int written = 0;
  int64_t poisoned_id = -1;
  ck.written = [&](const std::filesystem::path&) {
    if (++written > 1) return;
    auto& p = m.simulation->particles();
    p.velocity[3].y = std::numeric_limits<double>::quiet_NaN();
    poisoned_id = p.id[3];
    m.simulation->write_checkpoint(bad_path);  // what a run without the check could have left
  };
  std::string message;
  try {
    run_mill(m, c.run, {}, ck);
  } catch (const DivergedError& e) {
    message = e.what();
    EXPECT_EQ(e.exit_code(), 4);
  }
  std::filesystem::remove(path);
  ASSERT_FALSE(message.empty()) << "the run did not stop";
  EXPECT_EQ(written, 1) << "a checkpoint of the bad state was written";
  EXPECT_LE(m.simulation->step_count(), 1500 + 1000);
  // By then the NaN has spread through the ball's contacts; the lowest ids are named.
  EXPECT_NE(message.find("particles are not finite, among them id"), std::string::npos) << message;
  EXPECT_NE(message.find(fmt::format("id {} (ball", poisoned_id)), std::string::npos) << message;
  EXPECT_NE(message.find("run.time_step_fraction"), std::string::npos) << message;
  EXPECT_NE(message.find(fmt::format("{} (step 1500)", path.string())), std::string::npos)
      << message;

  // Restarted from a checkpoint that holds the bad state: it stops at the first check, and until
  // the run writes a checkpoint of its own the one it started from is the last one named.
  dem::CheckpointSchedule restart;
  restart.restart = bad_path;
  restart.identity = ck.identity;
  MillModel again = build_mill(c);
  std::string restarted;
  try {
    run_mill(again, c.run, {}, restart);
  } catch (const DivergedError& e) {
    restarted = e.what();
  }
  std::filesystem::remove(bad_path);
  ASSERT_FALSE(restarted.empty()) << "the restarted run did not stop";
  EXPECT_LE(again.simulation->step_count(), 1500 + 1000);
  EXPECT_NE(restarted.find(fmt::format("{} (step 1500)", bad_path.string())), std::string::npos)
      << restarted;
}

TEST(MillConfig, PaperLiteralPresetReadsTheBowlSpeedAsAbsolute) {
  constexpr double rpm = 2 * std::numbers::pi / 60;
  MillConfig maker = config_of("[mill]\nkind = \"planetary\"\n");
  EXPECT_NEAR(maker.planetary.bowl_speed / rpm, 400 * (1 - 1.82), 1e-9);
  MillConfig literal = config_of("[mill]\nkind = \"planetary\"\npreset = \"paper_literal\"\n");
  EXPECT_NEAR(literal.planetary.bowl_speed / rpm, -220, 1e-9);
  EXPECT_THROW(config_of("[mill]\nkind = \"planetary\"\ndisk_speed = \"700 rpm\"\n"), ConfigError);
}

}  // namespace
}  // namespace clinker::mill
