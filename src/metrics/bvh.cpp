// Exact point-to-triangle distance [Ericson, Real-Time Collision Detection, §5.1.5: Voronoi
// regions of the vertices, edges and face] and a bounding-volume hierarchy over triangles
// (median split on centroids along the widest axis) for closest-point queries, as Metro's
// error measure needs (§12). Boxes and triangles are double precision, stored in leaf order.
#include <fmt/format.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

#include "isoremesh/metrics.h"
#include "metrics/edge_table.h"

namespace isoremesh {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = squared_norm(ab);
  if (!(len2 > 0.0)) return a;
  const double t = std::clamp(dot(p - a, ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

// Ericson's region walk for a triangle known to be non-degenerate.
Vec3 closest_point_regular(const Vec3& p, const Vec3& a, const Vec3& ab, const Vec3& ac) {
  const Vec3 ap = p - a;
  const double d1 = dot(ab, ap);
  const double d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;  // vertex region a

  const Vec3 b = a + ab;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp);
  const double d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;  // vertex region b

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;  // edge ab

  const Vec3 c = a + ac;
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp);
  const double d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;  // vertex region c

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;  // edge ac

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {  // edge bc
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return b + w * (c - b);
  }
  const double inv = 1.0 / (va + vb + vc);  // face region
  return a + (vb * inv) * ab + (vc * inv) * ac;
}

// A triangle whose area is negligible against its longest side is treated as its sides: the
// face-region formula divides by |ab x ac|^2.
bool is_degenerate(const Vec3& ab, const Vec3& ac) {
  const Vec3 bc = ac - ab;
  const double l2 = std::max({squared_norm(ab), squared_norm(ac), squared_norm(bc)});
  return !(norm(cross(ab, ac)) > 1e-12 * l2);
}

Vec3 closest_point_degenerate(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const std::array<Vec3, 3> candidates{closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c),
                                       closest_point_on_segment(p, c, a)};
  std::size_t best = 0;
  double best_d2 = squared_norm(p - candidates[0]);
  for (std::size_t i = 1; i < 3; ++i) {
    const double d2 = squared_norm(p - candidates[i]);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return candidates[best];
}

struct Box {
  Vec3 lo{kInf, kInf, kInf};
  Vec3 hi{-kInf, -kInf, -kInf};

  void extend(const Vec3& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  void extend(const Box& b) {
    extend(b.lo);
    extend(b.hi);
  }
  [[nodiscard]] double squared_distance(const Vec3& p) const {
    const double dx = std::max({lo.x - p.x, 0.0, p.x - hi.x});
    const double dy = std::max({lo.y - p.y, 0.0, p.y - hi.y});
    const double dz = std::max({lo.z - p.z, 0.0, p.z - hi.z});
    return dx * dx + dy * dy + dz * dz;
  }
};

// Whether the BVH takes triangle t of mesh: valid indices and finite corners.
bool is_usable(const TriangleMesh& mesh, const Triangle& t) {
  return metrics::classify_face(t, mesh.positions.size()) != metrics::FaceKind::kInvalidIndex &&
         is_finite(mesh.positions[t[0]]) && is_finite(mesh.positions[t[1]]) &&
         is_finite(mesh.positions[t[2]]);
}

}  // namespace

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  if (is_degenerate(ab, ac)) return closest_point_degenerate(p, a, b, c);
  return closest_point_regular(p, a, ab, ac);
}

struct TriangleBvh::Impl {
  struct Node {
    std::array<double, 3> lo{};
    std::array<double, 3> hi{};
    std::uint32_t first = 0;  // leaf: first triangle; inner: right child (left child is this + 1)
    std::uint32_t count = 0;  // leaf: number of triangles; inner: 0

    void set_box(const Box& b) {
      lo = {b.lo.x, b.lo.y, b.lo.z};
      hi = {b.hi.x, b.hi.y, b.hi.z};
    }
    [[nodiscard]] double squared_distance(const Vec3& p) const {
      // lo <= hi, so at most one of the two differences per axis is positive.
      const double dx = std::max(std::max(lo[0] - p.x, p.x - hi[0]), 0.0);
      const double dy = std::max(std::max(lo[1] - p.y, p.y - hi[1]), 0.0);
      const double dz = std::max(std::max(lo[2] - p.z, p.z - hi[2]), 0.0);
      return dx * dx + dy * dy + dz * dz;
    }
  };
  struct Tri {
    Vec3 a, ab, ac;
    Vec3 unit_normal;  // zero for a degenerate triangle
    Index face;
    bool degenerate;
  };
  static constexpr std::uint32_t kLeafSize = 4;

