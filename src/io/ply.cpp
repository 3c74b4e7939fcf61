// PLY reader and writer (Turk's polygon file format): ASCII, binary_little_endian and
// binary_big_endian; vertex x, y, z of any numeric type plus further scalar vertex properties
// (kept by name), a face element with a list property vertex_indices / vertex_index, other
// elements and properties skipped. Header counts are checked against the file size before use.
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/formats.h"
#include "io/text_scanner.h"
#include "isoremesh/errors.h"

namespace isoremesh::io {
namespace {

enum class Type : std::uint8_t { i8, u8, i16, u16, i32, u32, f32, f64 };

std::optional<Type> parse_type(std::string_view word) {
  if (word == "char" || word == "int8") return Type::i8;
  if (word == "uchar" || word == "uint8") return Type::u8;
  if (word == "short" || word == "int16") return Type::i16;
  if (word == "ushort" || word == "uint16") return Type::u16;
  if (word == "int" || word == "int32") return Type::i32;
  if (word == "uint" || word == "uint32") return Type::u32;
  if (word == "float" || word == "float32") return Type::f32;
  if (word == "double" || word == "float64") return Type::f64;
  return std::nullopt;
}

std::size_t size_of(Type t) {
  switch (t) {
    case Type::i8:
    case Type::u8:
      return 1;
    case Type::i16:
    case Type::u16:
      return 2;
    case Type::i32:
    case Type::u32:
    case Type::f32:
      return 4;
    case Type::f64:
      return 8;
  }
  return 0;
}

bool is_integer(Type t) { return t != Type::f32 && t != Type::f64; }

enum class Format { ascii, binary_little_endian, binary_big_endian };

struct Property {
  std::string name;
  Type type = Type::f32;
  bool is_list = false;
  Type count_type = Type::u8;
  // Where a vertex scalar goes: 0..2 = x, y, z; 3 + k = k-th kept property; -1 = skipped.
  // For a face list: 0 = the vertex indices, -1 = skipped.
  int target = -1;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
  std::size_t header_line = 0;
};

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
};

// ---- header ----------------------------------------------------------------------------------

Header parse_header(TextScanner& s) {
  if (s.token() != "ply" || !s.at_line_end()) s.fail("not a PLY file (the first line must be 'ply')");
  s.next_line();
  Header header;
  bool have_format = false;
  while (true) {
    if (s.at_end()) s.fail("the header has no 'end_header' line");
    const std::string_view keyword = s.token();
    if (keyword == "comment" || keyword == "obj_info") {
      s.next_line();
      continue;
    }
    if (keyword.empty()) {
      // blank line
    } else if (keyword == "format") {
      const std::string_view format = s.token();
      if (format == "ascii") {
        header.format = Format::ascii;
      } else if (format == "binary_little_endian") {
        header.format = Format::binary_little_endian;
      } else if (format == "binary_big_endian") {
        header.format = Format::binary_big_endian;
      } else {
        s.fail(fmt::format("unknown PLY format '{}'", format));
      }
      const std::string_view version = s.token();
      if (version != "1.0" && version != "1") s.fail(fmt::format("unsupported PLY version '{}'", version));
      have_format = true;
    } else if (keyword == "element") {
      Element element;
      element.name = std::string(s.token());
      std::int64_t count = 0;
      if (element.name.empty() || !s.read_int(count) || count < 0) {
        s.fail(fmt::format("malformed element line (expected 'element <name> <count>')"));
      }
      element.count = static_cast<std::uint64_t>(count);
      element.header_line = s.line_number();
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) s.fail("property line before any element line");
      Property property;
      std::string_view word = s.token();
      if (word == "list") {
        property.is_list = true;
        const std::string_view count_word = s.token();
        const auto count_type = parse_type(count_word);
        if (!count_type || !is_integer(*count_type)) {
          s.fail(fmt::format("list count type '{}' is not an integer type", count_word));
        }
        property.count_type = *count_type;
        word = s.token();
      }
      const auto type = parse_type(word);
      if (!type) s.fail(fmt::format("unknown property type '{}'", word));
      property.type = *type;
      property.name = std::string(s.token());
      if (property.name.empty()) s.fail("property line without a name");
      header.elements.back().properties.push_back(std::move(property));
    } else if (keyword == "end_header") {
      s.next_line();
      break;
    } else {
      s.fail(fmt::format("unknown header line '{}'", keyword));
    }
    if (!s.at_line_end()) s.fail(fmt::format("unexpected '{}' in the header", s.excerpt()));
    s.next_line();
  }
  if (!have_format) s.fail("the header has no 'format' line");
  return header;
}

