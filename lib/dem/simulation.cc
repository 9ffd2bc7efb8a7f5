#include "dem/simulation.h"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <type_traits>

#include "core/check.h"
#include "core/error.h"
#include "dem/advance.h"
#include "dem/batch_kernel.h"
#include "dem/checkpoint.h"
#include "dem/force_kernels.h"
#include "dem/wide.h"

namespace clinker::dem {

double ForceContributor::smallest_period(const Simulation&) const {
  return std::numeric_limits<double>::infinity();
}
double ForceContributor::stored_energy(const Simulation&) const { return 0.0; }
void ForceContributor::particles_reordered(const std::vector<uint32_t>&) {}
void ForceContributor::neighbor_list_built(NeighborList&) {}
void ForceContributor::checkpoint_restored(NeighborList&) {}

namespace {

constexpr std::size_t kBlock = 512;  // particles per block of the fixed-order reductions

void check_options(const SimulationOptions& o, const Domain& d) {
  auto fail = [](const std::string& what) { throw ConfigError("dem simulation: " + what); };
  if (!(o.dt > 0)) fail(fmt::format("dt = {} s: must be > 0", o.dt));
  if (!(o.skin >= 0)) fail(fmt::format("skin = {} m: must be >= 0", o.skin));
  if (o.threads < 1) fail(fmt::format("threads = {}: must be >= 1", o.threads));
  if (o.resort_interval < 0)
    fail(fmt::format("resort_interval = {}: must be >= 0", o.resort_interval));
  if (!(o.stability_fraction > 0 && o.stability_fraction <= 0.2)) {
    fail(fmt::format("stability_fraction = {}: must be in (0, 0.2]", o.stability_fraction));
  }
  if (!(d.hi.x > d.lo.x && d.hi.y > d.lo.y && d.hi.z > d.lo.z)) {
    fail("domain: hi must exceed lo in every axis");
  }
  if (o.ledger.enabled && !o.ledger.consumer) fail("ledger enabled without a consumer");
  if (o.ledger.enabled && !(o.ledger.max_duration > 0)) {
    fail(fmt::format("ledger max_duration = {} s: must be > 0", o.ledger.max_duration));
  }
}

uint32_t spread_bits(uint32_t v) {  // 10 bits → every third bit
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x030000ff;
  v = (v | (v << 8)) & 0x0300f00f;
  v = (v | (v << 4)) & 0x030c30c3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

template <class F>
void parallel_blocks(int threads, std::size_t n, F&& body) {
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  if (threads == 1) {
    for (std::size_t b = 0; b < blocks; ++b) body(b, b * kBlock, std::min(n, (b + 1) * kBlock));
    return;
  }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t b = 0; b < blocks; ++b) body(b, b * kBlock, std::min(n, (b + 1) * kBlock));
}

}  // namespace

Simulation::Simulation(Domain domain, ContactModel model, SimulationOptions options)
    : domain_(domain), model_(std::move(model)), options_(std::move(options)) {
  check_options(options_, domain_);
}

Simulation::~Simulation() = default;

std::size_t Simulation::add_particle(const ParticleInit& p) {
  const std::size_t i = particles_.add(p);
  for (auto& h : wall_history_) {
    h.touch.push_back(0);
    h.shear.push_back({});
    if (options_.ledger.enabled) h.life.push_back({});
  }
  set_up_ = false;
  return i;
}

std::size_t Simulation::add_wall(Wall wall) {
  walls_.push_back(std::move(wall));
  WallHistory h;
  h.touch.assign(particles_.size(), 0);
  h.shear.assign(particles_.size(), {});
  if (options_.ledger.enabled) h.life.assign(particles_.size(), {});
  wall_history_.push_back(std::move(h));
  wall_loads_.emplace_back();
  wall_poses_.emplace_back();
  set_up_ = false;
  return walls_.size() - 1;
}

void Simulation::add_contributor(std::shared_ptr<ForceContributor> contributor) {
  if (auto state = std::dynamic_pointer_cast<CheckpointState>(contributor)) {
    add_checkpoint_state(std::move(state));
  }
  contributors_.push_back(std::move(contributor));
}

void Simulation::add_checkpoint_state(std::shared_ptr<CheckpointState> state) {
  CLINKER_CHECK(state != nullptr);
  const std::string name = state->checkpoint_name();
  for (auto& s : checkpoint_states_) {
    if (s->checkpoint_name() == name) {
      s = std::move(state);
      return;
    }
  }
  checkpoint_states_.push_back(std::move(state));
}

void Simulation::remove_checkpoint_state(const std::string& name) {
  std::erase_if(checkpoint_states_, [&](const auto& s) { return s->checkpoint_name() == name; });
}

int64_t Simulation::index_of(int64_t id) const {
  if (id < 0 || id >= int64_t(id_index_.size())) return -1;
  return id_index_[id];
}

void Simulation::setup() {
  // Particles were added one by one: drop the growth slack of the arrays (up to 2x).
  Particles& p = particles_;
  auto fit = [](auto& v) { v.shrink_to_fit(); };
  fit(p.position), fit(p.velocity), fit(p.angular_velocity), fit(p.force), fit(p.torque);
  fit(p.orientation), fit(p.radius), fit(p.mass), fit(p.inv_mass), fit(p.inv_inertia);
  fit(p.material), fit(p.group), fit(p.id);
  for (auto& h : wall_history_) fit(h.touch), fit(h.shear), fit(h.life);
  built_position_.resize(particles_.size());
  rebuild();
  compute_forces(false);
  if (options_.track_energy) energy_.kinetic = particles_.kinetic_energy();
  check_stability();
  set_up_ = true;
}

void Simulation::step() { run(1); }

void Simulation::run(int64_t steps) {
  if (steps <= 0) return;
  if (!set_up_) setup();
  const double half_skin = 0.5 * options_.skin;
  double moved2 = 0;
  bool advanced = false;  // the last force pass has done this step's kicks and drift
  for (int64_t k = 0; k < steps; ++k) {
    // The closing half kick of step k-1 and the opening one of step k run in one pass; the
    // arithmetic is the same as two passes.
    if (!advanced) moved2 = kick_drift(k == 0 ? 1 : 2, true);
    time_ += options_.dt;
    if (moved2 > half_skin * half_skin) rebuild();
    // The parallel pass may do the next step's kicks and drift too; not at the last step, so
    // that a run ends with the velocities of its last time.
    advanced = compute_forces(true, k + 1 < steps);
    if (advanced) moved2 = advanced_moved2_;
    stats_.advances_in_pass += advanced;
    ++step_;
    ++stats_.steps;
  }
  kick_drift(1, false);
  if (options_.track_energy) energy_.kinetic = particles_.kinetic_energy();
}

internal::AdvanceStep Simulation::advance_step(int kicks, bool drift) const {
  internal::AdvanceStep s;
  s.dt = options_.dt;
  s.kick_dt = 0.5 * options_.dt;
  s.kicks = kicks;
  s.drift = drift;
  s.orient = options_.integrate_orientation && drift;
  s.energy = options_.track_energy && drift;
  s.gravity = options_.gravity;
  s.built = built_position_.data();
  return s;
}

double Simulation::kick_drift(int kicks, bool drift) {
  Particles& p = particles_;
  const internal::AdvanceStep step = advance_step(kicks, drift);
  const bool energy = step.energy;
  // Particles [b, e): returns the largest squared displacement since the build; adds the work of
  // gravity to g_work (with the energy account).
  auto advance = [&](std::size_t b, std::size_t e, double& g_work) {
    return internal::advance_range(p, step, b, e, g_work);
  };
  const int threads = options_.threads;
  const std::size_t n = p.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  moved_.assign(std::max(blocks, std::size_t(threads)), 0.0);
  work_.assign(blocks, 0.0);
  auto advance_blocks = [&](std::size_t first, std::size_t last) {
    for (std::size_t blk = first; blk < last; ++blk) {
      double g_work = 0;
      moved_[blk] = advance(blk * kBlock, std::min(n, (blk + 1) * kBlock), g_work);
      work_[blk] = g_work;
    }
  };
  const bool ranges = threads > 1 && range_begin_.size() == std::size_t(threads) + 1 &&
                      range_begin_.back() == n && block_range_.size() == range_begin_.size() &&
                      block_range_.back() == blocks;
  if (ranges && !energy) {
    // Each thread advances the particles of its last pair pass, whose forces are in its cache,
    // and the pass reduces only a maximum, which any split gives exactly.
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      double unused = 0;
      moved_[t] = advance(range_begin_[t], range_begin_[t + 1], unused);
    }
  } else if (ranges) {
    // With the energy account each block's work of gravity is one chain: whole blocks.
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      advance_blocks(block_range_[t], block_range_[t + 1]);
    }
  } else if (threads > 1) {
    parallel_blocks(threads, n, [&](std::size_t blk, std::size_t, std::size_t) {
      advance_blocks(blk, blk + 1);
    });
  } else {
    advance_blocks(0, blocks);
  }
  double m2 = 0;
  for (double v : moved_) m2 = std::max(m2, v);
  if (energy) {
    for (double w : work_) energy_.gravity_work += w;
  }
  return m2;
}

