// Many-step physics tests: friction on an incline and on a plane, conservation laws, a rotating
// cylinder, periodic boundaries, energy over a long dense run. Each tolerance states its reason.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "dem/rng.h"
#include "dem/simulation.h"
#include "dem/test_util.h"

namespace clinker::dem {
namespace {

using namespace testing;

// The friction tests' options: 1 µs steps and a skin of a tenth of the radius, under the
// given gravity.
SimulationOptions single_sphere_options(Vec3 gravity) {
  SimulationOptions o;
  o.dt = 1e-6;
  o.skin = 0.1 * kRadius;
  o.gravity = gravity;
  return o;
}

struct Incline {
  double acceleration, slip_speed;
};

// A sphere on the plane z = 0 with gravity tilted by θ: returns its mean acceleration along the
// slope between 5 ms and 25 ms and the final slip speed v - ω a at the contact.
Incline roll_down(double tan_theta, double mu) {
  const double theta = std::atan(tan_theta), g = 9.81;
  SimulationOptions o = single_sphere_options({g * std::sin(theta), 0, -g * std::cos(theta)});
  Domain d = open_box(1.0);
  Simulation sim(d, single_material<HertzMindlin>(hertz(mu, 0.5)), o);
  Wall floor;
  floor.geometry = PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  sim.add_wall(floor);
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  const double overlap = static_overlap(sphere_mass() * g * std::cos(theta));
  p.position = {0, 0, kRadius - overlap};
  sim.add_particle(p);
  sim.run(5000);
  const double v1 = sim.particles().velocity[0].x, t1 = sim.time();
  sim.run(20000);
  const double v2 = sim.particles().velocity[0].x, t2 = sim.time();
  const double arm = sim.particles().position[0].z;
  return {(v2 - v1) / (t2 - t1), v2 - sim.particles().angular_velocity[0].y * arm};
}

TEST(Friction, SphereOnInclineRollsBelowCriticalSlopeAndSlipsAbove) {
  // Rolling needs friction (2/7) m g sin θ ≤ μ m g cos θ, i.e. tan θ ≤ 3.5 μ; then a = (5/7) g
  // sin θ. Sliding: a = g (sin θ - μ cos θ). μ = 0.2: critical tan θ = 0.7.
  const double mu = 0.2, g = 9.81;
  {
    const double t = 0.5, theta = std::atan(t);
    const Incline r = roll_down(t, mu);
    // 1 %: the Mindlin spring's oscillation (period ~0.1 ms, damped) averaged over 20 ms, and the
    // lever arm R - δ instead of R (δ/R ~ 1e-4).
    EXPECT_NEAR(r.acceleration / (5.0 / 7.0 * g * std::sin(theta)), 1.0, 1e-2);
    EXPECT_LT(std::abs(r.slip_speed), 1e-3 * std::abs(r.acceleration) * 0.025);
  }
  {
    const double t = 0.9, theta = std::atan(t);
    const Incline r = roll_down(t, mu);
    EXPECT_NEAR(r.acceleration / (g * (std::sin(theta) - mu * std::cos(theta))), 1.0, 1e-2);
    EXPECT_GT(r.slip_speed, 0.05 * r.acceleration * 0.025);
  }
}

TEST(Friction, SlidingSphereReachesRollingAtFiveSeventhsAfterTwoV0OverSevenMuG) {
  const double mu = 0.3, g = 9.81, v0 = 0.5;
  SimulationOptions o = single_sphere_options({0, 0, -g});
  Simulation sim(open_box(1.0), single_material<HertzMindlin>(hertz(mu, 0.5)), o);
  Wall floor;
  floor.geometry = PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  sim.add_wall(floor);
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.position = {0, 0, kRadius - static_overlap(sphere_mass() * g)};
  p.velocity = {v0, 0, 0};
  sim.add_particle(p);
  const double t_roll = 2 * v0 / (7 * mu * g);
  double t_reached = -1;
  while (sim.time() < 1.3 * t_roll) {
    sim.step();
    const auto& q = sim.particles();
    const double slip = q.velocity[0].x - q.angular_velocity[0].y * q.position[0].z;
    if (t_reached < 0 && slip < 1e-3 * v0) t_reached = sim.time();
  }
  // Slip below 0.1 % of v0 is reached within 1 % of t* (the last 0.1 % of slip takes 0.1 % of
  // t*, plus the spring's loading time ~0.1 ms = 0.3 %).
  EXPECT_NEAR(t_reached / t_roll, 1.0, 1e-2);
  // Rolling speed: 5/7 v0 within 0.2 % (lever arm R - δ, δ/R ~ 1e-4; residual spring
  // oscillation).
  EXPECT_NEAR(sim.particles().velocity[0].x / (5.0 / 7.0 * v0), 1.0, 2e-3);
}

TEST(Friction, RollingResistanceDeceleratesARollingSphereAtFiveSeventhsMuRG) {
  // A sphere rolling on a plane under a rolling torque M = μ_r R |f_n| (R* = R for a plane):
  // m a = -f, I α = f R - M, a = α R  =>  a = -M / (m R (1 + I/(m R²))) = -(5/7) μ_r g.
  const double mu = 0.5, mu_r = 0.05, g = 9.81, v0 = 0.3;
  SimulationOptions o = single_sphere_options({0, 0, -g});
  auto law = hertz(mu, 0.5);
  law.rolling_friction = mu_r;
  Simulation sim(open_box(1.0), single_material<HertzMindlin>(law), o);
  Wall floor;
  floor.geometry = PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  sim.add_wall(floor);
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.position = {0, 0, kRadius - static_overlap(sphere_mass() * g)};
  p.velocity = {v0, 0, 0};
  p.angular_velocity = {0, v0 / (kRadius - static_overlap(sphere_mass() * g)), 0};
  sim.add_particle(p);
  sim.run(5000);
  const double v1 = sim.particles().velocity[0].x, t1 = sim.time();
  sim.run(40000);
  const double v2 = sim.particles().velocity[0].x, t2 = sim.time();
  // 2 %: the lever arm R - δ and the tangential spring's oscillation averaged over 40 ms.
  EXPECT_NEAR((v2 - v1) / (t2 - t1) / (-5.0 / 7.0 * mu_r * g), 1.0, 2e-2);
}

// A sphere at rest on the axis of a turntable: the contact point does not move, so only the
// rolling couple M = μ_r R m g (about the axis) acts, and spins the sphere up at
// α = M / I. Until it turns with the table (t* = Ω / α) the table does the work M Ω t, half kept
// as spin, half dissipated: the wall's power must include the couple at its spin (it is not a
// force times a contact point's velocity), else the energy account does not close. Then it
// turns with the table and nothing more is dissipated.
TEST(Friction, RollingCoupleOfATurningWallIsPartOfItsPower) {
  const double mu_r = 0.2, g = 9.81, omega = 30.0;
  SimulationOptions o = single_sphere_options({0, 0, -g});
  o.track_energy = true;
  auto law = hertz(0.5, 0.5);
  law.rolling_friction = mu_r;
  Simulation sim(open_box(1.0), single_material<HertzMindlin>(law), o);
  Wall table;
  table.geometry = PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  table.motion.stages.push_back(MotionStage{{0, 0, 0}, {0, 0, 1}, omega, 0, {}});
  sim.add_wall(table);
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.position = {0, 0, kRadius - static_overlap(sphere_mass() * g)};
  sim.add_particle(p);
  const double inertia = 0.4 * sphere_mass() * kRadius * kRadius;
  const double alpha = mu_r * kRadius * sphere_mass() * g / inertia;  // R* = R on a plane
  const double t_end = 0.8 * omega / alpha;
  sim.step();
  const EnergyAccount start = sim.energy();
  sim.run(int64_t(std::round(t_end / o.dt)) - 1);
  const EnergyAccount& e = sim.energy();
  // The spin: α t (0.5 %: the normal force settles at m g within the first steps).
  EXPECT_NEAR(sim.particles().angular_velocity[0].z / (alpha * sim.time()), 1.0, 5e-3);
  // The table's work M Ω t, and the account closes to 1e-4 of it.
  const double work = e.wall_work - start.wall_work;
  EXPECT_NEAR(work / (inertia * alpha * omega * sim.time()), 1.0, 5e-3);
  EXPECT_NEAR((e.balance() - start.balance()) / work, 0.0, 1e-4);
  // Turning with the table, the couple must not chatter: a couple that reverses the relative
  // spin every step books |M| |ω_rel| dt a step and loses nothing (1.0e-4 of the work per t*
  // here without the limit in rolling_torque; with it the spin settles and books nothing).
  sim.run(int64_t(std::round(1.2 * omega / alpha / o.dt)));
  const EnergyAccount caught = sim.energy();
  sim.run(int64_t(std::round(omega / alpha / o.dt)));
  const EnergyAccount& end = sim.energy();
  EXPECT_NEAR(sim.particles().angular_velocity[0].z / omega, 1.0, 1e-6);
  EXPECT_LT(end.shear_dissipated - caught.shear_dissipated, 1e-6 * work);
  EXPECT_NEAR((end.balance() - start.balance()) / work, 0.0, 1e-4);
}

// A spinning sphere squeezed between four fixed planes (two in x, two in z; no friction, no
// gravity), so only the four rolling couples act, each on the same spin about y. They stop it
// and then must not chatter: one stop-in-a-step limit per contact would let the four together
// reverse the spin threefold every step, so that the couples flip at full strength and book
// energy that was never there. The spin's energy, ½ I ω0², is what is dissipated, to 1e-6.
TEST(Friction, RollingCouplesOfSeveralContactsStopASpinWithoutChatter) {
  SimulationOptions o = single_sphere_options({0, 0, 0});
  o.track_energy = true;
  auto law = hertz(0.0, 0.5);
  law.rolling_friction = 0.3;
  Simulation sim(open_box(1.0), single_material<HertzMindlin>(law), o);
  const double squeeze = 1e-3 * kRadius, side = 2 * (kRadius - squeeze);
  const std::array<std::pair<Vec3, Vec3>, 4> planes{{{{0, 0, 0}, {1, 0, 0}},
                                                     {{side, 0, 0}, {-1, 0, 0}},
                                                     {{0, 0, 0}, {0, 0, 1}},
                                                     {{0, 0, side}, {0, 0, -1}}}};
  for (const auto& [point, normal] : planes) {
    Wall w;
    w.geometry = PlaneWall{point, normal, 0};
    sim.add_wall(w);
  }
  // Each couple μ_r R f_n = 1.26e-5 N m (f_n = (4/3) E* sqrt(R δ) δ = 0.042 N): the four stop
  // the spin in I ω0 / (4 μ_r R f_n) = 0.83 ms, 830 steps.
  const double w0 = 1e4;
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.position = {0.5 * side, 0, 0.5 * side};
  p.angular_velocity = {0, w0, 0};
  sim.add_particle(p);
  const double inertia = 0.4 * sphere_mass() * kRadius * kRadius;
  const double spin_energy = 0.5 * inertia * w0 * w0;
  sim.run(2000);
  const double booked = sim.energy().shear_dissipated;
  sim.run(2000);
  EXPECT_LT(std::abs(sim.particles().angular_velocity[0].y), 1e-9 * w0);
  EXPECT_NEAR(sim.energy().shear_dissipated / spin_energy, 1.0, 1e-6);
  EXPECT_LT(sim.energy().shear_dissipated - booked, 1e-9 * spin_energy);
}

// A free cluster of spheres flying into each other: returns |ΔP| / Σ m|v| and |ΔL| / Σ|L_i|.
template <class Law>
std::pair<double, double> cluster_drift(const typename Law::Params& params) {
  SimulationOptions o;
  o.dt = 2e-7;
  o.skin = 0.1 * kRadius;
  Simulation sim(open_box(0.05), single_material<Law>(params), o);
  int k = 0;
  for (int ix = 0; ix < 4; ++ix)
    for (int iy = 0; iy < 4; ++iy)
      for (int iz = 0; iz < 4; ++iz, ++k) {
        ParticleInit p;
        p.radius = kRadius * (0.8 + 0.4 * counter_uniform(7, 1, k, 0));
        p.density = kDensity;
        p.position = {ix * 2.2 * kRadius, iy * 2.2 * kRadius, iz * 2.2 * kRadius};
        // Inward motion plus a random part and random spins.
        const Vec3 c{3.3 * kRadius, 3.3 * kRadius, 3.3 * kRadius};
        p.velocity = -20.0 * (p.position - c);
        for (int a = 0; a < 3; ++a) {
          (&p.velocity.x)[a] += 0.05 * (2 * counter_uniform(7, 2, k, a) - 1);
          (&p.angular_velocity.x)[a] = 100 * (2 * counter_uniform(7, 3, k, a) - 1);
        }
        sim.add_particle(p);
      }
  const Particles& p = sim.particles();
  double p_scale = 0, l_scale = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p_scale += p.mass[i] * norm(p.velocity[i]);
    l_scale += norm(p.mass[i] * cross(p.position[i], p.velocity[i])) +
               norm(p.angular_velocity[i]) / p.inv_inertia[i];
  }
  const Vec3 p0 = p.momentum(), l0 = p.angular_momentum();
  sim.run(3000);
  EXPECT_GT(sim.energy().normal_dissipated + sim.particles().kinetic_energy(), 0);
  return {norm(p.momentum() - p0) / p_scale, norm(p.angular_momentum() - l0) / l_scale};
}

TEST(Conservation, MomentumExactAngularMomentumExactWithContactPointArms) {
  // hertz_mindlin uses lever arms that sum to the centre distance: both momenta are conserved to
  // round-off (3000 steps × ~1e-16 per step).
  const auto [dp, dl] = cluster_drift<HertzMindlin>(hertz(0.5, 0.5));
  EXPECT_LT(dp, 1e-12);
  EXPECT_LT(dl, 1e-12);
}

TEST(Conservation, LammpsLawAngularMomentumOnlyToOverlapOverRadius) {
  // LAMMPS applies the tangential force at the full radius of each sphere: per contact the
  // total torque is -δ n × f_t, so L drifts by O(δ/R) of the tangential impulse's moment.
  LammpsHertzHistory::Params p;
  p.kn = 4.0 / 3.0 * kEStar;
  p.kt = 2.0 / 7.0 * p.kn;
  p.gamma_n = 1e5;
  p.gamma_t = 0.5e5;
  p.friction = 0.5;
  const auto [dp, dl] = cluster_drift<LammpsHertzHistory>(p);
  EXPECT_LT(dp, 1e-12);
  EXPECT_GT(dl, 1e-10);  // the lever-arm defect is visible ...
  EXPECT_LT(dl, 1e-2);   // ... and bounded by δ/R ~ 1e-2 at these speeds
}

// Pushes every particle away from the z axis with a constant force (a radial body force).
class RadialPush : public ForceContributor {
 public:
  explicit RadialPush(double force) : force_(force) {}
  void add_forces(Simulation& sim) override {
    auto& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 r{p.position[i].x, p.position[i].y, 0};
      p.force[i] += (force_ / norm(r)) * r;
    }
  }

