// Lloyd relaxation (ALGORITHM.md §9, §13) on evolving meshes that start as a jittered copy of the
// reference: quality goes up on a flat square, I0 holds, fixed vertices stay bitwise fixed,
// features are not crossed, density attracts vertices, and any thread count gives the same bits.
#include "relax/lloyd.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "relax/relocate_trace.h"
#include "relax/ring_flattening.h"
#include "relax_test_meshes.h"

namespace isoremesh {
namespace {

Vec3 reference_normal(const EvolvingMesh& e, const ReferenceMesh& r, const Triangle& t) {
  return r.face_normals[e.refs[t[0]].face] + r.face_normals[e.refs[t[1]].face] +
         r.face_normals[e.refs[t[2]].face];
}

bool face_agrees(const EvolvingMesh& e, const ReferenceMesh& r, const Triangle& t) {
  const Vec3 n = cross(e.positions[t[1]] - e.positions[t[0]], e.positions[t[2]] - e.positions[t[0]]);
  return dot(n, reference_normal(e, r, t)) > 0.0;
}

int inverted_faces(const EvolvingMesh& e, const ReferenceMesh& r) {
  int bad = 0;
  for (const Triangle& t : e.mesh.triangles()) bad += face_agrees(e, r, t) ? 0 : 1;
  return bad;
}

// Moves every interior vertex by a random straightest path of up to `amplitude` (Gauss–Seidel,
// a move is kept only if no incident triangle inverts), to make a bad starting mesh.
void jitter(EvolvingMesh& e, const ReferenceMesh& r, Rng& rng, double amplitude) {
  const HalfedgeMesh& m = e.mesh;
  for (Index v = 0; v < m.vertices_size(); ++v) {
    if (m.is_isolated(v) || m.is_boundary_vertex(v) || e.flags[v] != 0) continue;
    const Vec3 n = r.face_normals[e.refs[v].face];
    const Vec3 dir = cross(n, Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5});
    const auto t = relaxation::trace_straightest(r, e.refs[v], dir, amplitude * rng.uniform());
    if (t.stop != relaxation::TraceStop::completed) continue;
    const SurfacePoint old_ref = e.refs[v];
    const Vec3 old_pos = e.positions[v];
    e.refs[v] = t.end;
    e.positions[v] = r.point(t.end);
    bool ok = true;
    m.for_each_outgoing(v, [&](Index h) {
      const Triangle tri{v, m.to_vertex(h), m.to_vertex(m.next(h))};
      const Vec3 nn =
          cross(e.positions[tri[1]] - e.positions[tri[0]], e.positions[tri[2]] - e.positions[tri[0]]);
      ok = ok && dot(nn, reference_normal(e, r, tri)) >
                     0.2 * squared_norm(e.positions[tri[1]] - e.positions[tri[0]]) * 0.1;
    });
    if (!ok) {
      e.refs[v] = old_ref;
      e.positions[v] = old_pos;
    }
  }
}

// E as a copy of `mesh` (R's input) with its free vertices jittered along R.
EvolvingMesh jittered_copy(const TriangleMesh& mesh, const ReferenceMesh& r, std::uint64_t seed,
                           double amplitude) {
  Rng rng(seed);
  EvolvingMesh e = test::evolving_copy(mesh, r);
  jitter(e, r, rng, amplitude);
  return e;
}

struct Quality {
  double min_angle = 180.0;   // degrees
  double mean_min_angle = 0;  // degrees
  double valence6 = 0;        // share of interior vertices with valence 6
};

Quality quality(const EvolvingMesh& e) {
  Quality q;
  const auto tris = e.mesh.triangles();
  for (const Triangle& t : tris) {
    double m = 180.0;
    for (int i = 0; i < 3; ++i) {
      const Vec3 a = e.positions[t[static_cast<std::size_t>(i)]];
      const Vec3 b = e.positions[t[static_cast<std::size_t>((i + 1) % 3)]];
      const Vec3 c = e.positions[t[static_cast<std::size_t>((i + 2) % 3)]];
      m = std::min(m, relaxation::angle_between(b - a, c - a) * 180.0 / std::numbers::pi);
    }
    q.min_angle = std::min(q.min_angle, m);
    q.mean_min_angle += m;
  }
  q.mean_min_angle /= static_cast<double>(tris.size());
  int interior = 0, six = 0;
  for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
    if (e.mesh.is_isolated(v) || e.mesh.is_boundary_vertex(v)) continue;
    ++interior;
    six += e.mesh.valence(v) == 6 ? 1 : 0;
  }
  q.valence6 = static_cast<double>(six) / interior;
  return q;
}

