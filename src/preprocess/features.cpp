// Feature extraction by naive dihedral thresholding (paper §3.1) and backbone chaining
// (ALGORITHM.md §2.2): corners are vertices of feature valence != 2, optionally also sharp turns.
#include "preprocess/features.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "isoremesh/errors.h"

namespace isoremesh {

namespace {

// Continues every crease line that ends at a vertex of feature valence 1 through the strongest
// edge that bends by at least low_deg and keeps the line's direction within 45 degrees, until it
// meets another feature line or no edge qualifies.
void extend_dangling_creases(ReferenceMesh& r, double low_deg) {
  const Index nv = r.num_vertices();
  std::vector<Index> canonical;
  for (Index fe = 0; fe < r.across.size(); ++fe)
    if (r.across[fe] == kInvalidIndex || fe < r.across[fe]) canonical.push_back(fe);
  auto endpoints = [&](Index fe) -> std::array<Index, 2> {
    const Triangle& t = r.faces[face_of(fe)];
    return {t[static_cast<std::size_t>(edge_of(fe))], t[static_cast<std::size_t>((edge_of(fe) + 1) % 3)]};
  };
  std::vector<Index> offset(nv + 1, 0);
  for (Index fe : canonical)
    for (Index v : endpoints(fe)) ++offset[v + 1];
  for (Index v = 0; v < nv; ++v) offset[v + 1] += offset[v];
  std::vector<Index> incident(offset[nv]);
  {
    std::vector<Index> fill(offset.begin(), offset.end() - 1);
    for (Index fe : canonical)
      for (Index v : endpoints(fe)) incident[fill[v]++] = fe;
  }
  auto tag = [&](Index fe, std::uint8_t value) {
    r.feature[fe] = value;
    if (r.across[fe] != kInvalidIndex) r.feature[r.across[fe]] = value;
  };
  std::vector<int> phi(nv, 0);
  for (Index fe : canonical)
    if (r.feature[fe])
      for (Index v : endpoints(fe)) ++phi[v];
  const double cos_low = std::cos(low_deg * std::numbers::pi / 180.0);
  const double cos_turn = std::cos(std::numbers::pi / 4.0);
  for (Index start = 0; start < nv; ++start) {
    Index cur = start;
    while (phi[cur] == 1) {
      Index in = kInvalidIndex;
      for (Index k = offset[cur]; k < offset[cur + 1]; ++k)
        if (r.feature[incident[k]]) in = incident[k];
      const auto in_ends = endpoints(in);
      const Index from = in_ends[0] == cur ? in_ends[1] : in_ends[0];
      const Vec3 direction = normalized(r.positions[cur] - r.positions[from]);
      Index best = kInvalidIndex;
      double best_dot = 2.0;
      for (Index k = offset[cur]; k < offset[cur + 1]; ++k) {
        const Index fe = incident[k];
        if (r.feature[fe] || r.across[fe] == kInvalidIndex) continue;
        const double d = dot(r.face_normals[face_of(fe)], r.face_normals[face_of(r.across[fe])]);
        if (d > cos_low) continue;
        const auto ends = endpoints(fe);
        const Index w = ends[0] == cur ? ends[1] : ends[0];
        if (dot(direction, normalized(r.positions[w] - r.positions[cur])) < cos_turn) continue;
        if (d < best_dot) {
          best_dot = d;
          best = fe;
        }
      }
      if (best == kInvalidIndex) break;
      tag(best, 1);
      const auto ends = endpoints(best);
      const Index w = ends[0] == cur ? ends[1] : ends[0];
      ++phi[cur];
      ++phi[w];
      cur = w;
    }
  }
}

// The surface angle at v on each side of a feature line through v (from neighbour a to
// neighbour b): the face angles at v summed between the spokes to a and to b, going around v.
// Returns the smaller side; a boundary vertex (its line being the boundary) has only the
// inside. Used so that a kink becomes a corner only where both wedges can be meshed.
double narrowest_sector(const ReferenceMesh& r, Index v, Index a, Index b) {
  auto local = [&](Index f) {
    const Triangle& t = r.faces[f];
    return t[0] == v ? 0 : (t[1] == v ? 1 : 2);
  };
  // Rotate backwards (across the edge v -> t[i+1]) to the first face of an open ring.
  const Index f0 = r.vertex_face[v];
  Index f = f0;
  for (;;) {
    const Index g = r.across[3 * f + static_cast<Index>(local(f))];
    if (g == kInvalidIndex) break;
    f = face_of(g);
    if (f == f0) break;
  }
  const Index start = f;
  double total = 0.0, from_a = -1.0, at_b = -1.0;
  do {
    const int i = local(f);
    const Triangle& t = r.faces[f];
    const Index entry = t[static_cast<std::size_t>((i + 1) % 3)],
                exit = t[static_cast<std::size_t>((i + 2) % 3)];
    if (entry == a && from_a < 0.0) from_a = total;
    if (entry == b && at_b < 0.0) at_b = total;
    const Vec3 p = r.positions[entry] - r.positions[v], q = r.positions[exit] - r.positions[v];
    total += std::atan2(norm(cross(p, q)), dot(p, q));
    if (exit == a && from_a < 0.0) from_a = total;
    if (exit == b && at_b < 0.0) at_b = total;
    const Index g = r.across[3 * f + static_cast<Index>((i + 2) % 3)];
    if (g == kInvalidIndex) return total;  // open ring: a and b are its two boundary spokes
    f = face_of(g);
  } while (f != start);
  if (from_a < 0.0 || at_b < 0.0) return total;
  const double one = std::abs(at_b - from_a);
  return std::min(one, total - one);
}

}  // namespace

void tag_feature_edges(ReferenceMesh& r, const FeatureOptions& options, std::string_view name) {
  if (options.angle_deg >= 0.0) {
    const double threshold = std::cos(options.angle_deg * std::numbers::pi / 180.0);
    for (Index fe = 0; fe < r.across.size(); ++fe) {
      const Index other = r.across[fe];
      if (other == kInvalidIndex || other < fe) continue;
      if (dot(r.face_normals[face_of(fe)], r.face_normals[face_of(other)]) <= threshold)
        r.feature[fe] = r.feature[other] = 1;
    }
  }
  if (options.angle_deg >= 0.0 && options.extension_ratio > 0.0 && options.extension_ratio < 1.0)
    extend_dangling_creases(r, options.angle_deg * options.extension_ratio);
  if (options.user_edges.empty()) return;
  struct Key {
    std::uint64_t key;
    Index fe;
  };
  std::vector<Key> keys;
  keys.reserve(r.across.size());
  auto key_of = [](Index a, Index b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32U) | std::max(a, b);
  };
  for (Index f = 0; f < r.num_faces(); ++f)
    for (int i = 0; i < 3; ++i)
      keys.push_back(
          {key_of(r.faces[f][static_cast<std::size_t>(i)], r.faces[f][static_cast<std::size_t>((i + 1) % 3)]),
           face_edge(f, i)});
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.key < b.key; });
  for (const auto& [a, b] : options.user_edges) {
    const std::uint64_t k = key_of(a, b);
    auto it = std::lower_bound(keys.begin(), keys.end(), k,
                               [](const Key& x, std::uint64_t y) { return x.key < y; });
    if (a == b || a >= r.num_vertices() || b >= r.num_vertices() || it == keys.end() || it->key != k)
      throw InvalidInput(fmt::format("{}: the feature edge ({}, {}) is not an edge of the mesh", name, a, b));
    r.feature[it->fe] = 1;
    if (r.across[it->fe] != kInvalidIndex) r.feature[r.across[it->fe]] = 1;
  }
}

