// Morrell's net power against its defining integrals, and the charge-shape measurement on
// synthetic charges whose shape is known.
#include "mill/charge_shape.h"
#include "mill/charge_shape_series.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "core/error.h"
#include "mill/power_check.h"
#include "mill/power_correlation.h"

namespace clinker::mill {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.80665;

// A chamber-1-like case: 4.4 m at 15.2 rpm, a 0.3 m slice, the bed of steel at 0.6.
MorrellInput chamber_like() {
  return {4.4, 0.3, 15.2 * 2 * kPi / 60, 7850 * 0.6, {4.0, 0.8, 1.45, 0.85}};
}

// Simpson's rule, n even.
template <class F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * f(a + i * h);
  return s * h / 3;
}

// The closed form against the integrals it comes from: lifting each layer of the sector at its
// speed v(r) from the toe to the shoulder, and giving it v²/2. A missing factor (the wiki's r_i
// in the first bracket, the cube of the second term) fails this by far more than 1e-9.
TEST(MorrellNetPower, EqualsTheLiftAndKineticEnergyIntegralsOfTheCharge) {
  for (const double z : {0.0, 0.5, 0.85, 1.2}) {
    MorrellInput in = chamber_like();
    in.shape.zero_speed_factor = z;
    const double rm = in.mill_diameter / 2, ri = in.shape.inner_radius;
    const double vm = in.speed * rm;
    auto v = [&](double r) { return vm * (r - z * ri) / (rm - z * ri); };
    const double lift = std::sin(in.shape.shoulder_angle) - std::sin(in.shape.toe_angle);
    const double rho_l = in.charge_density * in.length;
    const double potential =
        simpson([&](double r) { return rho_l * v(r) * kG * r * lift; }, ri, rm, 2000);
    const double kinetic =
        simpson([&](double r) { return rho_l * std::pow(v(r), 3) / 2; }, ri, rm, 2000);
    const MorrellPower p = morrell_net_power(in);
    EXPECT_NEAR(p.potential / potential, 1.0, 1e-9) << "z = " << z;
    EXPECT_NEAR(p.kinetic / kinetic, 1.0, 1e-9) << "z = " << z;
  }
}

// A rigid charge (z = 0: v = Ω r) draws Ω times the torque of its weight about the axis, the
// annular sector's area moment ρ g L (r_m³ − r_i³)(sin θ_S − sin θ_T) / 3.
TEST(MorrellNetPower, RigidChargeDrawsItsWeightsTorqueTimesTheSpeed) {
  MorrellInput in = chamber_like();
  in.shape.zero_speed_factor = 0;
  const double rm = in.mill_diameter / 2, ri = in.shape.inner_radius;
  const double torque = in.charge_density * kG * in.length * (rm * rm * rm - ri * ri * ri) / 3 *
                        (std::sin(in.shape.shoulder_angle) - std::sin(in.shape.toe_angle));
  EXPECT_NEAR(morrell_net_power(in).potential, torque * in.speed, 1e-9 * torque * in.speed);
}

// frame_mean: the mean and sample deviation of the finite values; angles within half a turn of
// the first, so shoulders of 355°, 5°, 10° and 350° average to 0° (an arithmetic mean says
// 180°), with the deviation of -5, 5, 10, -10 degrees; a NaN (a frame without a Morrell power)
// is left out; none finite gives a NaN mean.
TEST(FrameMean, AveragesFiniteValuesAndAnglesAcrossZero) {
  const double deg = kPi / 180;
  const std::vector<double> shoulders = {355 * deg, 5 * deg, 10 * deg, 350 * deg};
  const FrameMean a = frame_mean(shoulders, true);
  EXPECT_NEAR(std::remainder(a.mean, 2 * kPi), 0.0, 1e-12);
  EXPECT_NEAR(a.sd, std::sqrt((25 + 25 + 100 + 100) / 3.0) * deg, 1e-12);
  EXPECT_EQ(a.count, 4);
  EXPECT_NEAR(frame_mean(shoulders, false).mean, 180 * deg, 1e-12);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const FrameMean m = frame_mean(std::vector<double>{1.0, nan, 3.0}, false);
  EXPECT_DOUBLE_EQ(m.mean, 2.0);
  EXPECT_DOUBLE_EQ(m.sd, std::sqrt(2.0));
  EXPECT_EQ(m.count, 2);
  EXPECT_TRUE(std::isnan(frame_mean(std::vector<double>{nan}, false).mean));
  EXPECT_EQ(frame_mean(std::vector<double>{4.0}, false).sd, 0.0);
}

