#include "dem/batch_kernel.h"

#include <climits>

#include "dem/wide.h"

namespace clinker::dem::internal {
namespace {

// LammpsHertzHistory::compute, operation for operation, with selects instead of branches; the
// kinematics as the generic loop fills ContactKinematics. (Evaluating only the sticking case
// here and the sliding contacts in a scalar second pass was slower: in a settling bed many
// contacts slide, and the second pass's branch is unpredictable.)
template <bool kUpdate, EnergyTerms kTerms, bool kUniform, std::size_t kCap>
__attribute__((always_inline)) inline void law_loop(const LammpsHertzHistory::Params& p, double dt,
                                                    double* const* f, std::size_t n,
                                                    const UniformPair& u) {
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
  double* __restrict tx_ = batch_field<kCap>(f, kTx);
  double* __restrict ty_ = batch_field<kCap>(f, kTy);
  double* __restrict tz_ = batch_field<kCap>(f, kTz);
  double* __restrict en_ = batch_field<kCap>(f, kEn);
  double* __restrict es_ = batch_field<kCap>(f, kEs);
  double* __restrict eel_ = batch_field<kCap>(f, kEel);
  double* __restrict ov_ = batch_field<kCap>(f, kOv);
  const double kn = p.kn, kt = p.kt, gamma_n = p.gamma_n, gamma_t = p.gamma_t;
  const double friction = p.friction;
  const bool limit_damping = p.limit_damping;
  const bool kt_zero = kt == 0.0;
#pragma omp simd
  for (std::size_t e = 0; e < n; ++e) {
    const double dx = dx_[e], dy = dy_[e], dz = dz_[e];
    double ri, rj, radsum, r_eff, m_eff;
    if constexpr (kUniform) {
      ri = u.ri;
      rj = u.rj;
      radsum = u.radsum;
      r_eff = u.r_eff;
      m_eff = u.m_eff;
    } else {
      ri = ri_[e];
      rj = rj_[e];
      radsum = ri + rj;
      r_eff = ri * rj / radsum;
      const double mi = mi_[e], mj = mj_[e];
      m_eff = mi * mj / (mi + mj);
    }
    const double r = std::sqrt(rsq_[e]);
    const double rinv = 1.0 / r;
    const double rsqinv = rinv * rinv;
    const double overlap = radsum - r;
    const double vrx = vx_[e], vry = vy_[e], vrz = vz_[e];
    const double wrx = (ri * wix_[e] + rj * wjx_[e]) * rinv;
    const double wry = (ri * wiy_[e] + rj * wjy_[e]) * rinv;
    const double wrz = (ri * wiz_[e] + rj * wjz_[e]) * rinv;
    const double vnnr = vrx * dx + vry * dy + vrz * dz;
    const double vscale = vnnr * rsqinv;
    const double vtx = vrx - vscale * dx, vty = vry - vscale * dy, vtz = vrz - vscale * dz;
    const double damp = m_eff * gamma_n * vnnr * rsqinv;
    double ccel = kn * overlap * rinv - damp;
    const double polyhertz = std::sqrt(overlap * r_eff);
    ccel *= polyhertz;
    ccel = (limit_damping & (ccel < 0.0)) ? 0.0 : ccel;
    const double vtrx = vtx - (dz * wry - dy * wrz);
    const double vtry = vty - (dx * wrz - dz * wrx);
    const double vtrz = vtz - (dy * wrx - dx * wry);
    double shx = sx_[e], shy = sy_[e], shz = sz_[e];
    if constexpr (kUpdate) {
      shx += dt * vtrx;
      shy += dt * vtry;
      shz += dt * vtrz;
    }
    const double rsht = (shx * dx + shy * dy + shz * dz) * rsqinv;
    if constexpr (kUpdate) {
      shx -= rsht * dx;
      shy -= rsht * dy;
      shz -= rsht * dz;
    }
    const double damper = m_eff * gamma_t;
    const double mp = -polyhertz;
    double fsx = mp * (kt * shx + damper * vtrx);
    double fsy = mp * (kt * shy + damper * vtry);
    double fsz = mp * (kt * shz + damper * vtrz);
    const double fn_limit = friction * std::fabs(ccel * r);
    const double fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
    // Coulomb limit: both outcomes computed, one selected (no branch in the loop).
    const bool slip = fs2 > fn_limit * fn_limit;
    const bool scale = ((shx * shx + shy * shy + shz * shz) != 0.0) & !kt_zero;
    const bool rescale = slip & scale;
    const bool zero = slip & !scale;
    const double ratio = fn_limit / std::sqrt(fs2);
    const double cx = damper * vtrx / kt, cy = damper * vtry / kt, cz = damper * vtrz / kt;
    shx = rescale ? ratio * (shx + cx) - cx : shx;
    shy = rescale ? ratio * (shy + cy) - cy : shy;
    shz = rescale ? ratio * (shz + cz) - cz : shz;
    fsx = rescale ? ratio * fsx : fsx;
    fsy = rescale ? ratio * fsy : fsy;
    fsz = rescale ? ratio * fsz : fsz;
    fsx = zero ? 0.0 : fsx;
    fsy = zero ? 0.0 : fsy;
    fsz = zero ? 0.0 : fsz;
    sox_[e] = shx;
    soy_[e] = shy;
    soz_[e] = shz;
    fx_[e] = dx * ccel + fsx;
    fy_[e] = dy * ccel + fsy;
    fz_[e] = dz * ccel + fsz;
    tx_[e] = rinv * (dy * fsz - dz * fsy);
    ty_[e] = rinv * (dz * fsx - dx * fsz);
    tz_[e] = rinv * (dx * fsy - dy * fsx);
    if constexpr (kTerms != EnergyTerms::kNone) {
      // LammpsHertzHistory::compute<true>'s terms, operation for operation.
      const double vn_scalar = vnnr * rinv;
      const double e_normal = -(ccel * r - polyhertz * kn * overlap) * vn_scalar * dt;
      const double e_shear = -(fsx * vtrx + fsy * vtry + fsz * vtrz) * dt;
      en_[e] = e_normal;
      es_[e] = e_shear;
      if constexpr (kTerms == EnergyTerms::kAccount) {
        eel_[e] = 0.4 * kn * polyhertz * overlap * overlap;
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

// One clone per (update, energy terms, uniform, fixed stride); the run-time flags pick one.
#define CLINKER_LAW(name, kUpdate, kTerms, kUniform, kCap)                                       \
  CLINKER_LAW_CLONES void name(const LammpsHertzHistory::Params& p, double dt, double* const* f, \
                               std::size_t n, const UniformPair& u) {                            \
    law_loop<kUpdate, EnergyTerms::kTerms, kUniform, kCap>(p, dt, f, n, u);                      \
  }
constexpr std::size_t kSmall = PairBatch::kSmall, kLarge = PairBatch::kLarge;
CLINKER_LAW(law_0, false, kNone, false, 0)
CLINKER_LAW(law_1, true, kNone, false, 0)
CLINKER_LAW(law_2, false, kLedger, false, 0)
CLINKER_LAW(law_3, true, kLedger, false, 0)
CLINKER_LAW(law_4, false, kAccount, false, 0)
CLINKER_LAW(law_5, true, kAccount, false, 0)
CLINKER_LAW(law_6, false, kNone, true, 0)
CLINKER_LAW(law_7, true, kNone, true, 0)
CLINKER_LAW(law_8, false, kLedger, true, 0)
CLINKER_LAW(law_9, true, kLedger, true, 0)
CLINKER_LAW(law_10, false, kAccount, true, 0)
CLINKER_LAW(law_11, true, kAccount, true, 0)
CLINKER_LAW(law_12, false, kNone, false, kSmall)
CLINKER_LAW(law_13, true, kNone, false, kSmall)
CLINKER_LAW(law_14, false, kLedger, false, kSmall)
CLINKER_LAW(law_15, true, kLedger, false, kSmall)
CLINKER_LAW(law_16, false, kAccount, false, kSmall)
CLINKER_LAW(law_17, true, kAccount, false, kSmall)
CLINKER_LAW(law_18, false, kNone, true, kSmall)
CLINKER_LAW(law_19, true, kNone, true, kSmall)
CLINKER_LAW(law_20, false, kLedger, true, kSmall)
CLINKER_LAW(law_21, true, kLedger, true, kSmall)
CLINKER_LAW(law_22, false, kAccount, true, kSmall)
CLINKER_LAW(law_23, true, kAccount, true, kSmall)
CLINKER_LAW(law_24, false, kNone, false, kLarge)
CLINKER_LAW(law_25, true, kNone, false, kLarge)
CLINKER_LAW(law_26, false, kLedger, false, kLarge)
CLINKER_LAW(law_27, true, kLedger, false, kLarge)
CLINKER_LAW(law_28, false, kAccount, false, kLarge)
CLINKER_LAW(law_29, true, kAccount, false, kLarge)
CLINKER_LAW(law_30, false, kNone, true, kLarge)
CLINKER_LAW(law_31, true, kNone, true, kLarge)
CLINKER_LAW(law_32, false, kLedger, true, kLarge)
CLINKER_LAW(law_33, true, kLedger, true, kLarge)
CLINKER_LAW(law_34, false, kAccount, true, kLarge)
CLINKER_LAW(law_35, true, kAccount, true, kLarge)
#undef CLINKER_LAW

#if CLINKER_WIDE_CULL
CLINKER_WIDE_DIAGNOSTICS_PUSH

// cull_slots, 8 slots a lane each: per particle, its slots in groups of 8 (the last one masked;
// its idle lanes load the last slot's partner again), each lane the scalar loop's operations on
// the same operands (x_j + shift only where the slot has an image, del = x_i - x_j,
// (dx dx + dy dy) + dz dz < radsum radsum), so its decisions are the scalar loop's. The touching
// and the ended slots are compressed into consecutive lanes and stored as 8 whole lanes (so the
// arrays need 8 entries of room past the chunk's slots); the owners are one broadcast store a
// group, advanced by the same count.
template <bool kUniform, bool kExcluded>
CLINKER_WIDE std::size_t cull_slots_wide_as(
    const Vec3* __restrict x, const double* __restrict radius, const uint32_t* __restrict offset,
    const uint32_t* __restrict neighbor, const uint8_t* __restrict image,
    const uint32_t* __restrict contact, const uint8_t* __restrict excluded,
    const Vec3* __restrict shifts, std::size_t b, std::size_t e, uint32_t* __restrict slot,
    uint32_t* __restrict owner, uint32_t* __restrict reset, uint32_t* __restrict reset_owner,
    std::size_t& n_reset, double uniform_radsum) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  const double* xs = &x[0].x;
  const double* ss = &shifts[0].x;
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i no_contact = _mm256_set1_epi32(int(NeighborList::kNoContact));
  const __m128i no_shift = _mm_set1_epi8(char(NeighborList::kNoShift));
  const __m512d uniform_rs2 = _mm512_set1_pd(uniform_radsum * uniform_radsum);
  std::size_t n = 0, r = 0;
  for (std::size_t i = b; i < e; ++i) {
    const __m512d xix = _mm512_set1_pd(x[i].x), xiy = _mm512_set1_pd(x[i].y),
                  xiz = _mm512_set1_pd(x[i].z);
    const __m512d ri = _mm512_set1_pd(kUniform ? 0.0 : radius[i]);
    const __m256i owner_i = _mm256_set1_epi32(int(i));
    const uint32_t s_end = offset[i + 1];
    for (uint32_t s = offset[i]; s < s_end; s += 8) {
      const uint32_t count = std::min<uint32_t>(8, s_end - s);
      const __mmask8 m = __mmask8((1u << count) - 1u);
      __m512d xjx, xjy, xjz;
      load_partners(xs, neighbor + s, count, xjx, xjy, xjz);
      const __m128i img = _mm_maskz_loadu_epi8(__mmask16(m), image + s);
      const __mmask8 shifted = __mmask8(_mm_mask_cmpneq_epi8_mask(__mmask16(m), img, no_shift));
      if (shifted) {
        const __m256i k = _mm256_cvtepu8_epi32(img);
        const __m256i k3 = _mm256_add_epi32(_mm256_add_epi32(k, k), k);
        const __m512d zero = _mm512_setzero_pd();
        xjx = _mm512_mask_add_pd(xjx, shifted, xjx,
                                 _mm512_mask_i32gather_pd(zero, shifted, k3, ss, 8));
        xjy = _mm512_mask_add_pd(xjy, shifted, xjy,
                                 _mm512_mask_i32gather_pd(zero, shifted, k3, ss + 1, 8));
        xjz = _mm512_mask_add_pd(xjz, shifted, xjz,
                                 _mm512_mask_i32gather_pd(zero, shifted, k3, ss + 2, 8));
      }
      const __m512d dx = _mm512_sub_pd(xix, xjx), dy = _mm512_sub_pd(xiy, xjy),
                    dz = _mm512_sub_pd(xiz, xjz);
      const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                       _mm512_mul_pd(dz, dz));
      __m512d rs2 = uniform_rs2;
      if constexpr (!kUniform) {
        const __m256i j = _mm256_maskz_loadu_epi32(m, neighbor + s);
        const __m512d rj = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, j, radius, 8);
        const __m512d radsum = _mm512_add_pd(ri, rj);
        rs2 = _mm512_mul_pd(radsum, radsum);
      }
      __mmask8 in = _mm512_mask_cmp_pd_mask(m, d2, rs2, _CMP_LT_OQ);
      if constexpr (kExcluded) {
        const __m128i ex = _mm_maskz_loadu_epi8(__mmask16(m), excluded + s);
        in &= __mmask8(_mm_mask_cmpeq_epi8_mask(__mmask16(m), ex, _mm_setzero_si128()));
      }
      const __m256i c = _mm256_maskz_loadu_epi32(m, contact + s);
      const __mmask8 ended = __mmask8(_mm256_mask_cmpneq_epi32_mask(m, c, no_contact) & ~in);
      const __m256i slots = _mm256_add_epi32(_mm256_set1_epi32(int(s)), lanes);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(slot + n),
                          _mm256_maskz_compress_epi32(in, slots));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(owner + n), owner_i);
      n += std::size_t(__builtin_popcount(in));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(reset + r),
                          _mm256_maskz_compress_epi32(ended, slots));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(reset_owner + r), owner_i);
      r += std::size_t(__builtin_popcount(ended));
    }
  }
  n_reset = r;
  return n;
}
CLINKER_WIDE_DIAGNOSTICS_POP
#endif

}  // namespace

