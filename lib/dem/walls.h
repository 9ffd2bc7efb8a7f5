// Walls with prescribed rigid motion: planes (optionally bounded to a disk, e.g. a cylinder's
// closed ends) and the inside of a cylinder.
//
// A wall's geometry is given in its body frame; RigidMotion maps body to world coordinates at
// time t. Motions compose: stage 0 is outermost. Stage k turns its child frame about an axis
// through `axis_point` (given in its parent's frame) at `angular_speed` (rad/s, right-handed
// about `axis`) starting from `phase` (rad), and translates it at `velocity` (m/s). A
// planetary mill's bowl is {disk turning about the mill axis, bowl turning about its own axis
// at the disk's radius}. The wall velocity at a contact point p is v_c + ω × (p - c), with c
// the body origin in world coordinates; it enters the contact law.
//
// New geometries (mill liners) are one more struct with `contact(x_body, radius)` and one more
// alternative of WallGeometry; the force kernel visits the variant once per wall, outside the
// loop over particles.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "dem/vec3.h"

namespace clinker::dem {

struct MotionStage {
  Vec3 axis_point;           // m, in the parent frame
  Vec3 axis{0, 0, 1};        // unit vector, parent frame
  double angular_speed = 0;  // rad/s
  double phase = 0;          // rad at t = 0
  Vec3 velocity;             // m/s, translation of the stage, parent frame
};

// Pose of a body frame at one instant: world = rotate(orientation, body) + origin.
struct Pose {
  Quat orientation;
  Vec3 origin;
  Vec3 angular_velocity;  // world frame, rad/s
  Vec3 origin_velocity;   // m/s
  Vec3 to_body(Vec3 world) const { return rotate(conjugate(orientation), world - origin); }
  Vec3 to_world(Vec3 body) const { return rotate(orientation, body) + origin; }
  Vec3 direction_to_world(Vec3 body) const { return rotate(orientation, body); }
  Vec3 velocity_at(Vec3 world) const {
    return origin_velocity + cross(angular_velocity, world - origin);
  }
};

struct RigidMotion {
  std::vector<MotionStage> stages;  // empty: a fixed wall
  Pose pose_at(double time) const;
};

// Result of a geometric contact test, in the body frame.
struct WallContactGeometry {
  Vec3 point;    // closest wall point
  double r_eff;  // effective radius of the contact (see contact_laws.h)
};

// A centre that has crossed a wall (it should not with a stable step, but a soft spring can let
// a nipped particle through: the P6's linear clinker law reaches 74 % of a radius): the contact
// point is put a hair behind the centre, on the wall's side, so that the law pushes the particle
// back along the wall's normal with the force of an overlap of one radius, the most the kernels
// can express (they take the overlap as radius - |centre - point|). Without it the far side's
// closest point flips the normal outwards, and the particle is expelled; beyond one radius the
// overlap turns negative and a Hertz law's square root is NaN. A centre more than a radius
// beyond has left (no contact). Lifter bars push an entered centre out the same way.
inline Vec3 crossed_contact_point(Vec3 x, Vec3 outward, double radius) {
  return x + (1e-6 * radius) * outward;
}

// Half-space boundary {(x - point)·normal >= 0}; particles live on the normal's side. With
// disk_radius > 0 only the disk of that radius about `point` touches (a cylinder's closed end).
struct PlaneWall {
  Vec3 point;
  Vec3 normal{0, 0, 1};
  double disk_radius = 0;
  std::optional<WallContactGeometry> contact(Vec3 x, double radius) const {
    const double d = dot(x - point, normal);
    if (d >= radius || d <= -radius) return std::nullopt;
    const Vec3 foot = x - d * normal;
    if (disk_radius > 0.0 && norm2(foot - point) > disk_radius * disk_radius) return std::nullopt;
    if (d <= 0.0) {
      return WallContactGeometry{crossed_contact_point(x, -normal, radius), radius};
    }
    return WallContactGeometry{foot, radius};
  }
};

// Inside of a cylinder: particles live within `radius` of the axis through `axis_point` along
// `axis`; with length > 0 only |h| <= length/2 about axis_point counts (h along the axis).
struct CylinderInsideWall {
  Vec3 axis_point;
  Vec3 axis{0, 0, 1};
  double radius = 0;
  double length = 0;
  std::optional<WallContactGeometry> contact(Vec3 x, double r) const {
    const Vec3 w = x - axis_point;
    const double h = dot(w, axis);
    if (length > 0.0 && std::abs(h) > 0.5 * length) return std::nullopt;
    const Vec3 rho = w - h * axis;
    // Far from the shell (the bulk of a mill charge): no square root. The factor (1 - 1e-9)
    // leaves the boundary to the exact test below, so the result is unchanged bit for bit.
    const double clear = radius - r;
    if (clear > 0.0 && norm2(rho) < (1.0 - 1e-9) * clear * clear) return std::nullopt;
    const double s = norm(rho);
    const double gap = radius - s;
    if (gap >= r || gap <= -r || s == 0.0) return std::nullopt;
    const double r_eff = r * radius / (radius - r);
    if (gap <= 0.0) return WallContactGeometry{crossed_contact_point(x, (1.0 / s) * rho, r), r_eff};
    const Vec3 point = axis_point + h * axis + (radius / s) * rho;
    return WallContactGeometry{point, r_eff};
  }
};

// The lifter bars of a mill liner: `count` solid bars of radial `height` and tangential
// `width`, evenly spaced on the inside of a shell of `radius` about the body z axis, running the
// whole axial length. A particle can touch one bar at a time (the mill's config refuses bars
// closer together than its largest particle: lifter_gap in lib/mill/liner_mesh.h), so the test
// rotates it into the frame of the nearest bar and finds the closest point of
// that bar's cross-section: one wall for all bars, one test per particle. Edges and corners take
// the plane's effective radius. A centre that has entered a bar (it should not, with a stable
// time step) is pushed out through the nearest face.
//
// `face_angle` α: the angle of both side faces from the radial line through the bar's middle
// (0: a rectangular bar, the box test; the convention of lifter wear studies, e.g. Yahyaei &
// Banisi, Minerals Eng. 23, 1213, 2010, where a new lifter's 14° face wears to 47°). The bar is
// then a symmetric trapezoid, `width` wide at its top (radius - height from the axis) and
// width + 2 height tan α at the shell. By the bars' mirror symmetry about the radial line halfway
// between two of them, the nearest bar by angle is also the nearest by distance.
struct LifterBarsWall {
  double radius = 0;
  int count = 0;
  double height = 0, width = 0;
  double face_angle = 0;              // rad, in [0, π/2)
  double face_sin = 0, face_cos = 1;  // of face_angle, filled by the constructor
  // cos and sin of the bars' angles k × pitch, k = -count/2 .. count/2 (the nearest bar of an
  // angle in [-π, π]), filled by the constructor: the same values std::cos/std::sin give the
  // contact test at that angle, looked up instead of computed for every particle near the shell.
  std::vector<double> bar_cos, bar_sin;
  LifterBarsWall() = default;
  LifterBarsWall(double radius_, int count_, double height_, double width_,
                 double face_angle_ = 0.0)
      : radius(radius_),
        count(count_),
        height(height_),
        width(width_),
        face_angle(face_angle_),
        face_sin(std::sin(face_angle_)),
        face_cos(std::cos(face_angle_)) {
    const double pitch = 2.0 * M_PI / count;
    for (int k = -count / 2 - 1; k <= count / 2 + 1; ++k) {
      bar_cos.push_back(std::cos(pitch * double(k)));
      bar_sin.push_back(std::sin(pitch * double(k)));
    }
  }
  std::optional<WallContactGeometry> contact(Vec3 x, double r) const {
    // Every point of a bar lies at least radius - height from the axis, so a sphere whose centre
    // is nearer the axis than radius - height - r cannot touch one: skip the trigonometry for
    // the bulk of a charge. The factor (1 - 1e-9) leaves the last nanometre-scale sliver to the
    // full test below, so the result is the same as without this shortcut, bit for bit.
    const double clear = radius - height - r;
    if (clear > 0.0 && x.x * x.x + x.y * x.y < (1.0 - 1e-9) * clear * clear) return std::nullopt;
    const double pitch = 2.0 * M_PI / count;
    const double k = std::round(std::atan2(x.y, x.x) / pitch);
    double c, s;
    if (const std::size_t at = std::size_t(int(k) + count / 2 + 1); at < bar_cos.size()) {
      c = bar_cos[at], s = bar_sin[at];
    } else {  // built without the constructor
      c = std::cos(pitch * k), s = std::sin(pitch * k);
    }
    // Bar frame: u radial, v tangential; the bar spans u in [radius - height, radius].
    const double u = c * x.x + s * x.y, v = -s * x.x + c * x.y;
    if (face_angle != 0.0) return trapezoid_contact(x, r, c, s, u, v);
    const double u0 = radius - 0.5 * height, hu = 0.5 * height, hv = 0.5 * width;
    const double du = u - u0;
    const double cu = std::clamp(du, -hu, hu), cv = std::clamp(v, -hv, hv);
    const double gu = du - cu, gv = v - cv;
    const double g2 = gu * gu + gv * gv;
    if (g2 >= r * r) return std::nullopt;
    auto to_body = [&](double pu, double pv) {
      return Vec3{c * pu - s * pv, s * pu + c * pv, x.z};
    };
    if (g2 > 0.0) return WallContactGeometry{to_body(u0 + cu, cv), r};
    // Inside: pushed out through the nearest face (normal (nu, nv) in the bar frame).
    const bool radial = hu - std::abs(du) <= hv - std::abs(v);
    const double nu = radial ? (du >= 0 ? 1.0 : -1.0) : 0.0;
    const double nv = radial ? 0.0 : (v >= 0 ? 1.0 : -1.0);
    const Vec3 into_bar{-(c * nu - s * nv), -(s * nu + c * nv), 0.0};
    return WallContactGeometry{crossed_contact_point(x, into_bar, r), r};
  }

