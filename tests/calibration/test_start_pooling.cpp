#include "calibration/start_pooling.hpp"

#include "calibration/closure_file.hpp"
#include "calibration/inverse_fit.hpp"
#include "calibration/segregation_laws.hpp"
#include "common/errors.hpp"
#include "shear_band_case.hpp"
#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>

namespace granseg::calibration {
namespace {

continuum::ContinuumCase base_case() { return testing::shear_band_case(1.5); }

// One start of a mixture whose C_L(z, t) the shear_rate law makes at S: from a mixed start
// (C_L = 0.5 with a ripple) or an inverse one (large grains below), on 25 bins at 11 times over
// 400 time units, plus Gaussian noise of 0.005 (cut symmetrically near 0 and 1, so unbiased);
// calibrated as a start's own calibration would be, with its own inverse fit of the law.
struct Start {
  std::string name;
  BedData bed;
  Calibration cal;
  dem::SceneConfig scene;
  CalibratedMixture view() const { return {name, &bed, &cal, &scene}; }
};

std::unique_ptr<Start> make_start(const std::string& name, bool inverse, double S, unsigned seed, double R = 1.5) {
  const SegregationLaw& law = find_segregation_law("shear_rate", "/");
  auto s = std::make_unique<Start>();
  s->name = name;
  s->scene.mixture.mass_ratio = 1.0;
  s->scene.mixture.size_ratio = R;
  continuum::ContinuumCase base = base_case();
  base.R = R;
  const std::size_t records = 11, bins = 25;
  ObservedProfiles obs;
  for (std::size_t b = 0; b < bins; ++b) obs.z.push_back(0.5 + static_cast<double>(b));
  for (std::size_t k = 0; k < records; ++k) obs.times.push_back(40.0 * static_cast<double>(k));
  obs.c.assign(records * bins, 0.0);
  for (std::size_t b = 0; b < bins; ++b)
    obs.c[b] = inverse ? (obs.z[b] < 12.5 ? 0.8 : 0.2) + 0.02 * std::sin(obs.z[b]) : 0.5 + 0.03 * std::sin(obs.z[b]);
  const auto clean = predict_observed(law.continuum_case(base, {S}), obs, records - 1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.005);
  for (std::size_t i = bins; i < obs.c.size(); ++i) {
    const double room = std::min(clean[i], 1.0 - clean[i]);
    double e = noise(rng);
    while (std::abs(e) > room) e = noise(rng);
    obs.c[i] = clean[i] + e;
  }
  s->bed.R = R;
  s->bed.H = base.H;
  s->bed.times = obs.times;
  s->bed.z = obs.z;
  s->bed.c = obs.c;
  const InverseFit own = fit_inverse(base, obs, law);
  s->cal.fit_records = records;
  s->cal.candidates.push_back({"shear_rate", own.fit, law.continuum_case(base, own.values), own.values, law.help});
  s->cal.preferred = "shear_rate";
  return s;
}

TEST(StartPooling, OneLawFromTwoStartsOfOneTruthRecoversItAndAgrees) {
  const auto mixed = make_start("mixed", false, 0.3, 1);
  const auto inverse = make_start("inverse", true, 0.3, 2);
  const StartPooling p = pool_starts({mixed->view(), inverse->view()});
  ASSERT_EQ(p.preferred, "shear_rate");
  const PooledLaw& law = p.preferred_law();
  ASSERT_TRUE(law.pooled()) << law.skipped;
  const FittedParameter& S = law.joint.fit.parameters.front();
  // Within 3 of its own standard errors of the truth (Gaussian noise, exact model).
  EXPECT_NEAR(S.value, 0.3, 3.0 * S.standard_error);
  // One S explains both starts: the separate fits' extra parameter buys less than its AIC cost.
  EXPECT_LT(law.delta_aic, 0.0);
  EXPECT_TRUE(p.agree) << p.verdict;
  ASSERT_EQ(law.difference_errors.size(), 1u);
  EXPECT_LT(law.difference_errors[0], 3.0);
  // Each start predicted from the other's fit does about as well as its own fit (noise 0.005).
  for (std::size_t j = 0; j < 2; ++j) {
    ASSERT_TRUE(std::isfinite(law.held_out_rms[j]));
    EXPECT_LT(law.held_out_rms[j], 1.5 * law.own_rms[j]);
  }
}

TEST(StartPooling, StartsOfDifferentTruthsAreSaidToDisagree) {
  const auto mixed = make_start("mixed", false, 0.3, 1);
  const auto inverse = make_start("inverse", true, 0.45, 2);
  const StartPooling p = pool_starts({mixed->view(), inverse->view()});
  const PooledLaw& law = p.preferred_law();
  ASSERT_TRUE(law.pooled()) << law.skipped;
  EXPECT_GT(law.delta_aic, 10.0);  // S differs by 50 %, hundreds of errors: decisively two values
  EXPECT_FALSE(p.agree);
  EXPECT_NE(p.verdict.find("do not agree"), std::string::npos) << p.verdict;
  EXPECT_GT(law.difference_errors[0], 10.0);
  const double S = law.joint.fit.parameters.front().value;
  EXPECT_GT(S, 0.3);  // the pooled value lies between the two truths
  EXPECT_LT(S, 0.45);
}

TEST(StartPooling, PooledCalibrationRunsWithTheJointValuesUnderTheLawsOwnNames) {
  const auto mixed = make_start("mixed", false, 0.3, 1);
  const auto inverse = make_start("inverse", true, 0.45, 2);
  const StartPooling p = pool_starts({mixed->view(), inverse->view()});
  const Calibration cal = pooled_calibration(p, mixed->cal);
  ASSERT_EQ(cal.candidates.size(), 1u);
  const Candidate& c = cal.candidates.front();
  EXPECT_EQ(cal.preferred, "shear_rate");
  EXPECT_EQ(c.fit.parameters.front().name, "S");
  EXPECT_DOUBLE_EQ(c.values.front(), p.preferred_law().joint.fit.parameters.front().value);
  ASSERT_EQ(c.spec.segregation.size(), 1u);
  EXPECT_DOUBLE_EQ(c.spec.segregation.front().parameters.front(), c.values.front());
  EXPECT_NE(c.values.front(), mixed->cal.candidates.front().values.front());  // not the start's own
  const Json j = p.to_json();
  EXPECT_EQ(j["preferred"], "shear_rate");
  EXPECT_EQ(j["laws"]["shear_rate"]["starts"].size(), 2u);
}

TEST(StartPooling, RefusesOneStartAndStartsOfDifferentMixtures) {
  const auto mixed = make_start("mixed", false, 0.3, 1);
  EXPECT_THROW(pool_starts({mixed->view()}), InputError);
  const auto other = make_start("other_R", true, 0.3, 2, 2.0);
  try {
    pool_starts({mixed->view(), other->view()});
    FAIL() << "starts of different R were pooled";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'other_R' has R = 2"), std::string::npos) << e.what();
  }
}

TEST(StartPooling, StartsMustBeOneCaseButForSeedAndStart) {
  const Json a = {
      {"schema", 1},
      {"seed", 1},
      {"dem", {{"mixture", {{"start", "mixed"}, {"size_ratio", 1.5}}}, {"run", {{"shear_displacement", 8000}}}}}};
  Json b = a;
  b["seed"] = 7;
  b["dem"]["mixture"]["start"] = "inverse";
  b["dem"]["run"] = {{"shear_displacement", 12000}};  // the inverse start runs longer
  EXPECT_NO_THROW(require_starts_of_one_case({"a.h5", "b.h5"}, {a, b}));
  b["dem"]["mixture"]["size_ratio"] = 2.0;
  try {
    require_starts_of_one_case({"a.h5", "b.h5"}, {a, b});
    FAIL() << "different size ratios passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.h5: /parameters/case/dem/mixture/size_ratio = 2.0"), std::string::npos)
        << e.what();
  }
}