void Simulation::rebuild() {
  Particles& p = particles_;
  const Vec3 L = domain_.length();
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3& x = p.position[i];
    if (domain_.periodic[0]) {
      while (x.x >= domain_.hi.x) x.x -= L.x;
      while (x.x < domain_.lo.x) x.x += L.x;
    }
    if (domain_.periodic[1]) {
      while (x.y >= domain_.hi.y) x.y -= L.y;
      while (x.y < domain_.lo.y) x.y += L.y;
    }
    if (domain_.periodic[2]) {
      while (x.z >= domain_.hi.z) x.z -= L.z;
      while (x.z < domain_.lo.z) x.z += L.z;
    }
  }
  std::vector<uint32_t> order;
  if (options_.resort_interval > 0 && stats_.list_builds % options_.resort_interval == 0) {
    // Morton or row-major order of the cells (up to 1023 per axis), stable within a cell.
    double r_max = 0;
    for (double r : p.radius) r_max = std::max(r_max, r);
    const double cell_size = 2 * r_max + options_.skin;
    const std::array<int, 3> cells = {std::clamp(int(L.x / cell_size), 1, 1023),
                                      std::clamp(int(L.y / cell_size), 1, 1023),
                                      std::clamp(int(L.z / cell_size), 1, 1023)};
    const double cell[3] = {L.x / cells[0], L.y / cells[1], L.z / cells[2]};
    std::vector<uint32_t> key(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 r = p.position[i] - domain_.lo;
      auto c = [&](double v, int d) {
        return uint32_t(std::clamp(int(std::floor(v / cell[d])), 0, cells[d] - 1));
      };
      if (options_.resort_order == ResortOrder::kRowMajor) {
        key[i] = (c(r.z, 2) * uint32_t(cells[1]) + c(r.y, 1)) * uint32_t(cells[0]) + c(r.x, 0);
      } else {
        key[i] =
            spread_bits(c(r.x, 0)) | (spread_bits(c(r.y, 1)) << 1) | (spread_bits(c(r.z, 2)) << 2);
      }
    }
    order.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) order[i] = uint32_t(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return key[a] < key[b]; });
    p.permute(order);
    for (auto& h : wall_history_) {
      auto apply = [&](auto& v) {
        if (v.empty()) return;
        auto out = v;
        for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
        v.swap(out);
      };
      apply(h.touch);
      apply(h.shear);
      apply(h.life);
    }
    for (auto& c : contributors_) c->particles_reordered(order);
    ++stats_.resorts;
  }
  list_.build(p, domain_, options_.skin, options_.threads, order, options_.ledger.enabled);
  built_position_ = p.position;
  list_.excluded.clear();
  if (!contributors_.empty()) {
    list_.excluded.assign(list_.n_slots(), 0);
    for (auto& c : contributors_) c->neighbor_list_built(list_);
  }
  int64_t max_id = -1;
  for (int64_t id : p.id) max_id = std::max(max_id, id);
  id_index_.assign(std::size_t(max_id + 1), -1);
  for (std::size_t i = 0; i < p.size(); ++i) id_index_[p.id[i]] = int64_t(i);
  ++stats_.list_builds;
  if (set_up_) check_stability();
}