// Bitwise equality of surface points (field by field: SurfacePoint has padding).
bool same_point(const SurfacePoint& a, const SurfacePoint& b) {
  return a.face == b.face && std::memcmp(a.bary.data(), b.bary.data(), sizeof(a.bary)) == 0;
}

void expect_on_reference(const EvolvingMesh& e, const ReferenceMesh& r) {
  ASSERT_EQ(e.refs.size(), e.positions.size());
  for (std::size_t v = 0; v < e.refs.size(); ++v) {
    const SurfacePoint& p = e.refs[v];
    ASSERT_LT(p.face, r.num_faces());
    for (double b : p.bary) ASSERT_GE(b, 0.0);
    ASSERT_NEAR(p.bary[0] + p.bary[1] + p.bary[2], 1.0, 1e-14);
    ASSERT_TRUE(e.positions[v] == r.point(p)) << "I0 violated at vertex " << v;
  }
}

class RelaxOrderings : public testing::TestWithParam<RelaxOrdering> {};

INSTANTIATE_TEST_SUITE_P(Relax, RelaxOrderings,
                         testing::Values(RelaxOrdering::jacobi, RelaxOrdering::colored),
                         [](const testing::TestParamInfo<RelaxOrdering>& param) {
                           return param.param == RelaxOrdering::jacobi ? std::string("Jacobi")
                                                                       : std::string("Colored");
                         });

TEST_P(RelaxOrderings, FlatSquareImprovesQuality) {
  Rng rng(21);
  const TriangleMesh plane = test::grid_plane(24, 0.3, rng, true);
  const ReferenceMesh r = ReferenceMesh::build(plane);
  EvolvingMesh e = test::evolving_copy(plane, r);
  jitter(e, r, rng, 0.4 / 24);
  ASSERT_EQ(inverted_faces(e, r), 0);
  const Quality before = quality(e);
  const Index nv = e.mesh.num_vertices(), nf = e.mesh.num_faces();
  RelaxOptions options;
  options.threads = 2;
  options.ordering = GetParam();
  const RelaxStats stats = relax(e, r, options);
  const Quality after = quality(e);
  EXPECT_EQ(stats.iterations_done, 100);
  EXPECT_GT(stats.moves, 100U * 400U);
  EXPECT_GT(stats.flips, 0U);
  EXPECT_EQ(e.mesh.num_vertices(), nv);
  EXPECT_EQ(e.mesh.num_faces(), nf);
  EXPECT_TRUE(e.mesh.check().empty()) << e.mesh.check();
  expect_on_reference(e, r);
  EXPECT_EQ(inverted_faces(e, r), 0);
  for (const Vec3& p : e.positions) {
    EXPECT_EQ(p.z, 0.0);
    EXPECT_TRUE(p.x >= 0.0 && p.x <= 1.0 && p.y >= 0.0 && p.y <= 1.0);
  }
  EXPECT_GT(after.min_angle, before.min_angle + 5.0) << before.min_angle << " -> " << after.min_angle;
  EXPECT_GT(after.mean_min_angle, before.mean_min_angle + 5.0);
  EXPECT_GT(after.mean_min_angle, 48.0);
  EXPECT_GT(after.valence6, before.valence6 + 0.15) << before.valence6 << " -> " << after.valence6;
  EXPECT_GT(after.valence6, 0.7);
  // Converging: the last steps are small compared with the edges.
  EXPECT_LT(stats.mean_step_over_edge, 0.02);
  EXPECT_LT(stats.skipped, stats.moves / 50);
}

