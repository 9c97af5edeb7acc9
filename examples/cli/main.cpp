// vtm: the command-line front end of the vtm library.
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>

#include "cli.h"
#include "interrupt.h"

namespace vtm_cli {

namespace {

const char* kHelp =
    "usage: vtm <command> [options]\n"
    "\n"
    "commands:\n"
    "  delaunay POINTS [-o OUT.mesh] [--seed S] [--threads T] [-q]\n"
    "                 Delaunay tetrahedralization of a point file (x y z per line,\n"
    "                 or a TetGen .node file); writes Medit .mesh with -o.\n"
    "  inspect SURFACE [-n N | -l H] [--json] [--repair]\n"
    "                 read and validate a surface (OFF, OBJ, STL, PLY); print its\n"
    "                 counts, topology, volume, features and local feature size;\n"
    "                 --repair: what the winding-number repair sees instead\n"
    "                 (triangles kept as boundary, holes spanned, its volume)\n"
    "  sizing SURFACE [-k K] [-n N] --slice x|y|z=VALUE -o SLICE.svg|.png\n"
    "                 a colour-mapped cross-section of the sizing field\n"
    "  mesh SURFACE -o OUT [-n N | -l H] [-k K] [options]\n"
    "                 the variational tetrahedral mesh of the domain bounded by\n"
    "                 SURFACE ('vtm mesh --help' lists the options)\n"
    "  mesh A B ... [--void V] -o OUT, mesh --materials SHELLS -o OUT\n"
    "                 several materials in one mesh: one per file (labels 1, 2,\n"
    "                 ... in order) or per closed shell of one file\n"
    "  quality MESH [--surface SURFACE] [--json] [-q]\n"
    "                 quality figures and validity of a tet mesh (.mesh, .vtk,\n"
    "                 .vtu, .msh, TetGen .ele)\n"
    "  demo [-o OUT.mesh]\n"
    "                 the built-in demonstration (see README)\n"
    "\n"
    "options:\n"
    "  -h, --help     this help\n"
    "  --version      the version\n"
    "\n"
    "exit codes: 0 ok, 64 usage, 65 bad input data, 66 cannot open input,\n"
    "            70 internal error, 73 cannot create output, 130 / 143 interrupted\n"
    "            by SIGINT / SIGTERM (mesh, demo: no partial output is left)\n";

}  // namespace

std::string Args::value(const std::string& name) {
  if (done()) throw UsageError{"option " + name + " needs a value"};
  return next();
}

double Args::number(const std::string& name) {
  std::string v = value(name);
  char* end = nullptr;
  double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0') throw UsageError{"option " + name + ": not a number: " + v};
  return x;
}

long long Args::integer(const std::string& name, long long lo, long long hi) {
  std::string v = value(name);
  char* end = nullptr;
  long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0') throw UsageError{"option " + name + ": not an integer: " + v};
  if (x < lo || x > hi)
    throw UsageError{"option " + name + ": " + v + " is out of range [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]"};
  return x;
}

double now_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

}  // namespace vtm_cli

int main(int argc, char** argv) {
  using namespace vtm_cli;
  if (argc < 2) {
    std::cerr << kHelp;
    return kUsage;
  }
  const std::string command = argv[1];
  try {
    Args args(argc, argv, 2);
    if (command == "-h" || command == "--help" || command == "help") {
      std::cout << kHelp;
      return kOk;
    }
    if (command == "--version") {
      std::cout << "vtm " << vtm::version() << "\n";
      return kOk;
    }
    if (command == "delaunay") return run_delaunay(args);
    if (command == "demo") return run_demo(args);
    if (command == "inspect") return run_inspect(args);
    if (command == "sizing") return run_sizing(args);
    if (command == "mesh") return run_mesh(args);
    if (command == "quality") return run_quality(args);
    throw UsageError{"unknown command '" + command + "'"};
  } catch (const UsageError& e) {
    std::cerr << "vtm: " << e.message << "\n(run 'vtm --help' for usage)\n";
    return kUsage;
  } catch (const vtm::Error& e) {
    if (e.code() == vtm::Error::Code::Cancelled && interrupted()) {
      std::cerr << "vtm: interrupted: " << e.what() << "\n";
      return interrupt_exit_code();
    }
    std::cerr << "vtm: " << e.what() << "\n";
    return int(e.code());
  } catch (const std::bad_alloc&) {
    std::cerr << "vtm: out of memory\n";
    return kSoftware;
  } catch (const std::exception& e) {
    std::cerr << "vtm: internal error: " << e.what() << "\n";
    return kSoftware;
  }
}