 private:
  double force_;
};

struct DrumEnd {
  double speed, spin, rho, arm;
};

// A sphere inside a drum of radius R_c turning at Ω, pressed on the wall by a radial push,
// started at tangential speed v0 and spin ω0 (about the axis); returns its state after 30 ms.
DrumEnd spin_up(double omega, double rc, double v0, double w0) {
  SimulationOptions o;
  o.dt = 1e-6;
  o.skin = 0.1 * kRadius;
  Simulation sim(open_box(0.05), single_material<HertzMindlin>(hertz(0.3, 0.5)), o);
  Wall drum;
  drum.geometry = CylinderInsideWall{{0, 0, 0}, {0, 0, 1}, rc, 0};
  drum.motion.stages.push_back(MotionStage{{0, 0, 0}, {0, 0, 1}, omega, 0, {}});
  sim.add_wall(drum);
  sim.add_contributor(std::make_shared<RadialPush>(10 * sphere_mass() * 9.81));
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.position = {rc - kRadius, 0, 0};
  p.velocity = {0, v0, 0};
  p.angular_velocity = {0, 0, w0};
  sim.add_particle(p);
  sim.run(30000);
  const auto& q = sim.particles();
  const Vec3 x = q.position[0], v = q.velocity[0];
  const double rho = std::hypot(x.x, x.y);
  EXPECT_GT(cross(x, v).z, 0);  // it goes round the wall's way
  return {norm(v), q.angular_velocity[0].z, rho, rc - rho};
}

