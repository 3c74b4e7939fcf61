// The density field (paper §3.1; ALGORITHM.md §3): discrete curvature after Dyn, Hormann, Kim and
// Levin (2001) with barycentric areas, c = α|K| + β|H|², clamped at a percentile so that the
// result does not depend on the model's scale, floored, contrasted, and graded by smoothing.
#include "preprocess/density.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "isoremesh/errors.h"
#include "isoremesh/validate.h"

namespace isoremesh {

namespace {

// The angle between a and b in [0, π], accurate near 0 and π (unlike acos of the dot product).
double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }

bool is_canonical(const ReferenceMesh& R, Index fe) {
  const Index other = R.across[fe];
  return other == kInvalidIndex || fe < other;
}

}  // namespace

bool parse_density_mode(std::string_view text, DensityMode& mode) {
  if (text == "uniform") {
    mode = DensityMode::uniform;
  } else if (text == "curvature") {
    mode = DensityMode::curvature;
  } else if (text == "user") {
    mode = DensityMode::user;
  } else {
    return false;
  }
  return true;
}

VertexCurvature compute_curvature(const ReferenceMesh& R) {
  const Index nv = R.num_vertices();
  const Index nf = R.num_faces();
  VertexCurvature out;
  out.gaussian.assign(nv, 0.0);
  out.mean.assign(nv, 0.0);
  out.angle_sum.assign(nv, 0.0);
  out.area.assign(nv, 0.0);
  out.boundary.assign(nv, 0);
  std::vector<double> bend(nv, 0.0);  // Σ ¼ℓβ over the interior edges at the vertex
  for (Index f = 0; f < nf; ++f) {
    const Triangle& t = R.faces[f];
    for (std::size_t i = 0; i < 3; ++i) {
      const Vec3& p = R.positions[t[i]];
      out.angle_sum[t[i]] += angle_between(R.positions[t[(i + 1) % 3]] - p, R.positions[t[(i + 2) % 3]] - p);
      out.area[t[i]] += R.face_areas[f] / 3.0;
    }
    for (int i = 0; i < 3; ++i) {
      const Index fe = face_edge(f, i);
      const Index a = t[static_cast<std::size_t>(i)];
      const Index b = t[static_cast<std::size_t>((i + 1) % 3)];
      if (R.is_boundary_edge(fe)) {
        out.boundary[a] = out.boundary[b] = 1;
        continue;
      }
      if (!is_canonical(R, fe)) continue;
      const Vec3& n1 = R.face_normals[f];
      const Vec3& n2 = R.face_normals[face_of(R.across[fe])];
      if (squared_norm(n1) == 0.0 || squared_norm(n2) == 0.0) continue;  // degenerate face: no normal
      const double quarter = 0.25 * distance(R.positions[a], R.positions[b]) * angle_between(n1, n2);
      bend[a] += quarter;
      bend[b] += quarter;
    }
  }
  for (Index v = 0; v < nv; ++v) {
    if (!(out.area[v] > 0.0)) continue;  // unreferenced
    const double full_angle = out.boundary[v] ? std::numbers::pi : 2.0 * std::numbers::pi;
    out.gaussian[v] = (full_angle - out.angle_sum[v]) / out.area[v];
    out.mean[v] = bend[v] / out.area[v];
  }
  return out;
}

double total_angle_defect(const VertexCurvature& curvature) {
  double sum = 0.0;
  for (std::size_t v = 0; v < curvature.angle_sum.size(); ++v) {
    if (!(curvature.area[v] > 0.0)) continue;
    sum += (curvature.boundary[v] ? std::numbers::pi : 2.0 * std::numbers::pi) - curvature.angle_sum[v];
  }
  return sum;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const double position = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto rank = static_cast<std::size_t>(std::llround(position));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank), values.end());
  return values[rank];
}

std::vector<double> combine_curvature(const VertexCurvature& curvature, double alpha, double beta) {
  std::vector<double> c(curvature.gaussian.size());
  for (std::size_t v = 0; v < c.size(); ++v)
    c[v] = alpha * std::abs(curvature.gaussian[v]) + beta * curvature.mean[v] * curvature.mean[v];
  return c;
}

std::vector<double> curvature_to_density(const std::vector<double>& c, double percentile, double floor,
                                         double contrast) {
  // The percentile runs over the curved vertices only: on a part made of planes joined by
  // creases and fillets the flat majority would otherwise pull c_max down into the fillets and
  // clamp the creases to the same density.
  std::vector<double> curved;
  curved.reserve(c.size());
  for (double x : c)
    if (x > 0.0) curved.push_back(x);
  const double c_max = quantile(std::move(curved), percentile);
  std::vector<double> d(c.size(), 1.0);
  if (!(c_max > 0.0)) return d;
  for (std::size_t v = 0; v < c.size(); ++v) {
    const double normalised = std::min(c[v], c_max) / c_max;
    d[v] = std::clamp(floor + (1.0 - floor) * std::pow(normalised, contrast), floor, 1.0);
  }
  return d;
}

