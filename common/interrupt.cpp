#include "common/interrupt.hpp"

#include "common/errors.hpp"

#include <csignal>

namespace granseg {

namespace {

static_assert(std::atomic<bool>::is_always_lock_free, "the interrupt flag must be lock-free to be set in a handler");

std::atomic<bool> requested{false};
volatile std::sig_atomic_t last_signal = 0;

extern "C" void on_signal(int signal) {
  last_signal = signal;
  requested.store(true);
}

struct sigaction previous_int {
}, previous_term{};

}  // namespace

InterruptGuard::InterruptGuard() {
  requested.store(false);
  last_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  // SA_RESTART: a signal must not turn a file write in progress into an EINTR failure; the run
  // notices the flag at its next poll instead.
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

const std::atomic<bool>& interrupt_flag() { return requested; }

bool interrupt_requested() { return requested.load(); }

std::string interrupt_signal_name() {
  if (!requested.load()) return "";
  return last_signal == SIGTERM ? "SIGTERM" : "SIGINT";
}

void throw_if_interrupted(const std::string& where) {
  if (requested.load()) throw RunError("interrupted by " + interrupt_signal_name() + " " + where);
}

}  // namespace granseg
