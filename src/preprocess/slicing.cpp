// Lazy mesh slicing (ALGORITHM.md §11): cut points on the edges from the planes of a regular grid,
// then a Delaunay re-triangulation of each face's polygon (its corners and the cut points on its
// sides), with validity decided combinatorially.
#include "preprocess/slicing.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "isoremesh/errors.h"

namespace isoremesh {

namespace {

using Bary = std::array<double, 3>;

// One point of a face polygon: the corners and the cut points on the sides, in counter-clockwise
// (cyclic) order. `sides` has bit k set when the point lies on side k (corner k to corner k+1):
// a corner lies on two sides, a cut point on one.
struct PolygonPoint {
  Index vertex;
  Bary bary;
  std::array<double, 2> xy;
  unsigned sides;
  int side;  // the side that runs from this point to the next one
};

// Triangulates a convex polygon whose points lie on the three sides of a triangle, given in
// counter-clockwise order. Three points make a proper triangle unless they lie on one side, which
// decides every step without arithmetic; the flattened coordinates only choose the Delaunay
// triangulation among the valid ones (Lawson flips with a relative in-circle tolerance).
class PolygonTriangulator {
 public:
  const std::vector<std::array<std::uint32_t, 3>>& run(const std::vector<PolygonPoint>& points,
                                                       const std::array<std::uint32_t, 3>& corners) {
    points_ = &points;
    const auto n = static_cast<std::uint32_t>(points.size());
    tris_.clear();
    tris_.push_back({corners[0], corners[1], corners[2]});
    succ_.assign(n, 0);
    seg_tri_.assign(n, 0);
    for (int k = 0; k < 3; ++k) succ_[corners[k]] = corners[(k + 1) % 3];

    // Insert the cut points side by side, in order: each splits the triangle holding the
    // boundary segment it lies on into two, both proper (the third vertex is off that side).
    for (int k = 0; k < 3; ++k) {
      std::uint32_t cur = corners[k];
      const std::uint32_t next = corners[(k + 1) % 3];
      for (std::uint32_t p = cur + 1; p != (next == 0 ? n : next); ++p) {
        const std::uint32_t t = seg_tri_[cur];
        const auto& v = tris_[t];
        int j = 0;
        while (!(v[j] == cur && v[(j + 1) % 3] == next)) ++j;
        const std::uint32_t w = v[(j + 2) % 3];
        tris_[t] = {cur, p, w};
        const auto u = static_cast<std::uint32_t>(tris_.size());
        tris_.push_back({p, next, w});
        if (succ_[next] == w) seg_tri_[next] = u;
        seg_tri_[cur] = t;
        seg_tri_[p] = u;
        succ_[cur] = p;
        succ_[p] = next;
        cur = p;
      }
    }
    legalize(n);
    return tris_;
  }

 private:
  static std::uint64_t key(std::uint32_t a, std::uint32_t b) { return (std::uint64_t{a} << 32) | b; }

  [[nodiscard]] bool collinear(std::uint32_t a, std::uint32_t b, std::uint32_t c) const {
    const auto& p = *points_;
    return (p[a].sides & p[b].sides & p[c].sides) != 0;
  }

  // d strictly inside the circumcircle of the counter-clockwise triangle (a, b, c).
  [[nodiscard]] bool in_circle(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) const {
    const auto& p = *points_;
    const double adx = p[a].xy[0] - p[d].xy[0], ady = p[a].xy[1] - p[d].xy[1];
    const double bdx = p[b].xy[0] - p[d].xy[0], bdy = p[b].xy[1] - p[d].xy[1];
    const double cdx = p[c].xy[0] - p[d].xy[0], cdy = p[c].xy[1] - p[d].xy[1];
    const double al = adx * adx + ady * ady, bl = bdx * bdx + bdy * bdy, cl = cdx * cdx + cdy * cdy;
    const double det =
        al * (bdx * cdy - cdx * bdy) + bl * (cdx * ady - adx * cdy) + cl * (adx * bdy - bdx * ady);
    const double permanent = al * (std::abs(bdx * cdy) + std::abs(cdx * bdy)) +
                             bl * (std::abs(cdx * ady) + std::abs(adx * cdy)) +
                             cl * (std::abs(adx * bdy) + std::abs(bdx * ady));
    return det > 1e-12 * permanent;
  }

