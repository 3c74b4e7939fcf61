// Relocation by parametrised patches (paper §5 after [SG03]; ALGORITHM.md §10.1): breadth-first
// search over vertex-adjacent faces of R, cut at feature edges; the disk check; Floater's mean
// value parametrisation; u* = Σ β_k u(r_k) located by a stochastic visibility walk; the patch
// cache of §5 "Optimizations".
#include "relax/relocate_patch.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <numeric>

#include "mesh/rng.h"
#include "relax/mean_value_parametrization.h"

namespace isoremesh::relaxation {

namespace {

using Bary = std::array<double, 3>;

constexpr int kMaxFan = 4096;  // guards fan walks against broken adjacency
// A barycentric coordinate at most this counts as zero when looking for other faces holding a point.
constexpr double kOnEdge = 1e-14;
// A parameter-space barycentric coordinate at least -kInside counts as inside.
constexpr double kInside = 1e-12;
// Like the tracer: a point stopped at a barrier is moved this far towards the face centroid.
constexpr double kBarrierStepBack = 1e-9;

int next3(int i) { return i == 2 ? 0 : i + 1; }
int prev3(int i) { return i == 0 ? 2 : i - 1; }
std::size_t su(int i) { return static_cast<std::size_t>(i); }

int corner_of(const ReferenceMesh& r, Index f, Index v) {
  const Triangle& t = r.faces[f];
  return t[0] == v ? 0 : (t[1] == v ? 1 : (t[2] == v ? 2 : -1));
}

double squared_norm(Vec2 a) { return dot(a, a); }

// With cut set, feature edges bound patches like boundary edges do; otherwise only the boundary.
bool is_barrier(const ReferenceMesh& r, Index fe, bool cut) {
  return r.across[fe] == kInvalidIndex || (cut && r.feature[fe] != 0);
}

Bary clamped(Bary b) {
  double sum = 0.0;
  for (double& x : b) {
    x = std::max(x, 0.0);
    sum += x;
  }
  if (!(sum > 0.0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  for (double& x : b) x /= sum;
  return b;
}

// Barycentric coordinates of p in the parameter triangle (a, b, c).
Bary bary2d(Vec2 a, Vec2 b, Vec2 c, Vec2 p) {
  const double area = cross(b - a, c - a);
  return {cross(b - p, c - p) / area, cross(c - p, a - p) / area, cross(a - p, b - p) / area};
}

// Faces around vertex corner (f, c) reachable without crossing a barrier edge, both directions.
template <class Visit>
void for_each_fan_face(const ReferenceMesh& r, Index f, int c, bool cut, const Visit& visit) {
  const Index v = r.faces[f][su(c)];
  // One way: across the edge leaving v (corner c to c+1) ...
  Index g = f;
  int gc = c;
  bool closed = false;
  for (int step = 0; step < kMaxFan; ++step) {
    const Index fe = face_edge(g, gc);
    if (is_barrier(r, fe, cut)) break;
    g = face_of(r.across[fe]);
    if (g == f) {
      closed = true;
      break;
    }
    gc = corner_of(r, g, v);
    if (gc < 0) return;  // broken adjacency
    visit(g);
  }
  if (closed) return;
  // ... and the other way: across the edge arriving at v (corner c−1 to c).
  g = f;
  gc = c;
  for (int step = 0; step < kMaxFan; ++step) {
    const Index fe = face_edge(g, prev3(gc));
    if (is_barrier(r, fe, cut)) break;
    g = face_of(r.across[fe]);
    if (g == f) break;
    gc = corner_of(r, g, v);
    if (gc < 0) return;
    visit(g);
  }
}

// Per-thread scratch for the searches: a generation-stamped mark per reference face, so a search
// costs its own size, not |F|.
struct SearchScratch {
  std::vector<std::uint32_t> mark;
  std::vector<Index> local;  // while assembling: the local face of each marked reference face
  std::uint32_t generation = 0;

  std::uint32_t next_generation(std::size_t num_faces) {
    if (mark.size() < num_faces) {
      mark.resize(num_faces, 0);
      local.resize(num_faces, kInvalidIndex);
    }
    if (++generation == 0) {  // wrapped: forget every old mark
      std::fill(mark.begin(), mark.end(), 0);
      generation = 1;
    }
    return generation;
  }
};

SearchScratch& search_scratch() {
  thread_local SearchScratch scratch;
  return scratch;
}

struct UnionFind {
  std::vector<Index> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), Index{0}); }
  Index find(Index x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Index of the first alias of `aliases` that the patch covers, or -1.
int covered_alias(const CachedPatch& patch, std::span<const SurfacePoint> aliases) {
  for (std::size_t k = 0; k < aliases.size(); ++k)
    if (patch.covers(aliases[k].face)) return static_cast<int>(k);
  return -1;
}

}  // namespace

std::vector<SurfacePoint> surface_point_aliases(const ReferenceMesh& r, const SurfacePoint& p) {
  std::vector<SurfacePoint> out;
  surface_point_aliases(r, p, out);
  return out;
}

void surface_point_aliases(const ReferenceMesh& r, const SurfacePoint& p, std::vector<SurfacePoint>& out) {
  out.assign(1, p);
  int zeros = 0, nonzero = -1;
  for (int i = 0; i < 3; ++i) {
    if (p.bary[su(i)] <= kOnEdge) {
      ++zeros;
    } else {
      nonzero = i;
    }
  }
  if (zeros == 1) {
    int z = 0;
    while (p.bary[su(z)] > kOnEdge) ++z;
    // The point lies on edge (z+1 -> z+2), local edge z+1 of the face.
    const Index fe = face_edge(p.face, next3(z));
    const Index g = r.across[fe];
    if (g == kInvalidIndex) return;
    const Index gf = face_of(g);
    SurfacePoint q{gf, {0.0, 0.0, 0.0}};
    for (int i = 0; i < 3; ++i) {
      if (i == z) continue;
      const int gc = corner_of(r, gf, r.faces[p.face][su(i)]);
      if (gc < 0) return;
      q.bary[su(gc)] = p.bary[su(i)];
    }
    q.bary = clamped(q.bary);
    out.push_back(q);
  } else if (zeros == 2 && nonzero >= 0) {
    const Index v = r.faces[p.face][su(nonzero)];
    auto add = [&](Index g) {
      SurfacePoint q{g, {0.0, 0.0, 0.0}};
      q.bary[su(corner_of(r, g, v))] = 1.0;
      out.push_back(q);
    };
    // Every face around the vertex, across features too: it is the same point of R.
    Index g = p.face;
    int gc = nonzero;
    bool closed = false;
    for (int step = 0; step < kMaxFan; ++step) {
      const Index fe = r.across[face_edge(g, gc)];
      if (fe == kInvalidIndex) break;
      g = face_of(fe);
      if (g == p.face) {
        closed = true;
        break;
      }
      gc = corner_of(r, g, v);
      if (gc < 0) return;
      add(g);
    }
    if (!closed) {
      g = p.face;
      gc = nonzero;
      for (int step = 0; step < kMaxFan; ++step) {
        const Index fe = r.across[face_edge(g, prev3(gc))];
        if (fe == kInvalidIndex) break;
        g = face_of(fe);
        if (g == p.face) break;
        gc = corner_of(r, g, v);
        if (gc < 0) return;
        add(g);
      }
    }
  }
}

void Patch::finish(std::vector<Index> faces) {
  set_reference_faces(std::move(faces));
  // The cache offers first the patch in which a face lies closest to the centre: least distorted.
  std::vector<float> keys(corners.size());
  for (std::size_t t = 0; t < corners.size(); ++t)
    keys[t] = static_cast<float>(norm(parameter_point(static_cast<Index>(t), {1.0 / 3, 1.0 / 3, 1.0 / 3})));
  set_face_keys(std::move(keys));
  const std::size_t bytes = sizeof(Patch) + reference_faces().capacity() * (sizeof(Index) + sizeof(float)) +
                            corners.capacity() * sizeof(corners[0]) + across.capacity() * sizeof(across[0]) +
                            vertices.capacity() * sizeof(Index) + uv.capacity() * sizeof(Vec2) +
                            boundary.capacity() * sizeof(Index);
  set_memory_bytes(bytes);
}

PatchBuilder::PatchBuilder(const ReferenceMesh& reference, const PatchOptions& options)
    : reference_(reference), options_(options), component_faces_(reference.num_faces(), 0) {
  // Edge-connected components of R (across every interior edge, features included).
  const Index nf = reference.num_faces();
  std::vector<Index> component(nf, kInvalidIndex);
  std::vector<Index> stack;
  std::vector<Index> members;
  for (Index f = 0; f < nf; ++f) {
    if (component[f] != kInvalidIndex) continue;
    members.clear();
    stack.push_back(f);
    component[f] = f;
    while (!stack.empty()) {
      const Index g = stack.back();
      stack.pop_back();
      members.push_back(g);
      for (int i = 0; i < 3; ++i) {
        const Index a = reference.across[face_edge(g, i)];
        if (a == kInvalidIndex || component[face_of(a)] != kInvalidIndex) continue;
        component[face_of(a)] = f;
        stack.push_back(face_of(a));
      }
    }
    for (Index g : members) component_faces_[g] = static_cast<Index>(members.size());
  }
}

PatchBuilder::Result PatchBuilder::build(Index start,
                                         std::span<const std::span<const SurfacePoint>> targets) const {
  const ReferenceMesh& r = reference_;
  SearchScratch& scratch = search_scratch();
  const std::size_t nf = r.num_faces();
  const Index cap = std::min(options_.max_faces, std::max<Index>(component_faces_[start], 1));

  // One breadth-first search over faces sharing a vertex (not across barriers), by whole levels,
  // until every goal list has a face seen. Appends the faces to `out`; returns the depth, or -1
  // when the region inside the barriers is exhausted, -2 at the size cap.
  std::vector<Index> found(targets.size(), kInvalidIndex);
  std::vector<Index> level, next;
  auto search = [&](Index from, auto&& seen_all, std::vector<Index>& out) -> int {
    const std::uint32_t gen = scratch.next_generation(nf);
    level.assign(1, from);
    scratch.mark[from] = gen;
    out.push_back(from);
    int depth = 0;
    while (!seen_all()) {
      next.clear();
      for (Index f : level) {
        for (int c = 0; c < 3; ++c) {
          for_each_fan_face(r, f, c, options_.cut_at_features, [&](Index g) {
            if (scratch.mark[g] == gen) return;
            scratch.mark[g] = gen;
            next.push_back(g);
          });
        }
      }
      if (next.empty()) return -1;
      if (out.size() + next.size() > cap) return -2;
      out.insert(out.end(), next.begin(), next.end());
      level.swap(next);
      ++depth;
    }
    return depth;
  };

  // From the start until one face of every target is seen.
  std::vector<Index> faces;
  std::vector<Index> ball;
  auto targets_seen = [&] {
    for (std::size_t k = 0; k < targets.size(); ++k) {
      if (found[k] != kInvalidIndex) continue;
      for (const SurfacePoint& a : targets[k])
        if (scratch.mark[a.face] == scratch.generation) {
          found[k] = a.face;
          break;
        }
      if (found[k] == kInvalidIndex) return false;
    }
    return true;
  };
  const auto failure = [](int d) { return d == -1 ? PatchStatus::unreachable : PatchStatus::too_large; };
  int depth = search(start, targets_seen, ball);
  if (depth < 0) return {nullptr, failure(depth)};
  faces.insert(faces.end(), ball.begin(), ball.end());
  std::vector<Index> first_ball = ball;
  // From each target's face until the start and the other targets are seen: the union is roundish.
  std::vector<Index> goals{start};
  goals.insert(goals.end(), found.begin(), found.end());
  for (std::size_t k = 0; k < found.size(); ++k) {
    if (found[k] == start || std::find(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(k),
                                       found[k]) != found.begin() + static_cast<std::ptrdiff_t>(k))
      continue;  // same ball as one already searched
    auto goals_seen = [&] {
      for (Index g : goals)
        if (scratch.mark[g] != scratch.generation) return false;
      return true;
    };
    ball.clear();
    const int d = search(found[k], goals_seen, ball);
    if (d < 0) return {nullptr, failure(d)};
    depth = std::max(depth, d);
    faces.insert(faces.end(), ball.begin(), ball.end());
  }
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  std::vector<Index> core = faces;

  // The margin: whole rings around the union, stopping at the caps.
  const int rings = options_.margin_rings + (options_.margin_grows_with_depth ? depth : 0);
  const Index margin_cap = std::min(cap, std::max<Index>(component_faces_[start] / 2, 1));
  if (rings > 0 && faces.size() < margin_cap) {
    const std::uint32_t gen = scratch.next_generation(nf);
    for (Index f : faces) scratch.mark[f] = gen;
    std::vector<Index> frontier = faces;
    for (int ring = 0; ring < rings && !frontier.empty(); ++ring) {
      next.clear();
      for (Index f : frontier) {
        for (int c = 0; c < 3; ++c) {
          for_each_fan_face(r, f, c, options_.cut_at_features, [&](Index g) {
            if (scratch.mark[g] == gen) return;
            scratch.mark[g] = gen;
            next.push_back(g);
          });
        }
      }
      if (faces.size() + next.size() > margin_cap) break;
      faces.insert(faces.end(), next.begin(), next.end());
      frontier.swap(next);
    }
    std::sort(faces.begin(), faces.end());
  }
  // Too wide on a thin part (the union wraps around a tube or a handle): the union without the
  // margin, then the search from the start alone.
  Result result = assemble(faces);
  if (result.status == PatchStatus::not_a_disk && faces.size() > core.size()) result = assemble(core);
  if (result.status == PatchStatus::not_a_disk && core.size() > first_ball.size()) {
    std::sort(first_ball.begin(), first_ball.end());
    result = assemble(std::move(first_ball));
  }
  return result;
}

PatchBuilder::Result PatchBuilder::assemble(std::vector<Index> faces) const {
  const ReferenceMesh& r = reference_;
  auto patch = std::make_shared<Patch>();
  const auto nt = static_cast<Index>(faces.size());
  SearchScratch& scratch = search_scratch();
  const std::uint32_t gen = scratch.next_generation(r.num_faces());
  for (Index t = 0; t < nt; ++t) {
    scratch.mark[faces[t]] = gen;
    scratch.local[faces[t]] = t;
  }
  auto local = [&](Index f) { return scratch.mark[f] == gen ? scratch.local[f] : kInvalidIndex; };

  // Adjacency inside the patch; corners glued across interior edges give the local vertices
  // (one per fan of a reference vertex).
  patch->across.resize(nt);
  patch->feature_edges.assign(nt, 0);
  UnionFind corners(3 * static_cast<std::size_t>(nt));
  UnionFind pieces(nt);
  std::size_t interior_halfedges = 0, boundary_edges = 0;
  for (Index t = 0; t < nt; ++t) {
    for (int i = 0; i < 3; ++i) {
      const Index fe = face_edge(faces[t], i);
      Index& a = patch->across[t][su(i)];
      if (r.feature[fe] != 0 && r.across[fe] != kInvalidIndex && !options_.cut_at_features) {
        patch->feature_edges[t] |= static_cast<std::uint8_t>(1U << i);
        patch->interior_features = true;
      }
      if (is_barrier(r, fe, options_.cut_at_features)) {
        a = Patch::kBarrier;
        ++boundary_edges;
        continue;
      }
      const Index g = r.across[fe];
      const Index s = local(face_of(g));
      if (s == kInvalidIndex) {
        a = Patch::kRim;
        ++boundary_edges;
        continue;
      }
      const int j = edge_of(g);
      a = face_edge(s, j);
      ++interior_halfedges;
      // Edge i of t runs corner i -> i+1; edge j of s runs the other way.
      corners.unite(face_edge(t, i), face_edge(s, next3(j)));
      corners.unite(face_edge(t, next3(i)), face_edge(s, j));
      pieces.unite(t, s);
    }
  }
  for (Index t = 1; t < nt; ++t)
    if (pieces.find(t) != pieces.find(0)) return {nullptr, PatchStatus::not_a_disk};
  std::vector<Index> vertex_of_root(3 * static_cast<std::size_t>(nt), kInvalidIndex);
  patch->corners.resize(nt);
  for (Index t = 0; t < nt; ++t) {
    for (int c = 0; c < 3; ++c) {
      const Index root = corners.find(face_edge(t, c));
      if (vertex_of_root[root] == kInvalidIndex) {
        vertex_of_root[root] = static_cast<Index>(patch->vertices.size());
        patch->vertices.push_back(r.faces[faces[t]][su(c)]);
      }
      patch->corners[t][su(c)] = vertex_of_root[root];
    }
  }
  const auto nv = static_cast<Index>(patch->vertices.size());
  const long euler = static_cast<long>(nv) - static_cast<long>(interior_halfedges / 2 + boundary_edges) +
                     static_cast<long>(nt);
  if (euler != 1 || boundary_edges < 3) return {nullptr, PatchStatus::not_a_disk};

  // The boundary loop. Each local vertex is one fan, so a boundary vertex has exactly one
  // outgoing boundary edge (with its face on the left).
  std::vector<Index> next_on_boundary(nv, kInvalidIndex);
  for (Index t = 0; t < nt; ++t) {
    for (int i = 0; i < 3; ++i) {
      const Index a = patch->across[t][su(i)];
      if (a != Patch::kBarrier && a != Patch::kRim) continue;
      Index& n = next_on_boundary[patch->corners[t][su(i)]];
      if (n != kInvalidIndex) return {nullptr, PatchStatus::not_a_disk};
      n = patch->corners[t][su(next3(i))];
    }
  }
  Index first = 0;
  while (next_on_boundary[first] == kInvalidIndex) ++first;
  for (Index v = first;;) {
    patch->boundary.push_back(v);
    v = next_on_boundary[v];
    if (v == kInvalidIndex) return {nullptr, PatchStatus::not_a_disk};
    if (v == first) break;
    if (patch->boundary.size() > boundary_edges) return {nullptr, PatchStatus::not_a_disk};
  }
  if (patch->boundary.size() != boundary_edges) return {nullptr, PatchStatus::not_a_disk};  // several loops

  std::vector<Vec3> positions(nv);
  for (Index v = 0; v < nv; ++v) positions[v] = r.positions[patch->vertices[v]];
  const ParametrizationStatus ps =
      mean_value_parametrization(positions, patch->corners, patch->boundary, patch->uv);
  switch (ps) {
    case ParametrizationStatus::ok:
      break;
    case ParametrizationStatus::degenerate:
    case ParametrizationStatus::singular:
      return {nullptr, PatchStatus::degenerate};
    case ParametrizationStatus::folded:
      return {nullptr, PatchStatus::folded};
  }
  patch->finish(std::move(faces));
  return {std::move(patch), PatchStatus::ok};
}

PatchLocation locate_in_patch(const Patch& patch, Index start, const Bary& from, Vec2 target,
                              std::uint64_t seed) {
  PatchLocation out;
  const auto triangle_bary = [&](Index t, Vec2 p) {
    const auto& c = patch.corners[t];
    return bary2d(patch.uv[c[0]], patch.uv[c[1]], patch.uv[c[2]], p);
  };
  const auto is_face = [](Index a) { return a != Patch::kBarrier && a != Patch::kRim; };
  const Index max_steps = 4 * patch.num_faces() + 16;

  // Stochastic visibility walk: from the current triangle, cross an edge whose line separates it
  // from the target, picked at random among those, so the walk cannot cycle. With feature edges
  // inside the patch the straight segment decides instead whether the target is behind one.
  Rng rng(seed);
  Index t = start;
  bool beyond_boundary = patch.interior_features;
  for (Index step = 0; step < max_steps && !beyond_boundary; ++step) {
    const Bary b = triangle_bary(t, target);
    if (!std::isfinite(b[0]) || !std::isfinite(b[1]) || !std::isfinite(b[2])) return out;
    if (b[0] >= -kInside && b[1] >= -kInside && b[2] >= -kInside) {
      out.kind = PatchLocation::Kind::inside;
      out.face = t;
      out.bary = clamped(b);
      return out;
    }
    const int first = static_cast<int>(rng.below(3));
    Index crossed = kInvalidIndex;
    for (int k = 0; k < 3 && crossed == kInvalidIndex; ++k) {
      const int c = (first + k) % 3;
      if (b[su(c)] >= -kInside) continue;
      const Index a = patch.across[t][su(next3(c))];  // the edge opposite corner c
      if (is_face(a)) crossed = face_of(a);
    }
    if (crossed == kInvalidIndex) {  // every separating edge is on the boundary: outside the convex domain
      beyond_boundary = true;
      break;
    }
    t = crossed;
  }
  if (!beyond_boundary) {
    // The walk did not settle (numerically degenerate triangles): scan the patch.
    for (Index s = 0; s < patch.num_faces(); ++s) {
      const Bary b = triangle_bary(s, target);
      if (b[0] >= -kInside && b[1] >= -kInside && b[2] >= -kInside) {
        out.kind = PatchLocation::Kind::inside;
        out.face = s;
        out.bary = clamped(b);
        return out;
      }
    }
    return out;
  }

  // The target is outside the domain, or behind a feature: follow the segment from the start to
  // see which edge it crosses. A barrier stops the move there; the rim means the patch is too small.
  t = start;
  Bary b = clamped(from);
  const Vec2 p0 = patch.parameter_point(start, b);
  Vec2 p = p0;
  for (Index step = 0; step < max_steps; ++step) {
    const Bary bt = triangle_bary(t, target);
    b = triangle_bary(t, p);
    double s = 1.0;
    int exit = -1;
    for (int c = 0; c < 3; ++c) {
      if (!(bt[su(c)] < 0.0) || !(bt[su(c)] < b[su(c)])) continue;
      const double sc = std::max(b[su(c)], 0.0) / (b[su(c)] - bt[su(c)]);
      if (sc < s) {
        s = sc;
        exit = c;
      }
    }
    if (exit < 0) {  // reaches the target in t after all (round-off at an edge)
      out.kind = PatchLocation::Kind::inside;
      out.face = t;
      out.bary = clamped(bt);
      return out;
    }
    p = p + s * (target - p);
    const int edge = next3(exit);
    const Index a = patch.across[t][su(edge)];
    if (is_face(a) && (patch.feature_edges[t] & (1U << edge)) == 0) {
      t = face_of(a);
      continue;
    }
    if (a == Patch::kRim) {
      out.kind = PatchLocation::Kind::outside;
      return out;
    }
    Bary at = triangle_bary(t, p);
    at[su(exit)] = 0.0;
    at = clamped(at);
    for (double& x : at) x = (1.0 - kBarrierStepBack) * x + kBarrierStepBack / 3.0;
    out.kind = PatchLocation::Kind::barrier;
    out.face = t;
    out.bary = at;
    out.moved = norm(p - p0) > kInside;
    return out;
  }
  return out;
}

namespace {

double square(double x) { return x * x; }

// Per-thread buffers of a request: the aliases of the two neighbours' surface points and their faces.
struct RequestScratch {
  std::array<std::vector<SurfacePoint>, 2> aliases;
  std::array<std::vector<Index>, 2> faces;
};

RequestScratch& request_scratch() {
  thread_local RequestScratch scratch;
  return scratch;
}

// Per thread: the patches built in the current batch (Relocator::begin_batch) of one relocator,
// valid while no publish() has happened since the batch began.
struct BatchPatches {
  std::uint64_t owner = 0;  // PatchRelocator::instance_ (not an address, which a later one may reuse)
  std::uint64_t generation = 0;
  std::vector<std::shared_ptr<const CachedPatch>> patches;
};

BatchPatches& batch_patches() {
  thread_local BatchPatches batch;
  return batch;
}

// The order of a staged patch: a hash of the request it was built for (a patch is a function of
// its request), so the order of publication does not depend on which thread built it first.
std::uint64_t request_key(const RelocationRequest& q) {
  std::uint64_t key = 0x243f6a8885a308d3ULL;
  auto mix = [&key](std::uint64_t x) { key ^= x + 0x9e3779b97f4a7c15ULL + (key << 6U) + (key >> 2U); };
  for (const SurfacePoint& p : q.refs) {
    mix(p.face);
    for (double b : p.bary) mix(std::bit_cast<std::uint64_t>(b));
  }
  return key;
}

class PatchRelocator final : public Relocator {
 public:
  PatchRelocator(const ReferenceMesh& reference, const PatchOptions& options)
      : reference_(reference),
        options_(options),
        builder_(reference, options),
        cache_(reference.num_faces(), options.cache_bytes, options.evict_fraction) {}

