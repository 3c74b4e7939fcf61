// Voronoi cell of a vertex in its flattened 1-ring and its weighted centroid (paper §5, [SAG03];
// ALGORITHM.md §9). The cell vertices are the circumcentres of the fan triangles, which is the
// Voronoi cell because the ring is (nearly) Delaunay after the flips.
#include "relax/voronoi_cell.h"

#include <algorithm>
#include <cmath>

namespace isoremesh::relaxation {

namespace {

// Barycentric coordinates of p w.r.t. (0, a, b).
std::array<double, 3> fan_barycentric(Vec2 a, Vec2 b, Vec2 p) {
  const double area = cross(a, b);
  const double ba = cross(p, b) / area;
  const double bb = cross(a, p) / area;
  return {1.0 - ba - bb, ba, bb};
}

std::array<double, 3> clamp_barycentric(std::array<double, 3> beta) {
  double sum = 0.0;
  for (double& x : beta) {
    x = std::max(x, 0.0);
    sum += x;
  }
  if (!(sum > 0.0)) return {1.0, 0.0, 0.0};
  for (double& x : beta) x /= sum;
  return beta;
}

// Sutherland–Hodgman against the half-plane left of the directed line a->b.
void clip_to_left(Vec2 a, Vec2 b, const std::vector<Vec2>& in, std::vector<Vec2>& out) {
  out.clear();
  const std::size_t n = in.size();
  if (n == 0) return;
  const Vec2 dir = b - a;
  // Each vertex's side is computed once and carried to the edge that ends there.
  const Vec2 first = in[0];
  const double d_first = cross(dir, first - a);
  Vec2 p = first;
  double dp = d_first;
  for (std::size_t i = 0; i < n; ++i) {
    const bool last = i + 1 == n;
    const Vec2 q = last ? first : in[i + 1];
    const double dq = last ? d_first : cross(dir, q - a);
    if (dp >= 0.0) out.push_back(p);
    if ((dp >= 0.0) != (dq >= 0.0)) out.push_back(p + (dp / (dp - dq)) * (q - p));
    p = q;
    dp = dq;
  }
}

double orient(Vec2 a, Vec2 b, Vec2 c) { return cross(b - a, c - a); }

}  // namespace

CellStatus voronoi_cell(const FlatRing& ring, std::span<const std::uint8_t> clip, CellWorkspace& work) {
  const std::size_t n = ring.q.size();
  work.polygon.resize(n);
  Vec2 a = ring.q[0];
  double aa = dot(a, a);
  const Vec2 first = a;
  const double first_aa = aa;
  for (std::size_t i = 0; i < n; ++i) {
    const bool last = i + 1 == n;
    const Vec2 b = last ? first : ring.q[i + 1];
    const double bb = last ? first_aa : dot(b, b);
    // A sector of >= π (possible after the angle rescaling at valence 3, or on a saddle) has no
    // circumcentre on the right side: the cell is undefined.
    const double d = cross(a, b);
    if (!(d > 0.0)) return CellStatus::degenerate;
    const double inv = 0.5 / d;  // as circumcentre_with_origin(a, b)
    work.polygon[i] = {(b.y * aa - a.y * bb) * inv, (a.x * bb - b.x * aa) * inv};
    a = b;
    aa = bb;
  }
  if (!clip.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      if (clip[i] == 0) continue;
      clip_to_left(ring.q[i], ring.q[i + 1 < n ? i + 1 : 0], work.polygon, work.scratch);
      work.polygon.swap(work.scratch);
    }
  }
  return CellStatus::ok;
}

namespace {

// A closed polygon that turns left at every vertex and whose edge direction winds around once
// is convex, hence simple. Voronoi cells of Delaunay rings are, so this settles almost every
// cell with n orientation tests instead of n²/2 segment pairs.
bool is_convex_counter_clockwise(std::span<const Vec2> polygon) {
  const std::size_t n = polygon.size();
  auto upper = [](Vec2 e) { return e.y > 0.0 || (e.y == 0.0 && e.x > 0.0); };
  Vec2 e_prev = polygon[0] - polygon[n - 1];
  bool prev_upper = upper(e_prev);
  int wraps = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 e = (i + 1 < n ? polygon[i + 1] : polygon[0]) - polygon[i];
    if (!(cross(e_prev, e) > 0.0)) return false;
    const bool e_upper = upper(e);
    if (e_upper && !prev_upper) ++wraps;
    e_prev = e;
    prev_upper = e_upper;
  }
  return wraps == 1;
}