TEST(Walls, ParticleInRotatingCylinderEndsRollingWithTheWall) {
  // While it slips, friction's tangential impulse J changes the centre speed by J/m and the spin
  // by a J / I (a: centre to contact point); the normal force is radial and does no work on the
  // speed of the circular motion. So I ω - m a v is invariant, and the slip ends when the
  // contact point moves with the wall, v + ω a = Ω R_c. Without rolling resistance the sphere
  // then keeps rolling (all such states are steady). Exactly:
  //   v_f = v0 + (Ω R_c - v0 - ω0 a) / (1 + m a² / I),  ω_f = ω0 + (m a / I)(v_f - v0).
  // Started on the invariant line I ω0 - m a v0 = I Ω - m a Ω ρ it ends co-rotating:
  // v = Ω ρ and ω = Ω.
  const double omega = 20.0, rc = 10 * kRadius, m = sphere_mass();
  const double inertia = 0.4 * m * kRadius * kRadius;
  // 1e-3: the tangential spring's residual oscillation after 30 ms (damped, e = 0.5), and the
  // lever arm a = R - δ varying with the normal load by ~1e-4 R between slip and rolling.
  {
    const double v0 = 0.3 * omega * (rc - kRadius);
    const DrumEnd e = spin_up(omega, rc, v0, 0);
    const double k = m * e.arm * e.arm / inertia;
    const double v_f = v0 + (omega * rc - v0) / (1 + k);
    const double w_f = (m * e.arm / inertia) * (v_f - v0);
    EXPECT_NEAR(e.speed / v_f, 1.0, 1e-3);
    EXPECT_NEAR(e.spin / w_f, 1.0, 1e-3);
    EXPECT_NEAR((e.speed + e.spin * e.arm) / (omega * rc), 1.0, 1e-4);  // no slip at the end
  }
  {
    const double rho = rc - kRadius, a = kRadius;
    const double v0 = 0.5 * omega * rho;
    const double w0 = omega - (m * a / inertia) * (omega * rho - v0);
    const DrumEnd e = spin_up(omega, rc, v0, w0);
    EXPECT_NEAR(e.speed / (omega * e.rho), 1.0, 1e-3);
    EXPECT_NEAR(e.spin / omega, 1.0, 1e-3);
  }
}

