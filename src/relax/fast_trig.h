// Branch-light polynomial atan2 and sincos for the polar map of a 1-ring (ALGORITHM.md §9).
// The relaxation evaluates ~2 of each per neighbour and iteration, where libm's calls were a
// quarter of the time. Coefficients: Chebyshev interpolation in 60-digit arithmetic of
// atan(√z)/√z on [0, tan²(π/8)] (11 nodes) and of sin(√z)/√z, cos(√z) on [0, (π/4)²] (7 and 8
// nodes), rounded to double; the maximum error measured against libm is 1–2 ulp. Results are
// the same on every machine and thread (no libm, no FMA contraction assumed either way).
#pragma once

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// The four-lane kernels are compiled for AVX2 by a function attribute and chosen at run time
// (the build itself stays generic x86-64).
#if defined(__SSE2__) && defined(__x86_64__) && defined(__GNUC__)
#define ISOREMESH_RELAX_AVX2 1
#include <immintrin.h>
#define ISOREMESH_TARGET_AVX2 __attribute__((target("avx2")))
#endif

namespace isoremesh::relaxation {

namespace trig_detail {

inline double atan_kernel(double u) {  // |u| <= tan(π/8)
  const double z = u * u;
  double p = 2.11353731576932463e-02;
  p = p * z - 4.34805221571646222e-02;
  p = p * z + 5.68834922680901064e-02;
  p = p * z - 6.64023393042940807e-02;
  p = p * z + 7.68995349630685748e-02;
  p = p * z - 9.09077307480841423e-02;
  p = p * z + 1.11111061804559458e-01;
  p = p * z - 1.42857141809764665e-01;
  p = p * z + 1.99999999988551114e-01;
  p = p * z - 3.33333333333284410e-01;
  return u + u * (p * z);
}

}  // namespace trig_detail

//! atan2(y, x) for y >= 0, in [0, π]: the unsigned angle of a vector given by (cos, sin)-like
//! components, e.g. atan2(|a×b|, a·b). Returns 0 for (0, 0).
inline double polar_angle(double y, double x) {
  constexpr double kTan8 = 0.41421356237309503;  // tan(π/8)
  constexpr double kTan38 = 2.414213562373095;   // tan(3π/8)
  constexpr double kPi = 3.141592653589793;
  constexpr double kPi2 = 1.5707963267948966;
  constexpr double kPi4 = 0.7853981633974483;
  const double ax = std::abs(x);
  // Reduce to |u| <= tan(π/8) around 0, π/4 or π/2; written with selects, not branches, since
  // the octant of consecutive spokes is unpredictable.
  const bool low = y <= kTan8 * ax;
  const bool high = y >= kTan38 * ax;
  const double num = low ? y : (high ? -ax : y - ax);
  const double den = low ? ax : (high ? y : y + ax);
  const double base = low ? 0.0 : (high ? kPi2 : kPi4);
  if (!(den > 0.0)) return 0.0;  // (0, 0)
  const double t = base + trig_detail::atan_kernel(num / den);
  return x < 0.0 ? kPi - t : t;
}

//! sin and cos of phi for |phi| up to about 1e9 (Cody–Waite reduction by π/2; the relaxation
//! uses [0, 2π)).
inline void sin_cos(double phi, double& s, double& c) {
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kPi2Hi = 1.5707963267341256;  // π/2 to 33 bits: k·kPi2Hi is exact for small k
  constexpr double kPi2Lo = 6.077100506506192e-11;
  // Round to the nearest quadrant by truncation (std::floor is a library call without SSE4.1).
  const double x = phi * kTwoOverPi;
  const double k = static_cast<double>(static_cast<long>(x < 0.0 ? x - 0.5 : x + 0.5));
  const double r = (phi - k * kPi2Hi) - k * kPi2Lo;
  const double z = r * r;
  double ps = 1.58947366518490944e-10;
  ps = ps * z - 2.50507169741027448e-08;
  ps = ps * z + 2.75573133764001280e-06;
  ps = ps * z - 1.98412698286502999e-04;
  ps = ps * z + 8.33333333332036269e-03;
  ps = ps * z - 1.66666666666666158e-01;
  const double sr = r + r * (ps * z);
  double pc = -1.13533796382975746e-11;
  pc = pc * z + 2.08755823806639521e-09;
  pc = pc * z - 2.75573130977900858e-07;
  pc = pc * z + 2.48015872838811518e-05;
  pc = pc * z - 1.38888888888610948e-03;
  pc = pc * z + 4.16666666666664492e-02;
  const double cr = 1.0 - 0.5 * z + (pc * z) * z;
  // Quadrant q: (sin, cos) = (sr, cr), (cr, −sr), (−sr, −cr), (−cr, sr) for q = 0..3.
  const long q = static_cast<long>(k) & 3;
  const bool odd = (q & 1) != 0;
  const double sign_s = (q & 2) != 0 ? -1.0 : 1.0;
  const double sign_c = ((q + 1) & 2) != 0 ? -1.0 : 1.0;
  s = sign_s * (odd ? cr : sr);
  c = sign_c * (odd ? sr : cr);
}

#if defined(__SSE2__)
// Two-lane forms of polar_angle() and sin_cos() with the same operations in the same order, so
// each lane is bit for bit the scalar result (SSE2 has no FMA to contract into).
namespace trig_detail {

inline __m128d select(__m128d mask, __m128d a, __m128d b) {
  return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b));
}
// The 64-bit lane mask of a nonzero 32-bit integer in lanes 0 and 1 of v.
inline __m128d nonzero_mask(__m128i v) {
  const __m128i wide = _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 1, 0, 0));
  return _mm_castsi128_pd(_mm_xor_si128(_mm_cmpeq_epi32(wide, _mm_setzero_si128()), _mm_set1_epi32(-1)));
}

}  // namespace trig_detail

