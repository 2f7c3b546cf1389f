// The ensemble of DEM realisations (calibration/bed_ensemble.hpp) on small synthetic granseg DEM
// files with known fields, and `granseg calibrate` / `granseg compare` on several files:
//  - two files: every field is the record-by-record mean, the diffusion is the fit of the pooled
//    displacement sums (counts differ, so the pooled D is the count-weighted one);
//  - a file paired with itself gives the single file's fields and D (standard error not larger);
//  - a member whose bed starts a fraction of a bin higher is interpolated onto the first's grid;
//  - members of different cases, disagreeing times or displacement bins are refused; a shorter
//    member cuts the ensemble to the common records, with one line on the log;
//  - the commands take several files: seeds and paths in their outputs, dumps not mixed in;
//  - `granseg run` with report/realisations = 2 runs seeds 7 and 8 and writes the closure that
//    `granseg calibrate` on its two DEM files writes (one extra tiny DEM pair, a few seconds).
#include "calibration/bed_ensemble.hpp"
#include "calibration/closure_file.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;

// Profile bins of width 0.5 (DEM centres 0.25 + 0.5 j, j < 24); phi = 0.6 in bins 1..20, except
// bin 1 holds `edge_phi`: the half-peak crossing, the bed's bottom, is then at
// z_lo = 0.25 + 0.5 * 0.3 / edge_phi (0.5 for edge_phi = 0.6), the top at 10.5.
// C_L = offset + slope_k (z - 5) / 10 in bed coordinates z = z_DEM - z_lo, slope_k = -0.8 + 0.05 k
// at t_k = time_scale * k. vx = 1 + 0.1 z. Displacement sums as in test_heldout_scores.cpp:
// 4 bins (DEM centres 1.75 + 2.5 b by default), lags 1, 2, 4, var(dz) = 2 D tau + k tau^2.
constexpr std::size_t bins = 24, lags = 3, disp_bins = 4;
constexpr double curvature = 2e-4;
double measured(double D) { return D + curvature * 18.0 / 7.0; }  // the straight-line fit's D over tau = 1, 2, 4

struct Member {
  std::uint64_t seed = 1;
  double size_ratio = 1.5;
  Json dem_extra = Json::object();  // merged into the stored dem block (keys a realisation may change)
  std::size_t records = 11;
  double time_scale = 1.0;
  double edge_phi = 0.6;
  double offset = 0.5;
  double D = 0.01;
  double count = 200.0;
  std::vector<double> sum_times = {5.0};
  double disp_shift = 0.0;  // displacement bins moved up by this (DEM coordinates)
  double disp_width = 2.5;  // their spacing (centres 0.5 + disp_width (b + 1/2) + disp_shift)
  std::vector<double> lag_times = {1.0, 2.0, 4.0};
};

double z_lo_of(const Member& m) { return 0.25 + 0.5 * 0.3 / m.edge_phi; }
double c_of(const Member& m, double z_bed, std::size_t k) {
  return m.offset + (-0.8 + 0.05 * static_cast<double>(k)) * (z_bed - 5.0) / 10.0;
}
double vx_of(double z_bed) { return 1.0 + 0.1 * z_bed; }

Json stored_case(const Member& m) {
  Json dem = {{"mixture", {{"size_ratio", m.size_ratio}}}, {"walls", {{"velocity", 2.0}}}};
  dem.merge_patch(m.dem_extra);
  return {{"schema", 1},
          {"name", "ensemble"},
          {"seed", m.seed},
          {"dem", dem},
          {"report", {{"fit_fraction", 0.5}, {"cells", 40}}}};
}

