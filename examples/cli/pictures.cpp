// The picture options of the CLI (pictures.h).
#include "pictures.h"

#include <cmath>
#include <cstdlib>

#include "cli.h"

namespace vtm_cli {

const char* const kPicturesHelp =
    "  --histogram FILE.svg   the radius-ratio and dihedral-angle histograms as SVG\n"
    "  --cutaway FILE.svg     a cutaway view as SVG: the tets behind a plane, faces\n"
    "                         coloured by the radius ratio of their tet\n"
    "  --cut-normal X,Y,Z     the normal of the cutting plane (default 1,0,0); the\n"
    "                         tets whose centroid c has normal . c < offset are kept\n"
    "  --cut-offset V         the plane's offset (default: through the centre of the\n"
    "                         bounding box)\n"
    "  --view X,Y,Z           the viewing direction (default -1,-0.6,-0.8)\n";

namespace {

void parse_vector(const std::string& option, const std::string& text, double out[3]) {
  const char* s = text.c_str();
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    out[k] = std::strtod(s, &end);
    const bool separator_ok = k < 2 ? *end == ',' : *end == '\0';
    if (end == s || !separator_ok || !std::isfinite(out[k]))
      throw UsageError{"option " + option + ": '" + text + "' is not three numbers X,Y,Z"};
    s = end + 1;
  }
  if (out[0] == 0 && out[1] == 0 && out[2] == 0)
    throw UsageError{"option " + option + ": the vector must not be zero"};
}

}  // namespace

bool parse_picture_option(const std::string& option, Args& args, Pictures& p) {
  if (option == "--histogram") {
    p.histogram = args.value(option);
  } else if (option == "--cutaway") {
    p.cutaway = args.value(option);
  } else if (option == "--cut-normal") {
    parse_vector(option, args.value(option), p.cut.normal);
    p.cut_options = true;
  } else if (option == "--view") {
    parse_vector(option, args.value(option), p.cut.view);
    p.cut_options = true;
  } else if (option == "--cut-offset") {
    p.cut.offset = args.number(option);
    if (!std::isfinite(p.cut.offset)) throw UsageError{"option " + option + " must be finite"};
    p.cut_options = true;
  } else {
    return false;
  }
  if ((option == "--histogram" || option == "--cutaway") &&
      (option == "--histogram" ? p.histogram : p.cutaway).empty())
    throw UsageError{"option " + option + " needs a file name"};
  return true;
}

void check_pictures(const std::string& command, const Pictures& p) {
  if (p.cut_options && p.cutaway.empty())
    throw UsageError{command + ": --cut-normal, --cut-offset and --view need --cutaway FILE.svg"};
}

void write_pictures(const Pictures& p, const vtm::TetMesh& mesh, const vtm::QualityReport& report,
                    const vtm::QualityReport* other) {
  if (!p.histogram.empty()) vtm::write_histogram_svg(p.histogram, report, other);
  if (!p.cutaway.empty()) vtm::write_cutaway_svg(p.cutaway, mesh, p.cut);
}

}  // namespace vtm_cli
