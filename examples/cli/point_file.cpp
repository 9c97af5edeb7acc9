#include "point_file.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "../../vtm.h"

namespace vtm_cli {

namespace {

std::string slurp(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f)
    throw vtm::Error(vtm::Error::Code::CannotOpen,
                     "cannot open " + path + ": " + std::strerror(errno));
  std::string data;
  // A regular file is read in one piece (its size known up front); pipes
  // and the like in chunks.
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    if (size > 0) data.reserve(size_t(size));
    std::rewind(f);
  }
  char buf[1 << 16];
  size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) data.append(buf, got);
  const bool failed = std::ferror(f);
  std::fclose(f);
  if (failed) throw vtm::Error(vtm::Error::Code::CannotOpen, "cannot read " + path);
  return data;
}

// Splits a text into lines and each line into whitespace-separated tokens,
// '#' starting a comment.
class LineReader {
 public:
  LineReader(const std::string& path, const std::string& text) : path_(path), text_(text) {}

  // Advances to the next line with at least one token; false at the end.
  bool next_line() {
    while (pos_ < text_.size()) {
      size_t end = text_.find('\n', pos_);
      if (end == std::string::npos) end = text_.size();
      ++line_;
      tokens_.clear();
      size_t i = pos_;
      while (i < end && text_[i] != '#') {
        while (i < end && is_space(text_[i])) ++i;
        if (i >= end || text_[i] == '#') break;
        size_t j = i;
        while (j < end && !is_space(text_[j]) && text_[j] != '#') ++j;
        tokens_.emplace_back(text_.data() + i, j - i);
        i = j;
      }
      pos_ = end + 1;
      if (!tokens_.empty()) return true;
    }
    return false;
  }

  size_t num_tokens() const { return tokens_.size(); }

  double number(size_t k) const {
    const std::string_view t = tokens_[k];
    double x = 0;
    auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
    if (ec == std::errc::result_out_of_range) fail("number out of range: '" + std::string(t) + "'");
    if (ec != std::errc() || ptr != t.data() + t.size())
      fail("not a number: '" + std::string(t) + "'");
    return x;
  }

  long long integer(size_t k) const {
    const std::string_view t = tokens_[k];
    long long x = 0;
    auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
    if (ec != std::errc() || ptr != t.data() + t.size())
      fail("not an integer: '" + std::string(t) + "'");
    return x;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw vtm::Error(vtm::Error::Code::BadInput, path_ + ":" + std::to_string(line_) + ": " + what);
  }

  size_t bytes() const { return text_.size(); }

 private:
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
  }
  const std::string& path_;
  const std::string& text_;
  size_t pos_ = 0;
  size_t line_ = 0;
  std::vector<std::string_view> tokens_;
};

void read_xyz(LineReader& in, size_t first_token, std::vector<double>& out) {
  for (size_t k = 0; k < 3; ++k) {
    double x = in.number(first_token + k);
    if (!std::isfinite(x)) in.fail("non-finite coordinate");
    out.push_back(x);
  }
}

bool ends_with(const std::string& s, const char* suffix) {
  const size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// The fast path for the common "x y z" file: every line exactly three
// finite numbers separated by spaces or tabs (optionally ending in '\r').
// Returns false at the first anything else (blank line, comment, other
// field count, bad number), and the caller then parses the text again with
// LineReader, which accepts the rest of the format and names the line of an
// error. Both parse numbers with std::from_chars, so they read the same
// values.
bool read_plain_xyz(const std::string& text, std::vector<double>& out) {
  const char* s = text.data();
  const char* const end = s + text.size();
  out.clear();
  out.reserve(text.size() / 16);
  auto blank = [](char c) { return c == ' ' || c == '\t'; };
  while (s < end) {
    for (int k = 0; k < 3; ++k) {
      const char* before = s;
      while (s < end && blank(*s)) ++s;
      if (k > 0 && s == before) return false;  // numbers need a separator
      double x;
      const auto [ptr, ec] = std::from_chars(s, end, x);
      if (ec != std::errc() || !std::isfinite(x)) return false;
      s = ptr;
      out.push_back(x);
    }
    while (s < end && (blank(*s) || *s == '\r')) ++s;
    if (s == end) break;
    if (*s != '\n') return false;
    ++s;
  }
  return !out.empty();
}

}  // namespace

std::vector<double> read_points(const std::string& path) { return parse_points(slurp(path), path); }

std::vector<double> parse_points(const std::string& text, const std::string& path) {
  std::vector<double> xyz;
  if (!ends_with(path, ".node") && read_plain_xyz(text, xyz)) return xyz;
  xyz.clear();
  LineReader in(path, text);
  if (!ends_with(path, ".node")) {
    while (in.next_line()) {
      if (in.num_tokens() != 3)
        in.fail("expected 3 coordinates 'x y z', found " + std::to_string(in.num_tokens()) +
                " fields");
      read_xyz(in, 0, xyz);
    }
    if (xyz.empty()) throw vtm::Error(vtm::Error::Code::BadInput, path + ": no points");
    return xyz;
  }
  if (!in.next_line()) throw vtm::Error(vtm::Error::Code::BadInput, path + ": empty .node file");
  if (in.num_tokens() < 2) in.fail("expected the header 'points dimension [attributes markers]'");
  const long long n = in.integer(0), dim = in.integer(1);
  const long long attributes = in.num_tokens() > 2 ? in.integer(2) : 0;
  const long long markers = in.num_tokens() > 3 ? in.integer(3) : 0;
  if (dim != 3) in.fail("dimension " + std::to_string(dim) + " is not 3");
  if (n < 0 || attributes < 0 || attributes > 1000 || markers < 0 || markers > 1)
    in.fail("bad header counts");
  // Each point line needs at least 8 bytes ("i x y z\n"): bounds the count.
  if (size_t(n) > in.bytes() / 8)
    in.fail("the header announces " + std::to_string(n) + " points, more than the file's " +
            std::to_string(in.bytes()) + " bytes hold");
  xyz.reserve(3 * size_t(n));
  long long first_index = 0;
  for (long long i = 0; i < n; ++i) {
    if (!in.next_line())
      throw vtm::Error(vtm::Error::Code::BadInput, path + ": the file ends after " +
                                                       std::to_string(i) + " of " +
                                                       std::to_string(n) + " points");
    const size_t want = size_t(4 + attributes + markers);
    if (in.num_tokens() != want)
      in.fail("expected " + std::to_string(want) + " fields, found " +
              std::to_string(in.num_tokens()));
    const long long index = in.integer(0);
    if (i == 0) {
      if (index != 0 && index != 1) in.fail("the first point index must be 0 or 1");
      first_index = index;
    } else if (index != first_index + i) {
      in.fail("point index " + std::to_string(index) + " where " + std::to_string(first_index + i) +
              " was expected");
    }
    read_xyz(in, 1, xyz);
  }
  if (n == 0) throw vtm::Error(vtm::Error::Code::BadInput, path + ": no points");
  return xyz;
}

}  // namespace vtm_cli
