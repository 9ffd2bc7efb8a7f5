#include "dem/neighbor_list.h"

#include <omp.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>
#include <utility>

#include "core/check.h"
#include "core/error.h"
#include "dem/pair_search_wide.h"
#include "dem/wide.h"

namespace clinker::dem {
namespace {

int cell_coordinate(double x, double lo, double length, int n) {
  const int c = static_cast<int>(std::floor((x - lo) / length * n));
  return std::clamp(c, 0, n - 1);
}

// Gives back the capacity of a per-contact array that holds n entries once it is well above n
// (it grows by 1/16 at a time, so a shrinking run would otherwise keep its peak).
template <class V>
void trim_capacity(V& v, std::size_t n) {
  if (v.capacity() > n + n / 8 + 256) {
    V w;
    w.reserve(n + n / 16 + 64);
    w.assign(v.begin(), v.end());
    v.swap(w);
  }
}

// Moves entry c of the per-contact arrays to dest[c]. Entries without a destination (kNoContact)
// take the places from `placed` on, which makes dest a permutation; it is applied by swapping
// along its cycles (each swap puts one entry in its place), so no fresh arrays are needed.
// `sums` and `start` are empty without a ledger. dest is consumed.
void permute_contacts(std::vector<uint32_t>& dest, uint32_t placed, std::vector<Vec3>& shear,
                      std::vector<LifeSums>& sums, std::vector<LifeStart>& start) {
  const bool ledger = !sums.empty();
  for (uint32_t& d : dest) {
    if (d == NeighborList::kNoContact) d = placed++;
  }
  for (std::size_t c = 0; c < dest.size(); ++c) {
    while (dest[c] != c) {
      const uint32_t to = dest[c];
      std::swap(shear[c], shear[to]);
      if (ledger) {
        std::swap(sums[c], sums[to]);
        std::swap(start[c], start[to]);
      }
      std::swap(dest[c], dest[to]);
    }
  }
}

}  // namespace

std::size_t NeighborList::bytes() const {
  std::size_t a = 0, b = 0, c = 0, d = 0;
  bytes_by_kind(a, b, c, d);
  return a + b + c + d;
}

void NeighborList::bytes_by_kind(std::size_t& per_particle, std::size_t& per_slot,
                                 std::size_t& per_contact, std::size_t& other) const {
  per_particle = offset.capacity() * 4 + reverse_offset.capacity() * 4 +
                 cell_particles_.capacity() * 4 + cell_of_.capacity() * 4 +
                 old_offset_.capacity() * 4 + gathered_.capacity() +
                 gathered_particles_.capacity() * 4 + gathered_output_begin_.capacity() * 4;
  per_slot = neighbor.capacity() * 4 + image.capacity() + contact.capacity() * 4 +
             excluded.capacity() + reverse_slot.capacity() * 4 + old_neighbor_.capacity() * 4 +
             old_contact_.capacity() * 4 + gathered_slots_.capacity() * 4 +
             gathered_output_.capacity() * 4;
  per_contact =
      contact_shear.capacity() * sizeof(Vec3) + contact_sums.capacity() * sizeof(LifeSums) +
      contact_start.capacity() * sizeof(LifeStart) + old_shear_.capacity() * sizeof(Vec3) +
      old_sums_.capacity() * sizeof(LifeSums) + old_start_.capacity() * sizeof(LifeStart);
  other = cell_start_.capacity() * 4;
  for (const auto& h : holes_) per_contact += h.capacity() * 4;
}

void NeighborList::reserve_contacts(std::size_t n, bool ledger) {
  // Growth by 1/16 (not doubling): the arrays are the largest per-contact cost.
  if (n > contact_shear.capacity()) {
    contact_shear.reserve(std::max(n, contact_shear.size() + contact_shear.size() / 16 + 64));
  }
  if (ledger && n > contact_sums.capacity()) {
    contact_sums.reserve(std::max(n, contact_sums.size() + contact_sums.size() / 16 + 64));
  }
  if (ledger && n > contact_start.capacity()) {
    contact_start.reserve(std::max(n, contact_start.size() + contact_start.size() / 16 + 64));
  }
}

std::vector<ContactLife> NeighborList::joined_lives() const {
  std::vector<ContactLife> lives(contact_sums.size());
  for (std::size_t c = 0; c < lives.size(); ++c) {
    lives[c] = join_life(contact_sums[c], contact_start[c]);
  }
  return lives;
}

void NeighborList::set_lives(const std::vector<ContactLife>& lives) {
  contact_sums.resize(lives.size());
  contact_start.resize(lives.size());
  for (std::size_t c = 0; c < lives.size(); ++c) {
    split_life(lives[c], contact_sums[c], contact_start[c]);
  }
}

void NeighborList::forget_contact(std::size_t s) {
  if (contact[s] == kNoContact) return;
  if (holes_.empty()) holes_.resize(1);
  holes_[0].push_back(contact[s]);
  ++n_holes_;
  contact[s] = kNoContact;
}

void NeighborList::clear_holes() {
  for (auto& h : holes_) h.clear();
  n_holes_ = 0;
}

void NeighborList::contacts_restored() {
  std::vector<uint8_t> used(contact_shear.size(), 0);
  for (uint32_t c : contact) {
    if (c != kNoContact) {
      CLINKER_CHECK(c < used.size() && !used[c]);
      used[c] = 1;
    }
  }
  clear_holes();
  if (holes_.empty()) holes_.resize(1);
  for (std::size_t c = used.size(); c-- > 0;) {
    if (!used[c]) holes_[0].push_back(uint32_t(c));
  }
  n_holes_ = holes_[0].size();
}

void NeighborList::commit_contacts(std::vector<ContactStarts>& starts, bool ledger) {
  begin_commit(starts.size());
  std::vector<std::size_t> append_at(starts.size());
  for (std::size_t t = 0; t < starts.size(); ++t) append_at[t] = file_ended(starts[t], t);
  grow_contacts(append_at, ledger);
  for (std::size_t t = 0; t < starts.size(); ++t) {
    file_started(starts[t], t, append_at[t], ledger);
  }
  contacts_committed();
}

void NeighborList::begin_commit(std::size_t threads) {
  if (holes_.size() < threads) holes_.resize(threads);
}

std::size_t NeighborList::file_ended(const ContactStarts& starts, std::size_t thread) {
  std::vector<uint32_t>& holes = holes_[thread];
  holes.insert(holes.end(), starts.ended.begin(), starts.ended.end());
  return starts.slot.size() - std::min(starts.slot.size(), holes.size());
}

void NeighborList::grow_contacts(std::vector<std::size_t>& append_at, bool ledger) {
  std::size_t end = contact_shear.size();
  for (std::size_t& a : append_at) {
    const std::size_t count = a;
    a = end;
    end += count;
  }
  if (end == contact_shear.size()) return;
  reserve_contacts(end, ledger);
  contact_shear.resize(end);
  if (ledger) {
    contact_sums.resize(end);
    contact_start.resize(end);
  }
}

void NeighborList::file_started(ContactStarts& st, std::size_t thread, std::size_t append_at,
                                bool ledger) {
  std::vector<uint32_t>& holes = holes_[thread];
  uint32_t next = uint32_t(append_at);
  for (std::size_t k = 0; k < st.slot.size(); ++k) {
    uint32_t c;
    if (!holes.empty()) {
      c = holes.back();
      holes.pop_back();
    } else {
      c = next++;
    }
    contact_shear[c] = st.shear[k];
    if (ledger) {
      contact_sums[c] = st.life_sums[k];
      contact_start[c] = st.life_start[k];
    }
    contact[st.slot[k]] = c;
  }
  // The first evaluation starts every contact: do not keep that much scratch.
  if (st.slot.capacity() > 256 && st.slot.capacity() > 8 * st.slot.size()) {
    st = ContactStarts{};
  } else {
    st.clear();
  }
}

void NeighborList::contacts_committed() {
  n_holes_ = 0;
  for (const auto& h : holes_) n_holes_ += h.size();
  // 1/8: a compaction is serial (thread 0, the others waiting), and at 1/32 the two-thread chute
  // paid one every ~50 steps, 8 us a step (docs/dem.md).
  if (n_holes_ > 0 && n_holes_ * 8 > n_touching() + 1024) compact_contacts();
}

void NeighborList::compact_contacts() {
  // In place (fresh arrays each time cost page faults that showed in the step time): entry c
  // moves to dest[c], the rank of its slot among the touching slots; the holes' entries take
  // the places after the live ones, so that dest is a permutation, applied by swapping along
  // its cycles (each swap puts one entry in its place).
  const bool ledger = !contact_sums.empty();
  const std::size_t live = n_touching();
  const std::size_t entries = contact_shear.size();
  std::vector<uint32_t> dest(entries, kNoContact);
  uint32_t k = 0;
  for (uint32_t& c : contact) {
    if (c == kNoContact) continue;
    dest[c] = k;
    c = k++;
  }
  CLINKER_CHECK(k == live);
  permute_contacts(dest, k, contact_shear, contact_sums, contact_start);
  contact_shear.resize(live);
  // The capacity stays (it grows by 1/16 only) unless the contacts have shrunk well below it.
  trim_capacity(contact_shear, live);
  if (ledger) {
    contact_sums.resize(live);
    contact_start.resize(live);
    trim_capacity(contact_sums, live);
    trim_capacity(contact_start, live);
  }
  clear_holes();
}

void NeighborList::mark_gathered(const std::vector<std::size_t>& range_begin) {
  if (range_begin == gathered_for_) return;
  const std::size_t n = n_particles();
  CLINKER_CHECK(range_begin.size() >= 2 && range_begin.back() == n);
  // In parallel, one range per thread (a thread takes several if the team is smaller), each
  // range's entries counted, then placed after those of the earlier ranges: the serial order.
  const int ranges = int(range_begin.size()) - 1;
  gathered_.resize(n);
  gathered_begin_.assign(range_begin.size(), 0);
  gathered_slot_begin_.assign(range_begin.size(), 0);
  std::vector<std::size_t> outputs(range_begin.size(), 0);  // per range, then the offsets
  // place[s]: for a slot whose neighbour is gathered, its index in gathered_slots_ (the other
  // entries are not written).
  const auto place = std::make_unique_for_overwrite<uint32_t[]>(n_slots());
#pragma omp parallel num_threads(ranges) if (ranges > 1)
  {
    const int nt = omp_get_num_threads(), tid = omp_get_thread_num();
    // j is gathered when it has a listed neighbour i in an earlier range: its reverse slots
    // ascend with i, so when its first one lies before its own range's first slot.
    for (int r = tid; r < ranges; r += nt) {
      const uint32_t own_first_slot = offset[range_begin[r]];
      std::size_t count = 0, output = 0;
      for (std::size_t j = range_begin[r]; j < range_begin[r + 1]; ++j) {
        const uint32_t rb = reverse_offset[j], re = reverse_offset[j + 1];
        const bool g = rb < re && reverse_slot[rb] < own_first_slot;
        gathered_[j] = g;
        count += g;
        output += g ? re - rb : 0;
      }
      gathered_begin_[r + 1] = count;
      outputs[r + 1] = output;
    }
#pragma omp barrier
#pragma omp single
    {
      for (int r = 0; r < ranges; ++r) {
        gathered_begin_[r + 1] += gathered_begin_[r];
        outputs[r + 1] += outputs[r];
      }
      gathered_particles_.resize(gathered_begin_.back());
      gathered_output_begin_.resize(gathered_begin_.back());
      gathered_output_.resize(outputs.back());
    }
    for (int r = tid; r < ranges; r += nt) {
      std::size_t g = gathered_begin_[r];
      uint32_t out = uint32_t(outputs[r]);
      for (std::size_t j = range_begin[r]; j < range_begin[r + 1]; ++j) {
        if (!gathered_[j]) continue;
        gathered_particles_[g] = uint32_t(j);
        gathered_output_begin_[g++] = out;
        out += reverse_offset[j + 1] - reverse_offset[j];
      }
      std::size_t slots = 0;
      for (uint32_t s = offset[range_begin[r]]; s < offset[range_begin[r + 1]]; ++s) {
        slots += gathered_[neighbor[s]];
      }
      gathered_slot_begin_[r + 1] = slots;
    }
#pragma omp barrier
#pragma omp single
    {
      for (int r = 0; r < ranges; ++r) gathered_slot_begin_[r + 1] += gathered_slot_begin_[r];
      gathered_slots_.resize(gathered_slot_begin_.back());
    }
    for (int r = tid; r < ranges; r += nt) {
      std::size_t q = gathered_slot_begin_[r];
      for (uint32_t s = offset[range_begin[r]]; s < offset[range_begin[r + 1]]; ++s) {
        if (!gathered_[neighbor[s]]) continue;
        place[s] = uint32_t(q);
        gathered_slots_[q++] = s;
      }
    }
#pragma omp barrier
    // For each reverse slot of a gathered particle, the place of that slot among the gathered
    // slots.
    for (int r = tid; r < ranges; r += nt) {
      for (std::size_t g = gathered_begin_[r]; g < gathered_begin_[r + 1]; ++g) {
        const uint32_t j = gathered_particles_[g];
        uint32_t* out = gathered_output_.data() + gathered_output_begin_[g];
        for (uint32_t k = reverse_offset[j]; k < reverse_offset[j + 1]; ++k) {
          *out++ = place[reverse_slot[k]];
        }
      }
    }
  }
  gathered_for_ = range_begin;
}

void NeighborList::restore_geometry(const std::vector<Vec3>& shifts, const Domain& domain,
                                    const Particles& p, double skin) {
  gathered_for_.clear();
  CLINKER_CHECK(shifts.size() == 27);
  std::copy(shifts.begin(), shifts.end(), shift_.begin());
  double r_max = 0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const Vec3 length = domain.length();
  const double lengths[3] = {length.x, length.y, length.z};
  for (int d = 0; d < 3; ++d) {
    cells_[d] = std::min(std::max(1, int(std::floor(lengths[d] / (2 * r_max + skin)))), 1 << 20);
  }
}

// The parallel build. Every phase splits its index range into one contiguous share per thread,
// in thread order, and the shares' counts are turned into offsets by prefix sums in that order,
// so every array comes out as the serial loop writes it, whatever the number of threads (and the
// split depends only on the team's size). The counting sorts (particles into cells, slots into the
// reverse lists) keep per-thread histograms: a thread's entries of one bin follow those of the
// earlier threads, each in ascending order, which is the serial sort's stable order.
struct NeighborList::BuildTeam {
  int size = 1;
  std::size_t n_cells = 0;
  // Two-level search: the large particles sit in one more bin after the grid's (which no
  // stencil visits), and every pair with one of them is found by large_pairs, within
  // `reach_cells` cells of the large one, and kept by its lower index: [i] the partners j > i.
  bool two_level = false;
  double large_above = 0;  // a particle is large if its radius exceeds this
  int reach_cells = 0;
  std::vector<uint32_t> large_offset, large_j;
  std::size_t bins() const { return n_cells + (two_level ? 1 : 0); }
  bool carry_in_place = false;
  // [thread][cell] counts, then fill positions; [thread][particle] the same for the reverse CSR.
  std::unique_ptr<uint32_t[]> cell_count, reverse_count;
  std::vector<uint32_t> dest;  // the in-place carry's destination of each old contact entry
  struct alignas(64) Thread {
    std::vector<uint32_t> neighbor;  // the thread's slots until they are copied into the list
    std::vector<uint8_t> image;
    std::size_t total = 0;  // the thread's count in the current phase, then its offset
    std::size_t carried = 0;
  };
  std::vector<Thread> thread;
  // Exclusive prefix over the threads' `total`, then `carried`: thread t's offset.
  std::size_t offset_of(int t) const {
    std::size_t o = 0;
    for (int u = 0; u < t; ++u) o += thread[u].total;
    return o;
  }
  std::size_t carried_before(int t) const {
    std::size_t o = 0;
    for (int u = 0; u < t; ++u) o += thread[u].carried;
    return o;
  }
};

namespace {
// Thread t's share [share(n, t, nt), share(n, t + 1, nt)) of [0, n).
std::size_t share(std::size_t n, int t, int nt) { return n * std::size_t(t) / std::size_t(nt); }

// The counting sorts' middle phase for bins [b, e) of a [thread][bin] histogram with `bins`
// per row: each count becomes the first place of that thread's entries of the bin, and
// start[bin] the bin's first place. `base`: the places before bin b.
void histogram_offsets(uint32_t* count, std::size_t bins, int nt, std::size_t b, std::size_t e,
                       std::size_t base, uint32_t* start) {
  for (std::size_t c = b; c < e; ++c) {
    start[c] = uint32_t(base);
    for (int u = 0; u < nt; ++u) {
      const uint32_t k = count[u * bins + c];
      count[u * bins + c] = uint32_t(base);
      base += k;
    }
  }
}
std::size_t histogram_total(const uint32_t* count, std::size_t bins, int nt, std::size_t b,
                            std::size_t e) {
  std::size_t total = 0;
  for (int u = 0; u < nt; ++u) {
    for (std::size_t c = b; c < e; ++c) total += count[u * bins + c];
  }
  return total;
}
}  // namespace

void NeighborList::build(const Particles& p, const Domain& domain, double skin, int threads,
                         const std::vector<uint32_t>& order, bool keep_ledger) {
  gathered_for_.clear();
  const std::size_t n = p.size();
  double r_max = 0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  // Two levels where at most 1/16 of the particles are larger than half the largest radius and
  // the large ones' stencils visit no more cells than the one-level walk's 27 a particle, about
  // (P6: 25 balls of 10 mm among 3702 clinker particles of 1.35 mm at most, whose cells shrink
  // from 20 mm to 2.9 mm; each ball's stencil is 9³ of them).
  // Not with a periodic axis (the pairs found apart carry no image). Our choice of thresholds.
  double r_small = 0;
  std::size_t n_large = 0;
  for (double r : p.radius) {
    if (r > 0.5 * r_max) {
      ++n_large;
    } else {
      r_small = std::max(r_small, r);
    }
  }
  bool two_level = two_level_search && r_small > 0 && 16 * n_large <= n &&
                   !(domain.periodic[0] || domain.periodic[1] || domain.periodic[2]);
  int reach_cells = 0;
  if (two_level) {
    reach_cells = int(std::floor((r_max + r_small + skin) / (2 * r_small + skin))) + 1;
    const double stencil = std::pow(2.0 * reach_cells + 1, 3);
    two_level = double(n_large) * stencil <= 32.0 * double(n);
  }
  double cell_size = 2 * (two_level ? r_small : r_max) + skin;
  const Vec3 length = domain.length();
  const double lengths[3] = {length.x, length.y, length.z};
  // A sparse system in a big box: enlarge the cells so that there are at most ~8 per particle
  // (a cell may be larger than the cut-off, never smaller).
  {
    const double limit = 8.0 * double(n) + 64.0;
    double total = 1;
    for (int d = 0; d < 3; ++d) total *= std::max(1.0, std::floor(lengths[d] / cell_size));
    if (total > limit) cell_size *= std::cbrt(total / limit) * 1.0001;
  }
  // A periodic axis needs at least two cells of the cut-off 2 R_max + skin: then a pair is
  // within the cut-off through at most one periodic image (two images d and L - d both below
  // the cut-off would need L < 2 (2 R_max + skin)), so the search, which visits a two-cell
  // axis's other cell twice (as the cell before and the cell after, with opposite shifts),
  // lists each pair once, with its one image in range. (Before the twelfth session three
  // cells were required; two let a thin periodic slice, as a cement mill's chamber 2, take a
  // larger skin.) The margin 1e-9 keeps a length of exactly two cut-offs, where both images
  // would sit at the cut-off and rounding could let both in, out.
  const double cut_off = 2 * r_max + skin;
  for (int d = 0; d < 3; ++d) {
    cells_[d] = std::max(1, static_cast<int>(std::floor(lengths[d] / cell_size)));
    if (domain.periodic[d] && cells_[d] < 3) {
      cells_[d] = lengths[d] >= 3 * cut_off                         ? 3
                  : lengths[d] >= shortest_periodic_length(cut_off) ? 2
                                                                    : 0;
    }
    if (cells_[d] == 0) {
      throw ConfigError(fmt::format(
          "periodic box length {:.6g} m along axis {} is not longer than 2 × (2 R_max + skin) = "
          "{:.6g} m; enlarge the box or make that axis non-periodic",
          lengths[d], "xyz"[d], 2 * cut_off));
    }
    cells_[d] = std::min(cells_[d], 1 << 20);
  }
  for (int sx = -1; sx <= 1; ++sx)
    for (int sy = -1; sy <= 1; ++sy)
      for (int sz = -1; sz <= 1; ++sz)
        shift_[image_code(sx, sy, sz)] = Vec3{sx * length.x, sy * length.y, sz * length.z};

  // Keep the old list for the history carry-over.
  old_offset_.swap(offset);
  old_neighbor_.swap(neighbor);
  old_contact_.swap(contact);
  old_shear_.swap(contact_shear);
  old_sums_.swap(contact_sums);
  old_start_.swap(contact_start);

  BuildTeam team;
  team.n_cells = std::size_t(cells_[0]) * cells_[1] * cells_[2];
  team.two_level = two_level;
  team.large_above = 0.5 * r_max;
  if (two_level) {
    // The large particles' reach in cells of the size finally taken (a sparse box enlarges them).
    team.reach_cells = int(std::floor((r_max + r_small + skin) / cell_size)) + 1;
  }
  // Without a permutation (and with the ledger as it was) the history is carried in place, in
  // the build's parallel phases; otherwise by carry_history after them.
  team.carry_in_place = order.empty() && keep_ledger == !old_sums_.empty() && !old_offset_.empty();
  cell_of_.resize(n);
  cell_start_.resize(team.bins() + 1);
  cell_particles_.resize(n);
  offset.resize(n + 1);
  reverse_offset.resize(n + 1);
  const int n_threads = std::max(1, threads);
#pragma omp parallel num_threads(n_threads) if (n_threads > 1)
  {
    const int nt = omp_get_num_threads(), t = omp_get_thread_num();
#pragma omp single
    {
      team.size = nt;
      team.thread.resize(std::size_t(nt));
      team.cell_count = std::make_unique_for_overwrite<uint32_t[]>(std::size_t(nt) * team.bins());
      team.reverse_count = std::make_unique_for_overwrite<uint32_t[]>(std::size_t(nt) * n);
      if (team.carry_in_place) team.dest.resize(old_shear_.size());
    }
    bin_particles(p, domain, team, t);
    if (team.two_level) {
#pragma omp single
      large_pairs(p, skin, domain, team);
    }
    find_pairs(p, skin, domain, team, t);
    // The per-slot arrays sized, each by one thread (their fill costs page faults).
    const std::size_t slots = offset[n];
    if (t == 0) {
      neighbor.swap(team.thread[0].neighbor);
      image.swap(team.thread[0].image);
      neighbor.resize(slots);
      image.resize(slots);
    }
    if (t == 1 % nt) contact.resize(slots);
    if (t == 2 % nt) reverse_slot.resize(slots);
#pragma omp barrier
    link_slots(team, t);
  }
  clear_holes();
  if (team.carry_in_place) {
    carry_in_place(team.dest, team.carried_before(team.size));
  } else {
    carry_history(order, keep_ledger);
  }
  const std::size_t slots = neighbor.size();
  // A list that shrank (a dilating flow) must not keep the capacity of its densest state.
  auto fit = [slots](auto& v) {
    if (v.capacity() > slots + slots / 4 + 64) v.shrink_to_fit();
  };
  fit(image);
  fit(contact);
  fit(reverse_slot);
  // The previous list is not needed any more: free it rather than keep a second copy of every
  // per-slot array until the next build.
  std::vector<uint32_t>().swap(old_offset_);
  std::vector<uint32_t>().swap(old_neighbor_);
  std::vector<uint32_t>().swap(old_contact_);
  std::vector<Vec3>().swap(old_shear_);
  std::vector<LifeSums>().swap(old_sums_);
  std::vector<LifeStart>().swap(old_start_);
  // Nor the cell grid, which only a build uses.
  std::vector<uint32_t>().swap(cell_start_);
  std::vector<uint32_t>().swap(cell_particles_);
  std::vector<uint32_t>().swap(cell_of_);
}

void NeighborList::bin_particles(const Particles& p, const Domain& domain, BuildTeam& team, int t) {
  // Counting sort of the particles into cells (ascending index within a cell).
  const int nt = team.size;
  const std::size_t n = p.size(), n_cells = team.bins();
  const Vec3 length = domain.length();
  uint32_t* count = team.cell_count.get();
  uint32_t* mine = count + std::size_t(t) * n_cells;
  std::fill(mine, mine + n_cells, 0u);
  const std::size_t b = share(n, t, nt), e = share(n, t + 1, nt);
  for (std::size_t i = b; i < e; ++i) {
    const Vec3 x = p.position[i];
    const int cx = cell_coordinate(x.x, domain.lo.x, length.x, cells_[0]);
    const int cy = cell_coordinate(x.y, domain.lo.y, length.y, cells_[1]);
    const int cz = cell_coordinate(x.z, domain.lo.z, length.z, cells_[2]);
    cell_of_[i] = static_cast<uint32_t>((std::size_t(cz) * cells_[1] + cy) * cells_[0] + cx);
    if (team.two_level && p.radius[i] > team.large_above) cell_of_[i] = uint32_t(team.n_cells);
    ++mine[cell_of_[i]];
  }
#pragma omp barrier
  const std::size_t cb = share(n_cells, t, nt), ce = share(n_cells, t + 1, nt);
  team.thread[t].total = histogram_total(count, n_cells, nt, cb, ce);
#pragma omp barrier
  histogram_offsets(count, n_cells, nt, cb, ce, team.offset_of(t), cell_start_.data());
  if (t == nt - 1) cell_start_[n_cells] = uint32_t(n);
#pragma omp barrier
  for (std::size_t i = b; i < e; ++i) cell_particles_[mine[cell_of_[i]]++] = uint32_t(i);
#pragma omp barrier
}

namespace {

// A neighbouring cell index c along an axis of n cells: inside, or wrapped across a periodic
// boundary (shift s = -1 or +1 periods); false if it lies outside a wall-bounded axis.
inline bool wrap_cell(int& c, int n, bool periodic, int& s) {
  if (c >= 0 && c < n) return true;
  if (!periodic) return false;
  s = c < 0 ? -1 : 1;
  c -= s * n;
  return true;
}

}  // namespace

void NeighborList::large_pairs(const Particles& p, double skin, const Domain& domain,
                               BuildTeam& team) {
  // Every pair with a large particle J (the extra bin, ascending): the small particles of the
  // cells within reach_cells of J's, and the large ones after J. Each pair is tested as
  // find_pairs tests it, from its lower index i (d = x_i - (x_j + 0), against R_i + R_j + skin),
  // and filed under i.
  const std::size_t n = p.size();
  const Vec3* __restrict x = p.position.data();
  const double* __restrict radius = p.radius.data();
  const uint32_t* large = cell_particles_.data() + cell_start_[team.n_cells];
  const std::size_t n_large = cell_start_[team.n_cells + 1] - cell_start_[team.n_cells];
  const Vec3 no_shift = shift_[kNoShift];
  const Vec3 length = domain.length();
  std::vector<std::pair<uint32_t, uint32_t>> found;
  auto test = [&](uint32_t a, uint32_t b) {
    const uint32_t i = std::min(a, b), j = std::max(a, b);
    const Vec3 d = x[i] - (x[j] + no_shift);
    const double cut = radius[i] + radius[j] + skin;
    if (norm2(d) < cut * cut) found.emplace_back(i, j);
  };
  const int k = team.reach_cells;
  for (std::size_t q = 0; q < n_large; ++q) {
    const uint32_t big = large[q];
    const Vec3 xb = x[big];
    const int c[3] = {cell_coordinate(xb.x, domain.lo.x, length.x, cells_[0]),
                      cell_coordinate(xb.y, domain.lo.y, length.y, cells_[1]),
                      cell_coordinate(xb.z, domain.lo.z, length.z, cells_[2])};
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, c[a] - k);
      hi[a] = std::min(cells_[a] - 1, c[a] + k);
    }
    for (int z = lo[2]; z <= hi[2]; ++z) {
      for (int y = lo[1]; y <= hi[1]; ++y) {
        const std::size_t row = (std::size_t(z) * cells_[1] + y) * cells_[0];
        for (uint32_t m = cell_start_[row + lo[0]]; m < cell_start_[row + hi[0] + 1]; ++m) {
          test(big, cell_particles_[m]);
        }
      }
    }
    for (std::size_t r = q + 1; r < n_large; ++r) test(big, large[r]);
  }
  // Filed by i (a counting sort); find_pairs sorts each particle's partners.
  team.large_offset.assign(n + 1, 0);
  for (const auto& [i, j] : found) ++team.large_offset[i + 1];
  for (std::size_t i = 0; i < n; ++i) team.large_offset[i + 1] += team.large_offset[i];
  team.large_j.resize(found.size());
  std::vector<uint32_t> at(team.large_offset.begin(), team.large_offset.end() - 1);
  for (const auto& [i, j] : found) team.large_j[at[i]++] = j;
}

