// Polar map of a 1-ring (ALGORITHM.md §9, "Flattening the 1-ring"): q_i = r_i (cos φ_i, sin φ_i)
// with φ_i = (2π/Θ) Σ_{j<i} θ_j, where θ_j are the 3D angles between consecutive spokes. The
// angles and their sines/cosines come from the polynomial kernels of fast_trig.h (1–2 ulp).
#include "relax/ring_flattening.h"

#include <atomic>
#include <limits>
#include <numbers>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "relax/fast_trig.h"

namespace isoremesh::relaxation {

double FlatRing::sector_end(int i) const {
  return i + 1 < size() ? phi[static_cast<std::size_t>(i + 1)] : 2.0 * std::numbers::pi;
}

int FlatRing::sector_of(Vec2 p) const {
  const int n = size();
  // Every sector of a ring that has a Voronoi cell spans less than π, so p's direction lies in
  // sector i exactly when it is not clockwise of q_i and strictly clockwise of q_{i+1}.
  const double c_first = cross(q[0], p);
  double c_here = c_first;
  for (int i = 0; i < n; ++i) {
    const double c_next = i + 1 < n ? cross(q[static_cast<std::size_t>(i + 1)], p) : c_first;
    if (c_here >= 0.0 && c_next < 0.0) return i;
    c_here = c_next;
  }
  // Rings with a sector of π or more (or rounding at a ray): fall back to the polar angle.
  double a = std::atan2(p.y, p.x);
  if (a < 0.0) a += 2.0 * std::numbers::pi;
  int i = 0;
  while (i + 1 < n && phi[static_cast<std::size_t>(i + 1)] <= a) ++i;
  return i;
}

namespace detail {

bool flatten_ring_scalar(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out) {
  const std::size_t n = ring.size();
  if (n < 3) return false;
  out.q.resize(n);
  out.phi.resize(n);
  out.radius.resize(n);
  double total = 0.0;
  Vec3 a = ring[0] - centre;
  const Vec3 first = a;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 b = i + 1 < n ? ring[i + 1] - centre : first;
    const double r = norm(a);
    if (!(r > 0.0) || !std::isfinite(r)) return false;
    out.radius[i] = r;
    const double theta = polar_angle(norm(cross(a, b)), dot(a, b));
    if (!(theta > 0.0)) return false;
    // Store the cumulative angle before spoke i; rescaled below once Θ is known.
    out.phi[i] = total;
    total += theta;
    a = b;
  }
  if (!(total > 0.0) || !std::isfinite(total)) return false;
  out.total_angle = total;
  const double scale = 2.0 * std::numbers::pi / total;
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = out.phi[i] * scale;
    out.phi[i] = phi;
    double s = 0.0, c = 0.0;
    sin_cos(phi, s, c);
    out.q[i] = {out.radius[i] * c, out.radius[i] * s};
  }
  return true;
}