TEST_P(RelaxOrderings, FixedVerticesStayBitwise) {
  Rng rng(5);
  const TriangleMesh plane = test::grid_plane(16, 0.2, rng, true);
  const ReferenceMesh r = ReferenceMesh::build(plane);
  EvolvingMesh e = test::evolving_copy(plane, r);
  for (Index v = 0; v < e.mesh.vertices_size(); v += 7) e.flags[v] = v % 2 ? kVertexFeature : kVertexCorner;
  jitter(e, r, rng, 0.3 / 16);
  const EvolvingMesh start = e;
  RelaxOptions options;
  options.iterations = 30;
  options.ordering = GetParam();
  relax(e, r, options);
  int fixed = 0, moved = 0;
  for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
    const bool must_stay = e.flags[v] != 0 || e.mesh.is_boundary_vertex(v);
    const bool same = same_point(e.refs[v], start.refs[v]) &&
                      std::memcmp(&e.positions[v], &start.positions[v], sizeof(Vec3)) == 0;
    if (must_stay) {
      EXPECT_TRUE(same) << "vertex " << v;
      ++fixed;
    } else {
      moved += same ? 0 : 1;
    }
  }
  EXPECT_GT(fixed, 60);
  EXPECT_GT(moved, 150);
  expect_on_reference(e, r);
}

// A feature line of E (and R) at x = 0.5: vertices on either side stay on their side and the
// vertices on it do not move.
TEST_P(RelaxOrderings, FeatureLinesAreNotCrossed) {
  Rng rng(13);
  const int n = 20;
  const TriangleMesh plane = test::grid_plane(n, 0.0, rng, true);
  ReferenceMesh r = ReferenceMesh::build(plane);
  auto on_line = [](const Vec3& p) { return std::abs(p.x - 0.5) < 1e-12; };
  for (Index f = 0; f < r.num_faces(); ++f)
    for (int i = 0; i < 3; ++i)
      if (on_line(r.corner(f, i)) && on_line(r.corner(f, (i + 1) % 3))) r.feature[face_edge(f, i)] = 1;
  EvolvingMesh e = test::evolving_copy(plane, r);
  for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
    if (!on_line(e.positions[v])) continue;
    e.flags[v] = kVertexFeature;
    e.mesh.for_each_outgoing(v, [&](Index h) {
      if (on_line(e.positions[e.mesh.to_vertex(h)])) e.mesh.set_feature_edge(h, true);
    });
  }
  jitter(e, r, rng, 0.3 / n);
  std::vector<int> side(e.positions.size());
  for (std::size_t v = 0; v < side.size(); ++v)
    side[v] = on_line(e.positions[v]) ? 0 : (e.positions[v].x < 0.5 ? -1 : 1);
  RelaxOptions options;
  options.iterations = 60;
  options.ordering = GetParam();
  options.threads = 1;
  relax(e, r, options);
  for (std::size_t v = 0; v < side.size(); ++v) {
    if (side[v] == 0) {
      EXPECT_EQ(e.positions[v].x, 0.5);
    } else {
      EXPECT_EQ(side[v] < 0, e.positions[v].x < 0.5) << "vertex " << v << " crossed the feature line";
    }
  }
  // The feature edges survive the flips.
  int feature_edges = 0;
  for (Index h = 0; h < e.mesh.halfedges_size(); h += 2) feature_edges += e.mesh.is_feature_edge(h) ? 1 : 0;
  EXPECT_EQ(feature_edges, n);
  expect_on_reference(e, r);
}

// A closed curved surface: I0, no inversions, topology unchanged, better angles.
TEST_P(RelaxOrderings, SphereStaysOnSurfaceAndImproves) {
  Rng rng(17);
  const TriangleMesh sphere = shapes::icosphere(4, 1.0);
  const ReferenceMesh r = ReferenceMesh::build(sphere);
  EvolvingMesh e = test::evolving_copy(sphere, r);
  jitter(e, r, rng, 0.05);
  const Quality before = quality(e);
  RelaxOptions options;
  options.iterations = 50;
  options.ordering = GetParam();
  relax(e, r, options);
  const Quality after = quality(e);
  expect_on_reference(e, r);
  EXPECT_EQ(inverted_faces(e, r), 0);
  EXPECT_TRUE(e.mesh.check().empty());
  const auto v = static_cast<long>(e.mesh.num_vertices()), f = static_cast<long>(e.mesh.num_faces());
  EXPECT_EQ(v - 3 * f / 2 + f, 2);
  EXPECT_GT(after.mean_min_angle, before.mean_min_angle + 5.0);
  EXPECT_GT(after.min_angle, before.min_angle);
  for (const Vec3& p : e.positions) EXPECT_NEAR(norm(p), 1.0, 0.01);  // the icosphere's sag
}