// Two spheres pulled together by equal and opposite forces, so that they stay in contact while
// sliding past each other.
class PullTogether : public ForceContributor {
 public:
  explicit PullTogether(double force) : force_(force) {}
  void add_forces(Simulation& sim) override {
    auto& p = sim.particles();
    const int64_t a = sim.index_of(0), b = sim.index_of(1);
    Vec3 d = p.position[b] - p.position[a];
    // Minimum image (the box is periodic in x for one of the two runs).
    const Vec3 L = sim.domain().length();
    if (sim.domain().periodic[0]) d.x -= L.x * std::round(d.x / L.x);
    const Vec3 f = (force_ / norm(d)) * d;
    p.force[a] += f;
    p.force[b] -= f;
  }

 private:
  double force_;
};

struct PairRun {
  std::vector<Vec3> separation, shear;
  bool always_touching = true;
  int64_t builds = 0;
};

// The pair starts at x = `length` - 1.5 mm moving in +x; a periodic box of that length in x
// (else an open one).
PairRun pair_across(bool periodic, double length = 0.012) {
  SimulationOptions o;
  o.dt = 1e-6;
  o.skin = 0.05 * kRadius;
  Domain d;
  d.lo = {0, -0.01, -0.01};
  d.hi = {length, 0.01, 0.01};
  if (!periodic) d.hi.x = 0.1;
  d.periodic = {periodic, false, false};
  Simulation sim(d, single_material<HertzMindlin>(hertz(0.5, 0.5)), o);
  sim.add_contributor(std::make_shared<PullTogether>(0.03));
  ParticleInit a;
  a.radius = kRadius;
  a.density = kDensity;
  a.position = {length - 0.0015, 0, 0};
  a.velocity = {1.0, 0, 0.005};
  a.id = 0;
  ParticleInit b = a;
  b.position = {length - 0.0015 - 1.999 * kRadius, 0, 0};
  b.velocity = {1.0, 0, -0.005};
  b.id = 1;
  sim.add_particle(a);
  sim.add_particle(b);
  PairRun out;
  for (int k = 0; k < 4000; ++k) {
    sim.step();
    const auto& p = sim.particles();
    Vec3 sep = p.position[sim.index_of(0)] - p.position[sim.index_of(1)];
    if (periodic) sep.x -= d.length().x * std::round(sep.x / d.length().x);
    out.separation.push_back(sep);
    const auto& nl = sim.neighbors();
    if (nl.n_touching() != 1) {
      if (out.always_touching) std::cerr << "contact lost at step " << k << "\n";
      out.always_touching = false;
    }
    Vec3 s{};
    for (std::size_t slot = 0; slot < nl.n_slots(); ++slot) {
      if (nl.touching(slot)) {
        s = sim.index_of(0) < sim.index_of(1) ? nl.spring(slot) : -nl.spring(slot);
      }
    }
    out.shear.push_back(s);
  }
  out.builds = sim.statistics().list_builds;
  return out;
}

