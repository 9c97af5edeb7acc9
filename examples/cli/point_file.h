// Reading point sets for `vtm delaunay`.
#pragma once

#include <string>
#include <vector>

namespace vtm_cli {

// Reads points from a text file: "x y z" on each line (blank lines and
// '#' comments skipped), or a TetGen .node file when the name ends in
// ".node" (header "n 3 attributes markers", then "index x y z ...").
// Returns 3 doubles per point. Throws vtm::Error: CannotOpen when the file
// cannot be read, BadInput ("file:line: problem") for malformed content or a
// non-finite coordinate.
std::vector<double> read_points(const std::string& path);

// The same on a file's text already in memory; path names the format
// (".node" or not) and the file in messages.
std::vector<double> parse_points(const std::string& text, const std::string& path);

}  // namespace vtm_cli
