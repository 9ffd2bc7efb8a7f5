#include "fracture/impact.h"

#include <fmt/format.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "fracture/element_contacts.h"

namespace clinker::fracture {
namespace {

void check(bool ok, const std::string& what) {
  if (!ok) throw ConfigError("fragment impact: " + what);
}

}  // namespace

double EnergyLedger::relative_error() const {
  const double out = kinetic + beam_elastic + contact_elastic + normal_dissipated +
                     shear_dissipated + broken_beams;
  return (impact + wall_work - out) / impact;
}

ImpactSetup make_impact_simulation(const Sample& s, const ImpactOptions& o) {
  check(s.element_count() > 0 && s.beam_count() > 0, "the sample has no elements or no beams");
  check(o.velocity > 0 || o.energy > 0, "give an impact energy > 0 or a velocity > 0");
  check(o.dt > 0, fmt::format("dt = {} s: must be > 0", o.dt));
  check(o.time_limit > 0, fmt::format("time_limit = {} s: must be > 0", o.time_limit));
  check(o.quiet_time >= 0, fmt::format("quiet_time = {} s: must be >= 0", o.quiet_time));
  check(o.friction >= 0, fmt::format("friction = {}: must be >= 0", o.friction));

  ImpactSetup r;
  const std::size_t n = s.element_count();
  for (double m : s.mass) r.mass += m;
  r.velocity = o.velocity > 0 ? o.velocity : std::sqrt(2 * o.energy / r.mass);

  // Geometry: the target plane z = z0 below the sample, normal +z.
  double zlo = 1e300, r_max = 0;
  dem::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t e = 0; e < n; ++e) {
    zlo = std::min(zlo, s.z[e] - s.radius[e]);
    r_max = std::max(r_max, s.radius[e]);
    lo = {std::min(lo.x, s.x[e]), std::min(lo.y, s.y[e]), std::min(lo.z, s.z[e])};
    hi = {std::max(hi.x, s.x[e]), std::max(hi.y, s.y[e]), std::max(hi.z, s.z[e])};
  }
  r.target_z = zlo - o.gap;
  const double size = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}) + 2 * r_max;
  dem::Domain domain;
  domain.lo = {lo.x - size, lo.y - size, r.target_z - 2 * r_max};
  domain.hi = {hi.x + size, hi.y + size, hi.z + size};

  const ElementElastic steel[1] = {{o.target_youngs_modulus, o.target_poisson_ratio}};
  const auto table = element_contact_table(s, steel, o.friction, o.gamma_n, o.gamma_t);

  dem::SimulationOptions so;
  so.dt = o.dt;
  so.skin = o.skin;
  so.threads = o.threads;
  so.track_energy = o.track_energy;
  so.integrate_orientation = true;
  r.sim = std::make_unique<dem::Simulation>(domain, table, so);
  dem::Simulation& sim = *r.sim;
  const std::vector<uint32_t> particle_of_element = add_elements(sim, s, {0, 0, -r.velocity});
  dem::Wall target;
  target.name = "target";
  target.geometry = dem::PlaneWall{{0, 0, r.target_z}, {0, 0, 1}, 0};
  target.material = 2;
  sim.add_wall(target);
  r.beams = std::make_shared<BondedBeams>(s, particle_of_element, o.bonded);
  sim.add_contributor(r.beams);
  return r;
}

double impact_time_step(const Sample& s, ImpactOptions o, double fraction) {
  check(fraction > 0 && fraction <= 0.2,
        fmt::format("time-step fraction = {}: must be in (0, 0.2] (the DEM stability rule)",
                    fraction));
  o.dt = 1e-12;  // any step: the periods do not depend on it
  const ImpactSetup setup = make_impact_simulation(s, o);
  return fraction * setup.sim->smallest_period();
}

void record_final_state(const dem::Simulation& sim, const Sample& s, const BondedBeams& beams,
                        ImpactResult& r) {
  const dem::Particles& p = sim.particles();
  const std::size_t n = s.element_count();
  r.x.resize(n);
  r.y.resize(n);
  r.z.resize(n);
  r.vx.resize(n);
  r.vy.resize(n);
  r.vz.resize(n);
  for (std::size_t e = 0; e < n; ++e) {
    const int64_t k = sim.index_of(int64_t(e));
    r.x[e] = p.position[k].x;
    r.y[e] = p.position[k].y;
    r.z[e] = p.position[k].z;
    r.vx[e] = p.velocity[k].x;
    r.vy[e] = p.velocity[k].y;
    r.vz[e] = p.velocity[k].z;
  }
  r.intact = beams.intact();
  r.broken = beams.broken();
  for (const BrokenBeam& b : r.broken) {
    ++r.broken_by_tag[s.beam_tag[b.beam]];
    ++r.broken_by_mode[b.mode == BreakMode::kStretching ? 0 : 1];
  }
  r.fragments = find_fragments(s.mass, s.beam_i, s.beam_j, r.intact);
  EnergyLedger& l = r.ledger;
  l.kinetic = p.kinetic_energy();
  l.beam_elastic = beams.elastic_energy(sim);
  l.broken_beams = beams.broken_energy();
  // The fragments' own kinetic energy, ½ Σ M_f v_cm,f²: what is left to fly apart.
  std::vector<dem::Vec3> fm(r.fragments.count());
  for (std::size_t e = 0; e < n; ++e) {
    fm[r.fragments.fragment[e]] += s.mass[e] * dem::Vec3{r.vx[e], r.vy[e], r.vz[e]};
  }
  for (std::size_t f = 0; f < fm.size(); ++f) {
    l.fragment_kinetic += 0.5 * dem::norm2(fm[f]) / r.fragments.mass[f];
  }
}

