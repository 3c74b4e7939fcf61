// Feature grading: allowed spacing per feature vertex by bisection on the chord distance, then a
// multi-source Dijkstra over R's edges for the graded sizing field min_v(s_v + g·dist(u, v)).
#include "preprocess/feature_grading.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "preprocess/sizing_field.h"

namespace isoremesh {

namespace {

// A backbone as a polyline with arc lengths; windows never reach past its ends or past a kink.
struct Polyline {
  std::vector<Vec3> points;    // open: the vertices; closed: the vertices and the first again
  std::vector<double> length;  // arc length at each point
  bool closed = false;

  [[nodiscard]] double total() const { return length.back(); }
  [[nodiscard]] Vec3 at(double s) const {
    const auto upper = std::upper_bound(length.begin(), length.end(), s);
    std::size_t k = upper == length.begin() ? 0 : static_cast<std::size_t>(upper - length.begin()) - 1;
    k = std::min(k, points.size() - 2);
    const double len = length[k + 1] - length[k];
    const double t = len > 0.0 ? std::clamp((s - length[k]) / len, 0.0, 1.0) : 0.0;
    return (1.0 - t) * points[k] + t * points[k + 1];
  }
};

double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = squared_norm(ab);
  const double t = l2 > 0.0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return distance(p, a + t * ab);
}

}  // namespace

