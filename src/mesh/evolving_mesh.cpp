#include "mesh/evolving_mesh.h"

namespace isoremesh {

void EvolvingMesh::garbage_collect() {
  std::vector<Index> map;
  mesh.garbage_collect(&map);
  std::size_t live = 0;
  for (std::size_t v = 0; v < map.size(); ++v) {
    if (map[v] == kInvalidIndex) continue;
    refs[map[v]] = refs[v];
    positions[map[v]] = positions[v];
    flags[map[v]] = flags[v];
    ++live;
  }
  refs.resize(live);
  positions.resize(live);
  flags.resize(live);
}

void EvolvingMesh::permute_vertices(const std::vector<Index>& order) {
  mesh.permute_vertices(order);
  mesh.renumber_by_vertices();
  auto permute = [&](auto& array) {
    auto old = array;
    for (std::size_t k = 0; k < order.size(); ++k) array[k] = old[order[k]];
  };
  permute(refs);
  permute(positions);
  permute(flags);
}

TriangleMesh EvolvingMesh::to_triangle_mesh() const {
  TriangleMesh out;
  out.positions = positions;
  out.faces = mesh.triangles();
  return out;
}

}  // namespace isoremesh