  [[nodiscard]] std::uint32_t third(std::uint32_t t, std::uint32_t x, std::uint32_t y) const {
    const auto& v = tris_[t];
    for (int j = 0; j < 3; ++j)
      if (v[j] == x && v[(j + 1) % 3] == y) return v[(j + 2) % 3];
    return v[0];  // unreachable: the edge map is kept consistent
  }

  void legalize(std::uint32_t n) {
    if (tris_.size() < 2) return;
    edges_.reset(n);
    stack_.clear();
    for (std::uint32_t t = 0; t < tris_.size(); ++t)
      for (int j = 0; j < 3; ++j) {
        const std::uint32_t x = tris_[t][j], y = tris_[t][(j + 1) % 3];
        edges_.set(x, y, t);
        if (x < y) stack_.push_back({x, y});
      }
    // Lawson flips terminate in exact arithmetic; the tolerance and this cap keep round-off from
    // making them cycle.
    std::size_t budget = 20 * static_cast<std::size_t>(n) * n + 100;
    while (!stack_.empty() && budget > 0) {
      const auto [x, y] = stack_.back();
      stack_.pop_back();
      const std::uint32_t t1 = edges_.get(x, y), t2 = edges_.get(y, x);
      if (t1 == kNone || t2 == kNone) continue;  // a boundary or flipped-away edge
      const std::uint32_t a = third(t1, x, y), b = third(t2, y, x);
      if (collinear(a, x, b) || collinear(b, y, a) || !in_circle(x, y, a, b)) continue;
      --budget;
      // (x, y, a) and (y, x, b) become (a, x, b) and (b, y, a).
      tris_[t1] = {a, x, b};
      tris_[t2] = {b, y, a};
      edges_.set(x, y, kNone);
      edges_.set(y, x, kNone);
      edges_.set(x, b, t1);
      edges_.set(b, a, t1);
      edges_.set(y, a, t2);
      edges_.set(a, b, t2);
      for (const auto& e : {std::array{a, x}, std::array{x, b}, std::array{b, y}, std::array{y, a}})
        stack_.push_back({std::min(e[0], e[1]), std::max(e[0], e[1])});
    }
  }

  const std::vector<PolygonPoint>* points_ = nullptr;
  std::vector<std::array<std::uint32_t, 3>> tris_;
  std::vector<std::uint32_t> succ_;
  std::vector<std::uint32_t> seg_tri_;
  // Directed edge -> triangle: a dense table for the usual small polygons, a hash map for the
  // rare long needles.
  class EdgeMap {
   public:
    void reset(std::uint32_t n) {
      n_ = n;
      dense_ = n <= 256;
      if (dense_) {
        table_.assign(static_cast<std::size_t>(n) * n, kNone);
      } else {
        map_.clear();
      }
    }
    void set(std::uint32_t a, std::uint32_t b, std::uint32_t t) {
      if (dense_) {
        table_[static_cast<std::size_t>(a) * n_ + b] = t;
      } else if (t == kNone) {
        map_.erase(key(a, b));
      } else {
        map_[key(a, b)] = t;
      }
    }
    [[nodiscard]] std::uint32_t get(std::uint32_t a, std::uint32_t b) const {
      if (dense_) return table_[static_cast<std::size_t>(a) * n_ + b];
      const auto it = map_.find(key(a, b));
      return it == map_.end() ? kNone : it->second;
    }

