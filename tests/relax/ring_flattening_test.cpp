// The paths of the 1-ring flattening (ring_flattening.cpp): the SSE2 and AVX2 paths give bit for
// bit the scalar result (q, phi, radius, Θ) and reject exactly the same rings, over random rings
// of 3..20 spokes, nearly degenerate ones and invalid ones, with storage reused between calls.
#include "relax/ring_flattening.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "mesh/rng.h"

namespace isoremesh {
namespace {

using namespace relaxation;

// Rings of many kinds, each tagged with what it tests.
struct Case {
  Vec3 centre;
  std::vector<Vec3> ring;
  std::string kind;
};

double scale_of(Rng& rng) { return std::pow(10.0, 8.0 * rng.uniform() - 4.0); }

Vec3 random_unit(Rng& rng) {
  for (;;) {
    const Vec3 p{2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0};
    const double l = norm(p);
    if (l > 0.1 && l <= 1.0) return (1.0 / l) * p;
  }
}

// A ring around a random cone apex: increasing angles in a random frame, random radii and
// heights (a saddle or cone vertex, as on a mesh).
Case cone_ring(Rng& rng, int n) {
  const double scale = scale_of(rng);
  const Vec3 c{scale * (rng.uniform() - 0.5), scale * (rng.uniform() - 0.5), scale * (rng.uniform() - 0.5)};
  const Vec3 axis = random_unit(rng);
  Vec3 u = cross(axis, random_unit(rng));
  u = (1.0 / norm(u)) * u;
  const Vec3 v = cross(axis, u);
  std::vector<Vec3> ring;
  double a = 2.0 * std::numbers::pi * rng.uniform();
  const double step = 2.0 * std::numbers::pi / n;
  for (int i = 0; i < n; ++i) {
    a += step * (0.2 + 1.6 * rng.uniform());
    const double r = scale * (0.05 + rng.uniform());
    const double h = r * (rng.uniform() - 0.5);
    ring.push_back(c + r * std::cos(a) * u + r * std::sin(a) * v + h * axis);
  }
  return {c, ring, "cone"};
}

// Spokes anywhere (folded rings, angles near 0 and π).
Case random_ring(Rng& rng, int n) {
  const double scale = scale_of(rng);
  std::vector<Vec3> ring;
  for (int i = 0; i < n; ++i) ring.push_back(scale * random_unit(rng));
  return {{0.0, 0.0, 0.0}, ring, "random"};
}

// A valid ring made nearly degenerate at one or more spokes: two spokes at a tiny angle, a
// nearly opposite pair, a very short or very long spoke, or coordinates on a tiny scale.
Case nearly_degenerate_ring(Rng& rng, int n) {
  Case c = cone_ring(rng, n);
  const auto pick = [&] { return static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(n))); };
  const std::size_t i = pick(), j = (i + 1) % c.ring.size();
  const Vec3 si = c.ring[i] - c.centre;
  const double tiny = std::pow(10.0, -16.0 * rng.uniform() - 1.0);
  switch (rng.below(6)) {
    case 0:  // spoke j at a tiny angle to spoke i
      c.ring[j] = c.centre + (1.0 + rng.uniform()) * si + tiny * norm(si) * random_unit(rng);
      c.kind = "tiny angle";
      break;
    case 1:  // spoke j nearly opposite to spoke i
      c.ring[j] = c.centre - (1.0 + rng.uniform()) * si + tiny * norm(si) * random_unit(rng);
      c.kind = "nearly opposite";
      break;
    case 2:
      c.ring[i] = c.centre + tiny * si;
      c.kind = "short spoke";
      break;
    case 3:
      c.ring[i] = c.centre + (1.0 / tiny) * si;
      c.kind = "long spoke";
      break;
    case 4:  // the whole ring near the underflow of the squared lengths
      for (Vec3& p : c.ring) p = 1e-150 * (p - c.centre);
      c.centre = {0.0, 0.0, 0.0};
      c.kind = "tiny ring";
      break;
    default:  // spoke j exactly parallel to spoke i (an angle of 0 unless rounding says otherwise)
      c.ring[j] = c.centre + 2.0 * si;
      c.kind = "parallel";
      break;
  }
  return c;
}

