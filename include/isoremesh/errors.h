//! \file errors.h
//! Exceptions thrown at the API boundary. The library never prints and never aborts on bad input.
#pragma once

#include <stdexcept>
#include <string>

namespace isoremesh {

//! Base class of every isoremesh exception.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! A file cannot be opened, read or written (missing file, permission, disk full).
class IOError : public Error {
 public:
  using Error::Error;
};

//! A file is malformed: bad header, truncated data, unparsable number, unsupported polygon.
//! The message names the file and, where there is one, the line or element.
class ParseError : public Error {
 public:
  using Error::Error;
};

//! The mesh is not a valid input for remeshing (empty, non-finite coordinates, out-of-range
//! indices, degenerate or duplicate faces, non-manifold, inconsistently oriented, ...). The
//! message names the mesh and the offending element.
class InvalidInput : public Error {
 public:
  using Error::Error;
};

//! The options are inconsistent or out of range (e.g. a vertex budget the topology cannot meet).
class InvalidOptions : public Error {
 public:
  using Error::Error;
};

//! The remesher could not meet its guarantees (should not happen; reported, never hidden).
class RemeshFailure : public Error {
 public:
  using Error::Error;
};

}  // namespace isoremesh
