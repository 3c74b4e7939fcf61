// The patch relocator (ALGORITHM.md §10.1): the mean value parametrisation puts the boundary on
// the unit circle and keeps every triangle positively oriented; patches are disks cut at feature
// edges; on a plane the relocated point approximates the exact target Σ β_k p_k (the method is not
// exact there, ALGORITHM.md §10 tests); barriers stop moves; the cache is used and bounded; and
// Lloyd relaxation with patch relocation keeps I0 and fixed vertices and improves the mesh.
#include "relax/relocate_patch.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <thread>

#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"
#include "relax/lloyd.h"
#include "relax/mean_value_parametrization.h"
#include "relax/relocate_trace.h"
#include "relax_test_meshes.h"

namespace isoremesh {
namespace {

using relaxation::make_relocator;
using relaxation::Patch;
using relaxation::PatchBuilder;
using relaxation::PatchOptions;
using relaxation::PatchStatus;
using relaxation::RelocationRequest;
using relaxation::RelocationStatus;
using relaxation::Vec2;

double signed_area(Vec2 a, Vec2 b, Vec2 c) { return 0.5 * relaxation::cross(b - a, c - a); }

// The boundary loop of a disk mesh, in the faces' orientation.
std::vector<Index> boundary_loop(const TriangleMesh& m) {
  std::map<std::pair<Index, Index>, int> count;
  for (const Triangle& t : m.faces)
    for (int i = 0; i < 3; ++i)
      count[{t[static_cast<std::size_t>(i)], t[static_cast<std::size_t>((i + 1) % 3)]}]++;
  std::map<Index, Index> next;
  for (const auto& [e, c] : count)
    if (!count.contains({e.second, e.first})) next[e.first] = e.second;
  std::vector<Index> loop;
  if (next.empty()) return loop;
  const Index first = next.begin()->first;
  for (Index v = first; loop.empty() || v != first; v = next[v]) loop.push_back(v);
  return loop;
}

// A spherical cap (z >= z0 of an icosphere): a curved disk.
TriangleMesh spherical_cap(int subdivisions, double z0) {
  const TriangleMesh s = shapes::icosphere(subdivisions, 1.0);
  TriangleMesh cap;
  std::vector<Index> remap(s.positions.size(), kInvalidIndex);
  for (const Triangle& t : s.faces) {
    if (s.positions[t[0]].z < z0 || s.positions[t[1]].z < z0 || s.positions[t[2]].z < z0) continue;
    Triangle u{};
    for (int i = 0; i < 3; ++i) {
      Index& r = remap[t[static_cast<std::size_t>(i)]];
      if (r == kInvalidIndex) {
        r = static_cast<Index>(cap.positions.size());
        cap.positions.push_back(s.positions[t[static_cast<std::size_t>(i)]]);
      }
      u[static_cast<std::size_t>(i)] = r;
    }
    cap.faces.push_back(u);
  }
  return cap;
}

void expect_valid_parametrization(const TriangleMesh& m) {
  const std::vector<Index> loop = boundary_loop(m);
  ASSERT_GE(loop.size(), 3U);
  std::vector<Vec2> uv;
  const auto status = relaxation::mean_value_parametrization(m.positions, m.faces, loop, uv);
  ASSERT_EQ(status, relaxation::ParametrizationStatus::ok);
  ASSERT_EQ(uv.size(), m.positions.size());
  std::set<Index> on_boundary(loop.begin(), loop.end());
  for (Index v : loop) EXPECT_NEAR(relaxation::norm(uv[v]), 1.0, 1e-14);
  // Chord-length spacing: the angle between consecutive boundary points is 2π·chord/perimeter.
  double perimeter = 0.0;
  for (std::size_t k = 0; k < loop.size(); ++k)
    perimeter += distance(m.positions[loop[k]], m.positions[loop[(k + 1) % loop.size()]]);
  for (std::size_t k = 0; k + 1 < loop.size(); ++k) {
    const Vec2 a = uv[loop[k]], b = uv[loop[k + 1]];
    const double angle = std::atan2(relaxation::cross(a, b), relaxation::dot(a, b));
    EXPECT_NEAR(angle,
                2 * std::numbers::pi * distance(m.positions[loop[k]], m.positions[loop[k + 1]]) / perimeter,
                1e-12);
  }
  for (std::size_t v = 0; v < uv.size(); ++v) {
    if (!on_boundary.contains(static_cast<Index>(v))) {
      EXPECT_LT(relaxation::norm(uv[v]), 1.0);
    }
  }
  double area = 0.0;
  for (const Triangle& t : m.faces) {
    const double a = signed_area(uv[t[0]], uv[t[1]], uv[t[2]]);
    EXPECT_GT(a, 0.0);
    area += a;
  }
  // The triangles tile the inscribed boundary polygon.
  double polygon = 0.0;
  for (std::size_t k = 0; k < loop.size(); ++k)
    polygon += 0.5 * relaxation::cross(uv[loop[k]], uv[loop[(k + 1) % loop.size()]]);
  EXPECT_NEAR(area, polygon, 1e-12);
}

TEST(MeanValueParametrization, BoundaryOnTheUnitCircleAndTrianglesPositive) {
  Rng rng(4);
  expect_valid_parametrization(test::grid_plane(10, 0.3, rng, true));
  expect_valid_parametrization(test::placed(test::grid_plane(7, 0.35, rng, true), test::Placement{}));
  expect_valid_parametrization(spherical_cap(3, 0.2));
  // Skinny but valid triangles: a 30:1 stretched grid.
  TriangleMesh stretched = test::grid_plane(12, 0.2, rng, true);
  for (Vec3& p : stretched.positions) p.x *= 30.0;
  expect_valid_parametrization(stretched);
}

TEST(MeanValueParametrization, ReproducesLinearFunctionsInTheInterior) {
  // MVC reproduces linear functions: with the boundary placed by a linear map the interior
  // follows exactly, which our solver must show on an arbitrary planar triangulation. Here the
  // boundary is a circle already: a regular polygon with one centre vertex maps the centre to 0.
  TriangleMesh fan;
  const int n = 9;
  fan.positions.push_back({0.0, 0.0, 0.0});
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    fan.positions.push_back({2.0 * std::cos(a), 2.0 * std::sin(a), 0.0});
  }
  for (int k = 0; k < n; ++k)
    fan.faces.push_back({0, static_cast<Index>(1 + k), static_cast<Index>(1 + (k + 1) % n)});
  std::vector<Vec2> uv;
  std::vector<Index> loop;
  for (int k = 0; k < n; ++k) loop.push_back(static_cast<Index>(1 + k));
  ASSERT_EQ(relaxation::mean_value_parametrization(fan.positions, fan.faces, loop, uv),
            relaxation::ParametrizationStatus::ok);
  EXPECT_NEAR(uv[0].x, 0.0, 1e-14);
  EXPECT_NEAR(uv[0].y, 0.0, 1e-14);
  // Move the centre: it is then the MVC combination of the boundary images, off the origin.
  fan.positions[0] = {0.5, 0.3, 0.0};
  ASSERT_EQ(relaxation::mean_value_parametrization(fan.positions, fan.faces, loop, uv),
            relaxation::ParametrizationStatus::ok);
  EXPECT_GT(uv[0].x, 0.1);
  EXPECT_GT(uv[0].y, 0.05);
}

TEST(MeanValueParametrization, HalfAngleTangentIsStable) {
  for (double a : {1e-9, 1e-4, 0.3, 1.0, 2.0, 3.0, 3.14}) {
    const Vec3 u{1.0, 0.0, 0.0};
    const Vec3 v{std::cos(a) * 2.5, std::sin(a) * 2.5, 0.0};
    EXPECT_NEAR(relaxation::tan_half_angle(u, v) / std::tan(a / 2), 1.0, 1e-9) << a;
  }
  EXPECT_TRUE(std::isinf(relaxation::tan_half_angle({1, 0, 0}, {-2, 0, 0})));
  EXPECT_TRUE(std::isnan(relaxation::tan_half_angle({0, 0, 0}, {1, 0, 0})));
  // A zero-length edge is reported, not solved.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  std::vector<Vec2> uv;
  EXPECT_EQ(relaxation::mean_value_parametrization(m.positions, m.faces, std::vector<Index>{0, 1, 2, 3}, uv),
            relaxation::ParametrizationStatus::degenerate);
}

// ---------------------------------------------------------------------------------------------

// A random evolving triangle (v, a, b) of size s around (x, y) on the placed plane.
// beta moves at most `step` of the way to the other corners (Lloyd steps are small).
RelocationRequest planar_request(const ReferenceMesh& r, const test::Placement& place, Rng& rng, double x,
                                 double y, double s, double step = 1.0) {
  RelocationRequest q;
  const double turn = 2 * std::numbers::pi * rng.uniform();
  const Vec2 d1{std::cos(turn), std::sin(turn)}, d2{std::cos(turn + 1.1), std::sin(turn + 1.1)};
  const Vec3 pts[3] = {place({x, y, 0}), place({x + s * d1.x, y + s * d1.y, 0}),
                       place({x + s * d2.x, y + s * d2.y, 0})};
  for (std::size_t i = 0; i < 3; ++i) {
    q.refs[i] = test::locate(r, pts[i]);
    q.positions[i] = r.point(q.refs[i]);
  }
  double b1 = rng.uniform(), b2 = rng.uniform();
  if (b1 + b2 > 1.0) {
    b1 = 1.0 - b1;
    b2 = 1.0 - b2;
  }
  b1 *= step;
  b2 *= step;
  q.beta = {1.0 - b1 - b2, b1, b2};
  q.planar_length = distance(
      q.beta[0] * q.positions[0] + q.beta[1] * q.positions[1] + q.beta[2] * q.positions[2], q.positions[0]);
  return q;
}

Vec3 exact_target(const RelocationRequest& q) {
  return q.beta[0] * q.positions[0] + q.beta[1] * q.positions[1] + q.beta[2] * q.positions[2];
}

// On a plane the patch method is first-order accurate, not exact: the chord-length boundary map is
// not affine, so Σβ u(r) pulled back differs from Σβ p by a small fraction of the step (measured:
// about 0.3% on average and below 4% at worst with the default reuse radius, independent of the step
// length; ALGORITHM.md's "e.g. 1e-3 × edge" is only reached by patches far wider than the target).
TEST(PatchRelocator, PlanarTargetIsCloseToTheExactTranslation) {
  Rng rng(6);
  const test::Placement place;
  const int n = 24;
  const ReferenceMesh r = ReferenceMesh::build(test::placed(test::grid_plane(n, 0.25, rng, true), place));
  const double h = 1.0 / n;
  for (double reuse : {0.5, 1.0}) {
    PatchOptions options;
    options.reuse_radius = reuse;
    const auto relocator = relaxation::make_patch_relocator(r, options);
    double worst = 0.0, sum = 0.0, worst_h = 0.0;
    const int count = 600;
    for (int k = 0; k < count; ++k) {
      // Evolving triangles one to two reference edges wide, well inside the square.
      const double step = k % 2 ? 1.0 : 0.2;
      const auto q = planar_request(r, place, rng, 0.25 + 0.5 * rng.uniform(), 0.25 + 0.5 * rng.uniform(),
                                    h * (1.0 + rng.uniform()), step);
      const auto moved = relocator->relocate(q);
      ASSERT_EQ(moved.status, RelocationStatus::moved);
      EXPECT_FALSE(moved.hit_barrier);
      const double error = distance(r.point(moved.point), exact_target(q));
      const double relative = error / distance(exact_target(q), q.positions[0]);
      worst = std::max(worst, relative);
      worst_h = std::max(worst_h, error / h);
      sum += relative;
    }
    const auto s = relocator->stats();
    EXPECT_GT(s.cache_hits, 5 * s.cache_misses);
    EXPECT_EQ(s.cache_hits + s.cache_misses, static_cast<std::size_t>(count));
    EXPECT_EQ(s.patch_failures, 0U);
    if (reuse == 0.5) {
      EXPECT_LT(sum / count, 0.01) << "mean error relative to the step";
      EXPECT_LT(worst, 0.06) << "worst error relative to the step";
      EXPECT_LT(worst_h, 0.04) << "worst error relative to the reference edge";
    } else {
      // Reusing patches right up to their rim is measurably worse: the reason for the radius.
      EXPECT_GT(worst, 0.06);
    }
  }
}

TEST(PatchRelocator, ZeroDisplacementReturnsTheStart) {
  Rng rng(8);
  const ReferenceMesh r = ReferenceMesh::build(test::grid_plane(12, 0.3, rng, true));
  const auto relocator = make_relocator(RelocationMethod::patch, r);
  for (int k = 0; k < 50; ++k) {
    auto q =
        planar_request(r, test::Placement{}, rng, 0.3 + 0.4 * rng.uniform(), 0.3 + 0.4 * rng.uniform(), 0.1);
    // planar_request places the triangle by the placement; use the unplaced plane here.
    for (std::size_t i = 0; i < 3; ++i) {
      q.refs[i] = test::locate(r, {0.3 + 0.4 * rng.uniform(), 0.3 + 0.4 * rng.uniform(), 0.0});
      q.positions[i] = r.point(q.refs[i]);
    }
    q.beta = {1.0, 0.0, 0.0};
    q.planar_length = 0.0;
    const auto moved = relocator->relocate(q);
    ASSERT_EQ(moved.status, RelocationStatus::moved);
    EXPECT_EQ(moved.point.face, q.refs[0].face);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(moved.point.bary[i], q.refs[0].bary[i], 1e-14);
    EXPECT_LT(distance(r.point(moved.point), q.positions[0]), 1e-14);
  }
}

// Builds the patch for a request directly.
PatchBuilder::Result build_for(const PatchBuilder& builder, const ReferenceMesh& r,
                               const RelocationRequest& q) {
  const auto a1 = relaxation::surface_point_aliases(r, q.refs[1]);
  const auto a2 = relaxation::surface_point_aliases(r, q.refs[2]);
  const std::array<std::span<const SurfacePoint>, 2> targets{a1, a2};
  return builder.build(q.refs[0].face, targets);
}

void expect_disk_patch(const Patch& p, const ReferenceMesh& r) {
  ASSERT_EQ(p.uv.size(), p.vertices.size());
  ASSERT_EQ(p.corners.size(), p.reference_faces().size());
  for (Index v : p.boundary) EXPECT_NEAR(relaxation::norm(p.uv[v]), 1.0, 1e-14);
  std::size_t boundary_edges = 0;
  for (Index t = 0; t < p.num_faces(); ++t) {
    const auto& c = p.corners[t];
    EXPECT_GT(signed_area(p.uv[c[0]], p.uv[c[1]], p.uv[c[2]]), 0.0);
    for (int i = 0; i < 3; ++i) {
      // Local corners are the reference face's corners, in order.
      EXPECT_EQ(p.vertices[c[static_cast<std::size_t>(i)]],
                r.faces[p.reference_faces()[t]][static_cast<std::size_t>(i)]);
      const Index a = p.across[t][static_cast<std::size_t>(i)];
      if (a == Patch::kBarrier || a == Patch::kRim) {
        ++boundary_edges;
        EXPECT_EQ(a == Patch::kBarrier, r.is_feature_edge(face_edge(p.reference_faces()[t], i)));
      } else {
        EXPECT_EQ(p.across[face_of(a)][static_cast<std::size_t>(edge_of(a))], face_edge(t, i));  // symmetric
      }
    }
  }
  EXPECT_EQ(boundary_edges, p.boundary.size());  // one boundary loop
  // V − E + F = 1.
  const auto f = static_cast<long>(p.num_faces()), v = static_cast<long>(p.vertices.size());
  const long e = (3 * f + static_cast<long>(boundary_edges)) / 2;
  EXPECT_EQ(v - e + f, 1);
  EXPECT_GT(p.memory_bytes(), p.num_faces() * 40U);
}

TEST(PatchBuilder, PatchesAreParametrisedDisksOnOpenAndClosedSurfaces) {
  Rng rng(9);
  const ReferenceMesh plane = ReferenceMesh::build(test::grid_plane(16, 0.3, rng, true));
  const ReferenceMesh sphere = ReferenceMesh::build(shapes::icosphere(3, 1.0));
  for (const ReferenceMesh* r : {&plane, &sphere}) {
    const PatchBuilder builder(*r, PatchOptions{});
    for (int k = 0; k < 20; ++k) {
      RelocationRequest q;
      const Index v = static_cast<Index>(rng.below(r->num_vertices()));
      // v's surface point and two neighbours a couple of rings away.
      q.refs[0] = SurfacePoint{r->vertex_face[v], {0.6, 0.2, 0.2}};
      Index f = q.refs[0].face;
      for (std::size_t i = 1; i < 3; ++i) {
        for (int hop = 0; hop < 3; ++hop) {
          const Index a = r->across[face_edge(f, static_cast<int>(rng.below(3)))];
          if (a != kInvalidIndex) f = face_of(a);
        }
        q.refs[i] = SurfacePoint{f, {0.2, 0.3, 0.5}};
      }
      const auto built = build_for(builder, *r, q);
      ASSERT_EQ(built.status, PatchStatus::ok);
      const Patch& p = *built.patch;
      for (const auto& ref : q.refs) EXPECT_TRUE(p.covers(ref.face));
      expect_disk_patch(p, *r);
      // Not the whole closed surface.
      EXPECT_LE(p.num_faces(), r->num_faces() / 2 + 1);
    }
  }
}

// A feature line of R splitting the square at x = 0.5, or a slit from y = 0.3 to 0.7.
ReferenceMesh plane_with_feature(int n, bool slit) {
  Rng rng(1);
  ReferenceMesh r = ReferenceMesh::build(test::grid_plane(n, 0.0, rng, true));
  auto on_line = [slit](const Vec3& p) {
    return std::abs(p.x - 0.5) < 1e-12 && (!slit || (p.y > 0.29 && p.y < 0.71));
  };
  for (Index f = 0; f < r.num_faces(); ++f) {
    for (int i = 0; i < 3; ++i) {
      if (on_line(r.corner(f, i)) && on_line(r.corner(f, (i + 1) % 3))) r.feature[face_edge(f, i)] = 1;
    }
  }
  return r;
}

double centroid_x(const ReferenceMesh& r, Index f) {
  return (r.corner(f, 0).x + r.corner(f, 1).x + r.corner(f, 2).x) / 3;
}

PatchOptions cut_options() {
  PatchOptions o;
  o.cut_at_features = true;
  return o;
}

TEST(PatchBuilder, PatchIsCutAtFeatureEdges) {
  const ReferenceMesh r = plane_with_feature(20, false);
  const PatchBuilder builder(r, cut_options());
  RelocationRequest q;
  q.refs[0] = test::locate(r, {0.45, 0.5, 0});
  q.refs[1] = test::locate(r, {0.40, 0.55, 0});
  q.refs[2] = test::locate(r, {0.48, 0.42, 0});
  const auto built = build_for(builder, r, q);
  ASSERT_EQ(built.status, PatchStatus::ok);
  expect_disk_patch(*built.patch, r);
  std::size_t barrier_edges = 0;
  for (Index t = 0; t < built.patch->num_faces(); ++t) {
    EXPECT_LT(centroid_x(r, built.patch->reference_faces()[t]), 0.5) << "the patch crossed the feature line";
    for (Index a : built.patch->across[t]) barrier_edges += a == Patch::kBarrier ? 1 : 0;
  }
  EXPECT_GE(barrier_edges, 4U);
  // A target face on the other side cannot be reached.
  q.refs[2] = test::locate(r, {0.53, 0.5, 0});
  EXPECT_EQ(build_for(builder, r, q).status, PatchStatus::unreachable);
}

TEST(PatchBuilder, FeatureSlitIsOpenedOntoTheBoundary) {
  // Around the end of a feature line the patch reaches both sides; the slit's vertices get one
  // local vertex per side, and the patch is still a disk with the slit on its boundary circle.
  const ReferenceMesh r = plane_with_feature(20, true);
  const PatchBuilder builder(r, cut_options());
  RelocationRequest q;
  q.refs[0] = test::locate(r, {0.47, 0.74, 0});
  q.refs[1] = test::locate(r, {0.53, 0.74, 0});
  q.refs[2] = test::locate(r, {0.5, 0.78, 0});
  const auto built = build_for(builder, r, q);
  ASSERT_EQ(built.status, PatchStatus::ok);
  const Patch& p = *built.patch;
  expect_disk_patch(p, r);
  const std::set<Index> distinct(p.vertices.begin(), p.vertices.end());
  EXPECT_GT(p.vertices.size(), distinct.size());
  bool left = false, right = false;
  for (Index f : p.reference_faces()) (centroid_x(r, f) < 0.5 ? left : right) = true;
  EXPECT_TRUE(left && right);
}

TEST(PatchBuilder, FeatureEdgesInsideAnUncutPatchAreMarked) {
  const ReferenceMesh r = plane_with_feature(20, false);
  const PatchBuilder builder(r, PatchOptions{});
  RelocationRequest q;
  q.refs[0] = test::locate(r, {0.47, 0.5, 0});
  q.refs[1] = test::locate(r, {0.53, 0.53, 0});
  q.refs[2] = test::locate(r, {0.5, 0.45, 0});
  const auto built = build_for(builder, r, q);
  ASSERT_EQ(built.status, PatchStatus::ok);
  const Patch& p = *built.patch;
  expect_disk_patch(p, r);
  EXPECT_TRUE(p.interior_features);
  std::size_t marked = 0;
  for (Index t = 0; t < p.num_faces(); ++t) {
    for (int i = 0; i < 3; ++i) {
      const bool feature = r.is_feature_edge(face_edge(p.reference_faces()[t], i)) &&
                           !r.is_boundary_edge(face_edge(p.reference_faces()[t], i));
      EXPECT_EQ((p.feature_edges[t] >> i) & 1U, feature ? 1U : 0U);
      marked += feature ? 1 : 0;
    }
  }
  EXPECT_GE(marked, 8U);
}

// Moves may reach a feature line of R but never cross it. Uncut patches (the default) contain the
// line and stop the straight parameter-space segment at it, like the tracer; cut patches have it
// on their boundary circle, where the convex domain keeps u* on the near side, and a neighbour
// across the line cannot be reached, which blocks the move.
TEST(PatchRelocator, FeatureEdgesAreBarriers) {
  const ReferenceMesh r = plane_with_feature(20, false);
  for (bool cut : {false, true}) {
    PatchOptions options;
    options.cut_at_features = cut;
    const auto relocator = relaxation::make_patch_relocator(r, options);
    Rng rng(12);
    double worst = 0.0;
    for (int k = 0; k < 100; ++k) {
      RelocationRequest q;
      const double y = 0.3 + 0.4 * rng.uniform();
      q.refs[0] = test::locate(r, {0.5 - 0.01 - 0.03 * rng.uniform(), y, 0});
      q.refs[1] = test::locate(r, {0.5, y + 0.05, 0});  // on the feature line: either side's face
      q.refs[2] = test::locate(r, {0.5, y - 0.05 * rng.uniform(), 0});
      for (std::size_t i = 0; i < 3; ++i) q.positions[i] = r.point(q.refs[i]);
      q.beta = {0.1 * rng.uniform(), 0.5, 0.0};
      q.beta[2] = 1.0 - q.beta[0] - q.beta[1];
      const auto moved = relocator->relocate(q);
      ASSERT_EQ(moved.status, RelocationStatus::moved);
      const Vec3 p = r.point(moved.point);
      EXPECT_LE(p.x, 0.5) << "crossed the feature line";
      EXPECT_LT(centroid_x(r, moved.point.face), 0.5);
      if (moved.hit_barrier) {
        EXPECT_GT(p.x, 0.5 - 1e-6);
      } else {
        worst = std::max(worst, distance(p, exact_target(q)) / distance(exact_target(q), q.positions[0]));
      }
    }
    // Cut patches put the line on the boundary circle, where the mean value map is most
    // distorted: much less accurate next to features.
    EXPECT_LT(worst, cut ? 0.6 : 0.1) << (cut ? "cut" : "uncut");
    // A neighbour's surface point across the line and a target beyond it.
    RelocationRequest q;
    q.refs[0] = test::locate(r, {0.47, 0.5, 0});
    q.refs[1] = test::locate(r, {0.56, 0.52, 0});
    q.refs[2] = test::locate(r, {0.49, 0.45, 0});
    for (std::size_t i = 0; i < 3; ++i) q.positions[i] = r.point(q.refs[i]);
    q.beta = {0.2, 0.6, 0.2};
    const auto stopped = relocator->relocate(q);
    EXPECT_TRUE(stopped.hit_barrier);
    if (cut) {
      EXPECT_EQ(stopped.status, RelocationStatus::blocked);
      EXPECT_EQ(stopped.point.face, q.refs[0].face);
    } else {
      ASSERT_EQ(stopped.status, RelocationStatus::moved);
      const Vec3 p = r.point(stopped.point);
      EXPECT_LT(p.x, 0.5);
      EXPECT_GT(p.x, 0.5 - 1e-6);
    }
  }
}

TEST(PatchLocation, OutsideTheDomainStopsAtBarriersAndReportsTheRim) {
  // A patch cut at the feature line; targets beyond its boundary circle (only reachable with
  // extrapolating weights) stop at a barrier edge or are reported as beyond the rim.
  const ReferenceMesh r = plane_with_feature(20, false);
  const PatchBuilder builder(r, cut_options());
  RelocationRequest q;
  q.refs[0] = test::locate(r, {0.46, 0.5, 0});
  q.refs[1] = test::locate(r, {0.42, 0.53, 0});
  q.refs[2] = test::locate(r, {0.44, 0.45, 0});
  const auto built = build_for(builder, r, q);
  ASSERT_EQ(built.status, PatchStatus::ok);
  const Patch& p = *built.patch;
  const Index t0 = p.local_face(q.refs[0].face);
  const Vec2 u0 = p.parameter_point(t0, q.refs[0].bary);
  int barrier = 0, rim = 0;
  for (Index b = 0; b < p.boundary.size(); ++b) {
    const Vec2 beyond = 1.5 * p.uv[p.boundary[b]];
    const auto at = relaxation::locate_in_patch(p, t0, q.refs[0].bary, beyond, b);
    ASSERT_TRUE(at.kind == relaxation::PatchLocation::Kind::barrier ||
                at.kind == relaxation::PatchLocation::Kind::outside);
    if (at.kind == relaxation::PatchLocation::Kind::barrier) {
      ++barrier;
      const Vec3 x = r.point(SurfacePoint{p.reference_faces()[at.face], at.bary});
      EXPECT_NEAR(x.x, 0.5, 1e-6);  // stopped at the feature line, just inside
      EXPECT_LT(x.x, 0.5);
      EXPECT_TRUE(at.moved);
    } else {
      ++rim;
    }
  }
  EXPECT_GT(barrier, 0);
  EXPECT_GT(rim, 0);
  // Inside: the walk finds the face, from any start.
  for (Index t = 0; t < p.num_faces(); t += 7) {
    const auto at = relaxation::locate_in_patch(p, t, {1.0 / 3, 1.0 / 3, 1.0 / 3}, u0, t);
    ASSERT_EQ(at.kind, relaxation::PatchLocation::Kind::inside);
    const Vec3 x = r.point(SurfacePoint{p.reference_faces()[at.face], at.bary});
    EXPECT_LT(distance(x, r.point(q.refs[0])), 1e-12);
  }
}

TEST(PatchRelocator, AgreesWithTracingOnASphere) {
  // Curved, closed: both relocators are first-order accurate realisations of the same move.
  const ReferenceMesh r = ReferenceMesh::build(shapes::icosphere(4, 1.0));
  const auto patch = make_relocator(RelocationMethod::patch, r);
  const auto trace = make_relocator(RelocationMethod::trace, r);
  Rng rng(14);
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    RelocationRequest q;
    q.refs[0] = SurfacePoint{static_cast<Index>(rng.below(r.num_faces())), {0.5, 0.3, 0.2}};
    const Vec3 n = r.face_normals[q.refs[0].face];
    const Vec3 p0 = r.point(q.refs[0]);
    const Vec3 t1 = normalized(cross(n, Vec3{0.3, 0.7, 0.1}));
    const Vec3 t2 = cross(n, t1);
    const double s = 0.04 + 0.04 * rng.uniform();  // about one to two reference edges
    const double a = 2 * std::numbers::pi * rng.uniform();
    for (std::size_t i = 1; i < 3; ++i) {
      const double b = a + (i == 1 ? 0.0 : 1.1);
      const auto traced = relaxation::trace_straightest(r, q.refs[0], std::cos(b) * t1 + std::sin(b) * t2, s);
      q.refs[i] = traced.end;
    }
    for (std::size_t i = 0; i < 3; ++i) q.positions[i] = r.point(q.refs[i]);
    q.beta = {0.7, 0.15 * rng.uniform(), 0.15 * rng.uniform()};
    q.beta[0] = 1.0 - q.beta[1] - q.beta[2];
    q.planar_length =
        distance(q.beta[0] * q.positions[0] + q.beta[1] * q.positions[1] + q.beta[2] * q.positions[2], p0);
    const auto a1 = patch->relocate(q), a2 = trace->relocate(q);
    ASSERT_EQ(a1.status, RelocationStatus::moved);
    ASSERT_EQ(a2.status, RelocationStatus::moved);
    worst = std::max(worst, distance(r.point(a1.point), r.point(a2.point)) / q.planar_length);
  }
  EXPECT_LT(worst, 0.1);
}

