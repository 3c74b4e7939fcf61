// Surface grading: the chord error model per vertex (curvature and input faceting over the
// non-feature edges), sources where the budget spacing exceeds the tolerance, and a multi-source
// Dijkstra over R's edges for the graded sizing field min_v(s_v + g·dist(u, v)).
#include "preprocess/surface_grading.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "preprocess/sizing_field.h"

namespace isoremesh {

namespace {

double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }

}  // namespace

SurfaceChordModel surface_chord_model(const ReferenceMesh& r) {
  const Index nv = r.num_vertices();
  SurfaceChordModel model;
  model.curvature.assign(nv, 0.0);
  model.facet.assign(nv, 0.0);
  std::vector<double> bend(nv, 0.0), area(nv, 0.0), angle_sum(nv, 0.0), edge_curvature(nv, 0.0);
  std::vector<std::uint8_t> on_line(nv, 0);
  for (Index f = 0; f < r.num_faces(); ++f) {
    const Triangle& t = r.faces[f];
    for (std::size_t i = 0; i < 3; ++i) {
      const Vec3& p = r.positions[t[i]];
      angle_sum[t[i]] += angle_between(r.positions[t[(i + 1) % 3]] - p, r.positions[t[(i + 2) % 3]] - p);
      area[t[i]] += r.face_areas[f] / 3.0;
    }
    for (int i = 0; i < 3; ++i) {
      const Index fe = face_edge(f, i);
      const Index a = t[static_cast<std::size_t>(i)];
      const Index b = t[static_cast<std::size_t>((i + 1) % 3)];
      if (r.is_boundary_edge(fe) || r.is_feature_edge(fe)) {
        on_line[a] = on_line[b] = 1;
        continue;
      }
      const Index g = face_of(r.across[fe]);
      const Vec3& n1 = r.face_normals[f];
      const Vec3& n2 = r.face_normals[g];
      if (squared_norm(n1) == 0.0 || squared_norm(n2) == 0.0) continue;  // degenerate face: no normal
      const double length = distance(r.positions[a], r.positions[b]);
      if (!(length > 0.0)) continue;
      const double beta = angle_between(n1, n2);
      // Each face sees the edge once: its own facet width, half the edge's bend (both sides add up).
      const double facet = (2.0 * r.face_areas[f] / length) * beta / 8.0;
      model.facet[a] = std::max(model.facet[a], facet);
      model.facet[b] = std::max(model.facet[b], facet);
      bend[a] += 0.125 * length * beta;
      bend[b] += 0.125 * length * beta;
      // Across the edge: its dihedral over the mean width of the two faces.
      const double width = (r.face_areas[f] + r.face_areas[g]) / length;
      if (width > 0.0) {
        edge_curvature[a] = std::max(edge_curvature[a], beta / width);
        edge_curvature[b] = std::max(edge_curvature[b], beta / width);
      }
    }
  }
  for (Index v = 0; v < nv; ++v) {
    if (!(area[v] > 0.0)) continue;  // unreferenced
    const double h = bend[v] / area[v];
    if (on_line[v]) {
      model.curvature[v] = edge_curvature[v];
    } else {
      const double k = (2.0 * std::numbers::pi - angle_sum[v]) / area[v];
      model.curvature[v] = h + std::sqrt(std::max(h * h - k, 0.0));
    }
  }
  return model;
}

SurfaceGradingStats grade_density_at_surface(ReferenceMesh& r, const SurfaceGradingOptions& options) {
  SurfaceGradingStats stats;
  if (!(options.tolerance > 0.0) || options.target_vertices == 0 || r.num_faces() == 0) return stats;
  const Index nv = r.num_vertices();
  const SurfaceChordModel model = surface_chord_model(r);
  const double min_ratio = 1.0 / std::max(1.0, options.max_refinement);
  const double tol = options.tolerance;
  const std::vector<double> base = r.density;
  auto mass_of = [&](const std::vector<double>& d) { return sizing::density_mass(r, d); };
  const double n = static_cast<double>(options.target_vertices);
  auto spacing = [&](double mass, double d) { return sizing::spacing(mass, n, d); };
  // The allowed spacing of each curved vertex (independent of the mass).
  std::vector<double> allowed(nv, std::numeric_limits<double>::infinity());
  for (Index v = 0; v < nv; ++v) {
    if (!(model.curvature[v] > 0.0)) continue;
    const double sag = std::max(tol - model.facet[v], options.min_sag_share * tol);
    allowed[v] = std::sqrt(8.0 * sag / model.curvature[v]);
  }

  const sizing::VertexNeighbours neighbours = sizing::vertex_neighbours(r);

  // Sources at the spacing of a density of mass `mass`.
  auto find_sources = [&](double mass, std::vector<std::uint8_t>& source) {
    source.assign(nv, 0);
    std::size_t count = 0;
    for (Index v = 0; v < nv; ++v) {
      if (!(model.curvature[v] > 0.0)) continue;
      const double h = spacing(mass, base[v]);
      if (model.curvature[v] * h * h / 8.0 + model.facet[v] > tol && allowed[v] < h) {
        source[v] = 1;
        ++count;
      }
    }
    return count;
  };

  auto grade = [&](double mass, const std::vector<std::uint8_t>& source) {
    std::vector<double> size(nv, std::numeric_limits<double>::infinity());
    double h_max = 0.0;
    for (Index v = 0; v < nv; ++v) h_max = std::max(h_max, spacing(mass, base[v]));
    for (Index v = 0; v < nv; ++v)
      if (source[v]) size[v] = std::max(allowed[v], min_ratio * spacing(mass, base[v]));
    sizing::propagate(r, neighbours, options.gradation, h_max, size);
    sizing::Raise raise = sizing::raise_density(base, size, mass, n, 1.0 / (min_ratio * min_ratio));
    stats.graded_vertices = raise.raised;
    stats.max_factor = raise.max_factor;
    return std::move(raise.density);
  };

  // The budget stays N: the raise makes the rest coarser, which the next round sees (more of the
  // curved surface may now exceed the tolerance). Repeat until the sources and the mass settle.
  // With the same sources two rounds running, the mass M takes a secant step on F(M) − M (F the
  // mass of the field graded at M): plain iteration converges like (raised share)^rounds, too
  // slowly where the curved parts are a large share of the surface.
  const double mass0 = mass_of(base);
  const double max_mass = mass0 / (min_ratio * min_ratio);
  double mass = mass0, last_mass = 0.0, last_gap = 0.0;
  std::vector<std::uint8_t> source, previous;
  for (int round = 0; round < options.max_rounds; ++round) {
    const std::size_t count = find_sources(mass, source);
    if (count == 0) break;
    std::vector<double> graded = grade(mass, source);
    const double next = mass_of(graded);
    r.density = std::move(graded);
    stats.sources = count;
    stats.source = source;
    stats.mass = mass;
    stats.rounds = round + 1;
    const double gap = next - mass;
    const bool same = source == previous;
    if (same && std::abs(gap) <= 1e-3 * mass) break;
    double step = next;
    if (same && gap != last_gap) {
      const double secant = mass - gap * (mass - last_mass) / (gap - last_gap);
      if (std::isfinite(secant) && secant > 0.0) step = std::min(secant, max_mass);
    }
    last_mass = mass;
    last_gap = gap;
    mass = step;
    previous = source;
  }
  return stats;
}

}  // namespace isoremesh
