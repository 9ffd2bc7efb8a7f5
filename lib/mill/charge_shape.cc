#include "mill/charge_shape.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"

namespace clinker::mill {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

void check_options(const ChargeShapeOptions& o, std::size_t particles) {
  auto bad = [](std::string_view key, double value, std::string_view rule) {
    throw ConfigError(fmt::format("charge shape: {} = {:.6g}: {}", key, value, rule));
  };
  if (!(o.shell_radius > 0)) bad("shell_radius", o.shell_radius, "must be > 0");
  if (!(o.slice_length > 0)) bad("slice_length", o.slice_length, "must be > 0");
  if (!(o.shell_speed != 0)) bad("shell_speed", o.shell_speed, "must not be 0");
  if (!(o.bed_packing > 0 && o.bed_packing < 1)) bad("bed_packing", o.bed_packing, "in (0, 1)");
  if (!(o.radial_bin >= 0)) bad("radial_bin", o.radial_bin, "must be >= 0");
  if (o.angle_bins < 8 || o.angle_bins % 4 != 0) {
    bad("angle_bins", o.angle_bins, "must be a multiple of 4, >= 8");
  }
  if (o.band_bins < 1) bad("band_bins", o.band_bins, "must be >= 1");
  if (o.gap_bins < 1) bad("gap_bins", o.gap_bins, "must be >= 1");
  if (particles == 0) throw ConfigError("charge shape: the frame has no particles");
}

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// The frame on a polar grid: angle bins (anticlockwise from +x, mirrored for Ω < 0) by radial
// bins counted inwards from the shell; each particle's volume in the cell of its centre.
struct PolarGrid {
  int na = 0, nr = 0;
  double da = 0, dr = 0, rm = 0, length = 0;
  std::vector<double> volume;  // per cell, b * nr + k
  std::vector<int> cell;       // per particle, -1 off the grid
  std::vector<double> radius;  // per particle, from the axis

  double cell_volume(int k) const {
    const double outer = rm - k * dr, inner = std::max(0.0, rm - (k + 1) * dr);
    return 0.5 * da * (outer * outer - inner * inner) * length;
  }
  double packing(int b, int k) const { return volume[b * nr + k] / cell_volume(k); }
  int wrap(int b) const { return ((b % na) + na) % na; }
};

PolarGrid polar_grid(const ChargeFrame& f, const ChargeShapeOptions& o, double mirror) {
  const std::size_t n = f.position.size();
  PolarGrid g;
  g.rm = o.shell_radius;
  g.length = o.slice_length;
  g.dr = o.radial_bin;
  if (g.dr == 0) {
    double sum = 0;
    for (double r : f.radius) sum += 2 * r;
    g.dr = 1.5 * sum / static_cast<double>(n);
  }
  g.na = o.angle_bins;
  g.nr = std::max(1, static_cast<int>(std::floor(g.rm / g.dr)));
  g.da = kTwoPi / g.na;
  g.volume.assign(static_cast<std::size_t>(g.na) * g.nr, 0.0);
  g.cell.assign(n, -1);
  g.radius.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = mirror * f.position[i].x, y = f.position[i].y;
    g.radius[i] = std::hypot(x, y);
    double a = std::atan2(y, x);
    if (a < 0) a += kTwoPi;
    const int k = static_cast<int>(std::floor((g.rm - g.radius[i]) / g.dr));
    if (k < 0 || k >= g.nr) continue;  // outside the shell (none) or at the axis
    const int b = std::min(g.na - 1, static_cast<int>(a / g.da));
    g.cell[i] = b * g.nr + k;
    g.volume[g.cell[i]] += sphere_volume(f.radius[i]);
  }
  return g;
}

// The charge's arc at the shell: bins before (`back`) and after (`forward`) the bottom bin.
struct Arc {
  int bottom = 0, back = 0, forward = 0;
};

