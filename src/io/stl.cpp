// STL reader and writer (stereolithography): binary (80-byte header, uint32 count, 50 bytes per
// facet) and ASCII ("solid ... facet normal ... outer loop vertex ... endloop endfacet ...").
// STL stores each facet's corners separately; corners at exactly the same position (same bits,
// -0 taken as +0) are welded into one vertex so that the surface is connected. Nothing else is
// merged or dropped.
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

#include "io/formats.h"
#include "io/text_scanner.h"
#include "isoremesh/errors.h"

namespace isoremesh::io {
namespace {

// Open-addressing hash set of vertex indices keyed by the bit pattern of their position.
class PositionWelder {
 public:
  explicit PositionWelder(std::vector<Vec3>& positions, std::size_t expected) : positions_(positions) {
    std::size_t capacity = 1024;
    while (capacity < 2 * expected) capacity *= 2;
    slots_.assign(capacity, kInvalidIndex);
    mask_ = capacity - 1;
  }

  Index insert(Vec3 p) {
    // Adding +0.0 turns -0.0 into +0.0: the two are the same position.
    p.x += 0.0;
    p.y += 0.0;
    p.z += 0.0;
    const Bits key = bits(p);
    std::size_t slot = hash(key) & mask_;
    while (true) {
      const Index v = slots_[slot];
      if (v == kInvalidIndex) break;
      if (bits(positions_[v]) == key) return v;
      slot = (slot + 1) & mask_;
    }
    if (positions_.size() >= kMaxVertices) throw ParseError("too many vertices");
    const auto v = static_cast<Index>(positions_.size());
    positions_.push_back(p);
    slots_[slot] = v;
    if (2 * positions_.size() > slots_.size()) grow();
    return v;
  }

 private:
  struct Bits {
    std::uint64_t x, y, z;
    bool operator==(const Bits&) const = default;
  };
  static Bits bits(const Vec3& p) {
    return {std::bit_cast<std::uint64_t>(p.x), std::bit_cast<std::uint64_t>(p.y),
            std::bit_cast<std::uint64_t>(p.z)};
  }
  static std::size_t hash(const Bits& b) {
    std::uint64_t h = b.x * 0x9e3779b97f4a7c15ULL;
    h ^= (b.y + (h << 6) + (h >> 2)) * 0xbf58476d1ce4e5b9ULL;
    h ^= (b.z + (h << 6) + (h >> 2)) * 0x94d049bb133111ebULL;
    return static_cast<std::size_t>(h ^ (h >> 32));
  }
  // Load factor stays at most 1/2, so probe sequences stay short.
  void grow() {
    std::vector<Index> old(2 * slots_.size(), kInvalidIndex);
    old.swap(slots_);
    mask_ = slots_.size() - 1;
    for (const Index v : old) {
      if (v == kInvalidIndex) continue;
      std::size_t slot = hash(bits(positions_[v])) & mask_;
      while (slots_[slot] != kInvalidIndex) slot = (slot + 1) & mask_;
      slots_[slot] = v;
    }
  }

