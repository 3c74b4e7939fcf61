// Two-sided Hausdorff, mean and RMS surface distance in the manner of Metro [Cignoni, Rocchini,
// Scopigno 98] (§12): each side is sampled on its vertices, its edges and its faces ("similar
// triangles" subdivision, samples distributed by area) and each sample's exact distance to the
// other surface comes from a BVH. Work is split into fixed chunks reduced in chunk order, so the
// result does not depend on the number of threads.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "isoremesh/metrics.h"
#include "mesh/rng.h"
#include "metrics/edge_table.h"

namespace isoremesh {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Metro samples edges with a tenth of the face budget (its N_SAMPLES_EDGE_TO_FACE_RATIO).
constexpr double kEdgeToFaceRatio = 0.1;
constexpr std::size_t kSamplesPerChunk = 4096;

// A face or edge is usable if its indices are in range and its corners are finite.
struct SamplingPlan {
  std::vector<Index> vertices;                 // referenced by a usable face, finite
  std::vector<std::pair<Index, Index>> edges;  // distinct edges of usable faces
  std::vector<std::uint32_t> edge_samples;     // interior samples per edge
  std::vector<Index> faces;                    // usable faces
  std::vector<std::uint32_t> face_samples;     // samples per face: k^2, or 0/1 if small
  std::vector<std::uint32_t> face_division;    // k for the similar-triangles subdivision, 0 = random point
  std::vector<double> face_weight;             // area represented by each of the face's samples
  std::size_t total = 0;
};

std::uint64_t element_seed(std::uint64_t seed, std::uint64_t kind, std::uint64_t index) {
  return seed ^ (kind * 0xd1b54a32d192ed03ULL) ^ ((index + 1) * 0x9e3779b97f4a7c15ULL);
}

bool usable_face(const TriangleMesh& mesh, const Triangle& t) {
  const std::size_t nv = mesh.positions.size();
  if (metrics::classify_face(t, nv) == metrics::FaceKind::kInvalidIndex) return false;
  return is_finite(mesh.positions[t[0]]) && is_finite(mesh.positions[t[1]]) &&
         is_finite(mesh.positions[t[2]]);
}

std::size_t count_usable_faces(const TriangleMesh& mesh) {
  return static_cast<std::size_t>(std::count_if(mesh.faces.begin(), mesh.faces.end(),
                                                [&](const Triangle& t) { return usable_face(mesh, t); }));
}

double face_area(const TriangleMesh& mesh, const Triangle& t) {
  const Vec3& a = mesh.positions[t[0]];
  return 0.5 * norm(cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a));
}

SamplingPlan plan_samples(const TriangleMesh& mesh, double face_budget, std::uint64_t seed) {
  SamplingPlan plan;
  const std::size_t nv = mesh.positions.size();
  std::vector<char> referenced(nv, 0);
  double total_area = 0.0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Triangle& t = mesh.faces[f];
    if (!usable_face(mesh, t)) continue;
    plan.faces.push_back(static_cast<Index>(f));
    for (const Index v : t) referenced[v] = 1;
    total_area += face_area(mesh, t);
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (referenced[v]) plan.vertices.push_back(static_cast<Index>(v));
  plan.total = plan.vertices.size();

  // Faces: n_f = budget * area / total area. A face worth at least one sample is divided into k^2
  // similar triangles (k = round(sqrt(n_f))) whose barycentres are the samples; a smaller face
  // gets one random sample with probability n_f, so that the expected density is uniform.
  const double per_area = total_area > 0.0 ? face_budget / total_area : 0.0;
  plan.face_samples.resize(plan.faces.size());
  plan.face_division.resize(plan.faces.size());
  plan.face_weight.resize(plan.faces.size());
  for (std::size_t i = 0; i < plan.faces.size(); ++i) {
    const Index f = plan.faces[i];
    const double area = face_area(mesh, mesh.faces[f]);
    const double expected = area * per_area;
    if (expected >= 1.0) {
      const auto k = static_cast<std::uint32_t>(std::min(std::lround(std::sqrt(expected)), 65535L));
      plan.face_division[i] = k;
      plan.face_samples[i] = k * k;
      plan.face_weight[i] = area / (k * k);
    } else if (expected > 0.0) {
      Rng rng(element_seed(seed, 1, f));
      plan.face_samples[i] = rng.uniform() < expected ? 1 : 0;
      plan.face_weight[i] = area / expected;
    }
    plan.total += plan.face_samples[i];
  }

  // Edges: a tenth of the face budget by length, evenly spaced inside each edge (the ends are
  // vertex samples already); the fractional part is rounded at random.
  std::vector<metrics::EdgeIncidence> table = metrics::sorted_edge_incidences(mesh);
  double total_length = 0.0;
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (i > 0 && table[i].key == table[i - 1].key) continue;
    if (!usable_face(mesh, mesh.faces[table[i].face])) continue;
    const Index a = table[i].low();
    const Index b = table[i].high();
    plan.edges.emplace_back(a, b);
    total_length += distance(mesh.positions[a], mesh.positions[b]);
  }
  const double per_length = total_length > 0.0 ? kEdgeToFaceRatio * face_budget / total_length : 0.0;
  plan.edge_samples.resize(plan.edges.size());
  for (std::size_t i = 0; i < plan.edges.size(); ++i) {
    const double expected =
        per_length * distance(mesh.positions[plan.edges[i].first], mesh.positions[plan.edges[i].second]);
    double whole = std::floor(expected);
    Rng rng(element_seed(seed, 2, i));
    if (rng.uniform() < expected - whole) whole += 1.0;
    plan.edge_samples[i] = static_cast<std::uint32_t>(whole);
    plan.total += plan.edge_samples[i];
  }
  return plan;
}