Arc arc_at_the_shell(const PolarGrid& g, const ChargeShapeOptions& o) {
  std::vector<double> band(g.na, 0.0);
  for (int b = 0; b < g.na; ++b) {
    double v = 0, cap = 0;
    for (int k = 0; k < std::min(o.band_bins, g.nr); ++k) {
      v += g.volume[b * g.nr + k];
      cap += g.cell_volume(k);
    }
    band[b] = v / cap;
  }
  double bottom = 0;
  int bottom_bins = 0;
  for (int b = 0; b < g.na; ++b) {
    const double centre = (b + 0.5) * g.da;
    if (centre >= 1.25 * std::numbers::pi && centre <= 1.75 * std::numbers::pi) {
      bottom += band[b];
      ++bottom_bins;
    }
  }
  bottom /= bottom_bins;
  if (!(bottom > 0)) throw ConfigError("charge shape: no charge at the bottom of the shell");
  const double threshold = 0.5 * bottom;
  Arc arc;
  arc.bottom = (3 * g.na) / 4;  // the bin that starts at the bottom, 3π/2 (na % 4 == 0)
  // The arc ends where the band stays under the threshold for `gap_bins` bins: one sparse bin
  // inside the charge (a fluctuation) does not end it.
  auto empty_from = [&](int b, int step) {
    for (int k = 0; k < o.gap_bins; ++k) {
      if (band[g.wrap(b + step * k)] >= threshold) return false;
    }
    return true;
  };
  while (arc.back < g.na && !empty_from(arc.bottom - arc.back - 1, -1)) ++arc.back;
  while (arc.forward < g.na && !empty_from(arc.bottom + arc.forward + 1, +1)) ++arc.forward;
  if (arc.back + arc.forward + 1 >= g.na) {
    throw ConfigError("charge shape: the charge covers the whole shell (centrifuging?)");
  }
  return arc;
}

// The charge in each angle bin of the arc: from the shell inwards until `gap_bins` radial cells
// in a row are sparse (under half the bed packing).
struct ChargeColumns {
  std::vector<char> inside;  // per cell
  double volume = 0;         // of the particles in the columns, the sparse edge cells included
  double inner_volume = 0, inner_capacity = 0;  // cells away from the surface
};

ChargeColumns charge_columns(const PolarGrid& g, const Arc& arc, const ChargeShapeOptions& o) {
  ChargeColumns c;
  c.inside.assign(g.volume.size(), 0);
  for (int j = -arc.back; j <= arc.forward; ++j) {
    const int b = g.wrap(arc.bottom + j);
    auto sparse = [&](int k) { return k >= g.nr || g.packing(b, k) < 0.5 * o.bed_packing; };
    int k_end = 0;
    while (k_end < g.nr) {
      bool gap = true;
      for (int k = 0; k < o.gap_bins; ++k) gap = gap && sparse(k_end + k);
      if (gap) break;
      ++k_end;
    }
    for (int k = 0; k < std::min(g.nr, k_end + o.gap_bins); ++k) c.volume += g.volume[b * g.nr + k];
    for (int k = 0; k < k_end; ++k) {
      c.inside[b * g.nr + k] = 1;
      if (k + 1 < k_end) {
        c.inner_volume += g.volume[b * g.nr + k];
        c.inner_capacity += g.cell_volume(k);
      }
    }
  }
  if (!(c.inner_capacity > 0)) throw ConfigError("charge shape: the charge is too thin to measure");
  return c;
}

}  // namespace