// A measured shape outside Morrell's model (a slipping bed whose zero-speed line lies beyond the
// shell, as Bond's smooth mill gave) is said in the run's power line, not thrown: the DEM's
// figures stand, and the line still gives DEM/Rowland. Inside the model the line gives Morrell.
TEST(MorrellNetPower, AShapeOutsideTheModelIsSaidNotThrown) {
  DrumPowerCheck check;
  check.dem_power = 1.0e5;
  check.ball_mass = 1.0e4;
  check.rowland = {4.4, 0.3, 0.75, 0.09, true};
  check.morrell = chamber_like();
  EXPECT_NE(power_check_line("", check).find("Morrell net"), std::string::npos);
  check.morrell->shape.zero_speed_factor = 2.0;  // z r_i beyond r_m
  std::string line;
  EXPECT_NO_THROW(line = power_check_line("", check));
  EXPECT_NE(line.find("DEM/Rowland"), std::string::npos) << line;
  EXPECT_NE(line.find("outside the model"), std::string::npos) << line;
  EXPECT_NE(line.find("zero-speed radius"), std::string::npos) << line;
}

// The frames' spread of Morrell's power: frames equal to the mean shape give its figure with no
// spread; a toe 11° nearer the bottom (a greater lift, and the filling in a shorter sector, a
// thicker bed) gives more power; a frame outside the model is counted and left out; the line
// gives DEM/Morrell over the range.
TEST(MorrellNetPower, TheFramesSpreadIsTheirOwnMorrellPowerAboutTheMeanShapes) {
  ChargeShape shape;
  shape.morrell = {4.0, 0.8, 1.45, 0.85};
  shape.charge_fraction = 0.95;
  const double speed = 15.2 * 2 * kPi / 60;
  const DrumPowerCheck check =
      drum_power_check(4.4, 0.3, speed, 0.3, 0.75, 0.09, 1.2e5, 1.0e4, shape);
  const double mean_shape = morrell_net_power(*check.morrell).net() / check.ball_mass;
  const std::vector<ChargeShape> same(3, shape);
  MorrellFrameSpread s = morrell_frame_spread(check, same);
  EXPECT_EQ(s.frames, 3);
  EXPECT_EQ(s.outside, 0);
  EXPECT_NEAR(s.mean / mean_shape, 1.0, 1e-12);
  EXPECT_NEAR(s.sd, 0.0, 1e-9);
  ChargeShape lower_toe = shape, outside = shape;
  lower_toe.morrell.toe_angle = 4.2;
  outside.morrell.zero_speed_factor = 2.0;  // z r_i beyond r_m
  const std::vector<ChargeShape> mixed = {shape, lower_toe, outside};
  s = morrell_frame_spread(check, mixed);
  EXPECT_EQ(s.frames, 3);
  EXPECT_EQ(s.outside, 1);
  EXPECT_NEAR(s.min / mean_shape, 1.0, 1e-12);
  EXPECT_GT(s.max, 1.05 * s.min);
  EXPECT_NEAR(s.mean, 0.5 * (s.min + s.max), 1e-9);
  EXPECT_NEAR(s.sd, (s.max - s.min) / std::sqrt(2.0), 1e-9);
  const std::string line = morrell_spread_line("", check, s);
  EXPECT_NE(line.find("over the 2 frames' shapes"), std::string::npos) << line;
  EXPECT_NE(line.find("1 frames outside Morrell's model"), std::string::npos) << line;
  EXPECT_NE(line.find(fmt::format("DEM/Morrell {:.2f}–{:.2f}", 12.0 / s.max, 12.0 / s.min)),
            std::string::npos)
      << line;
  EXPECT_EQ(morrell_spread_line("", check, morrell_frame_spread(check, {})), "");
}

