// Tipsify triangle order (Sander, Nehab, Barczak 2007, via meshoptimizer's FIFO optimiser, which
// is that algorithm) and the vertex order by first appearance (paper §3.1, §5 "Optimizations").
// The face order is the processing path that carries the sampling residual (§4.2).
#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <future>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "preprocess/density.h"
#include "preprocess/preprocess.h"

namespace isoremesh {

namespace {
std::vector<Index> first_appearance(const std::vector<unsigned>& indices, std::size_t num_vertices) {
  std::vector<Index> order;
  order.reserve(num_vertices);
  std::vector<std::uint8_t> seen(num_vertices, 0);
  for (unsigned v : indices)
    if (!seen[v]) {
      seen[v] = 1;
      order.push_back(v);
    }
  for (std::size_t v = 0; v < num_vertices; ++v)
    if (!seen[v]) order.push_back(static_cast<Index>(v));
  return order;
}

// The Tipsify face order of R and the vertex order by first appearance along it.
std::pair<std::vector<Index>, std::vector<Index>> locality_orders(const ReferenceMesh& reference,
                                                                  unsigned cache_size) {
  const std::size_t nf = reference.num_faces();
  const std::size_t nv = reference.num_vertices();
  std::vector<unsigned> indices(3 * nf);
  for (std::size_t f = 0; f < nf; ++f)
    for (std::size_t i = 0; i < 3; ++i) indices[3 * f + i] = reference.faces[f][i];
  std::vector<unsigned> optimized(indices.size());
  meshopt_optimizeVertexCacheFifo(optimized.data(), indices.data(), indices.size(), nv, cache_size);

  // meshoptimizer keeps each triangle's vertex cycle; recover which input face each output
  // triangle is by matching its rotation-normalised triple among the input faces that start at
  // the same (smallest) vertex: a bucket per vertex, filled by a counting sort and sorted by
  // triple (then face), so that a lookup is a bisection even in the bucket of a fan's apex.
  auto normalise = [](unsigned a, unsigned b, unsigned c) -> std::array<unsigned, 3> {
    if (a <= b && a <= c) return {a, b, c};
    if (b <= a && b <= c) return {b, c, a};
    return {c, a, b};
  };
  std::vector<std::array<unsigned, 3>> keys(nf);
  std::vector<std::size_t> bucket(nv + 1, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    keys[f] = normalise(indices[3 * f], indices[3 * f + 1], indices[3 * f + 2]);
    ++bucket[keys[f][0] + std::size_t{1}];
  }
  for (std::size_t v = 0; v < nv; ++v) bucket[v + 1] += bucket[v];
  std::vector<Index> faces_by_vertex(nf);
  {
    std::vector<std::size_t> fill(bucket.begin(), bucket.end() - 1);
    for (std::size_t f = 0; f < nf; ++f) faces_by_vertex[fill[keys[f][0]]++] = static_cast<Index>(f);
  }
  const auto by_key = [&](Index a, Index b) { return keys[a] < keys[b] || (keys[a] == keys[b] && a < b); };
  for (std::size_t v = 0; v < nv; ++v)
    if (bucket[v + 1] - bucket[v] > 1)
      std::sort(faces_by_vertex.begin() + static_cast<std::ptrdiff_t>(bucket[v]),
                faces_by_vertex.begin() + static_cast<std::ptrdiff_t>(bucket[v + 1]), by_key);
  std::vector<std::uint8_t> taken(nf, 0);
  std::vector<Index> face_order(nf);
  for (std::size_t k = 0; k < nf; ++k) {
    const auto key = normalise(optimized[3 * k], optimized[3 * k + 1], optimized[3 * k + 2]);
    // The first untaken input face with this triple (validated input has no duplicates).
    const auto end = faces_by_vertex.begin() + static_cast<std::ptrdiff_t>(bucket[key[0] + std::size_t{1}]);
    auto it = std::partition_point(faces_by_vertex.begin() + static_cast<std::ptrdiff_t>(bucket[key[0]]), end,
                                   [&](Index g) { return keys[g] < key; });
    while (it != end && keys[*it] == key && taken[*it]) ++it;
    if (it == end || keys[*it] != key)
      throw std::logic_error("reorder_for_locality: the triangle order is not a permutation of the faces");
    const Index f = *it;
    taken[f] = 1;
    face_order[k] = f;
  }

  return {std::move(face_order), first_appearance(optimized, nv)};
}

}  // namespace

std::vector<Index> reorder_for_locality(ReferenceMesh& reference, unsigned cache_size) {
  auto [face_order, vertex_order] = locality_orders(reference, cache_size);
  reference.permute(face_order, vertex_order);
  return face_order;
}

std::vector<Index> locality_vertex_order(const std::vector<Triangle>& faces, Index num_vertices,
                                         unsigned cache_size) {
  std::vector<unsigned> indices(3 * faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (std::size_t i = 0; i < 3; ++i) indices[3 * f + i] = faces[f][i];
  std::vector<unsigned> optimized(indices.size());
  meshopt_optimizeVertexCacheFifo(optimized.data(), indices.data(), indices.size(), num_vertices, cache_size);
  return first_appearance(optimized, num_vertices);
}

ReferenceMesh preprocess(const TriangleMesh& input, const PreprocessOptions& options, std::string_view name,
                         SliceStats* slice_stats, std::vector<Index> validated_across) {
  ReferenceMesh reference = ReferenceMesh::build(input, std::move(validated_across));
  const bool slicing = options.slice.spacing > 0.0;
  // The vertex normals read positions, faces and face normals only, which nothing changes before
  // the permutation (unless slicing replaces R): with a second thread they are computed while
  // the features, the density and the locality orders are (each writes only its own arrays).
  const bool parallel = options.threads != 1 && std::thread::hardware_concurrency() > 1;
  std::vector<Vec3> normal_sum, normal_fallback, vertex_normals;
  std::future<void> normals;
  const auto start_normals = [&] {
    if (!parallel) {
      compute_vertex_normals(reference);
      return;
    }
    const Index nv = reference.num_vertices();
    normal_sum.assign(nv, Vec3{});
    normal_fallback.assign(nv, Vec3{});
    vertex_normals.assign(nv, Vec3{});
    normals = std::async(std::launch::async, [&] {
      compute_vertex_normals(reference, normal_sum, normal_fallback, vertex_normals);
    });
  };
  const auto finish_normals = [&] {
    if (!normals.valid()) return;
    normals.get();
    reference.vertex_normals = std::move(vertex_normals);
  };
  if (!slicing) start_normals();
  tag_feature_edges(reference, options.features, name);
  reference.density = density_field(reference, options.density, name);  // before reordering: input ids
  // Slicing carries the features and the density (interpolated: curvature on needles is noisy).
  if (slicing) {
    reference = slice_mesh(reference, options.slice, slice_stats);
    start_normals();
  }
  if (options.reorder) {
    auto [face_order, vertex_order] = locality_orders(reference, options.tipsify_cache);
    finish_normals();
    reference.permute(face_order, vertex_order);
  }
  finish_normals();
  reference.skeleton =
      build_skeleton(reference, options.features.corner_angle_deg, options.features.corner_min_sector_deg);
  if (options.features.min_backbone_length > 0.0 &&
      drop_short_backbones(reference, reference.skeleton,
                           options.features.min_backbone_length * reference.bbox_diagonal) > 0)
    reference.skeleton =
        build_skeleton(reference, options.features.corner_angle_deg, options.features.corner_min_sector_deg);
  return reference;
}

}  // namespace isoremesh
