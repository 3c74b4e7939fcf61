// The polynomial atan2 and sincos of the polar map (fast_trig.h) against libm: within a few
// ulp over the whole range the relaxation uses, exact at the special points; the two-lane (SSE2)
// and four-lane (AVX2) forms give each lane bit for bit the scalar result.
#include "relax/fast_trig.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "mesh/rng.h"
#include "relax/ring_flattening.h"

namespace isoremesh {
namespace {

using relaxation::polar_angle;
using relaxation::sin_cos;

TEST(FastTrig, PolarAngleMatchesAtan2) {
  Rng rng(7);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    // Directions over the whole upper half-plane, magnitudes over many scales.
    const double a = std::numbers::pi * rng.uniform();
    const double r = std::pow(10.0, 12.0 * rng.uniform() - 6.0);
    const double x = r * std::cos(a), y = std::abs(r * std::sin(a));
    worst = std::max(worst, std::abs(polar_angle(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(polar_angle(0.0, 1.0), 0.0);
  EXPECT_EQ(polar_angle(0.0, 0.0), 0.0);
  EXPECT_NEAR(polar_angle(1.0, 0.0), std::numbers::pi / 2, 1e-16);
  EXPECT_NEAR(polar_angle(1.0, 1.0), std::numbers::pi / 4, 1e-16);
  EXPECT_NEAR(polar_angle(0.0, -2.0), std::numbers::pi, 1e-16);
  EXPECT_NEAR(polar_angle(1e-300, -1.0), std::numbers::pi, 1e-16);
  // Monotone along the half-circle (the flattening relies on positive angles staying positive).
  double prev = -1.0;
  for (int i = 0; i <= 100000; ++i) {
    const double a = std::numbers::pi * i / 100000.0;
    const double t = polar_angle(std::sin(a) < 0.0 ? 0.0 : std::sin(a), std::cos(a));
    EXPECT_GE(t, prev);
    prev = t;
  }
}

TEST(FastTrig, SinCosMatchesLibm) {
  Rng rng(11);
  double worst_s = 0.0, worst_c = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double phi = 4.0 * std::numbers::pi * rng.uniform() - std::numbers::pi;
    double s = 0.0, c = 0.0;
    sin_cos(phi, s, c);
    worst_s = std::max(worst_s, std::abs(s - std::sin(phi)));
    worst_c = std::max(worst_c, std::abs(c - std::cos(phi)));
  }
  EXPECT_LT(worst_s, 4e-16);
  EXPECT_LT(worst_c, 4e-16);
  double s = 1.0, c = 0.0;
  sin_cos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  for (int q = 0; q <= 8; ++q) {
    sin_cos(q * std::numbers::pi / 2, s, c);
    EXPECT_NEAR(s, std::sin(q * std::numbers::pi / 2), 1e-15) << q;
    EXPECT_NEAR(c, std::cos(q * std::numbers::pi / 2), 1e-15) << q;
  }
}

// Arguments for the lane-by-lane comparisons: random ones over many scales and signs, and the
// special points (zeros, octant and quadrant boundaries, infinities, NaN).
std::vector<double> polar_args(Rng& rng, bool y) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v{0.0, -0.0, 1.0, 1e-300, 1e300, inf, nan, 0.41421356237309503, 2.414213562373095};
  if (!y) v.insert(v.end(), {-1.0, -1e-300, -inf, -0.41421356237309503});
  while (v.size() < 100000) {
    const double m = std::pow(10.0, 40.0 * rng.uniform() - 20.0);
    v.push_back(y || rng.uniform() < 0.5 ? m : -m);
  }
  return v;
}

std::vector<double> phase_args(Rng& rng) {
  std::vector<double> v{0.0, -0.0, 1e-300, -1e-300, 1e9, -1e9};
  for (int k = -16; k <= 16; ++k) {
    v.push_back(k * std::numbers::pi / 4);
    v.push_back(k * std::numbers::pi / 2 + std::numbers::pi / 4);  // x = k + 0.5 in sin_cos
  }
  while (v.size() < 100000) {
    const double x = rng.uniform() < 0.8 ? 2.0 * std::numbers::pi * rng.uniform()
                                         : std::pow(10.0, 18.0 * rng.uniform() - 9.0) * (rng.uniform() - 0.5);
    v.push_back(x);
  }
  return v;
}

// y[i] paired with x[(i * 7 + 3) % n], so that every kind of y meets every kind of x.
double partner(const std::vector<double>& x, std::size_t i) { return x[(i * 7 + 3) % x.size()]; }

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

#if defined(__SSE2__)
TEST(FastTrig, TwoLaneKernelsAreBitIdenticalToScalar) {
  Rng rng(3);
  const auto ys = polar_args(rng, true), xs = polar_args(rng, false);
  for (std::size_t i = 0; i + 1 < ys.size(); i += 2) {
    double out[2];
    _mm_storeu_pd(out, relaxation::polar_angle2(_mm_setr_pd(ys[i], ys[i + 1]),
                                                _mm_setr_pd(partner(xs, i), partner(xs, i + 1))));
    for (std::size_t j = 0; j < 2; ++j)
      ASSERT_EQ(bits(out[j]), bits(polar_angle(ys[i + j], partner(xs, i + j))))
          << ys[i + j] << " " << partner(xs, i + j);
  }
  const auto phis = phase_args(rng);
  for (std::size_t i = 0; i + 1 < phis.size(); i += 2) {
    __m128d s, c;
    relaxation::sin_cos2(_mm_loadu_pd(&phis[i]), s, c);
    double so[2], co[2];
    _mm_storeu_pd(so, s);
    _mm_storeu_pd(co, c);
    for (std::size_t j = 0; j < 2; ++j) {
      double se = 0.0, ce = 0.0;
      sin_cos(phis[i + j], se, ce);
      ASSERT_EQ(bits(so[j]), bits(se)) << phis[i + j];
      ASSERT_EQ(bits(co[j]), bits(ce)) << phis[i + j];
    }
  }
}
#endif

#if defined(ISOREMESH_RELAX_AVX2)
ISOREMESH_TARGET_AVX2 void polar_angle4_of(const double* y, const double* x, double* out) {
  _mm256_storeu_pd(out, relaxation::polar_angle4(_mm256_loadu_pd(y), _mm256_loadu_pd(x)));
}

ISOREMESH_TARGET_AVX2 void sin_cos4_of(const double* phi, double* s, double* c) {
  __m256d sv, cv;
  relaxation::sin_cos4(_mm256_loadu_pd(phi), sv, cv);
  _mm256_storeu_pd(s, sv);
  _mm256_storeu_pd(c, cv);
}

TEST(FastTrig, FourLaneKernelsAreBitIdenticalToScalar) {
  if (!relaxation::detail::avx2_supported()) GTEST_SKIP() << "no AVX2 on this CPU";
  Rng rng(3);
  const auto ys = polar_args(rng, true), xs = polar_args(rng, false);
  for (std::size_t i = 0; i + 3 < ys.size(); i += 4) {
    double x[4], out[4];
    for (std::size_t j = 0; j < 4; ++j) x[j] = partner(xs, i + j);
    polar_angle4_of(&ys[i], x, out);
    for (std::size_t j = 0; j < 4; ++j)
      ASSERT_EQ(bits(out[j]), bits(polar_angle(ys[i + j], x[j]))) << ys[i + j] << " " << x[j];
  }
  const auto phis = phase_args(rng);
  for (std::size_t i = 0; i + 3 < phis.size(); i += 4) {
    double so[4], co[4];
    sin_cos4_of(&phis[i], so, co);
    for (std::size_t j = 0; j < 4; ++j) {
      double se = 0.0, ce = 0.0;
      sin_cos(phis[i + j], se, ce);
      ASSERT_EQ(bits(so[j]), bits(se)) << phis[i + j];
      ASSERT_EQ(bits(co[j]), bits(ce)) << phis[i + j];
    }
  }
}
#endif

}  // namespace
}  // namespace isoremesh
