// The CLI's signal handling (the library installs none and keeps no global
// state): two flags a handler may touch, nothing else.
#include "interrupt.h"

#include <csignal>
#include <exception>

#include <unistd.h>

namespace vtm_cli {

namespace {

volatile std::sig_atomic_t g_signal = 0;       // the signal received
volatile std::sig_atomic_t g_cancellable = 0;  // Cancellable scopes open

extern "C" void on_interrupt(int signal) {
  g_signal = signal;
  if (g_cancellable == 0) _exit(128 + signal);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction action = {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int interrupt_signal() { return g_signal; }

Cancellable::Cancellable() { g_cancellable = g_cancellable + 1; }

Cancellable::~Cancellable() {
  g_cancellable = g_cancellable - 1;
  // A signal that came inside the scope after the last check still ends
  // the program now (when it is unwinding, main does).
  if (g_cancellable == 0 && g_signal != 0 && std::uncaught_exceptions() == 0) _exit(128 + g_signal);
}

}  // namespace vtm_cli
