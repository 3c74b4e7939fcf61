// Input validation (issue item 3): the remesher needs a finite, edge- and vertex-manifold,
// consistently oriented triangle mesh without degenerate or duplicate faces. Edges are grouped
// by a counting sort on their lower vertex, orientability is decided by a breadth-first search
// that propagates face flips, vertex fans by union-find over face corners: O(n log n) overall.
#include "isoremesh/validate.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "isoremesh/errors.h"
#include "mesh/validated_adjacency.h"

namespace isoremesh {
namespace {

constexpr std::size_t kListed = 5;  // offending elements named in a message

[[noreturn]] void fail(std::string_view name, std::string_view message) {
  throw InvalidInput(fmt::format("{}: {}", name, message));
}

// "4, 9, 12, ... (17 in total)" for the first few of a list of element numbers.
template <class T>
std::string list_some(const std::vector<T>& items) {
  std::string text;
  for (std::size_t i = 0; i < items.size() && i < kListed; ++i) {
    if (i > 0) text += ", ";
    text += fmt::format("{}", items[i]);
  }
  if (items.size() > kListed) text += fmt::format(", ... ({} in total)", items.size());
  return text;
}

std::string face_text(const Triangle& t) { return fmt::format("({}, {}, {})", t[0], t[1], t[2]); }

// True if the triangle has zero area up to the rounding of its edge vectors: the sine of the
// angle at corner a is below a few ulps. Real slivers (0.002 degrees is 3.5e-5 rad) are far above.
bool has_zero_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 e1 = b - a;
  Vec3 e2 = c - a;
  const double m1 = std::max({std::abs(e1.x), std::abs(e1.y), std::abs(e1.z)});
  const double m2 = std::max({std::abs(e2.x), std::abs(e2.y), std::abs(e2.z)});
  if (m1 == 0.0 || m2 == 0.0) return true;
  // Exact power-of-two scaling keeps the test free of overflow and underflow for extreme
  // coordinates; ordinary ones need none.
  constexpr double kSafeLow = 1e-70;
  constexpr double kSafeHigh = 1e70;
  if (m1 < kSafeLow || m1 > kSafeHigh) e1 *= std::ldexp(1.0, -std::ilogb(m1));
  if (m2 < kSafeLow || m2 > kSafeHigh) e2 *= std::ldexp(1.0, -std::ilogb(m2));
  constexpr double kSineBound = 4.0 * std::numeric_limits<double>::epsilon();
  return squared_norm(cross(e1, e2)) <= kSineBound * kSineBound * squared_norm(e1) * squared_norm(e2);
}

// One side of a face, stored in the bucket of its edge's lower vertex: the higher vertex and
// the corner 3f + k whose edge (corner k -> corner k+1) it is.
struct EdgeUse {
  Index hi;
  Index corner;
};

// Sorts a bucket by higher vertex; buckets hold about six uses, so insertion sort wins.
void sort_bucket(EdgeUse* first, EdgeUse* last) {
  if (last - first > 32) {
    std::sort(first, last, [](const EdgeUse& a, const EdgeUse& b) {
      return a.hi < b.hi || (a.hi == b.hi && a.corner < b.corner);
    });
    return;
  }
  for (EdgeUse* i = first + 1; i < last; ++i) {
    const EdgeUse x = *i;
    EdgeUse* j = i;
    while (j > first && (j[-1].hi > x.hi || (j[-1].hi == x.hi && j[-1].corner > x.corner))) {
      *j = j[-1];
      --j;
    }
    *j = x;
  }
}

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), Index{0}); }
  Index find(Index x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<Index> parent_;
};

