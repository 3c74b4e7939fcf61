// Triangle sampling (paper §4.2; ALGORITHM.md §6.1 cumulative-mass form, §6.2 sorted uniforms).
#include "resample/triangle_sampling.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "isoremesh/errors.h"

namespace isoremesh {
namespace {

struct KahanSum {
  double sum = 0.0;
  double compensation = 0.0;
  void add(double x) {
    const double y = x - compensation;
    const double t = sum + y;
    compensation = (t - sum) - y;
    sum = t;
  }
};

}  // namespace

std::vector<std::uint32_t> triangle_sample_counts(const ReferenceMesh& R, const ComponentBudget& budget) {
  const Index nf = R.num_faces();
  const std::size_t k = budget.num_components();
  if (budget.component_of_face.size() != nf || budget.surface_samples.size() != k)
    throw InvalidOptions(
        "triangle_sample_counts: the component budget does not belong to this reference mesh");

  // Pass 1: the component masses D_c, summed exactly as in pass 2 so that the final M_T == D_c
  // bit for bit, and the last face of positive mass of every component.
  std::vector<KahanSum> mass(k);
  std::vector<Index> last_face(k, kInvalidIndex);
  for (Index f = 0; f < nf; ++f) {
    const double m = face_mass(R, f);
    if (!(m > 0.0)) continue;
    const Index c = budget.component_of_face[f];
    mass[c].add(m);
    last_face[c] = f;
  }
  for (std::size_t c = 0; c < k; ++c) {
    if (budget.surface_samples[c] > 0 && last_face[c] == kInvalidIndex)
      throw InvalidInput(
          fmt::format("triangle sampling: component {} has {} samples but no face of positive area", c,
                      budget.surface_samples[c]));
    if (budget.surface_samples[c] > std::size_t{0xffffffffU})
      throw InvalidOptions(fmt::format("triangle sampling: {} samples exceed the 32-bit index range",
                                       budget.surface_samples[c]));
  }

  // Pass 2: rounded cumulative counts. Kahan's running sum need not be monotone (the correction
  // can be negative), so the rounded value is clamped to be non-decreasing and the last face
  // takes exactly S_c.
  std::vector<std::uint32_t> counts(nf, 0);
  struct Running {
    KahanSum mass;
    double rounded = 0.0;  // round(S_c·M/D_c) so far
  };
  std::vector<Running> running(k);
  for (Index f = 0; f < nf; ++f) {
    const double m = face_mass(R, f);
    if (!(m > 0.0)) continue;
    const Index c = budget.component_of_face[f];
    const auto samples = static_cast<double>(budget.surface_samples[c]);
    Running& state = running[c];
    state.mass.add(m);
    double value = samples;
    if (f != last_face[c]) {
      const double fraction = std::min(1.0, state.mass.sum / mass[c].sum);
      value = std::clamp(std::floor(samples * fraction + 0.5), state.rounded, samples);
    }
    counts[f] = static_cast<std::uint32_t>(value - state.rounded);
    state.rounded = value;
  }
  return counts;
}

std::array<double, 3> uniform_barycentric(Rng& rng) {
  const double u1 = rng.uniform();
  const double u2 = rng.uniform();
  const double x1 = std::min(u1, u2);
  const double x2 = std::max(u1, u2);
  return {x1, x2 - x1, 1.0 - x2};
}

std::array<double, 3> linear_density_barycentric(Rng& rng, const std::array<double, 3>& d) {
  const double pick = rng.uniform() * (d[0] + d[1] + d[2]);
  const std::size_t k = pick < d[0] ? 0 : (pick < d[0] + d[1] ? 1 : 2);
  double u[3] = {rng.uniform(), rng.uniform(), rng.uniform()};
  if (u[0] > u[1]) std::swap(u[0], u[1]);
  if (u[1] > u[2]) std::swap(u[1], u[2]);
  if (u[0] > u[1]) std::swap(u[0], u[1]);
  std::array<double, 3> b{};
  b[k] = u[1];
  b[(k + 1) % 3] = u[2] - u[1];
  b[(k + 2) % 3] = 1.0 - u[2];
  return b;
}

}  // namespace isoremesh
