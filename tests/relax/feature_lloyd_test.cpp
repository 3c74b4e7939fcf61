// Feature vertices relaxed along the skeleton (relax/feature_lloyd.h): they stay exactly on an
// input feature edge, keep their order along the backbone, corners never move, and the 1D Lloyd
// step equalises the spacing (uniform density) or follows √d (adaptive density).
#include "relax/feature_lloyd.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <vector>

#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"
#include "relax/lloyd.h"
#include "relax_test_meshes.h"
#include "resample/resample.h"

namespace isoremesh {
namespace {

using relaxation::FeatureRelaxation;
using relaxation::FeatureRelaxer;

bool same_point(const SurfacePoint& a, const SurfacePoint& b) {
  return a.face == b.face && std::memcmp(a.bary.data(), b.bary.data(), sizeof(a.bary)) == 0;
}

// True if p lies on a feature edge of R: inside one (one zero coordinate, the edge tagged) or
// on a vertex of the skeleton.
bool on_skeleton(const ReferenceMesh& r, const SurfacePoint& p) {
  int zeros = 0, zero = -1, nonzero = -1;
  for (int i = 0; i < 3; ++i) {
    if (p.bary[static_cast<std::size_t>(i)] == 0.0) {
      ++zeros;
      zero = i;
    } else {
      nonzero = i;
    }
  }
  if (zeros == 1) return r.is_feature_edge(face_edge(p.face, (zero + 1) % 3));
  if (zeros != 2) return false;
  const Index x = r.faces[p.face][static_cast<std::size_t>(nonzero)];
  for (const Backbone& b : r.skeleton.backbones)
    if (std::find(b.vertices.begin(), b.vertices.end(), x) != b.vertices.end()) return true;
  return false;
}

struct Case {
  const char* name;
  TriangleMesh mesh;
  std::size_t vertices;
};

class FeatureModes : public testing::TestWithParam<FeatureRelaxation> {};

INSTANTIATE_TEST_SUITE_P(FeatureLloyd, FeatureModes,
                         testing::Values(FeatureRelaxation::line, FeatureRelaxation::surface),
                         [](const auto& param_info) {
                           return param_info.param == FeatureRelaxation::line ? "line" : "surface";
                         });

// Creases (cube: open backbones between corners; capped cylinder: closed loops) and boundaries
// (open cylinder): after relaxation every feature vertex is still on a feature edge of R, the
// corners are bitwise where they were, no vertex passed a neighbour along its backbone, and
// surface points and positions agree (I0).
TEST_P(FeatureModes, FeatureVerticesStayOnTheirLinesInOrder) {
  std::vector<Case> cases;
  cases.push_back({"cube", shapes::cube(8), 800});
  cases.push_back({"capped cylinder", shapes::capped_cylinder(0.5, 2.0, 48, 24), 900});
  cases.push_back({"open cylinder", shapes::open_cylinder(0.5, 2.0, 48, 24), 700});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    PreprocessOptions pre;
    pre.features.angle_deg = 40.0;
    const ReferenceMesh r = preprocess(c.mesh, pre);
    ResampleOptions ro;
    ro.target_vertices = c.vertices;
    EvolvingMesh e = resample(r, ro);
    const FeatureRelaxer before(e, r, GetParam());
    ASSERT_GT(before.movable(), 20U);
    std::vector<SurfacePoint> corner_refs;
    for (Index v = 0; v < e.refs.size(); ++v)
      if (e.has(v, kVertexCorner)) corner_refs.push_back(e.refs[v]);

    RelaxOptions options;
    options.iterations = 30;
    options.threads = 1;
    options.feature_relaxation = GetParam();
    const RelaxStats stats = relax(e, r, options);
    EXPECT_EQ(stats.feature_movable, before.movable());
    // (Uniform samples are already a 1D CVT: the line step may have nothing to do.)
    if (GetParam() == FeatureRelaxation::surface) {
      EXPECT_GT(stats.feature_moves, 0U);
    }

    std::size_t corners = 0;
    for (Index v = 0; v < e.refs.size(); ++v) {
      if (e.mesh.is_deleted_vertex(v) || e.mesh.is_isolated(v)) continue;
      ASSERT_TRUE(e.positions[v] == r.point(e.refs[v])) << "I0 violated at vertex " << v;
      if (e.has(v, kVertexCorner)) {
        EXPECT_TRUE(same_point(e.refs[v], corner_refs[corners++])) << "corner moved";
      }
      if (e.has(v, kVertexFeature)) {
        EXPECT_TRUE(on_skeleton(r, e.refs[v])) << "feature vertex " << v << " left its line";
      }
    }
    // A vertex is movable only strictly between its two neighbours along the backbone, so the
    // same count afterwards means no vertex passed another.
    const FeatureRelaxer after(e, r, GetParam());
    EXPECT_EQ(after.movable(), before.movable());
  }
}

// A unit square with a feature line x = 0.5 (user edges), its samples moved off equal spacing:
// the 1D Lloyd step spaces them evenly again with uniform density, and by 1/√d with density d.
struct LineSetup {
  ReferenceMesh r;
  EvolvingMesh e;
  std::vector<Index> line;  // E vertices on x = 0.5, by increasing y
};

LineSetup line_setup(int n, bool graded_density) {
  Rng rng(5);
  const TriangleMesh plane = test::grid_plane(n, 0.0, rng, true);
  PreprocessOptions pre;
  for (const Triangle& t : plane.faces)
    for (int i = 0; i < 3; ++i) {
      const Index a = t[static_cast<std::size_t>(i)], b = t[static_cast<std::size_t>((i + 1) % 3)];
      if (a < b && plane.positions[a].x == 0.5 && plane.positions[b].x == 0.5)
        pre.features.user_edges.push_back({a, b});
    }
  LineSetup s;
  s.r = preprocess(plane, pre);
  if (graded_density)
    for (Index v = 0; v < s.r.num_vertices(); ++v)
      s.r.density[v] = std::pow(1.0 + 3.0 * s.r.positions[v].y, 2.0);
  TriangleMesh copy;
  copy.positions = s.r.positions;
  copy.faces = s.r.faces;
  s.e = test::evolving_copy(copy, s.r);
  HalfedgeMesh& m = s.e.mesh;
  for (Index v = 0; v < m.vertices_size(); ++v) {
    bool any = false;
    m.for_each_outgoing(v, [&](Index h) {
      const Index w = m.to_vertex(h);
      const bool feature = (s.r.positions[v].x == 0.5 && s.r.positions[w].x == 0.5) || m.is_boundary_edge(h);
      if (feature) m.set_feature_edge(h, true);
      any = any || feature;
    });
    if (any) s.e.flags[v] = kVertexFeature;
  }
  for (Index c : s.r.skeleton.corners) s.e.flags[c] = kVertexFeature | kVertexCorner;
  for (Index v = 0; v < m.vertices_size(); ++v)
    if (s.r.positions[v].x == 0.5) s.line.push_back(v);
  std::sort(s.line.begin(), s.line.end(),
            [&](Index a, Index b) { return s.r.positions[a].y < s.r.positions[b].y; });
  // Move the interior line vertices by up to 30% of the spacing (order kept).
  // The new surface point lies exactly on the line edge it falls in (one zero coordinate).
  for (std::size_t k = 1; k + 1 < s.line.size(); ++k) {
    const double shift = 0.3 * (2.0 * rng.uniform() - 1.0);
    const Index a = s.line[shift < 0.0 ? k - 1 : k], b = s.line[shift < 0.0 ? k : k + 1];
    const double t = shift < 0.0 ? 1.0 + shift : shift;  // from a towards b
    for (Index f = 0; f < s.r.num_faces(); ++f) {
      const Triangle& tri = s.r.faces[f];
      const auto ia = std::find(tri.begin(), tri.end(), a), ib = std::find(tri.begin(), tri.end(), b);
      if (ia == tri.end() || ib == tri.end()) continue;
      SurfacePoint p;
      p.face = f;
      p.bary = {0.0, 0.0, 0.0};
      p.bary[static_cast<std::size_t>(ia - tri.begin())] = 1.0 - t;
      p.bary[static_cast<std::size_t>(ib - tri.begin())] = t;
      s.e.refs[s.line[k]] = p;
      s.e.positions[s.line[k]] = s.r.point(p);
      break;
    }
  }
  return s;
}

std::vector<double> gaps(const LineSetup& s) {
  std::vector<double> g;
  for (std::size_t k = 0; k + 1 < s.line.size(); ++k)
    g.push_back(s.e.positions[s.line[k + 1]].y - s.e.positions[s.line[k]].y);
  return g;
}

TEST(FeatureLloyd, LineStepEqualisesSpacingWithUniformDensity) {
  const int n = 20;
  LineSetup s = line_setup(n, false);
  const auto g0 = gaps(s);
  const double spread0 = *std::max_element(g0.begin(), g0.end()) - *std::min_element(g0.begin(), g0.end());
  ASSERT_GT(spread0, 0.2 / n);
  RelaxOptions options;
  options.iterations = 60;
  options.threads = 1;
  options.feature_relaxation = FeatureRelaxation::line;
  const RelaxStats stats = relax(s.e, s.r, options);
  // The line's inner vertices and the boundary's, except the two corners where the line ends.
  EXPECT_EQ(stats.feature_movable, (s.line.size() - 2) + (4 * n - 2));
  for (Index v : s.line) EXPECT_EQ(s.e.positions[v].x, 0.5);
  const auto g = gaps(s);
  for (double x : g) EXPECT_NEAR(x, 1.0 / n, 0.01 / n);
}

TEST(FeatureLloyd, LineStepReachesTheWeightedOneDimensionalCvt) {
  const int n = 24;
  LineSetup s = line_setup(n, true);
  RelaxOptions options;
  options.iterations = 600;
  options.threads = 1;
  options.feature_relaxation = FeatureRelaxation::line;
  relax(s.e, s.r, options);
  // The density along the line: (1 + 3y)² at the grid vertices, linear in between; the 1D
  // weight is d^(3e/4) = d^1.5 for e = 2. At a 1D CVT each vertex is the weighted centroid of
  // the arc between the midpoints to its neighbours (integrated here by a fine midpoint rule).
  auto d = [n](double y) {
    const double j = std::clamp(std::floor(y * n), 0.0, n - 1.0);
    const double t = y * n - j;
    return (1.0 - t) * std::pow(1.0 + 3.0 * j / n, 2.0) + t * std::pow(1.0 + 3.0 * (j + 1.0) / n, 2.0);
  };
  std::vector<double> y;
  for (Index v : s.line) y.push_back(s.e.positions[v].y);
  for (std::size_t k = 1; k + 1 < y.size(); ++k) {
    const double lo = 0.5 * (y[k - 1] + y[k]), hi = 0.5 * (y[k] + y[k + 1]);
    double mass = 0.0, moment = 0.0;
    const int steps = 4000;
    for (int i = 0; i < steps; ++i) {
      const double x = lo + (hi - lo) * (i + 0.5) / steps;
      const double w = std::pow(d(x), 1.5);
      mass += w;
      moment += w * x;
    }
    EXPECT_NEAR(moment / mass, y[k], 1e-3 / n) << "line vertex " << k << " is not at its cell's centroid";
  }
  // And the spacing follows 1/√d = 1/(1 + 3y) overall: the first gap is about 4x the last.
  const double first = y[1] - y[0], last = y[y.size() - 1] - y[y.size() - 2];
  EXPECT_NEAR(first / last,
              (1.0 + 3.0 * 0.5 * (y[y.size() - 1] + y[y.size() - 2])) / (1.0 + 3.0 * 0.5 * (y[0] + y[1])),
              0.6);
}

TEST(FeatureLloyd, FrozenMovesNothing) {
  LineSetup s = line_setup(12, false);
  const auto refs = s.e.refs;
  const FeatureRelaxer frozen(s.e, s.r, FeatureRelaxation::frozen);
  EXPECT_EQ(frozen.movable(), 0U);
  RelaxOptions options;
  options.iterations = 10;
  options.threads = 1;
  const RelaxStats stats = relax(s.e, s.r, options);
  EXPECT_EQ(stats.feature_moves, 0U);
  for (Index v : s.line) EXPECT_TRUE(same_point(s.e.refs[v], refs[v]));
}

}  // namespace
}  // namespace isoremesh
