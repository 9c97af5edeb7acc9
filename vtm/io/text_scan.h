// What the text readers share (surface_io.cpp: OFF, OBJ, ASCII STL and PLY;
// io_read_mesh.cpp: Medit, VTK, Gmsh and TetGen): reading a whole file,
// file extensions, messages that quote input safely, case-insensitive
// words, numbers as std::from_chars reads them, and TextCursor, the one
// cursor over the text that finds tokens and lines and counts lines for the
// messages "name:LINE: problem". Each reader words its own messages.
#pragma once

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "../../vtm.h"

namespace vtm {
namespace text_scan {

// A token for a message: quoted, at most 40 bytes, unprintable bytes escaped.
inline std::string quoted(std::string_view t) {
  std::string s = "\"";
  const size_t n = t.size() < 40 ? t.size() : 40;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(t[i]);
    if (c >= 32 && c < 127 && c != '"' && c != '\\') {
      s += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      s += buf;
    }
  }
  if (t.size() > n) s += "...";
  return s + "\"";
}

inline char lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

// The extension of the file name in path, lower case, with its dot ("" if
// none). Both '/' and '\' end a directory name.
inline std::string lower_extension(const std::string& path) {
  const size_t slash = path.find_last_of("/\\");
  const size_t dot = path.rfind('.');
  std::string ext;
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash))
    for (size_t i = dot; i < path.size(); ++i) ext += lower(path[i]);
  return ext;
}

// The whole content of a file; throws Error(CannotOpen) with strerror when
// it cannot be opened or read.
inline std::string read_file_bytes(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) {
    const int e = errno;
    throw Error(Error::Code::CannotOpen, "cannot open " + path + ": " + std::strerror(e));
  }
  // The size, when known, spares reallocations; the read goes to the end
  // of the file whatever it says.
  std::error_code ec;
  uintmax_t hint = 0;
  if (std::filesystem::is_regular_file(path, ec)) {
    hint = std::filesystem::file_size(path, ec);
    if (ec) hint = 0;
  }
  std::string data(std::max<uintmax_t>(hint + 1, 1 << 16), '\0');
  size_t used = 0;
  for (;;) {
    if (used == data.size()) data.resize(2 * data.size());
    const size_t want = data.size() - used;
    const size_t got = std::fread(&data[used], 1, want, f.get());
    used += got;
    if (got < want) break;
  }
  if (std::ferror(f.get())) {
    const int e = errno;
    throw Error(Error::Code::CannotOpen, "cannot read " + path + ": " + std::strerror(e));
  }
  data.resize(used);
  return data;
}

// Length of a UTF-8 byte order mark at the start of bytes: 3 or 0.
inline size_t bom_length(std::string_view bytes) {
  return bytes.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
}

// std::from_chars, also accepting a leading '+' (which it rejects).
template <class T>
std::from_chars_result parse_number(const char* p, const char* end, T& v) {
  if (end - p > 1 && *p == '+' && p[1] != '+' && p[1] != '-') ++p;
  return std::from_chars(p, end, v);
}

// parse_number over the whole token. *ec is the error of a token that has
// a number's syntax (ok, or out of range), std::errc::invalid_argument
// otherwise.
template <class T>
bool parse_token(std::string_view t, T& v, std::errc* ec = nullptr) {
  const char* end = t.data() + t.size();
  const std::from_chars_result r = parse_number(t.data(), end, v);
  const std::errc e = r.ptr == end ? r.ec : std::errc::invalid_argument;
  if (ec) *ec = e;
  return e == std::errc();
}

// A token of the input and the line it is on.
struct Token {
  std::string_view text;
  size_t line = 0;
};

// What separates tokens besides blanks and line ends.
struct TextSyntax {
  char comment = '\0';         // starts a comment up to the line end; '\0': none
  bool continuations = false;  // a '\' ending a line joins the next one to it (OBJ)
};

// A cursor over text: tokens are separated by blanks (space, \t, \r, \v,
// \f), line ends (\n) and comments. Every move past a line end counts it,
// so line() is the line the cursor is on.
class TextCursor {
 public:
  // The text bytes[start..], whose first line is numbered line. name is
  // for messages only.
  TextCursor(const std::string& bytes, size_t start, size_t line, const std::string& name,
             TextSyntax syntax)
      : TextCursor(bytes, start, bytes.size(), line, name, syntax) {}
  // Only bytes[start..stop) (e.g. the content of one XML element).
  TextCursor(const std::string& bytes, size_t start, size_t stop, size_t line,
             const std::string& name, TextSyntax syntax)
      : begin_(bytes.data()),
        p_(bytes.data() + start),
        end_(bytes.data() + stop),
        line_(line),
        name_(name),
        syntax_(syntax) {}