TEST(PatchRelocator, CacheStaysBoundedAndResultsStayAccurate) {
  Rng rng(15);
  const test::Placement place;
  const int n = 32;
  const ReferenceMesh r = ReferenceMesh::build(test::placed(test::grid_plane(n, 0.25, rng, true), place));
  PatchOptions options;
  options.cache_bytes = 48 * 1024;  // a few patches
  const auto relocator = relaxation::make_patch_relocator(r, options);
  const double h = 1.0 / n;
  std::size_t largest = 0;
  for (int k = 0; k < 1500; ++k) {
    const auto q =
        planar_request(r, place, rng, 0.2 + 0.6 * rng.uniform(), 0.2 + 0.6 * rng.uniform(), 1.5 * h, 0.3);
    const auto moved = relocator->relocate(q);
    ASSERT_EQ(moved.status, RelocationStatus::moved);
    EXPECT_LT(distance(r.point(moved.point), exact_target(q)),
              0.1 * distance(exact_target(q), q.positions[0]) + 1e-15);
    const auto s = relocator->stats();
    largest = std::max(largest, s.cache_bytes);
    ASSERT_LE(s.cache_bytes, options.cache_bytes + 40 * 1024) << "limit plus one patch";
  }
  const auto s = relocator->stats();
  EXPECT_GT(s.cache_evictions, 10U);
  EXPECT_LE(s.cache_peak_bytes, options.cache_bytes + 40 * 1024);
  EXPECT_EQ(s.cache_peak_bytes, std::max(largest, s.cache_peak_bytes));
  EXPECT_GT(s.cache_hits, 0U);
}