void Simulation::balance_ranges(int threads) {
  // The pair pass's thread ranges split the estimated work evenly. The work of a block is
  // estimated at each list build as 2 per particle, 1 per slot and 8 more per touching slot (a
  // touching pair runs the law: with equal slots, the mill slice's thread holding the bed at
  // the bottom took 1.8x the time of the one holding the flying balls), times the block's cost
  // factor: the busy time per unit of estimated work measured, since the last split, on the
  // thread that held the block, relative to all threads' (averaged with the previous factor and
  // kept within [1/4, 4], so that one disturbed interval on a shared machine moves the split
  // little). Ranges end inside blocks when there are fewer than 16 blocks per thread (the
  // chamber-1 mill slice has 7); the walls keep whole blocks (the wall loads reduce in the same
  // blocks for every thread count). Any split gives the same results.
  const std::size_t n = particles_.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<double> weight(blocks, 0.0);
  const uint32_t* contact = list_.contact.data();
  parallel_blocks(threads, n, [&](std::size_t b, std::size_t first, std::size_t last) {
    const uint32_t slot_begin = list_.offset[first], slot_end = list_.offset[last];
    std::size_t touching = 0;
    for (uint32_t sl = slot_begin; sl < slot_end; ++sl) {
      touching += contact[sl] != NeighborList::kNoContact;
    }
    weight[b] = 2.0 * double(last - first) + double(slot_end - slot_begin) + 8.0 * double(touching);
  });
  // The share of block b's particles in range t of the current split.
  auto overlap = [&](std::size_t b, int t) {
    const std::size_t first = b * kBlock, last = std::min(n, first + kBlock);
    const std::size_t lo = std::max(first, range_begin_[t]);
    const std::size_t hi = std::min(last, range_begin_[t + 1]);
    return hi > lo ? double(hi - lo) / double(last - first) : 0.0;
  };
  if (block_factor_.size() != blocks) block_factor_.assign(blocks, 1.0);
  const bool measured = busy_steps_ >= 10 && range_work_.size() == std::size_t(threads) &&
                        thread_busy_.size() == std::size_t(threads) &&
                        range_begin_.size() == std::size_t(threads) + 1 && range_begin_.back() == n;
  double busy = 0, work = 0;
  for (int t = 0; measured && t < threads; ++t) busy += thread_busy_[t], work += range_work_[t];
  if (measured && busy > 0 && work > 0) {
    std::vector<double> rate(std::size_t(threads), 1.0);
    for (int t = 0; t < threads; ++t) {
      if (range_work_[t] > 0) {
        rate[t] = std::clamp(thread_busy_[t] / range_work_[t] / (busy / work), 0.25, 4.0);
      }
    }
    for (std::size_t b = 0; b < blocks; ++b) {
      double mixed = 0;
      for (int t = 0; t < threads; ++t) mixed += rate[t] * overlap(b, t);
      block_factor_[b] = std::clamp(0.5 * (block_factor_[b] + mixed), 0.25, 4.0);
    }
  }
  std::vector<double> cumulative(blocks + 1, 0.0);
  for (std::size_t b = 0; b < blocks; ++b) {
    cumulative[b + 1] = cumulative[b] + weight[b] * block_factor_[b];
  }
  const bool within_blocks = blocks < 16 * std::size_t(threads);
  block_range_.assign(std::size_t(threads) + 1, blocks);
  block_range_[0] = 0;
  range_begin_.assign(std::size_t(threads) + 1, n);
  range_begin_[0] = 0;
  std::size_t b = 0;
  for (int t = 1; t < threads; ++t) {
    const double share = cumulative[blocks] * t / threads;
    while (b < blocks && cumulative[b + 1] < share) ++b;
    // The share ends in block b (or b == blocks): the walls take the nearest block end.
    const double in_block = b < blocks ? cumulative[b + 1] - cumulative[b] : 0.0;
    const double fraction =
        in_block > 0 ? std::clamp((share - cumulative[b]) / in_block, 0.0, 1.0) : 0.0;
    block_range_[t] = std::max(block_range_[t - 1], fraction < 0.5 ? b : std::min(blocks, b + 1));
    const std::size_t first = std::min(n, b * kBlock), last = std::min(n, (b + 1) * kBlock);
    const std::size_t at = within_blocks
                               ? first + std::size_t(std::llround(fraction * double(last - first)))
                               : std::min(n, block_range_[t] * kBlock);
    range_begin_[t] = std::clamp(at, range_begin_[t - 1], n);
  }
  // Each range's estimated work, for the next measurement.
  range_work_.assign(std::size_t(threads), 0.0);
  for (std::size_t q = 0; q < blocks; ++q) {
    for (int t = 0; t < threads; ++t) range_work_[t] += weight[q] * overlap(q, t);
  }
  thread_busy_.assign(std::size_t(threads), 0.0);
  busy_steps_ = 0;
}

