// Whole-cell scalars, displacement binning, the dem/output parser and the progress line.
#include "common/errors.hpp"
#include "dem/observables.hpp"
#include "dem/output_config.hpp"
#include "dem/progress.hpp"
#include "test_cg_frames.hpp"
#include "tests/common/input_error_of.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <sstream>

using namespace granseg::dem;

namespace {

granseg::Json parse(const std::string& text) { return granseg::Json::parse(text); }

DemOutputConfig config_of(const std::string& dem_block) {
  granseg::Json source = parse(dem_block), resolved;
  granseg::JsonReader dem(source, "/dem", resolved);
  return parse_dem_output_config(dem);
}

std::string error_of(const std::string& dem_block) {
  return granseg::testing::input_error_of([&] { config_of(dem_block); });
}

}  // namespace

TEST(OutputObservables, SegregationIndexFollowsItsDefinition) {
  Frame f = test_frames::uniform_frame(400, 0.0, 20.0, 31);
  f.cell.z_bottom = -0.5;
  f.cell.z_top = 20.5;
  double ml = 0, ms = 0, zl = 0, zs = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.species[i] == Species::large) f.z[i] = 10.0 + 0.5 * f.z[i];  // large moved up
    (f.species[i] == Species::large ? ml : ms) += f.mass[i];
    (f.species[i] == Species::large ? zl : zs) += f.mass[i] * (f.z[i] - f.cell.z_bottom);
  }
  const CellScalars s = compute_cell_scalars(f);
  EXPECT_NEAR(s.com_L, zl / ml, 1e-12);
  EXPECT_NEAR(s.com_S, zs / ms, 1e-12);
  EXPECT_NEAR(s.si, 2 * (zl / ml - zs / ms) / 21.0, 1e-12);
  EXPECT_GT(s.si, 0.3);
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.species[i] == Species::large) f.species[i] = Species::small;
  EXPECT_THROW(compute_cell_scalars(f), granseg::RunError);
}

TEST(OutputObservables, DisplacementsAreBinnedByTheirStartingHeight) {
  // Particle k sits at height z_k and moves by a known dz_k per sample; lags of 1 and 3
  // samples must find k * lag * dz_k in the bin of z at the window start.
  Frame f = test_frames::uniform_frame(200, 0.5, 9.5, 41);
  const CgGrid bins = CgGrid::with_spacing(0.0, 10.0, 1.0);
  DisplacementTracker tracker(bins, {1, 3}, 0.5);
  std::vector<double> rate(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) rate[i] = (f.species[i] == Species::large ? 0.01 : -0.02) * (1 + i % 3);
  std::vector<std::vector<double>> history;
  const int samples = 6;
  for (int s = 0; s < samples; ++s) {
    history.push_back(f.z);
    tracker.sample(f);
    for (std::size_t i = 0; i < f.size(); ++i) f.z[i] += rate[i];
  }
  const DisplacementSums sums = tracker.take();
  DisplacementSums expected = sums;
  std::fill(expected.count.begin(), expected.count.end(), 0.0);
  std::fill(expected.sum_dz.begin(), expected.sum_dz.end(), 0.0);
  std::fill(expected.sum_dz2.begin(), expected.sum_dz2.end(), 0.0);
  for (std::size_t l = 0; l < 2; ++l) {
    const int lag = l == 0 ? 1 : 3;
    for (int s = lag; s < samples; ++s) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        const double z0 = history[s - lag][i];
        const double dz = history[s][i] - z0;
        const auto bin = static_cast<std::size_t>(std::floor(z0));
        const std::size_t at = expected.index(f.species[i] == Species::large ? 1 : 0, l, bin);
        expected.count[at] += 1;
        expected.sum_dz[at] += dz;
        expected.sum_dz2[at] += dz * dz;
      }
    }
  }
  for (std::size_t k = 0; k < sums.count.size(); ++k) {
    EXPECT_EQ(sums.count[k], expected.count[k]) << k;
    EXPECT_NEAR(sums.sum_dz[k], expected.sum_dz[k], 1e-12) << k;
    EXPECT_NEAR(sums.sum_dz2[k], expected.sum_dz2[k], 1e-12) << k;
  }
  double windows = 0;
  for (double c : sums.count) windows += c;
  EXPECT_EQ(windows, static_cast<double>(f.size() * ((samples - 1) + (samples - 3))));
  // The next take() holds only windows ending after it.
  tracker.sample(f);
  const DisplacementSums next = tracker.take();
  double later = 0;
  for (double c : next.count) later += c;
  EXPECT_EQ(later, static_cast<double>(2 * f.size()));
  // A frame with other particles is refused.
  f.id[0] = 99999;
  EXPECT_THROW(tracker.sample(f), granseg::RunError);
}

