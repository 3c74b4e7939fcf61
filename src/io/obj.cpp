// Wavefront OBJ reader and writer, geometry only: "v x y z [w | r g b]" and "f" lines whose
// corners are "i", "i/t", "i//n" or "i/t/n" (1-based, or negative = relative to the last vertex).
// Texture coordinates, normals, groups, materials and other statements are ignored.
#include <fmt/format.h>

#include <cstdint>
#include <string_view>

#include "io/formats.h"
#include "io/text_scanner.h"
#include "isoremesh/errors.h"

namespace isoremesh::io {

TriangleMesh read_obj(std::string_view data, std::string_view name, const ReadOptions& options) {
  TextScanner s(data, name);
  TriangleMesh mesh;
  // Rough capacity from the file size, so that large files do not reallocate often.
  mesh.positions.reserve(data.size() / 96);
  mesh.faces.reserve(data.size() / 48);
  std::vector<Index> corners;
  std::size_t face_number = 0;
  while (true) {
    s.skip_space_and_comments('#');
    if (s.at_end()) break;
    const std::string_view keyword = s.token();
    if (keyword == "v") {
      Vec3 p;
      if (!s.read_double(p.x) || !s.read_double(p.y) || !s.read_double(p.z)) {
        s.fail(
            fmt::format("vertex {}: expected 3 coordinates, found '{}'", mesh.positions.size(), s.excerpt()));
      }
      if (mesh.positions.size() >= kMaxVertices) s.fail("too many vertices");
      mesh.positions.push_back(p);
    } else if (keyword == "f") {
      corners.clear();
      const auto count = static_cast<std::int64_t>(mesh.positions.size());
      while (!s.at_line_end('#')) {
        std::int64_t index = 0;
        if (!s.read_int(index, '/')) {
          s.fail(fmt::format("face {}: expected a vertex index, found '{}'", face_number, s.excerpt()));
        }
        s.skip_token_rest();  // "/t/n"
        if (index == 0)
          s.fail(fmt::format("face {} has the vertex index 0 (OBJ indices start at 1)", face_number));
        // Relative indices count back from the last vertex defined so far.
        const std::int64_t absolute = index > 0 ? index - 1 : count + index;
        if (absolute < 0) {
          s.fail(fmt::format(
              "face {}: relative vertex index {} points before the first vertex ({} defined so far)",
              face_number, index, count));
        }
        if (static_cast<std::uint64_t>(absolute) >= kInvalidIndex) {
          s.fail(fmt::format("face {} has a vertex index {} beyond the 32-bit range", face_number, index));
        }
        corners.push_back(static_cast<Index>(absolute));
      }
      if (corners.size() < 3)
        s.fail(fmt::format("face {} has {} vertices (at least 3 needed)", face_number, corners.size()));
      if (corners.size() > 3 && !options.triangulate_polygons) {
        s.fail(polygon_rejected_message(face_number, corners.size()));
      }
      add_polygon(mesh.faces, corners.data(), corners.size());
      ++face_number;
    }
    s.next_line();
  }
  // Give back a badly overestimated reservation (e.g. files with many normals or comments).
  if (mesh.positions.capacity() > 2 * mesh.positions.size() + 1024) mesh.positions.shrink_to_fit();
  if (mesh.faces.capacity() > 2 * mesh.faces.size() + 1024) mesh.faces.shrink_to_fit();
  return mesh;
}

void write_obj(AtomicOutputFile& out, const TriangleMesh& mesh, const WriteOptions& options) {
  out.write("# written by isoremesh\n");
  for (const Vec3& p : mesh.positions) {
    out.write("v ");
    write_coordinate(out, p.x, options.single_precision);
    out.put(' ');
    write_coordinate(out, p.y, options.single_precision);
    out.put(' ');
    write_coordinate(out, p.z, options.single_precision);
    out.put('\n');
  }
  for (const Triangle& t : mesh.faces) {
    out.write("f ");
    out.write_number(std::uint64_t{t[0]} + 1);
    out.put(' ');
    out.write_number(std::uint64_t{t[1]} + 1);
    out.put(' ');
    out.write_number(std::uint64_t{t[2]} + 1);
    out.put('\n');
  }
}

}  // namespace isoremesh::io
