// The AVX-512 kernels' common parts (the batched loop's cull, batch_kernel.cc; the pair search,
// pair_search_wide.cc): whether the build and the CPU have them, and the transposed load of 8
// partners' positions. CLINKER_WIDE_CULL is 1 where the compiler can emit them (GCC on x86-64);
// the functions marked CLINKER_WIDE run only where wide_available() says the CPU has them.
#pragma once

#include <algorithm>
#include <climits>
#include <cstddef>
#include <cstdint>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#include <immintrin.h>
#define CLINKER_WIDE_CULL 1
#else
#define CLINKER_WIDE_CULL 0
#endif

namespace clinker::dem::internal {

// The CPU runs the AVX-512 kernels (F, VL, BW, DQ), and their 32-bit signed gather indices
// reach 3 j for every particle j.
inline bool wide_available(std::size_t particles) {
#if CLINKER_WIDE_CULL
  static const bool cpu = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                          __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
  return cpu && particles < std::size_t(INT32_MAX / 3);
#else
  (void)particles;
  return false;
#endif
}

#if CLINKER_WIDE_CULL
// GCC 12's _mm512_insertf64x4 (avx512fintrin.h) passes an undefined vector to its builtin, and
// -Wmaybe-uninitialized flags that inside the header wherever it is inlined: a false positive
// (every lane of the result is defined), silenced around the wide kernels only.
#define CLINKER_WIDE_DIAGNOSTICS_PUSH \
  _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"")
#define CLINKER_WIDE_DIAGNOSTICS_POP _Pragma("GCC diagnostic pop")
#define CLINKER_WIDE __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq")))

CLINKER_WIDE_DIAGNOSTICS_PUSH
// Positions of 8 partners (Vec3, 3 doubles each), as x, y and z vectors: one masked 3-double load
// each, then transposed in registers (on this machine 8 such loads cost far less than 3 gathers).
// Lanes from `count` on repeat the last partner.
CLINKER_WIDE inline void load_partners(const double* __restrict xs, const uint32_t* __restrict j,
                                       uint32_t count, __m512d& px, __m512d& py, __m512d& pz) {
  const uint32_t last = count - 1;
  auto at = [xs, j, last](uint32_t k) CLINKER_WIDE {
    return _mm256_maskz_loadu_pd(0x7, xs + 3 * std::size_t(j[std::min(k, last)]));
  };
  auto pair = [&at](uint32_t k) CLINKER_WIDE {
    return _mm512_insertf64x4(_mm512_castpd256_pd512(at(k)), at(k + 1), 1);
  };
  const __m512d p0 = pair(0), p1 = pair(2), p2 = pair(4), p3 = pair(6);
  // p0 = (x0 y0 z0 - x1 y1 z1 -), p1 = (x2 ... z3 -), ...
  const __m512i xy = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13);
  const __m512i zz = _mm512_setr_epi64(2, 6, 10, 14, 2, 6, 10, 14);
  const __m512i low = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
  const __m512i high = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  const __m512d xy03 = _mm512_permutex2var_pd(p0, xy, p1);  // x0..x3 y0..y3
  const __m512d xy47 = _mm512_permutex2var_pd(p2, xy, p3);
  const __m512d z03 = _mm512_permutex2var_pd(p0, zz, p1);
  const __m512d z47 = _mm512_permutex2var_pd(p2, zz, p3);
  px = _mm512_permutex2var_pd(xy03, low, xy47);
  py = _mm512_permutex2var_pd(xy03, high, xy47);
  pz = _mm512_permutex2var_pd(z03, low, z47);
}

CLINKER_WIDE_DIAGNOSTICS_POP
#endif

}  // namespace clinker::dem::internal
