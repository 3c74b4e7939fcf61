// The plain-text density file of include/isoremesh/density.h (paper §3.4 "user-defined density"):
// one finite positive number per line for the vertices in order, '#' comments and blank lines.
#include <fmt/core.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <string>

#include "isoremesh/density.h"
#include "isoremesh/errors.h"

namespace isoremesh {

std::vector<double> read_density_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IOError(fmt::format("{}: cannot open the density file", path.string()));
  std::vector<double> values;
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
    double value = 0.0;
    const char* start = p;
    if (*p == '+') ++p;  // from_chars does not take a leading '+'
    const auto [next, ec] = std::from_chars(p, end, value);
    p = next;
    skip_space();
    if (ec != std::errc() || (p != end && *p != '#') || start == next)
      throw ParseError(fmt::format("{}:{}: expected one density value (vertex {}), got '{}'", path.string(),
                                   line_number, values.size(), line));
    if (!std::isfinite(value) || !(value > 0.0))
      throw ParseError(
          fmt::format("{}:{}: the density of vertex {} is {}; densities must be finite and positive",
                      path.string(), line_number, values.size(),
                      line.substr(static_cast<std::size_t>(start - line.data()),
                                  static_cast<std::size_t>(next - start))));
    values.push_back(value);
  }
  if (in.bad()) throw IOError(fmt::format("{}: read error", path.string()));
  return values;
}

}  // namespace isoremesh
