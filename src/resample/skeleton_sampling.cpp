// Skeleton sampling, paper §4.3, with the numerically stable root of the mass integral along an
// edge with linear density (ALGORITHM.md §7): delta = 2D / (d(x1) + sqrt(d(x1)^2 + 4kD)).
#include "resample/skeleton_sampling.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace isoremesh {

namespace {

struct EdgeSampleList {
  Index face_edge;
  double t;
};

}  // namespace

SkeletonSampling sample_skeleton(const ReferenceMesh& R, const ComponentBudget& budget,
                                 const SkeletonSamplingOptions& options) {
  SkeletonSampling out;
  const FeatureSkeleton& skeleton = R.skeleton;
  out.corner.assign(R.num_vertices(), 0);
  for (Index c : skeleton.corners) {
    out.corner[c] = 1;
    out.kept_vertices.push_back(c);
  }
  const std::size_t nc = budget.num_components();
  out.placed.assign(nc, 0);
  auto base_density = [&](Index v) { return options.sqrt_density ? std::sqrt(R.density[v]) : R.density[v]; };
  auto edge_length = [&](Index u, Index w) { return distance(R.positions[u], R.positions[w]); };

  // Per component: open backbones and total feature mass (at the base density).
  std::vector<std::size_t> open(nc, 0);
  std::vector<double> mass(nc, 0.0);
  std::vector<Index> component(skeleton.backbones.size());
  for (std::size_t b = 0; b < skeleton.backbones.size(); ++b) {
    const Backbone& bb = skeleton.backbones[b];
    component[b] = budget.component_of_face[face_of(bb.edges.front())];
    for (std::size_t k = 0; k < bb.edges.size(); ++k) {
      const Index u = bb.vertices[k], w = bb.vertices[(k + 1) % bb.vertices.size()];
      mass[component[b]] += 0.5 * edge_length(u, w) * (base_density(u) + base_density(w));
    }
    if (!bb.closed) ++open[component[b]];
  }
  // Local refinement where a backbone bends (see chord_tolerance): a factor >= 1 per vertex.
  std::vector<double> refine(R.num_vertices(), 1.0);
  if (options.chord_tolerance > 0.0) {
    const double max_turn = options.chord_max_turn_deg * std::numbers::pi / 180.0;
    for (std::size_t b = 0; b < skeleton.backbones.size(); ++b) {
      if (!options.chord_backbones.empty() && !options.chord_backbones[b]) continue;
      const Backbone& bb = skeleton.backbones[b];
      const Index c = component[b];
      const double gaps = static_cast<double>(open[c] + budget.feature_samples[c]);
      if (gaps <= 0.0 || mass[c] <= 0.0) continue;
      const std::size_t n = bb.vertices.size();
      for (std::size_t k = 0; k < n; ++k) {
        if (!bb.closed && (k == 0 || k + 1 == n)) continue;
        const Index v = bb.vertices[k];
        const Index a = bb.vertices[(k + n - 1) % n], w = bb.vertices[(k + 1) % n];
        const Vec3 in = R.positions[v] - R.positions[a], onward = R.positions[w] - R.positions[v];
        const double turn = std::atan2(norm(cross(in, onward)), dot(in, onward));
        if (turn > max_turn) continue;
        const double kappa = 2.0 * turn / (norm(in) + norm(onward));  // curvature of the polyline at v
        if (kappa <= 0.0) continue;
        const double spacing = (mass[c] / gaps) / base_density(v);  // partition spacing, in length
        const double allowed = std::sqrt(8.0 * options.chord_tolerance / kappa);
        if (spacing > allowed)
          refine[v] = std::max(refine[v], std::min(options.chord_max_refinement, spacing / allowed));
      }
    }
  }
  auto density = [&](Index v) { return base_density(v) * refine[v]; };
  std::vector<double> backbone_mass(skeleton.backbones.size(), 0.0);
  for (std::size_t b = 0; b < skeleton.backbones.size(); ++b) {
    const Backbone& bb = skeleton.backbones[b];
    for (std::size_t k = 0; k < bb.edges.size(); ++k) {
      const Index u = bb.vertices[k], w = bb.vertices[(k + 1) % bb.vertices.size()];
      backbone_mass[b] += 0.5 * edge_length(u, w) * (density(u) + density(w));
    }
  }

  // With refinement, the refined mass of a component may ask for more samples than its share:
  // then the spacing is widened evenly over all its backbones (not first come, first served).
  std::vector<double> refined_mass(nc, 0.0);
  for (std::size_t b = 0; b < skeleton.backbones.size(); ++b) refined_mass[component[b]] += backbone_mass[b];

  std::vector<EdgeSampleList> samples;
  std::vector<double> carry(nc, 0.0);
  std::vector<std::uint8_t> kept(R.num_vertices(), 0);
  for (Index c : skeleton.corners) kept[c] = 1;
  for (std::size_t b = 0; b < skeleton.backbones.size(); ++b) {
    const Backbone& bb = skeleton.backbones[b];
    const Index c = component[b];
    // Refinement may ask for more samples than the partition's share: the surface gives them.
    const std::size_t share =
        options.chord_tolerance > 0.0 ? budget.samples[c] / 2 : budget.feature_samples[c];
    const std::size_t available = share > out.placed[c] ? share - out.placed[c] : 0;
    const double gaps = static_cast<double>(open[c] + budget.feature_samples[c]);
    double spacing_global = gaps > 0.0 ? mass[c] / gaps : 0.0;  // R_f^{-1}
    if (options.chord_tolerance > 0.0 && spacing_global > 0.0)
      spacing_global = std::max(spacing_global, refined_mass[c] / static_cast<double>(share + open[c]));
    const double m = backbone_mass[b] + carry[c];
    long n = 0;
    if (spacing_global > 0.0) n = std::lround(bb.closed ? m / spacing_global : m / spacing_global - 1.0);
    n = std::clamp(n, 0L, static_cast<long>(available));
    // A loop needs three vertices to stay a loop; an open loop through one corner needs two more.
    const bool self_loop = !bb.closed && bb.vertices.front() == bb.vertices.back();
    const long minimum = bb.closed ? 3 : (self_loop ? 2 : 0);
    n = std::max(n, minimum);
    carry[c] = m - static_cast<double>(bb.closed ? n : n + 1) * spacing_global;
    if (n == 0) continue;
    const double spacing = backbone_mass[b] / static_cast<double>(bb.closed ? n : n + 1);
    double need = bb.closed ? 0.5 * spacing : spacing;
    long placed = 0;
    for (std::size_t k = 0; k < bb.edges.size() && placed < n; ++k) {
      const Index u = bb.vertices[k], w = bb.vertices[(k + 1) % bb.vertices.size()];
      const double l = edge_length(u, w);
      const double du = density(u), dw = density(w);
      double remaining = 0.5 * l * (du + dw);
      const double slope = (dw - du) / (2.0 * l);  // k of ALGORITHM.md §7
      double x1 = 0.0;
      while (placed < n && need <= remaining) {
        const double d1 = du + (dw - du) * x1 / l;
        const double radicand = std::max(0.0, d1 * d1 + 4.0 * slope * need);
        x1 += 2.0 * need / (d1 + std::sqrt(radicand));
        remaining -= need;
        need = spacing;
        ++placed;
        const double lambda = std::clamp(x1 / l, 0.0, 1.0);
        const Index fe = bb.edges[k];
        const Triangle& t = R.faces[face_of(fe)];
        const bool forward = t[static_cast<std::size_t>(edge_of(fe))] == u;
        if (lambda < options.snap || lambda > 1.0 - options.snap) {
          const Index v = lambda < 0.5 ? u : w;
          if (!kept[v]) {
            kept[v] = 1;
            out.kept_vertices.push_back(v);
            ++out.placed[c];
          }
          continue;
        }
        samples.push_back({fe, forward ? lambda : 1.0 - lambda});
        ++out.placed[c];
      }
      need -= remaining;
    }
  }

  // CSR over canonical face edges, parameters increasing.
  std::sort(samples.begin(), samples.end(), [](const EdgeSampleList& a, const EdgeSampleList& b) {
    return a.face_edge < b.face_edge || (a.face_edge == b.face_edge && a.t < b.t);
  });
  samples.erase(std::unique(samples.begin(), samples.end(),
                            [](const EdgeSampleList& a, const EdgeSampleList& b) {
                              return a.face_edge == b.face_edge && a.t == b.t;
                            }),
                samples.end());
  if (!samples.empty()) {
    out.edge_samples.offsets.assign(3 * static_cast<std::size_t>(R.num_faces()) + 1, 0);
    for (const auto& s : samples) ++out.edge_samples.offsets[s.face_edge + 1];
    for (std::size_t k = 1; k < out.edge_samples.offsets.size(); ++k)
      out.edge_samples.offsets[k] += out.edge_samples.offsets[k - 1];
    out.edge_samples.t.reserve(samples.size());
    for (const auto& s : samples) out.edge_samples.t.push_back(s.t);
  }
  return out;
}

}  // namespace isoremesh