void write_member(const fs::path& path, const Member& m) {
  H5File f = H5File::create(path.string());
  write_output_stamp(f, stored_case(m), m.seed);
  std::vector<double> z, times;
  std::vector<std::int64_t> steps;
  for (std::size_t j = 0; j < bins; ++j) z.push_back(0.25 + 0.5 * static_cast<double>(j));
  for (std::size_t k = 0; k < m.records; ++k) {
    times.push_back(m.time_scale * static_cast<double>(k));
    steps.push_back(static_cast<std::int64_t>(100 * k));
  }
  f.write("/observables/profiles/z", z);
  const auto field = [&](const std::string& name, auto value_of) {
    std::vector<double> v;
    for (std::size_t k = 0; k < m.records; ++k)
      for (std::size_t j = 0; j < bins; ++j) v.push_back(j >= 1 && j <= 20 ? value_of(k, j, z[j] - z_lo_of(m)) : 0.0);
    f.write("/observables/profiles/" + name + "/value", v, {m.records, bins});
    f.write("/observables/profiles/" + name + "/step", steps);
    f.write("/observables/profiles/" + name + "/time", times);
  };
  field("phi", [&](std::size_t, std::size_t j, double) { return j == 1 ? m.edge_phi : 0.6; });
  field("c", [&](std::size_t k, std::size_t, double zb) { return c_of(m, zb, k); });
  field("vx", [](std::size_t, std::size_t, double zb) { return vx_of(zb); });
  for (const char* name : {"shear_rate", "T", "p", "I"})
    field(name, [](std::size_t k, std::size_t, double zb) { return 0.1 + 0.01 * zb + 0.001 * static_cast<double>(k); });
  field("omega_L", [&](std::size_t, std::size_t, double) { return m.offset * 1e-3; });
  field("omega_S", [](std::size_t, std::size_t, double) { return 0.0; });
  const std::string base = "/observables/displacements";
  std::vector<double> dz;
  for (std::size_t b = 0; b < disp_bins; ++b)
    dz.push_back(0.5 + m.disp_width * (static_cast<double>(b) + 0.5) + m.disp_shift);
  f.write(base + "/z", dz);
  const std::vector<double>& tau = m.lag_times;
  f.write(base + "/lag_time", tau);
  std::vector<double> count, s1, s2;
  for (std::size_t r = 0; r < m.sum_times.size(); ++r)
    for (std::size_t sp = 0; sp < 2; ++sp)
      for (std::size_t l = 0; l < lags; ++l)
        for (std::size_t b = 0; b < disp_bins; ++b) {
          count.push_back(m.count);
          s1.push_back(0.0);
          s2.push_back(m.count * (2.0 * m.D * tau[l] + curvature * tau[l] * tau[l]));
        }
  const std::vector<std::size_t> shape = {m.sum_times.size(), 2, lags, disp_bins};
  f.write(base + "/count/value", count, shape);
  f.write(base + "/sum_dz/value", s1, shape);
  f.write(base + "/sum_dz2/value", s2, shape);
  f.write(base + "/count/time", m.sum_times);
}

