// libFuzzer target of the whole pipeline on tiny surfaces: the input
// encodes a surface of at most 32 vertices and 64 triangles; when the
// validator accepts it, vtm::mesh (50 vertices, one thread) must give a
// mesh that check_mesh finds valid. Errors other than BadInput are
// findings, as is an invalid mesh.
//
// The encoding: pipeline_input.h (tests/fuzz/corpus/pipeline holds closed
// shapes in it).
#include <string>

#include "../../vtm/domain/surface_check.h"
#include "fuzz_check.h"
#include "pipeline_input.h"

namespace {

// True when the validator accepts the surface; other errors than BadInput
// are findings.
bool accepted(vtm::Surface s) {
  try {
    vtm::check_surface(s);
    return true;
  } catch (const vtm::Error& e) {
    if (e.code() != vtm::Error::Code::BadInput)
      vtm_fuzz::finding("check_surface: code " + std::to_string(int(e.code())) + ": " + e.what());
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vtm::Surface s;
  vtm::Options o;
  if (!vtm_fuzz::decode_pipeline_input(data, size, s, o) || !accepted(s)) return 0;
  vtm::TetMesh m;
  try {
    m = vtm::mesh(s, o);
  } catch (const vtm::Error& e) {
    if (e.code() != vtm::Error::Code::BadInput)
      vtm_fuzz::finding("mesh: code " + std::to_string(int(e.code())) + ": " + e.what());
    return 0;
  }
  const std::vector<std::string> problems = vtm::check_mesh(m);
  if (!problems.empty()) vtm_fuzz::finding("check_mesh: " + problems.front());
  return 0;
}