// Relocations issued vertex by vertex, as in a Lloyd pass: v's first fan triangle, a small step.
std::size_t misses_for_order(const ReferenceMesh& r, const EvolvingMesh& e, std::size_t cache_bytes) {
  PatchOptions options;
  options.cache_bytes = cache_bytes;
  const auto relocator = relaxation::make_patch_relocator(r, options);
  for (int pass = 0; pass < 3; ++pass) {
    for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
      if (e.mesh.is_boundary_vertex(v)) continue;
      const Index h = e.mesh.halfedge(v);
      const Index a = e.mesh.to_vertex(h), b = e.mesh.to_vertex(e.mesh.next(h));
      RelocationRequest q;
      q.refs = {e.refs[v], e.refs[a], e.refs[b]};
      q.positions = {e.positions[v], e.positions[a], e.positions[b]};
      q.beta = {0.9, 0.05, 0.05};
      (void)relocator->relocate(q);
    }
  }
  return relocator->stats().cache_misses;
}

TEST(PatchRelocator, FirstAppearanceOrderMakesTheCacheHit) {
  // Under memory pressure, spatially coherent processing (the paper's first-appearance order
  // after Tipsify) misses far less than a random order.
  Rng rng(16);
  const TriangleMesh sphere = shapes::icosphere(4, 1.0);
  const ReferenceMesh r = ReferenceMesh::build(sphere);
  EvolvingMesh coherent = test::evolving_copy(sphere, r);
  coherent.permute_vertices(locality_vertex_order(coherent.mesh.triangles(), coherent.mesh.vertices_size()));
  EvolvingMesh shuffled = test::evolving_copy(sphere, r);
  std::vector<Index> order(shuffled.mesh.vertices_size());
  std::iota(order.begin(), order.end(), Index{0});
  for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng.below(i + 1)]);
  shuffled.permute_vertices(order);
  const std::size_t budget = 256 * 1024;
  const std::size_t m_coherent = misses_for_order(r, coherent, budget);
  const std::size_t m_shuffled = misses_for_order(r, shuffled, budget);
  EXPECT_LT(3 * m_coherent, m_shuffled) << m_coherent << " vs " << m_shuffled;
}

