// Non-uniform triangle sampling (paper §4.2, ALGORITHM.md §6.3 tests): the inversion transform
// stays on the simplex with sum 1, reduces to the classic formula for equal densities, is
// monotone; E[b_i] = (d_i + Σd)/(4Σd); a χ² test on a 4×4 sub-triangle grid against the mass;
// both samplers plugged into the mutual tessellation; exact totals and the Tipsify-path error
// bound of the per-triangle counts with a density.
#include "resample/nonuniform_sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"
#include "resample/mutual_tessellation.h"
#include "resample/resample.h"
#include "resample/resample_test_support.h"
#include "resample/triangle_sampling.h"

namespace isoremesh {
namespace {

const std::vector<std::array<double, 3>> kDensities = {
    {1.0, 4.0, 0.5},  {1.0, 1.0, 3.0},  {5.0, 1.0, 1.0},
    {1e-6, 1.0, 1.0}, {1.0, 1e-6, 1e6}, {2.0, 2.0, 2.0 + 1e-12},
};

TEST(InvertLinearDensity, OnTheSimplexWithSumOneForAnyUniforms) {
  Rng rng(5);
  std::vector<double> edge_values{0.0, 1e-300, 1e-17, 0.5, 1.0 - 0x1.0p-53, 1.0};
  for (const auto& d : kDensities) {
    for (int n = 0; n < 20'000; ++n) {
      const double xi1 = n < 36 ? edge_values[static_cast<std::size_t>(n % 6)] : rng.uniform();
      const double xi2 = n < 36 ? edge_values[static_cast<std::size_t>(n / 6)] : rng.uniform();
      const Barycentric b = invert_linear_density(xi1, xi2, d);
      for (double x : b) {
        ASSERT_GE(x, 0.0) << xi1 << " " << xi2;
        ASSERT_LE(x, 1.0) << xi1 << " " << xi2;
      }
      ASSERT_LT(std::abs(b[0] + b[1] + b[2] - 1.0), 1e-15) << xi1 << " " << xi2;
    }
  }
}

TEST(InvertLinearDensity, EqualDensitiesGiveTheClassicFormulaAndTheMapIsMonotone) {
  for (double xi1 : {0.0, 0.1, 0.25, 0.5, 0.9, 1.0}) {
    for (double xi2 : {0.0, 0.3, 1.0}) {
      const Barycentric b = invert_linear_density(xi1, xi2, {3.0, 3.0, 3.0});
      EXPECT_NEAR(b[0], 1.0 - std::sqrt(xi1), 1e-15);
      EXPECT_NEAR(b[1], std::sqrt(xi1) * xi2, 1e-15);
    }
  }
  // b1 falls as xi1 grows (U = 1 − b1 is the upper-tail quantile); b2 grows with xi2.
  for (const auto& d : kDensities) {
    double previous = 2.0;
    for (int i = 0; i <= 1000; ++i) {
      const double b1 = invert_linear_density(i / 1000.0, 0.5, d)[0];
      EXPECT_LE(b1, previous);
      previous = b1;
    }
    previous = -1.0;
    for (int i = 0; i <= 1000; ++i) {
      const double b2 = invert_linear_density(0.4, i / 1000.0, d)[1];
      EXPECT_GE(b2, previous);
      previous = b2;
    }
  }
  // The marginal quantile is exact: P(b1 >= x) = G(1−x)/Z at the returned point.
  for (const auto& d : kDensities) {
    const double s = 0.5 * (d[1] + d[2]), z = (d[0] + d[1] + d[2]) / 6.0;
    for (double xi1 : {0.01, 0.3, 0.77, 0.999}) {
      const double u = 1.0 - invert_linear_density(xi1, 0.5, d)[0];
      const double g = d[0] * u * u / 2.0 + (s - d[0]) * u * u * u / 3.0;
      EXPECT_NEAR(g / z, xi1, 1e-12);
    }
  }
}

// Mean and χ² over the 16 sub-triangles of the 4×4 subdivision, against the exact mass.
void check_distribution(const std::function<Barycentric(Rng&)>& draw, const std::array<double, 3>& d,
                        std::uint64_t seed) {
  const double sum_d = d[0] + d[1] + d[2];
  Rng rng(seed);
  constexpr int N = 400'000;
  double mean[3] = {0, 0, 0};
  std::vector<int> histogram(32, 0);
  for (int n = 0; n < N; ++n) {
    const Barycentric b = draw(rng);
    for (std::size_t k = 0; k < 3; ++k) mean[k] += b[k];
    const int i = std::min(3, static_cast<int>(4.0 * b[0]));
    const int j = std::min(3, static_cast<int>(4.0 * b[1]));
    const int k = std::min(3, static_cast<int>(4.0 * b[2]));
    ++histogram[static_cast<std::size_t>(16 * ((i + j + k == 3) ? 1 : 0) + 4 * i + j)];
  }
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(mean[k] / N, (d[k] + sum_d) / (4.0 * sum_d), 5.0 * 0.25 / std::sqrt(double(N)))
        << "d = " << d[0] << " " << d[1] << " " << d[2] << ", k = " << k;
  double chi2 = 0.0;
  int cells = 0;
  for (int upright = 0; upright < 2; ++upright)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        const int k = (upright ? 3 : 2) - i - j;
        if (k < 0) continue;
        ++cells;
        // Area 1/16 times the density at the sub-triangle's centroid over the mean density.
        const double shift = upright ? 1.0 / 3.0 : 2.0 / 3.0;
        const double density = (d[0] * (i + shift) + d[1] * (j + shift) + d[2] * (k + shift)) / 4.0;
        const double expected = N / 16.0 * density / (sum_d / 3.0);
        const double h = histogram[static_cast<std::size_t>(16 * upright + 4 * i + j)];
        if (expected < 5.0) continue;  // χ² needs populated cells
        chi2 += (h - expected) * (h - expected) / expected;
      }
  EXPECT_EQ(cells, 16);
  EXPECT_LT(chi2, 37.7) << "d = " << d[0] << " " << d[1] << " " << d[2];  // 15 dof, p = 0.001
}

TEST(InversionBarycentric, MeanAndChiSquareAgainstMass) {
  std::uint64_t seed = 100;
  for (const auto& d : kDensities)
    check_distribution([&d](Rng& rng) { return inversion_barycentric(rng, d); }, d, ++seed);
}

TEST(InversionBarycentric, AgreesWithCompositionInDistribution) {
  // Both exact methods pass the same test; the composition sampler is the alternative.
  std::uint64_t seed = 200;
  for (const auto& d : kDensities)
    check_distribution([&d](Rng& rng) { return linear_density_barycentric(rng, d); }, d, ++seed);
}

TEST(InversionBarycentric, DetectsAWrongDensity) {
  // The test above can fail: samples of one density do not pass for another.
  const std::array<double, 3> d{1.0, 4.0, 0.5};
  const std::array<double, 3> other{1.0, 3.0, 0.5};
  const double sum = 5.5;
  Rng rng(7);
  double mean1 = 0.0;
  constexpr int N = 400'000;
  for (int n = 0; n < N; ++n) mean1 += inversion_barycentric(rng, other)[1];
  EXPECT_GT(std::abs(mean1 / N - (d[1] + sum) / (4.0 * sum)), 5.0 * 0.25 / std::sqrt(double(N)));
}

// The surface samples of a mutual tessellation on a graded square follow the density, with
// either sampler, and their number is exactly the budget.
TEST(DensitySampler, MutualTessellationFollowsTheDensityWithExactTotals) {
  ReferenceMesh R = ReferenceMesh::build(test::grid(4));
  for (Index v = 0; v < R.num_vertices(); ++v) R.density[v] = 1.0 + 9.0 * R.positions[v].x;
  for (NonuniformMethod method : {NonuniformMethod::inversion, NonuniformMethod::composition}) {
    for (std::size_t S : {3u, 37u, 5000u}) {
      const ComponentBudget budget = partition_budget(R, S);
      MutualTessellationOptions options;
      options.seed = 3;
      options.sampler = density_sampler(R, method);
      const MutualTessellation t = build_mutual_tessellation(R, budget, {}, options);
      ASSERT_EQ(t.new_points.size(), S);
      if (S < 5000) continue;
      // Mean x of a density 1 + 9x on the unit square: ∫x(1+9x) / ∫(1+9x) = (1/2 + 3)/(1 + 9/2).
      double mean_x = 0.0;
      for (const SurfacePoint& p : t.new_points) mean_x += R.point(p).x / static_cast<double>(S);
      EXPECT_NEAR(mean_x, 3.5 / 5.5, 0.01);
    }
  }
}

// Per-triangle counts with a density along the Tipsify path of pre-processing: the totals are
// exact and the carried error keeps every run of consecutive faces within one sample of its
// expected count S·D_run/D.
TEST(TriangleSampleCounts, DensityMassAlongTheTipsifyPath) {
  ReferenceMesh R = preprocess(shapes::icosphere(3));
  for (Index v = 0; v < R.num_vertices(); ++v) R.density[v] = 0.1 + std::pow(1.0 + R.positions[v].z, 3.0);
  for (std::size_t S : {10u, 999u, 25'000u}) {
    const ComponentBudget budget = partition_budget(R, S);
    const std::vector<std::uint32_t> counts = triangle_sample_counts(R, budget);
    double mass = 0.0;
    for (Index f = 0; f < R.num_faces(); ++f) mass += face_mass(R, f);
    std::vector<double> expected_prefix(1, 0.0), got_prefix(1, 0.0);
    for (Index f = 0; f < R.num_faces(); ++f) {
      expected_prefix.push_back(expected_prefix.back() + static_cast<double>(S) * face_mass(R, f) / mass);
      got_prefix.push_back(got_prefix.back() + counts[f]);
    }
    EXPECT_EQ(got_prefix.back(), static_cast<double>(S));
    for (std::size_t i = 0; i < expected_prefix.size(); ++i)
      EXPECT_LE(std::abs(got_prefix[i] - expected_prefix[i]), 0.5 + 1e-9);
    // Dense caps get more: the z > 0.5 faces hold far more samples per area than z < -0.5.
    double top = 0.0, bottom = 0.0, top_area = 0.0, bottom_area = 0.0;
    for (Index f = 0; f < R.num_faces(); ++f) {
      const double z = (R.corner(f, 0).z + R.corner(f, 1).z + R.corner(f, 2).z) / 3.0;
      if (z > 0.5) {
        top += counts[f];
        top_area += R.face_areas[f];
      } else if (z < -0.5) {
        bottom += counts[f];
        bottom_area += R.face_areas[f];
      }
    }
    if (S == 25'000u) {
      EXPECT_GT(top / top_area, 20.0 * bottom / bottom_area);
    }
  }
}

// The resampling stage with a density: the exact budget, with and without features, and with
// the inversion sampler plugged in through ResampleOptions.
TEST(DensitySampler, ResampleKeepsTheExactBudget) {
  for (double features : {-1.0, 40.0}) {
    PreprocessOptions pre;
    pre.features.angle_deg = features;
    ReferenceMesh R = preprocess(shapes::cube(6), pre);
    for (Index v = 0; v < R.num_vertices(); ++v)
      R.density[v] = 0.2 + std::exp(-4.0 * squared_norm(R.positions[v] - Vec3{1, 1, 1}));
    for (std::size_t S : {300u, 1234u}) {
      ResampleOptions options;
      options.target_vertices = S;
      options.sampler = density_sampler(R);
      const EvolvingMesh e = resample(R, options);
      EXPECT_EQ(e.mesh.num_vertices(), S) << features;
      EXPECT_EQ(e.mesh.check(), "");
    }
  }
}

}  // namespace
}  // namespace isoremesh