  std::vector<Node> nodes;
  std::vector<Tri> tris;
  std::vector<std::uint32_t> slot_of_face;  // face -> index in tris, or ~0 if left out
  std::vector<std::uint32_t> parent;        // node -> parent node (root: 0)
  std::vector<std::uint32_t> leaf_of_slot;  // index in tris -> its leaf node

  [[nodiscard]] Vec3 closest_on(const Tri& t, const Vec3& p) const {
    if (t.degenerate) return closest_point_degenerate(p, t.a, t.a + t.ab, t.a + t.ac);
    return closest_point_regular(p, t.a, t.ab, t.ac);
  }

  // A triangle during construction: moved with the partitioning, so that every level scans and
  // partitions contiguous memory (the tree is the one an index permutation would give).
  struct Prim {
    Vec3 centroid;
    Box box;
    std::uint32_t id;
  };

  // Node counts of subtrees by triangle count. A subtree's layout depends only on its size (the
  // median split halves it), and the sizes that occur are few (at most two per depth).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subtree_nodes_memo;
  std::uint32_t subtree_nodes(std::uint32_t m) {
    for (const auto& [size, count] : subtree_nodes_memo)
      if (size == m) return count;
    const std::uint32_t count = m <= kLeafSize ? 1 : 1 + subtree_nodes(m / 2) + subtree_nodes(m - m / 2);
    subtree_nodes_memo.emplace_back(m, count);
    return count;
  }
  [[nodiscard]] std::uint32_t known_subtree_nodes(std::uint32_t m) const {
    for (const auto& [size, count] : subtree_nodes_memo)
      if (size == m) return count;
    return 0;  // not reached: subtree_nodes(n) visited every size
  }

  // Builds the subtree of prims[begin, end) into nodes[index, index + subtree_nodes(end - begin))
  // in depth-first order (left child index + 1, right child after the left subtree), so that
  // subtrees can be built concurrently and the tree is the same for any thread count.
  void build(std::vector<Prim>& prims, std::uint32_t begin, std::uint32_t end, std::uint32_t index,
             bool concurrent) {
    if (end - begin <= kLeafSize) {
      Box box;
      for (std::uint32_t i = begin; i < end; ++i) box.extend(prims[i].box);
      nodes[index].set_box(box);
      nodes[index].first = begin;
      nodes[index].count = end - begin;
      for (std::uint32_t i = begin; i < end; ++i) leaf_of_slot[i] = index;
      return;
    }
    Box centroid_box;
    for (std::uint32_t i = begin; i < end; ++i) centroid_box.extend(prims[i].centroid);
    const Vec3 extent = centroid_box.hi - centroid_box.lo;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(prims.begin() + begin, prims.begin() + mid, prims.begin() + end,
                     [&](const Prim& x, const Prim& y) {
                       const double cx = x.centroid[axis];
                       const double cy = y.centroid[axis];
                       return cx < cy || (cx == cy && x.id < y.id);
                     });
    const std::uint32_t left = index + 1;
    const std::uint32_t right = left + known_subtree_nodes(mid - begin);
    nodes[index].first = right;
    parent[left] = parent[right] = index;
    if (concurrent && end - begin >= kConcurrentBuild) {
      tbb::parallel_invoke([&] { build(prims, begin, mid, left, true); },
                           [&] { build(prims, mid, end, right, true); });
    } else {
      build(prims, begin, mid, left, concurrent);
      build(prims, mid, end, right, concurrent);
    }
    // The union of the children's boxes: the same box as a scan of the triangles (min and max
    // are exact), for a fraction of the work.
    for (std::size_t c = 0; c < 3; ++c) {
      nodes[index].lo[c] = std::min(nodes[left].lo[c], nodes[right].lo[c]);
      nodes[index].hi[c] = std::max(nodes[left].hi[c], nodes[right].hi[c]);
    }
  }
  static constexpr std::uint32_t kConcurrentBuild = 4096;  // smaller subtrees are built serially

