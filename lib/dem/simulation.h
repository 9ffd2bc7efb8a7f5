// clinker::dem::Simulation: spheres, walls and contacts advanced by velocity Verlet.
//
// One step (the same order as LAMMPS's run with fix nve/sphere):
//   v += (dt/2) f/m,  ω += (dt/2) τ/I,  x += dt v,  q ← exp(dt ω/2) q,  t += dt;
//   if some particle moved more than skin/2 since the last build: wrap into the periodic box,
//     (every `resort_interval` builds: re-sort by cell, `resort_order`), rebuild the list;
//   f, τ ← contacts (pairs, then gravity, then walls in order), then every ForceContributor;
//   v += (dt/2) f/m,  ω += (dt/2) τ/I.
// The first step starts with a force evaluation that does not advance the tangential springs.
//
// Threads (OpenMP, `threads`): every result is bitwise identical for any thread count. Pair
// forces go to particle i in its list order and to j through a reverse list in ascending i,
// which is exactly the order of the serial loop; reductions over particles use fixed blocks.
//
// Extension points for other modules:
//   - ForceContributor: forces that are not contacts (lib/fracture's beams between bonded
//     spheres, drag, ...), called once per force evaluation with full access to the state;
//   - walls with any RigidMotion (lib/mill's planetary bowl and drum), with their loads;
//   - the collision ledger's consumer (lib/mill's spectra).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "dem/contact_laws.h"
#include "dem/ledger.h"
#include "dem/neighbor_list.h"
#include "dem/particles.h"
#include "dem/walls.h"

namespace clinker::dem {

class Simulation;
class CheckpointState;
namespace internal {
struct PairBatch;
struct AdvanceStep;
}  // namespace internal

class ForceContributor {
 public:
  virtual ~ForceContributor() = default;
  // Adds to sim.particles().force / .torque. Must be deterministic for a given state (sum in a
  // fixed order, not in thread order).
  virtual void add_forces(Simulation& sim) = 0;
  // Smallest period of the oscillations this contributor adds (s), for the stability check.
  virtual double smallest_period(const Simulation& sim) const;
  // Energy it stores (J), for the energy account.
  virtual double stored_energy(const Simulation& sim) const;
  // The particles were re-sorted: new index k holds old index order[k].
  virtual void particles_reordered(const std::vector<uint32_t>& order);
  // The neighbour list was rebuilt: the contributor may mark slots in list.excluded (already
  // sized and zeroed) whose pairs must not interact by contact, and may clear marks later.
  virtual void neighbor_list_built(NeighborList& list);
  // The simulation was restored from a checkpoint (after every CheckpointState's restore): the
  // list, with its exclusion marks, is the one that was saved. A contributor that keeps a
  // pointer to the list takes it here. State of its own goes in the checkpoint through
  // CheckpointState (dem/checkpoint.h).
  virtual void checkpoint_restored(NeighborList& list);
};

// Order of the cells when the particles are re-sorted (stable within a cell). Morton: a
// space-filling curve, local in every direction. Row-major: x fastest, then y, then z (the order
// of LAMMPS's atom sort): the half list's partners of a cell then lie in its row and in the
// rows just after it, a few streams that the hardware prefetches, which suits a layered flow
// (the chute: measured in docs/dem.md, "The chute").
enum class ResortOrder { kMorton, kRowMajor };

struct SimulationOptions {
  double dt = 0;                      // s
  Vec3 gravity;                       // m/s²
  double skin = 0;                    // m, Verlet skin
  int threads = 1;                    // OpenMP threads for this simulation
  int resort_interval = 0;            // re-sort every this many list builds; 0 never
  double stability_fraction = 0.2;    // warn when dt > this × smallest period
  bool track_energy = false;          // keep the energy account (per-contact energy terms)
  bool integrate_orientation = true;  // advance the quaternions (bonds need them)
  LedgerOptions ledger;
  // Use the batched pair loop where it applies (lammps_hertz_history, one material); off, the
  // generic loop (bitwise the same results; tests compare the two).
  bool batched_kernels = true;
  // The cells' order when `resort_interval` re-sorts the particles.
  ResortOrder resort_order = ResortOrder::kMorton;
};

// Energy account (J). balance() stays constant when the bookkeeping is closed.
struct EnergyAccount {
  double kinetic = 0;
  double elastic = 0;  // normal springs of the contacts in force now, plus contributors
  double normal_dissipated = 0;
  double shear_dissipated = 0;
  double gravity_work = 0;  // work gravity did on the particles
  double wall_work = 0;     // work the walls did on the particles
  double balance() const {
    return kinetic + elastic + normal_dissipated + shear_dissipated - gravity_work - wall_work;
  }
};

// Bytes held by a simulation, by what they scale with (container capacities).
struct MemoryUse {
  std::size_t per_particle = 0;  // arrays sized by the number of particles (walls' histories too)
  std::size_t per_slot = 0;      // arrays sized by the neighbour-list slots
  std::size_t per_contact = 0;   // arrays sized by the touching contacts (ξ, ledger, outputs)
  std::size_t other = 0;         // cell grid, per-thread scratch, per-block reductions
  std::size_t total() const { return per_particle + per_slot + per_contact + other; }
};

struct RunStatistics {
  int64_t steps = 0;
  int64_t list_builds = 0;
  int64_t resorts = 0;
  int64_t advances_in_pass = 0;  // steps whose kicks and drift the parallel force pass did
};

class Simulation {
 public:
  Simulation(Domain domain, ContactModel model, SimulationOptions options);
  ~Simulation();