// Twice the signed area and the first moments (times 6) of the fan (0, c_i, c_{i+1}) over a
// closed polygon, and whether it is convex and counter-clockwise (as above), in one pass.
struct PolygonSums {
  std::size_t size = 0;
  double area2 = 0.0;
  double mx = 0.0;
  double my = 0.0;
};

PolygonSums polygon_sums(std::span<const Vec2> polygon, bool& convex) {
  PolygonSums s;
  s.size = polygon.size();
  const std::size_t n = polygon.size();
  convex = false;
  if (n < 3) return s;
  auto upper = [](Vec2 e) { return e.y > 0.0 || (e.y == 0.0 && e.x > 0.0); };
  Vec2 a = polygon[n - 1];
  Vec2 e_prev = a - polygon[n - 2];
  bool prev_upper = upper(e_prev);
  bool turns_left = true;
  int wraps = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 b = polygon[i];
    const double w = cross(a, b);  // twice the signed area of (0, a, b)
    s.area2 += w;
    s.mx += w * (a.x + b.x);
    s.my += w * (a.y + b.y);
    const Vec2 e = b - a;
    turns_left = turns_left && cross(e_prev, e) > 0.0;
    const bool e_upper = upper(e);
    wraps += e_upper && !prev_upper ? 1 : 0;
    e_prev = e;
    prev_upper = e_upper;
    a = b;
  }
  convex = turns_left && wraps == 1;
  return s;
}

CellCentroid centroid_from_sums(const PolygonSums& s) {
  CellCentroid result;
  result.mass = 0.5 * s.area2;
  if (s.size < 3 || !(s.area2 > 0.0) || !std::isfinite(s.area2)) {
    result.status = CellStatus::no_mass;
    return result;
  }
  const double inv = 1.0 / (3.0 * s.area2);
  result.centroid = {s.mx * inv, s.my * inv};
  result.status = std::isfinite(result.centroid.x) && std::isfinite(result.centroid.y) ? CellStatus::ok
                                                                                       : CellStatus::no_mass;
  return result;
}

}  // namespace

bool is_simple_polygon(std::span<const Vec2> polygon) {
  const std::size_t n = polygon.size();
  if (n < 4) return true;
  if (is_convex_counter_clockwise(polygon)) return true;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = polygon[i];
    const Vec2 b = polygon[(i + 1) % n];
    // Edges i and j are adjacent when j = i ± 1; skip j = i + 1 and, for i = 0, j = n − 1.
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      const Vec2 c = polygon[j];
      const Vec2 d = polygon[(j + 1) % n];
      const double o1 = orient(a, b, c);
      const double o2 = orient(a, b, d);
      const double o3 = orient(c, d, a);
      const double o4 = orient(c, d, b);
      if (((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) &&
          ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0)))
        return false;
    }
  }
  return true;
}

double density_in_fan(const FlatRing& ring, double rho_centre, std::span<const double> rho_ring, Vec2 p) {
  const int n = ring.size();
  const int i = ring.sector_of(p);
  const int k = (i + 1) % n;
  const auto beta = clamp_barycentric(
      fan_barycentric(ring.q[static_cast<std::size_t>(i)], ring.q[static_cast<std::size_t>(k)], p));
  return beta[0] * rho_centre + beta[1] * rho_ring[static_cast<std::size_t>(i)] +
         beta[2] * rho_ring[static_cast<std::size_t>(k)];
}