// Over-relaxation (ω = 1.8, the default) gets further towards the CVT within the same number
// of iterations than plain Lloyd steps (ω = 1), in both orderings, without folds.
TEST_P(RelaxOrderings, OverRelaxationConvergesFaster) {
  const TriangleMesh torus = shapes::uv_torus(1.0, 0.4, 60, 24);
  const ReferenceMesh r = ReferenceMesh::build(torus);
  const EvolvingMesh start = jittered_copy(torus, r, 23, 0.06);
  auto run = [&](double omega) {
    EvolvingMesh e = start;
    RelaxOptions options;
    options.iterations = 30;
    options.ordering = GetParam();
    options.over_relaxation = omega;
    relax(e, r, options);
    expect_on_reference(e, r);
    EXPECT_EQ(inverted_faces(e, r), 0);
    return quality(e);
  };
  const Quality plain = run(1.0);
  const Quality over = run(1.8);
  EXPECT_GT(over.mean_min_angle, plain.mean_min_angle + 0.3)
      << plain.mean_min_angle << " -> " << over.mean_min_angle;
  EXPECT_GT(over.valence6, plain.valence6) << plain.valence6 << " -> " << over.valence6;
}

// The ODT steps at the end (RelaxOptions::odt_iterations) widen the angles beyond what the same
// number of Lloyd iterations gives, keep every vertex on R without folds, and give the same
// result for any thread count.
TEST_P(RelaxOrderings, OdtStepsWidenTheAngles) {
  const TriangleMesh torus = shapes::uv_torus(1.0, 0.4, 60, 24);
  const ReferenceMesh r = ReferenceMesh::build(torus);
  const EvolvingMesh start = jittered_copy(torus, r, 29, 0.06);
  auto run = [&](int odt, int threads) {
    EvolvingMesh e = start;
    RelaxOptions options;
    options.iterations = 40;
    options.odt_iterations = odt;
    options.threads = threads;
    options.ordering = GetParam();
    relax(e, r, options);
    expect_on_reference(e, r);
    EXPECT_EQ(inverted_faces(e, r), 0);
    EXPECT_TRUE(e.mesh.check().empty());
    return e;
  };
  const EvolvingMesh lloyd = run(0, 1);
  const EvolvingMesh odt = run(3, 1);
  const Quality a = quality(lloyd), b = quality(odt);
  EXPECT_GT(b.mean_min_angle, a.mean_min_angle + 0.1) << a.mean_min_angle << " -> " << b.mean_min_angle;
  const EvolvingMesh odt2 = run(3, 2);
  int different = 0;
  for (std::size_t v = 0; v < odt.refs.size(); ++v)
    different += same_point(odt.refs[v], odt2.refs[v]) ? 0 : 1;
  EXPECT_EQ(different, 0);
  EXPECT_EQ(odt.mesh.triangles(), odt2.mesh.triangles());
}

// The sliver guard: in the plane (where Delaunay flips never lower the smallest angle) and with
// Gauss–Seidel moves (each checked against its neighbours' actual positions), no triangle ends
// thinner than min(guard, the thinnest triangle at the start).
TEST(Relax, SliverGuardKeepsTrianglesWide) {
  Rng rng(31);
  const TriangleMesh plane = test::grid_plane(20, 0.4, rng, true);
  const ReferenceMesh r = ReferenceMesh::build(plane);
  EvolvingMesh e = test::evolving_copy(plane, r);
  jitter(e, r, rng, 0.4 / 20);
  const double before = quality(e).min_angle;
  RelaxOptions options;
  options.iterations = 40;
  options.ordering = RelaxOrdering::colored;
  options.sliver_guard_deg = 25.0;
  options.polish_below_deg = 0.0;
  relax(e, r, options);
  EXPECT_GE(quality(e).min_angle, std::min(25.0, before) - 1e-9) << "start " << before;
  expect_on_reference(e, r);
}

