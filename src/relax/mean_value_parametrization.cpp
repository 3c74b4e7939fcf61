// Mean value parametrisation [Flo03] of a disk patch onto the unit disk (ALGORITHM.md §10.1):
// chord-length boundary on the unit circle, MVC weights from stable half-angle tangents, and one
// Eigen SparseLU factorisation solved for both coordinates ([A] used GMRES + ILUT instead).
#include "relax/mean_value_parametrization.h"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <cmath>
#include <numbers>

namespace isoremesh::relaxation {

double tan_half_angle(const Vec3& a, const Vec3& b) {
  const double la = norm(a), lb = norm(b);
  if (!(la > 0.0) || !(lb > 0.0)) return std::nan("");
  const double denominator = la * lb + dot(a, b);
  if (!(denominator > 0.0)) return HUGE_VAL;
  return norm(cross(a, b)) / denominator;
}

ParametrizationStatus mean_value_parametrization(std::span<const Vec3> positions,
                                                 std::span<const Triangle> triangles,
                                                 std::span<const Index> boundary, std::vector<Vec2>& uv) {
  const std::size_t n = positions.size();
  uv.assign(n, Vec2{});
  if (boundary.size() < 3) return ParametrizationStatus::degenerate;

  // Boundary: chord length onto the unit circle.
  constexpr Index kBoundary = kInvalidIndex;
  std::vector<Index> unknown(n, 0);  // interior vertex -> row, boundary -> kBoundary
  double total = 0.0;
  for (std::size_t k = 0; k < boundary.size(); ++k) {
    const double chord = distance(positions[boundary[k]], positions[boundary[(k + 1) % boundary.size()]]);
    if (!(chord > 0.0) || !std::isfinite(chord)) return ParametrizationStatus::degenerate;
    total += chord;
  }
  double walked = 0.0;
  for (std::size_t k = 0; k < boundary.size(); ++k) {
    const double phi = 2.0 * std::numbers::pi * walked / total;
    uv[boundary[k]] = {std::cos(phi), std::sin(phi)};
    unknown[boundary[k]] = kBoundary;
    walked += distance(positions[boundary[k]], positions[boundary[(k + 1) % boundary.size()]]);
  }
  Index rows = 0;
  for (Index& u : unknown)
    if (u != kBoundary) u = rows++;

  // Weights w_ij, accumulated per triangle corner: the corner at i with edges to a and b
  // contributes tan(α/2)/|x_a − x_i| to w_ia and tan(α/2)/|x_b − x_i| to w_ib.
  struct Weight {
    Index row, vertex;
    double w;
  };
  std::vector<Weight> weights;
  weights.reserve(6 * triangles.size());
  std::vector<double> row_sum(rows, 0.0);
  for (const Triangle& t : triangles) {
    for (int c = 0; c < 3; ++c) {
      const Index i = t[static_cast<std::size_t>(c)];
      if (unknown[i] == kBoundary) continue;
      const Index a = t[static_cast<std::size_t>((c + 1) % 3)];
      const Index b = t[static_cast<std::size_t>((c + 2) % 3)];
      const Vec3 ea = positions[a] - positions[i];
      const Vec3 eb = positions[b] - positions[i];
      const double la = norm(ea), lb = norm(eb);
      const double th = tan_half_angle(ea, eb);
      if (!(la > 0.0) || !(lb > 0.0) || !std::isfinite(th)) return ParametrizationStatus::degenerate;
      weights.push_back({unknown[i], a, th / la});
      weights.push_back({unknown[i], b, th / lb});
      row_sum[unknown[i]] += th / la + th / lb;
    }
  }
  if (rows > 0) {
    for (double s : row_sum)
      if (!(s > 0.0) || !std::isfinite(s)) return ParametrizationStatus::degenerate;
    // Rows normalised to λ_ij = w_ij / Σ_j w_ij: unit diagonal, better conditioned.
    std::vector<Eigen::Triplet<double, int>> entries;
    entries.reserve(weights.size() + rows);
    Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(static_cast<Eigen::Index>(rows), 2);
    for (Index r = 0; r < rows; ++r) entries.emplace_back(static_cast<int>(r), static_cast<int>(r), 1.0);
    for (const Weight& w : weights) {
      const double lambda = w.w / row_sum[w.row];
      if (unknown[w.vertex] == kBoundary) {
        rhs(static_cast<Eigen::Index>(w.row), 0) += lambda * uv[w.vertex].x;
        rhs(static_cast<Eigen::Index>(w.row), 1) += lambda * uv[w.vertex].y;
      } else {
        entries.emplace_back(static_cast<int>(w.row), static_cast<int>(unknown[w.vertex]), -lambda);
      }
    }
    Eigen::SparseMatrix<double> a(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(rows));
    a.setFromTriplets(entries.begin(), entries.end());  // duplicates (both faces of an edge) are summed
    Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>>
        lu;  // COLAMD beat AMD and natural here
    lu.analyzePattern(a);
    lu.factorize(a);
    if (lu.info() != Eigen::Success) return ParametrizationStatus::singular;
    const Eigen::MatrixX2d x = lu.solve(rhs);
    if (lu.info() != Eigen::Success || !x.allFinite()) return ParametrizationStatus::singular;
    for (std::size_t v = 0; v < n; ++v) {
      if (unknown[v] == kBoundary) continue;
      uv[v] = {x(static_cast<Eigen::Index>(unknown[v]), 0), x(static_cast<Eigen::Index>(unknown[v]), 1)};
    }
  }

  for (const Triangle& t : triangles) {
    if (!(cross(uv[t[1]] - uv[t[0]], uv[t[2]] - uv[t[0]]) > 0.0)) return ParametrizationStatus::folded;
  }
  return ParametrizationStatus::ok;
}

}  // namespace isoremesh::relaxation
