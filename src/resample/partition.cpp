// Sample partitioning (paper §4.1; ALGORITHM.md §5, §4 pitfall, §8.4 budget versus topology):
// per-component budgets by largest remainder, lifted to topological minima, then the
// surface/feature split of each component by the hexagonal-sampling formula.
#include "resample/partition.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <utility>

#include "isoremesh/errors.h"

namespace isoremesh {
namespace {

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), Index{0}); }
  Index find(Index x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];  // path halving
      x = parent_[x];
    }
    return x;
  }
  void unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<Index> parent_;
};

// Smallest n >= 4 with (n-3)(n-4) >= 12g, i.e. n >= (7 + sqrt(1+48g))/2, in integers.
std::size_t heawood_bound(std::size_t genus) {
  if (genus == 2) return 10;  // the one exception of the Map Colour Theorem [Jungerman & Ringel]
  std::size_t n = 4;
  while ((n - 3) * (n - 4) < 12 * genus) ++n;
  return n;
}

// The real-valued split for one component or the whole mesh: returns (surface rate S_s/D_s,
// feature samples per unit feature mass). `free_samples` = S - C.
std::pair<double, double> sampling_rates(double free_samples, double surface_mass, double surface_area,
                                         double feature_mass, double feature_length,
                                         bool sqrt_feature_density) {
  if (free_samples <= 0.0) return {0.0, 0.0};
  if (feature_mass <= 0.0 || feature_length <= 0.0) return {free_samples / surface_mass, 0.0};
  if (sqrt_feature_density) {
    // D_s x² + k D_f' x + C - S = 0 with x = √(S_s/D_s) and k = 3^(1/4)/√2 (ALGORITHM §5 [R]).
    const double k = std::pow(3.0, 0.25) / std::sqrt(2.0);
    const double b = k * feature_mass;
    const double x = 2.0 * free_samples / (b + std::sqrt(b * b + 4.0 * surface_mass * free_samples));
    return {x * x, k * x};
  }
  // a r² + b r + C - S = 0, cancellation-free root (ALGORITHM §5).
  const double mean_surface_density = surface_mass / surface_area;
  const double mean_feature_density = feature_mass / feature_length;
  const double a = (2.0 / std::sqrt(3.0)) * surface_mass * mean_feature_density * mean_feature_density /
                   mean_surface_density;
  const double b = feature_mass;
  const double r = 2.0 * free_samples / (b + std::sqrt(b * b + 4.0 * a * free_samples));
  return {(free_samples - r * feature_mass) / surface_mass, r};
}

// Integer counts proportional to `shares` summing to `total` (largest remainder; ties to the
// lower index).
std::vector<std::size_t> largest_remainder(const std::vector<double>& shares, std::size_t total) {
  const std::size_t k = shares.size();
  std::vector<std::size_t> counts(k, 0);
  if (k == 0) return counts;
  const double sum = std::accumulate(shares.begin(), shares.end(), 0.0);
  std::vector<double> remainder(k, 0.0);
  std::size_t assigned = 0;
  for (std::size_t c = 0; c < k; ++c) {
    const double q = sum > 0.0 ? static_cast<double>(total) * (shares[c] / sum) : 0.0;
    const double fl = std::floor(q);
    counts[c] = static_cast<std::size_t>(fl);
    remainder[c] = q - fl;
    assigned += counts[c];
  }
  std::vector<std::size_t> order(k);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return remainder[a] > remainder[b]; });
  // Round-off can leave the floors a few samples off in either direction; fix up cyclically.
  for (std::size_t i = 0; assigned < total; i = (i + 1) % k, ++assigned) ++counts[order[i]];
  for (std::size_t i = k; assigned > total;) {
    i = (i == 0 ? k : i) - 1;  // from the smallest remainder up
    if (counts[order[i]] > 0) {
      --counts[order[i]];
      --assigned;
    }
  }
  return counts;
}

}  // namespace

SurfaceFeatureSplit split_surface_features(std::size_t samples, double surface_mass, double surface_area,
                                           double feature_mass, double feature_length, std::size_t corners,
                                           bool sqrt_feature_density) {
  if (samples < corners)
    throw InvalidOptions(
        fmt::format("a component has {} skeleton corners but only {} samples", corners, samples));
  SurfaceFeatureSplit split;
  split.corners = corners;
  const std::size_t free_samples = samples - corners;
  const double feature_rate = sampling_rates(static_cast<double>(free_samples), surface_mass, surface_area,
                                             feature_mass, feature_length, sqrt_feature_density)
                                  .second;
  const double feature = std::round(feature_rate * feature_mass);
  split.feature = std::min(free_samples, static_cast<std::size_t>(std::max(0.0, feature)));
  split.surface = free_samples - split.feature;
  return split;
}

