// Batched pair loop (internal to lib/dem): the fast path of lammps_hertz_history (the benchmark
// law) and of the linear law (the mills'), where every pair takes one row of the law's table,
// with or without the energy terms and the collision ledger. The sweeps A, C and D are shared;
// sweep B is the law's (lammps_law_batch here and in batch_kernel.cc, linear_law_batch in
// batch_linear.cc).
//
// The generic loop (force_kernels.h) evaluates each touching pair as it meets it; its chain
// sqrt → divide → law → Coulomb is latency-bound and branchy. Here a chunk of particles is
// processed in three sweeps:
//   A. cull: for every slot, the distance test, with a branch-free compaction of the touching
//      pairs (every slot writes, the count advances only for a touching one; with AVX-512, 8
//      slots at a time, cull_slots_wide); then their other inputs are gathered into a
//      structure-of-arrays batch;
//   B. law: the law over the batch, straight-line code with selects instead of branches, which
//      the compiler vectorises (2 doubles per SSE2 register on generic x86-64);
//   C. scatter: forces and torques added in exactly the order of the generic serial loop (or
//      written to the per-slot buffer of the parallel form).
// Every floating-point operation of LammpsHertzHistory::compute and of the generic loop is
// performed on the same operands in the same order (packed IEEE operations round like scalar
// ones, and no FMA is generated for generic x86-64), so the results are bitwise those of the
// generic path; tests check it for both laws (threads_test.cc).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/check.h"
#include "dem/contact_laws.h"
#include "dem/force_kernels.h"

