// Ctrl-C (SIGINT) and SIGTERM in `vtm mesh` and `vtm demo`: stop within a
// second, leave no temporary file, exit 128 + the signal (130, 143).
#pragma once

namespace vtm_cli {

// Installs the SIGINT and SIGTERM handlers. Outside a Cancellable scope a
// signal ends the program at once (_exit(128 + signal)): nothing is being
// written then. Inside one it is only recorded: the library sees it through
// its callbacks and throws vtm::Error(Cancelled), whose unwinding removes
// the temporary files, and main exits with interrupt_exit_code().
void install_interrupt_handlers();

// The signal received (0: none yet).
int interrupt_signal();
inline bool interrupted() { return interrupt_signal() != 0; }
// 128 + the signal received.
inline int interrupt_exit_code() { return 128 + interrupt_signal(); }

// While alive, a signal only sets the flag (see above); one that came
// before the scope ends the program when it closes.
class Cancellable {
 public:
  Cancellable();
  ~Cancellable();
  Cancellable(const Cancellable&) = delete;
  Cancellable& operator=(const Cancellable&) = delete;
};

}  // namespace vtm_cli