// Partial results of one chunk; the mean and RMS use only the area-weighted face samples.
struct Partial {
  double max = 0.0;
  double weighted_sum = 0.0;
  double weighted_sum_sq = 0.0;
  double weight = 0.0;
};

// A chunk is a range of one kind of element: vertices, edges or faces.
struct Chunk {
  int kind;  // 0 vertices, 1 edges, 2 faces
  std::size_t begin, end;
};

std::vector<Chunk> make_chunks(const SamplingPlan& plan) {
  std::vector<Chunk> chunks;
  for (std::size_t b = 0; b < plan.vertices.size(); b += kSamplesPerChunk)
    chunks.push_back({0, b, std::min(b + kSamplesPerChunk, plan.vertices.size())});
  auto by_samples = [&](int kind, const std::vector<std::uint32_t>& samples) {
    std::size_t begin = 0;
    std::size_t acc = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      acc += samples[i] + 1;  // + 1: every element costs some work even without samples
      if (acc >= kSamplesPerChunk) {
        chunks.push_back({kind, begin, i + 1});
        begin = i + 1;
        acc = 0;
      }
    }
    if (begin < samples.size()) chunks.push_back({kind, begin, samples.size()});
  };
  by_samples(1, plan.edge_samples);
  by_samples(2, plan.face_samples);
  return chunks;
}

// Distances from the samples of `mesh` (planned in `plan`) to the surface in `target`.
struct OneSided {
  double max = 0.0;
  double mean = 0.0;
  double rms = 0.0;
};

OneSided one_sided(const TriangleMesh& mesh, const SamplingPlan& plan, const TriangleBvh& target,
                   std::uint64_t seed) {
  const std::vector<Chunk> chunks = make_chunks(plan);
  std::vector<Partial> partials(chunks.size());
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, chunks.size()), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
          const Chunk& chunk = chunks[c];
          Partial part;
          Index hint = kInvalidIndex;  // coherent samples: the last hit bounds the next query
          auto measure = [&](const Vec3& p) {
            const TriangleBvh::Hit hit = target.closest(p, hint);
            hint = hit.face;
            part.max = std::max(part.max, hit.distance);
            return hit.distance;
          };
          if (chunk.kind == 0) {
            for (std::size_t i = chunk.begin; i < chunk.end; ++i) measure(mesh.positions[plan.vertices[i]]);
          } else if (chunk.kind == 1) {
            for (std::size_t i = chunk.begin; i < chunk.end; ++i) {
              const Vec3& a = mesh.positions[plan.edges[i].first];
              const Vec3& b = mesh.positions[plan.edges[i].second];
              const std::uint32_t n = plan.edge_samples[i];
              for (std::uint32_t s = 1; s <= n; ++s)
                measure(a + (static_cast<double>(s) / (n + 1)) * (b - a));
            }
          } else {
            for (std::size_t i = chunk.begin; i < chunk.end; ++i) {
              if (plan.face_samples[i] == 0) continue;
              const Index f = plan.faces[i];
              const Triangle& t = mesh.faces[f];
              const Vec3& a = mesh.positions[t[0]];
              const Vec3 ab = mesh.positions[t[1]] - a;
              const Vec3 ac = mesh.positions[t[2]] - a;
              const double w = plan.face_weight[i];
              auto measure_face = [&](double u, double v) {
                const double d = measure(a + u * ab + v * ac);
                part.weighted_sum += w * d;
                part.weighted_sum_sq += w * d * d;
                part.weight += w;
              };
              const std::uint32_t k = plan.face_division[i];
              if (k == 0) {  // one uniformly random point; the first draw decided that there is one
                Rng rng(element_seed(seed, 1, f));
                (void)rng.uniform();
                double u = rng.uniform();
                double v = rng.uniform();
                if (u + v > 1.0) {
                  u = 1.0 - u;
                  v = 1.0 - v;
                }
                measure_face(u, v);
                continue;
              }
              // Barycentres of the k^2 similar sub-triangles: upright (i + j <= k - 1) and inverted
              // (i + j <= k - 2) cells of the k-lattice.
              const double inv = 1.0 / (3.0 * k);
              for (std::uint32_t ii = 0; ii < k; ++ii)
                for (std::uint32_t jj = 0; ii + jj < k; ++jj) {
                  measure_face((3.0 * ii + 1.0) * inv, (3.0 * jj + 1.0) * inv);
                  if (ii + jj + 2 <= k) measure_face((3.0 * ii + 2.0) * inv, (3.0 * jj + 2.0) * inv);
                }
            }
          }
          partials[c] = part;
        }
      });
  Partial total;
  for (const Partial& p : partials) {
    total.max = std::max(total.max, p.max);
    total.weighted_sum += p.weighted_sum;
    total.weighted_sum_sq += p.weighted_sum_sq;
    total.weight += p.weight;
  }
  OneSided result;
  result.max = total.max;
  if (total.weight > 0.0) {
    result.mean = total.weighted_sum / total.weight;
    result.rms = std::sqrt(total.weighted_sum_sq / total.weight);
  }
  return result;
}

