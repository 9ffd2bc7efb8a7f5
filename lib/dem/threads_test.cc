// Reproducibility: bitwise identical results for any thread count, across a checkpoint and
// restart, and for any Verlet skin; the collision ledger's splitting of long contacts.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "dem/granular_bench.h"
#include "dem/rng.h"
#include "dem/simulation.h"
#include "dem/test_util.h"

namespace clinker::dem {
namespace {

using namespace testing;

struct BoxSetup {
  int threads = 1;
  double skin = 0.1 * kRadius;
  bool periodic = true;
  int resort_interval = 2;
  ResortOrder resort_order = ResortOrder::kMorton;
  std::vector<CollisionRecord>* records = nullptr;
  int lattice = 10;             // spheres per side in x and y (6 in z)
  double first_layer = 1.3e-3;  // m, the lowest centres' height
  bool energy = false;
  double max_duration = 2e-5;  // s, the ledger's split (with records)
  // The contact model (default: Hertz-Mindlin, one material), and its batched loops on or off.
  std::optional<ContactModel> model;
  bool batched = true;
  double radius_min = 0.8;   // radii kRadius (radius_min + 0.3 u), u uniform in [0, 1)
  bool uniform = false;      // instead every sphere of radius kRadius (radius_min + 0.15)
  int second_material = -1;  // >= 0: every fifth sphere has this material (the rest 0)
  int wall_material = 0;
};

// 600 spheres (lattice 10) of random radii flying about in a box with a floor, a moving lid
// (plane) and friction: many neighbour-list builds, re-sorts and wall contacts.
std::unique_ptr<Simulation> agitated_box(const BoxSetup& s) {
  SimulationOptions o;
  o.dt = 2e-7;
  o.skin = s.skin;
  o.gravity = {0, 0, -9.81};
  o.threads = s.threads;
  o.resort_interval = s.resort_interval;
  o.resort_order = s.resort_order;
  o.integrate_orientation = true;
  o.track_energy = s.energy;
  o.batched_kernels = s.batched;
  if (s.records) {
    o.ledger.enabled = true;
    o.ledger.max_duration = s.max_duration;
    o.ledger.consumer = [r = s.records](std::span<const CollisionRecord> in) {
      r->insert(r->end(), in.begin(), in.end());
    };
  }
  Domain d;
  d.lo = {0, 0, 0};
  const double side = s.lattice * 2.4e-3;
  d.hi = {side, side, 0.03};
  d.periodic = {s.periodic, s.periodic, false};
  auto sim = std::make_unique<Simulation>(
      d, s.model ? *s.model : single_material<HertzMindlin>(hertz(0.5, 0.6)), o);
  Wall floor;
  floor.geometry = PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  floor.material = s.wall_material;
  sim->add_wall(floor);
  Wall lid;
  lid.geometry = PlaneWall{{0, 0, 0.02}, {0, 0, -1}, 0};
  lid.material = s.wall_material;
  lid.motion.stages.push_back(
      MotionStage{{0.5 * side, 0.5 * side, 0}, {0, 0, 1}, 30.0, 0, {0, 0, -0.5}});
  sim->add_wall(lid);
  int k = 0;
  for (int ix = 0; ix < s.lattice; ++ix)
    for (int iy = 0; iy < s.lattice; ++iy)
      for (int iz = 0; iz < 6; ++iz, ++k) {
        ParticleInit p;
        p.radius =
            kRadius * (s.radius_min + (s.uniform ? 0.15 : 0.3 * counter_uniform(11, 0, k, 9)));
        if (s.second_material >= 0 && k % 5 == 0) p.material = s.second_material;
        p.density = kDensity;
        p.position = {(ix + 0.5) * 2.4e-3, (iy + 0.5) * 2.4e-3, s.first_layer + iz * 2.4e-3};
        for (int a = 0; a < 3; ++a) {
          (&p.velocity.x)[a] = 1.0 * (2 * counter_uniform(11, 0, k, a) - 1);
        }
        sim->add_particle(p);
      }
  return sim;
}

// The shaken 1000-sphere bed of the loop and ledger tests: the benchmark bed (lammps_hertz_history,
// a floor, periodic in x and y), re-sorted every second build, its random velocities times 40
// (0.4 m/s: collisions, sliding, rebuilds, re-sorts, periodic images).
GranularBedSpec shaken_bed_spec(int threads, bool batched, bool energy, bool ledger,
                                double max_duration) {
  GranularBedSpec spec;
  spec.particles = 1000;
  spec.threads = threads;
  spec.track_energy = energy;
  spec.batched_kernels = batched;
  spec.resort_interval = 2;
  spec.ledger = ledger;
  if (ledger) spec.ledger_max_duration = max_duration;
  return spec;
}
std::unique_ptr<Simulation> make_shaken_bed(const GranularBedSpec& spec) {
  auto sim = make_granular_bed(spec);
  for (auto& v : sim->particles().velocity) v = 40.0 * v;
  return sim;
}

// Everything that evolves, by id, as raw bits.
std::vector<double> state_by_id(const Simulation& sim) {
  const auto& p = sim.particles();
  std::vector<double> out;
  for (int64_t id = 0; id < int64_t(p.size()); ++id) {
    const auto i = std::size_t(sim.index_of(id));
    for (const Vec3& v : {p.position[i], p.velocity[i], p.angular_velocity[i], p.force[i]}) {
      out.insert(out.end(), {v.x, v.y, v.z});
    }
    const Quat q = p.orientation[i];
    out.insert(out.end(), {q.w, q.x, q.y, q.z});
  }
  return out;
}

TEST(Reproducibility, BitwiseIdenticalForOneTwoAndThreeThreads) {
  std::vector<std::vector<double>> states;
  std::vector<std::vector<CollisionRecord>> records(3);
  int64_t builds = 0, resorts = 0;
  for (int threads : {1, 2, 3}) {
    BoxSetup s;
    s.threads = threads;
    s.records = &records[threads - 1];
    auto sim = agitated_box(s);
    sim->run(1500);
    states.push_back(state_by_id(*sim));
    builds = sim->statistics().list_builds;
    resorts = sim->statistics().resorts;
  }
  EXPECT_GT(builds, 5);  // the comparison covers rebuilds and re-sorts
  EXPECT_GT(resorts, 2);
  EXPECT_TRUE(bitwise_equal(states[0], states[1]));
  EXPECT_TRUE(bitwise_equal(states[0], states[2]));
  ASSERT_GT(records[0].size(), 50u);
  for (int t = 1; t < 3; ++t) {
    ASSERT_EQ(records[0].size(), records[t].size());
    for (std::size_t k = 0; k < records[0].size(); ++k) {
      ASSERT_EQ(std::memcmp(&records[0][k], &records[t][k], sizeof(CollisionRecord)), 0) << k;
    }
  }
}

TEST(Reproducibility, RowMajorResortOrdersByCellAndStaysBitwiseForAnyThreadCount) {
  // resort_order = kRowMajor sorts the particles by cell, x fastest, then y, then z. After the
  // first build (which re-sorts) the row-major cell index, read in particle order, may only
  // fall where the first step moved a particle across a cell face (it moves 2e-7 m of a 2.6 mm
  // cell: rare); the Morton order (the check's counterpart, so that it can fail) falls at
  // most cells. Runs with 1 and 2 threads stay bitwise equal through rebuilds and re-sorts.
  auto descents = [](const Simulation& sim) {
    const Particles& p = sim.particles();
    double r_max = 0;
    for (double r : p.radius) r_max = std::max(r_max, r);
    const Vec3 L = sim.domain().length();
    const double cut = 2 * r_max + sim.options().skin;
    const int nx = std::max(1, int(L.x / cut)), ny = std::max(1, int(L.y / cut)),
              nz = std::max(1, int(L.z / cut));
    auto cell = [&](double v, double len, int n) {
      return std::clamp(int(std::floor(v / (len / n))), 0, n - 1);
    };
    int falls = 0;
    int64_t last = -1;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 r = p.position[i] - sim.domain().lo;
      const int64_t key =
          (int64_t(cell(r.z, L.z, nz)) * ny + cell(r.y, L.y, ny)) * nx + cell(r.x, L.x, nx);
      falls += key < last;
      last = key;
    }
    return falls;
  };
  std::vector<std::vector<double>> states;
  for (const auto order : {ResortOrder::kRowMajor, ResortOrder::kMorton}) {
    BoxSetup s;
    s.resort_order = order;
    auto sim = agitated_box(s);
    sim->run(1);
    ASSERT_EQ(sim->statistics().resorts, 1);
    if (order == ResortOrder::kRowMajor) {
      EXPECT_LE(descents(*sim), 2);
    } else {
      EXPECT_GT(descents(*sim), 50);
    }
  }
  int64_t resorts = 0;
  for (int threads : {1, 2}) {
    BoxSetup s;
    s.threads = threads;
    s.resort_order = ResortOrder::kRowMajor;
    auto sim = agitated_box(s);
    sim->run(800);
    states.push_back(state_by_id(*sim));
    resorts = sim->statistics().resorts;
  }
  EXPECT_GT(resorts, 2);
  EXPECT_TRUE(bitwise_equal(states[0], states[1]));
}

TEST(Reproducibility, BatchedLammpsLoopEqualsTheGenericLoopBitwise) {
  // lammps_hertz_history with one material runs the batched loop (batch_kernel.h) unless
  // batched_kernels is off. A shaken 1000-sphere bed (speeds 0.4 m/s: collisions, sliding,
  // rebuilds, re-sorts, periodic images), without and with the energy account and the ledger
  // (max_duration 2e-4 s, so that long contacts are split too, and infinite, where the batched
  // loop advances the lives' sums in its sweeps): states, energy accounts and collision records
  // must be bitwise equal, with 1 and 2 threads.
  for (const double max_duration : {0.0, 2e-4, std::numeric_limits<double>::infinity()}) {
    const bool ledger = max_duration > 0;
    std::vector<std::vector<double>> states;
    std::vector<std::vector<CollisionRecord>> records;
    records.reserve(4);  // the consumers hold pointers to its elements
    std::vector<EnergyAccount> energies;
    int64_t builds = 0;
    std::size_t contacts = 0;
    for (auto [threads, batched] :
         {std::pair{1, true}, std::pair{2, true}, std::pair{1, false}, std::pair{2, false}}) {
      GranularBedSpec spec = shaken_bed_spec(threads, batched, ledger, ledger, max_duration);
      records.emplace_back();
      spec.ledger_consumer = [r = &records.back()](std::span<const CollisionRecord> in) {
        r->insert(r->end(), in.begin(), in.end());
      };
      auto sim = make_shaken_bed(spec);
      sim->run(1500);
      states.push_back(state_by_id(*sim));
      energies.push_back(sim->energy());
      builds = sim->statistics().list_builds;
      contacts = sim->neighbors().n_touching();
    }
    EXPECT_GT(builds, 3);
    EXPECT_GT(contacts, 100u);
    for (std::size_t k = 1; k < states.size(); ++k) {
      EXPECT_TRUE(bitwise_equal(states[0], states[k]))
          << "run " << k << ", ledger " << ledger << ", max_duration " << max_duration;
      EXPECT_EQ(std::memcmp(&energies[0], &energies[k], sizeof(EnergyAccount)), 0) << k;
    }
    if (ledger) {
      ASSERT_GT(records[0].size(), 100u);
      for (std::size_t k = 1; k < records.size(); ++k) {
        ASSERT_EQ(records[0].size(), records[k].size()) << k;
        for (std::size_t m = 0; m < records[0].size(); ++m) {
          ASSERT_EQ(std::memcmp(&records[0][m], &records[k][m], sizeof(CollisionRecord)), 0)
              << "run " << k << ", record " << m;
        }
      }
    }
  }
}

TEST(Reproducibility, BatchedLinearLoopEqualsTheGenericLoopBitwise) {
  // The linear law (the mills') runs the batched loop (batch_kernel.h, batch_linear.cc) unless
  // batched_kernels is off: with one material, or with two (balls and walls, as a mill's table)
  // where every sphere has the same one, or with spheres of several. The agitated box (600 spheres
  // of random radii, or of one radius for the loop's monodisperse form; floor and moving lid of
  // material 1; rebuilds, re-sorts, periodic images) with friction, a rolling couple, adhesion and,
  // in one model, a tensile force; and spheres of two materials (every fifth a softer, stickier
  // grain, tensile among its kind; the walls' row the third), where each pair reads its row:
  // states, energy accounts and collision records (split at 2e-5 s, or never, where the loop
  // advances the lives' sums in its scatter) bitwise the generic loop's, with 1 and 2 threads.
  LinearSpringDashpot::Params balls;
  balls.kn = 2e4;
  balls.kt = 0.8 * balls.kn;
  balls.zeta_n = damping_ratio_for_restitution(0.6);
  balls.zeta_t = 0.5 * balls.zeta_n;
  balls.friction = 0.5;
  balls.rolling_friction = 0.05;
  balls.work_of_adhesion = 0.02;
  LinearSpringDashpot::Params walls = balls;
  walls.friction = 0.3;
  walls.rolling_friction = 0.0;
  walls.work_of_adhesion = 0.0;
  // A second kind of sphere (clinker among balls): softer, more damped, stickier, and with a
  // tensile force between its own kind.
  LinearSpringDashpot::Params grains = balls;
  grains.kn = 0.5 * balls.kn;
  grains.kt = 0.3 * grains.kn;
  grains.zeta_n = damping_ratio_for_restitution(0.4);
  grains.friction = 0.7;
  grains.rolling_friction = 0.1;
  grains.work_of_adhesion = 0.05;
  LinearSpringDashpot::Params grains_on_grains = grains;
  grains_on_grains.allow_tensile = true;
  grains_on_grains.rolling_friction = 0.0;
  LinearSpringDashpot::Params tensile = balls;
  tensile.allow_tensile = true;
  tensile.rolling_friction = 0.0;
  tensile.work_of_adhesion = 0.0;
  struct Case {
    std::string name;
    ContactModel model;
    bool uniform;
    int second_material;
  };
  const std::vector<Case> cases = {
      {"two materials", make_contact_model(2, {balls, walls, walls, walls}), false, -1},
      {"two materials, one radius", make_contact_model(2, {balls, walls, walls, walls}), true, -1},
      {"one material, tensile", single_material<LinearSpringDashpot>(tensile), false, -1},
      {"spheres of two materials (a row per pair)",
       make_contact_model(
           3, {balls, grains, walls, grains, grains_on_grains, walls, walls, walls, walls}),
       false, 1},
  };
  for (const Case& c : cases) {
    for (const double max_duration : {2e-5, std::numeric_limits<double>::infinity()}) {
      std::vector<std::vector<double>> states;
      std::vector<std::vector<CollisionRecord>> records;
      records.reserve(4);
      std::vector<EnergyAccount> energies;
      std::size_t touching = SIZE_MAX;
      for (auto [threads, batched] :
           {std::pair{1, true}, std::pair{2, true}, std::pair{1, false}, std::pair{2, false}}) {
        BoxSetup s;
        s.threads = threads;
        s.model = c.model;
        s.batched = batched;
        s.uniform = c.uniform;
        s.radius_min = 1.0;  // radii 1.0-1.3 mm on the 2.4 mm lattice: a dense, busy box
        s.second_material = c.second_material;
        s.wall_material = n_materials(c.model) - 1;
        s.energy = true;
        s.max_duration = max_duration;
        records.emplace_back();
        s.records = &records.back();
        auto sim = agitated_box(s);
        sim->run(6000);
        states.push_back(state_by_id(*sim));
        energies.push_back(sim->energy());
        EXPECT_GT(sim->statistics().list_builds, 5) << c.name;
        EXPECT_GT(sim->statistics().resorts, 2) << c.name;
        touching = std::min(touching, sim->neighbors().n_touching());
      }
      EXPECT_GT(touching, 40u) << c.name;
      for (std::size_t k = 1; k < states.size(); ++k) {
        EXPECT_TRUE(bitwise_equal(states[0], states[k]))
            << c.name << ", run " << k << ", max_duration " << max_duration;
        EXPECT_EQ(std::memcmp(&energies[0], &energies[k], sizeof(EnergyAccount)), 0)
            << c.name << ", run " << k;
      }
      ASSERT_GT(records[0].size(), 100u) << c.name;
      for (std::size_t k = 1; k < records.size(); ++k) {
        ASSERT_EQ(records[0].size(), records[k].size()) << c.name << ", run " << k;
        for (std::size_t m = 0; m < records[0].size(); ++m) {
          ASSERT_EQ(std::memcmp(&records[0][m], &records[k][m], sizeof(CollisionRecord)), 0)
              << c.name << ", run " << k << ", record " << m;
        }
      }
    }
  }
}

TEST(Reproducibility, KicksAndDriftInTheParallelPassAreBitwiseTheSeparateSweeps) {
  // With more than one thread the force pass does the next step's kicks and drift where each
  // thread's forces are final (simulation.cc, force_pass). The chute has no walls: a thread t > 0
  // advances its particles that no earlier thread reads right after its pair pass and its
  // gathered ones after pass 2, thread 0 a measured share of its own in each; with the energy
  // account all after pass 2, by blocks (below, with walls). 1 thread (the separate sweep)
  // against 2 and 3, with rebuilds and re-sorts, the batched and the generic pair loop, plain,
  // with the ledger, and with the ledger and the energy account: states, energy accounts and
  // records bitwise equal. Were a particle advanced while another thread still read it, or
  // before its force was final, they would differ.
  for (const int mode : {0, 1, 2}) {
    const bool ledger = mode > 0, energy = mode == 2;
    for (const bool batched : {true, false}) {
      std::vector<std::vector<double>> states;
      std::vector<EnergyAccount> energies;
      std::vector<std::vector<CollisionRecord>> records;
      records.reserve(3);  // the consumers hold pointers to its elements
      for (int threads : {1, 2, 3}) {
        GranularChuteSpec spec;
        spec.particles = 2000;
        spec.threads = threads;
        spec.resort_interval = 2;
        spec.batched_kernels = batched;
        spec.track_energy = energy;
        spec.ledger = ledger;
        records.emplace_back();
        spec.ledger_consumer = [r = &records.back()](std::span<const CollisionRecord> in) {
          r->insert(r->end(), in.begin(), in.end());
        };
        auto sim = make_granular_chute(spec);
        sim->run(1200);
        states.push_back(state_by_id(*sim));
        energies.push_back(sim->energy());
        EXPECT_GT(sim->statistics().list_builds, 5);
        EXPECT_GT(sim->statistics().resorts, 2);
        // All but the run's last step; not with 1 thread. With the energy account only where
        // the balancer's ranges happen to end at block ends (2784 spheres are 6 blocks of 512:
        // they mostly end inside one, and where depends on the measured times; under ASan they
        // once sat at a block end for one interval of 49 steps), so at most that.
        const int64_t advances = sim->statistics().advances_in_pass;
        if (threads == 1) {
          EXPECT_EQ(advances, 0);
        } else if (!energy) {
          EXPECT_EQ(advances, 1199);
        } else {
          EXPECT_LE(advances, 1199);
        }
      }
      for (std::size_t k = 1; k < states.size(); ++k) {
        EXPECT_TRUE(bitwise_equal(states[0], states[k]))
            << "threads " << k + 1 << ", mode " << mode << ", batched " << batched;
        EXPECT_EQ(std::memcmp(&energies[0], &energies[k], sizeof(EnergyAccount)), 0) << k;
        ASSERT_EQ(records[0].size(), records[k].size()) << k;
        for (std::size_t m = 0; m < records[0].size(); ++m) {
          ASSERT_EQ(std::memcmp(&records[0][m], &records[k][m], sizeof(CollisionRecord)), 0)
              << "threads " << k + 1 << ", record " << m;
        }
      }
      if (ledger) {
        EXPECT_GT(records[0].size(), 100u);
      }
    }
  }
  // With walls the pass advances after them, where each thread's walls are those of its own
  // blocks: the agitated box with 54 x 54 x 6 = 17 496 spheres (35 blocks of 512, enough for
  // ranges at block ends), its lowest layer on the floor from the start and not re-sorted, so
  // that the floor touches the spheres of both threads (the ranges split x), without and with
  // the energy account (the generic pair loop: hertz_mindlin).
  for (const bool energy : {false, true}) {
    std::vector<std::vector<double>> states;
    std::vector<EnergyAccount> energies;
    for (int threads : {1, 2}) {
      BoxSetup s;
      s.threads = threads;
      s.lattice = 54;
      s.first_layer = 1.05e-3;
      s.resort_interval = 0;
      s.energy = energy;
      auto sim = agitated_box(s);
      sim->run(300);
      states.push_back(state_by_id(*sim));
      energies.push_back(sim->energy());
      EXPECT_EQ(sim->statistics().advances_in_pass, threads == 1 ? 0 : 299);
      EXPECT_LT(sim->wall_load(0).force.z, 0.0);  // spheres press on the floor
    }
    EXPECT_TRUE(bitwise_equal(states[0], states[1])) << "energy " << energy;
    EXPECT_EQ(std::memcmp(&energies[0], &energies[1], sizeof(EnergyAccount)), 0);
  }
}

TEST(Reproducibility, RestartFromCheckpointContinuesBitForBit) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("clinker_dem_checkpoint_test_" + std::to_string(::getpid()) + ".bin");
  BoxSetup s;
  auto straight = agitated_box(s);
  straight->run(1200);
  auto first = agitated_box(s);
  first->run(500);
  first->write_checkpoint(path);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  auto resumed = agitated_box(s);  // same config; the checkpoint replaces the state
  resumed->read_checkpoint(path);
  EXPECT_EQ(resumed->step_count(), 500);
  resumed->run(700);
  std::filesystem::remove(path);
  EXPECT_TRUE(bitwise_equal(state_by_id(*straight), state_by_id(*resumed)));
  EXPECT_EQ(straight->time(), resumed->time());
}

