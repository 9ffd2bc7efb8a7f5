// The integrator's sweep over the particles (velocity Verlet; internal to lib/dem): the half
// kicks, the drift and the orientation, for Simulation::kick_drift and for the parallel force
// pass, which advances each thread's particles once their forces are final.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "core/check.h"
#include "dem/particles.h"
#include "dem/vec3.h"

namespace clinker::dem::internal {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read as 3 doubles a particle");

struct AdvanceStep {
  double dt = 0;
  double kick_dt = 0;  // dt / 2
  int kicks = 1;       // 1, or 2: the closing half kick of a step and the opening one of the next
  bool drift = true;
  bool orient = false;  // advance the quaternions
  bool energy = false;  // add the work of gravity
  Vec3 gravity{};
  const Vec3* built = nullptr;  // positions at the last list build
};

// Which particles a sweep advances: all of [b, e); those of [b, e) whose skip[i] is not set; or
// list[b], ..., list[e - 1].
enum class Select { kAll, kUnskipped, kListed };

// The kicks, then (with a drift) the drift and the orientation. Returns the largest squared
// displacement since the last build (0 without a drift); adds the work of gravity to `work`.
// The operations are those of the Vec3 forms (v += (dt/2m) f, x += dt v, |x - x_built|²)
// written out per component on restricted pointers: through std::vector every iteration
// reloaded the arrays' addresses, and through Vec3 temporaries GCC 12 assembled the new position
// on the stack from two 8-byte stores and reloaded it as one 16-byte word, a store-forwarding
// stall that took more than half of the loop's time.
template <int kKicks, Select kSelect>
inline double advance_as(Particles& p, const AdvanceStep s, std::size_t b, std::size_t e,
                         const uint8_t* __restrict skip, const uint32_t* __restrict list,
                         double& work) {
  double* __restrict x = &p.position.data()->x;
  double* __restrict v = &p.velocity.data()->x;
  double* __restrict w = &p.angular_velocity.data()->x;
  const double* __restrict f = &p.force.data()->x;
  const double* __restrict tq = &p.torque.data()->x;
  const double* __restrict inv_mass = p.inv_mass.data();
  const double* __restrict inv_inertia = p.inv_inertia.data();
  const double* __restrict mass = p.mass.data();
  const double* __restrict built = &s.built->x;
  const double dt = s.dt, kick_dt = s.kick_dt;
  const bool drift = s.drift, orient = s.orient, energy = s.energy;
  const double gx = s.gravity.x, gy = s.gravity.y, gz = s.gravity.z;
  // Entry `at` of the sweep: skipped, or the particle it stands for.
  auto skipped = [&](std::size_t at) { return kSelect == Select::kUnskipped && skip[at]; };
  auto particle = [&](std::size_t at) {
    return kSelect == Select::kListed ? std::size_t(list[at]) : at;
  };
  double m2 = 0, g_work = work;
  for (std::size_t at = b; at < e; ++at) {
    if (skipped(at)) continue;
    const std::size_t i = particle(at);
    const std::size_t k = 3 * i;
    const double dtfm = kick_dt * inv_mass[i];
    const double dtirot = kick_dt * inv_inertia[i];
    double v0 = v[k], v1 = v[k + 1], v2 = v[k + 2];
    double w0 = w[k], w1 = w[k + 1], w2 = w[k + 2];
    for (int q = 0; q < kKicks; ++q) {
      v0 += dtfm * f[k], v1 += dtfm * f[k + 1], v2 += dtfm * f[k + 2];
      w0 += dtirot * tq[k], w1 += dtirot * tq[k + 1], w2 += dtirot * tq[k + 2];
    }
    v[k] = v0, v[k + 1] = v1, v[k + 2] = v2;
    w[k] = w0, w[k + 1] = w1, w[k + 2] = w2;
    if (!drift) continue;
    const double s0 = dt * v0, s1 = dt * v1, s2 = dt * v2;
    const double x0 = x[k] + s0, x1 = x[k + 1] + s1, x2 = x[k + 2] + s2;
    x[k] = x0, x[k + 1] = x1, x[k + 2] = x2;
    if (energy) g_work += mass[i] * (gx * s0 + gy * s1 + gz * s2);
    const double d0 = x0 - built[k], d1 = x1 - built[k + 1], d2 = x2 - built[k + 2];
    m2 = std::max(m2, d0 * d0 + d1 * d1 + d2 * d2);
  }
  work = g_work;
  // The orientations in a loop of their own: the square root may be a call, across which the
  // loop above would keep its running maximum in memory (a store and a load per particle).
  if (drift && orient) {
    for (std::size_t at = b; at < e; ++at) {
      if (skipped(at)) continue;
      const std::size_t i = particle(at);
      const std::size_t k = 3 * i;
      // q ← normalize((1, dt ω/2)) q: a rotation by 2 atan(dt|ω|/2) = dt|ω| (1 + O(dt²ω²))
      // about ω, second-order like the rest of the step, without trigonometric calls.
      p.orientation[i] = normalized(
          Quat{1.0, kick_dt * w[k], kick_dt * w[k + 1], kick_dt * w[k + 2]} * p.orientation[i]);
    }
  }
  return m2;
}

template <Select kSelect>
inline double advance(Particles& p, const AdvanceStep& s, std::size_t b, std::size_t e,
                      const uint8_t* skip, const uint32_t* list, double& work) {
  if (s.kicks == 2) return advance_as<2, kSelect>(p, s, b, e, skip, list, work);
  CLINKER_CHECK(s.kicks == 1);
  return advance_as<1, kSelect>(p, s, b, e, skip, list, work);
}

// Particles [b, e).
inline double advance_range(Particles& p, const AdvanceStep& s, std::size_t b, std::size_t e,
                            double& work) {
  return advance<Select::kAll>(p, s, b, e, nullptr, nullptr, work);
}

}  // namespace clinker::dem::internal
