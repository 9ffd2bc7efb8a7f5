// Cell lists and a half Verlet list with a skin, periodic in any axis, with per-pair contact
// history that survives rebuilds and re-sorting.
//
// Pairs (i, j) with j > i and |x_i - x_j - s| < R_i + R_j + skin are listed under i, sorted by j,
// where s is the periodic image shift of j (one of 27, stored as a code). Positions must be
// wrapped into the box in periodic axes before a build and must not be wrapped again until the
// next one (the stored shifts stay valid while nobody moves more than skin/2).
//
// Contact history lives per contact, not per slot: a slot holds the index of its pair's
// contact (`contact`, kNoContact when the pair does not touch), and the contact arrays hold the
// tangential spring ξ (`contact_shear`) and, with the ledger, the contact's life
// (`contact_sums`, `contact_start`). Only touching pairs pay for them (a list has about two slots
// per contact). A contact that starts during a force evaluation waits in its thread's ContactStarts
// and joins the arrays after the evaluation (commit_contacts, or each thread's file_started, in
// slot order whatever the thread count); one that ends leaves a hole, which the next contact its
// thread starts takes (so that a packing whose contacts come and go does not grow holes), and the
// arrays are compacted (in slot order) when the holes still pass 1/8 of the contacts and at every
// rebuild. Where a contact's entry lies changes no result. A rebuild carries every touching pair's
// history over to its new slot (a merge on (i, j), both lists being sorted); after a permutation of
// the particles, via the pair's new indices (ξ changes sign when i and j swap roles).
//
// The build runs on the simulation's threads (one parallel region, neighbor_list.cc): each phase
// splits its index range into contiguous shares in thread order and turns the shares' counts
// into offsets by prefix sums in that order, so every array is the one a serial build writes.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "dem/particles.h"
#include "dem/vec3.h"

namespace clinker::dem {

struct Domain {
  Vec3 lo, hi;  // m
  std::array<bool, 3> periodic{false, false, false};
  Vec3 length() const { return hi - lo; }
};

// Life of one contact, for the collision ledger (see ledger.h): the time and the summed
// dissipations in double precision (sums over many steps), the largest overlap and the impact
// speeds in single precision (relative 6e-8: far below the scatter of any spectrum built from
// them; CollisionRecord carries them as doubles). This whole form (36 bytes, 4-byte aligned) is
// the one of the walls' histories and of checkpoints; the pair contacts keep it split in two
// arrays by how often a step touches the fields (LifeSums every step, LifeStart at the start
// and the end only, and at every step only to test for a split with a finite max_duration),
// so that the per-step traffic is 20 bytes per contact, not 36.
#pragma pack(push, 4)
struct ContactLife {
  double start_time = 0;
  double normal_dissipated = 0;       // J
  double shear_dissipated = 0;        // J
  float max_overlap = 0;              // m
  float impact_normal_speed = 0;      // m/s, > 0 approaching
  float impact_tangential_speed = 0;  // m/s
};
#pragma pack(pop)
static_assert(sizeof(ContactLife) == 36);

// The fields of a pair contact's life that every step updates (20 bytes, 4-byte aligned, as
// ContactLife).
#pragma pack(push, 4)
struct LifeSums {
  double normal_dissipated = 0;  // J
  double shear_dissipated = 0;   // J
  float max_overlap = 0;         // m
};
#pragma pack(pop)
static_assert(sizeof(LifeSums) == 20);
// The fields set when the contact (or a piece of a split one) starts, read when it ends.
struct LifeStart {
  double start_time = 0;
  float impact_normal_speed = 0;      // m/s, > 0 approaching
  float impact_tangential_speed = 0;  // m/s
};
static_assert(sizeof(LifeStart) == 16);

inline ContactLife join_life(const LifeSums& h, const LifeStart& c) {
  ContactLife l;
  l.start_time = c.start_time;
  l.normal_dissipated = h.normal_dissipated;
  l.shear_dissipated = h.shear_dissipated;
  l.max_overlap = h.max_overlap;
  l.impact_normal_speed = c.impact_normal_speed;
  l.impact_tangential_speed = c.impact_tangential_speed;
  return l;
}
inline void split_life(const ContactLife& l, LifeSums& h, LifeStart& c) {
  h.normal_dissipated = l.normal_dissipated;
  h.shear_dissipated = l.shear_dissipated;
  h.max_overlap = l.max_overlap;
  c.start_time = l.start_time;
  c.impact_normal_speed = l.impact_normal_speed;
  c.impact_tangential_speed = l.impact_tangential_speed;
}

// Contacts started during one force evaluation by one thread, in slot order, until
// NeighborList::commit_contacts gives them their place in the contact arrays. `ended`: the entries
// of the contacts this thread ended (holes left in the arrays), in slot order.
struct ContactStarts {
  std::vector<uint32_t> slot;
  std::vector<Vec3> shear;
  std::vector<LifeSums> life_sums;    // with the ledger
  std::vector<LifeStart> life_start;  // with the ledger
  std::vector<uint32_t> ended;
  void clear() {
    slot.clear();
    shear.clear();
    life_sums.clear();
    life_start.clear();
    ended.clear();
  }
  std::size_t bytes() const {
    return slot.capacity() * 4 + shear.capacity() * sizeof(Vec3) +
           life_sums.capacity() * sizeof(LifeSums) + life_start.capacity() * sizeof(LifeStart) +
           ended.capacity() * 4;
  }
};

class NeighborList {
 public:
  static constexpr uint8_t kNoShift = 13;
  static constexpr uint32_t kNoContact = 0xffffffffu;
  // contact[s] with this bit (and not kNoContact): a contact started in the current force
  // evaluation, at that index of its thread's ContactStarts.
  static constexpr uint32_t kStarted = 0x80000000u;

