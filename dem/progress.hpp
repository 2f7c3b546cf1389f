#pragma once
// The progress line of a long DEM run on stderr:
//   t 125.0  dx 250.0  SI -0.9712  4.1e+07 particle-steps/s  62.5 %  ETA 00:03:12
// On a terminal it is rewritten in place (\r) at every update; otherwise (a log file, a CI job)
// it is written as plain lines, at most one per `plain_seconds` of wall time, so logs stay short.
#include "common/stopwatch.hpp"

#include <cstdint>
#include <iosfwd>
#include <string>

namespace granseg::dem {

struct ProgressSample {
  double time = 0.0;                // simulated time of the shearing phase
  double dx = 0.0;                  // shear displacement U t
  double si = 0.0;                  // segregation index; not finite: none yet (shown as --)
  std::int64_t particle_steps = 0;  // done in this process (spheres x steps, walls included)
  double fraction = 0.0;            // of the whole run, in [0, 1]
};

// Pure formatting: rate = particle_steps / elapsed; ETA = elapsed (1 - f) / (f - f_start).
std::string format_progress(const ProgressSample& sample, double elapsed_seconds, double fraction_at_start);

// "hh:mm:ss", or "--:--:--" when unknown (no progress yet or not finite).
std::string format_duration(double seconds);

bool stderr_is_terminal();

class ProgressLine {
 public:
  ProgressLine(std::ostream& out, bool in_place, double plain_seconds, double fraction_at_start);
  void update(const ProgressSample& sample);
  // Ends the in-place line with a newline and prints the last state once more.
  void finish(const ProgressSample& sample);

 private:
  std::ostream* out_;
  bool in_place_;
  double plain_seconds_;
  double fraction_at_start_;
  Stopwatch stopwatch_;
  double last_plain_ = -1e300;
  std::size_t last_width_ = 0;
  void emit(const ProgressSample& sample, bool final_line);
};

}  // namespace granseg::dem
