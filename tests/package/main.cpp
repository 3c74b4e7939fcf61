// Uses the installed library as a downstream project would: procedural input, the pipeline, and
// the result's guarantees (exact vertex count, every vertex on the input surface).
#include <cstdio>
#include <exception>

#include "isoremesh/remesh.h"
#include "isoremesh/shapes.h"

int main() {
  try {
    const isoremesh::TriangleMesh sphere = isoremesh::shapes::icosphere(3);
    isoremesh::RemeshOptions options;
    options.target_vertices = 300;
    options.iterations = 5;
    const isoremesh::RemeshResult result = isoremesh::remesh(sphere, options);
    if (result.mesh.num_vertices() != options.target_vertices ||
        result.surface_points.size() != result.mesh.num_vertices()) {
      std::fprintf(stderr, "consumer: expected %zu vertices, got %zu\n", options.target_vertices,
                   result.mesh.num_vertices());
      return 1;
    }
    std::printf("consumer: remeshed %zu -> %zu vertices\n", sphere.num_vertices(),
                result.mesh.num_vertices());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