  // Builds the list for `p` (already wrapped) and carries the history of the previous list
  // over. `order` (optional, empty if none): the particles were permuted since the last build,
  // new index k holding old particle order[k].
  void build(const Particles& p, const Domain& domain, double skin, int threads,
             const std::vector<uint32_t>& order, bool keep_ledger);

  std::size_t n_particles() const { return offset.empty() ? 0 : offset.size() - 1; }
  std::size_t n_slots() const { return neighbor.size(); }
  std::size_t n_touching() const { return contact_shear.size() - n_holes_; }
  // Entries of the contact arrays, holes included.
  std::size_t n_contact_entries() const { return contact_shear.size(); }
  bool touching(std::size_t s) const { return contact[s] != kNoContact; }
  // ξ of slot s's pair (zero when it does not touch).
  Vec3 spring(std::size_t s) const {
    return contact[s] == kNoContact ? Vec3{} : contact_shear[contact[s]];
  }
  // Ends slot s's contact without a ledger record (e.g. a pair that became bonded); outside a
  // force evaluation only.
  void forget_contact(std::size_t s);
  // After a force evaluation: the ended contacts of every thread leave their holes, the started
  // ones (in thread order, each in slot order) take holes or join the arrays' ends, and the
  // arrays are compacted when the holes pass 1/8 of the contacts. Clears `starts`.
  void commit_contacts(std::vector<ContactStarts>& starts, bool ledger);
  // commit_contacts in parallel, thread t filing starts[t] (its own holes, and its own slots'
  // contact indices): begin_commit(threads) before; then file_ended by every thread; then
  // grow_contacts by one (append_at[t]: file_ended's count for thread t, turned into the first
  // entry its appended contacts take); then file_started by every thread; then
  // contacts_committed. The arrays come out as commit_contacts leaves them.
  void begin_commit(std::size_t threads);
  std::size_t file_ended(const ContactStarts& starts, std::size_t thread);
  void grow_contacts(std::vector<std::size_t>& append_at, bool ledger);
  void file_started(ContactStarts& starts, std::size_t thread, std::size_t append_at, bool ledger);
  void contacts_committed();
  // For checkpoints: the contact arrays restored; recounts the holes.
  void contacts_restored();
  // The shortest periodic box length along an axis that build() accepts for a cut-off
  // 2 R_max + skin: just over two cut-offs (a pair is then within reach through one image only;
  // build, neighbor_list.cc, says why).
  static double shortest_periodic_length(double cut_off) { return 2 * cut_off * (1 + 1e-9); }
  const std::array<Vec3, 27>& shifts() const { return shift_; }
  std::array<int, 3> cells() const { return cells_; }
  std::size_t bytes() const;
  // bytes() split by what the arrays scale with: particles, slots, contacts, and the rest
  // (cell grid).
  void bytes_by_kind(std::size_t& per_particle, std::size_t& per_slot, std::size_t& per_contact,
                     std::size_t& other) const;
  // For checkpoints: the shift table, and restoring it with the cell grid.
  std::vector<Vec3> shifts_storage() const { return {shift_.begin(), shift_.end()}; }
  void restore_geometry(const std::vector<Vec3>& shifts, const Domain& domain, const Particles& p,
                        double skin);