   private:
    std::uint32_t n_ = 0;
    bool dense_ = true;
    std::vector<std::uint32_t> table_;
    std::unordered_map<std::uint64_t, std::uint32_t> map_;
  };
  static constexpr std::uint32_t kNone = ~std::uint32_t{0};
  EdgeMap edges_;
  std::vector<std::array<std::uint32_t, 2>> stack_;
};

}  // namespace

double slice_spacing_for_budget(double area, std::size_t vertices, double relative) {
  if (!(area > 0.0) || vertices == 0) return 0.0;
  return relative * std::sqrt(2.0 * area / (std::numbers::sqrt3 * static_cast<double>(vertices)));
}

ReferenceMesh slice_mesh(const ReferenceMesh& reference, const SliceOptions& options, SliceStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const ReferenceMesh& R = reference;
  const Index nf = R.num_faces();
  const Index nv = R.num_vertices();
  SliceStats own_stats;
  SliceStats& s = stats != nullptr ? *stats : own_stats;
  s = SliceStats{};
  s.faces_before = s.faces_after = nf;
  s.vertices_before = s.vertices_after = nv;
  if (!(options.spacing > 0.0) || nf == 0) return R;
  if (!std::isfinite(options.spacing)) throw InvalidOptions("the slicing grid spacing must be finite");
  const double g = options.spacing;
  const double tau = options.tolerance * R.bbox_diagonal;
  s.spacing = g;

  // The grid, centred on the bounding box of the referenced vertices.
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
          std::numeric_limits<double>::max()};
  Vec3 hi = -lo;
  for (Index v = 0; v < nv; ++v) {
    if (R.vertex_face[v] == kInvalidIndex) continue;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], R.positions[v][a]);
      hi[a] = std::max(hi[a], R.positions[v][a]);
    }
  }
  Vec3 origin;
  for (int a = 0; a < 3; ++a) {
    const double extent = hi[a] - lo[a];
    if (extent / g > 1e7)
      throw InvalidOptions(
          fmt::format("the slicing grid spacing {} is too fine for the mesh (extent {})", g, extent));
    origin[a] = lo[a] + 0.5 * (extent - std::floor(extent / g) * g);
  }

  // Cut points per edge, stored once for the half-edge that owns the edge (the boundary one, or
  // the one of the smaller face), ordered by the parameter t from its first corner.
  auto owns = [&](Index fe) { return R.across[fe] == kInvalidIndex || face_of(R.across[fe]) > face_of(fe); };
  std::vector<Index> cut_begin(3 * static_cast<std::size_t>(nf) + 1, 0);
  std::vector<double> cut_t;
  std::vector<Vec3> new_positions;
  std::vector<double> new_density;
  std::vector<double> ts;
  for (Index f = 0; f < nf; ++f) {
    for (int i = 0; i < 3; ++i) {
      const Index fe = face_edge(f, i);
      cut_begin[fe] = static_cast<Index>(cut_t.size());
      if (!owns(fe)) continue;
      const Index u = R.faces[f][static_cast<std::size_t>(i)];
      const Index v = R.faces[f][static_cast<std::size_t>((i + 1) % 3)];
      const Vec3& xu = R.positions[u];
      const Vec3& xv = R.positions[v];
      const double length = distance(xu, xv);
      if (length < options.min_cut_length * g) continue;
      ts.clear();
      for (int a = 0; a < 3; ++a) {
        const double first = std::ceil((std::min(xu[a], xv[a]) - origin[a]) / g);
        const double last = std::floor((std::max(xu[a], xv[a]) - origin[a]) / g);
        for (double k = first; k <= last; k += 1.0) {
          const double plane = origin[a] + k * g;
          const double su = xu[a] - plane;
          const double sv = xv[a] - plane;
          // Only a strict sign change with both distances above τ cuts the edge.
          if ((su > tau && sv < -tau) || (su < -tau && sv > tau)) ts.push_back(su / (su - sv));
        }
      }
      if (ts.empty()) continue;
      std::sort(ts.begin(), ts.end());
      double previous = 0.0;
      bool any = false;
      for (double t : ts) {
        if (!((t - previous) * length > tau && (1.0 - t) * length > tau)) continue;
        cut_t.push_back(t);
        new_positions.push_back(xu + (xv - xu) * t);
        new_density.push_back((1.0 - t) * R.density[u] + t * R.density[v]);
        previous = t;
        any = true;
      }
      if (any) ++s.edges_cut;
    }
  }
  cut_begin[3 * static_cast<std::size_t>(nf)] = static_cast<Index>(cut_t.size());
  // Cut point c of the whole list is vertex nv + c.
  auto cut_range = [&](Index fe) { return std::pair<Index, Index>{cut_begin[fe], cut_begin[fe + 1]}; };

  TriangleMesh mesh;
  mesh.positions = R.positions;
  mesh.positions.insert(mesh.positions.end(), new_positions.begin(), new_positions.end());
  mesh.faces.reserve(nf + 2 * cut_t.size());
  std::vector<Index> parent;
  std::vector<std::array<Bary, 3>> corner_bary;
  std::vector<std::uint8_t> feature;
  parent.reserve(mesh.faces.capacity());
  corner_bary.reserve(mesh.faces.capacity());
  feature.reserve(3 * mesh.faces.capacity());

  std::vector<PolygonPoint> polygon;
  PolygonTriangulator triangulator;
  for (Index f = 0; f < nf; ++f) {
    const Vec3 e1 = R.corner(f, 1) - R.corner(f, 0);
    const Vec3 e2 = R.corner(f, 2) - R.corner(f, 0);
    const double l2 = squared_norm(e1);
    const std::array<std::array<double, 2>, 3> frame{
        std::array<double, 2>{0.0, 0.0}, std::array<double, 2>{1.0, 0.0},
        l2 > 0.0 ? std::array<double, 2>{dot(e1, e2) / l2, norm(cross(e1, e2)) / l2}
                 : std::array<double, 2>{0.0, 0.0}};
    polygon.clear();
    std::array<std::uint32_t, 3> corners{};
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3;
      corners[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(polygon.size());
      Bary b{0.0, 0.0, 0.0};
      b[static_cast<std::size_t>(k)] = 1.0;
      polygon.push_back({R.faces[f][static_cast<std::size_t>(k)], b, frame[static_cast<std::size_t>(k)],
                         (1u << k) | (1u << ((k + 2) % 3)), k});
      // The points on side k, from corner k to corner k+1. The other face of the edge reads the
      // owner's list backwards, with the owner's weights swapped, so both hold the same numbers.
      const Index fe = face_edge(f, k);
      const bool own = owns(fe);
      const auto [first, last] = cut_range(own ? fe : R.across[fe]);
      for (Index c = 0; c < last - first; ++c) {
        const Index index = own ? first + c : last - 1 - c;
        const double t = cut_t[index];
        Bary bc{0.0, 0.0, 0.0};
        bc[static_cast<std::size_t>(k)] = own ? 1.0 - t : t;
        bc[static_cast<std::size_t>(k1)] = own ? t : 1.0 - t;
        const auto& p0 = frame[static_cast<std::size_t>(k)];
        const auto& p1 = frame[static_cast<std::size_t>(k1)];
        const double w1 = bc[static_cast<std::size_t>(k1)], w0 = bc[static_cast<std::size_t>(k)];
        polygon.push_back({nv + index, bc, {w0 * p0[0] + w1 * p1[0], w0 * p0[1] + w1 * p1[1]}, 1u << k, k});
      }
    }
    auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      const std::array<std::uint32_t, 3> local{a, b, c};
      mesh.faces.push_back({polygon[a].vertex, polygon[b].vertex, polygon[c].vertex});
      parent.push_back(f);
      std::array<Bary, 3> cb{};
      for (std::size_t j = 0; j < 3; ++j) {
        const Bary& lb = polygon[local[j]].bary;
        if (R.input_corner_bary.empty()) {
          cb[j] = lb;
        } else {
          const auto& rb = R.input_corner_bary[f];
          for (std::size_t m = 0; m < 3; ++m)
            cb[j][m] = lb[0] * rb[0][m] + lb[1] * rb[1][m] + lb[2] * rb[2][m];
        }
        // A side of the polygon lies on an original edge and inherits its feature flag.
        const std::uint32_t x = local[j], y = local[(j + 1) % 3];
        const bool boundary = y == (x + 1) % polygon.size();
        feature.push_back(boundary ? R.feature[face_edge(f, polygon[x].side)] : std::uint8_t{0});
      }
      corner_bary.push_back(cb);
    };
    if (polygon.size() == 3) {
      emit(0, 1, 2);
      continue;
    }
    for (const auto& t : triangulator.run(polygon, corners)) emit(t[0], t[1], t[2]);
  }

  ReferenceMesh S = ReferenceMesh::build(mesh);
  S.feature = std::move(feature);
  S.density = R.density;
  S.density.insert(S.density.end(), new_density.begin(), new_density.end());
  S.input_vertex = R.input_vertex;
  S.input_vertex.resize(S.positions.size(), kInvalidIndex);
  for (std::size_t k = 0; k < parent.size(); ++k) S.input_face[k] = R.input_face[parent[k]];
  S.input_corner_bary = std::move(corner_bary);
  S.bbox_diagonal = R.bbox_diagonal;
  s.faces_after = S.faces.size();
  s.vertices_after = S.positions.size();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return S;
}

}  // namespace isoremesh
