#include "preprocess/feature_grading.h"

#include <gtest/gtest.h>

#include <cmath>

#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"

namespace isoremesh {
namespace {

ReferenceMesh reference_of(const TriangleMesh& mesh, double angle) {
  PreprocessOptions options;
  options.features.angle_deg = angle;
  return preprocess(mesh, options);
}

FeatureGradingOptions grading(std::size_t n, double tolerance) {
  FeatureGradingOptions options;
  options.target_vertices = n;
  options.tolerance = tolerance;
  return options;
}

TEST(FeatureGrading, StraightCreasesNeedNoRefinement) {
  ReferenceMesh r = reference_of(shapes::cube(8), 40.0);
  ASSERT_FALSE(r.skeleton.backbones.empty());
  const FeatureGradingStats stats = grade_density_at_features(r, grading(200, 1e-6 * r.bbox_diagonal));
  EXPECT_EQ(stats.sources, 0u);
  EXPECT_EQ(stats.graded_vertices, 0u);
  for (double d : r.density) EXPECT_EQ(d, 1.0);
}

TEST(FeatureGrading, OffWithoutTolerance) {
  ReferenceMesh r = reference_of(shapes::plane_with_hole(1.0, 0.25, 32), -1.0);
  EXPECT_EQ(grade_density_at_features(r, grading(300, 0.0)).sources, 0u);
  for (double d : r.density) EXPECT_EQ(d, 1.0);
}

// A plate with a round hole (its boundary is a feature line): the hole's rim asks for a finer
// spacing than 300 vertices give, the straight outer boundary and its 90° kinks do not.
TEST(FeatureGrading, RaisesTheDensityAroundACurvedLineOnly) {
  const TriangleMesh plate = shapes::plane_with_hole(1.0, 0.25, 32);
  ReferenceMesh r = reference_of(plate, -1.0);
  const FeatureGradingOptions options = grading(300, 5e-4);
  const FeatureGradingStats stats = grade_density_at_features(r, options);
  EXPECT_GT(stats.sources, 0u);
  EXPECT_GT(stats.max_factor, 1.5);
  EXPECT_LE(stats.max_factor, options.max_refinement * options.max_refinement * (1.0 + 1e-12));
  std::size_t rim = 0;
  for (Index v = 0; v < r.num_vertices(); ++v) {
    const Vec3& p = r.positions[v];
    const double radius = std::hypot(p.x, p.y);
    EXPECT_GE(r.density[v], 1.0);
    if (std::abs(radius - 0.25) < 1e-9) {
      ++rim;
      EXPECT_GT(r.density[v], 1.5) << "rim vertex " << v;
    }
    // Far from the hole (the graded spacing has grown past the budget's), nothing changes.
    if (std::max(std::abs(p.x), std::abs(p.y)) > 0.499) {
      EXPECT_EQ(r.density[v], 1.0) << "outer vertex " << v;
    }
  }
  EXPECT_GT(rim, 16u);
}

// A trigger above the hole's chord error at the budget spacing leaves everything alone; below it
// only the hole's backbone is refined (the outline is straight).
TEST(FeatureGrading, TheTriggerSelectsWholeLines) {
  const TriangleMesh plate = shapes::plane_with_hole(1.0, 0.25, 32);
  ReferenceMesh untouched = reference_of(plate, -1.0);
  FeatureGradingOptions options = grading(300, 5e-4);
  options.trigger = 0.1;
  const FeatureGradingStats none = grade_density_at_features(untouched, options);
  EXPECT_EQ(none.sources, 0u);
  for (double d : untouched.density) EXPECT_EQ(d, 1.0);
  ASSERT_EQ(none.refined_backbones.size(), untouched.skeleton.backbones.size());
  for (std::uint8_t f : none.refined_backbones) EXPECT_EQ(f, 0);

  ReferenceMesh r = reference_of(plate, -1.0);
  options.trigger = 1e-3;
  const FeatureGradingStats stats = grade_density_at_features(r, options);
  EXPECT_GT(stats.sources, 0u);
  ASSERT_EQ(stats.refined_backbones.size(), r.skeleton.backbones.size());
  for (std::size_t b = 0; b < r.skeleton.backbones.size(); ++b) {
    const Vec3& p = r.positions[r.skeleton.backbones[b].vertices.front()];
    const bool hole = std::hypot(p.x, p.y) < 0.3;
    EXPECT_EQ(stats.refined_backbones[b], hole ? 1 : 0) << b;
  }
}

// The budget stays N, so raising the density near the hole coarsens the rest: the spacing that
// the final density gives on the rim (with its own, larger mass) must still keep the rim's chord
// within the tolerance, which a single round at the ungraded mass does not ensure.
TEST(FeatureGrading, TheFinalSpacingMeetsTheTolerance) {
  const TriangleMesh plate = shapes::plane_with_hole(1.0, 0.25, 32);
  ReferenceMesh r = reference_of(plate, -1.0);
  const std::size_t n = 300;
  const double tolerance = 5e-4;
  const FeatureGradingStats stats = grade_density_at_features(r, grading(n, tolerance));
  ASSERT_GT(stats.sources, 0u);
  ASSERT_LT(stats.max_factor, 16.0);  // not capped, so the tolerance is reachable
  EXPECT_GE(stats.rounds, 2);
  double mass = 0.0;
  for (Index f = 0; f < r.num_faces(); ++f) {
    const Triangle& t = r.faces[f];
    mass += r.face_areas[f] * (r.density[t[0]] + r.density[t[1]] + r.density[t[2]]) / 3.0;
  }
  for (Index v = 0; v < r.num_vertices(); ++v) {
    const Vec3& p = r.positions[v];
    if (std::abs(std::hypot(p.x, p.y) - 0.25) > 1e-9) continue;
    const double h = std::sqrt(2.0 * mass / (std::sqrt(3.0) * static_cast<double>(n) * r.density[v]));
    const double sagitta = 0.25 * (1.0 - std::cos(h / (2.0 * 0.25)));  // symmetric chord of length ~h
    EXPECT_LE(sagitta, 1.02 * tolerance) << "rim vertex " << v;
  }
}

TEST(FeatureGrading, ASmallerToleranceNeverLowersTheDensity) {
  const TriangleMesh plate = shapes::plane_with_hole(1.0, 0.25, 32);
  ReferenceMesh coarse = reference_of(plate, -1.0), fine = reference_of(plate, -1.0);
  grade_density_at_features(coarse, grading(300, 1e-3));
  grade_density_at_features(fine, grading(300, 2e-4));
  for (Index v = 0; v < coarse.num_vertices(); ++v) EXPECT_GE(fine.density[v], coarse.density[v]) << v;
  // and the density field only grows with the gradation: a steeper bound raises less
  ReferenceMesh steep = reference_of(plate, -1.0);
  FeatureGradingOptions options = grading(300, 2e-4);
  options.gradation = 1.0;
  grade_density_at_features(steep, options);
  for (Index v = 0; v < fine.num_vertices(); ++v) EXPECT_LE(steep.density[v], fine.density[v]) << v;
}

}  // namespace
}  // namespace isoremesh