TEST(Reproducibility, ResultsDoNotDependOnTheSkin) {
  // Without periodic wrapping or re-sorting, the skin only changes which non-touching pairs are
  // listed and when the list is rebuilt; touching pairs are summed in the same order and their
  // tangential history is carried over, so the results are bitwise equal.
  std::vector<std::vector<double>> states;
  std::vector<int64_t> builds;
  for (double skin : {0.02 * kRadius, 0.3 * kRadius}) {
    BoxSetup s;
    s.skin = skin;
    s.periodic = false;
    s.resort_interval = 0;
    auto sim = agitated_box(s);
    sim->run(1500);
    states.push_back(state_by_id(*sim));
    builds.push_back(sim->statistics().list_builds);
  }
  EXPECT_GT(builds[0], 3 * builds[1]);
  EXPECT_TRUE(bitwise_equal(states[0], states[1]));
}

TEST(Reproducibility, ParticlesAddedDuringARunJoinIt) {
  // Inserting particles between runs (a mill fed in batches) keeps the others' tangential
  // history: the springs' total elongation is what it was, give or take one step's change; a
  // reset would leave only one step's increments (~1e-2 of it).
  BoxSetup s;
  s.resort_interval = 0;
  auto sim = agitated_box(s);
  sim->run(1500);
  auto total_shear = [&] {
    double sum = 0;
    const auto& nl = sim->neighbors();
    for (std::size_t k = 0; k < nl.n_slots(); ++k) sum += norm(nl.spring(k));
    return sum;
  };
  const double before = total_shear();
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.position = {0.012, 0.012, 0.018};
  sim->add_particle(p);
  sim->run(1);
  EXPECT_EQ(sim->particles().size(), 601u);
  EXPECT_GT(before, 0);
  EXPECT_NEAR(total_shear() / before, 1.0, 0.1);
}