void NeighborList::find_pairs(const Particles& p, double skin, const Domain& domain,
                              BuildTeam& team, int t) {
  // Each particle's pairs (j > i, sorted by j) into its thread's buffers, their count into
  // offset[i + 1]; then the counts become offsets. (Thread 0's buffers become the list.)
  const int nt = team.size;
  const std::size_t n = p.size();
  const int ncx = cells_[0], ncy = cells_[1], ncz = cells_[2];
  BuildTeam::Thread& mine = team.thread[t];
  const std::size_t b = share(n, t, nt), e = share(n, t + 1, nt);
  // The old list's slots over this share (thread 0's buffer: the whole list, which it becomes),
  // and some: the buffers rarely regrow.
  const std::size_t expected =
      t == 0 ? old_neighbor_.size() : old_neighbor_.size() * (e - b) / std::max<std::size_t>(n, 1);
  mine.neighbor.reserve(expected + expected / 8 + 64);
  mine.image.reserve(expected + expected / 8 + 64);
  // Raw pointers: the stores into `local` cannot alias them, so they stay in registers.
  const Vec3* __restrict x = p.position.data();
  const double* __restrict radius = p.radius.data();
  const uint32_t* __restrict cell_start = cell_start_.data();
  const uint32_t* __restrict cell_particles = cell_particles_.data();
  const std::array<bool, 3> periodic = domain.periodic;
  // One particle's pairs, j and image code side by side (the wide search writes them so).
  std::vector<uint32_t> local_j(64);
  std::vector<uint8_t> local_image(64);
  const bool wide = wide_search && internal::wide_available(n);
  std::array<internal::CellStretch, 27> stretches;
  for (std::size_t i = b; i < e; ++i) {
    const int c = int(cell_of_[i]);
    const int cx = c % ncx, cy = (c / ncx) % ncy, cz = c / (ncx * ncy);
    // The cells about i as stretches of cell_particles, each with its shift: for the wide search
    // a row's three cells as one stretch where x does not wrap (most rows); else cell by cell.
    std::size_t n_stretches = 0;
    uint32_t candidates = 0;
    auto add = [&](uint32_t first, uint32_t last, uint8_t code) {
      stretches[n_stretches++] = {first, last, code};
      candidates += last - first;
    };
    // Two levels: a large particle's pairs are all among the ones found apart; a small one's
    // with large partners too.
    const bool large_i = team.two_level && std::size_t(c) == team.n_cells;
    const uint32_t* apart = team.two_level ? team.large_j.data() + team.large_offset[i] : nullptr;
    const uint32_t n_apart = team.two_level ? team.large_offset[i + 1] - team.large_offset[i] : 0;
    for (int dz = -1; dz <= 1 && !large_i; ++dz) {
      int z = cz + dz, sz = 0;
      if (!wrap_cell(z, ncz, periodic[2], sz)) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        int y = cy + dy, sy = 0;
        if (!wrap_cell(y, ncy, periodic[1], sy)) continue;
        const std::size_t row = (std::size_t(z) * ncy + y) * ncx;
        if (cx >= 1 && cx + 1 < ncx) {
          const uint32_t* starts = cell_start + row + (cx - 1);
          const uint8_t code = image_code(0, sy, sz);
          if (wide) {
            add(starts[0], starts[3], code);
          } else {
            for (int q = 0; q < 3; ++q) add(starts[q], starts[q + 1], code);
          }
          continue;
        }
        for (int dx = -1; dx <= 1; ++dx) {
          int xc = cx + dx, sx = 0;
          if (!wrap_cell(xc, ncx, periodic[0], sx)) continue;
          const std::size_t cell = row + xc;
          add(cell_start[cell], cell_start[cell + 1], image_code(sx, sy, sz));
        }
      }
    }
    // Room for every candidate, and 8 more for the wide search's whole-vector stores.
    if (candidates + n_apart + 8 > local_j.size()) {
      local_j.resize(2 * (candidates + n_apart + 8));
      local_image.resize(2 * (candidates + n_apart + 8));
    }
    uint32_t* out_j = local_j.data();
    uint8_t* out_image = local_image.data();
    std::size_t m = 0;
    if (wide) {
      m = internal::near_pairs_wide(x, radius, cell_particles, shift_.data(), stretches.data(),
                                    n_stretches, uint32_t(i), skin, out_j, out_image);
    } else {
      const Vec3 xi = x[i];
      const double ri = radius[i];
      // A stretch's cells each ascend, so each is walked from its top down to the first j <= i.
      // Every candidate is written, and kept (m advanced) when in range: no branch on the
      // distance.
      auto walk = [&](uint32_t first, uint32_t k, Vec3 s, uint8_t code) {
        while (k > first) {
          const uint32_t j = cell_particles[--k];
          if (j <= i) break;
          const Vec3 d = xi - (x[j] + s);
          const double cut = ri + radius[j] + skin;
          out_j[m] = j;
          out_image[m] = code;
          m += norm2(d) < cut * cut;
        }
      };
      for (std::size_t q = 0; q < n_stretches; ++q) {
        const internal::CellStretch& st = stretches[q];  // one cell
        walk(st.first, st.end, shift_[st.code], st.code);
      }
    }
    for (uint32_t q = 0; q < n_apart; ++q, ++m) {
      out_j[m] = apart[q];
      out_image[m] = kNoShift;
    }
    // A j is listed once (each neighbouring cell is visited once, or, along a two-cell periodic
    // axis, twice with shifts of which at most one brings j within the cut-off), so the order
    // is total.
    // Insertion sort: a particle has a few pairs (the chute 5.8), where std::sort's set-up
    // outweighed the sorting.
    for (std::size_t q = 1; q < m; ++q) {
      const uint32_t vj = out_j[q];
      const uint8_t vi = out_image[q];
      std::size_t r = q;
      for (; r > 0 && out_j[r - 1] > vj; --r) {
        out_j[r] = out_j[r - 1];
        out_image[r] = out_image[r - 1];
      }
      out_j[r] = vj;
      out_image[r] = vi;
    }
    offset[i + 1] = uint32_t(m);
    mine.neighbor.insert(mine.neighbor.end(), out_j, out_j + m);
    mine.image.insert(mine.image.end(), out_image, out_image + m);
  }
  mine.total = mine.neighbor.size();
