// The contact force loops, instantiated per contact law (internal to lib/dem).
//
// Pair loop, serial form: for each i, its slots in order; the force on i is summed locally and
// added to f_i (which already holds the contributions of all i' < i), the opposite force goes
// straight to f_j. Parallel form, one range of particles per thread, two passes: (1) each
// thread runs the serial form over its range, except for the "gathered" particles j, those
// with a listed neighbour in an earlier thread's range (NeighborList::mark_gathered): the
// force on such a j goes to its slot's place among the gathered slots' outputs (ContactOut)
// and j's own sum is stored, not added; (2) after a
// barrier, each gathered j adds, in ascending slot order, what its touching reverse slots hold,
// as acc = 0 - b_1 - b_2 ..., then f_j = acc + own. A particle that is not gathered receives
// terms only from earlier particles of its own range, in the serial order. Both forms perform
// the same floating-point operations in the same order, so the results are bitwise identical;
// the parallel form's extra work is only at the ranges' borders (a few per cent of the
// particles with spatially sorted particles).
//
// Contact history (neighbor_list.h): an existing contact's ξ and life are updated in place in
// the contact arrays; a started one goes to the thread's ContactStarts (and contact[s] to
// kStarted | its index there), an ended one leaves a hole (contact[s] = kNoContact). After the
// evaluation NeighborList::commit_contacts files the started ones (in the parallel form each
// thread files its own: file_ended, file_started).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "dem/contact_laws.h"
#include "dem/ledger.h"
#include "dem/neighbor_list.h"
#include "dem/particles.h"
#include "dem/walls.h"