std::size_t minimum_vertices(const ComponentTopology& topology) {
  const std::size_t closed = heawood_bound(topology.genus);
  const std::size_t b = topology.boundary_loops;
  if (b == 0) return closed;
  std::size_t n = std::max<std::size_t>({3, 3 * b, closed > b ? closed - b : 0});
  // Euler/edge-count bound: E = 3V - 3χ - B_e <= V(V-1)/2 with B_e <= V.
  const long long chi = topology.euler_characteristic();
  auto euler_ok = [chi](std::size_t v) {
    const long long x = static_cast<long long>(v);
    return x * x - 5 * x + 6 * chi >= 0;
  };
  while (!euler_ok(n)) ++n;
  return n;
}

ComponentBudget partition_budget(const ReferenceMesh& R, std::size_t total_samples,
                                 const PartitionOptions& options) {
  const Index nf = R.num_faces();
  const Index nv = R.num_vertices();
  ComponentBudget budget;
  budget.component_of_face.assign(nf, kInvalidIndex);
  if (nf == 0) {
    if (total_samples > 0)
      throw InvalidOptions("partition_budget: the reference mesh has no faces to sample");
    return budget;
  }

  // Components through shared vertices, numbered by first face.
  DisjointSets vertex_sets(nv);
  for (const Triangle& t : R.faces) {
    vertex_sets.unite(t[0], t[1]);
    vertex_sets.unite(t[0], t[2]);
  }
  std::vector<Index> component_of_root(nv, kInvalidIndex);
  Index num_components = 0;
  for (Index f = 0; f < nf; ++f) {
    const Index root = vertex_sets.find(R.faces[f][0]);
    if (component_of_root[root] == kInvalidIndex) component_of_root[root] = num_components++;
    budget.component_of_face[f] = component_of_root[root];
  }

  const std::size_t k = num_components;
  budget.topology.assign(k, {});
  budget.surface_mass.assign(k, 0.0);
  budget.feature_mass.assign(k, 0.0);
  budget.corner_samples.assign(k, 0);
  std::vector<double> surface_area(k, 0.0);
  std::vector<double> feature_length(k, 0.0);
  std::vector<std::size_t> boundary_face_edges(k, 0);
  std::vector<double> mass_compensation(k, 0.0);  // Kahan, as in triangle_sample_counts

  DisjointSets loop_sets(nv);
  for (Index f = 0; f < nf; ++f) {
    const Index c = budget.component_of_face[f];
    ++budget.topology[c].faces;
    const double y = face_mass(R, f) - mass_compensation[c];
    const double t = budget.surface_mass[c] + y;
    mass_compensation[c] = (t - budget.surface_mass[c]) - y;
    budget.surface_mass[c] = t;
    surface_area[c] += R.face_areas[f];
    for (int i = 0; i < 3; ++i) {
      const Index fe = face_edge(f, i);
      const Index a = R.faces[f][static_cast<std::size_t>(i)];
      const Index b = R.faces[f][static_cast<std::size_t>((i + 1) % 3)];
      if (R.is_boundary_edge(fe)) {
        ++boundary_face_edges[c];
        loop_sets.unite(a, b);
      }
      const bool canonical = R.is_boundary_edge(fe) || fe < R.across[fe];
      if (options.use_features && canonical && R.is_feature_edge(fe)) {
        const double length = distance(R.positions[a], R.positions[b]);
        const double da = options.sqrt_feature_density ? std::sqrt(R.density[a]) : R.density[a];
        const double db = options.sqrt_feature_density ? std::sqrt(R.density[b]) : R.density[b];
        feature_length[c] += length;
        budget.feature_mass[c] += length * 0.5 * (da + db);
      }
    }
  }
  std::vector<std::uint8_t> loop_counted(nv, 0);
  for (Index f = 0; f < nf; ++f) {
    for (int i = 0; i < 3; ++i) {
      if (!R.is_boundary_edge(face_edge(f, i))) continue;
      const Index root = loop_sets.find(R.faces[f][static_cast<std::size_t>(i)]);
      if (loop_counted[root] == 0) {
        loop_counted[root] = 1;
        ++budget.topology[budget.component_of_face[f]].boundary_loops;
      }
    }
  }
  for (Index v = 0; v < nv; ++v)
    if (R.vertex_face[v] != kInvalidIndex)
      ++budget.topology[budget.component_of_face[R.vertex_face[v]]].vertices;
  for (std::size_t c = 0; c < k; ++c) {
    ComponentTopology& topo = budget.topology[c];
    topo.edges = (3 * topo.faces + boundary_face_edges[c]) / 2;
    const long long twice_genus =
        2 - topo.euler_characteristic() - static_cast<long long>(topo.boundary_loops);
    topo.genus = twice_genus > 0 ? static_cast<std::size_t>(twice_genus / 2) : 0;
    if (!(budget.surface_mass[c] > 0.0)) {
      const auto first = static_cast<std::size_t>(
          std::find(budget.component_of_face.begin(), budget.component_of_face.end(), static_cast<Index>(c)) -
          budget.component_of_face.begin());
      throw InvalidInput(fmt::format("reference mesh component {} (first face {}) has zero area", c, first));
    }
  }

  if (options.use_features) {
    std::vector<Index> corners = options.corners;
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    for (Index v : corners) {
      if (v >= nv || R.vertex_face[v] == kInvalidIndex)
        throw InvalidOptions(fmt::format("partition_budget: corner {} is not a referenced vertex of R", v));
      ++budget.corner_samples[budget.component_of_face[R.vertex_face[v]]];
    }
  }

  budget.minimum.resize(k);
  std::size_t minimum_total = 0;
  for (std::size_t c = 0; c < k; ++c) {
    budget.minimum[c] = std::max(minimum_vertices(budget.topology[c]), budget.corner_samples[c]);
    minimum_total += budget.minimum[c];
  }
  if (total_samples < minimum_total) {
    const auto worst = static_cast<std::size_t>(
        std::max_element(budget.minimum.begin(), budget.minimum.end()) - budget.minimum.begin());
    const ComponentTopology& topo = budget.topology[worst];
    throw InvalidOptions(fmt::format(
        "vertex budget {} is below the topological minimum {} of the reference mesh ({} component(s); "
        "component {} with genus {} and {} boundary loop(s) alone needs at least {} vertices)",
        total_samples, minimum_total, k, worst, topo.genus, topo.boundary_loops, budget.minimum[worst]));
  }

  // Ideal shares under one global spacing, so that features and corners count where they are.
  std::vector<double> shares(k);
  {
    double total_surface_mass = 0.0;
    double total_area = 0.0;
    double total_feature_mass = 0.0;
    double total_feature_length = 0.0;
    std::size_t total_corners = 0;
    for (std::size_t c = 0; c < k; ++c) {
      total_surface_mass += budget.surface_mass[c];
      total_area += surface_area[c];
      total_feature_mass += budget.feature_mass[c];
      total_feature_length += feature_length[c];
      total_corners += budget.corner_samples[c];
    }
    const double free_samples =
        static_cast<double>(total_samples) - static_cast<double>(std::min(total_corners, total_samples));
    const auto [surface_rate, feature_rate] =
        sampling_rates(free_samples, total_surface_mass, total_area, total_feature_mass, total_feature_length,
                       options.sqrt_feature_density);
    for (std::size_t c = 0; c < k; ++c)
      shares[c] = surface_rate * budget.surface_mass[c] + feature_rate * budget.feature_mass[c] +
                  static_cast<double>(budget.corner_samples[c]);
  }
  budget.samples = largest_remainder(shares, total_samples);

  // Lift components to their minimum, taking from the richest donors.
  using Donor = std::pair<std::size_t, std::size_t>;  // (samples, k - 1 - c): ties to the lower index
  std::priority_queue<Donor> donors;
  for (std::size_t c = 0; c < k; ++c)
    if (budget.samples[c] > budget.minimum[c]) donors.emplace(budget.samples[c], k - 1 - c);
  for (std::size_t c = 0; c < k; ++c) {
    while (budget.samples[c] < budget.minimum[c]) {
      // Σ minimum <= S guarantees a donor while any component is short.
      const std::size_t d = k - 1 - donors.top().second;
      donors.pop();
      --budget.samples[d];
      ++budget.samples[c];
      if (budget.samples[d] > budget.minimum[d]) donors.emplace(budget.samples[d], k - 1 - d);
    }
  }

  budget.surface_samples.resize(k);
  budget.feature_samples.resize(k);
  for (std::size_t c = 0; c < k; ++c) {
    const SurfaceFeatureSplit split = split_surface_features(
        budget.samples[c], budget.surface_mass[c], surface_area[c], budget.feature_mass[c], feature_length[c],
        budget.corner_samples[c], options.sqrt_feature_density);
    budget.surface_samples[c] = split.surface;
    budget.feature_samples[c] = split.feature;
  }
  return budget;
}

}  // namespace isoremesh
