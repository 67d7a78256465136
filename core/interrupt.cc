#include "core/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>

namespace semloc {
namespace {

std::atomic<int> g_signals{0};
static_assert(std::atomic<int>::is_always_lock_free, "the handler touches it");

void OnSignal(int signal) {
  if (g_signals.fetch_add(1) > 0 && signal == SIGINT) {
    static const char kMessage[] = "interrupted again: exiting now\n";
    const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    static_cast<void>(ignored);
    ::_exit(130);
  }
}

}  // namespace

void InstallInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // reads and writes go on; the loops check the flag
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool Interrupted() { return g_signals.load(std::memory_order_relaxed) > 0; }

void ThrowIfInterrupted() {
  if (Interrupted()) throw InterruptedError();
}

}  // namespace semloc
