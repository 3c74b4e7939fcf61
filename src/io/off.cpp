// OFF reader and writer (Geomview Object File Format): optional [ST][C][N][n]OFF keyword, counts
// "V F E", one vertex per line (extra per-vertex data such as colours or normals ignored), one
// polygon per line "n i0 ... in-1" (trailing colour ignored), '#' comments anywhere.
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <string_view>

#include "io/formats.h"
#include "io/text_scanner.h"
#include "isoremesh/errors.h"

namespace isoremesh::io {
namespace {

constexpr char kComment = '#';

// Recognizes the header keyword; returns false if `word` is not one (the counts come first).
bool parse_keyword(std::string_view word, bool& has_dimension, TextScanner& s) {
  if (word.size() < 3 || word.substr(word.size() - 3) != "OFF") return false;
  const std::string_view prefix = word.substr(0, word.size() - 3);
  has_dimension = false;
  for (const char c : prefix) {
    if (c == '4') s.fail("4D OFF files (4OFF) are not supported");
    if (c == 'n') {
      has_dimension = true;
    } else if (c != 'S' && c != 'T' && c != 'C' && c != 'N') {
      s.fail(fmt::format("unknown OFF header keyword '{}'", word));
    }
  }
  return true;
}

std::uint64_t read_count(TextScanner& s, std::string_view what) {
  s.skip_space_and_comments(kComment);
  std::int64_t value = 0;
  if (s.at_end()) s.fail(fmt::format("file ends before the {} count of the header", what));
  if (!s.read_int(value) || value < 0) {
    s.fail(fmt::format("expected the {} count in the header, found '{}'", what, s.excerpt()));
  }
  return static_cast<std::uint64_t>(value);
}

}  // namespace

TriangleMesh read_off(std::string_view data, std::string_view name, const ReadOptions& options) {
  TextScanner s(data, name);
  s.skip_space_and_comments(kComment);
  if (s.at_end()) s.fail("no OFF header (the file holds only whitespace or comments)");

  bool has_dimension = false;
  if (parse_keyword(s.peek_token(), has_dimension, s)) {
    s.token();
    if (iequals(s.peek_token(), "BINARY")) s.fail("binary OFF files are not supported");
    if (has_dimension) {
      const std::uint64_t dimension = read_count(s, "dimension");
      if (dimension != 3)
        s.fail(fmt::format("only 3D OFF files are supported (nOFF dimension {})", dimension));
    }
  }
  const std::uint64_t num_vertices = read_count(s, "vertex");
  const std::uint64_t num_faces = read_count(s, "face");
  // Never trust the header: every vertex and face takes at least two characters (a digit and a
  // separator), and memory is reserved only for what the file could really hold (the smallest
  // vertex line is "0 0 0\n", the smallest face line "3 0 1 2\n").
  const std::uint64_t room = s.remaining() + 1;
  if (num_vertices > room / 2 || num_faces > room / 2 || 2 * (num_vertices + num_faces) > room) {
    s.fail(fmt::format(
        "header claims {} vertices and {} faces, more than the remaining {} bytes of the file can "
        "hold (corrupt header or truncated file)",
        num_vertices, num_faces, s.remaining()));
  }
  if (num_vertices > kMaxVertices) s.fail(fmt::format("too many vertices ({})", num_vertices));
  s.next_line();  // the edge count, if present, is unused

  TriangleMesh mesh;
  mesh.positions.reserve(std::min(num_vertices, room / 6));
  for (std::uint64_t v = 0; v < num_vertices; ++v) {
    s.skip_space_and_comments(kComment);
    if (s.at_end()) s.fail(fmt::format("file ends after {} of {} vertices", v, num_vertices));
    Vec3 p;
    if (!s.read_double(p.x) || !s.read_double(p.y) || !s.read_double(p.z)) {
      s.fail(fmt::format("vertex {}: expected 3 coordinates, found '{}'", v, s.excerpt()));
    }
    mesh.positions.push_back(p);
    s.next_line();
  }

  mesh.faces.reserve(std::min(num_faces, s.remaining() / 8 + 1));
  std::vector<Index> corners;
  for (std::uint64_t f = 0; f < num_faces; ++f) {
    s.skip_space_and_comments(kComment);
    if (s.at_end()) s.fail(fmt::format("file ends after {} of {} faces", f, num_faces));
    std::int64_t sides = 0;
    if (!s.read_int(sides))
      s.fail(fmt::format("face {}: expected a vertex count, found '{}'", f, s.excerpt()));
    if (sides < 3) s.fail(fmt::format("face {} has {} vertices (at least 3 needed)", f, sides));
    if (sides > 3 && !options.triangulate_polygons) {
      s.fail(polygon_rejected_message(f, static_cast<std::size_t>(sides)));
    }
    corners.clear();
    for (std::int64_t k = 0; k < sides; ++k) {
      std::int64_t index = 0;
      if (!s.read_int(index)) {
        if (s.at_line_end(kComment)) {
          s.fail(fmt::format("face {}: line ends after {} of {} vertex indices", f, k, sides));
        }
        s.fail(fmt::format("face {}: expected a vertex index, found '{}'", f, s.excerpt()));
      }
      if (index < 0) s.fail(fmt::format("face {} has a negative vertex index {}", f, index));
      if (static_cast<std::uint64_t>(index) >= kInvalidIndex) {
        s.fail(fmt::format("face {} has a vertex index {} beyond the 32-bit range", f, index));
      }
      corners.push_back(static_cast<Index>(index));
    }
    add_polygon(mesh.faces, corners.data(), corners.size());
    s.next_line();  // an optional face colour
  }
  return mesh;
}

void write_off(AtomicOutputFile& out, const TriangleMesh& mesh, const WriteOptions& options) {
  out.write("OFF\n");
  out.write_number(std::uint64_t{mesh.num_vertices()});
  out.put(' ');
  out.write_number(std::uint64_t{mesh.num_faces()});
  out.write(" 0\n");
  for (const Vec3& p : mesh.positions) {
    write_coordinate(out, p.x, options.single_precision);
    out.put(' ');
    write_coordinate(out, p.y, options.single_precision);
    out.put(' ');
    write_coordinate(out, p.z, options.single_precision);
    out.put('\n');
  }
  for (const Triangle& t : mesh.faces) {
    out.write("3 ");
    out.write_number(std::uint64_t{t[0]});
    out.put(' ');
    out.write_number(std::uint64_t{t[1]});
    out.put(' ');
    out.write_number(std::uint64_t{t[2]});
    out.put('\n');
  }
}

}  // namespace isoremesh::io