// Hash set of referenced vertices by position, for the coincident-vertex warning.
std::vector<std::pair<Index, Index>> coincident_vertices(const TriangleMesh& mesh,
                                                         const std::vector<char>& used) {
  std::size_t capacity = 1024;
  while (capacity < 2 * mesh.num_vertices()) capacity *= 2;
  std::vector<Index> slots(capacity, kInvalidIndex);
  const auto key = [&](Index v) {
    const Vec3& p = mesh.positions[v];
    return std::array<std::uint64_t, 3>{std::bit_cast<std::uint64_t>(p.x + 0.0),
                                        std::bit_cast<std::uint64_t>(p.y + 0.0),
                                        std::bit_cast<std::uint64_t>(p.z + 0.0)};
  };
  std::vector<std::pair<Index, Index>> pairs;
  for (Index v = 0; v < mesh.num_vertices(); ++v) {
    if (!used[v]) continue;
    const auto k = key(v);
    std::uint64_t h = k[0] * 0x9e3779b97f4a7c15ULL;
    h ^= (k[1] + (h << 6) + (h >> 2)) * 0xbf58476d1ce4e5b9ULL;
    h ^= (k[2] + (h << 6) + (h >> 2)) * 0x94d049bb133111ebULL;
    std::size_t slot = static_cast<std::size_t>(h ^ (h >> 32)) & (capacity - 1);
    while (slots[slot] != kInvalidIndex && key(slots[slot]) != k) slot = (slot + 1) & (capacity - 1);
    if (slots[slot] == kInvalidIndex) {
      slots[slot] = v;
    } else {
      pairs.emplace_back(slots[slot], v);
    }
  }
  return pairs;
}

}  // namespace

ValidationReport validate_mesh(TriangleMesh& mesh, std::string_view name, const ValidationOptions& options) {
  std::vector<Index> across;
  return validate_mesh(mesh, name, options, across);
}