namespace {

// density_in_fan(ring, rho_centre, rho_ring, p) bit for bit, with FlatRing::sector_of() inline
// and its cross products reused: in sector i, cross(p, q_{i+1}) = −cross(q_{i+1}, p) and
// cross(q_i, p) are exactly the numerators of fan_barycentric().
[[gnu::always_inline]] inline double density_at(const FlatRing& ring, double rho_centre,
                                                std::span<const double> rho_ring, Vec2 p) {
  const std::size_t n = ring.q.size();
  const Vec2* q = ring.q.data();
  auto in_sector = [&](std::size_t i, std::size_t k, double c_here, double c_next) {
    const double area = cross(q[i], q[k]);
    const double ba = -c_next / area;
    const double bb = c_here / area;
    const auto beta = clamp_barycentric({1.0 - ba - bb, ba, bb});
    return beta[0] * rho_centre + beta[1] * rho_ring[i] + beta[2] * rho_ring[k];
  };
  const double c_first = cross(q[0], p);
  double c_here = c_first;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double c_next = cross(q[i + 1], p);
    if (c_here >= 0.0 && c_next < 0.0) return in_sector(i, i + 1, c_here, c_next);
    c_here = c_next;
  }
  if (c_here >= 0.0 && c_first < 0.0) return in_sector(n - 1, 0, c_here, c_first);
  return density_in_fan(ring, rho_centre, rho_ring, p);  // sector_of()'s polar-angle fallback
}

// One triangle (0, a, b) of fan_weighted_centroid(), accumulated into mass, mx, my.
inline void add_weighted_triangle(Vec2 a, Vec2 b, double ra, double rb, double rho_centre, double& mass,
                                  double& mx, double& my) {
  const double sigma = rho_centre + ra + rb;
  if (!(sigma > 0.0)) return;  // zero density: the triangle has no mass
  // Mass A·σ/3 and centroid Σ_k (σ + ρ_k) P_k / (4σ) of a triangle with linear density; the
  // origin's term vanishes.
  const double area = 0.5 * cross(a, b);
  const double tri_mass = area * sigma / 3.0;
  const double wa = (sigma + ra) / (4.0 * sigma);
  const double wb = (sigma + rb) / (4.0 * sigma);
  mass += tri_mass;
  mx += tri_mass * (wa * a.x + wb * b.x);
  my += tri_mass * (wa * a.y + wb * b.y);
}

CellCentroid weighted_result(double mass, double mx, double my) {
  CellCentroid result;
  result.mass = mass;
  if (!(mass > 0.0) || !std::isfinite(mass)) {
    result.status = CellStatus::no_mass;
    return result;
  }
  result.centroid = {mx / mass, my / mass};
  result.status = std::isfinite(result.centroid.x) && std::isfinite(result.centroid.y) ? CellStatus::ok
                                                                                       : CellStatus::no_mass;
  return result;
}

}  // namespace

CellCentroid fan_weighted_centroid(std::span<const Vec2> polygon, std::span<const double> rho_polygon,
                                   double rho_centre) {
  const std::size_t m = polygon.size();
  if (m < 3) {
    CellCentroid result;
    result.status = CellStatus::no_mass;
    return result;
  }
  double mass = 0.0;
  double mx = 0.0;
  double my = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = i + 1 < m ? i + 1 : 0;
    add_weighted_triangle(polygon[i], polygon[j], rho_polygon[i], rho_polygon[j], rho_centre, mass, mx, my);
  }
  return weighted_result(mass, mx, my);
}

CellCentroid odt_centre(const FlatRing& ring, double rho_centre, std::span<const double> rho_ring) {
  CellCentroid result;
  const std::size_t n = ring.q.size();
  if (n < 3) return result;
  const bool weighted = !rho_ring.empty();
  // Per triangle, m_i c_i = w_i · area_i · c_i, and area_i · c_i = (|a|² b⊥ − |b|² a⊥) / 4 with
  // a⊥ = (a.y, −a.x): the division by the (possibly tiny) cross product cancels.
  double sx = 0.0, sy = 0.0, mass = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = i + 1 < n ? i + 1 : 0;
    const Vec2 a = ring.q[i];
    const Vec2 b = ring.q[j];
    const double twice_area = cross(a, b);
    if (!(twice_area > 0.0)) return result;
    const double w = weighted ? rho_centre + rho_ring[i] + rho_ring[j] : 1.0;
    const double aa = dot(a, a);
    const double bb = dot(b, b);
    sx += w * (aa * b.y - bb * a.y);
    sy += w * (bb * a.x - aa * b.x);
    mass += w * twice_area;
  }
  if (!(mass > 0.0) || !std::isfinite(mass)) {
    result.status = CellStatus::no_mass;
    return result;
  }
  // Σ w area c = (sx, sy) / 4 and Σ w area = mass / 2.
  result.status = CellStatus::ok;
  result.centroid = {0.5 * sx / mass, 0.5 * sy / mass};
  result.mass = 0.5 * mass;
  return result;
}

