#include "mill/mesh_liner.h"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "core/error.h"
#include "dem/force_kernels.h"

namespace clinker::mill {
namespace {

using dem::Vec3;
constexpr std::size_t kBlock = 256;  // particles per reduction block (fixed: thread-count-free)
constexpr double kHandOnCos = 0.8660254037844386;  // cos 30°: a neighbouring feature's contact
constexpr double kMergeCos = 0.8660254037844386;   // cos 30°: contacts on one smooth patch

// Feature keys: 2 bits of kind, 2 bits of periodic image (shift + 1), 60 bits of identity.
enum Kind : uint64_t { kFaceKey = 0, kEdgeKey = 1, kVertexKey = 2 };
uint64_t make_key(Kind kind, int image, uint64_t id) {
  return (uint64_t(kind) << 62) | (uint64_t(image + 1) << 60) | id;
}
Kind key_kind(uint64_t key) { return static_cast<Kind>(key >> 62); }

bool is_edge(Feature f) {
  return f == Feature::kEdge01 || f == Feature::kEdge12 || f == Feature::kEdge20;
}

std::pair<uint32_t, uint32_t> edge_vertices(const std::array<uint32_t, 3>& t, Feature f) {
  const int a = f == Feature::kEdge01 ? 0 : f == Feature::kEdge12 ? 1 : 2;
  const uint32_t u = t[a], v = t[(a + 1) % 3];
  return {std::min(u, v), std::max(u, v)};
}

uint32_t vertex_of(const std::array<uint32_t, 3>& t, Feature f) {
  return t[f == Feature::kVertex0 ? 0 : f == Feature::kVertex1 ? 1 : 2];
}

bool has_vertex(const std::array<uint32_t, 3>& t, uint32_t v) {
  return t[0] == v || t[1] == v || t[2] == v;
}

}  // namespace

MeshLiner::MeshLiner(TriangleMesh mesh, MeshLinerOptions options)
    : mesh_(std::move(mesh)), options_(std::move(options)) {
  CLINKER_CHECK(!mesh_.triangles.empty());
  CLINKER_CHECK(options_.max_radius > 0);
  CLINKER_CHECK(mesh_.vertices.size() < (uint64_t(1) << 30));
  const double inf = std::numeric_limits<double>::infinity();
  Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
  for (const Vec3& v : mesh_.vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
  }
  z_min_ = lo.z, z_max_ = hi.z;
  normals_.resize(mesh_.triangles.size());
  for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) normals_[t] = mesh_.normal(t);
  // Grid: cells of at least one particle diameter; at most ~4e6 cells.
  const double grow = options_.max_radius;
  lo_ = lo - Vec3{grow, grow, grow};
  hi_ = hi + Vec3{grow, grow, grow};
  const Vec3 ext = hi_ - lo_;
  cell_ = 2.0 * options_.max_radius;
  while ((ext.x / cell_ + 1) * (ext.y / cell_ + 1) * (ext.z / cell_ + 1) > 4e6) cell_ *= 1.26;
  nx_ = std::max(1, int(std::ceil(ext.x / cell_)));
  ny_ = std::max(1, int(std::ceil(ext.y / cell_)));
  nz_ = std::max(1, int(std::ceil(ext.z / cell_)));
  const std::size_t cells = std::size_t(nx_) * ny_ * nz_;
  std::vector<std::vector<uint32_t>> bins(cells);
  auto cell_index = [&](double u, double lo_u, int n) {
    return std::clamp(int(std::floor((u - lo_u) / cell_)), 0, n - 1);
  };
  for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) {
    Vec3 a{inf, inf, inf}, b{-inf, -inf, -inf};
    for (uint32_t k : mesh_.triangles[t]) {
      const Vec3 v = mesh_.vertices[k];
      a = {std::min(a.x, v.x), std::min(a.y, v.y), std::min(a.z, v.z)};
      b = {std::max(b.x, v.x), std::max(b.y, v.y), std::max(b.z, v.z)};
    }
    a = a - Vec3{grow, grow, grow};
    b = b + Vec3{grow, grow, grow};
    for (int ix = cell_index(a.x, lo_.x, nx_); ix <= cell_index(b.x, lo_.x, nx_); ++ix) {
      for (int iy = cell_index(a.y, lo_.y, ny_); iy <= cell_index(b.y, lo_.y, ny_); ++iy) {
        for (int iz = cell_index(a.z, lo_.z, nz_); iz <= cell_index(b.z, lo_.z, nz_); ++iz) {
          bins[(std::size_t(iz) * ny_ + iy) * nx_ + ix].push_back(uint32_t(t));
        }
      }
    }
  }
  cell_offset_.assign(cells + 1, 0);
  for (std::size_t c = 0; c < cells; ++c)
    cell_offset_[c + 1] = cell_offset_[c] + uint32_t(bins[c].size());
  cell_triangles_.reserve(cell_offset_.back());
  for (const auto& b : bins) cell_triangles_.insert(cell_triangles_.end(), b.begin(), b.end());
}

