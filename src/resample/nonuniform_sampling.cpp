// Non-uniform triangle sampling by inversion (paper §4.2; ALGORITHM.md §6.3 [D]): marginal of b1
// by safeguarded Newton on the cubic tail G(U) = Z·xi (the closed-form cubic of [A] loses its root
// to cancellation when the cubic coefficient is small), conditional of b2 by the stable root.
#include "resample/nonuniform_sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "resample/triangle_sampling.h"

namespace isoremesh {

namespace {

// U in [0,1] with G(U) = target, G(U) = d1 U²/2 + (s − d1) U³/3 increasing on [0,1].
double solve_marginal(double d1, double s, double target) {
  const double a = 0.5 * d1;
  const double b = (s - d1) / 3.0;
  auto G = [&](double u) { return u * u * (a + b * u); };
  const double z = G(1.0);
  if (!(target > 0.0)) return 0.0;
  if (!(target < z)) return 1.0;
  double lo = 0.0, hi = 1.0;
  // Exact for s = d1; for other ratios within a few Newton steps.
  double u = std::sqrt(target / z);
  for (int it = 0; it < 100; ++it) {
    const double g = G(u) - target;
    if (g == 0.0) return u;
    if (g < 0.0)
      lo = u;
    else
      hi = u;
    const double slope = u * (d1 * (1.0 - u) + s * u);
    double next = slope > 0.0 ? u - g / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    if (next == u || hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * hi) return next;
    u = next;
  }
  return u;
}

}  // namespace

Barycentric invert_linear_density(double xi1, double xi2, const std::array<double, 3>& d) {
  const double d1 = d[0], d2 = d[1], d3 = d[2];
  const double s = 0.5 * (d2 + d3);
  const double z = (d1 + d2 + d3) / 6.0;
  const double U = solve_marginal(d1, s, z * std::clamp(xi1, 0.0, 1.0));
  const double b1 = 1.0 - U;
  const double u = 1.0 - b1;  // the width of the conditional range as the sum will see it
  const double c0 = d1 * b1 + d3 * u;
  const double c1 = d2 - d3;
  const double m = u * (c0 + 0.5 * c1 * u);
  const double xm = std::clamp(xi2, 0.0, 1.0) * m;
  // √(c0² + 2 c1 xi2 M) is the density at y, so it is >= 0; max() guards round-off only.
  const double root = std::sqrt(std::max(0.0, c0 * c0 + 2.0 * c1 * xm));
  const double denominator = c0 + root;
  const double y = denominator > 0.0 ? std::clamp(2.0 * xm / denominator, 0.0, u) : 0.0;
  return {b1, y, u - y};
}

Barycentric inversion_barycentric(Rng& rng, const std::array<double, 3>& d) {
  const double xi1 = rng.uniform();
  const double xi2 = rng.uniform();
  return invert_linear_density(xi1, xi2, d);
}

BarycentricSampler density_sampler(const ReferenceMesh& R, NonuniformMethod method) {
  return [&R, method](Index f, Rng& rng) -> Barycentric {
    const Triangle& t = R.faces[f];
    const std::array<double, 3> d{R.density[t[0]], R.density[t[1]], R.density[t[2]]};
    if (d[0] == d[1] && d[1] == d[2]) return uniform_barycentric(rng);
    return method == NonuniformMethod::inversion ? inversion_barycentric(rng, d)
                                                 : linear_density_barycentric(rng, d);
  };
}

}  // namespace isoremesh