struct Bounds {
  Vec3 lo{kInf, kInf, kInf};
  Vec3 hi{-kInf, -kInf, -kInf};
  bool empty = true;

  void extend(const Vec3& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    empty = false;
  }
  [[nodiscard]] Vec3 extent() const { return empty ? Vec3{} : hi - lo; }
};

Bounds bounds_of(const TriangleMesh& mesh, const SamplingPlan& plan) {
  Bounds b;
  for (const Index v : plan.vertices) b.extend(mesh.positions[v]);
  return b;
}

}  // namespace

DistanceStats surface_distance(const TriangleMesh& mesh, const TriangleMesh& reference,
                               const DistanceOptions& options) {
  DistanceStats stats;
  const int threads = options.threads > 0 ? options.threads : tbb::task_arena::automatic;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    const std::size_t faces = std::max(count_usable_faces(mesh), count_usable_faces(reference));
    const double budget = std::max(0.0, options.samples_per_face_factor) * static_cast<double>(faces);

    SamplingPlan mesh_plan;
    SamplingPlan reference_plan;
    std::unique_ptr<TriangleBvh> mesh_bvh;
    std::unique_ptr<TriangleBvh> reference_bvh;
    tbb::parallel_invoke([&] { mesh_plan = plan_samples(mesh, budget, options.seed); },
                         [&] { reference_plan = plan_samples(reference, budget, options.seed + 1); },
                         [&] { mesh_bvh = std::make_unique<TriangleBvh>(mesh, threads); },
                         [&] { reference_bvh = std::make_unique<TriangleBvh>(reference, threads); });
    stats.forward_samples = mesh_plan.total;
    stats.backward_samples = reference_plan.total;

    const Bounds ref_box = bounds_of(reference, reference_plan);
    stats.diagonal = norm(ref_box.extent());
    Bounds union_box = bounds_of(mesh, mesh_plan);
    if (!ref_box.empty) {
      union_box.extend(ref_box.lo);
      union_box.extend(ref_box.hi);
    }
    // Metro enlarges the union box by 2% of its diagonal on every side.
    const double union_diagonal = norm(union_box.extent());
    const double margin = 0.02 * union_diagonal;
    stats.metro_diagonal =
        union_box.empty ? 0.0 : norm(union_box.extent() + Vec3{2 * margin, 2 * margin, 2 * margin});

    if (mesh_bvh->empty() != reference_bvh->empty()) {
      stats.hausdorff = stats.forward_max = stats.backward_max = kInf;
      stats.mean = stats.rms = stats.forward_mean = stats.backward_mean = stats.forward_rms =
          stats.backward_rms = kInf;
    } else if (!mesh_bvh->empty()) {
      OneSided forward;
      OneSided backward;
      // Sequential sides, each parallel inside, keep the chunk layout independent of threads.
      forward = one_sided(mesh, mesh_plan, *reference_bvh, options.seed);
      backward = one_sided(reference, reference_plan, *mesh_bvh, options.seed + 1);
      stats.forward_max = forward.max;
      stats.backward_max = backward.max;
      stats.hausdorff = std::max(forward.max, backward.max);
      stats.forward_mean = forward.mean;
      stats.backward_mean = backward.mean;
      stats.forward_rms = forward.rms;
      stats.backward_rms = backward.rms;
      stats.mean = 0.5 * (forward.mean + backward.mean);
      stats.rms = std::sqrt(0.5 * (forward.rms * forward.rms + backward.rms * backward.rms));
    }
  });
  stats.relative_hausdorff = stats.diagonal > 0.0 ? stats.hausdorff / stats.diagonal : kNaN;
  stats.metro_relative_hausdorff = stats.metro_diagonal > 0.0 ? stats.hausdorff / stats.metro_diagonal : kNaN;
  return stats;
}

}  // namespace isoremesh
