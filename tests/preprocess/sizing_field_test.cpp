// Graded sizing fields (src/preprocess/sizing_field.h): the Dijkstra gives min over the sources of
// (size + gradation · path length) and stops growing at h_max; the density raise follows the field
// below the budget spacing, capped.
#include "preprocess/sizing_field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace isoremesh {
namespace {

// A strip of unit squares along x, two triangles each: vertices (i, 0) are 0..n, (i, 1) n+1..2n+1.
ReferenceMesh strip(int n) {
  TriangleMesh m;
  for (int row = 0; row < 2; ++row)
    for (int i = 0; i <= n; ++i)
      m.positions.push_back({static_cast<double>(i), static_cast<double>(row), 0.0});
  const auto top = static_cast<Index>(n + 1);
  for (Index i = 0; i < static_cast<Index>(n); ++i) {
    m.faces.push_back({i, i + 1, top + i + 1});
    m.faces.push_back({i, top + i + 1, top + i});
  }
  return ReferenceMesh::build(m);
}

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(SizingField, NeighboursListEveryEdgeOfEveryFace) {
  const ReferenceMesh r = strip(3);
  const sizing::VertexNeighbours nb = sizing::vertex_neighbours(r);
  ASSERT_EQ(nb.offset.size(), r.num_vertices() + 1u);
  for (Index f = 0; f < r.num_faces(); ++f)
    for (std::size_t i = 0; i < 3; ++i) {
      const Index u = r.faces[f][i], w = r.faces[f][(i + 1) % 3];
      bool found = false;
      for (Index k = nb.offset[u]; k < nb.offset[u + 1]; ++k) found = found || nb.neighbour[k] == w;
      EXPECT_TRUE(found) << u << " " << w;
    }
}

TEST(SizingField, PropagationIsTheGradedDistanceAndStopsAtTheBudgetSpacing) {
  const ReferenceMesh r = strip(20);
  const sizing::VertexNeighbours nb = sizing::vertex_neighbours(r);
  std::vector<double> size(r.num_vertices(), kInf);
  size[0] = 0.5;   // a fine source at the left end
  size[20] = 2.0;  // a coarser one at the right end
  const double g = 0.25, h_max = 3.0;
  sizing::propagate(r, nb, g, h_max, size);
  for (Index i = 0; i <= 20; ++i) {
    const double from_left = 0.5 + g * i, from_right = 2.0 + g * (20 - i);
    const double expected = std::min(from_left, from_right);
    if (expected < h_max) {
      EXPECT_NEAR(size[i], expected, 1e-12) << i;  // along the bottom row: straight paths
    }
  }
  // Beyond h_max the field does not grow: the middle of the strip stays without a size.
  EXPECT_EQ(size[12], kInf);
  // A Lipschitz bound along every edge reached.
  for (Index u = 0; u < r.num_vertices(); ++u)
    for (Index k = nb.offset[u]; k < nb.offset[u + 1]; ++k) {
      const Index w = nb.neighbour[k];
      if (size[u] < h_max && size[w] < kInf) {
        EXPECT_LE(size[w], size[u] + g * distance(r.positions[u], r.positions[w]) + 1e-12);
      }
    }
}

TEST(SizingField, RaiseFollowsTheFieldBelowTheBudgetSpacingWithACap) {
  const ReferenceMesh r = strip(4);
  const std::vector<double> base(r.num_vertices(), 1.0);
  const double mass = sizing::density_mass(r, base);
  EXPECT_NEAR(mass, 4.0, 1e-12);  // area 4 at density 1
  const double n = 10.0, h = sizing::spacing(mass, n, 1.0);
  EXPECT_NEAR(h, std::sqrt(0.8 / std::sqrt(3.0)), 1e-12);
  std::vector<double> size(r.num_vertices(), kInf);
  size[0] = 0.5 * h;  // factor 4
  size[1] = 0.1 * h;  // factor 100, capped at 9
  size[2] = 2.0 * h;  // above the budget spacing: unchanged
  const sizing::Raise raise = sizing::raise_density(base, size, mass, n, 9.0);
  EXPECT_NEAR(raise.density[0], 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(raise.density[1], 9.0);
  EXPECT_DOUBLE_EQ(raise.density[2], 1.0);
  EXPECT_DOUBLE_EQ(raise.density[3], 1.0);
  EXPECT_EQ(raise.raised, 2u);
  EXPECT_DOUBLE_EQ(raise.max_factor, 9.0);
}

}  // namespace
}  // namespace isoremesh
