// Sweep B of the batched pair loop for the linear law (batch_kernel.h): the mills' law.
#include <cmath>

#include "dem/batch_kernel.h"

namespace clinker::dem::internal {
namespace {

// LinearSpringDashpot::compute (with rolling_torque, adhesion_force, coulomb_limit and, for the
// energy terms, previous_tangential_force and tangential_step_dissipation), operation for
// operation on the operands of the generic loop's ContactKinematics (contact-point arms), with
// selects instead of branches: the discarded arm of a select may divide by zero or take the
// root of zero, which changes nothing (-fno-trapping-math).
// With kRows each pair takes its table row (LinearRow: the same values the one-row form takes
// out of the loop).
template <bool kUpdate, EnergyTerms kTerms, bool kUniform, std::size_t kCap, bool kRows>
__attribute__((always_inline)) inline void linear_loop(const LinearSpringDashpot::Params& p,
                                                       double dt, double* const* f, std::size_t n,
                                                       const UniformPair& u,
                                                       const LinearRow* __restrict rows,
                                                       const uint32_t* __restrict row) {
  const double* __restrict dx_ = batch_field<kCap>(f, kDx);
  const double* __restrict dy_ = batch_field<kCap>(f, kDy);
  const double* __restrict dz_ = batch_field<kCap>(f, kDz);
  const double* __restrict rsq_ = batch_field<kCap>(f, kRsq);
  const double* __restrict ri_ = batch_field<kCap>(f, kRi);
  const double* __restrict rj_ = batch_field<kCap>(f, kRj);
  const double* __restrict mi_ = batch_field<kCap>(f, kMi);
  const double* __restrict mj_ = batch_field<kCap>(f, kMj);
  const double* __restrict vx_ = batch_field<kCap>(f, kVx);
  const double* __restrict vy_ = batch_field<kCap>(f, kVy);
  const double* __restrict vz_ = batch_field<kCap>(f, kVz);
  const double* __restrict wix_ = batch_field<kCap>(f, kWix);
  const double* __restrict wiy_ = batch_field<kCap>(f, kWiy);
  const double* __restrict wiz_ = batch_field<kCap>(f, kWiz);
  const double* __restrict wjx_ = batch_field<kCap>(f, kWjx);
  const double* __restrict wjy_ = batch_field<kCap>(f, kWjy);
  const double* __restrict wjz_ = batch_field<kCap>(f, kWjz);
  const double* __restrict sx_ = batch_field<kCap>(f, kSx);
  const double* __restrict sy_ = batch_field<kCap>(f, kSy);
  const double* __restrict sz_ = batch_field<kCap>(f, kSz);
  double* __restrict sox_ = batch_field<kCap>(f, kSox);
  double* __restrict soy_ = batch_field<kCap>(f, kSoy);
  double* __restrict soz_ = batch_field<kCap>(f, kSoz);
  double* __restrict fx_ = batch_field<kCap>(f, kFx);
  double* __restrict fy_ = batch_field<kCap>(f, kFy);
  double* __restrict fz_ = batch_field<kCap>(f, kFz);
  double* __restrict tix_ = batch_field<kCap>(f, kTx);
  double* __restrict tiy_ = batch_field<kCap>(f, kTy);
  double* __restrict tiz_ = batch_field<kCap>(f, kTz);
  double* __restrict tjx_ = batch_field<kCap>(f, kTjx);
  double* __restrict tjy_ = batch_field<kCap>(f, kTjy);
  double* __restrict tjz_ = batch_field<kCap>(f, kTjz);
  double* __restrict en_ = batch_field<kCap>(f, kEn);
  double* __restrict es_ = batch_field<kCap>(f, kEs);
  double* __restrict eel_ = batch_field<kCap>(f, kEel);
  double* __restrict ov_ = batch_field<kCap>(f, kOv);
  const LinearRow one = LinearRow::of(p);  // c = 2 ζ sqrt(k m*), f_a = 2π W R*
#pragma omp simd
  for (std::size_t e = 0; e < n; ++e) {
    const LinearRow& q = kRows ? rows[row[e]] : one;
    const double kn = q.kn, kt = q.kt, friction = q.friction, mu_r = q.mu_r;
    const double cn_factor = q.cn_factor, ct_factor = q.ct_factor, adhesion = q.adhesion;
    const bool clip = q.clip, rolls = q.rolls, kt_zero = q.kt_zero;
    const double dx = dx_[e], dy = dy_[e], dz = dz_[e];
    double ri, rj, radsum, r_eff, m_eff, inv_radsum;
    if constexpr (kUniform) {
      ri = u.ri;
      rj = u.rj;
      radsum = u.radsum;
      r_eff = u.r_eff;
      m_eff = u.m_eff;
      inv_radsum = u.inv_radsum;
    } else {
      ri = ri_[e];
      rj = rj_[e];
      radsum = ri + rj;
      r_eff = ri * rj / radsum;
      const double mi = mi_[e], mj = mj_[e];
      m_eff = mi * mj / (mi + mj);
      inv_radsum = 1.0 / radsum;
    }
    // Kinematics (pair_pass): contact-point arms a = r R / (R_i + R_j).
    const double r = std::sqrt(rsq_[e]);
    const double rinv = 1.0 / r;
    const double overlap = radsum - r;
    const double ai = r * ri / radsum, aj = r * rj / radsum;
    const double wix = wix_[e], wiy = wiy_[e], wiz = wiz_[e];
    const double wjx = wjx_[e], wjy = wjy_[e], wjz = wjz_[e];
    const double wax = inv_radsum * (ri * wix + rj * wjx);
    const double way = inv_radsum * (ri * wiy + rj * wjy);
    const double waz = inv_radsum * (ri * wiz + rj * wjz);
    const double wrx = wix - wjx, wry = wiy - wjy, wrz = wiz - wjz;
    const double vrx = vx_[e], vry = vy_[e], vrz = vz_[e];
    // The law.
    const double nx = rinv * dx, ny = rinv * dy, nz = rinv * dz;
    const double vn = vrx * nx + vry * ny + vrz * nz;
    const double cn = cn_factor * std::sqrt(kn * m_eff);
    const double ct = ct_factor * std::sqrt(kt * m_eff);
    double fn = kn * overlap - cn * vn;
    fn = (clip & (fn < 0.0)) ? 0.0 : fn;
    const double vtx = (vrx - vn * nx) - (way * dz - waz * dy);
    const double vty = (vry - vn * ny) - (waz * dx - wax * dz);
    const double vtz = (vrz - vn * nz) - (wax * dy - way * dx);
    const double sbx = sx_[e], sby = sy_[e], sbz = sz_[e];  // ξ before the step
    double shx = sbx, shy = sby, shz = sbz;
    if constexpr (kUpdate) {
      shx += dt * vtx;
      shy += dt * vty;
      shz += dt * vtz;
      const double along = shx * nx + shy * ny + shz * nz;
      shx -= along * nx;
      shy -= along * ny;
      shz -= along * nz;
    }
    double fsx = -kt * shx - ct * vtx;
    double fsy = -kt * shy - ct * vty;
    double fsz = -kt * shz - ct * vtz;
    // Coulomb limit (coulomb_limit): both outcomes computed, one selected.
    const double limit = friction * std::fabs(fn);
    const double fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
    const bool slip = !(fs2 <= limit * limit);
    const bool reset = kt_zero | (limit == 0.0) | ((shx * shx + shy * shy + shz * shz) == 0.0);
    const bool rescale = slip & !reset;
    const bool zero = slip & reset;
    const double ratio = limit / std::sqrt(fs2);
    const double cx = ct * vtx / kt, cy = ct * vty / kt, cz = ct * vtz / kt;
    shx = rescale ? ratio * (shx + cx) - cx : shx;
    shy = rescale ? ratio * (shy + cy) - cy : shy;
    shz = rescale ? ratio * (shz + cz) - cz : shz;
    fsx = rescale ? ratio * fsx : fsx;
    fsy = rescale ? ratio * fsy : fsy;
    fsz = rescale ? ratio * fsz : fsz;
    shx = zero ? 0.0 : shx;
    shy = zero ? 0.0 : shy;
    shz = zero ? 0.0 : shz;
    fsx = zero ? 0.0 : fsx;
    fsy = zero ? 0.0 : fsy;
    fsz = zero ? 0.0 : fsz;
    const double f_adhesion = adhesion * r_eff;
    const double f_normal = fn - f_adhesion;
    sox_[e] = shx;
    soy_[e] = shy;
    soz_[e] = shz;
    fx_[e] = f_normal * nx + fsx;
    fy_[e] = f_normal * ny + fsy;
    fz_[e] = f_normal * nz + fsz;
    const double tox = ny * fsz - nz * fsy;  // n × f_t
    const double toy = nz * fsx - nx * fsz;
    const double toz = nx * fsy - ny * fsx;
    // Rolling couple (rolling_torque): zero without μ_r or relative spin.
    const double w2 = wrx * wrx + wry * wry + wrz * wrz;
    const double w = std::sqrt(w2);
    const double stop = 0.1 * m_eff * r_eff * r_eff * w / dt;
    const double resist = mu_r * r_eff * std::fabs(fn);
    const double couple = -(stop < resist ? stop : resist) / w;  // -std::min(resist, stop) / w
    const bool turning = rolls & (w2 != 0.0);
    const double mrx = turning ? couple * wrx : 0.0;
    const double mry = turning ? couple * wry : 0.0;
    const double mrz = turning ? couple * wrz : 0.0;
    tix_[e] = ai * tox - mrx;
    tiy_[e] = ai * toy - mry;
    tiz_[e] = ai * toz - mrz;
    tjx_[e] = aj * tox + mrx;
    tjy_[e] = aj * toy + mry;
    tjz_[e] = aj * toz + mrz;
    if constexpr (kTerms != EnergyTerms::kNone) {
      // LinearSpringDashpot::compute<true>'s terms, operation for operation.
      en_[e] = -(fn - kn * overlap) * vn * dt;
      // The previous tangential force, in the cone of the normal force at the previous overlap
      // (zero if the pair was apart).
      const double overlap_before = overlap + vn * dt;
      double fn_before = kn * overlap_before - cn * vn;
      fn_before = (clip & (fn_before < 0.0)) ? 0.0 : fn_before;
      const double limit_before = friction * std::fabs(fn_before);
      double fbx = -kt * sbx - ct * vtx;
      double fby = -kt * sby - ct * vty;
      double fbz = -kt * sbz - ct * vtz;
      const double fb2 = fbx * fbx + fby * fby + fbz * fbz;
      const bool cone = fb2 > limit_before * limit_before;
      const double scale = limit_before / std::sqrt(fb2);
      const bool touched = overlap_before > 0.0;
      fbx = touched ? (cone ? scale * fbx : fbx) : 0.0;
      fby = touched ? (cone ? scale * fby : fby) : 0.0;
      fbz = touched ? (cone ? scale * fbz : fbz) : 0.0;
      const double work =
          (fbx + fsx) * vtx + (fby + fsy) * vty + (fbz + fsz) * vtz;  // (f_t,b + f_t)·v_t
      es_[e] = -0.5 * work * dt - (mrx * wrx + mry * wry + mrz * wrz) * dt;
      if constexpr (kTerms == EnergyTerms::kAccount) {
        eel_[e] = (0.5 * kn * overlap - f_adhesion) * overlap;
      }
      ov_[e] = overlap;
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define CLINKER_LAW_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define CLINKER_LAW_CLONES
#endif

// One clone set per (update, energy terms, uniform, fixed stride); the run-time flags pick one.
#define CLINKER_LINEAR(name, kUpdate, kTerms, kUniform, kCap)                                     \
  CLINKER_LAW_CLONES void name(const LinearSpringDashpot::Params& p, double dt, double* const* f, \
                               std::size_t n, const UniformPair& u, const LinearRow*,             \
                               const uint32_t*) {                                                 \
    linear_loop<kUpdate, EnergyTerms::kTerms, kUniform, kCap, false>(p, dt, f, n, u, nullptr,     \
                                                                     nullptr);                    \
  }
// Per-pair rows (not uniform: radii and masses are loaded with the rows).
#define CLINKER_LINEAR_ROWS(name, kUpdate, kTerms, kCap)                                          \
  CLINKER_LAW_CLONES void name(const LinearSpringDashpot::Params& p, double dt, double* const* f, \
                               std::size_t n, const UniformPair& u, const LinearRow* rows,        \
                               const uint32_t* row) {                                             \
    linear_loop<kUpdate, EnergyTerms::kTerms, false, kCap, true>(p, dt, f, n, u, rows, row);      \
  }
constexpr std::size_t kSmall = PairBatch::kSmall, kLarge = PairBatch::kLarge;
CLINKER_LINEAR(linear_0, false, kNone, false, 0)
CLINKER_LINEAR(linear_1, true, kNone, false, 0)
CLINKER_LINEAR(linear_2, false, kLedger, false, 0)
CLINKER_LINEAR(linear_3, true, kLedger, false, 0)
CLINKER_LINEAR(linear_4, false, kAccount, false, 0)
CLINKER_LINEAR(linear_5, true, kAccount, false, 0)
CLINKER_LINEAR(linear_6, false, kNone, true, 0)
CLINKER_LINEAR(linear_7, true, kNone, true, 0)
CLINKER_LINEAR(linear_8, false, kLedger, true, 0)
CLINKER_LINEAR(linear_9, true, kLedger, true, 0)
CLINKER_LINEAR(linear_10, false, kAccount, true, 0)
CLINKER_LINEAR(linear_11, true, kAccount, true, 0)
CLINKER_LINEAR(linear_12, false, kNone, false, kSmall)
CLINKER_LINEAR(linear_13, true, kNone, false, kSmall)
CLINKER_LINEAR(linear_14, false, kLedger, false, kSmall)
CLINKER_LINEAR(linear_15, true, kLedger, false, kSmall)
CLINKER_LINEAR(linear_16, false, kAccount, false, kSmall)
CLINKER_LINEAR(linear_17, true, kAccount, false, kSmall)
CLINKER_LINEAR(linear_18, false, kNone, true, kSmall)
CLINKER_LINEAR(linear_19, true, kNone, true, kSmall)
CLINKER_LINEAR(linear_20, false, kLedger, true, kSmall)
CLINKER_LINEAR(linear_21, true, kLedger, true, kSmall)
CLINKER_LINEAR(linear_22, false, kAccount, true, kSmall)
CLINKER_LINEAR(linear_23, true, kAccount, true, kSmall)
CLINKER_LINEAR(linear_24, false, kNone, false, kLarge)
CLINKER_LINEAR(linear_25, true, kNone, false, kLarge)
CLINKER_LINEAR(linear_26, false, kLedger, false, kLarge)
CLINKER_LINEAR(linear_27, true, kLedger, false, kLarge)
CLINKER_LINEAR(linear_28, false, kAccount, false, kLarge)
CLINKER_LINEAR(linear_29, true, kAccount, false, kLarge)
CLINKER_LINEAR(linear_30, false, kNone, true, kLarge)
CLINKER_LINEAR(linear_31, true, kNone, true, kLarge)
CLINKER_LINEAR(linear_32, false, kLedger, true, kLarge)
CLINKER_LINEAR(linear_33, true, kLedger, true, kLarge)
CLINKER_LINEAR(linear_34, false, kAccount, true, kLarge)
CLINKER_LINEAR(linear_35, true, kAccount, true, kLarge)
CLINKER_LINEAR_ROWS(rows_0, false, kNone, 0)
CLINKER_LINEAR_ROWS(rows_1, true, kNone, 0)
CLINKER_LINEAR_ROWS(rows_2, false, kLedger, 0)
CLINKER_LINEAR_ROWS(rows_3, true, kLedger, 0)
CLINKER_LINEAR_ROWS(rows_4, false, kAccount, 0)
CLINKER_LINEAR_ROWS(rows_5, true, kAccount, 0)
CLINKER_LINEAR_ROWS(rows_6, false, kNone, kSmall)
CLINKER_LINEAR_ROWS(rows_7, true, kNone, kSmall)
CLINKER_LINEAR_ROWS(rows_8, false, kLedger, kSmall)
CLINKER_LINEAR_ROWS(rows_9, true, kLedger, kSmall)
CLINKER_LINEAR_ROWS(rows_10, false, kAccount, kSmall)
CLINKER_LINEAR_ROWS(rows_11, true, kAccount, kSmall)
CLINKER_LINEAR_ROWS(rows_12, false, kNone, kLarge)
CLINKER_LINEAR_ROWS(rows_13, true, kNone, kLarge)
CLINKER_LINEAR_ROWS(rows_14, false, kLedger, kLarge)
CLINKER_LINEAR_ROWS(rows_15, true, kLedger, kLarge)
CLINKER_LINEAR_ROWS(rows_16, false, kAccount, kLarge)
CLINKER_LINEAR_ROWS(rows_17, true, kAccount, kLarge)
#undef CLINKER_LINEAR
#undef CLINKER_LINEAR_ROWS
#undef CLINKER_LAW_CLONES

}  // namespace

void linear_law_batch(const LinearSpringDashpot::Params& p, bool update, double dt,
                      double* const* f, std::size_t n, EnergyTerms terms,
                      const UniformPair* uniform, std::size_t stride, const LinearRow* rows,
                      const uint32_t* row) {
  using Law = void (*)(const LinearSpringDashpot::Params&, double, double* const*, std::size_t,
                       const UniformPair&, const LinearRow*, const uint32_t*);
  const UniformPair none;
  const int at_stride = stride == PairBatch::kSmall ? 1 : stride == PairBatch::kLarge ? 2 : 0;
  if (rows) {
    CLINKER_CHECK(uniform == nullptr);
    static constexpr Law kRows[18] = {rows_0,  rows_1,  rows_2,  rows_3,  rows_4,  rows_5,
                                      rows_6,  rows_7,  rows_8,  rows_9,  rows_10, rows_11,
                                      rows_12, rows_13, rows_14, rows_15, rows_16, rows_17};
    kRows[(update ? 1 : 0) + 2 * int(terms) + 6 * at_stride](p, dt, f, n, none, rows, row);
    return;
  }
  static constexpr Law kLaws[36] = {
      linear_0,  linear_1,  linear_2,  linear_3,  linear_4,  linear_5,  linear_6,  linear_7,
      linear_8,  linear_9,  linear_10, linear_11, linear_12, linear_13, linear_14, linear_15,
      linear_16, linear_17, linear_18, linear_19, linear_20, linear_21, linear_22, linear_23,
      linear_24, linear_25, linear_26, linear_27, linear_28, linear_29, linear_30, linear_31,
      linear_32, linear_33, linear_34, linear_35};
  kLaws[(update ? 1 : 0) + 2 * int(terms) + (uniform ? 6 : 0) + 12 * at_stride](
      p, dt, f, n, uniform ? *uniform : none, nullptr, nullptr);
}

}  // namespace clinker::dem::internal
