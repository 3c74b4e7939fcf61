// Skeleton sampling and the surface/feature partition with a non-uniform density (paper §4.1,
// §4.3; ALGORITHM.md §5, §7 tests): with d linearly interpolated along every edge (or √d, the
// pipeline's default), consecutive samples of a backbone, and the corners at its ends, are
// separated by the same mass; the partition depends on density ratios only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"
#include "resample/partition.h"
#include "resample/skeleton_sampling.h"

namespace isoremesh {
namespace {

ReferenceMesh reference_of(const TriangleMesh& mesh, double feature_angle) {
  PreprocessOptions options;
  options.features.angle_deg = feature_angle;
  return preprocess(mesh, options);
}

PartitionOptions partition_options(const ReferenceMesh& R, bool sqrt_density) {
  PartitionOptions p;
  p.use_features = true;
  p.corners = R.skeleton.corners;
  p.sqrt_feature_density = sqrt_density;
  return p;
}

// The mass coordinate of every sample along each backbone, checked for equal gaps.
void check_equal_mass_gaps(const ReferenceMesh& R, const SkeletonSampling& s, bool sqrt_density) {
  auto density = [&](Index v) { return sqrt_density ? std::sqrt(R.density[v]) : R.density[v]; };
  std::vector<std::uint8_t> kept(R.num_vertices(), 0);
  for (Index v : s.kept_vertices) kept[v] = 1;
  std::size_t backbones_with_samples = 0;
  for (const Backbone& bb : R.skeleton.backbones) {
    std::vector<double> at;  // mass from the backbone's first vertex
    double mass = 0.0;
    const std::size_t n_edges = bb.edges.size();
    for (std::size_t k = 0; k < n_edges; ++k) {
      const Index a = bb.vertices[k], b = bb.vertices[(k + 1) % bb.vertices.size()];
      const double l = distance(R.positions[a], R.positions[b]);
      const double da = density(a), db = density(b);
      if (bb.closed && kept[a]) at.push_back(mass);
      if (!bb.closed && k > 0 && kept[a]) at.push_back(mass);
      const Index fe = bb.edges[k];
      const Index owner = R.across[fe] == kInvalidIndex || fe < R.across[fe] ? fe : R.across[fe];
      const bool forward = R.faces[face_of(owner)][static_cast<std::size_t>(edge_of(owner))] == a;
      for (std::size_t q = s.edge_samples.empty() ? 0 : s.edge_samples.offsets[owner];
           !s.edge_samples.empty() && q < s.edge_samples.offsets[owner + 1]; ++q) {
        const double x = (forward ? s.edge_samples.t[q] : 1.0 - s.edge_samples.t[q]) * l;
        at.push_back(mass + da * x + (db - da) * x * x / (2.0 * l));
      }
      mass += 0.5 * l * (da + db);
    }
    if (at.empty()) continue;
    ++backbones_with_samples;
    std::sort(at.begin(), at.end());
    std::vector<double> gaps;
    if (bb.closed) {
      for (std::size_t i = 0; i + 1 < at.size(); ++i) gaps.push_back(at[i + 1] - at[i]);
      gaps.push_back(mass - at.back() + at.front());
      EXPECT_GE(at.size(), 3u);
    } else {
      gaps.push_back(at.front());
      for (std::size_t i = 0; i + 1 < at.size(); ++i) gaps.push_back(at[i + 1] - at[i]);
      gaps.push_back(mass - at.back());
    }
    const double spacing = mass / static_cast<double>(gaps.size());
    for (double g : gaps)
      EXPECT_NEAR(g, spacing, 1e-9 * spacing) << (bb.closed ? "closed" : "open") << " backbone";
  }
  EXPECT_GT(backbones_with_samples, 0u);
}

TEST(SkeletonSamplingWithDensity, EqualMassBetweenSamplesOnClosedLoops) {
  ReferenceMesh R = reference_of(shapes::open_cylinder(1.0, 2.0, 40, 8), -1.0);  // two boundary loops
  ASSERT_EQ(R.skeleton.backbones.size(), 2u);
  for (Index v = 0; v < R.num_vertices(); ++v) {
    const Vec3& p = R.positions[v];
    R.density[v] = 1.5 + 0.9 * std::sin(std::atan2(p.y, p.x)) + 0.5 * p.z;  // in [0.1, 2.9]
  }
  for (bool sqrt_density : {false, true}) {
    for (std::size_t S : {200u, 777u}) {
      const ComponentBudget budget = partition_budget(R, S, partition_options(R, sqrt_density));
      SkeletonSamplingOptions options;
      options.sqrt_density = sqrt_density;
      const SkeletonSampling s = sample_skeleton(R, budget, options);
      EXPECT_GT(s.placed[0], 20u) << budget.feature_samples[0] << " " << budget.surface_samples[0] << " "
                                  << budget.corner_samples[0];
      check_equal_mass_gaps(R, s, sqrt_density);
    }
  }
}

TEST(SkeletonSamplingWithDensity, EqualMassBetweenCornersAndSamplesOnOpenBackbones) {
  ReferenceMesh R = reference_of(shapes::cube(7), 40.0);  // 12 open backbones between 8 corners
  ASSERT_EQ(R.skeleton.backbones.size(), 12u);
  ASSERT_EQ(R.skeleton.corners.size(), 8u);
  for (Index v = 0; v < R.num_vertices(); ++v)
    R.density[v] = 0.3 + std::exp(-squared_norm(R.positions[v] - Vec3{1, 1, 1}));
  for (bool sqrt_density : {false, true}) {
    const ComponentBudget budget = partition_budget(R, 1500, partition_options(R, sqrt_density));
    SkeletonSamplingOptions options;
    options.sqrt_density = sqrt_density;
    const SkeletonSampling s = sample_skeleton(R, budget, options);
    check_equal_mass_gaps(R, s, sqrt_density);
    // Denser near the (1,1,1) corner: the edges leaving it carry more samples than those of the
    // opposite corner.
    auto samples_near = [&](const Vec3& corner) {
      std::size_t n = 0;
      for (Index fe = 0; fe + 1 < s.edge_samples.offsets.size(); ++fe)
        for (std::size_t q = s.edge_samples.offsets[fe]; q < s.edge_samples.offsets[fe + 1]; ++q) {
          const Triangle& t = R.faces[face_of(fe)];
          const Vec3 a = R.positions[t[static_cast<std::size_t>(edge_of(fe))]];
          const Vec3 b = R.positions[t[static_cast<std::size_t>((edge_of(fe) + 1) % 3)]];
          n += distance((1.0 - s.edge_samples.t[q]) * a + s.edge_samples.t[q] * b, corner) < 1.0 ? 1 : 0;
        }
      return n;
    };
    EXPECT_GT(2 * samples_near({1, 1, 1}), 3 * samples_near({-1, -1, -1}));
  }
}

TEST(PartitionWithDensity, OnlyRatiosMatterAndTheSplitIsExact) {
  ReferenceMesh R = reference_of(shapes::cube(6), 40.0);
  for (Index v = 0; v < R.num_vertices(); ++v) R.density[v] = 1.0 + 3.0 * std::abs(R.positions[v].x);
  for (bool sqrt_density : {false, true}) {
    const ComponentBudget a = partition_budget(R, 2000, partition_options(R, sqrt_density));
    ReferenceMesh scaled = R;
    for (double& d : scaled.density) d *= 7.25;
    const ComponentBudget b = partition_budget(scaled, 2000, partition_options(scaled, sqrt_density));
    EXPECT_EQ(a.surface_samples, b.surface_samples);
    EXPECT_EQ(a.feature_samples, b.feature_samples);
    EXPECT_EQ(a.surface_samples[0] + a.feature_samples[0] + a.corner_samples[0], 2000u);
  }
  // A constant density (of any value) is the uniform case, where √d and d give the same split.
  for (double& d : R.density) d = 2.5;
  const ComponentBudget with_sqrt = partition_budget(R, 2000, partition_options(R, true));
  const ComponentBudget with_d = partition_budget(R, 2000, partition_options(R, false));
  EXPECT_EQ(with_sqrt.feature_samples, with_d.feature_samples);
  EXPECT_EQ(with_sqrt.surface_samples, with_d.surface_samples);
}

}  // namespace
}  // namespace isoremesh