inline __m128d polar_angle2(__m128d y, __m128d x) {
  using trig_detail::select;
  const __m128d sign = _mm_set1_pd(-0.0);
  const __m128d ax = _mm_andnot_pd(sign, x);
  const __m128d low = _mm_cmple_pd(y, _mm_mul_pd(_mm_set1_pd(0.41421356237309503), ax));
  const __m128d high = _mm_cmpge_pd(y, _mm_mul_pd(_mm_set1_pd(2.414213562373095), ax));
  const __m128d num = select(low, y, select(high, _mm_xor_pd(ax, sign), _mm_sub_pd(y, ax)));
  const __m128d den = select(low, ax, select(high, y, _mm_add_pd(y, ax)));
  const __m128d base = select(low, _mm_setzero_pd(),
                              select(high, _mm_set1_pd(1.5707963267948966), _mm_set1_pd(0.7853981633974483)));
  const __m128d u = _mm_div_pd(num, den);
  const __m128d z = _mm_mul_pd(u, u);
  __m128d p = _mm_set1_pd(2.11353731576932463e-02);
  p = _mm_sub_pd(_mm_mul_pd(p, z), _mm_set1_pd(4.34805221571646222e-02));
  p = _mm_add_pd(_mm_mul_pd(p, z), _mm_set1_pd(5.68834922680901064e-02));
  p = _mm_sub_pd(_mm_mul_pd(p, z), _mm_set1_pd(6.64023393042940807e-02));
  p = _mm_add_pd(_mm_mul_pd(p, z), _mm_set1_pd(7.68995349630685748e-02));
  p = _mm_sub_pd(_mm_mul_pd(p, z), _mm_set1_pd(9.09077307480841423e-02));
  p = _mm_add_pd(_mm_mul_pd(p, z), _mm_set1_pd(1.11111061804559458e-01));
  p = _mm_sub_pd(_mm_mul_pd(p, z), _mm_set1_pd(1.42857141809764665e-01));
  p = _mm_add_pd(_mm_mul_pd(p, z), _mm_set1_pd(1.99999999988551114e-01));
  p = _mm_sub_pd(_mm_mul_pd(p, z), _mm_set1_pd(3.33333333333284410e-01));
  const __m128d t = _mm_add_pd(base, _mm_add_pd(u, _mm_mul_pd(u, _mm_mul_pd(p, z))));
  const __m128d angle =
      select(_mm_cmplt_pd(x, _mm_setzero_pd()), _mm_sub_pd(_mm_set1_pd(3.141592653589793), t), t);
  return _mm_and_pd(_mm_cmpgt_pd(den, _mm_setzero_pd()), angle);  // 0 for (0, 0)
}