TEST(OutputObservables, OutputBlockDefaultsAndErrors) {
  const DemOutputConfig defaults = config_of("{}");
  EXPECT_EQ(defaults.profiles.fields, all_cg_fields());
  EXPECT_TRUE(defaults.needs_contacts());
  EXPECT_EQ(std::string(defaults.cg.kernel->name), "lucy");
  EXPECT_EQ(defaults.cg.width, 2.0);

  const DemOutputConfig light =
      config_of(R"({"output": {"profiles": {"fields": ["c", "vx", "T"]}, "width_profiles": {"interval": 0}}})");
  EXPECT_FALSE(light.needs_contacts());
  EXPECT_TRUE(light.profiles.fields[static_cast<std::size_t>(CgField::T)]);
  EXPECT_FALSE(light.profiles.fields[static_cast<std::size_t>(CgField::phi)]);

  std::string e = error_of(R"({"output": {"profiles": {"fields": ["c", "sigma_zx"]}}})");
  EXPECT_NE(e.find("/dem/output/profiles/fields/1"), std::string::npos) << e;
  e = error_of(R"({"output": {"profiles": {"intervall": 3}}})");
  EXPECT_NE(e.find("/dem/output/profiles/intervall"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'interval'"), std::string::npos) << e;
  e = error_of(R"({"output": {"kernel": "gaus"}})");
  EXPECT_NE(e.find("did you mean 'gauss'"), std::string::npos) << e;
  e = error_of(R"({"output": {"map": {"interval": 5, "fields": "c,T"}}})");
  EXPECT_NE(e.find("/dem/output/map/fields"), std::string::npos) << e;
  e = error_of(R"({"output": {"displacements": {"lags": [1, 4, 2]}}})");
  EXPECT_NE(e.find("/dem/output/displacements/lags/2"), std::string::npos) << e;
  e = error_of(R"({"output": {"scalars": {"interval": -1}}})");
  EXPECT_NE(e.find("/dem/output/scalars/interval"), std::string::npos) << e;
}

TEST(OutputObservables, ProgressLineShowsRateAndEta) {
  ProgressSample s{50.0, 100.0, -0.95, 4000000, 0.25};
  const std::string line = format_progress(s, 2.0, 0.0);
  EXPECT_NE(line.find("dx 100.0"), std::string::npos) << line;
  EXPECT_NE(line.find("SI -0.9500"), std::string::npos) << line;
  EXPECT_NE(line.find("2.00e+06 particle-steps/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 00:00:06"), std::string::npos) << line;  // 2 s for 25 %: 6 s for the rest
  s.si = std::numeric_limits<double>::quiet_NaN();                  // resumed, before its first scalar record
  EXPECT_NE(format_progress(s, 2.0, 0.0).find("SI      --  "), std::string::npos) << format_progress(s, 2.0, 0.0);
  EXPECT_EQ(format_duration(-1.0), "--:--:--");
  EXPECT_EQ(format_duration(3725.0), "01:02:05");

  std::ostringstream plain;
  ProgressLine rare(plain, false, 3600.0, 0.0);
  rare.update(s);
  rare.update(s);  // within the plain interval: not printed again
  const std::string plain_text = plain.str();
  EXPECT_EQ(std::count(plain_text.begin(), plain_text.end(), '\n'), 1);
  std::ostringstream tty;
  ProgressLine live(tty, true, 3600.0, 0.0);
  live.update(s);
  live.update(s);
  live.finish(s);
  const std::string tty_text = tty.str();
  EXPECT_EQ(std::count(tty_text.begin(), tty_text.end(), '\r'), 3);
  EXPECT_EQ(std::count(tty_text.begin(), tty_text.end(), '\n'), 1);
}
