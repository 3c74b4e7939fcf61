// Tests for the per-triangle sample counts (ALGORITHM.md §6.1) and uniform barycentric sampling
// (§6.2).
#include "resample/triangle_sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "isoremesh/shapes.h"
#include "resample/resample_test_support.h"

namespace isoremesh {
namespace {

// Checks exact totals per component and the carried-error bound on every run of consecutive
// faces of one component (runs taken in R's face order, skipping other components' faces).
void check_counts(const ReferenceMesh& R, const ComponentBudget& budget, bool all_runs) {
  const std::vector<std::uint32_t> counts = triangle_sample_counts(R, budget);
  ASSERT_EQ(counts.size(), R.num_faces());
  for (std::size_t c = 0; c < budget.num_components(); ++c) {
    std::vector<double> expected;  // per face of c, in order
    std::vector<double> got;
    double mass = 0.0;
    for (Index f = 0; f < R.num_faces(); ++f)
      if (budget.component_of_face[f] == c) mass += face_mass(R, f);
    const auto S = static_cast<double>(budget.surface_samples[c]);
    for (Index f = 0; f < R.num_faces(); ++f) {
      if (budget.component_of_face[f] != c) continue;
      expected.push_back(S * face_mass(R, f) / mass);
      got.push_back(counts[f]);
    }
    const double total = std::accumulate(got.begin(), got.end(), 0.0);
    EXPECT_EQ(total, S) << "component " << c;
    // Prefix sums: any run is a difference of two prefixes.
    std::vector<double> pe(expected.size() + 1, 0.0), pg(got.size() + 1, 0.0);
    for (std::size_t i = 0; i < expected.size(); ++i) {
      pe[i + 1] = pe[i] + expected[i];
      pg[i + 1] = pg[i] + got[i];
    }
    double worst = 0.0;
    if (all_runs) {
      for (std::size_t i = 0; i < pe.size(); ++i)
        for (std::size_t j = i + 1; j < pe.size(); ++j)
          worst = std::max(worst, std::abs((pg[j] - pg[i]) - (pe[j] - pe[i])));
      EXPECT_LE(worst, 1.0 + 1e-9) << "component " << c;
    } else {
      for (std::size_t i = 0; i < pe.size(); ++i) worst = std::max(worst, std::abs(pg[i] - pe[i]));
      EXPECT_LE(worst, 0.5 + 1e-9) << "component " << c;
    }
  }
}

TEST(TriangleSampleCounts, ExactTotalsAndLocalProportionality) {
  const ReferenceMesh grid = ReferenceMesh::build(test::grid(12, true));  // 288 faces
  for (std::size_t S : {3u, 7u, 100u, 288u, 289u, 1000u, 12345u})
    check_counts(grid, partition_budget(grid, S), true);

  ReferenceMesh sphere = ReferenceMesh::build(shapes::icosphere(3));
  for (std::size_t S : {4u, 500u, 1281u, 40000u}) check_counts(sphere, partition_budget(sphere, S), false);
}

TEST(TriangleSampleCounts, RegularGridGetsFloorOrCeilWhenTheRateIsLow) {
  // Equal masses, S < F: every face gets 0 or 1, and consecutive runs stay within 1.
  const ReferenceMesh grid = ReferenceMesh::build(test::grid(10));
  const ComponentBudget budget = partition_budget(grid, 37);
  const auto counts = triangle_sample_counts(grid, budget);
  for (std::uint32_t n : counts) EXPECT_LE(n, 1u);
  EXPECT_EQ(std::accumulate(counts.begin(), counts.end(), 0u), 37u);
}

TEST(TriangleSampleCounts, DensityWeightsTheMass) {
  // Density growing with x: faces on the right get more samples; totals stay exact.
  ReferenceMesh R = ReferenceMesh::build(test::grid(16));
  for (Index v = 0; v < R.num_vertices(); ++v) R.density[v] = 1.0 + 9.0 * R.positions[v].x;
  const ComponentBudget budget = partition_budget(R, 2000);
  check_counts(R, budget, false);
  const auto counts = triangle_sample_counts(R, budget);
  std::size_t left = 0, right = 0;
  for (Index f = 0; f < R.num_faces(); ++f) (R.corner(f, 0).x < 0.5 ? left : right) += counts[f];
  EXPECT_GT(double(right), 2.0 * double(left));
}

TEST(TriangleSampleCounts, InterleavedComponentsCarryTheirOwnError) {
  // Interleave the faces of two components: residuals must not leak between them.
  TriangleMesh a = test::grid(6);
  TriangleMesh b = test::grid(6);
  for (Vec3& p : b.positions) p = 0.3 * p + Vec3{3, 0, 0};
  const TriangleMesh both = shapes::concatenate(a, b);
  TriangleMesh mixed = both;
  mixed.faces.clear();
  for (std::size_t i = 0; i < a.faces.size(); ++i) {
    mixed.faces.push_back(both.faces[i]);
    mixed.faces.push_back(both.faces[a.faces.size() + i]);
  }
  const ReferenceMesh R = ReferenceMesh::build(mixed);
  for (std::size_t S : {10u, 101u, 997u}) check_counts(R, partition_budget(R, S), true);
}

TEST(TriangleSampleCounts, ZeroAreaFacesGetNothing) {
  TriangleMesh m = test::grid(4);
  // A zero-area triangle glued to the boundary edge (0, 1): its third vertex is the edge midpoint.
  m.positions.push_back(0.5 * (m.positions[0] + m.positions[1]));
  m.faces.push_back({0, static_cast<Index>(m.positions.size() - 1), 1});
  const ReferenceMesh R = ReferenceMesh::build(m);
  ASSERT_EQ(R.face_areas.back(), 0.0);
  const auto counts = triangle_sample_counts(R, partition_budget(R, 1000));
  EXPECT_EQ(counts.back(), 0u);
  EXPECT_EQ(std::accumulate(counts.begin(), counts.end(), 0u), 1000u);
}

TEST(UniformBarycentric, RangeSumAndMean) {
  Rng rng(7);
  constexpr int N = 1'000'000;
  double mean[3] = {0, 0, 0};
  for (int i = 0; i < N; ++i) {
    const auto b = uniform_barycentric(rng);
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(b[static_cast<std::size_t>(k)], 0.0);
      ASSERT_LE(b[static_cast<std::size_t>(k)], 1.0);
      mean[k] += b[static_cast<std::size_t>(k)];
    }
    ASSERT_LE(std::abs(b[0] + b[1] + b[2] - 1.0), 1e-15);
  }
  // sd of each coordinate is 1/sqrt(18); 5 standard errors.
  const double tolerance = 5.0 / std::sqrt(18.0 * N);
  for (double m : mean) EXPECT_NEAR(m / N, 1.0 / 3.0, tolerance);
}

TEST(UniformBarycentric, ChiSquareOnA4x4SubTriangleGrid) {
  // The triangle split into 16 congruent sub-triangles (4 per side): cell of (4b0, 4b1, 4b2) by
  // the floors (i, j) and whether the floors sum to 3 (upright) or 2 (inverted).
  Rng rng(12345);
  constexpr int N = 160'000;
  std::vector<int> histogram(32, 0);
  for (int n = 0; n < N; ++n) {
    const auto b = uniform_barycentric(rng);
    const int i = std::min(3, static_cast<int>(4.0 * b[0]));
    const int j = std::min(3, static_cast<int>(4.0 * b[1]));
    const int k = std::min(3, static_cast<int>(4.0 * b[2]));
    const int upright = (i + j + k == 3) ? 1 : 0;
    ++histogram[static_cast<std::size_t>(16 * upright + 4 * i + j)];
  }
  int cells = 0;
  double chi2 = 0.0;
  const double expected = N / 16.0;
  for (int h : histogram) {
    if (h == 0) continue;
    ++cells;
    chi2 += (h - expected) * (h - expected) / expected;
  }
  EXPECT_EQ(cells, 16);
  EXPECT_LT(chi2, 37.7);  // 15 degrees of freedom, p = 0.001
}

TEST(LinearDensityBarycentric, MeanAndChiSquareAgainstMass) {
  const std::array<double, 3> d{1.0, 4.0, 0.5};
  const double sum_d = d[0] + d[1] + d[2];
  Rng rng(31);
  constexpr int N = 400'000;
  double mean[3] = {0, 0, 0};
  std::vector<int> histogram(32, 0);
  for (int n = 0; n < N; ++n) {
    const auto b = linear_density_barycentric(rng, d);
    ASSERT_EQ(b[0] + b[1] + b[2], 1.0);
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(b[static_cast<std::size_t>(k)], 0.0);
      mean[k] += b[static_cast<std::size_t>(k)];
    }
    const int i = std::min(3, static_cast<int>(4.0 * b[0]));
    const int j = std::min(3, static_cast<int>(4.0 * b[1]));
    const int k = std::min(3, static_cast<int>(4.0 * b[2]));
    ++histogram[static_cast<std::size_t>(16 * ((i + j + k == 3) ? 1 : 0) + 4 * i + j)];
  }
  // E[b_i] = (d_i + Σd) / (4Σd) (ALGORITHM.md §6.3); sd of b_i < 1/4.
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(mean[k] / N, (d[k] + sum_d) / (4.0 * sum_d), 5.0 * 0.25 / std::sqrt(double(N)));
  // Expected share of a sub-triangle: its area (1/16) times the density at its centroid over
  // the mean density (exact for a linear density).
  double chi2 = 0.0;
  for (int upright = 0; upright < 2; ++upright)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        const int k = (upright ? 3 : 2) - i - j;
        if (k < 0) continue;
        const double shift = upright ? 1.0 / 3.0 : 2.0 / 3.0;
        const double density = (d[0] * (i + shift) + d[1] * (j + shift) + d[2] * (k + shift)) / 4.0;
        const double expected = N / 16.0 * density / (sum_d / 3.0);
        const double h = histogram[static_cast<std::size_t>(16 * upright + 4 * i + j)];
        chi2 += (h - expected) * (h - expected) / expected;
      }
  EXPECT_LT(chi2, 37.7);  // 15 degrees of freedom, p = 0.001

  // Equal densities reduce to the uniform distribution's mean.
  double m0 = 0.0;
  for (int n = 0; n < 100'000; ++n) m0 += linear_density_barycentric(rng, {2.0, 2.0, 2.0})[0];
  EXPECT_NEAR(m0 / 100'000, 1.0 / 3.0, 5.0 / std::sqrt(18.0 * 100'000));
}

}  // namespace
}  // namespace isoremesh