// A ring every path must reject: a zero, infinite or NaN spoke, coincident spokes, or a
// squared length that overflows.
Case invalid_ring(Rng& rng, int n) {
  Case c = cone_ring(rng, n);
  const std::size_t i = static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(n)));
  const std::size_t j = (i + 1) % c.ring.size();
  switch (rng.below(5)) {
    case 0:
      c.ring[i] = c.centre;
      c.kind = "zero spoke";
      break;
    case 1:
      c.ring[i].y = std::numeric_limits<double>::infinity();
      c.kind = "infinite spoke";
      break;
    case 2:
      c.ring[i].z = std::numeric_limits<double>::quiet_NaN();
      c.kind = "NaN spoke";
      break;
    case 3:
      c.ring[j] = c.ring[i];
      c.kind = "coincident spokes";
      break;
    default:
      c.ring[i] = c.centre + 1e200 * (c.ring[i] - c.centre);
      c.kind = "overflowing spoke";
      break;
  }
  return c;
}

std::vector<Case> all_cases() {
  Rng rng(20261213);
  std::vector<Case> cases;
  for (int round = 0; round < 300; ++round)
    for (int n = 3; n <= 20; ++n) {
      cases.push_back(cone_ring(rng, n));
      cases.push_back(random_ring(rng, n));
      cases.push_back(nearly_degenerate_ring(rng, n));
      if (round % 3 == 0) cases.push_back(invalid_ring(rng, n));
    }
  return cases;
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// The first difference of two flattenings of the same ring, or "" if they are bit for bit equal.
std::string difference(const FlatRing& a, const FlatRing& b) {
  if (a.size() != b.size()) return "size";
  if (bits(a.total_angle) != bits(b.total_angle)) return "total_angle";
  for (std::size_t i = 0; i < a.q.size(); ++i) {
    if (bits(a.q[i].x) != bits(b.q[i].x) || bits(a.q[i].y) != bits(b.q[i].y)) return fmt::format("q[{}]", i);
    if (bits(a.phi[i]) != bits(b.phi[i])) return fmt::format("phi[{}]", i);
    if (bits(a.radius[i]) != bits(b.radius[i])) return fmt::format("radius[{}]", i);
  }
  return "";
}

using Path = bool (*)(const Vec3&, std::span<const Vec3>, FlatRing&);

// Runs `path` against the scalar path on every case, with storage reused from the previous
// (larger or smaller) ring and with fresh storage (sized to the ring, so that a sanitizer build
// catches a store past its end), and counts the accepted and rejected rings.
void expect_same_as_scalar(Path path) {
  FlatRing expected, got;
  int accepted = 0, rejected = 0, invalid_accepted = 0;
  for (const Case& c : all_cases()) {
    const bool want = detail::flatten_ring_scalar(c.centre, c.ring, expected);
    const bool have = path(c.centre, c.ring, got);
    FlatRing fresh;
    const bool have_fresh = path(c.centre, c.ring, fresh);
    ASSERT_EQ(have, want) << c.kind << " ring of " << c.ring.size();
    ASSERT_EQ(have_fresh, want) << c.kind << " ring of " << c.ring.size();
    if (!want) {
      ++rejected;
      continue;
    }
    ++accepted;
    if (c.kind.find("spoke") != std::string::npos && c.kind != "short spoke" && c.kind != "long spoke")
      ++invalid_accepted;
    ASSERT_EQ(difference(got, expected), "") << c.kind << " ring of " << c.ring.size();
    ASSERT_EQ(difference(fresh, expected), "")
        << c.kind << " ring of " << c.ring.size() << " (fresh storage)";
  }
  // The cases exercise both outcomes, and the invalid rings are all rejected.
  EXPECT_GT(accepted, 10000);
  EXPECT_GT(rejected, 1000);
  EXPECT_EQ(invalid_accepted, 0);
}

TEST(RingFlattening, Sse2PathIsBitIdenticalToScalar) { expect_same_as_scalar(detail::flatten_ring_sse2); }

TEST(RingFlattening, Avx2PathIsBitIdenticalToScalar) {
  if (!detail::avx2_supported()) GTEST_SKIP() << "no AVX2 on this CPU or in this build";
  expect_same_as_scalar(detail::flatten_ring_avx2);
}

TEST(RingFlattening, DispatchedPathIsBitIdenticalToScalar) { expect_same_as_scalar(flatten_ring); }

}  // namespace
}  // namespace isoremesh