  Particles& particles() { return particles_; }
  const Particles& particles() const { return particles_; }
  std::size_t add_particle(const ParticleInit& p);
  std::size_t add_wall(Wall wall);
  // A contributor that is also a CheckpointState is registered for checkpoints too.
  void add_contributor(std::shared_ptr<ForceContributor> contributor);
  // State of another module kept in the checkpoint (dem/checkpoint.h); one of the same name
  // replaces the earlier one.
  void add_checkpoint_state(std::shared_ptr<CheckpointState> state);
  void remove_checkpoint_state(const std::string& name);
  // Digest of the config the run was built from; written into checkpoints, and a checkpoint
  // with another is refused (docs/dem.md, "Checkpoints").
  void set_checkpoint_identity(std::string identity) { checkpoint_identity_ = std::move(identity); }
  const std::string& checkpoint_identity() const { return checkpoint_identity_; }

  void step();
  void run(int64_t steps);

  double time() const { return time_; }
  int64_t step_count() const { return step_; }
  const Domain& domain() const { return domain_; }
  const SimulationOptions& options() const { return options_; }
  const ContactModel& model() const { return model_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const WallLoad& wall_load(std::size_t w) const { return wall_loads_[w]; }
  const NeighborList& neighbors() const { return list_; }
  const EnergyAccount& energy() const { return energy_; }
  const RunStatistics& statistics() const { return stats_; }
  // Index of the particle with this id (after re-sorting too); -1 if none.
  int64_t index_of(int64_t id) const;
  // Dissipation summed over all contacts during the last step (J), with the energy account on
  // (it costs the account's per-particle terms at every step).
  double last_step_dissipation() const { return last_step_dissipation_; }
  // With the ledger on: what the contacts in force have dissipated so far in their lives (J;
  // pairs in slot order, then walls by wall and particle: the same for every thread count).
  // The dissipation of a window is the totals of the records streamed in it plus this at its
  // end minus this at its start: one sweep over the contacts per reading, instead of the
  // account's per-particle terms at every step. NaN without the ledger.
  double live_dissipation() const;
  // Smallest contact period estimate (s) and the stability check's verdict.
  double smallest_period() const;
  // Bytes held (the memory budget): memory_use().total().
  std::size_t bytes() const;
  MemoryUse memory_use() const;

  // Checkpoints: the whole state, so that a restarted run continues bit for bit, with the
  // registered CheckpointStates. Written atomically (name.tmp, then rename). Reading needs a
  // simulation built from the same config (same identity, particles, walls, contributors, dt);
  // it throws ConfigError or FileError naming the file otherwise, and leaves the simulation
  // unusable after an error.
  void write_checkpoint(const std::filesystem::path& path) const;
  void read_checkpoint(const std::filesystem::path& path);

 private:
  void setup();
  void rebuild();
  // With `advance`, the parallel pass may also do the next step's kicks and drift (kick_drift(2,
  // true)): returns whether it did, with the largest squared displacement since the build in
  // advanced_moved2_.
  bool compute_forces(bool update_history, bool advance = false);
  // Half kick, then (if `drift`) the preceding half kick of the next step, the drift and the
  // orientation update; returns the largest squared displacement since the last build.
  double kick_drift(int kicks, bool drift);
  internal::AdvanceStep advance_step(int kicks, bool drift) const;
  template <class Table, bool kOne, bool kEnergy, bool kLedger>
  bool force_pass(const Table& table, bool update_history, bool advance,
                  std::vector<std::vector<CollisionRecord>>& records);
  void resort();
  void check_stability();

  Domain domain_;
  ContactModel model_;
  SimulationOptions options_;
  Particles particles_;
  std::vector<Wall> walls_;
  std::vector<WallLoad> wall_loads_;
  std::vector<Pose> wall_poses_;
  struct WallHistory {
    std::vector<uint8_t> touch;
    std::vector<Vec3> shear;
    std::vector<ContactLife> life;
  };
  std::vector<WallHistory> wall_history_;
  std::vector<std::shared_ptr<ForceContributor>> contributors_;
  std::vector<std::shared_ptr<CheckpointState>> checkpoint_states_;
  std::string checkpoint_identity_;
  NeighborList list_;
  std::vector<Vec3> built_position_;
  // Parallel form's pass-1 outputs (force_kernels.h, ContactOut): 2 Vec3 per gathered slot.
  std::vector<Vec3> pair_out_;
  // Parallel form: each thread's first block and first particle, then the ends.
  std::vector<std::size_t> block_range_, range_begin_;
  int64_t ranges_at_build_ = -1;  // the list build the ranges were estimated at
  // For balance_ranges: each block's cost factor; each thread's busy seconds in the force pass
  // and its range's estimated work since the last split, over busy_steps_ steps.
  std::vector<double> block_factor_, thread_busy_, range_work_;
  int64_t busy_steps_ = 0;
  // The parallel pass: how many threads have finished pass 1 this step (force_pass).
  std::atomic<int> pass1_done_{0};
  void balance_ranges(int threads);
  std::vector<ContactStarts> contact_starts_;      // per thread (neighbor_list.h)
  std::vector<std::size_t> commit_at_;             // per thread (NeighborList::grow_contacts)
  std::vector<internal::PairBatch> pair_batches_;  // per-thread scratch of the batched loop
  std::vector<double> particle_energy_;            // per-particle scratch for deterministic sums
  std::vector<int64_t> id_index_;
  std::vector<std::vector<CollisionRecord>> thread_records_;
  std::vector<WallLoad> wall_block_loads_;
  // The smallest period the stability check last warned about (0: none yet), so that a run
  // whose list is rebuilt thousands of times warns once, and again only if it gets worse.
  double stability_warned_period_ = 0;
  std::vector<double> moved_, work_;
  std::vector<double> energy_blocks_;  // per block: the energy terms' partial sums
  EnergyAccount energy_;
  RunStatistics stats_;
  double time_ = 0;
  int64_t step_ = 0;
  bool set_up_ = false;
  bool need_resort_ = false;
  double last_step_dissipation_ = 0;
  double advanced_moved2_ = 0;
  double last_wall_power_ = 0;
};

}  // namespace clinker::dem