TEST(PatchRelocator, ConcurrentRelocationsAreConsistent) {
  Rng seed_rng(17);
  const test::Placement place;
  const int n = 32;
  const ReferenceMesh r =
      ReferenceMesh::build(test::placed(test::grid_plane(n, 0.25, seed_rng, true), place));
  PatchOptions options;
  options.cache_bytes = 128 * 1024;  // evictions while others read
  const auto relocator = relaxation::make_patch_relocator(r, options);
  const double h = 1.0 / n;
  constexpr int kThreads = 4;
  std::vector<int> bad(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      Rng rng(static_cast<std::uint64_t>(200 + t));
      double x = 0.5, y = 0.5;
      for (int k = 0; k < 400; ++k) {
        // A random walk, so lookups hit and miss.
        x = std::clamp(x + 0.03 * (rng.uniform() - 0.5), 0.2, 0.8);
        y = std::clamp(y + 0.03 * (rng.uniform() - 0.5), 0.2, 0.8);
        const auto q = planar_request(r, place, rng, x, y, 1.5 * h, 0.3);
        const auto moved = relocator->relocate(q);
        // Which patch serves a request depends on the schedule; any of them is this accurate.
        const bool ok = moved.status == RelocationStatus::moved &&
                        distance(r.point(moved.point), exact_target(q)) <
                            0.1 * distance(exact_target(q), q.positions[0]) + 1e-15;
        bad[static_cast<std::size_t>(t)] += ok ? 0 : 1;
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int b : bad) EXPECT_EQ(b, 0);
  const auto s = relocator->stats();
  EXPECT_EQ(s.cache_hits + s.cache_misses, static_cast<std::size_t>(kThreads * 400));
  EXPECT_GT(s.cache_evictions, 0U);
}

// ---------------------------------------------------------------------------------------------
// Lloyd relaxation with patch relocation.

int inverted_faces(const EvolvingMesh& e, const ReferenceMesh& r) {
  int bad = 0;
  for (const Triangle& t : e.mesh.triangles()) {
    const Vec3 n = cross(e.positions[t[1]] - e.positions[t[0]], e.positions[t[2]] - e.positions[t[0]]);
    const Vec3 rn = r.face_normals[e.refs[t[0]].face] + r.face_normals[e.refs[t[1]].face] +
                    r.face_normals[e.refs[t[2]].face];
    bad += dot(n, rn) > 0.0 ? 0 : 1;
  }
  return bad;
}

// Random straightest-path moves of the interior vertices (kept only if no triangle inverts).
void jitter(EvolvingMesh& e, const ReferenceMesh& r, Rng& rng, double amplitude) {
  const HalfedgeMesh& m = e.mesh;
  for (Index v = 0; v < m.vertices_size(); ++v) {
    if (m.is_isolated(v) || m.is_boundary_vertex(v) || e.flags[v] != 0) continue;
    const Vec3 n = r.face_normals[e.refs[v].face];
    const Vec3 dir = cross(n, Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5});
    const auto t = relaxation::trace_straightest(r, e.refs[v], dir, amplitude * rng.uniform());
    if (t.stop != relaxation::TraceStop::completed) continue;
    const SurfacePoint old_ref = e.refs[v];
    e.refs[v] = t.end;
    e.positions[v] = r.point(t.end);
    if (inverted_faces(e, r) != 0) {
      e.refs[v] = old_ref;
      e.positions[v] = r.point(old_ref);
    }
  }
}

