#include "fracture/nip.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "core/error.h"
#include "fracture/element_contacts.h"

namespace clinker::fracture {
namespace {

// The two planes as one force contributor with a piecewise motion of our own (the engine's
// walls move at a constant velocity; these must turn round when the target work is reached).
class Platens : public dem::ForceContributor {
 public:
  Platens(double z_lo, double z_hi, double speed, double target, double min_distance,
          std::array<double, 2> e_star, std::array<double, 2> g_star, double gamma_n,
          double friction)
      : lo0_(z_lo),
        hi0_(z_hi),
        speed_(speed),
        target_(target),
        min_distance_(min_distance),
        e_star_(e_star),
        g_star_(g_star),
        gamma_n_(gamma_n),
        friction_(friction) {}

  void add_forces(dem::Simulation& sim) override {
    const double t = sim.time();
    const double half = 0.5 * speed_;
    // Positions at t: closing from (lo0, hi0) until turn_, then opening.
    double lo, hi, v_lo;
    if (closing_) {
      lo = lo0_ + half * t, hi = hi0_ - half * t, v_lo = half;
    } else {
      const double lo_t = lo0_ + half * turn_, hi_t = hi0_ - half * turn_;
      lo = lo_t - half * (t - turn_), hi = hi_t + half * (t - turn_), v_lo = -half;
    }
    const double v_hi = -v_lo;
    dem::Particles& p = sim.particles();
    const double dt = sim.options().dt;
    if (friction_ > 0 && xi_lo_.size() != p.size()) {
      xi_lo_.assign(p.size(), dem::Vec3{});
      xi_hi_.assign(p.size(), dem::Vec3{});
    }
    double power = 0, damping = 0, stored = 0, stored_t = 0, friction_power = 0;
    int touching = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = p.radius[i], z = p.position[i].z;
      const int m = p.material[i] == 1 ? 1 : 0;
      const double k = 4.0 / 3.0 * e_star_[m] * std::sqrt(r);
      const double d_lo = r - (z - lo);
      if (d_lo > 0) {
        const double vn = v_lo - p.velocity[i].z;  // approach speed, > 0 closing
        const double f = std::max(0.0, k * d_lo * std::sqrt(d_lo) + gamma_n_ * vn);
        p.force[i].z += f;
        power += f * v_lo;
        damping += std::max(0.0, f - k * d_lo * std::sqrt(d_lo)) * vn;
        stored += 0.4 * k * d_lo * d_lo * std::sqrt(d_lo);
        ++touching;
        if (friction_ > 0) {
          tangential(p, i, -r, d_lo, f, g_star_[m], dt, xi_lo_[i], &stored_t, &friction_power);
        }
      } else if (friction_ > 0) {
        xi_lo_[i] = {};
      }
      const double d_hi = r - (hi - z);
      if (d_hi > 0) {
        const double vn = p.velocity[i].z - v_hi;
        const double f = std::max(0.0, k * d_hi * std::sqrt(d_hi) + gamma_n_ * vn);
        p.force[i].z -= f;
        power += -f * v_hi;
        damping += std::max(0.0, f - k * d_hi * std::sqrt(d_hi)) * vn;
        stored += 0.4 * k * d_hi * d_hi * std::sqrt(d_hi);
        ++touching;
        if (friction_ > 0) {
          tangential(p, i, r, d_hi, f, g_star_[m], dt, xi_hi_[i], &stored_t, &friction_power);
        }
      } else if (friction_ > 0) {
        xi_hi_[i] = {};
      }
    }
    if (evaluated_) {
      work_ += power * dt;
      dissipated_ += damping * dt;
      // What the friction forces took from the elements and did not store in the springs.
      shear_dissipated_ += -friction_power * dt - (stored_t - stored_t_);
    }
    evaluated_ = true;
    stored_ = stored + stored_t;
    stored_t_ = stored_t;
    touching_ = touching;
    gap_ = hi - lo;
    if (closing_ && (work_ >= target_ || hi - lo <= min_distance_)) {
      closing_ = false;
      turn_ = t;
      reached_ = work_ >= target_;
      work_at_turn_ = work_;
    }
  }
  double stored_energy(const dem::Simulation&) const override { return stored_; }
  void particles_reordered(const std::vector<uint32_t>& order) override {
    if (xi_lo_.empty()) return;
    std::vector<dem::Vec3> lo(order.size()), hi(order.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      lo[k] = xi_lo_[order[k]], hi[k] = xi_hi_[order[k]];
    xi_lo_ = std::move(lo), xi_hi_ = std::move(hi);
  }

  double work() const { return work_; }
  double dissipated() const { return dissipated_; }
  double shear_dissipated() const { return shear_dissipated_; }
  bool closing() const { return closing_; }
  bool reached() const { return reached_; }
  int touching() const { return touching_; }
  double turn_time() const { return turn_; }
  double work_at_turn() const { return work_at_turn_; }
  double gap() const { return gap_; }

 private:
  // Friction of element i on a plane whose contact point sits at height arm (−r below the
  // centre for the lower plane, +r above for the upper one): a Mindlin tangential spring
  // k_t = 8 G* a, a = sqrt(r δ) (a sphere on a plane), on the slip ξ of the contact point since
  // the contact began (the planes do not move sideways), capped by Coulomb's μ F_n with ξ reset
  // to the cap (Cundall & Strack). No tangential damper: Table A2's γ_t = 1e-8 N s/m is
  // negligible beside the friction.
  void tangential(dem::Particles& p, std::size_t i, double arm, double delta, double fn,
                  double g_star, double dt, dem::Vec3& xi, double* stored, double* power) const {
    const dem::Vec3 lever{0, 0, arm};
    dem::Vec3 vt = p.velocity[i] + dem::cross(p.angular_velocity[i], lever);
    vt.z = 0;
    const double kt = 8 * g_star * std::sqrt(p.radius[i] * delta);
    xi = xi + dt * vt;
    dem::Vec3 ft = -kt * xi;
    const double cap = friction_ * fn, f = std::sqrt(dem::norm2(ft));
    if (f > cap) {
      ft = (cap / f) * ft;
      xi = (-1.0 / kt) * ft;
    }
    p.force[i] += ft;
    p.torque[i] += dem::cross(lever, ft);
    *stored += 0.5 * kt * dem::norm2(xi);
    *power += ft.x * vt.x + ft.y * vt.y;
  }

  double lo0_, hi0_, speed_, target_, min_distance_;
  std::array<double, 2> e_star_, g_star_;
  double gamma_n_, friction_;
  bool closing_ = true, reached_ = false, evaluated_ = false;
  double turn_ = 0, work_ = 0, work_at_turn_ = 0, dissipated_ = 0, stored_ = 0, gap_ = 0;
  double shear_dissipated_ = 0, stored_t_ = 0;
  std::vector<dem::Vec3> xi_lo_, xi_hi_;  // per element: slip of its contact on each plane
  int touching_ = 0;
};

void check(bool ok, const std::string& what) {
  if (!ok) throw ConfigError("nip loading: " + what);
}

// The simulation of a nip: elements at rest, their contacts, the beams and the two planes.
struct NipSystem {
  std::unique_ptr<dem::Simulation> sim;
  std::shared_ptr<BondedBeams> beams;
  std::shared_ptr<Platens> platens;
  double mass = 0;
};

NipSystem make_nip_system(const Sample& s, const NipOptions& options) {
  const ImpactOptions& o = options.base;
  const std::size_t n = s.element_count();
  double mass = 0, r_max = 0;
  dem::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  double zlo = 1e300, zhi = -1e300;
  for (std::size_t e = 0; e < n; ++e) {
    mass += s.mass[e];
    r_max = std::max(r_max, s.radius[e]);
    zlo = std::min(zlo, s.z[e] - s.radius[e]);
    zhi = std::max(zhi, s.z[e] + s.radius[e]);
    lo = {std::min(lo.x, s.x[e]), std::min(lo.y, s.y[e]), std::min(lo.z, s.z[e])};
    hi = {std::max(hi.x, s.x[e]), std::max(hi.y, s.y[e]), std::max(hi.z, s.z[e])};
  }
  const double height = zhi - zlo;
  const double size = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}) + 2 * r_max;
  dem::Domain domain;
  domain.lo = {lo.x - size, lo.y - size, zlo - 2 * r_max - o.gap};
  domain.hi = {hi.x + size, hi.y + size, zhi + 2 * r_max + o.gap};

