//! \file io.h
//! Reading and writing triangle meshes: OBJ, OFF, PLY (ASCII, binary little/big endian) and STL
//! (ASCII and binary). The format is chosen by the file extension. Coordinates keep full double
//! precision unless single precision is asked for; writes are atomic (temporary file + rename).
#pragma once

#include <filesystem>
#include <string_view>

#include "isoremesh/mesh.h"

namespace isoremesh {

enum class MeshFormat { obj, off, ply, stl };

//! The format named by the extension of `path` (.obj, .off, .ply, .stl; case-insensitive).
//! \throw InvalidOptions for any other extension.
MeshFormat format_from_path(const std::filesystem::path& path);

struct ReadOptions {
  //! Fan-triangulate polygons with more than three sides instead of rejecting them.
  bool triangulate_polygons = false;
};

//! Reads a mesh. Topology is not checked here (see validate_mesh()); face indices are stored as
//! read, so they may be out of range. STL corners at bit-identical positions become one vertex.
//! PLY vertex properties other than x, y, z that are scalars go to vertex_properties by name.
//! \throw IOError if the file cannot be opened or read.
//! \throw ParseError if the content is malformed (the message names the file and the line or
//!        element), or a polygon has more than three sides and triangulation is off.
//! \throw InvalidOptions if the extension names no supported format.
TriangleMesh read_mesh(const std::filesystem::path& path, const ReadOptions& options = {});

//! Parses a mesh held in memory, as read_mesh() would a file with that content. `name` is used
//! in error messages only.
TriangleMesh read_mesh_from_memory(std::string_view data, MeshFormat format, std::string_view name,
                                   const ReadOptions& options = {});

struct WriteOptions {
  //! Store coordinates and vertex properties as 32-bit floats (PLY float properties, up to 9
  //! significant digits in text formats) instead of full double precision.
  bool single_precision = false;
  //! Write PLY and STL as text instead of binary (OBJ and OFF are always text).
  bool ascii = false;
};

//! Writes a mesh in the format named by the extension of `path`: PLY binary little endian with
//! double x, y, z and one property per vertex_properties entry; OBJ and OFF with the shortest
//! decimal form that reads back to the same double (at most 17 significant digits); STL binary
//! (float by nature) or ASCII. The data go to a temporary file in the same folder, which is renamed
//! over `path` only when complete: on failure `path` is untouched and no temporary file remains.
//! \throw InvalidOptions if the extension names no supported format.
//! \throw InvalidInput if a face index is out of range, a vertex property has the wrong size or
//!        a property name cannot be written.
//! \throw IOError if the file cannot be written.
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                const WriteOptions& options = {});

//! Writes `contents` to `path` the same way: a uniquely named temporary file in the same folder,
//! renamed over `path` when complete (reports, feature-edge and density files).
//! \throw IOError naming the file if it cannot be written; `path` is then untouched.
void write_text_file(const std::filesystem::path& path, std::string_view contents);

}  // namespace isoremesh
