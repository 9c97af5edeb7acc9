// Reading triangle surfaces (the readers behind vtm::read_surface): OFF,
// OBJ, STL and PLY, from bytes already in memory. Only reads: topology,
// orientation and degenerate triangles are the validator's business.
#pragma once

#include <string>

#include "../../vtm.h"

namespace vtm {

enum class SurfaceFormat { Off, Obj, Stl, Ply };

// The format named by the extension of path (case-insensitive: .off, .obj,
// .stl, .ply). Throws Error(Usage) listing the known extensions otherwise.
SurfaceFormat surface_format_from_path(const std::string& path);

// Parses the whole content of a file. name is used in messages only
// ("name:LINE: ..." for text, "name: byte OFFSET: ..." for binary data).
// Throws Error(BadInput) for malformed content.
Surface read_surface_bytes(const std::string& bytes, const std::string& name, SurfaceFormat format);

}  // namespace vtm
