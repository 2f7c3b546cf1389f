// `granseg compare` and `granseg calibrate` on granseg DEM HDF5 files, through the real
// executable. Two kinds of data:
//  - a synthetic DEM file written here, with a known bed and C_L(z, t) linear in z, and a
//    closure whose shear rate is ~0 so that every law's prediction stays at its start profile:
//    then RMS(t), SI(t), persistence, skill and dSI follow in closed form and are computed here
//    independently of the library;
//  - the shared tiny `granseg run` (tiny_run_cache.hpp): compare must reproduce the run's own
//    comparison, and calibrate on the run's dem.h5 must reproduce the run's closure.json.
// Bad input of either command: exit 2, one message naming the file and key or dataset, and no
// output file left behind.
#include "calibration/closure_file.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "common/provenance.hpp"
#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include "calibration/segregation_laws.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::run_granseg;

// ---- the synthetic DEM file ----
// Bins of width 0.5 (centres 0.25 + 0.5 j, j < 24). phi = 0.6 in bins 1..20, 0 elsewhere, so the
// half-peak crossings are at z = 0.5 and 10.5: a bed of H = 10 whose bins sit at 0.25 .. 9.75
// (bed coordinates). C_L = 0.5 + a_k (z - 5) / 10 with a_k = -0.8 + 0.05 k, at t_k = 0.5 k.
constexpr std::size_t synthetic_bins = 24;
constexpr double synthetic_H = 10.0;
double slope_at(std::size_t k) { return -0.8 + 0.05 * static_cast<double>(k); }
double synthetic_c(double z_bed, std::size_t k) { return 0.5 + slope_at(k) * (z_bed - 5.0) / 10.0; }

struct SyntheticOptions {
  std::size_t records = 12;
  double R = 1.5;
  bool profiles = true;
  bool nan_in_c = false;
};

Json synthetic_case(double R) {
  return {{"schema", 1},
          {"name", "synthetic"},
          {"seed", 3},
          {"dem", {{"mixture", {{"size_ratio", R}}}, {"walls", {{"velocity", 2.0}}}}},
          {"report", {{"fit_fraction", 0.5}, {"cells", 40}}}};
}

void write_synthetic_dem(const fs::path& path, const SyntheticOptions& o = {}) {
  H5File f = H5File::create(path.string());
  write_output_stamp(f, synthetic_case(o.R), 3);
  if (!o.profiles) {
    f.write("/observables/scalars/si/value", std::vector<double>{0.0, 0.1});
    return;
  }
  std::vector<double> z;
  for (std::size_t j = 0; j < synthetic_bins; ++j) z.push_back(0.25 + 0.5 * static_cast<double>(j));
  f.write("/observables/profiles/z", z);
  std::vector<std::int64_t> steps;
  std::vector<double> times;
  for (std::size_t k = 0; k < o.records; ++k) {
    steps.push_back(static_cast<std::int64_t>(100 * k));
    times.push_back(0.5 * static_cast<double>(k));
  }
  const auto field = [&](const std::string& name, auto value_of) {
    std::vector<double> v;
    for (std::size_t k = 0; k < o.records; ++k)
      for (std::size_t j = 0; j < synthetic_bins; ++j) v.push_back(value_of(k, j, z[j] - 0.5));
    const std::string base = "/observables/profiles/" + name;
    f.write(base + "/value", v, {o.records, synthetic_bins});
    f.write(base + "/step", steps);
    f.write(base + "/time", times);
  };
  const auto in_bed = [](std::size_t j) { return j >= 1 && j <= 20; };
  field("phi", [&](std::size_t, std::size_t j, double) { return in_bed(j) ? 0.6 : 0.0; });
  field("c", [&](std::size_t k, std::size_t j, double zb) {
    if (o.nan_in_c && k == 3 && j == 2) return std::numeric_limits<double>::quiet_NaN();
    return in_bed(j) ? synthetic_c(zb, k) : 0.0;
  });
  field("vx", [](std::size_t, std::size_t, double zb) { return 2.0 * std::exp(-std::max(zb, 0.0)); });
  field("shear_rate", [](std::size_t, std::size_t, double zb) { return 2.0 * std::exp(-std::max(zb, 0.0)); });
  field("T", [](std::size_t, std::size_t, double) { return 0.01; });
  field("p", [](std::size_t, std::size_t, double zb) { return 1.0 + 0.5 * (10.0 - zb); });
  field("I", [](std::size_t, std::size_t, double) { return 0.1; });
  field("omega_L", [](std::size_t, std::size_t, double) { return 0.0; });
  field("omega_S", [](std::size_t, std::size_t, double) { return 0.0; });
}