template <bool kUniform>
std::size_t cull_slots_wide(const Vec3* x, const double* radius, const uint32_t* offset,
                            const uint32_t* neighbor, const uint8_t* image, const uint32_t* contact,
                            const uint8_t* excluded, const Vec3* shifts, std::size_t b,
                            std::size_t e, uint32_t* slot, uint32_t* owner, uint32_t* reset,
                            uint32_t* reset_owner, std::size_t& n_reset, double uniform_radsum) {
#if CLINKER_WIDE_CULL
  return (excluded ? cull_slots_wide_as<kUniform, true>
                   : cull_slots_wide_as<kUniform, false>)(x, radius, offset, neighbor, image,
                                                          contact, excluded, shifts, b, e, slot,
                                                          owner, reset, reset_owner, n_reset,
                                                          uniform_radsum);
#else
  return cull_slots<kUniform>(x, radius, offset, neighbor, image, contact, excluded, shifts, b, e,
                              slot, owner, reset, reset_owner, n_reset, uniform_radsum);
#endif
}
template std::size_t cull_slots_wide<true>(const Vec3*, const double*, const uint32_t*,
                                           const uint32_t*, const uint8_t*, const uint32_t*,
                                           const uint8_t*, const Vec3*, std::size_t, std::size_t,
                                           uint32_t*, uint32_t*, uint32_t*, uint32_t*, std::size_t&,
                                           double);
