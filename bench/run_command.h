// Running a program as its users would: fork and exec (no shell), stdin
// from /dev/null, stdout and stderr into files, the wall time from fork to
// exit, and a timeout after which the child is killed. For the sweep, which
// runs the `vtm` CLI. Header only (inline), in namespace bench.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace bench {

struct CommandResult {
  bool started = false;    // fork worked (exec failures show as exit 127)
  bool timed_out = false;  // killed by us after the timeout
  int exit_code = -1;      // when it exited
  int signal = 0;          // when a signal ended it (SIGKILL for a timeout)
  double seconds = 0;      // wall time, fork to exit
  std::string error;       // why it could not be started
};

// Runs args[0] (a path, not searched in PATH) with args, writing its stdout
// to out_path and its stderr to err_path. timeout_s <= 0: no timeout.
inline CommandResult run_command(const std::vector<std::string>& args, const std::string& out_path,
                                 const std::string& err_path, double timeout_s) {
  using Clock = std::chrono::steady_clock;
  CommandResult r;
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const Clock::time_point t0 = Clock::now();
  const pid_t pid = fork();
  if (pid < 0) {
    r.error = std::string("fork: ") + std::strerror(errno);
    return r;
  }
  if (pid == 0) {
    const int in = open("/dev/null", O_RDONLY);
    const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0) _exit(127);
    dup2(in, 0);
    dup2(out, 1);
    dup2(err, 2);
    execv(argv[0], argv.data());
    // exec failed: say why in the stderr file and exit 127, as a shell does.
    const char* why = std::strerror(errno);
    const char* parts[] = {"cannot run ", argv[0], ": ", why, "\n"};
    for (const char* p : parts)
      if (write(2, p, std::strlen(p)) < 0) break;
    _exit(127);
  }
  r.started = true;
  // Poll for the exit: a 2 ms sleep costs nothing and bounds the time's
  // error; a blocking wait could not enforce the timeout.
  int status = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) {
      r.error = std::string("waitpid: ") + std::strerror(errno);
      return r;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    if (timeout_s > 0 && elapsed > timeout_s) {
      kill(pid, SIGKILL);
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      r.timed_out = true;
      break;
    }
    const timespec nap = {0, 2000000};
    nanosleep(&nap, nullptr);
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

}  // namespace bench
