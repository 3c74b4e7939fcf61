#include "mesh/reference_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>
#include <vector>

#include "isoremesh/errors.h"
#include "mesh/edge_sort.h"

namespace isoremesh {

double backbone_turn(const std::vector<Vec3>& positions, const Backbone& bb, std::size_t k) {
  const std::size_t m = bb.vertices.size();
  if (!bb.closed && (k == 0 || k + 1 == m)) return 0.0;
  const Vec3& v = positions[bb.vertices[k]];
  const Vec3 in = v - positions[bb.vertices[(k + m - 1) % m]];
  const Vec3 out = positions[bb.vertices[(k + 1) % m]] - v;
  return std::atan2(norm(cross(in, out)), dot(in, out));
}

ReferenceMesh ReferenceMesh::build(const TriangleMesh& mesh) { return build(mesh, {}); }

ReferenceMesh ReferenceMesh::build(const TriangleMesh& mesh, std::vector<Index> across) {
  ReferenceMesh r;
  r.positions = mesh.positions;
  r.faces = mesh.faces;
  const Index nf = r.num_faces();
  const Index nv = r.num_vertices();
  const bool paired = across.size() == 3 * static_cast<std::size_t>(nf);
  if (paired)
    r.across = std::move(across);
  else
    r.across.assign(3 * static_cast<std::size_t>(nf), kInvalidIndex);
  r.vertex_face.assign(nv, kInvalidIndex);
  r.face_normals.resize(nf);
  r.face_areas.resize(nf);
  r.density.assign(nv, 1.0);
  r.feature.assign(3 * static_cast<std::size_t>(nf), 0);
  r.input_face.resize(nf);
  std::iota(r.input_face.begin(), r.input_face.end(), Index{0});
  r.input_vertex.resize(nv);
  std::iota(r.input_vertex.begin(), r.input_vertex.end(), Index{0});

  for (Index f = 0; f < nf; ++f)
    for (const Index v : r.faces[f])
      if (r.vertex_face[v] == kInvalidIndex) r.vertex_face[v] = f;
  if (!paired) {
    // Pair half-edges by sorting (a,b) keys: linear memory, no hash map of pairs.
    struct Key {
      std::uint64_t key;
      Index fe;
    };
    // Generated in face-edge order, so a stable sort by key gives the order by (key, face edge).
    const std::vector<Key> keys = sorted_edge_records<Key>(
        nv,
        [&](const auto& emit) {
          for (Index f = 0; f < nf; ++f) {
            for (int i = 0; i < 3; ++i) {
              const Index a = r.faces[f][static_cast<std::size_t>(i)];
              const Index b = r.faces[f][static_cast<std::size_t>((i + 1) % 3)];
              const std::uint64_t lo = std::min(a, b);
              const std::uint64_t hi = std::max(a, b);
              emit(Key{(lo << 32) | hi, face_edge(f, i)});
            }
          }
        },
        [](const Key& k) { return k.key; });
    for (std::size_t k = 0; k < keys.size();) {
      std::size_t e = k + 1;
      while (e < keys.size() && keys[e].key == keys[k].key) ++e;
      if (e - k == 2) {
        r.across[keys[k].fe] = keys[k + 1].fe;
        r.across[keys[k + 1].fe] = keys[k].fe;
      } else if (e - k > 2) {
        throw InvalidInput("reference mesh: non-manifold edge");
      }
      k = e;
    }
  }
  for (std::size_t fe = 0; fe < r.across.size(); ++fe)
    if (r.across[fe] == kInvalidIndex) r.feature[fe] = 1;

  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
          std::numeric_limits<double>::max()};
  Vec3 hi = -lo;
  for (Index v = 0; v < nv; ++v) {
    if (r.vertex_face[v] == kInvalidIndex) continue;
    const Vec3& p = r.positions[v];
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], p[c]);
      hi[c] = std::max(hi[c], p[c]);
    }
  }
  r.bbox_diagonal = nf > 0 ? distance(lo, hi) : 0.0;
  for (Index f = 0; f < nf; ++f) {
    const Vec3 n = cross(r.corner(f, 1) - r.corner(f, 0), r.corner(f, 2) - r.corner(f, 0));
    r.face_areas[f] = 0.5 * norm(n);
    r.face_normals[f] = normalized(n);
  }
  return r;
}

SurfacePoint ReferenceMesh::vertex_point(Index v) const {
  SurfacePoint p;
  p.face = vertex_face[v];
  const Triangle& t = faces[p.face];
  p.bary = {t[0] == v ? 1.0 : 0.0, t[1] == v ? 1.0 : 0.0, t[2] == v ? 1.0 : 0.0};
  return p;
}

SurfacePoint ReferenceMesh::to_input(const SurfacePoint& p) const {
  SurfacePoint q;
  q.face = input_face[p.face];
  if (input_corner_bary.empty()) {
    q.bary = p.bary;
    return q;
  }
  const auto& c = input_corner_bary[p.face];
  for (std::size_t m = 0; m < 3; ++m)
    q.bary[m] = p.bary[0] * c[0][m] + p.bary[1] * c[1][m] + p.bary[2] * c[2][m];
  return q;
}

void ReferenceMesh::permute(const std::vector<Index>& face_order, const std::vector<Index>& vertex_order) {
  const Index nf = num_faces();
  const Index nv = num_vertices();
  std::vector<Index> new_of_vertex(nv);
  for (Index k = 0; k < nv; ++k) new_of_vertex[vertex_order[k]] = k;
  std::vector<Index> new_of_face(nf);
  for (Index k = 0; k < nf; ++k) new_of_face[face_order[k]] = k;

  auto permute_vertices = [&](auto& array) {
    auto old = array;
    for (Index k = 0; k < nv; ++k) array[k] = old[vertex_order[k]];
  };
  permute_vertices(positions);
  permute_vertices(vertex_normals.empty() ? (vertex_normals.resize(nv), vertex_normals) : vertex_normals);
  permute_vertices(density);
  permute_vertices(input_vertex);
  permute_vertices(vertex_face);
  for (auto& f : vertex_face)
    if (f != kInvalidIndex) f = new_of_face[f];

  std::vector<Triangle> old_faces = faces;
  std::vector<Index> old_across = across;
  std::vector<std::uint8_t> old_feature = feature;
  std::vector<Vec3> old_normals = face_normals;
  std::vector<double> old_areas = face_areas;
  std::vector<Index> old_input_face = input_face;
  const auto old_corner_bary = input_corner_bary;
  for (Index k = 0; k < nf; ++k) {
    const Index o = face_order[k];
    for (int i = 0; i < 3; ++i) {
      faces[k][static_cast<std::size_t>(i)] = new_of_vertex[old_faces[o][static_cast<std::size_t>(i)]];
      const Index a = old_across[face_edge(o, i)];
      across[face_edge(k, i)] =
          a == kInvalidIndex ? kInvalidIndex : face_edge(new_of_face[face_of(a)], edge_of(a));
      feature[face_edge(k, i)] = old_feature[face_edge(o, i)];
    }
    face_normals[k] = old_normals[o];
    face_areas[k] = old_areas[o];
    input_face[k] = old_input_face[o];
    if (!old_corner_bary.empty()) input_corner_bary[k] = old_corner_bary[o];
  }
}

}  // namespace isoremesh