  const ElementElastic crystal = element_elastic(s, BeamTag::kIntraCrystal);
  const ElementElastic glass = element_elastic(s, BeamTag::kAmorphous);
  const ElementElastic steel{o.target_youngs_modulus, o.target_poisson_ratio};
  const auto table = element_contact_table(s, {}, o.friction, o.gamma_n, o.gamma_t);
  dem::SimulationOptions so;
  so.dt = o.dt;
  so.skin = o.skin;
  so.threads = o.threads;
  so.track_energy = o.track_energy;
  so.integrate_orientation = true;
  NipSystem ns;
  ns.mass = mass;
  ns.sim = std::make_unique<dem::Simulation>(domain, table, so);
  dem::Simulation& sim = *ns.sim;
  const std::vector<uint32_t> particle_of_element = add_elements(sim, s);
  ns.beams = std::make_shared<BondedBeams>(s, particle_of_element, o.bonded);
  sim.add_contributor(ns.beams);
  auto hertz = [&](ElementElastic a) {
    return element_hertz(a, steel, o.friction, o.gamma_n, o.gamma_t);
  };
  ns.platens = std::make_shared<Platens>(
      zlo - o.gap, zhi + o.gap, options.speed, o.energy, options.min_gap * height,
      std::array<double, 2>{hertz(crystal).e_star, hertz(glass).e_star},
      std::array<double, 2>{hertz(crystal).g_star, hertz(glass).g_star}, o.gamma_n,
      options.platen_friction);
  sim.add_contributor(ns.platens);
  return ns;
}

}  // namespace

