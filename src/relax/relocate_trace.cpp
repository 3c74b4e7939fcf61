// Straightest-path tracing over the reference mesh (ALGORITHM.md §10.2): the tangent vector is
// converted to a barycentric displacement in each face, the exit edge is the first coordinate to
// reach zero, and the rest of the vector is unfolded isometrically into the neighbour. Vertices
// are passed by Polthier & Schmies' straightest rule (half the total angle on each side).
#include "relax/relocate_trace.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "relax/ring_flattening.h"

namespace isoremesh::relaxation {

namespace {

using Bary = std::array<double, 3>;

constexpr int kMaxFan = 4096;  // guards fan walks against broken adjacency
// A barycentric rate this small relative to the largest one counts as moving along the edge.
constexpr double kParallel = 1e-12;

int next3(int i) { return i == 2 ? 0 : i + 1; }
int prev3(int i) { return i == 0 ? 2 : i - 1; }

Bary unit_bary(int k) {
  Bary b{0.0, 0.0, 0.0};
  b[static_cast<std::size_t>(k)] = 1.0;
  return b;
}

Bary normalized_bary(Bary b) {
  double sum = 0.0;
  for (double& x : b) {
    x = std::max(x, 0.0);
    sum += x;
  }
  for (double& x : b) x /= sum;
  return b;
}

struct Corner {
  Index face;
  int corner;
};

struct FanInfo {
  double total_angle = 0.0;
  bool closed = true;    // the faces around the vertex form a full cycle
  bool barrier = false;  // some edge at the vertex is a feature or boundary edge
};

class Tracer {
 public:
  Tracer(const ReferenceMesh& r, const TraceOptions& o) : r_(r), o_(o) {}

  TraceResult run(const SurfacePoint& start, const Vec3& direction, double length) const;

 private:
  [[nodiscard]] Vec3 corner(Index f, int i) const { return r_.corner(f, i); }
  [[nodiscard]] bool is_barrier(Index fe) const {
    return r_.across[fe] == kInvalidIndex || r_.feature[fe] != 0;
  }
  [[nodiscard]] double corner_angle(Corner c) const {
    const Vec3 p = corner(c.face, c.corner);
    return angle_between(corner(c.face, next3(c.corner)) - p, corner(c.face, prev3(c.corner)) - p);
  }
  [[nodiscard]] int corner_of(Index f, Index v) const {
    const Triangle& t = r_.faces[f];
    return t[0] == v ? 0 : (t[1] == v ? 1 : 2);
  }
  // Counter-clockwise around the corner's vertex: across the edge from corner−1 to corner.
  [[nodiscard]] Index ccw_edge(Corner c) const { return face_edge(c.face, prev3(c.corner)); }
  // Clockwise: across the edge from corner to corner+1.
  [[nodiscard]] Index cw_edge(Corner c) const { return face_edge(c.face, c.corner); }
  [[nodiscard]] Corner across_corner(Corner c, Index fe) const {
    const Index g = face_of(r_.across[fe]);
    return {g, corner_of(g, r_.faces[c.face][static_cast<std::size_t>(c.corner)])};
  }
  [[nodiscard]] FanInfo fan_info(Corner start) const;
  // Direction leaving corner c at angle alpha (counter-clockwise from edge corner→corner+1).
  [[nodiscard]] Vec3 direction_in_corner(Corner c, double alpha, double length) const {
    const Vec3 n = r_.face_normals[c.face];
    const Vec3 a = normalized(corner(c.face, next3(c.corner)) - corner(c.face, c.corner));
    return (length * std::cos(alpha)) * a + (length * std::sin(alpha)) * cross(n, a);
  }
  // Signed angle of d from edge corner→corner+1, counter-clockwise about the face normal.
  [[nodiscard]] double angle_in_corner(Corner c, const Vec3& d) const {
    const Vec3 a = corner(c.face, next3(c.corner)) - corner(c.face, c.corner);
    return std::atan2(dot(cross(a, d), r_.face_normals[c.face]), dot(a, d));
  }
  bool leave_start_vertex(Corner& c, Vec3& d) const;
  bool pass_vertex(Corner& c, Vec3& d) const;
  [[nodiscard]] Bary stepped_back(Bary b) const {
    const double e = o_.barrier_step_back;
    for (double& x : b) x = (1.0 - e) * x + e / 3.0;
    return b;
  }