 private:
  // The contact with a bar of face angle α ≠ 0, in the bar frame (u, v) of the bar at (c, s).
  // Folded onto v ≥ 0 (the bar is symmetric), the cross-section's boundary there is the top
  // (u = t, 0 ≤ v ≤ w/2), the face from (t, w/2) to (radius, w/2 + h tan α), and the base
  // (u = radius); the closest point is on the nearest of the three.
  std::optional<WallContactGeometry> trapezoid_contact(Vec3 x, double r, double c, double s,
                                                       double u, double v) const {
    const double t = radius - height, hw = 0.5 * width;
    const bool filled = face_sin != 0.0;  // else built without the constructor
    const double sn = filled ? face_sin : std::sin(face_angle);
    const double cs = filled ? face_cos : std::cos(face_angle);
    const double sign = v >= 0.0 ? 1.0 : -1.0, av = std::abs(v);
    auto to_body = [&](double pu, double pv) {
      pv *= sign;
      return Vec3{c * pu - s * pv, s * pu + c * pv, x.z};
    };
    // Along the face, from its top corner: the coordinate ℓ in [0, L] and the signed distance
    // d (> 0 outside) along the outward normal (-sin α, cos α).
    const double L = height / cs;
    const double l = (u - t) * cs + (av - hw) * sn;
    const double d = -(u - t) * sn + (av - hw) * cs;
    const bool inside = u >= t && u <= radius && d <= 0.0;
    if (!inside) {
      double best = std::numeric_limits<double>::infinity(), pu = 0, pv = 0;
      auto consider = [&](double qu, double qv) {
        const double g2 = (u - qu) * (u - qu) + (av - qv) * (av - qv);
        if (g2 < best) best = g2, pu = qu, pv = qv;
      };
      consider(t, std::clamp(av, 0.0, hw));  // top
      const double lc = std::clamp(l, 0.0, L);
      consider(t + lc * cs, hw + lc * sn);                           // face
      consider(radius, std::clamp(av, 0.0, hw + height * sn / cs));  // base
      if (best >= r * r) return std::nullopt;
      return WallContactGeometry{to_body(pu, pv), r};
    }
    // Inside: pushed out through the nearest of top, face and base.
    const double to_top = u - t, to_face = -d, to_base = radius - u;
    double nu = -1.0, nv = 0.0;  // top: towards the axis
    if (to_face < to_top && to_face <= to_base) {
      nu = -sn, nv = cs;
    } else if (to_base < to_top) {
      nu = 1.0, nv = 0.0;
    }
    nv *= sign;
    const Vec3 into_bar{-(c * nu - s * nv), -(s * nu + c * nv), 0.0};
    return WallContactGeometry{crossed_contact_point(x, into_bar, r), r};
  }
};

using WallGeometry = std::variant<PlaneWall, CylinderInsideWall, LifterBarsWall>;

// The wall's "core": a cylinder about the line through `point` along `axis` (body frame) that the
// wall keeps out of. A sphere of radius r whose centre is nearer that line than radius - r
// cannot touch the wall, so the wall pass skips it with one distance test in the world frame
// (the line moved with the wall once per step), without moving the particle into the body frame
// or calling the geometry. radius 0: no core (every particle gets the full test).
struct WallCore {
  Vec3 point;
  Vec3 axis{0, 0, 1};
  double radius = 0;
};
inline WallCore wall_core(const PlaneWall&) { return {}; }
inline WallCore wall_core(const CylinderInsideWall& w) { return {w.axis_point, w.axis, w.radius}; }
// Every point of a bar is at least radius - height from the body z axis.
inline WallCore wall_core(const LifterBarsWall& w) {
  return {{0, 0, 0}, {0, 0, 1}, std::max(0.0, w.radius - w.height)};
}

// Whether the core test rules the contact out. `rho2` is the squared distance of the centre from
// the core's axis, as computed in the world frame; it differs from the body frame's value in the
// last bits, and the factor (1 - 1e-9) leaves every centre within 1e-9 of the bound (relative)
// to the geometry's exact test, so that skipping changes no result, bit for bit.
inline bool outside_reach(const WallCore& core, double rho2, double r) {
  const double clear = core.radius - r;
  return (clear > 0.0) & (rho2 < (1.0 - 1e-9) * clear * clear);  // & : no branch in a sweep
}

// A plane's reach in the world frame: its point and normal moved with the wall once per pass,
// and the length scale of the round-off between the world-frame distance d_w = (x - p_w)·n_w and
// the body-frame d the geometry computes (to_body's rotation and both dot products: a few ulps
// of |x| + |origin| + |p| + |p_w|, ~1e-15 of it). A centre with |d_w| >= r + 1e-9 (|x|_1 + scale)
// has |d| >= r, so PlaneWall::contact finds no contact: skipping it changes no result, bit for
// bit (the margin is six orders of magnitude above the round-off).
struct PlaneReach {
  Vec3 point, normal;
  double scale = 0;  // |origin|_1 + |p|_1 + |p_w|_1
};
inline double norm1(Vec3 a) { return std::fabs(a.x) + std::fabs(a.y) + std::fabs(a.z); }
inline PlaneReach plane_reach(const PlaneWall& w, const Pose& pose, bool moving) {
  PlaneReach r;
  r.point = moving ? pose.to_world(w.point) : w.point;
  r.normal = moving ? pose.direction_to_world(w.normal) : w.normal;
  r.scale = (moving ? norm1(pose.origin) : 0.0) + norm1(w.point) + norm1(r.point);
  return r;
}
inline bool beyond_reach(const PlaneReach& reach, Vec3 x, double r) {
  const double d = dot(x - reach.point, reach.normal);
  return std::fabs(d) >= r + 1e-9 * (norm1(x) + reach.scale);
}

struct Wall {
  std::string name;
  WallGeometry geometry;
  RigidMotion motion;
  int material = 0;
  int group = -1;  // pair kind for the ledger; -1: "wall"
  // Skip the particles inside the geometry's core (WallCore), or beyond a plane's reach
  // (PlaneReach), without the full test; the results are bitwise the same either way (off only
  // to test that).
  bool skip_core = true;
};

// What the particles did to a wall during the last force evaluation (for power draw).
struct WallLoad {
  Vec3 force;        // N, on the wall
  Vec3 torque;       // N m, on the wall about its body origin
  double power = 0;  // W, rate of work the wall does on the particles
};

}  // namespace clinker::dem
