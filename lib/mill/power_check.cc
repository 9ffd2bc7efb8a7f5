#include "mill/power_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace clinker::mill {

double drum_bed_density(double ball_mass, double filling_fraction, double diameter, double length) {
  const double r = 0.5 * diameter;
  return ball_mass / (filling_fraction * std::numbers::pi * r * r * length);
}

MorrellChargeShape morrell_static_bed_shape(const ChargeShape& m, double filling_fraction,
                                            double diameter) {
  const double rm = 0.5 * diameter;
  const double span = 2 * std::numbers::pi + m.morrell.shoulder_angle - m.morrell.toe_angle;
  const double area = m.charge_fraction * filling_fraction * std::numbers::pi * rm * rm;
  MorrellChargeShape s = m.morrell;
  s.inner_radius = std::sqrt(std::max(0.0, rm * rm - 2 * area / span));
  s.zero_speed_factor = m.morrell.zero_speed_factor * m.morrell.inner_radius / s.inner_radius;
  return s;
}

DrumPowerCheck drum_power_check(double diameter, double length, double speed, double filling,
                                double critical_fraction, double top_ball_diameter, double power,
                                double ball_mass, const std::optional<ChargeShape>& shape) {
  DrumPowerCheck check;
  check.dem_power = power;
  check.ball_mass = ball_mass;
  check.rowland = {diameter, filling, critical_fraction, top_ball_diameter, true};
  if (shape) {
    check.morrell = morrell_input(diameter, length, speed,
                                  drum_bed_density(ball_mass, filling, diameter, length),
                                  morrell_static_bed_shape(*shape, filling, diameter));
  }
  return check;
}

MorrellInput morrell_input(double diameter, double length, double speed, double bed_density,
                           const MorrellChargeShape& shape) {
  return {diameter, length, std::abs(speed), bed_density, shape};
}

std::string power_check_line(std::string_view label, const DrumPowerCheck& c) {
  const double dem = c.dem_power / c.ball_mass;              // W/kg = kW/t
  const double rowland = rowland_specific_power(c.rowland);  // kW/t
  std::string line = fmt::format(
      "{}power per tonne of balls: DEM {:.3g} kW/t, Rowland (1982, dry; pinion) {:.3g} kW/t", label,
      dem, rowland);
  // A charge Morrell's sector cannot describe (a slipping or centrifuging bed, whose zero-speed
  // line lies beyond the shell) leaves the DEM's figures standing: said, not thrown.
  const auto outside = c.morrell ? morrell_outside_model(*c.morrell) : std::nullopt;
  if (c.morrell && !outside) {
    const double morrell = morrell_net_power(*c.morrell).net() / c.ball_mass;
    line += fmt::format(
        ", Morrell net (1996, measured shape) {:.3g} kW/t; DEM/Rowland = {:.2f}, DEM/Morrell = "
        "{:.2f}",
        morrell, dem / rowland, dem / morrell);
    // z > 1: the measured zero-speed line lies above the bed's inner surface, so the bed's inner
    // layer flows back. Morrell's profile then books that layer as returning lift, which a
    // dissipating charge does not do, and his figure falls steeply with z. His sector turning as a
    // rigid body (z = 0) is the bound the reader can use.
    const MorrellChargeShape& shape = c.morrell->shape;
    if (shape.zero_speed_factor > 1) {
      MorrellInput rigid = *c.morrell;
      rigid.shape.zero_speed_factor = 0;
      const double rigid_power = morrell_net_power(rigid).net() / c.ball_mass;
      line += fmt::format(
          " (Morrell's z = {:.3g} > 1: the bed's inner {:.2g} m flows back, which Morrell's rising "
          "bed does not have; his sector as a rigid body, z = 0, {:.3g} kW/t, DEM/rigid = {:.2f})",
          shape.zero_speed_factor, (shape.zero_speed_factor - 1) * shape.inner_radius, rigid_power,
          dem / rigid_power);
    }
  } else if (outside) {
    line +=
        fmt::format("; DEM/Rowland = {:.2f} (Morrell: the measured shape is outside the model: {})",
                    dem / rowland, *outside);
  } else {
    line +=
        fmt::format("; DEM/Rowland = {:.2f} (Morrell: no measured charge shape)", dem / rowland);
  }
  return line + "\n";
}

MorrellFrameSpread morrell_frame_spread(const DrumPowerCheck& check,
                                        std::span<const ChargeShape> frames) {
  MorrellFrameSpread out;
  if (!check.morrell) return out;
  std::vector<double> power;
  for (const ChargeShape& f : frames) {
    ++out.frames;
    MorrellInput in = *check.morrell;
    in.shape =
        morrell_static_bed_shape(f, check.rowland.filling_fraction, check.rowland.mill_diameter);
    if (morrell_outside_model(in)) {
      ++out.outside;
      continue;
    }
    power.push_back(morrell_net_power(in).net() / check.ball_mass);
  }
  if (power.empty()) return out;
  const FrameMean m = frame_mean(power, false);
  out.mean = m.mean;
  out.sd = m.sd;
  out.min = *std::min_element(power.begin(), power.end());
  out.max = *std::max_element(power.begin(), power.end());
  return out;
}

std::string morrell_spread_line(std::string_view label, const DrumPowerCheck& check,
                                const MorrellFrameSpread& s) {
  if (s.frames == s.outside) return "";
  const double dem = check.dem_power / check.ball_mass;
  std::string line = fmt::format(
      "{}Morrell net over the {} frames' shapes: {:.3g} ± {:.2g} kW/t (sd frame to frame; "
      "{:.3g}–{:.3g}), DEM/Morrell {:.2f}–{:.2f}",
      label, s.frames - s.outside, s.mean, s.sd, s.min, s.max, dem / s.max, dem / s.min);
  if (s.outside > 0) line += fmt::format("; {} frames outside Morrell's model", s.outside);
  return line + "\n";
}

std::string charge_shape_line(std::string_view label, const ChargeShape& s, double speed) {
  constexpr double kDeg = 180 / std::numbers::pi;
  return fmt::format(
      "{}charge shape: toe {:.0f}°, shoulder {:.0f}° (±{:.1f}°), inner surface r_i {:.3g} m, "
      "zero speed at z r_i (z = {:.3g}, the speed line's R² {:.3f}), shell slip {:.3g}, in the "
      "charge {:.3g} of the balls, bed {:.4g} kg/m³; centre of mass x_c {:.3g} m, torque sum "
      "g Ω x_c {:.3g} kW/t\n",
      label, s.morrell.toe_angle * kDeg, s.morrell.shoulder_angle * kDeg,
      0.5 * s.angle_resolution * kDeg, s.morrell.inner_radius, s.morrell.zero_speed_factor,
      s.speed_profile_r2, s.shell_slip, s.charge_fraction, s.bed_density, s.centre_of_mass_offset,
      kStandardGravity * std::abs(speed) * s.centre_of_mass_offset);
}

}  // namespace clinker::mill