namespace {
// A single-law table's law; void for a table of per-pair laws (which has no batched loop).
template <class Table>
struct TableLaw {
  using type = void;
};
template <class L>
struct TableLaw<LawTable<L>> {
  using type = L;
};
}  // namespace

template <class Table, bool kOne, bool kEnergy, bool kLedger>
bool Simulation::force_pass(const Table& table, bool update_history, bool advance,
                            std::vector<std::vector<CollisionRecord>>& records) {
  Particles& p = particles_;
  const std::size_t n = p.size();
  const int threads = options_.threads;
  internal::PassContext ctx;
  ctx.particles = &p;
  ctx.list = &list_;
  ctx.update = update_history;
  ctx.dt = options_.dt;
  ctx.time = time_;
  ctx.max_duration = options_.ledger.max_duration;
  ctx.energy = particle_energy_.data();
  ctx.gravity = options_.gravity;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  const std::size_t n_walls = walls_.size();
  wall_block_loads_.assign(blocks * n_walls, WallLoad{});
  // records: [thread] pair records, then [threads + block * n_walls + w] wall records. The
  // buffers are kept from step to step (cleared, not freed: compute_forces releases the ones
  // that grew far beyond their use), so that a step's records do not regrow them from nothing.
  records.resize(kLedger ? threads + blocks * n_walls : 0);
  for (auto& r : records) r.clear();

  auto walls_over = [&](std::size_t block_begin, std::size_t block_end) {
    for (std::size_t w = 0; w < n_walls; ++w) {
      internal::WallPassContext wc;
      wc.base = ctx;
      wc.wall = &walls_[w];
      wc.pose = &wall_poses_[w];
      wc.moving = !walls_[w].motion.stages.empty();
      wc.touch = wall_history_[w].touch.data();
      wc.shear = wall_history_[w].shear.data();
      wc.life = kLedger ? wall_history_[w].life.data() : nullptr;
      wc.wall_index = int64_t(w);
      std::visit(
          [&](const auto& geometry) {
            for (std::size_t blk = block_begin; blk < block_end; ++blk) {
              internal::wall_pass<Table, kOne, kEnergy, kLedger>(
                  wc, table, geometry, blk * kBlock, std::min(n, (blk + 1) * kBlock),
                  wall_block_loads_[blk * n_walls + w],
                  kLedger ? &records[threads + blk * n_walls + w] : nullptr);
            }
          },
          walls_[w].geometry);
    }
  };

  // lammps_hertz_history and the linear law have a batched, vectorised pair loop with bitwise
  // the same results (batch_kernel.h): with one material, or with several (a mill's balls and
  // walls) where every particle has the same one, so that every pair takes one row; the linear
  // law also where the particles' materials differ (each pair then reads its row).
  using Law = typename TableLaw<Table>::type;
  constexpr bool kBatchable =
      std::is_same_v<Law, LammpsHertzHistory> || std::is_same_v<Law, LinearSpringDashpot>;
  if (kBatchable && int(pair_batches_.size()) < threads) pair_batches_.resize(std::size_t(threads));
  if (kBatchable && options_.batched_kernels &&
      pair_batches_[0].checked_at_build != stats_.list_builds) {
    internal::PairBatch& shape = pair_batches_[0];
    shape.checked_at_build = stats_.list_builds;
    shape.uniform = n > 0;
    shape.radius = n > 0 ? p.radius[0] : 0.0;
    shape.mass = n > 0 ? p.mass[0] : 0.0;
    for (std::size_t i = 0; i < n && shape.uniform; ++i) {
      shape.uniform = p.radius[i] == shape.radius && p.mass[i] == shape.mass;
    }
    shape.one_material = n > 0;
    shape.material = n > 0 ? p.material[0] : 0;
    for (std::size_t i = 0; i < n && shape.one_material; ++i) {
      shape.one_material = p.material[i] == shape.material;
    }
    shape.large_chunks = internal::PairBatch::large_chunks_fit(n, threads);
    shape.wide_cull = internal::wide_available(n);
    // The linear law where the particles' materials differ: each pair takes its table row.
    shape.rows.clear();
    if constexpr (std::is_same_v<Law, LinearSpringDashpot>) {
      if (!kOne && !shape.one_material) {
        for (const auto& row : table.pair) shape.rows.push_back(internal::LinearRow::of(row));
      }
    }
  }
  const bool batched = kBatchable && options_.batched_kernels &&
                       (kOne || pair_batches_[0].one_material || !pair_batches_[0].rows.empty());
  // The one row every pair takes in the batched loop (unused with per-pair rows).
  auto batch_params = [&]() -> const auto& {
    if constexpr (kBatchable) {
      return kOne || !pair_batches_[0].one_material
                 ? table.pair[0]
                 : table.at(pair_batches_[0].material, pair_batches_[0].material);
    } else {
      return table;
    }
  };
  if (contact_starts_.size() != std::size_t(threads)) contact_starts_.resize(std::size_t(threads));
  // The force and torque accumulators start at zero, each thread's range zeroed by that thread
  // (the lines are in its cache from the last pass).
  auto zero = [&](std::size_t begin, std::size_t end) {
    std::fill(p.force.begin() + begin, p.force.begin() + end, Vec3{});
    std::fill(p.torque.begin() + begin, p.torque.begin() + end, Vec3{});
  };
  // Whether this pass also does the next step's kicks and drift (parallel form, set below).
  bool fuse = false;
  if (threads == 1) {
    zero(0, n);
    internal::ContactOut serial{nullptr, &contact_starts_[0]};
    if (batched) {
      if constexpr (kBatchable) {
        internal::pair_pass_batched<Law, true, kEnergy, kLedger>(
            ctx, batch_params(), 0, n, serial, options_.gravity, pair_batches_[0],
            kLedger ? &records[0] : nullptr, pair_batches_[0], table.n_materials);
      }
    } else {
      internal::pair_pass<Table, kOne, kEnergy, kLedger, true>(ctx, table, 0, n, serial,
                                                               kLedger ? &records[0] : nullptr);
      for (std::size_t i = 0; i < n; ++i) p.force[i] += p.mass[i] * options_.gravity;
    }
    walls_over(0, blocks);
    list_.commit_contacts(contact_starts_, options_.ledger.enabled);
  } else {
    if (ranges_at_build_ != stats_.list_builds || range_begin_.size() != std::size_t(threads) + 1 ||
        range_begin_.back() != n) {
      ranges_at_build_ = stats_.list_builds;
      balance_ranges(threads);
    }
    // Pair ranges that do not end at block ends: a block's walls may add to particles whose pair
    // terms another thread summed (or gathers), so the walls wait for every thread's pass 2.
    bool blocks_apart = false;
    for (int t = 0; t <= threads; ++t) {
      blocks_apart |= range_begin_[t] != std::min(n, block_range_[t] * kBlock);
    }
    const bool walls_apart = blocks_apart && n_walls > 0;
    list_.mark_gathered(range_begin_);
    // The next step's kicks and drift, where each thread's forces are final (kick_drift's
    // operations, so the same results). Without walls, a thread advances its particles that no
    // earlier thread reads (those not gathered: all of thread 0's) right after its pair pass,
    // and its gathered ones after pass 2. With walls, every thread after the walls
    // (whose blocks are then its range); with the energy account, by whole blocks after pass 2,
    // each block's work of gravity one chain in particle order as in kick_drift. Not when the
    // ranges end inside blocks and there are walls (a block's walls add to another thread's
    // particles: that would need one more barrier, and kick_drift's region costs no more) or the
    // energy account (a block's chain would span two threads).
    fuse = advance && !(blocks_apart && (n_walls > 0 || options_.track_energy));
    const bool early = fuse && n_walls == 0 && !options_.track_energy;
    const internal::AdvanceStep step = advance_step(2, true);
    if (fuse) {
      moved_.assign(std::max(blocks, std::size_t(threads)), 0.0);
      work_.assign(blocks, 0.0);
    }
    // Outputs of pass 1, 2 per gathered slot (see ContactOut).
    pair_out_.resize(2 * list_.gathered_slots().size());
    // Each thread files the contacts it started and ended (NeighborList::file_ended and
    // file_started): their slots and holes are in its cache, where a serial commit_contacts
    // took them from the other core's (the two-thread chute: 3x the serial commit's time).
    list_.begin_commit(std::size_t(threads));
    commit_at_.resize(std::size_t(threads));
    if (thread_busy_.size() != std::size_t(threads)) thread_busy_.assign(std::size_t(threads), 0.0);
    pass1_done_.store(0, std::memory_order_relaxed);
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      const double started = omp_get_wtime();
      const std::size_t block_begin = block_range_[t];
      const std::size_t block_end = block_range_[t + 1];
      const std::size_t begin = range_begin_[t];
      const std::size_t end = range_begin_[t + 1];
      zero(begin, end);
      internal::ContactOut out{pair_out_.data(), &contact_starts_[t], list_.gathered(),
                               list_.gathered_slots().data(), list_.gathered_slot_begin()[t]};
      if (batched) {
        if constexpr (kBatchable) {
          internal::pair_pass_batched<Law, false, kEnergy, kLedger>(
              ctx, batch_params(), begin, end, out, options_.gravity, pair_batches_[t],
              kLedger ? &records[t] : nullptr, pair_batches_[0], table.n_materials);
        }
      } else {
        internal::pair_pass<Table, kOne, kEnergy, kLedger, false>(ctx, table, begin, end, out,
                                                                  kLedger ? &records[t] : nullptr);
      }
      commit_at_[t] = list_.file_ended(contact_starts_[t], std::size_t(t));
      // Pass 1 done. The last thread to get here grows the contact arrays (from every thread's
      // file_ended; the gathers read no contact array but `contact`, which grow_contacts leaves
      // alone). Then each thread advances its particles that are not gathered, which no other
      // thread reads, and a thread with particles to gather waits for every pass 1 (whose
      // outputs it reads); thread 0 has none and goes on, to its walls and the barrier before
      // file_started. (A barrier here made thread 0 wait for the others' pass 1 and then them
      // for its pass 2: the 2-thread chute, 10-18 us a step each.)
      if (pass1_done_.fetch_add(1, std::memory_order_acq_rel) + 1 == threads) {
        list_.grow_contacts(commit_at_, options_.ledger.enabled);
      }
      double unused = 0;
      if (early) {
        moved_[t] = internal::advance<internal::Select::kUnskipped>(
            p, step, begin, end, list_.gathered(), nullptr, unused);
      }
      double busy = omp_get_wtime() - started;
      if (t > 0) {
        for (int spins = 0; pass1_done_.load(std::memory_order_acquire) < threads; ++spins) {
          // Spin like the OpenMP runtime's barrier, but let another thread run if the one
          // awaited has no core (more threads than cores). 2^16 pauses is our choice: far above
          // the waits measured in the 2-thread chute (under 0.03 ms a step), and short enough
          // that an oversubscribed run (the test suite beside other tests) yields soon.
          if (spins >= (1 << 16)) {
            std::this_thread::yield();
          } else {
#if defined(__x86_64__) || defined(__i386__)
            __builtin_ia32_pause();
#endif
          }
        }
      }
      const double resumed = omp_get_wtime();
      internal::gather_pass(p, list_, pair_out_.data(), t, options_.gravity);
      if (walls_apart) {
        busy += omp_get_wtime() - resumed;
#pragma omp barrier
      }
      walls_over(block_begin, block_end);
      if (early) {
        const std::size_t* g = list_.gathered_begin().data();
        moved_[t] = std::max(moved_[t], internal::advance<internal::Select::kListed>(
                                            p, step, g[t], g[t + 1], nullptr,
                                            list_.gathered_particles().data(), unused));
      } else if (fuse && !step.energy) {
        moved_[t] = internal::advance_range(p, step, begin, end, unused);
      } else if (fuse) {
        for (std::size_t blk = block_begin; blk < block_end; ++blk) {
          moved_[blk] = internal::advance_range(p, step, blk * kBlock,
                                                std::min(n, (blk + 1) * kBlock), work_[blk]);
        }
      }
      if (!walls_apart) busy += omp_get_wtime() - resumed;
      thread_busy_[t] += busy;
#pragma omp barrier
      list_.file_started(contact_starts_[t], std::size_t(t), commit_at_[t],
                         options_.ledger.enabled);
    }
    list_.contacts_committed();
    ++busy_steps_;
    if (fuse) {
      advanced_moved2_ = *std::max_element(moved_.begin(), moved_.end());
      if (step.energy) {
        for (double w : work_) energy_.gravity_work += w;
      }
    }
  }
  for (std::size_t w = 0; w < n_walls; ++w) {
    WallLoad total;
    for (std::size_t blk = 0; blk < blocks; ++blk) {
      const WallLoad& l = wall_block_loads_[blk * n_walls + w];
      total.force += l.force;
      total.torque += l.torque;
      total.power += l.power;
    }
    wall_loads_[w] = total;
  }
  return fuse;
}

