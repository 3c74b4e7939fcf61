// Small procedural meshes with known answers for the metrics tests (kept here so that these
// tests do not depend on the shapes library).
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "isoremesh/mesh.h"
#include "mesh/rng.h"

namespace isoremesh::test {

inline TriangleMesh tetrahedron() {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  return m;
}

inline TriangleMesh cube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  // Outward-facing quads split into two triangles each.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({Index(q[0]), Index(q[1]), Index(q[2])});
    m.faces.push_back({Index(q[0]), Index(q[2]), Index(q[3])});
  }
  return m;
}

//! Icosahedron subdivided `levels` times (each triangle into four), projected onto the sphere.
inline TriangleMesh icosphere(double radius, int levels, Vec3 center = {}) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  m.positions = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  m.faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
             {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : m.positions) p = normalized(p);
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<Index, Index>, Index> midpoint;
    auto mid = [&](Index a, Index b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      m.positions.push_back(normalized(m.positions[a] + m.positions[b]));
      const auto index = static_cast<Index>(m.positions.size() - 1);
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<Triangle> faces;
    for (const auto& f : m.faces) {
      const Index ab = mid(f[0], f[1]);
      const Index bc = mid(f[1], f[2]);
      const Index ca = mid(f[2], f[0]);
      faces.push_back({f[0], ab, ca});
      faces.push_back({f[1], bc, ab});
      faces.push_back({f[2], ca, bc});
      faces.push_back({ab, bc, ca});
    }
    m.faces = std::move(faces);
  }
  for (auto& p : m.positions) p = center + radius * p;
  return m;
}

//! Torus from an nu x nv grid, tube radius r around a circle of radius R (genus 1).
inline TriangleMesh torus(double R, double r, int nu, int nv) {
  TriangleMesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * std::numbers::pi * i / nu;
      const double v = 2 * std::numbers::pi * j / nv;
      m.positions.push_back(
          {(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  auto id = [&](int i, int j) { return Index(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

//! Planar n x n grid of squares in [0,1]^2, each split into two triangles (a disk).
inline TriangleMesh grid(int n) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.positions.push_back({double(i) / n, double(j) / n, 0.0});
  auto id = [&](int i, int j) { return Index(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

//! Appends b to a (disjoint union).
inline TriangleMesh disjoint_union(TriangleMesh a, const TriangleMesh& b, Vec3 offset = {}) {
  const auto base = static_cast<Index>(a.positions.size());
  for (const auto& p : b.positions) a.positions.push_back(p + offset);
  for (const auto& f : b.faces) a.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  return a;
}

inline Vec3 random_point(Rng& rng, double lo, double hi) {
  return {lo + (hi - lo) * rng.uniform(), lo + (hi - lo) * rng.uniform(), lo + (hi - lo) * rng.uniform()};
}

//! A soup of `n` random triangles of size about `size` in the unit cube.
inline TriangleMesh random_soup(Rng& rng, std::size_t n, double size) {
  TriangleMesh m;
  for (std::size_t f = 0; f < n; ++f) {
    const Vec3 c = random_point(rng, 0.0, 1.0);
    for (int k = 0; k < 3; ++k) m.positions.push_back(c + random_point(rng, -size, size));
    const auto b = static_cast<Index>(3 * f);
    m.faces.push_back({b, b + 1, b + 2});
  }
  return m;
}

}  // namespace isoremesh::test