namespace clinker::dem::internal {

struct PassContext {
  Particles* particles = nullptr;
  NeighborList* list = nullptr;
  bool update = true;
  double dt = 0;
  double time = 0;
  double max_duration = 0;
  double* energy = nullptr;  // 3 per particle: normal, shear dissipated, elastic (when tracked)
  Vec3 gravity{};            // added by the parallel form's pass 1 (the serial form's caller)
};

// A thread's view of the contact bookkeeping during pass 1. A contact that starts at slot s
// files its spring in the thread's ContactStarts. Parallel form: the force on a gathered j and
// j's torque term go to `data`, 2 entries per gathered slot (NeighborList::gathered_slots, each
// written only by the thread that owns the slot); pass 2 reads them after a barrier. Serial
// form: `data` and `gathered` are null.
struct ContactOut {
  Vec3* data = nullptr;
  ContactStarts* starts = nullptr;
  const uint8_t* gathered = nullptr;        // parallel form: NeighborList::gathered()
  const uint32_t* gathered_slot = nullptr;  // parallel form: NeighborList::gathered_slots()
  std::size_t cursor = 0;  // the thread's next gathered slot (slots come in ascending order)
  // A contact starts at slot s with spring ξ (and life): its index in the thread's starts.
  uint32_t start(uint32_t s, Vec3 xi) {
    const uint32_t k = uint32_t(starts->slot.size());
    starts->slot.push_back(s);
    starts->shear.push_back(xi);
    return NeighborList::kStarted | k;
  }
  // Parallel form: the force on j (and j's torque term) of the pair at slot s, straight to j
  // where no other thread adds to j, else to s's place among the gathered slots.
  void to_j(uint32_t s, uint32_t j, Vec3 force, Vec3 torque_j, Vec3* f, Vec3* tq) {
    if (gathered[j]) {
      while (gathered_slot[cursor] != s) ++cursor;
      data[2 * cursor] = force;
      data[2 * cursor + 1] = torque_j;
      return;
    }
    f[j] -= force;
    tq[j] -= torque_j;
  }
  // Parallel form: i's own sum, stored for pass 2 if i is gathered, else added to what its
  // earlier neighbours put there, with gravity (f_i is final then, as in the serial form).
  void own(std::size_t i, Vec3 fi, Vec3 ti, double mass, Vec3 gravity, Vec3* f, Vec3* tq) const {
    if (gathered[i]) {
      f[i] = fi;
      tq[i] = ti;
      return;
    }
    f[i] += fi;
    tq[i] += ti;
    f[i] += mass * gravity;
  }
};

inline CollisionRecord make_record(const Particles& p, std::size_t i, int64_t id_b, int32_t group_b,
                                   const ContactLife& life, double end_time, bool continued) {
  CollisionRecord r;
  r.id_a = p.id[i];
  r.id_b = id_b;
  r.group_a = p.group[i];
  r.group_b = group_b;
  r.start_time = life.start_time;
  r.end_time = end_time;
  r.max_overlap = life.max_overlap;
  r.impact_normal_speed = life.impact_normal_speed;
  r.impact_tangential_speed = life.impact_tangential_speed;
  r.normal_dissipated = life.normal_dissipated;
  r.shear_dissipated = life.shear_dissipated;
  r.continued = continued;
  return r;
}

// A pair contact's life is kept in two arrays (neighbor_list.h); its record is made once, at
// the end, so joining them here costs nothing measurable.
inline CollisionRecord make_record(const Particles& p, std::size_t i, int64_t id_b, int32_t group_b,
                                   const LifeSums& sums, const LifeStart& start, double end_time,
                                   bool continued) {
  return make_record(p, i, id_b, group_b, join_life(sums, start), end_time, continued);
}

inline void start_life(ContactLife& life, const ContactKinematics& k, double time) {
  const Vec3 n = k.rinv * k.del;
  const double vn = dot(k.v_rel, n);
  const Vec3 vt = k.v_rel - vn * n - cross(k.w_arm, k.del);
  life = ContactLife{};
  life.start_time = time;
  life.max_overlap = float(k.overlap);
  life.impact_normal_speed = float(-vn);
  life.impact_tangential_speed = float(norm(vt));
}

// The same for a pair contact's two parts.
inline void start_life(LifeSums& sums, LifeStart& start, const ContactKinematics& k, double time) {
  const Vec3 n = k.rinv * k.del;
  const double vn = dot(k.v_rel, n);
  const Vec3 vt = k.v_rel - vn * n - cross(k.w_arm, k.del);
  sums = LifeSums{};
  sums.max_overlap = float(k.overlap);
  start.start_time = time;
  start.impact_normal_speed = float(-vn);
  start.impact_tangential_speed = float(norm(vt));
}

// One contact's ledger bookkeeping after its force was computed.
template <class Emit>
inline void advance_life(ContactLife& life, bool was_touching, const ContactKinematics& k,
                         const ContactForce& cf, double time, double max_duration, Emit&& emit) {
  if (!was_touching) start_life(life, k, time);
  life.max_overlap = std::max(life.max_overlap, float(k.overlap));
  life.normal_dissipated += cf.normal_dissipated;
  life.shear_dissipated += cf.shear_dissipated;
  if (time - life.start_time >= max_duration) {
    emit(life, true);
    start_life(life, k, time);
  }
}

// The same for a pair contact's two parts: the same operations on the same fields; LifeStart
// is read only where a split can happen (a finite max_duration: t - t_start >= inf never holds).
template <class Emit>
inline void advance_life(LifeSums& sums, LifeStart& start, bool was_touching,
                         const ContactKinematics& k, const ContactForce& cf, double time,
                         double max_duration, Emit&& emit) {
  if (!was_touching) start_life(sums, start, k, time);
  sums.max_overlap = std::max(sums.max_overlap, float(k.overlap));
  sums.normal_dissipated += cf.normal_dissipated;
  sums.shear_dissipated += cf.shear_dissipated;
  if (max_duration < std::numeric_limits<double>::infinity() &&
      time - start.start_time >= max_duration) {
    emit(sums, start, true);
    start_life(sums, start, k, time);
  }
}

// The law of a table row: a single-law table's parameters, or, in a PairLawTable, the row's
// law id and its parameters. `body(std::type_identity<Law>{}, params)` is called with the law's
// type, so each law's code is inlined behind one switch (no virtual call per contact); for a
// single-law table there is no switch, and the body is the loop body.
template <class Table, class Body>
__attribute__((always_inline)) inline void with_law(const Table& table, int a, int b,
                                                    bool one_material, Body&& body) {
  if constexpr (std::is_same_v<Table, PairLawTable>) {
    const PairLaw& row = one_material ? table.pair[0] : table.at(a, b);
    switch (row.law) {
      case LawId::kLammpsHertzHistory:
        body(std::type_identity<LammpsHertzHistory>{}, row.lammps_hertz_history);
        break;
      case LawId::kHertzMindlin:
        body(std::type_identity<HertzMindlin>{}, row.hertz_mindlin);
        break;
      case LawId::kLinear:
        body(std::type_identity<LinearSpringDashpot>{}, row.linear);
        break;
    }
  } else {
    body(std::type_identity<typename Table::Law>{}, one_material ? table.pair[0] : table.at(a, b));
  }
}

// `Table`: a LawTable<Law> (one law for every pair) or a PairLawTable (a law per pair).
// kEnergy: the energy account's per-particle terms (c.energy); kLedger: the contacts' lives.
// Either needs the law's per-contact energy terms.
template <class Table, bool kOneMaterial, bool kEnergy, bool kLedger, bool kSerial>
void pair_pass(const PassContext& c, const Table& table, std::size_t begin, std::size_t end,
               ContactOut& out, std::vector<CollisionRecord>* records) {
  constexpr bool kTerms = kEnergy || kLedger;  // the law's per-contact energy terms
  Particles& p = *c.particles;
  NeighborList& nl = *c.list;
  const Vec3* x = p.position.data();
  const Vec3* v = p.velocity.data();
  const Vec3* w = p.angular_velocity.data();
  const double* radius = p.radius.data();
  const double* mass = p.mass.data();
  const int32_t* material = p.material.data();
  Vec3* f = p.force.data();
  Vec3* tq = p.torque.data();
  const uint32_t* offset = nl.offset.data();
  const uint32_t* neighbor = nl.neighbor.data();
  const uint8_t* image = nl.image.data();
  uint32_t* contact = nl.contact.data();
  Vec3* shear = nl.contact_shear.data();
  LifeSums* sums = nl.contact_sums.data();
  LifeStart* starts = nl.contact_start.data();
  const uint8_t* excluded = nl.excluded.empty() ? nullptr : nl.excluded.data();
  const auto& shifts = nl.shifts();
  for (std::size_t i = begin; i < end; ++i) {
    const Vec3 xi = x[i], vi = v[i], wi = w[i];
    const double ri = radius[i], mi = mass[i];
    Vec3 fi{}, ti{};
    double e_normal = 0, e_shear = 0, e_elastic = 0;
    for (uint32_t s = offset[i]; s < offset[i + 1]; ++s) {
      const uint32_t j = neighbor[s];
      Vec3 xj = x[j];
      if (image[s] != NeighborList::kNoShift) xj = xj + shifts[image[s]];
      const Vec3 del = xi - xj;
      const double rsq = norm2(del);
      const double rj = radius[j];
      const double radsum = ri + rj;
      // An excluded pair does not interact; one that was touching when it became excluded ends
      // its contact there (so that the gather pass never reads it).
      const uint32_t cid = contact[s];
      if (rsq >= radsum * radsum || (excluded && excluded[s])) {
        if (cid != NeighborList::kNoContact) {
          if constexpr (kLedger) {
            records->push_back(
                make_record(p, i, p.id[j], p.group[j], sums[cid], starts[cid], c.time, false));
          }
          contact[s] = NeighborList::kNoContact;
          out.starts->ended.push_back(cid);
        }
        continue;
      }
      ContactKinematics k;
      k.del = del;
      k.r = std::sqrt(rsq);
      k.rinv = 1.0 / k.r;
      k.rsqinv = k.rinv * k.rinv;
      k.overlap = radsum - k.r;
      k.r_eff = ri * rj / radsum;
      const double mj = mass[j];
      k.m_eff = mi * mj / (mi + mj);
      k.v_rel = vi - v[j];
      const Vec3 wj = w[j];
      // The pair's law applied. One body for a single-law table and for each case of a
      // PairLawTable's switch (with_law); always inlined, so each law's code is the loop body.
      auto body = [&]<class Law>(std::type_identity<Law>, const typename Law::Params& params)
          __attribute__((always_inline)) {
        double ai, aj;
        if constexpr (Law::kArms == Arms::kRadius) {
          ai = ri;
          aj = rj;
          k.w_arm = Vec3{(ri * wi.x + rj * wj.x) * k.rinv, (ri * wi.y + rj * wj.y) * k.rinv,
                         (ri * wi.z + rj * wj.z) * k.rinv};
        } else {
          ai = k.r * ri / radsum;
          aj = k.r * rj / radsum;
          k.w_arm = (1.0 / radsum) * (ri * wi + rj * wj);
        }
        if constexpr (Law::kRolling) k.w_rel = wi - wj;
        const bool was_touching = cid != NeighborList::kNoContact;
        Vec3 spring = was_touching ? shear[cid] : Vec3{};
        const ContactForce cf = Law::template compute<kTerms>(params, k, spring, c.update, c.dt);
        uint32_t put_at = cid;
        if (was_touching) {
          shear[cid] = spring;
        } else {
          put_at = out.start(s, spring);
          contact[s] = put_at;
        }
        fi += cf.force;
        Vec3 tj = aj * cf.tor;
        if constexpr (Law::kRolling) {
          ti -= ai * cf.tor - cf.rolling;
          tj = tj + cf.rolling;
        } else {
          ti -= ai * cf.tor;
        }
        if constexpr (kSerial) {
          f[j] -= cf.force;
          tq[j] -= tj;
        } else {
          out.to_j(s, j, cf.force, tj, f, tq);
        }
        if constexpr (kEnergy) {
          e_normal += cf.normal_dissipated;
          e_shear += cf.shear_dissipated;
          e_elastic += cf.elastic_energy;
        }
        if constexpr (kLedger) {
          if (!was_touching) {
            out.starts->life_sums.emplace_back();
            out.starts->life_start.emplace_back();
          }
          advance_life(was_touching ? sums[cid] : out.starts->life_sums.back(),
                       was_touching ? starts[cid] : out.starts->life_start.back(), was_touching, k,
                       cf, c.time, c.max_duration,
                       [&](const LifeSums& h, const LifeStart& st, bool continued) {
                         records->push_back(
                             make_record(p, i, p.id[j], p.group[j], h, st, c.time, continued));
                       });
        }
      };
      with_law(table, material[i], material[j], kOneMaterial, body);
    }
    if constexpr (kSerial) {
      f[i] += fi;
      tq[i] += ti;
    } else {
      out.own(i, fi, ti, mi, c.gravity, f, tq);
    }
    if constexpr (kEnergy) {
      c.energy[3 * i] = e_normal;
      c.energy[3 * i + 1] = e_shear;
      c.energy[3 * i + 2] = e_elastic;
    }
  }
}

// Second pass of the parallel form over thread `thread`'s gathered particles, fused with
// gravity; pairs of j come from this thread or from earlier ones. `data`: the pass-1 outputs
// of the gathered slots, found from j's reverse slots through NeighborList::gathered_output.
inline void gather_pass(Particles& p, const NeighborList& nl, const Vec3* data, int thread,
                        Vec3 gravity) {
  Vec3* f = p.force.data();
  Vec3* tq = p.torque.data();
  const uint32_t* gathered = nl.gathered_particles().data();
  const uint32_t* output = nl.gathered_output().data();
  const uint32_t* output_begin = nl.gathered_output_begin().data();
  for (std::size_t g = nl.gathered_begin()[thread]; g < nl.gathered_begin()[thread + 1]; ++g) {
    const uint32_t j = gathered[g];
    Vec3 acc_f{}, acc_t{};
    const uint32_t* q = output + output_begin[g];
    for (uint32_t r = nl.reverse_offset[j]; r < nl.reverse_offset[j + 1]; ++r, ++q) {
      if (nl.contact[nl.reverse_slot[r]] == NeighborList::kNoContact) continue;
      const Vec3* b = data + 2 * std::size_t(*q);
      acc_f -= b[0];
      acc_t -= b[1];
    }
    f[j] = acc_f + f[j];
    tq[j] = acc_t + tq[j];
    f[j] += p.mass[j] * gravity;
  }
}

struct WallPassContext {
  PassContext base;
  const Wall* wall = nullptr;
  const Pose* pose = nullptr;
  bool moving = false;
  uint8_t* touch = nullptr;
  Vec3* shear = nullptr;
  ContactLife* life = nullptr;
  int64_t wall_index = 0;
};

template <class Table, bool kOneMaterial, bool kEnergy, bool kLedger, class Geometry>
void wall_pass(const WallPassContext& c, const Table& table, const Geometry& geometry,
               std::size_t begin, std::size_t end, WallLoad& load,
               std::vector<CollisionRecord>* records) {
  constexpr bool kTerms = kEnergy || kLedger;  // the law's per-contact energy terms
  Particles& p = *c.base.particles;
  const Pose& pose = *c.pose;
  // The wall's core (walls.h) in the world frame, once per pass: most of a mill charge is far
  // from the shell and its lifters, and is skipped without the body-frame transform.
  const WallCore core = wall_core(geometry);
  const Vec3 core_point = c.moving ? pose.to_world(core.point) : core.point;
  const Vec3 core_axis = c.moving ? pose.direction_to_world(core.axis) : core.axis;
  // A plane's reach instead (a bowl's bottom and lid: most of a planetary charge lies on the
  // shell, away from both), in the world frame too (plane_reach, walls.h).
  constexpr bool kPlane = std::is_same_v<Geometry, PlaneWall>;
  PlaneReach reach;
  if constexpr (kPlane) reach = plane_reach(geometry, pose, c.moving);
  const bool use_core = (kPlane || core.radius > 0.0) && c.wall->skip_core;
  // One particle's full test and contact.
  auto one = [&](std::size_t i) __attribute__((always_inline)) {
    const Vec3 xi = p.position[i];
    const double ri = p.radius[i];
    const auto hit = geometry.contact(c.moving ? pose.to_body(xi) : xi, ri);
    auto apart = [&] {
      if (c.touch[i]) {
        if constexpr (kLedger) {
          records->push_back(
              make_record(p, i, -1 - c.wall_index, c.wall->group, c.life[i], c.base.time, false));
        }
        c.touch[i] = 0;
        c.shear[i] = Vec3{};
      }
    };
    if (!hit) {
      apart();
      return;
    }
    const Vec3 point = c.moving ? pose.to_world(hit->point) : hit->point;
    ContactKinematics k;
    k.del = xi - point;
    const double rsq = norm2(k.del);
    k.r = std::sqrt(rsq);
    k.rinv = 1.0 / k.r;
    k.rsqinv = 1.0 / rsq;
    k.overlap = ri - k.r;
    // The geometry tests the body frame, the law gets the world frame: where a moving wall's
    // contact ends, the two roundings can disagree on the sign of an overlap of ~1e-17 m, and a
    // Hertz law's sqrt(R* δ) of a negative δ is NaN (a 1-2 mm P6 feed met one in 1.7e6 steps).
    if (!(k.overlap > 0.0)) {
      apart();
      return;
    }
    k.r_eff = hit->r_eff;
    k.m_eff = p.mass[i];
    const Vec3 v_wall = c.moving ? pose.velocity_at(point) : Vec3{};
    k.v_rel = p.velocity[i] - v_wall;
    const Vec3 wi = p.angular_velocity[i];
    // One body for a single-law table and each case of a PairLawTable (as in pair_pass).
    auto body = [&]<class Law>(std::type_identity<Law>, const typename Law::Params& params)
        __attribute__((always_inline)) {
      double ai;
      if constexpr (Law::kArms == Arms::kRadius) {
        ai = ri;
        k.w_arm = Vec3{ri * wi.x * k.rinv, ri * wi.y * k.rinv, ri * wi.z * k.rinv};
      } else {
        ai = k.r;
        k.w_arm = wi;
      }
      if constexpr (Law::kRolling) k.w_rel = wi - pose.angular_velocity;
      const bool was_touching = c.touch[i];
      const ContactForce cf =
          Law::template compute<kTerms>(params, k, c.shear[i], c.base.update, c.base.dt);
      c.touch[i] = 1;
      p.force[i] += cf.force;
      if constexpr (Law::kRolling) {
        p.torque[i] -= ai * cf.tor - cf.rolling;
      } else {
        p.torque[i] -= ai * cf.tor;
      }
      load.force -= cf.force;
      load.torque -= cross(point - pose.origin, cf.force);
      load.power += dot(cf.force, v_wall);
      if constexpr (Law::kRolling) {
        // The rolling couple acts on the wall too: the wall's drive does its work at the wall's
        // spin (without it a turning wall's power misses what rolling resistance dissipates).
        load.torque -= cf.rolling;
        load.power += dot(cf.rolling, pose.angular_velocity);
      }
      if constexpr (kEnergy) {
        c.base.energy[3 * i] += cf.normal_dissipated;
        c.base.energy[3 * i + 1] += cf.shear_dissipated;
        c.base.energy[3 * i + 2] += cf.elastic_energy;
      }
      if constexpr (kLedger) {
        advance_life(c.life[i], was_touching, k, cf, c.base.time, c.base.max_duration,
                     [&](const ContactLife& life, bool continued) {
                       records->push_back(make_record(p, i, -1 - c.wall_index, c.wall->group, life,
                                                      c.base.time, continued));
                     });
      }
    };
    with_law(table, p.material[i], c.wall->material, kOneMaterial, body);
  };
  if (!use_core) {
    for (std::size_t i = begin; i < end; ++i) one(i);
    return;
  }
  // In chunks: a branch-free sweep lists the particles the wall can reach and those it touched
  // last step (whose contact ends now), then the full test runs for those only, in ascending
  // order as without the sweep (so the loads and records are summed and written in the same
  // order, and every result is bitwise the same).
  constexpr std::size_t kChunk = 256;
  uint32_t near[kChunk];
  const Vec3* x = p.position.data();
  const double* radius = p.radius.data();
  for (std::size_t first = begin; first < end; first += kChunk) {
    const std::size_t last = std::min(end, first + kChunk);
    std::size_t n_near = 0;
    for (std::size_t i = first; i < last; ++i) {
      bool out;
      if constexpr (kPlane) {
        out = beyond_reach(reach, x[i], radius[i]);
      } else {
        const Vec3 w = x[i] - core_point;
        out = outside_reach(core, norm2(w - dot(w, core_axis) * core_axis), radius[i]);
      }
      const bool keep = !out | (c.touch[i] != 0);
      near[n_near] = uint32_t(i - first);
      n_near += keep;
    }
    for (std::size_t k = 0; k < n_near; ++k) one(first + near[k]);
  }
}

}  // namespace clinker::dem::internal
