// The shape of a drum's charge in Morrell's terms (lib/mill/power_correlation.h), measured from
// one frame of the DEM: toe and shoulder angles, inner surface radius and the radius of zero
// tangential speed.
//
// Frame: the drum's axis is z through the origin, gravity −y, the shell turning at Ω about +z.
// Angles are anticlockwise from +x (Morrell's convention when Ω > 0: the charge rises at +x);
// for Ω < 0 the frame is mirrored in x first, so the same angles hold.
//
// Method (our choices, stated so that a reader can redo it):
//  - a polar grid of angle bins (`angle_bins`, 72 = 5°) by radial bins of `radial_bin` width
//    down from the shell radius r_m; each particle's volume goes to the cell of its centre; a
//    cell's packing fraction is that volume over the cell's volume (area × slice length);
//  - toe and shoulder: in the band of the outermost `band_bins` radial bins, the packing per
//    angle bin; the threshold is half the mean band packing over the bottom quarter of the shell
//    (5π/4 .. 7π/4); from the bottom (3π/2) the occupied arc runs back to the toe and forward to
//    the shoulder, each ending at the edge of the first of `gap_bins` consecutive bins under the
//    threshold (so that one sparse bin inside the charge, a fluctuation, does not end it);
//  - the charge in each angle bin of the sector (θ_T round to θ_S): from the shell inwards
//    until `gap_bins` radial cells in a row are sparse (packing under half `bed_packing`,
//    1 − bed porosity). Its area A is the volume of its particles (the sparse edge cells
//    included: they hold the surface) over the mean packing of its inner cells and the slice
//    length; Morrell's area balance A = (2π + θ_S − θ_T)(r_m² − r_i²)/2 gives r_i;
//  - z: a least-squares line v_θ = a (r − r_0) through the tangential speed of the particles in
//    the charge's cells (mass-weighted); z = r_0 / r_i. `shell_slip` is the line's speed
//    at r_m over Ω r_m (Morrell's model has 1: no slip at the shell); the binned profile and
//    its R² about the line say how well a line describes the speeds.
#pragma once

#include <span>
#include <vector>

#include "dem/vec3.h"
#include "mill/power_correlation.h"

namespace clinker::mill {

struct ChargeFrame {
  std::vector<dem::Vec3> position, velocity;  // m, m/s
  std::vector<double> radius;                 // m
  std::vector<double> mass;                   // kg
  std::vector<int> group;                     // per particle (balls, clinker); empty if unknown
};

struct ChargeShapeOptions {
  double shell_radius = 0;  // r_m, m
  double slice_length = 0;  // L, m
  double shell_speed = 0;   // Ω, rad/s (the sign gives the sense)
  double bed_packing = 0;   // solid fraction of the bed at rest, 1 − porosity
  double radial_bin = 0;    // m; 0: 1.5 × the mean particle diameter
  int angle_bins = 72;
  int band_bins = 1;
  int gap_bins = 2;
};

// One radial bin of the charge's speed profile: the mass-weighted mean radius and tangential
// speed of the particles of the charge's cells in that bin (all angles of the sector).
struct RadialSpeed {
  int bin = 0;        // counted inwards from the shell: the same grid in every frame
  double radius = 0;  // m
  double mass = 0;    // kg
  double speed = 0;   // m/s, positive in the shell's sense
};

struct ChargeShape {
  MorrellChargeShape morrell;  // θ_T, θ_S (rad), r_i (m), z
  double charge_fraction = 0;  // of the particles' volume, in the sector's charge (Morrell's β)
  double bed_density = 0;      // kg/m³: the inner cells' packing × the particles' density
  double shell_slip = 0;       // fitted v_θ(r_m) / (Ω r_m)
  // How straight the speed profile is: the binned profile, from the shell inwards (bins without
  // charge left out), and its mass-weighted R² about the line that gives z. Morrell's model has
  // a straight profile; a rigid bed under a thin fast return layer has not, and its line puts
  // r_0 too high.
  double speed_profile_r2 = 0;
  std::vector<RadialSpeed> speed_profile;
  double angle_resolution = 0;  // rad: the bin width, the toe and shoulder's resolution
  // m: the horizontal offset x_c of the whole charge's centre of mass from the axis, towards the
  // rising side. At steady state the shell's torque balances the weight's, so the power per
  // mass is g |Ω| x_c: the torque sum, a check of the wall power free of contact accounting.
  double centre_of_mass_offset = 0;
};

// Throws ConfigError if the options are out of range or the frame has no charge on the shell.
ChargeShape measure_charge_shape(const ChargeFrame& frame, const ChargeShapeOptions& options);

// One column of a shape measured over frames (`clinker mill shape`): the mean and the
// frame-to-frame standard deviation (n − 1) over the finite values (a frame outside Morrell's
// model has no Morrell power). For an angle each value is first taken within half a turn of
// the first finite one, so a shoulder moving across 0° (355°, 5°) averages to 0°, not 180°.
struct FrameMean {
  double mean = 0, sd = 0;  // NaN mean when no value is finite; sd 0 below two values
  int count = 0;            // finite values
};
FrameMean frame_mean(std::span<const double> values, bool angle);

}  // namespace clinker::mill