// ---- granseg calibrate --pool-starts, through the executable ----

using PoolStartsCommand = granseg::testing::TempFolderTest;
using testing::CliResult;
using testing::run_granseg;
namespace fs = std::filesystem;

// The tiny run's DEM file pooled with a copy of itself: the closure validates, names the pooled
// law, carries the pooling (both starts, the verdict) and runs in compare.
TEST_F(PoolStartsCommand, TheTinyRunPooledWithItself) {
  const testing::TinyRun tiny = testing::tiny_run();
  ASSERT_TRUE(tiny.ok()) << tiny.run.err;
  fs::copy_file(tiny.report / "dem.h5", dir / "a.h5");
  fs::copy_file(tiny.report / "dem.h5", dir / "b.h5");
  CliResult r = run_granseg(dir, "calibrate a.h5 b.h5 --pool-starts -o pooled.json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("2 starts pooled"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pooled law "), std::string::npos) << r.out;
  const Json closure = read_closure_file((dir / "pooled.json").string());
  const Json& pooling = closure["fits"]["start_pooling"];
  EXPECT_EQ(pooling["starts"], Json::array({"a.h5", "b.h5"}));
  EXPECT_EQ(closure["segregation"]["law"], pooling["preferred"]);
  EXPECT_EQ(closure["settings"]["pool_starts"], true);
  // A start pooled with itself: one law fits both exactly as well as one fit each.
  const Json& law = pooling["laws"][pooling["preferred"].get<std::string>()];
  EXPECT_LT(law["delta_aic"].get<double>(), 0.0);
  const std::string case_path = testing::shell_quote((tiny.folder / "case.json").string());
  r = run_granseg(dir, "compare " + case_path + " pooled.json a.h5 -o cmp.h5");
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST_F(PoolStartsCommand, OneFileOrDumpsAreRefusedWithoutOutput) {
  const testing::TinyRun tiny = testing::tiny_run();
  ASSERT_TRUE(tiny.ok()) << tiny.run.err;
  fs::copy_file(tiny.report / "dem.h5", dir / "a.h5");
  CliResult r = run_granseg(dir, "calibrate a.h5 --pool-starts -o pooled.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--pool-starts needs at least two"), std::string::npos) << r.err;
  std::ofstream(dir / "run.0.dump") << "ITEM: TIMESTEP\n0\n";
  r = run_granseg(dir, "calibrate run.0.dump --pool-starts --types small=1,large=2,wall=3 -o pooled.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--pool-starts takes granseg DEM files"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "pooled.json"));
}

}  // namespace
}  // namespace granseg::calibration