  void test_leaf(const Node& leaf, const Vec3& p, double& best_d2, std::uint32_t& best_slot,
                 Vec3& best_point) const {
    for (std::uint32_t i = leaf.first; i < leaf.first + leaf.count; ++i) {
      // The distance to the supporting plane bounds the distance to the triangle from below and
      // rejects most candidates of a leaf for points near the surface.
      const double h = dot(p - tris[i].a, tris[i].unit_normal);
      if (h * h >= best_d2) continue;
      const Vec3 q = closest_on(tris[i], p);
      const double d2 = squared_norm(p - q);
      if (d2 < best_d2) {
        best_d2 = d2;
        best_slot = i;
        best_point = q;
      }
    }
  }

  // Depth-first search of the subtree at `root`, nearer child first, pruned by the best squared
  // distance so far.
  void search(std::uint32_t root, const Vec3& p, double& best_d2, std::uint32_t& best_slot,
              Vec3& best_point) const {
    struct Entry {
      std::uint32_t node;
      double d2;
    };
    std::array<Entry, 128> stack;  // depth of a median-split tree is about log2(#F / 4)
    std::size_t top = 0;
    const double root_d2 = nodes[root].squared_distance(p);
    if (root_d2 >= best_d2) return;
    stack[top++] = {root, root_d2};
    while (top > 0) {
      const Entry e = stack[--top];
      if (e.d2 >= best_d2) continue;
      const Node& n = nodes[e.node];
      if (n.count > 0) {
        test_leaf(n, p, best_d2, best_slot, best_point);
        continue;
      }
      const std::uint32_t left = e.node + 1;
      const std::uint32_t right = n.first;
      const double dl = nodes[left].squared_distance(p);
      const double dr = nodes[right].squared_distance(p);
      const bool left_first = dl <= dr;
      const Entry nearer = left_first ? Entry{left, dl} : Entry{right, dr};
      const Entry farther = left_first ? Entry{right, dr} : Entry{left, dl};
      if (farther.d2 < best_d2) stack[top++] = farther;
      if (nearer.d2 < best_d2) stack[top++] = nearer;
    }
  }

  // Coherent queries: start in the leaf of a nearby triangle and walk up, searching the sibling
  // subtree at every level. Every subtree is still visited or pruned, so the answer is exact;
  // but the upper levels cost one box test each instead of a descent from the root.
  void search_from(std::uint32_t slot, const Vec3& p, double& best_d2, std::uint32_t& best_slot,
                   Vec3& best_point) const {
    std::uint32_t node = leaf_of_slot[slot];
    test_leaf(nodes[node], p, best_d2, best_slot, best_point);
    while (node != 0) {
      const std::uint32_t up = parent[node];
      const std::uint32_t sibling = node == up + 1 ? nodes[up].first : up + 1;
      if (nodes[sibling].squared_distance(p) < best_d2) search(sibling, p, best_d2, best_slot, best_point);
      node = up;
    }
  }

  [[nodiscard]] Hit query(const Vec3& p, double best_d2, std::uint32_t hint_slot) const {
    Hit hit;
    hit.distance = kInf;
    if (nodes.empty()) return hit;
    Vec3 best_point;
    std::uint32_t best_slot = ~std::uint32_t{0};
    if (hint_slot != ~std::uint32_t{0})
      search_from(hint_slot, p, best_d2, best_slot, best_point);
    else
      search(0, p, best_d2, best_slot, best_point);
    if (best_slot == ~std::uint32_t{0}) return hit;
    hit.distance = std::sqrt(best_d2);
    hit.face = tris[best_slot].face;
    hit.point = best_point;
    return hit;
  }
};