  const ReferenceMesh& r_;
  const TraceOptions& o_;
};

FanInfo Tracer::fan_info(Corner start) const {
  FanInfo info;
  Corner c = start;
  for (int k = 0; k < kMaxFan; ++k) {
    info.total_angle += corner_angle(c);
    const Index fe = ccw_edge(c);
    if (is_barrier(fe)) info.barrier = true;
    if (r_.across[fe] == kInvalidIndex) {
      info.closed = false;
      return info;
    }
    c = across_corner(c, fe);
    if (c.face == start.face) return info;
  }
  info.closed = false;
  info.barrier = true;
  return info;
}

// A trace that starts on a vertex: directions inside the start face's corner are used as
// they are; beyond it, the angle measured from the corner's bisector is rescaled so that the
// half-circles on either side of the start face cover the rest of the vertex's total angle.
bool Tracer::leave_start_vertex(Corner& c, Vec3& d) const {
  const double theta = corner_angle(c);
  const double beta = angle_in_corner(c, d);
  if (beta >= 0.0 && beta <= theta) return true;
  const double length = norm(d);
  double gamma = beta - 0.5 * theta;
  if (gamma <= -std::numbers::pi) gamma += 2.0 * std::numbers::pi;
  if (gamma > std::numbers::pi) gamma -= 2.0 * std::numbers::pi;
  const FanInfo fan = fan_info(c);
  const double scale = fan.closed ? (fan.total_angle - theta) / (2.0 * std::numbers::pi - theta) : 1.0;
  const bool ccw = gamma > 0.0;
  const double excess = (ccw ? gamma - 0.5 * theta : -0.5 * theta - gamma) * scale;
  double acc = 0.0;
  for (int k = 0; k < kMaxFan; ++k) {
    const Index fe = ccw ? ccw_edge(c) : cw_edge(c);
    if (is_barrier(fe)) return false;
    c = across_corner(c, fe);
    const double t = corner_angle(c);
    if (acc + t >= excess) {
      const double rest = excess - acc;
      d = direction_in_corner(c, ccw ? rest : t - rest, length);
      return true;
    }
    acc += t;
  }
  return false;
}

// Polthier–Schmies: the straightest continuation through a vertex leaves at half the total
// angle from the incoming direction, measured on either side.
bool Tracer::pass_vertex(Corner& c, Vec3& d) const {
  const FanInfo fan = fan_info(c);
  if (fan.barrier || !fan.closed) return false;
  const double length = norm(d);
  const double theta = corner_angle(c);
  const double back = std::clamp(angle_in_corner(c, -d), 0.0, theta);
  const double target = 0.5 * fan.total_angle;
  double acc = theta - back;
  if (acc >= target) {
    d = direction_in_corner(c, back + target, length);
    return true;
  }
  for (int k = 0; k < kMaxFan; ++k) {
    c = across_corner(c, ccw_edge(c));
    const double t = corner_angle(c);
    if (acc + t >= target) {
      d = direction_in_corner(c, target - acc, length);
      return true;
    }
    acc += t;
  }
  return false;
}

TraceResult Tracer::run(const SurfacePoint& start, const Vec3& direction, double length) const {
  TraceResult result;
  result.end = start;
  if (start.face >= r_.num_faces()) {
    result.stop = TraceStop::degenerate;
    return result;
  }
  if (!(length > 0.0) || !std::isfinite(length)) return result;
  Index f = start.face;
  Bary b = start.bary;
  {
    const Vec3 n = r_.face_normals[f];
    if (!(squared_norm(n) > 0.0)) {
      result.stop = TraceStop::degenerate;
      return result;
    }
  }
  const Vec3 n0 = r_.face_normals[f];
  Vec3 d = direction - dot(direction, n0) * n0;
  const double dn = norm(d);
  if (!(dn > 0.0) || !std::isfinite(dn)) return result;
  d = (length / dn) * d;

  int entry = -1;  // the corner opposite the edge we came in through (its coordinate is 0)
  for (int k = 0; k < 3; ++k) {
    if (b[static_cast<std::size_t>(k)] >= 1.0 - o_.vertex_snap) {
      Corner c{f, k};
      if (!leave_start_vertex(c, d)) {
        result.stop = TraceStop::barrier;
        return result;
      }
      f = c.face;
      b = unit_bary(c.corner);
      break;
    }
  }

  for (int step = 0; step <= o_.max_steps; ++step) {
    const Vec3 p0 = corner(f, 0), p1 = corner(f, 1), p2 = corner(f, 2);
    const Vec3 normal = cross(p1 - p0, p2 - p0);
    const double nn = squared_norm(normal);
    if (!(nn > 0.0)) {
      result.end = {f, normalized_bary(b)};
      result.stop = TraceStop::degenerate;
      return result;
    }
    // Gradient of b_i: (N × (opposite edge)) / |N|², so d·∇b_i = (opposite edge)·(d × N) / |N|².
    const Vec3 m = cross(d, normal);
    const double inv_nn = 1.0 / nn;
    Bary db{dot(p2 - p1, m) * inv_nn, dot(p0 - p2, m) * inv_nn, dot(p1 - p0, m) * inv_nn};
    const double max_rate = std::max({std::abs(db[0]), std::abs(db[1]), std::abs(db[2])});
    for (int i = 0; i < 3; ++i) {
      auto& x = db[static_cast<std::size_t>(i)];
      // Never cross back through the entry edge at t = 0, and keep edge-parallel walks on the
      // edge: both would otherwise ping-pong on rounding noise.
      if (b[static_cast<std::size_t>(i)] == 0.0 && x < 0.0 && (i == entry || -x <= kParallel * max_rate))
        x = 0.0;
    }
    int exit = -1;
    double t_exit = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      const double x = db[static_cast<std::size_t>(i)];
      if (x < 0.0) {
        const double t = b[static_cast<std::size_t>(i)] / -x;
        if (t < t_exit) {
          t_exit = t;
          exit = i;
        }
      }
    }
    const double d_len = norm(d);
    if (exit < 0 || t_exit >= 1.0) {
      result.end = {f, normalized_bary({b[0] + db[0], b[1] + db[1], b[2] + db[2]})};
      result.traced_length += d_len;
      result.end_direction = normalized(d);
      result.stop = TraceStop::completed;
      return result;
    }
    if (step == o_.max_steps) break;
    Bary e{b[0] + t_exit * db[0], b[1] + t_exit * db[1], b[2] + t_exit * db[2]};
    e[static_cast<std::size_t>(exit)] = 0.0;
    e = normalized_bary(e);
    result.traced_length += t_exit * d_len;
    d = (1.0 - t_exit) * d;
    ++result.steps;

    const int top = static_cast<int>(std::max_element(e.begin(), e.end()) - e.begin());
    if (e[static_cast<std::size_t>(top)] >= 1.0 - o_.vertex_snap) {
      Corner c{f, top};
      if (!pass_vertex(c, d)) {
        result.end = {f, stepped_back(unit_bary(top))};
        result.stop = TraceStop::barrier;
        return result;
      }
      f = c.face;
      b = unit_bary(c.corner);
      entry = -1;
      continue;
    }

    const int edge = next3(exit);  // the edge opposite corner `exit`
    const Index fe = face_edge(f, edge);
    if (is_barrier(fe)) {
      result.end = {f, stepped_back(e)};
      result.stop = TraceStop::barrier;
      return result;
    }
    const Index g = face_of(r_.across[fe]);
    const Index va = r_.faces[f][static_cast<std::size_t>(edge)];
    const Index vb = r_.faces[f][static_cast<std::size_t>(next3(edge))];
    const int ga = corner_of(g, va);
    const int gb = corner_of(g, vb);
    const int go = 3 - ga - gb;
    // Unfold: keep the components along the shared edge and across it (outward of f becomes
    // inward of g; with consistent orientation both are edge × normal).
    const Vec3 axis = normalized(r_.positions[vb] - r_.positions[va]);
    const Vec3 out_f = cross(axis, r_.face_normals[f]);
    const Vec3 in_g = cross(axis, r_.face_normals[g]);
    d = dot(d, axis) * axis + dot(d, out_f) * in_g;
    Bary nb{0.0, 0.0, 0.0};
    nb[static_cast<std::size_t>(ga)] = e[static_cast<std::size_t>(edge)];
    nb[static_cast<std::size_t>(gb)] = e[static_cast<std::size_t>(next3(edge))];
    f = g;
    b = nb;
    entry = go;
  }
  result.end = {f, normalized_bary(b)};
  result.stop = TraceStop::step_limit;
  return result;
}

}  // namespace

TraceResult trace_straightest(const ReferenceMesh& reference, const SurfacePoint& start,
                              const Vec3& direction, double length, const TraceOptions& options) {
  return Tracer(reference, options).run(start, direction, length);
}

}  // namespace isoremesh::relaxation
