// The wall pass skips the particles inside a wall's core (lib/dem/walls.h, WallCore), or beyond
// a plane's reach (PlaneReach), with one distance test in the world frame. These tests check that
// the skipping can only leave out particles the full test would not have touched (so that results
// are bitwise those of the full test), and that balls at the shell and at the lifters still get
// their contacts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "dem/contact_laws.h"
#include "dem/simulation.h"
#include "dem/walls.h"

namespace clinker::mill {
namespace {

using dem::Vec3;

constexpr double kR = 0.2;      // m, drum radius
constexpr double kOmega = 5.0;  // rad/s (about 0.75 of critical for R = 0.2 m)
constexpr double kPhase = 0.3;  // rad: the body frame is turned from the world frame
constexpr int kBars = 12;       // lifters
constexpr double kBarHeight = 0.015, kBarWidth = 0.015;  // m

dem::RigidMotion drum_motion() {
  dem::RigidMotion m;
  m.stages.push_back({{0, 0, 0}, {0, 0, 1}, kOmega, kPhase, {}});
  return m;
}

// The wall pass's decision for a world-frame centre x of radius r (force_kernels.h): skipped
// when outside_reach holds for the squared distance from the core's axis as the pass computes it.
template <class Geometry>
bool skipped(const Geometry& g, const dem::Pose& pose, Vec3 x, double r) {
  const dem::WallCore core = dem::wall_core(g);
  const Vec3 point = pose.to_world(core.point);
  const Vec3 axis = pose.direction_to_world(core.axis);
  const Vec3 w = x - point;
  return core.radius > 0 && dem::outside_reach(core, dem::norm2(w - dem::dot(w, axis) * axis), r);
}

// Centres in a thin band about the core's bound, the worst case for the round-off of the
// world-frame distance: none that is skipped may touch the wall in the body frame.
template <class Geometry>
void expect_skipped_never_touch(const Geometry& g, double core_radius, int* skipped_count) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const dem::Pose pose = drum_motion().pose_at(0.123);
  int skips = 0, near_bound_skips = 0;
  for (int n = 0; n < 200000; ++n) {
    const double r = 0.009 + 0.002 * unit(rng);
    // Relative offsets from the bound from -1e-6 to +1e-6 (log-spaced), and exactly 0.
    const double e =
        n % 50 == 0 ? 0.0 : (unit(rng) < 0.5 ? -1 : 1) * std::pow(10.0, -3 - 13 * unit(rng));
    const double rho = (core_radius - r) * (1.0 + e);
    // Half at a lifter's angle (where a centre just beyond the bound touches its tip).
    const double phi = n % 2 == 0 ? 2 * M_PI / kBars * double(n % kBars) : 2 * M_PI * unit(rng);
    const Vec3 x{rho * std::cos(phi), rho * std::sin(phi), 0.08 * unit(rng)};
    if (!skipped(g, pose, x, r)) continue;
    ++skips;
    // Within 4e-10 of the bound the world-frame distance must not decide (the factor
    // 1 - 1e-9 on the squared bound): a skip there would rely on the last bits.
    if (e > -4e-10) ++near_bound_skips;
    EXPECT_FALSE(g.contact(pose.to_body(x), r).has_value())
        << "skipped a touching centre at rho = " << rho << ", r = " << r;
  }
  EXPECT_EQ(near_bound_skips, 0);
  *skipped_count = skips;
}

TEST(WallCore, SkippedCentresNeverTouchTheShellOrTheLifters) {
  int skips = 0;
  expect_skipped_never_touch(dem::CylinderInsideWall{{0, 0, 0}, {0, 0, 1}, kR, 0}, kR, &skips);
  EXPECT_GT(skips, 30000);  // the test exercises the skip (about a quarter of the centres)
  expect_skipped_never_touch(dem::LifterBarsWall{kR, kBars, kBarHeight, kBarWidth}, kR - kBarHeight,
                             &skips);
  EXPECT_GT(skips, 30000);
}

// A planetary mill's pose (the P6's: a disk turning about the mill axis, the bowl about its own
// at 60.8 mm, 1 : -1.82), at an arbitrary instant.
dem::RigidMotion planetary_motion() {
  dem::RigidMotion m;
  const double disk = 400 * 2 * M_PI / 60;
  m.stages.push_back({{0, 0, 0}, {0, 0, 1}, disk, 0.2, {}});
  m.stages.push_back({{0.0608, 0, 0}, {0, 0, 1}, -1.82 * disk, 0.7, {}});
  return m;
}

// A plane's reach (walls.h, PlaneReach), the bowl's bottom and lid and a tilted plane: centres
// in a thin band about |d| = r on both sides, in the body frame of a turning bowl; none that the
// world-frame test skips may touch the plane in the body frame, and none within 1e-8 r of the
// bound is skipped (the margin, not the last bits, decides there).
TEST(WallCore, SkippedCentresNeverTouchAPlane) {
  const dem::Pose pose = planetary_motion().pose_at(0.0371);
  const double n3 = 1.0 / std::sqrt(14.0);
  const dem::PlaneWall planes[] = {{{0, 0, -0.032}, {0, 0, 1}, 0.05},
                                   {{0, 0, 0.032}, {0, 0, -1}, 0.05},
                                   {{0.01, 0.02, 0}, {n3, 2 * n3, 3 * n3}, 0}};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const dem::PlaneWall& g : planes) {
    const dem::PlaneReach reach = dem::plane_reach(g, pose, true);
    // Two directions along the plane.
    const Vec3 a = dem::normalized(
        dem::cross(g.normal, std::fabs(g.normal.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
    const Vec3 b = dem::cross(g.normal, a);
    int skips = 0, near_bound_skips = 0;
    for (int n = 0; n < 100000; ++n) {
      const double r = 0.001 + 0.009 * unit(rng);
      const double e =
          n % 50 == 0 ? 0.0 : (unit(rng) < 0.5 ? -1 : 1) * std::pow(10.0, -2 - 14 * unit(rng));
      const double d = (n % 3 == 0 ? -1 : 1) * r * (1.0 + e);  // a third beyond the plane
      const Vec3 xb = g.point + d * g.normal + (0.045 * (2 * unit(rng) - 1)) * a +
                      (0.03 * (2 * unit(rng) - 1)) * b;
      const Vec3 x = pose.to_world(xb);
      if (!dem::beyond_reach(reach, x, r)) continue;
      ++skips;
      if (std::fabs(e) < 1e-8) ++near_bound_skips;
      EXPECT_FALSE(g.contact(pose.to_body(x), r).has_value())
          << "skipped a touching centre at d = " << d << ", r = " << r;
    }
    EXPECT_GT(skips, 10000);  // about a sixth of the centres lie beyond the margin
    EXPECT_EQ(near_bound_skips, 0);
  }
}

// The bars' cos/sin table gives bitwise the contact the trigonometry gives (a wall built
// without the constructor has no table and computes them).
TEST(WallCore, LifterTableMatchesTheTrigonometry) {
  const dem::LifterBarsWall table{kR, kBars, kBarHeight, kBarWidth};
  dem::LifterBarsWall trig = table;
  trig.bar_cos.clear();
  trig.bar_sin.clear();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int touching = 0;
  for (int n = 0; n < 100000; ++n) {
    const double r = 0.01;
    const double rho = kR - kBarHeight - r + (kBarHeight + r) * unit(rng);
    // Every angle, and the bars' own angles (and the ±π seam) exactly.
    const double phi = n % 10 == 0 ? 2 * M_PI / kBars * (n / 10 % (kBars + 1) - kBars / 2)
                                   : -M_PI + 2 * M_PI * unit(rng);
    const Vec3 x{rho * std::cos(phi), rho * std::sin(phi), 0.01};
    const auto a = table.contact(x, r), b = trig.contact(x, r);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (!a) continue;
    ++touching;
    EXPECT_EQ(a->point.x, b->point.x);
    EXPECT_EQ(a->point.y, b->point.y);
    EXPECT_EQ(a->point.z, b->point.z);
    EXPECT_EQ(a->r_eff, b->r_eff);
  }
  EXPECT_GT(touching, 1000);
}

// Soft linear spring-dashpot contacts (k_n = 1e5 N/m, k_t = 2/7 k_n, ζ = 0.1) with friction μ.
dem::LawTable<dem::LinearSpringDashpot> soft_linear_table(double friction) {
  dem::LinearSpringDashpot::Params law;
  law.kn = 1e5;
  law.kt = 2.0 / 7.0 * law.kn;
  law.zeta_n = law.zeta_t = 0.1;
  law.friction = friction;
  dem::LawTable<dem::LinearSpringDashpot> table;
  table.pair = {law};
  return table;
}

// `steps` steps, recording every wall's force, torque and power after each.
std::vector<double> run_recording_loads(dem::Simulation& sim, int steps) {
  std::vector<double> loads;
  for (int step = 0; step < steps; ++step) {
    sim.step();
    for (std::size_t w = 0; w < sim.walls().size(); ++w) {
      const dem::WallLoad& l = sim.wall_load(w);
      loads.insert(loads.end(),
                   {l.force.x, l.force.y, l.force.z, l.torque.x, l.torque.y, l.torque.z, l.power});
    }
  }
  return loads;
}

// Position, velocity, spin and force of every particle, in id order (ids 0 .. n-1).
std::vector<double> state_by_id(const dem::Simulation& sim) {
  const dem::Particles& p = sim.particles();
  std::vector<double> state;
  for (int64_t k = 0; k < int64_t(p.size()); ++k) {
    const auto i = std::size_t(sim.index_of(k));
    for (const Vec3& v : {p.position[i], p.velocity[i], p.angular_velocity[i], p.force[i]}) {
      state.insert(state.end(), {v.x, v.y, v.z});
    }
  }
  return state;
}

struct DrumRun {
  std::vector<double> state;    // id order: position, velocity, spin, force
  std::vector<double> records;  // every ledger record's fields, in order
  std::vector<double> loads;    // per step: force, torque and power of both walls
  int64_t wall_records = 0;
};

// A small drum (R = 0.2 m, 12 lifters, 18-22 mm balls, soft linear contacts, 30 % filled) whose
// charge starts at rest on a lattice: in 3000 steps (0.25 of a revolution) the balls fall onto
// the shell and the lifters and start turning with them, so wall contacts begin and end.
DrumRun run_drum(bool skip_core, int threads) {
  const auto table = soft_linear_table(0.5);
  dem::SimulationOptions o;
  o.dt = 1e-4;
  o.gravity = {0, -9.80665, 0};
  o.skin = 0.002;
  o.threads = threads;
  o.resort_interval = 5;
  o.integrate_orientation = false;
  DrumRun out;
  o.ledger.enabled = true;
  o.ledger.max_duration = 0.01;
  o.ledger.consumer = [&out](std::span<const dem::CollisionRecord> records) {
    for (const auto& r : records) {
      out.records.insert(out.records.end(),
                         {double(r.id_a), double(r.id_b), r.start_time, r.end_time, r.max_overlap,
                          r.impact_normal_speed, r.impact_tangential_speed, r.normal_dissipated,
                          r.shear_dissipated, double(r.continued)});
      out.wall_records += r.id_b < 0;
    }
  };
  dem::Domain domain;
  domain.lo = {-kR - 0.01, -kR - 0.01, 0};
  domain.hi = {kR + 0.01, kR + 0.01, 0.08};
  domain.periodic = {false, false, true};
  dem::Simulation sim(domain, table, o);
  dem::Wall shell;
  shell.geometry = dem::CylinderInsideWall{{0, 0, 0}, {0, 0, 1}, kR, 0};
  shell.motion = drum_motion();
  shell.skip_core = skip_core;
  sim.add_wall(shell);
  dem::Wall bars;
  bars.geometry = dem::LifterBarsWall{kR, kBars, kBarHeight, kBarWidth};
  bars.motion = drum_motion();
  bars.skip_core = skip_core;
  sim.add_wall(bars);
  const double s = 0.0225, limit = kR - kBarHeight - 0.012;
  int64_t id = 0;
  for (double y = -limit; y <= 0.3 * kR; y += s) {
    for (double x = -limit; x <= limit; x += s) {
      if (x * x + y * y > limit * limit) continue;
      for (int iz = 0; iz < 3; ++iz) {
        dem::ParticleInit p;
        p.position = {x, y, (iz + 0.5) * 0.08 / 3};
        p.radius = 0.009 + 0.002 * double((id * 7) % 11) / 10.0;
        p.density = 7850;
        p.id = id++;
        sim.add_particle(p);
      }
    }
  }
  out.loads = run_recording_loads(sim, 3000);
  out.state = state_by_id(sim);
  return out;
}

bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(WallCore, DrumRunIsBitwiseTheSameWithAndWithoutSkipping) {
  const DrumRun full = run_drum(false, 1);
  const DrumRun skip = run_drum(true, 1);
  const DrumRun skip2 = run_drum(true, 2);
  // The run must exercise the walls: contacts with them begin and end.
  EXPECT_GT(full.wall_records, 100);
  EXPECT_TRUE(bitwise_equal(full.state, skip.state));
  EXPECT_TRUE(bitwise_equal(full.records, skip.records));
  EXPECT_TRUE(bitwise_equal(full.loads, skip.loads));
  EXPECT_TRUE(bitwise_equal(full.state, skip2.state));
  EXPECT_TRUE(bitwise_equal(full.records, skip2.records));
  EXPECT_TRUE(bitwise_equal(full.loads, skip2.loads));
}

// A turning planetary bowl (shell, bottom and lid) with 3-4 mm particles thrown about in it:
// contacts with all three walls begin and end; the run is bitwise the same with and without
// the walls' skipping (the planes' reach and the shell's core), with 1 and 2 threads.
struct BowlRun {
  std::vector<double> state, loads;
  int64_t plane_records = 0;
};
BowlRun run_bowl(bool skip, int threads) {
  auto table = soft_linear_table(0.4);
  table.n_materials = 1;
  dem::SimulationOptions o;
  o.dt = 1e-5;
  o.gravity = {0, 0, -9.80665};
  o.skin = 0.0005;
  o.threads = threads;
  BowlRun out;
  o.ledger.enabled = true;
  o.ledger.consumer = [&out](std::span<const dem::CollisionRecord> records) {
    for (const auto& r : records) out.plane_records += r.id_b == -2 || r.id_b == -3;
  };
  dem::Domain domain;
  domain.lo = {-0.2, -0.2, -0.04};
  domain.hi = {0.2, 0.2, 0.04};
  dem::Simulation sim(domain, table, o);
  const dem::Pose start = planetary_motion().pose_at(0);
  const dem::WallGeometry walls[] = {dem::CylinderInsideWall{{0, 0, 0}, {0, 0, 1}, 0.05, 0},
                                     dem::PlaneWall{{0, 0, -0.032}, {0, 0, 1}, 0.05},
                                     dem::PlaneWall{{0, 0, 0.032}, {0, 0, -1}, 0.05}};
  for (const auto& geometry : walls) {
    dem::Wall w;
    w.geometry = geometry;
    w.motion = planetary_motion();
    w.skip_core = skip;
    sim.add_wall(w);
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int64_t id = 0;
  for (int k = 0; k < 300; ++k) {
    dem::ParticleInit p;
    const double rho = 0.04 * std::sqrt(unit(rng)), phi = 2 * M_PI * unit(rng);
    p.position =
        start.to_world({rho * std::cos(phi), rho * std::sin(phi), 0.05 * unit(rng) - 0.025});
    p.velocity = {0.5 * (2 * unit(rng) - 1), 0.5 * (2 * unit(rng) - 1), 2 * (2 * unit(rng) - 1)};
    p.radius = 0.0015 + 0.0005 * unit(rng);
    p.density = 3150;
    p.id = id++;
    sim.add_particle(p);
  }
  out.loads = run_recording_loads(sim, 2000);
  out.state = state_by_id(sim);
  return out;
}

TEST(WallCore, PlanetaryBowlRunIsBitwiseTheSameWithAndWithoutSkipping) {
  const BowlRun full = run_bowl(false, 1);
  const BowlRun skip = run_bowl(true, 1);
  const BowlRun skip2 = run_bowl(true, 2);
  EXPECT_GT(full.plane_records, 100);  // the bottom's and the lid's contacts begin and end
  EXPECT_TRUE(bitwise_equal(full.state, skip.state));
  EXPECT_TRUE(bitwise_equal(full.loads, skip.loads));
  EXPECT_TRUE(bitwise_equal(full.state, skip2.state));
  EXPECT_TRUE(bitwise_equal(full.loads, skip2.loads));
}

// One ball, no gravity, moving at 1 m/s towards the shell or a lifter from just outside reach:
// the contact must start as the gap closes (no list is involved, but the ball crosses the core's
// bound between two steps), bitwise as with the full test.
TEST(WallCore, BallMovingOntoTheShellOrALifterGetsItsContact) {
  // Start and direction in the frame of bar k (u radial, v tangential), 2 mm from the surface.
  struct Case {
    int bar2;  // twice the bar's index: 1 is half-way between bars 0 and 1
    double u, v, du, dv;
  };
  const double r = 0.01, gap = 0.002;
  const Case cases[] = {
      {1, kR - r - gap, 0, 1, 0},                               // onto the shell
      {0, kR - kBarHeight - r - gap, 0, 1, 0},                  // onto bar 0's tip
      {2, kR - r - 0.001, -(0.5 * kBarWidth + r + gap), 0, 1},  // onto bar 1's side
  };
  for (int c = 0; c < 3; ++c) {
    const Case& k = cases[c];
    const double a = M_PI / kBars * k.bar2, ca = std::cos(a), sa = std::sin(a);
    const Vec3 start{k.u * ca - k.v * sa, k.u * sa + k.v * ca, 0.04};
    const Vec3 dir{k.du * ca - k.dv * sa, k.du * sa + k.dv * ca, 0};
    std::vector<double> trace[2];
    for (int skip = 0; skip < 2; ++skip) {
      const auto table = soft_linear_table(0.3);
      dem::SimulationOptions o;
      o.dt = 1e-5;
      o.skin = 0.002;
      dem::Domain domain;
      domain.lo = {-kR - 0.01, -kR - 0.01, 0};
      domain.hi = {kR + 0.01, kR + 0.01, 0.08};
      dem::Simulation sim(domain, table, o);
      dem::Wall shell;
      shell.geometry = dem::CylinderInsideWall{{0, 0, 0}, {0, 0, 1}, kR, 0};
      dem::Wall bars;
      bars.geometry = dem::LifterBarsWall{kR, kBars, kBarHeight, kBarWidth};
      // A slowly turning drum: the ball crosses the core's bound in a moving frame.
      for (dem::Wall* w : {&shell, &bars}) {
        w->motion.stages.push_back({{0, 0, 0}, {0, 0, 1}, 0.1, kPhase, {}});
        w->skip_core = skip == 1;
        sim.add_wall(*w);
      }
      const dem::Pose pose = shell.motion.pose_at(0);
      dem::ParticleInit p;
      p.position = pose.to_world(start);
      p.velocity = pose.direction_to_world(dir);  // 1 m/s
      p.radius = r;
      p.density = 7850;
      sim.add_particle(p);
      double largest_force = 0;
      for (int step = 0; step < 1000; ++step) {
        sim.step();
        const dem::Particles& q = sim.particles();
        largest_force = std::max(largest_force, dem::norm(q.force[0]));
        for (const Vec3& v : {q.position[0], q.velocity[0], q.force[0]}) {
          trace[skip].insert(trace[skip].end(), {v.x, v.y, v.z});
        }
      }
      // 1 m/s for 10 ms covers the 2 mm gap: the ball hits and comes back (e < 1, friction).
      EXPECT_GT(largest_force, 1.0) << "case " << c << ", skip " << skip;
      EXPECT_LT(dem::dot(sim.particles().velocity[0], p.velocity), 0.0)
          << "case " << c << ", skip " << skip << ": the ball did not bounce";
    }
    EXPECT_TRUE(bitwise_equal(trace[0], trace[1])) << "case " << c;
  }
}

}  // namespace
}  // namespace clinker::mill
