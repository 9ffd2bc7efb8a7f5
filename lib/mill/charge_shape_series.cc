#include "mill/charge_shape_series.h"

#include <cmath>
#include <numbers>
#include <utility>

namespace clinker::mill {

void ChargeShapeSeries::add(const ChargeShape& s) {
  const MorrellChargeShape& m = s.morrell;
  rows_.push_back({m.toe_angle, m.shoulder_angle, m.inner_radius,
                   m.zero_speed_factor * m.inner_radius, s.shell_slip, s.charge_fraction,
                   s.bed_density, s.speed_profile_r2, s.centre_of_mass_offset, s.angle_resolution});
  for (const RadialSpeed& b : s.speed_profile) {
    const auto k = static_cast<std::size_t>(b.bin);
    if (pooled_.size() <= k) pooled_.resize(k + 1);
    pooled_[k].bin = b.bin;
    pooled_[k].mass += b.mass;
    pooled_[k].radius += b.mass * b.radius;
    pooled_[k].speed += b.mass * b.speed;
  }
}

void ChargeShapeSeries::skip(std::string why) {
  ++skipped_;
  why_ = std::move(why);
}

ChargeShape ChargeShapeSeries::shape_of(const Row& c) {
  ChargeShape s;
  s.morrell = {c[0], c[1], c[2], c[3] / c[2]};  // z = r_0 / r_i
  s.shell_slip = c[4];
  s.charge_fraction = c[5];
  s.bed_density = c[6];
  s.speed_profile_r2 = c[7];
  s.centre_of_mass_offset = c[8];
  s.angle_resolution = c[9];
  return s;
}

double ChargeShapeSeries::column_mean(int field) const {
  std::vector<double> v;
  v.reserve(rows_.size());
  for (const Row& row : rows_) v.push_back(row[static_cast<std::size_t>(field)]);
  return frame_mean(v, field < 2).mean;  // toe and shoulder are angles
}

ChargeShape ChargeShapeSeries::frame(int k) const {
  return shape_of(rows_.at(static_cast<std::size_t>(k)));
}

ChargeShape ChargeShapeSeries::mean() const {
  Row c{};
  for (int k = 0; k < kFields; ++k) c[static_cast<std::size_t>(k)] = column_mean(k);
  // The mean of angles taken near the first frame's may have left [0, 2π).
  constexpr double kTurn = 2 * std::numbers::pi;
  c[0] -= kTurn * std::floor(c[0] / kTurn);  // toe
  c[1] -= kTurn * std::floor(c[1] / kTurn);  // shoulder
  ChargeShape s = shape_of(c);
  const double n = static_cast<double>(rows_.size());
  for (const RadialSpeed& b : pooled_) {
    if (!(b.mass > 0)) continue;
    s.speed_profile.push_back({b.bin, b.radius / b.mass, b.mass / n, b.speed / b.mass});
  }
  return s;
}

// The pooled bins go field by field: a RadialSpeed has padding after its int, whose bytes are
// not defined, and a checkpoint should hold only what the run computed.
void ChargeShapeSeries::save(dem::CheckpointWriter& out) const {
  out.vec(rows_);
  std::vector<int> bin;
  std::vector<double> radius, mass, speed;
  for (const RadialSpeed& b : pooled_) {
    bin.push_back(b.bin);
    radius.push_back(b.radius);
    mass.push_back(b.mass);
    speed.push_back(b.speed);
  }
  out.vec(bin);
  out.vec(radius);
  out.vec(mass);
  out.vec(speed);
  out.pod(skipped_);
  out.string(why_);
}

void ChargeShapeSeries::restore(dem::CheckpointReader& in) {
  in.vec(rows_);
  std::vector<int> bin;
  std::vector<double> radius, mass, speed;
  in.vec(bin);
  in.vec(radius);
  in.vec(mass);
  in.vec(speed);
  if (radius.size() != bin.size() || mass.size() != bin.size() || speed.size() != bin.size()) {
    in.fail("the charge shape's pooled profile has columns of different lengths");
  }
  pooled_.clear();
  for (std::size_t k = 0; k < bin.size(); ++k) {
    pooled_.push_back({bin[k], radius[k], mass[k], speed[k]});
  }
  in.pod(skipped_);
  why_ = in.string();
}

}  // namespace clinker::mill
