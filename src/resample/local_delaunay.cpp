// Per-triangle incremental Delaunay with the reference triangle as bounding triangle
// (paper §4.4 [GKS92]; ALGORITHM.md §8.1, §6.4 ε-checks). Exact barycentric orientation by
// Shewchuk-style expansion arithmetic, remembering stochastic walk [Devillers, Pion & Teillaud
// 2002] for point location, Lawson flips for legalization.
#include "resample/local_delaunay.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "isoremesh/errors.h"
#include "resample/triangle_sampling.h"

namespace isoremesh {
namespace {

// --- exact arithmetic (error-free transformations) -------------------------------------------

inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a;
  const double av = x - bv;
  y = (a - av) + (b - bv);
}

inline void two_product(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);
}

// A non-overlapping expansion, components in increasing magnitude, zeros eliminated.
class Expansion {
 public:
  void add(double b) {
    std::size_t out = 0;
    double q = b;
    for (std::size_t i = 0; i < size_; ++i) {
      double x = 0.0;
      double y = 0.0;
      two_sum(q, e_[i], x, y);
      q = x;
      if (y != 0.0) e_[out++] = y;
    }
    if (q != 0.0) e_[out++] = q;
    size_ = out;
  }
  // Adds sign·a·b·c exactly (as four doubles).
  void add_product(double a, double b, double c, bool negate) {
    double x = 0.0;
    double y = 0.0;
    two_product(a, b, x, y);
    double p[4];
    two_product(x, c, p[0], p[1]);
    two_product(y, c, p[2], p[3]);
    for (double v : p) add(negate ? -v : v);
  }
  [[nodiscard]] int sign() const { return size_ == 0 ? 0 : (e_[size_ - 1] > 0.0 ? 1 : -1); }

 private:
  double e_[32]{};  // 6 products · 4 doubles = 24 terms at most
  std::size_t size_ = 0;
};

int orient_exact(const Barycentric& a, const Barycentric& b, const Barycentric& c) {
  Expansion e;
  e.add_product(a[0], b[1], c[2], false);
  e.add_product(a[0], b[2], c[1], true);
  e.add_product(a[1], b[2], c[0], false);
  e.add_product(a[1], b[0], c[2], true);
  e.add_product(a[2], b[0], c[1], false);
  e.add_product(a[2], b[1], c[0], true);
  return e.sign();
}

constexpr double kEpsilon = 0x1.0p-53;
// |computed − exact| <= 5ε·permanent (+O(ε²)) for the cofactor evaluation below.
constexpr double kOrientBound = 8.0 * kEpsilon;

// Approximate det[a; b; c] and its error bound.
inline double orient_approx(const Barycentric& a, const Barycentric& b, const Barycentric& c, double& bound) {
  const double p0 = b[1] * c[2];
  const double q0 = b[2] * c[1];
  const double p1 = b[2] * c[0];
  const double q1 = b[0] * c[2];
  const double p2 = b[0] * c[1];
  const double q2 = b[1] * c[0];
  bound = kOrientBound *
          (std::abs(a[0]) * (std::abs(p0) + std::abs(q0)) + std::abs(a[1]) * (std::abs(p1) + std::abs(q1)) +
           std::abs(a[2]) * (std::abs(p2) + std::abs(q2)));
  return a[0] * (p0 - q0) + a[1] * (p1 - q1) + a[2] * (p2 - q2);
}

inline int orient_filtered(const Barycentric& a, const Barycentric& b, const Barycentric& c) {
  double bound = 0.0;
  const double det = orient_approx(a, b, c, bound);
  if (det > bound) return 1;
  if (det < -bound) return -1;
  return orient_exact(a, b, c);
}

}  // namespace

int orient_barycentric(const Barycentric& a, const Barycentric& b, const Barycentric& c) {
  return orient_filtered(a, b, c);
}

// --- LocalDelaunay ---------------------------------------------------------------------------

std::uint32_t LocalDelaunay::add_point(const Barycentric& b) {
  bary_.push_back(b);
  xy_.push_back({b[1] + b[2] * corner2_[0], b[2] * corner2_[1]});
  vertex_tri_.push_back(kNone);
  return static_cast<std::uint32_t>(bary_.size() - 1);
}

