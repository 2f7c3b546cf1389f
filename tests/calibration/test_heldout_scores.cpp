// The held-out scores' noise-robust pieces (calibration/trend_statistics.hpp,
// calibration/kinematic_drift.hpp) and the fit-window rule of the diffusion measured from a DEM
// file's displacement sums (calibration/dem_profiles.hpp):
//  - trend_change is slope x span of the least-squares line: exact on a line, blind to any
//    scatter orthogonal to (1, t), and not the endpoint difference when the last point scatters;
//  - straight_line_residual_rms is the RMS of exactly that orthogonal scatter, cell by cell;
//  - load_bed_data uses only displacement sums written by the end of the fit window: a record
//    written later (with a very different D) changes nothing, and without an early record there
//    is no diffusion profile at all;
//  - kinematic_drift is the relative RMS change of the held-out against the fit-window mean profiles.
#include "calibration/dem_profiles.hpp"
#include "calibration/kinematic_drift.hpp"
#include "calibration/trend_statistics.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "tests/common/temp_folder_test.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace granseg::calibration {
namespace {

// A scatter orthogonal to 1 and t on the given times (Gram-Schmidt of a fixed zig-zag).
std::vector<double> orthogonal_scatter(const std::vector<double>& t, double size) {
  const std::size_t n = t.size();
  std::vector<double> e(n);
  for (std::size_t k = 0; k < n; ++k) e[k] = (k % 3 == 0 ? 1.0 : -0.5) + 0.1 * static_cast<double>(k % 2);
  double tm = 0.0;
  for (double v : t) tm += v / static_cast<double>(n);
  const auto remove = [&](const std::vector<double>& basis) {
    double num = 0.0, den = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      num += e[k] * basis[k];
      den += basis[k] * basis[k];
    }
    for (std::size_t k = 0; k < n; ++k) e[k] -= num / den * basis[k];
  };
  remove(std::vector<double>(n, 1.0));
  std::vector<double> centred;
  for (double v : t) centred.push_back(v - tm);
  remove(centred);
  double rms = 0.0;
  for (double v : e) rms += v * v / static_cast<double>(n);
  for (double& v : e) v *= size / std::sqrt(rms);
  return e;
}

TEST(TrendChange, IsSlopeTimesSpanAndIgnoresOrthogonalScatter) {
  const std::vector<double> t = {50, 52.5, 55, 57.5, 60, 62.5, 65, 70, 75, 100};
  std::vector<double> line;
  for (double v : t) line.push_back(0.02 + 7e-5 * (v - 50));
  EXPECT_NEAR(trend_change(t, line), 7e-5 * 50, 1e-15);
  const auto e = orthogonal_scatter(t, 1e-3);
  std::vector<double> noisy = line;
  for (std::size_t k = 0; k < t.size(); ++k) noisy[k] += e[k];
  EXPECT_NEAR(trend_change(t, noisy), 7e-5 * 50, 1e-15);
  // The endpoints alone are moved by the scatter (what the old dSI measured).
  EXPECT_GT(std::abs((noisy.back() - noisy.front()) - 7e-5 * 50), 5e-4);
  EXPECT_THROW(trend_change({1.0}, {2.0}), InputError);
  EXPECT_THROW(trend_change({1.0, 1.0}, {2.0, 3.0}), InputError);
  EXPECT_THROW(trend_change({1.0, 2.0}, {2.0}), InputError);
}

// The drift compares held-out with fit-window means: a shear rate 10 % faster everywhere after the
// fit window drifts by exactly 0.1, whatever the profile; record 0 (shearing starts) is left out;
// a field the data do not hold is NaN.
TEST(KinematicDrift, IsTheRelativeRmsChangeOfTheMeanProfiles) {
  BedData bed;
  const std::size_t records = 9, fit_records = 4, bins = 5;
  for (std::size_t j = 0; j < bins; ++j) bed.z.push_back(0.5 + static_cast<double>(j));
  for (std::size_t k = 0; k < records; ++k) bed.times.push_back(static_cast<double>(k));
  for (std::size_t k = 0; k < records; ++k)
    for (std::size_t j = 0; j < bins; ++j) {
      const double g = std::exp(-bed.z[j] / 2.0) * (k == 0 ? 7.0 : k < fit_records ? 1.0 : 1.1);
      bed.shear_rate.push_back(g);
      bed.phi.push_back(0.6);  // no drift
    }
  const KinematicDrift d = kinematic_drift(bed, fit_records);
  EXPECT_NEAR(d.shear_rate, 0.1, 1e-12);
  EXPECT_NEAR(d.solid_fraction, 0.0, 1e-15);
  EXPECT_TRUE(std::isnan(d.temperature));
  EXPECT_TRUE(std::isnan(d.velocity));
  EXPECT_TRUE(std::isnan(kinematic_drift(bed, records).shear_rate));  // nothing held out
}

TEST(StraightLineResidual, IsTheRmsOfThePerCellScatter) {
  const std::vector<double> t = {0, 1, 2, 3, 4.5, 6, 7, 9};
  const std::size_t cells = 3, first = 2, last = 7;
  const std::vector<double> held(t.begin() + first, t.end());
  const double sizes[cells] = {1e-3, 2e-3, 0.0};
  std::vector<std::vector<double>> e;
  for (double s : sizes) e.push_back(orthogonal_scatter(held, s));
  std::vector<double> c(t.size() * cells);
  for (std::size_t k = 0; k < t.size(); ++k)
    for (std::size_t i = 0; i < cells; ++i)
      c[k * cells + i] = 0.3 + 0.1 * static_cast<double>(i) + (0.01 - 0.004 * static_cast<double>(i)) * t[k] +
                         (k >= first ? e[i][k - first] : 0.5);  // records before `first` must not count
  const double expected = std::sqrt((1e-6 + 4e-6 + 0.0) / 3.0);
  EXPECT_NEAR(straight_line_residual_rms(t, c, cells, first, last), expected, 1e-12);
  EXPECT_THROW(straight_line_residual_rms(t, c, cells, 3, 3), InputError);
  EXPECT_THROW(straight_line_residual_rms(t, c, cells, 2, 8), InputError);
}

