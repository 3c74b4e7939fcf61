// Graded sizing fields: a multi-source Dijkstra over R's edges.
#include "preprocess/sizing_field.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace isoremesh::sizing {

double density_mass(const ReferenceMesh& r, const std::vector<double>& d) {
  double m = 0.0;
  for (Index f = 0; f < r.num_faces(); ++f) {
    const Triangle& t = r.faces[f];
    m += r.face_areas[f] * (d[t[0]] + d[t[1]] + d[t[2]]) / 3.0;
  }
  return m;
}

VertexNeighbours vertex_neighbours(const ReferenceMesh& r) {
  const Index nv = r.num_vertices();
  VertexNeighbours out;
  out.offset.assign(nv + 1, 0);
  for (const Triangle& t : r.faces)
    for (Index v : t) out.offset[v + 1] += 2;
  for (Index v = 0; v < nv; ++v) out.offset[v + 1] += out.offset[v];
  out.neighbour.resize(out.offset[nv]);
  std::vector<Index> fill(out.offset.begin(), out.offset.end() - 1);
  for (const Triangle& t : r.faces)
    for (std::size_t i = 0; i < 3; ++i) {
      out.neighbour[fill[t[i]]++] = t[(i + 1) % 3];
      out.neighbour[fill[t[i]]++] = t[(i + 2) % 3];
    }
  return out;
}

void propagate(const ReferenceMesh& r, const VertexNeighbours& neighbours, double gradation, double h_max,
               std::vector<double>& size) {
  using Entry = std::pair<double, Index>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (Index v = 0; v < size.size(); ++v)
    if (size[v] < std::numeric_limits<double>::infinity()) queue.push({size[v], v});
  while (!queue.empty()) {
    const auto [key, u] = queue.top();
    queue.pop();
    if (key > size[u] || key >= h_max) continue;
    for (Index k = neighbours.offset[u]; k < neighbours.offset[u + 1]; ++k) {
      const Index w = neighbours.neighbour[k];
      const double candidate = key + gradation * distance(r.positions[u], r.positions[w]);
      if (candidate < size[w]) {
        size[w] = candidate;
        queue.push({candidate, w});
      }
    }
  }
}

Raise raise_density(const std::vector<double>& base, const std::vector<double>& size, double mass, double n,
                    double cap) {
  Raise out;
  out.density = base;
  for (std::size_t v = 0; v < base.size(); ++v) {
    const double h = spacing(mass, n, base[v]);
    if (!(size[v] < h)) continue;
    const double factor = std::min(cap, (h / size[v]) * (h / size[v]));
    out.density[v] = base[v] * factor;
    ++out.raised;
    out.max_factor = std::max(out.max_factor, factor);
  }
  return out;
}

}  // namespace isoremesh::sizing