// Cells about twice the mean sample area, capped so that obtuse needles (bounding box much
// larger than the triangle) cannot make the grid huge.
void LocalDelaunay::setup_hint_grid(std::uint32_t count) {
  grid_nx_ = grid_ny_ = 0;
  cell_point_.clear();
  constexpr std::uint32_t kMinCount = 32;
  if (count < kMinCount || !(corner2_[1] > 0.0)) return;
  const double x0 = std::min(0.0, corner2_[0]);
  const double x1 = std::max(1.0, corner2_[0]);
  const double width = x1 - x0;
  const double height = corner2_[1];
  const double max_cells = 4.0 * count + 16.0;
  double cell = std::sqrt(height / count);  // (triangle area = height/2) / (count/2)
  cell = std::max(cell, std::sqrt(width * height / max_cells));
  grid_nx_ =
      std::min<std::size_t>(static_cast<std::size_t>(width / cell) + 1, static_cast<std::size_t>(max_cells));
  grid_ny_ =
      std::min<std::size_t>(static_cast<std::size_t>(height / cell) + 1, static_cast<std::size_t>(max_cells));
  grid_origin_ = {x0, 0.0};
  grid_inverse_cell_ = 1.0 / cell;
  cell_point_.assign(grid_nx_ * grid_ny_, kNone);
}

std::size_t LocalDelaunay::hint_cell(const std::array<double, 2>& xy) const {
  const double fx = (xy[0] - grid_origin_[0]) * grid_inverse_cell_;
  const double fy = (xy[1] - grid_origin_[1]) * grid_inverse_cell_;
  const auto ix = static_cast<std::size_t>(std::clamp(fx, 0.0, static_cast<double>(grid_nx_ - 1)));
  const auto iy = static_cast<std::size_t>(std::clamp(fy, 0.0, static_cast<double>(grid_ny_ - 1)));
  return iy * grid_nx_ + ix;
}

// A point remembered in the cell or, while the grid is still sparse, in the nearest non-empty
// ring of cells around it (bounded work; kNone if nothing is close).
std::uint32_t LocalDelaunay::nearby_point(std::size_t cell) const {
  if (cell_point_[cell] != kNone) return cell_point_[cell];
  const auto cx = static_cast<long>(cell % grid_nx_);
  const auto cy = static_cast<long>(cell / grid_nx_);
  const auto nx = static_cast<long>(grid_nx_);
  const auto ny = static_cast<long>(grid_ny_);
  const long max_ring = std::max(nx, ny);
  long visited = 0;
  constexpr long kMaxVisited = 512;
  for (long r = 1; r <= max_ring && visited < kMaxVisited; ++r) {
    for (long y = std::max(0L, cy - r); y <= std::min(ny - 1, cy + r); ++y) {
      const bool edge_row = y == cy - r || y == cy + r;
      const long step = edge_row ? 1 : 2 * r;
      for (long x = cx - r; x <= cx + r; x += step) {
        if (x < 0 || x >= nx) continue;
        ++visited;
        const std::uint32_t p = cell_point_[static_cast<std::size_t>(y * nx + x)];
        if (p != kNone) return p;
      }
    }
  }
  return kNone;
}

void LocalDelaunay::replace_neighbor(std::uint32_t t, std::uint32_t old_n, std::uint32_t new_n) {
  if (t == kNone) return;
  auto& n = tris_[t].n;
  for (auto& x : n)
    if (x == old_n) {
      x = new_n;
      return;
    }
}