//! Two-lane sin_cos() for |phi| below about 3e9 (the quadrant is taken as a 32-bit integer).
inline void sin_cos2(__m128d phi, __m128d& s, __m128d& c) {
  using trig_detail::select;
  const __m128d x = _mm_mul_pd(phi, _mm_set1_pd(0.6366197723675814));
  const __m128d half = _mm_set1_pd(0.5);
  const __m128d rounded = select(_mm_cmplt_pd(x, _mm_setzero_pd()), _mm_sub_pd(x, half), _mm_add_pd(x, half));
  const __m128i ki = _mm_cvttpd_epi32(rounded);
  const __m128d k = _mm_cvtepi32_pd(ki);
  const __m128d r = _mm_sub_pd(_mm_sub_pd(phi, _mm_mul_pd(k, _mm_set1_pd(1.5707963267341256))),
                               _mm_mul_pd(k, _mm_set1_pd(6.077100506506192e-11)));
  const __m128d z = _mm_mul_pd(r, r);
  __m128d ps = _mm_set1_pd(1.58947366518490944e-10);
  ps = _mm_sub_pd(_mm_mul_pd(ps, z), _mm_set1_pd(2.50507169741027448e-08));
  ps = _mm_add_pd(_mm_mul_pd(ps, z), _mm_set1_pd(2.75573133764001280e-06));
  ps = _mm_sub_pd(_mm_mul_pd(ps, z), _mm_set1_pd(1.98412698286502999e-04));
  ps = _mm_add_pd(_mm_mul_pd(ps, z), _mm_set1_pd(8.33333333332036269e-03));
  ps = _mm_sub_pd(_mm_mul_pd(ps, z), _mm_set1_pd(1.66666666666666158e-01));
  const __m128d sr = _mm_add_pd(r, _mm_mul_pd(r, _mm_mul_pd(ps, z)));
  __m128d pc = _mm_set1_pd(-1.13533796382975746e-11);
  pc = _mm_add_pd(_mm_mul_pd(pc, z), _mm_set1_pd(2.08755823806639521e-09));
  pc = _mm_sub_pd(_mm_mul_pd(pc, z), _mm_set1_pd(2.75573130977900858e-07));
  pc = _mm_add_pd(_mm_mul_pd(pc, z), _mm_set1_pd(2.48015872838811518e-05));
  pc = _mm_sub_pd(_mm_mul_pd(pc, z), _mm_set1_pd(1.38888888888610948e-03));
  pc = _mm_add_pd(_mm_mul_pd(pc, z), _mm_set1_pd(4.16666666666664492e-02));
  const __m128d cr =
      _mm_add_pd(_mm_sub_pd(_mm_set1_pd(1.0), _mm_mul_pd(half, z)), _mm_mul_pd(_mm_mul_pd(pc, z), z));
  const __m128i q = _mm_and_si128(ki, _mm_set1_epi32(3));
  const __m128d odd = trig_detail::nonzero_mask(_mm_and_si128(q, _mm_set1_epi32(1)));
  const __m128d neg_s = trig_detail::nonzero_mask(_mm_and_si128(q, _mm_set1_epi32(2)));
  const __m128d neg_c =
      trig_detail::nonzero_mask(_mm_and_si128(_mm_add_epi32(q, _mm_set1_epi32(1)), _mm_set1_epi32(2)));
  const __m128d one = _mm_set1_pd(1.0), minus_one = _mm_set1_pd(-1.0);
  s = _mm_mul_pd(select(neg_s, minus_one, one), select(odd, cr, sr));
  c = _mm_mul_pd(select(neg_c, minus_one, one), select(odd, sr, cr));
}
#endif

#if defined(ISOREMESH_RELAX_AVX2)
// Four-lane forms for AVX2 with the same operations in the same order as the two-lane ones, so
// each lane is again bit for bit the scalar result. target("avx2") does not enable FMA, so the
// compiler cannot contract a product and a sum; select() becomes a blend, which gives the same
// bits for the all-ones/all-zeros masks of a comparison.
namespace trig_detail {

ISOREMESH_TARGET_AVX2 inline __m256d select4(__m256d mask, __m256d a, __m256d b) {
  return _mm256_blendv_pd(b, a, mask);
}

}  // namespace trig_detail

ISOREMESH_TARGET_AVX2 inline __m256d polar_angle4(__m256d y, __m256d x) {
  using trig_detail::select4;
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d ax = _mm256_andnot_pd(sign, x);
  const __m256d low = _mm256_cmp_pd(y, _mm256_mul_pd(_mm256_set1_pd(0.41421356237309503), ax), _CMP_LE_OS);
  const __m256d high = _mm256_cmp_pd(y, _mm256_mul_pd(_mm256_set1_pd(2.414213562373095), ax), _CMP_GE_OS);
  const __m256d num = select4(low, y, select4(high, _mm256_xor_pd(ax, sign), _mm256_sub_pd(y, ax)));
  const __m256d den = select4(low, ax, select4(high, y, _mm256_add_pd(y, ax)));
  const __m256d base =
      select4(low, _mm256_setzero_pd(),
              select4(high, _mm256_set1_pd(1.5707963267948966), _mm256_set1_pd(0.7853981633974483)));
  const __m256d u = _mm256_div_pd(num, den);
  const __m256d z = _mm256_mul_pd(u, u);
  __m256d p = _mm256_set1_pd(2.11353731576932463e-02);
  p = _mm256_sub_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(4.34805221571646222e-02));
  p = _mm256_add_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(5.68834922680901064e-02));
  p = _mm256_sub_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(6.64023393042940807e-02));
  p = _mm256_add_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(7.68995349630685748e-02));
  p = _mm256_sub_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(9.09077307480841423e-02));
  p = _mm256_add_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(1.11111061804559458e-01));
  p = _mm256_sub_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(1.42857141809764665e-01));
  p = _mm256_add_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(1.99999999988551114e-01));
  p = _mm256_sub_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(3.33333333333284410e-01));
  const __m256d t = _mm256_add_pd(base, _mm256_add_pd(u, _mm256_mul_pd(u, _mm256_mul_pd(p, z))));
  const __m256d angle = select4(_mm256_cmp_pd(x, _mm256_setzero_pd(), _CMP_LT_OS),
                                _mm256_sub_pd(_mm256_set1_pd(3.141592653589793), t), t);
  return _mm256_and_pd(_mm256_cmp_pd(den, _mm256_setzero_pd(), _CMP_GT_OS), angle);  // 0 for (0, 0)
}