// Polishing widens the thin triangles that a (here deliberately tiny) Lloyd step leaves behind.
TEST(Relax, PolishWidensThinTriangles) {
  Rng rng(37);
  const TriangleMesh plane = test::grid_plane(20, 0.45, rng, true);
  const ReferenceMesh r = ReferenceMesh::build(plane);
  EvolvingMesh start = test::evolving_copy(plane, r);
  jitter(start, r, rng, 0.45 / 20);
  auto run = [&](double polish) {
    EvolvingMesh e = start;
    RelaxOptions options;
    options.iterations = 1;
    options.over_relaxation = 0.01;
    options.sliver_guard_deg = 0.0;
    options.polish_below_deg = polish;
    const RelaxStats stats = relax(e, r, options);
    expect_on_reference(e, r);
    EXPECT_EQ(inverted_faces(e, r), 0);
    EXPECT_TRUE(e.mesh.check().empty());
    return std::pair{quality(e), stats.polished};
  };
  const auto [plain, none] = run(0.0);
  const auto [polished, moves] = run(30.0);
  EXPECT_EQ(none, 0U);
  EXPECT_GT(moves, 10U);
  ASSERT_LT(plain.min_angle, 20.0);
  EXPECT_GT(polished.min_angle, plain.min_angle + 5.0) << plain.min_angle << " -> " << polished.min_angle;
  EXPECT_GT(polished.mean_min_angle, plain.mean_min_angle);
}

// The CVT weight ρ = d² keeps an areal vertex density ∝ d (ALGORITHM.md §9): a start sampled
// twice as densely where d = 2 keeps its ratio, while ρ = d lets it drift towards √2 and a
// uniform weight towards 1.
TEST(Relax, DensityRatioIsKeptWithExponentTwo) {
  Rng rng(3);
  // 10 columns on x in [0, 0.5] and 20 on [0.5, 1]: twice the vertices per area on the right.
  TriangleMesh plane = test::grid_plane(30, 0.0, rng, true);
  for (Vec3& p : plane.positions) {
    const double u = p.x * 30.0;
    p.x = u <= 10.0 ? 0.05 * u : 0.5 + 0.025 * (u - 10.0);
  }
  ReferenceMesh r = ReferenceMesh::build(plane);
  for (Index v = 0; v < r.num_vertices(); ++v) r.density[v] = r.positions[v].x > 0.5 + 1e-9 ? 2.0 : 1.0;
  auto ratio = [](const EvolvingMesh& e) {
    // Vertices in two windows of equal area (each holding whole grid columns at the start).
    int dense = 0, sparse = 0;
    for (const Vec3& p : e.positions) {
      if (p.y < 0.1 || p.y > 0.9) continue;
      if (p.x > 0.6125 && p.x < 0.9125) ++dense;
      if (p.x > 0.125 && p.x < 0.425) ++sparse;
    }
    return static_cast<double>(dense) / sparse;
  };
  auto ratio_after = [&](double exponent) {
    EvolvingMesh e = test::evolving_copy(plane, r);
    RelaxOptions options;
    options.iterations = 100;
    options.density_exponent = exponent;
    relax(e, r, options);
    return ratio(e);
  };
  const double start = ratio(test::evolving_copy(plane, r));
  const double r0 = ratio_after(0.0);
  const double r1 = ratio_after(1.0);
  const double r2 = ratio_after(2.0);
  EXPECT_NEAR(start, 2.0, 1e-12);
  EXPECT_NEAR(r2, 2.0, 0.15) << "exponent 2";
  // Measured: 1.62, 1.80, 1.91 for exponents 0, 1, 2 after 100 iterations.
  EXPECT_LT(r0, r1 - 0.05) << "exponent 0: " << r0 << ", exponent 1: " << r1;
  EXPECT_LT(r1, r2 - 0.05) << "exponent 1: " << r1 << ", exponent 2: " << r2;
}