  [[nodiscard]] Relocation relocate(const RelocationRequest& q) const override {
    Relocation out;
    out.point = q.refs[0];
    const ReferenceMesh& r = reference_;
    for (const SurfacePoint& p : q.refs)
      if (p.face >= r.num_faces()) return out;
    const Index start = q.refs[0].face;
    RequestScratch& w = request_scratch();
    for (std::size_t k = 0; k < 2; ++k) {
      surface_point_aliases(r, q.refs[k + 1], w.aliases[k]);
      w.faces[k].clear();
      for (const SurfacePoint& a : w.aliases[k]) w.faces[k].push_back(a.face);
    }
    const std::array<std::span<const SurfacePoint>, 2> targets{w.aliases[0], w.aliases[1]};
    const std::array<std::span<const Index>, 2> groups{w.faces[0], w.faces[1]};

    // The request's parameter points in the patch found: u[0] for v, u[1], u[2] for the others.
    std::array<Vec2, 3> u{};
    Index t0 = kInvalidIndex;
    auto accept = [&](const CachedPatch& cp, Index local, std::span<const PatchCache::GroupHit> hits) {
      const auto& patch = static_cast<const Patch&>(cp);
      const double r2 = square(std::max(options_.reuse_radius, patch.own_radius));
      u[0] = patch.parameter_point(local, q.refs[0].bary);
      if (squared_norm(u[0]) > r2) return false;
      for (std::size_t k = 0; k < 2; ++k) {
        u[k + 1] = patch.parameter_point(hits[k].local, targets[k][hits[k].member].bary);
        if (squared_norm(u[k + 1]) > r2) return false;
      }
      t0 = local;
      return true;
    };
    std::shared_ptr<const CachedPatch> cached = cache_.find(start, groups, accept);
    // Staged: the patches this batch built itself (newest first), which the cache holds back.
    BatchPatches& batch = batch_patches();
    const bool batch_valid = options_.staged && batch.owner == instance_ &&
                             batch.generation == generation_.load(std::memory_order_relaxed);
    if (!cached && batch_valid) {
      for (auto it = batch.patches.rbegin(); it != batch.patches.rend() && !cached; ++it) {
        const Index local = (*it)->local_face(start);
        if (local == kInvalidIndex) continue;
        std::array<PatchCache::GroupHit, 2> hits{};
        bool covered = true;
        for (std::size_t g = 0; g < 2 && covered; ++g) {
          for (std::size_t m = 0; m < groups[g].size() && hits[g].local == kInvalidIndex; ++m)
            hits[g] = PatchCache::GroupHit{(*it)->local_face(groups[g][m]), m};
          covered = hits[g].local != kInvalidIndex;
        }
        if (covered && accept(**it, local, hits)) cached = *it;
      }
    }
    // A cached patch may still be too small for this target: then build one around it.
    for (int attempt = 0; attempt < 2; ++attempt) {
      const bool from_cache = cached != nullptr;
      if (!from_cache) {
        misses_.fetch_add(1, std::memory_order_relaxed);
        PatchBuilder::Result built = builder_.build(start, targets);
        if (built.status == PatchStatus::unreachable) {
          // A neighbour's surface point lies beyond a feature or boundary edge of a cut patch:
          // like the tracer at a barrier right at the start, v stays.
          out.status = RelocationStatus::blocked;
          out.hit_barrier = true;
          return out;
        }
        if (!built.patch) {
          failures_.fetch_add(1, std::memory_order_relaxed);
          return out;
        }
        Patch& patch = *built.patch;
        t0 = patch.local_face(start);
        u[0] = patch.parameter_point(t0, q.refs[0].bary);
        double r2 = squared_norm(u[0]);
        for (std::size_t k = 0; k < 2; ++k) {
          const SurfacePoint& a = targets[k][su(covered_alias(patch, targets[k]))];
          u[k + 1] = patch.parameter_point(patch.local_face(a.face), a.bary);
          r2 = std::max(r2, squared_norm(u[k + 1]));
        }
        patch.own_radius = std::sqrt(r2);  // set before it is shared: immutable from here on
        cached = std::move(built.patch);
        if (options_.staged) {
          cache_.stage(cached, request_key(q));
          if (batch_valid) batch.patches.push_back(cached);
        } else {
          cache_.insert(cached);
        }
      }
      const auto& patch = static_cast<const Patch&>(*cached);
      const Vec2 target = q.beta[0] * u[0] + q.beta[1] * u[1] + q.beta[2] * u[2];
      // Reproducible walk choices: seeded by the request, not by the thread.
      std::uint64_t seed = start;
      for (double b : q.refs[0].bary)
        seed = seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(b * 0x1p52);
      const PatchLocation at = locate_in_patch(patch, t0, q.refs[0].bary, target, seed);
      if (at.kind == PatchLocation::Kind::outside && from_cache) {
        cached.reset();  // retry with a patch built around this target
        continue;
      }
      if (from_cache) hits_.fetch_add(1, std::memory_order_relaxed);
      switch (at.kind) {
        case PatchLocation::Kind::inside:
          out.point = SurfacePoint{patch.reference_faces()[at.face], at.bary};
          out.status = RelocationStatus::moved;
          return out;
        case PatchLocation::Kind::barrier:
          out.hit_barrier = true;
          if (at.moved) {
            out.point = SurfacePoint{patch.reference_faces()[at.face], at.bary};
            out.status = RelocationStatus::moved;
          } else {
            out.status = RelocationStatus::blocked;
          }
          return out;
        case PatchLocation::Kind::outside:
        case PatchLocation::Kind::failed:
          return out;
      }
    }
    return out;
  }