double mean_min_angle(const EvolvingMesh& e) {
  double sum = 0.0;
  const auto tris = e.mesh.triangles();
  for (const Triangle& t : tris) {
    double m = 180.0;
    for (int i = 0; i < 3; ++i) {
      const Vec3 a = e.positions[t[static_cast<std::size_t>(i)]];
      const Vec3 b = e.positions[t[static_cast<std::size_t>((i + 1) % 3)]];
      const Vec3 c = e.positions[t[static_cast<std::size_t>((i + 2) % 3)]];
      m = std::min(m, relaxation::angle_between(b - a, c - a) * 180.0 / std::numbers::pi);
    }
    sum += m;
  }
  return sum / static_cast<double>(tris.size());
}

bool same_point(const SurfacePoint& a, const SurfacePoint& b) {
  return a.face == b.face && std::memcmp(a.bary.data(), b.bary.data(), sizeof(a.bary)) == 0;
}

void expect_on_reference(const EvolvingMesh& e, const ReferenceMesh& r) {
  for (std::size_t v = 0; v < e.refs.size(); ++v) {
    const SurfacePoint& p = e.refs[v];
    ASSERT_LT(p.face, r.num_faces());
    for (double b : p.bary) ASSERT_GE(b, 0.0);
    ASSERT_NEAR(p.bary[0] + p.bary[1] + p.bary[2], 1.0, 1e-14);
    ASSERT_TRUE(e.positions[v] == r.point(p)) << "I0 violated at vertex " << v;
  }
}