ImpactResult run_impact(const Sample& s, const ImpactOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ImpactSetup setup = make_impact_simulation(s, o);
  dem::Simulation& sim = *setup.sim;
  BondedBeams* beams = setup.beams.get();
  ImpactResult r;
  r.mass = setup.mass;
  r.velocity = setup.velocity;
  r.energy = 0.5 * r.mass * r.velocity * r.velocity;
  r.target_z = setup.target_z;
  const int64_t check_steps = std::max<int64_t>(1, std::llround(o.check_interval / o.dt));
  const int64_t max_steps = std::max<int64_t>(1, std::llround(o.time_limit / o.dt));
  const dem::CheckpointSchedule& ck = o.checkpoint;
  sim.set_checkpoint_identity(ck.identity);
  if (!ck.restart.empty()) {
    sim.read_checkpoint(ck.restart);
    r.restarted_from_step = sim.step_count();
  }
  // The stop criterion is looked at every `check_steps` steps (and at the limit), whatever the
  // checkpoints, so that a restarted run stops where the uninterrupted one does. The time of the
  // last break is that of the last broken beam: at a check it is what the uninterrupted loop
  // has seen.
  std::size_t broken_seen = beams->broken().size();
  double last_break_time = broken_seen > 0 ? beams->broken().back().time : 0.0;
  r.stop_reason = "time limit";
  while (sim.step_count() < max_steps) {
    const int64_t step = sim.step_count();
    const int64_t chunk =
        ck.steps_to_next(step, std::min(check_steps - step % check_steps, max_steps - step));
    sim.run(chunk);
    const int64_t now = sim.step_count();
    if (now % check_steps == 0 || now >= max_steps) {
      if (beams->broken().size() != broken_seen) {
        broken_seen = beams->broken().size();
        last_break_time = beams->broken().back().time;
      }
      if (o.progress) o.progress(sim.time(), broken_seen);
      const bool receding = sim.particles().momentum().z >= 0;
      // The target no longer pushes: the contacts hold less than 1e-3 of the impact energy
      // (or, without the energy account, the target carries no load).
      const bool released = o.track_energy
                                ? sim.energy().elastic - beams->stored_energy(sim) < 1e-3 * r.energy
                                : dem::norm2(sim.wall_load(0).force) == 0.0;
      if (receding && released && sim.time() - last_break_time >= o.quiet_time) {
        r.stop_reason = fmt::format(
            "separated: centre of mass receding from the target, contact energy below 1e-3 of "
            "the impact energy, no beam broken for {:.3g} s",
            o.quiet_time);
        break;
      }
    }
    // After the check, so that a checkpoint at a check step says the run went on from there.
    if (ck.due(now) && now < max_steps) {
      sim.write_checkpoint(ck.path);
      if (ck.written) ck.written(ck.path);
    }
  }
  r.duration = sim.time();
  r.steps = sim.step_count();

  record_final_state(sim, s, *beams, r);
  EnergyLedger& l = r.ledger;
  l.impact = r.energy;
  if (o.track_energy) {
    const dem::EnergyAccount& a = sim.energy();
    l.contact_elastic = a.elastic - beams->stored_energy(sim);
    l.normal_dissipated = a.normal_dissipated;
    l.shear_dissipated = a.shear_dissipated;
    l.wall_work = a.wall_work;
  }
  r.beam_seconds = beams->seconds();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void release_freed_memory_promptly() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 1 << 20);  // fixed: also turns off the dynamic raise
  mallopt(M_TRIM_THRESHOLD, 4 << 20);
#endif
}

std::vector<double> equivalent_diameters(const Fragments& f, double density) {
  std::vector<double> d(f.count());
  for (std::size_t k = 0; k < f.count(); ++k) {
    d[k] = std::cbrt(6 * f.mass[k] / (std::numbers::pi * density));
  }
  return d;
}

double t10(const Fragments& f, double density, double sample_diameter) {
  return tn(f.mass, density, sample_diameter, 10);
}

double tn(std::span<const double> fragment_mass, double density, double sample_diameter, double n) {
  const double cut = sample_diameter / n;
  double fine = 0, total = 0;
  for (double m : fragment_mass) {
    total += m;
    if (std::cbrt(6 * m / (std::numbers::pi * density)) < cut) fine += m;
  }
  return total > 0 ? 100 * fine / total : 0.0;
}

}  // namespace clinker::fracture