CellCentroid fan_centroid(std::span<const Vec2> polygon) {
  bool convex = false;
  return centroid_from_sums(polygon_sums(polygon, convex));
}

namespace {

// fan_weighted_centroid() over the densities at the cell vertices, each evaluated once as the
// loop reaches it (the same arithmetic in the same order). Not inlined, so that the
// constant-density path of weighted_cell_centroid() keeps a lean frame.
[[gnu::noinline]] CellCentroid weighted_polygon_centroid(const FlatRing& ring, double rho_centre,
                                                         std::span<const double> rho_ring,
                                                         CellWorkspace& work) {
  const std::size_t m = work.polygon.size();
  if (m < 3) {
    CellCentroid result;
    result.status = CellStatus::no_mass;
    return result;
  }
  const Vec2* polygon = work.polygon.data();
  work.rho.resize(m);  // kept for the caller, as the densities at the cell vertices
  double* rho = work.rho.data();
  const double rho_first = density_at(ring, rho_centre, rho_ring, polygon[0]);
  rho[0] = rho_first;
  double ra = rho_first;
  double mass = 0.0;
  double mx = 0.0;
  double my = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const bool last = i + 1 == m;
    const double rb =
        last ? rho_first : (rho[i + 1] = density_at(ring, rho_centre, rho_ring, polygon[i + 1]));
    add_weighted_triangle(polygon[i], polygon[last ? 0 : i + 1], ra, rb, rho_centre, mass, mx, my);
    ra = rb;
  }
  return weighted_result(mass, mx, my);
}

}  // namespace

CellCentroid weighted_cell_centroid(const FlatRing& ring, double rho_centre, std::span<const double> rho_ring,
                                    std::span<const std::uint8_t> clip, CellWorkspace& work) {
  CellCentroid result;
  result.status = voronoi_cell(ring, clip, work);
  if (result.status != CellStatus::ok) return result;
  // A fan whose density is the same positive value at all its vertices (most of a mesh whose
  // density is raised only locally) takes the constant-density path: the weight cancels from the
  // centroid and scales the mass.
  const bool uniform_fan =
      !rho_ring.empty() && rho_centre > 0.0 &&
      std::all_of(rho_ring.begin(), rho_ring.end(), [&](double rho) { return rho == rho_centre; });
  if (rho_ring.empty() || uniform_fan) {
    // Constant density: the convexity test that settles simplicity and the centroid sums share
    // one pass over the polygon.
    bool convex = false;
    const PolygonSums sums = polygon_sums(work.polygon, convex);
    if (!convex && !is_simple_polygon(work.polygon)) {
      result.status = CellStatus::self_intersecting;
      return result;
    }
    result = centroid_from_sums(sums);
    if (uniform_fan) result.mass *= rho_centre;
    return result;
  }
  if (!is_simple_polygon(work.polygon)) {
    result.status = CellStatus::self_intersecting;
    return result;
  }
  return weighted_polygon_centroid(ring, rho_centre, rho_ring, work);
}

FanLocation locate_in_fan(const FlatRing& ring, Vec2 target, double shrink) {
  FanLocation loc;
  const int n = ring.size();
  loc.sector = ring.sector_of(target);
  const Vec2 a = ring.q[static_cast<std::size_t>(loc.sector)];
  const Vec2 b = ring.q[static_cast<std::size_t>((loc.sector + 1) % n)];
  auto beta = fan_barycentric(a, b, target);
  loc.target = target;
  if (beta[0] < 0.0) {
    // β0 is affine along the ray s·target: 1 at s = 0, β0 at s = 1, so the ray leaves the
    // fan triangle through the rim edge q_j q_{j+1} at s = 1/(1 − β0).
    const double s = shrink / (1.0 - beta[0]);
    loc.target = s * target;
    beta = fan_barycentric(a, b, loc.target);
    loc.shortened = true;
  }
  loc.beta = clamp_barycentric(beta);
  return loc;
}

}  // namespace isoremesh::relaxation