TEST(Ledger, LongContactsAreSplitIntoPiecesOfAtMostMaxDuration) {
  // A sphere resting on the floor for 1 ms with max_duration 0.1 ms: 10 pieces, all continued,
  // each of duration max_duration (to one step), with the dissipation of its own interval.
  SimulationOptions o;
  o.dt = 1e-6;
  o.skin = 0.1 * kRadius;
  o.gravity = {0, 0, -9.81};
  std::vector<CollisionRecord> records;
  o.ledger.enabled = true;
  o.ledger.max_duration = 1e-4;
  o.ledger.consumer = [&](std::span<const CollisionRecord> r) {
    records.insert(records.end(), r.begin(), r.end());
  };
  Simulation sim(open_box(0.01), single_material<HertzMindlin>(hertz(0.5, 0.5)), o);
  Wall floor;
  floor.geometry = PlaneWall{{0, 0, -0.005}, {0, 0, 1}, 0};
  floor.group = 7;
  sim.add_wall(floor);
  ParticleInit p;
  p.radius = kRadius;
  p.density = kDensity;
  p.group = 3;
  // At its static Hertz overlap, so that it rests without bouncing.
  const double overlap =
      std::pow(sphere_mass() * 9.81 / (4.0 / 3.0 * kEStar * std::sqrt(kRadius)), 2.0 / 3.0);
  p.position = {0, 0, -0.005 + kRadius - overlap};
  sim.add_particle(p);
  sim.run(1050);  // 1.05 ms: ten whole pieces (the last 0.05 ms is still open)
  ASSERT_EQ(records.size(), 10u);
  for (const auto& r : records) {
    EXPECT_TRUE(r.continued);
    EXPECT_EQ(r.group_a, 3);
    EXPECT_EQ(r.group_b, 7);
    EXPECT_EQ(r.id_b, -1);
    EXPECT_NEAR(r.end_time - r.start_time, 1e-4, 1.01e-6);
  }
}

