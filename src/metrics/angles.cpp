// Triangle-quality metrics of Table 1 (§12): Min∠, Avg∠ (the unweighted mean over triangles of
// each triangle's smallest angle), the share of triangles under 30°, and the valence histogram.
// Angles use atan2(|a x b|, a . b), which stays accurate for angles near 0 and 180 degrees.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "isoremesh/metrics.h"
#include "metrics/edge_table.h"

namespace isoremesh {

namespace {

double angle_between(const Vec3& u, const Vec3& v) { return std::atan2(norm(cross(u, v)), dot(u, v)); }

}  // namespace

std::array<double, 3> triangle_angles(const Vec3& a, const Vec3& b, const Vec3& c) {
  return {angle_between(b - a, c - a), angle_between(c - b, a - b), angle_between(a - c, b - c)};
}

AngleStats compute_angle_stats(const TriangleMesh& mesh) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kDegrees = 180.0 / std::numbers::pi;
  AngleStats stats;
  const std::size_t nv = mesh.positions.size();

  double min_angle = std::numeric_limits<double>::infinity();
  double max_angle = -std::numeric_limits<double>::infinity();
  double sum_min = 0.0;
  std::size_t below_30 = 0;
  std::size_t below_10 = 0;
  for (const Triangle& t : mesh.faces) {
    if (metrics::classify_face(t, nv) == metrics::FaceKind::kInvalidIndex) {
      ++stats.skipped_faces;
      continue;
    }
    const Vec3& a = mesh.positions[t[0]];
    const Vec3& b = mesh.positions[t[1]];
    const Vec3& c = mesh.positions[t[2]];
    if (!is_finite(a) || !is_finite(b) || !is_finite(c)) {
      ++stats.skipped_faces;
      continue;
    }
    const auto angles = triangle_angles(a, b, c);
    const double lo = std::min({angles[0], angles[1], angles[2]}) * kDegrees;
    const double hi = std::max({angles[0], angles[1], angles[2]}) * kDegrees;
    ++stats.measured_faces;
    min_angle = std::min(min_angle, lo);
    max_angle = std::max(max_angle, hi);
    sum_min += lo;
    if (lo < 30.0) ++below_30;
    if (lo < 10.0) ++below_10;
  }
  if (stats.measured_faces == 0) {
    stats.min_angle_deg = stats.max_angle_deg = stats.avg_min_angle_deg = kNaN;
    stats.share_min_below_30 = stats.share_min_below_10 = kNaN;
  } else {
    const auto n = static_cast<double>(stats.measured_faces);
    stats.min_angle_deg = min_angle;
    stats.max_angle_deg = max_angle;
    stats.avg_min_angle_deg = sum_min / n;
    stats.share_min_below_30 = static_cast<double>(below_30) / n;
    stats.share_min_below_10 = static_cast<double>(below_10) / n;
  }

  // Valence = number of distinct neighbours through edges of valid faces, over every vertex that
  // some face references (a vertex used only by a repeated-index face can have valence 0).
  std::vector<int> valence(nv, 0);
  std::vector<char> referenced(nv, 0);
  for (const Triangle& t : mesh.faces)
    if (metrics::classify_face(t, nv) != metrics::FaceKind::kInvalidIndex)
      for (const Index v : t) referenced[v] = 1;
  const auto table = metrics::sorted_edge_incidences(mesh);
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (i > 0 && table[i].key == table[i - 1].key) continue;
    ++valence[table[i].low()];
    ++valence[table[i].high()];
  }
  std::size_t num_referenced = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!referenced[v]) continue;
    ++num_referenced;
    ++stats.valence_histogram[valence[v]];
  }
  if (num_referenced == 0) {
    stats.share_valence_6 = kNaN;
  } else {
    const auto it = stats.valence_histogram.find(6);
    const std::size_t six = it == stats.valence_histogram.end() ? 0 : it->second;
    stats.share_valence_6 = static_cast<double>(six) / static_cast<double>(num_referenced);
  }
  return stats;
}

}  // namespace isoremesh
