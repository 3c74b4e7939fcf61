// Skeleton sampling with chord refinement (SkeletonSamplingOptions::chord_tolerance): when the
// refined lines ask for more samples than their share, the spacing widens evenly over all
// backbones instead of the first ones taking everything.
#include <gtest/gtest.h>

#include <cstdlib>

#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"
#include "resample/partition.h"
#include "resample/skeleton_sampling.h"

namespace isoremesh {
namespace {

std::size_t samples_on(const ReferenceMesh& R, const SkeletonSampling& s, const Backbone& bb) {
  std::size_t n = 0;
  for (Index fe : bb.edges) {
    const Index owner = R.across[fe] == kInvalidIndex || fe < R.across[fe] ? fe : R.across[fe];
    if (!s.edge_samples.empty()) n += s.edge_samples.offsets[owner + 1] - s.edge_samples.offsets[owner];
  }
  for (Index v : s.kept_vertices)
    for (Index w : bb.vertices) n += v == w ? 1 : 0;
  return n;
}

TEST(SkeletonRefinement, AnOverAskingToleranceIsSharedEvenlyBetweenEqualLoops) {
  PreprocessOptions preprocess_options;
  const ReferenceMesh R = preprocess(shapes::open_cylinder(1.0, 2.0, 64, 8), preprocess_options);
  ASSERT_EQ(R.skeleton.backbones.size(), 2u);  // two equal boundary circles
  PartitionOptions partition;
  partition.use_features = true;
  partition.sqrt_feature_density = true;
  for (std::size_t S : {60u, 120u}) {
    const ComponentBudget budget = partition_budget(R, S, partition);
    SkeletonSamplingOptions options;
    options.sqrt_density = true;
    for (double tolerance : {1e-3, 1e-6}) {  // the second asks for far more than S / 2
      options.chord_tolerance = tolerance;
      const SkeletonSampling s = sample_skeleton(R, budget, options);
      const std::size_t a = samples_on(R, s, R.skeleton.backbones[0]);
      const std::size_t b = samples_on(R, s, R.skeleton.backbones[1]);
      EXPECT_LE(s.placed[0], budget.samples[0] / 2) << S << " " << tolerance;
      EXPECT_EQ(a + b, s.placed[0]);
      EXPECT_LE(std::labs(static_cast<long>(a) - static_cast<long>(b)), 1L) << a << " vs " << b;
      EXPECT_GT(s.placed[0], budget.feature_samples[0]) << "refinement adds samples";
    }
  }
}

}  // namespace
}  // namespace isoremesh
