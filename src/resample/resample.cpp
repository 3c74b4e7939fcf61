// The resampling stage, in the paper's order (§4): samples and mutual tessellation (§4.2,
// §4.4 first half), global Delaunay restoration by flips, deletion of the original vertices,
// and the exact-budget fix-up.
#include "resample/resample.h"

#include <fmt/core.h>

#include "isoremesh/errors.h"
#include "mesh/delaunay_flips.h"
#include "resample/mutual_tessellation.h"
#include "resample/vertex_removal.h"

namespace isoremesh {

EvolvingMesh make_evolving_mesh(const ReferenceMesh& reference, const std::vector<SurfacePoint>& new_points,
                                const std::vector<Triangle>& triangles) {
  const Index n_old = reference.num_vertices();
  EvolvingMesh e;
  e.mesh = HalfedgeMesh(n_old + static_cast<Index>(new_points.size()), triangles);
  e.refs.resize(n_old + new_points.size());
  e.flags.assign(e.refs.size(), 0);
  for (Index v = 0; v < n_old; ++v) {
    if (reference.vertex_face[v] == kInvalidIndex) continue;
    e.refs[v] = reference.vertex_point(v);
    e.flags[v] = kVertexOld;
  }
  for (std::size_t k = 0; k < new_points.size(); ++k) e.refs[n_old + k] = new_points[k];
  e.update_positions(reference);
  for (Index h = 0; h < e.mesh.halfedges_size(); h += 2)
    if (!e.mesh.is_deleted_halfedge(h) && e.mesh.is_boundary_edge(h)) e.mesh.set_feature_edge(h, true);
  return e;
}

EvolvingMesh resample(const ReferenceMesh& reference, const ResampleOptions& options, ResampleReport* report) {
  // Until skeleton sampling lands, boundary vertices of R are kept as they are: they hold the
  // boundary loops exactly, and the surface receives the rest of the budget.
  std::vector<std::uint8_t> on_boundary(reference.num_vertices(), 0);
  for (Index f = 0; f < reference.num_faces(); ++f)
    for (int i = 0; i < 3; ++i)
      if (reference.is_boundary_edge(face_edge(f, i))) {
        on_boundary[reference.faces[f][static_cast<std::size_t>(i)]] = 1;
        on_boundary[reference.faces[f][static_cast<std::size_t>((i + 1) % 3)]] = 1;
      }
  std::size_t kept = 0;
  for (auto b : on_boundary) kept += b;
  if (options.target_vertices < kept + 3)
    throw InvalidOptions(fmt::format("a budget of {} vertices cannot hold the {} boundary vertices of the input",
                                     options.target_vertices, kept));
  const std::size_t surface_samples = options.target_vertices - kept;

  MutualTessellation tessellation = build_mutual_tessellation(reference, surface_samples, options.seed);
  EvolvingMesh e = make_evolving_mesh(reference, tessellation.new_points, tessellation.triangles);
  for (Index v = 0; v < reference.num_vertices(); ++v)
    if (on_boundary[v]) e.flags[v] = static_cast<std::uint8_t>(e.flags[v] | kVertexKeep | kVertexFeature);

  ResampleReport local;
  local.surface_samples = tessellation.new_points.size();
  local.flips = restore_delaunay(e.mesh, e.positions);
  const RemovalStats removal = remove_old_vertices(e, reference);
  local.old_vertices_removed = removal.removed;
  local.old_vertices_kept = removal.kept;
  Rng rng(options.seed ^ 0x5bd1e9955bd1e995ULL);
  local.budget_removals = enforce_budget(e, options.target_vertices, rng);
  if (e.mesh.num_vertices() != options.target_vertices) {
    throw RemeshFailure(fmt::format("resampling reached {} vertices instead of {} ({} original vertices could "
                                    "not be deleted)",
                                    e.mesh.num_vertices(), options.target_vertices, removal.kept));
  }
  local.flips += restore_delaunay(e.mesh, e.positions);
  e.garbage_collect();
  if (report != nullptr) *report = local;
  return e;
}

}  // namespace isoremesh