// d strictly inside the circumcircle of the counter-clockwise (a, b, c), by more than the
// relative tolerance (flattened frame).
bool LocalDelaunay::incircle_violated(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                                      std::uint32_t d) const {
  const auto& pa = xy_[a];
  const auto& pb = xy_[b];
  const auto& pc = xy_[c];
  const auto& pd = xy_[d];
  const double adx = pa[0] - pd[0], ady = pa[1] - pd[1];
  const double bdx = pb[0] - pd[0], bdy = pb[1] - pd[1];
  const double cdx = pc[0] - pd[0], cdy = pc[1] - pd[1];
  const double alift = adx * adx + ady * ady;
  const double blift = bdx * bdx + bdy * bdy;
  const double clift = cdx * cdx + cdy * cdy;
  const double bc = bdx * cdy - bdy * cdx;
  const double ca = cdx * ady - cdy * adx;
  const double ab = adx * bdy - ady * bdx;
  const double det = alift * bc + blift * ca + clift * ab;
  const double permanent = alift * (std::abs(bdx * cdy) + std::abs(bdy * cdx)) +
                           blift * (std::abs(cdx * ady) + std::abs(cdy * adx)) +
                           clift * (std::abs(adx * bdy) + std::abs(ady * bdx));
  return det > incircle_tolerance_ * permanent;
}

// Edge i of t (opposite t.v[i]) is illegal and its flip keeps both triangles strictly
// positive in exact barycentric orientation.
bool LocalDelaunay::should_flip(std::uint32_t t, int i) const {
  const Tri& T = tris_[t];
  const std::uint32_t u = T.n[static_cast<std::size_t>(i)];
  if (u == kNone) return false;  // a constraint: part of the reference triangle's boundary
  const Tri& U = tris_[u];
  const int j = U.n[0] == t ? 0 : (U.n[1] == t ? 1 : 2);
  const std::uint32_t p = T.v[static_cast<std::size_t>(i)];
  const std::uint32_t a = T.v[static_cast<std::size_t>((i + 1) % 3)];
  const std::uint32_t b = T.v[static_cast<std::size_t>((i + 2) % 3)];
  const std::uint32_t d = U.v[static_cast<std::size_t>(j)];
  if (!incircle_violated(p, a, b, d)) return false;
  return orient_filtered(bary_[p], bary_[a], bary_[d]) > 0 &&
         orient_filtered(bary_[p], bary_[d], bary_[b]) > 0;
}

// Flips edge i of t = (p, a, b) with neighbour u = (d, b, a) into t = (p, a, d), u = (p, d, b):
// p stays at index 0 of both, so the edges to re-check after an insertion are (t,0) and (u,0).
void LocalDelaunay::flip(std::uint32_t t, int i) {
  const auto si = static_cast<std::size_t>(i);
  const Tri T = tris_[t];
  const std::uint32_t u = T.n[si];
  const Tri U = tris_[u];
  const std::size_t j = U.n[0] == t ? 0 : (U.n[1] == t ? 1 : 2);
  const std::uint32_t p = T.v[si];
  const std::uint32_t a = T.v[(si + 1) % 3];
  const std::uint32_t b = T.v[(si + 2) % 3];
  const std::uint32_t d = U.v[j];
  const std::uint32_t n_ad = U.n[(j + 1) % 3];
  const std::uint32_t n_db = U.n[(j + 2) % 3];
  const std::uint32_t n_bp = T.n[(si + 1) % 3];
  const std::uint32_t n_pa = T.n[(si + 2) % 3];
  tris_[t] = Tri{{p, a, d}, {n_ad, u, n_pa}};
  tris_[u] = Tri{{p, d, b}, {n_db, n_bp, t}};
  replace_neighbor(n_ad, u, t);
  replace_neighbor(n_bp, t, u);
  vertex_tri_[p] = vertex_tri_[a] = vertex_tri_[d] = t;
  vertex_tri_[b] = u;
  ++stats_.flips;
}

// Splits t = (a, b, c) at its interior point p into (b, c, p) [slot t], (c, a, p), (a, b, p),
// then legalizes the three old edges (Lawson).
void LocalDelaunay::split(std::uint32_t t, std::uint32_t p) {
  const Tri T = tris_[t];
  const std::uint32_t a = T.v[0], b = T.v[1], c = T.v[2];
  const auto t1 = static_cast<std::uint32_t>(tris_.size());
  const std::uint32_t t2 = t1 + 1;
  tris_[t] = Tri{{b, c, p}, {t1, t2, T.n[0]}};
  tris_.push_back(Tri{{c, a, p}, {t2, t, T.n[1]}});
  tris_.push_back(Tri{{a, b, p}, {t, t1, T.n[2]}});
  replace_neighbor(T.n[1], t, t1);
  replace_neighbor(T.n[2], t, t2);
  vertex_tri_[b] = vertex_tri_[c] = vertex_tri_[p] = t;
  vertex_tri_[a] = t1;
  stack_.clear();
  stack_.emplace_back(t, 2);
  stack_.emplace_back(t1, 2);
  stack_.emplace_back(t2, 2);
  while (!stack_.empty()) {
    const auto [s, i] = stack_.back();
    stack_.pop_back();
    if (!should_flip(s, i)) continue;
    const std::uint32_t u = tris_[s].n[static_cast<std::size_t>(i)];
    // p is the vertex opposite edge i of s; after the flip it sits at index 0 of s and u.
    flip(s, i);
    stack_.emplace_back(s, 0);
    stack_.emplace_back(u, 0);
  }
}

