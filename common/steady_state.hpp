#pragma once
// Steady state from a run's own series, without a hand-picked time.
//
// A DEM run's segregation index SI(x) (x: shear displacement) relaxes from its start towards a
// plateau and then fluctuates about it, with samples correlated over many records. The steady
// window and its averages are found as follows (docs/steady_state.md has the reasoning):
//  1. Start of the window: MSER-5 truncation (White 1997). The series is cut into means of 5
//     samples; the window starts at the batch d that minimises the marginal standard error
//     sum_{i>=d} (Y_i - mean_d)^2 / (n - d)^2, searched over the first half of the run, so the
//     window always holds at least its second half.
//  2. Errors that respect autocorrelation: batch means. The window is cut into `batches` equal
//     batches; the standard error of a window mean is sd(batch means) / sqrt(batches).
//  3. The run is steady when both hold:
//     - trend: the least-squares line through the batch means of SI changes over the window by
//       less than `z` times its own standard error (residual-based, batches - 2 degrees of
//       freedom), or by less than `trend_floor` in absolute terms (a series with no noise at all);
//     - profiles: the mean profiles of the window's two halves agree within their errors,
//       mean over bins of (m2 - m1)^2 / (se1^2 + se2^2) <= z^2 (the expectation of each term is 1
//       whatever the correlation between neighbouring bins);
//     - length: the window is at least as long as the approach before it, from the series' start
//       to dx_95 (step 4), when that approach stands out of the noise (the change from the start
//       to the steady mean exceeds z times the smoothed series' scatter over the window). A short window has a large
//       trend error, so a pause in a slow rise passes the trend test: an 8 d R = 2 bed stopped at SI 0.30 after 300 d
//       while two other seeds of it went on to 0.39-0.42 (bench/steady/results). Sampling the plateau for as long as it
//       took to reach it is the usual rule for equilibration.
//  4. dx_95: the first x at which SI, smoothed by a running mean over a fifth of a batch, has
//     completed 95 % of its change from the start (the first smoothed value) to the steady mean.
//     Its error combines the steady mean's error (the crossings of the 95 % level moved by +-1
//     standard error) with the scatter of the smoothed curve at the crossing (its sd over the
//     window divided by the local slope), in quadrature.
// Every function is pure; InputError for series that do not fit (sizes, too few samples).
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace granseg {

struct SteadySettings {
  std::size_t batches = 10;      // batch means over the steady window (>= 4)
  double z = 2.0;                // agreement within z standard errors
  double trend_floor = 1e-12;    // an absolute change below this is no trend (noise-free series)
  std::size_t min_samples = 40;  // fewer samples: never steady (not enough to judge)
  // When finite, the window starts at the first sample at or after this x instead of at the
  // MSER-5 cut (a window judged before, e.g. the DEM file's own /steady/window_start).
  double window_start = std::numeric_limits<double>::quiet_NaN();
};

// Mean and standard error of a series by `batches` batch means (the remainder of n / batches
// samples at the start is left out, so every batch has the same length). InputError when
// n < 2 * batches or batches < 2.
struct BatchMean {
  double mean = 0.0;
  double standard_error = 0.0;
  std::size_t batch_length = 0;
};
BatchMean batch_mean(const double* y, std::size_t n, std::size_t batches);

// The MSER-5 truncation point of a series (an index into y), searched over the first half.
std::size_t mser5_truncation(const std::vector<double>& y);

// Per-bin means and batch-mean standard errors of the records [first, last) of a
// [records][bins] row-major array.
struct ProfileMean {
  std::vector<double> mean, standard_error;
};
ProfileMean profile_batch_mean(const std::vector<double>& field, std::size_t bins, std::size_t first, std::size_t last,
                               std::size_t batches);

struct SteadyAssessment {
  bool steady = false;
  // Whether the series was long enough to judge at all (settings.min_samples, and at least 4
  // samples per batch); when false every other member is left at its default.
  bool judged = false;
  std::size_t samples = 0;
  std::size_t first = 0;      // index of the window's first sample in the scalar series
  double window_start = 0.0;  // x of that sample
  double window_end = 0.0;    // x of the last sample
  double value = 0.0;         // steady mean of the series
  double value_error = 0.0;   // its batch-mean standard error
  double trend = 0.0;         // change of the batch-mean line over the window
  double trend_error = 0.0;   // its standard error
  bool trend_ok = false;
  double profile_chi2 = 0.0;  // mean of (m2 - m1)^2 / (se1^2 + se2^2) over bins; 0 without profiles
  bool profiles_ok = true;    // true without profiles
  bool length_ok = true;      // the length test above (true when there is no approach to wait for)
  double dx95 = 0.0;          // x where 95 % of the change from the start is first reached
  double dx95_error = 0.0;
  bool dx95_found = false;
  // The first profile record inside the window (profile_x[k] >= window_start); equals
  // profile_x.size() when no profile record lies in it.
  std::size_t profile_first = 0;
};

// The verdict in one line for people: the window, the two tests with their values, or why the
// series could not be judged.
std::string describe_steady(const SteadyAssessment& a, const SteadySettings& settings = {});

// x increasing (same size as y); profile_x increasing with profiles [profile_x.size()][bins]
// (bins 0, profiles empty: the scalar tests alone).
SteadyAssessment assess_steady(const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& profile_x, const std::vector<double>& profiles,
                               std::size_t bins, const SteadySettings& settings = {});

}  // namespace granseg
