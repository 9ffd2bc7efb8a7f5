// Helpers shared by the DEM tests.
#pragma once

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "dem/simulation.h"

namespace clinker::dem::testing {

constexpr double kRadius = 1e-3;                // m
constexpr double kDensity = 2500;               // kg/m³
constexpr double kEStar = 1e9;                  // Pa
constexpr double kGStar = 2.142857142857143e8;  // Pa: G* for ν = 0.25 and E* above

inline double sphere_mass(double r = kRadius, double rho = kDensity) {
  return 4.0 * M_PI / 3.0 * r * r * r * rho;
}

inline HertzMindlin::Params hertz(double friction = 0, double restitution = 1) {
  HertzMindlin::Params p;
  p.e_star = kEStar;
  p.g_star = kGStar;
  p.friction = friction;
  if (restitution < 1) p.beta = damping_ratio_for_restitution(restitution);
  return p;
}

// Static Hertz overlap of a sphere of kRadius pressed on a plane (E* = kEStar) by a normal force
// f: (4/3) E* sqrt(R) δ^(3/2) = f.
inline double static_overlap(double f) {
  return std::pow(f / (4.0 / 3.0 * kEStar * std::sqrt(kRadius)), 2.0 / 3.0);
}

inline Domain open_box(double half = 0.05) {
  Domain d;
  d.lo = {-half, -half, -half};
  d.hi = {half, half, half};
  return d;
}

// Hertz head-on collision of two equal spheres at relative speed v: maximum overlap and
// contact duration (Johnson 1985, §11.4): δ_max = (15 m* v² / (16 E* sqrt(R*)))^(2/5),
// t_c = 2 (δ_max / v) ∫_0^1 dx / sqrt(1 - x^(5/2)) = (δ_max / v) (4/5) √π Γ(2/5) / Γ(9/10).
struct HertzTheory {
  double max_overlap, duration;
};
inline HertzTheory hertz_theory(double m_eff, double r_eff, double e_star, double v) {
  const double d = std::pow(15 * m_eff * v * v / (16 * e_star * std::sqrt(r_eff)), 0.4);
  const double integral = 0.4 * std::sqrt(M_PI) * std::tgamma(0.4) / std::tgamma(0.9);
  return {d, 2 * d / v * integral};
}

// Position, velocity and angular velocity of every particle, in id order (the storage order
// changes with re-sorting), for bitwise comparisons of two runs.
inline std::vector<double> kinematics_by_id(const Simulation& sim) {
  const Particles& p = sim.particles();
  std::vector<double> out;
  for (std::size_t id = 0; id < p.size(); ++id) {
    const auto i = std::size_t(sim.index_of(int64_t(id)));
    for (const Vec3& v : {p.position[i], p.velocity[i], p.angular_velocity[i]}) {
      out.insert(out.end(), {v.x, v.y, v.z});
    }
  }
  return out;
}

inline bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace clinker::dem::testing