TEST(Ledger, AWindowsDissipationIsItsRecordsPlusTheChangeInTheLivesBitwiseForAnyThreadCount) {
  // Without the energy account the ledger keeps no per-step sum: a window's dissipation is the
  // totals of the records streamed in it plus live_dissipation() at its end minus at its start.
  // A shaken 1000-sphere bed on its floor (pairs and a wall; rebuilds, re-sorts), whole and
  // split contacts: that figure must equal the account's sum of last_step_dissipation over the
  // window to round-off (1e-9 relative: the two sum the same terms in other orders), and be
  // bitwise the same with 1 and 2 threads, the batched and the generic loop, with and without
  // the account.
  for (const double max_duration : {std::numeric_limits<double>::infinity(), 2e-4}) {
    std::vector<double> windows;
    double account_window = 0;
    for (auto [threads, batched, energy] :
         {std::tuple{1, true, true}, std::tuple{1, true, false}, std::tuple{2, true, false},
          std::tuple{1, false, false}, std::tuple{2, false, false}}) {
      GranularBedSpec spec = shaken_bed_spec(threads, batched, energy, true, max_duration);
      bool in_window = false;
      double recorded = 0;
      std::size_t records = 0;
      spec.ledger_consumer = [&](std::span<const CollisionRecord> in) {
        if (!in_window) return;
        for (const CollisionRecord& r : in) recorded += r.normal_dissipated + r.shear_dissipated;
        records += in.size();
      };
      auto sim = make_shaken_bed(spec);
      sim->run(300);
      const double live_start = sim->live_dissipation();
      in_window = true;
      double step_sums = 0;
      for (int k = 0; k < 900; ++k) {
        sim->step();
        step_sums += sim->last_step_dissipation();
      }
      const double window = recorded + sim->live_dissipation() - live_start;
      windows.push_back(window);
      EXPECT_GT(records, 100u);
      EXPECT_GT(live_start, 0.0);
      if (energy) {
        account_window = step_sums;
        EXPECT_GT(step_sums, 0.0);
        EXPECT_NEAR(window, step_sums, 1e-9 * step_sums) << "max_duration " << max_duration;
      } else {
        EXPECT_EQ(step_sums, 0.0);  // no per-step sum without the account
      }
    }
    EXPECT_GT(account_window, 0.0);
    for (std::size_t k = 1; k < windows.size(); ++k) {
      EXPECT_EQ(std::memcmp(&windows[0], &windows[k], sizeof(double)), 0)
          << "run " << k << ", max_duration " << max_duration << ": " << windows[0] << " vs "
          << windows[k];
    }
  }
}

}  // namespace
}  // namespace clinker::dem