  const std::string& name() const { return name_; }
  size_t line() const { return line_; }
  size_t offset() const { return static_cast<size_t>(p_ - begin_); }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }
  bool at_end() const { return p_ == end_; }

  // Error(BadInput) "name:line: what".
  [[noreturn]] void fail(size_t line, const std::string& what) const {
    throw Error(Error::Code::BadInput, name_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void fail(const std::string& what) const { fail(line_, what); }
  // The same about a token that is not an integer: ec as parse_token sets it.
  [[noreturn]] void fail_integer(size_t line, const std::string& what, std::string_view token,
                                 std::errc ec) const {
    if (ec == std::errc::result_out_of_range)
      fail(line, "the " + what + " " + quoted(token) + " is out of range");
    fail(line, "expected an integer for the " + what + ", found " + quoted(token));
  }
  [[noreturn]] void fail_number(size_t line, const std::string& what,
                                std::string_view token) const {
    fail(line, "expected a number for the " + what + ", found " + quoted(token));
  }

  // The line messages about the end of the text name: the last line, not
  // the empty one after a final line end.
  size_t end_line() const {
    size_t line = line_ + static_cast<size_t>(std::count(p_, end_, '\n'));
    if (end_ != begin_ && end_[-1] == '\n' && line > 1) --line;
    return line;
  }
  // The line of the first NUL byte ahead of the cursor; 0 when there is none.
  size_t line_of_nul() const {
    const void* nul = std::memchr(p_, '\0', remaining());
    if (nul == nullptr) return 0;
    return line_ + static_cast<size_t>(std::count(p_, static_cast<const char*>(nul), '\n'));
  }

  // Skips blanks, line ends and comments; false at the end of the text.
  bool skip_space() {
    while (p_ != end_) {
      const char c = *p_;
      if (c == '\n') {
        ++line_;
        ++p_;
      } else if (is_blank(c)) {
        ++p_;
      } else if (is_comment(c)) {
        skip_to_line_end();
      } else {
        return true;
      }
    }
    return false;
  }

  // Skips blanks (and a comment or a line continuation) on the current
  // line; true when a token follows on it. Leaves the cursor on the line
  // end otherwise.
  bool token_on_line() {
    while (p_ != end_) {
      const char c = *p_;
      if (is_blank(c)) {
        ++p_;
      } else if (c == '\n') {
        return false;
      } else if (is_comment(c)) {
        skip_to_line_end();
        return false;
      } else if (syntax_.continuations && c == '\\' && joins_next_line()) {
        continue;
      } else {
        return true;
      }
    }
    return false;
  }

  // The token at the cursor, consumed or not (empty on a separator).
  Token token() {
    const char* b = p_;
    p_ = token_end();
    return {std::string_view(b, static_cast<size_t>(p_ - b)), line_};
  }
  std::string_view peek_token() const {
    return std::string_view(p_, static_cast<size_t>(token_end() - p_));
  }

  // The tokens of the current line (none for a blank one), moving past its
  // end; false, reading nothing, at the end of the text.
  bool line_tokens(std::vector<Token>& out) {
    out.clear();
    if (p_ == end_) return false;
    while (p_ != end_ && *p_ != '\n') {
      if (is_blank(*p_)) {
        ++p_;
      } else if (is_comment(*p_)) {
        skip_to_line_end();
      } else {
        out.push_back(token());
      }
    }
    skip_line_end();
    return true;
  }
  // The tokens of the next line holding any; false at the end of the text.
  bool next_line(std::vector<Token>& out) {
    while (line_tokens(out))
      if (!out.empty()) return true;
    return false;
  }

  // The raw text up to the line end (without a final '\r'), moving past it.
  std::string_view raw_line() {
    const char* b = p_;
    skip_to_line_end();
    std::string_view s(b, static_cast<size_t>(p_ - b));
    skip_line_end();
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    return s;
  }
  void skip_line() { raw_line(); }

  static bool is_blank(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
  }

 private:
  bool is_comment(char c) const { return syntax_.comment != '\0' && c == syntax_.comment; }
  const char* token_end() const {
    const char* q = p_;
    while (q != end_ && !is_blank(*q) && *q != '\n' && !is_comment(*q)) ++q;
    return q;
  }
  void skip_to_line_end() {
    const void* nl = std::memchr(p_, '\n', remaining());
    p_ = nl ? static_cast<const char*>(nl) : end_;
  }
  void skip_line_end() {
    if (p_ == end_) return;
    ++p_;
    ++line_;
  }
  // At a '\': when only blanks follow it up to the line end, moves past that
  // line end and returns true.
  bool joins_next_line() {
    const char* q = p_ + 1;
    while (q != end_ && (*q == ' ' || *q == '\t' || *q == '\r')) ++q;
    if (q == end_ || *q != '\n') return false;
    p_ = q + 1;
    ++line_;
    return true;
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  size_t line_;
  const std::string& name_;
  TextSyntax syntax_;
};

}  // namespace text_scan
}  // namespace vtm
