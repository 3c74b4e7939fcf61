// The density field (paper §3.1, ALGORITHM.md §3): discrete Gauss–Bonnet on closed and open
// meshes, sphere and plane curvature, the clamp/floor/contrast map (range, scale independence,
// monotonicity), Laplacian gradation (range, fixed point, decay of a spike), user values and the
// density file, and the field surviving pre-processing's reordering.
#include "preprocess/density.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "isoremesh/density.h"
#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"

namespace isoremesh {
namespace {

constexpr double kPi = std::numbers::pi;

long long euler_characteristic(const TriangleMesh& m) {
  std::vector<std::pair<Index, Index>> edges;
  for (const Triangle& t : m.faces)
    for (int i = 0; i < 3; ++i) {
      const Index a = t[static_cast<std::size_t>(i)], b = t[static_cast<std::size_t>((i + 1) % 3)];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  const auto e = std::unique(edges.begin(), edges.end()) - edges.begin();
  return static_cast<long long>(m.num_vertices()) - e + static_cast<long long>(m.num_faces());
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Curvature, DiscreteGaussBonnetOnClosedAndOpenMeshes) {
  const std::vector<std::pair<const char*, TriangleMesh>> meshes = {
      {"icosphere", shapes::icosphere(3, 2.5)},
      {"torus", shapes::uv_torus(1.0, 0.3, 40, 20)},
      {"genus 2", shapes::genus_surface(2, 24)},
      {"cube", shapes::cube(4)},
      {"open cylinder", shapes::open_cylinder(1.0, 2.0, 24, 6)},
      {"plane with hole", shapes::plane_with_hole(1.0, 0.25, 16)},
      {"disk with 3 holes", shapes::disk_with_holes(3, 12)},
  };
  for (const auto& [name, mesh] : meshes) {
    const ReferenceMesh R = ReferenceMesh::build(mesh);
    const VertexCurvature k = compute_curvature(R);
    // Interior defects 2π − Σθ plus boundary turns π − Σθ sum to 2πχ (Gauss–Bonnet with the
    // geodesic curvature of the boundary).
    EXPECT_NEAR(total_angle_defect(k), 2.0 * kPi * static_cast<double>(euler_characteristic(mesh)), 1e-10)
        << name;
    // And K·area is that defect, vertex by vertex.
    double integrated = 0.0;
    for (Index v = 0; v < R.num_vertices(); ++v) integrated += k.gaussian[v] * k.area[v];
    EXPECT_NEAR(integrated, total_angle_defect(k), 1e-10) << name;
  }
}

TEST(Curvature, SphereHasKOneOverRSquaredAndHOneOverR) {
  for (double r : {0.01, 1.0, 30.0}) {
    const ReferenceMesh R = ReferenceMesh::build(shapes::icosphere(4, r));
    const VertexCurvature k = compute_curvature(R);
    std::vector<double> error_k, error_h;
    double mean_k = 0.0, mean_h = 0.0;
    for (Index v = 0; v < R.num_vertices(); ++v) {
      ASSERT_EQ(k.boundary[v], 0);
      error_k.push_back(std::abs(k.gaussian[v] * r * r - 1.0));
      error_h.push_back(std::abs(k.mean[v] * r - 1.0));
      mean_k += k.gaussian[v] * r * r / R.num_vertices();
      mean_h += k.mean[v] * r / R.num_vertices();
    }
    EXPECT_NEAR(mean_k, 1.0, 0.01) << r;
    EXPECT_NEAR(mean_h, 1.0, 0.01) << r;
    // The projected icosahedron is not quite regular: most vertices within a few percent, the
    // worst (where the subdivision's triangles are most distorted) within 20%.
    EXPECT_LT(quantile(error_k, 0.9), 0.04) << r;
    EXPECT_LT(quantile(error_h, 0.9), 0.04) << r;
    EXPECT_LT(quantile(error_k, 1.0), 0.2) << r;
    EXPECT_LT(quantile(error_h, 1.0), 0.2) << r;
  }
}

TEST(Curvature, CylinderHasNoGaussianCurvatureAndHOneOverTwoR) {
  const double r = 1.5;
  const ReferenceMesh R = ReferenceMesh::build(shapes::open_cylinder(r, 3.0, 96, 40));
  const VertexCurvature k = compute_curvature(R);
  std::size_t interior = 0;
  for (Index v = 0; v < R.num_vertices(); ++v) {
    if (k.boundary[v]) continue;
    ++interior;
    EXPECT_NEAR(k.gaussian[v], 0.0, 1e-9);
    EXPECT_NEAR(k.mean[v] * 2.0 * r, 1.0, 0.02);
  }
  EXPECT_GT(interior, 0u);
}

TEST(Curvature, PlaneIsFlat) {
  const ReferenceMesh R = ReferenceMesh::build(shapes::plane_with_hole(2.0, 0.4, 20));
  const VertexCurvature k = compute_curvature(R);
  for (Index v = 0; v < R.num_vertices(); ++v) {
    if (k.boundary[v]) continue;
    EXPECT_NEAR(k.gaussian[v], 0.0, 1e-9);
    EXPECT_EQ(k.mean[v], 0.0);
  }
  // The curvature density of a plane is uniform: its boundary turns are not curvature.
  DensityOptions options;
  options.mode = DensityMode::curvature;
  for (double d : density_field(R, options, "plane")) EXPECT_EQ(d, 1.0);
}

TEST(DensityMap, RangeFloorContrastAndPercentile) {
  std::vector<double> c;
  for (int i = 0; i < 1000; ++i) c.push_back(i < 100 ? 0.0 : std::pow(static_cast<double>(i), 1.5));
  for (double floor : {0.05, 0.3, 1.0}) {
    for (double contrast : {0.5, 1.0, 3.0}) {
      const std::vector<double> d = curvature_to_density(c, 0.95, floor, contrast);
      std::size_t at_peak = 0;
      for (std::size_t i = 0; i < c.size(); ++i) {
        EXPECT_GE(d[i], floor);
        EXPECT_LE(d[i], 1.0);
        if (i > 0) {
          EXPECT_GE(d[i], d[i - 1]);  // monotone in c
        }
        if (c[i] == 0.0) {
          EXPECT_EQ(d[i], floor);  // flat regions keep the floor
        }
        at_peak += d[i] == 1.0 ? 1 : 0;
      }
      // Everything at or above the 95th percentile of the 900 curved values is clamped to the
      // peak (the 100 flat ones do not count).
      EXPECT_GE(at_peak, 45u);
      if (floor < 1.0) {
        EXPECT_LE(at_peak, 47u);
      }
    }
  }
  // Stronger contrast lowers every value below the clamp.
  const std::vector<double> soft = curvature_to_density(c, 0.95, 0.1, 1.0);
  const std::vector<double> hard = curvature_to_density(c, 0.95, 0.1, 2.0);
  for (std::size_t i = 100; i < 940; ++i) EXPECT_LT(hard[i], soft[i]);
  // Scale independence: c of a model k times larger is c/k².
  std::vector<double> scaled = c;
  for (double& x : scaled) x *= 1e-6;
  const std::vector<double> again = curvature_to_density(scaled, 0.95, 0.1, 2.0);
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_NEAR(again[i], hard[i], 1e-12);
  // All flat: uniform.
  for (double d : curvature_to_density(std::vector<double>(10, 0.0), 0.95, 0.1, 2.0)) EXPECT_EQ(d, 1.0);
}

TEST(Quantile, NearestRank) {
  const std::vector<double> v{5, 1, 4, 2, 3};
  EXPECT_EQ(quantile(v, 0.0), 1);
  EXPECT_EQ(quantile(v, 0.5), 3);
  EXPECT_EQ(quantile(v, 1.0), 5);
  EXPECT_EQ(quantile(v, 0.74), 4);
  EXPECT_EQ(quantile({}, 0.5), 0);
}

TEST(Smoothing, StaysInRangeKeepsConstantsAndSpreadsASpike) {
  const ReferenceMesh R = ReferenceMesh::build(shapes::icosphere(3));
  std::vector<double> constant(R.num_vertices(), 0.37);
  smooth_density(R, constant, 25, 0.5);
  for (double d : constant) EXPECT_EQ(d, 0.37);  // bitwise fixed point

  std::vector<double> spike(R.num_vertices(), 0.1);
  spike.at(7) = 1.0;
  std::vector<double> previous = spike;
  double previous_peak = 1.0;
  for (int k = 1; k <= 20; ++k) {
    smooth_density(R, spike, 1, 0.5);
    double peak = 0.0;
    for (Index v = 0; v < R.num_vertices(); ++v) {
      EXPECT_GE(spike[v], 0.1);
      EXPECT_LE(spike[v], 1.0);
      peak = std::max(peak, spike[v]);
    }
    EXPECT_LT(peak, previous_peak);  // the spike decays ...
    previous_peak = peak;
  }
  std::size_t raised = 0;
  for (double d : spike) raised += d > 0.1 ? 1 : 0;
  EXPECT_GT(raised, 50u);  // ... and spreads over its neighbourhood

  // Random values never leave their range.
  std::vector<double> noisy(R.num_vertices());
  for (Index v = 0; v < R.num_vertices(); ++v) noisy[v] = 0.2 + 0.8 * std::abs(std::sin(12.9898 * v));
  const double lo = *std::min_element(noisy.begin(), noisy.end());
  const double hi = *std::max_element(noisy.begin(), noisy.end());
  smooth_density(R, noisy, 40, 0.5);
  for (double d : noisy) {
    EXPECT_GE(d, lo);
    EXPECT_LE(d, hi);
  }
}

TEST(CurvatureDensity, ConcentratesOnCurvedPartsAndIgnoresScale) {
  // A cylinder with a small sphere's worth of curvature at its caps: the flat-ish side gets less.
  const TriangleMesh capped = shapes::capped_cylinder(1.0, 4.0, 48, 24);
  DensityOptions options;
  options.mode = DensityMode::curvature;
  const std::vector<double> d = compute_density(capped, options, "capped");
  TriangleMesh big = capped;
  for (Vec3& p : big.positions) p = 1000.0 * p;
  const std::vector<double> d_big = compute_density(big, options, "big");
  ASSERT_EQ(d.size(), d_big.size());
  for (std::size_t v = 0; v < d.size(); ++v) EXPECT_NEAR(d[v], d_big[v], 1e-9);
  // The rims (90° creases) are the most curved; the middle of the side is far from them.
  double rim = 0.0, middle = 1.0;
  for (std::size_t v = 0; v < d.size(); ++v) {
    const Vec3& p = capped.positions[v];
    const double radial = std::hypot(p.x, p.y);
    if (std::abs(std::abs(p.z) - 2.0) < 1e-9 && std::abs(radial - 1.0) < 1e-9) rim = std::max(rim, d[v]);
    if (std::abs(p.z) < 0.3 && std::abs(radial - 1.0) < 1e-9) middle = std::min(middle, d[v]);
    EXPECT_GE(d[v], options.floor);
    EXPECT_LE(d[v], 1.0);
  }
  EXPECT_GT(rim, 3.0 * middle);
}

TEST(UserDensity, ValidationNamesTheVertex) {
  EXPECT_NE(message_of([] {
              check_user_density({1, 2}, 3, "the density file d.txt", "m.off");
            }).find("m.off: the density file d.txt has 2 values for the 3 vertices"),
            std::string::npos);
  EXPECT_NE(message_of([] {
              check_user_density({1, -2, 3}, 3, "the values", "m.off");
            }).find("vertex 1 the density -2"),
            std::string::npos);
  EXPECT_NE(message_of([] {
              check_user_density({1, 2, 0}, 3, "the values", "m.off");
            }).find("vertex 2 the density 0"),
            std::string::npos);
  EXPECT_NE(message_of([] {
              check_user_density({std::nan(""), 2, 1}, 3, "v", "m");
            }).find("vertex 0"),
            std::string::npos);
  EXPECT_NE(message_of([] {
              check_user_density({1, INFINITY, 1}, 3, "v", "m");
            }).find("vertex 1"),
            std::string::npos);
  EXPECT_EQ(message_of([] { check_user_density({1, 2, 3}, 3, "v", "m"); }), "");
  EXPECT_THROW(check_user_density({1, -1}, 2, "v", "m"), InvalidInput);
}

TEST(UserDensity, SurvivesReorderingAndDroppedVertices) {
  const TriangleMesh sphere = shapes::icosphere(2);
  PreprocessOptions options;
  options.density.mode = DensityMode::user;
  for (std::size_t v = 0; v < sphere.num_vertices(); ++v)
    options.density.values.push_back(1.0 + static_cast<double>(v));
  const ReferenceMesh R = preprocess(sphere, options, "sphere");
  ASSERT_EQ(R.density.size(), sphere.num_vertices());
  for (Index v = 0; v < R.num_vertices(); ++v) EXPECT_EQ(R.density[v], 1.0 + R.input_vertex[v]);
  bool reordered = false;
  for (Index v = 0; v < R.num_vertices(); ++v) reordered = reordered || R.input_vertex[v] != v;
  EXPECT_TRUE(reordered);

  // compute_density: per input vertex, an unreferenced vertex keeps its own value.
  TriangleMesh with_extra;
  with_extra.positions.push_back(Vec3{9, 9, 9});
  for (const Vec3& p : sphere.positions) with_extra.positions.push_back(p);
  with_extra.faces = sphere.faces;
  for (Triangle& t : with_extra.faces)
    for (Index& v : t) ++v;
  DensityOptions user;
  user.mode = DensityMode::user;
  user.values.push_back(42.0);
  for (std::size_t v = 0; v < sphere.num_vertices(); ++v) user.values.push_back(2.0 + static_cast<double>(v));
  const std::vector<double> d = compute_density(with_extra, user, "extra");
  EXPECT_EQ(d, user.values);
  user.values[5] = -1.0;
  EXPECT_THROW(compute_density(with_extra, user, "extra"), InvalidInput);
}

TEST(DensityFile, ReadsValuesAndNamesTheBadLine) {
  const auto dir = std::filesystem::temp_directory_path() / "isoremesh_density_test";
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    const auto path = dir / name;
    std::ofstream(path) << text;
    return path;
  };
  const auto good = write("good.txt", "# header\n1.5\n  2e-3  \n\n+7 # seven\n3\r\n");
  EXPECT_EQ(read_density_file(good), (std::vector<double>{1.5, 2e-3, 7.0, 3.0}));
  const auto negative = write("negative.txt", "1\n2\n-3\n");
  EXPECT_NE(
      message_of([&] { read_density_file(negative); }).find("negative.txt:3: the density of vertex 2 is -3"),
      std::string::npos);
  EXPECT_THROW(read_density_file(negative), ParseError);
  const auto zero = write("zero.txt", "1\n0\n");
  EXPECT_NE(message_of([&] { read_density_file(zero); }).find("zero.txt:2:"), std::string::npos);
  const auto nan = write("nan.txt", "1\nnan\n");
  EXPECT_NE(message_of([&] { read_density_file(nan); }).find("nan.txt:2:"), std::string::npos);
  const auto two = write("two.txt", "1\n2 3\n");
  EXPECT_NE(
      message_of([&] { read_density_file(two); }).find("two.txt:2: expected one density value (vertex 1)"),
      std::string::npos);
  const auto word = write("word.txt", "x\n");
  EXPECT_THROW(read_density_file(word), ParseError);
  EXPECT_THROW(read_density_file(dir / "missing.txt"), IOError);
  std::filesystem::remove_all(dir);
}

TEST(DensityOptions, OutOfRangeParametersAreRejected) {
  const TriangleMesh sphere = shapes::icosphere(1);
  auto bad = [&](auto change) {
    DensityOptions o;
    o.mode = DensityMode::curvature;
    change(o);
    EXPECT_THROW(compute_density(sphere, o, "s"), InvalidOptions);
  };
  bad([](DensityOptions& o) { o.contrast = 0.0; });
  bad([](DensityOptions& o) { o.gradation = -1; });
  bad([](DensityOptions& o) { o.floor = 0.0; });
  bad([](DensityOptions& o) { o.floor = 1.5; });
  bad([](DensityOptions& o) { o.clamp_percentile = 0.0; });
  bad([](DensityOptions& o) { o.smoothing_step = 0.0; });
  bad([](DensityOptions& o) { o.gaussian_weight = o.mean_weight = 0.0; });
}

TEST(DensityStats, PercentilesAndColour) {
  std::vector<double> d;
  for (int i = 1; i <= 101; ++i) d.push_back(static_cast<double>(i));
  const DensityStats s = density_stats(d, DensityMode::user);
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 101);
  EXPECT_DOUBLE_EQ(s.mean, 51);
  EXPECT_EQ(s.p05, 6);
  EXPECT_EQ(s.p50, 51);
  EXPECT_EQ(s.p95, 96);
  EXPECT_DOUBLE_EQ(s.ratio(), 101);
  EXPECT_EQ(density_colour(1, 1, 101), (std::array<unsigned char, 3>{0, 0, 255}));
  EXPECT_EQ(density_colour(101, 1, 101), (std::array<unsigned char, 3>{255, 0, 0}));
  EXPECT_EQ(density_colour(51, 1, 101), (std::array<unsigned char, 3>{0, 255, 0}));
  EXPECT_EQ(density_colour(5, 5, 5), (std::array<unsigned char, 3>{0, 255, 0}));
}

}  // namespace
}  // namespace isoremesh
