// Mutual tessellation [Turk 1992] (paper §4.4; ALGORITHM.md §8.1, §8.2): per-face local Delaunay
// triangulations of the surface and edge samples, stitched into one soup through shared global
// ids of the original vertices and of the edge samples.
#include "resample/mutual_tessellation.h"

#include <fmt/format.h>

#include <numeric>

#include "isoremesh/errors.h"
#include "resample/triangle_sampling.h"

namespace isoremesh {
namespace {

bool is_canonical(const ReferenceMesh& R, Index fe) { return R.is_boundary_edge(fe) || fe < R.across[fe]; }

void validate(const ReferenceMesh& R, const EdgeSamples& edges) {
  if (edges.offsets.empty()) {
    if (!edges.t.empty()) throw InvalidInput("edge samples: parameters given without offsets");
    return;
  }
  const std::size_t nfe = 3 * static_cast<std::size_t>(R.num_faces());
  if (edges.offsets.size() != nfe + 1 || edges.offsets.front() != 0 || edges.offsets.back() != edges.t.size())
    throw InvalidInput(fmt::format("edge samples: expected {} offsets ending at {}, got {}", nfe + 1,
                                   edges.t.size(), edges.offsets.size()));
  for (std::size_t fe = 0; fe < nfe; ++fe) {
    if (edges.offsets[fe + 1] < edges.offsets[fe])
      throw InvalidInput(fmt::format("edge samples: offsets decrease at face edge {}", fe));
    if (edges.offsets[fe + 1] > edges.offsets[fe] && !is_canonical(R, static_cast<Index>(fe)))
      throw InvalidInput(
          fmt::format("edge samples: face edge {} (face {}, edge {}) is not the canonical side of its edge; "
                      "give its samples on "
                      "face edge {}",
                      fe, fe / 3, fe % 3, R.across[fe]));
  }
}

}  // namespace

MutualTessellation build_mutual_tessellation(const ReferenceMesh& R, const ComponentBudget& budget,
                                             const EdgeSamples& edge_samples,
                                             const MutualTessellationOptions& options) {
  validate(R, edge_samples);
  const Index nf = R.num_faces();
  const Index nv = R.num_vertices();
  const std::vector<std::uint32_t> counts = triangle_sample_counts(R, budget);
  const std::size_t num_surface = std::accumulate(counts.begin(), counts.end(), std::size_t{0});
  const std::size_t num_edge = edge_samples.t.size();
  if (static_cast<std::size_t>(nv) + num_edge + num_surface >= kInvalidIndex)
    throw InvalidOptions(fmt::format("mutual tessellation: {} vertices exceed the 32-bit index range",
                                     static_cast<std::size_t>(nv) + num_edge + num_surface));

  MutualTessellation result;
  result.num_old_vertices = nv;
  result.num_edge_points = num_edge;
  result.new_points.reserve(num_edge + num_surface);
  // Each interior sample adds two triangles, each edge sample one per incident face.
  const std::size_t expected_triangles = nf + 2 * num_surface + 2 * num_edge;
  result.triangles.reserve(expected_triangles);
  result.triangle_face.reserve(expected_triangles);

  const bool has_edges = !edge_samples.offsets.empty();
  if (has_edges) {
    for (Index fe = 0; fe < 3 * nf; ++fe) {
      const int i = edge_of(fe);
      for (std::size_t q = edge_samples.offsets[fe]; q < edge_samples.offsets[fe + 1]; ++q) {
        SurfacePoint p;
        p.face = face_of(fe);
        p.bary = {0.0, 0.0, 0.0};
        p.bary[static_cast<std::size_t>(i)] = 1.0 - edge_samples.t[q];
        p.bary[static_cast<std::size_t>((i + 1) % 3)] = edge_samples.t[q];
        result.new_points.push_back(p);
      }
    }
  }

  const BarycentricSampler density_sampler = [&R](Index f, Rng& r) {
    const Triangle& t = R.faces[f];
    const std::array<double, 3> d{R.density[t[0]], R.density[t[1]], R.density[t[2]]};
    return d[0] == d[1] && d[1] == d[2] ? uniform_barycentric(r) : linear_density_barycentric(r, d);
  };
  const BarycentricSampler& sampler = options.sampler ? options.sampler : density_sampler;
  Rng rng(options.seed);
  LocalDelaunay workspace;
  std::vector<Index> global;  // local point id -> global vertex id, reused
  for (Index f = 0; f < nf; ++f) {
    std::array<EdgePoints, 3> edges{};
    std::array<Index, 3> edge_base{};  // global id of the canonical side's first parameter
    std::size_t num_edge_points = 0;
    if (has_edges) {
      for (int i = 0; i < 3; ++i) {
        const Index fe = face_edge(f, i);
        const Index owner = is_canonical(R, fe) ? fe : R.across[fe];
        const std::size_t begin = edge_samples.offsets[owner];
        const std::size_t end = edge_samples.offsets[owner + 1];
        edges[static_cast<std::size_t>(i)] =
            EdgePoints{std::span<const double>(edge_samples.t.data() + begin, end - begin), owner != fe};
        edge_base[static_cast<std::size_t>(i)] = nv + static_cast<Index>(begin);
        num_edge_points += end - begin;
      }
    }
    const std::uint32_t n = counts[f];
    if (n == 0 && num_edge_points == 0) {
      result.triangles.push_back(R.faces[f]);
      result.triangle_face.push_back(f);
      continue;
    }
    workspace.triangulate(R, f, n, rng, edges, sampler, options.local);

    const auto& points = workspace.points();
    global.resize(points.size());
    for (std::size_t k = 0; k < 3; ++k) global[k] = R.faces[f][k];
    std::size_t local = 3;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t m = edges[i].t.size();
      for (std::size_t q = 0; q < m; ++q)  // a from_end list was inserted reversed
        global[local++] = edge_base[i] + static_cast<Index>(edges[i].from_end ? m - 1 - q : q);
    }
    for (; local < points.size(); ++local) {
      global[local] = nv + static_cast<Index>(result.new_points.size());
      result.new_points.push_back(SurfacePoint{f, points[local]});
    }
    for (std::size_t t = 0; t < workspace.num_triangles(); ++t) {
      const auto& tri = workspace.triangle(t);
      result.triangles.push_back({global[tri[0]], global[tri[1]], global[tri[2]]});
      result.triangle_face.push_back(f);
    }
  }
  return result;
}

MutualTessellation build_mutual_tessellation(const ReferenceMesh& R, std::size_t total_samples,
                                             std::uint64_t seed) {
  const ComponentBudget budget = partition_budget(R, total_samples);
  MutualTessellationOptions options;
  options.seed = seed;
  return build_mutual_tessellation(R, budget, EdgeSamples{}, options);
}

}  // namespace isoremesh