ImpactResult run_nip(const Sample& s, const NipOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const ImpactOptions& o = options.base;
  check(s.element_count() > 0 && s.beam_count() > 0, "the sample has no elements or no beams");
  check(o.energy > 0, fmt::format("target energy = {} J: must be > 0", o.energy));
  check(options.speed > 0, fmt::format("speed = {} m/s: must be > 0", options.speed));
  check(options.platen_friction >= 0,
        fmt::format("platen_friction = {}: must be >= 0", options.platen_friction));
  check(options.min_gap > 0 && options.min_gap < 1,
        fmt::format("min_gap = {}: must be in (0, 1)", options.min_gap));
  check(o.dt > 0 && o.time_limit > 0, "dt and time_limit must be > 0");
  NipSystem ns = make_nip_system(s, options);
  dem::Simulation& sim = *ns.sim;
  const std::shared_ptr<BondedBeams>& beams = ns.beams;
  const std::shared_ptr<Platens>& platens = ns.platens;
  const double mass = ns.mass;
  ImpactResult r;
  r.mass = mass;
  r.velocity = options.speed;
  const int64_t check_steps = std::max<int64_t>(1, std::llround(o.check_interval / o.dt));
  const int64_t max_steps = std::max<int64_t>(1, std::llround(o.time_limit / o.dt));
  double last_break_time = 0;
  std::size_t broken_seen = 0;
  r.stop_reason = "time limit";
  while (sim.step_count() < max_steps) {
    sim.run(std::min(check_steps, max_steps - sim.step_count()));
    if (beams->broken().size() != broken_seen) {
      broken_seen = beams->broken().size();
      last_break_time = beams->broken().back().time;
    }
    if (o.progress) o.progress(sim.time(), broken_seen);
    if (!platens->closing() && platens->touching() == 0 &&
        sim.time() - last_break_time >= o.quiet_time) {
      r.stop_reason = fmt::format(
          "released: the planes turned at {:.4g} us with {:.4g} J done ({}), no element "
          "touches them, no beam broken for {:.3g} s",
          platens->turn_time() * 1e6, platens->work_at_turn(),
          platens->reached() ? "target work reached" : "closest gap reached before the target",
          o.quiet_time);
      break;
    }
  }
  if (platens->closing()) r.stop_reason = "time limit while closing: target work not reached";
  r.energy = platens->work();
  r.duration = sim.time();
  r.steps = sim.step_count();
  record_final_state(sim, s, *beams, r);
  EnergyLedger& l = r.ledger;
  l.impact = platens->work();
  if (o.track_energy) {
    const dem::EnergyAccount& a = sim.energy();
    l.contact_elastic = a.elastic - beams->stored_energy(sim);
    l.normal_dissipated = a.normal_dissipated + platens->dissipated();
    l.shear_dissipated = a.shear_dissipated + platens->shear_dissipated();
  }
  r.beam_seconds = beams->seconds();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

double nip_time_step(const Sample& s, NipOptions options, double fraction) {
  check(fraction > 0 && fraction <= 0.2,
        fmt::format("time-step fraction = {}: must be in (0, 0.2] (the DEM stability rule)",
                    fraction));
  check(s.element_count() > 0 && s.beam_count() > 0, "the sample has no elements or no beams");
  options.base.dt = 1e-12;  // any step: the periods do not depend on it
  const NipSystem ns = make_nip_system(s, options);
  return fraction * ns.sim->smallest_period();
}

}  // namespace clinker::fracture
