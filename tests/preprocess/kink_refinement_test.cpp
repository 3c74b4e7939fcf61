// Kink refinement's pre-processing (RemeshOptions::kink_refinement) on a plate with a narrow
// spike: its boundary turns by 160° at the tip, a 20° wedge too narrow for a corner under the
// sector rule, so the tip stays a line vertex (a kink) of its backbone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "isoremesh/remesh.h"
#include "preprocess/feature_grading.h"
#include "preprocess/preprocess.h"

namespace isoremesh {
namespace {

constexpr double kHalfWidth = 0.1;  // of the spike's base on the plate's top edge

double spike_height() { return kHalfWidth / std::tan(10.0 * std::numbers::pi / 180.0); }
Vec3 spike_tip() { return {0.5, 1.0 + spike_height(), 0.0}; }

// The unit square (a 60 x 60 grid) with a spike of half-angle 10° on its top edge, rows of a
// triangular grid of 12 subdivisions whose base nodes are the square's.
TriangleMesh spiked_plate() {
  constexpr int g = 60, k = 12, base = 24;  // the spike's base spans grid columns 24..36
  TriangleMesh m;
  auto grid = [&](int i, int j) { return static_cast<Index>(j * (g + 1) + i); };
  for (int j = 0; j <= g; ++j)
    for (int i = 0; i <= g; ++i) m.positions.push_back({i / double(g), j / double(g), 0.0});
  for (int j = 0; j < g; ++j)
    for (int i = 0; i < g; ++i) {
      m.faces.push_back({grid(i, j), grid(i + 1, j), grid(i + 1, j + 1)});
      m.faces.push_back({grid(i, j), grid(i + 1, j + 1), grid(i, j + 1)});
    }
  std::vector<std::vector<Index>> rows(k + 1);
  for (int i = 0; i <= k; ++i) rows[0].push_back(grid(base + i, g));
  for (int j = 1; j <= k; ++j) {
    const double f = 1.0 - j / double(k);
    for (int i = 0; i <= k - j; ++i) {
      rows[static_cast<std::size_t>(j)].push_back(static_cast<Index>(m.positions.size()));
      const double x = k - j > 0 ? 0.5 - kHalfWidth * f + 2.0 * kHalfWidth * f * i / double(k - j) : 0.5;
      m.positions.push_back({x, 1.0 + spike_height() * j / double(k), 0.0});
    }
  }
  for (std::size_t j = 0; j < k; ++j)
    for (std::size_t i = 0; i + j < k; ++i) {
      m.faces.push_back({rows[j][i], rows[j][i + 1], rows[j + 1][i]});
      if (i + j + 1 < k) m.faces.push_back({rows[j][i + 1], rows[j + 1][i + 1], rows[j + 1][i]});
    }
  return m;
}

// Crease detection at 40° with the automatic tolerance's corner rule (remesh()'s settings).
PreprocessOptions kink_options() {
  PreprocessOptions options;
  options.features.angle_deg = 40.0;
  options.features.corner_angle_deg = kToleranceKinkAngleDeg;
  options.features.corner_min_sector_deg = kToleranceKinkMinSectorDeg;
  return options;
}

TEST(KinkWedges, OnlyTheTipFaceOfTheSpikeIsMarked) {
  const PreprocessOptions options = kink_options();
  const TriangleMesh plate = spiked_plate();
  ReferenceMesh r = preprocess(plate, options);
  EXPECT_EQ(mark_kink_wedges(r, kToleranceKinkAngleDeg), 1u);
  ASSERT_EQ(r.sample_free.size(), r.num_faces());
  for (Index f = 0; f < r.num_faces(); ++f) {
    if (!r.sample_free[f]) continue;
    const Triangle& t = r.faces[f];
    const bool at_tip =
        std::any_of(t.begin(), t.end(), [&](Index v) { return r.positions[v] == spike_tip(); });
    EXPECT_TRUE(at_tip) << "face " << f;
  }
}

// Kink sources: the tip's spacing is refined past the line cap (max_refinement), so that the
// chord across it meets the tolerance; without them the tip is left out (a kink).
TEST(KinkRefinement, TheTipIsRefinedPastTheLineCap) {
  const PreprocessOptions options = kink_options();
  const TriangleMesh plate = spiked_plate();
  auto tip_factor = [&](double kink_refinement, std::size_t& kink_sources) {
    ReferenceMesh r = preprocess(plate, options);
    FeatureGradingOptions grading;
    grading.target_vertices = 800;
    grading.tolerance = kDefaultFeatureTolerance * r.bbox_diagonal;
    grading.max_turn_deg = kToleranceKinkAngleDeg;
    grading.kink_max_refinement = kink_refinement;
    grading.kink_gradation = kKinkGradation;
    const FeatureGradingStats stats = grade_density_at_features(r, grading);
    kink_sources = stats.kink_sources;
    double factor = 0.0;
    for (Index v = 0; v < r.num_vertices(); ++v)
      if (r.positions[v] == spike_tip()) factor = r.density[v];
    return factor;
  };
  std::size_t sources_off = 0, sources_on = 0;
  const double off = tip_factor(0.0, sources_off);
  const double on = tip_factor(16.0, sources_on);
  EXPECT_EQ(sources_off, 0u);
  EXPECT_EQ(sources_on, 1u);
  const double line_cap = FeatureGradingOptions{}.max_refinement * FeatureGradingOptions{}.max_refinement;
  EXPECT_LE(off, line_cap * (1.0 + 1e-12));
  EXPECT_GT(on, 2.0 * line_cap);
  EXPECT_LE(on, 16.0 * 16.0 * (1.0 + 1e-12));
}

}  // namespace
}  // namespace isoremesh