// A measured z > 1 (the bed's inner layer flows back, as in both cement chambers' 3-D charges)
// is said in the power line with the rigid-sector bound, Morrell's sector at z = 0; a rising
// bed (z < 1) gets no such note.
TEST(MorrellNetPower, ABedFlowingBackIsSaidWithTheRigidSectorBound) {
  DrumPowerCheck check;
  check.dem_power = 1.0e5;
  check.ball_mass = 1.0e4;
  check.rowland = {4.4, 0.3, 0.75, 0.09, true};
  check.morrell = chamber_like();  // z = 0.85
  EXPECT_EQ(power_check_line("", check).find("flows back"), std::string::npos);
  check.morrell->shape.zero_speed_factor = 1.2;
  const std::string line = power_check_line("", check);
  EXPECT_NE(line.find("Morrell's z = 1.2 > 1: the bed's inner 0.29 m flows back"),
            std::string::npos)
      << line;
  MorrellInput rigid = *check.morrell;
  rigid.shape.zero_speed_factor = 0;
  const double rigid_power = morrell_net_power(rigid).net() / check.ball_mass;
  EXPECT_NE(line.find(fmt::format("z = 0, {:.3g} kW/t, DEM/rigid = {:.2f})", rigid_power,
                                  10.0 / rigid_power)),
            std::string::npos)
      << line;
  EXPECT_GT(rigid_power, morrell_net_power(*check.morrell).net() / check.ball_mass);
}

TEST(MorrellNetPower, ScalesWithLengthAndDensityAndGrowsWithTheLift) {
  const MorrellInput in = chamber_like();
  const double p = morrell_net_power(in).net();
  EXPECT_GT(p, 0);
  MorrellInput longer = in;
  longer.length *= 3;
  EXPECT_NEAR(morrell_net_power(longer).net(), 3 * p, 1e-9 * p);
  MorrellInput denser = in;
  denser.charge_density *= 2;
  EXPECT_NEAR(morrell_net_power(denser).net(), 2 * p, 1e-9 * p);
  MorrellInput higher = in;
  higher.shape.shoulder_angle += 0.1;  // a higher shoulder: more lift
  EXPECT_GT(morrell_net_power(higher).potential, morrell_net_power(in).potential);
  // Doubling the speed doubles the lift term and multiplies the kinetic term by 8.
  MorrellInput faster = in;
  faster.speed *= 2;
  const MorrellPower base = morrell_net_power(in), fast = morrell_net_power(faster);
  EXPECT_NEAR(fast.potential / base.potential, 2.0, 1e-12);
  EXPECT_NEAR(fast.kinetic / base.kinetic, 8.0, 1e-12);
}

TEST(MorrellNetPower, RefusesAShapeOutsideTheModel) {
  MorrellInput in = chamber_like();
  in.shape.inner_radius = 2.3;  // beyond the shell
  EXPECT_THROW(morrell_net_power(in), ConfigError);
  in = chamber_like();
  in.shape.zero_speed_factor = 2.0;  // z r_i = 2.9 m > r_m
  EXPECT_THROW(morrell_net_power(in), ConfigError);
}

// A synthetic charge: centres uniform in the annular sector from θ_T round to θ_S between r_i
// and r_m at the bed's packing, moving with Morrell's linear speed profile.
ChargeFrame sector_charge(const MorrellChargeShape& shape, double rm, double length, double packing,
                          double ball_radius, double shell_speed, uint64_t seed) {
  const double span = 2 * kPi + shape.shoulder_angle - shape.toe_angle;
  const double ri = shape.inner_radius;
  const double area = span / 2 * (rm * rm - ri * ri);
  const double ball_volume = 4.0 / 3.0 * kPi * std::pow(ball_radius, 3);
  const auto n = static_cast<std::size_t>(packing * area * length / ball_volume);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  ChargeFrame f;
  const double omega = std::abs(shell_speed);
  const double r0 = shape.zero_speed_factor * ri;
  const double sense = shell_speed > 0 ? 1 : -1;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::sqrt(ri * ri + u(rng) * (rm * rm - ri * ri));  // uniform in area
    const double a = shape.toe_angle + u(rng) * span;
    const double v = omega * rm * (r - r0) / (rm - r0);
    // Anticlockwise for Ω > 0; for Ω < 0 the mirror image in x.
    f.position.push_back({sense * r * std::cos(a), r * std::sin(a), u(rng) * length});
    f.velocity.push_back({sense * -v * std::sin(a), v * std::cos(a), 0});
    f.radius.push_back(ball_radius);
    f.mass.push_back(7850 * ball_volume);
  }
  return f;
}

