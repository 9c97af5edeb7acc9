// Running the vtm command-line program from tests.
#pragma once

#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace vtm_test {

// The CLI under test: $VTM_BIN (set by make test and ctest), else build/vtm.
inline std::string vtm_bin() {
  const char* env = std::getenv("VTM_BIN");
  return env && *env ? env : "build/vtm";
}

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr, interleaved
};

// Runs a shell command, capturing its stdout (and stderr if the command
// redirects it) and exit code.
inline RunResult run_command(const std::string& cmd) {
  RunResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, got);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Runs `vtm ARGS` through the shell and captures its output and exit code.
inline RunResult run_vtm(const std::string& args) {
  return run_command(vtm_bin() + " " + args + " 2>&1");
}

// The temporary directories a test binary made, removed with everything in
// them when it exits (kept with VTM_KEEP_TEST_DIRS=1, to look at a failure).
// Only by the process that made them: a forked child exits without
// touching them.
struct TempDirs {
  pid_t owner = getpid();
  std::vector<std::string> made;
  ~TempDirs() {
    const char* keep = std::getenv("VTM_KEEP_TEST_DIRS");
    if (getpid() != owner || (keep && *keep == '1')) return;
    std::error_code ignored;
    for (const std::string& d : made) std::filesystem::remove_all(d, ignored);
  }
};
inline TempDirs& temp_dirs() {
  static TempDirs dirs;
  return dirs;
}

// A fresh temporary directory for one test, removed when the test binary
// exits (see TempDirs).
inline std::string temp_dir(const std::string& tag) {
  std::string tmpl = "/tmp/vtm_test_" + tag + "_XXXXXX";
  char* dir = mkdtemp(&tmpl[0]);
  if (!dir) return "/tmp";
  temp_dirs().made.push_back(dir);
  return dir;
}

inline void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The names in a directory (not those starting with '.'), sorted.
inline std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d))
      if (e->d_name[0] != '.') names.push_back(e->d_name);
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace vtm_test
