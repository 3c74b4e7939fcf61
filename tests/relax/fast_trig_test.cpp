// The polynomial atan2 and sincos of the polar map (fast_trig.h) against libm: within a few
// ulp over the whole range the relaxation uses, exact at the special points.
#include "relax/fast_trig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mesh/rng.h"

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

}  // namespace
}  // namespace isoremesh