namespace clinker::dem::internal {

// One row of a linear law's table as the batched law reads it per pair, where the particles'
// materials differ (the P6's balls and clinker): the parameters and the factors the one-row loop
// takes out of the loop, computed with the same operations.
struct LinearRow {
  double kn = 0, kt = 0, cn_factor = 0, ct_factor = 0, friction = 0, mu_r = 0, adhesion = 0;
  bool clip = true, rolls = false, kt_zero = true;
  static LinearRow of(const LinearSpringDashpot::Params& p) {
    LinearRow r;
    r.kn = p.kn;
    r.kt = p.kt;
    r.cn_factor = 2.0 * p.zeta_n;
    r.ct_factor = 2.0 * p.zeta_t;
    r.friction = p.friction;
    r.mu_r = p.rolling_friction;
    r.adhesion = 2.0 * M_PI * p.work_of_adhesion;
    r.clip = !p.allow_tensile;
    r.rolls = p.rolling_friction != 0.0;
    r.kt_zero = p.kt == 0.0;
    return r;
  }
};

// Scratch of one thread: structure of arrays, one entry per touching pair of the chunk.
struct PairBatch {
  static constexpr std::size_t kFields = 36;
  static constexpr std::size_t kChunk = 64;  // particles per chunk, at most
  std::size_t capacity = 0, pair_stride = 0;
  std::vector<double> storage;
  std::vector<uint32_t> slot, j, i, contact, reset, reset_owner, reset_contact;
  std::vector<uint32_t> row;  // per touching pair: its table row (a table of several rows)
  double* f[kFields] = {};
  // Monodisperse systems (every sphere of one radius and one mass, as both benchmarks): the
  // pair's R_i + R_j, R*, m* are then constants, computed once with the generic loop's
  // operations (the same bits), and the per-pair loads of radii and masses are skipped. Checked
  // at each list build (only thread 0's batch holds it).
  bool uniform = false;
  double radius = 0, mass = 0;
  // Whether every particle has one material, `material` (then a table of several materials,
  // a mill's balls and walls, gives every pair the same row, and the batched loop may run).
  bool one_material = false;
  int32_t material = 0;
  // The linear law's rows, where the particles' materials differ (LinearRow; thread 0's batch).
  std::vector<LinearRow> rows;
  int64_t checked_at_build = -1;
  // Whether chunks may hold up to kLarge slots (else kSmall): only where the larger scratch of
  // every thread is under 2 % of the particles' memory budget (400 bytes each), so that a small
  // system does not pay for it (set with `uniform`, from thread 0's batch).
  bool large_chunks = false;
  // Whether the cull takes its AVX-512 form (wide_available, wide.h; set with `uniform`).
  bool wide_cull = false;
  // The serial scatter's sums per particle of a chunk (force, torque, energy terms), zero
  // between chunks: each entry is reset where it is applied. Filled anew for every chunk, they
  // cost 13 % of the scatter's samples with the energy terms (five `rep stos` a chunk).
  struct OwnSums {
    Vec3 f[kChunk] = {}, t[kChunk] = {};
    double e[3][kChunk] = {};
  };
  OwnSums own;
  static bool large_chunks_fit(std::size_t particles, int threads) {
    return double(kFields * kLarge * sizeof(double)) * threads <= 0.02 * 400.0 * double(particles);
  }
  // The cull writes one entry per slot of the chunk (branch-free compaction).
  void reserve(std::size_t n) {
    if (n <= capacity) return;
    capacity = n + n / 4 + 16;
    slot.resize(capacity);
    j.resize(capacity);
    i.resize(capacity);
    contact.resize(capacity);
    reset.resize(capacity);
    reset_owner.resize(capacity);
    reset_contact.resize(capacity);
    row.resize(capacity);
  }
  // The fields, one entry per touching pair of the chunk, `pair_stride` apart. Up to kLarge
  // pairs the stride is one of two constants, kSmall or kLarge, so that the sweeps address all
  // the fields from one register (batch_field); more pairs than that (a particle with more
  // slots, as a big ball among small grains) take a variable stride. The small one keeps a
  // small system's scratch at 34 kB a thread (with only the large one, 67 kB, the 2-thread bed
  // of the memory test, 4000 spheres, was at 99.4 % of its budget); in a large system
  // (large_chunks) chunks of up to kLarge slots take it when they need it (the 20 000-sphere
  // chute's step 2-3 % shorter than with the small one alone). Not 512: a 4 kB stride puts
  // every field of a pair in the same L1 set, and both benchmark steps took twice as long.
  static constexpr std::size_t kSmall = 128, kLarge = 256;
  void reserve_pairs(std::size_t n) {
    const std::size_t stride = n <= kSmall ? kSmall : n <= kLarge ? kLarge : n + n / 4 + 16;
    if (stride == pair_stride) return;
    if (storage.size() < kFields * stride) storage.assign(kFields * stride, 0.0);
    pair_stride = stride;
    for (std::size_t k = 0; k < kFields; ++k) f[k] = storage.data() + k * pair_stride;
  }
  std::size_t bytes() const {
    return storage.capacity() * sizeof(double) +
           (slot.capacity() + j.capacity() + i.capacity() + contact.capacity() + reset.capacity() +
            reset_owner.capacity() + reset_contact.capacity() + row.capacity()) *
               sizeof(uint32_t);
  }
};

// clang-format off
enum BatchField : std::size_t {
  kDx, kDy, kDz, kRsq, kRi, kRj, kMi, kMj,  // inputs: x_i - x_j, |.|², radii, masses
  kVx, kVy, kVz,                            // v_i - v_j
  kWix, kWiy, kWiz, kWjx, kWjy, kWjz,       // ω_i, ω_j
  kSx, kSy, kSz,                            // tangential spring in
  kSox, kSoy, kSoz,                         // tangential spring out
  kFx, kFy, kFz,                            // force on i
  kTx, kTy, kTz,                            // tor = n × f_t
  kEn, kEs, kEel, kOv,                      // energy terms (normal, shear, elastic), overlap
  kTjx, kTjy, kTjz,                         // linear law: j's torque term (kTx.. then i's)
  kBatchFields
};
// clang-format on
static_assert(kBatchFields == PairBatch::kFields);

// Sweep B (batch_kernel.cc): the law of LammpsHertzHistory::compute over n entries, branch-free
// and vectorised. Built for generic x86-64 (SSE2) and, selected at run time, for AVX2 and
// AVX-512 (without FMA contraction, -ffp-contract=off, so all round alike and like the scalar
// law). With `energy`, also the energy terms of
// compute<true> and the overlap.
// Constants of a monodisperse system (PairBatch::uniform), as the generic loop computes them.
struct UniformPair {
  double ri = 0, rj = 0, radsum = 0, r_eff = 0, m_eff = 0;
  double inv_radsum = 0;  // the linear law's contact-point arms: 1 / (R_i + R_j)
  static UniformPair of(double radius, double mass) {
    UniformPair u;
    u.ri = radius;
    u.rj = radius;
    u.radsum = radius + radius;
    u.r_eff = radius * radius / u.radsum;
    u.m_eff = mass * mass / (mass + mass);
    u.inv_radsum = 1.0 / u.radsum;
    return u;
  }
};

// The per-contact energy terms the law writes: none; the ledger's (normal and shear dissipation,
// overlap); or the energy account's (those and the elastic energy).
enum class EnergyTerms : uint8_t { kNone = 0, kLedger = 1, kAccount = 2 };
constexpr EnergyTerms energy_terms(bool account, bool ledger) {
  return account ? EnergyTerms::kAccount : ledger ? EnergyTerms::kLedger : EnergyTerms::kNone;
}

// `stride`: the fields are that far apart (f[k] = f[0] + k stride), PairBatch::kSmall or kLarge;
// 0: any stride (through f).
void lammps_law_batch(const LammpsHertzHistory::Params& p, bool update, double dt, double* const* f,
                      std::size_t n, EnergyTerms terms = EnergyTerms::kNone,
                      const UniformPair* uniform = nullptr, std::size_t stride = 0);

// Sweep B for the linear law (batch_linear.cc): LinearSpringDashpot::compute over n entries, as
// the generic loop fills its kinematics (contact-point arms), with its rolling couple and
// adhesion; writes the force, the spring, i's torque term a_i tor - M_r (kTx..) and j's,
// a_j tor + M_r (kTjx..), and the energy terms as lammps_law_batch does.
// With `rows`, pair e takes rows[row[e]] instead of p (and uniform must be null).
void linear_law_batch(const LinearSpringDashpot::Params& p, bool update, double dt,
                      double* const* f, std::size_t n, EnergyTerms terms = EnergyTerms::kNone,
                      const UniformPair* uniform = nullptr, std::size_t stride = 0,
                      const LinearRow* rows = nullptr, const uint32_t* row = nullptr);

// The batched law of `Law` (the laws that have one; rows: the linear law's only).
template <class Law>
inline void law_batch(const typename Law::Params& p, bool update, double dt, double* const* f,
                      std::size_t n, EnergyTerms terms, const UniformPair* uniform,
                      std::size_t stride, const LinearRow* rows, const uint32_t* row) {
  if constexpr (std::is_same_v<Law, LammpsHertzHistory>) {
    CLINKER_CHECK(rows == nullptr);
    lammps_law_batch(p, update, dt, f, n, terms, uniform, stride);
  } else {
    static_assert(std::is_same_v<Law, LinearSpringDashpot>);
    linear_law_batch(p, update, dt, f, n, terms, uniform, stride, rows, row);
  }
}

// Sweep A1 over the slots of particles [b, e): the distance test, compacted without branches
// into (slot, owner) of the touching pairs; returns their number. Slots that stopped touching
// go to `reset` (their contacts are ended by the caller).
// The three scalar sweeps (A1, A2, C) are kept out of line: inlined into the pass, the ledger's
// form (two gathers, the fused scatter) ran out of registers and its extra share of the step was
// 3-4 points higher (ninth session, docs/dem-benchmarks.md); out of line, the step without the
// ledger is unchanged.
template <bool kUniform>
__attribute__((noinline)) std::size_t cull_slots(
    const Vec3* __restrict x, const double* __restrict radius, const uint32_t* __restrict offset,
    const uint32_t* __restrict neighbor, const uint8_t* __restrict image,
    const uint32_t* __restrict contact, const uint8_t* __restrict excluded,
    const Vec3* __restrict shifts, std::size_t b, std::size_t e, uint32_t* __restrict slot,
    uint32_t* __restrict owner, uint32_t* __restrict reset, uint32_t* __restrict reset_owner,
    std::size_t& n_reset, double uniform_radsum) {
  std::size_t n = 0, r = 0;
  for (std::size_t i = b; i < e; ++i) {
    const Vec3 xi = x[i];
    const double ri = kUniform ? 0.0 : radius[i];
    for (uint32_t s = offset[i]; s < offset[i + 1]; ++s) {
      const uint32_t j = neighbor[s];
      Vec3 xj = x[j];
      if (image[s] != NeighborList::kNoShift) xj = xj + shifts[image[s]];
      const Vec3 del = xi - xj;
      const double radsum = kUniform ? uniform_radsum : ri + radius[j];
      bool in = norm2(del) < radsum * radsum;
      if (excluded) in = in & !excluded[s];
      slot[n] = s;
      owner[n] = uint32_t(i);
      n += in ? 1 : 0;
      reset[r] = s;
      reset_owner[r] = uint32_t(i);
      r += (!in & (contact[s] != NeighborList::kNoContact)) ? 1 : 0;
    }
  }
  n_reset = r;
  return n;
}

// Sweep A1 with AVX-512 (batch_kernel.cc): cull_slots's outputs, bitwise (every lane performs
// the scalar loop's operations), 8 slots at a time; `slot`, `owner`, `reset` and `reset_owner`
// need room for 8 entries past the chunk's slots. Only where wide_available() (wide.h) says the
// CPU has it (checked at run time; the rest of the library is built for generic x86-64).
template <bool kUniform>
std::size_t cull_slots_wide(const Vec3* x, const double* radius, const uint32_t* offset,
                            const uint32_t* neighbor, const uint8_t* image, const uint32_t* contact,
                            const uint8_t* excluded, const Vec3* shifts, std::size_t b,
                            std::size_t e, uint32_t* slot, uint32_t* owner, uint32_t* reset,
                            uint32_t* reset_owner, std::size_t& n_reset, double uniform_radsum);

// Sweep A2: the law's inputs of the n touching pairs, as the generic loop computes them.
// Field k of a batch whose fields are kCap apart (0: the pointer table's stride).
template <std::size_t kCap>
inline double* batch_field(double* const* f, std::size_t k) {
  return kCap ? f[0] + k * kCap : f[k];
}

// With kRows, also each pair's table row, material_i × n_materials + material_j.
template <bool kUniform, std::size_t kCap, bool kRows = false>
__attribute__((noinline)) void gather_pairs(
    const Vec3* __restrict x, const Vec3* __restrict v, const Vec3* __restrict w,
    const double* __restrict radius, const double* __restrict mass,
    const uint32_t* __restrict neighbor, const uint8_t* __restrict image,
    const uint32_t* __restrict contact, const Vec3* __restrict shear, const Vec3* __restrict shifts,
    const uint32_t* __restrict slot, const uint32_t* __restrict owner, uint32_t* __restrict partner,
    uint32_t* __restrict contact_of, double* const* f, std::size_t n,
    const int32_t* __restrict material = nullptr, int n_materials = 1,
    uint32_t* __restrict row = nullptr) {
  double* __restrict dx = batch_field<kCap>(f, kDx);
  double* __restrict dy = batch_field<kCap>(f, kDy);
  double* __restrict dz = batch_field<kCap>(f, kDz);
  double* __restrict rsq = batch_field<kCap>(f, kRsq);
  double* __restrict ri = batch_field<kCap>(f, kRi);
  double* __restrict rj = batch_field<kCap>(f, kRj);
  double* __restrict mi = batch_field<kCap>(f, kMi);
  double* __restrict mj = batch_field<kCap>(f, kMj);
  double* __restrict vx = batch_field<kCap>(f, kVx);
  double* __restrict vy = batch_field<kCap>(f, kVy);
  double* __restrict vz = batch_field<kCap>(f, kVz);
  double* __restrict wix = batch_field<kCap>(f, kWix);
  double* __restrict wiy = batch_field<kCap>(f, kWiy);
  double* __restrict wiz = batch_field<kCap>(f, kWiz);
  double* __restrict wjx = batch_field<kCap>(f, kWjx);
  double* __restrict wjy = batch_field<kCap>(f, kWjy);
  double* __restrict wjz = batch_field<kCap>(f, kWjz);
  double* __restrict sx = batch_field<kCap>(f, kSx);
  double* __restrict sy = batch_field<kCap>(f, kSy);
  double* __restrict sz = batch_field<kCap>(f, kSz);
  for (std::size_t e = 0; e < n; ++e) {
    const uint32_t s = slot[e], i = owner[e];
    const uint32_t j = neighbor[s];
    partner[e] = j;
    if constexpr (kRows) row[e] = uint32_t(material[i] * n_materials + material[j]);
    const uint32_t c = contact[s];
    contact_of[e] = c;
    Vec3 xj = x[j];
    if (image[s] != NeighborList::kNoShift) xj = xj + shifts[image[s]];
    const Vec3 del = x[i] - xj;
    const Vec3 vr = v[i] - v[j];
    const Vec3 wi = w[i], wj = w[j];
    const Vec3 sh = c != NeighborList::kNoContact ? shear[c] : Vec3{};
    dx[e] = del.x;
    dy[e] = del.y;
    dz[e] = del.z;
    rsq[e] = norm2(del);
    if constexpr (!kUniform) {
      ri[e] = radius[i];
      rj[e] = radius[j];
      mi[e] = mass[i];
      mj[e] = mass[j];
    }
    vx[e] = vr.x;
    vy[e] = vr.y;
    vz[e] = vr.z;
    wix[e] = wi.x;
    wiy[e] = wi.y;
    wiz[e] = wi.z;
    wjx[e] = wj.x;
    wjy[e] = wj.y;
    wjz[e] = wj.z;
    sx[e] = sh.x;
    sy[e] = sh.y;
    sz[e] = sh.z;
  }
}

// Ledger state of a touching pair, as the generic loop's advance_life does it (scalar; the
// start of a contact recomputes the kinematics exactly as the generic loop fills them).
struct BatchLedger {
  const PassContext* c = nullptr;
  std::vector<CollisionRecord>* records = nullptr;
};

// The fields start_life reads, as pair_pass fills them for a law with these arms.
template <Arms kArms>
inline ContactKinematics batch_kinematics(const double* const* f, std::size_t e, double ri,
                                          double rj) {
  ContactKinematics k;
  k.del = Vec3{f[kDx][e], f[kDy][e], f[kDz][e]};
  k.r = std::sqrt(f[kRsq][e]);
  k.rinv = 1.0 / k.r;
  k.overlap = f[kOv][e];
  k.v_rel = Vec3{f[kVx][e], f[kVy][e], f[kVz][e]};
  if constexpr (kArms == Arms::kRadius) {
    k.w_arm = Vec3{(ri * f[kWix][e] + rj * f[kWjx][e]) * k.rinv,
                   (ri * f[kWiy][e] + rj * f[kWjy][e]) * k.rinv,
                   (ri * f[kWiz][e] + rj * f[kWjz][e]) * k.rinv};
  } else {
    const double radsum = ri + rj;
    k.w_arm = (1.0 / radsum) * (ri * Vec3{f[kWix][e], f[kWiy][e], f[kWiz][e]} +
                                rj * Vec3{f[kWjx][e], f[kWjy][e], f[kWjz][e]});
  }
  return k;
}

// h's dissipations += (normal, shear): one two-lane addition where SSE2 is there (the same two
// roundings as two scalar additions; the sums lie side by side in LifeSums), which took a load,
// an addition and a store per contact off the ledger's scatter.
__attribute__((always_inline)) inline void add_dissipation(LifeSums& h, double normal,
                                                           double shear) {
  static_assert(offsetof(LifeSums, shear_dissipated) == offsetof(LifeSums, normal_dissipated) + 8);
#if defined(__SSE2__)
  double* d = &h.normal_dissipated;
  _mm_storeu_pd(d, _mm_add_pd(_mm_loadu_pd(d), _mm_set_pd(shear, normal)));
#else
  h.normal_dissipated += normal;
  h.shear_dissipated += shear;
#endif
}

// A contact that starts in sweep C: its spring filed in `out`, and with kSums its life (start_life,
// then this step's terms, as advance_life does). Returns its index in the thread's starts.
template <bool kSums, Arms kArms>
__attribute__((noinline)) uint32_t start_contact(ContactOut& out, uint32_t s, Vec3 xi,
                                                 double* const* f, std::size_t e, double ri,
                                                 double rj, double time) {
  const uint32_t cid = out.start(s, xi);
  if constexpr (kSums) {
    LifeSums& h = out.starts->life_sums.emplace_back();
    LifeStart& st = out.starts->life_start.emplace_back();
    start_life(h, st, batch_kinematics<kArms>(f, e, ri, rj), time);
    h.max_overlap = std::max(h.max_overlap, float(f[kOv][e]));
    add_dissipation(h, f[kEn][e], f[kEs][e]);
  }
  return cid;
}

// Sweep C over particles [b, e): forces and torques in the generic loop's order (serial form),
// or the parallel form's outputs; a contact that starts files its spring in `out`. With kEnergy,
// the per-particle energy terms (summed over each particle's pairs in slot order, as the generic
// loop does). With kSums (the ledger without splits): each contact's sums advanced in place as
// advance_life does (the sums += this step's terms, the largest overlap kept), and a contact
// that starts files its life in `out` too (start_life, then the same advance).
// kArms: the law's; with contact-point arms (the linear law) the law wrote both torque terms.
template <bool kSerial, bool kEnergy, bool kUniform, bool kSums, std::size_t kCap, Arms kArms>
__attribute__((noinline)) void scatter_pairs(
    const double* __restrict radius, const double* __restrict mass, Vec3* __restrict fo,
    Vec3* __restrict tq, uint32_t* __restrict contact, Vec3* __restrict shear, ContactOut& out,
    Vec3 gravity, const uint32_t* __restrict slot, const uint32_t* __restrict owner,
    const uint32_t* __restrict partner, const uint32_t* __restrict contact_of, double* const* f,
    std::size_t n, std::size_t b, std::size_t e_end, double* __restrict energy,
    double uniform_radius, PairBatch::OwnSums& own, LifeSums* __restrict sums = nullptr,
    double time = 0) {
  const double* __restrict sx = batch_field<kCap>(f, kSox);
  const double* __restrict sy = batch_field<kCap>(f, kSoy);
  const double* __restrict sz = batch_field<kCap>(f, kSoz);
  const double* __restrict fx = batch_field<kCap>(f, kFx);
  const double* __restrict fy = batch_field<kCap>(f, kFy);
  const double* __restrict fz = batch_field<kCap>(f, kFz);
  const double* __restrict tx = batch_field<kCap>(f, kTx);
  const double* __restrict ty = batch_field<kCap>(f, kTy);
  const double* __restrict tz = batch_field<kCap>(f, kTz);
  [[maybe_unused]] const double* __restrict en = batch_field<kCap>(f, kEn);
  [[maybe_unused]] const double* __restrict es = batch_field<kCap>(f, kEs);
  [[maybe_unused]] const double* __restrict eel = batch_field<kCap>(f, kEel);
  [[maybe_unused]] const double* __restrict ov = batch_field<kCap>(f, kOv);
  [[maybe_unused]] const double* __restrict tjx = batch_field<kCap>(f, kTjx);
  [[maybe_unused]] const double* __restrict tjy = batch_field<kCap>(f, kTjy);
  [[maybe_unused]] const double* __restrict tjz = batch_field<kCap>(f, kTjz);
  // Pair e of particle i (radius ri): its spring, contact and life, the force and torque on j,
  // and i's sums (each from zero in pair order, as the generic loop sums them).
  auto pair_terms = [&](std::size_t e, double ri, Vec3& fi, Vec3& ti, double& e_normal,
                        double& e_shear, double& e_elastic) {
    const uint32_t s = slot[e], j = partner[e];
    uint32_t cid = contact_of[e];
    const Vec3 xi{sx[e], sy[e], sz[e]};
    if constexpr (kSums) {
      // The lives stream from memory (their first touch in the step is here): their line 12
      // pairs ahead is fetched now (bed 10.0 -> 9.4 % of the step with the ledger, 4 pairs).
      if (e + 12 < n) {
        const uint32_t ahead = contact_of[e + 12];
        if (ahead != NeighborList::kNoContact) __builtin_prefetch(&sums[ahead], 1, 3);
      }
    }
    if (cid != NeighborList::kNoContact) {
      shear[cid] = xi;
      if constexpr (kSums) {
        LifeSums& h = sums[cid];
        h.max_overlap = std::max(h.max_overlap, float(ov[e]));
        add_dissipation(h, en[e], es[e]);
      }
    } else {
      // Rare (a contact starts): out of line, so that the common path keeps its pointers in
      // registers.
      cid = start_contact<kSums, kArms>(out, s, xi, f, e, ri, kUniform ? uniform_radius : radius[j],
                                        time);
      contact[s] = cid;
    }
    const Vec3 force{fx[e], fy[e], fz[e]};
    const Vec3 tor{tx[e], ty[e], tz[e]};
    fi += force;
    Vec3 tj;
    if constexpr (kArms == Arms::kRadius) {
      tj = (kUniform ? uniform_radius : radius[j]) * tor;
      ti -= ri * tor;
    } else {
      tj = Vec3{tjx[e], tjy[e], tjz[e]};
      ti -= tor;  // a_i tor - M_r, as the law computed it
    }
    if constexpr (kSerial) {
      fo[j] -= force;
      tq[j] -= tj;
    } else {
      out.to_j(s, j, force, tj, fo, tq);
    }
    if constexpr (kEnergy) {
      e_normal += en[e];
      e_shear += es[e];
      e_elastic += eel[e];
    }
  };
  // i's sums applied: f_i is final then (the later particles' pairs add to partners j > i only).
  auto own_terms = [&](std::size_t i, Vec3 fi, Vec3 ti, double e_normal, double e_shear,
                       double e_elastic) {
    if constexpr (kSerial) {
      fo[i] += fi;
      tq[i] += ti;
      fo[i] += mass[i] * gravity;
    } else {
      out.own(i, fi, ti, mass[i], gravity, fo, tq);
    }
    if constexpr (kEnergy) {
      energy[3 * i] = e_normal;
      energy[3 * i + 1] = e_shear;
      energy[3 * i + 2] = e_elastic;
    }
  };
  if constexpr (kSerial) {
    // One loop over the chunk's pairs, i's sums kept per particle of the chunk and applied after
    // it: looping over the particles and each one's pairs, the inner loop's exit (0-3 pairs a
    // particle) was mispredicted about once a particle. Applying i's sums after the later
    // particles' pairs changes no operation's operands: those pairs add to partners j > i' > i.
    // (In the parallel form the same was slower: docs/dem-benchmarks.md, twelfth session.)
    CLINKER_CHECK(e_end - b <= PairBatch::kChunk);
    Vec3* __restrict fi_of = own.f;
    Vec3* __restrict ti_of = own.t;
    double* __restrict en_of = own.e[0];
    double* __restrict es_of = own.e[1];
    double* __restrict eel_of = own.e[2];
    for (std::size_t e = 0; e < n; ++e) {
      const std::size_t k = owner[e] - b;
      const double ri = kUniform ? uniform_radius : radius[owner[e]];
      pair_terms(e, ri, fi_of[k], ti_of[k], en_of[k], es_of[k], eel_of[k]);
    }
    for (std::size_t i = b; i < e_end; ++i) {
      const std::size_t k = i - b;
      own_terms(i, fi_of[k], ti_of[k], en_of[k], es_of[k], eel_of[k]);
      fi_of[k] = Vec3{};
      ti_of[k] = Vec3{};
      if constexpr (kEnergy) en_of[k] = es_of[k] = eel_of[k] = 0.0;
    }
  } else {
    std::size_t e = 0;
    for (std::size_t i = b; i < e_end; ++i) {
      const double ri = kUniform ? uniform_radius : radius[i];
      Vec3 fi{}, ti{};
      double e_normal = 0, e_shear = 0, e_elastic = 0;
      for (; e < n && owner[e] == i; ++e) pair_terms(e, ri, fi, ti, e_normal, e_shear, e_elastic);
      own_terms(i, fi, ti, e_normal, e_shear, e_elastic);
    }
  }
}

// Sweep D over the chunk's touching pairs, after C: the contacts' lives advanced as advance_life
// does (the kinematics of a contact's start recomputed only where a life starts or is split) and
// the records: those of the contacts that ended (`reset`, in slot order) merged in slot order with
// those of split contacts, the generic loop's order. A split can only happen with a finite
// max_duration (t - t_start >= inf never holds), so with an infinite one the check is skipped and
// the ended contacts' records go out in one run (and LifeStart is read only for those).
template <bool kUniform, Arms kArms>
__attribute__((noinline)) void ledger_pairs(
    const double* __restrict radius, LifeSums* __restrict sums, LifeStart* __restrict starts,
    ContactOut& out, const uint32_t* __restrict slot, const uint32_t* __restrict owner,
    const uint32_t* __restrict partner, const uint32_t* __restrict contact_of, double* const* f,
    std::size_t n, const BatchLedger& ledger, const uint32_t* __restrict reset,
    const uint32_t* __restrict reset_owner, const uint32_t* __restrict reset_contact,
    std::size_t n_reset, double uniform_radius) {
  const double* __restrict en = f[kEn];
  const double* __restrict es = f[kEs];
  const double* __restrict ov = f[kOv];
  std::size_t r = 0;
  [[maybe_unused]] auto end_contacts_before = [&](uint32_t limit) {
    const PassContext& c = *ledger.c;
    const Particles& p = *c.particles;
    for (; r < n_reset && reset[r] < limit; ++r) {
      const uint32_t s = reset[r], j = c.list->neighbor[s];
      const uint32_t cid = reset_contact[r];
      ledger.records->push_back(make_record(p, reset_owner[r], p.id[j], p.group[j], sums[cid],
                                            starts[cid], c.time, false));
    }
  };
  {
    const PassContext& c = *ledger.c;
    const double time = c.time, max_duration = c.max_duration;
    const bool may_split = max_duration < std::numeric_limits<double>::infinity();
    // Lives started now join the thread's starts in slot order (the order of out.start).
    for (std::size_t e = 0; e < n; ++e) {
      const uint32_t cid = contact_of[e];
      const bool was_touching = cid != NeighborList::kNoContact;
      if (!was_touching) {
        const uint32_t i = owner[e], j = partner[e];
        const double ri = kUniform ? uniform_radius : radius[i];
        const double rj = kUniform ? uniform_radius : radius[j];
        out.starts->life_sums.emplace_back();
        out.starts->life_start.emplace_back();
        start_life(out.starts->life_sums.back(), out.starts->life_start.back(),
                   batch_kinematics<kArms>(f, e, ri, rj), time);
      }
      LifeSums& h = was_touching ? sums[cid] : out.starts->life_sums.back();
      h.max_overlap = std::max(h.max_overlap, float(ov[e]));
      add_dissipation(h, en[e], es[e]);
      if (may_split) {
        LifeStart& st = was_touching ? starts[cid] : out.starts->life_start.back();
        if (time - st.start_time >= max_duration) {
          const uint32_t i = owner[e], j = partner[e];
          const double ri = kUniform ? uniform_radius : radius[i];
          const double rj = kUniform ? uniform_radius : radius[j];
          const Particles& p = *c.particles;
          end_contacts_before(slot[e]);
          ledger.records->push_back(make_record(p, i, p.id[j], p.group[j], h, st, time, true));
          start_life(h, st, batch_kinematics<kArms>(f, e, ri, rj), time);
        }
      }
    }
    end_contacts_before(UINT32_MAX);
  }
}

// The batched pair pass over particles [begin, end) of a law with a batched sweep B (law_batch):
// the same effects as pair_pass<LawTable<Law>, true, kEnergy, kLedger, kSerial> (or a table of
// several materials where every particle has one, whose pairs then all take `params`) followed
// (serial form) by the
// gravity loop: f_i += m_i g right after particle i's last pair term, which is where the
// generic code's separate gravity loop finds f_i final too.
// With the ledger and no splits (an infinite max_duration), the contacts' sums are advanced in
// the scatter (read, advanced and written back next to ξ) and sweep D is not needed: the ended
// contacts' records go out after the scatter, in slot order.
template <class Law, bool kSerial, bool kEnergy, bool kLedger, bool kUniform, bool kRows>
void pair_pass_batched_as(const PassContext& c, const typename Law::Params& params,
                          std::size_t begin, std::size_t end, ContactOut& out, Vec3 gravity,
                          PairBatch& batch, std::vector<CollisionRecord>* records,
                          const PairBatch& shape, int n_materials) {
  constexpr Arms kArms = Law::kArms;
  const LinearRow* rows = kRows ? shape.rows.data() : nullptr;
  constexpr std::size_t kChunk = PairBatch::kChunk;
  Particles& p = *c.particles;
  NeighborList& nl = *c.list;
  const uint32_t* offset = nl.offset.data();
  const uint8_t* excluded = nl.excluded.empty() ? nullptr : nl.excluded.data();
  const Vec3* shifts = nl.shifts().data();
  const BatchLedger ledger{&c, records};
  const UniformPair u = UniformPair::of(shape.radius, shape.mass);
  const bool fused = kLedger && !(c.max_duration < std::numeric_limits<double>::infinity());
  const std::size_t slot_limit = shape.large_chunks ? PairBatch::kLarge : PairBatch::kSmall;
  const bool wide = shape.wide_cull;
  // Sweeps A2, B, C of one chunk, with the batch's fields kCap apart (0: variable).
  auto sweeps = [&]<std::size_t kCap>(std::integral_constant<std::size_t, kCap>, std::size_t b,
                                      std::size_t e_end, std::size_t n, std::size_t n_reset) {
    if constexpr (kLedger) {
      if (fused) {
        gather_pairs<kUniform, kCap, kRows>(
            p.position.data(), p.velocity.data(), p.angular_velocity.data(), p.radius.data(),
            p.mass.data(), nl.neighbor.data(), nl.image.data(), nl.contact.data(),
            nl.contact_shear.data(), shifts, batch.slot.data(), batch.i.data(), batch.j.data(),
            batch.contact.data(), batch.f, n, p.material.data(), n_materials, batch.row.data());
        law_batch<Law>(params, c.update, c.dt, batch.f, n, energy_terms(kEnergy, true),
                       kUniform ? &u : nullptr, kCap, rows, batch.row.data());
        scatter_pairs<kSerial, kEnergy, kUniform, true, kCap, kArms>(
            p.radius.data(), p.mass.data(), p.force.data(), p.torque.data(), nl.contact.data(),
            nl.contact_shear.data(), out, gravity, batch.slot.data(), batch.i.data(),
            batch.j.data(), batch.contact.data(), batch.f, n, b, e_end, c.energy, u.ri, batch.own,
            nl.contact_sums.data(), c.time);
        const LifeSums* sums = nl.contact_sums.data();
        const LifeStart* starts = nl.contact_start.data();
        for (std::size_t r = 0; r < n_reset; ++r) {
          const uint32_t j = nl.neighbor[batch.reset[r]], cid = batch.reset_contact[r];
          records->push_back(make_record(p, batch.reset_owner[r], p.id[j], p.group[j], sums[cid],
                                         starts[cid], c.time, false));
        }
        return;
      }
    }
    gather_pairs<kUniform, kCap, kRows>(
        p.position.data(), p.velocity.data(), p.angular_velocity.data(), p.radius.data(),
        p.mass.data(), nl.neighbor.data(), nl.image.data(), nl.contact.data(),
        nl.contact_shear.data(), shifts, batch.slot.data(), batch.i.data(), batch.j.data(),
        batch.contact.data(), batch.f, n, p.material.data(), n_materials, batch.row.data());
    law_batch<Law>(params, c.update, c.dt, batch.f, n, energy_terms(kEnergy, kLedger),
                   kUniform ? &u : nullptr, kCap, rows, batch.row.data());
    scatter_pairs<kSerial, kEnergy, kUniform, false, kCap, kArms>(
        p.radius.data(), p.mass.data(), p.force.data(), p.torque.data(), nl.contact.data(),
        nl.contact_shear.data(), out, gravity, batch.slot.data(), batch.i.data(), batch.j.data(),
        batch.contact.data(), batch.f, n, b, e_end, c.energy, u.ri, batch.own);
    if constexpr (kLedger) {
      ledger_pairs<kUniform, kArms>(
          p.radius.data(), nl.contact_sums.data(), nl.contact_start.data(), out, batch.slot.data(),
          batch.i.data(), batch.j.data(), batch.contact.data(), batch.f, n, ledger,
          batch.reset.data(), batch.reset_owner.data(), batch.reset_contact.data(), n_reset, u.ri);
    }
  };
  for (std::size_t b = begin; b < end;) {
    // Up to kChunk particles, with at most kLarge (or kSmall) slots, so as many touching pairs at
    // most, unless one particle alone has more. Where a chunk ends changes no result.
    std::size_t e_end = std::min(end, b + kChunk);
    while (e_end > b + 1 && offset[e_end] - offset[b] > slot_limit) --e_end;
    batch.reserve(offset[e_end] - offset[b] + 8);
    std::size_t n_reset = 0;
    // The wide cull where the chunk has at least 4 slots a particle (the chute, 5.8): with fewer
    // (the bed, 2.9) most of its 8 lanes idle, and it was slower than the scalar cull
    // (docs/dem-benchmarks.md, twelfth session).
    const bool wide_chunk = wide && offset[e_end] - offset[b] >= 4 * (e_end - b);
    const std::size_t n =
        (wide_chunk ? cull_slots_wide<kUniform>
                    : cull_slots<kUniform>)(p.position.data(), p.radius.data(), offset,
                                            nl.neighbor.data(), nl.image.data(), nl.contact.data(),
                                            excluded, shifts, b, e_end, batch.slot.data(),
                                            batch.i.data(), batch.reset.data(),
                                            batch.reset_owner.data(), n_reset, u.radsum);
    batch.reserve_pairs(n);
    for (std::size_t r = 0; r < n_reset; ++r) {
      batch.reset_contact[r] = nl.contact[batch.reset[r]];
      nl.contact[batch.reset[r]] = NeighborList::kNoContact;
      out.starts->ended.push_back(batch.reset_contact[r]);
      if constexpr (kLedger) {
        // The ended contacts' lives, read for their records after the sweeps: fetched now (a
        // life is touched at its start and end only, so it comes from memory).
        __builtin_prefetch(&nl.contact_sums[batch.reset_contact[r]]);
        __builtin_prefetch(&nl.contact_start[batch.reset_contact[r]]);
      }
    }
    if (batch.pair_stride == PairBatch::kSmall) {
      sweeps(std::integral_constant<std::size_t, PairBatch::kSmall>{}, b, e_end, n, n_reset);
    } else if (batch.pair_stride == PairBatch::kLarge) {
      sweeps(std::integral_constant<std::size_t, PairBatch::kLarge>{}, b, e_end, n, n_reset);
    } else {
      sweeps(std::integral_constant<std::size_t, 0>{}, b, e_end, n, n_reset);
    }
    b = e_end;
  }
}

// `shape.rows` non-empty (the linear law only): each pair takes its table row (n_materials² of
// them), not `params`.
template <class Law, bool kSerial, bool kEnergy, bool kLedger>
void pair_pass_batched(const PassContext& c, const typename Law::Params& params, std::size_t begin,
                       std::size_t end, ContactOut& out, Vec3 gravity, PairBatch& batch,
                       std::vector<CollisionRecord>* records, const PairBatch& shape,
                       int n_materials) {
  if constexpr (std::is_same_v<Law, LinearSpringDashpot>) {
    if (!shape.rows.empty()) {
      pair_pass_batched_as<Law, kSerial, kEnergy, kLedger, false, true>(
          c, params, begin, end, out, gravity, batch, records, shape, n_materials);
      return;
    }
  }
  if (shape.uniform) {
    pair_pass_batched_as<Law, kSerial, kEnergy, kLedger, true, false>(
        c, params, begin, end, out, gravity, batch, records, shape, n_materials);
  } else {
    pair_pass_batched_as<Law, kSerial, kEnergy, kLedger, false, false>(
        c, params, begin, end, out, gravity, batch, records, shape, n_materials);
  }
}

}  // namespace clinker::dem::internal