// A closure (as `granseg calibrate` on LAMMPS dumps writes it: no fits/continuum) with a shear
// rate of 1e-9: over t = 5.5 every law moves C_L by ~1e-9, so its prediction is its start.
Json frozen_closure(double H = synthetic_H, double R = 1.5) {
  const auto fit = [](const std::string& model, std::vector<FittedParameter> p) {
    FitResult f;
    f.model = model;
    f.parameters = std::move(p);
    f.covariance.assign(f.parameters.size() * f.parameters.size(), 0.0);
    for (std::size_t k = 0; k < f.parameters.size(); ++k) f.covariance[k * f.parameters.size() + k] = 1e-6;
    f.n = 50;
    f.rss = 1.0;
    f.r_squared = 0.9;
    f.aic = -100;
    f.identifiable = true;
    return f;
  };
  ClosureContent c;
  c.d_S = 1.0;
  c.R = R;
  c.H = H;
  c.segregation_law = "shear_rate";
  c.segregation = fit("q = S gdot", {{"S", "d_S", 0.1, 0.01}});
  c.diffusion_law = "shear_rate";
  c.diffusion = fit("D = A gdot dbar^2", {{"A", "1", 0.042, 0.004}});
  c.shear_rate = {{0.0, H}, {1e-9, 1e-9}};
  c.temperature = {{0.0, H}, {1e-18, 1e-18}};
  c.pressure = {{0.0, H}, {6.0, 1.0}};
  c.solid_fraction = {{0.0, H}, {0.6, 0.6}};
  FitResult temperature = fit("q = S_T sqrt(T)", {{"S_T", "1", 0.2, 0.02}});
  temperature.aic = -90;
  c.fits = {{"bed", {{"U", 2.0}}},
            {"local_segregation", {{"shear_rate", c.segregation.to_json()}, {"temperature", temperature.to_json()}}}};
  c.data_hash = hash_text("synthetic");
  c.settings = {{"source", "test"}};
  return make_closure_json(c);
}

// The independent side: cell centres of a uniform grid over [0, H], the DEM profile there (linear
// interpolation between bed bins, clamped at the end bins), SI and RMS.
std::vector<double> centres(std::size_t n, double H) {
  std::vector<double> z;
  for (std::size_t i = 0; i < n; ++i) z.push_back(H * (static_cast<double>(i) + 0.5) / static_cast<double>(n));
  return z;
}
std::vector<double> dem_on_cells(const std::vector<double>& z, std::size_t k) {
  std::vector<double> c;
  for (double zc : z) c.push_back(synthetic_c(std::clamp(zc, 0.25, 9.75), k));
  return c;
}
double si_of(const std::vector<double>& z, const std::vector<double>& c, double H) {
  double l = 0, s = 0, zl = 0, zs = 0;
  for (std::size_t i = 0; i < z.size(); ++i) {
    l += c[i];
    s += 1 - c[i];
    zl += c[i] * z[i];
    zs += (1 - c[i]) * z[i];
  }
  return 2 * (zl / l - zs / s) / H;
}
double rms_of(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(a.size()));
}

class CompareCommand : public granseg::testing::TempFolderTest {
 protected:
  void write_json(const std::string& name, const Json& j) const { std::ofstream(dir / name) << j.dump(2); }
  // Exit 2, the message holds every fragment, and no output (nor a temporary of it) is left.
  void expect_input_error(const std::string& args, const std::vector<std::string>& fragments,
                          const std::string& output) const {
    const CliResult r = run_granseg(dir, args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    for (const auto& f : fragments)
      EXPECT_NE(r.err.find(f), std::string::npos) << "missing '" << f << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(dir / output)) << output;
    for (const auto& entry : fs::directory_iterator(dir))
      EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos) << entry.path();
  }
};

