// Limits and interruption through the command line: a far vertex, budgets
// and file headers that do not fit in memory, Ctrl-C and SIGTERM during
// `vtm mesh`, and a full disk.
#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/cli_run.h"
#include "tests/surface_text.h"
#include "vtm.h"

using vtm_test::list_dir;
using vtm_test::obj_text;
using vtm_test::off_text;
using vtm_test::read_file;
using vtm_test::run_command;
using vtm_test::run_vtm;
using vtm_test::write_file;

namespace {

using Clock = std::chrono::steady_clock;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// `vtm ARGS` started directly (no shell), output to /dev/null, sent `sig`
// after `delay` seconds; its exit code (-1 if killed by a signal) and the
// seconds it took to end after the signal. Killed after 30 s whatever it does.
struct Interrupted {
  int exit_code = -1;
  double seconds_to_stop = -1;
};
Interrupted interrupt_vtm(const std::vector<std::string>& args, double delay, int sig) {
  std::vector<std::string> argv_text{vtm_test::vtm_bin()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  Interrupted r;
  const pid_t pid = fork();
  if (pid < 0) return r;
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(delay));
  const auto t0 = Clock::now();
  kill(pid, sig);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (seconds_since(t0) > 30) kill(pid, SIGKILL);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.seconds_to_stop = seconds_since(t0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace

TEST_CASE("vtm inspect and mesh: a far vertex in an OFF or OBJ torus is refused at once") {
  const std::string dir = vtm_test::temp_dir("cli_far");
  vtm::Surface s = vtm::make_torus(1.0, 0.4, 64, 24);
  s.points[0] = 4294967296.0;
  write_file(dir + "/far.off", off_text(s));
  write_file(dir + "/far.obj", obj_text(s));
  for (const std::string name : {"far.off", "far.obj"}) {
    CAPTURE(name);
    const std::string in = dir + "/" + name;
    const auto t0 = Clock::now();
    const auto inspect = run_vtm("inspect " + in);
    CHECK(inspect.exit_code == 65);
    CHECK(contains(inspect.out, "control samples"));
    CHECK(contains(inspect.out, "4294967296"));
    write_file(dir + "/out.mesh", "good\n");
    const auto mesh = run_vtm("mesh " + in + " -o " + dir + "/out.mesh -q");
    CHECK(mesh.exit_code == 65);
    CHECK(contains(mesh.out, "control samples"));
    CHECK(read_file(dir + "/out.mesh") == "good\n");
    CHECK(seconds_since(t0) < 10);  // before: minutes, memory without bound
  }
}

TEST_CASE("vtm mesh: what does not fit in memory is refused before it starts, naming the memory") {
  const std::string dir = vtm_test::temp_dir("cli_memory");
  write_file(dir + "/torus.off", off_text(vtm::make_torus(1.0, 0.4, 64, 24)));
  const std::string mesh = "mesh " + dir + "/torus.off -o " + dir + "/out.mesh -q ";
  const auto t0 = Clock::now();
  auto r = run_vtm(mesh + "-n 1000000000");
  CHECK(r.exit_code == 64);
  CHECK(contains(r.out, "the budget of 1000000000 vertices would need about"));
  CHECK(contains(r.out, "GB of memory"));
  r = run_vtm(mesh + "-l 0.00001");
  CHECK(r.exit_code == 64);
  CHECK(contains(r.out, "GB of memory"));
  r = run_vtm(mesh + "-n 20000 --max-memory 0.05");
  CHECK(r.exit_code == 64);
  CHECK(contains(r.out, "limit of 0.05 GB"));
  CHECK(run_vtm(mesh + "-n 300 --max-memory 0").exit_code == 64);
  CHECK(seconds_since(t0) < 10);
  CHECK(list_dir(dir) == std::vector<std::string>{"torus.off"});  // nothing written
  CHECK(run_vtm(mesh + "-n 300 --max-memory 1").exit_code == 0);
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

TEST_CASE("headers announcing billions of elements are refused without allocating") {
  const std::string dir = vtm_test::temp_dir("cli_headers");
  struct Case {
    const char* command;
    const char* name;
    const char* text;
  };
  const Case cases[] = {
      {"inspect", "big.off", "OFF\n3000000000 6000000000 0\n0 0 0\n"},
      {"inspect", "big.ply",
       "ply\nformat ascii 1.0\nelement vertex 3000000000\nproperty float x\nproperty float "
       "y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 "
       "0 0\n"},
      {"quality", "big.mesh",
       "MeshVersionFormatted 2\nDimension 3\nVertices\n3000000000\n0 0 0 0\n"},
      {"quality", "big.vtk",
       "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3000000000 "
       "double\n0 0 0\n"},
      {"quality", "big.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3000000000\n1 0 0 0\n"},
      {"delaunay", "big.node", "3000000000 3 0 0\n1 0 0 0\n"},
  };
  for (const Case& c : cases) {
    const std::string path = dir + "/" + c.name;
    CAPTURE(path);
    write_file(path, c.text);
    // Under a 1 GB address space: a reservation from the count would fail
    // (out of memory, exit 70), not give the bad-input exit 65. Not under
    // AddressSanitizer, which reserves terabytes of shadow memory at start
    // (its allocator aborts on a huge allocation instead).
    const auto r = run_command(std::string(kAddressSanitizer ? "" : "ulimit -v 1000000; ") +
                               vtm_test::vtm_bin() + " " + c.command + " " + path + " 2>&1");
    CHECK(r.exit_code == 65);
    CAPTURE(r.out);
    CHECK(contains(r.out, "3000000000"));
  }
}

TEST_CASE("Ctrl-C and SIGTERM stop vtm mesh at once: exit 130 / 143, the old output untouched") {
  const std::string dir = vtm_test::temp_dir("cli_signal");
  write_file(dir + "/sphere.off", off_text(vtm::make_sphere(1.0, 5)));
  const std::string out = dir + "/out.mesh";
  write_file(out, "good\n");
  const std::vector<std::string> files = list_dir(dir);
  // 200K vertices: a minute or more of work, interrupted early and later.
  const std::vector<std::string> args{"mesh", dir + "/sphere.off", "-o", out, "-n", "200000", "-q"};
  struct Case {
    int sig;
    double delay;
    int exit_code;
  };
  for (const Case c : {Case{SIGINT, 1.0, 130}, Case{SIGTERM, 4.0, 143}, Case{SIGINT, 8.0, 130}}) {
    CAPTURE(c.sig);
    CAPTURE(c.delay);
    const Interrupted r = interrupt_vtm(args, c.delay, c.sig);
    CHECK(r.exit_code == c.exit_code);
    CHECK(r.seconds_to_stop < 1.5);
    CHECK(read_file(out) == "good\n");
    CHECK(list_dir(dir) == files);  // no temporary left
  }
}

TEST_CASE("a full disk: vtm mesh exits 73 and leaves no partial file") {
  const std::string dir = vtm_test::temp_dir("cli_full");
  write_file(dir + "/torus.off", off_text(vtm::make_torus(1.0, 0.4, 64, 24)));
  for (const std::string ext : {".mesh", ".vtu", ".ele"}) {
    CAPTURE(ext);
    const std::string out = dir + "/out" + ext;
    write_file(out, "good\n");
    const std::vector<std::string> files = list_dir(dir);
    // Writes beyond 64 KB fail (EFBIG, SIGXFSZ ignored), as on a full disk;
    // the mesh (2000 vertices) needs far more.
    const auto r = run_command("trap '' XFSZ; ulimit -f 128; " + vtm_test::vtm_bin() + " mesh " +
                               dir + "/torus.off -o " + out + " -n 2000 -q 2>&1");
    CHECK(r.exit_code == 73);
    CHECK(contains(r.out, "cannot write"));
    CHECK(read_file(out) == "good\n");
    CHECK(list_dir(dir) == files);
  }
}
