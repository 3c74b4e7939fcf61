//! \file feature_edges.h
//! Feature-edge files: plain text, one edge per line as two 0-based vertex indices separated by
//! white space ("12 40"); blank lines and lines starting with '#' are ignored. isoremesh reads
//! them with --feature-edges and writes the result's feature edges in the same format with
//! --write-features.
#pragma once

#include <array>
#include <filesystem>
#include <vector>

#include "isoremesh/mesh.h"

namespace isoremesh {

using FeatureEdgeList = std::vector<std::array<Index, 2>>;

//! \throw IOError if the file cannot be read, ParseError (file and line) if a line is not two
//!        non-negative integers.
FeatureEdgeList read_feature_edges(const std::filesystem::path& path);

//! Written to a temporary file beside `path` and renamed when complete. \throw IOError
void write_feature_edges(const std::filesystem::path& path, const FeatureEdgeList& edges);

}  // namespace isoremesh