FeatureGradingStats grade_density_at_features(ReferenceMesh& r, const FeatureGradingOptions& options) {
  FeatureGradingStats stats;
  const FeatureSkeleton& skeleton = r.skeleton;
  if (!(options.tolerance > 0.0) || options.target_vertices == 0 || skeleton.backbones.empty()) return stats;
  const Index nv = r.num_vertices();
  const double max_turn = options.max_turn_deg * std::numbers::pi / 180.0;
  const double min_ratio = 1.0 / std::max(1.0, options.max_refinement);
  const std::vector<double> base = r.density;
  auto mass_of = [&](const std::vector<double>& d) { return sizing::density_mass(r, d); };
  const double n = static_cast<double>(options.target_vertices);
  auto spacing = [&](double mass, double d) { return sizing::spacing(mass, n, d); };

  // Per backbone vertex: the relative spacing (allowed / budget spacing) in (0, 1] that keeps the
  // symmetric chord across it within the tolerance, found by bisection. Windows stop at the ends
  // of open backbones (corners are samples) and at kinks (turns above max_turn).
  struct Source {
    Index vertex;
    double ratio;
    bool kink;
  };
  const bool grade_kinks = options.kink_max_refinement > 1.0;
  const double kink_min_ratio =
      grade_kinks ? std::min(min_ratio, 1.0 / options.kink_max_refinement) : min_ratio;
  // Sources at the spacing of a density of mass `mass`; `refined` flags their backbones.
  auto find_sources = [&](double mass, std::vector<Source>& sources, std::vector<std::uint8_t>& refined) {
    sources.clear();
    refined.assign(skeleton.backbones.size(), 0);
    for (std::size_t line_id = 0; line_id < skeleton.backbones.size(); ++line_id) {
      const Backbone& bb = skeleton.backbones[line_id];
      const std::size_t m = bb.vertices.size();
      const std::size_t first_source = sources.size();
      double worst = 0.0;
      if (m < 3) continue;
      Polyline line;
      line.closed = bb.closed;
      for (Index v : bb.vertices) line.points.push_back(r.positions[v]);
      if (bb.closed) line.points.push_back(r.positions[bb.vertices.front()]);
      line.length.assign(line.points.size(), 0.0);
      for (std::size_t k = 1; k < line.points.size(); ++k)
        line.length[k] = line.length[k - 1] + distance(line.points[k - 1], line.points[k]);
      if (!(line.total() > 0.0)) continue;
      // Kinks split the windows: their arc positions, ascending (closed lines wrap around).
      std::vector<double> barriers;
      std::vector<std::uint8_t> kink(m, 0);
      for (std::size_t k = 0; k < m; ++k) {
        if (backbone_turn(r.positions, bb, k) > max_turn) {
          kink[k] = 1;
          barriers.push_back(line.length[k]);
        }
      }
      for (std::size_t k = 0; k < m; ++k) {
        if ((!bb.closed && (k == 0 || k + 1 == m)) || (kink[k] && !grade_kinks)) continue;
        const Index v = bb.vertices[k];
        const double s = line.length[k];
        // The window [s - lo, s + hi] allowed around s: up to the next kinks (a kink's own window
        // spans it, up to the kinks beyond).
        double lo = bb.closed ? 0.5 * line.total() : s,
               hi = bb.closed ? 0.5 * line.total() : line.total() - s;
        // d = x + shift − s never decreases along the ascending barriers: the nearest one ahead
        // and behind are found by bisection (a scan of all kinks per vertex was quadratic on
        // lines with many kinks).
        for (double shift : {-line.total(), 0.0, line.total()}) {
          if (!bb.closed && shift != 0.0) continue;
          const auto ahead = std::partition_point(barriers.begin(), barriers.end(),
                                                  [&](double x) { return !(x + shift - s > 0.0); });
          if (ahead != barriers.end()) hi = std::min(hi, *ahead + shift - s);
          const auto behind = std::partition_point(barriers.begin(), barriers.end(),
                                                   [&](double x) { return x + shift - s < 0.0; });
          if (behind != barriers.begin()) lo = std::min(lo, -(*(behind - 1) + shift - s));
        }
        auto chord_error = [&](double w) {
          auto wrap = [&](double x) {
            if (!bb.closed) return std::clamp(x, 0.0, line.total());
            x = std::fmod(x, line.total());
            return x < 0.0 ? x + line.total() : x;
          };
          const Vec3 a = line.at(wrap(s - std::min(0.5 * w, lo)));
          const Vec3 b = line.at(wrap(s + std::min(0.5 * w, hi)));
          return point_segment_distance(r.positions[v], a, b);
        };
        const double h = spacing(mass, base[v]);
        const double error = chord_error(h);
        worst = std::max(worst, error);
        if (error <= options.tolerance) continue;
        const double floor_ratio = kink[k] ? kink_min_ratio : min_ratio;
        double good = floor_ratio, bad = 1.0;
        if (chord_error(floor_ratio * h) <= options.tolerance) {
          for (int it = 0; it < 30; ++it) {
            const double mid = 0.5 * (good + bad);
            (chord_error(mid * h) <= options.tolerance ? good : bad) = mid;
          }
        }
        sources.push_back({v, good, kink[k] != 0});
      }
      if (worst > options.trigger && sources.size() > first_source)
        refined[line_id] = 1;
      else
        sources.resize(first_source);
    }
  };

  const sizing::VertexNeighbours neighbours = sizing::vertex_neighbours(r);

  // The sizing field min over the line sources (kinks: the kink sources) of (allowed spacing +
  // gradation · distance), where it is below the spacing of a density of mass `mass`.
  auto field = [&](double mass, const std::vector<Source>& sources, bool kinks, double gradation) {
    std::vector<double> size(nv, std::numeric_limits<double>::infinity());
    double h_max = 0.0;
    for (Index v = 0; v < nv; ++v) h_max = std::max(h_max, spacing(mass, base[v]));
    for (const Source& src : sources)
      if (src.kink == kinks)
        size[src.vertex] = std::min(size[src.vertex], src.ratio * spacing(mass, base[src.vertex]));
    sizing::propagate(r, neighbours, gradation, h_max, size);
    return size;
  };
  auto grade = [&](double mass, const std::vector<Source>& sources) {
    // Line sources grade out at `gradation`, kink sources at `kink_gradation` (their refinement
    // is deeper, and a gentle slope from it would spend much of the budget); the caller iterates
    // on the mass.
    std::vector<double> size = field(mass, sources, false, options.gradation);
    if (grade_kinks) {
      const std::vector<double> kink_size = field(mass, sources, true, options.kink_gradation);
      for (Index v = 0; v < nv; ++v) size[v] = std::min(size[v], kink_size[v]);
    }
    sizing::Raise raise = sizing::raise_density(base, size, mass, n, 1.0 / (kink_min_ratio * kink_min_ratio));
    stats.graded_vertices = raise.raised;
    stats.max_factor = raise.max_factor;
    return std::move(raise.density);
  };

  // The budget stays N: raising the density near the lines makes the rest coarser, which the
  // next round sees (a finer line needs more, an untouched line may now need refining): repeat
  // with the mass of the graded density until the refined lines and the mass settle. Where the
  // lines need more than the budget, the mass grows until the sources sit at the refinement cap
  // (couplingdown at 2000: 14x the ungraded mass after 8 rounds, README "Feature tolerance").
  const double mass0 = mass_of(base);
  double mass = mass0;
  std::vector<Source> sources;
  std::vector<std::uint8_t> refined, previous;
  for (int round = 0; round < options.max_rounds; ++round) {
    find_sources(mass, sources, refined);
    if (sources.empty()) break;
    std::vector<double> graded = grade(mass, sources);
    const double next = mass_of(graded);
    r.density = std::move(graded);
    stats.sources = sources.size();
    stats.kink_sources = static_cast<std::size_t>(
        std::count_if(sources.begin(), sources.end(), [](const Source& src) { return src.kink; }));
    stats.refined_backbones = refined;
    stats.rounds = round + 1;
    const bool settled = refined == previous && std::abs(next - mass) <= 1e-3 * mass;
    mass = next;
    if (settled) break;
    previous = refined;
  }
  if (stats.refined_backbones.empty()) stats.refined_backbones.assign(skeleton.backbones.size(), 0);
  return stats;
}

std::size_t mark_kink_wedges(ReferenceMesh& r, double max_turn_deg) {
  r.sample_free.clear();
  const FeatureSkeleton& skeleton = r.skeleton;
  const double max_turn = max_turn_deg * std::numbers::pi / 180.0;
  std::vector<std::uint8_t> kink(r.num_vertices(), 0);
  bool any = false;
  for (const Backbone& bb : skeleton.backbones) {
    for (std::size_t k = 0; k < bb.vertices.size(); ++k) {
      if (backbone_turn(r.positions, bb, k) > max_turn) {
        kink[bb.vertices[k]] = 1;
        any = true;
      }
    }
  }
  if (!any) return 0;
  std::vector<std::uint8_t> marked(r.num_faces(), 0);
  std::size_t count = 0;
  for (Index f = 0; f < r.num_faces(); ++f) {
    const Triangle& t = r.faces[f];
    for (int i = 0; i < 3; ++i) {
      if (!kink[t[static_cast<std::size_t>(i)]]) continue;
      if (r.feature[face_edge(f, i)] && r.feature[face_edge(f, (i + 2) % 3)]) {
        marked[f] = 1;
        ++count;
        break;
      }
    }
  }
  if (count > 0) r.sample_free = std::move(marked);
  return count;
}

}  // namespace isoremesh
