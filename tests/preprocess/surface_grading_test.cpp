#include "preprocess/surface_grading.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"

namespace isoremesh {
namespace {

ReferenceMesh reference_of(const TriangleMesh& mesh, double angle) {
  PreprocessOptions options;
  options.features.angle_deg = angle;
  return preprocess(mesh, options);
}

// A cylinder of radius 1 and height 0.5 with flat caps (the rims are 90° creases): curvature 1
// on the side, 0 on the caps; the side is a third of the area, so the budget can refine it. 128 segments make
// the input's own faceting small (w·β/8 ≈ 4.8e-4).
constexpr int kSegments = 128;
constexpr double kRadius = 1.0;
ReferenceMesh cylinder() { return reference_of(shapes::capped_cylinder(kRadius, 0.5, kSegments, 8), 40.0); }
bool on_side(const Vec3& p) { return std::abs(std::hypot(p.x, p.y) - kRadius) < 1e-9; }

// The facet term of the side: a face as wide as the chord 2 sin(π/S), bent by 2π/S at its edges.
double side_facet() {
  const double beta = 2.0 * std::numbers::pi / kSegments;
  return 2.0 * kRadius * std::sin(std::numbers::pi / kSegments) * beta / 8.0;
}

double total_area(const ReferenceMesh& r) {
  double a = 0.0;
  for (double x : r.face_areas) a += x;
  return a;
}

double mass_of(const ReferenceMesh& r) {
  double m = 0.0;
  for (Index f = 0; f < r.num_faces(); ++f) {
    const Triangle& t = r.faces[f];
    m += r.face_areas[f] * (r.density[t[0]] + r.density[t[1]] + r.density[t[2]]) / 3.0;
  }
  return m;
}

double spacing(double mass, std::size_t n, double d) {
  return std::sqrt(2.0 * mass / (std::numbers::sqrt3 * static_cast<double>(n) * d));
}

SurfaceGradingOptions grading(std::size_t n, double tolerance) {
  SurfaceGradingOptions options;
  options.target_vertices = n;
  options.tolerance = tolerance;
  options.max_refinement = 4.0;
  return options;
}

TEST(SurfaceChordModel, CurvatureOfACylinderAndASphere) {
  const ReferenceMesh r = cylinder();
  const SurfaceChordModel model = surface_chord_model(r);
  for (Index v = 0; v < r.num_vertices(); ++v) {
    if (on_side(r.positions[v])) {
      // The side, the rims included (their crease is not curvature; the side's facets are).
      EXPECT_NEAR(model.curvature[v], 1.0 / kRadius, 0.01) << v;
      EXPECT_NEAR(model.facet[v], side_facet(), 1e-3 * side_facet()) << v;
    } else {
      EXPECT_LT(model.curvature[v], 1e-3) << v;  // flat cap
      EXPECT_EQ(model.facet[v], 0.0) << v;
    }
  }
  const ReferenceMesh sphere = reference_of(shapes::icosphere(4, 2.0), -1.0);
  const SurfaceChordModel round = surface_chord_model(sphere);
  // On a sphere H² ≈ K, so sqrt(H² − K) magnifies their discretisation errors: the 12 vertices of
  // valence 5 overestimate by 55% (a finer spacing there, the safe side); the rest are within 5%.
  std::size_t close = 0;
  for (Index v = 0; v < sphere.num_vertices(); ++v) {
    EXPECT_GE(round.curvature[v], 0.95 * 0.5) << v;
    EXPECT_LE(round.curvature[v], 1.6 * 0.5) << v;
    if (std::abs(round.curvature[v] - 0.5) <= 0.05 * 0.5) ++close;
  }
  EXPECT_GE(close, sphere.num_vertices() - 12);
}

TEST(SurfaceGrading, OffLeavesTheDensityUnchanged) {
  ReferenceMesh r = cylinder();
  for (Index v = 0; v < r.num_vertices(); ++v) r.density[v] = 1.0 + 0.5 * std::abs(r.positions[v].z);
  const std::vector<double> before = r.density;
  const SurfaceGradingStats stats = grade_density_at_surface(r, grading(600, 0.0));
  EXPECT_EQ(stats.sources, 0u);
  EXPECT_EQ(stats.rounds, 0);
  EXPECT_EQ(r.density, before);
}

// A tolerance above the side's chord error at the budget spacing: nothing to refine.
TEST(SurfaceGrading, NoSourcesWhereTheSagIsWithinTheTolerance) {
  ReferenceMesh r = cylinder();
  const std::size_t n = 600;
  const double h = spacing(total_area(r), n, 1.0);
  const SurfaceGradingStats stats =
      grade_density_at_surface(r, grading(n, 1.2 * (h * h / 8.0 + side_facet())));
  EXPECT_EQ(stats.sources, 0u);
  for (double d : r.density) EXPECT_EQ(d, 1.0);
}

// Below it: every vertex of the side is a source, no vertex of the caps; the density is raised
// on the side and left alone on the caps away from the rims; the spacing the final density gives
// (with its own, larger mass) keeps the side's sag within the tolerance; and the sizing field
// grows by at most the gradation along every edge.
TEST(SurfaceGrading, RaisesTheDensityOnlyWhereTheSagExceedsTheTolerance) {
  ReferenceMesh r = cylinder();
  const std::size_t n = 600;
  const double h0 = spacing(total_area(r), n, 1.0);
  const double tolerance = 0.8 * h0 * h0 / 8.0;
  ASSERT_GT(tolerance, 2.0 * side_facet());
  const SurfaceGradingOptions options = grading(n, tolerance);
  const SurfaceGradingStats stats = grade_density_at_surface(r, options);
  ASSERT_EQ(stats.source.size(), r.num_vertices());
  EXPECT_GE(stats.rounds, 2);
  EXPECT_LT(stats.max_factor, options.max_refinement * options.max_refinement);  // not capped
  std::size_t side = 0;
  for (Index v = 0; v < r.num_vertices(); ++v) {
    const Vec3& p = r.positions[v];
    EXPECT_EQ(stats.source[v], on_side(p) ? 1 : 0) << v;
    EXPECT_GE(r.density[v], 1.0) << v;
    if (on_side(p)) {
      ++side;
      EXPECT_GT(r.density[v], 2.0) << v;
    }
    if (std::hypot(p.x, p.y) < 0.5 * kRadius) {
      EXPECT_EQ(r.density[v], 1.0) << v;
    }
  }
  EXPECT_EQ(stats.sources, side);
  EXPECT_GT(side, 1000u);

  const double mass = mass_of(r);
  EXPECT_NEAR(mass, stats.mass, 2e-3 * stats.mass);  // the fixed point settled
  for (Index v = 0; v < r.num_vertices(); ++v) {
    if (!on_side(r.positions[v])) continue;
    const double h = spacing(mass, n, r.density[v]);
    EXPECT_LE(h * h / (8.0 * kRadius), 1.01 * (tolerance - side_facet())) << v;
  }

  for (Index f = 0; f < r.num_faces(); ++f) {
    const Triangle& t = r.faces[f];
    for (std::size_t i = 0; i < 3; ++i) {
      const Index a = t[i], b = t[(i + 1) % 3];
      const double sa = spacing(stats.mass, n, r.density[a]), sb = spacing(stats.mass, n, r.density[b]);
      const double bound = options.gradation * distance(r.positions[a], r.positions[b]);
      EXPECT_LE(std::abs(sa - sb), bound * (1.0 + 1e-9) + 1e-12) << a << " " << b;
    }
  }
}

TEST(SurfaceGrading, ASmallerToleranceNeverLowersTheDensity) {
  ReferenceMesh coarse = cylinder(), fine = cylinder();
  const std::size_t n = 600;
  const double h0 = spacing(total_area(coarse), n, 1.0);
  grade_density_at_surface(coarse, grading(n, 0.9 * h0 * h0 / 8.0));
  grade_density_at_surface(fine, grading(n, 0.8 * h0 * h0 / 8.0));
  for (Index v = 0; v < coarse.num_vertices(); ++v) EXPECT_GE(fine.density[v], coarse.density[v]) << v;
}

}  // namespace
}  // namespace isoremesh
