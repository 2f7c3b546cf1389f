#include "calibration/trend_statistics.hpp"

#include "common/errors.hpp"

#include <cmath>
#include <string>

namespace granseg::calibration {

namespace {

// Least-squares line y = y_mean + slope (t - t_mean) through the records [first, last];
// y(k) gives the value of record k. slope is 0 when all times are equal (stt = 0).
struct Line {
  double t_mean = 0.0, y_mean = 0.0, slope = 0.0, stt = 0.0;
};

template <class Values>
Line fit_line(const std::vector<double>& t, std::size_t first, std::size_t last, Values y) {
  const double n = static_cast<double>(last - first + 1);
  Line line;
  for (std::size_t k = first; k <= last; ++k) {
    line.t_mean += t[k] / n;
    line.y_mean += y(k) / n;
  }
  double sty = 0.0;
  for (std::size_t k = first; k <= last; ++k) {
    line.stt += (t[k] - line.t_mean) * (t[k] - line.t_mean);
    sty += (t[k] - line.t_mean) * (y(k) - line.y_mean);
  }
  line.slope = line.stt > 0 ? sty / line.stt : 0.0;
  return line;
}
}  // namespace

double trend_change(const std::vector<double>& t, const std::vector<double>& y) {
  if (t.size() < 2 || t.size() != y.size())
    throw InputError("trend: need at least 2 points with one value each, got " + std::to_string(t.size()) +
                     " times and " + std::to_string(y.size()) + " values");
  const Line line = fit_line(t, 0, t.size() - 1, [&](std::size_t k) { return y[k]; });
  if (!(line.stt > 0)) throw InputError("trend: all times are equal");
  return line.slope * (t.back() - t.front());
}

double straight_line_residual_rms(const std::vector<double>& times, const std::vector<double>& c, std::size_t cells,
                                  std::size_t first, std::size_t last) {
  if (last <= first || last >= times.size() || c.size() != times.size() * cells || cells == 0)
    throw InputError("straight-line residual: records " + std::to_string(first) + ".." + std::to_string(last) +
                     " do not fit " + std::to_string(times.size()) + " records of " + std::to_string(cells) + " cells");
  const double n = static_cast<double>(last - first + 1);
  double sum = 0.0;
  for (std::size_t i = 0; i < cells; ++i) {
    const Line line = fit_line(times, first, last, [&](std::size_t k) { return c[k * cells + i]; });
    for (std::size_t k = first; k <= last; ++k) {
      const double e = c[k * cells + i] - line.y_mean - line.slope * (times[k] - line.t_mean);
      sum += e * e;
    }
  }
  return std::sqrt(sum / (n * static_cast<double>(cells)));
}

}  // namespace granseg::calibration