  // CSR: slots of i are [offset[i], offset[i+1]).
  std::vector<uint32_t> offset, neighbor;
  std::vector<uint8_t> image;
  std::vector<uint32_t> contact;  // per slot: index into the contact arrays, or kNoContact
  // Per contact (holes included): the tangential spring ξ of the pair as listed (i < j's
  // slot), and its life in two parts (both empty unless the ledger is on).
  std::vector<Vec3> contact_shear;
  std::vector<LifeSums> contact_sums;
  std::vector<LifeStart> contact_start;
  bool has_lives() const { return !contact_sums.empty(); }
  // For checkpoints: the lives whole (ContactLife, the file's form), and back.
  std::vector<ContactLife> joined_lives() const;
  void set_lives(const std::vector<ContactLife>& lives);
  // Whether build() searches with AVX-512 where the CPU has it (pair_search_wide.h; the same
  // lists as the scalar search). Tests turn it off to compare.
  bool wide_search = true;
  // Whether build() may search in two levels where a few particles are much larger than the
  // rest (the P6's balls among clinker): cells sized by the small ones, the large ones' pairs
  // found apart (large_pairs); the same lists. Tests turn it off to compare.
  bool two_level_search = true;
  // Per slot, set by ForceContributor::neighbor_list_built: 1 skips the pair in the contact loop
  // (e.g. elements joined by a beam). Empty: no exclusions. Reset at every build.
  std::vector<uint8_t> excluded;
  // Reverse CSR: slots in which j appears as the neighbour, ascending (that is, by i).
  std::vector<uint32_t> reverse_offset, reverse_slot;

  // The parallel force pass splits the particles into one range per thread (range_begin: the
  // threads' first particles, then n). A particle with a listed neighbour i in an earlier
  // range is "gathered": its pair terms go to the pass-1 outputs and its thread sums them after
  // the barrier; every other particle's come only from its own thread and are added directly.
  // Recomputed when the ranges change or after a build or a restore:
  // - gathered(): 1 per particle;
  // - gathered_particles(): the gathered particles ascending, thread t's from gathered_begin()[t];
  // - gathered_slots(): the slots whose neighbour is gathered, ascending (pass 1 writes the
  //   outputs of the slot at gathered_slots()[q] to place q), thread t's from
  //   gathered_slot_begin()[t];
  // - gathered_output(): for the k-th reverse slot of the g-th gathered particle, its place q,
  //   at gathered_output_begin()[g] + k.
  void mark_gathered(const std::vector<std::size_t>& range_begin);
  const uint8_t* gathered() const { return gathered_.data(); }
  const std::vector<uint32_t>& gathered_particles() const { return gathered_particles_; }
  const std::vector<std::size_t>& gathered_begin() const { return gathered_begin_; }
  const std::vector<uint32_t>& gathered_slots() const { return gathered_slots_; }
  const std::vector<std::size_t>& gathered_slot_begin() const { return gathered_slot_begin_; }
  const std::vector<uint32_t>& gathered_output() const { return gathered_output_; }
  const std::vector<uint32_t>& gathered_output_begin() const { return gathered_output_begin_; }

 private:
  struct BuildTeam;  // the parallel build's scratch (neighbor_list.cc)
  void bin_particles(const Particles& p, const Domain& domain, BuildTeam& team, int thread);
  void find_pairs(const Particles& p, double skin, const Domain& domain, BuildTeam& team,
                  int thread);
  void large_pairs(const Particles& p, double skin, const Domain& domain, BuildTeam& team);
  void link_slots(BuildTeam& team, int thread);
  void carry_history(const std::vector<uint32_t>& order, bool keep_ledger);
  void carry_in_place(std::vector<uint32_t>& dest, std::size_t carried);
  void compact_contacts();
  void reserve_contacts(std::size_t n, bool ledger);
  std::array<Vec3, 27> shift_{};
  std::array<int, 3> cells_{1, 1, 1};
  // Entries no slot refers to, per thread of the force evaluation that ended them: a thread's
  // new contacts take its own holes (from the back), so that two threads do not write
  // neighbouring entries (false sharing) where their contacts interleave.
  std::vector<std::vector<uint32_t>> holes_;
  std::size_t n_holes_ = 0;
  void clear_holes();
  std::vector<uint8_t> gathered_;
  std::vector<uint32_t> gathered_particles_, gathered_slots_, gathered_output_;
  std::vector<uint32_t> gathered_output_begin_;
  std::vector<std::size_t> gathered_begin_, gathered_slot_begin_;
  std::vector<std::size_t> gathered_for_;  // the ranges they were marked for; empty: stale
  std::vector<uint32_t> old_offset_, old_neighbor_, old_contact_;
  std::vector<Vec3> old_shear_;
  std::vector<LifeSums> old_sums_;
  std::vector<LifeStart> old_start_;
  std::vector<uint32_t> cell_start_, cell_particles_, cell_of_;  // during a build only
};

// Image code of a shift (sx, sy, sz) in {-1, 0, 1}³.
constexpr uint8_t image_code(int sx, int sy, int sz) {
  return static_cast<uint8_t>((sx + 1) * 9 + (sy + 1) * 3 + (sz + 1));
}

}  // namespace clinker::dem
