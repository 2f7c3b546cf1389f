#include "dem/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <ostream>

namespace granseg::dem {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "--:--:--";
  const auto total = static_cast<long long>(std::llround(seconds));
  char text[32];
  std::snprintf(text, sizeof text, "%02lld:%02lld:%02lld", total / 3600, (total / 60) % 60, total % 60);
  return text;
}

std::string format_progress(const ProgressSample& s, double elapsed, double fraction_at_start) {
  const double rate = elapsed > 0.0 ? static_cast<double>(s.particle_steps) / elapsed : 0.0;
  const double done = s.fraction - fraction_at_start;
  const double eta = done > 0.0 ? elapsed * (1.0 - s.fraction) / done : -1.0;
  char si[16] = "     --";  // a resumed run has no scalar record of its own yet
  if (std::isfinite(s.si)) std::snprintf(si, sizeof si, "%+.4f", s.si);
  char text[160];
  std::snprintf(text, sizeof text, "t %.1f  dx %.1f  SI %s  %.2e particle-steps/s  %.1f %%  ETA %s", s.time, s.dx, si,
                rate, 100.0 * s.fraction, format_duration(eta).c_str());
  return text;
}

bool stderr_is_terminal() { return isatty(STDERR_FILENO) == 1; }

ProgressLine::ProgressLine(std::ostream& out, bool in_place, double plain_seconds, double fraction_at_start)
    : out_(&out), in_place_(in_place), plain_seconds_(plain_seconds), fraction_at_start_(fraction_at_start) {}

void ProgressLine::emit(const ProgressSample& sample, bool final_line) {
  const double elapsed = stopwatch_.seconds();
  std::string line = format_progress(sample, elapsed, fraction_at_start_);
  if (in_place_) {
    // Pad to the previous width so a shorter line leaves no stale characters behind.
    const std::size_t width = line.size();
    if (width < last_width_) line.append(last_width_ - width, ' ');
    last_width_ = width;
    *out_ << '\r' << line << (final_line ? "\n" : "") << std::flush;
  } else {
    *out_ << line << '\n' << std::flush;
  }
}

void ProgressLine::update(const ProgressSample& sample) {
  if (in_place_) {
    emit(sample, false);
    return;
  }
  const double elapsed = stopwatch_.seconds();
  if (elapsed - last_plain_ < plain_seconds_) return;
  last_plain_ = elapsed;
  emit(sample, false);
}

void ProgressLine::finish(const ProgressSample& sample) { emit(sample, true); }

}  // namespace granseg::dem