bool Simulation::compute_forces(bool update_history, bool advance) {
  Particles& p = particles_;
  const std::size_t n = p.size();
  // The energy account's per-particle terms; the ledger needs only the contacts' own (a window's
  // dissipation is read from the records and the lives: live_dissipation()).
  const bool energy = options_.track_energy;
  const bool ledger = options_.ledger.enabled;
  for (std::size_t w = 0; w < walls_.size(); ++w) wall_poses_[w] = walls_[w].motion.pose_at(time_);
  // Every pair pass sets (not adds) the terms of each particle of its range before the walls
  // add theirs, so the scratch needs no clearing.
  if (energy) particle_energy_.resize(3 * n);
  std::vector<std::vector<CollisionRecord>>& records = thread_records_;

  // The contributors add forces after the pass: then the kicks wait for kick_drift.
  advance &= contributors_.empty();
  bool advanced = false;
  std::visit(
      [&](const auto& table) {
        using Table = std::decay_t<decltype(table)>;
        const bool one = table.n_materials == 1;
        const bool u = update_history, a = advance;
        if (one && !energy && !ledger)
          advanced = force_pass<Table, true, false, false>(table, u, a, records);
        else if (one && !energy)
          advanced = force_pass<Table, true, false, true>(table, u, a, records);
        else if (one && !ledger)
          advanced = force_pass<Table, true, true, false>(table, u, a, records);
        else if (one)
          advanced = force_pass<Table, true, true, true>(table, u, a, records);
        else if (!energy && !ledger)
          advanced = force_pass<Table, false, false, false>(table, u, a, records);
        else if (!energy)
          advanced = force_pass<Table, false, false, true>(table, u, a, records);
        else if (!ledger)
          advanced = force_pass<Table, false, true, false>(table, u, a, records);
        else
          advanced = force_pass<Table, false, true, true>(table, u, a, records);
      },
      model_);

  for (auto& c : contributors_) c->add_forces(*this);

  if (energy) {
    // Summed in the fixed blocks of parallel_blocks, then the blocks in order: the same result
    // for any thread count. Each block's sum is one chain of additions in particle order (the
    // order the account's bits depend on); the chains of four blocks are interleaved, so that
    // twelve additions overlap instead of three (a block's three chains alone were latency
    // bound: ~1 % of the bed's step with the ledger).
    const std::size_t blocks = (n + kBlock - 1) / kBlock;
    energy_blocks_.resize(3 * blocks);
    const double* pe = particle_energy_.data();
    constexpr std::size_t kWays = 4;
    auto sum_blocks = [&](std::size_t group) {
      const std::size_t first = group * kWays;
      const std::size_t last = std::min(blocks, first + kWays);
      if (last - first == kWays && last * kBlock <= n) {
        double sn[kWays] = {}, ss[kWays] = {}, se[kWays] = {};
        for (std::size_t k = 0; k < kBlock; ++k) {
          for (std::size_t q = 0; q < kWays; ++q) {
            const std::size_t i = (first + q) * kBlock + k;
            sn[q] += pe[3 * i];
            ss[q] += pe[3 * i + 1];
            se[q] += pe[3 * i + 2];
          }
        }
        for (std::size_t q = 0; q < kWays; ++q) {
          energy_blocks_[3 * (first + q)] = sn[q];
          energy_blocks_[3 * (first + q) + 1] = ss[q];
          energy_blocks_[3 * (first + q) + 2] = se[q];
        }
        return;
      }
      for (std::size_t blk = first; blk < last; ++blk) {
        double sn = 0, ss = 0, se = 0;
        for (std::size_t i = blk * kBlock; i < std::min(n, (blk + 1) * kBlock); ++i) {
          sn += pe[3 * i];
          ss += pe[3 * i + 1];
          se += pe[3 * i + 2];
        }
        energy_blocks_[3 * blk] = sn;
        energy_blocks_[3 * blk + 1] = ss;
        energy_blocks_[3 * blk + 2] = se;
      }
    };
    const std::size_t groups = (blocks + kWays - 1) / kWays;
    if (options_.threads == 1) {
      for (std::size_t g = 0; g < groups; ++g) sum_blocks(g);
    } else {
#pragma omp parallel for schedule(static) num_threads(options_.threads)
      for (std::size_t g = 0; g < groups; ++g) sum_blocks(g);
    }
    double normal = 0, shear = 0, elastic = 0;
    for (std::size_t blk = 0; blk < blocks; ++blk) {
      normal += energy_blocks_[3 * blk];
      shear += energy_blocks_[3 * blk + 1];
      elastic += energy_blocks_[3 * blk + 2];
    }
    for (const auto& c : contributors_) elastic += c->stored_energy(*this);
    double power = 0;
    for (const auto& l : wall_loads_) power += l.power;
    if (update_history) {
      energy_.normal_dissipated += normal;
      energy_.shear_dissipated += shear;
      energy_.wall_work += 0.5 * (power + last_wall_power_) * options_.dt;
      last_step_dissipation_ = normal + shear;
    }
    last_wall_power_ = power;
    energy_.elastic = elastic;
  }
  if (ledger) {
    // Pair records by thread (each thread's block of i ascending), then walls by block and wall:
    // the same order for every thread count. The buffers go to the consumer one by one in that
    // order, not copied into one (the consumer may be called several times in a step, ledger.h).
    for (const auto& r : records) {
      if (!r.empty()) options_.ledger.consumer(r);
    }
    // One step that ends many contacts (a bed that first settles) must not pin its buffer; a
    // buffer of up to 16 records is kept whatever its use, and a larger one while it holds a
    // quarter of its capacity, so that a step's records do not regrow it every step.
    auto release = [](std::vector<CollisionRecord>& v) {
      if (v.capacity() > 16 && v.capacity() > 4 * v.size()) std::vector<CollisionRecord>().swap(v);
    };
    for (auto& r : records) release(r);
  }
  return advanced;
}

