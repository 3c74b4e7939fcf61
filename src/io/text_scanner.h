// A cursor over the text of a mesh file for the OBJ, OFF, ASCII PLY and ASCII STL readers:
// numbers are parsed in place with std::from_chars (no iostreams, no locale), and line numbers
// are counted only when an error message needs one.
#pragma once

#include <fmt/format.h>

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "isoremesh/errors.h"

namespace isoremesh::io {

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
inline bool is_space(char c) { return is_blank(c) || c == '\n'; }

class TextScanner {
 public:
  TextScanner(std::string_view text, std::string_view name)
      : begin_(text.data()), p_(text.data()), end_(text.data() + text.size()), name_(name) {}

  [[nodiscard]] bool at_end() const { return p_ == end_; }
  [[nodiscard]] std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  [[nodiscard]] char peek() const { return p_ == end_ ? '\0' : *p_; }

  //! Skips spaces and tabs, not line breaks.
  void skip_blanks() {
    while (p_ != end_ && is_blank(*p_)) ++p_;
  }
  //! Skips whitespace including line breaks, and comments from `comment` to the end of a line
  //! (no comments if `comment` is '\0').
  void skip_space_and_comments(char comment) {
    while (p_ != end_) {
      if (is_space(*p_)) {
        ++p_;
      } else if (comment != '\0' && *p_ == comment) {
        next_line();
      } else {
        break;
      }
    }
  }
  //! True if only blanks (or a comment) remain on the current line.
  bool at_line_end(char comment = '\0') {
    skip_blanks();
    return p_ == end_ || *p_ == '\n' || (comment != '\0' && *p_ == comment);
  }
  //! Moves to the first character after the next line break (or to the end).
  void next_line() {
    const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
    p_ = nl != nullptr ? static_cast<const char*>(nl) + 1 : end_;
  }
  //! The next run of non-whitespace characters on the current line (empty at the line's end).
  std::string_view token() {
    skip_blanks();
    const char* start = p_;
    while (p_ != end_ && !is_space(*p_)) ++p_;
    return {start, static_cast<std::size_t>(p_ - start)};
  }
  //! The next token, without consuming it.
  std::string_view peek_token() {
    const char* saved = p_;
    const std::string_view t = token();
    p_ = saved;
    return t;
  }

  //! Parses a decimal number (also "nan", "inf") on the current line. Returns false, leaving
  //! the position at the offending token, if there is none or it is not followed by whitespace.
  bool read_double(double& value) {
    skip_blanks();
    const char* start = p_;
    const char* q = p_;
    if (q != end_ && *q == '+') ++q;  // from_chars rejects a leading '+'
    const auto [ptr, ec] = std::from_chars(q, end_, value);
    if (ec != std::errc{} || (ptr != end_ && !is_space(*ptr))) {
      if (ec == std::errc::result_out_of_range && (ptr == end_ || is_space(*ptr))) {
        p_ = start;
        fail(fmt::format("number '{}' is out of the range of a double", std::string_view(start, ptr)));
      }
      p_ = start;
      return false;
    }
    p_ = ptr;
    return true;
  }
  //! Parses a decimal integer on the current line. With `stop` set, the number may also be
  //! followed by that character (e.g. '/' in OBJ face corners).
  bool read_int(std::int64_t& value, char stop = '\0') {
    skip_blanks();
    const char* start = p_;
    const char* q = p_;
    if (q != end_ && *q == '+') ++q;
    const auto [ptr, ec] = std::from_chars(q, end_, value);
    if (ec != std::errc{} || (ptr != end_ && !is_space(*ptr) && *ptr != stop)) {
      p_ = start;
      return false;
    }
    p_ = ptr;
    return true;
  }
  //! Skips to the next whitespace character.
  void skip_token_rest() {
    while (p_ != end_ && !is_space(*p_)) ++p_;
  }

  //! 1-based number of the line holding the current position.
  [[nodiscard]] std::size_t line_number() const {
    std::size_t line = 1;
    for (const char* q = begin_; q != p_; ++q) line += (*q == '\n') ? 1U : 0U;
    return line;
  }
  //! The rest of the current line, shortened, for messages.
  [[nodiscard]] std::string excerpt() const {
    const char* q = p_;
    while (q != end_ && *q != '\n' && *q != '\r' && q - p_ < 40) ++q;
    return std::string(p_, q);
  }
  [[noreturn]] void fail(std::string_view message) const {
    throw ParseError(fmt::format("{}:{}: {}", name_, line_number(), message));
  }
  [[nodiscard]] std::string_view name() const { return name_; }

 private:
  const char* begin_;
  const char* p_;
  const char* end_;
  std::string_view name_;
};

//! ASCII case-insensitive comparison.
inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

}  // namespace isoremesh::io