// ---- binary values ---------------------------------------------------------------------------

template <bool Swap, class T>
T load(const char* p) {
  T value;
  if constexpr (Swap && sizeof(T) > 1) {
    using Bits = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                    std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    Bits bits;
    std::memcpy(&bits, p, sizeof(T));
    if constexpr (sizeof(T) == 2) {
      bits = __builtin_bswap16(bits);
    } else if constexpr (sizeof(T) == 4) {
      bits = __builtin_bswap32(bits);
    } else {
      bits = __builtin_bswap64(bits);
    }
    std::memcpy(&value, &bits, sizeof(T));
  } else {
    std::memcpy(&value, p, sizeof(T));
  }
  return value;
}

template <bool Swap>
double load_double(const char* p, Type t) {
  switch (t) {
    case Type::i8:
      return load<Swap, std::int8_t>(p);
    case Type::u8:
      return load<Swap, std::uint8_t>(p);
    case Type::i16:
      return load<Swap, std::int16_t>(p);
    case Type::u16:
      return load<Swap, std::uint16_t>(p);
    case Type::i32:
      return load<Swap, std::int32_t>(p);
    case Type::u32:
      return load<Swap, std::uint32_t>(p);
    case Type::f32:
      return static_cast<double>(load<Swap, float>(p));
    case Type::f64:
      return load<Swap, double>(p);
  }
  return 0.0;
}

template <bool Swap>
std::int64_t load_int(const char* p, Type t) {
  switch (t) {
    case Type::i8:
      return load<Swap, std::int8_t>(p);
    case Type::u8:
      return load<Swap, std::uint8_t>(p);
    case Type::i16:
      return load<Swap, std::int16_t>(p);
    case Type::u16:
      return load<Swap, std::uint16_t>(p);
    case Type::i32:
      return load<Swap, std::int32_t>(p);
    case Type::u32:
      return load<Swap, std::uint32_t>(p);
    case Type::f32:
    case Type::f64:
      break;  // rejected by the header checks
  }
  return 0;
}

// ---- element readers -------------------------------------------------------------------------

class PlyReader {
 public:
  PlyReader(std::string_view data, std::string_view name, const ReadOptions& options)
      : data_(data), name_(name), options_(options), scanner_(data, name) {}