double Simulation::live_dissipation() const {
  if (!options_.ledger.enabled) return std::numeric_limits<double>::quiet_NaN();
  double live = 0;
  const LifeSums* sums = list_.contact_sums.data();
  for (uint32_t c : list_.contact) {
    if (c != NeighborList::kNoContact) live += sums[c].normal_dissipated + sums[c].shear_dissipated;
  }
  for (const WallHistory& h : wall_history_) {
    for (std::size_t i = 0; i < h.touch.size(); ++i) {
      if (h.touch[i]) live += h.life[i].normal_dissipated + h.life[i].shear_dissipated;
    }
  }
  return live;
}

double Simulation::smallest_period() const {
  const Particles& p = particles_;
  if (p.size() == 0) return std::numeric_limits<double>::infinity();
  double r_min = std::numeric_limits<double>::infinity(), m_min = r_min, v_max = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    r_min = std::min(r_min, p.radius[i]);
    m_min = std::min(m_min, p.mass[i]);
    v_max = std::max(v_max, norm(p.velocity[i]));
  }
  // Reference impact speed: twice the fastest particle, or a fall through the box.
  const Vec3 L = domain_.length();
  const double g = norm(options_.gravity);
  const double height = std::max({L.x, L.y, L.z});
  const double v_ref = std::max(2 * v_max, std::sqrt(2 * g * height));
  const double m_eff = 0.5 * m_min, r_eff = 0.5 * r_min;
  // Hertz contact duration t_c = 2.87 (m*² / (R* E*² v))^(1/5) (Johnson 1985, §11.4); a
  // period is taken as 2 t_c.
  auto hertz_period = [&](double e_star) {
    if (v_ref == 0 || e_star == 0) return std::numeric_limits<double>::infinity();
    return 2 * 2.87 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v_ref), 0.2);
  };
  double period = std::numeric_limits<double>::infinity();
  const int n_mat = n_materials(model_);
  for (int a = 0; a < n_mat; ++a) {
    for (int b = 0; b < n_mat; ++b) {
      std::visit(
          [&](const auto& prm) {
            using P = std::decay_t<decltype(prm)>;
            if constexpr (std::is_same_v<P, LammpsHertzHistory::Params>) {
              period = std::min(period, hertz_period(0.75 * prm.kn));
            } else if constexpr (std::is_same_v<P, HertzMindlin::Params>) {
              period = std::min(period, hertz_period(prm.e_star));
            } else {
              period = std::min(period, 2 * M_PI * std::sqrt(m_eff / prm.kn));
            }
          },
          params_of(model_, a, b));
    }
  }
  for (const auto& c : contributors_) period = std::min(period, c->smallest_period(*this));
  return period;
}