// Lawson's flip algorithm over every interior edge (used once, after the edge points).
void LocalDelaunay::legalize_all() {
  stack_.clear();
  for (std::uint32_t t = 0; t < tris_.size(); ++t)
    for (int i = 0; i < 3; ++i)
      if (tris_[t].n[static_cast<std::size_t>(i)] != kNone && t < tris_[t].n[static_cast<std::size_t>(i)])
        stack_.emplace_back(t, i);
  // Tolerance-gated flips are truly illegal flips, so this terminates; the cap is a safety net.
  std::size_t budget = 64 * (tris_.size() + 8) * (tris_.size() + 8);
  while (!stack_.empty() && budget-- > 0) {
    const auto [s, i] = stack_.back();
    stack_.pop_back();
    if (!should_flip(s, i)) continue;
    const std::uint32_t u = tris_[s].n[static_cast<std::size_t>(i)];
    flip(s, i);
    stack_.emplace_back(s, 0);
    stack_.emplace_back(s, 2);
    stack_.emplace_back(u, 0);
    stack_.emplace_back(u, 1);
  }
}

// Inserts the points of edge k in order from corner k to corner k+1, each splitting the
// boundary triangle that holds the next piece of the edge (no flips in between, so that piece
// is always edge 0 of the last triangle made).
void LocalDelaunay::insert_edge_points(Index face, int k, const EdgePoints& points) {
  const std::size_t m = points.t.size();
  if (m == 0) return;
  for (std::size_t q = 0; q < m; ++q) {
    const double t = points.t[q];
    if (!(t > 0.0 && t < 1.0) || (q > 0 && !(t > points.t[q - 1])))
      throw InvalidInput(
          fmt::format("edge points of face {} edge {}: parameters must be strictly increasing in (0,1), got "
                      "{} at position {}",
                      face, k, t, q));
  }
  const auto ck = static_cast<std::uint32_t>(k);
  std::uint32_t t = kNone;
  int edge = -1;
  for (std::uint32_t s = 0; s < tris_.size() && t == kNone; ++s)
    for (int i = 0; i < 3; ++i)
      if (tris_[s].n[static_cast<std::size_t>(i)] == kNone &&
          tris_[s].v[static_cast<std::size_t>((i + 1) % 3)] == ck) {
        t = s;
        edge = i;
        break;
      }
  const auto sk = static_cast<std::size_t>(k);
  const std::size_t sk1 = (sk + 1) % 3;
  for (std::size_t q = 0; q < m; ++q) {
    Barycentric b{0.0, 0.0, 0.0};
    if (points.from_end) {
      const double s = points.t[m - 1 - q];
      b[sk] = s;
      b[sk1] = 1.0 - s;
    } else {
      const double s = points.t[q];
      b[sk] = 1.0 - s;
      b[sk1] = s;
    }
    const std::uint32_t p = add_point(b);
    // t = (w, a, c) with boundary edge (a, c) opposite w: (w, a, p) stays in t, (w, p, c) is new.
    const Tri T = tris_[t];
    const auto se = static_cast<std::size_t>(edge);
    const std::uint32_t w = T.v[se];
    const std::uint32_t a = T.v[(se + 1) % 3];
    const std::uint32_t c = T.v[(se + 2) % 3];
    const std::uint32_t n_ca = T.n[(se + 1) % 3];  // across (c, w)
    const std::uint32_t n_wa = T.n[(se + 2) % 3];  // across (w, a)
    const auto t2 = static_cast<std::uint32_t>(tris_.size());
    tris_[t] = Tri{{w, a, p}, {kNone, t2, n_wa}};
    tris_.push_back(Tri{{w, p, c}, {kNone, n_ca, t}});
    replace_neighbor(n_ca, t, t2);
    vertex_tri_[w] = vertex_tri_[a] = vertex_tri_[p] = t;
    vertex_tri_[c] = t2;
    t = t2;
    edge = 0;
  }
  num_edge_points_ += m;
}