TEST_F(CompareCommand, FrozenPredictionsMatchTheClosedForm) {
  write_synthetic_dem(dir / "dem.h5");
  write_json("closure.json", frozen_closure());
  write_json("case.json", synthetic_case(1.5));
  const CliResult r = run_granseg(dir, "compare case.json closure.json dem.h5 -o cmp.h5 --per-time");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("temperature"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("end of fit window"), std::string::npos) << r.out;

  const std::size_t records = 12, n = 40, from = 5;  // t <= 0.5 * 5.5: records 0..5 fit the laws
  const auto z = centres(n, synthetic_H);
  std::vector<std::vector<double>> dem;
  for (std::size_t k = 0; k < records; ++k) dem.push_back(dem_on_cells(z, k));
  double persistence = 0, free_held = 0;
  for (std::size_t k = from + 1; k < records; ++k) {
    persistence += std::pow(rms_of(dem[from], dem[k]), 2);
    free_held += std::pow(rms_of(dem[0], dem[k]), 2);
  }
  persistence = std::sqrt(persistence / 6);
  free_held = std::sqrt(free_held / 6);
  const double si_dem_change = si_of(z, dem[records - 1], synthetic_H) - si_of(z, dem[from], synthetic_H);

  const H5File f = H5File::open_read((dir / "cmp.h5").string());
  EXPECT_EQ(f.read_ints("/parameters/seed").at(0), 3);
  EXPECT_FALSE(f.read_string("/provenance/json").empty());
  EXPECT_EQ(read_stamped_case(f)["report"]["cells"], 40);
  EXPECT_EQ(Json::parse(f.read_string("/comparison/sources"))["candidates_from"], "fits/local_segregation");
  EXPECT_EQ(f.read_ints("/comparison/fit_records").at(0), 6);
  const auto dem_c = f.read_doubles("/comparison/dem/c");
  const auto dem_si = f.read_doubles("/comparison/dem/SI");
  for (std::size_t k = 0; k < records; ++k) {
    EXPECT_NEAR(dem_si[k], si_of(z, dem[k], synthetic_H), 1e-12) << k;
    for (std::size_t i = 0; i < n; ++i) ASSERT_NEAR(dem_c[k * n + i], dem[k][i], 1e-12) << k << " " << i;
  }
  // The frozen closure is not quite frozen: gdot = 1e-9 moves the profile by S gdot t <= 5.5e-10
  // over the run, and the continuum forecast drifts by that (up to 2e-10 in SI and RMS measured,
  // 1.2e-9 in the skills, which divide by RMS differences of 0.01-0.1).
  const double frozen = 1e-9, frozen_ratio = 5e-9;
  for (const std::string law : {"shear_rate", "temperature"}) {
    const std::string base = "/comparison/candidates/" + law;
    const auto rms = f.read_doubles(base + "/rms");
    const auto si = f.read_doubles(base + "/SI");
    ASSERT_EQ(rms.size(), records) << law;
    for (std::size_t k = 0; k < records; ++k) {
      EXPECT_NEAR(rms[k], rms_of(dem[0], dem[k]), frozen) << law << " record " << k;
      EXPECT_NEAR(si[k], si_of(z, dem[0], synthetic_H), frozen) << law << " record " << k;
    }
    const auto score = [&](const char* name) { return f.read_doubles(base + "/scores/" + name).at(0); };
    EXPECT_NEAR(score("persistence_rms"), persistence, 1e-12) << law;
    EXPECT_NEAR(score("heldout_rms"), persistence, frozen) << law;  // a frozen forecast is persistence
    EXPECT_NEAR(score("skill"), 0.0, frozen_ratio) << law;
    EXPECT_NEAR(score("skill_free_run"), 1 - free_held / persistence, frozen_ratio) << law;
    EXPECT_NEAR(score("dSI_dem"), si_dem_change, 1e-12) << law;
    EXPECT_NEAR(score("dSI_model"), 0.0, frozen) << law;
    EXPECT_NEAR(score("dSI_relative_error"), 1.0, frozen_ratio) << law;
    EXPECT_NEAR(score("rms_last"), rms_of(dem[0], dem[records - 1]), frozen) << law;
  }
  EXPECT_EQ(f.read_doubles("/comparison/candidates/temperature/scores/aic_fit_window").at(0), -90.0);
}