// Jacobi updates or colour classes, and per-vertex work: 1, 2 and 3 threads give the same bits.
TEST_P(RelaxOrderings, ThreadCountDoesNotChangeTheResult) {
  Rng rng(1);
  const TriangleMesh torus = shapes::uv_torus(1.0, 0.4, 48, 24);
  ReferenceMesh r = ReferenceMesh::build(torus);
  for (Index v = 0; v < r.num_vertices(); ++v) r.density[v] = 1.0 + 0.5 * std::sin(3.0 * r.positions[v].x);
  EvolvingMesh start = test::evolving_copy(torus, r);
  jitter(start, r, rng, 0.05);
  std::vector<EvolvingMesh> results;
  std::vector<RelaxStats> stats;
  for (int threads : {1, 2, 3}) {
    EvolvingMesh e = start;
    RelaxOptions options;
    options.iterations = 20;
    options.threads = threads;
    options.ordering = GetParam();
    options.over_relaxation = 1.5;
    stats.push_back(relax(e, r, options));
    results.push_back(std::move(e));
  }
  for (std::size_t k = 1; k < results.size(); ++k) {
    ASSERT_EQ(results[k].refs.size(), results[0].refs.size());
    int different = 0;
    for (std::size_t v = 0; v < results[0].refs.size(); ++v)
      different += same_point(results[k].refs[v], results[0].refs[v]) ? 0 : 1;
    EXPECT_EQ(different, 0) << "threads " << k + 1;
    EXPECT_EQ(results[k].mesh.triangles(), results[0].mesh.triangles());
    EXPECT_EQ(stats[k].moves, stats[0].moves);
    EXPECT_EQ(stats[k].flips, stats[0].flips);
    EXPECT_EQ(stats[k].mean_step_over_edge, stats[0].mean_step_over_edge);
  }
  EXPECT_GT(stats[0].moves, 0U);
}

TEST(Relax, ProgressCanCancel) {
  Rng rng(2);
  const TriangleMesh plane = test::grid_plane(8, 0.2, rng, true);
  const ReferenceMesh r = ReferenceMesh::build(plane);
  EvolvingMesh e = test::evolving_copy(plane, r);
  RelaxOptions options;
  int calls = 0;
  options.progress = [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 100);
    EXPECT_EQ(done, calls);
    return done < 3;
  };
  const RelaxStats stats = relax(e, r, options);
  EXPECT_EQ(stats.iterations_done, 3);
  EXPECT_EQ(calls, 3);
  expect_on_reference(e, r);
}

TEST(Relax, RejectsBadInput) {
  Rng rng(2);
  const TriangleMesh plane = test::grid_plane(4, 0.0, rng, false);
  const ReferenceMesh r = ReferenceMesh::build(plane);
  EvolvingMesh e = test::evolving_copy(plane, r);
  RelaxOptions bad_iterations;
  bad_iterations.iterations = -1;
  EXPECT_THROW(relax(e, r, bad_iterations), InvalidOptions);
  RelaxOptions bad_threads;
  bad_threads.threads = -2;
  EXPECT_THROW(relax(e, r, bad_threads), InvalidOptions);
  for (double angle : {-1.0, 60.0, std::nan("")}) {
    RelaxOptions bad_guard;
    bad_guard.sliver_guard_deg = angle;
    EXPECT_THROW(relax(e, r, bad_guard), InvalidOptions) << angle;
    RelaxOptions bad_polish;
    bad_polish.polish_below_deg = angle;
    EXPECT_THROW(relax(e, r, bad_polish), InvalidOptions) << angle;
  }
  for (double omega : {0.0, -1.0, 2.0, std::nan("")}) {
    RelaxOptions bad_omega;
    bad_omega.over_relaxation = omega;
    EXPECT_THROW(relax(e, r, bad_omega), InvalidOptions) << omega;
  }
  EvolvingMesh wrong = e;
  wrong.refs.pop_back();
  EXPECT_THROW(relax(wrong, r, {}), InvalidInput);
  EvolvingMesh outside = e;
  outside.refs[3].face = r.num_faces() + 5;
  EXPECT_THROW(relax(outside, r, {}), InvalidInput);
}

}  // namespace
}  // namespace isoremesh