bool flatten_ring_sse2(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out) {
#if defined(__SSE2__)
  const std::size_t n = ring.size();
  if (n < 3) return false;
  out.q.resize(n);
  out.phi.resize(n);
  out.radius.resize(n);
  // Two spokes at a time, with the same operations in the same order as flatten_ring_scalar()
  // (SSE2 arithmetic, square root and division are IEEE like their scalar forms, and there is no
  // FMA contraction), so the result is bit for bit the same. The spokes go by coordinate into
  // scratch, closed (spoke n = spoke 0) and padded to an even count plus one.
  const std::size_t pairs = (n + 1) / 2;
  const std::size_t stride = 2 * pairs + 2;
  out.scratch.resize(4 * stride);
  double* sx = out.scratch.data();
  double* sy = sx + stride;
  double* sz = sy + stride;
  double* theta = sz + stride;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = ring[i] - centre;
    sx[i] = a.x;
    sy[i] = a.y;
    sz[i] = a.z;
  }
  for (std::size_t i = n; i < stride; ++i) {
    sx[i] = sx[i - n];
    sy[i] = sy[i - n];
    sz[i] = sz[i - n];
  }
  __m128d ok = _mm_castsi128_pd(_mm_set1_epi32(-1));
  const __m128d zero = _mm_setzero_pd();
  const __m128d inf = _mm_set1_pd(std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < pairs; ++k) {
    const std::size_t i = 2 * k;
    const __m128d ax = _mm_loadu_pd(sx + i), ay = _mm_loadu_pd(sy + i), az = _mm_loadu_pd(sz + i);
    const __m128d bx = _mm_loadu_pd(sx + i + 1), by = _mm_loadu_pd(sy + i + 1), bz = _mm_loadu_pd(sz + i + 1);
    const __m128d r =
        _mm_sqrt_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(ax, ax), _mm_mul_pd(ay, ay)), _mm_mul_pd(az, az)));
    const __m128d cx = _mm_sub_pd(_mm_mul_pd(ay, bz), _mm_mul_pd(az, by));
    const __m128d cy = _mm_sub_pd(_mm_mul_pd(az, bx), _mm_mul_pd(ax, bz));
    const __m128d cz = _mm_sub_pd(_mm_mul_pd(ax, by), _mm_mul_pd(ay, bx));
    const __m128d s =
        _mm_sqrt_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(cx, cx), _mm_mul_pd(cy, cy)), _mm_mul_pd(cz, cz)));
    const __m128d d = _mm_add_pd(_mm_add_pd(_mm_mul_pd(ax, bx), _mm_mul_pd(ay, by)), _mm_mul_pd(az, bz));
    const __m128d t = polar_angle2(s, d);
    __m128d good = _mm_and_pd(_mm_and_pd(_mm_cmpgt_pd(r, zero), _mm_cmplt_pd(r, inf)), _mm_cmpgt_pd(t, zero));
    if (i + 1 >= n) good = _mm_unpacklo_pd(good, good);  // the padding lane
    ok = _mm_and_pd(ok, good);
    _mm_storeu_pd(theta + i, t);
    // radius has n entries: store the second lane only when it exists.
    _mm_storel_pd(&out.radius[i], r);
    if (i + 1 < n) _mm_storeh_pd(&out.radius[i + 1], r);
  }
  if (_mm_movemask_pd(ok) != 3) return false;
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    out.phi[i] = total;
    total += theta[i];
  }
  if (!(total > 0.0) || !std::isfinite(total)) return false;
  out.total_angle = total;
  const double scale_s = 2.0 * std::numbers::pi / total;
  const __m128d scale = _mm_set1_pd(scale_s);
  std::size_t i = 0;
  for (; i + 1 < n; i += 2) {
    const __m128d phi = _mm_mul_pd(_mm_loadu_pd(&out.phi[i]), scale);
    _mm_storeu_pd(&out.phi[i], phi);
    __m128d s, c;
    sin_cos2(phi, s, c);
    const __m128d r = _mm_loadu_pd(&out.radius[i]);
    const __m128d qx = _mm_mul_pd(r, c), qy = _mm_mul_pd(r, s);
    _mm_storeu_pd(&out.q[i].x, _mm_unpacklo_pd(qx, qy));
    _mm_storeu_pd(&out.q[i + 1].x, _mm_unpackhi_pd(qx, qy));
  }
  for (; i < n; ++i) {
    const double phi = out.phi[i] * scale_s;
    out.phi[i] = phi;
    double s = 0.0, c = 0.0;
    sin_cos(phi, s, c);
    out.q[i] = {out.radius[i] * c, out.radius[i] * s};
  }
  return true;
#else
  return flatten_ring_scalar(centre, ring, out);
#endif
}

#if defined(ISOREMESH_RELAX_AVX2)
namespace {

// All-ones in the 64-bit lanes j < m (none for m <= 0).
ISOREMESH_TARGET_AVX2 inline __m256i first_lanes(long long m) {
  return _mm256_cmpgt_epi64(_mm256_set1_epi64x(m), _mm256_setr_epi64x(0, 1, 2, 3));
}

}  // namespace