TriangleBvh::TriangleBvh(const TriangleMesh& mesh, int threads) : impl_(std::make_unique<Impl>()) {
  impl_->slot_of_face.assign(mesh.faces.size(), ~std::uint32_t{0});
  std::vector<Index> usable;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!is_usable(mesh, mesh.faces[f])) continue;
    usable.push_back(static_cast<Index>(f));
  }
  const auto n = static_cast<std::uint32_t>(usable.size());
  if (n == 0) return;
  std::vector<Impl::Prim> prims(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Triangle& t = mesh.faces[usable[i]];
    for (const Index v : t) prims[i].box.extend(mesh.positions[v]);
    prims[i].centroid = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    prims[i].id = i;
  }
  const std::uint32_t node_count = impl_->subtree_nodes(n);
  impl_->nodes.resize(node_count);
  impl_->parent.assign(node_count, 0);
  impl_->leaf_of_slot.resize(n);
  if (threads == 1 || n < Impl::kConcurrentBuild) {
    impl_->build(prims, 0, n, 0, false);
  } else {
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] { impl_->build(prims, 0, n, 0, true); });
  }
  std::vector<std::uint32_t> order(n);
  for (std::uint32_t i = 0; i < n; ++i) order[i] = prims[i].id;
  impl_->tris.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Index f = usable[order[i]];
    const Triangle& t = mesh.faces[f];
    const Vec3& a = mesh.positions[t[0]];
    const Vec3 ab = mesh.positions[t[1]] - a;
    const Vec3 ac = mesh.positions[t[2]] - a;
    const bool degenerate = is_degenerate(ab, ac);
    impl_->tris.push_back({a, ab, ac, degenerate ? Vec3{} : normalized(cross(ab, ac)), f, degenerate});
    impl_->slot_of_face[f] = i;
  }
}

void TriangleBvh::refit(const TriangleMesh& mesh) {
  Impl& b = *impl_;
  if (mesh.faces.size() != b.slot_of_face.size())
    throw std::invalid_argument(
        fmt::format("TriangleBvh::refit: the mesh has {} faces, the BVH was built for {}", mesh.faces.size(),
                    b.slot_of_face.size()));
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    if (is_usable(mesh, mesh.faces[f]) != (b.slot_of_face[f] != ~std::uint32_t{0}))
      throw std::invalid_argument(
          fmt::format("TriangleBvh::refit: face {} is {} usable than when the BVH was built", f,
                      b.slot_of_face[f] == ~std::uint32_t{0} ? "now" : "no longer"));
  for (Impl::Tri& tri : b.tris) {
    const Triangle& t = mesh.faces[tri.face];
    const Vec3& a = mesh.positions[t[0]];
    const Vec3 ab = mesh.positions[t[1]] - a;
    const Vec3 ac = mesh.positions[t[2]] - a;
    const bool degenerate = is_degenerate(ab, ac);
    tri = {a, ab, ac, degenerate ? Vec3{} : normalized(cross(ab, ac)), tri.face, degenerate};
  }
  // Children follow their parents in the node array (depth-first layout): one backward sweep.
  for (std::size_t k = b.nodes.size(); k-- > 0;) {
    Impl::Node& node = b.nodes[k];
    if (node.count > 0) {
      Box box;
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i)
        for (const Index v : mesh.faces[b.tris[i].face]) box.extend(mesh.positions[v]);
      node.set_box(box);
    } else {
      const Impl::Node& left = b.nodes[k + 1];
      const Impl::Node& right = b.nodes[node.first];
      for (std::size_t c = 0; c < 3; ++c) {
        node.lo[c] = std::min(left.lo[c], right.lo[c]);
        node.hi[c] = std::max(left.hi[c], right.hi[c]);
      }
    }
  }
}

TriangleBvh::~TriangleBvh() = default;
TriangleBvh::TriangleBvh(TriangleBvh&&) noexcept = default;
TriangleBvh& TriangleBvh::operator=(TriangleBvh&&) noexcept = default;

TriangleBvh::Hit TriangleBvh::closest(const Vec3& p) const {
  return impl_->query(p, kInf, ~std::uint32_t{0});
}

TriangleBvh::Hit TriangleBvh::closest(const Vec3& p, Index hint) const {
  if (hint >= impl_->slot_of_face.size()) return closest(p);
  return impl_->query(p, kInf, impl_->slot_of_face[hint]);
}

TriangleBvh::Hit TriangleBvh::closest_within(const Vec3& p, double max_distance) const {
  // Squared bound nudged up so that a triangle at exactly max_distance is still found.
  const double bound = max_distance * max_distance * (1.0 + 4 * std::numeric_limits<double>::epsilon());
  Hit hit = impl_->query(p, std::nextafter(bound, kInf), ~std::uint32_t{0});
  if (hit.face == kInvalidIndex || hit.distance > max_distance) return Hit{kInf, kInvalidIndex, {}};
  return hit;
}

bool TriangleBvh::empty() const { return impl_->tris.empty(); }
std::size_t TriangleBvh::num_triangles() const { return impl_->tris.size(); }

}  // namespace isoremesh