uint64_t test_seed() {
  const char* env = std::getenv("CLINKER_TEST_SEED");
  return env ? std::strtoull(env, nullptr, 10) : 1;
}

TEST(ChargeShape, RecoversTheToeShoulderInnerRadiusAndZeroSpeedOfAKnownCharge) {
  const uint64_t seed = test_seed();
  SCOPED_TRACE(testing::Message() << "seed " << seed << " (CLINKER_TEST_SEED)");
  // Toe and shoulder on bin edges (5° bins): 230° and 45°.
  const MorrellChargeShape truth{230 * kPi / 180, 45 * kPi / 180, 1.45, 0.85};
  const double rm = 2.2, length = 0.3, speed = 1.59;
  for (const double sense : {1.0, -1.0}) {
    const ChargeFrame f = sector_charge(truth, rm, length, 0.6, 0.0375, sense * speed, seed);
    ChargeShapeOptions o{rm, length, sense * speed, 0.6};
    const ChargeShape s = measure_charge_shape(f, o);
    EXPECT_NEAR(s.morrell.toe_angle, truth.toe_angle, 0.5 * s.angle_resolution) << sense;
    EXPECT_NEAR(s.morrell.shoulder_angle, truth.shoulder_angle, 0.5 * s.angle_resolution) << sense;
    // The area balance of the particles' volume does not see the radial bins (0.1125 m);
    // what is left is the sampling noise of the packing (~3000 balls).
    EXPECT_NEAR(s.morrell.inner_radius, truth.inner_radius, 0.02) << sense;
    // The speeds are exactly linear in r: the fit's zero is r_0 = z r_i to rounding.
    EXPECT_NEAR(s.morrell.zero_speed_factor * s.morrell.inner_radius,
                truth.zero_speed_factor * truth.inner_radius, 1e-9)
        << sense;
    EXPECT_NEAR(s.shell_slip, 1.0, 1e-9) << sense;
    // A straight profile: R² = 1 and every bin on the line at its mean radius.
    EXPECT_NEAR(s.speed_profile_r2, 1.0, 1e-9) << sense;
    ASSERT_GE(s.speed_profile.size(), 6u) << sense;  // (2.2 − 1.45) m in 0.1125 m bins
    const double r0 = truth.zero_speed_factor * truth.inner_radius;
    double profile_mass = 0;
    for (const RadialSpeed& bin : s.speed_profile) {
      EXPECT_NEAR(bin.speed, speed * rm * (bin.radius - r0) / (rm - r0), 1e-9) << bin.radius;
      profile_mass += bin.mass;
    }
    EXPECT_GT(s.speed_profile.front().radius, s.speed_profile.back().radius);  // shell first
    // The fit's cells: the charge less its sparse edge cells, which β counts (the surface).
    const double total =
        7850 * 4.0 / 3.0 * kPi * std::pow(0.0375, 3) * static_cast<double>(f.mass.size());
    EXPECT_LE(profile_mass, s.charge_fraction * total * (1 + 1e-12)) << sense;
    EXPECT_GT(profile_mass, 0.9 * total) << sense;
    // Every particle is in the charge; a column that ends early at two sparse cells near the
    // surface leaves its last few out (up to 2 % over 60 seeds).
    EXPECT_NEAR(s.charge_fraction, 1.0, 0.05) << sense;
    EXPECT_NEAR(s.bed_density, 7850 * 0.6, 0.05 * 7850 * 0.6) << sense;
    // The mass-weighted mean of x on the rising side (x mirrored for Ω < 0), to rounding; it
    // scatters about the sector's centroid (2/3)(r_m³ − r_i³)/(r_m² − r_i²)
    // × (sin θ_S − sin θ_T)/span = 0.893 m by ~2.6 % for ~3000 balls.
    double moment = 0, mass = 0;
    for (std::size_t i = 0; i < f.mass.size(); ++i) {
      moment += f.mass[i] * sense * f.position[i].x;
      mass += f.mass[i];
    }
    EXPECT_NEAR(s.centre_of_mass_offset, moment / mass, 1e-12) << sense;
    EXPECT_NEAR(s.centre_of_mass_offset, 0.893, 0.1) << sense;
  }
}