//! Four-lane sin_cos() for |phi| below about 3e9 (the quadrant is taken as a 32-bit integer).
ISOREMESH_TARGET_AVX2 inline void sin_cos4(__m256d phi, __m256d& s, __m256d& c) {
  using trig_detail::select4;
  const __m256d x = _mm256_mul_pd(phi, _mm256_set1_pd(0.6366197723675814));
  const __m256d half = _mm256_set1_pd(0.5);
  const __m256d rounded = select4(_mm256_cmp_pd(x, _mm256_setzero_pd(), _CMP_LT_OS), _mm256_sub_pd(x, half),
                                  _mm256_add_pd(x, half));
  const __m128i ki = _mm256_cvttpd_epi32(rounded);
  const __m256d k = _mm256_cvtepi32_pd(ki);
  const __m256d r = _mm256_sub_pd(_mm256_sub_pd(phi, _mm256_mul_pd(k, _mm256_set1_pd(1.5707963267341256))),
                                  _mm256_mul_pd(k, _mm256_set1_pd(6.077100506506192e-11)));
  const __m256d z = _mm256_mul_pd(r, r);
  __m256d ps = _mm256_set1_pd(1.58947366518490944e-10);
  ps = _mm256_sub_pd(_mm256_mul_pd(ps, z), _mm256_set1_pd(2.50507169741027448e-08));
  ps = _mm256_add_pd(_mm256_mul_pd(ps, z), _mm256_set1_pd(2.75573133764001280e-06));
  ps = _mm256_sub_pd(_mm256_mul_pd(ps, z), _mm256_set1_pd(1.98412698286502999e-04));
  ps = _mm256_add_pd(_mm256_mul_pd(ps, z), _mm256_set1_pd(8.33333333332036269e-03));
  ps = _mm256_sub_pd(_mm256_mul_pd(ps, z), _mm256_set1_pd(1.66666666666666158e-01));
  const __m256d sr = _mm256_add_pd(r, _mm256_mul_pd(r, _mm256_mul_pd(ps, z)));
  __m256d pc = _mm256_set1_pd(-1.13533796382975746e-11);
  pc = _mm256_add_pd(_mm256_mul_pd(pc, z), _mm256_set1_pd(2.08755823806639521e-09));
  pc = _mm256_sub_pd(_mm256_mul_pd(pc, z), _mm256_set1_pd(2.75573130977900858e-07));
  pc = _mm256_add_pd(_mm256_mul_pd(pc, z), _mm256_set1_pd(2.48015872838811518e-05));
  pc = _mm256_sub_pd(_mm256_mul_pd(pc, z), _mm256_set1_pd(1.38888888888610948e-03));
  pc = _mm256_add_pd(_mm256_mul_pd(pc, z), _mm256_set1_pd(4.16666666666664492e-02));
  const __m256d cr = _mm256_add_pd(_mm256_sub_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(half, z)),
                                   _mm256_mul_pd(_mm256_mul_pd(pc, z), z));
  // Quadrant bits of the 64-bit lanes moved into the sign bit, the only bit a blend reads.
  const __m256i q = _mm256_cvtepi32_epi64(ki);
  const __m256d odd = _mm256_castsi256_pd(_mm256_slli_epi64(q, 63));
  const __m256d neg_s = _mm256_castsi256_pd(_mm256_slli_epi64(q, 62));
  const __m256d neg_c =
      _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_add_epi64(q, _mm256_set1_epi64x(1)), 62));
  const __m256d one = _mm256_set1_pd(1.0), minus_one = _mm256_set1_pd(-1.0);
  s = _mm256_mul_pd(select4(neg_s, minus_one, one), select4(odd, cr, sr));
  c = _mm256_mul_pd(select4(neg_c, minus_one, one), select4(odd, sr, cr));
}
#endif

}  // namespace isoremesh::relaxation