// The wall tests' sphere: Hertz-Mindlin (μ 0.3, e 0.5) at rest at `start` beside one wall, in
// a 0.06 m box, without gravity.
std::unique_ptr<Simulation> sphere_at_rest_by(const Wall& wall, Vec3 start) {
  auto sim = std::make_unique<Simulation>(
      open_box(0.06), single_material<HertzMindlin>(hertz(0.3, 0.5)), single_sphere_options({}));
  sim->add_wall(wall);
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.position = start;
  sim->add_particle(p);
  return sim;
}

// A centre driven through a wall (a 1 mm clinker particle nipped between a ball and the P6's
// bowl) must be pushed back in. Before the wall tests knew the far side, the shell's closest
// point flipped the normal outwards: the sphere was expelled, and once it was more than a radius
// out the overlap was negative and the Hertz law's square root NaN. Started with its centre a
// third of a radius beyond the shell (or below a floor, or inside a lifter bar), at rest, without
// gravity, the sphere is back inside within a few contact times; one wholly beyond touches nothing
// and stays put.
TEST(Walls, CentreDrivenThroughAWallIsPushedBackIn) {
  const double rc = 0.02;
  auto run = [&](WallGeometry geometry, Vec3 start, Vec3 inward) {
    Wall w;
    w.geometry = geometry;
    auto at_wall = sphere_at_rest_by(w, start);
    Simulation& sim = *at_wall;
    sim.run(2000);
    const auto& q = sim.particles();
    EXPECT_TRUE(q.non_finite().empty());
    return std::pair{dot(q.position[0] - start, inward), dot(q.velocity[0], inward)};
  };
  const Vec3 x_out{rc + kRadius / 3, 0, 0};
  const auto [shell_moved, shell_speed] =
      run(CylinderInsideWall{{0, 0, 0}, {0, 0, 1}, rc, 0}, x_out, {-1, 0, 0});
  EXPECT_GT(shell_moved, 4 * kRadius / 3) << "not back inside the shell";
  EXPECT_GT(shell_speed, 0);
  const auto [floor_moved, floor_speed] =
      run(PlaneWall{{0, 0, 0}, {0, 0, 1}, 0}, {0, 0, -kRadius / 3}, {0, 0, 1});
  EXPECT_GT(floor_moved, 4 * kRadius / 3) << "not back above the floor";
  EXPECT_GT(floor_speed, 0);
  // A lifter bar (5 mm high and wide at angle 0) entered through its inner face.
  const auto [bar_moved, bar_speed] =
      run(LifterBarsWall(rc, 4, 0.005, 0.005), {rc - 0.005 + kRadius / 3, 0, 0}, {-1, 0, 0});
  EXPECT_GT(bar_moved, 4 * kRadius / 3) << "not back out of the bar";
  EXPECT_GT(bar_speed, 0);
  const auto [gone_moved, gone_speed] =
      run(CylinderInsideWall{{0, 0, 0}, {0, 0, 1}, rc, 0}, {rc + 1.5 * kRadius, 0, 0}, {-1, 0, 0});
  EXPECT_EQ(gone_moved, 0);
  EXPECT_EQ(gone_speed, 0);
}