// A bent profile: the bed turns with the shell as a rigid body (v = Ω r) and its top 0.15 m
// returns at the shell's speed. The line through it then has R² well under 1 and its zero
// above the return layer's foot, while the binned profile shows the rigid bed bin by bin.
TEST(ChargeShape, ABentSpeedProfileIsSeenInItsR2AndBins) {
  const MorrellChargeShape truth{230 * kPi / 180, 45 * kPi / 180, 1.45, 0.85};
  const double rm = 2.2, length = 0.3, speed = 1.59, foot = 1.60;
  ChargeFrame f = sector_charge(truth, rm, length, 0.6, 0.0375, speed, test_seed());
  for (std::size_t i = 0; i < f.mass.size(); ++i) {
    const double x = f.position[i].x, y = f.position[i].y, r = std::hypot(x, y);
    const double v = r > foot ? speed * r : -speed * rm;
    f.velocity[i] = {-v * y / r, v * x / r, 0};
  }
  const ChargeShape s = measure_charge_shape(f, {rm, length, speed, 0.6});
  EXPECT_LT(s.speed_profile_r2, 0.9);  // 0.62 at seed 1; the cement chambers read 0.996-0.998
  EXPECT_GT(s.morrell.zero_speed_factor * s.morrell.inner_radius, truth.inner_radius);
  int rigid_bins = 0;
  for (const RadialSpeed& bin : s.speed_profile) {
    // Bins wholly in the rigid bed (0.1125 m wide, by their mean radius) turn at Ω r.
    if (bin.radius > foot + 0.12) {
      EXPECT_NEAR(bin.speed, speed * bin.radius, 1e-9) << bin.radius;
      ++rigid_bins;
    }
  }
  EXPECT_GE(rigid_bins, 4);
}

// A straight profile with the balls' own scatter about it (0.3 Ω r_m per ball, as a granular
// temperature): the binned profile stays on the line, R² > 0.99, where the balls' own R² would be
// about 0.7 (the scatter's variance against the profile's ~0.2 (Ω r_m)²).
TEST(ChargeShape, TheBinnedR2IgnoresTheBallsScatterAboutAStraightProfile) {
  const uint64_t seed = test_seed();
  SCOPED_TRACE(testing::Message() << "seed " << seed << " (CLINKER_TEST_SEED)");
  const MorrellChargeShape truth{230 * kPi / 180, 45 * kPi / 180, 1.45, 0.85};
  const double rm = 2.2, length = 0.3, speed = 1.59;
  ChargeFrame f = sector_charge(truth, rm, length, 0.6, 0.0375, speed, seed);
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> scatter(0, 0.3 * speed * rm);
  for (std::size_t i = 0; i < f.mass.size(); ++i) {
    const double x = f.position[i].x, y = f.position[i].y, r = std::hypot(x, y);
    const double dv = scatter(rng);  // along the tangent
    f.velocity[i].x += -dv * y / r;
    f.velocity[i].y += dv * x / r;
  }
  const ChargeShape s = measure_charge_shape(f, {rm, length, speed, 0.6});
  EXPECT_GT(s.speed_profile_r2, 0.99);
  // The scatter moves the fitted r_0 by 0.017 m rms (100 seeds, largest 0.054 m): 0.08 m is 4.7σ.
  EXPECT_NEAR(s.morrell.zero_speed_factor * s.morrell.inner_radius,
              truth.zero_speed_factor * truth.inner_radius, 0.08);
}

TEST(ChargeShape, RefusesBadOptionsByName) {
  const ChargeFrame f =
      sector_charge({230 * kPi / 180, 45 * kPi / 180, 1.45, 0.85}, 2.2, 0.3, 0.6, 0.0375, 1.59, 1);
  ChargeShapeOptions o{2.2, 0.3, 1.59, 0.6};
  o.angle_bins = 70;
  try {
    measure_charge_shape(f, o);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("angle_bins = 70"), std::string::npos) << e.what();
  }
  o = {2.2, 0.3, 0.0, 0.6};
  EXPECT_THROW(measure_charge_shape(f, o), ConfigError);
  EXPECT_THROW(measure_charge_shape(ChargeFrame{}, {2.2, 0.3, 1.59, 0.6}), ConfigError);
}

