#pragma once
// Ctrl-C and SIGTERM for long runs. The handler only records the signal in a lock-free atomic
// (the one thing a signal handler may safely do); the run loops poll it between chunks of work
// and end by throwing, so destructors run and AtomicOutput removes any half-written output.
// Without the handler the default action kills the process on the spot and leaves the hidden
// `.partial-*` temporaries behind.
#include <atomic>
#include <string>

namespace granseg {

// Installs the SIGINT and SIGTERM handlers for its lifetime (clearing any earlier request) and
// restores the previous handlers when it goes out of scope.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

// Set by the handler; what a run loop polls (dem::DemRunRequest::stop takes its address).
const std::atomic<bool>& interrupt_flag();
bool interrupt_requested();
// "SIGINT", "SIGTERM", or "" when no signal arrived.
std::string interrupt_signal_name();
// RunError("interrupted by SIGINT <where>") when a signal arrived; nothing otherwise.
void throw_if_interrupted(const std::string& where);

}  // namespace granseg