template std::size_t cull_slots_wide<false>(const Vec3*, const double*, const uint32_t*,
                                            const uint32_t*, const uint8_t*, const uint32_t*,
                                            const uint8_t*, const Vec3*, std::size_t, std::size_t,
                                            uint32_t*, uint32_t*, uint32_t*, uint32_t*,
                                            std::size_t&, double);

void lammps_law_batch(const LammpsHertzHistory::Params& p, bool update, double dt, double* const* f,
                      std::size_t n, EnergyTerms terms, const UniformPair* uniform,
                      std::size_t stride) {
  using Law = void (*)(const LammpsHertzHistory::Params&, double, double* const*, std::size_t,
                       const UniformPair&);
  static constexpr Law kLaws[36] = {law_0,  law_1,  law_2,  law_3,  law_4,  law_5,  law_6,  law_7,
                                    law_8,  law_9,  law_10, law_11, law_12, law_13, law_14, law_15,
                                    law_16, law_17, law_18, law_19, law_20, law_21, law_22, law_23,
                                    law_24, law_25, law_26, law_27, law_28, law_29, law_30, law_31,
                                    law_32, law_33, law_34, law_35};
  const UniformPair none;
  kLaws[(update ? 1 : 0) + 2 * int(terms) + (uniform ? 6 : 0) +
        (stride == PairBatch::kSmall   ? 12
         : stride == PairBatch::kLarge ? 24
                                       : 0)](p, dt, f, n, uniform ? *uniform : none);
}

}  // namespace clinker::dem::internal
