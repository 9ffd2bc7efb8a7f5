// Adhesion (contact_laws.h, adhesion_force): DMT's constant pull 2π W R* while two surfaces touch.
// Against the closed forms: the overlap a sphere rests at on a plane (the spring balancing the
// pull), the pull-off force a steady load must exceed to take the sphere away, and the energy
// account of an adhesive impact (the pull's work is elastic energy, not dissipation).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <vector>

#include "dem/simulation.h"
#include "dem/test_util.h"

namespace clinker::dem {
namespace {

using namespace testing;

constexpr double kWork = 0.24;      // J/m², the paper's agglomeration energy of hydroxylated C3S
constexpr double kStiffness = 1e5;  // N/m, the mill's clinker spring

double pull_off() { return adhesion_force(kWork, kRadius); }  // sphere on a plane: R* = R

LinearSpringDashpot::Params linear_law(double restitution) {
  LinearSpringDashpot::Params p;
  p.kn = kStiffness;
  p.kt = 2.0 / 7.0 * kStiffness;
  p.zeta_n = p.zeta_t = restitution < 1 ? damping_ratio_for_restitution(restitution) : 0.0;
  p.friction = 0.3;
  p.work_of_adhesion = kWork;
  return p;
}

HertzMindlin::Params hertz_law(double restitution) {
  HertzMindlin::Params p = hertz(0.3, restitution);
  p.work_of_adhesion = kWork;
  return p;
}

// One sphere of radius kRadius by the floor z = 0, its centre at height z0 moving at vz0, under
// gravity gz along z (positive: away from the floor); dt = 1/steps_per_period of the linear law's
// period.
template <class Law>
std::unique_ptr<Simulation> sphere_by_floor(const typename Law::Params& law, double z0, double vz0,
                                            double gz, bool energy = false,
                                            int steps_per_period = 200) {
  SimulationOptions o;
  o.dt = 2 * M_PI * std::sqrt(sphere_mass() / kStiffness) / steps_per_period;
  o.skin = 0.1 * kRadius;
  o.gravity = {0, 0, gz};
  o.track_energy = energy;
  auto sim = std::make_unique<Simulation>(open_box(0.02), single_material<Law>(law), o);
  Wall floor;
  floor.geometry = PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  sim->add_wall(floor);
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.position = {0, 0, z0};
  p.velocity = {0, 0, vz0};
  sim->add_particle(p);
  return sim;
}

// The centre's height after 20,000 steps of a sphere started at rest with overlap `start` under a
// pull g away from the floor, with the law's adhesion set to `work`.
template <class Law>
double height_after(typename Law::Params law, double work, double start, double g) {
  law.work_of_adhesion = work;
  auto sim = sphere_by_floor<Law>(law, kRadius - start, 0, g);
  sim->run(20000);
  return sim->particles().position[0].z;
}

// A sphere set down on a plane without gravity comes to rest where its spring balances the pull:
// δ = f_a / k_n for the linear law, and (4/3) E* sqrt(R) δ^(3/2) = f_a for Hertz.
TEST(Adhesion, SphereRestsOnAPlaneWhereItsSpringBalancesThePullOff) {
  const double f = pull_off();
  const double linear_overlap = f / kStiffness;
  const double hertz_overlap = static_overlap(f);
  // Started touching by a hundredth of the rest overlap, at rest: the pull draws it in, the damper
  // (e = 0.5) stops the oscillation about the rest overlap within some tens of periods.
  auto lin =
      sphere_by_floor<LinearSpringDashpot>(linear_law(0.5), kRadius - 0.01 * linear_overlap, 0, 0);
  lin->run(20000);
  auto hz = sphere_by_floor<HertzMindlin>(hertz_law(0.5), kRadius - 0.01 * hertz_overlap, 0, 0);
  hz->run(20000);
  const double lin_rest = kRadius - lin->particles().position[0].z;
  const double hz_rest = kRadius - hz->particles().position[0].z;
  std::cout << "pull-off " << f << " N: linear rest overlap " << lin_rest << " m (closed form "
            << linear_overlap << "), Hertz " << hz_rest << " m (" << hertz_overlap << ")\n";
  EXPECT_NEAR(lin_rest / linear_overlap, 1.0, 1e-6);
  EXPECT_NEAR(hz_rest / hertz_overlap, 1.0, 1e-6);
  EXPECT_LT(std::abs(lin->particles().velocity[0].z), 1e-9);
  EXPECT_LT(std::abs(hz->particles().velocity[0].z), 1e-9);
}

// The pull-off force is 2π W R: a steady pull of 0.9 of it (gravity away from the plane) leaves
// the sphere on the plane at the overlap where spring and pull balance the adhesion; 1.1 of it
// takes the sphere away. Without adhesion the smaller pull takes it away too.
TEST(Adhesion, HoldsASphereAgainstAPullBelowThePullOffForceAndLetsGoAbove) {
  const double f = pull_off(), m = sphere_mass();
  for (bool hertz_contact : {false, true}) {
    for (double share : {0.9, 1.1}) {
      const double g = share * f / m;
      // Started at rest: below the pull-off at the overlap where it will rest (a sphere started
      // deeper would swing out past δ = 0 and leave), above it barely touching.
      const double rest =
          hertz_contact ? static_overlap((1 - share) * f) : (1 - share) * f / kStiffness;
      const double start = share < 1 ? rest : 0.01 * f / kStiffness;
      auto run = [&](double work) {
        return hertz_contact ? height_after<HertzMindlin>(hertz_law(0.5), work, start, g)
                             : height_after<LinearSpringDashpot>(linear_law(0.5), work, start, g);
      };
      const double z = run(kWork);
      SCOPED_TRACE(::testing::Message() << (hertz_contact ? "hertz" : "linear") << ", pull "
                                        << share << " of the pull-off: centre at " << z);
      if (share < 1) {
        EXPECT_LT(z, kRadius);  // still pressed into the plane
        EXPECT_NEAR((kRadius - z) / rest, 1.0, 1e-6);
        EXPECT_GT(run(0.0), kRadius + 1e-3);  // without adhesion the same pull takes it away
      } else {
        EXPECT_GT(z, kRadius + 1e-3);  // gone by a millimetre or more
      }
    }
  }
}

// Kinetic + elastic + dissipated - work of gravity stays constant through an adhesive impact, with
// the pull's work held as elastic energy -f_a δ: a sphere dropped on the plane at a speed at which
// the adhesion's work over the contact is comparable to its kinetic energy. Undamped (e = 1) it
// leaves at its approach speed (the pull is conservative); damped (e = 0.5) it is caught (about
// the rest overlap δ_a = f_a/k its swing has the amplitude sqrt(2) δ_a, which the damper halves
// in the half period before it could return to δ = 0) and rests at δ_a, and what the account
// books as dissipated is what it lost.
TEST(Adhesion, PullIsElasticEnergyInTheAccountNotDissipation) {
  const double f = pull_off(), m = sphere_mass();
  const double v_well = std::sqrt(f * f / (kStiffness * m));  // ½ m v² = ½ f²/k: the well's depth
  for (double e : {1.0, 0.5}) {
    const double v0 = v_well;
    auto sim =
        sphere_by_floor<LinearSpringDashpot>(linear_law(e), kRadius + 1e-9, -v0, 0, true, 2000);
    sim->step();
    const EnergyAccount start = sim->energy();
    double worst = 0.0;
    for (int s = 0; s < 40; ++s) {
      sim->run(5000);
      worst = std::max(worst, std::abs(sim->energy().balance() - start.balance()));
    }
    const EnergyAccount end = sim->energy();
    const double vz = sim->particles().velocity[0].z, z = sim->particles().position[0].z;
    const double turned = 0.5 * m * v0 * v0;
    std::cout << "e " << e << ": v0 " << v0 << " m/s, end vz " << vz << " m/s, z - R "
              << z - kRadius << " m, dissipated " << end.normal_dissipated << " J, elastic "
              << end.elastic << " J, worst closure " << worst / turned << " of ½ m v0²\n";
    // The pull jumps from 0 to f_a where δ crosses 0, which velocity Verlet integrates to first
    // order: an error of up to ½ f_a |v| dt at each crossing. Here ½ f_a v0 dt is ω dt = 0.31 %
    // of ½ m v0² (v0 = v_well, dt = period / 2000); allowed 1 % of it.
    EXPECT_LT(worst, 0.01 * turned);
    if (e == 1.0) {
      EXPECT_NEAR(vz / v0, 1.0, 0.02);  // left at its approach speed
      EXPECT_GT(z, kRadius);
      EXPECT_EQ(end.normal_dissipated, 0.0);
    } else {
      EXPECT_LT(z, kRadius);  // caught
      EXPECT_NEAR((kRadius - z) / (f / kStiffness), 1.0, 1e-3);
      // All of its kinetic energy and the well's depth ½ f²/k went to the damper.
      EXPECT_NEAR(end.normal_dissipated / (turned + 0.5 * f * f / kStiffness), 1.0, 0.02);
    }
  }
}

}  // namespace
}  // namespace clinker::dem