  void publish() override {
    if (!options_.staged) return;
    cache_.publish();
    generation_.fetch_add(1, std::memory_order_relaxed);  // the batches' own patches are in the cache now
  }
  void begin_batch() const override {
    if (!options_.staged) return;
    BatchPatches& batch = batch_patches();
    batch.owner = instance_;
    batch.generation = generation_.load(std::memory_order_relaxed);
    batch.patches.clear();
  }
  [[nodiscard]] std::size_t publish_interval() const override {
    return options_.staged ? options_.publish_interval : 0;
  }

  [[nodiscard]] RelocatorStats stats() const override {
    const PatchCacheStats c = cache_.stats();
    RelocatorStats s;
    s.cache_hits = hits_.load(std::memory_order_relaxed);
    s.cache_misses = misses_.load(std::memory_order_relaxed);
    s.cache_evictions = c.evictions;
    s.cache_patches = c.patches;
    s.cache_bytes = c.bytes;
    s.cache_peak_bytes = c.peak_bytes;
    s.patch_failures = failures_.load(std::memory_order_relaxed);
    return s;
  }

 private:
  const ReferenceMesh& reference_;
  PatchOptions options_;
  PatchBuilder builder_;
  // The cache and the counters are shared by all threads and internally synchronised.
  mutable PatchCache cache_;
  mutable std::atomic<std::size_t> hits_{0};
  mutable std::atomic<std::size_t> misses_{0};
  mutable std::atomic<std::size_t> failures_{0};
  std::atomic<std::uint64_t> generation_{0};  // publications so far
  const std::uint64_t instance_ = next_instance();

  static std::uint64_t next_instance() {
    static std::atomic<std::uint64_t> count{0};
    return count.fetch_add(1, std::memory_order_relaxed) + 1;
  }
};

}  // namespace

std::unique_ptr<Relocator> make_patch_relocator(const ReferenceMesh& reference, const PatchOptions& options) {
  return std::make_unique<PatchRelocator>(reference, options);
}

}  // namespace isoremesh::relaxation