  TriangleMesh read() {
    Header header = parse_header(scanner_);
    data_begin_ = data_.size() - scanner_.remaining();
    pos_ = data_begin_;
    bool have_vertices = false;
    bool have_faces = false;
    for (Element& element : header.elements) {
      if (element.name == "vertex") {
        if (have_vertices) fail_header(element, "more than one vertex element");
        have_vertices = true;
        prepare_vertices(element);
      } else if (element.name == "face") {
        if (have_faces) fail_header(element, "more than one face element");
        have_faces = true;
        prepare_faces(element);
      } else if (element.name == "tristrips" && element.count > 0) {
        fail_header(element, "triangle strips (element 'tristrips') are not supported");
      }
    }
    if (!have_vertices) fail_plain("the header has no vertex element");
    for (const Element& element : header.elements) check_count(element, header.format);

    for (Element& element : header.elements) {
      switch (header.format) {
        case Format::ascii:
          read_ascii(element);
          break;
        case Format::binary_little_endian:
          if constexpr (std::endian::native == std::endian::little) {
            read_binary<false>(element);
          } else {
            read_binary<true>(element);
          }
          break;
        case Format::binary_big_endian:
          if constexpr (std::endian::native == std::endian::big) {
            read_binary<false>(element);
          } else {
            read_binary<true>(element);
          }
          break;
      }
    }
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void fail_plain(std::string_view message) const {
    throw ParseError(fmt::format("{}: {}", name_, message));
  }
  [[noreturn]] void fail_header(const Element& element, std::string_view message) const {
    throw ParseError(fmt::format("{}:{}: {}", name_, element.header_line, message));
  }
  [[noreturn]] void fail_data(const Element& element, std::uint64_t item, std::string_view message) const {
    throw ParseError(fmt::format("{}: {} {}: {} (at byte {})", name_, element.name, item, message, pos_));
  }

  void prepare_vertices(Element& element) {
    if (element.count > kMaxVertices)
      fail_header(element, fmt::format("too many vertices ({})", element.count));
    bool have[3] = {false, false, false};
    int next_extra = 3;
    for (Property& property : element.properties) {
      const std::string_view n = property.name;
      const int axis = n == "x" ? 0 : n == "y" ? 1 : n == "z" ? 2 : -1;
      if (property.is_list) continue;  // lists (e.g. texture patches) are skipped
      if (axis >= 0) {
        if (have[axis]) fail_header(element, fmt::format("vertex property '{}' appears twice", n));
        have[axis] = true;
        property.target = axis;
      } else if (!mesh_.vertex_properties.contains(property.name)) {
        mesh_.vertex_properties.emplace(property.name, std::vector<double>{});
        extra_names_.push_back(property.name);
        property.target = next_extra++;
      }
    }
    if (!have[0] || !have[1] || !have[2]) {
      fail_header(element, "the vertex element lacks one of the properties x, y, z");
    }
  }

  void prepare_faces(Element& element) {
    bool found = false;
    for (Property& property : element.properties) {
      if (property.name == "vertex_indices" || property.name == "vertex_index") {
        if (!property.is_list)
          fail_header(element, fmt::format("face property '{}' is not a list", property.name));
        if (!is_integer(property.type)) {
          fail_header(element, fmt::format("face property '{}' does not hold integers", property.name));
        }
        if (found) fail_header(element, "the face element has two vertex index lists");
        found = true;
        property.target = 0;
      }
    }
    if (!found && element.count > 0) {
      fail_header(element, "the face element has no list property 'vertex_indices' or 'vertex_index'");
    }
  }

  // Every header count is bounded by the data that could hold it before anything is allocated.
  void check_count(const Element& element, Format format) const {
    if (element.count == 0 || element.properties.empty()) return;
    const std::size_t available = data_.size() - data_begin_;
    std::uint64_t smallest = 0;  // bytes (binary) or characters (ASCII) of one item at least
    for (const Property& property : element.properties) {
      if (format == Format::ascii) {
        smallest += 2;  // a digit and a separator
      } else {
        smallest += property.is_list ? size_of(property.count_type) : size_of(property.type);
      }
    }
    if (element.count > (available + 1) / smallest) {
      fail_header(element, fmt::format("header claims {} {} elements, more than the {} bytes of data can "
                                       "hold (corrupt header or truncated file)",
                                       element.count, element.name, available));
    }
  }

  std::vector<std::vector<double>*> extra_columns() {
    std::vector<std::vector<double>*> columns;
    for (const std::string& n : extra_names_) columns.push_back(&mesh_.vertex_properties[n]);
    return columns;
  }

  // Reserves room (the counts were checked against the file size); values are appended, so
  // nothing is written twice.
  void begin_element(const Element& element, std::vector<std::vector<double>*>& columns) {
    if (element.name == "vertex") {
      mesh_.positions.reserve(element.count);
      columns = extra_columns();
      for (auto* column : columns) column->reserve(element.count);
    } else if (element.name == "face") {
      mesh_.faces.reserve(element.count);
    }
  }

  static void store_vertex_value(int target, double value, Vec3& position,
                                 const std::vector<std::vector<double>*>& columns) {
    if (target < 0) return;
    if (target < 3) {
      position[target] = value;
    } else {
      columns[static_cast<std::size_t>(target - 3)]->push_back(value);
    }
  }

  // Adds the polygon in corners_ as face `face`; `fail` reports a message and throws.
  template <class Fail>
  void add_face(std::uint64_t face, Fail&& fail) {
    const std::size_t sides = corners_.size();
    if (sides < 3) fail(fmt::format("face {} has {} vertices (at least 3 needed)", face, sides));
    if (sides > 3 && !options_.triangulate_polygons) fail(polygon_rejected_message(face, sides));
    indices_.clear();
    for (const std::int64_t index : corners_) {
      if (index < 0) fail(fmt::format("face {} has a negative vertex index {}", face, index));
      if (static_cast<std::uint64_t>(index) >= kInvalidIndex) {
        fail(fmt::format("face {} has a vertex index {} beyond the 32-bit range", face, index));
      }
      indices_.push_back(static_cast<Index>(index));
    }
    add_polygon(mesh_.faces, indices_.data(), indices_.size());
  }

  template <bool Swap>
  void read_binary(const Element& element) {
    if (element.properties.empty()) return;
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    std::vector<std::vector<double>*> columns;
    begin_element(element, columns);
    const char* const base = data_.data();
    const std::size_t size = data_.size();
    for (std::uint64_t item = 0; item < element.count; ++item) {
      Vec3 position;
      for (const Property& property : element.properties) {
        if (!property.is_list) {
          const std::size_t bytes = size_of(property.type);
          if (bytes > size - pos_) fail_data(element, item, "the file ends inside this element (truncated)");
          if (is_vertex)
            store_vertex_value(property.target, load_double<Swap>(base + pos_, property.type), position,
                               columns);
          pos_ += bytes;
          continue;
        }
        const std::size_t count_bytes = size_of(property.count_type);
        if (count_bytes > size - pos_)
          fail_data(element, item, "the file ends inside this element (truncated)");
        const std::int64_t n = load_int<Swap>(base + pos_, property.count_type);
        if (n < 0) fail_data(element, item, fmt::format("negative list length {}", n));
        pos_ += count_bytes;
        const std::size_t value_bytes = size_of(property.type);
        if (static_cast<std::uint64_t>(n) > (size - pos_) / value_bytes) {
          fail_data(element, item, "the file ends inside this element (truncated)");
        }
        if (is_face && property.target == 0 && n == 3) {
          // A triangle, the common case: straight into the faces if its indices are valid (what
          // add_face would do); otherwise the general path below names the problem.
          const std::int64_t a = load_int<Swap>(base + pos_, property.type);
          const std::int64_t b = load_int<Swap>(base + pos_ + value_bytes, property.type);
          const std::int64_t c = load_int<Swap>(base + pos_ + 2 * value_bytes, property.type);
          const auto valid = [](std::int64_t i) {
            return i >= 0 && static_cast<std::uint64_t>(i) < kInvalidIndex;
          };
          if (valid(a) && valid(b) && valid(c)) {
            mesh_.faces.push_back({static_cast<Index>(a), static_cast<Index>(b), static_cast<Index>(c)});
            pos_ += 3 * value_bytes;
            continue;
          }
        }
        if (is_face && property.target == 0) {
          corners_.clear();
          for (std::int64_t k = 0; k < n; ++k) {
            corners_.push_back(load_int<Swap>(base + pos_, property.type));
            pos_ += value_bytes;
          }
          add_face(item, [&](const std::string& message) {
            throw ParseError(fmt::format("{}: {} (at byte {})", name_, message, pos_));
          });
        } else {
          pos_ += static_cast<std::size_t>(n) * value_bytes;
        }
      }
      if (is_vertex) mesh_.positions.push_back(position);
    }
  }

  void read_ascii(const Element& element) {
    if (element.properties.empty()) return;
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    std::vector<std::vector<double>*> columns;
    begin_element(element, columns);
    TextScanner& s = scanner_;
    const auto next_value = [&](std::uint64_t item) {
      s.skip_space_and_comments('\0');
      if (s.at_end()) s.fail(fmt::format("the file ends inside {} {} (truncated)", element.name, item));
    };
    for (std::uint64_t item = 0; item < element.count; ++item) {
      Vec3 position;
      for (const Property& property : element.properties) {
        if (!property.is_list) {
          next_value(item);
          double value = 0.0;
          if (!s.read_double(value)) {
            s.fail(fmt::format("{} {}: expected a number for '{}', found '{}'", element.name, item,
                               property.name, s.excerpt()));
          }
          if (is_vertex) store_vertex_value(property.target, value, position, columns);
          continue;
        }
        next_value(item);
        std::int64_t n = 0;
        if (!s.read_int(n) || n < 0) {
          s.fail(fmt::format("{} {}: expected a list length for '{}', found '{}'", element.name, item,
                             property.name, s.excerpt()));
        }
        if (static_cast<std::uint64_t>(n) > s.remaining() / 2 + 1) {
          s.fail(fmt::format("{} {}: list length {} exceeds the rest of the file", element.name, item, n));
        }
        const bool keep = is_face && property.target == 0;
        corners_.clear();
        for (std::int64_t k = 0; k < n; ++k) {
          next_value(item);
          if (is_integer(property.type)) {
            std::int64_t value = 0;
            if (!s.read_int(value)) {
              s.fail(fmt::format("{} {}: expected an integer in '{}', found '{}'", element.name, item,
                                 property.name, s.excerpt()));
            }
            if (keep) corners_.push_back(value);
          } else {
            double value = 0.0;
            if (!s.read_double(value)) {
              s.fail(fmt::format("{} {}: expected a number in '{}', found '{}'", element.name, item,
                                 property.name, s.excerpt()));
            }
          }
        }
        if (keep) add_face(item, [&](const std::string& message) { s.fail(message); });
      }
      if (is_vertex) mesh_.positions.push_back(position);
    }
  }

  std::string_view data_;
  std::string_view name_;
  const ReadOptions& options_;
  TextScanner scanner_;
  std::size_t data_begin_ = 0;
  std::size_t pos_ = 0;  // binary read position
  TriangleMesh mesh_;
  std::vector<std::string> extra_names_;
  std::vector<std::int64_t> corners_;
  std::vector<Index> indices_;
};

// ---- writer ----------------------------------------------------------------------------------

template <class T>
void put_le(AtomicOutputFile& out, T value) {
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    out.write(bytes, sizeof(T));
  } else {
    out.write(&value, sizeof(T));
  }
}

}  // namespace

