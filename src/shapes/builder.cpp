// Helpers shared by the procedural shapes.
#include "shapes/builder.h"

#include <string>

#include "isoremesh/errors.h"

namespace isoremesh::shapes::detail {

void require(bool ok, std::string_view shape, std::string_view what) {
  if (!ok) throw InvalidOptions(std::string(shape) + ": " + std::string(what));
}

void add_quad(TriangleMesh& mesh, Index a, Index b, Index c, Index d) {
  const auto& p = mesh.positions;
  if (squared_norm(p[c] - p[a]) <= squared_norm(p[d] - p[b])) {
    mesh.faces.push_back({a, b, c});
    mesh.faces.push_back({a, c, d});
  } else {
    mesh.faces.push_back({a, b, d});
    mesh.faces.push_back({b, c, d});
  }
}

}  // namespace isoremesh::shapes::detail