std::size_t MeshLiner::contacts() const {
  std::size_t n = 0;
  for (const auto& c : contacts_) n += c.size();
  return n;
}

double MeshLiner::live_dissipation() const {
  double live = 0;
  for (const auto& per_particle : contacts_) {
    for (const Contact& c : per_particle) {
      live += c.life.normal_dissipated + c.life.shear_dissipated;
    }
  }
  return live;
}

void MeshLiner::find(Vec3 xb, double r, std::vector<Candidate>& out) const {
  out.clear();
  const Vec3 q_unshifted = xb;
  const double period = options_.period_z;
  for (int image = -1; image <= 1; ++image) {
    if (image != 0 && period <= 0) continue;
    const Vec3 q{xb.x, xb.y, xb.z + image * period};
    if (q.z < z_min_ - r || q.z > z_max_ + r) continue;
    if (q.x < lo_.x || q.y < lo_.y || q.z < lo_.z || q.x >= hi_.x || q.y >= hi_.y || q.z >= hi_.z) {
      continue;
    }
    const int ix = std::min(nx_ - 1, int((q.x - lo_.x) / cell_));
    const int iy = std::min(ny_ - 1, int((q.y - lo_.y) / cell_));
    const int iz = std::min(nz_ - 1, int((q.z - lo_.z) / cell_));
    const std::size_t c = (std::size_t(iz) * ny_ + iy) * nx_ + ix;
    for (uint32_t s = cell_offset_[c]; s < cell_offset_[c + 1]; ++s) {
      const uint32_t t = cell_triangles_[s];
      const auto& tri = mesh_.triangles[t];
      const Vec3 a = mesh_.vertices[tri[0]];
      const double h = dem::dot(q - a, normals_[t]);
      if (h <= 0.0 || h >= r) continue;  // behind the facet, or its plane is out of reach
      const ClosestPoint cp =
          closest_point_on_triangle(q, a, mesh_.vertices[tri[1]], mesh_.vertices[tri[2]]);
      const double d2 = dem::norm2(q - cp.point);
      if (d2 >= r * r) continue;
      uint64_t key;
      if (cp.feature == Feature::kFace) {
        key = make_key(kFaceKey, image, t);
      } else if (is_edge(cp.feature)) {
        const auto [u, v] = edge_vertices(tri, cp.feature);
        key = make_key(kEdgeKey, image, (uint64_t(u) << 30) | v);
      } else {
        key = make_key(kVertexKey, image, vertex_of(tri, cp.feature));
      }
      out.push_back({key, cp.feature, t, cp.point - Vec3{0, 0, image * period}, std::sqrt(d2)});
    }
  }
  // Faces first, then edges, then vertices; nearer first within a kind.
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) {
    const Kind ka = key_kind(a.key), kb = key_kind(b.key);
    return ka != kb ? ka < kb : a.distance < b.distance;
  });
  std::size_t kept = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Candidate& c = out[i];
    bool keep = true;
    for (std::size_t j = 0; j < kept && keep; ++j) {
      const Candidate& a = out[j];
      if (a.key == c.key) keep = false;
      if (dem::norm2(a.point - c.point) <= 1e-18 + 1e-12 * r * r) keep = false;  // same point
      if (key_kind(c.key) == kFaceKey || !keep) continue;
      const auto& ta = mesh_.triangles[a.triangle];
      const auto& tc = mesh_.triangles[c.triangle];
      if (key_kind(a.key) == kFaceKey) {
        // Shadowed by a face contact: a feature of that triangle, or in its plane.
        if (is_edge(c.feature)) {
          const auto [u, v] = edge_vertices(tc, c.feature);
          if (has_vertex(ta, u) && has_vertex(ta, v)) keep = false;
        } else if (has_vertex(ta, vertex_of(tc, c.feature))) {
          keep = false;
        }
        if (std::abs(dem::dot(c.point - a.point, normals_[a.triangle])) <= 1e-6 * r) keep = false;
      } else if (key_kind(a.key) == kEdgeKey && key_kind(c.key) == kVertexKey) {
        const auto [u, v] = edge_vertices(ta, a.feature);
        const uint32_t w = vertex_of(tc, c.feature);
        if (w == u || w == v) keep = false;
      }
    }
    if (keep) out[kept++] = c;
  }
  out.resize(kept);
  // One contact per smooth patch: of contacts whose normals are within 30° of each other (a
  // faceted curved surface, a shallow concave crease) only the deepest is kept; a concave
  // corner sharper than that (a lifter face on the shell) keeps one contact per face.
  std::sort(out.begin(), out.end(),
            [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });
  kept = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Vec3 ni = (1.0 / out[i].distance) * (q_unshifted - out[i].point);
    bool keep = true;
    for (std::size_t j = 0; j < kept && keep; ++j) {
      const Vec3 nj = (1.0 / out[j].distance) * (q_unshifted - out[j].point);
      if (dem::dot(ni, nj) > kMergeCos) keep = false;
    }
    if (keep) out[kept++] = out[i];
  }
  out.resize(kept);
}