void smooth_density(const ReferenceMesh& R, std::vector<double>& density, int iterations, double lambda) {
  if (iterations <= 0 || density.empty()) return;
  const Index nv = R.num_vertices();
  // Each undirected edge once, with its weight 1/ℓ.
  struct Edge {
    Index a, b;
    double w;
  };
  std::vector<Edge> edges;
  edges.reserve(3 * static_cast<std::size_t>(R.num_faces()) / 2 + 1);
  for (Index fe = 0; fe < 3 * R.num_faces(); ++fe) {
    if (!is_canonical(R, fe)) continue;
    const Triangle& t = R.faces[face_of(fe)];
    const Index a = t[static_cast<std::size_t>(edge_of(fe))];
    const Index b = t[static_cast<std::size_t>((edge_of(fe) + 1) % 3)];
    const double l = distance(R.positions[a], R.positions[b]);
    edges.push_back({a, b, l > 0.0 ? 1.0 / l : 0.0});
  }
  std::vector<double> weight(nv, 0.0);
  for (const Edge& e : edges) {
    weight[e.a] += e.w;
    weight[e.b] += e.w;
  }
  double lo = density[0], hi = density[0];
  for (double d : density) {
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  std::vector<double> sum(nv);
  for (int it = 0; it < iterations; ++it) {
    std::fill(sum.begin(), sum.end(), 0.0);
    for (const Edge& e : edges) {
      sum[e.a] += e.w * density[e.b];
      sum[e.b] += e.w * density[e.a];
    }
    // Jacobi: every vertex reads the previous iteration's values only (sum holds them all).
    for (Index v = 0; v < nv; ++v) {
      if (!(weight[v] > 0.0)) continue;
      const double average = sum[v] / weight[v];
      // Clamped so that round-off cannot step outside the range (and a constant stays bitwise).
      density[v] = std::clamp((1.0 - lambda) * density[v] + lambda * average, lo, hi);
    }
  }
}

void check_user_density(const std::vector<double>& values, std::size_t n, std::string_view values_name,
                        std::string_view name) {
  if (values.size() != n)
    throw InvalidInput(fmt::format("{}: {} has {} values for the {} vertices of the mesh", name, values_name,
                                   values.size(), n));
  for (std::size_t v = 0; v < n; ++v) {
    if (!std::isfinite(values[v]) || !(values[v] > 0.0))
      throw InvalidInput(
          fmt::format("{}: {} gives vertex {} the density {}; densities must be finite and positive", name,
                      values_name, v, values[v]));
  }
}

void check_density_options(const DensityOptions& o) {
  if (o.mode != DensityMode::curvature) return;
  if (!(o.contrast > 0.0) || !std::isfinite(o.contrast))
    throw InvalidOptions(fmt::format("the density contrast must be positive and finite, not {}", o.contrast));
  if (o.gradation < 0)
    throw InvalidOptions(fmt::format("the density gradation must not be negative, not {}", o.gradation));
  if (!(o.floor > 0.0 && o.floor <= 1.0))
    throw InvalidOptions(fmt::format("the density floor must lie in (0, 1], not {}", o.floor));
  if (!(o.clamp_percentile > 0.0 && o.clamp_percentile <= 1.0))
    throw InvalidOptions(
        fmt::format("the density clamp percentile must lie in (0, 1], not {}", o.clamp_percentile));
  if (!(o.smoothing_step > 0.0 && o.smoothing_step <= 1.0))
    throw InvalidOptions(
        fmt::format("the density smoothing step must lie in (0, 1], not {}", o.smoothing_step));
  if (!(o.gaussian_weight >= 0.0) || !(o.mean_weight >= 0.0) || !std::isfinite(o.gaussian_weight) ||
      !std::isfinite(o.mean_weight) || o.gaussian_weight + o.mean_weight == 0.0)
    throw InvalidOptions("the curvature weights must be finite, non-negative and not both zero");
}

std::vector<double> density_field(const ReferenceMesh& R, const DensityOptions& options,
                                  std::string_view name) {
  check_density_options(options);
  const Index nv = R.num_vertices();
  switch (options.mode) {
    case DensityMode::uniform:
      return std::vector<double>(nv, 1.0);
    case DensityMode::user: {
      check_user_density(options.values, nv, options.values_name, name);
      std::vector<double> d(nv);
      for (Index v = 0; v < nv; ++v) d[v] = options.values[R.input_vertex[v]];
      return d;
    }
    case DensityMode::curvature:
      break;
  }
  const VertexCurvature curvature = compute_curvature(R);
  std::vector<double> c = combine_curvature(curvature, options.gaussian_weight, options.mean_weight);
  // Round-off curvature (a plane's 1e-12) must not become a density contrast: c·diag² is
  // dimensionless, and below 1e-9 the surface is flat to double precision.
  const double flat = 1e-9 / std::max(R.bbox_diagonal * R.bbox_diagonal, std::numeric_limits<double>::min());
  for (Index v = 0; v < nv; ++v)
    if (c[v] < flat) c[v] = 0.0;
  // A boundary vertex's angle defect measures how the boundary turns, not how the surface bends
  // (a flat square's corners), and its mean curvature lacks the edges beyond the boundary: it
  // takes the mean c of its interior neighbours instead (ALGORITHM.md §3.1 [R], second option).
  std::vector<double> interior_sum(nv, 0.0);
  std::vector<std::uint32_t> interior_count(nv, 0);
  for (Index fe = 0; fe < 3 * R.num_faces(); ++fe) {
    if (!is_canonical(R, fe)) continue;
    const Triangle& t = R.faces[face_of(fe)];
    const Index a = t[static_cast<std::size_t>(edge_of(fe))];
    const Index b = t[static_cast<std::size_t>((edge_of(fe) + 1) % 3)];
    if (curvature.boundary[a] && !curvature.boundary[b]) {
      interior_sum[a] += c[b];
      ++interior_count[a];
    } else if (curvature.boundary[b] && !curvature.boundary[a]) {
      interior_sum[b] += c[a];
      ++interior_count[b];
    }
  }
  std::vector<double> referenced;
  referenced.reserve(nv);
  for (Index v = 0; v < nv; ++v) {
    if (curvature.boundary[v]) c[v] = interior_count[v] > 0 ? interior_sum[v] / interior_count[v] : 0.0;
    if (curvature.area[v] > 0.0) referenced.push_back(c[v]);
  }
  // The percentile is taken over the referenced vertices only; the others get the floor.
  const std::vector<double> graded =
      curvature_to_density(referenced, options.clamp_percentile, options.floor, options.contrast);
  std::vector<double> d(nv, options.floor);
  for (Index v = 0, k = 0; v < nv; ++v)
    if (curvature.area[v] > 0.0) d[v] = graded[k++];
  smooth_density(R, d, options.gradation, options.smoothing_step);
  return d;
}

DensityStats density_stats(const std::vector<double>& density, DensityMode mode) {
  DensityStats s;
  s.mode = mode;
  s.vertices = density.size();
  if (density.empty()) return s;
  std::vector<double> sorted = density;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  double sum = 0.0;
  for (double d : sorted) sum += d;
  s.mean = sum / static_cast<double>(sorted.size());
  auto at = [&](double q) {
    return sorted[static_cast<std::size_t>(std::llround(q * static_cast<double>(sorted.size() - 1)))];
  };
  s.p05 = at(0.05);
  s.p25 = at(0.25);
  s.p50 = at(0.50);
  s.p75 = at(0.75);
  s.p95 = at(0.95);
  return s;
}

std::vector<double> compute_density(const TriangleMesh& mesh, const DensityOptions& options,
                                    std::string_view name) {
  check_density_options(options);
  if (options.mode == DensityMode::user)
    check_user_density(options.values, mesh.num_vertices(), options.values_name, name);
  // Validation drops unreferenced vertices; a property of the input vertex ids says which survive.
  TriangleMesh copy;
  copy.positions = mesh.positions;
  copy.faces = mesh.faces;
  std::vector<double> ids(mesh.num_vertices());
  for (std::size_t v = 0; v < ids.size(); ++v) ids[v] = static_cast<double>(v);
  copy.vertex_properties.emplace("id", std::move(ids));
  validate_mesh(copy, name);
  const std::vector<double>& kept = copy.vertex_properties.at("id");

  DensityOptions local = options;
  if (options.mode == DensityMode::user) {
    local.values.resize(kept.size());
    for (std::size_t v = 0; v < kept.size(); ++v)
      local.values[v] = options.values[static_cast<std::size_t>(kept[v])];
  }
  const ReferenceMesh R = ReferenceMesh::build(copy);
  const std::vector<double> d = density_field(R, local, name);

  std::vector<double> out(mesh.num_vertices(), options.mode == DensityMode::curvature ? options.floor : 1.0);
  if (options.mode == DensityMode::user) out = options.values;
  for (std::size_t v = 0; v < kept.size(); ++v) out[static_cast<std::size_t>(kept[v])] = d[v];
  return out;
}

std::array<unsigned char, 3> density_colour(double density, double lo, double hi) {
  double t = hi > lo ? (density - lo) / (hi - lo) : 0.5;
  if (!std::isfinite(t)) t = 0.5;
  t = std::clamp(t, 0.0, 1.0);
  // Piecewise-linear ramp through blue, cyan, green, yellow, red at t = 0, ¼, ½, ¾, 1.
  constexpr double stops[5][3] = {{0, 0, 255}, {0, 255, 255}, {0, 255, 0}, {255, 255, 0}, {255, 0, 0}};
  const double x = 4.0 * t;
  const auto k = static_cast<std::size_t>(std::min(3.0, std::floor(x)));
  const double f = x - static_cast<double>(k);
  std::array<unsigned char, 3> rgb{};
  for (std::size_t c = 0; c < 3; ++c)
    rgb[c] = static_cast<unsigned char>(std::lround((1.0 - f) * stops[k][c] + f * stops[k + 1][c]));
  return rgb;
}

}  // namespace isoremesh
