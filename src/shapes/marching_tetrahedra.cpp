// Marching tetrahedra (Doi & Koide 1991; Bloomenthal's polygonizer) on a cubic grid whose cells
// are split into six Kuhn tetrahedra. Unlike marching cubes it has no ambiguous cases: the zero
// set of the piecewise-linear interpolant is a 2-manifold whenever no sample is exactly zero.
#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "shapes/builder.h"

namespace isoremesh::shapes {
namespace {

// Vertices are kept this fraction of their lattice edge away from its ends, which bounds every
// triangle's area away from zero (three points strictly inside three edges of a tetrahedron
// are never collinear).
constexpr double kEdgeMargin = 0.01;

// Cell corners are numbered by their offset bits: bit 0 = x, bit 1 = y, bit 2 = z. Kuhn's split
// walks from corner 0 to corner 7 along the axes in each of the 6 orders; neighbouring cells
// then split their shared face along the same diagonal.
struct Tetrahedra {
  std::array<std::array<int, 4>, 6> corners{};

  Tetrahedra() {
    std::array<int, 3> axes{0, 1, 2};
    std::size_t t = 0;
    do {
      std::array<int, 4>& tet = corners[t++];
      tet[0] = 0;
      tet[1] = 1 << axes[0];
      tet[2] = tet[1] | (1 << axes[1]);
      tet[3] = 7;
      // Positive orientation: det(b - a, c - a, d - a) > 0 (odd axis orders are mirrored).
      const auto offset = [](int c) {
        return Vec3{double(c & 1), double((c >> 1) & 1), double((c >> 2) & 1)};
      };
      if (dot(offset(tet[1]), cross(offset(tet[2]), offset(tet[3]))) < 0.0) std::swap(tet[2], tet[3]);
    } while (std::next_permutation(axes.begin(), axes.end()));
  }
};

int parity(const std::array<int, 4>& p) {
  int inversions = 0;
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = i + 1; j < 4; ++j) inversions += p[i] > p[j] ? 1 : 0;
  return inversions % 2;
}

}  // namespace

