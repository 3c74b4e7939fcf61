#include "relax/feature_lloyd.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <unordered_map>
#include <utility>

#include "relax/ring_flattening.h"
#include "relax/triangle_guards.h"
#include "relax/voronoi_cell.h"

namespace isoremesh::relaxation {

namespace {

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

struct LinePlace {
  std::uint32_t backbone = 0;
  double s = 0.0;
};

// Where one backbone edge of R lies: backbone, edge index along it, and whether the face edge
// runs in the backbone's direction.
struct EdgePlace {
  std::uint32_t backbone = 0;
  std::uint32_t k = 0;
  bool forward = true;
};

}  // namespace

FeatureRelaxer::FeatureRelaxer(const EvolvingMesh& e, const ReferenceMesh& r, FeatureRelaxation mode,
                               double kink_barrier_deg)
    : r_(r), mode_(mode), slot_(e.mesh.vertices_size(), kNone) {
  if (mode == FeatureRelaxation::frozen) return;
  constant_density_ =
      std::all_of(r.density.begin(), r.density.end(), [&](double d) { return d == r.density.front(); });

  // Arc lengths along every backbone, and where its vertices and edges sit.
  const auto& backbones = r.skeleton.backbones;
  lines_.resize(backbones.size());
  std::unordered_map<Index, EdgePlace> edge_place;
  std::unordered_multimap<Index, LinePlace> vertex_place;
  for (std::uint32_t b = 0; b < backbones.size(); ++b) {
    const Backbone& bb = backbones[b];
    Line& line = lines_[b];
    line.closed = bb.closed;
    line.length.assign(bb.edges.size() + 1, 0.0);
    line.forward.assign(bb.edges.size(), 1);
    for (std::size_t k = 0; k < bb.edges.size(); ++k) {
      const Index a = bb.vertices[k];
      const Index c = bb.vertices[(k + 1) % bb.vertices.size()];
      line.length[k + 1] = line.length[k] + distance(r.positions[a], r.positions[c]);
      // The stored face edge may run either way between the two backbone vertices.
      const Index fe = bb.edges[k];
      const bool forward = r.faces[face_of(fe)][static_cast<std::size_t>(edge_of(fe))] == a;
      line.forward[k] = forward ? 1 : 0;
      edge_place[fe] = {b, static_cast<std::uint32_t>(k), forward};
      if (r.across[fe] != kInvalidIndex)
        edge_place[r.across[fe]] = {b, static_cast<std::uint32_t>(k), !forward};
    }
    line.total = line.length.back();
    if (kink_barrier_deg > 0.0) {
      const double max_turn = kink_barrier_deg * std::numbers::pi / 180.0;
      for (std::size_t k = 0; k < bb.vertices.size(); ++k)
        if (backbone_turn(r.positions, bb, k) > max_turn) line.kinks.push_back(line.length[k]);
    }
    // Open: vertices[k] at length[k], the last at the total. Closed: vertices[0] at 0 only.
    for (std::size_t k = 0; k < bb.vertices.size(); ++k)
      vertex_place.insert({bb.vertices[k], {b, line.length[k]}});
  }

  // The places of a surface point on the skeleton: one if it lies inside a skeleton edge, one
  // per backbone end or interior position if it sits on a skeleton vertex, none otherwise.
  auto places = [&](const SurfacePoint& p, std::vector<LinePlace>& out) {
    out.clear();
    if (p.face >= r.num_faces()) return;
    int zeros = 0, zero = -1, nonzero = -1;
    for (int i = 0; i < 3; ++i) {
      if (p.bary[static_cast<std::size_t>(i)] == 0.0) {
        ++zeros;
        zero = i;
      } else {
        nonzero = i;
      }
    }
    if (zeros == 2) {
      const Index x = r.faces[p.face][static_cast<std::size_t>(nonzero)];
      auto [lo, hi] = vertex_place.equal_range(x);
      for (auto it = lo; it != hi; ++it) out.push_back(it->second);
    } else if (zeros == 1) {
      const int i = (zero + 1) % 3;  // the local edge from corner i to corner i+1 avoids `zero`
      const auto it = edge_place.find(face_edge(p.face, i));
      if (it == edge_place.end()) return;
      const EdgePlace& ep = it->second;
      const double from_start = p.bary[static_cast<std::size_t>(ep.forward ? (i + 1) % 3 : i)];
      const Line& line = lines_[ep.backbone];
      const double len = line.length[ep.k + 1] - line.length[ep.k];
      out.push_back({ep.backbone, line.length[ep.k] + from_start * len});
    }
  };

  // Movable: flagged feature vertices that are not corners, with exactly two feature edges,
  // lying on one backbone strictly between the two neighbours along it.
  const HalfedgeMesh& m = e.mesh;
  std::vector<LinePlace> own, other;
  for (Index v = 0; v < m.vertices_size(); ++v) {
    if (m.is_deleted_vertex(v) || m.is_isolated(v)) continue;
    if (!e.has(v, kVertexFeature) || e.has(v, kVertexCorner) || m.feature_valence(v) != 2) continue;
    places(e.refs[v], own);
    if (own.size() != 1) continue;
    std::array<Index, 2> nb{kInvalidIndex, kInvalidIndex};
    int count = 0;
    m.for_each_outgoing(v, [&](Index h) {
      if (m.is_feature_edge(h) && count < 2) nb[static_cast<std::size_t>(count++)] = m.to_vertex(h);
    });
    if (count != 2) continue;
    const LinePlace& here = own.front();
    const Line& line = lines_[here.backbone];
    std::array<double, 2> s_nb{};
    bool ok = true;
    for (std::size_t j = 0; j < 2 && ok; ++j) {
      places(e.refs[nb[j]], other);
      double best = std::numeric_limits<double>::infinity();
      for (const LinePlace& q : other) {
        if (q.backbone != here.backbone) continue;
        double s = q.s;
        if (line.closed) s += line.total * std::round((here.s - s) / line.total);
        if (std::abs(s - here.s) < std::abs(best - here.s)) best = s;
      }
      ok = std::isfinite(best);
      s_nb[j] = best;
    }
    if (!ok) continue;
    Mover mv;
    mv.vertex = v;
    mv.backbone = here.backbone;
    mv.s = here.s;
    const bool first_before = s_nb[0] < s_nb[1];
    mv.before = first_before ? nb[0] : nb[1];
    mv.after = first_before ? nb[1] : nb[0];
    mv.s_before = std::min(s_nb[0], s_nb[1]);
    mv.s_after = std::max(s_nb[0], s_nb[1]);
    if (!(mv.s_before < mv.s && mv.s < mv.s_after)) continue;
    if (line.closed && !(mv.s_after - mv.s_before < line.total)) continue;
    mv.on_boundary = m.is_boundary_vertex(v);
    slot_[v] = vertices_.size();
    vertices_.push_back(mv);
  }
}

double FeatureRelaxer::arc_position(Index v) const {
  if (v >= slot_.size() || slot_[v] == kNone) return -1.0;
  return vertices_[slot_[v]].s;
}

double FeatureRelaxer::neighbour_position(const Mover& m, bool before) const {
  const Index u = before ? m.before : m.after;
  if (u >= slot_.size() || slot_[u] == kNone) return before ? m.s_before : m.s_after;
  double s = vertices_[slot_[u]].s;
  const Line& line = lines_[m.backbone];
  if (line.closed) s += line.total * std::round((m.s - s) / line.total);
  return s;
}

SurfacePoint FeatureRelaxer::point_at(std::uint32_t backbone, double s) const {
  const Backbone& bb = r_.skeleton.backbones[backbone];
  const Line& line = lines_[backbone];
  if (line.closed) {
    s = std::fmod(s, line.total);
    if (s < 0.0) s += line.total;
  } else {
    s = std::clamp(s, 0.0, line.total);
  }
  const auto upper = std::upper_bound(line.length.begin(), line.length.end(), s);
  const std::size_t last = bb.edges.size() - 1;
  const std::size_t k = std::min<std::size_t>(
      upper == line.length.begin() ? 0 : static_cast<std::size_t>(upper - line.length.begin()) - 1, last);
  const double len = line.length[k + 1] - line.length[k];
  const double t = len > 0.0 ? std::clamp((s - line.length[k]) / len, 0.0, 1.0) : 0.0;
  const Index fe = bb.edges[k];
  const auto i = static_cast<std::size_t>(edge_of(fe));
  const bool forward = line.forward[k] != 0;
  SurfacePoint p;
  p.face = face_of(fe);
  p.bary = {0.0, 0.0, 0.0};
  p.bary[i] = forward ? 1.0 - t : t;
  p.bary[(i + 1) % 3] = forward ? t : 1.0 - t;
  return p;
}

double FeatureRelaxer::density_at(std::uint32_t backbone, double s) const {
  return r_.density_at(point_at(backbone, s));
}

namespace {

// d^exponent, with the default exponent 2 as one product (as the surface Lloyd weights).
double density_power(double d, double exponent) { return exponent == 2.0 ? d * d : std::pow(d, exponent); }

}  // namespace

// ∫ s w(s) ds / ∫ w(s) ds over [lo, hi] with w = d^exponent, d linear on each backbone edge:
// two-point Gauss–Legendre on each piece between backbone vertices.
double FeatureRelaxer::line_centroid(const Mover& m, double lo, double hi, double exponent,
                                     std::vector<double>& cuts) const {
  if (constant_density_ || exponent == 0.0) return 0.5 * (lo + hi);
  const Line& line = lines_[m.backbone];
  cuts.assign(1, lo);
  const int wraps = line.closed ? 1 : 0;
  for (int w = -wraps; w <= wraps; ++w) {
    // x + offset never decreases along the ascending lengths: those in (lo, hi) are one run.
    const double offset = w * line.total;
    auto x = std::partition_point(line.length.begin(), line.length.end(),
                                  [&](double l) { return !(l + offset > lo); });
    for (; x != line.length.end() && *x + offset < hi; ++x) cuts.push_back(*x + offset);
  }
  cuts.push_back(hi);
  std::sort(cuts.begin(), cuts.end());
  const double g = 0.5 / std::sqrt(3.0);
  double mass = 0.0, moment = 0.0;
  for (std::size_t j = 0; j + 1 < cuts.size(); ++j) {
    const double a = cuts[j], b = cuts[j + 1], mid = 0.5 * (a + b), half = b - a;
    if (!(half > 0.0)) continue;
    for (double x : {mid - g * half, mid + g * half}) {
      const double w = std::pow(density_at(m.backbone, x), exponent) * 0.5 * half;
      mass += w;
      moment += w * x;
    }
  }
  return mass > 0.0 ? moment / mass : 0.5 * (lo + hi);
}

// The tangential component, along the flattened crease, of the centroid of v's surface
// Voronoi cell.
bool FeatureRelaxer::surface_shift(const EvolvingMesh& e, const Mover& m, double exponent, double& shift,
                                   Scratch& w) const {
  const HalfedgeMesh& mesh = e.mesh;
  const Index v = m.vertex;
  w.ring.clear();
  w.ring_positions.clear();
  w.rho_ring.clear();
  w.clip.clear();
  int i_before = -1, i_after = -1;
  bool any_clip = false;
  mesh.for_each_outgoing(v, [&](Index h) {
    const Index u = mesh.to_vertex(h);
    if (u == m.before) i_before = static_cast<int>(w.ring.size());
    if (u == m.after) i_after = static_cast<int>(w.ring.size());
    w.ring.push_back(u);
    w.ring_positions.push_back(e.positions[u]);
    if (!constant_density_) w.rho_ring.push_back(density_power(r_.density_at(e.refs[u]), exponent));
    const Index link = mesh.next(h);
    const bool c = mesh.is_feature_edge(link) || mesh.is_boundary_edge(link);
    w.clip.push_back(c ? 1 : 0);
    any_clip = any_clip || c;
  });
  if (i_before < 0 || i_after < 0) return false;
  if (!flatten_ring(e.positions[v], w.ring_positions, w.flat)) return false;
  const double rho_v = constant_density_ ? 1.0 : density_power(r_.density_at(e.refs[v]), exponent);
  const auto cell = weighted_cell_centroid(
      w.flat, rho_v, constant_density_ ? std::span<const double>() : std::span<const double>(w.rho_ring),
      any_clip ? std::span<const std::uint8_t>(w.clip) : std::span<const std::uint8_t>(), w.work);
  if (cell.status != CellStatus::ok) return false;
  const Vec2 t = w.flat.q[static_cast<std::size_t>(i_after)] - w.flat.q[static_cast<std::size_t>(i_before)];
  const double len = norm(t);
  if (!(len > 0.0)) return false;
  shift = dot(cell.centroid, t) / len;
  return std::isfinite(shift);
}

bool FeatureRelaxer::step_one(const EvolvingMesh& e, const FeatureStepOptions& options, const Mover& mv,
                              Scratch& w, Move& move) const {
  const double line_exponent = 0.75 * options.density_exponent;
  const HalfedgeMesh& mesh = e.mesh;
  const double s_before = neighbour_position(mv, true);
  const double s_after = neighbour_position(mv, false);
  if (!(s_before < mv.s && mv.s < s_after)) return false;
  double lo = 0.5 * (s_before + mv.s), hi = 0.5 * (mv.s + s_after);
  // A barrier kink between v and a neighbour ends v's cell there (a free end).
  bool at_kink = false;
  const Line& own_line = lines_[mv.backbone];
  const int wraps = own_line.closed ? 1 : 0;
  for (int k = -wraps; k <= wraps; ++k) {
    // Only kinks strictly between the neighbours matter (mv.s lies between them too): one run
    // of the ascending kinks, found by bisection rather than a scan of them all.
    const double offset = k * own_line.total;
    auto x = std::partition_point(own_line.kinks.begin(), own_line.kinks.end(),
                                  [&](double kink) { return !(kink + offset > s_before); });
    for (; x != own_line.kinks.end() && *x + offset < s_after; ++x) {
      const double y = *x + offset;
      if (y == mv.s) return false;  // a sample on the tip stays there
      if (y > s_before && y < mv.s && y > lo) {
        lo = y;
        at_kink = true;
      }
      if (y < s_after && y > mv.s && y < hi) {
        hi = y;
        at_kink = true;
      }
    }
  }
  double target = mv.s;
  if (at_kink) {
    target = mv.s + options.line_omega * (line_centroid(mv, lo, hi, line_exponent, w.cuts) - mv.s);
    // Never onto the kink itself.
    const double margin = 1e-3 * (hi - lo);
    target = std::clamp(target, lo + margin, hi - margin);
  } else if (mode_ == FeatureRelaxation::surface && !mv.on_boundary) {
    double shift = 0.0;
    if (!surface_shift(e, mv, options.density_exponent, shift, w)) return false;
    target = mv.s + options.omega * shift;
  } else {
    target = mv.s + options.line_omega * (line_centroid(mv, lo, hi, line_exponent, w.cuts) - mv.s);
  }
  target = std::clamp(target, lo, hi);
  if (target == mv.s) return false;
  const SurfacePoint p = point_at(mv.backbone, target);
  const Vec3 y = r_.point(p);
  if (!is_finite(y)) return false;
  // Fold and sliver guards over the fan, as for surface vertices.
  const Index v = mv.vertex;
  const Vec3 x = e.positions[v];
  bool refused = false;
  mesh.for_each_outgoing(v, [&](Index h) {
    if (refused || mesh.is_boundary_halfedge(h)) return;
    const Index a = mesh.to_vertex(h), b = mesh.to_vertex(mesh.next(h));
    const Vec3& pa = e.positions[a];
    const Vec3& pb = e.positions[b];
    const Vec3 n_old =
        r_.face_normals[e.refs[v].face] + r_.face_normals[e.refs[a].face] + r_.face_normals[e.refs[b].face];
    const Vec3 n_new =
        r_.face_normals[p.face] + r_.face_normals[e.refs[a].face] + r_.face_normals[e.refs[b].face];
    if (!agrees_with_reference(y, pa, pb, n_new) && agrees_with_reference(x, pa, pb, n_old)) refused = true;
    if (!refused && options.sliver_sin2 > 0.0) {
      const double after = min_angle_sin2(y, pa, pb);
      if (after < options.sliver_sin2 && after < min_angle_sin2(x, pa, pb)) refused = true;
    }
  });
  if (refused) return false;
  const Line& line = lines_[mv.backbone];
  move.s = line.closed ? target - line.total * std::floor(target / line.total) : target;
  if (line.closed && move.s >= line.total) move.s = 0.0;
  move.ref = p;
  move.position = y;
  return true;
}

// Greedy colouring in mover order: the smallest colour no neighbouring mover in E has. Redone
// every sweep, since flips change E's adjacency between sweeps.
void FeatureRelaxer::colour_movers(const HalfedgeMesh& mesh) {
  constexpr std::uint16_t kNoColour = 0xFFFF;
  const std::size_t n = vertices_.size();
  colour_.assign(n, kNoColour);
  std::size_t classes = 0;
  for (std::size_t k = 0; k < n; ++k) {
    used_.clear();
    mesh.for_each_outgoing(vertices_[k].vertex, [&](Index h) {
      const Index u = mesh.to_vertex(h);
      if (u < slot_.size() && slot_[u] != kNone && colour_[slot_[u]] != kNoColour)
        used_.push_back(colour_[slot_[u]]);
    });
    std::sort(used_.begin(), used_.end());
    std::uint16_t c = 0;
    for (std::uint16_t x : used_) {
      if (x == c)
        ++c;
      else if (x > c)
        break;
    }
    colour_[k] = c;
    classes = std::max<std::size_t>(classes, std::size_t{c} + 1);
  }
  class_start_.assign(classes + 1, 0);
  for (std::uint16_t c : colour_) ++class_start_[std::size_t{c} + 1];
  for (std::size_t k = 0; k < classes; ++k) class_start_[k + 1] += class_start_[k];
  order_.resize(n);
  std::vector<std::size_t> fill(class_start_.begin(), class_start_.end() - 1);
  for (std::size_t k = 0; k < n; ++k) order_[fill[colour_[k]]++] = k;
}

void FeatureRelaxer::step(EvolvingMesh& e, const FeatureStepOptions& options, std::vector<Index>& moved,
                          WorkerPool* pool) {
  constexpr std::size_t kChunk = 16;
  if (!colours_valid_) {
    colour_movers(e.mesh);
    colours_valid_ = true;
  }
  const std::size_t threads = pool ? static_cast<std::size_t>(pool->size()) : 1;
  if (scratch_.size() < threads) scratch_.resize(threads);
  moved_flag_.assign(vertices_.size(), 0);
  for (std::size_t k = 0; k + 1 < class_start_.size(); ++k) {
    const std::size_t first = class_start_[k];
    const std::size_t count = class_start_[k + 1] - first;
    auto run_chunk = [&](std::size_t c, int thread) {
      Scratch& w = scratch_[static_cast<std::size_t>(thread)];
      const std::size_t end = std::min(count, (c + 1) * kChunk);
      for (std::size_t i = c * kChunk; i < end; ++i) {
        const std::size_t slot = order_[first + i];
        Move move;
        move.slot = slot;
        if (step_one(e, options, vertices_[slot], w, move)) w.moves.push_back(move);
      }
      // Stored together at the chunk's end (no mover of a class reads another of it): stores
      // between the steps, into cache lines that another thread has read, would stall them.
      for (const Move& move : w.moves) {
        Mover& mv = vertices_[move.slot];
        mv.s = move.s;
        e.refs[mv.vertex] = move.ref;
        e.positions[mv.vertex] = move.position;
        moved_flag_[move.slot] = 1;
      }
      w.moves.clear();
    };
    const std::size_t chunks = (count + kChunk - 1) / kChunk;
    if (pool) {
      pool->run(chunks, run_chunk);
    } else {
      for (std::size_t c = 0; c < chunks; ++c) run_chunk(c, 0);
    }
  }
  for (std::size_t i = 0; i < order_.size(); ++i)
    if (moved_flag_[order_[i]]) moved.push_back(vertices_[order_[i]].vertex);
}

}  // namespace isoremesh::relaxation
