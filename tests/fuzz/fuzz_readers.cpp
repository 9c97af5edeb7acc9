// libFuzzer target of one reader, chosen at compile time by
// VTM_FUZZ_TARGET (the Makefile builds build-fuzz/fuzz/fuzz_NAME with
// -DVTM_FUZZ_TARGET='"NAME"' for each NAME of kTargets). The input is the
// file's content, read through the in-memory entry points; TetGen's three
// files are the input split at NUL bytes (node, ele, face), which no text
// file may hold.
#include <cstring>
#include <string>

#include "../../examples/cli/point_file.h"
#include "../../vtm/io/io_read_mesh.h"
#include "../../vtm/io/surface_io.h"
#include "fuzz_check.h"

#ifndef VTM_FUZZ_TARGET
#error "VTM_FUZZ_TARGET must name the reader (see kTargets)"
#endif

namespace {

using vtm::MeshFormat;
using vtm::SurfaceFormat;

void surface(const std::string& bytes, const char* name, SurfaceFormat format) {
  vtm_fuzz::expect_clean(
      {name}, [&] { vtm_fuzz::check_surface(vtm::read_surface_bytes(bytes, name, format)); });
}

void mesh(const std::string& bytes, const char* name, MeshFormat format) {
  vtm_fuzz::expect_clean(
      {name}, [&] { vtm_fuzz::check_tet_mesh(vtm::read_mesh_text(bytes, name, format)); });
}

// Binary STL is recognised by its size (84 + 50 n bytes): half of the
// inputs (odd first byte) get the triangle count that matches their size,
// so that the binary reader, not only the size test, is exercised.
void stl_binary(std::string bytes) {
  if (bytes.size() >= 84 && (bytes[0] & 1)) {
    const uint32_t n = uint32_t((bytes.size() - 84) / 50);
    bytes.resize(84 + 50 * size_t(n));
    std::memcpy(&bytes[80], &n, 4);  // little endian hosts: the fuzz machines
  }
  surface(bytes, "fuzz.stl", SurfaceFormat::Stl);
}

void tetgen(const std::string& bytes) {
  std::string part[3];
  size_t k = 0;
  for (char c : bytes) {
    if (c == '\0' && k < 2)
      ++k;
    else
      part[k] += c;
  }
  vtm_fuzz::expect_clean({"fuzz.node", "fuzz.ele", "fuzz.face"}, [&] {
    vtm_fuzz::check_tet_mesh(
        vtm::read_tetgen_text(part[0], "fuzz.node", part[1], "fuzz.ele", part[2], "fuzz.face"));
  });
}

void points(const std::string& bytes, const char* name) {
  vtm_fuzz::expect_clean({name},
                         [&] { vtm_fuzz::check_points(vtm_cli::parse_points(bytes, name)); });
}

struct Target {
  const char* name;
  void (*read)(const std::string& bytes);
};

const Target kTargets[] = {
    {"off", [](const std::string& b) { surface(b, "fuzz.off", SurfaceFormat::Off); }},
    {"obj", [](const std::string& b) { surface(b, "fuzz.obj", SurfaceFormat::Obj); }},
    {"stl_ascii", [](const std::string& b) { surface(b, "fuzz.stl", SurfaceFormat::Stl); }},
    {"stl_binary", [](const std::string& b) { stl_binary(b); }},
    {"ply_ascii", [](const std::string& b) { surface(b, "fuzz.ply", SurfaceFormat::Ply); }},
    {"ply_binary_le", [](const std::string& b) { surface(b, "fuzz.ply", SurfaceFormat::Ply); }},
    {"ply_binary_be", [](const std::string& b) { surface(b, "fuzz.ply", SurfaceFormat::Ply); }},
    {"medit", [](const std::string& b) { mesh(b, "fuzz.mesh", MeshFormat::Medit); }},
    {"vtk", [](const std::string& b) { mesh(b, "fuzz.vtk", MeshFormat::Vtk); }},
    {"vtu", [](const std::string& b) { mesh(b, "fuzz.vtu", MeshFormat::Vtu); }},
    {"msh22", [](const std::string& b) { mesh(b, "fuzz.msh", MeshFormat::Msh); }},
    {"msh41", [](const std::string& b) { mesh(b, "fuzz.msh", MeshFormat::Msh); }},
    {"tetgen", [](const std::string& b) { tetgen(b); }},
    {"points", [](const std::string& b) { points(b, "fuzz.xyz"); }},
    {"points_node", [](const std::string& b) { points(b, "fuzz.node"); }},
};

const Target& target() {
  for (const Target& t : kTargets)
    if (std::strcmp(t.name, VTM_FUZZ_TARGET) == 0) return t;
  vtm_fuzz::finding("unknown VTM_FUZZ_TARGET " + std::string(VTM_FUZZ_TARGET));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const Target& t = target();
  t.read(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