class BedEnsemble : public granseg::testing::TempFolderTest {
 protected:
  std::string member(const std::string& name, const Member& m) const {
    write_member(dir / name, m);
    return (dir / name).string();
  }
  BedData ensemble(const std::vector<std::string>& paths, std::ostream* log = nullptr) const {
    return load_bed_ensemble(paths, BedScene{}, 0.5, 0.5, log);
  }
  // The InputError's message (empty when nothing was thrown).
  std::string refusal(const std::vector<std::string>& paths) const {
    try {
      ensemble(paths);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(BedEnsemble, OnePathIsExactlyTheSingleFile) {
  const std::string a = member("a.h5", {});
  const BedData single = load_bed_data(a, BedScene{}, 0.5, 0.5);
  const BedData one = ensemble({a});
  EXPECT_EQ(one.source, single.source);
  EXPECT_EQ(one.data_hash, single.data_hash);
  EXPECT_EQ(one.z, single.z);
  EXPECT_EQ(one.c, single.c);
  EXPECT_TRUE(one.member_c.empty());
  EXPECT_EQ(one.diffusion.D, single.diffusion.D);
  EXPECT_TRUE(one.seeds.empty());
}

TEST_F(BedEnsemble, TwoFilesGiveTheRecordByRecordMeanAndPooledDiffusion) {
  Member second;
  second.seed = 2;
  second.offset = 0.42;
  second.D = 0.03;
  second.count = 600.0;
  // What a realisation may change besides the seed.
  second.dem_extra = {{"threads", 2}, {"output", {{"checkpoint", {{"path", "elsewhere.h5"}}}}}};
  const std::string a = member("a.h5", {}), b = member("b.h5", second);
  const BedData mean = ensemble({a, b});
  const BedData first = load_bed_data(a, BedScene{}, 0.5, 0.5), other = load_bed_data(b, BedScene{}, 0.5, 0.5);
  ASSERT_EQ(mean.records(), 11u);
  ASSERT_EQ(mean.z, first.z);
  EXPECT_EQ(mean.H, first.H);
  EXPECT_EQ(mean.z_offset, first.z_offset);
  const std::size_t nb = mean.bins();
  for (std::size_t k = 0; k < mean.records(); ++k)
    for (std::size_t j = 0; j < nb; ++j) {
      const std::size_t i = k * nb + j;
      const double expected_c = 0.5 * (c_of(Member{}, mean.z[j], k) + c_of(second, mean.z[j], k));
      ASSERT_NEAR(mean.c[i], expected_c, 1e-12) << k << " " << j;
      for (auto field : {&BedData::phi, &BedData::vx, &BedData::shear_rate, &BedData::T, &BedData::p, &BedData::I,
                         &BedData::omega_L, &BedData::omega_S})
        ASSERT_NEAR((mean.*field)[i], 0.5 * ((first.*field)[i] + (other.*field)[i]), 1e-12) << k << " " << j;
    }
  EXPECT_NEAR(mean.omega_L[0], 0.5 * (0.5 + 0.42) * 1e-3, 1e-15);
  // Pooled sums: var(dz) per lag is the count-weighted mean, so D = (200 * 0.01 + 600 * 0.03) / 800.
  ASSERT_EQ(mean.diffusion.z.size(), disp_bins);
  for (std::size_t b = 0; b < disp_bins; ++b) {
    ASSERT_TRUE(mean.diffusion.identifiable[b]) << b;
    EXPECT_NEAR(mean.diffusion.D[b], measured(0.025), 1e-10) << b;
    EXPECT_EQ(mean.diffusion.samples[b], 2u * 3u * (200u + 600u)) << b;
  }
  EXPECT_EQ(mean.source, a + ", " + b);
  EXPECT_EQ(mean.seeds, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_NE(mean.data_hash, first.data_hash);
  EXPECT_NE(mean.data_hash, ensemble({b, a}).data_hash);  // the members' order is part of the data
}

TEST_F(BedEnsemble, AFilePairedWithItselfIsThatFile) {
  const std::string a = member("a.h5", {});
  const BedData single = load_bed_data(a, BedScene{}, 0.5, 0.5);
  const BedData pair = ensemble({a, a});
  EXPECT_EQ(pair.times, single.times);
  EXPECT_EQ(pair.z, single.z);
  for (auto field : {&BedData::c, &BedData::phi, &BedData::vx, &BedData::shear_rate, &BedData::T, &BedData::p,
                     &BedData::I, &BedData::omega_L, &BedData::omega_S})
    EXPECT_EQ(pair.*field, single.*field);
  ASSERT_EQ(pair.diffusion.D.size(), single.diffusion.D.size());
  ASSERT_FALSE(single.diffusion.D.empty());
  for (std::size_t b = 0; b < single.diffusion.D.size(); ++b) {
    ASSERT_TRUE(single.diffusion.identifiable[b]);
    EXPECT_DOUBLE_EQ(pair.diffusion.D[b], single.diffusion.D[b]) << b;
    EXPECT_GT(single.diffusion.D_error[b], 0.0) << b;  // the curvature leaves a residual
    EXPECT_LE(pair.diffusion.D_error[b], single.diffusion.D_error[b] * (1 + 1e-12)) << b;
    EXPECT_EQ(pair.diffusion.samples[b], 2 * single.diffusion.samples[b]) << b;
  }
}

TEST_F(BedEnsemble, AMemberWithAShiftedBedIsInterpolatedOntoTheFirstGrid) {
  Member shifted;
  shifted.seed = 2;
  shifted.edge_phi = 0.35;  // bed bottom at 0.25 + 0.15 / 0.35 = 0.679: 0.36 of a bin above the first's 0.5
  shifted.offset = 0.45;
  const std::string a = member("a.h5", {}), b = member("b.h5", shifted);
  const BedData other = load_bed_data(b, BedScene{}, 0.5, 0.5);
  const double delta = z_lo_of(shifted) - z_lo_of(Member{});
  ASSERT_NEAR(other.z_offset - 0.5, delta, 1e-12);
  ASSERT_GT(delta, 0.1);
  const BedData mean = ensemble({a, b});
  const std::size_t nb = mean.bins();
  ASSERT_EQ(nb, 20u);
  for (std::size_t k = 0; k < mean.records(); ++k)
    for (std::size_t j = 0; j < nb; ++j) {
      // The shifted member's bins sit at z - delta in the first's coordinates; between them its
      // linear profiles are exact, beyond its last bin they are held at the end value.
      const double zb = std::clamp(mean.z[j], other.z.front(), other.z.back());
      const std::size_t i = k * nb + j;
      ASSERT_NEAR(mean.c[i], 0.5 * (c_of(Member{}, mean.z[j], k) + c_of(shifted, zb, k)), 1e-12) << k << " " << j;
      // Each member's own C_L on the first grid, for the realisation spread of the comparison.
      ASSERT_EQ(mean.member_c.size(), 2u);
      ASSERT_NEAR(mean.member_c[0][i], c_of(Member{}, mean.z[j], k), 1e-12) << k << " " << j;
      ASSERT_NEAR(mean.member_c[1][i], c_of(shifted, zb, k), 1e-12) << k << " " << j;
      ASSERT_NEAR(mean.vx[i], 0.5 * (vx_of(mean.z[j]) + vx_of(zb)), 1e-12) << k << " " << j;
    }
}

TEST_F(BedEnsemble, MembersOfDifferentCasesAreRefusedNamingTheKey) {
  Member other_mixture;
  other_mixture.seed = 2;
  other_mixture.size_ratio = 1.8;
  const std::string a = member("a.h5", {}), b = member("b.h5", other_mixture);
  const std::string why = refusal({a, b});
  for (const std::string& part : {a, b, std::string("/parameters/case/dem/mixture/size_ratio"), std::string("1.8")})
    EXPECT_NE(why.find(part), std::string::npos) << "missing '" << part << "' in: " << why;
  Member other_run;
  other_run.dem_extra = {{"run", {{"shear_displacement", 50}}}};
  const std::string why_run = refusal({a, member("c.h5", other_run)});
  EXPECT_NE(why_run.find("/dem/run"), std::string::npos) << why_run;
  EXPECT_EQ(why_run.find("--pool-starts"), std::string::npos) << why_run;
  // Two starts of one mixture are not realisations: the message points to the pooling instead.
  Member other_start;
  other_start.dem_extra = {{"mixture", {{"start", "mixed"}}}};
  const std::string why_start = refusal({a, member("d.h5", other_start)});
  EXPECT_NE(why_start.find("/parameters/case/dem/mixture/start = \"mixed\""), std::string::npos) << why_start;
  EXPECT_NE(why_start.find("(absent)"), std::string::npos) << why_start;
  EXPECT_NE(why_start.find("--pool-starts fits one law to both"), std::string::npos) << why_start;
}

TEST_F(BedEnsemble, TimesThatDisagreeAreRefusedAndAShorterRunCutsTheEnsemble) {
  Member slower;
  slower.time_scale = 1.0 + 1e-6;
  const std::string a = member("a.h5", {});
  const std::string b = member("b.h5", slower);
  const std::string why = refusal({a, b});
  EXPECT_NE(why.find("/observables/profiles/phi/time[1]"), std::string::npos) << why;
  EXPECT_NE(why.find(a), std::string::npos) << why;

  // 11 and 8 records; both with displacement sums at t = 3, inside the cut ensemble's fit window
  // (t <= 3.5).
  Member longer, shorter;
  longer.sum_times = {3.0};
  shorter.records = 8;
  shorter.offset = 0.4;
  shorter.sum_times = {3.0};
  const std::string l = member("l.h5", longer), c = member("c.h5", shorter);
  std::ostringstream log;
  const BedData cut = ensemble({l, c}, &log);
  ASSERT_EQ(cut.records(), 8u);
  EXPECT_EQ(cut.times.back(), 7.0);
  const std::size_t nb = cut.bins();
  EXPECT_EQ(cut.c.size(), 8 * nb);
  ASSERT_EQ(cut.member_c.size(), 2u);
  for (const auto& own : cut.member_c) EXPECT_EQ(own.size(), 8 * nb);  // cut to the common records too
  for (std::size_t k = 0; k < 8; ++k)
    EXPECT_NEAR(cut.c[k * nb + 3], 0.5 * (c_of(Member{}, cut.z[3], k) + c_of(shorter, cut.z[3], k)), 1e-12) << k;
  const std::string note = log.str();
  EXPECT_EQ(std::count(note.begin(), note.end(), '\n'), 1) << note;
  EXPECT_NE(note.find("first 8 records"), std::string::npos) << note;
  EXPECT_EQ(cut.diffusion.z.size(), disp_bins);
  // a.h5's only sums, at t = 5, lie past that window: the members disagree on having sums there.
  EXPECT_NE(refusal({c, a}).find("/observables/displacements"), std::string::npos);
  Member three;
  three.records = 2;
  EXPECT_NE(refusal({a, member("e.h5", three)}).find("2 profile records"), std::string::npos);
}

// Realisations' displacement grids differ (the DEM fits them to each settled bed): a member's
// bin sums are split among the first's bins by overlap, the end bins open-ended. With the same
// var(dz) law in each member bin, a pooled bin's D is the count-weighted mean of the D's put in it.
TEST_F(BedEnsemble, DisplacementSumsOfShiftedBinsAreSplitByOverlap) {
  const std::string a = member("a.h5", {});  // D = 0.01, 200 per species and lag in each bin
  Member moved;
  moved.D = 0.03;
  const auto expect_pooled = [&](const BedData& pooled, const std::vector<double>& other_counts, const char* what) {
    ASSERT_EQ(pooled.diffusion.z.size(), disp_bins) << what;
    for (std::size_t b = 0; b < disp_bins; ++b) {
      const double n = 200.0 + other_counts[b];
      EXPECT_NEAR(pooled.diffusion.D[b], measured((200.0 * 0.01 + other_counts[b] * 0.03) / n), 1e-10) << what << b;
      // 2 species x 3 lags, each lag's total truncated to whole samples
      EXPECT_NEAR(static_cast<double>(pooled.diffusion.samples[b]), 6 * n, 3.0) << what << b;
    }
  };
  // A whole bin up: member bin b fills bin b + 1; its top two bins both land in the open top bin.
  moved.disp_shift = 2.5;
  expect_pooled(ensemble({a, member("whole.h5", moved)}), {0.0, 200.0, 200.0, 400.0}, "whole bin ");
  // Half a bin up: each member bin is shared half and half by two bins, its top bin all in the last.
  moved.disp_shift = 1.25;
  expect_pooled(ensemble({a, member("half.h5", moved)}), {100.0, 200.0, 200.0, 300.0}, "half bin ");
  // A grid 2.4 apart (bins [0, 2.4], [2.4, 4.8], ... above the bed bottom, against [0, 2.5], ...):
  // bin 0 all in bin 0, bin 1 0.1 / 2.4 in bin 0 and 2.3 / 2.4 in bin 1, and so on.
  moved.disp_shift = 0.0;
  moved.disp_width = 2.4;
  const double w = 200.0 / 2.4;
  expect_pooled(ensemble({a, member("coarse.h5", moved)}), {2.5 * w, 2.5 * w, 2.5 * w, 2.1 * w}, "coarser ");
}

TEST_F(BedEnsemble, DisplacementLagsOrSpacingsThatDifferAreRefused) {
  const std::string a = member("a.h5", {});
  Member lags;
  lags.lag_times = {1.0, 2.0, 8.0};
  const std::string why_lags = refusal({a, member("lags.h5", lags)});
  EXPECT_NE(why_lags.find("/observables/displacements/lag_time"), std::string::npos) << why_lags;
  Member wide;
  wide.disp_width = 3.5;  // 40 % wider bins: another bin_width, not another settled height
  const std::string why_wide = refusal({a, member("wide.h5", wide)});
  EXPECT_NE(why_wide.find("/observables/displacements/z"), std::string::npos) << why_wide;
  EXPECT_NE(why_wide.find("wide.h5"), std::string::npos) << why_wide;
}

// ---- the commands ----

using testing::CliResult;
using testing::run_granseg;

TEST_F(BedEnsemble, CalibrateRefusesDumpsMixedWithGransegFiles) {
  member("a.h5", {});
  Member other;
  other.size_ratio = 1.8;
  member("b.h5", other);
  std::ofstream(dir / "run.0.dump") << "ITEM: TIMESTEP\n0\n";
  CliResult r = run_granseg(dir, "calibrate a.h5 run.0.dump -o closure.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("run.0.dump"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot be mixed"), std::string::npos) << r.err;
  r = run_granseg(dir, "calibrate a.h5 missing.h5 -o closure.json");  // a typo, not a dump
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("missing.h5: no such file"), std::string::npos) << r.err;
  r = run_granseg(dir, "calibrate a.h5 b.h5 -o closure.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("/parameters/case/dem/mixture/size_ratio"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "closure.json"));
}

// The tiny run's DEM file paired with a copy of itself: the kinematic fits and the bed are the
// single file's, the settings list both files, and compare on the pair reproduces compare on the
// file. (The diffusion need not: a species' bin and lag holding one displacement has no variance
// and is left out of one file, but enters the pool with two, as it should for independent runs.)
TEST_F(BedEnsemble, CommandsOnTheTinyRunPairedWithItself) {
  const testing::TinyRun tiny = testing::tiny_run();
  ASSERT_TRUE(tiny.ok()) << tiny.run.err;
  fs::copy_file(tiny.report / "dem.h5", dir / "a.h5");
  fs::copy_file(tiny.report / "dem.h5", dir / "b.h5");
  CliResult r = run_granseg(dir, "calibrate a.h5 b.h5 -o pair.json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("2 realisations"), std::string::npos) << r.out;
  Json pair = read_closure_file((dir / "pair.json").string());
  Json single = read_closure_file((tiny.report / "closure.json").string());
  EXPECT_EQ(pair["settings"]["data"], Json::array({"a.h5", "b.h5"}));
  EXPECT_EQ(pair["settings"]["data_seeds"], Json::array({7, 7}));
  EXPECT_NE(pair["data_hash"], single["data_hash"]);
  for (const char* key : {"kinematics", "mixture"}) EXPECT_EQ(pair[key], single[key]) << key;
  for (const char* key : {"fit_window", "bed", "velocity", "velocity_with_floor", "temperature_law"})
    EXPECT_EQ(pair["fits"][key], single["fits"][key]) << key;
  for (const char* key : {"omega_L_shear_rate", "omega_L_temperature"}) {
    // The local fits sit under the key the readers (closure_predictions, steady_comparison) use.
    ASSERT_TRUE(single["fits"]["local_segregation"].contains(key)) << key;
    EXPECT_EQ(pair["fits"]["local_segregation"][key], single["fits"]["local_segregation"][key]) << key;
  }
  EXPECT_TRUE(pair["diffusion"]["quality"]["identifiable"].get<bool>());

  const std::string case_path = testing::shell_quote((tiny.folder / "case.json").string());
  r = run_granseg(dir, "compare " + case_path + " pair.json a.h5 b.h5 -o pair.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_granseg(dir, "compare " + case_path + " pair.json a.h5 -o one.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  const H5File on_pair = H5File::open_read((dir / "pair.h5").string());
  const H5File on_one = H5File::open_read((dir / "one.h5").string());
  EXPECT_EQ(on_pair.read_doubles("/comparison/dem/c"), on_one.read_doubles("/comparison/dem/c"));
  EXPECT_EQ(on_pair.read_doubles("/comparison/candidates/shear_rate/rms"),
            on_one.read_doubles("/comparison/candidates/shear_rate/rms"));
  const Json sources = Json::parse(on_pair.read_string("/comparison/sources"));
  EXPECT_EQ(sources["dem"], Json::array({"a.h5", "b.h5"}));
  EXPECT_EQ(sources["dem_seed"], Json::array({7, 7}));
  EXPECT_EQ(sources["dem_case_hash"].size(), 2u);
  EXPECT_EQ(sources["dem_realisations"], 2);
  EXPECT_TRUE(sources["same_data"].get<bool>());
  EXPECT_EQ(Json::parse(on_one.read_string("/comparison/sources"))["dem"], "a.h5");
  // Two realisations give no standard errors; three copies give errors of zero (no scatter).
  EXPECT_EQ(on_pair.read_ints("/comparison/dem/realisations"), std::vector<std::int64_t>{2});
  EXPECT_FALSE(on_pair.exists("/comparison/candidates/shear_rate/scores/skill_standard_error"));
  EXPECT_EQ(r.out.find("standard errors over"), std::string::npos) << r.out;
  fs::copy_file(tiny.report / "dem.h5", dir / "c.h5");
  r = run_granseg(dir, "compare " + case_path + " pair.json a.h5 b.h5 c.h5 -o three.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("standard errors over the 3 realisations"), std::string::npos) << r.out;
  const H5File on_three = H5File::open_read((dir / "three.h5").string());
  EXPECT_EQ(on_three.read_ints("/comparison/dem/realisations"), std::vector<std::int64_t>{3});
  for (const char* score : {"skill_standard_error", "dSI_dem_standard_error", "dSI_relative_error_standard_error"})
    EXPECT_EQ(on_three.read_doubles(std::string("/comparison/candidates/shear_rate/scores/") + score),
              std::vector<double>{0.0})
        << score;
}

// ---- granseg run with report/realisations ----

TEST_F(BedEnsemble, RunRefusesABadRealisationCount) {
  for (const Json& bad : {Json(0), Json(1.5), Json("2")}) {
    Json c = testing::tiny_case();
    c["report"]["realisations"] = bad;
    std::ofstream(dir / "case.json") << c.dump(2);
    const CliResult r = run_granseg(dir, "run case.json -o report");
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.err;
    EXPECT_NE(r.err.find("/report/realisations"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "report"));
  }
}

// Two tiny realisations: seeds 7 and 8 in dem.h5 and dem_2.h5 (each stores its own), and the
// run's closure is the one `granseg calibrate` writes for the two files.
TEST_F(BedEnsemble, RunWithTwoRealisationsCalibratesOnTheirMean) {
  Json c = testing::tiny_case();
  c["report"]["realisations"] = 2;
  c["report"]["plots"] = false;
  std::ofstream(dir / "case.json") << c.dump(2);
  CliResult r = run_granseg(dir, "run case.json -o report --threads 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("DEM realisation 2 of 2 (seed 8)"), std::string::npos) << r.err;
  for (const auto& [name, seed] : {std::pair<const char*, int>{"dem.h5", 7}, {"dem_2.h5", 8}}) {
    const H5File f = H5File::open_read((dir / "report" / name).string());
    EXPECT_EQ(f.read_ints("/parameters/seed").at(0), seed) << name;
    const Json stored = read_stamped_case(f);
    EXPECT_EQ(stored["seed"], seed) << name;
    EXPECT_EQ(stored["report"]["realisations"], 2) << name;
  }
  const Json summary = read_json_file((dir / "report" / "summary.json").string());
  EXPECT_EQ(summary["realisations"], 2);
  EXPECT_EQ(summary["dem_seeds"], Json::array({7, 8}));
  const Json sources =
      Json::parse(H5File::open_read((dir / "report" / "comparison.h5").string()).read_string("/comparison/sources"));
  EXPECT_EQ(sources["dem"], Json::array({"dem.h5", "dem_2.h5"}));
  EXPECT_EQ(sources["dem_seed"], Json::array({7, 8}));

  r = run_granseg(dir, "calibrate report/dem.h5 report/dem_2.h5 -o closure.json");
  ASSERT_EQ(r.status, 0) << r.err;
  Json mine = read_closure_file((dir / "closure.json").string());
  Json run = read_closure_file((dir / "report" / "closure.json").string());
  EXPECT_EQ(mine["settings"]["data_seeds"], Json::array({7, 8}));
  mine["settings"].erase("data");
  mine["settings"].erase("data_seeds");
  mine.erase("provenance");
  run.erase("provenance");
  EXPECT_EQ(mine, run) << "calibrate on the two files and run with two realisations disagree";
  // Not either realisation alone: the fitted numbers (kinematic tables from the mean profiles,
  // segregation and diffusion parameters) differ from those of each file calibrated by itself.
  for (const char* single : {"dem.h5", "dem_2.h5"}) {
    r = run_granseg(dir, std::string("calibrate report/") + single + " -o single.json");
    ASSERT_EQ(r.status, 0) << r.err;
    const Json one = read_closure_file((dir / "single.json").string());
    EXPECT_NE(one["kinematics"], run["kinematics"]) << single;
    EXPECT_NE(one["segregation"]["parameters"], run["segregation"]["parameters"]) << single;
    EXPECT_NE(one["diffusion"]["parameters"], run["diffusion"]["parameters"]) << single;
  }
}

}  // namespace
}  // namespace granseg::calibration