void Simulation::check_stability() {
  const double period = smallest_period();
  const bool worse = stability_warned_period_ == 0 || period < 0.9 * stability_warned_period_;
  if (options_.dt > options_.stability_fraction * period && worse) {
    stability_warned_period_ = period;
    spdlog::warn(
        "dem: dt = {:.4g} s exceeds {} of the smallest period {:.4g} s; the run may be "
        "unstable or inaccurate",
        options_.dt, options_.stability_fraction, period);
  }
}

std::size_t Simulation::bytes() const { return memory_use().total(); }

MemoryUse Simulation::memory_use() const {
  MemoryUse m;
  const Particles& p = particles_;
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  m.per_particle = cap(p.position) + cap(p.velocity) + cap(p.angular_velocity) + cap(p.force) +
                   cap(p.torque) + cap(p.orientation) + cap(p.radius) + cap(p.mass) +
                   cap(p.inv_mass) + cap(p.inv_inertia) + cap(p.material) + cap(p.group) +
                   cap(p.id) + cap(built_position_) + cap(id_index_) + cap(particle_energy_);
  for (const auto& h : wall_history_) m.per_particle += cap(h.touch) + cap(h.shear) + cap(h.life);
  std::size_t list_particle = 0, list_slot = 0, list_contact = 0, list_other = 0;
  list_.bytes_by_kind(list_particle, list_slot, list_contact, list_other);
  m.per_particle += list_particle;
  m.per_slot = list_slot;
  m.per_contact = list_contact + cap(pair_out_);
  for (const auto& s : contact_starts_) m.per_contact += s.bytes();
  m.other = list_other + cap(contact_starts_) + cap(commit_at_) + cap(wall_block_loads_) +
            cap(moved_) + cap(work_) + cap(energy_blocks_) + cap(pair_batches_) +
            cap(block_factor_) + cap(thread_busy_) + cap(range_work_);
  for (const auto& b : pair_batches_) m.other += b.bytes();
  for (const auto& r : thread_records_) m.other += cap(r);
  return m;
}

}  // namespace clinker::dem