TEST_F(CompareCommand, BadInputIsNamedAndLeavesNoComparison) {
  write_synthetic_dem(dir / "dem.h5");
  write_json("closure.json", frozen_closure());
  write_json("case.json", synthetic_case(1.5));
  write_json("closure_R2.json", frozen_closure(synthetic_H, 2.0));
  expect_input_error("compare case.json closure_R2.json dem.h5 -o cmp.h5", {"closure_R2.json", "/mixture/R", "R = 2"},
                     "cmp.h5");
  write_json("closure_H.json", frozen_closure(20.0));
  expect_input_error("compare case.json closure_H.json dem.h5 -o cmp.h5", {"closure_H.json", "/mixture/H"}, "cmp.h5");
  write_synthetic_dem(dir / "no_profiles.h5", {.profiles = false});
  expect_input_error("compare case.json closure.json no_profiles.h5 -o cmp.h5",
                     {"no_profiles.h5", "/observables/profiles/z"}, "cmp.h5");
  write_synthetic_dem(dir / "short.h5", {.records = 2});
  expect_input_error("compare case.json closure.json short.h5 -o cmp.h5",
                     {"short.h5", "/observables/profiles/phi", "2 profile records"}, "cmp.h5");
  write_json("case_R.json", synthetic_case(1.8));
  expect_input_error("compare case_R.json closure.json dem.h5 -o cmp.h5",
                     {"case_R.json", "/dem/mixture/size_ratio", "dem.h5"}, "cmp.h5");
  Json only_kinematic = synthetic_case(1.5);
  only_kinematic["report"]["candidates"] = Json::array({"kinematic"});
  write_json("case_kinematic.json", only_kinematic);
  expect_input_error("compare case_kinematic.json closure.json dem.h5 -o cmp.h5",
                     {"/report/candidates/0", "kinematic", "closure.json"}, "cmp.h5");
  Json broken = frozen_closure();
  broken["segregation"]["parameters"].erase("S");
  write_json("broken.json", broken);
  expect_input_error("compare case.json broken.json dem.h5 -o cmp.h5", {"broken.json", "/segregation/parameters/S"},
                     "cmp.h5");
  expect_input_error("compare case.json closure.json dem.h5 -o missing/cmp.h5", {"-o missing/cmp.h5"}, "missing");
  expect_input_error("compare case.json closure.json closure.json -o cmp.h5", {"closure.json", "not an HDF5 file"},
                     "cmp.h5");
}

TEST_F(CompareCommand, CalibrateRejectsBadGransegFiles) {
  write_synthetic_dem(dir / "dem.h5");
  write_synthetic_dem(dir / "nan.h5", {.nan_in_c = true});
  expect_input_error("calibrate nan.h5 -o closure.json", {"nan.h5", "/observables/profiles/c/value[3][2]"},
                     "closure.json");
  write_synthetic_dem(dir / "no_profiles.h5", {.profiles = false});
  expect_input_error("calibrate no_profiles.h5 -o closure.json", {"no_profiles.h5", "/observables/profiles/z"},
                     "closure.json");
  write_synthetic_dem(dir / "short.h5", {.records = 2});
  expect_input_error("calibrate short.h5 -o closure.json", {"short.h5", "2 profile records"}, "closure.json");
  {
    H5File plain = H5File::create((dir / "plain.h5").string());
    plain.write("/x", std::vector<double>{1.0});
  }
  expect_input_error("calibrate plain.h5 -o closure.json", {"plain.h5", "not a granseg output"}, "closure.json");
  // Several granseg files are an ensemble (test_bed_ensemble.cpp); each member is checked as one file is.
  expect_input_error("calibrate dem.h5 short.h5 -o closure.json", {"short.h5", "2 profile records"}, "closure.json");
  expect_input_error("calibrate dem.h5 --types small=1,large=2 -o closure.json",
                     {"--types", "applies to LAMMPS dumps", "dem.h5"}, "closure.json");
  Json bad_case = synthetic_case(1.5);
  bad_case["report"]["cells"] = 3;
  write_json("bad_case.json", bad_case);
  expect_input_error("calibrate dem.h5 --case bad_case.json -o closure.json", {"bad_case.json", "/report/cells"},
                     "closure.json");
}

