// A uniform hash grid over balls (centre, reach), for the error pins' and snaps' "is this point
// near one of the balls placed so far in this pass" tests. A linear scan of the balls made each
// pass O(candidates × balls); the grid makes a query visit only the balls whose bounding box
// overlaps the query's cell, so a pass is linear in the candidates when the reaches are close to
// the cell size (as the mesh's edge lengths are). Exactness: the grid only selects balls; the
// caller applies its own test to them, and every ball whose reach contains the point is among
// those visited, so the result is the same as the scan's.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "isoremesh/vec3.h"

namespace isoremesh::relaxation {

class BallGrid {
 public:
  //! cell: the grid spacing, best near the typical reach; a non-positive or non-finite cell
  //! makes every ball a large one (a plain scan).
  explicit BallGrid(double cell) : inverse_cell_(cell > 0.0 && std::isfinite(cell) ? 1.0 / cell : 0.0) {}

  //! Adds ball number `id` (the caller's index of it, passed back by any_near).
  void insert(const Vec3& centre, double reach, std::uint32_t id) {
    // Padded, so that rounding in the caller's distance test or in the bounds below can never
    // leave out a cell that a point within `reach` falls in.
    std::int64_t lo[3], hi[3];
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) {
      const double r = std::abs(reach) * (1.0 + 1e-6) + 1e-12 * std::abs(centre[a]);
      lo[a] = cell_of(centre[a] - r);
      hi[a] = cell_of(centre[a] + r);
      cells *= static_cast<double>(hi[a] - lo[a] + 1);
    }
    if (inverse_cell_ == 0.0 || !std::isfinite(reach) || !(cells <= kMaxCellsPerBall)) {
      large_.push_back(id);
      return;
    }
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
        for (std::int64_t z = lo[2]; z <= hi[2]; ++z) cells_[key(x, y, z)].push_back(id);
  }

  //! Calls visit(id) for every ball whose reach may contain p (each at most a few times), until
  //! visit returns true; returns whether one did.
  template <class Visit>
  bool any_near(const Vec3& p, Visit&& visit) const {
    for (const std::uint32_t id : large_)
      if (visit(id)) return true;
    if (cells_.empty()) return false;
    const auto found = cells_.find(key(cell_of(p[0]), cell_of(p[1]), cell_of(p[2])));
    if (found == cells_.end()) return false;
    return std::any_of(found->second.begin(), found->second.end(), visit);
  }

 private:
  // A ball spanning more cells than this is checked by every query instead (rare: reaches
  // many times the cell size).
  static constexpr double kMaxCellsPerBall = 512.0;
  static constexpr double kLimit = 1e15;  // cell numbers are clamped to ±kLimit

  [[nodiscard]] std::int64_t cell_of(double x) const {
    const double c = std::floor(x * inverse_cell_);
    return static_cast<std::int64_t>(std::clamp(std::isnan(c) ? 0.0 : c, -kLimit, kLimit));
  }
  // Distinct cells may share a key (21 bits per axis); a shared key only adds balls to visit.
  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    constexpr std::uint64_t kMask = (std::uint64_t{1} << 21) - 1;
    return (static_cast<std::uint64_t>(x) & kMask) | ((static_cast<std::uint64_t>(y) & kMask) << 21) |
           ((static_cast<std::uint64_t>(z) & kMask) << 42);
  }

  double inverse_cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
  std::vector<std::uint32_t> large_;
};

}  // namespace isoremesh::relaxation