// Remembering stochastic walk: never re-tests the edge it came through and picks the first edge
// to test at random, which terminates on any triangulation. Returns a triangle whose closure
// holds p (p in the closed reference triangle).
std::uint32_t LocalDelaunay::locate(const Barycentric& p, std::uint32_t start) {
  std::uint32_t t = start;
  std::uint32_t came_from = kNone;
  const std::size_t cap = 4 * tris_.size() + 64;
  for (std::size_t step = 0; step < cap; ++step) {
    walk_state_ ^= walk_state_ << 13;
    walk_state_ ^= walk_state_ >> 17;
    walk_state_ ^= walk_state_ << 5;
    const std::uint32_t r = walk_state_ % 3;
    const Tri& T = tris_[t];
    std::uint32_t next = kNone;
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::size_t i = (r + k) % 3;
      const std::uint32_t nb = T.n[i];
      if (nb == kNone || nb == came_from) continue;
      if (orient_filtered(bary_[T.v[(i + 1) % 3]], bary_[T.v[(i + 2) % 3]], p) < 0) {
        next = nb;
        break;
      }
    }
    ++stats_.walk_steps;
    if (next == kNone) return t;
    came_from = t;
    t = next;
  }
  // Not reached with exact orientation; a linear scan keeps the function total anyway.
  for (std::uint32_t s = 0; s < tris_.size(); ++s) {
    const Tri& T = tris_[s];
    if (orient_filtered(bary_[T.v[0]], bary_[T.v[1]], p) >= 0 &&
        orient_filtered(bary_[T.v[1]], bary_[T.v[2]], p) >= 0 &&
        orient_filtered(bary_[T.v[2]], bary_[T.v[0]], p) >= 0)
      return s;
  }
  return t;
}