TriangleMesh read_ply(std::string_view data, std::string_view name, const ReadOptions& options) {
  return PlyReader(data, name, options).read();
}

void write_ply(AtomicOutputFile& out, const TriangleMesh& mesh, const WriteOptions& options) {
  const bool single = options.single_precision;
  const bool signed_index = mesh.num_vertices() <= 0x7fffffffU;
  out.write(fmt::format("ply\nformat {} 1.0\ncomment written by isoremesh\nelement vertex {}\n",
                        options.ascii ? "ascii" : "binary_little_endian", mesh.num_vertices()));
  const char* type = single ? "float" : "double";
  out.write(fmt::format("property {0} x\nproperty {0} y\nproperty {0} z\n", type));
  std::vector<const std::vector<double>*> columns;
  // Colour channels whose values are all whole numbers in [0, 255] are written as uchar, the type
  // viewers expect for vertex colours; any other property keeps the coordinate type (lossless).
  std::vector<std::uint8_t> as_uchar;
  for (const auto& [key, values] : mesh.vertex_properties) {
    const bool colour = key == "red" || key == "green" || key == "blue" || key == "alpha";
    const bool bytes = colour && std::all_of(values.begin(), values.end(), [](double x) {
                         return x >= 0.0 && x <= 255.0 && x == std::floor(x);
                       });
    out.write(fmt::format("property {} {}\n", bytes ? "uchar" : type, key));
    columns.push_back(&values);
    as_uchar.push_back(bytes ? 1 : 0);
  }
  out.write(fmt::format("element face {}\nproperty list uchar {} vertex_indices\nend_header\n",
                        mesh.num_faces(), signed_index ? "int" : "uint"));

  const std::size_t nv = mesh.num_vertices();
  if (options.ascii) {
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3& p = mesh.positions[v];
      write_coordinate(out, p.x, single);
      out.put(' ');
      write_coordinate(out, p.y, single);
      out.put(' ');
      write_coordinate(out, p.z, single);
      for (std::size_t c = 0; c < columns.size(); ++c) {
        out.put(' ');
        if (as_uchar[c]) {
          out.write_number(static_cast<std::uint64_t>((*columns[c])[v]));
        } else {
          write_coordinate(out, (*columns[c])[v], single);
        }
      }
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
    return;
  }
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& p = mesh.positions[v];
    if (single) {
      put_le(out, static_cast<float>(p.x));
      put_le(out, static_cast<float>(p.y));
      put_le(out, static_cast<float>(p.z));
    } else {
      put_le(out, p.x);
      put_le(out, p.y);
      put_le(out, p.z);
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const double x = (*columns[c])[v];
      if (as_uchar[c]) {
        put_le(out, static_cast<std::uint8_t>(x));
      } else if (single) {
        put_le(out, static_cast<float>(x));
      } else {
        put_le(out, x);
      }
    }
  }
  for (const Triangle& t : mesh.faces) {
    out.put(3);
    put_le(out, t[0]);
    put_le(out, t[1]);
    put_le(out, t[2]);
  }
}

}  // namespace isoremesh::io