FeatureSkeleton build_skeleton(const ReferenceMesh& r, double corner_angle_deg, double min_sector_deg) {
  FeatureSkeleton skeleton;
  const Index nv = r.num_vertices();
  // One canonical face edge per undirected feature edge: the boundary one, or the lower id.
  std::vector<Index> edges;
  for (Index fe = 0; fe < r.feature.size(); ++fe)
    if (r.feature[fe] && (r.across[fe] == kInvalidIndex || fe < r.across[fe])) edges.push_back(fe);
  skeleton.feature_edges = edges.size();
  auto endpoints = [&](Index fe) -> std::array<Index, 2> {
    const Triangle& t = r.faces[face_of(fe)];
    return {t[static_cast<std::size_t>(edge_of(fe))], t[static_cast<std::size_t>((edge_of(fe) + 1) % 3)]};
  };
  // Feature edges per vertex (CSR).
  std::vector<Index> offset(nv + 1, 0);
  for (Index e : edges)
    for (Index v : endpoints(e)) ++offset[v + 1];
  for (Index v = 0; v < nv; ++v) offset[v + 1] += offset[v];
  std::vector<Index> incident(offset[nv]);
  {
    std::vector<Index> fill(offset.begin(), offset.end() - 1);
    for (Index k = 0; k < edges.size(); ++k)
      for (Index v : endpoints(edges[k])) incident[fill[v]++] = k;
  }
  const double turn_threshold = corner_angle_deg * std::numbers::pi / 180.0;
  const double min_sector = min_sector_deg * std::numbers::pi / 180.0;
  std::vector<std::uint8_t> corner(nv, 0);
  for (Index v = 0; v < nv; ++v) {
    const Index phi = offset[v + 1] - offset[v];
    if (phi == 0) continue;
    if (phi != 2) {
      corner[v] = 1;
    } else if (corner_angle_deg >= 0.0) {
      const auto e0 = endpoints(edges[incident[offset[v]]]);
      const auto e1 = endpoints(edges[incident[offset[v] + 1]]);
      const Index a = e0[0] == v ? e0[1] : e0[0];
      const Index b = e1[0] == v ? e1[1] : e1[0];
      const Vec3 in = r.positions[v] - r.positions[a];
      const Vec3 out = r.positions[b] - r.positions[v];
      const double turn = std::atan2(norm(cross(in, out)), dot(in, out));
      if (turn > turn_threshold && (!(min_sector_deg > 0.0) || narrowest_sector(r, v, a, b) >= min_sector))
        corner[v] = 1;
    }
    if (corner[v]) skeleton.corners.push_back(v);
  }
  std::vector<std::uint8_t> consumed(edges.size(), 0);
  auto other_edge = [&](Index v, Index k) {
    return incident[offset[v]] == k ? incident[offset[v] + 1] : incident[offset[v]];
  };
  auto other_end = [&](Index k, Index v) {
    const auto e = endpoints(edges[k]);
    return e[0] == v ? e[1] : e[0];
  };
  for (Index k0 = 0; k0 < edges.size(); ++k0) {
    if (consumed[k0]) continue;
    consumed[k0] = 1;
    const auto [a, b] = endpoints(edges[k0]);
    Backbone bb;
    bb.vertices = {a, b};
    bb.edges = {edges[k0]};
    // Forward from b.
    Index v = b, k = k0;
    while (!corner[v]) {
      const Index next = other_edge(v, k);
      if (consumed[next]) break;  // cannot happen for phi == 2 chains, but never loop forever
      consumed[next] = 1;
      const Index w = other_end(next, v);
      bb.edges.push_back(edges[next]);
      if (w == a && !corner[a]) {
        bb.closed = true;
        break;
      }
      bb.vertices.push_back(w);
      v = w;
      k = next;
    }
    if (!bb.closed) {
      // Backward from a.
      std::vector<Index> front_vertices, front_edges;
      v = a;
      k = k0;
      while (!corner[v]) {
        const Index next = other_edge(v, k);
        if (consumed[next]) break;
        consumed[next] = 1;
        const Index w = other_end(next, v);
        front_edges.push_back(edges[next]);
        front_vertices.push_back(w);
        v = w;
        k = next;
      }
      std::reverse(front_vertices.begin(), front_vertices.end());
      std::reverse(front_edges.begin(), front_edges.end());
      bb.vertices.insert(bb.vertices.begin(), front_vertices.begin(), front_vertices.end());
      bb.edges.insert(bb.edges.begin(), front_edges.begin(), front_edges.end());
      ++skeleton.open_backbones;
    }
    skeleton.backbones.push_back(std::move(bb));
  }
  return skeleton;
}

std::size_t drop_short_backbones(ReferenceMesh& r, const FeatureSkeleton& skeleton, double min_length) {
  std::size_t dropped = 0;
  for (const Backbone& b : skeleton.backbones) {
    double length = 0.0;
    bool boundary = false;
    for (std::size_t k = 0; k < b.edges.size(); ++k) {
      length += distance(r.positions[b.vertices[k]], r.positions[b.vertices[(k + 1) % b.vertices.size()]]);
      boundary = boundary || r.across[b.edges[k]] == kInvalidIndex;
    }
    if (boundary || length >= min_length) continue;
    for (Index fe : b.edges) {
      r.feature[fe] = 0;
      r.feature[r.across[fe]] = 0;
    }
    ++dropped;
  }
  return dropped;
}

}  // namespace isoremesh
