#include "calibration/paper_features.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"
#include "common/linear_interpolation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace granseg::calibration {

namespace {

constexpr double any_mixture = 0.0;
constexpr double no_position = -1.0;
constexpr double no_value = -1.0;  // the paper places a feature without giving its value
constexpr double top = 1e9;        // a window that runs to the top of the profile

// A feature read off one profile: the statistic and where it is taken.
struct Reading {
  double value = 0.0;
  double z = 0.0;
};

// Whether the profile on z reaches the row's height or has a cell in its window.
bool readable(const PaperFeature& f, const std::vector<double>& z) {
  if (f.statistic == FeatureStatistic::value_at) return f.z_lo >= z.front() && f.z_lo <= z.back();
  return std::any_of(z.begin(), z.end(), [&](double x) { return x >= f.z_lo && x <= f.z_hi; });
}

// The row read off c(z); the caller has checked that it is readable.
Reading read(const PaperFeature& f, const std::vector<double>& z, const std::vector<double>& c) {
  if (f.statistic == FeatureStatistic::value_at) return {interpolate_clamped(z, c, f.z_lo), f.z_lo};
  Reading r;
  double sum = 0.0, sum_z = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (z[i] < f.z_lo || z[i] > f.z_hi) continue;
    const bool better = count == 0 || (f.statistic == FeatureStatistic::minimum && c[i] < r.value) ||
                        (f.statistic == FeatureStatistic::maximum && c[i] > r.value);
    if (better) r = {c[i], z[i]};
    sum += c[i];
    sum_z += z[i];
    ++count;
  }
  if (f.statistic == FeatureStatistic::mean) r = {sum / static_cast<double>(count), sum_z / static_cast<double>(count)};
  return r;
}

}  // namespace

const std::vector<PaperFeature>& paper_feature_table() {
  using S = FeatureStatistic;
  static const std::vector<PaperFeature> table = {
      {"bottom_minimum", any_mixture, S::minimum, 0.0, 3.0, 0.10, 0.30, no_position,
       "C_L is minimum at the bottom of the flow for all mixtures, between 0.10 and 0.30"},
      {"lower_peak", any_mixture, S::maximum, 2.0, 7.0, 0.45, 0.65, 4.0,
       "C_L grows to a local maximum at z = 4 d for all mixtures, reaching values between 0.45 and 0.65"},
      {"mid_dip", 1.0 / 3.0, S::minimum, 8.0, 18.0, no_value, no_value, 13.0, "M = 1/3: C_L decreases up to z = 13 d"},
      {"upper_peak", 1.0 / 3.0, S::maximum, 18.0, top, 0.3, 0.3, 23.0,
       "M = 1/3: a second peak of about 0.3 at z = 23 d"},
      {"at_13d", 1.0, S::value_at, 13.0, 13.0, 0.4, 0.4, no_position, "M = 1: C_L decreases to about 0.4 at z = 13 d"},
      {"upper_maximum", 1.0, S::maximum, 18.0, top, 0.9, 0.9, 23.0, "M = 1: a global maximum of about 0.9 at z = 23 d"},
      {"lower_plateau", 3.0, S::mean, 0.0, 10.0, 0.65, 0.65, no_position,
       "M = 3: C_L remains almost constant, about 0.65, up to z = 10 d"},
      {"top_layer", 3.0, S::mean, 15.0, top, 1.0, 1.0, no_position, "M = 3: C_L = 1 above z = 15 d"},
  };
  return table;
}

std::string describe_feature(const PaperFeature& f) {
  const std::string upper = f.z_hi >= top ? std::string("top") : format_number(f.z_hi, 6) + " d";
  switch (f.statistic) {
    case FeatureStatistic::minimum:
      return "min C_L over " + format_number(f.z_lo, 6) + " d to " + upper;
    case FeatureStatistic::maximum:
      return "max C_L over " + format_number(f.z_lo, 6) + " d to " + upper;
    case FeatureStatistic::mean:
      return "mean C_L over " + format_number(f.z_lo, 6) + " d to " + upper;
    case FeatureStatistic::value_at:
      break;
  }
  return "C_L at " + format_number(f.z_lo, 6) + " d";
}

std::vector<MeasuredFeature> measure_paper_features(double M, const std::vector<double>& z,
                                                    const std::vector<double>& c, const std::vector<double>& lower,
                                                    const std::vector<double>& upper) {
  if (z.empty() || z.size() != c.size())
    throw InputError("paper features: the profile has " + std::to_string(c.size()) + " values on " +
                     std::to_string(z.size()) + " heights");
  for (const auto* edge : {&lower, &upper})
    if (!edge->empty() && edge->size() != z.size())
      throw InputError("paper features: a band edge has " + std::to_string(edge->size()) + " values for " +
                       std::to_string(z.size()) + " heights");
  if (lower.empty() != upper.empty()) throw InputError("paper features: a band needs both edges");
  std::vector<MeasuredFeature> out;
  for (const PaperFeature& row : paper_feature_table()) {
    if (row.mass_ratio != any_mixture && std::abs(M - row.mass_ratio) > 0.01 * row.mass_ratio) continue;
    MeasuredFeature m;
    m.row = &row;
    if (!readable(row, z)) {
      m.readable = false;
      m.value_within = m.position_within = false;
      out.push_back(m);
      continue;
    }
    const Reading r = read(row, z, c);
    m.value = r.value;
    m.z = r.z;
    if (!lower.empty()) m.half_width = 0.5 * std::abs(read(row, z, upper).value - read(row, z, lower).value);
    if (row.paper_lo != no_value) {
      m.miss = std::max({0.0, row.paper_lo - r.value, r.value - row.paper_hi});
      m.value_within = m.miss <= feature_value_tolerance;
    } else {
      m.value_within = true;
    }
    if (row.paper_z != no_position) m.position_within = std::abs(r.z - row.paper_z) <= feature_position_tolerance;
    out.push_back(m);
  }
  return out;
}

}  // namespace granseg::calibration