// ---- the diffusion's fit window ----
// A bed of H = 10 (phi = 0.6 in bins 1..20 of width 0.5) with 11 profile records at t = 0..10,
// so the fit window of fit_fraction 0.5 ends at t = 5. Displacement sums for 2 species, 3 lags
// (tau = 1, 2, 4) and 4 bins of width 2.5, with var(dz) = 2 D tau + k tau^2 (a small curvature,
// so the straight-line fit has a residual) and no drift. The fit of 2 D' tau + b then gives
// D' = D + k cov(tau, tau^2) / (2 var(tau)) = D + k 18/7 (tau = 1, 2, 4).
constexpr std::size_t bins = 24, records = 11, lags = 3, disp_bins = 4;
constexpr double curvature = 2e-4;
double measured(double D) { return D + curvature * 18.0 / 7.0; }

void write_dem(const std::filesystem::path& path, const std::vector<double>& sum_times, const std::vector<double>& D) {
  H5File f = H5File::create(path.string());
  const Json scene = {{"schema", 1},
                      {"name", "diffusion"},
                      {"seed", 1},
                      {"dem", {{"mixture", {{"size_ratio", 1.5}}}, {"walls", {{"velocity", 2.0}}}}}};
  write_output_stamp(f, scene, 1);
  std::vector<double> z, times;
  std::vector<std::int64_t> steps;
  for (std::size_t j = 0; j < bins; ++j) z.push_back(0.25 + 0.5 * static_cast<double>(j));
  for (std::size_t k = 0; k < records; ++k) {
    times.push_back(static_cast<double>(k));
    steps.push_back(static_cast<std::int64_t>(100 * k));
  }
  f.write("/observables/profiles/z", z);
  const auto field = [&](const std::string& name, double inside) {
    std::vector<double> v;
    for (std::size_t k = 0; k < records; ++k)
      for (std::size_t j = 0; j < bins; ++j) v.push_back(j >= 1 && j <= 20 ? inside : 0.0);
    f.write("/observables/profiles/" + name + "/value", v, {records, bins});
    f.write("/observables/profiles/" + name + "/step", steps);
    f.write("/observables/profiles/" + name + "/time", times);
  };
  field("phi", 0.6);
  field("c", 0.5);
  for (const char* name : {"vx", "shear_rate", "T", "p", "I"}) field(name, 0.1);
  field("omega_L", 0.0);
  field("omega_S", 0.0);
  const std::string base = "/observables/displacements";
  f.write(base + "/z", std::vector<double>{1.75, 4.25, 6.75, 9.25});
  const std::vector<double> tau = {1.0, 2.0, 4.0};
  f.write(base + "/lag_time", tau);
  std::vector<double> count, s1, s2;
  for (std::size_t r = 0; r < sum_times.size(); ++r)
    for (std::size_t sp = 0; sp < 2; ++sp)
      for (std::size_t l = 0; l < lags; ++l)
        for (std::size_t b = 0; b < disp_bins; ++b) {
          const double n = 200.0;
          count.push_back(n);
          s1.push_back(0.0);
          s2.push_back(n * (2.0 * D[r] * tau[l] + curvature * tau[l] * tau[l]));
        }
  const std::vector<std::size_t> shape = {sum_times.size(), 2, lags, disp_bins};
  f.write(base + "/count/value", count, shape);
  f.write(base + "/sum_dz/value", s1, shape);
  f.write(base + "/sum_dz2/value", s2, shape);
  f.write(base + "/count/time", sum_times);
}

class DiffusionWindow : public granseg::testing::TempFolderTest {};

TEST_F(DiffusionWindow, SumsWrittenAfterTheFitWindowAreNotUsed) {
  const BedScene scene;
  // One record inside the window (D = 0.01), one after it (D = 0.1): only the first counts.
  write_dem(dir / "both.h5", {5.0, 10.0}, {0.01, 0.1});
  const BedData both = load_bed_data((dir / "both.h5").string(), scene, 0.5, 0.5);
  ASSERT_EQ(both.diffusion.z.size(), disp_bins);
  for (std::size_t b = 0; b < disp_bins; ++b) {
    ASSERT_TRUE(both.diffusion.identifiable[b]) << b;
    // Round-off of the variance and the line fit (identical measured); 0.1 mixed in would give ~0.055.
    EXPECT_NEAR(both.diffusion.D[b], measured(0.01), 1e-15) << b;
  }
  // Only a record at the end of the run (as the paper cases write them): no diffusion profile.
  write_dem(dir / "late.h5", {10.0}, {0.01});
  const BedData late = load_bed_data((dir / "late.h5").string(), scene, 0.5, 0.5);
  EXPECT_TRUE(late.diffusion.z.empty());
  // The same record read with the whole run as the fit window is used.
  const BedData whole = load_bed_data((dir / "late.h5").string(), scene, 0.5, 1.0);
  ASSERT_EQ(whole.diffusion.z.size(), disp_bins);
  EXPECT_NEAR(whole.diffusion.D[0], measured(0.01), 1e-15);
}

}  // namespace
}  // namespace granseg::calibration