TEST(RelaxWithPatches, PlaneKeepsFixedVerticesAndImproves) {
  Rng rng(21);
  const TriangleMesh plane = test::grid_plane(20, 0.3, rng, true);
  const ReferenceMesh r = ReferenceMesh::build(plane);
  EvolvingMesh e = test::evolving_copy(plane, r);
  for (Index v = 0; v < e.mesh.vertices_size(); v += 11) e.flags[v] = kVertexFeature;
  jitter(e, r, rng, 0.4 / 20);
  const EvolvingMesh start = e;
  const double before = mean_min_angle(e);
  RelaxOptions options;
  options.relocation = RelocationMethod::patch;
  options.iterations = 60;
  options.threads = 1;
  const RelaxStats stats = relax(e, r, options);
  EXPECT_GT(stats.moves, 60U * 200U);
  EXPECT_LT(stats.skipped, stats.moves / 20);
  expect_on_reference(e, r);
  EXPECT_EQ(inverted_faces(e, r), 0);
  int fixed = 0;
  for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
    if (e.flags[v] == 0 && !e.mesh.is_boundary_vertex(v)) continue;
    ++fixed;
    EXPECT_TRUE(same_point(e.refs[v], start.refs[v])) << "fixed vertex " << v << " moved";
  }
  EXPECT_GT(fixed, 100);
  for (const Vec3& p : e.positions) {
    EXPECT_EQ(p.z, 0.0);
    EXPECT_TRUE(p.x >= 0.0 && p.x <= 1.0 && p.y >= 0.0 && p.y <= 1.0);
  }
  EXPECT_GT(mean_min_angle(e), before + 5.0);
  EXPECT_GT(mean_min_angle(e), 45.0);
  // One thread is deterministic, even with the shared cache.
  EvolvingMesh again = start;
  relax(again, r, options);
  for (std::size_t v = 0; v < e.refs.size(); ++v) ASSERT_TRUE(same_point(e.refs[v], again.refs[v])) << v;
}