// ---- on the tiny run's data ----

class CompareTinyRun : public CompareCommand {
 protected:
  void SetUp() override {
    CompareCommand::SetUp();
    tiny = testing::tiny_run();
    ASSERT_TRUE(tiny.ok()) << tiny.run.err;
  }
  testing::TinyRun tiny;
};

TEST_F(CompareTinyRun, CompareReproducesTheRunsComparison) {
  const fs::path report = tiny.report;
  const CliResult r = run_granseg(dir, "compare " + testing::shell_quote((tiny.folder / "case.json").string()) + " " +
                                           testing::shell_quote((report / "closure.json").string()) + " " +
                                           testing::shell_quote((report / "dem.h5").string()) + " -o cmp.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  const Json summary = read_json_file((report / "summary.json").string());
  const H5File mine = H5File::open_read((dir / "cmp.h5").string());
  const H5File run = H5File::open_read((report / "comparison.h5").string());
  const auto dem_c = mine.read_doubles("/comparison/dem/c");
  EXPECT_EQ(dem_c, run.read_doubles("/comparison/dem/c"));
  const std::size_t n = mine.read_doubles("/comparison/z").size();
  const std::size_t records = dem_c.size() / n;
  const std::size_t from = static_cast<std::size_t>(summary["fit_records"].get<long>()) - 1;
  // Every candidate of the table, with no list of them here: a new row is compared as it is added.
  ASSERT_EQ(summary["laws"].size(), segregation_laws().size());
  for (const auto& [law, scores] : summary["laws"].items()) {
    const std::string base = "/comparison/candidates/" + law;
    const auto c = mine.read_doubles(base + "/c");
    EXPECT_EQ(c, run.read_doubles(base + "/c")) << law;
    // RMS(t) and the held-out numbers again from the profiles alone.
    const auto rms = mine.read_doubles(base + "/rms");
    double persistence = 0;
    for (std::size_t k = 0; k < records; ++k) {
      const std::vector<double> model(c.begin() + k * n, c.begin() + (k + 1) * n);
      const std::vector<double> dem(dem_c.begin() + k * n, dem_c.begin() + (k + 1) * n);
      EXPECT_NEAR(rms[k], rms_of(model, dem), 1e-14) << law << " " << k;
      const std::vector<double> held(dem_c.begin() + from * n, dem_c.begin() + (from + 1) * n);
      if (k > from) persistence += std::pow(rms_of(held, dem), 2);
    }
    persistence = std::sqrt(persistence / static_cast<double>(records - 1 - from));
    const auto score = [&](const char* name) { return mine.read_doubles(base + "/scores/" + name).at(0); };
    EXPECT_NEAR(score("persistence_rms"), persistence, 1e-14) << law;
    EXPECT_NEAR(score("rms_last"), rms.back(), 0) << law;
    for (const char* key : {"rms_last", "si_rms", "si_max", "heldout_rms", "persistence_rms", "skill", "dSI_dem",
                            "dSI_model", "dSI_relative_error"})
      EXPECT_DOUBLE_EQ(score(key), scores[key].get<double>()) << law << " " << key;
  }
}

TEST_F(CompareTinyRun, CalibrateOnTheRunsDemFileWritesTheRunsClosure) {
  // Named like a dump on purpose: the HDF5 signature, not the name, makes it a granseg file.
  fs::copy_file(tiny.report / "dem.h5", dir / "run.lammpstrj");
  const CliResult r = run_granseg(dir, "calibrate run.lammpstrj -o closure.json");
  ASSERT_EQ(r.status, 0) << r.err;
  Json mine = read_closure_file((dir / "closure.json").string());
  Json run = read_closure_file((tiny.report / "closure.json").string());
  EXPECT_EQ(mine["settings"]["data"], Json::array({"run.lammpstrj"}));
  mine["settings"].erase("data");
  mine.erase("provenance");
  run.erase("provenance");
  EXPECT_EQ(mine, run) << "calibrate and run disagree on the same DEM data";
  EXPECT_EQ(mine["data_hash"], run["data_hash"]);
}

}  // namespace
}  // namespace granseg::calibration
