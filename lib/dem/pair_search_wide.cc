#include "dem/pair_search_wide.h"

#include "core/check.h"
#include "dem/wide.h"

namespace clinker::dem::internal {

#if CLINKER_WIDE_CULL
CLINKER_WIDE_DIAGNOSTICS_PUSH
CLINKER_WIDE std::size_t near_pairs_wide(const Vec3* x, const double* radius,
                                         const uint32_t* cell_particles, const Vec3* shifts,
                                         const CellStretch* stretches, std::size_t n_stretches,
                                         uint32_t i, double skin, uint32_t* j_out,
                                         uint8_t* image_out) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  const double* xs = &x[0].x;
  const __m512d xix = _mm512_set1_pd(x[i].x), xiy = _mm512_set1_pd(x[i].y),
                xiz = _mm512_set1_pd(x[i].z);
  const __m512d ri = _mm512_set1_pd(radius[i]), skin_v = _mm512_set1_pd(skin);
  const __m256i iv = _mm256_set1_epi32(int(i));
  std::size_t m = 0;
  for (std::size_t q = 0; q < n_stretches; ++q) {
    const CellStretch& st = stretches[q];
    const Vec3 s = shifts[st.code];
    const __m512d sx = _mm512_set1_pd(s.x), sy = _mm512_set1_pd(s.y), sz = _mm512_set1_pd(s.z);
    const __m128i code = _mm_set1_epi8(char(st.code));
    for (uint32_t k = st.first; k < st.end; k += 8) {
      const uint32_t count = std::min<uint32_t>(8, st.end - k);
      const __mmask8 lanes = __mmask8((1u << count) - 1u);
      const __m256i j = _mm256_maskz_loadu_epi32(lanes, cell_particles + k);
      const __mmask8 above = _mm256_mask_cmpgt_epu32_mask(lanes, j, iv);
      if (!above) continue;
      __m512d xjx, xjy, xjz;
      load_partners(xs, cell_particles + k, count, xjx, xjy, xjz);
      const __m512d dx = _mm512_sub_pd(xix, _mm512_add_pd(xjx, sx));
      const __m512d dy = _mm512_sub_pd(xiy, _mm512_add_pd(xjy, sy));
      const __m512d dz = _mm512_sub_pd(xiz, _mm512_add_pd(xjz, sz));
      const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                       _mm512_mul_pd(dz, dz));
      const __m512d rj = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), above, j, radius, 8);
      const __m512d cut = _mm512_add_pd(_mm512_add_pd(ri, rj), skin_v);
      const __mmask8 in = _mm512_mask_cmp_pd_mask(above, d2, _mm512_mul_pd(cut, cut), _CMP_LT_OQ);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(j_out + m),
                          _mm256_maskz_compress_epi32(in, j));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(image_out + m), code);
      m += std::size_t(__builtin_popcount(in));
    }
  }
  return m;
}
CLINKER_WIDE_DIAGNOSTICS_POP
#else
std::size_t near_pairs_wide(const Vec3*, const double*, const uint32_t*, const Vec3*,
                            const CellStretch*, std::size_t, uint32_t, double, uint32_t*,
                            uint8_t*) {
  CLINKER_CHECK(false && "near_pairs_wide without AVX-512 in this build");
  return 0;
}
#endif

}  // namespace clinker::dem::internal