// Four spokes at a time, otherwise as the SSE2 path (same operations in the same order per
// lane, hence the same bits). The lanes past the ring are masked out of the checks and the stores.
ISOREMESH_TARGET_AVX2 bool flatten_ring_avx2(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out) {
  const std::size_t n = ring.size();
  if (n < 3) return false;
  out.q.resize(n);
  out.phi.resize(n);
  out.radius.resize(n);
  // The loads below reach spoke 4 * ceil(n / 4) <= n + 3.
  const std::size_t stride = n + 4;
  out.scratch.resize(4 * stride);
  double* sx = out.scratch.data();
  double* sy = sx + stride;
  double* sz = sy + stride;
  double* theta = sz + stride;
  // Four spokes at a time from (x y z x | y z x y | z x y z) to x, y and z; each coordinate is
  // the same single subtraction as in ring[j] - centre. The last one to three spokes are loaded
  // with masks (the lanes past the ring read 0 and land in the padding, overwritten below).
  const __m256d ox = _mm256_set1_pd(centre.x), oy = _mm256_set1_pd(centre.y), oz = _mm256_set1_pd(centre.z);
  for (std::size_t j = 0; j < n; j += 4) {
    const double* src = &ring[j].x;
    __m256d m0, m1, m2;
    if (j + 4 <= n) {
      m0 = _mm256_loadu_pd(src);
      m1 = _mm256_loadu_pd(src + 4);
      m2 = _mm256_loadu_pd(src + 8);
    } else {
      const long long coords = 3 * static_cast<long long>(n - j);
      m0 = _mm256_maskload_pd(src, first_lanes(coords));
      m1 = _mm256_maskload_pd(src + 4, first_lanes(coords - 4));
      m2 = _mm256_maskload_pd(src + 8, first_lanes(coords - 8));
    }
    const __m256d t0 = _mm256_blend_pd(m0, m1, 0b1100);       // x0 y0 x2 y2
    const __m256d t1 = _mm256_permute2f128_pd(m0, m2, 0x21);  // z0 x1 z2 x3
    const __m256d t2 = _mm256_blend_pd(m1, m2, 0b1100);       // y1 z1 y3 z3
    _mm256_storeu_pd(sx + j, _mm256_sub_pd(_mm256_shuffle_pd(t0, t1, 0b1010), ox));
    _mm256_storeu_pd(sy + j, _mm256_sub_pd(_mm256_shuffle_pd(t0, t2, 0b0101), oy));
    _mm256_storeu_pd(sz + j, _mm256_sub_pd(_mm256_shuffle_pd(t1, t2, 0b1010), oz));
  }
  // Closed: spokes n..n+3 repeat spokes 0..3 (for n = 3 spoke 6 is junk, but never read).
  _mm256_storeu_pd(sx + n, _mm256_loadu_pd(sx));
  _mm256_storeu_pd(sy + n, _mm256_loadu_pd(sy));
  _mm256_storeu_pd(sz + n, _mm256_loadu_pd(sz));
  __m256d ok = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const __m256d zero = _mm256_setzero_pd();
  const __m256d inf = _mm256_set1_pd(std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; i += 4) {
    const __m256d ax = _mm256_loadu_pd(sx + i), ay = _mm256_loadu_pd(sy + i), az = _mm256_loadu_pd(sz + i);
    const __m256d bx = _mm256_loadu_pd(sx + i + 1), by = _mm256_loadu_pd(sy + i + 1),
                  bz = _mm256_loadu_pd(sz + i + 1);
    const __m256d r = _mm256_sqrt_pd(
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ax, ax), _mm256_mul_pd(ay, ay)), _mm256_mul_pd(az, az)));
    const __m256d cx = _mm256_sub_pd(_mm256_mul_pd(ay, bz), _mm256_mul_pd(az, by));
    const __m256d cy = _mm256_sub_pd(_mm256_mul_pd(az, bx), _mm256_mul_pd(ax, bz));
    const __m256d cz = _mm256_sub_pd(_mm256_mul_pd(ax, by), _mm256_mul_pd(ay, bx));
    const __m256d s = _mm256_sqrt_pd(
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(cx, cx), _mm256_mul_pd(cy, cy)), _mm256_mul_pd(cz, cz)));
    const __m256d d =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ax, bx), _mm256_mul_pd(ay, by)), _mm256_mul_pd(az, bz));
    const __m256d t = polar_angle4(s, d);
    __m256d good =
        _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(r, zero, _CMP_GT_OS), _mm256_cmp_pd(r, inf, _CMP_LT_OS)),
                      _mm256_cmp_pd(t, zero, _CMP_GT_OS));
    _mm256_storeu_pd(theta + i, t);
    if (i + 4 <= n) {
      _mm256_storeu_pd(&out.radius[i], r);
    } else {
      const __m256i live = first_lanes(static_cast<long long>(n - i));
      good = _mm256_or_pd(good, _mm256_castsi256_pd(_mm256_xor_si256(live, _mm256_set1_epi64x(-1))));
      _mm256_maskstore_pd(&out.radius[i], live, r);
    }
    ok = _mm256_and_pd(ok, good);
  }
  if (_mm256_movemask_pd(ok) != 15) return false;
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    out.phi[i] = total;
    total += theta[i];
  }
  if (!(total > 0.0) || !std::isfinite(total)) return false;
  out.total_angle = total;
  const __m256d scale = _mm256_set1_pd(2.0 * std::numbers::pi / total);
  for (std::size_t i = 0; i < n; i += 4) {
    const bool full = i + 4 <= n;
    const __m256i live = full ? _mm256_set1_epi64x(-1) : first_lanes(static_cast<long long>(n - i));
    const __m256d phi =
        _mm256_mul_pd(full ? _mm256_loadu_pd(&out.phi[i]) : _mm256_maskload_pd(&out.phi[i], live), scale);
    __m256d s, c;
    sin_cos4(phi, s, c);
    const __m256d r = full ? _mm256_loadu_pd(&out.radius[i]) : _mm256_maskload_pd(&out.radius[i], live);
    const __m256d qx = _mm256_mul_pd(r, c), qy = _mm256_mul_pd(r, s);
    // (x0 y0 x2 y2) and (x1 y1 x3 y3) to (x0 y0 x1 y1) and (x2 y2 x3 y3).
    const __m256d even = _mm256_unpacklo_pd(qx, qy), odd = _mm256_unpackhi_pd(qx, qy);
    const __m256d q01 = _mm256_permute2f128_pd(even, odd, 0x20),
                  q23 = _mm256_permute2f128_pd(even, odd, 0x31);
    if (full) {
      _mm256_storeu_pd(&out.phi[i], phi);
      _mm256_storeu_pd(&out.q[i].x, q01);
      _mm256_storeu_pd(&out.q[i + 2].x, q23);
    } else {
      _mm256_maskstore_pd(&out.phi[i], live, phi);
      // Lane j of q01/q23 holds a coordinate of point i + j/2 or i + 2 + j/2.
      _mm256_maskstore_pd(&out.q[i].x, _mm256_permute4x64_epi64(live, _MM_SHUFFLE(1, 1, 0, 0)), q01);
      if (i + 2 < n)
        _mm256_maskstore_pd(&out.q[i + 2].x, _mm256_permute4x64_epi64(live, _MM_SHUFFLE(3, 3, 2, 2)), q23);
    }
  }
  return true;
}

bool avx2_supported() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}
#else
bool flatten_ring_avx2(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out) {
  return flatten_ring_sse2(centre, ring, out);
}

bool avx2_supported() { return false; }
#endif

}  // namespace detail

namespace {

using Path = bool (*)(const Vec3&, std::span<const Vec3>, FlatRing&);

bool flatten_ring_first(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out);

// The path for this CPU, chosen on the first call (every thread that races there stores the same
// value). Constant-initialised, so flatten_ring() works during static initialisation too, and a
// call costs one relaxed load and an indirect jump.
std::atomic<Path> chosen_path{flatten_ring_first};

bool flatten_ring_first(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out) {
  const Path path = detail::avx2_supported() ? detail::flatten_ring_avx2 : detail::flatten_ring_sse2;
  chosen_path.store(path, std::memory_order_relaxed);
  return path(centre, ring, out);
}

}  // namespace

bool flatten_ring(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out) {
  return chosen_path.load(std::memory_order_relaxed)(centre, ring, out);
}

}  // namespace isoremesh::relaxation
