// Reading and writing the plain-text feature-edge format of include/isoremesh/feature_edges.h.
#include "isoremesh/feature_edges.h"

#include <fmt/core.h>

#include <charconv>
#include <fstream>
#include <iterator>
#include <string>

#include "isoremesh/errors.h"
#include "isoremesh/io.h"

namespace isoremesh {

FeatureEdgeList read_feature_edges(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IOError(fmt::format("{}: cannot open the feature-edge file", path.string()));
  FeatureEdgeList edges;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const char* p = line.data();
    const char* end = p + line.size();
    auto skip_space = [&] {
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    };
    skip_space();
    if (p == end || *p == '#') continue;
    std::array<Index, 2> edge{};
    for (auto& v : edge) {
      skip_space();
      const auto [next, ec] = std::from_chars(p, end, v);
      if (ec != std::errc()) {
        throw ParseError(
            fmt::format("{}:{}: expected two vertex indices, got '{}'", path.string(), line_number, line));
      }
      p = next;
    }
    skip_space();
    if (p != end && *p != '#')
      throw ParseError(
          fmt::format("{}:{}: expected two vertex indices, got '{}'", path.string(), line_number, line));
    edges.push_back(edge);
  }
  if (in.bad()) throw IOError(fmt::format("{}: read error", path.string()));
  return edges;
}

void write_feature_edges(const std::filesystem::path& path, const FeatureEdgeList& edges) {
  std::string text = "# isoremesh feature edges: one edge per line, two 0-based vertex indices\n";
  for (const auto& [a, b] : edges) fmt::format_to(std::back_inserter(text), "{} {}\n", a, b);
  write_text_file(path, text);
}

}  // namespace isoremesh
