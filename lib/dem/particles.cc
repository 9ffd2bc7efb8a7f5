#include "dem/particles.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace clinker::dem {

std::size_t Particles::add(const ParticleInit& p) {
  CLINKER_CHECK(p.radius > 0 && p.density > 0);
  position.push_back(p.position);
  velocity.push_back(p.velocity);
  angular_velocity.push_back(p.angular_velocity);
  force.push_back({});
  torque.push_back({});
  orientation.push_back(p.orientation);
  radius.push_back(p.radius);
  // Same expression as LAMMPS's atom_style sphere, so that both codes hold the same mass.
  const double m = 4.0 * M_PI / 3.0 * p.radius * p.radius * p.radius * p.density;
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.4 * m * p.radius * p.radius));
  material.push_back(p.material);
  group.push_back(p.group);
  const int64_t new_id = p.id >= 0 ? p.id : next_id_;
  id.push_back(new_id);
  if (new_id >= next_id_) next_id_ = new_id + 1;
  return size() - 1;
}

namespace {
template <class T>
void apply(std::vector<T>& v, const std::vector<uint32_t>& order) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void Particles::permute(const std::vector<uint32_t>& order) {
  apply(position, order);
  apply(velocity, order);
  apply(angular_velocity, order);
  apply(force, order);
  apply(torque, order);
  apply(orientation, order);
  apply(radius, order);
  apply(mass, order);
  apply(inv_mass, order);
  apply(inv_inertia, order);
  apply(material, order);
  apply(group, order);
  apply(id, order);
}

void Particles::renumber_after_restore() {
  next_id_ = 0;
  for (int64_t v : id) next_id_ = std::max(next_id_, v + 1);
}

double Particles::kinetic_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < size(); ++i) {
    e += 0.5 * mass[i] * norm2(velocity[i]) + 0.5 * norm2(angular_velocity[i]) / inv_inertia[i];
  }
  return e;
}

std::vector<std::size_t> Particles::non_finite() const {
  std::vector<std::size_t> bad;
  for (std::size_t i = 0; i < size(); ++i) {
    if (!is_finite(position[i]) || !is_finite(velocity[i]) || !is_finite(angular_velocity[i])) {
      bad.push_back(i);
    }
  }
  return bad;
}

Vec3 Particles::momentum() const {
  Vec3 p{};
  for (std::size_t i = 0; i < size(); ++i) p += mass[i] * velocity[i];
  return p;
}

Vec3 Particles::angular_momentum() const {
  Vec3 l{};
  for (std::size_t i = 0; i < size(); ++i) {
    l += mass[i] * cross(position[i], velocity[i]) + (1.0 / inv_inertia[i]) * angular_velocity[i];
  }
  return l;
}

}  // namespace clinker::dem