void MeshLiner::add_forces(dem::Simulation& sim) {
  dem::Particles& p = sim.particles();
  const std::size_t n = p.size();
  if (contacts_.size() != n) contacts_.resize(n);
  const double time = sim.time();
  const bool update = time != last_time_;  // the engine's setup call repeats a time
  last_time_ = time;
  const double dt = sim.options().dt;
  const auto& ledger = sim.options().ledger;
  const bool use_ledger = ledger.enabled && ledger.consumer && update;
  const dem::Pose pose = options_.motion.pose_at(time);
  const bool moving = !options_.motion.stages.empty();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<dem::WallLoad> block_load(blocks);
  std::vector<double> block_elastic(blocks, 0.0);
  std::vector<std::vector<dem::CollisionRecord>> block_records(use_ledger ? blocks : 0);
  const int64_t wall_id = -1 - options_.wall_index;

#pragma omp parallel num_threads(sim.options().threads)
  {
    std::vector<Candidate> found;
    std::vector<Contact> next;
    std::vector<uint8_t> matched;
#pragma omp for schedule(static)
    for (std::size_t blk = 0; blk < blocks; ++blk) {
      dem::WallLoad& load = block_load[blk];
      auto emit = [&](std::size_t i, const dem::ContactLife& life, bool continued) {
        block_records[blk].push_back(
            dem::internal::make_record(p, i, wall_id, options_.group, life, time, continued));
      };
      for (std::size_t i = blk * kBlock; i < std::min(n, (blk + 1) * kBlock); ++i) {
        const Vec3 xi = p.position[i];
        const double ri = p.radius[i];
        std::vector<Contact>& old = contacts_[i];
        const Vec3 xb = moving ? pose.to_body(xi) : xi;
        if (old.empty() && options_.free_radius > ri) {
          // Inside the free cylinder every facet is farther than ri: skip the cell lookup (the
          // step's main cost, a cache miss per particle, for the charge's inner balls).
          const double reach = options_.free_radius - ri;
          if (xb.x * xb.x + xb.y * xb.y < reach * reach) continue;
        }
        find(xb, ri, found);
        if (found.empty() && old.empty()) continue;
        next.clear();
        matched.assign(old.size(), 0);
        for (const Candidate& c : found) {
          const Vec3 del_body = (moving ? pose.to_body(xi) : xi) - c.point;
          dem::ContactKinematics k;
          k.del = moving ? pose.direction_to_world(del_body) : del_body;
          const double rsq = dem::norm2(k.del);
          k.r = std::sqrt(rsq);
          k.rinv = 1.0 / k.r;
          k.rsqinv = 1.0 / rsq;
          k.overlap = ri - k.r;
          // The facet test (body frame) and this distance can disagree on the sign of an overlap
          // of ~1e-17 m: such a pair is apart, as for the analytic walls (force_kernels.h).
          if (!(k.overlap > 0.0)) continue;
          k.r_eff = ri;  // a facet is a plane
          k.m_eff = p.mass[i];
          const Vec3 point = xi - k.del;
          const Vec3 v_wall = moving ? pose.velocity_at(point) : Vec3{};
          k.v_rel = p.velocity[i] - v_wall;
          k.w_arm = p.angular_velocity[i];
          k.w_rel = p.angular_velocity[i] - pose.angular_velocity;
          const Vec3 normal = k.rinv * k.del;
          // History: the same feature, else a neighbouring one with a close normal.
          Contact contact;
          contact.key = c.key;
          contact.normal = normal;
          bool was_touching = false;
          int best = -1;
          double best_cos = kHandOnCos;
          for (std::size_t o = 0; o < old.size(); ++o) {
            if (matched[o]) continue;
            if (old[o].key == c.key) {
              best = int(o);
              break;
            }
            const double cs = dem::dot(old[o].normal, normal);
            if (cs > best_cos) best_cos = cs, best = int(o);
          }
          if (best >= 0) {
            matched[best] = 1;
            was_touching = true;
            contact.shear = old[best].shear;
            contact.shear -= dem::dot(contact.shear, normal) * normal;
            contact.life = old[best].life;
          }
          const auto& params = options_.table.at(p.material[i], options_.material);
          const dem::ContactForce cf =
              dem::LinearSpringDashpot::compute<true>(params, k, contact.shear, update, dt);
          p.force[i] += cf.force;
          p.torque[i] -= k.r * cf.tor - cf.rolling;
          load.force -= cf.force;
          load.torque -= dem::cross(point - pose.origin, cf.force);
          load.torque -= cf.rolling;
          load.power += dem::dot(cf.force, v_wall) + dem::dot(cf.rolling, pose.angular_velocity);
          block_elastic[blk] += cf.elastic_energy;
          if (update) {
            if (use_ledger) {
              dem::internal::advance_life(
                  contact.life, was_touching, k, cf, time, ledger.max_duration,
                  [&](const dem::ContactLife& life, bool continued) { emit(i, life, continued); });
            } else if (!was_touching) {
              dem::internal::start_life(contact.life, k, time);
            }
          }
          next.push_back(contact);
        }
        if (update) {
          for (std::size_t o = 0; o < old.size(); ++o) {
            if (!matched[o] && use_ledger) emit(i, old[o].life, false);
          }
          old.assign(next.begin(), next.end());
        }
      }
    }
  }
  load_ = dem::WallLoad{};
  elastic_ = 0;
  for (std::size_t blk = 0; blk < blocks; ++blk) {
    load_.force += block_load[blk].force;
    load_.torque += block_load[blk].torque;
    load_.power += block_load[blk].power;
    elastic_ += block_elastic[blk];
  }
  if (use_ledger) {
    std::vector<dem::CollisionRecord> records;
    for (auto& b : block_records) records.insert(records.end(), b.begin(), b.end());
    if (!records.empty()) ledger.consumer(records);
  }
}

double MeshLiner::smallest_period(const dem::Simulation& sim) const {
  const auto& p = sim.particles();
  double period = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double k = options_.table.at(p.material[i], options_.material).kn;
    period = std::min(period, 2.0 * M_PI * std::sqrt(p.mass[i] / k));
  }
  return period;
}

void MeshLiner::particles_reordered(const std::vector<uint32_t>& order) {
  if (contacts_.size() != order.size()) return;
  std::vector<std::vector<Contact>> moved(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) moved[k] = std::move(contacts_[order[k]]);
  contacts_ = std::move(moved);
}

}  // namespace clinker::mill