TriangleMesh marching_tetrahedra(const std::function<double(const Vec3&)>& f, const Vec3& lo, const Vec3& hi,
                                 int resolution) {
  detail::require(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z && is_finite(lo) && is_finite(hi),
                  "marching_tetrahedra", "the box must satisfy lo < hi componentwise");
  detail::require(resolution >= 1 && resolution <= 2000, "marching_tetrahedra",
                  fmt::format("resolution must be in [1, 2000], got {}", resolution));
  static const Tetrahedra kuhn;

  const Vec3 extent = hi - lo;
  const double h = std::max({extent.x, extent.y, extent.z}) / resolution;
  std::array<int, 3> cells{};
  for (int a = 0; a < 3; ++a)
    cells[std::size_t(a)] = std::max(1, static_cast<int>(std::ceil(extent[a] / h - 1e-9)));
  const Vec3 origin =
      lo - 0.5 * Vec3{cells[0] * h - extent.x, cells[1] * h - extent.y, cells[2] * h - extent.z};
  const int nx = cells[0] + 1;
  const int ny = cells[1] + 1;
  const int nz = cells[2] + 1;
  const auto grid_point = [&](int i, int j, int k) {
    return origin + h * Vec3{double(i), double(j), double(k)};
  };

  // Two z-layers of samples at a time.
  const std::size_t layer_size = std::size_t(nx) * std::size_t(ny);
  std::vector<double> below(layer_size);
  std::vector<double> above(layer_size);
  const auto sample_layer = [&](int k, std::vector<double>& layer) {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double value = f(grid_point(i, j, k));
        if (!std::isfinite(value))
          throw InvalidInput(fmt::format(
              "marching_tetrahedra: the function is not finite at grid point ({}, {}, {})", i, j, k));
        layer[std::size_t(j) * std::size_t(nx) + std::size_t(i)] = value;
      }
  };

  TriangleMesh mesh;
  // Lattice edge (lower grid point, direction bits) -> its vertex. Indices are handed out in
  // traversal order, so the mesh does not depend on the hash map's iteration order.
  std::unordered_map<std::uint64_t, Index> edge_vertex;

  sample_layer(0, above);
  for (int k = 0; k + 1 < nz; ++k) {
    std::swap(below, above);
    sample_layer(k + 1, above);
    for (int j = 0; j + 1 < ny; ++j) {
      for (int i = 0; i + 1 < nx; ++i) {
        std::array<double, 8> value{};
        int inside = 0;
        for (int c = 0; c < 8; ++c) {
          const std::size_t at = std::size_t(j + ((c >> 1) & 1)) * std::size_t(nx) + std::size_t(i + (c & 1));
          value[std::size_t(c)] = (c & 4) != 0 ? above[at] : below[at];
          inside += value[std::size_t(c)] < 0.0 ? 1 : 0;
        }
        if (inside == 0 || inside == 8) continue;

        const auto vertex_on = [&](int ca, int cb) {
          if ((ca & cb) != ca) std::swap(ca, cb);  // ca is the lower end: its bits are a subset of cb's
          const std::uint64_t point =
              (std::uint64_t(k + (ca >> 2)) * std::uint64_t(ny) + std::uint64_t(j + ((ca >> 1) & 1))) *
                  std::uint64_t(nx) +
              std::uint64_t(i + (ca & 1));
          const std::uint64_t key = point * 8 + std::uint64_t(ca ^ cb);
          const auto [it, inserted] = edge_vertex.try_emplace(key, static_cast<Index>(mesh.positions.size()));
          if (inserted) {
            const double va = value[std::size_t(ca)];
            const double vb = value[std::size_t(cb)];
            const double t = std::clamp(va / (va - vb), kEdgeMargin, 1.0 - kEdgeMargin);
            const Vec3 pa = grid_point(i + (ca & 1), j + ((ca >> 1) & 1), k + (ca >> 2));
            const Vec3 pb = grid_point(i + (cb & 1), j + ((cb >> 1) & 1), k + (cb >> 2));
            mesh.positions.push_back(pa + t * (pb - pa));
          }
          return it->second;
        };

        for (const auto& tet : kuhn.corners) {
          // Reorder the corners inside-first by an even permutation of the positively oriented
          // tetrahedron (swapping the last two if needed), so one canonical case per count.
          std::array<int, 4> order{};
          int n_in = 0;
          for (int c = 0; c < 4; ++c)
            if (value[std::size_t(tet[std::size_t(c)])] < 0.0) order[std::size_t(n_in++)] = c;
          if (n_in == 0 || n_in == 4) continue;
          int n_out = n_in;
          for (int c = 0; c < 4; ++c)
            if (value[std::size_t(tet[std::size_t(c)])] >= 0.0) order[std::size_t(n_out++)] = c;
          if (n_in == 3)
            std::rotate(order.begin(), order.begin() + 3, order.end());  // the outside corner first
          if (parity(order) != 0) std::swap(order[2], order[3]);
          const int a = tet[std::size_t(order[0])];
          const int b = tet[std::size_t(order[1])];
          const int c = tet[std::size_t(order[2])];
          const int d = tet[std::size_t(order[3])];
          if (n_in == 1) {
            // The triangle ab, ac, ad faces away from a, towards the outside.
            mesh.faces.push_back({vertex_on(a, b), vertex_on(a, c), vertex_on(a, d)});
          } else if (n_in == 3) {
            // Here a is the only outside corner: the same triangle, reversed.
            mesh.faces.push_back({vertex_on(a, b), vertex_on(a, d), vertex_on(a, c)});
          } else {
            // a, b inside: the quad ac, ad, bd, bc faces towards c and d.
            const Index q0 = vertex_on(a, c);
            const Index q1 = vertex_on(a, d);
            const Index q2 = vertex_on(b, d);
            const Index q3 = vertex_on(b, c);
            detail::add_quad(mesh, q0, q1, q2, q3);
          }
        }
      }
    }
  }
  return mesh;
}

}  // namespace isoremesh::shapes
