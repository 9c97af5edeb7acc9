// The picture options shared by `vtm mesh`, `vtm demo` and `vtm quality`:
// --histogram FILE.svg, --cutaway FILE.svg and the cutaway's plane and view
// (examples/pictures/mesh_pictures.h draws them).
#pragma once

#include <string>

#include "../pictures/mesh_pictures.h"

namespace vtm_cli {

class Args;

// What to draw ("" = that picture is not wanted).
struct Pictures {
  std::string histogram, cutaway;
  vtm::CutawayOptions cut;
  bool cut_options = false;  // --cut-normal, --cut-offset or --view given

  bool any() const { return !histogram.empty() || !cutaway.empty(); }
};

// The help lines of the options, for a command's --help.
extern const char* const kPicturesHelp;

// If `option` (already consumed from args) is one of --histogram,
// --cutaway, --cut-normal X,Y,Z, --cut-offset V, --view X,Y,Z: reads its
// value into p and returns true; otherwise returns false.
// Throws UsageError for a missing or malformed value (a vector that is not
// three finite numbers, or zero).
bool parse_picture_option(const std::string& option, Args& args, Pictures& p);

// Throws UsageError when cutaway options were given without --cutaway.
void check_pictures(const std::string& command, const Pictures& p);

// Writes the pictures asked for: the histogram of report (overlaid with
// other, if given) and the cutaway of mesh. Throws vtm::Error.
void write_pictures(const Pictures& p, const vtm::TetMesh& mesh, const vtm::QualityReport& report,
                    const vtm::QualityReport* other = nullptr);

}  // namespace vtm_cli