#pragma omp barrier
  uint32_t at = uint32_t(team.offset_of(t));
  if (t == 0) offset[0] = 0;
  for (std::size_t i = b; i < e; ++i) {
    at += offset[i + 1];
    offset[i + 1] = at;
  }
#pragma omp barrier
}

void NeighborList::link_slots(BuildTeam& team, int t) {
  // The thread's slots copied into the list; the reverse CSR (a counting sort of the slots on
  // j); contact[s]: the carried contact's new entry (in place: the rank of its slot among the
  // carried ones) or kNoContact.
  const int nt = team.size;
  const std::size_t n = n_particles();
  const std::size_t b = share(n, t, nt), e = share(n, t + 1, nt);
  const uint32_t sb = offset[b], se = offset[e];
  BuildTeam::Thread& mine = team.thread[t];
  if (t > 0) {
    std::copy(mine.neighbor.begin(), mine.neighbor.end(), neighbor.begin() + sb);
    std::copy(mine.image.begin(), mine.image.end(), image.begin() + sb);
    std::vector<uint32_t>().swap(mine.neighbor);
    std::vector<uint8_t>().swap(mine.image);
  }
  uint32_t* count = team.reverse_count.get();
  uint32_t* row = count + std::size_t(t) * n;
  std::fill(row, row + n, 0u);
  for (uint32_t s = sb; s < se; ++s) ++row[neighbor[s]];
  // The in-place carry's merge on (i, j): each old entry has one slot, matched at most once.
  std::fill(contact.begin() + sb, contact.begin() + se, kNoContact);
  std::size_t carried = 0;
  if (team.carry_in_place) {
    const std::size_t entries = team.dest.size();
    std::fill(team.dest.begin() + share(entries, t, nt),
              team.dest.begin() + share(entries, t + 1, nt), kNoContact);
    const std::size_t n_old = old_offset_.size() - 1;
    CLINKER_CHECK(n_old <= n);
    for (std::size_t i = b; i < std::min(e, n_old); ++i) {
      uint32_t a = old_offset_[i];
      const uint32_t a_end = old_offset_[i + 1];
      for (uint32_t s = offset[i]; s < offset[i + 1] && a < a_end; ++s) {
        while (a < a_end && old_neighbor_[a] < neighbor[s]) ++a;
        if (a < a_end && old_neighbor_[a] == neighbor[s] && old_contact_[a] != kNoContact) {
          contact[s] = old_contact_[a];
          ++carried;
        }
      }
    }
  }
  mine.carried = carried;
#pragma omp barrier
  mine.total = histogram_total(count, n, nt, b, e);
#pragma omp barrier
  histogram_offsets(count, n, nt, b, e, team.offset_of(t), reverse_offset.data());
  if (t == nt - 1) reverse_offset[n] = uint32_t(neighbor.size());
#pragma omp barrier
  for (uint32_t s = sb; s < se; ++s) reverse_slot[row[neighbor[s]]++] = s;
  if (team.carry_in_place) {
    uint32_t k = uint32_t(team.carried_before(t));
    for (uint32_t s = sb; s < se; ++s) {
      if (contact[s] == kNoContact) continue;
      team.dest[contact[s]] = k;
      contact[s] = k++;
    }
  }
}