// Where a turning wall's contact ends, the geometry's test (body frame) and the law's overlap
// (world frame) are two roundings of one distance: they can disagree on the sign of an overlap
// of ~1e-17 m, and a Hertz law's sqrt(R* δ) of a negative δ is NaN. (A 1-2 mm clinker particle
// leaving the P6's bowl wall did so after 1.7e6 steps and turned the whole charge to NaN.) Such
// a place is searched for on a turned shell, and a sphere at rest there must stay finite
// and at rest.
TEST(Walls, OverlapThatRoundsToZeroInTheWorldFrameIsNoContact) {
  const double rc = 0.05;
  RigidMotion motion;
  motion.stages.push_back(MotionStage{{0, 0, 0}, {0, 0, 1}, 10.0, 0.7, {}});
  const CylinderInsideWall shell{{0, 0, 0}, {0, 0, 1}, rc, 0};
  const Pose pose = motion.pose_at(0);
  std::optional<Vec3> place;
  for (int a = 0; a < 200 && !place; ++a) {
    const double phi = 0.1 + 0.0137 * a;
    for (int n = -64; n <= 64 && !place; ++n) {
      const double s = rc - kRadius + n * 1e-18;
      const Vec3 x{s * std::cos(phi), s * std::sin(phi), 0};
      const auto hit = shell.contact(pose.to_body(x), kRadius);
      if (hit && kRadius - norm(x - pose.to_world(hit->point)) <= 0.0) place = x;
    }
  }
  ASSERT_TRUE(place) << "no place where the two roundings disagree";
  Wall w;
  w.geometry = shell;
  w.motion = motion;
  auto at_wall = sphere_at_rest_by(w, *place);
  Simulation& sim = *at_wall;
  sim.run(1);
  EXPECT_TRUE(sim.particles().non_finite().empty());
  // The next step's rounding may see a touch of ~1e-17 m: a force of that order, no more.
  EXPECT_LT(norm(sim.particles().velocity[0]), 1e-12);
}

TEST(Periodic, ParticleCrossingTheBoundaryKeepsItsContact) {
  // The pair crosses x = 12 mm (periodic) within the first ms; the same pair in a wide open box
  // is the reference. Wrapping moves a position by the box length, which changes its last bits
  // (1e-16 × 12 mm); the trajectories may differ by that amount grown over 4000 steps.
  const PairRun periodic = pair_across(true);
  const PairRun open = pair_across(false);
  EXPECT_TRUE(periodic.always_touching);
  EXPECT_TRUE(open.always_touching);
  EXPECT_GT(periodic.builds, 3);
  double max_dev = 0, max_shear_dev = 0, shear_scale = 0;
  for (std::size_t k = 0; k < open.separation.size(); ++k) {
    max_dev = std::max(max_dev, norm(periodic.separation[k] - open.separation[k]));
    max_shear_dev = std::max(max_shear_dev, norm(periodic.shear[k] - open.shear[k]));
    shear_scale = std::max(shear_scale, norm(open.shear[k]));
  }
  EXPECT_GT(shear_scale, 1e-8);  // the tangential spring was really loaded
  EXPECT_LT(max_dev, 1e-12);
  EXPECT_LT(max_shear_dev, 1e-6 * shear_scale);
}

TEST(Periodic, TwoCellAxisListsEachPairThroughItsOneImageInReach) {
  // A periodic x of 4.2 mm holds two cells of the cut-off 2R + skin = 2.05 mm: the search
  // visits the other cell as the one before and the one after, with opposite shifts. The pair,
  // in contact (centres ~2 mm apart), also sees its other image 2.2 mm away, outside the
  // cut-off: one contact, followed across the boundary as in the open box (to round-off grown
  // over 4000 steps, as above).
  const PairRun periodic = pair_across(true, 0.0042);
  const PairRun open = pair_across(false, 0.0042);
  EXPECT_TRUE(periodic.always_touching);
  EXPECT_TRUE(open.always_touching);
  EXPECT_GT(periodic.builds, 3);
  double max_dev = 0;
  for (std::size_t k = 0; k < open.separation.size(); ++k) {
    max_dev = std::max(max_dev, norm(periodic.separation[k] - open.separation[k]));
  }
  EXPECT_LT(max_dev, 1e-12);
}

Domain box_from_origin(Vec3 hi, std::array<bool, 3> periodic) {
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = hi;
  d.periodic = periodic;
  return d;
}

SimulationOptions options_with(double dt, double skin) {
  SimulationOptions o;
  o.dt = dt;
  o.skin = skin;
  return o;
}

