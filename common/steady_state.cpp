#include "common/steady_state.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace granseg {

namespace {

double mean_of(const double* y, std::size_t n) {
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += y[i];
  return s / static_cast<double>(n);
}

// Least-squares line through (t_i, y_i): the change slope * (t_back - t_front) and its standard
// error from the residuals (n - 2 degrees of freedom).
struct LineChange {
  double change = 0.0, error = 0.0;
};
LineChange line_change(const std::vector<double>& t, const std::vector<double>& y) {
  const std::size_t n = t.size();
  const double tm = mean_of(t.data(), n), ym = mean_of(y.data(), n);
  double stt = 0.0, sty = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    stt += (t[i] - tm) * (t[i] - tm);
    sty += (t[i] - tm) * (y[i] - ym);
  }
  if (!(stt > 0.0)) return {};
  const double slope = sty / stt;
  double rss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = y[i] - ym - slope * (t[i] - tm);
    rss += r * r;
  }
  const double span = t.back() - t.front();
  const double slope_error = n > 2 ? std::sqrt(rss / static_cast<double>(n - 2) / stt) : 0.0;
  return {slope * span, slope_error * std::fabs(span)};
}

// The first index from which the running mean of `width` samples crosses `level` in the
// direction of `rising`, interpolated linearly between the two smoothed samples around the
// crossing (x of the running mean's centre). NaN when it never crosses.
double first_crossing(const std::vector<double>& x, const std::vector<double>& smooth, std::size_t width, double level,
                      bool rising) {
  const auto reached = [&](double v) { return rising ? v >= level : v <= level; };
  for (std::size_t k = 0; k < smooth.size(); ++k) {
    if (!reached(smooth[k])) continue;
    const double xk = 0.5 * (x[k] + x[k + width - 1]);
    if (k == 0) return xk;
    const double xp = 0.5 * (x[k - 1] + x[k + width - 2]);
    const double a = smooth[k - 1], b = smooth[k];
    return b == a ? xk : xp + (level - a) / (b - a) * (xk - xp);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

BatchMean batch_mean(const double* y, std::size_t n, std::size_t batches) {
  if (batches < 2 || n < 2 * batches)
    throw InputError("batch means: " + std::to_string(n) + " samples cannot form " + std::to_string(batches) +
                     " batches of at least 2");
  const std::size_t length = n / batches;
  const double* start = y + (n - length * batches);  // the remainder is cut at the start
  std::vector<double> means(batches);
  for (std::size_t b = 0; b < batches; ++b) means[b] = mean_of(start + b * length, length);
  const double m = mean_of(means.data(), batches);
  double ss = 0.0;
  for (double v : means) ss += (v - m) * (v - m);
  return {m, std::sqrt(ss / static_cast<double>(batches - 1) / static_cast<double>(batches)), length};
}

std::size_t mser5_truncation(const std::vector<double>& y) {
  constexpr std::size_t width = 5;
  const std::size_t nb = y.size() / width;
  if (nb < 2) return 0;
  std::vector<double> Y(nb);
  for (std::size_t b = 0; b < nb; ++b) Y[b] = mean_of(y.data() + b * width, width);
  // Suffix sums give every candidate's variance in one pass from the end.
  std::vector<double> s1(nb + 1, 0.0), s2(nb + 1, 0.0);
  for (std::size_t b = nb; b-- > 0;) {
    s1[b] = s1[b + 1] + Y[b];
    s2[b] = s2[b + 1] + Y[b] * Y[b];
  }
  std::size_t best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d <= nb / 2; ++d) {
    const double m = static_cast<double>(nb - d);
    const double ss = std::max(0.0, s2[d] - s1[d] * s1[d] / m);
    const double value = ss / (m * m);
    if (value < best_value) {
      best_value = value;
      best = d;
    }
  }
  return best * width;
}

ProfileMean profile_batch_mean(const std::vector<double>& field, std::size_t bins, std::size_t first, std::size_t last,
                               std::size_t batches) {
  if (last > field.size() / std::max<std::size_t>(bins, 1) || first >= last)
    throw InputError("profile batch means: records [" + std::to_string(first) + ", " + std::to_string(last) +
                     ") are not inside the field");
  ProfileMean out{std::vector<double>(bins), std::vector<double>(bins)};
  std::vector<double> column(last - first);
  for (std::size_t j = 0; j < bins; ++j) {
    for (std::size_t k = first; k < last; ++k) column[k - first] = field[k * bins + j];
    const BatchMean bm = batch_mean(column.data(), column.size(), batches);
    out.mean[j] = bm.mean;
    out.standard_error[j] = bm.standard_error;
  }
  return out;
}

std::string describe_steady(const SteadyAssessment& a, const SteadySettings& settings) {
  const auto g = [](double v) { return format_number(v, 4); };
  if (!a.judged)
    return "too short to judge: " + std::to_string(a.samples) + " samples, at least " +
           std::to_string(std::max(settings.min_samples, 4 * settings.batches)) + " needed";
  return std::string(a.steady ? "steady" : "not steady") + " over dx = " + g(a.window_start) + " .. " +
         g(a.window_end) + ": SI trend " + g(a.trend) + " +- " + g(a.trend_error) +
         (a.trend_ok ? " (within " : " (beyond ") + g(settings.z) +
         " standard errors); the window's halves' C_L "
         "profiles: chi2 per bin " +
         g(a.profile_chi2) + (a.profiles_ok ? " (agree)" : " (differ)") +
         (a.length_ok ? std::string()
                      : "; the window is shorter than the approach to dx_95 = " + g(a.dx95) + " (run longer)");
}

SteadyAssessment assess_steady(const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& profile_x, const std::vector<double>& profiles,
                               std::size_t bins, const SteadySettings& settings) {
  if (x.size() != y.size())
    throw InputError("steady state: " + std::to_string(x.size()) + " positions for " + std::to_string(y.size()) +
                     " values");
  if (bins > 0 && profiles.size() != profile_x.size() * bins)
    throw InputError("steady state: profiles hold " + std::to_string(profiles.size()) + " values, not " +
                     std::to_string(profile_x.size()) + " records x " + std::to_string(bins) + " bins");
  if (settings.batches < 4) throw InputError("steady state: at least 4 batches are needed");
  SteadyAssessment a;
  const std::size_t n = y.size();
  a.samples = n;
  if (n < std::max(settings.min_samples, 4 * settings.batches)) return a;

  a.first = std::isfinite(settings.window_start)
                ? static_cast<std::size_t>(std::lower_bound(x.begin(), x.end(), settings.window_start) - x.begin())
                : mser5_truncation(y);
  if (n - a.first < 2 * settings.batches) return a;  // a given start that leaves too little to judge
  a.judged = true;
  const std::size_t m = n - a.first;
  a.window_start = x[a.first];
  a.window_end = x.back();
  const BatchMean bm = batch_mean(y.data() + a.first, m, settings.batches);
  a.value = bm.mean;
  a.value_error = bm.standard_error;

  // Trend: the line through the batch means, each at its batch's centre.
  const std::size_t length = bm.batch_length, skip = m - length * settings.batches;
  std::vector<double> tb(settings.batches), yb(settings.batches);
  for (std::size_t b = 0; b < settings.batches; ++b) {
    const std::size_t s = a.first + skip + b * length;
    tb[b] = mean_of(x.data() + s, length);
    yb[b] = mean_of(y.data() + s, length);
  }
  const LineChange trend = line_change(tb, yb);
  a.trend = trend.change;
  a.trend_error = trend.error;
  a.trend_ok = std::fabs(a.trend) <= settings.z * a.trend_error || std::fabs(a.trend) <= settings.trend_floor;

  // Profiles: the two halves of the window's profile records.
  a.profile_first = static_cast<std::size_t>(std::lower_bound(profile_x.begin(), profile_x.end(), a.window_start) -
                                             profile_x.begin());
  if (bins > 0) {
    const std::size_t records = profile_x.size() - a.profile_first;
    const std::size_t half_batches = std::max<std::size_t>(2, settings.batches / 2);
    if (records < 4 * half_batches) {
      a.profiles_ok = false;  // too few records in the window to judge the profiles
    } else {
      const std::size_t mid = a.profile_first + records / 2;
      const ProfileMean p1 = profile_batch_mean(profiles, bins, a.profile_first, mid, half_batches);
      const ProfileMean p2 = profile_batch_mean(profiles, bins, mid, profile_x.size(), half_batches);
      double chi2 = 0.0;
      std::size_t counted = 0;
      for (std::size_t j = 0; j < bins; ++j) {
        const double var = p1.standard_error[j] * p1.standard_error[j] + p2.standard_error[j] * p2.standard_error[j];
        const double d = p2.mean[j] - p1.mean[j];
        if (var > 0.0) {
          chi2 += d * d / var;
          ++counted;
        } else if (std::fabs(d) > settings.trend_floor) {
          chi2 = std::numeric_limits<double>::infinity();  // a noise-free bin that moved
          ++counted;
        }
      }
      a.profile_chi2 = counted > 0 ? chi2 / static_cast<double>(counted) : 0.0;
      a.profiles_ok = a.profile_chi2 <= settings.z * settings.z;
    }
  }

  // dx_95 on a running mean over a fifth of a batch: long enough to damp the sample noise, short
  // against the relaxation (a centred mean over one batch moved the crossing of an exponential
  // with its scale under a batch length by up to 40 %).
  const std::size_t width = std::max<std::size_t>(1, length / 5);
  if (n >= width) {
    std::vector<double> smooth(n - width + 1);
    double s = 0.0;
    for (std::size_t i = 0; i < width; ++i) s += y[i];
    smooth[0] = s / static_cast<double>(width);
    for (std::size_t k = 1; k < smooth.size(); ++k) {
      s += y[k + width - 1] - y[k - 1];
      smooth[k] = s / static_cast<double>(width);
    }
    const double start = smooth.front();
    const bool rising = a.value >= start;
    const auto crossing = [&](double steady_value) {
      return first_crossing(x, smooth, width, start + 0.95 * (steady_value - start), rising);
    };
    const double at = crossing(a.value);
    if (std::isfinite(at)) {
      a.dx95_found = true;
      a.dx95 = at;
      const double lo = crossing(a.value - a.value_error), hi = crossing(a.value + a.value_error);
      const double from_mean = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * std::fabs(hi - lo) : 0.0;
      // The smoothed curve's own scatter at the crossing, over its local slope (one batch length
      // either side).
      double ss = 0.0;
      const std::size_t w0 = a.first >= smooth.size() ? smooth.size() - 1 : a.first;
      for (std::size_t k = w0; k < smooth.size(); ++k) ss += (smooth[k] - a.value) * (smooth[k] - a.value);
      const double sd = std::sqrt(ss / static_cast<double>(smooth.size() - w0));
      const double x_lo = std::max(x.front(), at - static_cast<double>(width) * (x[1] - x[0]));
      const double x_hi = std::min(x.back(), at + static_cast<double>(width) * (x[1] - x[0]));
      const auto smooth_at = [&](double xv) {
        const std::size_t k = std::min<std::size_t>(
            smooth.size() - 1, static_cast<std::size_t>(std::lower_bound(x.begin(), x.end(), xv) - x.begin()));
        return smooth[k];
      };
      const double slope = x_hi > x_lo ? std::fabs(smooth_at(x_hi) - smooth_at(x_lo)) / (x_hi - x_lo) : 0.0;
      const double from_noise = slope > 0.0 ? sd / slope : 0.0;
      a.dx95_error = std::sqrt(from_mean * from_mean + from_noise * from_noise);
      // Only an approach that stands out of the plateau's own scatter has a length to wait for:
      // in a series that starts on its plateau the 95 % crossing falls anywhere in the noise.
      if (std::fabs(a.value - start) > settings.z * sd)
        a.length_ok = a.window_end - a.window_start >= a.dx95 - x.front();
    }
  }
  a.steady = a.trend_ok && a.profiles_ok && a.length_ok;
  return a;
}

}  // namespace granseg