void LocalDelaunay::triangulate(const ReferenceMesh& R, Index face, std::uint32_t count, Rng& rng,
                                const std::array<EdgePoints, 3>& edge_points,
                                const BarycentricSampler& sampler, const LocalDelaunayOptions& options) {
  bary_.clear();
  xy_.clear();
  vertex_tri_.clear();
  tris_.clear();
  num_edge_points_ = 0;
  walk_state_ = 0x9e3779b9U;
  incircle_tolerance_ = options.incircle_tolerance;

  // Flattened frame for the in-circle test: x0 = (0,0), x1 = (1,0), x2 from dot and cross
  // products (more accurate than the law of cosines on needles).
  const Vec3 e1 = R.corner(face, 1) - R.corner(face, 0);
  const Vec3 e2 = R.corner(face, 2) - R.corner(face, 0);
  const double l2 = squared_norm(e1);
  corner2_ = l2 > 0.0 ? std::array<double, 2>{dot(e1, e2) / l2, norm(cross(e1, e2)) / l2}
                      : std::array<double, 2>{0.0, 0.0};

  const std::size_t num_points =
      3 + edge_points[0].t.size() + edge_points[1].t.size() + edge_points[2].t.size() + count;
  bary_.reserve(num_points);
  xy_.reserve(num_points);
  vertex_tri_.reserve(num_points);
  tris_.reserve(2 * num_points);
  add_point({1.0, 0.0, 0.0});
  add_point({0.0, 1.0, 0.0});
  add_point({0.0, 0.0, 1.0});
  tris_.push_back(Tri{{0, 1, 2}, {kNone, kNone, kNone}});
  vertex_tri_[0] = vertex_tri_[1] = vertex_tri_[2] = 0;

  const bool any_edge_points =
      !edge_points[0].t.empty() || !edge_points[1].t.empty() || !edge_points[2].t.empty();
  if (any_edge_points) {
    for (int k = 0; k < 3; ++k) insert_edge_points(face, k, edge_points[static_cast<std::size_t>(k)]);
    legalize_all();
  }

  // ε schedule: options.eps, then the smaller of the fallback levels, then 0 (strict inside).
  std::array<double, 5> levels{};
  std::size_t num_levels = 0;
  levels[num_levels++] = std::max(0.0, options.eps);
  for (double e : {0.03, 0.01, 0.001})
    if (e < levels[num_levels - 1]) levels[num_levels++] = e;
  if (levels[num_levels - 1] > 0.0) levels[num_levels++] = 0.0;

  setup_hint_grid(count);
  const bool use_grid = !cell_point_.empty();
  std::uint32_t hint = static_cast<std::uint32_t>(tris_.size() - 1);
  for (std::uint32_t s = 0; s < count; ++s) {
    bool placed = false;
    for (std::size_t level = 0; level < num_levels && !placed; ++level) {
      const double eps = levels[level];
      const long tries = level + 1 == num_levels ? options.max_final_tries : options.tries_per_level;
      for (long attempt = 0; attempt < tries; ++attempt) {
        const Barycentric b = sampler ? sampler(face, rng) : uniform_barycentric(rng);
        std::size_t cell = 0;
        if (use_grid) {
          cell = hint_cell({b[1] + b[2] * corner2_[0], b[2] * corner2_[1]});
          const std::uint32_t near = nearby_point(cell);
          if (near != kNone) hint = vertex_tri_[near];
        }
        const std::uint32_t t = locate(b, hint);
        const Tri& T = tris_[t];
        // Barycentric coordinates of b in the containing sub-triangle (affine invariant, so
        // the same in 3D and independent of the triangle's size [P]).
        double bound[3];
        const double d0 = orient_approx(b, bary_[T.v[1]], bary_[T.v[2]], bound[0]);
        const double d1 = orient_approx(bary_[T.v[0]], b, bary_[T.v[2]], bound[1]);
        const double d2 = orient_approx(bary_[T.v[0]], bary_[T.v[1]], b, bound[2]);
        const double total = d0 + d1 + d2;
        const double lambda_min = std::min({d0, d1, d2}) / total;
        bool ok = total > 0.0 && lambda_min >= eps;
        // Strictly inside, decided exactly where the filter is unsure.
        if (ok && !(d0 > bound[0])) ok = orient_exact(b, bary_[T.v[1]], bary_[T.v[2]]) > 0;
        if (ok && !(d1 > bound[1])) ok = orient_exact(bary_[T.v[0]], b, bary_[T.v[2]]) > 0;
        if (ok && !(d2 > bound[2])) ok = orient_exact(bary_[T.v[0]], bary_[T.v[1]], b) > 0;
        if (!ok) {
          ++stats_.rejected;
          hint = t;
          continue;
        }
        const std::uint32_t p = add_point(b);
        split(t, p);
        if (use_grid) cell_point_[cell] = p;
        hint = static_cast<std::uint32_t>(tris_.size() - 1);
        if (level > 0) ++stats_.eps_lowered;
        placed = true;
        break;
      }
    }
    if (!placed)
      throw RemeshFailure(fmt::format(
          "triangle sampling: could not place sample {} of {} in reference face {}", s + 1, count, face));
    ++stats_.samples;
  }
}

LocalTriangulation triangulate_samples(const ReferenceMesh& R, Index face, std::uint32_t count, Rng& rng,
                                       const std::array<std::vector<double>, 3>& edge_points, double eps) {
  LocalDelaunay workspace;
  LocalDelaunayOptions options;
  options.eps = eps;
  workspace.triangulate(R, face, count, rng,
                        {EdgePoints{edge_points[0]}, EdgePoints{edge_points[1]}, EdgePoints{edge_points[2]}},
                        {}, options);
  LocalTriangulation result;
  result.bary = workspace.points();
  result.num_edge_points = workspace.num_edge_points();
  result.triangles.reserve(workspace.num_triangles());
  for (std::size_t i = 0; i < workspace.num_triangles(); ++i)
    result.triangles.push_back(workspace.triangle(i));
  return result;
}

}  // namespace isoremesh