  std::vector<Vec3>& positions_;
  std::vector<Index> slots_;
  std::size_t mask_ = 0;
};

float load_float_le(const char* p) {
  std::uint32_t bits;
  std::memcpy(&bits, p, 4);
  if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap32(bits);
  return std::bit_cast<float>(bits);
}

std::uint32_t load_u32_le(const char* p) {
  std::uint32_t value;
  std::memcpy(&value, p, 4);
  if constexpr (std::endian::native == std::endian::big) value = __builtin_bswap32(value);
  return value;
}

TriangleMesh read_binary_stl(std::string_view data, std::string_view name) {
  const std::uint64_t count = load_u32_le(data.data() + 80);
  if (84 + 50 * count > data.size()) {
    throw ParseError(
        fmt::format("{}: binary STL header claims {} facets ({} bytes), but the file has {} bytes "
                    "(truncated, or not an STL file)",
                    name, count, 84 + 50 * count, data.size()));
  }
  TriangleMesh mesh;
  mesh.faces.reserve(count);
  // A closed surface has about half as many vertices as facets.
  mesh.positions.reserve(count / 2 + 3);
  PositionWelder welder(mesh.positions, count / 2 + 3);
  const char* p = data.data() + 84;
  for (std::uint64_t f = 0; f < count; ++f, p += 50) {
    Triangle t;
    for (int k = 0; k < 3; ++k) {
      const char* q = p + 12 + 12 * k;  // after the facet normal
      t[static_cast<std::size_t>(k)] =
          welder.insert({static_cast<double>(load_float_le(q)), static_cast<double>(load_float_le(q + 4)),
                         static_cast<double>(load_float_le(q + 8))});
    }
    mesh.faces.push_back(t);
  }
  return mesh;
}

TriangleMesh read_ascii_stl(std::string_view data, std::string_view name, const ReadOptions& options) {
  TextScanner s(data, name);
  TriangleMesh mesh;
  PositionWelder welder(mesh.positions, data.size() / 512);
  mesh.faces.reserve(data.size() / 256);
  std::vector<Index> corners;
  std::size_t facet = 0;
  const auto expect = [&](std::string_view word) {
    s.skip_space_and_comments('\0');
    const std::string_view t = s.token();
    if (!iequals(t, word)) s.fail(fmt::format("facet {}: expected '{}', found '{}'", facet, word, t));
  };
  bool in_solid = false;
  while (true) {
    s.skip_space_and_comments('\0');
    if (s.at_end()) break;
    const std::string_view keyword = s.token();
    if (iequals(keyword, "solid")) {
      if (in_solid) s.fail("'solid' inside a solid");
      in_solid = true;
      s.next_line();  // the solid's name
    } else if (iequals(keyword, "endsolid")) {
      if (!in_solid) s.fail("'endsolid' without 'solid'");
      in_solid = false;
      s.next_line();
    } else if (iequals(keyword, "facet")) {
      if (!in_solid) s.fail("'facet' outside a solid");
      // The stored normal is not kept: it is often inaccurate and follows from the vertices.
      expect("normal");
      Vec3 normal;
      if (!s.read_double(normal.x) || !s.read_double(normal.y) || !s.read_double(normal.z)) {
        s.fail(fmt::format("facet {}: expected 3 normal coordinates, found '{}'", facet, s.excerpt()));
      }
      expect("outer");
      expect("loop");
      corners.clear();
      while (true) {
        s.skip_space_and_comments('\0');
        const std::string_view t = s.token();
        if (iequals(t, "endloop")) break;
        if (!iequals(t, "vertex"))
          s.fail(fmt::format("facet {}: expected 'vertex' or 'endloop', found '{}'", facet, t));
        Vec3 p;
        if (!s.read_double(p.x) || !s.read_double(p.y) || !s.read_double(p.z)) {
          s.fail(fmt::format("facet {}: expected 3 vertex coordinates, found '{}'", facet, s.excerpt()));
        }
        corners.push_back(welder.insert(p));
      }
      if (corners.size() < 3)
        s.fail(fmt::format("facet {} has {} vertices (at least 3 needed)", facet, corners.size()));
      if (corners.size() > 3 && !options.triangulate_polygons)
        s.fail(polygon_rejected_message(facet, corners.size()));
      add_polygon(mesh.faces, corners.data(), corners.size());
      expect("endfacet");
      ++facet;
    } else {
      s.fail(fmt::format("expected 'solid', 'facet' or 'endsolid', found '{}'", keyword));
    }
  }
  if (in_solid) s.fail("the file ends inside a solid (truncated, no 'endsolid')");
  return mesh;
}

// ASCII files start with "solid" and have facets (or end with "endsolid"); binary files may also
// start with "solid" (some exporters write it in the header), so their exact size decides first.
bool is_ascii_stl(std::string_view data) {
  if (data.size() >= 84 && 84 + 50 * std::uint64_t{load_u32_le(data.data() + 80)} == data.size())
    return false;
  std::size_t i = 0;
  while (i < data.size() && is_space(data[i])) ++i;
  if (!iequals(data.substr(i, 5), "solid")) return false;
  const std::string_view head = data.substr(0, 4096);
  return head.find("facet") != std::string_view::npos || data.find("endsolid") != std::string_view::npos ||
         data.size() < 84;
}

Vec3 unit_normal(const TriangleMesh& mesh, const Triangle& t) {
  const Vec3& a = mesh.positions[t[0]];
  return normalized(cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a));
}

void put_float(AtomicOutputFile& out, double value) {
  auto bits = std::bit_cast<std::uint32_t>(static_cast<float>(value));
  if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap32(bits);
  out.write(&bits, 4);
}

}  // namespace

TriangleMesh read_stl(std::string_view data, std::string_view name, const ReadOptions& options) {
  if (is_ascii_stl(data)) return read_ascii_stl(data, name, options);
  if (data.size() < 84) {
    throw ParseError(
        fmt::format("{}: not an STL file (no 'solid' keyword, and {} bytes are too few for a binary STL "
                    "header)",
                    name, data.size()));
  }
  return read_binary_stl(data, name);
}

void write_stl(AtomicOutputFile& out, const TriangleMesh& mesh, const WriteOptions& options) {
  if (options.ascii) {
    out.write("solid isoremesh\n");
    for (const Triangle& t : mesh.faces) {
      const Vec3 n = unit_normal(mesh, t);
      out.write("facet normal ");
      write_coordinate(out, n.x, true);
      out.put(' ');
      write_coordinate(out, n.y, true);
      out.put(' ');
      write_coordinate(out, n.z, true);
      out.write("\n  outer loop\n");
      for (const Index v : t) {
        const Vec3& p = mesh.positions[v];
        out.write("    vertex ");
        write_coordinate(out, p.x, options.single_precision);
        out.put(' ');
        write_coordinate(out, p.y, options.single_precision);
        out.put(' ');
        write_coordinate(out, p.z, options.single_precision);
        out.put('\n');
      }
      out.write("  endloop\nendfacet\n");
    }
    out.write("endsolid isoremesh\n");
    return;
  }
  if (mesh.num_faces() > 0xffffffffU) throw InvalidInput("too many faces for a binary STL file");
  char header[80] = {};
  const std::string_view text = "binary STL written by isoremesh";  // not "solid...": not ASCII
  std::copy(text.begin(), text.end(), header);
  out.write(header, 80);
  auto count = static_cast<std::uint32_t>(mesh.num_faces());
  if constexpr (std::endian::native == std::endian::big) count = __builtin_bswap32(count);
  out.write(&count, 4);
  for (const Triangle& t : mesh.faces) {
    const Vec3 n = unit_normal(mesh, t);
    put_float(out, n.x);
    put_float(out, n.y);
    put_float(out, n.z);
    for (const Index v : t) {
      const Vec3& p = mesh.positions[v];
      put_float(out, p.x);
      put_float(out, p.y);
      put_float(out, p.z);
    }
    const std::uint16_t attributes = 0;
    out.write(&attributes, 2);
  }
}

}  // namespace isoremesh::io
