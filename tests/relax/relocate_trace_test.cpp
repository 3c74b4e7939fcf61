// Straightest-path tracer (ALGORITHM.md §10.2): exact translation on planes however they are
// triangulated, reversibility, axial and circumferential paths on a faceted cylinder, unfolding
// over a cube crease, and barriers at feature and boundary edges.
#include "relax/relocate_trace.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "isoremesh/shapes.h"
#include "relax_test_meshes.h"

namespace isoremesh {
namespace {

using relaxation::trace_straightest;
using relaxation::TraceStop;

SurfacePoint random_point(const ReferenceMesh& r, Rng& rng) {
  SurfacePoint p;
  p.face = static_cast<Index>(rng.below(r.num_faces()));
  double a = rng.uniform(), b = rng.uniform();
  if (a + b > 1.0) {
    a = 1.0 - a;
    b = 1.0 - b;
  }
  p.bary = {1.0 - a - b, a, b};
  return p;
}

struct PlaneCase {
  const char* name;
  TriangleMesh mesh;  // in the z = 0 plane, inside [0,1]²
};

std::vector<PlaneCase> plane_cases() {
  Rng rng(7);
  std::vector<PlaneCase> cases;
  cases.push_back({"regular grid", test::grid_plane(12, 0.0, rng, false)});
  cases.push_back({"jittered, random diagonals", test::grid_plane(15, 0.4, rng, true)});
  cases.push_back({"skinny needles and fan", shapes::skinny_plane(64, 1.0)});
  cases.push_back({"anisotropic grid", [] {
                     Rng local(3);
                     TriangleMesh m = test::grid_plane(40, 0.3, local, true);
                     for (Vec3& p : m.positions) p.y *= 0.02;  // cells 50:1
                     return m;
                   }()});
  return cases;
}

// Tracing on a plane is Euclidean translation, for random starts and displacements that stay
// inside the square, in a generic 3D placement of the plane.
TEST(TraceStraightest, PlanarTraceIsTranslation) {
  const test::Placement place;
  for (const PlaneCase& c : plane_cases()) {
    const ReferenceMesh r = ReferenceMesh::build(test::placed(c.mesh, place));
    double ymax = 0.0;
    for (const Vec3& p : c.mesh.positions) ymax = std::max(ymax, p.y);
    Rng rng(11);
    int tested = 0, total_steps = 0;
    for (int k = 0; k < 4000 && tested < 400; ++k) {
      const SurfacePoint s = random_point(r, rng);
      const double angle = 2.0 * std::numbers::pi * rng.uniform();
      const double len = 0.5 * rng.uniform();
      const double dx = len * std::cos(angle), dy = len * std::sin(angle) * ymax;
      // The start's plane coordinates, to keep the end inside the square with a margin.
      const Vec3 q = r.point(s) - place.origin;
      const double x = dot(q, place.u) + dx, y = dot(q, place.v) + dy;
      if (x < 1e-3 || x > 1.0 - 1e-3 || y < 1e-3 * ymax || y > ymax * (1.0 - 1e-3)) continue;
      const Vec3 d = place.vector(dx, dy);
      const auto t = trace_straightest(r, s, d, norm(d));
      ASSERT_EQ(t.stop, TraceStop::completed) << c.name;
      const Vec3 expected = r.point(s) + d;
      EXPECT_LT(distance(r.point(t.end), expected), 1e-12) << c.name << " start face " << s.face;
      EXPECT_NEAR(t.traced_length, norm(d), 1e-12 * norm(d) + 1e-15);
      ++tested;
      total_steps += t.steps;
    }
    EXPECT_EQ(tested, 400) << c.name;
    EXPECT_GT(total_steps, 400) << c.name << ": the traces should cross edges";
  }
}

// Starting exactly on a vertex (refs of E == R) or passing exactly through vertices along grid
// lines and diagonals is still exact translation on a plane.
TEST(TraceStraightest, PlanarVertexStartsAndPassages) {
  Rng rng(5);
  const TriangleMesh grid = test::grid_plane(10, 0.0, rng, false);
  const test::Placement place;
  const ReferenceMesh r = ReferenceMesh::build(test::placed(grid, place));
  // From every interior vertex, in 16 directions (axis-aligned and diagonal ones run along
  // edges and through vertices).
  for (Index v = 0; v < r.num_vertices(); ++v) {
    const Vec3 p = grid.positions[v];
    if (p.x < 0.25 || p.x > 0.75 || p.y < 0.25 || p.y > 0.75) continue;
    for (int k = 0; k < 16; ++k) {
      const double a = 2.0 * std::numbers::pi * k / 16.0;
      const Vec3 d = place.vector(0.2 * std::cos(a), 0.2 * std::sin(a));
      const SurfacePoint s = r.vertex_point(v);
      const auto t = trace_straightest(r, s, d, norm(d));
      ASSERT_EQ(t.stop, TraceStop::completed);
      EXPECT_LT(distance(r.point(t.end), r.point(s) + d), 1e-12) << "vertex " << v << " direction " << k;
    }
  }
  // From the midpoint of a horizontal edge, along the grid line through several vertices.
  const SurfacePoint mid = test::locate(r, place({0.15, 0.3, 0.0}));
  const Vec3 d = place.vector(0.6, 0.0);
  const auto t = trace_straightest(r, mid, d, norm(d));
  ASSERT_EQ(t.stop, TraceStop::completed);
  EXPECT_LT(distance(r.point(t.end), r.point(mid) + d), 1e-12);
  EXPECT_GE(t.steps, 6);
}

TEST(TraceStraightest, ZeroDisplacementReturnsStart) {
  Rng rng(2);
  const ReferenceMesh r = ReferenceMesh::build(test::grid_plane(6, 0.3, rng, true));
  for (int k = 0; k < 50; ++k) {
    const SurfacePoint s = random_point(r, rng);
    for (const auto& t : {trace_straightest(r, s, Vec3{0.3, 0.1, 0.0}, 0.0),
                          trace_straightest(r, s, Vec3{0.0, 0.0, 0.0}, 0.2),
                          trace_straightest(r, s, Vec3{0.0, 0.0, 1.0}, 0.2)}) {
      EXPECT_EQ(t.stop, TraceStop::completed);
      EXPECT_EQ(t.end.face, s.face);
      EXPECT_LT(distance(r.point(t.end), r.point(s)), 1e-14);
    }
  }
}

// +d then −d (reversed end direction) returns to the start: on a plane by translation, on a
// curved mesh because edge unfolding is an isometry that the reverse walk undoes.
TEST(TraceStraightest, ForwardThenBackReturnsToStart) {
  Rng rng(9);
  const ReferenceMesh plane = ReferenceMesh::build(test::placed(test::grid_plane(15, 0.4, rng, true), {}));
  const ReferenceMesh sphere = ReferenceMesh::build(shapes::icosphere(3, 1.0));
  for (const ReferenceMesh* r : {&plane, &sphere}) {
    int tested = 0;
    for (int k = 0; k < 300; ++k) {
      const SurfacePoint s = random_point(*r, rng);
      const Vec3 n = r->face_normals[s.face];
      const Vec3 a =
          normalized(cross(n, Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5}));
      const double len = 0.3 * rng.uniform();
      const auto fwd = trace_straightest(*r, s, a, len);
      if (fwd.stop != TraceStop::completed) continue;  // the plane's boundary
      const auto back = trace_straightest(*r, fwd.end, -fwd.end_direction, len);
      ASSERT_EQ(back.stop, TraceStop::completed);
      EXPECT_LT(distance(r->point(back.end), r->point(s)), 1e-11) << "k=" << k << " steps " << fwd.steps;
      ++tested;
    }
    EXPECT_GT(tested, 150);
  }
}

// On the faceted cylinder every quad strip is planar: an axial move keeps x and y, and a move
// perpendicular to the axis keeps z while walking the polygon's perimeter.
TEST(TraceStraightest, CylinderAxialAndCircumferential) {
  const double radius = 1.0, height = 4.0;
  const int segments = 24;
  const ReferenceMesh r = ReferenceMesh::build(shapes::open_cylinder(radius, height, segments, 16));
  Rng rng(4);
  for (int k = 0; k < 200; ++k) {
    const SurfacePoint s = random_point(r, rng);
    const Vec3 p = r.point(s);
    const double len = 1.5 * rng.uniform();
    const double dir = p.z > 0.0 ? -1.0 : 1.0;
    const auto axial = trace_straightest(r, s, Vec3{0.0, 0.0, dir}, len);
    ASSERT_EQ(axial.stop, TraceStop::completed);
    const Vec3 q = r.point(axial.end);
    EXPECT_NEAR(q.x, p.x, 1e-12);
    EXPECT_NEAR(q.y, p.y, 1e-12);
    EXPECT_NEAR(q.z, p.z + dir * len, 1e-12);

    const Vec3 tangent = cross(Vec3{0.0, 0.0, 1.0}, r.face_normals[s.face]);  // counter-clockwise
    const double arc = 3.0 * rng.uniform();  // up to about half the perimeter
    const auto around = trace_straightest(r, s, tangent, arc);
    ASSERT_EQ(around.stop, TraceStop::completed);
    const Vec3 e = r.point(around.end);
    EXPECT_NEAR(e.z, p.z, 1e-12);
    // Perimeter distance along the polygon between p and e: sum of chord pieces.
    const double side = 2.0 * radius * std::sin(std::numbers::pi / segments);
    auto perimeter_coordinate = [&](const Vec3& x) {
      double a = std::atan2(x.y, x.x);
      if (a < 0.0) a += 2.0 * std::numbers::pi;
      const double seg = 2.0 * std::numbers::pi / segments;
      const int i = static_cast<int>(a / seg);
      const Vec3 c0{radius * std::cos(i * seg), radius * std::sin(i * seg), x.z};
      return i * side + distance(c0, x);
    };
    double walked = perimeter_coordinate(e) - perimeter_coordinate(p);
    if (walked < 0.0) walked += segments * side;
    EXPECT_NEAR(walked, arc, 1e-9);
  }
}

// Over a (non-feature) cube crease the path unfolds: going up the front face y = −1 by 1.5 from
// z = 0 crosses the top edge after 1 and continues 0.5 into the top face, towards +y.
TEST(TraceStraightest, UnfoldsOverCubeCrease) {
  const ReferenceMesh r = ReferenceMesh::build(shapes::cube(5));
  const SurfacePoint s = test::locate(r, {0.13, -1.0, 0.0});
  ASSERT_LT(distance(r.point(s), Vec3{0.13, -1.0, 0.0}), 1e-14);
  const auto t = trace_straightest(r, s, Vec3{0.0, 0.0, 1.0}, 1.5);
  ASSERT_EQ(t.stop, TraceStop::completed);
  EXPECT_LT(distance(r.point(t.end), Vec3{0.13, -0.5, 1.0}), 1e-12);
  // A slanted path: unfolding keeps the angle to the crease. 2.0 along (0.6, 0.8) from
  // x = −0.5: reaches z = 1 after 1.25 at x = 0.25, then 0.75 on top along (0.6, 0.8) in x, y.
  const SurfacePoint s2 = test::locate(r, {-0.5, -1.0, 0.0});
  const auto u = trace_straightest(r, s2, Vec3{0.3, 0.0, 0.4}, 2.0);
  ASSERT_EQ(u.stop, TraceStop::completed);
  EXPECT_LT(distance(r.point(u.end), Vec3{0.25 + 0.45, -1.0 + 0.6, 1.0}), 1e-12);
}

// Feature edges are barriers: the trace stops just before them, on the start's side.
TEST(TraceStraightest, BarrierEdgesStopTheTrace) {
  ReferenceMesh cube = ReferenceMesh::build(shapes::cube(5));
  for (Index f = 0; f < cube.num_faces(); ++f)
    for (int i = 0; i < 3; ++i) {
      const Index fe = face_edge(f, i);
      if (cube.across[fe] != kInvalidIndex &&
          dot(cube.face_normals[f], cube.face_normals[face_of(cube.across[fe])]) < 0.5)
        cube.feature[fe] = 1;
    }
  const SurfacePoint s = test::locate(cube, {0.13, -1.0, 0.0});
  const auto t = trace_straightest(cube, s, Vec3{0.3, 0.0, 0.4}, 2.0);
  EXPECT_EQ(t.stop, TraceStop::barrier);
  const Vec3 e = cube.point(t.end);
  EXPECT_NEAR(e.y, -1.0, 1e-15);
  EXPECT_LT(e.z, 1.0);
  EXPECT_GT(e.z, 1.0 - 1e-6);
  EXPECT_NEAR(e.x, 0.13 + 0.75, 1e-6);
  EXPECT_NEAR(t.traced_length, 1.25, 1e-6);

  // The boundary of an open plane is a barrier too; the end stays strictly inside a face.
  Rng rng(1);
  const ReferenceMesh plane = ReferenceMesh::build(test::grid_plane(8, 0.3, rng, true));
  const SurfacePoint p = test::locate(plane, {0.5, 0.5, 0.0});
  const auto b = trace_straightest(plane, p, Vec3{1.0, 0.2, 0.0}, 3.0);
  EXPECT_EQ(b.stop, TraceStop::barrier);
  const Vec3 q = plane.point(b.end);
  EXPECT_LT(q.x, 1.0);
  EXPECT_GT(q.x, 1.0 - 1e-6);
  EXPECT_NEAR(q.y, 0.5 + 0.1, 1e-6);
  for (double x : b.end.bary) EXPECT_GT(x, 0.0);

  // Marked crease edges inside a plane stop a trace too (a feature line at x = 0.5).
  ReferenceMesh marked = ReferenceMesh::build(test::grid_plane(10, 0.0, rng, false));
  for (Index f = 0; f < marked.num_faces(); ++f)
    for (int i = 0; i < 3; ++i) {
      const Vec3 a = marked.corner(f, i), c = marked.corner(f, (i + 1) % 3);
      if (std::abs(a.x - 0.5) < 1e-12 && std::abs(c.x - 0.5) < 1e-12) marked.feature[face_edge(f, i)] = 1;
    }
  const SurfacePoint m = test::locate(marked, {0.31, 0.43, 0.0});
  const auto mt = trace_straightest(marked, m, Vec3{1.0, 0.0, 0.0}, 0.5);
  EXPECT_EQ(mt.stop, TraceStop::barrier);
  EXPECT_NEAR(marked.point(mt.end).x, 0.5, 1e-6);
  EXPECT_LT(marked.point(mt.end).x, 0.5);
}

// On a cone vertex (total angle < 2π) the straightest rule leaves at half the total angle:
// a path through the apex of a symmetric pyramid continues on the opposite face.
TEST(TraceStraightest, StraightestThroughConeVertex) {
  TriangleMesh pyramid;
  const int n = 6;
  pyramid.positions.push_back({0.0, 0.0, 0.5});
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    pyramid.positions.push_back({std::cos(a), std::sin(a), 0.0});
  }
  for (int i = 0; i < n; ++i)
    pyramid.faces.push_back({0, static_cast<Index>(1 + i), static_cast<Index>(1 + (i + 1) % n)});
  const ReferenceMesh r = ReferenceMesh::build(pyramid);
  // Start on the spoke to vertex 1 at 0.4 of the way to the rim, head for the apex.
  SurfacePoint s;
  s.face = 0;
  s.bary = {0.6, 0.4, 0.0};
  const Vec3 p = r.point(s);
  const Vec3 towards_apex = r.positions[0] - p;
  const auto t = trace_straightest(r, s, towards_apex, 2.0 * norm(towards_apex));
  ASSERT_EQ(t.stop, TraceStop::completed);
  // By symmetry it ends on the spoke to vertex 1 + n/2 at the same distance from the apex.
  const Vec3 spoke = r.positions[1 + n / 2] - r.positions[0];
  const Vec3 e = r.point(t.end) - r.positions[0];
  EXPECT_LT(norm(cross(e, spoke)), 1e-12);
  EXPECT_GT(dot(e, spoke), 0.0);
  EXPECT_NEAR(norm(e), norm(towards_apex), 1e-12);
}

}  // namespace
}  // namespace isoremesh