TEST(RelaxWithPatches, SphereStaysOnSurfaceAndImprovesTheSameForAnyThreadCount) {
  Rng rng(17);
  const TriangleMesh sphere = shapes::icosphere(4, 1.0);
  const ReferenceMesh r = ReferenceMesh::build(sphere);
  EvolvingMesh start = test::evolving_copy(sphere, r);
  jitter(start, r, rng, 0.05);
  const double before = mean_min_angle(start);
  std::vector<double> after;
  std::vector<EvolvingMesh> results;
  std::vector<RelaxStats> all_stats;
  for (int threads : {1, 2, 4}) {
    EvolvingMesh e = start;
    RelaxOptions options;
    options.relocation = RelocationMethod::patch;
    options.iterations = 40;
    options.threads = threads;
    const RelaxStats stats = relax(e, r, options);
    expect_on_reference(e, r);
    EXPECT_EQ(inverted_faces(e, r), 0);
    EXPECT_TRUE(e.mesh.check().empty());
    EXPECT_GT(stats.moves, 40U * 1000U);
    after.push_back(mean_min_angle(e));
    EXPECT_GT(after.back(), before + 5.0) << threads << " threads";
    for (const Vec3& p : e.positions) EXPECT_NEAR(norm(p), 1.0, 0.01);
    all_stats.push_back(stats);
    results.push_back(std::move(e));
  }
  // New patches are published between fixed waves of vertices, so every relocation sees the same
  // cache whatever the schedule: the results are bit-identical, and so are the cache counters.
  for (std::size_t k = 1; k < results.size(); ++k) {
    EXPECT_EQ(results[k].positions, results[0].positions) << k;
    EXPECT_EQ(results[k].mesh.triangles(), results[0].mesh.triangles()) << k;
    EXPECT_EQ(all_stats[k].relocation.cache_hits, all_stats[0].relocation.cache_hits) << k;
    EXPECT_EQ(all_stats[k].relocation.cache_misses, all_stats[0].relocation.cache_misses) << k;
  }
  // Reuse stays high: the waves' own patches serve their later vertices.
  EXPECT_GT(all_stats[0].relocation.cache_hits, 20 * all_stats[0].relocation.cache_misses);
}

}  // namespace
}  // namespace isoremesh