TEST(Periodic, TwoCellAxesListTheSamePairsAsTheMinimumImage) {
  // 120 spheres of radii 0.8-1.1 mm at random in a box periodic in x and z with two cells each
  // (4.7 and 4.8 mm against a cut-off of 2.2 + 0.1 mm) and five in y: the list holds every
  // pair within R_i + R_j + skin by the minimum image, once, and nothing else.
  const double skin = 0.1e-3;
  Domain d = box_from_origin({4.7e-3, 12e-3, 4.8e-3}, {true, false, true});
  Simulation sim(d, single_material<HertzMindlin>(hertz(0.5, 0.5)), options_with(1e-9, skin));
  const int n = 120;
  for (int k = 0; k < n; ++k) {
    ParticleInit p;
    p.radius = (0.8 + 0.3 * counter_uniform(21, 0, k, 3)) * kRadius;
    p.density = kDensity;
    p.position = {d.hi.x * counter_uniform(21, 0, k, 0), d.hi.y * counter_uniform(21, 0, k, 1),
                  d.hi.z * counter_uniform(21, 0, k, 2)};
    p.id = k;
    sim.add_particle(p);
  }
  sim.step();
  const auto& p = sim.particles();
  const auto& nl = sim.neighbors();
  std::set<std::pair<int64_t, int64_t>> listed;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (uint32_t s = nl.offset[i]; s < nl.offset[i + 1]; ++s) {
      const int64_t a = p.id[i], b = p.id[nl.neighbor[s]];
      EXPECT_TRUE(listed.insert({std::min(a, b), std::max(a, b)}).second) << a << " " << b;
    }
  }
  // The list was built at set-up, before the step moved anything by more than ~1e-12 m.
  std::set<std::pair<int64_t, int64_t>> expected;
  int borderline = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      Vec3 del = p.position[i] - p.position[j];
      del.x -= d.hi.x * std::round(del.x / d.hi.x);
      del.z -= d.hi.z * std::round(del.z / d.hi.z);
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (std::abs(norm(del) - cut) < 1e-9) ++borderline;
      if (norm(del) < cut)
        expected.insert({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])});
    }
  }
  EXPECT_EQ(borderline, 0);
  EXPECT_GT(expected.size(), 300u);
  EXPECT_EQ(listed, expected);
}

TEST(Periodic, AxisShorterThanTwoCutOffsIsRefusedWithTheLengths) {
  // 2 × (2R + skin) = 4.2 mm.
  const Domain d = box_from_origin({4.1e-3, 12e-3, 12e-3}, {true, false, false});
  Simulation sim(d, single_material<HertzMindlin>(hertz(0.5, 0.5)), options_with(1e-7, 0.1e-3));
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.position = {2e-3, 6e-3, 6e-3};
  sim.add_particle(p);
  try {
    sim.step();
    FAIL() << "a 4.1 mm periodic axis was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("0.0041"), std::string::npos) << what;
    EXPECT_NE(what.find("0.0042"), std::string::npos) << what;
  }
}

