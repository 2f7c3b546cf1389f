#pragma once
// Wall-clock time since a start, for the timings the commands print and the outputs record.
// steady_clock, so a change of the system clock during a run does not show up as elapsed time.
#include <chrono>

namespace granseg {

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  void restart() { start_ = std::chrono::steady_clock::now(); }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace granseg