// Morrell's reading of a measured shape: the balls of the charge as a bed of the filling's
// density fill the sector down to r_i; the radius of zero speed stays where it was measured.
TEST(ChargeShape, StaticBedReadingConservesTheFillingsAreaAndTheZeroSpeedRadius) {
  ChargeShape measured;
  measured.morrell = {3.80, 0.95, 1.08, 1.24};
  measured.charge_fraction = 0.886;
  const double filling = 0.3, diameter = 4.4, rm = 2.2;
  const MorrellChargeShape s = morrell_static_bed_shape(measured, filling, diameter);
  const double span = 2 * kPi + s.shoulder_angle - s.toe_angle;
  EXPECT_NEAR(span / 2 * (rm * rm - s.inner_radius * s.inner_radius),
              measured.charge_fraction * filling * kPi * rm * rm, 1e-12);
  EXPECT_NEAR(s.zero_speed_factor * s.inner_radius,
              measured.morrell.zero_speed_factor * measured.morrell.inner_radius, 1e-12);
  EXPECT_EQ(s.toe_angle, measured.morrell.toe_angle);
  EXPECT_EQ(s.shoulder_angle, measured.morrell.shoulder_angle);
  // The bed of a drum: its ball mass over J π r_m² L.
  EXPECT_NEAR(drum_bed_density(0.6 * 7850 * 0.3 * kPi * rm * rm * 0.3, 0.3, diameter, 0.3),
              0.6 * 7850, 1e-9);
}

// Two frames whose means are known: the toe on both sides of 0° averages to 0°, not 180°; z is
// the mean r_0 over the mean r_i (0.9 here, where the mean of the frames' z is 0.9025); the
// pooled profile is mass-weighted per bin, with the mean mass per frame.
TEST(ChargeShapeSeries, AveragesAnglesAcrossZeroZAsARatioOfMeansAndPoolsTheProfile) {
  auto frame = [](double toe_deg, double ri, double r0, double v_outer, double m_outer) {
    ChargeShape s;
    s.morrell = {toe_deg * kPi / 180, 0.5, ri, r0 / ri};
    s.shell_slip = 0.9;
    s.speed_profile = {{0, 2.1, m_outer, v_outer}, {2, 1.9, 1.0, 0.5}};
    return s;
  };
  ChargeShapeSeries series;
  series.add(frame(355, 1.2, 1.0, 3.0, 1.0));
  series.add(frame(5, 1.0, 0.98, 1.0, 3.0));
  series.skip("charge shape: too few particles in the charge");
  EXPECT_EQ(series.frames(), 2);
  EXPECT_EQ(series.skipped(), 1);
  const ChargeShape m = series.mean();
  EXPECT_NEAR(std::remainder(m.morrell.toe_angle, 2 * kPi), 0.0, 1e-12);
  EXPECT_GE(m.morrell.toe_angle, 0.0);  // back in [0, 2π)
  EXPECT_NEAR(m.morrell.inner_radius, 1.1, 1e-12);
  EXPECT_NEAR(m.morrell.zero_speed_factor, 0.99 / 1.1, 1e-12);
  EXPECT_NEAR(m.shell_slip, 0.9, 1e-12);
  ASSERT_EQ(m.speed_profile.size(), 2u);
  EXPECT_EQ(m.speed_profile[0].bin, 0);
  EXPECT_NEAR(m.speed_profile[0].speed, (3.0 * 1 + 1.0 * 3) / 4, 1e-12);
  EXPECT_NEAR(m.speed_profile[0].mass, 2.0, 1e-12);  // (1 + 3) / 2 frames
  EXPECT_EQ(m.speed_profile[1].bin, 2);
  EXPECT_NEAR(m.speed_profile[1].speed, 0.5, 1e-12);
}

}  // namespace
}  // namespace clinker::mill
