// Tests for the per-triangle incremental Delaunay triangulation (ALGORITHM.md §8.1, §6.4) and
// the exact barycentric orientation predicate.
#include "resample/local_delaunay.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include "isoremesh/errors.h"
#include "resample/resample_test_support.h"

namespace isoremesh {
namespace {

using Tri3 = std::array<std::uint32_t, 3>;
__extension__ using int128 = __int128;

// An orthonormal frame of the face's plane for positions relative to corner 0.
struct Frame {
  Vec3 u, w;
  std::array<double, 2> operator()(const Vec3& p) const { return {dot(p, u), dot(p, w)}; }
};

Frame frame_of(const ReferenceMesh& R, Index f) {
  const Vec3 e1 = R.corner(f, 1) - R.corner(f, 0);
  const Vec3 e2 = R.corner(f, 2) - R.corner(f, 0);
  const Vec3 n = normalized(cross(e1, e2));
  const Vec3 u = normalized(e1);
  return {u, cross(n, u)};
}

// Relative in-circle value of d against counter-clockwise (a, b, c): > 0 means inside.
double incircle_relative(const std::array<double, 2>& a, const std::array<double, 2>& b,
                         const std::array<double, 2>& c, const std::array<double, 2>& d) {
  const double adx = a[0] - d[0], ady = a[1] - d[1];
  const double bdx = b[0] - d[0], bdy = b[1] - d[1];
  const double cdx = c[0] - d[0], cdy = c[1] - d[1];
  const double al = adx * adx + ady * ady, bl = bdx * bdx + bdy * bdy, cl = cdx * cdx + cdy * cdy;
  const double det =
      al * (bdx * cdy - bdy * cdx) + bl * (cdx * ady - cdy * adx) + cl * (adx * bdy - ady * bdx);
  const double perm = al * (std::abs(bdx * cdy) + std::abs(bdy * cdx)) +
                      bl * (std::abs(cdx * ady) + std::abs(cdy * adx)) +
                      cl * (std::abs(adx * bdy) + std::abs(ady * bdx));
  return perm > 0.0 ? det / perm : 0.0;
}

// All §8.1 invariants of one local triangulation.
void check_triangulation(const ReferenceMesh& R, Index face, const std::vector<Barycentric>& bary,
                         const std::vector<Tri3>& tris, std::size_t num_edge_points,
                         const std::array<std::size_t, 3>& per_edge, std::uint32_t count,
                         bool check_delaunay = true) {
  ASSERT_EQ(bary.size(), 3 + num_edge_points + count);
  ASSERT_EQ(tris.size(), 1 + num_edge_points + 2 * std::size_t{count});  // F = 2V - B - 2 for a disk
  for (const Barycentric& b : bary) {
    for (double x : b) {
      ASSERT_GE(x, 0.0);
      ASSERT_LE(x, 1.0);
    }
    ASSERT_NEAR(b[0] + b[1] + b[2], 1.0, 1e-15);
  }
  std::vector<Vec3> p3(bary.size());
  // Positions relative to corner 0, so that a small triangle far from the origin keeps its
  // precision (absolute positions would round to the ulp of the offset).
  const Vec3 e1 = R.corner(face, 1) - R.corner(face, 0);
  const Vec3 e2 = R.corner(face, 2) - R.corner(face, 0);
  for (std::size_t i = 0; i < bary.size(); ++i) p3[i] = bary[i][1] * e1 + bary[i][2] * e2;

  // Orientation (exact, barycentric) and 3D, and the area sum.
  double area = 0.0;
  const Vec3 normal = R.face_normals[face];
  for (const Tri3& t : tris) {
    ASSERT_EQ(orient_barycentric(bary[t[0]], bary[t[1]], bary[t[2]]), 1);
    const Vec3 n = cross(p3[t[1]] - p3[t[0]], p3[t[2]] - p3[t[0]]);
    EXPECT_GT(dot(n, normal), 0.0);
    area += 0.5 * norm(n);
  }
  // 1e-12 relative on well-shaped faces; on needles the cross products themselves carry an
  // absolute error of order ε·|e1|·|e2| each.
  const double cross_error = 1e-15 * double(tris.size()) * norm(e1) * norm(e2);
  EXPECT_NEAR(area, R.face_areas[face], 1e-12 * R.face_areas[face] + cross_error);
  // In barycentric terms the sub-triangle areas are determinants and must sum to 1.
  double bary_area = 0.0;
  for (const Tri3& t : tris) {
    const Barycentric &a = bary[t[0]], &b = bary[t[1]], &c = bary[t[2]];
    bary_area += a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
                 a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  EXPECT_NEAR(bary_area, 1.0, 1e-13);

  // Every directed edge once; interior edges twice (opposite), boundary = the face's edges.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const Tri3& t : tris)
    for (int i = 0; i < 3; ++i)
      ++directed[{t[static_cast<std::size_t>(i)], t[static_cast<std::size_t>((i + 1) % 3)]}];
  std::map<std::uint32_t, std::uint32_t> boundary_next;
  for (const auto& [e, n] : directed) {
    ASSERT_EQ(n, 1) << "directed edge " << e.first << "->" << e.second << " used twice";
    if (!directed.count({e.second, e.first})) {
      ASSERT_FALSE(boundary_next.count(e.first)) << "boundary branches at " << e.first;
      boundary_next[e.first] = e.second;
    }
  }
  // Expected boundary cycle: corner 0, edge 0's points, corner 1, edge 1's, corner 2, edge 2's.
  std::vector<std::uint32_t> cycle;
  std::uint32_t next_id = 3;
  for (std::uint32_t k = 0; k < 3; ++k) {
    cycle.push_back(k);
    for (std::size_t q = 0; q < per_edge[k]; ++q) cycle.push_back(next_id++);
  }
  ASSERT_EQ(boundary_next.size(), cycle.size());
  for (std::size_t i = 0; i < cycle.size(); ++i)
    EXPECT_EQ(boundary_next[cycle[i]], cycle[(i + 1) % cycle.size()])
        << "boundary chain broken at " << cycle[i];
  // Edge points lie on their edge, samples strictly inside.
  for (std::size_t i = 3; i < 3 + num_edge_points; ++i)
    EXPECT_EQ(std::count(bary[i].begin(), bary[i].end(), 0.0), 1);
  for (std::size_t i = 3 + num_edge_points; i < bary.size(); ++i)
    EXPECT_EQ(std::count(bary[i].begin(), bary[i].end(), 0.0), 0);

  if (!check_delaunay) return;
  // Empty circumcircles over all points (the triangle is convex, so local = global Delaunay).
  const Frame frame = frame_of(R, face);
  std::vector<std::array<double, 2>> p2(bary.size());
  for (std::size_t i = 0; i < bary.size(); ++i) p2[i] = frame(p3[i]);
  double worst = 0.0;
  for (const Tri3& t : tris)
    for (std::uint32_t d = 0; d < p2.size(); ++d) {
      if (d == t[0] || d == t[1] || d == t[2]) continue;
      worst = std::max(worst, incircle_relative(p2[t[0]], p2[t[1]], p2[t[2]], p2[d]));
    }
  EXPECT_LE(worst, 1e-9);
}

void check(const ReferenceMesh& R, Index face, const LocalTriangulation& lt,
           const std::array<std::size_t, 3>& per_edge, std::uint32_t count, bool check_delaunay = true) {
  check_triangulation(R, face, lt.bary, lt.triangles, lt.num_edge_points, per_edge, count, check_delaunay);
}

const ReferenceMesh& equilateral() {
  static const ReferenceMesh R =
      ReferenceMesh::build(test::single_triangle({0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2.0, 0.0}));
  return R;
}

const ReferenceMesh& skinny() {
  // A needle in 3D, not axis-aligned: 1000:1 aspect ratio.
  static const ReferenceMesh R =
      ReferenceMesh::build(test::single_triangle({0.1, 0.2, 0.3}, {1.1, 0.9, 0.5}, {0.6, 0.5505, 0.4}));
  return R;
}

TEST(OrientBarycentric, ExactOnNearDegenerateInputs) {
  // Coordinates with 20-bit mantissas: the exact determinant fits in __int128, the naive double
  // evaluation does not (products of three need 60 bits).
  Rng rng(99);
  auto pick = [&rng]() { return static_cast<long long>(rng.below(1u << 20)); };
  int disagreements_with_naive = 0;
  for (int n = 0; n < 20000; ++n) {
    long long a[3], b[3], c[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = pick();
      b[k] = pick();
    }
    // c on the line a-b (c = 2b - a, kept non-negative by construction below) plus a tiny nudge.
    for (int k = 0; k < 3; ++k) c[k] = (a[k] + b[k]) / 2;
    c[n % 3] += static_cast<long long>(n % 5) - 2;
    if (c[n % 3] < 0) c[n % 3] = 0;
    const int128 exact =
        static_cast<int128>(a[0]) * (static_cast<int128>(b[1]) * c[2] - static_cast<int128>(b[2]) * c[1]) +
        static_cast<int128>(a[1]) * (static_cast<int128>(b[2]) * c[0] - static_cast<int128>(b[0]) * c[2]) +
        static_cast<int128>(a[2]) * (static_cast<int128>(b[0]) * c[1] - static_cast<int128>(b[1]) * c[0]);
    const int expected = exact > 0 ? 1 : (exact < 0 ? -1 : 0);
    auto scaled = [](const long long* x) {
      const double s = 0x1.0p-20;
      return Barycentric{static_cast<double>(x[0]) * s, static_cast<double>(x[1]) * s,
                         static_cast<double>(x[2]) * s};
    };
    const Barycentric A = scaled(a), B = scaled(b), C = scaled(c);
    ASSERT_EQ(orient_barycentric(A, B, C), expected) << "case " << n;
    ASSERT_EQ(orient_barycentric(B, C, A), expected);
    ASSERT_EQ(orient_barycentric(B, A, C), -expected);
    const double naive = A[0] * (B[1] * C[2] - B[2] * C[1]) + A[1] * (B[2] * C[0] - B[0] * C[2]) +
                         A[2] * (B[0] * C[1] - B[1] * C[0]);
    if ((naive > 0) - (naive < 0) != expected) ++disagreements_with_naive;
  }
  EXPECT_GT(disagreements_with_naive, 0) << "the test inputs should defeat plain double evaluation";
  // Points on one edge of the face are exactly collinear.
  EXPECT_EQ(orient_barycentric({0.3, 0.7, 0.0}, {0.9, 0.1, 0.0}, {1.0 - 1e-17, 1e-17, 0.0}), 0);
  EXPECT_EQ(orient_barycentric({1, 0, 0}, {0, 1, 0}, {0, 0, 1}), 1);
}

TEST(LocalDelaunay, ExactCountsFromNoneToMany) {
  for (std::uint32_t count : {0u, 1u, 2u, 3u, 10u, 100u, 1000u}) {
    Rng rng(count + 1);
    const LocalTriangulation lt = triangulate_samples(equilateral(), 0, count, rng);
    SCOPED_TRACE(count);
    check(equilateral(), 0, lt, {0, 0, 0}, count);
  }
}

TEST(LocalDelaunay, SkinnyTriangleWithThousandsOfSamplesIsFastAndValid) {
  constexpr std::uint32_t count = 5000;
  LocalDelaunay ws;
  Rng rng(5);
  const auto start = std::chrono::steady_clock::now();
  ws.triangulate(skinny(), 0, count, rng);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<Tri3> tris;
  for (std::size_t i = 0; i < ws.num_triangles(); ++i) tris.push_back(ws.triangle(i));
  check_triangulation(skinny(), 0, ws.points(), tris, 0, {0, 0, 0}, count);
  const LocalDelaunayStats& st = ws.stats();
  EXPECT_EQ(st.samples, count);
  EXPECT_EQ(st.eps_lowered, 0u);
  // A walk, not a scan: a linear scan would visit ~count/2 triangles per candidate.
  const double steps_per_candidate = double(st.walk_steps) / double(st.samples + st.rejected);
  EXPECT_LT(steps_per_candidate, 200.0);
  RecordProperty("seconds", std::to_string(seconds));
  RecordProperty("walk_steps_per_candidate", std::to_string(steps_per_candidate));
  // Time is recorded, not asserted: speed targets are checked by bench/ (timed unit tests
  // fail on busy machines). The walk-step count above is the machine-independent check.
}

TEST(LocalDelaunay, EdgePointsSplitTheBoundary) {
  const std::array<std::vector<double>, 3> edges{std::vector<double>{0.25, 0.5, 0.75},
                                                 std::vector<double>{0.1},
                                                 std::vector<double>{0.3, 0.31, 0.9, 0.999}};
  for (std::uint32_t count : {0u, 1u, 50u}) {
    Rng rng(3);
    const LocalTriangulation lt = triangulate_samples(skinny(), 0, count, rng, edges);
    SCOPED_TRACE(count);
    EXPECT_EQ(lt.num_edge_points, 8u);
    check(skinny(), 0, lt, {3, 1, 4}, count);
    // Edge point q of edge k has weight 1 - t at corner k and t at corner k + 1.
    EXPECT_EQ(lt.bary[3], (Barycentric{0.75, 0.25, 0.0}));
    EXPECT_EQ(lt.bary[6], (Barycentric{0.0, 0.9, 0.1}));
    EXPECT_EQ(lt.bary[7], (Barycentric{0.3, 0.0, 1.0 - 0.3}));
  }
  // Many points on one edge only (a long feature edge of a CAD triangle).
  std::array<std::vector<double>, 3> many;
  for (int i = 1; i < 200; ++i) many[1].push_back(i / 200.0);
  Rng rng(4);
  const LocalTriangulation lt = triangulate_samples(equilateral(), 0, 300, rng, many);
  check(equilateral(), 0, lt, {0, 199, 0}, 300);
}

TEST(LocalDelaunay, FromEndEdgePointsAreTheSamePointsReversed) {
  const std::vector<double> t{0.2, 0.6, 0.7};
  LocalDelaunay ws;
  Rng rng(1);
  ws.triangulate(equilateral(), 0, 5, rng, {EdgePoints{}, EdgePoints{t, true}, EdgePoints{}});
  ASSERT_EQ(ws.num_edge_points(), 3u);
  // Along edge 1 (corner 1 -> corner 2) from corner 1: t = 0.7, 0.6, 0.2 measured from corner 2.
  EXPECT_EQ(ws.points()[3], (Barycentric{0.0, 0.7, 1.0 - 0.7}));
  EXPECT_EQ(ws.points()[5], (Barycentric{0.0, 0.2, 1.0 - 0.2}));
  std::vector<Tri3> tris;
  for (std::size_t i = 0; i < ws.num_triangles(); ++i) tris.push_back(ws.triangle(i));
  check_triangulation(equilateral(), 0, ws.points(), tris, 3, {0, 3, 0}, 5);
}

TEST(LocalDelaunay, RejectsMalformedEdgePoints) {
  Rng rng(1);
  auto on_edge = [](std::size_t k, std::vector<double> t) {
    std::array<std::vector<double>, 3> edges;
    edges[k] = std::move(t);
    return edges;
  };
  EXPECT_THROW(triangulate_samples(equilateral(), 0, 1, rng, on_edge(0, {0.5, 0.5})), InvalidInput);
  EXPECT_THROW(triangulate_samples(equilateral(), 0, 1, rng, on_edge(0, {0.0})), InvalidInput);
  EXPECT_THROW(triangulate_samples(equilateral(), 0, 1, rng, on_edge(1, {0.7, 0.2})), InvalidInput);
  EXPECT_THROW(triangulate_samples(equilateral(), 0, 1, rng, on_edge(2, {1.0})), InvalidInput);
}

TEST(LocalDelaunay, EpsilonScheduleNeverLosesASample) {
  // ε = 0.4 leaves no admissible region (3ε > 1): every sample must fall back to smaller ε.
  LocalDelaunayOptions options;
  options.eps = 0.4;
  options.tries_per_level = 50;
  LocalDelaunay ws;
  Rng rng(8);
  ws.triangulate(equilateral(), 0, 40, rng, {}, {}, options);
  EXPECT_EQ(ws.stats().samples, 40u);
  EXPECT_EQ(ws.stats().eps_lowered, 40u);
  EXPECT_GE(ws.stats().rejected, 40u * 50u);
  std::vector<Tri3> tris;
  for (std::size_t i = 0; i < ws.num_triangles(); ++i) tris.push_back(ws.triangle(i));
  check_triangulation(equilateral(), 0, ws.points(), tris, 0, {0, 0, 0}, 40);

  // ε = 0: strictly inside is enough; still valid.
  Rng rng0(9);
  const LocalTriangulation lt = triangulate_samples(skinny(), 0, 500, rng0, {}, 0.0);
  check(skinny(), 0, lt, {0, 0, 0}, 500);
}

TEST(LocalDelaunay, EpsilonCheckRepelsSamples) {
  // The ε-check is a mild repulsion (§6.4): the mean nearest-neighbour distance of the samples
  // grows compared with plain uniform sampling (ε = 0), at the same count.
  auto mean_nearest = [](double eps) {
    Rng rng(21);
    const LocalTriangulation lt = triangulate_samples(equilateral(), 0, 1500, rng, {}, eps);
    std::vector<Vec3> p;
    for (std::size_t i = 3; i < lt.bary.size(); ++i)
      p.push_back(equilateral().point(SurfacePoint{0, lt.bary[i]}));
    double sum = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      double best = 1e300;
      for (std::size_t j = 0; j < p.size(); ++j)
        if (j != i) best = std::min(best, squared_norm(p[i] - p[j]));
      sum += std::sqrt(best);
    }
    return sum / double(p.size());
  };
  const double plain = mean_nearest(0.0);
  const double checked = mean_nearest(0.1);
  RecordProperty("nn_ratio", std::to_string(checked / plain));
  EXPECT_GT(checked, 1.1 * plain);
}

TEST(LocalDelaunay, DeterministicAndSamplerIsUsed) {
  Rng r1(77), r2(77);
  const LocalTriangulation a = triangulate_samples(skinny(), 0, 200, r1);
  const LocalTriangulation b = triangulate_samples(skinny(), 0, 200, r2);
  EXPECT_EQ(a.bary, b.bary);
  EXPECT_EQ(a.triangles, b.triangles);

  // A sampler confined to the region near corner 0 (b0 >= 0.5): all samples land there.
  const BarycentricSampler near_corner = [](Index, Rng& rng) {
    const double u = 0.5 * rng.uniform(), v = 0.5 * rng.uniform();
    const double x = std::min(u, v), y = std::max(u, v);
    return Barycentric{1.0 - y, x, y - x};
  };
  LocalDelaunay ws;
  Rng rng(3);
  ws.triangulate(equilateral(), 0, 100, rng, {}, near_corner);
  for (std::size_t i = 3; i < ws.points().size(); ++i) EXPECT_GE(ws.points()[i][0], 0.5);
  std::vector<Tri3> tris;
  for (std::size_t i = 0; i < ws.num_triangles(); ++i) tris.push_back(ws.triangle(i));
  check_triangulation(equilateral(), 0, ws.points(), tris, 0, {0, 0, 0}, 100);
}

TEST(LocalDelaunay, WorkspaceReuseGivesTheSameResultAsAFreshOne) {
  const ReferenceMesh R = ReferenceMesh::build(test::grid(3));
  LocalDelaunay reused;
  for (Index f = 0; f < R.num_faces(); ++f) {
    Rng r1(f), r2(f);
    reused.triangulate(R, f, 30 + f, r1);
    const LocalTriangulation fresh = triangulate_samples(R, f, 30 + f, r2);
    ASSERT_EQ(reused.points(), fresh.bary);
    for (std::size_t i = 0; i < fresh.triangles.size(); ++i)
      ASSERT_EQ(reused.triangle(i), fresh.triangles[i]);
    check(R, f, fresh, {0, 0, 0}, 30 + f);
  }
}

TEST(LocalDelaunay, AdversarialShapesAndScales) {
  struct Case {
    const char* name;
    Vec3 a, b, c;
    std::uint32_t count;
  };
  const std::vector<Case> cases = {
      {"obtuse needle (apex far beyond x1)", {0, 0, 0}, {1, 0, 0}, {1000, 0.001, 0}, 3000},
      {"cap needle (apex near edge midpoint)", {0, 0, 0}, {1, 0, 0}, {0.5, 1e-7, 0}, 2000},
      {"tiny and far from the origin",
       {1e8, 1e8, 1e8},
       {1e8 + 1e-4, 1e8, 1e8},
       {1e8, 1e8 + 1e-4, 1e8 + 3e-5},
       800},
      {"huge", {-1e9, 0, 0}, {1e9, 0, 0}, {0, 3e9, 1e9}, 800},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const ReferenceMesh R = ReferenceMesh::build(test::single_triangle(c.a, c.b, c.c));
    Rng rng(11);
    const std::array<std::vector<double>, 3> edges{std::vector<double>{0.1, 0.5, 0.9},
                                                   std::vector<double>{0.5}, std::vector<double>{0.25, 0.75}};
    const LocalTriangulation lt = triangulate_samples(R, 0, c.count, rng, edges);
    check(R, 0, lt, {3, 1, 2}, c.count);
  }
}

TEST(LocalDelaunay, RandomTrianglesFuzz) {
  Rng shape(2024);
  LocalDelaunay ws;
  for (int n = 0; n < 300; ++n) {
    auto coordinate = [&shape]() { return 2.0 * shape.uniform() - 1.0; };
    const Vec3 a{coordinate(), coordinate(), coordinate()};
    const Vec3 b{coordinate(), coordinate(), coordinate()};
    // Every fourth triangle is squashed towards the line a-b.
    const double squash = n % 4 == 0 ? 1e-6 : 1.0;
    const Vec3 mid = 0.5 * (a + b);
    const Vec3 c = mid + squash * (Vec3{coordinate(), coordinate(), coordinate()} - mid);
    const ReferenceMesh R = ReferenceMesh::build(test::single_triangle(a, b, c));
    if (!(R.face_areas[0] > 0.0)) continue;
    std::array<std::vector<double>, 3> params;
    std::array<std::size_t, 3> per_edge{};
    for (std::size_t k = 0; k < 3; ++k) {
      const auto m = static_cast<std::size_t>(shape.below(4));
      for (std::size_t q = 0; q < m; ++q)
        params[k].push_back((double(q) + 0.2 + 0.6 * shape.uniform()) / double(m));
      per_edge[k] = m;
    }
    const auto count = static_cast<std::uint32_t>(shape.below(60));
    Rng rng(static_cast<std::uint64_t>(n));
    ws.triangulate(R, 0, count, rng, {EdgePoints{params[0]}, EdgePoints{params[1]}, EdgePoints{params[2]}});
    std::vector<Tri3> tris;
    for (std::size_t i = 0; i < ws.num_triangles(); ++i) tris.push_back(ws.triangle(i));
    SCOPED_TRACE(n);
    check_triangulation(R, 0, ws.points(), tris, ws.num_edge_points(), per_edge, count);
    if (HasFatalFailure() || HasNonfatalFailure()) return;
  }
}

}  // namespace
}  // namespace isoremesh
