// Shared pieces of the vtm command-line program.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "../../vtm.h"
#include "pictures.h"

namespace vtm_cli {

// Exit codes (sysexits.h).
enum Exit : int {
  kOk = 0,
  kUsage = 64,
  kDataErr = 65,
  kNoInput = 66,
  kSoftware = 70,
  kCantCreate = 73,
};

// A usage error: bad option or argument. main() prints it with a hint and
// exits 64.
struct UsageError {
  std::string message;
};

// Walks the arguments of one sub-command.
class Args {
 public:
  Args(int argc, char** argv, int first) : argv_(argv + first, argv + argc) {}
  bool done() const { return i_ >= argv_.size(); }
  const std::string& peek() const { return argv_[i_]; }
  std::string next() { return argv_[i_++]; }
  // The value of option `name` (already consumed): the next argument.
  std::string value(const std::string& name);
  double number(const std::string& name);
  long long integer(const std::string& name, long long lo, long long hi);

 private:
  std::vector<std::string> argv_;
  size_t i_ = 0;
};

// The sub-commands, one file each (cmd_NAME.cpp). Each returns the exit code.
int run_delaunay(Args& args);
int run_demo(Args& args);
int run_inspect(Args& args);
int run_sizing(Args& args);
int run_mesh(Args& args);
int run_quality(Args& args);

// One `vtm mesh` run: the library options and what the CLI adds.
struct MeshRun {
  vtm::Options options;
  std::string output;  // mesh file ("" = none)
  std::string json;    // report as JSON ("" = none, "-" = stdout)
  bool msh22 = false, quiet = false, verbose = false;
  Pictures pictures;  // --histogram, --cutaway ("" = none)
};

// Meshes surface (named `name` in the report), writes run.output and
// prints the report; returns the exit code (70 if the mesh is not valid).
// Shared by `vtm mesh` and `vtm demo`. Throws vtm::Error.
int mesh_and_report(const vtm::Surface& surface, const std::string& name, const MeshRun& run);

// Seconds since an arbitrary start, monotonic.
double now_seconds();

}  // namespace vtm_cli
