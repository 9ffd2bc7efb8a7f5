// A drum's DEM power against the empirical and analytic relations of power_correlation.h, as the
// `clinker mill` commands print it: per tonne of balls, the DEM (net power of the walls on the
// charge), Rowland (pinion power, drive and no-load losses included) and Morrell's net power of
// the measured charge shape, with both ratios. A periodic slice stands for the mill per unit
// length, so per tonne of balls the slice and the whole mill are the same figure (end walls and
// axial grading ignored).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mill/charge_shape.h"
#include "mill/power_correlation.h"

namespace clinker::mill {

struct DrumPowerCheck {
  double dem_power = 0;  // W, the walls on the simulated charge
  double ball_mass = 0;  // kg, the simulated charge
  RowlandInput rowland;
  // Morrell's reading of the measured shape (morrell_static_bed_shape); absent when the shape
  // was not measured.
  std::optional<MorrellInput> morrell;
};

// The bed density of the DEM's charge for Morrell's ρ_c: its ball mass over the bed volume of
// its filling, J π r_m² L (steel × (1 − bed porosity), the DEM's own bed).
double drum_bed_density(double ball_mass, double filling_fraction, double diameter, double length);

// Morrell's reading of a measured shape: the charge in the sector as a bed at the density of
// the filling (ρ_c = drum_bed_density), so that its inner surface follows from the area
// balance of the filling, β J π r_m² = (2π + θ_S − θ_T)(r_m² − r_i²)/2, with β the measured
// fraction of the balls in the charge (Morrell's r_i has this form; we re-derived it, the
// excerpt of the source we could read does not give it). Toe, shoulder and the radius of zero
// speed (z r_i, in metres) stay as measured.
MorrellChargeShape morrell_static_bed_shape(const ChargeShape& measured, double filling_fraction,
                                            double diameter);

// Morrell's input for a drum of the given size and speed with a measured shape.
MorrellInput morrell_input(double diameter, double length, double speed, double bed_density,
                           const MorrellChargeShape& shape);

// One line: "<label>power per tonne of balls: DEM .. kW/t, Rowland .. (pinion), Morrell net ..;
// DEM/Rowland = .., DEM/Morrell = ..".
std::string power_check_line(std::string_view label, const DrumPowerCheck& check);

// The power check of a drum with its measured charge shape (absent: Rowland only).
DrumPowerCheck drum_power_check(double diameter, double length, double speed, double filling,
                                double critical_fraction, double top_ball_diameter, double power,
                                double ball_mass, const std::optional<ChargeShape>& shape);

// Morrell's net power of each frame's shape, per tonne of balls (kW/t), in the check's drum:
// how far one frame's figure strays from the mean shape's. Frames outside Morrell's model are
// counted and left out.
struct MorrellFrameSpread {
  int frames = 0, outside = 0;
  double mean = 0, sd = 0, min = 0, max = 0;  // kW/t over the frames inside the model
};
MorrellFrameSpread morrell_frame_spread(const DrumPowerCheck& check,
                                        std::span<const ChargeShape> frames);
// "<label>Morrell net over the N frames' shapes: mean ± sd kW/t (min–max), DEM/Morrell a–b";
// empty when no frame is inside the model.
std::string morrell_spread_line(std::string_view label, const DrumPowerCheck& check,
                                const MorrellFrameSpread& spread);

// One line describing a measured shape: angles in degrees, r_i, z, slip, β, and the torque
// sum g |Ω| x_c per tonne of balls (kW/t) for a shell turning at `speed` (rad/s).
std::string charge_shape_line(std::string_view label, const ChargeShape& shape, double speed);

}  // namespace clinker::mill