ChargeShape measure_charge_shape(const ChargeFrame& f, const ChargeShapeOptions& o) {
  const std::size_t n = f.position.size();
  check_options(o, n);
  const double mirror = o.shell_speed > 0 ? 1.0 : -1.0;
  const PolarGrid g = polar_grid(f, o, mirror);
  const Arc arc = arc_at_the_shell(g, o);
  ChargeShape s;
  s.angle_resolution = g.da;
  const double toe = (arc.bottom - arc.back) * g.da;              // unwrapped, may be < 0
  const double shoulder = (arc.bottom + arc.forward + 1) * g.da;  // unwrapped, may be > 2π
  s.morrell.toe_angle = toe < 0 ? toe + kTwoPi : toe;
  s.morrell.shoulder_angle = shoulder >= kTwoPi ? shoulder - kTwoPi : shoulder;
  const double span = shoulder - toe;  // = 2π + θ_S − θ_T
  // The columns' area from their particles' volume over the packing of their inner cells, so
  // that the surface is not quantised to the radial bins; the sector's area gives r_i.
  const ChargeColumns c = charge_columns(g, arc, o);
  const double charge_packing = c.inner_volume / c.inner_capacity;
  const double charge_area = c.volume / (charge_packing * o.slice_length);
  const double ri2 = g.rm * g.rm - 2 * charge_area / span;
  if (!(ri2 > 0)) throw ConfigError("charge shape: the charge fills the whole sector");
  s.morrell.inner_radius = std::sqrt(ri2);
  // Tangential speed against the radius in the charge's cells: v = a r + c, mass-weighted.
  double sw = 0, sr = 0, sv = 0, srr = 0, srv = 0;
  double total_mass = 0, total_volume = 0, moment = 0;
  std::vector<RadialSpeed> bins(static_cast<std::size_t>(g.nr));  // sums of m, m r, m v
  for (std::size_t i = 0; i < n; ++i) {
    total_mass += f.mass[i];
    total_volume += sphere_volume(f.radius[i]);
    moment += f.mass[i] * mirror * f.position[i].x;
    if (g.cell[i] < 0 || !c.inside[g.cell[i]]) continue;
    const double x = mirror * f.position[i].x, y = f.position[i].y;
    const double vx = mirror * f.velocity[i].x, vy = f.velocity[i].y;
    const double r = g.radius[i];
    const double vt = (x * vy - y * vx) / r;
    const double w = f.mass[i];
    sw += w;
    sr += w * r;
    sv += w * vt;
    srr += w * r * r;
    srv += w * r * vt;
    RadialSpeed& bin = bins[static_cast<std::size_t>(g.cell[i] % g.nr)];
    bin.mass += w;
    bin.radius += w * r;
    bin.speed += w * vt;
  }
  const double denom = sw * srr - sr * sr;
  if (!(denom > 0)) throw ConfigError("charge shape: too few particles in the charge");
  const double slope = (sw * srv - sr * sv) / denom;
  const double intercept = (sv - slope * sr) / sw;
  s.morrell.zero_speed_factor = -intercept / slope / s.morrell.inner_radius;
  s.shell_slip = (slope * g.rm + intercept) / (std::abs(o.shell_speed) * g.rm);
  // The binned profile, and its R² about the line (mass-weighted): how straight the profile is.
  // Not the particles' own R², which the scatter of single speeds about their bin's mean (the
  // granular temperature) holds near 0.9 even for a straight profile (chamber 1).
  const double mean_speed = sv / sw;
  double residual = 0, total = 0;
  for (std::size_t k = 0; k < bins.size(); ++k) {
    RadialSpeed& bin = bins[k];
    if (!(bin.mass > 0)) continue;
    bin.bin = static_cast<int>(k);
    bin.radius /= bin.mass;
    bin.speed /= bin.mass;
    s.speed_profile.push_back(bin);
    residual += bin.mass * std::pow(bin.speed - (slope * bin.radius + intercept), 2);
    total += bin.mass * std::pow(bin.speed - mean_speed, 2);
  }
  s.speed_profile_r2 = total > 0 ? 1 - residual / total : 1.0;
  s.charge_fraction = c.volume / total_volume;
  s.bed_density = charge_packing * total_mass / total_volume;
  s.centre_of_mass_offset = moment / total_mass;
  return s;
}

FrameMean frame_mean(std::span<const double> values, bool angle) {
  constexpr double kTurn = 2 * std::numbers::pi;
  std::vector<double> v;
  for (double x : values) {
    if (!std::isfinite(x)) continue;
    if (angle && !v.empty()) x += kTurn * std::round((v.front() - x) / kTurn);
    v.push_back(x);
  }
  FrameMean m;
  m.count = static_cast<int>(v.size());
  if (v.empty()) {
    m.mean = std::numeric_limits<double>::quiet_NaN();
    return m;
  }
  for (double x : v) m.mean += x / static_cast<double>(v.size());
  if (v.size() > 1) {
    for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
    m.sd = std::sqrt(m.sd / (static_cast<double>(v.size()) - 1.0));
  }
  return m;
}

}  // namespace clinker::mill