void NeighborList::carry_in_place(std::vector<uint32_t>& dest, std::size_t carried) {
  // Without a permutation the old arrays are reused (fresh ones cost page faults at every build):
  // old entry c moves to dest[c], the rank of its pair's new slot among the carried ones (set by
  // link_slots); the entries not carried (holes) take the places after them, so that dest is a
  // permutation, applied by swapping along its cycles. The result is the one of the merge in
  // carry_history.
  const bool ledger = !old_sums_.empty();
  permute_contacts(dest, uint32_t(carried), old_shear_, old_sums_, old_start_);
  old_shear_.resize(carried);
  contact_shear.swap(old_shear_);
  trim_capacity(contact_shear, carried);
  if (ledger) {
    old_sums_.resize(carried);
    old_start_.resize(carried);
    contact_sums.swap(old_sums_);
    contact_start.swap(old_start_);
    trim_capacity(contact_sums, carried);
    trim_capacity(contact_start, carried);
  }
}

void NeighborList::carry_history(const std::vector<uint32_t>& order, bool keep_ledger) {
  // The carried contacts get new entries in new-slot order: the arrays come out compacted.
  // (Without a permutation and with the ledger as it was, build carries in place instead.)
  std::size_t live = 0;
  for (uint32_t c : old_contact_) live += c != kNoContact;
  const bool ledger = keep_ledger;
  const bool old_ledger = !old_sums_.empty();
  contact_shear.reserve(live + live / 16 + 64);
  if (ledger) {
    contact_sums.reserve(live + live / 16 + 64);
    contact_start.reserve(live + live / 16 + 64);
  }
  auto carry = [&](uint32_t s, uint32_t old_c, bool flipped) {
    contact[s] = uint32_t(contact_shear.size());
    const Vec3 old = old_shear_[old_c];
    contact_shear.push_back(flipped ? -old : old);
    if (ledger) {
      contact_sums.push_back(old_ledger ? old_sums_[old_c] : LifeSums{});
      contact_start.push_back(old_ledger ? old_start_[old_c] : LifeStart{});
    }
  };
  if (old_offset_.empty() || live == 0) return;
  const std::size_t n = n_particles();
  if (order.empty()) {
    // Particles added since the last build sit at the end; the old ones kept their indices.
    const std::size_t n_old = old_offset_.size() - 1;
    CLINKER_CHECK(n_old <= n);
    for (std::size_t i = 0; i < n_old; ++i) {
      uint32_t a = old_offset_[i];
      const uint32_t a_end = old_offset_[i + 1];
      for (uint32_t s = offset[i]; s < offset[i + 1] && a < a_end; ++s) {
        while (a < a_end && old_neighbor_[a] < neighbor[s]) ++a;
        if (a < a_end && old_neighbor_[a] == neighbor[s] && old_contact_[a] != kNoContact) {
          carry(s, old_contact_[a], false);
        }
      }
    }
    return;
  }
  // After a permutation: re-key the touching pairs by their new indices, sort, merge.
  std::vector<uint32_t> inverse(n);
  for (std::size_t k = 0; k < n; ++k) inverse[order[k]] = uint32_t(k);
  struct Carried {
    uint64_t key;
    uint32_t contact;
    bool flipped;
  };
  std::vector<Carried> carried;
  carried.reserve(live);
  for (std::size_t i = 0; i < n; ++i) {
    for (uint32_t s = old_offset_[i]; s < old_offset_[i + 1]; ++s) {
      if (old_contact_[s] == kNoContact) continue;
      uint64_t a = inverse[i], b = inverse[old_neighbor_[s]];
      const bool flipped = a > b;
      if (flipped) std::swap(a, b);
      carried.push_back({(a << 32) | b, old_contact_[s], flipped});
    }
  }
  std::sort(carried.begin(), carried.end(),
            [](const Carried& x, const Carried& y) { return x.key < y.key; });
  std::size_t c = 0;
  for (std::size_t i = 0; i < n && c < carried.size(); ++i) {
    for (uint32_t s = offset[i]; s < offset[i + 1]; ++s) {
      const uint64_t key = (uint64_t(i) << 32) | neighbor[s];
      while (c < carried.size() && carried[c].key < key) ++c;
      if (c < carried.size() && carried[c].key == key) {
        carry(s, carried[c].contact, carried[c].flipped);
      }
    }
  }
}

}  // namespace clinker::dem
