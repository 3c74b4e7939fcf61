// Robustness of the readers and of validate_mesh() on damaged files: every prefix of a small
// file in each format and encoding, and thousands of random byte mutations (seeded), must either
// parse or throw an isoremesh exception; never crash, hang, read out of bounds (run under the
// sanitizers too) or throw anything else.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "io/io_test_support.h"
#include "isoremesh/errors.h"
#include "isoremesh/io.h"
#include "isoremesh/validate.h"
#include "mesh/rng.h"

namespace isoremesh {
namespace {

using test::TempDir;

struct Sample {
  std::string name;  // with the extension that selects the reader
  std::string bytes;
};

// The octahedron with a property, written by our own writers in every format and encoding, plus
// a big-endian PLY and an OFF/OBJ with comments and polygons, which the writers do not produce.
std::vector<Sample> samples() {
  TempDir dir;
  TriangleMesh mesh = test::octahedron();
  mesh.vertex_properties["quality"] = {0.5, 1.5, 2.5, 3.5, 4.5, 5.5};
  struct Variant {
    const char* name;
    WriteOptions options;
  };
  const Variant variants[] = {{"a.ply", {}},
                              {"b.ply", {.single_precision = true}},
                              {"c.ply", {.ascii = true}},
                              {"d.obj", {}},
                              {"e.off", {}},
                              {"f.stl", {}},
                              {"g.stl", {.ascii = true}}};
  std::vector<Sample> list;
  for (const Variant& v : variants) {
    write_mesh(dir / v.name, mesh, v.options);
    list.push_back({v.name, test::read_bytes(dir / v.name)});
  }
  list.push_back({"h.off",
                  "COFF\n# comment\n5 2 0\n0 0 0 1 0 0\n1 0 0 0 1 0\n1 1 0 0 0 1\n0 1 0 1 1 1\n"
                  "0.5 2 0 0 0 0\n4 0 1 2 3 255 0 0\n3 2 4 3\n"});
  list.push_back({"i.obj",
                  "# c\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\nv 0.5 2 0\nf -2//1 "
                  "-3//1 -1//1\n"});
  std::string be =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nproperty ushort q\nelement face 1\nproperty list uchar uint vertex_index\n"
      "end_header\n";
  for (int v = 0; v < 3; ++v) {
    for (int k = 0; k < 3; ++k) {
      const double c = (v == k) ? 1.0 : 0.0;
      char raw[8];
      std::memcpy(raw, &c, 8);
      for (int b = 7; b >= 0; --b) be += raw[b];
    }
    be += '\0';
    be += static_cast<char>(v);
  }
  be += '\3';
  for (int v = 0; v < 3; ++v) be += std::string("\0\0\0", 3) + static_cast<char>(v);
  list.push_back({"j.ply", be});
  return list;
}

// Parses and validates; returns false if anything but an isoremesh::Error escaped.
bool survives(const Sample& sample, const std::string& bytes, std::string& what) {
  for (const bool triangulate : {false, true}) {
    try {
      TriangleMesh mesh = read_mesh_from_memory(bytes, format_from_path(sample.name), sample.name,
                                                {.triangulate_polygons = triangulate});
      validate_mesh(mesh, sample.name);
    } catch (const Error&) {
      // expected for most damaged files
    } catch (const std::exception& e) {
      what = e.what();
      return false;
    }
  }
  return true;
}

TEST(Fuzz, SamplesAreValidMeshes) {
  for (const Sample& sample : samples()) {
    SCOPED_TRACE(sample.name);
    TriangleMesh mesh;
    ASSERT_NO_THROW(mesh = read_mesh_from_memory(sample.bytes, format_from_path(sample.name), sample.name,
                                                 {.triangulate_polygons = true}));
    EXPECT_GE(mesh.num_faces(), 1U);
    EXPECT_NO_THROW(validate_mesh(mesh, sample.name));
  }
}

TEST(Fuzz, EveryPrefixParsesOrThrowsAnIsoremeshError) {
  for (const Sample& sample : samples()) {
    std::size_t failures = 0;
    for (std::size_t n = 0; n < sample.bytes.size(); ++n) {
      std::string what;
      if (!survives(sample, sample.bytes.substr(0, n), what)) {
        ADD_FAILURE() << sample.name << " cut at " << n << ": " << what;
        if (++failures > 3) break;
      }
    }
  }
}

TEST(Fuzz, RandomMutationsParseOrThrowAnIsoremeshError) {
  Rng rng(20240611);
  const char alphabet[] = "0123456789 \n\t-+.eE#/nafOFFplyx";
  for (const Sample& sample : samples()) {
    std::size_t failures = 0;
    for (int round = 0; round < 3000; ++round) {
      std::string bytes = sample.bytes;
      const auto edits = 1 + rng.below(4);
      for (std::uint64_t e = 0; e < edits && !bytes.empty(); ++e) {
        const auto at = static_cast<std::size_t>(rng.below(bytes.size()));
        switch (rng.below(4)) {
          case 0:
            bytes[at] = static_cast<char>(rng.below(256));
            break;  // any byte
          case 1:
            bytes[at] = alphabet[rng.below(sizeof(alphabet) - 1)];
            break;  // plausible text
          case 2:
            bytes.erase(at, 1 + rng.below(8));
            break;  // deletion
          default:
            bytes.insert(at, std::string(1 + rng.below(3), alphabet[rng.below(10)]));  // more digits
        }
      }
      std::string what;
      if (!survives(sample, bytes, what)) {
        ADD_FAILURE() << sample.name << " mutation round " << round << ": " << what;
        if (++failures > 3) break;
      }
    }
  }
}

}  // namespace
}  // namespace isoremesh
