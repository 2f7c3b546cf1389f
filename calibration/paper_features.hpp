#pragma once
// The seed paper's steady concentration profiles as numbers a prediction can be held against.
// Its section "Vertical segregation in the steady state" describes the six mixtures' C_L(z) in
// words: a minimum at the bottom (0.10-0.30), a peak near z = 4 d (0.45-0.65), and above that a
// shape set by M_L/M_S. Each statement is one row of one table (paper_feature_table): which
// mixtures it speaks of, the depth window it is read in, how it is read (minimum, maximum, mean,
// or the value at a height) and what the paper reports. measure_paper_features reads every row
// that applies to a mixture off a profile, and off the edges of its band where there is one.
// The definitions and the table are documented in docs/study.md.
#include <string>
#include <vector>

namespace granseg::calibration {

enum class FeatureStatistic { minimum, maximum, mean, value_at };

struct PaperFeature {
  const char* name;
  // The mass ratio M_L/M_S the statement is about; 0: every mixture.
  double mass_ratio;
  FeatureStatistic statistic;
  double z_lo, z_hi;  // the window in d_S above the bottom wall (value_at: z_lo is the height)
  double paper_lo;    // the paper's value, or its range [paper_lo, paper_hi]; < 0: it gives only a position
  double paper_hi;
  double paper_z;      // where the paper places a minimum or maximum (d_S); < 0: no position given
  const char* source;  // the paper's words
};

// The table, in the paper's order.
const std::vector<PaperFeature>& paper_feature_table();

// A concentration feature counts as reproduced within this distance of the paper's value or range
// (issue 14's goal); a position within this many d_S of the paper's. Both are stated in the report.
inline constexpr double feature_value_tolerance = 0.1;
inline constexpr double feature_position_tolerance = 2.0;

struct MeasuredFeature {
  const PaperFeature* row = nullptr;
  // False where the profile does not reach the row's window (a bed shallower than the paper's);
  // the other members are then unset and `value_within` false.
  bool readable = true;
  double value = 0.0;
  double z = 0.0;           // where the minimum or maximum lies (value_at: the height; mean: the cells' mean height)
  double half_width = 0.0;  // half the spread of the feature over the band's edges; 0 without a band
  double miss = 0.0;        // distance from the paper's range (0 inside it)
  bool value_within = false;
  bool position_within = true;  // true where the paper gives no position
};

// Every row that applies to mass ratio `M` (within 1 % of the row's), read off c(z) on cell
// centres z (d_S, increasing, from the bottom wall). `lower` and `upper` (empty, or one value per
// cell) are the band's edges. A row whose window the profile does not reach is returned
// unreadable. InputError when the sizes disagree.
std::vector<MeasuredFeature> measure_paper_features(double M, const std::vector<double>& z,
                                                    const std::vector<double>& c, const std::vector<double>& lower = {},
                                                    const std::vector<double>& upper = {});

// "min C_L over 0-3 d" and the like, for report tables.
std::string describe_feature(const PaperFeature& row);

}  // namespace granseg::calibration
