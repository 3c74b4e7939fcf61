// Polar map of a 1-ring and the weighted Voronoi cell built on it (ALGORITHM.md §9): isometry at
// flat vertices, angle rescaling at cones, the regular hexagon, density-weighted centroids,
// clipping at constrained link edges, the self-intersection guard and locating the target.
#include "relax/voronoi_cell.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mesh/rng.h"

namespace isoremesh {
namespace {

using namespace relaxation;

// A ring in the plane spanned by u and v around c, at the given angles and radii.
std::vector<Vec3> planar_ring(const Vec3& c, const Vec3& u, const Vec3& v, const std::vector<double>& angles,
                              const std::vector<double>& radii) {
  std::vector<Vec3> ring;
  for (std::size_t i = 0; i < angles.size(); ++i)
    ring.push_back(c + radii[i] * std::cos(angles[i]) * u + radii[i] * std::sin(angles[i]) * v);
  return ring;
}

std::vector<double> random_angles(Rng& rng, int n) {
  // Sorted angles with gaps < π, starting at a random offset.
  for (;;) {
    std::vector<double> a(static_cast<std::size_t>(n));
    double t = 0.0;
    for (double& x : a) {
      t += 0.3 + rng.uniform();
      x = t;
    }
    const double total = t + 0.3 + rng.uniform();
    bool ok = true;
    double prev = 0.0;
    for (double& x : a) {
      x = x / total * 2.0 * std::numbers::pi;
      ok = ok && (x - prev) < 0.95 * std::numbers::pi;
      prev = x;
    }
    if (ok && 2.0 * std::numbers::pi - a.back() + a.front() < 0.95 * std::numbers::pi) {
      const double offset = 2.0 * std::numbers::pi * rng.uniform();
      for (double& x : a) x += offset;
      return a;
    }
  }
}

TEST(PolarMap, IsometryAtFlatVertices) {
  Rng rng(3);
  const Vec3 u = normalized(Vec3{1.0, 2.0, -0.5});
  const Vec3 v = normalized(cross(Vec3{0.2, -0.3, 1.0}, u));
  const Vec3 c{0.4, -1.0, 2.0};
  FlatRing flat;
  for (int k = 0; k < 100; ++k) {
    const int n = 3 + static_cast<int>(rng.below(8));
    std::vector<double> radii;
    for (int i = 0; i < n; ++i) radii.push_back(0.1 + rng.uniform());
    const auto ring = planar_ring(c, u, v, random_angles(rng, n), radii);
    ASSERT_TRUE(flatten_ring(c, ring, flat));
    EXPECT_NEAR(flat.total_angle, 2.0 * std::numbers::pi, 1e-12);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        EXPECT_NEAR(norm(flat.q[static_cast<std::size_t>(i)] - flat.q[static_cast<std::size_t>(j)]),
                    distance(ring[static_cast<std::size_t>(i)], ring[static_cast<std::size_t>(j)]), 1e-12);
    EXPECT_EQ(flat.phi[0], 0.0);
  }
}

TEST(PolarMap, ConeAnglesRescaledRadiiKept) {
  // A cone apex: spokes at 45° elevation, so the total angle is below 2π.
  const int n = 7;
  std::vector<Vec3> ring;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    ring.push_back({std::cos(a), std::sin(a), -1.0 - 0.1 * i});
  }
  FlatRing flat;
  ASSERT_TRUE(flatten_ring({0.0, 0.0, 0.0}, ring, flat));
  EXPECT_LT(flat.total_angle, 2.0 * std::numbers::pi - 0.5);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto si = static_cast<std::size_t>(i);
    EXPECT_NEAR(norm(flat.q[si]), norm(ring[si]), 1e-14);
    const double sector = flat.sector_end(i) - flat.phi[si];
    const double theta = angle_between(ring[si], ring[(si + 1) % n]);
    EXPECT_NEAR(sector, theta * 2.0 * std::numbers::pi / flat.total_angle, 1e-12);
    EXPECT_GT(cross(flat.q[si], flat.q[(si + 1) % n]), 0.0);  // never folds
    sum += sector;
  }
  EXPECT_NEAR(sum, 2.0 * std::numbers::pi, 1e-12);
}