TEST(Energy, NoSecularDriftOverTenThousandStepsOfADenseSystem) {
  // 216 spheres compressed 1 % on a periodic lattice, random velocities, Hertz without damping or
  // friction: velocity Verlet's energy error oscillates but must not grow.
  SimulationOptions o;
  o.skin = 0.1 * kRadius;
  o.track_energy = true;
  const double spacing = 1.99 * kRadius;
  const int side = 6;
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {side * spacing, side * spacing, side * spacing};
  d.periodic = {true, true, true};
  const double v = 0.05;
  const auto theory = hertz_theory(sphere_mass() / 2, kRadius / 2, kEStar, v);
  o.dt = theory.duration / 300;
  Simulation sim(d, single_material<HertzMindlin>(hertz()), o);
  int k = 0;
  for (int ix = 0; ix < side; ++ix)
    for (int iy = 0; iy < side; ++iy)
      for (int iz = 0; iz < side; ++iz, ++k) {
        ParticleInit p;
        p.radius = kRadius;
        p.density = kDensity;
        p.position = {(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing};
        for (int a = 0; a < 3; ++a) (&p.velocity.x)[a] = v * (2 * counter_uniform(3, 0, k, a) - 1);
        sim.add_particle(p);
      }
  sim.step();
  const double e0 = sim.energy().kinetic + sim.energy().elastic;
  double first = 0, last = 0, worst = 0;
  for (int s = 0; s < 10000; ++s) {
    sim.step();
    const double e = (sim.energy().kinetic + sim.energy().elastic - e0) / e0;
    worst = std::max(worst, std::abs(e));
    if (s < 1000) first += e / 1000;
    if (s >= 9000) last += e / 1000;
  }
  // dt = t_c/300 of a 0.05 m/s impact (the pre-compressed contacts are stiffer): measured
  // worst error 8e-6 and a shift of the mean of 3e-6, which scales as dt² (3e-5 at t_c/100),
  // i.e. no secular drift. Allowed: worst 1e-4, shift 1e-5.
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(std::abs(last - first), 1e-5) << "first " << first << " last " << last;
  std::cout << "dense run: worst relative energy error " << worst << ", mean first 1000 steps "
            << first << ", last 1000 " << last << "\n";
}

// Kinetic + elastic (normal and tangential springs) + dissipated - work of gravity - work of
// walls, for a damped, frictional bed of 384 spheres dropped on a floor sliding at floor_speed.
struct Account {
  EnergyAccount start, end;
};
Account energy_account(double mu, double floor_speed, double dt) {
  SimulationOptions o;
  o.dt = dt;
  o.skin = 0.1 * kRadius;
  o.gravity = {0, 0, -9.81};
  o.track_energy = true;
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {0.02, 0.02, 0.05};
  d.periodic = {true, true, false};
  Simulation sim(d, single_material<HertzMindlin>(hertz(mu, 0.6)), o);
  Wall floor;
  floor.geometry = PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  floor.motion.stages.push_back(MotionStage{{0, 0, 0}, {0, 0, 1}, 0, 0, {floor_speed, 0, 0}});
  sim.add_wall(floor);
  int k = 0;
  for (int ix = 0; ix < 8; ++ix)
    for (int iy = 0; iy < 8; ++iy)
      for (int iz = 0; iz < 6; ++iz, ++k) {
        ParticleInit p;
        p.radius = kRadius;
        p.density = kDensity;
        p.position = {(ix + 0.5) * 2.5e-3, (iy + 0.5) * 2.5e-3, 1.2e-3 + iz * 2.5e-3};
        for (int a = 0; a < 3; ++a) {
          (&p.velocity.x)[a] = 0.2 * (2 * counter_uniform(5, 0, k, a) - 1);
        }
        sim.add_particle(p);
      }
  sim.step();
  Account acc;
  acc.start = sim.energy();
  sim.run(int64_t(0.02 / dt));
  acc.end = sim.energy();
  return acc;
}

TEST(Energy, AccountClosesWithGravityWallsDampingAndFriction) {
  for (auto [mu, speed] : {std::pair{0.0, 0.0}, std::pair{0.4, 0.0}, std::pair{0.4, 0.05}}) {
    // Impacts at ~0.3 m/s last t_c ≈ 30 us; dt = t_c / 60.
    const Account a = energy_account(mu, speed, 5e-7);
    const auto& e = a.end;
    const double scale = e.kinetic + e.normal_dissipated + std::abs(e.gravity_work);
    std::cout << "mu " << mu << " floor " << speed << ": kinetic " << e.kinetic << " elastic "
              << e.elastic << " normal " << e.normal_dissipated << " shear " << e.shear_dissipated
              << " gravity " << e.gravity_work << " walls " << e.wall_work << " closure "
              << (e.balance() - a.start.balance()) / scale << "\n";
    EXPECT_GT(e.normal_dissipated, 0.1 * scale);  // the run really dissipated
    if (mu > 0) {
      EXPECT_GT(e.shear_dissipated, 0.01 * scale);
    }
    if (speed > 0) {
      EXPECT_GT(std::abs(e.wall_work), 1e-3 * scale);
    }
    // The dissipation terms use the half-step velocity at which the force was evaluated, so
    // they are first-order accurate: O(dt / t_c) ~ 2 % of a contact's loss, of which the
    // balance keeps the net error; the tangential spring's stored energy is not counted
    // (< 1e-3 here). Measured: 0.58 % at dt = 1e-6 s and 0.28 % at 5e-7 s without friction
    // (first order), 0.9 % with friction at 5e-7 s. Allowed: 1.5 % of the energy turned over.
    EXPECT_NEAR((e.balance() - a.start.balance()) / scale, 0.0, 1.5e-2);
  }
}

// The stability check runs at every list build (a contributor's period may change), but a run
// with thousands of builds warns once: a campaign of such runs printed 35,000 lines.
TEST(Stability, WarnsOncePerRunNotAtEveryListBuild) {
  std::ostringstream log;
  auto previous = spdlog::default_logger();
  auto capture = std::make_shared<spdlog::logger>(
      "capture", std::make_shared<spdlog::sinks::ostream_sink_st>(log));
  spdlog::set_default_logger(capture);
  SimulationOptions o;
  // At 10 m/s the Hertz period of two such spheres is ~8 us (Simulation::smallest_period):
  // dt = 10 us is far above 0.2 of it.
  o.dt = 1e-5;
  o.skin = 0.01 * kRadius;
  Simulation sim(open_box(1.0), single_material<HertzMindlin>(hertz()), o);
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.velocity = {10, 0, 0};  // 100 um per step, the skin 10 um: a list build every step
  sim.add_particle(p);
  sim.run(200);
  spdlog::set_default_logger(previous);
  EXPECT_GE(sim.statistics().list_builds, 100);
  const std::string text = log.str();
  std::size_t warnings = 0;
  for (auto at = text.find("smallest period"); at != std::string::npos;
       at = text.find("smallest period", at + 1)) {
    ++warnings;
  }
  EXPECT_EQ(warnings, 1u) << text;
}

}  // namespace
}  // namespace clinker::dem
