// Spheres of the DEM engine, stored as a structure of arrays (one dense array per field; vector
// fields are arrays of Vec3, so a particle's x, y, z share a cache line for the pair loop).
//
// SI units: m, m/s, rad/s, kg, kg m², N, N m. The index of a particle changes when the engine
// re-sorts particles along a space-filling curve; `id` does not. Use index_of(id) (valid after
// every step) to find a particle by id.
#pragma once

#include <cstdint>
#include <vector>

#include "dem/vec3.h"

namespace clinker::dem {

struct ParticleInit {
  Vec3 position;
  Vec3 velocity;
  Vec3 angular_velocity;
  Quat orientation;
  double radius = 0;
  double density = 0;  // kg/m³; mass = (4/3) π R³ ρ, inertia = (2/5) m R² (solid sphere)
  int material = 0;
  int group = 0;    // pair kind in the ledger (ball, clinker, element, ...)
  int64_t id = -1;  // -1: the next free id
};

struct Particles {
  std::vector<Vec3> position, velocity, angular_velocity, force, torque;
  std::vector<Quat> orientation;
  std::vector<double> radius, mass, inv_mass, inv_inertia;
  std::vector<int32_t> material, group;
  std::vector<int64_t> id;

  std::size_t size() const { return position.size(); }
  std::size_t add(const ParticleInit& p);
  // Applies a permutation: new index k holds old particle order[k].
  void permute(const std::vector<uint32_t>& order);
  double inertia(std::size_t i) const { return 1.0 / inv_inertia[i]; }
  double kinetic_energy() const;  // translational + rotational, J
  Vec3 momentum() const;
  Vec3 angular_momentum() const;  // about the origin, spin included
  void renumber_after_restore();  // the next free id follows the largest id held
  // Indices of the particles whose position, velocity or spin is not finite (none allocated
  // while all are finite).
  std::vector<std::size_t> non_finite() const;

 private:
  int64_t next_id_ = 0;
};

}  // namespace clinker::dem