TEST(PolarMap, RejectsDegenerateRings) {
  FlatRing flat;
  const std::vector<Vec3> two{{1, 0, 0}, {0, 1, 0}};
  EXPECT_FALSE(flatten_ring({0, 0, 0}, two, flat));
  const std::vector<Vec3> zero_spoke{{1, 0, 0}, {0, 0, 0}, {-1, -1, 0}};
  EXPECT_FALSE(flatten_ring({0, 0, 0}, zero_spoke, flat));
  const std::vector<Vec3> collinear{{1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {-1, -1, 0}};
  EXPECT_FALSE(flatten_ring({0, 0, 0}, collinear, flat));
}

FlatRing flat_of(const std::vector<Vec2>& pts) {
  std::vector<Vec3> ring;
  for (Vec2 p : pts) ring.push_back({p.x, p.y, 0.0});
  FlatRing flat;
  EXPECT_TRUE(flatten_ring({0, 0, 0}, ring, flat));
  return flat;
}

FlatRing hexagon(double r) {
  std::vector<Vec2> pts;
  for (int i = 0; i < 6; ++i)
    pts.push_back({r * std::cos(i * std::numbers::pi / 3), r * std::sin(i * std::numbers::pi / 3)});
  return flat_of(pts);
}

TEST(VoronoiCell, RegularHexagonRing) {
  const FlatRing flat = hexagon(2.0);
  CellWorkspace work;
  ASSERT_EQ(voronoi_cell(flat, {}, work), CellStatus::ok);
  ASSERT_EQ(work.polygon.size(), 6U);
  // Regular hexagon with circumradius r/√3, vertices at 30° + 60°·i.
  for (int i = 0; i < 6; ++i) {
    const Vec2 c = work.polygon[static_cast<std::size_t>(i)];
    EXPECT_NEAR(norm(c), 2.0 / std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(std::atan2(c.y, c.x),
                std::remainder((30.0 + 60.0 * i) * std::numbers::pi / 180.0, 2 * std::numbers::pi), 1e-12);
  }
  const std::vector<double> rho(6, 1.0);
  const auto cell = weighted_cell_centroid(flat, 1.0, rho, {}, work);
  ASSERT_EQ(cell.status, CellStatus::ok);
  EXPECT_NEAR(cell.centroid.x, 0.0, 1e-14);
  EXPECT_NEAR(cell.centroid.y, 0.0, 1e-14);
  // Area of the regular hexagon with side s = r/√3: (3√3/2) s².
  const double s = 2.0 / std::sqrt(3.0);
  EXPECT_NEAR(cell.mass, 1.5 * std::sqrt(3.0) * s * s, 1e-12);
}

TEST(VoronoiCell, UniformCentroidIsPolygonCentroid) {
  Rng rng(8);
  CellWorkspace work;
  int tested = 0;
  for (int k = 0; k < 50; ++k) {
    std::vector<Vec2> pts;
    const int n = 5 + static_cast<int>(rng.below(4));
    const auto angles = random_angles(rng, n);
    for (int i = 0; i < n; ++i) {
      const double r = 0.8 + 0.4 * rng.uniform();
      pts.push_back({r * std::cos(angles[static_cast<std::size_t>(i)]),
                     r * std::sin(angles[static_cast<std::size_t>(i)])});
    }
    const FlatRing flat = flat_of(pts);
    if (voronoi_cell(flat, {}, work) != CellStatus::ok || !is_simple_polygon(work.polygon)) continue;
    // Shoelace centroid of the circumcentre polygon.
    double a = 0.0, cx = 0.0, cy = 0.0;
    for (std::size_t i = 0; i < work.polygon.size(); ++i) {
      const Vec2 p = work.polygon[i], q = work.polygon[(i + 1) % work.polygon.size()];
      const double w = cross(p, q);
      a += 0.5 * w;
      cx += (p.x + q.x) * w / 6.0;
      cy += (p.y + q.y) * w / 6.0;
    }
    const std::vector<double> rho(static_cast<std::size_t>(n), 0.7);
    const auto cell = weighted_cell_centroid(flat, 0.7, rho, {}, work);
    ASSERT_EQ(cell.status, CellStatus::ok);
    EXPECT_NEAR(cell.centroid.x, cx / a, 1e-12);
    EXPECT_NEAR(cell.centroid.y, cy / a, 1e-12);
    EXPECT_NEAR(cell.mass, 0.7 * a, 1e-12);
    ++tested;
  }
  EXPECT_GT(tested, 25);
}

TEST(VoronoiCell, CentroidShiftsTowardsHigherDensity) {
  const FlatRing flat = hexagon(1.0);
  CellWorkspace work;
  // Density rising along +x: ρ = 1 + x at the ring vertices (q_0 = (1, 0), q_3 = (−1, 0)).
  std::vector<double> rho;
  for (Vec2 q : flat.q) rho.push_back(1.0 + q.x);
  const auto cell = weighted_cell_centroid(flat, 1.0, rho, {}, work);
  ASSERT_EQ(cell.status, CellStatus::ok);
  EXPECT_GT(cell.centroid.x, 0.01);
  EXPECT_NEAR(cell.centroid.y, 0.0, 1e-14);
  // A stronger gradient shifts further.
  std::vector<double> rho2;
  for (Vec2 q : flat.q) rho2.push_back(std::pow(1.0 + 0.9 * q.x, 2.0));
  const auto cell2 = weighted_cell_centroid(flat, 1.0, rho2, {}, work);
  EXPECT_GT(cell2.centroid.x, cell.centroid.x);
  // Densities at the cell vertices stay within the vertex values (clamped interpolation).
  for (double r : work.rho) {
    EXPECT_GE(r, 0.01 - 1e-15);
    EXPECT_LE(r, 3.61 + 1e-12);
  }
}

TEST(VoronoiCell, ClippingAtConstrainedLinkEdge) {
  // Sector 0 is obtuse (about 107°), so its circumcentre lies beyond link edge 0.
  const std::vector<Vec2> pts{{1.0, 0.0}, {-0.3, 1.0}, {-1.0, 0.2}, {-0.8, -0.8}, {0.3, -1.0}};
  const FlatRing flat = flat_of(pts);
  CellWorkspace work;
  ASSERT_EQ(voronoi_cell(flat, {}, work), CellStatus::ok);
  auto beyond = [&](int i) {
    const Vec2 a = flat.q[static_cast<std::size_t>(i)],
               b = flat.q[static_cast<std::size_t>((i + 1) % flat.size())];
    double worst = 0.0;
    for (Vec2 c : work.polygon) worst = std::min(worst, cross(b - a, c - a));
    return worst;
  };
  ASSERT_LT(beyond(0), -1e-3) << "the unclipped cell crosses link edge 0";
  std::vector<std::uint8_t> clip(static_cast<std::size_t>(flat.size()), 0);
  clip[0] = 1;
  ASSERT_EQ(voronoi_cell(flat, clip, work), CellStatus::ok);
  EXPECT_GE(beyond(0), -1e-14);
  const std::vector<double> rho(5, 1.0);
  const auto clipped = weighted_cell_centroid(flat, 1.0, rho, clip, work);
  const auto free = weighted_cell_centroid(flat, 1.0, rho, {}, work);
  ASSERT_EQ(clipped.status, CellStatus::ok);
  EXPECT_LT(clipped.mass, free.mass);
}

TEST(VoronoiCell, SelfIntersectionAndDegeneracyAreReported) {
  const std::vector<Vec2> bowtie{{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  EXPECT_FALSE(is_simple_polygon(bowtie));
  const std::vector<Vec2> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE(is_simple_polygon(square));
  // A strongly non-Delaunay ring: one neighbour very close, its opposite very far.
  const std::vector<Vec2> bad{{0.2, 0.04}, {2.49, 1.67}, {-0.91, 0.41}, {0.08, -1.0}, {1.54, -2.57}};
  const FlatRing flat = flat_of(bad);
  CellWorkspace work;
  const std::vector<double> rho(5, 1.0);
  const auto cell = weighted_cell_centroid(flat, 1.0, rho, {}, work);
  EXPECT_EQ(cell.status, CellStatus::self_intersecting);
  // Zero density everywhere: no mass.
  const FlatRing hex = hexagon(1.0);
  const std::vector<double> zero(6, 0.0);
  EXPECT_EQ(weighted_cell_centroid(hex, 0.0, zero, {}, work).status, CellStatus::no_mass);
}

// The ODT position of a vertex whose ring lies on a circle is the circle's centre, wherever the
// vertex is inside (moving it there changes the fan but not the ring's circumcircle): every
// fan triangle has its circumcentre there. Constant densities do not change it.
TEST(OdtCentre, RingOnACircleGivesTheCircleCentre) {
  Rng rng(5);
  int tested = 0;
  for (int k = 0; k < 40; ++k) {
    const int n = 5 + static_cast<int>(rng.below(4));
    const auto angles = random_angles(rng, n);
    const double radius = 0.5 + rng.uniform();
    const Vec2 centre{0.3 * radius * (rng.uniform() - 0.5), 0.3 * radius * (rng.uniform() - 0.5)};
    std::vector<Vec2> pts;
    for (double a : angles) pts.push_back({centre.x + radius * std::cos(a), centre.y + radius * std::sin(a)});
    std::vector<Vec3> ring;
    for (Vec2 p : pts) ring.push_back({p.x, p.y, 0.0});
    FlatRing flat;
    ASSERT_TRUE(flatten_ring({0, 0, 0}, ring, flat));
    const auto odt = odt_centre(flat, 1.0, {});
    if (odt.status != CellStatus::ok) continue;  // the origin outside a sector (a gap of π or more)
    // The flattening is a rotation here: check frame-free quantities.
    EXPECT_NEAR(norm(odt.centroid), norm(centre), 1e-12);
    for (Vec2 q : flat.q) EXPECT_NEAR(norm(q - odt.centroid), radius, 1e-12);
    const std::vector<double> rho(static_cast<std::size_t>(n), 0.7);
    const auto weighted = odt_centre(flat, 0.7, rho);
    ASSERT_EQ(weighted.status, CellStatus::ok);
    EXPECT_NEAR(weighted.centroid.x, odt.centroid.x, 1e-12);
    EXPECT_NEAR(weighted.centroid.y, odt.centroid.y, 1e-12);
    ++tested;
  }
  EXPECT_GT(tested, 20);
}

TEST(OdtCentre, ShiftsTowardsHigherDensity) {
  const FlatRing flat = hexagon(1.0);
  const auto uniform = odt_centre(flat, 1.0, {});
  ASSERT_EQ(uniform.status, CellStatus::ok);
  EXPECT_NEAR(uniform.centroid.x, 0.0, 1e-15);
  EXPECT_NEAR(uniform.centroid.y, 0.0, 1e-15);
  // Area of the regular hexagon of circumradius 1.
  EXPECT_NEAR(uniform.mass, 1.5 * std::sqrt(3.0), 1e-12);
  std::vector<double> rho;
  for (Vec2 q : flat.q) rho.push_back(1.0 + 0.5 * q.x);
  const auto weighted = odt_centre(flat, 1.0, rho);
  ASSERT_EQ(weighted.status, CellStatus::ok);
  EXPECT_GT(weighted.centroid.x, 0.01);
  EXPECT_NEAR(weighted.centroid.y, 0.0, 1e-14);
}

TEST(OdtCentre, ReportsFansWithoutAPosition) {
  FlatRing flat = hexagon(1.0);
  // q_1 moved clockwise of q_0: the fan triangle (0, q_0, q_1) is inverted.
  flat.q[1] = {0.5, -0.1};
  EXPECT_EQ(odt_centre(flat, 1.0, {}).status, CellStatus::degenerate);
  // Zero densities: no mass.
  const FlatRing hex = hexagon(1.0);
  const std::vector<double> zero(6, 0.0);
  EXPECT_EQ(odt_centre(hex, 0.0, zero).status, CellStatus::no_mass);
}

TEST(FanLocation, BarycentricAndShortening) {
  const FlatRing flat = hexagon(1.0);
  // Inside sector 0 (between 0° and 60°).
  const Vec2 p{0.3, 0.2};
  const auto loc = locate_in_fan(flat, p);
  EXPECT_EQ(loc.sector, 0);
  EXPECT_FALSE(loc.shortened);
  const Vec2 back = loc.beta[1] * flat.q[0] + loc.beta[2] * flat.q[1];
  EXPECT_NEAR(back.x, p.x, 1e-15);
  EXPECT_NEAR(back.y, p.y, 1e-15);
  EXPECT_NEAR(loc.beta[0] + loc.beta[1] + loc.beta[2], 1.0, 1e-15);
  // Outside the ring along 210°: pulled back to 0.9 of the rim distance.
  const Vec2 far{2.0 * std::cos(7 * std::numbers::pi / 6), 2.0 * std::sin(7 * std::numbers::pi / 6)};
  const auto out = locate_in_fan(flat, far);
  EXPECT_EQ(out.sector, 3);
  EXPECT_TRUE(out.shortened);
  EXPECT_NEAR(norm(out.target), 0.9 * std::sqrt(3.0) / 2.0, 1e-12);  // rim at the apothem
  EXPECT_NEAR(out.beta[0], 0.1, 1e-12);
  // The origin itself.
  const auto zero = locate_in_fan(flat, {0.0, 0.0});
  EXPECT_EQ(zero.beta[0], 1.0);
}

TEST(DensityInFan, ClampedInterpolation) {
  const FlatRing flat = hexagon(1.0);
  const std::vector<double> rho{2, 3, 4, 5, 6, 7};
  EXPECT_NEAR(density_in_fan(flat, 1.0, rho, {0.0, 0.0}), 1.0, 1e-15);
  EXPECT_NEAR(density_in_fan(flat, 1.0, rho, flat.q[2]), 4.0, 1e-12);
  // The midpoint of the spoke to q_1: halfway between ρ_v and ρ_1.
  EXPECT_NEAR(density_in_fan(flat, 1.0, rho, 0.5 * flat.q[1]), 2.0, 1e-12);
  // Beyond the rim: clamped to the rim edge's values.
  const double far = density_in_fan(flat, 1.0, rho, 5.0 * (flat.q[4] + flat.q[5]));
  EXPECT_NEAR(far, 6.5, 1e-12);
}

}  // namespace
}  // namespace isoremesh
