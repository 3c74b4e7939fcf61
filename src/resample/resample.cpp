// The resampling stage, in the paper's order (§4): partition of the budget (§4.1), skeleton
// samples (§4.3), surface samples and mutual tessellation (§4.2, §4.4), global Delaunay
// restoration by flips, deletion of the original vertices and the exact-budget fix-up.
#include "resample/resample.h"

#include <fmt/core.h>

#include "isoremesh/errors.h"
#include "mesh/delaunay_flips.h"
#include "resample/skeleton_sampling.h"
#include "resample/vertex_removal.h"

namespace isoremesh {

EvolvingMesh make_evolving_mesh(const ReferenceMesh& reference, const MutualTessellation& tessellation,
                                const EdgeSamples& edge_samples) {
  const Index n_old = reference.num_vertices();
  const auto& new_points = tessellation.new_points;
  EvolvingMesh e;
  e.mesh = HalfedgeMesh(n_old + static_cast<Index>(new_points.size()), tessellation.triangles);
  e.refs.resize(n_old + new_points.size());
  e.flags.assign(e.refs.size(), 0);
  for (Index v = 0; v < n_old; ++v) {
    if (reference.vertex_face[v] == kInvalidIndex) continue;
    e.refs[v] = reference.vertex_point(v);
    e.flags[v] = kVertexOld;
  }
  for (std::size_t k = 0; k < new_points.size(); ++k) e.refs[n_old + k] = new_points[k];
  for (std::size_t k = 0; k < tessellation.num_edge_points; ++k) e.flags[n_old + k] = kVertexFeature;
  e.update_positions(reference);

  // Feature edges of E: the pieces of R's feature edges between consecutive samples.
  std::vector<Index> chain;
  for (Index fe = 0; fe < reference.feature.size(); ++fe) {
    if (!reference.feature[fe]) continue;
    const Index other = reference.across[fe];
    if (other != kInvalidIndex && other < fe) continue;  // canonical side only
    const Triangle& t = reference.faces[face_of(fe)];
    chain.clear();
    chain.push_back(t[static_cast<std::size_t>(edge_of(fe))]);
    if (!edge_samples.empty())
      for (std::size_t k = edge_samples.offsets[fe]; k < edge_samples.offsets[fe + 1]; ++k)
        chain.push_back(n_old + static_cast<Index>(k));
    chain.push_back(t[static_cast<std::size_t>((edge_of(fe) + 1) % 3)]);
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      const Index h = e.mesh.find_halfedge(chain[k], chain[k + 1]);
      if (h == HalfedgeMesh::kInvalid)
        throw RemeshFailure("a feature edge is missing from the mutual tessellation");
      e.mesh.set_feature_edge(h, true);
    }
  }
  return e;
}

EvolvingMesh resample(const ReferenceMesh& reference, const ResampleOptions& options,
                      ResampleReport* report) {
  PartitionOptions partition;
  partition.use_features = !reference.skeleton.backbones.empty();
  partition.corners = reference.skeleton.corners;
  partition.sqrt_feature_density = options.sqrt_feature_density;
  ComponentBudget budget = partition_budget(reference, options.target_vertices, partition);

  SkeletonSamplingOptions skeleton_options;
  skeleton_options.sqrt_density = options.sqrt_feature_density;
  skeleton_options.chord_tolerance = options.feature_chord_tolerance * reference.bbox_diagonal;
  skeleton_options.chord_backbones = options.feature_chord_backbones;
  const SkeletonSampling skeleton = sample_skeleton(reference, budget, skeleton_options);
  // The skeleton may place a few samples more or fewer than its share: the surface evens it out.
  for (std::size_t c = 0; c < budget.num_components(); ++c) {
    const std::size_t fixed = budget.corner_samples[c] + skeleton.placed[c];
    if (fixed >= budget.samples[c])
      throw InvalidOptions(
          fmt::format("a budget of {} vertices is too small for the feature skeleton of "
                      "component {} ({} corners and feature samples)",
                      options.target_vertices, c, fixed));
    budget.surface_samples[c] = budget.samples[c] - fixed;
    budget.feature_samples[c] = skeleton.placed[c];
  }

  MutualTessellationOptions tessellation_options;
  tessellation_options.seed = options.seed;
  tessellation_options.sampler = options.sampler;
  const MutualTessellation tessellation =
      build_mutual_tessellation(reference, budget, skeleton.edge_samples, tessellation_options);
  EvolvingMesh e = make_evolving_mesh(reference, tessellation, skeleton.edge_samples);
  for (Index v : skeleton.kept_vertices) {
    e.flags[v] = static_cast<std::uint8_t>(e.flags[v] | kVertexKeep | kVertexFeature);
    if (skeleton.corner[v]) e.flags[v] = static_cast<std::uint8_t>(e.flags[v] | kVertexCorner);
  }

  ResampleReport local;
  local.surface_samples = tessellation.new_points.size() - tessellation.num_edge_points;
  local.feature_samples = tessellation.num_edge_points + skeleton.kept_vertices.size();
  local.flips = restore_delaunay(e.mesh, e.positions);
  const RemovalStats removal = remove_old_vertices(e, reference);
  local.old_vertices_removed = removal.removed;
  local.old_vertices_kept = removal.kept;
  Rng rng(options.seed ^ 0x5bd1e9955bd1e995ULL);
  local.budget_removals = enforce_budget(e, options.target_vertices, rng);
  if (e.mesh.num_vertices() != options.target_vertices) {
    throw RemeshFailure(
        fmt::format("resampling reached {} vertices instead of {} ({} original vertices could "
                    "not be deleted)",
                    e.mesh.num_vertices(), options.target_vertices, removal.kept));
  }
  local.flips += restore_delaunay(e.mesh, e.positions);
  e.garbage_collect();
  if (report != nullptr) *report = local;
  return e;
}

}  // namespace isoremesh
