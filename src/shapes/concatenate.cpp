// Mesh concatenation, and the two-component scene of the end-to-end tests (ALGORITHM.md §15).
#include <fmt/core.h>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"

namespace isoremesh::shapes {

TriangleMesh concatenate(const TriangleMesh& a, const TriangleMesh& b) {
  for (const auto& [name, values] : a.vertex_properties)
    if (!b.vertex_properties.contains(name))
      throw InvalidInput(
          fmt::format("concatenate: vertex property '{}' is present in the first mesh only", name));
  for (const auto& [name, values] : b.vertex_properties)
    if (!a.vertex_properties.contains(name))
      throw InvalidInput(
          fmt::format("concatenate: vertex property '{}' is present in the second mesh only", name));
  if (a.num_vertices() + b.num_vertices() >= kInvalidIndex)
    throw InvalidInput("concatenate: too many vertices for 32-bit indices");

  TriangleMesh mesh = a;
  const Index offset = static_cast<Index>(a.num_vertices());
  mesh.positions.insert(mesh.positions.end(), b.positions.begin(), b.positions.end());
  mesh.faces.reserve(a.num_faces() + b.num_faces());
  for (const Triangle& t : b.faces) mesh.faces.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  for (auto& [name, values] : mesh.vertex_properties) {
    const auto& more = b.vertex_properties.at(name);
    values.insert(values.end(), more.begin(), more.end());
  }
  return mesh;
}

TriangleMesh two_components() {
  TriangleMesh torus = uv_torus(1.0, 0.3, 48, 16);
  for (Vec3& p : torus.positions) p.x += 3.5;
  return concatenate(icosphere(3), torus);
}

}  // namespace isoremesh::shapes