ValidationReport validate_mesh(TriangleMesh& mesh, std::string_view name, const ValidationOptions& options,
                               std::vector<Index>& across) {
  ValidationReport report;
  const std::size_t nv = mesh.num_vertices();
  const std::size_t nf = mesh.num_faces();

  // --- empty, property sizes, index range ------------------------------------------------------
  if (nf == 0) {
    fail(name, nv == 0 ? std::string("the mesh is empty (no vertices, no faces)")
                       : fmt::format("the mesh has no faces (only {} vertices)", nv));
  }
  if (nv >= kInvalidIndex) fail(name, fmt::format("too many vertices ({})", nv));
  for (const auto& [property, values] : mesh.vertex_properties) {
    if (values.size() != nv) {
      fail(name,
           fmt::format("vertex property '{}' has {} values for {} vertices", property, values.size(), nv));
    }
  }
  {
    std::vector<std::size_t> bad;
    for (std::size_t f = 0; f < nf; ++f) {
      const Triangle& t = mesh.faces[f];
      if (t[0] >= nv || t[1] >= nv || t[2] >= nv) bad.push_back(f);
    }
    if (!bad.empty()) {
      const Triangle& t = mesh.faces[bad[0]];
      const Index v = t[0] >= nv ? t[0] : (t[1] >= nv ? t[1] : t[2]);
      std::string message =
          fmt::format("face {} has a vertex index {} out of range (mesh has {} vertices)", bad[0], v, nv);
      if (bad.size() > 1) message += fmt::format("; faces with out-of-range indices: {}", list_some(bad));
      fail(name, message);
    }
  }

  std::vector<char> used(nv, 0);
  for (const Triangle& t : mesh.faces) {
    for (const Index v : t) used[v] = 1;
  }

  // --- coordinates -------------------------------------------------------------------------------
  {
    std::vector<Index> bad;
    for (Index v = 0; v < nv; ++v) {
      if (used[v] && !is_finite(mesh.positions[v])) bad.push_back(v);
    }
    if (!bad.empty()) {
      const Vec3& p = mesh.positions[bad[0]];
      const int axis = !std::isfinite(p.x) ? 0 : (!std::isfinite(p.y) ? 1 : 2);
      std::string message =
          fmt::format("vertex {} has a non-finite coordinate ({} = {})", bad[0], "xyz"[axis], p[axis]);
      if (bad.size() > 1)
        message += fmt::format("; vertices with non-finite coordinates: {}", list_some(bad));
      fail(name, message);
    }
  }

  // --- degenerate faces --------------------------------------------------------------------------
  {
    std::vector<std::size_t> bad;
    for (std::size_t f = 0; f < nf; ++f) {
      const Triangle& t = mesh.faces[f];
      const bool repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
      if (repeated || has_zero_area(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]))
        bad.push_back(f);
    }
    if (!bad.empty()) {
      const Triangle& t = mesh.faces[bad[0]];
      const bool repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
      std::string message = fmt::format("face {} {} is degenerate ({})", bad[0], face_text(t),
                                        repeated ? "a repeated vertex index" : "zero area");
      if (bad.size() > 1) message += fmt::format("; degenerate faces: {}", list_some(bad));
      fail(name, message);
    }
  }

  // --- edges: grouped by lower vertex (counting sort), then by higher vertex ----------------------
  // Corners 3f + k are 32-bit, and the top bit of a neighbour entry is a flag.
  if (nf >= (std::size_t{1} << 31) / 3) fail(name, fmt::format("too many faces ({})", nf));
  std::vector<Index> neighbour(3 * nf, kInvalidIndex);  // corner across corner 3f + k's edge | flag
  constexpr Index kSameDirection = Index{1} << 31;      // both faces traverse the edge the same way
  std::size_t inconsistent_edges = 0;
  std::string first_inconsistent;
  {
    std::vector<Index> bucket(nv + 1, 0);
    for (const Triangle& t : mesh.faces) {
      ++bucket[std::min(t[0], t[1]) + 1];
      ++bucket[std::min(t[1], t[2]) + 1];
      ++bucket[std::min(t[2], t[0]) + 1];
    }
    std::partial_sum(bucket.begin(), bucket.end(), bucket.begin());
    std::vector<EdgeUse> uses(3 * nf);
    {
      std::vector<Index> fill(bucket.begin(), bucket.end() - 1);
      for (std::size_t f = 0; f < nf; ++f) {
        const Triangle& t = mesh.faces[f];
        for (std::size_t k = 0; k < 3; ++k) {
          const Index a = t[k];
          const Index b = t[(k + 1) % 3];
          uses[fill[std::min(a, b)]++] = {std::max(a, b), static_cast<Index>(3 * f + k)};
        }
      }
    }
    for (std::size_t v = 0; v < nv; ++v) sort_bucket(uses.data() + bucket[v], uses.data() + bucket[v + 1]);
    const auto third_vertex = [&](Index corner) { return mesh.faces[corner / 3][(corner % 3 + 2) % 3]; };

    std::vector<std::pair<Index, Index>> duplicates;
    std::size_t non_manifold_edges = 0;
    std::string first_non_manifold;
    std::vector<Index> group;
    for (std::size_t v = 0; v < nv; ++v) {
      const auto lo = static_cast<Index>(v);
      for (Index i = bucket[v]; i < bucket[v + 1];) {
        Index j = i + 1;
        while (j < bucket[v + 1] && uses[j].hi == uses[i].hi) ++j;
        const Index hi = uses[i].hi;
        if (j - i == 2) {
          const Index ca = uses[i].corner;
          const Index cb = uses[i + 1].corner;
          if (third_vertex(ca) == third_vertex(cb)) duplicates.emplace_back(ca / 3, cb / 3);
          const bool a_forward = mesh.faces[ca / 3][ca % 3] == lo;  // a traverses lo -> hi
          const bool b_forward = mesh.faces[cb / 3][cb % 3] == lo;
          const Index flag = a_forward == b_forward ? kSameDirection : 0;
          neighbour[ca] = cb | flag;
          neighbour[cb] = ca | flag;
          if (flag != 0 && inconsistent_edges++ == 0) {
            first_inconsistent =
                fmt::format("edge ({}, {}) is used twice in the same direction by faces {} and {}",
                            a_forward ? lo : hi, a_forward ? hi : lo, ca / 3, cb / 3);
          }
        } else if (j - i > 2) {
          // Rare: sort the faces by their third vertex to find duplicates among them.
          group.clear();
          for (Index u = i; u < j; ++u) group.push_back(uses[u].corner);
          std::sort(group.begin(), group.end(), [&](Index x, Index y) {
            return std::pair(third_vertex(x), x) < std::pair(third_vertex(y), y);
          });
          for (std::size_t u = 1; u < group.size(); ++u) {
            if (third_vertex(group[u]) == third_vertex(group[u - 1]))
              duplicates.emplace_back(group[u - 1] / 3, group[u] / 3);
          }
          if (non_manifold_edges++ == 0) {
            std::vector<Index> faces;
            for (Index u = i; u < j; ++u) faces.push_back(uses[u].corner / 3);
            std::sort(faces.begin(), faces.end());
            first_non_manifold =
                fmt::format("edge ({}, {}) is shared by {} faces ({})", lo, hi, j - i, list_some(faces));
          }
        }
        i = j;
      }
    }
    // Duplicate faces share all three edges and their third vertex; report each pair once.
    if (!duplicates.empty()) {
      for (auto& [f, g] : duplicates) {
        if (f > g) std::swap(f, g);
      }
      std::sort(duplicates.begin(), duplicates.end());
      duplicates.erase(std::unique(duplicates.begin(), duplicates.end()), duplicates.end());
      std::string message =
          fmt::format("faces {} and {} are duplicates (both use vertices {})", duplicates[0].first,
                      duplicates[0].second, face_text(mesh.faces[duplicates[0].first]));
      if (duplicates.size() > 1) message += fmt::format("; {} duplicate pairs in total", duplicates.size());
      fail(name, message);
    }
    if (non_manifold_edges > 0) {
      std::string message = first_non_manifold + " (non-manifold)";
      if (non_manifold_edges > 1)
        message += fmt::format("; {} non-manifold edges in total", non_manifold_edges);
      fail(name, message);
    }
  }

  // --- vertex fans: corners joined across manifold edges; more than one group = non-manifold -----
  {
    UnionFind fans(3 * nf);
    for (std::size_t c = 0; c < 3 * nf; ++c) {
      const Index g = (neighbour[c] & ~kSameDirection) / 3;
      const std::size_t f = c / 3;
      if (neighbour[c] == kInvalidIndex || g < f) continue;  // each edge once
      // The edge of corner c runs between a and b; join f's and g's corners at each end.
      const Triangle& t = mesh.faces[f];
      const Triangle& u = mesh.faces[g];
      const Index a = t[c % 3];
      const Index b = t[(c % 3 + 1) % 3];
      const auto corner_of = [&](Index face, const Triangle& tri, Index w) {
        return 3 * face + (tri[0] == w ? 0U : (tri[1] == w ? 1U : 2U));
      };
      fans.unite(static_cast<Index>(3 * f + c % 3), corner_of(g, u, a));
      fans.unite(static_cast<Index>(3 * f + (c % 3 + 1) % 3), corner_of(g, u, b));
    }
    std::vector<Index> fan_count(nv, 0);
    for (Index c = 0; c < 3 * nf; ++c) {
      if (fans.find(c) == c) ++fan_count[mesh.faces[c / 3][c % 3]];
    }
    std::vector<Index> bad;
    for (Index v = 0; v < nv; ++v) {
      if (fan_count[v] > 1) bad.push_back(v);
    }
    if (!bad.empty()) {
      std::string message = fmt::format("vertex {} is non-manifold (its faces form {} separate fans)", bad[0],
                                        fan_count[bad[0]]);
      if (bad.size() > 1) message += fmt::format("; non-manifold vertices: {}", list_some(bad));
      fail(name, message);
    }
  }

  // --- orientation: propagate flips through each component; a contradiction = not orientable ------
  {
    std::vector<signed char> flip(nf, -1);
    std::vector<Index> queue;
    std::size_t non_orientable = 0;
    Index first_non_orientable = kInvalidIndex;
    std::size_t flips_needed = 0;
    for (Index start = 0; start < nf; ++start) {
      if (flip[start] >= 0) continue;
      flip[start] = 0;
      queue.assign(1, start);
      std::size_t flipped = 0;
      bool contradiction = false;
      for (std::size_t head = 0; head < queue.size(); ++head) {
        const Index f = queue[head];
        flipped += static_cast<std::size_t>(flip[f]);
        for (std::size_t k = 0; k < 3; ++k) {
          const Index entry = neighbour[3 * std::size_t{f} + k];
          if (entry == kInvalidIndex) continue;
          const Index g = (entry & ~kSameDirection) / 3;
          const auto wanted = static_cast<signed char>(flip[f] ^ ((entry & kSameDirection) != 0 ? 1 : 0));
          if (flip[g] < 0) {
            flip[g] = wanted;
            queue.push_back(g);
          } else if (flip[g] != wanted) {
            contradiction = true;
          }
        }
      }
      if (contradiction) {
        if (non_orientable++ == 0) first_non_orientable = start;
      } else {
        flips_needed += std::min(flipped, queue.size() - flipped);
      }
    }
    if (non_orientable > 0) {
      std::string message = fmt::format(
          "the surface is not orientable (like a Moebius strip, no choice of face orientations is "
          "consistent; "
          "the component containing face {})",
          first_non_orientable);
      if (non_orientable > 1) message += fmt::format("; {} non-orientable components", non_orientable);
      fail(name, message);
    }
    if (inconsistent_edges > 0) {
      fail(name,
           fmt::format("{} (inconsistent orientation); {} such edges in total. The surface is orientable: "
                       "flipping {} faces would make the orientation consistent",
                       first_inconsistent, inconsistent_edges, flips_needed));
    }
  }

  // --- vertices at the same position: legal, but usually an unwelded seam ----------------------------
  {
    const auto pairs = coincident_vertices(mesh, used);
    if (!pairs.empty()) {
      const Vec3& p = mesh.positions[pairs[0].first];
      report.warnings.push_back(
          fmt::format("{}: {} vertices share their position with another vertex (e.g. vertices {} and {} at "
                      "({}, {}, {})); "
                      "if they are meant to be one vertex, the surface has a crack there",
                      name, pairs.size(), pairs[0].first, pairs[0].second, p.x, p.y, p.z));
    }
  }

  // --- unreferenced vertices ---------------------------------------------------------------------------
  {
    std::vector<Index> unused;
    for (Index v = 0; v < nv; ++v) {
      if (!used[v]) unused.push_back(v);
    }
    if (!unused.empty()) {
      if (!options.drop_unreferenced_vertices) {
        fail(name, fmt::format("{} vertices are not used by any face: {}", unused.size(), list_some(unused)));
      }
      std::vector<Index> new_index(nv, kInvalidIndex);
      Index next = 0;
      for (Index v = 0; v < nv; ++v) {
        if (!used[v]) continue;
        new_index[v] = next;
        mesh.positions[next] = mesh.positions[v];
        for (auto& [property, values] : mesh.vertex_properties) values[next] = values[v];
        ++next;
      }
      mesh.positions.resize(next);
      for (auto& [property, values] : mesh.vertex_properties) values.resize(next);
      for (Triangle& t : mesh.faces) {
        for (Index& v : t) v = new_index[v];
      }
      report.dropped_vertices = unused.size();
      report.warnings.push_back(
          fmt::format("{}: dropped {} unreferenced vertices ({})", name, unused.size(), list_some(unused)));
    }
  }
  // Every pair is consistently oriented here (no flag is set), and renumbering the vertices
  // left the corners as they were.
  across = std::move(neighbour);
  return report;
}

}  // namespace isoremesh
